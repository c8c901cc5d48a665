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
        // the interpolated components, combined around the reference like any other
        let ls: Vec<usize> = self.tables.iter().map(|t| t.spec.l()).collect();
        let comps = Components {
            d: self.d,
            alpha: reference.alpha,
            theta: self.theta,
            basis: self.basis,
            chi_theta: self.chi_theta,
            engine: self.engine,
            ks: self
                .tables
                .first()
                .map(|t| t.ks.clone())
                .unwrap_or_default(),
            blocks: self
                .tables
                .iter()
                .map(|t| (t.spec.l(), t.eval(beta), t.orders))
                .collect(),
        };
        comps.assemble(reference, &ls, self.basis)
    }
}

/// Blocks at one alpha split into their Sonine components: C_k = <phi, J[M S_k, psi]> +
/// <phi, J[psi, M S_k]> for every k of `ks`, so that the collision part of any reference state
/// chi = M sum_k a_k S_k whose indices lie in `ks` (same d, alpha and chi scale) is the exact
/// combination A = sum_k a_k C_k, without another quadrature; and, the basis being hierarchical,
/// of any leading n x n sub-block. Used to compare reference states at one truncation
/// ([`crate::report::reference`]).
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
    /// reference states of chi scale `chi_theta` (1 for every state the library builds): from a
    /// quadrature at alpha (`store` None) or interpolated from the tables in beta of `store`
    /// (exact polynomials in beta, see [`BetaTable`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        store: Option<&TableStore>,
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
            .map(|&l| match store {
                Some(st) => {
                    let spec = BlockSpec::new(d, l, 1.0, theta, basis, chi_theta)?;
                    let t = st.table(&spec, ks, engine)?;
                    Ok((l, t.eval(beta), t.orders))
                }
                None => {
                    let spec = BlockSpec::new(d, l, beta, theta, basis, chi_theta)?;
                    let (m, o) = engine.summed_components(&spec, ks)?;
                    Ok((l, m, o))
                }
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
    /// Where new components come from: tables in beta shared across alphas (None: a direct
    /// quadrature at this alpha).
    tables: Option<std::sync::Arc<TableStore>>,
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
            tables: None,
        }
    }

    /// The same pool drawing its new components from the shared tables of `store` (alpha
    /// sweeps) instead of a quadrature at its alpha.
    pub fn with_tables(mut self, store: std::sync::Arc<TableStore>) -> Self {
        self.tables = Some(store);
        self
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
                self.tables.as_deref(),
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
        let mut blocks = blocks;
        if matches!(engine.interaction(), super::Interaction::Maxwell { .. }) {
            // the rate's temperature term, as `assemble` adds it
            for b in blocks.iter_mut().filter(|b| b.l == 0) {
                super::maxwell_temperature_term(b, reference, basis, theta)?;
            }
        }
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

/// Revision of the on-disk table format and of the code that builds the tables (the Gauss engine,
/// the quadrature rules, the basis, the tabulation): part of every cache key, so that stale
/// tables are rebuilt, never read. `tests/tables.rs` pins a hash of that code to this revision
/// and fails when the code changes without a bump.
pub const TABLE_VERSION: u32 = 6;

impl BetaTable {
    /// The key naming this table: dimension, block, N, scales, Sonine components, engine and
    /// [`TABLE_VERSION`] (also the crate version).
    fn key_of(spec: &BlockSpec, ks: &[usize], engine: &str) -> String {
        let k: Vec<String> = ks.iter().map(|x| x.to_string()).collect();
        format!(
            "sonine-{}-table{}-{engine}-d{}-l{}-n{}-theta{:016x}-chi{:016x}-ks{}",
            env!("CARGO_PKG_VERSION"),
            TABLE_VERSION,
            spec.d(),
            spec.l(),
            spec.n(),
            spec.theta().to_bits(),
            spec.chi_theta().to_bits(),
            k.join("_")
        )
    }

    /// The exact bytes of the table (little-endian): key, sizes, orders, nodes, weights and
    /// every matrix element, so that a table read back is bit-identical to the one built.
    fn to_bytes(&self, key: &str) -> Vec<u8> {
        let mut b = Vec::new();
        let put = |b: &mut Vec<u8>, x: u64| b.extend_from_slice(&x.to_le_bytes());
        put(&mut b, key.len() as u64);
        b.extend_from_slice(key.as_bytes());
        let n = self.spec.n();
        put(&mut b, self.nodes.len() as u64);
        put(&mut b, self.ks.len() as u64);
        put(&mut b, n as u64);
        match self.orders {
            Some(o) => {
                for x in [1, o.hermite, o.hermite_half, o.radial, o.angular] {
                    put(&mut b, x as u64);
                }
            }
            None => {
                for _ in 0..5 {
                    put(&mut b, 0);
                }
            }
        }
        for x in self.nodes.iter().chain(&self.weights) {
            put(&mut b, x.to_bits());
        }
        for per_node in &self.data {
            for m in per_node {
                for j in 0..n {
                    for i in 0..n {
                        put(&mut b, m[(i, j)].to_bits());
                    }
                }
            }
        }
        b
    }

    /// The table stored in `bytes` if it is complete and carries exactly `key` (None otherwise:
    /// a foreign, truncated or stale file is rebuilt).
    fn from_bytes(bytes: &[u8], key: &str, spec: &BlockSpec, ks: &[usize]) -> Option<Self> {
        let word = |at: usize| -> Option<u64> {
            Some(u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?))
        };
        let klen = word(0)? as usize;
        if bytes.get(8..8 + klen)? != key.as_bytes() {
            return None;
        }
        let mut pos = 8 + klen;
        let mut get = || -> Option<u64> {
            let x = word(pos)?;
            pos += 8;
            Some(x)
        };
        let (m, nk, n) = (get()? as usize, get()? as usize, get()? as usize);
        if m != node_count(spec.l(), spec.n()) || nk != ks.len() || n != spec.n() {
            return None;
        }
        let o: Vec<usize> = (0..5)
            .map(|_| get().map(|x| x as usize))
            .collect::<Option<_>>()?;
        let orders = (o[0] == 1).then_some(QuadratureOrders {
            hermite: o[1],
            hermite_half: o[2],
            radial: o[3],
            angular: o[4],
        });
        let mut f = || get().map(f64::from_bits);
        let nodes: Vec<f64> = (0..m).map(|_| f()).collect::<Option<_>>()?;
        let weights: Vec<f64> = (0..m).map(|_| f()).collect::<Option<_>>()?;
        let mut data = Vec::with_capacity(m);
        for _ in 0..m {
            let mut per = Vec::with_capacity(nk);
            for _ in 0..nk {
                let mut mat = Mat::<f64>::zeros(n, n);
                for j in 0..n {
                    for i in 0..n {
                        mat[(i, j)] = f()?;
                    }
                }
                per.push(mat);
            }
            data.push(per);
        }
        if f().is_some() {
            return None;
        }
        Some(Self {
            spec: *spec,
            ks: ks.to_vec(),
            nodes,
            weights,
            data,
            orders,
        })
    }
}

/// One shared table slot: built once, by whichever thread asks first.
type Slot =
    std::sync::Arc<std::sync::OnceLock<std::result::Result<std::sync::Arc<BetaTable>, String>>>;

/// Tables in beta shared by every alpha of a sweep, kept in memory and, when a directory is
/// given, on disk (one file per table, named by its key: d, l, N, theta, chi scale, Sonine
/// components, engine, [`TABLE_VERSION`] and crate version). A table read from disk is
/// bit-identical to the one built, so a sweep gives the same bytes with a cold cache, a warm
/// cache or none. Each table is built once even when several threads ask for it; which thread
/// builds it does not change its content (its nodes and assemblies are fixed by its key).
#[derive(Debug, Default)]
pub struct TableStore {
    dir: Option<std::path::PathBuf>,
    slots: std::sync::Mutex<std::collections::HashMap<String, Slot>>,
}

impl TableStore {
    /// A store kept on disk under `dir` (created when first written), or in memory only (None).
    pub fn new(dir: Option<std::path::PathBuf>) -> Self {
        Self {
            dir,
            slots: Default::default(),
        }
    }

    /// The table of block `spec` (its beta ignored) for the components `ks`: from memory, from
    /// the disk cache, or built with `engine` (and written to the cache; a failed write only
    /// loses the cache, never the result).
    pub fn table(
        &self,
        spec: &BlockSpec,
        ks: &[usize],
        engine: &dyn CollisionEngine,
    ) -> Result<std::sync::Arc<BetaTable>> {
        let key = BetaTable::key_of(spec, ks, &format!("{}{}", engine.name(), engine.options()));
        let slot = {
            let mut m = self
                .slots
                .lock()
                .map_err(|_| SonineError::TableStore("table store poisoned".into()))?;
            m.entry(key.clone()).or_default().clone()
        };
        let got = slot.get_or_init(|| {
            let path = self.dir.as_ref().map(|d| d.join(format!("{key}.bin")));
            if let Some(p) = &path {
                if let Ok(bytes) = std::fs::read(p) {
                    if let Some(t) = BetaTable::from_bytes(&bytes, &key, spec, ks) {
                        return Ok(std::sync::Arc::new(t));
                    }
                }
            }
            let t = BetaTable::new(spec, ks, engine).map_err(|e| e.to_string())?;
            if let (Some(p), Some(d)) = (&path, &self.dir) {
                let tmp = d.join(format!("{key}.tmp{}", std::process::id()));
                let ok = std::fs::create_dir_all(d).is_ok()
                    && std::fs::write(&tmp, t.to_bytes(&key)).is_ok();
                if ok {
                    let _ = std::fs::rename(&tmp, p);
                } else {
                    let _ = std::fs::remove_file(&tmp);
                }
            }
            Ok(std::sync::Arc::new(t))
        });
        got.clone().map_err(SonineError::TableStore)
    }
}
