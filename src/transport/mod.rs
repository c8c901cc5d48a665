//! Navier-Stokes transport coefficients from the full linearised operator (docs/theory.md section 6).
//!
//! Green-Kubo forms (4.3)-(4.7) with Sigma(c) = (c^2 - (d+2)/2) c, in the Galerkin blocks:
//!
//!   kappa~ = -(1/2) y_S^T (Lambda1 + zeta0/2)^(-1) P x_3,           x_3 <-> c xi3,
//!   mu~    = -y_S^T Lambda1^(-1) P x_1 + 2 kappa~,                  x_1 <-> c xi1,
//!   eta~   = -(|S|/(d(d+2))) y_D^T (Lambda2 - zeta0/2)^(-1) x_2,   x_2 <-> c c xi2 (l = 2 part),
//!
//! where y are the test-side coefficients of Sigma_z and c^2 Y_2m, x the trial-side coefficients,
//! and P = 1 - r_m l_m^H / (l_m^H r_m) removes the momentum mode (eigenvalue ~ +zeta0/2, right and
//! left eigenvectors r_m, l_m from one decomposition) that makes the time integrals grow; Sigma
//! annihilates it only in the continuum. The plateau (long-time limit) exists only if every other
//! l = 1 eigenvalue has Re < -zeta0/2 (kappa; mu needs that and Re < 0) and every l = 2 eigenvalue
//! has Re < zeta0/2 (eta); otherwise a [`Coefficient::NoPlateau`] names the offending eigenvalue.
//!
//! Every coefficient leaves this module with a verdict (docs/verdicts.md): [`transport`] and
//! [`sweep`] evaluate the leading n x n sub-blocks n = 1..N of the same exact assembly (the basis
//! is hierarchical) and judge the sequence with [`crate::verdict::fixed`]; [`transport_batches`]
//! gives statistical engines' batch means with their standard errors. The raw values at one N
//! ([`evaluate`], [`raw`]) are the low-level layer studies and benchmarks build on.
//!
//! Reduced coefficients: kappa* = kappa~/kappa~0, mu* = n mu/(T kappa0) = mu~/kappa~0,
//! eta* = eta~/eta~0 with the elastic first-Sonine values kappa~0, eta~0 of
//! [`crate::references`]. The seed's (4.2) writes mu = m l v0^3 mu~; the correct kinetic-energy-flux
//! normalisation is mu = (m/2) l v0^3 mu~ (docs/theory.md section 6), i.e. the seed drops a factor 1/2.
//!
//! Files by concern: `quantities` (what is asked for and returned per coefficient),
//! Green-Kubo vectors and solves (`greenkubo`: [`evaluate`], curves), certification
//! (`certify`: [`certify`], [`check_basis`], [`transport`], [`raw`]), alpha sweeps (`sweep`) and
//! batch estimates of statistical engines (`batches`). Every public item is re-exported here.

mod batches;
mod certify;
mod greenkubo;
mod quantities;
mod sweep;

pub use crate::model::reference::ReferenceSpec;
pub use crate::verdict::Status;
pub use batches::{transport_batches, BatchEstimate};
pub use certify::{certify, check_basis, raw, transport, Transport};
pub use greenkubo::{evaluate, green_kubo_vectors, solves, Curves, Evaluation, GreenKuboVectors};
pub use quantities::{Coefficient, Diagnostics, Margins, Quantities, Quantity};

/// The verdict on one transport coefficient (docs/verdicts.md).
pub type Verdict = crate::verdict::Verdict<Quantity>;
pub use sweep::sweep;
