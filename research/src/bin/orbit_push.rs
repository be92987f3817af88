//! The largest sideways push the aligner-off walker survives under the periodic LQR, by
//! bisection at several phases of a step. `FAMILY=family.json` (from `strider biped gait
//! --mode 3d --out DIR`) instead of the embedded family.
use rayon::prelude::*;
use strider_biped::{Biped, BipedConfig};
use strider_walk::lqr::{GaitFamily, OrbitLqr, OrbitPolicy};
use strider_walk::SectionEvent;
use strider_walk::TorsoPush;
use strider_walk::{walk_with, PlacementHook, RunOptions, WalkDisturbances, WalkParams};

fn main() {
    let family = match std::env::var("FAMILY") {
        Ok(path) => GaitFamily::from_json(&std::fs::read_to_string(path).unwrap()).unwrap(),
        Err(_) => GaitFamily::default_3d().unwrap(),
    };
    let off: OrbitLqr = family
        .orbits
        .iter()
        .find(|o| o.aligner.kp == 0.0)
        .expect("the family has an aligner-off orbit")
        .clone();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut params = WalkParams::three_d();
    params.aligner = off.aligner;
    let start = off.sections[0].state.clone();
    let survives = |phase: f64, dv: f64| {
        let mut pol = OrbitPolicy::new(vec![off.clone()]).unwrap();
        pol.splay_range = (-family.orbit_splay_range, family.orbit_splay_range);
        let o = RunOptions {
            steps: 30,
            simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
            max_step_time: 2.0,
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
