//! The simple walker's controller studies as library calls, what `strider simple walk |
//! design | region | compare` and `strider demo` run: the controller catalogue
//! ([`ControllerSpec`]), a controlled walk ([`controlled_walk`]) and its [`Trace`], the
//! closed-loop spectral radius along the family ([`eigen_vs_speed`]), a stability-region
//! map ([`region_map`]) and the comparison of every controller on the same cases
//! ([`compare`], thesis §3.6 and §4.2 on every variant), each returning a data structure
//! the CLI renders. Everything but the controlled walk and the demo is generic over the
//! variant ([`Walker`]); the point walker is one of them.

use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strider_simple::{
    family, find_cycle, invariant_gradient, CycleOptions, LimitCycle, SimpleWalker, SpeedSpec,
    StepRecord, Walker,
};
use strider_sweep::{Manifest, Shard};

use crate::controller::{AnyController, Controller, OpenLoop, StateFeedback, Symmetry};
use crate::design::{controllable_dim, default_poles, design_lqr, design_poles, Design};
use crate::sim::{
    closed_loop_jacobian, simulate, spectral_radius_off_family, Disturbances, FellInfo,
    HipObserver, RunOutcome, SimOptions, StepInfo,
};
use crate::sweep::{self, NoiseCell, RangeCell, RegionCell, RegionSpec};
use crate::{invalid, ControlError, SymmetryMode, DEFAULT_LINEAR_GAIN};

/// Which controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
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

impl ControllerKind {
    /// All, in report order.
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Open,
        ControllerKind::Pole,
        ControllerKind::Lqr,
        ControllerKind::Symmetry,
        ControllerKind::SymmetryLinear,
    ];
}

/// Default LQR weights `(Q, R)` (scalar times identity).
pub const DEFAULT_LQR_WEIGHTS: (f64, f64) = (1.0, 1.0);

/// A controller and its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    /// Which controller.
    pub kind: ControllerKind,
    /// Poles `(re, im)` of the pole placement (default [`default_poles`] of the controllable
    /// dimension: 0.1, 0, -0.1 for the point walker).
    pub poles: Option<Vec<(f64, f64)>>,
    /// LQR weights `(Q, R)` (default [`DEFAULT_LQR_WEIGHTS`]).
    pub lqr: Option<(f64, f64)>,
    /// Design the pole/LQR controller at this hip rate of the family (rad/s) instead of the
    /// walk's cycle.
    pub design_hip_rate: Option<f64>,
    /// Dimensionless gain `c` of the linear symmetry rule.
    pub gain: f64,
    /// The controller's model gravity (m/s^2; default the plant's): parameter mismatch.
    pub model_gravity: Option<f64>,
    /// The controller's model leg length (m; default the plant's).
    pub model_leg_length: Option<f64>,
    /// Aim the symmetry controllers at the design cycle's mid-stance `phi_splay_dot` instead
    /// of 0 (for variants whose cycles are not symmetric at mid-stance).
    pub symmetry_at_reference: bool,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec {
            kind: ControllerKind::Open,
            poles: None,
            lqr: None,
            design_hip_rate: None,
            gain: DEFAULT_LINEAR_GAIN,
            model_gravity: None,
            model_leg_length: None,
            symmetry_at_reference: false,
        }
    }
}

/// A controller of variant `W` and its design (for a pole or LQR controller).
pub type BuiltController<W, const N: usize, const M: usize> =
    (AnyController<W, N, M>, Option<Design<N>>);

impl ControllerSpec {
    /// The controller `kind` with its default settings.
    pub fn of(kind: ControllerKind) -> Self {
        ControllerSpec {
            kind,
            ..Default::default()
        }
    }

    /// The pole or LQR design (by [`ControllerSpec::lqr`] for [`ControllerKind::Lqr`],
    /// poles otherwise) about cycle `c` of the model walker `w`; the family's invariant
    /// (if the model has one) names the mode no placement moves.
    pub fn design<W: Walker<N, M>, const N: usize, const M: usize>(
        &self,
        w: &W,
        c: &LimitCycle<N, M>,
    ) -> Result<Design<N>, ControlError> {
        let grad = w
            .has_family()
            .then(|| invariant_gradient(w, &c.x_star, &c.u_star));
        match self.kind {
            ControllerKind::Lqr => {
                let (q, r) = self.lqr.unwrap_or(DEFAULT_LQR_WEIGHTS);
                design_lqr(c, q, r, grad)
            }
            _ => {
                let poles: Vec<(f64, f64)> = self
                    .poles
                    .clone()
                    .unwrap_or_else(|| default_poles(controllable_dim(c)));
                design_poles(c, &poles, grad)
            }
        }
    }

    /// The controller for a walk starting on cycle `start` of `plant`: designs are made on
    /// the controller's model (the mismatch settings) at the design hip rate (or the
    /// walk's).
    pub fn build<W: Walker<N, M>, const N: usize, const M: usize>(
        &self,
        plant: &W,
        start: &LimitCycle<N, M>,
    ) -> Result<BuiltController<W, N, M>, ControlError> {
        let mut model = plant.clone();
        if let Some(g) = self.model_gravity {
            model = model.with_gravity(g);
        }
        if let Some(l) = self.model_leg_length {
            model = model.with_leg_length(l);
        }
        let model = model.validated()?;
        if !(self.gain.is_finite() && self.gain > 0.0) {
            return Err(invalid(
                "gain",
                self.gain,
                "a finite dimensionless gain > 0",
            ));
        }
        // The cycle the designs (and a symmetry target) refer to, on the controller's model.
        let design_cycle = || -> Result<LimitCycle<N, M>, ControlError> {
            if self.design_hip_rate.is_none() && model == *plant {
                return Ok(*start);
            }
            let hd = self.design_hip_rate.unwrap_or(start.x_star[1]);
            let opts = CycleOptions::default();
            Ok(find_cycle(
                &model,
                start.u_star,
                SpeedSpec::HipRate(hd),
                &opts,
            )?)
        };
        let target = if self.symmetry_at_reference {
            design_cycle()?.midstance_splay_rate
        } else {
            0.0
        };
        let u = [start.u_star[0], start.u_star[1]];
        Ok(match self.kind {
            ControllerKind::Open => (AnyController::Open(OpenLoop { u }), None),
            ControllerKind::Pole | ControllerKind::Lqr => {
                let d = self.design(&model, &design_cycle()?)?;
                (
                    AnyController::Feedback(StateFeedback::from_design(&d)),
                    Some(d),
                )
            }
            ControllerKind::Symmetry => (
                AnyController::Symmetry(
                    Symmetry::predictive(model, u[0], sweep::sweep_stride_options())
                        .with_target(target),
                ),
                None,
            ),
            ControllerKind::SymmetryLinear => (
                AnyController::Symmetry(
                    Symmetry::linear(model, u[0], self.gain).with_target(target),
                ),
                None,
            ),
        })
    }
}

/// The five controllers about cycle `c` of `plant`, each [`ControllerKind`] with the settings
/// of `template` (weights, gain, the controller's model), in report order.
pub fn all_controllers<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    c: &LimitCycle<N, M>,
    template: &ControllerSpec,
) -> Result<Vec<BuiltController<W, N, M>>, ControlError> {
    ControllerKind::ALL
        .iter()
        .map(|&kind| {
            ControllerSpec {
                kind,
                ..template.clone()
            }
            .build(plant, c)
        })
        .collect()
}

/// A controlled walk of the simple walker from one of its limit cycles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlledWalkSpec {
    /// The plant.
    pub walker: SimpleWalker,
    /// The cycle's foot placement `u*` (rad).
    pub u: [f64; 2],
    /// Which member of the family.
    pub speed: SpeedSpec,
    /// Steps to walk.
    pub steps: usize,
    /// Perturbation `(d phi_hip_dot, d phi_splay_dot)` of the start state (rad/s).
    pub perturb: Option<(f64, f64)>,
    /// The controller.
    pub controller: ControllerSpec,
    /// Pushes and noise.
    pub disturbances: Disturbances,
    /// Trajectory sample interval (s), if samples are wanted.
    pub sample_dt: Option<f64>,
    /// Measure mid-stance every step (for the per-step table), even if the controller does
    /// not need it.
    pub measure_midstance: bool,
}

/// What [`controlled_walk`] returns.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlledWalk {
    /// The cycle the walk started from.
    pub cycle: LimitCycle,
    /// The controller's design, for a pole or LQR controller.
    pub design: Option<Design>,
    /// The controller's name.
    pub controller: String,
    /// How the walk ended.
    pub outcome: RunOutcome,
    /// The mid-stance splay rate of every step (rad/s; NaN where not measured).
    pub midstance_splay_rate: Vec<f64>,
}

impl ControlledWalk {
    /// The walk's summary, as `strider simple walk --json` prints it.
    pub fn summary(&self) -> WalkSummary<'_> {
        WalkSummary::of(
            &self.outcome,
            &self.midstance_splay_rate,
            &self.controller,
            self.design.as_ref(),
        )
    }
}

/// A controlled walk in a few numbers: how it ended, the mid-stance splay rates, the
/// controller and its design. What `strider simple walk --json` prints and the Python
/// binding's `WalkResult.to_dict` returns (NaN rates serialise as null).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WalkSummary<'a> {
    /// Completed steps.
    pub steps_taken: usize,
    /// The fall, if it fell.
    pub fell: Option<&'a FellInfo>,
    /// State at the start of the next step (or at the fall).
    pub final_state: [f64; 4],
    /// Walk duration (s).
    pub time: f64,
    /// Mid-stance splay rate of every step (rad/s; NaN where not measured).
    pub midstance_splay_rate: &'a [f64],
    /// The controller's name.
    pub controller: &'a str,
    /// Its design, for a pole or LQR controller.
    pub design: Option<&'a Design>,
}

impl<'a> WalkSummary<'a> {
    /// The summary of a walk that ended as `outcome` (for walks run by [`simulate`] with
    /// a controller of the caller's own, e.g. one written in Python).
    pub fn of(
        outcome: &'a RunOutcome,
        midstance_splay_rate: &'a [f64],
        controller: &'a str,
        design: Option<&'a Design>,
    ) -> Self {
        WalkSummary {
            steps_taken: outcome.steps_taken,
            fell: outcome.fell.as_ref(),
            final_state: outcome.final_state,
            time: outcome.time,
            midstance_splay_rate,
            controller,
            design,
        }
    }
}

/// The limit cycle `u`, `speed` of `walker` (validated), with the default options.
pub fn cycle_of(
    walker: &SimpleWalker,
    u: [f64; 2],
    speed: SpeedSpec,
) -> Result<LimitCycle, ControlError> {
    let w = walker.validated()?;
    Ok(find_cycle(&w, u, speed, &CycleOptions::default())?)
}

impl ControlledWalkSpec {
    /// Checks the sample interval and the noise levels (the walker, cycle and controller are
    /// checked as they are built).
    pub fn validate(&self) -> Result<(), ControlError> {
        use strider_numerics::limits;
        limits::steps("steps", self.steps, 1)?;
        if let Some(dt) = self.sample_dt {
            // A walk lasts at most `steps` strides of at most `t_max` each.
            let horizon = self.steps as f64 * strider_hybrid::StrideOptions::default().t_max;
            limits::sample_dt("sample_dt", dt, horizon)?;
            if dt.is_infinite() {
                return Err(invalid("sample_dt", dt, "a finite time (s)"));
            }
        }
        let d = &self.disturbances;
        if let Some(p) = d.push.filter(|p| p.step >= self.steps) {
            // A push after the last step would silently never happen.
            return Err(invalid(
                "push step",
                p.step,
                &format!(
                    "0 ..= {} (a step of the {}-step walk)",
                    self.steps - 1,
                    self.steps
                ),
            ));
        }
        for (name, v) in [
            ("state noise", d.state_noise),
            ("placement noise", d.placement_noise),
            ("floor noise", d.floor_noise),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(name, v, "a sigma >= 0"));
            }
        }
        Ok(())
    }
}

/// Walks `spec`: finds the cycle, perturbs its state, builds the controller, and walks with
/// the disturbances, handing every step to `on_step` and every trajectory sample to
/// `observer` (if `spec.sample_dt` is set). Falling is an outcome, not an error.
pub fn controlled_walk(
    spec: &ControlledWalkSpec,
    on_step: &mut dyn FnMut(&StepInfo),
    observer: HipObserver<'_>,
) -> Result<ControlledWalk, ControlError> {
    spec.validate()?;
    let c = cycle_of(&spec.walker, spec.u, spec.speed)?;
    let d = &spec.disturbances;
    let w = spec.walker.validated()?;
    let mut x0 = c.x_star;
    if let Some((dh, ds)) = spec.perturb {
        x0[1] += dh;
        x0[3] += ds;
    }
    strider_simple::check_state(&x0)?;
    let (mut ctrl, design) = spec.controller.build(&w, &c)?;
    let opts = SimOptions {
        measure_midstance: spec.measure_midstance,
        nominal_step_time: c.step_time,
        ..Default::default()
    };
    let mut mids = Vec::new();
    let mut steps = |r: &StepInfo| {
        mids.push(r.midstance.map_or(f64::NAN, |m| m[3]));
        on_step(r);
    };
    let traj = spec.sample_dt.map(|dt| (dt, observer));
    let outcome = simulate(&w, &x0, spec.steps, &mut ctrl, d, &opts, &mut steps, traj);
    Ok(ControlledWalk {
        cycle: c,
        design,
        controller: ctrl.name(),
        outcome,
        midstance_splay_rate: mids,
    })
}

/// A controlled step as the record of a walk's per-step table.
pub fn step_record(w: &SimpleWalker, r: &StepInfo) -> StepRecord {
    StepRecord {
        k: r.k,
        t_start: r.t_start,
        x_start: r.x_start,
        u: r.u,
        step_time: r.step_time,
        x_minus: r.x_minus,
        x_plus: r.x_plus,
        stance_foot: r.world.stance_foot,
        stance_left: r.world.stance_left,
        energy: w.energy(&r.x_start),
        midstance: r.midstance,
    }
}

/// Samples of a [`Trace`]'s hip path (s).
pub const TRACE_SAMPLE_DT: f64 = 0.02;

/// A controlled walk recorded for figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trace<const N: usize = 4> {
    /// Controller name.
    pub name: String,
    /// World-frame hip path from above `(x, y)` (m), every [`TRACE_SAMPLE_DT`].
    pub hip: Vec<(f64, f64)>,
    /// Footprints `(x, y)` (m).
    pub feet: Vec<(f64, f64)>,
    /// `max |x_{k+1} - x_k|` per step: the step-to-step settling error.
    pub change: Vec<f64>,
    /// Mid-stance splay rate per step (rad/s).
    pub mids: Vec<f64>,
    /// How it ended.
    pub outcome: RunOutcome<N>,
}

/// Walks `steps` steps from `x0` with `ctrl` (about cycle `c`) and records a [`Trace`].
pub fn trace<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    c: &LimitCycle<N, M>,
    ctrl: &AnyController<W, N, M>,
    x0: &[f64; N],
    steps: usize,
    dist: &Disturbances,
) -> Trace<N> {
    let mut ctrl = ctrl.clone();
    let mut hip = Vec::new();
    let mut feet = Vec::new();
    let mut change = Vec::new();
    let mut mids = Vec::new();
    let mut obs = |_t: f64, h: [f64; 3], _x: &[f64; N]| hip.push((h[0], h[1]));
    let opts = SimOptions {
        nominal_step_time: c.step_time,
        measure_midstance: true,
        ..Default::default()
    };
    let outcome = simulate(
        w,
        x0,
        steps,
        &mut ctrl,
        dist,
        &opts,
        &mut |s| {
            feet.push((s.world.stance_foot[0], s.world.stance_foot[1]));
            change.push(
                (0..N)
                    .map(|i| (s.x_plus[i] - s.x_start[i]).abs())
                    .fold(0.0, f64::max),
            );
            mids.push(s.midstance.map_or(f64::NAN, |m| m[3]));
        },
        Some((TRACE_SAMPLE_DT, &mut obs)),
    );
    Trace {
        name: ctrl.name(),
        hip,
        feet,
        change,
        mids,
        outcome,
    }
}

/// One curve of [`eigen_vs_speed`]: `(speed m/s, spectral radius)` points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EigenCurve {
    /// What the curve is.
    pub name: String,
    /// `(speed, largest |eigenvalue|)` along the family.
    pub points: Vec<(f64, f64)>,
}

/// Spectral radius along the family (neutral eigenvalues 1 left out: the energy, and for
/// the symmetry controllers the step width as well): open loop (`|lambda|`), the
/// state-feedback designs made at one cycle (`A - B K`, exact), and each symmetry controller
/// of `ctrls` with its one setting (central differences of the closed-loop stride map, the
/// predictive form solved tightly so its placement is a smooth function). The family's
/// members are computed in parallel; a curve has a point wherever the cycle exists and the
/// closed loop's perturbed strides do not fall.
pub fn eigen_vs_speed<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u: [f64; M],
    hip_rates: &[f64],
    ctrls: &[BuiltController<W, N, M>],
) -> Vec<EigenCurve> {
    let fam = family(
        w,
        u,
        &hip_rates
            .iter()
            .map(|&h| SpeedSpec::HipRate(h))
            .collect::<Vec<_>>(),
        &CycleOptions::default(),
    );
    let tight = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
    let designs: Vec<&Design<N>> = ctrls.iter().filter_map(|(_, d)| d.as_ref()).collect();
    let symmetric: Vec<Symmetry<W, N, M>> = ctrls
        .iter()
        .filter_map(|(c, _)| match c {
            AnyController::Symmetry(s) => {
                let mut s = s.clone();
                s.stride = tight;
                if let SymmetryMode::Predictive { .. } = s.mode {
                    s.mode = SymmetryMode::Predictive {
                        max_iter: 30,
                        tol: 1e-13,
                    };
                }
                Some(s)
            }
            _ => None,
        })
        .collect();
    let curve = |name: String| EigenCurve {
        name,
        points: Vec::new(),
    };
    let mut out = vec![curve("open loop |lambda|".to_string())];
    for d in &designs {
        out.push(curve(format!("{} closed loop rho", d.method)));
    }
    for s in &symmetric {
        out.push(curve(format!("{} closed loop rho", s.name())));
    }
    // One row per member: the value of every curve (None: no point).
    let rows: Vec<Vec<Option<f64>>> = fam
        .par_iter()
        .map(|r| {
            let Ok(c) = r else {
                return vec![None; out.len()];
            };
            let mut row = vec![Some(c.lambda.0.hypot(c.lambda.1))];
            let b2 = nalgebra::SMatrix::<f64, N, 2>::from_fn(|i, j| c.b[(i, j)]);
            for d in &designs {
                row.push(Some(spectral_radius_off_family(&(c.a - b2 * d.k)).0));
            }
            for s in &symmetric {
                let mut s = AnyController::Symmetry(s.clone());
                row.push(
                    closed_loop_jacobian(w, &c.x_star, &mut s, &tight, 1e-5)
                        .map(|j| spectral_radius_off_family(&j).0),
                );
            }
            row
        })
        .collect();
    for (r, c) in rows.iter().zip(&fam) {
        let Ok(c) = c else { continue };
        for (curve, v) in out.iter_mut().zip(r) {
            if let Some(v) = v {
                curve.points.push((c.speed, *v));
            }
        }
    }
    out
}

/// Default half-widths `(DH, DS)` (rad/s) of a stability-region map's disturbances
/// `d phi_hip_dot in [-DH, DH]`, `d phi_splay_dot in [-DS, DS]`.
pub const REGION_HALF_WIDTHS: (f64, f64) = (0.6, 0.6);

/// One stability-region map and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionReport {
    /// The controller's name.
    pub controller: String,
    /// The map.
    pub spec: RegionSpec,
    /// The cells run, by index (`iy * grid + ix`): all of them, or one shard's.
    pub cells: Vec<RegionCell>,
    /// Fraction of the cells run that settled.
    pub fraction: f64,
    /// Plant strides integrated (the predictive controller's own predictions not counted).
    pub strides: usize,
    /// Wall time (s).
    pub seconds: f64,
}

impl RegionReport {
    /// The report of `cells` (any subset of the map, by index) of a map of `controller`.
    pub fn of(controller: String, spec: RegionSpec, cells: Vec<RegionCell>, seconds: f64) -> Self {
        let fraction =
            cells.iter().filter(|c| c.outcome.converged).count() as f64 / cells.len().max(1) as f64;
        let strides = cells.iter().map(|c| c.outcome.strides).sum();
        RegionReport {
            controller,
            spec,
            cells,
            fraction,
            strides,
            seconds,
        }
    }

    /// Cells that settled.
    pub fn settled(&self) -> usize {
        self.cells.iter().filter(|c| c.outcome.converged).count()
    }

    /// The map's outcome classes (0 fell, 1 walks, 2 settles; NaN: not run here), row `iy`
    /// by column `ix`.
    pub fn classes(&self) -> Vec<Vec<f64>> {
        let n = self.spec.grid;
        let mut v = vec![vec![f64::NAN; n]; n];
        for c in &self.cells {
            v[c.index / n][c.index % n] = c.outcome.class();
        }
        v
    }
}

/// The stability region of `ctrl` about cycle `c` of `w` ([`sweep::stability_region`]),
/// resumable through `csv` if given.
pub fn region_map<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    c: &LimitCycle<N, M>,
    ctrl: &AnyController<W, N, M>,
    spec: &RegionSpec,
    csv: Option<&Path>,
    progress: sweep::Progress<'_>,
) -> Result<RegionReport, ControlError> {
    let t0 = std::time::Instant::now();
    let cells = sweep::stability_region(w, c, ctrl, spec, csv, progress)?;
    let seconds = t0.elapsed().as_secs_f64();
    let cells: Vec<RegionCell> = cells.into_iter().flatten().collect();
    Ok(RegionReport::of(ctrl.name(), *spec, cells, seconds))
}

/// The engine name of a stability-region folder's manifest.
pub const REGION_ENGINE: &str = "simple-region";

/// What a stability-region folder's manifest records of the map: enough to render it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionFolderSpec {
    /// The controller's name.
    pub controller: String,
    /// The map.
    pub region: RegionSpec,
}

/// The manifest of shard `shard` of the stability region of `ctrl` about `c`: rows in
/// `region_<controller>.csv`.
pub fn region_manifest(
    w: &SimpleWalker,
    c: &LimitCycle,
    ctrl: &AnyController,
    spec: &RegionSpec,
    shard: Shard,
) -> Result<Manifest, ControlError> {
    let map = sweep::RegionMap::new(w, c, ctrl, spec)?;
    let folder = RegionFolderSpec {
        controller: ctrl.name(),
        region: *spec,
    };
    Ok(Manifest {
        engine: REGION_ENGINE.into(),
        fingerprint: map.fingerprint(),
        cells: map.cells(),
        shard,
        rows: format!("region_{}.csv", ctrl.name()),
        spec: serde_json::to_value(folder).map_err(|e| ControlError::Io {
            path: "manifest".into(),
            message: e.to_string(),
        })?,
    })
}

/// Shard `shard` of the stability region of `ctrl` about `c` in folder `dir` (its
/// manifest and rows file; a rerun resumes, a folder of another run is refused).
pub fn region_map_in(
    w: &SimpleWalker,
    c: &LimitCycle,
    ctrl: &AnyController,
    spec: &RegionSpec,
    shard: Shard,
    dir: &Path,
    progress: sweep::Progress<'_>,
) -> Result<RegionReport, ControlError> {
    let map = sweep::RegionMap::new(w, c, ctrl, spec)?;
    let manifest = region_manifest(w, c, ctrl, spec, shard)?;
    let t0 = std::time::Instant::now();
    let cells = manifest.run_in(dir, &|i| map.cell(i), progress)?;
    let seconds = t0.elapsed().as_secs_f64();
    let cells: Vec<RegionCell> = cells.into_iter().flatten().collect();
    Ok(RegionReport::of(ctrl.name(), *spec, cells, seconds))
}

/// The report of a merged stability-region map: `manifest`'s map with `cells`.
pub fn region_report_of_manifest(
    manifest: &Manifest,
    cells: Vec<RegionCell>,
) -> Result<RegionReport, ControlError> {
    let s: RegionFolderSpec =
        serde_json::from_value(manifest.spec.clone()).map_err(|e| ControlError::Io {
            path: format!("{} manifest", manifest.rows),
            message: format!("not a stability-region spec: {e}"),
        })?;
    Ok(RegionReport::of(s.controller, s.region, cells, 0.0))
}

/// Most cells of any one sweep of a comparison.
pub const MAX_COMPARE_CELLS: usize = 250_000;

/// Most steps of any one walk of a comparison.
pub const MAX_COMPARE_STEPS: usize = 10_000;

/// The comparison of every controller on the same cases ([`compare`]) for any variant (the
/// walker is passed beside it). `Default` is the thesis-scale one of the point walker, the
/// CLI's `strider simple compare`; [`CompareSpec::reduced`] the smaller one of the costlier
/// variants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompareSpec {
    /// The reference cycle's foot placement (rad).
    pub u: [f64; 2],
    /// The reference cycle's post-impact hip rate (rad/s).
    pub hip_rate: f64,
    /// Relative error of the controllers' model gravity for the mismatch maps.
    pub gravity_mismatch: f64,
    /// The stability-region maps.
    pub region: RegionSpec,
    /// Push phases (fraction of the step time).
    pub push_phases: Vec<f64>,
    /// Steps that must follow a push.
    pub push_steps: usize,
    /// Largest push tried (m/s).
    pub push_max: f64,
    /// Hip rates of the range of cycles (rad/s).
    pub range_hip_rates: Vec<f64>,
    /// Widths `u2` of the range of cycles (rad).
    pub range_u2: Vec<f64>,
    /// Steps of each range walk.
    pub range_steps: usize,
    /// The range walks' perturbation of `phi_splay_dot` (rad/s).
    pub range_perturb: f64,
    /// Noise levels (rad/s on the rates, rad on the placement).
    pub noise_sigmas: Vec<f64>,
    /// Seeded runs per noise level.
    pub noise_runs: usize,
    /// Most steps of a noise run.
    pub noise_steps: usize,
    /// Seed of the noise.
    pub noise_seed: u64,
    /// The noise level of the survival curves.
    pub survival_sigma: f64,
    /// Hip rates of the spectral radius along the family (rad/s).
    pub eigen_hip_rates: Vec<f64>,
    /// The traces' perturbation of `phi_splay_dot` (rad/s).
    pub trace_perturb: f64,
    /// Steps of the traces.
    pub trace_steps: usize,
    /// LQR weights `(Q, R)`.
    pub lqr: (f64, f64),
    /// Gain of the linear symmetry rule.
    pub linear_gain: f64,
    /// Aim the symmetry controllers at the reference cycle's mid-stance `phi_splay_dot`
    /// instead of 0 (for variants whose cycles are not symmetric).
    pub symmetry_at_reference: bool,
}

impl Default for CompareSpec {
    fn default() -> Self {
        CompareSpec {
            u: [-0.3, 0.05],
            hip_rate: 1.2,
            gravity_mismatch: 0.02,
            region: RegionSpec {
                grid: 61,
                dh: (-0.3, 0.3),
                ds: (-0.3, 0.3),
                steps: 50,
            },
            push_phases: (0..20).map(|i| i as f64 * 0.05).collect(),
            push_steps: 20,
            push_max: 1.0,
            range_hip_rates: (0..13).map(|i| 0.8 + 0.1 * i as f64).collect(),
            range_u2: (0..13).map(|i| 0.02 + 0.01 * i as f64).collect(),
            range_steps: 40,
            range_perturb: 0.02,
            noise_sigmas: vec![0.0, 0.002, 0.005, 0.01, 0.02, 0.04],
            noise_runs: 40,
            noise_steps: 100,
            noise_seed: 42,
            survival_sigma: 0.01,
            eigen_hip_rates: (0..25).map(|i| 0.8 + 0.05 * i as f64).collect(),
            trace_perturb: 0.05,
            trace_steps: 30,
            lqr: DEFAULT_LQR_WEIGHTS,
            linear_gain: DEFAULT_LINEAR_GAIN,
            symmetry_at_reference: false,
        }
    }
}

impl CompareSpec {
    /// The smaller comparison of the costlier variants (a stride of the feet with mass costs
    /// ~100 of the point walker's): 31 x 31 region, 10 push phases, 7 x 7 cycles, 20 noise
    /// runs, 13 hip rates for the spectrum.
    pub fn reduced() -> Self {
        let d = CompareSpec::default();
        CompareSpec {
            region: RegionSpec {
                grid: 31,
                ..d.region
            },
            push_phases: (0..10).map(|i| i as f64 * 0.1).collect(),
            range_hip_rates: (0..7).map(|i| 0.8 + 0.2 * i as f64).collect(),
            range_u2: (0..7).map(|i| 0.02 + 0.02 * i as f64).collect(),
            noise_runs: 20,
            eigen_hip_rates: (0..13).map(|i| 0.8 + 0.1 * i as f64).collect(),
            ..d
        }
    }

    /// The comparison of the model named `model` (the point walker's [`Default`], the
    /// variants' [`CompareSpec::reduced`]).
    pub fn for_model(model: strider_simple::ModelKind) -> Self {
        match model {
            strider_simple::ModelKind::Point => CompareSpec::default(),
            _ => CompareSpec::reduced(),
        }
    }

    /// Checks every size against [`MAX_COMPARE_CELLS`] / [`MAX_COMPARE_STEPS`] and every
    /// value's range; errors name the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        let g = self.region.grid;
        if g < 2 || g * g > MAX_COMPARE_CELLS {
            return Err(invalid(
                "region.grid",
                g,
                &format!("2..={} points per axis", MAX_COMPARE_CELLS.isqrt()),
            ));
        }
        let cells = [
            ("push_phases", self.push_phases.len()),
            ("range_hip_rates", self.range_hip_rates.len()),
            ("range_u2", self.range_u2.len()),
            ("noise_sigmas", self.noise_sigmas.len()),
            ("noise_runs", self.noise_runs),
            ("eigen_hip_rates", self.eigen_hip_rates.len()),
            (
                "range_hip_rates x range_u2",
                self.range_hip_rates.len() * self.range_u2.len(),
            ),
            (
                "noise_sigmas x noise_runs",
                self.noise_sigmas.len() * self.noise_runs,
            ),
        ];
        for (name, n) in cells {
            if !(1..=MAX_COMPARE_CELLS).contains(&n) {
                return Err(invalid(name, n, &format!("1..={MAX_COMPARE_CELLS} cells")));
            }
        }
        for (name, v) in [
            ("region.steps", self.region.steps),
            ("push_steps", self.push_steps),
            ("range_steps", self.range_steps),
            ("noise_steps", self.noise_steps),
            ("trace_steps", self.trace_steps),
        ] {
            if !(1..=MAX_COMPARE_STEPS).contains(&v) {
                return Err(invalid(name, v, &format!("1..={MAX_COMPARE_STEPS} steps")));
            }
        }
        if let Some(&p) = self.push_phases.iter().find(|p| !(0.0..1.0).contains(*p)) {
            return Err(invalid("push_phases", p, "phases in [0, 1)"));
        }
        let sigmas = self.noise_sigmas.iter().chain([&self.survival_sigma]);
        if let Some(&s) = sigmas.into_iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
            return Err(invalid("noise_sigmas", s, "finite sigmas >= 0"));
        }
        for (name, v) in [
            ("push_max", self.push_max),
            ("linear_gain", self.linear_gain),
            ("lqr Q", self.lqr.0),
            ("lqr R", self.lqr.1),
            ("gravity_mismatch + 1", 1.0 + self.gravity_mismatch),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "a finite value > 0"));
            }
        }
        Ok(())
    }

    /// The settings every controller of the comparison shares (`gravity`: the controllers'
    /// model gravity, m/s^2).
    fn controllers(&self, gravity: Option<f64>) -> ControllerSpec {
        ControllerSpec {
            lqr: Some(self.lqr),
            gain: self.linear_gain,
            model_gravity: gravity,
            symmetry_at_reference: self.symmetry_at_reference,
            ..Default::default()
        }
    }
}

/// Steps survived by the seeded runs at one noise level.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NoiseLevel {
    /// The level (rad/s on the rates, rad on the placement).
    pub sigma: f64,
    /// Mean steps to fall (censored at the most steps).
    pub mean_steps: f64,
    /// Steps taken by each run.
    pub steps_taken: Vec<usize>,
}

impl NoiseLevel {
    /// The fraction of runs still walking after `k` steps.
    pub fn surviving(&self, k: usize) -> f64 {
        self.steps_taken.iter().filter(|&&s| s >= k).count() as f64
            / self.steps_taken.len().max(1) as f64
    }
}

/// One controller's results in a [`CompareReport`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareRow {
    /// The controller's name.
    pub controller: String,
    /// Its stability region.
    pub region: RegionReport,
    /// Its stability region with the mismatched model.
    pub region_mismatch: RegionReport,
    /// Largest outward push survived per phase `(phase, dv m/s)`.
    pub push_outward: Vec<(f64, f64)>,
    /// Largest inward push survived per phase.
    pub push_inward: Vec<(f64, f64)>,
    /// The range of cycles, row `iw` (width) by column `ih` (hip rate).
    pub range: Vec<RangeCell>,
    /// Per noise level, labelled by its value.
    pub noise: Vec<NoiseLevel>,
}

fn min_of(v: &[(f64, f64)]) -> f64 {
    v.iter().map(|p| p.1).fold(f64::INFINITY, f64::min)
}

fn max_of(v: &[(f64, f64)]) -> f64 {
    v.iter().map(|p| p.1).fold(0.0, f64::max)
}

impl CompareRow {
    /// The noise level `sigma`, if it was run.
    pub fn noise_at(&self, sigma: f64) -> Option<&NoiseLevel> {
        self.noise.iter().find(|l| l.sigma == sigma)
    }

    /// Cycles of the range that exist, and of those the ones the walk settled on.
    pub fn range_counts(&self) -> (usize, usize) {
        let exist = self.range.iter().filter(|r| r.outcome.is_some()).count();
        let settled = self
            .range
            .iter()
            .filter(|r| r.outcome.as_ref().is_some_and(|o| o.converged))
            .count();
        (exist, settled)
    }

    /// Worst and best phase of the outward and the inward push `(out_worst, out_best,
    /// in_worst, in_best)` (m/s).
    pub fn push_extremes(&self) -> [f64; 4] {
        [
            min_of(&self.push_outward),
            max_of(&self.push_outward),
            min_of(&self.push_inward),
            max_of(&self.push_inward),
        ]
    }
}

/// Whether the family's cycles are symmetric at mid-stance (the property the symmetry
/// controllers build on: the thesis' point walker passes mid-stance with `phi_splay_dot = 0`
/// on every cycle).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SymmetryCheck {
    /// Cycles of the range of cycles that exist.
    pub cycles: usize,
    /// Largest `|phi_splay_dot|` at mid-stance among them (rad/s).
    pub max_midstance_splay_rate: f64,
    /// The same relative to each cycle's post-impact splay rate (the size of the sideways
    /// motion).
    pub max_relative: f64,
    /// Whether every cycle is symmetric (relative < [`SYMMETRIC_TOL`]).
    pub symmetric: bool,
}

/// The relative mid-stance splay rate below which a cycle counts as symmetric (the point
/// walker's are ~1e-12: the cycle search's tolerance).
pub const SYMMETRIC_TOL: f64 = 1e-8;

/// The mid-stance symmetry of `w`'s cycles at placements `(u1, u2)` for `u2` of `u2s` and the
/// hip rates `hip_rates` (found in parallel).
pub fn symmetry_check<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u1: f64,
    hip_rates: &[f64],
    u2s: &[f64],
) -> SymmetryCheck {
    let grid: Vec<(f64, f64)> = u2s
        .iter()
        .flat_map(|&u2| hip_rates.iter().map(move |&h| (h, u2)))
        .collect();
    let opts = CycleOptions::default();
    let mids: Vec<(f64, f64)> = grid
        .par_iter()
        .filter_map(|&(h, u2)| {
            let u = w.input([u1, u2], 0.0);
            let cy = find_cycle(w, u, SpeedSpec::HipRate(h), &opts).ok()?;
            let m = cy.midstance_splay_rate.abs();
            Some((m, m / cy.x_star[3].abs().max(1e-12)))
        })
        .collect();
    let max_rel = mids.iter().map(|m| m.1).fold(0.0, f64::max);
    SymmetryCheck {
        cycles: mids.len(),
        max_midstance_splay_rate: mids.iter().map(|m| m.0).fold(0.0, f64::max),
        max_relative: max_rel,
        symmetric: !mids.is_empty() && max_rel < SYMMETRIC_TOL,
    }
}

/// Everything [`compare`] measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareReport<const N: usize = 4, const M: usize = 2> {
    /// The model's name ([`Walker::model_name`]).
    pub model: String,
    /// The model's parameters (its `Debug` form).
    pub parameters: String,
    /// What was run.
    pub spec: CompareSpec,
    /// The reference cycle.
    pub cycle: LimitCycle<N, M>,
    /// One row per controller, in [`ControllerKind::ALL`] order.
    pub rows: Vec<CompareRow>,
    /// The pole and LQR designs.
    pub designs: Vec<Design<N>>,
    /// The spectral radius along the family.
    pub eigen: Vec<EigenCurve>,
    /// Traces from the perturbed cycle, one per controller.
    pub traces: Vec<Trace<N>>,
    /// Whether the range's cycles are symmetric at mid-stance.
    pub symmetry: SymmetryCheck,
}

/// Runs every analysis for every controller on the same cases for the variant `w`. The
/// sweeps' resumable CSV files go to `csv_dir` (`region_<c>.csv`, `mismatch/region_<c>.csv`,
/// `push_<c>.csv`, `family_<c>.csv`, `noise_<c>.csv`) if given; `progress(label, done,
/// total)` follows each sweep.
pub fn compare<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    spec: &CompareSpec,
    csv_dir: Option<&Path>,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<CompareReport<N, M>, ControlError> {
    spec.validate()?;
    let w = w.clone().validated()?;
    let u = w.input(spec.u, 0.0);
    let c = find_cycle(
        &w,
        u,
        SpeedSpec::HipRate(spec.hip_rate),
        &CycleOptions::default(),
    )?;
    let ctrls = all_controllers(&w, &c, &spec.controllers(None))?;
    let mismatched = Some(w.gravity() * (1.0 + spec.gravity_mismatch));
    let ctrls_mm = all_controllers(&w, &c, &spec.controllers(mismatched))?;
    if let Some(d) = csv_dir {
        for sub in ["", "mismatch"] {
            let dir = d.join(sub);
            std::fs::create_dir_all(&dir).map_err(|e| ControlError::Io {
                path: dir.display().to_string(),
                message: e.to_string(),
            })?;
        }
    }
    let mut rows = Vec::new();
    for ((ctrl, _), (ctrl_mm, _)) in ctrls.iter().zip(&ctrls_mm) {
        rows.push(compare_row(&w, &c, ctrl, ctrl_mm, spec, csv_dir, progress)?);
    }
    let designs: Vec<Design<N>> = ctrls.iter().filter_map(|(_, d)| d.clone()).collect();
    progress("spectrum", 0, spec.eigen_hip_rates.len());
    let eigen = eigen_vs_speed(&w, u, &spec.eigen_hip_rates, &ctrls);
    let mut x0 = c.x_star;
    x0[3] += spec.trace_perturb;
    let traces = ctrls
        .iter()
        .map(|(ct, _)| trace(&w, &c, ct, &x0, spec.trace_steps, &Default::default()))
        .collect();
    progress(
        "symmetry",
        0,
        spec.range_hip_rates.len() * spec.range_u2.len(),
    );
    let symmetry = symmetry_check(&w, spec.u[0], &spec.range_hip_rates, &spec.range_u2);
    Ok(CompareReport {
        model: w.model_name().to_string(),
        parameters: format!("{w:?}"),
        spec: spec.clone(),
        cycle: c,
        rows,
        designs,
        eigen,
        traces,
        symmetry,
    })
}

/// One controller's sweeps of [`compare`].
fn compare_row<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    c: &LimitCycle<N, M>,
    ctrl: &AnyController<W, N, M>,
    ctrl_mm: &AnyController<W, N, M>,
    spec: &CompareSpec,
    csv_dir: Option<&Path>,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<CompareRow, ControlError> {
    let name = ctrl.name();
    let file =
        |sub: &str, what: &str| csv_dir.map(|d| d.join(sub).join(format!("{what}_{name}.csv")));
    let follow = |label: String| {
        move |done: usize, total: usize| {
            progress(&label, done, total);
            true
        }
    };
    let csv = file("", "region");
    let region = region_map(
        w,
        c,
        ctrl,
        &spec.region,
        csv.as_deref(),
        &follow(format!("region {name}")),
    )?;
    let csv = file("mismatch", "region");
    let region_mismatch = region_map(
        w,
        c,
        ctrl_mm,
        &spec.region,
        csv.as_deref(),
        &follow(format!("region {name}, model mismatch")),
    )?;
    let csv = file("", "push");
    let pushes: Vec<_> = sweep::push_survival(
        w,
        c,
        ctrl,
        &spec.push_phases,
        spec.push_steps,
        spec.push_max,
        csv.as_deref(),
        &follow(format!("push {name}")),
    )?
    .into_iter()
    .flatten()
    .collect();
    let np = spec.push_phases.len();
    let curve = |sign: usize| -> Vec<(f64, f64)> {
        pushes[sign * np..(sign + 1) * np]
            .iter()
            .map(|p| (p.phase, p.max_push))
            .collect()
    };
    let csv = file("", "family");
    let range: Vec<_> = sweep::family_range(
        w,
        spec.u[0],
        &spec.range_hip_rates,
        &spec.range_u2,
        ctrl,
        spec.range_steps,
        spec.range_perturb,
        csv.as_deref(),
        &follow(format!("family {name}")),
    )?
    .into_iter()
    .flatten()
    .collect();
    let csv = file("", "noise");
    let noise = sweep::noise_robustness(
        w,
        c,
        ctrl,
        &spec.noise_sigmas,
        spec.noise_runs,
        spec.noise_steps,
        spec.noise_seed,
        false,
        csv.as_deref(),
        &follow(format!("noise {name}")),
    )?;
    Ok(CompareRow {
        controller: name,
        region,
        region_mismatch,
        push_outward: curve(0),
        push_inward: curve(1),
        range,
        noise: noise_levels(&noise, &spec.noise_sigmas, spec.noise_runs),
    })
}

/// The noise sweep's cells grouped by level, each labelled by its sigma.
pub fn noise_levels(cells: &[Option<NoiseCell>], sigmas: &[f64], runs: usize) -> Vec<NoiseLevel> {
    let means = sweep::mean_steps(cells, sigmas, runs);
    sigmas
        .iter()
        .zip(means)
        .enumerate()
        .map(|(l, (&sigma, mean_steps))| NoiseLevel {
            sigma,
            mean_steps,
            steps_taken: cells[l * runs..(l + 1) * runs]
                .iter()
                .flatten()
                .map(|c| c.steps_taken)
                .collect(),
        })
        .collect()
}

/// One foot placement's family: the cycle at each member, or why there is none.
pub type FamilyRow = (
    [f64; 2],
    Vec<Result<LimitCycle, strider_simple::SimpleError>>,
);

/// The cycles of `walker` at every foot placement `(u1, u2)` of `hips x splays` and every
/// member `specs` of each family (continuation along `specs`), the placements in
/// parallel: one row per placement, `u1` slowest. `progress` is called with the number of
/// placements done after each one (from the worker threads, in completion order).
pub fn family_grid(
    walker: &SimpleWalker,
    hips: &[f64],
    splays: &[f64],
    specs: &[SpeedSpec],
    progress: impl Fn(usize) + Sync,
) -> Result<Vec<FamilyRow>, ControlError> {
    use rayon::prelude::*;
    use strider_numerics::limits;
    limits::finite_values("hip", hips)?;
    limits::finite_values("splay", splays)?;
    let members: Vec<f64> = specs
        .iter()
        .map(|s| match *s {
            SpeedSpec::HipRate(v) | SpeedSpec::Speed(v) => v,
        })
        .collect();
    limits::finite_values("speed/hip-rate", &members)?;
    let cells = hips
        .len()
        .saturating_mul(splays.len())
        .saturating_mul(specs.len());
    limits::cells("hip x splay x speed", cells)?;
    let grid: Vec<[f64; 2]> = hips
        .iter()
        .flat_map(|&u1| splays.iter().map(move |&u2| [u1, u2]))
        .collect();
    let opts = CycleOptions::default();
    let done = std::sync::atomic::AtomicUsize::new(0);
    Ok(grid
        .par_iter()
        .map(|&u| {
            let row = (u, family(walker, u, specs, &opts));
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            row
        })
        .collect())
}

/// What `strider demo` studies on the simple walker. `Default` is the demo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemoSpec {
    /// The walker.
    pub walker: SimpleWalker,
    /// The cycle's foot placement (rad).
    pub u: [f64; 2],
    /// The cycle's post-impact hip rate (rad/s).
    pub hip_rate: f64,
    /// Steps of the open-loop walk (the controlled walks take at least 10).
    pub steps: usize,
    /// Trajectory sample interval of the open-loop walk (s).
    pub sample_dt: f64,
    /// The push of the controlled walks.
    pub push: crate::sim::Push,
    /// The coarse stability-region map (linear symmetry rule).
    pub region: RegionSpec,
    /// Hip rates of the spectral radius along the family (rad/s).
    pub eigen_hip_rates: Vec<f64>,
    /// Noise level of the survival curves.
    pub survival_sigma: f64,
    /// Seeded runs of the survival curves.
    pub survival_runs: usize,
    /// Most steps of a survival run.
    pub survival_steps: usize,
    /// Seed of the survival runs.
    pub survival_seed: u64,
    /// Steps of the animated walk (the linear symmetry rule, pushed).
    pub animation_steps: usize,
    /// Trajectory sample interval of the animated walk (s); the viewer decimates it to
    /// its display rate.
    pub animation_sample_dt: f64,
}

impl DemoSpec {
    /// Checks the sizes (the walks' steps, the open-loop walk's samples over its longest
    /// duration) against [`strider_numerics::limits`] before any work starts.
    pub fn validate(&self) -> Result<(), ControlError> {
        use strider_numerics::limits;
        limits::steps("survival_steps", self.survival_steps, 1)?;
        limits::steps("animation_steps", self.animation_steps, 1)?;
        let t_max = strider_hybrid::StrideOptions::default().t_max;
        limits::sample_dt("sample_dt", self.sample_dt, 0.0)?;
        limits::sample_dt(
            "animation_sample_dt",
            self.animation_sample_dt,
            self.animation_steps as f64 * t_max,
        )?;
        // The open-loop walk's samples over its longest duration bound its steps.
        let rows_bound = (limits::MAX_SAMPLES * self.sample_dt / t_max) as usize;
        let max_steps = rows_bound.clamp(1, limits::MAX_STEPS);
        if !(1..=max_steps).contains(&self.steps) {
            return Err(limits::LimitError::new(
                "steps",
                self.steps,
                format!(
                    "1 ..= {max_steps} (the open-loop walk is sampled every {} s over at most \
                     {t_max} s a step, at most {} rows)",
                    self.sample_dt,
                    limits::MAX_SAMPLES
                ),
            )
            .into());
        }
        Ok(())
    }
}

impl Default for DemoSpec {
    fn default() -> Self {
        DemoSpec {
            walker: SimpleWalker::default(),
            u: [-0.3, 0.05],
            hip_rate: 1.2,
            steps: 20,
            sample_dt: 0.01,
            push: crate::sim::Push {
                step: 3,
                phase: 0.3,
                dv: 0.04,
            },
            region: RegionSpec {
                grid: 31,
                dh: (-0.3, 0.3),
                ds: (-0.3, 0.3),
                steps: 30,
            },
            eigen_hip_rates: (0..15).map(|i| 0.8 + 0.08 * i as f64).collect(),
            survival_sigma: 0.01,
            survival_runs: 20,
            survival_steps: 60,
            survival_seed: 1,
            animation_steps: 12,
            animation_sample_dt: 0.01,
        }
    }
}

/// A controlled walk as it was observed: every step and the trajectory samples.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedWalk {
    /// Its completed steps.
    pub steps: Vec<StepInfo>,
    /// Its trajectory `(t, hip in the world, stance state)`.
    pub samples: Vec<(f64, [f64; 3], [f64; 4])>,
    /// How it ended.
    pub outcome: RunOutcome,
}

/// The open-loop walk of the demo.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenLoopWalk {
    /// Its steps.
    pub records: Vec<StepRecord>,
    /// Its trajectory `(t, hip in the world, stance state)`.
    pub samples: Vec<(f64, [f64; 3], [f64; 4])>,
    /// How it ended.
    pub summary: strider_simple::WalkSummary,
}

/// What the demo measured on the simple walker.
#[derive(Clone, Debug)]
pub struct DemoStudy {
    /// What was run.
    pub spec: DemoSpec,
    /// The limit cycle.
    pub cycle: LimitCycle,
    /// The open-loop walk from it.
    pub open_loop: OpenLoopWalk,
    /// The cycle's stride sampled 400 times (the phase planes).
    pub stride: Vec<[f64; 4]>,
    /// The disturbance of the controlled walks.
    pub push: Disturbances,
    /// The controlled walks, one per controller.
    pub traces: Vec<Trace>,
    /// The animated walk's controller.
    pub animated: String,
    /// The animated walk: the linear symmetry rule, pushed.
    pub animation: RecordedWalk,
    /// The pole and LQR designs.
    pub designs: Vec<Design>,
    /// The spectral radius along the family.
    pub eigen: Vec<EigenCurve>,
    /// The coarse region map of the linear symmetry rule.
    pub region: RegionReport,
    /// Survival at the noise level, per controller.
    pub survival: Vec<(String, NoiseLevel)>,
}

/// Runs the demo's simple-walker study; the region map resumes from `region_csv` if given.
pub fn demo_study(
    spec: &DemoSpec,
    region_csv: Option<&Path>,
    progress: sweep::Progress<'_>,
) -> Result<DemoStudy, ControlError> {
    spec.validate()?;
    let w = spec.walker.validated()?;
    let u = spec.u;
    let c = find_cycle(
        &w,
        u,
        SpeedSpec::HipRate(spec.hip_rate),
        &CycleOptions::default(),
    )?;
    let mut records = Vec::new();
    let mut samples = Vec::new();
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| samples.push((t, hip, *x));
    let summary = strider_simple::walk(
        &w,
        &c.x_star,
        spec.steps,
        &strider_simple::WalkOptions {
            midstance: true,
            ..Default::default()
        },
        |_, _| u,
        |r| records.push(*r),
        Some((spec.sample_dt, &mut obs)),
    );
    let mut stride = Vec::new();
    let mut on_stride = |_t: f64, x: &[f64; 4]| stride.push(*x);
    strider_hybrid::stride_observed(
        &w,
        &c.x_star,
        &c.u_star,
        &Default::default(),
        Some((c.step_time / 400.0, &mut on_stride)),
    )
    .map_err(|f| {
        ControlError::Design(format!(
            "the cycle's own stride fell: {}",
            strider_simple::describe_fall(&f.cause)
        ))
    })?;
    let ctrls = all_controllers(&w, &c, &ControllerSpec::default())?;
    let push = Disturbances {
        push: Some(spec.push),
        ..Default::default()
    };
    let steps = spec.steps.max(10);
    let traces = ctrls
        .iter()
        .map(|(ct, _)| trace(&w, &c, ct, &c.x_star, steps, &push))
        .collect();
    let linear = ctrls
        .iter()
        .map(|(ct, _)| ct)
        .find(|ct| ct.name() == "symmetry-linear")
        .ok_or_else(|| ControlError::Design("no symmetry-linear controller".into()))?;
    let animation = recorded_walk(
        &w,
        &c,
        linear,
        &push,
        spec.animation_steps.min(steps),
        spec.animation_sample_dt,
    );
    let designs: Vec<Design> = ctrls.iter().filter_map(|(_, d)| d.clone()).collect();
    let eigen = eigen_vs_speed(&w, u, &spec.eigen_hip_rates, &ctrls);
    let region = region_map(&w, &c, linear, &spec.region, region_csv, progress)?;
    let mut survival = Vec::new();
    for (ct, _) in &ctrls {
        let cells = sweep::noise_robustness(
            &w,
            &c,
            ct,
            &[spec.survival_sigma],
            spec.survival_runs,
            spec.survival_steps,
            spec.survival_seed,
            false,
            None,
            &sweep::no_progress,
        )?;
        let level = noise_levels(&cells, &[spec.survival_sigma], spec.survival_runs);
        survival.push((ct.name(), level.into_iter().next().expect("one level")));
    }
    Ok(DemoStudy {
        spec: spec.clone(),
        cycle: c,
        open_loop: OpenLoopWalk {
            records,
            samples,
            summary,
        },
        stride,
        push,
        traces,
        animated: linear.name(),
        animation,
        designs,
        eigen,
        region,
        survival,
    })
}

/// A controlled walk from the cycle's fixed point, sampled every `sample_dt` seconds.
fn recorded_walk(
    w: &SimpleWalker,
    c: &LimitCycle,
    ctrl: &AnyController,
    dist: &Disturbances,
    steps: usize,
    sample_dt: f64,
) -> RecordedWalk {
    let mut samples = Vec::new();
    let mut step_infos = Vec::new();
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| samples.push((t, hip, *x));
    let opts = SimOptions {
        nominal_step_time: c.step_time,
        ..Default::default()
    };
    let mut ctrl = ctrl.clone();
    let outcome = simulate(
        w,
        &c.x_star,
        steps,
        &mut ctrl,
        dist,
        &opts,
        &mut |s| step_infos.push(*s),
        Some((sample_dt, &mut obs)),
    );
    RecordedWalk {
        steps: step_infos,
        samples,
        outcome,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn family_grid_reports_every_placement_once_and_keeps_the_grid_order() {
        let w = SimpleWalker::default();
        let (hips, splays) = ([0.25, 0.3, 0.35], [0.08, 0.1]);
        let seen = std::sync::Mutex::new(Vec::new());
        let rows = family_grid(&w, &hips, &splays, &[SpeedSpec::Speed(1.0)], |done| {
            seen.lock().unwrap().push(done)
        })
        .unwrap();
        let mut seen = seen.into_inner().unwrap();
        seen.sort_unstable();
        assert_eq!(seen, (1..=6).collect::<Vec<_>>());
        let order: Vec<[f64; 2]> = rows.iter().map(|(u, _)| *u).collect();
        let want: Vec<[f64; 2]> = hips
            .iter()
            .flat_map(|&a| splays.iter().map(move |&b| [a, b]))
            .collect();
        assert_eq!(order, want);
    }

    #[test]
    fn noise_levels_are_found_by_value_whatever_their_order() {
        let cells = |sigmas: &[f64]| -> Vec<Option<NoiseCell>> {
            sigmas
                .iter()
                .enumerate()
                .flat_map(|(l, &sigma)| {
                    (0..2).map(move |r| {
                        Some(NoiseCell {
                            index: 2 * l + r,
                            sigma,
                            // Steps taken encode the level's value.
                            steps_taken: (1000.0 * sigma) as usize + r,
                            fell: String::new(),
                        })
                    })
                })
                .collect()
        };
        for sigmas in [vec![0.0, 0.01, 0.02], vec![0.02, 0.005, 0.01, 0.0]] {
            let levels = noise_levels(&cells(&sigmas), &sigmas, 2);
            let row = CompareRow {
                controller: "x".into(),
                region: dummy_region(),
                region_mismatch: dummy_region(),
                push_outward: vec![],
                push_inward: vec![],
                range: vec![],
                noise: levels,
            };
            let l = row.noise_at(0.01).unwrap();
            assert_eq!(l.steps_taken, vec![10, 11]);
            assert_eq!(l.mean_steps, 10.5);
            assert_eq!(l.surviving(11), 0.5);
            assert!(row.noise_at(0.03).is_none());
        }
    }

    fn dummy_region() -> RegionReport {
        RegionReport {
            controller: "x".into(),
            spec: RegionSpec {
                grid: 0,
                dh: (0.0, 0.0),
                ds: (0.0, 0.0),
                steps: 0,
            },
            cells: vec![],
            fraction: 0.0,
            strides: 0,
            seconds: 0.0,
        }
    }

    #[test]
    fn the_controller_catalogue_builds_every_kind_and_refuses_a_bad_gain() {
        let w = SimpleWalker::default();
        let c = cycle_of(&w, [-0.3, 0.05], SpeedSpec::HipRate(1.2)).unwrap();
        let all = all_controllers(&w, &c, &ControllerSpec::default()).unwrap();
        let names: Vec<String> = all.iter().map(|(c, _)| c.name()).collect();
        assert_eq!(names.len(), 5);
        assert_eq!(all.iter().filter(|(_, d)| d.is_some()).count(), 2);
        let bad = ControllerSpec {
            gain: -1.0,
            ..ControllerSpec::of(ControllerKind::SymmetryLinear)
        };
        assert!(matches!(
            bad.build(&w, &c),
            Err(ControlError::InvalidParameter { .. })
        ));
    }
}
