//! The biped's state layout, owned here so no other crate counts indices (Pinocchio's
//! `idx_q` / `idx_v` habit): named blocks of `q` (15), `v` (14) and `y = [q; v]` (29), the
//! bodies of each leg, and the left-right mirror maps of a state and of a [`Mode`].
//!
//! ```text
//! q: [ torso position (world) 0..3 | torso quaternion x y z w 3..7 | joints 7..15 ]
//! v: [ torso linear (torso frame) 0..3 | torso angular (torso frame) 3..6 | joint rates 6..14 ]
//! joints (and rates): [ left hip, splay, knee, ankle | right hip, splay, knee, ankle ]
//! bodies: [ torso | left hip, upper leg, lower leg, foot | right hip, upper leg, lower leg, foot ]
//! ```

use std::ops::{Range, RangeInclusive};

use crate::submodels::Mode;

/// Number of configuration coordinates: torso position (3) + quaternion (4) + 8 joints.
pub const NQ: usize = 15;
/// Number of velocity coordinates: torso twist (6) + 8 joint rates.
pub const NV: usize = 14;

/// Body names, in the multibody tree's order (used in CLI output, CSV and exports alike).
pub const BODY_NAMES: [&str; 9] = [
    "torso",
    "left_hip",
    "left_upper_leg",
    "left_lower_leg",
    "left_foot",
    "right_hip",
    "right_upper_leg",
    "right_lower_leg",
    "right_foot",
];

/// Joint names, in the order of the generalized coordinates after the torso's.
pub const JOINT_NAMES: [&str; 8] = [
    "left_hip",
    "left_splay",
    "left_knee",
    "left_ankle",
    "right_hip",
    "right_splay",
    "right_knee",
    "right_ankle",
];

/// The torso's orientation (torso-to-world) from a configuration `q` (at least 7 entries),
/// whose quaternion is stored `x, y, z, w` at `q[3..7]` (nalgebra's constructor takes
/// `w` first: this is the one place that reorders it). Normalised.
pub fn torso_orientation(q: &[f64]) -> nalgebra::UnitQuaternion<f64> {
    nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]))
}

/// A side of the biped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The left leg (`+y`).
    Left,
    /// The right leg (`-y`).
    Right,
}

impl Side {
    /// Both sides, left first.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// `+1` for left, `-1` for right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// 0 for left, 1 for right.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// A joint of one leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Joint {
    /// Hip (pitch), axis torso y.
    Hip,
    /// Splay (roll), axis `side * x`.
    Splay,
    /// Knee, axis y.
    Knee,
    /// Ankle, axis y.
    Ankle,
}

impl Joint {
    /// Index of this joint of `side` among the 8 joints (0..8).
    pub fn of(self, side: Side) -> usize {
        4 * side.index()
            + match self {
                Joint::Hip => 0,
                Joint::Splay => 1,
                Joint::Knee => 2,
                Joint::Ankle => 3,
            }
    }
}

/// Dimension of the ODE state `y = [q; v]`.
pub const NY: usize = NQ + NV;

/// Blocks of the configuration `q`.
pub mod q {
    use std::ops::Range;
    /// Torso position in the world (m).
    pub const TORSO_POSITION: Range<usize> = 0..3;
    /// Torso orientation quaternion, stored `x, y, z, w`.
    pub const TORSO_QUATERNION: Range<usize> = 3..7;
    /// The 8 joint angles, in [`crate::JOINT_NAMES`] order (rad).
    pub const JOINTS: Range<usize> = 7..15;
}

/// Blocks of the velocity `v`.
pub mod v {
    use std::ops::Range;
    /// Torso linear velocity in the torso frame (m/s).
    pub const TORSO_LINEAR: Range<usize> = 0..3;
    /// Torso angular velocity in the torso frame (rad/s).
    pub const TORSO_ANGULAR: Range<usize> = 3..6;
    /// The 8 joint rates (rad/s).
    pub const JOINTS: Range<usize> = 6..14;
}

/// Blocks of `y = [q; v]`.
pub mod y {
    use std::ops::Range;

    use super::NQ;
    /// The configuration.
    pub const Q: Range<usize> = 0..NQ;
    /// The velocity.
    pub const V: Range<usize> = NQ..NQ + super::NV;
    /// Torso position (world, m): `x`, `y`, `z`.
    pub const TORSO_POSITION: Range<usize> = 0..3;
    /// Torso height (world z, m).
    pub const TORSO_HEIGHT: usize = 2;
    /// Torso quaternion `x, y, z, w`.
    pub const TORSO_QUATERNION: Range<usize> = 3..7;
    /// Joint angles.
    pub const JOINTS: Range<usize> = 7..15;
    /// Torso linear velocity (torso frame).
    pub const TORSO_LINEAR: Range<usize> = NQ..NQ + 3;
    /// Torso angular velocity (torso frame).
    pub const TORSO_ANGULAR: Range<usize> = NQ + 3..NQ + 6;
    /// Joint rates.
    pub const JOINT_RATES: Range<usize> = NQ + 6..NQ + 14;
}

/// Joint indices (0..8) of `side`'s leg: hip, splay, knee, ankle.
pub fn leg_joints(side: Side) -> Range<usize> {
    4 * side.index()..4 * side.index() + 4
}

/// Body index of `side`'s hip (the body between the hip and splay joints).
pub fn hip_body(side: Side) -> usize {
    1 + 4 * side.index()
}

/// Body index of `side`'s foot.
pub fn foot_body(side: Side) -> usize {
    4 + 4 * side.index()
}

/// Body indices of `side`'s leg below the splay joint: upper leg, lower leg, foot (the
/// bodies a swing-leg law moves).
pub fn leg_links(side: Side) -> RangeInclusive<usize> {
    hip_body(side) + 1..=foot_body(side)
}

/// The left-right mirror image (reflection through the torso's x-z plane at world
/// `y = 0`) of a full state `y = [q; v]`: the legs swap, world `y` and the torso's roll and
/// yaw change sign. Panics if `y` is shorter than [`NY`].
pub fn mirror_state(y: &[f64]) -> Vec<f64> {
    let mut m = y.to_vec();
    m[1] = -y[1];
    // A reflection maps a rotation's axis as a pseudo-vector: (ax, ay, az) -> (-ax, ay, -az).
    let quat = y::TORSO_QUATERNION.start;
    m[quat] = -y[quat];
    m[quat + 2] = -y[quat + 2];
    swap_legs(&mut m[y::JOINTS], &y[y::JOINTS]);
    let lin = y::TORSO_LINEAR.start;
    let ang = y::TORSO_ANGULAR.start;
    m[lin + 1] = -y[lin + 1];
    m[ang] = -y[ang];
    m[ang + 2] = -y[ang + 2];
    swap_legs(&mut m[y::JOINT_RATES], &y[y::JOINT_RATES]);
    m
}

/// Writes `joints` (8, left leg then right) into `out` with the legs swapped.
fn swap_legs(out: &mut [f64], joints: &[f64]) {
    let (l, r) = (leg_joints(Side::Left), leg_joints(Side::Right));
    out[l.clone()].copy_from_slice(&joints[r.clone()]);
    out[r].copy_from_slice(&joints[l]);
}

/// The mirror image of a [`Mode`]: each leg's drives, knee lock and floor switch become the
/// other leg's.
pub fn mirror_mode(mode: &Mode) -> Mode {
    let mut m = *mode;
    let (l, r) = (leg_joints(Side::Left), leg_joints(Side::Right));
    m.drives[l.clone()].copy_from_slice(&mode.drives[r.clone()]);
    m.drives[r].copy_from_slice(&mode.drives[l]);
    m.knee_locks = [mode.knee_locks[1], mode.knee_locks[0]];
    m.floors = [mode.floors[1], mode.floors[0]];
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Biped;
    use crate::BipedConfig;

    #[test]
    fn blocks_tile_the_state_and_name_the_right_bodies() {
        assert_eq!(q::JOINTS.end, NQ);
        assert_eq!(v::JOINTS.end, NV);
        assert_eq!(y::JOINT_RATES.end, NY);
        for side in Side::BOTH {
            let name = if side == Side::Left { "left" } else { "right" };
            assert_eq!(BODY_NAMES[hip_body(side)], format!("{name}_hip"));
            assert_eq!(BODY_NAMES[foot_body(side)], format!("{name}_foot"));
            assert_eq!(leg_links(side).count(), 3);
            for j in [Joint::Hip, Joint::Splay, Joint::Knee, Joint::Ankle] {
                assert!(leg_joints(side).contains(&j.of(side)));
                assert_eq!(Biped::q_index(j.of(side)), q::JOINTS.start + j.of(side));
            }
        }
        let b = Biped::new(BipedConfig::default()).unwrap();
        assert_eq!(b.model.nbodies(), 1 + 2 * 4);
    }

    #[test]
    fn mirroring_twice_is_the_identity_and_swaps_the_legs() {
        let y: Vec<f64> = (0..NY).map(|i| 0.1 * i as f64 - 1.0).collect();
        let m = mirror_state(&y);
        assert_eq!(mirror_state(&m), y);
        let (l, r) = (Joint::Knee.of(Side::Left), Joint::Knee.of(Side::Right));
        assert_eq!(m[y::JOINTS.start + l], y[y::JOINTS.start + r]);
        assert_eq!(m[y::JOINT_RATES.start + r], y[y::JOINT_RATES.start + l]);
        assert_eq!(m[1], -y[1]);
        let mut mode = Mode::default();
        mode.knee_locks[0].locked = true;
        mode.floors[1].active = false;
        let mm = mirror_mode(&mode);
        assert!(mm.knee_locks[1].locked && !mm.floors[0].active);
        assert_eq!(mirror_mode(&mm), mode);
    }
}
