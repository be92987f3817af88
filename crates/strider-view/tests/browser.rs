//! The viewer in a real browser: headless Chromium loads pages written from short runs,
//! and the tests read back its DOM (`--dump-dom`) and screenshots (`--screenshot`).
//!
//! Chromium is found as `$STRIDER_CHROMIUM`, else `chromium`, `chromium-browser` or
//! `google-chrome` on the PATH. Without one the tests print a notice and pass, so
//! `cargo test` works on a machine with only Rust, unless `STRIDER_BROWSER_TESTS=1`
//! (set by `.ci/run`, which installs Debian's chromium), where a missing browser fails.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use strider_biped::scenarios::{run_scenario, Scenario};
use strider_biped::{Biped, BipedConfig, SimulationOptions};
use strider_view::{BipedRecorder, Motion, Scene};
use strider_walk::{run_walk, WalkMode, WalkSpec};

mod common;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

fn chromium() -> Option<PathBuf> {
    static FOUND: OnceLock<Option<PathBuf>> = OnceLock::new();
    FOUND
        .get_or_init(|| {
            if let Some(p) = std::env::var_os("STRIDER_CHROMIUM") {
                return Some(PathBuf::from(p));
            }
            let path = std::env::var_os("PATH")?;
            ["chromium", "chromium-browser", "google-chrome"]
                .iter()
                .flat_map(|n| std::env::split_paths(&path).map(move |d| d.join(n)))
                .find(|p| p.is_file())
        })
        .clone()
}

/// The browser, or `None` after a notice (a failure when browser tests are required).
fn browser() -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        let required = std::env::var("STRIDER_BROWSER_TESTS").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "STRIDER_BROWSER_TESTS=1 but no Chromium found (set STRIDER_CHROMIUM or install chromium)"
        );
        eprintln!("notice: no Chromium found; browser test skipped (STRIDER_BROWSER_TESTS=1 makes this a failure)");
    }
    found
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("browser")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs headless Chromium on `page#fragment`; returns its stderr.
fn chrome(exe: &Path, page: &Path, fragment: &str, action: &str) -> (String, String) {
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile = out_dir("profiles").join(format!("p{}-{n}", std::process::id()));
    let url = format!("file://{}#{fragment}", page.display());
    let out = Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            // Software WebGL: headless Chromium on a machine without a GPU.
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--enable-logging=stderr",
            "--v=0",
            &format!("--window-size={WIDTH},{HEIGHT}"),
            "--virtual-time-budget=3000",
            &format!("--user-data-dir={}", profile.display()),
            action,
            &url,
        ])
        .output()
        .expect("running chromium");
    let _ = std::fs::remove_dir_all(&profile);
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The page's DOM after it ran, and the console lines that report errors.
fn load(exe: &Path, page: &Path, fragment: &str) -> String {
    let (dom, log) = chrome(exe, page, fragment, "--dump-dom");
    let bad: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("CONSOLE") && (l.contains("Uncaught") || l.contains("Error")))
        .collect();
    assert!(bad.is_empty(), "console errors: {bad:#?}");
    let head = &dom[..dom.find("<head>").expect("a DOM")];
    assert!(
        head.contains(r#"data-status="ready""#),
        "page did not finish: {head}"
    );
    assert!(
        head.contains(r#"data-errors="0""#),
        "page reported errors: {head}"
    );
    assert!(
        head.contains(r#"data-warnings="0""#),
        "page reported warnings: {head}"
    );
    dom
}

struct Shot {
    w: usize,
    h: usize,
    px: Vec<u8>,
}

impl Shot {
    fn rgb(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.w + x);
        [self.px[i], self.px[i + 1], self.px[i + 2]]
    }
}

fn screenshot(exe: &Path, page: &Path, fragment: &str) -> Shot {
    let file = page.with_file_name(format!(
        "shot-{}.png",
        fragment.replace(['=', '&', '.'], "_")
    ));
    let _ = std::fs::remove_file(&file);
    chrome(
        exe,
        page,
        fragment,
        &format!("--screenshot={}", file.display()),
    );
    let dec = png::Decoder::new(std::fs::File::open(&file).expect("a screenshot"));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = buf[..info.buffer_size()]
        .chunks(ch)
        .flat_map(|c| [c[0], c[1], c[2]])
        .collect();
    Shot {
        w: info.width as usize,
        h: info.height as usize,
        px,
    }
}

/// A walker's pixel: the bodies are saturated colours, the floor, grid and sky grey.
fn is_walker(c: [u8; 3]) -> bool {
    let max = c.iter().max().unwrap();
    let min = c.iter().min().unwrap();
    max - min >= 40
}

fn hue(c: [u8; 3]) -> Option<f64> {
    let [r, g, b] = c.map(|v| v as f64 / 255.0);
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let d = max - min;
    if d < 0.15 {
        return None;
    }
    let h = if max == r {
        ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        (b - r) / d + 2.0
    } else {
        (r - g) / d + 4.0
    };
    Some(60.0 * h)
}

fn centroid(s: &Shot, keep: impl Fn(usize, usize, [u8; 3]) -> bool) -> Option<(f64, f64, usize)> {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for y in 0..s.h {
        for x in 0..s.w {
            if keep(x, y, s.rgb(x, y)) {
                sx += x as f64;
                sy += y as f64;
                n += 1;
            }
        }
    }
    (n > 0).then(|| (sx / n as f64, sy / n as f64, n))
}

fn biped_walk_page() -> &'static (PathBuf, Scene, Motion) {
    static PAGE: OnceLock<(PathBuf, Scene, Motion)> = OnceLock::new();
    PAGE.get_or_init(|| {
        let mut spec = WalkSpec::new(WalkMode::ThreeD);
        spec.run.steps = 4;
        let mut rec = BipedRecorder::for_config(&spec.model).unwrap();
        let report = run_walk(&spec, |s| {
            rec.sample(s);
            ControlFlow::Continue(())
        })
        .unwrap();
        assert!(report.result.duration > 2.5, "{}", report.result.duration);
        let (scene, motion) = rec.finish_walk(&spec, &report).unwrap();
        let dir = out_dir("biped3d");
        let page = strider_view::write_viewer(&dir, &scene, &motion).unwrap();
        (page, scene, motion)
    })
}

/// Simulation options with a sample every millisecond.
fn sampled_every_ms() -> SimulationOptions {
    SimulationOptions::default().with_sample_dt(1e-3)
}

fn scenario_page(
    name: &str,
    scenario: Scenario,
    duration: f64,
    hip_width: f64,
) -> (PathBuf, Scene, Motion) {
    let biped = Biped::new(BipedConfig {
        hip_width,
        ..Default::default()
    })
    .unwrap();
    let mut rec = BipedRecorder::new(&biped);
    let summary = run_scenario(biped, scenario, duration, &sampled_every_ms(), |s| {
        rec.sample(s);
        ControlFlow::Continue(())
    })
    .unwrap();
    let (scene, motion) = rec.finish_scenario(&summary).unwrap();
    let page = strider_view::write_viewer(&out_dir(name), &scene, &motion).unwrap();
    (page, scene, motion)
}

#[test]
fn biped_and_simple_walker_pages_load_without_console_errors() {
    let Some(exe) = browser() else { return };
    let (page, _, m) = biped_walk_page();
    let dom = load(&exe, page, "t=0");
    assert!(
        dom.contains(r#"<td id="p-state">1: right stance, left foot behind</td>"#),
        "panel state"
    );
    // The simple walker, open loop from its limit cycle.
    let (_, scene, motion) = common::simple_walk(4, 0.01);
    let spage = strider_view::write_viewer(&out_dir("simple"), &scene, &motion).unwrap();
    let dom = load(&exe, &spage, "t=1&view=follow");
    assert!(dom.contains(r#"<td id="p-step">2 of 4"#), "panel step");
    assert!(m.touchdowns.len() >= 3);
}

#[test]
fn side_view_moves_forward_and_front_view_differs() {
    let Some(exe) = browser() else { return };
    let (page, scene, m) = biped_walk_page();
    let clean = "&ui=0&overlays=0";
    let a = screenshot(&exe, page, &format!("t=0&view=side{clean}"));
    let b = screenshot(&exe, page, &format!("t=2&view=side{clean}"));
    let f = screenshot(&exe, page, &format!("t=2&view=front{clean}"));
    assert_eq!((a.w, a.h), (WIDTH as usize, HEIGHT as usize));
    let differ = |p: &Shot, q: &Shot| p.px.iter().zip(&q.px).filter(|(x, y)| x != y).count();
    assert!(
        differ(&a, &b) > 2000,
        "t=0 and t=2 look alike: {}",
        differ(&a, &b)
    );
    assert!(
        differ(&b, &f) > 2000,
        "front and side look alike: {}",
        differ(&b, &f)
    );
    let (ca, _, na) = centroid(&a, |_, _, c| is_walker(c)).expect("walker pixels at t=0");
    let (cb, _, nb) = centroid(&b, |_, _, c| is_walker(c)).expect("walker pixels at t=2");
    assert!(na > 3000 && nb > 3000, "{na} {nb}");
    // Prediction: the CoM's advance on screen, less the side camera's pan (its dead zone
    // keeps the CoM within halfWidth - 0.45 H of the frame's centre, as viewer.js does).
    let h = scene.view_height;
    let px_per_m = HEIGHT as f64 / h;
    let half = h / 2.0 * WIDTH as f64 / HEIGHT as f64;
    let dead = half - 0.45 * h;
    let k2 = m.index_at(2.0);
    let mut c = m.com(0)[0];
    for k in 0..=k2 {
        let x = m.com(k)[0];
        if x - c > dead {
            c = x - dead;
        } else if c - x > dead {
            c = x + dead;
        }
    }
    let predicted = (m.com(k2)[0] - c) * px_per_m;
    let moved = cb - ca;
    eprintln!("side view: centroid moved {moved:.1} px, CoM on screen {predicted:.1} px");
    assert!(
        moved > 40.0,
        "the walker did not move forward on screen: {moved:.1} px"
    );
    assert!(
        (moved - predicted).abs() < 0.3 * predicted.abs() + 25.0,
        "moved {moved:.1} px, the CoM {predicted:.1} px"
    );
}

#[test]
fn a_fall_shows_its_reason_at_the_fall_time() {
    let Some(exe) = browser() else { return };
    let (page, _, m) = scenario_page("fall", Scenario::PassiveFall, 3.0, 0.3);
    let fall = m.fall.clone().expect("the passive biped falls");
    let before = load(&exe, &page, &format!("t={}", fall.t - 0.3));
    assert!(
        before.contains(r#"<tr id="r-fall" hidden="">"#),
        "fall shown before the fall"
    );
    let dom = load(&exe, &page, &format!("t={}", fall.t));
    assert!(
        !dom.contains(r#"<tr id="r-fall" hidden="">"#),
        "fall row hidden at the fall"
    );
    let cell = format!("{}</td>", fall.reason);
    assert!(dom.contains(&cell), "no '{}' in the panel", fall.reason);
}

#[test]
fn hip_width_moves_the_feet_in_the_front_view() {
    let Some(exe) = browser() else { return };
    let mut measured = Vec::new();
    for (name, hw) in [("hip-default", 0.3), ("hip-wide", 0.5)] {
        let (page, scene, m) = scenario_page(name, Scenario::Stand, 0.2, hw);
        let s = screenshot(&exe, &page, "t=0&view=front&ui=0&overlays=0");
        let px_per_m = HEIGHT as f64 / scene.view_height;
        // The feet: the lowest 0.1 m of the walker's pixels, red (left) and blue (right).
        let low = (0..s.h)
            .rev()
            .find(|&y| (0..s.w).any(|x| is_walker(s.rgb(x, y))))
            .unwrap();
        let band = (0.1 * px_per_m) as usize;
        let foot = |in_hue: &dyn Fn(f64) -> bool| {
            centroid(&s, |_, y, c| {
                y + band >= low && y <= low && hue(c).is_some_and(in_hue)
            })
            .map(|c| c.0)
        };
        let left = foot(&|h| !(15.0..345.0).contains(&h));
        let right = foot(&|h| (190.0..=220.0).contains(&h));
        let (Some(l), Some(r)) = (left, right) else {
            panic!("{name}: feet not found (left {left:?}, right {right:?})");
        };
        // The geometry's prediction: the feet's world y apart, at the view's scale (the
        // front view puts the walker's left, +y, on the right of the screen).
        let ly = m
            .pose(
                0,
                strider_biped::Biped::foot_body(strider_biped::Side::Left),
            )
            .position[1];
        let ry = m
            .pose(
                0,
                strider_biped::Biped::foot_body(strider_biped::Side::Right),
            )
            .position[1];
        let predicted = (ly - ry) * px_per_m;
        let got = l - r;
        eprintln!("{name}: hip_width {hw} m, feet {got:.1} px apart, geometry {predicted:.1} px");
        assert!(
            (got - predicted).abs() < 4.0,
            "{name}: {got:.1} px vs {predicted:.1} px"
        );
        measured.push((got, predicted));
    }
    let (d_got, d_pred) = (measured[1].0 - measured[0].0, measured[1].1 - measured[0].1);
    assert!(d_pred > 50.0, "{d_pred}");
    assert!(
        (d_got - d_pred).abs() < 4.0,
        "wider by {d_got:.1} px vs {d_pred:.1} px"
    );
}
