//! What a controller of the biped sees and does: a [`Probe`] of the biped at one instant
//! (state, kinematics, the floor's reports per foot) and the [`Supervisor`] trait (event
//! functions of its own, continuous joint torques, mode changes at its events).

use std::ops::ControlFlow;

use nalgebra::Vector4;
use strider_contact::{ContactForce, ContactPoint};
pub use strider_stiff::Crossing;

use crate::model::{Biped, Side};
use crate::submodels::Mode;

/// The floor's action on one foot at one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FootReport {
    /// Whether the foot's floor is on.
    pub floor_on: bool,
    /// The foot's lowest point and its material velocity (world frame).
    pub contact: Option<ContactPoint>,
    /// The reaction (zero when off or not touching).
    pub force: ContactForce,
}

/// What a controller sees of the biped at one instant: the (normalised) state, the
/// kinematics of every body (`data`, after forward kinematics) and the floor's reports.
pub struct Probe<'a> {
    /// The biped.
    pub biped: &'a Biped,
    /// Time (s).
    pub t: f64,
    /// Configuration (15), quaternion normalised.
    pub q: &'a [f64],
    /// Velocity (14).
    pub v: &'a [f64],
    /// Multibody kinematics: `data.o_m_i[i]` world poses, `data.v[i]` body twists.
    pub data: &'a strider_multibody::Data,
    /// Floor reports, left then right.
    pub feet: &'a [FootReport; 2],
}

impl Probe<'_> {
    /// World position of `side`'s ankle (the foot's centre) (m).
    pub fn ankle(&self, side: Side) -> nalgebra::Vector3<f64> {
        self.data.o_m_i[Biped::foot_body(side)].translation
    }

    /// World position of the torso's centre (m).
    pub fn torso_position(&self) -> nalgebra::Vector3<f64> {
        self.data.o_m_i[0].translation
    }

    /// World velocity of the torso's centre (m/s).
    pub fn torso_velocity(&self) -> nalgebra::Vector3<f64> {
        self.data.o_m_i[0].rotation * self.data.v[0].linear
    }

    /// World angular velocity of the torso (rad/s).
    pub fn torso_angular_velocity(&self) -> nalgebra::Vector3<f64> {
        self.data.o_m_i[0].rotation * self.data.v[0].angular
    }

    /// World rotation of the torso (torso-to-world).
    pub fn torso_rotation(&self) -> nalgebra::Matrix3<f64> {
        self.data.o_m_i[0].rotation
    }

    /// Joint angle `j` (rad).
    pub fn joint(&self, j: usize) -> f64 {
        self.q[Biped::q_index(j)]
    }

    /// Joint rate `j` (rad/s).
    pub fn joint_rate(&self, j: usize) -> f64 {
        self.v[Biped::v_index(j)]
    }
}

/// A controller that acts on the simulation: event functions of its own (located like the
/// model's), continuous joint torques inside the right-hand side, and mode changes at its
/// events. Its methods other than `on_event` take `&self`: the integrator evaluates them
/// many times per step and they must not change anything.
pub trait Supervisor {
    /// Number of event functions.
    fn n_events(&self) -> usize {
        0
    }
    /// Writes the event functions (continuous in the state) into `out`.
    fn events(&self, probe: &Probe, out: &mut [f64]) {
        let _ = (probe, out);
    }
    /// Which crossings of event `index` count.
    fn event_direction(&self, index: usize) -> Crossing {
        let _ = index;
        Crossing::Both
    }
    /// Writes continuous joint torques (N m, joint order; `tau` is zero on entry), added to
    /// the submodels' torques and counted as actuator torques.
    fn torques(&self, probe: &Probe, tau: &mut [f64; 8]) {
        let _ = (probe, tau);
    }
    /// Called at a located crossing of event `index`; may change `mode`. `Break` ends the
    /// current [`crate::Simulation::advance_with`] call with [`crate::SimEnd::Stopped`]
    /// naming `index`.
    fn on_event(&mut self, index: usize, probe: &Probe, mode: &mut Mode) -> ControlFlow<()> {
        let _ = (index, probe, mode);
        ControlFlow::Continue(())
    }
}

/// The supervisor that does nothing.
pub struct NoSupervisor;
impl Supervisor for NoSupervisor {}

/// A rigid or hybrid floor's contact rows (normal, x, y, spin; see [`crate::constrained`])
/// at the last evaluation, per foot (left, right).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstraintReport {
    /// Contact force rows `λ` (N, N, N, N m); zero in flight.
    pub lambda: [Vector4<f64>; 2],
    /// Row velocities `u`.
    pub u: [Vector4<f64>; 2],
    /// Support-point heights (m).
    pub h: [f64; 2],
    /// Contact-space accelerations of the rows after the solve.
    pub acc: [Vector4<f64>; 2],
}
