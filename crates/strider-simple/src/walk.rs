//! Many steps in a row: the step loop, world-frame bookkeeping (footprints, left/right) and
//! the mid-stance state. Records are streamed to a callback so memory stays flat however
//! long the walk.

use strider_hybrid::{Fall, FallCause, StrideOptions};

use crate::model::{midstance_of, Walker};
use crate::walker::{SimpleFall, SimpleWalker};

/// Where the walker is in the world: the stance foot's position (m, world frame: x forward,
/// y left, z up), which leg is the stance leg, and the heading of the stance frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct World {
    /// Stance foot position in the world frame (m).
    pub stance_foot: [f64; 3],
    /// Whether the stance leg is the left leg (the equations' frame is then the world's,
    /// otherwise it is mirrored in y).
    pub stance_left: bool,
    /// Heading (rad, about the world's +z, 0 along +x): the stance frame's x axis. Changes
    /// only with a yaw input ([`crate::turning`]).
    #[serde(default)]
    pub heading: f64,
}

impl Default for World {
    fn default() -> Self {
        World {
            stance_foot: [0.0; 3],
            stance_left: true,
            heading: 0.0,
        }
    }
}

impl World {
    /// A stance-frame vector in world axes: mirrored for a right stance, then turned by the
    /// heading.
    pub fn to_world(&self, v: [f64; 3]) -> [f64; 3] {
        let v = if self.stance_left {
            v
        } else {
            [v[0], -v[1], v[2]]
        };
        if self.heading == 0.0 {
            return v;
        }
        let (s, c) = self.heading.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
    }

    /// Hip position in the world frame for stance state `x`.
    pub fn hip<W: Walker<N, M>, const N: usize, const M: usize>(
        &self,
        w: &W,
        x: &[f64; N],
    ) -> [f64; 3] {
        let p = self.to_world(w.hip_position(x));
        std::array::from_fn(|i| self.stance_foot[i] + p[i])
    }

    /// The swing foot's position in the world frame for stance state `x` and input `u`: where
    /// the walker's swing law has it ([`Walker::next_foot`]; the point walker's massless swing
    /// leg holds `u` for the whole step).
    pub fn swing_foot<W: Walker<N, M>, const N: usize, const M: usize>(
        &self,
        w: &W,
        x: &[f64; N],
        u: &[f64; M],
    ) -> [f64; 3] {
        let d = self.to_world(w.next_foot(x, u));
        std::array::from_fn(|i| self.stance_foot[i] + d[i])
    }

    /// Moves the stance to the swing foot at impact (`x_minus` just before, input `u`).
    pub fn advance<W: Walker<N, M>, const N: usize, const M: usize>(
        &mut self,
        w: &W,
        x_minus: &[f64; N],
        u: &[f64; M],
    ) {
        let d = self.to_world(w.next_foot(x_minus, u));
        for (f, di) in self.stance_foot.iter_mut().zip(d) {
            *f += di;
        }
        // A yaw about +z in a mirrored (right-stance) frame is the opposite turn in the world.
        let yaw = w.yaw(u);
        if yaw != 0.0 {
            self.heading += if self.stance_left { yaw } else { -yaw };
        }
        self.stance_left = !self.stance_left;
    }
}

/// The state at mid-stance (`phi_hip = 0`) of the point walker's step starting at `x0`, and
/// its time ([`midstance_of`] for any variant). The swing foot is ignored: call it for a step
/// that reaches mid-stance before impact.
pub fn midstance(
    w: &SimpleWalker,
    x0: &[f64; 4],
    opts: &StrideOptions,
) -> Result<(f64, [f64; 4]), Fall<4, SimpleFall>> {
    midstance_of(w, x0, &[0.0, 0.0], opts)
}

/// One step of a walk, as streamed to the caller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord<const N: usize = 4, const M: usize = 2> {
    /// Step index (0-based).
    pub k: usize,
    /// Time at the start of the step (s since the start of the walk).
    pub t_start: f64,
    /// State at the start of the step.
    pub x_start: [f64; N],
    /// Input (the foot placement first) ending this step.
    pub u: [f64; M],
    /// Step duration (s).
    pub step_time: f64,
    /// State just before impact.
    pub x_minus: [f64; N],
    /// State just after impact (the next step's start, before any disturbance).
    pub x_plus: [f64; N],
    /// Stance foot in the world frame during this step (m).
    pub stance_foot: [f64; 3],
    /// Whether the stance leg was the left one.
    pub stance_left: bool,
    /// Mechanical energy at the start of the step (J).
    pub energy: f64,
    /// State at mid-stance, if requested and reached before impact.
    pub midstance: Option<[f64; N]>,
}

/// How a walk ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WalkEnd<const N: usize = 4> {
    /// All requested steps were taken.
    Completed,
    /// The walker fell during step `step`.
    Fell {
        /// Index of the step in which it fell.
        step: usize,
        /// Time since the start of the walk (s).
        time: f64,
        /// The fall.
        fall: Fall<N, SimpleFall>,
    },
}

/// Result of a walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkSummary<const N: usize = 4> {
    /// Completed steps.
    pub steps_taken: usize,
    /// Why it stopped.
    pub end: WalkEnd<N>,
    /// State at the start of the next step (or at the fall).
    pub final_state: [f64; N],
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
pub type HipObserver<'a, const N: usize = 4> =
    Option<(f64, &'a mut dyn FnMut(f64, [f64; 3], &[f64; N]))>;

/// Walks up to `steps` steps from `x0`. `policy(k, x_k)` gives the input `u_k` that ends
/// step `k`; every completed step is passed to `on_step`; with `trajectory = Some((dt, f))`,
/// `f(t, hip_world, x)` receives dense samples every `dt` seconds.
pub fn walk<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    x0: &[f64; N],
    steps: usize,
    opts: &WalkOptions,
    mut policy: impl FnMut(usize, &[f64; N]) -> [f64; M],
    mut on_step: impl FnMut(&StepRecord<N, M>),
    mut trajectory: HipObserver<'_, N>,
) -> WalkSummary<N> {
    let mut x = *x0;
    let mut world = World::default();
    let mut time = 0.0;
    for k in 0..steps {
        let u = policy(k, &x);
        let mid = if opts.midstance {
            midstance_of(w, &x, &u, &opts.stride).ok().map(|m| m.1)
        } else {
            None
        };
        let res = match trajectory.as_mut() {
            Some((dt, f)) => {
                let wd = world;
                let mut obs = |t: f64, s: &[f64; N]| f(time + t, wd.hip(w, s), s);
                w.step_observed(&x, &u, &opts.stride, *dt, &mut obs)
            }
            None => w.step(&x, &u, &opts.stride),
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
                    energy: w.energy(&x, &u),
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
