//! The thesis' §4.2 variants of the very simple walker: `strider simple cycle --model NAME`,
//! `simple compare --model NAME`, `simple turn` and `simple stand`. Each command parses its
//! flags, calls one library function and renders the result.

use std::path::Path;

use anyhow::Context;
use clap::{Args, ValueEnum};
use strider_control::compare::{compare, CompareReport, CompareSpec, ControllerRow};
use strider_control::stand::{slow_down_to_standing, StandSpec};
use strider_control::turn::{controlled_turn, TurnSpec};
use strider_control::{Controller, Symmetry, DEFAULT_LINEAR_GAIN};
use strider_plot::{Chart, Heatmap, Series, Style};
use strider_simple::{
    circle_gait, find_cycle, slowest_gait, ArcFeet, CycleOptions, LimitCycle, MassiveFeet,
    SimpleWalker, SpeedSpec, Torso, TurningWalker, Walker,
};

use crate::args::{parse_list, CycleArgs};
use crate::control::{bar, ce};
use crate::output::{complex_pairs, print_json, write_json, UsageError};

/// Which variant of the very simple walker.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Today's walker: point mass on massless legs with point feet (ch. 3).
    Point,
    /// Point-mass feet on a swing leg driven along a virtual constraint (4.2.1).
    MassiveFeet,
    /// Rolling torus feet, radii r_x (sagittal) and r_y (lateral) (4.2.2).
    ArcFeet,
    /// Massive feet with a swing knee that flexes and locks at full extension (4.2.4).
    Kneed,
    /// A torso on the hip kept upright by a hip PD (4.2.5).
    Torso,
}

/// The variant and its parameters (defaults in brackets; each applies to the models named).
#[derive(Args, Debug, Clone, Default, serde::Serialize)]
pub struct ModelArgs {
    /// The walker variant.
    #[arg(long, value_enum)]
    pub model: Option<ModelKind>,
    /// Foot mass m_f (kg) [0.05 of the hip mass] (massive-feet, kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub foot_mass: Option<f64>,
    /// Fraction of |u1| past mid-stance at which the swing leg arrives [0.8] (massive-feet,
    /// kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub reach: Option<f64>,
    /// Peak swing-knee flexion (rad) [0.8] (kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub knee_flexion: Option<f64>,
    /// Thigh length over leg length [0.5] (kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub thigh_fraction: Option<f64>,
    /// Sagittal sole radius r_x (m) [0.45] (arc-feet).
    #[arg(long, allow_hyphen_values = true)]
    pub radius_x: Option<f64>,
    /// Lateral sole radius r_y (m) [0.1125] (arc-feet).
    #[arg(long, allow_hyphen_values = true)]
    pub radius_y: Option<f64>,
    /// Torso mass (kg) [1] (torso).
    #[arg(long, allow_hyphen_values = true)]
    pub torso_mass: Option<f64>,
    /// Height of the torso's centre of mass above the hip (m) [0.3] (torso).
    #[arg(long, allow_hyphen_values = true)]
    pub torso_height: Option<f64>,
    /// Torso radius of gyration (m) [0.15] (torso).
    #[arg(long, allow_hyphen_values = true)]
    pub torso_gyration: Option<f64>,
    /// Natural frequency of the upright PD (rad/s) [8] (torso).
    #[arg(long, allow_hyphen_values = true)]
    pub upright_frequency: Option<f64>,
    /// Damping ratio of the upright PD [1] (torso).
    #[arg(long, allow_hyphen_values = true)]
    pub upright_damping: Option<f64>,
}

/// A built variant.
#[derive(Clone, Debug)]
pub enum AnyModel {
    /// The point walker.
    Point(SimpleWalker),
    /// Massive feet or the kneed walker.
    Massive(MassiveFeet),
    /// Rolling feet.
    Arc(ArcFeet),
    /// The torso.
    Torso(Torso),
}

/// Runs `$body` with `$w` bound to the concrete model.
macro_rules! with_model {
    ($m:expr, $w:ident => $body:expr) => {
        match $m {
            AnyModel::Point($w) => $body,
            AnyModel::Massive($w) => $body,
            AnyModel::Arc($w) => $body,
            AnyModel::Torso($w) => $body,
        }
    };
}

impl ModelArgs {
    /// The model these flags describe, with `base` giving the shared parameters (leg length,
    /// gravity, hip mass, push-off, friction). A flag for another model is a usage error.
    pub fn build(&self, base: &SimpleWalker) -> anyhow::Result<AnyModel> {
        let kind = self.model.unwrap_or(ModelKind::Point);
        let flags: [(&str, Option<f64>, &[ModelKind]); 11] = [
            (
                "--foot-mass",
                self.foot_mass,
                &[ModelKind::MassiveFeet, ModelKind::Kneed],
            ),
            (
                "--reach",
                self.reach,
                &[ModelKind::MassiveFeet, ModelKind::Kneed],
            ),
            ("--knee-flexion", self.knee_flexion, &[ModelKind::Kneed]),
            ("--thigh-fraction", self.thigh_fraction, &[ModelKind::Kneed]),
            ("--radius-x", self.radius_x, &[ModelKind::ArcFeet]),
            ("--radius-y", self.radius_y, &[ModelKind::ArcFeet]),
            ("--torso-mass", self.torso_mass, &[ModelKind::Torso]),
            ("--torso-height", self.torso_height, &[ModelKind::Torso]),
            ("--torso-gyration", self.torso_gyration, &[ModelKind::Torso]),
            (
                "--upright-frequency",
                self.upright_frequency,
                &[ModelKind::Torso],
            ),
            (
                "--upright-damping",
                self.upright_damping,
                &[ModelKind::Torso],
            ),
        ];
        for (name, v, kinds) in flags {
            if v.is_some() && !kinds.contains(&kind) {
                return Err(UsageError(format!(
                    "{name} does not apply to --model {}",
                    kind.to_possible_value()
                        .map_or("?".into(), |p| p.get_name().to_string())
                ))
                .into());
            }
        }
        let b = base;
        let massive = |mut m: MassiveFeet| {
            m.leg_length = b.leg_length;
            m.gravity = b.gravity;
            m.mass = b.mass;
            m.push_off = b.push_off;
            m.friction = b.friction;
            m.foot_mass = self
                .foot_mass
                .unwrap_or(strider_simple::massive_feet::DEFAULT_FOOT_MASS_RATIO * b.mass);
            m.reach = self.reach.unwrap_or(m.reach);
            m.knee_flexion = self.knee_flexion.unwrap_or(m.knee_flexion);
            m.thigh_fraction = self.thigh_fraction.unwrap_or(m.thigh_fraction);
            m
        };
        let m = match kind {
            ModelKind::Point => AnyModel::Point(*b),
            ModelKind::MassiveFeet => AnyModel::Massive(massive(MassiveFeet::default())),
            ModelKind::Kneed => AnyModel::Massive(massive(MassiveFeet::kneed())),
            ModelKind::ArcFeet => {
                let d = ArcFeet::thesis_biped();
                AnyModel::Arc(ArcFeet {
                    leg_length: b.leg_length,
                    gravity: b.gravity,
                    mass: b.mass,
                    push_off: b.push_off,
                    friction: b.friction,
                    radius_x: self.radius_x.unwrap_or(d.radius_x),
                    radius_y: self.radius_y.unwrap_or(d.radius_y),
                    ..d
                })
            }
            ModelKind::Torso => {
                if b.friction.is_some() {
                    return Err(
                        UsageError("--friction does not apply to --model torso".into()).into(),
                    );
                }
                let d = Torso::default();
                AnyModel::Torso(Torso {
                    leg_length: b.leg_length,
                    gravity: b.gravity,
                    mass: b.mass,
                    push_off: b.push_off,
                    torso_mass: self.torso_mass.unwrap_or(d.torso_mass),
                    torso_height: self.torso_height.unwrap_or(d.torso_height),
                    torso_gyration: self.torso_gyration.unwrap_or(d.torso_gyration),
                    upright_frequency: self.upright_frequency.unwrap_or(d.upright_frequency),
                    upright_damping: self.upright_damping.unwrap_or(d.upright_damping),
                    ..d
                })
            }
        };
        Ok(m)
    }
}

/// The cycle as JSON: the point walker's keys (`crate::simple::cycle_json`) plus the model,
/// its state names and its own numbers.
pub fn cycle_json<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    c: &LimitCycle<N, M>,
) -> serde_json::Value {
    let mut v = crate::simple::cycle_json(c);
    let extras: serde_json::Map<String, serde_json::Value> = w
        .cycle_extras(&c.x_star, &c.u_star)
        .into_iter()
        .map(|(k, x)| (k, serde_json::json!(x)))
        .collect();
    v["model"] = serde_json::json!(w.model_name());
    v["parameters"] = serde_json::json!(format!("{w:?}"));
    v["state"] = serde_json::json!(w.state_names().to_vec());
    v["x_minus"] = serde_json::json!(c.x_minus.to_vec());
    v["extras"] = serde_json::Value::Object(extras);
    v
}

fn print_variant_cycle<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    c: &LimitCycle<N, M>,
) {
    println!(
        "{} walker: limit cycle u* = {:?} rad",
        w.model_name(),
        c.u_star
    );
    for (name, v) in w.state_names().iter().zip(c.x_star) {
        println!("  {name:<44} {v:+.9}");
    }
    println!(
        "  step time {:.6} s, length {:.4} m, width {:.4} m, speed {:.4} m/s",
        c.step_time, c.step_length, c.step_width, c.speed
    );
    println!(
        "  push-off {:.5} m/s, energy lost per step {:.5} J, mid-stance phi_splay_dot {:+.3e} rad/s",
        c.pushoff_rate, c.energy_loss, c.midstance_splay_rate
    );
    let ev: Vec<String> = c
        .eig
        .iter()
        .map(|(r, i)| format!("{r:+.6}{i:+.6}i"))
        .collect();
    println!("  eigenvalues of A: {}", ev.join(", "));
    println!(
        "  lambda = {:+.6}{:+.6}i, residual |S(x*) - x*| = {:.2e}",
        c.lambda.0, c.lambda.1, c.residual
    );
    for (k, v) in w.cycle_extras(&c.x_star, &c.u_star) {
        println!("  {k}: {v:.6}");
    }
}

/// `strider simple cycle --model NAME`.
pub fn run_cycle(cycle: &CycleArgs, model: &ModelArgs, json: bool) -> anyhow::Result<()> {
    let m = model.build(&cycle.walker())?;
    with_model!(&m, w => {
        let c = find_cycle(w, w.input(cycle.u(), 0.0), cycle.spec(), &CycleOptions::default())?;
        if json {
            print_json(&cycle_json(w, &c))?;
        } else {
            print_variant_cycle(w, &c);
        }
    });
    Ok(())
}

// ---------------------------------------------------------------- compare

/// Runs the comparison for `a`'s model and writes the report, its JSON and figures to `out`.
pub fn run_compare(
    model: &ModelArgs,
    grid: Option<usize>,
    runs: Option<usize>,
    symmetry_at_reference: bool,
    out: &Path,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let m = model.build(&SimpleWalker::default())?;
    let mut spec = match m {
        AnyModel::Point(_) => CompareSpec::full(),
        _ => CompareSpec::reduced(),
    };
    if let Some(g) = grid {
        spec.region_grid = g;
    }
    if let Some(r) = runs {
        spec.noise_runs = r;
    }
    spec.symmetry_at_reference = symmetry_at_reference;
    let pb = bar(1, "compare");
    let progress = |stage: &str, done: usize, total: usize| {
        pb.set_message(stage.to_string());
        pb.set_length(total as u64);
        pb.set_position(done as u64);
        true
    };
    let report = with_model!(&m, w => compare(w, &spec, Some(out), &progress).map_err(ce)?);
    pb.finish_and_clear();
    write_json(&out.join("compare.json"), &report)?;
    render(&report, out)?;
    println!(
        "wrote {}/report.md (and compare.json, CSV, PNG, SVG next to it) in {:.0} s",
        out.display(),
        report.seconds
    );
    Ok(())
}

fn row_major(v: &[f64], cols: usize) -> Vec<Vec<f64>> {
    v.chunks(cols).map(|r| r.to_vec()).collect()
}

/// The report's figures and `report.md`.
fn render(r: &CompareReport, out: &Path) -> anyhow::Result<()> {
    let s = &r.spec;
    let g = s.region_grid;
    let [dh, ds] = s.region_range;
    for row in &r.rows {
        let n = &row.controller;
        let mut hm = Heatmap::new(
            format!(
                "stability region, {}: {n} (0 fell, 1 walks, 2 settles)",
                r.model
            ),
            "d phi_hip_dot (rad/s)",
            "d phi_splay_dot (rad/s)",
            (-dh, dh),
            (-ds, ds),
            row_major(&row.region_classes, g),
        );
        hm.value_label = "outcome".into();
        hm.value_range = Some((0.0, 2.0));
        strider_plot::heatmap(&out.join(format!("region_{n}")), &hm)?;
        let mut hm = Heatmap::new(
            format!("range of cycles, {}: {n} (grey: no cycle)", r.model),
            "phi_hip_dot* (rad/s)",
            "u2 (rad)",
            (
                s.family_hip_rates[0],
                *s.family_hip_rates.last().expect("validated"),
            ),
            (s.family_u2s[0], *s.family_u2s.last().expect("validated")),
            row_major(&row.family_classes, s.family_hip_rates.len()),
        );
        hm.value_label = "outcome".into();
        hm.value_range = Some((0.0, 2.0));
        strider_plot::heatmap(&out.join(format!("family_{n}")), &hm)?;
    }
    let curve = |v: &[f64]| -> Vec<(f64, f64)> {
        s.push_phases
            .iter()
            .copied()
            .zip(v.iter().copied())
            .collect()
    };
    let mut push = Vec::new();
    let mut noise = Vec::new();
    let mut spectrum = vec![Series::new(
        "open loop |lambda|",
        r.spectrum_speeds
            .iter()
            .copied()
            .zip(r.open_loop_lambda.iter().copied())
            .collect(),
        Style::LineMarkers,
    )];
    for row in &r.rows {
        push.push(Series::new(
            format!("{} outward", row.controller),
            curve(&row.push_outward),
            Style::LineMarkers,
        ));
        push.push(Series::new(
            format!("{} inward", row.controller),
            curve(&row.push_inward),
            Style::Dashed,
        ));
        noise.push(Series::new(
            row.controller.clone(),
            row.noise.iter().map(|l| (l.sigma, l.mean_steps)).collect(),
            Style::LineMarkers,
        ));
        if row.controller != "open" {
            spectrum.push(Series::new(
                format!("{} closed loop rho", row.controller),
                r.spectrum_speeds
                    .iter()
                    .copied()
                    .zip(row.spectral_radius.iter().copied())
                    .collect(),
                Style::LineMarkers,
            ));
        }
    }
    let mut ch = Chart::new(
        format!(
            "largest sideways push survived ({} steps after), {}",
            s.push_steps, r.model
        ),
        "phase of the step",
        "push dv (m/s)",
    );
    ch.size = (1100, 650);
    strider_plot::line_chart(&out.join("push_vs_phase"), &ch, &push)?;
    let ch = Chart::new(
        format!(
            "noise robustness, {} ({} runs, max {} steps)",
            r.model, s.noise_runs, s.noise_steps
        ),
        "noise sigma (rad/s on rates, rad on placement)",
        "mean steps to fall",
    );
    strider_plot::line_chart(&out.join("noise"), &ch, &noise)?;
    let mut ch = Chart::new(
        format!(
            "closed-loop spectral radius along the family, {} (< 1 stable)",
            r.model
        ),
        "speed (m/s)",
        "largest |eigenvalue| off the neutral 1s",
    );
    ch.log_y = true;
    strider_plot::line_chart(&out.join("eigen_vs_speed"), &ch, &spectrum)?;
    let rp = out.join("report.md");
    std::fs::write(&rp, report_md(r)).with_context(|| format!("writing {}", rp.display()))?;
    Ok(())
}

/// The report as Markdown.
pub fn report_md(r: &CompareReport) -> String {
    let s = &r.spec;
    let c = &r.cycle;
    let mut md = format!(
        "# Controller comparison: the {} walker{}\n\nParameters: `{}`\n\nReference cycle u* = {:?}, phi_hip_dot* = {} rad/s: speed {:.3} m/s, step time {:.3} s, step width {:.3} m, open-loop lambda = {:.3}, mid-stance phi_splay_dot {:.2e} rad/s, residual {:.1e}.\n\n",
        r.model,
        if s.symmetry_at_reference {
            " (symmetry controllers aimed at the reference cycle's mid-stance rate)"
        } else {
            ""
        },
        r.parameters, c.u_star, s.hip_rate, c.speed, c.step_time, c.step_width, c.lambda[0], c.midstance_splay_rate, c.residual
    );
    md.push_str(&format!(
        "- Region: {g}x{g} initial (d phi_hip_dot, d phi_splay_dot) in [-{}, {}] x [-{}, {}] rad/s, {} steps; settles = walks and max |x_M - x_(M-1)| < 1e-6. Mismatch: the controllers' model has g x {}.\n- Push: sideways velocity impulse in step 1 at {} phases, {} steps after; worst..best phase.\n- Range: {} cycles (phi_hip_dot* in [{:.3}, {:.3}], u2 in [{:.3}, {:.3}]) from d phi_splay_dot = {}, {} steps, designs at the reference.\n- Noise: sigma on both rates and both placement angles, {} seeded runs of at most {} steps.\n- Sweeps at rtol 1e-8; {:.0} s.\n\n",
        s.region_range[0], s.region_range[0], s.region_range[1], s.region_range[1], s.region_steps, s.mismatch_gravity,
        s.push_phases.len(), s.push_steps,
        s.family_hip_rates.len() * s.family_u2s.len(), s.family_hip_rates[0], s.family_hip_rates.last().unwrap_or(&0.0), s.family_u2s[0], s.family_u2s.last().unwrap_or(&0.0), s.family_perturb, s.family_steps,
        s.noise_runs, s.noise_steps, r.seconds, g = s.region_grid
    ));
    let levels: Vec<String> = r.rows[0]
        .noise
        .iter()
        .map(|l| format!("sigma={}", l.sigma))
        .collect();
    md.push_str(&format!(
        "| controller | region settled | region, mismatch | push out m/s | push in m/s | range settled / cycles | mean steps {} |\n|---|---|---|---|---|---|{}\n",
        levels.join(" | "),
        "---|".repeat(levels.len())
    ));
    for row in &r.rows {
        let (ow, ob) = ControllerRow::worst_best(&row.push_outward);
        let (iw, ib) = ControllerRow::worst_best(&row.push_inward);
        let means: Vec<String> = row
            .noise
            .iter()
            .map(|l| format!("{:.1}", l.mean_steps))
            .collect();
        md.push_str(&format!(
            "| {} | {:.1}% | {:.1}% | {ow:.3}..{ob:.3} | {iw:.3}..{ib:.3} | {}/{} | {} |\n",
            row.controller,
            100.0 * row.region_settled,
            100.0 * row.region_settled_mismatch,
            row.family_settled,
            row.family_existing,
            means.join(" | ")
        ));
    }
    let sym = &r.symmetry;
    md.push_str(&format!(
        "\n## Mid-stance symmetry\n\nOver the {} cycles of the range, the largest |phi_splay_dot| at mid-stance is {:.2e} rad/s ({:.2e} of the cycle's post-impact splay rate): {}.\n",
        sym.cycles,
        sym.max_midstance_splay_rate,
        sym.max_relative,
        if sym.symmetric {
            "every cycle is symmetric at mid-stance, as the symmetry controllers assume"
        } else {
            "the cycles are not symmetric at mid-stance, so a controller aiming at phi_splay_dot = 0 there steers off every cycle"
        }
    ));
    md.push_str("\n## Designs\n\n");
    for d in &r.designs {
        let ev: Vec<String> = d
            .closed_loop_eigenvalues
            .iter()
            .map(|e| format!("{:.4}{:+.4}i", e[0], e[1]))
            .collect();
        md.push_str(&format!(
            "- {} (controllable dimension {}, |K| = {:.3}{}): closed-loop eigenvalues {}\n",
            d.method,
            d.controllable_dim,
            d.gain_norm,
            if d.method == "pole" {
                format!(", placement error {:.1e}", d.placement_error)
            } else {
                String::new()
            },
            ev.join(", ")
        ));
    }
    md.push_str("\n## Figures\n\n");
    for row in &r.rows {
        let n = &row.controller;
        md.push_str(&format!(
            "![region {n}](region_{n}.png)\n![range {n}](family_{n}.png)\n"
        ));
    }
    for f in ["push_vs_phase", "noise", "eigen_vs_speed"] {
        md.push_str(&format!("![{f}]({f}.png)\n"));
    }
    md
}

// ---------------------------------------------------------------- turn

/// Which controller keeps the walker balanced through a turn.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurnController {
    /// Model-predictive symmetry controller (sees the yaw).
    Symmetry,
    /// The linear symmetry rule.
    SymmetryLinear,
}

/// `strider simple turn`.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct TurnArgs {
    /// Heading change (degrees, > 0 turns left).
    #[arg(long, default_value_t = 90.0, allow_hyphen_values = true)]
    pub angle: f64,
    /// Steps the turn is spread over.
    #[arg(long, default_value_t = 8)]
    pub turn_steps: usize,
    /// Straight steps before the turn.
    #[arg(long, default_value_t = 4)]
    pub before: usize,
    /// Straight steps after the turn.
    #[arg(long, default_value_t = 30)]
    pub after: usize,
    /// The balancing controller.
    #[arg(long, value_enum, default_value_t = TurnController::Symmetry)]
    pub controller: TurnController,
    /// Instead of a turn: the circle gaits turning these yaws per step (rad, comma-separated).
    #[arg(long, value_parser = parse_yaws, allow_hyphen_values = true)]
    pub circle: Option<Yaws>,
    /// Write the steps, the hip path (JSON) and its figure to this folder.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// A comma-separated list of yaws per step (a newtype: clap reads `Option<Vec<_>>` as repeats).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Yaws(pub Vec<f64>);

fn parse_yaws(s: &str) -> Result<Yaws, String> {
    parse_list(s).map(Yaws)
}

/// The straight cycle the turn and the stand start from (the documented reference).
fn reference() -> anyhow::Result<(SimpleWalker, LimitCycle)> {
    let w = SimpleWalker::default();
    let c = find_cycle(
        &w,
        [-0.3, 0.05],
        SpeedSpec::HipRate(1.2),
        &CycleOptions::default(),
    )?;
    Ok((w, c))
}

/// Runs `strider simple turn`.
pub fn run_turn(a: &TurnArgs) -> anyhow::Result<()> {
    let (w, c) = reference()?;
    if let Some(yaws) = &a.circle {
        if yaws.0.len() > 200 {
            return Err(UsageError(format!(
                "invalid --circle: {} yaws, expected at most 200",
                yaws.0.len()
            ))
            .into());
        }
        let pb = bar(yaws.0.len(), "circle gaits");
        let gaits: Vec<_> = yaws
            .0
            .iter()
            .map(|&y| {
                pb.inc(1);
                circle_gait(&w, [-0.3, 0.05], y, 1.2, &CycleOptions::default())
            })
            .collect::<Result<_, _>>()?;
        pb.finish_and_clear();
        if a.json {
            print_json(&gaits)?;
        } else {
            println!("yaw/step (rad)  radius left, right (m)  speed (m/s)  step times (s)  two-step lambda  mid-stance phi_splay_dot (rad/s)");
            for g in &gaits {
                println!(
                    "{:>14.4}  {:>10.4} {:>10.4}  {:>11.4}  {:.4} {:.4}  {:>15.4}  {:+.4} {:+.4}",
                    g.yaw_per_step,
                    g.foot_radii[0],
                    g.foot_radii[1],
                    g.speed,
                    g.step_times[0],
                    g.step_times[1],
                    g.lambda.0,
                    g.midstance_splay_rates[0],
                    g.midstance_splay_rates[1]
                );
            }
        }
        return Ok(());
    }
    let tw = TurningWalker { walker: w };
    let mut ctrl: Box<dyn Controller<4>> = match a.controller {
        TurnController::Symmetry => Box::new(Symmetry::predictive(
            tw,
            c.u_star[0],
            strider_control::sweep::sweep_stride_options(),
        )),
        TurnController::SymmetryLinear => {
            Box::new(Symmetry::linear(tw, c.u_star[0], DEFAULT_LINEAR_GAIN))
        }
    };
    let spec = TurnSpec {
        angle: a.angle.to_radians(),
        turn_steps: a.turn_steps,
        before: a.before,
        after: a.after,
    };
    let r =
        controlled_turn(&tw, &c, ctrl.as_mut(), &spec, a.out.as_ref().map(|_| 0.02)).map_err(ce)?;
    if let Some(d) = &a.out {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
        write_json(&d.join("turn.json"), &r)?;
        let feet: Vec<(f64, f64)> = r
            .steps
            .iter()
            .map(|s| (s.stance_foot[0], s.stance_foot[1]))
            .collect();
        let mut ch = Chart::new(
            format!(
                "a {:.0} degree turn in {} steps ({})",
                a.angle,
                a.turn_steps,
                ctrl.name()
            ),
            "x (m)",
            "y (m)",
        );
        ch.equal_aspect = true;
        ch.size = (900, 900);
        strider_plot::line_chart(
            &d.join("turn"),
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
    }
    if a.json {
        let mut v = serde_json::to_value(&r)?;
        v["hip_path"] = serde_json::Value::Null;
        print_json(&v)?;
    } else {
        println!(
            "{} steps ({} controller): {}",
            r.steps.len(),
            ctrl.name(),
            r.outcome
                .fell
                .as_ref()
                .map_or("walked every step".to_string(), |f| format!(
                    "fell in step {}: {}",
                    f.step, f.description
                ))
        );
        println!(
            "heading turned {:.6} deg; travel direction {:.6} -> {:.6} deg (error {:+.2e} deg)",
            r.heading_change.to_degrees(),
            r.travel_before.to_degrees(),
            r.travel_after.to_degrees(),
            r.travel_error.to_degrees()
        );
        if let Some(d) = &a.out {
            println!("wrote {}/turn.json, turn.png, turn.svg", d.display());
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- stand

/// `strider simple stand`.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct StandArgs {
    /// Push-off factor of the slowing steps, in (0, 1).
    #[arg(long, default_value_t = 0.9, allow_hyphen_values = true)]
    pub push_off_factor: f64,
    /// Most slowing steps.
    #[arg(long, default_value_t = 40)]
    pub max_steps: usize,
    /// How long to follow the standing walker (s).
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub hold: f64,
    /// Write stand.json and the figure stand (hip speed and tilt after the capture) here.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `strider simple stand`: the slowest gait of the reference family and a controlled
/// slow-down from the reference cycle to standing.
pub fn run_stand(a: &StandArgs) -> anyhow::Result<()> {
    let (w, c) = reference()?;
    let slow = slowest_gait(&w, c.u_star, c.x_star[1], 1e-7, &CycleOptions::default())?;
    let r = slow_down_to_standing(
        &w,
        &c,
        &StandSpec {
            push_off_factor: a.push_off_factor,
            max_steps: a.max_steps,
            hold: a.hold,
        },
    )
    .map_err(ce)?;
    if let Some(d) = &a.out {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
        write_json(
            &d.join("stand.json"),
            &serde_json::json!({"slowest_gait": slow, "slow_down": r}),
        )?;
        let mut ch = Chart::new(
            format!(
                "standing over one foot after the capture step ({} slowing steps at push-off x {})",
                r.slow_steps.len(),
                a.push_off_factor
            ),
            "time since the capture impact (s)",
            "hip speed (m/s) / leg tilt (rad)",
        );
        ch.log_y = true;
        strider_plot::line_chart(
            &d.join("stand"),
            &ch,
            &[
                Series::new(
                    "hip speed",
                    r.standing
                        .iter()
                        .map(|s| (s.t, s.speed.max(1e-12)))
                        .collect(),
                    Style::Line,
                ),
                Series::new(
                    "leg tilt",
                    r.standing
                        .iter()
                        .map(|s| (s.t, s.tilt.max(1e-12)))
                        .collect(),
                    Style::Dashed,
                ),
            ],
        )?;
    }
    if a.json {
        let mut v = serde_json::json!({"slowest_gait": slow, "slow_down": r});
        v["slow_down"]["standing"] = serde_json::Value::Null;
        v["slowest_gait"]["cycle"]["eigenvalues"] =
            serde_json::json!(complex_pairs(&slow.cycle.eig));
        print_json(&v)?;
    } else {
        let g = &slow.cycle;
        println!(
            "slowest gait of u* = {:?}: phi_hip_dot* = {:.7} rad/s (none at {:.7}: {}), speed {:.4} m/s, step time {:.3} s, lambda {:.4e}, phi_hip_dot at mid-stance {:.2e} rad/s (bound {:.5} rad/s)",
            g.u_star, g.x_star[1], slow.no_cycle_below, slow.why, g.speed, g.step_time, g.lambda.0, slow.midstance_hip_rate, slow.estimate
        );
        println!(
            "slow-down at push-off factor {}: {} steps, energy {:.4} -> {:.4} J",
            a.push_off_factor,
            r.slow_steps.len(),
            r.slow_steps.first().map_or(f64::NAN, |s| s.energy),
            r.slow_steps.last().map_or(f64::NAN, |s| s.energy)
        );
        println!(
            "capture step u = ({:+.6}, {:+.6}) rad, push-off {:.5} m/s: the hip comes to rest over the foot (min speed {:.2e} m/s) and stays within 1 cm/s and 0.05 rad for {:.2} s of {} s",
            r.capture.placement[0], r.capture.placement[1], r.capture.pushoff_rate, r.min_speed, r.time_still, a.hold
        );
    }
    Ok(())
}

// ---------------------------------------------------------------- vary

/// `strider simple vary`: one model parameter swept, a cycle per value.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct VaryArgs {
    #[command(flatten)]
    pub cycle: CycleArgs,
    #[command(flatten)]
    pub model: ModelArgs,
    /// The parameter: a model flag's name without dashes (foot-mass, reach, knee-flexion,
    /// thigh-fraction, radius-x, radius-y, torso-mass, torso-height, torso-gyration,
    /// upright-frequency, upright-damping).
    #[arg(long)]
    pub param: String,
    /// Its values: VALUE or FROM:TO:COUNT (at most 200).
    #[arg(long, value_parser = crate::args::parse_values, allow_hyphen_values = true)]
    pub values: crate::args::Values,
    /// Write vary.csv and the figures vary_lambda / vary_midstance here.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// One value of a parameter sweep.
#[derive(Clone, Debug, serde::Serialize)]
pub struct VaryRow {
    /// The parameter's value.
    pub value: f64,
    /// The cycle's numbers, or why there is none.
    pub cycle: Result<serde_json::Value, String>,
}

fn set_param(m: &mut ModelArgs, name: &str, v: f64) -> anyhow::Result<()> {
    let slot = match name {
        "foot-mass" => &mut m.foot_mass,
        "reach" => &mut m.reach,
        "knee-flexion" => &mut m.knee_flexion,
        "thigh-fraction" => &mut m.thigh_fraction,
        "radius-x" => &mut m.radius_x,
        "radius-y" => &mut m.radius_y,
        "torso-mass" => &mut m.torso_mass,
        "torso-height" => &mut m.torso_height,
        "torso-gyration" => &mut m.torso_gyration,
        "upright-frequency" => &mut m.upright_frequency,
        "upright-damping" => &mut m.upright_damping,
        other => {
            return Err(UsageError(format!(
                "invalid --param {other:?}: expected one of foot-mass, reach, knee-flexion, thigh-fraction, radius-x, radius-y, torso-mass, torso-height, torso-gyration, upright-frequency, upright-damping"
            ))
            .into())
        }
    };
    *slot = Some(v);
    Ok(())
}

/// Runs `strider simple vary`.
pub fn run_vary(a: &VaryArgs) -> anyhow::Result<()> {
    if a.values.0.len() > 200 {
        return Err(UsageError(format!(
            "invalid --values: {} values, expected at most 200",
            a.values.0.len()
        ))
        .into());
    }
    let base = a.cycle.walker();
    let mut rows = Vec::new();
    let pb = bar(a.values.0.len(), &format!("vary {}", a.param));
    for &v in &a.values.0 {
        pb.inc(1);
        let mut m = a.model.clone();
        set_param(&mut m, &a.param, v)?;
        let model = m.build(&base)?;
        let cycle = with_model!(&model, w => {
            find_cycle(w, w.input(a.cycle.u(), 0.0), a.cycle.spec(), &CycleOptions::default())
                .map(|c| cycle_json(w, &c))
                .map_err(|e| e.to_string())
        });
        rows.push(VaryRow { value: v, cycle });
    }
    pb.finish_and_clear();
    let get = |r: &VaryRow, k: &str, i: Option<usize>| -> f64 {
        r.cycle.as_ref().ok().map_or(f64::NAN, |c| {
            let x = &c[k];
            match i {
                Some(i) => x[i].as_f64().unwrap_or(f64::NAN),
                None => x.as_f64().unwrap_or(f64::NAN),
            }
        })
    };
    if let Some(d) = &a.out {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
        let mut csv = format!(
            "{},lambda_re,lambda_im,speed,step_time,step_width,midstance_splay_rate,residual,error\n",
            a.param
        );
        for r in &rows {
            csv.push_str(&format!(
                "{},{},{},{},{},{},{},{},{}\n",
                r.value,
                get(r, "lambda", Some(0)),
                get(r, "lambda", Some(1)),
                get(r, "speed", None),
                get(r, "step_time", None),
                get(r, "step_width", None),
                get(r, "midstance_splay_rate", None),
                get(r, "residual", None),
                r.cycle
                    .as_ref()
                    .err()
                    .map_or(String::new(), |e| format!("\"{}\"", e.replace('"', "'")))
            ));
        }
        std::fs::write(d.join("vary.csv"), csv).context("writing vary.csv")?;
        let model_name = a
            .model
            .model
            .and_then(|k| k.to_possible_value())
            .map_or("point".to_string(), |p| p.get_name().to_string());
        let pts = |f: &dyn Fn(&VaryRow) -> f64| -> Vec<(f64, f64)> {
            rows.iter().map(|r| (r.value, f(r))).collect()
        };
        let ch = Chart::new(
            format!("{model_name}: lateral eigenvalue and speed vs {}", a.param),
            a.param.as_str(),
            "lambda (real part) / speed (m/s)",
        );
        strider_plot::line_chart(
            &d.join("vary_lambda"),
            &ch,
            &[
                Series::new(
                    "lambda",
                    pts(&|r| get(r, "lambda", Some(0))),
                    Style::LineMarkers,
                ),
                Series::new(
                    "speed (m/s)",
                    pts(&|r| get(r, "speed", None)),
                    Style::Dashed,
                ),
            ],
        )?;
        let ch = Chart::new(
            format!("{model_name}: mid-stance phi_splay_dot vs {}", a.param),
            a.param.as_str(),
            "phi_splay_dot at mid-stance (rad/s)",
        );
        strider_plot::line_chart(
            &d.join("vary_midstance"),
            &ch,
            &[Series::new(
                "mid-stance phi_splay_dot",
                pts(&|r| get(r, "midstance_splay_rate", None)),
                Style::LineMarkers,
            )],
        )?;
    }
    if a.json {
        print_json(&rows)?;
    } else {
        println!(
            "{:>12}  {:>12}  {:>8}  {:>9}  {:>12}  {:>9}",
            a.param, "lambda", "speed", "step time", "mid phi_s_dot", "residual"
        );
        for r in &rows {
            match &r.cycle {
                Ok(_) => println!(
                    "{:>12.5}  {:>12.5}  {:>8.4}  {:>9.4}  {:>+12.3e}  {:>9.1e}",
                    r.value,
                    get(r, "lambda", Some(0)),
                    get(r, "speed", None),
                    get(r, "step_time", None),
                    get(r, "midstance_splay_rate", None),
                    get(r, "residual", None)
                ),
                Err(e) => println!("{:>12.5}  no cycle: {e}", r.value),
            }
        }
    }
    Ok(())
}
