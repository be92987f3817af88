//! Steps to fall vs aligner stiffness for each sideways controller, the LQRs included
//! (3D). From the push start, the aligner is ramped from 100/13 to each level (kd = 0.13 kp)
//! over 10 steps; then the walk goes on to `STEPS` steps with per-step noise `NOISE` over
//! `SEEDS` seeds. Prints one table of mean steps survived.
//!
//! `[FAMILY=family.json] cargo run --release -p strider-research --bin aligner_sweep_lqr -- [STEPS] [SEEDS] [NOISE]`
//!
//! The controllers are the CLI's (`strider biped walk --controller none|predictor|symmetry|xcom`)
//! and the family's two LQRs (default: the embedded `GaitFamily`): one decision a step
//! (`StepLqr` over its gaits) and several (`OrbitPolicy` over its orbits, engaged after 3
//! steps, as the CLI does from the push start).
use std::time::Instant;

use rayon::prelude::*;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_walk::lqr::{GaitFamily, StepLqr};
use strider_walk::{walk_with, AlignerRamp, Placement, PlacementHook, RunOptions, WalkParams};

#[derive(Clone, Copy)]
enum Ctrl {
    Place(Placement),
    /// One decision a step.
    Step,
    /// The family's orbits.
    Orbit,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let noise: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.005);
    let family = match std::env::var("FAMILY") {
        Ok(path) => GaitFamily::from_json(&std::fs::read_to_string(&path).expect("family file"))
            .expect("family JSON"),
        Err(_) => GaitFamily::default_3d().unwrap(),
    };
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let controllers: Vec<(String, Ctrl)> = vec![
        ("none".into(), Ctrl::Place(Placement::Fixed)),
        (
            "predictor".into(),
            Ctrl::Place(Placement::Predictor { y_desired: 0.0 }),
        ),
        // The CLI's `--controller symmetry`.
        (
            "symmetry".into(),
            Ctrl::Place(Placement::SymmetryContinuous {
                gain: 1.0,
                position_gain: 0.0,
                y_line: 0.0,
            }),
        ),
        // The CLI's `--controller xcom`.
        (
            "xcom".into(),
            Ctrl::Place(Placement::Xcom {
                offset: 0.01,
                gain: 1.0,
                step_time: 0.8,
                max_horizon: 0.4,
            }),
        ),
        ("lqr, one decision a step".into(), Ctrl::Step),
        ("lqr, nine decisions a step".into(), Ctrl::Orbit),
    ];
    let kps = [100.0, 50.0, 25.0, 12.0, 6.0, 3.0, 1.0, 0.0];
    let mut cells = Vec::new();
    for (c, _) in controllers.iter().enumerate() {
        for (k, _) in kps.iter().enumerate() {
            for seed in 0..seeds {
                cells.push((c, k, seed));
            }
        }
    }
    let t0 = Instant::now();
    let results: Vec<usize> = cells
        .par_iter()
        .map(|&(c, k, seed)| {
            let kp = kps[k];
            let mut params = WalkParams::three_d();
            params.aligner = AlignerParams {
                kp: 100.0,
                kd: 13.0,
            };
            let opts = RunOptions {
                steps,
                simulation: strider_biped::SimulationOptions::default()
                    .with_sample_dt(f64::INFINITY),
                max_step_time: 2.0,
                disturbances: strider_research::noise(noise, seed),
                aligner_ramp: Some(AlignerRamp {
                    steps: 10,
                    kp,
                    kd: 0.13 * kp,
                }),
                ..Default::default()
            };
            let r = match controllers[c].1 {
                Ctrl::Place(p) => {
                    walk_with(&biped, &params, &opts, None, PlacementHook::Rule(p), |_| {
                        std::ops::ControlFlow::Continue(())
                    })
                }
                Ctrl::Step => {
                    let mut lqr = StepLqr::new(family.gaits.clone()).unwrap();
                    walk_with(
                        &biped,
                        &params,
                        &opts,
                        None,
                        PlacementHook::Policy(&mut lqr),
                        |_| std::ops::ControlFlow::Continue(()),
                    )
                }
                Ctrl::Orbit => {
                    let mut lqr = family.policy(3).unwrap();
                    walk_with(
                        &biped,
                        &params,
                        &opts,
                        None,
                        PlacementHook::Policy(&mut lqr),
                        |_| std::ops::ControlFlow::Continue(()),
                    )
                }
            };
            r.map_or(0, |r| r.steps_taken)
        })
        .collect();
    println!(
        "steps survived of {steps} (mean over {seeds} seed(s), per-step noise {noise} m/s), push start, aligner 100/13 ramped over 10 steps to kp (kd = 0.13 kp)"
    );
    print!("| controller |");
    for kp in kps {
        print!(" kp {kp} |");
    }
    println!();
    print!("|---|");
    for _ in kps {
        print!("---|");
    }
    println!();
    for (c, (name, _)) in controllers.iter().enumerate() {
        print!("| {name} |");
        for k in 0..kps.len() {
            let v: Vec<usize> = cells
                .iter()
                .zip(&results)
                .filter(|((cc, kk, _), _)| *cc == c && *kk == k)
                .map(|(_, &r)| r)
                .collect();
            let mean = v.iter().sum::<usize>() as f64 / v.len() as f64;
            print!(" {mean:.1} |");
        }
        println!();
    }
    println!("({:.0} s)", t0.elapsed().as_secs_f64());
}
