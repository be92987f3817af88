//! The stiff friction block: a 0.3 kg block pressed onto the Hunt–Crossley floor, sliding
//! at 0.5 m/s, stopped by the regularized Stribeck friction law.

mod common;

use common::*;
use nalgebra::DVector;
use strider_stiff::{integrate, no_observer, Method, Options, Stop};

const V0: f64 = 0.5;
const T_END: f64 = 0.05;

/// Stopping distance from the 1-D law m v' = −F_N φ(v), by classical RK4 with tiny fixed
/// steps (h = 1e-7 s, hλ ≈ 0.01 for the stick-phase eigenvalue λ ≈ 9e4 /s).
fn distance_rk4(g_eff: f64) -> f64 {
    let f = |v: f64| -g_eff * phi(v);
    let h = 1e-7;
    let (mut x, mut v) = (0.0, V0);
    for _ in 0..(T_END / h).round() as usize {
        let k1 = f(v);
        let k2 = f(v + 0.5 * h * k1);
        let k3 = f(v + 0.5 * h * k2);
        let k4 = f(v + h * k3);
        x += h / 6.0 * (v + 2.0 * (v + 0.5 * h * k1) + 2.0 * (v + 0.5 * h * k2) + (v + h * k3));
        v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    x
}

/// The same distance as a quadrature in v: x = ∫ v dt = (1/g_eff) ∫_0^{v0} v/φ(v) dv
/// (composite Simpson, 2·10⁵ panels of 2.5 µm/s, fine against v_sl = 1 mm/s).
fn distance_quadrature(g_eff: f64) -> f64 {
    let n = 200_000;
    let h = V0 / n as f64;
    let g = |v: f64| 1.0 / phi_over_s(v);
    let mut s = g(0.0) + g(V0);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(i as f64 * h);
    }
    s * h / 3.0 / g_eff
}

fn simulate(method: Method, rtol: f64) -> (f64, DVector<f64>, strider_stiff::Stats) {
    let mut block = FrictionBlock::new();
    let y0 = block.y0(V0);
    let opts = Options {
        method,
        rtol,
        atol: rtol * 1e-3,
        ..Options::default()
    };
    let res = integrate(&mut block, 0.0, &y0, T_END, &opts, no_observer).unwrap();
    assert!(matches!(res.stop, Stop::End { .. }), "{:?}", res.stop);
    let y = res.y().clone();
    ((y[0] * y[0] + y[1] * y[1]).sqrt(), y, res.stats)
}

#[test]
fn stopping_distance_matches_coulomb_and_the_1d_law() {
    let block = FrictionBlock::new();
    let g_eff = block.weight() / block.m;
    let d_rk4 = distance_rk4(g_eff);
    let d_quad = distance_quadrature(g_eff);
    let d_coulomb = V0 * V0 / (2.0 * MU_C * g_eff);
    let mu_eff = V0 * V0 / (2.0 * g_eff * d_quad);
    eprintln!("RK4 {d_rk4:.9e}  quadrature {d_quad:.9e}  Coulomb(mu_c) {d_coulomb:.6e}  mu_eff {mu_eff:.4}");
    // The two independent references agree.
    assert!(
        (d_rk4 / d_quad - 1.0).abs() < 1e-8,
        "rk4 {d_rk4} vs quadrature {d_quad}"
    );
    // Coulomb estimate within a few percent, μ_eff between μ_c and μ_st (+ the viscous part).
    assert!(
        (d_quad / d_coulomb - 1.0).abs() < 0.05,
        "{d_quad} vs Coulomb {d_coulomb}"
    );
    assert!(
        mu_eff > MU_C && mu_eff < MU_ST + MU_V * V0,
        "mu_eff = {mu_eff}"
    );

    for method in Method::ALL {
        let (d, y, stats) = simulate(method, 1e-6);
        let rel = (d / d_quad - 1.0).abs();
        eprintln!("{method:?} rtol 1e-6: distance {d:.9e} (rel. error {rel:.2e}), {stats:?}");
        assert!(rel < 1e-4, "{method:?}: {d} vs {d_quad}");
        // It has stopped, and the vertical stayed at equilibrium.
        assert!(
            (y[3] * y[3] + y[4] * y[4]).sqrt() < 1e-6,
            "still sliding: {y}"
        );
        assert!((y[2] + block.weight() / K).abs() < 1e-9);
        // Stiff: explicit methods would need h ≲ 3e-5 s, i.e. > 1500 steps.
        assert!(stats.steps < 400, "{method:?} took {} steps", stats.steps);
    }
}

#[test]
fn stopping_distance_converges_as_the_tolerance_tightens() {
    let block = FrictionBlock::new();
    let d_ref = distance_quadrature(block.weight() / block.m);
    for method in Method::ALL {
        let tols: Vec<f64> = (3..=10).map(|k| 10f64.powi(-k)).collect();
        let runs: Vec<(f64, usize)> = tols
            .iter()
            .map(|&tol| {
                let (d, _, stats) = simulate(method, tol);
                ((d / d_ref - 1.0).abs(), stats.steps)
            })
            .collect();
        let errs: Vec<f64> = runs.iter().map(|r| r.0).collect();
        let log_steps: Vec<f64> = runs.iter().map(|r| (r.1 as f64).log10()).collect();
        let log_tol: Vec<f64> = tols.iter().map(|t| t.log10()).collect();
        let log_err: Vec<f64> = errs.iter().map(|e| e.max(1e-16).log10()).collect();
        let slope = fit_slope(&log_tol, &log_err);
        let order = -fit_slope(&log_steps, &log_err);
        let errs_s: Vec<String> = runs
            .iter()
            .map(|(e, n)| format!("{e:.2e} ({n} steps)"))
            .collect();
        eprintln!(
            "{method:?}: rel. errors {errs_s:?} for tol 1e-3..1e-10;\n  d log(err)/d log(tol) = {slope:.2}, \
             observed order -d log(err)/d log(steps) = {order:.2}"
        );
        assert!(
            errs[errs.len() - 1] < 1e-7,
            "{method:?}: tightest tolerance still off by {:e}",
            errs[errs.len() - 1]
        );
        assert!(
            errs[errs.len() - 1] < 1e-3 * errs[0],
            "{method:?}: no convergence {errs:?}"
        );
        assert!(slope > 0.4, "{method:?}: slope {slope}");
        assert!(order > 1.5, "{method:?}: observed order {order}");
    }
}

/// Least-squares slope of y against x.
fn fit_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    x.iter()
        .zip(y)
        .map(|(a, b)| (a - mx) * (b - my))
        .sum::<f64>()
        / x.iter().map(|a| (a - mx).powi(2)).sum::<f64>()
}
