//! The design of the several-decisions-a-step controller: the periodic gait cut into
//! pieces, each linearised by finite differences, and their periodic LQR
//! ([`strider_walk::lqr::periodic_lqr`]).

use nalgebra::{DMatrix, DVector};
use strider_biped::Biped;
use strider_numerics::sorted_eigenvalues;
use strider_walk::lqr::law::to_rows;
use strider_walk::lqr::{periodic_lqr, LqrWeights, OrbitLqr, OrbitSection};
use strider_walk::{GaitState, Phase, WalkParams};

use crate::finder::{parallel_columns, GaitOptions};
use crate::step_map::SubMapEnd;
use crate::GaitError;

/// Cuts the periodic gait through `gait` (its state at a state-1 touchdown) with step time
/// `step_time` into `pieces` pieces, linearises each and designs the periodic LQR.
pub fn orbit_lqr(
    biped: &Biped,
    params: &WalkParams,
    gait: &GaitState,
    step_time: f64,
    pieces: usize,
    opts: &GaitOptions,
    weights: &LqrWeights,
) -> Result<OrbitLqr, GaitError> {
    if !(1..=12).contains(&pieces) {
        return Err(GaitError::Params(format!(
            "orbit LQR: pieces = {pieces}; accepted: 1 ..= 12"
        )));
    }
    let section = opts.section;
    let map = opts.step_map(biped, params);
    let t = step_time;
    let dt = t / pieces as f64;
    let end = |k: usize| {
        if k + 1 < pieces {
            SubMapEnd::After { dt }
        } else {
            SubMapEnd::Touchdown
        }
    };
    // The nominal orbit through the sections.
    let mut states = vec![(gait.clone(), Phase::One)];
    for k in 0..pieces {
        let (s, ph) = &states[k];
        let r = map.sub_map(s, *ph, k as f64 * dt, end(k))?;
        states.push((r.state, r.phase));
    }
    let closing = (section.coords(&states[pieces].0.y) - section.coords(&gait.y)).amax();
    let dim = section.dim();
    let mut a = Vec::with_capacity(pieces);
    let mut b = Vec::with_capacity(pieces);
    for (k, (s, ph)) in states.iter().enumerate().take(pieces) {
        let x = section.coords(&s.y);
        let run = |start: &GaitState| -> Result<DVector<f64>, GaitError> {
            let r = map.sub_map(start, *ph, k as f64 * dt, end(k))?;
            Ok(section.coords(&r.state.y))
        };
        // Columns: the state's coordinates, then the two splays.
        let m = parallel_columns(dim, dim + 2, |c| {
            let mut sp = s.clone();
            let mut sm = s.clone();
            if c < dim {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[c] += opts.eps;
                xm[c] -= opts.eps;
                sp.y = section.state(&xp);
                sm.y = section.state(&xm);
            } else {
                sp.splay[c - dim] += opts.eps;
                sm.splay[c - dim] -= opts.eps;
                // The nominal state in the coordinates' own frame (x = y = 0, and
                // yaw 0 when the heading is free), as for the state columns.
                sp.y = section.state(&x);
                sm.y = section.state(&x);
            }
            Ok((run(&sp)? - run(&sm)?) / (2.0 * opts.eps))
        })?;
        a.push(m.columns(0, dim).into_owned());
        b.push(m.columns(dim, 2).into_owned());
    }
    let (k, closed) = periodic_lqr(&a, &b, section, weights)?;
    let mut open = DMatrix::identity(dim, dim);
    for ak in &a {
        open = ak * open;
    }
    let sections = (0..pieces)
        .map(|j| OrbitSection {
            tau: j as f64 * dt,
            phase: states[j].1,
            state: states[j].0.clone(),
            x_star: section.coords(&states[j].0.y).iter().copied().collect(),
            a: to_rows(&a[j]),
            b: to_rows(&b[j]),
            gain: to_rows(&k[j]),
        })
        .collect();
    Ok(OrbitLqr {
        aligner: params.aligner,
        section,
        sections,
        step_time: t,
        closing,
        weights: *weights,
        open_loop: sorted_eigenvalues(&open),
        closed_loop: sorted_eigenvalues(&closed),
    })
}
