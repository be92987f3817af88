//! Falls as outcome objects, shared by every walker.

use pyo3::prelude::*;

/// A fall: an outcome of a walk or a stride, not an error.
///
/// `reason` is a stable snake_case tag: for the simple walker `hip_at_ground`,
/// `splay_limit`, `leg_pull`, `walking_backward`, `slip`, `impact_pull`, `no_impact`,
/// `numerical`; for the biped `torso_low`, `stalled`, `no_touchdown`, `torso_tilted`
/// (a biped's numerical failure is not a fall: it is its own outcome,
/// ``numerical_failure``, a :class:`Fall`-shaped record tagged `numerical`). `description` says it in words;
/// `t` is the time of the fall (s; since the start of the step for a stride, of the walk or
/// simulation otherwise); `step` the step it fell in (walks only); `x` the state then
/// (simple walker only).
#[pyclass(module = "strider._strider", frozen, get_all)]
#[derive(Clone, Debug)]
pub struct Fall {
    /// Stable snake_case tag.
    pub reason: String,
    /// In words.
    pub description: String,
    /// When (s).
    pub t: f64,
    /// The step it fell in (walks only).
    pub step: Option<usize>,
    /// The state at the fall (simple walker only).
    pub x: Option<Vec<f64>>,
}

#[pymethods]
impl Fall {
    pub fn __repr__(&self) -> String {
        match self.step {
            Some(k) => format!(
                "Fall(reason={:?}, step={k}, t={}, description={:?})",
                self.reason, self.t, self.description
            ),
            None => format!(
                "Fall(reason={:?}, t={}, description={:?})",
                self.reason, self.t, self.description
            ),
        }
    }

    /// A fall is truthy, so `if result.fall:` reads naturally.
    fn __bool__(&self) -> bool {
        true
    }
}

impl Fall {
    /// A stride failure of the simple walker.
    pub fn simple(f: &strider_simple::SimpleFallInfo) -> Self {
        Fall {
            reason: strider_simple::fall_tag(&f.cause).to_string(),
            description: strider_simple::describe_fall(&f.cause),
            t: f.t,
            step: None,
            x: Some(f.x.to_vec()),
        }
    }

    /// A fall of the biped: `reason` a stable tag of the library's [`FallReason`]
    /// (`torso_low`, `stalled`, `no_touchdown`, `torso_tilted`),
    /// `description` its sentence (what the CLI's JSON says in `fell.reason`).
    ///
    /// [`FallReason`]: strider_biped::FallReason
    pub fn biped(f: &strider_biped::FallReport, step: Option<usize>) -> Self {
        use strider_biped::FallReason as R;
        let tag = match f.reason {
            R::TorsoLow { .. } => "torso_low",
            R::Stalled { .. } => "stalled",
            R::NoTouchdown => "no_touchdown",
            R::TorsoTilted { .. } => "torso_tilted",
        };
        Fall {
            reason: tag.to_string(),
            description: f.reason.to_string(),
            t: f.t,
            step,
            x: None,
        }
    }

    /// A numerical failure of the biped's integration (not a fall, but reported in the
    /// same shape): `reason` `numerical`, `description` what failed.
    pub fn biped_numerical(f: &strider_biped::NumericalFailure, step: Option<usize>) -> Self {
        Fall {
            reason: "numerical".to_string(),
            description: f.reason.to_string(),
            t: f.t,
            step,
            x: None,
        }
    }
}
