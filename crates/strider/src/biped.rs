//! `strider biped …`: the 8-DOF biped of thesis ch. 2.

use std::io::BufWriter;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand, ValueEnum};
use strider_biped::export::Format;
use strider_biped::output::TrajectoryWriter;
use strider_biped::scenarios::{run_scenario, Scenario, Summary};
use strider_biped::{Biped, BipedConfig, BODY_NAMES, JOINT_NAMES};

use crate::output::{print_json, write_json, UsageError};

#[derive(Subcommand, Debug)]
pub enum BipedCommand {
    /// Print the model (bodies, masses, joints) or export it as URDF / MJCF.
    Model(ModelArgs),
    /// Forward dynamics at one state with the floor and every submodel off.
    Aba(AbaArgs),
    /// Simulate a ready-made scenario on the compliant floor.
    Simulate(SimulateArgs),
    /// Walk under the thesis' state-machine controller (2D with the aligner, or 3D).
    Walk(crate::biped_walk::WalkArgs),
    /// Find the periodic 2D gait and its Floquet multipliers.
    Gait(crate::biped_walk::GaitArgs),
    /// Search the walking controller's unstated parameters with CMA-ES over seeded walks.
    Tune(crate::biped_walk::TuneArgs),
}

#[derive(Args, Debug)]
pub struct ConfigArg {
    /// Model configuration (TOML; missing fields take the defaults of the model note).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Floor model: compliant (Hunt-Crossley springs, the default), rigid (constraint,
    /// inelastic impact, Coulomb stick/slip) or hybrid (constraint normal force, compliant
    /// friction); overrides the config's `[floor] model`.
    #[arg(long, value_name = "MODEL", value_parser = parse_floor)]
    pub floor: Option<strider_contact::FloorModel>,
}

fn parse_floor(s: &str) -> Result<strider_contact::FloorModel, String> {
    s.parse()
}

impl ConfigArg {
    pub fn load(&self) -> anyhow::Result<Biped> {
        let config = match &self.config {
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("reading {}", p.display()))?;
                BipedConfig::from_toml(&text).with_context(|| p.display().to_string())?
            }
            None => BipedConfig::default(),
        };
        let mut config = config;
        if let Some(m) = self.floor {
            config.floor.model = m;
        }
        Ok(Biped::new(config)?)
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ExportFormat {
    Urdf,
    Mjcf,
}

#[derive(Args, Debug)]
pub struct ModelArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Write the model in this format (to --out, or stdout).
    #[arg(long, value_enum)]
    export: Option<ExportFormat>,
    /// Output file for --export.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print the model summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
pub struct AbaArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// State file (JSON, or TOML if it ends in .toml) with `q` (15: torso position, torso
    /// quaternion x y z w, 8 joints), `v` (14: torso linear and angular velocity in the torso
    /// frame, 8 joint rates) and `tau` (8 joint torques).
    #[arg(long, value_name = "FILE")]
    state: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ScenarioArg {
    Drop,
    Stand,
    PassiveFall,
    Slide,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Which scenario.
    #[arg(long, value_enum)]
    scenario: ScenarioArg,
    /// Simulated time (s); default: 1.5 (drop), 10 (stand), 3 (passive-fall), 2 (slide).
    #[arg(long)]
    duration: Option<f64>,
    /// Folder for trajectory.csv, summary.json and config.toml.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Spacing of the trajectory's rows (s).
    #[arg(long, default_value_t = 1e-3)]
    sample_dt: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Deserialize)]
struct StateFile {
    q: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
}

pub fn run(c: BipedCommand) -> anyhow::Result<()> {
    match c {
        BipedCommand::Model(a) => model(&a),
        BipedCommand::Aba(a) => aba(&a),
        BipedCommand::Simulate(a) => simulate(&a),
        BipedCommand::Walk(a) => crate::biped_walk::walk_cmd(&a),
        BipedCommand::Gait(a) => crate::biped_walk::gait_cmd(&a),
        BipedCommand::Tune(a) => crate::biped_walk::tune_cmd(&a),
    }
}

fn model(a: &ModelArgs) -> anyhow::Result<()> {
    let biped = a.config.load()?;
    if let Some(f) = a.export {
        let text = biped.export(match f {
            ExportFormat::Urdf => Format::Urdf,
            ExportFormat::Mjcf => Format::Mjcf,
        });
        match &a.out {
            Some(p) => {
                std::fs::write(p, text).with_context(|| format!("writing {}", p.display()))?
            }
            None => print!("{text}"),
        }
        return Ok(());
    }
    let m = &biped.model;
    let bodies: Vec<_> = (0..m.nbodies())
        .map(|i| {
            serde_json::json!({
                "name": BODY_NAMES[i],
                "parent": m.parents[i].map(|p| BODY_NAMES[p]),
                "joint": if i == 0 { "free_flyer".to_string() } else { JOINT_NAMES[i - 1].to_string() },
                "mass": m.inertias[i].mass,
                "com": m.inertias[i].lever.as_slice(),
            })
        })
        .collect();
    let summary = serde_json::json!({
        "nq": m.nq,
        "nv": m.nv,
        "total_mass": m.total_mass(),
        "standing_hip_height": biped.config.standing_hip_height(),
        "bodies": bodies,
        "joints": JOINT_NAMES,
    });
    if a.json {
        return print_json(&summary);
    }
    println!(
        "8-DOF biped: nq = {}, nv = {}, mass {:.3} kg",
        m.nq,
        m.nv,
        m.total_mass()
    );
    println!(
        "{:<16} {:<16} {:<12} {:>8}",
        "body", "parent", "joint", "mass kg"
    );
    for (i, name) in BODY_NAMES.iter().enumerate() {
        let parent = m.parents[i].map_or("world", |p| BODY_NAMES[p]);
        let joint = if i == 0 {
            "free_flyer"
        } else {
            JOINT_NAMES[i - 1]
        };
        println!(
            "{name:<16} {parent:<16} {joint:<12} {:>8.3}",
            m.inertias[i].mass
        );
    }
    Ok(())
}

fn read_state(p: &Path) -> anyhow::Result<StateFile> {
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    let parsed: Result<StateFile, String> = if p.extension().is_some_and(|e| e == "toml") {
        toml::from_str(&text).map_err(|e| e.to_string())
    } else {
        serde_json::from_str(&text).map_err(|e| e.to_string())
    };
    parsed.map_err(|e| crate::output::UsageError(format!("{}: {e}", p.display())).into())
}

fn aba(a: &AbaArgs) -> anyhow::Result<()> {
    let biped = a.config.load()?;
    let s = read_state(&a.state)?;
    Biped::check_state(&s.q, &s.v)?;
    if let Some(i) = s.tau.iter().position(|x| !x.is_finite()) {
        return Err(UsageError(format!("tau[{i}] = {}; accepted: finite (N m)", s.tau[i])).into());
    }
    let mut ws = strider_biped::Workspace::new(&biped);
    let qdd = biped.free_dynamics(&mut ws, &s.q, &s.v, &s.tau)?;
    let out = serde_json::json!({ "qdd": qdd.as_slice() });
    if a.json {
        return print_json(&out);
    }
    println!(
        "qdd (torso linear, angular in the torso frame; then {}):",
        JOINT_NAMES.join(", ")
    );
    for (k, x) in qdd.iter().enumerate() {
        println!("  [{k:2}] {x:>+.12e}");
    }
    Ok(())
}

fn simulate(a: &SimulateArgs) -> anyhow::Result<()> {
    let biped = a.config.load()?;
    let scenario = match a.scenario {
        ScenarioArg::Drop => Scenario::Drop,
        ScenarioArg::Stand => Scenario::Stand,
        ScenarioArg::PassiveFall => Scenario::PassiveFall,
        ScenarioArg::Slide => Scenario::Slide,
    };
    if !(a.sample_dt.is_finite() && a.sample_dt > 0.0) {
        return Err(crate::output::UsageError(format!(
            "--sample-dt = {}; accepted: finite and > 0 s",
            a.sample_dt
        ))
        .into());
    }
    let duration = a.duration.unwrap_or(scenario.default_duration());
    let config_text = biped.config.to_toml();
    let summary: Summary = if let Some(dir) = &a.out {
        let s = with_trajectory(
            dir,
            |_| {},
            |obs| Ok(run_scenario(biped, scenario, duration, a.sample_dt, obs)?),
        )?;
        write_json(&dir.join("summary.json"), &s)?;
        std::fs::write(dir.join("config.toml"), &config_text)?;
        s
    } else {
        run_scenario(biped, scenario, duration, a.sample_dt, |_| {
            ControlFlow::Continue(())
        })?
    };
    if a.json {
        return print_json(&summary);
    }
    println!(
        "scenario {} for {:.3} s",
        summary.scenario, summary.duration
    );
    if let Some(f) = &summary.fell {
        println!("  fell at {:.4} s: {}", f.t, f.reason);
    }
    println!(
        "  penetration  left {:.4} mm, right {:.4} mm",
        1e3 * summary.penetration[0],
        1e3 * summary.penetration[1]
    );
    println!(
        "  normal force left {:.3} N, right {:.3} N",
        summary.normal_force[0], summary.normal_force[1]
    );
    println!("  max slip speed {:.3e} m/s", summary.max_slip_speed);
    println!(
        "  energy {:.4} J -> {:.4} J",
        summary.energy_start, summary.energy_end
    );
    println!(
        "  integrator: {} steps ({} rejected), {} rhs evaluations, {} jacobians, {} segments",
        summary.steps_taken,
        summary.steps_rejected,
        summary.rhs_evaluations,
        summary.jacobians,
        summary.segments
    );
    if summary.floor.is_constrained() {
        println!(
            "  {} floor: {} constraint solves, {} impacts, drift up to {:.1e} m, slip {:.4} mm",
            summary.floor.name(),
            summary.constraint_solves,
            summary.impacts,
            summary.max_drift,
            1e3 * summary.slip_distance
        );
    }
    if let Some(dir) = &a.out {
        println!(
            "  wrote {}/{{trajectory.csv, summary.json, config.toml}}",
            dir.display()
        );
    }
    Ok(())
}

/// Runs `run` with an observer that streams every sample to `dir/trajectory.csv` (after
/// handing it to `also`). A write error stops the run at that sample and is returned.
pub fn with_trajectory<T>(
    dir: &Path,
    mut also: impl FnMut(&strider_biped::sim::Sample),
    run: impl FnOnce(
        &mut dyn FnMut(&strider_biped::sim::Sample) -> ControlFlow<()>,
    ) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join("trajectory.csv");
    let file =
        std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = TrajectoryWriter::new(BufWriter::new(file))?;
    let mut io_err = None;
    let out = run(&mut |sample| {
        also(sample);
        match w.write(sample) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                io_err = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = io_err {
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    w.finish()?;
    Ok(out)
}
