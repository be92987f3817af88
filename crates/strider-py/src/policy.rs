//! A walking controller's step-to-step decisions written in Python: the four-state
//! controller of thesis §2.5 runs in Rust (its transitions are located events of the
//! integrator), and a Python callable decides at the start of every step (and, if it asks,
//! at the mid-stance pass and at given times after the touchdown) with the controller's
//! state in view and its setpoints and parameters in hand.

use std::cell::Cell;

use pyo3::prelude::*;
use strider_biped::sim::Simulation;
use strider_biped::{Workspace, NQ};
use strider_walk::{StepPolicy, WalkParams, WalkingController};

use crate::arrays::{from_py, rows, to_py, vec1};
use crate::errors::invalid;

/// What a Python walking policy sees at a decision, and what it may change.
///
/// Read: ``event`` ("touchdown" at the start of every step, including the first;
/// "pass" at the mid-stance pass, state 1→2 or 3→4, if the policy's ``decides_at_pass`` is
/// true; "time" at the policy's ``decision_times``, s after the step's touchdown, with
/// ``k`` the index), ``step`` (the step about to be or being walked, from 0), ``t`` (s),
/// ``q`` (15), ``v`` (14), ``phase`` (the controller's state 1..4: 1 right stance with the
/// left foot behind, 2 right stance and passed, 3 and 4 mirrored), ``stance`` ("left" |
/// "right"), ``phase_start`` (s), ``footfall`` (the last touchdown as a dict: ``t``,
/// ``stance``, ``ankle``, ``torso``, ``torso_velocity``, world frame; None before the
/// first), ``forces`` (2, 3) the floor's world force on each foot (N; left first).
///
/// Write: ``splay_setpoints`` (left, right; rad, > 0 outward: where the 3D controller's
/// splay PD drives hold the legs, i.e. the sideways foot placement) and ``params`` (the
/// controller's ``WalkParams`` as a dict: hip angle, gains, ankle angles, aligner, speed
/// control ``v_ref``, ...). Both take effect at once (the submodels' mode is re-applied).
#[pyclass(module = "strider._strider")]
pub struct WalkContext {
    #[pyo3(get)]
    event: &'static str,
    #[pyo3(get)]
    k: Option<usize>,
    #[pyo3(get)]
    step: usize,
    #[pyo3(get)]
    t: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    #[pyo3(get)]
    phase: u8,
    #[pyo3(get)]
    stance: &'static str,
    #[pyo3(get)]
    phase_start: f64,
    footfall: Option<strider_walk::Footfall>,
    forces: [[f64; 3]; 2],
    #[pyo3(get, set)]
    splay_setpoints: [f64; 2],
    params: WalkParams,
    params_changed: bool,
}

#[pymethods]
impl WalkContext {
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec1(py, &self.q)
    }
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec1(py, &self.v)
    }
    #[getter]
    fn footfall<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.footfall)
    }
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        rows(py, &[self.forces[0].to_vec(), self.forces[1].to_vec()])
    }
    /// The controller's parameters (a fresh dict: assign a changed one back).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.params)
    }
    #[setter]
    fn set_params(&mut self, p: &Bound<'_, PyAny>) -> PyResult<()> {
        let p: WalkParams = from_py("params", p)?;
        p.validate().map_err(crate::errors::walk)?;
        if p.mode != self.params.mode {
            return Err(invalid(
                "params.mode cannot change during a walk (the start and the submodels depend on it)",
            ));
        }
        self.params = p;
        self.params_changed = true;
        Ok(())
    }
    fn __repr__(&self) -> String {
        format!(
            "WalkContext(event={:?}, step={}, t={}, phase={}, splay_setpoints={:?})",
            self.event, self.step, self.t, self.phase, self.splay_setpoints
        )
    }
}

/// A Python callable as the walk's [`StepPolicy`]. An exception in it is kept, no later
/// decision is asked for, and `stop` tells the walk's observer to end the walk.
pub struct PyPolicy<'py, 'a> {
    f: Bound<'py, PyAny>,
    at_pass: bool,
    times: Vec<f64>,
    steps: usize,
    ws: Option<Workspace>,
    pub error: Option<PyErr>,
    stop: &'a Cell<bool>,
}

impl<'py, 'a> PyPolicy<'py, 'a> {
    /// The policy `f` (its `decides_at_pass` and `decision_times` attributes, if any, say
    /// when else it decides).
    pub fn new(f: &Bound<'py, PyAny>, stop: &'a Cell<bool>) -> PyResult<Self> {
        if !f.is_callable() {
            return Err(invalid(
                "policy is not callable: f(ctx) with ctx a strider.WalkContext",
            ));
        }
        let at_pass = f
            .getattr_opt("decides_at_pass")?
            .map(|a| a.is_truthy())
            .transpose()?
            .unwrap_or(false);
        let times: Vec<f64> = match f.getattr_opt("decision_times")? {
            Some(t) => t.extract().map_err(|_| {
                invalid(
                    "policy.decision_times: accepted: a sequence of times (s) after the touchdown",
                )
            })?,
            None => Vec::new(),
        };
        if !times.iter().all(|t| t.is_finite() && *t > 0.0)
            || !times.windows(2).all(|w| w[0] < w[1])
        {
            return Err(invalid(format!(
                "policy.decision_times = {times:?}; accepted: increasing times > 0 s after the touchdown"
            )));
        }
        Ok(PyPolicy {
            f: f.clone(),
            at_pass,
            times,
            steps: 0,
            ws: None,
            error: None,
            stop,
        })
    }

    fn decide(
        &mut self,
        event: &'static str,
        k: Option<usize>,
        sim: &Simulation,
        ctrl: &mut WalkingController,
    ) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.try_decide(event, k, sim, ctrl) {
            self.error = Some(e);
            self.stop.set(true);
        }
    }

    fn try_decide(
        &mut self,
        event: &'static str,
        k: Option<usize>,
        sim: &Simulation,
        ctrl: &mut WalkingController,
    ) -> PyResult<()> {
        let py = self.f.py();
        let (q, v) = sim.y.as_slice().split_at(NQ);
        let ws = self.ws.get_or_insert_with(|| Workspace::new(&sim.biped));
        let feet = sim.biped.feet_now(ws, &sim.mode, q, v);
        let ctx = Bound::new(
            py,
            WalkContext {
                event,
                k,
                step: if event == "touchdown" {
                    self.steps
                } else {
                    self.steps.saturating_sub(1)
                },
                t: sim.t,
                q: q.to_vec(),
                v: v.to_vec(),
                phase: ctrl.phase.number(),
                stance: match ctrl.phase.stance() {
                    strider_biped::Side::Left => "left",
                    strider_biped::Side::Right => "right",
                },
                phase_start: ctrl.phase_start,
                footfall: ctrl.last_touchdown,
                forces: crate::biped::forces_world(&feet),
                splay_setpoints: ctrl.splay_setpoints,
                params: ctrl.params,
                params_changed: false,
            },
        )?;
        self.f.call1((ctx.clone(),))?;
        let c = ctx.borrow();
        if let Some(i) = c.splay_setpoints.iter().position(|s| !s.is_finite()) {
            return Err(invalid(format!(
                "the policy set splay_setpoints[{i}] = {}; accepted: finite (rad)",
                c.splay_setpoints[i]
            )));
        }
        ctrl.splay_setpoints = c.splay_setpoints;
        if c.params_changed {
            ctrl.params = c.params;
        }
        Ok(())
    }
}

impl StepPolicy for PyPolicy<'_, '_> {
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.decide("touchdown", None, sim, ctrl);
        self.steps += 1;
    }
    fn decides_at_pass(&self) -> bool {
        self.at_pass
    }
    fn at_pass(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.decide("pass", None, sim, ctrl);
    }
    fn decision_times(&self) -> &[f64] {
        &self.times
    }
    fn at_time(&mut self, k: usize, sim: &Simulation, ctrl: &mut WalkingController) {
        self.decide("time", Some(k), sim, ctrl);
    }
}
