//! Spectrum of the Galerkin blocks Lambda^(l) (docs/theory.md section 3).
//!
//! Eigenvalues lambda (rates per unit of the scaled time s of (2.8)), optionally with left and
//! right eigenvectors y, x (y^H Lambda = lambda y^H, Lambda x = lambda x, |x| = |y| = 1) and the
//! eigenvalue condition numbers kappa(lambda) = 1/|y^H x|. The hydrodynamic modes (2.16) are
//! identified by proximity to their exact values: density 0 and temperature -zeta0/2 in l = 0,
//! momentum +zeta0/2 in l = 1. In a truncated basis only the density mode (mass conservation) and
//! the momentum mode (momentum conservation: the test function c is a collision invariant, so
//! Lambda^(1)^T e_0 = (zeta0/2) e_0) are exact; the temperature mode's deviation measures the
//! quality of the reference state and of the truncation.

use crate::error::{Result, SonineError};
use faer::{c64, Mat};

/// Eigen-decomposition of one real block, eigenvalues sorted by decreasing real part
/// (ties: decreasing imaginary part).
#[derive(Clone, Debug)]
pub struct Eigen {
    /// Eigenvalues lambda_i.
    pub values: Vec<c64>,
    /// Right eigenvectors as columns (unit 2-norm), if computed.
    pub right: Option<Mat<c64>>,
    /// Left eigenvectors as columns (unit 2-norm, y^H A = lambda y^H), if computed.
    pub left: Option<Mat<c64>>,
    /// Condition numbers 1/|y_i^H x_i|, if eigenvectors were computed.
    pub condition: Option<Vec<f64>>,
}

fn check_finite(a: &Mat<f64>) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(SonineError::LinearAlgebra(
                    "matrix has a non-finite entry".into(),
                ));
            }
        }
    }
    Ok(())
}

fn order(values: &[c64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..values.len()).collect();
    idx.sort_by(|&a, &b| {
        let (x, y) = (values[a], values[b]);
        y.re.partial_cmp(&x.re)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(y.im.partial_cmp(&x.im).unwrap_or(std::cmp::Ordering::Equal))
    });
    idx
}

/// Eigenvalues only (no eigenvectors are formed).
pub fn eigenvalues(a: &Mat<f64>) -> Result<Vec<c64>> {
    check_finite(a)?;
    let v = a
        .eigenvalues()
        .map_err(|e| SonineError::LinearAlgebra(format!("eigenvalue solver: {e:?}")))?;
    let idx = order(&v);
    Ok(idx.into_iter().map(|i| v[i]).collect())
}

/// Full decomposition with left and right eigenvectors from one call
/// (`faer::linalg::evd::evd_cplx`), so left and right vectors are paired by construction.
pub fn eigen(a: &Mat<f64>) -> Result<Eigen> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd;
    check_finite(a)?;
    let n = a.nrows();
    let ac = Mat::<c64>::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0));
    let mut s = faer::diag::Diag::<c64>::zeros(n);
    let mut ul = Mat::<c64>::zeros(n, n);
    let mut ur = Mat::<c64>::zeros(n, n);
    let par = faer::Par::Seq;
    let scratch = evd::evd_scratch::<c64>(
        n,
        evd::ComputeEigenvectors::Yes,
        evd::ComputeEigenvectors::Yes,
        par,
        Default::default(),
    );
    let mut buf = MemBuffer::new(scratch);
    evd::evd_cplx(
        ac.as_ref(),
        s.as_mut(),
        Some(ul.as_mut()),
        Some(ur.as_mut()),
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|e| SonineError::LinearAlgebra(format!("eigen-decomposition: {e:?}")))?;
    let vals: Vec<c64> = (0..n).map(|i| s[i]).collect();
    let idx = order(&vals);
    let mut right = Mat::<c64>::zeros(n, n);
    let mut left = Mat::<c64>::zeros(n, n);
    let mut cond = Vec::with_capacity(n);
    for (k, &i) in idx.iter().enumerate() {
        let nr = (0..n).map(|r| ur[(r, i)].norm_sqr()).sum::<f64>().sqrt();
        let nl = (0..n).map(|r| ul[(r, i)].norm_sqr()).sum::<f64>().sqrt();
        for r in 0..n {
            right[(r, k)] = ur[(r, i)] / nr;
            left[(r, k)] = ul[(r, i)] / nl;
        }
        let dot: c64 = (0..n).map(|r| left[(r, k)].conj() * right[(r, k)]).sum();
        cond.push(1.0 / dot.norm());
    }
    Ok(Eigen {
        values: idx.iter().map(|&i| vals[i]).collect(),
        right: Some(right),
        left: Some(left),
        condition: Some(cond),
    })
}

/// One identified hydrodynamic mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HydroMode {
    /// "density", "temperature" or "momentum".
    pub mode: &'static str,
    /// Exact value (2.16): 0, -zeta0/2 or +zeta0/2.
    pub expected: f64,
    /// Closest eigenvalue [re, im].
    pub found: [f64; 2],
    /// |found - expected|.
    pub deviation: f64,
    /// Position of the eigenvalue in the sorted list.
    pub index: usize,
    /// True when the closest eigenvalue is farther from the exact value than a quarter of
    /// zeta0/2 (or 1e-6 at zeta0 = 0): the identification is then doubtful, typically because the
    /// expansion is breaking down (docs/theory.md section 8).
    pub suspect: bool,
}

/// Identify the hydrodynamic modes of block l among sorted eigenvalues (2.16).
/// Returns an empty list for l >= 2.
pub fn hydrodynamic_modes(l: usize, values: &[c64], zeta0: f64) -> Vec<HydroMode> {
    let targets: &[(&'static str, f64)] = match l {
        0 => &[("density", 0.0), ("temperature", -0.5 * zeta0)],
        1 => &[("momentum", 0.5 * zeta0)],
        _ => &[],
    };
    let mut used = vec![false; values.len()];
    let mut out = Vec::new();
    for &(mode, expected) in targets {
        let best = values
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .min_by(|(_, a), (_, b)| {
                let da = (**a - c64::new(expected, 0.0)).norm();
                let db = (**b - c64::new(expected, 0.0)).norm();
                da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
            });
        if let Some((i, v)) = best {
            used[i] = true;
            out.push(HydroMode {
                mode,
                expected,
                found: [v.re, v.im],
                deviation: (*v - c64::new(expected, 0.0)).norm(),
                index: i,
                suspect: (*v - c64::new(expected, 0.0)).norm() > (0.125 * zeta0.abs()).max(1e-6),
            });
        }
    }
    out
}
