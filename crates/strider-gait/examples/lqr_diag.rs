use strider_biped::{Biped, BipedConfig};
use strider_gait::gait::mirror_state;
use strider_gait::step_lqr::{LqrGait, StepLqr};
use strider_gait::walk::Push;
use strider_gait::{walk_with, Disturbances, WalkOptions, WalkParams};

fn main() {
    let path = std::env::var("FAMILY").unwrap_or("/tmp/lqr_family.json".into());
    let family: Vec<LqrGait> =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::three_d();
    let off = family.iter().find(|g| g.aligner.kp == 0.0).unwrap().clone();
    let mut p0 = params;
    p0.aligner = off.aligner;
    let dv: f64 = std::env::var("DV")
        .unwrap_or("0.05".into())
        .parse()
        .unwrap();
    let mut lqr = StepLqr::new(family.clone()).unwrap();
    let opts = WalkOptions {
        steps: 12,
        sample_dt: f64::INFINITY,
        max_step_time: 2.0,
        disturbances: Disturbances {
            noise: 0.0,
            seed: 0,
            push: Some(Push {
                step: 4,
                phase: 0.5,
                delta_v: [0.0, dv, 0.0],
            }),
        },
        ..Default::default()
    };
    let mut states: Vec<(f64, Vec<f64>)> = Vec::new();
    let r = walk_with(
        &biped,
        &p0,
        &opts,
        Some((&off.state, off.at)),
        Some(&mut lqr),
        |_| std::ops::ControlFlow::Continue(()),
    )
    .unwrap();
    let _ = &mut states;
    println!("steps {} fell {:?}", r.steps_taken, r.fell);
    for (t, u) in &lqr.decisions {
        println!("t {t:.3} u [{:.4}, {:.4}]", u[0], u[1]);
    }
    for td in &r.touchdowns {
        println!(
            "td t {:.3} {:?} torso y {:.3} vy {:.3} ankle y {:.3}",
            td.t, td.stance, td.torso[1], td.torso_velocity[1], td.ankle[1]
        );
    }
    let names = [
        "z", "roll", "pitch", "yaw", "lh", "ls", "lk", "la", "rh", "rs", "rk", "ra", "vx", "vy",
        "vz", "wx", "wy", "wz", "dlh", "dls", "dlk", "dla", "drh", "drs", "drk", "dra",
    ];
    let _ = names;
    let _ = mirror_state;
}
