//! The thesis' 3D finding (§2.6: the trajectory predictor walked 10 steps, fixed splays 2)
//! put to the test on the same seeds: steps to fall with fixed splays ("none"), with the
//! thesis predictor as first implemented (`Placement::Predictor`), and with the predictor
//! with its faults fixed and its model tuned by CMA-ES (`Placement::PredictorWith`,
//! [`tuned`]), for each aligner stiffness (kd = 1.3 sqrt(kp), the thesis' 100/13 at 100)
//! and for the thesis' splay -0.2 and the model's default -0.1.
//!
//! Every walk: the push start, per-step noise (a random torso velocity kick of sigma `noise`
//! at each touchdown, forward and sideways, seeded), at most `steps` steps, a step longer
//! than 2 s counts as a fall.
//!
//! `cargo run --release -p strider-research --bin predictor_vs_none -- [steps] [seeds]
//! [noise] [ramp]` (defaults 40, 10, 0.02, 0) prints the table; with `ramp` > 0 every walk
//! starts at the aligner's 100/13 and weakens it to the column's value over `ramp` steps.
//! `... --example predictor_vs_none -- tune [ramp]` reruns the CMA-ES that gave [`tuned`]
//! (ramp 0: seeds 0-1, 15 steps, noise 0.02, over splay -0.2 at kp 100, splay -0.1 at kp
//! 30 and splay -0.15 at kp 10 and 30, the cases where fixed splays fall within 5 steps).
//!
//! Result (defaults, 360 walks, ~1.5 min on 2 cores): the predictor beats fixed splays
//! nowhere. At the thesis' splay -0.2 fixed splays fall in step 2 at every aligner (the
//! thesis' "2 steps"), the first implementation in step 1, the tuned one in step 1 or 2;
//! at -0.1 fixed splays walk all 40 steps at kp >= 60 and both predictors fall in step
//! 1-2. The only gain, -0.1 at kp 10 (1 step to 2), is one step. On held-out seeds
//! 100-109 the tuned predictor matches fixed splays on its own training cases (2.0/2.0,
//! 2.0/2.0, 3.5/3.8, 4.9/4.7). With the aligner ramped (`-- tune 4`: kp 20 and 40 at
//! splay -0.1, kp 20 at -0.15, 20 steps) CMA-ES drives the gain to 0.002, i.e. to fixed
//! splays.
use rayon::prelude::*;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_research::walk_rule;
use strider_walk::placement::PredictorParams;
use strider_walk::tune::knob;
use strider_walk::{AlignerRamp, Placement, RunOptions, WalkParams};

/// The predictor tuned by `-- tune` (CMA-ES seed 5, population 8, 8 generations, from
/// step time 0.8, gain 0.5, aligner weight 0.5; best cost -4.0 steps against -2.95 for
/// fixed splays on its training seeds).
fn tuned() -> PredictorParams {
    PredictorParams {
        y_desired: 0.0403,
        step_time: 1.0103,
        gain: 0.8129,
        aligner_weight: 0.6817,
        touchdown_geometry: true,
    }
}

/// One walk's steps to fall (the cap if it did not fall).
#[allow(clippy::too_many_arguments)]
fn steps_to_fall(
    biped: &Biped,
    splay: f64,
    kp: f64,
    placement: Placement,
    seed: u64,
    steps: usize,
    noise: f64,
    ramp: usize,
) -> usize {
    let mut p = WalkParams::three_d();
    p.splay = splay;
    let target = AlignerParams {
        kp,
        kd: 1.3 * kp.sqrt(),
    };
    let aligner_ramp = if ramp > 0 {
        p.aligner = AlignerParams::WALK_3D;
        Some(AlignerRamp {
            steps: ramp,
            kp: target.kp,
            kd: target.kd,
        })
    } else {
        p.aligner = target;
        None
    };
    let o = RunOptions {
        steps,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
        max_step_time: 2.0,
        aligner_ramp,
        disturbances: strider_research::noise(noise, seed),
        ..Default::default()
    };
    walk_rule(biped, &p, &o, placement).map_or(0, |r| r.steps_taken)
}

fn tune(biped: &Biped, ramp: usize) {
    let cases: &[(f64, f64)] = if ramp > 0 {
        &[(-0.1, 20.0), (-0.1, 40.0), (-0.15, 20.0)]
    } else {
        &[(-0.2, 100.0), (-0.1, 30.0), (-0.15, 10.0), (-0.15, 30.0)]
    };
    let (steps, seeds, noise) = (if ramp > 0 { 20 } else { 15 }, 2, 0.02);
    let knobs = vec![
        knob("step_time", 0.4, 1.2, if ramp > 0 { 0.9 } else { 0.8 }),
        knob("gain", 0.0, 1.5, 0.5),
        knob("aligner_weight", 0.0, 1.5, 0.5),
        knob("y_desired", -0.1, 0.1, 0.0),
    ];
    let cost = |x: &[f64]| {
        let pl = Placement::PredictorWith(PredictorParams {
            y_desired: x[3],
            step_time: x[0],
            gain: x[1],
            aligner_weight: x[2],
            touchdown_geometry: true,
        });
        let runs: Vec<(f64, f64, u64)> = cases
            .iter()
            .flat_map(|&(s, kp)| (0..seeds).map(move |seed| (s, kp, seed)))
            .collect();
        let total: usize = runs
            .par_iter()
            .map(|&(s, kp, seed)| steps_to_fall(biped, s, kp, pl, seed, steps, noise, ramp))
            .sum();
        -(total as f64) / runs.len() as f64
    };
    strider_research::search_steps_to_fall(&knobs, if ramp > 0 { 6 } else { 8 }, cost);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let biped = Biped::new(BipedConfig::default()).expect("biped");
    if args.first().map(String::as_str) == Some("tune") {
        let ramp = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0);
        tune(&biped, ramp);
        return;
    }
    let steps: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(40);
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let noise: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.02);
    let ramp: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0);
    let controllers = [
        ("none", Placement::Fixed),
        ("predictor", Placement::Predictor { y_desired: 0.0 }),
        ("tuned", Placement::PredictorWith(tuned())),
    ];
    let splays = [-0.2, -0.1];
    let kps = [10.0, 20.0, 30.0, 40.0, 60.0, 100.0];
    let mut runs = Vec::new();
    for &splay in &splays {
        for &kp in &kps {
            for (c, _) in controllers.iter().enumerate() {
                for seed in 0..seeds {
                    runs.push((splay, kp, c, seed));
                }
            }
        }
    }
    let t0 = std::time::Instant::now();
    let result: Vec<usize> = runs
        .par_iter()
        .map(|&(splay, kp, c, seed)| {
            steps_to_fall(
                &biped,
                splay,
                kp,
                controllers[c].1,
                seed,
                steps,
                noise,
                ramp,
            )
        })
        .collect();
    println!(
        "steps to fall, mean (min..max) over seeds 0..{seeds}; cap {steps} steps, noise {noise} m/s per step{}",
        if ramp > 0 {
            format!(", aligner ramped from 100/13 over {ramp} steps")
        } else {
            String::new()
        }
    );
    println!(
        "| splay | aligner kp/kd | {} | tuned - none, seeds won/lost |",
        controllers.map(|c| c.0).join(" | ")
    );
    println!("|---|---|---|---|---|---|");
    let n = seeds as usize;
    for (i, chunk) in result.chunks(controllers.len() * n).enumerate() {
        let (splay, kp) = (splays[i / kps.len()], kps[i % kps.len()]);
        let mut row = format!("| {splay:+.2} | {kp:.0}/{:.1} |", 1.3 * kp.sqrt());
        let per: Vec<&[usize]> = chunk.chunks(n).collect();
        for s in &per {
            let mean = s.iter().sum::<usize>() as f64 / n as f64;
            let (lo, hi) = (s.iter().min().unwrap(), s.iter().max().unwrap());
            row += &format!(" {mean:.1} ({lo}..{hi}) |");
        }
        let (none, best) = (per[0], per[2]);
        let diff =
            (best.iter().sum::<usize>() as f64 - none.iter().sum::<usize>() as f64) / n as f64;
        let won = none.iter().zip(best).filter(|(a, b)| b > a).count();
        let lost = none.iter().zip(best).filter(|(a, b)| b < a).count();
        row += &format!(" {diff:+.1}, {won}/{lost} |");
        println!("{row}");
    }
    eprintln!(
        "{} walks in {:.0} s",
        runs.len(),
        t0.elapsed().as_secs_f64()
    );
}
