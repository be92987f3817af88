//! Steps to fall vs aligner stiffness for each sideways controller (3D, seeded noise).
//! `cargo run --release -p strider-research --bin aligner_sweep -- [steps] [seeds] [splay]`
//! prints CSV: controller,aligner_kp,aligner_kd,seed,steps_taken,fell_reason.
use rayon::prelude::*;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_research::walk_rule;
use strider_walk::{Placement, RunOptions, WalkDisturbances, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let splay: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(-0.1);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let controllers = [
        ("none", Placement::Fixed),
        ("predictor", Placement::Predictor { y_desired: 0.0 }),
        (
            "symmetry",
            Placement::SymmetryContinuous {
                gain: 1.0,
                position_gain: 0.0,
                y_line: 0.0,
            },
        ),
        ("capture", Placement::CapturePoint { offset: 0.05 }),
    ];
    let kps = [1500.0, 500.0, 200.0, 100.0, 50.0, 20.0, 0.0];
    let mut cells = Vec::new();
    for (name, pl) in controllers {
        for kp in kps {
            for seed in 0..seeds {
                cells.push((name, pl, kp, seed));
            }
        }
    }
    let rows: Vec<String> = cells
        .par_iter()
        .map(|&(name, pl, kp, seed)| {
            let mut p = WalkParams::three_d();
            p.splay = splay;
            p.aligner = AlignerParams {
                kp,
                kd: 1.3 * f64::sqrt(kp),
            };
            let o = RunOptions {
                steps,
                simulation: strider_biped::SimulationOptions::default()
                    .with_sample_dt(f64::INFINITY),
                disturbances: WalkDisturbances {
                    noise: 0.005,
                    seed,
                    push: None,
                },
                ..Default::default()
            };
            let r = walk_rule(&biped, &p, &o, pl);
            let (n, why) = r.map_or((0, "error".to_string()), |r| {
                (
                    r.steps_taken,
                    r.fell.map_or(String::new(), |f| f.reason.to_string()),
                )
            });
            format!("{name},{kp},{:.3},{seed},{n},{why}", 1.3 * f64::sqrt(kp))
        })
        .collect();
    println!("controller,aligner_kp,aligner_kd,seed,steps_taken,fell_reason");
    for r in rows {
        println!("{r}");
    }
}
