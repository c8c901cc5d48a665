//! Galerkin blocks of the linearised HCS operator (docs/theory.md sections 3-5).
//!
//! For angular momentum l the block is
//!
//!   Lambda^(l)_(nn') = A^(l)_(nn') + (zeta0/2) D^(l)_(nn'),
//!   A^(l)_(nn') = <phi_nl, J[chi, psi_n'l] + J[psi_n'l, chi]>,
//!   D^(l)_(nn') = int psi_n'l (c . grad phi_nl) dc,
//!
//! (row n = test function, column n' = trial function), with the weak form of the collision
//! operator `int phi J[f,h] = int dc1 dc2 f(c1) h(c2) int ds Theta(s.g)(s.g)[phi(c1') - phi(c1)]`.
//! chi = M sum_k a_k S_k is linear in its Sonine coefficients, so an engine returns, for each Sonine
//! index k, the two matrices <phi, J[M S_k, psi]> ("first") and <phi, J[psi, M S_k]> ("second"),
//! or their sum in "first" and zero in "second"; the block is the a_k-weighted sum of
//! first + second. Units: the scaled units of docs/theory.md section 1 (lengths
//! l = 1/(n sigma^(d-1)), velocities v0, time s), so eigenvalues are rates per unit s.
//!
//! Engines: [`gauss::GaussEngine`] (exact tensor Gauss quadrature, section 5) and
//! [`montecarlo::MonteCarloEngine`] (statistical: the symmetrised weak form sampled, every element
//! with its standard error; docs/engines.md). [`CollisionEngine::kind`] says which.

pub mod gauss;
pub mod montecarlo;
pub mod tabulation;

use crate::error::{Result, SonineError};
use crate::model::basis::{check_basis_size, check_l, check_theta, drift_matrix};
use crate::model::reference::ReferenceState;
use crate::model::{beta, check_alpha, check_dim};
use faer::Mat;
use rayon::prelude::*;

/// The collision kernel of the weak form (docs/theory.md section 13.8):
///
///   int phi J[f, h] = int dc1 dc2 f(c1) h(c2) int_(s.g > 0) ds B(g, s) [phi(c1') - phi(c1)],
///   B(g, s) = rate (d) |g|^speed_power (s.g^)^angular_power,
///
/// in the scaled units of docs/theory.md section 1 (rates per unit s, `v0/l`). The exact Gauss
/// engine needs only these three numbers: |g|^speed_power goes into the weight of its radial
/// Gauss-Laguerre rule, (s.g^)^angular_power into the weight of its impact rule, the rate into
/// the prefactor, so a kernel of this product form (for example variable hard spheres,
/// |g|^nu (s.g^)) is one more variant with its three numbers and no change to the engine.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Interaction {
    /// Smooth inelastic hard spheres (disks): B = |g| (s.g^) = Theta(s.g)(s.g), rate 1. The
    /// default, and the only kernel of the seed's units (l = 1/(n sigma^(d-1))).
    #[default]
    HardSpheres,
    /// Inelastic Maxwell model: B = 2 nu/|S| on the hemisphere, i.e. rate nu per particle with s
    /// uniform on the whole sphere; nu in units of `v0/l`. [`Interaction::maxwell`] picks the
    /// nu of docs/theory.md section 13.1.
    Maxwell {
        /// Collision frequency per particle, units `v0/l`.
        nu: f64,
    },
}

impl Interaction {
    /// The inelastic Maxwell model with the collision frequency
    /// [`crate::model::maxwell_collision_frequency`] (its nu0 = 2 nu/(d+2) equals the
    /// hard-sphere nu0, so the transport code's reduction gives Santos' reduced coefficients).
    ///
    /// Errors: [`crate::SonineError::InvalidDimension`] unless d is 2 or 3.
    pub fn maxwell(d: usize) -> Result<Self> {
        Ok(Interaction::Maxwell {
            nu: crate::model::maxwell_collision_frequency(d)?,
        })
    }

    /// Short name for reports ("hard_spheres", "maxwell").
    pub fn name(&self) -> &'static str {
        match self {
            Interaction::HardSpheres => "hard_spheres",
            Interaction::Maxwell { .. } => "maxwell",
        }
    }

    /// The power of |g| in the kernel (1 for hard spheres, 0 for the Maxwell model).
    pub fn speed_power(&self) -> f64 {
        match self {
            Interaction::HardSpheres => 1.0,
            Interaction::Maxwell { .. } => 0.0,
        }
    }

    /// The power of s.g^ in the kernel on the hemisphere s.g > 0: 1 (hard spheres) or 0
    /// (uniform, the Maxwell model); the Gauss engine has exact rules for these two.
    pub fn angular_power(&self) -> u32 {
        match self {
            Interaction::HardSpheres => 1,
            Interaction::Maxwell { .. } => 0,
        }
    }

    /// The constant factor of the kernel in dimension d (dimensionless in the scaled units):
    /// 1 for hard spheres, 2 nu/|S| for the Maxwell model.
    pub fn rate(&self, d: usize) -> f64 {
        match self {
            Interaction::HardSpheres => 1.0,
            Interaction::Maxwell { nu } => 2.0 * nu / crate::model::basis::sphere_area(d),
        }
    }

    /// Refuse a kernel the engines cannot integrate (a non-finite or negative rate).
    pub fn validate(&self) -> Result<()> {
        match self {
            Interaction::HardSpheres => Ok(()),
            Interaction::Maxwell { nu } if nu.is_finite() && *nu > 0.0 => Ok(()),
            Interaction::Maxwell { nu } => Err(SonineError::InvalidParameter(format!(
                "Maxwell-model collision frequency must be finite and > 0, got {nu}"
            ))),
        }
    }
}

/// The collision model a request names (`--model`): the kernel without its dimension-dependent
/// constants ([`Kernel::interaction`] supplies them). A new kernel is one more variant here and
/// in [`Interaction`] (docs/theory.md section 13).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kernel {
    /// Smooth inelastic hard spheres (disks), the default.
    #[default]
    HardSpheres,
    /// The inelastic Maxwell model (collision rate independent of the relative speed).
    Maxwell,
}

impl Kernel {
    /// Every kernel, in the order the error message lists them.
    pub const ALL: [Kernel; 2] = [Kernel::HardSpheres, Kernel::Maxwell];

    /// Name on the command line (`hard-spheres`, `maxwell`).
    pub fn name(&self) -> &'static str {
        match self {
            Kernel::HardSpheres => "hard-spheres",
            Kernel::Maxwell => "maxwell",
        }
    }

    /// The interaction in dimension d ([`Interaction::maxwell`] for the Maxwell model).
    ///
    /// Errors: invalid d.
    pub fn interaction(&self, d: usize) -> Result<Interaction> {
        match self {
            Kernel::HardSpheres => Ok(Interaction::HardSpheres),
            Kernel::Maxwell => Interaction::maxwell(d),
        }
    }
}

impl std::str::FromStr for Kernel {
    type Err = SonineError;
    fn from_str(s: &str) -> Result<Self> {
        Kernel::ALL
            .into_iter()
            .find(|k| k.name() == s.trim())
            .ok_or_else(|| {
                let names: Vec<&str> = Kernel::ALL.iter().map(Kernel::name).collect();
                SonineError::InvalidParameter(format!(
                    "unknown model `{s}` (models: {})",
                    names.join(", ")
                ))
            })
    }
}

/// Highest Sonine index of chi the engines accept.
pub const MAX_CHI_INDEX: usize = 16;

/// Validate the Sonine indices of chi's components; returns the highest.
pub fn check_chi(chi: &[usize]) -> Result<usize> {
    let kmax = chi.iter().copied().max().unwrap_or(0);
    if kmax > MAX_CHI_INDEX {
        return Err(SonineError::InvalidParameter(format!(
            "Sonine index {kmax} of chi exceeds {MAX_CHI_INDEX}"
        )));
    }
    Ok(kmax)
}

/// Quadrature orders actually used for one block (docs/theory.md section 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct QuadratureOrders {
    /// Gauss-Hermite nodes of the centre-of-mass component along g (and, for d = 2, of the
    /// perpendicular one).
    pub hermite: usize,
    /// d = 3: Gauss-Laguerre nodes in the squared centre-of-mass radius perpendicular to g
    /// (the integrand is a polynomial of degree D/2 in it after the angle; module `gauss`).
    pub hermite_half: usize,
    /// Generalized Gauss-Laguerre nodes in y = kappa |g|^2 (the integrand is polynomial in |g|^2).
    pub radial: usize,
    /// Nodes for the impact direction (Gauss-Legendre in mu^2 for d = 3, positive half of a
    /// Legendre rule in t for d = 2).
    pub angular: usize,
}

/// The matrices one engine returns for one Sonine component M S_k of chi.
#[derive(Clone, Debug)]
pub struct ComponentMatrices {
    /// Sonine index k of the component chi_k = M S_k.
    pub k: usize,
    /// <phi_n, J[M S_k, psi_n']> (N x N, row = test); or, for engines that evaluate the
    /// symmetrised weak form (Monte Carlo), the whole <phi_n, J[M S_k, psi_n'] + J[psi_n', M S_k]>.
    pub first: Mat<f64>,
    /// <phi_n, J[psi_n', M S_k]>; zero when `first` holds the symmetric sum. Only
    /// first + second enters the block.
    pub second: Mat<f64>,
    /// Standard errors of `first` (Monte Carlo engines), None for exact engines.
    pub first_err: Option<Mat<f64>>,
    /// Standard errors of `second`.
    pub second_err: Option<Mat<f64>>,
}

/// What an engine must compute: one block l, N test and N trial functions. Built only through
/// [`BlockSpec::new`], which validates every field once, so engines can rely on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockSpec {
    d: usize,
    l: usize,
    beta: f64,
    theta: f64,
    n: usize,
    chi_theta: f64,
}

impl BlockSpec {
    /// Block l of dimension d with N radial functions of scale theta, restitution parameter
    /// beta = (1 + alpha)/2 in [1/2, 1] (beta = 1/2 is admitted as a tabulation node), and the
    /// scale chi_theta of chi's Sonine expansion chi_k(c) = theta_chi^(-d/2) M(c/sqrt(theta_chi))
    /// S_k(c^2/theta_chi) (1 for the first-Sonine reference).
    pub fn new(
        d: usize,
        l: usize,
        beta: f64,
        theta: f64,
        n: usize,
        chi_theta: f64,
    ) -> Result<Self> {
        check_dim(d)?;
        check_l(l)?;
        check_basis_size(n)?;
        check_theta(theta)?;
        check_theta(chi_theta)?;
        if !(beta.is_finite() && (0.5..=1.0).contains(&beta)) {
            return Err(SonineError::InvalidParameter(format!(
                "beta = (1 + alpha)/2 must lie in [1/2, 1], got {beta}"
            )));
        }
        Ok(Self {
            d,
            l,
            beta,
            theta,
            n,
            chi_theta,
        })
    }

    /// The same block at another beta (validated).
    pub fn with_beta(&self, beta: f64) -> Result<Self> {
        Self::new(self.d, self.l, beta, self.theta, self.n, self.chi_theta)
    }

    /// Dimension d (2 or 3).
    pub fn d(&self) -> usize {
        self.d
    }
    /// Angular momentum l.
    pub fn l(&self) -> usize {
        self.l
    }
    /// beta = (1 + alpha)/2.
    pub fn beta(&self) -> f64 {
        self.beta
    }
    /// Basis scale theta.
    pub fn theta(&self) -> f64 {
        self.theta
    }
    /// Number of radial functions N.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Scale of chi's Sonine expansion.
    pub fn chi_theta(&self) -> f64 {
        self.chi_theta
    }
}

/// Whether an engine's matrices are exact (to rounding) or statistical estimates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// Exact to rounding (Gauss quadrature of polynomial integrands).
    Exact,
    /// Estimates with standard errors (Monte Carlo sampling).
    Statistical,
}

/// The collision part A of a block, its standard errors (statistical engines) and the quadrature
/// orders used (exact engines).
pub type CollisionPart = (Mat<f64>, Option<Mat<f64>>, Option<QuadratureOrders>);

/// A collision-integral engine (Gauss, Monte Carlo, ...).
pub trait CollisionEngine: Sync {
    /// Short name for reports ("gauss", "montecarlo").
    fn name(&self) -> &'static str;
    /// The options that change the engine's numbers, as a short tag (part of the cache key of
    /// tables in beta; empty for none).
    fn options(&self) -> String {
        String::new()
    }
    /// Exact or statistical. Statistical engines return standard errors with every matrix.
    fn kind(&self) -> EngineKind;
    /// The collision kernel the engine integrates (hard spheres unless it says otherwise);
    /// [`assemble`] adds the Maxwell model's temperature term to its l = 0 block.
    fn interaction(&self) -> Interaction {
        Interaction::HardSpheres
    }
    /// For each Sonine index in `chi`, the first/second collision matrices of block `spec`,
    /// and the quadrature orders used (None if the engine has none).
    fn components(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
    ) -> Result<(Vec<ComponentMatrices>, Option<QuadratureOrders>)>;

    /// For each Sonine index in `chi`, first + second (all the beta tabulation reads). The
    /// default sums [`CollisionEngine::components`]; an engine may compute the sum directly.
    fn summed_components(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
    ) -> Result<(Vec<Mat<f64>>, Option<QuadratureOrders>)> {
        let (mats, ord) = self.components(spec, chi)?;
        Ok((
            mats.into_iter().map(|c| &c.first + &c.second).collect(),
            ord,
        ))
    }

    /// For each Sonine index in `chi`, the first ordering <phi, J[M S_k, psi]> only (all the
    /// HCS collision tensor reads). The default drops the second from
    /// [`CollisionEngine::components`].
    fn first_components(&self, spec: &BlockSpec, chi: &[usize]) -> Result<Vec<Mat<f64>>> {
        Ok(self
            .components(spec, chi)?
            .0
            .into_iter()
            .map(|c| c.first)
            .collect())
    }

    /// The collision part A = sum_k a_k (first_k + second_k) of block `spec` for
    /// chi = sum_k a_k chi_k (`comps` = (k, a_k)), with its standard errors for a statistical
    /// engine (errors of the components added in quadrature) and the quadrature orders used.
    /// The default combines [`CollisionEngine::components`]; an exact engine may weight chi per
    /// quadrature point and form one matrix instead of one per component.
    fn collision_matrix(&self, spec: &BlockSpec, comps: &[(usize, f64)]) -> Result<CollisionPart> {
        let ks: Vec<usize> = comps.iter().map(|c| c.0).collect();
        let (mats, orders) = self.components(spec, &ks)?;
        let (a, err) = weighted_sum(spec.n(), comps, &mats);
        Ok((a, err, orders))
    }
}

/// sum_k a_k (first_k + second_k) and, when the components carry errors, the standard error of
/// the sum (errors added in quadrature).
fn weighted_sum(
    n: usize,
    comps: &[(usize, f64)],
    mats: &[ComponentMatrices],
) -> (Mat<f64>, Option<Mat<f64>>) {
    let mut a = Mat::<f64>::zeros(n, n);
    let mut var: Option<Mat<f64>> = None;
    for (&(k, coef), m) in comps.iter().zip(mats) {
        debug_assert_eq!(k, m.k);
        for j in 0..n {
            for i in 0..n {
                a[(i, j)] += coef * (m.first[(i, j)] + m.second[(i, j)]);
            }
        }
        if let (Some(e1), Some(e2)) = (&m.first_err, &m.second_err) {
            let v = var.get_or_insert_with(|| Mat::zeros(n, n));
            for j in 0..n {
                for i in 0..n {
                    v[(i, j)] += coef * coef * (e1[(i, j)].powi(2) + e2[(i, j)].powi(2));
                }
            }
        }
    }
    let err = var.map(|mut v| {
        for j in 0..n {
            for i in 0..n {
                v[(i, j)] = v[(i, j)].sqrt();
            }
        }
        v
    });
    (a, err)
}

/// Refuse a statistical engine where its errors would be lost (`what` names the operation, e.g.
/// "the beta tabulation of a sweep"): interpolating noisy matrices, or comparing basis sizes that
/// share the same samples, would hide the sampling error.
pub fn require_exact(engine: &dyn CollisionEngine, what: &str) -> Result<()> {
    match engine.kind() {
        EngineKind::Exact => Ok(()),
        EngineKind::Statistical => Err(SonineError::InvalidParameter(format!(
            "{what} needs an exact engine: the {} engine is statistical and its errors would be lost",
            engine.name()
        ))),
    }
}

/// One assembled block.
#[derive(Clone, Debug)]
pub struct Block {
    /// Angular momentum l.
    pub l: usize,
    /// Collision part A^(l).
    pub collision: Mat<f64>,
    /// Drift part D^(l) (theta independent).
    pub drift: Mat<f64>,
    /// Lambda^(l) = A^(l) + (zeta0/2) D^(l).
    pub lambda: Mat<f64>,
    /// Standard errors of the elements of Lambda (statistical engines only). Each is the correct
    /// error of its own element, but the elements are correlated (one draw feeds them all), so
    /// errors of eigenvalues come from independent batches
    /// ([`crate::spectrum::batch_eigenvalues`]); [`crate::spectrum::first_order_errors`] uses
    /// these as a cross-check.
    pub lambda_err: Option<Mat<f64>>,
    /// Quadrature orders used (Gauss engine).
    pub orders: Option<QuadratureOrders>,
}

/// What to assemble.
#[derive(Clone, Debug)]
pub struct AssemblyRequest {
    /// Dimension d (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution alpha in (0, 1].
    pub alpha: f64,
    /// Reference state chi and its zeta0.
    pub reference: ReferenceState,
    /// Blocks l to assemble (each <= MAX_L); only these are computed, each once.
    pub blocks: Vec<usize>,
    /// Radial functions per block, n = 0..N-1.
    pub basis: usize,
    /// Basis scale theta.
    pub theta: f64,
}

impl AssemblyRequest {
    /// A request around the seed's first-Sonine state, theta = 1.
    pub fn first_sonine(d: usize, alpha: f64, blocks: &[usize], basis: usize) -> Result<Self> {
        Ok(Self {
            d,
            alpha,
            reference: ReferenceState::first_sonine(d, alpha)?,
            blocks: blocks.to_vec(),
            basis,
            theta: 1.0,
        })
    }

    /// Check every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        if self.reference.d != self.d || self.reference.alpha != self.alpha {
            return Err(SonineError::InvalidParameter(
                "reference state has a different d or alpha than the request".into(),
            ));
        }
        check_basis_size(self.basis)?;
        for &l in &self.blocks {
            check_l(l)?;
        }
        check_theta(self.theta)?;
        if self.reference.max_index() > MAX_CHI_INDEX {
            return Err(SonineError::InvalidParameter(format!(
                "reference state has {} Sonine terms; at most {} supported",
                self.reference.max_index(),
                MAX_CHI_INDEX
            )));
        }
        Ok(())
    }
}

/// The assembled blocks and the parameters used.
#[derive(Clone, Debug)]
pub struct Assembly {
    /// Dimension d.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// theta.
    pub theta: f64,
    /// N.
    pub basis: usize,
    /// zeta0 used in the drift term.
    pub zeta0: f64,
    /// Engine name.
    pub engine: &'static str,
    /// Blocks in the order requested.
    pub blocks: Vec<Block>,
}

impl Assembly {
    /// The same assembly restricted to the first n radial functions of every block (the basis is
    /// hierarchical, so this equals an assembly at basis size n exactly).
    pub fn truncate(&self, n: usize) -> Result<Assembly> {
        if n == 0 || n > self.basis {
            return Err(SonineError::InvalidBasis {
                got: n,
                max: self.basis,
            });
        }
        let sub = |m: &Mat<f64>| Mat::from_fn(n, n, |i, j| m[(i, j)]);
        Ok(Assembly {
            basis: n,
            blocks: self
                .blocks
                .iter()
                .map(|b| Block {
                    l: b.l,
                    collision: sub(&b.collision),
                    drift: sub(&b.drift),
                    lambda: sub(&b.lambda),
                    lambda_err: b.lambda_err.as_ref().map(sub),
                    orders: b.orders,
                })
                .collect(),
            ..self.clone()
        })
    }

    /// The block with angular momentum l, if it was requested.
    pub fn block(&self, l: usize) -> Option<&Block> {
        self.blocks.iter().find(|b| b.l == l)
    }
}

/// Assemble the requested blocks with the given engine, in parallel over blocks.
pub fn assemble(req: &AssemblyRequest, engine: &dyn CollisionEngine) -> Result<Assembly> {
    req.validate()?;
    let comps = req.reference.components();
    let beta = beta(req.alpha);
    // each distinct block once, in the order requested
    let mut wanted: Vec<usize> = Vec::new();
    for &l in &req.blocks {
        if !wanted.contains(&l) {
            wanted.push(l);
        }
    }
    let blocks: Result<Vec<Block>> = wanted
        .par_iter()
        .map(|&l| {
            let spec = BlockSpec::new(req.d, l, beta, req.theta, req.basis, req.reference.theta)?;
            combine_block(&spec, &comps, engine, req.reference.zeta0)
        })
        .collect();
    let mut blocks = blocks?;
    if matches!(engine.interaction(), Interaction::Maxwell { .. }) {
        for b in blocks.iter_mut().filter(|b| b.l == 0) {
            maxwell_temperature_term(b, &req.reference, req.basis, req.theta)?;
        }
    }
    Ok(Assembly {
        d: req.d,
        alpha: req.alpha,
        theta: req.theta,
        basis: req.basis,
        zeta0: req.reference.zeta0,
        engine: engine.name(),
        blocks,
    })
}

/// The Maxwell model's collision rate nu ~ n T^(1/2) in the l = 0 block (docs/theory.md section
/// 13.8). A perturbation h of the scaled distribution changes the temperature by
/// delta(h) = (2/d) int c^2 h - int h (relative), and with it the rate of the collisions of the
/// reference, so the linearised operator gains (delta(h)/2) J[chi, chi], a term the hard-sphere
/// kernel carries in its |g| and a speed-independent kernel does not. In the basis: the test
/// coefficients of J[chi, chi] are j = (1/2) A x (x the trial coefficients of chi, x_m =
/// int phi_m chi; exact for the triangular Maxwell block, whose row n needs x_m for m <= n
/// only), and delta(psi_n') = t_n' with t = (theta - 1, theta sqrt(2/d), 0, ...) from
/// (2/d) c^2 - 1 = (theta - 1) phi_0 + theta sqrt(2/d) phi_1 (phi_0 = 1,
/// phi_1 = (c^2/theta - d/2)/sqrt(d/2)). A += (1/2) j t^T, Lambda recomputed. Then the l = 0
/// block has the temperature eigenvalue -zeta0/2 beside the density's 0 (tests/maxwell.rs).
pub(crate) fn maxwell_temperature_term(
    b: &mut Block,
    refs: &ReferenceState,
    n: usize,
    theta: f64,
) -> Result<()> {
    let d = refs.d;
    let a = d as f64 / 2.0 - 1.0;
    let comps = refs.components();
    let kmax = comps.iter().map(|c| c.0).max().unwrap_or(0);
    let rule = crate::quadrature::gauss_laguerre(n + kmax + 2, a)?;
    let table = crate::model::basis::RecurrenceTable::new(d, 0, n);
    let mut s = vec![0.0; kmax + 1];
    let mut x = vec![0.0; n];
    for (u, w) in rule.nodes.iter().zip(&rule.weights) {
        crate::model::reference::sonine_values(d, *u, &mut s);
        let chihat: f64 = comps.iter().map(|&(k, ak)| ak * s[k]).sum();
        table.accumulate(refs.theta * u / theta, w * chihat, &mut x);
    }
    let norm = libm::tgamma(d as f64 / 2.0).sqrt().recip();
    x.iter_mut().for_each(|v| *v *= norm);
    let j: Vec<f64> = (0..n)
        .map(|r| 0.5 * (0..n).map(|c| b.collision[(r, c)] * x[c]).sum::<f64>())
        .collect();
    let mut t = vec![0.0; n];
    t[0] = theta - 1.0;
    if n > 1 {
        t[1] = theta * (2.0 / d as f64).sqrt();
    }
    for (r, jr) in j.iter().enumerate() {
        for (c, tc) in t.iter().enumerate() {
            b.collision[(r, c)] += 0.5 * jr * tc;
        }
    }
    b.lambda = combine(&b.collision, &b.drift, refs.zeta0, 0)?;
    Ok(())
}

/// Lambda = A + (zeta0/2) D for block l, refusing non-finite elements.
pub(crate) fn combine(a: &Mat<f64>, drift: &Mat<f64>, zeta0: f64, l: usize) -> Result<Mat<f64>> {
    let lambda = a + faer::Scale(0.5 * zeta0) * drift;
    let finite =
        (0..lambda.ncols()).all(|j| (0..lambda.nrows()).all(|i| lambda[(i, j)].is_finite()));
    if !finite {
        return Err(SonineError::LinearAlgebra(format!(
            "non-finite element in block l = {l}"
        )));
    }
    Ok(lambda)
}

/// Lambda = A + (zeta0/2) D with the engine's collision part A of block `spec`.
fn combine_block(
    spec: &BlockSpec,
    comps: &[(usize, f64)],
    engine: &dyn CollisionEngine,
    zeta0: f64,
) -> Result<Block> {
    let (a, err, orders) = engine.collision_matrix(spec, comps)?;
    let drift = drift_matrix(spec.d(), spec.l(), spec.n())?;
    let lambda = combine(&a, &drift, zeta0, spec.l())?;
    Ok(Block {
        l: spec.l(),
        collision: a,
        drift,
        lambda,
        lambda_err: err,
        orders,
    })
}
