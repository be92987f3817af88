//! The hybrid walker model: continuous flow, an impact guard, a reset map, and fall events.

use crate::real::{lift, Dual, Real};

/// Which zero crossing of an event function counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Direction {
    /// From positive to negative.
    Falling,
    /// From negative to positive.
    Rising,
}

impl Direction {
    /// +1 where the function must start (the "armed" side), -1 where it ends.
    pub(crate) fn pre_sign(self) -> f64 {
        match self {
            Direction::Falling => 1.0,
            Direction::Rising => -1.0,
        }
    }
}

/// Most fall events a model may declare.
pub const MAX_FALL_EVENTS: usize = 8;

/// Most internal events a model may declare ([`HybridModel::internal_event_count`]).
pub const MAX_INTERNAL_EVENTS: usize = 2;

/// Event-function values at one state, as the event loop reads them after every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventValues {
    /// The impact guard `g(x, u)`.
    pub guard: f64,
    /// Its rate along the flow, `dg/dt = g_x . f(x)` (for grazing detection).
    pub guard_rate: f64,
    /// Fall-event values, `[..fall_event_count()]`.
    pub falls: [f64; MAX_FALL_EVENTS],
}

/// A hybrid walker: one continuous mode (the stance phase) closed by an impact.
///
/// The state `x` has `N` components; the input `u` (e.g. the foot placement) has `M` and is
/// held constant during a step. For massless swing legs inputs act only at the guard and at
/// the reset; a model whose stance flow depends on the input too (a swing leg with mass driven
/// toward the commanded placement) says so with [`Self::flow_uses_input`], and the
/// linearization then carries the input sensitivity `dx(t)/du` along the flow.
///
/// `flow`, `guard` and `reset` are written once, generic over [`Real`]: the hybrid layer
/// evaluates them with dual numbers to get exact Jacobians (`df/dx`, `dg/dx`, `dg/du`,
/// `dR/dx`, `dR/du`) for the variational equations and the saltation correction.
///
/// Event semantics: the guard fires at its first crossing in [`Self::guard_direction`] *after*
/// it has been strictly on the starting side (beyond round-off). A step that begins exactly
/// on the guard (the foot is put down where the last one lifted) therefore does not end at
/// `t = 0`. Fall events fire at their first crossing in their direction, or at `t = 0` when
/// the step already starts past them.
pub trait HybridModel<const N: usize, const M: usize>: Sync {
    /// Model-specific reasons for a fall.
    type Fall: Copy + std::fmt::Debug + PartialEq + Send + Sync;

    /// The autonomous vector field `dx/dt = f(x, u)` of the stance phase (`u` held constant).
    fn flow<T: Real>(&self, x: &[T; N], u: &[T; M]) -> [T; N];

    /// Whether [`Self::flow`] depends on `u`. `false` (the default) lets the linearization
    /// skip the input sensitivities: `dS/du` then comes from the guard and the reset alone.
    fn flow_uses_input(&self) -> bool {
        false
    }

    /// The impact guard `g(x, u)`; impact is its crossing in [`Self::guard_direction`].
    fn guard<T: Real>(&self, x: &[T; N], u: &[T; M]) -> T;

    /// Crossing direction of the guard at impact.
    fn guard_direction(&self) -> Direction {
        Direction::Falling
    }

    /// The impact (jump) map `x+ = R(x-, u)`.
    fn reset<T: Real>(&self, x_minus: &[T; N], u: &[T; M]) -> [T; N];

    /// Physical admissibility of an impact, checked before the reset (e.g. an impulse that
    /// would have to pull on the floor).
    fn check_impact(&self, _x_minus: &[f64; N], _u: &[f64; M]) -> Result<(), Self::Fall> {
        Ok(())
    }

    /// Number of fall events (at most [`MAX_FALL_EVENTS`]).
    fn fall_event_count(&self) -> usize {
        0
    }

    /// Writes the values of the fall event functions at `x` (input `u`) into
    /// `out[..fall_event_count()]`.
    fn fall_events(&self, _x: &[f64; N], _u: &[f64; M], _out: &mut [f64]) {}

    /// The guard, its rate along the flow and the fall events at `x` (with `fx = f(x)`),
    /// evaluated together once per integrator step. Override it to share work (the
    /// trigonometry) between them; the default calls [`Self::guard`], a dual-number
    /// directional derivative of it, and [`Self::fall_events`].
    fn event_values(&self, x: &[f64; N], fx: &[f64; N], u: &[f64; M]) -> EventValues {
        let xd: [Dual<1>; N] = std::array::from_fn(|i| Dual {
            re: x[i],
            du: [fx[i]],
        });
        let g = self.guard(&xd, &lift::<Dual<1>, M>(u));
        let mut falls = [0.0; MAX_FALL_EVENTS];
        self.fall_events(x, u, &mut falls);
        EventValues {
            guard: g.re,
            guard_rate: g.du[0],
            falls,
        }
    }

    /// Crossing direction and fall reason of fall event `i`.
    fn fall_event(&self, _i: usize) -> (Direction, Self::Fall) {
        unreachable!("model declared no fall events")
    }

    /// Number of internal events (at most [`MAX_INTERNAL_EVENTS`]): guarded jumps inside a
    /// stride that do not end it (a swing knee striking its lock), so that one stride runs
    /// through several guarded phases. Internal event `i` fires like the guard, at the first
    /// crossing of [`Self::internal_guard`] in [`Self::internal_direction`] after it has been
    /// strictly on the starting side; the integration then restarts from
    /// [`Self::internal_reset`] at the same time and goes on to the impact (or the next
    /// internal event). [`crate::linearize`] applies the saltation correction at each one.
    /// A model keeps track of its phase in its state (an internal guard that has done its
    /// job stays on its starting side).
    fn internal_event_count(&self) -> usize {
        0
    }

    /// The guard of internal event `i`.
    fn internal_guard<T: Real>(&self, _i: usize, _x: &[T; N], _u: &[T; M]) -> T {
        unreachable!("model declared no internal events")
    }

    /// Crossing direction of internal event `i`.
    fn internal_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }

    /// The jump `x+ = R_i(x-, u)` at internal event `i`.
    fn internal_reset<T: Real>(&self, _i: usize, x: &[T; N], _u: &[T; M]) -> [T; N] {
        *x
    }
}
