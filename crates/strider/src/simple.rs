//! `strider simple ...`: the very simple 3D walker.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand};
use strider_simple::{family, find_cycle, CycleOptions, LimitCycle, SpeedSpec, StepRecord};

use crate::args::{parse_pair, parse_values, CycleArgs, Values};
use crate::output::{complex_pairs, print_json, write_json, UsageError};
use strider_control::Controller;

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
    Design(Box<crate::control::DesignArgs>),
    /// Stability region of a controller: a grid of initial (d phi_hip_dot, d phi_splay_dot).
    Region(Box<crate::control::RegionArgs>),
    /// Compare all controllers (regions, pushes, range of cycles, noise) and write report.md.
    Compare(crate::control::CompareArgs),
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
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub sample_dt: f64,
    /// Print one JSON summary.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub control: crate::control::ControlArgs,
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
    pub push: Option<strider_control::Push>,
}

fn parse_push(s: &str) -> Result<strider_control::Push, String> {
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
    Ok(strider_control::Push {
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
    #[arg(long = "leg-length", default_value_t = 1.0, allow_hyphen_values = true)]
    pub leg_length: f64,
    /// Gravitational acceleration g (m/s^2).
    #[arg(long, default_value_t = 9.81, allow_hyphen_values = true)]
    pub gravity: f64,
    /// Write the table as CSV here (default: print it).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs a `simple` subcommand.
pub fn run(cmd: SimpleCommand) -> anyhow::Result<()> {
    match cmd {
        SimpleCommand::Cycle { cycle, model, json } => match model.model {
            None => {
                // Variant flags without --model are an error (they do not apply to it).
                model.build(&cycle.walker())?;
                run_cycle(&cycle, json)
            }
            Some(_) => crate::variants::run_cycle(&cycle, &model, json),
        },
        SimpleCommand::Walk(a) => run_walk(&a),
        SimpleCommand::Family(a) => run_family(&a),
        SimpleCommand::Design(a) => crate::control::run_design(&a),
        SimpleCommand::Region(a) => crate::control::run_region(&a),
        SimpleCommand::Compare(a) => crate::control::run_compare(&a),
        SimpleCommand::Turn(a) => crate::variants::run_turn(&a),
        SimpleCommand::Stand(a) => crate::variants::run_stand(&a),
        SimpleCommand::Vary(a) => crate::variants::run_vary(&a),
    }
}

/// The cycle as the JSON object other tools read (any variant's: `A` is N x N).
pub fn cycle_json<const N: usize, const M: usize>(c: &LimitCycle<N, M>) -> serde_json::Value {
    serde_json::json!({
        "x_star": c.x_star.to_vec(),
        "u_star": c.u_star.to_vec(),
        "step_time": c.step_time,
        "step_length": c.step_length,
        "step_width": c.step_width,
        "speed": c.speed,
        "pushoff_rate": c.pushoff_rate,
        "energy_loss": c.energy_loss,
        "energy": c.energy,
        "min_leg_force": c.min_leg_force,
        "max_leg_force": c.max_leg_force,
        "midstance_splay_rate": c.midstance_splay_rate,
        "A": strider_simple::cycle::rows(&c.a),
        "B": strider_simple::cycle::rows(&c.b),
        "eigenvalues": complex_pairs(&c.eig),
        "lambda": [c.lambda.0, c.lambda.1],
        "residual": c.residual,
    })
}

fn find(cycle: &CycleArgs) -> anyhow::Result<LimitCycle> {
    let w = cycle.walker().validated()?;
    Ok(find_cycle(
        &w,
        cycle.u(),
        cycle.spec(),
        &CycleOptions::default(),
    )?)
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
    println!(
        "  |lambda| = {:.6}: the cycle is open-loop {}",
        c.lambda.0.hypot(c.lambda.1),
        if c.lambda.0.hypot(c.lambda.1) < 1.0 {
            "stable"
        } else {
            "unstable"
        }
    );
    println!("  residual |S(x*) - x*| = {:.2e}", c.residual);
}

fn run_cycle(cycle: &CycleArgs, json: bool) -> anyhow::Result<()> {
    let c = find(cycle)?;
    if json {
        print_json(&cycle_json(&c))?;
    } else {
        print_cycle(&c);
    }
    Ok(())
}

/// Streams a walk's step records and trajectory to CSV files in `dir`.
pub struct WalkFiles {
    steps: BufWriter<File>,
    traj: BufWriter<File>,
}

impl WalkFiles {
    /// Creates `dir/steps.csv` and `dir/trajectory.csv` with headers.
    pub fn create(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let open = |name: &str| -> anyhow::Result<BufWriter<File>> {
            let p = dir.join(name);
            Ok(BufWriter::new(
                File::create(&p).with_context(|| format!("creating {}", p.display()))?,
            ))
        };
        let mut steps = open("steps.csv")?;
        writeln!(steps, "k,t_start,phi_hip,phi_hip_dot,phi_splay,phi_splay_dot,u1,u2,step_time,phi_hip_minus,phi_hip_dot_minus,phi_splay_minus,phi_splay_dot_minus,foot_x,foot_y,foot_z,stance_left,energy,midstance_splay_rate")?;
        let mut traj = open("trajectory.csv")?;
        writeln!(
            traj,
            "t,hip_x,hip_y,hip_z,phi_hip,phi_hip_dot,phi_splay,phi_splay_dot"
        )?;
        Ok(WalkFiles { steps, traj })
    }
    /// Appends one step.
    pub fn step(&mut self, r: &StepRecord) -> std::io::Result<()> {
        let x = r.x_start;
        let m = r.x_minus;
        let f = r.stance_foot;
        writeln!(
            self.steps,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.k,
            r.t_start,
            x[0],
            x[1],
            x[2],
            x[3],
            r.u[0],
            r.u[1],
            r.step_time,
            m[0],
            m[1],
            m[2],
            m[3],
            f[0],
            f[1],
            f[2],
            r.stance_left as u8,
            r.energy,
            r.midstance.map_or(f64::NAN, |s| s[3])
        )
    }
    /// Appends one trajectory sample.
    pub fn sample(&mut self, t: f64, hip: [f64; 3], x: &[f64; 4]) -> std::io::Result<()> {
        writeln!(
            self.traj,
            "{t},{},{},{},{},{},{},{}",
            hip[0], hip[1], hip[2], x[0], x[1], x[2], x[3]
        )
    }
    /// Flushes both files.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.steps.flush()?;
        self.traj.flush()
    }
}

/// The JSON summary of a controlled walk.
pub fn run_json(
    o: &strider_control::RunOutcome,
    midstance: &[f64],
    controller: &str,
    design: Option<serde_json::Value>,
) -> serde_json::Value {
    serde_json::json!({
        "steps_taken": o.steps_taken,
        "fell": o.fell,
        "final_state": o.final_state,
        "time": o.time,
        "midstance_splay_rate": midstance,
        "controller": controller,
        "design": design,
    })
}

fn run_walk(a: &WalkArgs) -> anyhow::Result<()> {
    let c = find(&a.cycle)?;
    if !(a.sample_dt.is_finite() && a.sample_dt > 0.0) {
        return Err(UsageError(format!(
            "invalid --sample-dt {}: expected a time > 0 s",
            a.sample_dt
        ))
        .into());
    }
    for (name, v) in [("--noise", a.noise), ("--floor-noise", a.floor_noise)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(UsageError(format!("invalid {name} {v}: expected a sigma >= 0")).into());
        }
    }
    let w = a.cycle.walker().validated()?;
    let mut x0 = c.x_star;
    if let Some((dh, ds)) = a.perturb {
        x0[1] += dh;
        x0[3] += ds;
    }
    strider_simple::check_state(&x0)?;
    let (mut ctrl, design) = crate::control::make_controller(&w, &c, &a.control)?;
    let files = match &a.out {
        Some(d) => {
            let f = WalkFiles::create(d)?;
            write_json(
                &d.join("config.json"),
                &serde_json::json!({"command": "simple walk", "args": a, "cycle": cycle_json(&c),
                    "design": design.as_ref().map(crate::control::design_json)}),
            )?;
            Some(f)
        }
        None => None,
    };
    let opts = strider_control::SimOptions {
        measure_midstance: a.json || a.out.is_some(),
        nominal_step_time: c.step_time,
        ..Default::default()
    };
    let dist = strider_control::Disturbances {
        push: a.push,
        state_noise: a.noise,
        placement_noise: a.noise,
        floor_noise: a.floor_noise,
        seed: a.seed,
    };
    // Both callbacks write to the files, never at the same time: share them through a RefCell.
    let files = std::cell::RefCell::new(files);
    let mut io_err: Option<std::io::Error> = None;
    let mut mids = Vec::new();
    let mut on_step = |r: &strider_control::StepInfo| {
        mids.push(r.midstance.map_or(f64::NAN, |m| m[3]));
        if let Some(f) = files.borrow_mut().as_mut() {
            let rec = step_record(&w, r);
            if let Err(e) = f.step(&rec) {
                io_err.get_or_insert(e);
            }
        }
    };
    let mut traj_err: Option<std::io::Error> = None;
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| {
        if let Some(f) = files.borrow_mut().as_mut() {
            if let Err(e) = f.sample(t, hip, x) {
                traj_err.get_or_insert(e);
            }
        }
    };
    let traj: Option<(f64, strider_control::sim::HipObserver<'_>)> = if a.out.is_some() {
        Some((a.sample_dt, &mut obs))
    } else {
        None
    };
    let summary = strider_control::simulate(
        &w,
        &x0,
        a.steps,
        &mut ctrl,
        &dist,
        &opts,
        &mut on_step,
        traj,
    );
    if let Some(e) = io_err.or(traj_err) {
        return Err(e).context("writing walk output");
    }
    if let Some(f) = files.into_inner() {
        f.finish().context("writing walk output")?;
    }
    if a.json {
        print_json(&run_json(
            &summary,
            &mids,
            &ctrl.name(),
            design.as_ref().map(crate::control::design_json),
        ))?;
    } else {
        println!(
            "walked {} of {} steps in {:.3} s ({} controller)",
            summary.steps_taken,
            a.steps,
            summary.time,
            ctrl.name()
        );
        if let Some(f) = &summary.fell {
            println!(
                "fell in step {} at t = {:.4} s: {}",
                f.step, f.time, f.description
            );
        }
        let f = summary.final_state;
        println!(
            "final state ({:+.6}, {:+.6}, {:+.6}, {:+.6})",
            f[0], f[1], f[2], f[3]
        );
        if let Some(d) = &a.out {
            println!(
                "wrote {}/steps.csv, trajectory.csv, config.json",
                d.display()
            );
        }
    }
    Ok(())
}

/// A controlled step as the record the walk files take.
pub fn step_record(w: &strider_simple::SimpleWalker, r: &strider_control::StepInfo) -> StepRecord {
    StepRecord {
        k: r.k,
        t_start: r.t_start,
        x_start: r.x_start,
        u: r.u,
        step_time: r.step_time,
        x_minus: r.x_minus,
        x_plus: r.x_plus,
        stance_foot: r.world.stance_foot,
        stance_left: r.world.stance_left,
        energy: w.energy(&r.x_start),
        midstance: r.midstance,
    }
}

fn run_family(a: &FamilyArgs) -> anyhow::Result<()> {
    let specs: Vec<SpeedSpec> = match (&a.hip_rate, &a.speed) {
        (Some(h), _) => h.0.iter().map(|&v| SpeedSpec::HipRate(v)).collect(),
        (None, Some(v)) => v.0.iter().map(|&v| SpeedSpec::Speed(v)).collect(),
        (None, None) => {
            return Err(
                UsageError("give --hip-rate or --speed (VALUE or FROM:TO:COUNT)".into()).into(),
            )
        }
    };
    let w = strider_simple::SimpleWalker::new(a.leg_length, a.gravity, 1.0)?;
    let opts = CycleOptions::default();
    let mut grid = Vec::new();
    for &u1 in &a.hip.0 {
        for &u2 in &a.splay.0 {
            grid.push([u1, u2]);
        }
    }
    use rayon::prelude::*;
    type Row = (
        usize,
        [f64; 2],
        Vec<Result<LimitCycle, strider_simple::SimpleError>>,
    );
    let rows: Vec<Row> = grid
        .par_iter()
        .enumerate()
        .map(|(i, &u)| (i, u, family(&w, u, &specs, &opts)))
        .collect();
    let header = "u1,u2,hip_rate,phi_splay_dot,step_time,step_length,step_width,speed,pushoff_rate,energy_loss,min_leg_force,max_leg_force,lambda_re,lambda_im,residual,error";
    let mut lines = vec![header.to_string()];
    let mut json_rows = Vec::new();
    for (_, u, fam) in &rows {
        for (spec, r) in specs.iter().zip(fam) {
            match r {
                Ok(c) => {
                    lines.push(format!(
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
                    ));
                    json_rows.push(cycle_json(c));
                }
                Err(e) => {
                    let (hd, v) = match spec {
                        SpeedSpec::HipRate(h) => (*h, f64::NAN),
                        SpeedSpec::Speed(v) => (f64::NAN, *v),
                    };
                    lines.push(format!(
                        "{},{},{hd},,,,,{v},,,,,,,,\"{}\"",
                        u[0],
                        u[1],
                        e.to_string().replace('"', "'")
                    ));
                    json_rows.push(
                        serde_json::json!({"u_star": u, "spec": spec, "error": e.to_string()}),
                    );
                }
            }
        }
    }
    if let Some(p) = &a.csv {
        std::fs::write(p, lines.join("\n") + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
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
