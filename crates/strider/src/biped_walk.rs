//! `strider biped walk | gait | tune`: the walking controllers of thesis §2.5–2.6 and beyond.

use std::collections::VecDeque;
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use strider_biped::sim::Sample;
use strider_biped::{AlignerParams, Biped, JOINT_NAMES};
use strider_gait::gait::{find_gait, guess_from_walk, GaitOptions};
use strider_gait::walk::Push;
use strider_gait::{
    walk, AlignerRamp, Disturbances, Placement, SpeedControl, WalkMode, WalkOptions, WalkParams,
    WalkResult,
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
}

#[derive(Args, Debug)]
pub struct WalkArgs {
    #[command(flatten)]
    config: ConfigArg,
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
    /// Start from the aligner gains of --aligner-start (default 500,50) and weaken them
    /// linearly to --aligner over this many steps.
    #[arg(long, value_name = "STEPS")]
    aligner_ramp: Option<usize>,
    /// Aligner gains at the start of a ramp.
    #[arg(long, value_name = "KP,KD", default_value = "500,50")]
    aligner_start: String,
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

#[derive(Args, Debug)]
pub struct GaitArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Only 2D has a left-right symmetric periodic gait of the thesis controller.
    #[arg(long, value_enum, default_value = "2d")]
    mode: ModeArg,
    /// Controller parameters (TOML of `WalkParams`).
    #[arg(long, value_name = "FILE")]
    walk_config: Option<PathBuf>,
    /// Relative tolerance of the step-map integrations.
    #[arg(long, default_value_t = 1e-9)]
    rtol: f64,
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

fn load_params(mode: ModeArg, file: &Option<PathBuf>) -> anyhow::Result<WalkParams> {
    let base = match mode {
        ModeArg::TwoD => WalkParams::two_d(),
        ModeArg::ThreeD => WalkParams::three_d(),
    };
    let Some(path) = file else { return Ok(base) };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    // Missing fields take the mode's defaults: merge the file over the defaults' TOML.
    let mut table: toml::Table = toml::from_str(&toml::to_string(&base)?)?;
    let user: toml::Table =
        toml::from_str(&text).map_err(|e| UsageError(format!("{}: {e}", path.display())))?;
    for (k, v) in user {
        table.insert(k, v);
    }
    let p: WalkParams = toml::Value::Table(table)
        .try_into()
        .map_err(|e| UsageError(format!("{}: {e}", path.display())))?;
    p.validate()?;
    Ok(p)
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

/// Runs a walk, streaming to `out` (trajectory, steps, summary, configs, figures) if given.
pub fn run_walk(
    biped: &Biped,
    params: &WalkParams,
    options: &WalkOptions,
    out: Option<&Path>,
) -> anyhow::Result<(WalkResult, serde_json::Value)> {
    let mut rec = Recorder {
        recent: VecDeque::new(),
        keep: 4.0,
        path: Vec::new(),
        last_path_t: f64::NEG_INFINITY,
        power: Vec::new(),
    };
    let bar = crate::control::spinner("walking");
    let result = if let Some(dir) = out {
        crate::biped::with_trajectory(
            dir,
            |s| rec.add(s),
            |obs| Ok(walk(biped, params, options, obs)?),
        )?
    } else {
        walk(biped, params, options, |s| {
            rec.add(s);
            ControlFlow::Continue(())
        })?
    };
    bar.finish_and_clear();
    let g = result.summary(result.steps.len().min(4));
    let summary = serde_json::json!({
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
    if let Some(dir) = out {
        write_steps(&dir.join("steps.csv"), &result)?;
        write_json(&dir.join("summary.json"), &summary)?;
        std::fs::write(dir.join("config.toml"), biped.config.to_toml())?;
        std::fs::write(dir.join("walk.toml"), toml::to_string_pretty(params)?)?;
        if !result.steps.is_empty() {
            figures(dir, &rec, &result)?;
        }
    }
    Ok((result, summary))
}

pub fn walk_cmd(a: &WalkArgs) -> anyhow::Result<()> {
    let mut biped: Biped = a.config.load()?;
    let mut params = load_params(a.mode, &a.walk_config)?;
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
        let (kp0, kd0) = pair("--aligner-start", &a.aligner_start)?;
        options.aligner_ramp = Some(AlignerRamp {
            steps: n,
            kp: params.aligner.kp,
            kd: params.aligner.kd,
        });
        params.aligner = AlignerParams { kp: kp0, kd: kd0 };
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
    if let Some(s) = &a.step_down {
        let (x, dz) = pair("--step-down", s)?;
        biped.config.floor_shape = strider_contact::FloorShape::Step {
            x,
            before: 0.0,
            after: dz,
        };
    }
    let (result, summary) = run_walk(&biped, &params, &options, a.out.as_deref())?;
    let g = result.summary(result.steps.len().min(4));
    if a.json {
        return print_json(&summary);
    }
    println!(
        "{} walk: {} steps{}",
        if params.mode == WalkMode::TwoD {
            "2D"
        } else {
            "3D"
        },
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
        println!("  wrote {}/{{trajectory.csv, steps.csv, summary.json, config.toml, walk.toml, figures}}", dir.display());
    }
    Ok(())
}

pub fn gait_cmd(a: &GaitArgs) -> anyhow::Result<()> {
    if a.mode != ModeArg::TwoD {
        return Err(UsageError("the periodic-gait finder needs --mode 2d: the 3D controllers of this version do not walk the thesis gait periodically".into()).into());
    }
    if !(a.rtol > 0.0 && a.rtol < 1e-3) {
        return Err(UsageError(format!("--rtol = {}; accepted: 0 < rtol < 1e-3", a.rtol)).into());
    }
    let mut biped = a.config.load()?;
    biped.config.integrator.rtol = a.rtol;
    biped.config.integrator.atol = a.rtol * 1e-2;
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

/// `strider demo`'s biped part: a short 2D walk and a short 3D walk with the aligner at the
/// thesis' 3D setting, each with its files and figures under `out`.
pub fn demo_walks(out: &Path) -> anyhow::Result<()> {
    let biped = Biped::new(strider_biped::BipedConfig::default())?;
    let p2 = WalkParams::two_d();
    let o = WalkOptions {
        steps: 12,
        sample_dt: 2e-3,
        ..Default::default()
    };
    let (r2, _) = run_walk(&biped, &p2, &o, Some(&out.join("biped_2d")))?;
    let g = r2.summary(4);
    println!(
        "8-DOF biped, 2D with the aligner: {} steps, step time {:.3} s, length {:.3} m, speed {:.3} m/s",
        r2.steps_taken, g.step_time, g.step_length, g.speed
    );
    let p3 = WalkParams::three_d();
    let (r3, _) = run_walk(&biped, &p3, &o, Some(&out.join("biped_3d")))?;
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
    println!(
        "wrote {0}/biped_2d/ and {0}/biped_3d/ (trajectory, steps, figures)",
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
