//! The one-decision-a-step LQR (`StepLqr` over the embedded family's gaits, or
//! `FAMILY=family.json`'s) from the aligner-off gait: a 200-step walk, noise and pushes.
use std::time::Instant;
use strider_research::{noise, push, sweep_options};

use rayon::prelude::*;
use strider_biped::{Biped, BipedConfig};
use strider_walk::lqr::{GaitFamily, StepLqr};
use strider_walk::{walk_with, PlacementHook, WalkDisturbances, WalkParams};

fn main() {
    let family = match std::env::var("FAMILY") {
        Ok(path) => GaitFamily::from_json(&std::fs::read_to_string(path).unwrap()).unwrap(),
        Err(_) => GaitFamily::default_3d().unwrap(),
    }
    .gaits;
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::three_d();
    let off = family.iter().find(|g| g.aligner.kp == 0.0).unwrap().clone();
    let mut p0 = params;
    p0.aligner = off.aligner;
    let run = |dist: WalkDisturbances, steps: usize| {
        let mut lqr = StepLqr::new(family.clone()).unwrap();
        let opts = sweep_options(steps, dist);
        let r = walk_with(
            &biped,
            &p0,
            &opts,
            Some((&off.state, off.at)),
            PlacementHook::Policy(&mut lqr),
            |_| std::ops::ControlFlow::Continue(()),
        )
        .unwrap();
        (r, lqr)
    };
    let t0 = Instant::now();
    let (r, lqr) = run(WalkDisturbances::default(), 200);
    println!(
        "200-step walk: {} steps in {:.2} s wall for {:.1} s simulated",
        r.steps_taken,
        t0.elapsed().as_secs_f64(),
        r.duration
    );
    let s = r.summary(2);
    println!("summary {s:?}");
    for (i, td) in r.footfalls.iter().enumerate().step_by(20) {
        let y = &r.final_state;
        let _ = y;
        println!(
            "td {i}: t {:.2} torso ({:.3}, {:.3}) v ({:.3}, {:.3}) u {:?}",
            td.t,
            td.torso[0],
            td.torso[1],
            td.torso_velocity[0],
            td.torso_velocity[1],
            lqr.decisions[i].1
        );
    }
    let q = strider_biped::torso_orientation(&r.final_state);
    println!("final yaw {:.3}", q.euler_angles().2);
    strider_research::print_noise_runs(&[0.01, 0.02, 0.05, 0.1], 8, |sigma, seed| {
        run(noise(sigma, seed), 60).0.steps_taken
    });
    for dv in [0.05, 0.1, 0.2, 0.3, 0.4, 0.6] {
        let res: Vec<(f64, usize)> = [0.1, 0.3, 0.5, 0.7]
            .par_iter()
            .map(|&ph| (ph, run(push(4, ph, dv), 30).0.steps_taken))
            .collect();
        println!("push {dv} m/s sideways: {res:?}");
    }
}
