//! Articulated-body algorithm: O(n) forward dynamics.

use nalgebra::{DVector, Matrix6, Vector3, Vector6};

use crate::data::Data;
use crate::error::{check_fext, check_len};
use crate::kinematics::{check_q, joint_motion, place_body};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Motion, SE3};
use crate::ModelError;

/// Forward dynamics: `dv/dt = M(q)^{-1} (tau - h(q, v))` with
/// `h = C v + g - J^T f_ext`, by Featherstone's articulated-body algorithm
/// (three O(n) passes, no matrix of size nv is formed).
///
/// Arguments: `q` (length nq), `v` (length nv), `tau` (length nv; for a
/// free flyer its 6 entries are a body-frame wrench `[force; torque]` applied
/// by the base joint, normally zero), `f_ext`: empty or one wrench per body
/// (`f_ext[i]` on body `i`, in body `i`'s frame). Result in `data.ddq`
/// (length nv): for a revolute joint its angular acceleration, for a free
/// flyer the time derivative of its 6 body-frame twist components (what
/// Pinocchio's `aba` returns). Also writes `li_m_i`, `o_m_i` and `v`.
///
/// Errors: wrong lengths, a bad quaternion, or an articulated inertia that is
/// singular about a joint (a body with no inertia about its axis).
///
/// Implementation: the passes run in the world axes (as Pinocchio's,
/// but with the origin moved to body 0's origin), so
/// articulated inertias of children add to their parent's without a change
/// of frame; a revolute joint's motion subspace is one world-frame 6-vector.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    f_ext: &[Force],
) -> Result<&'a DVector<f64>, ModelError> {
    check_q(model, data, q)?;
    check_len("v", v.len(), model.nv)?;
    check_len("tau", tau.len(), model.nv)?;
    check_fext(f_ext.len(), model.nbodies())?;
    let n = model.nbodies();
    let a_world = Motion::new(-model.gravity, Vector3::zeros());

    // Pass 1: poses, world twists, bias accelerations, world inertias and bias forces.
    // "World" below is the world frame translated to body 0's origin (same
    // axes, at rest): results are the same, but a model far from the world
    // origin loses no precision.
    let mut offset = Vector3::zeros();
    for i in 0..n {
        place_body(model, data, i, q)?;
        if i == 0 {
            offset = data.o_m_i[0].translation;
        }
        let om = shifted(&data.o_m_i[i], &offset);
        let iv = model.idx_v[i];
        let vj = match &model.joints[i] {
            JointKind::Revolute { axis } => {
                let s = om.act_motion(&Motion::new(Vector3::zeros(), axis.into_inner()));
                data.s[i] = s;
                s * v[iv]
            }
            JointKind::FreeFlyer => om.act_motion(&joint_motion(model, i, v)),
        };
        let ov = match model.parents[i] {
            Some(p) => data.ov[p] + vj,
            None => vj,
        };
        data.ov[i] = ov;
        data.v[i] = om.inv_act_motion(&ov);
        data.c[i] = ov.cross_motion(&vj);
        let oi = model.inertias[i].transform(&om);
        data.ia[i] = oi.to_matrix();
        let mut pa = ov.cross_force(&(oi * ov));
        if !f_ext.is_empty() {
            pa -= om.act_force(&f_ext[i]);
        }
        data.pa[i] = pa.to_vector();
    }

    // Pass 2: articulated inertias and bias forces, leaves to roots.
    for i in (0..n).rev() {
        let iv = model.idx_v[i];
        match &model.joints[i] {
            JointKind::Revolute { .. } => {
                let s = data.s[i].to_vector();
                let u = data.ia[i] * s;
                let d = s.dot(&u);
                if !(d > 0.0 && d.is_finite()) {
                    return Err(ModelError::SingularInertia {
                        body: model.names[i].clone(),
                        pivot: d,
                    });
                }
                let dinv = 1.0 / d;
                let uu = tau[iv] - s.dot(&data.pa[i]);
                data.u[i] = u;
                data.dinv[i] = dinv;
                data.uu[i] = uu;
                if let Some(p) = model.parents[i] {
                    let ud = u * dinv;
                    let c = data.c[i].to_vector();
                    // pa_A = pa + Ia_A c + U D⁻¹ u, Ia_A = Ia - U D⁻¹ Uᵀ.
                    let pa_a = data.pa[i] + data.ia[i] * c - ud * (u.dot(&c) - uu);
                    data.pa[p] += pa_a;
                    let (lo, hi) = data.ia.split_at_mut(i);
                    let (iap, iai) = (&mut lo[p], &hi[0]);
                    for col in 0..6 {
                        for r in 0..6 {
                            iap[(r, col)] += iai[(r, col)] - ud[r] * u[col];
                        }
                    }
                }
            }
            JointKind::FreeFlyer => {
                let tau_j = Force::from_vector(&tau.fixed_rows::<6>(iv).into_owned());
                let f = shifted(&data.o_m_i[i], &offset)
                    .act_force(&tau_j)
                    .to_vector();
                // World spatial acceleration (minus gravity) of the body.
                let x = match solve_spd6(&data.ia[i], &(f - data.pa[i])) {
                    Ok(x) => x,
                    Err(pivot) => {
                        return Err(ModelError::SingularInertia {
                            body: model.names[i].clone(),
                            pivot,
                        })
                    }
                };
                data.u[i] = x;
                if let Some(p) = model.parents[i] {
                    // A free flyer passes exactly its joint wrench to its parent.
                    data.pa[p] += f;
                }
            }
        }
    }

    // Pass 3: accelerations, roots to leaves.
    for i in 0..n {
        let ap = match model.parents[i] {
            Some(p) => data.oa[p],
            None => a_world,
        };
        let iv = model.idx_v[i];
        let mut oa = ap + data.c[i];
        match &model.joints[i] {
            JointKind::Revolute { .. } => {
                let qdd = data.dinv[i] * (data.uu[i] - data.u[i].dot(&oa.to_vector()));
                oa += data.s[i] * qdd;
                data.ddq[iv] = qdd;
            }
            JointKind::FreeFlyer => {
                let x = Motion::from_vector(&data.u[i]);
                let qdd = shifted(&data.o_m_i[i], &offset).inv_act_motion(&(x - oa));
                data.ddq.fixed_rows_mut::<6>(iv).copy_from(&qdd.to_vector());
                oa = x;
            }
        }
        data.oa[i] = oa;
    }
    Ok(&data.ddq)
}

/// `o_m_i` re-expressed in the world axes translated to `offset`.
#[inline]
pub(crate) fn shifted(o_m_i: &SE3, offset: &Vector3<f64>) -> SE3 {
    SE3 {
        rotation: o_m_i.rotation,
        translation: o_m_i.translation - offset,
    }
}

/// Solves `a x = b` for a symmetric positive-definite 6×6 `a` by Cholesky
/// (plain arrays: about twice as fast as the generic decomposition here).
/// `Err(pivot)` when a pivot is not positive.
#[inline]
pub(crate) fn solve_spd6(a: &Matrix6<f64>, b: &Vector6<f64>) -> Result<Vector6<f64>, f64> {
    let mut l = [[0.0f64; 6]; 6];
    let mut inv = [0.0f64; 6];
    for j in 0..6 {
        let d = a[(j, j)] - l[j][..j].iter().map(|x| x * x).sum::<f64>();
        if !(d > 0.0 && d.is_finite()) {
            return Err(d);
        }
        let dj = d.sqrt();
        let ij = 1.0 / dj;
        l[j][j] = dj;
        inv[j] = ij;
        for i in j + 1..6 {
            let s = a[(i, j)]
                - l[i][..j]
                    .iter()
                    .zip(&l[j][..j])
                    .map(|(x, y)| x * y)
                    .sum::<f64>();
            l[i][j] = s * ij;
        }
    }
    let mut y = [0.0f64; 6];
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s * inv[i];
    }
    let mut x = Vector6::zeros();
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in i + 1..6 {
            s -= l[k][i] * x[k];
        }
        x[i] = s * inv[i];
    }
    Ok(x)
}
