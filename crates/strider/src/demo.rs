//! `strider demo`: the main job on built-in defaults.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use strider_simple::{
    describe_fall, find_cycle, walk, CycleOptions, SimpleWalker, SpeedSpec, StepRecord, WalkEnd,
    WalkOptions,
};

use crate::output::write_json;
use crate::simple::{cycle_json, print_cycle, WalkFiles};

/// `strider demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Steps to walk.
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
}

/// Finds a 3D limit cycle on the defaults, walks from it and writes everything to `out`.
pub fn run(a: &DemoArgs) -> anyhow::Result<()> {
    let w = SimpleWalker::default();
    let u = [-0.3, 0.05];
    let spec = SpeedSpec::HipRate(1.2);
    let c = find_cycle(&w, u, spec, &CycleOptions::default())?;
    println!("Strider demo: the very simple 3D walker (l = 1 m, g = 9.81 m/s^2, m = 1 kg)");
    print_cycle(&c);
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    write_json(&a.out.join("cycle.json"), &cycle_json(&c))?;
    write_json(
        &a.out.join("config.json"),
        &serde_json::json!({"command": "demo", "walker": w, "u": u, "spec": spec, "steps": a.steps}),
    )?;
    let mut files = WalkFiles::create(&a.out)?;
    let mut samples = Vec::new();
    let mut records: Vec<StepRecord> = Vec::new();
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| samples.push((t, hip, *x));
    let s = walk(
        &w,
        &c.x_star,
        a.steps,
        &WalkOptions {
            midstance: true,
            ..Default::default()
        },
        |_, _| u,
        |r| records.push(*r),
        Some((0.01, &mut obs)),
    );
    for r in &records {
        files.step(r)?;
    }
    let mut view = strider_view::SimpleRecorder::new(&w);
    for (t, hip, x) in &samples {
        files.sample(*t, *hip, x)?;
        view.sample(*t, *hip, x);
    }
    files.finish()?;
    records.iter().for_each(|r| view.walk_step(r));
    let fell = match &s.end {
        WalkEnd::Fell { time, fall, .. } => Some((*time, describe_fall(&fall.cause))),
        WalkEnd::Completed => None,
    };
    strider_view::write_simple_walk(&a.out, view, fell, "open loop (u = u*)", false)?;
    println!(
        "open-loop walk from x*: {} of {} steps, {:.3} s",
        s.steps_taken, a.steps, s.time
    );
    if let WalkEnd::Fell { step, time, fall } = &s.end {
        println!(
            "  fell in step {step} at t = {time:.3} s: {}",
            describe_fall(&fall.cause)
        );
    }
    println!(
        "wrote {}/{{viewer.html, cycle.json, config.json, steps.csv, trajectory.csv}}",
        a.out.display()
    );
    cycle_phase_planes(a, &w, &c)?;
    controlled(a, &w, &c)?;
    crate::biped_walk::demo_walks(&a.out)
}

/// The limit cycle in its two phase planes, one step from impact to impact.
fn cycle_phase_planes(
    a: &DemoArgs,
    w: &SimpleWalker,
    c: &strider_simple::LimitCycle,
) -> anyhow::Result<()> {
    use strider_plot::{Chart, Series, Style};
    let mut pts = Vec::new();
    let mut obs = |_t: f64, x: &[f64; 4]| pts.push(*x);
    strider_hybrid::stride_observed(
        w,
        &c.x_star,
        &c.u_star,
        &Default::default(),
        Some((c.step_time / 400.0, &mut obs)),
    )
    .map_err(|f| anyhow::anyhow!("the cycle's own stride fell: {:?}", f.cause))?;
    let panel = |title: &str, xl: &str, yl: &str, i: usize, j: usize| {
        let line: Vec<(f64, f64)> = pts.iter().map(|x| (x[i], x[j])).collect();
        let ends = vec![
            (c.x_star[i], c.x_star[j]),
            (pts[pts.len() - 1][i], pts[pts.len() - 1][j]),
        ];
        (
            Chart::new(title, xl, yl),
            vec![
                Series::new("stance phase", line, Style::Line),
                Series::new("after / before impact", ends, Style::Markers),
            ],
        )
    };
    let panels = [
        panel("sagittal", "phi_hip (rad)", "phi_hip_dot (rad/s)", 0, 1),
        panel("lateral", "phi_splay (rad)", "phi_splay_dot (rad/s)", 2, 3),
    ];
    strider_plot::grid_of_charts(
        &a.out.join("cycle_phase_planes"),
        "limit cycle in the phase planes (one step; the impact jumps back to x*)",
        &panels,
        2,
    )?;
    println!("wrote {}/cycle_phase_planes.{{png,svg}}", a.out.display());
    Ok(())
}

/// The controlled part: the same cycle under the controllers, a push, and the figures.
fn controlled(
    a: &DemoArgs,
    w: &SimpleWalker,
    c: &strider_simple::LimitCycle,
) -> anyhow::Result<()> {
    use strider_control::{Controller, Disturbances, Push};
    let ctrls = crate::control::all_controllers(w, w, c)?;
    let push = Disturbances {
        push: Some(Push {
            step: 3,
            phase: 0.3,
            dv: 0.04,
        }),
        ..Default::default()
    };
    let steps = a.steps.max(10);
    let traces: Vec<crate::control::Trace> = ctrls
        .iter()
        .map(|(ct, _)| crate::control::trace(w, c, ct, &c.x_star, steps, &push))
        .collect();
    println!("controlled walks from x* with a sideways push of 0.04 m/s in step 3 at phase 0.3:");
    for t in &traces {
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
    crate::control::trace_figures(&a.out, &traces, "push 0.04 m/s in step 3")?;
    let lin_ctrl = ctrls
        .iter()
        .map(|(ct, _)| ct)
        .find(|ct| ct.name() == "symmetry-linear")
        .ok_or_else(|| anyhow::anyhow!("no symmetry-linear controller"))?;
    pushed_walk(&a.out.join("pushed"), w, c, lin_ctrl, &push, steps.min(12))?;
    let designs: Vec<_> = ctrls.iter().filter_map(|(_, d)| d.clone()).collect();
    let hd: Vec<f64> = (0..15).map(|i| 0.8 + 0.08 * i as f64).collect();
    let eig = crate::control::eigen_vs_speed(w, c.u_star, &hd, &designs);
    crate::control::eigen_figure(&a.out.join("eigen_vs_speed"), &eig)?;
    // A coarse stability region and survival curves (the full ones: `strider simple compare`).
    let lin = &ctrls[4].0;
    let spec = strider_control::sweep::RegionSpec {
        grid: 31,
        dh: (-0.3, 0.3),
        ds: (-0.3, 0.3),
        steps: 30,
    };
    let _ = std::fs::remove_file(a.out.join(format!("region_{}.csv", lin.name())));
    let r = crate::control::region_map(w, c, lin, &spec, &a.out)?;
    let mut surv = Vec::new();
    for (ct, _) in &ctrls {
        let cells = strider_control::sweep::noise_robustness(
            w,
            c,
            ct,
            &[0.01],
            20,
            60,
            1,
            false,
            None,
            &strider_control::sweep::no_progress,
        )?;
        let st: Vec<usize> = cells.iter().flatten().map(|c| c.steps_taken).collect();
        surv.push(strider_plot::Series::new(
            ct.name(),
            (0..=60)
                .map(|k| {
                    (
                        k as f64,
                        st.iter().filter(|&&s| s >= k).count() as f64 / 20.0,
                    )
                })
                .collect(),
            strider_plot::Style::Line,
        ));
    }
    let ch = strider_plot::Chart::new(
        "survival at noise sigma = 0.01 (20 seeded runs)",
        "step",
        "fraction still walking",
    );
    strider_plot::line_chart(&a.out.join("survival"), &ch, &surv)?;
    write_json(
        &a.out.join("controlled.json"),
        &serde_json::json!({
            "push": push,
            "walks": traces.iter().map(|t| serde_json::json!({"controller": t.name, "outcome": t.outcome, "midstance_splay_rate": t.mids})).collect::<Vec<_>>(),
            "designs": designs.iter().map(crate::control::design_json).collect::<Vec<_>>(),
            "region_settled_fraction": r.fraction,
        }),
    )?;
    println!(
        "wrote {}/{{controlled.json, hip_path, convergence, eigen_vs_speed, region_{}, survival}}.{{png,svg}}",
        a.out.display(),
        lin.name()
    );
    Ok(())
}

/// The pushed walk under the linear symmetry controller, as a viewer page and `walk.gif`.
fn pushed_walk(
    dir: &std::path::Path,
    w: &SimpleWalker,
    c: &strider_simple::LimitCycle,
    ctrl: &strider_control::AnyController,
    dist: &strider_control::Disturbances,
    steps: usize,
) -> anyhow::Result<()> {
    use strider_control::Controller;
    let view = std::cell::RefCell::new(strider_view::SimpleRecorder::new(w));
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| view.borrow_mut().sample(t, hip, x);
    let opts = strider_control::SimOptions {
        nominal_step_time: c.step_time,
        ..Default::default()
    };
    let mut ctrl = ctrl.clone();
    let out = strider_control::simulate(
        w,
        &c.x_star,
        steps,
        &mut ctrl,
        dist,
        &opts,
        &mut |s| view.borrow_mut().control_step(s),
        Some((0.01, &mut obs)),
    );
    let fell = out.fell.map(|f| (f.time, f.description));
    let label = format!("{} controller, push 0.04 m/s in step 3", ctrl.name());
    let written = strider_view::write_simple_walk(dir, view.into_inner(), fell, &label, true)?;
    println!(
        "wrote {} and {}",
        written.page.display(),
        written
            .gif
            .map_or(String::new(), |g| g.display().to_string())
    );
    Ok(())
}
