//! `walk.gif`: the scene drawn from the side and from the front, frame by frame, with
//! `strider-plot`'s animation writer. Each body's outline is the convex hull of its shape's
//! surface points ([`crate::Shape::outline_points`]) placed by the record's pose and
//! projected orthographically, painted far to near; the floor, footprints, force arrows,
//! the centre of mass and the torso's path are the page's overlays in the same colours.

use std::path::{Path, PathBuf};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use strider_plot::{AnimContent, AnimFrame, AnimPanel, AnimPolygon};

use crate::record::Motion;
use crate::scene::{Footprint, Scene};
use crate::ViewError;
use strider_contact::FloorShape;

/// Settings of [`write_gif`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GifOptions {
    /// Time between frames (s); frames are shown in real time.
    pub frame_dt: f64,
    /// The longest stretch shown (s): a longer run shows its last `max_seconds`, which
    /// hold its steady gait or its fall.
    pub max_seconds: f64,
    /// Size in pixels (both panels side by side).
    pub size: (u32, u32),
}

impl Default for GifOptions {
    fn default() -> Self {
        // 10 frames per second and 8 s (~9 biped steps, ~12 simple-walker steps) keep the
        // GIF quick to encode (~80 frames; the quantisation of each frame is the cost).
        GifOptions {
            frame_dt: 0.1,
            max_seconds: 8.0,
            size: (720, 360),
        }
    }
}

/// Palette indices (`strider_plot::PALETTE`) of the overlay colours.
pub(crate) const FORCE_INDEX: usize = 6;
pub(crate) const PATH_INDEX: usize = 4;
pub(crate) const COM_INDEX: usize = 7;

/// A view: which world axes map to the panel's horizontal and vertical axes, and the
/// direction towards the camera (for painting far to near).
#[derive(Clone, Copy)]
struct View {
    h: usize,
    v: usize,
    towards_camera: [f64; 3],
}

/// From the side: camera at -y looking +y, x to the right.
const SIDE: View = View {
    h: 0,
    v: 2,
    towards_camera: [0.0, -1.0, 0.0],
};
/// From the front: camera at +x looking back along -x, y (the walker's left) to the right.
const FRONT: View = View {
    h: 1,
    v: 2,
    towards_camera: [1.0, 0.0, 0.0],
};

fn hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

fn rotation(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]))
}

/// The outline polygons of every body at kept sample `k`, far to near, in `view`.
fn body_polygons(scene: &Scene, m: &Motion, k: usize, view: View) -> Vec<AnimPolygon> {
    let cam = Vector3::from(view.towards_camera);
    let mut out: Vec<(f64, AnimPolygon)> = scene
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let pose = m.pose(k, b);
            let r = rotation(pose.quaternion);
            let p = Vector3::from(pose.position);
            let c = Vector3::from(body.centre);
            let centre = p + r * c;
            let pts: Vec<(f64, f64)> = body
                .shape
                .outline_points()
                .into_iter()
                .map(|s| {
                    let w = p + r * (c + Vector3::from(s));
                    (w[view.h], w[view.v])
                })
                .collect();
            let [cr, cg, cb] = body.color;
            (centre.dot(&cam), (hull(pts), (cr, cg, cb)))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, p)| p).collect()
}

fn rect(h0: f64, h1: f64, v0: f64, v1: f64) -> Vec<(f64, f64)> {
    vec![(h0, v0), (h1, v0), (h1, v1), (h0, v1)]
}

/// The floor's cross-section in `view` over horizontal range `h`, at the walker's `x`.
fn floor_polygons(
    floor: &FloorShape,
    view: View,
    h: (f64, f64),
    x: f64,
    depth: f64,
) -> Vec<Vec<(f64, f64)>> {
    if view.h != 0 {
        let z = floor.height_at(x, 0.0);
        return vec![rect(h.0, h.1, z - depth, z)];
    }
    match *floor {
        FloorShape::Flat { z } => vec![rect(h.0, h.1, z - depth, z)],
        FloorShape::Step {
            x: edge,
            before,
            after,
        } => {
            let lo = before.min(after) - depth;
            let mut v = Vec::new();
            if h.0 < edge {
                v.push(rect(h.0, edge.min(h.1), lo, before));
            }
            if h.1 > edge {
                v.push(rect(edge.max(h.0), h.1, lo, after));
            }
            v
        }
    }
}

/// The frames of the animation (without writing them): exposed for tests.
pub fn gif_frames(
    scene: &Scene,
    m: &Motion,
    opts: &GifOptions,
) -> Result<(Vec<AnimPanel>, Vec<AnimFrame>), ViewError> {
    if !(opts.frame_dt.is_finite() && opts.frame_dt >= 0.01 && opts.frame_dt <= 1.0) {
        return Err(ViewError::InvalidInput(format!(
            "GIF frame_dt = {} s; accepted: 0.01 ..= 1 s",
            opts.frame_dt
        )));
    }
    if !(opts.max_seconds.is_finite() && opts.max_seconds > 0.0 && opts.max_seconds <= 60.0) {
        return Err(ViewError::InvalidInput(format!(
            "GIF max_seconds = {} s; accepted: 0 < max_seconds <= 60 s",
            opts.max_seconds
        )));
    }
    let (t_first, t_last) = m
        .time_span()
        .ok_or_else(|| ViewError::InvalidInput("an animation needs samples".into()))?;
    let t0 = t_first.max(t_last - opts.max_seconds);
    let n = ((t_last - t0) / opts.frame_dt).floor() as usize + 1;
    let hh = scene.view_height;
    let (half_side, half_front) = (0.6 * hh, 0.36 * hh);
    let v_range = (-0.06 * hh, 0.8 * hh);
    let panels = vec![
        AnimPanel {
            title: "from the side".into(),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            x_range: (-half_side, half_side),
            y_range: v_range,
        },
        AnimPanel {
            title: "from the front".into(),
            x_label: "y (m)".into(),
            y_label: "z (m)".into(),
            x_range: (-half_front, half_front),
            y_range: v_range,
        },
    ];
    let floor_color = (215, 215, 215);
    let mut frames = Vec::with_capacity(n);
    for i in 0..n {
        // The last frame is the run's last sample (its end or its fall).
        let t = if i + 1 == n {
            t_last
        } else {
            t0 + i as f64 * opts.frame_dt
        };
        let k = m.index_at(t);
        let com = m.com(k);
        let zf = scene.floor.height_at(com[0], com[1]);
        let mut contents = Vec::with_capacity(2);
        for (view, half) in [(SIDE, half_side), (FRONT, half_front)] {
            let hc = com[view.h];
            let h = (hc - half, hc + half);
            let mut polygons: Vec<AnimPolygon> =
                floor_polygons(&scene.floor, view, (h.0 - 0.5, h.1 + 0.5), com[0], 0.2 * hh)
                    .into_iter()
                    .map(|p| (p, floor_color))
                    .collect();
            for td in m.touchdowns.iter().filter(|td| td.t <= t) {
                let (along, across) = match scene.footprint {
                    Footprint::Ellipse([a, b]) => (a, b),
                    Footprint::Disc(r) => (r, r),
                };
                // The footprint's extent along the view's horizontal axis.
                let (c, s) = (td.yaw.cos(), td.yaw.sin());
                let ext = if view.h == 0 {
                    (along * c).hypot(across * s)
                } else {
                    (along * s).hypot(across * c)
                };
                let [r, g, b] = scene.feet[td.foot].color;
                let ph = td.point[view.h];
                polygons.push((
                    rect(ph - ext, ph + ext, td.point[2], td.point[2] + 0.006 * hh),
                    (r, g, b),
                ));
            }
            polygons.extend(body_polygons(scene, m, k, view));
            let mut lines = Vec::new();
            // Torso (body 0) path up to now, every few samples.
            let path: Vec<(f64, f64)> = (0..=k)
                .step_by(3)
                .chain(std::iter::once(k))
                .map(|j| {
                    let p = m.pose(j, 0).position;
                    (p[view.h], p[view.v])
                })
                .collect();
            lines.push((path, PATH_INDEX));
            for f in 0..scene.feet.len() {
                let c = m.contact(k, f);
                let force = Vector3::from(c.force);
                if force.norm() < 0.01 * scene.weight {
                    continue;
                }
                let a = Vector3::from(c.point);
                let b = a + force * scene.force_scale;
                let (a2, b2) = ((a[view.h], a[view.v]), (b[view.h], b[view.v]));
                lines.push((vec![a2, b2], FORCE_INDEX));
                // Arrow head: two strokes back from the tip at +-25 degrees.
                let (dx, dy) = (b2.0 - a2.0, b2.1 - a2.1);
                let len = dx.hypot(dy);
                if len > 1e-9 {
                    let head = (0.06 * hh).min(0.4 * len);
                    for s in [-1.0f64, 1.0] {
                        let (sn, cs) = (0.44f64 * s).sin_cos();
                        let (ux, uy) = (-dx / len, -dy / len);
                        let (rx, ry) = (ux * cs - uy * sn, ux * sn + uy * cs);
                        lines.push((vec![b2, (b2.0 + head * rx, b2.1 + head * ry)], FORCE_INDEX));
                    }
                }
            }
            lines.push((
                vec![(com[view.h], com[view.v]), (com[view.h], zf)],
                COM_INDEX,
            ));
            let dots = vec![
                ((com[view.h], com[view.v]), 5, COM_INDEX),
                ((com[view.h], zf), 3, COM_INDEX),
            ];
            contents.push(AnimContent {
                polygons,
                lines,
                dots,
                view: Some((h, v_range)),
            });
        }
        let mut caption = format!("t = {t:.2} s");
        if let Some(s) = m.step_at(t) {
            caption.push_str(&format!(", step {}", s.number));
        }
        if let Some(st) = m.state_at(t) {
            let state = if st.starts_with(|c: char| c.is_ascii_digit()) {
                "state "
            } else {
                ""
            };
            caption.push_str(&format!(", {state}{st}"));
        }
        if let Some(f) = m.fall.as_ref().filter(|f| t >= f.t.min(t_last) - 1e-9) {
            caption = format!("t = {t:.2} s, fell: {}", f.reason);
        }
        frames.push(AnimFrame {
            caption,
            panels: contents,
        });
    }
    Ok((panels, frames))
}

/// Writes the run as an animated GIF at `path` (side and front views, real time).
pub fn write_gif(
    path: &Path,
    scene: &Scene,
    m: &Motion,
    opts: &GifOptions,
) -> Result<PathBuf, ViewError> {
    let (panels, frames) = gif_frames(scene, m, opts)?;
    let delay_ms = (opts.frame_dt * 1000.0).round() as u32;
    Ok(strider_plot::animation_gif(
        path, &panels, &frames, delay_ms, opts.size,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::overlay;

    #[test]
    fn hull_of_a_square_with_inner_points() {
        let h = hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.5),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.2, 0.8),
        ]);
        assert_eq!(h.len(), 4);
        // Counter-clockwise, area 1 by the shoelace formula.
        let area: f64 = (0..4)
            .map(|i| {
                let (a, b) = (h[i], h[(i + 1) % 4]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 1.0).abs() < 1e-12, "{area}");
    }

    #[test]
    fn overlay_colours_are_the_plot_palette() {
        let c = |i: usize| {
            let (r, g, b) = strider_plot::series_color(i);
            [r, g, b]
        };
        assert_eq!(c(FORCE_INDEX), overlay::FORCE);
        assert_eq!(c(PATH_INDEX), overlay::PATH);
        assert_eq!(c(COM_INDEX), overlay::COM);
    }
}
