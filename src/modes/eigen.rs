//! Dense complex eigen-decomposition with left and right eigenvectors (faer `evd_cplx`, run
//! sequentially so that it can sit inside rayon tasks).
//!
//! For a complex matrix H: H x_i = lambda_i x_i, y_i^H H = lambda_i y_i^H, |x_i| = |y_i| = 1.

use crate::error::{Result, SonineError};
use faer::{c64, Mat};

/// Eigenvalues with unit-norm right and left eigenvectors (columns), in faer's order.
#[derive(Clone, Debug)]
pub struct ComplexEigen {
    /// lambda_i.
    pub values: Vec<c64>,
    /// Right eigenvectors x_i (columns, |x_i| = 1).
    pub right: Mat<c64>,
    /// Left eigenvectors y_i (columns, y_i^H H = lambda_i y_i^H, |y_i| = 1).
    pub left: Mat<c64>,
}

fn finite(a: &Mat<c64>) -> bool {
    (0..a.ncols())
        .all(|j| (0..a.nrows()).all(|i| a[(i, j)].re.is_finite() && a[(i, j)].im.is_finite()))
}

/// Full decomposition of a square complex matrix (left and right vectors from one call).
pub fn eigen_complex(a: &Mat<c64>) -> Result<ComplexEigen> {
    if a.nrows() != a.ncols() {
        return Err(SonineError::InvalidParameter(
            "eigen-decomposition needs a square matrix".into(),
        ));
    }
    if !finite(a) {
        return Err(SonineError::LinearAlgebra(
            "matrix has a non-finite entry".into(),
        ));
    }
    let n = a.nrows();
    let (sv, mut ul, mut ur) = crate::spectrum::evd_left_right(a)?;
    for j in 0..n {
        for m in [&mut ur, &mut ul] {
            let nr = (0..n).map(|r| m[(r, j)].norm_sqr()).sum::<f64>().sqrt();
            if nr > 0.0 {
                for r in 0..n {
                    m[(r, j)] /= nr;
                }
            }
        }
    }
    let values = sv;
    if values
        .iter()
        .any(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(SonineError::LinearAlgebra(
            "eigen-decomposition returned a non-finite eigenvalue".into(),
        ));
    }
    Ok(ComplexEigen {
        values,
        right: ur,
        left: ul,
    })
}

/// Eigenvalues only.
pub fn eigenvalues_complex(a: &Mat<c64>) -> Result<Vec<c64>> {
    if !finite(a) {
        return Err(SonineError::LinearAlgebra(
            "matrix has a non-finite entry".into(),
        ));
    }
    a.eigenvalues()
        .map_err(|e| SonineError::LinearAlgebra(format!("eigenvalue solver: {e:?}")))
}

/// x^H y.
pub fn dot(x: &[c64], y: &[c64]) -> c64 {
    x.iter().zip(y).map(|(a, b)| a.conj() * b).sum()
}

/// Column j of a matrix as a vector.
pub fn column(m: &Mat<c64>, j: usize) -> Vec<c64> {
    (0..m.nrows()).map(|i| m[(i, j)]).collect()
}

/// y = A x.
pub fn apply(a: &Mat<c64>, x: &[c64]) -> Vec<c64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum())
        .collect()
}

/// y^H A (as the vector (A^H y)).
pub fn apply_left(a: &Mat<c64>, y: &[c64]) -> Vec<c64> {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].conj() * y[i]).sum())
        .collect()
}
