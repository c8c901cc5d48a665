//! Linearised Navier-Stokes modes of the cooling gas in the units of the kinetic operator
//! (docs/modes.md, "Navier-Stokes comparison").
//!
//! Fields rho = delta n/n, th = delta T/T, w = delta u_z/v0 (longitudinal) and the transverse
//! velocity (shear), Fourier mode e^(i k z), k in units of 1/l, time s of seed (2.8):
//!
//!   shear:        lambda = zeta0/2 - eta~ k^2,
//!   longitudinal: d/ds (rho, th, w) = M(k) (rho, th, w),
//!   M = [[0, 0, -i k],
//!        [-(zeta0 + (2/d) mu~ k^2), -(zeta0/2 + (2/d) kappa~ k^2), -(2/d) i k],
//!        [-i k/2, -i k/2, zeta0/2 - (2(d-1)/d) eta~ k^2]],
//!
//! with the Green-Kubo coefficients kappa~ = kappa* kappa~0, mu~ = mu* kappa~0,
//! eta~ = eta* eta~0. Thresholds (Re lambda = 0): shear k^2 = zeta0/(2 eta~); longitudinal
//! det M = (k^2/2)(zeta0/2 + (2/d)(mu~ - kappa~) k^2) = 0, i.e. k^2 = d zeta0/(4(kappa~ - mu~)).

use super::cz::Sector;
use super::perturbation::{BranchName, Pencil, StartMode};
use faer::{c64, Mat};

/// Green-Kubo transport coefficients in the seed's units (kappa~, mu~, eta~, not reduced).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NsCoefficients {
    /// kappa~ = kappa* kappa~0.
    pub kappa: f64,
    /// mu~ = mu* kappa~0.
    pub mu: f64,
    /// eta~ = eta* eta~0.
    pub eta: f64,
}

fn c(re: f64, im: f64) -> c64 {
    c64::new(re, im)
}

/// The Navier-Stokes pencil M(k) = M0 + k M1 + k^2 M2 of a sector (3 x 3 longitudinal, 1 x 1 shear).
pub fn pencil(d: usize, sector: Sector, zeta0: f64, t: &NsCoefficients) -> Pencil {
    let df = d as f64;
    match sector {
        Sector::Shear => Pencil {
            h0: Mat::from_fn(1, 1, |_, _| c(0.5 * zeta0, 0.0)),
            h1: Mat::zeros(1, 1),
            h2: Mat::from_fn(1, 1, |_, _| c(-t.eta, 0.0)),
        },
        Sector::Longitudinal => {
            let mut h0 = Mat::<c64>::zeros(3, 3);
            h0[(1, 0)] = c(-zeta0, 0.0);
            h0[(1, 1)] = c(-0.5 * zeta0, 0.0);
            h0[(2, 2)] = c(0.5 * zeta0, 0.0);
            let mut h1 = Mat::<c64>::zeros(3, 3);
            h1[(0, 2)] = c(0.0, -1.0);
            h1[(1, 2)] = c(0.0, -2.0 / df);
            h1[(2, 0)] = c(0.0, -0.5);
            h1[(2, 1)] = c(0.0, -0.5);
            let mut h2 = Mat::<c64>::zeros(3, 3);
            h2[(1, 0)] = c(-2.0 / df * t.mu, 0.0);
            h2[(1, 1)] = c(-2.0 / df * t.kappa, 0.0);
            h2[(2, 2)] = c(-2.0 * (df - 1.0) / df * t.eta, 0.0);
            Pencil { h0, h1, h2 }
        }
    }
}

/// The k = 0 hydrodynamic eigenpairs of M0: density (right (1, -2, 0), left (1, 0, 0),
/// eigenvalue 0), temperature ((0, 1, 0), (2, 1, 0), -zeta0/2), momentum ((0, 0, 1), (0, 0, 1),
/// +zeta0/2); shear: the scalar +zeta0/2.
pub fn start_modes(sector: Sector, zeta0: f64) -> Vec<StartMode> {
    let v = |a: f64, b: f64, cc: f64| vec![c(a, 0.0), c(b, 0.0), c(cc, 0.0)];
    match sector {
        Sector::Shear => vec![StartMode {
            name: BranchName::Shear,
            value: c(0.5 * zeta0, 0.0),
            right: vec![c(1.0, 0.0)],
            left: vec![c(1.0, 0.0)],
        }],
        Sector::Longitudinal => vec![
            StartMode {
                name: BranchName::Density,
                value: c(0.0, 0.0),
                right: v(1.0, -2.0, 0.0),
                left: v(1.0, 0.0, 0.0),
            },
            StartMode {
                name: BranchName::Temperature,
                value: c(-0.5 * zeta0, 0.0),
                right: v(0.0, 1.0, 0.0),
                left: v(2.0, 1.0, 0.0),
            },
            StartMode {
                name: BranchName::Momentum,
                value: c(0.5 * zeta0, 0.0),
                right: v(0.0, 0.0, 1.0),
                left: v(0.0, 0.0, 1.0),
            },
        ],
    }
}

/// Shear threshold k = sqrt(zeta0/(2 eta~)) (None when zeta0 <= 0 or eta~ <= 0: no unstable range).
pub fn shear_threshold(zeta0: f64, t: &NsCoefficients) -> Option<f64> {
    (zeta0 > 0.0 && t.eta > 0.0).then(|| (zeta0 / (2.0 * t.eta)).sqrt())
}

/// Longitudinal threshold k = sqrt(d zeta0/(4(kappa~ - mu~))) (None when zeta0 <= 0 or
/// kappa~ <= mu~).
pub fn longitudinal_threshold(d: usize, zeta0: f64, t: &NsCoefficients) -> Option<f64> {
    let dk = t.kappa - t.mu;
    (zeta0 > 0.0 && dk > 0.0).then(|| (d as f64 * zeta0 / (4.0 * dk)).sqrt())
}
