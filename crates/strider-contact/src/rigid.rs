//! The rigid floor (van Oort 2005 §2.3.1) and the hybrid floor the thesis proposed
//! (§2.3.3): contact laws in **contact space**, the acceleration-level constraint solve and
//! the impact law.
//!
//! # Contact space
//! Each foot in contact contributes four rows, in this order: the normal `n` (world +z, the
//! floor's normal), the two tangential directions `tx, ty` (world x, y) and the spin `s`
//! about the normal. Their velocities `u = J v` are the material velocity of the foot at its
//! support point (z, x, y) and the foot's world angular velocity about z. A contact force
//! `λ = (λ_n, λ_tx, λ_ty, λ_s)` (N, N, N, N m) acts on the foot at the support point; its
//! generalized force is `Jᵀ λ`. With `W = J M⁻¹ Jᵀ` (the contact-space inverse inertia) a
//! force changes the contact accelerations by `W λ`, an impulse the velocities by `W Λ`.
//!
//! # Friction in contact space
//! Rigid floor, translation: Coulomb on the slip `w = (u_tx, u_ty)` with the tangential
//! force `g = (λ_tx, λ_ty)`: a sticking foot needs `|g| <= mu_st λ_n`, a sliding one has
//! `g = -mu_c λ_n ŵ`. Rigid floor, spin: the compliant floor's torsion law per unit normal
//! force, `λ_s = λ_n φ_s(u_s)` (a point contact has no torsional stiction of its own; the
//! thesis' floor has torsional friction, and keeping the spin rows out of the constraint
//! set means two feet never make redundant rows — no joint yaws, so both feet's spins
//! follow the torso's yaw). The hybrid floor takes the compliant laws for both:
//! `(λ_tx, λ_ty) = λ_n φ_t(u_t)`, `λ_s = λ_n φ_s(u_s)`.

use nalgebra::{DMatrix, DVector, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use crate::FloorParams;

/// Which floor model acts on the feet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FloorModel {
    /// Hunt–Crossley spring-damper with Stribeck/tanh friction (§2.3.2): the default.
    #[default]
    Compliant,
    /// Unilateral constraint with an inelastic frictional impact and Coulomb stick/slip
    /// (§2.3.1).
    Rigid,
    /// Normal force from the rigid constraint, friction from the compliant law (§2.3.3).
    Hybrid,
}

impl FloorModel {
    /// Every model, in the order of the docs.
    pub const ALL: [FloorModel; 3] = [FloorModel::Compliant, FloorModel::Rigid, FloorModel::Hybrid];

    /// The model's name on the command line and in the TOML.
    pub fn name(self) -> &'static str {
        match self {
            FloorModel::Compliant => "compliant",
            FloorModel::Rigid => "rigid",
            FloorModel::Hybrid => "hybrid",
        }
    }

    /// Whether the normal force comes from a constraint (rigid and hybrid).
    pub fn is_constrained(self) -> bool {
        !matches!(self, FloorModel::Compliant)
    }
}

impl std::str::FromStr for FloorModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        FloorModel::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("floor model {s:?}; accepted: compliant, rigid, hybrid"))
    }
}

/// The contact state of one foot on a rigid or hybrid floor. Changes only at located
/// events (or impacts), like the compliant floor's switch.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ContactMode {
    /// Not touching: no constraint.
    #[default]
    Flight,
    /// Rigid floor, rolling without slip: normal and tangential rows constrained.
    Stick,
    /// Rigid floor, sliding with Coulomb friction against the slip; `direction` is the unit
    /// slip direction `ŵ` at the start of the slide (used while `|w|` is too small to give
    /// a direction, and by the slide-end event `w · direction = 0`).
    Slide {
        /// Unit slip direction (x, y, 0).
        direction: [f64; 3],
    },
    /// Hybrid floor: normal row constrained, friction from the compliant law.
    Friction,
}

impl ContactMode {
    /// Whether the foot is on the floor (any mode but flight).
    pub fn in_contact(self) -> bool {
        !matches!(self, ContactMode::Flight)
    }
}

/// How one foot's four contact-space rows enter a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// Normal and tangential rows constrained, their forces unknown; the spin force is
    /// `torsion` per unit normal force. Rigid stick.
    Stick {
        /// Torsion per unit normal force (m), from the torsion law at the current spin.
        torsion: f64,
    },
    /// The normal row constrained; the force is `λ_n · ratio` (`ratio[0] = 1`). Rigid slide
    /// and the hybrid floor.
    Ratio(Vector4<f64>),
    /// Impact driver: the normal force rate is fixed at 1 (with `torsion` on the spin row),
    /// the tangential rows are constrained. The landing foot sticking during an impact.
    DrivenStick {
        /// Torsion per unit normal force (m).
        torsion: f64,
    },
    /// Impact driver: the force rate is exactly `ratio` (`ratio[0] = 1`), nothing
    /// constrained. The landing foot sliding during an impact.
    DrivenRatio(Vector4<f64>),
}

/// Solves the contact-space problem `C (W λ + b) = target` for the constrained rows `C`
/// of `laws` (one law per foot, four rows each), with `λ` restricted by the laws. Returns
/// `λ` (all rows), or `None` if the result is not finite. Redundant rows (a rank-deficient
/// reduced matrix) get the minimum-norm least-squares force.
///
/// Used at the acceleration level (`b` the free contact accelerations, `target` the
/// stabilisation) and for the rates of an impact (`b = 0`, `target = 0`, one driven foot).
pub fn solve(
    w: &DMatrix<f64>,
    b: &DVector<f64>,
    target: &DVector<f64>,
    laws: &[Law],
) -> Option<DVector<f64>> {
    let nc = 4 * laws.len();
    debug_assert!(w.nrows() == nc && b.len() == nc && target.len() == nc);
    // λ = E x + λ_fixed; constrained rows listed in `rows`.
    let mut cols: Vec<DVector<f64>> = Vec::new();
    let mut rows: Vec<usize> = Vec::new();
    let mut fixed = DVector::zeros(nc);
    for (k, law) in laws.iter().enumerate() {
        let o = 4 * k;
        let unit = |i: usize| {
            let mut e = DVector::zeros(nc);
            e[i] = 1.0;
            e
        };
        match *law {
            Law::Stick { torsion } => {
                let mut e = unit(o);
                e[o + 3] = torsion;
                cols.push(e);
                rows.push(o);
                for i in 1..3 {
                    cols.push(unit(o + i));
                    rows.push(o + i);
                }
            }
            Law::Ratio(r) => {
                let mut e = DVector::zeros(nc);
                e.rows_mut(o, 4).copy_from(&r);
                cols.push(e);
                rows.push(o);
            }
            Law::DrivenStick { torsion } => {
                fixed[o] = 1.0;
                fixed[o + 3] = torsion;
                for i in 1..3 {
                    cols.push(unit(o + i));
                    rows.push(o + i);
                }
            }
            Law::DrivenRatio(r) => fixed.rows_mut(o, 4).copy_from(&r),
        }
    }
    let m = cols.len();
    let base = w * &fixed + b;
    if m == 0 {
        return Some(fixed);
    }
    let mut a = DMatrix::zeros(m, m);
    let mut rhs = DVector::zeros(m);
    let wcols: Vec<DVector<f64>> = cols.iter().map(|e| w * e).collect();
    for (i, &r) in rows.iter().enumerate() {
        rhs[i] = target[r] - base[r];
        for (j, wc) in wcols.iter().enumerate() {
            a[(i, j)] = wc[r];
        }
    }
    // Redundant rows (two feet on a kinematic singularity, say straight legs) get the
    // minimum-norm least-squares force.
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    let x = svd.solve(&rhs, 1e-10 * smax).ok()?;
    let mut lambda = fixed;
    for (j, e) in cols.iter().enumerate() {
        lambda.axpy(x[j], e, 1.0);
    }
    lambda.iter().all(|v| v.is_finite()).then_some(lambda)
}

/// The slip `w = (u_tx, u_ty, 0)` of one foot's contact velocity rows.
pub fn generalized_slip(u: &[f64]) -> Vector3<f64> {
    Vector3::new(u[1], u[2], 0.0)
}

/// Torsion per unit normal force (m) at contact velocity rows `u`: the compliant torsion
/// law at `λ_n = 1` (both constrained floors use it).
pub fn torsion_ratio(params: &FloorParams, u: &[f64]) -> f64 {
    params.torsion_torque(1.0, u[3])
}

/// The force per unit normal force of a sliding rigid contact at rows `u`:
/// `(1, -mu_c ŵ, torsion)`, `direction` the unit slip direction.
pub fn slide_ratio(params: &FloorParams, direction: &Vector3<f64>, u: &[f64]) -> Vector4<f64> {
    let g = -params.mu_c * direction;
    Vector4::new(1.0, g.x, g.y, torsion_ratio(params, u))
}

/// The hybrid floor's force per unit normal force at contact velocity rows `u`: the
/// compliant friction and torsion laws at `λ_n = 1`.
pub fn hybrid_ratio(params: &FloorParams, u: &[f64]) -> Vector4<f64> {
    let f = params.friction_force(1.0, &nalgebra::Vector2::new(u[1], u[2]));
    Vector4::new(1.0, f.x, f.y, torsion_ratio(params, u))
}

/// The slide direction to use at contact velocity rows `u`: the current slip direction,
/// or `fallback` while the slip is below `eps` (m/s).
pub fn slip_direction(u: &[f64], fallback: &Vector3<f64>, eps: f64) -> Vector3<f64> {
    let w = generalized_slip(u);
    let n = w.norm();
    if n > eps {
        w / n
    } else {
        *fallback
    }
}

/// Margin of a sticking contact force inside the static cone: `mu_st λ_n - |g|` (N),
/// negative outside (`g` the tangential force).
pub fn cone_margin(params: &FloorParams, lambda: &[f64]) -> f64 {
    params.mu_st * lambda[0] - lambda[1].hypot(lambda[2])
}

/// Errors of the impact solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImpactError {
    /// The contact-space system was singular (a redundant or degenerate contact set).
    #[error("impact: singular contact-space system after {0} increments")]
    Singular(usize),
    /// The impact did not end within the increment budget.
    #[error("impact: normal velocity still {0:.3e} m/s after {1} increments")]
    NoEnd(f64, usize),
}

/// The result of one impact.
#[derive(Clone, Debug, PartialEq)]
pub struct Impact {
    /// The contact impulse `Λ` (all rows; N s, N m s).
    pub impulse: DVector<f64>,
    /// Contact velocities after the impact.
    pub velocity: DVector<f64>,
    /// Increments of the normal impulse taken.
    pub increments: usize,
    /// Whether the landing foot ended the impact sticking (rigid).
    pub stuck: bool,
}

/// How the other feet in contact take part in an impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Partner {
    /// Rigid stick: every row held (bilateral during the impact).
    Stick,
    /// Rigid slide in a fixed direction, or the hybrid law (`hybrid = true`).
    Slide {
        /// Slip direction if rigid.
        direction: [f64; 3],
        /// The hybrid (compliant) friction law instead.
        hybrid: bool,
    },
}

/// A totally inelastic frictional impact of foot `landing` by **Routh's incremental
/// method** (Keller's formulation; Poisson's law with restitution 0): the normal impulse
/// `p` of the landing foot is the time-like variable, the contact velocities follow
/// `du/dp = W λ'(u)` with the friction rate given by the floor's law at the *current*
/// slip (rigid: Coulomb `-mu_c ŵ` while sliding, stick once the slip reaches zero if the
/// rate stays inside the `mu_st` cone; hybrid: the compliant law per unit normal force),
/// and the impact ends when the landing foot's normal velocity reaches zero (end of
/// compression; no restitution). The other feet in contact hold their normal rows
/// (and all rows when sticking). Energy cannot increase: friction opposes the slip at
/// every increment and the normal impulse acts only while the foot approaches.
///
/// `w` is the contact-space inverse inertia of the feet in contact (landing foot
/// included, four rows each), `u0` their contact velocities before the impact,
/// `partners[k]` the law of foot `k` (ignored for `landing`), `rigid` chooses the landing
/// foot's law.
pub fn impact(
    w: &DMatrix<f64>,
    u0: &DVector<f64>,
    landing: usize,
    partners: &[Partner],
    params: &FloorParams,
    rigid: bool,
) -> Result<Impact, ImpactError> {
    let nc = u0.len();
    let o = 4 * landing;
    let zero = DVector::zeros(nc);
    let mut u = u0.clone();
    let mut impulse = DVector::zeros(nc);
    let mut stuck = false;
    let mut direction = {
        let w0 = generalized_slip(&u0.as_slice()[o..o + 4]);
        if w0.norm() > 0.0 {
            w0.normalize()
        } else {
            Vector3::x()
        }
    };
    // Increment size: a frictionless estimate of the normal impulse, resolved in 400
    // increments, and below the stability limit of the hybrid law's slope.
    let wnn = w[(o, o)].max(f64::MIN_POSITIVE);
    let p_est = (-u0[o]).max(0.0) / wnn;
    if p_est == 0.0 {
        return Ok(Impact {
            impulse,
            velocity: u,
            increments: 0,
            stuck: false,
        });
    }
    // The torsion law (and the hybrid floor's friction law) is a steep damper near zero
    // slip: the explicit increments stay below its stability limit.
    let steep = params.mu_st / params.v_sl + params.mu_v;
    let mut dp = p_est / 400.0;
    let slope_s = steep * params.r_t * params.r_t * w[(o + 3, o + 3)];
    let slope_t = if rigid {
        0.0
    } else {
        steep * w[(o + 1, o + 1)].max(w[(o + 2, o + 2)])
    };
    dp = dp.min(1.0 / slope_s.max(slope_t).max(1e-300));
    let max_increments = 2_000_000usize;
    let laws_at = |u: &DVector<f64>, stuck: bool, direction: &Vector3<f64>| -> Vec<Law> {
        partners
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let uk = &u.as_slice()[4 * k..4 * k + 4];
                if k == landing {
                    if !rigid {
                        Law::DrivenRatio(hybrid_ratio(params, uk))
                    } else if stuck {
                        Law::DrivenStick {
                            torsion: torsion_ratio(params, uk),
                        }
                    } else {
                        let d = slip_direction(uk, direction, 1e-12);
                        Law::DrivenRatio(slide_ratio(params, &d, uk))
                    }
                } else {
                    match *p {
                        Partner::Stick => Law::Stick {
                            torsion: torsion_ratio(params, uk),
                        },
                        Partner::Slide { hybrid: true, .. } => Law::Ratio(hybrid_ratio(params, uk)),
                        Partner::Slide { direction, .. } => {
                            let d = slip_direction(uk, &Vector3::from(direction), 1e-12);
                            Law::Ratio(slide_ratio(params, &d, uk))
                        }
                    }
                }
            })
            .collect()
    };
    let rate = |u: &DVector<f64>, stuck: bool, direction: &Vector3<f64>| {
        solve(w, &zero, &zero, &laws_at(u, stuck, direction))
    };
    // The landing foot's slip reached zero: stick if the sticking rates stay inside the
    // static cone, else slide on in the direction the sticking force would overcome.
    let stick_or_turn = |u: &mut DVector<f64>,
                         impulse: &mut DVector<f64>,
                         stuck: &mut bool,
                         direction: &mut Vector3<f64>,
                         n: usize|
     -> Result<(), ImpactError> {
        let k =
            solve(w, &zero, &zero, &laws_at(u, true, direction)).ok_or(ImpactError::Singular(n))?;
        if cone_margin(params, &k.as_slice()[o..o + 4]) >= 0.0 {
            *stuck = true;
            // The cut is linear in the increment: remove the residual slip with a
            // tangential impulse at unchanged normal velocities (the constrained rates then
            // keep it at zero).
            let mut target = u.clone();
            target.rows_mut(o + 1, 2).fill(0.0);
            let mut laws = laws_at(u, true, direction);
            laws[landing] = Law::Stick {
                torsion: torsion_ratio(params, &u.as_slice()[o..o + 4]),
            };
            let fix = solve(w, u, &target, &laws).ok_or(ImpactError::Singular(n))?;
            *impulse += &fix;
            *u += w * &fix;
        } else {
            let g = Vector3::new(k[o + 1], k[o + 2], 0.0);
            *direction = -g.normalize();
        }
        Ok(())
    };
    for n in 1..=max_increments {
        // RK4 in p on (u, Λ), the laws re-evaluated at each stage.
        let k1 = rate(&u, stuck, &direction).ok_or(ImpactError::Singular(n))?;
        // Coulomb's law is discontinuous at zero slip: where the Euler predictor already
        // stops the slip inside the increment, the stages would straddle it. Take the
        // increment's fraction up to the stop with the (constant while sliding) rate.
        if rigid && !stuck {
            let du1 = w * &k1 * dp;
            let uo = &u.as_slice()[o..o + 4];
            let now = slip_direction(uo, &direction, 1e-12);
            let a = generalized_slip(uo).dot(&now);
            let b = generalized_slip(&(&u + &du1).as_slice()[o..o + 4]).dot(&now);
            let un_end = u[o] + du1[o];
            if a > 0.0 && b <= 0.0 && (un_end < 0.0 || a / (a - b) < -u[o] / du1[o]) {
                let f = a / (a - b);
                impulse.axpy(f * dp, &k1, 1.0);
                u.axpy(f, &du1, 1.0);
                stick_or_turn(&mut u, &mut impulse, &mut stuck, &mut direction, n)?;
                continue;
            }
        }
        let u2 = &u + w * &k1 * (0.5 * dp);
        let k2 = rate(&u2, stuck, &direction).ok_or(ImpactError::Singular(n))?;
        let u3 = &u + w * &k2 * (0.5 * dp);
        let k3 = rate(&u3, stuck, &direction).ok_or(ImpactError::Singular(n))?;
        let u4 = &u + w * &k3 * dp;
        let k4 = rate(&u4, stuck, &direction).ok_or(ImpactError::Singular(n))?;
        let dl = (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dp / 6.0);
        let du = w * &dl;
        let un_next = u[o] + du[o];
        // The end of compression inside this increment: take the fraction that brings the
        // normal velocity to zero (the rates are smooth over one increment).
        let frac = if un_next >= 0.0 && du[o] > 0.0 {
            (-u[o] / du[o]).clamp(0.0, 1.0)
        } else {
            1.0
        };
        // A rigid slide ends where the slip reverses: cut the increment there and stick.
        let mut cut = frac;
        let mut sticks_now = false;
        if rigid && !stuck {
            let wa = generalized_slip(&u.as_slice()[o..o + 4]);
            let wb = generalized_slip(&(&u + &du).as_slice()[o..o + 4]);
            let now = slip_direction(&u.as_slice()[o..o + 4], &direction, 1e-12);
            let a = wa.dot(&now);
            let b = wb.dot(&now);
            if a > 0.0 && b <= 0.0 {
                let f = a / (a - b);
                if f < cut {
                    cut = f;
                    sticks_now = true;
                }
            }
        }
        impulse.axpy(cut, &dl, 1.0);
        u.axpy(cut, &du, 1.0);
        if sticks_now {
            stick_or_turn(&mut u, &mut impulse, &mut stuck, &mut direction, n)?;
            continue;
        }
        if frac < 1.0 || u[o] >= 0.0 {
            u[o] = 0.0;
            return Ok(Impact {
                impulse,
                velocity: u,
                increments: n,
                stuck,
            });
        }
    }
    Err(ImpactError::NoEnd(u[o], max_increments))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// A free rigid body (mass m, body inertia I, unit orientation) with a contact point at
    /// offset r from its centre: J rows (n=z, x, y, spin=ω_z) for v = [v_c; ω].
    fn body(m: f64, inertia: Matrix3<f64>, r: Vector3<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut minv = DMatrix::zeros(6, 6);
        for i in 0..3 {
            minv[(i, i)] = 1.0 / m;
        }
        let ii = inertia.try_inverse().unwrap();
        minv.view_mut((3, 3), (3, 3)).copy_from(&ii);
        // u_lin = v_c + ω × r = v_c - [r]× ω.
        let rx = r.cross_matrix();
        let mut j = DMatrix::zeros(4, 6);
        for (row, axis) in [(0, 2), (1, 0), (2, 1)] {
            j[(row, axis)] = 1.0;
            for c in 0..3 {
                j[(row, 3 + c)] = -rx[(axis, c)];
            }
        }
        j[(3, 5)] = 1.0;
        (minv, j)
    }

    fn energy(minv: &DMatrix<f64>, v: &DVector<f64>) -> f64 {
        let m = minv.clone().try_inverse().unwrap();
        0.5 * v.dot(&(&m * v))
    }

    #[test]
    fn inelastic_impact_conserves_momentum_about_the_contact_and_never_gains_energy() {
        let params = FloorParams::default();
        let inertia = Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.015));
        // Off the centre's vertical (the normal impulse drives slip: W_tn != 0) and under it.
        for r in [
            Vector3::new(0.05, -0.02, -0.2),
            Vector3::new(0.0, 0.0, -0.2),
        ] {
            let (minv, j) = body(2.0, inertia, r);
            let w = &j * &minv * j.transpose();
            // Slip (x) at the contact of 3 m/s (slides through) and 2 mm/s.
            for (rigid, slip) in [(true, 3.0), (true, 0.002), (false, 3.0), (false, 0.002)] {
                let omega = Vector3::new(0.5, -1.0, 0.0);
                let vc = -omega.cross(&r) + Vector3::new(slip, 0.0, -0.8);
                let v0 = DVector::from_column_slice(&[vc.x, vc.y, vc.z, 0.5, -1.0, 0.0]);
                let u0 = &j * &v0;
                let imp = impact(&w, &u0, 0, &[Partner::Stick], &params, rigid).unwrap();
                let v1 = &v0 + &minv * j.transpose() * &imp.impulse;
                let u1 = &j * &v1;
                // The contact-space update agrees with the body's velocities.
                assert!(
                    (&u1 - &imp.velocity).norm() < 1e-12,
                    "{}",
                    u1 - &imp.velocity
                );
                // Inelastic: the normal velocity ends at zero, the normal impulse pushes.
                assert!(u1[0].abs() < 1e-9 && imp.impulse[0] > 0.0);
                // Linear momentum changes by the impulse exactly.
                let dp = (&v1 - &v0).rows(0, 3) * 2.0;
                let force = Vector3::new(imp.impulse[1], imp.impulse[2], imp.impulse[0]);
                assert!((dp - force).norm() < 1e-12);
                // Angular momentum about the contact point changes by the torsion impulse.
                let l = |v: &DVector<f64>| {
                    let vc = Vector3::new(v[0], v[1], v[2]);
                    let om = Vector3::new(v[3], v[4], v[5]);
                    inertia * om + (-r).cross(&(2.0 * vc))
                };
                let dl = l(&v1) - l(&v0);
                assert!((dl - Vector3::new(0.0, 0.0, imp.impulse[3])).norm() < 1e-10);
                // Coulomb: the tangential impulse inside the static cone.
                let margin = cone_margin(&params, imp.impulse.as_slice());
                assert!(
                    !rigid || margin > -1e-9,
                    "{r} {slip}: {margin} {}",
                    imp.impulse
                );
                let (e0, e1) = (energy(&minv, &v0), energy(&minv, &v1));
                assert!(e1 <= e0 + 1e-12, "{rigid} {slip}: {e0} -> {e1}");
                if rigid && slip == 0.002 && r.x == 0.0 {
                    // A slow slip under the centre is stopped within the impact: it sticks.
                    assert!(imp.stuck && u1.rows(1, 3).norm() < 1e-9, "{u1}");
                }
                if slip == 3.0 && r.x == 0.0 {
                    // A fast slip is only slowed: the friction impulse is mu_c P_n (rigid)
                    // or between mu_c and mu_c + mu_v s (hybrid, viscous at s <= 3 m/s).
                    let g = imp.impulse.rows(1, 2).norm() / imp.impulse[0];
                    let (lo, hi) = if rigid {
                        (0.6 - 1e-9, 0.6 + 1e-9)
                    } else {
                        (0.6, 0.75)
                    };
                    assert!(g > lo && g < hi, "{rigid}: {g}");
                }
            }
        }
    }

    #[test]
    fn frictionless_impact_is_the_plastic_projection() {
        // With no friction the inelastic impact is the M-orthogonal projection onto u_n = 0:
        // Λ_n = -u_n / W_nn.
        let params = FloorParams {
            mu_st: 0.0,
            mu_c: 0.0,
            mu_v: 0.0,
            ..FloorParams::default()
        };
        let (minv, j) = body(
            1.5,
            Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03)),
            Vector3::new(0.1, 0.0, -0.1),
        );
        let w = &j * &minv * j.transpose();
        let u0 = DVector::from_column_slice(&[-0.5, 0.2, 0.1, 0.3]);
        for rigid in [true, false] {
            let imp = impact(&w, &u0, 0, &[Partner::Stick], &params, rigid).unwrap();
            let expect = 0.5 / w[(0, 0)];
            assert!((imp.impulse[0] - expect).abs() < 1e-10 * expect);
            assert!(imp.impulse.rows(1, 3).norm() < 1e-14);
        }
    }

    #[test]
    fn grazing_contact_takes_no_impulse() {
        let w = DMatrix::identity(4, 4);
        let u0 = DVector::from_column_slice(&[0.0, 0.3, 0.0, 0.0]);
        let imp = impact(&w, &u0, 0, &[Partner::Stick], &FloorParams::default(), true).unwrap();
        assert_eq!(imp.impulse.norm(), 0.0);
    }

    #[test]
    fn solve_meets_the_constrained_rows() {
        // A random SPD W for two feet; foot 0 sticks, foot 1 slides with a fixed ratio.
        let a = DMatrix::from_fn(8, 8, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 * 0.1 + if i == j { 1.0 } else { 0.0 }
        });
        let w = &a * a.transpose();
        let b = DVector::from_fn(8, |i, _| (i as f64 - 3.5) * 0.3);
        let target = DVector::from_fn(8, |i, _| 0.01 * i as f64);
        let ratio = Vector4::new(1.0, -0.4, 0.2, 0.01);
        let laws = [Law::Stick { torsion: 0.01 }, Law::Ratio(ratio)];
        let l = solve(&w, &b, &target, &laws).unwrap();
        let acc = &w * &l + &b;
        for r in [0, 1, 2, 4] {
            assert!((acc[r] - target[r]).abs() < 1e-12);
        }
        assert!((l[3] - 0.01 * l[0]).abs() < 1e-12);
        for i in 0..4 {
            assert!((l[4 + i] - l[4] * ratio[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn floor_model_names_round_trip() {
        for m in FloorModel::ALL {
            assert_eq!(m.name().parse::<FloorModel>().unwrap(), m);
        }
        let e = "soft".parse::<FloorModel>().unwrap_err();
        assert!(e.contains("soft") && e.contains("rigid"), "{e}");
    }
}
