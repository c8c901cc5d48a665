//! The Galerkin operator handed out whole, for programs that build on it (the Python package's
//! `sonine.operator`): the blocks Lambda^(l) = A^(l) + (zeta0/2) D^(l) of the linearised operator
//! in the Laguerre-Burnett basis (docs/theory.md sections 3-5), their eigenvalues with left and
//! right eigenvectors, the collision and drift parts, the Green-Kubo source and observable
//! vectors ([`crate::transport::GreenKuboVectors`]) and the basis normalisation, all from the
//! same exact Gauss assembly and eigen-decomposition as `spectrum` (so the arrays equal its dump
//! bit for bit). Units: eigenvalues and matrix elements in v0/l (v0 = sqrt(2T/m), l the mean
//! free path of the seed's (2.7)); the basis is dimensionless (velocities in units of v0).

use crate::collision::{assemble, gauss::GaussEngine, AssemblyRequest};
use crate::error::Result;
use crate::model::basis::{laguerre_exponent, radial_norm, Laguerre};
use crate::model::reference::ReferenceSpec;
use crate::transport::{green_kubo_vectors, GreenKuboVectors};
use faer::{c64, Mat};

/// What to hand out.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatorRequest {
    /// Dimension d (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution alpha in (0, 1].
    pub alpha: f64,
    /// The reference state (`sonine1`, `hcs:K`, `moments:...`).
    pub reference: ReferenceSpec,
    /// Radial functions per block N.
    pub basis: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// Blocks l.
    pub blocks: Vec<usize>,
}

/// One block: the matrices and the eigen-decomposition of `crate::spectrum::eigen` (eigenvalues
/// sorted as `spectrum` prints them; unit eigenvectors, largest component real and positive).
#[derive(Clone, Debug)]
pub struct OperatorBlock {
    /// Angular momentum l.
    pub l: usize,
    /// Lambda^(l) (N x N, units v0/l).
    pub lambda: Mat<f64>,
    /// The collision part A^(l).
    pub collision: Mat<f64>,
    /// The drift part D^(l) (Lambda = A + (zeta0/2) D; dimensionless).
    pub drift: Mat<f64>,
    /// Eigenvalues.
    pub eigenvalues: Vec<c64>,
    /// Right eigenvectors as columns.
    pub right: Mat<c64>,
    /// Left eigenvectors as columns (y^H Lambda = lambda y^H).
    pub left: Mat<c64>,
    /// Eigenvalue condition numbers 1/|y^H x|.
    pub condition: Vec<f64>,
}

/// The operator of an [`OperatorRequest`].
#[derive(Clone, Debug)]
pub struct Operator {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// N.
    pub basis: usize,
    /// theta.
    pub theta: f64,
    /// The reference used.
    pub reference: String,
    /// Its Sonine coefficients a_2, a_3, ...
    pub a: Vec<f64>,
    /// Its cooling rate zeta0 (units v0/l).
    pub zeta0: f64,
    /// The blocks, in the order requested.
    pub blocks: Vec<OperatorBlock>,
    /// The Green-Kubo vectors of this basis and reference.
    pub vectors: GreenKuboVectors,
    /// kappa~0 and eta~0: the elastic first-Sonine values that reduce kappa~, mu~, eta~.
    pub kappa0: f64,
    /// eta~0.
    pub eta0: f64,
}

/// Assemble and decompose (module docs).
///
/// Errors: invalid d, alpha, N, theta, l or reference; a reference that cannot be built; a
/// failed eigen-decomposition.
pub fn operator(req: &OperatorRequest) -> Result<Operator> {
    req.reference.validate(req.d)?;
    let refs = crate::hcs::reference_state(&req.reference, req.d, req.alpha)?;
    let areq = AssemblyRequest {
        d: req.d,
        alpha: req.alpha,
        reference: refs.clone(),
        blocks: req.blocks.clone(),
        basis: req.basis,
        theta: req.theta,
    };
    areq.validate()?;
    let asm = assemble(&areq, &GaussEngine::default())?;
    let blocks = asm
        .blocks
        .iter()
        .map(|b| {
            let e = crate::spectrum::eigen(&b.lambda)?;
            let missing = || crate::SonineError::LinearAlgebra("no eigenvectors".into());
            Ok(OperatorBlock {
                l: b.l,
                lambda: b.lambda.clone(),
                collision: b.collision.clone(),
                drift: b.drift.clone(),
                eigenvalues: e.values.clone(),
                right: e.right.clone().ok_or_else(missing)?,
                left: e.left.clone().ok_or_else(missing)?,
                condition: e.condition.clone().ok_or_else(missing)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Operator {
        d: req.d,
        alpha: req.alpha,
        basis: req.basis,
        theta: req.theta,
        reference: req.reference.to_string(),
        a: refs.a.clone(),
        zeta0: asm.zeta0,
        blocks,
        vectors: green_kubo_vectors(&refs, req.basis, req.theta)?,
        kappa0: crate::references::kappa_tilde_0(req.d)?,
        eta0: crate::references::eta_tilde_0(req.d)?,
    })
}

/// The radial basis functions of block l at scale theta, R_nl(c/sqrt theta) with
/// R_nl(x) = K_d x^l p_n(x^2) (docs/theory.md section 4; K_d = sqrt(2 pi^(d/2)), p_n the
/// orthonormal Laguerre polynomials of the weight x^a e^(-x), a = l + d/2 - 1), at the speeds
/// `c` (units v0): `out[i][n]`, n < N. They are orthonormal in the pairing of test and trial
/// functions: int M_theta(c) R_nl(c/sqrt theta) R_n'l(c/sqrt theta) c^(d-1) dc = delta_nn' with
/// M_theta(c) = theta^(-d/2) pi^(-d/2) e^(-c^2/theta).
///
/// Errors: invalid d, l, N or theta.
pub fn radial_functions(
    d: usize,
    l: usize,
    basis: usize,
    theta: f64,
    c: &[f64],
) -> Result<Vec<Vec<f64>>> {
    crate::model::check_dim(d)?;
    crate::model::basis::check_l(l)?;
    crate::model::basis::check_basis_size(basis)?;
    crate::model::basis::check_theta(theta)?;
    let lag = Laguerre::new(basis, laguerre_exponent(d, l))?;
    let k = radial_norm(d);
    Ok(c.iter()
        .map(|&c| {
            let x = c / theta.sqrt();
            let mut p = vec![0.0; basis];
            lag.values(x * x, &mut p);
            p.iter().map(|v| k * x.powi(l as i32) * v).collect()
        })
        .collect())
}
