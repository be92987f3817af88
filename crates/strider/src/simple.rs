//! `strider simple ...`: the very simple 3D walker and its controllers. Every command
//! turns its flags into a library spec, makes one library call and renders the result.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand};
use strider_control::study::{
    compare, controlled_walk, cycle_of, family_grid, region_manifest, region_map_in,
    region_report_of_manifest, step_record, CompareReport, CompareSpec, ControlledWalk,
    ControlledWalkSpec, ControllerKind, ControllerSpec, DemoSpec, RegionReport, REGION_HALF_WIDTHS,
};
use strider_control::sweep::{sweep_stride_options, RegionSpec};
use strider_control::{Design, Disturbances, Push};
use strider_simple::{with_walker, LimitCycle, SimpleWalker, SpeedSpec};
use strider_view::{simple_fall, SimpleRecorder};

use crate::args::{
    parse_pair, parse_poles, parse_values, ControlArgs, CycleArgs, Pair, Poles, Values,
};
use crate::files::WalkFiles;
use crate::output::{
    bar, cycle_json, design_json, follow, print_json, sorted, usage, write_json, write_text, Stages,
};

/// Subcommands for the very simple walker.
#[derive(Subcommand, Debug)]
pub enum SimpleCommand {
    /// Find the limit cycle x* = S(x*, u*) and its exact linearization (of the point walker
    /// or, with --model, of a thesis §4.2 variant).
    Cycle {
        #[command(flatten)]
        cycle: CycleArgs,
        #[command(flatten)]
        model: crate::variants::ModelArgs,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Walk from the limit cycle (plus a perturbation) for N steps.
    Walk(Box<WalkArgs>),
    /// Continuation along families: a table of cycles over ranges of u1, u2 and speed.
    Family(Box<FamilyArgs>),
    /// Design a state-feedback controller (pole placement or LQR) about one cycle.
    Design(Box<DesignArgs>),
    /// Stability region of a controller: a grid of initial (d phi_hip_dot, d phi_splay_dot).
    Region(Box<RegionArgs>),
    /// Compare all controllers (regions, pushes, range of cycles, noise) and write report.md.
    Compare(CompareArgs),
    /// Turn by a commanded angle (yaw by foot placement), or list circle gaits.
    Turn(Box<crate::variants::TurnArgs>),
    /// The slowest gait and a controlled slow-down to standing still.
    Stand(crate::variants::StandArgs),
    /// One model parameter swept (--model NAME --param NAME --values FROM:TO:COUNT).
    Vary(Box<crate::variants::VaryArgs>),
}

/// `strider simple walk`.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct WalkArgs {
    #[command(flatten)]
    pub cycle: CycleArgs,
    /// Number of steps.
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    /// Perturbation (delta phi_hip_dot, delta phi_splay_dot) of the start state (rad/s).
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub perturb: Option<(f64, f64)>,
    /// Write the trajectory, the step states and the run's config to this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Trajectory sample interval (s) for --out.
    #[arg(long, default_value_t = DemoSpec::default().sample_dt, allow_hyphen_values = true)]
    pub sample_dt: f64,
    /// Print one JSON summary.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub control: ControlArgs,
    /// Per-step noise sigma on the rates (rad/s) and on the foot placement (rad).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub noise: f64,
    /// Per-step floor height sigma (m): an uneven floor.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub floor_noise: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// A sideways push STEP,PHASE,DV: in step STEP at PHASE (fraction of the cycle's step
    /// time) a hip velocity change DV (m/s, > 0 toward the stance foot's side).
    #[arg(long, value_parser = parse_push, allow_hyphen_values = true)]
    pub push: Option<Push>,
}

fn parse_push(s: &str) -> Result<Push, String> {
    let v = crate::args::parse_list(s)?;
    if v.len() != 3
        || v[0] < 0.0
        || v[0].fract() != 0.0
        || !(0.0..1.0).contains(&v[1])
        || !v[2].is_finite()
    {
        return Err(format!(
            "expected STEP,PHASE,DV with STEP a whole number >= 0, PHASE in [0, 1) and DV a finite velocity (m/s), got {s:?}"
        ));
    }
    Ok(Push {
        step: v[0] as usize,
        phase: v[1],
        dv: v[2],
    })
}

/// `strider simple family`.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct FamilyArgs {
    /// u1 values: VALUE or FROM:TO:COUNT (rad).
    #[arg(long = "hip", value_parser = parse_values, allow_hyphen_values = true)]
    pub hip: Values,
    /// u2 values: VALUE or FROM:TO:COUNT (rad).
    #[arg(long = "splay", value_parser = parse_values, allow_hyphen_values = true)]
    pub splay: Values,
    /// Hip rates: VALUE or FROM:TO:COUNT (rad/s).
    #[arg(long = "hip-rate", value_parser = parse_values, allow_hyphen_values = true, conflicts_with = "speed")]
    pub hip_rate: Option<Values>,
    /// Speeds: VALUE or FROM:TO:COUNT (m/s).
    #[arg(long = "speed", value_parser = parse_values, allow_hyphen_values = true)]
    pub speed: Option<Values>,
    /// Leg length l (m).
    #[arg(long = "leg-length", default_value_t = SimpleWalker::default().leg_length, allow_hyphen_values = true)]
    pub leg_length: f64,
    /// Gravitational acceleration g (m/s^2).
    #[arg(long, default_value_t = SimpleWalker::default().gravity, allow_hyphen_values = true)]
    pub gravity: f64,
    /// Write the table as CSV here (default: print it).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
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
    #[arg(long, default_value_t = Pair(REGION_HALF_WIDTHS), allow_hyphen_values = true)]
    pub range: Pair,
    /// Output folder (region_<controller>.csv is appended to as cells finish: rerun to resume).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub sweep: crate::sweeps::SweepArgs,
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

/// Runs a `simple` subcommand.
pub fn run(cmd: SimpleCommand) -> anyhow::Result<()> {
    match cmd {
        SimpleCommand::Cycle { cycle, model, json } => match model.model {
            None => {
                // Variant flags without --model are an error (they do not apply to it).
                model
                    .spec()
                    .check_applies()
                    .map_err(crate::variants::flag_error)?;
                run_cycle(&cycle, json)
            }
            Some(_) => crate::variants::run_cycle(&cycle, &model, json),
        },
        SimpleCommand::Walk(a) => run_walk(&a),
        SimpleCommand::Family(a) => run_family(&a),
        SimpleCommand::Design(a) => run_design(&a),
        SimpleCommand::Region(a) => run_region(&a),
        SimpleCommand::Compare(a) => run_compare(&a),
        SimpleCommand::Turn(a) => crate::variants::run_turn(&a),
        SimpleCommand::Stand(a) => crate::variants::run_stand(&a),
        SimpleCommand::Vary(a) => crate::variants::run_vary(&a),
    }
}

/// Prints a cycle as a short human-readable summary.
pub fn print_cycle(c: &LimitCycle) {
    println!(
        "limit cycle  u* = ({:+.6}, {:+.6}) rad",
        c.u_star[0], c.u_star[1]
    );
    println!(
        "  x* = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot) = ({:+.9}, {:+.9}, {:+.9}, {:+.9})",
        c.x_star[0], c.x_star[1], c.x_star[2], c.x_star[3]
    );
    println!(
        "  step time {:.6} s, length {:.4} m, width {:.4} m, speed {:.4} m/s",
        c.step_time, c.step_length, c.step_width, c.speed
    );
    println!(
        "  push-off {:.5} m/s, energy lost per step {:.5} J, leg force {:.3}..{:.3} N",
        c.pushoff_rate, c.energy_loss, c.min_leg_force, c.max_leg_force
    );
    let ev: Vec<String> = c
        .eig
        .iter()
        .map(|(r, i)| format!("{r:+.6}{i:+.6}i"))
        .collect();
    println!("  eigenvalues of A: {}", ev.join(", "));
    let modulus = c.lambda.0.hypot(c.lambda.1);
    println!(
        "  |lambda| = {:.6}: the cycle is open-loop {}",
        modulus,
        if modulus < 1.0 { "stable" } else { "unstable" }
    );
    println!("  residual |S(x*) - x*| = {:.2e}", c.residual);
}

fn run_cycle(cycle: &CycleArgs, json: bool) -> anyhow::Result<()> {
    let c = cycle_of(&cycle.walker(), cycle.u(), cycle.spec())?;
    if json {
        print_json(&sorted(&c)?)?;
    } else {
        print_cycle(&c);
    }
    Ok(())
}

impl WalkArgs {
    fn spec(&self) -> ControlledWalkSpec {
        ControlledWalkSpec {
            walker: self.cycle.walker(),
            u: self.cycle.u(),
            speed: self.cycle.spec(),
            steps: self.steps,
            perturb: self.perturb,
            controller: self.control.spec(),
            disturbances: Disturbances {
                push: self.push,
                state_noise: self.noise,
                placement_noise: self.noise,
                floor_noise: self.floor_noise,
                seed: self.seed,
            },
            sample_dt: self.out.as_ref().map(|_| self.sample_dt),
            measure_midstance: self.json || self.out.is_some(),
        }
    }
}

fn run_walk(a: &WalkArgs) -> anyhow::Result<()> {
    let spec = a.spec();
    spec.validate()?;
    let mut files = a.out.as_deref().map(WalkFiles::create).transpose()?;
    // Both callbacks write to the files, never at the same time: share them through a RefCell.
    let files_cell = std::cell::RefCell::new(files.as_mut());
    let view = std::cell::RefCell::new(a.out.as_ref().map(|_| SimpleRecorder::new(&spec.walker)));
    let mut io_err: Option<std::io::Error> = None;
    let walker = spec.walker;
    let mut on_step = |r: &strider_control::StepInfo| {
        view.borrow_mut().iter_mut().for_each(|v| v.control_step(r));
        if let Some(f) = files_cell.borrow_mut().as_mut() {
            if let Err(e) = f.step(&step_record(&walker, r)) {
                io_err.get_or_insert(e);
            }
        }
    };
    let mut traj_err: Option<std::io::Error> = None;
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| {
        view.borrow_mut()
            .iter_mut()
            .for_each(|v| v.sample(t, hip, x));
        if let Some(f) = files_cell.borrow_mut().as_mut() {
            if let Err(e) = f.sample(t, hip, x) {
                traj_err.get_or_insert(e);
            }
        }
    };
    let w = controlled_walk(&spec, &mut on_step, &mut obs)?;
    if let Some(e) = io_err.or(traj_err) {
        return Err(e).context("writing walk output");
    }
    if let (Some(d), Some(f)) = (&a.out, files) {
        write_json(
            &d.join("config.json"),
            &serde_json::json!({"command": "simple walk", "args": a, "cycle": w.cycle,
                "design": w.design}),
        )?;
        f.finish().context("writing walk output")?;
    }
    if let (Some(d), Some(v)) = (&a.out, view.into_inner()) {
        strider_view::write_simple_walk(d, v, simple_fall(&w.outcome), &w.controller, true)?;
    }
    print_walk(a, &w)
}

fn print_walk(a: &WalkArgs, w: &ControlledWalk) -> anyhow::Result<()> {
    let o = &w.outcome;
    if a.json {
        return print_json(&sorted(&w.summary())?);
    }
    println!(
        "walked {} of {} steps in {:.3} s ({} controller)",
        o.steps_taken, a.steps, o.time, w.controller
    );
    if let Some(f) = &o.fell {
        println!(
            "fell in step {} at t = {:.4} s: {}",
            f.step, f.time, f.description
        );
    }
    let f = o.final_state;
    println!(
        "final state ({:+.6}, {:+.6}, {:+.6}, {:+.6})",
        f[0], f[1], f[2], f[3]
    );
    if let Some(d) = &a.out {
        println!(
            "wrote {}/viewer.html, walk.gif, steps.csv, trajectory.csv, config.json",
            d.display()
        );
    }
    Ok(())
}

fn run_family(a: &FamilyArgs) -> anyhow::Result<()> {
    let specs: Vec<SpeedSpec> = match (&a.hip_rate, &a.speed) {
        (Some(h), _) => h.0.iter().map(|&v| SpeedSpec::HipRate(v)).collect(),
        (None, Some(v)) => v.0.iter().map(|&v| SpeedSpec::Speed(v)).collect(),
        (None, None) => return Err(usage("give --hip-rate or --speed (VALUE or FROM:TO:COUNT)")),
    };
    let w = SimpleWalker::new(a.leg_length, a.gravity, SimpleWalker::default().mass)?;
    // A million-cell grid takes seconds: show the placements done.
    let pb = bar(a.hip.0.len() * a.splay.0.len(), "placements");
    let rows = family_grid(&w, &a.hip.0, &a.splay.0, &specs, |done| {
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    let header = "u1,u2,hip_rate,phi_splay_dot,step_time,step_length,step_width,speed,pushoff_rate,energy_loss,min_leg_force,max_leg_force,lambda_re,lambda_im,residual,error";
    let mut lines = vec![header.to_string()];
    let mut json_rows = Vec::new();
    for (u, fam) in &rows {
        for (spec, r) in specs.iter().zip(fam) {
            let (line, json) = family_row(u, spec, r);
            lines.push(line);
            json_rows.push(json);
        }
    }
    if let Some(p) = &a.csv {
        write_text(p, lines.join("\n") + "\n")?;
    }
    if a.json {
        print_json(&json_rows)?;
    } else if a.csv.is_none() {
        for l in &lines {
            println!("{l}");
        }
    }
    Ok(())
}

/// One cycle of a family table: its CSV line and JSON.
fn family_row(
    u: &[f64; 2],
    spec: &SpeedSpec,
    r: &Result<LimitCycle, strider_simple::SimpleError>,
) -> (String, serde_json::Value) {
    match r {
        Ok(c) => (
            format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:e},",
                u[0],
                u[1],
                c.x_star[1],
                c.x_star[3],
                c.step_time,
                c.step_length,
                c.step_width,
                c.speed,
                c.pushoff_rate,
                c.energy_loss,
                c.min_leg_force,
                c.max_leg_force,
                c.lambda.0,
                c.lambda.1,
                c.residual
            ),
            serde_json::json!(c),
        ),
        Err(e) => {
            let (hd, v) = match spec {
                SpeedSpec::HipRate(h) => (*h, f64::NAN),
                SpeedSpec::Speed(v) => (f64::NAN, *v),
            };
            (
                format!(
                    "{},{},{hd},,,,,{v},,,,,,,,\"{}\"",
                    u[0],
                    u[1],
                    e.to_string().replace('"', "'")
                ),
                serde_json::json!({"u_star": u, "spec": spec, "error": e.to_string()}),
            )
        }
    }
}

fn run_design(a: &DesignArgs) -> anyhow::Result<()> {
    let w = a.cycle.walker().validated()?;
    let c = cycle_of(&w, a.cycle.u(), a.cycle.spec())?;
    let spec = ControllerSpec {
        poles: a.poles.clone().map(|p| p.0),
        lqr: a.lqr,
        ..ControllerSpec::of(if a.lqr.is_some() {
            ControllerKind::Lqr
        } else {
            ControllerKind::Pole
        })
    };
    let d = spec.design(&w, &c)?;
    if a.json {
        return print_json(&sorted(&d)?);
    }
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
    Ok(())
}

/// Writes a region map's JSON and figure next to its CSV (`model` names a variant in the
/// figure's title).
pub fn write_region(dir: &Path, r: &RegionReport, model: Option<&str>) -> anyhow::Result<()> {
    crate::figures::region_figure(dir, r, model)?;
    write_json(
        &dir.join(format!("region_{}.json", r.controller)),
        &serde_json::json!({"controller": r.controller, "spec": r.spec, "settled_fraction": r.fraction,
            "seconds": r.seconds, "cells": r.cells.len(), "strides": r.strides,
            "strides_per_second": r.strides as f64 / r.seconds.max(1e-9),
            "stride_tolerance": sweep_stride_options().tol}),
    )
}

fn run_region(a: &RegionArgs) -> anyhow::Result<()> {
    use strider_control::Controller;
    let w = a.cycle.walker().validated()?;
    let c = cycle_of(&w, a.cycle.u(), a.cycle.spec())?;
    let (ctrl, _) = a.control.spec().build(&w, &c)?;
    let range = a.range.0;
    for (name, v) in [("DH", range.0), ("DS", range.1)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(usage(format!(
                "invalid --range {name} = {v}: expected a half-width > 0 rad/s"
            )));
        }
    }
    let spec = RegionSpec {
        grid: a.grid,
        dh: (-range.0, range.0),
        ds: (-range.1, range.1),
        steps: a.steps,
    };
    spec.validate()?;
    let shard = a.sweep.shard;
    let manifest = region_manifest(&w, &c, &ctrl, &spec, shard)?;
    let r = a.sweep.install(|| {
        let pb = bar(
            shard.len(manifest.cells),
            &format!("region {}", ctrl.name()),
        );
        let r = region_map_in(&w, &c, &ctrl, &spec, shard, &a.out, &follow(&pb));
        pb.finish_and_clear();
        Ok(r?)
    })?;
    write_region_results(&a.out, &r)?;
    a.sweep.install(|| {
        crate::sweeps::write_timing(
            &a.out,
            &manifest,
            r.seconds,
            serde_json::json!({"strides": r.strides}),
        )
    })?;
    println!(
        "{}{}: {} of {} cells settle ({:.1}%), {:.2} s, {} plant strides ({:.0}/s); wrote {}/region_{}.{{csv,json,png,svg}}",
        r.controller,
        if shard.is_whole() { String::new() } else { format!(" shard {shard}") },
        r.settled(),
        r.cells.len(),
        100.0 * r.fraction,
        r.seconds,
        r.strides,
        r.strides as f64 / r.seconds.max(1e-9),
        a.out.display(),
        r.controller
    );
    Ok(())
}

/// A region folder's results beside its rows: the JSON (without wall time, which goes
/// to the timing file) and the figure, functions of the cells alone, so a merge of
/// shards writes the same bytes as one machine's run.
fn write_region_results(dir: &Path, r: &RegionReport) -> anyhow::Result<()> {
    crate::figures::region_figure(dir, r, None)?;
    write_json(
        &dir.join(format!("region_{}.json", r.controller)),
        &serde_json::json!({"controller": r.controller, "spec": r.spec,
            "settled_fraction": r.fraction, "cells": r.cells.len(), "strides": r.strides,
            "stride_tolerance": sweep_stride_options().tol}),
    )
}

/// Merges stability-region shard folders into `out`: returns (cells, shards).
pub fn merge_region(
    parts: &[(strider_sweep::Manifest, PathBuf)],
    out: &Path,
) -> anyhow::Result<(usize, usize)> {
    let merged = strider_sweep::merge::<strider_control::sweep::RegionCell>(parts)?;
    merged.manifest.write_finished(out, &merged.rows)?;
    let r = region_report_of_manifest(&merged.manifest, merged.rows)?;
    write_region_results(out, &r)?;
    Ok((r.cells.len(), parts.len()))
}

fn run_compare(a: &CompareArgs) -> anyhow::Result<()> {
    let out = &a.out;
    crate::output::create_dir(out)?;
    let model = a.model.spec();
    let mut spec = CompareSpec::for_model(model.model);
    if let Some(g) = a.grid {
        spec.region.grid = g;
    }
    if let Some(r) = a.runs {
        spec.noise_runs = r;
    }
    spec.symmetry_at_reference = a.symmetry_at_reference;
    let m = model
        .build(&SimpleWalker::default())
        .map_err(crate::variants::flag_error)?;
    let stages = Stages::new();
    let progress = |label: &str, done: usize, total: usize| stages.update(label, done, total);
    with_walker!(&m, w => {
        let r = compare(w, &spec, Some(out), &progress)?;
        stages.finish();
        write_compare(out, &r)?;
    });
    println!(
        "wrote {} (and CSV, JSON, PNG, SVG next to it)",
        out.join("report.md").display()
    );
    Ok(())
}

/// The comparison's figures, region JSON, `compare.json` and `report.md` in `out`.
fn write_compare<const N: usize, const M: usize>(
    out: &Path,
    r: &CompareReport<N, M>,
) -> anyhow::Result<()> {
    crate::figures::compare_figures(out, r)?;
    let model = (r.model != "point").then_some(r.model.as_str());
    for row in &r.rows {
        write_region(out, &row.region, model)?;
        write_region(&out.join("mismatch"), &row.region_mismatch, model)?;
    }
    write_json(&out.join("compare.json"), &compare_json(r))?;
    write_text(&out.join("report.md"), compare_markdown(r))
}

/// The comparison as JSON: the model, the cycle, one row per controller, the designs, the
/// mid-stance symmetry of the family.
fn compare_json<const N: usize, const M: usize>(r: &CompareReport<N, M>) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = r
        .rows
        .iter()
        .map(|row| {
            let [ow, ob, iw, ib] = row.push_extremes();
            let (exist, settled) = row.range_counts();
            serde_json::json!({
                "controller": row.controller,
                "region_settled_fraction": row.region.fraction,
                "region_seconds": row.region.seconds,
                "region_settled_fraction_mismatch": row.region_mismatch.fraction,
                "max_push_outward_worst_phase": ow,
                "max_push_outward_best_phase": ob,
                "max_push_inward_worst_phase": iw,
                "max_push_inward_best_phase": ib,
                "family_cells_settled": settled,
                "family_cells_existing": exist,
                "noise_sigmas": row.noise.iter().map(|l| l.sigma).collect::<Vec<_>>(),
                "noise_mean_steps": row.noise.iter().map(|l| l.mean_steps).collect::<Vec<_>>(),
            })
        })
        .collect();
    let designs: Vec<serde_json::Value> = r
        .designs
        .iter()
        .map(|d| {
            let mut v = design_json(d);
            v["gain_norm"] = serde_json::json!(d.gain_norm());
            v["placement_error"] = serde_json::json!(d.placement_error());
            v
        })
        .collect();
    serde_json::json!({"model": r.model, "parameters": r.parameters, "cycle": cycle_json(&r.cycle),
        "rows": rows, "designs": designs, "symmetry": r.symmetry,
        "symmetry_at_reference": r.spec.symmetry_at_reference})
}

/// The noise levels of the report's table, by value.
const REPORT_SIGMAS: [f64; 3] = [0.005, 0.01, 0.02];

/// `report.md`: the model and cycle, the setup, one table row per controller, the
/// mid-stance symmetry of the family, the designs, the figures.
fn compare_markdown<const N: usize, const M: usize>(r: &CompareReport<N, M>) -> String {
    let (s, c) = (&r.spec, &r.cycle);
    let mut md = if r.model == "point" {
        String::from("# Controller comparison: the very simple 3D walker\n\n")
    } else {
        format!(
            "# Controller comparison: the {} variant of the very simple 3D walker\n\n",
            r.model
        )
    };
    let modulus = c.lambda.0.hypot(c.lambda.1);
    md.push_str(&format!(
        "Parameters: `{}`\n\nCycle u* = ({}, {}) rad, phi_hip_dot* = {} rad/s: speed {:.3} m/s, step width {:.3} m, open-loop lambda = {:.3} ({}).\n\n",
        r.parameters, s.u[0], s.u[1], s.hip_rate, c.speed, c.step_width, c.lambda.0,
        if modulus > 1.0 { "laterally unstable" } else { "stable" }
    ));
    md.push_str(&compare_setup(s));
    md.push_str(&compare_table(r));
    md.push_str(&symmetry_section(r));
    md.push_str("\n## Designs\n\n");
    for d in &r.designs {
        md.push_str(&design_line(d));
    }
    md.push_str("\n## Figures\n\n");
    for row in &r.rows {
        let n = &row.controller;
        md.push_str(&format!(
            "![region {n}](region_{n}.png)\n![range {n}](family_{n}.png)\n"
        ));
    }
    for f in [
        "push_vs_phase",
        "noise",
        "survival",
        "eigen_vs_speed",
        "hip_path",
        "convergence",
    ] {
        md.push_str(&format!("![{f}]({f}.png)\n"));
    }
    md
}

/// The report's table: one row per controller.
fn compare_table<const N: usize, const M: usize>(r: &CompareReport<N, M>) -> String {
    let sigma_cols: Vec<String> = REPORT_SIGMAS
        .iter()
        .enumerate()
        .map(|(i, x)| {
            if i == 0 {
                format!("mean steps sigma={x}")
            } else {
                format!("sigma={x}")
            }
        })
        .collect();
    let mut md = format!("| controller | region settled | region, mismatch | push out (worst..best) m/s | push in (worst..best) m/s | range settled / cycles | {} |\n|---|---|---|---|---|---|{}\n", sigma_cols.join(" | "), "---|".repeat(REPORT_SIGMAS.len()));
    for row in &r.rows {
        let [ow, ob, iw, ib] = row.push_extremes();
        let (exist, settled) = row.range_counts();
        let means: Vec<String> = REPORT_SIGMAS
            .iter()
            .map(|&x| {
                row.noise_at(x)
                    .map_or("n/a".into(), |l| format!("{:.1}", l.mean_steps))
            })
            .collect();
        md.push_str(&format!(
            "| {} | {:.1}% | {:.1}% | {ow:.3}..{ob:.3} | {iw:.3}..{ib:.3} | {settled}/{exist} | {} |\n",
            row.controller,
            100.0 * row.region.fraction,
            100.0 * row.region_mismatch.fraction,
            means.join(" | ")
        ));
    }
    md
}

/// Whether the symmetry the symmetry controllers build on holds on the range of cycles.
fn symmetry_section<const N: usize, const M: usize>(r: &CompareReport<N, M>) -> String {
    let sym = &r.symmetry;
    let aim = if r.spec.symmetry_at_reference {
        format!(
            " The symmetry controllers aim at the reference cycle's mid-stance rate, {:.3e} rad/s.",
            r.cycle.midstance_splay_rate
        )
    } else {
        String::new()
    };
    format!(
        "\n## Mid-stance symmetry\n\nOver the {} cycles of the range, the largest |phi_splay_dot| at mid-stance is {:.2e} rad/s ({:.2e} of the cycle's post-impact splay rate): {}.{aim}\n",
        sym.cycles,
        sym.max_midstance_splay_rate,
        sym.max_relative,
        if sym.symmetric {
            "every cycle is symmetric at mid-stance, as the symmetry controllers assume"
        } else {
            "the cycles are not symmetric at mid-stance, so a controller aiming at phi_splay_dot = 0 there steers off every cycle"
        }
    )
}

/// One design in the report: its size, gain, poles and what it cannot move.
fn design_line<const N: usize>(d: &Design<N>) -> String {
    let ev: Vec<String> = d
        .closed_loop_eigenvalues
        .iter()
        .map(|e| format!("{:.4}{:+.4}i", e[0], e[1]))
        .collect();
    let fixed: Vec<String> = d
        .uncontrollable
        .iter()
        .map(|u| format!("{:.4}{:+.4}i ({})", u.eigenvalue[0], u.eigenvalue[1], u.why))
        .collect();
    format!(
        "- {} (controllable dimension {} of {N}, |K| = {:.3}{}): closed-loop eigenvalues {}; left in place: {}\n",
        d.method,
        d.controllable_dim,
        d.gain_norm(),
        if d.method == "pole" {
            format!(", placement error {:.1e}", d.placement_error())
        } else {
            String::new()
        },
        ev.join(", "),
        if fixed.is_empty() { "none".to_string() } else { fixed.join("; ") }
    )
}

/// The report's list of what was run.
fn compare_setup(s: &CompareSpec) -> String {
    let range = |v: &[f64]| (v[0], v[v.len() - 1]);
    let (h0, h1) = range(&s.range_hip_rates);
    let (w0, w1) = range(&s.range_u2);
    format!(
        "- Stability region: {g}x{g} initial disturbances (d phi_hip_dot, d phi_splay_dot) in [{dh0}, {dh1}]^2 rad/s, {steps} steps; \"settles\" = kept walking and max |x_M - x_(M-1)| < {settle:e} (energy is invariant: a hip-rate kick moves the walker to a neighbouring cycle). Mismatch: the controller's model has g +{mm}% (designs and predictions on that model).\n- Push: sideways velocity impulse in step 1 at a phase of the step, {ps} steps must follow; worst/best over {np} phases; bisection to 1/4096 of {pm} m/s.\n- Range: cycles (u1 = {u1}, phi_hip_dot* in [{h0:.1}, {h1:.1}], u2 in [{w0:.2}, {w1:.2}]) with d phi_splay_dot = {rp}, the controller designed at the reference cycle, {rs} steps.\n- Noise: sigma per step on both rates (rad/s) and both placement angles (rad), {runs} seeded runs of at most {ns} steps.\n- Sweeps at rtol {rtol:e}.\n\n",
        g = s.region.grid,
        dh0 = s.region.dh.0,
        dh1 = s.region.dh.1,
        steps = s.region.steps,
        mm = 100.0 * s.gravity_mismatch,
        ps = s.push_steps,
        np = s.push_phases.len(),
        pm = s.push_max,
        u1 = s.u[0],
        rp = s.range_perturb,
        rs = s.range_steps,
        runs = s.noise_runs,
        ns = s.noise_steps,
        settle = strider_control::sweep::SETTLE_TOL,
        rtol = sweep_stride_options().tol.rtol,
    )
}
