//! ABA, CRBA, RNEA and the nonlinear effects agree on random branching trees
//! with a free-flyer root.

mod common;

use common::*;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use strider_multibody::{aba, crba, nonlinear_effects, rnea, Data};

/// aba(q, v, tau, f_ext) == M⁻¹ (tau - h(q, v, f_ext)) to 1e-10 relative,
/// and rnea(q, v, aba(...), f_ext) == tau to 1e-10 relative, and M is
/// symmetric positive definite; 20 random trees of 12 to 20 revolute joints.
#[test]
fn aba_matches_crba_and_rnea_on_random_trees() {
    let mut worst_aba = 0.0f64;
    let mut worst_rnea = 0.0f64;
    for seed in 0..20 {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        let n_rev = 12 + (seed as usize % 9);
        let model = random_tree(&mut r, n_rev, Vector3::new(0.3, -0.2, -9.81));
        assert!(model.nbodies() >= 11);
        // Branching: some body has two children.
        let branching = (0..model.nbodies())
            .any(|p| model.parents.iter().filter(|&&x| x == Some(p)).count() >= 2);
        assert!(branching, "seed {seed}: tree does not branch");
        let mut data = Data::new(&model);
        for _ in 0..5 {
            let q = random_q(&mut r, &model);
            let v = random_vec(&mut r, model.nv, 2.0);
            let tau = random_vec(&mut r, model.nv, 10.0);
            let fext = random_fext(&mut r, &model);

            let m = crba(&model, &mut data, &q).unwrap().clone();
            assert!(
                (&m - m.transpose()).amax() <= 1e-14 * m.amax(),
                "M not symmetric"
            );
            let chol = m.clone().cholesky().expect("M is not positive definite");
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0);

            let h = nonlinear_effects(&model, &mut data, &q, &v, &fext)
                .unwrap()
                .clone();
            let want = chol.solve(&(&tau - &h));
            let got = aba(&model, &mut data, &q, &v, &tau, &fext).unwrap().clone();
            let e = rel_err(&got, &want);
            worst_aba = worst_aba.max(e);
            assert!(e < 1e-10, "seed {seed}: aba vs crba rel err {e:e}");

            let back = rnea(&model, &mut data, &q, &v, &got, &fext)
                .unwrap()
                .clone();
            let e2 = rel_err(&back, &tau);
            worst_rnea = worst_rnea.max(e2);
            assert!(e2 < 1e-10, "seed {seed}: rnea(aba) vs tau rel err {e2:e}");

            // Without external forces as well (empty slice).
            let h0 = nonlinear_effects(&model, &mut data, &q, &v, &[])
                .unwrap()
                .clone();
            let got0 = aba(&model, &mut data, &q, &v, &tau, &[]).unwrap().clone();
            assert!(rel_err(&got0, &chol.solve(&(&tau - &h0))) < 1e-10);

            // rnea is affine in a with slope M: rnea(a) - rnea(0) == M a.
            let a = random_vec(&mut r, model.nv, 3.0);
            let ra = rnea(&model, &mut data, &q, &v, &a, &fext).unwrap().clone();
            assert!(rel_err(&(&ra - &h), &(&m * &a)) < 1e-10);
        }
    }
    eprintln!("worst relative error: aba vs crba {worst_aba:e}, rnea(aba) vs tau {worst_rnea:e}");
}

/// On the biped-like sample as well.
#[test]
fn aba_matches_crba_on_biped_like() {
    let model = strider_multibody::sample::biped_like();
    assert_eq!((model.nq, model.nv, model.nbodies()), (15, 14, 9));
    let mut data = Data::new(&model);
    let mut r = ChaCha8Rng::seed_from_u64(99);
    for _ in 0..20 {
        let q = random_q(&mut r, &model);
        let v = random_vec(&mut r, model.nv, 3.0);
        let tau = random_vec(&mut r, model.nv, 10.0);
        let m = crba(&model, &mut data, &q).unwrap().clone();
        let h = nonlinear_effects(&model, &mut data, &q, &v, &[])
            .unwrap()
            .clone();
        let want = m.cholesky().unwrap().solve(&(&tau - &h));
        let got = aba(&model, &mut data, &q, &v, &tau, &[]).unwrap().clone();
        assert!(rel_err(&got, &want) < 1e-10);
        // aba leaves the body-frame twists of forward_kinematics in data.v.
        let after_aba = data.v.clone();
        strider_multibody::forward_kinematics(&model, &mut data, &q, &v).unwrap();
        for (x, y) in after_aba.iter().zip(&data.v) {
            assert!(x.is_approx(y, 1e-12));
        }
    }
}

/// Uniform gravity: translating the floating base by 10 km changes neither
/// aba nor crba nor rnea beyond 1e-10 relative (poses 10 km out carry
/// ~1e4·eps absolute rounding): the world-frame passes work about body 0.
#[test]
fn dynamics_are_translation_invariant() {
    let mut r = ChaCha8Rng::seed_from_u64(77);
    let model = random_tree(&mut r, 12, Vector3::new(0.0, 0.0, -9.81));
    let mut data = Data::new(&model);
    for _ in 0..5 {
        let q = random_q(&mut r, &model);
        let v = random_vec(&mut r, model.nv, 2.0);
        let tau = random_vec(&mut r, model.nv, 10.0);
        let fext = random_fext(&mut r, &model);
        let mut far = q.clone();
        far[0] += 1e4;
        far[1] -= 3e3;
        far[2] += 50.0;
        let a0 = aba(&model, &mut data, &q, &v, &tau, &fext).unwrap().clone();
        let a1 = aba(&model, &mut data, &far, &v, &tau, &fext)
            .unwrap()
            .clone();
        assert!(rel_err(&a0, &a1) < 1e-10, "aba: {:e}", rel_err(&a0, &a1));
        eprintln!("aba 10 km away: rel change {:e}", rel_err(&a0, &a1));
        let m0 = crba(&model, &mut data, &q).unwrap().clone();
        let m1 = crba(&model, &mut data, &far).unwrap().clone();
        assert!(
            (&m0 - &m1).amax() < 1e-10 * m0.amax(),
            "crba: {:e}",
            (&m0 - &m1).amax() / m0.amax()
        );
        let h0 = nonlinear_effects(&model, &mut data, &q, &v, &fext)
            .unwrap()
            .clone();
        let h1 = nonlinear_effects(&model, &mut data, &far, &v, &fext)
            .unwrap()
            .clone();
        assert!(rel_err(&h0, &h1) < 1e-10);
    }
}
