//! The rigid and hybrid floors on the biped: rest, impact (momentum, energy), mode
//! switches, drift, and the constrained accelerations against an independent null-space
//! solve built from finite differences of the floor's contact kinematics.

use std::ops::ControlFlow;

use nalgebra::{DMatrix, DVector};
use strider_biped::constrained::settle_contacts;
use strider_biped::scenarios::{run_scenario, Scenario};
use strider_biped::sim::{Simulation, SimulationOptions};
use strider_biped::{
    Biped, BipedConfig, Drive, Gains, Joint, Mode, Side, SimEnd, Workspace, NQ, NV,
};
use strider_contact::{ContactMode, FloorModel};
use strider_multibody::{configuration, crba, momentum};

fn biped(model: FloorModel) -> Biped {
    let mut c = BipedConfig::default();
    c.floor.model = model;
    Biped::new(c).unwrap()
}

/// The default integration, sampled every millisecond.
fn opts() -> SimulationOptions {
    SimulationOptions::default().with_sample_dt(1e-3)
}

fn go() -> impl FnMut(&strider_biped::sim::Sample) -> ControlFlow<()> {
    |_| ControlFlow::Continue(())
}

#[test]
fn drop_comes_to_rest_on_the_floor_with_half_the_weight_on_each_foot() {
    for model in [FloorModel::Rigid, FloorModel::Hybrid] {
        let b = biped(model);
        let half = 0.5 * b.config.total_mass() * b.config.gravity;
        let s = run_scenario(b, Scenario::Drop, 0.6, &opts(), go()).unwrap();
        assert!(s.fell.is_none(), "{model:?}: {:?}", s.fell);
        assert!(s.impacts >= 1, "{model:?}");
        for k in 0..2 {
            assert!(
                s.penetration[k].abs() < 1e-9,
                "{model:?}: {:?}",
                s.penetration
            );
            assert!(
                (s.normal_force[k] - half).abs() < 1e-6 * half,
                "{model:?}: {:?}",
                s.normal_force
            );
        }
        // The inelastic landing dissipated energy; nothing added any.
        assert!(s.energy_end < s.energy_start - 1.0, "{model:?}");
        assert!(s.max_drift < 1e-9, "{model:?}: drift {}", s.max_drift);
    }
}

/// The drop scenario's state a moment before touchdown, moved onto the floor.
fn landing_state(b: &Biped, vx: f64) -> (Vec<f64>, Mode) {
    let (mut q, mut v, mode) = b.scenario(Scenario::Drop);
    q[2] -= 0.05;
    v[2] = -0.99;
    v[0] = vx;
    v[10] = 0.3; // left knee flexing: an asymmetric landing
    let mut y = q;
    y.extend(v);
    (y, mode)
}

fn linear_momentum(b: &Biped, y: &[f64]) -> nalgebra::Vector3<f64> {
    let mut data = strider_multibody::Data::new(&b.model);
    let q = DVector::from_column_slice(&y[..NQ]);
    let v = DVector::from_column_slice(&y[NQ..]);
    let h = momentum(&b.model, &mut data, &q, &v).unwrap();
    h.linear
}

#[test]
fn impact_keeps_horizontal_momentum_without_friction_and_never_adds_energy() {
    for (mu, model) in [
        (0.0, FloorModel::Rigid),
        (0.8, FloorModel::Rigid),
        (0.0, FloorModel::Hybrid),
        (0.8, FloorModel::Hybrid),
    ] {
        let mut c = BipedConfig::default();
        c.floor.model = model;
        c.floor.mu_st = mu;
        c.floor.mu_c = 0.75 * mu;
        c.floor.mu_v = if mu == 0.0 { 0.0 } else { 0.05 };
        let b = Biped::new(c).unwrap();
        let (y0, mode) = landing_state(&b, 0.4);
        let mut y = DVector::from_vec(y0.clone());
        let mut ws = Workspace::new(&b);
        let mut contacts = [ContactMode::Flight; 2];
        let s = settle_contacts(&b, &mut ws, &mode, &mut contacts, &mut y).unwrap();
        assert!(
            s.impacts >= 1 && contacts.iter().all(|c| c.in_contact()),
            "{contacts:?}"
        );
        let (e0, e1) = s.impact_energy;
        assert!(e1 < e0, "{mu} {model:?}: {e0} -> {e1}");
        let p0 = linear_momentum(&b, &y0);
        let p1 = linear_momentum(&b, y.as_slice());
        if mu == 0.0 {
            // No friction: the impulse is vertical.
            assert!(
                (p1.x - p0.x).abs() < 1e-9 && (p1.y - p0.y).abs() < 1e-9,
                "{p0} {p1}"
            );
        } else {
            // Friction pushes back on the forward slip, inside the cone: |Δp_x| <= mu Δp_z.
            let (dx, dz) = (p1.x - p0.x, p1.z - p0.z);
            assert!(dx < 0.0 && dx.abs() <= mu * dz + 1e-9, "{dx} {dz}");
        }
        // Inelastic: the contact velocities are zero afterwards.
        let r = {
            let (q, v) = y.as_slice().split_at(NQ);
            b.evaluate_constrained(&mut ws, &mode, &contacts, q, v, None)
                .unwrap();
            ws.constraints
        };
        for k in 0..2 {
            assert!(r.u[k][0].abs() < 1e-9, "{:?}", r.u);
        }
    }
}

#[test]
fn rigid_landing_with_a_fast_slip_slides_then_sticks() {
    let b = biped(FloorModel::Rigid);
    let (y0, mode) = landing_state(&b, 1.5);
    let mut sim = Simulation::new(b, &y0[..NQ], &y0[NQ..], mode, &opts()).unwrap();
    assert!(
        matches!(sim.contacts[0], ContactMode::Slide { .. }),
        "{:?}",
        sim.contacts
    );
    let mut seen_stick = false;
    for k in 1..=40 {
        sim.advance(5e-3 * k as f64, go()).unwrap();
        seen_stick |= sim.contacts.iter().all(|c| *c == ContactMode::Stick);
    }
    assert!(seen_stick, "{:?}", sim.contacts);
}

#[test]
fn constrained_accelerations_match_a_null_space_solve_from_finite_differences() {
    // Both feet sticking, all joints passive, aligner off, no torsion (r_t = 0: the
    // spin rows carry no force, so the constraint forces are the rows' alone).
    let mut c = BipedConfig::default();
    c.floor.model = FloorModel::Rigid;
    c.floor.r_t = 0.0;
    let b = Biped::new(c).unwrap();
    let mode = Mode::default();
    let contacts = [ContactMode::Stick; 2];
    let (mut q, _, _) = b.scenario(Scenario::Stand);
    q[7] = 0.1; // left hip
    q[9] = 0.3; // left knee
    q[10] = -0.2; // left ankle
    q[14] = -0.1; // right ankle
    let q = DVector::from_vec(q);
    let mut ws = Workspace::new(&b);
    // Contact rows u(q, v) (normal, x, y of each foot) from the floor's reports.
    let rows =
        |ws: &mut Workspace, q: &DVector<f64>, v: &DVector<f64>| -> (DVector<f64>, [f64; 2]) {
            let feet = b.feet_now(ws, &mode, q.as_slice(), v.as_slice());
            let mut u = DVector::zeros(6);
            let mut h = [0.0; 2];
            for k in 0..2 {
                let c = feet[k].contact.unwrap();
                u[3 * k] = c.velocity.z;
                u[3 * k + 1] = c.velocity.x;
                u[3 * k + 2] = c.velocity.y;
                h[k] = -c.penetration;
            }
            (u, h)
        };
    // J by columns (u is linear in v).
    let mut j = DMatrix::zeros(6, NV);
    for c in 0..NV {
        let mut e = DVector::zeros(NV);
        e[c] = 1.0;
        j.set_column(c, &rows(&mut ws, &q, &e).0);
    }
    // A velocity that keeps both feet rolling: v projected onto null(J).
    let v0 = DVector::from_fn(NV, |i, _| 0.3 * ((i as f64) * 1.7).sin());
    let svd = j.clone().svd(true, true);
    let vt = svd.v_t.as_ref().unwrap();
    let mut v = v0.clone();
    for r in 0..6 {
        let row = vt.row(r).transpose();
        v -= &row * row.dot(&v0);
    }
    // γ = d/dt (J(q(t)) v) along the zero-acceleration path q(t) = q ⊕ v t.
    let dt = 1e-5;
    let at = |ws: &mut Workspace, t: f64| {
        let qt = configuration::integrate(&b.model, &q, &(&v * t)).unwrap();
        rows(ws, &qt, &v).0
    };
    let gamma = (at(&mut ws, dt) - at(&mut ws, -dt)) / (2.0 * dt);
    // Free accelerations and the mass matrix.
    let a0 = b
        .free_dynamics(&mut ws, q.as_slice(), v.as_slice(), &[0.0; 8])
        .unwrap()
        .clone();
    let mut data = strider_multibody::Data::new(&b.model);
    let m = crba(&b.model, &mut data, &q).unwrap().clone();
    // Null-space solve: a = a_p + N z with J a_p = target - γ, Nᵀ M (a - a0) = 0.
    let svd = j.clone().svd(true, true);
    // The floor's drift correction: the normal rows accelerate as -2 u_n/τ - h/τ² (u = 0
    // here, and the asymmetric legs leave the feet off the floor by h).
    let tau = b.config.floor.constraint_time;
    let h = rows(&mut ws, &q, &v).1;
    let mut target = DVector::zeros(6);
    for k in 0..2 {
        target[3 * k] = -h[k] / (tau * tau);
    }
    let a_p = svd.solve(&(&target - &gamma), 1e-12).unwrap();
    // Null-space basis: the eigenvectors of JᵀJ with the 8 smallest eigenvalues.
    let eig = (j.transpose() * &j).symmetric_eigen();
    let mut order: Vec<usize> = (0..NV).collect();
    order.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
    let n = DMatrix::from_fn(NV, NV - 6, |i, k| eig.eigenvectors[(i, order[k])]);
    assert!((&j * &n).amax() < 1e-9);
    let lhs = n.transpose() * &m * &n;
    let rhs = n.transpose() * &m * (&a0 - &a_p);
    let z = lhs.lu().solve(&rhs).unwrap();
    let a_null = &a_p + &n * z;
    // The floor's own solve (Lagrange multipliers in contact space).
    b.evaluate_constrained(&mut ws, &mode, &contacts, q.as_slice(), v.as_slice(), None)
        .unwrap();
    let a = ws.constrained_acceleration().clone();
    let err = (&a - &a_null).amax() / a_null.amax();
    eprintln!("null-space cross-check: relative difference {err:e}");
    assert!(err < 1e-5, "relative difference {err:e}\n{a}\n{a_null}");
    // And the two differ from the free motion (the constraint acts).
    assert!((&a - &a0).amax() > 1.0);
}

#[test]
fn drift_stays_below_a_nanometre_in_stance_and_grows_with_the_correction_time() {
    let mut drifts = Vec::new();
    for tau in [2e-3, 2e-2] {
        let mut c = BipedConfig::default();
        c.floor.model = FloorModel::Hybrid;
        c.floor.constraint_time = tau;
        let s = run_scenario(
            Biped::new(c).unwrap(),
            Scenario::PassiveFall,
            0.8,
            &opts(),
            go(),
        )
        .unwrap();
        drifts.push(s.max_drift);
    }
    assert!(drifts[0] < 1e-9, "{drifts:?}");
    assert!(drifts[1] > drifts[0], "{drifts:?}");
}

#[test]
fn hybrid_slide_slides_and_stops_like_the_compliant_floor() {
    // The hybrid floor is the compliant one's stiff limit: the same friction law, so the
    // same slip (the compliant floor's creeps 1.9 % more at the default k = 1e4 N/m; the
    // gap shrinks as k grows, bench/floors.py --only-slide-trend).
    let mut slip = Vec::new();
    for model in [FloorModel::Compliant, FloorModel::Hybrid] {
        let mut last_slip = f64::INFINITY;
        let s = run_scenario(biped(model), Scenario::Slide, 1.0, &opts(), |x| {
            last_slip = x
                .feet
                .iter()
                .filter_map(|f| f.contact.map(|c| c.slip_velocity().norm()))
                .fold(0.0, f64::max);
            ControlFlow::Continue(())
        })
        .unwrap();
        assert!(s.fell.is_none());
        // Slides (from 0.2 m/s) and stops.
        assert!(s.max_slip_speed > 0.19, "{model:?}: {}", s.max_slip_speed);
        assert!(
            last_slip < 1e-4,
            "{model:?}: still slipping at {last_slip} m/s"
        );
        slip.push(s.slip_distance);
    }
    assert!(slip[1] > 1e-4, "{slip:?}");
    assert!((slip[1] - slip[0]).abs() < 0.03 * slip[0], "{slip:?}");
}

#[test]
fn compliant_floor_is_the_default_and_unchanged_by_the_dispatch() {
    assert_eq!(BipedConfig::default().floor.model, FloorModel::Compliant);
    let s = run_scenario(
        biped(FloorModel::Compliant),
        Scenario::Drop,
        1.5,
        &opts(),
        go(),
    )
    .unwrap();
    // The numbers of the compliant drop before the floor models were added (commit 092ce4e).
    assert_eq!(s.steps_taken, 253);
    assert_eq!(s.rhs_evaluations, 1651);
    assert_eq!(s.constraint_solves, 0);
}

/// `E_kin + E_pot + E_floor` plus the PD drives' spring energy `kp (q - q_set)^2 / 2`: with
/// every joint PD-held at a fixed setpoint and the aligner off, only the drives' dampers,
/// the floor (impacts, friction, the compliant floor's damper) and the integration can
/// change it, and all but the last take energy out.
fn held_energy(sim: &mut Simulation, set: &[f64; 8], kp: f64) -> f64 {
    let springs: f64 = (0..8)
        .map(|j| 0.5 * kp * (sim.q()[Biped::q_index(j)] - set[j]).powi(2))
        .sum();
    sim.energy().total() + springs
}

#[test]
fn energy_never_increases_through_impacts_slides_sticks_and_lift_offs() {
    // A held biped dropped from 2 cm moving forward, sideways and spinning: both feet land
    // with an impact while slipping, slide, stick, and it topples (lift-off) within 0.5 s.
    let kp = 300.0;
    let mut set = [0.0; 8];
    set[Joint::Knee.of(Side::Left)] = 0.2;
    set[Joint::Knee.of(Side::Right)] = 0.2;
    for model in FloorModel::ALL {
        let b = biped(model);
        let mut q = b.standing_q(-0.02).as_slice().to_vec();
        for j in 0..8 {
            q[Biped::q_index(j)] = set[j];
        }
        let mut v = vec![0.0; NV];
        v[0] = 0.4;
        v[1] = 0.15;
        v[2] = -0.5;
        v[5] = 1.0;
        let mut mode = Mode::default();
        for (j, s) in set.iter().enumerate() {
            mode.drives[j] = Drive::Pd {
                setpoint: *s,
                gains: Gains { kp, kd: 3.0 },
            };
        }
        let opts = SimulationOptions::default().with_rtol(1e-8);
        let mut sim = Simulation::new(b, &q, &v, mode, &opts).unwrap();
        let mut e = held_energy(&mut sim, &set, kp);
        let (e0, mut worst) = (e, f64::NEG_INFINITY);
        for k in 1..=100 {
            let end = sim.advance(5e-3 * k as f64, go()).unwrap();
            assert!(matches!(end, SimEnd::Reached), "{model:?}: {end:?}");
            let e1 = held_energy(&mut sim, &set, kp);
            worst = worst.max(e1 - e);
            e = e1;
        }
        let lifted = sim
            .events
            .iter()
            .any(|ev| matches!(ev, strider_biped::sim::SimEvent::Liftoff { .. }));
        assert!(
            lifted && e < e0 - 0.1,
            "{model:?}: {e0} -> {e}, lift-off {lifted}"
        );
        eprintln!("{model:?}: {e0:.6} J -> {e:.6} J, largest rise in 5 ms {worst:.1e} J");
        assert!(
            worst < 1e-6,
            "{model:?}: energy rose by {worst:e} J in 5 ms"
        );
    }
}
