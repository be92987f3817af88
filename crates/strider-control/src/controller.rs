//! Controllers: what a real walker could measure during a step -> the foot placement `u_k`
//! that ends step `k`.

use nalgebra::SMatrix;
use strider_hybrid::StrideOptions;
use strider_simple::{midstance_of, SimpleWalker, Walker};

use crate::design::Design;

/// What the walker has measured when it must commit to the next foot placement. `N` is the
/// model's state dimension (4 for the point walker).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const N: usize = 4> {
    /// Step index.
    pub k: usize,
    /// The state just after the impact that started step `k` (its angles are the previous
    /// foot placement).
    pub x_start: [f64; N],
    /// The state when the hip passed over the stance foot (`phi_hip = 0`) in step `k`, if the
    /// controller asked for it ([`Controller::needs_midstance`]) and it was reached.
    pub midstance: Option<[f64; N]>,
    /// The yaw commanded for this step's impact (rad, stance-left frame; 0 unless turning).
    pub yaw: f64,
}

impl<const N: usize> Measurement<N> {
    /// A measurement at the start of step `k`, no mid-stance, no yaw.
    pub fn at_start(k: usize, x_start: [f64; N]) -> Self {
        Measurement {
            k,
            x_start,
            midstance: None,
            yaw: 0.0,
        }
    }
}

/// A foot-placement controller for any variant of the very simple walker (state dimension
/// `N`); the placement `(u1, u2)` is the first two inputs of every variant.
pub trait Controller<const N: usize = 4>: Send {
    /// A short name for tables and files.
    fn name(&self) -> String;
    /// Whether the controller decides at mid-stance (and needs [`Measurement::midstance`]).
    fn needs_midstance(&self) -> bool {
        false
    }
    /// The foot placement `u_k = (u1, u2)` ending step `k`.
    fn foot_placement(&mut self, m: &Measurement<N>) -> [f64; 2];
    /// Forgets any internal state (warm starts) before a new walk.
    fn reset(&mut self) {}
}

/// Open loop: `u = u*` always (the baseline).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenLoop {
    /// The fixed foot placement.
    pub u: [f64; 2],
}

impl<const N: usize> Controller<N> for OpenLoop {
    fn name(&self) -> String {
        "open".into()
    }
    fn foot_placement(&mut self, _m: &Measurement<N>) -> [f64; 2] {
        self.u
    }
}

/// Discrete state feedback `u_k = u* - K (x_k - x*)`, `x_k` measured at the start of step k.
#[derive(Clone, Debug, PartialEq)]
pub struct StateFeedback<const N: usize = 4> {
    /// Name (`pole` or `lqr`).
    pub label: String,
    /// Gain (2 x N): rows are the placement angles.
    pub k: SMatrix<f64, 2, N>,
    /// Design cycle state.
    pub x_star: [f64; N],
    /// Design cycle foot placement.
    pub u_star: [f64; 2],
}

impl<const N: usize> StateFeedback<N> {
    /// The feedback of a design.
    pub fn from_design(d: &Design<N>) -> Self {
        StateFeedback {
            label: d.method.clone(),
            k: d.k,
            x_star: d.x_star,
            u_star: d.u_star,
        }
    }
}

/// Keeps a placement inside the model's domain (|u| < pi/2) so a wild measurement gives a
/// fall, not an invalid input.
fn clamp_u(u: [f64; 2]) -> [f64; 2] {
    let lim = 1.5;
    [u[0].clamp(-lim, lim), u[1].clamp(-lim, lim)]
}

impl<const N: usize> Controller<N> for StateFeedback<N> {
    fn name(&self) -> String {
        self.label.clone()
    }
    fn foot_placement(&mut self, m: &Measurement<N>) -> [f64; 2] {
        let dx = nalgebra::SVector::<f64, N>::from_fn(|i, _| m.x_start[i] - self.x_star[i]);
        let du = self.k * dx;
        clamp_u([self.u_star[0] - du[0], self.u_star[1] - du[1]])
    }
}

/// The two forms of the symmetry controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SymmetryMode {
    /// Model-predictive: solve `midstance(S(x_k, (u1, u2)))_4 = 0` for `u2` with a
    /// warm-started secant (typically 2-3 predicted strides per step).
    Predictive {
        /// Largest number of secant iterations.
        max_iter: usize,
        /// Target `|phi_splay_dot|` at the next mid-stance (rad/s).
        tol: f64,
    },
    /// The linear rule `u2_k = phi_splay(k) + c sqrt(l/g) phi_splay_dot_mid(k)`: step out by
    /// the previous splay plus a dimensionless gain times this step's mid-stance sideways rate
    /// (see [`Symmetry`]).
    Linear {
        /// The dimensionless gain `c`.
        gain: f64,
    },
}

/// The symmetry controller: choose the sideways placement `u2` so that the **next** step
/// passes mid-stance (`phi_hip = 0`) with `phi_splay_dot = 0`, keeping `u1` fixed.
///
/// Why the linear rule works and needs no reference: on every cycle of the family the
/// mid-stance splay rate is 0 and the post-impact splay angle equals the last `u2`
/// (`x_k[2] = u2_{k-1}`), so `u2_k = x_k[2] + G m_k` leaves every cycle unchanged whatever its
/// speed or width. Near a cycle, the next mid-stance rate is
/// `m_{k+1} ~ a m_k + b (u2_k - u2_{k-1})` (a ~ lambda < -1, the lateral mode; b > 0, stepping
/// out slows the sideways motion); zeroing it gives `G = -a / b`. Both sensitivities scale
/// with the inverted pendulum's time constant, so `G = c sqrt(l / g)` with one dimensionless
/// `c`. Measured on four cycles (lambda from -1.3 to -4.1, widths 0.06-0.16 m, speeds
/// 0.6-1.3 m/s) every `c` in about [2.5, 4.5] settles to `|m| < 1e-9`; [`DEFAULT_LINEAR_GAIN`]
/// is the middle.
#[derive(Clone, Debug, PartialEq)]
pub struct Symmetry<W = SimpleWalker, const N: usize = 4, const M: usize = 2>
where
    W: Walker<N, M>,
{
    /// The controller's model of the walker (may differ from the plant: mismatch).
    pub model: W,
    /// The fixed hip placement `u1` (rad; sets the step length).
    pub u1: f64,
    /// Which form.
    pub mode: SymmetryMode,
    /// Integration settings of the predictions.
    pub stride: StrideOptions,
    /// The mid-stance `phi_splay_dot` aimed at (rad/s): 0 in the thesis (every cycle of the
    /// point walker passes mid-stance with none); a variant whose cycles are not symmetric
    /// can be given its reference cycle's value ([`Symmetry::with_target`]).
    pub target: f64,
    warm: Option<(f64, f64)>,
}

impl<W: Walker<N, M>, const N: usize, const M: usize> Symmetry<W, N, M> {
    /// The predictive form with its default settings (3 secant iterations, 1e-9 rad/s).
    pub fn predictive(model: W, u1: f64, stride: StrideOptions) -> Self {
        Symmetry {
            model,
            u1,
            mode: SymmetryMode::Predictive {
                max_iter: 3,
                tol: 1e-9,
            },
            stride,
            target: 0.0,
            warm: None,
        }
    }
    /// The linear rule with gain `c` (dimensionless).
    pub fn linear(model: W, u1: f64, gain: f64) -> Self {
        Symmetry {
            model,
            u1,
            mode: SymmetryMode::Linear { gain },
            stride: StrideOptions::default(),
            target: 0.0,
            warm: None,
        }
    }

    /// The same controller aiming at the mid-stance rate `target` (rad/s) instead of 0.
    pub fn with_target(mut self, target: f64) -> Self {
        self.target = target;
        self
    }

    /// Predicted next mid-stance splay rate for `u2` (None: the model predicts a fall).
    fn predict(&self, x: &[f64; N], u2: f64, yaw: f64) -> Option<f64> {
        let u = self.model.input([self.u1, u2], yaw);
        let imp = self.model.step(x, &u, &self.stride).ok()?;
        let (_, m) = midstance_of(&self.model, &imp.x_plus, &u, &self.stride).ok()?;
        Some(m[3] - self.target)
    }

    fn solve(&mut self, x: &[f64; N], yaw: f64, max_iter: usize, tol: f64) -> f64 {
        // Warm start: last step's answer and slope (the map changes little step to step).
        let (mut u_a, slope0) = self.warm.unwrap_or((x[2], f64::NAN));
        let Some(mut f_a) = self.predict(x, u_a, yaw) else {
            return u_a;
        };
        let mut slope = slope0;
        if !slope.is_finite() || slope == 0.0 {
            let h = 1e-4;
            match self.predict(x, u_a + h, yaw) {
                Some(f) if f != f_a => slope = (f - f_a) / h,
                _ => return u_a,
            }
        }
        for _ in 0..max_iter {
            if f_a.abs() <= tol {
                break;
            }
            let mut step = -f_a / slope;
            // Damp: a prediction that falls means the step went too far.
            let mut next = None;
            for _ in 0..6 {
                let u_b = (u_a + step).clamp(-1.5, 1.5);
                if let Some(f_b) = self.predict(x, u_b, yaw) {
                    next = Some((u_b, f_b));
                    break;
                }
                step *= 0.5;
            }
            let Some((u_b, f_b)) = next else { break };
            if u_b != u_a && f_b != f_a {
                slope = (f_b - f_a) / (u_b - u_a);
            }
            u_a = u_b;
            f_a = f_b;
        }
        self.warm = Some((u_a, slope));
        u_a
    }
}

impl<W: Walker<N, M>, const N: usize, const M: usize> Controller<N> for Symmetry<W, N, M> {
    fn name(&self) -> String {
        match self.mode {
            SymmetryMode::Predictive { .. } => "symmetry".into(),
            SymmetryMode::Linear { .. } => "symmetry-linear".into(),
        }
    }
    fn needs_midstance(&self) -> bool {
        matches!(self.mode, SymmetryMode::Linear { .. })
    }
    fn foot_placement(&mut self, m: &Measurement<N>) -> [f64; 2] {
        match self.mode {
            SymmetryMode::Predictive { max_iter, tol } => {
                let u2 = self.solve(&m.x_start, m.yaw, max_iter, tol);
                clamp_u([self.u1, u2])
            }
            SymmetryMode::Linear { gain } => {
                let g = gain * (self.model.leg_length() / self.model.gravity()).sqrt();
                // No mid-stance (the walker fell back or is past it): keep the last width.
                let sd = m.midstance.map_or(0.0, |s| s[3] - self.target);
                clamp_u([self.u1, m.x_start[2] + g * sd])
            }
        }
    }
    fn reset(&mut self) {
        self.warm = None;
    }
}

/// The dimensionless gain of the linear symmetry rule that serves the family (see [`Symmetry`]).
pub const DEFAULT_LINEAR_GAIN: f64 = 3.5;

/// Any of the controllers, as one cloneable type (sweeps clone one per run).
#[derive(Clone, Debug, PartialEq)]
pub enum AnyController<W = SimpleWalker, const N: usize = 4, const M: usize = 2>
where
    W: Walker<N, M>,
{
    /// Open loop.
    Open(OpenLoop),
    /// Pole placement or LQR.
    Feedback(StateFeedback<N>),
    /// Symmetry controller.
    Symmetry(Symmetry<W, N, M>),
}

impl<W: Walker<N, M>, const N: usize, const M: usize> Controller<N> for AnyController<W, N, M> {
    fn name(&self) -> String {
        match self {
            AnyController::Open(c) => Controller::<N>::name(c),
            AnyController::Feedback(c) => c.name(),
            AnyController::Symmetry(c) => c.name(),
        }
    }
    fn needs_midstance(&self) -> bool {
        match self {
            AnyController::Open(c) => Controller::<N>::needs_midstance(c),
            AnyController::Feedback(c) => c.needs_midstance(),
            AnyController::Symmetry(c) => c.needs_midstance(),
        }
    }
    fn foot_placement(&mut self, m: &Measurement<N>) -> [f64; 2] {
        match self {
            AnyController::Open(c) => c.foot_placement(m),
            AnyController::Feedback(c) => c.foot_placement(m),
            AnyController::Symmetry(c) => c.foot_placement(m),
        }
    }
    fn reset(&mut self) {
        match self {
            AnyController::Open(c) => Controller::<N>::reset(c),
            AnyController::Feedback(c) => c.reset(),
            AnyController::Symmetry(c) => c.reset(),
        }
    }
}
