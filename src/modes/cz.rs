//! The exact matrix of c_z in the Laguerre-Burnett basis (docs/modes.md, "The streaming matrix").
//!
//! With k along z the streaming operator c_z = c cos(theta) couples angular momentum l to l +- 1
//! at fixed m. In the orthonormal basis psi_nlm = M R_nl Y_lm, phi_nlm = R_nl Y_lm (R_nl =
//! sqrt(2 pi^(d/2)) c^l p_n(c^2), p_n with positive leading coefficient) the element
//! <phi_(n', l+1, m), c_z psi_(n, l, m)> factorises into
//!
//! - radial: int x^(a+1) e^(-x) p^(a+1)_n' p^(a)_n dx = sqrt(n + l + d/2) delta_(n'n)
//!   + sqrt(n) delta_(n', n-1), a = l + d/2 - 1 (from L^(a)_n = L^(a+1)_n - L^(a+1)_(n-1));
//! - angular: d = 3, <Y_(l+1,m)|cos theta|Y_lm> = sqrt(((l+1)^2 - m^2)/((2l+3)(2l+1)));
//!   d = 2, <Y_(l+1)|cos phi|Y_l> = 1/2 for l >= 1 and 1/sqrt(2) for l = 0 (Y_0 = 1/sqrt(2 pi),
//!   Y_l = cos(l phi)/sqrt(pi) or sin(l phi)/sqrt(pi)).
//!
//! The matrix is real symmetric (the basis is orthonormal for the weight 1/M). With the basis
//! scale theta (psi^theta(c) = theta^(-d/2) psi(c/sqrt theta), phi^theta(c) = phi(c/sqrt theta))
//! the substitution c = sqrt(theta) u gives C^theta = sqrt(theta) C^1.

use crate::error::{Result, SonineError};
use crate::model::check_dim;
use faer::Mat;

/// The two angular sectors of Lambda - i k c_z with k along z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sector {
    /// m = 0 (d = 2: the cos sector): density, temperature and longitudinal momentum.
    Longitudinal,
    /// m = 1 (d = 2: the sin sector): the transverse momentum (shear) modes.
    Shear,
}

impl Sector {
    /// |m| of the sector; l runs from m to L.
    pub fn m(self) -> usize {
        match self {
            Sector::Longitudinal => 0,
            Sector::Shear => 1,
        }
    }

    /// Short name ("longitudinal", "shear").
    pub fn name(self) -> &'static str {
        match self {
            Sector::Longitudinal => "longitudinal",
            Sector::Shear => "shear",
        }
    }
}

/// Radial factor <n', l+1| c |n, l> = sqrt(n + l + d/2) delta_(n'n) + sqrt(n) delta_(n', n-1)
/// (dimensionless; velocities in units of v0), `row` = n', `col` = n.
pub fn cz_radial(d: usize, l: usize, row: usize, col: usize) -> f64 {
    if row == col {
        ((col + l) as f64 + d as f64 / 2.0).sqrt()
    } else if row + 1 == col {
        (col as f64).sqrt()
    } else {
        0.0
    }
}

/// Angular factor <Y_(l+1,m)| c_z/c |Y_(l,m)> of sector `m` (requires l >= m):
/// d = 3, sqrt(((l+1)^2 - m^2)/((2l+3)(2l+1))); d = 2, 1/sqrt(2) for l = 0, else 1/2.
pub fn cz_angular(d: usize, l: usize, m: usize) -> Result<f64> {
    check_dim(d)?;
    if m > 1 || l < m {
        return Err(SonineError::InvalidParameter(format!(
            "angular factor needs m in {{0, 1}} and l >= m, got l = {l}, m = {m}"
        )));
    }
    Ok(if d == 3 {
        let (lf, mf) = (l as f64, m as f64);
        (((lf + 1.0).powi(2) - mf * mf) / ((2.0 * lf + 3.0) * (2.0 * lf + 1.0))).sqrt()
    } else if l == 0 {
        std::f64::consts::FRAC_1_SQRT_2
    } else {
        0.5
    })
}

/// Position of (l, n) in the sector's ordering: blocks l = m..=L, N radial functions each.
pub fn index(sector: Sector, basis: usize, l: usize, n: usize) -> usize {
    (l - sector.m()) * basis + n
}

/// The real symmetric matrix C_(ij) = <phi_i, c_z psi_j> of one sector, truncated at N radial
/// functions and l <= `lmax`, basis scale theta (C^theta = sqrt(theta) C^1), ordered as
/// [`index`]. Dimension N (lmax - m + 1).
pub fn cz_matrix(
    d: usize,
    sector: Sector,
    basis: usize,
    lmax: usize,
    theta: f64,
) -> Result<Mat<f64>> {
    check_dim(d)?;
    let m = sector.m();
    if lmax < m {
        return Err(SonineError::InvalidParameter(format!(
            "the {} sector needs l_max >= {m}, got {lmax}",
            sector.name()
        )));
    }
    if basis == 0 {
        return Err(SonineError::InvalidBasis {
            got: 0,
            max: crate::model::basis::MAX_BASIS,
        });
    }
    if !(theta.is_finite() && theta > 0.0) {
        return Err(SonineError::InvalidTheta {
            got: theta,
            min: 0.0,
            max: f64::INFINITY,
        });
    }
    let dim = basis * (lmax - m + 1);
    let st = theta.sqrt();
    let mut c = Mat::<f64>::zeros(dim, dim);
    for l in m..lmax {
        let ang = cz_angular(d, l, m)? * st;
        for n in 0..basis {
            for np in n.saturating_sub(1)..=n {
                let v = ang * cz_radial(d, l, np, n);
                let (i, j) = (index(sector, basis, l + 1, np), index(sector, basis, l, n));
                c[(i, j)] = v;
                c[(j, i)] = v;
            }
        }
    }
    Ok(c)
}
