//! Observed order of convergence in fixed-step mode on a smooth non-autonomous
//! nonlinear problem with a known solution.

use std::ops::ControlFlow;

use nalgebra::{DMatrix, DVector};
use strider_stiff::{integrate, no_observer, Method, Options, StiffSystem, Stop};

/// y1' = −2 t y1² (y1 = 1/(1+t²)), y2' = y1 y2 (y2 = exp(atan t)),
/// y3' = y3 (1 − y3) (logistic, y3 = 1/(1 + 3 e^{−t}) from 1/4).
struct Smooth {
    /// Jacobian handed to the integrator: exact (1), scaled (≠ 1: wrong on purpose), or
    /// finite differences (`None`).
    jac_factor: Option<f64>,
}

fn exact(t: f64) -> DVector<f64> {
    DVector::from_vec(vec![
        1.0 / (1.0 + t * t),
        t.atan().exp(),
        1.0 / (1.0 + 3.0 * (-t).exp()),
    ])
}

impl StiffSystem for Smooth {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy[0] = -2.0 * t * y[0] * y[0];
        dy[1] = y[0] * y[1];
        dy[2] = y[2] * (1.0 - y[2]);
    }
    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        _f: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        let Some(s) = self.jac_factor else {
            return false;
        };
        j.fill(0.0);
        j[(0, 0)] = -4.0 * t * y[0];
        j[(1, 0)] = y[1];
        j[(1, 1)] = y[0];
        j[(2, 2)] = 1.0 - 2.0 * y[2];
        *j *= s;
        true
    }
}

fn fixed_step(method: Method, n: usize, age: usize) -> Options {
    // Fixed-step mode; the tight tolerances only scale Radau5's Newton test.
    Options {
        method,
        rtol: 1e-14,
        atol: 1e-14,
        fixed_step: Some(1.0 / n as f64),
        jacobian_max_age: age,
        // Newton to round-off at large fixed steps (Radau5 only).
        newton_max_iter: 40,
        ..Options::default()
    }
}

/// Global error at t = 1 and max dense-output error at the step midpoints.
fn errors(method: Method, jac_factor: Option<f64>, age: usize, n: usize) -> (f64, f64) {
    let mut sys = Smooth { jac_factor };
    let opts = fixed_step(method, n, age);
    let mut dense_err: f64 = 0.0;
    let mut y = DVector::zeros(3);
    let res = integrate(&mut sys, 0.0, &exact(0.0), 1.0, &opts, |s| {
        let tm = 0.5 * (s.t0() + s.t1());
        s.eval(tm, &mut y);
        dense_err = dense_err.max((&y - exact(tm)).amax());
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(matches!(res.stop, Stop::End { .. }), "{:?}", res.stop);
    assert_eq!(
        res.stats.steps, n,
        "fixed-step mode must take exactly n steps"
    );
    assert_eq!(res.stats.rejected, 0);
    ((res.y() - exact(1.0)).amax(), dense_err)
}

fn observed_orders(method: Method, jac_factor: Option<f64>, age: usize) -> (Vec<f64>, Vec<f64>) {
    // Radau5's errors reach round-off sooner.
    let ns: &[usize] = if method == Method::Radau5 {
        &[4, 8, 16, 32]
    } else {
        &[8, 16, 32, 64, 128]
    };
    let errs: Vec<(f64, f64)> = ns
        .iter()
        .map(|&n| errors(method, jac_factor, age, n))
        .collect();
    let ord = |a: f64, b: f64| (a / b).log2();
    let p: Vec<f64> = errs.windows(2).map(|w| ord(w[0].0, w[1].0)).collect();
    let pd: Vec<f64> = errs.windows(2).map(|w| ord(w[0].1, w[1].1)).collect();
    eprintln!(
        "{method:?} J×{jac_factor:?} age {age}: errors {errs:?}\n  orders {p:.3?}, dense {pd:.3?}"
    );
    (p, pd)
}

fn last(v: &[f64]) -> f64 {
    *v.last().unwrap()
}

#[test]
fn rodas4_is_fourth_order() {
    let (p, pd) = observed_orders(Method::Rodas4, Some(1.0), 1);
    assert!((last(&p) - 4.0).abs() < 0.3, "RODAS4 observed order {p:?}");
    // Own dense output is of order 3 (local error O(h⁴)): observed ≥ 3.7 at midpoints.
    assert!(last(&pd) > 3.7, "RODAS4 dense order {pd:?}");
}

#[test]
fn radau5_is_fifth_order_with_the_exact_or_a_differenced_jacobian() {
    for jac in [Some(1.0), None] {
        let (p, pd) = observed_orders(Method::Radau5, jac, 1);
        assert!(
            (last(&p) - 5.0).abs() < 0.4,
            "Radau5 J {jac:?}: order {p:?}"
        );
        // The collocation polynomial is a cubic: local error O(h⁴) between the nodes.
        assert!(last(&pd) > 3.7, "Radau5 dense order {pd:?}");
    }
}

#[test]
fn radau5_keeps_order_five_with_a_wrong_jacobian() {
    // Newton converges (more slowly) with a scaled Jacobian; the solution of the
    // collocation system, and so the order, does not depend on it.
    let (p, _) = observed_orders(Method::Radau5, Some(0.7), 1);
    assert!((last(&p) - 5.0).abs() < 0.4, "Radau5 J×0.7: order {p:?}");
}

#[test]
fn ros34pw2_is_third_order() {
    let (p, pd) = observed_orders(Method::Ros34pw2, Some(1.0), 1);
    assert!(
        (last(&p) - 3.0).abs() < 0.3,
        "ROS34PW2 observed order {p:?}"
    );
    assert!(last(&pd) > 2.7, "ROS34PW2 dense order {pd:?}");
}

#[test]
fn ros34pw2_keeps_order_three_with_a_wrong_jacobian() {
    // The W-method property: order conditions hold for any matrix in place of J.
    // Scaled Jacobians formed at every step, and the exact Jacobian (with ∂f/∂t) of t = 0
    // frozen for the whole run.
    for (s, age) in [(0.0, 1), (0.5, 1), (2.0, 1), (1.0, usize::MAX)] {
        let (p, _) = observed_orders(Method::Ros34pw2, Some(s), age);
        assert!(
            (last(&p) - 3.0).abs() < 0.3,
            "ROS34PW2 with J×{s}, age {age}: order {p:?}"
        );
    }
}

#[test]
fn rodas4_loses_order_with_a_wrong_jacobian() {
    // Counter-check that the order test can fail: RODAS4 is not a W-method.
    let (p, _) = observed_orders(Method::Rodas4, Some(0.5), 1);
    assert!(
        last(&p) < 3.5,
        "RODAS4 with J×0.5 should drop order, got {p:?}"
    );
}

#[test]
fn finite_difference_jacobian_keeps_order() {
    let (p, _) = observed_orders(Method::Rodas4, None, 1);
    assert!(
        (last(&p) - 4.0).abs() < 0.3,
        "RODAS4 + FD Jacobian: order {p:?}"
    );
}

#[test]
fn tolerance_sweep_converges() {
    // Adaptive mode: the error follows the tolerance (roughly proportionally).
    for method in Method::ALL {
        let mut prev = f64::INFINITY;
        for k in 4..=9 {
            let tol = 10f64.powi(-k);
            let opts = Options {
                method,
                rtol: tol,
                atol: tol,
                ..Options::default()
            };
            let res = integrate(
                &mut Smooth {
                    jac_factor: Some(1.0),
                },
                0.0,
                &exact(0.0),
                1.0,
                &opts,
                no_observer,
            )
            .unwrap();
            let e = (res.y() - exact(1.0)).amax();
            assert!(e < 30.0 * tol, "{method:?} tol {tol:e}: error {e:e}");
            assert!(
                e < prev * 1.5,
                "{method:?}: error does not decrease with the tolerance"
            );
            prev = e;
        }
    }
}

/// Prothero–Robinson: y' = λ (y − g(t)) + g'(t), y = g = sin(t) + 2, with λ = −1e6, the
/// stiff model of a fast mode (a contact, a stiff hold) slaved to a slow trajectory.
struct ProtheroRobinson;

impl StiffSystem for ProtheroRobinson {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy[0] = -1e6 * (y[0] - t.sin() - 2.0) + t.cos();
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &DVector<f64>,
        _f: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        j[(0, 0)] = -1e6;
        true
    }
}

fn pr_error(method: Method, n: usize) -> f64 {
    let y0 = DVector::from_element(1, 2.0);
    let res = integrate(
        &mut ProtheroRobinson,
        0.0,
        &y0,
        1.0,
        &fixed_step(method, n, 1),
        no_observer,
    )
    .unwrap();
    assert_eq!(res.stats.steps, n);
    (res.y()[0] - 1f64.sin() - 2.0).abs()
}

#[test]
fn stiff_order_radau5_keeps_it_where_the_rosenbrock_methods_lose_it() {
    // h λ from −1.25e5 to −8e3: the stiff regime of the biped's contacts and holds.
    let ns = [8usize, 16, 32, 64, 128];
    let order = |m: Method| {
        let e: Vec<f64> = ns.iter().map(|&n| pr_error(m, n)).collect();
        let p: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("Prothero-Robinson {m:?}: errors {e:.3?}, orders {p:.2?}");
        (e, p)
    };
    let (e_radau, p_radau) = order(Method::Radau5);
    let (e_rodas, _) = order(Method::Rodas4);
    let (e_ros, _) = order(Method::Ros34pw2);
    // Radau IIA: error O(h^(s+1)) / (h λ) in the stiff limit (stage order 3), so the
    // observed order is at least 3 and it is the most accurate at every step size.
    assert!(
        p_radau.iter().all(|p| *p > 2.7),
        "Radau5 orders {p_radau:?}"
    );
    for k in 0..ns.len() {
        assert!(e_radau[k] < e_rodas[k] && e_radau[k] < e_ros[k]);
    }
}
