//! Ellipsoid geometry: support points and inertia.

use nalgebra::{Matrix3, Vector3};

use crate::FloorParamsError;

/// A solid ellipsoid centred on its body frame's origin with its semi-axes along the body
/// axes: `(x/a)^2 + (y/b)^2 + (z/c)^2 <= 1` in body coordinates (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    semi_axes: Vector3<f64>,
}

impl Ellipsoid {
    /// An ellipsoid with semi-axes `a` (x), `b` (y), `c` (z), each finite and > 0 (m).
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self, FloorParamsError> {
        for (name, v) in [("a", a), ("b", b), ("c", c)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FloorParamsError::OutOfRange {
                    name: "ellipsoid semi-axis",
                    detail: format!("{name} = {v} m; accepted: finite and > 0"),
                });
            }
        }
        Ok(Ellipsoid {
            semi_axes: Vector3::new(a, b, c),
        })
    }

    /// The semi-axes (a, b, c) (m).
    pub fn semi_axes(&self) -> Vector3<f64> {
        self.semi_axes
    }

    /// The surface point furthest along the body-frame direction `u` (any length > 0):
    /// `A^2 u / sqrt(u^T A^2 u)` with `A = diag(a, b, c)`. The lowest point of a foot is the
    /// support point in direction `R^T (-e_z)`.
    pub fn support_point_body(&self, u: &Vector3<f64>) -> Vector3<f64> {
        let a2u = self
            .semi_axes
            .component_mul(&self.semi_axes)
            .component_mul(u);
        let s = u.dot(&a2u).sqrt();
        if s > 0.0 {
            a2u / s
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia of a solid ellipsoid of mass `m` about its centre, body frame:
    /// `m/5 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2)` (kg m^2).
    pub fn inertia(&self, mass: f64) -> Matrix3<f64> {
        let [a, b, c] = [self.semi_axes.x, self.semi_axes.y, self.semi_axes.z];
        Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b))
            * (mass / 5.0)
    }

    /// Radii of curvature at the bottom (the end of the z semi-axis) in the x-z and y-z
    /// planes: `a^2/c` and `b^2/c` (m). Below the centre of mass they make a rocking foot.
    pub fn sole_radii(&self) -> (f64, f64) {
        let [a, b, c] = [self.semi_axes.x, self.semi_axes.y, self.semi_axes.z];
        (a * a / c, b * b / c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn support_point_is_on_the_surface_and_maximises_the_projection() {
        let e = Ellipsoid::new(0.15, 0.075, 0.05).unwrap();
        let u = Vector3::new(0.3, -0.7, -0.6).normalize();
        let p = e.support_point_body(&u);
        let s = e.semi_axes();
        let on = (p.x / s.x).powi(2) + (p.y / s.y).powi(2) + (p.z / s.z).powi(2);
        assert!((on - 1.0).abs() < 1e-14);
        // Brute force over the surface: nothing projects further along u.
        let best = p.dot(&u);
        let n = 200;
        for i in 0..=n {
            let th = std::f64::consts::PI * i as f64 / n as f64;
            for j in 0..2 * n {
                let ph = std::f64::consts::PI * j as f64 / n as f64;
                let q = Vector3::new(
                    s.x * th.sin() * ph.cos(),
                    s.y * th.sin() * ph.sin(),
                    s.z * th.cos(),
                );
                assert!(q.dot(&u) <= best + 1e-12);
            }
        }
    }

    #[test]
    fn rejects_non_positive_semi_axes() {
        let err = Ellipsoid::new(0.1, 0.0, 0.1).unwrap_err().to_string();
        assert!(err.contains("b = 0"), "{err}");
    }
}
