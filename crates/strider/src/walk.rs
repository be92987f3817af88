//! `strider biped walk | gait | tune`: the walking controllers of thesis §2.5–2.6 and
//! beyond. Every command turns its flags into a library spec ([`strider_walk::WalkSpec`],
//! [`strider_gait::PeriodicGaitSpec`] / [`strider_gait::FamilySpec`],
//! [`strider_walk::tune::TuneSpec`]), makes one library call and renders the result.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use strider_biped::AlignerParams;
use strider_gait::{FamilyProgress, FamilySpec, FinderStage, PeriodicGaitSpec};
use strider_view::BipedRecorder;
use strider_walk::tune::{tune_2d_resumable, TuneReport, TuneSpec};
use strider_walk::{
    read_walk_config_over, run_walk, run_walk_with_progress, walk_config_toml, ControllerName,
    FamilySource, FootPlacement, GaitFamily, Preset, RunOptions, SectionEvent, Start, StartKind,
    StepLqrTable, TorsoPush, WalkMode, WalkReport, WalkSpec,
};

use crate::args::{finite_pair, number_list, ConfigArg, IntegrationArgs, MethodArg};
use crate::figures::{walk_figures, Recorder};
use crate::files::{maybe_trajectory, write_decisions, write_steps};
use crate::output::{
    bar, check_numerical, create_dir, print_json, resumed_bar, sorted, usage, write_json,
    write_text, Stages,
};

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ModeArg {
    #[value(name = "2d")]
    TwoD,
    #[value(name = "3d")]
    ThreeD,
}

/// The thesis' own experiments (`strider_walk::Preset`).
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum PresetArg {
    /// §2.5.1: Table 2.2 as written (stance ankle 0), aligner 1500/100.
    #[value(name = "thesis-2d")]
    Thesis2d,
    /// §2.6: heel walking (feet straight up), splay -0.2, splay joints at ±0.20 m,
    /// aligner 100/13.
    #[value(name = "thesis-3d")]
    Thesis3d,
    /// thesis-3d with the splay joints at ±0.25 m.
    #[value(name = "thesis-3d-outer")]
    Thesis3dOuter,
}

impl PresetArg {
    pub fn preset(self) -> Preset {
        match self {
            PresetArg::Thesis2d => Preset::Thesis2d,
            PresetArg::Thesis3d => Preset::Thesis3d,
            PresetArg::Thesis3dOuter => Preset::Thesis3dOuter,
        }
    }
}

impl ModeArg {
    fn mode(self) -> WalkMode {
        match self {
            ModeArg::TwoD => WalkMode::TwoD,
            ModeArg::ThreeD => WalkMode::ThreeD,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ControllerArg {
    /// No sideways foot placement (splays at their setpoint).
    None,
    /// The thesis' trajectory prediction (§2.6).
    Predictor,
    /// The symmetry rule: zero sideways velocity at mid-stance, applied through the swing.
    Symmetry,
    /// Capture point plus an outward offset.
    Capture,
    /// Extrapolated centre of mass (capture point at touchdown) about the stance contact,
    /// applied through the swing.
    Xcom,
    /// The step-to-step LQR over a gait family (3D down to no aligner; --family).
    Lqr,
}

impl ControllerArg {
    fn name(self) -> ControllerName {
        match self {
            ControllerArg::None => ControllerName::None,
            ControllerArg::Predictor => ControllerName::Predictor,
            ControllerArg::Symmetry => ControllerName::Symmetry,
            ControllerArg::Capture => ControllerName::Capture,
            ControllerArg::Xcom => ControllerName::Xcom,
            ControllerArg::Lqr => ControllerName::Lqr,
        }
    }
}

/// Where a walk under `--controller lqr` starts.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum StartArg {
    /// The push start (as every other controller).
    Push,
    /// The family's periodic gait at the walk's (starting) aligner gains.
    Gait,
}

#[derive(Args, Debug)]
pub struct WalkArgs {
    #[command(flatten)]
    config: ConfigArg,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// 2D (aligner holds the torso, splays held) or 3D [default: 2d, or the preset's].
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// A thesis experiment's model and walk parameters; --config, --walk-config and the
    /// other flags override its values.
    #[arg(long, value_enum, conflicts_with = "mode")]
    preset: Option<PresetArg>,
    /// Sideways foot placement (3D).
    #[arg(long, value_enum, default_value = "none")]
    controller: ControllerArg,
    /// Controller parameters (TOML of `WalkParams`; missing fields take the mode's defaults).
    #[arg(long, value_name = "FILE")]
    walk_config: Option<PathBuf>,
    /// Aligner gains `KP,KD` (N m/rad, N m s/rad); with --aligner-ramp the final gains.
    #[arg(long, value_name = "KP,KD")]
    aligner: Option<String>,
    /// Start from the aligner gains of --aligner-start and weaken them linearly to
    /// --aligner over this many steps.
    #[arg(long, value_name = "STEPS")]
    aligner_ramp: Option<usize>,
    /// Aligner gains at the start of a ramp (default 500,50; with --controller lqr the
    /// walk parameters' own, 100,13 in 3D).
    #[arg(long, value_name = "KP,KD")]
    aligner_start: Option<String>,
    /// The gait family of --controller lqr (JSON from `strider biped gait --mode 3d`;
    /// default: the embedded one, or the family named in --walk-config's [step_lqr]).
    #[arg(long, value_name = "FILE")]
    family: Option<PathBuf>,
    /// Where --controller lqr starts; default: at the family's gait if it has one at the
    /// walk's aligner gains and there is no --aligner-ramp, else the push start.
    #[arg(long, value_enum)]
    start: Option<StartArg>,
    /// Steps to walk.
    #[arg(long, default_value_t = 20)]
    steps: usize,
    /// Speed reference of the ankle speed controller (m/s).
    #[arg(long, conflicts_with = "v_ramp")]
    v_ref: Option<f64>,
    /// Ramp the speed reference from V0 to V1 over the walk (m/s).
    #[arg(long, value_name = "V0,V1")]
    v_ramp: Option<String>,
    /// Random torso velocity kick at every touchdown, standard deviation (m/s).
    #[arg(long, default_value_t = RunOptions::default().disturbances.noise)]
    noise: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// A sideways push `STEP,PHASE,DVY`: at PHASE (fraction of a step) of step STEP, add
    /// DVY (m/s) to the torso's sideways velocity.
    #[arg(long, value_name = "STEP,PHASE,DVY")]
    push: Option<String>,
    /// A step in the floor `X,DZ`: beyond x = X (m) the floor is DZ (m) higher (negative:
    /// a step down).
    #[arg(long, value_name = "X,DZ")]
    step_down: Option<String>,
    /// Folder for trajectory.csv, steps.csv, summary.json, config files and figures.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Spacing of the trajectory's rows (s).
    #[arg(long, default_value_t = RunOptions::default().simulation.sample_dt)]
    sample_dt: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum SectionArg {
    /// Swing-foot touchdown (state 1 begins).
    Touchdown,
    /// Mid-stance pass (state 2 begins).
    Pass,
}

#[derive(Args, Debug)]
pub struct GaitArgs {
    #[command(flatten)]
    config: ConfigArg,
    #[command(flatten)]
    method: MethodArg,
    /// 2D: the thesis controller's periodic gait. 3D: the gait family by continuation in
    /// the aligner's gains with a step-to-step LQR at each (for --controller lqr).
    #[arg(long, value_enum, default_value = "2d")]
    mode: ModeArg,
    /// Controller parameters (TOML of `WalkParams`).
    #[arg(long, value_name = "FILE")]
    walk_config: Option<PathBuf>,
    /// 3D: the family of a preset's walker (its model, walk parameters and push start;
    /// --config and --walk-config are read over it), e.g. thesis-3d, the heel walker.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// Relative tolerance of the step-map integrations (default 1e-9 in 2D, 1e-8 in 3D).
    #[arg(long)]
    rtol: Option<f64>,
    /// 3D: the aligner stiffnesses of the continuation, in order (N m/rad; kd = 0.13 kp).
    /// The first must walk stably with fixed splays.
    #[arg(long, value_name = "KP,KP,...", default_value_t = default_levels())]
    levels: String,
    /// 3D: where the step map's section (and the LQR's decision) lies.
    #[arg(long, value_enum, default_value = "touchdown")]
    at: SectionArg,
    /// 3D: step-size control between levels: when Newton fails at a level, halve the
    /// step from the previous one up to this many times (0 ..= 8; secant guesses; only
    /// the listed levels are kept). 0 = each level straight from the previous one.
    #[arg(long, default_value_t = 0)]
    halvings: usize,
    /// 3D: central-difference step of the Jacobians (map coordinates, rad for the splays).
    #[arg(long, default_value_t = FamilySpec::default().eps)]
    eps: f64,
    /// 3D: decisions per step of the controller: 1 = once at the section; N > 1 = the
    /// periodic LQR at the touchdown and N - 1 equally spaced times after it (needs the
    /// touchdown section).
    #[arg(long, default_value_t = FamilySpec::default().pieces)]
    pieces: usize,
    /// 3D: folder for family.json (usable with `walk --controller lqr --family`),
    /// levels.csv, summary.json and checkpoint.txt (each finished level: a rerun into the
    /// same folder continues an interrupted computation, with the same result).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
pub struct TuneArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Search what a preset leaves unstated (thesis-2d: ankle gains, speed controller,
    /// touchdown load, start-up, the ankle's zero; the stance and swing ankle setpoints
    /// stay at Table 2.2's 0 and -0.25), over its model.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// Which gait's unstated parameters to search (2D: ankle gains, stance ankle, speed
    /// controller, touchdown detection, start-up).
    #[arg(long, value_enum, default_value = "2d")]
    mode: ModeArg,
    /// CMA-ES generations.
    #[arg(long, default_value_t = TuneSpec::default().generations)]
    generations: usize,
    /// Candidates per generation.
    #[arg(long, default_value_t = TuneSpec::default().population)]
    population: usize,
    /// Seeded noisy walks per candidate.
    #[arg(long, default_value_t = TuneSpec::default().seeds)]
    seeds: u64,
    /// Steps per walk.
    #[arg(long, default_value_t = TuneSpec::default().steps)]
    steps: usize,
    /// Torso velocity kick at every touchdown, standard deviation (m/s).
    #[arg(long, default_value_t = TuneSpec::default().noise)]
    noise: f64,
    /// Seed of the search (and base of the walks' seeds).
    #[arg(long, default_value_t = TuneSpec::default().seed)]
    seed: u64,
    /// Folder for walk.toml (the best parameters, usable with --walk-config), history.csv,
    /// and checkpoint.txt (every generation's costs: a rerun into the same folder continues
    /// an interrupted search, with the same result).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// The default family's aligner stiffnesses as the `--levels` flag writes them.
fn default_levels() -> String {
    let kps: Vec<String> = FamilySpec::default()
        .levels
        .iter()
        .map(|l| l.kp.to_string())
        .collect();
    kps.join(",")
}

/// `--walk-config` read over `mode`'s defaults, with its `[step_lqr]` table.
fn walk_config(
    mode: WalkMode,
    file: &Option<PathBuf>,
) -> anyhow::Result<(strider_walk::WalkParams, Option<StepLqrTable>)> {
    walk_config_over(&strider_walk::WalkParams::for_mode(mode), file)
}

/// `--walk-config` read over `base` (a preset's or a mode's parameters).
fn walk_config_over(
    base: &strider_walk::WalkParams,
    file: &Option<PathBuf>,
) -> anyhow::Result<(strider_walk::WalkParams, Option<StepLqrTable>)> {
    let Some(path) = file else {
        return Ok((*base, None));
    };
    let text = crate::output::read_input(path)?;
    Ok(read_walk_config_over(
        base,
        &text,
        &path.display().to_string(),
    )?)
}

fn aligner(name: &str, s: &str) -> anyhow::Result<AlignerParams> {
    let (kp, kd) = finite_pair(name, s)?;
    Ok(AlignerParams { kp, kd })
}

impl WalkArgs {
    /// The walk these flags describe.
    fn spec(&self) -> anyhow::Result<WalkSpec> {
        let mut spec = match self.preset {
            Some(p) => p.preset().spec(),
            None => WalkSpec::new(self.mode.unwrap_or(ModeArg::TwoD).mode()),
        };
        let (params, table) = walk_config_over(&spec.params, &self.walk_config)?;
        let lqr = self.controller == ControllerArg::Lqr;
        if !lqr && (self.family.is_some() || self.start.is_some()) {
            return Err(usage("--family and --start are for --controller lqr"));
        }
        if !lqr && table.is_some() {
            return Err(usage(
                "--walk-config has a [step_lqr] table (a walk under the step LQR): add --controller lqr",
            ));
        }
        spec.model = self.config.config_over(&spec.model)?;
        spec.params = params;
        let name = self.controller.name();
        // A preset's own gains for a rule (the heel walker's), else the sole walker's.
        spec.placement = match self.preset.and_then(|p| p.preset().rule(name)) {
            Some(rule) => FootPlacement::Rule { rule },
            None => name.placement(),
        };
        if let FootPlacement::Lqr { family, .. } = &mut spec.placement {
            *family = match (&self.family, &table) {
                (Some(p), _) => FamilySource::File(
                    std::fs::canonicalize(p)
                        .with_context(|| format!("--family {}", p.display()))?,
                ),
                (None, Some(t)) => t.family.clone(),
                (None, None) => FamilySource::Default,
            };
        }
        spec.start = match self
            .start
            .map(|s| match s {
                StartArg::Push => StartKind::Push,
                StartArg::Gait => StartKind::Gait,
            })
            .or(table.map(|t| t.start))
        {
            Some(StartKind::Push) => Start::Push,
            Some(StartKind::Gait) => Start::FamilyGait,
            None => Start::Auto,
        };
        self.schedule(&mut spec)?;
        spec.run.steps = self.steps;
        spec.run.simulation.sample_dt = self.sample_dt;
        self.integration.apply(&mut spec.run.simulation);
        spec.run.disturbances.noise = self.noise;
        spec.run.disturbances.seed = self.seed;
        spec.run.disturbances.push = self.push()?;
        if let Some(s) = &self.step_down {
            let (x, dz) = finite_pair("--step-down", s)?;
            spec.model.floor_shape = strider_contact::FloorShape::Step {
                x,
                before: 0.0,
                after: dz,
            };
        }
        Ok(spec)
    }

    /// The aligner's gains and ramp, the speed reference and its ramp.
    fn schedule(&self, spec: &mut WalkSpec) -> anyhow::Result<()> {
        let gains = match &self.aligner {
            Some(s) => aligner("--aligner", s)?,
            None => spec.params.aligner,
        };
        match self.aligner_ramp {
            Some(n) => {
                let start = self
                    .aligner_start
                    .as_deref()
                    .map(|s| aligner("--aligner-start", s))
                    .transpose()?;
                spec.ramp_aligner(n, gains, start);
            }
            None => spec.params.aligner = gains,
        }
        if let Some(v) = self.v_ref {
            spec.params.set_speed_reference(v);
        }
        if let Some(s) = &self.v_ramp {
            let (v0, v1) = finite_pair("--v-ramp", s)?;
            spec.ramp_speed(v0, v1);
        }
        Ok(())
    }

    fn push(&self) -> anyhow::Result<Option<TorsoPush>> {
        let Some(s) = &self.push else {
            return Ok(None);
        };
        let [step, phase, dvy] = number_list("--push", s)?[..] else {
            return Err(usage(format!("--push = {s:?}; accepted: STEP,PHASE,DVY")));
        };
        if !(step >= 0.0 && step.fract() == 0.0) {
            return Err(usage(format!(
                "--push = {s:?}; accepted: a whole STEP >= 0"
            )));
        }
        Ok(Some(TorsoPush::sideways(step as usize, phase, dvy)))
    }
}

pub fn walk_cmd(a: &WalkArgs) -> anyhow::Result<()> {
    let spec = a.spec()?;
    spec.validate()?;
    let mut rec = Recorder::new();
    let mut view = a
        .out
        .as_ref()
        .map(|_| BipedRecorder::for_config(&spec.model))
        .transpose()?;
    // Steps done of the walk's steps, with their rate and ETA (a fall ends it early).
    let pb = bar(spec.run.steps, "steps walked");
    pb.enable_steady_tick(std::time::Duration::from_millis(500));
    let report = maybe_trajectory(
        a.out.as_deref(),
        |s| {
            rec.add(s);
            view.iter_mut().for_each(|v| v.sample(s));
        },
        |obs| {
            Ok(run_walk_with_progress(&spec, obs, |m| {
                pb.set_position(m.step as u64)
            })?)
        },
    )?;
    pb.finish_and_clear();
    if let (Some(dir), Some(view)) = (&a.out, view) {
        write_walk_folder(dir, &spec, &report, &rec, view)?;
    }
    if a.json {
        print_json(&sorted(&report.summary)?)?;
    } else {
        print_walk(&report, a.out.as_deref());
    }
    check_numerical(report.result.numerical_failure.as_ref())
}

/// A walk's folder: steps.csv, summary.json, config.toml, walk.toml (with `[step_lqr]`
/// and decisions.csv under the LQR), the figures, viewer.html and walk.gif.
fn write_walk_folder(
    dir: &Path,
    spec: &WalkSpec,
    r: &WalkReport,
    rec: &Recorder,
    view: BipedRecorder,
) -> anyhow::Result<()> {
    write_steps(&dir.join("steps.csv"), &r.result)?;
    write_json(&dir.join("summary.json"), &sorted(&r.summary)?)?;
    write_text(&dir.join("config.toml"), spec.model.to_toml())?;
    let table = r.lqr.as_ref().map(|l| l.table());
    write_text(
        &dir.join("walk.toml"),
        walk_config_toml(&r.params, table.as_ref())?,
    )?;
    if let Some(l) = &r.lqr {
        write_decisions(&dir.join("decisions.csv"), &l.decisions)?;
    }
    if !r.result.steps.is_empty() {
        walk_figures(dir, rec, &r.result)?;
    }
    strider_view::write_biped_walk(dir, view, spec, r)?;
    Ok(())
}

/// The heading of travel after the start-up, for printing.
fn travel(r: &strider_walk::WalkResult) -> String {
    r.travel_heading(r.steps.len().min(4))
        .map_or("n/a".to_string(), |h| format!("{h:.3} rad"))
}

fn print_walk(r: &WalkReport, out: Option<&Path>) {
    let (res, g) = (&r.result, &r.summary.gait);
    let lqr = r.lqr.as_ref().map_or(String::new(), |l| {
        format!(
            " under the step LQR (family {}, from the {}; final heading {:.3} rad (torso yaw), \
             heading of travel {})",
            l.family,
            match l.start {
                StartKind::Push => "push start".to_string(),
                StartKind::Gait => format!(
                    "periodic gait at aligner {}/{}",
                    r.params.aligner.kp, r.params.aligner.kd
                ),
            },
            res.final_heading(),
            travel(&r.result)
        )
    });
    let fell = res.fell.as_ref().map_or(String::new(), |f| {
        format!(", fell at {:.3} s: {}", f.t, f.reason)
    }) + &res
        .numerical_failure
        .as_ref()
        .map_or(String::new(), |f| format!(", ended by a {f}"));
    let dim = if r.summary.mode == WalkMode::TwoD {
        "2D"
    } else {
        "3D"
    };
    println!("{dim} walk{lqr}: {} steps{fell}", res.steps_taken);
    println!(
        "  averaged over {} steps (first {} skipped):",
        g.averaged_steps,
        res.steps.len().min(4)
    );
    println!(
        "  step time {:.3} s, step length {:.3} m, speed {:.3} m/s, clearance {:.1} mm",
        g.step_time,
        g.step_length,
        g.speed,
        1e3 * g.clearance
    );
    println!(
        "  actuator power {:.2} W (positive {:.2} W, peak {:.0} W), specific resistance {:.3}",
        g.mean_power, g.positive_power, g.peak_power, g.specific_resistance
    );
    println!(
        "  floor dissipation {:.3} J/step, stance penetration {:.1} mm, hip drop {:.1} mm",
        g.floor_dissipation,
        1e3 * g.penetration,
        1e3 * g.hip_drop
    );
    if let Some(dir) = out {
        println!(
            "  wrote {}/{{viewer.html, walk.gif, trajectory.csv, steps.csv, summary.json, config.toml, walk.toml{}, figures}}",
            dir.display(),
            if r.lqr.is_some() { ", decisions.csv" } else { "" }
        );
    }
}

pub fn gait_cmd(a: &GaitArgs) -> anyhow::Result<()> {
    if a.mode == ModeArg::ThreeD {
        return gait_family_cmd(a);
    }
    if a.out.is_some() || a.at != SectionArg::Touchdown || a.preset.is_some() {
        return Err(usage(
            "--out, --at and --preset are for --mode 3d (the gait family)",
        ));
    }
    let (params, _) = walk_config(WalkMode::TwoD, &a.walk_config)?;
    let spec = PeriodicGaitSpec {
        model: a.config.config()?,
        params,
        rtol: a.rtol.unwrap_or(PeriodicGaitSpec::default().rtol),
        method: a.method.choice().unwrap_or_default(),
        ..Default::default()
    };
    // One bar over the guess walk's steps and each Jacobian's columns; Newton's iteration
    // count is not known ahead, so each Jacobian adds its columns when it starts.
    let stages = Stages::new();
    let g = strider_gait::find_periodic_gait_with_progress(&spec, &|p| {
        let label = match p.stage {
            FinderStage::GuessWalk => "guess walk, steps".to_string(),
            FinderStage::Jacobian {
                iteration,
                residual,
            } => format!("Newton {iteration}, residual {residual:.1e}, Jacobian columns"),
        };
        stages.update(&label, p.done, p.total);
    });
    stages.finish();
    let g = g?;
    if a.json {
        return print_json(&sorted(&g.summary())?);
    }
    println!(
        "periodic 2D gait: step time {:.6} s, residual {:.2e} after {} Newton iterations",
        g.step_time, g.residual, g.iterations
    );
    println!("step-to-step Floquet multipliers (largest first):");
    for m in g.multipliers.iter().take(8) {
        println!("  {:+.6} {:+.6}i   |{:.6}|", m[0], m[1], m[0].hypot(m[1]));
    }
    println!("(-1 is the sideways translation, mirrored every step; the rest are the gait's own)");
    Ok(())
}

impl GaitArgs {
    /// The family these flags describe.
    fn family_spec(&self) -> anyhow::Result<FamilySpec> {
        let kps = number_list("--levels", &self.levels)?;
        let d = FamilySpec::default();
        let (model, params, guess_push) = match self.preset.map(|p| p.preset()) {
            Some(p) if p.mode() != WalkMode::ThreeD => {
                return Err(usage(format!(
                    "--preset {p} is a 2D walker; accepted for a gait family: a 3D preset"
                )))
            }
            Some(p) => {
                let (params, _) = walk_config_over(&p.params(), &self.walk_config)?;
                let run = p.run();
                (
                    self.config.config_over(&p.model())?,
                    params,
                    Some([run.v0, run.start_angle]),
                )
            }
            None => (
                self.config.config()?,
                walk_config(WalkMode::ThreeD, &self.walk_config)?.0,
                d.guess_push,
            ),
        };
        Ok(FamilySpec {
            model,
            params,
            guess_push,
            levels: kps
                .iter()
                .map(|&kp| strider_gait::design::level(kp))
                .collect(),
            at: match self.at {
                SectionArg::Touchdown => SectionEvent::Touchdown,
                SectionArg::Pass => SectionEvent::Pass,
            },
            rtol: self.rtol.unwrap_or(d.rtol),
            method: self.method.choice().unwrap_or(d.method),
            eps: self.eps,
            pieces: self.pieces,
            halvings: self.halvings,
            ..d
        })
    }
}

/// `strider biped gait --mode 3d`: the gait family and its LQR at each aligner level.
fn gait_family_cmd(a: &GaitArgs) -> anyhow::Result<()> {
    let spec = a.family_spec()?;
    spec.validate()?;
    let n = spec.levels.len();
    // With --out each level is checkpointed there; a rerun into the folder continues.
    let checkpoint = match &a.out {
        Some(dir) => {
            create_dir(dir)?;
            Some(dir.join("checkpoint.txt"))
        }
        None => None,
    };
    // One bar over every unit of work: the gaits, then (with pieces > 1) the orbits.
    let units = if spec.pieces > 1 { 2 * n } else { n };
    let mut pb = bar(units, "gait family");
    pb.set_message(format!("gait kp {}", spec.levels[0].kp));
    pb.enable_steady_tick(std::time::Duration::from_millis(500));
    let t0 = std::time::Instant::now();
    let mut seconds = Vec::new();
    let (mut gaits_done, mut orbits_done) = (0, 0);
    let family = strider_gait::compute_family_resumable(&spec, checkpoint.as_deref(), |p| {
        match p {
            FamilyProgress::Gait(_) => {
                seconds.push(t0.elapsed().as_secs_f64());
                gaits_done += 1;
            }
            FamilyProgress::Orbit(_) => orbits_done += 1,
            FamilyProgress::Resumed { gaits, orbits } => {
                pb.finish_and_clear();
                pb = resumed_bar(
                    units,
                    gaits + orbits,
                    "gait family",
                    checkpoint.as_deref().unwrap_or(Path::new("")),
                );
                seconds = vec![0.0; gaits];
                (gaits_done, orbits_done) = (gaits, orbits);
            }
        }
        pb.set_position((gaits_done + orbits_done) as u64);
        pb.set_message(
            match (spec.levels.get(gaits_done), spec.levels.get(orbits_done)) {
                (Some(l), _) => format!("gait kp {}", l.kp),
                (None, Some(l)) => format!("orbit kp {}", l.kp),
                _ => "done".into(),
            },
        );
    })?;
    pb.finish_and_clear();
    let summary = sorted(&family.summary())?;
    if let Some(dir) = &a.out {
        write_family_folder(dir, &family, &summary)?;
    }
    if a.json {
        return print_json(&summary);
    }
    print_family(&family, &seconds, a.out.as_deref());
    Ok(())
}

/// family.json, levels.csv and summary.json.
fn write_family_folder(
    dir: &Path,
    family: &GaitFamily,
    summary: &serde_json::Value,
) -> anyhow::Result<()> {
    create_dir(dir)?;
    let mut text = serde_json::to_string(family)?;
    text.push('\n');
    write_text(&dir.join("family.json"), text)?;
    let mut csv = String::from(
        "kp,kd,step_time,residual,open_loop_radius,closed_loop_radius,swing_splay,stance_splay\n",
    );
    for l in &family.summary().levels {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            l.kp,
            l.kd,
            l.step_time,
            l.residual,
            l.open_loop_radius,
            l.closed_loop_radius,
            l.splay[0],
            l.splay[1]
        ));
    }
    write_text(&dir.join("levels.csv"), csv)?;
    write_json(&dir.join("summary.json"), summary)
}

fn print_family(family: &GaitFamily, seconds: &[f64], out: Option<&Path>) {
    println!(
        "3D gait family by continuation in the aligner gains ({} section, rtol {:e}, eps {:e}):",
        match family.at {
            SectionEvent::Touchdown => "touchdown",
            SectionEvent::Pass => "pass",
        },
        family.rtol,
        family.eps
    );
    println!(
        "{:>7} {:>7} {:>9} {:>9} {:>11} {:>11} {:>11} {:>8}",
        "kp", "kd", "step s", "residual", "open |m|", "closed |m|", "orbit |m|", "at s"
    );
    for (l, t) in family.summary().levels.iter().zip(seconds) {
        let orbit = l
            .orbit_closed_loop_radius
            .map_or("-".to_string(), |r| format!("{r:.3}"));
        println!(
            "{:>7.2} {:>7.2} {:>9.4} {:>9.1e} {:>11.3} {:>11.3} {:>11} {:>8.0}",
            l.kp, l.kd, l.step_time, l.residual, l.open_loop_radius, l.closed_loop_radius, orbit, t
        );
    }
    if family.pieces > 1 {
        println!(
            "(closed |m|: one decision a step; orbit |m|: {} decisions a step, the walk's controller)",
            family.pieces
        );
    }
    match out {
        Some(dir) => println!(
            "wrote {}/{{family.json, levels.csv, summary.json}}; walk with it: strider biped walk --mode 3d --controller lqr --family {}/family.json --aligner 0,0",
            dir.display(),
            dir.display()
        ),
        None => println!("(not stored: add --out DIR to write family.json)"),
    }
}

pub fn tune_cmd(a: &TuneArgs) -> anyhow::Result<()> {
    if a.mode != ModeArg::TwoD {
        return Err(usage(
            "tune searches the 2D gait's unstated parameters; use --mode 2d",
        ));
    }
    let preset = a.preset.map(PresetArg::preset);
    if preset.is_some_and(|p| p.mode() != WalkMode::TwoD) {
        return Err(usage(
            "tune searches a 2D gait's unstated parameters; accepted: --preset thesis-2d",
        ));
    }
    let base = preset.map_or_else(strider_biped::BipedConfig::default, Preset::model);
    let spec = TuneSpec {
        model: a.config.config_over(&base)?,
        preset,
        generations: a.generations,
        population: a.population,
        seeds: a.seeds,
        steps: a.steps,
        noise: a.noise,
        seed: a.seed,
        ..Default::default()
    };
    spec.validate()?;
    // With --out the search checkpoints each generation there; a rerun continues.
    let checkpoint = match &a.out {
        Some(dir) => {
            create_dir(dir)?;
            Some(dir.join("checkpoint.txt"))
        }
        None => None,
    };
    let pb = std::sync::OnceLock::new();
    let r = tune_2d_resumable(&spec, checkpoint.as_deref(), &|p| {
        let pb = pb.get_or_init(|| {
            resumed_bar(
                p.total,
                p.resumed,
                "walks",
                checkpoint.as_deref().unwrap_or(Path::new("")),
            )
        });
        pb.set_position((p.resumed + p.done) as u64);
    })?;
    if let Some(pb) = pb.get() {
        pb.finish_and_clear();
    }
    let json = sorted(&r)?;
    if let Some(dir) = &a.out {
        write_tune_folder(dir, &r, &json)?;
    }
    if a.json {
        return print_json(&json);
    }
    println!(
        "best cost {:.4} (minus mean steps survived, plus distance to the thesis gait) after {} walks",
        r.best_cost, r.walks
    );
    for (k, v) in &r.values {
        println!("  {k:<18} {v:.6}");
    }
    if let Some(dir) = &a.out {
        println!(
            "wrote {}/{{walk.toml, history.csv, result.json}}",
            dir.display()
        );
    }
    Ok(())
}

/// walk.toml (the best parameters), history.csv, result.json.
fn write_tune_folder(dir: &Path, r: &TuneReport, json: &serde_json::Value) -> anyhow::Result<()> {
    create_dir(dir)?;
    write_text(&dir.join("walk.toml"), walk_config_toml(&r.params, None)?)?;
    let mut h = String::from("generation,evaluations,best_cost\n");
    for g in &r.history {
        h.push_str(&format!(
            "{},{},{}\n",
            g.generation, g.evaluations, g.best_cost
        ));
    }
    write_text(&dir.join("history.csv"), h)?;
    write_json(&dir.join("result.json"), json)
}

/// `strider demo`'s biped part: the walks of [`strider_walk::demo_walks`], each with its
/// folder under `out`.
pub fn demo_walks(out: &Path) -> anyhow::Result<()> {
    let mut reports = Vec::new();
    for (name, spec) in strider_walk::demo_walks() {
        let dir = out.join(name);
        let mut rec = Recorder::new();
        let mut view = BipedRecorder::for_config(&spec.model)?;
        let also = |s: &_| {
            rec.add(s);
            view.sample(s);
        };
        let report = maybe_trajectory(Some(&dir), also, |obs| Ok(run_walk(&spec, obs)?))?;
        write_walk_folder(&dir, &spec, &report, &rec, view)?;
        reports.push(report);
    }
    let [r2, r3, r0] = &reports[..] else {
        anyhow::bail!("the demo has three walks");
    };
    let fell = |r: &WalkReport| {
        r.result
            .fell
            .as_ref()
            .map_or(String::new(), |f| format!(" (fell: {})", f.reason))
    };
    let g = r2.result.summary(4);
    println!(
        "8-DOF biped, 2D with the aligner: {} steps, step time {:.3} s, length {:.3} m, speed {:.3} m/s",
        r2.result.steps_taken, g.step_time, g.step_length, g.speed
    );
    let g = r3.result.summary(4);
    println!(
        "8-DOF biped, 3D, aligner {}/{}: {} steps{}, step time {:.3} s, hip drop {:.1} mm",
        r3.params.aligner.kp,
        r3.params.aligner.kd,
        r3.result.steps_taken,
        fell(r3),
        g.step_time,
        1e3 * g.hip_drop
    );
    let g = r0.result.summary(4);
    println!(
        "8-DOF biped, 3D, aligner off, step-to-step LQR: {} steps{}, step time {:.3} s, speed {:.3} m/s, final heading {:.3} rad (torso yaw), heading of travel {}",
        r0.result.steps_taken,
        fell(r0),
        g.step_time,
        g.speed,
        r0.result.final_heading(),
        travel(&r0.result)
    );
    println!(
        "wrote {0}/biped_2d/, {0}/biped_3d/ and {0}/biped_3d_lqr/ (viewer.html, walk.gif, trajectory, steps, figures)",
        out.display()
    );
    Ok(())
}
