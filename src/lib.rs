//! sonine: spectral Galerkin solver for the linearized inelastic Boltzmann equation.
pub mod error;
pub mod hcs;
pub use error::{Result, SonineError};
pub mod quadrature;
pub mod references;
