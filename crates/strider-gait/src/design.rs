//! Gait families for the step-to-step LQR: the periodic 3D gait followed by continuation
//! in the aligner's gains, the LQR designed at each ([`design`], [`gait_family`],
//! [`compute_family`]), and the orbits' periodic LQR ([`add_orbits`]). The results are the
//! data types of [`strider_walk::lqr`], whose policies walk with them.

use serde::{Deserialize, Serialize};
use strider_biped::{AlignerParams, Biped, BipedConfig, MethodChoice, SimulationOptions};
use strider_numerics::sorted_eigenvalues;
use strider_walk::lqr::law::to_rows;
use strider_walk::lqr::weights::default_orbit_splay;
use strider_walk::lqr::{lqr_design, GaitFamily, LqrGait, LqrWeights, OrbitLqr, ORBIT_SPLAY_RANGE};
use strider_walk::{GaitState, Section, SectionEvent, WalkMode, WalkParams};

use crate::finder::{find_gait, input_jacobian, GaitOptions, PeriodicGait};
use crate::orbit::orbit_lqr;
use crate::GaitError;

/// Options of [`gait_family`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FamilyOptions {
    /// The gait finder's options (its `section` is set per gait).
    pub gait: GaitOptions,
    /// LQR weights.
    pub weights: LqrWeights,
    /// Steps of the walk that gives the first guess (at the first aligner level).
    pub guess_steps: usize,
    /// The guess walk's push start `(v0, start_angle)` (m/s, rad); `None` = the walk
    /// runner's default. A preset's walker may need its own (the heel walker's 0.9 m/s).
    pub guess_push: Option<(f64, f64)>,
    /// Step-size control of the continuation ([`continue_gait`]): how many times a step
    /// between two levels may be halved when Newton fails there. 0 = each level straight
    /// from the previous one's state (no secant prediction, no halving).
    pub halvings: usize,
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
            guess_push: None,
            halvings: 0,
        }
    }
}

/// Most halvings of a continuation step ([`FamilyOptions::halvings`]): a step is cut to
/// no less than `2^-8` of the interval between two levels (bounded work: at most 256
/// intermediate gaits per interval).
pub const MAX_HALVINGS: usize = 8;

/// A converged point of a continuation: the aligner level and its periodic gait's state.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuationPoint {
    /// The aligner level.
    pub level: AlignerParams,
    /// The periodic gait's state at the section.
    pub state: GaitState,
}

/// Natural-parameter continuation with step-size control from the last point of `path`
/// to the aligner level `to`: each trial level's guess is the secant prediction through
/// the last two points of `path` (in the trial section's coordinates; the last point
/// alone when there is one), and when Newton fails there (stalls, ends above its
/// tolerance after `max_iter`, or the step map is undefined at its iterates) the step is
/// halved, up to `halvings` times; after a success
/// it doubles again. Every intermediate gait is appended to `path` and shown to
/// `on_substep`; the gait at `to` is returned (and appended too). Fails with the last
/// error, at the level it happened, when the step would be cut below `2^-halvings` of the
/// interval: a fold of the family (a multiplier through +1) or a gait that ends.
pub fn continue_gait(
    biped: &Biped,
    params: &WalkParams,
    path: &mut Vec<ContinuationPoint>,
    to: AlignerParams,
    opts: &GaitOptions,
    halvings: usize,
    on_substep: &mut dyn FnMut(AlignerParams, &PeriodicGait),
) -> Result<PeriodicGait, GaitError> {
    if halvings > MAX_HALVINGS {
        return Err(GaitError::Params(format!(
            "continuation halvings = {halvings}; accepted: 0 ..= {MAX_HALVINGS}"
        )));
    }
    let Some(start) = path.last().map(|p| p.level) else {
        return Err(GaitError::Params(
            "continuation: no converged gait to start from; accepted: at least one".into(),
        ));
    };
    let at = |t: f64| AlignerParams {
        kp: start.kp + t * (to.kp - start.kp),
        kd: start.kd + t * (to.kd - start.kd),
    };
    let min_dt = 0.5f64.powi(halvings as i32);
    let (mut t, mut dt) = (0.0, 1.0);
    let mut p = *params;
    loop {
        let level = if t + dt >= 1.0 { to } else { at(t + dt) };
        let gopts = GaitOptions {
            section: section_for(level),
            ..*opts
        };
        let guess = secant_guess(path, level, gopts.section);
        p.aligner = level;
        match find_gait(biped, &p, &guess, &gopts) {
            Ok(g) => {
                path.push(ContinuationPoint {
                    level,
                    state: g.state.clone(),
                });
                if level == to {
                    return Ok(g);
                }
                on_substep(level, &g);
                t += dt;
                dt = (2.0 * dt).min(1.0 - t);
            }
            Err(e) if dt * 0.5 < min_dt * (1.0 - 1e-12) || !retryable(&e) => {
                return Err(GaitError::AtLevel {
                    kp: level.kp,
                    kd: level.kd,
                    source: Box::new(e),
                })
            }
            Err(_) => dt *= 0.5,
        }
    }
}

/// Whether a smaller continuation step may succeed where this error happened.
fn retryable(e: &GaitError) -> bool {
    matches!(
        e,
        GaitError::NewtonStalled { .. }
            | GaitError::NotConverged { .. }
            | GaitError::StepUndefined(_)
            | GaitError::Walk(_)
    )
}

/// The guess at `level`: the secant through the last two points of `path` in `section`'s
/// coordinates, in the aligner stiffness (its damping when the stiffnesses are equal),
/// extrapolated by at most twice the last interval; the last point alone otherwise.
fn secant_guess(path: &[ContinuationPoint], level: AlignerParams, section: Section) -> GaitState {
    let b = &path[path.len() - 1];
    let Some(a) = path.len().checked_sub(2).map(|i| &path[i]) else {
        return b.state.clone();
    };
    let (pa, pb, pl) = if a.level.kp != b.level.kp {
        (a.level.kp, b.level.kp, level.kp)
    } else {
        (a.level.kd, b.level.kd, level.kd)
    };
    if pa == pb {
        return b.state.clone();
    }
    let s = ((pl - pb) / (pb - pa)).clamp(-2.0, 2.0);
    let (xa, xb) = (section.coords(&a.state.y), section.coords(&b.state.y));
    let x = &xb + (&xb - &xa) * s;
    GaitState {
        y: section.state(&x),
        mode: b.state.mode,
        splay: b.state.splay,
    }
}

/// The gait finder's options a family was computed with (its tolerances, section event and
/// integration; the section itself is set per level, [`section_for`]).
pub fn family_gait_options(family: &GaitFamily) -> GaitOptions {
    GaitOptions {
        eps: family.eps,
        tol: family.tol,
        at: family.at,
        simulation: family.simulation(),
        ..GaitOptions::default()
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
    progress: impl FnMut(&LqrGait),
) -> Result<Vec<LqrGait>, GaitError> {
    gait_family_continued(biped, params, levels, opts, Vec::new(), progress)
}

/// [`gait_family`] continuing after `done`, the gaits of the first `done.len()` levels
/// (from a checkpoint): the next level starts from the last one's state.
pub fn gait_family_continued(
    biped: &Biped,
    params: &WalkParams,
    levels: &[AlignerParams],
    opts: &FamilyOptions,
    done: Vec<LqrGait>,
    mut progress: impl FnMut(&LqrGait),
) -> Result<Vec<LqrGait>, GaitError> {
    let Some(first) = levels.first() else {
        return Err(GaitError::Params(
            "gait family: no aligner levels; accepted: at least one".into(),
        ));
    };
    if params.mode != WalkMode::ThreeD {
        return Err(GaitError::Params(
            "gait family: params.mode = 2d; accepted: 3d (the splays are the inputs)".into(),
        ));
    }
    if done.len() > levels.len() {
        return Err(GaitError::Params(format!(
            "gait family: {} gaits done of {} levels; accepted: at most one per level",
            done.len(),
            levels.len()
        )));
    }
    let mut p = *params;
    p.aligner = *first;
    let mut guess = match done.last() {
        Some(g) => g.state.clone(),
        None => {
            let map = opts.gait.step_map(biped, &p);
            let guess = match opts.guess_push {
                Some((v0, angle)) => map.guess_from_push(opts.guess_steps, v0, angle)?,
                None => map.guess_from_walk(opts.guess_steps)?,
            };
            if opts.gait.at == SectionEvent::Pass {
                map.pass_after(&guess)?
            } else {
                guess
            }
        }
    };
    let skip = done.len();
    let mut family = done;
    family.reserve(levels.len() - skip);
    // The continuation's path: the finished levels (the secant's two points).
    let mut path: Vec<ContinuationPoint> = family
        .iter()
        .map(|g| ContinuationPoint {
            level: g.aligner,
            state: g.state.clone(),
        })
        .collect();
    for level in &levels[skip..] {
        p.aligner = *level;
        let gopts = GaitOptions {
            section: section_for(*level),
            ..opts.gait
        };
        let gait = if opts.halvings > 0 && !path.is_empty() {
            // Secant guesses and step halving from the path; only the levels are kept, the
            // intermediate gaits just carry the path.
            continue_gait(
                biped,
                &p,
                &mut path,
                *level,
                &opts.gait,
                opts.halvings,
                &mut |_, _| {},
            )?
        } else {
            let g = find_gait(biped, &p, &guess, &gopts).map_err(|e| GaitError::AtLevel {
                kp: level.kp,
                kd: level.kd,
                source: Box::new(e),
            })?;
            path.push(ContinuationPoint {
                level: *level,
                state: g.state.clone(),
            });
            g
        };
        // The secant needs the last two points only.
        path.drain(..path.len().saturating_sub(2));
        let g = design(biped, &p, &gait, &gopts, &opts.weights)?;
        progress(&g);
        guess = gait.state;
        family.push(g);
    }
    Ok(family)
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

/// The family options of the stored default: central differences of 1e-4, Newton to
/// 1e-7, touchdown section, default weights.
pub fn stored_default_options() -> FamilyOptions {
    let mut o = FamilyOptions::default();
    o.gait.eps = 1e-4;
    o.gait.tol = 1e-7;
    o
}

/// Everything a gait family's computation needs; [`compute_family`] validates it.
/// `Default` is the stored default (`data/family3d.json` of `strider-walk`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FamilySpec {
    /// The model.
    pub model: BipedConfig,
    /// The 3D controller's parameters (their `aligner` is replaced by each level's).
    pub params: WalkParams,
    /// The aligner settings of the continuation, in order; the first must walk stably with
    /// fixed splays.
    pub levels: Vec<AlignerParams>,
    /// Where the step map's section (and the LQR's decision) lies.
    pub at: SectionEvent,
    /// Relative tolerance of the step-map integrations (`atol = rtol / 100`).
    pub rtol: f64,
    /// The step-map integrations' method (default: chosen by `rtol`).
    pub method: MethodChoice,
    /// Central-difference step of the Jacobians (map coordinates, rad for the splays).
    pub eps: f64,
    /// Newton's tolerance on the residual.
    pub tol: f64,
    /// The one-decision LQR's weights.
    pub weights: LqrWeights,
    /// Steps of the walk that gives the first guess.
    pub guess_steps: usize,
    /// The guess walk's push start `[v0, start_angle]` (m/s, rad); `None` = the walk
    /// runner's default (a preset's own, e.g. `thesis-3d`'s 0.9 m/s, from the CLI's
    /// `--preset`).
    #[serde(default)]
    pub guess_push: Option<[f64; 2]>,
    /// Decisions per step of the walk's controller: 1 = once at the section; `n > 1` = the
    /// periodic LQR at the touchdown and `n - 1` equally spaced times after it.
    pub pieces: usize,
    /// The periodic LQR's weights.
    pub orbit_weights: LqrWeights,
    /// Its splay bound (rad, +-).
    pub orbit_splay_range: f64,
    /// Step-size control of the continuation between levels ([`FamilyOptions::halvings`],
    /// 0 ..= [`MAX_HALVINGS`]; 0 = each level straight from the previous one).
    #[serde(default)]
    pub halvings: usize,
}

impl Default for FamilySpec {
    fn default() -> Self {
        let o = stored_default_options();
        FamilySpec {
            model: BipedConfig::default(),
            params: WalkParams::three_d(),
            levels: default_levels(),
            at: o.gait.at,
            rtol: GaitFamily::DEFAULT_RTOL,
            method: MethodChoice::Auto,
            eps: o.gait.eps,
            tol: o.gait.tol,
            weights: o.weights,
            guess_steps: o.guess_steps,
            guess_push: None,
            pieces: 9,
            orbit_weights: LqrWeights::orbit_tuned(),
            orbit_splay_range: ORBIT_SPLAY_RANGE,
            halvings: 0,
        }
    }
}

impl FamilySpec {
    /// Most aligner levels of one family.
    pub const MAX_LEVELS: usize = 200;

    /// Checks every value; the error names the first bad one and its accepted range.
    pub fn validate(&self) -> Result<(), GaitError> {
        let bad = |m: String| Err(GaitError::Params(format!("gait family: {m}")));
        if !(self.rtol > 0.0 && self.rtol < 1e-3) {
            return bad(format!("rtol = {}; accepted: 0 < rtol < 1e-3", self.rtol));
        }
        if !(self.eps.is_finite() && self.eps > 0.0 && self.eps < 0.1) {
            return bad(format!("eps = {}; accepted: 0 < eps < 0.1", self.eps));
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return bad(format!("tol = {}; accepted: finite and > 0", self.tol));
        }
        if self.levels.is_empty() {
            return bad("no aligner levels; accepted: at least one".into());
        }
        if self.levels.len() > Self::MAX_LEVELS {
            // Each level is a periodic gait (about a minute): bounded work.
            return bad(format!(
                "levels = {} aligner levels; accepted: 1 ..= {}",
                self.levels.len(),
                Self::MAX_LEVELS
            ));
        }
        if let Some(l) = self
            .levels
            .iter()
            .find(|l| !(l.kp.is_finite() && l.kp >= 0.0 && l.kd.is_finite() && l.kd >= 0.0))
        {
            return bad(format!(
                "aligner level kp = {}, kd = {}; accepted: finite and >= 0",
                l.kp, l.kd
            ));
        }
        if !(1..=12).contains(&self.pieces) || (self.pieces > 1 && self.at == SectionEvent::Pass) {
            return bad(format!(
                "pieces = {}; accepted: 1 ..= 12, and 1 with the pass section",
                self.pieces
            ));
        }
        if !(1..=1000).contains(&self.guess_steps) {
            return bad(format!(
                "guess_steps = {}; accepted: 1 ..= 1000",
                self.guess_steps
            ));
        }
        if self.halvings > MAX_HALVINGS {
            return bad(format!(
                "halvings = {}; accepted: 0 ..= {MAX_HALVINGS}",
                self.halvings
            ));
        }
        self.params.validate()?;
        Ok(())
    }

    /// The continuation's options.
    pub fn options(&self) -> FamilyOptions {
        let mut o = FamilyOptions::default();
        o.gait.eps = self.eps;
        o.gait.tol = self.tol;
        o.gait.at = self.at;
        o.weights = self.weights;
        o.guess_steps = self.guess_steps;
        o.guess_push = self.guess_push.map(|[v0, a]| (v0, a));
        o.halvings = self.halvings;
        o
    }
}

/// What [`compute_family`] has just finished.
#[derive(Clone, Copy, Debug)]
pub enum FamilyProgress<'a> {
    /// A gait of the continuation, with its one-decision LQR.
    Gait(&'a LqrGait),
    /// An orbit with its periodic LQR.
    Orbit(&'a OrbitLqr),
    /// A checkpoint held this many finished gaits and orbits (reported once, first).
    Resumed {
        /// Gaits taken from the checkpoint.
        gaits: usize,
        /// Orbits taken from the checkpoint.
        orbits: usize,
    },
}

/// The gait family `spec` describes: the periodic gait at each aligner level by
/// continuation, its step-to-step LQR and, with `spec.pieces > 1`, its orbit's periodic
/// LQR. `progress` is called after each gait and each orbit.
pub fn compute_family(
    spec: &FamilySpec,
    progress: impl FnMut(FamilyProgress<'_>),
) -> Result<GaitFamily, GaitError> {
    compute_family_resumable(spec, None, progress)
}

/// [`compute_family`] with a checkpoint: each gait and each orbit is appended to
/// `checkpoint` (fingerprinted with the spec and the crate version, floats as exact bits)
/// as it is finished. A rerun with the same file takes the finished levels from it,
/// reports them once as [`FamilyProgress::Resumed`], and continues the continuation from
/// the last one: the family is bit for bit that of an uninterrupted run.
pub fn compute_family_resumable(
    spec: &FamilySpec,
    checkpoint: Option<&std::path::Path>,
    mut progress: impl FnMut(FamilyProgress<'_>),
) -> Result<GaitFamily, GaitError> {
    use strider_search::checkpoint::{decode_exact, encode_exact, Checkpoint, CheckpointError};
    let ck = |e: CheckpointError| GaitError::Walk(strider_walk::WalkError::Checkpoint(e));
    let path = checkpoint.map_or(String::new(), |p| p.display().to_string());
    spec.validate()?;
    let fingerprint = format!(
        "strider-gait {} compute_family {}",
        env!("CARGO_PKG_VERSION"),
        serde_json::to_string(spec).unwrap_or_default()
    );
    let (mut ckpt, records) = match checkpoint {
        Some(p) => {
            let (c, r) = Checkpoint::open(p, &fingerprint).map_err(ck)?;
            (Some(c), r)
        }
        None => (None, Vec::new()),
    };
    let (mut done_gaits, mut done_orbits) = (Vec::new(), Vec::new());
    // A record of the right run that does not decode: a damaged file.
    let bad = |_: String| ck(CheckpointError::Stale { path: path.clone() });
    for r in &records {
        if let Some(j) = r.strip_prefix("gait ") {
            done_gaits.push(decode_exact::<LqrGait>(j).map_err(bad)?);
        } else if let Some(j) = r.strip_prefix("orbit ") {
            done_orbits.push(decode_exact::<OrbitLqr>(j).map_err(bad)?);
        }
    }
    if !records.is_empty() {
        progress(FamilyProgress::Resumed {
            gaits: done_gaits.len(),
            orbits: done_orbits.len(),
        });
    }
    let mut write_error: Option<GaitError> = None;
    let mut record = |kind: &str, line: Result<String, String>| {
        if let (Some(c), None) = (ckpt.as_mut(), &write_error) {
            let r = line
                .map_err(|message| CheckpointError::Io {
                    path: path.clone(),
                    message,
                })
                .and_then(|l| c.append(&[format!("{kind} {l}")]))
                .map_err(ck);
            if let Err(e) = r {
                write_error = Some(e);
            }
        }
    };
    let simulation = SimulationOptions {
        method: spec.method,
        ..SimulationOptions::default().with_rtol(spec.rtol)
    };
    let biped = Biped::new(spec.model.clone())?;
    let mut opts = spec.options();
    opts.gait.simulation = simulation;
    let gaits =
        gait_family_continued(&biped, &spec.params, &spec.levels, &opts, done_gaits, |g| {
            record("gait", encode_exact(g));
            progress(FamilyProgress::Gait(g))
        })?;
    let mut params = spec.params;
    params.aligner = spec.levels[0];
    let mut family = GaitFamily {
        biped: spec.model.clone(),
        params,
        levels: spec.levels.clone(),
        rtol: spec.rtol,
        atol: simulation.atol,
        method: spec.method,
        eps: opts.gait.eps,
        tol: opts.gait.tol,
        at: opts.gait.at,
        weights: opts.weights,
        guess_steps: opts.guess_steps,
        gaits,
        pieces: 0,
        orbits: Vec::new(),
        orbit_splay_range: default_orbit_splay(),
    };
    if spec.pieces > 1 {
        add_orbits_continued(
            &mut family,
            spec.pieces,
            &spec.orbit_weights,
            spec.orbit_splay_range,
            done_orbits,
            |o| {
                record("orbit", encode_exact(o));
                progress(FamilyProgress::Orbit(o))
            },
        )?;
    }
    if let Some(e) = write_error {
        return Err(e);
    }
    Ok(family)
}

/// Cuts every gait of `family` into `pieces` pieces and designs its periodic LQR
/// ([`crate::orbit::orbit_lqr`]) at the family's tolerances with `weights`, its controller
/// bounded to `+-splay_range`, replacing any orbits it had. `progress` is called after each
/// orbit.
pub fn add_orbits(
    family: &mut GaitFamily,
    pieces: usize,
    weights: &LqrWeights,
    splay_range: f64,
    progress: impl FnMut(&OrbitLqr),
) -> Result<(), GaitError> {
    add_orbits_continued(family, pieces, weights, splay_range, Vec::new(), progress)
}

/// [`add_orbits`] continuing after `done`, the orbits of the first `done.len()` gaits.
pub fn add_orbits_continued(
    family: &mut GaitFamily,
    pieces: usize,
    weights: &LqrWeights,
    splay_range: f64,
    done: Vec<OrbitLqr>,
    mut progress: impl FnMut(&OrbitLqr),
) -> Result<(), GaitError> {
    if !(splay_range.is_finite() && splay_range > 0.0 && splay_range < 1.0) {
        return Err(GaitError::Params(format!(
            "orbit splay range = {splay_range}; accepted: 0 < range < 1 rad"
        )));
    }
    let biped = Biped::new(family.biped.clone())?;
    let skip = done.len().min(family.gaits.len());
    let mut orbits = done;
    orbits.truncate(skip);
    for g in &family.gaits[skip..] {
        let mut p = family.params;
        p.aligner = g.aligner;
        let opts = GaitOptions {
            eps: family.eps,
            section: section_for(g.aligner),
            simulation: family.simulation(),
            ..GaitOptions::default()
        };
        let o =
            orbit_lqr(&biped, &p, &g.state, g.step_time, pieces, &opts, weights).map_err(|e| {
                GaitError::AtLevel {
                    kp: g.aligner.kp,
                    kd: g.aligner.kd,
                    source: Box::new(e),
                }
            })?;
        progress(&o);
        orbits.push(o);
    }
    family.pieces = pieces;
    family.orbits = orbits;
    family.orbit_splay_range = splay_range;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn heel_family() -> GaitFamily {
        GaitFamily::from_json(include_str!(
            "../../strider-walk/data/thesis-3d-family.json"
        ))
        .unwrap()
    }

    fn point(g: &LqrGait) -> ContinuationPoint {
        ContinuationPoint {
            level: g.aligner,
            state: g.state.clone(),
        }
    }

    #[test]
    fn secant_guess_extrapolates_linearly_in_the_sections_coordinates() {
        let f = heel_family();
        let section = f.gaits[0].section;
        let path = [point(&f.gaits[0]), point(&f.gaits[1])];
        let (xa, xb) = (
            section.coords(&path[0].state.y),
            section.coords(&path[1].state.y),
        );
        // kp 300 -> 200: 100 is one interval on, 250 half an interval back, -100 is three
        // on (clamped to two).
        for (kp, s) in [(100.0, 1.0), (250.0, -0.5), (0.0, 2.0), (-100.0, 2.0)] {
            let g = secant_guess(&path, level(kp), section);
            let want = &xb + (&xb - &xa) * s;
            let got = section.coords(&g.y);
            assert!((got - want).amax() < 1e-9, "kp {kp}");
            assert_eq!(g.splay, path[1].state.splay);
            assert_eq!(g.mode, path[1].state.mode);
        }
        // One point: the guess is that point.
        let g = secant_guess(&path[1..], level(100.0), section);
        assert_eq!(g, path[1].state);
        // Equal stiffness: the secant runs in the damping.
        let mut same_kp = path.clone();
        same_kp[1].level.kp = same_kp[0].level.kp;
        let g = secant_guess(
            &same_kp,
            AlignerParams {
                kp: 300.0,
                kd: 13.0,
            },
            section,
        );
        let s = (13.0 - 26.0) / (26.0 - 39.0);
        assert!((section.coords(&g.y) - (&xb + (&xb - &xa) * s)).amax() < 1e-9);
    }

    #[test]
    fn continue_gait_refuses_bad_options_naming_them() {
        let f = heel_family();
        let biped = Biped::new(f.biped.clone()).unwrap();
        let opts = GaitOptions::default();
        let mut path = vec![point(&f.gaits[3])];
        let e = continue_gait(
            &biped,
            &f.params,
            &mut path,
            level(0.0),
            &opts,
            9,
            &mut |_, _| {},
        )
        .unwrap_err();
        assert!(e.to_string().contains("halvings = 9"), "{e}");
        let e = continue_gait(
            &biped,
            &f.params,
            &mut Vec::new(),
            level(0.0),
            &opts,
            2,
            &mut |_, _| {},
        )
        .unwrap_err();
        assert!(e.to_string().contains("no converged gait"), "{e}");
        let spec = FamilySpec {
            halvings: MAX_HALVINGS + 1,
            ..FamilySpec::default()
        };
        let e = spec.validate().unwrap_err();
        assert!(e.to_string().contains("halvings = 9"), "{e}");
    }
}
