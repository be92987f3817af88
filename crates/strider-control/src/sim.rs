//! A controlled walk of any variant of the very simple walker with disturbances and sensing.
//!
//! Per step `k`: (1) a controller that decides at the start of the step commits to `u_k`;
//! (2) mid-stance is measured if needed (the flow before mid-stance never depends on `u`);
//! (3) if a push falls in this step, the stance phase is integrated up to it with the impact
//! guard disarmed (a controller deciding at mid-stance decides first when the push comes
//! later) and the velocity impulse is added; (4) a mid-stance controller decides, placement
//! noise is added; (5) the step is finished on a copy of the plant with this step's floor
//! height; (6) state noise is added to the rates.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use strider_hybrid::{Advance, FallCause};
use strider_simple::{
    advance_disarmed, describe_fall, fall_tag, midstance_of, SimpleFall, Walker, World,
};

use crate::controller::{Controller, Measurement};

/// Receives `(t, world-frame hip position, state)` samples of a walk.
pub type HipObserver<'a, const N: usize = 4> = &'a mut dyn FnMut(f64, [f64; 3], &[f64; N]);

/// The yaw command of each step: `(k, where the walker stands) -> yaw` (rad, > 0 turns left
/// in the world). Without turning it is 0.
pub type YawCommand<'a> = &'a dyn Fn(usize, &World) -> f64;

/// A sideways push: a horizontal velocity impulse of the hip at a phase of one step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Push {
    /// The step it acts in.
    pub step: usize,
    /// When, as a fraction of `nominal_step_time` (0 = just after impact).
    pub phase: f64,
    /// Velocity change (m/s) along `y` of the stance frame: > 0 toward the stance foot's
    /// side (outward for the stance leg). The leg takes the radial part
    /// ([`Walker::push`]); for the point walker only `phi_splay_dot` changes:
    /// `d phi_splay_dot = -dv cos(phi_splay) / l`.
    pub dv: f64,
}

/// Disturbances and sensing noise of one walk.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Disturbances {
    /// A push, if any.
    pub push: Option<Push>,
    /// Standard deviation (rad/s) of the noise added to `phi_hip_dot` and `phi_splay_dot`
    /// after every impact.
    pub state_noise: f64,
    /// Standard deviation (rad) of the noise added to both placement angles.
    pub placement_noise: f64,
    /// Standard deviation (m) of the height of the floor under each new foot.
    pub floor_noise: f64,
    /// Seed of the noise (ChaCha8).
    pub seed: u64,
}

impl Disturbances {
    fn noisy(&self) -> bool {
        self.state_noise > 0.0 || self.placement_noise > 0.0 || self.floor_noise > 0.0
    }
}

/// Settings of [`simulate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Stride integration settings of the plant.
    pub stride: strider_hybrid::StrideOptions,
    /// The step time that push phases refer to (s).
    pub nominal_step_time: f64,
    /// Stop early (counted as walking all steps) once `max |x_{k+1} - x_k|` is below this and
    /// no disturbance is still to come: the walk has settled on a cycle.
    pub settle_tol: Option<f64>,
    /// Measure mid-stance every step even if the controller does not need it (for output).
    pub measure_midstance: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            stride: Default::default(),
            nominal_step_time: 0.7,
            settle_tol: None,
            measure_midstance: false,
        }
    }
}

/// One completed step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo<const N: usize = 4, const M: usize = 2> {
    /// Step index.
    pub k: usize,
    /// Time at its start (s).
    pub t_start: f64,
    /// State at its start (after noise).
    pub x_start: [f64; N],
    /// The input applied (the placement after noise first).
    pub u: [f64; M],
    /// Mid-stance state, if measured.
    pub midstance: Option<[f64; N]>,
    /// Duration (s).
    pub step_time: f64,
    /// State just before impact.
    pub x_minus: [f64; N],
    /// State just after impact (before noise).
    pub x_plus: [f64; N],
    /// Where the walker stood during the step.
    pub world: World,
}

/// A fall.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FellInfo {
    /// Stable tag ([`strider_simple::fall_tag`]).
    pub reason: String,
    /// In words.
    pub description: String,
    /// The step it fell in.
    pub step: usize,
    /// Time since the start of the walk (s).
    pub time: f64,
    /// Time since the start of that step (s).
    pub t_in_step: f64,
}

/// How a walk ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunOutcome<const N: usize = 4> {
    /// Completed steps (all requested ones if it settled early).
    pub steps_taken: usize,
    /// The fall, if it fell.
    pub fell: Option<FellInfo>,
    /// State at the start of the next step (or at the fall).
    #[serde(serialize_with = "ser_arr")]
    pub final_state: [f64; N],
    /// `max |x_{k+1} - x_k|` of the last step (inf if none).
    pub last_change: f64,
    /// The step after which it settled early, if it did.
    pub settled_at: Option<usize>,
    /// Walk duration (s).
    pub time: f64,
    /// Where the walker stood at the end (heading included).
    pub world: World,
}

fn ser_arr<S: serde::Serializer, const K: usize>(a: &[f64; K], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(K))?;
    for v in a {
        seq.serialize_element(v)?;
    }
    seq.end()
}

#[allow(clippy::too_many_arguments)]
fn fall_outcome<const N: usize>(
    k: usize,
    cause: &FallCause<SimpleFall>,
    x: [f64; N],
    change: f64,
    t_step: f64,
    time: f64,
    world: World,
) -> RunOutcome<N> {
    RunOutcome {
        steps_taken: k,
        fell: Some(FellInfo {
            reason: fall_tag(cause).to_string(),
            description: describe_fall(cause),
            step: k,
            time: time + t_step,
            t_in_step: t_step,
        }),
        final_state: x,
        last_change: change,
        settled_at: None,
        time: time + t_step,
        world,
    }
}

/// Walks up to `steps` steps of `plant` from `x0` under `ctrl` and `dist`; every completed step
/// goes to `on_step`, and with `traj = Some((dt, f))` world-frame hip samples to
/// `f(t, hip, x)`.
/// A fall is an outcome, never a panic.
#[allow(clippy::too_many_arguments)]
pub fn simulate<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    x0: &[f64; N],
    steps: usize,
    ctrl: &mut dyn Controller<N>,
    dist: &Disturbances,
    opts: &SimOptions,
    on_step: &mut dyn FnMut(&StepInfo<N, M>),
    traj: Option<(f64, HipObserver<'_, N>)>,
) -> RunOutcome<N> {
    simulate_commanded(
        plant,
        x0,
        steps,
        ctrl,
        &|_, _| 0.0,
        dist,
        opts,
        on_step,
        traj,
    )
}

/// [`simulate`] with a yaw command per step (a turn, [`YawCommand`]); the placement comes from
/// `ctrl`, the yaw from `yaw`. Models without a yaw input ignore it.
#[allow(clippy::too_many_arguments)]
pub fn simulate_commanded<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    x0: &[f64; N],
    steps: usize,
    ctrl: &mut dyn Controller<N>,
    yaw_cmd: YawCommand<'_>,
    dist: &Disturbances,
    opts: &SimOptions,
    on_step: &mut dyn FnMut(&StepInfo<N, M>),
    mut traj: Option<(f64, HipObserver<'_, N>)>,
) -> RunOutcome<N> {
    let mut rng = ChaCha8Rng::seed_from_u64(dist.seed);
    let unit = Normal::new(0.0, 1.0).expect("valid");
    let noisy = dist.noisy();
    let flat = plant.with_floor_offset(0.0);
    let mut x = *x0;
    let mut world = World::default();
    let mut time = 0.0;
    let mut change = f64::INFINITY;
    // Before any decision the flow needs some input; before mid-stance it does not use it.
    let mut u_prev = plant.input([x0[0], x0[2]], 0.0);
    ctrl.reset();
    for k in 0..steps {
        // Draw every step's numbers in a fixed order so runs are reproducible per seed.
        let n: [f64; 5] = std::array::from_fn(|_| unit.sample(&mut rng));
        let l = plant.leg_length();
        let w = plant.with_floor_offset((dist.floor_noise * n[4]).clamp(-0.5 * l, 0.5 * l));
        let wd = world;
        // The yaw in the stance-left equations: a left turn is -yaw in a mirrored frame.
        let yaw_world = yaw_cmd(k, &world);
        let yaw = if world.stance_left {
            yaw_world
        } else {
            -yaw_world
        };
        let measurement = |mid: Option<[f64; N]>| Measurement {
            k,
            x_start: x,
            midstance: mid,
            yaw,
        };
        let with_noise = |p: [f64; 2]| {
            let p = if noisy {
                [
                    p[0] + dist.placement_noise * n[0],
                    p[1] + dist.placement_noise * n[1],
                ]
            } else {
                p
            };
            plant.input(p, yaw)
        };
        let needs_mid = ctrl.needs_midstance();
        // (1) a start-of-step decision.
        let mut u: Option<[f64; M]> = if needs_mid {
            None
        } else {
            Some(with_noise(ctrl.foot_placement(&measurement(None))))
        };
        // (2) mid-stance of the undisturbed motion.
        let mid_of = |from: &[f64; N]| {
            if from[0] < 0.0 {
                midstance_of(&flat, from, &u_prev, &opts.stride).ok()
            } else {
                None
            }
        };
        let mut mid = if needs_mid || opts.measure_midstance {
            mid_of(&x)
        } else {
            None
        };
        // (3) push: split the step.
        let mut seg_start = x;
        let mut t_seg = 0.0;
        let mut pushed = false;
        if let Some(p) = dist.push.filter(|p| p.step == k) {
            let tp = p.phase * opts.nominal_step_time;
            if tp > 0.0 {
                let late = mid.is_some_and(|(tm, _)| tp >= tm);
                if u.is_none() && late {
                    u = Some(with_noise(
                        ctrl.foot_placement(&measurement(mid.map(|m| m.1))),
                    ));
                }
                let u_seg = u.unwrap_or(u_prev);
                let res = match traj.as_mut() {
                    Some((dt, f)) => {
                        let mut obs = |t: f64, s: &[f64; N]| f(time + t, wd.hip(&flat, s), s);
                        advance_disarmed(&flat, &x, &u_seg, tp, &opts.stride, Some((*dt, &mut obs)))
                    }
                    None => advance_disarmed(&flat, &x, &u_seg, tp, &opts.stride, None),
                };
                match res {
                    Ok(Advance::Reached(xp)) => {
                        seg_start = xp;
                        t_seg = tp;
                    }
                    Ok(Advance::Impact(_)) => {}
                    Err(f) => return fall_outcome(k, &f.cause, f.x, change, f.t, time, world),
                }
            }
            seg_start = w.push(&seg_start, &u.unwrap_or(u_prev), p.dv);
            pushed = true;
            // An early push changes the motion to mid-stance: measure it again.
            if (needs_mid || opts.measure_midstance) && seg_start[0] < 0.0 {
                mid = mid_of(&seg_start);
            }
        }
        // (4) a mid-stance decision.
        let u = match u {
            Some(u) => u,
            None => with_noise(ctrl.foot_placement(&measurement(mid.map(|m| m.1)))),
        };
        let mid = mid.map(|m| m.1);
        if pushed && t_seg > 0.0 && w.guard(&seg_start, &u) <= 0.0 {
            // The impact came before the push time: no push in this step.
            seg_start = x;
            t_seg = 0.0;
        }
        // (5) finish the step.
        let res = match traj.as_mut() {
            Some((dt, f)) => {
                let t0 = time + t_seg;
                let mut obs = |t: f64, s: &[f64; N]| f(t0 + t, wd.hip(&w, s), s);
                w.step_observed(&seg_start, &u, &opts.stride, *dt, &mut obs)
            }
            None => w.step(&seg_start, &u, &opts.stride),
        };
        let imp = match res {
            Ok(i) => i,
            Err(f) => return fall_outcome(k, &f.cause, f.x, change, t_seg + f.t, time, world),
        };
        let step_time = t_seg + imp.t;
        on_step(&StepInfo {
            k,
            t_start: time,
            x_start: x,
            u,
            midstance: mid,
            step_time,
            x_minus: imp.x_minus,
            x_plus: imp.x_plus,
            world,
        });
        world.advance(&w, &imp.x_minus, &u);
        time += step_time;
        u_prev = u;
        // (6) state noise on the rates.
        let mut xn = imp.x_plus;
        if noisy {
            xn[1] += dist.state_noise * n[2];
            xn[3] += dist.state_noise * n[3];
        }
        change = (0..N).map(|i| (xn[i] - x[i]).abs()).fold(0.0, f64::max);
        x = xn;
        let push_pending = dist.push.is_some_and(|p| p.step > k);
        if let Some(tol) = opts.settle_tol {
            if !noisy && !push_pending && change < tol {
                return RunOutcome {
                    steps_taken: steps,
                    fell: None,
                    final_state: x,
                    last_change: change,
                    settled_at: Some(k + 1),
                    time,
                    world,
                };
            }
        }
    }
    RunOutcome {
        steps_taken: steps,
        fell: None,
        final_state: x,
        last_change: change,
        settled_at: None,
        time,
        world,
    }
}

/// The closed-loop stride map `x_{k+1} = S(x_k, C(measurement of step k))` on a flat floor,
/// without noise: what the controller's linearization is about. `None` if the step falls.
/// The controller is reset first, so a warm start cannot make the map depend on history.
pub fn closed_loop_step<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    x: &[f64; N],
    ctrl: &mut dyn Controller<N>,
    opts: &strider_hybrid::StrideOptions,
) -> Option<[f64; N]> {
    ctrl.reset();
    let u_prev = plant.input([x[0], x[2]], 0.0);
    let mid = if ctrl.needs_midstance() && x[0] < 0.0 {
        midstance_of(plant, x, &u_prev, opts).ok().map(|m| m.1)
    } else {
        None
    };
    let p = ctrl.foot_placement(&Measurement {
        k: 0,
        x_start: *x,
        midstance: mid,
        yaw: 0.0,
    });
    plant
        .step(x, &plant.input(p, 0.0), opts)
        .ok()
        .map(|i| i.x_plus)
}

/// Jacobian of [`closed_loop_step`] at `x` by central differences with step `h` (the
/// controllers need not be differentiable in closed form: the predictive one solves for its
/// placement). `None` if a perturbed step falls.
pub fn closed_loop_jacobian<W: Walker<N, M>, const N: usize, const M: usize>(
    plant: &W,
    x: &[f64; N],
    ctrl: &mut dyn Controller<N>,
    opts: &strider_hybrid::StrideOptions,
    h: f64,
) -> Option<nalgebra::SMatrix<f64, N, N>> {
    let mut j = nalgebra::SMatrix::<f64, N, N>::zeros();
    for c in 0..N {
        let (mut xp, mut xm) = (*x, *x);
        xp[c] += h;
        xm[c] -= h;
        let fp = closed_loop_step(plant, &xp, ctrl, opts)?;
        let fm = closed_loop_step(plant, &xm, ctrl, opts)?;
        for r in 0..N {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    Some(j)
}

/// Largest eigenvalue modulus of a closed-loop Jacobian once the neutral eigenvalues
/// (`|lambda - 1| < 1e-4`) are left out, and how many were. Neutral directions move the walker
/// to a neighbouring cycle: the energy (no foot placement changes it) and, for the symmetry
/// controllers, the step width too (every cycle's placement reproduces itself).
pub fn spectral_radius_off_family<const N: usize>(
    j: &nalgebra::SMatrix<f64, N, N>,
) -> (f64, usize) {
    let ev = strider_hybrid::eigenvalues(j);
    let neutral = |e: &(f64, f64)| (e.0 - 1.0).hypot(e.1) < 1e-4;
    let rho = ev
        .iter()
        .filter(|e| !neutral(e))
        .map(|e| e.0.hypot(e.1))
        .fold(0.0, f64::max);
    (rho, ev.iter().filter(|e| neutral(e)).count())
}
