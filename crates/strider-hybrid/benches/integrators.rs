//! Integrator comparison kept for the project rule "try `diffsol`/`differential-equations`
//! first; keep a specialised integrator only where a benchmark shows it wins by a wide margin".
//!
//! Problem: the 4-state inverted spherical pendulum flow of the simple walker,
//! x = (h, hd, s, sd), g = 9.81, l = 1, from x0 = (-0.3, 1.2, 0.05, -0.11), integrated until
//! the first downward zero of z = cos s cos h - cos(0.05) cos(-0.3) after t = 0 (z(0) = 0,
//! rising; the crossing is near t = 0.67 s), the crossing located to ~1e-12 s.
//! Same method (DOP853), same tolerances (rtol 1e-10, atol 1e-12), same root-finder
//! stopping rule (Brent, |bracket|/2 <= max(1e-14, 1e-12 |t|)) in every variant.
//!
//! (a) `strider_hybrid::Dop853` driven by a small loop (step, sign of z at step ends, Brent on
//!     `.dense()`);
//! (b) `differential-equations` `ExplicitRungeKutta::dop853()` with its `EventSolout`
//!     (terminal event, `CrossingDirection::Negative`, Brent-Dekker on its dense output);
//! (b2) the same `differential-equations` DOP853 with a minimal custom `Solout` running the
//!     same Brent as (a) on the crate's `Interpolation::interpolate`.
//!
//! Findings with differential-equations 0.7.0 (printed by `check_agreement` at startup):
//! its `EventSolout` returns t* off by ~6e-4 s with z(x*) ~ 2e-4 (not a root), and its DOP853
//! dense output is off by ~1e-7 in the state at rtol 1e-10 although its step-end states are
//! accurate (~1e-12); Strider's DOP853 is within ~1e-12 of the tight-tolerance reference.
//!
//! Run: `cargo bench -p strider-hybrid --bench integrators`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use differential_equations::prelude::*;
use differential_equations::solout::EventSolout;
use strider_hybrid::{Dop853, Tolerances};

const G: f64 = 9.81;
const L: f64 = 1.0;
const X0: [f64; 4] = [-0.3, 1.2, 0.05, -0.11];
const RTOL: f64 = 1e-10;
const ATOL: f64 = 1e-12;
/// Upper time limit (the event is near 0.67 s).
const T_END: f64 = 5.0;

/// The walker's stance flow (a copy of `strider_simple::SimpleWalker`'s 4-state flow).
#[inline]
fn flow(x: &[f64; 4]) -> [f64; 4] {
    let [h, hd, s, sd] = *x;
    let (sh, ch) = h.sin_cos();
    let (ss, cs) = s.sin_cos();
    let hdd = (G * sh + 2.0 * L * hd * sd * ss) / (L * cs);
    let sdd = -ss * (L * hd * hd * cs - G * ch) / L;
    [hd, hdd, sd, sdd]
}

/// Heel-strike guard: zero at x0, crosses downward at the strike.
#[inline]
fn guard(x: &[f64; 4]) -> f64 {
    x[2].cos() * x[0].cos() - X0[2].cos() * X0[0].cos()
}

/// Brent on `[a, b]`, stopping when the half-bracket is below `max(1e-14, 1e-12 |b|)`: the
/// rule `differential-equations`' `EventSolout` uses, so every method here stops alike.
fn brent(fun: impl FnMut(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64) -> f64 {
    strider_numerics::brent(fun, a, b, fa, fb, 1e-12, 1e-14)
}

/// Result of one integration to the event: (t_event, x_event, rhs evaluations, accepted steps).
type Hit = (f64, [f64; 4], usize, usize);

/// (a) Strider's own DOP853 with a minimal event loop.
fn run_strider(rtol: f64, atol: f64) -> Hit {
    let mut f = |x: &[f64; 4]| flow(x);
    let tol = Tolerances { rtol, atol };
    let mut ig = Dop853::new(&mut f, 0.0, X0, tol, f64::INFINITY);
    let mut g_old = guard(&X0);
    let mut armed = false;
    loop {
        ig.step(&mut f).expect("strider DOP853 step failed");
        let g = guard(ig.y());
        if armed && g <= 0.0 {
            let (a, b) = (ig.t_old(), ig.t());
            let t = brent(|t| guard(&ig.dense(&mut f, t)), a, b, g_old, g);
            let x = if t == b { *ig.y() } else { ig.dense(&mut f, t) };
            let c = ig.counters;
            return (t, x, c.nfev as usize, c.accepted as usize);
        }
        armed |= g > 0.0;
        g_old = g;
        assert!(ig.t() < T_END, "no event before T_END");
    }
}

/// The same flow and guard in `differential-equations`' traits.
struct Walker;

impl ODE<f64, [f64; 4]> for Walker {
    #[inline]
    fn diff(&self, _t: f64, y: &[f64; 4], dydt: &mut [f64; 4]) {
        *dydt = flow(y);
    }
}

impl Event<f64, [f64; 4]> for Walker {
    fn config(&self) -> EventConfig {
        EventConfig::new(CrossingDirection::Negative, Some(1))
    }
    #[inline]
    fn event(&self, _t: f64, y: &[f64; 4]) -> f64 {
        guard(y)
    }
}

/// (b) `differential-equations` DOP853 with its own event location; only the event point is
/// recorded (`EventSolout` as the sole solout, no per-step output).
fn run_de(rtol: f64, atol: f64) -> Hit {
    let ode = Walker;
    let sol = IVP::ode(&ode, 0.0, T_END, X0)
        .solout(EventSolout::new(&ode, 0.0, T_END))
        .method(ExplicitRungeKutta::dop853().rtol(rtol).atol(atol))
        .solve()
        .expect("differential-equations solve failed");
    assert!(
        matches!(sol.status, Status::Interrupted),
        "differential-equations: no event before T_END"
    );
    let t = *sol.t.last().unwrap();
    let x = *sol.y.last().unwrap();
    (t, x, sol.evals.function, sol.steps.accepted)
}

/// (b2) `differential-equations` DOP853 with a minimal custom `Solout`: sign of z at step
/// ends, the same Brent as (a) on the crate's dense output (`Interpolation::interpolate`).
struct StrikeSolout {
    g_old: f64,
    armed: bool,
}

impl Solout<f64, [f64; 4]> for StrikeSolout {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &[f64; 4],
        _y_prev: &[f64; 4],
        interpolator: &mut I,
        solution: &mut Solution<f64, [f64; 4]>,
    ) -> ControlFlag<f64, [f64; 4]>
    where
        I: Interpolation<f64, [f64; 4]> + ?Sized,
    {
        let g = guard(y_curr);
        if self.armed && g <= 0.0 {
            let mut at = |t: f64| interpolator.interpolate(t).expect("interpolate");
            let t = brent(|t| guard(&at(t)), t_prev, t_curr, self.g_old, g);
            let x = if t == t_curr { *y_curr } else { at(t) };
            solution.push(t, x);
            return ControlFlag::Terminate;
        }
        self.armed |= g > 0.0;
        self.g_old = g;
        ControlFlag::Continue
    }
}

fn run_de_custom(rtol: f64, atol: f64) -> Hit {
    let ode = Walker;
    let sol = IVP::ode(&ode, 0.0, T_END, X0)
        .solout(StrikeSolout {
            g_old: guard(&X0),
            armed: false,
        })
        .method(ExplicitRungeKutta::dop853().rtol(rtol).atol(atol))
        .solve()
        .expect("differential-equations solve failed");
    assert!(
        matches!(sol.status, Status::Interrupted),
        "no event before T_END"
    );
    let t = *sol.t.last().unwrap();
    let x = *sol.y.last().unwrap();
    (t, x, sol.evals.function, sol.steps.accepted)
}

fn max_abs_diff(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// Prints the event time/state of every variant and asserts that (a) and (b2) agree to 1e-9.
/// (b), the crate's built-in `EventSolout`, is reported but not asserted: in
/// differential-equations 0.7.0 its Brent-Dekker loses the bracket (after a step it resets the
/// contrapoint to the previous iterate) and returns a point that is not a zero of z.
fn check_agreement() {
    let (ta, xa, na, sa) = run_strider(RTOL, ATOL);
    let (tb, xb, nb, sb) = run_de(RTOL, ATOL);
    let (tc, xc, nc, sc) = run_de_custom(RTOL, ATOL);
    eprintln!("(a)  strider Dop853 + loop:          t* = {ta:.15} z(x*) = {:+.2e} nfev = {na} steps = {sa}", guard(&xa));
    eprintln!("(b)  d-e DOP853 + EventSolout:       t* = {tb:.15} z(x*) = {:+.2e} nfev = {nb} steps = {sb}", guard(&xb));
    eprintln!("(b2) d-e DOP853 + custom Solout:     t* = {tc:.15} z(x*) = {:+.2e} nfev = {nc} steps = {sc}", guard(&xc));
    eprintln!(
        "(a) vs (b2): |dt| = {:.3e}  max|dx| = {:.3e}    (a) vs (b): |dt| = {:.3e}  max|dx| = {:.3e}",
        (ta - tc).abs(),
        max_abs_diff(&xa, &xc),
        (ta - tb).abs(),
        max_abs_diff(&xa, &xb)
    );
    // Reference: both integrators at rtol 1e-14, atol 1e-16.
    let (tr, xr, _, _) = run_strider(1e-14, 1e-16);
    let (tr2, xr2, _, _) = run_de_custom(1e-14, 1e-16);
    eprintln!(
        "reference (rtol 1e-14): t* = {tr:.15} (d-e: |dt| = {:.1e}, max|dx| = {:.1e})",
        (tr - tr2).abs(),
        max_abs_diff(&xr, &xr2)
    );
    eprintln!(
        "error vs reference: (a) |dt| = {:.3e} max|dx| = {:.3e}; (b2) |dt| = {:.3e} max|dx| = {:.3e}",
        (ta - tr).abs(),
        max_abs_diff(&xa, &xr),
        (tc - tr).abs(),
        max_abs_diff(&xc, &xr)
    );
    // Where does (b2)'s error come from? Integrate with d-e to exactly t = tr (last step ends
    // there, no dense output involved) and compare with the reference state.
    let ode = Walker;
    let sol = IVP::ode(&ode, 0.0, tr, X0)
        .method(ExplicitRungeKutta::dop853().rtol(RTOL).atol(ATOL))
        .solve()
        .expect("differential-equations solve failed");
    eprintln!(
        "d-e step-end state at t = tr (no dense output): max|dx| vs reference = {:.3e}",
        max_abs_diff(sol.y.last().unwrap(), &xr)
    );
    assert!((0.5..0.8).contains(&ta), "unexpected event time {ta}");
    // The two integrators solve the same problem: at tight tolerance they agree.
    assert!((tr - tr2).abs() < 1e-12 && max_abs_diff(&xr, &xr2) < 1e-11);
    // Strider's DOP853 at the benchmark tolerance is within 1e-9 of the reference.
    assert!((ta - tr).abs() < 1e-9 && max_abs_diff(&xa, &xr) < 1e-9);
    // d-e + custom solout at the benchmark tolerance: within 1e-7 (its dense output is the
    // limit, see the report above); its built-in EventSolout is not checked (see doc comment).
    assert!((tc - tr).abs() < 1e-7 && max_abs_diff(&xc, &xr) < 1e-6);
}

fn bench_integrators(c: &mut Criterion) {
    check_agreement();
    let mut group = c.benchmark_group("walker_flow_to_heelstrike");
    group.bench_function("strider_dop853", |b| {
        b.iter(|| black_box(run_strider(RTOL, ATOL)))
    });
    group.bench_function("differential_equations_dop853", |b| {
        b.iter(|| black_box(run_de(RTOL, ATOL)))
    });
    group.bench_function("differential_equations_dop853_custom_solout", |b| {
        b.iter(|| black_box(run_de_custom(RTOL, ATOL)))
    });
    group.finish();
}

criterion_group!(benches, bench_integrators);
criterion_main!(benches);
