//! Jacobians and point kinematics against direct kinematics and finite differences.

mod common;

use common::*;
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use strider_multibody::{
    body_jacobian, configuration, forward_kinematics, forward_kinematics_acc, point_acceleration,
    point_jacobian, point_velocity, update_placements, Data, Model,
};

fn world_point(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    i: usize,
    p: &Vector3<f64>,
) -> Vector3<f64> {
    update_placements(model, data, q).unwrap();
    data.o_m_i[i].act_point(p)
}

/// J_point v == point_velocity and J_body v == data.v[i] for every body of
/// random trees; columns of joints that do not support the body are zero.
#[test]
fn jacobians_times_v_equal_velocities() {
    for seed in 0..5 {
        let mut r = ChaCha8Rng::seed_from_u64(10 + seed);
        let model = random_tree(&mut r, 12, Vector3::new(0.0, 0.0, -9.81));
        let mut data = Data::new(&model);
        let q = random_q(&mut r, &model);
        let v = random_vec(&mut r, model.nv, 2.0);
        forward_kinematics(&model, &mut data, &q, &v).unwrap();
        for i in 0..model.nbodies() {
            let p = v3(&mut r, 0.5);
            let jv = point_jacobian(&model, &mut data, i, &p).unwrap() * &v;
            let pv = point_velocity(&model, &data, i, &p).unwrap();
            assert!(
                (jv - pv).amax() < 1e-12 * pv.amax().max(1.0),
                "body {i}: {jv} vs {pv}"
            );
            let jb = body_jacobian(&model, &mut data, i).unwrap().clone();
            let bv = &jb * &v;
            assert!((bv - data.v[i].to_vector()).amax() < 1e-12 * bv.amax().max(1.0));
            for j in 0..model.nbodies() {
                if !model.supports(j, i) {
                    let jv0 = model.idx_v[j];
                    let nvj = model.joints[j].nv();
                    assert_eq!(jb.columns(jv0, nvj).amax(), 0.0);
                }
            }
        }
    }
}

/// Column k of the point Jacobian equals the central finite difference of the
/// point's world position along integrate(q, ±ε e_k), to 1e-6.
#[test]
fn point_jacobian_matches_finite_differences() {
    let mut worst = 0.0f64;
    for seed in 0..3 {
        let mut r = ChaCha8Rng::seed_from_u64(20 + seed);
        let model = random_tree(&mut r, 11, Vector3::zeros());
        let mut data = Data::new(&model);
        let q = random_q(&mut r, &model);
        let eps = 1e-6;
        for i in [0, model.nbodies() / 2, model.nbodies() - 1] {
            let p = v3(&mut r, 0.5);
            update_placements(&model, &mut data, &q).unwrap();
            let jac = point_jacobian(&model, &mut data, i, &p).unwrap().clone();
            for k in 0..model.nv {
                let mut dv = DVector::zeros(model.nv);
                dv[k] = eps;
                let qp = configuration::integrate(&model, &q, &dv).unwrap();
                let qm = configuration::integrate(&model, &q, &(-&dv)).unwrap();
                let fd = (world_point(&model, &mut data, &qp, i, &p)
                    - world_point(&model, &mut data, &qm, i, &p))
                    / (2.0 * eps);
                let e = (fd - jac.column(k)).amax();
                worst = worst.max(e);
                assert!(
                    e < 1e-6,
                    "body {i}, column {k}: fd {fd} vs J {}",
                    jac.column(k)
                );
            }
        }
    }
    eprintln!("point Jacobian vs central differences: worst abs err {worst:e}");
}

/// point_acceleration equals the central difference of point_velocity along
/// the trajectory (q ⊕ ±h v, v ± h a), to 1e-6.
#[test]
fn point_acceleration_matches_finite_differences() {
    let mut r = ChaCha8Rng::seed_from_u64(30);
    let model = random_tree(&mut r, 10, Vector3::zeros());
    let mut data = Data::new(&model);
    let q = random_q(&mut r, &model);
    let v = random_vec(&mut r, model.nv, 1.0);
    let a = random_vec(&mut r, model.nv, 1.0);
    let h = 1e-5;
    for _ in 0..5 {
        let i = r.gen_range(0..model.nbodies());
        let p = v3(&mut r, 0.5);
        forward_kinematics_acc(&model, &mut data, &q, &v, &a).unwrap();
        let acc = point_acceleration(&model, &data, i, &p).unwrap();
        let mut vel = |s: f64| {
            let qs = configuration::integrate(&model, &q, &(&v * (s * h))).unwrap();
            let vs = &v + &a * (s * h);
            forward_kinematics(&model, &mut data, &qs, &vs).unwrap();
            point_velocity(&model, &data, i, &p).unwrap()
        };
        let fd = (vel(1.0) - vel(-1.0)) / (2.0 * h);
        assert!(
            (fd - acc).amax() < 1e-6 * acc.amax().max(1.0),
            "body {i}: fd {fd} vs {acc}"
        );
    }
}

/// Errors instead of panics for a body index out of range.
#[test]
fn jacobian_refuses_bad_index() {
    let model = strider_multibody::sample::biped_like();
    let mut data = Data::new(&model);
    let e = body_jacobian(&model, &mut data, 9).unwrap_err().to_string();
    assert!(e.contains('9') && e.contains("0..9"), "{e}");
    assert!(point_jacobian(&model, &mut data, 100, &Vector3::zeros()).is_err());
    assert!(point_velocity(&model, &data, 100, &Vector3::zeros()).is_err());
}
