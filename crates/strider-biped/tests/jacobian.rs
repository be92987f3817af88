//! The analytic Jacobian against forward differences of the right-hand side.

use nalgebra::{DMatrix, DVector, UnitQuaternion};
use strider_biped::jacobian::JacobianWorkspace;
use strider_biped::scenarios::Scenario;
use strider_biped::sim::{Probe, Supervisor};
use strider_biped::{Biped, BipedConfig, Drive, Gains, Joint, Mode, Side, Workspace, NQ, NV};
use strider_stiff::{finite_difference_jacobian, StiffSystem};

const NY: usize = NQ + NV;

/// A controller torque that reads the torso's world velocity, a joint and its rate (as the
/// walking controller's speed control does).
struct SpeedLike;
impl Supervisor for SpeedLike {
    fn torques(&self, probe: &Probe, tau: &mut [f64; 8]) {
        let j = Joint::Ankle.of(Side::Right);
        let v = probe.torso_velocity().x;
        let alpha = (2.0 * (v - 0.6)).clamp(-0.3, 0.3);
        tau[j] += 300.0 * (alpha - probe.joint(j)) - 20.0 * probe.joint_rate(j);
        let k = Joint::Hip.of(Side::Left);
        tau[k] += 5.0 * probe.torso_angular_velocity().z + probe.ankle(Side::Left).z;
    }
}

struct Rhs<'a> {
    biped: &'a Biped,
    ws: Workspace,
    mode: Mode,
    sup: Option<&'a dyn Supervisor>,
}

impl StiffSystem for Rhs<'_> {
    fn dim(&self) -> usize {
        NY
    }
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let control = self.sup.map(|s| (s, t));
        self.biped.rhs(
            &mut self.ws,
            &self.mode,
            y.as_slice(),
            dy.as_mut_slice(),
            control,
        );
    }
}

/// Largest entry error relative to the column's largest FD entry (plus a floor), and
/// where.
fn compare(
    biped: &Biped,
    mode: Mode,
    y: &[f64],
    sup: Option<&dyn Supervisor>,
) -> (f64, usize, usize) {
    let mut sys = Rhs {
        biped,
        ws: Workspace::new(biped),
        mode,
        sup,
    };
    let y = DVector::from_column_slice(y);
    let mut f = DVector::zeros(NY);
    sys.rhs(0.3, &y, &mut f);
    // Central differences: the forward differences of the integrator are too noisy
    // (rounding of the stiff accelerations over a 1.5e-8 step) to judge 1e-6 agreement.
    let mut fd = DMatrix::zeros(NY, NY);
    let (mut yp, mut fp, mut fm) = (y.clone(), DVector::zeros(NY), DVector::zeros(NY));
    for c in 0..NY {
        let d = 1e-6 * y[c].abs().max(1.0);
        yp[c] = y[c] + d;
        sys.rhs(0.3, &yp, &mut fp);
        yp[c] = y[c] - d;
        sys.rhs(0.3, &yp, &mut fm);
        yp[c] = y[c];
        for r in 0..NY {
            fd[(r, c)] = (fp[r] - fm[r]) / (2.0 * d);
        }
    }
    // The integrator's own forward differences agree to their noise.
    let mut fwd = DMatrix::zeros(NY, NY);
    finite_difference_jacobian(&mut sys, 0.3, &y, &f, 1.0, &mut fwd);
    assert!(
        (&fwd - &fd).amax() < 1e-5 * fd.amax(),
        "forward and central differences disagree"
    );
    let mut an = DMatrix::zeros(NY, NY);
    let mut ws = Workspace::new(biped);
    let mut jw = JacobianWorkspace::new(biped);
    biped
        .analytic_jacobian(
            &mut ws,
            &mut jw,
            &mode,
            y.as_slice(),
            f.as_slice(),
            sup.map(|s| (s, 0.3)),
            &mut an,
        )
        .unwrap();
    let mut worst = (0.0, 0, 0);
    for c in 0..NY {
        // Columns whose entries are all small (translations on a flat floor) are compared
        // against a floor of 100 1/s^2 per unit: below that both sides are rounding noise.
        let scale = fd.column(c).amax().max(100.0);
        for r in 0..NY {
            let e = (an[(r, c)] - fd[(r, c)]).abs() / scale;
            if e > worst.0 {
                worst = (e, r, c);
            }
        }
    }
    if worst.0 > 1e-4 {
        let (_, r, c) = worst;
        eprintln!(
            "worst ({r}, {c}): analytic {} fd {} (column max {})",
            an[(r, c)],
            fd[(r, c)],
            fd.column(c).amax()
        );
        for rr in 0..NY {
            let e = (an[(rr, c)] - fd[(rr, c)]).abs();
            if e > 1e-4 * fd.column(c).amax().max(1.0) {
                eprintln!(
                    "  row {rr}: analytic {:.6e} fd {:.6e}",
                    an[(rr, c)],
                    fd[(rr, c)]
                );
            }
        }
    }
    worst
}

fn stand_state(biped: &Biped) -> (Vec<f64>, Mode) {
    let (q, mut v, mode) = biped.scenario(Scenario::Stand);
    for (i, x) in v.iter_mut().enumerate() {
        *x = 0.02 * ((i * 7 % 5) as f64 - 2.0);
    }
    let mut y = q;
    y.extend(v);
    // Knees off the end stop's kink at 0, where one-sided slopes differ (central
    // differences would average them).
    for side in Side::BOTH {
        y[Biped::q_index(Joint::Knee.of(side))] = 0.002;
    }
    (y, mode)
}

#[test]
fn standing_on_both_feet() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (y, mode) = stand_state(&biped);
    let (e, r, c) = compare(&biped, mode, &y, None);
    assert!(e < 1e-5, "error {e} at ({r}, {c})");
}

#[test]
fn tilted_sliding_with_holds_end_stop_and_supervisor() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (mut y, mut mode) = stand_state(&biped);
    // A generic orientation, a knee past its stop, one foot sliding fast, one slowly.
    let quat = UnitQuaternion::from_euler_angles(0.05, 0.1, 0.2);
    y[3] = quat.i;
    y[4] = quat.j;
    y[5] = quat.k;
    y[6] = quat.w;
    y[Biped::q_index(Joint::Knee.of(Side::Left))] = -0.01;
    y[NQ] = 0.3;
    y[NQ + 1] = -0.1;
    y[NQ + 3] = 0.4;
    y[NQ + 5] = -0.2;
    mode.knee_locks[0].engaged = false;
    mode.knee_locks[0].locked = false;
    mode.drives[Joint::Splay.of(Side::Right)] = Drive::Hold {
        angle: 0.02,
        gains: Gains { kp: 1e4, kd: 100.0 },
    };
    mode.drives[Joint::Hip.of(Side::Left)] = Drive::Pd {
        setpoint: -0.3,
        gains: Gains {
            kp: 300.0,
            kd: 100.0,
        },
    };
    let (e, r, c) = compare(&biped, mode, &y, Some(&SpeedLike));
    assert!(e < 1e-5, "error {e} at ({r}, {c})");
}

#[test]
fn one_foot_off_one_floor_off_swinging() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (mut y, mut mode) = stand_state(&biped);
    y[Biped::q_index(Joint::Hip.of(Side::Left))] = 0.3;
    y[Biped::q_index(Joint::Knee.of(Side::Left))] = 0.4;
    y[Biped::q_index(Joint::Ankle.of(Side::Left))] = -0.2;
    y[NQ + 6] = 2.0;
    y[NQ + 8] = -3.0;
    y[NQ + 9] = 1.5;
    y[2] -= 0.002;
    mode.floors[0].active = false;
    let (e, r, c) = compare(&biped, mode, &y, Some(&SpeedLike));
    assert!(e < 1e-5, "error {e} at ({r}, {c})");
}

/// A supervisor whose torque depends on time.
struct Clocked;
impl Supervisor for Clocked {
    fn torques(&self, probe: &Probe, tau: &mut [f64; 8]) {
        tau[Joint::Hip.of(Side::Right)] += 3.0 * (7.0 * probe.t).sin() - probe.joint(0);
    }
}

#[test]
fn time_derivative_of_a_clocked_supervisor() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (y, mode) = stand_state(&biped);
    let t = 0.3;
    let mut ws = Workspace::new(&biped);
    let rhs = |ws: &mut Workspace, t: f64| {
        let mut f = vec![0.0; NY];
        biped.rhs(ws, &mode, &y, &mut f, Some((&Clocked, t)));
        f
    };
    let f = rhs(&mut ws, t);
    let dt = 1e-6;
    let (fp, fm) = (rhs(&mut ws, t + dt), rhs(&mut ws, t - dt));
    let mut jw = JacobianWorkspace::new(&biped);
    let mut jac = DMatrix::zeros(NY, NY);
    biped
        .analytic_jacobian(
            &mut ws,
            &mut jw,
            &mode,
            &y,
            &f,
            Some((&Clocked, t)),
            &mut jac,
        )
        .unwrap();
    let mut ft = vec![0.0; NY];
    assert!(biped.analytic_time_derivative(&ws, &jw, Some((&Clocked, t)), &mut ft));
    let scale = ft.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 1.0);
    for i in 0..NY {
        let fd = (fp[i] - fm[i]) / (2.0 * dt);
        assert!(
            (ft[i] - fd).abs() < 1e-5 * scale,
            "row {i}: {} vs {fd}",
            ft[i]
        );
    }
}

/// The analytic Jacobian at the loaded standing state under the speed-like supervisor.
fn stand_jacobian() -> DMatrix<f64> {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (y, mode) = stand_state(&biped);
    let mut ws = Workspace::new(&biped);
    let mut f = vec![0.0; NY];
    biped.rhs(&mut ws, &mode, &y, &mut f, Some((&SpeedLike, 0.3)));
    let mut jw = JacobianWorkspace::new(&biped);
    let mut jac = DMatrix::zeros(NY, NY);
    biped
        .analytic_jacobian(
            &mut ws,
            &mut jw,
            &mode,
            &y,
            &f,
            Some((&SpeedLike, 0.3)),
            &mut jac,
        )
        .unwrap();
    jac
}

#[test]
fn structured_solver_matches_a_dense_solve() {
    let jac = stand_jacobian();
    for c in [1e2, 1e4, 1e7] {
        let mut solver = strider_biped::jacobian::ShiftedSolver::default();
        assert!(solver.factor(c, &jac));
        let m = DMatrix::identity(NY, NY) * c - &jac;
        let b = DVector::from_fn(NY, |i, _| (i as f64 * 0.37).sin());
        let mut x = b.clone();
        assert!(solver.solve(x.as_mut_slice()));
        let res = (&m * &x - &b).amax();
        assert!(
            res < 1e-9 * b.amax() * (1.0 + m.amax() * x.amax() / b.amax()),
            "c = {c}: residual {res}"
        );
    }
}

#[test]
fn structured_solver_with_a_complex_shift_matches_a_dense_solve() {
    // Radau5's complex block: (c I − J) x = b with c = (α + iβ)/h.
    use nalgebra::Complex;
    let jac = stand_jacobian();
    let zero = Complex::new(0.0, 0.0);
    for h in [1e-2, 1e-4, 1e-7] {
        let c = Complex::new(2.681_082_873_627_752, 3.050_430_199_247_411) / h;
        let mut solver = strider_biped::jacobian::ShiftedSolver::<Complex<f64>>::default();
        assert!(solver.factor(c, &jac));
        let m = DMatrix::from_fn(NY, NY, |i, k| {
            (if i == k { c } else { zero }) - Complex::new(jac[(i, k)], 0.0)
        });
        let b = DVector::from_fn(NY, |i, _| {
            Complex::new((i as f64 * 0.37).sin(), (i as f64).cos())
        });
        let mut x = b.clone();
        assert!(solver.solve(x.as_mut_slice()));
        let norm = |v: &DVector<Complex<f64>>| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let res = norm(&(&m * &x - &b));
        let scale = m.iter().map(|z| z.norm()).fold(0.0, f64::max) * norm(&x) + norm(&b);
        assert!(
            res < 1e-12 * scale,
            "h = {h}: residual {res} (scale {scale})"
        );
        // A real shift through the generic code gives the real solver's answer exactly.
        let mut real = strider_biped::jacobian::ShiftedSolver::default();
        assert!(real.factor(c.re, &jac));
        let mut xr = DVector::from_fn(NY, |i, _| (i as f64 * 0.37).sin());
        let mut xc = xr.map(|v| Complex::new(v, 0.0));
        let mut as_complex = strider_biped::jacobian::ShiftedSolver::<Complex<f64>>::default();
        assert!(as_complex.factor(Complex::new(c.re, 0.0), &jac));
        assert!(real.solve(xr.as_mut_slice()) && as_complex.solve(xc.as_mut_slice()));
        for i in 0..NY {
            assert!((xc[i].re - xr[i]).abs() <= 1e-12 * xr.amax() && xc[i].im == 0.0);
        }
    }
}

#[test]
fn analytic_and_difference_jacobians_give_the_same_motion() {
    use std::ops::ControlFlow;
    use strider_biped::sim::{JacobianKind, SimEnd, Simulation, SimulationOptions};
    use strider_stiff::Method;
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (q, v, mode) = biped.scenario(Scenario::Stand);
    let run = |kind: JacobianKind, method: Method| {
        let settings = SimulationOptions {
            jacobian: kind,
            method: method.into(),
            ..Default::default()
        };
        let mut sim = Simulation::new(biped.clone(), &q, &v, mode, &settings).unwrap();
        // Knocked, so the feet roll and the knee locks and floor work.
        sim.y[NQ + 4] = 0.5;
        let out = sim
            .advance_with(0.5, &mut SpeedLike, |_| ControlFlow::Continue(()))
            .unwrap();
        assert_eq!(out, SimEnd::Reached);
        (sim.y.clone(), sim.stats)
    };
    let (ya, sa) = run(JacobianKind::Analytic, Method::Rodas4);
    let (yf, sf) = run(JacobianKind::FiniteDifference, Method::Rodas4);
    let (yw, _) = run(JacobianKind::FiniteDifference, Method::Ros34pw2);
    // Same trajectory within the integration tolerance (rtol 1e-6 over 0.5 s); with the
    // same method the two Jacobians give nearly the same steps (measured 7e-10 apart).
    assert!((&ya - &yf).amax() < 1e-7, "{}", (&ya - &yf).amax());
    assert!((&ya - &yw).amax() < 1e-5, "{}", (&ya - &yw).amax());
    // The analytic Jacobian saves the differences' right-hand sides.
    assert!(
        sa.rhs_evaluations * 3 < sf.rhs_evaluations,
        "{sa:?} vs {sf:?}"
    );
    // Radau5 with the structured real and complex solves (analytic) and with the dense
    // LUs (differences): the same motion within the tolerance.
    let (yr, sr) = run(JacobianKind::Analytic, Method::Radau5);
    let (yrf, _) = run(JacobianKind::FiniteDifference, Method::Radau5);
    assert!((&yr - &yrf).amax() < 1e-7, "{}", (&yr - &yrf).amax());
    assert!((&ya - &yr).amax() < 1e-5, "{}", (&ya - &yr).amax());
    assert!(sr.jacobians < sr.steps, "Radau5 keeps its Jacobian: {sr:?}");
    // Deterministic.
    assert_eq!(run(JacobianKind::Analytic, Method::Rodas4).0, ya);
}
