//! Walking the biped and its gait tools: the walk's per-step table, the periodic 2D gait
//! with its Floquet multipliers, the embedded 3D gait family.
//!
//! Thin wrappers over the library calls the CLI makes (`strider_gait::walk_with`,
//! `gait::find_gait`, `step_lqr::GaitFamily`). The translation of the walk's options into
//! `WalkParams`/`WalkOptions` mirrors `crates/strider/src/biped_walk.rs::walk_cmd` until
//! that becomes one library call (issue 10); the tests compare both against the CLI's
//! JSON, so a drift shows.

use std::ops::ControlFlow;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use strider_biped::{AlignerParams, Biped as RsBiped};
use strider_gait::gait::{find_gait, guess_from_walk, GaitOptions, GaitState, SectionEvent};
use strider_gait::step_lqr::{GaitFamily, LqrPolicy};
use strider_gait::walk::Push;
use strider_gait::{
    walk_with, AlignerRamp, Disturbances, Placement, SpeedControl, StepPolicy, WalkMode,
    WalkOptions, WalkParams, WalkResult,
};

use crate::arrays::to_py;
use crate::biped::{Biped, Recorder};
use crate::errors::{self, invalid};
use crate::outcome::Fall;

/// Largest number of steps of one biped walk (its table is kept in memory).
pub const MAX_BIPED_STEPS: usize = 100_000;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(biped_walk_raw, m)?)?;
    m.add_function(wrap_pyfunction!(periodic_gait, m)?)?;
    m.add_function(wrap_pyfunction!(gait_family, m)?)?;
    Ok(())
}

// The CLI's constants for the foot-placement controllers (biped_walk.rs), mirrored.
const SYMMETRY_GAIN: f64 = 1.0;
const SYMMETRY_POSITION_GAIN: f64 = 0.0;
const ENGAGE_AFTER: usize = 3;

fn params_for(mode: &str, toml_text: Option<&str>) -> PyResult<WalkParams> {
    let base = match mode {
        "2d" => WalkParams::two_d(),
        "3d" => WalkParams::three_d(),
        _ => {
            return Err(invalid(format!(
                "mode = {mode:?}; accepted: \"2d\", \"3d\""
            )))
        }
    };
    let Some(text) = toml_text else {
        return Ok(base);
    };
    // Missing fields take the mode's defaults: merge the text over the defaults' TOML.
    let ser = |e: toml::ser::Error| errors::failure(e.to_string());
    let mut table: toml::Table = toml::from_str(&toml::to_string(&base).map_err(ser)?)
        .map_err(|e| invalid(e.to_string()))?;
    let user: toml::Table = toml::from_str(text).map_err(|e| invalid(format!("params: {e}")))?;
    if user.contains_key("step_lqr") {
        return Err(invalid(
            "params: a [step_lqr] table is for the CLI's walk.toml; use controller=\"lqr\" with family= instead",
        ));
    }
    for (k, v) in user {
        table.insert(k, v);
    }
    let p: WalkParams = toml::Value::Table(table)
        .try_into()
        .map_err(|e| invalid(format!("params: {e}")))?;
    p.validate().map_err(errors::gait)?;
    Ok(p)
}

fn placement(controller: &str) -> PyResult<Placement> {
    Ok(match controller {
        "none" => Placement::Fixed,
        "predictor" => Placement::Predictor { y_desired: 0.0 },
        "symmetry" => Placement::SymmetryContinuous {
            gain: SYMMETRY_GAIN,
            position_gain: SYMMETRY_POSITION_GAIN,
            y_line: 0.0,
        },
        "capture" => Placement::CapturePoint { offset: 0.05 },
        "xcom" => Placement::Xcom {
            offset: 0.01,
            gain: 1.0,
            step_time: 0.8,
            max_horizon: 0.4,
        },
        "lqr" => Placement::Fixed,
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

/// The family and start of a walk under the step-to-step LQR (as the CLI's `lqr_walk`).
struct LqrWalk {
    policy: LqrPolicy,
    start: Option<(GaitState, SectionEvent)>,
    family: String,
    start_name: &'static str,
}

fn lqr_walk(
    biped: &RsBiped,
    params: &WalkParams,
    options: &WalkOptions,
    family: Option<&str>,
    start: Option<&str>,
) -> PyResult<LqrWalk> {
    if params.mode != WalkMode::ThreeD {
        return Err(invalid(
            "controller=\"lqr\" walks in 3D: it needs mode=\"3d\"",
        ));
    }
    let (fam, source) = match family {
        None => (
            GaitFamily::default_3d().map_err(errors::gait)?,
            "default".to_string(),
        ),
        Some(text) => (
            GaitFamily::from_json(text).map_err(errors::gait)?,
            "given".to_string(),
        ),
    };
    fam.check(&biped.config, params)
        .map_err(|e| invalid(format!("{e} (family {source})")))?;
    let matching = fam.gait_at(params.aligner);
    let gait_start = match start {
        Some("push") => false,
        Some("gait") => true,
        None => options.aligner_ramp.is_none() && matching.is_some(),
        Some(s) => {
            return Err(invalid(format!(
                "start = {s:?}; accepted: \"push\", \"gait\""
            )))
        }
    };
    let start_state = if gait_start {
        let g = matching.ok_or_else(|| {
            invalid(format!(
                "start=\"gait\": family {source} has no gait at aligner {},{}",
                params.aligner.kp, params.aligner.kd
            ))
        })?;
        Some((g.state.clone(), g.at))
    } else {
        None
    };
    Ok(LqrWalk {
        policy: fam
            .policy(if start_state.is_none() {
                ENGAGE_AFTER
            } else {
                0
            })
            .map_err(errors::gait)?,
        start: start_state,
        family: source,
        start_name: if gait_start { "gait" } else { "push" },
    })
}

/// The summary JSON of `strider biped walk --json` (crates/strider/src/biped_walk.rs).
fn summary_json(params: &WalkParams, r: &WalkResult, lqr: Option<&LqrWalk>) -> serde_json::Value {
    let g = r.summary(r.steps.len().min(4));
    let mut s = serde_json::json!({
        "mode": if params.mode == WalkMode::TwoD { "2d" } else { "3d" },
        "steps_taken": r.steps_taken,
        "fell": r.fell,
        "duration": r.duration,
        "step_time": g.step_time,
        "step_length": g.step_length,
        "speed": g.speed,
        "clearance": g.clearance,
        "mean_power": g.mean_power,
        "positive_power": g.positive_power,
        "peak_power": g.peak_power,
        "specific_resistance": g.specific_resistance,
        "floor_dissipation": g.floor_dissipation,
        "penetration": g.penetration,
        "hip_drop": g.hip_drop,
        "averaged_steps": g.steps,
        "integrator": r.stats,
    });
    if let Some(l) = lqr {
        let (_, _, yaw) = strider_biped::torso_orientation(&r.final_state).euler_angles();
        s["controller"] = "lqr".into();
        s["family"] = l.family.clone().into();
        s["start"] = l.start_name.into();
        s["final_heading"] = yaw.into();
        s["decisions"] = l.policy.decisions().len().into();
    }
    s
}

/// The per-step table as a dict of float arrays (stance: 0 left, 1 right; v_ref NaN when
/// speed control is off).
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

/// Walks the biped under the thesis' state-machine controller; the keyword arguments are
/// ``strider biped walk``'s flags. Returns ``(summary, steps, fall, final_state,
/// samples)``; :func:`strider.biped_walk` wraps it.
#[pyfunction(name = "_biped_walk")]
#[pyo3(signature = (*, biped=None, mode="2d", controller="none", steps=20, params=None, aligner=None, aligner_ramp=None, aligner_start=None, family=None, start=None, v_ref=None, v_ramp=None, noise=0.0, seed=1, push=None, step_down=None, sample_dt=2e-3, record=false))]
#[allow(clippy::too_many_arguments)]
fn biped_walk_raw<'py>(
    py: Python<'py>,
    biped: Option<&Biped>,
    mode: &str,
    controller: &str,
    steps: usize,
    params: Option<&str>,
    aligner: Option<(f64, f64)>,
    aligner_ramp: Option<usize>,
    aligner_start: Option<(f64, f64)>,
    family: Option<&str>,
    start: Option<&str>,
    v_ref: Option<f64>,
    v_ramp: Option<(f64, f64)>,
    noise: f64,
    seed: u64,
    push: Option<(f64, f64, f64)>,
    step_down: Option<(f64, f64)>,
    sample_dt: f64,
    record: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut b = match biped {
        Some(b) => b.b.clone(),
        None => RsBiped::new(strider_biped::BipedConfig::default()).map_err(errors::biped)?,
    };
    if steps > MAX_BIPED_STEPS {
        return Err(invalid(format!(
            "steps = {steps}; accepted: at most {MAX_BIPED_STEPS} (the per-step table is kept in memory)"
        )));
    }
    // Infinity is accepted: no samples (what a walk without output needs).
    if sample_dt.is_nan() || sample_dt <= 0.0 {
        return Err(invalid(format!("sample_dt = {sample_dt}; accepted: > 0 s")));
    }
    if record && (steps as f64) * 3.0 / sample_dt > crate::biped::MAX_RECORD as f64 {
        return Err(invalid(format!(
            "record: about {:.0} samples ({steps} steps of up to 3 s at {sample_dt} s); accepted: at most {}",
            steps as f64 * 3.0 / sample_dt,
            crate::biped::MAX_RECORD
        )));
    }
    let mut p = params_for(mode, params)?;
    let lqr_on = controller == "lqr";
    if !lqr_on && (family.is_some() || start.is_some()) {
        return Err(invalid("family= and start= are for controller=\"lqr\""));
    }
    let own_aligner = p.aligner;
    if let Some(a) = aligner {
        let (kp, kd) = finite_pair("aligner", a)?;
        p.aligner = AlignerParams { kp, kd };
    }
    let mut options = WalkOptions {
        steps,
        sample_dt,
        ..Default::default()
    };
    if let Some(n) = aligner_ramp {
        let s = match aligner_start {
            Some(a) => {
                let (kp, kd) = finite_pair("aligner_start", a)?;
                AlignerParams { kp, kd }
            }
            None if lqr_on => own_aligner,
            None => AlignerParams {
                kp: 500.0,
                kd: 50.0,
            },
        };
        options.aligner_ramp = Some(AlignerRamp {
            steps: n,
            kp: p.aligner.kp,
            kd: p.aligner.kd,
        });
        p.aligner = s;
    }
    if let Some(v) = v_ref {
        let s = p.speed.get_or_insert(SpeedControl::tuned(v));
        s.v_ref = v;
    }
    if let Some(r) = v_ramp {
        let (v0, v1) = finite_pair("v_ramp", r)?;
        p.speed.get_or_insert(SpeedControl::tuned(v0));
        options.v_ramp = Some((v0, v1));
    }
    options.placement = placement(controller)?;
    if controller != "none" && p.mode == WalkMode::TwoD {
        return Err(invalid(
            "controller= places the feet sideways: it needs mode=\"3d\"",
        ));
    }
    if !(noise.is_finite() && noise >= 0.0) {
        return Err(invalid(format!(
            "noise = {noise}; accepted: finite and >= 0 m/s"
        )));
    }
    options.disturbances = Disturbances {
        noise,
        seed,
        push: None,
    };
    if let Some((step, phase, dvy)) = push {
        if !(step >= 0.0 && (0.0..=1.5).contains(&phase) && dvy.is_finite()) {
            return Err(invalid(format!(
                "push = {:?}; accepted: STEP >= 0, 0 <= PHASE <= 1.5, finite DVY",
                (step, phase, dvy)
            )));
        }
        options.disturbances.push = Some(Push {
            step: step as usize,
            phase,
            delta_v: [0.0, dvy, 0.0],
        });
    }
    let mut lqr = if lqr_on {
        Some(lqr_walk(&b, &p, &options, family, start)?)
    } else {
        None
    };
    if let Some(sd) = step_down {
        let (x, dz) = finite_pair("step_down", sd)?;
        b.config.floor_shape = strider_contact::FloorShape::Step {
            x,
            before: 0.0,
            after: dz,
        };
    }
    let mut samples = record.then(Recorder::default);
    let result = {
        let lqr = &mut lqr;
        let samples = &mut samples;
        py.detach(|| {
            let start = lqr
                .as_ref()
                .and_then(|l| l.start.as_ref().map(|(s, at)| (s, *at)));
            let mut policy = lqr.as_ref().map(|l| l.policy.clone());
            let r = walk_with(
                &b,
                &p,
                &options,
                start,
                policy.as_mut().map(|p| p as &mut dyn StepPolicy),
                |s| {
                    if let Some(r) = samples.as_mut() {
                        r.add(s);
                    }
                    ControlFlow::Continue(())
                },
            );
            if let (Some(l), Some(pol)) = (lqr.as_mut(), policy) {
                l.policy = pol;
            }
            r
        })
        .map_err(errors::gait)?
    };
    let d = PyDict::new(py);
    d.set_item(
        "summary",
        to_py(py, &summary_json(&p, &result, lqr.as_ref()))?,
    )?;
    d.set_item("steps", steps_table(py, &result)?)?;
    d.set_item(
        "fall",
        result
            .fell
            .as_ref()
            .map(|f| Fall::biped(f, Some(result.steps_taken))),
    )?;
    d.set_item("final_state", PyArray1::from_slice(py, &result.final_state))?;
    d.set_item("touchdowns", to_py(py, &result.touchdowns)?)?;
    if let Some(r) = samples {
        d.set_item("samples", r.into_dict(py)?)?;
    }
    Ok(d)
}

/// The periodic 2D gait of the thesis' controller and its step-to-step Floquet multipliers,
/// as ``strider biped gait --mode 2d --json`` (Newton on the step map from a 20-step walk,
/// step-map integrations at ``rtol``, default 1e-9). Returns a dict: ``residual``,
/// ``iterations``, ``step_time`` (s), ``multipliers`` (complex array, largest modulus
/// first; -1 is the mirrored sideways translation), ``state`` (29: q then v at the state-1
/// touchdown).
#[pyfunction]
#[pyo3(signature = (*, biped=None, params=None, rtol=None))]
fn periodic_gait<'py>(
    py: Python<'py>,
    biped: Option<&Biped>,
    params: Option<&str>,
    rtol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let rtol = rtol.unwrap_or(1e-9);
    if !(rtol > 0.0 && rtol < 1e-3) {
        return Err(invalid(format!("rtol = {rtol}; accepted: 0 < rtol < 1e-3")));
    }
    let mut b = match biped {
        Some(b) => b.b.clone(),
        None => RsBiped::new(strider_biped::BipedConfig::default()).map_err(errors::biped)?,
    };
    b.config.integrator.rtol = rtol;
    b.config.integrator.atol = rtol * 1e-2;
    let p = params_for("2d", params)?;
    let g = py
        .detach(|| {
            let guess = guess_from_walk(&b, &p, 20)?;
            find_gait(&b, &p, &guess, &GaitOptions::default())
        })
        .map_err(errors::gait)?;
    let d = PyDict::new(py);
    d.set_item("residual", g.residual)?;
    d.set_item("iterations", g.iterations)?;
    d.set_item("step_time", g.step_time)?;
    let m: Vec<numpy::Complex64> = g
        .multipliers
        .iter()
        .map(|z| numpy::Complex64::new(z[0], z[1]))
        .collect();
    d.set_item("multipliers", PyArray1::from_vec(py, m))?;
    d.set_item("state", PyArray1::from_slice(py, &g.state.y))?;
    d.set_item(
        "json",
        to_py(
            py,
            &serde_json::json!({
                "residual": g.residual,
                "iterations": g.iterations,
                "step_time": g.step_time,
                "multipliers": g.multipliers,
                "state": g.state.y,
            }),
        )?,
    )?;
    Ok(d)
}

/// The 3D gait family embedded in Strider (``data/family3d.json``; or ``family``, the JSON
/// text ``strider biped gait --mode 3d --out`` writes): one periodic gait per aligner
/// level, continued down to the aligner off, each with its step-to-step LQR. Returns a
/// dict: ``levels`` (rows as in ``strider biped gait --mode 3d --json``: ``kp``, ``kd``,
/// ``step_time``, ``residual``, ``open_loop_radius``, ``closed_loop_radius``,
/// ``orbit_closed_loop_radius``, ``splay``), ``at``, ``rtol``, ``eps``, ``tol``,
/// ``pieces``, and per gait ``open_loop`` / ``closed_loop`` multipliers (complex arrays),
/// ``A``, ``B``, ``K`` and ``state``.
#[pyfunction]
#[pyo3(signature = (family=None))]
fn gait_family<'py>(py: Python<'py>, family: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
    let f = match family {
        None => GaitFamily::default_3d(),
        Some(t) => GaitFamily::from_json(t),
    }
    .map_err(errors::gait)?;
    let rows: Vec<serde_json::Value> = f
        .gaits
        .iter()
        .enumerate()
        .map(|(i, g)| {
            serde_json::json!({
                "kp": g.aligner.kp,
                "kd": g.aligner.kd,
                "step_time": g.step_time,
                "residual": g.residual,
                "open_loop_radius": g.open_loop_radius(),
                "closed_loop_radius": g.closed_loop_radius(),
                "orbit_closed_loop_radius": f.orbits.get(i).map(|o| o.closed_loop_radius()),
                "splay": g.state.splay,
            })
        })
        .collect();
    let d = PyDict::new(py);
    d.set_item(
        "summary",
        to_py(
            py,
            &serde_json::json!({
                "mode": "3d",
                "at": f.at,
                "rtol": f.rtol,
                "eps": f.eps,
                "tol": f.tol,
                "pieces": f.pieces,
                "levels": rows,
            }),
        )?,
    )?;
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
