//! Costs of the integrator's pieces on the biped, and the scenarios under each Jacobian
//! kind and method: `cargo run --release -p strider-biped --example integrator_cost`.
//!
//! Prints the time of one right-hand side, one analytic Jacobian and one forward-difference
//! Jacobian (29 right-hand sides) at a loaded standing state, then wall time, steps and
//! right-hand sides of the `stand` (10 s) and `passive-fall` scenarios for RODAS4 and
//! ROS34PW2 with either Jacobian.
use std::ops::ControlFlow;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use strider_biped::jacobian::JacobianWorkspace;
use strider_biped::scenarios::Scenario;
use strider_biped::sim::{JacobianKind, Simulation, SimulationOptions};
use strider_biped::{Biped, BipedConfig, Workspace, NQ, NV};
use strider_stiff::Method;

/// Mean time of `f` in microseconds (best of 5 batches).
fn time_us<F: FnMut()>(mut f: F) -> f64 {
    let n = 2000;
    (0..5)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..n {
                f();
            }
            t0.elapsed().as_secs_f64() / n as f64 * 1e6
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let biped = Biped::new(BipedConfig::default()).expect("default model");
    let (q, mut v, mode) = biped.scenario(Scenario::Stand);
    for (i, x) in v.iter_mut().enumerate() {
        *x = 0.01 * (i as f64 - 6.0);
    }
    let mut y = q.clone();
    y.extend(&v);
    let mut ws = Workspace::new(&biped);
    let mut f = vec![0.0; NQ + NV];
    let rhs = time_us(|| biped.rhs(&mut ws, &mode, &y, &mut f, None));
    let mut jw = JacobianWorkspace::new(&biped);
    let mut jac = DMatrix::zeros(NQ + NV, NQ + NV);
    let analytic = time_us(|| {
        let _ = biped.analytic_jacobian(&mut ws, &mut jw, &mode, &y, &f, None, &mut jac);
    });
    let mut yp = DVector::from_column_slice(&y);
    let mut fp = vec![0.0; NQ + NV];
    let fd = time_us(|| {
        for k in 0..NQ + NV {
            let d = f64::EPSILON.sqrt() * yp[k].abs().max(1.0);
            yp[k] += d;
            biped.rhs(&mut ws, &mode, yp.as_slice(), &mut fp, None);
            yp[k] = y[k];
        }
    });
    println!("rhs {rhs:.2} us, analytic Jacobian {analytic:.2} us, FD Jacobian {fd:.2} us");
    for scenario in [Scenario::Stand, Scenario::PassiveFall] {
        for (method, kind) in [
            (Method::Rodas4, JacobianKind::Analytic),
            (Method::Rodas4, JacobianKind::FiniteDifference),
            (Method::Ros34pw2, JacobianKind::Analytic),
            (Method::Ros34pw2, JacobianKind::FiniteDifference),
        ] {
            let (q, v, mode) = biped.scenario(scenario);
            let settings = SimulationOptions {
                method: method.into(),
                jacobian: kind,
                ..Default::default()
            };
            let mut sim =
                Simulation::new(biped.clone(), &q, &v, mode, &settings).expect("scenario state");
            let t0 = Instant::now();
            let _ = sim.advance(scenario.default_duration(), |_| ControlFlow::Continue(()));
            let wall = t0.elapsed().as_secs_f64();
            let s = sim.stats;
            println!(
                "{:>12} {method:?} {kind:?}: {:.3} s simulated in {wall:.4} s ({:.0}x), {} steps, {} rejected, {} rhs, {} Jacobians",
                scenario.name(),
                sim.t,
                sim.t / wall,
                s.steps,
                s.rejected,
                s.rhs_evaluations,
                s.jacobians
            );
        }
    }
}
