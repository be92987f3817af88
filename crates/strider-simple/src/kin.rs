//! Small kinematic helpers over [`Real`] shared by the variants: 3-vectors, the stance leg's
//! unit vector and its derivatives, the swing leg's direction, and the virtual-work equations
//! of a few point masses on the two stance-leg angles.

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

pub(crate) fn cst3<T: Real>(v: [f64; 3]) -> V3<T> {
    [T::cst(v[0]), T::cst(v[1]), T::cst(v[2])]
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
/// -cos a2 cos a1)`, with its first and second partial derivatives.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SwingDir<T> {
    pub d: V3<T>,
    pub d_1: V3<T>,
    pub d_2: V3<T>,
    pub d_11: V3<T>,
    pub d_12: V3<T>,
    pub d_22: V3<T>,
}

pub(crate) fn swing_dir<T: Real>(a1: T, a2: T) -> SwingDir<T> {
    let (s1, c1) = a1.sin_cos();
    let (s2, c2) = a2.sin_cos();
    let z = T::cst(0.0);
    SwingDir {
        d: [-(c2 * s1), -s2, -(c2 * c1)],
        d_1: [-(c2 * c1), z, c2 * s1],
        d_2: [s2 * s1, -c2, s2 * c1],
        d_11: [c2 * s1, z, c2 * c1],
        d_12: [s2 * c1, z, -(s2 * s1)],
        d_22: [c2 * s1, s2, c2 * c1],
    }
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

/// A value with its first and second derivatives in one scalar parameter (second-order
/// forward mode over any [`Real`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Jet2<T> {
    pub v: T,
    pub d: T,
    pub dd: T,
}

impl<T: Real> Jet2<T> {
    fn var(v: T) -> Self {
        Jet2 {
            v,
            d: T::cst(1.0),
            dd: T::cst(0.0),
        }
    }
    fn cst(v: f64) -> Self {
        Jet2 {
            v: T::cst(v),
            d: T::cst(0.0),
            dd: T::cst(0.0),
        }
    }
    fn add(self, o: Self) -> Self {
        Jet2 {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
    fn sub(self, o: Self) -> Self {
        Jet2 {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
    fn neg(self) -> Self {
        Jet2 {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        let qd = (self.d - q * o.d) / o.v;
        let qdd = (self.dd - qd * o.d * 2.0 - q * o.dd) / o.v;
        Jet2 { v: q, d: qd, dd: qdd }
    }
    fn exp(self) -> Self {
        let e = self.v.exp();
        Jet2 {
            v: e,
            d: e * self.d,
            dd: e * (self.dd + self.d * self.d),
        }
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

/// The quintic Hermite blend on `[0, 1]` with zero second derivatives at both ends: the value
/// and first two derivatives in `tau` of `p0 h00 + m0 h10 + p1 h01 + m1 h11`.
pub(crate) fn hermite5<T: Real>(tau: T, p0: T, m0: T, p1: T, m1: T) -> [T; 3] {
    let t2 = tau * tau;
    let t3 = t2 * tau;
    let t4 = t3 * tau;
    let t5 = t4 * tau;
    let h01 = t3 * 10.0 - t4 * 15.0 + t5 * 6.0;
    let h01d = t2 * 30.0 - t3 * 60.0 + t4 * 30.0;
    let h01dd = tau * 60.0 - t2 * 180.0 + t3 * 120.0;
    let h10 = tau - t3 * 6.0 + t4 * 8.0 - t5 * 3.0;
    let h10d = -(t2 * 18.0) + t3 * 32.0 - t4 * 15.0 + 1.0;
    let h10dd = -(tau * 36.0) + t2 * 96.0 - t3 * 60.0;
    let h11 = -(t3 * 4.0) + t4 * 7.0 - t5 * 3.0;
    let h11d = -(t2 * 12.0) + t3 * 28.0 - t4 * 15.0;
    let h11dd = -(tau * 24.0) + t2 * 84.0 - t3 * 60.0;
    // h00 = 1 - h01.
    [
        p0 + (p1 - p0) * h01 + m0 * h10 + m1 * h11,
        (p1 - p0) * h01d + m0 * h10d + m1 * h11d,
        (p1 - p0) * h01dd + m0 * h10dd + m1 * h11dd,
    ]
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
            assert!((d[0].du[0] - f[1]).abs() < 1e-12 * (1.0 + f[1].abs()), "{t}");
            assert!((d[1].du[0] - f[2]).abs() < 1e-11 * (1.0 + f[2].abs()), "{t}");
        }
        assert!((smooth_step(0.5)[0] - 0.5).abs() < 1e-15);
        for t in [1e-3, 1.0 - 1e-3] {
            let f = smooth_step(t);
            assert!(f[1].abs() < 1e-200 && f[2].abs() < 1e-200, "{f:?}");
        }
    }

    /// The blend hits its end values and slopes, with zero curvature there, and its
    /// derivatives agree with dual numbers.
    #[test]
    fn hermite5_ends_and_derivatives() {
        let (p0, m0, p1, m1) = (0.3, -0.2, -0.7, 0.4);
        let at = |t: f64| hermite5(t, p0, m0, p1, m1);
        let a = at(0.0);
        let b = at(1.0);
        assert!((a[0] - p0).abs() < 1e-15 && (a[1] - m0).abs() < 1e-15 && a[2].abs() < 1e-14);
        assert!((b[0] - p1).abs() < 1e-14 && (b[1] - m1).abs() < 1e-14 && b[2].abs() < 1e-12);
        for t in [0.13, 0.5, 0.91] {
            let d = hermite5(
                Dual::<1>::var(t, 0),
                Dual::<1>::cst(p0),
                Dual::<1>::cst(m0),
                Dual::<1>::cst(p1),
                Dual::<1>::cst(m1),
            );
            assert!((d[0].du[0] - at(t)[1]).abs() < 1e-13);
            assert!((d[1].du[0] - at(t)[2]).abs() < 1e-12);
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
        let d = swing_dir(Dual::<2>::var(h, 0), Dual::<2>::var(s, 1));
        let e = swing_dir(h, s);
        for k in 0..3 {
            assert!((d.d[k].du[0] - e.d_1[k]).abs() < 1e-15);
            assert!((d.d[k].du[1] - e.d_2[k]).abs() < 1e-15);
            assert!((d.d_1[k].du[0] - e.d_11[k]).abs() < 1e-15);
            assert!((d.d_1[k].du[1] - e.d_12[k]).abs() < 1e-15);
            assert!((d.d_2[k].du[1] - e.d_22[k]).abs() < 1e-15);
        }
    }
}
