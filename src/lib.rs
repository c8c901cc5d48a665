#![warn(missing_docs)]
//! sonine: deterministic spectral (Laguerre/Sonine) Galerkin solver for the linearized inelastic
//! Boltzmann equation of a dilute granular gas around its homogeneous cooling state.
//!
//! The theory the code implements is written up in `docs/theory.md` (scaled units, basis,
//! assembly, Green-Kubo solves, normalisations, verdict rules); equation numbers such as (2.7)
//! refer to the seed paper, J. J. Brey and M. J. Ruiz-Montero, "Heat flux in a granular gas".
//!
//! Layers, each depending only on the ones above it in this list:
//! - numerics and the model: [`error`] (typed errors), [`uncertainty`] (bounds, standard
//!   errors, statistical means, the parts of a reported value's error by kind and the rule that
//!   makes the printed bar), [`quadrature`] (Gauss rules),
//!   [`model`] (dimension, restitution, the reference state chi, the Laguerre-Burnett basis with
//!   its constants, zonal harmonics and drift matrix);
//! - collision engines: [`collision`] (block assembly: exact Gauss, Monte Carlo, beta tabulation);
//! - physics built on the blocks: [`hcs`] (self-consistent cooling state), [`hcs_moments`]
//!   (the cooling state's Sonine coefficients a_2..a_6 and zeta0 measured by DSMC: a committed
//!   table interpolated in alpha with its error; on the model only), [`hcs_radial`] (the cooling
//!   state without Sonine truncation: the radial HCS equation solved spectrally with its
//!   exponential tail, exact a_2..a_20 and zeta0 with grid bars; on the model only), [`spectrum`]
//!   (eigen-decompositions, hydrodynamic modes), [`references`] (closed forms, on the model only),
//!   [`verdict`] (the rules that judge a sequence in N: statuses, error bars, breakdowns; on plain
//!   numbers only), [`transport`] (kappa*, mu*, eta* from the full operator, each with its
//!   verdict), [`convergence`] (studies in N and theta, the deterministic `--basis auto`),
//!   [`report`] (the transport report: the reference state used, its part of the error, the
//!   printed bar; what `sonine transport` prints), [`coefficients`] (the one home of certified
//!   kappa*, mu* for (d, alpha, reference), which profile and dsmc take), [`operator`] (the
//!   Galerkin blocks, their eigenvectors, the Green-Kubo vectors and the basis handed out whole,
//!   for programs that build on them: the Python package's `sonine.operator`),
//!   [`modes`] (hydrodynamic modes at finite
//!   wavenumber: the spectrum of Lambda - i k c_z, critical wavenumbers, Navier-Stokes
//!   comparison);
//! - applications: [`ode`] (adaptive Runge-Kutta integration, no physics) and [`profile`]
//!   (steady Navier-Stokes profile of the open vibrated gas, on coefficients).
//! - an independent check: [`dsmc`] (particle simulations of the cooling state and of the
//!   vibrated gas; the comparison values come from [`hcs`], [`references`] and [`coefficients`]).
//!
//! The command line is the `cli` module (`src/cli/`, behind the default `cli` feature; the two
//! binaries are thin entry points over it). No physics module uses it, and
//! `cargo build --lib --no-default-features` builds the library without clap, indicatif,
//! serde_json or csv. Wall-clock timing lives there too (`cli::benchmark`): the library does
//! physics, not timing.
#[cfg(feature = "cli")]
pub mod cli;
pub mod coefficients;
pub mod collision;
pub mod convergence;
pub mod dsmc;
pub mod error;
pub mod hcs;
pub mod hcs_moments;
pub mod hcs_radial;
pub mod model;
pub mod modes;
pub mod ode;
pub mod operator;
pub mod profile;
pub mod quadrature;
pub mod references;
pub mod report;
pub mod spectrum;
pub mod transport;
pub mod uncertainty;
pub mod verdict;

pub use error::{Result, SonineError};

// The command line (src/cli/) names the library `sonine::`, as an outside crate would.
#[cfg(feature = "cli")]
extern crate self as sonine;
