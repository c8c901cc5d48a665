//! Hydrodynamic modes at finite wavenumber: the spectrum of Lambda - i k c_z (seed (2.19)).
//!
//! A perturbation delta chi(k, c, s) e^(i k z) of the homogeneous cooling state obeys
//! d/ds delta chi = (Lambda - i k c_z) delta chi (k in units of 1/l, s the scaled time of (2.8)).
//! Rotations about k conserve m, so the operator splits into sectors m = 0 (longitudinal:
//! density, temperature, longitudinal momentum) and m = 1 (shear); in the Laguerre-Burnett basis
//! truncated at N radial functions and m <= l <= L it is the block-tridiagonal matrix
//!
//!   H(k) = diag(Lambda^(m), ..., Lambda^(L)) - i k C,
//!
//! with the collision blocks Lambda^(l) of [`crate::collision`] (the same for every m) and the
//! exact streaming matrix C of [`cz`]. The hydrodynamic branches are the eigenvalues continuously
//! connected to 0, -zeta0/2 (l = 0) and +zeta0/2 (l = 1) at k = 0; they are followed in k
//! ([`follow`](mod@follow)), expanded to O(k^2) by perturbation theory ([`perturbation`]) and compared with
//! the Navier-Stokes modes built from the same operator's kappa*, mu*, eta* ([`ns`]).
//! docs/modes.md states the theory, the matching rules and the verdicts.

pub mod cz;
pub mod eigen;
pub mod follow;
pub mod ns;
pub mod perturbation;
pub mod run;
pub mod study;

pub use crate::verdict::Status;
pub use cz::{cz_matrix, Sector};
pub use follow::{follow, Branch, Crossing, FollowOptions, Followed};
pub use perturbation::{expand, BranchName, Expansion, Pencil, StartMode};
pub use run::{from_assembly, modes, ModesRequest, ModesResult};
pub use study::{study, ModesStudy, ModesStudyRequest};

use crate::collision::Assembly;
use crate::error::{Result, SonineError};
use crate::spectrum;
use faer::{c64, Mat};

/// The operator Lambda - i k C of one sector, truncated at N radial functions and l <= L.
#[derive(Clone, Debug)]
pub struct ModeOperator {
    /// Dimension d.
    pub d: usize,
    /// Sector (m = 0 or 1).
    pub sector: Sector,
    /// Radial functions per l.
    pub basis: usize,
    /// Largest l.
    pub lmax: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// Cooling rate zeta0 of the reference state.
    pub zeta0: f64,
    /// Collision blocks Lambda^(l), l = m..=L.
    blocks: Vec<Mat<f64>>,
    /// Streaming matrix C (real symmetric).
    cz: Mat<f64>,
}

impl ModeOperator {
    /// Build the sector's operator from assembled blocks: needs every l in m..=lmax, and
    /// lmax >= m + 1 (otherwise c_z couples nothing).
    pub fn new(asm: &Assembly, sector: Sector, lmax: usize) -> Result<Self> {
        let m = sector.m();
        if lmax < m + 1 {
            return Err(SonineError::InvalidParameter(format!(
                "the {} sector needs l_max >= {}, got {lmax}",
                sector.name(),
                m + 1
            )));
        }
        let mut blocks = Vec::new();
        for l in m..=lmax {
            let b = asm.block(l).ok_or_else(|| {
                SonineError::InvalidParameter(format!(
                    "the {} sector up to l = {lmax} needs block l = {l}, which was not assembled",
                    sector.name()
                ))
            })?;
            blocks.push(b.lambda.clone());
        }
        Ok(Self {
            d: asm.d,
            sector,
            basis: asm.basis,
            lmax,
            theta: asm.theta,
            zeta0: asm.zeta0,
            cz: cz_matrix(asm.d, sector, asm.basis, lmax, asm.theta)?,
            blocks,
        })
    }

    /// The same operator at a smaller N and/or L (exact: the basis is hierarchical in both).
    pub fn truncate(&self, basis: usize, lmax: usize) -> Result<Self> {
        let m = self.sector.m();
        if basis == 0 || basis > self.basis {
            return Err(SonineError::InvalidBasis {
                got: basis,
                max: self.basis,
            });
        }
        if lmax < m + 1 || lmax > self.lmax {
            return Err(SonineError::InvalidBlock {
                got: lmax,
                max: self.lmax,
            });
        }
        let blocks = self.blocks[..=lmax - m]
            .iter()
            .map(|b| Mat::from_fn(basis, basis, |i, j| b[(i, j)]))
            .collect();
        Ok(Self {
            basis,
            lmax,
            blocks,
            cz: cz_matrix(self.d, self.sector, basis, lmax, self.theta)?,
            ..self.clone()
        })
    }

    /// Matrix size N (L - m + 1).
    pub fn size(&self) -> usize {
        self.basis * (self.lmax - self.sector.m() + 1)
    }

    /// The collision block Lambda^(l) (None outside m..=L).
    pub fn block(&self, l: usize) -> Option<&Mat<f64>> {
        l.checked_sub(self.sector.m())
            .and_then(|i| self.blocks.get(i))
    }

    /// The streaming matrix C.
    pub fn streaming(&self) -> &Mat<f64> {
        &self.cz
    }

    /// The pencil H(k) = Lambda + k (-i C).
    pub fn pencil(&self) -> Pencil {
        let n = self.size();
        let nb = self.basis;
        let mut h0 = Mat::<c64>::zeros(n, n);
        for (b, blk) in self.blocks.iter().enumerate() {
            for i in 0..nb {
                for j in 0..nb {
                    h0[(b * nb + i, b * nb + j)] = c64::new(blk[(i, j)], 0.0);
                }
            }
        }
        Pencil {
            h0,
            h1: Mat::from_fn(n, n, |i, j| c64::new(0.0, -self.cz[(i, j)])),
            h2: Mat::zeros(n, n),
        }
    }

    /// Lambda - i k C at k >= 0 (units 1/l).
    pub fn matrix(&self, k: f64) -> Result<Mat<c64>> {
        check_k(k)?;
        Ok(self.pencil().at(k))
    }

    /// Eigenvalues of Lambda - i k C, sorted by decreasing real part (ties: decreasing Im).
    pub fn eigenvalues(&self, k: f64) -> Result<Vec<c64>> {
        let mut v = eigen::eigenvalues_complex(&self.matrix(k)?)?;
        v.sort_by(|a, b| {
            b.re.partial_cmp(&a.re)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(b.im.partial_cmp(&a.im).unwrap_or(std::cmp::Ordering::Equal))
        });
        Ok(v)
    }

    /// The k = 0 hydrodynamic eigenpairs, embedded in the sector: density (nearest 0) and
    /// temperature (nearest -zeta0/2) of Lambda^(0), momentum (nearest +zeta0/2) of Lambda^(1)
    /// for m = 0; shear (nearest +zeta0/2 of Lambda^(1)) for m = 1.
    pub fn start_modes(&self) -> Result<Vec<StartMode>> {
        let n = self.size();
        let nb = self.basis;
        let mut out = Vec::new();
        let wanted: &[(usize, BranchName, usize)] = match self.sector {
            Sector::Longitudinal => &[
                (0, BranchName::Density, 0),
                (0, BranchName::Temperature, 1),
                (1, BranchName::Momentum, 0),
            ],
            Sector::Shear => &[(1, BranchName::Shear, 0)],
        };
        for l in [0usize, 1] {
            let Some(blk) = self.block(l) else { continue };
            let e = spectrum::eigen(blk)?;
            let modes = spectrum::hydrodynamic_modes(l, &e.values, self.zeta0);
            let (r, lft) = (e.right.as_ref(), e.left.as_ref());
            let (Some(r), Some(lft)) = (r, lft) else {
                return Err(SonineError::LinearAlgebra("no eigenvectors".into()));
            };
            for &(wl, name, pos) in wanted {
                if wl != l {
                    continue;
                }
                let hm = modes.get(pos).ok_or_else(|| {
                    SonineError::LinearAlgebra(format!("block l = {l} has no {} mode", name.name()))
                })?;
                let off = (l - self.sector.m()) * nb;
                let mut right = vec![c64::new(0.0, 0.0); n];
                let mut left = vec![c64::new(0.0, 0.0); n];
                for i in 0..nb {
                    right[off + i] = r[(i, hm.index)];
                    left[off + i] = lft[(i, hm.index)];
                }
                out.push(StartMode {
                    name,
                    value: e.values[hm.index],
                    right,
                    left,
                });
            }
        }
        Ok(out)
    }
}

/// Validate a wavenumber: finite and >= 0 (the spectrum at -k is the complex conjugate).
pub fn check_k(k: f64) -> Result<f64> {
    if k.is_finite() && k >= 0.0 {
        Ok(k)
    } else {
        Err(SonineError::InvalidParameter(format!(
            "wavenumber k must be finite and >= 0, got {k}"
        )))
    }
}
