//! Sideways foot placement for 3D walking: at mid-swing, choose the swing leg's splay
//! setpoint from a linear-inverted-pendulum (LIP) prediction of the centre of mass's
//! sideways motion.
//!
//! The LIP in the frontal plane: `y'' = w^2 (y - p)` about the stance foot's `y = p`, with
//! `w = sqrt(g / h)` and `h` the centre of mass's height. Over a time `T` from `(y0, v0)`:
//! `y = p + (y0 - p) cosh(wT) + v0/w sinh(wT)`, `v = w (y0 - p) sinh(wT) + v0 cosh(wT)`.

use serde::{Deserialize, Serialize};
use strider_biped::sim::Probe;
use strider_biped::{Biped, Joint, Side};

use crate::controller::Touchdown;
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
    Predictor {
        /// Desired centre-of-mass y at the end of the next step (m, world).
        y_desired: f64,
    },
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
}

/// Centre of mass and its velocity (world) from a probe's kinematics.
pub fn com_state(probe: &Probe) -> ([f64; 3], [f64; 3]) {
    let m = &probe.biped.model;
    let (mut c, mut v, mut total) = (nalgebra::Vector3::zeros(), nalgebra::Vector3::zeros(), 0.0);
    for i in 0..m.nbodies() {
        let inr = &m.inertias[i];
        let pose = &probe.data.o_m_i[i];
        let tw = &probe.data.v[i];
        c += inr.mass * pose.act_point(&inr.lever);
        v += inr.mass * (pose.rotation * (tw.linear + tw.angular.cross(&inr.lever)));
        total += inr.mass;
    }
    ((c / total).into(), (v / total).into())
}

fn lip(y0: f64, v0: f64, p: f64, w: f64, t: f64) -> (f64, f64) {
    let (ch, sh) = ((w * t).cosh(), (w * t).sinh());
    (p + (y0 - p) * ch + v0 / w * sh, w * (y0 - p) * sh + v0 * ch)
}

impl Placement {
    /// Whether the rule acts continuously (through [`Placement::continuous_setpoint`])
    /// rather than once at mid-swing.
    pub fn is_continuous(&self) -> bool {
        matches!(self, Placement::SymmetryContinuous { .. })
    }

    /// The swing splay setpoint of a continuous rule at this instant (rad).
    pub fn continuous_setpoint(&self, probe: &Probe, swing: Side, params: &WalkParams) -> f64 {
        match *self {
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
        last: Option<&Touchdown>,
        params: &WalkParams,
    ) -> Option<(f64, f64)> {
        if matches!(
            self,
            Placement::Fixed | Placement::SymmetryContinuous { .. }
        ) {
            return None;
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
            | Placement::SymmetryContinuous { .. } => return None,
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
        let hip = probe.data.o_m_i[Biped::foot_body(swing) - 3].translation;
        let legs = probe.biped.config.upper_leg_length + probe.biped.config.lower_leg_length;
        let r = probe.torso_rotation();
        let roll = r[(2, 1)].atan2(r[(1, 1)]);
        let s = ((p - hip.y) / legs).clamp(-0.9, 0.9);
        let splay = swing.sign() * (s.asin() - roll);
        let _ = (Joint::Splay, params);
        Some((splay.clamp(-0.6, 0.6), y_end))
    }
}
