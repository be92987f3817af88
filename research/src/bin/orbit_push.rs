//! The largest sideways push the aligner-off walker survives under the periodic LQR, by
//! bisection at several phases of a step. `FAMILY=family.json` (from `strider biped gait
//! --mode 3d --out DIR`) instead of the embedded family (its own model and walk
//! parameters); `KP=70` walks at that orbit's aligner level instead of the aligner-off one
//! (a family that does not reach 0, e.g. the heel walker's); `STEPS=15` (default 30);
//! `MAX_STEP_TIME=3` (default 2 s).
use rayon::prelude::*;
use strider_biped::Biped;
use strider_walk::lqr::{GaitFamily, OrbitLqr, OrbitPolicy};
use strider_walk::SectionEvent;
use strider_walk::TorsoPush;
use strider_walk::{walk_with, PlacementHook, RunOptions, WalkDisturbances};

fn main() {
    let family = match std::env::var("FAMILY") {
        Ok(path) => GaitFamily::from_json(&std::fs::read_to_string(path).unwrap()).unwrap(),
        Err(_) => GaitFamily::default_3d().unwrap(),
    };
    let kp: f64 = std::env::var("KP").map_or(0.0, |s| s.parse().expect("KP = a number"));
    // The heel walker's steps at 70/9.1 take 1.7 s: `MAX_STEP_TIME=3` there.
    let max_step_time: f64 =
        std::env::var("MAX_STEP_TIME").map_or(2.0, |s| s.parse().expect("MAX_STEP_TIME = s"));
    let steps: usize = std::env::var("STEPS").map_or(30, |s| s.parse().expect("STEPS = a count"));
    let off: OrbitLqr = family
        .orbits
        .iter()
        .find(|o| o.aligner.kp == kp)
        .expect("the family has an orbit at that aligner level")
        .clone();
    let biped = Biped::new(family.biped.clone()).unwrap();
    let mut params = family.params;
    params.aligner = off.aligner;
    let start = off.sections[0].state.clone();
    let survives = |phase: f64, dv: f64| {
        let mut pol = OrbitPolicy::new(vec![off.clone()]).unwrap();
        pol.splay_range = (-family.orbit_splay_range, family.orbit_splay_range);
        let o = RunOptions {
            steps,
            simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
            max_step_time,
            disturbances: WalkDisturbances {
                noise: 0.0,
                seed: 0,
                // Step 4 is a right-stance step (the walk starts at a state-1 touchdown).
                push: Some(TorsoPush {
                    step: 4,
                    phase,
                    delta_v: [0.0, dv, 0.0],
                }),
            },
            ..Default::default()
        };
        let r = walk_with(
            &biped,
            &params,
            &o,
            Some((&start, SectionEvent::Touchdown)),
            PlacementHook::Policy(&mut pol),
            |_| std::ops::ControlFlow::Continue(()),
        )
        .unwrap();
        r.fell.is_none()
    };
    let cases: Vec<(f64, f64)> = [0.1, 0.3, 0.5, 0.7, 0.9]
        .iter()
        .flat_map(|&p| [(p, 1.0), (p, -1.0)])
        .collect();
    let res: Vec<(f64, f64, f64)> = cases
        .par_iter()
        .map(|&(phase, sign)| {
            let (mut lo, mut hi) = (0.0, 0.6);
            for _ in 0..7 {
                let mid = 0.5 * (lo + hi);
                if survives(phase, sign * mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            (phase, sign, lo)
        })
        .collect();
    println!("phase | direction (right stance) | largest push survived (m/s, to 0.005)");
    for (p, s, v) in res {
        let dir = if s > 0.0 {
            "+y (toward the swing side)"
        } else {
            "-y (toward the stance side)"
        };
        println!("{p:.1} | {dir} | {v:.3}");
    }
}
