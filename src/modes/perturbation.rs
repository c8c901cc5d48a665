//! Small-k expansion of the hydrodynamic eigenvalues of a matrix pencil
//! H(k) = H0 + k H1 + k^2 H2 (docs/modes.md, "Perturbation theory").
//!
//! For an eigenvalue lambda0 of H0 with right/left eigenvectors x, y (y^H x = 1):
//!
//!   lambda(k) = lambda0 + k y^H H1 x + k^2 y^H (H2 + H1 S H1) x + O(k^3),
//!   S = Q (lambda0 - H0)^(-1) Q,   Q = 1 - x y^H,
//!
//! the reduced resolvent on the complementary invariant subspace. A cluster of p (numerically)
//! equal eigenvalues (the elastic density, temperature and longitudinal momentum modes, all 0) is
//! treated by degenerate theory: with X, Y biorthonormal bases of the cluster, the first-order
//! matrix F = Y^H H1 X is diagonalised, F v_i = mu_i v_i, w_i^H F = mu_i w_i^H, and for distinct
//! mu_i each branch gets lambda1 = mu_i and lambda2 = w_i^H Y^H (H2 + H1 S H1) X v_i with S
//! reduced on the complement of the whole cluster. The zeroth-order vectors X v_i are the ones a
//! branch is connected to, and they start the branch following.

use super::eigen::{apply, apply_left, column, dot, eigen_complex};
use crate::error::{Result, SonineError};
use faer::prelude::Solve;
use faer::{c64, Mat};

/// H(k) = H0 + k H1 + k^2 H2 (complex, square, same size).
#[derive(Clone, Debug)]
pub struct Pencil {
    /// H0 (the k = 0 operator).
    pub h0: Mat<c64>,
    /// H1 (first-order coupling, -i C_z for the kinetic operator).
    pub h1: Mat<c64>,
    /// H2 (second-order part; zero for the kinetic operator).
    pub h2: Mat<c64>,
}

impl Pencil {
    /// Matrix size.
    pub fn size(&self) -> usize {
        self.h0.nrows()
    }

    /// H(k).
    pub fn at(&self, k: f64) -> Mat<c64> {
        let n = self.size();
        let k2 = k * k;
        Mat::from_fn(n, n, |i, j| {
            self.h0[(i, j)] + self.h1[(i, j)] * k + self.h2[(i, j)] * k2
        })
    }
}

/// Names of the hydrodynamic branches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BranchName {
    /// Connected to the density mode lambda = 0 (l = 0) of the inelastic gas.
    Density,
    /// Connected to the temperature mode lambda = -zeta0/2 (l = 0).
    Temperature,
    /// Connected to the longitudinal momentum mode lambda = +zeta0/2 (l = 1, m = 0).
    Momentum,
    /// Connected to the transverse momentum mode lambda = +zeta0/2 (l = 1, m = 1).
    Shear,
    /// Elastic heat mode (first-order coefficient 0 in the degenerate m = 0 cluster).
    Heat,
    /// Sound mode with Im lambda > 0 (elastic cluster, or born where two real branches merge).
    SoundPlus,
    /// Sound mode with Im lambda < 0.
    SoundMinus,
}

impl BranchName {
    /// Output name ("density", "sound+", ...).
    pub fn name(self) -> &'static str {
        match self {
            BranchName::Density => "density",
            BranchName::Temperature => "temperature",
            BranchName::Momentum => "momentum",
            BranchName::Shear => "shear",
            BranchName::Heat => "heat",
            BranchName::SoundPlus => "sound+",
            BranchName::SoundMinus => "sound-",
        }
    }
}

/// A hydrodynamic eigenpair of H0 that a branch starts from.
#[derive(Clone, Debug)]
pub struct StartMode {
    /// Branch name (may be replaced by degenerate theory: heat, sound+, sound-).
    pub name: BranchName,
    /// Eigenvalue of H0.
    pub value: c64,
    /// Right eigenvector of H0.
    pub right: Vec<c64>,
    /// Left eigenvector of H0.
    pub left: Vec<c64>,
}

/// Small-k expansion of one branch: lambda(k) = lambda0 + lambda1 k + lambda2 k^2 + O(k^3).
#[derive(Clone, Debug)]
pub struct Expansion {
    /// Branch name.
    pub name: BranchName,
    /// lambda(0).
    pub lambda0: c64,
    /// First-order coefficient (0 for a non-degenerate mode of the kinetic operator).
    pub lambda1: c64,
    /// Second-order coefficient.
    pub lambda2: c64,
    /// Zeroth-order right eigenvector (unit norm) the branch is connected to.
    pub right: Vec<c64>,
    /// Matching left vector, normalised so that left^H right = 1.
    pub left: Vec<c64>,
}

/// Relative distance below which two start eigenvalues form one degenerate cluster.
pub const CLUSTER_TOL: f64 = 1e-8;

/// Expansions of all start modes; clusters of equal eigenvalues (within
/// `CLUSTER_TOL (1 + |lambda|)`) are treated by degenerate theory and renamed by the sign of Im mu
/// (sound+, sound-, heat) when they have more than one member.
pub fn expand(p: &Pencil, starts: &[StartMode]) -> Result<Vec<Expansion>> {
    let n = p.size();
    if starts
        .iter()
        .any(|s| s.right.len() != n || s.left.len() != n)
    {
        return Err(SonineError::InvalidParameter(
            "start vectors do not match the pencil size".into(),
        ));
    }
    // group into clusters
    let mut cluster_of = vec![usize::MAX; starts.len()];
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    for i in 0..starts.len() {
        if cluster_of[i] != usize::MAX {
            continue;
        }
        let c = clusters.len();
        cluster_of[i] = c;
        let mut members = vec![i];
        for j in i + 1..starts.len() {
            let tol = CLUSTER_TOL * (1.0 + starts[i].value.norm());
            if cluster_of[j] == usize::MAX && (starts[j].value - starts[i].value).norm() <= tol {
                cluster_of[j] = c;
                members.push(j);
            }
        }
        clusters.push(members);
    }
    let mut out = Vec::new();
    for members in &clusters {
        out.extend(expand_cluster(p, starts, members)?);
    }
    Ok(out)
}

fn small_mat(p: usize, f: impl Fn(usize, usize) -> c64) -> Mat<c64> {
    Mat::from_fn(p, p, f)
}

fn expand_cluster(p: &Pencil, starts: &[StartMode], members: &[usize]) -> Result<Vec<Expansion>> {
    let n = p.size();
    let q = members.len();
    let lam0 = members.iter().map(|&i| starts[i].value).sum::<c64>() / q as f64;
    let xs: Vec<&[c64]> = members
        .iter()
        .map(|&i| starts[i].right.as_slice())
        .collect();
    let ys: Vec<&[c64]> = members.iter().map(|&i| starts[i].left.as_slice()).collect();
    // biorthonormalise: X <- X G^(-1), G = Y^H X
    let g = small_mat(q, |a, b| dot(ys[a], xs[b]));
    let ginv = g.partial_piv_lu().solve(Mat::<c64>::identity(q, q));
    let x: Vec<Vec<c64>> = (0..q)
        .map(|b| {
            (0..n)
                .map(|r| (0..q).map(|a| xs[a][r] * ginv[(a, b)]).sum())
                .collect()
        })
        .collect();
    let y: Vec<Vec<c64>> = ys.iter().map(|v| v.to_vec()).collect();
    if x.iter()
        .flatten()
        .any(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(SonineError::LinearAlgebra(
            "hydrodynamic left and right eigenvectors are not biorthogonal".into(),
        ));
    }
    // first-order matrix and its eigen-decomposition
    let h1x: Vec<Vec<c64>> = x.iter().map(|v| apply(&p.h1, v)).collect();
    let f = small_mat(q, |a, b| dot(&y[a], &h1x[b]));
    let (mus, v, w) = if q == 1 {
        (
            vec![f[(0, 0)]],
            Mat::<c64>::identity(1, 1),
            Mat::<c64>::identity(1, 1),
        )
    } else {
        let e = eigen_complex(&f)?;
        for a in 0..q {
            for b in a + 1..q {
                if (e.values[a] - e.values[b]).norm() <= 1e-8 * (1.0 + e.values[a].norm()) {
                    return Err(SonineError::LinearAlgebra(
                        "hydrodynamic modes stay degenerate at first order in k".into(),
                    ));
                }
            }
        }
        (e.values.clone(), e.right.clone(), e.left.clone())
    };
    // reduced resolvent: (lambda0 - B)^(-1) on Q v, B = H0 with the cluster moved to lambda0 + 1
    let mut bmat = Mat::<c64>::from_fn(n, n, |i, j| -p.h0[(i, j)]);
    for i in 0..n {
        bmat[(i, i)] += lam0;
    }
    for a in 0..q {
        // lambda0 - B on x_a must be -1 (cluster eigenvalue moved to lambda0 + 1)
        let va = starts[members[a]].value;
        let shift = c64::new(-1.0, 0.0) - (lam0 - va);
        for i in 0..n {
            for j in 0..n {
                bmat[(i, j)] += shift * x[a][i] * y[a][j].conj();
            }
        }
    }
    let lu = bmat.partial_piv_lu();
    let project = |v: &[c64]| -> Vec<c64> {
        let mut r = v.to_vec();
        for a in 0..q {
            let c = dot(&y[a], v);
            for i in 0..n {
                r[i] -= c * x[a][i];
            }
        }
        r
    };
    let mut out = Vec::new();
    for i in 0..q {
        // zeroth-order vectors of branch i
        let xi: Vec<c64> = (0..n)
            .map(|r| (0..q).map(|a| x[a][r] * v[(a, i)]).sum())
            .collect();
        let yi: Vec<c64> = (0..n)
            .map(|r| (0..q).map(|a| y[a][r] * w[(a, i)]).sum())
            .collect();
        let norm = dot(&yi, &xi);
        if norm.norm() < 1e-14 {
            return Err(SonineError::LinearAlgebra(
                "first-order eigenvectors of a degenerate cluster are defective".into(),
            ));
        }
        let rhs = project(&apply(&p.h1, &xi));
        let z = lu.solve(Mat::from_fn(n, 1, |r, _| rhs[r]));
        let zs = project(&column(&z, 0));
        let h2x = apply(&p.h2, &xi);
        let yh1 = apply_left(&p.h1, &yi);
        let lam2 = (dot(&yi, &h2x) + dot(&yh1, &zs)) / norm;
        if !(lam2.re.is_finite() && lam2.im.is_finite()) {
            return Err(SonineError::LinearAlgebra(
                "singular reduced resolvent: a kinetic eigenvalue coincides with a hydrodynamic one"
                    .into(),
            ));
        }
        let xn = xi.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        let name = if q == 1 {
            starts[members[0]].name
        } else {
            let im = mus[i].im;
            let tol = 1e-8 * (1.0 + mus[i].norm());
            if im > tol {
                BranchName::SoundPlus
            } else if im < -tol {
                BranchName::SoundMinus
            } else {
                BranchName::Heat
            }
        };
        out.push(Expansion {
            name,
            lambda0: lam0,
            lambda1: mus[i],
            lambda2: lam2,
            right: xi.iter().map(|c| c / xn).collect(),
            left: yi.iter().map(|c| c * (xn / norm.conj())).collect(),
        });
    }
    Ok(out)
}
