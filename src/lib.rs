//! sonine: spectral Galerkin solver for the linearized inelastic Boltzmann equation.
pub mod error;
pub mod hcs;
pub use error::{Result, SonineError};
pub mod basis;
pub mod benchmark;
pub mod cli;
pub mod collision;
pub mod convergence;
pub mod quadrature;
pub mod references;
pub mod spectrum;
pub mod transport;
