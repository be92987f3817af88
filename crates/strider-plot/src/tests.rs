//! Tests of the figure functions and of the range and layout computations.

use super::*;

/// A fresh, test-specific output directory under the system temp dir,
/// removed again when dropped.
struct OutDir(PathBuf);

impl std::ops::Deref for OutDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for OutDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn out_dir(name: &str) -> OutDir {
    let dir = std::env::temp_dir().join(format!("strider-plot-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    OutDir(dir)
}

/// Width and height from the IHDR chunk of a PNG file.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// Decoded RGB pixels of a PNG: (width, height, rgb bytes).
fn png_pixels(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn pixel(img: &(u32, u32, Vec<u8>), x: u32, y: u32) -> (u8, u8, u8) {
    let i = 3 * (y * img.0 + x) as usize;
    (img.2[i], img.2[i + 1], img.2[i + 2])
}

fn sine(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin()))
        .collect()
}

#[test]
fn line_chart_writes_nonempty_png_and_svg() {
    let dir = out_dir("basic");
    let chart = Chart::new("Sine", "t [s]", "x [m]");
    let series = [
        Series::new("sin", sine(100), Style::Line),
        Series::new("samples", sine(10), Style::Markers),
        Series::new("dashed", vec![(0.0, 0.5), (9.0, -0.5)], Style::Dashed),
        Series::new("both", sine(20), Style::LineMarkers),
    ];
    let [png, svg] = line_chart(&dir.join("sine"), &chart, &series).unwrap();
    assert_eq!(png, dir.join("sine.png"));
    assert_eq!(svg, dir.join("sine.svg"));
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!(std::fs::metadata(&svg).unwrap().len() > 1000);
}

#[test]
fn png_has_requested_pixel_size() {
    let dir = out_dir("size");
    let mut chart = Chart::new("Size", "x", "y");
    chart.size = (640, 410);
    let [png, _] = line_chart(
        &dir.join("s"),
        &chart,
        &[Series::new("", sine(5), Style::Line)],
    )
    .unwrap();
    assert_eq!(png_size(&png), (640, 410));
    assert_eq!(Chart::new("", "", "").size, (900, 600));
}

#[test]
fn svg_contains_title_and_axis_labels() {
    let dir = out_dir("svgtext");
    let chart = Chart::new(
        "Hip height over time",
        "time in seconds",
        "height in metres",
    );
    let [_, svg] = line_chart(
        &dir.join("t"),
        &chart,
        &[Series::new("hip", sine(30), Style::Line)],
    )
    .unwrap();
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(text.starts_with("<svg"));
    for needle in [
        "Hip height over time",
        "time in seconds",
        "height in metres",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
}

#[test]
fn png_text_is_rendered_with_embedded_font() {
    // The title band must contain dark (text) pixels; without a usable font
    // plotters would fail or leave it white.
    let dir = out_dir("font");
    let chart = Chart::new("WWWWWWWWWWWWWWWW", "x", "y");
    let [png, _] = line_chart(
        &dir.join("f"),
        &chart,
        &[Series::new("", sine(5), Style::Line)],
    )
    .unwrap();
    let img = png_pixels(&png);
    let band = title_band("W", Fonts::for_size((900, 600)).title);
    let dark = (0..band)
        .flat_map(|y| (0..img.0).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (r, g, b) = pixel(&img, x, y);
            (r as u32 + g as u32 + b as u32) < 150
        })
        .count();
    assert!(dark > 200, "only {dark} dark pixels in the title band");
    assert!(ensure_font_registered().is_ok());
}

#[test]
fn legend_labels_appear_in_svg_only_with_several_series() {
    let dir = out_dir("legend");
    let chart = Chart::new("L", "x", "y");
    let two = [
        Series::new("alpha-series", sine(10), Style::Line),
        Series::new("beta-series", sine(12), Style::Markers),
    ];
    let [_, svg] = line_chart(&dir.join("two"), &chart, &two).unwrap();
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(text.contains("alpha-series") && text.contains("beta-series"));
    let [_, svg] = line_chart(&dir.join("one"), &chart, &two[..1]).unwrap();
    assert!(!std::fs::read_to_string(svg)
        .unwrap()
        .contains("alpha-series"));
}

#[test]
fn nan_only_and_empty_input_give_no_data_and_write_nothing() {
    let dir = out_dir("nodata");
    let chart = Chart::new("N", "x", "y");
    let nan = Series::new(
        "nan",
        vec![(f64::NAN, 1.0), (0.0, f64::INFINITY)],
        Style::Line,
    );
    for series in [
        vec![nan],
        vec![],
        vec![Series::new("e", vec![], Style::Markers)],
    ] {
        let err = line_chart(&dir.join("n"), &chart, &series).unwrap_err();
        assert!(matches!(err, PlotError::NoData(_)), "{err:?}");
    }
    assert!(!dir.exists(), "an error must not leave files behind");

    let mut log = chart.clone();
    log.log_y = true;
    let nonpositive = Series::new("", vec![(0.0, 0.0), (1.0, -2.0)], Style::Line);
    assert!(matches!(
        line_chart(&dir.join("l"), &log, &[nonpositive]),
        Err(PlotError::NoData(_))
    ));
}

#[test]
fn empty_data_with_explicit_ranges_is_an_empty_valid_plot() {
    let dir = out_dir("emptyranges");
    let mut chart = Chart::new("Empty", "x", "y");
    chart.x_range = Some((0.0, 1.0));
    chart.y_range = Some((-1.0, 1.0));
    let [png, svg] = line_chart(&dir.join("e"), &chart, &[]).unwrap();
    assert_eq!(png_size(&png), (900, 600));
    assert!(std::fs::read_to_string(svg).unwrap().contains("Empty"));
}

#[test]
fn nan_points_are_skipped_and_lines_broken() {
    let pts = [
        (0.0, 0.0),
        (1.0, 1.0),
        (f64::NAN, 0.0),
        (2.0, 2.0),
        (3.0, 3.0),
        (4.0, f64::NAN),
    ];
    let lines = polylines(&pts, (-1.0, 5.0), (-1.0, 5.0), false);
    assert_eq!(
        lines,
        vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]
    );
    // A chart with such data still renders.
    let dir = out_dir("nan");
    let chart = Chart::new("gaps", "x", "y");
    line_chart(
        &dir.join("g"),
        &chart,
        &[Series::new("", pts.to_vec(), Style::LineMarkers)],
    )
    .unwrap();
}

#[test]
fn lines_are_clipped_to_explicit_ranges() {
    let lines = polylines(&[(-1.0, 0.5), (2.0, 0.5)], (0.0, 1.0), (0.0, 1.0), false);
    assert_eq!(lines, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
    assert!(polylines(&[(2.0, 2.0), (3.0, 3.0)], (0.0, 1.0), (0.0, 1.0), false).is_empty());
    // In log space: from 1e-3 to 1e3 clipped to [1e-1, 1e1].
    let lines = polylines(&[(0.0, 1e-3), (1.0, 1e3)], (0.0, 1.0), (1e-1, 1e1), true);
    let (a, b) = (lines[0][0], lines[0][1]);
    assert!((a.0 - 1.0 / 3.0).abs() < 1e-12 && (a.1 - 0.1).abs() < 1e-12);
    assert!((b.0 - 2.0 / 3.0).abs() < 1e-12 && (b.1 - 10.0).abs() < 1e-9);
}

#[test]
fn degenerate_ranges_are_padded_without_panicking() {
    for v in [0.0, 3.0, -1e-7, 1e12] {
        let (lo, hi) = padded_range((v, v), 0.05);
        assert!(lo < v && v < hi, "({lo}, {hi}) around {v}");
    }
    assert_eq!(padded_range((0.0, 10.0), 0.05), (-0.5, 10.5));
    let dir = out_dir("degenerate");
    let chart = Chart::new("same", "x", "y");
    let same = Series::new("", vec![(2.0, 5.0); 4], Style::Markers);
    line_chart(&dir.join("d"), &chart, &[same]).unwrap();
    let mut log = chart.clone();
    log.log_y = true;
    line_chart(
        &dir.join("dl"),
        &log,
        &[Series::new("", vec![(1.0, 1e-4)], Style::Markers)],
    )
    .unwrap();
}

#[test]
fn equal_aspect_gives_equal_pixels_per_unit() {
    for (x, y, px) in [
        ((0.0, 4.0), (-0.1, 0.1), (800u32, 500u32)),
        ((0.0, 0.1), (-3.0, 3.0), (800, 500)),
        ((-1.0, 1.0), (-1.0, 1.0), (300, 700)),
    ] {
        let (ex, ey) = equal_aspect_ranges(x, y, px);
        let ppu_x = px.0 as f64 / (ex.1 - ex.0);
        let ppu_y = px.1 as f64 / (ey.1 - ey.0);
        assert!((ppu_x / ppu_y - 1.0).abs() < 1e-12, "{ppu_x} vs {ppu_y}");
        assert!(ex.0 <= x.0 && ex.1 >= x.1 && ey.0 <= y.0 && ey.1 >= y.1);
        // Centres are kept.
        assert!(((ex.0 + ex.1) - (x.0 + x.1)).abs() < 1e-12);
        assert!(((ey.0 + ey.1) - (y.0 + y.1)).abs() < 1e-12);
    }
}

#[test]
fn equal_aspect_uses_the_real_plotting_area() {
    // Build the chart the way draw_chart does and check the final ranges
    // against the pixel size plotters really uses.
    let mut chart = Chart::new("top view", "x [m]", "y [m]");
    chart.equal_aspect = true;
    let series = [Series::new("", vec![(0.0, -0.1), (4.0, 0.1)], Style::Line)];
    let plan = plan(&chart, &series).unwrap();
    let dir = out_dir("aspect");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("a.svg");
    let root = SVGBackend::new(&path, chart.size).into_drawing_area();
    let fonts = Fonts::for_size(chart.size);
    let body = with_title(&root, &chart.title, fonts.title).unwrap();
    let (x, y, y_area) = linear_layout(&body, &plan, &fonts).unwrap();
    assert!(x.0 <= 0.0 && x.1 >= 4.0 && y.0 <= -0.1 && y.1 >= 0.1);
    let c = build_chart(&body, &fonts, y_area, x.0..x.1, y.0..y.1).unwrap();
    let area = c.plotting_area();
    let (p0, p1) = (
        area.map_coordinate(&(x.0, y.0)),
        area.map_coordinate(&(x.1, y.1)),
    );
    let ppu_x = (p1.0 - p0.0).abs() as f64 / (x.1 - x.0);
    let ppu_y = (p1.1 - p0.1).abs() as f64 / (y.1 - y.0);
    assert!(
        (ppu_x / ppu_y - 1.0).abs() < 0.01,
        "{ppu_x} px/unit on x, {ppu_y} on y"
    );
    // Without equal_aspect the same data is stretched very differently.
    let mut free = chart.clone();
    free.equal_aspect = false;
    let plan = super::plan(&free, &series).unwrap();
    let (x, y, _) = linear_layout(&body, &plan, &fonts).unwrap();
    let (w, h) = area.dim_in_pixel();
    assert!((h as f64 / (y.1 - y.0)) / (w as f64 / (x.1 - x.0)) > 5.0);
}

#[test]
fn bad_ranges_and_sizes_are_invalid_input() {
    let dir = out_dir("invalid");
    let s = [Series::new("", sine(5), Style::Line)];
    let mut c = Chart::new("bad", "x", "y");
    c.x_range = Some((1.0, 0.0));
    assert!(matches!(
        line_chart(&dir.join("a"), &c, &s),
        Err(PlotError::InvalidInput(_))
    ));
    let mut c = Chart::new("bad", "x", "y");
    c.y_range = Some((f64::NAN, 1.0));
    assert!(matches!(
        line_chart(&dir.join("b"), &c, &s),
        Err(PlotError::InvalidInput(_))
    ));
    let mut c = Chart::new("bad", "x", "y");
    c.log_y = true;
    c.y_range = Some((0.0, 1.0));
    assert!(matches!(
        line_chart(&dir.join("c"), &c, &s),
        Err(PlotError::InvalidInput(_))
    ));
    let mut c = Chart::new("bad", "x", "y");
    c.size = (0, 600);
    assert!(matches!(
        line_chart(&dir.join("d"), &c, &s),
        Err(PlotError::InvalidInput(_))
    ));
    let huge = [Series::new(
        "",
        vec![(-f64::MAX, 0.0), (f64::MAX, 1.0)],
        Style::Line,
    )];
    let c = Chart::new("huge", "x", "y");
    assert!(matches!(
        line_chart(&dir.join("e"), &c, &huge),
        Err(PlotError::InvalidInput(_))
    ));
    assert!(matches!(
        line_chart(Path::new(""), &Chart::new("", "", ""), &s),
        Err(PlotError::InvalidInput(_))
    ));
    assert!(!dir.exists());
}

#[test]
fn stem_dots_are_kept() {
    let [png, svg] = output_paths(Path::new("runs/v1.2/fig.final")).unwrap();
    assert_eq!(png, Path::new("runs/v1.2/fig.final.png"));
    assert_eq!(svg, Path::new("runs/v1.2/fig.final.svg"));
}

#[test]
fn log_axis_range_covers_whole_decades() {
    let (lo, hi) = log_range((3e-12, 0.2));
    assert_eq!((lo, hi), (1e-13, 1.0));
    let (lo, hi) = log_range((5.0, 5.0));
    assert!(lo <= 5.0 && hi >= 5.0 && hi / lo >= 10.0);
    let dir = out_dir("log");
    let mut c = Chart::new("conv", "iteration", "residual");
    c.log_y = true;
    let s = Series::new(
        "r",
        vec![(0.0, 1e-1), (1.0, 1e-4), (2.0, 0.0), (3.0, 1e-12)],
        Style::LineMarkers,
    );
    let [_, svg] = line_chart(&dir.join("c"), &c, &[s]).unwrap();
    assert!(std::fs::read_to_string(svg).unwrap().contains("1e-12"));
}

#[test]
fn tick_labels_are_short() {
    assert_eq!(format_linear_tick(2.7e-17, (-1.0, 1.0)), "0");
    assert_eq!(format_linear_tick(0.5, (-1.0, 1.0)), "0.5");
    assert_eq!(format_linear_tick(0.30000000000000004, (0.0, 1.0)), "0.3");
    assert_eq!(format_linear_tick(250000.0, (0.0, 1e6)), "2.5e5");
    assert_eq!(format_log_tick(1e-6, (1e-9, 1.0)), "1e-6");
    assert_eq!(format_log_tick(0.01, (1e-3, 1.0)), "0.01");
}

fn map_with(values: Vec<Vec<f64>>) -> Heatmap {
    let mut m = Heatmap::new("Basin", "gamma", "theta", (0.0, 1.0), (-1.0, 1.0), values);
    m.value_label = "strides to fall".into();
    m
}

#[test]
fn heatmap_draws_nan_cells_grey_and_labels_the_colour_bar() {
    let dir = out_dir("heat");
    // Row 0 (bottom) is NaN, row 1 (top) has a value.
    let m = map_with(vec![vec![f64::NAN], vec![1.0]]);
    let [png, svg] = heatmap(&dir.join("h"), &m).unwrap();
    let img = png_pixels(&png);
    assert_eq!((img.0, img.1), (900, 600));
    let (x, low, high) = (405, 420, 180);
    assert_eq!(pixel(&img, x, low), NAN_COLOR);
    let top = pixel(&img, x, high);
    assert_ne!(top, NAN_COLOR);
    assert_eq!(
        top,
        colormap(0.5),
        "single value maps to the middle of the colour map"
    );
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(text.contains("strides to fall") && text.contains("Basin"));
}

#[test]
fn heatmap_bad_input_is_an_error() {
    let dir = out_dir("heatbad");
    assert!(matches!(
        heatmap(&dir.join("a"), &map_with(vec![])),
        Err(PlotError::NoData(_))
    ));
    assert!(matches!(
        heatmap(&dir.join("b"), &map_with(vec![vec![]])),
        Err(PlotError::NoData(_))
    ));
    assert!(matches!(
        heatmap(&dir.join("c"), &map_with(vec![vec![f64::NAN; 3]; 2])),
        Err(PlotError::NoData(_))
    ));
    assert!(matches!(
        heatmap(&dir.join("d"), &map_with(vec![vec![1.0, 2.0], vec![3.0]])),
        Err(PlotError::InvalidInput(_))
    ));
    let mut m = map_with(vec![vec![1.0]]);
    m.x_range = (1.0, 1.0);
    assert!(matches!(
        heatmap(&dir.join("e"), &m),
        Err(PlotError::InvalidInput(_))
    ));
    assert!(!dir.exists());
    // All-NaN is fine once a value range is given.
    let mut m = map_with(vec![vec![f64::NAN; 3]; 2]);
    m.value_range = Some((0.0, 10.0));
    heatmap(&dir.join("f"), &m).unwrap();
}

#[test]
fn colormap_ends_and_nan() {
    assert_eq!(colormap(0.0), VIRIDIS[0]);
    assert_eq!(colormap(1.0), VIRIDIS[8]);
    assert_eq!(colormap(-3.0), VIRIDIS[0]);
    assert_eq!(colormap(f64::INFINITY), VIRIDIS[8]);
    assert_eq!(colormap(f64::NAN), NAN_COLOR);
    assert_eq!(series_color(0), series_color(PALETTE.len()));
    assert_ne!(series_color(0), series_color(1));
}

#[test]
fn grid_of_charts_lays_out_panels() {
    let dir = out_dir("grid");
    let panel = |t: &str| {
        (
            Chart::new(t, "q", "dq/dt"),
            vec![Series::new("", sine(40), Style::Line)],
        )
    };
    let panels = [panel("stance plane"), panel("swing plane"), panel("third")];
    let [png, svg] = grid_of_charts(&dir.join("g"), "Limit cycle", &panels, 2).unwrap();
    let title_h = title_band("Limit cycle", Fonts::for_size((900, 600)).title * 1.15);
    assert_eq!(png_size(&png), (1800, 1200 + title_h));
    let text = std::fs::read_to_string(svg).unwrap();
    for t in ["Limit cycle", "stance plane", "swing plane", "third"] {
        assert!(text.contains(t), "{t}");
    }
    // More columns than panels: only as wide as needed.
    let [png, _] = grid_of_charts(&dir.join("w"), "", &panels[..2], 5).unwrap();
    assert_eq!(png_size(&png), (1800, 600));
}

#[test]
fn grid_of_charts_errors() {
    let dir = out_dir("griderr");
    let ok = (
        Chart::new("a", "x", "y"),
        vec![Series::new("", sine(5), Style::Line)],
    );
    let bad = (
        Chart::new("b", "x", "y"),
        vec![Series::new("", vec![(f64::NAN, 0.0)], Style::Line)],
    );
    assert!(matches!(
        grid_of_charts(&dir.join("a"), "t", &[], 2),
        Err(PlotError::NoData(_))
    ));
    assert!(matches!(
        grid_of_charts(&dir.join("b"), "t", std::slice::from_ref(&ok), 0),
        Err(PlotError::InvalidInput(_))
    ));
    match grid_of_charts(&dir.join("c"), "t", &[ok, bad], 2) {
        Err(PlotError::NoData(m)) => assert!(m.contains("panel 1"), "{m}"),
        other => panic!("expected NoData, got {other:?}"),
    }
    assert!(!dir.exists());
}

/// An animation is a GIF89a of the requested size with a frame per input frame, and
/// mismatched input is an error that writes nothing.
#[test]
fn animation_gif_writes_moving_frames() {
    let dir = out_dir("anim");
    let path = dir.0.join("a.gif");
    let panel = AnimPanel {
        title: "panel".into(),
        x_label: "x (m)".into(),
        y_label: "z (m)".into(),
        x_range: (0.0, 1.0),
        y_range: (0.0, 1.0),
    };
    let frames: Vec<AnimFrame> = (0..5)
        .map(|k| AnimFrame {
            caption: format!("frame {k}"),
            panels: vec![AnimContent {
                polygons: vec![(
                    vec![(0.1, 0.1), (0.3, 0.1), (0.2 * k as f64, 0.3)],
                    (200, 40, 40),
                )],
                lines: vec![(vec![(0.0, 0.0), (0.2 * k as f64, 0.5)], 0)],
                dots: vec![((0.2 * k as f64, 0.5), 6, 1)],
                view: None,
            }],
        })
        .collect();
    animation_gif(
        &path,
        std::slice::from_ref(&panel),
        &frames,
        100,
        (320, 200),
    )
    .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    let le = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    assert_eq!((le(6), le(8)), (320, 200));
    // Five frames: five image descriptors after graphic-control blocks (0x21 0xF9).
    let gce = bytes.windows(2).filter(|w| w == &[0x21, 0xF9]).count();
    assert!(gce >= 5, "{gce} frames");
    let bad = dir.0.join("bad.gif");
    let e = animation_gif(&bad, &[panel.clone(), panel], &frames, 100, (320, 200)).unwrap_err();
    assert!(matches!(e, PlotError::InvalidInput(_)), "{e}");
    assert!(!bad.exists());
}

/// The shared palette and the parallel encoder keep the pictures: every frame decodes to
/// what `render_frame` drew, the background and the plot colours exactly, anti-aliased
/// edges to within a few levels, in order and with the delay asked for.
#[test]
fn animation_gif_decodes_to_the_drawn_frames() {
    let dir = out_dir("anim-roundtrip");
    let path = dir.0.join("a.gif");
    let panel = AnimPanel {
        title: "panel".into(),
        x_label: "x (m)".into(),
        y_label: "z (m)".into(),
        x_range: (0.0, 1.0),
        y_range: (0.0, 1.0),
    };
    // More frames than one parallel chunk, so chunks must come out in order.
    let frames: Vec<AnimFrame> = (0..20)
        .map(|k| {
            let x = 0.05 * k as f64;
            AnimFrame {
                caption: format!("t = {x:.2} s"),
                panels: vec![AnimContent {
                    polygons: vec![(
                        vec![(x, 0.1), (x + 0.2, 0.1), (x + 0.1, 0.3)],
                        (41, 128, 185),
                    )],
                    lines: vec![(vec![(0.0, 0.0), (x, 0.8)], 0)],
                    dots: vec![((x, 0.5), 6, 3)],
                    view: None,
                }],
            }
        })
        .collect();
    let size = (320, 200);
    animation_gif(&path, std::slice::from_ref(&panel), &frames, 80, size).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&path).unwrap())
        .unwrap();
    // Anti-aliased text and edges: more colours than a GIF palette holds, so the frames
    // go through the quantiser, not an exact palette.
    let colours: std::collections::HashSet<Vec<u8>> = frames
        .iter()
        .flat_map(|f| render_frame(std::slice::from_ref(&panel), f, size).unwrap())
        .collect::<Vec<u8>>()
        .chunks_exact(3)
        .map(|c| c.to_vec())
        .collect();
    assert!(colours.len() > 256, "{} colours", colours.len());
    let mut k = 0;
    while let Some(f) = decoder.read_next_frame().unwrap() {
        assert_eq!((f.width as u32, f.height as u32), size);
        assert_eq!(f.delay, 8, "hundredths of a second");
        let drawn = render_frame(std::slice::from_ref(&panel), &frames[k], size).unwrap();
        let (mut worst_flat, mut total) = (0u32, 0u64);
        for (d, g) in drawn.chunks_exact(3).zip(f.buffer.chunks_exact(4)) {
            let err = (0..3).map(|i| d[i].abs_diff(g[i]) as u32).max().unwrap();
            total += err as u64;
            // White background and the flat plot colours are in the palette exactly.
            if d == [255, 255, 255] || d == [41, 128, 185] {
                worst_flat = worst_flat.max(err);
            }
        }
        assert_eq!(worst_flat, 0, "frame {k}: a flat colour changed");
        let mean = total as f64 / (size.0 * size.1) as f64;
        assert!(mean < 1.0, "frame {k}: mean error {mean} levels");
        k += 1;
    }
    assert_eq!(k, frames.len());
}
