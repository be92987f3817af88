//! A fixed-base double pendulum against its textbook equations of motion.

use nalgebra::{DVector, Matrix2, Matrix3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use strider_multibody::{
    aba, crba, nonlinear_effects, rnea, BodyDesc, Data, Inertia, JointKind, Model, ModelBuilder,
    SE3,
};

const G: f64 = 9.81;

/// Links along -z at q = 0, both joints about y. Link k: mass m_k, joint-to-
/// joint length l_k, joint-to-COM distance c_k, rotational inertia about
/// the COM (about y) i_k (0 for point masses; m l²/12 for uniform rods).
struct Pendulum {
    m: [f64; 2],
    l: [f64; 2],
    c: [f64; 2],
    i: [f64; 2],
}

impl Pendulum {
    fn model(&self) -> Model {
        let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -G));
        for k in 0..2 {
            let ik = self.i[k];
            b.add_body(BodyDesc {
                name: format!("link{k}"),
                parent: if k == 0 { None } else { Some(0) },
                joint: JointKind::revolute_y(),
                placement: if k == 0 {
                    SE3::identity()
                } else {
                    SE3::from_translation(Vector3::new(0.0, 0.0, -self.l[0]))
                },
                inertia: Inertia::new(
                    self.m[k],
                    Vector3::new(0.0, 0.0, -self.c[k]),
                    Matrix3::from_diagonal(&Vector3::new(ik, ik, 0.0)),
                )
                .unwrap(),
            })
            .unwrap();
        }
        b.build().unwrap()
    }

    /// M(q), h(q, v) = C v + g(q): angles from the downward vertical, the
    /// second relative to the first.
    fn textbook(&self, q: [f64; 2], v: [f64; 2]) -> (Matrix2<f64>, Vector2<f64>) {
        let [m1, m2] = self.m;
        let [l1, _] = self.l;
        let [c1, c2] = self.c;
        let [i1, i2] = self.i;
        let (s2, co2) = q[1].sin_cos();
        let m11 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * co2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * co2);
        let m22 = i2 + m2 * c2 * c2;
        let k = m2 * l1 * c2 * s2;
        let h1 = -k * (2.0 * v[0] * v[1] + v[1] * v[1])
            + (m1 * c1 + m2 * l1) * G * q[0].sin()
            + m2 * c2 * G * (q[0] + q[1]).sin();
        let h2 = k * v[0] * v[0] + m2 * c2 * G * (q[0] + q[1]).sin();
        (Matrix2::new(m11, m12, m12, m22), Vector2::new(h1, h2))
    }
}

fn check(p: &Pendulum, seed: u64) -> f64 {
    let model = p.model();
    let mut data = Data::new(&model);
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q = [r.gen_range(-3.2..3.2), r.gen_range(-3.2..3.2)];
        let v = [r.gen_range(-5.0..5.0), r.gen_range(-5.0..5.0)];
        let tau = [r.gen_range(-5.0..5.0), r.gen_range(-5.0..5.0)];
        let (mm, h) = p.textbook(q, v);
        let want = mm.try_inverse().unwrap() * (Vector2::new(tau[0], tau[1]) - h);
        let (qd, vd, td) = (
            DVector::from_row_slice(&q),
            DVector::from_row_slice(&v),
            DVector::from_row_slice(&tau),
        );
        let got = aba(&model, &mut data, &qd, &vd, &td, &[]).unwrap().clone();
        for k in 0..2 {
            let e = (got[k] - want[k]).abs() / want[k].abs().max(1.0);
            worst = worst.max(e);
            assert!(
                e < 1e-12,
                "aba qdd[{k}] = {} vs textbook {}: rel err {e:e}",
                got[k],
                want[k]
            );
        }
        let m = crba(&model, &mut data, &qd).unwrap().clone();
        for a in 0..2 {
            for b in 0..2 {
                assert!((m[(a, b)] - mm[(a, b)]).abs() < 1e-12 * mm.amax());
            }
        }
        let hh = nonlinear_effects(&model, &mut data, &qd, &vd, &[])
            .unwrap()
            .clone();
        assert!(
            (hh[0] - h[0]).abs() < 1e-12 * h.amax().max(1.0)
                && (hh[1] - h[1]).abs() < 1e-12 * h.amax().max(1.0)
        );
        let back = rnea(&model, &mut data, &qd, &vd, &got, &[]).unwrap();
        assert!((back - &td).amax() < 1e-12 * 5.0);
    }
    worst
}

/// Point masses on massless rods.
#[test]
fn point_mass_double_pendulum_matches_textbook() {
    let p = Pendulum {
        m: [1.3, 0.7],
        l: [0.9, 0.6],
        c: [0.9, 0.6],
        i: [0.0, 0.0],
    };
    let w = check(&p, 1);
    eprintln!("point-mass double pendulum: worst rel err {w:e}");
}

/// Uniform rods (COM at mid-length, i = m l²/12).
#[test]
fn rod_double_pendulum_matches_textbook() {
    let (m, l) = ([2.0, 1.1], [1.0, 0.8]);
    let p = Pendulum {
        m,
        l,
        c: [l[0] / 2.0, l[1] / 2.0],
        i: [m[0] * l[0] * l[0] / 12.0, m[1] * l[1] * l[1] / 12.0],
    };
    let w = check(&p, 2);
    eprintln!("rod double pendulum: worst rel err {w:e}");
}
