//! Sideways foot placement for 3D walking: at mid-swing, choose the swing leg's splay
//! setpoint from a linear-inverted-pendulum (LIP) prediction of the centre of mass's
//! sideways motion.
//!
//! The LIP in the frontal plane: `y'' = w^2 (y - p)` about the stance foot's `y = p`, with
//! `w = sqrt(g / h)` and `h` the centre of mass's height. Over a time `T` from `(y0, v0)`:
//! `y = p + (y0 - p) cosh(wT) + v0/w sinh(wT)`, `v = w (y0 - p) sinh(wT) + v0 cosh(wT)`.

use serde::{Deserialize, Serialize};
use strider_biped::layout::{hip_body, leg_links};
use strider_biped::sim::Probe;
use strider_biped::{Joint, Side};
use strider_multibody::center_of_mass_state;

use crate::events::Footfall;
use crate::params::WalkParams;

/// How the swing foot's sideways position is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Placement {
    /// No controller: the splay setpoints stay at [`WalkParams::splay`].
    Fixed,
    /// The thesis' trajectory prediction (§2.6): predict the centre of mass's state at the
    /// end of this step, then place the foot so that the *next* step ends with the centre
    /// of mass at `y_desired`.
    ///
    /// Kept bit-identical to its first implementation (the tables in docs/biped.md were
    /// made with it); it has the faults listed at [`PredictorParams`] and equals
    /// `Placement::PredictorWith(PredictorParams { y_desired, ..Default::default() })`.
    Predictor {
        /// Desired centre-of-mass y at the end of the next step (m, world).
        y_desired: f64,
    },
    /// The thesis' trajectory prediction with its modelling choices exposed (and the
    /// faults of [`Placement::Predictor`] fixable): see [`PredictorParams`].
    PredictorWith(PredictorParams),
    /// Beyond the thesis, the simple walker's lesson: place the foot so the sideways
    /// velocity of the centre of mass is zero at mid-stance of the next step, which makes
    /// that step symmetric. `gain` scales a correction of the walking line's drift
    /// `(y - y_line)` (0 = pure symmetry; the line is then neutral, as for the simple walker).
    Symmetry {
        /// Walking line (m, world y).
        y_line: f64,
        /// Position-correction gain (1/s^0; 0 disables).
        gain: f64,
    },
    /// The symmetry rule in its linear form, as the simple walker's linear controller: at
    /// mid-stance (the ankles passing) a symmetric step has zero sideways velocity of the
    /// centre of mass; whatever velocity `v` there is, the swing foot is placed further
    /// out on the side it moves to: `splay_swing = nominal + gain * side_swing * v +
    /// position_gain * side_swing * (y - y_line)`.
    SymmetryLinear {
        /// Splay change per sideways velocity (rad per m/s).
        gain: f64,
        /// Splay change per sideways offset from the walking line (rad per m).
        position_gain: f64,
        /// Walking line (m, world y).
        y_line: f64,
    },
    /// The same linear rule applied continuously through the swing (the swing splay's
    /// setpoint follows the centre of mass's sideways state at every instant), so a
    /// disturbance late in the step is still answered by that step's foot placement.
    SymmetryContinuous {
        /// Splay change per sideways velocity (rad per m/s).
        gain: f64,
        /// Splay change per sideways offset from the walking line (rad per m).
        position_gain: f64,
        /// Walking line (m, world y).
        y_line: f64,
    },
    /// Capture point plus a sideways offset: `p = y + v/w + side * offset`.
    CapturePoint {
        /// Offset outward from the capture point (m).
        offset: f64,
    },
    /// Extrapolated centre of mass (Hof's XCoM, the capture point) in the heading frame,
    /// applied continuously through the swing. At every instant the LIP about the stance
    /// foot's contact point predicts the centre of mass at touchdown (`horizon` =
    /// `step_time` minus the time since the last touchdown, at most `max_horizon`); the
    /// swing foot's target is `p = y_td + gain * v_td / w + side_swing * offset` (`gain` = 1:
    /// the capture point). Positions are lateral (world y; the torso's yaw oscillates by up
    /// to +-0.5 rad a step without the aligner, too much to serve as the heading), the
    /// centre of mass leaves the swing leg out (its own motion would feed back into its
    /// torque), and the target becomes a splay through the swing hip's predicted position
    /// and the hip body's actual rotation (torso roll and pitch, hip angle), in closed form.
    /// Experimental: with the aligner below about 50 it does not yet walk (see the report
    /// of `research/src/bin/sweep_xcom.rs`).
    Xcom {
        /// Foot outward of the predicted capture point (m).
        offset: f64,
        /// Weight of the velocity term (1 = capture point).
        gain: f64,
        /// Expected step duration (s).
        step_time: f64,
        /// Longest prediction horizon (s).
        max_horizon: f64,
    },
}

/// Settings of the trajectory predictor, [`Placement::PredictorWith`].
///
/// At mid-swing (the ankles passing) the centre of mass's sideways state `(y, v)` is
/// carried to the end of the step (`step_time` after the step's touchdown) by a model of
/// the stance leg, and the next foot position `p` is the one for which the same model,
/// over one more `step_time`, ends at `y_desired`; the swing splay that reaches `p` is then
/// applied in part: `splay = nominal + gain (splay(p) - nominal)`, clamped to +-0.6 rad.
///
/// The model: `y'' = a (y - p) - k (y - y_rest)`, `a = g/h` (the linear inverted pendulum
/// about the stance foot `p`, `h` the centre of mass's height above it) and `k =
/// aligner_weight K / (m h^2)`, `K = kp_a kp_s / (kp_a + kp_s)` the aligner and the stance
/// splay PD in series, pulling toward `y_rest`, where the stance leg's springs are at rest:
/// taken as where the step began (the leg landed at its setpoint with the torso upright),
/// so for the next step its touchdown point. `aligner_weight` = 0 is the thesis'
/// inverted pendulum.
///
/// `Default` is [`Placement::Predictor`] bit for bit, faults included. Its faults, all
/// fixed by `touchdown_geometry`:
/// - the splay is aimed from the swing hip's position at the decision, though the hip
///   moves with the centre of mass until touchdown (by the predicted `y_end - y`, 2-4 cm
///   in the first step at aligner kp 30-100);
/// - through the torso's roll only, as if the leg hung straight down: the torso's yaw and
///   the swing hip's pitch at touchdown (`-hip_angle`) are left out, and at a yaw `psi`
///   the leg's forward reach (`L sin 0.3` = 0.3 m) moves the foot sideways by
///   `0.3 sin psi` (the torso yaws by up to +-0.5 rad a step at a weak aligner); with the
///   geometry on, the splay comes from the hip body's rotation at the decision with the
///   swing hip turned to its touchdown setpoint, in closed form (as [`Placement::Xcom`]);
/// - before the first touchdown the step's elapsed time is taken as 0.3 s instead of the
///   time since the push start (itself a touchdown at t = 0);
/// - the pendulum pivots about the stance ankle; with the geometry on, about the stance
///   foot's contact point (the heel, in heel walking).
///
/// Besides, its `step_time` of 0.65 s is the 2D gait's; the 3D gait's steps take about
/// 0.9 s (`research/src/bin/diag3d.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PredictorParams {
    /// Desired centre-of-mass y at the end of the next step (m, world).
    pub y_desired: f64,
    /// Step duration the prediction assumes (s): the current step ends `step_time` after
    /// its touchdown, and the next lasts `step_time`.
    pub step_time: f64,
    /// Fraction of the predicted splay change applied (1 = the full prediction).
    pub gain: f64,
    /// Weight of the aligner's pull in the model (0 = the inverted pendulum, 1 = the
    /// aligner and the stance splay PD in series, `kp_a kp_s / (kp_a + kp_s)`: 75 N m/rad
    /// at aligner kp 100 against gravity's `m g h` ~ 60, which makes the sideways motion an
    /// oscillation rather than a fall).
    pub aligner_weight: f64,
    /// Aim the foot from the hip's predicted position and rotation at touchdown (fixes
    /// the faults listed above).
    pub touchdown_geometry: bool,
}

impl Default for PredictorParams {
    fn default() -> Self {
        PredictorParams {
            y_desired: 0.0,
            step_time: 0.65,
            gain: 1.0,
            aligner_weight: 0.0,
            touchdown_geometry: false,
        }
    }
}

/// `(C(t), S(t), C'(t), S'(t))` of the pendulum `y'' = lambda (y - p)`:
/// `y(t) - p = C (y0 - p) + S v0`, `v(t) = C' (y0 - p) + S' v0`.
fn pendulum(lambda: f64, t: f64) -> (f64, f64, f64, f64) {
    if lambda > 1e-9 {
        let w = lambda.sqrt();
        let (ch, sh) = ((w * t).cosh(), (w * t).sinh());
        (ch, sh / w, w * sh, ch)
    } else if lambda < -1e-9 {
        let w = (-lambda).sqrt();
        let (c, s) = ((w * t).cos(), (w * t).sin());
        (c, s / w, -w * s, c)
    } else {
        (1.0, t, 0.0, 1.0)
    }
}

/// Centre of mass and its velocity (world) from a probe's kinematics.
pub fn com_state(probe: &Probe) -> ([f64; 3], [f64; 3]) {
    let (c, v) = center_of_mass_state(&probe.biped.model, probe.data, |_| true);
    (c.into(), v.into())
}

/// Centre of mass and its velocity (world) of every body but `side`'s upper leg, lower leg
/// and foot: what a swing-leg law may feed back without its own motion entering it.
pub fn com_state_without_leg(probe: &Probe, side: Side) -> ([f64; 3], [f64; 3]) {
    let leg = leg_links(side);
    let (c, v) = center_of_mass_state(&probe.biped.model, probe.data, |i| !leg.contains(&i));
    (c.into(), v.into())
}

fn lip(y0: f64, v0: f64, p: f64, w: f64, t: f64) -> (f64, f64) {
    let (ch, sh) = ((w * t).cosh(), (w * t).sinh());
    (p + (y0 - p) * ch + v0 / w * sh, w * (y0 - p) * sh + v0 * ch)
}

impl Placement {
    /// The thesis' trajectory predictor toward the walking line `y = 0`, as first
    /// implemented ([`Placement::Predictor`]).
    pub fn predictor() -> Self {
        Placement::Predictor { y_desired: 0.0 }
    }

    /// The continuous symmetry rule with its tuned gains (from `search3d`; see
    /// docs/biped.md): 1 rad per m/s of sideways velocity, no position term.
    pub fn symmetry() -> Self {
        Placement::SymmetryContinuous {
            gain: 1.0,
            position_gain: 0.0,
            y_line: 0.0,
        }
    }

    /// The capture point with the foot 5 cm outward of it.
    pub fn capture() -> Self {
        Placement::CapturePoint { offset: 0.05 }
    }

    /// The XCoM rule: 1 cm outward of the capture point predicted at touchdown, a 0.8 s
    /// step, a horizon of at most 0.4 s.
    pub fn xcom() -> Self {
        Placement::Xcom {
            offset: 0.01,
            gain: 1.0,
            step_time: 0.8,
            max_horizon: 0.4,
        }
    }

    /// Whether the rule acts continuously (through [`Placement::continuous_setpoint`])
    /// rather than once at mid-swing.
    pub fn is_continuous(&self) -> bool {
        matches!(
            self,
            Placement::SymmetryContinuous { .. } | Placement::Xcom { .. }
        )
    }

    /// The swing splay setpoint of a continuous rule at this instant (rad).
    pub fn continuous_setpoint(&self, probe: &Probe, swing: Side, params: &WalkParams) -> f64 {
        self.continuous_setpoint_after(probe, swing, None, params)
    }

    /// [`Placement::continuous_setpoint`] knowing the touchdown that began the step (the
    /// [`Placement::Xcom`] horizon needs it; without it the step counts from `t = 0`).
    pub fn continuous_setpoint_after(
        &self,
        probe: &Probe,
        swing: Side,
        last: Option<&Footfall>,
        params: &WalkParams,
    ) -> f64 {
        match *self {
            Placement::Xcom {
                offset,
                gain,
                step_time,
                max_horizon,
            } => xcom_splay(
                probe,
                swing,
                last,
                params,
                offset,
                gain,
                step_time,
                max_horizon,
                None,
            ),
            Placement::SymmetryContinuous {
                gain,
                position_gain,
                y_line,
            } => {
                let (com, vcom) = com_state(probe);
                let side = swing.sign();
                (params.splay + side * (gain * vcom[1] + position_gain * (com[1] - y_line)))
                    .clamp(-0.6, 0.6)
            }
            _ => params.splay,
        }
    }

    /// At mid-swing of `swing`: the splay setpoint for the swing leg and the predicted
    /// centre-of-mass y at the end of the current step; `None` keeps the current setpoint.
    pub fn choose(
        &self,
        probe: &Probe,
        swing: Side,
        last: Option<&Footfall>,
        params: &WalkParams,
    ) -> Option<(f64, f64)> {
        if matches!(self, Placement::Fixed) || self.is_continuous() {
            return None;
        }
        if let Placement::PredictorWith(pp) = self {
            return predictor_choose(probe, swing, last, params, pp);
        }
        let stance = swing.other();
        let (com, vcom) = com_state(probe);
        if let Placement::SymmetryLinear {
            gain,
            position_gain,
            y_line,
        } = *self
        {
            let side = swing.sign();
            let splay = params.splay + side * (gain * vcom[1] + position_gain * (com[1] - y_line));
            return Some((splay.clamp(-0.6, 0.6), com[1]));
        }
        let g = probe.biped.config.gravity;
        let h = (com[2] - probe.ankle(stance).z + probe.biped.config.foot.semi_axes[2]).max(0.3);
        let w = (g / h).sqrt();
        // Step duration: the controller's own rhythm, about two hip time constants; the
        // last step's is the better guess once there is one.
        let step_time = 0.65;
        let elapsed = last.map_or(0.3, |td| probe.t - td.t);
        let remaining = (step_time - elapsed).max(0.05);
        let p_stance = probe.ankle(stance).y;
        let (y_end, v_end) = lip(com[1], vcom[1], p_stance, w, remaining);
        let p = match *self {
            Placement::Fixed
            | Placement::SymmetryLinear { .. }
            | Placement::SymmetryContinuous { .. }
            | Placement::Xcom { .. }
            | Placement::PredictorWith(_) => return None,
            Placement::Predictor { y_desired } => {
                let ch = (w * step_time).cosh();
                let sh = (w * step_time).sinh();
                (y_desired - y_end * ch - v_end / w * sh) / (1.0 - ch)
            }
            Placement::Symmetry { y_line, gain } => {
                y_end + v_end / (w * (w * step_time / 2.0).tanh()) + gain * (y_end - y_line)
            }
            Placement::CapturePoint { offset } => y_end + v_end / w + swing.sign() * offset,
        };
        // The splay that puts the ankle at y = p, through the torso's roll.
        let hip = probe.data.o_m_i[hip_body(swing)].translation;
        let legs = probe.biped.config.upper_leg_length + probe.biped.config.lower_leg_length;
        let r = probe.torso_rotation();
        let roll = r[(2, 1)].atan2(r[(1, 1)]);
        let s = ((p - hip.y) / legs).clamp(-0.9, 0.9);
        let splay = swing.sign() * (s.asin() - roll);
        Some((splay.clamp(-0.6, 0.6), y_end))
    }
}

/// The torso's heading (yaw, rad) and its roll about the heading's forward axis (rad, > 0
/// left side up).
pub fn heading_and_roll(probe: &Probe) -> (f64, f64) {
    let r = probe.torso_rotation();
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    let roll = r[(2, 1)].atan2(r[(0, 1)].hypot(r[(1, 1)]));
    (yaw, roll)
}

/// The point the stance foot pivots about: its contact point, or the ankle in the air.
fn pivot(probe: &Probe, stance: Side) -> nalgebra::Vector3<f64> {
    let ankle = probe.ankle(stance);
    probe.feet[stance.index()].contact.map_or(
        nalgebra::Vector3::new(
            ankle.x,
            ankle.y,
            ankle.z - probe.biped.config.foot.semi_axes[2],
        ),
        |c| c.point,
    )
}

/// The splay (rad) that puts `swing`'s straight leg's ankle at `dy` along `lateral` from
/// its hip, with the hip body's current rotation (torso and hip pitch): the reach
/// `A sin s + B cos s = dy` solved in closed form (smooth in its inputs, which a stiff
/// integrator needs of a torque law).
fn splay_for(probe: &Probe, swing: Side, lateral: &nalgebra::Vector3<f64>, dy: f64) -> f64 {
    let rot = probe.data.o_m_i[hip_body(swing)].rotation;
    splay_for_rotation(probe, swing, &rot, lateral, dy)
}

/// [`splay_for`] with the hip body at the rotation `rot` (world).
fn splay_for_rotation(
    probe: &Probe,
    swing: Side,
    rot: &nalgebra::Matrix3<f64>,
    lateral: &nalgebra::Vector3<f64>,
    dy: f64,
) -> f64 {
    let legs = probe.biped.config.upper_leg_length + probe.biped.config.lower_leg_length;
    let side = swing.sign();
    // Multiplied through by `side`: a = L (n . R e_y) > 0 for a level torso, so the branch
    // of the arcsine is the one near zero splay.
    let a = legs * lateral.dot(&(rot * nalgebra::Vector3::y()));
    let b = -side * legs * lateral.dot(&(rot * nalgebra::Vector3::z()));
    let r = a.hypot(b).max(1e-6);
    (side * dy / r).clamp(-0.95, 0.95).asin() - b.atan2(a)
}

#[allow(clippy::too_many_arguments)]
fn xcom_splay(
    probe: &Probe,
    swing: Side,
    last: Option<&Footfall>,
    params: &WalkParams,
    offset: f64,
    gain: f64,
    step_time: f64,
    max_horizon: f64,
    heading: Option<f64>,
) -> f64 {
    let stance = swing.other();
    let yaw = heading.unwrap_or(0.0);
    let lateral = nalgebra::Vector3::new(-yaw.sin(), yaw.cos(), 0.0);
    let (com, vcom) = com_state_without_leg(probe, swing);
    let (com, vcom) = (nalgebra::Vector3::from(com), nalgebra::Vector3::from(vcom));
    let o = pivot(probe, stance);
    let d = lateral.dot(&(com - o));
    let v = lateral.dot(&vcom);
    let h = (com.z - o.z).max(0.3);
    let w = (probe.biped.config.gravity / h).sqrt();
    let elapsed = probe.t - last.map_or(0.0, |td| td.t);
    let tau = (step_time - elapsed).clamp(0.0, max_horizon.max(0.0));
    let (d_td, v_td) = lip(d, v, 0.0, w, tau);
    let side = swing.sign();
    let p = d_td + gain * v_td / w + side * offset;
    let hip = probe.data.o_m_i[hip_body(swing)].translation;
    let hip_td = lateral.dot(&(hip - o)) + (d_td - d);
    let splay = splay_for(probe, swing, &lateral, p - hip_td);
    if splay.is_finite() {
        splay.clamp(-0.6, 0.6)
    } else {
        params.splay
    }
}

/// [`Placement::PredictorWith`]'s decision: the swing splay and the predicted
/// centre-of-mass y at the end of the current step.
fn predictor_choose(
    probe: &Probe,
    swing: Side,
    last: Option<&Footfall>,
    params: &WalkParams,
    pp: &PredictorParams,
) -> Option<(f64, f64)> {
    let stance = swing.other();
    let (com, vcom) = com_state(probe);
    let g = probe.biped.config.gravity;
    let geometry = pp.touchdown_geometry;
    let (p_stance, h) = if geometry {
        let o = pivot(probe, stance);
        (o.y, (com[2] - o.z).max(0.3))
    } else {
        let h = (com[2] - probe.ankle(stance).z + probe.biped.config.foot.semi_axes[2]).max(0.3);
        (probe.ankle(stance).y, h)
    };
    let elapsed = last.map_or(if geometry { probe.t } else { 0.3 }, |td| probe.t - td.t);
    let remaining = (pp.step_time - elapsed).max(0.05);
    let t = pp.step_time;
    let (y_end, p) = if pp.aligner_weight == 0.0 {
        // The inverted pendulum, in the first implementation's arithmetic (so that
        // `Default` is bit-identical).
        let w = (g / h).sqrt();
        let (y_end, v_end) = lip(com[1], vcom[1], p_stance, w, remaining);
        let ch = (w * t).cosh();
        let sh = (w * t).sinh();
        let p = (pp.y_desired - y_end * ch - v_end / w * sh) / (1.0 - ch);
        (y_end, p)
    } else {
        // y'' = a (y - p) - k (y - y_rest): gravity about the foot, and the aligner and
        // stance splay PD in series pulling toward where the stance leg's springs are at
        // rest, taken as where the step began (the leg landed at its setpoint, the torso
        // upright; the push start's torso is at y = 0).
        let (ka, ks) = (params.aligner.kp, params.splay_gains.kp);
        let stiffness = if ka + ks > 0.0 {
            ka * ks / (ka + ks)
        } else {
            0.0
        };
        let mass = probe.biped.config.total_mass();
        let a = g / h;
        let k = pp.aligner_weight * stiffness / (mass * h * h);
        let lambda = a - k;
        let torso_start = last.map_or(0.0, |td| td.torso[1]);
        let y_rest = com[1] - (probe.torso_position().y - torso_start);
        // y(t) = C y0 + S v0 + E c, v(t) = C' y0 + S' v0 + S c, for y'' = lambda y + c.
        let (c, s, cd, sd) = pendulum(lambda, remaining);
        let e = if lambda.abs() > 1e-9 {
            (c - 1.0) / lambda
        } else {
            remaining * remaining / 2.0
        };
        let force = k * y_rest - a * p_stance;
        let y_end = c * com[1] + s * vcom[1] + e * force;
        let v_end = cd * com[1] + sd * vcom[1] + s * force;
        // The next step rests where it lands: y(T) = C y_end + S v_end + E (k y_end - a p).
        let (c, s, _, _) = pendulum(lambda, t);
        let e = if lambda.abs() > 1e-9 {
            (c - 1.0) / lambda
        } else {
            t * t / 2.0
        };
        if (e * a).abs() < 1e-3 {
            // The foot's position hardly moves the end of the next step: keep the nominal.
            return Some((params.splay, y_end));
        }
        let p = (c * y_end + s * v_end + e * k * y_end - pp.y_desired) / (e * a);
        (y_end, p)
    };
    let legs = probe.biped.config.upper_leg_length + probe.biped.config.lower_leg_length;
    let hip_body = &probe.data.o_m_i[hip_body(swing)];
    let full = if geometry {
        // The hip at touchdown: carried with the centre of mass, and rotated to the swing
        // hip's touchdown setpoint.
        let hip_td = hip_body.translation.y + (y_end - com[1]);
        let pitch = -params.hip_angle - probe.joint(Joint::Hip.of(swing));
        let turn = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), pitch);
        let rot = hip_body.rotation * turn.matrix();
        splay_for_rotation(probe, swing, &rot, &nalgebra::Vector3::y(), p - hip_td)
    } else {
        let r = probe.torso_rotation();
        let roll = r[(2, 1)].atan2(r[(1, 1)]);
        let s = ((p - hip_body.translation.y) / legs).clamp(-0.9, 0.9);
        swing.sign() * (s.asin() - roll)
    };
    let splay = if pp.gain == 1.0 {
        full
    } else {
        params.splay + pp.gain * (full - params.splay)
    };
    if splay.is_finite() {
        Some((splay.clamp(-0.6, 0.6), y_end))
    } else {
        Some((params.splay, y_end))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predictor_with_reads_missing_fields_as_the_first_implementation() {
        let p: Placement =
            serde_json::from_str(r#"{"kind": "predictor_with", "gain": 0.5}"#).unwrap();
        assert_eq!(
            p,
            Placement::PredictorWith(PredictorParams {
                gain: 0.5,
                ..Default::default()
            })
        );
        let s = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<Placement>(&s).unwrap(), p);
        assert!(
            serde_json::from_str::<Placement>(r#"{"kind": "predictor_with", "gian": 1}"#).is_err()
        );
    }

    #[test]
    fn pendulum_coefficients_solve_the_linear_model() {
        // y'' = lambda y: C'' = lambda C and S'' = lambda S with C(0) = 1, S'(0) = 1, for
        // every sign of lambda, by central differences.
        for lambda in [10.0, -3.0, 0.0] {
            let (t, dt) = (0.4, 1e-4);
            let c = |t| pendulum(lambda, t).0;
            let s = |t| pendulum(lambda, t).1;
            let dd = |f: &dyn Fn(f64) -> f64| (f(t + dt) - 2.0 * f(t) + f(t - dt)) / (dt * dt);
            assert!((dd(&c) - lambda * c(t)).abs() < 1e-4, "{lambda}");
            assert!((dd(&s) - lambda * s(t)).abs() < 1e-4, "{lambda}");
            let (_, _, cd, sd) = pendulum(lambda, t);
            assert!((cd - (c(t + dt) - c(t - dt)) / (2.0 * dt)).abs() < 1e-6);
            assert!((sd - (s(t + dt) - s(t - dt)) / (2.0 * dt)).abs() < 1e-6);
        }
    }
}
