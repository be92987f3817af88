//! The four-state walking controller (thesis §2.5, Table 2.2) as a [`Supervisor`] of the
//! biped simulation.
//!
//! States: 1 right stance, left foot behind; 2 right stance, left foot passed; 3 and 4
//! mirrored. Transitions 1→2 (3→4) when the swing ankle passes the stance ankle along x;
//! 2→3 (4→1) at swing-foot touchdown, detected when the swing foot's normal force reaches
//! [`WalkParams::touchdown_force`] (and, with [`WalkParams::touchdown_dwell`], has kept
//! at least half of it that long: a bounce does not count). All are located events of
//! the integrator, so a
//! transition happens once, at its instant, and cannot chatter.
//!
//! [`WalkingController::advance`] runs the simulation under the controller and returns
//! what ended the run as a [`WalkEvent`]: the touchdown (with its [`Footfall`]), the pass
//! (if asked for), the end time, a fall or the observer's stop.

use std::ops::ControlFlow;

use serde::Serialize;
use strider_biped::sim::{Probe, Sample, SimEnd, Supervisor};
use strider_biped::{BipedError, Drive, FallReason, FallReport, Joint, Mode, Side, Simulation, NQ};
use strider_contact::FloorSwitch;

use crate::events::{Footfall, PlacementDecision, Transition, WalkEvent};
use crate::params::{WalkMode, WalkParams};
use crate::placement::Placement;

/// A state of the walking controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum Phase {
    /// 1: right stance, left foot behind.
    One,
    /// 2: right stance, left foot passed.
    Two,
    /// 3: left stance, right foot behind.
    Three,
    /// 4: left stance, right foot passed.
    Four,
}

impl Phase {
    /// The thesis' state number.
    pub fn number(self) -> u8 {
        match self {
            Phase::One => 1,
            Phase::Two => 2,
            Phase::Three => 3,
            Phase::Four => 4,
        }
    }

    /// The stance side.
    pub fn stance(self) -> Side {
        match self {
            Phase::One | Phase::Two => Side::Right,
            Phase::Three | Phase::Four => Side::Left,
        }
    }

    /// The swing side.
    pub fn swing(self) -> Side {
        self.stance().other()
    }

    /// Whether the swing foot is still behind (states 1 and 3).
    pub fn early(self) -> bool {
        matches!(self, Phase::One | Phase::Three)
    }

    /// The state that follows.
    pub fn next(self) -> Phase {
        match self {
            Phase::One => Phase::Two,
            Phase::Two => Phase::Three,
            Phase::Three => Phase::Four,
            Phase::Four => Phase::One,
        }
    }

    /// The first state with `stance` as the stance leg.
    pub fn starting(stance: Side) -> Phase {
        match stance {
            Side::Right => Phase::One,
            Side::Left => Phase::Three,
        }
    }
}

const EV_PASS: usize = 0;
const EV_TOUCH: usize = 1;
/// With a touchdown dwell: the swing foot's load reaches the touchdown force (the wait
/// starts) ...
const EV_LOAD: usize = 2;
/// ... or falls below half of it (the wait is off again: a bounce).
const EV_UNLOAD: usize = 3;

/// The walking controller.
pub struct WalkingController {
    /// Its parameters.
    pub params: WalkParams,
    /// Current state.
    pub phase: Phase,
    /// When the current state began (s).
    pub phase_start: f64,
    /// Sideways foot placement (3D), choosing the swing splay at mid-swing.
    pub placement: Placement,
    /// Splay setpoints of the two legs (rad), left then right.
    pub splay_setpoints: [f64; 2],
    /// Every transition so far, in order.
    pub transitions: Vec<Transition>,
    /// The last touchdown (the start of the current step).
    pub last_touchdown: Option<Footfall>,
    /// Every foot-placement decision of the placement rule.
    pub placements: Vec<PlacementDecision>,
    /// Setting: [`WalkingController::advance`] also returns at the mid-stance pass (1→2,
    /// 3→4), for a step-to-step controller that decides there.
    pub stop_at_pass: bool,
    /// With a touchdown dwell: when the swing foot's load last reached the touchdown force
    /// (and has stayed above half of it since).
    pub loaded_since: Option<f64>,
    /// Where the stance ankle's rate-limited setpoint starts in states 1 and 3 (rad): the
    /// swing setpoint a landing foot holds; the walk's push start sets it to the start's
    /// stance ankle angle ([`WalkParams::stance_ankle_rate`]).
    pub ramp_from: f64,
}

impl WalkingController {
    /// A controller entering `phase` at time `t`.
    pub fn new(params: WalkParams, phase: Phase, t: f64, placement: Placement) -> Self {
        WalkingController {
            params,
            phase,
            phase_start: t,
            placement,
            splay_setpoints: [params.splay; 2],
            transitions: Vec::new(),
            last_touchdown: None,
            placements: Vec::new(),
            stop_at_pass: false,
            loaded_since: None,
            ramp_from: params.swing_ankle_joint(),
        }
    }

    /// Runs `sim` under the controller until `t_end` or one of its stops (a touchdown
    /// always, the pass with [`WalkingController::stop_at_pass`]), handing every output
    /// sample to `observer`.
    pub fn advance<O>(
        &mut self,
        sim: &mut Simulation,
        t_end: f64,
        observer: O,
    ) -> Result<WalkEvent, BipedError>
    where
        O: FnMut(&Sample) -> ControlFlow<()>,
    {
        Ok(match sim.advance_with(t_end, self, observer)? {
            SimEnd::Reached => WalkEvent::Reached,
            SimEnd::Fell(f) => WalkEvent::Fell(f),
            SimEnd::NumericalFailure(f) => WalkEvent::NumericalFailure(f),
            SimEnd::Interrupted => WalkEvent::Interrupted,
            SimEnd::Stopped { event: EV_PASS } => WalkEvent::Pass,
            SimEnd::Stopped { .. } => match self.last_touchdown {
                // `on_event` records the footfall before it stops at a touchdown.
                Some(f) if f.t == sim.t => WalkEvent::Touchdown(f),
                _ => WalkEvent::Fell(FallReport {
                    reason: FallReason::NoTouchdown,
                    t: sim.t,
                }),
            },
        })
    }

    /// Sets `sim`'s mode for the controller's current state (what the controller would
    /// have switched to at the touchdown that began it).
    pub fn apply_to(&self, sim: &mut Simulation) -> Result<(), BipedError> {
        let (q, v) = sim.y.as_slice().split_at(NQ);
        let mut ws = strider_biped::Workspace::new(&sim.biped);
        sim.biped.evaluate(&mut ws, &sim.mode, q, v)?;
        let probe = Probe {
            biped: &sim.biped,
            t: sim.t,
            q: ws.q_normalised(),
            v,
            data: &ws.data,
            feet: &ws.feet,
        };
        let mut mode = sim.mode;
        self.apply(&probe, &mut mode);
        sim.mode = mode;
        Ok(())
    }

    /// Sets the aligner's gains, in the parameters and in `mode` (the same number).
    pub fn set_aligner(&mut self, gains: strider_biped::AlignerParams, mode: &mut Mode) {
        self.params.aligner = gains;
        mode.aligner = gains;
    }

    /// Sets `mode` for the current state (Table 2.2), given what `probe` shows now.
    pub fn apply(&self, probe: &Probe, mode: &mut Mode) {
        let p = &self.params;
        let joints = &probe.biped.config.joints;
        let stance = self.phase.stance();
        let swing = self.phase.swing();
        let pd = |setpoint: f64, gains| Drive::Pd { setpoint, gains };
        mode.drives[Joint::Hip.of(stance)] = pd(p.hip_angle, p.hip);
        mode.drives[Joint::Hip.of(swing)] = pd(-p.hip_angle, p.hip);
        mode.drives[Joint::Ankle.of(swing)] = pd(p.swing_ankle_joint(), p.ankle);
        mode.drives[Joint::Ankle.of(stance)] = if self.phase.early() && self.ankle_from_torques() {
            // The speed controller's and the rate-limited setpoint's torque comes from
            // `torques`.
            Drive::Passive
        } else {
            pd(p.stance_ankle_joint(), p.ankle)
        };
        for side in Side::BOTH {
            let k = Joint::Knee.of(side);
            mode.drives[k] = Drive::Passive;
            let locked = side == stance || !self.phase.early();
            mode.knee_locks[side.index()].request(locked, probe.joint(k));
            let splay = Joint::Splay.of(side);
            mode.drives[splay] = match p.mode {
                WalkMode::TwoD => Drive::Hold {
                    angle: 0.0,
                    gains: joints.hold,
                },
                // The roll controller's torque comes from `torques`.
                WalkMode::ThreeD if side == stance && p.roll.is_some() => Drive::Passive,
                // So does the continuous symmetry rule's.
                WalkMode::ThreeD if side == swing && self.placement.is_continuous() => {
                    Drive::Passive
                }
                WalkMode::ThreeD => pd(self.splay_setpoints[side.index()], p.splay_gains),
            };
        }
        let pen = |side: Side| {
            probe.feet[side.index()]
                .contact
                .map_or(0.0, |c| c.penetration)
        };
        mode.floors[stance.index()].request(true, pen(stance));
        let swing_on = !(self.phase.early() && p.swing_floor_off);
        let sw: &mut FloorSwitch = &mut mode.floors[swing.index()];
        sw.request(swing_on, pen(swing));
        mode.aligner = p.aligner;
    }

    /// Whether the stance ankle's torque in states 1 and 3 comes from
    /// [`Supervisor::torques`]: under speed control, or while its setpoint is rate-limited
    /// away from the swing setpoint the foot landed with.
    fn ankle_from_torques(&self) -> bool {
        let p = &self.params;
        p.speed.is_some() || (p.stance_ankle_rate > 0.0 && p.stance_ankle_joint() != self.ramp_from)
    }

    /// The stance ankle's setpoint `tau` seconds into state 1 or 3 with `target` its goal:
    /// from [`WalkingController::ramp_from`] toward `target` at most
    /// [`WalkParams::stance_ankle_rate`] fast.
    fn stance_ankle_setpoint(&self, target: f64, tau: f64) -> f64 {
        let r = self.params.stance_ankle_rate;
        if r <= 0.0 {
            return target;
        }
        let reach = r * tau.max(0.0);
        target.clamp(self.ramp_from - reach, self.ramp_from + reach)
    }

    /// The speed controller's stance ankle angle (§2.5.2) `tau` seconds into the state.
    fn speed_angle(&self, s: &crate::params::SpeedControl, probe: &Probe, tau: f64) -> f64 {
        // The speed along the torso's own heading, not along world x: without the
        // aligner the heading is free, and a law on world x would make the gait
        // depend on where the walker happens to face.
        let r = probe.torso_rotation();
        let heading = r[(1, 0)].atan2(r[(0, 0)]);
        let vw = probe.torso_velocity();
        let v = heading.cos() * vw.x + heading.sin() * vw.y;
        (s.k * (v - s.reference(tau))).clamp(-s.max_angle, s.max_angle)
    }

    fn enter(&mut self, next: Phase, t: f64) {
        self.transitions.push(Transition {
            t,
            from: self.phase.number(),
            to: next.number(),
        });
        self.phase = next;
        self.phase_start = t;
        self.loaded_since = None;
    }
}

impl Supervisor for WalkingController {
    fn n_events(&self) -> usize {
        4
    }

    fn events(&self, probe: &Probe, out: &mut [f64]) {
        let stance = self.phase.stance();
        let swing = self.phase.swing();
        out[EV_PASS] = if self.phase.early() {
            probe.ankle(swing).x - probe.ankle(stance).x
        } else {
            -1.0
        };
        out[EV_LOAD] = -1.0;
        out[EV_UNLOAD] = -1.0;
        out[EV_TOUCH] = -1.0;
        if self.phase.early() {
            return;
        }
        // min(.) keeps the function continuous while holding off an early graze.
        let ready = (probe.t - self.phase_start - self.params.min_swing_time) * 1e3;
        let force = probe.feet[swing.index()].force.normal;
        let load = self.params.touchdown_force;
        if self.params.touchdown_dwell <= 0.0 {
            out[EV_TOUCH] = (force - load).min(ready);
            return;
        }
        match self.loaded_since {
            None => out[EV_LOAD] = (force - load).min(ready),
            Some(t0) => {
                // Half the load: hysteresis, so the arming crossing cannot disarm at once.
                out[EV_UNLOAD] = 0.5 * load - force;
                out[EV_TOUCH] = probe.t - t0 - self.params.touchdown_dwell;
            }
        }
    }

    fn event_direction(&self, _index: usize) -> strider_biped::sim::Crossing {
        strider_biped::sim::Crossing::Rising
    }

    fn torques(&self, probe: &Probe, tau: &mut [f64; 8]) {
        if self.params.mode == WalkMode::ThreeD && self.placement.is_continuous() {
            let swing = self.phase.swing();
            let j = Joint::Splay.of(swing);
            let setpoint = self.placement.continuous_setpoint_after(
                probe,
                swing,
                self.last_touchdown.as_ref(),
                &self.params,
            );
            let g = self.params.splay_gains;
            tau[j] += g.kp * (setpoint - probe.joint(j)) - g.kd * probe.joint_rate(j);
        }
        if let (Some(g), WalkMode::ThreeD) = (self.params.roll, self.params.mode) {
            let stance = self.phase.stance();
            let r = probe.torso_rotation();
            let roll = r[(2, 1)].atan2(r[(1, 1)]);
            let roll_rate = probe.torso_angular_velocity().x;
            // The joint torque's reaction on the torso is -tau about side * x.
            tau[Joint::Splay.of(stance)] += stance.sign() * (g.kp * roll + g.kd * roll_rate);
        }
        if self.phase.early() && self.ankle_from_torques() {
            let stance = self.phase.stance();
            let j = Joint::Ankle.of(stance);
            let tau_phase = probe.t - self.phase_start;
            let target = match self.params.speed {
                Some(s) => self.speed_angle(&s, probe, tau_phase) + self.params.ankle_zero,
                None => self.params.stance_ankle_joint(),
            };
            let setpoint = self.stance_ankle_setpoint(target, tau_phase);
            let g = self.params.ankle;
            tau[j] += g.kp * (setpoint - probe.joint(j)) - g.kd * probe.joint_rate(j);
        }
    }

    fn on_event(&mut self, index: usize, probe: &Probe, mode: &mut Mode) -> ControlFlow<()> {
        match index {
            EV_PASS => {
                self.enter(self.phase.next(), probe.t);
                if self.params.mode == WalkMode::ThreeD && !self.placement.is_continuous() {
                    let swing = self.phase.swing();
                    if let Some((splay, y_end)) = self.placement.choose(
                        probe,
                        swing,
                        self.last_touchdown.as_ref(),
                        &self.params,
                    ) {
                        self.splay_setpoints[swing.index()] = splay;
                        self.placements.push(PlacementDecision {
                            t: probe.t,
                            swing,
                            splay,
                            predicted_y: y_end,
                        });
                    }
                }
                self.apply(probe, mode);
                if self.stop_at_pass {
                    return ControlFlow::Break(());
                }
                ControlFlow::Continue(())
            }
            EV_LOAD => {
                self.loaded_since = Some(probe.t);
                ControlFlow::Continue(())
            }
            EV_UNLOAD => {
                self.loaded_since = None;
                ControlFlow::Continue(())
            }
            EV_TOUCH => {
                self.enter(self.phase.next(), probe.t);
                if self.params.mode == WalkMode::ThreeD && self.placement.is_continuous() {
                    // The landed leg's splay PD holds the angle it landed with: pulling it
                    // back to the nominal splay would push the torso sideways.
                    let j = Joint::Splay.of(self.phase.stance());
                    self.splay_setpoints[self.phase.stance().index()] = probe.joint(j);
                }
                self.apply(probe, mode);
                let stance = self.phase.stance();
                let td = Footfall {
                    t: probe.t,
                    stance,
                    ankle: probe.ankle(stance).into(),
                    torso: probe.torso_position().into(),
                    torso_velocity: probe.torso_velocity().into(),
                };
                self.last_touchdown = Some(td);
                ControlFlow::Break(())
            }
            _ => ControlFlow::Continue(()),
        }
    }
}
