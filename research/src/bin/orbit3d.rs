//! The periodic LQR (tuned weights) with `PIECES` decisions a step (default 3) at the aligner-off gait of
//! the embedded family (or `FAMILY=family.json`), and its robustness to noise and sideways
//! pushes: how the number of decisions a step matters.
use std::time::Instant;
use strider_research::{noise, push, sweep_options};

use rayon::prelude::*;
use strider_biped::{Biped, BipedConfig};
use strider_gait::design::section_for;
use strider_gait::orbit::orbit_lqr;
use strider_gait::GaitOptions;
use strider_walk::lqr::{GaitFamily, LqrWeights, OrbitPolicy, ORBIT_SPLAY_RANGE};
use strider_walk::SectionEvent;
use strider_walk::{walk_with, PlacementHook, WalkDisturbances, WalkParams};

fn main() {
    let pieces: usize = std::env::var("PIECES")
        .unwrap_or("3".into())
        .parse()
        .unwrap();
    let family = match std::env::var("FAMILY") {
        Ok(path) => GaitFamily::from_json(&std::fs::read_to_string(path).unwrap()).unwrap(),
        Err(_) => GaitFamily::default_3d().unwrap(),
    };
    let off = family
        .gait_at(strider_biped::AlignerParams::OFF)
        .unwrap()
        .clone();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut params = WalkParams::three_d();
    params.aligner = off.aligner;
    let opts = GaitOptions {
        eps: 1e-4,
        section: section_for(off.aligner),
        simulation: strider_biped::SimulationOptions::default().with_rtol(1e-8),
        ..GaitOptions::default()
    };
    let t0 = Instant::now();
    let orbit = orbit_lqr(
        &biped,
        &params,
        &off.state,
        off.step_time,
        pieces,
        &opts,
        &LqrWeights::orbit_tuned(),
    )
    .unwrap();
    println!(
        "{pieces} pieces: closing {:.1e}, open |m| {:.3}, closed |m| {:.3} ({:.0} s)",
        orbit.closing,
        orbit.open_loop_radius(),
        orbit.closed_loop_radius(),
        t0.elapsed().as_secs_f64()
    );
    let run = |dist: WalkDisturbances, steps: usize| {
        let mut pol = OrbitPolicy::new(vec![orbit.clone()]).unwrap();
        pol.splay_range = (-ORBIT_SPLAY_RANGE, ORBIT_SPLAY_RANGE);
        let o = sweep_options(steps, dist);
        walk_with(
            &biped,
            &params,
            &o,
            Some((&off.state, SectionEvent::Touchdown)),
            PlacementHook::Policy(&mut pol),
            |_| std::ops::ControlFlow::Continue(()),
        )
        .unwrap()
    };
    let r = run(WalkDisturbances::default(), 200);
    println!("undisturbed: {} steps, fell {:?}", r.steps_taken, r.fell);
    strider_research::print_noise_runs(&[0.01, 0.02, 0.05], 8, |sigma, seed| {
        run(noise(sigma, seed), 60).steps_taken
    });
    for dv in [0.02, 0.05, 0.1, 0.2, 0.3] {
        let res: Vec<(f64, usize)> = [0.1, 0.3, 0.5, 0.7]
            .par_iter()
            .map(|&ph| {
                let d = push(4, ph, dv);
                (ph, run(d, 30).steps_taken)
            })
            .collect();
        println!("push {dv} m/s sideways: {res:?}");
    }
}
