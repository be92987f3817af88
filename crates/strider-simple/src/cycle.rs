//! Limit cycles `x* = S(x*, u*)` of the very simple walker and their families.
//!
//! With the balanced push-off the energy is invariant, so for fixed `u` the cycles form a
//! one-parameter family (one per energy level): the hip rate `phi_hip_dot*` (or the mean
//! speed) picks the member. Post-impact angles equal `u`, so `x* = (u1, hd*, u2, sd*)` and
//! the only unknown for a given `hd*` is `sd*`: it is bracketed by a scan of `S(x)_4 - x_4`
//! and polished by Newton on the stride map with the exact Jacobian (least squares over the
//! full residual, which also checks `S(x)_2 = hd*`). A speed target adds an outer Newton on
//! `hd*` along the family, with the exact tangent `d speed / d hd*`.
//!
//! Every other variant ([`crate::model::Walker`]) starts from the point walker's cycle with
//! the same placement and hip rate, lifted into its own state ([`Walker::lift`]), and follows
//! it by continuation in the homotopy parameter `t` from the point limit (`t = 0`) to itself
//! (`t = 1`), Newton with the exact Jacobian at every `t` (the step in `t` halves on failure).

use nalgebra::{SMatrix, SVector};
use strider_hybrid::{
    eigenvalues, fixed_point, stride, FixedPointError, Linearization, NewtonOptions, StrideOptions,
};

use crate::error::{check, SimpleError};
use crate::model::{midstance_of, Walker};
use crate::walker::{PushOff, SimpleWalker};
use crate::{check_input, describe_fall};

/// Which member of the family.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedSpec {
    /// The post-impact hip rate `phi_hip_dot*` (rad/s).
    HipRate(f64),
    /// The mean forward speed, step length over step time (m/s).
    Speed(f64),
}

/// Settings of the cycle search.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CycleOptions {
    /// Stride integration settings.
    pub stride: StrideOptions,
    /// Newton settings (tolerance on `max |S(x) - x|`).
    pub newton: NewtonOptions,
    /// Points of the `sd*` bracketing scan.
    pub scan_points: usize,
    /// Samples of the trajectory for the leg-force extremes.
    pub force_samples: usize,
}

impl Default for CycleOptions {
    fn default() -> Self {
        CycleOptions {
            // Tighter than a plain walk: the residual must reach 1e-12 and the energy
            // component of S(x) - x is only as good as the integration.
            stride: StrideOptions::with_tolerances(1e-13, 1e-15),
            newton: NewtonOptions {
                tol: 5e-12,
                max_iter: 40,
                floor: 1e-11,
            },
            scan_points: 81,
            force_samples: 400,
        }
    }
}

/// A limit cycle with the quantities a user asks of it. Angles in rad, SI units. `N` and `M`
/// are the model's state and input dimensions (4 and 2 for the point walker).
///
/// Serialised as the JSON of `strider simple cycle --json` (and the Python binding's
/// `LimitCycle.to_dict`): `A`, `B` as lists of rows, `eigenvalues` as `[re, im]` pairs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LimitCycle<const N: usize = 4, const M: usize = 2> {
    /// `x*`: the state just after impact; for the point walker
    /// `(u1, phi_hip_dot, u2, phi_splay_dot)`.
    #[serde(serialize_with = "ser_arr")]
    pub x_star: [f64; N],
    /// `u*`: the input (the foot placement first).
    #[serde(serialize_with = "ser_arr")]
    pub u_star: [f64; M],
    /// The state just before the impact that closes the cycle.
    #[serde(serialize_with = "ser_arr")]
    pub x_minus: [f64; N],
    /// Step duration (s).
    pub step_time: f64,
    /// Step length (m): `2 l cos u2 |sin u1|` for the point walker, the forward distance
    /// between successive contacts otherwise.
    pub step_length: f64,
    /// Step width (m): `2 l sin u2` for the point walker, the sideways distance between
    /// successive contacts otherwise.
    pub step_width: f64,
    /// Mean forward speed, step length / step time (m/s).
    pub speed: f64,
    /// Push-off extension rate `l_dot-` at impact (m/s).
    pub pushoff_rate: f64,
    /// Energy lost at heel strike per step, `1/2 m l_dot+^2` (J).
    pub energy_loss: f64,
    /// Mechanical energy on the cycle (J).
    pub energy: f64,
    /// Smallest leg force along the step (N), sampled densely.
    pub min_leg_force: f64,
    /// Largest leg force along the step (N), sampled densely.
    pub max_leg_force: f64,
    /// `phi_splay_dot` at mid-stance (rad/s): zero on a symmetric cycle.
    pub midstance_splay_rate: f64,
    /// `A = dS/dx` at the cycle (exact).
    #[serde(rename = "A", serialize_with = "ser_mat")]
    pub a: SMatrix<f64, N, N>,
    /// `B = dS/du` at the cycle (exact).
    #[serde(rename = "B", serialize_with = "ser_mat")]
    pub b: SMatrix<f64, N, M>,
    /// Eigenvalues of `A`, `(re, im)`, by decreasing modulus.
    #[serde(rename = "eigenvalues", serialize_with = "ser_pairs")]
    pub eig: [(f64, f64); N],
    /// The eigenvalue that decides the open-loop stability: the largest in modulus once the
    /// one nearest 1 (the family's neutral direction, or the energy mode that replaces it)
    /// is left out; for the point walker the one that is neither a structural zero nor 1.
    pub lambda: (f64, f64),
    /// `max |S(x*) - x*|`.
    pub residual: f64,
    /// Gradient of the step time with respect to `x0`.
    #[serde(skip)]
    pub dt_dx0: SVector<f64, N>,
}

fn ser_arr<S: serde::Serializer, const K: usize>(a: &[f64; K], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(K))?;
    for v in a {
        seq.serialize_element(v)?;
    }
    seq.end()
}

/// Serializes a matrix as a list of rows.
pub fn ser_mat<S: serde::Serializer, const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(R))?;
    for i in 0..R {
        let row: Vec<f64> = (0..C).map(|j| m[(i, j)]).collect();
        seq.serialize_element(&row)?;
    }
    seq.end()
}

/// Serializes complex numbers `(re, im)` as `[re, im]` pairs.
pub fn ser_pairs<S: serde::Serializer>(v: &[(f64, f64)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for &(re, im) in v {
        seq.serialize_element(&[re, im])?;
    }
    seq.end()
}

/// Rows of a matrix, for output.
pub fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect()
}

impl LimitCycle {
    /// Rows of a matrix, for output ([`rows`]).
    pub fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
        rows(m)
    }
}

fn no_cycle(msg: String) -> SimpleError {
    SimpleError::NoCycle(msg)
}

fn fp_error<const N: usize>(e: FixedPointError<N, crate::SimpleFall>) -> SimpleError {
    match e {
        FixedPointError::Fell(f) => no_cycle(format!(
            "a Newton iterate falls: {} (t = {:.6} s)",
            describe_fall(&f.cause),
            f.t
        )),
        FixedPointError::Grazing => no_cycle("the impact is tangential (grazing)".into()),
        FixedPointError::NotConverged {
            residual,
            iterations,
        } => no_cycle(format!(
            "Newton did not converge (residual {residual:.3e} after {iterations} iterations)"
        )),
    }
}

/// Finds the limit cycle for input `u` (the foot placement first) and the family member
/// `spec`, for any variant of the walker.
pub fn find_cycle<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u: [f64; M],
    spec: SpeedSpec,
    opts: &CycleOptions,
) -> Result<LimitCycle<N, M>, SimpleError> {
    find_cycle_from(w, u, spec, None, opts)
}

/// The foot placement part of an input.
pub(crate) fn placement<const M: usize>(u: &[f64; M]) -> [f64; 2] {
    [u[0], u[1]]
}

/// Checks an input: the placement as [`check_input`], every further component finite.
pub(crate) fn check_full_input<const M: usize>(u: &[f64; M]) -> Result<(), SimpleError> {
    check_input(&placement(u))?;
    for &v in &u[2..] {
        check("input command", v, |_| true, "a finite value")?;
    }
    Ok(())
}

/// [`find_cycle`] starting Newton from a known nearby cycle state (continuation).
pub fn find_cycle_from<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u: [f64; M],
    spec: SpeedSpec,
    guess: Option<[f64; N]>,
    opts: &CycleOptions,
) -> Result<LimitCycle<N, M>, SimpleError> {
    let w = w.clone().validated()?;
    check_full_input(&u)?;
    check(
        "u1 (swing phi_hip)",
        u[0],
        |v| v < 0.0,
        "u1 < 0 rad (swing foot in front) for a forward gait",
    )?;
    match spec {
        SpeedSpec::HipRate(hd) => {
            check(
                "hip rate",
                hd,
                |v| v > 0.0,
                "a finite phi_hip_dot > 0 rad/s",
            )?;
        }
        SpeedSpec::Speed(v) => {
            check("speed", v, |v| v > 0.0, "a finite speed > 0 m/s")?;
        }
    }
    if let Some(g) = guess {
        let hd = match spec {
            SpeedSpec::HipRate(hd) => hd,
            SpeedSpec::Speed(_) => g[1],
        };
        let mut x = g;
        x[0] = u[0];
        x[1] = hd;
        x[2] = u[1];
        if let Ok(c) = newton_cycle(&w, &x, &u, opts) {
            if matches!(spec, SpeedSpec::HipRate(_)) {
                return Ok(c);
            }
            return speed_along_family(&w, u, spec, c, opts);
        }
    }
    let pw = w.point_limit();
    let pu = placement(&u);
    let pc = match spec {
        SpeedSpec::HipRate(hd) => cycle_at_hip_rate(&pw, pu, hd, None, opts)?,
        SpeedSpec::Speed(v) => cycle_at_speed(&pw, pu, v, None, opts)?,
    };
    let c = continuation(&w, &pc, &u, opts)?;
    speed_along_family(&w, u, spec, c, opts)
}

/// Newton on the model's own stride map from `x` (the unknowns of [`Walker::cycle_unknowns`]).
fn newton_cycle<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    x: &[f64; N],
    u: &[f64; M],
    opts: &CycleOptions,
) -> Result<LimitCycle<N, M>, SimpleError> {
    let fp = strider_hybrid::fixed_point_by(
        |x| w.step(x, u, &opts.stride).map(|i| i.x_plus),
        |x| w.step_linearized(x, u, &opts.stride),
        x,
        &w.cycle_unknowns(),
        &opts.newton,
    )
    .map_err(fp_error)?;
    if fp.x[1] <= 0.0 {
        return Err(no_cycle(format!(
            "the fixed point found walks backward (phi_hip_dot* = {:.6})",
            fp.x[1]
        )));
    }
    summarize(w, *u, fp.x, fp.residual, &fp.linearization, opts)
}

/// From the point walker's cycle `pc` to the model's own: continuation in the homotopy
/// parameter, the step in `t` halving (down to 1/64) when Newton fails.
fn continuation<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    pc: &LimitCycle<4, 2>,
    u: &[f64; M],
    opts: &CycleOptions,
) -> Result<LimitCycle<N, M>, SimpleError> {
    let mut x = w.lift(&pc.x_minus, &pc.x_star, u);
    // The point walker is its own limit: its cycle needs no further Newton.
    if let Ok(imp) = w.step(&x, u, &opts.stride) {
        let r = x
            .iter()
            .zip(&imp.x_plus)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if r <= pc.residual.max(opts.newton.tol) {
            let lin = w
                .step_linearized(&x, u, &opts.stride)
                .map_err(|e| fp_error(e.into()))?;
            return summarize(w, *u, x, r, &lin, opts);
        }
    }
    // The direct attempt next: a mild variant often converges at once.
    if let Ok(c) = newton_cycle(w, &x, u, opts) {
        return Ok(c);
    }
    let (mut t, mut dt) = (0.0_f64, 0.25_f64);
    let mut last_err = None;
    // At t = 0 the lifted point cycle is a fixed point of the limit model.
    if let Ok(c) = newton_cycle(&w.homotopy(0.0), &x, u, opts) {
        x = c.x_star;
    }
    while t < 1.0 {
        let tn = (t + dt).min(1.0);
        match newton_cycle(&w.homotopy(tn), &x, u, opts) {
            Ok(c) => {
                x = c.x_star;
                t = tn;
                if t >= 1.0 {
                    return Ok(c);
                }
                dt = (2.0 * dt).min(0.5);
            }
            Err(e) => {
                last_err = Some(e);
                dt *= 0.5;
                if dt < 1.0 / 64.0 {
                    break;
                }
            }
        }
    }
    Err(no_cycle(format!(
        "continuation from the point walker's cycle stopped at t = {t:.4} of the way to the {} model: {}",
        w.model_name(),
        last_err.map_or_else(String::new, |e| e.to_string())
    )))
}

/// Moves along the family to the requested speed (secant on `phi_hip_dot*`), or returns `c`
/// for a hip-rate spec.
fn speed_along_family<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u: [f64; M],
    spec: SpeedSpec,
    c: LimitCycle<N, M>,
    opts: &CycleOptions,
) -> Result<LimitCycle<N, M>, SimpleError> {
    let SpeedSpec::Speed(v) = spec else {
        return Ok(c);
    };
    if !w.has_family() {
        return Err(SimpleError::InvalidParameter {
            name: "speed",
            value: v,
            range: "a hip rate instead: with a given push-off the cycle's speed is not free",
        });
    }
    let tol = 1e-12 * v.max(1.0);
    let mut cur = c;
    if (cur.speed - v).abs() <= tol {
        return Ok(cur);
    }
    let mut prev: Option<LimitCycle<N, M>> = None;
    for _ in 0..40 {
        let slope = match &prev {
            Some(p) if p.x_star[1] != cur.x_star[1] => {
                (cur.speed - p.speed) / (cur.x_star[1] - p.x_star[1])
            }
            // First step: the point walker's speed scales like l phi_hip_dot.
            _ => cur.speed / cur.x_star[1],
        };
        let hd = cur.x_star[1] - (cur.speed - v) / slope;
        let next = newton_cycle(w, &with_hip_rate(&cur.x_star, hd), &u, opts)?;
        prev = Some(cur);
        cur = next;
        if (cur.speed - v).abs() <= tol {
            return Ok(cur);
        }
    }
    Err(no_cycle(format!(
        "speed iteration did not converge ({:.6} m/s vs {v:.6} m/s)",
        cur.speed
    )))
}

fn with_hip_rate<const N: usize>(x: &[f64; N], hd: f64) -> [f64; N] {
    let mut y = *x;
    y[1] = hd;
    y
}

fn cycle_at_hip_rate(
    w: &SimpleWalker,
    u: [f64; 2],
    hd: f64,
    sd_guess: Option<f64>,
    opts: &CycleOptions,
) -> Result<LimitCycle, SimpleError> {
    // With a given push-off the energy is a real state: both rates are unknowns.
    let free = match w.push_off {
        PushOff::Balanced => [false, false, false, true],
        _ => [false, true, false, true],
    };
    if let Some(sd) = sd_guess {
        let x = [u[0], hd, u[1], sd];
        if let Ok(fp) = fixed_point(w, &x, &u, &free, &opts.stride, &opts.newton) {
            if fp.x[1] > 0.0 {
                return summarize(w, u, fp.x, fp.residual, &fp.linearization, opts);
            }
        }
    }
    let sd0 = bracket_splay_rate(w, u, hd, opts)?;
    let x = [u[0], hd, u[1], sd0];
    let fp = fixed_point(w, &x, &u, &free, &opts.stride, &opts.newton).map_err(fp_error)?;
    if fp.x[1] <= 0.0 {
        return Err(no_cycle(format!(
            "the fixed point found walks backward (phi_hip_dot* = {:.6})",
            fp.x[1]
        )));
    }
    summarize(w, u, fp.x, fp.residual, &fp.linearization, opts)
}

/// Scans `F(sd) = S(u1, hd, u2, sd)_4 - sd` for a sign change and narrows it by bisection.
fn bracket_splay_rate(
    w: &SimpleWalker,
    u: [f64; 2],
    hd: f64,
    opts: &CycleOptions,
) -> Result<f64, SimpleError> {
    let f = |sd: f64| -> Result<f64, String> {
        let x = [u[0], hd, u[1], sd];
        match stride(w, &x, &u, &opts.stride) {
            Ok(imp) if imp.x_plus[1] > 0.0 => Ok(imp.x_plus[3] - sd),
            Ok(_) => Err("the next step starts walking backward".into()),
            Err(fall) => Err(describe_fall(&fall.cause)),
        }
    };
    let half = 1.5 * hd + 0.5;
    let n = opts.scan_points.max(3);
    let mut prev: Option<(f64, f64)> = None;
    let mut brackets = Vec::new();
    let mut reasons: Vec<String> = Vec::new();
    for i in 0..n {
        let sd = -half + 2.0 * half * i as f64 / (n - 1) as f64;
        match f(sd) {
            Ok(v) => {
                if let Some((sp, vp)) = prev {
                    if vp * v <= 0.0 {
                        brackets.push((sp, sd, vp, v));
                    }
                }
                prev = Some((sd, v));
            }
            Err(r) => {
                reasons.push(r);
                prev = None;
            }
        }
    }
    let Some(&(mut a, mut b, mut fa, _)) = brackets
        .iter()
        .min_by(|p, q| (p.0 + p.1).abs().total_cmp(&(q.0 + q.1).abs()))
    else {
        if reasons.len() == n {
            reasons.sort();
            reasons.dedup();
            return Err(no_cycle(format!(
                "every stride from (u1, hd, u2) = ({:.4}, {:.4}, {:.4}) with phi_splay_dot in [{:.3}, {:.3}] falls: {}",
                u[0], hd, u[1], -half, half, reasons.join("; ")
            )));
        }
        reasons.sort();
        reasons.dedup();
        let why = if reasons.is_empty() {
            String::new()
        } else {
            format!(
                "; elsewhere in that range the stride falls: {}",
                reasons.join("; ")
            )
        };
        return Err(no_cycle(format!(
            "S(x) - x has no zero for phi_splay_dot in [{:.3}, {:.3}] at phi_hip_dot = {hd:.4}{why}",
            -half, half
        )));
    };
    for _ in 0..30 {
        let m = 0.5 * (a + b);
        let Ok(fm) = f(m) else { break };
        if fa * fm <= 0.0 {
            b = m;
        } else {
            a = m;
            fa = fm;
        }
    }
    Ok(0.5 * (a + b))
}

fn cycle_at_speed(
    w: &SimpleWalker,
    u: [f64; 2],
    v_target: f64,
    guess: Option<[f64; 4]>,
    opts: &CycleOptions,
) -> Result<LimitCycle, SimpleError> {
    if !matches!(w.push_off, PushOff::Balanced) {
        return Err(SimpleError::InvalidParameter {
            name: "speed",
            value: v_target,
            range: "a hip rate instead: with a given push-off the cycle's speed is not free",
        });
    }
    let (mut hd, mut cyc) = match guess {
        Some(g) => (g[1], cycle_at_hip_rate(w, u, g[1], Some(g[3]), opts)?),
        None => initial_member(w, u, v_target, opts)?,
    };
    let mut sd_guess;
    for _ in 0..40 {
        let err = cyc.speed - v_target;
        if err.abs() <= 1e-12 * v_target.max(1.0) {
            return Ok(cyc);
        }
        // Along the family: d sd*/d hd* from the fixed-point condition on the 4th component.
        let a = &cyc.a;
        let dsd_dhd = -a[(3, 1)] / (a[(3, 3)] - 1.0);
        let dt_dhd = cyc.dt_dx0[1] + cyc.dt_dx0[3] * dsd_dhd;
        let dv_dhd = -cyc.step_length / (cyc.step_time * cyc.step_time) * dt_dhd;
        let mut step = -err / dv_dhd;
        let mut next = None;
        for _ in 0..10 {
            let hn = hd + step;
            if hn > 0.0 {
                let sd_pred = cyc.x_star[3] + dsd_dhd * step;
                if let Ok(c) = cycle_at_hip_rate(w, u, hn, Some(sd_pred), opts) {
                    if (c.speed - v_target).abs() < err.abs() {
                        next = Some((hn, c));
                        break;
                    }
                }
            }
            step *= 0.5;
        }
        let Some((hn, c)) = next else {
            return Err(no_cycle(format!(
                "no cycle of the family reaches {v_target:.4} m/s (closest {:.6} m/s at phi_hip_dot* = {hd:.6})",
                cyc.speed
            )));
        };
        hd = hn;
        sd_guess = Some(c.x_star[3]);
        cyc = c;
    }
    let _ = sd_guess;
    Err(no_cycle(format!(
        "speed Newton did not converge ({:.6} m/s vs {v_target:.6} m/s)",
        cyc.speed
    )))
}

/// A first member of the family for a speed target: the hip rate `v / l` if its cycle
/// exists, otherwise the existing member of a scan in `phi_hip_dot*` closest in speed.
fn initial_member(
    w: &SimpleWalker,
    u: [f64; 2],
    v_target: f64,
    opts: &CycleOptions,
) -> Result<(f64, LimitCycle), SimpleError> {
    let hd0 = v_target / w.leg_length;
    if let Ok(c) = cycle_at_hip_rate(w, u, hd0, None, opts) {
        return Ok((hd0, c));
    }
    // Passing mid-stance needs 1/2 l^2 hd^2 cos^2 u2 > g l (1 - cos u1 cos u2); the leg
    // force at mid-stance bounds it above by about sqrt(g / l).
    let (l, g) = (w.leg_length, w.gravity);
    let hd_min = (2.0 * g * (1.0 - u[0].cos() * u[1].cos()) / l).sqrt() / u[1].cos();
    let hd_max = 1.5 * (g / l).sqrt() / u[1].cos();
    let mut best: Option<(f64, LimitCycle)> = None;
    let mut last_err = None;
    for i in 0..24 {
        let hd = hd_min * (hd_max / hd_min).powf((i as f64 + 0.5) / 24.0);
        match cycle_at_hip_rate(w, u, hd, None, opts) {
            Ok(c) => {
                if best
                    .as_ref()
                    .is_none_or(|(_, b)| (c.speed - v_target).abs() < (b.speed - v_target).abs())
                {
                    best = Some((hd, c));
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    best.ok_or_else(|| {
        last_err.unwrap_or_else(|| no_cycle("no member of the family exists".into()))
    })
}

fn summarize<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u: [f64; M],
    x: [f64; N],
    residual: f64,
    lin: &Linearization<N, M>,
    opts: &CycleOptions,
) -> Result<LimitCycle<N, M>, SimpleError> {
    let t = lin.impact.t;
    let x_minus = lin.impact.x_minus;
    let ie = w.impact_energy(&x_minus, &u);
    let (mut nmin, mut nmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let dt = t / opts.force_samples.max(2) as f64;
    let mut obs = |_t: f64, s: &[f64; N]| {
        let n = w.leg_force(s, &u);
        nmin = nmin.min(n);
        nmax = nmax.max(n);
    };
    w.step_observed(&x, &u, &opts.stride, dt, &mut obs)
        .map_err(|f| no_cycle(describe_fall(&f.cause)))?;
    let mid = midstance_of(w, &x, &u, &opts.stride)
        .map(|m| m.1[3])
        .unwrap_or(f64::NAN);
    let ev = eigenvalues(&lin.a);
    let eig: [(f64, f64); N] = std::array::from_fn(|i| ev[i]);
    let (step_length, step_width) = w.step_geometry(&x_minus, &u);
    Ok(LimitCycle {
        x_star: x,
        u_star: u,
        x_minus,
        step_time: t,
        step_length,
        step_width,
        speed: step_length / t,
        pushoff_rate: ie.pushoff_rate,
        energy_loss: ie.energy_lost,
        energy: w.energy(&x, &u),
        min_leg_force: nmin,
        max_leg_force: nmax,
        midstance_splay_rate: mid,
        a: lin.a,
        b: lin.b,
        eig,
        lambda: nontrivial_eigenvalue(&eig),
        residual,
        dt_dx0: lin.dt_dx0,
    })
}

/// The eigenvalue that decides open-loop stability: the largest in modulus after the one
/// nearest 1 is left out (for the point walker's `{0, 0, 1, lambda}`: `lambda`).
pub fn nontrivial_eigenvalue<const N: usize>(eig: &[(f64, f64); N]) -> (f64, f64) {
    let mut v: Vec<(f64, f64)> = eig.to_vec();
    if let Some(i) = (0..v.len()).min_by(|&i, &j| {
        let di = (v[i].0 - 1.0).hypot(v[i].1);
        let dj = (v[j].0 - 1.0).hypot(v[j].1);
        di.total_cmp(&dj)
    }) {
        v.remove(i);
    }
    v.into_iter()
        .max_by(|p, q| p.0.hypot(p.1).total_cmp(&q.0.hypot(q.1)))
        .unwrap_or((f64::NAN, 0.0))
}

/// Continuation along a family: one cycle per `spec`, each Newton started from the last one
/// found. Entries that fail carry their error; the next one restarts from the point walker.
pub fn family<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    u: [f64; M],
    specs: &[SpeedSpec],
    opts: &CycleOptions,
) -> Vec<Result<LimitCycle<N, M>, SimpleError>> {
    let mut guess = None;
    specs
        .iter()
        .map(|&spec| {
            let r = find_cycle_from(w, u, spec, guess, opts);
            guess = r.as_ref().ok().map(|c| c.x_star);
            r
        })
        .collect()
}
