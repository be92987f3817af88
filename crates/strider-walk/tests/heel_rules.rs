//! The placement rules on the heel walker (`thesis-3d`, aligner 100/13): with the gains
//! tuned on it ([`Preset::rule`]), XCoM walks longer than fixed splays and than XCoM with
//! the sole walker's gains, on the same seeds.
use std::ops::ControlFlow;

use strider_biped::Biped;
use strider_walk::{
    walk_with, ControllerName, FootPlacement, Placement, PlacementHook, Preset, RunOptions,
    WalkDisturbances,
};

fn steps(rule: Placement, seed: u64) -> usize {
    let spec = Preset::Thesis3d.spec();
    let biped = Biped::new(spec.model.clone()).unwrap();
    let run = RunOptions {
        steps: 40,
        disturbances: WalkDisturbances::noise(0.01, seed),
        ..spec.run
    };
    let r = walk_with(
        &biped,
        &spec.params,
        &run,
        None,
        PlacementHook::Rule(rule),
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    r.steps_taken
}

#[test]
fn xcom_with_the_heel_gains_walks_longer_than_fixed_splays_and_the_sole_gains() {
    let heel = Preset::Thesis3d
        .rule(ControllerName::Xcom)
        .expect("heel gains");
    let FootPlacement::Rule { rule: sole } = ControllerName::Xcom.placement() else {
        panic!("xcom is a rule");
    };
    assert_ne!(heel, sole);
    for seed in [1, 2, 3] {
        let (h, f, s) = (
            steps(heel, seed),
            steps(Placement::Fixed, seed),
            steps(sole, seed),
        );
        assert!(
            h > f && h > s,
            "seed {seed}: heel gains {h}, fixed {f}, sole gains {s}"
        );
    }
    // Other presets keep the sole walker's gains.
    assert_eq!(Preset::Thesis3dOuter.rule(ControllerName::Xcom), None);
}
