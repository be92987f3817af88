//! Prints a coarse trace of a 2D walk for debugging the gait.
use std::ops::ControlFlow;
use strider_biped::{Biped, BipedConfig};
use strider_walk::{walk_with, PlacementHook, RunOptions, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::two_d();
    let v0 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.6);
    let angle = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.15);
    let dt = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(0.05);
    let opts = RunOptions {
        steps,
        v0,
        start_angle: angle,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(dt),
        ..Default::default()
    };
    let r = walk_with(&biped, &params, &opts, None, PlacementHook::none(), |s| {
        let (x, y, z, w) = (s.q[3], s.q[4], s.q[5], s.q[6]);
        let pitch = (2.0 * (w * y - z * x)).asin();
        println!(
            "t {:.3} x {:+.3} z {:.3} vx {:+.2} pitch {:+.3} hipL {:+.2} hipR {:+.2} kneeL {:.2} kneeR {:.2} ankL {:+.2} ankR {:+.2} FL {:5.1} FR {:5.1} onL {} onR {}",
            s.t, s.q[0], s.q[2], s.v[0], pitch, s.q[7], s.q[11], s.q[9], s.q[13], s.q[10], s.q[14],
            s.feet[0].force.normal, s.feet[1].force.normal, s.feet[0].floor_on as u8, s.feet[1].floor_on as u8
        );
        ControlFlow::Continue(())
    })
    .unwrap();
    println!("{:?}", r.transitions);
    println!("{:?}", r.fell);
}
