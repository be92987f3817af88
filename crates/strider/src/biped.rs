//! `strider biped …`: the 8-DOF biped of thesis ch. 2.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};
use strider_biped::export::Format;
use strider_biped::scenarios::{run_scenario, Scenario, Summary};
use strider_biped::{Biped, SimulationOptions, BODY_NAMES, JOINT_NAMES};
use strider_view::BipedRecorder;

use crate::args::{ConfigArg, IntegrationArgs};
use crate::files::maybe_trajectory;
use crate::output::{check_numerical, print_json, usage, write_json, write_text};

#[derive(Subcommand, Debug)]
pub enum BipedCommand {
    /// Print the model (bodies, masses, joints) or export it as URDF / MJCF.
    Model(ModelArgs),
    /// Forward dynamics at one state with the floor and every submodel off.
    Aba(AbaArgs),
    /// Simulate a ready-made scenario (on the compliant, rigid or hybrid floor).
    Simulate(SimulateArgs),
    /// Walk under the thesis' state-machine controller (2D with the aligner, or 3D).
    Walk(Box<crate::walk::WalkArgs>),
    /// The periodic gait: 2D and its Floquet multipliers, or the 3D gait family with its
    /// step-to-step LQR.
    Gait(crate::walk::GaitArgs),
    /// Search the walking controller's unstated parameters with CMA-ES over seeded walks.
    Tune(crate::walk::TuneArgs),
    /// A robustness map from a TOML spec: one walk per grid point (push magnitude, phase,
    /// direction, noise, step-down height, seed), resumable, shardable (--shard K/N).
    Region(crate::region::RegionArgs),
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
    #[command(flatten)]
    integration: IntegrationArgs,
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
    #[arg(long, default_value_t = SimulationOptions::default().sample_dt)]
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
        BipedCommand::Walk(a) => crate::walk::walk_cmd(&a),
        BipedCommand::Gait(a) => crate::walk::gait_cmd(&a),
        BipedCommand::Tune(a) => crate::walk::tune_cmd(&a),
        BipedCommand::Region(a) => crate::region::run(&a),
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
            Some(p) => write_text(p, text)?,
            None => print!("{text}"),
        }
        return Ok(());
    }
    if a.json {
        return print_json(&model_json(&biped));
    }
    print_model(&biped);
    Ok(())
}

/// The model's summary as JSON: sizes, masses, the tree.
fn model_json(biped: &Biped) -> serde_json::Value {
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
    serde_json::json!({
        "nq": m.nq,
        "nv": m.nv,
        "total_mass": m.total_mass(),
        "standing_hip_height": biped.config.standing_hip_height(),
        "bodies": bodies,
        "joints": JOINT_NAMES,
    })
}

fn print_model(biped: &Biped) {
    let m = &biped.model;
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
}

fn read_state(p: &Path) -> anyhow::Result<StateFile> {
    let text = crate::output::read_input(p)?;
    let parsed: Result<StateFile, String> = if p.extension().is_some_and(|e| e == "toml") {
        toml::from_str(&text).map_err(|e| e.to_string())
    } else {
        serde_json::from_str(&text).map_err(|e| e.to_string())
    };
    parsed.map_err(|e| usage(format!("{}: {e}", p.display())))
}

fn aba(a: &AbaArgs) -> anyhow::Result<()> {
    let biped = a.config.load()?;
    let s = read_state(&a.state)?;
    Biped::check_state(&s.q, &s.v)?;
    if let Some(i) = s.tau.iter().position(|x| !x.is_finite()) {
        return Err(usage(format!(
            "tau[{i}] = {}; accepted: finite (N m)",
            s.tau[i]
        )));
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
    let duration = a.duration.unwrap_or(scenario.default_duration());
    let mut settings = SimulationOptions::default().with_sample_dt(a.sample_dt);
    a.integration.apply(&mut settings);
    settings.validate_for(duration)?;
    let config_text = biped.config.to_toml();
    let mut view = a.out.as_ref().map(|_| BipedRecorder::new(&biped));
    // Simulated time done of the duration, moved by the output samples.
    let pb = crate::output::bar((duration * 1e3).ceil() as usize, "simulated ms");
    pb.enable_steady_tick(std::time::Duration::from_millis(500));
    let summary = maybe_trajectory(
        a.out.as_deref(),
        |s| {
            pb.set_position((s.t * 1e3) as u64);
            view.iter_mut().for_each(|v| v.sample(s))
        },
        |obs| Ok(run_scenario(biped, scenario, duration, &settings, obs)?),
    );
    pb.finish_and_clear();
    let summary: Summary = summary?;
    if let (Some(dir), Some(view)) = (&a.out, view) {
        strider_view::write_biped_scenario(dir, view, &summary)?;
        write_json(&dir.join("summary.json"), &summary)?;
        write_text(&dir.join("config.toml"), &config_text)?;
    }
    if a.json {
        print_json(&summary)?;
    } else {
        print_simulation(&summary, a.out.as_deref());
    }
    check_numerical(summary.numerical_failure.as_ref())
}

fn print_simulation(summary: &Summary, out: Option<&Path>) {
    println!(
        "scenario {} for {:.3} s",
        summary.scenario, summary.duration
    );
    if let Some(f) = &summary.fell {
        println!("  fell at {:.4} s: {}", f.t, f.reason);
    }
    if let Some(f) = &summary.numerical_failure {
        println!("  {f}");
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
    if let Some(dir) = out {
        println!(
            "  wrote {}/{{viewer.html, trajectory.csv, summary.json, config.toml}}",
            dir.display()
        );
    }
}
