//! Several decisions a step: the periodic LQR on the pieces of the step map.
//!
//! One decision per step ([`crate::step_lqr::StepLqr`]) places the foot 0.9 s ahead, while
//! the sideways motion grows 13-fold a step without the aligner: its linear range is a few
//! centimetres per second of push. Here the step is cut into `n` pieces at sections `tau_k =
//! k T / n` after the touchdown (`T` the gait's step time; the last piece ends at the next
//! touchdown and is mirrored, as the step map). At each section the swing and stance splay
//! setpoints for the next piece are `u_k = u*_k - K_k (x - x*_k)`, in the heading
//! coordinates of [`Section`], with `K_k` from the periodic Riccati equation of the pieces'
//! linearisations `(A_k, B_k)` (finite differences, as the gait finder's). The swing foot's
//! placement is then revised as late as `T / n` before it lands.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use strider_biped::sim::Simulation;
use strider_biped::{AlignerParams, Biped};

use strider_numerics::{periodic_dare, sorted_eigenvalues, spectral_radius};

use crate::controller::{Phase, WalkingController};
use crate::gait::{parallel_columns, GaitOptions, GaitState, Section, SubMapEnd};
use crate::params::WalkParams;
use crate::step_lqr::{
    blend_clamped, feedback, from_rows, kp_blend, right_stance_view, set_splays, to_rows,
    weight_matrices, LqrWeights,
};
use crate::walk::StepPolicy;
use crate::GaitError;

/// One section of the orbit and its feedback.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OrbitSection {
    /// Time after the touchdown (s).
    pub tau: f64,
    /// The controller's state there (1 or 2: right stance).
    pub phase: Phase,
    /// The gait's state there (`splay` = the piece's inputs `u*_k`, left then right).
    pub state: GaitState,
    /// `x*_k`: the state in the section's coordinates.
    pub x_star: Vec<f64>,
    /// The piece's Jacobian `A_k`, row-major.
    pub a: Vec<Vec<f64>>,
    /// Its input Jacobian `B_k` (columns: left, right splay), row-major.
    pub b: Vec<Vec<f64>>,
    /// `K_k` (rows: left, right splay), row-major.
    pub gain: Vec<Vec<f64>>,
}

/// A periodic gait cut into pieces, with its periodic LQR.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OrbitLqr {
    /// The aligner's gains of the gait.
    pub aligner: AlignerParams,
    /// The coordinates.
    pub section: Section,
    /// The sections, the touchdown first.
    pub sections: Vec<OrbitSection>,
    /// Step time (s).
    pub step_time: f64,
    /// How far the pieces, run in turn from the gait's touchdown state, miss it after a
    /// step (max norm in the coordinates).
    pub closing: f64,
    /// The weights of the design.
    pub weights: LqrWeights,
    /// Multipliers of the step (the pieces' product) without feedback, largest first.
    pub open_loop: Vec<[f64; 2]>,
    /// And with it.
    pub closed_loop: Vec<[f64; 2]>,
}

impl OrbitLqr {
    /// Largest modulus of the closed-loop multipliers.
    pub fn closed_loop_radius(&self) -> f64 {
        spectral_radius(&self.closed_loop)
    }

    /// Largest modulus of the open-loop multipliers.
    pub fn open_loop_radius(&self) -> f64 {
        spectral_radius(&self.open_loop)
    }

    /// The same orbit with the gains designed anew for `weights` (no simulation).
    pub fn redesign(&self, weights: &LqrWeights) -> Result<OrbitLqr, GaitError> {
        let a: Vec<DMatrix<f64>> = self.sections.iter().map(|s| from_rows(&s.a)).collect();
        let b: Vec<DMatrix<f64>> = self.sections.iter().map(|s| from_rows(&s.b)).collect();
        let (k, closed) = periodic_lqr(&a, &b, self.section, weights)?;
        let mut out = self.clone();
        for (s, k) in out.sections.iter_mut().zip(&k) {
            s.gain = to_rows(k);
        }
        out.weights = *weights;
        out.closed_loop = sorted_eigenvalues(&closed);
        Ok(out)
    }
}

/// The periodic LQR gains `K_k` of the pieces `(A_k, B_k)` under `weights` in `section`
/// ([`strider_numerics::periodic_dare`]), and the closed-loop product over one period.
pub fn periodic_lqr(
    a: &[DMatrix<f64>],
    b: &[DMatrix<f64>],
    section: Section,
    weights: &LqrWeights,
) -> Result<(Vec<DMatrix<f64>>, DMatrix<f64>), GaitError> {
    let dim = a.first().map_or(0, |m| m.nrows());
    let (q, r) = weight_matrices(dim, section, weights)?;
    let p =
        periodic_dare(a, b, &q, &r).map_err(|e| GaitError::Params(format!("periodic LQR: {e}")))?;
    Ok((p.gains, p.closed_loop))
}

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

/// The periodic LQR as a [`StepPolicy`], gain-scheduled over a family of orbits (one per
/// aligner setting): decides at the touchdown and at each later section of the step,
/// blending the two orbits around the aligner's current stiffness linearly.
#[derive(Clone, Debug)]
pub struct OrbitPolicy {
    /// The orbits, by increasing aligner stiffness; all with the same number of pieces.
    pub family: Vec<OrbitLqr>,
    /// Bounds of the splay setpoints (rad).
    pub splay_range: (f64, f64),
    /// Steps walked with the gait's own splays before the feedback takes over: from a
    /// start far from the orbit (the push start), the linear law would ask for splays far
    /// outside its range, while with the aligner on the gait settles by itself.
    pub engage_after: usize,
    /// Touchdowns seen (including the start).
    touchdowns: usize,
    /// The blend for the current step: lower orbit, upper orbit, weight of the upper.
    blend: (usize, usize, f64),
    /// Later decision times of the current step (s after touchdown).
    times: Vec<f64>,
    /// Every decision: (time, section, swing and stance splay).
    pub decisions: Vec<(f64, usize, [f64; 2])>,
}

impl OrbitPolicy {
    /// A policy over `family`, splays bounded to `[-0.25, 0.25]` rad.
    pub fn new(family: Vec<OrbitLqr>) -> Result<Self, GaitError> {
        let Some(first) = family.first() else {
            return Err(GaitError::Params(
                "orbit policy: empty family; accepted: at least one orbit".into(),
            ));
        };
        let n = first.sections.len();
        if family.iter().any(|o| o.sections.len() != n) {
            return Err(GaitError::Params(
                "orbit policy: the orbits have different numbers of pieces; accepted: equal".into(),
            ));
        }
        let mut family = family;
        family.sort_by(|a, b| a.aligner.kp.total_cmp(&b.aligner.kp));
        let mut p = OrbitPolicy {
            family,
            splay_range: (-0.25, 0.25),
            engage_after: 0,
            touchdowns: 0,
            blend: (0, 0, 0.0),
            times: Vec::new(),
            decisions: Vec::new(),
        };
        p.schedule(p.family[0].aligner.kp);
        Ok(p)
    }

    /// Chooses the blend and the decision times for aligner stiffness `kp`.
    fn schedule(&mut self, kp: f64) {
        let f = &self.family;
        self.blend = kp_blend(f.len(), |i| f[i].aligner.kp, kp);
        let (lo, hi, w) = self.blend;
        self.times = (1..f[lo].sections.len())
            .map(|k| f[lo].sections[k].tau * (1.0 - w) + f[hi].sections[k].tau * w)
            .collect();
    }

    fn law(orbit: &OrbitLqr, k: usize, state: &[f64]) -> [f64; 2] {
        let s = &orbit.sections[k];
        feedback(
            s.state.splay,
            &s.gain,
            &orbit.section.coords(state),
            &s.x_star,
        )
    }

    fn decide(&mut self, k: usize, sim: &Simulation, ctrl: &mut WalkingController) {
        if self.touchdowns <= self.engage_after {
            return;
        }
        let (state, swing) = right_stance_view(sim.y.as_slice(), ctrl.phase.stance());
        let (lo, hi, w) = self.blend;
        let u = blend_clamped(
            Self::law(&self.family[lo], k, &state),
            Self::law(&self.family[hi], k, &state),
            w,
            self.splay_range,
        );
        set_splays(ctrl, swing, u);
        self.decisions.push((sim.t, k, u));
    }
}

impl StepPolicy for OrbitPolicy {
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.touchdowns += 1;
        self.schedule(ctrl.params.aligner.kp);
        self.decide(0, sim, ctrl);
    }

    fn decision_times(&self) -> &[f64] {
        &self.times
    }

    fn at_time(&mut self, k: usize, sim: &Simulation, ctrl: &mut WalkingController) {
        self.decide(k + 1, sim, ctrl);
    }
}
