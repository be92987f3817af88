//! Walking the biped and its gait tools: the walk's per-step table, the periodic 2D gait
//! with its Floquet multipliers, the embedded 3D gait family.
//!
//! Thin wrappers over the library calls the CLI makes: the walk's keyword arguments become
//! a [`WalkSpec`] (as `strider biped walk`'s flags do), [`run_walk`] walks it and the
//! library's [`strider_walk::WalkReport`] is what Python gets (its `summary` serialized is
//! the CLI's `--json`); [`find_periodic_gait`] and [`GaitFamily::summary`] likewise.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use strider_biped::AlignerParams;
use strider_gait::{find_periodic_gait, PeriodicGaitSpec};
use strider_walk::{
    read_walk_config, read_walk_config_over, run_walk, run_walk_with_policy, ControllerName,
    FamilySource, FootPlacement, GaitFamily, Start, StartKind, TorsoPush, WalkMode, WalkReport,
    WalkResult, WalkSpec,
};

use crate::arrays::{from_py, to_py};
use crate::biped::{Biped, Recorder};
use crate::errors::{self, invalid};
use crate::outcome::Fall;
use crate::policy::PyPolicy;

/// Largest number of steps of one biped walk (its table is kept in memory).
pub const MAX_BIPED_STEPS: usize = 100_000;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(biped_walk_raw, m)?)?;
    m.add_function(wrap_pyfunction!(walk_spec, m)?)?;
    m.add_function(wrap_pyfunction!(periodic_gait, m)?)?;
    m.add_function(wrap_pyfunction!(gait_family, m)?)?;
    m.add_function(wrap_pyfunction!(compute_gait_family, m)?)?;
    Ok(())
}

fn walk_mode(mode: &str) -> PyResult<WalkMode> {
    match mode {
        "2d" => Ok(WalkMode::TwoD),
        "3d" => Ok(WalkMode::ThreeD),
        _ => Err(invalid(format!(
            "mode = {mode:?}; accepted: \"2d\", \"3d\""
        ))),
    }
}

fn controller_name(controller: &str) -> PyResult<ControllerName> {
    Ok(match controller {
        "none" => ControllerName::None,
        "predictor" => ControllerName::Predictor,
        "symmetry" => ControllerName::Symmetry,
        "capture" => ControllerName::Capture,
        "xcom" => ControllerName::Xcom,
        "lqr" => ControllerName::Lqr,
        _ => {
            return Err(invalid(format!(
                "controller = {controller:?}; accepted: \"none\", \"predictor\", \"symmetry\", \"capture\", \"xcom\", \"lqr\""
            )))
        }
    })
}

fn finite_pair(name: &str, p: (f64, f64)) -> PyResult<(f64, f64)> {
    if p.0.is_finite() && p.1.is_finite() {
        Ok(p)
    } else {
        Err(invalid(format!(
            "{name} = {p:?}; accepted: two finite numbers"
        )))
    }
}

fn gains(name: &str, p: (f64, f64)) -> PyResult<AlignerParams> {
    let (kp, kd) = finite_pair(name, p)?;
    Ok(AlignerParams { kp, kd })
}

/// The keyword arguments of `strider.biped_walk` (those of `strider biped walk`'s flags).
pub struct WalkKwargs<'a> {
    pub biped: Option<&'a Biped>,
    /// `"2d"`/`"3d"`; `None`: 2D, or the preset's mode.
    pub mode: Option<&'a str>,
    /// A thesis setup (`strider biped walk --preset`): its model and parameters are the base
    /// the other arguments change.
    pub preset: Option<&'a str>,
    pub controller: &'a str,
    pub steps: usize,
    pub params: Option<&'a str>,
    pub aligner: Option<(f64, f64)>,
    pub aligner_ramp: Option<usize>,
    pub aligner_start: Option<(f64, f64)>,
    pub family: Option<PathBuf>,
    pub start: Option<&'a str>,
    pub v_ref: Option<f64>,
    pub v_ramp: Option<(f64, f64)>,
    pub noise: f64,
    pub seed: u64,
    pub push: Option<(f64, f64, f64)>,
    pub step_down: Option<(f64, f64)>,
    pub sample_dt: f64,
}

impl WalkKwargs<'_> {
    /// The walk these arguments describe, built as the CLI builds it from its flags
    /// (`crates/strider/src/walk.rs`, `WalkArgs::spec`): the library's spec and its
    /// schedule methods, so the two cannot drift apart in meaning.
    pub fn spec(&self) -> PyResult<WalkSpec> {
        let preset = self
            .preset
            .map(strider_walk::Preset::from_name)
            .transpose()
            .map_err(errors::walk)?;
        let mut spec = match (preset, self.mode) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "give preset= or mode=, not both (a preset fixes the mode)",
                ))
            }
            (Some(p), None) => p.spec(),
            (None, m) => WalkSpec::new(walk_mode(m.unwrap_or("2d"))?),
        };
        let (params, table) = match self.params {
            Some(text) => {
                read_walk_config_over(&spec.params, text, "params").map_err(errors::walk)?
            }
            None => (spec.params, None),
        };
        let name = controller_name(self.controller)?;
        let lqr = name == ControllerName::Lqr;
        if !lqr && (self.family.is_some() || self.start.is_some()) {
            return Err(invalid("family= and start= are for controller=\"lqr\""));
        }
        if !lqr && table.is_some() {
            return Err(invalid(
                "params has a [step_lqr] table (a walk under the step LQR): add controller=\"lqr\"",
            ));
        }
        if let Some(b) = self.biped {
            spec.model = b.b.config.clone();
        }
        spec.params = params;
        spec.placement = name.placement();
        if let FootPlacement::Lqr { family, .. } = &mut spec.placement {
            *family = match (&self.family, &table) {
                (Some(p), _) => FamilySource::File(std::fs::canonicalize(p).map_err(|e| {
                    invalid(format!("family = {:?}: {e}", p.display().to_string()))
                })?),
                (None, Some(t)) => t.family.clone(),
                (None, None) => FamilySource::Default,
            };
        }
        let start = match self.start {
            None => table.map(|t| t.start),
            Some("push") => Some(StartKind::Push),
            Some("gait") => Some(StartKind::Gait),
            Some(s) => {
                return Err(invalid(format!(
                    "start = {s:?}; accepted: \"push\", \"gait\""
                )))
            }
        };
        spec.start = match start {
            Some(StartKind::Push) => Start::Push,
            Some(StartKind::Gait) => Start::FamilyGait,
            None => Start::Auto,
        };
        let to = match self.aligner {
            Some(a) => gains("aligner", a)?,
            None => spec.params.aligner,
        };
        match self.aligner_ramp {
            Some(n) => {
                let from = self
                    .aligner_start
                    .map(|a| gains("aligner_start", a))
                    .transpose()?;
                spec.ramp_aligner(n, to, from);
            }
            None if self.aligner_start.is_some() => {
                return Err(invalid("aligner_start= is the start of aligner_ramp="))
            }
            None => spec.params.aligner = to,
        }
        match (self.v_ref, self.v_ramp) {
            (Some(_), Some(_)) => return Err(invalid("give v_ref= or v_ramp=, not both")),
            (Some(v), None) => spec.params.set_speed_reference(v),
            (None, Some(r)) => {
                let (v0, v1) = finite_pair("v_ramp", r)?;
                spec.ramp_speed(v0, v1);
            }
            (None, None) => {}
        }
        if self.steps > MAX_BIPED_STEPS {
            return Err(invalid(format!(
                "steps = {}; accepted: at most {MAX_BIPED_STEPS} (the per-step table is kept in memory)",
                self.steps
            )));
        }
        spec.run.steps = self.steps;
        spec.run.simulation.sample_dt = self.sample_dt;
        spec.run.disturbances.noise = self.noise;
        spec.run.disturbances.seed = self.seed;
        spec.run.disturbances.push = match self.push {
            None => None,
            Some((step, phase, dvy)) => {
                if !(step >= 0.0 && step.fract() == 0.0) {
                    return Err(invalid(format!(
                        "push = {:?}; accepted: a whole STEP >= 0",
                        (step, phase, dvy)
                    )));
                }
                Some(TorsoPush::sideways(step as usize, phase, dvy))
            }
        };
        if let Some(sd) = self.step_down {
            let (x, dz) = finite_pair("step_down", sd)?;
            spec.model.floor_shape = strider_contact::FloorShape::Step {
                x,
                before: 0.0,
                after: dz,
            };
        }
        Ok(spec)
    }
}

/// The per-step table as a dict of arrays (stance: 0 left, 1 right; v_ref NaN when speed
/// control is off).
fn steps_table<'py>(py: Python<'py>, r: &WalkResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let s = &r.steps;
    macro_rules! col {
        ($name:literal, $e:expr) => {
            d.set_item(
                $name,
                PyArray1::from_vec(py, s.iter().map($e).collect::<Vec<_>>()),
            )?;
        };
    }
    col!("step", |m| m.step as u64);
    col!("stance", |m| m.stance.map_or(-1i64, |x| x.index() as i64));
    col!("t_start", |m| m.t_start);
    col!("step_time", |m| m.step_time);
    col!("step_length", |m| m.step_length);
    col!("speed", |m| m.speed);
    col!("clearance", |m| m.clearance);
    col!("mean_power", |m| m.mean_power);
    col!("positive_power", |m| m.positive_power);
    col!("peak_power", |m| m.peak_power);
    col!("specific_resistance", |m| m.specific_resistance);
    col!("floor_dissipation", |m| m.floor_dissipation);
    col!("penetration", |m| m.penetration);
    col!("hip_drop", |m| m.hip_drop);
    col!("torso_y", |m| m.torso_y);
    col!("torso_vy", |m| m.torso_vy);
    col!("v_ref", |m| m.v_ref.unwrap_or(f64::NAN));
    col!("aligner_kp", |m| m.aligner_kp);
    Ok(d)
}

/// A walk report for Python: the summary (the CLI's `--json`), the table, the outcome.
fn report_dict<'py>(
    py: Python<'py>,
    spec: &WalkSpec,
    report: &WalkReport,
    samples: Option<Recorder>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = &report.result;
    let d = PyDict::new(py);
    d.set_item("summary", to_py(py, &report.summary)?)?;
    d.set_item("steps", steps_table(py, r)?)?;
    d.set_item(
        "fall",
        r.fell.as_ref().map(|f| Fall::biped(f, Some(r.steps_taken))),
    )?;
    d.set_item(
        "numerical_failure",
        r.numerical_failure
            .as_ref()
            .map(|f| Fall::biped_numerical(f, Some(r.steps_taken))),
    )?;
    d.set_item("final_state", PyArray1::from_slice(py, &r.final_state))?;
    d.set_item("footfalls", to_py(py, &r.footfalls)?)?;
    d.set_item(
        "decisions",
        to_py(py, &report.lqr.as_ref().map(|l| &l.decisions))?,
    )?;
    d.set_item("params", to_py(py, &report.params)?)?;
    d.set_item("spec", to_py(py, spec)?)?;
    if let Some(s) = samples {
        d.set_item("samples", s.into_dict(py)?)?;
    }
    Ok(d)
}

/// The walk spec of :func:`strider.biped_walk`'s keyword arguments as a dict (the
/// library's ``WalkSpec``: model, params, placement, start, run); pass it back as
/// ``biped_walk(spec=...)`` to replay the walk.
#[pyfunction(name = "_walk_spec")]
#[pyo3(signature = (*, biped=None, mode=None, preset=None, controller="none", steps=20, params=None, aligner=None, aligner_ramp=None, aligner_start=None, family=None, start=None, v_ref=None, v_ramp=None, noise=None, seed=1, push=None, step_down=None, sample_dt=None))]
#[allow(clippy::too_many_arguments)]
fn walk_spec<'py>(
    py: Python<'py>,
    biped: Option<&Biped>,
    mode: Option<&str>,
    preset: Option<&str>,
    controller: &str,
    steps: usize,
    params: Option<&str>,
    aligner: Option<(f64, f64)>,
    aligner_ramp: Option<usize>,
    aligner_start: Option<(f64, f64)>,
    family: Option<PathBuf>,
    start: Option<&str>,
    v_ref: Option<f64>,
    v_ramp: Option<(f64, f64)>,
    noise: Option<f64>,
    seed: u64,
    push: Option<(f64, f64, f64)>,
    step_down: Option<(f64, f64)>,
    sample_dt: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let run = strider_walk::RunOptions::default();
    let k = WalkKwargs {
        biped,
        mode,
        preset,
        controller,
        steps,
        params,
        aligner,
        aligner_ramp,
        aligner_start,
        family,
        start,
        v_ref,
        v_ramp,
        noise: noise.unwrap_or(run.disturbances.noise),
        seed,
        push,
        step_down,
        sample_dt: sample_dt.unwrap_or(run.simulation.sample_dt),
    };
    to_py(py, &k.spec()?)
}

/// Walks the biped from a spec (a dict as :func:`_walk_spec` returns; missing fields take
/// the defaults) and returns the report as a dict; :func:`strider.biped_walk` wraps it.
/// ``policy``: a Python callable ``f(ctx)`` deciding at every step (see
/// :class:`WalkContext`); the walk then runs with the GIL held.
#[pyfunction(name = "_biped_walk")]
#[pyo3(signature = (spec, *, record=false, policy=None))]
fn biped_walk_raw<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    record: bool,
    policy: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec: WalkSpec = from_py("spec", spec)?;
    let (steps, dt) = (spec.run.steps, spec.run.simulation.sample_dt);
    if steps > MAX_BIPED_STEPS {
        return Err(invalid(format!(
            "run.steps = {steps}; accepted: at most {MAX_BIPED_STEPS} (the per-step table is kept in memory)"
        )));
    }
    // A step lasts at most run.max_step_time; bound the samples kept before walking.
    let most = steps as f64 * spec.run.max_step_time / dt;
    if record && most > crate::biped::MAX_RECORD as f64 {
        return Err(invalid(format!(
            "record: up to {most:.0} samples ({steps} steps of up to {} s every {dt} s); accepted: at most {}",
            spec.run.max_step_time,
            crate::biped::MAX_RECORD
        )));
    }
    let mut samples = record.then(Recorder::default);
    let report = match policy {
        None => {
            let samples = &mut samples;
            py.detach(|| {
                run_walk(&spec, |s| {
                    if let Some(r) = samples.as_mut() {
                        r.add(s);
                    }
                    std::ops::ControlFlow::Continue(())
                })
            })
            .map_err(errors::walk)?
        }
        Some(f) => {
            // An exception in the policy ends the walk at the next sample.
            let stop = std::cell::Cell::new(false);
            let mut pol = PyPolicy::new(f, &stop)?;
            let r = run_walk_with_policy(&spec, &mut pol, |s| {
                if let Some(r) = samples.as_mut() {
                    r.add(s);
                }
                if stop.get() {
                    std::ops::ControlFlow::Break(())
                } else {
                    std::ops::ControlFlow::Continue(())
                }
            });
            if let Some(e) = pol.error.take() {
                return Err(e);
            }
            r.map_err(errors::walk)?
        }
    };
    report_dict(py, &spec, &report, samples)
}

/// The periodic 2D gait of the thesis' controller and its step-to-step Floquet multipliers,
/// as ``strider biped gait --mode 2d --json`` (Newton on the step map from a 20-step walk,
/// step-map integrations at ``rtol``, default 1e-9). Returns a dict: ``residual``,
/// ``iterations``, ``step_time`` (s), ``multipliers`` (complex array, largest modulus
/// first; -1 is the mirrored sideways translation), ``state`` (29: q then v at the state-1
/// touchdown) and ``json`` (the CLI's JSON).
#[pyfunction]
#[pyo3(signature = (*, biped=None, params=None, rtol=None))]
fn periodic_gait<'py>(
    py: Python<'py>,
    biped: Option<&Biped>,
    params: Option<&str>,
    rtol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PeriodicGaitSpec::default();
    let spec = PeriodicGaitSpec {
        model: biped.map_or(d.model.clone(), |b| b.b.config.clone()),
        params: match params {
            Some(text) => {
                read_walk_config(WalkMode::TwoD, text, "params")
                    .map_err(errors::walk)?
                    .0
            }
            None => d.params,
        },
        rtol: rtol.unwrap_or(d.rtol),
        ..d
    };
    let g = py
        .detach(|| find_periodic_gait(&spec))
        .map_err(errors::gait)?;
    let out = PyDict::new(py);
    out.set_item("residual", g.residual)?;
    out.set_item("iterations", g.iterations)?;
    out.set_item("step_time", g.step_time)?;
    let m: Vec<numpy::Complex64> = g
        .multipliers
        .iter()
        .map(|z| numpy::Complex64::new(z[0], z[1]))
        .collect();
    out.set_item("multipliers", PyArray1::from_vec(py, m))?;
    out.set_item("state", PyArray1::from_slice(py, &g.state.y))?;
    out.set_item("json", to_py(py, &g.summary())?)?;
    Ok(out)
}

/// The 3D gait family embedded in Strider (``data/family3d.json``; or ``family``, the path
/// of a ``family.json`` that ``strider biped gait --mode 3d --out`` writes): one periodic
/// gait per aligner level, continued down to the aligner off, each with its step-to-step
/// LQR. Returns a dict: ``summary`` (``strider biped gait --mode 3d --json``: ``levels``
/// with ``kp``, ``kd``, ``step_time``, ``residual``, ``open_loop_radius``,
/// ``closed_loop_radius``, ``orbit_closed_loop_radius``, ``splay``; ``at``, ``rtol``,
/// ``eps``, ``tol``, ``pieces``) and ``gaits``, per gait ``open_loop`` / ``closed_loop``
/// multipliers (complex arrays), ``A``, ``B``, ``K``, ``x_star`` and ``state``.
#[pyfunction]
#[pyo3(signature = (family=None))]
fn gait_family<'py>(py: Python<'py>, family: Option<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
    let source = family.map_or(FamilySource::Default, FamilySource::File);
    let f: GaitFamily = source.load().map_err(errors::walk)?;
    let d = PyDict::new(py);
    d.set_item("summary", to_py(py, &f.summary())?)?;
    let cplx = |v: &[[f64; 2]]| -> Vec<numpy::Complex64> {
        v.iter()
            .map(|z| numpy::Complex64::new(z[0], z[1]))
            .collect()
    };
    let gaits = pyo3::types::PyList::empty(py);
    for g in &f.gaits {
        let e = PyDict::new(py);
        e.set_item("kp", g.aligner.kp)?;
        e.set_item("kd", g.aligner.kd)?;
        e.set_item("open_loop", PyArray1::from_vec(py, cplx(&g.open_loop)))?;
        e.set_item("closed_loop", PyArray1::from_vec(py, cplx(&g.closed_loop)))?;
        e.set_item("A", crate::arrays::rows(py, &g.a)?)?;
        e.set_item("B", crate::arrays::rows(py, &g.b)?)?;
        e.set_item("K", crate::arrays::rows(py, &g.gain)?)?;
        e.set_item("x_star", PyArray1::from_slice(py, &g.x_star))?;
        e.set_item("state", PyArray1::from_slice(py, &g.state.y))?;
        e.set_item("step_time", g.step_time)?;
        gaits.append(e)?;
    }
    d.set_item("gaits", gaits)?;
    Ok(d)
}

/// Computes a 3D gait family, as ``strider biped gait --mode 3d --out DIR``: the periodic
/// gait at each aligner level by continuation, its step-to-step LQR and, with ``pieces >
/// 1``, its orbit's periodic LQR (minutes per level). ``spec``: the library's
/// ``FamilySpec`` as a dict (``model``, ``params``, ``levels`` [{``kp``, ``kd``}, ...],
/// ``at``, ``rtol``, ``eps``, ``tol``, ``weights``, ``guess_steps``, ``pieces``,
/// ``orbit_weights``, ``orbit_splay_range``; missing keys take the defaults, which are
/// those of the embedded family); ``out``: a path to write ``family.json`` to (what
/// ``biped_walk(controller="lqr", family=out)`` and :func:`gait_family` read);
/// ``progress``: a callable ``f(kind, kp)`` called after each gait (``"gait"``) and orbit
/// (``"orbit"``); an exception there is re-raised when the computation ends. Returns the
/// summary (as :func:`gait_family`'s ``summary``). The GIL is held (for ``progress``).
#[pyfunction]
#[pyo3(signature = (spec=None, *, out=None, progress=None))]
fn compute_gait_family<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec: strider_gait::FamilySpec = match spec {
        Some(d) => from_py("spec", d)?,
        None => strider_gait::FamilySpec::default(),
    };
    spec.validate().map_err(errors::gait)?;
    let mut error: Option<PyErr> = None;
    let family = strider_gait::compute_family(&spec, |p| {
        let Some(f) = progress else { return };
        if error.is_some() {
            return;
        }
        let (kind, kp) = match p {
            strider_gait::FamilyProgress::Gait(g) => ("gait", g.aligner.kp),
            strider_gait::FamilyProgress::Orbit(o) => ("orbit", o.aligner.kp),
            strider_gait::FamilyProgress::Resumed { .. } => return,
        };
        if let Err(e) = f.call1((kind, kp)) {
            error = Some(e);
        }
    })
    .map_err(errors::gait)?;
    if let Some(e) = error {
        return Err(e);
    }
    if let Some(path) = out {
        let mut text =
            serde_json::to_string(&family).map_err(|e| errors::failure(e.to_string()))?;
        text.push('\n');
        std::fs::write(&path, text)
            .map_err(|e| errors::failure(format!("writing {}: {e}", path.display())))?;
    }
    to_py(py, &family.summary())
}
