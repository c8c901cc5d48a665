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
