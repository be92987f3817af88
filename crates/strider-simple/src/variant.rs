//! Choosing a variant by name and parameters: what `strider simple ... --model NAME` builds
//! ([`ModelSpec`] -> [`AnyWalker`]), a dimension-free summary of any variant's cycle
//! ([`CycleSummary`]) and one parameter swept with a cycle per value ([`vary`]).

use serde::{Deserialize, Serialize};

use crate::arc_feet::ArcFeet;
use crate::cycle::{find_cycle, CycleOptions, LimitCycle, SpeedSpec};
use crate::error::SimpleError;
use crate::knee::KneedWalker;
use crate::massive_feet::{MassiveFeet, DEFAULT_FOOT_MASS_RATIO};
use crate::model::Walker;
use crate::torso::{Torso, TorsoRule};
use crate::walker::SimpleWalker;

/// Which variant of the very simple walker.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Today's walker: point mass on massless legs with point feet (ch. 3).
    #[default]
    Point,
    /// Point-mass feet on a swing leg driven along a virtual constraint (4.2.1).
    MassiveFeet,
    /// Rolling torus feet, radii `r_x` (sagittal) and `r_y` (lateral) (4.2.2).
    ArcFeet,
    /// Massive feet with a passive swing knee that locks at full extension on knee strike
    /// (4.2.4).
    Kneed,
    /// A torso on the hip kept upright by a hip torque (4.2.5).
    Torso,
}

impl ModelKind {
    /// Every kind, in the order of the thesis' sections.
    pub const ALL: [ModelKind; 5] = [
        ModelKind::Point,
        ModelKind::MassiveFeet,
        ModelKind::ArcFeet,
        ModelKind::Kneed,
        ModelKind::Torso,
    ];

    /// The name (`point`, `massive-feet`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Point => "point",
            ModelKind::MassiveFeet => "massive-feet",
            ModelKind::ArcFeet => "arc-feet",
            ModelKind::Kneed => "kneed",
            ModelKind::Torso => "torso",
        }
    }
}

/// A model parameter that [`ModelSpec`] can set (the names are the CLI flags').
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelParam {
    /// Foot mass `m_f` (kg).
    FootMass,
    /// Fraction of `|u1|` past mid-stance at which the swing leg arrives.
    Reach,
    /// Peak swing-knee flexion (rad) of a prescribed knee profile.
    KneeFlexion,
    /// Thigh length over leg length.
    ThighFraction,
    /// Rotational stiffness of the passive knee (N m/rad).
    KneeStiffness,
    /// Sagittal sole radius `r_x` (m).
    RadiusX,
    /// Lateral sole radius `r_y` (m).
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

impl ModelParam {
    /// Every parameter.
    pub const ALL: [ModelParam; 12] = [
        ModelParam::FootMass,
        ModelParam::Reach,
        ModelParam::KneeFlexion,
        ModelParam::ThighFraction,
        ModelParam::KneeStiffness,
        ModelParam::RadiusX,
        ModelParam::RadiusY,
        ModelParam::TorsoMass,
        ModelParam::TorsoHeight,
        ModelParam::TorsoGyration,
        ModelParam::UprightFrequency,
        ModelParam::UprightDamping,
    ];

    /// The name (`foot-mass`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ModelParam::FootMass => "foot-mass",
            ModelParam::Reach => "reach",
            ModelParam::KneeFlexion => "knee-flexion",
            ModelParam::ThighFraction => "thigh-fraction",
            ModelParam::KneeStiffness => "knee-stiffness",
            ModelParam::RadiusX => "radius-x",
            ModelParam::RadiusY => "radius-y",
            ModelParam::TorsoMass => "torso-mass",
            ModelParam::TorsoHeight => "torso-height",
            ModelParam::TorsoGyration => "torso-gyration",
            ModelParam::UprightFrequency => "upright-frequency",
            ModelParam::UprightDamping => "upright-damping",
        }
    }

    /// The models the parameter belongs to.
    pub fn models(self) -> &'static [ModelKind] {
        use ModelKind as K;
        match self {
            ModelParam::FootMass | ModelParam::Reach => &[K::MassiveFeet, K::Kneed],
            ModelParam::KneeFlexion => &[K::MassiveFeet],
            ModelParam::ThighFraction => &[K::MassiveFeet, K::Kneed],
            ModelParam::KneeStiffness => &[K::Kneed],
            ModelParam::RadiusX | ModelParam::RadiusY => &[K::ArcFeet],
            _ => &[K::Torso],
        }
    }
}

/// A variant and the parameters that differ from its defaults (`None`: the default).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSpec {
    /// The variant.
    pub model: ModelKind,
    /// Foot mass `m_f` (kg) [0.05 of the hip mass] (massive-feet, kneed).
    pub foot_mass: Option<f64>,
    /// Fraction of `|u1|` past mid-stance at which the swing leg arrives [0.8]
    /// (massive-feet, kneed).
    pub reach: Option<f64>,
    /// Peak swing-knee flexion (rad) of a prescribed knee profile [0: a straight swing leg]
    /// (massive-feet).
    pub knee_flexion: Option<f64>,
    /// Thigh length over leg length [0.5] (massive-feet with a knee profile, kneed).
    pub thigh_fraction: Option<f64>,
    /// Rotational stiffness of the passive knee (N m/rad) [0: free] (kneed).
    pub knee_stiffness: Option<f64>,
    /// Sagittal sole radius `r_x` (m) [0.45] (arc-feet).
    pub radius_x: Option<f64>,
    /// Lateral sole radius `r_y` (m) [0.1125] (arc-feet).
    pub radius_y: Option<f64>,
    /// Torso mass (kg) [1] (torso).
    pub torso_mass: Option<f64>,
    /// Height of the torso's centre of mass above the hip (m) [0.3] (torso).
    pub torso_height: Option<f64>,
    /// Torso radius of gyration (m) [0.15] (torso).
    pub torso_gyration: Option<f64>,
    /// Natural frequency of the upright PD (rad/s) [8] (torso).
    pub upright_frequency: Option<f64>,
    /// Damping ratio of the upright PD [1] (torso).
    pub upright_damping: Option<f64>,
    /// What the hip torque holds the torso to [the vertical: `pd`] (torso).
    pub torso_rule: Option<TorsoRule>,
}

/// A built variant: one type for whichever model a spec names. [`with_walker!`] runs code on
/// the concrete model.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyWalker {
    /// The point walker.
    Point(SimpleWalker),
    /// Feet with mass (with a prescribed knee profile too).
    Massive(MassiveFeet),
    /// The passive kneed walker.
    Kneed(KneedWalker),
    /// Rolling feet.
    Arc(ArcFeet),
    /// The torso.
    Torso(Torso),
}

/// Runs `$body` with `$w` bound to the concrete model of an [`AnyWalker`] (each arm is
/// compiled for its own state dimension).
#[macro_export]
macro_rules! with_walker {
    ($m:expr, $w:ident => $body:expr) => {
        match $m {
            $crate::AnyWalker::Point($w) => $body,
            $crate::AnyWalker::Massive($w) => $body,
            $crate::AnyWalker::Kneed($w) => $body,
            $crate::AnyWalker::Arc($w) => $body,
            $crate::AnyWalker::Torso($w) => $body,
        }
    };
}

impl ModelSpec {
    /// The variant `model` with its defaults.
    pub fn of(model: ModelKind) -> Self {
        ModelSpec {
            model,
            ..Default::default()
        }
    }

    fn slot(&mut self, p: ModelParam) -> &mut Option<f64> {
        match p {
            ModelParam::FootMass => &mut self.foot_mass,
            ModelParam::Reach => &mut self.reach,
            ModelParam::KneeFlexion => &mut self.knee_flexion,
            ModelParam::ThighFraction => &mut self.thigh_fraction,
            ModelParam::KneeStiffness => &mut self.knee_stiffness,
            ModelParam::RadiusX => &mut self.radius_x,
            ModelParam::RadiusY => &mut self.radius_y,
            ModelParam::TorsoMass => &mut self.torso_mass,
            ModelParam::TorsoHeight => &mut self.torso_height,
            ModelParam::TorsoGyration => &mut self.torso_gyration,
            ModelParam::UprightFrequency => &mut self.upright_frequency,
            ModelParam::UprightDamping => &mut self.upright_damping,
        }
    }

    /// The value set for parameter `p` (`None`: the model's default).
    pub fn get(&self, p: ModelParam) -> Option<f64> {
        *self.clone().slot(p)
    }

    /// Sets parameter `p` to `v`.
    pub fn set(&mut self, p: ModelParam, v: f64) {
        *self.slot(p) = Some(v);
    }

    /// Checks that every parameter set belongs to the model.
    pub fn check_applies(&self) -> Result<(), SimpleError> {
        for p in ModelParam::ALL {
            if self.get(p).is_some() && !p.models().contains(&self.model) {
                return Err(SimpleError::NotApplicable {
                    name: p.name(),
                    model: self.model.name(),
                });
            }
        }
        if self.torso_rule.is_some() && self.model != ModelKind::Torso {
            return Err(SimpleError::NotApplicable {
                name: "torso-rule",
                model: self.model.name(),
            });
        }
        Ok(())
    }

    /// The model, with `base` giving the parameters every variant shares (leg length,
    /// gravity, hip mass, push-off, friction), validated. A parameter of another model, or
    /// a friction coefficient for the torso (whose contact force is not modelled), is an
    /// error.
    pub fn build(&self, base: &SimpleWalker) -> Result<AnyWalker, SimpleError> {
        self.check_applies()?;
        let b = base;
        let massive = |d: MassiveFeet| MassiveFeet {
            point: *b,
            foot_mass: self.foot_mass.unwrap_or(DEFAULT_FOOT_MASS_RATIO * b.mass),
            reach: self.reach.unwrap_or(d.reach),
            knee_flexion: self.knee_flexion.unwrap_or(d.knee_flexion),
            thigh_fraction: self.thigh_fraction.unwrap_or(d.thigh_fraction),
        };
        let m = match self.model {
            ModelKind::Point => AnyWalker::Point(*b),
            ModelKind::MassiveFeet => AnyWalker::Massive(massive(MassiveFeet::default())),
            ModelKind::Kneed => {
                let d = KneedWalker::default();
                AnyWalker::Kneed(KneedWalker {
                    legs: massive(d.legs),
                    knee_stiffness: self.knee_stiffness.unwrap_or(d.knee_stiffness),
                })
            }
            ModelKind::ArcFeet => {
                let d = ArcFeet::thesis_biped();
                AnyWalker::Arc(ArcFeet {
                    point: *b,
                    radius_x: self.radius_x.unwrap_or(d.radius_x),
                    radius_y: self.radius_y.unwrap_or(d.radius_y),
                })
            }
            ModelKind::Torso => {
                // A friction coefficient is refused by the torso's validation.
                let d = Torso::default();
                AnyWalker::Torso(Torso {
                    point: *b,
                    torso_mass: self.torso_mass.unwrap_or(d.torso_mass),
                    torso_height: self.torso_height.unwrap_or(d.torso_height),
                    torso_gyration: self.torso_gyration.unwrap_or(d.torso_gyration),
                    upright_frequency: self.upright_frequency.unwrap_or(d.upright_frequency),
                    upright_damping: self.upright_damping.unwrap_or(d.upright_damping),
                    rule: self.torso_rule.unwrap_or(d.rule),
                })
            }
        };
        with_walker!(m, w => w.validated().map(|_| ()))?;
        Ok(m)
    }
}

/// A limit cycle of any variant without its dimensions in the type: what reports and
/// parameter sweeps list.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleSummary {
    /// The model's name.
    pub model: String,
    /// Names of the state components.
    pub state: Vec<String>,
    /// `x*`.
    pub x_star: Vec<f64>,
    /// `u*`.
    pub u_star: Vec<f64>,
    /// Step time (s).
    pub step_time: f64,
    /// Step length (m).
    pub step_length: f64,
    /// Step width (m).
    pub step_width: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Push-off extension rate at impact (m/s).
    pub pushoff_rate: f64,
    /// Energy lost at heel strike per step (J).
    pub energy_loss: f64,
    /// `phi_splay_dot` at mid-stance (rad/s).
    pub midstance_splay_rate: f64,
    /// The eigenvalue deciding open-loop stability `(re, im)`.
    pub lambda: [f64; 2],
    /// Eigenvalues of `A`, `(re, im)`, by decreasing modulus.
    pub eigenvalues: Vec<[f64; 2]>,
    /// `max |S(x*) - x*|`.
    pub residual: f64,
    /// The model's own numbers ([`Walker::cycle_extras`]).
    pub extras: Vec<(String, f64)>,
}

impl CycleSummary {
    /// The summary of cycle `c` of `w`.
    pub fn of<W: Walker<N, M>, const N: usize, const M: usize>(
        w: &W,
        c: &LimitCycle<N, M>,
    ) -> Self {
        CycleSummary {
            model: w.model_name().to_string(),
            state: w.state_names().iter().map(|s| s.to_string()).collect(),
            x_star: c.x_star.to_vec(),
            u_star: c.u_star.to_vec(),
            step_time: c.step_time,
            step_length: c.step_length,
            step_width: c.step_width,
            speed: c.speed,
            pushoff_rate: c.pushoff_rate,
            energy_loss: c.energy_loss,
            midstance_splay_rate: c.midstance_splay_rate,
            lambda: [c.lambda.0, c.lambda.1],
            eigenvalues: c.eig.iter().map(|e| [e.0, e.1]).collect(),
            residual: c.residual,
            extras: w.cycle_extras(&c.x_star, &c.u_star),
        }
    }
}

/// The cycle of `w` at placement `placement` and family member `speed` (default options),
/// summarised.
pub fn cycle_summary<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    placement: [f64; 2],
    speed: SpeedSpec,
) -> Result<CycleSummary, SimpleError> {
    let c = find_cycle(w, w.input(placement, 0.0), speed, &CycleOptions::default())?;
    Ok(CycleSummary::of(w, &c))
}

/// Most values of one parameter sweep.
pub const MAX_VARY_VALUES: usize = 200;

/// One model parameter swept: the cycle at the same placement and family member for each
/// value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VarySpec {
    /// The parameters every variant shares.
    pub walker: SimpleWalker,
    /// The variant and its other parameters.
    pub model: ModelSpec,
    /// The foot placement `(u1, u2)` (rad).
    pub placement: [f64; 2],
    /// The family member.
    pub speed: SpeedSpec,
    /// The parameter swept.
    pub param: ModelParam,
    /// Its values (at most [`MAX_VARY_VALUES`]).
    pub values: Vec<f64>,
}

/// One value of a parameter sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VaryRow {
    /// The parameter's value.
    pub value: f64,
    /// The cycle, or why there is none.
    pub cycle: Result<CycleSummary, String>,
}

/// Runs the sweep `spec`, reporting `progress(done, total)` after each value. A value with no
/// cycle (or outside the parameter's range) is a row with the reason; a spec whose
/// parameter does not belong to its model, or with too many values, is an error.
pub fn vary(spec: &VarySpec, progress: &dyn Fn(usize, usize)) -> Result<Vec<VaryRow>, SimpleError> {
    let n = spec.values.len();
    if !(1..=MAX_VARY_VALUES).contains(&n) {
        return Err(SimpleError::InvalidParameter {
            name: "values (count)",
            value: n as f64,
            range: "1..=200 values",
        });
    }
    if !spec.param.models().contains(&spec.model.model) {
        return Err(SimpleError::NotApplicable {
            name: spec.param.name(),
            model: spec.model.model.name(),
        });
    }
    let mut rows = Vec::with_capacity(n);
    for (i, &value) in spec.values.iter().enumerate() {
        let mut m = spec.model.clone();
        m.set(spec.param, value);
        let cycle = m
            .build(&spec.walker)
            .and_then(|w| with_walker!(&w, w => cycle_summary(w, spec.placement, spec.speed)))
            .map_err(|e| e.to_string());
        rows.push(VaryRow { value, cycle });
        progress(i + 1, n);
    }
    Ok(rows)
}
