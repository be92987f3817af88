//! `strider simple design | region | compare` and the controller flags of `simple walk`:
//! the controllers of `strider-control`, their analyses, figures and the comparison report.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use strider_control::sweep::{self, RegionSpec};
use strider_control::{
    design_lqr, design_poles, AnyController, Controller, Design, OpenLoop, StateFeedback, Symmetry,
    DEFAULT_LINEAR_GAIN,
};
use strider_plot::{Chart, Heatmap, Series, Style};
use strider_simple::{find_cycle, CycleOptions, LimitCycle, SimpleWalker, SpeedSpec};

use crate::args::{parse_pair, CycleArgs};
use crate::output::{print_json, write_json, UsageError};

/// Which controller.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// u = u* always.
    Open,
    /// Pole placement about the design cycle.
    Pole,
    /// Discrete LQR about the design cycle.
    Lqr,
    /// Model-predictive symmetry controller (next mid-stance splay rate = 0).
    Symmetry,
    /// Linear symmetry rule u2 = phi_splay + c sqrt(l/g) phi_splay_dot(mid-stance).
    SymmetryLinear,
}

impl ControllerKind {
    /// All, in report order.
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Open,
        ControllerKind::Pole,
        ControllerKind::Lqr,
        ControllerKind::Symmetry,
        ControllerKind::SymmetryLinear,
    ];
}

/// A comma-separated list of poles `(re, im)`, real (`0.1`) or complex (`0.1+0.2i`, given with
/// its conjugate); a newtype because clap reads `Option<Vec<_>>` as repeats.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Poles(pub Vec<(f64, f64)>);

fn parse_poles(s: &str) -> Result<Poles, String> {
    s.split(',')
        .map(|t| parse_complex(t.trim()))
        .collect::<Result<_, _>>()
        .map(Poles)
}

/// Parses `a`, `a+bi` or `a-bi` (also with `j`), e.g. `0.1+0.2i`.
fn parse_complex(t: &str) -> Result<(f64, f64), String> {
    let bad = |e: &dyn std::fmt::Display| format!("{t:?}: {e} (expected a real pole or re+imi)");
    let Some(body) = t.strip_suffix(['i', 'j']) else {
        return t.parse::<f64>().map(|r| (r, 0.0)).map_err(|e| bad(&e));
    };
    // The sign that starts the imaginary part: the last + or - not leading and not an exponent's.
    let b = body.as_bytes();
    let split = (1..b.len())
        .rev()
        .find(|&k| (b[k] == b'+' || b[k] == b'-') && !matches!(b[k - 1], b'e' | b'E'))
        .ok_or_else(|| bad(&"no imaginary part"))?;
    let re = body[..split].parse::<f64>().map_err(|e| bad(&e))?;
    let im_s = &body[split..];
    let im = match im_s {
        "+" => 1.0,
        "-" => -1.0,
        _ => im_s.parse::<f64>().map_err(|e| bad(&e))?,
    };
    Ok((re, im))
}

/// Default poles of the pole-placement design (controllable part).
pub const DEFAULT_POLES: [f64; 3] = [0.1, 0.0, -0.1];

/// Flags that choose and tune a controller.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct ControlArgs {
    /// The controller.
    #[arg(long, value_enum, default_value_t = ControllerKind::Open)]
    pub controller: ControllerKind,
    /// Poles P1,P2,P3 of the controllable part, real or complex pairs like 0.1+0.2i,0.1-0.2i
    /// (pole controller; default 0.1,0,-0.1).
    #[arg(long, value_parser = parse_poles, allow_hyphen_values = true)]
    pub poles: Option<Poles>,
    /// LQR weights Q,R (lqr controller; default 1,1).
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub lqr: Option<(f64, f64)>,
    /// Design the pole/LQR controller at this hip rate of the family instead of the
    /// walk's cycle (rad/s).
    #[arg(long, allow_hyphen_values = true)]
    pub design_hip_rate: Option<f64>,
    /// Dimensionless gain c of the linear symmetry rule.
    #[arg(long, default_value_t = DEFAULT_LINEAR_GAIN, allow_hyphen_values = true)]
    pub gain: f64,
    /// Controller's model gravity (m/s^2; default: the plant's): parameter mismatch.
    #[arg(long, allow_hyphen_values = true)]
    pub model_gravity: Option<f64>,
    /// Controller's model leg length (m; default: the plant's): parameter mismatch.
    #[arg(long, allow_hyphen_values = true)]
    pub model_leg_length: Option<f64>,
}

impl Default for ControlArgs {
    fn default() -> Self {
        ControlArgs {
            controller: ControllerKind::Open,
            poles: None,
            lqr: None,
            design_hip_rate: None,
            gain: DEFAULT_LINEAR_GAIN,
            model_gravity: None,
            model_leg_length: None,
        }
    }
}

/// Maps a control-layer error for the exit-code policy: bad input (and a cycle that does not
/// exist) exit with 2, like the rest of the CLI.
pub fn ce(e: strider_control::ControlError) -> anyhow::Error {
    use strider_control::ControlError as E;
    match e {
        E::InvalidParameter { .. } | E::StaleResults { .. } => UsageError(e.to_string()).into(),
        E::Simple(s) => s.into(),
        other => other.into(),
    }
}

/// Pole or LQR design at cycle `c` (of the model walker `w`).
pub fn design_at(
    w: &SimpleWalker,
    c: &LimitCycle,
    kind: ControllerKind,
    a: &ControlArgs,
) -> anyhow::Result<Design> {
    match kind {
        ControllerKind::Lqr => {
            let (q, r) = a.lqr.unwrap_or((1.0, 1.0));
            design_lqr(
                c,
                q,
                r,
                Some(strider_simple::invariant_gradient(w, &c.x_star, &c.u_star)),
            )
            .map_err(ce)
        }
        _ => {
            let poles: Vec<(f64, f64)> = a
                .poles
                .clone()
                .map_or(DEFAULT_POLES.iter().map(|&v| (v, 0.0)).collect(), |p| p.0);
            design_poles(
                c,
                &poles,
                Some(strider_simple::invariant_gradient(w, &c.x_star, &c.u_star)),
            )
            .map_err(ce)
        }
    }
}

/// Builds the controller for a walk starting on cycle `start` of `plant` (`u_cycle` its
/// placement); designs happen on the controller's model (mismatch flags) at the design hip
/// rate (or the walk's).
pub fn make_controller(
    plant: &SimpleWalker,
    start: &LimitCycle,
    a: &ControlArgs,
) -> anyhow::Result<(AnyController, Option<Design>)> {
    let mut model = *plant;
    if let Some(g) = a.model_gravity {
        model.gravity = g;
    }
    if let Some(l) = a.model_leg_length {
        model.leg_length = l;
    }
    let model = model.validated()?;
    if !(a.gain.is_finite() && a.gain > 0.0) {
        return Err(UsageError(format!(
            "invalid --gain {}: expected a finite dimensionless gain > 0",
            a.gain
        ))
        .into());
    }
    let u = start.u_star;
    Ok(match a.controller {
        ControllerKind::Open => (AnyController::Open(OpenLoop { u }), None),
        ControllerKind::Pole | ControllerKind::Lqr => {
            let needs_new = a.design_hip_rate.is_some() || model != *plant;
            let dc = if needs_new {
                let hd = a.design_hip_rate.unwrap_or(start.x_star[1]);
                find_cycle(&model, u, SpeedSpec::HipRate(hd), &CycleOptions::default())?
            } else {
                *start
            };
            let d = design_at(&model, &dc, a.controller, a)?;
            (
                AnyController::Feedback(StateFeedback::from_design(&d)),
                Some(d),
            )
        }
        ControllerKind::Symmetry => (
            AnyController::Symmetry(Symmetry::predictive(
                model,
                u[0],
                sweep::sweep_stride_options(),
            )),
            None,
        ),
        ControllerKind::SymmetryLinear => (
            AnyController::Symmetry(Symmetry::linear(model, u[0], a.gain)),
            None,
        ),
    })
}

/// The JSON of a design.
pub fn design_json(d: &Design) -> serde_json::Value {
    serde_json::json!({
        "method": d.method,
        "K": strider_simple::LimitCycle::rows(&d.k),
        "x_star": d.x_star,
        "u_star": d.u_star,
        "controllable_dim": d.controllable_dim,
        "ctrb_singular_values": d.ctrb_singular_values,
        "placed": d.placed,
        "closed_loop_eigenvalues": d.closed_loop_eigenvalues,
        "uncontrollable": d.uncontrollable,
        "input_direction": d.input_direction,
    })
}

/// `strider simple design`.
#[derive(Args, Debug, Clone)]
#[command(group(clap::ArgGroup::new("method").required(true).args(["poles", "lqr"])))]
pub struct DesignArgs {
    #[command(flatten)]
    pub cycle: CycleArgs,
    /// Poles P1,P2,P3 of the controllable part, real or complex pairs like 0.1+0.2i,0.1-0.2i.
    #[arg(long, value_parser = parse_poles, allow_hyphen_values = true)]
    pub poles: Option<Poles>,
    /// LQR weights Q,R (state and input, scalar times identity).
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub lqr: Option<(f64, f64)>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `strider simple design`.
pub fn run_design(a: &DesignArgs) -> anyhow::Result<()> {
    let w = a.cycle.walker().validated()?;
    let c = find_cycle(&w, a.cycle.u(), a.cycle.spec(), &CycleOptions::default())?;
    let ca = ControlArgs {
        poles: a.poles.clone(),
        lqr: a.lqr,
        ..Default::default()
    };
    let kind = if a.lqr.is_some() {
        ControllerKind::Lqr
    } else {
        ControllerKind::Pole
    };
    let d = design_at(&w, &c, kind, &ca)?;
    if a.json {
        print_json(&design_json(&d))?;
    } else {
        println!(
            "{} design about x* = {:?}, u* = {:?}",
            d.method, d.x_star, d.u_star
        );
        for i in 0..2 {
            println!(
                "  K[{i}] = [{:+.6}, {:+.6}, {:+.6}, {:+.6}]",
                d.k[(i, 0)],
                d.k[(i, 1)],
                d.k[(i, 2)],
                d.k[(i, 3)]
            );
        }
        let ev: Vec<String> = d
            .closed_loop_eigenvalues
            .iter()
            .map(|e| format!("{:+.8}{:+.8}i", e[0], e[1]))
            .collect();
        println!("  eigenvalues of A - B K: {}", ev.join(", "));
        for u in &d.uncontrollable {
            println!(
                "  uncontrollable {:+.8}{:+.8}i: {}",
                u.eigenvalue[0], u.eigenvalue[1], u.why
            );
        }
    }
    Ok(())
}

/// A progress bar for a sweep (hidden when stderr is not a terminal is indicatif's default).
/// A sweep progress callback that moves `pb` and never asks to stop.
fn follow(pb: &ProgressBar) -> impl Fn(usize, usize) -> bool + Sync + '_ {
    move |done, _| {
        pb.set_position(done as u64);
        true
    }
}

pub(crate) fn bar(total: usize, msg: &str) -> ProgressBar {
    let pb = ProgressBar::new(total as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{msg:>24} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(msg.to_string());
    pb
}

/// A spinner for a job of unknown length (over a second).
pub(crate) fn spinner(msg: &str) -> ProgressBar {
    let pb = ProgressBar::new_spinner();
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(std::time::Duration::from_millis(200));
    pb
}

/// `strider simple region`.
#[derive(Args, Debug, Clone)]
pub struct RegionArgs {
    #[command(flatten)]
    pub cycle: CycleArgs,
    #[command(flatten)]
    pub control: ControlArgs,
    /// Grid points per axis.
    #[arg(long, default_value_t = 101)]
    pub grid: usize,
    /// Steps per walk.
    #[arg(long, default_value_t = 50)]
    pub steps: usize,
    /// Half-widths of the disturbance ranges DH,DS (rad/s): d phi_hip_dot in [-DH, DH],
    /// d phi_splay_dot in [-DS, DS].
    #[arg(long, value_parser = parse_pair, default_value = "0.6,0.6", allow_hyphen_values = true)]
    pub range: (f64, f64),
    /// Output folder (region_<controller>.csv is appended to as cells finish: rerun to resume).
    #[arg(long)]
    pub out: PathBuf,
}

/// Result of one region map.
pub struct RegionResult {
    /// Plant strides integrated (the predictive controller's own predictions not counted).
    pub strides: usize,
    /// The cells.
    pub cells: Vec<strider_control::sweep::RegionCell>,
    /// Fraction of the map that settled.
    pub fraction: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// Runs one region map and writes its CSV, JSON and figure.
pub fn region_map(
    w: &SimpleWalker,
    c: &LimitCycle,
    ctrl: &AnyController,
    spec: &RegionSpec,
    out: &Path,
) -> anyhow::Result<RegionResult> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let name = ctrl.name();
    let csv = out.join(format!("region_{name}.csv"));
    let pb = bar(spec.grid * spec.grid, &format!("region {name}"));
    let t0 = std::time::Instant::now();
    let cells = sweep::stability_region(w, c, ctrl, spec, Some(&csv), &follow(&pb)).map_err(ce)?;
    pb.finish_and_clear();
    let seconds = t0.elapsed().as_secs_f64();
    let cells: Vec<_> = cells.into_iter().flatten().collect();
    let fraction = cells.iter().filter(|c| c.outcome.converged).count() as f64
        / (spec.grid * spec.grid) as f64;
    let n = spec.grid;
    let values: Vec<Vec<f64>> = (0..n)
        .map(|iy| {
            (0..n)
                .map(|ix| cells[iy * n + ix].outcome.class())
                .collect()
        })
        .collect();
    let mut hm = Heatmap::new(
        format!("stability region: {name} (0 fell, 1 walks, 2 settles)"),
        "d phi_hip_dot (rad/s)",
        "d phi_splay_dot (rad/s)",
        spec.dh,
        spec.ds,
        values,
    );
    hm.value_label = "outcome".into();
    hm.value_range = Some((0.0, 2.0));
    strider_plot::heatmap(&out.join(format!("region_{name}")), &hm)?;
    let strides: usize = cells.iter().map(|c| c.outcome.strides).sum();
    write_json(
        &out.join(format!("region_{name}.json")),
        &serde_json::json!({"controller": name, "spec": spec, "settled_fraction": fraction,
            "seconds": seconds, "cells": cells.len(), "strides": strides,
            "strides_per_second": strides as f64 / seconds.max(1e-9),
            "stride_tolerance": sweep::sweep_stride_options().tol}),
    )?;
    Ok(RegionResult {
        strides,
        cells,
        fraction,
        seconds,
    })
}

/// Runs `strider simple region`.
pub fn run_region(a: &RegionArgs) -> anyhow::Result<()> {
    let w = a.cycle.walker().validated()?;
    let c = find_cycle(&w, a.cycle.u(), a.cycle.spec(), &CycleOptions::default())?;
    let (ctrl, _) = make_controller(&w, &c, &a.control)?;
    for (name, v) in [("DH", a.range.0), ("DS", a.range.1)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(UsageError(format!(
                "invalid --range {name} = {v}: expected a half-width > 0 rad/s"
            ))
            .into());
        }
    }
    let spec = RegionSpec {
        grid: a.grid,
        dh: (-a.range.0, a.range.0),
        ds: (-a.range.1, a.range.1),
        steps: a.steps,
    };
    let r = region_map(&w, &c, &ctrl, &spec, &a.out)?;
    println!(
        "{}: {} of {} cells settle ({:.1}%), {:.2} s, {} plant strides ({:.0}/s); wrote {}/region_{}.{{csv,json,png,svg}}",
        ctrl.name(),
        r.cells.iter().filter(|c| c.outcome.converged).count(),
        r.cells.len(),
        100.0 * r.fraction,
        r.seconds,
        r.strides,
        r.strides as f64 / r.seconds.max(1e-9),
        a.out.display(),
        ctrl.name()
    );
    Ok(())
}

/// A controlled walk recorded for figures.
pub struct Trace {
    /// Controller name.
    pub name: String,
    /// World-frame hip path from above `(x, y)` (m).
    pub hip: Vec<(f64, f64)>,
    /// Footprints `(x, y)` (m).
    pub feet: Vec<(f64, f64)>,
    /// `max |x_{k+1} - x_k|` per step: the step-to-step settling error.
    pub change: Vec<f64>,
    /// Mid-stance splay rate per step (rad/s).
    pub mids: Vec<f64>,
    /// How it ended.
    pub outcome: strider_control::RunOutcome,
}

/// Walks `steps` steps from `x0` with `ctrl` and records a [`Trace`].
pub fn trace(
    w: &SimpleWalker,
    c: &LimitCycle,
    ctrl: &AnyController,
    x0: &[f64; 4],
    steps: usize,
    dist: &strider_control::Disturbances,
) -> Trace {
    let mut ctrl = ctrl.clone();
    let mut hip = Vec::new();
    let mut feet = Vec::new();
    let mut change = Vec::new();
    let mut mids = Vec::new();
    let mut obs = |_t: f64, h: [f64; 3], _x: &[f64; 4]| hip.push((h[0], h[1]));
    let opts = strider_control::SimOptions {
        nominal_step_time: c.step_time,
        measure_midstance: true,
        ..Default::default()
    };
    let outcome = strider_control::simulate(
        w,
        x0,
        steps,
        &mut ctrl,
        dist,
        &opts,
        &mut |s| {
            feet.push((s.world.stance_foot[0], s.world.stance_foot[1]));
            change.push(
                (0..4)
                    .map(|i| (s.x_plus[i] - s.x_start[i]).abs())
                    .fold(0.0, f64::max),
            );
            mids.push(s.midstance.map_or(f64::NAN, |m| m[3]));
        },
        Some((0.02, &mut obs)),
    );
    Trace {
        name: ctrl.name(),
        hip,
        feet,
        change,
        mids,
        outcome,
    }
}

/// Hip path from above and the step-to-step convergence (log y) of several traces.
pub fn trace_figures(out: &Path, traces: &[Trace], title: &str) -> anyhow::Result<()> {
    let mut series = Vec::new();
    for t in traces {
        series.push(Series::new(
            format!("{} hip", t.name),
            t.hip.clone(),
            Style::Line,
        ));
        series.push(Series::new(
            format!("{} feet", t.name),
            t.feet.clone(),
            Style::Markers,
        ));
    }
    let mut ch = Chart::new(format!("hip path from above: {title}"), "x (m)", "y (m)");
    ch.size = (1200, 600);
    strider_plot::line_chart(&out.join("hip_path"), &ch, &series)?;
    let conv: Vec<Series> = traces
        .iter()
        .map(|t| {
            Series::new(
                t.name.clone(),
                t.change
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(k, v)| (k as f64, *v))
                    .collect(),
                Style::LineMarkers,
            )
        })
        .collect();
    let mut ch = Chart::new(
        format!("step-to-step convergence: {title}"),
        "step k",
        "max |x_(k+1) - x_k|",
    );
    ch.log_y = true;
    strider_plot::line_chart(&out.join("convergence"), &ch, &conv)?;
    Ok(())
}

/// Spectral radius along the family (neutral eigenvalues 1 left out: the energy, and for
/// the symmetry controllers the step width as well): open loop
/// (`|lambda|`), the state-feedback designs made at one cycle (`A - B K`, exact), and the
/// symmetry controllers with their one setting (central differences of the closed-loop
/// stride map, the predictive form solved tightly so its placement is a smooth function).
pub fn eigen_vs_speed(
    w: &SimpleWalker,
    u: [f64; 2],
    hip_rates: &[f64],
    designs: &[Design],
) -> Vec<(String, Vec<(f64, f64)>)> {
    use strider_control::{closed_loop_jacobian, spectral_radius_off_family, SymmetryMode};
    let fam = strider_simple::family(
        w,
        u,
        &hip_rates
            .iter()
            .map(|&h| SpeedSpec::HipRate(h))
            .collect::<Vec<_>>(),
        &CycleOptions::default(),
    );
    let tight = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
    let mut predictive = Symmetry::predictive(*w, u[0], tight);
    predictive.mode = SymmetryMode::Predictive {
        max_iter: 30,
        tol: 1e-13,
    };
    let mut symmetric: Vec<AnyController> = vec![
        AnyController::Symmetry(predictive),
        AnyController::Symmetry(Symmetry::linear(*w, u[0], DEFAULT_LINEAR_GAIN)),
    ];
    let mut out = vec![("open loop |lambda|".to_string(), Vec::new())];
    for d in designs {
        out.push((format!("{} closed loop rho", d.method), Vec::new()));
    }
    for s in &symmetric {
        out.push((format!("{} closed loop rho", s.name()), Vec::new()));
    }
    for c in fam.iter().flatten() {
        out[0].1.push((c.speed, c.lambda.0.hypot(c.lambda.1)));
        for (j, d) in designs.iter().enumerate() {
            let (rho, _) = spectral_radius_off_family(&(c.a - c.b * d.k));
            out[j + 1].1.push((c.speed, rho));
        }
        for (j, s) in symmetric.iter_mut().enumerate() {
            if let Some(jac) = closed_loop_jacobian(w, &c.x_star, s, &tight, 1e-5) {
                out[designs.len() + 1 + j]
                    .1
                    .push((c.speed, spectral_radius_off_family(&jac).0));
            }
        }
    }
    out
}

/// Draws [`eigen_vs_speed`].
pub fn eigen_figure(stem: &Path, data: &[(String, Vec<(f64, f64)>)]) -> anyhow::Result<()> {
    let series: Vec<Series> = data
        .iter()
        .map(|(n, p)| Series::new(n.clone(), p.clone(), Style::LineMarkers))
        .collect();
    let mut ch = Chart::new(
        "closed-loop spectral radius along the family (neutral 1s left out; < 1 is stable)",
        "speed (m/s)",
        "largest |eigenvalue|",
    );
    ch.log_y = true;
    strider_plot::line_chart(stem, &ch, &series)?;
    Ok(())
}

/// The five controllers about cycle `c` (designs on `model`, the controller's model).
pub fn all_controllers(
    plant: &SimpleWalker,
    model: &SimpleWalker,
    c: &LimitCycle,
) -> anyhow::Result<Vec<(AnyController, Option<Design>)>> {
    let mut v = Vec::new();
    for kind in ControllerKind::ALL {
        let a = ControlArgs {
            controller: kind,
            model_gravity: Some(model.gravity),
            model_leg_length: Some(model.leg_length),
            ..Default::default()
        };
        v.push(make_controller(plant, c, &a)?);
    }
    Ok(v)
}

/// `strider simple compare`.
#[derive(Args, Debug, Clone)]
pub struct CompareArgs {
    /// Output folder.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Grid points per axis of the stability-region maps [61 for the point walker, 31 for
    /// the variants].
    #[arg(long)]
    pub grid: Option<usize>,
    /// Seeded runs per noise level [40 for the point walker, 20 for the variants].
    #[arg(long)]
    pub runs: Option<usize>,
    /// Aim the symmetry controllers at the reference cycle's mid-stance phi_splay_dot
    /// instead of 0 (for variants whose cycles are not symmetric).
    #[arg(long)]
    pub symmetry_at_reference: bool,
    #[command(flatten)]
    pub model: crate::variants::ModelArgs,
}

/// Runs `strider simple compare`: every analysis for every controller on the same cases
/// ([`strider_control::compare`]), CSV/JSON + figures in `out`, and `out/report.md`.
pub fn run_compare(a: &CompareArgs) -> anyhow::Result<()> {
    crate::variants::run_compare(&a.model, a.grid, a.runs, a.symmetry_at_reference, &a.out)
}
