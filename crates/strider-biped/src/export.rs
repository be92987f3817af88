//! Writes the biped in the ecosystem's formats, so it loads in Pinocchio and Drake (URDF)
//! and MuJoCo (MJCF) with the same bodies, joints, frames, masses and inertias.
//!
//! Both files describe exactly [`Biped::model`]: every body frame is its joint frame, the
//! inertial origin is the body's centre of mass, joint axes are unit vectors in the body
//! frame. Names are [`crate::BODY_NAMES`] and [`crate::JOINT_NAMES`].
//! - URDF has no floating joint: the root link `torso` is free when loaded with a
//!   free-flyer root (Pinocchio: `buildModelFromUrdf(path, JointModelFreeFlyer())`). URDF has
//!   no ellipsoid either, so the foot's visual is the ellipsoid's bounding box (visual only;
//!   the inertia is the ellipsoid's).
//! - MJCF: `torso` carries a `freejoint`; the feet are `ellipsoid` geoms, the other links
//!   boxes with contacts disabled, and a floor plane. MuJoCo's own contact model is not the
//!   thesis' floor: the file is for kinematics, inertia and visual inspection.

use std::fmt::Write;

use nalgebra::{Matrix3, Vector3};
use strider_multibody::JointKind;

use crate::model::{Biped, BODY_NAMES};

/// A body's visual shape: full box sizes or ellipsoid semi-axes (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A box with full edge lengths.
    Box([f64; 3]),
    /// An ellipsoid with semi-axes.
    Ellipsoid([f64; 3]),
}

/// Which format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Unified Robot Description Format.
    Urdf,
    /// MuJoCo's MJCF.
    Mjcf,
}

fn v3(v: &Vector3<f64>) -> String {
    format!("{:e} {:e} {:e}", v.x, v.y, v.z)
}

/// Roll-pitch-yaw (URDF's fixed-axis x, then y, then z) of a rotation matrix.
fn rpy(r: &Matrix3<f64>) -> Vector3<f64> {
    let (roll, pitch, yaw) = nalgebra::Rotation3::from_matrix_unchecked(*r).euler_angles();
    Vector3::new(roll, pitch, yaw)
}

impl Biped {
    /// Visual shape and its centre (body frame) of each body, in [`BODY_NAMES`] order.
    pub fn shapes(&self) -> Vec<(Shape, Vector3<f64>)> {
        let c = &self.config;
        let mut out = vec![(Shape::Box(c.torso.size), Vector3::zeros())];
        for side in crate::Side::BOTH {
            out.push((
                Shape::Box(c.hip.size),
                Vector3::new(0.0, side.sign() * c.hip_link_centre(), 0.0),
            ));
            out.push((
                Shape::Box(c.upper_leg.size),
                Vector3::new(0.0, 0.0, -c.upper_leg_length / 2.0),
            ));
            out.push((
                Shape::Box(c.lower_leg.size),
                Vector3::new(0.0, 0.0, -c.lower_leg_length / 2.0),
            ));
            out.push((Shape::Ellipsoid(c.foot.semi_axes), Vector3::zeros()));
        }
        out
    }

    /// The model in `format`, as the file's text.
    pub fn export(&self, format: Format) -> String {
        match format {
            Format::Urdf => self.to_urdf(),
            Format::Mjcf => self.to_mjcf(),
        }
    }

    fn joint_name(&self, body: usize) -> String {
        // Body i > 0 is driven by joint i - 1 (JOINT_NAMES order).
        crate::JOINT_NAMES[body - 1].to_string()
    }

    fn to_urdf(&self) -> String {
        let m = &self.model;
        let shapes = self.shapes();
        let mut s = String::new();
        let _ = writeln!(s, "<?xml version=\"1.0\"?>");
        let _ = writeln!(
            s,
            "<!-- Strider 8-DOF biped (van Oort 2005, ch. 2). Root link 'torso' is floating. -->"
        );
        let _ = writeln!(s, "<robot name=\"strider_biped\">");
        for (i, name) in BODY_NAMES.iter().enumerate() {
            let inertia = &m.inertias[i];
            let r = &inertia.rotational;
            let (shape, centre) = shapes[i];
            let size = match shape {
                Shape::Box(size) => size,
                Shape::Ellipsoid(a) => [2.0 * a[0], 2.0 * a[1], 2.0 * a[2]],
            };
            let _ = writeln!(s, "  <link name=\"{name}\">");
            let _ = writeln!(s, "    <inertial>");
            let _ = writeln!(
                s,
                "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>",
                v3(&inertia.lever)
            );
            let _ = writeln!(s, "      <mass value=\"{:e}\"/>", inertia.mass);
            let _ = writeln!(
                s,
                "      <inertia ixx=\"{:e}\" ixy=\"{:e}\" ixz=\"{:e}\" iyy=\"{:e}\" iyz=\"{:e}\" izz=\"{:e}\"/>",
                r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 1)], r[(1, 2)], r[(2, 2)]
            );
            let _ = writeln!(s, "    </inertial>");
            let _ = writeln!(s, "    <visual>");
            let _ = writeln!(s, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", v3(&centre));
            let _ = writeln!(
                s,
                "      <geometry><box size=\"{:e} {:e} {:e}\"/></geometry>",
                size[0], size[1], size[2]
            );
            let _ = writeln!(s, "    </visual>");
            let _ = writeln!(s, "  </link>");
        }
        for (i, name) in BODY_NAMES.iter().enumerate().take(m.nbodies()).skip(1) {
            let parent = m.parents[i].map(|p| BODY_NAMES[p]).unwrap_or("world");
            let pl = &m.placements[i];
            let JointKind::Revolute { axis } = m.joints[i] else {
                continue;
            };
            let jname = self.joint_name(i);
            let knee = jname.ends_with("knee");
            // Every joint is `revolute`: a `continuous` joint becomes a (cos, sin) pair in
            // Pinocchio (nq = 2), which would break the one-angle-per-joint layout.
            let _ = writeln!(s, "  <joint name=\"{jname}\" type=\"revolute\">");
            let _ = writeln!(s, "    <parent link=\"{parent}\"/>");
            let _ = writeln!(s, "    <child link=\"{name}\"/>");
            let _ = writeln!(
                s,
                "    <origin xyz=\"{}\" rpy=\"{}\"/>",
                v3(&pl.translation),
                v3(&rpy(&pl.rotation))
            );
            let _ = writeln!(s, "    <axis xyz=\"{}\"/>", v3(&axis.into_inner()));
            // Only the knees have end stops in the model; the others get +-pi, which URDF's
            // revolute type requires and which no joint reaches.
            let [lo, hi] = if knee {
                self.config.joints.knee_range
            } else {
                [-std::f64::consts::PI, std::f64::consts::PI]
            };
            let _ = writeln!(
                s,
                "    <limit lower=\"{lo:e}\" upper=\"{hi:e}\" effort=\"1000\" velocity=\"100\"/>"
            );
            let _ = writeln!(s, "  </joint>");
        }
        let _ = writeln!(s, "</robot>");
        s
    }

    fn to_mjcf(&self) -> String {
        let m = &self.model;
        let shapes = self.shapes();
        let mut s = String::new();
        let g = m.gravity;
        let _ = writeln!(s, "<!-- Strider 8-DOF biped (van Oort 2005, ch. 2). -->");
        let _ = writeln!(s, "<mujoco model=\"strider_biped\">");
        let _ = writeln!(
            s,
            "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>"
        );
        let _ = writeln!(s, "  <option gravity=\"{}\" timestep=\"0.0005\"/>", v3(&g));
        let _ = writeln!(s, "  <worldbody>");
        let _ = writeln!(
            s,
            "    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" rgba=\"0.8 0.8 0.8 1\"/>"
        );
        let q0 = self.standing_q(0.0);
        // Children of each body, to nest the tree.
        fn body(
            b: &Biped,
            i: usize,
            depth: usize,
            shapes: &[(Shape, Vector3<f64>)],
            pos: Vector3<f64>,
            s: &mut String,
        ) {
            let m = &b.model;
            let pad = "  ".repeat(depth);
            let pl = &m.placements[i];
            let q = nalgebra::UnitQuaternion::from_matrix(&pl.rotation);
            let _ = writeln!(
                s,
                "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{:e} {:e} {:e} {:e}\">",
                BODY_NAMES[i],
                v3(&pos),
                q.w,
                q.i,
                q.j,
                q.k
            );
            match m.joints[i] {
                JointKind::FreeFlyer => {
                    let _ = writeln!(s, "{pad}  <freejoint name=\"root\"/>");
                }
                JointKind::Revolute { axis } => {
                    let jname = b.joint_name(i);
                    let range = if jname.ends_with("knee") {
                        let [lo, hi] = b.config.joints.knee_range;
                        format!(" range=\"{lo:e} {hi:e}\"")
                    } else {
                        String::new()
                    };
                    let _ = writeln!(
                        s,
                        "{pad}  <joint name=\"{jname}\" type=\"hinge\" axis=\"{}\"{range}/>",
                        v3(&axis.into_inner())
                    );
                }
            }
            let inr = &m.inertias[i];
            let r = &inr.rotational;
            let _ = writeln!(
                s,
                "{pad}  <inertial pos=\"{}\" mass=\"{:e}\" fullinertia=\"{:e} {:e} {:e} {:e} {:e} {:e}\"/>",
                v3(&inr.lever),
                inr.mass,
                r[(0, 0)], r[(1, 1)], r[(2, 2)], r[(0, 1)], r[(0, 2)], r[(1, 2)]
            );
            let (shape, centre) = shapes[i];
            match shape {
                Shape::Box(size) => {
                    let _ = writeln!(
                        s,
                        "{pad}  <geom type=\"box\" pos=\"{}\" size=\"{:e} {:e} {:e}\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>",
                        v3(&centre), size[0] / 2.0, size[1] / 2.0, size[2] / 2.0
                    );
                }
                Shape::Ellipsoid(a) => {
                    let _ = writeln!(
                        s,
                        "{pad}  <geom name=\"{}_sole\" type=\"ellipsoid\" pos=\"{}\" size=\"{:e} {:e} {:e}\" mass=\"0\"/>",
                        BODY_NAMES[i], v3(&centre), a[0], a[1], a[2]
                    );
                }
            }
            for c in 0..m.nbodies() {
                if m.parents[c] == Some(i) {
                    body(b, c, depth + 1, shapes, m.placements[c].translation, s);
                }
            }
            let _ = writeln!(s, "{pad}</body>");
        }
        body(
            self,
            0,
            2,
            &shapes,
            Vector3::new(q0[0], q0[1], q0[2]),
            &mut s,
        );
        let _ = writeln!(s, "  </worldbody>");
        let _ = writeln!(s, "</mujoco>");
        s
    }
}
