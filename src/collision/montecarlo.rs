//! Monte Carlo evaluation of the collision matrices, with a standard error for every element.
//!
//! The engine estimates the same m-averaged matrices as [`super::gauss`] (see its module doc and
//! docs/theory.md sections 4-5): for each Sonine index k of chi,
//! `first[(n, n')] = <phi_n, J[chi_k, psi_n']>` and `second[(n, n')] = <phi_n, J[psi_n', chi_k]>`,
//! gain minus loss, in the scaled units of docs/theory.md section 1 (rates per unit of the scaled
//! time s, the units of the Gauss engine). For one term write c_chi for the velocity carrying
//! chi_k and t for the one carrying the trial function (first: c_chi = c1, t = c2; second:
//! t = c1, c_chi = c2), g = c1 - c2, c1' = c1 - beta (s.g) s and
//! Q_l(x, y) = zonal(d, l, x.y, |x|^2 |y|^2) (see [`crate::model::basis::zonal`]). Then
//!
//! ```text
//!   M_nn' = Gamma(d/2) theta^(-l) E[ w  S_k(|c_chi|^2/theta_chi)  p_n'(|t|^2/theta)  z_n ],
//!   z_n   = (|S|/2) |s.g| p_n(|c1'|^2/theta) Q_l(c1', t)  -  b_d |g| p_n(|c1|^2/theta) Q_l(c1, t),
//!   w     = lambda^d exp(-(1 - 1/lambda) (|c_chi|^2/theta_chi + |t|^2/theta)),
//! ```
//!
//! with the expectation over
//!
//! - c_chi and t drawn exactly from Gaussians widened by a factor lambda >= 1:
//!   c_chi ~ exp(-|c|^2/(lambda theta_chi)), t ~ exp(-|c|^2/(lambda theta)) (Box-Muller normal
//!   variates). The normalised Gaussians absorb the prefactors pi^(-d) theta^(-d/2)
//!   theta_chi^(-d/2) of chi_k and psi_n', so the importance weight is the polynomial part times
//!   the bounded ratio w <= lambda^d of the true to the sampling Gaussians (w = 1 for lambda = 1);
//! - s uniform on the unit sphere (circle for d = 2), |S| = 2 pi^(d/2)/Gamma(d/2) (4 pi, 2 pi).
//!   The kernel is Theta(s.g)(s.g)|S|; since c1' is the same for s and -s, the estimator averages
//!   the antithetic pair (s, -s), whose kernel is (|S|/2)|s.g| (same mean, no sample wasted on
//!   the wrong hemisphere);
//! - no impact vector for the loss term: int ds Theta(s.g)(s.g) = b_d |g| (b_3 = pi, b_2 = 2)
//!   is used exactly, which removes the s-noise of the loss. (Evaluating the loss with the gain's
//!   s instead was measured to raise the errors by a median factor 1.1-1.2.) The one exception is
//!   the row of the constant test function (l = 0, n = 0), where the loss is taken with the
//!   gain's s: there phi(c1') - phi(c1) = 0 sample by sample, so that row is exactly zero with
//!   zero error (mass conservation holds exactly, as in the Gauss engine).
//!
//! Why lambda > 1 by default: with lambda = 1 (sampling the pair's own Gaussians, importance
//! weight purely polynomial) the estimator has finite variance but a huge kurtosis, because the
//! products of test, trial and Sonine polynomials grow like |c|^D, D = 4(N-1) + 2l + 2K. The
//! sample variance then typically underestimates the true one and the mean is skewed. Measured
//! on the 324 elements of the N = 3 test blocks (d = 2, 3; l = 0, 1, 2; theta = 1, 1.5;
//! first-Sonine chi), lambda = 1 put 0.4% of the elements beyond 4 standard errors of the exact
//! Gauss value (normal statistics: 0.006%) and 10 of 20 seeds had at least one such element; at
//! N = 5 and 8 every seed had, with deviations up to 60 and 100 standard errors. Widening the
//! sampling Gaussians bounds the weight (w <= lambda^d) and makes the tails Gaussian: with the
//! default lambda = 2 + D/16 ([`MonteCarloEngine::sampling_width`]) the fractions beyond 3 and 4
//! standard errors were the normal ones at N = 3, 5 and 8, and the errors 5-6 times smaller
//! than with lambda = 1 at the same S. [`MonteCarloEngine::components_with_width`] runs any
//! lambda in [1, 16].
//!
//! Each of the S samples consists of two independent draws (e1, e2, s), one for `first` and one
//! for `second`, with c1 = sqrt(lambda theta_1) e1, c2 = sqrt(lambda theta_2) e2,
//! (theta_1, theta_2) = (theta_chi, theta) for `first` and (theta, theta_chi) for `second`, and
//! e1, e2 ~ pi^(-d/2) exp(-|e|^2). Within one term the draw is shared by all elements and all k,
//! so the errors of different elements and of different k are correlated (each is still the
//! correct error of its own element). The two terms are independent, so the error that
//! [`super::assemble`] gives Lambda (first and second added in quadrature) is correct: measured
//! ratio of the scatter over 40 seeds to the reported error 0.82-1.25 (mean 1.0) over all
//! elements of the N = 3 blocks l = 0, 1, 2, whereas one draw shared by both terms gave
//! 0.7-1.4 because first and second are then correlated. Only the weak correlation between
//! the k's, which enter Lambda with weights a_k, is still ignored by `assemble`. The standard
//! error of an element is sqrt(var/S), with the per-sample variance var from the sums of X and
//! X^2 of each chunk merged over chunks with the pairwise (Chan et al.) update.
//!
//! Reproducibility: the S samples are split into [`CHUNKS`] fixed chunks (sizes differ by at most
//! one); chunk j uses the Xoshiro256++ stream `seed_from_u64(seed)` advanced by j jumps (2^128
//! steps each, so the streams never overlap). Chunks run in parallel with rayon and are combined
//! in chunk order, so the result is bit-identical for any number of threads.
//!
//! Cost per sample and term: O(N) recurrences (trial values at t, test values at c1 and c1',
//! Sonine values) and O(K N^2) accumulation; about 2.7e6 samples/s (N = 4) and 1.8e6 samples/s
//! (N = 8) on one core for d = 3, l = 1, K = 2 (a sample = one draw for each term).

use super::{check_chi, BlockSpec, CollisionEngine, ComponentMatrices, QuadratureOrders};
use crate::error::{Result, SonineError};
use crate::model::basis::{zonal, RecurrenceTable};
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
    /// Number S of samples (c1, c2, s) per block, shared by both terms and all elements; at
    /// least 2 (the error needs a sample variance). The errors fall like S^(-1/2).
    pub samples: u64,
    /// Seed of the random streams; the same seed gives bit-identical matrices.
    pub seed: u64,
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
    bd: f64,
    half_sphere: f64,
}

/// Sums of X and X^2 over one chunk; layout [term][k][n][n'] (term 0 = first, 1 = second).
struct Sums {
    count: u64,
    s1: Vec<f64>,
    s2: Vec<f64>,
}

/// Per-sample scratch vectors.
struct Scratch {
    u: Vec<f64>,
    u2: Vec<f64>,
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

    /// Add the sample (e1, e2, s) of term `first` (chi at c1) or second (trial at c1) to that
    /// term's sums s1, s2 ([k][n][n'] layout). `w0` is the common importance weight.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add_term(
        &self,
        first: bool,
        e1: &[f64; 3],
        e2: &[f64; 3],
        s: &[f64; 3],
        w0: f64,
        w: &mut Scratch,
        s1: &mut [f64],
        s2: &mut [f64],
    ) {
        let (n, l, d) = (self.n, self.l, self.d);
        // (c1, c2), the trial velocity t, |t|^2/theta and |c_chi|^2/theta_chi
        let (c1, c2, xt, xchi) = if first {
            (
                scaled(self.fchi, e1),
                scaled(self.ftr, e2),
                self.lambda * dot(e2, e2),
                self.lambda * dot(e1, e1),
            )
        } else {
            (
                scaled(self.ftr, e1),
                scaled(self.fchi, e2),
                self.lambda * dot(e1, e1),
                self.lambda * dot(e2, e2),
            )
        };
        let t = if first { c2 } else { c1 };
        let g = [c1[0] - c2[0], c1[1] - c2[1], c1[2] - c2[2]];
        let sg = dot(s, &g);
        let v = self.beta * sg;
        let c1p = [c1[0] - v * s[0], c1[1] - v * s[1], c1[2] - v * s[2]];
        let t2 = dot(&t, &t);
        // trial values p_n'(|t|^2/theta) and their squares
        self.rec.write(xt, 1.0, &mut w.u);
        for (y, &x) in w.u2.iter_mut().zip(&w.u) {
            *y = x * x;
        }
        // gain: antithetic kernel (|S|/2)|s.g|, test function at c1'
        let c1p2 = dot(&c1p, &c1p);
        let q = zonal(d, l, dot(&c1p, &t), c1p2 * t2);
        let kern = self.half_sphere * sg.abs();
        self.rec.write(c1p2 * self.inv_th, kern * q, &mut w.z);
        // loss: exact s-integral b_d |g|, test function at c1
        let c12 = dot(&c1, &c1);
        let q = zonal(d, l, dot(&c1, &t), c12 * t2);
        let gn = dot(&g, &g).sqrt();
        self.rec
            .accumulate(c12 * self.inv_th, -self.bd * gn * q, &mut w.z);
        if l == 0 {
            // phi_0 is constant: phi(c1') - phi(c1) = 0 for every sample (mass conservation)
            w.z[0] = 0.0;
        }
        // X_(k,n,n') = w0 S_k z_n u_n': accumulate X and X^2
        sonine_values(d, xchi, &mut w.sk);
        let nn = n * n;
        for (j, &k) in self.chi.iter().enumerate() {
            let wk = w0 * w.sk[k];
            let b1 = &mut s1[j * nn..(j + 1) * nn];
            let b2 = &mut s2[j * nn..(j + 1) * nn];
            for i in 0..n {
                let zi = wk * w.z[i];
                let zi2 = zi * zi;
                for (x, &y) in b1[i * n..(i + 1) * n].iter_mut().zip(&w.u) {
                    *x += zi * y;
                }
                for (x, &y) in b2[i * n..(i + 1) * n].iter_mut().zip(&w.u2) {
                    *x += zi2 * y;
                }
            }
        }
    }

    /// Sums of one chunk of `count` samples from `rng`.
    fn chunk(&self, mut rng: Xoshiro256PlusPlus, count: u64) -> Sums {
        let n = self.n;
        let per = self.chi.len() * n * n;
        let mut s1 = vec![0.0; 2 * per];
        let mut s2 = vec![0.0; 2 * per];
        let mut w = Scratch {
            u: vec![0.0; n],
            u2: vec![0.0; n],
            z: vec![0.0; n],
            sk: vec![0.0; self.kmax + 1],
        };
        let (f1, f2) = s1.split_at_mut(per);
        let (q1, q2) = s2.split_at_mut(per);
        for _ in 0..count {
            // independent draws for the two terms (see the module doc)
            for (first, acc1, acc2) in [(true, &mut *f1, &mut *q1), (false, &mut *f2, &mut *q2)] {
                let (e1, e2, s) = self.draw(&mut rng);
                // weight of the true to the widened Gaussians
                let w0 =
                    self.wnorm * (-(self.lambda - 1.0) * (dot(&e1, &e1) + dot(&e2, &e2))).exp();
                self.add_term(first, &e1, &e2, &s, w0, &mut w, acc1, acc2);
            }
        }
        Sums { count, s1, s2 }
    }
}

impl MonteCarloEngine {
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

    fn validate(&self, chi: &[usize]) -> Result<()> {
        check_chi(chi)?;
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
        let sphere = 2.0 * PI.powf(df / 2.0) / libm::tgamma(df / 2.0);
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
            bd: if d == 3 { PI } else { 2.0 },
            half_sphere: 0.5 * sphere,
        };
        // chunk j: the stream seed_from_u64(seed) advanced by j jumps
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let (base, rem) = (self.samples / CHUNKS as u64, self.samples % CHUNKS as u64);
        let mut tasks = Vec::with_capacity(CHUNKS);
        for j in 0..CHUNKS as u64 {
            tasks.push((rng.clone(), base + u64::from(j < rem)));
            rng.jump();
        }
        let sums: Vec<Sums> = tasks
            .into_par_iter()
            .map(|(r, c)| setup.chunk(r, c))
            .collect();

        // merge in chunk order: running mean and M2 (sum of squared deviations), Chan's update
        let len = 2 * chi.len() * n * n;
        let mut mean = vec![0.0; len];
        let mut m2 = vec![0.0; len];
        let mut count = 0u64;
        for c in sums.iter().filter(|c| c.count > 0) {
            let (na, nb) = (count as f64, c.count as f64);
            let tot = na + nb;
            for i in 0..len {
                let mb = c.s1[i] / nb;
                let m2b = (c.s2[i] - c.s1[i] * mb).max(0.0);
                let delta = mb - mean[i];
                mean[i] += delta * nb / tot;
                m2[i] += m2b + delta * delta * na * nb / tot;
            }
            count += c.count;
        }
        let s = count as f64;
        let pref = libm::tgamma(df / 2.0) * spec.theta().powi(-(l as i32));
        let nn = n * n;
        let per = chi.len() * nn;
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
                second: value(per + j * nn),
                first_err: Some(error(j * nn)),
                second_err: Some(error(per + j * nn)),
            })
            .collect()
    }
}

impl CollisionEngine for MonteCarloEngine {
    fn name(&self) -> &'static str {
        "montecarlo"
    }

    fn kind(&self) -> super::EngineKind {
        super::EngineKind::Statistical
    }

    /// Estimates of `first` and `second` for every k in `chi`, with their standard errors in
    /// `first_err` / `second_err`, at the default sampling width; no quadrature orders (None).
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
