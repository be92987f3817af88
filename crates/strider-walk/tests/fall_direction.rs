//! The fall direction names what drove the fall, on falls whose cause is known.
use std::ops::ControlFlow;

use strider_biped::{Biped, BipedConfig};
use strider_walk::{
    walk_with, FallDirection, Placement, PlacementHook, Preset, RunOptions, WalkDisturbances,
    WalkMode, WalkParams, WalkResult,
};

fn walk(model: &BipedConfig, params: &WalkParams, run: &RunOptions) -> WalkResult {
    let biped = Biped::new(model.clone()).unwrap();
    walk_with(
        &biped,
        params,
        run,
        None,
        PlacementHook::Rule(Placement::Fixed),
        |_| ControlFlow::Continue(()),
    )
    .unwrap()
}

fn pushed(steps: usize, step: usize, phase: f64, delta_v: [f64; 3]) -> RunOptions {
    RunOptions {
        steps,
        disturbances: WalkDisturbances::push(step, phase, delta_v),
        ..Default::default()
    }
}

fn fell(r: &WalkResult) -> FallDirection {
    assert!(r.fell.is_some(), "walked {} steps", r.steps_taken);
    r.fell_direction.expect("a fall has a direction")
}

#[test]
fn a_2d_walk_pushed_from_behind_falls_forward_and_from_the_front_backward() {
    let (m, p) = (BipedConfig::default(), WalkParams::two_d());
    let r = walk(&m, &p, &pushed(12, 5, 0.6, [1.0, 0.0, 0.0]));
    assert_eq!(fell(&r), FallDirection::Forward, "{:?}", r.fall_drive);
    let r = walk(&m, &p, &pushed(12, 5, 0.6, [-1.0, 0.0, 0.0]));
    assert_eq!(fell(&r), FallDirection::Backward, "{:?}", r.fall_drive);
}

/// The fixed-splay heel walker at 100/13 ends in a knee fold at walking speed (the torso's
/// velocity at the end points forward, 2.1 m/s against 0.07 sideways), but the sway that
/// shortened its steps drove it: the fall is sideways.
#[test]
fn the_fixed_splay_heel_walker_and_a_3d_walk_pushed_sideways_fall_sideways() {
    let spec = Preset::Thesis3d.spec();
    // Seed 5 takes a fifth step, whose touchdown is the collapse itself (backward).
    for seed in [1, 2, 5] {
        let run = RunOptions {
            steps: 40,
            disturbances: WalkDisturbances::noise(0.01, seed),
            ..spec.run
        };
        let r = walk(&spec.model, &spec.params, &run);
        assert_eq!(fell(&r), FallDirection::Sideways, "{:?}", r.fall_drive);
        let d = r.fall_drive.unwrap();
        assert!(d.stride, "{d:?}");
    }
    let p = WalkParams::for_mode(WalkMode::ThreeD);
    for dvy in [1.0, -1.2] {
        let r = walk(
            &BipedConfig::default(),
            &p,
            &pushed(14, 6, 0.3, [0.0, dvy, 0.0]),
        );
        assert_eq!(fell(&r), FallDirection::Sideways, "{:?}", r.fall_drive);
        // Driven to the side it was pushed to.
        assert_eq!(r.fall_drive.unwrap().lateral.signum(), dvy.signum());
    }
}
