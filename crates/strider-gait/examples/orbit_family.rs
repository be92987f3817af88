//! Orbits with several decisions a step at every gait of a stored family (`lqr3d`), then
//! the walk from the push start with the aligner ramped from 100/13 to off.
use std::time::Instant;

use rayon::prelude::*;
use strider_biped::{Biped, BipedConfig};
use strider_gait::gait::GaitOptions;
use strider_gait::orbit_lqr::{orbit_lqr, OrbitLqr, OrbitPolicy};
use strider_gait::step_lqr::{section_for, LqrGait, LqrWeights};
use strider_gait::{walk_with, AlignerRamp, Disturbances, WalkOptions, WalkParams};

fn main() {
    let path = std::env::var("FAMILY").unwrap_or("/work/lqr_family_td.json".into());
    let pieces: usize = std::env::var("PIECES")
        .unwrap_or("9".into())
        .parse()
        .unwrap();
    let family: Vec<LqrGait> =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut config = BipedConfig::default();
    config.integrator.rtol = 1e-8;
    config.integrator.atol = 1e-10;
    let tight = Biped::new(config).unwrap();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::three_d();
    let out = format!("/work/orbit_family_{pieces}.json");
    let orbits: Vec<OrbitLqr> = match std::fs::read_to_string(&out) {
        Ok(s) => serde_json::from_str(&s).unwrap(),
        Err(_) => {
            let t0 = Instant::now();
            let orbits: Vec<OrbitLqr> = family
                .iter()
                .map(|g| {
                    let mut p = params;
                    p.aligner = g.aligner;
                    let opts = GaitOptions {
                        eps: 1e-4,
                        section: section_for(g.aligner),
                        ..GaitOptions::default()
                    };
                    let o = orbit_lqr(
                        &tight,
                        &p,
                        &g.state,
                        g.step_time,
                        pieces,
                        &opts,
                        &LqrWeights::default(),
                    )
                    .unwrap();
                    println!(
                        "kp {:6.2}: closing {:.1e}, open |m| {:.3}, closed |m| {:.3} ({:.0} s)",
                        g.aligner.kp,
                        o.closing,
                        o.open_loop_radius(),
                        o.closed_loop_radius(),
                        t0.elapsed().as_secs_f64()
                    );
                    o
                })
                .collect();
            std::fs::write(&out, serde_json::to_string(&orbits).unwrap()).unwrap();
            orbits
        }
    };
    let ramp = |steps: usize, noise: f64, seed: u64| {
        let mut pol = OrbitPolicy::new(orbits.clone()).unwrap();
        pol.engage_after = std::env::var("ENGAGE").map_or(0, |s| s.parse().unwrap());
        let o = WalkOptions {
            steps,
            sample_dt: f64::INFINITY,
            max_step_time: 2.0,
            aligner_ramp: Some(AlignerRamp {
                steps: 20,
                kp: 0.0,
                kd: 0.0,
            }),
            disturbances: Disturbances {
                noise,
                seed,
                push: None,
            },
            ..Default::default()
        };
        walk_with(&biped, &params, &o, None, Some(&mut pol), |_| {
            std::ops::ControlFlow::Continue(())
        })
        .unwrap()
    };
    let t0 = Instant::now();
    let r = ramp(200, 0.0, 0);
    println!(
        "push start, aligner 100/13 -> 0 over 20 steps: {} steps, fell {:?} ({:.1} s wall, {:.1} s simulated)",
        r.steps_taken,
        r.fell,
        t0.elapsed().as_secs_f64(),
        r.duration
    );
    for sigma in [0.01, 0.02] {
        let res: Vec<usize> = (0..6u64)
            .into_par_iter()
            .map(|seed| ramp(60, sigma, seed).steps_taken)
            .collect();
        println!("ramp with noise {sigma}: steps {res:?}");
    }
}
