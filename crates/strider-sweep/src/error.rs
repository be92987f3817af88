//! The sweep engine's errors.

/// Why a sweep, a shard or a merge cannot go on. Each message names the file, value or
/// cells at fault and what is accepted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A results file or folder holds the rows of a different run (another spec, grid,
    /// controller or seed): resuming from it would mix results.
    #[error(
        "{path} holds results of a different run (fingerprint {found}, this run {expected}): \
         remove it or write to another folder"
    )]
    StaleResults {
        /// The file.
        path: String,
        /// Its fingerprint.
        found: String,
        /// This run's.
        expected: String,
    },
    /// A shard `K/N` out of range or malformed.
    #[error("shard {given:?}: {why}; accepted: K/N with 1 <= N <= {max} and 0 <= K < N")]
    BadShard {
        /// What was given.
        given: String,
        /// What is wrong with it.
        why: String,
        /// The largest shard count.
        max: usize,
    },
    /// A map with more cells than the engine's bound.
    #[error("{what} = {cells} cells; accepted: 1 ..= {max}")]
    TooManyCells {
        /// Which option or product of options.
        what: String,
        /// The cells asked for.
        cells: usize,
        /// The bound.
        max: usize,
    },
    /// The shards given to a merge do not belong together.
    #[error("merge: {0}")]
    Mismatch(String),
    /// The shards given to a merge do not cover every cell exactly once.
    #[error("merge: incomplete: {0}")]
    Incomplete(String),
    /// Reading or writing a results file.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl SweepError {
    /// Whether the error is the caller's input (a value out of range, results of another
    /// run, an incomplete or mismatched set of shards) rather than a failure of the
    /// machinery (I/O).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, SweepError::Io { .. })
    }
}

pub(crate) fn io_err(path: &std::path::Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}
