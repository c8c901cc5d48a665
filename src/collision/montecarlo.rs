//! Monte Carlo evaluation of the collision matrices, with a standard error for every element.
//!
//! The engine estimates the same m-averaged matrices as [`super::gauss`] (see its module doc and
//! docs/theory.md sections 4-5), in the scaled units of docs/theory.md section 1 (rates per unit
//! of the scaled time s, the units of the Gauss engine), but in the symmetrised weak form: for
//! each Sonine index k of chi it returns
//!
//! ```text
//!   A_k[(n, n')] = <phi_n, J[chi_k, psi_n'] + J[psi_n', chi_k]>
//!                = int dc1 dc2 chi_k(c1) psi_n'(c2) int ds Theta(s.g)(s.g)
//!                      [phi_n(c1') + phi_n(c2') - phi_n(c1) - phi_n(c2)]
//! ```
//!
//! in [`ComponentMatrices::first`], with [`ComponentMatrices::second`] (and its error) identically
//! zero, so that `first + second` is the same sum the Gauss engine returns and
//! [`super::assemble`] combines both engines alike. (The second form follows from relabelling
//! 1 <-> 2 and s -> -s in <phi, J[psi, chi]>; g = c1 - c2, c1' = c1 - beta (s.g) s,
//! c2' = c2 + beta (s.g) s.) All four values of the test function are taken on one shared draw,
//! so for the collision invariants the bracket vanishes sample by sample: exactly for phi = 1
//! (the mass row l = 0, n = 0 is zero with zero error) and to rounding for phi = c, because
//! c1' + c2' = c1 + c2 (the momentum row l = 1, n = 0 is ~1e-16). Hence the momentum eigenvalue
//! of the l = 1 block is zeta0/2 to rounding, and the density eigenvalue 0, with any number of
//! samples. With Q_l(x, y) = zonal(d, l, x.y, |x|^2 |y|^2) (see [`crate::model::basis::zonal`]):
//!
//! ```text
//!   A_k[(n, n')] = Gamma(d/2) theta^(-l) E[ w  S_k(|c1|^2/theta_chi)  p_n'(|c2|^2/theta)  z_n ],
//!   z_n = (|S|/2)|s.g| [ P_n(c1') + P_n(c2') - P_n(c1) - P_n(c2) ],
//!   P_n(x) = p_n(|x|^2/theta) Q_l(x, c2),
//!   w   = lambda^d exp(-(1 - 1/lambda) (|c1|^2/theta_chi + |c2|^2/theta)),
//! ```
//!
//! with the expectation over
//!
//! - c1 (carrying chi_k) and c2 (carrying the trial function) drawn exactly from Gaussians
//!   widened by a factor lambda >= 1: c1 ~ exp(-|c|^2/(lambda theta_chi)),
//!   c2 ~ exp(-|c|^2/(lambda theta)), i.e. c1 = sqrt(lambda theta_chi) e1,
//!   c2 = sqrt(lambda theta) e2 with e1, e2 ~ pi^(-d/2) exp(-|e|^2) (Box-Muller normal variates).
//!   The normalised Gaussians absorb the prefactors pi^(-d) theta^(-d/2) theta_chi^(-d/2) of
//!   chi_k and psi_n', so the importance weight is the polynomial part times the bounded ratio
//!   w = lambda^d exp(-(lambda - 1)(|e1|^2 + |e2|^2)) <= lambda^d of the true to the sampling
//!   Gaussians of the two particles (w = 1 for lambda = 1);
//! - s uniform on the unit sphere (circle for d = 2), |S| = 2 pi^(d/2)/Gamma(d/2) (4 pi, 2 pi).
//!   The kernel is Theta(s.g)(s.g)|S|; since c1' and c2' are the same for s and -s, the
//!   estimator averages the antithetic pair (s, -s), whose kernel is (|S|/2)|s.g| (same mean,
//!   E[(|S|/2)|s.g|] = b_d |g| = int ds Theta(s.g)(s.g), b_3 = pi, b_2 = 2). Gain and loss share
//!   this kernel: taking the loss with its exact s-integral b_d |g| instead would remove its
//!   s-noise but break the sample-by-sample cancellation of the invariants.
//!
//! Variance: against the previous estimator (two independent draws per sample, one for
//! <phi, J[chi, psi]> with the gain at c1' and one for <phi, J[psi, chi]>, each with its loss
//! integrated over s exactly) the per-sample standard deviation of the elements of A_k is
//! nearly unchanged (ratio new/old over the non-conserved elements of the N = 4 blocks
//! l = 0, 1, 2, d = 2, 3, alpha = 0.8: median 0.97, range 0.26-1.23, the smallest at the nearly
//! conserved energy row of l = 0) while a sample costs one draw instead of two, so the error at
//! equal run time is smaller; the mass and momentum rows have no sampling error at all.
//!
//! Why lambda > 1 by default: with lambda = 1 (sampling the pair's own Gaussians, importance
//! weight purely polynomial) the estimator has finite variance but a huge kurtosis, because the
//! products of test, trial and Sonine polynomials grow like |c|^D, D = 4(N-1) + 2l + 2K. The
//! sample variance then typically underestimates the true one and the mean is skewed (measured
//! with the previous estimator on the N = 3 test blocks: lambda = 1 put 0.4% of the elements
//! beyond 4 standard errors of the exact Gauss value, normal statistics 0.006%; at N = 5 and 8
//! deviations reached 60 and 100 standard errors). Widening the sampling Gaussians bounds the
//! weight (w <= lambda^d) and makes the tails Gaussian: with the default lambda = 2 + D/16
//! ([`MonteCarloEngine::sampling_width`]) the fractions beyond 3 and 4 standard errors are
//! close to the normal ones (re-measured for the symmetrised estimator with
//! `examples/mc_tails.rs`: 10 seeds x 12 blocks at each of N = 3, 5, 8, 4e5 samples, fractions
//! 2.3e-3 to 3.9e-3 beyond 3 and 0 to 1.9e-4 beyond 4 errors against the normal 2.7e-3 and
//! 6.3e-5, rms deviation/error 1.02-1.03; at 5e4 samples the rms reaches 1.1, the sample
//! variance of a heavy-tailed integrand converging slowly).
//! [`MonteCarloEngine::components_with_width`] runs any lambda in [1, 16].
//!
//! Errors: the draw is shared by all elements and all k, so the errors of different elements
//! and of different k are correlated (each is still the correct error of its own element);
//! [`super::assemble`] adds the errors of the k's, which enter Lambda with weights a_k, in
//! quadrature and so ignores that (weak, a_2 being small) correlation. Quantities derived from
//! many elements, such as eigenvalues, get their error bars from independent batches instead
//! ([`crate::spectrum::batch_eigenvalues`]). The standard error of an element is
//! sqrt(M2 / ((S - 1) S)), M2 = sum_i (X_i - mean)^2 the sum of squared deviations: within a
//! chunk mean and M2 are updated sample by sample (Welford: delta = X_t - mean_(t-1),
//! mean_t = mean_(t-1) + delta/t, M2_t = M2_(t-1) + delta (X_t - mean_t)), and the chunks are
//! merged with the pairwise update of Chan et al. (M2 = M2_a + M2_b + delta^2 n_a n_b/(n_a + n_b)).
//! Neither step subtracts two large sums, so an element whose mean is large against its spread
//! keeps its variance (the one-pass sum(X^2) - sum(X)^2/S loses it to cancellation).
//!
//! Reproducibility: the S samples are split into [`CHUNKS`] fixed chunks (sizes differ by at most
//! one); chunk j uses the Xoshiro256++ stream `seed_from_u64(seed)` advanced by j jumps (2^128
//! steps each, so the streams never overlap). Chunks run in parallel with rayon and are combined
//! in chunk order, so the result is bit-identical for any number of threads.
//!
//! Cost per sample: O(N) recurrences (trial values at c2, the four test values interleaved,
//! Sonine values at c1) and O(K N^2) accumulation. Measured CPU time on one core
//! (`examples/mc_throughput.rs`, K = 2, alpha = 0.8): 5.3e6 samples/s for d = 3, l = 1, N = 4,
//! 3.3e6 for N = 8, 6.7e6 for d = 2, l = 1, N = 4; the previous two-draw estimator managed
//! 2.4e6, 1.7e6 and 2.9e6.

use super::{
    check_chi, BlockSpec, CollisionEngine, ComponentMatrices, Interaction, QuadratureOrders,
};
use crate::error::{Result, SonineError};
use crate::model::basis::{sphere_area, zonal, RecurrenceTable};
use crate::model::reference::sonine_values;
use faer::Mat;
use rand::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Number of independent random streams (chunks) the samples are split into. Fixed, so results
/// do not depend on the number of threads.
pub const CHUNKS: usize = 64;

/// Largest sampling width lambda accepted by [`MonteCarloEngine::components_with_width`].
pub const MAX_WIDTH: f64 = 16.0;

/// Monte Carlo collision engine: every matrix element with its standard error.
///
/// [`CollisionEngine::components`] uses the sampling width
/// [`MonteCarloEngine::sampling_width`]; the estimator is described in the module doc.
#[derive(Clone, Copy, Debug)]
pub struct MonteCarloEngine {
    /// Number S of samples (c1, c2, s) per block, shared by all elements and all Sonine
    /// components; at least 2 (the error needs a sample variance). The errors fall like S^(-1/2).
    pub samples: u64,
    /// Seed of the random streams; the same seed gives bit-identical matrices.
    pub seed: u64,
    /// The collision kernel (hard spheres by default): the antithetic kernel (|S|/2)|s.g| of
    /// the module doc for hard spheres, (|S|/2) 2 nu/|S| = nu for the inelastic Maxwell model
    /// (docs/theory.md section 13), with the same draws and bookkeeping.
    pub interaction: Interaction,
}

/// Everything one sample needs, precomputed per block.
struct Setup {
    d: usize,
    l: usize,
    n: usize,
    beta: f64,
    /// sqrt(lambda theta_chi), sqrt(lambda theta): velocity = factor x standard draw.
    fchi: f64,
    ftr: f64,
    lambda: f64,
    /// lambda^d (weight normalisation of the two particles).
    wnorm: f64,
    inv_th: f64,
    /// Laguerre recurrence of the block.
    rec: RecurrenceTable,
    chi: Vec<usize>,
    kmax: usize,
    half_sphere: f64,
    /// The kernel's constant for a speed-independent kernel ((|S|/2) 2 nu/|S| for the Maxwell
    /// model); None for hard spheres, whose kernel (|S|/2)|s.g| is taken per sample.
    constant_kernel: Option<f64>,
}

/// Running means and sums of squared deviations M2 of a set of quantities over `count`
/// samples (layout [k][n][n'] in the engine).
#[derive(Clone, Debug)]
struct Moments {
    count: u64,
    mean: Vec<f64>,
    m2: Vec<f64>,
}

impl Moments {
    fn new(len: usize) -> Self {
        Self {
            count: 0,
            mean: vec![0.0; len],
            m2: vec![0.0; len],
        }
    }

    /// Merge `other` into `self` (Chan et al.): the combined mean and
    /// M2 = M2_a + M2_b + delta^2 n_a n_b / (n_a + n_b), delta = mean_b - mean_a.
    fn merge(&mut self, other: &Moments) {
        if other.count == 0 {
            return;
        }
        let (na, nb) = (self.count as f64, other.count as f64);
        let tot = na + nb;
        for i in 0..self.mean.len() {
            let delta = other.mean[i] - self.mean[i];
            self.mean[i] += delta * nb / tot;
            self.m2[i] += other.m2[i] + delta * delta * na * nb / tot;
        }
        self.count += other.count;
    }
}

/// One Welford step for the sample `x`, the t-th of its chunk (`inv_t` = 1/t).
#[inline(always)]
fn welford(mean: &mut f64, m2: &mut f64, x: f64, inv_t: f64) {
    let delta = x - *mean;
    *mean += delta * inv_t;
    *m2 += delta * (x - *mean);
}

/// Per-sample scratch vectors.
struct Scratch {
    u: Vec<f64>,
    z: Vec<f64>,
    sk: Vec<f64>,
}

/// Uniform variate in the open interval (0, 1).
#[inline(always)]
fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// Two independent normal variates of variance 1/2 (density pi^(-1/2) e^(-x^2)), Box-Muller.
#[inline(always)]
fn normal_pair(rng: &mut Xoshiro256PlusPlus) -> (f64, f64) {
    let r = (-uniform(rng).ln()).sqrt();
    let (s, c) = (2.0 * PI * uniform(rng)).sin_cos();
    (r * c, r * s)
}

#[inline(always)]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn scaled(f: f64, e: &[f64; 3]) -> [f64; 3] {
    [f * e[0], f * e[1], f * e[2]]
}

impl Setup {
    /// Draw e1, e2 (density pi^(-d/2) e^(-|e|^2) each) and s (uniform on the unit sphere).
    #[inline(always)]
    fn draw(&self, rng: &mut Xoshiro256PlusPlus) -> ([f64; 3], [f64; 3], [f64; 3]) {
        if self.d == 3 {
            let (a, b) = normal_pair(rng);
            let (c, e) = normal_pair(rng);
            let (f, g) = normal_pair(rng);
            let z = 2.0 * uniform(rng) - 1.0;
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let (sn, cs) = (2.0 * PI * uniform(rng)).sin_cos();
            ([a, b, c], [e, f, g], [rho * cs, rho * sn, z])
        } else {
            let (a, b) = normal_pair(rng);
            let (c, e) = normal_pair(rng);
            let (sn, cs) = (2.0 * PI * uniform(rng)).sin_cos();
            ([a, b, 0.0], [c, e, 0.0], [cs, sn, 0.0])
        }
    }

    /// Add the sample (e1, e2, s), the t-th of its chunk (`inv_t` = 1/t), to the running moments
    /// (Welford, [k][n][n'] layout):
    /// c1 = sqrt(lambda theta_chi) e1 carries chi_k, c2 = sqrt(lambda theta) e2 the trial function,
    /// and the test vector is z_n = K [phi_n(c1') + phi_n(c2') - phi_n(c1) - phi_n(c2)] with one
    /// kernel K = (|S|/2)|s.g| for all four terms. `w0` is the importance weight.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add_sample(
        &self,
        e1: &[f64; 3],
        e2: &[f64; 3],
        s: &[f64; 3],
        w0: f64,
        inv_t: f64,
        w: &mut Scratch,
        acc: &mut Moments,
    ) {
        let (n, l, d) = (self.n, self.l, self.d);
        let c1 = scaled(self.fchi, e1);
        let c2 = scaled(self.ftr, e2);
        let g = [c1[0] - c2[0], c1[1] - c2[1], c1[2] - c2[2]];
        let sg = dot(s, &g);
        let v = self.beta * sg;
        let c1p = [c1[0] - v * s[0], c1[1] - v * s[1], c1[2] - v * s[2]];
        let c2p = [c2[0] + v * s[0], c2[1] + v * s[1], c2[2] + v * s[2]];
        // trial values p_n'(|c2|^2/theta)
        self.rec.write(self.lambda * dot(e2, e2), 1.0, &mut w.u);
        // test function at the four velocities, weighted by +K (gain) and -K (loss); for the
        // collision invariants the four terms cancel exactly (phi = 1) or to rounding (phi = c)
        let t2 = dot(&c2, &c2);
        let kern = match self.constant_kernel {
            None => self.half_sphere * sg.abs(),
            Some(k) => k,
        };
        let (a1, a2, b1, b2) = (dot(&c1p, &c1p), dot(&c2p, &c2p), dot(&c1, &c1), t2);
        let q = [
            zonal(d, l, dot(&c1p, &c2), a1 * t2),
            zonal(d, l, dot(&c2p, &c2), a2 * t2),
            zonal(d, l, dot(&c1, &c2), b1 * t2),
            zonal(d, l, t2, t2 * t2),
        ];
        w.z.iter_mut().for_each(|z| *z = 0.0);
        self.rec.accumulate_many(
            [a1, a2, b1, b2].map(|x| x * self.inv_th),
            [kern * q[0], kern * q[1], -kern * q[2], -kern * q[3]],
            &mut w.z,
        );
        // X_(k,n,n') = w0 S_k(|c1|^2/theta_chi) z_n u_n': update its mean and M2
        sonine_values(d, self.lambda * dot(e1, e1), &mut w.sk);
        let nn = n * n;
        for (j, &k) in self.chi.iter().enumerate() {
            let wk = w0 * w.sk[k];
            let mean = &mut acc.mean[j * nn..(j + 1) * nn];
            let m2 = &mut acc.m2[j * nn..(j + 1) * nn];
            for i in 0..n {
                let zi = wk * w.z[i];
                let row = i * n..(i + 1) * n;
                for ((m, q), &y) in mean[row.clone()].iter_mut().zip(&mut m2[row]).zip(&w.u) {
                    welford(m, q, zi * y, inv_t);
                }
            }
        }
    }

    /// Moments of one chunk of `count` samples from `rng`.
    fn chunk(&self, mut rng: Xoshiro256PlusPlus, count: u64) -> Moments {
        let n = self.n;
        let mut acc = Moments::new(self.chi.len() * n * n);
        let mut w = Scratch {
            u: vec![0.0; n],
            z: vec![0.0; n],
            sk: vec![0.0; self.kmax + 1],
        };
        for t in 1..=count {
            let (e1, e2, s) = self.draw(&mut rng);
            // weight of the true to the widened Gaussians
            let w0 = self.wnorm * (-(self.lambda - 1.0) * (dot(&e1, &e1) + dot(&e2, &e2))).exp();
            self.add_sample(&e1, &e2, &s, w0, 1.0 / t as f64, &mut w, &mut acc);
        }
        acc.count = count;
        acc
    }
}

impl MonteCarloEngine {
    /// The engine of batch b (0-based) of `batches` independent batches sharing `total` samples:
    /// total/batches samples (at least 2) and the seed `seed * 1_000_003 + b` (wrapping), so
    /// the batches draw from different streams and the whole set is reproducible from `seed`.
    pub fn batch(total: u64, batches: usize, seed: u64, b: usize) -> Self {
        Self {
            samples: (total / batches.max(1) as u64).max(2),
            seed: seed.wrapping_mul(1_000_003).wrapping_add(b as u64),
            interaction: Interaction::HardSpheres,
        }
    }

    /// Default sampling width lambda = 2 + D/16 for block l with N functions and chi of highest
    /// Sonine index `kmax`, D = 4(N-1) + 2l + 2 kmax the polynomial degree of the integrand
    /// (chosen from measured errors at N = 3, 5, 8; the optimum is broad).
    pub fn sampling_width(l: usize, n: usize, kmax: usize) -> f64 {
        let deg = 4 * n.max(1).saturating_sub(1) + 2 * l + 2 * kmax;
        2.0 + deg as f64 / 16.0
    }

    /// The estimates and standard errors with sampling Gaussians widened by `width` = lambda in
    /// [1, [`MAX_WIDTH`]] (lambda = 1: the pair's own Gaussians). Same validation and output as
    /// [`CollisionEngine::components`].
    pub fn components_with_width(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
        width: f64,
    ) -> Result<Vec<ComponentMatrices>> {
        self.validate(chi)?;
        if !(width.is_finite() && (1.0..=MAX_WIDTH).contains(&width)) {
            return Err(SonineError::InvalidParameter(format!(
                "Monte Carlo sampling width must lie in [1, {MAX_WIDTH}], got {width}"
            )));
        }
        Ok(self.run(spec, chi, width))
    }

    /// The same engine with another collision kernel.
    pub fn with_interaction(self, interaction: Interaction) -> Self {
        Self {
            interaction,
            ..self
        }
    }

    fn validate(&self, chi: &[usize]) -> Result<()> {
        check_chi(chi)?;
        self.interaction.validate()?;
        if self.samples < 2 {
            return Err(SonineError::InvalidParameter(format!(
                "Monte Carlo needs at least 2 samples, got {}",
                self.samples
            )));
        }
        Ok(())
    }

    /// The estimator of the module doc (input already validated).
    fn run(&self, spec: &BlockSpec, chi: &[usize], lambda: f64) -> Vec<ComponentMatrices> {
        let (d, l, n) = (spec.d(), spec.l(), spec.n());
        let rec = RecurrenceTable::new(d, l, n);
        let df = d as f64;
        let sphere = sphere_area(d);
        let setup = Setup {
            d,
            l,
            n,
            beta: spec.beta(),
            fchi: (lambda * spec.chi_theta()).sqrt(),
            ftr: (lambda * spec.theta()).sqrt(),
            lambda,
            wnorm: lambda.powi(d as i32),
            inv_th: 1.0 / spec.theta(),
            rec,
            chi: chi.to_vec(),
            kmax: chi.iter().copied().max().unwrap_or(0),
            half_sphere: 0.5 * sphere,
            constant_kernel: match self.interaction {
                Interaction::HardSpheres => None,
                Interaction::Maxwell { .. } => Some(0.5 * sphere * self.interaction.rate(d)),
            },
        };
        // chunk j: the stream seed_from_u64(seed) advanced by j jumps
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let (base, rem) = (self.samples / CHUNKS as u64, self.samples % CHUNKS as u64);
        let mut tasks = Vec::with_capacity(CHUNKS);
        for j in 0..CHUNKS as u64 {
            tasks.push((rng.clone(), base + u64::from(j < rem)));
            rng.jump();
        }
        let chunks: Vec<Moments> = tasks
            .into_par_iter()
            .map(|(r, c)| setup.chunk(r, c))
            .collect();

        // merge in chunk order (Chan's pairwise update)
        let mut all = Moments::new(chi.len() * n * n);
        for c in &chunks {
            all.merge(c);
        }
        let (mean, m2) = (&all.mean, &all.m2);
        let s = all.count as f64;
        let pref = libm::tgamma(df / 2.0) * spec.theta().powi(-(l as i32));
        let nn = n * n;
        let value = |off: usize| Mat::<f64>::from_fn(n, n, |i, j| pref * mean[off + i * n + j]);
        let error = |off: usize| {
            Mat::<f64>::from_fn(n, n, |i, j| {
                pref * (m2[off + i * n + j] / ((s - 1.0) * s)).sqrt()
            })
        };
        chi.iter()
            .enumerate()
            .map(|(j, &k)| ComponentMatrices {
                k,
                first: value(j * nn),
                second: Mat::zeros(n, n),
                first_err: Some(error(j * nn)),
                second_err: Some(Mat::zeros(n, n)),
            })
            .collect()
    }
}

impl CollisionEngine for MonteCarloEngine {
    fn name(&self) -> &'static str {
        match self.interaction {
            Interaction::HardSpheres => "montecarlo",
            Interaction::Maxwell { .. } => "montecarlo:maxwell",
        }
    }

    fn interaction(&self) -> Interaction {
        self.interaction
    }

    fn kind(&self) -> super::EngineKind {
        super::EngineKind::Statistical
    }

    /// For every k in `chi`, the estimate of the symmetrised matrix
    /// <phi_n, J[chi_k, psi_n'] + J[psi_n', chi_k]> in `first` with its standard errors in
    /// `first_err`, and `second` = `second_err` = 0 (see the module doc), at the default sampling
    /// width; no quadrature orders (None).
    fn components(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
    ) -> Result<(Vec<ComponentMatrices>, Option<QuadratureOrders>)> {
        let kmax = chi.iter().copied().max().unwrap_or(0);
        let width = Self::sampling_width(spec.l(), spec.n(), kmax);
        Ok((self.components_with_width(spec, chi, width)?, None))
    }
}

#[cfg(test)]
mod tests {
    use super::{welford, Moments};

    /// Moments of `xs` split into chunks of `chunk` samples, each accumulated by the engine's
    /// Welford step and merged by its Chan update.
    fn moments(xs: &[f64], chunk: usize) -> Moments {
        let mut all = Moments::new(1);
        for part in xs.chunks(chunk) {
            let mut c = Moments::new(1);
            for (t, &x) in part.iter().enumerate() {
                welford(&mut c.mean[0], &mut c.m2[0], x, 1.0 / (t + 1) as f64);
            }
            c.count = part.len() as u64;
            all.merge(&c);
        }
        all
    }

    /// A large mean with a tiny spread: x_i = 1e9 + 1e-3 (i mod 7 - 3). The exact M2 is
    /// n/7 * 1e-6 * (9 + 4 + 1 + 0 + 1 + 4 + 9) for n a multiple of 7. The one-pass formula
    /// sum x^2 - (sum x)^2 / n, which the engine used before, loses every digit here (its
    /// rounding error is ~ eps * n * 1e18 = 1e5 n against M2 = 4e-6 n); Welford within chunks and
    /// the Chan merge keep M2 to ~1e-6 relative (the spread is 1e-12 of the mean).
    #[test]
    fn variance_survives_a_large_mean() {
        let n = 7 * 1000;
        let xs: Vec<f64> = (0..n)
            .map(|i| 1e9 + 1e-3 * ((i % 7) as f64 - 3.0))
            .collect();
        let exact = (n / 7) as f64 * 1e-6 * 28.0;
        for chunk in [n, 64, 7 * 13, 1] {
            let m = moments(&xs, chunk);
            assert_eq!(m.count, n as u64);
            assert!(
                (m.mean[0] / 1e9 - 1.0).abs() < 1e-15,
                "chunk {chunk}: {}",
                m.mean[0]
            );
            let rel = (m.m2[0] / exact - 1.0).abs();
            assert!(
                rel < 1e-4,
                "chunk {chunk}: M2 = {} against {exact}",
                m.m2[0]
            );
        }
        // the data are a real cancellation case: the one-pass formula is wrong by orders of
        // magnitude (or clipped to 0)
        let (s1, s2) = xs.iter().fold((0.0, 0.0), |(a, b), &x| (a + x, b + x * x));
        let one_pass = (s2 - s1 * (s1 / n as f64)).max(0.0);
        assert!(
            (one_pass / exact - 1.0).abs() > 0.5,
            "one-pass M2 = {one_pass}"
        );
    }

    /// Merging is exact bookkeeping: an empty chunk changes nothing, and two halves merge to the
    /// moments of the whole (against a two-pass computation).
    #[test]
    fn merge_matches_two_pass() {
        let xs: Vec<f64> = (0..1000)
            .map(|i| ((i * 37) % 101) as f64 * 0.25 - 3.0)
            .collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let m2: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
        let mut m = moments(&xs, 333);
        m.merge(&Moments::new(1));
        assert_eq!(m.count, 1000);
        assert!((m.mean[0] - mean).abs() < 1e-13 * mean.abs().max(1.0));
        assert!((m.m2[0] / m2 - 1.0).abs() < 1e-13);
    }
}
