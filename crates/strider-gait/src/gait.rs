//! The periodic-gait finder: the 8-DOF counterpart of the simple walker's limit cycle.
//!
//! The Poincaré section is swing-foot touchdown. The *step map* takes the biped's full state
//! at the touchdown that starts state 1 (right stance), simulates one step to the touchdown
//! that starts state 3, and mirrors the result left↔right so it is again a state-1 start.
//! A periodic (left-right symmetric) gait is a fixed point of that map. Newton's method on
//! it uses central-difference Jacobians whose columns run in parallel (rayon); the
//! eigenvalues of the map's Jacobian at the fixed point are the gait's step-to-step Floquet
//! multipliers (a stride's are their squares).
//!
//! Two choices of the map's coordinates ([`Section`]):
//! [`StepMap`] holds what a step needs (the model, the controller parameters, the
//! simulation options and the longest step) and sets every step's simulation up in one
//! place.
//!
//! - [`Section::World`] (27, the 2D gait's): torso `y, z` (the forward position `x` is
//!   dropped: walking is invariant under it, so it would be a unit multiplier), the torso
//!   orientation as a rotation vector (3), the 8 joint angles and the 14 velocities.
//!   Mirroring flips `y`, so the sideways translation invariance shows up as a multiplier
//!   of -1, not 1.
//! - [`Section::Heading`] (26, for 3D): torso `z`, the torso's roll, pitch and yaw (ZYX
//!   Euler angles: `R = Rz(yaw) Ry(pitch) Rx(roll)`), the joint angles and the velocities.
//!   Both horizontal positions are dropped (the floor is flat and friction depends on slip
//!   velocity only, so nothing depends on them). With `free_heading` (no aligner), the yaw
//!   is a symmetry too: every state is first turned about the vertical so its yaw is zero,
//!   and the walker's heading drops out of the map (its column and row are zero). The
//!   velocities are body-frame twists and do not change under that turn.

use nalgebra::{DMatrix, DVector, UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strider_biped::layout::{mirror_mode, mirror_state, y as state};
use strider_biped::{Biped, Mode, Simulation, SimulationOptions, NQ, NV, NY};

use crate::controller::{Phase, WalkEvent, WalkingController};
use crate::params::WalkParams;
use crate::placement::Placement;
use crate::GaitError;

/// Dimension of the step map's [`Section::World`] coordinates.
pub const MAP_DIM: usize = 27;

/// Dimension of the step map's [`Section::Heading`] coordinates.
pub const HEADING_DIM: usize = 26;

/// Where the step map's Poincaré section lies: at the touchdown that begins state 1, or at
/// the mid-stance pass that begins state 2 (the swing ankle passing the stance ankle,
/// where the simple walker's symmetry controller decides).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SectionEvent {
    /// Swing-foot touchdown (state 1 begins).
    #[default]
    Touchdown,
    /// Mid-stance pass (state 2 begins).
    Pass,
}

/// Coordinates of the step map (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Section {
    /// Torso `y, z`, rotation vector, joints, velocities (27).
    #[default]
    World,
    /// Torso `z`, roll, pitch, yaw, joints, velocities (26); with `free_heading` the yaw
    /// is turned to zero (use it when the aligner is off, which is what anchors the yaw).
    Heading {
        /// Quotient out the heading (aligner off).
        free_heading: bool,
    },
}

impl Section {
    /// Index of the yaw in [`Section::Heading`] coordinates.
    pub const YAW: usize = 3;

    /// Number of coordinates.
    pub fn dim(self) -> usize {
        match self {
            Section::World => MAP_DIM,
            Section::Heading { .. } => HEADING_DIM,
        }
    }

    /// The coordinates that are velocities (the rest are positions and angles).
    pub fn rates(self) -> std::ops::Range<usize> {
        let n = self.dim();
        n - NV..n
    }

    /// Coordinates of a full state `[q; v]`.
    pub fn coords(self, y: &[f64]) -> DVector<f64> {
        match self {
            Section::World => to_map(y),
            Section::Heading { free_heading } => {
                let mut r = DVector::zeros(HEADING_DIM);
                r[0] = y[state::TORSO_HEIGHT];
                let (roll, pitch, yaw) = strider_biped::torso_orientation(y).euler_angles();
                r[1] = roll;
                r[2] = pitch;
                r[Self::YAW] = if free_heading { 0.0 } else { yaw };
                copy_joints_and_rates(y, &mut r.as_mut_slice()[4..]);
                r
            }
        }
    }

    /// Full state (torso `x = 0`, and `y = 0` for [`Section::Heading`]) from coordinates.
    pub fn state(self, r: &DVector<f64>) -> Vec<f64> {
        match self {
            Section::World => from_map(r),
            Section::Heading { .. } => {
                let mut y = vec![0.0; NY];
                y[state::TORSO_HEIGHT] = r[0];
                set_quaternion(&mut y, UnitQuaternion::from_euler_angles(r[1], r[2], r[3]));
                set_joints_and_rates(&r.as_slice()[4..], &mut y);
                y
            }
        }
    }
}

/// A state at a state-1 touchdown: continuous state and the discrete state that goes
/// with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaitState {
    /// `[q; v]` (29), torso `x = 0`.
    pub y: Vec<f64>,
    /// Submodel mode at the touchdown (after the controller's switch).
    pub mode: Mode,
    /// The controller's splay setpoints, left then right.
    pub splay: [f64; 2],
}

/// The joint angles and the velocities of `y` into `r` (8 + 14), the coordinates' tail.
fn copy_joints_and_rates(y: &[f64], r: &mut [f64]) {
    r[..8].copy_from_slice(&y[state::JOINTS]);
    r[8..8 + NV].copy_from_slice(&y[state::V]);
}

/// The inverse of [`copy_joints_and_rates`].
fn set_joints_and_rates(r: &[f64], y: &mut [f64]) {
    y[state::JOINTS].copy_from_slice(&r[..8]);
    y[state::V].copy_from_slice(&r[8..8 + NV]);
}

/// Stores a torso orientation in `y`'s quaternion block (`x, y, z, w`).
fn set_quaternion(y: &mut [f64], q: UnitQuaternion<f64>) {
    y[state::TORSO_QUATERNION].copy_from_slice(&[q.i, q.j, q.k, q.w]);
}

/// Map coordinates ([`Section::World`]) of a full state.
pub fn to_map(y: &[f64]) -> DVector<f64> {
    let mut r = DVector::zeros(MAP_DIM);
    r[0] = y[1];
    r[1] = y[state::TORSO_HEIGHT];
    let rv = strider_biped::torso_orientation(y).scaled_axis();
    r[2] = rv.x;
    r[3] = rv.y;
    r[4] = rv.z;
    copy_joints_and_rates(y, &mut r.as_mut_slice()[5..]);
    r
}

/// Full state (torso `x = 0`) from map coordinates ([`Section::World`]).
pub fn from_map(r: &DVector<f64>) -> Vec<f64> {
    let mut y = vec![0.0; NY];
    y[1] = r[0];
    y[state::TORSO_HEIGHT] = r[1];
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(r[2], r[3], r[4]));
    set_quaternion(&mut y, q);
    set_joints_and_rates(&r.as_slice()[5..], &mut y);
    y
}

/// One step of the walking controller as a map between sections, and its pieces: the
/// model, the controller parameters, how they are simulated and the longest step allowed.
#[derive(Clone, Copy, Debug)]
pub struct StepMap<'a> {
    /// The model.
    pub biped: &'a Biped,
    /// The controller's parameters.
    pub params: &'a WalkParams,
    /// How the steps are integrated (no samples are taken).
    pub simulation: SimulationOptions,
    /// Longest step (s) before the map counts as undefined (a stall).
    pub max_step_time: f64,
}

impl<'a> StepMap<'a> {
    /// The step map of `biped` under `params`, integrated as `simulation` says (its samples
    /// switched off), a step lasting at most `max_step_time` seconds.
    pub fn new(
        biped: &'a Biped,
        params: &'a WalkParams,
        simulation: &SimulationOptions,
        max_step_time: f64,
    ) -> Self {
        StepMap {
            biped,
            params,
            simulation: simulation.with_sample_dt(f64::INFINITY),
            max_step_time,
        }
    }

    /// The one set-up of a step's simulation: `start` with the controller in `phase`,
    /// `since_touchdown` seconds into the step, its splay setpoints `start.splay` (left,
    /// right), the mode applied for that state.
    fn simulation_at(
        &self,
        start: &GaitState,
        phase: Phase,
        since_touchdown: f64,
    ) -> Result<(Simulation, WalkingController), GaitError> {
        if start.y.len() != NY {
            return Err(GaitError::Params(format!(
                "step map: start state has {} entries; accepted: {NY}",
                start.y.len()
            )));
        }
        let (q, v) = start.y.split_at(NQ);
        let mut sim = Simulation::new(self.biped.clone(), q, v, start.mode, &self.simulation)?;
        let mut ctrl =
            WalkingController::new(*self.params, phase, -since_touchdown, Placement::Fixed);
        ctrl.splay_setpoints = start.splay;
        // The splay drives take the setpoints (the map's inputs) from the section on.
        ctrl.apply_to(&mut sim)?;
        Ok((sim, ctrl))
    }

    /// One step: from a state-1 touchdown (or state-2 pass, `at`) to the next state-3
    /// touchdown (state-4 pass), mirrored so it is again a state-1 (state-2) start. Returns
    /// it and the step's duration; a fall or a stall is an error naming it (the map is
    /// undefined there).
    pub fn step(&self, start: &GaitState, at: SectionEvent) -> Result<(GaitState, f64), GaitError> {
        let (phase, end) = match at {
            SectionEvent::Touchdown => (Phase::One, SubMapEnd::Touchdown),
            SectionEvent::Pass => (Phase::Two, SubMapEnd::Pass),
        };
        let r = self.sub_map(start, phase, 0.0, end)?;
        Ok((r.state, r.duration))
    }

    /// The state at the mid-stance pass (state 2 begins) that follows a state-1 touchdown,
    /// with the same splay setpoints: a start for the gait finder at [`SectionEvent::Pass`].
    pub fn pass_after(&self, touchdown: &GaitState) -> Result<GaitState, GaitError> {
        let (mut sim, mut ctrl) = self.simulation_at(touchdown, Phase::One, 0.0)?;
        ctrl.stop_at_pass = true;
        match ctrl.advance(&mut sim, self.max_step_time, no_samples)? {
            WalkEvent::Pass if ctrl.phase == Phase::Two => {}
            other => {
                return Err(GaitError::Params(format!(
                    "pass state: the step did not reach mid-stance ({other:?})"
                )))
            }
        }
        let mut y = sim.y.as_slice().to_vec();
        y[0] = 0.0;
        Ok(GaitState {
            y,
            mode: sim.mode,
            splay: ctrl.splay_setpoints,
        })
    }
}

/// The observer that takes no samples.
fn no_samples(_: &strider_biped::sim::Sample) -> std::ops::ControlFlow<()> {
    std::ops::ControlFlow::Continue(())
}

/// Where a [`StepMap::sub_map`] ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SubMapEnd {
    /// After this long (s), within the step; not mirrored.
    After {
        /// Duration (s).
        dt: f64,
    },
    /// At the next touchdown (the other leg's stance begins), mirrored.
    Touchdown,
    /// At the other leg's mid-stance pass, mirrored.
    Pass,
}

/// The outcome of a [`StepMap::sub_map`].
#[derive(Clone, Debug, PartialEq)]
pub struct SubMapResult {
    /// The end state (mirrored at a touchdown or pass end, so right stance again).
    pub state: GaitState,
    /// The controller's state there (after the mirror).
    pub phase: Phase,
    /// Time taken (s).
    pub duration: f64,
}

impl StepMap<'_> {
    /// A piece of a step: from `start`, with the controller in `phase` and
    /// `since_touchdown` seconds into the step (right stance: `phase` is 1 or 2), with the
    /// splay setpoints `start.splay` (left, right) held, to `end`. The building block of
    /// the step map and of the controllers that decide several times a step.
    pub fn sub_map(
        &self,
        start: &GaitState,
        phase: Phase,
        since_touchdown: f64,
        end: SubMapEnd,
    ) -> Result<SubMapResult, GaitError> {
        if phase.stance() != strider_biped::Side::Right {
            return Err(GaitError::Params(format!(
                "sub map: phase {}; accepted: 1 or 2 (right stance)",
                phase.number()
            )));
        }
        let (mut sim, mut ctrl) = self.simulation_at(start, phase, since_touchdown)?;
        ctrl.stop_at_pass = end == SubMapEnd::Pass;
        let target = match end {
            SubMapEnd::After { dt } => {
                match ctrl.advance(&mut sim, dt, no_samples)? {
                    WalkEvent::Reached => {}
                    other => {
                        return Err(GaitError::Params(format!(
                            "sub map: the step ended before {dt} s ({other:?}, state {})",
                            ctrl.phase.number()
                        )))
                    }
                }
                None
            }
            SubMapEnd::Touchdown => Some(Phase::Three),
            SubMapEnd::Pass => Some(Phase::Four),
        };
        if let Some(target) = target {
            while ctrl.phase != target {
                match ctrl.advance(&mut sim, self.max_step_time, no_samples)? {
                    WalkEvent::Touchdown(_) | WalkEvent::Pass => {}
                    other => {
                        return Err(GaitError::Params(format!(
                            "step map: the step did not reach its section ({other:?})"
                        )))
                    }
                }
            }
        }
        let duration = sim.t;
        let mirrored = target.is_some();
        let mut y = if mirrored {
            mirror_state(sim.y.as_slice())
        } else {
            sim.y.as_slice().to_vec()
        };
        y[0] = 0.0;
        // Renormalise the quaternion the integrator carried.
        let quat = &mut y[state::TORSO_QUATERNION];
        let n = quat.iter().map(|c| c * c).sum::<f64>().sqrt();
        for c in quat {
            *c /= n;
        }
        let (splay, mode, phase) = if mirrored {
            (
                [ctrl.splay_setpoints[1], ctrl.splay_setpoints[0]],
                mirror_mode(&sim.mode),
                match ctrl.phase {
                    Phase::Three => Phase::One,
                    _ => Phase::Two,
                },
            )
        } else {
            (ctrl.splay_setpoints, sim.mode, ctrl.phase)
        };
        Ok(SubMapResult {
            state: GaitState { y, mode, splay },
            phase,
            duration,
        })
    }
}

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
    let n = opts.section.dim();
    parallel_columns(n, n, |k| {
        let mut rp = r.clone();
        let mut rm = r.clone();
        rp[k] += opts.eps;
        rm[k] -= opts.eps;
        let (gp, _, _) = residual_of(biped, params, base, &rp, opts)?;
        let (gm, _, _) = residual_of(biped, params, base, &rm, opts)?;
        // Map Jacobian = d(g + r)/dr.
        Ok((gp + rp - gm - rm) / (2.0 * opts.eps))
    })
}

/// An `rows x cols` matrix whose column `k` is `column(k)`, the columns computed in
/// parallel (each is an independent simulation); the first error is returned.
pub(crate) fn parallel_columns(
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

/// Finds the periodic gait near `guess` by Newton's method on `mirror(P(x)) - x = 0`.
pub fn find_gait(
    biped: &Biped,
    params: &WalkParams,
    guess: &GaitState,
    opts: &GaitOptions,
) -> Result<PeriodicGait, GaitError> {
    let mut r = opts.section.coords(&guess.y);
    let mut base = guess.clone();
    let (mut g, _, mut t) = residual_of(biped, params, &base, &r, opts)?;
    let mut iterations = 0;
    let mut jac = map_jacobian(biped, params, &base, &r, opts)?;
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
                    return Err(GaitError::Params(format!(
                        "gait Newton: no decrease from residual {:.3e} (iteration {iterations})",
                        g.amax()
                    )))
                }
            }
        }
        jac = map_jacobian(biped, params, &base, &r, opts)?;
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

impl StepMap<'_> {
    /// A starting guess for the gait finder: walk `steps` steps from the push start (with
    /// fixed splays) and take the last state-1 touchdown.
    pub fn guess_from_walk(&self, steps: usize) -> Result<GaitState, GaitError> {
        let options = crate::walk::WalkOptions::default();
        let (q, v) =
            crate::walk::start_state(self.biped, self.params, options.v0, options.start_angle);
        let push_start = GaitState {
            y: [q, v].concat(),
            mode: Mode::default(),
            splay: [self.params.splay; 2],
        };
        // The walk's own first touchdown state: run the controller from the push start.
        let (mut sim, mut ctrl) = self.simulation_at(&push_start, Phase::One, 0.0)?;
        let mut taken = 0;
        while taken < steps {
            let t_end = sim.t + self.max_step_time;
            match ctrl.advance(&mut sim, t_end, no_samples)? {
                WalkEvent::Touchdown(_) => taken += 1,
                other => {
                    return Err(GaitError::Params(format!(
                        "guess walk ended after {taken} steps: {other:?}"
                    )))
                }
            }
            if ctrl.phase == Phase::One && taken + 2 > steps {
                break;
            }
        }
        if ctrl.phase != Phase::One {
            // Take one more step so the section is a state-1 start.
            let t_end = sim.t + self.max_step_time;
            ctrl.advance(&mut sim, t_end, no_samples)?;
        }
        let mut y = sim.y.as_slice().to_vec();
        y[0] = 0.0;
        Ok(GaitState {
            y,
            mode: sim.mode,
            splay: ctrl.splay_setpoints,
        })
    }
}
