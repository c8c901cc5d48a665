//! Typed errors returned by every public entry point for bad input or numerical failure.

use thiserror::Error;

/// Every failure the library reports instead of panicking.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SonineError {
    /// Coefficient of normal restitution outside (0, 1] or not finite.
    #[error("alpha must lie in (0, 1], got {0}")]
    InvalidAlpha(f64),
    /// Spatial dimension other than 2 or 3.
    #[error("dimension must be 2 or 3, got {0}")]
    InvalidDimension(usize),
    /// Basis size outside the supported range.
    #[error("basis size {got} out of range: supported 1..={max}")]
    InvalidBasis {
        /// Requested size.
        got: usize,
        /// Largest supported size.
        max: usize,
    },
    /// Angular momentum outside the supported range.
    #[error("block l = {got} not supported (l <= {max})")]
    InvalidBlock {
        /// Requested l.
        got: usize,
        /// Largest supported l.
        max: usize,
    },
    /// Basis scale theta outside the supported range.
    #[error("basis scale theta must be finite and in [{min}, {max}], got {got}")]
    InvalidTheta {
        /// Requested theta.
        got: f64,
        /// Smallest supported theta.
        min: f64,
        /// Largest supported theta.
        max: f64,
    },
    /// Quadrature order out of range.
    #[error("quadrature order {got} out of range: supported 1..={max}")]
    InvalidOrder {
        /// Requested number of nodes.
        got: usize,
        /// Largest supported number.
        max: usize,
    },
    /// Any other invalid parameter, with a one-line explanation.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// A dense linear-algebra routine failed (eigensolver did not converge, singular matrix).
    #[error("linear algebra failure: {0}")]
    LinearAlgebra(String),
    /// An iterative method (e.g. Newton) did not converge.
    #[error("no convergence: {0}")]
    NoConvergence(String),
    /// A full-operator coefficient has no certified value (its convergence study broke down).
    #[error("no certified value: {0}")]
    NoCertifiedValue(String),
    /// The steady profile equations have no solution with the given coefficients.
    #[error("no steady profile: {0}")]
    NoSteadyProfile(String),
    /// A shared table in beta could not be built or read (a computation failure, not bad
    /// input).
    #[error("table store: {0}")]
    TableStore(String),
}

/// Shorthand result type.
pub type Result<T> = std::result::Result<T, SonineError>;

impl SonineError {
    /// Whether the error is the caller's (bad input: an invalid parameter, basis, block, theta,
    /// reference specification) rather than a computation that failed on valid input (linear
    /// algebra, no convergence, no certified value, no steady profile, a table store). The
    /// command line and the Python package map the two to different exit codes and exceptions.
    pub fn is_input(&self) -> bool {
        !matches!(
            self,
            SonineError::LinearAlgebra(_)
                | SonineError::NoConvergence(_)
                | SonineError::NoCertifiedValue(_)
                | SonineError::NoSteadyProfile(_)
                | SonineError::TableStore(_)
        )
    }
}
