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
                    inertia: inertia(
                        c.hip.mass,
                        Vector3::new(0.0, s * c.hip_link_centre(), 0.0),
                        c.hip.inertia,
                    ),
                })
                .map_err(err)?;
            let upper = b
                .add_body(BodyDesc {
                    name: name("upper_leg"),
                    parent: Some(hip),
                    joint: JointKind::Revolute {
                        axis: Unit::new_unchecked(Vector3::new(s, 0.0, 0.0)),
                    },
                    placement: SE3::from_translation(Vector3::new(0.0, s * c.splay_offset, 0.0)),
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

    /// The lowest point of `side`'s foot (the ellipsoid's support point along -z) and its
    /// material velocity, world frame, at `(q, v)` (lengths [`NQ`], [`NV`]; quaternion
    /// normalised), with the penetration of the model's floor there.
    pub fn foot_contact(
        &self,
        q: &[f64],
        v: &[f64],
        side: Side,
    ) -> Result<strider_contact::ContactPoint, BipedError> {
        let mut data = strider_multibody::Data::new(&self.model);
        let q = nalgebra::DVector::from_column_slice(q);
        let v = nalgebra::DVector::from_column_slice(v);
        strider_multibody::forward_kinematics(&self.model, &mut data, &q, &v)
            .map_err(|e| BipedError::State(e.to_string()))?;
        let i = Biped::foot_body(side);
        let (pose, twist) = (data.o_m_i[i], data.v[i]);
        let r = pose.rotation;
        Ok(strider_contact::ContactPoint::locate(
            &self.foot,
            &pose.translation,
            &r,
            &(r * twist.linear),
            &(r * twist.angular),
            &self.config.floor_shape,
        ))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splay_offset_moves_the_splay_joint_and_the_hip_link_out() {
        // Hip joints at ±0.15 with the splay joints 0.05 further out is the same mechanism
        // as hip joints at ±0.20 (the hip axis is along y), so the two trees must agree
        // in every body's pose and every inertia's world position.
        let offset = Biped::new(BipedConfig {
            splay_offset: 0.05,
            ..BipedConfig::default()
        })
        .unwrap();
        let wide = Biped::new(BipedConfig {
            hip_width: 0.4,
            ..BipedConfig::default()
        })
        .unwrap();
        assert!((offset.config.splay_joint_y() - 0.2).abs() < 1e-15);
        let mut q = offset.standing_q(0.0);
        for (j, a) in [0.3, -0.2, 0.4, -0.25, -0.3, 0.1, 0.0, 0.2]
            .iter()
            .enumerate()
        {
            q[Biped::q_index(j)] = *a;
        }
        let mut d1 = strider_multibody::Data::new(&offset.model);
        let mut d2 = strider_multibody::Data::new(&wide.model);
        strider_multibody::update_placements(&offset.model, &mut d1, &q).unwrap();
        strider_multibody::update_placements(&wide.model, &mut d2, &q).unwrap();
        for i in 0..offset.model.nbodies() {
            let com = |m: &Model, d: &strider_multibody::Data| {
                d.o_m_i[i].translation + d.o_m_i[i].rotation * m.inertias[i].lever
            };
            let (a, b) = (com(&offset.model, &d1), com(&wide.model, &d2));
            // The hip bodies differ by the hip joint's position only, which the link's
            // lever (0.05 outward) makes up.
            assert!((a - b).norm() < 1e-14, "body {i}: {a} vs {b}");
            if !Side::BOTH.iter().any(|s| crate::layout::hip_body(*s) == i) {
                let (p, r) = (d1.o_m_i[i].translation, d2.o_m_i[i].translation);
                assert!((p - r).norm() < 1e-14, "body {i} frame: {p} vs {r}");
            }
        }
        // The splayed foot is 0.05 further out than with the splay joint on the hip joint.
        let base = Biped::new(BipedConfig::default()).unwrap();
        for side in Side::BOTH {
            let v = [0.0; NV];
            let dy = offset.foot_contact(q.as_slice(), &v, side).unwrap().point.y
                - base.foot_contact(q.as_slice(), &v, side).unwrap().point.y;
            assert!((dy - side.sign() * 0.05).abs() < 1e-12, "{side:?}: {dy}");
        }
        // The hip link never reaches past half its length from the hip joint.
        let far = BipedConfig {
            splay_offset: 0.1,
            ..BipedConfig::default()
        };
        assert_eq!(far.hip_link_centre(), 0.05);
        assert!(BipedConfig {
            splay_offset: -0.01,
            ..BipedConfig::default()
        }
        .validate()
        .unwrap_err()
        .to_string()
        .contains("splay_offset = -0.01"));
    }
}
