//! The robustness maps' errors.

/// Why a map cannot run or merge. A walker that falls is a row's outcome, never an error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobustnessError {
    /// A spec value out of range.
    #[error("map spec: {field} = {value}; accepted: {accepted}")]
    Spec {
        /// The spec field (`grid.phase`, `steps`, ...).
        field: String,
        /// The value given.
        value: String,
        /// What is accepted.
        accepted: String,
    },
    /// The spec's TOML does not parse (or names an unknown field).
    #[error("{file}: {message}")]
    Toml {
        /// The file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A folder's manifest does not hold a biped map.
    #[error("{0}")]
    Manifest(String),
    /// The walk layer refused the walk the spec describes.
    #[error(transparent)]
    Walk(#[from] strider_walk::WalkError),
    /// The sweep engine refused a folder, a shard or a merge.
    #[error(transparent)]
    Sweep(#[from] strider_sweep::SweepError),
}

impl RobustnessError {
    pub(crate) fn spec(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        accepted: impl Into<String>,
    ) -> Self {
        RobustnessError::Spec {
            field: field.into(),
            value: value.to_string(),
            accepted: accepted.into(),
        }
    }

    /// Whether the error is the caller's input rather than a failure of the machinery.
    pub fn is_bad_input(&self) -> bool {
        match self {
            RobustnessError::Spec { .. }
            | RobustnessError::Toml { .. }
            | RobustnessError::Manifest(_) => true,
            RobustnessError::Walk(e) => e.is_bad_input(),
            RobustnessError::Sweep(e) => e.is_bad_input(),
        }
    }
}
