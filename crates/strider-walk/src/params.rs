//! Settings of the walking controller (thesis §2.5, Table 2.2), every one a TOML field.
//!
//! Signs follow the biped's conventions (`strider_biped` crate docs): hip > 0 = foot behind
//! the hip, so the stance hip's +0.3 and the swing hip's -0.3 put the stance foot behind
//! and the swing foot ahead; ankle > 0 = toes down, so the swing ankle's -0.25 lifts the
//! toes for clearance; splay > 0 = leg outward.

use serde::{Deserialize, Serialize};
use strider_biped::{AlignerParams, Gains};

use crate::WalkError;

/// 2D (aligner holds the torso upright sideways, splays held) or 3D walking.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WalkMode {
    /// Thesis §2.5: splay joints held at zero, aligner 1500/100.
    #[serde(rename = "2d")]
    TwoD,
    /// Thesis §2.6: splay actuated (foot placement), aligner 100/13 or weaker.
    #[serde(rename = "3d")]
    ThreeD,
}

/// Ankle speed control (§2.5.2): stance ankle setpoint `alpha = k (v_torso - v_ref)` in
/// states 1 and 3, so walking too fast points the toes down and brakes. `v_torso` is the
/// torso's horizontal velocity along its own heading (the projection of its x axis).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedControl {
    /// Gain `k` (rad per m/s).
    pub k: f64,
    /// Reference forward speed (m/s).
    pub v_ref: f64,
    /// Bound on `|alpha|` (rad), so a large error does not tip the foot onto its toe.
    pub max_angle: f64,
    /// Beyond the thesis: the gait's own forward-velocity profile over a step, so the
    /// reference follows the speed's natural rise and fall within the step instead of
    /// fighting it: `v_ref(tau) = v_ref * shape(tau / step_time)` with `tau` the time since
    /// touchdown. `None` = constant `v_ref` (the thesis).
    #[serde(default)]
    pub profile: Option<SpeedProfile>,
}

/// A forward-velocity shape over one step, mean 1, sampled at equal phase steps
/// (see [`SpeedControl::profile`]); from [`crate::runner::velocity_profile`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedProfile {
    /// The nominal step time the phase is measured against (s).
    pub step_time: f64,
    /// `shape(k / (N - 1))`, `k = 0 .. N`, mean 1.
    pub shape: [f64; 24],
}

impl SpeedControl {
    /// The 2D gait's tuned controller (see [`WalkParams::two_d`]) toward `v_ref` (m/s).
    pub fn tuned(v_ref: f64) -> Self {
        SpeedControl {
            k: 2.237,
            v_ref,
            max_angle: 0.196,
            profile: None,
        }
    }

    /// The speed reference `tau` seconds after touchdown (m/s).
    pub fn reference(&self, tau: f64) -> f64 {
        match &self.profile {
            None => self.v_ref,
            Some(p) => {
                let n = p.shape.len();
                let x = (tau / p.step_time).clamp(0.0, 1.0) * (n - 1) as f64;
                let i = (x.floor() as usize).min(n - 2);
                let f = x - i as f64;
                self.v_ref * (p.shape[i] * (1.0 - f) + p.shape[i + 1] * f)
            }
        }
    }
}

/// The 2D default's touchdown load (N): 30 % of the default model's 6.8 kg x 9.81 m/s^2.
pub const TOUCHDOWN_FORCE_2D: f64 = 0.3 * 6.8 * 9.81;

/// The 2D default's stance-ankle setpoint rate (rad/s): see
/// [`WalkParams::stance_ankle_rate`] and docs/biped.md ("Touchdown") for the measurement.
pub const STANCE_ANKLE_RATE_2D: f64 = 1.5;

/// The walking controller's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkParams {
    /// 2D or 3D.
    pub mode: WalkMode,
    /// Hip setpoint magnitude (rad): stance `+hip_angle`, swing `-hip_angle`.
    pub hip_angle: f64,
    /// Hip PD gains (thesis 300 / 100).
    pub hip: Gains,
    /// Swing ankle setpoint (rad; thesis -0.25, toes up).
    pub swing_ankle: f64,
    /// Stance ankle setpoint without speed control (rad).
    pub stance_ankle: f64,
    /// Ankle PD gains.
    pub ankle: Gains,
    /// The controller's ankle zero in the model's ankle coordinates (rad, > 0 = toes
    /// down): every ankle setpoint above (swing, stance, the speed controller's angle) is
    /// applied to the joint as `setpoint + ankle_zero`. 0 = the model's zero, the foot's
    /// long axis perpendicular to the lower leg; the thesis does not say where its foot
    /// points at ankle angle 0 (docs/biped.md, "Why Table 2.2 as written falls"). Absent
    /// from a file read on its own (an embedded gait family): 0, as before the field.
    #[serde(default)]
    pub ankle_zero: f64,
    /// Largest rate of the new stance ankle's setpoint after a touchdown (rad/s; 0 = the
    /// setpoint steps at once). The landed foot is still at the swing setpoint; a step to
    /// the stance setpoint (0.45 rad in the 2D default, whose speed controller asks up to
    /// +0.196 against the swing's -0.25) makes the ankle PD slap the toes down and tip the
    /// sole off the floor for ~20 ms with both feet unloaded (docs/biped.md, "Touchdown").
    /// The setpoint moves from [`WalkParams::swing_ankle`] toward its target (the stance
    /// setpoint or the speed controller's angle) at most this fast in states 1 and 3.
    /// Absent from a file read on its own: 0, as before the field.
    #[serde(default)]
    pub stance_ankle_rate: f64,
    /// Splay setpoint of both legs (rad) when no foot-placement controller overrides it.
    pub splay: f64,
    /// Splay PD gains (3D); in 2D the splays are held with the model's hold gains.
    pub splay_gains: Gains,
    /// Switch the swing foot's floor off in states 1 and 3 (thesis: optional), so an early
    /// scuff cannot trip the walker; it comes back on (deferred) in states 2 and 4.
    pub swing_floor_off: bool,
    /// Normal force that counts as swing-foot touchdown (N).
    pub touchdown_force: f64,
    /// How long the swing foot must keep carrying `touchdown_force` before the touchdown
    /// counts (s; 0 = at once, the thesis' and the tuned defaults'). A light foot that hits
    /// the floor bounces: its force spikes past any threshold between two samples and is
    /// zero again for ~35 ms, and a touchdown on the spike switches the trailing floor off
    /// under a loaded foot (docs/biped.md, "Touchdown"). The load is dropped (the wait
    /// starts again) when the force falls below half `touchdown_force`. Absent from a file
    /// read on its own: 0, as before the field.
    #[serde(default)]
    pub touchdown_dwell: f64,
    /// Shortest time in states 2 and 4 before a touchdown counts (s): keeps a foot that
    /// grazes the floor right after the ankles pass from ending the step at once.
    pub min_swing_time: f64,
    /// Aligner gains.
    pub aligner: AlignerParams,
    /// Ankle speed control, if on.
    pub speed: Option<SpeedControl>,
    /// Beyond the thesis (3D): the stance leg's splay keeps the torso level in the world
    /// (`tau = side (kp roll + kd roll_rate)`, the hip abductors' job in human walking)
    /// instead of holding a splay angle. `None` keeps the thesis' splay PD.
    pub roll: Option<Gains>,
}

impl Default for WalkParams {
    fn default() -> Self {
        WalkParams::two_d()
    }
}

impl WalkParams {
    /// The largest ankle setpoint magnitude (rad): beyond pi/2 (the foot straight up, as
    /// in the thesis' heel walking) with some room for the leg's own pitch.
    pub const MAX_ANKLE: f64 = 2.0;
    /// The longest touchdown dwell (s): a tenth of a second is a third of a double support.
    pub const MAX_TOUCHDOWN_DWELL: f64 = 0.1;

    /// The 2D gait (§2.5.1): Table 2.2's hip setpoints and gains, swing ankle, aligner and
    /// optional floor switching, with the parameters the thesis leaves unstated (ankle
    /// gains, stance ankle setpoint, speed controller, touchdown detection) from the CMA-ES
    /// search `strider biped tune --mode 2d` (seed 7, 14 generations of 12; see
    /// docs/biped.md). With them the push start settles onto a periodic gait within about
    /// five steps.
    pub fn two_d() -> Self {
        WalkParams {
            mode: WalkMode::TwoD,
            hip_angle: 0.3,
            hip: Gains {
                kp: 300.0,
                kd: 100.0,
            },
            swing_ankle: -0.25,
            stance_ankle: -0.3,
            ankle: Gains {
                kp: 366.3,
                kd: 18.45,
            },
            ankle_zero: 0.0,
            stance_ankle_rate: STANCE_ANKLE_RATE_2D,
            splay: 0.0,
            splay_gains: Gains {
                kp: 300.0,
                kd: 20.0,
            },
            swing_floor_off: true,
            // A loaded landing (issue 11): 30 % of the 66.7 N weight held for 10 ms, as the
            // presets (crate::LOADED_TOUCHDOWN, crate::TOUCHDOWN_DWELL).
            touchdown_force: TOUCHDOWN_FORCE_2D,
            touchdown_dwell: 0.01,
            min_swing_time: 0.043,
            aligner: AlignerParams::WALK_2D,
            speed: Some(SpeedControl::tuned(0.656)),
            roll: None,
        }
    }

    /// The thesis' 3D setting (§2.6): heel walking (toes up on both feet: the 2D gait's
    /// stance ankle is already -0.3), aligner 100/13, splays actuated. The thesis' splay
    /// setpoint of -0.2 puts each foot 5 cm across the midline with this model's geometry
    /// (hips +-0.15 m, legs 1 m) and the walker falls in its first step; the default is
    /// -0.1 (feet 5 cm inside the hips), which walks (docs/biped.md).
    ///
    /// Its touchdown is the 2D default's loaded landing (issue 11): 30 % of the weight held
    /// 10 ms, the stance ankle's setpoint rate-limited to 1.5 rad/s after touchdown. The
    /// tuned 2.362 N at once fired on a graze or a bounce and left ~30 ms a step with both
    /// feet unloaded (docs/biped.md, "Touchdown"); the embedded 3D gait family
    /// (`data/family3d.json`) was regenerated for this rule.
    pub fn three_d() -> Self {
        WalkParams {
            mode: WalkMode::ThreeD,
            splay: -0.1,
            aligner: AlignerParams::WALK_3D,
            ..WalkParams::two_d()
        }
    }

    /// The defaults of `mode`: [`WalkParams::two_d`] or [`WalkParams::three_d`].
    pub fn for_mode(mode: WalkMode) -> Self {
        match mode {
            WalkMode::TwoD => WalkParams::two_d(),
            WalkMode::ThreeD => WalkParams::three_d(),
        }
    }

    /// The swing ankle's joint setpoint (rad): [`WalkParams::swing_ankle`] from
    /// [`WalkParams::ankle_zero`].
    pub fn swing_ankle_joint(&self) -> f64 {
        self.swing_ankle + self.ankle_zero
    }

    /// The stance ankle's joint setpoint without speed control (rad).
    pub fn stance_ankle_joint(&self) -> f64 {
        self.stance_ankle + self.ankle_zero
    }

    /// Sets the ankle speed controller's reference to `v_ref` (m/s), switching the tuned
    /// controller ([`SpeedControl::tuned`]) on if it is off.
    pub fn set_speed_reference(&mut self, v_ref: f64) {
        self.speed.get_or_insert(SpeedControl::tuned(v_ref)).v_ref = v_ref;
    }

    /// Checks the values; the error names the first bad one and its range.
    pub fn validate(&self) -> Result<(), WalkError> {
        let fin = |name: &str, v: f64, ok: bool, range: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(WalkError::Params(format!(
                    "{name} = {v}; accepted: {range}"
                )))
            }
        };
        fin(
            "hip_angle",
            self.hip_angle,
            self.hip_angle.abs() < 1.5,
            "|hip_angle| < 1.5 rad",
        )?;
        fin("hip.kp", self.hip.kp, self.hip.kp >= 0.0, ">= 0")?;
        fin("hip.kd", self.hip.kd, self.hip.kd >= 0.0, ">= 0")?;
        fin("ankle.kp", self.ankle.kp, self.ankle.kp >= 0.0, ">= 0")?;
        fin("ankle.kd", self.ankle.kd, self.ankle.kd >= 0.0, ">= 0")?;
        fin(
            "swing_ankle",
            self.swing_ankle,
            self.swing_ankle.abs() <= Self::MAX_ANKLE,
            "|swing_ankle| <= 2 rad (feet straight up, heel walking: -pi/2)",
        )?;
        fin(
            "stance_ankle",
            self.stance_ankle,
            self.stance_ankle.abs() <= Self::MAX_ANKLE,
            "|stance_ankle| <= 2 rad (feet straight up, heel walking: -pi/2)",
        )?;
        fin(
            "splay",
            self.splay,
            self.splay.abs() < 1.0,
            "|splay| < 1 rad",
        )?;
        fin(
            "touchdown_force",
            self.touchdown_force,
            self.touchdown_force > 0.0,
            "> 0 N",
        )?;
        fin(
            "touchdown_dwell",
            self.touchdown_dwell,
            (0.0..=Self::MAX_TOUCHDOWN_DWELL).contains(&self.touchdown_dwell),
            "0 ..= 0.1 s",
        )?;
        fin(
            "ankle_zero",
            self.ankle_zero,
            self.ankle_zero.abs() <= 1.0,
            "|ankle_zero| <= 1 rad",
        )?;
        fin(
            "stance_ankle_rate",
            self.stance_ankle_rate,
            self.stance_ankle_rate >= 0.0,
            ">= 0 rad/s (0 = no limit)",
        )?;
        fin(
            "min_swing_time",
            self.min_swing_time,
            self.min_swing_time >= 0.0,
            ">= 0 s",
        )?;
        fin(
            "aligner.kp",
            self.aligner.kp,
            self.aligner.kp >= 0.0,
            ">= 0",
        )?;
        fin(
            "aligner.kd",
            self.aligner.kd,
            self.aligner.kd >= 0.0,
            ">= 0",
        )?;
        if let Some(s) = self.speed {
            if let Some(p) = s.profile {
                fin(
                    "speed.profile.step_time",
                    p.step_time,
                    p.step_time > 0.0,
                    "> 0 s",
                )?;
                if p.shape.iter().any(|x| !x.is_finite()) {
                    return Err(WalkError::Params(
                        "speed.profile.shape has a non-finite entry; accepted: finite".into(),
                    ));
                }
            }
            fin("speed.k", s.k, true, "finite")?;
            fin("speed.v_ref", s.v_ref, s.v_ref >= 0.0, ">= 0 m/s")?;
            fin("speed.max_angle", s.max_angle, s.max_angle > 0.0, "> 0 rad")?;
        }
        Ok(())
    }
}
