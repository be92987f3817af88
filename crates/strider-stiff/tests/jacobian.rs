//! The public finite-difference Jacobian against analytic ones.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use strider_stiff::{finite_difference_jacobian, StiffSystem};

fn compare(sys: &mut impl StiffSystem, y: &DVector<f64>, fd_scale: f64, tol: f64) {
    let n = sys.dim();
    let mut f = DVector::zeros(n);
    sys.rhs(0.0, y, &mut f);
    let mut ja = DMatrix::zeros(n, n);
    assert!(sys.jacobian(0.0, y, &f, &mut ja));
    let mut jf = DMatrix::zeros(n, n);
    finite_difference_jacobian(sys, 0.0, y, &f, fd_scale, &mut jf);
    let scale = ja.amax();
    let worst = (&ja - &jf).amax() / scale;
    assert!(worst < tol, "max |J_analytic − J_fd| / max|J| = {worst:e}");
}

#[test]
fn chain_analytic_jacobian_matches_finite_differences() {
    let mut c = Chain::new(ChainJacobian::Analytic);
    let mut y = c.y0();
    compare(&mut c, &y, 1.0, 1e-6);
    // A perturbed, moving state (springs stretched, feet slipping and penetrating).
    for i in 0..29 {
        y[i] += 1e-3 * ((i * 7 % 11) as f64 - 5.0) * if i >= 14 { 10.0 } else { 1.0 };
    }
    compare(&mut c, &y, 1.0, 1e-6);
}

#[test]
fn robertson_and_van_der_pol() {
    let y = DVector::from_vec(vec![0.9, 3e-5, 0.1]);
    // y2 ~ 3e-5: the default increment floor (1) gives δ = 1.5e-8, too coarse for the 3e7·y2² term; a floor matched to the scale of y2 is accurate.
    compare(&mut Robertson, &y, 1e-8, 1e-6);
    let mut f = DVector::zeros(3);
    Robertson.rhs(0.0, &y, &mut f);
    let mut ja = DMatrix::zeros(3, 3);
    let mut jf = DMatrix::zeros(3, 3);
    Robertson.jacobian(0.0, &y, &f, &mut ja);
    finite_difference_jacobian(&mut Robertson, 0.0, &y, &f, 1.0, &mut jf);
    assert!(
        (&ja - &jf).amax() / ja.amax() > 1e-5,
        "the increment floor has a visible effect"
    );
    compare(
        &mut VanDerPol { mu: 1e3 },
        &DVector::from_vec(vec![1.5, -0.7]),
        1.0,
        1e-6,
    );
}
