//! Joint submodels (thesis §2.4.1) and the aligner (§2.4.3): small parts a controller
//! switches per step. All torques are joint torques (N m) acting positively along the
//! joint's axis (see the crate docs for the signs).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use strider_contact::FloorSwitch;

use crate::{AlignerParams, Gains};

/// What drives one joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Drive {
    /// No actuator: the joint swings freely (end stops still act on the knees).
    Passive,
    /// A PD actuator `tau = kp (setpoint - q) - kd q_dot` (thesis form: damping on the rate,
    /// not on the error's rate, so a moving setpoint adds no derivative kick).
    Pd {
        /// Setpoint (rad).
        setpoint: f64,
        /// Gains.
        gains: Gains,
    },
    /// Ankle balance ("ankle strategy"): `tau = kp (pitch - setpoint) + kd pitch_rate` from
    /// the torso's pitch in the world (rotation about y, > 0 leaning forward), so a forward
    /// lean points the toes down and pushes the body back. Only meaningful on an ankle.
    Balance {
        /// Torso pitch to hold (rad).
        setpoint: f64,
        /// Gains on the pitch error and rate.
        gains: Gains,
    },
    /// Knee fix / joint hold: a stiff PD holding the joint at `angle` (captured when the
    /// hold was switched on).
    Hold {
        /// The held angle (rad).
        angle: f64,
        /// Gains.
        gains: Gains,
    },
}

impl Drive {
    /// The drive's torque at angle `q` and rate `qd`, for torso pitch `pitch` and pitch rate
    /// `pitch_rate` (world, rad and rad/s; used by [`Drive::Balance`] only).
    pub fn torque(&self, q: f64, qd: f64, pitch: f64, pitch_rate: f64) -> f64 {
        match *self {
            Drive::Passive => 0.0,
            Drive::Balance { setpoint, gains } => {
                gains.kp * (pitch - setpoint) + gains.kd * pitch_rate
            }
            Drive::Pd { setpoint, gains } => gains.kp * (setpoint - q) - gains.kd * qd,
            Drive::Hold { angle, gains } => gains.kp * (angle - q) - gains.kd * qd,
        }
    }
}

/// The knee lock: unlocked the knee swings freely within its end stops; locked it still
/// swings freely until it reaches full extension (`knee = 0`), then it is held there until
/// unlocked. Engagement is a located event (the knee angle crossing 0 downward).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KneeLock {
    /// The controller asks for the lock.
    pub locked: bool,
    /// The lock holds the knee now.
    pub engaged: bool,
}

impl KneeLock {
    /// Asks for the lock (or releases it). Engages at once if the knee is already at or past
    /// full extension.
    pub fn request(&mut self, locked: bool, knee: f64) {
        self.locked = locked;
        self.engaged = locked && (self.engaged || knee <= 0.0);
    }

    /// Torque of the engaged lock (zero when not engaged).
    pub fn torque(&self, gains: Gains, q: f64, qd: f64) -> f64 {
        if self.engaged {
            -gains.kp * q - gains.kd * qd
        } else {
            0.0
        }
    }
}

/// Penetration of an end stop (rad) at which its damping reaches the stop's `kd`.
pub const END_STOP_DAMPING_DEPTH: f64 = 0.01;

/// One-sided end stops pushing a joint back into `[lo, hi]`, in the Hunt–Crossley form of
/// the floor: with `delta` the depth past the stop, `tau = kp delta + (kd / delta0) delta
/// (-q_dot_into_stop)`, clamped so it never pulls (`delta0` =
/// [`END_STOP_DAMPING_DEPTH`]). The damping grows with the depth, so the torque is
/// continuous when the joint arrives at the stop with speed; a plain `kp delta - kd q_dot`
/// would jump by `kd |q_dot|` there, which an error-controlled integrator can only cross
/// with vanishing steps.
pub fn end_stop_torque(range: [f64; 2], gains: Gains, q: f64, qd: f64) -> f64 {
    let [lo, hi] = range;
    let lambda = gains.kd / END_STOP_DAMPING_DEPTH;
    if q < lo {
        let d = lo - q;
        (d * (gains.kp - lambda * qd)).max(0.0)
    } else if q > hi {
        let d = q - hi;
        -(d * (gains.kp + lambda * qd)).max(0.0)
    } else {
        0.0
    }
}

/// The aligner's torque on the torso (world frame, N m), for torso rotation `rotation`
/// (torso-to-world) and world angular velocity `omega`.
///
/// With `r` the torso's y-axis in the world and `s = e_y`: `e = r x s` and the damping acts
/// on `r x (omega x r)`, the part of `omega` perpendicular to `r` (the rate at which `r`
/// turns). The note calls that term `e_dot`, but it is not the time derivative of `e`: near
/// alignment `de/dt = (omega x r) x s ≈ -r x (omega x r)`, so damping the literal `de/dt`
/// with `-kd` would *feed energy in*. Rotation about `r` (the torso's pitch) stays free.
pub fn aligner_torque(
    params: AlignerParams,
    rotation: &Matrix3<f64>,
    omega: &Vector3<f64>,
) -> Vector3<f64> {
    if params.kp == 0.0 && params.kd == 0.0 {
        return Vector3::zeros();
    }
    let r: Vector3<f64> = rotation.column(1).into();
    let e = r.cross(&Vector3::y());
    let omega_perp = r.cross(&omega.cross(&r));
    e * params.kp - omega_perp * params.kd
}

/// The discrete state of the biped's submodels: what each joint's actuator does, the knee
/// locks, the per-foot floor switches and the aligner. Changed between integration
/// segments by a controller or by located events, never inside the right-hand side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Drive of each joint, in [`crate::JOINT_NAMES`] order.
    pub drives: [Drive; 8],
    /// Knee locks, left then right.
    pub knee_locks: [KneeLock; 2],
    /// Floor switches, left foot then right foot.
    pub floors: [FloorSwitch; 2],
    /// Aligner gains.
    pub aligner: AlignerParams,
}

impl Default for Mode {
    /// All joints passive, knees unlocked, both floors on, aligner off.
    fn default() -> Self {
        Mode {
            drives: [Drive::Passive; 8],
            knee_locks: [KneeLock::default(); 2],
            floors: [FloorSwitch::on(); 2],
            aligner: AlignerParams::OFF,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn end_stops_push_back_and_never_pull() {
        let g = Gains { kp: 1e4, kd: 100.0 };
        assert!(end_stop_torque([0.0, 1.6], g, -0.01, 0.0) > 0.0);
        assert!(end_stop_torque([0.0, 1.6], g, 1.61, 0.0) < 0.0);
        assert_eq!(end_stop_torque([0.0, 1.6], g, 0.5, -3.0), 0.0);
        // Leaving the stop fast: the damper would pull, so the torque is clamped.
        assert_eq!(end_stop_torque([0.0, 1.6], g, -1e-4, 10.0), 0.0);
        // Arriving fast: continuous at the stop (no jump of kd |q_dot|).
        let tiny = end_stop_torque([0.0, 1.6], g, -1e-12, -5.0);
        assert!(tiny > 0.0 && tiny < 1e-6, "{tiny}");
        // At the damping depth the damping is kd.
        let d = END_STOP_DAMPING_DEPTH;
        let slope =
            end_stop_torque([0.0, 1.6], g, -d, -1.0) - end_stop_torque([0.0, 1.6], g, -d, 0.0);
        assert!((slope - g.kd).abs() < 1e-9, "{slope}");
    }

    #[test]
    fn knee_lock_engages_only_at_extension() {
        let mut k = KneeLock::default();
        k.request(true, 0.3);
        assert!(k.locked && !k.engaged);
        k.request(true, -1e-6);
        assert!(k.engaged);
        k.request(false, -1e-6);
        assert!(!k.engaged);
    }

    #[test]
    fn aligner_restores_roll_and_yaw_but_not_pitch() {
        let p = AlignerParams::WALK_2D;
        // Rolled about x by 0.1: the torque rolls it back (negative about x).
        let r = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1).into_inner();
        let t = aligner_torque(p, &r, &Vector3::zeros());
        assert!(t.x < 0.0 && t.y.abs() < 1e-12);
        // Yawed about z: restoring torque about z.
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.2).into_inner();
        assert!(aligner_torque(p, &r, &Vector3::zeros()).z < 0.0);
        // Pitched about y: no torque, and a pitch rate is not damped.
        let r = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.7).into_inner();
        let t = aligner_torque(p, &r, &Vector3::new(0.0, 2.0, 0.0));
        assert!(t.norm() < 1e-12, "{t}");
        // The damping term dissipates: torque . omega < 0 for a pure roll rate at alignment.
        let w = Vector3::new(1.0, 0.0, 0.3);
        assert!(aligner_torque(p, &Matrix3::identity(), &w).dot(&w) < 0.0);
    }
}
