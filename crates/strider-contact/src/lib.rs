//! The floors of van Oort (2005) §2.3: the compliant floor of §2.3.2 and §2.4.2 (below),
//! the rigid floor of §2.3.1 and the hybrid floor of §2.3.3 ([`rigid`]). The compliant floor: an ellipsoid foot touching a
//! horizontal plane at its lowest point, with a Hunt–Crossley normal force, a
//! Stribeck/Coulomb/viscous friction law on the slip velocity and torsional friction about
//! the normal.
//!
//! Frames: everything here is in the **world frame** (x forward, y left, z up; the floor's
//! normal is +z) unless a name ends in `_body`. A foot's pose is given by its centre `center`
//! (world) and `rotation` (body-to-world, so `p_world = center + rotation * p_body`).
//! Signs: the penetration `d = floor_height - z_contact` is positive inside the floor and its
//! rate `d_dot` positive while sinking in; the returned force acts **on the foot**.
//!
//! The crate is pure mechanics on nalgebra types; the multibody side (mapping the wrench to a
//! body-frame spatial force, switching floors per foot) lives in `strider-biped`.
#![warn(missing_docs)]

mod ellipsoid;
mod friction;
pub mod rigid;

pub use ellipsoid::Ellipsoid;
pub use friction::{FloorParams, FloorParamsError};
pub use rigid::{ContactMode, FloorModel};

use nalgebra::{Matrix3, Vector2, Vector3};

/// The floor's shape: a horizontal plane, optionally with one step in x.
///
/// `Step { x, before, after }`: the floor is at height `before` for `x < x` and `after`
/// beyond (a step *down* has `after < before`). The contact is evaluated at the height under
/// the foot's lowest point, so a foot straddling the edge sees the height under that point;
/// the edge itself exerts no force (there is no vertical wall).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FloorShape {
    /// A flat floor at height `z` (m).
    Flat {
        /// Height of the floor surface (m).
        z: f64,
    },
    /// A single step across the walking direction.
    Step {
        /// Position of the edge along x (m).
        x: f64,
        /// Floor height for positions before the edge (m).
        before: f64,
        /// Floor height beyond the edge (m).
        after: f64,
    },
}

impl Default for FloorShape {
    fn default() -> Self {
        FloorShape::Flat { z: 0.0 }
    }
}

impl FloorShape {
    /// Height of the floor surface under the world point `(x, y)` (m).
    pub fn height_at(&self, x: f64, _y: f64) -> f64 {
        match *self {
            FloorShape::Flat { z } => z,
            FloorShape::Step {
                x: edge,
                before,
                after,
            } => {
                if x < edge {
                    before
                } else {
                    after
                }
            }
        }
    }
}

/// Where an ellipsoid foot touches (or would touch) the floor, and how that point moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// The ellipsoid's lowest point in the world frame (m).
    pub point: Vector3<f64>,
    /// The same point in the foot's body frame, relative to the ellipsoid centre (m).
    pub point_body: Vector3<f64>,
    /// Penetration `d = floor height - point.z` (m); positive inside the floor.
    pub penetration: f64,
    /// Material velocity of the body-fixed point at `point` (world frame, m/s).
    pub velocity: Vector3<f64>,
}

impl ContactPoint {
    /// Locates the lowest point of `foot` and the velocity of the foot's material point there.
    ///
    /// `velocity` and `angular_velocity` are the world-frame linear velocity of the ellipsoid
    /// centre and the foot's world-frame angular velocity. The material velocity (not the rate
    /// of the support point, which slides over the sole as the foot rolls) is what drives
    /// both the damping and the friction: rolling without slip gives zero slip velocity.
    pub fn locate(
        foot: &Ellipsoid,
        center: &Vector3<f64>,
        rotation: &Matrix3<f64>,
        velocity: &Vector3<f64>,
        angular_velocity: &Vector3<f64>,
        floor: &FloorShape,
    ) -> ContactPoint {
        let point_body = foot.support_point_body(&(rotation.transpose() * -Vector3::z()));
        let offset = rotation * point_body;
        let point = center + offset;
        let penetration = floor.height_at(point.x, point.y) - point.z;
        ContactPoint {
            point,
            point_body,
            penetration,
            velocity: velocity + angular_velocity.cross(&offset),
        }
    }

    /// Penetration rate `d_dot = -v_z` of the material point (m/s); positive while sinking in.
    pub fn penetration_rate(&self) -> f64 {
        -self.velocity.z
    }

    /// Tangential (slip) velocity of the material point, (x, y) world (m/s).
    pub fn slip_velocity(&self) -> Vector2<f64> {
        Vector2::new(self.velocity.x, self.velocity.y)
    }
}

/// The floor's reaction on one foot: a force through the contact point and a torque about the
/// floor normal (world frame, acting on the foot).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactForce {
    /// Normal force `F_N` (N), `>= 0`.
    pub normal: f64,
    /// Tangential friction force (x, y) world (N); opposes the slip velocity.
    pub friction: Vector2<f64>,
    /// Torsional friction torque about +z (N m); opposes the spin about the normal.
    pub torsion: f64,
}

impl ContactForce {
    /// Force vector on the foot, world frame (N).
    pub fn force(&self) -> Vector3<f64> {
        Vector3::new(self.friction.x, self.friction.y, self.normal)
    }

    /// Torque on the foot about a reference point `origin` (world frame, N m), for the force
    /// acting at `point`: `(point - origin) x F + torsion e_z`.
    pub fn torque_about(&self, point: &Vector3<f64>, origin: &Vector3<f64>) -> Vector3<f64> {
        (point - origin).cross(&self.force()) + Vector3::new(0.0, 0.0, self.torsion)
    }
}

/// Evaluates the floor's reaction at a located contact point.
///
/// `spin` is the foot's angular velocity about the floor normal (rad/s, world z). Zero force
/// when the point is not inside the floor.
pub fn contact_force(params: &FloorParams, contact: &ContactPoint, spin: f64) -> ContactForce {
    let normal = params.normal_force(contact.penetration, contact.penetration_rate());
    if normal == 0.0 {
        return ContactForce::default();
    }
    ContactForce {
        normal,
        friction: params.friction_force(normal, &contact.slip_velocity()),
        torsion: params.torsion_torque(normal, spin),
    }
}

/// A per-foot floor switch with the deferred switch-on of the thesis' model.
///
/// Switching the floor off takes effect at once. Switching it on while the foot is below the
/// floor surface would shoot the foot out, so it is *armed* and takes effect only once the
/// foot's lowest point is at or above the floor (the caller reports that with
/// [`FloorSwitch::update`], typically at a located event `penetration = 0`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct FloorSwitch {
    /// Whether the floor acts on the foot now.
    pub active: bool,
    /// Whether a switch-on waits for the foot to come out of the floor.
    pub armed: bool,
}

impl FloorSwitch {
    /// A switch that is on.
    pub fn on() -> Self {
        FloorSwitch {
            active: true,
            armed: false,
        }
    }

    /// Requests the floor on or off, given the foot's current penetration (m).
    pub fn request(&mut self, on: bool, penetration: f64) {
        if !on {
            self.active = false;
            self.armed = false;
        } else if !self.active {
            if penetration > 0.0 {
                self.armed = true;
            } else {
                self.active = true;
                self.armed = false;
            }
        }
    }

    /// Completes an armed switch-on once the foot is out of the floor. Returns whether the
    /// switch changed.
    pub fn update(&mut self, penetration: f64) -> bool {
        if self.armed && penetration <= 0.0 {
            self.active = true;
            self.armed = false;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deferred_switch_on_waits_for_the_foot_to_leave_the_floor() {
        let mut s = FloorSwitch::default();
        s.request(true, 0.004);
        assert!(!s.active && s.armed);
        assert!(!s.update(0.001));
        assert!(s.update(-1e-9));
        assert!(s.active && !s.armed);
        s.request(false, -0.1);
        assert!(!s.active && !s.armed);
        s.request(true, -0.1);
        assert!(s.active);
    }

    #[test]
    fn rolling_without_slip_has_zero_slip_velocity() {
        // A sphere of radius r rolling in +x: centre speed r*w, angular velocity w about +y.
        let foot = Ellipsoid::new(0.1, 0.1, 0.1).unwrap();
        let w = 3.0;
        let c = ContactPoint::locate(
            &foot,
            &Vector3::new(0.0, 0.0, 0.1),
            &Matrix3::identity(),
            &Vector3::new(0.1 * w, 0.0, 0.0),
            &Vector3::new(0.0, w, 0.0),
            &FloorShape::default(),
        );
        assert!(c.slip_velocity().norm() < 1e-15);
        assert!(c.penetration.abs() < 1e-15);
    }

    #[test]
    fn step_floor_changes_height_at_the_edge() {
        let f = FloorShape::Step {
            x: 1.0,
            before: 0.0,
            after: -0.02,
        };
        assert_eq!(f.height_at(0.99, 0.0), 0.0);
        assert_eq!(f.height_at(1.0, 0.0), -0.02);
    }
}
