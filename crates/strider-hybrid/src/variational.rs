//! Exact linearization of the stride map: variational equations along the stance phase, the
//! saltation (event-time) correction at the guard, and the reset's Jacobians — all from dual
//! numbers, so `A = dS/dx` and `B = dS/du` are exact to integration tolerance.
//!
//! With `Phi = dx(t*)/dx0` from the variational equations, `f- = f(x-)`, and the guard's
//! gradients `g_x`, `g_u`, the impact time moves as
//! `dt*/dx0 = -(g_x Phi) / (g_x f-)` and `dt*/du = -g_u / (g_x f-)`, so
//! `A = R_x (Phi + f- dt*/dx0)` and `B = R_x f- dt*/du + R_u`.
//!
//! An internal event (a jump inside the stride, [`HybridModel::internal_event_count`]) at
//! `t_i` with guard `h` and jump `R_i` updates the sensitivities the integration carries on:
//! with `dt_i/dx0 = -(h_x Phi) / (h_x f-)`, `dt_i/du = -(h_x Psi + h_u) / (h_x f-)` and
//! `f+ = f(R_i(x-))`, `Phi+ = R_i,x Phi + (R_i,x f- - f+) dt_i/dx0` and
//! `Psi+ = R_i,x Psi + R_i,u + (R_i,x f- - f+) dt_i/du` (the saltation matrix).

use nalgebra::{SMatrix, SVector};

use crate::dop853::Counters;
use crate::model::HybridModel;
use crate::real::{lift, seed, Dual};
use crate::state::{InputTangent, OdeState, Tangent};
use crate::stride::{
    fall_from_hit, integrate_until_event, stride, Fall, FallCause, Hit, Impact, StrideOptions,
};

/// The stride map and its exact first derivatives at one `(x0, u)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization<const N: usize, const M: usize> {
    /// The stride itself (from the variational integration).
    pub impact: Impact<N>,
    /// `A = dS/dx0` (N x N).
    pub a: SMatrix<f64, N, N>,
    /// `B = dS/du` (N x M).
    pub b: SMatrix<f64, N, M>,
    /// Gradient of the impact time with respect to `x0`.
    pub dt_dx0: SVector<f64, N>,
    /// Gradient of the impact time with respect to `u`.
    pub dt_du: SVector<f64, M>,
    /// Flow sensitivity `dx(t*)/dx0` at the (fixed) impact time, before the impact's
    /// saltation term (internal events' saltation included).
    pub phi: SMatrix<f64, N, N>,
}

/// Why a linearization failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinearizeError<const N: usize, F> {
    /// The stride itself did not end in an impact.
    Fell(Fall<N, F>),
    /// The guard is crossed tangentially (`g_x . f = 0`): the impact time is not differentiable.
    Grazing {
        /// `g_x . f` at impact.
        rate: f64,
    },
}

/// `A`, `B` and the impact-time gradients of the stride map at `(x0, u)`, exactly, by
/// variational equations with the saltation correction. When the flow depends on the input
/// ([`HybridModel::flow_uses_input`]) the input sensitivity `Psi = dx(t)/du`, with
/// `Psi' = f_x Psi + f_u`, rides along too: `dt*/du = -(g_x Psi + g_u) / (g_x f-)` and
/// `B = R_x (Psi + f- dt*/du) + R_u`. A model with internal events always carries `Psi`
/// (their jumps may depend on the input), with the saltation correction at each.
pub fn linearize<Mo, const N: usize, const M: usize>(
    model: &Mo,
    x0: &[f64; N],
    u: &[f64; M],
    opts: &StrideOptions,
) -> Result<Linearization<N, M>, LinearizeError<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    let mut counters = Counters::default();
    // The integration to the impact, for either tangent state, through the internal events
    // (`jump` applies one to the tangent state).
    fn run_to_event<Mo, S, F, J, const N: usize, const M: usize>(
        model: &Mo,
        f: &mut F,
        s0: S,
        u: &[f64; M],
        opts: &StrideOptions,
        counters: &mut Counters,
        jump: J,
    ) -> Result<(f64, S), LinearizeError<N, Mo::Fall>>
    where
        Mo: HybridModel<N, M>,
        S: crate::stride::HasState<N>,
        F: FnMut(&S) -> S,
        J: Fn(usize, &S) -> Result<S, LinearizeError<N, Mo::Fall>>,
    {
        let (mut s, mut t0) = (s0, 0.0);
        let hit = loop {
            match integrate_until_event(model, f, s, u, opts, t0, None, counters) {
                Hit::Internal { index, t, s: sm } => {
                    s = jump(index, &sm)?;
                    t0 = t;
                }
                hit => break hit,
            }
        };
        if let Some(fall) = fall_from_hit(model, &hit) {
            return Err(LinearizeError::Fell(fall));
        }
        let Hit::Event { t, s, .. } = hit else {
            unreachable!()
        };
        Ok((t, s))
    }
    let (t, x_minus, phi_rows, psi_rows) = if model.flow_uses_input()
        || model.internal_event_count() > 0
    {
        let mut f = |s: &InputTangent<N, M>| {
            let fx = model.flow(&seed(&s.x), &lift::<Dual<N>, M>(u));
            let fu = model.flow(&lift::<Dual<M>, N>(&s.x), &seed(u));
            let mut out = InputTangent::<N, M>::zero();
            for i in 0..N {
                out.x[i] = fx[i].re;
                out.phi[i] = propagate(&fx[i].du, &s.phi, [0.0; N]);
                out.psi[i] = propagate(&fx[i].du, &s.psi, fu[i].du);
            }
            out
        };
        let jump = |k: usize, s: &InputTangent<N, M>| internal_jump(model, k, s, u);
        let (t, s) = run_to_event(
            model,
            &mut f,
            InputTangent::identity_at(*x0),
            u,
            opts,
            &mut counters,
            jump,
        )?;
        (t, s.x, s.phi, s.psi)
    } else {
        let mut f = |s: &Tangent<N>| {
            let fx = model.flow(&seed(&s.x), &lift::<Dual<N>, M>(u));
            let mut out = Tangent::<N>::zero_like();
            for i in 0..N {
                out.x[i] = fx[i].re;
                out.phi[i] = propagate(&fx[i].du, &s.phi, [0.0; N]);
            }
            out
        };
        let no_jump = |_: usize, _: &Tangent<N>| unreachable!("the model has no internal events");
        let (t, s) = run_to_event(
            model,
            &mut f,
            Tangent::identity_at(*x0),
            u,
            opts,
            &mut counters,
            no_jump,
        )?;
        (t, s.x, s.phi, [[0.0; M]; N])
    };
    model.check_impact(&x_minus, u).map_err(|reason| {
        LinearizeError::Fell(Fall {
            cause: FallCause::Model(reason),
            t,
            x: x_minus,
        })
    })?;

    let f_minus = SVector::<f64, N>::from(model.flow(&x_minus, u));
    let gx_d = model.guard(&seed(&x_minus), &lift::<Dual<N>, M>(u));
    let gu_d = model.guard(&lift::<Dual<M>, N>(&x_minus), &seed(u));
    let gx = SVector::<f64, N>::from(gx_d.du);
    let gu = SVector::<f64, M>::from(gu_d.du);
    let rate = gx.dot(&f_minus);
    if rate.abs() < 1e-12 {
        return Err(LinearizeError::Grazing { rate });
    }
    let phi = SMatrix::<f64, N, N>::from_fn(|i, j| phi_rows[i][j]);
    let psi = SMatrix::<f64, N, M>::from_fn(|i, j| psi_rows[i][j]);
    let dt_dx0: SVector<f64, N> = -(phi.transpose() * gx) / rate;
    let dt_du: SVector<f64, M> = -(psi.transpose() * gx + gu) / rate;
    let dxm_dx0 = phi + f_minus * dt_dx0.transpose();
    let dxm_du = psi + f_minus * dt_du.transpose();

    let rx_d = model.reset(&seed(&x_minus), &lift::<Dual<N>, M>(u));
    let ru_d = model.reset(&lift::<Dual<M>, N>(&x_minus), &seed(u));
    let rx = SMatrix::<f64, N, N>::from_fn(|i, j| rx_d[i].du[j]);
    let ru = SMatrix::<f64, N, M>::from_fn(|i, j| ru_d[i].du[j]);
    let x_plus = std::array::from_fn(|i| rx_d[i].re);
    Ok(Linearization {
        impact: Impact {
            t,
            x_minus,
            x_plus,
            counters,
        },
        a: rx * dxm_dx0,
        b: rx * dxm_du + ru,
        dt_dx0,
        dt_du,
        phi,
    })
}

/// Internal event `k` applied to the state and its sensitivities (see the module docs).
fn internal_jump<Mo, const N: usize, const M: usize>(
    model: &Mo,
    k: usize,
    s: &InputTangent<N, M>,
    u: &[f64; M],
) -> Result<InputTangent<N, M>, LinearizeError<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    let xm = s.x;
    let f_minus = SVector::<f64, N>::from(model.flow(&xm, u));
    let hx = SVector::<f64, N>::from(
        model
            .internal_guard(k, &seed(&xm), &lift::<Dual<N>, M>(u))
            .du,
    );
    let hu = SVector::<f64, M>::from(
        model
            .internal_guard(k, &lift::<Dual<M>, N>(&xm), &seed(u))
            .du,
    );
    let rate = hx.dot(&f_minus);
    if rate.abs() < 1e-12 {
        return Err(LinearizeError::Grazing { rate });
    }
    let phi = SMatrix::<f64, N, N>::from_fn(|i, j| s.phi[i][j]);
    let psi = SMatrix::<f64, N, M>::from_fn(|i, j| s.psi[i][j]);
    let dt_dx0: SVector<f64, N> = -(phi.transpose() * hx) / rate;
    let dt_du: SVector<f64, M> = -(psi.transpose() * hx + hu) / rate;
    let rx_d = model.internal_reset(k, &seed(&xm), &lift::<Dual<N>, M>(u));
    let ru_d = model.internal_reset(k, &lift::<Dual<M>, N>(&xm), &seed(u));
    let rx = SMatrix::<f64, N, N>::from_fn(|i, j| rx_d[i].du[j]);
    let ru = SMatrix::<f64, N, M>::from_fn(|i, j| ru_d[i].du[j]);
    let x_plus: [f64; N] = std::array::from_fn(|i| rx_d[i].re);
    let f_plus = SVector::<f64, N>::from(model.flow(&x_plus, u));
    let kick = rx * f_minus - f_plus;
    let phi_p = rx * phi + kick * dt_dx0.transpose();
    let psi_p = rx * psi + ru + kick * dt_du.transpose();
    Ok(InputTangent {
        x: x_plus,
        phi: std::array::from_fn(|i| std::array::from_fn(|j| phi_p[(i, j)])),
        psi: std::array::from_fn(|i| std::array::from_fn(|j| psi_p[(i, j)])),
    })
}

/// One row of a sensitivity's derivative: `row = base + f_x[i] . sens`, summed in order (as
/// the variational equations always were, so results stay bit-identical).
#[inline(always)]
fn propagate<const N: usize, const K: usize>(
    fx_row: &[f64; N],
    sens: &[[f64; K]; N],
    base: [f64; K],
) -> [f64; K] {
    std::array::from_fn(|j| {
        let mut acc = base[j];
        for k in 0..N {
            acc += fx_row[k] * sens[k][j];
        }
        acc
    })
}

/// The pair `(A, B)` of stride-map Jacobians.
pub type Jacobians<const N: usize, const M: usize> = (SMatrix<f64, N, N>, SMatrix<f64, N, M>);

/// `A` and `B` by central finite differences of the stride map with steps `hx` (state) and
/// `hu` (input): the independent cross-check of [`linearize`].
pub fn finite_difference_jacobians<Mo, const N: usize, const M: usize>(
    model: &Mo,
    x0: &[f64; N],
    u: &[f64; M],
    opts: &StrideOptions,
    hx: f64,
    hu: f64,
) -> Result<Jacobians<N, M>, Fall<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    let mut a = SMatrix::<f64, N, N>::zeros();
    let mut b = SMatrix::<f64, N, M>::zeros();
    for j in 0..N {
        let (mut xp, mut xm) = (*x0, *x0);
        xp[j] += hx;
        xm[j] -= hx;
        let sp = stride(model, &xp, u, opts)?.x_plus;
        let sm = stride(model, &xm, u, opts)?.x_plus;
        for i in 0..N {
            a[(i, j)] = (sp[i] - sm[i]) / (2.0 * hx);
        }
    }
    for j in 0..M {
        let (mut up, mut um) = (*u, *u);
        up[j] += hu;
        um[j] -= hu;
        let sp = stride(model, x0, &up, opts)?.x_plus;
        let sm = stride(model, x0, &um, opts)?.x_plus;
        for i in 0..N {
            b[(i, j)] = (sp[i] - sm[i]) / (2.0 * hu);
        }
    }
    Ok((a, b))
}

/// Eigenvalues of a square matrix as `(re, im)`, sorted by decreasing modulus
/// ([`strider_numerics::sorted_eigenvalues`] on a fixed-size matrix).
pub fn eigenvalues<const N: usize>(a: &SMatrix<f64, N, N>) -> Vec<(f64, f64)> {
    strider_numerics::sorted_eigenvalues(&nalgebra::DMatrix::from_fn(N, N, |i, j| a[(i, j)]))
        .into_iter()
        .map(|[re, im]| (re, im))
        .collect()
}
