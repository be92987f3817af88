//! Composite-rigid-body algorithm: the joint-space inertia matrix.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::data::Data;
use crate::kinematics::{check_q, place_body};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Motion};
use crate::ModelError;

/// Columns of a joint's motion subspace in its body frame.
#[inline]
fn subspace(joint: &JointKind, k: usize) -> Motion {
    match joint {
        JointKind::Revolute { axis } => Motion::new(Vector3::zeros(), axis.into_inner()),
        JointKind::FreeFlyer => {
            let mut m = Motion::zero();
            if k < 3 {
                m.linear[k] = 1.0;
            } else {
                m.angular[k - 3] = 1.0;
            }
            m
        }
    }
}

/// `S^T f` for the joint of `joint` into rows `iv..` of column `col` of `m`.
#[inline]
fn project(joint: &JointKind, f: &Force, m: &mut DMatrix<f64>, iv: usize, col: usize) {
    match joint {
        JointKind::Revolute { axis } => {
            let x = axis.dot(&f.angular);
            m[(iv, col)] = x;
            m[(col, iv)] = x;
        }
        JointKind::FreeFlyer => {
            let fv = f.to_vector();
            for r in 0..6 {
                m[(iv + r, col)] = fv[r];
                m[(col, iv + r)] = fv[r];
            }
        }
    }
}

/// The joint-space inertia matrix `M(q)` (kinetic energy `½ vᵀ M v`).
///
/// Arguments: `q` (length nq). Result in `data.mass_matrix` (nv × nv, both
/// triangles filled, entries of joints on different branches are 0); also
/// writes `li_m_i`, `o_m_i` and `data.ycrb` (composite inertias, body frames).
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &DVector<f64>) -> Result<&'a DMatrix<f64>, ModelError> {
    check_q(model, data, q)?;
    let n = model.nbodies();
    for i in 0..n {
        place_body(model, data, i, q)?;
        data.ycrb[i] = model.inertias[i];
    }
    data.mass_matrix.fill(0.0);
    let mut cols = [Force::zero(); 6];
    for i in (0..n).rev() {
        let joint = &model.joints[i];
        let iv = model.idx_v[i];
        let ni = joint.nv();
        let y = data.ycrb[i];
        for (k, col) in cols.iter_mut().enumerate().take(ni) {
            *col = y * subspace(joint, k);
            project(joint, col, &mut data.mass_matrix, iv, iv + k);
        }
        // Carry the column forces up to every ancestor.
        let mut j = i;
        while let Some(p) = model.parents[j] {
            let x = data.li_m_i[j];
            for (k, col) in cols.iter_mut().enumerate().take(ni) {
                *col = x.act_force(col);
                project(&model.joints[p], col, &mut data.mass_matrix, model.idx_v[p], iv + k);
            }
            j = p;
        }
        if let Some(p) = model.parents[i] {
            let yp = y.transform(&data.li_m_i[i]);
            data.ycrb[p] += yp;
        }
    }
    Ok(&data.mass_matrix)
}
