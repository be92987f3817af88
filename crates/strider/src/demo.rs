//! `strider demo`: the main job on built-in defaults: the simple walker's study
//! ([`strider_control::study::demo_study`]) and the biped's walks
//! ([`strider_walk::demo_walks`]), rendered to `out/demo/`.

use std::path::PathBuf;

use clap::Args;
use strider_control::study::{demo_study, DemoSpec, DemoStudy};
use strider_simple::WalkEnd;

use crate::files::WalkFiles;
use crate::output::{create_dir, sorted, write_json};
use crate::simple::print_cycle;

/// `strider demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Steps to walk.
    #[arg(long, default_value_t = DemoSpec::default().steps)]
    pub steps: usize,
}

/// Finds a 3D limit cycle on the defaults, walks from it open loop and under every
/// controller, and walks the biped; writes everything to `out`.
pub fn run(a: &DemoArgs) -> anyhow::Result<()> {
    let spec = DemoSpec {
        steps: a.steps,
        ..Default::default()
    };
    // Sizes are refused before the folder is made.
    spec.validate()?;
    create_dir(&a.out)?;
    let linear = "symmetry-linear";
    let region_csv = a.out.join(format!("region_{linear}.csv"));
    // The demo's coarse map starts afresh (`strider simple region` resumes).
    let _ = std::fs::remove_file(&region_csv);
    let pb = crate::output::bar(
        spec.region.grid * spec.region.grid,
        &format!("region {linear}"),
    );
    let d = demo_study(&spec, Some(&region_csv), &crate::output::follow(&pb))?;
    pb.finish_and_clear();
    open_loop(a, &d)?;
    crate::figures::phase_planes(&a.out, &d.cycle, &d.stride)?;
    println!("wrote {}/cycle_phase_planes.{{png,svg}}", a.out.display());
    controlled(a, &d)?;
    crate::walk::demo_walks(&a.out)
}

/// The cycle and the open-loop walk from it: printed, and its files.
fn open_loop(a: &DemoArgs, d: &DemoStudy) -> anyhow::Result<()> {
    let (w, c) = (&d.spec.walker, &d.cycle);
    println!(
        "Strider demo: the very simple 3D walker (l = {} m, g = {} m/s^2, m = {} kg)",
        w.leg_length, w.gravity, w.mass
    );
    print_cycle(c);
    write_json(&a.out.join("cycle.json"), &sorted(c)?)?;
    write_json(
        &a.out.join("config.json"),
        &serde_json::json!({"command": "demo", "walker": w, "u": d.spec.u,
            "spec": strider_simple::SpeedSpec::HipRate(d.spec.hip_rate), "steps": a.steps}),
    )?;
    let mut files = WalkFiles::create(&a.out)?;
    for r in &d.open_loop.records {
        files.step(r)?;
    }
    for (t, hip, x) in &d.open_loop.samples {
        files.sample(*t, *hip, x)?;
    }
    files.finish()?;
    strider_view::write_open_loop_walk(&a.out, w, &d.open_loop)?;
    let s = &d.open_loop.summary;
    println!(
        "open-loop walk from x*: {} of {} steps, {:.3} s",
        s.steps_taken, a.steps, s.time
    );
    if let WalkEnd::Fell { step, time, fall } = &s.end {
        println!(
            "  fell in step {step} at t = {time:.3} s: {}",
            strider_simple::describe_fall(&fall.cause)
        );
    }
    println!(
        "wrote {}/{{viewer.html, cycle.json, config.json, steps.csv, trajectory.csv}}",
        a.out.display()
    );
    Ok(())
}

/// The controlled part: the pushed walks, the animated one's viewer page and GIF, the
/// analyses and their figures.
fn controlled(a: &DemoArgs, d: &DemoStudy) -> anyhow::Result<()> {
    let p = d.spec.push;
    let push = format!("push {} m/s in step {}", p.dv, p.step);
    println!(
        "controlled walks from x* with a sideways push of {} m/s in step {} at phase {}:",
        p.dv, p.step, p.phase
    );
    for t in &d.traces {
        let last = t.mids.iter().rev().find(|m| m.is_finite()).copied();
        match &t.outcome.fell {
            Some(f) => println!("  {:>16}: fell in step {} ({})", t.name, f.step, f.reason),
            None => println!(
                "  {:>16}: walked {} steps, last mid-stance phi_splay_dot = {:.2e} rad/s",
                t.name,
                t.outcome.steps_taken,
                last.unwrap_or(f64::NAN)
            ),
        }
    }
    crate::figures::trace_figures(&a.out, &d.traces, &push)?;
    let label = format!("{} controller, {push}", d.animated);
    let pushed = a.out.join("pushed");
    strider_view::write_recorded_walk(&pushed, &d.spec.walker, &d.animation, &label, true)?;
    println!("wrote {0}/{{viewer.html, walk.gif}}", pushed.display());
    crate::figures::eigen_figure(&a.out.join("eigen_vs_speed"), &d.eigen)?;
    crate::simple::write_region(&a.out, &d.region, None)?;
    let s = &d.spec;
    let curves: Vec<(String, &strider_control::study::NoiseLevel)> =
        d.survival.iter().map(|(n, l)| (n.clone(), l)).collect();
    crate::figures::survival_figure(
        &a.out.join("survival"),
        format!(
            "survival at noise sigma = {} ({} seeded runs)",
            s.survival_sigma, s.survival_runs
        ),
        &curves,
        s.survival_steps,
    )?;
    write_json(
        &a.out.join("controlled.json"),
        &serde_json::json!({
            "push": d.push,
            "walks": d.traces.iter().map(|t| serde_json::json!({"controller": t.name, "outcome": t.outcome, "midstance_splay_rate": t.mids})).collect::<Vec<_>>(),
            "designs": d.designs,
            "region_settled_fraction": d.region.fraction,
        }),
    )?;
    println!(
        "wrote {}/{{controlled.json, hip_path, convergence, eigen_vs_speed, region_{}, survival}}.{{png,svg}}",
        a.out.display(),
        d.region.controller
    );
    Ok(())
}
