//! CMA-ES over the 3D controller with the aligner weakened to off: the continuous symmetry
//! rule, splay nominal and gains, stance roll control, hip angle.
//! `cargo run --release -p strider-research --bin search3d -- [gens] [pop] [steps] [seeds]`.
use strider_biped::{Biped, BipedConfig, Gains};
use strider_research::noise;
use strider_research::walk_rule;
use strider_search::{search, SearchOptions};
use strider_walk::tune::knob;
use strider_walk::{AlignerRamp, Placement, RunOptions, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gens = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(12);
    let pop = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let steps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(25);
    let seeds: u64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(1);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let knobs = vec![
        knob("splay", -0.2, 0.15, 0.0),
        knob("gain", -1.0, 4.0, 1.0),
        knob("position_gain", -3.0, 3.0, 0.0),
        knob("splay.kp", 100.0, 1500.0, 300.0),
        knob("splay.kd", 5.0, 100.0, 20.0),
        knob("roll.kp", 0.0, 600.0, 0.0),
        knob("roll.kd", 0.0, 60.0, 0.0),
        knob("stance_ankle", -0.6, 0.0, -0.3),
        knob("hip_angle", 0.2, 0.4, 0.3),
    ];
    let t0 = std::time::Instant::now();
    let cost = |x: &[f64]| {
        let mut p = WalkParams::three_d();
        p.aligner.kp = 500.0;
        p.aligner.kd = 50.0;
        p.splay = x[0];
        p.splay_gains = Gains { kp: x[3], kd: x[4] };
        p.roll = if x[5] > 20.0 {
            Some(Gains { kp: x[5], kd: x[6] })
        } else {
            None
        };
        p.stance_ankle = x[7];
        p.hip_angle = x[8];
        let mut total = 0.0;
        for seed in 0..seeds {
            let rule = Placement::SymmetryContinuous {
                gain: x[1],
                position_gain: x[2],
                y_line: 0.0,
            };
            let o = RunOptions {
                steps,
                simulation: strider_biped::SimulationOptions::default()
                    .with_sample_dt(f64::INFINITY),
                aligner_ramp: Some(AlignerRamp {
                    steps: 8,
                    kp: 0.0,
                    kd: 0.0,
                }),
                disturbances: noise(if seeds > 1 { 0.01 } else { 0.0 }, seed),
                ..Default::default()
            };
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
            seed: 11,
        },
        cost,
        strider_research::print_generation(t0, 3),
    )
    .unwrap();
    strider_research::print_best(&r);
}
