//! Every figure the commands draw (PNG + SVG through `strider-plot`), from the library's
//! reports.

use std::collections::VecDeque;
use std::path::Path;

use strider_biped::sim::Sample;
use strider_biped::JOINT_NAMES;
use strider_control::stand::StandStudy;
use strider_control::study::{CompareReport, CompareRow, EigenCurve, RegionReport, Trace};
use strider_control::turn::TurnReport;
use strider_plot::{line_chart, Chart, Heatmap, Series, Style};
use strider_simple::{CycleSummary, LimitCycle, VaryRow};
use strider_walk::WalkResult;

/// Hip path from above and the step-to-step convergence (log y) of several traces.
pub fn trace_figures<const N: usize>(
    out: &Path,
    traces: &[Trace<N>],
    title: &str,
) -> anyhow::Result<()> {
    let mut series = Vec::new();
    for t in traces {
        series.push(Series::new(
            format!("{} hip", t.name),
            t.hip.clone(),
            Style::Line,
        ));
        series.push(Series::new(
            format!("{} feet", t.name),
            t.feet.clone(),
            Style::Markers,
        ));
    }
    let mut ch = Chart::new(format!("hip path from above: {title}"), "x (m)", "y (m)");
    ch.size = (1200, 600);
    line_chart(&out.join("hip_path"), &ch, &series)?;
    let conv: Vec<Series> = traces
        .iter()
        .map(|t| {
            Series::new(
                t.name.clone(),
                t.change
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(k, v)| (k as f64, *v))
                    .collect(),
                Style::LineMarkers,
            )
        })
        .collect();
    let mut ch = Chart::new(
        format!("step-to-step convergence: {title}"),
        "step k",
        "max_i |x_(k+1) - x_k|_i (rad and rad/s)",
    );
    ch.log_y = true;
    line_chart(&out.join("convergence"), &ch, &conv)?;
    Ok(())
}

/// The closed-loop spectral radius along the family.
pub fn eigen_figure(stem: &Path, curves: &[EigenCurve]) -> anyhow::Result<()> {
    let mut series: Vec<Series> = curves
        .iter()
        .map(|c| Series::new(c.name.clone(), c.points.clone(), Style::LineMarkers))
        .collect();
    // The stability limit rho = 1 across the speeds shown.
    let xs = curves.iter().flat_map(|c| c.points.iter().map(|p| p.0));
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if lo < hi {
        series.push(Series::new(
            "rho = 1",
            vec![(lo, 1.0), (hi, 1.0)],
            Style::Dashed,
        ));
    }
    let mut ch = Chart::new(
        "closed-loop spectral radius along the family (neutral 1s left out; < 1 is stable)",
        "speed (m/s)",
        "largest |eigenvalue|",
    );
    ch.log_y = true;
    line_chart(stem, &ch, &series)?;
    Ok(())
}

/// The three outcomes of a walk in a map, by class value 0, 1, 2.
const OUTCOMES: [&str; 3] = ["fell", "walks", "settles"];

/// A stability-region map as a heatmap `dir/region_<controller>.{png,svg}`; `model` (if
/// given) names the variant in the title.
pub fn region_figure(dir: &Path, r: &RegionReport, model: Option<&str>) -> anyhow::Result<()> {
    let name = &r.controller;
    let of = model.map_or(String::new(), |m| format!(", {m}"));
    let mut hm = Heatmap::new(
        format!("stability region{of}: {name}"),
        "d phi_hip_dot (rad/s)",
        "d phi_splay_dot (rad/s)",
        r.spec.dh,
        r.spec.ds,
        r.classes(),
    );
    hm.value_label = "outcome".into();
    hm.categories = OUTCOMES.map(String::from).to_vec();
    strider_plot::heatmap(&dir.join(format!("region_{name}")), &hm)?;
    Ok(())
}

/// One controller's range of cycles as a heatmap `dir/family_<controller>`.
pub fn range_figure(
    dir: &Path,
    row: &CompareRow,
    hip_rates: &[f64],
    u2s: &[f64],
    model: Option<&str>,
) -> anyhow::Result<()> {
    let name = &row.controller;
    let of = model.map_or(String::new(), |m| format!(", {m}"));
    let values: Vec<Vec<f64>> = (0..u2s.len())
        .map(|iw| {
            (0..hip_rates.len())
                .map(|ih| {
                    row.range[iw * hip_rates.len() + ih]
                        .outcome
                        .as_ref()
                        .map_or(f64::NAN, |o| o.class())
                })
                .collect()
        })
        .collect();
    let mut hm = Heatmap::new(
        format!("range of cycles{of}: {name} (grey: no cycle)"),
        "phi_hip_dot* (rad/s)",
        "u2 (rad)",
        (hip_rates[0], *hip_rates.last().expect("non-empty")),
        (u2s[0], *u2s.last().expect("non-empty")),
        values,
    );
    hm.value_label = "outcome".into();
    hm.categories = OUTCOMES.map(String::from).to_vec();
    strider_plot::heatmap(&dir.join(format!("family_{name}")), &hm)?;
    Ok(())
}

/// Survival curves: the fraction of runs still walking after each step.
pub fn survival_figure(
    stem: &Path,
    title: String,
    curves: &[(String, &strider_control::study::NoiseLevel)],
    steps: usize,
) -> anyhow::Result<()> {
    let series: Vec<Series> = curves
        .iter()
        .map(|(name, level)| {
            Series::new(
                name.clone(),
                (0..=steps)
                    .map(|k| (k as f64, level.surviving(k)))
                    .collect(),
                Style::Line,
            )
        })
        .collect();
    let ch = Chart::new(title, "step", "fraction still walking");
    line_chart(stem, &ch, &series)?;
    Ok(())
}

/// The comparison's figures: every controller's range map, pushes vs phase,
/// noise robustness, survival, the spectral radius along the family, and the traces. The
/// titles name the variant (all but the point walker's).
pub fn compare_figures<const N: usize, const M: usize>(
    out: &Path,
    r: &CompareReport<N, M>,
) -> anyhow::Result<()> {
    // The region maps are drawn with their JSON (the CLI's `write_region`).
    let s = &r.spec;
    let model = (r.model != "point").then_some(r.model.as_str());
    let of = model.map_or(String::new(), |m| format!(", {m}"));
    for row in &r.rows {
        range_figure(out, row, &s.range_hip_rates, &s.range_u2, model)?;
    }
    push_figure(out, r, &of)?;
    noise_figures(out, r, &of)?;
    eigen_figure(&out.join("eigen_vs_speed"), &r.eigen)?;
    trace_figures(
        out,
        &r.traces,
        &format!(
            "d phi_splay_dot = {} rad/s at the start{of}",
            s.trace_perturb
        ),
    )
}

/// `out/push_vs_phase`: the largest push survived, both directions, per controller.
fn push_figure<const N: usize, const M: usize>(
    out: &Path,
    r: &CompareReport<N, M>,
    of: &str,
) -> anyhow::Result<()> {
    let mut series = Vec::new();
    for row in &r.rows {
        let name = &row.controller;
        series.push(Series::new(
            format!("{name} outward"),
            row.push_outward.clone(),
            Style::LineMarkers,
        ));
        series.push(Series::new(
            format!("{name} inward"),
            row.push_inward.clone(),
            Style::Dashed,
        ));
    }
    let mut ch = Chart::new(
        format!(
            "largest sideways push survived ({} steps after){of}",
            r.spec.push_steps
        ),
        "phase of the step",
        "push dv (m/s)",
    );
    ch.size = (1100, 650);
    line_chart(&out.join("push_vs_phase"), &ch, &series)?;
    Ok(())
}

/// `out/noise` (mean steps to fall vs sigma) and `out/survival` (at the spec's sigma).
fn noise_figures<const N: usize, const M: usize>(
    out: &Path,
    r: &CompareReport<N, M>,
    of: &str,
) -> anyhow::Result<()> {
    let s = &r.spec;
    let mut series = Vec::new();
    let mut survival = Vec::new();
    for row in &r.rows {
        series.push(Series::new(
            row.controller.clone(),
            row.noise.iter().map(|l| (l.sigma, l.mean_steps)).collect(),
            Style::LineMarkers,
        ));
        if let Some(level) = row.noise_at(s.survival_sigma) {
            survival.push((row.controller.clone(), level));
        }
    }
    survival_figure(
        &out.join("survival"),
        format!(
            "survival at noise sigma = {} ({} seeded runs){of}",
            s.survival_sigma, s.noise_runs
        ),
        &survival,
        s.noise_steps,
    )?;
    let ch = Chart::new(
        format!(
            "noise robustness ({} runs, max {} steps){of}",
            s.noise_runs, s.noise_steps
        ),
        "noise sigma (rad/s on rates, rad on placement)",
        "mean steps to fall",
    );
    line_chart(&out.join("noise"), &ch, &series)?;
    Ok(())
}

/// A parameter sweep's figures `dir/vary_lambda` (lateral eigenvalue and speed) and
/// `dir/vary_midstance` (the mid-stance splay rate), NaN where a value has no cycle.
pub fn vary_figures(dir: &Path, model: &str, param: &str, rows: &[VaryRow]) -> anyhow::Result<()> {
    let pts = |f: &dyn Fn(&CycleSummary) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .map(|r| (r.value, r.cycle.as_ref().map_or(f64::NAN, f)))
            .collect()
    };
    let ch = Chart::new(
        format!("{model}: lateral eigenvalue and speed vs {param}"),
        param,
        "lambda (real part) / speed (m/s)",
    );
    line_chart(
        &dir.join("vary_lambda"),
        &ch,
        &[
            Series::new("lambda", pts(&|c| c.lambda[0]), Style::LineMarkers),
            Series::new("speed (m/s)", pts(&|c| c.speed), Style::Dashed),
        ],
    )?;
    let ch = Chart::new(
        format!("{model}: mid-stance phi_splay_dot vs {param}"),
        param,
        "phi_splay_dot at mid-stance (rad/s)",
    );
    line_chart(
        &dir.join("vary_midstance"),
        &ch,
        &[Series::new(
            "mid-stance phi_splay_dot",
            pts(&|c| c.midstance_splay_rate),
            Style::LineMarkers,
        )],
    )?;
    Ok(())
}

/// A controlled turn from above: the hip path and the footprints (equal axes).
pub fn turn_figure(stem: &Path, r: &TurnReport) -> anyhow::Result<()> {
    let feet: Vec<(f64, f64)> = r
        .steps
        .iter()
        .map(|s| (s.stance_foot[0], s.stance_foot[1]))
        .collect();
    let mut ch = Chart::new(
        format!(
            "a {:.0} degree turn in {} steps ({})",
            r.spec.angle.to_degrees(),
            r.spec.turn_steps,
            r.controller
        ),
        "x (m)",
        "y (m)",
    );
    ch.equal_aspect = true;
    ch.size = (900, 900);
    line_chart(
        stem,
        &ch,
        &[
            Series::new(
                "hip",
                r.hip_path.iter().map(|p| (p[0], p[1])).collect(),
                Style::Line,
            ),
            Series::new("footprints", feet, Style::Markers),
        ],
    )?;
    Ok(())
}

/// Standing over one foot after the capture step: hip speed and leg tilt (log y).
pub fn stand_figure(stem: &Path, r: &StandStudy) -> anyhow::Result<()> {
    let s = &r.slow_down;
    let mut ch = Chart::new(
        format!(
            "standing over one foot after the capture step ({} slowing steps at push-off x {})",
            s.slow_steps.len(),
            s.spec.push_off_factor
        ),
        "time since the capture impact (s)",
        "hip speed (m/s) / leg tilt (rad)",
    );
    ch.log_y = true;
    let curve = |f: &dyn Fn(&strider_control::stand::StandSample) -> f64| {
        s.standing.iter().map(|p| (p.t, f(p).max(1e-12))).collect()
    };
    line_chart(
        stem,
        &ch,
        &[
            Series::new("hip speed", curve(&|p| p.speed), Style::Line),
            Series::new("leg tilt", curve(&|p| p.tilt), Style::Dashed),
        ],
    )?;
    Ok(())
}

/// The limit cycle in its two phase planes, one step from impact to impact.
pub fn phase_planes(out: &Path, c: &LimitCycle, pts: &[[f64; 4]]) -> anyhow::Result<()> {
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
        &out.join("cycle_phase_planes"),
        "limit cycle in the phase planes (one step; the impact jumps back to x*)",
        &panels,
        2,
    )?;
    Ok(())
}

/// What a biped walk's figures need of its samples: the last few seconds, and a decimated
/// torso path and actuator power.
pub struct Recorder {
    recent: VecDeque<Sample>,
    keep: f64,
    path: Vec<(f64, f64)>,
    last_path_t: f64,
    power: Vec<(f64, f64)>,
}

impl Recorder {
    /// Keeps the last 4 s, and a path and power point every 20 ms.
    pub fn new() -> Self {
        Recorder {
            recent: VecDeque::new(),
            keep: 4.0,
            path: Vec::new(),
            last_path_t: f64::NEG_INFINITY,
            power: Vec::new(),
        }
    }

    /// Records one sample.
    pub fn add(&mut self, s: &Sample) {
        self.recent.push_back(s.clone());
        while self.recent.front().is_some_and(|f| s.t - f.t > self.keep) {
            self.recent.pop_front();
        }
        if s.t - self.last_path_t >= 0.02 {
            self.path.push((s.q[0], s.q[1]));
            let p: f64 = (0..8)
                .map(|j| (s.actuator_torques[j] * s.v[6 + j]).abs())
                .sum();
            self.power.push((s.t, p));
            self.last_path_t = s.t;
        }
    }
}

/// A biped walk's figures: joint angles over the last stride, the torso path from above
/// with the footprints, the normal forces, the actuator power.
pub fn walk_figures(dir: &Path, rec: &Recorder, result: &WalkResult) -> anyhow::Result<()> {
    let n = result.steps.len();
    let t_end = rec.recent.back().map_or(0.0, |s| s.t);
    let t_stride = if n >= 2 {
        result.steps[n - 2].t_start
    } else {
        rec.recent.front().map_or(0.0, |s| s.t)
    };
    let stride: Vec<&Sample> = rec.recent.iter().filter(|s| s.t >= t_stride).collect();
    let series: Vec<Series> = [0usize, 2, 3, 4, 6, 7]
        .iter()
        .map(|&j| {
            Series::new(
                JOINT_NAMES[j],
                stride
                    .iter()
                    .map(|s| (s.t - t_stride, s.q[7 + j]))
                    .collect(),
                if j < 4 { Style::Line } else { Style::Dashed },
            )
        })
        .collect();
    line_chart(
        &dir.join("joint_angles"),
        &Chart::new(
            "Joint angles over the last stride",
            "time in stride (s)",
            "angle (rad)",
        ),
        &series,
    )?;
    path_figure(dir, rec, result)?;
    force_and_power_figures(dir, rec, t_end)
}

/// The torso path from above with the footprints.
fn path_figure(dir: &Path, rec: &Recorder, result: &WalkResult) -> anyhow::Result<()> {
    let mut feet = [Vec::new(), Vec::new()];
    for td in &result.footfalls {
        feet[td.stance.index()].push((td.ankle[0], td.ankle[1]));
    }
    let mut chart = Chart::new("Torso path from above, with footprints", "x (m)", "y (m)");
    chart.equal_aspect = true;
    chart.size = (1200, 500);
    line_chart(
        &dir.join("path_from_above"),
        &chart,
        &[
            Series::new("torso", rec.path.clone(), Style::Line),
            Series::new("left foot", feet[0].clone(), Style::Markers),
            Series::new("right foot", feet[1].clone(), Style::Markers),
        ],
    )?;
    Ok(())
}

/// The normal forces over the last 3 s and the actuator power.
fn force_and_power_figures(dir: &Path, rec: &Recorder, t_end: f64) -> anyhow::Result<()> {
    let window: Vec<&Sample> = rec.recent.iter().filter(|s| s.t >= t_end - 3.0).collect();
    let normal = |k: usize| -> Vec<(f64, f64)> {
        window
            .iter()
            .map(|s| (s.t, s.feet[k].force.normal))
            .collect()
    };
    line_chart(
        &dir.join("contact_forces"),
        &Chart::new("Normal forces", "time (s)", "normal force (N)"),
        &[
            Series::new("left", normal(0), Style::Line),
            Series::new("right", normal(1), Style::Line),
        ],
    )?;
    line_chart(
        &dir.join("power"),
        &Chart::new(
            "Actuator power sum |tau omega| (20 ms samples)",
            "time (s)",
            "power (W)",
        ),
        &[Series::new("power", rec.power.clone(), Style::Line)],
    )?;
    Ok(())
}
