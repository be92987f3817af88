//! The 3D gait family by continuation in the aligner's gains, its step-to-step LQR, and
//! walks with it: from the aligner-off gait, and from the push start with the aligner
//! ramped to off.
use std::time::Instant;

use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_gait::step_lqr::{gait_family, FamilyOptions, StepLqr};
use strider_gait::{walk_with, AlignerRamp, WalkOptions, WalkParams};

fn main() {
    let mut config = BipedConfig::default();
    config.integrator.rtol = 1e-8;
    config.integrator.atol = 1e-10;
    let tight = Biped::new(config).unwrap();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::three_d();
    let kps: Vec<f64> = std::env::var("KPS")
        .unwrap_or("100,50,25,12,6,3,1,0".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let levels: Vec<AlignerParams> = kps
        .iter()
        .map(|&kp| AlignerParams {
            kp,
            kd: 13.0 * kp / 100.0,
        })
        .collect();
    let t0 = Instant::now();
    let mut fopts = FamilyOptions::default();
    if std::env::var("AT").as_deref() == Ok("pass") {
        fopts.gait.at = strider_gait::gait::SectionEvent::Pass;
    }
    fopts.gait.eps = 1e-4;
    fopts.gait.tol = 1e-7;
    let family = gait_family(&tight, &params, &levels, &fopts, |g| {
        println!(
            "kp {:6.2}: residual {:.1e}, step {:.4} s, open |m| {:.3}, closed |m| {:.3}, u* [{:.4}, {:.4}] ({:.0} s)",
            g.aligner.kp,
            g.residual,
            g.step_time,
            g.open_loop_radius(),
            g.closed_loop_radius(),
            g.state.splay[0],
            g.state.splay[1],
            t0.elapsed().as_secs_f64()
        );
        println!("   open: {:?}", &g.open_loop[..4]);
    })
    .unwrap();
    std::fs::write(
        std::env::var("FAMILY").unwrap_or("/tmp/lqr_family.json".into()),
        serde_json::to_string(&family).unwrap(),
    )
    .unwrap();
    let off = family.last().unwrap().clone();
    let mut lqr = StepLqr::new(family.clone()).unwrap();
    let mut p0 = params;
    p0.aligner = off.aligner;
    let opts = WalkOptions {
        steps: 200,
        sample_dt: f64::INFINITY,
        max_step_time: 2.0,
        ..Default::default()
    };
    let r = walk_with(
        &biped,
        &p0,
        &opts,
        Some((&off.state, off.at)),
        Some(&mut lqr),
        |_| std::ops::ControlFlow::Continue(()),
    )
    .unwrap();
    println!(
        "from the aligner-off gait: {} steps, fell {:?}",
        r.steps_taken, r.fell
    );
    let mut lqr = StepLqr::new(family).unwrap();
    let opts = WalkOptions {
        steps: 200,
        sample_dt: f64::INFINITY,
        max_step_time: 2.0,
        aligner_ramp: Some(AlignerRamp {
            steps: 20,
            kp: 0.0,
            kd: 0.0,
        }),
        ..Default::default()
    };
    let r = walk_with(&biped, &params, &opts, None, Some(&mut lqr), |_| {
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    println!(
        "push start, aligner 100/13 -> 0 over 20 steps: {} steps, fell {:?}",
        r.steps_taken, r.fell
    );
}
