use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Matrix6, Vector3, Vector6};

use super::{skew, Force};

/// A spatial motion vector (twist, spatial velocity or spatial acceleration).
///
/// **Convention.** A `Motion` is always expressed in some frame `F`, stated by
/// whoever holds it: `angular` is the angular velocity ω in `F`'s axes and
/// `linear` is the velocity, in `F`'s axes, of the (possibly imaginary) point
/// of the body that coincides with the origin of `F`. Flattened to a 6-vector
/// it is `[linear; angular]` (Pinocchio order). Spatial accelerations are the
/// time derivatives of these components for a frame fixed to the body, i.e.
/// Featherstone's spatial (not classical) acceleration.
///
/// ```
/// use strider_multibody::Motion;
/// use nalgebra::Vector3;
/// let m = Motion::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0));
/// assert_eq!(m.to_vector()[0], 1.0);
/// assert_eq!(m.to_vector()[3], 4.0);
/// assert_eq!(Motion::from_vector(&m.to_vector()), m);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Linear velocity of the point at the frame origin (m/s, or m/s² for an acceleration).
    pub linear: Vector3<f64>,
    /// Angular velocity (rad/s, or rad/s² for an acceleration).
    pub angular: Vector3<f64>,
}

impl Motion {
    /// A motion from its linear and angular parts.
    #[inline]
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self {
            linear: Vector3::zeros(),
            angular: Vector3::zeros(),
        }
    }

    /// A motion from a 6-vector `[linear; angular]`.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            linear: Vector3::new(v[0], v[1], v[2]),
            angular: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// The 6-vector `[linear; angular]`.
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }

    /// Motion cross product `self × m` (Featherstone's `v×`): the rate of
    /// change of `m` (fixed in a frame moving with twist `self`) seen from a
    /// frame in which `self` is the frame's twist. Both operands in the same
    /// frame.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// Force cross product `self ×* f` (Featherstone's `v×*`, `= -(v×)^T`).
    /// Both operands in the same frame.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }

    /// The 6×6 matrix of `self ×` acting on `[linear; angular]` vectors.
    pub fn cross_motion_matrix(&self) -> Matrix6<f64> {
        let w = skew(&self.angular);
        let v = skew(&self.linear);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&v);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        m
    }

    /// The 6×6 matrix of `self ×*` acting on `[linear; angular]` force vectors.
    pub fn cross_force_matrix(&self) -> Matrix6<f64> {
        let w = skew(&self.angular);
        let v = skew(&self.linear);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&v);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        m
    }

    /// Power `self · f` (W) of a wrench on a twist, both in the same frame.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }

    /// True when every component differs from `other`'s by at most `tol`.
    pub fn is_approx(&self, other: &Motion, tol: f64) -> bool {
        (self.linear - other.linear).amax() <= tol && (self.angular - other.angular).amax() <= tol
    }
}

impl Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion::new(self.linear + o.linear, self.angular + o.angular)
    }
}

impl AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

impl Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion::new(self.linear - o.linear, self.angular - o.angular)
    }
}

impl SubAssign for Motion {
    #[inline]
    fn sub_assign(&mut self, o: Motion) {
        self.linear -= o.linear;
        self.angular -= o.angular;
    }
}

impl Neg for Motion {
    type Output = Motion;
    #[inline]
    fn neg(self) -> Motion {
        Motion::new(-self.linear, -self.angular)
    }
}

impl Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion::new(self.linear * s, self.angular * s)
    }
}
