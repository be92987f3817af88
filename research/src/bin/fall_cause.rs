//! What drove a fall, on falls whose cause is known: a 2D walk pushed from behind and from
//! the front, the fixed-splay heel walker at 100/13 (seeds 1-5), a 3D walk pushed sideways,
//! and, for the threshold, walks that go on at noise 0.02 m/s. For each: the torso's
//! velocity at the end in its heading frame (what the old `fell.direction` used), every
//! touchdown's stride-to-stride deviation `(forward, lateral)` ([`FallDrive`]) and the
//! drive that names the direction.
//! `cargo run --release -p strider-research --bin fall_cause`
use std::ops::ControlFlow;

use nalgebra::Vector3;
use strider_biped::{torso_orientation, AlignerParams, Biped, BipedConfig};
use strider_walk::{
    walk_with, FallDrive, Placement, PlacementHook, Preset, RunOptions, WalkDisturbances, WalkMode,
    WalkParams,
};

fn case(name: &str, model: &BipedConfig, params: &WalkParams, run: &RunOptions) {
    let biped = Biped::new(model.clone()).unwrap();
    let r = walk_with(
        &biped,
        params,
        run,
        None,
        PlacementHook::Rule(Placement::Fixed),
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    let y = &r.final_state;
    let rot = torso_orientation(y);
    let yaw = rot.euler_angles().2;
    let v = rot
        * Vector3::new(
            y[strider_biped::NQ],
            y[strider_biped::NQ + 1],
            y[strider_biped::NQ + 2],
        );
    let (c, s) = (yaw.cos(), yaw.sin());
    let dev: Vec<String> = r
        .footfalls
        .windows(3)
        .map(|w| {
            let (f, l) = FallDrive::stride_deviation(&w[2], &w[0], yaw, model.gravity);
            format!("({f:+.3},{l:+.3})")
        })
        .collect();
    let largest = r
        .footfalls
        .windows(3)
        .map(|w| {
            let (f, l) = FallDrive::stride_deviation(&w[2], &w[0], yaw, model.gravity);
            f.abs().max(l.abs())
        })
        .fold(0.0, f64::max);
    match &r.fell {
        None => println!(
            "{name}: walked {} steps; largest stride deviation {largest:.3} m",
            r.steps_taken
        ),
        Some(f) => println!(
            "{name}: fell in step {} ({}); torso velocity at the end ({:+.2} forward, {:+.2} left) m/s; drive {:?} -> {:?}\n  deviations {}",
            r.steps_taken + 1,
            f.reason,
            c * v.x + s * v.y,
            -s * v.x + c * v.y,
            r.fall_drive,
            r.fell_direction,
            dev.join(" ")
        ),
    }
}

fn pushed(steps: usize, step: usize, phase: f64, delta_v: [f64; 3]) -> RunOptions {
    RunOptions {
        steps,
        disturbances: WalkDisturbances::push(step, phase, delta_v),
        ..Default::default()
    }
}

fn noise(sigma: f64, seed: u64, base: RunOptions) -> RunOptions {
    RunOptions {
        steps: 40,
        disturbances: WalkDisturbances::noise(sigma, seed),
        ..base
    }
}

fn main() {
    let m = BipedConfig::default();
    let p2 = WalkParams::two_d();
    let p3 = WalkParams::for_mode(WalkMode::ThreeD);
    let heel = Preset::Thesis3d.spec();
    for dvx in [1.0, -1.0] {
        case(
            &format!("2D pushed {dvx:+} m/s along x"),
            &m,
            &p2,
            &pushed(12, 5, 0.6, [dvx, 0.0, 0.0]),
        );
    }
    let heel_seeds: u64 = std::env::var("SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    for seed in 1..=heel_seeds {
        let run = noise(0.01, seed, heel.run);
        case(
            &format!("heel walker, fixed splays, 100/13, seed {seed}"),
            &heel.model,
            &heel.params,
            &run,
        );
    }
    for dvy in [0.8, 1.0, -1.2] {
        case(
            &format!("3D pushed {dvy:+} m/s along y"),
            &m,
            &p3,
            &pushed(14, 6, 0.3, [0.0, dvy, 0.0]),
        );
    }
    let held = WalkParams {
        aligner: AlignerParams::WALK_2D,
        ..heel.params
    };
    for seed in 1..=3 {
        case(
            &format!("2D, noise 0.02, seed {seed}"),
            &m,
            &p2,
            &noise(0.02, seed, RunOptions::default()),
        );
        case(
            &format!("3D, noise 0.02, seed {seed}"),
            &m,
            &p3,
            &noise(0.02, seed, RunOptions::default()),
        );
        case(
            &format!("heel walker held in 2D, noise 0.02, seed {seed}"),
            &heel.model,
            &held,
            &noise(0.02, seed, heel.run),
        );
    }
}
