//! Radau5 on the 29-dimensional contact stand-in (`common::Chain`: a truss on two sticking
//! feet with the regularized friction law): agreement with RODAS4 and a tight reference,
//! Jacobian reuse and the predictive controller changing the cost, not the result.

mod common;

use common::*;
use strider_stiff::{integrate, no_observer, Integration, Method, Options, Stop};

const T_END: f64 = 0.3;

fn run(method: Method, rtol: f64, tweak: impl Fn(&mut Options)) -> Integration {
    let mut sys = Chain::new(ChainJacobian::Analytic);
    let y0 = sys.y0();
    let mut opts = Options {
        method,
        rtol,
        atol: rtol * 1e-2,
        ..Options::default()
    };
    tweak(&mut opts);
    let res = integrate(&mut sys, 0.0, &y0, T_END, &opts, no_observer).unwrap();
    assert!(matches!(res.stop, Stop::End { .. }), "{:?}", res.stop);
    res
}

fn diff(a: &Integration, b: &Integration) -> f64 {
    (a.y() - b.y()).amax()
}

#[test]
fn radau5_rodas4_and_a_tight_reference_agree() {
    let reference = run(Method::Radau5, 1e-12, |_| {});
    let rodas_ref = run(Method::Rodas4, 1e-11, |_| {});
    assert!(
        diff(&reference, &rodas_ref) < 1e-8,
        "{:e}",
        diff(&reference, &rodas_ref)
    );
    let mut prev = f64::INFINITY;
    for k in 5..=10 {
        let rtol = 10f64.powi(-k);
        let e = diff(&run(Method::Radau5, rtol, |_| {}), &reference);
        // Within a small multiple of the tolerance, shrinking with it.
        assert!(e < 100.0 * rtol, "rtol {rtol:e}: error {e:e}");
        assert!(e < prev * 1.5, "rtol {rtol:e}: error {e:e} after {prev:e}");
        prev = e;
    }
}

#[test]
fn radau5_takes_fewer_steps_than_rodas4_at_tight_tolerances() {
    for rtol in [1e-8, 1e-10] {
        let r5 = run(Method::Radau5, rtol, |_| {});
        let r4 = run(Method::Rodas4, rtol, |_| {});
        eprintln!(
            "rtol {rtol:e}: Radau5 {} steps, RODAS4 {} steps",
            r5.stats.steps, r4.stats.steps
        );
        assert!(r5.stats.steps < r4.stats.steps);
    }
}

#[test]
fn jacobian_reuse_and_the_predictive_controller_change_the_cost_not_the_result() {
    let rtol = 1e-8;
    let reference = run(Method::Radau5, 1e-12, |_| {});
    let default = run(Method::Radau5, rtol, |_| {});
    let every_step = run(Method::Radau5, rtol, |o| o.jacobian_reuse_rate = -1.0);
    let classical = run(Method::Radau5, rtol, |o| o.predictive = false);
    // A Jacobian at every step (no reuse) costs more Jacobians.
    assert!(every_step.stats.jac_evals >= every_step.stats.steps);
    assert!(default.stats.jac_evals < default.stats.steps / 2);
    for (name, r) in [
        ("reuse", &default),
        ("every step", &every_step),
        ("classical", &classical),
    ] {
        let e = diff(r, &reference);
        eprintln!(
            "{name}: error {e:.2e}, {} steps, {} Jacobians, {} LU",
            r.stats.steps, r.stats.jac_evals, r.stats.lu_factorizations
        );
        assert!(e < 100.0 * rtol, "{name}: error {e:e}");
    }
    assert!(diff(&default, &every_step) < 100.0 * rtol);
}
