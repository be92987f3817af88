//! Step-to-step feedback for 3D walking down to no aligner: the simple walker's lesson
//! (linearise the stride function at its limit cycle, then place the poles) carried over to
//! the 8-DOF biped.
//!
//! At every touchdown the controller reads the biped's state in the heading section
//! ([`Section::Heading`]; mirrored to a state-1 start when the left foot landed) and sets
//! the coming step's two splay setpoints — the swing leg's (where the foot lands) and the
//! stance leg's (the hip's sideways push) — to `u = u* - K (x - x*)`. Here `x*` is the
//! periodic gait at the touchdown with its inputs `u*`, and `K` the discrete LQR gain of
//! the step map's linearisation `x' - x* = A (x - x*) + B (u - u*)` (Riccati equation).
//!
//! With the aligner weakened step by step, the gait changes with it: a family of gaits
//! (`strider_gait::design` follows it by continuation in the aligner's gains down to zero,
//! each with its own `K`), and [`StepLqr`] interpolates between them by the aligner's current
//! stiffness (gain scheduling). At zero the heading is a symmetry and drops out of the
//! map; the walker may turn, and the controller keeps it walking whatever its heading.

use serde::{Deserialize, Serialize};
use strider_biped::sim::Simulation;
use strider_biped::AlignerParams;
use strider_numerics::{sorted_eigenvalues, spectral_radius};

use super::law::{
    blend_clamped, feedback, from_rows, kp_blend, right_stance_view, set_splays, to_rows,
};
use super::weights::{lqr_design, LqrWeights};
use crate::controller::{Phase, WalkingController};
use crate::policy::StepPolicy;
use crate::section::{GaitState, Section, SectionEvent};
use crate::WalkError;

/// One periodic gait of the family and its step-to-step controller.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LqrGait {
    /// The aligner's gains of this gait.
    pub aligner: AlignerParams,
    /// The map's coordinates.
    pub section: Section,
    /// Where the map's section, and so the controller's decision, lies.
    #[serde(default)]
    pub at: SectionEvent,
    /// The gait's state at the section (state-1 touchdown or state-2 pass) (`splay` are its inputs `u*`: swing
    /// (left) then stance (right) leg).
    pub state: GaitState,
    /// `x*`: [`LqrGait::state`] in the section's coordinates.
    pub x_star: Vec<f64>,
    /// The LQR gain `K` (2 rows: swing, stance splay), row-major.
    pub gain: Vec<Vec<f64>>,
    /// The weights `K` was designed with.
    pub weights: LqrWeights,
    /// The step map's Jacobian `A` at the gait, row-major.
    pub a: Vec<Vec<f64>>,
    /// Its input Jacobian `B` (columns: swing, stance splay), row-major.
    pub b: Vec<Vec<f64>>,
    /// Step time (s).
    pub step_time: f64,
    /// Newton's residual at the gait.
    pub residual: f64,
    /// Open-loop multipliers `[re, im]`, largest first.
    pub open_loop: Vec<[f64; 2]>,
    /// Closed-loop multipliers (eigenvalues of `A - B K`), largest first.
    pub closed_loop: Vec<[f64; 2]>,
}

impl LqrGait {
    /// The same gait with `K` designed anew for `weights` (no simulation: `A`, `B` are
    /// stored).
    pub fn redesign(&self, weights: &LqrWeights) -> Result<LqrGait, WalkError> {
        let a = from_rows(&self.a);
        let b = from_rows(&self.b);
        let (k, closed) = lqr_design(&a, &b, self.section, weights)?;
        Ok(LqrGait {
            gain: to_rows(&k),
            weights: *weights,
            closed_loop: sorted_eigenvalues(&closed),
            ..self.clone()
        })
    }

    /// Largest modulus of the open-loop multipliers.
    pub fn open_loop_radius(&self) -> f64 {
        spectral_radius(&self.open_loop)
    }

    /// Largest modulus of the closed-loop multipliers.
    pub fn closed_loop_radius(&self) -> f64 {
        spectral_radius(&self.closed_loop)
    }
}

/// The gain-scheduled step-to-step controller over a gait family (a [`StepPolicy`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StepLqr {
    /// The family, in any order of aligner stiffness.
    pub family: Vec<LqrGait>,
    /// Bounds of the splay setpoints (rad): outside them the leg would hit the other one
    /// or leave the workspace the gait was linearised in.
    pub splay_range: (f64, f64),
    /// Every decision: (time, chosen swing and stance splay).
    #[serde(skip)]
    pub decisions: Vec<(f64, [f64; 2])>,
}

impl StepLqr {
    /// A controller over `family`, with splays bounded to `[-0.25, 0.25]` rad.
    pub fn new(family: Vec<LqrGait>) -> Result<Self, WalkError> {
        if family.is_empty() {
            return Err(WalkError::Params(
                "step LQR: empty gait family; accepted: at least one gait".into(),
            ));
        }
        if family.iter().any(|g| g.at != family[0].at) {
            return Err(WalkError::Params(
                "step LQR: the family mixes sections; accepted: all at touchdown or all at the pass"
                    .into(),
            ));
        }
        let mut family = family;
        family.sort_by(|a, b| a.aligner.kp.total_cmp(&b.aligner.kp));
        Ok(StepLqr {
            family,
            splay_range: (-0.25, 0.25),
            decisions: Vec::new(),
        })
    }

    /// The splay setpoints `[swing, stance]` for a state-1 (right-stance) touchdown state
    /// `y` at aligner stiffness `kp`: the two gaits around `kp` each give `u* - K (x - x*)`,
    /// blended linearly in `kp`.
    pub fn inputs(&self, y: &[f64], kp: f64) -> [f64; 2] {
        let f = &self.family;
        let (lo, hi, w) = kp_blend(f.len(), |i| f[i].aligner.kp, kp);
        let law = |g: &LqrGait| feedback(g.state.splay, &g.gain, &g.section.coords(y), &g.x_star);
        blend_clamped(law(&f[lo]), law(&f[hi]), w, self.splay_range)
    }
}

impl StepLqr {
    fn decide(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        let (state, swing) = right_stance_view(sim.y.as_slice(), ctrl.phase.stance());
        let u = self.inputs(&state, ctrl.params.aligner.kp);
        set_splays(ctrl, swing, u);
        self.decisions.push((sim.t, u));
    }

    /// Where the family's section lies.
    pub fn at(&self) -> SectionEvent {
        self.family[0].at
    }
}

impl StepPolicy for StepLqr {
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        // A walk's start is a touchdown or a pass; decide where the section is.
        let at_pass = matches!(ctrl.phase, Phase::Two | Phase::Four);
        if (self.at() == SectionEvent::Pass) == at_pass {
            self.decide(sim, ctrl);
        }
    }

    fn decides_at_pass(&self) -> bool {
        self.at() == SectionEvent::Pass
    }

    fn at_pass(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        self.decide(sim, ctrl);
    }
}
