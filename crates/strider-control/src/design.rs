//! Linear designs about one limit cycle `x* = S(x*, u*)` with `A = dS/dx`, `B = dS/du`:
//! `x_{k+1} - x* ~ A (x_k - x*) + B (u_k - u*)` and the feedback `u_k = u* - K (x_k - x*)`.
//!
//! The balanced push-off keeps the energy invariant, so `E(S(x, u)) = E(x)` for every `u`:
//! the energy gradient is a left eigenvector of `A` (eigenvalue 1) orthogonal to `B`, and
//! that mode is uncontrollable. Rather than failing, the design splits the state space with
//! a Kalman controllability decomposition (SVD of `[B AB A^2B A^3B]`), designs on the
//! controllable part and reports what is left (PBH test and the energy-gradient alignment).

use nalgebra::{DMatrix, DVector, SMatrix};
use strider_hybrid::eigenvalues;
use strider_simple::{LimitCycle, SimpleWalker};

use crate::{invalid, ControlError};

/// An eigenvalue the design cannot move, and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Uncontrollable {
    /// The eigenvalue `(re, im)`.
    pub eigenvalue: [f64; 2],
    /// `sigma_min([A - lambda I, B]) / |[A, B]|`: ~0 means the PBH rank test fails, i.e. a
    /// left eigenvector `w` has `w^T B = 0`.
    pub pbh_sigma_min: f64,
    /// `|cos|` of the angle between that left eigenvector and the energy gradient at `x*`
    /// (1: it is the energy).
    pub energy_alignment: f64,
    /// In words.
    pub why: String,
}

/// A state-feedback design `u = u* - K (x - x*)` about one cycle. Serialised as the JSON
/// of `strider simple design --json` (`K` as a list of rows).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Design {
    /// `"pole"` or `"lqr"`.
    pub method: String,
    /// The gain (2 x 4), rows = inputs.
    #[serde(rename = "K", serialize_with = "strider_simple::cycle::ser_mat")]
    pub k: SMatrix<f64, 2, 4>,
    /// The cycle state it was designed about.
    pub x_star: [f64; 4],
    /// The cycle input.
    pub u_star: [f64; 2],
    /// Dimension of the controllable subspace.
    pub controllable_dim: usize,
    /// Singular values of the controllability matrix.
    pub ctrb_singular_values: Vec<f64>,
    /// Eigenvalues of `A - B K`, `(re, im)`, by decreasing modulus.
    pub closed_loop_eigenvalues: Vec<[f64; 2]>,
    /// The poles requested (pole placement) or obtained (LQR) on the controllable part.
    pub placed: Vec<[f64; 2]>,
    /// Eigenvalues left in place.
    pub uncontrollable: Vec<Uncontrollable>,
    /// For pole placement: the input direction `g` (K_c = F + g k^T on the controllable part).
    pub input_direction: Option<[f64; 2]>,
}

/// Relative singular-value threshold separating controllable from uncontrollable directions:
/// the energy mode is zero to integration tolerance (~1e-12), real modes are O(1).
const RANK_TOL: f64 = 1e-7;

struct Kalman {
    /// Orthonormal basis, controllable directions first.
    t: DMatrix<f64>,
    r: usize,
    sv: Vec<f64>,
}

fn kalman(a: &SMatrix<f64, 4, 4>, b: &SMatrix<f64, 4, 2>) -> Kalman {
    let mut c = DMatrix::<f64>::zeros(4, 8);
    let mut blk = *b;
    for j in 0..4 {
        c.view_mut((0, 2 * j), (4, 2)).copy_from(&blk);
        blk = a * blk;
    }
    // Left singular vectors of the (4 x 8) matrix: eigenvectors of C C^T (symmetric, exact).
    let cct = &c * c.transpose();
    let se = nalgebra::SymmetricEigen::new(cct);
    let mut idx: Vec<usize> = (0..4).collect();
    idx.sort_by(|&i, &j| se.eigenvalues[j].total_cmp(&se.eigenvalues[i]));
    let sv: Vec<f64> = idx
        .iter()
        .map(|&i| se.eigenvalues[i].max(0.0).sqrt())
        .collect();
    let r = sv.iter().filter(|&&s| s > RANK_TOL * sv[0]).count();
    let t = DMatrix::from_fn(4, 4, |i, j| se.eigenvectors[(i, idx[j])]);
    Kalman { t, r, sv }
}

fn to_d<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

fn uncontrollable_report(
    a: &SMatrix<f64, 4, 4>,
    b: &SMatrix<f64, 4, 2>,
    kal: &Kalman,
    energy_grad: Option<[f64; 4]>,
) -> Vec<Uncontrollable> {
    let t = &kal.t;
    let at = t.transpose() * to_d(a) * t;
    let r = kal.r;
    let nu = 4 - r;
    if nu == 0 {
        return Vec::new();
    }
    let au = at.view((r, r), (nu, nu)).clone_owned();
    let ev = au.complex_eigenvalues();
    let ab_norm = to_d(a).norm().max(to_d(b).norm());
    ev.iter()
        .map(|lam| {
            // PBH on the real matrix [A - lambda I, B] (complex lambda: use |.| via the
            // real 8x12 embedding would be exact; real eigenvalues are the case here).
            let mut m = DMatrix::<f64>::zeros(4, 6);
            let am = to_d(a) - DMatrix::identity(4, 4) * lam.re;
            m.view_mut((0, 0), (4, 4)).copy_from(&am);
            m.view_mut((0, 4), (4, 2)).copy_from(&to_d(b));
            let svd = m.clone().svd(true, false);
            let smin = svd.singular_values.min();
            // Left null vector of [A - lambda I, B]: the left eigenvector orthogonal to B.
            let u = svd.u.expect("requested");
            let imin = (0..svd.singular_values.len())
                .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
                .expect("non-empty");
            let w = u.column(imin).clone_owned();
            let align = energy_grad.map_or(f64::NAN, |g| {
                let gv = DVector::from_row_slice(&g);
                (w.dot(&gv) / (w.norm() * gv.norm())).abs()
            });
            let mut why = format!(
                "PBH test: sigma_min([A - lambda I, B]) = {:.1e} (relative {:.1e}): a left eigenvector is orthogonal to B, so no foot placement moves this mode",
                smin,
                smin / ab_norm
            );
            if align > 0.999 && (lam.re - 1.0).abs() < 1e-6 {
                why.push_str(
                    "; it is the energy gradient: the balanced push-off keeps the energy invariant, so each energy level has its own cycle (a neutral direction along the family)",
                );
            }
            Uncontrollable {
                eigenvalue: [lam.re, lam.im],
                pbh_sigma_min: smin / ab_norm,
                energy_alignment: align,
                why,
            }
        })
        .collect()
}

/// The map `delta x -> z_c` the gain acts on. With one uncontrollable mode (the energy), the
/// complement of the controllable subspace is taken along its right eigenvector `t` (the
/// tangent of the family, `A t = t`) instead of orthogonally: then `K t = 0`, so a walker
/// knocked to a neighbouring energy settles on that neighbour's own cycle with `u -> u*`
/// instead of being held off the family by a constant correction. In the basis `[U_c, t]`
/// the system is block diagonal, so the placed poles are the same.
fn feedback_coordinates(a: &SMatrix<f64, 4, 4>, kal: &Kalman) -> DMatrix<f64> {
    let r = kal.r;
    let uc = kal.t.columns(0, r).clone_owned();
    if r != 3 {
        return uc.transpose();
    }
    let uu = kal.t.column(3).clone_owned();
    let a = to_d(a);
    let lam = (uu.transpose() * &a * &uu)[(0, 0)];
    let m = &a - DMatrix::identity(4, 4) * lam;
    let svd = m.svd(false, true);
    let vt = svd.v_t.expect("requested");
    let imin = (0..4)
        .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
        .expect("non-empty");
    let t = vt.row(imin).transpose();
    let mut basis = DMatrix::<f64>::zeros(4, 4);
    basis.view_mut((0, 0), (4, 3)).copy_from(&uc);
    basis.set_column(3, &t);
    match basis.try_inverse() {
        // A tangent inside the controllable subspace would make the basis singular: fall
        // back to the orthogonal complement.
        Some(inv) if inv.iter().all(|v| v.is_finite()) && inv.norm() < 1e8 => {
            inv.rows(0, 3).clone_owned()
        }
        _ => uc.transpose(),
    }
}

/// Real coefficients `c_0..c_{n-1}` of `prod (z - p_i) = z^n + c_{n-1} z^{n-1} + ... + c_0`.
fn char_poly(poles: &[(f64, f64)]) -> Result<Vec<f64>, ControlError> {
    let n = poles.len();
    let mut c = vec![(1.0f64, 0.0f64)]; // ascending powers
    for &(pr, pi) in poles {
        let mut next = vec![(0.0, 0.0); c.len() + 1];
        for (i, &(cr, ci)) in c.iter().enumerate() {
            next[i + 1].0 += cr;
            next[i + 1].1 += ci;
            next[i].0 -= cr * pr - ci * pi;
            next[i].1 -= cr * pi + ci * pr;
        }
        c = next;
    }
    if c.iter().any(|z| z.1.abs() > 1e-9 * (1.0 + z.0.abs())) {
        return Err(invalid(
            "poles",
            format!("{poles:?}"),
            "complex poles in conjugate pairs",
        ));
    }
    Ok(c[..n].iter().map(|z| z.0).collect())
}

fn finish(
    method: &str,
    c: &LimitCycle,
    kal: &Kalman,
    kc: &DMatrix<f64>,
    placed: Vec<[f64; 2]>,
    g: Option<[f64; 2]>,
    energy_grad: Option<[f64; 4]>,
) -> Design {
    let kd = kc * feedback_coordinates(&c.a, kal);
    let k = SMatrix::<f64, 2, 4>::from_fn(|i, j| kd[(i, j)]);
    let acl = c.a - c.b * k;
    Design {
        method: method.to_string(),
        k,
        x_star: c.x_star,
        u_star: c.u_star,
        controllable_dim: kal.r,
        ctrb_singular_values: kal.sv.clone(),
        closed_loop_eigenvalues: eigenvalues(&acl).iter().map(|&(r, i)| [r, i]).collect(),
        placed,
        uncontrollable: uncontrollable_report(&c.a, &c.b, kal, energy_grad),
        input_direction: g,
    }
}

/// Pole placement about cycle `c`: the controllable eigenvalues of `A - B K` become `poles`
/// (`(re, im)`, complex ones in conjugate pairs; as many as the controllable dimension, 3
/// for the very simple walker). Multi-input: `K_c = F + g k^T` on the controllable part, with
/// `k` from Ackermann's formula on `(A_c - B_c F, B_c g)`, over a small set of pre-feedbacks
/// `F` and 180 unit input directions `g`, keeping the smallest `|K_c|_F` among
/// well-conditioned ones (small gains tolerate the nonlinearity best). `walker` (optional) names the energy mode.
pub fn design_poles(
    c: &LimitCycle,
    poles: &[(f64, f64)],
    walker: Option<&SimpleWalker>,
) -> Result<Design, ControlError> {
    for &(r, i) in poles {
        if !(r.is_finite() && i.is_finite()) {
            return Err(invalid("pole", format!("{r}{i:+}i"), "a finite number"));
        }
    }
    let kal = kalman(&c.a, &c.b);
    if poles.len() != kal.r {
        return Err(invalid(
            "number of poles",
            poles.len(),
            &format!(
                "{} (the controllable dimension; the other {} eigenvalue(s) cannot be moved)",
                kal.r,
                4 - kal.r
            ),
        ));
    }
    let coeffs = char_poly(poles)?;
    let r = kal.r;
    let t = &kal.t;
    let uc = t.columns(0, r).clone_owned();
    let ac = uc.transpose() * to_d(&c.a) * &uc;
    let bc = uc.transpose() * to_d(&c.b);
    // Heymann: A has a double structural eigenvalue 0 (rows 0 and 2 are zero: the angles
    // after impact are the placement), so no single input direction reaches it. A
    // pre-feedback F makes (A_c - B_c F, B_c g) cyclic; Ackermann then places all poles and
    // K_c = F + g k^T. Among candidate (F, g) the smallest |K_c|_F wins.
    let mut cands_f = vec![DMatrix::<f64>::zeros(2, r)];
    for alpha in [0.1, 0.3, 1.0] {
        for i in 0..2 {
            for j in 0..r {
                let mut f = DMatrix::<f64>::zeros(2, r);
                f[(i, j)] = alpha;
                cands_f.push(f);
            }
        }
    }
    let mut best: Option<(f64, DMatrix<f64>, [f64; 2])> = None;
    for f in &cands_f {
        let a0 = &ac - &bc * f;
        for s in 0..180 {
            let th = std::f64::consts::PI * s as f64 / 180.0;
            let g = DVector::from_row_slice(&[th.cos(), th.sin()]);
            let bg = &bc * &g;
            let mut ctrb = DMatrix::<f64>::zeros(r, r);
            let mut v = bg.clone();
            for j in 0..r {
                ctrb.set_column(j, &v);
                v = &a0 * v;
            }
            let sv = ctrb.singular_values();
            if sv.min() <= 1e-6 * sv.max() {
                continue;
            }
            let Some(inv) = ctrb.try_inverse() else {
                continue;
            };
            // phi(A0) = A0^r + sum c_i A0^i.
            let mut phi = DMatrix::<f64>::zeros(r, r);
            let mut p = DMatrix::<f64>::identity(r, r);
            for ci in coeffs.iter() {
                phi += &p * *ci;
                p = &p * &a0;
            }
            phi += &p;
            let mut er = DMatrix::<f64>::zeros(1, r);
            er[(0, r - 1)] = 1.0;
            let kt = er * inv * phi; // 1 x r
            let kc = f + &g * kt; // 2 x r
            let nrm = kc.norm();
            if nrm.is_finite() && best.as_ref().is_none_or(|b| nrm < b.0) {
                best = Some((nrm, kc, [th.cos(), th.sin()]));
            }
        }
    }
    let Some((_, kc, g)) = best else {
        return Err(ControlError::Design(
            "no (pre-feedback F, input direction g) makes the controllable part cyclic".into(),
        ));
    };
    let grad = walker.map(|w| w.energy_gradient(&c.x_star));
    let placed = poles.iter().map(|&(r, i)| [r, i]).collect();
    Ok(finish("pole", c, &kal, &kc, placed, Some(g), grad))
}

/// Discrete LQR about cycle `c` on the controllable part: minimizes
/// `sum q |x_k - x*|^2 + r |u_k - u*|^2` ([`strider_numerics::dare`] on `(A_c, B_c)`) with
/// `Q_c = U_c^T (q I) U_c`, `R = r I`.
pub fn design_lqr(
    c: &LimitCycle,
    q: f64,
    r: f64,
    walker: Option<&SimpleWalker>,
) -> Result<Design, ControlError> {
    if !(q.is_finite() && q > 0.0) {
        return Err(invalid("LQR state weight Q", q, "a finite weight > 0"));
    }
    if !(r.is_finite() && r > 0.0) {
        return Err(invalid("LQR input weight R", r, "a finite weight > 0"));
    }
    let kal = kalman(&c.a, &c.b);
    let n = kal.r;
    let uc = kal.t.columns(0, n).clone_owned();
    let ac = uc.transpose() * to_d(&c.a) * &uc;
    let bc = uc.transpose() * to_d(&c.b);
    let qc = DMatrix::<f64>::identity(n, n) * q;
    let rm = DMatrix::<f64>::identity(2, 2) * r;
    let kc = strider_numerics::dare(&ac, &bc, &qc, &rm)
        .map_err(|e| ControlError::Design(e.to_string()))?;
    let acl = &ac - &bc * &kc;
    let placed = acl
        .complex_eigenvalues()
        .iter()
        .map(|z| [z.re, z.im])
        .collect();
    let grad = walker.map(|w| w.energy_gradient(&c.x_star));
    Ok(finish("lqr", c, &kal, &kc, placed, None, grad))
}
