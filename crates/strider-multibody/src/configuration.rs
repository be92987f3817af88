//! The configuration space as a Lie group: `q` lives in
//! `R^nr × (R^3 × S^3)^nf` (revolute angles, free-flyer position and unit
//! quaternion), tangent vectors `v` in `R^nv`.
//!
//! For a free flyer (`q = [p; x, y, z, w]`, `v = [v_lin; ω]` in the body
//! frame, see [`crate::JointKind`]) [`integrate`] is the exact right
//! exponential `M' = M · exp(v)` of SE(3) (constant body twist for unit
//! time) and [`difference`] its inverse `log(M0⁻¹ M1)`; for a revolute joint
//! both are plain addition/subtraction (no angle wrapping).

use nalgebra::{DVector, Vector3, Vector4};

use crate::error::check_len;
use crate::kinematics::quat_rotation;
use crate::model::{JointKind, Model};
use crate::ModelError;

/// Quaternion `(x, y, z, w)` as a `Vector4`, normalised; refuses zero/non-finite.
fn unit_quat(
    model: &Model,
    i: usize,
    q: &DVector<f64>,
    iq: usize,
) -> Result<Vector4<f64>, ModelError> {
    let v = Vector4::new(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
    let n = v.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(ModelError::InvalidQuaternion {
            body: model.names[i].clone(),
            quat: v.into(),
            norm: n,
        });
    }
    Ok(v / n)
}

/// Hamilton product `a ⊗ b` of `(x, y, z, w)` quaternions.
#[inline]
fn quat_mul(a: &Vector4<f64>, b: &Vector4<f64>) -> Vector4<f64> {
    let av = Vector3::new(a[0], a[1], a[2]);
    let bv = Vector3::new(b[0], b[1], b[2]);
    let w = a[3] * b[3] - av.dot(&bv);
    let v = bv * a[3] + av * b[3] + av.cross(&bv);
    Vector4::new(v.x, v.y, v.z, w)
}

/// `exp(ω/2)` as a unit quaternion: rotation by the vector `ω`.
fn quat_exp(w: &Vector3<f64>) -> Vector4<f64> {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (k, c) = if t < 1e-4 {
        (
            0.5 - t2 / 48.0 + t2 * t2 / 3840.0,
            1.0 - t2 / 8.0 + t2 * t2 / 384.0,
        )
    } else {
        let (s, c) = (0.5 * t).sin_cos();
        (s / t, c)
    };
    Vector4::new(k * w.x, k * w.y, k * w.z, c)
}

/// `V(ω) u` with `V = I + (1-cos θ)/θ² [ω]× + (θ - sin θ)/θ³ [ω]×²`
/// (the left Jacobian of SO(3)), which maps a body twist's linear part to
/// the translation of `exp(v)`.
fn v_apply(w: &Vector3<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    let t2 = w.norm_squared();
    let (a, b) = if t2 < 1e-6 {
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        let t = t2.sqrt();
        let sh = (0.5 * t).sin();
        (2.0 * sh * sh / t2, (t - t.sin()) / (t2 * t))
    };
    let wu = w.cross(u);
    u + wu * a + w.cross(&wu) * b
}

/// `V(ω)⁻¹ u = u - ½ ω×u + (1 - (θ/2) cot(θ/2))/θ² ω×(ω×u)`.
fn v_inv_apply(w: &Vector3<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    let t2 = w.norm_squared();
    let c = if t2 < 1e-6 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        let h = 0.5 * t2.sqrt();
        let (s, co) = h.sin_cos();
        (1.0 - h * co / s) / t2
    };
    let wu = w.cross(u);
    u - wu * 0.5 + w.cross(&wu) * c
}

/// The neutral configuration (length nq): zero angles, free flyers at the
/// origin of their placement frame with the identity quaternion `(0, 0, 0, 1)`.
pub fn neutral(model: &Model) -> DVector<f64> {
    let mut q = DVector::zeros(model.nq);
    for (j, &iq) in model.joints.iter().zip(&model.idx_q) {
        if *j == JointKind::FreeFlyer {
            q[iq + 6] = 1.0;
        }
    }
    q
}

/// `q ⊕ v` (length nq): `q` (length nq) moved along the tangent vector `v`
/// (length nv, e.g. velocity × dt) for unit time; exact SE(3) exponential
/// for free flyers (quaternion renormalised), addition for revolute joints.
pub fn integrate(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<DVector<f64>, ModelError> {
    let mut out = DVector::zeros(model.nq);
    integrate_into(model, q, v, &mut out)?;
    Ok(out)
}

/// [`integrate`] writing into `out` (length nq), without allocation.
pub fn integrate_into(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    out: &mut DVector<f64>,
) -> Result<(), ModelError> {
    check_len("q", q.len(), model.nq)?;
    check_len("v", v.len(), model.nv)?;
    check_len("out", out.len(), model.nq)?;
    for i in 0..model.nbodies() {
        let (iq, iv) = (model.idx_q[i], model.idx_v[i]);
        match &model.joints[i] {
            JointKind::Revolute { .. } => out[iq] = q[iq] + v[iv],
            JointKind::FreeFlyer => {
                let quat = unit_quat(model, i, q, iq)?;
                let r = quat_rotation(model, i, quat[0], quat[1], quat[2], quat[3])?;
                let vl = Vector3::new(v[iv], v[iv + 1], v[iv + 2]);
                let w = Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]);
                let dp = r * v_apply(&w, &vl);
                let mut qn = quat_mul(&quat, &quat_exp(&w));
                qn /= qn.norm();
                for k in 0..3 {
                    out[iq + k] = q[iq + k] + dp[k];
                }
                for k in 0..4 {
                    out[iq + 3 + k] = qn[k];
                }
            }
        }
    }
    Ok(())
}

/// `q1 ⊖ q0` (length nv): the tangent vector `v` with
/// `integrate(q0, v) == q1` (free flyer: `log(M0⁻¹ M1)`, rotation angle in
/// `[0, π]`; revolute: `q1 - q0`). Arguments of length nq.
pub fn difference(
    model: &Model,
    q0: &DVector<f64>,
    q1: &DVector<f64>,
) -> Result<DVector<f64>, ModelError> {
    check_len("q0", q0.len(), model.nq)?;
    check_len("q1", q1.len(), model.nq)?;
    let mut out = DVector::zeros(model.nv);
    for i in 0..model.nbodies() {
        let (iq, iv) = (model.idx_q[i], model.idx_v[i]);
        match &model.joints[i] {
            JointKind::Revolute { .. } => out[iv] = q1[iq] - q0[iq],
            JointKind::FreeFlyer => {
                let a = unit_quat(model, i, q0, iq)?;
                let b = unit_quat(model, i, q1, iq)?;
                let conj_a = Vector4::new(-a[0], -a[1], -a[2], a[3]);
                let mut rel = quat_mul(&conj_a, &b);
                if rel[3] < 0.0 {
                    rel = -rel;
                }
                let vec = Vector3::new(rel[0], rel[1], rel[2]);
                let s = vec.norm();
                let w = if s > 0.0 {
                    vec * (2.0 * s.atan2(rel[3]) / s)
                } else {
                    Vector3::zeros()
                };
                let r0 = quat_rotation(model, i, a[0], a[1], a[2], a[3])?;
                let dp = Vector3::new(
                    q1[iq] - q0[iq],
                    q1[iq + 1] - q0[iq + 1],
                    q1[iq + 2] - q0[iq + 2],
                );
                let vl = v_inv_apply(&w, &r0.tr_mul(&dp));
                for k in 0..3 {
                    out[iv + k] = vl[k];
                    out[iv + 3 + k] = w[k];
                }
            }
        }
    }
    Ok(out)
}

/// Renormalises every free-flyer quaternion of `q` (length nq) in place.
/// Error: a zero or non-finite quaternion.
pub fn normalize(model: &Model, q: &mut DVector<f64>) -> Result<(), ModelError> {
    check_len("q", q.len(), model.nq)?;
    for i in 0..model.nbodies() {
        if model.joints[i] == JointKind::FreeFlyer {
            let iq = model.idx_q[i];
            let u = unit_quat(model, i, q, iq)?;
            for k in 0..4 {
                q[iq + 3 + k] = u[k];
            }
        }
    }
    Ok(())
}

/// `dq/dt` (length nq) for velocity `v` (length nv) at `q` (length nq), so
/// that `(q, v)` may be integrated as a plain ODE (then renormalised with
/// [`normalize`]): revolute `dq/dt = v`; free flyer `dp/dt = R v_lin`,
/// `dQ/dt = ½ Q ⊗ (ω, 0)` with `Q` as stored (not normalised).
pub fn q_dot(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<DVector<f64>, ModelError> {
    let mut out = DVector::zeros(model.nq);
    q_dot_into(model, q, v, &mut out)?;
    Ok(out)
}

/// [`q_dot`] writing into `out` (length nq), without allocation.
pub fn q_dot_into(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    out: &mut DVector<f64>,
) -> Result<(), ModelError> {
    check_len("q", q.len(), model.nq)?;
    check_len("v", v.len(), model.nv)?;
    check_len("out", out.len(), model.nq)?;
    for i in 0..model.nbodies() {
        let (iq, iv) = (model.idx_q[i], model.idx_v[i]);
        match &model.joints[i] {
            JointKind::Revolute { .. } => out[iq] = v[iv],
            JointKind::FreeFlyer => {
                let quat = Vector4::new(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                let r = quat_rotation(model, i, quat[0], quat[1], quat[2], quat[3])?;
                let vl = Vector3::new(v[iv], v[iv + 1], v[iv + 2]);
                let dp = r * vl;
                let wq = Vector4::new(v[iv + 3], v[iv + 4], v[iv + 5], 0.0);
                let dq = quat_mul(&quat, &wq) * 0.5;
                for k in 0..3 {
                    out[iq + k] = dp[k];
                }
                for k in 0..4 {
                    out[iq + 3 + k] = dq[k];
                }
            }
        }
    }
    Ok(())
}
