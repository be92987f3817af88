//! Stiff contact problems, side by side: this crate's RODAS4 and ROS34PW2 against the
//! `differential-equations` crate's Radau5, BDF, ESDIRK/Kvaerno and explicit DOPRI5/DOP853,
//! all at rtol 1e-6, atol 1e-8, with the error each reached against a tight reference.
//!
//! Prints a table (steps, RHS and Jacobian evaluations, error, wall time, real-time
//! factor), including a run where every RHS evaluation of the 29-dim chain costs 3 µs like
//! the biped's, then times the cheap-RHS runs with criterion.

#[path = "../tests/common/mod.rs"]
mod common;

use std::cell::Cell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use differential_equations::prelude::{
    BackwardDifferentiationFormula, DiagonallyImplicitRungeKutta, ExplicitRungeKutta,
    ImplicitRungeKutta, IVP, ODE,
};
use nalgebra::DVector;
use strider_stiff::{integrate, no_observer, Method, Options, StiffSystem, Stop};

const RTOL: f64 = 1e-6;
const ATOL: f64 = 1e-8;

/// Adapter: a slice RHS as a `differential-equations` ODE on `[f64; N]`, counting calls
/// (its finite-difference Jacobian calls `diff` too, so the count includes those).
struct De<'a, P, const N: usize> {
    p: &'a P,
    calls: Cell<usize>,
}

impl<P: SliceRhs, const N: usize> ODE<f64, [f64; N]> for De<'_, P, N> {
    fn diff(&self, _t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.calls.set(self.calls.get() + 1);
        self.p.eval(y, dy);
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Solver {
    Rodas4,
    Ros34pw2,
    /// ROS34PW2 with the cheap contact-only Jacobian (chain only).
    Ros34pw2Contact,
    /// With the exact analytic Jacobian (chain only).
    Rodas4Analytic,
    /// With the exact analytic Jacobian (chain only).
    Ros34pw2Analytic,
    Radau5,
    Bdf,
    Kvaerno423,
    Esdirk324,
    Dopri5,
    Dop853,
    /// An explicit pair without DOPRI's stiffness detection (which aborts).
    Rkf45,
}

const SOLVERS: [Solver; 12] = [
    Solver::Rodas4,
    Solver::Ros34pw2,
    Solver::Ros34pw2Contact,
    Solver::Rodas4Analytic,
    Solver::Ros34pw2Analytic,
    Solver::Radau5,
    Solver::Bdf,
    Solver::Kvaerno423,
    Solver::Esdirk324,
    Solver::Dopri5,
    Solver::Dop853,
    Solver::Rkf45,
];

struct Row {
    /// Set when the solver gave up before t_end (its message).
    aborted: Option<String>,
    steps: usize,
    rejected: usize,
    rhs: usize,
    jac: usize,
    lu: usize,
    y: Vec<f64>,
}

fn run_ours<S: StiffSystem>(
    sys: &mut S,
    y0: &DVector<f64>,
    t_end: f64,
    method: Method,
    rtol: f64,
    atol: f64,
) -> Row {
    let opts = Options {
        method,
        rtol,
        atol,
        max_steps: 10_000_000,
        ..Options::default()
    };
    let res = integrate(sys, 0.0, y0, t_end, &opts, no_observer).expect("valid options");
    assert!(matches!(res.stop, Stop::End { .. }), "{:?}", res.stop);
    Row {
        aborted: None,
        steps: res.stats.steps,
        rejected: res.stats.rejected,
        rhs: res.stats.rhs_evals,
        jac: res.stats.jac_evals,
        lu: res.stats.lu_factorizations,
        y: res.y().as_slice().to_vec(),
    }
}

macro_rules! run_de {
    ($ode:expr, $y0:expr, $t_end:expr, $method:expr) => {{
        let ode = $ode;
        match IVP::ode(&ode, 0.0, $t_end, $y0).method($method).solve() {
            Ok(sol) => Row {
                aborted: None,
                steps: sol.steps.accepted,
                rejected: sol.steps.rejected,
                rhs: ode.calls.get(),
                jac: sol.evals.jacobian,
                lu: sol.evals.decompositions,
                y: sol.y.last().unwrap().to_vec(),
            },
            Err(e) => {
                use differential_equations::prelude::Error as DeError;
                let short = match e {
                    DeError::Stiffness { t, .. } => format!("\"stiffness detected\" at t = {t:.4}"),
                    DeError::StepSize { t, .. } => format!("step size too small at t = {t:.4}"),
                    DeError::MaxSteps { t, .. } => format!("max steps at t = {t:.4}"),
                    DeError::LinearAlgebra { t, .. } => {
                        format!("linear algebra failure at t = {t:.4}")
                    }
                    _ => "other error".to_string(),
                };
                Row {
                    aborted: Some(short),
                    steps: 0,
                    rejected: 0,
                    rhs: ode.calls.get(),
                    jac: 0,
                    lu: 0,
                    y: vec![],
                }
            }
        }
    }};
}

/// Runs `solver` on problem `P` (dimension N) with initial state `y0`.
fn run<P, const N: usize>(
    make: &dyn Fn(ChainJacobian) -> P,
    y0: &[f64; N],
    t_end: f64,
    solver: Solver,
    tol_factor: f64,
) -> Option<Row>
where
    P: SliceRhs + StiffSystem,
{
    let y0v = DVector::from_column_slice(y0);
    let big = 10_000_000;
    let (rtol, atol) = (RTOL * tol_factor, ATOL * tol_factor);
    Some(match solver {
        Solver::Rodas4 => run_ours(
            &mut make(ChainJacobian::FiniteDifferences),
            &y0v,
            t_end,
            Method::Rodas4,
            rtol,
            atol,
        ),
        Solver::Ros34pw2 => run_ours(
            &mut make(ChainJacobian::FiniteDifferences),
            &y0v,
            t_end,
            Method::Ros34pw2,
            rtol,
            atol,
        ),
        Solver::Ros34pw2Contact | Solver::Rodas4Analytic | Solver::Ros34pw2Analytic => {
            if N != 29 {
                return None;
            }
            let (jac, method) = match solver {
                Solver::Ros34pw2Contact => (ChainJacobian::ContactOnly, Method::Ros34pw2),
                Solver::Rodas4Analytic => (ChainJacobian::Analytic, Method::Rodas4),
                _ => (ChainJacobian::Analytic, Method::Ros34pw2),
            };
            run_ours(&mut make(jac), &y0v, t_end, method, rtol, atol)
        }
        Solver::Radau5 => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                ImplicitRungeKutta::radau5()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
            )
        }
        Solver::Bdf => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                BackwardDifferentiationFormula::adaptive()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
                    .h0(1e-6)
            )
        }
        Solver::Kvaerno423 => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                DiagonallyImplicitRungeKutta::kvaerno423()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
                    .max_rejects(1000)
            )
        }
        Solver::Esdirk324 => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                DiagonallyImplicitRungeKutta::esdirk324l2sa()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
                    .max_rejects(1000)
            )
        }
        Solver::Dopri5 => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                ExplicitRungeKutta::dopri5()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
            )
        }
        Solver::Rkf45 => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                ExplicitRungeKutta::rkf45()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
                    .max_rejects(big)
            )
        }
        Solver::Dop853 => {
            let p = make(ChainJacobian::FiniteDifferences);
            run_de!(
                De::<P, N> {
                    p: &p,
                    calls: Cell::new(0)
                },
                *y0,
                t_end,
                ExplicitRungeKutta::dop853()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(big)
            )
        }
    })
}

/// Error in tolerance units: max_i |y_i − ref_i| / (atol + rtol |ref_i|).
fn tol_error(y: &[f64], reference: &[f64]) -> f64 {
    y.iter()
        .zip(reference)
        .map(|(a, r)| (a - r).abs() / (ATOL + RTOL * r.abs()))
        .fold(0.0, f64::max)
}

fn time_it(mut f: impl FnMut()) -> Duration {
    // Best of a few repetitions (at least 3, up to ~0.5 s in total).
    let mut best = Duration::MAX;
    let start = Instant::now();
    let mut reps = 0;
    while reps < 3 || (start.elapsed() < Duration::from_millis(500) && reps < 50) {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed());
        reps += 1;
    }
    best
}

fn table<P, const N: usize>(
    title: &str,
    make: &dyn Fn(ChainJacobian) -> P,
    y0: &[f64; N],
    t_end: f64,
    solvers: &[(Solver, f64)],
) where
    P: SliceRhs + StiffSystem,
{
    let y0v = DVector::from_column_slice(y0);
    let reference_run = run_ours(
        &mut make(ChainJacobian::FiniteDifferences),
        &y0v,
        t_end,
        Method::Rodas4,
        1e-12,
        1e-14,
    );
    let (reference, ref_steps) = (reference_run.y, reference_run.steps);
    let p = make(ChainJacobian::FiniteDifferences);
    let radau_tight = run_de!(
        De::<P, N> {
            p: &p,
            calls: Cell::new(0)
        },
        *y0,
        t_end,
        ImplicitRungeKutta::radau5()
            .rtol(1e-12)
            .atol(1e-14)
            .max_steps(10_000_000)
    );
    let dop_tight = run_de!(
        De::<P, N> {
            p: &p,
            calls: Cell::new(0)
        },
        *y0,
        t_end,
        ExplicitRungeKutta::dop853()
            .rtol(1e-12)
            .atol(1e-14)
            .max_steps(10_000_000)
    );
    let ros_tight = run_ours(
        &mut make(ChainJacobian::FiniteDifferences),
        &y0v,
        t_end,
        Method::Ros34pw2,
        1e-12,
        1e-14,
    );
    println!("\n## {title} (dim {N}, t_end = {t_end} s, rtol {RTOL:e}, atol {ATOL:e})");
    println!(
        "reference: RODAS4 at rtol 1e-12/atol 1e-14 ({} steps). At the same tolerance, in units of the 1e-6/1e-8 tolerance, \
         ROS34PW2 differs from it by {:.1e} ({} steps), DOP853 by {:.1e} ({} steps), Radau5 by {:.1e} ({} steps)",
        ref_steps,
        tol_error(&ros_tight.y, &reference),
        ros_tight.steps,
        tol_error(&dop_tight.y, &reference),
        dop_tight.steps,
        tol_error(&radau_tight.y, &reference),
        radau_tight.steps,
    );
    println!("| solver | steps | rejected | RHS evals | Jacobians | LU | error (tol units) | wall time | x real time |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &(s, factor) in solvers {
        let Some(row) = run(make, y0, t_end, s, factor) else {
            continue;
        };
        let label = if factor == 1.0 {
            format!("{s:?}")
        } else {
            format!("{s:?} (rtol {:.0e})", RTOL * factor)
        };
        if let Some(msg) = &row.aborted {
            println!("| {label} | aborted: {msg} | | {} | | | | | |", row.rhs);
            continue;
        }
        let wall = time_it(|| {
            black_box(run(make, y0, t_end, s, factor));
        });
        println!(
            "| {label} | {} | {} | {} | {} | {} | {:.2} | {:.3} ms | {:.0} |",
            row.steps,
            row.rejected,
            row.rhs,
            row.jac,
            row.lu,
            tol_error(&row.y, &reference),
            wall.as_secs_f64() * 1e3,
            t_end / wall.as_secs_f64()
        );
    }
}

const BLOCK_T: f64 = 0.05;
const CHAIN_T: f64 = 0.3;

fn block_y0() -> [f64; 6] {
    let v = FrictionBlock::new().y0(0.5);
    std::array::from_fn(|i| v[i])
}

fn chain_y0() -> [f64; 29] {
    let v = Chain::new(ChainJacobian::FiniteDifferences).y0();
    std::array::from_fn(|i| v[i])
}

fn print_tables() {
    let at_1e6: Vec<(Solver, f64)> = SOLVERS.iter().map(|&s| (s, 1.0)).collect();
    let block = |_: ChainJacobian| FrictionBlock::new();
    table("Friction block", &block, &block_y0(), BLOCK_T, &at_1e6);
    let chain = |j: ChainJacobian| Chain::new(j);
    table(
        "Chain of 7 masses, two feet in frictional contact",
        &chain,
        &chain_y0(),
        CHAIN_T,
        &at_1e6,
    );
    // Work–precision: the solvers that missed the tolerance most, run tighter (errors still
    // in units of the 1e-6/1e-8 tolerance), and ours looser.
    let mut rows = at_1e6.clone();
    rows.extend([
        (Solver::Radau5, 0.1),
        (Solver::Radau5, 0.01),
        (Solver::Bdf, 0.1),
        (Solver::Bdf, 0.01),
        (Solver::Ros34pw2, 10.0),
        (Solver::Rodas4Analytic, 10.0),
    ]);
    let chain_3us = |j: ChainJacobian| {
        let mut c = Chain::new(j);
        c.extra_cost_ns = 3000;
        c
    };
    table(
        "Chain with a 3 µs RHS (biped cost model)",
        &chain_3us,
        &chain_y0(),
        CHAIN_T,
        &rows,
    );
}

fn benches(c: &mut Criterion) {
    print_tables();
    let mut g = c.benchmark_group("friction_block");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(300));
    let block = |_: ChainJacobian| FrictionBlock::new();
    for s in SOLVERS {
        if matches!(
            s,
            Solver::Ros34pw2Contact | Solver::Rodas4Analytic | Solver::Ros34pw2Analytic
        ) {
            continue;
        }
        g.bench_function(format!("{s:?}"), |b| {
            b.iter(|| black_box(run(&block, &block_y0(), BLOCK_T, s, 1.0)))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("chain29");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(300));
    let chain = |j: ChainJacobian| Chain::new(j);
    for s in SOLVERS {
        g.bench_function(format!("{s:?}"), |b| {
            b.iter(|| black_box(run(&chain, &chain_y0(), CHAIN_T, s, 1.0)))
        });
    }
    g.finish();
}

criterion_group!(stiff, benches);
criterion_main!(stiff);
