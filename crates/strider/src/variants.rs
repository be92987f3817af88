//! The thesis' §4.2 variants of the very simple walker: `strider simple cycle --model NAME`,
//! `simple vary`, `simple turn` and `simple stand` (the comparison, `simple compare --model
//! NAME`, lives with the point walker's in `simple.rs`). Each command turns its flags into a
//! library spec, makes one call and renders the result.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use strider_control::stand::{stand_study, StandSpec, StandStudy, StandStudySpec};
use strider_control::turn::{
    circle_gaits, turn_study, CircleSpec, TurnController, TurnReport, TurnSpec, TurnStudySpec,
    TURN_SAMPLE_DT,
};
use strider_simple::{
    vary, with_walker, CycleOptions, LimitCycle, ModelKind, ModelParam, ModelSpec, SimpleError,
    TorsoRule, VaryRow, VarySpec, Walker, MAX_VARY_VALUES,
};

use crate::args::{parse_list, parse_values, CycleArgs, Values};
use crate::output::{bar, create_dir, print_json, usage, write_json, write_text};

/// Which variant of the very simple walker (the library's [`ModelKind`]).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelArg {
    /// Today's walker: point mass on massless legs with point feet (ch. 3).
    Point,
    /// Point-mass feet on a swing leg driven along a virtual constraint (4.2.1).
    MassiveFeet,
    /// Rolling torus feet, radii r_x (sagittal) and r_y (lateral) (4.2.2).
    ArcFeet,
    /// Massive feet with a passive swing knee that locks at full extension on knee strike
    /// (4.2.4).
    Kneed,
    /// A torso on the hip kept upright by a hip PD (4.2.5).
    Torso,
}

impl ModelArg {
    /// The library's kind.
    pub fn kind(self) -> ModelKind {
        match self {
            ModelArg::Point => ModelKind::Point,
            ModelArg::MassiveFeet => ModelKind::MassiveFeet,
            ModelArg::ArcFeet => ModelKind::ArcFeet,
            ModelArg::Kneed => ModelKind::Kneed,
            ModelArg::Torso => ModelKind::Torso,
        }
    }
}

/// The variant and its parameters (defaults in brackets; each applies to the models named).
#[derive(Args, Debug, Clone, Default, serde::Serialize)]
pub struct ModelArgs {
    /// The walker variant.
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Foot mass m_f (kg) [0.05 of the hip mass] (massive-feet, kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub foot_mass: Option<f64>,
    /// Fraction of |u1| past mid-stance at which the swing leg arrives [0.8] (massive-feet,
    /// kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub reach: Option<f64>,
    /// Peak swing-knee flexion (rad) of a prescribed knee profile [0: a straight swing leg]
    /// (massive-feet).
    #[arg(long, allow_hyphen_values = true)]
    pub knee_flexion: Option<f64>,
    /// Thigh length over leg length [0.5] (massive-feet with a knee profile, kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub thigh_fraction: Option<f64>,
    /// Rotational stiffness of the passive knee (N m/rad) [0: free] (kneed).
    #[arg(long, allow_hyphen_values = true)]
    pub knee_stiffness: Option<f64>,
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
    /// What the hip torque holds the torso to: pd (the vertical) or bisect (the bisector of
    /// the two legs, Wisse's rule) [pd] (torso).
    #[arg(long, value_enum)]
    pub torso_rule: Option<TorsoRuleArg>,
}

/// What the hip torque holds the torso to (the library's [`TorsoRule`]).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorsoRuleArg {
    /// The vertical (upright PD).
    Pd,
    /// The bisector of the two legs (the classic bisecting-angle rule).
    Bisect,
}

impl TorsoRuleArg {
    fn rule(self) -> TorsoRule {
        match self {
            TorsoRuleArg::Pd => TorsoRule::Pd,
            TorsoRuleArg::Bisect => TorsoRule::Bisect,
        }
    }
}

impl ModelArgs {
    /// The library spec these flags describe (the point walker without `--model`).
    pub fn spec(&self) -> ModelSpec {
        ModelSpec {
            model: self.model.map_or(ModelKind::Point, ModelArg::kind),
            foot_mass: self.foot_mass,
            reach: self.reach,
            knee_flexion: self.knee_flexion,
            thigh_fraction: self.thigh_fraction,
            knee_stiffness: self.knee_stiffness,
            radius_x: self.radius_x,
            radius_y: self.radius_y,
            torso_mass: self.torso_mass,
            torso_height: self.torso_height,
            torso_gyration: self.torso_gyration,
            upright_frequency: self.upright_frequency,
            upright_damping: self.upright_damping,
            torso_rule: self.torso_rule.map(TorsoRuleArg::rule),
        }
    }
}

/// The library's error for a parameter of another model, as a usage error naming the flag.
pub fn flag_error(e: SimpleError) -> anyhow::Error {
    match e {
        SimpleError::NotApplicable { name, model } => {
            usage(format!("--{name} does not apply to --model {model}"))
        }
        e => e.into(),
    }
}

/// The cycle as JSON: the point walker's keys (`crate::output::cycle_json`) plus the model,
/// its parameters, its state names, the pre-impact state and its own numbers.
pub fn cycle_json<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    c: &LimitCycle<N, M>,
) -> serde_json::Value {
    let mut v = crate::output::cycle_json(c);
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
    let m = model.spec().build(&cycle.walker()).map_err(flag_error)?;
    with_walker!(&m, w => {
        let u = w.input(cycle.u(), 0.0);
        let c = strider_simple::find_cycle(w, u, cycle.spec(), &CycleOptions::default())?;
        if json {
            print_json(&cycle_json(w, &c))?;
        } else {
            print_variant_cycle(w, &c);
        }
    });
    Ok(())
}

// ---------------------------------------------------------------- vary

/// A model parameter (the library's [`ModelParam`]).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParamArg {
    /// Foot mass m_f (kg).
    FootMass,
    /// Fraction of |u1| past mid-stance at which the swing leg arrives.
    Reach,
    /// Peak swing-knee flexion (rad).
    KneeFlexion,
    /// Thigh length over leg length.
    ThighFraction,
    /// Rotational stiffness of the passive knee (N m/rad).
    KneeStiffness,
    /// Sagittal sole radius r_x (m).
    RadiusX,
    /// Lateral sole radius r_y (m).
    RadiusY,
    /// Torso mass (kg).
    TorsoMass,
    /// Height of the torso's centre of mass above the hip (m).
    TorsoHeight,
    /// Torso radius of gyration (m).
    TorsoGyration,
    /// Natural frequency of the upright PD (rad/s).
    UprightFrequency,
    /// Damping ratio of the upright PD.
    UprightDamping,
}

impl ParamArg {
    fn param(self) -> ModelParam {
        use ModelParam as P;
        match self {
            ParamArg::FootMass => P::FootMass,
            ParamArg::Reach => P::Reach,
            ParamArg::KneeFlexion => P::KneeFlexion,
            ParamArg::ThighFraction => P::ThighFraction,
            ParamArg::KneeStiffness => P::KneeStiffness,
            ParamArg::RadiusX => P::RadiusX,
            ParamArg::RadiusY => P::RadiusY,
            ParamArg::TorsoMass => P::TorsoMass,
            ParamArg::TorsoHeight => P::TorsoHeight,
            ParamArg::TorsoGyration => P::TorsoGyration,
            ParamArg::UprightFrequency => P::UprightFrequency,
            ParamArg::UprightDamping => P::UprightDamping,
        }
    }
}

/// `strider simple vary`: one model parameter swept, a cycle per value.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct VaryArgs {
    #[command(flatten)]
    pub cycle: CycleArgs,
    #[command(flatten)]
    pub model: ModelArgs,
    /// The parameter (a model flag's name without dashes).
    #[arg(long, value_enum)]
    pub param: ParamArg,
    /// Its values: VALUE or FROM:TO:COUNT (at most 200).
    #[arg(long, value_parser = parse_values, allow_hyphen_values = true)]
    pub values: Values,
    /// Write vary.csv and the figures vary_lambda / vary_midstance here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `strider simple vary`.
pub fn run_vary(a: &VaryArgs) -> anyhow::Result<()> {
    let spec = VarySpec {
        walker: a.cycle.walker(),
        model: a.model.spec(),
        placement: a.cycle.u(),
        speed: a.cycle.spec(),
        param: a.param.param(),
        values: a.values.0.clone(),
    };
    let pb = bar(spec.values.len().min(MAX_VARY_VALUES), spec.param.name());
    let rows = vary(&spec, &|done, _| pb.set_position(done as u64)).map_err(flag_error)?;
    pb.finish_and_clear();
    if let Some(d) = &a.out {
        create_dir(d)?;
        write_text(&d.join("vary.csv"), vary_csv(spec.param.name(), &rows))?;
        crate::figures::vary_figures(d, spec.model.model.name(), spec.param.name(), &rows)?;
    }
    if a.json {
        return print_json(&rows);
    }
    println!(
        "{:>12}  {:>12}  {:>8}  {:>9}  {:>12}  {:>9}",
        spec.param.name(),
        "lambda",
        "speed",
        "step time",
        "mid phi_s_dot",
        "residual"
    );
    for r in &rows {
        match &r.cycle {
            Ok(c) => println!(
                "{:>12.5}  {:>12.5}  {:>8.4}  {:>9.4}  {:>+12.3e}  {:>9.1e}",
                r.value, c.lambda[0], c.speed, c.step_time, c.midstance_splay_rate, c.residual
            ),
            Err(e) => println!("{:>12.5}  no cycle: {e}", r.value),
        }
    }
    Ok(())
}

/// The sweep as CSV (NaN and the reason where a value has no cycle).
fn vary_csv(param: &str, rows: &[VaryRow]) -> String {
    let mut csv = format!(
        "{param},lambda_re,lambda_im,speed,step_time,step_width,midstance_splay_rate,residual,error\n"
    );
    for r in rows {
        let line = match &r.cycle {
            Ok(c) => format!(
                "{},{},{},{},{},{},{},{},",
                r.value,
                c.lambda[0],
                c.lambda[1],
                c.speed,
                c.step_time,
                c.step_width,
                c.midstance_splay_rate,
                c.residual
            ),
            Err(e) => format!(
                "{},NaN,NaN,NaN,NaN,NaN,NaN,NaN,\"{}\"",
                r.value,
                e.replace('"', "'")
            ),
        };
        csv.push_str(&line);
        csv.push('\n');
    }
    csv
}

// ---------------------------------------------------------------- turn

/// The balancing controller of a turn (the library's [`TurnController`]).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurnControllerArg {
    /// Model-predictive symmetry controller (sees the yaw).
    Symmetry,
    /// The linear symmetry rule.
    SymmetryLinear,
}

/// `strider simple turn`.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct TurnArgs {
    /// Heading change (degrees, > 0 turns left).
    #[arg(long, default_value_t = TurnSpec::default().angle.to_degrees(), allow_hyphen_values = true)]
    pub angle: f64,
    /// Steps the turn is spread over.
    #[arg(long, default_value_t = TurnSpec::default().turn_steps)]
    pub turn_steps: usize,
    /// Straight steps before the turn.
    #[arg(long, default_value_t = TurnSpec::default().before)]
    pub before: usize,
    /// Straight steps after the turn.
    #[arg(long, default_value_t = TurnSpec::default().after)]
    pub after: usize,
    /// The balancing controller.
    #[arg(long, value_enum, default_value_t = TurnControllerArg::Symmetry)]
    pub controller: TurnControllerArg,
    /// Instead of a turn: the circle gaits turning these yaws per step (rad, comma-separated).
    #[arg(long, value_parser = parse_yaws, allow_hyphen_values = true)]
    pub circle: Option<Yaws>,
    /// Write the steps, the hip path (JSON) and its figure to this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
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

/// Runs `strider simple turn`.
pub fn run_turn(a: &TurnArgs) -> anyhow::Result<()> {
    if let Some(yaws) = &a.circle {
        return run_circle(&yaws.0, a.json);
    }
    let spec = TurnStudySpec {
        turn: TurnSpec {
            angle: a.angle.to_radians(),
            turn_steps: a.turn_steps,
            before: a.before,
            after: a.after,
        },
        controller: match a.controller {
            TurnControllerArg::Symmetry => TurnController::Symmetry,
            TurnControllerArg::SymmetryLinear => TurnController::SymmetryLinear,
        },
        sample_dt: a.out.as_ref().map(|_| TURN_SAMPLE_DT),
        ..Default::default()
    };
    let r = turn_study(&spec)?;
    if let Some(d) = &a.out {
        create_dir(d)?;
        write_json(&d.join("turn.json"), &r)?;
        crate::figures::turn_figure(&d.join("turn"), &r)?;
    }
    if a.json {
        let mut v = serde_json::to_value(&r)?;
        v["hip_path"] = serde_json::Value::Null;
        return print_json(&v);
    }
    print_turn(&r);
    if let Some(d) = &a.out {
        println!("wrote {}/turn.json, turn.png, turn.svg", d.display());
    }
    Ok(())
}

fn print_turn(r: &TurnReport) {
    println!(
        "{} steps ({} controller): {}",
        r.steps.len(),
        r.controller,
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
}

/// `strider simple turn --circle YAWS`: the circle gaits about the reference cycle.
fn run_circle(yaws: &[f64], json: bool) -> anyhow::Result<()> {
    let spec = CircleSpec::about_reference(yaws.to_vec());
    let pb = bar(yaws.len(), "circle gaits");
    let gaits = circle_gaits(&spec, &|done, _| pb.set_position(done as u64))?;
    pb.finish_and_clear();
    if json {
        return print_json(&gaits);
    }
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
    Ok(())
}

// ---------------------------------------------------------------- stand

/// `strider simple stand`.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct StandArgs {
    /// Push-off factor of the slowing steps, in (0, 1).
    #[arg(long, default_value_t = StandSpec::default().push_off_factor, allow_hyphen_values = true)]
    pub push_off_factor: f64,
    /// Most slowing steps.
    #[arg(long, default_value_t = StandSpec::default().max_steps)]
    pub max_steps: usize,
    /// How long to follow the standing walker (s).
    #[arg(long, default_value_t = StandSpec::default().hold, allow_hyphen_values = true)]
    pub hold: f64,
    /// Write stand.json and the figure stand (hip speed and tilt after the capture) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `strider simple stand`: the slowest gait of the reference family and a controlled
/// slow-down from the reference cycle to standing.
pub fn run_stand(a: &StandArgs) -> anyhow::Result<()> {
    let spec = StandStudySpec {
        stand: StandSpec {
            push_off_factor: a.push_off_factor,
            max_steps: a.max_steps,
            hold: a.hold,
        },
        ..Default::default()
    };
    let r = stand_study(&spec)?;
    if let Some(d) = &a.out {
        create_dir(d)?;
        write_json(&d.join("stand.json"), &r)?;
        crate::figures::stand_figure(&d.join("stand"), &r)?;
    }
    if a.json {
        let mut v = serde_json::to_value(&r)?;
        v["slow_down"]["standing"] = serde_json::Value::Null;
        v["slowest_gait"]["cycle"]["eigenvalues"] = strider_simple::cycle::ser_pairs(
            &r.slowest_gait.cycle.eig,
            serde_json::value::Serializer,
        )?;
        return print_json(&v);
    }
    print_stand(&r);
    Ok(())
}

fn print_stand(r: &StandStudy) {
    let (slow, s) = (&r.slowest_gait, &r.slow_down);
    let g = &slow.cycle;
    println!(
        "slowest gait of u* = {:?}: phi_hip_dot* = {:.7} rad/s (none at {:.7}: {}), speed {:.4} m/s, step time {:.3} s, lambda {:.4e}, phi_hip_dot at mid-stance {:.2e} rad/s (bound {:.5} rad/s)",
        g.u_star, g.x_star[1], slow.no_cycle_below, slow.why, g.speed, g.step_time, g.lambda.0, slow.midstance_hip_rate, slow.estimate
    );
    println!(
        "slow-down at push-off factor {}: {} steps, energy {:.4} -> {:.4} J",
        s.spec.push_off_factor,
        s.slow_steps.len(),
        s.slow_steps.first().map_or(f64::NAN, |s| s.energy),
        s.slow_steps.last().map_or(f64::NAN, |s| s.energy)
    );
    println!(
        "capture step u = ({:+.6}, {:+.6}) rad, push-off {:.5} m/s: the hip comes to rest over the foot (min speed {:.2e} m/s) and stays within 1 cm/s and 0.05 rad for {:.2} s of {} s",
        s.capture.placement[0], s.capture.placement[1], s.capture.pushoff_rate, s.min_speed, s.time_still, s.spec.hold
    );
}
