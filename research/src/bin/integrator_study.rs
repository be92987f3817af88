//! Work-precision and observed-order study of the biped's stiff integration (issue 14):
//!
//!     cargo run --release -p strider-research --bin integrator_study -- OUT_DIR [--quick]
//!
//! For each case (`stand`, `stand-rocking`, `slide`, `stand-held` (every joint held,
//! rocking: Drake's `stand`), `passive-fall`, `drop`, a 2D and a 3D walk), each method
//! (RODAS4, ROS34PW2, Radau5) and Jacobian (analytic; finite differences for the
//! scenarios) and rtol 1e-4 … 1e-10 (atol = rtol / 100): the state error at the end against
//! a Radau5 reference at rtol 1e-12 (cross-checked against rtol 1e-11), wall time, steps,
//! RHS evaluations and Jacobians. Then the observed order:
//! fixed-step runs over a smooth stretch of each scenario, error against the reference
//! at h = T/8 … T/1024. Writes `OUT/wp.json`, `OUT/order.json` and the figures
//! `OUT/wp_<case>.png|svg`, `OUT/order.png|svg`; prints the tables.
//!
//! Cases with events: `drop` (touchdowns), `passive-fall` (lift-offs as it folds) and the
//! walks (every controller transition and contact change restarts the integration);
//! without: `stand`, `stand-rocking`, `slide`, `stand-held`.
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use strider_biped::scenarios::Scenario;
use strider_biped::sim::{JacobianKind, SimEnd, Simulation, SimulationOptions};
use strider_biped::{Biped, BipedConfig, MethodChoice, NQ};
use strider_plot::{grid_of_charts, Chart, Series, Style};
use strider_stiff::Method;
use strider_walk::{walk_with, Placement, PlacementHook, RunOptions, WalkParams};

/// Analytic Jacobian cost in right-hand sides (`examples/integrator_cost.rs` in
/// strider-biped: 14 µs against a 1.8 µs right-hand side at a loaded stand, about 8).
const JACOBIAN_RHS: f64 = 8.0;
/// Runs slower than this are abandoned (and reported as such).
const WALL_LIMIT: f64 = 40.0;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Case {
    Stand,
    StandRocking,
    Slide,
    /// Standing with every joint held, the torso pitched to 0.5 rad/s: rocking on the soles
    /// with friction near stick (Drake's counterpart of `stand` and `stand-rocking`: no
    /// ankle balance, no aligner, which a Drake diagram would need a Python system for).
    StandHeld,
    PassiveFall,
    Drop,
    Walk2d,
    Walk3d,
}

impl Case {
    const ALL: [Case; 8] = [
        Case::Stand,
        Case::StandRocking,
        Case::Slide,
        Case::StandHeld,
        Case::PassiveFall,
        Case::Drop,
        Case::Walk2d,
        Case::Walk3d,
    ];
    fn name(self) -> &'static str {
        match self {
            Case::Stand => "stand",
            Case::StandRocking => "stand-rocking",
            Case::Slide => "slide",
            Case::StandHeld => "stand-held",
            Case::PassiveFall => "passive-fall",
            Case::Drop => "drop",
            Case::Walk2d => "walk-2d",
            Case::Walk3d => "walk-3d",
        }
    }
    fn is_walk(self) -> bool {
        matches!(self, Case::Walk2d | Case::Walk3d)
    }
    /// Simulated duration of a scenario run (s); walks run 6 steps.
    fn duration(self) -> f64 {
        match self {
            Case::Stand => 2.0,
            Case::StandRocking => 1.0,
            Case::Slide => 0.3,
            Case::StandHeld => 0.5,
            Case::PassiveFall => 1.1,
            Case::Drop => 0.6,
            _ => f64::NAN,
        }
    }
}

/// The scenario's simulation at `t = 0`.
fn scenario_sim(case: Case, biped: Biped, settings: &SimulationOptions) -> Simulation {
    let (sc, kick) = match case {
        Case::Stand => (Scenario::Stand, None),
        // Rocking in pitch on the curved soles, friction near stick (the docs' kicked stand).
        Case::StandRocking => (Scenario::Stand, Some((NQ + 4, 0.5))),
        // Every joint held, standing at rest penetration, sliding forward at 0.5 m/s.
        Case::Slide => (Scenario::Drop, Some((NQ, 0.5))),
        Case::StandHeld => (Scenario::Drop, Some((NQ + 4, 0.5))),
        Case::PassiveFall => (Scenario::PassiveFall, None),
        Case::Drop => (Scenario::Drop, None),
        _ => unreachable!("walks are not scenarios"),
    };
    let (mut q, v, mode) = biped.scenario(sc);
    if matches!(case, Case::Slide | Case::StandHeld) {
        // Lower the held, upright biped onto the floor at its rest penetration.
        let d = biped
            .config
            .floor
            .static_penetration(biped.config.total_mass() * biped.config.gravity / 2.0);
        q = biped.standing_q(d).as_slice().to_vec();
    }
    let mut sim = Simulation::new(biped, &q, &v, mode, settings).expect("scenario state");
    if let Some((k, x)) = kick {
        sim.y[k] = x;
    }
    sim
}

#[derive(Clone, Debug, serde::Serialize)]
struct Run {
    case: &'static str,
    method: &'static str,
    jacobian: &'static str,
    rtol: f64,
    /// Max-norm of the end-state error (m, rad, m/s, rad/s) against the reference.
    error: f64,
    wall: f64,
    sim_time: f64,
    steps: usize,
    rejected: usize,
    rhs: usize,
    jacobians: usize,
    segments: usize,
    rhs_equivalents: f64,
    completed: bool,
}

struct Outcome {
    y: Vec<f64>,
    sim_time: f64,
    stats: strider_biped::sim::SimStats,
    completed: bool,
}

fn biped() -> Biped {
    Biped::new(BipedConfig::default()).expect("default model")
}

/// `method` at `rtol` (atol = rtol / 100), samples every 0.05 s.
fn settings_at(rtol: f64, method: Method) -> SimulationOptions {
    SimulationOptions {
        method: MethodChoice::from(method),
        ..SimulationOptions::default()
            .with_rtol(rtol)
            .with_sample_dt(0.05)
    }
}

/// One run; `fixed`: fixed-step mode with that step over `duration`.
fn simulate(
    case: Case,
    method: Method,
    jac: JacobianKind,
    rtol: f64,
    fixed: Option<(f64, f64)>,
) -> Outcome {
    let biped = biped();
    let mut settings = settings_at(rtol, method);
    settings.jacobian = jac;
    let t0 = Instant::now();
    if case.is_walk() {
        let (params, steps) = match case {
            Case::Walk2d => (WalkParams::two_d(), 6),
            _ => (WalkParams::three_d(), 6),
        };
        let options = RunOptions {
            steps,
            simulation: settings,
            ..Default::default()
        };
        let rule = PlacementHook::Rule(Placement::Fixed);
        let res = walk_with(&biped, &params, &options, None, rule, |_| {
            if t0.elapsed().as_secs_f64() > WALL_LIMIT {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .expect("walk runs");
        let completed = res.steps_taken == steps && res.fell.is_none();
        let mut y = res.final_state.clone();
        y.push(res.duration);
        return Outcome {
            y,
            sim_time: res.duration,
            stats: res.stats,
            completed,
        };
    }
    let duration = match fixed {
        Some((h, t)) => {
            settings.fixed_step = Some(h);
            t
        }
        None => case.duration(),
    };
    let mut sim = scenario_sim(case, biped, &settings);
    let out = sim
        .advance(duration, |_| {
            if t0.elapsed().as_secs_f64() > WALL_LIMIT {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .expect("valid end time");
    Outcome {
        y: sim.y.as_slice().to_vec(),
        sim_time: sim.t,
        stats: sim.stats,
        completed: out == SimEnd::Reached,
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn jac_name(j: JacobianKind) -> &'static str {
    match j {
        JacobianKind::Analytic => "analytic",
        JacobianKind::FiniteDifference => "fd",
    }
}

/// Wall time of a run, repeated until 0.2 s have passed (short runs are noisy).
fn timed(case: Case, method: Method, jac: JacobianKind, rtol: f64) -> (Outcome, f64) {
    let t0 = Instant::now();
    let mut n = 0;
    loop {
        let out = simulate(case, method, jac, rtol, None);
        n += 1;
        let el = t0.elapsed().as_secs_f64();
        if el > 0.2 || !out.completed {
            return (out, el / n as f64);
        }
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("serve") {
        return serve(&args[1]);
    }
    if args.first().map(String::as_str) == Some("probe") {
        // probe CASE METHOD RTOL [fd] [state]: one run, its counters (for profiling), and
        // with `state` its end state as JSON.
        let case = *Case::ALL
            .iter()
            .find(|c| c.name() == args[1])
            .ok_or_else(|| anyhow::anyhow!("unknown case {}", args[1]))?;
        let method = *Method::ALL
            .iter()
            .find(|m| m.name() == args[2])
            .ok_or_else(|| anyhow::anyhow!("unknown method {}", args[2]))?;
        let rtol: f64 = args[3].parse()?;
        let jac = if args.get(4).is_some_and(|a| a == "fd") {
            JacobianKind::FiniteDifference
        } else {
            JacobianKind::Analytic
        };
        let t0 = Instant::now();
        let o = simulate(case, method, jac, rtol, None);
        println!(
            "{} {} rtol {rtol:e}: {:.6} s wall for {:.3} s simulated, {:?}, completed {}",
            case.name(),
            method.name(),
            t0.elapsed().as_secs_f64(),
            o.sim_time,
            o.stats,
            o.completed
        );
        if args.iter().any(|a| a == "state") {
            println!("STATE {}", serde_json::to_string(&o.y)?);
        }
        return Ok(());
    }
    let out = PathBuf::from(args.first().map(String::as_str).unwrap_or("out/integrator"));
    let quick = args.iter().any(|a| a == "--quick");
    std::fs::create_dir_all(&out)?;
    if args.iter().any(|a| a == "--order-only") {
        let orders = order_study(&out, quick)?;
        std::fs::write(
            out.join("order.json"),
            serde_json::to_string_pretty(&orders)?,
        )?;
        return Ok(());
    }
    let rtols: Vec<f64> = if quick {
        vec![1e-5, 1e-7, 1e-9]
    } else {
        (4..=10).map(|k| 10f64.powi(-k)).collect()
    };
    let cases: Vec<Case> = if quick {
        vec![Case::StandRocking, Case::Walk3d]
    } else {
        Case::ALL.to_vec()
    };
    let mut runs = Vec::new();
    let mut refs = Vec::new();
    for &case in &cases {
        let reference = simulate(case, Method::Radau5, JacobianKind::Analytic, 1e-12, None);
        let check = simulate(case, Method::Radau5, JacobianKind::Analytic, 1e-11, None);
        let ref_err = max_diff(&reference.y, &check.y);
        eprintln!(
            "{}: reference (Radau5, rtol 1e-12) {} steps, differs from rtol 1e-11 by {ref_err:.2e}",
            case.name(),
            reference.stats.steps
        );
        refs.push(
            serde_json::json!({"case": case.name(), "steps": reference.stats.steps,
            "vs_rtol_1e-11": ref_err, "completed": reference.completed}),
        );
        let jacs: &[JacobianKind] = if case.is_walk() {
            &[JacobianKind::Analytic]
        } else {
            &[JacobianKind::Analytic, JacobianKind::FiniteDifference]
        };
        for &method in &Method::ALL {
            for &jac in jacs {
                for &rtol in &rtols {
                    let (o, wall) = timed(case, method, jac, rtol);
                    let analytic = jac == JacobianKind::Analytic;
                    let r = Run {
                        case: case.name(),
                        method: method.name(),
                        jacobian: jac_name(jac),
                        rtol,
                        error: max_diff(&o.y, &reference.y),
                        wall,
                        sim_time: o.sim_time,
                        steps: o.stats.steps,
                        rejected: o.stats.rejected,
                        rhs: o.stats.rhs_evaluations,
                        jacobians: o.stats.jacobians,
                        segments: o.stats.segments,
                        rhs_equivalents: o.stats.rhs_evaluations as f64
                            + if analytic {
                                JACOBIAN_RHS * o.stats.jacobians as f64
                            } else {
                                0.0
                            },
                        completed: o.completed,
                    };
                    eprintln!(
                        "{:>14} {:>8} {:>8} rtol {:.0e}: err {:.2e}, {:.4} s wall, {:>7} steps ({:.0}/sim-s), {:>8} rhs, {:>7} jac{}",
                        r.case, r.method, r.jacobian, rtol, r.error, r.wall, r.steps,
                        r.steps as f64 / r.sim_time.max(1e-9), r.rhs, r.jacobians,
                        if r.completed { "" } else { "  (abandoned)" }
                    );
                    let stop = !r.completed;
                    runs.push(r);
                    if stop {
                        break;
                    }
                }
            }
        }
    }
    std::fs::write(
        out.join("wp.json"),
        serde_json::to_string_pretty(&serde_json::json!({"references": refs, "runs": runs}))?,
    )?;
    for &case in &cases {
        wp_figure(&out, case.name(), &runs)?;
    }
    let orders = order_study(&out, quick)?;
    std::fs::write(
        out.join("order.json"),
        serde_json::to_string_pretty(&orders)?,
    )?;
    Ok(())
}

fn wp_figure(out: &Path, case: &str, runs: &[Run]) -> anyhow::Result<()> {
    let mut by_wall = Vec::new();
    let mut by_rhs = Vec::new();
    for &method in &Method::ALL {
        for jac in ["analytic", "fd"] {
            let pts: Vec<&Run> = runs
                .iter()
                .filter(|r| r.case == case && r.method == method.name() && r.jacobian == jac)
                .filter(|r| r.completed && r.error > 0.0)
                .collect();
            if pts.is_empty() {
                continue;
            }
            let label = format!("{} ({})", method.name(), jac);
            let style = if jac == "fd" {
                Style::Dashed
            } else {
                Style::LineMarkers
            };
            by_wall.push(Series::new(
                label.clone(),
                pts.iter().map(|r| (r.error.log10(), r.wall)).collect(),
                style,
            ));
            by_rhs.push(Series::new(
                label,
                pts.iter()
                    .map(|r| (r.error.log10(), r.rhs_equivalents))
                    .collect(),
                style,
            ));
        }
    }
    let mut c1 = Chart::new(
        format!("{case}: wall time"),
        "log10 end-state error vs rtol 1e-12 reference",
        "wall time per run (s)",
    );
    c1.log_y = true;
    let mut c2 = Chart::new(
        format!("{case}: work"),
        "log10 end-state error vs rtol 1e-12 reference",
        "RHS evaluations + 8 x analytic Jacobians",
    );
    c2.log_y = true;
    grid_of_charts(
        &out.join(format!("wp_{case}")),
        &format!("Work-precision, {case} (rtol 1e-4 ... 1e-10)"),
        &[(c1, by_wall), (c2, by_rhs)],
        2,
    )?;
    Ok(())
}

/// Observed order: fixed-step error vs h on a smooth stretch `[t_a, t_a + T]` of each
/// scenario (after its start-up transient, no contact change inside), from the state of a
/// Radau5 rtol 1e-12 run at `t_a`; error at `t_a + T` against that run. The fixed-step
/// runs use rtol 1e-8 for the scale of Radau5's Newton test (converged far below the
/// truncation errors measured).
fn order_study(out: &Path, quick: bool) -> anyhow::Result<serde_json::Value> {
    let stretches = [
        (Case::Stand, 0.5, 0.2),
        (Case::StandRocking, 0.1, 0.2),
        (Case::Slide, 0.05, 0.1),
        (Case::PassiveFall, 0.3, 0.3),
        (Case::Drop, 0.0, 0.05),
    ];
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for (case, t_a, span) in stretches {
        // From the largest step the configuration allows (max_step 0.01 s) down by 2^9.
        let k0 = (span / SimulationOptions::default().max_step).log2().ceil() as u32;
        let ks: Vec<u32> = if quick {
            vec![k0, k0 + 3, k0 + 6]
        } else {
            (k0..=k0 + 9).collect()
        };
        let mut sim = scenario_sim(case, biped(), &settings_at(1e-12, Method::Radau5));
        sim.advance(t_a, |_| ControlFlow::Continue(()))?;
        let (q_a, v_a, mode_a) = (sim.q().to_vec(), sim.v().to_vec(), sim.mode);
        sim.advance(t_a + span, |_| ControlFlow::Continue(()))?;
        let reference = sim.y.as_slice().to_vec();
        let mut series = Vec::new();
        for &method in &Method::ALL {
            let mut pts = Vec::new();
            for &k in &ks {
                let h = span / 2f64.powi(k as i32);
                let settings = SimulationOptions {
                    fixed_step: Some(h),
                    ..settings_at(1e-8, method)
                };
                let mut fixed = Simulation::new(biped(), &q_a, &v_a, mode_a, &settings)?;
                let done = fixed.advance(span, |_| ControlFlow::Continue(()))? == SimEnd::Reached;
                let err = if done {
                    max_diff(fixed.y.as_slice(), &reference)
                } else {
                    f64::NAN
                };
                pts.push((h, err));
            }
            let slopes: Vec<f64> = pts.windows(2).map(|w| (w[0].1 / w[1].1).log2()).collect();
            eprintln!(
                "order {:>14} {:>8}: errors {:?}\n    observed orders {:.2?}",
                case.name(),
                method.name(),
                pts.iter()
                    .map(|p| format!("{:.1e}", p.1))
                    .collect::<Vec<_>>(),
                slopes
            );
            rows.push(
                serde_json::json!({"case": case.name(), "method": method.name(),
                "t_a": t_a, "span": span, "h": pts.iter().map(|p| p.0).collect::<Vec<_>>(),
                "error": pts.iter().map(|p| p.1).collect::<Vec<_>>(), "orders": slopes}),
            );
            series.push(Series::new(
                method.name(),
                pts.iter().map(|&(h, e)| (h.log10(), e)).collect(),
                Style::LineMarkers,
            ));
        }
        let mut c = Chart::new(case.name(), "log10 h (s)", "end-state error (fixed step)");
        c.log_y = true;
        c.size = (600, 450);
        panels.push((c, series));
    }
    grid_of_charts(
        &out.join("order"),
        "Observed order: fixed-step error vs h on smooth stretches (analytic Jacobian)",
        &panels,
        3,
    )?;
    Ok(serde_json::Value::Array(rows))
}

/// `serve CASE`: the scenario's right-hand side and analytic Jacobian over stdin/stdout for
/// an outside integrator (`bench/peer/scipy_biped.py`). First line out: JSON with `n`,
/// `y0`, `duration` and `reference` (the end state of Radau5 at rtol 1e-12). Then
/// requests: one byte `f` or `j`, `t` and `y` (f64 little endian); answers `f(t, y)` (n
/// values) or `∂f/∂y` (n × n, row-major). `q` ends.
fn serve(case: &str) -> anyhow::Result<()> {
    use std::io::{Read, Write};
    let case = *Case::ALL
        .iter()
        .find(|c| c.name() == case && !c.is_walk())
        .ok_or_else(|| anyhow::anyhow!("unknown scenario {case}"))?;
    let reference = simulate(case, Method::Radau5, JacobianKind::Analytic, 1e-12, None);
    let biped = biped();
    let sim = scenario_sim(case, biped.clone(), &settings_at(1e-12, Method::Radau5));
    let (mode, y0) = (sim.mode, sim.y.as_slice().to_vec());
    let n = y0.len();
    let mut ws = strider_biped::Workspace::new(&biped);
    let mut jw = strider_biped::jacobian::JacobianWorkspace::new(&biped);
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    let (mut f, mut y) = (vec![0.0; n], vec![0.0; n]);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(
        out,
        "{}",
        serde_json::json!({"n": n, "y0": y0, "duration": case.duration(),
            "reference": reference.y, "reference_steps": reference.stats.steps,
            "segments": reference.stats.segments})
    )?;
    out.flush()?;
    let mut input = std::io::stdin().lock();
    let mut buf = vec![0u8; 8 * (n + 1)];
    loop {
        let mut op = [0u8; 1];
        if input.read_exact(&mut op).is_err() || op[0] == b'q' {
            return Ok(());
        }
        input.read_exact(&mut buf)?;
        let vals: Vec<f64> = buf
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        y.copy_from_slice(&vals[1..]);
        biped.rhs(&mut ws, &mode, &y, &mut f, None);
        let answer: Vec<f64> = if op[0] == b'j' {
            biped.analytic_jacobian(&mut ws, &mut jw, &mode, &y, &f, None, &mut jac)?;
            (0..n * n).map(|k| jac[(k / n, k % n)]).collect()
        } else {
            f.clone()
        };
        for v in answer {
            out.write_all(&v.to_le_bytes())?;
        }
        out.flush()?;
    }
}
