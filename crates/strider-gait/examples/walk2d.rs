//! Quick look at a walk: `cargo run --release -p strider-gait --example walk2d -- [steps] [2d|3d]`.
use std::ops::ControlFlow;
use strider_biped::{Biped, BipedConfig};
use strider_gait::{walk, WalkOptions, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let params = if args.get(2).map(String::as_str) == Some("3d") {
        WalkParams::three_d()
    } else {
        WalkParams::two_d()
    };
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let v0 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.6);
    let angle = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(0.22);
    let mut params = params;
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(x) = env("HIP") {
        params.hip_angle = x;
    }
    if let Some(x) = env("HKP") {
        params.hip.kp = x;
    }
    if let Some(x) = env("HKD") {
        params.hip.kd = x;
    }
    if let Some(x) = env("AKP") {
        params.ankle.kp = x;
    }
    if let Some(x) = env("AKD") {
        params.ankle.kd = x;
    }
    if let Some(x) = env("SWA") {
        params.swing_ankle = x;
    }
    if let Some(x) = env("STA") {
        params.stance_ankle = x;
    }
    if let Some(x) = env("MST") {
        params.min_swing_time = x;
    }
    if let Some(x) = env("TDF") {
        params.touchdown_force = x;
    }
    if let Some(k) = env("SPK") {
        params.speed = Some(strider_gait::SpeedControl {
            k,
            v_ref: env("VREF").unwrap_or(0.66),
            max_angle: env("SPMAX").unwrap_or(0.4),
        });
    }
    if let Some(off) = args.get(5) {
        params.swing_floor_off = off == "1";
    }
    let opts = WalkOptions {
        steps,
        v0,
        start_angle: angle,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let r = walk(&biped, &params, &opts, |_| ControlFlow::Continue(())).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    for s in &r.steps {
        println!(
            "step {:3} T {:.3} L {:.3} v {:.3} clr {:+.4} P {:.2} peak {:.1} SR {:.3} pen {:.4} drop {:.4} y {:+.3} vy {:+.3}",
            s.step, s.step_time, s.step_length, s.speed, s.clearance, s.mean_power, s.peak_power, s.specific_resistance, s.penetration, s.hip_drop, s.torso_y, s.torso_vy
        );
    }
    println!("fell: {:?}", r.fell);
    println!(
        "transitions: {:?}",
        &r.transitions[..r.transitions.len().min(8)]
    );
    println!(
        "simulated {:.2} s in {:.3} s wall ({:.1}x), {:?}",
        r.duration,
        wall,
        r.duration / wall,
        r.stats
    );
}
