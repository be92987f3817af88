//! Coarse trace of a 3D walk (roll, sideways state, splays) for debugging.
use std::ops::ControlFlow;
use strider_biped::{Biped, BipedConfig};
use strider_walk::{walk_with, AlignerRamp, Placement, PlacementHook, RunOptions, WalkParams};

fn main() {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let mut params = WalkParams::three_d();
    params.aligner.kp = env("ALKP").unwrap_or(500.0);
    params.aligner.kd = env("ALKD").unwrap_or(50.0);
    params.splay = env("SPLAY").unwrap_or(-0.1);
    if let Some(kp) = env("ROLLKP") {
        params.roll = Some(strider_biped::Gains {
            kp,
            kd: env("ROLLKD").unwrap_or(30.0),
        });
    }
    let rule = Placement::SymmetryContinuous {
        gain: env("GAIN").unwrap_or(0.3),
        position_gain: 0.0,
        y_line: 0.0,
    };
    let opts = RunOptions {
        steps: 30,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(0.02),
        aligner_ramp: Some(AlignerRamp {
            steps: 10,
            kp: 0.0,
            kd: 0.0,
        }),
        ..Default::default()
    };
    let t_from = env("FROM").unwrap_or(0.0);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let hook = PlacementHook::Rule(rule);
    let r = walk_with(&biped, &params, &opts, None, hook, |s| {
        if s.t >= t_from {
            let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(s.q[6], s.q[3], s.q[4], s.q[5]));
            let (roll, pitch, yaw) = q.euler_angles();
            let rv = q * nalgebra::Vector3::new(s.v[0], s.v[1], s.v[2]);
            println!(
                "t {:.2} y {:+.3} vy {:+.3} z {:.3} roll {:+.3} pitch {:+.3} yaw {:+.3} splL {:+.3} splR {:+.3} hipL {:+.2} hipR {:+.2} FL {:5.1} FR {:5.1} tqL {:+6.1} tqR {:+6.1}",
                s.t, s.q[1], rv.y, s.q[2], roll, pitch, yaw, s.q[8], s.q[12], s.q[7], s.q[11],
                s.feet[0].force.normal, s.feet[1].force.normal, s.joint_torques[1], s.joint_torques[5]
            );
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    println!("{:?} after {} steps", r.fell, r.steps_taken);
}
