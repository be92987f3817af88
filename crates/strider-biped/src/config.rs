//! The biped's configuration: every number of the model note (`shared/notes/biped8.md`) as a
//! field with that note's default, read from TOML.
//!
//! Units are SI throughout (kg, m, kg m^2, N m/rad, N m s/rad). Sizes are full edge lengths;
//! inertias are about the body's centre of mass in the body frame (diagonal, principal axes
//! along the body axes).

use serde::{Deserialize, Serialize};
use strider_contact::{FloorParams, FloorShape};

use crate::BipedError;

/// A box-shaped link (torso, hip, upper and lower leg).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxBody {
    /// Mass (kg).
    pub mass: f64,
    /// Full edge lengths along the body's x, y, z (m); used for visuals and exports.
    pub size: [f64; 3],
    /// Principal inertia about the centre of mass, xx, yy, zz (kg m^2).
    pub inertia: [f64; 3],
}

impl BoxBody {
    /// A solid box of uniform density: `m/12 (b^2 + c^2)` and permutations.
    pub fn solid(mass: f64, size: [f64; 3]) -> Self {
        let [a, b, c] = size;
        BoxBody {
            mass,
            size,
            inertia: [
                mass / 12.0 * (b * b + c * c),
                mass / 12.0 * (a * a + c * c),
                mass / 12.0 * (a * a + b * b),
            ],
        }
    }
}

/// The ellipsoid foot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootBody {
    /// Mass (kg).
    pub mass: f64,
    /// Semi-axes along the foot's x (long, forward), y, z (m).
    pub semi_axes: [f64; 3],
    /// Principal inertia about the centre, xx, yy, zz (kg m^2).
    pub inertia: [f64; 3],
}

/// Gains of a PD law `tau = kp (q_set - q) - kd q_dot`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Stiffness (N m/rad).
    pub kp: f64,
    /// Damping (N m s/rad).
    pub kd: f64,
}

/// The gains of the model's joint submodels (thesis §2.4.1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointParams {
    /// Knee range `[lower, upper]` (rad); the end stops act outside it. Always on.
    pub knee_range: [f64; 2],
    /// One-sided PD of the end stops.
    pub end_stop: Gains,
    /// The engaged knee lock: a stiff PD holding the knee at full extension.
    pub knee_lock: Gains,
    /// The knee fix (and any joint hold): a stiff PD holding a joint at a captured angle.
    pub hold: Gains,
    /// Default hip actuator (thesis: 300 / 100).
    pub hip: Gains,
    /// Default splay actuator.
    pub splay: Gains,
    /// Default ankle actuator.
    pub ankle: Gains,
}

impl Default for JointParams {
    fn default() -> Self {
        // Holds: ~50 Hz on the lower leg (0.11 kg m^2 about the knee), slightly overdamped;
        // stiffer would only add integrator stiffness without changing the gait.
        JointParams {
            knee_range: [0.0, 1.6],
            end_stop: Gains { kp: 1e4, kd: 100.0 },
            knee_lock: Gains { kp: 1e4, kd: 100.0 },
            hold: Gains { kp: 1e4, kd: 100.0 },
            hip: Gains {
                kp: 300.0,
                kd: 100.0,
            },
            splay: Gains {
                kp: 300.0,
                kd: 100.0,
            },
            ankle: Gains { kp: 50.0, kd: 5.0 },
        }
    }
}

/// The aligner (thesis §2.4.3): a torque on the torso aligning its y-axis with the world's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignerParams {
    /// Stiffness (N m/rad); 0 with `kd = 0` disables the aligner.
    pub kp: f64,
    /// Damping on the torso's angular velocity perpendicular to its y-axis (N m s/rad).
    pub kd: f64,
}

impl AlignerParams {
    /// The thesis' 2D setting (§2.5.1).
    pub const WALK_2D: AlignerParams = AlignerParams {
        kp: 1500.0,
        kd: 100.0,
    };
    /// The thesis' 3D setting (§2.6).
    pub const WALK_3D: AlignerParams = AlignerParams {
        kp: 100.0,
        kd: 13.0,
    };
    /// Switched off.
    pub const OFF: AlignerParams = AlignerParams { kp: 0.0, kd: 0.0 };
}

/// The whole biped: bodies, geometry, floor and joint submodels. How it is simulated
/// (integrator, tolerances, sampling) is [`crate::SimulationOptions`]; the aligner's gains
/// are the controller's ([`crate::Mode::aligner`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BipedConfig {
    /// Gravitational acceleration (m/s^2), acting along -z.
    pub gravity: f64,
    /// Torso: a box centred on the torso frame.
    pub torso: BoxBody,
    /// Hip link (each side): it reaches from the hip joint outward to the splay joint,
    /// centred at `min(splay_offset, hip.size.y / 2)` outward of the hip joint (on the hip
    /// joint when `splay_offset = 0`).
    pub hip: BoxBody,
    /// Upper leg (each side), centred half its length below the splay joint.
    pub upper_leg: BoxBody,
    /// Lower leg (each side), centred half its length below the knee.
    pub lower_leg: BoxBody,
    /// Foot (each side), centred on the ankle axis.
    pub foot: FootBody,
    /// Distance between the two hip joints along the torso's y (m).
    pub hip_width: f64,
    /// Lateral offset of each splay joint outward of its hip joint, along the torso's y
    /// (m, >= 0): the splay joints sit at `±(hip_width / 2 + splay_offset)`. The model note
    /// put them on the hip joints (0, the default); the thesis' Table 2.1 hip link (0.1 m
    /// along the torso's long axis) outside a 0.3 m torso puts them at ±0.20 (0.05, its
    /// centre) or ±0.25 (0.10, its outer end): `docs/decisions.md`.
    pub splay_offset: f64,
    /// Splay-to-knee distance (m).
    pub upper_leg_length: f64,
    /// Knee-to-ankle distance (m).
    pub lower_leg_length: f64,
    /// Floor force laws.
    pub floor: FloorParams,
    /// Floor geometry.
    pub floor_shape: FloorShape,
    /// Joint submodels and default actuator gains.
    pub joints: JointParams,
}

impl Default for BipedConfig {
    fn default() -> Self {
        BipedConfig {
            gravity: 9.81,
            torso: BoxBody {
                mass: 3.0,
                size: [0.1, 0.3, 0.1],
                inertia: [25.0e-3, 5.0e-3, 25.0e-3],
            },
            hip: BoxBody {
                mass: 0.3,
                size: [0.06, 0.1, 0.06],
                inertia: [0.34e-3, 0.18e-3, 0.34e-3],
            },
            upper_leg: BoxBody {
                mass: 0.7,
                size: [0.05, 0.05, 0.5],
                inertia: [14.73e-3, 14.73e-3, 0.29e-3],
            },
            lower_leg: BoxBody {
                mass: 0.7,
                size: [0.05, 0.05, 0.5],
                inertia: [14.73e-3, 14.73e-3, 0.29e-3],
            },
            foot: FootBody {
                mass: 0.2,
                semi_axes: [0.15, 0.075, 0.05],
                inertia: [0.325e-3, 1.0e-3, 1.125e-3],
            },
            hip_width: 0.3,
            splay_offset: 0.0,
            upper_leg_length: 0.5,
            lower_leg_length: 0.5,
            floor: FloorParams::default(),
            floor_shape: FloorShape::default(),
            joints: JointParams::default(),
        }
    }
}

/// Writes `user` over `base`, table by table (a sub-table in `user` changes only the keys
/// it names): how a partial TOML file is read over defaults or a preset.
pub fn merge_tables(base: &mut toml::Table, user: toml::Table) {
    for (k, v) in user {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => merge_tables(b, u),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn positive(name: &str, v: f64) -> Result<(), BipedError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(BipedError::Config(format!(
            "{name} = {v}; accepted: finite and > 0"
        )))
    }
}

fn non_negative(name: &str, v: f64) -> Result<(), BipedError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(BipedError::Config(format!(
            "{name} = {v}; accepted: finite and >= 0"
        )))
    }
}

fn check_inertia(name: &str, i: [f64; 3]) -> Result<(), BipedError> {
    for (k, v) in ["xx", "yy", "zz"].iter().zip(i) {
        positive(&format!("{name}.inertia.{k}"), v)?;
    }
    // A physical body's principal moments obey the triangle inequality.
    let [a, b, c] = i;
    let slack = 1e-12 * (a + b + c);
    if a > b + c + slack || b > a + c + slack || c > a + b + slack {
        return Err(BipedError::Config(format!(
            "{name}.inertia = {i:?}; accepted: each principal moment <= the sum of the other two"
        )));
    }
    Ok(())
}

impl BipedConfig {
    /// Reads a TOML file's text; missing fields take the defaults.
    pub fn from_toml(text: &str) -> Result<Self, BipedError> {
        Self::from_toml_over(&BipedConfig::default(), text)
    }

    /// Reads a TOML file's text over `base`: the fields it names (also inside tables)
    /// replace `base`'s, the others keep `base`'s values (a preset's model under
    /// `--config`).
    pub fn from_toml_over(base: &BipedConfig, text: &str) -> Result<Self, BipedError> {
        // Two former fields, named with where they went rather than as unknown.
        if let Ok(t) = text.parse::<toml::Table>() {
            for (key, home) in [
                (
                    "integrator",
                    "the simulation options (SimulationOptions; --rtol)",
                ),
                (
                    "aligner",
                    "the walk parameters' `aligner` (WalkParams; --aligner)",
                ),
            ] {
                if t.contains_key(key) {
                    return Err(BipedError::Config(format!(
                        "`{key}` is no longer a model field: it is {home}"
                    )));
                }
            }
        }
        let bad = |e: &dyn std::fmt::Display| BipedError::Config(format!("TOML: {e}"));
        let user: toml::Table = toml::from_str(text).map_err(|e| bad(&e))?;
        let toml::Value::Table(mut table) = toml::Value::try_from(base).map_err(|e| bad(&e))?
        else {
            return Err(bad(&"the base configuration is not a table"));
        };
        merge_tables(&mut table, user);
        let c: BipedConfig = toml::Value::Table(table).try_into().map_err(|e| bad(&e))?;
        c.validate()?;
        Ok(c)
    }

    /// The configuration as TOML text (every field, so a run can be replayed).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks every value; the error names the first bad one and its accepted range.
    pub fn validate(&self) -> Result<(), BipedError> {
        positive("gravity", self.gravity)?;
        for (name, b) in [
            ("torso", &self.torso),
            ("hip", &self.hip),
            ("upper_leg", &self.upper_leg),
            ("lower_leg", &self.lower_leg),
        ] {
            positive(&format!("{name}.mass"), b.mass)?;
            for (k, v) in ["x", "y", "z"].iter().zip(b.size) {
                positive(&format!("{name}.size.{k}"), v)?;
            }
            check_inertia(name, b.inertia)?;
        }
        positive("foot.mass", self.foot.mass)?;
        for (k, v) in ["a", "b", "c"].iter().zip(self.foot.semi_axes) {
            positive(&format!("foot.semi_axes.{k}"), v)?;
        }
        check_inertia("foot", self.foot.inertia)?;
        positive("hip_width", self.hip_width)?;
        non_negative("splay_offset", self.splay_offset)?;
        if self.splay_offset > Self::MAX_SPLAY_OFFSET {
            return Err(BipedError::Config(format!(
                "splay_offset = {}; accepted: 0 ..= {} m",
                self.splay_offset,
                Self::MAX_SPLAY_OFFSET
            )));
        }
        positive("upper_leg_length", self.upper_leg_length)?;
        positive("lower_leg_length", self.lower_leg_length)?;
        self.floor
            .validate()
            .map_err(|e| BipedError::Config(e.to_string()))?;
        let [lo, hi] = self.joints.knee_range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(BipedError::Config(format!(
                "joints.knee_range = [{lo}, {hi}]; accepted: finite with lower < upper"
            )));
        }
        for (name, g) in [
            ("joints.end_stop", self.joints.end_stop),
            ("joints.knee_lock", self.joints.knee_lock),
            ("joints.hold", self.joints.hold),
            ("joints.hip", self.joints.hip),
            ("joints.splay", self.joints.splay),
            ("joints.ankle", self.joints.ankle),
        ] {
            non_negative(&format!("{name}.kp"), g.kp)?;
            non_negative(&format!("{name}.kd"), g.kd)?;
        }
        Ok(())
    }

    /// Values far (more than [`BipedConfig::VALIDATED_FACTOR`] times) from the model note's
    /// defaults, where the model, its contact and the integrator's tolerances were checked:
    /// valid, but the results (a fall, or a numerical failure) may say more about the
    /// integration than the walker. One message per value, naming it and the range.
    pub fn warnings(&self) -> Vec<String> {
        let d = BipedConfig::default();
        let f = Self::VALIDATED_FACTOR;
        let mut out = Vec::new();
        let mut check = |name: &str, v: f64, reference: f64| {
            if reference > 0.0 && v > 0.0 && (v > reference * f || v < reference / f) {
                out.push(format!(
                    "{name} = {v:e} is far outside the validated range {:e} ..= {:e} (the \
                     default {reference:e} within a factor {f}); expect a slow or failed integration",
                    reference / f,
                    reference * f
                ));
            }
        };
        check("gravity", self.gravity, d.gravity);
        check("floor.k", self.floor.k, d.floor.k);
        check("floor.lambda", self.floor.lambda, d.floor.lambda);
        for (name, b, r) in [
            ("torso", &self.torso, &d.torso),
            ("hip", &self.hip, &d.hip),
            ("upper_leg", &self.upper_leg, &d.upper_leg),
            ("lower_leg", &self.lower_leg, &d.lower_leg),
        ] {
            check(&format!("{name}.mass"), b.mass, r.mass);
        }
        check("foot.mass", self.foot.mass, d.foot.mass);
        for (name, g, r) in [
            ("joints.end_stop", self.joints.end_stop, d.joints.end_stop),
            (
                "joints.knee_lock",
                self.joints.knee_lock,
                d.joints.knee_lock,
            ),
            ("joints.hold", self.joints.hold, d.joints.hold),
        ] {
            check(&format!("{name}.kp"), g.kp, r.kp);
        }
        out
    }

    /// How far from the defaults a value may lie before [`BipedConfig::warnings`] names it.
    pub const VALIDATED_FACTOR: f64 = 100.0;
    /// The largest splay-joint offset (m): beyond half a metre the leg hangs outside any
    /// walker this model describes.
    pub const MAX_SPLAY_OFFSET: f64 = 0.5;

    /// The hip link's centre outward of the hip joint (m): the link spans from the hip
    /// joint toward the splay joint, at most half its length (see [`BipedConfig::hip`]).
    pub fn hip_link_centre(&self) -> f64 {
        self.splay_offset.min(self.hip.size[1] / 2.0)
    }

    /// Lateral position of each splay joint from the torso's centre (m).
    pub fn splay_joint_y(&self) -> f64 {
        self.hip_width / 2.0 + self.splay_offset
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.torso.mass
            + 2.0 * (self.hip.mass + self.upper_leg.mass + self.lower_leg.mass + self.foot.mass)
    }

    /// Height of the hip joints above a flat floor at z = 0 when standing straight with all
    /// joints at zero and no penetration (m).
    pub fn standing_hip_height(&self) -> f64 {
        self.upper_leg_length + self.lower_leg_length + self.foot.semi_axes[2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_model_note() {
        let c = BipedConfig::default();
        assert!((c.total_mass() - 6.8).abs() < 1e-12);
        assert!((c.standing_hip_height() - 1.05).abs() < 1e-12);
        // The table's inertias are those of the shapes.
        for b in [c.torso, c.hip, c.upper_leg, c.lower_leg] {
            let s = BoxBody::solid(b.mass, b.size);
            for k in 0..3 {
                assert!(
                    (s.inertia[k] - b.inertia[k]).abs() < 0.01 * b.inertia[k],
                    "{b:?}"
                );
            }
        }
        let [a, b2, c2] = c.foot.semi_axes;
        let m = c.foot.mass / 5.0;
        let e = [
            m * (b2 * b2 + c2 * c2),
            m * (a * a + c2 * c2),
            m * (a * a + b2 * b2),
        ];
        for (ek, ik) in e.iter().zip(c.foot.inertia) {
            assert!((ek - ik).abs() < 1e-12);
        }
        c.validate().unwrap();
    }

    #[test]
    fn toml_round_trip_and_partial_files() {
        let c = BipedConfig::default();
        let back = BipedConfig::from_toml(&c.to_toml()).unwrap();
        assert_eq!(back, c);
        let p = BipedConfig::from_toml("gravity = 1.62\n[joints.hip]\nkp = 100.0\nkd = 13.0\n")
            .unwrap();
        assert_eq!(p.gravity, 1.62);
        assert_eq!(
            p.joints.hip,
            Gains {
                kp: 100.0,
                kd: 13.0
            }
        );
        assert_eq!(p.torso, c.torso);
        // Former fields are refused naming where they went.
        let e = BipedConfig::from_toml("[integrator]\nrtol = 1e-6\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("simulation options"), "{e}");
    }

    #[test]
    fn bad_values_are_named() {
        let e = BipedConfig::from_toml(
            "[torso]\nmass = -3.0\nsize = [0.1, 0.3, 0.1]\ninertia = [0.025, 0.005, 0.025]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("torso.mass = -3"), "{e}");
        let e = BipedConfig::from_toml(
            "[foot]\nmass = 0.2\nsemi_axes = [0.15, 0.075, 0.05]\ninertia = [1.0, 0.001, 0.001]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("foot.inertia"), "{e}");
        let e = BipedConfig::from_toml("gravty = 9.81\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("gravty"), "{e}");
    }
}
