//! Errors: bad model descriptions and bad arguments to the algorithms, each
//! naming the offending value and the accepted range.

/// Why a model description or an algorithm argument was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A body's mass is not finite or not strictly positive.
    #[error("body '{body}': mass = {mass} kg is invalid: expected a finite value > 0")]
    InvalidMass {
        /// Name of the body (empty when the inertia was built on its own).
        body: String,
        /// The mass given.
        mass: f64,
    },
    /// A rotational inertia is not symmetric, not positive semi-definite,
    /// violates the triangle inequality, or has a non-finite entry; or the
    /// centre of mass is not finite.
    #[error("body '{body}': invalid inertia: {reason}")]
    InvalidInertia {
        /// Name of the body (empty when the inertia was built on its own).
        body: String,
        /// What is wrong, with the offending numbers.
        reason: String,
    },
    /// A revolute axis is zero, not of unit length, or not finite.
    #[error("body '{body}': joint axis {axis:?} has norm {norm}: expected a finite unit vector (|norm - 1| <= 1e-9)")]
    InvalidAxis {
        /// Name of the body whose joint has the axis.
        body: String,
        /// The axis given, `[x, y, z]`.
        axis: [f64; 3],
        /// Its Euclidean norm.
        norm: f64,
    },
    /// A placement is not a proper rigid transform (rotation not orthonormal
    /// with determinant +1, or non-finite entries).
    #[error("body '{body}': invalid placement: {reason}")]
    InvalidPlacement {
        /// Name of the body.
        body: String,
        /// What is wrong, with the offending numbers.
        reason: String,
    },
    /// A parent index that does not name an earlier body.
    #[error("body '{body}': parent index {parent} is out of range: expected an index of an already added body, 0..{nbodies}")]
    ParentOutOfRange {
        /// Name of the body.
        body: String,
        /// The parent index given.
        parent: usize,
        /// How many bodies had been added before this one.
        nbodies: usize,
    },
    /// A free-flyer joint on a body that has a parent.
    #[error("body '{body}': a FreeFlyer joint is only accepted on a root body (parent None), this one has parent {parent}")]
    FreeFlyerNotRoot {
        /// Name of the body.
        body: String,
        /// The parent index given.
        parent: usize,
    },
    /// An empty or duplicate body name.
    #[error("invalid body name '{name}': expected a non-empty name not used by another body")]
    InvalidName {
        /// The name given.
        name: String,
    },
    /// A gravity vector with a non-finite component.
    #[error("gravity {gravity:?} is invalid: expected finite components (m/s^2)")]
    InvalidGravity {
        /// The gravity vector given.
        gravity: [f64; 3],
    },
    /// `build()` on a builder without bodies.
    #[error("the model has no bodies: expected at least one add_body before build")]
    EmptyModel,
    /// A vector or slice argument of the wrong length.
    #[error("{what} has length {got}: expected {expected}")]
    WrongLength {
        /// Which argument (e.g. "q", "v", "tau", "f_ext").
        what: &'static str,
        /// The length given.
        got: usize,
        /// The accepted length(s), in words.
        expected: String,
    },
    /// A body index that is not in the model.
    #[error("body index {index} is out of range: expected 0..{nbodies}")]
    BodyOutOfRange {
        /// The index given.
        index: usize,
        /// Number of bodies of the model.
        nbodies: usize,
    },
    /// A free-flyer quaternion in `q` that is zero or not finite.
    #[error("body '{body}': quaternion (x, y, z, w) = {quat:?} has norm {norm}: expected a finite, non-zero quaternion (unit after normalisation)")]
    InvalidQuaternion {
        /// Name of the free-flyer body.
        body: String,
        /// The quaternion given, `[x, y, z, w]`.
        quat: [f64; 4],
        /// Its norm.
        norm: f64,
    },
    /// A `Data` that was not built for this model (different sizes).
    #[error("data was built for a model with {data_bodies} bodies and nv = {data_nv}: this model has {model_bodies} bodies and nv = {model_nv}")]
    DataMismatch {
        /// Bodies of the model the data was built for.
        data_bodies: usize,
        /// nv of the model the data was built for.
        data_nv: usize,
        /// Bodies of the model passed.
        model_bodies: usize,
        /// nv of the model passed.
        model_nv: usize,
    },
    /// An articulated inertia that is not positive definite at run time
    /// (e.g. a massless leaf body whose inertia about its joint axis is 0).
    #[error("body '{body}': articulated inertia seen by its joint is singular (pivot {pivot}): expected a positive-definite inertia about the joint")]
    SingularInertia {
        /// Name of the body.
        body: String,
        /// The pivot found (`D = S^T I^A S`, or the failed Cholesky factor).
        pivot: f64,
    },
}

/// Checks the lengths of `q`/`v`-like arguments.
pub(crate) fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), ModelError> {
    if got == expected {
        Ok(())
    } else {
        Err(ModelError::WrongLength {
            what,
            got,
            expected: expected.to_string(),
        })
    }
}

/// Checks an external-force slice: empty or one wrench per body.
pub(crate) fn check_fext(len: usize, nbodies: usize) -> Result<(), ModelError> {
    if len == 0 || len == nbodies {
        Ok(())
    } else {
        Err(ModelError::WrongLength {
            what: "f_ext",
            got: len,
            expected: format!("0 (no external force) or {nbodies} (one wrench per body)"),
        })
    }
}
