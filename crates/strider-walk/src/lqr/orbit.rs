//! Several decisions a step: the periodic LQR on the pieces of the step map.
//!
//! One decision per step ([`super::StepLqr`]) places the foot 0.9 s ahead, while the
//! sideways motion grows 13-fold a step without the aligner: its linear range is a few
//! centimetres per second of push. Here the step is cut into `n` pieces at sections `tau_k =
//! k T / n` after the touchdown (`T` the gait's step time; the last piece ends at the next
//! touchdown and is mirrored, as the step map). At each section the swing and stance splay
//! setpoints for the next piece are `u_k = u*_k - K_k (x - x*_k)`, in the heading
//! coordinates of [`Section`], with `K_k` from the periodic Riccati equation of the pieces'
//! linearisations `(A_k, B_k)` (finite differences, as the gait finder's; designed by
//! `strider_gait::orbit::orbit_lqr`). The swing foot's placement is then revised as late as
//! `T / n` before it lands.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use strider_biped::sim::Simulation;
use strider_biped::AlignerParams;
use strider_numerics::{periodic_dare, sorted_eigenvalues, spectral_radius};

use super::law::{
    blend_clamped, feedback, from_rows, kp_blend, right_stance_view, set_splays, to_rows,
};
use super::weights::{weight_matrices, LqrWeights};
use crate::controller::{Phase, WalkingController};
use crate::policy::StepPolicy;
use crate::section::{GaitState, Section};
use crate::WalkError;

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
    pub fn redesign(&self, weights: &LqrWeights) -> Result<OrbitLqr, WalkError> {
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
) -> Result<(Vec<DMatrix<f64>>, DMatrix<f64>), WalkError> {
    if a.is_empty() || a.len() != b.len() {
        return Err(WalkError::Params(format!(
            "periodic LQR: {} A and {} B matrices; accepted: as many of each, at least one",
            a.len(),
            b.len()
        )));
    }
    let dim = a.first().map_or(0, |m| m.nrows());
    let (q, r) = weight_matrices(dim, section, weights)?;
    let p =
        periodic_dare(a, b, &q, &r).map_err(|e| WalkError::Params(format!("periodic LQR: {e}")))?;
    Ok((p.gains, p.closed_loop))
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
    pub fn new(family: Vec<OrbitLqr>) -> Result<Self, WalkError> {
        let Some(first) = family.first() else {
            return Err(WalkError::Params(
                "orbit policy: empty family; accepted: at least one orbit".into(),
            ));
        };
        let n = first.sections.len();
        if family.iter().any(|o| o.sections.len() != n) {
            return Err(WalkError::Params(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_lqr_refuses_no_pieces_and_mismatched_shapes() {
        let w = LqrWeights::orbit_tuned();
        let e = periodic_lqr(&[], &[], Section::World, &w).unwrap_err();
        assert!(e.to_string().contains("at least one"), "{e}");
        let n = Section::World.dim();
        let a = vec![DMatrix::<f64>::identity(n, n)];
        let b = vec![DMatrix::<f64>::zeros(n - 1, 2)];
        assert!(periodic_lqr(&a, &b, Section::World, &w).is_err());
    }
}
