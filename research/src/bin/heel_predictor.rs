//! Thesis §2.6 on the heel walker (`--preset thesis-3d`): the trajectory predictor tuned by
//! CMA-ES over seeds in place of the thesis' manual tuning, then fixed splays, the
//! predictor as first implemented and the tuned one on 20 seeds x noise {0, 0.01, 0.02}.
//!
//! `cargo run --release -p strider-research --bin heel_predictor -- tune [PRESET]` runs the
//! search (`Placement::PredictorWith`, knobs step time, gain, aligner weight, desired y;
//! the prediction's touchdown geometry on; 4 seeds x 20 steps at noise 0.01, population 8,
//! 6 generations: 192 walks); `... -- table [PRESET]` prints the comparison with
//! [`tuned`] (steps to fall, mean (min-max), over seeds 1-20, cap 40 steps).
use rayon::prelude::*;
use strider_biped::Biped;
use strider_research::walk_rule;
use strider_walk::placement::PredictorParams;
use strider_walk::tune::knob;
use strider_walk::{FallDirection, Placement, Preset, RunOptions};

/// The predictor from `-- tune thesis-3d` (CMA-ES seed 5, 48 candidates x 4 seeds, 3.2
/// min on the shared machine; best mean 6.0 steps of 20 on its training seeds 101-104).
fn tuned() -> PredictorParams {
    PredictorParams {
        y_desired: -0.0892,
        step_time: 0.6254,
        gain: 0.6816,
        aligner_weight: 0.9077,
        touchdown_geometry: true,
    }
}

fn predictor(x: &[f64]) -> Placement {
    Placement::PredictorWith(PredictorParams {
        step_time: x[0],
        gain: x[1],
        aligner_weight: x[2],
        y_desired: x[3],
        touchdown_geometry: true,
    })
}

/// One walk's outcome.
struct Outcome {
    steps: usize,
    fell: Option<FallDirection>,
    /// The largest |torso vy| at a touchdown (m/s): how far the sideways sway has grown.
    max_vy: f64,
}

fn walk(preset: Preset, rule: Placement, seed: u64, steps: usize, noise: f64) -> Outcome {
    let spec = preset.spec();
    let biped = Biped::new(spec.model.clone()).expect("biped");
    let o = RunOptions {
        steps,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
        disturbances: strider_research::noise(noise, seed),
        ..spec.run
    };
    match walk_rule(&biped, &spec.params, &o, rule) {
        Some(r) => Outcome {
            steps: r.steps_taken,
            fell: if r.fell.is_some() {
                r.fell_direction
            } else {
                None
            },
            max_vy: r
                .footfalls
                .iter()
                .map(|f| f.torso_velocity[1].abs())
                .fold(0.0, f64::max),
        },
        None => Outcome {
            steps: 0,
            fell: None,
            max_vy: 0.0,
        },
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let preset = Preset::from_name(args.get(1).map_or("thesis-3d", String::as_str)).unwrap();
    let t0 = std::time::Instant::now();
    if args.first().map(String::as_str) == Some("tune") {
        let knobs = vec![
            knob("step_time", 0.4, 1.2, 0.72),
            knob("gain", 0.0, 1.5, 0.5),
            knob("aligner_weight", 0.0, 1.5, 0.5),
            knob("y_desired", -0.1, 0.1, 0.0),
        ];
        let cost = |x: &[f64]| {
            let total: usize = (1..=4u64)
                .into_par_iter()
                .map(|seed| walk(preset, predictor(x), 100 + seed, 20, 0.01).steps)
                .sum();
            -(total as f64) / 4.0
        };
        strider_research::search_steps_to_fall(&knobs, 6, cost);
        return;
    }
    let rules = [
        ("none", Placement::Fixed),
        ("predictor", Placement::predictor()),
        ("predictor, tuned", Placement::PredictorWith(tuned())),
    ];
    // No slips: they are counted on the walk's samples, and these walks take none.
    println!("| controller | noise (m/s) | steps to fall: mean (min-max) | fall direction | max sideways speed at a touchdown (m/s) |");
    println!("|---|---|---|---|---|");
    for (name, rule) in rules {
        for noise in [0.0, 0.01, 0.02] {
            let r: Vec<Outcome> = (1..=20u64)
                .into_par_iter()
                .map(|seed| walk(preset, rule, seed, 40, noise))
                .collect();
            let n = r.len() as f64;
            let st: Vec<usize> = r.iter().map(|x| x.steps).collect();
            let mean = st.iter().sum::<usize>() as f64 / n;
            let count = |d: Option<FallDirection>| r.iter().filter(|x| x.fell == d).count();
            println!(
                "| {name} | {noise} | {mean:.1} ({}-{}) | sideways {}, forward {}, backward {}, walks 40: {} | {:.2} |",
                st.iter().min().unwrap(),
                st.iter().max().unwrap(),
                count(Some(FallDirection::Sideways)),
                count(Some(FallDirection::Forward)),
                count(Some(FallDirection::Backward)),
                count(None),
                r.iter().map(|x| x.max_vy).sum::<f64>() / n,
            );
        }
    }
    eprintln!("{:.0} s", t0.elapsed().as_secs_f64());
}
