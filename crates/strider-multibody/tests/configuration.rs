//! The configuration space as a Lie group.

mod common;

use common::*;
use nalgebra::{DVector, Matrix4, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use strider_multibody::{configuration, update_placements, Data, JointKind};

fn quat_norms(model: &strider_multibody::Model, q: &DVector<f64>) -> Vec<f64> {
    (0..model.nbodies())
        .filter(|&i| model.joints[i] == JointKind::FreeFlyer)
        .map(|i| q.rows(model.idx_q[i] + 3, 4).norm())
        .collect()
}

/// difference(q0, integrate(q0, v)) == v to 1e-12 (rotation angles < π),
/// and integrate keeps the quaternion unit to 1e-15, also for tiny twists
/// (the series branches) and angles near π.
#[test]
fn difference_inverts_integrate() {
    let mut r = ChaCha8Rng::seed_from_u64(40);
    let model = random_tree(&mut r, 10, Vector3::zeros());
    let mut worst = 0.0f64;
    for scale in [1e-9, 1e-5, 1e-3, 0.1, 1.0, 1.7] {
        for _ in 0..50 {
            let q0 = random_q(&mut r, &model);
            let v = random_vec(&mut r, model.nv, scale);
            let q1 = configuration::integrate(&model, &q0, &v).unwrap();
            for n in quat_norms(&model, &q1) {
                assert!((n - 1.0).abs() < 1e-15);
            }
            let back = configuration::difference(&model, &q0, &q1).unwrap();
            let e = (&back - &v).amax();
            worst = worst.max(e);
            assert!(e < 1e-12, "scale {scale}: {e:e}");
        }
    }
    eprintln!("difference(integrate) round trip: worst abs err {worst:e}");
    let q = random_q(&mut r, &model);
    assert_eq!(
        configuration::difference(&model, &q, &q).unwrap().amax(),
        0.0
    );
}

/// integrate is the SE(3) exponential of the body twist: the free-flyer
/// pose after integrate equals M0 · expm([v]^) (4×4 matrix exponential).
#[test]
fn integrate_is_the_se3_exponential() {
    let mut r = ChaCha8Rng::seed_from_u64(41);
    let model = random_tree(&mut r, 10, Vector3::zeros());
    let mut data = Data::new(&model);
    for _ in 0..20 {
        let q0 = random_q(&mut r, &model);
        let v = random_vec(&mut r, model.nv, 1.5);
        update_placements(&model, &mut data, &q0).unwrap();
        let m0 = data.o_m_i[0].to_homogeneous();
        let mut hat = Matrix4::zeros();
        hat[(0, 1)] = -v[5];
        hat[(0, 2)] = v[4];
        hat[(1, 0)] = v[5];
        hat[(1, 2)] = -v[3];
        hat[(2, 0)] = -v[4];
        hat[(2, 1)] = v[3];
        hat[(0, 3)] = v[0];
        hat[(1, 3)] = v[1];
        hat[(2, 3)] = v[2];
        let want = m0 * hat.exp();
        let q1 = configuration::integrate(&model, &q0, &v).unwrap();
        update_placements(&model, &mut data, &q1).unwrap();
        assert!((data.o_m_i[0].to_homogeneous() - want).amax() < 1e-12);
    }
}

/// q_dot is the derivative of t ↦ integrate(q, t v) at t = 0 (central
/// difference, 1e-8); normalize makes quaternions unit; neutral has unit
/// quaternions and zero angles.
#[test]
fn q_dot_and_normalize() {
    let mut r = ChaCha8Rng::seed_from_u64(42);
    let model = random_tree(&mut r, 10, Vector3::zeros());
    for _ in 0..20 {
        let q = random_q(&mut r, &model);
        let v = random_vec(&mut r, model.nv, 2.0);
        let h = 1e-5;
        let qp = configuration::integrate(&model, &q, &(&v * h)).unwrap();
        let qm = configuration::integrate(&model, &q, &(&v * -h)).unwrap();
        let fd = (qp - qm) / (2.0 * h);
        let qd = configuration::q_dot(&model, &q, &v).unwrap();
        assert_eq!(qd.len(), model.nq);
        assert!((fd - &qd).amax() < 1e-8);
        let mut qs = q.clone();
        for k in 0..4 {
            qs[3 + k] *= 3.7;
        }
        configuration::normalize(&model, &mut qs).unwrap();
        assert!((qs - &q).amax() < 1e-15);
    }
    let n = configuration::neutral(&model);
    assert_eq!(quat_norms(&model, &n), vec![1.0]);
    let mut zero_quat = n.clone();
    zero_quat[6] = 0.0;
    let e = configuration::normalize(&model, &mut zero_quat)
        .unwrap_err()
        .to_string();
    assert!(e.contains("base") && e.contains("non-zero"), "{e}");
    assert!(configuration::integrate(&model, &n, &DVector::zeros(3)).is_err());
}
