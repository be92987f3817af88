//! The LQR cost of the step-to-step controllers and its design from a linearisation.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use strider_numerics::dare;

use crate::section::Section;
use crate::WalkError;

/// Weights of the LQR cost `sum x'Qx + u'Ru` per step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LqrWeights {
    /// Weight of the torso height and the angles (per rad^2 or m^2).
    pub angles: f64,
    /// Weight of the velocities (per (rad/s)^2 or (m/s)^2).
    pub rates: f64,
    /// Weight of the swing splay input (per rad^2).
    pub inputs: f64,
    /// Weight of the stance splay input relative to the swing one (1 = equal).
    #[serde(default = "one")]
    pub stance_input: f64,
}

fn one() -> f64 {
    1.0
}

impl LqrWeights {
    /// The weights of the several-decisions-a-step controller at the aligner-off gait,
    /// from a CMA-ES over seeded disturbance runs (`research/src/bin/search_lqr.rs`: 48 candidates,
    /// 8 noise runs of 0.03-0.05 m/s and 4 sideways pushes of 0.08-0.2 m/s each; rounded to 3
    /// digits), with [`ORBIT_SPLAY_RANGE`].
    pub fn orbit_tuned() -> Self {
        LqrWeights {
            angles: 1.0,
            rates: 2.09,
            inputs: 23.3,
            stance_input: 0.130,
        }
    }
}

/// Splay bound (rad, +-) of the several-decisions-a-step controller, from the same search
/// as [`LqrWeights::orbit_tuned`].
pub const ORBIT_SPLAY_RANGE: f64 = 0.406;

/// The default splay bound (rad, +-) of an orbit controller read from an older family file.
pub fn default_orbit_splay() -> f64 {
    0.25
}

impl Default for LqrWeights {
    fn default() -> Self {
        LqrWeights {
            angles: 1.0,
            rates: 0.1,
            inputs: 1.0,
            stance_input: 1.0,
        }
    }
}

/// The cost matrices `Q` (n x n) and `R` (2 x 2) of `weights` in `section`; the error
/// names a bad weight.
pub fn weight_matrices(
    n: usize,
    section: Section,
    weights: &LqrWeights,
) -> Result<(DMatrix<f64>, DMatrix<f64>), WalkError> {
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    let pos = |v: f64| v.is_finite() && v > 0.0;
    let valid =
        ok(weights.angles) && ok(weights.rates) && pos(weights.inputs) && pos(weights.stance_input);
    if !valid {
        return Err(WalkError::Params(format!(
            "LQR weights {weights:?}; accepted: angles, rates >= 0, inputs, stance_input > 0"
        )));
    }
    let mut q = DMatrix::zeros(n, n);
    let rates = section.rates();
    for i in 0..n {
        q[(i, i)] = if rates.contains(&i) {
            weights.rates
        } else {
            weights.angles
        };
    }
    if matches!(section, Section::Heading { free_heading: true }) {
        q[(Section::YAW, Section::YAW)] = 0.0;
    }
    let mut r = DMatrix::identity(2, 2) * weights.inputs;
    r[(1, 1)] *= weights.stance_input;
    Ok((q, r))
}

/// The LQR gain and closed-loop matrix of `(a, b)` under `weights` in `section`.
pub fn lqr_design(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    section: Section,
    weights: &LqrWeights,
) -> Result<(DMatrix<f64>, DMatrix<f64>), WalkError> {
    let (q, r) = weight_matrices(a.nrows(), section, weights)?;
    let k = dare(a, b, &q, &r).map_err(|e| {
        WalkError::Params(format!(
            "LQR: {e} (the step map is not stabilisable by the splays)"
        ))
    })?;
    let closed = a - b * &k;
    Ok((k, closed))
}
