//! Passive trees conserve energy and, without gravity, momentum, when
//! integrated with an adaptive Dormand–Prince 5(4) (tests/common) on
//! d(q, v)/dt = (q_dot(q, v), aba(q, v, 0)).

mod common;

use common::*;
use nalgebra::{DVector, Matrix3, Unit, Vector3};
use strider_multibody::{
    configuration, kinetic_energy, momentum, potential_energy, BodyDesc, Data, Force, Inertia,
    JointKind, Model, ModelBuilder, SE3,
};

fn rod(mass: f64, length: f64, dir: Vector3<f64>) -> Inertia {
    // Thin-ish cylinder along z, turned onto `dir`, COM at mid-length.
    let d = dir.normalize();
    let z = Vector3::z();
    let axis = z.cross(&d);
    let rot = if axis.norm() < 1e-12 {
        Matrix3::identity()
    } else {
        SE3::from_axis_angle(&Unit::new_normalize(axis), z.dot(&d).acos()).rotation
    };
    Inertia::from_cylinder(mass, 0.02, length)
        .unwrap()
        .transform(&SE3::new(rot, d * (length / 2.0)))
}

/// A free-floating 3-link chain (free-flyer base + 2 revolute joints on
/// skew axes) and, as a second root, a fixed-base double pendulum.
fn passive_tree(gravity: Vector3<f64>, with_pendulum: bool) -> Model {
    let mut b = ModelBuilder::new(gravity);
    b.add_body(BodyDesc {
        name: "base".into(),
        parent: None,
        joint: JointKind::FreeFlyer,
        placement: SE3::identity(),
        inertia: Inertia::from_box(2.0, 0.3, 0.2, 0.1).unwrap(),
    })
    .unwrap();
    b.add_body(BodyDesc {
        name: "link1".into(),
        parent: Some(0),
        joint: JointKind::Revolute {
            axis: Unit::new_normalize(Vector3::new(0.3, 1.0, 0.2)),
        },
        placement: SE3::from_translation(Vector3::new(0.15, 0.0, 0.0)),
        inertia: rod(1.0, 0.4, Vector3::x()),
    })
    .unwrap();
    b.add_body(BodyDesc {
        name: "link2".into(),
        parent: Some(1),
        joint: JointKind::revolute_z(),
        placement: SE3::new(
            SE3::from_axis_angle(&Vector3::x_axis(), 0.4).rotation,
            Vector3::new(0.4, 0.0, 0.0),
        ),
        inertia: rod(0.6, 0.3, Vector3::new(1.0, 0.2, 0.0)),
    })
    .unwrap();
    if with_pendulum {
        b.add_body(BodyDesc {
            name: "pend1".into(),
            parent: None,
            joint: JointKind::revolute_y(),
            placement: SE3::from_translation(Vector3::new(0.0, 2.0, 1.0)),
            inertia: rod(1.5, 0.5, -Vector3::z()),
        })
        .unwrap();
        b.add_body(BodyDesc {
            name: "pend2".into(),
            parent: Some(3),
            joint: JointKind::revolute_y(),
            placement: SE3::from_translation(Vector3::new(0.0, 0.0, -0.5)),
            inertia: rod(0.8, 0.4, -Vector3::z()),
        })
        .unwrap();
    }
    b.build().unwrap()
}

fn initial_state(model: &Model) -> (DVector<f64>, DVector<f64>) {
    let mut q = configuration::neutral(model);
    q[7] = 0.7; // link1
    q[8] = -0.4; // link2
    if model.nbodies() > 3 {
        q[9] = 2.0; // pend1 well away from the bottom
        q[10] = -1.0;
    }
    let mut v = DVector::zeros(model.nv);
    let base = [0.5, -0.3, 0.2, 1.0, -2.0, 0.5, 2.0, -3.0];
    for (k, x) in base.iter().enumerate() {
        v[k] = *x;
    }
    if model.nbodies() > 3 {
        v[8] = 1.5;
        v[9] = -2.0;
    }
    (q, v)
}

struct Run {
    energy_drift: f64,
    max_ke: f64,
    e0: f64,
    quat_dev: f64,
    steps: usize,
}

fn run(model: &Model, normalize: bool, t_end: f64) -> Run {
    let (q0, v0) = initial_state(model);
    let mut d = Data::new(model);
    let mut energy = |q: &DVector<f64>, v: &DVector<f64>| {
        let k = kinetic_energy(model, &mut d, q, v).unwrap();
        (k, k + potential_energy(model, &mut d, q).unwrap())
    };
    let (_, e0) = energy(&q0, &v0);
    let (mut drift, mut max_ke, mut quat_dev) = (0.0f64, 0.0f64, 0.0f64);
    let mut integ = Dopri::new(model, 1e-11, 1e-12, normalize);
    integ.run(&q0, &v0, t_end, |_, q, v| {
        let (k, e) = energy(q, v);
        drift = drift.max((e - e0).abs());
        max_ke = max_ke.max(k);
        quat_dev = quat_dev.max((q.rows(3, 4).norm() - 1.0).abs());
    });
    Run {
        energy_drift: drift,
        max_ke,
        e0,
        quat_dev,
        steps: integ.steps,
    }
}

/// Zero gravity: E = kinetic energy, |ΔE|/E < 1e-6 over 10 s; quaternion
/// unit to 1e-12 with per-step normalisation (deviation without it reported).
#[test]
fn passive_tree_conserves_energy_zero_gravity() {
    let model = passive_tree(Vector3::zeros(), true);
    let r = run(&model, true, 10.0);
    let rel = r.energy_drift / r.e0;
    eprintln!("zero-g passive tree (normalised): E0 = {:.6} J, max |dE|/E = {rel:e}, max |‖Q‖-1| = {:e}, {} steps", r.e0, r.quat_dev, r.steps);
    assert!(rel < 1e-6);
    assert!(r.quat_dev < 1e-12);
    let r2 = run(&model, false, 10.0);
    let rel2 = r2.energy_drift / r2.e0;
    eprintln!(
        "zero-g passive tree (not normalised): max |dE|/E = {rel2:e}, max |‖Q‖-1| = {:e}, {} steps",
        r2.quat_dev, r2.steps
    );
    assert!(rel2 < 1e-6);
    assert!(
        r2.quat_dev < 1e-6,
        "quaternion drifted by {:e} without normalisation",
        r2.quat_dev
    );
}

/// Gravity 9.81: the free chain falls and the pendulum swings; the total
/// energy K + U stays within 1e-6 of the largest kinetic energy reached
/// (E itself has no natural zero here).
#[test]
fn passive_tree_conserves_energy_with_gravity() {
    let model = passive_tree(Vector3::new(0.0, 0.0, -9.81), true);
    let r = run(&model, true, 10.0);
    let rel = r.energy_drift / r.max_ke;
    eprintln!(
        "gravity passive tree: max |dE| = {:e} J, max K = {:.3} J, ratio {rel:e}, {} steps",
        r.energy_drift, r.max_ke, r.steps
    );
    assert!(rel < 1e-6);
    assert!(r.quat_dev < 1e-12);
}

/// The fixed-base double pendulum alone, in gravity, started 2 rad up and
/// spinning: |ΔE| / (E0 - U_rest) < 1e-6 over 10 s, U_rest = potential
/// energy hanging straight down (so the denominator is the energy of the motion).
#[test]
fn double_pendulum_conserves_energy_in_gravity() {
    let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -9.81));
    b.add_body(BodyDesc {
        name: "pend1".into(),
        parent: None,
        joint: JointKind::revolute_y(),
        placement: SE3::identity(),
        inertia: rod(1.5, 0.5, -Vector3::z()),
    })
    .unwrap();
    b.add_body(BodyDesc {
        name: "pend2".into(),
        parent: Some(0),
        joint: JointKind::revolute_y(),
        placement: SE3::from_translation(Vector3::new(0.0, 0.0, -0.5)),
        inertia: rod(0.8, 0.4, -Vector3::z()),
    })
    .unwrap();
    let model = b.build().unwrap();
    let mut d = Data::new(&model);
    let q0 = DVector::from_row_slice(&[2.0, -1.0]);
    let v0 = DVector::from_row_slice(&[1.5, -2.0]);
    let u_rest = potential_energy(&model, &mut d, &DVector::zeros(2)).unwrap();
    let e = |d: &mut Data, q: &DVector<f64>, v: &DVector<f64>| {
        kinetic_energy(&model, d, q, v).unwrap() + potential_energy(&model, d, q).unwrap()
    };
    let e0 = e(&mut d, &q0, &v0);
    let mut drift = 0.0f64;
    let mut integ = Dopri::new(&model, 1e-11, 1e-12, true);
    integ.run(&q0, &v0, 10.0, |_, q, v| {
        drift = drift.max((e(&mut d, q, v) - e0).abs())
    });
    let rel = drift / (e0 - u_rest);
    eprintln!("double pendulum in gravity: E0 - U_rest = {:.4} J, max |dE|/(E0 - U_rest) = {rel:e}, {} steps", e0 - u_rest, integ.steps);
    assert!(rel < 1e-6);
}

fn momentum_drift(model: &Model, q0: &DVector<f64>, v0: &DVector<f64>) -> (f64, f64) {
    let mut d = Data::new(model);
    let h0: Force = momentum(model, &mut d, q0, v0).unwrap();
    let (mut dl, mut da) = (0.0f64, 0.0f64);
    let mut integ = Dopri::new(model, 1e-11, 1e-12, true);
    integ.run(q0, v0, 10.0, |_, q, v| {
        let h = momentum(model, &mut d, q, v).unwrap();
        dl = dl.max((h.linear - h0.linear).norm() / h0.linear.norm());
        da = da.max((h.angular - h0.angular).norm() / h0.angular.norm());
    });
    (dl, da)
}

/// A single free body (COM off the frame origin, skew inertia) and the free
/// 3-link chain in zero gravity keep their world-frame linear and angular
/// momentum (about the world origin) to 1e-8 relative over 10 s.
#[test]
fn free_bodies_conserve_momentum() {
    let mut b = ModelBuilder::new(Vector3::zeros());
    let inertia = Inertia::from_box(1.7, 0.2, 0.5, 0.3)
        .unwrap()
        .transform(&SE3::new(
            SE3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.8).rotation,
            Vector3::new(0.1, -0.2, 0.05),
        ));
    b.add_body(BodyDesc {
        name: "box".into(),
        parent: None,
        joint: JointKind::FreeFlyer,
        placement: SE3::identity(),
        inertia,
    })
    .unwrap();
    let single = b.build().unwrap();
    let mut q = configuration::neutral(&single);
    q[0] = 0.3;
    q[1] = -1.0;
    let v = DVector::from_row_slice(&[0.4, 0.1, -0.3, 1.5, -2.5, 3.0]);
    let (dl, da) = momentum_drift(&single, &q, &v);
    eprintln!("single free body: linear momentum drift {dl:e}, angular {da:e}");
    assert!(dl < 1e-8 && da < 1e-8);

    let chain = passive_tree(Vector3::zeros(), false);
    let (q0, v0) = initial_state(&chain);
    let (dl, da) = momentum_drift(&chain, &q0, &v0);
    eprintln!("free 3-link chain: linear momentum drift {dl:e}, angular {da:e}");
    assert!(dl < 1e-8 && da < 1e-8);
}
