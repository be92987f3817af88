//! The walk layer's errors.

/// Errors of the walk layer: bad parameters or bad input, naming the value and its range.
/// A walker that falls is an outcome ([`strider_biped::FallReport`]), not an error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WalkError {
    /// A controller or walk parameter is out of range.
    #[error("walk parameters: {0}")]
    Params(String),
    /// A stored gait family does not fit the model or the walk parameters in use, or does
    /// not parse.
    #[error("gait family: {0}")]
    Family(String),
    /// An input file (a gait family) could not be read: bad input.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The biped layer refused something.
    #[error(transparent)]
    Biped(#[from] strider_biped::BipedError),
    /// The parameter search refused its knobs or options.
    #[error(transparent)]
    Search(#[from] strider_search::SearchError),
    /// A long job's checkpoint file is another run's, or cannot be written.
    #[error(transparent)]
    Checkpoint(#[from] strider_search::checkpoint::CheckpointError),
}

impl WalkError {
    /// Whether the error is the caller's input (a value out of range, a file that does not
    /// fit or parse) rather than a failure of the machinery.
    pub fn is_bad_input(&self) -> bool {
        match self {
            WalkError::Params(_)
            | WalkError::Family(_)
            | WalkError::Search(_)
            | WalkError::Io { .. } => true,
            WalkError::Biped(_) => true,
            WalkError::Checkpoint(e) => e.is_bad_input(),
        }
    }
}
