//! Jacobians and velocities/accelerations of body-fixed points.
//!
//! All of these read the poses (and twists/accelerations) stored in
//! [`Data`] by the last kinematics call: call [`crate::update_placements`]
//! (Jacobians) or [`crate::forward_kinematics`] (velocities; also fine for
//! Jacobians) or [`crate::forward_kinematics_acc`] (accelerations) with the
//! current `q`, `v`, `a` first. Any algorithm taking `q` also refreshes the
//! poses.

use nalgebra::{Matrix3xX, Matrix6xX, Vector3};

use crate::data::Data;
use crate::model::{JointKind, Model};
use crate::spatial::{Motion, SE3};
use crate::ModelError;

/// Calls `f(column, twist)` for each column of body `j`'s motion subspace,
/// the twist being transformed by `x` (frame of `j` → target frame).
#[inline]
fn for_each_column(model: &Model, j: usize, x: &SE3, mut f: impl FnMut(usize, Motion)) {
    let iv = model.idx_v[j];
    match &model.joints[j] {
        JointKind::Revolute { axis } => {
            f(
                iv,
                x.act_motion(&Motion::new(Vector3::zeros(), axis.into_inner())),
            );
        }
        JointKind::FreeFlyer => {
            for k in 0..6 {
                let mut s = Motion::zero();
                if k < 3 {
                    s.linear[k] = 1.0;
                } else {
                    s.angular[k - 3] = 1.0;
                }
                f(iv + k, x.act_motion(&s));
            }
        }
    }
}

/// The body Jacobian of body `i`: `J` (6 × nv) with `J v` = twist of body
/// `i` in its own frame (`data.v[i]`), rows `[linear; angular]`.
///
/// Needs the poses of the current `q` in `data` (see the module doc).
/// Result in `data.body_jacobian` (columns of joints that do not move body
/// `i` are zero). Error: `i` out of range.
pub fn body_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    i: usize,
) -> Result<&'a Matrix6xX<f64>, ModelError> {
    data.check(model)?;
    model.check_body(i)?;
    data.body_jacobian.as_mut_slice().fill(0.0);
    let i_m_o = data.o_m_i[i].inverse();
    let mut j = Some(i);
    while let Some(b) = j {
        let i_m_b = i_m_o * data.o_m_i[b];
        let jac = &mut data.body_jacobian;
        for_each_column(model, b, &i_m_b, |col, s| {
            jac.fixed_view_mut::<6, 1>(0, col).copy_from(&s.to_vector());
        });
        j = model.parents[b];
    }
    Ok(&data.body_jacobian)
}

/// The world-frame linear-velocity Jacobian (3 × nv) of the point fixed in
/// body `i` at `p_body` (body-`i` coordinates, m): `J v` = velocity of that
/// point in world axes.
///
/// Needs the poses of the current `q` in `data` (see the module doc).
/// Result in `data.point_jacobian`. Error: `i` out of range.
pub fn point_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    i: usize,
    p_body: &Vector3<f64>,
) -> Result<&'a Matrix3xX<f64>, ModelError> {
    data.check(model)?;
    model.check_body(i)?;
    data.point_jacobian.as_mut_slice().fill(0.0);
    let p_world = data.o_m_i[i].act_point(p_body);
    let mut j = Some(i);
    while let Some(b) = j {
        let jac = &mut data.point_jacobian;
        // Twist of joint column in world frame (about the world origin),
        // then the velocity of the world point p_world.
        for_each_column(model, b, &data.o_m_i[b], |col, s| {
            let v = s.linear + s.angular.cross(&p_world);
            jac.fixed_view_mut::<3, 1>(0, col).copy_from(&v);
        });
        j = model.parents[b];
    }
    Ok(&data.point_jacobian)
}

/// World-frame velocity (m/s) of the point fixed in body `i` at `p_body`
/// (body coordinates): `R_i (v_i + ω_i × p_body)`.
///
/// Needs [`crate::forward_kinematics`] (or any algorithm taking `q`, `v`)
/// first. Error: `i` out of range.
pub fn point_velocity(
    model: &Model,
    data: &Data,
    i: usize,
    p_body: &Vector3<f64>,
) -> Result<Vector3<f64>, ModelError> {
    data.check(model)?;
    model.check_body(i)?;
    let v = &data.v[i];
    Ok(data.o_m_i[i].rotation * (v.linear + v.angular.cross(p_body)))
}

/// World-frame (classical) acceleration (m/s²) of the point fixed in body
/// `i` at `p_body`: `R_i (a_i + α_i × p + ω_i × (v_i + ω_i × p))`.
///
/// Needs [`crate::forward_kinematics_acc`] first (it reads `data.a`, which
/// [`crate::aba`] and [`crate::rnea`] do not write). Error: `i` out of range.
pub fn point_acceleration(
    model: &Model,
    data: &Data,
    i: usize,
    p_body: &Vector3<f64>,
) -> Result<Vector3<f64>, ModelError> {
    data.check(model)?;
    model.check_body(i)?;
    let v = &data.v[i];
    let a = &data.a[i];
    let vp = v.linear + v.angular.cross(p_body);
    Ok(data.o_m_i[i].rotation * (a.linear + a.angular.cross(p_body) + v.angular.cross(&vp)))
}
