//! The floor's force laws: Hunt–Crossley normal force, Stribeck/Coulomb/viscous friction and
//! torsional friction (van Oort 2005, §2.3.2; defaults from the project's model note).

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// A floor or geometry parameter outside its accepted range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloorParamsError {
    /// The named value is out of range; `detail` gives the value and the accepted range.
    #[error("{name}: {detail}")]
    OutOfRange {
        /// Which parameter.
        name: &'static str,
        /// The value and the accepted range.
        detail: String,
    },
}

/// Parameters of the compliant floor.
///
/// - Normal (Hunt–Crossley): `F_N = k d^n + lambda d^n d_dot` for penetration `d > 0`,
///   clamped at `>= 0` (the floor never pulls).
/// - Friction on the slip speed `s = |v|`, directed against the slip velocity `v`:
///   `F = F_N ((mu_c + (mu_st - mu_c) exp(-(s/v_st)^2)) tanh(s/v_sl) + mu_v s)`.
///   The `tanh` replaces the sign function: below `v_sl` the law is a steep damper
///   (`~ mu_st F_N / v_sl`), so nothing truly sticks and a loaded foot creeps.
/// - Torsion about the normal: the same law on `r_t * spin`, times `r_t`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FloorParams {
    /// Which floor model acts ([`crate::FloorModel`]); the laws below are the compliant
    /// floor's, and the hybrid floor's friction.
    pub model: crate::FloorModel,
    /// Rigid and hybrid floors: time constant (s) of the critically damped correction that
    /// pulls a drifting constraint back (`h'' = -2 h'/tau - h/tau^2`, slip `w' = -w/tau`).
    /// The state is also projected onto the constraints at every event.
    pub constraint_time: f64,
    /// Stiffness `k` (N/m^n).
    pub k: f64,
    /// Hunt–Crossley damping `lambda` (N s/m^(n+1)).
    pub lambda: f64,
    /// Exponent `n` (1 = linear spring with penetration-proportional damping).
    pub n: f64,
    /// Static (Stribeck peak) friction coefficient `mu_st`.
    pub mu_st: f64,
    /// Coulomb (sliding) friction coefficient `mu_c`.
    pub mu_c: f64,
    /// Viscous friction coefficient `mu_v` (s/m), multiplied by `F_N`.
    pub mu_v: f64,
    /// Stribeck velocity `v_st` (m/s).
    pub v_st: f64,
    /// Smoothing velocity of the `tanh` (m/s).
    pub v_sl: f64,
    /// Torsional friction radius `r_t` (m).
    pub r_t: f64,
}

impl Default for FloorParams {
    fn default() -> Self {
        FloorParams {
            model: crate::FloorModel::Compliant,
            constraint_time: 2e-3,
            k: 1e4,
            lambda: 3e4,
            n: 1.0,
            mu_st: 0.8,
            mu_c: 0.6,
            mu_v: 0.05,
            v_st: 0.01,
            v_sl: 1e-3,
            r_t: 0.02,
        }
    }
}

impl FloorParams {
    /// Checks every parameter; the error names the first bad one with its accepted range.
    pub fn validate(&self) -> Result<(), FloorParamsError> {
        let checks: [(&'static str, f64, bool, &str); 10] = [
            (
                "floor.constraint_time",
                self.constraint_time,
                self.constraint_time >= 1e-6 && self.constraint_time <= 1.0,
                "in [1e-6, 1] s",
            ),
            ("floor.k", self.k, self.k > 0.0, "> 0 N/m^n"),
            ("floor.lambda", self.lambda, self.lambda >= 0.0, ">= 0"),
            (
                "floor.n",
                self.n,
                self.n >= 1.0,
                ">= 1 (n < 1 has an infinite stiffness at first touch)",
            ),
            ("floor.mu_st", self.mu_st, self.mu_st >= 0.0, ">= 0"),
            ("floor.mu_c", self.mu_c, self.mu_c >= 0.0, ">= 0"),
            ("floor.mu_v", self.mu_v, self.mu_v >= 0.0, ">= 0 s/m"),
            ("floor.v_st", self.v_st, self.v_st > 0.0, "> 0 m/s"),
            ("floor.v_sl", self.v_sl, self.v_sl > 0.0, "> 0 m/s"),
            ("floor.r_t", self.r_t, self.r_t >= 0.0, ">= 0 m"),
        ];
        for (name, value, ok, range) in checks {
            if !(value.is_finite() && ok) {
                return Err(FloorParamsError::OutOfRange {
                    name,
                    detail: format!("{value}; accepted: finite and {range}"),
                });
            }
        }
        Ok(())
    }

    /// Hunt–Crossley normal force (N) at penetration `d` (m) and rate `d_dot` (m/s).
    pub fn normal_force(&self, d: f64, d_dot: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let dn = if self.n == 1.0 { d } else { d.powf(self.n) };
        (dn * (self.k + self.lambda * d_dot)).max(0.0)
    }

    /// Friction coefficient times the smoothed sign, for a signed slip `s` (m/s): the
    /// bracket of the law, odd in `s`.
    pub fn friction_coefficient(&self, s: f64) -> f64 {
        let a = s.abs();
        let stribeck = self.mu_c + (self.mu_st - self.mu_c) * (-(a / self.v_st).powi(2)).exp();
        stribeck * (s / self.v_sl).tanh() + self.mu_v * s
    }

    /// Friction force (N, world x-y) on the foot for normal force `normal` and slip velocity
    /// `slip`: magnitude from the law on `|slip|`, direction `-slip/|slip|`.
    pub fn friction_force(&self, normal: f64, slip: &Vector2<f64>) -> Vector2<f64> {
        let s = slip.norm();
        if s == 0.0 {
            return Vector2::zeros();
        }
        // coefficient(s)/s is finite as s -> 0 (tanh(s/v_sl)/s -> 1/v_sl), so this is smooth.
        -slip * (normal * self.friction_coefficient(s) / s)
    }

    /// Torsional friction torque (N m, about +z) for normal force `normal` and spin `spin`
    /// (rad/s about +z): `-r_t * F_N * coefficient(r_t * spin)`.
    pub fn torsion_torque(&self, normal: f64, spin: f64) -> f64 {
        -self.r_t * normal * self.friction_coefficient(self.r_t * spin)
    }

    /// Static penetration (m) under a steady load `weight` (N): `(weight/k)^(1/n)`.
    pub fn static_penetration(&self, weight: f64) -> f64 {
        (weight / self.k).powf(1.0 / self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_limits() {
        let p = FloorParams::default();
        // Far above v_st and v_sl: Coulomb plus viscous.
        let s = 0.5;
        assert!((p.friction_coefficient(s) - (p.mu_c + p.mu_v * s)).abs() < 1e-12);
        // Odd in s.
        for s in [1e-4, 3e-3, 0.02, 0.3] {
            assert_eq!(p.friction_coefficient(-s), -p.friction_coefficient(s));
        }
        // The Stribeck peak: at a few v_sl but well below v_st the coefficient is near mu_st.
        let c = p.friction_coefficient(4e-3);
        assert!(c > 0.75 && c < p.mu_st + 1e-3, "{c}");
        // Slope at zero: mu_st / v_sl + mu_v.
        let h = 1e-9;
        let slope = p.friction_coefficient(h) / h;
        assert!((slope - (p.mu_st / p.v_sl + p.mu_v)).abs() / slope < 1e-6);
    }

    #[test]
    fn friction_opposes_slip_and_scales_with_normal_force() {
        let p = FloorParams::default();
        let v = Vector2::new(0.3, -0.4);
        let f = p.friction_force(20.0, &v);
        assert!(f.dot(&v) < 0.0);
        assert!((f.normalize() + v.normalize()).norm() < 1e-14);
        let f2 = p.friction_force(40.0, &v);
        assert!((f2 - 2.0 * f).norm() < 1e-12);
        assert!(p.torsion_torque(10.0, 2.0) < 0.0);
    }

    #[test]
    fn hunt_crossley_never_pulls_and_vanishes_at_first_touch() {
        let p = FloorParams::default();
        assert_eq!(p.normal_force(-1e-3, 1.0), 0.0);
        assert_eq!(p.normal_force(0.0, 10.0), 0.0);
        // Pulling out fast enough would give a negative force: clamped.
        assert_eq!(p.normal_force(1e-3, -1.0), 0.0);
        assert!((p.normal_force(1e-3, 0.0) - 10.0).abs() < 1e-12);
        assert!((p.static_penetration(33.35) - 3.335e-3).abs() < 1e-15);
    }

    #[test]
    fn validation_names_the_value() {
        let p = FloorParams {
            v_sl: -1.0,
            ..Default::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("floor.v_sl") && e.contains("-1"), "{e}");
        assert!(FloorParams::default().validate().is_ok());
    }
}
