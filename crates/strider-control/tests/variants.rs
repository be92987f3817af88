//! The §4.2.6 analyses: a turn by a commanded angle, walking a circle, the slowest gait and
//! a slow-down to standing still.

use strider_control::stand::{slow_down_to_standing, StandSpec};
use strider_control::turn::{controlled_turn, TurnSpec};
use strider_control::*;
use strider_simple::*;

/// The reference cycle (`u* = (-0.3, 0.05)`, `phi_hip_dot* = 1.2`) of a variant.
fn reference<W: Walker<N, 2>, const N: usize>(w: &W) -> LimitCycle<N, 2> {
    find_cycle(
        w,
        [-0.3, 0.05],
        SpeedSpec::HipRate(1.2),
        &CycleOptions::default(),
    )
    .unwrap()
}

fn straight() -> LimitCycle {
    reference(&SimpleWalker::default())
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

/// A small comparison on every variant: five controllers, every analysis present, and the
/// mid-stance symmetry holding where the physics is time-reversible (point, rolling feet)
/// and breaking where it is not (feet driven by a swing law, a damped torso).
#[test]
fn the_comparison_report_covers_every_variant() {
    use strider_control::study::{compare, CompareReport, CompareSpec};
    use strider_control::sweep::RegionSpec;
    let spec = CompareSpec {
        region: RegionSpec {
            grid: 3,
            dh: (-0.1, 0.1),
            ds: (-0.1, 0.1),
            steps: 12,
        },
        push_phases: vec![0.3],
        push_steps: 6,
        range_hip_rates: vec![1.2, 1.6],
        range_u2: vec![0.05],
        range_steps: 8,
        noise_sigmas: vec![0.005],
        noise_runs: 2,
        noise_steps: 8,
        survival_sigma: 0.005,
        eigen_hip_rates: vec![1.2],
        trace_steps: 4,
        ..CompareSpec::default()
    };
    let none = |_: &str, _: usize, _: usize| {};
    fn check<const N: usize, const M: usize>(r: CompareReport<N, M>, symmetric: bool) {
        assert_eq!(r.rows.len(), 5, "{}", r.model);
        let names: Vec<&str> = r.rows.iter().map(|r| r.controller.as_str()).collect();
        assert_eq!(
            names,
            ["open", "pole", "lqr", "symmetry", "symmetry-linear"]
        );
        for row in &r.rows {
            assert_eq!(row.region.cells.len(), 9);
            assert_eq!(row.push_outward.len(), 1);
            assert_eq!(row.noise[0].sigma, 0.005);
            assert_eq!(row.range_counts().0, 2, "{}: {}", r.model, row.controller);
        }
        // Open loop cannot hold a laterally unstable cycle; the predictive symmetry can.
        assert!(r.cycle.lambda.0.abs() > 1.0);
        assert_eq!(r.rows[0].region.settled(), 0, "{}", r.model);
        let sym = &r.rows[3].region;
        let walks = sym
            .cells
            .iter()
            .filter(|c| c.outcome.class() >= 1.0)
            .count();
        if symmetric {
            assert!(sym.settled() > 0, "{}", r.model);
        } else {
            // No cycle passes mid-stance without sideways rate: the controller that aims for
            // that walks on but settles on none.
            assert!(sym.settled() == 0 && walks >= 5, "{}", r.model);
        }
        assert_eq!(
            r.symmetry.symmetric, symmetric,
            "{}: {:?}",
            r.model, r.symmetry
        );
        assert_eq!(r.designs.len(), 2);
    }
    check(
        compare(&SimpleWalker::default(), &spec, None, &none).unwrap(),
        true,
    );
    check(
        compare(&ArcFeet::thesis_biped(), &spec, None, &none).unwrap(),
        true,
    );
    check(
        compare(&MassiveFeet::default(), &spec, None, &none).unwrap(),
        false,
    );
    check(
        compare(&Torso::default(), &spec, None, &none).unwrap(),
        false,
    );
    // Sizes are checked before anything runs.
    let e = compare(
        &SimpleWalker::default(),
        &CompareSpec {
            region: RegionSpec {
                grid: 1000,
                ..spec.region
            },
            ..spec.clone()
        },
        None,
        &none,
    )
    .unwrap_err();
    assert!(e.to_string().contains("region.grid"), "{e}");
}

/// Where the symmetry property breaks the linear rule has nothing to hold: on the torso walker
/// its closed loop (central differences of the controlled stride) has a mode above 1 for
/// every gain, aimed at 0 or at the reference cycle's mid-stance rate, while on the point
/// walker the documented gain contracts.
#[test]
fn the_linear_symmetry_rule_cannot_hold_the_torso() {
    let tight = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
    let rho = |w: &Torso, c: &LimitCycle<9, 2>, gain: f64, target: f64| {
        let mut s =
            AnyController::Symmetry(Symmetry::linear(*w, c.u_star[0], gain).with_target(target));
        spectral_radius_off_family(
            &closed_loop_jacobian(w, &c.x_star, &mut s, &tight, 1e-5).unwrap(),
        )
        .0
    };
    let w = Torso::default();
    let c = reference(&w);
    for gain in [1.0, 2.5, 3.5, 5.0] {
        for target in [0.0, c.midstance_splay_rate] {
            let r = rho(&w, &c, gain, target);
            assert!(r > 1.2, "gain {gain}, target {target}: rho {r}");
        }
    }
    let p = SimpleWalker::default();
    let mut s = AnyController::Symmetry(Symmetry::linear(p, -0.3, DEFAULT_LINEAR_GAIN));
    let j = closed_loop_jacobian(&p, &straight().x_star, &mut s, &tight, 1e-5).unwrap();
    assert!(spectral_radius_off_family(&j).0 < 0.6);
}

/// The passive kneed walker (`--model kneed`) in closed loop: the LQR designed on its exact
/// `A`, `B` (11 states, saltation at the knee strike and the heel strike) contracts the
/// controlled stride map measured independently by central differences (spectral radius off
/// the family < 1, and the two agree), and its cycles are not symmetric at mid-stance (so the
/// symmetry rule has no cycle to aim at).
#[test]
fn the_lqr_holds_the_passive_kneed_walker() {
    use strider_control::study::{symmetry_check, ControllerKind, ControllerSpec};
    let tight = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
    let w = KneedWalker::default();
    let c = reference(&w);
    assert!(c.lambda.0 < -1.0, "open loop {:?}", c.lambda);
    let (mut ctrl, design) = ControllerSpec::of(ControllerKind::Lqr)
        .build(&w, &c)
        .unwrap();
    let designed = design
        .unwrap()
        .closed_loop_eigenvalues
        .iter()
        .map(|e| e[0].hypot(e[1]))
        .filter(|&r| (r - 1.0).abs() > 1e-4)
        .fold(0.0, f64::max);
    let j = closed_loop_jacobian(&w, &c.x_star, &mut ctrl, &tight, 1e-5).unwrap();
    let (rho, neutral) = spectral_radius_off_family(&j);
    eprintln!("kneed LQR: closed-loop rho {rho:.6} (design {designed:.6}), {neutral} neutral");
    assert!(rho < 1.0 && neutral == 1, "rho {rho}, neutral {neutral}");
    assert!((rho - designed).abs() < 1e-4, "{rho} vs {designed}");
    let sym = symmetry_check(&w, -0.3, &[1.2], &[0.05]);
    eprintln!("kneed symmetry: {sym:?}");
    assert!(sym.cycles == 1 && !sym.symmetric, "{sym:?}");
}
