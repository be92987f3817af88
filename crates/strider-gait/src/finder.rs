//! The periodic-gait finder: Newton's method on `mirror(P(x)) - x = 0` over the step map,
//! with central-difference Jacobians whose columns run in parallel (rayon); the eigenvalues
//! of the map's Jacobian at the fixed point are the gait's step-to-step Floquet multipliers
//! (a stride's are their squares).

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;
use strider_biped::{Biped, MethodChoice, SimulationOptions};
use strider_walk::{GaitState, Section, SectionEvent, WalkParams};

use crate::step_map::StepMap;
use crate::GaitError;

/// A periodic gait and its multipliers.
#[derive(Clone, Debug, Serialize)]
pub struct PeriodicGait {
    /// The state at the state-1 touchdown.
    pub state: GaitState,
    /// Step time (s).
    pub step_time: f64,
    /// `|mirror(P(x)) - x|_inf` at the returned state.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Step-to-step Floquet multipliers `[re, im]`, largest modulus first.
    pub multipliers: Vec<[f64; 2]>,
    /// The map's Jacobian at the fixed point (`section.dim()` square: 27 for
    /// [`Section::World`], 26 for [`Section::Heading`]).
    #[serde(skip)]
    pub jacobian: DMatrix<f64>,
}

impl PeriodicGait {
    /// The gait in a few numbers, as `strider biped gait --mode 2d --json` prints it (and
    /// the Python binding returns): residual, iterations, step time, multipliers and the
    /// state `[q; v]`.
    pub fn summary(&self) -> PeriodicGaitSummary<'_> {
        PeriodicGaitSummary {
            residual: self.residual,
            iterations: self.iterations,
            step_time: self.step_time,
            multipliers: &self.multipliers,
            state: self.state.y.as_slice(),
        }
    }
}

/// See [`PeriodicGait::summary`].
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PeriodicGaitSummary<'a> {
    /// `|mirror(P(x)) - x|_inf`.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Step time (s).
    pub step_time: f64,
    /// Step-to-step Floquet multipliers `[re, im]`, largest modulus first.
    pub multipliers: &'a [[f64; 2]],
    /// `[q; v]` (29) at the state-1 touchdown.
    pub state: &'a [f64],
}

/// Options of the gait finder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitOptions {
    /// Newton stops when the residual is below this.
    pub tol: f64,
    /// Most Newton iterations.
    pub max_iter: usize,
    /// Central-difference step in map coordinates.
    pub eps: f64,
    /// Longest step allowed (s).
    pub max_step_time: f64,
    /// The map's coordinates.
    pub section: Section,
    /// Where the section lies.
    pub at: SectionEvent,
    /// How the steps are integrated.
    pub simulation: SimulationOptions,
}

impl Default for GaitOptions {
    fn default() -> Self {
        GaitOptions {
            tol: 1e-8,
            max_iter: 8,
            eps: 1e-5,
            max_step_time: 3.0,
            section: Section::World,
            at: SectionEvent::Touchdown,
            simulation: SimulationOptions::default(),
        }
    }
}

impl GaitOptions {
    /// The step map these options integrate, of `biped` under `params`.
    pub fn step_map<'a>(&self, biped: &'a Biped, params: &'a WalkParams) -> StepMap<'a> {
        StepMap::new(biped, params, &self.simulation, self.max_step_time)
    }
}

fn residual_of(
    biped: &Biped,
    params: &WalkParams,
    base: &GaitState,
    r: &DVector<f64>,
    opts: &GaitOptions,
) -> Result<(DVector<f64>, GaitState, f64), GaitError> {
    let start = GaitState {
        y: opts.section.state(r),
        mode: base.mode,
        splay: base.splay,
    };
    let (next, t) = opts.step_map(biped, params).step(&start, opts.at)?;
    Ok((opts.section.coords(&next.y) - r, next, t))
}

/// The map's Jacobian at `r` by central differences, columns in parallel.
pub fn map_jacobian(
    biped: &Biped,
    params: &WalkParams,
    base: &GaitState,
    r: &DVector<f64>,
    opts: &GaitOptions,
) -> Result<DMatrix<f64>, GaitError> {
    map_jacobian_with(biped, params, base, r, opts, &|_| {})
}

/// [`map_jacobian`], calling `on_column` with the number of columns done after each one
/// (from the worker threads, in any order of columns).
pub fn map_jacobian_with(
    biped: &Biped,
    params: &WalkParams,
    base: &GaitState,
    r: &DVector<f64>,
    opts: &GaitOptions,
    on_column: &(dyn Fn(usize) + Sync),
) -> Result<DMatrix<f64>, GaitError> {
    let n = opts.section.dim();
    let done = std::sync::atomic::AtomicUsize::new(0);
    parallel_columns(n, n, |k| {
        let mut rp = r.clone();
        let mut rm = r.clone();
        rp[k] += opts.eps;
        rm[k] -= opts.eps;
        let (gp, _, _) = residual_of(biped, params, base, &rp, opts)?;
        let (gm, _, _) = residual_of(biped, params, base, &rm, opts)?;
        on_column(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
        // Map Jacobian = d(g + r)/dr.
        Ok((gp + rp - gm - rm) / (2.0 * opts.eps))
    })
}

/// Progress of the gait finder ([`find_gait_with_progress`]): `done` of `total` items of
/// `stage`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FinderProgress {
    /// What is being computed.
    pub stage: FinderStage,
    /// Items done.
    pub done: usize,
    /// Items in the stage.
    pub total: usize,
}

/// A stage of the gait finder. Newton's iteration count is not known ahead (at most
/// [`GaitOptions::max_iter`]), so each Jacobian is a stage of its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FinderStage {
    /// The walk from the push start that gives the first guess (items: steps).
    GuessWalk,
    /// The map's Jacobian after `iteration` Newton steps (0: at the guess), where the
    /// residual is `residual` (items: columns, two step integrations each).
    Jacobian {
        /// Newton steps taken.
        iteration: usize,
        /// `|mirror(P(x)) - x|_inf` there.
        residual: f64,
    },
}

/// An `rows x cols` matrix whose column `k` is `column(k)`, the columns computed in
/// parallel (each is an independent simulation); the first error is returned.
pub fn parallel_columns(
    rows: usize,
    cols: usize,
    column: impl Fn(usize) -> Result<DVector<f64>, GaitError> + Sync,
) -> Result<DMatrix<f64>, GaitError> {
    let computed: Vec<Result<DVector<f64>, GaitError>> =
        (0..cols).into_par_iter().map(&column).collect();
    let mut m = DMatrix::zeros(rows, cols);
    for (k, c) in computed.into_iter().enumerate() {
        m.set_column(k, &c?);
    }
    Ok(m)
}

/// The map's sensitivity to its inputs, the splay setpoints of the step (columns: swing
/// then stance leg, i.e. `base.splay` left then right for a state-1 start), by central
/// differences of `eps` rad.
pub fn input_jacobian(
    biped: &Biped,
    params: &WalkParams,
    base: &GaitState,
    r: &DVector<f64>,
    opts: &GaitOptions,
) -> Result<DMatrix<f64>, GaitError> {
    parallel_columns(opts.section.dim(), 2, |k| {
        let mut bp = base.clone();
        let mut bm = base.clone();
        bp.splay[k] += opts.eps;
        bm.splay[k] -= opts.eps;
        let (gp, _, _) = residual_of(biped, params, &bp, r, opts)?;
        let (gm, _, _) = residual_of(biped, params, &bm, r, opts)?;
        Ok((gp - gm) / (2.0 * opts.eps))
    })
}

/// Finds the periodic gait near `guess` by Newton's method on `mirror(P(x)) - x = 0`:
/// [`GaitError::NotConverged`] when the residual is still above `opts.tol` after
/// `opts.max_iter` iterations, [`GaitError::NewtonStalled`] when no step decreases it.
pub fn find_gait(
    biped: &Biped,
    params: &WalkParams,
    guess: &GaitState,
    opts: &GaitOptions,
) -> Result<PeriodicGait, GaitError> {
    find_gait_with_progress(biped, params, guess, opts, &|_| {})
}

/// [`find_gait`], reporting each Jacobian column to `progress` (the result is the same).
pub fn find_gait_with_progress(
    biped: &Biped,
    params: &WalkParams,
    guess: &GaitState,
    opts: &GaitOptions,
    progress: &(dyn Fn(FinderProgress) + Sync),
) -> Result<PeriodicGait, GaitError> {
    let jacobian = |base: &GaitState, r: &DVector<f64>, iteration: usize, residual: f64| {
        let total = opts.section.dim();
        let stage = FinderStage::Jacobian {
            iteration,
            residual,
        };
        progress(FinderProgress {
            stage,
            done: 0,
            total,
        });
        map_jacobian_with(biped, params, base, r, opts, &|done| {
            progress(FinderProgress { stage, done, total })
        })
    };
    let mut r = opts.section.coords(&guess.y);
    let mut base = guess.clone();
    let (mut g, _, mut t) = residual_of(biped, params, &base, &r, opts)?;
    let mut iterations = 0;
    let mut jac = jacobian(&base, &r, 0, g.amax())?;
    while g.amax() > opts.tol && iterations < opts.max_iter {
        iterations += 1;
        let a = &jac - DMatrix::identity(r.len(), r.len());
        // Least squares through the SVD: the section direction makes (J - I) nearly
        // singular along time shifts, which a plain solve would amplify.
        let svd = a.svd(true, true);
        let dx = svd
            .solve(&(-&g), 1e-10 * svd.singular_values.max())
            .map_err(|e| GaitError::Params(format!("gait Newton step: {e}")))?;
        let mut lambda = 1.0;
        loop {
            let trial = &r + &dx * lambda;
            match residual_of(biped, params, &base, &trial, opts) {
                Ok((gt, nt, tt)) if gt.amax() < g.amax() => {
                    r = trial;
                    g = gt;
                    t = tt;
                    // The discrete state that comes with the new point; the splay
                    // setpoints are the map's inputs and stay as given.
                    base.mode = nt.mode;
                    break;
                }
                _ if lambda > 1.0 / 64.0 => lambda /= 2.0,
                _ => {
                    return Err(GaitError::NewtonStalled {
                        residual: g.amax(),
                        iteration: iterations,
                    })
                }
            }
        }
        jac = jacobian(&base, &r, iterations, g.amax())?;
    }
    // An iterate above the tolerance is not a periodic gait: say so rather than hand it
    // on (a family continued from it would drift off the orbit unnoticed).
    if g.amax() > opts.tol {
        return Err(GaitError::NotConverged {
            residual: g.amax(),
            tol: opts.tol,
            iterations,
        });
    }
    let multipliers = strider_numerics::sorted_eigenvalues(&jac);
    Ok(PeriodicGait {
        state: GaitState {
            y: opts.section.state(&r),
            mode: base.mode,
            splay: base.splay,
        },
        step_time: t,
        residual: g.amax(),
        iterations,
        multipliers,
        jacobian: jac,
    })
}

/// The periodic gait of a walk configuration, as one call ([`find_periodic_gait`]): the
/// thesis' 2D gait by default.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PeriodicGaitSpec {
    /// The model.
    pub model: strider_biped::BipedConfig,
    /// The controller's parameters.
    pub params: WalkParams,
    /// Relative tolerance of the step-map integrations (`atol = rtol / 100`), `0 < rtol <
    /// 1e-3`.
    pub rtol: f64,
    /// The step-map integrations' method (default: chosen by `rtol`).
    pub method: MethodChoice,
    /// Steps of the walk from the push start that gives the first guess (1 ..= 1000).
    pub guess_steps: usize,
}

impl Default for PeriodicGaitSpec {
    fn default() -> Self {
        PeriodicGaitSpec {
            model: strider_biped::BipedConfig::default(),
            params: WalkParams::two_d(),
            rtol: 1e-9,
            method: MethodChoice::Auto,
            guess_steps: 20,
        }
    }
}

/// The periodic gait `spec` describes: a walk of `guess_steps` from the push start, then
/// Newton on the step map in [`Section::World`] coordinates ([`find_gait`] with the
/// default [`GaitOptions`] at `spec.rtol`).
pub fn find_periodic_gait(spec: &PeriodicGaitSpec) -> Result<PeriodicGait, GaitError> {
    find_periodic_gait_with_progress(spec, &|_| {})
}

/// [`find_periodic_gait`], reporting the guess walk's steps and each Jacobian's columns to
/// `progress` (the result is the same).
pub fn find_periodic_gait_with_progress(
    spec: &PeriodicGaitSpec,
    progress: &(dyn Fn(FinderProgress) + Sync),
) -> Result<PeriodicGait, GaitError> {
    if !(spec.rtol > 0.0 && spec.rtol < 1e-3) {
        return Err(GaitError::Params(format!(
            "rtol = {}; accepted: 0 < rtol < 1e-3",
            spec.rtol
        )));
    }
    if !(1..=1000).contains(&spec.guess_steps) {
        return Err(GaitError::Params(format!(
            "guess_steps = {}; accepted: 1 ..= 1000",
            spec.guess_steps
        )));
    }
    spec.params.validate()?;
    let biped = Biped::new(spec.model.clone())?;
    let opts = GaitOptions {
        simulation: SimulationOptions {
            method: spec.method,
            ..SimulationOptions::default().with_rtol(spec.rtol)
        },
        ..GaitOptions::default()
    };
    let total = spec.guess_steps;
    let guess = opts
        .step_map(&biped, &spec.params)
        .guess_from_walk_with(total, |taken| {
            progress(FinderProgress {
                stage: FinderStage::GuessWalk,
                done: taken.min(total),
                total,
            })
        })?;
    find_gait_with_progress(&biped, &spec.params, &guess, &opts, progress)
}
