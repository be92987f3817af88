//! Test and benchmark problems (shared with benches/stiff.rs through `#[path]`).
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use strider_stiff::StiffSystem;

pub const G: f64 = 9.81;
/// Hunt–Crossley stiffness (N/m) and dissipation (N s/m²).
pub const K: f64 = 1e4;
pub const LAMBDA: f64 = 3e4;
pub const MU_ST: f64 = 0.8;
pub const MU_C: f64 = 0.6;
pub const MU_V: f64 = 0.05;
pub const V_ST: f64 = 0.01;
pub const V_SL: f64 = 1e-3;

/// A right-hand side on plain slices, shared by the `StiffSystem` impls and the adapters
/// for other crates' solvers (so both evaluate the very same code).
pub trait SliceRhs {
    fn eval(&self, y: &[f64], dy: &mut [f64]);
}

/// Hunt–Crossley normal force for penetration `d` (> 0 in contact) and its rate.
pub fn normal_force(d: f64, d_dot: f64) -> f64 {
    if d <= 0.0 {
        0.0
    } else {
        (K * d + LAMBDA * d * d_dot).max(0.0)
    }
}

/// Friction coefficient function φ(s)/s for slip speed s ≥ 0, where the friction force
/// is −F_N·(φ(s)/s)·v_s and φ(s) = μ(s) tanh(s/v_sl) + μ_v s (smooth at s = 0).
pub fn phi_over_s(s: f64) -> f64 {
    let mu = MU_C + (MU_ST - MU_C) * (-(s / V_ST).powi(2)).exp();
    let x = s / V_SL;
    let tanh_over_s = if x < 1e-6 {
        (1.0 - x * x / 3.0) / V_SL
    } else {
        x.tanh() / s
    };
    mu * tanh_over_s + MU_V
}

/// φ(s) itself (the 1-D law: m v' = −F_N φ(v)).
pub fn phi(s: f64) -> f64 {
    s * phi_over_s(s)
}

/// 2×2 derivative ∂(−(φ(s)/s) v)/∂v (without the F_N factor), by central differences
/// of the scalar function (cheap, smooth).
fn friction_dv(vx: f64, vy: f64) -> [[f64; 2]; 2] {
    let s = (vx * vx + vy * vy).sqrt();
    let p = phi_over_s(s);
    let ds = 1e-7 * V_SL;
    let dp = (phi_over_s(s + ds) - phi_over_s((s - ds).max(0.0))) / (s + ds - (s - ds).max(0.0));
    // d/dv (p(s) v) = p I + p'(s) v vᵀ / s
    let q = if s > 0.0 { dp / s } else { 0.0 };
    [
        [-(p + q * vx * vx), -q * vx * vy],
        [-q * vx * vy, -(p + q * vy * vy)],
    ]
}

/// A 0.3 kg block on the compliant floor, pressed down by an extra load, sliding.
/// y = [x, y, z, vx, vy, vz]; z is the height of the contact point (< 0: penetration).
pub struct FrictionBlock {
    pub m: f64,
    /// Extra downward load (N).
    pub load: f64,
}

impl FrictionBlock {
    pub fn new() -> Self {
        FrictionBlock {
            m: 0.3,
            load: 3.0 * G,
        }
    }
    /// Normal force in static equilibrium.
    pub fn weight(&self) -> f64 {
        self.m * G + self.load
    }
    /// Resting on the floor at equilibrium penetration, sliding at `v0` along (0.6, 0.8).
    pub fn y0(&self, v0: f64) -> DVector<f64> {
        let d0 = self.weight() / K;
        DVector::from_vec(vec![0.0, 0.0, -d0, 0.6 * v0, 0.8 * v0, 0.0])
    }
}

impl SliceRhs for FrictionBlock {
    fn eval(&self, y: &[f64], dy: &mut [f64]) {
        let (vx, vy, vz) = (y[3], y[4], y[5]);
        let fnorm = normal_force(-y[2], -vz);
        let p = phi_over_s((vx * vx + vy * vy).sqrt());
        dy[0] = vx;
        dy[1] = vy;
        dy[2] = vz;
        dy[3] = -fnorm * p * vx / self.m;
        dy[4] = -fnorm * p * vy / self.m;
        dy[5] = (fnorm - self.m * G - self.load) / self.m;
    }
}

impl StiffSystem for FrictionBlock {
    fn dim(&self) -> usize {
        6
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.eval(y.as_slice(), dy.as_mut_slice());
    }
}

/// How the chain hands its Jacobian to the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChainJacobian {
    /// Finite differences (the integrator's default).
    FiniteDifferences,
    /// Only the stiff contact terms (normal force and friction on the feet) mapped
    /// through M⁻¹: approximate, for W-methods.
    ContactOnly,
    /// Exact: contact terms plus the springs–dampers and the energy row.
    Analytic,
}

/// A 29-dimensional stand-in for the biped: 7 point masses in a vertical plane, a
/// triangulated A-frame truss (springs–dampers between neighbours, second neighbours and
/// two cross bars), the two
/// end masses ("feet", 0.3 kg) on the compliant floor with the friction law. State
/// y = [x_i, z_i (14); vx_i, vz_i (14); dissipated friction energy (1)].
pub struct Chain {
    pub mass: [f64; 7],
    pub rest: Vec<(usize, usize, f64)>,
    pub k_spring: f64,
    pub c_spring: f64,
    pub jac_mode: ChainJacobian,
    /// Busy-wait added to every RHS evaluation (ns), to emulate an expensive model.
    pub extra_cost_ns: u64,
}

pub const CHAIN_N: usize = 7;

/// Nominal shape: an A-frame 0.9 m tall with slightly bent legs (so that the
/// second-neighbour bars are not collinear and the truss is rigid), feet 0.3 m apart.
fn chain_nominal(i: usize) -> (f64, f64) {
    const P: [(f64, f64); CHAIN_N] = [
        (0.0, 0.0),
        (0.09, 0.3),
        (0.06, 0.6),
        (0.15, 0.9),
        (0.24, 0.6),
        (0.21, 0.3),
        (0.3, 0.0),
    ];
    P[i]
}

impl Chain {
    pub fn new(jac_mode: ChainJacobian) -> Self {
        let mut rest = Vec::new();
        for gap in [1usize, 2] {
            for i in 0..CHAIN_N - gap {
                let (xa, za) = chain_nominal(i);
                let (xb, zb) = chain_nominal(i + gap);
                rest.push((i, i + gap, ((xb - xa).powi(2) + (zb - za).powi(2)).sqrt()));
            }
        }
        // Cross bars between the legs.
        for (a, b) in [(1usize, 5usize), (2, 4)] {
            let (xa, za) = chain_nominal(a);
            let (xb, zb) = chain_nominal(b);
            rest.push((a, b, ((xb - xa).powi(2) + (zb - za).powi(2)).sqrt()));
        }
        Chain {
            mass: [0.3, 1.0, 1.0, 1.0, 1.0, 1.0, 0.3],
            rest,
            k_spring: 1e4,
            c_spring: 100.0,
            jac_mode,
            extra_cost_ns: 0,
        }
    }

    /// Standing: nominal shape at rest, feet at the static penetration, the feet
    /// slipping apart at ±0.1 m/s (the friction then sticks them within milliseconds, and
    /// the frame settles on its compliant feet).
    pub fn y0(&self) -> DVector<f64> {
        let mut y = DVector::zeros(29);
        let total: f64 = self.mass.iter().sum();
        let d0 = 0.5 * total * G / K;
        for i in 0..CHAIN_N {
            let (x, z) = chain_nominal(i);
            y[2 * i] = x;
            y[2 * i + 1] = z - d0;
        }
        y[14] = -0.1;
        y[14 + 12] = 0.1;
        y
    }

    pub fn feet(&self) -> [usize; 2] {
        [0, CHAIN_N - 1]
    }
}

impl SliceRhs for Chain {
    fn eval(&self, y: &[f64], dy: &mut [f64]) {
        let mut f = [0.0f64; 14];
        for i in 0..CHAIN_N {
            f[2 * i + 1] -= self.mass[i] * G;
        }
        for &(a, b, l0) in &self.rest {
            let dx = y[2 * b] - y[2 * a];
            let dz = y[2 * b + 1] - y[2 * a + 1];
            let len = (dx * dx + dz * dz).sqrt();
            let (ux, uz) = (dx / len, dz / len);
            let dvx = y[14 + 2 * b] - y[14 + 2 * a];
            let dvz = y[14 + 2 * b + 1] - y[14 + 2 * a + 1];
            let tension = self.k_spring * (len - l0) + self.c_spring * (dvx * ux + dvz * uz);
            f[2 * a] += tension * ux;
            f[2 * a + 1] += tension * uz;
            f[2 * b] -= tension * ux;
            f[2 * b + 1] -= tension * uz;
        }
        let mut power = 0.0;
        for i in self.feet() {
            let (z, vx, vz) = (y[2 * i + 1], y[14 + 2 * i], y[14 + 2 * i + 1]);
            let fnorm = normal_force(-z, -vz);
            let ft = -fnorm * phi_over_s(vx.abs()) * vx;
            f[2 * i] += ft;
            f[2 * i + 1] += fnorm;
            power -= ft * vx;
        }
        for i in 0..14 {
            dy[i] = y[14 + i];
            dy[14 + i] = f[i] / self.mass[i / 2];
        }
        dy[28] = power;
        if self.extra_cost_ns > 0 {
            // Emulates the cost of the biped's articulated-body dynamics (~3 µs).
            let start = std::time::Instant::now();
            while (start.elapsed().as_nanos() as u64) < self.extra_cost_ns {
                std::hint::spin_loop();
            }
        }
    }
}

impl StiffSystem for Chain {
    fn dim(&self) -> usize {
        29
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.eval(y.as_slice(), dy.as_mut_slice());
    }
    fn jacobian(
        &mut self,
        _t: f64,
        y: &DVector<f64>,
        _f: &DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> bool {
        if self.jac_mode == ChainJacobian::FiniteDifferences {
            return false;
        }
        jac.fill(0.0);
        for i in 0..14 {
            jac[(i, 14 + i)] = 1.0;
        }
        if self.jac_mode == ChainJacobian::Analytic {
            for &(a, b, l0) in &self.rest {
                let r = [y[2 * b] - y[2 * a], y[2 * b + 1] - y[2 * a + 1]];
                let w = [
                    y[14 + 2 * b] - y[14 + 2 * a],
                    y[14 + 2 * b + 1] - y[14 + 2 * a + 1],
                ];
                let len = (r[0] * r[0] + r[1] * r[1]).sqrt();
                let u = [r[0] / len, r[1] / len];
                let tension =
                    self.k_spring * (len - l0) + self.c_spring * (w[0] * u[0] + w[1] * u[1]);
                // P = I − u uᵀ; d(T u)/dr = k u uᵀ + (c/len) u (P w)ᵀ + (T/len) P; d(T u)/dw = c u uᵀ.
                let p = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 } - u[i] * u[j];
                let pw = [
                    p(0, 0) * w[0] + p(0, 1) * w[1],
                    p(1, 0) * w[0] + p(1, 1) * w[1],
                ];
                for i in 0..2 {
                    for j in 0..2 {
                        let kr = self.k_spring * u[i] * u[j]
                            + self.c_spring / len * u[i] * pw[j]
                            + tension / len * p(i, j);
                        let kw = self.c_spring * u[i] * u[j];
                        // F_a = T u (depends on r = x_b − x_a), F_b = −T u.
                        for (node, sign_f) in [(a, 1.0), (b, -1.0)] {
                            let row = 14 + 2 * node + i;
                            let m = self.mass[node];
                            for (other, sign_r) in [(b, 1.0), (a, -1.0)] {
                                jac[(row, 2 * other + j)] += sign_f * sign_r * kr / m;
                                jac[(row, 14 + 2 * other + j)] += sign_f * sign_r * kw / m;
                            }
                        }
                    }
                }
            }
        }
        for i in self.feet() {
            let (z, vx, vz) = (y[2 * i + 1], y[14 + 2 * i], y[14 + 2 * i + 1]);
            let d = -z;
            if d <= 0.0 {
                continue;
            }
            let fnorm = normal_force(d, -vz);
            if fnorm <= 0.0 {
                continue;
            }
            let m = self.mass[i];
            // ∂F_N/∂z = −(k + λ ḋ), ∂F_N/∂vz = −λ d   (d = −z, ḋ = −vz)
            let dfn_dz = -(K + LAMBDA * (-vz));
            let dfn_dvz = -LAMBDA * d;
            let (rz, cvx, cvz) = (2 * i + 1, 14 + 2 * i, 14 + 2 * i + 1);
            jac[(cvz, rz)] += dfn_dz / m;
            jac[(cvz, cvz)] += dfn_dvz / m;
            let p = phi_over_s(vx.abs());
            let dv = friction_dv(vx, 0.0)[0][0];
            jac[(cvx, cvx)] += fnorm * dv / m;
            jac[(cvx, rz)] += -p * vx * dfn_dz / m;
            jac[(cvx, cvz)] += -p * vx * dfn_dvz / m;
            if self.jac_mode == ChainJacobian::Analytic {
                // Energy row: power = F_N p(|vx|) vx².
                jac[(28, cvx)] += fnorm * (-dv * vx + p * vx);
                jac[(28, rz)] += p * vx * vx * dfn_dz;
                jac[(28, cvz)] += p * vx * vx * dfn_dvz;
            }
        }
        true
    }
}

/// Robertson's chemical kinetics (Hairer & Wanner II, §IV.1).
pub struct Robertson;

impl StiffSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[2] = 3e7 * y[1] * y[1];
        dy[1] = -dy[0] - dy[2];
    }
    fn jacobian(
        &mut self,
        _t: f64,
        y: &DVector<f64>,
        _f: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y[2];
        j[(0, 2)] = 1e4 * y[1];
        j[(2, 0)] = 0.0;
        j[(2, 1)] = 6e7 * y[1];
        j[(2, 2)] = 0.0;
        for c in 0..3 {
            j[(1, c)] = -j[(0, c)] - j[(2, c)];
        }
        true
    }
}

/// Van der Pol, y1' = y2, y2' = μ (1 − y1²) y2 − y1.
pub struct VanDerPol {
    pub mu: f64,
}

impl StiffSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy[0] = y[1];
        dy[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jacobian(
        &mut self,
        _t: f64,
        y: &DVector<f64>,
        _f: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -2.0 * self.mu * y[0] * y[1] - 1.0;
        j[(1, 1)] = self.mu * (1.0 - y[0] * y[0]);
        true
    }
}
