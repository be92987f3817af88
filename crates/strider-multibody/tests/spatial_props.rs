//! Property tests (proptest) of the spatial algebra on arbitrary inputs.

use nalgebra::{Unit, Vector3};
use proptest::prelude::*;
use strider_multibody::{Force, Inertia, Motion, SE3};

fn vec3(s: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-s..s, -s..s, -s..s).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn pose() -> impl Strategy<Value = SE3> {
    (vec3(1.0), -3.1f64..3.1, vec3(5.0)).prop_map(|(a, ang, t)| {
        let axis = Unit::new_normalize(a + Vector3::new(1e-3, 0.0, 0.0));
        let mut m = SE3::from_axis_angle(&axis, ang);
        m.translation = t;
        m
    })
}

fn motion() -> impl Strategy<Value = Motion> {
    (vec3(3.0), vec3(3.0)).prop_map(|(l, a)| Motion::new(l, a))
}

fn force() -> impl Strategy<Value = Force> {
    (vec3(3.0), vec3(3.0)).prop_map(|(l, a)| Force::new(l, a))
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    /// (aMb ∘ bMc) acts like aMb after bMc, on motions, forces and points.
    #[test]
    fn composition(a in pose(), b in pose(), m in motion(), f in force(), p in vec3(2.0)) {
        prop_assert!((a * b).act_motion(&m).is_approx(&a.act_motion(&b.act_motion(&m)), 1e-11));
        prop_assert!((a * b).act_force(&f).is_approx(&a.act_force(&b.act_force(&f)), 1e-11));
        prop_assert!(((a * b).act_point(&p) - a.act_point(&b.act_point(&p))).amax() < 1e-12);
    }

    /// Power v·f is invariant under a change of frame; X* = X^{-T}.
    #[test]
    fn power_and_duality(x in pose(), m in motion(), f in force()) {
        prop_assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-10);
        let inv_t = x.action_matrix().try_inverse().unwrap().transpose();
        prop_assert!((x.dual_action_matrix() - inv_t).amax() < 1e-11);
    }

    /// Jacobi identity of the motion cross product; v×* = -(v×)ᵀ.
    #[test]
    fn cross_products(a in motion(), b in motion(), c in motion()) {
        let j = a.cross_motion(&b.cross_motion(&c)) + b.cross_motion(&c.cross_motion(&a)) + c.cross_motion(&a.cross_motion(&b));
        prop_assert!(j.is_approx(&Motion::zero(), 1e-12));
        prop_assert!((a.cross_force_matrix() + a.cross_motion_matrix().transpose()).amax() == 0.0);
    }

    /// Inertia: momentum is covariant and energy invariant under frame change.
    #[test]
    fn inertia_covariance(mass in 0.1f64..10.0, dims in vec3(1.0), x in pose(), lever in vec3(1.0), v in motion()) {
        let i = Inertia::from_box(mass, dims.x.abs() + 0.01, dims.y.abs() + 0.01, dims.z.abs() + 0.01).unwrap()
            .transform(&SE3::from_translation(lever));
        let t = i.transform(&x);
        prop_assert!((t * x.act_motion(&v)).is_approx(&x.act_force(&(i * v)), 1e-9));
        prop_assert!((t.kinetic_energy(&x.act_motion(&v)) - i.kinetic_energy(&v)).abs() < 1e-9 * (1.0 + i.kinetic_energy(&v)));
    }
}
