//! Analyses over many walks: stability region, push survival vs phase, range of cycles,
//! noise robustness.
//!
//! Every analysis is a list of independent cells run by the sweep engine
//! ([`strider_sweep`]): in parallel (rayon), each cell's seed derived from `(seed, cell
//! index)` alone, so results do not depend on the thread count; with a CSV path every
//! finished cell is appended as one line, and a rerun reads the file back and skips
//! finished cells, so an interrupted sweep resumes where it stopped. The stability region
//! also runs as shards ([`RegionMap`], `strider simple region --shard K/N`).
//! Progress goes to a callback `progress(done, total) -> keep_going`.

use std::path::Path;

use strider_hybrid::{StrideOptions, Tolerances};
use strider_simple::{find_cycle_from, CycleOptions, LimitCycle, SpeedSpec, Walker};
pub use strider_sweep::{cell_seed, no_progress, Cell, Progress};
use strider_sweep::{fingerprint, Shard, Sweep};

use crate::controller::{AnyController, Controller};
use crate::sim::{simulate, Disturbances, Push, SimOptions};
use crate::{invalid, ControlError};

/// The integration tolerance of the sweeps: rtol 1e-8 (atol 1e-10). A fall or a settle is
/// decided by O(1e-3) state differences, 5 orders above the integration error, and it costs
/// about 60% of a 1e-10 stride.
pub fn sweep_stride_options() -> StrideOptions {
    StrideOptions {
        tol: Tolerances {
            rtol: 1e-8,
            atol: 1e-10,
        },
        ..StrideOptions::default()
    }
}

/// Runs cells `0..n` of the whole map with `f`, resuming from and appending to `csv`.
/// Returns all cells in index order, or `None` for cells not run because `progress` asked
/// to stop. `run` describes everything the cells depend on (plant, cycle, controller,
/// grid, seeds, ...); its fingerprint heads the file, and a file written for another run
/// is an error, never silently reused.
fn run_cells<T: Cell>(
    n: usize,
    csv: Option<&Path>,
    run: &str,
    f: &(dyn Fn(usize) -> T + Sync),
    progress: Progress<'_>,
) -> Result<Vec<Option<T>>, ControlError> {
    Ok(Sweep::new(n, fingerprint(run), csv).run(f, progress)?)
}

fn fnum(s: Option<&str>) -> Option<f64> {
    s?.parse().ok()
}
fn unum(s: Option<&str>) -> Option<usize> {
    s?.parse().ok()
}

/// The outcome of one walk in a sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// Steps completed.
    pub steps_taken: usize,
    /// Fall tag, empty if it kept walking.
    pub fell: String,
    /// Kept walking and settled on a cycle (`max |x_M - x_{M-1}| < settle tolerance`).
    pub converged: bool,
    /// `max |x_M - x_{M-1}|` at the end.
    pub last_change: f64,
    /// Strides actually integrated (fewer than `steps_taken` if it settled early).
    pub strides: usize,
}

impl Outcome {
    /// 0 fell, 1 walked but did not settle, 2 settled.
    pub fn class(&self) -> f64 {
        if !self.fell.is_empty() {
            0.0
        } else if self.converged {
            2.0
        } else {
            1.0
        }
    }
    fn csv(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.steps_taken, self.fell, self.converged as u8, self.last_change, self.strides
        )
    }
    fn parse<'a>(it: &mut impl Iterator<Item = &'a str>) -> Option<Self> {
        Some(Outcome {
            steps_taken: unum(it.next())?,
            fell: it.next()?.to_string(),
            converged: it.next()? == "1",
            last_change: fnum(it.next())?,
            strides: unum(it.next())?,
        })
    }
}

/// "Settled" threshold on `max |x_M - x_{M-1}|` (state units) after all `M` steps.
///
/// Every walk runs its full `M` steps: stopping early once the step-to-step change is tiny
/// would call an unstable cycle "settled" when a walk starts on it (open loop from `x*`
/// changes by ~1e-9 per step at first, then grows by |lambda| ~ 4 per step and falls).
pub const SETTLE_TOL: f64 = 1e-6;

/// One walk of a sweep: `steps` steps from `x0` under a clone of `ctrl`.
pub fn run_one<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    x0: &[f64; N],
    steps: usize,
    ctrl: &AnyController<W, N, M>,
    dist: &Disturbances,
    nominal_step_time: f64,
) -> Outcome {
    let mut c = ctrl.clone();
    let opts = SimOptions {
        stride: sweep_stride_options(),
        nominal_step_time,
        settle_tol: None,
        measure_midstance: false,
    };
    let o = simulate(plant, x0, steps, &mut c, dist, &opts, &mut |_| {}, None);
    Outcome {
        steps_taken: o.steps_taken,
        converged: o.fell.is_none() && o.last_change < SETTLE_TOL,
        strides: o
            .settled_at
            .unwrap_or(o.steps_taken + o.fell.is_some() as usize),
        fell: o.fell.map(|f| f.reason).unwrap_or_default(),
        last_change: o.last_change,
    }
}

// ---------------------------------------------------------------- stability region

/// A stability-region map: initial disturbances `(d phi_hip_dot, d phi_splay_dot)` of `x*`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RegionSpec {
    /// Points per axis (>= 2).
    pub grid: usize,
    /// Range of `d phi_hip_dot` (rad/s).
    pub dh: (f64, f64),
    /// Range of `d phi_splay_dot` (rad/s).
    pub ds: (f64, f64),
    /// Steps per walk.
    pub steps: usize,
}

impl RegionSpec {
    /// Most points per axis: the map has at most [`strider_numerics::limits::MAX_CELLS`]
    /// cells.
    pub const MAX_GRID: usize = 1000;

    /// Checks the grid, the ranges and the steps; the error names the bad value and its
    /// range.
    pub fn validate(&self) -> Result<(), ControlError> {
        use strider_numerics::limits;
        limits::count("grid", self.grid, 2, Self::MAX_GRID)?;
        limits::cells("grid", self.grid * self.grid)?;
        limits::finite_values("dh", &[self.dh.0, self.dh.1])?;
        limits::finite_values("ds", &[self.ds.0, self.ds.1])?;
        limits::steps("steps", self.steps, 1)?;
        Ok(())
    }
}

/// One cell of a stability-region map.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RegionCell {
    /// Cell index `iy * grid + ix`.
    pub index: usize,
    /// `d phi_hip_dot` (rad/s).
    pub dh: f64,
    /// `d phi_splay_dot` (rad/s).
    pub ds: f64,
    /// What happened.
    pub outcome: Outcome,
}

impl Cell for RegionCell {
    fn header() -> &'static str {
        "index,dh,ds,steps_taken,fell,converged,last_change,strides"
    }
    fn index(&self) -> usize {
        self.index
    }
    fn to_csv(&self) -> String {
        format!(
            "{},{},{},{}",
            self.index,
            self.dh,
            self.ds,
            self.outcome.csv()
        )
    }
    fn from_csv(line: &str) -> Option<Self> {
        let mut it = line.split(',');
        let c = RegionCell {
            index: unum(it.next())?,
            dh: fnum(it.next())?,
            ds: fnum(it.next())?,
            outcome: Outcome::parse(&mut it)?,
        };
        it.next().is_none().then_some(c)
    }
}

fn lin(r: (f64, f64), n: usize, i: usize) -> f64 {
    r.0 + (r.1 - r.0) * i as f64 / (n - 1) as f64
}

/// The stability-region map of `ctrl` about cycle `c` of `plant`: its cells and the
/// fingerprint of everything they depend on.
#[derive(Clone, Debug)]
pub struct RegionMap<'a, W: Walker<N, M>, const N: usize, const M: usize> {
    plant: &'a W,
    cycle: &'a LimitCycle<N, M>,
    ctrl: &'a AnyController<W, N, M>,
    spec: RegionSpec,
}

impl<'a, W: Walker<N, M>, const N: usize, const M: usize> RegionMap<'a, W, N, M> {
    /// The map, checked.
    pub fn new(
        plant: &'a W,
        cycle: &'a LimitCycle<N, M>,
        ctrl: &'a AnyController<W, N, M>,
        spec: &RegionSpec,
    ) -> Result<Self, ControlError> {
        spec.validate()?;
        if spec.grid < 2 {
            return Err(invalid("grid", spec.grid, "at least 2 points per axis"));
        }
        if spec.grid > MAX_REGION_GRID {
            return Err(invalid(
                "grid",
                spec.grid,
                &format!("at most {MAX_REGION_GRID} points per axis"),
            ));
        }
        Ok(RegionMap {
            plant,
            cycle,
            ctrl,
            spec: *spec,
        })
    }

    /// Cells of the whole map (`grid^2`).
    pub fn cells(&self) -> usize {
        self.spec.grid * self.spec.grid
    }

    /// The fingerprint of everything the cells depend on.
    pub fn fingerprint(&self) -> String {
        let (plant, c, ctrl, spec) = (self.plant, self.cycle, self.ctrl, &self.spec);
        fingerprint(&format!(
            "stability_region {plant:?} {:?} {:?} {ctrl:?} {spec:?}",
            c.x_star, c.u_star
        ))
    }

    /// The sweep of `shard` of the map, journalled to `csv`.
    pub fn sweep(&self, shard: Shard, csv: Option<&Path>) -> Sweep {
        Sweep::new(self.cells(), self.fingerprint(), csv).shard(shard)
    }

    /// Walks cell `i` (`iy * grid + ix`).
    pub fn cell(&self, i: usize) -> RegionCell {
        let (spec, c, n) = (&self.spec, self.cycle, self.spec.grid);
        let (ix, iy) = (i % n, i / n);
        let (dh, ds) = (lin(spec.dh, n, ix), lin(spec.ds, n, iy));
        let mut x0 = c.x_star;
        x0[1] += dh;
        x0[3] += ds;
        RegionCell {
            index: i,
            dh,
            ds,
            outcome: run_one(
                self.plant,
                &x0,
                spec.steps,
                self.ctrl,
                &Disturbances::default(),
                c.step_time,
            ),
        }
    }
}

/// The most grid points per axis of a stability-region map (`grid^2` walks).
pub const MAX_REGION_GRID: usize = 1000;

/// The stability-region map of `ctrl` about cycle `c`, resumable through `csv`.
pub fn stability_region<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    c: &LimitCycle<N, M>,
    ctrl: &AnyController<W, N, M>,
    spec: &RegionSpec,
    csv: Option<&Path>,
    progress: Progress<'_>,
) -> Result<Vec<Option<RegionCell>>, ControlError> {
    let map = RegionMap::new(plant, c, ctrl, spec)?;
    Ok(map
        .sweep(Shard::WHOLE, csv)
        .run(&|i| map.cell(i), progress)?)
}

/// Fraction of the map's cells that settled (of those given).
pub fn region_fraction(cells: &[Option<RegionCell>]) -> f64 {
    let n = cells.iter().flatten().count().max(1) as f64;
    cells
        .iter()
        .flatten()
        .filter(|c| c.outcome.converged)
        .count() as f64
        / n
}

// ---------------------------------------------------------------- push survival

/// The largest sideways push survived at one phase and sign.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PushCell {
    /// Cell index.
    pub index: usize,
    /// Phase of the step (fraction of the cycle's step time).
    pub phase: f64,
    /// +1: toward the stance foot's side (outward), -1: inward.
    pub sign: f64,
    /// The largest |dv| (m/s) for which the walker keeps walking the requested steps
    /// (bisection on `[0, v_max]`).
    pub max_push: f64,
}

impl Cell for PushCell {
    fn header() -> &'static str {
        "index,phase,sign,max_push"
    }
    fn index(&self) -> usize {
        self.index
    }
    fn to_csv(&self) -> String {
        format!(
            "{},{},{},{}",
            self.index, self.phase, self.sign, self.max_push
        )
    }
    fn from_csv(line: &str) -> Option<Self> {
        let mut it = line.split(',');
        Some(PushCell {
            index: unum(it.next())?,
            phase: fnum(it.next())?,
            sign: fnum(it.next())?,
            max_push: fnum(it.next())?,
        })
    }
}

/// Largest push survived vs phase (both signs): push in step 1 of a walk from `x*`, then
/// `steps` steps must follow without a fall.
#[allow(clippy::too_many_arguments)]
pub fn push_survival<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    c: &LimitCycle<N, M>,
    ctrl: &AnyController<W, N, M>,
    phases: &[f64],
    steps: usize,
    v_max: f64,
    csv: Option<&Path>,
    progress: Progress<'_>,
) -> Result<Vec<Option<PushCell>>, ControlError> {
    let np = phases.len();
    let run = format!(
        "push_survival {plant:?} {:?} {:?} {ctrl:?} {phases:?} {steps} {v_max:?}",
        c.x_star, c.u_star
    );
    run_cells(
        2 * np,
        csv,
        &run,
        &|i| {
            let phase = phases[i % np];
            let sign = if i < np { 1.0 } else { -1.0 };
            let survives = |v: f64| {
                let d = Disturbances {
                    push: Some(Push {
                        step: 1,
                        phase,
                        dv: sign * v,
                    }),
                    ..Default::default()
                };
                run_one(plant, &c.x_star, steps + 1, ctrl, &d, c.step_time)
                    .fell
                    .is_empty()
            };
            let (mut lo, mut hi) = (0.0, v_max);
            if survives(hi) {
                lo = hi;
            } else if survives(lo) {
                for _ in 0..12 {
                    let m = 0.5 * (lo + hi);
                    if survives(m) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
            }
            PushCell {
                index: i,
                phase,
                sign,
                max_push: lo,
            }
        },
        progress,
    )
}

// ---------------------------------------------------------------- range of cycles

/// One cycle of the family swept by [`family_range`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RangeCell {
    /// Cell index `iw * n_rates + ih`.
    pub index: usize,
    /// Post-impact hip rate of the cycle (rad/s).
    pub hip_rate: f64,
    /// Its sideways placement u2 (rad).
    pub u2: f64,
    /// Speed (m/s), NaN if no cycle.
    pub speed: f64,
    /// Step width (m), NaN if no cycle.
    pub width: f64,
    /// Open-loop lambda (real part), NaN if no cycle.
    pub lambda: f64,
    /// The walk from the perturbed cycle (None: no cycle).
    pub outcome: Option<Outcome>,
}

impl Cell for RangeCell {
    fn header() -> &'static str {
        "index,hip_rate,u2,speed,width,lambda,steps_taken,fell,converged,last_change,strides"
    }
    fn index(&self) -> usize {
        self.index
    }
    fn to_csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{}",
            self.index,
            self.hip_rate,
            self.u2,
            self.speed,
            self.width,
            self.lambda,
            self.outcome
                .as_ref()
                .map_or_else(|| ",no_cycle,0,,".to_string(), |o| o.csv())
        )
    }
    fn from_csv(line: &str) -> Option<Self> {
        let mut it = line.split(',');
        let index = unum(it.next())?;
        let hip_rate = fnum(it.next())?;
        let u2 = fnum(it.next())?;
        let speed = fnum(it.next())?;
        let width = fnum(it.next())?;
        let lambda = fnum(it.next())?;
        let rest: Vec<&str> = it.collect();
        let outcome = if rest.get(1) == Some(&"no_cycle") {
            None
        } else {
            Some(Outcome::parse(&mut rest.into_iter())?)
        };
        Some(RangeCell {
            index,
            hip_rate,
            u2,
            speed,
            width,
            lambda,
            outcome,
        })
    }
}

/// For a controller designed at one cycle: walks from every cycle `(u1, hd, u2)` of a grid of
/// hip rates and widths (u1 fixed), perturbed by `d phi_splay_dot = perturb`, and records
/// whether it keeps walking and settles.
#[allow(clippy::too_many_arguments)]
pub fn family_range<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    u1: f64,
    hip_rates: &[f64],
    u2s: &[f64],
    ctrl: &AnyController<W, N, M>,
    steps: usize,
    perturb: f64,
    csv: Option<&Path>,
    progress: Progress<'_>,
) -> Result<Vec<Option<RangeCell>>, ControlError> {
    let nh = hip_rates.len();
    let run =
        format!("family_range {plant:?} {u1:?} {hip_rates:?} {u2s:?} {ctrl:?} {steps} {perturb:?}");
    run_cells(
        nh * u2s.len(),
        csv,
        &run,
        &|i| {
            let (hd, u2) = (hip_rates[i % nh], u2s[i / nh]);
            let cyc = find_cycle_from(
                plant,
                plant.input([u1, u2], 0.0),
                SpeedSpec::HipRate(hd),
                None,
                &CycleOptions::default(),
            );
            match cyc {
                Ok(c) => {
                    let mut x0 = c.x_star;
                    x0[3] += perturb;
                    RangeCell {
                        index: i,
                        hip_rate: hd,
                        u2,
                        speed: c.speed,
                        width: c.step_width,
                        lambda: c.lambda.0,
                        outcome: Some(run_one(
                            plant,
                            &x0,
                            steps,
                            ctrl,
                            &Disturbances::default(),
                            c.step_time,
                        )),
                    }
                }
                Err(_) => RangeCell {
                    index: i,
                    hip_rate: hd,
                    u2,
                    speed: f64::NAN,
                    width: f64::NAN,
                    lambda: f64::NAN,
                    outcome: None,
                },
            }
        },
        progress,
    )
}

// ---------------------------------------------------------------- noise robustness

/// One noisy run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NoiseCell {
    /// Cell index `level * runs + run`.
    pub index: usize,
    /// Noise level sigma (rad/s on the rates, rad on the placement).
    pub sigma: f64,
    /// Steps before the fall (= the requested steps if it never fell).
    pub steps_taken: usize,
    /// Fall tag, empty if it never fell.
    pub fell: String,
}

impl Cell for NoiseCell {
    fn header() -> &'static str {
        "index,sigma,steps_taken,fell"
    }
    fn index(&self) -> usize {
        self.index
    }
    fn to_csv(&self) -> String {
        format!(
            "{},{},{},{}",
            self.index, self.sigma, self.steps_taken, self.fell
        )
    }
    fn from_csv(line: &str) -> Option<Self> {
        let mut it = line.split(',');
        Some(NoiseCell {
            index: unum(it.next())?,
            sigma: fnum(it.next())?,
            steps_taken: unum(it.next())?,
            fell: it.next()?.to_string(),
        })
    }
}

/// `runs` seeded walks of up to `steps` steps from `x*` at each noise level: state noise
/// sigma on both rates and placement noise sigma on both angles, per step; with
/// `floor = true` also a floor height of sigma * l per step.
#[allow(clippy::too_many_arguments)]
pub fn noise_robustness<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    c: &LimitCycle<N, M>,
    ctrl: &AnyController<W, N, M>,
    sigmas: &[f64],
    runs: usize,
    steps: usize,
    seed: u64,
    floor: bool,
    csv: Option<&Path>,
    progress: Progress<'_>,
) -> Result<Vec<Option<NoiseCell>>, ControlError> {
    for &s in sigmas {
        if !(s.is_finite() && s >= 0.0) {
            return Err(invalid("noise sigma", s, "a finite sigma >= 0"));
        }
    }
    let run = format!(
        "noise_robustness {plant:?} {:?} {:?} {ctrl:?} {sigmas:?} {runs} {steps} {seed} {floor}",
        c.x_star, c.u_star
    );
    run_cells(
        sigmas.len() * runs,
        csv,
        &run,
        &|i| {
            let sigma = sigmas[i / runs.max(1)];
            let d = Disturbances {
                state_noise: sigma,
                placement_noise: sigma,
                floor_noise: if floor {
                    sigma * plant.leg_length()
                } else {
                    0.0
                },
                seed: cell_seed(seed, i),
                ..Default::default()
            };
            let o = run_one(plant, &c.x_star, steps, ctrl, &d, c.step_time);
            NoiseCell {
                index: i,
                sigma,
                steps_taken: o.steps_taken,
                fell: o.fell,
            }
        },
        progress,
    )
}

/// Mean steps to fall (censored at the requested steps) per noise level.
pub fn mean_steps(cells: &[Option<NoiseCell>], sigmas: &[f64], runs: usize) -> Vec<f64> {
    (0..sigmas.len())
        .map(|l| {
            let v: Vec<f64> = cells[l * runs..(l + 1) * runs]
                .iter()
                .flatten()
                .map(|c| c.steps_taken as f64)
                .collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        })
        .collect()
}

/// Controller name for files.
pub fn file_name<W: Walker<N, M>, const N: usize, const M: usize>(
    ctrl: &AnyController<W, N, M>,
) -> String {
    ctrl.name()
}
