//! The stride (Poincaré) map: integrate the stance phase from the post-impact state until the
//! impact guard fires (located on the dense output), then apply the reset.

use crate::dop853::{Counters, Dop853, StepFailure, Tolerances};
use crate::model::{Direction, HybridModel, MAX_FALL_EVENTS, MAX_INTERNAL_EVENTS};
use crate::real::Dual;
use crate::state::{OdeState, Tangent};
use strider_numerics::brent;

/// Options of one stride.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StrideOptions {
    /// Integrator tolerances.
    pub tol: Tolerances,
    /// A step with no impact before this time (s) ends as [`FallCause::NoImpact`].
    pub t_max: f64,
    /// Largest integrator step (s).
    pub h_max: f64,
}

impl Default for StrideOptions {
    fn default() -> Self {
        StrideOptions {
            tol: Tolerances::default(),
            t_max: 20.0,
            h_max: f64::INFINITY,
        }
    }
}

impl StrideOptions {
    /// Default options with the given integrator tolerances.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        StrideOptions {
            tol: Tolerances { rtol, atol },
            ..Default::default()
        }
    }
}

/// Why a stride ended without an impact.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FallCause<F> {
    /// A model fall event (or an inadmissible impact).
    Model(F),
    /// No impact before the time limit.
    NoImpact,
    /// The integration broke down (a warning, not physics): the state is the last good one.
    Numerical(StepFailure),
}

/// A stride that did not reach an admissible impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fall<const N: usize, F> {
    /// Why.
    pub cause: FallCause<F>,
    /// When (s since the start of the step).
    pub t: f64,
    /// The state then.
    pub x: [f64; N],
}

/// A completed stride.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact<const N: usize> {
    /// Impact time (s since the start of the step).
    pub t: f64,
    /// State just before impact.
    pub x_minus: [f64; N],
    /// State just after impact: the start of the next step.
    pub x_plus: [f64; N],
    /// Integrator work.
    pub counters: Counters,
}

/// Access to the physical state inside an integrated state.
pub(crate) trait HasState<const N: usize>: OdeState {
    fn state(&self) -> &[f64; N];
}
impl<const N: usize> HasState<N> for [f64; N] {
    fn state(&self) -> &[f64; N] {
        self
    }
}
impl<const N: usize> HasState<N> for Tangent<N> {
    fn state(&self) -> &[f64; N] {
        &self.x
    }
}
impl<const N: usize, const M: usize> HasState<N> for crate::state::InputTangent<N, M> {
    fn state(&self) -> &[f64; N] {
        &self.x
    }
}

/// An optional trajectory observer: the sample interval (s) and the callback `f(t, state)`.
pub type Observer<'a, S> = Option<(f64, &'a mut dyn FnMut(f64, &S))>;

/// Where the integration stopped.
pub(crate) enum Hit<S> {
    /// Event `i` fired (0 = impact guard, `1 + k` = fall event k) at `t` with state `s`.
    Event {
        index: usize,
        t: f64,
        s: S,
    },
    /// Internal event `index` fired at `t` with state `s` (before its jump).
    Internal {
        index: usize,
        t: f64,
        s: S,
    },
    TimeLimit {
        t: f64,
        s: S,
    },
    Failed {
        failure: StepFailure,
        t: f64,
        s: S,
    },
}

/// Round-off band around zero in which an event function counts as "on" the surface.
const EVENT_ZERO: f64 = 1e-13;

/// Event functions watched at once: the guard, the fall events, the internal events.
const MAX_EVENTS: usize = 1 + MAX_FALL_EVENTS + MAX_INTERNAL_EVENTS;

/// Integrates from `s0` at time `t_start` until the first event, sending dense samples to
/// `observer` every `sample_dt` seconds (if given).
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_until_event<Mo, S, F, const N: usize, const M: usize>(
    model: &Mo,
    f: &mut F,
    s0: S,
    u: &[f64; M],
    opts: &StrideOptions,
    t_start: f64,
    mut observer: Observer<'_, S>,
    counters: &mut Counters,
) -> Hit<S>
where
    Mo: HybridModel<N, M>,
    S: HasState<N>,
    F: FnMut(&S) -> S,
{
    let nf = model.fall_event_count().min(MAX_FALL_EVENTS);
    let ni = model.internal_event_count().min(MAX_INTERNAL_EVENTS);
    let guard_dir = model.guard_direction();
    let mut dirs = [Direction::Falling; MAX_EVENTS];
    dirs[0] = guard_dir;
    for (i, d) in dirs.iter_mut().enumerate().skip(1).take(nf) {
        *d = model.fall_event(i - 1).0;
    }
    for k in 0..ni {
        dirs[1 + nf + k] = model.internal_direction(k);
    }
    let ne = 1 + nf + ni;
    // g[0] is the guard, g[1..=nf] the fall events, then the internal events; each step's
    // values come from one call (plus one per internal event).
    let eval = |x: &[f64; N], fx: &[f64; N], out: &mut [f64; MAX_EVENTS]| -> f64 {
        let ev = model.event_values(x, fx, u);
        out[0] = ev.guard;
        out[1..=MAX_FALL_EVENTS].copy_from_slice(&ev.falls);
        for k in 0..ni {
            out[1 + nf + k] = model.internal_guard(k, x, u);
        }
        ev.guard_rate
    };

    let mut ig = Dop853::new(f, t_start, s0, opts.tol, opts.h_max);
    let mut g = [0.0; MAX_EVENTS];
    let mut g_rate_old = eval(s0.state(), ig.f().state(), &mut g);
    // armed[i]: the function has been strictly on its pre-crossing side.
    let mut armed = [false; MAX_EVENTS];
    for i in 0..ne {
        let pre = dirs[i].pre_sign();
        if g[i] * pre > EVENT_ZERO {
            armed[i] = true;
        } else if i > 0 && i <= nf && g[i] * pre < -EVENT_ZERO {
            // A fall event already past its surface: fall at once.
            counters.nfev += ig.counters.nfev;
            return Hit::Event {
                index: i,
                t: t_start,
                s: s0,
            };
        }
    }

    let mut next_sample = 0.0;
    if let Some((dt, obs)) = observer.as_mut() {
        obs(t_start, &s0);
        // The sample grid of the whole stride: multiples of dt.
        next_sample = if t_start == 0.0 {
            *dt
        } else {
            ((t_start / *dt).floor() + 1.0) * *dt
        };
    }
    let result = loop {
        if let Err(failure) = ig.step(f) {
            break Hit::Failed {
                failure,
                t: ig.t(),
                s: *ig.y(),
            };
        }
        let (t0, t1) = (ig.t_old(), ig.t());
        let g_old = g;
        let g_rate_new = eval(ig.y().state(), ig.f().state(), &mut g);
        // Earliest crossing in this step.
        let mut best: Option<(f64, usize)> = None;
        for i in 0..ne {
            let pre = dirs[i].pre_sign();
            if armed[i] && g[i] * pre <= 0.0 {
                let tr = locate_root(&mut ig, f, model, u, i, t0, t1, g_old[i], g[i]);
                if best.is_none_or(|(tb, _)| tr < tb) {
                    best = Some((tr, i));
                }
            } else if i == 0 && armed[0] && g_rate_old * pre < 0.0 && g_rate_new * pre > 0.0 {
                // The guard turned back toward its start side inside the step: it may have
                // dipped through zero and back (grazing). Look inside on the dense output.
                if let Some(tr) = probe_graze(&mut ig, f, model, u, t0, t1, g_old[0], pre) {
                    if best.is_none_or(|(tb, _)| tr < tb) {
                        best = Some((tr, 0));
                    }
                }
            }
        }
        for i in 0..ne {
            if g[i] * dirs[i].pre_sign() > EVENT_ZERO {
                armed[i] = true;
            }
        }
        g_rate_old = g_rate_new;
        let t_stop = match best {
            Some((tr, _)) => tr,
            None => t1.min(opts.t_max),
        };
        if let Some((dt, obs)) = observer.as_mut() {
            while next_sample < t_stop {
                let s = ig.dense(f, next_sample);
                obs(next_sample, &s);
                next_sample += *dt;
            }
        }
        if let Some((tr, i)) = best {
            let s = if tr == t1 { *ig.y() } else { ig.dense(f, tr) };
            if let Some((_, obs)) = observer.as_mut() {
                obs(tr, &s);
            }
            break if i > nf {
                Hit::Internal {
                    index: i - 1 - nf,
                    t: tr,
                    s,
                }
            } else {
                Hit::Event { index: i, t: tr, s }
            };
        }
        if t1 >= opts.t_max {
            let s = ig.dense(f, opts.t_max);
            break Hit::TimeLimit { t: opts.t_max, s };
        }
    };
    counters.nfev += ig.counters.nfev;
    counters.accepted += ig.counters.accepted;
    counters.rejected += ig.counters.rejected;
    result
}

/// Value of event `i` on the dense output at `t`.
fn event_at<Mo, S, F, const N: usize, const M: usize>(
    ig: &mut Dop853<S>,
    f: &mut F,
    model: &Mo,
    u: &[f64; M],
    i: usize,
    t: f64,
) -> f64
where
    Mo: HybridModel<N, M>,
    S: HasState<N>,
    F: FnMut(&S) -> S,
{
    let s = ig.dense(f, t);
    let nf = model.fall_event_count().min(MAX_FALL_EVENTS);
    if i == 0 {
        model.guard(s.state(), u)
    } else if i <= nf {
        let mut out = [0.0; MAX_FALL_EVENTS];
        model.fall_events(s.state(), u, &mut out);
        out[i - 1]
    } else {
        model.internal_guard(i - 1 - nf, s.state(), u)
    }
}

/// Brent's method on the dense output for the zero of event `i` in `[a, b]`, to a few ulp of t.
#[allow(clippy::too_many_arguments)]
fn locate_root<Mo, S, F, const N: usize, const M: usize>(
    ig: &mut Dop853<S>,
    f: &mut F,
    model: &Mo,
    u: &[f64; M],
    i: usize,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
) -> f64
where
    Mo: HybridModel<N, M>,
    S: HasState<N>,
    F: FnMut(&S) -> S,
{
    if fb == 0.0 {
        return b;
    }
    brent(|t| event_at(ig, f, model, u, i, t), a, b, fa, fb, 0.0, 0.0)
}

/// Checks a step in which the guard turned around for a dip through zero; returns the first
/// crossing in the guard's direction, if any.
#[allow(clippy::too_many_arguments)]
fn probe_graze<Mo, S, F, const N: usize, const M: usize>(
    ig: &mut Dop853<S>,
    f: &mut F,
    model: &Mo,
    u: &[f64; M],
    a: f64,
    b: f64,
    fa: f64,
    pre: f64,
) -> Option<f64>
where
    Mo: HybridModel<N, M>,
    S: HasState<N>,
    F: FnMut(&S) -> S,
{
    // The guard's rate changes sign once in the step: it has one interior extremum. Find it
    // by golden-section search on the dense output, then the first crossing before it.
    let g = |ig: &mut Dop853<S>, f: &mut F, t: f64| event_at(ig, f, model, u, 0, t) * pre;
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, b);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let mut g1 = g(ig, f, x1);
    let mut g2 = g(ig, f, x2);
    for _ in 0..60 {
        if g1 <= 0.0 || g2 <= 0.0 {
            break;
        }
        if g1 < g2 {
            hi = x2;
            (x2, g2) = (x1, g1);
            x1 = hi - r * (hi - lo);
            g1 = g(ig, f, x1);
        } else {
            lo = x1;
            (x1, g1) = (x2, g2);
            x2 = lo + r * (hi - lo);
            g2 = g(ig, f, x2);
        }
        if hi - lo <= 1e-12 * (b - a) {
            break;
        }
    }
    let (tm, gm) = if g1 <= g2 { (x1, g1) } else { (x2, g2) };
    if gm > 0.0 {
        return None;
    }
    let root = |t| event_at(ig, f, model, u, 0, t);
    Some(brent(root, a, tm, fa, gm * pre, 0.0, 0.0))
}

/// Turns a stop that is not an impact into a [`Fall`].
pub(crate) fn fall_from_hit<Mo, S, const N: usize, const M: usize>(
    model: &Mo,
    hit: &Hit<S>,
) -> Option<Fall<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
    S: HasState<N>,
{
    match hit {
        Hit::Event { index: 0, .. } | Hit::Internal { .. } => None,
        Hit::Event { index, t, s } => Some(Fall {
            cause: FallCause::Model(model.fall_event(index - 1).1),
            t: *t,
            x: *s.state(),
        }),
        Hit::TimeLimit { t, s } => Some(Fall {
            cause: FallCause::NoImpact,
            t: *t,
            x: *s.state(),
        }),
        Hit::Failed { failure, t, s } => Some(Fall {
            cause: FallCause::Numerical(*failure),
            t: *t,
            x: *s.state(),
        }),
    }
}

/// One stride `x+ = S(x0, u)`: the stance phase from `x0` until impact (through the
/// model's internal events, if any), then the reset.
pub fn stride<Mo, const N: usize, const M: usize>(
    model: &Mo,
    x0: &[f64; N],
    u: &[f64; M],
    opts: &StrideOptions,
) -> Result<Impact<N>, Fall<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    stride_observed(model, x0, u, opts, None)
}

/// [`stride`] that also sends the trajectory, sampled every `sample_dt` seconds on the dense
/// output (plus the start, each internal event before and after its jump, and the impact
/// instant), to `observer(t, x)`.
pub fn stride_observed<Mo, const N: usize, const M: usize>(
    model: &Mo,
    x0: &[f64; N],
    u: &[f64; M],
    opts: &StrideOptions,
    observer: Observer<'_, [f64; N]>,
) -> Result<Impact<N>, Fall<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    let mut counters = Counters::default();
    let mut f = |x: &[f64; N]| model.flow(x, u);
    let mut observer = observer;
    let (mut x, mut t0) = (*x0, 0.0);
    // Through the internal events: each jumps the state and the integration restarts.
    let hit = loop {
        let obs = observer
            .as_mut()
            .map(|(dt, o)| (*dt, &mut **o as &mut dyn FnMut(f64, &[f64; N])));
        match integrate_until_event(model, &mut f, x, u, opts, t0, obs, &mut counters) {
            Hit::Internal { index, t, s } => {
                x = model.internal_reset(index, &s, u);
                t0 = t;
            }
            hit => break hit,
        }
    };
    if let Some(fall) = fall_from_hit(model, &hit) {
        return Err(fall);
    }
    let Hit::Event { t, s, .. } = hit else {
        unreachable!()
    };
    model.check_impact(&s, u).map_err(|reason| Fall {
        cause: FallCause::Model(reason),
        t,
        x: s,
    })?;
    let x_plus = model.reset(&s, u);
    Ok(Impact {
        t,
        x_minus: s,
        x_plus,
        counters,
    })
}

/// Evaluates `f` generically at `x` and returns its Jacobian `df/dx` (exact, by dual numbers).
pub fn jacobian<const N: usize, const K: usize>(
    f: impl Fn(&[Dual<N>; N]) -> [Dual<N>; K],
    x: &[f64; N],
) -> ([f64; K], [[f64; N]; K]) {
    let y = f(&crate::real::seed(x));
    (
        std::array::from_fn(|i| y[i].re),
        std::array::from_fn(|i| y[i].du),
    )
}

/// Where [`advance`] stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Advance<const N: usize> {
    /// The time was reached before any impact: the state then.
    Reached([f64; N]),
    /// The impact came first.
    Impact(Impact<N>),
}

/// Integrates the stance phase from `x0` for at most `duration` seconds: used to split a step
/// (a push at a given phase, a decision at mid-stance) without losing the impact event.
pub fn advance<Mo, const N: usize, const M: usize>(
    model: &Mo,
    x0: &[f64; N],
    u: &[f64; M],
    duration: f64,
    opts: &StrideOptions,
) -> Result<Advance<N>, Fall<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    let o = StrideOptions {
        t_max: duration,
        ..*opts
    };
    match stride(model, x0, u, &o) {
        Ok(imp) => Ok(Advance::Impact(imp)),
        Err(Fall {
            cause: FallCause::NoImpact,
            x,
            ..
        }) => Ok(Advance::Reached(x)),
        Err(f) => Err(f),
    }
}
