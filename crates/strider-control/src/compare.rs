//! The comparison report (thesis §3.6, and §4.2 on every variant): pole placement, LQR and
//! the two symmetry controllers against open loop, on the same disturbances, as one data
//! structure ([`CompareReport`]) that a front end renders.
//!
//! For a model and its reference cycle: stability-region maps (initial `(d phi_hip_dot,
//! d phi_splay_dot)`), the same with the controllers' model under a mismatched gravity, the
//! largest sideways push survived against the phase of the step, the range of cycles of the
//! family each controller (designed at the reference) settles, noise robustness, the
//! closed-loop spectral radius along the family, and whether the family's cycles are
//! symmetric at mid-stance (the property the symmetry controllers build on). Noise results
//! are labelled by their sigma, never by position.

use std::path::Path;

use rayon::prelude::*;
use strider_simple::{
    family, find_cycle, invariant_gradient, CycleOptions, LimitCycle, SpeedSpec, Walker,
};

use crate::controller::{AnyController, Controller, OpenLoop, StateFeedback, Symmetry};
use crate::design::{design_lqr, design_poles, Design};
use crate::sim::{closed_loop_jacobian, spectral_radius_off_family};
use crate::sweep::{self, Progress, RegionSpec};
use crate::{invalid, ControlError, DEFAULT_LINEAR_GAIN};

/// Everything a comparison runs, with its limits checked by [`CompareSpec::validated`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareSpec {
    /// The reference cycle's placement `(u1, u2)` (rad).
    pub placement: [f64; 2],
    /// The reference cycle's post-impact hip rate (rad/s).
    pub hip_rate: f64,
    /// Stability-region map: points per axis, half-widths `(DH, DS)` (rad/s), steps.
    pub region_grid: usize,
    /// Half-widths of the region's `d phi_hip_dot` and `d phi_splay_dot` ranges (rad/s).
    pub region_range: [f64; 2],
    /// Steps per region walk.
    pub region_steps: usize,
    /// Gravity factor of the controllers' model for the mismatch map.
    pub mismatch_gravity: f64,
    /// Push phases (fractions of the step time).
    pub push_phases: Vec<f64>,
    /// Steps that must follow a push.
    pub push_steps: usize,
    /// Largest push tried (m/s).
    pub push_max: f64,
    /// Hip rates of the family range (rad/s).
    pub family_hip_rates: Vec<f64>,
    /// Sideways placements of the family range (rad).
    pub family_u2s: Vec<f64>,
    /// Steps per family-range walk.
    pub family_steps: usize,
    /// `d phi_splay_dot` (rad/s) every family-range walk starts with.
    pub family_perturb: f64,
    /// Noise levels (rad/s on the rates, rad on the placement).
    pub noise_sigmas: Vec<f64>,
    /// Seeded runs per level.
    pub noise_runs: usize,
    /// Steps per noisy run.
    pub noise_steps: usize,
    /// Seed of the noise.
    pub seed: u64,
    /// Hip rates along which the closed-loop spectral radius is computed (rad/s).
    pub spectrum_hip_rates: Vec<f64>,
    /// LQR weights `(Q, R)`.
    pub lqr: [f64; 2],
    /// Gain of the linear symmetry rule.
    pub linear_gain: f64,
    /// Aim the symmetry controllers at the reference cycle's mid-stance `phi_splay_dot`
    /// instead of 0 (for variants whose cycles are not symmetric).
    #[serde(default)]
    pub symmetry_at_reference: bool,
}

/// Upper limit on the cells of any one sweep of a comparison.
pub const MAX_CELLS: usize = 250_000;

impl CompareSpec {
    /// The thesis-scale comparison (the point walker's documented one): 61 x 61 region,
    /// 20 push phases, 13 x 13 cycles, 6 noise levels x 40 runs of 100 steps.
    pub fn full() -> Self {
        CompareSpec {
            placement: [-0.3, 0.05],
            hip_rate: 1.2,
            region_grid: 61,
            region_range: [0.3, 0.3],
            region_steps: 50,
            mismatch_gravity: 1.02,
            push_phases: (0..20).map(|i| i as f64 * 0.05).collect(),
            push_steps: 20,
            push_max: 1.0,
            family_hip_rates: (0..13).map(|i| 0.8 + 0.1 * i as f64).collect(),
            family_u2s: (0..13).map(|i| 0.02 + 0.01 * i as f64).collect(),
            family_steps: 40,
            family_perturb: 0.02,
            noise_sigmas: vec![0.0, 0.002, 0.005, 0.01, 0.02, 0.04],
            noise_runs: 40,
            noise_steps: 100,
            seed: 42,
            spectrum_hip_rates: (0..25).map(|i| 0.8 + 0.05 * i as f64).collect(),
            lqr: [1.0, 1.0],
            linear_gain: DEFAULT_LINEAR_GAIN,
            symmetry_at_reference: false,
        }
    }

    /// A smaller comparison for the costlier variants: 31 x 31 region, 10 push phases,
    /// 7 x 7 cycles, 20 noise runs, 13 hip rates for the spectrum.
    pub fn reduced() -> Self {
        CompareSpec {
            region_grid: 31,
            push_phases: (0..10).map(|i| i as f64 * 0.1).collect(),
            family_hip_rates: (0..7).map(|i| 0.8 + 0.2 * i as f64).collect(),
            family_u2s: (0..7).map(|i| 0.02 + 0.02 * i as f64).collect(),
            noise_runs: 20,
            spectrum_hip_rates: (0..13).map(|i| 0.8 + 0.1 * i as f64).collect(),
            ..CompareSpec::full()
        }
    }

    /// Checks every size against [`MAX_CELLS`] and every value's range.
    pub fn validated(self) -> Result<Self, ControlError> {
        let cells = |name: &str, n: usize| -> Result<(), ControlError> {
            if n == 0 || n > MAX_CELLS {
                return Err(invalid(name, n, &format!("1..={MAX_CELLS} cells")));
            }
            Ok(())
        };
        if self.region_grid < 2 {
            return Err(invalid(
                "region grid",
                self.region_grid,
                ">= 2 points per axis",
            ));
        }
        cells("region grid^2", self.region_grid * self.region_grid)?;
        cells("push phases", self.push_phases.len())?;
        cells(
            "family cycles",
            self.family_hip_rates.len() * self.family_u2s.len(),
        )?;
        cells("noise runs", self.noise_sigmas.len() * self.noise_runs)?;
        for (name, v) in [
            ("region steps", self.region_steps),
            ("push steps", self.push_steps),
            ("family steps", self.family_steps),
            ("noise steps", self.noise_steps),
        ] {
            if !(1..=10_000).contains(&v) {
                return Err(invalid(name, v, "1..=10000 steps"));
            }
        }
        for &p in &self.push_phases {
            if !(0.0..1.0).contains(&p) {
                return Err(invalid("push phase", p, "a phase in [0, 1)"));
            }
        }
        for &s in &self.noise_sigmas {
            if !(s.is_finite() && s >= 0.0) {
                return Err(invalid("noise sigma", s, "a finite sigma >= 0"));
            }
        }
        for (name, v) in [
            ("mismatch gravity factor", self.mismatch_gravity),
            ("largest push", self.push_max),
            ("linear symmetry gain", self.linear_gain),
            ("LQR Q", self.lqr[0]),
            ("LQR R", self.lqr[1]),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "a finite value > 0"));
            }
        }
        Ok(self)
    }
}

/// The reference cycle in a report.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CycleSummary {
    /// `x*`.
    pub x_star: Vec<f64>,
    /// `u*`.
    pub u_star: Vec<f64>,
    /// Step time (s).
    pub step_time: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Step width (m).
    pub step_width: f64,
    /// Open-loop `lambda`.
    pub lambda: [f64; 2],
    /// Eigenvalues of `A`.
    pub eigenvalues: Vec<[f64; 2]>,
    /// `phi_splay_dot` at mid-stance (rad/s).
    pub midstance_splay_rate: f64,
    /// `max |S(x*) - x*|`.
    pub residual: f64,
}

impl CycleSummary {
    fn of<const N: usize, const M: usize>(c: &LimitCycle<N, M>) -> Self {
        CycleSummary {
            x_star: c.x_star.to_vec(),
            u_star: c.u_star.to_vec(),
            step_time: c.step_time,
            speed: c.speed,
            step_width: c.step_width,
            lambda: [c.lambda.0, c.lambda.1],
            eigenvalues: c.eig.iter().map(|e| [e.0, e.1]).collect(),
            midstance_splay_rate: c.midstance_splay_rate,
            residual: c.residual,
        }
    }
}

/// Mean steps to fall at one noise level.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NoiseLevel {
    /// The sigma.
    pub sigma: f64,
    /// Mean steps before falling (censored at the run length).
    pub mean_steps: f64,
    /// Fraction of the runs that walked every step.
    pub survived: f64,
}

/// One controller's results.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ControllerRow {
    /// Controller name.
    pub controller: String,
    /// Fraction of the region map that settled.
    pub region_settled: f64,
    /// The same with the mismatched model.
    pub region_settled_mismatch: f64,
    /// Outcome class per region cell (0 fell, 1 walks, 2 settles), row-major in
    /// `d phi_splay_dot`.
    pub region_classes: Vec<f64>,
    /// Largest outward push per phase (m/s).
    pub push_outward: Vec<f64>,
    /// Largest inward push per phase (m/s).
    pub push_inward: Vec<f64>,
    /// Family-range outcome class per cycle (NaN: no cycle), row-major in `u2`.
    pub family_classes: Vec<f64>,
    /// Family cycles settled.
    pub family_settled: usize,
    /// Family cycles that exist.
    pub family_existing: usize,
    /// Noise results by level.
    pub noise: Vec<NoiseLevel>,
    /// Closed-loop spectral radius (neutral 1s left out) at each spectrum hip rate (NaN where
    /// no cycle or the closed loop falls).
    pub spectral_radius: Vec<f64>,
}

impl ControllerRow {
    /// Worst and best of a push curve.
    pub fn worst_best(v: &[f64]) -> (f64, f64) {
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(0.0, f64::max),
        )
    }
}

/// Whether the family's cycles are symmetric at mid-stance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SymmetryCheck {
    /// Cycles of the family range that exist.
    pub cycles: usize,
    /// Largest `|phi_splay_dot|` at mid-stance among them (rad/s).
    pub max_midstance_splay_rate: f64,
    /// The same relative to the cycle's largest splay rate (the size of the sideways
    /// motion).
    pub max_relative: f64,
    /// Whether every cycle is symmetric (relative < 1e-8).
    pub symmetric: bool,
}

/// A state-feedback design in a report.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DesignSummary {
    /// `pole` or `lqr`.
    pub method: String,
    /// Controllable dimension.
    pub controllable_dim: usize,
    /// Eigenvalues of `A - B K`.
    pub closed_loop_eigenvalues: Vec<[f64; 2]>,
    /// Eigenvalues left in place, with the reason.
    pub uncontrollable: Vec<crate::design::Uncontrollable>,
    /// `|K|` (Frobenius): how hard the design pushes on the placement.
    pub gain_norm: f64,
    /// Largest distance from a requested pole to the nearest eigenvalue of `A - B K`
    /// (pole placement only, else 0).
    pub placement_error: f64,
}

/// The comparison, ready to render.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CompareReport {
    /// Model name.
    pub model: String,
    /// The model's parameters (its `Debug` form).
    pub parameters: String,
    /// What was run.
    pub spec: CompareSpec,
    /// The reference cycle.
    pub cycle: CycleSummary,
    /// The designs.
    pub designs: Vec<DesignSummary>,
    /// One row per controller: open, pole, lqr, symmetry, symmetry-linear.
    pub rows: Vec<ControllerRow>,
    /// Open-loop `|lambda|` at each spectrum hip rate (NaN where no cycle).
    pub open_loop_lambda: Vec<f64>,
    /// Speeds of the spectrum's cycles (m/s, NaN where none).
    pub spectrum_speeds: Vec<f64>,
    /// The mid-stance symmetry of the family.
    pub symmetry: SymmetryCheck,
    /// Wall time (s).
    pub seconds: f64,
}

/// Default poles for a controllable dimension `r`: the point walker's 0.1, 0, -0.1, then
/// distinct small ones (0.05, -0.05, 0.15, -0.15, 0.2, ...): a repeated pole is a Jordan block
/// whose placement error grows like the root of the rounding.
pub fn default_poles(r: usize) -> Vec<(f64, f64)> {
    const P: [f64; 9] = [0.1, 0.0, -0.1, 0.05, -0.05, 0.15, -0.15, 0.2, -0.2];
    (0..r)
        .map(|i| (P.get(i).copied().unwrap_or(0.02 * i as f64), 0.0))
        .collect()
}

/// The five controllers about cycle `c` of `plant`: open loop, pole placement, LQR and the two
/// symmetry forms, designed on `model` (the plant itself, or a mismatched copy).
#[allow(clippy::type_complexity)]
pub fn controllers<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    model: &W,
    c: &LimitCycle<N, M>,
    spec: &CompareSpec,
) -> Result<Vec<(AnyController<W, N, M>, Option<Design<N>>)>, ControlError> {
    let dc = if model == plant {
        *c
    } else {
        find_cycle(
            model,
            c.u_star,
            SpeedSpec::HipRate(c.x_star[1]),
            &CycleOptions::default(),
        )?
    };
    let grad = model
        .has_family()
        .then(|| invariant_gradient(model, &dc.x_star, &dc.u_star));
    let lqr = design_lqr(&dc, spec.lqr[0], spec.lqr[1], grad)?;
    let r = lqr.controllable_dim;
    let pole = design_poles(&dc, &default_poles(r), grad)?;
    let u = [c.u_star[0], c.u_star[1]];
    let target = if spec.symmetry_at_reference {
        dc.midstance_splay_rate
    } else {
        0.0
    };
    Ok(vec![
        (AnyController::Open(OpenLoop { u }), None),
        (
            AnyController::Feedback(StateFeedback::from_design(&pole)),
            Some(pole),
        ),
        (
            AnyController::Feedback(StateFeedback::from_design(&lqr)),
            Some(lqr),
        ),
        (
            AnyController::Symmetry(
                Symmetry::predictive(model.clone(), u[0], sweep::sweep_stride_options())
                    .with_target(target),
            ),
            None,
        ),
        (
            AnyController::Symmetry(
                Symmetry::linear(model.clone(), u[0], spec.linear_gain).with_target(target),
            ),
            None,
        ),
    ])
}

fn csv_in(dir: Option<&Path>, name: &str) -> Option<std::path::PathBuf> {
    dir.map(|d| d.join(name))
}

/// Runs the comparison on `w` (see the module docs). With `dir`, every sweep appends its
/// cells to a CSV there and a rerun resumes; `progress(stage, done, total)` reports each
/// sweep and can stop it.
pub fn compare<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    spec: &CompareSpec,
    dir: Option<&Path>,
    progress: &(dyn Fn(&str, usize, usize) -> bool + Sync),
) -> Result<CompareReport, ControlError> {
    let t0 = std::time::Instant::now();
    let spec = spec.clone().validated()?;
    let w = w.clone().validated()?;
    let opts = CycleOptions::default();
    let u0 = w.input(spec.placement, 0.0);
    let c = find_cycle(&w, u0, SpeedSpec::HipRate(spec.hip_rate), &opts)?;
    let ctrls = controllers(&w, &w, &c, &spec)?;
    let mismatched = w.with_gravity(w.gravity() * spec.mismatch_gravity);
    let ctrls_mm = controllers(&w, &mismatched, &c, &spec)?;
    let [dh, ds] = spec.region_range;
    let region = RegionSpec {
        grid: spec.region_grid,
        dh: (-dh, dh),
        ds: (-ds, ds),
        steps: spec.region_steps,
    };
    let mut rows = Vec::new();
    for ((ctrl, _), (ctrl_mm, _)) in ctrls.iter().zip(&ctrls_mm) {
        let name = ctrl.name();
        let stage = |what: &str| format!("{what} {name}");
        let prog = |what: String| move |d: usize, n: usize| progress(&what, d, n);
        let cells: Vec<_> = sweep::stability_region(
            &w,
            &c,
            ctrl,
            &region,
            csv_in(dir, &format!("region_{name}.csv")).as_deref(),
            &prog(stage("region")) as Progress<'_>,
        )?
        .into_iter()
        .flatten()
        .collect();
        let n_cells = (region.grid * region.grid) as f64;
        let settled = |cs: &[sweep::RegionCell]| {
            cs.iter().filter(|c| c.outcome.converged).count() as f64 / n_cells
        };
        let region_classes = cells.iter().map(|c| c.outcome.class()).collect();
        let region_settled = settled(&cells);
        let cells_mm: Vec<_> = sweep::stability_region(
            &w,
            &c,
            ctrl_mm,
            &region,
            csv_in(dir, &format!("region_mismatch_{name}.csv")).as_deref(),
            &prog(stage("region, mismatch")) as Progress<'_>,
        )?
        .into_iter()
        .flatten()
        .collect();
        let region_settled_mismatch = settled(&cells_mm);
        let pushes: Vec<_> = sweep::push_survival(
            &w,
            &c,
            ctrl,
            &spec.push_phases,
            spec.push_steps,
            spec.push_max,
            csv_in(dir, &format!("push_{name}.csv")).as_deref(),
            &prog(stage("push")) as Progress<'_>,
        )?
        .into_iter()
        .flatten()
        .collect();
        let np = spec.push_phases.len();
        let push_outward = pushes[..np].iter().map(|p| p.max_push).collect();
        let push_inward = pushes[np..].iter().map(|p| p.max_push).collect();
        let range: Vec<_> = sweep::family_range(
            &w,
            spec.placement[0],
            &spec.family_hip_rates,
            &spec.family_u2s,
            ctrl,
            spec.family_steps,
            spec.family_perturb,
            csv_in(dir, &format!("family_{name}.csv")).as_deref(),
            &prog(stage("family")) as Progress<'_>,
        )?
        .into_iter()
        .flatten()
        .collect();
        let family_classes = range
            .iter()
            .map(|r| r.outcome.as_ref().map_or(f64::NAN, |o| o.class()))
            .collect();
        let family_existing = range.iter().filter(|r| r.outcome.is_some()).count();
        let family_settled = range
            .iter()
            .filter(|r| r.outcome.as_ref().is_some_and(|o| o.converged))
            .count();
        let noise_cells = sweep::noise_robustness(
            &w,
            &c,
            ctrl,
            &spec.noise_sigmas,
            spec.noise_runs,
            spec.noise_steps,
            spec.seed,
            false,
            csv_in(dir, &format!("noise_{name}.csv")).as_deref(),
            &prog(stage("noise")) as Progress<'_>,
        )?;
        let means = sweep::mean_steps(&noise_cells, &spec.noise_sigmas, spec.noise_runs);
        let noise = spec
            .noise_sigmas
            .iter()
            .enumerate()
            .map(|(l, &sigma)| {
                let lvl = &noise_cells[l * spec.noise_runs..(l + 1) * spec.noise_runs];
                NoiseLevel {
                    sigma,
                    mean_steps: means[l],
                    survived: lvl.iter().flatten().filter(|c| c.fell.is_empty()).count() as f64
                        / spec.noise_runs.max(1) as f64,
                }
            })
            .collect();
        rows.push(ControllerRow {
            controller: name,
            region_settled,
            region_settled_mismatch,
            region_classes,
            push_outward,
            push_inward,
            family_classes,
            family_settled,
            family_existing,
            noise,
            spectral_radius: Vec::new(),
        });
    }
    // The closed-loop spectral radius along the family.
    progress("spectrum", 0, spec.spectrum_hip_rates.len());
    let specs: Vec<SpeedSpec> = spec
        .spectrum_hip_rates
        .iter()
        .map(|&h| SpeedSpec::HipRate(h))
        .collect();
    let fam = family(&w, u0, &specs, &opts);
    let open_loop_lambda = fam
        .iter()
        .map(|r| {
            r.as_ref()
                .map_or(f64::NAN, |c| c.lambda.0.hypot(c.lambda.1))
        })
        .collect();
    let spectrum_speeds = fam
        .iter()
        .map(|r| r.as_ref().map_or(f64::NAN, |c| c.speed))
        .collect();
    let tight = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
    let radii: Vec<Vec<f64>> = ctrls
        .par_iter()
        .map(|(ctrl, design)| {
            fam.iter()
                .map(|r| {
                    let Ok(cy) = r else { return f64::NAN };
                    match (design, ctrl) {
                        (Some(d), _) => {
                            let b2 = nalgebra::SMatrix::<f64, N, 2>::from_fn(|i, j| cy.b[(i, j)]);
                            spectral_radius_off_family(&(cy.a - b2 * d.k)).0
                        }
                        (None, AnyController::Open(_)) => cy.lambda.0.hypot(cy.lambda.1),
                        (None, AnyController::Symmetry(s)) => {
                            let mut s = s.clone();
                            s.stride = tight;
                            if let crate::SymmetryMode::Predictive { .. } = s.mode {
                                s.mode = crate::SymmetryMode::Predictive {
                                    max_iter: 30,
                                    tol: 1e-13,
                                };
                            }
                            let mut sc = AnyController::Symmetry(s);
                            closed_loop_jacobian(&w, &cy.x_star, &mut sc, &tight, 1e-5)
                                .map_or(f64::NAN, |j| spectral_radius_off_family(&j).0)
                        }
                        _ => f64::NAN,
                    }
                })
                .collect()
        })
        .collect();
    for (row, r) in rows.iter_mut().zip(radii) {
        row.spectral_radius = r;
    }
    // Mid-stance symmetry over the family range.
    let grid: Vec<(f64, f64)> = spec
        .family_u2s
        .iter()
        .flat_map(|&u2| spec.family_hip_rates.iter().map(move |&h| (h, u2)))
        .collect();
    let mids: Vec<(f64, f64)> = grid
        .par_iter()
        .filter_map(|&(h, u2)| {
            let cy = find_cycle(
                &w,
                w.input([spec.placement[0], u2], 0.0),
                SpeedSpec::HipRate(h),
                &opts,
            )
            .ok()?;
            let scale = cy.x_star[3].abs().max(1e-12);
            Some((
                cy.midstance_splay_rate.abs(),
                cy.midstance_splay_rate.abs() / scale,
            ))
        })
        .collect();
    let max_abs = mids.iter().map(|m| m.0).fold(0.0, f64::max);
    let max_rel = mids.iter().map(|m| m.1).fold(0.0, f64::max);
    let designs = ctrls
        .iter()
        .filter_map(|(_, d)| d.as_ref())
        .map(|d| DesignSummary {
            method: d.method.clone(),
            controllable_dim: d.controllable_dim,
            closed_loop_eigenvalues: d.closed_loop_eigenvalues.clone(),
            uncontrollable: d.uncontrollable.clone(),
            gain_norm: d.k.norm(),
            placement_error: if d.method == "pole" {
                d.placed
                    .iter()
                    .map(|p| {
                        d.closed_loop_eigenvalues
                            .iter()
                            .map(|e| (e[0] - p[0]).hypot(e[1] - p[1]))
                            .fold(f64::INFINITY, f64::min)
                    })
                    .fold(0.0, f64::max)
            } else {
                0.0
            },
        })
        .collect();
    Ok(CompareReport {
        model: w.model_name().to_string(),
        parameters: format!("{w:?}"),
        spec,
        cycle: CycleSummary::of(&c),
        designs,
        rows,
        open_loop_lambda,
        spectrum_speeds,
        symmetry: SymmetryCheck {
            cycles: mids.len(),
            max_midstance_splay_rate: max_abs,
            max_relative: max_rel,
            symmetric: !mids.is_empty() && max_rel < 1e-8,
        },
        seconds: t0.elapsed().as_secs_f64(),
    })
}
