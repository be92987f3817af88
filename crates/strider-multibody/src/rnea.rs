//! Recursive Newton–Euler inverse dynamics and the nonlinear effects.

use nalgebra::DVector;

use crate::data::Data;
use crate::error::{check_fext, check_len};
use crate::kinematics::{check_q, joint_motion, place_body};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Motion};
use crate::ModelError;

/// Inverse dynamics: the generalized forces `tau = M(q) a + C(q, v) v + g(q)
/// - J^T f_ext` that produce the acceleration `a`.
///
/// Arguments: `q` (length nq), `v` (length nv), `a` = dv/dt (length nv),
/// `f_ext`: empty (no external force) or one wrench per body, `f_ext[i]`
/// acting on body `i`, expressed in body `i`'s frame (force, then torque
/// about the body-frame origin). Result in `data.tau` (length nv; for a free
/// flyer: the body-frame wrench `[force; torque]` the base joint must
/// supply); also writes `li_m_i`, `o_m_i`, `v`, `a_gf`, `f`.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    f_ext: &[Force],
) -> Result<&'a DVector<f64>, ModelError> {
    check_len("a", a.len(), model.nv)?;
    let mut out = std::mem::take(&mut data.tau);
    let r = rnea_into(model, data, q, v, Some(a), f_ext, &mut out);
    data.tau = out;
    r?;
    Ok(&data.tau)
}

/// Nonlinear effects `h(q, v) = C(q, v) v + g(q) - J^T f_ext` (RNEA with
/// zero acceleration), so that the equations of motion read
/// `M(q) dv/dt + h = tau`.
///
/// Arguments as [`rnea`] without `a`. Result in `data.nle` (length nv); also
/// writes `li_m_i`, `o_m_i`, `v`, `a_gf`, `f`.
pub fn nonlinear_effects<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    f_ext: &[Force],
) -> Result<&'a DVector<f64>, ModelError> {
    let mut out = std::mem::take(&mut data.nle);
    let r = rnea_into(model, data, q, v, None, f_ext, &mut out);
    data.nle = out;
    r?;
    Ok(&data.nle)
}

fn rnea_into(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: Option<&DVector<f64>>,
    f_ext: &[Force],
    out: &mut DVector<f64>,
) -> Result<(), ModelError> {
    check_q(model, data, q)?;
    check_len("v", v.len(), model.nv)?;
    check_len("output", out.len(), model.nv)?;
    check_fext(f_ext.len(), model.nbodies())?;
    let a_world = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    let n = model.nbodies();
    for i in 0..n {
        place_body(model, data, i, q)?;
        let li = data.li_m_i[i];
        let vj = joint_motion(model, i, v);
        let (vp, ap) = match model.parents[i] {
            Some(p) => (
                li.inv_act_motion(&data.v[p]),
                li.inv_act_motion(&data.a_gf[p]),
            ),
            None => (Motion::zero(), li.inv_act_motion(&a_world)),
        };
        let vi = vp + vj;
        let mut ai = ap + vi.cross_motion(&vj);
        if let Some(a) = a {
            ai += joint_motion(model, i, a);
        }
        data.v[i] = vi;
        data.a_gf[i] = ai;
        let inertia = &model.inertias[i];
        let mut fi = inertia * &ai + vi.cross_force(&(inertia * &vi));
        if !f_ext.is_empty() {
            fi -= f_ext[i];
        }
        data.f[i] = fi;
    }
    for i in (0..n).rev() {
        let fi = data.f[i];
        let iv = model.idx_v[i];
        match &model.joints[i] {
            JointKind::Revolute { axis } => out[iv] = axis.dot(&fi.angular),
            JointKind::FreeFlyer => {
                out.fixed_rows_mut::<6>(iv).copy_from(&fi.to_vector());
            }
        }
        if let Some(p) = model.parents[i] {
            let fp = data.li_m_i[i].act_force(&fi);
            data.f[p] += fp;
        }
    }
    Ok(())
}
