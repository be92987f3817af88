//! Builds the multibody tree of the biped from its configuration (see the crate docs for
//! frames, coordinates and signs).

use nalgebra::{Matrix3, Unit, Vector3};
use strider_contact::Ellipsoid;
use strider_multibody::{BodyDesc, Inertia, JointKind, Model, ModelBuilder, SE3};

use crate::{BipedConfig, BipedError};

pub use crate::layout::{torso_orientation, Joint, Side, BODY_NAMES, JOINT_NAMES, NQ, NV};

/// The biped: its configuration, the multibody model built from it and the foot geometry.
#[derive(Clone, Debug)]
pub struct Biped {
    /// The configuration it was built from (validated).
    pub config: BipedConfig,
    /// The multibody tree (bodies in [`BODY_NAMES`] order).
    pub model: Model,
    /// The foot ellipsoid (both feet alike).
    pub foot: Ellipsoid,
}

fn inertia(mass: f64, lever: Vector3<f64>, diag: [f64; 3]) -> Inertia {
    Inertia {
        mass,
        lever,
        rotational: Matrix3::from_diagonal(&Vector3::from(diag)),
    }
}

impl Biped {
    /// Validates `config` and builds the tree.
    pub fn new(config: BipedConfig) -> Result<Self, BipedError> {
        config.validate()?;
        let c = &config;
        let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -c.gravity));
        let err = |e: strider_multibody::ModelError| BipedError::Model(e.to_string());
        let torso = b
            .add_body(BodyDesc {
                name: "torso".into(),
                parent: None,
                joint: JointKind::FreeFlyer,
                placement: SE3::identity(),
                inertia: inertia(c.torso.mass, Vector3::zeros(), c.torso.inertia),
            })
            .map_err(err)?;
        let y = Unit::new_unchecked(Vector3::y());
        for side in Side::BOTH {
            let s = side.sign();
            let name = |part: &str| format!("{}_{part}", if s > 0.0 { "left" } else { "right" });
            let hip = b
                .add_body(BodyDesc {
                    name: name("hip"),
                    parent: Some(torso),
                    joint: JointKind::Revolute { axis: y },
                    placement: SE3::from_translation(Vector3::new(0.0, s * c.hip_width / 2.0, 0.0)),
                    inertia: inertia(c.hip.mass, Vector3::zeros(), c.hip.inertia),
                })
                .map_err(err)?;
            let upper = b
                .add_body(BodyDesc {
                    name: name("upper_leg"),
                    parent: Some(hip),
                    joint: JointKind::Revolute {
                        axis: Unit::new_unchecked(Vector3::new(s, 0.0, 0.0)),
                    },
                    placement: SE3::identity(),
                    inertia: inertia(
                        c.upper_leg.mass,
                        Vector3::new(0.0, 0.0, -c.upper_leg_length / 2.0),
                        c.upper_leg.inertia,
                    ),
                })
                .map_err(err)?;
            let lower = b
                .add_body(BodyDesc {
                    name: name("lower_leg"),
                    parent: Some(upper),
                    joint: JointKind::Revolute { axis: y },
                    placement: SE3::from_translation(Vector3::new(0.0, 0.0, -c.upper_leg_length)),
                    inertia: inertia(
                        c.lower_leg.mass,
                        Vector3::new(0.0, 0.0, -c.lower_leg_length / 2.0),
                        c.lower_leg.inertia,
                    ),
                })
                .map_err(err)?;
            b.add_body(BodyDesc {
                name: name("foot"),
                parent: Some(lower),
                joint: JointKind::Revolute { axis: y },
                placement: SE3::from_translation(Vector3::new(0.0, 0.0, -c.lower_leg_length)),
                inertia: inertia(c.foot.mass, Vector3::zeros(), c.foot.inertia),
            })
            .map_err(err)?;
        }
        let model = b.build().map_err(err)?;
        let [a, bb, cc] = c.foot.semi_axes;
        let foot = Ellipsoid::new(a, bb, cc).map_err(|e| BipedError::Config(e.to_string()))?;
        Ok(Biped {
            config,
            model,
            foot,
        })
    }

    /// Body index of `side`'s foot in the tree ([`crate::layout::foot_body`]).
    pub fn foot_body(side: Side) -> usize {
        crate::layout::foot_body(side)
    }

    /// Index of joint `j` in `q` (configuration vector; [`crate::layout::q::JOINTS`]).
    pub fn q_index(j: usize) -> usize {
        crate::layout::q::JOINTS.start + j
    }

    /// Index of joint `j` in `v` (velocity vector; [`crate::layout::v::JOINTS`]).
    pub fn v_index(j: usize) -> usize {
        crate::layout::v::JOINTS.start + j
    }

    /// Upright standing configuration: all joints at `joints`, the torso level, its
    /// position such that both feet (at zero ankle angle) touch a flat floor at `z = 0`
    /// with penetration `penetration` (m).
    pub fn standing_q(&self, penetration: f64) -> nalgebra::DVector<f64> {
        let mut q = nalgebra::DVector::zeros(NQ);
        q[2] = self.config.standing_hip_height() - penetration;
        q[6] = 1.0;
        q
    }
}
