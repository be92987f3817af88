//! Constant speed reference (thesis) vs the gait's own velocity profile: tracking error and
//! actuator power. `cargo run --release -p strider-research --bin speed_profile`.
use std::ops::ControlFlow;
use strider_biped::{Biped, BipedConfig};
use strider_walk::runner::velocity_profile;
use strider_walk::{walk_with, PlacementHook, RunOptions, WalkParams};

fn main() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let base = WalkParams::two_d();
    let profile = velocity_profile(&biped, &base, 24, 8).unwrap();
    println!(
        "profile over {:.3} s: {:?}",
        profile.step_time,
        profile
            .shape
            .iter()
            .map(|x| (x * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    for (name, prof) in [("constant", None), ("profiled", Some(profile))] {
        let mut p = base;
        p.speed.as_mut().unwrap().profile = prof;
        let s = *p.speed.as_ref().unwrap();
        let mut err2 = 0.0;
        let mut n = 0.0;
        let mut t_td = 0.0;
        let opts = RunOptions {
            steps: 40,
            simulation: strider_biped::SimulationOptions::default().with_sample_dt(1e-3),
            ..Default::default()
        };
        let mut last_steps = 0usize;
        let r = walk_with(&biped, &p, &opts, None, PlacementHook::none(), |smp| {
            let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                smp.q[6], smp.q[3], smp.q[4], smp.q[5],
            ));
            let v = (q * nalgebra::Vector3::new(smp.v[0], smp.v[1], smp.v[2])).x;
            let _ = (&mut t_td, &mut last_steps);
            if smp.t > 15.0 {
                err2 += (v - s.v_ref).powi(2);
                n += 1.0;
            }
            ControlFlow::Continue(())
        })
        .unwrap();
        let g = r.summary(20);
        println!(
            "{name:9}: {} steps, step time {:.3} s, speed {:.3} m/s (v_ref {:.3}), speed error {:+.3} m/s, rms of v - v_ref {:.3} m/s, power {:.2} W (positive {:.2}), SR {:.3}",
            r.steps_taken, g.step_time, g.speed, s.v_ref, g.speed - s.v_ref, (err2 / n).sqrt(), g.mean_power, g.positive_power, g.specific_resistance
        );
    }
}
