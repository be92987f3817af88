//! `strider biped walk | gait | tune`: the walking controllers of thesis §2.5–2.6 and beyond.

use std::collections::VecDeque;
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use strider_biped::sim::Sample;
use strider_biped::{AlignerParams, Biped, JOINT_NAMES};
use strider_gait::gait::{find_gait, guess_from_walk, GaitOptions, GaitState, SectionEvent};
use strider_gait::step_lqr::{GaitFamily, LqrPolicy};
use strider_gait::walk::Push;
use strider_gait::{
    walk_with, AlignerRamp, Disturbances, Placement, SpeedControl, StepPolicy, WalkMode,
    WalkOptions, WalkParams, WalkResult,
};
use strider_plot::{line_chart, Chart, Series, Style};

use crate::biped::ConfigArg;
use crate::output::{print_json, write_json, UsageError};

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ModeArg {
    #[value(name = "2d")]
    TwoD,
    #[value(name = "3d")]
    ThreeD,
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

/// Where a walk under `--controller lqr` starts.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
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
    method: crate::biped::MethodArg,
    /// 2D (aligner holds the torso, splays held) or 3D.
    #[arg(long, value_enum, default_value = "2d")]
    mode: ModeArg,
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
    #[arg(long, default_value_t = 0.0)]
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
    #[arg(long, default_value_t = 2e-3)]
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
    method: crate::biped::MethodArg,
    /// 2D: the thesis controller's periodic gait. 3D: the gait family by continuation in
    /// the aligner's gains with a step-to-step LQR at each (for --controller lqr).
    #[arg(long, value_enum, default_value = "2d")]
    mode: ModeArg,
    /// Controller parameters (TOML of `WalkParams`).
    #[arg(long, value_name = "FILE")]
    walk_config: Option<PathBuf>,
    /// Relative tolerance of the step-map integrations (default 1e-9 in 2D, 1e-8 in 3D).
    #[arg(long)]
    rtol: Option<f64>,
    /// 3D: the aligner stiffnesses of the continuation, in order (N m/rad; kd = 0.13 kp).
    /// The first must walk stably with fixed splays.
    #[arg(long, value_name = "KP,KP,...", default_value = "100,50,25,12,6,3,1,0")]
    levels: String,
    /// 3D: where the step map's section (and the LQR's decision) lies.
    #[arg(long, value_enum, default_value = "touchdown")]
    at: SectionArg,
    /// 3D: central-difference step of the Jacobians (map coordinates, rad for the splays).
    #[arg(long, default_value_t = 1e-4)]
    eps: f64,
    /// 3D: decisions per step of the controller: 1 = once at the section; N > 1 = the
    /// periodic LQR at the touchdown and N - 1 equally spaced times after it (needs the
    /// touchdown section).
    #[arg(long, default_value_t = 9)]
    pieces: usize,
    /// 3D: folder for family.json (usable with `walk --controller lqr --family`),
    /// levels.csv and summary.json.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn pair(name: &str, s: &str) -> anyhow::Result<(f64, f64)> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| UsageError(format!("{name} = {s:?}: {e}; accepted: two numbers A,B")))?;
    match v.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() => Ok((*a, *b)),
        _ => Err(UsageError(format!("{name} = {s:?}; accepted: two finite numbers A,B")).into()),
    }
}

/// The controller's tuned symmetry-rule gains (from `search3d`; see docs/biped.md).
pub const SYMMETRY_GAIN: f64 = 1.0;
/// Position gain of the tuned symmetry rule.
pub const SYMMETRY_POSITION_GAIN: f64 = 0.0;

/// The `[step_lqr]` table of a walk.toml written by `walk --controller lqr --out`: which
/// family the walk used and where it started, so the folder replays the same walk.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepLqrTable {
    /// "default" (the embedded family) or the family file's path.
    pub family: String,
    /// Where the walk started.
    pub start: StartArg,
}

/// Steps walked from the push start before the several-decision LQR takes over.
const ENGAGE_AFTER: usize = 3;

/// The name of the embedded family in a [`StepLqrTable`].
const DEFAULT_FAMILY: &str = "default";

fn load_params(mode: ModeArg, file: &Option<PathBuf>) -> anyhow::Result<WalkParams> {
    Ok(load_walk_config(mode, file)?.0)
}

/// The walk parameters of `file` over the mode's defaults, and its `[step_lqr]` table.
fn load_walk_config(
    mode: ModeArg,
    file: &Option<PathBuf>,
) -> anyhow::Result<(WalkParams, Option<StepLqrTable>)> {
    let base = match mode {
        ModeArg::TwoD => WalkParams::two_d(),
        ModeArg::ThreeD => WalkParams::three_d(),
    };
    let Some(path) = file else {
        return Ok((base, None));
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    // Missing fields take the mode's defaults: merge the file over the defaults' TOML.
    let mut table: toml::Table = toml::from_str(&toml::to_string(&base)?)?;
    let mut user: toml::Table =
        toml::from_str(&text).map_err(|e| UsageError(format!("{}: {e}", path.display())))?;
    let lqr = match user.remove("step_lqr") {
        None => None,
        Some(v) => Some(
            v.try_into::<StepLqrTable>()
                .map_err(|e| UsageError(format!("{}: [step_lqr]: {e}", path.display())))?,
        ),
    };
    for (k, v) in user {
        table.insert(k, v);
    }
    let p: WalkParams = toml::Value::Table(table)
        .try_into()
        .map_err(|e| UsageError(format!("{}: {e}", path.display())))?;
    p.validate()?;
    Ok((p, lqr))
}

/// A walk under the step-to-step LQR: the controller, where it starts and what to record.
pub struct LqrWalk {
    /// The gain-scheduled controller.
    pub policy: LqrPolicy,
    /// The start state (`None`: the push start).
    pub start: Option<(GaitState, SectionEvent)>,
    /// Which family, for walk.toml's `[step_lqr]` and the summary.
    pub table: StepLqrTable,
}

/// The last few seconds of samples (for the stride figures) and a decimated torso path.
struct Recorder {
    recent: VecDeque<Sample>,
    keep: f64,
    path: Vec<(f64, f64)>,
    last_path_t: f64,
    power: Vec<(f64, f64)>,
}

impl Recorder {
    fn add(&mut self, s: &Sample) {
        self.recent.push_back(s.clone());
        while self.recent.front().is_some_and(|f| s.t - f.t > self.keep) {
            self.recent.pop_front();
        }
        if s.t - self.last_path_t >= 0.02 {
            self.path.push((s.q[0], s.q[1]));
            let p: f64 = (0..8)
                .map(|j| (s.actuator_torques[j] * s.v[6 + j]).abs())
                .sum();
            self.power.push((s.t, p));
            self.last_path_t = s.t;
        }
    }
}

fn figures(dir: &Path, rec: &Recorder, result: &WalkResult) -> anyhow::Result<()> {
    // Joint angles over the last stride (two steps).
    let n = result.steps.len();
    let t_end = rec.recent.back().map_or(0.0, |s| s.t);
    let t_stride = if n >= 2 {
        result.steps[n - 2].t_start
    } else {
        rec.recent.front().map_or(0.0, |s| s.t)
    };
    let stride: Vec<&Sample> = rec.recent.iter().filter(|s| s.t >= t_stride).collect();
    let series: Vec<Series> = [0usize, 2, 3, 4, 6, 7]
        .iter()
        .map(|&j| {
            Series::new(
                JOINT_NAMES[j],
                stride
                    .iter()
                    .map(|s| (s.t - t_stride, s.q[7 + j]))
                    .collect(),
                if j < 4 { Style::Line } else { Style::Dashed },
            )
        })
        .collect();
    line_chart(
        &dir.join("joint_angles"),
        &Chart::new(
            "Joint angles over the last stride",
            "time in stride (s)",
            "angle (rad)",
        ),
        &series,
    )?;
    // Torso path from above with the footprints.
    let mut feet = [Vec::new(), Vec::new()];
    for td in &result.touchdowns {
        feet[td.stance.index()].push((td.ankle[0], td.ankle[1]));
    }
    let mut chart = Chart::new("Torso path from above, with footprints", "x (m)", "y (m)");
    chart.equal_aspect = true;
    chart.size = (1200, 500);
    line_chart(
        &dir.join("path_from_above"),
        &chart,
        &[
            Series::new("torso", rec.path.clone(), Style::Line),
            Series::new("left foot", feet[0].clone(), Style::Markers),
            Series::new("right foot", feet[1].clone(), Style::Markers),
        ],
    )?;
    // Contact forces over the recent window.
    let window: Vec<&Sample> = rec.recent.iter().filter(|s| s.t >= t_end - 3.0).collect();
    line_chart(
        &dir.join("contact_forces"),
        &Chart::new("Normal forces", "time (s)", "normal force (N)"),
        &[
            Series::new(
                "left",
                window
                    .iter()
                    .map(|s| (s.t, s.feet[0].force.normal))
                    .collect(),
                Style::Line,
            ),
            Series::new(
                "right",
                window
                    .iter()
                    .map(|s| (s.t, s.feet[1].force.normal))
                    .collect(),
                Style::Line,
            ),
        ],
    )?;
    line_chart(
        &dir.join("power"),
        &Chart::new(
            "Actuator power sum |tau omega| (20 ms samples)",
            "time (s)",
            "power (W)",
        ),
        &[Series::new("power", rec.power.clone(), Style::Line)],
    )?;
    Ok(())
}

fn write_steps(path: &Path, r: &WalkResult) -> anyhow::Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = BufWriter::new(f);
    writeln!(w, "step,stance,t_start,step_time,step_length,speed,clearance,mean_power,positive_power,peak_power,specific_resistance,floor_dissipation,penetration,hip_drop,torso_y,torso_vy,v_ref,aligner_kp")?;
    for s in &r.steps {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.step,
            s.stance
                .map_or("", |x| if x.index() == 0 { "left" } else { "right" }),
            s.t_start,
            s.step_time,
            s.step_length,
            s.speed,
            s.clearance,
            s.mean_power,
            s.positive_power,
            s.peak_power,
            s.specific_resistance,
            s.floor_dissipation,
            s.penetration,
            s.hip_drop,
            s.torso_y,
            s.torso_vy,
            s.v_ref.map_or(String::new(), |v| v.to_string()),
            s.aligner_kp
        )?;
    }
    w.flush()?;
    Ok(())
}

fn write_decisions(path: &Path, p: &LqrPolicy) -> anyhow::Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = BufWriter::new(f);
    writeln!(w, "t,section,swing_splay,stance_splay")?;
    for (t, k, u) in p.decisions() {
        writeln!(w, "{t},{k},{},{}", u[0], u[1])?;
    }
    w.flush()?;
    Ok(())
}

/// Runs a walk, streaming to `out` (trajectory, steps, summary, configs, figures) if given;
/// with `lqr`, under the step-to-step LQR from its start (and decisions.csv in `out`).
pub fn run_walk(
    biped: &Biped,
    params: &WalkParams,
    options: &WalkOptions,
    out: Option<&Path>,
    mut lqr: Option<&mut LqrWalk>,
) -> anyhow::Result<(WalkResult, serde_json::Value)> {
    let mut rec = Recorder {
        recent: VecDeque::new(),
        keep: 4.0,
        path: Vec::new(),
        last_path_t: f64::NEG_INFINITY,
        power: Vec::new(),
    };
    let bar = crate::control::spinner("walking");
    let start = lqr
        .as_deref()
        .and_then(|l| l.start.as_ref().map(|(s, at)| (s, *at)));
    let mut policy = lqr.as_deref().map(|l| l.policy.clone());
    let mut run = |obs: &mut dyn FnMut(&Sample) -> ControlFlow<()>| {
        walk_with(
            biped,
            params,
            options,
            start,
            policy.as_mut().map(|p| p as &mut dyn StepPolicy),
            obs,
        )
    };
    let result = if let Some(dir) = out {
        crate::biped::with_trajectory(dir, |s| rec.add(s), |obs| Ok(run(obs)?))?
    } else {
        run(&mut |s| {
            rec.add(s);
            ControlFlow::Continue(())
        })?
    };
    bar.finish_and_clear();
    if let (Some(l), Some(p)) = (lqr.as_deref_mut(), policy) {
        l.policy = p;
    }
    let g = result.summary(result.steps.len().min(4));
    let mut summary = serde_json::json!({
        "mode": if params.mode == WalkMode::TwoD { "2d" } else { "3d" },
        "steps_taken": result.steps_taken,
        "fell": result.fell,
        "duration": result.duration,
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
        "integrator": result.stats,
    });
    if let Some(l) = lqr.as_deref() {
        let (_, _, yaw) = strider_biped::torso_orientation(&result.final_state).euler_angles();
        summary["controller"] = "lqr".into();
        summary["family"] = l.table.family.clone().into();
        summary["start"] = serde_json::to_value(l.table.start)?;
        summary["final_heading"] = yaw.into();
        summary["decisions"] = l.policy.decisions().len().into();
    }
    if let Some(dir) = out {
        write_steps(&dir.join("steps.csv"), &result)?;
        write_json(&dir.join("summary.json"), &summary)?;
        std::fs::write(dir.join("config.toml"), biped.config.to_toml())?;
        let mut walk_toml = toml::to_string_pretty(params)?;
        if let Some(l) = lqr.as_deref() {
            let mut t = toml::Table::new();
            t.insert("step_lqr".into(), toml::Value::try_from(&l.table)?);
            walk_toml.push('\n');
            walk_toml.push_str(&toml::to_string_pretty(&t)?);
            write_decisions(&dir.join("decisions.csv"), &l.policy)?;
        }
        std::fs::write(dir.join("walk.toml"), walk_toml)?;
        if !result.steps.is_empty() {
            figures(dir, &rec, &result)?;
        }
    }
    Ok((result, summary))
}

pub fn walk_cmd(a: &WalkArgs) -> anyhow::Result<()> {
    let mut biped: Biped = a.config.load()?;
    a.method.apply(&mut biped);
    let (mut params, table) = load_walk_config(a.mode, &a.walk_config)?;
    let lqr_on = a.controller == ControllerArg::Lqr;
    if !lqr_on && (a.family.is_some() || a.start.is_some()) {
        return Err(UsageError("--family and --start are for --controller lqr".into()).into());
    }
    if !lqr_on && table.is_some() {
        return Err(UsageError(
            "--walk-config has a [step_lqr] table (a walk under the step LQR): add --controller lqr"
                .into(),
        )
        .into());
    }
    let own_aligner = params.aligner;
    if let Some(s) = &a.aligner {
        let (kp, kd) = pair("--aligner", s)?;
        params.aligner = AlignerParams { kp, kd };
    }
    let mut options = WalkOptions {
        steps: a.steps,
        sample_dt: a.sample_dt,
        ..Default::default()
    };
    if let Some(n) = a.aligner_ramp {
        let start = match &a.aligner_start {
            Some(s) => {
                let (kp, kd) = pair("--aligner-start", s)?;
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
            kp: params.aligner.kp,
            kd: params.aligner.kd,
        });
        params.aligner = start;
    }
    if let Some(v) = a.v_ref {
        let s = params.speed.get_or_insert(SpeedControl::tuned(v));
        s.v_ref = v;
    }
    if let Some(s) = &a.v_ramp {
        let (v0, v1) = pair("--v-ramp", s)?;
        params.speed.get_or_insert(SpeedControl::tuned(v0));
        options.v_ramp = Some((v0, v1));
    }
    options.placement = match a.controller {
        ControllerArg::None => Placement::Fixed,
        ControllerArg::Predictor => Placement::Predictor { y_desired: 0.0 },
        ControllerArg::Symmetry => Placement::SymmetryContinuous {
            gain: SYMMETRY_GAIN,
            position_gain: SYMMETRY_POSITION_GAIN,
            y_line: 0.0,
        },
        ControllerArg::Capture => Placement::CapturePoint { offset: 0.05 },
        ControllerArg::Xcom => Placement::Xcom {
            offset: 0.01,
            gain: 1.0,
            step_time: 0.8,
            max_horizon: 0.4,
        },
        // The LQR sets both splays itself at every decision.
        ControllerArg::Lqr => Placement::Fixed,
    };
    if a.controller != ControllerArg::None && params.mode == WalkMode::TwoD {
        return Err(
            UsageError("--controller places the feet sideways: it needs --mode 3d".into()).into(),
        );
    }
    if !(a.noise.is_finite() && a.noise >= 0.0) {
        return Err(UsageError(format!(
            "--noise = {}; accepted: finite and >= 0 m/s",
            a.noise
        ))
        .into());
    }
    options.disturbances = Disturbances {
        noise: a.noise,
        seed: a.seed,
        push: None,
    };
    if let Some(s) = &a.push {
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| UsageError(format!("--push = {s:?}: {e}")))?;
        let [step, phase, dvy] = v.as_slice() else {
            return Err(UsageError(format!("--push = {s:?}; accepted: STEP,PHASE,DVY")).into());
        };
        if !(*step >= 0.0 && (0.0..=1.5).contains(phase) && dvy.is_finite()) {
            return Err(UsageError(format!(
                "--push = {s:?}; accepted: STEP >= 0, 0 <= PHASE <= 1.5, finite DVY"
            ))
            .into());
        }
        options.disturbances.push = Some(Push {
            step: *step as usize,
            phase: *phase,
            delta_v: [0.0, *dvy, 0.0],
        });
    }
    let mut lqr = if lqr_on {
        Some(lqr_walk(a, &biped, &params, &options, table)?)
    } else {
        None
    };
    if let Some(s) = &a.step_down {
        let (x, dz) = pair("--step-down", s)?;
        biped.config.floor_shape = strider_contact::FloorShape::Step {
            x,
            before: 0.0,
            after: dz,
        };
    }
    let (result, summary) = run_walk(&biped, &params, &options, a.out.as_deref(), lqr.as_mut())?;
    let g = result.summary(result.steps.len().min(4));
    if a.json {
        return print_json(&summary);
    }
    println!(
        "{} walk{}: {} steps{}",
        if params.mode == WalkMode::TwoD {
            "2D"
        } else {
            "3D"
        },
        lqr.as_ref().map_or(String::new(), |l| format!(
            " under the step LQR (family {}, from the {}; final heading {:.3} rad)",
            l.table.family,
            match l.table.start {
                StartArg::Push => "push start".to_string(),
                StartArg::Gait => format!(
                    "periodic gait at aligner {}/{}",
                    params.aligner.kp, params.aligner.kd
                ),
            },
            summary["final_heading"].as_f64().unwrap_or(f64::NAN)
        )),
        result.steps_taken,
        result.fell.as_ref().map_or(String::new(), |f| format!(
            ", fell at {:.3} s: {}",
            f.t, f.reason
        ))
    );
    println!(
        "  averaged over {} steps (first {} skipped):",
        g.steps,
        result.steps.len().min(4)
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
    if let Some(dir) = &a.out {
        println!(
            "  wrote {}/{{trajectory.csv, steps.csv, summary.json, config.toml, walk.toml{}, figures}}",
            dir.display(),
            if lqr.is_some() { ", decisions.csv" } else { "" }
        );
    }
    Ok(())
}

/// Loads the family of `walk --controller lqr` (flag, then walk.toml's `[step_lqr]`, then
/// the embedded one), checks it against the model and parameters in use, and picks the
/// start.
fn lqr_walk(
    a: &WalkArgs,
    biped: &Biped,
    params: &WalkParams,
    options: &WalkOptions,
    table: Option<StepLqrTable>,
) -> anyhow::Result<LqrWalk> {
    if params.mode != WalkMode::ThreeD {
        return Err(UsageError("--controller lqr walks in 3D: it needs --mode 3d".into()).into());
    }
    let source = match (&a.family, &table) {
        (Some(p), _) => std::fs::canonicalize(p)
            .with_context(|| format!("--family {}", p.display()))?
            .to_string_lossy()
            .into_owned(),
        (None, Some(t)) => t.family.clone(),
        (None, None) => DEFAULT_FAMILY.to_string(),
    };
    let family = load_family(&source)?;
    family
        .check(&biped.config, params)
        .map_err(|e| UsageError(format!("{e} (family {source})")))?;
    let matching = family.gait_at(params.aligner);
    let start = match a.start.or(table.map(|t| t.start)) {
        Some(s) => s,
        None if options.aligner_ramp.is_none() && matching.is_some() => StartArg::Gait,
        None => StartArg::Push,
    };
    let start_state = match start {
        StartArg::Push => None,
        StartArg::Gait => {
            let g = matching.ok_or_else(|| {
                let levels: Vec<String> = family
                    .gaits
                    .iter()
                    .map(|g| format!("{},{}", g.aligner.kp, g.aligner.kd))
                    .collect();
                UsageError(format!(
                    "--start gait: family {source} has no gait at aligner {},{} (the walk's {}); accepted: {}",
                    params.aligner.kp,
                    params.aligner.kd,
                    if options.aligner_ramp.is_some() { "--aligner-start" } else { "--aligner" },
                    levels.join(" | ")
                ))
            })?;
            Some((g.state.clone(), g.at))
        }
    };
    Ok(LqrWalk {
        // From the push start the gait first settles under the aligner (see
        // `OrbitPolicy::engage_after`).
        policy: family.policy(if start_state.is_none() {
            ENGAGE_AFTER
        } else {
            0
        })?,
        start: start_state,
        table: StepLqrTable {
            family: source,
            start,
        },
    })
}

/// The embedded family ("default") or the one in a file.
fn load_family(source: &str) -> anyhow::Result<GaitFamily> {
    if source == DEFAULT_FAMILY {
        return Ok(GaitFamily::default_3d()?);
    }
    let text =
        std::fs::read_to_string(source).with_context(|| format!("reading family {source}"))?;
    GaitFamily::from_json(&text).map_err(|e| UsageError(format!("{source}: {e}")).into())
}

pub fn gait_cmd(a: &GaitArgs) -> anyhow::Result<()> {
    if a.mode == ModeArg::ThreeD {
        return gait_family_cmd(a);
    }
    if a.out.is_some() || a.at != SectionArg::Touchdown {
        return Err(UsageError("--out and --at are for --mode 3d (the gait family)".into()).into());
    }
    let rtol = a.rtol.unwrap_or(1e-9);
    if !(rtol > 0.0 && rtol < 1e-3) {
        return Err(UsageError(format!("--rtol = {rtol}; accepted: 0 < rtol < 1e-3")).into());
    }
    let mut biped = a.config.load()?;
    a.method.apply(&mut biped);
    biped.config.integrator.rtol = rtol;
    biped.config.integrator.atol = rtol * 1e-2;
    let params = load_params(a.mode, &a.walk_config)?;
    let bar = crate::control::spinner("finding the periodic gait");
    let guess = guess_from_walk(&biped, &params, 20)?;
    let g = find_gait(&biped, &params, &guess, &GaitOptions::default())?;
    bar.finish_and_clear();
    let out = serde_json::json!({
        "residual": g.residual,
        "iterations": g.iterations,
        "step_time": g.step_time,
        "multipliers": g.multipliers,
        "state": g.state.y,
    });
    if a.json {
        return print_json(&out);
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

/// `strider biped gait --mode 3d`: the gait family and its LQR at each aligner level.
fn gait_family_cmd(a: &GaitArgs) -> anyhow::Result<()> {
    let rtol = a.rtol.unwrap_or(GaitFamily::DEFAULT_RTOL);
    if !(1..=12).contains(&a.pieces) || (a.pieces > 1 && matches!(a.at, SectionArg::Pass)) {
        return Err(UsageError(format!(
            "--pieces = {}; accepted: 1 ..= 12, and 1 with --at pass",
            a.pieces
        ))
        .into());
    }
    if !(rtol > 0.0 && rtol < 1e-3) {
        return Err(UsageError(format!("--rtol = {rtol}; accepted: 0 < rtol < 1e-3")).into());
    }
    if !(a.eps.is_finite() && a.eps > 0.0 && a.eps < 0.1) {
        return Err(UsageError(format!("--eps = {}; accepted: 0 < eps < 0.1", a.eps)).into());
    }
    let kps: Vec<f64> = a
        .levels
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| {
            UsageError(format!(
                "--levels = {:?}: {e}; accepted: aligner stiffnesses KP,KP,... (N m/rad)",
                a.levels
            ))
        })?;
    if kps.is_empty() || kps.iter().any(|k| !(k.is_finite() && *k >= 0.0)) {
        return Err(UsageError(format!(
            "--levels = {:?}; accepted: one or more finite stiffnesses >= 0 N m/rad",
            a.levels
        ))
        .into());
    }
    let levels: Vec<AlignerParams> = kps
        .iter()
        .map(|&kp| strider_gait::step_lqr::level(kp))
        .collect();
    let mut biped = a.config.load()?;
    a.method.apply(&mut biped);
    let params = load_params(ModeArg::ThreeD, &a.walk_config)?;
    let mut opts = GaitFamily::default_options();
    opts.gait.eps = a.eps;
    opts.gait.at = match a.at {
        SectionArg::Touchdown => SectionEvent::Touchdown,
        SectionArg::Pass => SectionEvent::Pass,
    };
    let pb = crate::control::bar(levels.len(), "gait family");
    pb.set_message(format!("kp {}", levels[0].kp));
    let t0 = std::time::Instant::now();
    let mut seconds = Vec::new();
    let family = GaitFamily::compute(&biped.config, &params, &levels, rtol, &opts, |_| {
        seconds.push(t0.elapsed().as_secs_f64());
        pb.inc(1);
        if let Some(next) = levels.get(seconds.len()) {
            pb.set_message(format!("kp {}", next.kp));
        }
    });
    pb.finish_and_clear();
    let mut family = family?;
    if a.pieces > 1 {
        let pb = crate::control::bar(levels.len(), "orbits");
        family.add_orbits(
            a.pieces,
            &strider_gait::step_lqr::LqrWeights::orbit_tuned(),
            strider_gait::step_lqr::ORBIT_SPLAY_RANGE,
            |_| pb.inc(1),
        )?;
        pb.finish_and_clear();
    }
    let rows: Vec<serde_json::Value> = family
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
                "orbit_closed_loop_radius": family.orbits.get(i).map(|o| o.closed_loop_radius()),
                "splay": g.state.splay,
            })
        })
        .collect();
    let summary = serde_json::json!({
        "mode": "3d",
        "at": family.at,
        "rtol": family.rtol,
        "eps": family.eps,
        "tol": family.tol,
        "pieces": family.pieces,
        "levels": rows,
    });
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join("family.json");
        let mut text = serde_json::to_string(&family)?;
        text.push('\n');
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        let mut csv = String::from(
            "kp,kd,step_time,residual,open_loop_radius,closed_loop_radius,swing_splay,stance_splay\n",
        );
        for g in &family.gaits {
            csv.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                g.aligner.kp,
                g.aligner.kd,
                g.step_time,
                g.residual,
                g.open_loop_radius(),
                g.closed_loop_radius(),
                g.state.splay[0],
                g.state.splay[1]
            ));
        }
        std::fs::write(dir.join("levels.csv"), csv)?;
        write_json(&dir.join("summary.json"), &summary)?;
    }
    if a.json {
        return print_json(&summary);
    }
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
    for (i, (g, t)) in family.gaits.iter().zip(&seconds).enumerate() {
        let orbit = family.orbits.get(i).map_or("-".to_string(), |o| {
            format!("{:.3}", o.closed_loop_radius())
        });
        println!(
            "{:>7.2} {:>7.2} {:>9.4} {:>9.1e} {:>11.3} {:>11.3} {:>11} {:>8.0}",
            g.aligner.kp,
            g.aligner.kd,
            g.step_time,
            g.residual,
            g.open_loop_radius(),
            g.closed_loop_radius(),
            orbit,
            t
        );
    }
    if family.pieces > 1 {
        println!(
            "(closed |m|: one decision a step; orbit |m|: {} decisions a step, the walk's controller)",
            family.pieces
        );
    }
    match &a.out {
        Some(dir) => println!(
            "wrote {}/{{family.json, levels.csv, summary.json}}; walk with it: strider biped walk --mode 3d --controller lqr --family {}/family.json --aligner 0,0",
            dir.display(),
            dir.display()
        ),
        None => println!("(not stored: add --out DIR to write family.json)"),
    }
    Ok(())
}

/// `strider demo`'s biped part: a short 2D walk, a short 3D walk with the aligner at the
/// thesis' 3D setting and one with the aligner off under the step LQR (embedded family),
/// each with its files and figures under `out`.
pub fn demo_walks(out: &Path) -> anyhow::Result<()> {
    let biped = Biped::new(strider_biped::BipedConfig::default())?;
    let p2 = WalkParams::two_d();
    let o = WalkOptions {
        steps: 12,
        sample_dt: 2e-3,
        ..Default::default()
    };
    let (r2, _) = run_walk(&biped, &p2, &o, Some(&out.join("biped_2d")), None)?;
    let g = r2.summary(4);
    println!(
        "8-DOF biped, 2D with the aligner: {} steps, step time {:.3} s, length {:.3} m, speed {:.3} m/s",
        r2.steps_taken, g.step_time, g.step_length, g.speed
    );
    let p3 = WalkParams::three_d();
    let (r3, _) = run_walk(&biped, &p3, &o, Some(&out.join("biped_3d")), None)?;
    let g = r3.summary(4);
    println!(
        "8-DOF biped, 3D, aligner {}/{}: {} steps{}, step time {:.3} s, hip drop {:.1} mm",
        p3.aligner.kp,
        p3.aligner.kd,
        r3.steps_taken,
        r3.fell
            .as_ref()
            .map_or(String::new(), |f| format!(" (fell: {})", f.reason)),
        g.step_time,
        1e3 * g.hip_drop
    );
    // 3D with the aligner off under the step LQR, from the family's aligner-off gait.
    let family = GaitFamily::default_3d()?;
    let mut p0 = p3;
    p0.aligner = AlignerParams::OFF;
    family.check(&biped.config, &p0)?;
    let off = family
        .gait_at(AlignerParams::OFF)
        .context("the embedded gait family has no aligner-off gait")?;
    let mut lqr = LqrWalk {
        policy: family.policy(0)?,
        start: Some((off.state.clone(), off.at)),
        table: StepLqrTable {
            family: DEFAULT_FAMILY.into(),
            start: StartArg::Gait,
        },
    };
    let (r0, s0) = run_walk(
        &biped,
        &p0,
        &o,
        Some(&out.join("biped_3d_lqr")),
        Some(&mut lqr),
    )?;
    let g = r0.summary(4);
    println!(
        "8-DOF biped, 3D, aligner off, step-to-step LQR: {} steps{}, step time {:.3} s, speed {:.3} m/s, final heading {:.3} rad",
        r0.steps_taken,
        r0.fell
            .as_ref()
            .map_or(String::new(), |f| format!(" (fell: {})", f.reason)),
        g.step_time,
        g.speed,
        s0["final_heading"].as_f64().unwrap_or(f64::NAN)
    );
    println!(
        "wrote {0}/biped_2d/, {0}/biped_3d/ and {0}/biped_3d_lqr/ (trajectory, steps, figures)",
        out.display()
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct TuneArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Which gait's unstated parameters to search (2D: ankle gains, stance ankle, speed
    /// controller, touchdown detection, start-up).
    #[arg(long, value_enum, default_value = "2d")]
    mode: ModeArg,
    /// CMA-ES generations.
    #[arg(long, default_value_t = 10)]
    generations: usize,
    /// Candidates per generation.
    #[arg(long, default_value_t = 20)]
    population: usize,
    /// Seeded noisy walks per candidate.
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Steps per walk.
    #[arg(long, default_value_t = 12)]
    steps: usize,
    /// Torso velocity kick at every touchdown, standard deviation (m/s).
    #[arg(long, default_value_t = 0.01)]
    noise: f64,
    /// Seed of the search (and base of the walks' seeds).
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Folder for walk.toml (the best parameters, usable with --walk-config) and history.csv.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn tune_cmd(a: &TuneArgs) -> anyhow::Result<()> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use strider_gait::search::{search, SearchOptions};
    use strider_gait::tuning::{apply, cost_2d, knobs_2d, try_walk};
    if a.mode != ModeArg::TwoD {
        return Err(UsageError(
            "tune searches the 2D gait's unstated parameters; use --mode 2d".into(),
        )
        .into());
    }
    if a.seeds == 0 || a.steps < 2 || !(a.noise.is_finite() && a.noise >= 0.0) {
        return Err(UsageError(format!(
            "--seeds {} --steps {} --noise {}; accepted: seeds >= 1, steps >= 2, noise >= 0",
            a.seeds, a.steps, a.noise
        ))
        .into());
    }
    let biped = a.config.load()?;
    let base = WalkParams::two_d();
    let options = WalkOptions {
        steps: a.steps,
        sample_dt: f64::INFINITY,
        ..Default::default()
    };
    let knobs = knobs_2d();
    let total = a.generations * a.population * a.seeds as usize;
    let pb = crate::control::bar(total, "walks");
    let done = AtomicUsize::new(0);
    let opts = SearchOptions {
        population: a.population,
        generations: a.generations,
        sigma: 0.25,
        seed: a.seed,
    };
    let result = search(
        &knobs,
        &opts,
        |x| {
            let (p, o) = apply(&knobs, x, &base, &options);
            let mut c = 0.0;
            for k in 0..a.seeds {
                let o = WalkOptions {
                    disturbances: Disturbances {
                        noise: a.noise,
                        seed: a.seed * 1000 + k,
                        push: None,
                    },
                    ..o
                };
                c += try_walk(&biped, &p, &o).map_or(0.0, |r| cost_2d(&r, a.steps));
                pb.set_position(done.fetch_add(1, Ordering::Relaxed) as u64 + 1);
            }
            c / a.seeds as f64
        },
        |_| {},
    )?;
    pb.finish_and_clear();
    let (best, best_options) = apply(&knobs, &result.best, &base, &options);
    let out = serde_json::json!({
        "best_cost": result.best_cost,
        "knobs": result.knobs.iter().zip(&result.best).map(|(k, v)| (k.name.clone(), *v)).collect::<std::collections::BTreeMap<_, _>>(),
        "v0": best_options.v0,
        "start_angle": best_options.start_angle,
        "walks": total,
    });
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        std::fs::write(dir.join("walk.toml"), toml::to_string_pretty(&best)?)?;
        let mut h = String::from("generation,evaluations,best_cost\n");
        for g in &result.history {
            h.push_str(&format!(
                "{},{},{}\n",
                g.generation, g.evaluations, g.best_cost
            ));
        }
        std::fs::write(dir.join("history.csv"), h)?;
        write_json(&dir.join("result.json"), &out)?;
    }
    if a.json {
        return print_json(&out);
    }
    println!("best cost {:.4} (minus mean steps survived, plus distance to the thesis gait) after {total} walks", result.best_cost);
    for (k, v) in result.knobs.iter().zip(&result.best) {
        println!("  {:<18} {v:.6}", k.name);
    }
    if let Some(dir) = &a.out {
        println!(
            "wrote {}/{{walk.toml, history.csv, result.json}}",
            dir.display()
        );
    }
    Ok(())
}
