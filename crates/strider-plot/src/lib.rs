//! Figures for Strider results, written as PNG **and** SVG with [`plotters`].
//!
//! This crate is deliberately small and generic: plain data goes in (slices and
//! vectors of `f64`), files come out. It knows nothing about walkers; callers
//! turn their trajectories, limit cycles or convergence histories into
//! [`Series`] and [`Heatmap`] values.
//!
//! Every figure function takes a *path stem* (a path without extension, e.g.
//! `out/limit_cycle`), writes `<stem>.png` and `<stem>.svg`, and returns the two
//! paths in that order. The extension is appended to the stem as given, so a
//! stem such as `run.v2/phase` keeps its dots. Missing parent directories are
//! created.
//!
//! # Guarantees
//!
//! * Nothing is printed and bad data never panics: non-finite points are
//!   skipped (a line is broken at them), and inputs with nothing to draw give a
//!   [`PlotError`] *before* any file is created.
//! * Text is rendered with an embedded copy of DejaVu Sans (see
//!   `assets/DejaVuSans-LICENSE.txt`), so PNG output needs no system fonts,
//!   fontconfig or freetype.
//!
//! # Example
//!
//! ```no_run
//! use strider_plot::{line_chart, Chart, Series, Style};
//!
//! let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
//! let theta = Series {
//!     label: "stance angle".into(),
//!     points: t.iter().map(|&t| (t, (t * 1.3).sin())).collect(),
//!     style: Style::Line,
//! };
//! let chart = Chart::new("Stance leg", "time [s]", "angle [rad]");
//! let [png, svg] = line_chart(std::path::Path::new("/tmp/stance"), &chart, &[theta])?;
//! # let _ = (png, svg);
//! # Ok::<(), strider_plot::PlotError>(())
//! ```
#![warn(missing_docs)]

mod animation;
pub use animation::{animation_gif, render_frame, AnimContent, AnimFrame, AnimPanel, AnimPolygon};

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;
use plotters::style::text_anchor::{HPos, Pos, VPos};

// ---------------------------------------------------------------------------
// Fonts
// ---------------------------------------------------------------------------

/// The embedded DejaVu Sans font (Bitstream Vera derived licence, see
/// `assets/DejaVuSans-LICENSE.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Font family name under which the embedded font is registered and which all
/// figures of this crate use.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the embedded DejaVu Sans with plotters' `ab_glyph` font table.
///
/// It is registered under the family names `sans-serif`, `serif` and
/// `monospace` (all styles fall back to the normal face). The figure functions
/// call this themselves; it is public only for callers who draw with plotters
/// directly and need text. Registration happens once per process; later calls
/// return the first outcome.
pub fn ensure_font_registered() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        ["sans-serif", "serif", "monospace"]
            .iter()
            .all(|family| register_font(family, FontStyle::Normal, FONT_BYTES).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// Everything that can go wrong when making a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// There is nothing to draw: no series, no finite point (or, with `log_y`,
    /// no point with a positive y), no heatmap cells, no panels, or an empty
    /// stem. Nothing has been written.
    #[error("nothing to plot: {0}")]
    NoData(String),
    /// An argument is unusable (an inverted or non-finite range, a zero or
    /// absurd figure size, ragged heatmap rows, zero grid columns, ...).
    /// Nothing has been written.
    #[error("invalid plot input: {0}")]
    InvalidInput(String),
    /// The embedded font could not be registered with plotters.
    #[error("the embedded font could not be registered")]
    Font,
    /// Creating the output directory failed.
    #[error("cannot create directory {path}: {source}")]
    Io {
        /// The directory that could not be created.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// plotters failed while drawing or writing a file.
    #[error("drawing {path} failed: {message}")]
    Drawing {
        /// The file being produced.
        path: PathBuf,
        /// plotters' error message.
        message: String,
    },
}

// ---------------------------------------------------------------------------
// Public data types
// ---------------------------------------------------------------------------

/// How a [`Series`] is drawn. The colour is not part of the style: it is taken
/// from a fixed palette by the series' index (see [`series_color`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid polyline through the points, broken at non-finite points.
    #[default]
    Line,
    /// A filled circle at each point, no line.
    Markers,
    /// A solid polyline with a filled circle at each point.
    LineMarkers,
    /// A dashed polyline, broken at non-finite points.
    Dashed,
}

/// One data series of a line chart: `(x, y)` points with a legend label.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// The points, in drawing order. Points with a non-finite coordinate (and,
    /// on a `log_y` chart, with `y <= 0`) are skipped and break the line.
    pub points: Vec<(f64, f64)>,
    /// How the series is drawn.
    pub style: Style,
}

impl Series {
    /// A series from a label, points and a style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
        }
    }
}

/// Axes, title and layout of a line chart (or of one panel of a grid).
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title drawn above the plot.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Make one unit on x exactly as long as one unit on y (e.g. a hip path
    /// seen from above). The ranges are widened symmetrically as needed; it is
    /// ignored when `log_y` is set.
    pub equal_aspect: bool,
    /// Fixed x range `(min, max)`; `None` means the data range padded by 5 %.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range `(min, max)`; `None` means the data range padded by 5 %
    /// (with `log_y`: widened to whole decades).
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic y axis (for convergence plots). Points with `y <= 0` are
    /// skipped; an explicit `y_range` must be positive.
    pub log_y: bool,
    /// Figure size in pixels `(width, height)`; in a grid, the size of this
    /// panel. Font sizes scale with it (24 px title, 18 px labels at 900x600).
    pub size: (u32, u32),
}

impl Chart {
    /// A chart with the given texts, automatic ranges, linear axes, no equal
    /// aspect, and a size of 900x600 pixels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            equal_aspect: false,
            x_range: None,
            y_range: None,
            log_y: false,
            size: (900, 600),
        }
    }
}

/// A scalar field sampled on a regular grid, drawn as coloured cells with a
/// colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title drawn above the map.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// The x extent `(min, max)` covered by the columns of cells.
    pub x_range: (f64, f64),
    /// The y extent `(min, max)` covered by the rows of cells.
    pub y_range: (f64, f64),
    /// Cell values, `values[iy][ix]`; row 0 lies at `y_range.0`, column 0 at
    /// `x_range.0`. All rows must have the same length. NaN cells are drawn
    /// grey; infinite values take the end colour of their sign.
    pub values: Vec<Vec<f64>>,
    /// Label of the colour bar.
    pub value_label: String,
    /// Value mapped to the ends of the colour map; `None` means the finite
    /// min and max of `values`. Values outside are clamped.
    pub value_range: Option<(f64, f64)>,
    /// Figure size in pixels `(width, height)`, colour bar included.
    pub size: (u32, u32),
    /// Names of the values 0, 1, ..., n - 1 of a categorical map (e.g. fell, walks,
    /// settles): drawn as a legend of n colour swatches instead of a continuous colour
    /// bar, the value range set to `(0, n - 1)`. Empty: a continuous map.
    pub categories: Vec<String>,
}

impl Heatmap {
    /// A heatmap of `values` over the given extents, with automatic value
    /// range, no value label and a size of 900x600 pixels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        x_range: (f64, f64),
        y_range: (f64, f64),
        values: Vec<Vec<f64>>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range,
            y_range,
            values,
            value_label: String::new(),
            value_range: None,
            size: (900, 600),
            categories: Vec::new(),
        }
    }
}

// ---------------------------------------------------------------------------
// Colours
// ---------------------------------------------------------------------------

/// The fixed series palette (Tableau 10), as RGB.
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Colour of the series with index `index` (cycling through [`PALETTE`]).
pub fn series_color(index: usize) -> (u8, u8, u8) {
    PALETTE[index % PALETTE.len()]
}

/// Colour of NaN heatmap cells.
pub const NAN_COLOR: (u8, u8, u8) = (170, 170, 170);

/// Viridis colour map anchors at 0, 1/8, ..., 1.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The heatmap colour (viridis, linearly interpolated) of `t` in `[0, 1]`;
/// `t` is clamped, and NaN gives [`NAN_COLOR`].
pub fn colormap(t: f64) -> (u8, u8, u8) {
    if t.is_nan() {
        return NAN_COLOR;
    }
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + (q as f64 - p as f64) * f).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

// ---------------------------------------------------------------------------
// Range computations
// ---------------------------------------------------------------------------

/// Minimum and maximum of the finite values, or `None` if there are none.
pub fn finite_bounds<I: IntoIterator<Item = f64>>(values: I) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens `(lo, hi)` by `frac` of its span on both sides.
///
/// A degenerate range (`lo == hi`, e.g. all points equal) becomes
/// `lo ± frac·|lo|`, or `lo ± 1` when `lo` is zero, so it never has zero width.
pub fn padded_range((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= scale * 1e-12 || span == 0.0 {
        let mid = 0.5 * (lo + hi);
        let half = if mid == 0.0 {
            1.0
        } else {
            (mid.abs() * frac).max(mid.abs() * 1e-9)
        };
        (mid - half, mid + half)
    } else {
        (lo - frac * span, hi + frac * span)
    }
}

/// A logarithmic-axis range for positive data bounds `(lo, hi)`: widened
/// by 5 % of its span in log space, then outwards to whole powers of ten (at
/// least one decade), so the axis always has labelled ticks.
pub fn log_range((lo, hi): (f64, f64)) -> (f64, f64) {
    let (la, lb) = (lo.log10(), hi.log10());
    let pad = 0.05 * (lb - la);
    let a = (la - pad).floor();
    let mut b = (lb + pad).ceil();
    if b <= a {
        b = a + 1.0;
    }
    (10f64.powf(a), 10f64.powf(b))
}

/// Widens an x and a y range symmetrically about their centres so that, in a
/// plotting area of `plot_px = (width, height)` pixels, one unit on x spans as
/// many pixels as one unit on y. The result contains the input ranges.
pub fn equal_aspect_ranges(
    x: (f64, f64),
    y: (f64, f64),
    plot_px: (u32, u32),
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (plot_px.0.max(1) as f64, plot_px.1.max(1) as f64);
    let (xs, ys) = (x.1 - x.0, y.1 - y.0);
    // Units per pixel: the larger one has to be used on both axes.
    let upp = (xs / w).max(ys / h);
    let (xm, ym) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    let (hx, hy) = (0.5 * upp * w, 0.5 * upp * h);
    ((xm - hx, xm + hx), (ym - hy, ym + hy))
}

/// Checks that a final axis range is drawable.
fn check_range(name: &str, r: (f64, f64)) -> Result<(), PlotError> {
    if !(r.0.is_finite() && r.1.is_finite() && r.0 < r.1 && (r.1 - r.0).is_finite()) {
        return Err(PlotError::InvalidInput(format!(
            "{name} range ({}, {}) must be finite with min < max",
            r.0, r.1
        )));
    }
    Ok(())
}

fn check_size(size: (u32, u32)) -> Result<(), PlotError> {
    let (w, h) = size;
    if !(64..=16384).contains(&w) || !(64..=16384).contains(&h) {
        return Err(PlotError::InvalidInput(format!(
            "figure size {w}x{h} must be between 64 and 16384 pixels per side"
        )));
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Tick labels and fonts
// ---------------------------------------------------------------------------

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

fn sci(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_zeros(m)),
        None => s,
    }
}

/// Tick label text for `v` on a linear axis spanning `(lo, hi)`: just enough
/// decimals for ticks about a tenth of the span apart, scientific notation for
/// very large or very small magnitudes, and exactly `0` near zero.
pub fn format_linear_tick(v: f64, (lo, hi): (f64, f64)) -> String {
    let span = (hi - lo).abs();
    if v.abs() <= span * 1e-9 {
        return "0".to_string();
    }
    let mag = lo.abs().max(hi.abs());
    let step = span / 10.0;
    if !(1e-3..1e5).contains(&mag) {
        let digits = ((mag / step).log10().ceil().max(0.0) as usize).min(8);
        sci(v, digits)
    } else {
        let decimals = ((-step.log10()).ceil() + 1.0).clamp(0.0, 10.0) as usize;
        trim_zeros(&format!("{v:.decimals$}")).to_string()
    }
}

/// Tick label text for `v` on a logarithmic axis spanning `(lo, hi)`:
/// decimal when the whole axis lies within `[1e-3, 1e5)`, otherwise
/// scientific for every tick, so the labels look alike.
pub fn format_log_tick(v: f64, (lo, hi): (f64, f64)) -> String {
    if lo >= 1e-3 && hi < 1e5 {
        trim_zeros(&format!("{v:.4}")).to_string()
    } else {
        sci(v, 2)
    }
}

/// Pixel sizes of the texts and strokes of one chart.
#[derive(Clone, Copy)]
struct Fonts {
    title: f64,
    label: f64,
    tick: f64,
    legend: f64,
    scale: f64,
}

impl Fonts {
    fn for_size((w, h): (u32, u32)) -> Self {
        let scale = (w as f64 / 900.0).min(h as f64 / 600.0).clamp(0.6, 4.0);
        Self {
            title: 24.0 * scale,
            label: 18.0 * scale,
            tick: 15.0 * scale,
            legend: 15.0 * scale,
            scale,
        }
    }
    fn px(&self, base: f64) -> u32 {
        (base * self.scale).round().max(1.0) as u32
    }
}

fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&BLACK)
}

/// Height of the x label area (tick labels plus axis description).
fn x_label_area(fonts: &Fonts) -> u32 {
    (1.6 * fonts.tick + 1.6 * fonts.label + 12.0 * fonts.scale).round() as u32
}

/// Width of the y label area needed for the given tick texts.
fn y_label_area(fonts: &Fonts, ticks: &[String]) -> u32 {
    let chars = ticks.iter().map(|t| t.chars().count()).max().unwrap_or(1) as f64;
    (chars * 0.62 * fonts.tick + 1.5 * fonts.label + 16.0 * fonts.scale).round() as u32
}

// ---------------------------------------------------------------------------
// Output plumbing
// ---------------------------------------------------------------------------

fn output_paths(stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    if stem.as_os_str().is_empty() || stem.file_name().is_none() {
        return Err(PlotError::InvalidInput(format!(
            "path stem {stem:?} has no file name"
        )));
    }
    let with = |ext: &str| {
        let mut s: OsString = stem.as_os_str().to_owned();
        s.push(ext);
        PathBuf::from(s)
    };
    Ok([with(".png"), with(".svg")])
}

fn prepare_dir(stem: &Path) -> Result<(), PlotError> {
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    Ok(())
}

/// Draws the same figure into a PNG and an SVG file.
fn render_both<F>(stem: &Path, size: (u32, u32), draw: F) -> Result<[PathBuf; 2], PlotError>
where
    F: Fn(&dyn AnyArea) -> Result<(), String>,
{
    let paths = output_paths(stem)?;
    ensure_font_registered()?;
    prepare_dir(stem)?;
    let fail = |path: &Path, message: String| PlotError::Drawing {
        path: path.to_path_buf(),
        message,
    };
    {
        let root = BitMapBackend::new(&paths[0], size).into_drawing_area();
        draw(&root).map_err(|m| fail(&paths[0], m))?;
        root.present().map_err(|e| fail(&paths[0], e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&paths[1], size).into_drawing_area();
        draw(&root).map_err(|m| fail(&paths[1], m))?;
        root.present().map_err(|e| fail(&paths[1], e.to_string()))?;
    }
    Ok(paths)
}

/// Height of the band holding a title of `px` pixels (0 without a title).
fn title_band(title: &str, px: f64) -> u32 {
    if title.is_empty() {
        0
    } else {
        (px * 1.9).round() as u32
    }
}

/// Draws `title` centred in a band at the top of `area`; returns the rest.
fn with_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    px: f64,
) -> Result<DrawingArea<DB, Shift>, String> {
    let band = title_band(title, px);
    if band == 0 {
        return Ok(area.clone());
    }
    let (top, body) = area.split_vertically(band);
    let (w, h) = top.dim_in_pixel();
    let style = font(px).pos(Pos::new(HPos::Center, VPos::Center));
    top.draw_text(
        title,
        &style,
        (w as i32 / 2, h as i32 / 2 + (0.1 * px) as i32),
    )
    .map_err(de)?;
    Ok(body)
}

fn de<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

// ---------------------------------------------------------------------------
// Line charts
// ---------------------------------------------------------------------------

/// A validated chart: data bounds resolved, ready to draw on any area.
struct Plan<'a> {
    chart: &'a Chart,
    series: &'a [Series],
    /// x and y ranges before the equal-aspect adjustment.
    x: (f64, f64),
    y: (f64, f64),
}

fn point_ok(p: &(f64, f64), log_y: bool) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0)
}

fn plan<'a>(chart: &'a Chart, series: &'a [Series]) -> Result<Plan<'a>, PlotError> {
    check_size(chart.size)?;
    let valid = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| point_ok(p, chart.log_y))
    };
    let data_x = finite_bounds(valid().map(|p| p.0));
    let data_y = finite_bounds(valid().map(|p| p.1));
    let what = if chart.log_y {
        "no point with finite x and positive finite y"
    } else {
        "no point with finite coordinates"
    };
    let x = match (chart.x_range, data_x) {
        (Some(r), _) => r,
        (None, Some(b)) => padded_range(b, 0.05),
        (None, None) => return Err(PlotError::NoData(format!("{what} (and no x_range)"))),
    };
    let y = match (chart.y_range, data_y) {
        (Some(r), _) => r,
        (None, Some(b)) if chart.log_y => log_range(b),
        (None, Some(b)) => padded_range(b, 0.05),
        (None, None) => return Err(PlotError::NoData(format!("{what} (and no y_range)"))),
    };
    check_range("x", x)?;
    check_range("y", y)?;
    if chart.log_y && y.0 <= 0.0 {
        return Err(PlotError::InvalidInput(format!(
            "log_y needs a positive y range, got ({}, {})",
            y.0, y.1
        )));
    }
    Ok(Plan {
        chart,
        series,
        x,
        y,
    })
}

/// Clips the segment `a`–`b` to the rectangle (Liang–Barsky).
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some((
        if t0 > 0.0 { at(t0) } else { a },
        if t1 < 1.0 { at(t1) } else { b },
    ))
}

/// Splits `points` into polylines inside the given ranges: broken at invalid
/// points and clipped at the range border. With `log_y` the clipping is done
/// in log space so it matches the drawn axis.
fn polylines(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    log_y: bool,
) -> Vec<Vec<(f64, f64)>> {
    let fwd = |p: (f64, f64)| if log_y { (p.0, p.1.log10()) } else { p };
    let back = |p: (f64, f64)| if log_y { (p.0, 10f64.powf(p.1)) } else { p };
    let yr = if log_y { (y.0.log10(), y.1.log10()) } else { y };
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    for p in points {
        if !point_ok(p, log_y) {
            prev = None;
            continue;
        }
        let q = fwd(*p);
        if let Some(a) = prev {
            match clip_segment(a, q, x, yr) {
                Some((s, e)) => {
                    if current.last() != Some(&back(s)) {
                        if current.len() > 1 {
                            out.push(std::mem::take(&mut current));
                        }
                        current.clear();
                        current.push(back(s));
                    }
                    current.push(back(e));
                }
                None => {
                    if current.len() > 1 {
                        out.push(std::mem::take(&mut current));
                    }
                    current.clear();
                }
            }
        }
        prev = Some(q);
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

fn inside(p: &(f64, f64), x: (f64, f64), y: (f64, f64), log_y: bool) -> bool {
    point_ok(p, log_y) && p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1
}

/// A plotters chart on Cartesian coordinates.
type Chart2d<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// An axis range `(min, max)`.
type AxisRange = (f64, f64);

fn build_chart<'a, DB: DrawingBackend, X: AsRangedCoord, Y: AsRangedCoord>(
    area: &DrawingArea<DB, Shift>,
    fonts: &Fonts,
    y_area: u32,
    x: X,
    y: Y,
) -> Result<Chart2d<'a, DB, X::CoordDescType, Y::CoordDescType>, String> {
    ChartBuilder::on(area)
        .margin_top(fonts.px(10.0))
        .margin_bottom(fonts.px(10.0))
        .margin_left(fonts.px(10.0))
        .margin_right(fonts.px(30.0))
        .x_label_area_size(x_label_area(fonts))
        .y_label_area_size(y_area)
        .build_cartesian_2d(x, y)
        .map_err(de)
}

/// The corner for the legend: the upper right unless its box would cover more data points
/// than another corner's (then the corner covering fewest; ties keep the earlier of upper
/// right, upper left, lower right, lower left). `size` is the box as fractions of the
/// plotting area.
fn legend_corner(
    plan: &Plan,
    x: (f64, f64),
    y: (f64, f64),
    log_y: bool,
    size: (f64, f64),
) -> SeriesLabelPosition {
    let ty = |v: f64| {
        if log_y {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    };
    let (y0, y1) = (ty(y.0), ty(y.1));
    let (w, h) = (size.0.min(1.0), size.1.min(1.0));
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let covered = |right: bool, upper: bool| {
        plan.series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| inside(p, x, y, log_y))
            .filter(|p| {
                let u = (p.0 - x.0) / (x.1 - x.0);
                let v = (ty(p.1) - y0) / (y1 - y0);
                let in_x = if right { u >= 1.0 - w } else { u <= w };
                let in_y = if upper { v >= 1.0 - h } else { v <= h };
                in_x && in_y
            })
            .count()
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, right, upper) in corners {
        let n = covered(right, upper);
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

/// Draws one chart (title, axes, series, legend) into `area`.
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plan: &Plan,
) -> Result<(), String> {
    let c = plan.chart;
    let fonts = Fonts::for_size(area.dim_in_pixel());
    area.fill(&WHITE).map_err(de)?;
    let body = with_title(area, &c.title, fonts.title)?;
    if c.log_y {
        let (x, y) = (plan.x, plan.y);
        let ticks = [y.0, y.1].map(|v| format_log_tick(v, y));
        let chart = build_chart(
            &body,
            &fonts,
            y_label_area(&fonts, &ticks),
            x.0..x.1,
            (y.0..y.1).log_scale(),
        )?;
        draw_series_and_mesh(chart, plan, &fonts, x, y)
    } else {
        let (x, y, y_area) = linear_layout(&body, plan, &fonts)?;
        let chart = build_chart(&body, &fonts, y_area, x.0..x.1, y.0..y.1)?;
        draw_series_and_mesh(chart, plan, &fonts, x, y)
    }
}

/// The final x and y ranges and the y label area width of a linear chart
/// drawn into `body` (the area below the title). With `equal_aspect` the
/// ranges are widened for the plotting area plotters will really use.
fn linear_layout<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    plan: &Plan,
    fonts: &Fonts,
) -> Result<(AxisRange, AxisRange, u32), String> {
    let area_for = |y: (f64, f64)| {
        let ticks = [y.0, y.1, 0.5 * (y.0 + y.1), y.0 + 0.1 * (y.1 - y.0)]
            .map(|v| format_linear_tick(v, y));
        y_label_area(fonts, &ticks)
    };
    let mut y_area = area_for(plan.y);
    if !plan.chart.equal_aspect {
        return Ok((plan.x, plan.y, y_area));
    }
    // Building a chart draws nothing, so it can be used to measure the
    // plotting area. The widened y range may need a wider label area; grow it
    // (never shrink, so this settles) and measure again.
    for _ in 0..3 {
        let probe = build_chart(body, fonts, y_area, 0.0..1.0, 0.0..1.0)?;
        let (x, y) = equal_aspect_ranges(plan.x, plan.y, probe.plotting_area().dim_in_pixel());
        let needed = area_for(y).max(y_area);
        if needed == y_area {
            return Ok((x, y, y_area));
        }
        y_area = needed;
    }
    let probe = build_chart(body, fonts, y_area, 0.0..1.0, 0.0..1.0)?;
    let (x, y) = equal_aspect_ranges(plan.x, plan.y, probe.plotting_area().dim_in_pixel());
    Ok((x, y, y_area))
}

fn draw_series_and_mesh<'a, DB, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    plan: &Plan,
    fonts: &Fonts,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let c = plan.chart;
    let log_y = c.log_y;
    let x_fmt = move |v: &f64| format_linear_tick(*v, x);
    let y_fmt = move |v: &f64| {
        if log_y {
            format_log_tick(*v, y)
        } else {
            format_linear_tick(*v, y)
        }
    };
    chart
        .configure_mesh()
        .x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .axis_desc_style(font(fonts.label))
        .label_style(font(fonts.tick))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels(8)
        .y_labels(8)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(de)?;

    let width = fonts.px(2.0);
    let radius = fonts.px(3.0).max(2) as i32;
    let legend_len = fonts.px(24.0) as i32;
    let mut labelled = 0;
    for (i, s) in plan.series.iter().enumerate() {
        let color = rgb(series_color(i));
        let line = color.stroke_width(width);
        let fill = color.filled();
        if matches!(s.style, Style::Line | Style::LineMarkers | Style::Dashed) {
            for pl in polylines(&s.points, x, y, log_y) {
                if s.style == Style::Dashed {
                    let dash = fonts.px(10.0);
                    let gap = fonts.px(6.0);
                    chart
                        .draw_series(DashedLineSeries::new(pl, dash, gap, line))
                        .map_err(de)?;
                } else {
                    chart.draw_series(LineSeries::new(pl, line)).map_err(de)?;
                }
            }
        }
        if matches!(s.style, Style::Markers | Style::LineMarkers) {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .filter(|p| inside(p, x, y, log_y))
                        .map(|&p| Circle::new(p, radius, fill)),
                )
                .map_err(de)?;
        }
        if !s.label.is_empty() {
            labelled += 1;
            // An empty series that only carries the legend entry.
            let anno = chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(de)?;
            anno.label(s.label.as_str());
            match s.style {
                Style::Line => {
                    anno.legend(move |(px, py)| {
                        PathElement::new(vec![(px, py), (px + legend_len, py)], line)
                    });
                }
                Style::Dashed => {
                    let d = legend_len / 3;
                    anno.legend(move |(px, py)| {
                        EmptyElement::at((px, py))
                            + PathElement::new(vec![(0, 0), (d, 0)], line)
                            + PathElement::new(vec![(2 * d, 0), (legend_len, 0)], line)
                    });
                }
                Style::Markers => {
                    anno.legend(move |(px, py)| {
                        Circle::new((px + legend_len / 2, py), radius, fill)
                    });
                }
                Style::LineMarkers => {
                    anno.legend(move |(px, py)| {
                        EmptyElement::at((px, py))
                            + PathElement::new(vec![(0, 0), (legend_len, 0)], line)
                            + Circle::new((legend_len / 2, 0), radius, fill)
                    });
                }
            }
        }
    }
    if labelled >= 1 && plan.series.len() >= 2 {
        let (pw, ph) = chart.plotting_area().dim_in_pixel();
        let longest = plan
            .series
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(0);
        // The legend box's size as fractions of the plotting area (glyphs ~0.55 em wide).
        let box_w =
            (longest as f64 * 0.55 * fonts.legend + legend_len as f64 + 3.0 * fonts.px(8.0) as f64)
                / pw.max(1) as f64;
        let box_h =
            (labelled as f64 * 1.3 * fonts.legend + 2.0 * fonts.px(8.0) as f64) / ph.max(1) as f64;
        chart
            .configure_series_labels()
            .position(legend_corner(plan, x, y, log_y, (box_w, box_h)))
            .label_font(font(fonts.legend))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .margin(fonts.px(8.0))
            .legend_area_size(legend_len + fonts.px(6.0) as i32)
            .draw()
            .map_err(de)?;
    }
    Ok(())
}

/// Draws `series` on one chart and writes `<stem>.png` and `<stem>.svg`.
///
/// Series colours come from [`PALETTE`] by index. A legend is drawn when there
/// are at least two series and at least one of them has a label. With
/// automatic ranges, the data range of all valid points is padded by 5 %; a
/// series may be empty or all-NaN as long as some series (or the explicit
/// `x_range` *and* `y_range`) give the axes a range — with both ranges set,
/// even no data gives a valid, empty plot.
///
/// # Errors
/// [`PlotError::NoData`] when no point is plottable and a range is missing,
/// [`PlotError::InvalidInput`] for a bad range or size; both before any file
/// is written. [`PlotError::Io`] / [`PlotError::Drawing`] when writing fails.
pub fn line_chart(
    stem: &Path,
    chart: &Chart,
    series: &[Series],
) -> Result<[PathBuf; 2], PlotError> {
    let plan = plan(chart, series)?;
    render_both(stem, chart.size, |area: &dyn AnyArea| area.chart(&plan))
}

/// Draws several charts in one figure, `cols` panels per row, row by row, under
/// a common `title`, and writes `<stem>.png` and `<stem>.svg`.
///
/// Each panel is drawn like [`line_chart`] would draw it (its own title,
/// ranges, legend); every cell of the grid has the size of the largest
/// `Chart::size` among the panels. With fewer panels than `cols`, the grid is
/// only as wide as needed.
///
/// # Errors
/// [`PlotError::NoData`] for no panels or a panel without plottable data,
/// [`PlotError::InvalidInput`] for `cols == 0` or a bad panel range or size;
/// the message names the panel (counted from 0). Nothing is written then.
pub fn grid_of_charts(
    stem: &Path,
    title: &str,
    panels: &[(Chart, Vec<Series>)],
    cols: usize,
) -> Result<[PathBuf; 2], PlotError> {
    if cols == 0 {
        return Err(PlotError::InvalidInput(
            "grid needs at least one column".into(),
        ));
    }
    if panels.is_empty() {
        return Err(PlotError::NoData("grid without panels".into()));
    }
    let plans = panels
        .iter()
        .enumerate()
        .map(|(i, (c, s))| {
            plan(c, s).map_err(|e| match e {
                PlotError::NoData(m) => PlotError::NoData(format!("panel {i}: {m}")),
                PlotError::InvalidInput(m) => PlotError::InvalidInput(format!("panel {i}: {m}")),
                other => other,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let cols = cols.min(panels.len());
    let rows = panels.len().div_ceil(cols);
    let pw = panels.iter().map(|(c, _)| c.size.0).max().unwrap_or(900);
    let ph = panels.iter().map(|(c, _)| c.size.1).max().unwrap_or(600);
    let fonts = Fonts::for_size((pw, ph));
    let title_px = fonts.title * 1.15;
    let title_h = title_band(title, title_px);
    let size = (
        pw.saturating_mul(cols as u32),
        ph.saturating_mul(rows as u32).saturating_add(title_h),
    );
    check_size(size)?;
    render_both(stem, size, |area: &dyn AnyArea| {
        area.grid(title, title_px, &plans, rows, cols)
    })
}

// ---------------------------------------------------------------------------
// Heatmaps
// ---------------------------------------------------------------------------

/// A validated heatmap.
struct HeatPlan<'a> {
    map: &'a Heatmap,
    nx: usize,
    ny: usize,
    v: (f64, f64),
}

fn heat_plan(map: &Heatmap) -> Result<HeatPlan<'_>, PlotError> {
    check_size(map.size)?;
    let ny = map.values.len();
    let nx = map.values.first().map_or(0, |r| r.len());
    if ny == 0 || nx == 0 {
        return Err(PlotError::NoData("heatmap without cells".into()));
    }
    if let Some((iy, row)) = map.values.iter().enumerate().find(|(_, r)| r.len() != nx) {
        return Err(PlotError::InvalidInput(format!(
            "heatmap row {iy} has {} cells, row 0 has {nx}",
            row.len()
        )));
    }
    check_range("x", map.x_range)?;
    check_range("y", map.y_range)?;
    let v = match map.value_range {
        _ if map.categories.len() >= 2 => (0.0, (map.categories.len() - 1) as f64),
        Some(r) => r,
        None => match finite_bounds(map.values.iter().flatten().copied()) {
            Some(b) if b.0 == b.1 => padded_range(b, 0.05),
            Some(b) => b,
            None => {
                return Err(PlotError::NoData(
                    "heatmap has no finite value (and no value_range)".into(),
                ))
            }
        },
    };
    check_range("value", v)?;
    Ok(HeatPlan { map, nx, ny, v })
}

fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plan: &HeatPlan,
) -> Result<(), String> {
    let m = plan.map;
    let fonts = Fonts::for_size(area.dim_in_pixel());
    area.fill(&WHITE).map_err(de)?;
    let body = with_title(area, &m.title, fonts.title)?;
    let v = plan.v;
    let v_fmt = move |t: &f64| format_linear_tick(*t, v);
    let v_ticks = [v.0, v.1, 0.5 * (v.0 + v.1), v.0 + 0.1 * (v.1 - v.0)].map(|t| v_fmt(&t));
    let bar_w = fonts.px(22.0);
    let bar_area = y_label_area(&fonts, &v_ticks);
    let (w, _) = body.dim_in_pixel();
    let split = w.saturating_sub(bar_w + bar_area + fonts.px(30.0)) as i32;
    let (left, right) = body.split_horizontally(split);

    let (x, y) = (m.x_range, m.y_range);
    let y_ticks =
        [y.0, y.1, 0.5 * (y.0 + y.1), y.0 + 0.1 * (y.1 - y.0)].map(|t| format_linear_tick(t, y));
    let x_fmt = move |t: &f64| format_linear_tick(*t, x);
    let y_fmt = move |t: &f64| format_linear_tick(*t, y);
    let mut chart = build_chart(
        &left,
        &fonts,
        y_label_area(&fonts, &y_ticks),
        x.0..x.1,
        y.0..y.1,
    )?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(m.x_label.as_str())
        .y_desc(m.y_label.as_str())
        .axis_desc_style(font(fonts.label))
        .label_style(font(fonts.tick))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels(8)
        .y_labels(8)
        .draw()
        .map_err(de)?;
    let dx = (x.1 - x.0) / plan.nx as f64;
    let dy = (y.1 - y.0) / plan.ny as f64;
    let t_of = |val: f64| {
        if val.is_nan() {
            f64::NAN
        } else {
            (val - v.0) / (v.1 - v.0)
        }
    };
    chart
        .draw_series(m.values.iter().enumerate().flat_map(|(iy, row)| {
            row.iter().enumerate().map(move |(ix, &val)| {
                let x0 = x.0 + ix as f64 * dx;
                let y0 = y.0 + iy as f64 * dy;
                Rectangle::new(
                    [(x0, y0), (x0 + dx, y0 + dy)],
                    rgb(colormap(t_of(val))).filled(),
                )
            })
        }))
        .map_err(de)?;
    // Frame on top of the cells.
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x.0, y.0), (x.1, y.1)],
            BLACK.stroke_width(1),
        )))
        .map_err(de)?;

    if m.categories.len() >= 2 {
        return draw_categories(&right, &fonts, m, v);
    }
    // Colour bar: same vertical layout as the map so both line up.
    let mut bar = ChartBuilder::on(&right)
        .margin_top(fonts.px(10.0))
        .margin_bottom(fonts.px(10.0))
        .margin_left(fonts.px(20.0))
        .margin_right(fonts.px(10.0))
        .x_label_area_size(x_label_area(&fonts))
        .right_y_label_area_size(bar_area)
        .build_cartesian_2d(0.0..1.0, v.0..v.1)
        .map_err(de)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .x_labels(0)
        .y_desc(m.value_label.as_str())
        .axis_desc_style(font(fonts.label))
        .label_style(font(fonts.tick))
        .y_label_formatter(&v_fmt)
        .y_labels(8)
        .draw()
        .map_err(de)?;
    let steps = 256;
    let dv = (v.1 - v.0) / steps as f64;
    bar.draw_series((0..steps).map(|k| {
        let a = v.0 + k as f64 * dv;
        Rectangle::new(
            [(0.0, a), (1.0, a + dv)],
            rgb(colormap((k as f64 + 0.5) / steps as f64)).filled(),
        )
    }))
    .map_err(de)?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, v.0), (1.0, v.1)],
        BLACK.stroke_width(1),
    )))
    .map_err(de)?;
    Ok(())
}

/// The legend of a categorical heatmap: one swatch per category, top to bottom, named.
fn draw_categories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fonts: &Fonts,
    m: &Heatmap,
    v: (f64, f64),
) -> Result<(), String> {
    let line = (2.0 * fonts.legend) as i32;
    let swatch = fonts.px(18.0) as i32;
    let x0 = fonts.px(20.0) as i32;
    let mut y = fonts.px(60.0) as i32;
    if !m.value_label.is_empty() {
        area.draw(&Text::new(
            m.value_label.clone(),
            (x0, y),
            font(fonts.label),
        ))
        .map_err(de)?;
        y += line;
    }
    for (k, name) in m.categories.iter().enumerate() {
        let t = (k as f64 - v.0) / (v.1 - v.0);
        area.draw(&Rectangle::new(
            [(x0, y), (x0 + swatch, y + swatch)],
            rgb(colormap(t)).filled(),
        ))
        .map_err(de)?;
        area.draw(&Rectangle::new(
            [(x0, y), (x0 + swatch, y + swatch)],
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
        area.draw(&Text::new(
            name.clone(),
            (x0 + swatch + fonts.px(8.0) as i32, y + swatch / 4),
            font(fonts.legend),
        ))
        .map_err(de)?;
        y += line;
    }
    Ok(())
}

/// Draws `map` as coloured cells (viridis, NaN cells grey) with a colour bar
/// labelled `value_label`, and writes `<stem>.png` and `<stem>.svg`.
///
/// # Errors
/// [`PlotError::NoData`] when there are no cells, or no finite value and no
/// `value_range`; [`PlotError::InvalidInput`] for ragged rows or a bad range or
/// size; both before any file is written.
pub fn heatmap(stem: &Path, map: &Heatmap) -> Result<[PathBuf; 2], PlotError> {
    let plan = heat_plan(map)?;
    render_both(stem, map.size, |area: &dyn AnyArea| area.heat(&plan))
}

// ---------------------------------------------------------------------------
// Backend dispatch: one drawing closure for both backends
// ---------------------------------------------------------------------------

/// The drawing operations of this crate on a root area of either backend.
trait AnyArea {
    fn chart(&self, plan: &Plan) -> Result<(), String>;
    fn heat(&self, plan: &HeatPlan) -> Result<(), String>;
    fn grid(
        &self,
        title: &str,
        title_px: f64,
        plans: &[Plan],
        rows: usize,
        cols: usize,
    ) -> Result<(), String>;
}

impl<DB: DrawingBackend> AnyArea for DrawingArea<DB, Shift> {
    fn chart(&self, plan: &Plan) -> Result<(), String> {
        draw_chart(self, plan)
    }
    fn heat(&self, plan: &HeatPlan) -> Result<(), String> {
        draw_heatmap(self, plan)
    }
    fn grid(
        &self,
        title: &str,
        title_px: f64,
        plans: &[Plan],
        rows: usize,
        cols: usize,
    ) -> Result<(), String> {
        self.fill(&WHITE).map_err(de)?;
        let body = with_title(self, title, title_px)?;
        let cells = body.split_evenly((rows, cols));
        for (cell, plan) in cells.iter().zip(plans) {
            draw_chart(cell, plan)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
