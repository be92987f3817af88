//! One biped walk from one serialisable spec: [`WalkSpec`] (the model, the controller's
//! parameters, who places the feet, where the walk starts, the run's options with its
//! disturbances and schedules, the simulation options) and [`run_walk`], which validates
//! it, walks, and returns a [`WalkReport`] (per-step table, outcome, summary, the LQR's
//! decisions). The CLI, presets, a Python binding and parallel sweeps call this one
//! function; the CLI only turns flags into a spec and renders the report.
//!
//! The walk configuration file (`walk.toml`: the [`WalkParams`] fields and an optional
//! `[step_lqr]` table naming the family and the start) is read over the mode's defaults by
//! [`read_walk_config`] and written by [`walk_config_toml`].

use std::ops::ControlFlow;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use strider_biped::sim::{Sample, SimStats};
use strider_biped::{AlignerParams, Biped, BipedConfig, FallReport};

use crate::lqr::{GaitFamily, LqrPolicy};
use crate::params::{SpeedControl, WalkMode, WalkParams};
use crate::placement::Placement;
use crate::policy::{PlacementHook, StepPolicy};
use crate::runner::{
    walk_with, walk_with_progress, AlignerRamp, FallDirection, GaitSummary, RunOptions,
    StepMetrics, WalkResult,
};
use crate::section::{GaitState, SectionEvent};
use crate::WalkError;

/// Steps walked from the push start with the gait's own splays before the periodic LQR
/// engages (the gait first settles under the aligner; see [`crate::lqr::OrbitPolicy`]).
pub const PUSH_START_ENGAGE_AFTER: usize = 3;

/// Where a gait family comes from: the embedded default or a JSON file (from
/// `strider biped gait --mode 3d --out DIR`). Serialised as `"default"` or the path.
#[derive(Clone, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(from = "String", into = "String")]
pub enum FamilySource {
    /// The embedded family ([`GaitFamily::default_3d`]).
    #[default]
    Default,
    /// A family file.
    File(PathBuf),
}

impl From<String> for FamilySource {
    fn from(s: String) -> Self {
        if s == "default" {
            FamilySource::Default
        } else {
            FamilySource::File(PathBuf::from(s))
        }
    }
}

impl From<FamilySource> for String {
    fn from(f: FamilySource) -> Self {
        f.to_string()
    }
}

impl std::fmt::Display for FamilySource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FamilySource::Default => f.write_str("default"),
            FamilySource::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl FamilySource {
    /// Reads the family.
    pub fn load(&self) -> Result<GaitFamily, WalkError> {
        match self {
            FamilySource::Default => GaitFamily::default_3d(),
            FamilySource::File(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| WalkError::Io {
                    path: format!("family {}", p.display()),
                    message: e.to_string(),
                })?;
                GaitFamily::from_json(&text).map_err(|e| match e {
                    WalkError::Family(m) => WalkError::Family(format!("{}: {m}", p.display())),
                    e => e,
                })
            }
        }
    }
}

/// Who places the feet sideways in a [`WalkSpec`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FootPlacement {
    /// A placement rule of the walking controller ([`Placement::Fixed`]: none).
    Rule {
        /// The rule.
        rule: Placement,
    },
    /// The step-to-step LQR over a gait family: one decision a step, or several if the
    /// family has its orbits.
    Lqr {
        /// The family.
        #[serde(default)]
        family: FamilySource,
        /// Steps walked with the gait's own splays before the periodic LQR engages;
        /// default [`PUSH_START_ENGAGE_AFTER`] from the push start, 0 from a gait state.
        #[serde(default)]
        engage_after: Option<usize>,
    },
}

impl Default for FootPlacement {
    fn default() -> Self {
        FootPlacement::Rule {
            rule: Placement::Fixed,
        }
    }
}

/// The foot-placement controllers by name, each with its settings (what the CLI's
/// `--controller` picks).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerName {
    /// No sideways foot placement (splays at their setpoint).
    None,
    /// The thesis' trajectory prediction (§2.6), [`Placement::predictor`].
    Predictor,
    /// The continuous symmetry rule, [`Placement::symmetry`].
    Symmetry,
    /// Capture point plus an outward offset, [`Placement::capture`].
    Capture,
    /// Extrapolated centre of mass, [`Placement::xcom`].
    Xcom,
    /// The step-to-step LQR over the embedded gait family.
    Lqr,
}

impl ControllerName {
    /// The foot placement of that name.
    pub fn placement(self) -> FootPlacement {
        let rule = |rule| FootPlacement::Rule { rule };
        match self {
            ControllerName::None => rule(Placement::Fixed),
            ControllerName::Predictor => rule(Placement::predictor()),
            ControllerName::Symmetry => rule(Placement::symmetry()),
            ControllerName::Capture => rule(Placement::capture()),
            ControllerName::Xcom => rule(Placement::xcom()),
            ControllerName::Lqr => FootPlacement::Lqr {
                family: FamilySource::Default,
                engage_after: None,
            },
        }
    }
}

/// Where a walk starts.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Start {
    /// Under the LQR, the family's gait if it has one at the walk's aligner gains and no
    /// aligner ramp is set; else the push start.
    #[default]
    Auto,
    /// The push start ([`crate::runner::start_state`] with the run's `v0`, `start_angle`).
    Push,
    /// The LQR family's periodic gait at the walk's (starting) aligner gains.
    FamilyGait,
    /// A given state at a section (e.g. a periodic gait's).
    State {
        /// The state (boxed: a state is 29 numbers and a mode).
        state: Box<GaitState>,
        /// Its section.
        at: SectionEvent,
    },
}

/// The start an LQR walk took, as the `[step_lqr]` table records it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StartKind {
    /// The push start.
    Push,
    /// The family's gait.
    Gait,
}

/// The `[step_lqr]` table of a walk configuration: which family an LQR walk used and
/// where it started, so its folder replays the same walk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepLqrTable {
    /// `"default"` (the embedded family) or the family file's path.
    pub family: FamilySource,
    /// Where the walk started.
    pub start: StartKind,
}

/// Everything one biped walk needs. `Default` is the 2D gait; [`WalkSpec::new`] the
/// defaults of either mode. Missing fields of a serialised spec take the defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkSpec {
    /// The model (with the floor's shape: a step in the floor is terrain).
    pub model: BipedConfig,
    /// The walking controller's parameters (mode, gains, aligner, speed control).
    pub params: WalkParams,
    /// Who places the feet sideways.
    pub placement: FootPlacement,
    /// Where the walk starts.
    pub start: Start,
    /// Steps, push start, disturbances, aligner and speed ramps, simulation options.
    pub run: RunOptions,
}

impl Default for WalkSpec {
    fn default() -> Self {
        WalkSpec::new(WalkMode::TwoD)
    }
}

impl WalkSpec {
    /// The default walk of `mode`: the default model, [`WalkParams::two_d`] or
    /// [`WalkParams::three_d`], no foot placement, the push start, 20 steps.
    pub fn new(mode: WalkMode) -> Self {
        WalkSpec {
            model: BipedConfig::default(),
            params: WalkParams::for_mode(mode),
            placement: FootPlacement::default(),
            start: Start::Auto,
            run: RunOptions::default(),
        }
    }

    /// Weakens the aligner over `steps` steps from `start` to `to`: `start` defaults to the
    /// parameters' own gains under the LQR (its family's first level) and to
    /// [`AlignerRamp::DEFAULT_START`] otherwise.
    pub fn ramp_aligner(&mut self, steps: usize, to: AlignerParams, start: Option<AlignerParams>) {
        let from = start.unwrap_or(match self.placement {
            FootPlacement::Lqr { .. } => self.params.aligner,
            FootPlacement::Rule { .. } => AlignerRamp::DEFAULT_START,
        });
        self.run.aligner_ramp = Some(AlignerRamp {
            steps,
            kp: to.kp,
            kd: to.kd,
        });
        self.params.aligner = from;
    }

    /// Ramps the speed reference from `v0` to `v1` (m/s) over the walk, switching the
    /// tuned speed controller on if it is off.
    pub fn ramp_speed(&mut self, v0: f64, v1: f64) {
        self.params.speed.get_or_insert(SpeedControl::tuned(v0));
        self.run.v_ramp = Some((v0, v1));
    }

    /// Checks the spec before any work starts: the controller parameters, the run's sizes
    /// ([`RunOptions::validate`]), and that sideways placement comes with 3D walking.
    pub fn validate(&self) -> Result<(), WalkError> {
        self.params.validate()?;
        self.run.validate()?;
        let sideways = match &self.placement {
            FootPlacement::Rule { rule } => *rule != Placement::Fixed,
            FootPlacement::Lqr { .. } => true,
        };
        if sideways && self.params.mode == WalkMode::TwoD {
            return Err(WalkError::Params(
                "foot placement places the feet sideways: it needs params.mode = 3d".into(),
            ));
        }
        if let (Start::FamilyGait, FootPlacement::Rule { .. }) = (&self.start, &self.placement) {
            return Err(WalkError::Params(
                "start = family_gait: needs the LQR foot placement (its family)".into(),
            ));
        }
        Ok(())
    }
}

/// The walks of `strider demo`, by folder name: 12 steps of the 2D gait, of the thesis'
/// 3D setting (aligner 100/13), and of 3D with the aligner off under the step-to-step LQR
/// from the embedded family's aligner-off gait.
pub fn demo_walks() -> Vec<(&'static str, WalkSpec)> {
    let walk = |mode| WalkSpec {
        run: RunOptions {
            steps: 12,
            ..Default::default()
        },
        ..WalkSpec::new(mode)
    };
    let mut off = walk(WalkMode::ThreeD);
    off.params.aligner = AlignerParams::OFF;
    off.placement = ControllerName::Lqr.placement();
    off.start = Start::FamilyGait;
    vec![
        ("biped_2d", walk(WalkMode::TwoD)),
        ("biped_3d", walk(WalkMode::ThreeD)),
        ("biped_3d_lqr", off),
    ]
}

/// The LQR's side of a walk: which family, where it started, what it decided.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LqrRun {
    /// The family's source.
    pub family: FamilySource,
    /// Where the walk started.
    pub start: StartKind,
    /// Every decision: (time, section within the step, swing and stance splay).
    pub decisions: Vec<(f64, usize, [f64; 2])>,
}

impl LqrRun {
    /// The `[step_lqr]` table that replays this walk.
    pub fn table(&self) -> StepLqrTable {
        StepLqrTable {
            family: self.family.clone(),
            start: self.start,
        }
    }
}

/// The LQR keys of a [`WalkOverview`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LqrSummary {
    /// `"lqr"`.
    pub controller: &'static str,
    /// The family's source.
    pub family: FamilySource,
    /// Where the walk started.
    pub start: StartKind,
    /// The torso's yaw at the end (rad): where it faces.
    pub final_heading: f64,
    /// The heading of travel after the start-up (rad; [`WalkResult::travel_heading`]):
    /// where it goes. `null` for a walk too short to tell.
    pub travel_heading: Option<f64>,
    /// Decisions taken.
    pub decisions: usize,
}

/// A fall as the walk's overview reports it: why and when, and which way.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalkFall {
    /// Why and when.
    #[serde(flatten)]
    pub report: FallReport,
    /// Which way: what drove the fall ([`crate::FallDrive`]).
    pub direction: FallDirection,
}

/// A walk in a few numbers: the outcome and the means over the steps after the start-up
/// (the first `min(steps, 4)` skipped).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalkOverview {
    /// 2D or 3D.
    pub mode: WalkMode,
    /// Completed steps.
    pub steps_taken: usize,
    /// `None`, or why, when and which way it fell.
    pub fell: Option<WalkFall>,
    /// Absent, or why and when the integration failed (not a fall).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub numerical_failure: Option<strider_biped::NumericalFailure>,
    /// Stance-foot slip episodes over the whole walk (slip speed above
    /// [`crate::runner::SLIP_SPEED`]).
    pub slips: usize,
    /// Slips per completed step over the whole walk.
    pub slips_per_step: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// The means (and extremes) over the steps after the start-up.
    #[serde(flatten)]
    pub gait: GaitSummary,
    /// Integrator counters.
    pub integrator: SimStats,
    /// The LQR's keys, for a walk under it.
    #[serde(flatten)]
    pub lqr: Option<LqrSummary>,
}

impl WalkOverview {
    /// The overview of `result` (walked in `mode`), with the LQR's keys if `lqr` is given.
    pub fn of(result: &WalkResult, mode: WalkMode, lqr: Option<&LqrRun>) -> Self {
        WalkOverview {
            mode,
            steps_taken: result.steps_taken,
            fell: result.fell.clone().map(|report| WalkFall {
                report,
                direction: result.fell_direction.unwrap_or(FallDirection::Forward),
            }),
            numerical_failure: result.numerical_failure.clone(),
            slips: result.slips,
            slips_per_step: result.slips as f64 / result.steps_taken.max(1) as f64,
            duration: result.duration,
            gait: result.summary(result.steps.len().min(4)),
            integrator: result.stats,
            lqr: lqr.map(|l| LqrSummary {
                controller: "lqr",
                family: l.family.clone(),
                start: l.start,
                final_heading: result.final_heading(),
                travel_heading: result.travel_heading(result.steps.len().min(4)),
                decisions: l.decisions.len(),
            }),
        }
    }
}

/// What [`run_walk`] returns.
#[derive(Clone, Debug, Serialize)]
pub struct WalkReport {
    /// The walk: per-step metrics, footfalls, transitions, the outcome.
    pub result: WalkResult,
    /// Its summary.
    pub summary: WalkOverview,
    /// The LQR's side, for a walk under it.
    pub lqr: Option<LqrRun>,
    /// The controller parameters the walk started with (after a ramp's start was set).
    pub params: WalkParams,
}

/// Validates `spec` and walks it, calling `observer` with every output sample (it may stop
/// the walk). Falling is an outcome in the report, not an error.
pub fn run_walk<O>(spec: &WalkSpec, observer: O) -> Result<WalkReport, WalkError>
where
    O: FnMut(&Sample) -> ControlFlow<()>,
{
    run_walk_with_progress(spec, observer, |_| {})
}

/// [`run_walk`], calling `on_step` with each step's metrics as the step ends (for a
/// progress display; the walk is the same bit for bit).
pub fn run_walk_with_progress<O, P>(
    spec: &WalkSpec,
    observer: O,
    on_step: P,
) -> Result<WalkReport, WalkError>
where
    O: FnMut(&Sample) -> ControlFlow<()>,
    P: FnMut(&StepMetrics),
{
    spec.validate()?;
    let biped = Biped::new(spec.model.clone())?;
    let (result, lqr) = match &spec.placement {
        FootPlacement::Rule { rule } => {
            let start = match &spec.start {
                Start::State { state, at } => Some((&**state, *at)),
                _ => None,
            };
            let hook = PlacementHook::Rule(*rule);
            let r = walk_with_progress(
                &biped,
                &spec.params,
                &spec.run,
                start,
                hook,
                observer,
                on_step,
            )?;
            (r, None)
        }
        FootPlacement::Lqr {
            family,
            engage_after,
        } => {
            let fam = family.load()?;
            fam.check(&spec.model, &spec.params)
                .map_err(|e| WalkError::Family(format!("{e} (family {family})")))?;
            let (start, kind) = lqr_start(spec, &fam, family)?;
            let engage = engage_after.unwrap_or(match start {
                None => PUSH_START_ENGAGE_AFTER,
                Some(_) => 0,
            });
            let mut policy: LqrPolicy = fam.policy(engage)?;
            let hook = PlacementHook::Policy(&mut policy);
            let start = start.as_ref().map(|(s, at)| (s, *at));
            let r = walk_with_progress(
                &biped,
                &spec.params,
                &spec.run,
                start,
                hook,
                observer,
                on_step,
            )?;
            let run = LqrRun {
                family: family.clone(),
                start: kind,
                decisions: policy.decisions(),
            };
            (r, Some(run))
        }
    };
    Ok(WalkReport {
        summary: WalkOverview::of(&result, spec.params.mode, lqr.as_ref()),
        result,
        lqr,
        params: spec.params,
    })
}

/// [`run_walk`] with the feet placed (and the controller's setpoints and parameters
/// revised) by a step-to-step controller of the caller's own, e.g. one written in Python:
/// `policy` is called at the start of every step and at the times it asks for. The spec's
/// placement must be the rule `fixed` (no rule of its own) and its start the push start or
/// a given state.
pub fn run_walk_with_policy<O>(
    spec: &WalkSpec,
    policy: &mut dyn StepPolicy,
    observer: O,
) -> Result<WalkReport, WalkError>
where
    O: FnMut(&Sample) -> ControlFlow<()>,
{
    spec.validate()?;
    if spec.placement != FootPlacement::default() {
        return Err(WalkError::Params(
            "a walk under a step policy of its own: placement must be the rule fixed (the policy places the feet)".into(),
        ));
    }
    let start = match &spec.start {
        Start::State { state, at } => Some((&**state, *at)),
        Start::Auto | Start::Push => None,
        Start::FamilyGait => {
            return Err(WalkError::Params(
                "start = family_gait: needs the LQR foot placement (its family)".into(),
            ))
        }
    };
    let biped = Biped::new(spec.model.clone())?;
    let hook = PlacementHook::Policy(policy);
    let result = walk_with(&biped, &spec.params, &spec.run, start, hook, observer)?;
    Ok(WalkReport {
        summary: WalkOverview::of(&result, spec.params.mode, None),
        result,
        lqr: None,
        params: spec.params,
    })
}

/// The start of an LQR walk and its kind.
fn lqr_start(
    spec: &WalkSpec,
    family: &GaitFamily,
    source: &FamilySource,
) -> Result<(Option<(GaitState, SectionEvent)>, StartKind), WalkError> {
    let matching = family.gait_at(spec.params.aligner);
    let kind = match &spec.start {
        Start::State { state, at } => return Ok((Some(((**state).clone(), *at)), StartKind::Gait)),
        Start::Push => StartKind::Push,
        Start::FamilyGait => StartKind::Gait,
        Start::Auto if spec.run.aligner_ramp.is_none() && matching.is_some() => StartKind::Gait,
        Start::Auto => StartKind::Push,
    };
    if kind == StartKind::Push {
        return Ok((None, kind));
    }
    let g = matching.ok_or_else(|| {
        let levels: Vec<String> = family
            .gaits
            .iter()
            .map(|g| format!("{},{}", g.aligner.kp, g.aligner.kd))
            .collect();
        WalkError::Params(format!(
            "start at the family's gait: family {source} has no gait at aligner {},{} (the \
             walk's {}); accepted: {}",
            spec.params.aligner.kp,
            spec.params.aligner.kd,
            if spec.run.aligner_ramp.is_some() {
                "starting gains"
            } else {
                "gains"
            },
            levels.join(" | ")
        ))
    })?;
    Ok((Some((g.state.clone(), g.at)), kind))
}

/// A walk configuration file's text read over the defaults of `mode`: its [`WalkParams`]
/// fields (missing ones, also inside tables, take the mode's defaults) and its optional
/// `[step_lqr]` table. `name` names the file in errors.
pub fn read_walk_config(
    mode: WalkMode,
    text: &str,
    name: &str,
) -> Result<(WalkParams, Option<StepLqrTable>), WalkError> {
    read_walk_config_over(&WalkParams::for_mode(mode), text, name)
}

/// As [`read_walk_config`], over `base` (a preset's parameters) instead of a mode's
/// defaults.
pub fn read_walk_config_over(
    base: &WalkParams,
    text: &str,
    name: &str,
) -> Result<(WalkParams, Option<StepLqrTable>), WalkError> {
    let bad = |e: &dyn std::fmt::Display| WalkError::Params(format!("{name}: {e}"));
    let mut user: toml::Table = toml::from_str(text).map_err(|e| bad(&e))?;
    let lqr = match user.remove("step_lqr") {
        None => None,
        Some(v) => Some(
            v.try_into::<StepLqrTable>()
                .map_err(|e| bad(&format!("[step_lqr]: {e}")))?,
        ),
    };
    let toml::Value::Table(mut table) = toml::Value::try_from(base).map_err(|e| bad(&e))? else {
        return Err(bad(&"the defaults are not a table"));
    };
    strider_biped::config::merge_tables(&mut table, user);
    let p: WalkParams = toml::Value::Table(table).try_into().map_err(|e| bad(&e))?;
    p.validate()?;
    Ok((p, lqr))
}

/// The walk configuration file of `params` (and the `[step_lqr]` table of an LQR walk), as
/// [`read_walk_config`] reads it back.
pub fn walk_config_toml(
    params: &WalkParams,
    lqr: Option<&StepLqrTable>,
) -> Result<String, WalkError> {
    let err = |e: &dyn std::fmt::Display| WalkError::Params(format!("walk.toml: {e}"));
    let mut text = toml::to_string_pretty(params).map_err(|e| err(&e))?;
    if let Some(t) = lqr {
        let mut table = toml::Table::new();
        table.insert(
            "step_lqr".into(),
            toml::Value::try_from(t).map_err(|e| err(&e))?,
        );
        text.push('\n');
        text.push_str(&toml::to_string_pretty(&table).map_err(|e| err(&e))?);
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walk_config_round_trips_and_merges_partial_tables_over_the_mode() {
        let p = WalkParams::three_d();
        let t = StepLqrTable {
            family: FamilySource::File("/tmp/f.json".into()),
            start: StartKind::Gait,
        };
        let text = walk_config_toml(&p, Some(&t)).unwrap();
        let (back, table) = read_walk_config(WalkMode::TwoD, &text, "walk.toml").unwrap();
        assert_eq!(back, p);
        assert_eq!(table, Some(t));
        // A partial table keeps the mode's other values.
        let (q, _) =
            read_walk_config(WalkMode::ThreeD, "[hip]\nkp = 250.0\n", "walk.toml").unwrap();
        assert_eq!(q.hip.kp, 250.0);
        assert_eq!(q.hip.kd, p.hip.kd);
        assert_eq!(q.splay, p.splay);
        let e = read_walk_config(WalkMode::ThreeD, "hip_angel = 0.3\n", "w.toml").unwrap_err();
        assert!(e.to_string().contains("hip_angel"), "{e}");
    }

    #[test]
    fn specs_round_trip_through_toml_and_refuse_placement_in_2d() {
        let mut s = WalkSpec::new(WalkMode::ThreeD);
        s.placement = ControllerName::Xcom.placement();
        s.ramp_aligner(5, AlignerParams::OFF, None);
        let text = toml::to_string(&s).unwrap();
        let back: WalkSpec = toml::from_str(&text).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.params.aligner, AlignerRamp::DEFAULT_START);
        s.params.mode = WalkMode::TwoD;
        assert!(s.validate().unwrap_err().to_string().contains("3d"));
        let lqr: WalkSpec = toml::from_str(
            "[params]\nmode = \"3d\"\n[placement]\nkind = \"lqr\"\nfamily = \"default\"\n",
        )
        .unwrap();
        assert_eq!(lqr.placement, ControllerName::Lqr.placement());
    }
}
