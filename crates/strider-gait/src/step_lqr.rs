//! Step-to-step feedback for 3D walking down to no aligner: the simple walker's lesson
//! (linearise the stride function at its limit cycle, then place the poles) carried over to
//! the 8-DOF biped.
//!
//! At every touchdown the controller reads the biped's state in the heading section
//! ([`Section::Heading`]; mirrored to a state-1 start when the left foot landed) and sets
//! the coming step's two splay setpoints — the swing leg's (where the foot lands) and the
//! stance leg's (the hip's sideways push) — to `u = u* - K (x - x*)`. Here `x*` is the
//! periodic gait at the touchdown with its inputs `u*`, and `K` the discrete LQR gain of
//! the step map's linearisation `x' - x* = A (x - x*) + B (u - u*)` (Riccati equation).
//!
//! With the aligner weakened step by step, the gait changes with it. [`gait_family`]
//! follows the periodic gait by continuation in the aligner's gains down to zero, each
//! with its own `K`, and [`StepLqr`] interpolates between them by the aligner's current
//! stiffness (gain scheduling). At zero the heading is a symmetry and drops out of the
//! map; the walker may turn, and the controller keeps it walking whatever its heading.
//!
//! [`GaitFamily`] is a family as a product: the gaits together with the model, the
//! controller parameters and the options they were computed for, so a stored family can
//! refuse a walk it was not made for ([`GaitFamily::check`]). The default family
//! ([`GaitFamily::default_3d`]) is embedded from `data/family3d.json`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use strider_biped::layout::mirror_state;
use strider_biped::sim::Simulation;
use strider_biped::{AlignerParams, Biped, BipedConfig, Side, SimulationOptions};
use strider_numerics::{dare, sorted_eigenvalues, spectral_radius};

use crate::controller::{Phase, WalkingController};
use crate::gait::{
    find_gait, input_jacobian, GaitOptions, GaitState, PeriodicGait, Section, SectionEvent,
};
use crate::orbit_lqr::{orbit_lqr, OrbitLqr, OrbitPolicy};
use crate::params::WalkParams;
use crate::walk::StepPolicy;
use crate::GaitError;

/// Weights of the LQR cost `sum x'Qx + u'Ru` per step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LqrWeights {
    /// Weight of the torso height and the angles (per rad^2 or m^2).
    pub angles: f64,
    /// Weight of the velocities (per (rad/s)^2 or (m/s)^2).
    pub rates: f64,
    /// Weight of the swing splay input (per rad^2).
    pub inputs: f64,
    /// Weight of the stance splay input relative to the swing one (1 = equal).
    #[serde(default = "one")]
    pub stance_input: f64,
}

fn one() -> f64 {
    1.0
}

impl LqrWeights {
    /// The weights of the several-decisions-a-step controller at the aligner-off gait,
    /// from a CMA-ES over seeded disturbance runs (`examples/search_lqr.rs`: 48 candidates,
    /// 8 noise runs of 0.03-0.05 m/s and 4 sideways pushes of 0.08-0.2 m/s each; rounded to 3
    /// digits), with [`ORBIT_SPLAY_RANGE`].
    pub fn orbit_tuned() -> Self {
        LqrWeights {
            angles: 1.0,
            rates: 2.09,
            inputs: 23.3,
            stance_input: 0.130,
        }
    }
}

/// Splay bound (rad, +-) of the several-decisions-a-step controller, from the same search
/// as [`LqrWeights::orbit_tuned`].
pub const ORBIT_SPLAY_RANGE: f64 = 0.406;

fn default_orbit_splay() -> f64 {
    0.25
}

impl Default for LqrWeights {
    fn default() -> Self {
        LqrWeights {
            angles: 1.0,
            rates: 0.1,
            inputs: 1.0,
            stance_input: 1.0,
        }
    }
}

/// One periodic gait of the family and its step-to-step controller.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LqrGait {
    /// The aligner's gains of this gait.
    pub aligner: AlignerParams,
    /// The map's coordinates.
    pub section: Section,
    /// Where the map's section, and so the controller's decision, lies.
    #[serde(default)]
    pub at: SectionEvent,
    /// The gait's state at the section (state-1 touchdown or state-2 pass) (`splay` are its inputs `u*`: swing
    /// (left) then stance (right) leg).
    pub state: GaitState,
    /// `x*`: [`LqrGait::state`] in the section's coordinates.
    pub x_star: Vec<f64>,
    /// The LQR gain `K` (2 rows: swing, stance splay), row-major.
    pub gain: Vec<Vec<f64>>,
    /// The weights `K` was designed with.
    pub weights: LqrWeights,
    /// The step map's Jacobian `A` at the gait, row-major.
    pub a: Vec<Vec<f64>>,
    /// Its input Jacobian `B` (columns: swing, stance splay), row-major.
    pub b: Vec<Vec<f64>>,
    /// Step time (s).
    pub step_time: f64,
    /// Newton's residual at the gait.
    pub residual: f64,
    /// Open-loop multipliers `[re, im]`, largest first.
    pub open_loop: Vec<[f64; 2]>,
    /// Closed-loop multipliers (eigenvalues of `A - B K`), largest first.
    pub closed_loop: Vec<[f64; 2]>,
}

pub(crate) fn to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

pub(crate) fn from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let n = rows.len();
    let m = rows.first().map_or(0, |r| r.len());
    DMatrix::from_fn(n, m, |i, j| rows[i][j])
}

/// The cost matrices `Q` (n x n) and `R` (2 x 2) of `weights` in `section`; the error
/// names a bad weight.
pub(crate) fn weight_matrices(
    n: usize,
    section: Section,
    weights: &LqrWeights,
) -> Result<(DMatrix<f64>, DMatrix<f64>), GaitError> {
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    let pos = |v: f64| v.is_finite() && v > 0.0;
    let valid =
        ok(weights.angles) && ok(weights.rates) && pos(weights.inputs) && pos(weights.stance_input);
    if !valid {
        return Err(GaitError::Params(format!(
            "LQR weights {weights:?}; accepted: angles, rates >= 0, inputs, stance_input > 0"
        )));
    }
    let mut q = DMatrix::zeros(n, n);
    let rates = section.rates();
    for i in 0..n {
        q[(i, i)] = if rates.contains(&i) {
            weights.rates
        } else {
            weights.angles
        };
    }
    if matches!(section, Section::Heading { free_heading: true }) {
        q[(Section::YAW, Section::YAW)] = 0.0;
    }
    let mut r = DMatrix::identity(2, 2) * weights.inputs;
    r[(1, 1)] *= weights.stance_input;
    Ok((q, r))
}

/// The LQR gain and closed-loop matrix of `(a, b)` under `weights` in `section`.
fn lqr_design(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    section: Section,
    weights: &LqrWeights,
) -> Result<(DMatrix<f64>, DMatrix<f64>), GaitError> {
    let (q, r) = weight_matrices(a.nrows(), section, weights)?;
    let k = dare(a, b, &q, &r).map_err(|e| {
        GaitError::Params(format!(
            "LQR: {e} (the step map is not stabilisable by the splays)"
        ))
    })?;
    let closed = a - b * &k;
    Ok((k, closed))
}

impl LqrGait {
    /// The same gait with `K` designed anew for `weights` (no simulation: `A`, `B` are
    /// stored).
    pub fn redesign(&self, weights: &LqrWeights) -> Result<LqrGait, GaitError> {
        let a = from_rows(&self.a);
        let b = from_rows(&self.b);
        let (k, closed) = lqr_design(&a, &b, self.section, weights)?;
        Ok(LqrGait {
            gain: to_rows(&k),
            weights: *weights,
            closed_loop: sorted_eigenvalues(&closed),
            ..self.clone()
        })
    }

    /// Largest modulus of the open-loop multipliers.
    pub fn open_loop_radius(&self) -> f64 {
        spectral_radius(&self.open_loop)
    }

    /// Largest modulus of the closed-loop multipliers.
    pub fn closed_loop_radius(&self) -> f64 {
        spectral_radius(&self.closed_loop)
    }
}

/// Options of [`gait_family`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FamilyOptions {
    /// The gait finder's options (its `section` is set per gait).
    pub gait: GaitOptions,
    /// LQR weights.
    pub weights: LqrWeights,
    /// Steps of the walk that gives the first guess (at the first aligner level).
    pub guess_steps: usize,
}

impl Default for FamilyOptions {
    fn default() -> Self {
        FamilyOptions {
            gait: GaitOptions {
                eps: 1e-5,
                ..GaitOptions::default()
            },
            weights: LqrWeights::default(),
            guess_steps: 20,
        }
    }
}

/// The section for an aligner setting: the heading is free when the aligner is off.
pub fn section_for(aligner: AlignerParams) -> Section {
    Section::Heading {
        free_heading: aligner.kp == 0.0 && aligner.kd == 0.0,
    }
}

/// The LQR gain and closed-loop multipliers of a periodic gait.
pub fn design(
    biped: &Biped,
    params: &WalkParams,
    gait: &PeriodicGait,
    opts: &GaitOptions,
    weights: &LqrWeights,
) -> Result<LqrGait, GaitError> {
    let section = opts.section;
    let x = section.coords(&gait.state.y);
    let a = &gait.jacobian;
    let b = input_jacobian(biped, params, &gait.state, &x, opts)?;
    let (k, closed) = lqr_design(a, &b, section, weights)?;
    Ok(LqrGait {
        aligner: params.aligner,
        section,
        at: opts.at,
        state: gait.state.clone(),
        x_star: x.iter().copied().collect(),
        gain: to_rows(&k),
        weights: *weights,
        a: to_rows(a),
        b: to_rows(&b),
        step_time: gait.step_time,
        residual: gait.residual,
        open_loop: gait.multipliers.clone(),
        closed_loop: sorted_eigenvalues(&closed),
    })
}

/// The periodic 3D gait and its LQR controller at each aligner setting of `levels`, in
/// order, each found by Newton from the previous one (continuation); the first guess is
/// a walk of `opts.guess_steps` steps at `levels[0]` with fixed splays, so that level must
/// walk stably. `progress` is called after each gait.
pub fn gait_family(
    biped: &Biped,
    params: &WalkParams,
    levels: &[AlignerParams],
    opts: &FamilyOptions,
    mut progress: impl FnMut(&LqrGait),
) -> Result<Vec<LqrGait>, GaitError> {
    let Some(first) = levels.first() else {
        return Err(GaitError::Params(
            "gait family: no aligner levels; accepted: at least one".into(),
        ));
    };
    if params.mode != crate::params::WalkMode::ThreeD {
        return Err(GaitError::Params(
            "gait family: params.mode = 2d; accepted: 3d (the splays are the inputs)".into(),
        ));
    }
    let mut p = *params;
    p.aligner = *first;
    let map = opts.gait.step_map(biped, &p);
    let mut guess = map.guess_from_walk(opts.guess_steps)?;
    if opts.gait.at == SectionEvent::Pass {
        guess = map.pass_after(&guess)?;
    }
    let mut family = Vec::with_capacity(levels.len());
    for level in levels {
        p.aligner = *level;
        let gopts = GaitOptions {
            section: section_for(*level),
            ..opts.gait
        };
        let gait = find_gait(biped, &p, &guess, &gopts).map_err(|e| {
            GaitError::Params(format!(
                "gait family at aligner kp = {}, kd = {}: {e}",
                level.kp, level.kd
            ))
        })?;
        let g = design(biped, &p, &gait, &gopts, &opts.weights)?;
        progress(&g);
        guess = gait.state;
        family.push(g);
    }
    Ok(family)
}

/// The gain-scheduled step-to-step controller over a gait family (a [`StepPolicy`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StepLqr {
    /// The family, in any order of aligner stiffness.
    pub family: Vec<LqrGait>,
    /// Bounds of the splay setpoints (rad): outside them the leg would hit the other one
    /// or leave the workspace the gait was linearised in.
    pub splay_range: (f64, f64),
    /// Every decision: (time, chosen swing and stance splay).
    #[serde(skip)]
    pub decisions: Vec<(f64, [f64; 2])>,
}

impl StepLqr {
    /// A controller over `family`, with splays bounded to `[-0.25, 0.25]` rad.
    pub fn new(family: Vec<LqrGait>) -> Result<Self, GaitError> {
        if family.is_empty() {
            return Err(GaitError::Params(
                "step LQR: empty gait family; accepted: at least one gait".into(),
            ));
        }
        if family.iter().any(|g| g.at != family[0].at) {
            return Err(GaitError::Params(
                "step LQR: the family mixes sections; accepted: all at touchdown or all at the pass"
                    .into(),
            ));
        }
        let mut family = family;
        family.sort_by(|a, b| a.aligner.kp.total_cmp(&b.aligner.kp));
        Ok(StepLqr {
            family,
            splay_range: (-0.25, 0.25),
            decisions: Vec::new(),
        })
    }

    /// The splay setpoints `[swing, stance]` for a state-1 (right-stance) touchdown state
    /// `y` at aligner stiffness `kp`: the two gaits around `kp` each give `u* - K (x - x*)`,
    /// blended linearly in `kp`.
    pub fn inputs(&self, y: &[f64], kp: f64) -> [f64; 2] {
        let f = &self.family;
        let (lo, hi, w) = kp_blend(f.len(), |i| f[i].aligner.kp, kp);
        let law = |g: &LqrGait| feedback(g.state.splay, &g.gain, &g.section.coords(y), &g.x_star);
        blend_clamped(law(&f[lo]), law(&f[hi]), w, self.splay_range)
    }
}

/// Where aligner stiffness `kp` falls among `n` levels of stiffness `kp_of(i)`
/// (increasing): the lower and upper level and the weight of the upper, for a linear
/// blend; outside the levels, the nearest one.
pub(crate) fn kp_blend(n: usize, kp_of: impl Fn(usize) -> f64, kp: f64) -> (usize, usize, f64) {
    let i = (0..n).position(|i| kp_of(i) > kp).unwrap_or(n);
    if i == 0 {
        (0, 0, 0.0)
    } else if i >= n {
        (n - 1, n - 1, 0.0)
    } else {
        let (a, b) = (kp_of(i - 1), kp_of(i));
        (i - 1, i, (kp - a) / (b - a))
    }
}

/// The linear law `u* - K (x - x*)` of the two splays.
pub(crate) fn feedback(
    u_star: [f64; 2],
    gain: &[Vec<f64>],
    x: &DVector<f64>,
    x_star: &[f64],
) -> [f64; 2] {
    let mut u = u_star;
    for (r, row) in gain.iter().enumerate() {
        u[r] -= row
            .iter()
            .zip(x.iter().zip(x_star))
            .map(|(k, (a, b))| k * (a - b))
            .sum::<f64>();
    }
    u
}

/// `(1 - w) a + w b`, each splay clamped to `range`.
pub(crate) fn blend_clamped(a: [f64; 2], b: [f64; 2], w: f64, range: (f64, f64)) -> [f64; 2] {
    let (min, max) = range;
    [
        (a[0] * (1.0 - w) + b[0] * w).clamp(min, max),
        (a[1] * (1.0 - w) + b[1] * w).clamp(min, max),
    ]
}

/// The state as the families see it, a right-stance one (mirrored when the left leg
/// stands), and the swing side it stands for.
pub(crate) fn right_stance_view(y: &[f64], stance: Side) -> (Vec<f64>, Side) {
    match stance {
        Side::Right => (y.to_vec(), Side::Left),
        Side::Left => (mirror_state(y), Side::Right),
    }
}

/// Sets the swing and stance splay setpoints `u` for the swing leg `swing`.
pub(crate) fn set_splays(ctrl: &mut WalkingController, swing: Side, u: [f64; 2]) {
    ctrl.splay_setpoints[swing.index()] = u[0];
    ctrl.splay_setpoints[swing.other().index()] = u[1];
}

impl StepLqr {
    fn decide(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        let (state, swing) = right_stance_view(sim.y.as_slice(), ctrl.phase.stance());
        let u = self.inputs(&state, ctrl.params.aligner.kp);
        set_splays(ctrl, swing, u);
        self.decisions.push((sim.t, u));
    }

    /// Where the family's section lies.
    pub fn at(&self) -> SectionEvent {
        self.family[0].at
    }
}

impl StepPolicy for StepLqr {
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        // A walk's start is a touchdown or a pass; decide where the section is.
        let at_pass = matches!(ctrl.phase, Phase::Two | Phase::Four);
        if (self.at() == SectionEvent::Pass) == at_pass {
            self.decide(sim, ctrl);
        }
    }

    fn decides_at_pass(&self) -> bool {
        self.at() == SectionEvent::Pass
    }

    fn at_pass(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.decide(sim, ctrl);
    }
}

/// The aligner levels of the default family: `kp` = 100, 50, 25, 12, 6, 3, 1, 0 N m/rad
/// with `kd = 0.13 kp` (the thesis' 3D ratio, 13/100).
pub fn default_levels() -> Vec<AlignerParams> {
    [100.0, 50.0, 25.0, 12.0, 6.0, 3.0, 1.0, 0.0]
        .iter()
        .map(|&kp| level(kp))
        .collect()
}

/// The aligner level of stiffness `kp` with the thesis' 3D damping ratio: `kd = 0.13 kp`.
pub fn level(kp: f64) -> AlignerParams {
    AlignerParams {
        kp,
        kd: 13.0 * kp / 100.0,
    }
}

/// A gait family with what it was computed for: the model, the controller parameters and
/// the options of the continuation (JSON: `data/family3d.json` is the default one).
///
/// The stored family was written by
///
/// ```text
/// strider biped gait --mode 3d --out out/family3d
/// cp out/family3d/family.json crates/strider-gait/data/family3d.json
/// ```
///
/// (default model, `WalkParams::three_d()`, levels [`default_levels`], touchdown section,
/// rtol 1e-8; 6–9 minutes on 2 cores). Regenerate it whenever the model or the 3D
/// controller's defaults change: the test `tests/lqr.rs` fails until then.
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
    /// ([`crate::orbit_lqr`]), in the order of `levels`; when present, the family's
    /// controller decides `pieces` times a step instead of once.
    #[serde(default)]
    pub orbits: Vec<OrbitLqr>,
    /// The splay bound (rad, +-) of the orbits' controller.
    #[serde(default = "default_orbit_splay")]
    pub orbit_splay_range: f64,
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

const DEFAULT_3D: &str = include_str!("../data/family3d.json");

impl GaitFamily {
    /// The family options of the stored default: central differences of 1e-4, Newton to
    /// 1e-7, touchdown section, default weights.
    pub fn default_options() -> FamilyOptions {
        let mut o = FamilyOptions::default();
        o.gait.eps = 1e-4;
        o.gait.tol = 1e-7;
        o
    }

    /// Relative tolerance of the stored default's integrations.
    pub const DEFAULT_RTOL: f64 = 1e-8;

    /// The embedded default family (`data/family3d.json`): the default model,
    /// `WalkParams::three_d()`, [`default_levels`], touchdown section, rtol 1e-8.
    pub fn default_3d() -> Result<GaitFamily, GaitError> {
        Self::from_json(DEFAULT_3D).map_err(|e| match e {
            GaitError::Family(m) => {
                GaitError::Family(format!("embedded (data/family3d.json): {m}"))
            }
            e => e,
        })
    }

    /// A family from its JSON.
    pub fn from_json(text: &str) -> Result<GaitFamily, GaitError> {
        let f: GaitFamily =
            serde_json::from_str(text).map_err(|e| GaitError::Family(format!("JSON: {e}")))?;
        if f.gaits.is_empty() {
            return Err(GaitError::Family(
                "JSON: no gaits; accepted: at least one".into(),
            ));
        }
        Ok(f)
    }

    /// Computes the family by [`gait_family`] for the model `config` and the controller
    /// `params` at each of `levels`, with the step-map integrations at `rtol` (and
    /// `atol = rtol / 100`, the other simulation options at their defaults). `progress` is
    /// called after each gait.
    pub fn compute(
        config: &BipedConfig,
        params: &WalkParams,
        levels: &[AlignerParams],
        rtol: f64,
        opts: &FamilyOptions,
        progress: impl FnMut(&LqrGait),
    ) -> Result<GaitFamily, GaitError> {
        if !(rtol > 0.0 && rtol < 1e-3) {
            return Err(GaitError::Params(format!(
                "gait family: rtol = {rtol}; accepted: 0 < rtol < 1e-3"
            )));
        }
        if let Some(l) = levels
            .iter()
            .find(|l| !(l.kp.is_finite() && l.kp >= 0.0 && l.kd.is_finite() && l.kd >= 0.0))
        {
            return Err(GaitError::Params(format!(
                "gait family: aligner level kp = {}, kd = {}; accepted: finite and >= 0",
                l.kp, l.kd
            )));
        }
        let simulation = SimulationOptions::default().with_rtol(rtol);
        let atol = simulation.atol;
        let biped = Biped::new(config.clone())?;
        let mut opts = *opts;
        opts.gait.simulation = simulation;
        let gaits = gait_family(&biped, params, levels, &opts, progress)?;
        let mut params = *params;
        params.aligner = levels[0];
        Ok(GaitFamily {
            biped: config.clone(),
            params,
            levels: levels.to_vec(),
            rtol,
            atol,
            eps: opts.gait.eps,
            tol: opts.gait.tol,
            at: opts.gait.at,
            weights: opts.weights,
            guess_steps: opts.guess_steps,
            gaits,
            pieces: 0,
            orbits: Vec::new(),
            orbit_splay_range: default_orbit_splay(),
        })
    }

    /// Refuses a family computed for another model or other controller parameters than
    /// `config` and `params`, naming every field that differs. Not compared: the aligner
    /// gains (the family's parameter) and the floor's shape (terrain the walk meets, like a
    /// step, is a disturbance to the gait, not its model).
    pub fn check(&self, config: &BipedConfig, params: &WalkParams) -> Result<(), GaitError> {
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
        Err(GaitError::Family(format!(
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

    /// The simulation options the family was computed with.
    pub fn simulation(&self) -> SimulationOptions {
        SimulationOptions {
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
    pub fn policy(&self, engage_after: usize) -> Result<LqrPolicy, GaitError> {
        if self.orbits.is_empty() {
            return Ok(LqrPolicy::Step(StepLqr::new(self.gaits.clone())?));
        }
        let mut p = OrbitPolicy::new(self.orbits.clone())?;
        p.engage_after = engage_after;
        p.splay_range = (-self.orbit_splay_range, self.orbit_splay_range);
        Ok(LqrPolicy::Orbit(p))
    }

    /// Cuts every gait into `pieces` pieces and designs its periodic LQR
    /// ([`crate::orbit_lqr::orbit_lqr`]) at the family's tolerances with `weights`, its
    /// controller bounded to `+-splay_range`, replacing any orbits it had. `progress` is
    /// called after each orbit.
    pub fn add_orbits(
        &mut self,
        pieces: usize,
        weights: &LqrWeights,
        splay_range: f64,
        mut progress: impl FnMut(&OrbitLqr),
    ) -> Result<(), GaitError> {
        if !(splay_range.is_finite() && splay_range > 0.0 && splay_range < 1.0) {
            return Err(GaitError::Params(format!(
                "orbit splay range = {splay_range}; accepted: 0 < range < 1 rad"
            )));
        }
        let biped = Biped::new(self.biped.clone())?;
        let mut orbits = Vec::with_capacity(self.gaits.len());
        for g in &self.gaits {
            let mut p = self.params;
            p.aligner = g.aligner;
            let opts = GaitOptions {
                eps: self.eps,
                section: section_for(g.aligner),
                simulation: self.simulation(),
                ..GaitOptions::default()
            };
            let o = orbit_lqr(&biped, &p, &g.state, g.step_time, pieces, &opts, weights).map_err(
                |e| {
                    GaitError::Params(format!(
                        "orbit at aligner kp = {}, kd = {}: {e}",
                        g.aligner.kp, g.aligner.kd
                    ))
                },
            )?;
            progress(&o);
            orbits.push(o);
        }
        self.pieces = pieces;
        self.orbits = orbits;
        self.orbit_splay_range = splay_range;
        Ok(())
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
