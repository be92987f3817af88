//! Where a step is cut and in which coordinates: the section event ([`SectionEvent`]:
//! the touchdown that begins state 1, or the mid-stance pass that begins state 2), the
//! state there ([`GaitState`]: the continuous state with the submodel mode and the splay
//! setpoints that go with it), and the section's coordinates ([`Section`]):
//!
//! - [`Section::World`] (27, the 2D gait's): torso `y, z` (the forward position `x` is
//!   dropped: walking is invariant under it, so it would be a unit multiplier), the torso
//!   orientation as a rotation vector (3), the 8 joint angles and the 14 velocities.
//!   Mirroring flips `y`, so the sideways translation invariance shows up as a multiplier
//!   of -1, not 1.
//! - [`Section::Heading`] (26, for 3D): torso `z`, the torso's roll, pitch and yaw (ZYX
//!   Euler angles: `R = Rz(yaw) Ry(pitch) Rx(roll)`), the joint angles and the velocities.
//!   Both horizontal positions are dropped (the floor is flat and friction depends on slip
//!   velocity only, so nothing depends on them). With `free_heading` (no aligner), the yaw
//!   is a symmetry too: every state is first turned about the vertical so its yaw is zero,
//!   and the walker's heading drops out of the map (its column and row are zero). The
//!   velocities are body-frame twists and do not change under that turn.
//!
//! The step map (`strider_gait`) and the step-to-step controllers ([`crate::lqr`]) read
//! states in these coordinates; a walk can start from a [`GaitState`].

use nalgebra::{DVector, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use strider_biped::layout::y as state;
use strider_biped::{Mode, NV, NY};

/// Dimension of the step map's [`Section::World`] coordinates.
pub const MAP_DIM: usize = 27;

/// Dimension of the step map's [`Section::Heading`] coordinates.
pub const HEADING_DIM: usize = 26;

/// Where the step map's Poincaré section lies: at the touchdown that begins state 1, or at
/// the mid-stance pass that begins state 2 (the swing ankle passing the stance ankle,
/// where the simple walker's symmetry controller decides).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SectionEvent {
    /// Swing-foot touchdown (state 1 begins).
    #[default]
    Touchdown,
    /// Mid-stance pass (state 2 begins).
    Pass,
}

/// Coordinates of the step map (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Section {
    /// Torso `y, z`, rotation vector, joints, velocities (27).
    #[default]
    World,
    /// Torso `z`, roll, pitch, yaw, joints, velocities (26); with `free_heading` the yaw
    /// is turned to zero (use it when the aligner is off, which is what anchors the yaw).
    Heading {
        /// Quotient out the heading (aligner off).
        free_heading: bool,
    },
}

impl Section {
    /// Index of the yaw in [`Section::Heading`] coordinates.
    pub const YAW: usize = 3;

    /// Number of coordinates.
    pub fn dim(self) -> usize {
        match self {
            Section::World => MAP_DIM,
            Section::Heading { .. } => HEADING_DIM,
        }
    }

    /// The coordinates that are velocities (the rest are positions and angles).
    pub fn rates(self) -> std::ops::Range<usize> {
        let n = self.dim();
        n - NV..n
    }

    /// Coordinates of a full state `[q; v]`.
    pub fn coords(self, y: &[f64]) -> DVector<f64> {
        match self {
            Section::World => to_map(y),
            Section::Heading { free_heading } => {
                let mut r = DVector::zeros(HEADING_DIM);
                r[0] = y[state::TORSO_HEIGHT];
                let (roll, pitch, yaw) = strider_biped::torso_orientation(y).euler_angles();
                r[1] = roll;
                r[2] = pitch;
                r[Self::YAW] = if free_heading { 0.0 } else { yaw };
                copy_joints_and_rates(y, &mut r.as_mut_slice()[4..]);
                r
            }
        }
    }

    /// Full state (torso `x = 0`, and `y = 0` for [`Section::Heading`]) from coordinates.
    pub fn state(self, r: &DVector<f64>) -> Vec<f64> {
        match self {
            Section::World => from_map(r),
            Section::Heading { .. } => {
                let mut y = vec![0.0; NY];
                y[state::TORSO_HEIGHT] = r[0];
                set_quaternion(&mut y, UnitQuaternion::from_euler_angles(r[1], r[2], r[3]));
                set_joints_and_rates(&r.as_slice()[4..], &mut y);
                y
            }
        }
    }
}

/// A state at a state-1 touchdown: continuous state and the discrete state that goes
/// with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaitState {
    /// `[q; v]` (29), torso `x = 0`.
    pub y: Vec<f64>,
    /// Submodel mode at the touchdown (after the controller's switch).
    pub mode: Mode,
    /// The controller's splay setpoints, left then right.
    pub splay: [f64; 2],
}

/// The joint angles and the velocities of `y` into `r` (8 + 14), the coordinates' tail.
fn copy_joints_and_rates(y: &[f64], r: &mut [f64]) {
    r[..8].copy_from_slice(&y[state::JOINTS]);
    r[8..8 + NV].copy_from_slice(&y[state::V]);
}

/// The inverse of [`copy_joints_and_rates`].
fn set_joints_and_rates(r: &[f64], y: &mut [f64]) {
    y[state::JOINTS].copy_from_slice(&r[..8]);
    y[state::V].copy_from_slice(&r[8..8 + NV]);
}

/// Stores a torso orientation in `y`'s quaternion block (`x, y, z, w`).
fn set_quaternion(y: &mut [f64], q: UnitQuaternion<f64>) {
    y[state::TORSO_QUATERNION].copy_from_slice(&[q.i, q.j, q.k, q.w]);
}

/// Map coordinates ([`Section::World`]) of a full state.
pub fn to_map(y: &[f64]) -> DVector<f64> {
    let mut r = DVector::zeros(MAP_DIM);
    r[0] = y[1];
    r[1] = y[state::TORSO_HEIGHT];
    let rv = strider_biped::torso_orientation(y).scaled_axis();
    r[2] = rv.x;
    r[3] = rv.y;
    r[4] = rv.z;
    copy_joints_and_rates(y, &mut r.as_mut_slice()[5..]);
    r
}

/// Full state (torso `x = 0`) from map coordinates ([`Section::World`]).
pub fn from_map(r: &DVector<f64>) -> Vec<f64> {
    let mut y = vec![0.0; NY];
    y[1] = r[0];
    y[state::TORSO_HEIGHT] = r[1];
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(r[2], r[3], r[4]));
    set_quaternion(&mut y, q);
    set_joints_and_rates(&r.as_slice()[5..], &mut y);
    y
}
