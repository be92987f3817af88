//! The §4.2.6 analyses: a turn by a commanded angle, walking a circle, the slowest gait and
//! a slow-down to standing still.

use strider_control::stand::{slow_down_to_standing, StandSpec};
use strider_control::turn::{controlled_turn, TurnSpec};
use strider_control::*;
use strider_simple::*;

fn straight() -> LimitCycle {
    find_cycle(
        &SimpleWalker::default(),
        [-0.3, 0.05],
        SpeedSpec::HipRate(1.2),
        &CycleOptions::default(),
    )
    .unwrap()
}

/// The walker turns its direction of travel by the commanded 90 degrees and walks on straight:
/// in 8 steps under the predictive symmetry controller (it sees the yaw), in 30 under the
/// linear rule; 4 steps are too abrupt for either.
#[test]
fn a_commanded_90_degree_turn_changes_the_heading_and_keeps_walking() {
    let c = straight();
    let tw = TurningWalker {
        walker: SimpleWalker::default(),
    };
    let run = |n: usize, linear: bool| {
        let mut ctrl: Box<dyn Controller<4>> = if linear {
            Box::new(Symmetry::linear(tw, c.u_star[0], DEFAULT_LINEAR_GAIN))
        } else {
            Box::new(Symmetry::predictive(
                tw,
                c.u_star[0],
                sweep::sweep_stride_options(),
            ))
        };
        let spec = TurnSpec {
            angle: std::f64::consts::FRAC_PI_2,
            turn_steps: n,
            before: 4,
            after: 30,
        };
        controlled_turn(&tw, &c, ctrl.as_mut(), &spec, None).unwrap()
    };
    let tol = 1e-3_f64.to_radians();
    for (n, linear) in [(8, false), (30, true)] {
        let r = run(n, linear);
        assert!(r.succeeded(tol), "{n} steps, linear {linear}: {r:?}");
        assert_eq!(r.steps.len(), 4 + n + 30);
        assert!((r.heading_change - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // Travelling along the new heading: x no longer grows, y does.
        let (a, b) = (r.steps[r.steps.len() - 3], r.steps[r.steps.len() - 1]);
        assert!((b.stance_foot[0] - a.stance_foot[0]).abs() < 1e-6);
        assert!(b.stance_foot[1] - a.stance_foot[1] > 1.0);
    }
    assert!(run(4, false).outcome.fell.is_some());
    assert!(run(8, true).outcome.fell.is_some());
}

/// A circle gait turns the heading by 2 yaw every two steps, its footprints lie on circles
/// of radius about (step length) / yaw, and it is not symmetric at mid-stance.
#[test]
fn circle_gaits_walk_a_circle() {
    let w = SimpleWalker::default();
    for yaw in [0.05, 0.1] {
        let g = circle_gait(&w, [-0.3, 0.05], yaw, 1.2, &CycleOptions::default()).unwrap();
        assert!(g.residual < 1e-11);
        let r = 0.5 * (g.foot_radii[0] + g.foot_radii[1]);
        let step = 2.0 * 0.05f64.cos() * 0.3f64.sin();
        assert!((r * yaw / step - 1.0).abs() < 0.02, "yaw {yaw}: radius {r}");
        // The inner (left) footprints are closer to the centre.
        assert!(g.foot_radii[0] < g.foot_radii[1]);
        assert!(g.midstance_splay_rates[0].abs() > 0.1 * yaw);
        // Walk six steps of it: the heading turns by 6 yaw and the state repeats every two.
        let tw = TurningWalker { walker: w };
        let mut world = World::default();
        let mut x = g.x_star;
        let o = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
        for k in 0..6 {
            let u = [-0.3, 0.05, if k % 2 == 0 { yaw } else { -yaw }];
            let imp = tw.step(&x, &u, &o).unwrap();
            world.advance(&tw, &imp.x_minus, &u);
            x = imp.x_plus;
        }
        assert!((world.heading - 6.0 * yaw).abs() < 1e-12);
        assert!((0..4).all(|i| (x[i] - g.x_star[i]).abs() < 1e-9));
    }
}

/// The slowest gait just passes the top: almost no kinetic energy left at mid-stance, a
/// step of seconds, and a lateral eigenvalue in the thousands.
#[test]
fn the_slowest_gait_creeps_over_the_top() {
    let w = SimpleWalker::default();
    let g = slowest_gait(&w, [-0.3, 0.05], 1.2, 1e-5, &CycleOptions::default()).unwrap();
    assert!(g.midstance_hip_rate < 0.02, "{}", g.midstance_hip_rate);
    assert!(
        g.cycle.step_time > 2.5 && g.cycle.speed < 0.25,
        "{:?}",
        g.cycle
    );
    assert!(g.cycle.lambda.0 < -1000.0);
    assert!(g.cycle.x_star[1] < g.estimate && g.cycle.x_star[1] > 0.95 * g.estimate);
}

/// A few steps with a weaker push-off, then the capture step: the walker comes to rest over
/// its foot and stays within 1 cm/s of it for seconds.
#[test]
fn a_controlled_slow_down_ends_standing() {
    let r = slow_down_to_standing(
        &SimpleWalker::default(),
        &straight(),
        &StandSpec {
            push_off_factor: 0.9,
            max_steps: 40,
            hold: 6.0,
        },
    )
    .unwrap();
    assert!(!r.slow_steps.is_empty());
    assert!(r.slow_steps.windows(2).all(|p| p[1].energy < p[0].energy));
    assert!(r.capture.residual[0].abs() < 1e-10 && r.capture.residual[1].abs() < 1e-10);
    assert!(
        r.min_speed < 1e-4 && r.time_still > 3.0,
        "{} {}",
        r.min_speed,
        r.time_still
    );
    assert!(StandSpec {
        push_off_factor: 1.5,
        max_steps: 10,
        hold: 1.0
    }
    .validated()
    .is_err());
}
