//! The periodic-gait finder on the 2D gait: convergence, the mirrored translation's
//! multiplier, and the multipliers' prediction of a perturbation's decay.

use strider_biped::{Biped, BipedConfig};
use strider_gait::{find_gait, GaitOptions};
use strider_walk::section::{from_map, to_map};
use strider_walk::{GaitState, SectionEvent, WalkParams};

#[test]
fn periodic_gait_converges_and_its_multipliers_predict_the_decay_of_a_perturbation() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::two_d();
    let opts = GaitOptions {
        eps: 3e-5,
        tol: 1e-7,
        simulation: strider_biped::SimulationOptions::default().with_rtol(1e-8),
        ..GaitOptions::default()
    };
    let map = opts.step_map(&biped, &params);
    let guess = map.guess_from_walk(14).unwrap();
    let g = find_gait(&biped, &params, &guess, &opts).unwrap();
    assert!(g.residual < 1e-7, "residual {}", g.residual);
    // The sideways translation is mirrored every step: a multiplier of -1.
    let m0 = g.multipliers[0];
    assert!(
        (m0[0] + 1.0).abs() < 1e-3 && m0[1].abs() < 1e-3,
        "{:?}",
        g.multipliers
    );
    let rho = g.multipliers[1][0].hypot(g.multipliers[1][1]);
    assert!(rho < 0.9, "the gait is stable: {rho}");
    // A small perturbation (not along the sideways translation) evolves as the Jacobian
    // says: three steps of the map against J^3 dx.
    let r0 = to_map(&g.state.y);
    let mut dx =
        nalgebra::DVector::from_fn(r0.len(), |i, _| ((i * 7 + 3) % 11) as f64 / 11.0 - 0.5);
    dx[0] = 0.0;
    dx *= 1e-4 / dx.amax();
    let mut state = GaitState {
        y: from_map(&(&r0 + &dx)),
        ..g.state.clone()
    };
    for _ in 0..3 {
        state = map.step(&state, SectionEvent::Touchdown).unwrap().0;
    }
    let actual = to_map(&state.y) - &r0;
    let predicted = &g.jacobian * &g.jacobian * &g.jacobian * &dx;
    let err = (&actual - &predicted).amax() / predicted.amax();
    assert!(
        err < 0.1,
        "simulated {:.3e} vs linear {:.3e} (relative difference {err:.3})",
        actual.amax(),
        predicted.amax()
    );
}

#[test]
fn newton_out_of_iterations_is_an_error_naming_the_residual_not_a_gait() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::two_d();
    let opts = GaitOptions {
        max_iter: 0,
        ..GaitOptions::default()
    };
    let map = opts.step_map(&biped, &params);
    let guess = map.guess_from_walk(6).unwrap();
    // The guess's own residual, from one step of the map.
    let (next, _) = map.step(&guess, SectionEvent::Touchdown).unwrap();
    let own = (opts.section.coords(&next.y) - opts.section.coords(&guess.y)).amax();
    assert!(own > opts.tol, "a 6-step walk is not yet periodic: {own:e}");
    match find_gait(&biped, &params, &guess, &opts) {
        Err(strider_gait::GaitError::NotConverged {
            residual,
            tol,
            iterations,
        }) => {
            assert_eq!(iterations, 0);
            assert_eq!(tol, opts.tol);
            assert!(
                (residual - own).abs() <= 1e-12 * own.max(1.0),
                "{residual:e} vs {own:e}"
            );
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}
