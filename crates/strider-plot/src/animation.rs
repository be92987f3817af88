//! Animated GIFs: a sequence of frames, each a row of panels with fixed axes (so motion reads
//! as motion), drawing polylines and dots in palette colours.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rayon::prelude::*;

use crate::{
    check_range, check_size, ensure_font_registered, equal_aspect_ranges, prepare_dir, rgb,
    series_color, PlotError, FONT_FAMILY,
};

/// One panel of an animation: its axes are the same in every frame.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimPanel {
    /// Title drawn above the panel.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Fixed x range; widened about its centre so both axes have the same scale.
    pub x_range: (f64, f64),
    /// Fixed y range; widened likewise.
    pub y_range: (f64, f64),
}

/// A filled polygon: vertices in axis units and its RGB colour.
pub type AnimPolygon = (Vec<(f64, f64)>, (u8, u8, u8));

/// What one panel shows in one frame: filled polygons (drawn first, in order, so later ones
/// cover earlier ones), then polylines and dots, each with a palette index.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnimContent {
    /// Filled polygons (vertices in axis units) with their RGB colour, in drawing order;
    /// each gets a thin outline of the same colour darkened.
    pub polygons: Vec<AnimPolygon>,
    /// Polylines (points in axis units) and their palette colour index.
    pub lines: Vec<(Vec<(f64, f64)>, usize)>,
    /// Dots (in axis units), their radius in pixels and palette colour index.
    pub dots: Vec<((f64, f64), u32, usize)>,
    /// This frame's `(x_range, y_range)` instead of the panel's (a camera that follows).
    pub view: Option<((f64, f64), (f64, f64))>,
}

/// One frame: a caption and the content of every panel, in panel order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnimFrame {
    /// Text at the top of the frame (e.g. the time).
    pub caption: String,
    /// One entry per panel.
    pub panels: Vec<AnimContent>,
}

/// Frames drawn and quantised at once: bounds the RGB buffers held (16 frames of 720 x 360
/// are 12 MB) while giving every core a frame.
const CHUNK: usize = 16;

/// NeuQuant's sampling factor for the palette (1 best .. 30 fastest); it learns from three
/// frames once, so a careful setting costs little.
const PALETTE_SAMPLING: i32 = 10;

/// Writes `frames` as an animated GIF at `path` (the extension is up to the caller), each
/// frame shown for `delay_ms` milliseconds, `size` pixels, the panels side by side.
/// Non-finite points are skipped. Returns the path written.
///
/// The frames are drawn, mapped to one palette and LZW-compressed in parallel (rayon),
/// [`CHUNK`] at a time, then written in order. The palette (256 colours, the GIF's global
/// table) is learnt once from the first, middle and last frames (their most frequent colours
/// exactly, NeuQuant for the rest), and each frame's pixels are mapped through a cache of
/// the colours it has seen, instead of quantising every frame on its own (`examples/gif_cost.rs` of `strider-view` measures
/// both).
pub fn animation_gif(
    path: &Path,
    panels: &[AnimPanel],
    frames: &[AnimFrame],
    delay_ms: u32,
    size: (u32, u32),
) -> Result<PathBuf, PlotError> {
    check_animation(panels, frames, size)?;
    ensure_font_registered()?;
    prepare_dir(path)?;
    let fail = |message: String| PlotError::Drawing {
        path: path.to_path_buf(),
        message,
    };
    let n = frames.len();
    let mut probe = vec![0, n / 2, n - 1];
    probe.dedup();
    let probe_pixels: Vec<Vec<u8>> = probe
        .par_iter()
        .map(|&i| render_frame(panels, &frames[i], size))
        .collect::<Result<_, _>>()?;
    let palette = Palette::learn(&probe_pixels.concat());
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let (w, h) = (size.0 as u16, size.1 as u16);
    let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &palette.rgb)
        .map_err(|e| fail(e.to_string()))?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(|e| fail(e.to_string()))?;
    // GIF delays are in hundredths of a second.
    let delay = (delay_ms.saturating_add(5) / 10).min(u16::MAX as u32) as u16;
    for chunk in frames.chunks(CHUNK) {
        let encoded: Vec<gif::Frame<'static>> = chunk
            .par_iter()
            .map(|f| {
                let rgb = render_frame(panels, f, size)?;
                let mut frame = gif::Frame {
                    width: w,
                    height: h,
                    delay,
                    buffer: std::borrow::Cow::Owned(palette.indices(&rgb)),
                    ..Default::default()
                };
                frame.make_lzw_pre_encoded();
                Ok(frame)
            })
            .collect::<Result<_, PlotError>>()?;
        for frame in &encoded {
            encoder
                .write_lzw_pre_encoded_frame(frame)
                .map_err(|e| fail(e.to_string()))?;
        }
    }
    encoder.into_inner().map_err(|e| fail(e.to_string()))?;
    Ok(path.to_path_buf())
}

fn check_animation(
    panels: &[AnimPanel],
    frames: &[AnimFrame],
    size: (u32, u32),
) -> Result<(), PlotError> {
    check_size(size)?;
    if panels.is_empty() || frames.is_empty() {
        return Err(PlotError::NoData(
            "an animation needs panels and frames".into(),
        ));
    }
    for p in panels {
        check_range("x", p.x_range)?;
        check_range("y", p.y_range)?;
    }
    if let Some(f) = frames.iter().find(|f| f.panels.len() != panels.len()) {
        return Err(PlotError::InvalidInput(format!(
            "a frame has {} panel contents for {} panels",
            f.panels.len(),
            panels.len()
        )));
    }
    for c in frames.iter().flat_map(|f| &f.panels) {
        if let Some((x, y)) = c.view {
            check_range("x", x)?;
            check_range("y", y)?;
        }
    }
    Ok(())
}

/// One GIF palette for every frame of an animation.
struct Palette {
    /// `r, g, b` of each of the 256 entries.
    rgb: Vec<u8>,
}

/// Palette entries kept for a frame's most frequent colours exactly (the background, the
/// floor, the bodies' and overlays' flat colours); NeuQuant learns the rest from the other
/// pixels (anti-aliased edges and text).
const EXACT: usize = 64;

impl Palette {
    /// Learns the palette from RGB pixels: every colour exactly if there are at most 256,
    /// else the [`EXACT`] most frequent ones exactly and NeuQuant's 256 - [`EXACT`] for the
    /// others.
    fn learn(rgb: &[u8]) -> Palette {
        let mut counts: std::collections::HashMap<[u8; 3], usize> =
            std::collections::HashMap::new();
        for p in rgb.chunks_exact(3) {
            *counts.entry([p[0], p[1], p[2]]).or_insert(0) += 1;
        }
        let mut by_count: Vec<([u8; 3], usize)> = counts.into_iter().collect();
        // Most frequent first; ties by colour, so the palette does not depend on hashing.
        by_count.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let mut entries: Vec<[u8; 3]> = by_count.iter().take(256).map(|c| c.0).collect();
        if by_count.len() > 256 {
            entries.truncate(EXACT);
            let exact: std::collections::HashSet<[u8; 3]> = entries.iter().copied().collect();
            let rest: Vec<u8> = rgb
                .chunks_exact(3)
                .filter(|p| !exact.contains(&[p[0], p[1], p[2]]))
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
            let quant = color_quant::NeuQuant::new(PALETTE_SAMPLING, 256 - EXACT, &rest);
            entries.extend(
                quant
                    .color_map_rgb()
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]]),
            );
        }
        Palette {
            rgb: entries.concat(),
        }
    }

    /// The entry nearest to `c` (squared RGB distance).
    fn nearest(&self, c: [u8; 3]) -> u8 {
        let d = |e: &[u8]| -> i32 { (0..3).map(|i| (e[i] as i32 - c[i] as i32).pow(2)).sum() };
        self.rgb
            .chunks_exact(3)
            .enumerate()
            .min_by_key(|(_, e)| d(e))
            .map_or(0, |(i, _)| i as u8)
    }

    /// The palette index of every RGB pixel. A plot frame has few distinct colours (1-2
    /// thousand with the anti-aliased text), so each is searched for once, and most pixels
    /// repeat their left neighbour (the background, filled shapes), which skips even the
    /// cache.
    fn indices(&self, rgb: &[u8]) -> Vec<u8> {
        let mut seen: std::collections::HashMap<[u8; 3], u8> = std::collections::HashMap::new();
        let mut last: Option<([u8; 3], u8)> = None;
        rgb.chunks_exact(3)
            .map(|p| {
                let c = [p[0], p[1], p[2]];
                match last {
                    Some((lc, li)) if lc == c => li,
                    _ => {
                        let i = *seen.entry(c).or_insert_with(|| self.nearest(c));
                        last = Some((c, i));
                        i
                    }
                }
            })
            .collect()
    }
}

/// Draws one frame into an RGB buffer of `size.0 * size.1 * 3` bytes (row-major, top row
/// first).
pub fn render_frame(
    panels: &[AnimPanel],
    frame: &AnimFrame,
    size: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    check_size(size)?;
    ensure_font_registered()?;
    let fail = |message: String| PlotError::Drawing {
        path: PathBuf::from("(animation frame)"),
        message,
    };
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw_frame(&root, panels, frame, size).map_err(fail)?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(buf)
}

fn draw_frame(
    root: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    panels: &[AnimPanel],
    frame: &AnimFrame,
    size: (u32, u32),
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let scale = size.1 as f64 / 600.0;
    let px = |v: f64| (v * scale).round().max(1.0) as u32;
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let band = px(40.0);
    let (top, body) = root.split_vertically(band);
    let (w, h) = top.dim_in_pixel();
    let style = (FONT_FAMILY, 22.0 * scale).into_font().color(&BLACK).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    top.draw_text(&frame.caption, &style, (w as i32 / 2, h as i32 / 2))
        .map_err(|x| e(&x))?;
    let areas = body.split_evenly((1, panels.len()));
    for ((area, panel), content) in areas.iter().zip(panels).zip(&frame.panels) {
        let (aw, ah) = area.dim_in_pixel();
        let (xl, yl) = (px(45.0), px(60.0));
        let plot_px = (
            aw.saturating_sub(yl + px(40.0)).max(1),
            ah.saturating_sub(xl + px(50.0)).max(1),
        );
        let (x0, y0) = content.view.unwrap_or((panel.x_range, panel.y_range));
        let (xr, yr) = equal_aspect_ranges(x0, y0, plot_px);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FONT_FAMILY, 18.0 * scale))
            .margin(px(10.0))
            .margin_right(px(30.0))
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style((FONT_FAMILY, 14.0 * scale))
            .axis_desc_style((FONT_FAMILY, 16.0 * scale))
            .light_line_style(WHITE)
            .draw()
            .map_err(|x| e(&x))?;
        let finite = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
            pts.iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect()
        };
        for (pts, c) in &content.polygons {
            let pts = finite(pts);
            if pts.len() < 3 {
                continue;
            }
            let dark = RGBColor(c.0 / 2, c.1 / 2, c.2 / 2);
            chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), rgb(*c).filled())))
                .map_err(|x| e(&x))?;
            let mut ring = pts;
            ring.push(ring[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ring,
                    dark.stroke_width(1),
                )))
                .map_err(|x| e(&x))?;
        }
        for (pts, c) in &content.lines {
            let color = rgb(series_color(*c));
            chart
                .draw_series(LineSeries::new(finite(pts), color.stroke_width(px(3.0))))
                .map_err(|x| e(&x))?;
        }
        let dots = content
            .dots
            .iter()
            .filter(|(p, _, _)| p.0.is_finite() && p.1.is_finite())
            .map(|(p, r, c)| {
                Circle::new(
                    *p,
                    (*r as f64 * scale).round() as u32,
                    rgb(series_color(*c)).filled(),
                )
            });
        chart.draw_series(dots).map_err(|x| e(&x))?;
    }
    Ok(())
}
