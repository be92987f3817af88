//! A gait family as a product: the gaits with their step-to-step LQR (and, if designed,
//! their orbits' periodic LQR) together with the model, the controller parameters and the
//! options they were computed for, so a stored family can refuse a walk it was not made
//! for ([`GaitFamily::check`]). The default family ([`GaitFamily::default_3d`]) is embedded
//! from `data/family3d.json`; `strider_gait::design` computes new ones.

use serde::{Deserialize, Serialize};
use strider_biped::sim::Simulation;
use strider_biped::{AlignerParams, BipedConfig, MethodChoice, SimulationOptions};

use super::orbit::{OrbitLqr, OrbitPolicy};
use super::step::{LqrGait, StepLqr};
use super::weights::{default_orbit_splay, LqrWeights};
use crate::controller::WalkingController;
use crate::params::WalkParams;
use crate::policy::StepPolicy;
use crate::section::SectionEvent;
use crate::WalkError;

/// A gait family with what it was computed for: the model, the controller parameters and
/// the options of the continuation (JSON: `data/family3d.json` is the default one).
///
/// The stored family was written by
///
/// ```text
/// strider biped gait --mode 3d --out out/family3d
/// cp out/family3d/family.json crates/strider-walk/data/family3d.json
/// ```
///
/// (default model, `WalkParams::three_d()`, levels `strider_gait::design::default_levels`,
/// touchdown section,
/// rtol 1e-8; 6–9 minutes on 2 cores). Regenerate it whenever the model or the 3D
/// controller's defaults change: the tests `strider-gait/tests/family.rs` fail until then.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitFamily {
    /// The model the gaits are periodic for (computed at [`GaitFamily::rtol`],
    /// [`GaitFamily::atol`]).
    pub biped: BipedConfig,
    /// The controller parameters (their `aligner` is the first level's).
    pub params: WalkParams,
    /// The aligner levels of the continuation, in its order.
    pub levels: Vec<AlignerParams>,
    /// Relative tolerance of the step-map integrations.
    pub rtol: f64,
    /// Absolute tolerance of the step-map integrations.
    pub atol: f64,
    /// The step-map integrations' method (absent in families computed before the
    /// choice existed, which used RODAS4 at every tolerance).
    #[serde(default = "rodas4_before_the_choice")]
    pub method: MethodChoice,
    /// Central-difference step of the Jacobians.
    pub eps: f64,
    /// Newton's tolerance on the residual.
    pub tol: f64,
    /// Where the step map's section, and so the controller's decision, lies.
    pub at: SectionEvent,
    /// LQR weights of every gait.
    pub weights: LqrWeights,
    /// Steps of the walk that gave the first guess.
    pub guess_steps: usize,
    /// The gaits with their LQR, in the order of `levels`.
    pub gaits: Vec<LqrGait>,
    /// Decisions per step of [`GaitFamily::orbits`] (0 when there are none).
    #[serde(default)]
    pub pieces: usize,
    /// The gaits cut into `pieces` pieces with their periodic LQR
    /// ([`crate::lqr::orbit`]), in the order of `levels`; when present, the family's
    /// controller decides `pieces` times a step instead of once.
    #[serde(default)]
    pub orbits: Vec<OrbitLqr>,
    /// The splay bound (rad, +-) of the orbits' controller.
    #[serde(default = "default_orbit_splay")]
    pub orbit_splay_range: f64,
}

/// One level of a [`FamilySummary`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelSummary {
    /// The aligner's stiffness (N m/rad).
    pub kp: f64,
    /// Its damping (N m s/rad).
    pub kd: f64,
    /// Step time (s).
    pub step_time: f64,
    /// Newton's residual.
    pub residual: f64,
    /// Largest open-loop multiplier modulus.
    pub open_loop_radius: f64,
    /// Largest closed-loop multiplier modulus, one decision a step.
    pub closed_loop_radius: f64,
    /// The same with the orbit's periodic LQR, if the family has orbits.
    pub orbit_closed_loop_radius: Option<f64>,
    /// The gait's splay setpoints (swing, stance; rad).
    pub splay: [f64; 2],
}

/// A gait family in a few numbers per level (what `strider biped gait --mode 3d` prints).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FamilySummary {
    /// `"3d"`.
    pub mode: &'static str,
    /// The section.
    pub at: SectionEvent,
    /// Relative tolerance of the integrations.
    pub rtol: f64,
    /// Central-difference step.
    pub eps: f64,
    /// Newton's tolerance.
    pub tol: f64,
    /// Decisions per step of the orbits (0: none).
    pub pieces: usize,
    /// Per level, in the continuation's order.
    pub levels: Vec<LevelSummary>,
}

/// The controller of a [`GaitFamily`]: one decision a step, or several.
#[derive(Clone, Debug)]
pub enum LqrPolicy {
    /// [`StepLqr`]: at every touchdown (or pass).
    Step(StepLqr),
    /// [`OrbitPolicy`]: at the touchdown and `pieces - 1` times more a step.
    Orbit(OrbitPolicy),
}

impl LqrPolicy {
    /// Every decision: (time, section within the step, swing and stance splay).
    pub fn decisions(&self) -> Vec<(f64, usize, [f64; 2])> {
        match self {
            LqrPolicy::Step(p) => p.decisions.iter().map(|&(t, u)| (t, 0, u)).collect(),
            LqrPolicy::Orbit(p) => p.decisions.clone(),
        }
    }

    fn inner(&mut self) -> &mut dyn StepPolicy {
        match self {
            LqrPolicy::Step(p) => p,
            LqrPolicy::Orbit(p) => p,
        }
    }

    fn inner_ref(&self) -> &dyn StepPolicy {
        match self {
            LqrPolicy::Step(p) => p,
            LqrPolicy::Orbit(p) => p,
        }
    }
}

impl StepPolicy for LqrPolicy {
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.inner().at_touchdown(sim, ctrl)
    }

    fn decides_at_pass(&self) -> bool {
        self.inner_ref().decides_at_pass()
    }

    fn at_pass(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.inner().at_pass(sim, ctrl)
    }

    fn decision_times(&self) -> &[f64] {
        self.inner_ref().decision_times()
    }

    fn at_time(&mut self, k: usize, sim: &Simulation, ctrl: &mut WalkingController) {
        self.inner().at_time(k, sim, ctrl)
    }
}

const DEFAULT_3D: &str = include_str!("../../data/family3d.json");

/// The method of families saved without one (RODAS4 was then the only method used).
fn rodas4_before_the_choice() -> MethodChoice {
    MethodChoice::Rodas4
}

impl GaitFamily {
    /// Relative tolerance of the stored default's integrations.
    pub const DEFAULT_RTOL: f64 = 1e-8;

    /// The embedded default family (`data/family3d.json`): the default model,
    /// `WalkParams::three_d()`, [`default_levels`], touchdown section, rtol 1e-8.
    /// Parsed once per process (1.5 MB of JSON); each call returns a copy.
    pub fn default_3d() -> Result<GaitFamily, WalkError> {
        static PARSED: std::sync::OnceLock<Result<GaitFamily, WalkError>> =
            std::sync::OnceLock::new();
        PARSED
            .get_or_init(|| {
                Self::from_json(DEFAULT_3D).map_err(|e| match e {
                    WalkError::Family(m) => {
                        WalkError::Family(format!("embedded (data/family3d.json): {m}"))
                    }
                    e => e,
                })
            })
            .clone()
    }

    /// A family from its JSON.
    pub fn from_json(text: &str) -> Result<GaitFamily, WalkError> {
        let f: GaitFamily =
            serde_json::from_str(text).map_err(|e| WalkError::Family(format!("JSON: {e}")))?;
        if f.gaits.is_empty() {
            return Err(WalkError::Family(
                "JSON: no gaits; accepted: at least one".into(),
            ));
        }
        f.check_dimensions()?;
        Ok(f)
    }

    /// Checks every matrix and vector of the family against its section's dimension (a
    /// hand-edited file must not index out of range or zip a gain silently short): `x*`
    /// and the gait state, `A` (n x n), `B` (n x 2), `K` (2 x n), finite entries, orbits
    /// with `pieces` sections; the error names the gait, the field and the expected shape.
    pub fn check_dimensions(&self) -> Result<(), WalkError> {
        let bad = |m: String| Err(WalkError::Family(format!("JSON: {m}")));
        let shape = |name: &str, rows: &[Vec<f64>], r: usize, c: usize| -> Result<(), WalkError> {
            if rows.len() != r || rows.iter().any(|row| row.len() != c) {
                return bad(format!(
                    "{name} is {} x {:?}; accepted: {r} x {c}",
                    rows.len(),
                    rows.iter()
                        .map(|row| row.len())
                        .collect::<std::collections::BTreeSet<_>>()
                ));
            }
            if rows.iter().flatten().any(|v| !v.is_finite()) {
                return bad(format!("{name} has a non-finite entry; accepted: finite"));
            }
            Ok(())
        };
        let vector = |name: &str, v: &[f64], n: usize| -> Result<(), WalkError> {
            if v.len() != n || v.iter().any(|x| !x.is_finite()) {
                return bad(format!(
                    "{name} has {} entries; accepted: {n} finite numbers",
                    v.len()
                ));
            }
            Ok(())
        };
        if self.levels.len() != self.gaits.len() {
            return bad(format!(
                "{} levels but {} gaits; accepted: one gait per level",
                self.levels.len(),
                self.gaits.len()
            ));
        }
        for (i, g) in self.gaits.iter().enumerate() {
            let n = g.section.dim();
            vector(&format!("gaits[{i}].x_star"), &g.x_star, n)?;
            vector(
                &format!("gaits[{i}].state.y"),
                &g.state.y,
                strider_biped::NY,
            )?;
            shape(&format!("gaits[{i}].a"), &g.a, n, n)?;
            shape(&format!("gaits[{i}].b"), &g.b, n, 2)?;
            shape(&format!("gaits[{i}].gain"), &g.gain, 2, n)?;
        }
        if !self.orbits.is_empty() {
            if self.orbits.len() != self.gaits.len() {
                return bad(format!(
                    "{} orbits for {} gaits; accepted: none or one per gait",
                    self.orbits.len(),
                    self.gaits.len()
                ));
            }
            for (i, o) in self.orbits.iter().enumerate() {
                let n = o.section.dim();
                if o.sections.len() != self.pieces || self.pieces == 0 {
                    return bad(format!(
                        "orbits[{i}] has {} sections, pieces = {}; accepted: pieces >= 1 sections",
                        o.sections.len(),
                        self.pieces
                    ));
                }
                for (k, sec) in o.sections.iter().enumerate() {
                    let at = format!("orbits[{i}].sections[{k}]");
                    vector(&format!("{at}.x_star"), &sec.x_star, n)?;
                    vector(&format!("{at}.state.y"), &sec.state.y, strider_biped::NY)?;
                    shape(&format!("{at}.a"), &sec.a, n, n)?;
                    shape(&format!("{at}.b"), &sec.b, n, 2)?;
                    shape(&format!("{at}.gain"), &sec.gain, 2, n)?;
                }
            }
        }
        Ok(())
    }

    /// Refuses a family computed for another model or other controller parameters than
    /// `config` and `params`, naming every field that differs. Not compared: the aligner
    /// gains (the family's parameter) and the floor's shape (terrain the walk meets, like a
    /// step, is a disturbance to the gait, not its model).
    pub fn check(&self, config: &BipedConfig, params: &WalkParams) -> Result<(), WalkError> {
        let mut diffs = Vec::new();
        let strip = |v: &mut serde_json::Value, keys: &[&str]| {
            if let Some(m) = v.as_object_mut() {
                for k in keys {
                    m.remove(*k);
                }
            }
        };
        let (mut a, mut b) = (json(&self.biped), json(config));
        strip(&mut a, &["floor_shape"]);
        strip(&mut b, &["floor_shape"]);
        diff_values("model", &a, &b, &mut diffs);
        let (mut a, mut b) = (json(&self.params), json(params));
        strip(&mut a, &["aligner"]);
        strip(&mut b, &["aligner"]);
        diff_values("walk", &a, &b, &mut diffs);
        if diffs.is_empty() {
            return Ok(());
        }
        let n = diffs.len();
        let shown: Vec<String> = diffs.into_iter().take(8).collect();
        Err(WalkError::Family(format!(
            "computed for another model or other walk parameters: {}{}; \
             accepted: a family computed for these settings (strider biped gait --mode 3d)",
            shown.join(", "),
            if n > 8 {
                format!(" and {} more", n - 8)
            } else {
                String::new()
            }
        )))
    }

    /// The family in a few numbers per level.
    pub fn summary(&self) -> FamilySummary {
        FamilySummary {
            mode: "3d",
            at: self.at,
            rtol: self.rtol,
            eps: self.eps,
            tol: self.tol,
            pieces: self.pieces,
            levels: self
                .gaits
                .iter()
                .enumerate()
                .map(|(i, g)| LevelSummary {
                    kp: g.aligner.kp,
                    kd: g.aligner.kd,
                    step_time: g.step_time,
                    residual: g.residual,
                    open_loop_radius: g.open_loop_radius(),
                    closed_loop_radius: g.closed_loop_radius(),
                    orbit_closed_loop_radius: self.orbits.get(i).map(|o| o.closed_loop_radius()),
                    splay: g.state.splay,
                })
                .collect(),
        }
    }

    /// The simulation options the family was computed with.
    pub fn simulation(&self) -> SimulationOptions {
        SimulationOptions {
            method: self.method,
            rtol: self.rtol,
            atol: self.atol,
            ..SimulationOptions::default()
        }
    }

    /// The family's gait at exactly the aligner gains `aligner`, if it has one.
    pub fn gait_at(&self, aligner: AlignerParams) -> Option<&LqrGait> {
        self.gaits.iter().find(|g| g.aligner == aligner)
    }

    /// The gain-scheduled controller over the family: over its orbits (several
    /// decisions a step) if it has them, else over its gaits (one). `engage_after`: steps
    /// walked with the gait's own splays before the orbit feedback takes over (use a few
    /// from the push start, 0 from a gait state; the one-decision controller ignores it).
    pub fn policy(&self, engage_after: usize) -> Result<LqrPolicy, WalkError> {
        if self.orbits.is_empty() {
            return Ok(LqrPolicy::Step(StepLqr::new(self.gaits.clone())?));
        }
        let mut p = OrbitPolicy::new(self.orbits.clone())?;
        p.engage_after = engage_after;
        p.splay_range = (-self.orbit_splay_range, self.orbit_splay_range);
        Ok(LqrPolicy::Orbit(p))
    }
}

fn json<T: Serialize>(v: &T) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

/// Appends `path = in use, stored in the family` for every leaf where `family` and `in_use`
/// differ (numbers to a relative 1e-12).
fn diff_values(
    path: &str,
    family: &serde_json::Value,
    in_use: &serde_json::Value,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    match (family, in_use) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let p = format!("{path}.{k}");
                diff_values(
                    &p,
                    a.get(k).unwrap_or(&Value::Null),
                    b.get(k).unwrap_or(&Value::Null),
                    out,
                );
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                diff_values(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let (x, y) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            if !(x == y || (x - y).abs() <= 1e-12 * x.abs().max(y.abs())) {
                out.push(format!("{path} = {in_use} in use, {family} in the family"));
            }
        }
        (a, b) if a != b => out.push(format!("{path} = {b} in use, {a} in the family")),
        _ => {}
    }
}
