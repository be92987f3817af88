//! The thesis' own experiments, set up as the thesis set them up: named [`Preset`]s of the
//! model and the walking controller's parameters, for the CLI's `--preset`, the region
//! maps and the Python package (one place).
//!
//! - `thesis-2d` (§2.5.1): Table 2.2 exactly as written (hip ±0.3 at 300/100, swing ankle
//!   −0.25, stance ankle 0, the swing floor off in states 1 and 3), aligner 1500/100, the
//!   model note's geometry. What the thesis leaves unstated (ankle gains, the speed
//!   controller's gains, touchdown detection, the swing's shortest duration, the push
//!   start, and where its foot points at ankle 0: [`WalkParams::ankle_zero`]) is from the
//!   CMA-ES search toward Table 2.3 (`strider biped tune --preset thesis-2d`,
//!   docs/biped.md). It walks at 0.68 s, 0.50 m, 0.73 m/s (Table 2.3: 0.68, 0.45, 0.66).
//! - `thesis-3d` (§2.6): heel walking, "pointing the feet straight up": the stance ankle
//!   at −π/2 (toes up; the foot's long axis along the leg, the heel end with radii
//!   b²/a = 37.5 mm and c²/a = 16.7 mm under it), the swing ankle at
//!   [`HEEL_SWING_ANKLE`] −0.9 so the swing heel clears the floor and still lands heel
//!   first, splay −0.2 on both legs, aligner 100/13,
//!   the splay joints at ±0.20 m (Table 2.1's hip link outside the torso, the splay joint
//!   at its centre: [`BipedConfig::splay_offset`] 0.05).
//! - `thesis-3d-outer`: as `thesis-3d` with the splay joints at the hip link's outer end,
//!   ±0.25 m (`splay_offset` 0.10), the other reading of Table 2.1.
//!
//! Every preset's touchdown counts only once the new stance foot has carried
//! [`LOADED_TOUCHDOWN`] of the body weight for [`TOUCHDOWN_DWELL`], never on a graze or a
//! bounce.

use serde::{Deserialize, Serialize};
use strider_biped::{AlignerParams, BipedConfig, Gains};

use crate::params::{SpeedControl, WalkMode, WalkParams};
use crate::placement::Placement;
use crate::runner::RunOptions;
use crate::spec::ControllerName;
use crate::spec::WalkSpec;

use crate::WalkError;

/// The load that counts as touchdown in the presets, as a fraction of the body weight: a
/// landing, not a graze (a few newtons between two samples) or a bounce (docs/biped.md,
/// "Touchdown").
pub const LOADED_TOUCHDOWN: f64 = 0.3;

/// How long the presets' landing foot must keep that load before the touchdown counts
/// (s): longer than a bouncing foot's spike (a few ms between two 2 ms samples), short
/// against the ~0.1 s double support.
pub const TOUCHDOWN_DWELL: f64 = 0.01;

/// The heel walkers' swing ankle setpoint (rad, toes up). Straight up (−π/2) the swing
/// foot hangs its heel 0.15 m below the ankle, 0.1 m lower than the sole: the swing heel
/// scuffs (clearance −1.5 mm), the floor drags the swing knee to 0.69 rad and the walker
/// lands on a bent knee and collapses in its first step. At −0.9 the foot still lands on
/// its heel end (at heel strike the leg is ~0.25 rad ahead, so the foot points 1.15 rad
/// up from the floor: the lowest point is 2 mm from the end of the long axis) and the swing
/// clears the floor by 26 mm; the stance ankle then turns the foot straight up. Held in 2D
/// (aligner 1500/100) swing ankles −0.9 … −1.05 walk 40 steps; −0.9 is the one closest to
/// Table 2.3 (step 0.716 s, 0.430 m, 0.601 m/s; docs/biped.md, "§2.6").
pub const HEEL_SWING_ANKLE: f64 = -0.9;

/// A named setup of the model and the walking controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// §2.5.1, Table 2.2 as written.
    Thesis2d,
    /// §2.6: heel walking, splay −0.2, splay joints at ±0.20 m, aligner 100/13.
    Thesis3d,
    /// `thesis-3d` with the splay joints at ±0.25 m.
    Thesis3dOuter,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 3] = [Preset::Thesis2d, Preset::Thesis3d, Preset::Thesis3dOuter];

    /// The preset's name (as `--preset` takes it).
    pub fn name(self) -> &'static str {
        match self {
            Preset::Thesis2d => "thesis-2d",
            Preset::Thesis3d => "thesis-3d",
            Preset::Thesis3dOuter => "thesis-3d-outer",
        }
    }

    /// The preset of that name.
    pub fn from_name(name: &str) -> Result<Preset, WalkError> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
                WalkError::Params(format!(
                    "preset = {name:?}; accepted: {}",
                    names.join(" | ")
                ))
            })
    }

    /// The walking mode.
    pub fn mode(self) -> WalkMode {
        match self {
            Preset::Thesis2d => WalkMode::TwoD,
            Preset::Thesis3d | Preset::Thesis3dOuter => WalkMode::ThreeD,
        }
    }

    /// The model.
    pub fn model(self) -> BipedConfig {
        let splay_offset = match self {
            Preset::Thesis2d => 0.0,
            Preset::Thesis3d => 0.05,
            Preset::Thesis3dOuter => 0.10,
        };
        BipedConfig {
            splay_offset,
            ..BipedConfig::default()
        }
    }

    /// The walking controller's parameters for [`Preset::model`].
    pub fn params(self) -> WalkParams {
        let model = self.model();
        let weight = model.total_mass() * model.gravity;
        // Table 2.2 with the first search's unstated values (kept by the 3D presets).
        let table_2_2 = WalkParams {
            mode: WalkMode::TwoD,
            hip_angle: 0.3,
            hip: Gains {
                kp: 300.0,
                kd: 100.0,
            },
            swing_ankle: -0.25,
            stance_ankle: 0.0,
            swing_floor_off: true,
            // The search's 22.62 N is 0.339 of the weight (at least LOADED_TOUCHDOWN).
            touchdown_force: (0.339 * weight).max(LOADED_TOUCHDOWN * weight),
            touchdown_dwell: TOUCHDOWN_DWELL,
            aligner: AlignerParams::WALK_2D,
            splay: 0.0,
            // Unstated by the thesis: from the CMA-ES search `strider biped tune --preset
            // thesis-2d --generations 6 --population 8 --seeds 2 --steps 8 --seed 7`
            // (96 walks, 17 min on the shared machine; docs/biped.md): the best walks 3
            // steps on average, none walks on.
            ankle: Gains {
                kp: 316.6,
                kd: 18.19,
            },
            min_swing_time: 0.0407,
            speed: Some(SpeedControl {
                k: 2.858,
                v_ref: 0.941,
                max_angle: 0.05,
                profile: None,
            }),
            roll: None,
            ..WalkParams::two_d()
        };
        match self {
            // Table 2.2 as written, with what it leaves unstated from the CMA-ES search
            // `strider biped tune --preset thesis-2d --generations 10 --population 10
            // --seeds 2 --steps 10 --seed 7` (200 walks, ~6 min on the shared machine;
            // docs/biped.md, "Why Table 2.2 as written falls"), its ankle zero then raised
            // from the search's bound 0.2 to 0.3 by a 1-D scan: at 0.2 the walker hops (34
            // ms a step with both feet unloaded), from 0.28 on it does not.
            Preset::Thesis2d => WalkParams {
                ankle: Gains {
                    kp: 350.72,
                    kd: 6.944,
                },
                // The thesis' ankle 0 is the foot pitched 0.3 rad toes down from this
                // model's (the foot perpendicular to the lower leg): with the model's own
                // zero, Table 2.2 falls backward in step 2 (docs/biped.md).
                ankle_zero: 0.3,
                speed: Some(SpeedControl {
                    k: 3.0,
                    v_ref: 0.7473,
                    max_angle: 0.5227,
                    profile: None,
                }),
                touchdown_force: LOADED_TOUCHDOWN * weight,
                min_swing_time: 0.0,
                // The rate the search ran with (the 2D default's is 1.5; at 1.5 this gait
                // hops 4 ms in some steps).
                stance_ankle_rate: 2.0,
                ..table_2_2
            },
            Preset::Thesis3d | Preset::Thesis3dOuter => WalkParams {
                mode: WalkMode::ThreeD,
                // The stance foot straight up, on its heel end; the swing foot less far
                // (HEEL_SWING_ANKLE), or its heel scuffs the floor.
                swing_ankle: HEEL_SWING_ANKLE,
                stance_ankle: -std::f64::consts::FRAC_PI_2,
                splay: -0.2,
                aligner: AlignerParams::WALK_3D,
                // On the heel the ankle cannot move the contact point (§2.5.2's lever).
                speed: None,
                // The heel walker, its gait family and its LQR were found with the new
                // stance ankle's setpoint stepping at touchdown (no rate limit).
                stance_ankle_rate: 0.0,
                ..table_2_2
            },
        }
    }

    /// The push start's options (the run's other options are the defaults).
    pub fn run(self) -> RunOptions {
        match self {
            // From the same search as the parameters.
            Preset::Thesis2d => RunOptions {
                v0: 0.8485,
                start_angle: 0.1654,
                ..RunOptions::default()
            },
            // Heel walking: the default push start (0.533 m/s) does not carry the longer
            // leg (its heel 0.15 m below the ankle) over the stance foot; 0.9 m/s does.
            Preset::Thesis3d | Preset::Thesis3dOuter => RunOptions {
                v0: 0.9,
                ..RunOptions::default()
            },
        }
    }

    /// The whole walk: [`Preset::model`], [`Preset::params`], [`Preset::run`], no foot
    /// placement, the push start.
    pub fn spec(self) -> WalkSpec {
        WalkSpec {
            model: self.model(),
            params: self.params(),
            run: self.run(),
            ..WalkSpec::new(self.mode())
        }
    }
}

impl Preset {
    /// The sideways placement rule `name` with this preset's own gains, where they differ
    /// from the sole walker's ([`ControllerName::placement`]); `None` to use those. The
    /// heel walker's (`thesis-3d`) are from CMA-ES over seeds, `cargo run --release -p
    /// strider-research --bin heel_rules -- tune symmetry|xcom|capture` (4 seeds x 20
    /// steps at noise 0.01, 48 candidates; docs/biped.md, "Strider's controllers on the
    /// heel walker").
    pub fn rule(self, name: ControllerName) -> Option<Placement> {
        if self != Preset::Thesis3d {
            return None;
        }
        match name {
            // Best mean 4.64 steps of 20 on the training seeds (the sole gains: 2): no
            // velocity term at all, a weak pull toward the walking line.
            ControllerName::Symmetry => Some(Placement::SymmetryContinuous {
                gain: 0.0,
                position_gain: 0.2089,
                y_line: 0.0,
            }),
            // Best mean 6.75 (the sole gains: 3): 0.58 of the capture point's velocity
            // term, 4.2 cm outward, a 0.05 s horizon (almost the present state).
            ControllerName::Xcom => Some(Placement::Xcom {
                offset: 0.0418,
                gain: 0.5806,
                step_time: 0.5566,
                max_horizon: 0.05,
            }),
            // Best mean 3.25 (the sole gains: 2): 14 cm outward of the capture point.
            ControllerName::Capture => Some(Placement::CapturePoint { offset: 0.1432 }),
            ControllerName::None | ControllerName::Predictor | ControllerName::Lqr => None,
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strider_biped::{Biped, Side};

    #[test]
    fn thesis_2d_is_table_2_2_as_written() {
        let p = Preset::Thesis2d.params();
        assert_eq!(p.mode, WalkMode::TwoD);
        assert_eq!((p.hip_angle, p.hip.kp, p.hip.kd), (0.3, 300.0, 100.0));
        assert_eq!((p.swing_ankle, p.stance_ankle), (-0.25, 0.0));
        assert!(p.swing_floor_off);
        assert_eq!(p.aligner, AlignerParams::WALK_2D);
        let m = Preset::Thesis2d.model();
        assert!(p.touchdown_force >= LOADED_TOUCHDOWN * (m.total_mass() * m.gravity));
        assert_eq!(p.touchdown_dwell, TOUCHDOWN_DWELL);
        p.validate().unwrap();
    }

    #[test]
    fn thesis_2d_walks_within_15_percent_of_table_2_3_without_a_flight() {
        let spec = Preset::Thesis2d.spec();
        let biped = Biped::new(spec.model.clone()).unwrap();
        let opts = RunOptions {
            steps: 20,
            ..spec.run
        };
        let r = crate::runner::walk_with(
            &biped,
            &spec.params,
            &opts,
            None,
            crate::PlacementHook::none(),
            |_| std::ops::ControlFlow::Continue(()),
        )
        .unwrap();
        assert!(r.fell.is_none(), "{:?}", r.fell);
        assert_eq!(r.steps_taken, 20);
        r.summary(10).near_table_2_3(0.15).unwrap();
        // No hop: no step of the settled gait has both feet unloaded (1 ms samples).
        for m in &r.steps[5..] {
            assert_eq!(m.unloaded_time, 0.0, "step {}", m.step);
        }
    }

    #[test]
    fn thesis_3d_walks_on_its_heels_with_the_splay_joints_at_the_hip_links() {
        for (preset, y) in [(Preset::Thesis3d, 0.20), (Preset::Thesis3dOuter, 0.25)] {
            let spec = preset.spec();
            assert!((spec.model.splay_joint_y() - y).abs() < 1e-12);
            assert_eq!(spec.params.splay, -0.2);
            assert_eq!(spec.params.aligner, AlignerParams::WALK_3D);
            spec.validate().unwrap();
            // Feet straight up: at the push start the stance foot stands on the heel end of
            // its long axis, a = 0.15 m below the ankle (within 5 mm), not on the sole.
            let biped = Biped::new(spec.model.clone()).unwrap();
            let (q, v) =
                crate::runner::start_state(&biped, &spec.params, spec.run.v0, spec.run.start_angle)
                    .unwrap();
            let c = biped.foot_contact(&q, &v, Side::Right).unwrap();
            let a = spec.model.foot.semi_axes[0];
            assert!(
                (c.point_body.x + a).abs() < 0.005,
                "{preset}: contact at {:?} in the foot frame",
                c.point_body
            );
            // Standing still on it: the stance foot's contact point does not move.
            assert!(c.velocity.norm() < 1e-9, "{:?}", c.velocity);
        }
    }

    /// Held in 2D (aligner 1500/100), the heel walker walks on its heels: every loaded
    /// contact is at the heel end of the foot's long axis. With the swing foot straight up
    /// too, its heel scuffs and the walker collapses in its first steps (the reason for
    /// [`HEEL_SWING_ANKLE`]).
    #[test]
    fn heel_walker_held_in_2d_walks_on_its_heels_and_swing_straight_up_falls() {
        let spec = Preset::Thesis3d.spec();
        let biped = Biped::new(spec.model.clone()).unwrap();
        let weight = spec.model.total_mass() * spec.model.gravity;
        let a = spec.model.foot.semi_axes[0];
        let held = WalkParams {
            aligner: AlignerParams::WALK_2D,
            ..spec.params
        };
        let options = RunOptions {
            steps: 8,
            ..spec.run
        };
        let mut worst: f64 = 0.0;
        let r = crate::walk_with(
            &biped,
            &held,
            &options,
            None,
            crate::PlacementHook::none(),
            |s| {
                for f in &s.feet {
                    if let (Some(c), true) = (f.contact, f.force.normal > 0.3 * weight) {
                        worst = worst.max((c.point_body.x + a).abs());
                    }
                }
                std::ops::ControlFlow::Continue(())
            },
        )
        .unwrap();
        assert!(r.fell.is_none(), "{:?}", r.fell);
        assert_eq!(r.steps_taken, 8);
        assert!(worst < 0.01, "loaded contact {worst} m from the heel end");
        let straight_up = WalkParams {
            swing_ankle: -std::f64::consts::FRAC_PI_2,
            ..held
        };
        let r = crate::tune::try_walk(&biped, &straight_up, &options).unwrap();
        assert!(r.fell.is_some() && r.steps_taken <= 2, "{}", r.steps_taken);
    }

    #[test]
    fn names_round_trip_and_a_bad_name_lists_the_accepted() {
        for p in Preset::ALL {
            assert_eq!(Preset::from_name(p.name()).unwrap(), p);
        }
        let e = Preset::from_name("thesis-4d").unwrap_err().to_string();
        assert!(
            e.contains("thesis-4d") && e.contains("thesis-3d-outer"),
            "{e}"
        );
    }

    #[test]
    fn files_read_over_a_preset_keep_its_other_values() {
        let base = Preset::Thesis3d;
        let (p, _) =
            crate::read_walk_config_over(&base.params(), "splay = -0.1\n", "w.toml").unwrap();
        assert_eq!(p.splay, -0.1);
        assert_eq!(p.stance_ankle, base.params().stance_ankle);
        let m = BipedConfig::from_toml_over(&base.model(), "gravity = 9.8\n").unwrap();
        assert_eq!(m.splay_offset, 0.05);
        assert_eq!(m.gravity, 9.8);
    }
}
