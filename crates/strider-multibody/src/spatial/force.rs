use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Vector3, Vector6};

use super::Motion;

/// A spatial force vector (wrench, or spatial momentum).
///
/// **Convention.** A `Force` is expressed in some frame `F`, stated by whoever
/// holds it: `linear` is the resultant force in `F`'s axes and `angular` is
/// the torque (moment) about the origin of `F`, in `F`'s axes. Flattened to a
/// 6-vector it is `[linear; angular]` (Pinocchio order). The power delivered
/// to a twist `m` expressed in the same frame is `m.dot(&f)`.
///
/// ```
/// use strider_multibody::{Force, Motion};
/// use nalgebra::Vector3;
/// let f = Force::new(Vector3::new(0.0, 0.0, 2.0), Vector3::zeros());
/// let m = Motion::new(Vector3::new(0.0, 0.0, 3.0), Vector3::zeros());
/// assert_eq!(f.dot(&m), 6.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Resultant force (N).
    pub linear: Vector3<f64>,
    /// Torque about the frame origin (N·m).
    pub angular: Vector3<f64>,
}

impl Force {
    /// A wrench from its force and torque.
    #[inline]
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// The zero wrench.
    #[inline]
    pub fn zero() -> Self {
        Self {
            linear: Vector3::zeros(),
            angular: Vector3::zeros(),
        }
    }

    /// A wrench from a 6-vector `[force; torque]`.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            linear: Vector3::new(v[0], v[1], v[2]),
            angular: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// The 6-vector `[force; torque]`.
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

    /// Power `f · m` (W), both in the same frame.
    #[inline]
    pub fn dot(&self, m: &Motion) -> f64 {
        m.dot(self)
    }

    /// True when every component differs from `other`'s by at most `tol`.
    pub fn is_approx(&self, other: &Force, tol: f64) -> bool {
        (self.linear - other.linear).amax() <= tol && (self.angular - other.angular).amax() <= tol
    }
}

impl Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force::new(self.linear + o.linear, self.angular + o.angular)
    }
}

impl AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

impl Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force::new(self.linear - o.linear, self.angular - o.angular)
    }
}

impl SubAssign for Force {
    #[inline]
    fn sub_assign(&mut self, o: Force) {
        self.linear -= o.linear;
        self.angular -= o.angular;
    }
}

impl Neg for Force {
    type Output = Force;
    #[inline]
    fn neg(self) -> Force {
        Force::new(-self.linear, -self.angular)
    }
}

impl Mul<f64> for Force {
    type Output = Force;
    #[inline]
    fn mul(self, s: f64) -> Force {
        Force::new(self.linear * s, self.angular * s)
    }
}
