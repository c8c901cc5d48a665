#![warn(missing_docs)]
//! sonine: deterministic spectral (Laguerre/Sonine) Galerkin solver for the linearized inelastic
//! Boltzmann equation of a dilute granular gas around its homogeneous cooling state.
//!
//! Modules, one per concept: [`quadrature`] (Gauss rules), [`basis`] (Laguerre-Burnett functions),
//! [`hcs`] (reference states, self-consistent HCS), [`collision`] (block assembly: exact Gauss and
//! Monte Carlo engines, beta tabulation), [`spectrum`] (eigen-decompositions, hydrodynamic modes),
//! [`transport`] (kappa*, mu*, eta* from the full operator), [`references`] (closed forms),
//! [`convergence`] (studies in N and theta, verdicts), [`benchmark`] (run time against error),
//! [`cli`] (the command-line front end). Scaled units and normalisations follow physics.md.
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
