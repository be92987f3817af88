//! Many steps in a row: the step loop, world-frame bookkeeping (footprints, left/right) and
//! the mid-stance state. Records are streamed to a callback so memory stays flat however
//! long the walk.

use strider_hybrid::{
    stride, stride_observed, Direction, Fall, FallCause, HybridModel, Real, StrideOptions,
};

use crate::walker::{SimpleFall, SimpleWalker};

/// Where the walker is in the world: the stance foot's position (m, world frame: x forward,
/// y left, z up) and which leg is the stance leg.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct World {
    /// Stance foot position in the world frame (m).
    pub stance_foot: [f64; 3],
    /// Whether the stance leg is the left leg (the equations' frame is then the world's,
    /// otherwise it is mirrored in y).
    pub stance_left: bool,
}

impl Default for World {
    fn default() -> Self {
        World {
            stance_foot: [0.0; 3],
            stance_left: true,
        }
    }
}

impl World {
    fn mirror(&self, v: [f64; 3]) -> [f64; 3] {
        if self.stance_left {
            v
        } else {
            [v[0], -v[1], v[2]]
        }
    }

    /// Hip position in the world frame for stance state `x`.
    pub fn hip(&self, w: &SimpleWalker, x: &[f64; 4]) -> [f64; 3] {
        let p = self.mirror(w.hip_position(x));
        std::array::from_fn(|i| self.stance_foot[i] + p[i])
    }

    /// The swing foot's position in the world frame for stance state `x` and swing-leg
    /// angles `u` (the massless swing leg holds `u` for the whole step).
    pub fn swing_foot(&self, w: &SimpleWalker, x: &[f64; 4], u: &[f64; 2]) -> [f64; 3] {
        let p = w.hip_position(x);
        let l = w.leg_length;
        let e = [u[1].cos() * u[0].sin(), u[1].sin(), u[1].cos() * u[0].cos()];
        let d = self.mirror(std::array::from_fn(|i| p[i] - l * e[i]));
        std::array::from_fn(|i| self.stance_foot[i] + d[i])
    }

    /// Moves the stance to the swing foot at impact (`x_minus` just before, swing angles `u`).
    pub fn advance(&mut self, w: &SimpleWalker, x_minus: &[f64; 4], u: &[f64; 2]) {
        self.stance_foot = self.swing_foot(w, x_minus, u);
        self.stance_left = !self.stance_left;
    }
}

/// The stance phase until mid-stance (`phi_hip` rising through 0), as a hybrid model whose
/// guard is `phi_hip`: the symmetry point of every limit cycle.
struct MidStance<'a>(&'a SimpleWalker);

impl HybridModel<4, 2> for MidStance<'_> {
    type Fall = SimpleFall;
    fn flow<T: Real>(&self, x: &[T; 4]) -> [T; 4] {
        self.0.flow(x)
    }
    fn guard<T: Real>(&self, x: &[T; 4], _u: &[T; 2]) -> T {
        x[0]
    }
    fn guard_direction(&self) -> Direction {
        Direction::Rising
    }
    fn reset<T: Real>(&self, x: &[T; 4], _u: &[T; 2]) -> [T; 4] {
        *x
    }
    fn fall_event_count(&self) -> usize {
        self.0.fall_event_count()
    }
    fn fall_events(&self, x: &[f64; 4], out: &mut [f64]) {
        self.0.fall_events(x, out)
    }
    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        self.0.fall_event(i)
    }
}

/// The state at mid-stance (`phi_hip = 0`) of the step starting at `x0`, and its time.
/// The swing foot is ignored: call it for a step that reaches mid-stance before impact.
pub fn midstance(
    w: &SimpleWalker,
    x0: &[f64; 4],
    opts: &StrideOptions,
) -> Result<(f64, [f64; 4]), Fall<4, SimpleFall>> {
    let imp = stride(&MidStance(w), x0, &[0.0, 0.0], opts)?;
    Ok((imp.t, imp.x_minus))
}

/// One step of a walk, as streamed to the caller.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StepRecord {
    /// Step index (0-based).
    pub k: usize,
    /// Time at the start of the step (s since the start of the walk).
    pub t_start: f64,
    /// State at the start of the step.
    pub x_start: [f64; 4],
    /// Foot placement ending this step.
    pub u: [f64; 2],
    /// Step duration (s).
    pub step_time: f64,
    /// State just before impact.
    pub x_minus: [f64; 4],
    /// State just after impact (the next step's start, before any disturbance).
    pub x_plus: [f64; 4],
    /// Stance foot in the world frame during this step (m).
    pub stance_foot: [f64; 3],
    /// Whether the stance leg was the left one.
    pub stance_left: bool,
    /// Mechanical energy at the start of the step (J).
    pub energy: f64,
    /// State at mid-stance, if requested and reached before impact.
    pub midstance: Option<[f64; 4]>,
}

/// How a walk ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WalkEnd {
    /// All requested steps were taken.
    Completed,
    /// The walker fell during step `step`.
    Fell {
        /// Index of the step in which it fell.
        step: usize,
        /// Time since the start of the walk (s).
        time: f64,
        /// The fall.
        fall: Fall<4, SimpleFall>,
    },
}

/// Result of a walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkSummary {
    /// Completed steps.
    pub steps_taken: usize,
    /// Why it stopped.
    pub end: WalkEnd,
    /// State at the start of the next step (or at the fall).
    pub final_state: [f64; 4],
    /// Walk duration (s).
    pub time: f64,
    /// Where the walker stands at the end.
    pub world: World,
}

/// Settings of [`walk`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WalkOptions {
    /// Stride integration settings.
    pub stride: StrideOptions,
    /// Measure the mid-stance state of every step (one extra half-step integration).
    pub midstance: bool,
}

/// An optional world-frame trajectory observer: sample interval (s) and `f(t, hip_world, x)`.
pub type HipObserver<'a> = Option<(f64, &'a mut dyn FnMut(f64, [f64; 3], &[f64; 4]))>;

/// Walks up to `steps` steps from `x0`. `policy(k, x_k)` gives the foot placement `u_k` that
/// ends step `k`; every completed step is passed to `on_step`; with `trajectory = Some((dt,
/// f))`, `f(t, hip_world, x)` receives dense samples every `dt` seconds.
pub fn walk(
    w: &SimpleWalker,
    x0: &[f64; 4],
    steps: usize,
    opts: &WalkOptions,
    mut policy: impl FnMut(usize, &[f64; 4]) -> [f64; 2],
    mut on_step: impl FnMut(&StepRecord),
    mut trajectory: HipObserver<'_>,
) -> WalkSummary {
    let mut x = *x0;
    let mut world = World::default();
    let mut time = 0.0;
    for k in 0..steps {
        let u = policy(k, &x);
        let mid = if opts.midstance {
            midstance(w, &x, &opts.stride).ok().map(|m| m.1)
        } else {
            None
        };
        let res = match trajectory.as_mut() {
            Some((dt, f)) => {
                let wd = world;
                let mut obs = |t: f64, s: &[f64; 4]| f(time + t, wd.hip(w, s), s);
                stride_observed(w, &x, &u, &opts.stride, Some((*dt, &mut obs)))
            }
            None => stride(w, &x, &u, &opts.stride),
        };
        match res {
            Ok(imp) => {
                on_step(&StepRecord {
                    k,
                    t_start: time,
                    x_start: x,
                    u,
                    step_time: imp.t,
                    x_minus: imp.x_minus,
                    x_plus: imp.x_plus,
                    stance_foot: world.stance_foot,
                    stance_left: world.stance_left,
                    energy: w.energy(&x),
                    midstance: mid,
                });
                world.advance(w, &imp.x_minus, &u);
                time += imp.t;
                x = imp.x_plus;
            }
            Err(fall) => {
                return WalkSummary {
                    steps_taken: k,
                    end: WalkEnd::Fell {
                        step: k,
                        time: time + fall.t,
                        fall,
                    },
                    final_state: fall.x,
                    time: time + fall.t,
                    world,
                };
            }
        }
    }
    WalkSummary {
        steps_taken: steps,
        end: WalkEnd::Completed,
        final_state: x,
        time,
        world,
    }
}

/// Whether a fall cause is a physical fall (as opposed to a numerical breakdown).
pub fn is_physical(cause: &FallCause<SimpleFall>) -> bool {
    !matches!(cause, FallCause::Numerical(_))
}
