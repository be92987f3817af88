//! Flag definitions shared by several subcommands and their parsers (raw values; the
//! library validates them).

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use strider_biped::{MethodChoice, SimulationOptions};
use strider_control::study::{ControllerKind, ControllerSpec};
use strider_control::DEFAULT_LINEAR_GAIN;
use strider_simple::{PushOff, SimpleWalker, SpeedSpec};

use crate::output::usage;

/// The flags that pick one limit cycle of the very simple walker.
#[derive(Args, Debug, Clone, serde::Serialize)]
#[command(group(clap::ArgGroup::new("speed_param").required(true).args(["hip_rate", "speed"])))]
pub struct CycleArgs {
    /// Swing-leg hip angle u1 at impact (rad; < 0 puts the swing foot in front).
    #[arg(long = "hip", allow_hyphen_values = true)]
    pub hip: f64,
    /// Swing-leg splay angle u2 at impact (rad; > 0 points the leg outward).
    #[arg(long = "splay", allow_hyphen_values = true)]
    pub splay: f64,
    /// Post-impact hip rate phi_hip_dot* (rad/s): picks the member of the family.
    #[arg(long = "hip-rate", allow_hyphen_values = true)]
    pub hip_rate: Option<f64>,
    /// Mean forward speed (m/s): picks the member of the family.
    #[arg(long = "speed", allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Leg length l (m).
    #[arg(long = "leg-length", default_value_t = SimpleWalker::default().leg_length, allow_hyphen_values = true)]
    pub leg_length: f64,
    /// Gravitational acceleration g (m/s^2).
    #[arg(long = "gravity", default_value_t = SimpleWalker::default().gravity, allow_hyphen_values = true)]
    pub gravity: f64,
    /// Hip mass m (kg).
    #[arg(long = "mass", default_value_t = SimpleWalker::default().mass, allow_hyphen_values = true)]
    pub mass: f64,
    /// Foot friction coefficient: the walker falls (slips) when the ground force leaves the
    /// friction cone. Default: no slip check.
    #[arg(long, allow_hyphen_values = true)]
    pub friction: Option<f64>,
    /// General push-off: a given leg-extension rate l_dot- at impact (m/s) instead of the
    /// energy-balanced one. The energy is then a real state and the cycle is isolated; the
    /// hip rate only seeds the search.
    #[arg(long = "push-off-rate", allow_hyphen_values = true)]
    pub push_off_rate: Option<f64>,
}

impl CycleArgs {
    /// The walker these flags describe (not yet validated).
    pub fn walker(&self) -> SimpleWalker {
        SimpleWalker {
            leg_length: self.leg_length,
            gravity: self.gravity,
            mass: self.mass,
            friction: self.friction,
            push_off: self.push_off_rate.map_or(PushOff::Balanced, PushOff::Rate),
            ..Default::default()
        }
    }
    /// The foot placement `u* = (u1, u2)`.
    pub fn u(&self) -> [f64; 2] {
        [self.hip, self.splay]
    }
    /// The family member.
    pub fn spec(&self) -> SpeedSpec {
        match (self.hip_rate, self.speed) {
            (Some(hd), _) => SpeedSpec::HipRate(hd),
            (None, Some(v)) => SpeedSpec::Speed(v),
            (None, None) => unreachable!("clap requires one of --hip-rate, --speed"),
        }
    }
}

/// Parses "a,b" into two numbers.
pub fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 2 {
        return Err(format!("expected two comma-separated numbers, got {s:?}"));
    }
    let a = parts[0]
        .trim()
        .parse::<f64>()
        .map_err(|e| format!("{:?}: {e}", parts[0]))?;
    let b = parts[1]
        .trim()
        .parse::<f64>()
        .map_err(|e| format!("{:?}: {e}", parts[1]))?;
    Ok((a, b))
}

/// Parses a comma-separated list of numbers.
pub fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}")))
        .collect()
}

/// Parses "from:to:count" into `count` evenly spaced values (or a single number).
pub fn parse_range(s: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(':').collect();
    match parts.len() {
        1 => Ok(vec![parts[0]
            .trim()
            .parse::<f64>()
            .map_err(|e| format!("{s:?}: {e}"))?]),
        3 => {
            let a: f64 = parts[0].trim().parse().map_err(|e| format!("{s:?}: {e}"))?;
            let b: f64 = parts[1].trim().parse().map_err(|e| format!("{s:?}: {e}"))?;
            let n: usize = parts[2].trim().parse().map_err(|e| format!("{s:?}: {e}"))?;
            let max = strider_numerics::limits::MAX_CELLS;
            if n == 0 || n > max {
                return Err(format!("{s:?}: COUNT = {n}; accepted: 1 ..= {max}"));
            }
            if n == 1 {
                return Ok(vec![a]);
            }
            Ok((0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect())
        }
        _ => Err(format!("expected VALUE or FROM:TO:COUNT, got {s:?}")),
    }
}

/// Two numbers `A,B` as a flag value (shown as its default by `--help`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Pair(pub (f64, f64));

impl std::fmt::Display for Pair {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.0 .0, self.0 .1)
    }
}

impl std::str::FromStr for Pair {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        parse_pair(s).map(Pair)
    }
}

/// A list of values given as `VALUE` or `FROM:TO:COUNT` (one flag value, many numbers).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Values(pub Vec<f64>);

/// Parses [`Values`].
pub fn parse_values(s: &str) -> Result<Values, String> {
    parse_range(s).map(Values)
}

/// A comma-separated list of poles `(re, im)`, real (`0.1`) or complex (`0.1+0.2i`, given with
/// its conjugate); a newtype because clap reads `Option<Vec<_>>` as repeats.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Poles(pub Vec<(f64, f64)>);

/// Parses [`Poles`].
pub fn parse_poles(s: &str) -> Result<Poles, String> {
    s.split(',')
        .map(|t| parse_complex(t.trim()))
        .collect::<Result<_, _>>()
        .map(Poles)
}

/// Parses `a`, `a+bi` or `a-bi` (also with `j`), e.g. `0.1+0.2i`.
fn parse_complex(t: &str) -> Result<(f64, f64), String> {
    let bad = |e: &dyn std::fmt::Display| format!("{t:?}: {e} (expected a real pole or re+imi)");
    let Some(body) = t.strip_suffix(['i', 'j']) else {
        return t.parse::<f64>().map(|r| (r, 0.0)).map_err(|e| bad(&e));
    };
    // The sign that starts the imaginary part: the last + or - not leading and not an exponent's.
    let b = body.as_bytes();
    let split = (1..b.len())
        .rev()
        .find(|&k| (b[k] == b'+' || b[k] == b'-') && !matches!(b[k - 1], b'e' | b'E'))
        .ok_or_else(|| bad(&"no imaginary part"))?;
    let re = body[..split].parse::<f64>().map_err(|e| bad(&e))?;
    let im_s = &body[split..];
    let im = match im_s {
        "+" => 1.0,
        "-" => -1.0,
        _ => im_s.parse::<f64>().map_err(|e| bad(&e))?,
    };
    Ok((re, im))
}

/// Which controller of the simple walker.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerArg {
    /// u = u* always.
    Open,
    /// Pole placement about the design cycle.
    Pole,
    /// Discrete LQR about the design cycle.
    Lqr,
    /// Model-predictive symmetry controller (next mid-stance splay rate = 0).
    Symmetry,
    /// Linear symmetry rule u2 = phi_splay + c sqrt(l/g) phi_splay_dot(mid-stance).
    SymmetryLinear,
}

impl ControllerArg {
    /// The library's kind.
    pub fn kind(self) -> ControllerKind {
        match self {
            ControllerArg::Open => ControllerKind::Open,
            ControllerArg::Pole => ControllerKind::Pole,
            ControllerArg::Lqr => ControllerKind::Lqr,
            ControllerArg::Symmetry => ControllerKind::Symmetry,
            ControllerArg::SymmetryLinear => ControllerKind::SymmetryLinear,
        }
    }
}

/// Flags that choose and tune a controller of the simple walker.
#[derive(Args, Debug, Clone, serde::Serialize)]
pub struct ControlArgs {
    /// The controller.
    #[arg(long, value_enum, default_value_t = ControllerArg::Open)]
    pub controller: ControllerArg,
    /// Poles P1,P2,P3 of the controllable part, real or complex pairs like 0.1+0.2i,0.1-0.2i
    /// (pole controller; default 0.1,0,-0.1).
    #[arg(long, value_parser = parse_poles, allow_hyphen_values = true)]
    pub poles: Option<Poles>,
    /// LQR weights Q,R (lqr controller; default 1,1).
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub lqr: Option<(f64, f64)>,
    /// Design the pole/LQR controller at this hip rate of the family instead of the
    /// walk's cycle (rad/s).
    #[arg(long, allow_hyphen_values = true)]
    pub design_hip_rate: Option<f64>,
    /// Dimensionless gain c of the linear symmetry rule.
    #[arg(long, default_value_t = DEFAULT_LINEAR_GAIN, allow_hyphen_values = true)]
    pub gain: f64,
    /// Controller's model gravity (m/s^2; default: the plant's): parameter mismatch.
    #[arg(long, allow_hyphen_values = true)]
    pub model_gravity: Option<f64>,
    /// Controller's model leg length (m; default: the plant's): parameter mismatch.
    #[arg(long, allow_hyphen_values = true)]
    pub model_leg_length: Option<f64>,
}

impl ControlArgs {
    /// The controller these flags describe.
    pub fn spec(&self) -> ControllerSpec {
        ControllerSpec {
            kind: self.controller.kind(),
            poles: self.poles.clone().map(|p| p.0),
            lqr: self.lqr,
            design_hip_rate: self.design_hip_rate,
            gain: self.gain,
            model_gravity: self.model_gravity,
            model_leg_length: self.model_leg_length,
            ..Default::default()
        }
    }
}

/// The biped's model file flag.
#[derive(Args, Debug)]
pub struct ConfigArg {
    /// Model configuration (TOML; missing fields take the defaults of the model note).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Floor model: compliant (Hunt-Crossley springs, the default), rigid (constraint,
    /// inelastic impact, Coulomb stick/slip) or hybrid (constraint normal force, compliant
    /// friction); overrides the config's `[floor] model`.
    #[arg(long, value_name = "MODEL", value_parser = parse_floor)]
    pub floor: Option<strider_contact::FloorModel>,
}

fn parse_floor(s: &str) -> Result<strider_contact::FloorModel, String> {
    s.parse()
}

impl ConfigArg {
    /// The model configuration of `--config` (the defaults without it), with `--floor`.
    pub fn config(&self) -> anyhow::Result<strider_biped::BipedConfig> {
        self.config_over(&strider_biped::BipedConfig::default())
    }

    /// The model configuration of `--config` read over `base` (a preset's model; `base`
    /// itself without it), with `--floor`.
    pub fn config_over(
        &self,
        base: &strider_biped::BipedConfig,
    ) -> anyhow::Result<strider_biped::BipedConfig> {
        let mut config = match &self.config {
            Some(p) => {
                let text = crate::output::read_input(p)?;
                let c = strider_biped::BipedConfig::from_toml_over(base, &text)
                    .with_context(|| p.display().to_string())?;
                for w in c.warnings() {
                    crate::output::warn(&format!("{}: {w}", p.display()));
                }
                c
            }
            None => base.clone(),
        };
        if let Some(m) = self.floor {
            config.floor.model = m;
        }
        Ok(config)
    }

    /// The biped of `--config`.
    pub fn load(&self) -> anyhow::Result<strider_biped::Biped> {
        Ok(strider_biped::Biped::new(self.config()?)?)
    }
}

/// Parses flag `name`'s value `s` as two finite numbers `A,B`.
pub fn finite_pair(name: &str, s: &str) -> anyhow::Result<(f64, f64)> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| usage(format!("{name} = {s:?}: {e}; accepted: two numbers A,B")))?;
    match v.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() => Ok((*a, *b)),
        _ => Err(usage(format!(
            "{name} = {s:?}; accepted: two finite numbers A,B"
        ))),
    }
}

/// Parses flag `name`'s value `s` as a comma-separated list of numbers.
pub fn number_list(name: &str, s: &str) -> anyhow::Result<Vec<f64>> {
    parse_list(s).map_err(|e| usage(format!("{name} = {s:?}: {e}")))
}

/// `--method`: the biped's stiff integrator.
#[derive(Args, Debug)]
pub struct MethodArg {
    /// Integration method; default `auto`: RODAS4, or Radau5 at rtol <= 1e-7 (see
    /// docs/decisions.md).
    #[arg(long, value_enum)]
    pub method: Option<MethodValue>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MethodValue {
    Auto,
    Rodas4,
    Ros34pw2,
    Radau5,
}

impl MethodArg {
    /// The method named by `--method`, if given.
    pub fn choice(&self) -> Option<MethodChoice> {
        self.method.map(|m| match m {
            MethodValue::Auto => MethodChoice::Auto,
            MethodValue::Rodas4 => MethodChoice::Rodas4,
            MethodValue::Ros34pw2 => MethodChoice::Ros34pw2,
            MethodValue::Radau5 => MethodChoice::Radau5,
        })
    }
}

/// `--method`, `--rtol`, `--velocity-atol-scale` and `--fixed-step` of the commands that
/// simulate the biped over time.
#[derive(Args, Debug)]
pub struct IntegrationArgs {
    #[command(flatten)]
    pub method: MethodArg,
    /// Relative tolerance of the integration (atol = rtol / 100); default: the
    /// simulation options' (1e-6).
    #[arg(long)]
    pub rtol: Option<f64>,
    /// The velocities' absolute tolerance as a multiple of the positions' (1 ..= 1e4);
    /// default 1. 100 weighs a velocity by its effect over one longest step (10 ms) and
    /// halves a walk's cost at rtol 1e-8 (docs/decisions.md).
    #[arg(long)]
    pub velocity_atol_scale: Option<f64>,
    /// Integrate with this fixed step (s) instead of adaptively, for measuring a method's
    /// observed order (docs/decisions.md); at most 1e7 steps over the run's time bound.
    #[arg(long, value_name = "H")]
    pub fixed_step: Option<f64>,
}

impl IntegrationArgs {
    /// Sets the flags that were given on `settings` (validated by the library).
    pub fn apply(&self, settings: &mut SimulationOptions) {
        if let Some(m) = self.method.choice() {
            settings.method = m;
        }
        if let Some(rtol) = self.rtol {
            *settings = settings.with_rtol(rtol);
        }
        if let Some(scale) = self.velocity_atol_scale {
            settings.velocity_atol_scale = scale;
        }
        if let Some(h) = self.fixed_step {
            settings.fixed_step = Some(h);
        }
    }
}
