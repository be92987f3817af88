//! The 8-DOF biped walking under the thesis controller: the gait, its transitions, speed
//! control and reproducibility.

use std::ops::ControlFlow;

use strider_biped::{Biped, BipedConfig};
use strider_walk::{
    walk_with, LoadedTouchdownCheck, PlacementHook, RunOptions, WalkDisturbances, WalkParams,
    WalkResult,
};

fn run(params: &WalkParams, options: &RunOptions) -> WalkResult {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    walk_with(&biped, params, options, None, PlacementHook::none(), |_| {
        ControlFlow::Continue(())
    })
    .unwrap()
}

#[test]
fn two_d_gait_walks_200_steps_near_the_thesis_figures_on_loaded_touchdowns() {
    // One 200-step walk, sampled every 1 ms, checked three ways: the gait (Table 2.3), the
    // touchdown rule (no flight, the trailing floor switched off only under a loaded
    // landing: issue 11 item 6) and periodicity.
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::two_d();
    let weight = biped.config.total_mass() * biped.config.gravity;
    let mut check = LoadedTouchdownCheck::for_weight(weight);
    let r = walk_with(
        &biped,
        &params,
        &RunOptions {
            steps: 200,
            simulation: strider_biped::SimulationOptions::default().with_sample_dt(0.001),
            ..Default::default()
        },
        None,
        PlacementHook::none(),
        |s| {
            check.observe(s);
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    assert!(r.fell.is_none(), "{:?}", r.fell);
    assert_eq!(r.steps_taken, 200);
    // Thesis Table 2.3: 0.68 s, 0.45 m, 0.66 m/s; within +-15 %.
    r.summary(100).near_table_2_3(0.15).unwrap();
    // No sample of any step has both normal forces zero (the old 2.362 N touchdown on a
    // bounce, and the stance ankle's setpoint step, each gave ~20-35 ms of it a step), and
    // every touchdown switched a trailing floor off over a loaded landing.
    check.verify(&r, 199).unwrap();
    // Periodic: the last 20 steps repeat (alternating sides) to a fraction of a percent.
    let last: Vec<f64> = r.steps[180..].iter().map(|m| m.step_time).collect();
    let (lo, hi) = last
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi - lo < 2e-3 * hi, "step times {lo}..{hi}");
}

#[test]
fn transitions_happen_in_order_and_never_chatter() {
    let r = run(
        &WalkParams::two_d(),
        &RunOptions {
            steps: 12,
            simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
            ..Default::default()
        },
    );
    assert_eq!(r.steps_taken, 12);
    let mut expected = 1u8;
    let mut last_t = 0.0;
    for tr in &r.transitions {
        assert_eq!(tr.from, expected, "{:?}", r.transitions);
        let next = expected % 4 + 1;
        assert_eq!(tr.to, next);
        // No state lasts less than 40 ms: a located event fires once.
        assert!(
            tr.t - last_t > 0.04,
            "state {} lasted {} s",
            tr.from,
            tr.t - last_t
        );
        last_t = tr.t;
        expected = next;
    }
    assert_eq!(r.transitions.len(), 24);
}

#[test]
fn speed_control_changes_step_time_in_the_right_direction() {
    let at = |v_ref: f64| {
        let mut p = WalkParams::two_d();
        p.speed.as_mut().unwrap().v_ref = v_ref;
        let r = run(
            &p,
            &RunOptions {
                steps: 14,
                simulation: strider_biped::SimulationOptions::default().with_sample_dt(0.01),
                ..Default::default()
            },
        );
        assert!(r.fell.is_none());
        r.summary(8)
    };
    let slow = at(0.3);
    let fast = at(0.65);
    assert!(
        slow.step_time > fast.step_time + 0.05,
        "{} vs {}",
        slow.step_time,
        fast.step_time
    );
    assert!(
        slow.speed < fast.speed - 0.03,
        "{} vs {}",
        slow.speed,
        fast.speed
    );
}

#[test]
fn the_same_seed_gives_the_same_walk() {
    let opts = |seed| RunOptions {
        steps: 8,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
        disturbances: WalkDisturbances {
            noise: 0.01,
            seed,
            push: None,
        },
        ..Default::default()
    };
    let a = run(&WalkParams::two_d(), &opts(3));
    let b = run(&WalkParams::two_d(), &opts(3));
    let c = run(&WalkParams::two_d(), &opts(4));
    assert_eq!(a.final_state, b.final_state);
    assert_eq!(a.steps.len(), b.steps.len());
    assert_ne!(a.final_state, c.final_state);
}

#[test]
fn the_push_start_stands_the_stance_foot_at_its_static_penetration() {
    // Every splay setpoint of either geometry (splay joint on the hip joint, or 0.05 m
    // outward, Table 2.1's hip link outside the torso) starts loaded: the first sample's
    // normal force is the weight (within 10 %) and the walker never falls freely over the
    // first 60 ms: the stance foot keeps over 30 % of the weight (the pendulum's own
    // unloading at the push start's speed takes it to ~39 % at every splay, the splay-0
    // start included; the old start, 12.8 mm above the floor at -0.2, gave 0).
    for offset in [0.0, 0.05] {
        let model = BipedConfig {
            splay_offset: offset,
            ..BipedConfig::default()
        };
        let weight = model.total_mass() * model.gravity;
        let biped = Biped::new(model).unwrap();
        for splay in [-0.3, -0.2, -0.1, 0.0, 0.1] {
            let mut p = WalkParams::three_d();
            p.splay = splay;
            let mut forces = Vec::new();
            let options = RunOptions {
                steps: 1,
                simulation: strider_biped::SimulationOptions::default().with_sample_dt(1e-3),
                ..Default::default()
            };
            walk_with(&biped, &p, &options, None, PlacementHook::none(), |s| {
                forces.push((s.t, s.feet[1].force.normal));
                if s.t > 0.06 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .unwrap();
            let (t0, f0) = forces[0];
            assert!(t0 < 1e-9, "first sample at {t0}");
            assert!(
                (f0 - weight).abs() < 0.1 * weight,
                "offset {offset}, splay {splay}: first normal force {f0} N vs weight {weight} N"
            );
            let low = forces.iter().map(|f| f.1).fold(f64::MAX, f64::min);
            assert!(
                low > 0.3 * weight,
                "offset {offset}, splay {splay}: stance force fell to {low} N in 60 ms"
            );
        }
    }
}
