//! Articulated-body algorithm: O(n) forward dynamics.

use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};

use crate::data::Data;
use crate::error::{check_fext, check_len};
use crate::kinematics::{check_q, joint_motion, place_body};
use crate::model::{JointKind, Model};
use crate::spatial::{skew, Force, Motion, SE3};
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
/// Pinocchio's `aba` returns). Also writes `li_m_i`, `o_m_i`, `v` and
/// `a_gf` (body accelerations minus gravity).
///
/// Errors: wrong lengths, a bad quaternion, or an articulated inertia that is
/// singular about a joint (a body with no inertia about its axis).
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

    // Pass 1: kinematics, bias accelerations and bias forces.
    for i in 0..n {
        place_body(model, data, i, q)?;
        let vj = joint_motion(model, i, v);
        let vi = match model.parents[i] {
            Some(p) => data.li_m_i[i].inv_act_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.v[i] = vi;
        data.c[i] = vi.cross_motion(&vj);
        let inertia = &model.inertias[i];
        data.ia[i] = inertia.to_matrix();
        let mut pa = vi.cross_force(&(inertia * &vi));
        if !f_ext.is_empty() {
            pa -= f_ext[i];
        }
        data.pa[i] = pa.to_vector();
    }

    // Pass 2: articulated inertias and bias forces, leaves to roots.
    for i in (0..n).rev() {
        let iv = model.idx_v[i];
        match &model.joints[i] {
            JointKind::Revolute { axis } => {
                let ia = data.ia[i];
                let pa = data.pa[i];
                let u = ia.fixed_columns::<3>(3) * axis.as_ref();
                let d = axis.dot(&u.fixed_rows::<3>(3));
                if !(d > 0.0 && d.is_finite()) {
                    return Err(ModelError::SingularInertia {
                        body: model.names[i].clone(),
                        pivot: d,
                    });
                }
                let dinv = 1.0 / d;
                let uu = tau[iv] - axis.dot(&pa.fixed_rows::<3>(3));
                data.u[i] = u;
                data.dinv[i] = dinv;
                data.uu[i] = uu;
                if let Some(p) = model.parents[i] {
                    let ud = u * dinv;
                    let ia_a = ia - ud * u.transpose();
                    let pa_a = pa + ia_a * data.c[i].to_vector() + ud * uu;
                    let li = &data.li_m_i[i];
                    data.ia[p] += inertia_to_parent(li, &ia_a);
                    data.pa[p] += li.act_force(&Force::from_vector(&pa_a)).to_vector();
                }
            }
            JointKind::FreeFlyer => {
                let chol = match data.ia[i].cholesky() {
                    Some(c) => c,
                    None => {
                        return Err(ModelError::SingularInertia {
                            body: model.names[i].clone(),
                            pivot: data.ia[i].determinant(),
                        })
                    }
                };
                let tau_j: Vector6<f64> = tau.fixed_rows::<6>(iv).into_owned();
                // x = Ia^{-1} (tau - pa); the joint acceleration is x - (a_parent + c).
                data.u[i] = chol.solve(&(tau_j - data.pa[i]));
                if let Some(p) = model.parents[i] {
                    // A free flyer passes exactly its joint wrench to its parent.
                    let f = data.li_m_i[i].act_force(&Force::from_vector(&tau_j));
                    data.pa[p] += f.to_vector();
                }
            }
        }
    }

    // Pass 3: accelerations, roots to leaves.
    for i in 0..n {
        let li = &data.li_m_i[i];
        let ap = match model.parents[i] {
            Some(p) => li.inv_act_motion(&data.a_gf[p]),
            None => li.inv_act_motion(&a_world),
        };
        let iv = model.idx_v[i];
        let mut ai = ap + data.c[i];
        match &model.joints[i] {
            JointKind::Revolute { axis } => {
                let qdd = data.dinv[i] * (data.uu[i] - data.u[i].dot(&ai.to_vector()));
                ai.angular += axis.as_ref() * qdd;
                data.ddq[iv] = qdd;
            }
            JointKind::FreeFlyer => {
                let x = data.u[i];
                data.ddq
                    .fixed_rows_mut::<6>(iv)
                    .copy_from(&(x - ai.to_vector()));
                ai = Motion::from_vector(&x);
            }
        }
        data.a_gf[i] = ai;
    }
    Ok(&data.ddq)
}

/// A 6×6 spatial inertia expressed in the child frame → the same inertia
/// expressed in the parent frame, `X* I X^{-1}` with `X` the motion action of
/// `parent_m_child`, computed by 3×3 blocks (`[A B; Bᵀ C]`, linear first):
/// rotate each block (`R · Rᵀ`), then shift by `t`:
/// `B' = B - A[t]`, `C' = C + [t]B + ([t]B)ᵀ - [t]A[t]`.
#[inline]
pub(crate) fn inertia_to_parent(x: &SE3, ia: &Matrix6<f64>) -> Matrix6<f64> {
    let r = &x.rotation;
    let rt = r.transpose();
    let a: Matrix3<f64> = r * ia.fixed_view::<3, 3>(0, 0) * rt;
    let b: Matrix3<f64> = r * ia.fixed_view::<3, 3>(0, 3) * rt;
    let c: Matrix3<f64> = r * ia.fixed_view::<3, 3>(3, 3) * rt;
    let t = skew(&x.translation);
    let at = a * t;
    let b2 = b - at;
    let tb = t * b;
    let c2 = c + tb + tb.transpose() - t * at;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b2);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b2.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c2);
    out
}
