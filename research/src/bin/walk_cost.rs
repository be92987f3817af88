//! What a walk's integration costs, and what changes it (issue 14, walking at 100x real
//! time): the two walks of the issue (`biped walk --mode 3d --steps N`, aligner 100/13, and
//! `--controller lqr --aligner 0,0`) through [`run_walk`], one thread, each variant of the
//! simulation options interleaved over `--repeats` rounds so the machine's load affects
//! them alike:
//!
//!     cargo run --release -p strider-research --bin walk_cost -- [--steps 40] [--repeats 3]
//!
//! Variants at rtol 1e-8, atol 1e-10: RODAS4; Radau5; Radau5 with the velocities' absolute
//! tolerance 10x and 100x the positions' (`SimulationOptions::velocity_atol_scale`).
//! Per run: wall time (best and median), the real-time factor, accepted steps and
//! segments per simulated second, µs per step, RHS and Jacobians per step, and the
//! largest per-step metric difference (step time, length, speed, clearance, mean power,
//! penetration) from a Radau5 rtol 1e-11 reference, in units of that metric's spread over
//! the walk.
use std::ops::ControlFlow;
use std::time::Instant;

use strider_biped::{MethodChoice, SimulationOptions};
use strider_research::issue14_walk as walk;
use strider_walk::{run_walk, StepMetrics, WalkReport};

fn options(method: MethodChoice, rtol: f64, velocity_atol_scale: f64) -> SimulationOptions {
    SimulationOptions {
        method,
        velocity_atol_scale,
        ..SimulationOptions::default().with_rtol(rtol)
    }
}

fn metrics(m: &StepMetrics) -> [f64; 6] {
    [
        m.step_time,
        m.step_length,
        m.speed,
        m.clearance,
        m.mean_power,
        m.penetration,
    ]
}

/// Largest per-step difference over the six metrics, in units of each metric's spread.
fn metric_diff(a: &WalkReport, b: &WalkReport) -> f64 {
    let (a, b) = (&a.result.steps, &b.result.steps);
    let n = a.len().min(b.len());
    let mut worst = 0.0f64;
    for k in 0..6 {
        let col: Vec<f64> = b[..n].iter().map(|m| metrics(m)[k]).collect();
        let spread = col.iter().cloned().fold(f64::MIN, f64::max)
            - col.iter().cloned().fold(f64::MAX, f64::min);
        let spread = if spread > 0.0 { spread } else { 1.0 };
        for i in 0..n {
            worst = worst.max((metrics(&a[i])[k] - col[i]).abs() / spread);
        }
    }
    worst
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str, default: usize| -> anyhow::Result<usize> {
        match args.iter().position(|a| a == name) {
            Some(i) => Ok(args
                .get(i + 1)
                .ok_or_else(|| anyhow::anyhow!("{name} needs a value"))?
                .parse()?),
            None => Ok(default),
        }
    };
    let steps = arg("--steps", 40)?;
    let repeats = arg("--repeats", 3)?;
    anyhow::ensure!(
        (1..=1000).contains(&steps) && (1..=50).contains(&repeats),
        "--steps in 1..=1000, --repeats in 1..=50"
    );
    let rtol = 1e-8;
    let variants: [(&str, SimulationOptions); 4] = [
        ("rodas4", options(MethodChoice::Rodas4, rtol, 1.0)),
        ("radau5", options(MethodChoice::Radau5, rtol, 1.0)),
        (
            "radau5 atol_v x10",
            options(MethodChoice::Radau5, rtol, 10.0),
        ),
        (
            "radau5 atol_v x100",
            options(MethodChoice::Radau5, rtol, 100.0),
        ),
    ];
    for name in ["walk-3d", "walk-lqr-off"] {
        let reference = run_walk(
            &walk(name, steps, options(MethodChoice::Radau5, 1e-11, 1.0))?,
            |_| ControlFlow::Continue(()),
        )?;
        let mut walls = vec![Vec::new(); variants.len()];
        let mut reports = Vec::new();
        for _ in 0..repeats {
            reports.clear();
            for (i, (_, sim)) in variants.iter().enumerate() {
                let spec = walk(name, steps, *sim)?;
                let t0 = Instant::now();
                let r = run_walk(&spec, |_| ControlFlow::Continue(()))?;
                walls[i].push(t0.elapsed().as_secs_f64());
                reports.push(r);
            }
        }
        println!(
            "{name}, {steps} steps, rtol {rtol:e} (reference: Radau5 rtol 1e-11, {} steps taken, {:.2} s simulated)",
            reference.result.steps_taken, reference.result.duration
        );
        println!(
            "  {:<19} {:>7} {:>7} {:>6} {:>9} {:>9} {:>7} {:>6} {:>6} {:>9} {:>5}",
            "variant",
            "best s",
            "med s",
            "RTF",
            "steps/s",
            "segm./s",
            "us/step",
            "rhs/st",
            "jac/st",
            "metric",
            "walked"
        );
        for (i, (label, _)) in variants.iter().enumerate() {
            let r = &reports[i];
            let mut w = walls[i].clone();
            w.sort_by(f64::total_cmp);
            let (best, med) = (w[0], w[w.len() / 2]);
            let st = r.result.stats;
            let sim_t = r.result.duration;
            println!(
                "  {:<19} {:>7.3} {:>7.3} {:>6.1} {:>9.0} {:>9.1} {:>7.1} {:>6.2} {:>6.3} {:>9.1e} {:>5}",
                label,
                best,
                med,
                sim_t / best,
                st.steps as f64 / sim_t,
                st.segments as f64 / sim_t,
                best / st.steps as f64 * 1e6,
                st.rhs_evaluations as f64 / st.steps as f64,
                st.jacobians as f64 / st.steps as f64,
                metric_diff(r, &reference),
                r.result.steps_taken
            );
        }
    }
    Ok(())
}
