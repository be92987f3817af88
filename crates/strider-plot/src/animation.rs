//! Animated GIFs: a sequence of frames, each a row of panels with fixed axes (so motion reads
//! as motion), drawing polylines and dots in palette colours.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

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

/// Writes `frames` as an animated GIF at `path` (the extension is up to the caller), each
/// frame shown for `delay_ms` milliseconds, `size` pixels, the panels side by side.
/// Non-finite points are skipped. Returns the path written.
pub fn animation_gif(
    path: &Path,
    panels: &[AnimPanel],
    frames: &[AnimFrame],
    delay_ms: u32,
    size: (u32, u32),
) -> Result<PathBuf, PlotError> {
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
    ensure_font_registered()?;
    prepare_dir(path)?;
    let fail = |message: String| PlotError::Drawing {
        path: path.to_path_buf(),
        message,
    };
    let root = BitMapBackend::gif(path, size, delay_ms)
        .map_err(|e| fail(e.to_string()))?
        .into_drawing_area();
    let scale = size.1 as f64 / 600.0;
    let px = |v: f64| (v * scale).round().max(1.0) as u32;
    for frame in frames {
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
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
            .map_err(|e| fail(e.to_string()))?;
        let areas = body.split_evenly((1, panels.len()));
        for ((area, panel), content) in areas.iter().zip(panels).zip(&frame.panels) {
            let (aw, ah) = area.dim_in_pixel();
            let (xl, yl) = (px(45.0), px(60.0));
            let plot_px = (
                aw.saturating_sub(yl + px(40.0)).max(1),
                ah.saturating_sub(xl + px(50.0)).max(1),
            );
            let (x0, y0) = content.view.unwrap_or((panel.x_range, panel.y_range));
            check_range("x", x0)?;
            check_range("y", y0)?;
            let (xr, yr) = equal_aspect_ranges(x0, y0, plot_px);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT_FAMILY, 18.0 * scale))
                .margin(px(10.0))
                .margin_right(px(30.0))
                .x_label_area_size(xl)
                .y_label_area_size(yl)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|e| fail(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style((FONT_FAMILY, 14.0 * scale))
                .axis_desc_style((FONT_FAMILY, 16.0 * scale))
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| fail(e.to_string()))?;
            for (pts, c) in &content.polygons {
                let pts: Vec<(f64, f64)> = pts
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                if pts.len() < 3 {
                    continue;
                }
                let dark = RGBColor(c.0 / 2, c.1 / 2, c.2 / 2);
                chart
                    .draw_series(std::iter::once(Polygon::new(pts.clone(), rgb(*c).filled())))
                    .map_err(|e| fail(e.to_string()))?;
                let mut ring = pts;
                ring.push(ring[0]);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ring,
                        dark.stroke_width(1),
                    )))
                    .map_err(|e| fail(e.to_string()))?;
            }
            for (pts, c) in &content.lines {
                let color = rgb(series_color(*c));
                let pts: Vec<(f64, f64)> = pts
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(px(3.0))))
                    .map_err(|e| fail(e.to_string()))?;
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
            chart.draw_series(dots).map_err(|e| fail(e.to_string()))?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(path.to_path_buf())
}
