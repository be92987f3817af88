//! Where a `walk.gif` spends its time, and the old encoder against the new, side by side in
//! one run: a 3D biped walk of the demo's kind (10 steps, the demo's GIF settings: the last
//! 8 s at 10 frames per second, 720 x 360).
//!
//! - frames: building the panels' polygons and lines from the scene and record;
//! - draw: plotters drawing every frame into an RGB buffer (one thread);
//! - old encoder: what plotters' `BitMapBackend::gif` did per frame: NeuQuant learnt on the
//!   frame (`gif::Frame::from_rgb_speed(.., 10)`), then LZW and the write, one thread;
//! - new encoder: `strider_plot::animation_gif` (one palette learnt once, a colour cache,
//!   draw + map + LZW in parallel), with one thread and with all of them.
//!
//! Times are the process' CPU seconds (`/proc/self/stat`, Linux; wall-clock seconds
//! elsewhere), so a loaded machine does not inflate them; the parallel run also prints its
//! wall-clock time.
//!
//! `cargo run --release -p strider-view --example gif_cost`

use std::ops::ControlFlow;
use std::time::Instant;

use strider_view::gif::gif_frames;
use strider_view::{BipedRecorder, GifOptions};
use strider_walk::{run_walk, WalkMode, WalkSpec};

/// CPU seconds used by this process so far (user + system), or wall-clock seconds since the
/// first call where `/proc/self/stat` is unavailable.
fn cpu_seconds() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    let start = *START.get_or_init(Instant::now);
    let ticks = std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // Fields after the command's closing parenthesis; utime and stime are the 14th and
            // 15th of the whole line, in clock ticks (100 per second on Linux).
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some(f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?)
        });
    ticks.map_or_else(|| start.elapsed().as_secs_f64(), |t| t / 100.0)
}

/// The time `f` takes (see [`cpu_seconds`]) and its result.
fn timed<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t0 = cpu_seconds();
    let r = f();
    (cpu_seconds() - t0, r)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut spec = WalkSpec::new(WalkMode::ThreeD);
    spec.run.steps = 10;
    let mut rec = BipedRecorder::for_config(&spec.model)?;
    let report = run_walk(&spec, |s| {
        rec.sample(s);
        ControlFlow::Continue(())
    })?;
    let (scene, motion) = rec.finish_walk(&spec, &report)?;
    let opts = GifOptions::default();
    let out = std::env::temp_dir().join("strider-gif-cost");
    std::fs::create_dir_all(&out)?;

    let (t_frames, built) = timed(|| gif_frames(&scene, &motion, &opts));
    let (panels, frames) = built?;
    let n = frames.len();
    let per = |t: f64| 1e3 * t / n as f64;
    println!(
        "{n} frames of {} x {} from a {:.1} s walk; CPU seconds (ms a frame)",
        opts.size.0, opts.size.1, report.result.duration
    );
    println!("frames (polygons, lines)     {t_frames:7.3} s");
    let (t_draw, rgb) = timed(|| {
        frames
            .iter()
            .map(|f| strider_plot::render_frame(&panels, f, opts.size))
            .collect::<Result<Vec<_>, _>>()
    });
    let rgb = rgb?;
    println!(
        "draw (plotters)              {t_draw:7.3} s  ({:5.1})",
        per(t_draw)
    );
    let colours: Vec<usize> = rgb
        .iter()
        .map(|px| {
            let set: std::collections::HashSet<&[u8]> = px.chunks_exact(3).collect();
            set.len()
        })
        .collect();
    println!(
        "distinct colours a frame     {} .. {}",
        colours.iter().min().unwrap_or(&0),
        colours.iter().max().unwrap_or(&0)
    );

    // The old encoder, as plotters' bitmap_gif ran it: NeuQuant learnt on every frame.
    let (w, h) = (opts.size.0 as u16, opts.size.1 as u16);
    let (t_quant, quantised) = timed(|| {
        rgb.iter()
            .map(|px| gif::Frame::from_rgb_speed(w, h, px, 10))
            .collect::<Vec<_>>()
    });
    let old_path = out.join("old.gif");
    let (t_lzw, written) = timed(|| -> Result<(), Box<dyn std::error::Error>> {
        let mut enc = gif::Encoder::new(std::fs::File::create(&old_path)?, w, h, &[])?;
        enc.set_repeat(gif::Repeat::Infinite)?;
        for mut f in quantised {
            f.delay = 10;
            enc.write_frame(&f)?;
        }
        Ok(())
    });
    written?;
    let old_total = t_draw + t_quant + t_lzw;
    println!(
        "old: NeuQuant every frame    {t_quant:7.3} s  ({:5.1})",
        per(t_quant)
    );
    println!(
        "old: LZW + write             {t_lzw:7.3} s  ({:5.1})",
        per(t_lzw)
    );
    println!(
        "old total (draw + encode)    {old_total:7.3} s  ({:5.1})  {} bytes",
        per(old_total),
        std::fs::metadata(&old_path)?.len()
    );

    let delay_ms = (opts.frame_dt * 1000.0).round() as u32;
    let new_path = out.join("new.gif");
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let (t_new, written) = timed(|| {
        one.install(|| {
            strider_plot::animation_gif(&new_path, &panels, &frames, delay_ms, opts.size)
        })
    });
    written?;
    println!(
        "new total (draw + encode)    {t_new:7.3} s  ({:5.1})  {} bytes: {:.1}x less CPU",
        per(t_new),
        std::fs::metadata(&new_path)?.len(),
        old_total / t_new
    );
    let wall = Instant::now();
    strider_plot::animation_gif(&new_path, &panels, &frames, delay_ms, opts.size)?;
    println!(
        "new on {} threads: {:.3} s wall clock",
        rayon::current_num_threads(),
        wall.elapsed().as_secs_f64()
    );
    println!("wrote {} and {}", old_path.display(), new_path.display());
    Ok(())
}
