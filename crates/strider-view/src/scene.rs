//! The scene description: the static geometry of a run, built from the run's own model.
//!
//! Frames and units follow the walkers' conventions (world x forward, y left, z up; metres):
//! every body is a [`Shape`] placed at `centre` in its **body frame**; the motion record
//! ([`crate::Motion`]) gives each body frame's world pose per frame. The page and the GIF
//! both draw this one description, so they cannot disagree about the geometry.

use serde::Serialize;
use strider_biped::export::Shape as BipedShape;
use strider_biped::{Biped, Side, BODY_NAMES};
use strider_contact::FloorShape;
use strider_simple::SimpleWalker;

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// Colours of the overlays, shared by the page and the GIF (they are `strider-plot`'s
/// palette entries, so the GIF's lines match the page's).
pub mod overlay {
    use super::Rgb;
    /// Contact force arrows.
    pub const FORCE: Rgb = [227, 119, 194];
    /// Centre of mass and its ground projection.
    pub const COM: Rgb = [127, 127, 127];
    /// The path of body 0 (torso or hip).
    pub const PATH: Rgb = [148, 103, 189];
}

/// A body's visual shape, in its own axes (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A box with full edge lengths along the body's x, y, z.
    Box([f64; 3]),
    /// An ellipsoid with semi-axes along x, y, z.
    Ellipsoid([f64; 3]),
    /// A sphere of this radius.
    Sphere(f64),
}

impl Shape {
    /// Points on the shape's surface in its own axes about its centre: the 8 corners of a
    /// box, a latitude-longitude net of an ellipsoid or sphere. Their convex hull, once
    /// projected, is the shape's outline in an orthographic view (exact for a box, to
    /// within `1 - cos(pi / 24)` = 0.9 % of the radius for the curved shapes).
    pub fn outline_points(&self) -> Vec<[f64; 3]> {
        match *self {
            Shape::Box([a, b, c]) => {
                let mut p = Vec::with_capacity(8);
                for sx in [-0.5, 0.5] {
                    for sy in [-0.5, 0.5] {
                        for sz in [-0.5, 0.5] {
                            p.push([sx * a, sy * b, sz * c]);
                        }
                    }
                }
                p
            }
            Shape::Ellipsoid(r) => ellipsoid_net(r),
            Shape::Sphere(r) => ellipsoid_net([r; 3]),
        }
    }
}

fn ellipsoid_net([a, b, c]: [f64; 3]) -> Vec<[f64; 3]> {
    const LAT: usize = 12;
    const LON: usize = 24;
    let mut p = Vec::with_capacity((LAT + 1) * LON);
    for i in 0..=LAT {
        let th = std::f64::consts::PI * i as f64 / LAT as f64;
        for j in 0..LON {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / LON as f64;
            p.push([
                a * th.sin() * ph.cos(),
                b * th.sin() * ph.sin(),
                c * th.cos(),
            ]);
        }
    }
    p
}

/// One rigid body of the scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Body {
    /// Name (the model's body name).
    pub name: String,
    /// Visual shape.
    pub shape: Shape,
    /// Centre of the shape in the body frame (m).
    pub centre: [f64; 3],
    /// Colour.
    pub color: Rgb,
}

/// A foot that can carry load: the page draws its force arrow and footprints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Foot {
    /// Name ("left foot").
    pub name: String,
    /// Index of the foot's body in [`Scene::bodies`].
    pub body: usize,
    /// Colour of its footprints.
    pub color: Rgb,
}

/// What a footprint looks like.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Footprint {
    /// An ellipse with these semi-axes (m) along the foot's x and y, turned by the foot's yaw.
    Ellipse([f64; 2]),
    /// A disc of this radius (m): a point foot.
    Disc(f64),
}

/// Which walker a scene shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Walker {
    /// The 8-DOF biped (thesis ch. 2).
    Biped,
    /// The very simple 3D walker (thesis ch. 3).
    Simple,
}

/// The static part of a run's picture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scene {
    /// Which walker.
    pub walker: Walker,
    /// Rigid bodies, in the order of the motion record's poses.
    pub bodies: Vec<Body>,
    /// Feet, in the order of the motion record's contacts.
    pub feet: Vec<Foot>,
    /// Footprint drawing.
    pub footprint: Footprint,
    /// The floor (the contact model's own description, so the page shows the floor the
    /// feet touched).
    pub floor: FloorShape,
    /// Force arrows: metres of arrow per newton (0.5 m for the walker's weight).
    pub force_scale: f64,
    /// The walker's weight `m g` (N).
    pub weight: f64,
    /// Height of the side and front views (m): about 1.5 times the standing height.
    pub view_height: f64,
}

/// Arrow length (m) for a force equal to the walker's weight.
const WEIGHT_ARROW: f64 = 0.5;

impl Scene {
    /// The biped's scene from its model: Table 2.1's boxes and the ellipsoid feet with the
    /// sizes of `biped.config` (the shapes the URDF and MJCF exports use).
    pub fn biped(biped: &Biped) -> Scene {
        let c = &biped.config;
        let color = |i: usize| -> Rgb {
            let name = BODY_NAMES[i];
            let left = name.starts_with("left");
            match name
                .trim_start_matches("left_")
                .trim_start_matches("right_")
            {
                "torso" => [52, 101, 164],
                "hip" => [142, 68, 173],
                "upper_leg" | "lower_leg" if left => [230, 126, 34],
                "upper_leg" | "lower_leg" => [39, 174, 96],
                _ if left => [192, 57, 43],
                _ => [41, 128, 185],
            }
        };
        let bodies = biped
            .shapes()
            .into_iter()
            .enumerate()
            .map(|(i, (shape, centre))| Body {
                name: BODY_NAMES[i].replace('_', " "),
                shape: match shape {
                    BipedShape::Box(s) => Shape::Box(s),
                    BipedShape::Ellipsoid(a) => Shape::Ellipsoid(a),
                },
                centre: centre.into(),
                color: color(i),
            })
            .collect();
        let feet = Side::BOTH
            .iter()
            .map(|&side| {
                let body = Biped::foot_body(side);
                Foot {
                    name: BODY_NAMES[body].replace('_', " "),
                    body,
                    color: color(body),
                }
            })
            .collect();
        let weight = c.total_mass() * c.gravity;
        let [a, b, _] = c.foot.semi_axes;
        Scene {
            walker: Walker::Biped,
            bodies,
            feet,
            footprint: Footprint::Ellipse([a, b]),
            floor: c.floor_shape,
            force_scale: WEIGHT_ARROW / weight,
            weight,
            view_height: 1.5 * (c.standing_hip_height() + c.torso.size[2]),
        }
    }

    /// The very simple walker's scene: the point mass at the hip (drawn as a sphere of
    /// 6 % of the leg length), the two massless legs (thin boxes of the leg length, body
    /// frame at the hip, leg along -z) and the point feet (small spheres).
    pub fn simple(w: &SimpleWalker, floor_z: f64) -> Scene {
        let l = w.leg_length;
        let leg = |name: &str, color: Rgb| Body {
            name: name.into(),
            shape: Shape::Box([0.025 * l, 0.025 * l, l]),
            centre: [0.0, 0.0, -0.5 * l],
            color,
        };
        let foot = |name: &str, color: Rgb| Body {
            name: name.into(),
            shape: Shape::Sphere(0.025 * l),
            centre: [0.0; 3],
            color,
        };
        let weight = w.mass * w.gravity;
        Scene {
            walker: Walker::Simple,
            bodies: vec![
                Body {
                    name: "hip mass".into(),
                    shape: Shape::Sphere(0.06 * l),
                    centre: [0.0; 3],
                    color: [142, 68, 173],
                },
                leg("left leg", [230, 126, 34]),
                leg("right leg", [39, 174, 96]),
                foot("left foot", [192, 57, 43]),
                foot("right foot", [41, 128, 185]),
            ],
            feet: vec![
                Foot {
                    name: "left foot".into(),
                    body: SIMPLE_FOOT_BODY[0],
                    color: [192, 57, 43],
                },
                Foot {
                    name: "right foot".into(),
                    body: SIMPLE_FOOT_BODY[1],
                    color: [41, 128, 185],
                },
            ],
            footprint: Footprint::Disc(0.04 * l),
            floor: FloorShape::Flat { z: floor_z },
            force_scale: WEIGHT_ARROW / weight,
            weight,
            view_height: 1.5 * l,
        }
    }
}

/// Body indices of the simple walker's left and right legs in [`Scene::simple`].
pub(crate) const SIMPLE_LEG_BODY: [usize; 2] = [1, 2];
/// Body indices of the simple walker's left and right feet in [`Scene::simple`].
pub(crate) const SIMPLE_FOOT_BODY: [usize; 2] = [3, 4];
