//! The biped's right-hand side: joint submodels, aligner and floor forces, then the
//! articulated-body forward dynamics.
//!
//! The state vector of the ODE is `y = [q (15); v (14)]` (see the crate docs). The
//! quaternion is renormalised inside the right-hand side and its rate carries a small
//! stabilising term, so `|quat|` stays at 1 to integration tolerance without a projection
//! step that an error-controlled integrator would not see.

use nalgebra::{DVector, Vector3};
use strider_contact::{contact_force, ContactForce, ContactPoint};
use strider_multibody::{aba, forward_kinematics, kinetic_energy, potential_energy, Data, Force};

use crate::model::{Biped, Joint, Side, NQ, NV};
use crate::submodels::{aligner_torque, end_stop_torque, Drive, Mode};
pub use crate::supervisor::FootReport;
use crate::supervisor::{Probe, Supervisor};
use crate::BipedError;

/// Rate (1/s) at which a quaternion norm error decays; slow beside the dynamics, fast beside
/// the drift it corrects.
pub(crate) const QUAT_STABILISATION: f64 = 10.0;

/// Scratch space for evaluating the biped, allocated once (Pinocchio's Data habit).
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Multibody scratch and results.
    pub data: Data,
    pub(crate) q: DVector<f64>,
    pub(crate) v: DVector<f64>,
    pub(crate) tau: DVector<f64>,
    /// External wrenches of the last evaluation, each in its body's frame.
    pub(crate) f_ext: Vec<Force>,
    /// The supervisor's share of `joint_torques` in the last evaluation (N m).
    pub(crate) supervisor_torques: [f64; 8],
    /// Floor reports of the last evaluation, left then right.
    pub feet: [FootReport; 2],
    /// Aligner torque of the last evaluation (world frame, N m).
    pub aligner_torque: Vector3<f64>,
    /// Joint torques of the last evaluation, drives plus locks plus end stops (N m).
    pub joint_torques: [f64; 8],
    /// The actuators' share of `joint_torques`: PD and balance drives and a supervisor's
    /// torques (not holds, locks or end stops, which model mechanics) (N m).
    pub actuator_torques: [f64; 8],
    /// Number of right-hand-side evaluations since creation.
    pub evaluations: u64,
    /// Rigid and hybrid floors: the constraint rows' forces and velocities of the last
    /// evaluation.
    pub constraints: crate::supervisor::ConstraintReport,
    /// Rigid and hybrid floors: `dv/dt` of the last constrained evaluation.
    pub(crate) constrained_acc: DVector<f64>,
    /// Rigid and hybrid floors: contact-space solves since creation.
    pub constraint_solves: u64,
}

/// The result of one forward-dynamics evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Evaluation<'a> {
    /// `dv/dt` (14): torso body-frame spatial acceleration (linear first), then the joint
    /// accelerations.
    pub v_dot: &'a DVector<f64>,
    /// Floor reports, left then right.
    pub feet: &'a [FootReport; 2],
}

impl Workspace {
    /// The configuration of the last evaluation, quaternion normalised.
    pub fn q_normalised(&self) -> &[f64] {
        self.q.as_slice()
    }

    /// `dv/dt` of the last [`Biped::evaluate_constrained`].
    pub fn constrained_acceleration(&self) -> &DVector<f64> {
        &self.constrained_acc
    }

    /// Scratch space for `biped`.
    pub fn new(biped: &Biped) -> Self {
        Workspace {
            data: Data::new(&biped.model),
            q: DVector::zeros(NQ),
            v: DVector::zeros(NV),
            tau: DVector::zeros(NV),
            f_ext: vec![Force::zero(); biped.model.nbodies()],
            feet: [FootReport::default(); 2],
            aligner_torque: Vector3::zeros(),
            joint_torques: [0.0; 8],
            actuator_torques: [0.0; 8],
            supervisor_torques: [0.0; 8],
            evaluations: 0,
            constraints: Default::default(),
            constrained_acc: DVector::zeros(NV),
            constraint_solves: 0,
        }
    }
}

/// Mechanical energy split into its parts (J).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize)]
pub struct Energy {
    /// Kinetic energy of all bodies.
    pub kinetic: f64,
    /// Gravitational potential energy (zero at z = 0).
    pub potential: f64,
    /// Elastic energy stored in the floor springs, `k d^(n+1) / (n+1)` per loaded foot.
    pub floor: f64,
}

impl Energy {
    /// Sum of the parts.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.floor
    }
}

fn model_err(e: strider_multibody::ModelError) -> BipedError {
    BipedError::Model(e.to_string())
}

fn check_len(q: &[f64], v: &[f64]) -> Result<(), BipedError> {
    if q.len() != NQ || v.len() != NV {
        return Err(BipedError::State(format!(
            "q has {} and v {} entries; accepted: {NQ} and {NV}",
            q.len(),
            v.len()
        )));
    }
    Ok(())
}

impl Biped {
    /// Copies `y`'s configuration into `ws.q` with the quaternion normalised, and `v`.
    pub(crate) fn load(&self, ws: &mut Workspace, q: &[f64], v: &[f64]) {
        ws.q.as_mut_slice().copy_from_slice(q);
        ws.v.as_mut_slice().copy_from_slice(v);
        let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        for k in 3..7 {
            ws.q[k] /= n;
        }
    }

    /// Joint torques of the submodels in `mode` (drives, engaged knee locks, knee end
    /// stops) at joint angles `qj` and rates `vj` (N m), with the torso's world pitch and
    /// pitch rate for balance drives.
    pub fn submodel_torques(
        &self,
        mode: &Mode,
        qj: &[f64],
        vj: &[f64],
        pitch: (f64, f64),
    ) -> [f64; 8] {
        let jp = &self.config.joints;
        let mut tau = [0.0; 8];
        for j in 0..8 {
            tau[j] = mode.drives[j].torque(qj[j], vj[j], pitch.0, pitch.1);
        }
        for side in Side::BOTH {
            let k = Joint::Knee.of(side);
            let lock = mode.knee_locks[side.index()];
            if lock.engaged {
                // The engaged lock replaces the knee's own drive.
                tau[k] = lock.torque(jp.knee_lock, qj[k], vj[k]);
            }
            tau[k] += end_stop_torque(jp.knee_range, jp.end_stop, qj[k], vj[k]);
        }
        tau
    }

    /// Runs forward kinematics on the loaded state and fills the floor and aligner wrenches.
    pub(crate) fn external_forces(
        &self,
        ws: &mut Workspace,
        mode: &Mode,
    ) -> Result<(), BipedError> {
        forward_kinematics(&self.model, &mut ws.data, &ws.q, &ws.v).map_err(model_err)?;
        self.floor_and_aligner(ws, mode);
        Ok(())
    }

    /// The floor and aligner wrenches (and the floor reports) from the kinematics already
    /// in `ws.data`.
    pub(crate) fn floor_and_aligner(&self, ws: &mut Workspace, mode: &Mode) {
        for f in ws.f_ext.iter_mut() {
            *f = Force::zero();
        }
        for side in Side::BOTH {
            let i = Biped::foot_body(side);
            let pose = ws.data.o_m_i[i];
            let twist = ws.data.v[i];
            let r = pose.rotation;
            let vel = r * twist.linear;
            let omega = r * twist.angular;
            let contact = ContactPoint::locate(
                &self.foot,
                &pose.translation,
                &r,
                &vel,
                &omega,
                &self.config.floor_shape,
            );
            let on = mode.floors[side.index()].active;
            // Floor-model dispatch: a rigid or hybrid floor's force is a constraint force,
            // filled in by `evaluate_constrained`.
            let force = if on && !self.config.floor.model.is_constrained() {
                contact_force(&self.config.floor, &contact, omega.z)
            } else {
                ContactForce::default()
            };
            if force.normal > 0.0 {
                let torque = force.torque_about(&contact.point, &pose.translation);
                // The wrench in the foot's frame, about the foot's origin.
                ws.f_ext[i] = Force {
                    linear: r.transpose() * force.force(),
                    angular: r.transpose() * torque,
                };
            }
            ws.feet[side.index()] = FootReport {
                floor_on: on,
                contact: Some(contact),
                force,
            };
        }
        let torso = ws.data.o_m_i[0];
        let omega = torso.rotation * ws.data.v[0].angular;
        let t = aligner_torque(mode.aligner, &torso.rotation, &omega);
        ws.aligner_torque = t;
        ws.f_ext[0].angular += torso.rotation.transpose() * t;
    }

    /// Forward dynamics with every submodel of `mode` and the floor: `dv/dt` at `(q, v)`.
    ///
    /// Errors only if `q` or `v` has the wrong length.
    pub fn evaluate<'w>(
        &self,
        ws: &'w mut Workspace,
        mode: &Mode,
        q: &[f64],
        v: &[f64],
    ) -> Result<Evaluation<'w>, BipedError> {
        self.evaluate_controlled(ws, mode, q, v, None)
    }

    /// [`Biped::evaluate`] with a controller's continuous joint torques added
    /// ([`Supervisor::torques`] at time `t`).
    pub fn evaluate_controlled<'w>(
        &self,
        ws: &'w mut Workspace,
        mode: &Mode,
        q: &[f64],
        v: &[f64],
        control: Option<(&dyn Supervisor, f64)>,
    ) -> Result<Evaluation<'w>, BipedError> {
        self.prepare_forces(ws, mode, q, v, control)?;
        ws.evaluations += 1;
        let v_dot =
            aba(&self.model, &mut ws.data, &ws.q, &ws.v, &ws.tau, &ws.f_ext).map_err(model_err)?;
        Ok(Evaluation {
            v_dot,
            feet: &ws.feet,
        })
    }

    /// Everything of [`Biped::evaluate_controlled`] but the forward dynamics: loads the
    /// state, runs the kinematics, fills the external wrenches, the joint torques (with
    /// the supervisor's share kept apart) and `ws.tau`. The analytic Jacobian starts here.
    pub(crate) fn prepare_forces(
        &self,
        ws: &mut Workspace,
        mode: &Mode,
        q: &[f64],
        v: &[f64],
        control: Option<(&dyn Supervisor, f64)>,
    ) -> Result<(), BipedError> {
        check_len(q, v)?;
        self.load(ws, q, v);
        self.external_forces(ws, mode)?;
        let torso = ws.data.o_m_i[0].rotation;
        let pitch = torso[(0, 2)].atan2(torso[(2, 2)]);
        let pitch_rate = (torso * ws.data.v[0].angular).y;
        let mut tau = self.submodel_torques(mode, &q[7..], &v[6..], (pitch, pitch_rate));
        let mut act = [0.0; 8];
        for (j, a) in act.iter_mut().enumerate() {
            if matches!(mode.drives[j], Drive::Pd { .. } | Drive::Balance { .. }) {
                *a = mode.drives[j].torque(q[7 + j], v[6 + j], pitch, pitch_rate);
            }
        }
        let mut extra = [0.0; 8];
        if let Some((sup, t)) = control {
            let probe = Probe {
                biped: self,
                t,
                q: ws.q.as_slice(),
                v: ws.v.as_slice(),
                data: &ws.data,
                feet: &ws.feet,
            };
            sup.torques(&probe, &mut extra);
            for j in 0..8 {
                tau[j] += extra[j];
                act[j] += extra[j];
            }
        }
        ws.supervisor_torques = extra;
        ws.joint_torques = tau;
        ws.actuator_torques = act;
        ws.tau.fill(0.0);
        ws.tau.as_mut_slice()[6..].copy_from_slice(&tau);
        Ok(())
    }

    /// Forward dynamics with the floor and all submodels off, for joint torques `tau` (8):
    /// `dv/dt` at `(q, v)`. Pinocchio's `aba` with a free-flyer base computes the same.
    pub fn free_dynamics<'w>(
        &self,
        ws: &'w mut Workspace,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
    ) -> Result<&'w DVector<f64>, BipedError> {
        check_len(q, v)?;
        if tau.len() != 8 {
            return Err(BipedError::State(format!(
                "tau has {} entries; accepted: exactly 8 joint torques",
                tau.len()
            )));
        }
        self.load(ws, q, v);
        ws.tau.fill(0.0);
        ws.tau.as_mut_slice()[6..].copy_from_slice(tau);
        for f in ws.f_ext.iter_mut() {
            *f = Force::zero();
        }
        aba(&self.model, &mut ws.data, &ws.q, &ws.v, &ws.tau, &ws.f_ext).map_err(model_err)
    }

    /// The ODE right-hand side: `dy/dt` for `y = [q; v]` under `mode` (and a controller's
    /// continuous torques at time `t`, if given).
    pub fn rhs(
        &self,
        ws: &mut Workspace,
        mode: &Mode,
        y: &[f64],
        dy: &mut [f64],
        control: Option<(&dyn Supervisor, f64)>,
    ) {
        let (q, v) = y.split_at(NQ);
        match self.evaluate_controlled(ws, mode, q, v, control) {
            Ok(e) => dy[NQ..].copy_from_slice(e.v_dot.as_slice()),
            Err(_) => {
                // Only a wrong length gets here; a NaN derivative makes the integrator stop
                // with a clear reason instead of carrying on.
                dy.fill(f64::NAN);
                return;
            }
        }
        self.kinematic_rates(ws, q, v, dy);
    }

    /// `dq/dt` (the first `NQ` entries of `dy`) from the body twist `v` at `q`, with the
    /// torso pose of the kinematics in `ws.data`.
    pub(crate) fn kinematic_rates(&self, ws: &Workspace, q: &[f64], v: &[f64], dy: &mut [f64]) {
        // Kinematics: dq/dt from the body twist (translation rate R v_lin, quaternion rate
        // 1/2 quat ⊗ (omega, 0)), plus the norm stabilisation.
        let r = ws.data.o_m_i[0].rotation;
        let p_dot = r * Vector3::new(v[0], v[1], v[2]);
        dy[0] = p_dot.x;
        dy[1] = p_dot.y;
        dy[2] = p_dot.z;
        let (x, yq, z, w) = (q[3], q[4], q[5], q[6]);
        let (wx, wy, wz) = (v[3], v[4], v[5]);
        let norm2 = x * x + yq * yq + z * z + w * w;
        let s = QUAT_STABILISATION * (1.0 - norm2);
        dy[3] = 0.5 * (w * wx + yq * wz - z * wy) + s * x;
        dy[4] = 0.5 * (w * wy + z * wx - x * wz) + s * yq;
        dy[5] = 0.5 * (w * wz + x * wy - yq * wx) + s * z;
        dy[6] = -0.5 * (x * wx + yq * wy + z * wz) + s * w;
        dy[7..NQ].copy_from_slice(&v[6..]);
    }

    /// Mechanical energy at `(q, v)`, with the floor springs of the feet whose floor is on.
    pub fn energy(
        &self,
        ws: &mut Workspace,
        mode: &Mode,
        q: &[f64],
        v: &[f64],
    ) -> Result<Energy, BipedError> {
        check_len(q, v)?;
        self.load(ws, q, v);
        self.external_forces(ws, mode)?;
        let kinetic = kinetic_energy(&self.model, &mut ws.data, &ws.q, &ws.v).map_err(model_err)?;
        let potential = potential_energy(&self.model, &mut ws.data, &ws.q).map_err(model_err)?;
        let fl = &self.config.floor;
        let springs = !fl.model.is_constrained();
        let floor = ws
            .feet
            .iter()
            .filter(|f| f.floor_on)
            .filter_map(|f| f.contact)
            .map(|c| {
                if springs && c.penetration > 0.0 {
                    fl.k * c.penetration.powf(fl.n + 1.0) / (fl.n + 1.0)
                } else {
                    0.0
                }
            })
            .sum();
        Ok(Energy {
            kinetic,
            potential,
            floor,
        })
    }
}
