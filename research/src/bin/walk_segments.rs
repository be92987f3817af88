//! A walk's integration segments, for comparing integrators on exactly the ODE a walk
//! integrates (issue 14, items "walks vs scipy" and "observed order on the walks").
//!
//! The walking controller acts only at its events, so a walk is a sequence of smooth
//! segments: between two events the mode, floor switches, the controller's phase and
//! setpoints and the aligner are held (`strider_biped::segments`). The walk (issue 14's
//! `walk-3d`, aligner 100/13, or `walk-lqr-off`) runs once with Radau5 at rtol 1e-10, and
//! each segment is handed on as it ends:
//!
//!     walk_segments serve WALK [--steps N] [--rtols 1e-6,1e-8,1e-10]
//!     walk_segments order WALK [--steps N]
//!
//! `serve` (for `bench/peer/scipy_walk.py`): per segment a JSON line with `t0`, `t1`,
//! `y0`, the end state of a Radau5 rtol 1e-12 integration of the segment (`reference`) and
//! Strider's Radau5 and RODAS4 integrations of the segment at each rtol (atol = rtol/100,
//! from a fresh initial step, no events: `steps`, `rejected`, `rhs`, `jacobians`,
//! `error` against the reference), then requests as `integrator_study serve` (`f` or `j`,
//! `t`, `y` as f64 little endian; answers `f(t, y)` or `∂f/∂y` row-major) until `n` (next
//! segment). Last line: `{"done": …}` with the walk itself at each rtol (Radau5 with its
//! events and warm restarts: steps and segments per simulated second).
//!
//! `order`: the observed order of every method on the two longest segments after the
//! first second, over their last 60 % (past the transient that follows the event that
//! began them): fixed-step error at the segment's end against the rtol 1e-12 reference,
//! h from the largest step (0.01 s) down by 2^9. Prints the table and writes JSON to stdout's
//! last line.
use std::cell::RefCell;
use std::io::{Read, Write};
use std::ops::ControlFlow;
use std::rc::Rc;

use strider_biped::segments::{with_segment_observer, Segment};
use strider_biped::{MethodChoice, SimulationOptions, NY};
use strider_research::issue14_walk;
use strider_stiff::{Method, Stop};
use strider_walk::run_walk;

/// The walk that defines the segments is integrated at this rtol (atol = rtol / 100).
const WALK_RTOL: f64 = 1e-10;
/// The segments' reference end states.
const REFERENCE_RTOL: f64 = 1e-12;

fn settings(method: Method, rtol: f64) -> SimulationOptions {
    SimulationOptions {
        method: MethodChoice::from(method),
        ..SimulationOptions::default().with_rtol(rtol)
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// `seg` integrated with `method` at `rtol` (or at a fixed step): counters and end state;
/// `None` if the integration did not reach the segment's end.
fn integrate(
    seg: &Segment<'_>,
    method: Method,
    rtol: f64,
    fixed_step: Option<f64>,
) -> anyhow::Result<Option<(strider_stiff::Stats, Vec<f64>)>> {
    integrate_span(seg, (seg.t0, seg.y0, seg.t1), method, rtol, fixed_step)
}

/// [`integrate`] over the stretch `(t_a, y_a, t_b)` of `seg`.
fn integrate_span(
    seg: &Segment<'_>,
    (t_a, y_a, t_b): (f64, &[f64], f64),
    method: Method,
    rtol: f64,
    fixed_step: Option<f64>,
) -> anyhow::Result<Option<(strider_stiff::Stats, Vec<f64>)>> {
    let mut s = settings(method, rtol);
    s.fixed_step = fixed_step;
    let out = seg.system().integrate_span(t_a, y_a, t_b, &s)?;
    Ok(match out.stop {
        Stop::End { ref y, .. } => Some((out.stats, y.as_slice().to_vec())),
        Stop::Failure { reason, .. } => {
            eprintln!("{method:?} rtol {rtol:e} fixed step {fixed_step:?}: {reason}");
            None
        }
        _ => None,
    })
}

struct Server {
    rtols: Vec<f64>,
    input: std::io::StdinLock<'static>,
    out: std::io::BufWriter<std::io::StdoutLock<'static>>,
    index: usize,
    error: Option<anyhow::Error>,
}

impl Server {
    fn segment(&mut self, seg: &Segment<'_>) -> anyhow::Result<()> {
        let index = self.index;
        self.index += 1;
        if seg.duration() <= 0.0 {
            return Ok(());
        }
        let reference = integrate(seg, Method::Radau5, REFERENCE_RTOL, None)?
            .ok_or_else(|| anyhow::anyhow!("segment {index}: the reference did not finish"))?
            .1;
        let mut strider = Vec::new();
        for &rtol in &self.rtols {
            for method in [Method::Radau5, Method::Rodas4] {
                let (st, y) = integrate(seg, method, rtol, None)?
                    .ok_or_else(|| anyhow::anyhow!("segment {index}: {method:?} failed"))?;
                strider.push(serde_json::json!({"method": method.name(), "rtol": rtol,
                    "steps": st.steps, "rejected": st.rejected, "rhs": st.rhs_evals,
                    "jacobians": st.jac_evals, "error": max_diff(&y, &reference)}));
            }
        }
        writeln!(
            self.out,
            "{}",
            serde_json::json!({"segment": index, "n": NY, "t0": seg.t0, "t1": seg.t1,
                "y0": seg.y0, "y1_walk": seg.y1, "reference": reference,
                "walk_steps": seg.stats.steps, "strider": strider})
        )?;
        self.out.flush()?;
        let mut sys = seg.system();
        let mut jac = nalgebra::DMatrix::zeros(NY, NY);
        let mut f = vec![0.0; NY];
        let mut buf = vec![0u8; 8 * (NY + 1)];
        loop {
            let mut op = [0u8; 1];
            self.input.read_exact(&mut op)?;
            match op[0] {
                b'n' => return Ok(()),
                b'f' | b'j' => {}
                other => anyhow::bail!("unknown request {other}; accepted: f, j, n"),
            }
            self.input.read_exact(&mut buf)?;
            let vals: Vec<f64> = buf
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect();
            let (t, y) = (vals[0], &vals[1..]);
            if op[0] == b'j' {
                sys.jacobian(t, y, &mut jac)?;
                for k in 0..NY * NY {
                    self.out.write_all(&jac[(k / NY, k % NY)].to_le_bytes())?;
                }
            } else {
                sys.rhs(t, y, &mut f)?;
                for v in &f {
                    self.out.write_all(&v.to_le_bytes())?;
                }
            }
            self.out.flush()?;
        }
    }
}

fn parse_args(args: &[String]) -> anyhow::Result<(usize, Vec<f64>)> {
    let value = |name: &str| args.iter().position(|a| a == name).map(|i| args.get(i + 1));
    let steps = match value("--steps") {
        Some(Some(s)) => s.parse()?,
        Some(None) => anyhow::bail!("--steps needs a value"),
        None => 12,
    };
    anyhow::ensure!(
        (1..=200).contains(&steps),
        "--steps {steps}; accepted: 1..=200"
    );
    let rtols = match value("--rtols") {
        Some(Some(s)) => s
            .split(',')
            .map(str::parse)
            .collect::<Result<Vec<f64>, _>>()?,
        Some(None) => anyhow::bail!("--rtols needs a value"),
        None => vec![1e-6, 1e-8, 1e-10],
    };
    anyhow::ensure!(
        rtols.iter().all(|r| (1e-12..=1e-3).contains(r)),
        "--rtols {rtols:?}; accepted: each in 1e-12..=1e-3"
    );
    Ok((steps, rtols))
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (cmd, walk) = match (args.first(), args.get(1)) {
        (Some(c), Some(w)) => (c.as_str(), w.as_str()),
        _ => anyhow::bail!("usage: walk_segments serve|order WALK [--steps N] [--rtols ...]"),
    };
    let (steps, rtols) = parse_args(&args)?;
    let spec = issue14_walk(walk, steps, settings(Method::Radau5, WALK_RTOL))?;
    match cmd {
        "serve" => serve(walk, steps, &rtols, spec),
        "order" => order(walk, spec),
        _ => anyhow::bail!("unknown command {cmd}; accepted: serve, order"),
    }
}

fn serve(
    walk: &str,
    steps: usize,
    rtols: &[f64],
    spec: strider_walk::WalkSpec,
) -> anyhow::Result<()> {
    let server = Rc::new(RefCell::new(Server {
        rtols: rtols.to_vec(),
        input: std::io::stdin().lock(),
        out: std::io::BufWriter::new(std::io::stdout().lock()),
        index: 0,
        error: None,
    }));
    let s = server.clone();
    let report = with_segment_observer(
        move |seg| {
            let mut s = s.borrow_mut();
            if s.error.is_none() {
                if let Err(e) = s.segment(seg) {
                    s.error = Some(e);
                }
            }
        },
        || run_walk(&spec, |_| ControlFlow::Continue(())),
    )?;
    let mut server = Rc::try_unwrap(server)
        .map_err(|_| anyhow::anyhow!("observer still held"))?
        .into_inner();
    if let Some(e) = server.error {
        return Err(e);
    }
    // The walk itself at each rtol: Radau5 with its events and warm restarts.
    let mut walks = Vec::new();
    for &rtol in rtols {
        for warm in [true, false] {
            let sim = SimulationOptions {
                restart_with_h_next: warm,
                ..settings(Method::Radau5, rtol)
            };
            let r = run_walk(&issue14_walk(walk, steps, sim)?, |_| {
                ControlFlow::Continue(())
            })?;
            let st = r.result.stats;
            walks.push(serde_json::json!({"rtol": rtol, "warm_restart": warm,
                "steps": st.steps, "segments": st.segments, "rhs": st.rhs_evaluations,
                "jacobians": st.jacobians, "duration": r.result.duration,
                "steps_taken": r.result.steps_taken}));
        }
    }
    writeln!(
        server.out,
        "{}",
        serde_json::json!({"done": true, "walk": walk, "steps_taken": report.result.steps_taken,
            "duration": report.result.duration, "walks": walks})
    )?;
    server.out.flush()?;
    Ok(())
}

/// Observed orders on the two longest segments after the first second (see the module
/// docs). The walk is deterministic, so a first run finds the segments and a second one
/// measures on them.
fn order(walk: &str, spec: strider_walk::WalkSpec) -> anyhow::Result<()> {
    let found = Rc::new(RefCell::new(Vec::<(f64, f64)>::new()));
    let f = found.clone();
    with_segment_observer(
        move |seg| f.borrow_mut().push((seg.t0, seg.duration())),
        || run_walk(&spec, |_| ControlFlow::Continue(())),
    )?;
    let mut segs: Vec<(f64, f64)> = found.borrow().clone();
    segs.retain(|s| s.0 >= 1.0);
    segs.sort_by(|a, b| b.1.total_cmp(&a.1));
    segs.truncate(2);
    anyhow::ensure!(!segs.is_empty(), "no segment after 1 s");
    let chosen: Vec<f64> = segs.iter().map(|s| s.0).collect();
    let rows = Rc::new(RefCell::new(Vec::new()));
    let r = rows.clone();
    let walk_name = walk.to_string();
    let max_step = SimulationOptions::default().max_step;
    with_segment_observer(
        move |seg| {
            if !chosen.contains(&seg.t0) {
                return;
            }
            // Past the transient after the event that began the segment (there Newton
            // needs h ~ 1e-6 s at a fixed step): its last 60 %.
            let t_a = seg.t0 + 0.4 * seg.duration();
            let span = seg.t1 - t_a;
            let y_a = match integrate_span(
                seg,
                (seg.t0, seg.y0, t_a),
                Method::Radau5,
                REFERENCE_RTOL,
                None,
            ) {
                Ok(Some((_, y))) => y,
                _ => return,
            };
            let reference = match integrate_span(
                seg,
                (t_a, &y_a, seg.t1),
                Method::Radau5,
                REFERENCE_RTOL,
                None,
            ) {
                Ok(Some((_, y))) => y,
                _ => return,
            };
            let k0 = (span / max_step).log2().ceil().max(0.0) as i32;
            for method in Method::ALL {
                let mut pts = Vec::new();
                for k in k0..=k0 + 9 {
                    let h = span / 2f64.powi(k);
                    let err = match integrate_span(seg, (t_a, &y_a, seg.t1), method, 1e-8, Some(h))
                    {
                        Ok(Some((_, y))) => max_diff(&y, &reference),
                        _ => f64::NAN,
                    };
                    pts.push((h, err));
                }
                let orders: Vec<f64> = pts.windows(2).map(|w| (w[0].1 / w[1].1).log2()).collect();
                println!(
                    "{walk_name} segment from {:.4} s, stretch from {t_a:.4} s, {:.4} s long, {:>8}: errors {:?}\n    observed orders {:.2?}",
                    seg.t0,
                    span,
                    method.name(),
                    pts.iter().map(|p| format!("{:.1e}", p.1)).collect::<Vec<_>>(),
                    orders
                );
                r.borrow_mut()
                    .push(serde_json::json!({"walk": walk_name, "t0": seg.t0,
                    "span": span, "method": method.name(),
                    "h": pts.iter().map(|p| p.0).collect::<Vec<_>>(),
                    "error": pts.iter().map(|p| p.1).collect::<Vec<_>>(), "orders": orders}));
            }
        },
        || run_walk(&spec, |_| ControlFlow::Continue(())),
    )?;
    println!("{}", serde_json::to_string(&*rows.borrow())?);
    Ok(())
}
