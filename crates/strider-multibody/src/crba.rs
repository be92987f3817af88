//! Composite-rigid-body algorithm: the joint-space inertia matrix.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::aba::shifted;
use crate::data::Data;
use crate::kinematics::{check_q, place_body};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Motion};
use crate::ModelError;

/// The joint-space inertia matrix `M(q)` (kinetic energy `½ vᵀ M v`).
///
/// Arguments: `q` (length nq). Result in `data.mass_matrix` (nv × nv, both
/// triangles filled, entries of joints on different branches are 0); also
/// writes `li_m_i`, `o_m_i` and `data.ycrb` (composite inertias in the world
/// axes about body 0's origin, i.e. the world frame translated to it).
///
/// Implementation: world axes (as Pinocchio's, origin at body 0's): `F =
/// Yc_i S_i` for each column of joint `i`, then `M[j, i] = S_jᵀ F` for `j`
/// = `i` and its ancestors.
pub fn crba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
) -> Result<&'a DMatrix<f64>, ModelError> {
    check_q(model, data, q)?;
    let n = model.nbodies();
    // World axes, origin at body 0's origin (see aba): no precision is lost
    // far from the world origin.
    let mut offset = Vector3::zeros();
    for i in 0..n {
        place_body(model, data, i, q)?;
        if i == 0 {
            offset = data.o_m_i[0].translation;
        }
        let om = &shifted(&data.o_m_i[i], &offset);
        data.ycrb[i] = model.inertias[i].transform(om);
        if let JointKind::Revolute { axis } = &model.joints[i] {
            data.s[i] = om.act_motion(&Motion::new(Vector3::zeros(), axis.into_inner()));
        }
    }
    data.mass_matrix.as_mut_slice().fill(0.0);
    for i in (0..n).rev() {
        let iv = model.idx_v[i];
        let y = data.ycrb[i];
        match &model.joints[i] {
            JointKind::Revolute { .. } => {
                let f = y * data.s[i];
                fill_column(model, data, i, iv, &f, &offset);
            }
            JointKind::FreeFlyer => {
                for k in 0..6 {
                    let mut e = Motion::zero();
                    if k < 3 {
                        e.linear[k] = 1.0;
                    } else {
                        e.angular[k - 3] = 1.0;
                    }
                    let f = y * shifted(&data.o_m_i[i], &offset).act_motion(&e);
                    fill_column(model, data, i, iv + k, &f, &offset);
                }
            }
        }
        if let Some(p) = model.parents[i] {
            data.ycrb[p] += y;
        }
    }
    Ok(&data.mass_matrix)
}

/// `M[j-rows, col] = S_jᵀ f` (and the symmetric entries) for body `i` and
/// every ancestor `j`, `f` a world-frame wrench.
#[inline]
fn fill_column(
    model: &Model,
    data: &mut Data,
    i: usize,
    col: usize,
    f: &Force,
    offset: &Vector3<f64>,
) {
    let mut j = Some(i);
    while let Some(b) = j {
        let jv = model.idx_v[b];
        match &model.joints[b] {
            JointKind::Revolute { .. } => {
                let x = data.s[b].dot(f);
                data.mass_matrix[(jv, col)] = x;
                data.mass_matrix[(col, jv)] = x;
            }
            JointKind::FreeFlyer => {
                // Sᵀ f for S = X(o_m_b): the wrench expressed in body b.
                let fb = shifted(&data.o_m_i[b], offset).inv_act_force(f).to_vector();
                for r in 0..6 {
                    data.mass_matrix[(jv + r, col)] = fb[r];
                    data.mass_matrix[(col, jv + r)] = fb[r];
                }
            }
        }
        j = model.parents[b];
    }
}
