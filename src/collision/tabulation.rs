//! Tabulation of the collision matrices in beta = (1 + alpha)/2 for alpha sweeps
//! (docs/theory.md section 9).
//!
//! With the test function at c1' = c1 - beta (s.g) s, every element of a block is a polynomial in
//! beta of degree at most 2(N-1) + l (p_n(|c1'|^2) has degree 2n, the zonal factor degree l), and
//! it is linear in chi's Sonine coefficients. So the per-component matrices
//! C_k(beta) = first_k + second_k are computed exactly at M + 1 = 2(N-1) + l + 1 Chebyshev points of
//! the second kind on [1/2, 1] and evaluated for any alpha by barycentric interpolation, which is
//! exact for polynomials of degree <= M up to rounding (Lebesgue constant ~ (2/pi) ln M).
//! A sweep over more than M + 1 values of alpha then costs M + 1 assemblies instead of one per alpha.

use super::{combine, Assembly, Block, BlockSpec, CollisionEngine, QuadratureOrders};
use crate::error::{Result, SonineError};
use crate::model::basis::drift_matrix;
use crate::model::check_alpha;
use crate::model::reference::ReferenceState;
use faer::Mat;
use rayon::prelude::*;

/// Per-component matrices at one node and the quadrature orders used.
type NodeResult = (Vec<Mat<f64>>, Option<QuadratureOrders>);

/// One block tabulated in beta.
#[derive(Clone, Debug)]
pub struct BetaTable {
    spec: BlockSpec,
    ks: Vec<usize>,
    nodes: Vec<f64>,
    weights: Vec<f64>,
    /// data[j][i]: C_(ks[i])(nodes[j]).
    data: Vec<Vec<Mat<f64>>>,
    orders: Option<QuadratureOrders>,
}

/// Number of Chebyshev nodes that make the tabulation of block (l, N) exact.
pub fn node_count(l: usize, n: usize) -> usize {
    2 * (n.max(1) - 1) + l + 1
}

impl BetaTable {
    /// Tabulate block `spec` (its beta is ignored) for the Sonine components `ks`.
    pub fn new(spec: &BlockSpec, ks: &[usize], engine: &dyn CollisionEngine) -> Result<Self> {
        let m = node_count(spec.l(), spec.n());
        // Chebyshev points of the second kind on [1/2, 1] and barycentric weights
        let (nodes, weights): (Vec<f64>, Vec<f64>) = (0..m)
            .map(|j| {
                let x = if m == 1 {
                    0.0
                } else {
                    (std::f64::consts::PI * j as f64 / (m - 1) as f64).cos()
                };
                let w = if j % 2 == 0 { 1.0 } else { -1.0 }
                    * if j == 0 || j == m - 1 { 0.5 } else { 1.0 };
                (0.75 + 0.25 * x, w)
            })
            .unzip();
        let res: Result<Vec<NodeResult>> = nodes
            .par_iter()
            .map(|&beta| {
                let s = spec.with_beta(beta)?;
                engine.summed_components(&s, ks)
            })
            .collect();
        let res = res?;
        let orders = res.first().and_then(|r| r.1);
        Ok(Self {
            spec: *spec,
            ks: ks.to_vec(),
            nodes,
            weights,
            data: res.into_iter().map(|r| r.0).collect(),
            orders,
        })
    }

    /// The per-component matrices C_k(beta), in the order of `ks`.
    pub fn eval(&self, beta: f64) -> Vec<Mat<f64>> {
        let n = self.spec.n();
        if let Some(j) = self.nodes.iter().position(|&x| x == beta) {
            return self.data[j].clone();
        }
        let c: Vec<f64> = self
            .nodes
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| w / (beta - x))
            .collect();
        let norm: f64 = c.iter().sum();
        (0..self.ks.len())
            .map(|i| {
                let mut m = Mat::<f64>::zeros(n, n);
                for (j, cj) in c.iter().enumerate() {
                    m += faer::Scale(cj / norm) * &self.data[j][i];
                }
                m
            })
            .collect()
    }
}

/// Tables for several blocks, ready to assemble any alpha around references that share the
/// same Sonine indices and expansion scale.
#[derive(Clone, Debug)]
pub struct Sweep {
    d: usize,
    theta: f64,
    basis: usize,
    chi_theta: f64,
    engine: &'static str,
    tables: Vec<BetaTable>,
}

impl Sweep {
    /// Tabulate blocks `blocks` for references like `template` (same d, Sonine indices, scale).
    pub fn new(
        template: &ReferenceState,
        blocks: &[usize],
        basis: usize,
        theta: f64,
        engine: &dyn CollisionEngine,
    ) -> Result<Self> {
        let req = super::AssemblyRequest {
            d: template.d,
            alpha: template.alpha,
            reference: template.clone(),
            blocks: blocks.to_vec(),
            basis,
            theta,
        };
        req.validate()?;
        let ks: Vec<usize> = template.components().iter().map(|c| c.0).collect();
        let tables = blocks
            .iter()
            .map(|&l| {
                let spec = BlockSpec::new(template.d, l, 1.0, theta, basis, template.theta)?;
                BetaTable::new(&spec, &ks, engine)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            d: template.d,
            theta,
            basis,
            chi_theta: template.theta,
            engine: engine.name(),
            tables,
        })
    }

    /// The assembly at the reference state's alpha (same result as `collision::assemble` up to
    /// rounding).
    pub fn assemble(&self, reference: &ReferenceState) -> Result<Assembly> {
        check_alpha(reference.alpha)?;
        let comps = reference.components();
        let same = reference.d == self.d
            && reference.theta == self.chi_theta
            && self.tables.iter().all(|t| {
                t.ks.len() == comps.len() && t.ks.iter().zip(&comps).all(|(a, b)| *a == b.0)
            });
        if !same {
            return Err(SonineError::InvalidParameter(
                "reference state does not match the tabulated Sonine components".into(),
            ));
        }
        let beta = 0.5 * (1.0 + reference.alpha);
        let blocks = self
            .tables
            .iter()
            .map(|t| {
                let mats = t.eval(beta);
                let mut a = Mat::<f64>::zeros(self.basis, self.basis);
                for (m, &(_, coef)) in mats.iter().zip(&comps) {
                    a += faer::Scale(coef) * m;
                }
                let drift = drift_matrix(self.d, t.spec.l(), self.basis)?;
                let lambda = combine(&a, &drift, reference.zeta0, t.spec.l())?;
                Ok(Block {
                    l: t.spec.l(),
                    collision: a,
                    drift,
                    lambda,
                    lambda_err: None,
                    orders: t.orders,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Assembly {
            d: self.d,
            alpha: reference.alpha,
            theta: self.theta,
            basis: self.basis,
            zeta0: reference.zeta0,
            engine: self.engine,
            blocks,
        })
    }
}

/// Blocks at one alpha split into their Sonine components: C_k = <phi, J[M S_k, psi]> +
/// <phi, J[psi, M S_k]> for every k of `ks`, so that the collision part of any reference state
/// chi = M sum_k a_k S_k whose indices lie in `ks` (same d, alpha and chi scale) is the exact
/// combination A = sum_k a_k C_k, without another quadrature; and, the basis being hierarchical,
/// of any leading n x n sub-block. Used to compare reference states at one truncation
/// ([`crate::reference_share`]).
#[derive(Clone, Debug)]
pub struct Components {
    d: usize,
    alpha: f64,
    theta: f64,
    basis: usize,
    chi_theta: f64,
    engine: &'static str,
    ks: Vec<usize>,
    /// (l, per-component matrices in the order of `ks`, orders).
    blocks: Vec<(usize, Vec<Mat<f64>>, Option<QuadratureOrders>)>,
}

impl Components {
    /// The components `ks` of blocks `blocks` at (d, alpha), basis size N and scale theta, for
    /// reference states of chi scale `chi_theta` (1 for every state the library builds).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        d: usize,
        alpha: f64,
        blocks: &[usize],
        basis: usize,
        theta: f64,
        chi_theta: f64,
        ks: &[usize],
        engine: &dyn CollisionEngine,
    ) -> Result<Self> {
        check_alpha(alpha)?;
        let beta = 0.5 * (1.0 + alpha);
        let blocks = blocks
            .par_iter()
            .map(|&l| {
                let spec = BlockSpec::new(d, l, beta, theta, basis, chi_theta)?;
                let (m, o) = engine.summed_components(&spec, ks)?;
                Ok((l, m, o))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            d,
            alpha,
            theta,
            basis,
            chi_theta,
            engine: engine.name(),
            ks: ks.to_vec(),
            blocks,
        })
    }

    /// Whether block l at scale theta and basis size n (<= the tabulated N) is covered.
    pub fn covers(&self, l: usize, theta: f64, n: usize) -> bool {
        self.theta == theta && n <= self.basis && self.blocks.iter().any(|b| b.0 == l)
    }

    /// Whether the components cover every Sonine index of `reference` (and its d, alpha, scale).
    pub fn fits(&self, reference: &ReferenceState) -> bool {
        reference.d == self.d
            && reference.alpha == self.alpha
            && reference.theta == self.chi_theta
            && reference
                .components()
                .iter()
                .all(|(k, _)| self.ks.contains(k))
    }

    /// Block l truncated to its leading n x n sub-block, around `reference`:
    /// A = sum_k a_k C_k and Lambda = A + (zeta0/2) D with the reference's own zeta0.
    pub fn block(&self, reference: &ReferenceState, l: usize, n: usize) -> Result<Block> {
        let entry = self.blocks.iter().find(|b| b.0 == l);
        let (Some((_, mats, orders)), true, true) = (entry, self.fits(reference), n <= self.basis)
        else {
            return Err(SonineError::InvalidParameter(
                "reference state or block does not match the assembled Sonine components".into(),
            ));
        };
        let mut a = Mat::<f64>::zeros(n, n);
        for (k, coef) in reference.components() {
            let i = self
                .ks
                .iter()
                .position(|&x| x == k)
                .expect("checked by fits");
            a += faer::Scale(coef) * mats[i].as_ref().submatrix(0, 0, n, n);
        }
        let drift = drift_matrix(self.d, l, n)?;
        let lambda = combine(&a, &drift, reference.zeta0, l)?;
        Ok(Block {
            l,
            collision: a,
            drift,
            lambda,
            lambda_err: None,
            orders: *orders,
        })
    }

    /// The assembly of the blocks `ls` truncated to n around `reference` (see [`Self::block`]).
    pub fn assemble(&self, reference: &ReferenceState, ls: &[usize], n: usize) -> Result<Assembly> {
        let blocks = ls
            .iter()
            .map(|&l| self.block(reference, l, n))
            .collect::<Result<Vec<_>>>()?;
        Ok(Assembly {
            d: self.d,
            alpha: self.alpha,
            theta: self.theta,
            basis: n,
            zeta0: reference.zeta0,
            engine: self.engine,
            blocks,
        })
    }
}

/// Component assemblies at one alpha, kept by (blocks, theta, N) so that a study and the
/// comparisons after it share their quadratures: [`ComponentPool::assembly`] assembles the
/// components `ks` only when no kept entry covers the request.
#[derive(Clone, Debug, Default)]
pub struct ComponentPool {
    ks: Vec<usize>,
    entries: Vec<Components>,
}

impl ComponentPool {
    /// An empty pool whose assemblies carry the Sonine components `ks` (sorted, without
    /// repeats).
    pub fn new(ks: &[usize]) -> Self {
        let mut k = ks.to_vec();
        k.sort_unstable();
        k.dedup();
        Self {
            ks: k,
            entries: Vec::new(),
        }
    }

    /// The Sonine components of the pool.
    pub fn ks(&self) -> &[usize] {
        &self.ks
    }

    /// A kept entry covering block l at (theta, n) for `reference`, if any.
    pub fn find(
        &self,
        reference: &ReferenceState,
        l: usize,
        theta: f64,
        n: usize,
    ) -> Option<&Components> {
        self.entries
            .iter()
            .find(|c| c.covers(l, theta, n) && c.fits(reference))
    }

    /// The assembly of blocks `ls` at (theta, N) around `reference`, from a kept entry or from a
    /// new component quadrature (kept). The reference's indices must lie in the pool's.
    pub fn assembly(
        &mut self,
        reference: &ReferenceState,
        ls: &[usize],
        basis: usize,
        theta: f64,
        engine: &dyn CollisionEngine,
    ) -> Result<Assembly> {
        let have = ls
            .iter()
            .all(|&l| self.find(reference, l, theta, basis).is_some());
        if !have {
            let c = Components::new(
                reference.d,
                reference.alpha,
                ls,
                basis,
                theta,
                reference.theta,
                &self.ks,
                engine,
            )?;
            self.entries.push(c);
        }
        let blocks = ls
            .iter()
            .map(|&l| {
                self.find(reference, l, theta, basis)
                    .ok_or_else(|| {
                        SonineError::InvalidParameter(
                            "reference state has Sonine indices outside the pool's".into(),
                        )
                    })?
                    .block(reference, l, basis)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Assembly {
            d: reference.d,
            alpha: reference.alpha,
            theta,
            basis,
            zeta0: reference.zeta0,
            engine: engine.name(),
            blocks,
        })
    }
}
