use std::ops::{Add, AddAssign, Mul};

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};

use super::{skew, Force, Motion, SE3};
use crate::ModelError;

/// The inertia of a rigid body (or of a rigid set of bodies).
///
/// **Convention.** An `Inertia` is expressed in some frame `F` (for a body of
/// a [`crate::Model`]: that body's frame): `mass` (kg), `lever` = position of
/// the centre of mass in `F` (m), `rotational` = the 3×3 rotational inertia
/// about the centre of mass, in `F`'s axes (kg·m²). `inertia * twist` (twist
/// in `F`) is the spatial momentum in `F` (linear momentum, angular momentum
/// about `F`'s origin); [`Inertia::to_matrix`] is the 6×6 matrix of that map
/// on `[linear; angular]` vectors:
/// `[m I, -m [c]×; m [c]×, I_c - m [c]×[c]×]`.
///
/// ```
/// use strider_multibody::{Inertia, Motion, SE3};
/// use nalgebra::Vector3;
/// let i = Inertia::from_box(2.0, 0.1, 0.2, 0.3).unwrap()
///     .transform(&SE3::from_translation(Vector3::new(0.0, 0.0, -0.5)));
/// let v = Motion::new(Vector3::new(0.1, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0));
/// let h = i * v;
/// assert!((h.to_vector() - i.to_matrix() * v.to_vector()).amax() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the frame of expression (m).
    pub lever: Vector3<f64>,
    /// Rotational inertia about the centre of mass, frame axes (kg·m²).
    pub rotational: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// An inertia from its parts, checked by [`Inertia::validate`].
    pub fn new(
        mass: f64,
        lever: Vector3<f64>,
        rotational: Matrix3<f64>,
    ) -> Result<Self, ModelError> {
        let i = Self {
            mass,
            lever,
            rotational,
        };
        i.validate()?;
        Ok(i)
    }

    /// The zero inertia (mass 0; useful as the neutral element of `+`, not
    /// accepted for a body).
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            lever: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// A point mass `mass` at `position`.
    pub fn point_mass(mass: f64, position: Vector3<f64>) -> Result<Self, ModelError> {
        Self::new(mass, position, Matrix3::zeros())
    }

    /// A solid box of side lengths `lx, ly, lz` (m) centred at the origin,
    /// edges along the axes.
    pub fn from_box(mass: f64, lx: f64, ly: f64, lz: f64) -> Result<Self, ModelError> {
        let k = mass / 12.0;
        let (x2, y2, z2) = (lx * lx, ly * ly, lz * lz);
        Self::new(
            mass,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(k * (y2 + z2), k * (x2 + z2), k * (x2 + y2))),
        )
    }

    /// A solid ellipsoid of semi-axes `a, b, c` (m) along x, y, z, centred at the origin.
    pub fn from_ellipsoid(mass: f64, a: f64, b: f64, c: f64) -> Result<Self, ModelError> {
        let k = mass / 5.0;
        let (a2, b2, c2) = (a * a, b * b, c * c);
        Self::new(
            mass,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(k * (b2 + c2), k * (a2 + c2), k * (a2 + b2))),
        )
    }

    /// A solid cylinder of `radius` and `length` (m) along z, centred at the
    /// origin (`radius = 0` gives a thin rod).
    pub fn from_cylinder(mass: f64, radius: f64, length: f64) -> Result<Self, ModelError> {
        let r2 = radius * radius;
        let side = mass * (3.0 * r2 + length * length) / 12.0;
        Self::new(
            mass,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(side, side, 0.5 * mass * r2)),
        )
    }

    /// Checks: mass finite and > 0; lever finite; rotational finite,
    /// symmetric (to 1e-9 of its largest entry), positive semi-definite and
    /// satisfying the triangle inequality of principal moments (both to 1e-9
    /// of the largest moment).
    pub fn validate(&self) -> Result<(), ModelError> {
        self.validate_named("")
    }

    pub(crate) fn validate_named(&self, body: &str) -> Result<(), ModelError> {
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return Err(ModelError::InvalidMass {
                body: body.to_string(),
                mass: self.mass,
            });
        }
        let bad = |reason: String| ModelError::InvalidInertia {
            body: body.to_string(),
            reason,
        };
        if self.lever.iter().any(|x| !x.is_finite()) {
            return Err(bad(format!(
                "centre of mass {:?} is not finite",
                self.lever.as_slice()
            )));
        }
        let r = &self.rotational;
        if r.iter().any(|x| !x.is_finite()) {
            return Err(bad(format!(
                "rotational inertia {:?} has a non-finite entry",
                r.as_slice()
            )));
        }
        let scale = r.amax();
        let asym = (r - r.transpose()).amax();
        if asym > 1e-9 * scale {
            return Err(bad(format!(
                "rotational inertia is not symmetric: max|I - I^T| = {asym:e} (accepted <= 1e-9 * {scale:e})"
            )));
        }
        let sym = (r + r.transpose()) * 0.5;
        let mut ev: [f64; 3] = SymmetricEigen::new(sym).eigenvalues.into();
        ev.sort_by(|a, b| a.total_cmp(b));
        let tol = 1e-9 * scale;
        if ev[0] < -tol {
            return Err(bad(format!(
                "rotational inertia is not positive semi-definite: principal moments {ev:?} kg m^2 (accepted: all >= 0)"
            )));
        }
        if ev[2] > ev[0] + ev[1] + tol {
            return Err(bad(format!(
                "principal moments {ev:?} kg m^2 violate the triangle inequality I3 <= I1 + I2 (no physical body has them)"
            )));
        }
        Ok(())
    }

    /// The 6×6 spatial inertia matrix on `[linear; angular]` vectors.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let c = skew(&self.lever);
        let mc = c * m;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::from_diagonal_element(m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mc));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&mc);
        // I_c - m [c]×[c]× = I_c + m (|c|² I - c cᵀ)
        let l = &self.lever;
        let mut rot = self.rotational;
        let ml = l * m;
        let mcc = ml.dot(l);
        for r in 0..3 {
            for k in 0..3 {
                rot[(r, k)] -= ml[r] * l[k];
            }
            rot[(r, r)] += mcc;
        }
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
        out
    }

    /// Rotational inertia about the frame origin, `I_c - m [c]×[c]×` (kg·m²).
    pub fn rotational_about_origin(&self) -> Matrix3<f64> {
        let c = skew(&self.lever);
        self.rotational - c * c * self.mass
    }

    /// The same inertia expressed in frame `a`, given `a_m_b` where `self`
    /// is expressed in `b`: `lever_a = a_m_b.act_point(lever_b)`,
    /// `rotational_a = R rotational_b R^T`.
    #[inline]
    pub fn transform(&self, a_m_b: &SE3) -> Inertia {
        let r = &a_m_b.rotation;
        Inertia {
            mass: self.mass,
            lever: a_m_b.act_point(&self.lever),
            rotational: r * self.rotational * r.transpose(),
        }
    }

    /// Kinetic energy `½ v · (I v)` (J) of the body moving with twist `v`
    /// (same frame as `self`).
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&(*self * *v))
    }
}

impl Mul<Motion> for Inertia {
    type Output = Force;
    /// Spatial momentum `h = I v`: `f = m (v - c × ω)`, `n = I_c ω + c × f`.
    #[inline]
    fn mul(self, v: Motion) -> Force {
        let linear = (v.linear - self.lever.cross(&v.angular)) * self.mass;
        Force {
            linear,
            angular: self.rotational * v.angular + self.lever.cross(&linear),
        }
    }
}

impl Mul<&Motion> for &Inertia {
    type Output = Force;
    #[inline]
    fn mul(self, v: &Motion) -> Force {
        *self * *v
    }
}

impl Add for Inertia {
    type Output = Inertia;
    /// The inertia of the rigid union of two bodies (both in the same frame).
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia {
                mass: m,
                lever: Vector3::zeros(),
                rotational: self.rotational + o.rotational,
            };
        }
        let c = (self.lever * self.mass + o.lever * o.mass) / m;
        // Parallel-axis terms: m_k (|d|² I - d d^T) with d = c_k - c, summed;
        // for two bodies this equals (m1 m2 / m) (|δ|² I - δ δ^T), δ = c1 - c2.
        let d = self.lever - o.lever;
        let k = self.mass * o.mass / m;
        let dd = d.norm_squared();
        let mut rot = self.rotational + o.rotational;
        let kd = d * k;
        for r in 0..3 {
            for col in 0..3 {
                rot[(r, col)] -= kd[r] * d[col];
            }
            rot[(r, r)] += k * dd;
        }
        Inertia {
            mass: m,
            lever: c,
            rotational: rot,
        }
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        *self = *self + o;
    }
}
