//! The hybrid layer against systems with closed-form answers.

use strider_hybrid::{
    finite_difference_jacobians, fixed_point, linearize, stride, Direction, HybridModel,
    NewtonOptions, Real, StrideOptions,
};

/// A ball in free fall, bouncing with restitution `u[0]`: x = (height, velocity).
struct Ball;

const G: f64 = 9.81;

impl HybridModel<2, 1> for Ball {
    type Fall = ();
    fn flow<T: Real>(&self, x: &[T; 2], _u: &[T; 1]) -> [T; 2] {
        [x[1], T::cst(-G)]
    }
    fn guard<T: Real>(&self, x: &[T; 2], _u: &[T; 1]) -> T {
        x[0]
    }
    fn reset<T: Real>(&self, x: &[T; 2], u: &[T; 1]) -> [T; 2] {
        [x[0] * 0.0, -(x[1] * u[0])]
    }
}

fn opts(rtol: f64) -> StrideOptions {
    StrideOptions::with_tolerances(rtol, rtol * 1e-3)
}

/// Impact time and state to round-off; the exact Jacobian (variational + saltation) equals the
/// closed form `v+ = e sqrt(v0^2 + 2 g z0)`.
#[test]
fn bouncing_ball_impact_and_saltation_are_exact() {
    let (z0, v0, e) = (1.3, 0.7, 0.8);
    let root = (v0 * v0 + 2.0 * G * z0).sqrt();
    let t_exact = (v0 + root) / G;
    let imp = stride(&Ball, &[z0, v0], &[e], &opts(1e-12)).unwrap();
    assert!(
        (imp.t - t_exact).abs() < 1e-13,
        "t {} vs {}",
        imp.t,
        t_exact
    );
    assert!((imp.x_plus[1] - e * root).abs() < 1e-12);
    let lin = linearize(&Ball, &[z0, v0], &[e], &opts(1e-12)).unwrap();
    assert!(lin.a[(0, 0)].abs() < 1e-14 && lin.a[(0, 1)].abs() < 1e-14);
    assert!((lin.a[(1, 0)] - e * G / root).abs() < 1e-12, "{}", lin.a);
    assert!((lin.a[(1, 1)] - e * v0 / root).abs() < 1e-12, "{}", lin.a);
    assert!((lin.b[(1, 0)] - root).abs() < 1e-12, "{}", lin.b);
    assert!((lin.dt_dx0[0] - 1.0 / root).abs() < 1e-12);
    let (a, b) =
        finite_difference_jacobians(&Ball, &[z0, v0], &[e], &opts(1e-12), 1e-6, 1e-6).unwrap();
    assert!((a - lin.a).abs().max() < 1e-8 && (b - lin.b).abs().max() < 1e-8);
}

/// A state starting on the guard does not fire at t = 0: a ball thrown up from the floor
/// lands after 2 v0 / g.
#[test]
fn start_on_the_guard_does_not_count() {
    let v0 = 2.0;
    let imp = stride(&Ball, &[0.0, v0], &[1.0], &opts(1e-12)).unwrap();
    assert!((imp.t - 2.0 * v0 / G).abs() < 1e-13, "{}", imp.t);
    // Newton finds the bounce cycle of a perfectly elastic ball at any height: z* = 0 and
    // v* = v0 (a one-parameter family; fix v, free z).
    let fp = fixed_point(
        &Ball,
        &[0.0, v0],
        &[1.0],
        &[true, false],
        &opts(1e-12),
        &NewtonOptions::default(),
    )
    .unwrap();
    assert!(fp.residual < 1e-12);
}

/// An oscillator whose guard dips below zero for a short while inside one integrator step
/// (grazing): the crossing is still found.
struct Dip;

impl HybridModel<2, 0> for Dip {
    type Fall = ();
    fn flow<T: Real>(&self, x: &[T; 2], _u: &[T; 0]) -> [T; 2] {
        [x[1], -x[0]]
    }
    fn guard<T: Real>(&self, x: &[T; 2], _u: &[T; 0]) -> T {
        x[0] + 0.9999
    }
    fn guard_direction(&self) -> Direction {
        Direction::Falling
    }
    fn reset<T: Real>(&self, x: &[T; 2], _u: &[T; 0]) -> [T; 2] {
        *x
    }
}

#[test]
fn grazing_crossing_inside_one_step_is_found() {
    // x = cos t dips to -1 at t = pi: below -0.9999 for |t - pi| < acos(0.9999) ~ 0.0141.
    // Loose tolerance: steps far longer than the dip. Near grazing the crossing time is
    // ill-conditioned (dg/dt ~ 0.014), so it is only as good as the solution allows.
    let t_exact = std::f64::consts::PI - (0.9999_f64).acos();
    let imp = stride(&Dip, &[1.0, 0.0], &[], &opts(1e-6)).unwrap();
    assert!(
        (imp.t - t_exact).abs() < 1e-3,
        "t = {} vs {}",
        imp.t,
        t_exact
    );
    assert!(
        imp.counters.accepted < 40,
        "the check must not rely on tiny steps"
    );
    let imp = stride(&Dip, &[1.0, 0.0], &[], &opts(1e-11)).unwrap();
    assert!(
        (imp.t - t_exact).abs() < 1e-7,
        "t = {} vs {}",
        imp.t,
        t_exact
    );
}

/// A non-finite state is a numerical stop, reported at once, never a hang or a NaN passed on.
#[test]
fn non_finite_state_is_a_numerical_stop() {
    for x0 in [[f64::NAN, 1.0], [1.0, f64::INFINITY]] {
        let r = stride(&Ball, &x0, &[0.5], &opts(1e-10));
        let fall = r.expect_err("no impact from a NaN state");
        assert!(
            matches!(fall.cause, strider_hybrid::FallCause::Numerical(_)),
            "{:?}",
            fall.cause
        );
        assert!(linearize(&Ball, &x0, &[0.5], &opts(1e-10)).is_err());
    }
}

/// A ball thrown up from the floor under a constant thrust `u[0]` (m/s^2, in the flow) that
/// bounces with restitution `u[1]`: the flow depends on the input, so `B` needs the input
/// sensitivity carried along the flow.
struct Thrust;

impl HybridModel<2, 2> for Thrust {
    type Fall = ();
    fn flow<T: Real>(&self, x: &[T; 2], u: &[T; 2]) -> [T; 2] {
        [x[1], u[0] - G]
    }
    fn flow_uses_input(&self) -> bool {
        true
    }
    fn guard<T: Real>(&self, x: &[T; 2], _u: &[T; 2]) -> T {
        x[0]
    }
    fn reset<T: Real>(&self, x: &[T; 2], u: &[T; 2]) -> [T; 2] {
        [x[0] * 0.0, -(x[1] * u[1])]
    }
}

/// `v+ = e sqrt(v0^2 + 2 (g - a) z0)` in closed form: its input derivatives come out of the
/// variational integration exactly, and agree with central differences.
#[test]
fn input_dependent_flow_gives_the_exact_input_jacobian() {
    let (z0, v0, a, e) = (1.1, 0.4, 2.5, 0.7);
    let ge = G - a;
    let root = (v0 * v0 + 2.0 * ge * z0).sqrt();
    let lin = linearize(&Thrust, &[z0, v0], &[a, e], &opts(1e-12)).unwrap();
    assert!((lin.impact.t - (v0 + root) / ge).abs() < 1e-13);
    // d v+/d a = e d root/d a = -e z0 / root; d v+/d e = root.
    assert!((lin.b[(1, 0)] + e * z0 / root).abs() < 1e-12, "{}", lin.b);
    assert!((lin.b[(1, 1)] - root).abs() < 1e-12, "{}", lin.b);
    // dt*/da from t* = (v0 + root) / ge.
    let dt_da = (v0 + root) / (ge * ge) - z0 / (root * ge);
    assert!((lin.dt_du[0] - dt_da).abs() < 1e-12, "{}", lin.dt_du);
    let (am, bm) =
        finite_difference_jacobians(&Thrust, &[z0, v0], &[a, e], &opts(1e-12), 1e-6, 1e-6).unwrap();
    assert!((am - lin.a).abs().max() < 1e-8 && (bm - lin.b).abs().max() < 1e-8);
}
