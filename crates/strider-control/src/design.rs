//! Linear designs about one limit cycle `x* = S(x*, u*)` with `A = dS/dx`, `B = dS/du`:
//! `x_{k+1} - x* ~ A (x_k - x*) + B (u_k - u*)` and the feedback `u_k = u* - K (x_k - x*)`,
//! for any variant (state dimension `N`); the feedback acts on the foot placement, the first
//! two inputs (`B` below is those two columns).
//!
//! The balanced push-off keeps the energy invariant, so `E(S(x, u)) = E(x)` for every `u`:
//! the energy gradient is a left eigenvector of `A` (eigenvalue 1) orthogonal to `B`, and
//! that mode is uncontrollable. Rather than failing, the design splits the state space with
//! a Kalman controllability decomposition (SVD of `[B AB ... A^(N-1)B]`), designs on the
//! controllable part and reports what is left (PBH test and the alignment with the family
//! invariant's gradient).

use nalgebra::{DMatrix, DVector, SMatrix};
use strider_hybrid::eigenvalues;
use strider_simple::LimitCycle;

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
pub struct Design<const N: usize = 4> {
    /// `"pole"` or `"lqr"`.
    pub method: String,
    /// The gain (2 x N), rows = the placement angles.
    #[serde(rename = "K", serialize_with = "strider_simple::cycle::ser_mat")]
    pub k: SMatrix<f64, 2, N>,
    /// The cycle state it was designed about.
    #[serde(serialize_with = "ser_arr")]
    pub x_star: [f64; N],
    /// The cycle's foot placement.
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

impl<const N: usize> Design<N> {
    /// `|K|` (Frobenius): how hard the design pushes on the placement.
    pub fn gain_norm(&self) -> f64 {
        self.k.norm()
    }

    /// Largest distance from a requested pole to the nearest eigenvalue of `A - B K` (pole
    /// placement; 0 for LQR, whose poles are what it obtained).
    pub fn placement_error(&self) -> f64 {
        if self.method != "pole" {
            return 0.0;
        }
        self.placed
            .iter()
            .map(|p| {
                self.closed_loop_eigenvalues
                    .iter()
                    .map(|e| (e[0] - p[0]).hypot(e[1] - p[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }
}

/// Dimension of the reachable subspace of cycle `c`'s `(A, B)` (the foot placement's columns
/// of `B`): how many poles a design can place.
pub fn controllable_dim<const N: usize, const M: usize>(c: &LimitCycle<N, M>) -> usize {
    kalman(&c.a, &placement_b(&c.b)).r
}

/// Default poles for a controllable dimension `r`: the point walker's 0.1, 0, -0.1, then
/// distinct small ones (0.05, -0.05, 0.15, -0.15, 0.2, -0.2): a repeated pole is a Jordan block
/// whose placement error grows like the root of the rounding.
pub fn default_poles(r: usize) -> Vec<(f64, f64)> {
    const P: [f64; 9] = [0.1, 0.0, -0.1, 0.05, -0.05, 0.15, -0.15, 0.2, -0.2];
    (0..r)
        .map(|i| (P.get(i).copied().unwrap_or(0.02 * i as f64), 0.0))
        .collect()
}

fn ser_arr<S: serde::Serializer, const K: usize>(a: &[f64; K], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(K))?;
    for v in a {
        seq.serialize_element(v)?;
    }
    seq.end()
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

fn kalman<const N: usize>(a: &SMatrix<f64, N, N>, b: &SMatrix<f64, N, 2>) -> Kalman {
    let mut c = DMatrix::<f64>::zeros(N, 2 * N);
    let mut blk = *b;
    for j in 0..N {
        c.view_mut((0, 2 * j), (N, 2)).copy_from(&blk);
        blk = a * blk;
    }
    // Left singular vectors of the (N x 2N) matrix: eigenvectors of C C^T (symmetric, exact).
    let cct = &c * c.transpose();
    let se = nalgebra::SymmetricEigen::new(cct);
    let mut idx: Vec<usize> = (0..N).collect();
    idx.sort_by(|&i, &j| se.eigenvalues[j].total_cmp(&se.eigenvalues[i]));
    let sv: Vec<f64> = idx
        .iter()
        .map(|&i| se.eigenvalues[i].max(0.0).sqrt())
        .collect();
    let r_svd = sv.iter().filter(|&&s| s > RANK_TOL * sv[0]).count();
    let (q, r) = staircase(a, b);
    if r == r_svd {
        let t = DMatrix::from_fn(N, N, |i, j| se.eigenvectors[(i, idx[j])]);
        return Kalman { t, r, sv };
    }
    // The powers of an unstable A spread [B AB ...] over many orders of magnitude (|lambda|^N):
    // its SVD then drops weakly reachable directions. The orthonormal Krylov basis decides
    // the rank block by block instead; its complement comes from the SVD of the projector.
    let qc = DMatrix::from_fn(N, r, |i, j| q[j][i]);
    let proj = DMatrix::<f64>::identity(N, N) - &qc * qc.transpose();
    let svd = proj.svd(true, false);
    let u = svd.u.expect("requested");
    let mut order: Vec<usize> = (0..N).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let mut t = DMatrix::<f64>::zeros(N, N);
    t.view_mut((0, 0), (N, r)).copy_from(&qc);
    for (k, &o) in order.iter().take(N - r).enumerate() {
        t.set_column(r + k, &u.column(o));
    }
    Kalman { t, r, sv }
}

/// The reachable subspace by an orthonormal Krylov (staircase) iteration: start from the
/// columns of `B`, map by `A`, keep what is new after two Gram-Schmidt passes when it is above
/// `1e-6 max(1, |A|)` (the energy mode is unreachable to integration error, ~1e-9). Returns
/// the basis vectors and their count.
fn staircase<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, 2>,
) -> (Vec<nalgebra::SVector<f64, N>>, usize) {
    let tol = 1e-6 * a.norm().max(1.0);
    let mut basis: Vec<nalgebra::SVector<f64, N>> = Vec::new();
    let mut frontier: Vec<nalgebra::SVector<f64, N>> = (0..2).map(|j| b.column(j).into()).collect();
    // Scale the inputs to unit size first (the test is on what each A-step adds).
    for v in frontier.iter_mut() {
        let n = v.norm();
        if n > 0.0 {
            *v /= n;
        }
    }
    for _ in 0..N {
        let mut next = Vec::new();
        for v in &frontier {
            let mut w = *v;
            for _ in 0..2 {
                for q in &basis {
                    w -= *q * q.dot(&w);
                }
            }
            let n = w.norm();
            if n > tol && basis.len() < N {
                let q = w / n;
                basis.push(q);
                next.push(a * q);
            }
        }
        if next.is_empty() {
            break;
        }
        frontier = next;
    }
    let r = basis.len();
    (basis, r)
}

/// The placement columns (the first two) of `B`.
fn placement_b<const N: usize, const M: usize>(b: &SMatrix<f64, N, M>) -> SMatrix<f64, N, 2> {
    SMatrix::<f64, N, 2>::from_fn(|i, j| b[(i, j)])
}

fn to_d<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

fn uncontrollable_report<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, 2>,
    kal: &Kalman,
    invariant_grad: Option<[f64; N]>,
) -> Vec<Uncontrollable> {
    let t = &kal.t;
    let at = t.transpose() * to_d(a) * t;
    let r = kal.r;
    let nu = N - r;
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
            let mut m = DMatrix::<f64>::zeros(N, N + 2);
            let am = to_d(a) - DMatrix::identity(N, N) * lam.re;
            m.view_mut((0, 0), (N, N)).copy_from(&am);
            m.view_mut((0, N), (N, 2)).copy_from(&to_d(b));
            let svd = m.clone().svd(true, false);
            let smin = svd.singular_values.min();
            // Left null vector of [A - lambda I, B]: the left eigenvector orthogonal to B.
            let u = svd.u.expect("requested");
            let imin = (0..svd.singular_values.len())
                .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
                .expect("non-empty");
            let w = u.column(imin).clone_owned();
            let align = invariant_grad.map_or(f64::NAN, |g| {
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

/// The map `delta x -> z_c` the gain acts on. The complement of the controllable subspace
/// `U_c` is taken A-invariant instead of orthogonal: in the Kalman basis
/// `A = [[A_c, A_12], [0, A_u]]`, and `X` solving `A_c X - X A_u = -A_12` (least squares when
/// the spectra touch) makes `[U_c, U_c X + U_u]` block diagonal. The gain then vanishes on
/// every uncontrollable mode's direction, in particular on the family tangent (`A t = t`):
/// a walker knocked to a neighbouring energy settles on that neighbour's own cycle with
/// `u -> u*` instead of being held off the family by a constant correction. The placed poles
/// are the same as with the orthogonal complement.
fn feedback_coordinates<const N: usize>(a: &SMatrix<f64, N, N>, kal: &Kalman) -> DMatrix<f64> {
    let r = kal.r;
    let uc = kal.t.columns(0, r).clone_owned();
    if r == N || r == 0 {
        return uc.transpose();
    }
    let nu = N - r;
    let uu = kal.t.columns(r, nu).clone_owned();
    let ad = to_d(a);
    let invert = |basis: DMatrix<f64>| match basis.try_inverse() {
        // A complement inside the controllable subspace would make the basis singular: fall
        // back to the orthogonal complement.
        Some(inv) if inv.iter().all(|v| v.is_finite()) && inv.norm() < 1e8 => {
            inv.rows(0, r).clone_owned()
        }
        _ => uc.transpose(),
    };
    if nu == 1 {
        // One uncontrollable mode (the point walker's energy): its right eigenvector, the
        // null vector of A - lambda I, spans the A-invariant complement.
        let lam = (uu.transpose() * &ad * &uu)[(0, 0)];
        let m = &ad - DMatrix::identity(N, N) * lam;
        let svd = m.svd(false, true);
        let vt = svd.v_t.expect("requested");
        let imin = (0..N)
            .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
            .expect("non-empty");
        let mut basis = DMatrix::<f64>::zeros(N, N);
        basis.view_mut((0, 0), (N, r)).copy_from(&uc);
        basis.set_column(r, &vt.row(imin).transpose());
        return invert(basis);
    }
    let ac = uc.transpose() * &ad * &uc;
    let a12 = uc.transpose() * &ad * &uu;
    let au = uu.transpose() * &ad * &uu;
    // vec(A_c X - X A_u) = (I (x) A_c - A_u^T (x) I) vec(X), column-major vec.
    let mut kron = DMatrix::<f64>::zeros(r * nu, r * nu);
    for j in 0..nu {
        for i in 0..r {
            let row = j * r + i;
            for k in 0..r {
                kron[(row, j * r + k)] += ac[(i, k)];
            }
            for l in 0..nu {
                kron[(row, l * r + i)] -= au[(l, j)];
            }
        }
    }
    let rhs = DVector::from_fn(r * nu, |row, _| -a12[(row % r, row / r)]);
    let svd = kron.svd(true, true);
    let tol = 1e-10 * svd.singular_values.max().max(1e-300);
    let Ok(xv) = svd.solve(&rhs, tol) else {
        return uc.transpose();
    };
    let x = DMatrix::from_fn(r, nu, |i, j| xv[j * r + i]);
    let mut basis = DMatrix::<f64>::zeros(N, N);
    basis.view_mut((0, 0), (N, r)).copy_from(&uc);
    basis.view_mut((0, r), (N, nu)).copy_from(&(&uc * &x + &uu));
    invert(basis)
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

#[allow(clippy::too_many_arguments)]
fn finish<const N: usize, const M: usize>(
    method: &str,
    c: &LimitCycle<N, M>,
    b: &SMatrix<f64, N, 2>,
    kal: &Kalman,
    kc: &DMatrix<f64>,
    placed: Vec<[f64; 2]>,
    g: Option<[f64; 2]>,
    invariant_grad: Option<[f64; N]>,
) -> Design<N> {
    let kd = kc * feedback_coordinates(&c.a, kal);
    let k = SMatrix::<f64, 2, N>::from_fn(|i, j| kd[(i, j)]);
    let acl = c.a - b * k;
    Design {
        method: method.to_string(),
        k,
        x_star: c.x_star,
        u_star: [c.u_star[0], c.u_star[1]],
        controllable_dim: kal.r,
        ctrb_singular_values: kal.sv.clone(),
        closed_loop_eigenvalues: eigenvalues(&acl).iter().map(|&(r, i)| [r, i]).collect(),
        placed,
        uncontrollable: uncontrollable_report(&c.a, b, kal, invariant_grad),
        input_direction: g,
    }
}

/// Pole placement about cycle `c`: the controllable eigenvalues of `A - B K` become `poles`
/// (`(re, im)`, complex ones in conjugate pairs; as many as the controllable dimension, 3
/// for the very simple walker). Multi-input: `K_c = F + g k^T` on the controllable part, with
/// `k` from Ackermann's formula on `(A_c - B_c F, B_c g)`, over a small set of pre-feedbacks
/// `F` and 180 unit input directions `g`, keeping the smallest `|K_c|_F` among
/// well-conditioned ones (small gains tolerate the nonlinearity best). `invariant_grad`
/// (optional, [`strider_simple::invariant_gradient`]) names the family's mode.
pub fn design_poles<const N: usize, const M: usize>(
    c: &LimitCycle<N, M>,
    poles: &[(f64, f64)],
    invariant_grad: Option<[f64; N]>,
) -> Result<Design<N>, ControlError> {
    for &(r, i) in poles {
        if !(r.is_finite() && i.is_finite()) {
            return Err(invalid("pole", format!("{r}{i:+}i"), "a finite number"));
        }
    }
    let b = placement_b(&c.b);
    let kal = kalman(&c.a, &b);
    if poles.len() != kal.r {
        return Err(invalid(
            "number of poles",
            poles.len(),
            &format!(
                "{} (the controllable dimension; the other {} eigenvalue(s) cannot be moved)",
                kal.r,
                N - kal.r
            ),
        ));
    }
    let coeffs = char_poly(poles)?;
    let r = kal.r;
    let t = &kal.t;
    let uc = t.columns(0, r).clone_owned();
    let ac = uc.transpose() * to_d(&c.a) * &uc;
    let bc = uc.transpose() * to_d(&b);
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
    let placed = poles.iter().map(|&(r, i)| [r, i]).collect();
    Ok(finish(
        "pole",
        c,
        &b,
        &kal,
        &kc,
        placed,
        Some(g),
        invariant_grad,
    ))
}

/// Discrete LQR about cycle `c` on the controllable part: minimizes
/// `sum q |x_k - x*|^2 + r |u_k - u*|^2` ([`strider_numerics::dare`] on `(A_c, B_c)`) with
/// `Q_c = U_c^T (q I) U_c`, `R = r I`.
pub fn design_lqr<const N: usize, const M: usize>(
    c: &LimitCycle<N, M>,
    q: f64,
    r: f64,
    invariant_grad: Option<[f64; N]>,
) -> Result<Design<N>, ControlError> {
    if !(q.is_finite() && q > 0.0) {
        return Err(invalid("LQR state weight Q", q, "a finite weight > 0"));
    }
    if !(r.is_finite() && r > 0.0) {
        return Err(invalid("LQR input weight R", r, "a finite weight > 0"));
    }
    let b = placement_b(&c.b);
    let kal = kalman(&c.a, &b);
    let n = kal.r;
    let uc = kal.t.columns(0, n).clone_owned();
    let ac = uc.transpose() * to_d(&c.a) * &uc;
    let bc = uc.transpose() * to_d(&b);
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
    Ok(finish(
        "lqr",
        c,
        &b,
        &kal,
        &kc,
        placed,
        None,
        invariant_grad,
    ))
}
