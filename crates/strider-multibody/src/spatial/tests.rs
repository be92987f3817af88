use nalgebra::{Matrix3, Unit, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

fn v3(r: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::new(
        r.gen_range(-1.0..1.0),
        r.gen_range(-1.0..1.0),
        r.gen_range(-1.0..1.0),
    )
}
fn motion(r: &mut ChaCha8Rng) -> Motion {
    Motion::new(v3(r), v3(r))
}
fn force(r: &mut ChaCha8Rng) -> Force {
    Force::new(v3(r), v3(r))
}
fn se3(r: &mut ChaCha8Rng) -> SE3 {
    let axis = Unit::new_normalize(v3(r) + Vector3::new(0.0, 0.0, 1e-3));
    SE3::from_axis_angle(&axis, r.gen_range(-3.0..3.0)) * SE3::from_translation(v3(r) * 2.0)
}
fn inertia(r: &mut ChaCha8Rng) -> Inertia {
    let b = Inertia::from_box(
        r.gen_range(0.1..5.0),
        r.gen_range(0.1..1.0),
        r.gen_range(0.1..1.0),
        r.gen_range(0.1..1.0),
    )
    .unwrap();
    b.transform(&se3(r))
}

const N: usize = 200;

#[test]
fn dual_action_is_inverse_transpose() {
    let mut r = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..N {
        let m = se3(&mut r);
        let x = m.action_matrix();
        let xs = m.dual_action_matrix();
        assert!((xs - x.try_inverse().unwrap().transpose()).amax() < 1e-12);
        assert!((m.inverse().action_matrix() - x.try_inverse().unwrap()).amax() < 1e-12);
        let mm = motion(&mut r);
        let ff = force(&mut r);
        assert!((x * mm.to_vector() - m.act_motion(&mm).to_vector()).amax() < 1e-13);
        assert!((xs * ff.to_vector() - m.act_force(&ff).to_vector()).amax() < 1e-13);
        assert!(m.inv_act_motion(&m.act_motion(&mm)).is_approx(&mm, 1e-13));
        assert!(m.inv_act_force(&m.act_force(&ff)).is_approx(&ff, 1e-13));
        assert!(m
            .inverse()
            .act_motion(&mm)
            .is_approx(&m.inv_act_motion(&mm), 1e-13));
        let h = m.to_homogeneous();
        let p = v3(&mut r);
        let ph = h * nalgebra::Vector4::new(p.x, p.y, p.z, 1.0);
        assert!((ph.xyz() - m.act_point(&p)).amax() < 1e-14);
        assert!((m.inv_act_point(&m.act_point(&p)) - p).amax() < 1e-13);
    }
}

#[test]
fn composition_acts_as_successive_actions() {
    let mut r = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..N {
        let (a, b) = (se3(&mut r), se3(&mut r));
        let (m, f) = (motion(&mut r), force(&mut r));
        assert!((a * b)
            .act_motion(&m)
            .is_approx(&a.act_motion(&b.act_motion(&m)), 1e-12));
        assert!((a * b)
            .act_force(&f)
            .is_approx(&a.act_force(&b.act_force(&f)), 1e-12));
        assert!((a * b).is_approx(
            &SE3::from_homogeneous_for_test(a.to_homogeneous() * b.to_homogeneous()),
            1e-13
        ));
        assert!((a * a.inverse()).is_approx(&SE3::identity(), 1e-13));
    }
}

impl SE3 {
    fn from_homogeneous_for_test(h: nalgebra::Matrix4<f64>) -> SE3 {
        SE3::new(
            h.fixed_view::<3, 3>(0, 0).into_owned(),
            h.fixed_view::<3, 1>(0, 3).into_owned(),
        )
    }
}

#[test]
fn power_is_frame_invariant() {
    let mut r = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..N {
        let x = se3(&mut r);
        let (m, f) = (motion(&mut r), force(&mut r));
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-12);
    }
}

#[test]
fn cross_products() {
    let mut r = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..N {
        let (a, b, c) = (motion(&mut r), motion(&mut r), motion(&mut r));
        // Jacobi identity.
        let j = a.cross_motion(&b.cross_motion(&c))
            + b.cross_motion(&c.cross_motion(&a))
            + c.cross_motion(&a.cross_motion(&b));
        assert!(j.is_approx(&Motion::zero(), 1e-14));
        // Antisymmetry.
        assert!(a.cross_motion(&b).is_approx(&-b.cross_motion(&a), 1e-15));
        // v×* = -(v×)^T, and matrices agree with the methods.
        let f = force(&mut r);
        assert!((a.cross_force_matrix() + a.cross_motion_matrix().transpose()).amax() < 1e-15);
        assert!(
            (a.cross_motion_matrix() * b.to_vector() - a.cross_motion(&b).to_vector()).amax()
                < 1e-14
        );
        assert!(
            (a.cross_force_matrix() * f.to_vector() - a.cross_force(&f).to_vector()).amax() < 1e-14
        );
        // Duality: (a × b)·f = -b·(a ×* f).
        assert!((a.cross_motion(&b).dot(&f) + b.dot(&a.cross_force(&f))).abs() < 1e-14);
        // Cross products commute with frame changes.
        let x = se3(&mut r);
        assert!(x
            .act_motion(&a.cross_motion(&b))
            .is_approx(&x.act_motion(&a).cross_motion(&x.act_motion(&b)), 1e-12));
        assert!(x
            .act_force(&a.cross_force(&f))
            .is_approx(&x.act_motion(&a).cross_force(&x.act_force(&f)), 1e-12));
    }
}

#[test]
fn inertia_algebra() {
    let mut r = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..N {
        let i1 = inertia(&mut r);
        let i2 = inertia(&mut r);
        let v = motion(&mut r);
        assert!(((i1 * v).to_vector() - i1.to_matrix() * v.to_vector()).amax() < 1e-12);
        // Sum of inertias = sum of matrices.
        assert!(((i1 + i2).to_matrix() - (i1.to_matrix() + i2.to_matrix())).amax() < 1e-12);
        // Transform: matrix congruence X* I X^{-1}, and momentum covariance.
        let x = se3(&mut r);
        let t = i1.transform(&x);
        let xinv = x.inverse().action_matrix();
        let want = x.dual_action_matrix() * i1.to_matrix() * xinv;
        assert!((t.to_matrix() - want).amax() < 1e-11);
        assert!((t * x.act_motion(&v)).is_approx(&x.act_force(&(i1 * v)), 1e-11));
        // Kinetic energy invariant and positive.
        assert!((t.kinetic_energy(&x.act_motion(&v)) - i1.kinetic_energy(&v)).abs() < 1e-11);
        assert!(i1.kinetic_energy(&v) > 0.0);
        assert!(i1.to_matrix().cholesky().is_some());
        assert!(
            (i1.rotational_about_origin() - i1.to_matrix().fixed_view::<3, 3>(3, 3)).amax() < 1e-12
        );
    }
}

#[test]
fn inertia_validation() {
    assert!(Inertia::new(-1.0, Vector3::zeros(), Matrix3::identity()).is_err());
    assert!(Inertia::new(0.0, Vector3::zeros(), Matrix3::identity()).is_err());
    assert!(Inertia::new(1.0, Vector3::zeros(), -Matrix3::identity()).is_err());
    assert!(Inertia::new(
        1.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0))
    )
    .is_err());
    let mut asym = Matrix3::identity();
    asym[(0, 1)] = 0.1;
    assert!(Inertia::new(1.0, Vector3::zeros(), asym).is_err());
    assert!(Inertia::new(1.0, Vector3::new(f64::NAN, 0.0, 0.0), Matrix3::identity()).is_err());
    assert!(Inertia::point_mass(1.0, Vector3::x()).is_ok());
    assert!(Inertia::from_cylinder(1.0, 0.0, 1.0).is_ok());
    let e = Inertia::new(-2.5, Vector3::zeros(), Matrix3::identity())
        .unwrap_err()
        .to_string();
    assert!(e.contains("-2.5") && e.contains("> 0"), "{e}");
}

#[test]
fn vectors_round_trip() {
    let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    assert_eq!(Motion::from_vector(&v).to_vector(), v);
    assert_eq!(Force::from_vector(&v).to_vector(), v);
    assert_eq!(Motion::from_vector(&v).linear, Vector3::new(1.0, 2.0, 3.0));
}
