//! Small kinematic helpers over [`Real`] shared by the variants: 3-vectors, the stance leg's
//! unit vector and its derivatives, the swing leg's direction, and the virtual-work equations
//! of a few point masses on the two stance-leg angles.
#![allow(clippy::needless_range_loop)] // small fixed-size matrices read best with indices

use strider_hybrid::Real;

/// A 3-vector over `T`.
pub(crate) type V3<T> = [T; 3];

pub(crate) fn dot<T: Real>(a: &V3<T>, b: &V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn add<T: Real>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub<T: Real>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale<T: Real>(a: &V3<T>, k: T) -> V3<T> {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(crate) fn cross<T: Real>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The mirror `y -> -y` (the equations' frame swaps legs at every impact).
pub(crate) fn mirror<T: Real>(v: &V3<T>) -> V3<T> {
    [v[0], -v[1], v[2]]
}

/// The stance leg's unit vector from foot to hip, `e = (cos s sin h, -sin s, cos s cos h)`,
/// with its first and second partial derivatives in `(h, s)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LegFrame<T> {
    pub e: V3<T>,
    pub e_h: V3<T>,
    pub e_s: V3<T>,
    pub e_hh: V3<T>,
    pub e_hs: V3<T>,
    pub e_ss: V3<T>,
}

pub(crate) fn leg_frame<T: Real>(h: T, s: T) -> LegFrame<T> {
    let (sh, ch) = h.sin_cos();
    let (ss, cs) = s.sin_cos();
    let z = T::cst(0.0);
    LegFrame {
        e: [cs * sh, -ss, cs * ch],
        e_h: [cs * ch, z, -(cs * sh)],
        e_s: [-(ss * sh), -cs, -(ss * ch)],
        e_hh: [-(cs * sh), z, -(cs * ch)],
        e_hs: [-(ss * ch), z, ss * sh],
        e_ss: [-(cs * sh), ss, -(cs * ch)],
    }
}

/// The swing foot's direction from the hip for swing-leg angles `a = (phi_hip, phi_splay)`
/// in the stance-left frame (the swing leg is the right one): `d = (-cos a2 sin a1, -sin a2,
/// -cos a2 cos a1)`.
pub(crate) fn swing_dir<T: Real>(a1: T, a2: T) -> V3<T> {
    let (s1, c1) = a1.sin_cos();
    let (s2, c2) = a2.sin_cos();
    [-(c2 * s1), -s2, -(c2 * c1)]
}

/// A point mass moving with the stance-leg angles `q = (h, s)`: velocity `J q_dot` and
/// acceleration `J q_ddot + c` (`c = J_dot q_dot`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointMass<T> {
    pub m: f64,
    /// Columns `dr/dh`, `dr/ds`.
    pub j: [V3<T>; 2],
    /// The velocity-product acceleration `J_dot q_dot`.
    pub c: V3<T>,
}

/// Solves the virtual-work equations `sum_i m_i J_i^T (J_i q_ddot + c_i + g e_z) = Q` for
/// `q_ddot` (2 x 2), with `Q` a generalized force on `(h, s)`.
pub(crate) fn accelerations<T: Real>(masses: &[PointMass<T>], g: f64, q: [T; 2]) -> [T; 2] {
    let z = T::cst(0.0);
    let (mut m00, mut m01, mut m11) = (z, z, z);
    let (mut f0, mut f1) = (q[0], q[1]);
    for pm in masses {
        let [j0, j1] = &pm.j;
        m00 = m00 + dot(j0, j0) * pm.m;
        m01 = m01 + dot(j0, j1) * pm.m;
        m11 = m11 + dot(j1, j1) * pm.m;
        let rhs = [pm.c[0], pm.c[1], pm.c[2] + g];
        f0 = f0 - dot(j0, &rhs) * pm.m;
        f1 = f1 - dot(j1, &rhs) * pm.m;
    }
    let det = m00 * m11 - m01 * m01;
    [(f0 * m11 - f1 * m01) / det, (f1 * m00 - f0 * m01) / det]
}

/// The ground reaction on the stance contact, `sum_i m_i (a_i + g e_z)` (N), for the
/// accelerations `qdd`.
pub(crate) fn ground_force(masses: &[PointMass<f64>], g: f64, qdd: [f64; 2]) -> [f64; 3] {
    let mut f = [0.0; 3];
    for pm in masses {
        for (k, fk) in f.iter_mut().enumerate() {
            let a = pm.j[0][k] * qdd[0] + pm.j[1][k] * qdd[1] + pm.c[k];
            *fk += pm.m * (a + if k == 2 { g } else { 0.0 });
        }
    }
    f
}

/// Solves `a x = b` for a symmetric positive definite `K x K` matrix (Cholesky, no
/// pivoting needed), generic over [`Real`].
pub(crate) fn solve_spd<T: Real, const K: usize>(a: &[[T; K]; K], b: &[T; K]) -> [T; K] {
    let z = T::cst(0.0);
    let mut l = [[z; K]; K];
    for i in 0..K {
        for j in 0..=i {
            let mut sum = a[i][j];
            for k in 0..j {
                sum = sum - l[i][k] * l[j][k];
            }
            l[i][j] = if i == j { sum.sqrt() } else { sum / l[j][j] };
        }
    }
    let mut y = [z; K];
    for i in 0..K {
        let mut sum = b[i];
        for k in 0..i {
            sum = sum - l[i][k] * y[k];
        }
        y[i] = sum / l[i][i];
    }
    let mut x = [z; K];
    for i in (0..K).rev() {
        let mut sum = y[i];
        for k in i + 1..K {
            sum = sum - l[k][i] * x[k];
        }
        x[i] = sum / l[i][i];
    }
    x
}

/// A value with its first and second derivatives in one scalar parameter (second-order
/// forward mode over any [`Real`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Jet2<T> {
    pub v: T,
    pub d: T,
    pub dd: T,
}

impl<T: Real> Jet2<T> {
    pub(crate) fn var(v: T) -> Self {
        Jet2 {
            v,
            d: T::cst(1.0),
            dd: T::cst(0.0),
        }
    }
    pub(crate) fn cst(v: f64) -> Self {
        Jet2 {
            v: T::cst(v),
            d: T::cst(0.0),
            dd: T::cst(0.0),
        }
    }
    /// A parameter-independent value.
    pub(crate) fn of(v: T) -> Self {
        Jet2 {
            v,
            d: T::cst(0.0),
            dd: T::cst(0.0),
        }
    }
    pub(crate) fn add(self, o: Self) -> Self {
        Jet2 {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
    pub(crate) fn sub(self, o: Self) -> Self {
        Jet2 {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
    pub(crate) fn neg(self) -> Self {
        Jet2 {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
    pub(crate) fn mul(self, o: Self) -> Self {
        Jet2 {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + self.d * o.d * 2.0 + self.v * o.dd,
        }
    }
    pub(crate) fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        let d2 = self.d * self.d;
        (
            Jet2 {
                v: s,
                d: c * self.d,
                dd: c * self.dd - s * d2,
            },
            Jet2 {
                v: c,
                d: -(s * self.d),
                dd: -(s * self.dd) - c * d2,
            },
        )
    }
    pub(crate) fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        let qd = (self.d - q * o.d) / o.v;
        let qdd = (self.dd - qd * o.d * 2.0 - q * o.dd) / o.v;
        Jet2 {
            v: q,
            d: qd,
            dd: qdd,
        }
    }
    pub(crate) fn exp(self) -> Self {
        let e = self.v.exp();
        Jet2 {
            v: e,
            d: e * self.d,
            dd: e * (self.dd + self.d * self.d),
        }
    }
}

/// [`smooth_step`] of `(h - start) / width` as a jet in `h` (`h` itself a jet).
pub(crate) fn smooth_step_jet<T: Real>(h: Jet2<T>, start: T, width: T) -> Jet2<T> {
    let tau = h.sub(Jet2::of(start)).div(Jet2::of(width));
    let p = smooth_step(tau.v);
    // Chain rule through tau(h): d psi = psi' tau', d2 psi = psi'' tau'^2 + psi' tau''.
    Jet2 {
        v: p[0],
        d: p[1] * tau.d,
        dd: p[2] * tau.d * tau.d + p[1] * tau.dd,
    }
}

/// The C-infinity smooth step `psi(tau)`: 0 for `tau <= 0`, 1 for `tau >= 1`, and
/// `f(tau) / (f(tau) + f(1 - tau))` with `f(t) = exp(-1/t)` between; every derivative
/// vanishes at both ends. Returns `[psi, psi', psi'']`.
pub(crate) fn smooth_step<T: Real>(tau: T) -> [T; 3] {
    let (z, one) = (T::cst(0.0), T::cst(1.0));
    if tau.re() <= 0.0 {
        return [z, z, z];
    }
    if tau.re() >= 1.0 {
        return [one, z, z];
    }
    let t = Jet2::var(tau);
    let a = Jet2::cst(1.0).div(t).neg().exp();
    let b = Jet2::cst(1.0).div(Jet2::cst(1.0).sub(t)).neg().exp();
    let p = a.div(a.add(b));
    [p.v, p.d, p.dd]
}

#[cfg(test)]
mod tests {
    use super::*;
    use strider_hybrid::Dual;

    /// The smooth step's derivatives agree with dual numbers, and it is flat at both ends.
    #[test]
    fn smooth_step_derivatives() {
        for t in [0.05, 0.3, 0.5, 0.77, 0.97] {
            let d = smooth_step(Dual::<1>::var(t, 0));
            let f = smooth_step(t);
            assert!(
                (d[0].du[0] - f[1]).abs() < 1e-12 * (1.0 + f[1].abs()),
                "{t}"
            );
            assert!(
                (d[1].du[0] - f[2]).abs() < 1e-11 * (1.0 + f[2].abs()),
                "{t}"
            );
        }
        assert!((smooth_step(0.5)[0] - 0.5).abs() < 1e-15);
        for t in [1e-3, 1.0 - 1e-3] {
            let f = smooth_step(t);
            assert!(f[1].abs() < 1e-200 && f[2].abs() < 1e-200, "{f:?}");
        }
    }

    /// The Cholesky solve inverts a random SPD matrix.
    #[test]
    fn spd_solve() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, -0.2], [0.5, -0.2, 2.0]];
        let b = [1.0, -2.0, 0.3];
        let x = solve_spd(&a, &b);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a[i][j] * x[j]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-14);
        }
    }

    /// The leg frame's derivatives are those of `e`, by dual numbers.
    #[test]
    fn leg_frame_derivatives() {
        let (h, s) = (0.31, -0.17);
        let f = leg_frame(Dual::<2>::var(h, 0), Dual::<2>::var(s, 1));
        let g = leg_frame(h, s);
        for k in 0..3 {
            assert!((f.e[k].du[0] - g.e_h[k]).abs() < 1e-15);
            assert!((f.e[k].du[1] - g.e_s[k]).abs() < 1e-15);
            assert!((f.e_h[k].du[0] - g.e_hh[k]).abs() < 1e-15);
            assert!((f.e_h[k].du[1] - g.e_hs[k]).abs() < 1e-15);
            assert!((f.e_s[k].du[1] - g.e_ss[k]).abs() < 1e-15);
        }
    }
}
