//! # strider-research
//!
//! The research drivers behind the tables and figures in `docs/` (see `research/README.md`
//! for which binary regenerates which), and the harness they share: positional
//! arguments, the environment overrides of the 3D drivers ([`common3d`]), the gait family
//! in use, and walks that return how far they got. Not a published crate; its binaries
//! only need to build (`cargo clippy --workspace --all-targets` checks them).

pub mod common3d;
pub mod energy_report;

use std::ops::ControlFlow;
use std::str::FromStr;

use strider_biped::{AlignerParams, Biped, SimulationOptions};
use strider_walk::lqr::GaitFamily;
use strider_walk::{
    walk_with, GaitState, Placement, PlacementHook, RunOptions, SectionEvent, StepPolicy,
    TorsoPush, WalkDisturbances, WalkParams, WalkResult,
};

/// The `i`-th command-line argument (1 = the first), parsed, or `default`.
pub fn arg<T: FromStr>(i: usize, default: T) -> T {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The gait family of `FAMILY=family.json` (from `strider biped gait --mode 3d --out DIR`),
/// or the embedded default.
pub fn family() -> GaitFamily {
    match std::env::var("FAMILY") {
        Ok(path) => {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            GaitFamily::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
        }
        Err(_) => GaitFamily::default_3d().expect("the embedded family parses"),
    }
}

/// The aligner of stiffness `kp` with the damping the sweeps scale it by,
/// `kd = 1.3 sqrt(kp)` (the thesis' 100/13 at 100).
pub fn aligner(kp: f64) -> AlignerParams {
    AlignerParams {
        kp,
        kd: 1.3 * kp.sqrt(),
    }
}

/// Simulation options without output samples (the sweeps only count steps).
pub fn no_samples() -> SimulationOptions {
    SimulationOptions::default().with_sample_dt(f64::INFINITY)
}

/// A walk from the push start with a placement rule, without output; `None` if the walk
/// was refused (bad parameters).
pub fn walk_rule(
    biped: &Biped,
    params: &WalkParams,
    options: &RunOptions,
    rule: Placement,
) -> Option<WalkResult> {
    walk_with(
        biped,
        params,
        options,
        None,
        PlacementHook::Rule(rule),
        |_| ControlFlow::Continue(()),
    )
    .ok()
}

/// A walk under a step-to-step policy from `start` (`None`: the push start), without
/// output; `None` if the walk was refused.
pub fn walk_policy(
    biped: &Biped,
    params: &WalkParams,
    options: &RunOptions,
    start: Option<(&GaitState, SectionEvent)>,
    policy: &mut dyn StepPolicy,
) -> Option<WalkResult> {
    walk_with(
        biped,
        params,
        options,
        start,
        PlacementHook::Policy(policy),
        |_| ControlFlow::Continue(()),
    )
    .ok()
}

/// Steps a walk took (0 if it was refused).
pub fn steps_taken(r: &Option<WalkResult>) -> usize {
    r.as_ref().map_or(0, |r| r.steps_taken)
}

/// The run options of the sweeps: `steps` steps without output samples, a step longer than
/// 2 s counting as a fall, the disturbances `disturbances`.
pub fn sweep_options(steps: usize, disturbances: WalkDisturbances) -> RunOptions {
    RunOptions {
        steps,
        simulation: no_samples(),
        max_step_time: 2.0,
        disturbances,
        ..Default::default()
    }
}

/// Seeded per-step noise of `sigma` (m/s) and nothing else.
pub fn noise(sigma: f64, seed: u64) -> WalkDisturbances {
    WalkDisturbances {
        noise: sigma,
        seed,
        push: None,
    }
}

/// One sideways push of `dvy` (m/s) at `phase` of step `step`, and nothing else.
pub fn push(step: usize, phase: f64, dvy: f64) -> WalkDisturbances {
    WalkDisturbances {
        push: Some(TorsoPush::sideways(step, phase, dvy)),
        ..Default::default()
    }
}

/// Steps taken and the fall's reason (`"error"` for a refused walk, empty if it did not
/// fall), for CSV.
pub fn outcome(r: &Option<WalkResult>) -> (usize, String) {
    r.as_ref().map_or((0, "error".to_string()), |r| {
        (
            r.steps_taken,
            r.fell
                .as_ref()
                .map_or(String::new(), |f| f.reason.to_string()),
        )
    })
}

/// Steps to fall vs aligner stiffness (`kd = 1.3 sqrt(kp)`, [`aligner`]) for each named
/// placement rule from the push start: `seeds` runs of at most `steps` steps with per-step
/// noise `sigma` at the 3D parameters with `splay`, in parallel. Prints CSV
/// `controller,aligner_kp,aligner_kd,seed,steps_taken,fell_reason`.
pub fn aligner_sweep(
    controllers: &[(&str, Placement)],
    kps: &[f64],
    seeds: u64,
    steps: usize,
    splay: f64,
    sigma: f64,
) {
    use rayon::prelude::*;
    let biped = Biped::new(strider_biped::BipedConfig::default()).expect("default model");
    let mut cells = Vec::new();
    for &(name, rule) in controllers {
        for &kp in kps {
            for seed in 0..seeds {
                cells.push((name, rule, kp, seed));
            }
        }
    }
    let rows: Vec<String> = cells
        .par_iter()
        .map(|&(name, rule, kp, seed)| {
            let mut p = WalkParams::three_d();
            p.splay = splay;
            p.aligner = aligner(kp);
            // The sweeps of docs/biped.md use the default longest step (3 s).
            let o = RunOptions {
                max_step_time: RunOptions::default().max_step_time,
                ..sweep_options(steps, noise(sigma, seed))
            };
            let (n, why) = outcome(&walk_rule(&biped, &p, &o, rule));
            format!("{name},{kp},{:.3},{seed},{n},{why}", p.aligner.kd)
        })
        .collect();
    println!("controller,aligner_kp,aligner_kd,seed,steps_taken,fell_reason");
    for r in rows {
        println!("{r}");
    }
}

/// A search's progress line per generation on stderr (best cost, evaluations, time since
/// `t0`, the best knob values to `digits` decimals).
pub fn print_generation(
    t0: std::time::Instant,
    digits: i32,
) -> impl FnMut(&strider_search::Generation) {
    let scale = 10f64.powi(digits);
    move |g| {
        eprintln!(
            "gen {:3} best {:+.4} evals {} t {:.0}s {:?}",
            g.generation,
            g.best_cost,
            g.evaluations,
            t0.elapsed().as_secs_f64(),
            g.best
                .iter()
                .map(|v| (v * scale).round() / scale)
                .collect::<Vec<_>>()
        )
    }
}

/// The best knob values as `name = value` lines (TOML-ready).
pub fn print_best(r: &strider_search::SearchResult) {
    for (k, v) in r.knobs.iter().zip(&r.best) {
        println!("{} = {v}", k.name);
    }
}

/// Steps survived by `runs(sigma, seed)` at each noise level over seeds `0..seeds`, in
/// parallel, printed one line per level.
pub fn print_noise_runs(sigmas: &[f64], seeds: u64, runs: impl Fn(f64, u64) -> usize + Sync) {
    use rayon::prelude::*;
    for &sigma in sigmas {
        let res: Vec<usize> = (0..seeds)
            .into_par_iter()
            .map(|seed| runs(sigma, seed))
            .collect();
        println!("noise {sigma}: steps {res:?}");
    }
}

/// Issue 14's two walks: `"walk-3d"` (`strider biped walk --mode 3d --steps N`, aligner
/// 100/13) and `"walk-lqr-off"` (`--controller lqr --aligner 0,0`), `steps` steps
/// integrated as `simulation` says (its `sample_dt` replaced by the walk's default).
pub fn issue14_walk(
    name: &str,
    steps: usize,
    simulation: SimulationOptions,
) -> anyhow::Result<strider_walk::WalkSpec> {
    use strider_walk::{ControllerName, WalkMode, WalkSpec};
    let mut spec = WalkSpec::new(WalkMode::ThreeD);
    match name {
        "walk-3d" => {}
        "walk-lqr-off" => {
            spec.params.aligner = AlignerParams::OFF;
            spec.placement = ControllerName::Lqr.placement();
        }
        _ => anyhow::bail!("unknown walk {name}; accepted: walk-3d, walk-lqr-off"),
    }
    spec.run.steps = steps;
    spec.run.simulation = SimulationOptions {
        sample_dt: spec.run.simulation.sample_dt,
        ..simulation
    };
    Ok(spec)
}

/// The step-survival search of the predictor studies: CMA-ES (population 8, sigma 0.3,
/// seed 5) over `knobs` for `generations`, minimising `cost` (minus the mean steps walked);
/// prints each generation on stderr, then the best knobs and the mean steps to fall.
pub fn search_steps_to_fall(
    knobs: &[strider_search::Knob],
    generations: usize,
    cost: impl Fn(&[f64]) -> f64 + Sync,
) {
    let options = strider_search::SearchOptions {
        population: 8,
        generations,
        sigma: 0.3,
        seed: 5,
    };
    let r = strider_search::search(
        knobs,
        &options,
        cost,
        print_generation(std::time::Instant::now(), 4),
    )
    .expect("search");
    for (k, v) in r.knobs.iter().zip(&r.best) {
        println!("{} = {v:.4}", k.name);
    }
    println!("mean steps to fall = {:.3}", -r.best_cost);
}
