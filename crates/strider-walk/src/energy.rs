//! Where a walk's energy goes: a per-step ledger of the work each joint's actuator, the
//! knee locks and end stops, the holds, the aligner and the floor (normal and friction) do,
//! with the change in mechanical energy it must add up to (issue 11, "Where the power
//! goes" in `docs/biped.md`).
//!
//! Every work is the time integral (trapezoid rule over the output samples) of a power
//! `tau omega` (joints: torque times joint rate; aligner: world torque times the torso's
//! world angular velocity; floor: the contact force times the material velocity of the
//! foot at the contact point, plus the torsion times the foot's spin). Sign convention:
//! positive work is energy *into* the walker's kinetic and potential energy. The balance
//! `delta (KE + PE) = sum of all works` holds to integration error; the floor's elastic
//! energy is tracked apart so that its normal work splits into the spring's (stored and
//! returned) and the floor's dissipation.

use nalgebra::Vector3;
use serde::Serialize;
use strider_biped::sim::Sample;
use strider_biped::submodels::end_stop_torque;
use strider_biped::{torso_orientation, Biped, Joint, Mode, Side, Workspace};

/// Work of one joint's actuator over a step (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct JointWork {
    /// `int |tau omega| dt`.
    pub abs: f64,
    /// `int max(tau omega, 0) dt` (energy the actuator puts in).
    pub positive: f64,
    /// `int min(tau omega, 0) dt` (energy the actuator takes out; <= 0).
    pub negative: f64,
    /// The PD's damper part alone, `-int kd omega^2 dt` (<= 0): what the `-kd q_dot` term of
    /// `tau = kp (setpoint - q) - kd q_dot` dissipates.
    pub damper: f64,
}

impl JointWork {
    /// Net (signed) work: `positive + negative`.
    pub fn net(&self) -> f64 {
        self.positive + self.negative
    }

    fn add(&mut self, p: f64, damper: f64, dt: f64) {
        self.abs += p.abs() * dt;
        self.positive += p.max(0.0) * dt;
        self.negative += p.min(0.0) * dt;
        self.damper += damper * dt;
    }
}

/// The energy ledger of one step (all in J; positive = into the walker).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepEnergy {
    /// Duration covered (s).
    pub duration: f64,
    /// Each joint's actuator (PD and balance drives, a supervisor's torques), in
    /// [`strider_biped::JOINT_NAMES`] order.
    pub actuators: [JointWork; 8],
    /// The engaged knee locks, left then right.
    pub knee_lock: [f64; 2],
    /// The knee end stops, left then right.
    pub end_stop: [f64; 2],
    /// Holds on the other joints (the 2D splay holds).
    pub holds: f64,
    /// The aligner's torque on the torso.
    pub aligner: f64,
    /// Normal floor forces (spring and damper together).
    pub floor_normal: f64,
    /// Floor friction (tangential and torsional; <= 0).
    pub floor_friction: f64,
    /// Elastic energy stored in the floor springs at the start and at the end of the step.
    pub spring: [f64; 2],
    /// Elastic energy of a floor spring lost when a loaded foot's floor is switched off.
    pub switched_off: f64,
    /// Kinetic plus potential energy at the start and at the end of the step.
    pub mechanical: [f64; 2],
}

impl StepEnergy {
    /// Net work of all actuators.
    pub fn actuator_net(&self) -> f64 {
        self.actuators.iter().map(JointWork::net).sum()
    }

    /// `sum |tau omega|` of all actuators integrated (the runner's mean power times the
    /// step time).
    pub fn actuator_abs(&self) -> f64 {
        self.actuators.iter().map(|w| w.abs).sum()
    }

    /// Positive work of all actuators.
    pub fn actuator_positive(&self) -> f64 {
        self.actuators.iter().map(|w| w.positive).sum()
    }

    /// Energy the floor's normal damping dissipated (>= 0 for a passive floor): the normal
    /// work not explained by the springs' change, switched-off springs counted.
    pub fn floor_damping(&self) -> f64 {
        let spring_change = self.spring[1] - self.spring[0] + self.switched_off;
        -self.floor_normal - spring_change
    }

    /// Sum of every work on the walker.
    pub fn total_work(&self) -> f64 {
        self.actuator_net()
            + self.knee_lock.iter().sum::<f64>()
            + self.end_stop.iter().sum::<f64>()
            + self.holds
            + self.aligner
            + self.floor_normal
            + self.floor_friction
    }

    /// Change of kinetic plus potential energy over the step.
    pub fn mechanical_change(&self) -> f64 {
        self.mechanical[1] - self.mechanical[0]
    }

    /// `delta (KE + PE) - sum of works`: zero up to integration error.
    pub fn residual(&self) -> f64 {
        self.mechanical_change() - self.total_work()
    }
}

/// Instantaneous powers of one sample (W) and the energies there (J).
#[derive(Clone, Copy, Debug, Default)]
struct Powers {
    t: f64,
    actuators: [f64; 8],
    dampers: [f64; 8],
    knee_lock: [f64; 2],
    end_stop: [f64; 2],
    holds: f64,
    aligner: f64,
    floor_normal: f64,
    floor_friction: f64,
    spring: [f64; 2],
    floor_on: [bool; 2],
    mechanical: f64,
}

/// Accumulates a [`StepEnergy`] from a walk's output samples; [`EnergyLedger::close_step`]
/// ends a step (at a touchdown) and starts the next at the same sample.
pub struct EnergyLedger {
    biped: Biped,
    ws: Workspace,
    /// Damping gain of each joint's PD (N m s/rad), for [`JointWork::damper`].
    kd: [f64; 8],
    last: Option<Powers>,
    current: StepEnergy,
}

impl EnergyLedger {
    /// A ledger for walks of `biped` whose PD drives have damping gains `kd` (joint order).
    pub fn new(biped: &Biped, kd: [f64; 8]) -> Self {
        EnergyLedger {
            biped: biped.clone(),
            ws: Workspace::new(biped),
            kd,
            last: None,
            current: StepEnergy::default(),
        }
    }

    /// A ledger for a walk with `params` (hip, ankle and, in 3D, splay PD dampers).
    pub fn for_walk(biped: &Biped, params: &crate::WalkParams) -> Self {
        let mut kd = [0.0; 8];
        for side in Side::BOTH {
            kd[Joint::Hip.of(side)] = params.hip.kd;
            kd[Joint::Ankle.of(side)] = params.ankle.kd;
            if params.mode == crate::WalkMode::ThreeD {
                kd[Joint::Splay.of(side)] = params.splay_gains.kd;
            }
        }
        EnergyLedger::new(biped, kd)
    }

    fn powers(&mut self, s: &Sample) -> Powers {
        let q = s.q.as_slice();
        let v = s.v.as_slice();
        let jp = self.biped.config.joints;
        let mut p = Powers {
            t: s.t,
            ..Default::default()
        };
        for j in 0..8 {
            let w = v[6 + j];
            p.actuators[j] = s.actuator_torques[j] * w;
            p.dampers[j] = -self.kd[j] * w * w;
            let passive = (s.joint_torques[j] - s.actuator_torques[j]) * w;
            if let Some(side) = Side::BOTH.into_iter().find(|&sd| Joint::Knee.of(sd) == j) {
                let stop = end_stop_torque(jp.knee_range, jp.end_stop, q[7 + j], w) * w;
                p.end_stop[side.index()] = stop;
                p.knee_lock[side.index()] = passive - stop;
            } else {
                p.holds += passive;
            }
        }
        let omega = torso_orientation(q) * Vector3::new(v[3], v[4], v[5]);
        p.aligner = s.aligner_torque.dot(&omega);
        // Kinetic and potential energy (the floor springs are counted below from the
        // sample's own floor switches); the kinematics it runs give the feet's spin.
        let e = self
            .biped
            .energy(&mut self.ws, &Mode::default(), q, v)
            .unwrap_or_default();
        p.mechanical = e.kinetic + e.potential;
        let fl = &self.biped.config.floor;
        for side in Side::BOTH {
            let i = side.index();
            let foot = &s.feet[i];
            p.floor_on[i] = foot.floor_on;
            let Some(c) = foot.contact else { continue };
            if foot.floor_on && c.penetration > 0.0 && !fl.model.is_constrained() {
                p.spring[i] = fl.k * c.penetration.powf(fl.n + 1.0) / (fl.n + 1.0);
            }
            let f = foot.force;
            let body = Biped::foot_body(side);
            let spin = (self.ws.data.o_m_i[body].rotation * self.ws.data.v[body].angular).z;
            p.floor_normal += f.normal * c.velocity.z;
            p.floor_friction +=
                f.friction.x * c.velocity.x + f.friction.y * c.velocity.y + f.torsion * spin;
        }
        p
    }

    /// Adds one output sample (in time order).
    pub fn add(&mut self, s: &Sample) {
        let now = self.powers(s);
        let Some(prev) = self.last.replace(now) else {
            self.current.mechanical = [now.mechanical; 2];
            self.current.spring = [now.spring.iter().sum(); 2];
            return;
        };
        let dt = now.t - prev.t;
        let mid = |a: f64, b: f64| 0.5 * (a + b);
        let c = &mut self.current;
        c.duration += dt;
        for j in 0..8 {
            c.actuators[j].add(
                mid(prev.actuators[j], now.actuators[j]),
                mid(prev.dampers[j], now.dampers[j]),
                dt,
            );
        }
        for i in 0..2 {
            c.knee_lock[i] += mid(prev.knee_lock[i], now.knee_lock[i]) * dt;
            c.end_stop[i] += mid(prev.end_stop[i], now.end_stop[i]) * dt;
            if prev.floor_on[i] && !now.floor_on[i] {
                c.switched_off += prev.spring[i];
            }
        }
        c.holds += mid(prev.holds, now.holds) * dt;
        c.aligner += mid(prev.aligner, now.aligner) * dt;
        c.floor_normal += mid(prev.floor_normal, now.floor_normal) * dt;
        c.floor_friction += mid(prev.floor_friction, now.floor_friction) * dt;
        c.spring[1] = now.spring.iter().sum();
        c.mechanical[1] = now.mechanical;
    }

    /// Ends the current step at the last sample added and returns its ledger.
    pub fn close_step(&mut self) -> StepEnergy {
        let done = self.current;
        let (m, s) = (done.mechanical[1], done.spring[1]);
        self.current = StepEnergy {
            mechanical: [m; 2],
            spring: [s; 2],
            ..Default::default()
        };
        done
    }
}
