//! The step map: the 8-DOF counterpart of the simple walker's stride map.
//!
//! The Poincaré section is swing-foot touchdown (or the mid-stance pass). The *step map*
//! takes the biped's full state at the touchdown that starts state 1 (right stance),
//! simulates one step to the touchdown that starts state 3, and mirrors the result
//! left↔right so it is again a state-1 start. A periodic (left-right symmetric) gait is a
//! fixed point of it ([`crate::finder`]). [`StepMap`] holds what a step needs (the model,
//! the controller parameters, the simulation options and the longest step) and sets every
//! step's simulation up in one place; [`StepMap::sub_map`] runs a piece of a step, the
//! building block of the controllers that decide several times a step.

use serde::{Deserialize, Serialize};
use strider_biped::layout::{mirror_mode, mirror_state, y as state};
use strider_biped::{Biped, Mode, Simulation, SimulationOptions, NQ, NY};
use strider_walk::{
    GaitState, Phase, Placement, SectionEvent, WalkEvent, WalkParams, WalkingController,
};

use crate::GaitError;

/// One step of the walking controller as a map between sections, and its pieces: the
/// model, the controller parameters, how they are simulated and the longest step allowed.
#[derive(Clone, Copy, Debug)]
pub struct StepMap<'a> {
    /// The model.
    pub biped: &'a Biped,
    /// The controller's parameters.
    pub params: &'a WalkParams,
    /// How the steps are integrated (no samples are taken).
    pub simulation: SimulationOptions,
    /// Longest step (s) before the map counts as undefined (a stall).
    pub max_step_time: f64,
}

impl<'a> StepMap<'a> {
    /// The step map of `biped` under `params`, integrated as `simulation` says (its samples
    /// switched off), a step lasting at most `max_step_time` seconds.
    pub fn new(
        biped: &'a Biped,
        params: &'a WalkParams,
        simulation: &SimulationOptions,
        max_step_time: f64,
    ) -> Self {
        StepMap {
            biped,
            params,
            simulation: simulation.with_sample_dt(f64::INFINITY),
            max_step_time,
        }
    }

    /// The one set-up of a step's simulation: `start` with the controller in `phase`,
    /// `since_touchdown` seconds into the step, its splay setpoints `start.splay` (left,
    /// right), the mode applied for that state.
    fn simulation_at(
        &self,
        start: &GaitState,
        phase: Phase,
        since_touchdown: f64,
    ) -> Result<(Simulation, WalkingController), GaitError> {
        if start.y.len() != NY {
            return Err(GaitError::Params(format!(
                "step map: start state has {} entries; accepted: {NY}",
                start.y.len()
            )));
        }
        let (q, v) = start.y.split_at(NQ);
        let mut sim = Simulation::new(self.biped.clone(), q, v, start.mode, &self.simulation)?;
        let mut ctrl =
            WalkingController::new(*self.params, phase, -since_touchdown, Placement::Fixed);
        ctrl.splay_setpoints = start.splay;
        // The splay drives take the setpoints (the map's inputs) from the section on.
        ctrl.apply_to(&mut sim)?;
        Ok((sim, ctrl))
    }

    /// One step: from a state-1 touchdown (or state-2 pass, `at`) to the next state-3
    /// touchdown (state-4 pass), mirrored so it is again a state-1 (state-2) start. Returns
    /// it and the step's duration; a fall or a stall is an error naming it (the map is
    /// undefined there).
    pub fn step(&self, start: &GaitState, at: SectionEvent) -> Result<(GaitState, f64), GaitError> {
        let (phase, end) = match at {
            SectionEvent::Touchdown => (Phase::One, SubMapEnd::Touchdown),
            SectionEvent::Pass => (Phase::Two, SubMapEnd::Pass),
        };
        let r = self.sub_map(start, phase, 0.0, end)?;
        Ok((r.state, r.duration))
    }

    /// The state at the mid-stance pass (state 2 begins) that follows a state-1 touchdown,
    /// with the same splay setpoints: a start for the gait finder at [`SectionEvent::Pass`].
    pub fn pass_after(&self, touchdown: &GaitState) -> Result<GaitState, GaitError> {
        let (mut sim, mut ctrl) = self.simulation_at(touchdown, Phase::One, 0.0)?;
        ctrl.stop_at_pass = true;
        match ctrl.advance(&mut sim, self.max_step_time, no_samples)? {
            WalkEvent::Pass if ctrl.phase == Phase::Two => {}
            other => {
                return Err(GaitError::StepUndefined(format!(
                    "pass state: the step did not reach mid-stance ({other:?})"
                )))
            }
        }
        let mut y = sim.y.as_slice().to_vec();
        y[0] = 0.0;
        Ok(GaitState {
            y,
            mode: sim.mode,
            splay: ctrl.splay_setpoints,
        })
    }
}

/// The observer that takes no samples.
fn no_samples(_: &strider_biped::sim::Sample) -> std::ops::ControlFlow<()> {
    std::ops::ControlFlow::Continue(())
}

/// Where a [`StepMap::sub_map`] ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SubMapEnd {
    /// After this long (s), within the step; not mirrored.
    After {
        /// Duration (s).
        dt: f64,
    },
    /// At the next touchdown (the other leg's stance begins), mirrored.
    Touchdown,
    /// At the other leg's mid-stance pass, mirrored.
    Pass,
}

/// The outcome of a [`StepMap::sub_map`].
#[derive(Clone, Debug, PartialEq)]
pub struct SubMapResult {
    /// The end state (mirrored at a touchdown or pass end, so right stance again).
    pub state: GaitState,
    /// The controller's state there (after the mirror).
    pub phase: Phase,
    /// Time taken (s).
    pub duration: f64,
}

impl StepMap<'_> {
    /// A piece of a step: from `start`, with the controller in `phase` and
    /// `since_touchdown` seconds into the step (right stance: `phase` is 1 or 2), with the
    /// splay setpoints `start.splay` (left, right) held, to `end`. The building block of
    /// the step map and of the controllers that decide several times a step.
    pub fn sub_map(
        &self,
        start: &GaitState,
        phase: Phase,
        since_touchdown: f64,
        end: SubMapEnd,
    ) -> Result<SubMapResult, GaitError> {
        if phase.stance() != strider_biped::Side::Right {
            return Err(GaitError::Params(format!(
                "sub map: phase {}; accepted: 1 or 2 (right stance)",
                phase.number()
            )));
        }
        let (mut sim, mut ctrl) = self.simulation_at(start, phase, since_touchdown)?;
        ctrl.stop_at_pass = end == SubMapEnd::Pass;
        let target = match end {
            SubMapEnd::After { dt } => {
                match ctrl.advance(&mut sim, dt, no_samples)? {
                    WalkEvent::Reached => {}
                    other => {
                        return Err(GaitError::StepUndefined(format!(
                            "the piece ended before {dt} s ({other:?}, state {})",
                            ctrl.phase.number()
                        )))
                    }
                }
                None
            }
            SubMapEnd::Touchdown => Some(Phase::Three),
            SubMapEnd::Pass => Some(Phase::Four),
        };
        if let Some(target) = target {
            while ctrl.phase != target {
                match ctrl.advance(&mut sim, self.max_step_time, no_samples)? {
                    WalkEvent::Touchdown(_) | WalkEvent::Pass => {}
                    other => {
                        return Err(GaitError::StepUndefined(format!(
                            "the step did not reach its section ({other:?})"
                        )))
                    }
                }
            }
        }
        let duration = sim.t;
        let mirrored = target.is_some();
        let mut y = if mirrored {
            mirror_state(sim.y.as_slice())
        } else {
            sim.y.as_slice().to_vec()
        };
        y[0] = 0.0;
        // Renormalise the quaternion the integrator carried.
        let quat = &mut y[state::TORSO_QUATERNION];
        let n = quat.iter().map(|c| c * c).sum::<f64>().sqrt();
        for c in quat {
            *c /= n;
        }
        let (splay, mode, phase) = if mirrored {
            (
                [ctrl.splay_setpoints[1], ctrl.splay_setpoints[0]],
                mirror_mode(&sim.mode),
                match ctrl.phase {
                    Phase::Three => Phase::One,
                    _ => Phase::Two,
                },
            )
        } else {
            (ctrl.splay_setpoints, sim.mode, ctrl.phase)
        };
        Ok(SubMapResult {
            state: GaitState { y, mode, splay },
            phase,
            duration,
        })
    }
}

impl StepMap<'_> {
    /// A starting guess for the gait finder: walk `steps` steps from the push start (with
    /// fixed splays) and take the last state-1 touchdown.
    pub fn guess_from_walk(&self, steps: usize) -> Result<GaitState, GaitError> {
        self.guess_from_walk_with(steps, |_| {})
    }

    /// [`StepMap::guess_from_walk`], calling `on_step` with the steps taken after each one.
    pub fn guess_from_walk_with(
        &self,
        steps: usize,
        on_step: impl FnMut(usize),
    ) -> Result<GaitState, GaitError> {
        let options = strider_walk::RunOptions::default();
        self.guess_from_push_with(steps, options.v0, options.start_angle, on_step)
    }

    /// [`StepMap::guess_from_walk`] from a push start of `v0` (m/s) and half angle
    /// `start_angle` (rad).
    pub fn guess_from_push(
        &self,
        steps: usize,
        v0: f64,
        start_angle: f64,
    ) -> Result<GaitState, GaitError> {
        self.guess_from_push_with(steps, v0, start_angle, |_| {})
    }

    /// [`StepMap::guess_from_push`], calling `on_step` with the steps taken after each one.
    pub fn guess_from_push_with(
        &self,
        steps: usize,
        v0: f64,
        start_angle: f64,
        mut on_step: impl FnMut(usize),
    ) -> Result<GaitState, GaitError> {
        let (q, v) = strider_walk::runner::start_state(self.biped, self.params, v0, start_angle)?;
        let push_start = GaitState {
            y: [q, v].concat(),
            mode: Mode::default(),
            splay: [self.params.splay; 2],
        };
        // The walk's own first touchdown state: run the controller from the push start.
        let (mut sim, mut ctrl) = self.simulation_at(&push_start, Phase::One, 0.0)?;
        let mut taken = 0;
        while taken < steps {
            let t_end = sim.t + self.max_step_time;
            match ctrl.advance(&mut sim, t_end, no_samples)? {
                WalkEvent::Touchdown(_) => {
                    taken += 1;
                    on_step(taken);
                }
                other => {
                    return Err(GaitError::StepUndefined(format!(
                        "guess walk ended after {taken} steps: {other:?}"
                    )))
                }
            }
            if ctrl.phase == Phase::One && taken + 2 > steps {
                break;
            }
        }
        if ctrl.phase != Phase::One {
            // Take one more step so the section is a state-1 start.
            let t_end = sim.t + self.max_step_time;
            ctrl.advance(&mut sim, t_end, no_samples)?;
        }
        let mut y = sim.y.as_slice().to_vec();
        y[0] = 0.0;
        Ok(GaitState {
            y,
            mode: sim.mode,
            splay: ctrl.splay_setpoints,
        })
    }
}
