//! The tennis-racket (Dzhanibekov) effect of a free box in zero gravity.

mod common;

use common::Dopri;
use nalgebra::{DVector, Vector3};
use strider_multibody::{
    configuration, momentum, BodyDesc, Data, Inertia, JointKind, Model, ModelBuilder, SE3,
};

/// Box 0.1 × 0.2 × 0.4 m: Ixx (largest) > Iyy (intermediate) > Izz (smallest).
fn box_model() -> Model {
    let mut b = ModelBuilder::new(Vector3::zeros());
    b.add_body(BodyDesc {
        name: "box".into(),
        parent: None,
        joint: JointKind::FreeFlyer,
        placement: SE3::identity(),
        inertia: Inertia::from_box(1.0, 0.1, 0.2, 0.4).unwrap(),
    })
    .unwrap();
    b.build().unwrap()
}

/// Body angular velocities ω(t) (body frame) of a spin `omega0`, sampled
/// at every accepted step over `t_end`; also checks that the world angular
/// momentum is kept.
fn spin(omega0: Vector3<f64>, t_end: f64) -> Vec<(f64, Vector3<f64>)> {
    let model = box_model();
    let q0 = configuration::neutral(&model);
    let mut v0 = DVector::zeros(6);
    v0.rows_mut(3, 3).copy_from(&omega0);
    let mut d = Data::new(&model);
    let h0 = momentum(&model, &mut d, &q0, &v0).unwrap();
    let mut out = Vec::new();
    let mut integ = Dopri::new(&model, 1e-10, 1e-12, true);
    integ.run(&q0, &v0, t_end, |t, q, v| {
        out.push((t, Vector3::new(v[3], v[4], v[5])));
        let h = momentum(&model, &mut d, q, v).unwrap();
        assert!((h.angular - h0.angular).norm() < 1e-7 * h0.angular.norm());
    });
    out
}

fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.normalize().dot(&b.normalize()).clamp(-1.0, 1.0).acos()
}

#[test]
fn inertia_axes_are_ordered() {
    let i = box_model().inertias[0].rotational;
    assert!(i[(0, 0)] > i[(1, 1)] && i[(1, 1)] > i[(2, 2)]);
}

/// A spin of 10 rad/s about the intermediate (y) axis with a 1e-3 relative
/// perturbation flips: ω_y changes sign within 6 s (and comes back).
#[test]
fn intermediate_axis_spin_flips() {
    let traj = spin(Vector3::new(1e-2, 10.0, 1e-2), 6.0);
    let first_flip = traj.iter().find(|(_, w)| w.y < 0.0).map(|(t, _)| *t);
    eprintln!("intermediate axis: first sign change of omega_y at t = {first_flip:?} s");
    let t_flip = first_flip.expect("omega_y never changed sign");
    assert!(t_flip > 0.3, "flipped implausibly early at {t_flip}");
    let min_wy = traj.iter().map(|(_, w)| w.y).fold(f64::INFINITY, f64::min);
    assert!(min_wy < -9.0, "omega_y reached only {min_wy}");
}

/// Spins about the largest (x) and smallest (z) axes with the same
/// perturbation stay inside a 0.01 rad cone about their axis for 6 s.
#[test]
fn extreme_axis_spins_are_stable() {
    for (axis, w0) in [
        ("x", Vector3::new(10.0, 1e-2, 1e-2)),
        ("z", Vector3::new(1e-2, 1e-2, 10.0)),
    ] {
        let e = if axis == "x" {
            Vector3::x()
        } else {
            Vector3::z()
        };
        let traj = spin(w0, 6.0);
        let cone = traj.iter().map(|(_, w)| angle(w, &e)).fold(0.0, f64::max);
        eprintln!("spin about {axis}: max angle of omega to the axis {cone:e} rad");
        assert!(cone < 1e-2, "spin about {axis} left the cone: {cone}");
    }
}
