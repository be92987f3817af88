//! Classical stiff test problems against published values and against an independent
//! implicit solver (Radau5 of the `differential-equations` crate at tight tolerance).

mod common;

use common::*;
use differential_equations::prelude::{ExplicitRungeKutta, ImplicitRungeKutta, Matrix, IVP, ODE};
use nalgebra::DVector;
use strider_stiff::{integrate, no_observer, Method, Options, Stop};

struct RobertsonArr;
impl ODE<f64, [f64; 3]> for RobertsonArr {
    fn diff(&self, _t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[2] = 3e7 * y[1] * y[1];
        dy[1] = -dy[0] - dy[2];
    }
    fn jacobian(&self, _t: f64, y: &[f64; 3], j: &mut Matrix<f64>) {
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y[2];
        j[(0, 2)] = 1e4 * y[1];
        j[(2, 0)] = 0.0;
        j[(2, 1)] = 6e7 * y[1];
        j[(2, 2)] = 0.0;
        for c in 0..3 {
            j[(1, c)] = -j[(0, c)] - j[(2, c)];
        }
    }
}

struct VdpArr(f64);
impl ODE<f64, [f64; 2]> for VdpArr {
    fn diff(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = self.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jacobian(&self, _t: f64, y: &[f64; 2], j: &mut Matrix<f64>) {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -2.0 * self.0 * y[0] * y[1] - 1.0;
        j[(1, 1)] = self.0 * (1.0 - y[0] * y[0]);
    }
}

/// Published values at t = 40 (Hairer & Wanner II, §IV.10, and their test set).
const ROBERTSON_T40: [f64; 3] = [
    0.715_827_068_719_3,
    0.918_553_476_452_9e-5,
    0.284_163_745_778_7,
];

#[test]
fn robertson_matches_published_values_in_few_steps() {
    let y0 = DVector::from_vec(vec![1.0, 0.0, 0.0]);
    // Independent reference: Radau5 at tight tolerance.
    let radau = IVP::ode(&RobertsonArr, 0.0, 40.0, [1.0, 0.0, 0.0])
        .method(ImplicitRungeKutta::radau5().rtol(1e-12).atol(1e-16))
        .solve()
        .unwrap();
    let yr = *radau.y.last().unwrap();
    for i in 0..3 {
        assert!(
            (yr[i] / ROBERTSON_T40[i] - 1.0).abs() < 1e-7,
            "Radau5 reference {yr:?}"
        );
    }
    for method in Method::ALL {
        for (jac_fd, label) in [(false, "analytic J"), (true, "FD J")] {
            let opts = Options {
                method,
                rtol: 1e-6,
                atol_vec: Some(vec![1e-8, 1e-12, 1e-8]),
                ..Options::default()
            };
            let res = if jac_fd {
                integrate(&mut FdOnly(Robertson), 0.0, &y0, 40.0, &opts, no_observer).unwrap()
            } else {
                integrate(&mut Robertson, 0.0, &y0, 40.0, &opts, no_observer).unwrap()
            };
            assert!(matches!(res.stop, Stop::End { .. }));
            let y = res.y();
            let rel: Vec<f64> = (0..3)
                .map(|i| (y[i] / ROBERTSON_T40[i] - 1.0).abs())
                .collect();
            eprintln!(
                "Robertson t=40 {method:?} {label}: rel. errors {rel:?}, {:?}",
                res.stats
            );
            assert!(rel.iter().all(|&r| r < 2e-4), "{method:?} {label}: {y}");
            assert!(
                res.stats.steps < 300,
                "{method:?}: {} steps",
                res.stats.steps
            );
        }
    }
    // An explicit method, for scale: DOPRI5 needs hundreds of times more steps.
    let dopri = IVP::ode(&RobertsonArr, 0.0, 40.0, [1.0, 0.0, 0.0])
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(1e-6)
                .atol(1e-8)
                .max_steps(10_000_000),
        )
        .solve()
        .unwrap();
    eprintln!("Robertson t=40 DOPRI5: {} steps", dopri.steps.total());
    assert!(dopri.steps.total() > 10_000);
}

#[test]
fn robertson_long_interval() {
    // The standard long run to t = 1e11: mass is conserved and the step count stays small.
    let y0 = DVector::from_vec(vec![1.0, 0.0, 0.0]);
    for method in Method::ALL {
        let opts = Options {
            method,
            rtol: 1e-6,
            atol_vec: Some(vec![1e-8, 1e-14, 1e-8]),
            ..Options::default()
        };
        let res = integrate(&mut Robertson, 0.0, &y0, 1e11, &opts, no_observer).unwrap();
        let y = res.y();
        eprintln!(
            "Robertson t=1e11 {method:?}: y {:?}, {:?}",
            y.as_slice(),
            res.stats
        );
        assert!(matches!(res.stop, Stop::End { .. }), "{:?}", res.stop);
        assert!((y.sum() - 1.0).abs() < 1e-10);
        // Published values at 1e11 (Hairer's test set): y1 = 2.083340149701e-8,
        // y2 = 8.333360770334e-14; the error is bounded by the absolute tolerance 1e-8.
        assert!((y[0] - 2.083_340_149_701e-8).abs() < 1.5e-8, "{y}");
        assert!(y[1] > 0.0 && y[1] < 2e-13, "{y}");
        assert!(
            res.stats.steps < 1500,
            "{method:?}: {} steps",
            res.stats.steps
        );
    }
}

#[test]
fn van_der_pol_mu_1000() {
    let mu = 1000.0;
    let t_end = 3000.0;
    let reference = IVP::ode(&VdpArr(mu), 0.0, t_end, [2.0, 0.0])
        .method(ImplicitRungeKutta::radau5().rtol(1e-12).atol(1e-12))
        .solve()
        .unwrap();
    let yr = *reference.y.last().unwrap();
    let y0 = DVector::from_vec(vec![2.0, 0.0]);
    // Our own method at much tighter tolerance agrees with Radau5.
    let tight = integrate(
        &mut VanDerPol { mu },
        0.0,
        &y0,
        t_end,
        &Options {
            method: Method::Rodas4,
            rtol: 1e-11,
            atol: 1e-11,
            ..Options::default()
        },
        no_observer,
    )
    .unwrap();
    eprintln!(
        "VdP reference Radau5 {yr:?} ({} steps), RODAS4 1e-11 {:?}",
        reference.steps.total(),
        tight.y().as_slice()
    );
    assert!((tight.y()[0] - yr[0]).abs() < 1e-6 && (tight.y()[1] / yr[1] - 1.0).abs() < 1e-5);
    for method in Method::ALL {
        let opts = Options {
            method,
            rtol: 1e-6,
            atol: 1e-6,
            ..Options::default()
        };
        let res = integrate(&mut VanDerPol { mu }, 0.0, &y0, t_end, &opts, no_observer).unwrap();
        let y = res.y();
        eprintln!(
            "VdP {method:?} rtol 1e-6: y {:?}, {:?}",
            y.as_slice(),
            res.stats
        );
        assert!((y[0] - yr[0]).abs() < 1e-3, "{method:?}: {y} vs {yr:?}");
        assert!(
            (y[1] / yr[1] - 1.0).abs() < 1e-2,
            "{method:?}: {y} vs {yr:?}"
        );
        assert!(
            res.stats.steps < 3000,
            "{method:?}: {} steps",
            res.stats.steps
        );
    }
}

/// Wraps a system and hides its analytic Jacobian (forces finite differences).
struct FdOnly<S>(S);
impl<S: strider_stiff::StiffSystem> strider_stiff::StiffSystem for FdOnly<S> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn is_autonomous(&self) -> bool {
        self.0.is_autonomous()
    }
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.0.rhs(t, y, dy)
    }
}
