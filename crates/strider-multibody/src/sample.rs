//! Sample models shared by tests, benchmarks and examples (in the spirit of
//! Pinocchio's sample models).

use nalgebra::{Unit, Vector3};

use crate::model::{BodyDesc, JointKind, Model, ModelBuilder};
use crate::spatial::{Inertia, SE3};
use crate::ModelError;

/// A 14-DOF model shaped like a biped (9 bodies, nq = 15, nv = 14), gravity
/// `(0, 0, -9.81)`, z up, x forward, y to the left.
///
/// * `torso`: free flyer, 3 kg box 0.1 × 0.3 × 0.1 m (x, y, z), COM at its origin.
/// * per leg (`left_*` at y = +0.15, `right_*` at y = -0.15):
///   * `*_hip`: revolute about y at (0, ±0.15, 0) of the torso, 0.3 kg
///     (0.05 m cube);
///   * `*_upper_leg`: revolute about ±x (splay; +x left, -x right) at the
///     same point, 0.7 kg rod of length 0.5 m and radius 0.03 m, COM 0.25 m below;
///   * `*_lower_leg`: knee, revolute about y 0.5 m below the hip, same rod;
///   * `*_foot`: ankle, revolute about y 0.5 m below the knee, 0.2 kg solid
///     ellipsoid with semi-axes (0.1, 0.04, 0.02) m, COM at the ankle.
///
/// Body order: torso, then left hip, upper, lower, foot, then the right leg.
pub fn biped_like() -> Model {
    // The description is constant and valid; the fallible build cannot fail.
    match build_biped_like() {
        Ok(m) => m,
        Err(e) => unreachable!("sample::biped_like is invalid: {e}"),
    }
}

fn build_biped_like() -> Result<Model, ModelError> {
    let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -9.81));
    let torso = b.add_body(BodyDesc {
        name: "torso".into(),
        parent: None,
        joint: JointKind::FreeFlyer,
        placement: SE3::identity(),
        inertia: Inertia::from_box(3.0, 0.1, 0.3, 0.1)?,
    })?;
    let rod = Inertia::from_cylinder(0.7, 0.03, 0.5)?
        .transform(&SE3::from_translation(Vector3::new(0.0, 0.0, -0.25)));
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        let hip = b.add_body(BodyDesc {
            name: format!("{side}_hip"),
            parent: Some(torso),
            joint: JointKind::revolute_y(),
            placement: SE3::from_translation(Vector3::new(0.0, 0.15 * sign, 0.0)),
            inertia: Inertia::from_box(0.3, 0.05, 0.05, 0.05)?,
        })?;
        let upper = b.add_body(BodyDesc {
            name: format!("{side}_upper_leg"),
            parent: Some(hip),
            joint: JointKind::Revolute {
                axis: Unit::new_normalize(Vector3::new(sign, 0.0, 0.0)),
            },
            placement: SE3::identity(),
            inertia: rod,
        })?;
        let lower = b.add_body(BodyDesc {
            name: format!("{side}_lower_leg"),
            parent: Some(upper),
            joint: JointKind::revolute_y(),
            placement: SE3::from_translation(Vector3::new(0.0, 0.0, -0.5)),
            inertia: rod,
        })?;
        b.add_body(BodyDesc {
            name: format!("{side}_foot"),
            parent: Some(lower),
            joint: JointKind::revolute_y(),
            placement: SE3::from_translation(Vector3::new(0.0, 0.0, -0.5)),
            inertia: Inertia::from_ellipsoid(0.2, 0.1, 0.04, 0.02)?,
        })?;
    }
    b.build()
}
