//! Walking slowly and standing still (thesis §4.2.6) for the point walker.
//!
//! # The slowest gait
//! Along a family (fixed placement `u`) the cycles exist down to the energy that just carries
//! the hip over the stance foot: at mid-stance `phi_hip = 0` the hip is at its highest,
//! `m g l cos phi_splay`, and the kinetic energy left there, `1/2 m l^2 (hd^2 cos^2 s + sd^2)`,
//! goes to 0 at the slowest cycle. Near that limit the hip creeps over the top of an inverted
//! pendulum, so the step time grows like `log(1 / hd_mid) / sqrt(g / l)` and the speed goes to
//! 0; a rough bound on the post-impact rate is `1/2 l^2 hd^2 cos^2 u2 > g l (1 - cos u1 cos u2)`.
//! [`slowest_gait`] finds the limit by bisection on the existence of the cycle.
//!
//! # Standing still
//! With point feet the only rest state is the hip balanced over the stance foot, the
//! unstable top of an inverted spherical pendulum. Its stable manifold is
//! `{E = m g l, L_z = 0}` (energy of the top, no angular momentum about the vertical through
//! the foot, moving toward the top): [`capture_step`] chooses the sideways placement `u2` and
//! the push-off rate of one step so that the state after its impact lies on it, and the walker
//! then comes to rest over its new foot. It stays there only as long as the unstable mode
//! (rate `sqrt(g / l)`) takes to grow the integration error: a point foot has no torque to
//! hold the top, so "standing" lasts seconds, not forever.

use strider_hybrid::StrideOptions;

use crate::cycle::{find_cycle_from, CycleOptions, LimitCycle, SpeedSpec};
use crate::error::{check, SimpleError};
use crate::model::{midstance_of, Walker};
use crate::walker::{PushOff, SimpleWalker};

/// The slowest member of a family and what stops the next slower one.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SlowestGait {
    /// The slowest cycle found.
    pub cycle: LimitCycle,
    /// Its `phi_hip_dot` at mid-stance (rad/s): what is left of the energy to pass the top.
    pub midstance_hip_rate: f64,
    /// Kinetic energy at mid-stance (J).
    pub midstance_kinetic_energy: f64,
    /// The largest post-impact hip rate without a cycle found by the bisection (rad/s).
    pub no_cycle_below: f64,
    /// Why the cycle search fails there.
    pub why: String,
    /// The rough bound `sqrt(2 g (1 - cos u1 cos u2) / l) / cos u2` (rad/s).
    pub estimate: f64,
}

/// The slowest cycle of the family with placement `u`, by bisection on the post-impact hip
/// rate between `hd_start` (a rate with a cycle) and the point where no cycle exists, to
/// `tol` rad/s.
pub fn slowest_gait(
    w: &SimpleWalker,
    u: [f64; 2],
    hd_start: f64,
    tol: f64,
    opts: &CycleOptions,
) -> Result<SlowestGait, SimpleError> {
    check("bisection tolerance", tol, |v| v > 0.0, "a rate > 0 rad/s")?;
    let (l, g) = (w.leg_length, w.gravity);
    let estimate = (2.0 * g * (1.0 - u[0].cos() * u[1].cos()) / l).sqrt() / u[1].cos();
    let mut hi = find_cycle_from(w, u, SpeedSpec::HipRate(hd_start), None, opts)?;
    let mut lo = 0.0;
    let mut why = String::from("no post-impact hip rate below the bound was tried");
    while hi.x_star[1] - lo > tol {
        let mid = 0.5 * (hi.x_star[1] + lo);
        match find_cycle_from(w, u, SpeedSpec::HipRate(mid), Some(hi.x_star), opts) {
            Ok(c) => hi = c,
            Err(e) => {
                lo = mid;
                why = e.to_string();
            }
        }
    }
    let (_, xm) = midstance_of(w, &hi.x_star, &u, &opts.stride)
        .map_err(|f| SimpleError::NoCycle(crate::describe_fall(&f.cause)))?;
    let cs = xm[2].cos();
    let ke = 0.5 * w.mass * l * l * (xm[1] * xm[1] * cs * cs + xm[3] * xm[3]);
    Ok(SlowestGait {
        cycle: hi,
        midstance_hip_rate: xm[1],
        midstance_kinetic_energy: ke,
        no_cycle_below: lo,
        why,
        estimate,
    })
}

/// A step whose impact puts the walker on the way to rest over its new foot.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Capture {
    /// The placement `(u1, u2)` (rad).
    pub placement: [f64; 2],
    /// The push-off extension rate (m/s).
    pub pushoff_rate: f64,
    /// The state after the impact.
    pub x_plus: [f64; 4],
    /// `E(x+) - m g l` (J) and `L_z(x+)` (kg m^2/s): both 0 on the stable manifold.
    pub residual: [f64; 2],
}

/// Angular momentum (kg m^2/s) about the vertical through the stance foot.
pub fn vertical_angular_momentum(w: &SimpleWalker, x: &[f64; 4]) -> f64 {
    let p = w.hip_position(x);
    let v = w.hip_velocity(x);
    w.mass * (p[0] * v[1] - p[1] * v[0])
}

/// The capture step from the start-of-step state `x0` with hip placement `u1`: Newton on
/// `(u2, push-off rate)` (central-difference Jacobian of two strides each) for
/// `E(x+) = m g l` and `L_z(x+) = 0`, from `(u2_guess, rate_guess)`.
pub fn capture_step(
    w: &SimpleWalker,
    x0: &[f64; 4],
    u1: f64,
    guess: [f64; 2],
    opts: &StrideOptions,
) -> Result<Capture, SimpleError> {
    crate::check_state(x0)?;
    let top = w.mass * w.gravity * w.leg_length;
    let eval = |z: [f64; 2]| -> Option<([f64; 2], [f64; 4])> {
        if !(z[1] >= 0.0 && z[0].abs() < 1.2) {
            return None;
        }
        let m = SimpleWalker {
            push_off: PushOff::Rate(z[1]),
            ..*w
        };
        let imp = m.step(x0, &[u1, z[0]], opts).ok()?;
        let x = imp.x_plus;
        Some((
            [
                SimpleWalker::energy(w, &x) - top,
                vertical_angular_momentum(w, &x),
            ],
            x,
        ))
    };
    let mut z = guess;
    let Some((mut f, mut xp)) = eval(z) else {
        return Err(SimpleError::NoCycle(format!(
            "no capture step: the guess (u2, rate) = ({:.4}, {:.4}) falls",
            guess[0], guess[1]
        )));
    };
    for _ in 0..40 {
        if f[0].abs() < 1e-11 && f[1].abs() < 1e-11 {
            return Ok(Capture {
                placement: [u1, z[0]],
                pushoff_rate: z[1],
                x_plus: xp,
                residual: f,
            });
        }
        let h = 1e-7;
        let mut jac = [[0.0; 2]; 2];
        for j in 0..2 {
            // Central differences, one-sided at the push-off's bound 0.
            let (mut zp, mut zm) = (z, z);
            zp[j] += h;
            zm[j] -= h;
            let (fp, fm, span) = match (eval(zp), eval(zm)) {
                (Some((fp, _)), Some((fm, _))) => (fp, fm, 2.0 * h),
                (Some((fp, _)), None) => (fp, f, h),
                _ => break,
            };
            for i in 0..2 {
                jac[i][j] = (fp[i] - fm[i]) / span;
            }
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if det.abs() < 1e-14 {
            break;
        }
        let dz = [
            -(f[0] * jac[1][1] - f[1] * jac[0][1]) / det,
            -(jac[0][0] * f[1] - jac[1][0] * f[0]) / det,
        ];
        let mut lam = 1.0;
        let norm = |f: &[f64; 2]| f[0].abs().max(f[1].abs());
        let mut moved = false;
        for _ in 0..20 {
            let zn = [z[0] + lam * dz[0], z[1] + lam * dz[1]];
            // The push-off cannot pull: clip the rate at 0.
            let zn = [zn[0], zn[1].max(0.0)];
            if let Some((fn_, xn)) = eval(zn) {
                if norm(&fn_) < norm(&f) {
                    z = zn;
                    f = fn_;
                    xp = xn;
                    moved = true;
                    break;
                }
            }
            lam *= 0.5;
        }
        if !moved {
            break;
        }
    }
    Err(SimpleError::NoCycle(format!(
        "no capture step from this state: the best (u2, rate) = ({:.5}, {:.5}) leaves E - m g l = {:.3e} J, L_z = {:.3e}",
        z[0], z[1], f[0], f[1]
    )))
}
