use std::ops::Mul;

use nalgebra::{Matrix3, Matrix4, Matrix6, Unit, Vector3};

use super::{skew, Force, Motion};

/// A rigid transform (element of SE(3)), read as a pose.
///
/// **Convention.** A value named `a_m_b` (Pinocchio's `aMb`) is the pose of
/// frame `b` expressed in frame `a`: `rotation` is `aRb` (columns = `b`'s axes
/// in `a`'s coordinates) and `translation` is the position of `b`'s origin in
/// `a`. A point maps as `p_a = R p_b + t` ([`SE3::act_point`]). Composition
/// `a_m_b * b_m_c == a_m_c`. [`SE3::act_motion`] / [`SE3::act_force`] map a
/// twist / wrench expressed in `b` to the same twist / wrench expressed in `a`
/// (the adjoint `X` and the co-adjoint `X* = X^{-T}`); the `inv_act_*`
/// methods map from `a` to `b`.
///
/// ```
/// use strider_multibody::{Motion, SE3};
/// use nalgebra::{Unit, Vector3};
/// let a_m_b = SE3::from_axis_angle(&Vector3::z_axis(), 0.3) * SE3::from_translation(Vector3::new(1.0, 0.0, 0.0));
/// let b_m_c = SE3::from_axis_angle(&Vector3::x_axis(), -1.1);
/// let m = Motion::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(-0.4, 0.5, 0.6));
/// let lhs = (a_m_b * b_m_c).act_motion(&m);
/// let rhs = a_m_b.act_motion(&b_m_c.act_motion(&m));
/// assert!(lhs.is_approx(&rhs, 1e-14));
/// // X* == X^{-T} as matrices
/// let x = a_m_b.action_matrix();
/// let xs = a_m_b.dual_action_matrix();
/// assert!((xs - x.try_inverse().unwrap().transpose()).amax() < 1e-14);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SE3 {
    /// Rotation `aRb` (orthonormal, det +1).
    pub rotation: Matrix3<f64>,
    /// Position of `b`'s origin in `a` (m).
    pub translation: Vector3<f64>,
}

impl Default for SE3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl SE3 {
    /// A transform from its rotation and translation (not checked; see
    /// [`crate::ModelBuilder::add_body`] for where it is).
    #[inline]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The identity.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation,
        }
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rotation: Matrix3<f64>) -> Self {
        Self {
            rotation,
            translation: Vector3::zeros(),
        }
    }

    /// A pure rotation by `angle` (rad, right-handed) about the unit `axis`.
    #[inline]
    pub fn from_axis_angle(axis: &Unit<Vector3<f64>>, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Self::from_rotation(axis_rotation(axis, s, c))
    }

    /// The inverse `b_m_a` of `a_m_b`.
    #[inline]
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// `p_a = R p_b + t`.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// `p_b = R^T (p_a - t)`.
    #[inline]
    pub fn inv_act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(&(p - self.translation))
    }

    /// Twist in `b` → same twist in `a` (adjoint): `ω_a = R ω_b`,
    /// `v_a = R v_b + t × ω_a`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// Twist in `a` → same twist in `b`: `ω_b = R^T ω_a`,
    /// `v_b = R^T (v_a - t × ω_a)`.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self
                .rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            angular: self.rotation.tr_mul(&m.angular),
        }
    }

    /// Wrench in `b` → same wrench in `a` (co-adjoint): `f_a = R f_b`,
    /// `n_a = R n_b + t × f_a`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }

    /// Wrench in `a` → same wrench in `b`: `f_b = R^T f_a`,
    /// `n_b = R^T (n_a - t × f_a)`.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        Force {
            linear: self.rotation.tr_mul(&f.linear),
            angular: self
                .rotation
                .tr_mul(&(f.angular - self.translation.cross(&f.linear))),
        }
    }

    /// The 4×4 homogeneous matrix `[R t; 0 1]`.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut h = Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        h
    }

    /// The 6×6 motion action matrix `X = [R [t]×R; 0 R]` acting on
    /// `[linear; angular]`, so that `X * m.to_vector() == act_motion(m).to_vector()`.
    pub fn action_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&self.translation) * self.rotation));
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x
    }

    /// The 6×6 force action matrix `X* = [R 0; [t]×R R] = X^{-T}`.
    pub fn dual_action_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.translation) * self.rotation));
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x
    }

    /// True when rotation and translation entries differ from `other`'s by at most `tol`.
    pub fn is_approx(&self, other: &SE3, tol: f64) -> bool {
        (self.rotation - other.rotation).amax() <= tol
            && (self.translation - other.translation).amax() <= tol
    }

    /// Why this is not a proper rigid transform, if it is not (tolerance
    /// `1e-9` on `R^T R - I` and on `det R - 1`).
    pub(crate) fn rigidity_error(&self) -> Option<String> {
        if self
            .rotation
            .iter()
            .chain(self.translation.iter())
            .any(|x| !x.is_finite())
        {
            return Some(format!(
                "non-finite entry in rotation {:?} or translation {:?}",
                self.rotation.as_slice(),
                self.translation.as_slice()
            ));
        }
        let orth = (self.rotation.tr_mul(&self.rotation) - Matrix3::identity()).amax();
        let det = self.rotation.determinant();
        if orth > 1e-9 || (det - 1.0).abs() > 1e-9 {
            return Some(format!(
                "rotation is not a proper rotation: max|R^T R - I| = {orth:e}, det R = {det} (expected <= 1e-9 and 1 +- 1e-9)"
            ));
        }
        None
    }
}

impl Mul for SE3 {
    type Output = SE3;
    /// `a_m_b * b_m_c = a_m_c`.
    #[inline]
    fn mul(self, o: SE3) -> SE3 {
        SE3 {
            rotation: self.rotation * o.rotation,
            translation: self.rotation * o.translation + self.translation,
        }
    }
}

impl Mul<&SE3> for &SE3 {
    type Output = SE3;
    #[inline]
    fn mul(self, o: &SE3) -> SE3 {
        *self * *o
    }
}

/// Rotation by the angle with sine `s` and cosine `c` about the unit `axis`
/// (Rodrigues: `R = c I + s [a]× + (1 - c) a a^T`).
#[inline]
pub(crate) fn axis_rotation(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let (x, y, z) = (axis.x, axis.y, axis.z);
    let k = 1.0 - c;
    let (xk, yk, zk) = (x * k, y * k, z * k);
    let (xs, ys, zs) = (x * s, y * s, z * s);
    Matrix3::new(
        c + x * xk,
        y * xk - zs,
        z * xk + ys,
        x * yk + zs,
        c + y * yk,
        z * yk - xs,
        x * zk - ys,
        y * zk + xs,
        c + z * zk,
    )
}
