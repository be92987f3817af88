//! Forward kinematics: body poses, twists and accelerations; and the joint
//! helpers shared by all algorithms.

use nalgebra::{DVector, Matrix3, Vector3};

use crate::data::Data;
use crate::error::check_len;
use crate::model::{JointKind, Model};
use crate::spatial::axis_rotation;
use crate::spatial::{Motion, SE3};
use crate::ModelError;

/// Rotation matrix of the quaternion `(x, y, z, w)` after normalisation;
/// refuses a zero or non-finite one.
#[inline]
pub(crate) fn quat_rotation(
    model: &Model,
    i: usize,
    x: f64,
    y: f64,
    z: f64,
    w: f64,
) -> Result<Matrix3<f64>, ModelError> {
    let n2 = x * x + y * y + z * z + w * w;
    if !(n2.is_finite() && n2 > 0.0) {
        return Err(ModelError::InvalidQuaternion {
            body: model.names[i].clone(),
            quat: [x, y, z, w],
            norm: n2.sqrt(),
        });
    }
    let s = 2.0 / n2;
    let (xs, ys, zs) = (x * s, y * s, z * s);
    let (wx, wy, wz) = (w * xs, w * ys, w * zs);
    let (xx, xy, xz) = (x * xs, x * ys, x * zs);
    let (yy, yz, zz) = (y * ys, y * zs, z * zs);
    Ok(Matrix3::new(
        1.0 - (yy + zz),
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - (xx + zz),
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - (xx + yy),
    ))
}

/// `r * Rot(axis, angle)` given `sin`/`cos` of the angle: 12 multiplications
/// when `axis` is ±x, ±y or ±z (a column rotation), a full product otherwise.
#[inline]
pub(crate) fn rotate_by_joint(
    r: &Matrix3<f64>,
    axis: &Vector3<f64>,
    s: f64,
    c: f64,
) -> Matrix3<f64> {
    let m = r.as_slice();
    let r0 = Vector3::new(m[0], m[1], m[2]);
    let r1 = Vector3::new(m[3], m[4], m[5]);
    let r2 = Vector3::new(m[6], m[7], m[8]);
    let (a, b, k) = if axis.y == 0.0 && axis.z == 0.0 && axis.x.abs() == 1.0 {
        let s = s * axis.x;
        (r0, r1 * c + r2 * s, r2 * c - r1 * s)
    } else if axis.x == 0.0 && axis.z == 0.0 && axis.y.abs() == 1.0 {
        let s = s * axis.y;
        (r0 * c - r2 * s, r1, r0 * s + r2 * c)
    } else if axis.x == 0.0 && axis.y == 0.0 && axis.z.abs() == 1.0 {
        let s = s * axis.z;
        (r0 * c + r1 * s, r1 * c - r0 * s, r2)
    } else {
        return r * axis_rotation(axis, s, c);
    };
    Matrix3::new(a.x, b.x, k.x, a.y, b.y, k.y, a.z, b.z, k.z)
}

/// Writes `li_m_i` and `o_m_i` of body `i` at configuration `q` (length
/// already checked; its parent already done).
#[inline]
pub(crate) fn place_body(
    model: &Model,
    data: &mut Data,
    i: usize,
    q: &DVector<f64>,
) -> Result<(), ModelError> {
    let pl = &model.placements[i];
    let iq = model.idx_q[i];
    match &model.joints[i] {
        JointKind::Revolute { axis } => {
            let (s, c) = q[iq].sin_cos();
            let plain = pl.rotation == Matrix3::identity();
            let li_r = if plain {
                rotate_by_joint(&Matrix3::identity(), axis, s, c)
            } else {
                rotate_by_joint(&pl.rotation, axis, s, c)
            };
            data.li_m_i[i] = SE3 {
                rotation: li_r,
                translation: pl.translation,
            };
            data.o_m_i[i] = match model.parents[i] {
                Some(p) => {
                    let op = &data.o_m_i[p];
                    SE3 {
                        rotation: if plain {
                            rotate_by_joint(&op.rotation, axis, s, c)
                        } else {
                            op.rotation * li_r
                        },
                        translation: op.rotation * pl.translation + op.translation,
                    }
                }
                None => data.li_m_i[i],
            };
        }
        JointKind::FreeFlyer => {
            let r = quat_rotation(model, i, q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6])?;
            let p = Vector3::new(q[iq], q[iq + 1], q[iq + 2]);
            let li = SE3 {
                rotation: pl.rotation * r,
                translation: pl.rotation * p + pl.translation,
            };
            data.li_m_i[i] = li;
            data.o_m_i[i] = match model.parents[i] {
                Some(p) => data.o_m_i[p] * li,
                None => li,
            };
        }
    }
    Ok(())
}

/// Joint twist `S_i v_i` of body `i` in its own frame, from a velocity-like
/// vector `v` (length nv).
#[inline]
pub(crate) fn joint_motion(model: &Model, i: usize, v: &DVector<f64>) -> Motion {
    let iv = model.idx_v[i];
    match &model.joints[i] {
        JointKind::Revolute { axis } => Motion {
            linear: Vector3::zeros(),
            angular: axis.into_inner() * v[iv],
        },
        JointKind::FreeFlyer => Motion {
            linear: Vector3::new(v[iv], v[iv + 1], v[iv + 2]),
            angular: Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]),
        },
    }
}

pub(crate) fn check_q(model: &Model, data: &Data, q: &DVector<f64>) -> Result<(), ModelError> {
    data.check(model)?;
    check_len("q", q.len(), model.nq)
}

/// Body poses only.
///
/// Arguments: `q` (length `model.nq`). Writes `data.li_m_i[i]` (pose of
/// body `i` in its parent's frame) and `data.o_m_i[i]` (pose in the world
/// frame) for every body.
pub fn update_placements(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
) -> Result<(), ModelError> {
    check_q(model, data, q)?;
    for i in 0..model.nbodies() {
        place_body(model, data, i, q)?;
    }
    Ok(())
}

/// Poses and twists.
///
/// Arguments: `q` (length `model.nq`), `v` (length `model.nv`). Writes
/// `data.li_m_i`, `data.o_m_i` (as [`update_placements`]) and `data.v[i]`,
/// the twist of body `i` in its own frame. Must be called (with the current
/// `q`, `v`) before [`crate::body_jacobian`], [`crate::point_jacobian`],
/// [`crate::point_velocity`].
pub fn forward_kinematics(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(), ModelError> {
    check_q(model, data, q)?;
    check_len("v", v.len(), model.nv)?;
    for i in 0..model.nbodies() {
        place_body(model, data, i, q)?;
        let vj = joint_motion(model, i, v);
        data.v[i] = match model.parents[i] {
            Some(p) => data.li_m_i[i].inv_act_motion(&data.v[p]) + vj,
            None => vj,
        };
    }
    Ok(())
}

/// Poses, twists and spatial accelerations.
///
/// Arguments: `q` (length nq), `v` (length nv), `a` = dv/dt (length nv).
/// Writes what [`forward_kinematics`] writes plus `data.a[i]`, the spatial
/// acceleration of body `i` in its own frame (no gravity term). Must be
/// called before [`crate::point_acceleration`].
pub fn forward_kinematics_acc(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Result<(), ModelError> {
    check_q(model, data, q)?;
    check_len("v", v.len(), model.nv)?;
    check_len("a", a.len(), model.nv)?;
    for i in 0..model.nbodies() {
        place_body(model, data, i, q)?;
        let vj = joint_motion(model, i, v);
        let aj = joint_motion(model, i, a);
        let (vp, ap) = match model.parents[i] {
            Some(p) => (
                data.li_m_i[i].inv_act_motion(&data.v[p]),
                data.li_m_i[i].inv_act_motion(&data.a[p]),
            ),
            None => (Motion::zero(), Motion::zero()),
        };
        let vi = vp + vj;
        data.v[i] = vi;
        data.a[i] = ap + aj + vi.cross_motion(&vj);
    }
    Ok(())
}
