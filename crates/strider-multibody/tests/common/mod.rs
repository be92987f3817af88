//! Shared helpers of the integration tests: random trees, random states and
//! a Dormand–Prince 5(4) integrator for `(q, v)`.
#![allow(dead_code)]

use nalgebra::{DVector, Unit, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use strider_multibody::{
    configuration, BodyDesc, Data, Force, Inertia, JointKind, Model, ModelBuilder, SE3,
};

pub fn v3(r: &mut ChaCha8Rng, s: f64) -> Vector3<f64> {
    Vector3::new(r.gen_range(-s..s), r.gen_range(-s..s), r.gen_range(-s..s))
}

pub fn unit(r: &mut ChaCha8Rng) -> Unit<Vector3<f64>> {
    loop {
        let v = v3(r, 1.0);
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return Unit::new_normalize(v);
        }
    }
}

pub fn rotation(r: &mut ChaCha8Rng) -> SE3 {
    SE3::from_axis_angle(&unit(r), r.gen_range(-3.1..3.1))
}

/// A random physically valid inertia: a box with random sides, turned and
/// shifted by a random pose.
pub fn inertia(r: &mut ChaCha8Rng) -> Inertia {
    let b = Inertia::from_box(
        r.gen_range(0.2..5.0),
        r.gen_range(0.05..0.5),
        r.gen_range(0.05..0.5),
        r.gen_range(0.05..0.5),
    )
    .unwrap();
    let pose = SE3::new(rotation(r).rotation, v3(r, 0.3));
    b.transform(&pose)
}

/// A random tree: a free-flyer root and `n_rev` revolute joints, each on a
/// random earlier body (so the tree branches), random placements and axes.
pub fn random_tree(r: &mut ChaCha8Rng, n_rev: usize, gravity: Vector3<f64>) -> Model {
    let mut b = ModelBuilder::new(gravity);
    b.add_body(BodyDesc {
        name: "base".into(),
        parent: None,
        joint: JointKind::FreeFlyer,
        placement: SE3::identity(),
        inertia: inertia(r),
    })
    .unwrap();
    for k in 0..n_rev {
        // The first two links both hang on the base (so the tree branches);
        // later ones prefer the latest body (depth) but may take any earlier one.
        let parent = if k < 2 {
            0
        } else if r.gen_bool(0.6) {
            k
        } else {
            r.gen_range(0..=k)
        };
        b.add_body(BodyDesc {
            name: format!("link{k}"),
            parent: Some(parent),
            joint: JointKind::Revolute { axis: unit(r) },
            placement: SE3::new(rotation(r).rotation, v3(r, 0.5)),
            inertia: inertia(r),
        })
        .unwrap();
    }
    b.build().unwrap()
}

pub fn random_vec(r: &mut ChaCha8Rng, n: usize, s: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| r.gen_range(-s..s))
}

/// A random configuration: the neutral one moved by a random tangent vector.
pub fn random_q(r: &mut ChaCha8Rng, model: &Model) -> DVector<f64> {
    let q0 = configuration::neutral(model);
    configuration::integrate(model, &q0, &random_vec(r, model.nv, 2.0)).unwrap()
}

pub fn random_fext(r: &mut ChaCha8Rng, model: &Model) -> Vec<Force> {
    (0..model.nbodies())
        .map(|_| Force::new(v3(r, 5.0), v3(r, 2.0)))
        .collect()
}

pub fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / a.amax().max(b.amax()).max(1.0)
}

/// Passive dynamics `d(q, v)/dt = (q_dot(q, v), aba(q, v, 0))` as a
/// Dormand–Prince 5(4) adaptive integration; `normalize` renormalises the
/// quaternions after every accepted step. Calls `observe(t, q, v)` at the
/// start and after every accepted step.
pub struct Dopri<'m> {
    pub model: &'m Model,
    pub data: Data,
    pub rtol: f64,
    pub atol: f64,
    pub normalize: bool,
    pub steps: usize,
}

const A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

impl<'m> Dopri<'m> {
    pub fn new(model: &'m Model, rtol: f64, atol: f64, normalize: bool) -> Self {
        Self {
            model,
            data: Data::new(model),
            rtol,
            atol,
            normalize,
            steps: 0,
        }
    }

    fn rhs(&mut self, y: &DVector<f64>) -> DVector<f64> {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let q = y.rows(0, nq).into_owned();
        let v = y.rows(nq, nv).into_owned();
        let tau = DVector::zeros(nv);
        let qd = configuration::q_dot(self.model, &q, &v).unwrap();
        let a = strider_multibody::aba(self.model, &mut self.data, &q, &v, &tau, &[])
            .unwrap()
            .clone();
        let mut out = DVector::zeros(nq + nv);
        out.rows_mut(0, nq).copy_from(&qd);
        out.rows_mut(nq, nv).copy_from(&a);
        out
    }

    pub fn run(
        &mut self,
        q0: &DVector<f64>,
        v0: &DVector<f64>,
        t_end: f64,
        mut observe: impl FnMut(f64, &DVector<f64>, &DVector<f64>),
    ) -> (DVector<f64>, DVector<f64>) {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let mut y = DVector::zeros(nq + nv);
        y.rows_mut(0, nq).copy_from(q0);
        y.rows_mut(nq, nv).copy_from(v0);
        let mut t = 0.0;
        let mut h: f64 = 1e-3;
        observe(t, q0, v0);
        let mut k1 = self.rhs(&y);
        while t < t_end {
            if t + h > t_end {
                h = t_end - t;
            }
            let mut ks = vec![k1.clone()];
            let mut y5 = y.clone();
            #[allow(clippy::needless_range_loop)]
            for s in 0..6 {
                let mut ys = y.clone();
                for (j, kj) in ks.iter().enumerate() {
                    if A[s][j] != 0.0 {
                        ys.axpy(h * A[s][j], kj, 1.0);
                    }
                }
                if s == 5 {
                    y5 = ys.clone();
                }
                let k = self.rhs(&ys);
                ks.push(k);
            }
            // Error estimate: y5 - y4.
            let mut err = 0.0;
            let mut e = DVector::zeros(nq + nv);
            for (j, kj) in ks.iter().enumerate() {
                let b5 = if j < 6 { A[5][j] } else { 0.0 };
                e.axpy(h * (b5 - B4[j]), kj, 1.0);
            }
            for i in 0..nq + nv {
                let sc = self.atol + self.rtol * y[i].abs().max(y5[i].abs());
                err += (e[i] / sc).powi(2);
            }
            err = (err / (nq + nv) as f64).sqrt();
            if err <= 1.0 {
                t += h;
                y = y5;
                k1 = ks.pop().unwrap(); // FSAL
                if self.normalize {
                    let mut q = y.rows(0, nq).into_owned();
                    configuration::normalize(self.model, &mut q).unwrap();
                    y.rows_mut(0, nq).copy_from(&q);
                    k1 = self.rhs(&y);
                }
                self.steps += 1;
                let q = y.rows(0, nq).into_owned();
                let v = y.rows(nq, nv).into_owned();
                observe(t, &q, &v);
            }
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            h *= fac;
        }
        (y.rows(0, nq).into_owned(), y.rows(nq, nv).into_owned())
    }
}
