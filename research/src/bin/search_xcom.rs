//! CMA-ES over the XCoM foot-placement rule with the aligner OFF from the start (push start
//! plus a sideways velocity toward the stance foot at t = 0), stance roll control, splay
//! gains and hip angle. Cost: minus mean steps walked over seeded noisy runs.
//! `RAYON_NUM_THREADS=1 cargo run --release -p strider-research --bin search_xcom -- [gens] [pop] [steps] [seeds]`
use strider_biped::{AlignerParams, Biped, BipedConfig, Gains};
use strider_research::walk_rule;
use strider_search::{search, SearchOptions};
use strider_walk::tune::knob;
use strider_walk::TorsoPush;
use strider_walk::{Placement, RunOptions, WalkDisturbances, WalkParams};

/// The candidate's parameters and options from knob values.
pub fn candidate(
    x: &[f64],
    steps: usize,
    seed: u64,
    noise: f64,
) -> (WalkParams, RunOptions, Placement) {
    let mut p = WalkParams::three_d();
    p.aligner = AlignerParams { kp: 0.0, kd: 0.0 };
    p.splay = x[0];
    p.splay_gains = Gains { kp: x[5], kd: x[6] };
    p.roll = if x[7] > 10.0 {
        Some(Gains { kp: x[7], kd: x[8] })
    } else {
        None
    };
    p.hip_angle = x[9];
    let rule = Placement::Xcom {
        offset: x[1],
        gain: x[2],
        step_time: x[3],
        max_horizon: x[4],
    };
    let o = RunOptions {
        steps,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
        disturbances: WalkDisturbances {
            noise,
            seed,
            push: Some(TorsoPush {
                step: 0,
                phase: 0.0,
                delta_v: [0.0, x[10], 0.0],
            }),
        },
        ..Default::default()
    };
    (p, o, rule)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gens = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(15);
    let pop = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(12);
    let steps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let seeds: u64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(2);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let knobs = vec![
        knob("splay", -0.2, 0.1, -0.1),
        knob("offset", -0.05, 0.08, 0.01),
        knob("gain", 0.3, 1.5, 1.0),
        knob("step_time", 0.4, 1.0, 0.8),
        knob("max_horizon", 0.0, 0.6, 0.3),
        knob("splay.kp", 100.0, 1000.0, 300.0),
        knob("splay.kd", 5.0, 60.0, 20.0),
        knob("roll.kp", 0.0, 400.0, 100.0),
        knob("roll.kd", 0.0, 40.0, 10.0),
        knob("hip_angle", 0.2, 0.4, 0.3),
        knob("start_vy", -0.3, 0.0, -0.15),
    ];
    let t0 = std::time::Instant::now();
    let cost = |x: &[f64]| {
        let mut total = 0.0;
        for seed in 0..seeds {
            let (p, o, rule) = candidate(x, steps, seed, if seeds > 1 { 0.005 } else { 0.0 });
            total += walk_rule(&biped, &p, &o, rule).map_or(0.0, |r| r.steps_taken as f64);
        }
        -total / seeds as f64
    };
    let r = search(
        &knobs,
        &SearchOptions {
            population: pop,
            generations: gens,
            sigma: 0.3,
            seed: 5,
        },
        cost,
        strider_research::print_generation(t0, 3),
    )
    .unwrap();
    strider_research::print_best(&r);
}
