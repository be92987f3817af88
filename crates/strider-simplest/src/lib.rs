//! # strider-simplest
//!
//! Garcia, Chatterjee, Ruina & Coleman's *simplest walking model* ("The simplest walking
//! model: stability, complexity, and scaling", J. Biomech. Eng. 120:281–288, 1998) on the
//! generic hybrid layer [`strider_hybrid`]. It is the independent, published check of that
//! layer: a fixed point given to 15 digits, a stable gait, and a period-doubling slope.
//!
//! ## Conventions and units
//!
//! Everything is dimensionless: leg length `l = 1`, gravity `g = 1`, so time is in units of
//! `sqrt(l/g)`; the foot/hip mass ratio is taken to 0 (the limit the paper studies). Angles
//! are in radians. The state is `x = (theta, theta_dot, phi, phi_dot)` as in the paper:
//!
//! - `theta`: stance-leg angle from the slope normal (positive = hip behind the foot, so a
//!   step runs from `theta > 0` to `theta < 0`);
//! - `phi`: angle between the legs (swing leg relative to stance leg);
//! - the slope `gamma` ([`SimplestWalker::slope`]) is the only parameter.
//!
//! Swing phase: `theta_ddot = sin(theta - gamma)`,
//! `phi_ddot = sin(phi) (theta_dot^2 - cos(theta - gamma)) + sin(theta - gamma)`.
//! Heel strike: `phi - 2 theta = 0` with the legs apart (`theta < 0`, swing foot in front),
//! crossed upward; the foot-scuffing zero of `phi - 2 theta` near mid-stance is ignored, as
//! in the paper. Reset: `theta+ = -theta-`, `theta_dot+ = cos(2 theta-) theta_dot-`,
//! `phi+ = -2 theta-`, `phi_dot+ = cos(2 theta-) (1 - cos(2 theta-)) theta_dot-`.
//! States handed to and returned by the stride map are *post-impact* (start of a step).
//!
//! ## Findings
//!
//! At `gamma = 0.009` the fixed point reproduces the published one to ~3e-11 (default
//! tolerances), with eigenvalues `-0.190100 +- 0.557599 i` (modulus 0.589; the paper's
//! finite-difference estimate is `-0.191 +- 0.556 i`) and two at round-off (`phi+`, `phi_dot+`
//! are functions of `theta-`, `theta_dot-`). The step time is 3.8824637527; we could not
//! confirm a published value, but an independent SciPy integration from the published state
//! agrees to 1e-10. Along the stable branch, continued in slope, the largest eigenvalue
//! modulus crosses 1 (a real eigenvalue through -1: period doubling) at
//! `gamma = 0.0150884` (the paper: ~0.0151). The period-one cycle persists, unstable,
//! beyond it (e.g. eigenvalue -3.3726 at `gamma = 0.03`).
#![warn(missing_docs)]

use serde::Serialize;
use strider_hybrid::{
    eigenvalues, fixed_point, Direction, FallCause, FixedPointError, HybridModel, NewtonOptions,
    Real, StrideOptions,
};

/// Smallest slope not accepted (the model needs `gamma > 0` to walk).
pub const MIN_SLOPE: f64 = 0.0;
/// Largest slope not accepted. Period-one gaits do not exist much beyond `gamma ~ 0.019`.
pub const MAX_SLOPE: f64 = 0.05;

/// Gain of the guard's disarming term for `theta > theta_c` (see [`SimplestWalker`]).
///
/// Before scuffing, `phi - 2 theta` stays below ~0.15 on the stable branch while
/// `theta - theta_c` exceeds ~0.4 gamma^(1/3), so 100 leaves a wide margin.
const GUARD_DISARM_GAIN: f64 = 100.0;

/// Why a step of the simplest walker did not end in a heel strike.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimplestFall {
    /// The stance leg stopped (`theta_dot` rose through 0) before reaching mid-stance
    /// (`theta = gamma`): the walker falls back down the way it came.
    FellBackward,
    /// The stance leg reached `theta = -pi/2`: the hip hit the slope in front.
    FellForward,
    /// The stance leg reached `theta = +pi/2`: the hip hit the slope behind.
    HipDownBehind,
    /// The guard fired in its disarmed region `theta > theta_c = -0.4 gamma^(1/3)` (see
    /// [`SimplestWalker`]): a contact with the legs nearly together, not a heel strike.
    /// Happens only far from a gait (e.g. the swing leg has not passed the stance leg by
    /// mid-stance).
    EarlyContact,
}

/// Errors of this crate.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimplestError {
    /// The slope is not finite or outside the accepted open interval.
    #[error(
        "slope gamma = {slope} rad is not accepted: it must be finite and in the open \
         interval ({MIN_SLOPE}, {MAX_SLOPE}) rad"
    )]
    InvalidSlope {
        /// The rejected value.
        slope: f64,
    },
    /// The initial guess has a non-finite component.
    #[error("initial guess {guess:?} has a non-finite component")]
    InvalidGuess {
        /// The rejected guess.
        guess: [f64; 4],
    },
    /// A stride from a Newton iterate did not reach a heel strike.
    #[error("walker fell during the gait search: {cause:?} at t = {t} from state {x:?}")]
    Fell {
        /// Why (model fall, no impact in time, or numerical breakdown).
        cause: FallCause<SimplestFall>,
        /// Time of the fall since the start of the step.
        t: f64,
        /// State at the fall.
        x: [f64; 4],
    },
    /// The heel strike was tangential at an iterate (impact time not differentiable).
    #[error("heel strike is tangential (grazing) at a Newton iterate")]
    Grazing,
    /// Newton did not converge (no period-one gait near the guess, or none at this slope).
    #[error("no period-one gait found: Newton stopped after {iterations} iterations with residual {residual:e}")]
    NotConverged {
        /// Best residual `max |S(x) - x|` reached.
        residual: f64,
        /// Iterations used.
        iterations: usize,
    },
}

/// The simplest walker on a slope `gamma` (rad): a point-mass hip on two massless legs with
/// infinitesimal feet (see the crate docs for the equations and conventions).
///
/// As a [`HybridModel<4, 0>`] (no inputs, `u = [T; 0]`) its guard, crossed
/// [`Direction::Rising`], is
///
/// - `G = phi - 2 theta` for `theta <= theta_c`, with `theta_c = -0.4 gamma^(1/3)`
///   ([`SimplestWalker::disarm_angle`]; heel strike on the gaits is near
///   `theta = -0.97 gamma^(1/3)`);
/// - `G = phi - 2 theta - 100 (theta - theta_c)` for `theta > theta_c` (continuous).
///
/// Along a step `phi - 2 theta` starts at 0 and rises, falls through 0 at the foot-scuffing
/// point (near `theta ~ 1.5 gamma`, ignored as in the paper), and rises through 0 at heel
/// strike. The direction alone excludes scuffing, but a perturbed start slightly below
/// `phi = 2 theta` (finite differences, Newton iterates) would be armed and end the step at
/// once; the disarming term keeps `G` strictly negative until the stance leg is well past
/// the slope normal, so that cannot happen. Near the heel strike `G` is exactly
/// `phi - 2 theta`, so its gradient, and with it the saltation matrix, is exact. An impact
/// with `theta- > theta_c` is rejected as [`SimplestFall::EarlyContact`]. Gaits whose step
/// is less than ~40% of the stable gait's are not representable.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SimplestWalker {
    /// Slope angle `gamma` (rad), in `(0, 0.05)`.
    pub slope: f64,
}

impl SimplestWalker {
    /// A walker on slope `slope` (rad); rejects non-finite values and values outside
    /// `(MIN_SLOPE, MAX_SLOPE)`.
    pub fn new(slope: f64) -> Result<Self, SimplestError> {
        if slope.is_finite() && slope > MIN_SLOPE && slope < MAX_SLOPE {
            Ok(SimplestWalker { slope })
        } else {
            Err(SimplestError::InvalidSlope { slope })
        }
    }

    /// The angle `theta_c = -0.4 gamma^(1/3)` (rad) above which the heel-strike guard is
    /// disarmed (see [`SimplestWalker`]).
    pub fn disarm_angle(&self) -> f64 {
        -0.4 * self.slope.cbrt()
    }

    /// Mechanical energy per unit hip mass of the stance pendulum,
    /// `E = theta_dot^2 / 2 + cos(theta - gamma)` (the hip's kinetic energy plus its height
    /// above the stance foot measured along the vertical; the feet carry no energy in the
    /// `m/M -> 0` limit). Conserved during a step; lost at heel strike.
    pub fn stance_energy(&self, x: &[f64; 4]) -> f64 {
        0.5 * x[1] * x[1] + (x[0] - self.slope).cos()
    }

    /// The default Newton starting point: an approximation of the stable long-period gait.
    ///
    /// `theta` and `theta_dot` come from a cubic fit in `c = gamma^(1/3)` to that branch
    /// (computed independently with SciPy for `1e-4 <= gamma <= 0.018`, fit error < 1e-6;
    /// the leading term `0.971 gamma^(1/3)` is the paper's scaling law); `phi` and
    /// `phi_dot` are the values a heel strike produces from them (`phi = 2 theta`,
    /// `phi_dot = (1 - cos 2 theta) theta_dot`). Only a guess: Newton refines it.
    pub fn default_guess(&self) -> [f64; 4] {
        let c = self.slope.cbrt();
        let poly = |p: [f64; 4]| ((p[0] * c + p[1]) * c + p[2]) * c + p[3];
        let theta = c * poly([
            3.142_174_52e-2,
            -1.925_940_49e-1,
            4.911_004_48e-4,
            9.709_425_33e-1,
        ]);
        let theta_dot = theta * poly([7.469_546e-2, 1.078_555_73, 1.410_93e-3, -1.045_243_6]);
        [
            theta,
            theta_dot,
            2.0 * theta,
            (1.0 - (2.0 * theta).cos()) * theta_dot,
        ]
    }
}

impl HybridModel<4, 0> for SimplestWalker {
    type Fall = SimplestFall;

    fn flow<T: Real>(&self, x: &[T; 4], _u: &[T; 0]) -> [T; 4] {
        let (theta, theta_dot, phi, phi_dot) = (x[0], x[1], x[2], x[3]);
        let s = (theta - self.slope).sin();
        let c = (theta - self.slope).cos();
        [theta_dot, s, phi_dot, phi.sin() * (theta_dot.sq() - c) + s]
    }

    fn guard<T: Real>(&self, x: &[T; 4], _u: &[T; 0]) -> T {
        let g = x[2] - x[0] * 2.0;
        let theta_c = self.disarm_angle();
        if x[0].re() > theta_c {
            g - (x[0] - theta_c) * GUARD_DISARM_GAIN
        } else {
            g
        }
    }

    fn guard_direction(&self) -> Direction {
        Direction::Rising
    }

    fn reset<T: Real>(&self, x_minus: &[T; 4], _u: &[T; 0]) -> [T; 4] {
        let theta = x_minus[0];
        let theta_dot = x_minus[1];
        let c2 = (theta * 2.0).cos();
        [
            -theta,
            c2 * theta_dot,
            theta * -2.0,
            c2 * (-c2 + 1.0) * theta_dot,
        ]
    }

    fn check_impact(&self, x_minus: &[f64; 4], _u: &[f64; 0]) -> Result<(), SimplestFall> {
        if x_minus[0] <= self.disarm_angle() {
            Ok(())
        } else {
            Err(SimplestFall::EarlyContact)
        }
    }

    fn fall_event_count(&self) -> usize {
        3
    }

    fn fall_events(&self, x: &[f64; 4], _u: &[f64; 0], out: &mut [f64]) {
        // theta_dot can only rise through 0 while theta_ddot = sin(theta - gamma) > 0, i.e.
        // before mid-stance: that is the backward fall.
        out[0] = x[1];
        out[1] = x[0] + std::f64::consts::FRAC_PI_2;
        out[2] = std::f64::consts::FRAC_PI_2 - x[0];
    }

    fn fall_event(&self, i: usize) -> (Direction, SimplestFall) {
        match i {
            0 => (Direction::Rising, SimplestFall::FellBackward),
            1 => (Direction::Falling, SimplestFall::FellForward),
            _ => (Direction::Falling, SimplestFall::HipDownBehind),
        }
    }
}

/// A period-one gait: a fixed point of the stride map and its stability.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimplestGait {
    /// The fixed point `(theta, theta_dot, phi, phi_dot)` just after heel strike.
    pub x_star: [f64; 4],
    /// Step period (dimensionless time, units of `sqrt(l/g)`).
    pub step_time: f64,
    /// Eigenvalues `(re, im)` of `a`, by decreasing modulus; the gait is stable when all
    /// moduli are < 1. Two are ~0: `phi+`, `phi_dot+` follow from `theta-`, `theta_dot-`.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Exact (variational + saltation) Jacobian `dS/dx` of the stride map at `x_star`,
    /// row-major.
    pub a: [[f64; 4]; 4],
    /// `max_i |S(x*)_i - x*_i|` from a plain stride.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

impl SimplestGait {
    /// The gait on `slope` as `strider simplest cycle --json` prints it (and the Python
    /// binding's `SimplestGait.to_dict` returns).
    pub fn report(&self, slope: f64) -> SimplestGaitReport<'_> {
        SimplestGaitReport {
            slope,
            x_star: self.x_star,
            step_time: self.step_time,
            eigenvalues: &self.eigenvalues,
            a: &self.a,
            residual: self.residual,
            state_order: ["theta", "theta_dot", "phi", "phi_dot"],
        }
    }
}

/// See [`SimplestGait::report`]: the gait with its slope and the names of the state's
/// entries; `A` row-major, eigenvalues as `[re, im]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SimplestGaitReport<'a> {
    /// The slope gamma (rad).
    pub slope: f64,
    /// The fixed point.
    pub x_star: [f64; 4],
    /// Step period (dimensionless).
    pub step_time: f64,
    /// Eigenvalues of `A`.
    pub eigenvalues: &'a [(f64, f64)],
    /// The stride map's Jacobian.
    #[serde(rename = "A")]
    pub a: &'a [[f64; 4]; 4],
    /// `max_i |S(x*)_i - x*_i|`.
    pub residual: f64,
    /// What the state's entries are.
    pub state_order: [&'static str; 4],
}

/// The integration options of the published check: the stride to `rtol = 1e-12`,
/// `atol = 1e-14` (the gait agrees with Garcia et al.'s to 1e-10 at these).
pub fn gait_options() -> StrideOptions {
    StrideOptions::with_tolerances(1e-12, 1e-14)
}

/// Finds a period-one gait of `walker` by Newton on `S(x) - x` over all four components,
/// from `guess` or, if `None`, from [`SimplestWalker::default_guess`] (the stable
/// long-period gait).
///
/// Errors: a non-finite guess; a fall, grazing impact or non-convergence during Newton
/// (e.g. at slopes where no period-one gait exists, `gamma > ~0.019`).
pub fn find_gait(
    walker: &SimplestWalker,
    guess: Option<[f64; 4]>,
    opts: &StrideOptions,
) -> Result<SimplestGait, SimplestError> {
    // The slope is public: re-validate in case the struct was built or mutated directly.
    let walker = SimplestWalker::new(walker.slope)?;
    let guess = guess.unwrap_or_else(|| walker.default_guess());
    if !guess.iter().all(|v| v.is_finite()) {
        return Err(SimplestError::InvalidGuess { guess });
    }
    let fp = fixed_point(
        &walker,
        &guess,
        &[],
        &[true; 4],
        opts,
        &NewtonOptions::default(),
    )
    .map_err(|e| match e {
        FixedPointError::Fell(f) => SimplestError::Fell {
            cause: f.cause,
            t: f.t,
            x: f.x,
        },
        FixedPointError::Grazing => SimplestError::Grazing,
        FixedPointError::NotConverged {
            residual,
            iterations,
        } => SimplestError::NotConverged {
            residual,
            iterations,
        },
    })?;
    let lin = &fp.linearization;
    Ok(SimplestGait {
        x_star: fp.x,
        step_time: lin.impact.t,
        eigenvalues: eigenvalues(&lin.a),
        a: std::array::from_fn(|i| std::array::from_fn(|j| lin.a[(i, j)])),
        residual: fp.residual,
        iterations: fp.iterations,
    })
}
