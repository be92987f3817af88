//! The constant kinematic tree ([`Model`]) and its builder.

use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::spatial::{Inertia, SE3};
use crate::ModelError;

/// The joint that connects a body to its parent (or to the world).
///
/// **Conventions.** The joint frame is the body frame. Its pose in the
/// parent body frame is `placement * joint_transform(q)`, where `placement`
/// is [`BodyDesc::placement`] and `joint_transform` is:
///
/// * `Revolute { axis }`: a rotation by `q` (rad, right-handed: positive `q`
///   turns counter-clockwise seen from the tip of `axis`) about `axis`, a
///   unit vector in the joint (= body) frame, which is the same in the
///   placement frame since it is the rotation axis. `nq = nv = 1`; the
///   velocity is `dq/dt` (rad/s); the joint's motion subspace in the body
///   frame is the single twist `S = [0; axis]`.
/// * `FreeFlyer`: `q = [x, y, z, qx, qy, qz, qw]` (`nq = 7`): position of the
///   body frame origin in the placement frame (the world frame when the
///   placement is the identity, the usual case) and the unit quaternion
///   `(qx, qy, qz, qw)` (Hamilton, scalar last) of the body's orientation.
///   `v = [vx, vy, vz, wx, wy, wz]` (`nv = 6`) is the body twist **in the
///   body frame**, linear first: the velocity of the body-frame origin and
///   the angular velocity, both in body axes (Pinocchio's free-flyer
///   convention). Its motion subspace is the 6×6 identity in the body frame.
///   Only a root body (parent `None`) may carry it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Six-DOF floating base, see the type's doc.
    FreeFlyer,
    /// One rotational DOF about `axis` (unit, body frame).
    Revolute {
        /// The rotation axis in the joint (= body) frame.
        axis: Unit<Vector3<f64>>,
    },
}

impl JointKind {
    /// A revolute joint about the x axis.
    pub fn revolute_x() -> Self {
        JointKind::Revolute {
            axis: Vector3::x_axis(),
        }
    }
    /// A revolute joint about the y axis.
    pub fn revolute_y() -> Self {
        JointKind::Revolute {
            axis: Vector3::y_axis(),
        }
    }
    /// A revolute joint about the z axis.
    pub fn revolute_z() -> Self {
        JointKind::Revolute {
            axis: Vector3::z_axis(),
        }
    }
    /// Number of configuration coordinates (7 or 1).
    pub fn nq(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 7,
            JointKind::Revolute { .. } => 1,
        }
    }
    /// Number of velocity coordinates (6 or 1).
    pub fn nv(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 6,
            JointKind::Revolute { .. } => 1,
        }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(rename = "JointKind")]
enum JointRepr {
    FreeFlyer,
    Revolute { axis: [f64; 3] },
}

impl Serialize for JointKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            JointKind::FreeFlyer => JointRepr::FreeFlyer,
            JointKind::Revolute { axis } => JointRepr::Revolute {
                axis: axis.into_inner().into(),
            },
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for JointKind {
    /// The axis is taken as given; [`ModelBuilder::add_body`] refuses a
    /// non-unit one.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match JointRepr::deserialize(d)? {
            JointRepr::FreeFlyer => JointKind::FreeFlyer,
            JointRepr::Revolute { axis } => JointKind::Revolute {
                axis: Unit::new_unchecked(Vector3::from(axis)),
            },
        })
    }
}

/// The description of one body, as given to [`ModelBuilder::add_body`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyDesc {
    /// Unique, non-empty name.
    pub name: String,
    /// Index of the parent body (a body added earlier), `None` = the world.
    pub parent: Option<usize>,
    /// The joint to the parent.
    pub joint: JointKind,
    /// Pose of this body's joint frame in the parent body frame (in the
    /// world frame for a root) at `q = 0` of the joint (`parent_M_joint`).
    pub placement: SE3,
    /// Inertia of the body in its own (joint) frame.
    pub inertia: Inertia,
}

/// Collects [`BodyDesc`]s and checks them; [`ModelBuilder::build`] gives the [`Model`].
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    gravity: Vector3<f64>,
    bodies: Vec<BodyDesc>,
}

impl ModelBuilder {
    /// A builder for a model under `gravity` (world frame, m/s²; a biped on
    /// Earth passes `(0, 0, -9.81)`).
    pub fn new(gravity: Vector3<f64>) -> Self {
        Self {
            gravity,
            bodies: Vec::new(),
        }
    }

    /// Checks and appends a body; returns its index (bodies are numbered in
    /// the order added, so parents always precede children).
    ///
    /// Errors: empty/duplicate name, parent index not of an earlier body,
    /// a free flyer with a parent, an axis that is not a finite unit vector,
    /// a placement that is not a proper rigid transform, an invalid inertia
    /// (see [`Inertia::validate`]).
    pub fn add_body(&mut self, desc: BodyDesc) -> Result<usize, ModelError> {
        let name = &desc.name;
        if name.is_empty() || self.bodies.iter().any(|b| &b.name == name) {
            return Err(ModelError::InvalidName { name: name.clone() });
        }
        if let Some(p) = desc.parent {
            if p >= self.bodies.len() {
                return Err(ModelError::ParentOutOfRange {
                    body: name.clone(),
                    parent: p,
                    nbodies: self.bodies.len(),
                });
            }
            if desc.joint == JointKind::FreeFlyer {
                return Err(ModelError::FreeFlyerNotRoot {
                    body: name.clone(),
                    parent: p,
                });
            }
        }
        if let JointKind::Revolute { axis } = &desc.joint {
            let a = axis.into_inner();
            let norm = a.norm();
            if !(norm.is_finite() && (norm - 1.0).abs() <= 1e-9) {
                return Err(ModelError::InvalidAxis {
                    body: name.clone(),
                    axis: a.into(),
                    norm,
                });
            }
        }
        if let Some(reason) = desc.placement.rigidity_error() {
            return Err(ModelError::InvalidPlacement {
                body: name.clone(),
                reason,
            });
        }
        desc.inertia.validate_named(name)?;
        self.bodies.push(desc);
        Ok(self.bodies.len() - 1)
    }

    /// The model. Errors: no bodies, or a non-finite gravity.
    pub fn build(self) -> Result<Model, ModelError> {
        if self.bodies.is_empty() {
            return Err(ModelError::EmptyModel);
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(ModelError::InvalidGravity {
                gravity: self.gravity.into(),
            });
        }
        let n = self.bodies.len();
        let mut m = Model {
            names: Vec::with_capacity(n),
            parents: Vec::with_capacity(n),
            joints: Vec::with_capacity(n),
            placements: Vec::with_capacity(n),
            inertias: Vec::with_capacity(n),
            idx_q: Vec::with_capacity(n),
            idx_v: Vec::with_capacity(n),
            nq: 0,
            nv: 0,
            gravity: self.gravity,
        };
        for b in self.bodies {
            m.idx_q.push(m.nq);
            m.idx_v.push(m.nv);
            m.nq += b.joint.nq();
            m.nv += b.joint.nv();
            m.names.push(b.name);
            m.parents.push(b.parent);
            m.joints.push(b.joint);
            m.placements.push(b.placement);
            m.inertias.push(b.inertia);
        }
        Ok(m)
    }
}

/// A kinematic tree of rigid bodies: constant once built (Pinocchio's
/// `Model`). Per-body vectors are indexed by body index (order of
/// [`ModelBuilder::add_body`]; a parent's index is always smaller than its
/// children's). The world frame is the inertial frame in which `gravity`
/// and all `o_m_i` poses are expressed.
///
/// The fields are public for reading; changing them after `build` bypasses
/// the builder's checks (a parent index out of range would then panic).
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Body names.
    pub names: Vec<String>,
    /// Parent of each body (`None` = attached to the world).
    pub parents: Vec<Option<usize>>,
    /// Joint of each body.
    pub joints: Vec<JointKind>,
    /// `parent_M_joint` at `q = 0`, see [`BodyDesc::placement`].
    pub placements: Vec<SE3>,
    /// Inertia of each body in its own frame.
    pub inertias: Vec<Inertia>,
    /// First index of each body's joint in `q`.
    pub idx_q: Vec<usize>,
    /// First index of each body's joint in `v` (and in `tau`, `a`, rows of `M`).
    pub idx_v: Vec<usize>,
    /// Length of configuration vectors.
    pub nq: usize,
    /// Length of velocity, acceleration and torque vectors.
    pub nv: usize,
    /// Gravity acceleration in the world frame (m/s²).
    pub gravity: Vector3<f64>,
}

impl Model {
    /// Number of bodies.
    pub fn nbodies(&self) -> usize {
        self.names.len()
    }

    /// Index of the body called `name`.
    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Body names in index order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Sum of all body masses (kg).
    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().map(|i| i.mass).sum()
    }

    /// True when body `j` is body `i` or one of its ancestors (so that joint
    /// `j` moves body `i`). Out-of-range indices give `false`.
    pub fn supports(&self, j: usize, i: usize) -> bool {
        if i >= self.nbodies() || j > i {
            return false;
        }
        let mut k = Some(i);
        while let Some(b) = k {
            if b == j {
                return true;
            }
            k = self.parents[b];
        }
        false
    }

    pub(crate) fn check_body(&self, i: usize) -> Result<(), ModelError> {
        if i < self.nbodies() {
            Ok(())
        } else {
            Err(ModelError::BodyOutOfRange {
                index: i,
                nbodies: self.nbodies(),
            })
        }
    }
}
