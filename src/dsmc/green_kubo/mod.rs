//! Green-Kubo time correlation functions measured in the DSMC of the scaled homogeneous cooling
//! state, and the transport coefficients kappa*, mu*, eta* from their integrals
//! (docs/dsmc.md, section "Green-Kubo time correlations").
//!
//! **What is measured.** R independent replicas of n particles each run the HCS process of
//! [`super::hcs`] (sequential pair selection, zero total momentum, energy rescaled to
//! <c^2> = d/2 at every sample). Every `sample_every` collisions per particle the one-particle
//! sums A = sum_i a(c_i), B = sum_i b(c_i) are formed and every sample is a time origin: the
//! correlation `C(s) = <A(s0 + s) B(s0)>/n` is averaged over all origins s0 of a replica, and the
//! replica means give the error bar of every point. Time: C collisions per particle is
//! s = C/nu in units l/v0 ((2.8); nu the measured collision frequency).
//!
//! In the Boltzmann limit C(s) = int a [e^(s Lambda) h_b] dc (physics notes, section 14), with
//! the initial function h_b of the N-particle ensemble. With the total momentum fixed at zero,
//! exchangeable particles have `h_b = chi (b - c <c b>/<c_z^2>)` for odd b (the constraint's pair
//! correlation, `-<a c><c b>/<c_z^2>` per particle); it has no component along the momentum mode
//! (its left eigenvector is c: int c h_b = 0), so the simulation applies the theory's momentum
//! projection P by itself. The energy rescaling fixes sum c^2, which acts only on functions not
//! orthogonal to c^2; every flux used here is (odd or traceless).
//!
//! **The sources.** The Green-Kubo forms of docs/theory.md section 6 need e^(s Lambda) applied
//! to c_i xi2_j = w c_i c_j chi, P(c_z xi3) and P(c_z xi1), with w(c) = -chi'(c)/(c chi(c))
//! (2 for a Maxwellian). With h_b as above the weights that give exactly these functions are
//!
//!   eta:   a = D_k(c) (the d(d+2)/2 - 1 orthonormal traceless components, c_x c_y, ...),  b = w D_k,
//!   kappa: a = Sigma_z = c_z (c^2 - (d+2)/2),  b_3 = c_z w (c^2 - 1),
//!   mu:    a = Sigma_z,                        b_1 = c_z w (1/2 - c^2),
//!
//! (any multiple of c_z may be added to b: the constraint removes it; these choices make
//! int c_z chi b = 0 exactly for the Maxwellian). The weight w is that of
//! chi_S = M (1 + a2 S2 + a3 S3) with a2, a3 measured in the burn-in of the same run
//! (`weight_a2`, `weight_a3`); this is the one approximation, and it is measured: at s = 0 the
//! exact identities (integration by parts, true chi)
//!
//!   F(0) = int D_k w D_k chi = <c_x^2> = 1/2,
//!   K3(0) = int Sigma_z P(c_z xi3) = (d+2)(1/2 + a2),   K1(0) = -(d+2)(1/2 + 3 a2/4)
//!
//! hold only for the true w; their residuals ([`EqualTime`]) are the weight's error.
//!
//! **Coefficients.** kappa~ = (1/2) int_0^inf e^(zeta0 s/2) K3 ds, mu~ = int_0^inf (K1 +
//! e^(zeta0 s/2) K3) ds, eta~ = int_0^inf e^(-zeta0 s/2) F ds; reduced by kappa~0, eta~0
//! ([`crate::references`]). The running integrals (composite Simpson) cover the window
//! 0 <= s <= s_w; the tail beyond it is I(s_w)/r with the decay rate r of the spectral operator
//! (the plateau margin of the slowest kinetic mode, [`TailRates`]), I(s_w) extrapolated from the
//! last fifth of the window with that rate. [`coefficients`] adds the tail, its statistical error
//! (per replica) and a systematic bound: the same single-exponential tail applied to the spectral
//! curve itself, compared with the spectral plateau.
//!
//! Random streams: replica r uses stream r of [`super::streams`]; replicas run in parallel and are
//! combined in order, so results do not depend on the thread count.

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

use super::hcs::Cell;
use super::stats::mean_err;
use super::{check_particles, check_positive, streams};
use crate::error::{Result, SonineError};
use crate::estimate::Estimate;
use crate::model::{check_alpha, check_dim};
use crate::references::{eta_tilde_0, kappa_tilde_0};
use rayon::prelude::*;
use serde::Serialize;

mod comparison;
pub use comparison::{coefficients, compare, Comparison, Measured, Spectral, TailRates};

/// Parameters of a Green-Kubo run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GreenKuboConfig {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution in (0, 1].
    pub alpha: f64,
    /// Particles per replica (>= 2).
    pub particles: usize,
    /// Independent replicas (>= 2; the error bars come from their spread).
    pub replicas: usize,
    /// Measured collisions per particle in each replica (after the burn-in).
    pub collisions: f64,
    /// Burn-in collisions per particle from the initial Maxwellian (the weight's a2, a3 are
    /// measured in its second half).
    pub burn_in: f64,
    /// Correlation window in collisions per particle (largest lag).
    pub window: f64,
    /// Collisions per particle between samples (time origins and curve points).
    pub sample_every: f64,
    /// Random seed.
    pub seed: u64,
}

impl Default for GreenKuboConfig {
    /// [`GreenKuboConfig::for_dim`] at d = 3.
    fn default() -> Self {
        GreenKuboConfig::for_dim(3)
    }
}

/// Default replicas and measured collisions per particle in dimension d (index d - 2): chosen so
/// that at alpha >= 0.5 eta* has a bar of at most 1 % and kappa*, mu* of at most 3 % (measured:
/// docs/dsmc.md, "Accuracy and cost"). mu* is the hardest: its bar is set by the absolute
/// noise of the heat-flux integrals, which is larger at d = 2.
pub const DEFAULT_REPLICAS: [usize; 2] = [256, 128];
/// See [`DEFAULT_REPLICAS`].
pub const DEFAULT_COLLISIONS: [f64; 2] = [8000.0, 6000.0];

impl GreenKuboConfig {
    /// The defaults in dimension d (2 or 3; any other d gets those of d = 3 and is refused by
    /// [`GreenKuboConfig::validate`]): 1000 particles, [`DEFAULT_REPLICAS`] replicas,
    /// [`DEFAULT_COLLISIONS`] collisions per particle, burn-in 40, window 12, samples every 0.5
    /// collisions per particle, alpha = 0.8, seed 1.
    pub fn for_dim(d: usize) -> Self {
        let k = usize::from(d != 2);
        GreenKuboConfig {
            d,
            alpha: 0.8,
            particles: 1000,
            replicas: DEFAULT_REPLICAS[k],
            collisions: DEFAULT_COLLISIONS[k],
            burn_in: 40.0,
            window: 12.0,
            sample_every: 0.5,
            seed: 1,
        }
    }

    /// Check every parameter; typed errors for bad input.
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        check_particles(self.particles)?;
        if self.replicas < 2 {
            return Err(SonineError::InvalidParameter(format!(
                "at least 2 replicas are needed for an error bar, got {}",
                self.replicas
            )));
        }
        check_positive("collisions", self.collisions)?;
        check_positive("burn-in", self.burn_in)?;
        check_positive("correlation window", self.window)?;
        check_positive("sample interval", self.sample_every)?;
        let lags = self.lags();
        if lags < 4 {
            return Err(SonineError::InvalidParameter(format!(
                "the correlation window {} is shorter than 4 sample intervals of {}",
                self.window, self.sample_every
            )));
        }
        if lags > 100_000 {
            return Err(SonineError::InvalidParameter(format!(
                "window/sample interval = {lags} lags is too many"
            )));
        }
        if self.collisions < 2.0 * self.window {
            return Err(SonineError::InvalidParameter(format!(
                "the measured run ({} collisions per particle) must be at least twice the correlation window ({})",
                self.collisions, self.window
            )));
        }
        let samples = (self.collisions + self.burn_in) / self.sample_every;
        if samples > 1e8 {
            return Err(SonineError::InvalidParameter(format!(
                "(collisions + burn-in)/sample interval = {samples:e} samples is too many"
            )));
        }
        Ok(())
    }

    /// Number of lags L (the window in sample intervals, made even for Simpson's rule).
    pub fn lags(&self) -> usize {
        let l = (self.window / self.sample_every).round() as usize;
        l + l % 2
    }
}

/// The weight w(c) = -chi_S'(c)/(c chi_S(c)) = 2 - 2 P'(x)/P(x), x = c^2, of
/// chi_S = M P(c^2), P = 1 + a2 S2 + a3 S3 (S_k the Sonine polynomials L_k^(d/2-1)), as
/// polynomial coefficients in x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Weight {
    /// P(x) = `p[0] + p[1] x + p[2] x^2 + p[3] x^3`.
    pub p: [f64; 4],
    /// P'(x) = `q[0] + q[1] x + q[2] x^2`.
    pub q: [f64; 3],
    /// S2(x) coefficients.
    pub s2: [f64; 4],
    /// S3(x) coefficients.
    pub s3: [f64; 4],
}

impl Weight {
    /// The weight of M (1 + a2 S2 + a3 S3) in dimension d.
    pub fn new(d: usize, a2: f64, a3: f64) -> Self {
        let a = d as f64 / 2.0 - 1.0;
        // S2 = x^2/2 - (a+2) x + (a+1)(a+2)/2
        let s2 = [(a + 1.0) * (a + 2.0) / 2.0, -(a + 2.0), 0.5, 0.0];
        // S3 = -x^3/6 + (a+3) x^2/2 - (a+2)(a+3) x/2 + (a+1)(a+2)(a+3)/6
        let s3 = [
            (a + 1.0) * (a + 2.0) * (a + 3.0) / 6.0,
            -(a + 2.0) * (a + 3.0) / 2.0,
            (a + 3.0) / 2.0,
            -1.0 / 6.0,
        ];
        let mut p = [1.0, 0.0, 0.0, 0.0];
        for k in 0..4 {
            p[k] += a2 * s2[k] + a3 * s3[k];
        }
        let q = [p[1], 2.0 * p[2], 3.0 * p[3]];
        Weight { p, q, s2, s3 }
    }

    /// `[w, dw/da2, dw/da3]` at x = c^2: with P = 1 + a2 S2 + a3 S3,
    /// dw/da_k = -2 (S_k' P - P' S_k)/P^2. The derivatives carry the weight from the a2, a3 it
    /// was built with to the run's final a2, a3 (first order; [`run`]).
    #[inline(always)]
    pub fn with_derivatives(&self, x: f64) -> [f64; 3] {
        let poly = |c: &[f64; 4]| c[0] + x * (c[1] + x * (c[2] + x * c[3]));
        let dpoly = |c: &[f64; 4]| c[1] + x * (2.0 * c[2] + x * 3.0 * c[3]);
        let ip = 1.0 / self.chihat(x);
        let dpp = (self.q[0] + x * (self.q[1] + x * self.q[2])) * ip;
        [
            2.0 - 2.0 * dpp,
            -2.0 * (dpoly(&self.s2) - dpp * poly(&self.s2)) * ip,
            -2.0 * (dpoly(&self.s3) - dpp * poly(&self.s3)) * ip,
        ]
    }

    /// Whether P(x) > 0 for every x = c^2 >= 0: P(0) > 0, a leading coefficient that keeps P
    /// positive at large x, and P > 0 at the real critical points x >= 0 (roots of P').
    pub fn positive(&self) -> bool {
        let [q0, q1, q2] = self.q;
        let lead_ok = self.p[3] > 0.0
            || (self.p[3] == 0.0 && (self.p[2] > 0.0 || (self.p[2] == 0.0 && self.p[1] >= 0.0)));
        if !(self.chihat(0.0) > 0.0 && lead_ok) {
            return false;
        }
        let roots: Vec<f64> = if q2 != 0.0 {
            let disc = q1 * q1 - 4.0 * q2 * q0;
            if disc < 0.0 {
                vec![]
            } else {
                let r = disc.sqrt();
                vec![(-q1 - r) / (2.0 * q2), (-q1 + r) / (2.0 * q2)]
            }
        } else if q1 != 0.0 {
            vec![-q0 / q1]
        } else {
            vec![]
        };
        roots.iter().all(|&x| x < 0.0 || self.chihat(x) > 0.0)
    }

    /// P(x) = chi_S/M at x = c^2.
    #[inline(always)]
    pub fn chihat(&self, x: f64) -> f64 {
        self.p[0] + x * (self.p[1] + x * (self.p[2] + x * self.p[3]))
    }

    /// w at x = c^2.
    #[inline(always)]
    pub fn at(&self, x: f64) -> f64 {
        let pp = self.q[0] + x * (self.q[1] + x * self.q[2]);
        2.0 - 2.0 * pp / self.chihat(x)
    }
}

/// The s = 0 checks of one curve: the N-particle equal-time correlation C(0), the one-particle
/// moment with the momentum-constraint term, `<a b> - <a c_z><c_z b>/<c_z^2>` (equal to C(0)
/// under molecular chaos), their difference, the exact identity of the true source, and the
/// split of C(0) = (1/n) sum_ij <a_i b_j> into its self part (i = j) and its distinct part
/// (i != j: the pair velocity correlations of the n-particle state, the momentum constraint's
/// `-<a c_z><c_z b>/<c_z^2>` among them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EqualTime {
    /// `C(0) = <A B>/n`.
    pub correlation: Estimate,
    /// One-particle moment `<a b> - <a c_z><c_z b>/<c_z^2>`.
    pub one_particle: Estimate,
    /// correlation - one_particle, replica by replica.
    pub difference: Estimate,
    /// Self part `(1/n) sum_i <a(c_i) b(c_i)> = <a b>`.
    pub self_part: Estimate,
    /// Distinct part `(1/n) sum_(i != j) <a(c_i) b(c_j)>` = correlation - self_part, replica by
    /// replica.
    pub distinct: Estimate,
    /// The exact value int a (source) dc of the true Green-Kubo source (1/2,
    /// (d+2)(1/2 + a2), -(d+2)(1/2 + 3 a2/4)); its error is that of the measured a2.
    pub identity: Estimate,
}

/// Per-replica data kept for the coefficients.
#[derive(Clone, Debug, PartialEq)]
struct ReplicaCurves {
    /// F(s_k), K3(s_k), K1(s_k), k = 0..=L.
    f: Vec<f64>,
    k3: Vec<f64>,
    k1: Vec<f64>,
}

/// A Green-Kubo run: correlation functions with replica error bars, their reduced integrands
/// and running integrals over the window (no tail), and the state they were measured in.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GreenKuboRun {
    /// The parameters.
    pub config: GreenKuboConfig,
    /// Kurtosis a2 of the measured phase, Boltzmann limit ([`boltzmann_limit`]).
    pub a2: Estimate,
    /// Sixth-moment coefficient a3 of the measured phase, Boltzmann limit.
    pub a3: Estimate,
    /// a2 as measured in the n-particle replicas (energy and momentum fixed).
    pub a2_raw: Estimate,
    /// a3 as measured in the n-particle replicas.
    pub a3_raw: Estimate,
    /// Cooling rate zeta0 (units v0/l).
    pub zeta0: Estimate,
    /// Collision frequency per particle nu (units v0/l).
    pub nu: Estimate,
    /// a2 of the base weight (burn-in's second half, Boltzmann limit, at least 0).
    pub weight_a2: f64,
    /// a3 of the base weight (burn-in's second half, Boltzmann limit, at most 0).
    pub weight_a3: f64,
    /// Lags in collisions per particle.
    pub lag_collisions: Vec<f64>,
    /// Lags s = C/nu (units l/v0).
    pub s: Vec<f64>,
    /// `F(s) = <A_D(s) B_D(0)>/n` (shear, averaged over the traceless components).
    pub shear: Vec<Estimate>,
    /// `K3(s) = <Sigma(s) B_3(0)>/n` (heat flux, kappa source).
    pub heat: Vec<Estimate>,
    /// `K1(s) = <Sigma(s) B_1(0)>/n` (heat flux, mu source).
    pub heat_mu: Vec<Estimate>,
    /// Reduced running integral eta~(s)/eta~0 = int_0^s e^(-zeta0 s'/2) F ds'/eta~0.
    pub eta_curve: Vec<Estimate>,
    /// kappa~(s)/kappa~0 = (1/2) int_0^s e^(zeta0 s'/2) K3 ds'/kappa~0.
    pub kappa_curve: Vec<Estimate>,
    /// mu~(s)/kappa~0 = int_0^s (K1 + e^(zeta0 s'/2) K3) ds'/kappa~0.
    pub mu_curve: Vec<Estimate>,
    /// s = 0 checks of F, K3, K1.
    pub equal_time: [EqualTime; 3],
    /// Accepted collisions (all replicas, burn-in included).
    pub accepted: u64,
    /// Candidate pairs drawn.
    pub candidates: u64,
    /// Per replica: the curves at the run's a2, a3 and their derivatives in a2, a3.
    #[serde(skip)]
    replicas: Vec<[ReplicaCurves; 3]>,
}

/// Sums one replica accumulates.
#[derive(Default)]
struct Acc {
    /// correlation sums per lag: F, K3, K1 and the origin counts
    f: [Vec<f64>; 3],
    k3: [Vec<f64>; 3],
    k1: [Vec<f64>; 3],
    count: Vec<f64>,
    /// per-sample means of a2, a3, nu, zeta0
    a2: f64,
    a3: f64,
    nu: f64,
    zeta0: f64,
    samples: f64,
    /// one-particle equal-time moments of F, K3, K1 with the constraint term, and the self
    /// parts (no constraint term), averaged over the samples that took them
    one: [[f64; 3]; 3],
    own: [[f64; 3]; 3],
    one_samples: f64,
    candidates: u64,
    weight_bad: bool,
}

/// Number of orthonormal traceless symmetric components (l = 2): 5 (d = 3), 2 (d = 2).
const fn shear_components(d: usize) -> usize {
    if d == 3 {
        5
    } else {
        2
    }
}

/// Fluxes of one sample for the three weights `[w, dw/da2, dw/da3]` (index v): l = 2:
/// A_k, B_k = sum w_v D_k; l = 1: Sigma, b3, b1 per component.
#[derive(Debug)]
struct Sample {
    a2: [f64; 5],
    b2: [[f64; 5]; 3],
    a1: [f64; 3],
    b3: [[f64; 3]; 3],
    b1: [[f64; 3]; 3],
    bad: bool,
}

impl Sample {
    /// All sums zero, with the weight flag `bad`.
    fn zero(bad: bool) -> Self {
        Sample {
            a2: [0.0; 5],
            b2: [[0.0; 5]; 3],
            a1: [0.0; 3],
            b3: [[0.0; 3]; 3],
            b1: [[0.0; 3]; 3],
            bad,
        }
    }
}

/// Scratch arrays of [`observe`], one per replica: x = c^2, the three weights and one monomial
/// per particle.
#[derive(Default)]
struct Scratch {
    x: Vec<f64>,
    w: [Vec<f64>; 3],
    m: Vec<f64>,
}

/// The equal-time one-particle moments ([`one_particle`]) are taken every this many samples: they
/// average over all particles and vary slowly, so sparser samples cost no precision that
/// matters (their bars stay well below those of C(0)) and save a fifth of the per-sample work.
const ONE_PARTICLE_EVERY: usize = 4;

/// Lanes of the vectorised sums (independent partial sums, added in order at the end).
const LANES: usize = 4;

/// `[sum m, sum w0 m, sum w1 m, sum w2 m]` over the particles: partial sums in [`LANES`] lanes
/// (particle i in lane i mod LANES, the remainder in lane 0), the lanes added in order, so the
/// bytes do not depend on the machine or the thread count.
#[inline(always)]
fn dot4(m: &[f64], w: &[Vec<f64>; 3]) -> [f64; 4] {
    let n = m.len();
    let (w0, w1, w2) = (&w[0][..n], &w[1][..n], &w[2][..n]);
    let mut acc = [[0.0; LANES]; 4];
    let chunks = m
        .chunks_exact(LANES)
        .zip(w0.chunks_exact(LANES))
        .zip(w1.chunks_exact(LANES))
        .zip(w2.chunks_exact(LANES));
    for (((m, a), b), c) in chunks {
        for l in 0..LANES {
            acc[0][l] += m[l];
            acc[1][l] += a[l] * m[l];
            acc[2][l] += b[l] * m[l];
            acc[3][l] += c[l] * m[l];
        }
    }
    for i in n - n % LANES..n {
        acc[0][0] += m[i];
        acc[1][0] += w0[i] * m[i];
        acc[2][0] += w1[i] * m[i];
        acc[3][0] += w2[i] * m[i];
    }
    std::array::from_fn(|q| acc[q].iter().sum())
}

/// m_i = f(a_i, b_i) for every particle, then [`dot4`].
#[inline(always)]
fn sums2(sc: &mut Scratch, a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) -> [f64; 4] {
    for ((m, &a), &b) in sc.m.iter_mut().zip(a).zip(b) {
        *m = f(a, b);
    }
    dot4(&sc.m, &sc.w)
}

/// m_i = f(a_i, b_i, c_i) for every particle, then [`dot4`].
#[inline(always)]
fn sums3(
    sc: &mut Scratch,
    a: &[f64],
    b: &[f64],
    c: &[f64],
    f: impl Fn(f64, f64, f64) -> f64,
) -> [f64; 4] {
    for (((m, &a), &b), &c) in sc.m.iter_mut().zip(a).zip(b).zip(c) {
        *m = f(a, b, c);
    }
    dot4(&sc.m, &sc.w)
}

/// Pass one of [`observe`]: x = c^2 and the weights `[w, dw/da2, dw/da3]` of every particle into
/// the scratch arrays; returns the smallest chi_S/M = P(x) met (the weight needs P > 0).
#[inline(always)]
fn weights<const D: usize>(c: &[&[f64]; D], w: &Weight, sc: &mut Scratch) -> f64 {
    let n = c[0].len();
    sc.x.clear();
    sc.x.resize(n, 0.0);
    sc.m.resize(n, 0.0);
    for ck in c {
        for (x, &v) in sc.x.iter_mut().zip(*ck) {
            *x += v * v;
        }
    }
    let [w0, w1, w2] = &mut sc.w;
    for q in [&mut *w0, &mut *w1, &mut *w2] {
        q.resize(n, 0.0);
    }
    for (((x, a), b), e) in sc.x.iter().zip(w0.iter_mut()).zip(w1.iter_mut()).zip(w2) {
        let ws = w.with_derivatives(*x);
        (*a, *b, *e) = (ws[0], ws[1], ws[2]);
    }
    sc.x.iter()
        .map(|&x| w.chihat(x))
        .fold(f64::INFINITY, f64::min)
}

/// The fluxes of one sample ([`Sample`]) from sums over particles of a few monomials, each
/// summed unweighted and with the three weights ([`dot4`]):
///
/// - D_k: A_D = sum D_k, B_D = sum w D_k;
/// - c_k, c_k x (x = c^2): Sigma_k = sum c_k x - h sum c_k (h = (d+2)/2),
///   b3_k = sum w c_k x - sum w c_k, b1_k = sum w c_k/2 - sum w c_k x.
///
/// Equal to the particle-by-particle sums of `tests::observe_direct` to rounding (tested).
#[inline(always)]
fn observe_impl<const D: usize>(v: &[Vec<f64>; D], w: &Weight, sc: &mut Scratch) -> Sample {
    let n = v[0].len();
    let h = (D as f64 + 2.0) / 2.0;
    let r3 = 1.0 / (2.0 * 3f64.sqrt());
    let nc = shear_components(D);
    let c: [&[f64]; D] = std::array::from_fn(|k| &v[k][..n]);
    let pmin = weights(&c, w, sc);
    let mut s = Sample::zero(pmin <= 0.0);
    let mut dsum = [[0.0; 4]; 5];
    if D == 3 {
        let (cx, cy, cz) = (c[0], c[1], c[D - 1]);
        dsum[0] = sums2(sc, cx, cy, |a, b| a * b);
        dsum[1] = sums2(sc, cx, cz, |a, b| a * b);
        dsum[2] = sums2(sc, cy, cz, |a, b| a * b);
        dsum[3] = sums2(sc, cx, cy, |a, b| 0.5 * (a * a - b * b));
        dsum[4] = sums3(sc, cx, cy, cz, |a, b, e| r3 * (a * a + b * b - 2.0 * e * e));
    } else {
        dsum[0] = sums2(sc, c[0], c[1], |a, b| a * b);
        dsum[1] = sums2(sc, c[0], c[1], |a, b| 0.5 * (a * a - b * b));
    }
    for k in 0..nc {
        s.a2[k] = dsum[k][0];
        for q in 0..3 {
            s.b2[q][k] = dsum[k][q + 1];
        }
    }
    let x = std::mem::take(&mut sc.x);
    for k in 0..D {
        let m1 = dot4(c[k], &sc.w);
        let mx = sums2(sc, c[k], &x, |a, b| a * b);
        s.a1[k] = mx[0] - h * m1[0];
        for q in 0..3 {
            s.b3[q][k] = mx[q + 1] - m1[q + 1];
            s.b1[q][k] = 0.5 * m1[q + 1] - mx[q + 1];
        }
    }
    sc.x = x;
    s
}

/// The equal-time one-particle moments of F, K3, K1 (`[weight][curve]`) of the state whose
/// weights [`observe`] has just put in `sc`: the self part (1/n) sum_i a(c_i) b(c_i), and the
/// same minus the momentum-constraint term <a c_k><c_k b>/<c_k^2> (the molecular-chaos value of
/// C(0)). Monomials c_k^2, c_k^2 x and x, x^2, x^3, using sum_k D_k^2 = x^2 (d - 1)/(2d) (the
/// traceless part of c c) and sum_k Sigma_k b3_k = w x (x - h)(x - 1),
/// sum_k Sigma_k b1_k = w x (x - h)(1/2 - x).
#[inline(always)]
fn one_particle_impl<const D: usize>(v: &[Vec<f64>; D], sc: &mut Scratch) -> [[[f64; 3]; 3]; 2] {
    let n = v[0].len();
    let df = D as f64;
    let h = (df + 2.0) / 2.0;
    let nc = shear_components(D) as f64;
    let x = std::mem::take(&mut sc.x);
    let (mut scc, mut b3c, mut b1c, mut cc) = ([0.0; 3], [[0.0; 3]; 3], [[0.0; 3]; 3], [0.0; 3]);
    for k in 0..D {
        let m2 = sums2(sc, &v[k][..n], &x, |a, _| a * a);
        let m2x = sums2(sc, &v[k][..n], &x, |a, b| a * a * b);
        cc[k] = m2[0];
        scc[k] = m2x[0] - h * m2[0];
        for q in 0..3 {
            b3c[q][k] = m2x[q + 1] - m2[q + 1];
            b1c[q][k] = 0.5 * m2[q + 1] - m2x[q + 1];
        }
    }
    let p1 = dot4(&x, &sc.w);
    let p2 = sums2(sc, &x, &x, |a, _| a * a);
    let p3 = sums2(sc, &x, &x, |a, _| a * a * a);
    sc.x = x;
    let nf = n as f64;
    let ddf = (df - 1.0) / (2.0 * df);
    let mut own = [[0.0; 3]; 3];
    let mut one = [[0.0; 3]; 3];
    for q in 0..3 {
        let (x1, x2, x3) = (p1[q + 1], p2[q + 1], p3[q + 1]);
        // x (x - h)(x - 1) = x^3 - (h + 1) x^2 + h x; x (x - h)(1/2 - x) = -x^3 + (h + 1/2) x^2 - h x/2
        own[q][0] = ddf * x2 / (nf * nc);
        own[q][1] = (x3 - (h + 1.0) * x2 + h * x1) / (nf * df);
        own[q][2] = (-x3 + (h + 0.5) * x2 - 0.5 * h * x1) / (nf * df);
        one[q] = own[q];
        for k in 0..D {
            one[q][1] -= scc[k] * b3c[q][k] / (cc[k] * nf * df);
            one[q][2] -= scc[k] * b1c[q][k] / (cc[k] * nf * df);
        }
    }
    [own, one]
}

/// [`observe_impl`], compiled for AVX2 where the processor has it. No fused multiply-add and a
/// fixed order of every operation: the same bytes as the baseline code (IEEE arithmetic).
fn observe<const D: usize>(v: &[Vec<f64>; D], w: &Weight, sc: &mut Scratch) -> Sample {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked just above).
        return unsafe { observe_avx2(v, w, sc) };
    }
    observe_impl(v, w, sc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn observe_avx2<const D: usize>(v: &[Vec<f64>; D], w: &Weight, sc: &mut Scratch) -> Sample {
    observe_impl(v, w, sc)
}

/// [`one_particle_impl`], compiled for AVX2 where the processor has it (as [`observe`]).
fn one_particle<const D: usize>(v: &[Vec<f64>; D], sc: &mut Scratch) -> [[[f64; 3]; 3]; 2] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked just above).
        return unsafe { one_particle_avx2(v, sc) };
    }
    one_particle_impl(v, sc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn one_particle_avx2<const D: usize>(
    v: &[Vec<f64>; D],
    sc: &mut Scratch,
) -> [[[f64; 3]; 3]; 2] {
    one_particle_impl(v, sc)
}

fn run_replica<const D: usize>(
    cell: &mut Cell<D>,
    cfg: &GreenKuboConfig,
    w: &Weight,
    lags: usize,
    per: u64,
    meas: usize,
) -> Acc {
    let n = cell.v[0].len();
    let nc = shear_components(D);
    let ring = lags + 1;
    let mut past_b2 = vec![[[0.0; 5]; 3]; ring];
    let mut past_b3 = vec![[[0.0; 3]; 3]; ring];
    let mut past_b1 = vec![[[0.0; 3]; 3]; ring];
    let zero = || std::array::from_fn(|_| vec![0.0; ring]);
    let mut acc = Acc {
        f: zero(),
        k3: zero(),
        k1: zero(),
        count: vec![0.0; ring],
        ..Default::default()
    };
    let mut scratch = Scratch::default();
    for t in 0..meas {
        let iv = cell.interval_sequential(per, cfg.alpha, 1.0);
        let (a2, a3) = cell.rescale(None, 1.0);
        let (nu, zeta0) = iv.rates(n, D);
        acc.candidates += iv.candidates;
        acc.a2 += a2;
        acc.a3 += a3;
        acc.nu += nu;
        acc.zeta0 += zeta0;
        acc.samples += 1.0;
        let s = observe(&cell.v, w, &mut scratch);
        acc.weight_bad |= s.bad;
        if t % ONE_PARTICLE_EVERY == 0 {
            let [own, one] = one_particle(&cell.v, &mut scratch);
            for vv in 0..3 {
                for k in 0..3 {
                    acc.own[vv][k] += own[vv][k];
                    acc.one[vv][k] += one[vv][k];
                }
            }
            acc.one_samples += 1.0;
        }
        let slot = t % ring;
        past_b2[slot] = s.b2;
        past_b3[slot] = s.b3;
        past_b1[slot] = s.b1;
        for k in 0..=lags.min(t) {
            let o = (t - k) % ring;
            for vv in 0..3 {
                let (mut f, mut k3, mut k1) = (0.0, 0.0, 0.0);
                for j in 0..nc {
                    f += s.a2[j] * past_b2[o][vv][j];
                }
                for j in 0..D {
                    k3 += s.a1[j] * past_b3[o][vv][j];
                    k1 += s.a1[j] * past_b1[o][vv][j];
                }
                acc.f[vv][k] += f / nc as f64;
                acc.k3[vv][k] += k3 / D as f64;
                acc.k1[vv][k] += k1 / D as f64;
            }
            acc.count[k] += 1.0;
        }
    }
    let nf = n as f64;
    for vv in 0..3 {
        for k in 0..ring {
            let c = acc.count[k] * nf;
            acc.f[vv][k] /= c;
            acc.k3[vv][k] /= c;
            acc.k1[vv][k] /= c;
        }
        for k in 0..3 {
            acc.one[vv][k] /= acc.one_samples;
            acc.own[vv][k] /= acc.one_samples;
        }
    }
    acc.a2 /= acc.samples;
    acc.a3 /= acc.samples;
    acc.nu /= acc.samples;
    acc.zeta0 /= acc.samples;
    acc
}

/// The Boltzmann-limit a2, a3 from those measured in a replica of n particles whose total
/// momentum (zero) and energy are fixed. There the velocities lie on a sphere of K = (n - 1) d
/// dimensions, which scales the normalised moments of one particle by
/// <c^4>: K/(K + 2) and <c^6>: K^2/((K + 2)(K + 4)) (exact for the uniform sphere, the elastic
/// state; taken as the leading finite-n effect for alpha < 1). With r4 = 1 + a2 and
/// r6 = 1 + 3 a2 - a3 the normalised moments, r4 = r4_n (K + 2)/K, r6 = r6_n (K + 2)(K + 4)/K^2.
pub fn boltzmann_limit(d: usize, n: usize, a2_n: f64, a3_n: f64) -> (f64, f64) {
    let k = ((n.max(2) - 1) * d) as f64;
    let r4 = (1.0 + a2_n) * (k + 2.0) / k;
    let r6 = (1.0 + 3.0 * a2_n - a3_n) * (k + 2.0) * (k + 4.0) / (k * k);
    let a2 = r4 - 1.0;
    (a2, 1.0 + 3.0 * a2 - r6)
}

/// Cumulative integral of f on a uniform grid of spacing h: composite Simpson at even k, Simpson
/// to k - 1 plus the three-point rule h (-f_{k-2} + 8 f_{k-1} + 5 f_k)/12 at odd k >= 3, the
/// trapezoid at k = 1 (refined by the three-point rule h (5 f0 + 8 f1 - f2)/12 when f2 exists).
pub fn running_integral(f: &[f64], h: f64) -> Vec<f64> {
    let n = f.len();
    let mut out = vec![0.0; n];
    let mut even = 0.0;
    for k in 1..n {
        if k % 2 == 0 {
            even += h * (f[k - 2] + 4.0 * f[k - 1] + f[k]) / 3.0;
            out[k] = even;
        } else if k >= 3 {
            out[k] = even + h * (-f[k - 2] + 8.0 * f[k - 1] + 5.0 * f[k]) / 12.0;
        } else if n > 2 {
            out[k] = h * (5.0 * f[0] + 8.0 * f[1] - f[2]) / 12.0;
        } else {
            out[k] = 0.5 * h * (f[0] + f[1]);
        }
    }
    out
}

/// Reduced integrands of one replica on the lag grid: (eta, kappa, mu).
fn integrands(
    r: &ReplicaCurves,
    s: &[f64],
    zeta0: f64,
    k0: f64,
    e0: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let eta =
        r.f.iter()
            .zip(s)
            .map(|(f, &t)| (-0.5 * zeta0 * t).exp() * f / e0)
            .collect();
    let kappa =
        r.k3.iter()
            .zip(s)
            .map(|(k, &t)| 0.5 * (0.5 * zeta0 * t).exp() * k / k0)
            .collect();
    let mu =
        r.k1.iter()
            .zip(&r.k3)
            .zip(s)
            .map(|((k1, k3), &t)| (k1 + (0.5 * zeta0 * t).exp() * k3) / k0)
            .collect();
    (eta, kappa, mu)
}

fn column(rows: &[Vec<f64>], k: usize) -> Vec<f64> {
    rows.iter().map(|r| r[k]).collect()
}

fn per_point(rows: &[Vec<f64>]) -> Vec<Estimate> {
    (0..rows[0].len())
        .map(|k| mean_err(&column(rows, k)))
        .collect()
}

/// Run the Green-Kubo simulation. `progress` is called with the number of replicas finished
/// (from any thread); the numbers do not depend on the thread count.
pub fn run(cfg: &GreenKuboConfig, progress: &(dyn Fn(usize) + Sync)) -> Result<GreenKuboRun> {
    cfg.validate()?;
    if cfg.d == 3 {
        run_d::<3>(cfg, progress)
    } else {
        run_d::<2>(cfg, progress)
    }
}

fn run_d<const D: usize>(
    cfg: &GreenKuboConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<GreenKuboRun> {
    let n = cfg.particles;
    let per = ((cfg.sample_every * n as f64 / 2.0).round() as u64).max(1);
    let dc = 2.0 * per as f64 / n as f64; // collisions per particle per sample
    let burn = ((cfg.burn_in / dc).round() as usize).max(2);
    let meas = (cfg.collisions / dc).round() as usize;
    let lags = cfg.lags();
    // burn-in: every replica from its Maxwellian; a2, a3 of the second half set the weight
    let mut cells: Vec<(Cell<D>, f64, f64, u64)> = streams(cfg.seed, cfg.replicas)
        .into_par_iter()
        .map(|rng| {
            let mut cell = Cell::<D>::new(n, rng, false);
            let (mut a2, mut a3, mut k) = (0.0, 0.0, 0.0);
            for t in 0..burn {
                cell.interval_sequential(per, cfg.alpha, 1.0);
                let (x2, x3) = cell.rescale(None, 1.0);
                if 2 * t >= burn {
                    a2 += x2;
                    a3 += x3;
                    k += 1.0;
                }
            }
            (cell, a2 / k, a3 / k, per * burn as u64)
        })
        .collect();
    let rf = cfg.replicas as f64;
    let (pa2, pa3) = boltzmann_limit(
        D,
        n,
        cells.iter().map(|c| c.1).sum::<f64>() / rf,
        cells.iter().map(|c| c.2).sum::<f64>() / rf,
    );
    // the base weight is taken at the burn-in's a2, a3 when 1 + a2 S2 + a3 S3 > 0 at every c,
    // else at the nearest (a2 >= 0, a3 <= 0) state, where it is; the derivative curves carry it
    // to the measured a2, a3
    let (wa2, wa3) = if Weight::new(D, pa2, pa3).positive() {
        (pa2, pa3)
    } else {
        (pa2.max(0.0), pa3.min(0.0))
    };
    let weight = Weight::new(D, wa2, wa3);
    let burn_accepted: u64 = cells.iter().map(|c| c.3).sum();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let accs: Vec<Acc> = cells
        .par_iter_mut()
        .map(|(cell, _, _, _)| {
            let a = run_replica(cell, cfg, &weight, lags, per, meas);
            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(k);
            a
        })
        .collect();
    if accs.iter().any(|a| a.weight_bad) {
        return Err(SonineError::NoCertifiedValue(format!(
            "the Sonine weight 1 + a2 S2 + a3 S3 (a2 = {wa2:.5}, a3 = {wa3:.5}) is not positive at every sampled speed: the Green-Kubo sources cannot be formed"
        )));
    }
    let est = |f: &dyn Fn(&Acc) -> f64| mean_err(&accs.iter().map(f).collect::<Vec<_>>());
    let (a2_raw, a3_raw, nu, zeta0) = (
        est(&|a| a.a2),
        est(&|a| a.a3),
        est(&|a| a.nu),
        est(&|a| a.zeta0),
    );
    let lim: Vec<(f64, f64)> = accs
        .iter()
        .map(|a| boltzmann_limit(D, n, a.a2, a.a3))
        .collect();
    let a2 = mean_err(&lim.iter().map(|x| x.0).collect::<Vec<_>>());
    let a3 = mean_err(&lim.iter().map(|x| x.1).collect::<Vec<_>>());
    // carry the weight from the burn-in's (wa2, wa3) to the run's (a2, a3), first order
    let (d2, d3) = (a2.value - wa2, a3.value - wa3);
    let mix = |v: &[Vec<f64>; 3]| -> Vec<f64> {
        (0..v[0].len())
            .map(|k| v[0][k] + d2 * v[1][k] + d3 * v[2][k])
            .collect()
    };
    let reps: Vec<[ReplicaCurves; 3]> = accs
        .iter()
        .map(|a| {
            [
                ReplicaCurves {
                    f: mix(&a.f),
                    k3: mix(&a.k3),
                    k1: mix(&a.k1),
                },
                ReplicaCurves {
                    f: a.f[1].clone(),
                    k3: a.k3[1].clone(),
                    k1: a.k1[1].clone(),
                },
                ReplicaCurves {
                    f: a.f[2].clone(),
                    k3: a.k3[2].clone(),
                    k1: a.k1[2].clone(),
                },
            ]
        })
        .collect();
    let mixed = |m: &dyn Fn(&Acc) -> &[[f64; 3]; 3]| -> Vec<[f64; 3]> {
        accs.iter()
            .map(|a| {
                let o = m(a);
                std::array::from_fn(|q| o[0][q] + d2 * o[1][q] + d3 * o[2][q])
            })
            .collect()
    };
    let one = mixed(&|a| &a.one);
    let own = mixed(&|a| &a.own);
    let lag_collisions: Vec<f64> = (0..=lags).map(|k| k as f64 * dc).collect();
    let s: Vec<f64> = lag_collisions.iter().map(|c| c / nu.value).collect();
    let k0 = kappa_tilde_0(D)?;
    let e0 = eta_tilde_0(D)?;
    let h = dc / nu.value;
    let (mut ie, mut ik, mut im) = (vec![], vec![], vec![]);
    for r in &reps {
        let (e, k, m) = integrands(&r[0], &s, zeta0.value, k0, e0);
        ie.push(running_integral(&e, h));
        ik.push(running_integral(&k, h));
        im.push(running_integral(&m, h));
    }
    let df = D as f64;
    let equal = |c: &dyn Fn(&ReplicaCurves) -> f64, j: usize, identity: Estimate| {
        let corr: Vec<f64> = reps.iter().map(|r| c(&r[0])).collect();
        let one: Vec<f64> = one.iter().map(|o| o[j]).collect();
        let own: Vec<f64> = own.iter().map(|o| o[j]).collect();
        let minus =
            |b: &[f64]| mean_err(&corr.iter().zip(b).map(|(a, b)| a - b).collect::<Vec<_>>());
        EqualTime {
            correlation: mean_err(&corr),
            one_particle: mean_err(&one),
            difference: minus(&one),
            identity,
            self_part: mean_err(&own),
            distinct: minus(&own),
        }
    };
    let a2e = a2.error.unwrap_or(0.0);
    let equal_time = [
        equal(&|r| r.f[0], 0, Estimate::new(0.5, 0.0)),
        equal(
            &|r| r.k3[0],
            1,
            Estimate::new((df + 2.0) * (0.5 + a2.value), (df + 2.0) * a2e),
        ),
        equal(
            &|r| r.k1[0],
            2,
            Estimate::new(
                -(df + 2.0) * (0.5 + 0.75 * a2.value),
                0.75 * (df + 2.0) * a2e,
            ),
        ),
    ];
    let measured: u64 = per * meas as u64 * cfg.replicas as u64;
    let candidates: u64 = accs.iter().map(|a| a.candidates).sum();
    let curve = |f: &dyn Fn(&ReplicaCurves) -> &Vec<f64>| {
        per_point(&reps.iter().map(|r| f(&r[0]).clone()).collect::<Vec<_>>())
    };
    Ok(GreenKuboRun {
        config: cfg.clone(),
        a2,
        a3,
        a2_raw,
        a3_raw,
        zeta0,
        nu,
        weight_a2: wa2,
        weight_a3: wa3,
        shear: curve(&|r| &r.f),
        heat: curve(&|r| &r.k3),
        heat_mu: curve(&|r| &r.k1),
        eta_curve: per_point(&ie),
        kappa_curve: per_point(&ik),
        mu_curve: per_point(&im),
        lag_collisions,
        s,
        equal_time,
        accepted: measured + burn_accepted,
        candidates,
        replicas: reps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::reference::sonine_values_and_derivatives;

    /// The straightforward particle-by-particle sums of the observables, the reference of
    /// [`observe`].
    pub(super) fn observe_direct<const D: usize>(
        v: &[Vec<f64>; D],
        w: &Weight,
    ) -> (Sample, [[[f64; 3]; 3]; 2]) {
        let n = v[0].len();
        let df = D as f64;
        let h = (df + 2.0) / 2.0;
        let r3 = 1.0 / (2.0 * 3f64.sqrt());
        let nc = shear_components(D);
        let mut one = [[0.0; 3]; 3];
        let mut s = Sample::zero(false);
        // one-particle sums for the constraint term: <Sigma c>, <b3 c>, <b1 c>, <c c> per component
        let (mut sc, mut b3c, mut b1c, mut cc) = ([0.0; 3], [[0.0; 3]; 3], [[0.0; 3]; 3], [0.0; 3]);
        for i in 0..n {
            let mut c = [0.0; 3];
            let mut x = 0.0;
            for k in 0..D {
                c[k] = v[k][i];
                x += c[k] * c[k];
            }
            if w.chihat(x) <= 0.0 {
                s.bad = true;
            }
            let ws = w.with_derivatives(x);
            let dk: [f64; 5] = if D == 3 {
                [
                    c[0] * c[1],
                    c[0] * c[2],
                    c[1] * c[2],
                    0.5 * (c[0] * c[0] - c[1] * c[1]),
                    r3 * (c[0] * c[0] + c[1] * c[1] - 2.0 * c[2] * c[2]),
                ]
            } else {
                [
                    c[0] * c[1],
                    0.5 * (c[0] * c[0] - c[1] * c[1]),
                    0.0,
                    0.0,
                    0.0,
                ]
            };
            let mut dd = 0.0;
            for k in 0..nc {
                s.a2[k] += dk[k];
                dd += dk[k] * dk[k];
            }
            let fs = x - h;
            let mut sig = [0.0; 3];
            for k in 0..D {
                sig[k] = c[k] * fs;
                s.a1[k] += sig[k];
                sc[k] += sig[k] * c[k];
                cc[k] += c[k] * c[k];
            }
            for (vv, &wi) in ws.iter().enumerate() {
                for k in 0..nc {
                    s.b2[vv][k] += wi * dk[k];
                }
                one[vv][0] += wi * dd;
                let (f3, f1) = (wi * (x - 1.0), wi * (0.5 - x));
                for k in 0..D {
                    let (s3, s1) = (c[k] * f3, c[k] * f1);
                    s.b3[vv][k] += s3;
                    s.b1[vv][k] += s1;
                    one[vv][1] += sig[k] * s3;
                    one[vv][2] += sig[k] * s1;
                    b3c[vv][k] += s3 * c[k];
                    b1c[vv][k] += s1 * c[k];
                }
            }
        }
        let nf = n as f64;
        let mut own = [[0.0; 3]; 3];
        for vv in 0..3 {
            one[vv][0] /= nf * nc as f64;
            one[vv][1] /= nf * df;
            one[vv][2] /= nf * df;
            own[vv] = one[vv];
            for k in 0..D {
                one[vv][1] -= sc[k] * b3c[vv][k] / (cc[k] * nf * df);
                one[vv][2] -= sc[k] * b1c[vv][k] / (cc[k] * nf * df);
            }
        }
        (s, [own, one])
    }

    fn fast_sums_equal_direct<const D: usize>(n: usize) {
        let mut cell = Cell::<D>::new(n, streams(11, 1).remove(0), false);
        for _ in 0..20 {
            cell.interval_sequential(n as u64, 0.3, 1.0);
            cell.snapshot(None, 1.0);
        }
        let w = Weight::new(D, 0.08, -0.02);
        let mut sc = Scratch::default();
        let fast = observe(&cell.v, &w, &mut sc);
        let fast_one = one_particle(&cell.v, &mut sc);
        let (direct, direct_one) = observe_direct(&cell.v, &w);
        // the AVX2 build of the sums and the baseline build give the same bytes
        let base = observe_impl(&cell.v, &w, &mut Scratch::default());
        assert_eq!(format!("{base:?}"), format!("{fast:?}"));
        let mut sb = Scratch::default();
        observe_impl(&cell.v, &w, &mut sb);
        assert_eq!(one_particle_impl(&cell.v, &mut sb), fast_one);
        // sums of n terms of size O(10): rounding well below 1e-9 absolute
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() < 1e-9 * (1.0 + b.abs()),
                "d = {D}, {what}: {a} vs {b}"
            );
        };
        assert_eq!(fast.bad, direct.bad);
        for k in 0..5 {
            close(fast.a2[k], direct.a2[k], "A_D");
            for q in 0..3 {
                close(fast.b2[q][k], direct.b2[q][k], "B_D");
            }
        }
        for k in 0..3 {
            close(fast.a1[k], direct.a1[k], "Sigma");
            for q in 0..3 {
                close(fast.b3[q][k], direct.b3[q][k], "b3");
                close(fast.b1[q][k], direct.b1[q][k], "b1");
                close(fast_one[0][q][k], direct_one[0][q][k], "self part");
                close(fast_one[1][q][k], direct_one[1][q][k], "one-particle");
            }
        }
    }

    /// The monomial sums of [`observe`] equal the particle-by-particle sums (n not a multiple of
    /// the lanes, so the remainder loop is covered), in a state far from the Maxwellian.
    #[test]
    fn observe_equals_the_direct_sums() {
        fast_sums_equal_direct::<3>(1003);
        fast_sums_equal_direct::<2>(1001);
    }

    /// `positive` agrees with a fine scan of P over 0 <= x <= 400.
    #[test]
    fn weight_positivity_matches_a_scan() {
        for d in [2usize, 3] {
            for &a2 in &[-0.1, -0.03, 0.0, 0.05, 0.2] {
                for &a3 in &[-0.05, -0.0105, 0.0, 0.01, 0.05] {
                    let w = Weight::new(d, a2, a3);
                    let scan = (0..=400_000).all(|k| w.chihat(k as f64 * 1e-3) > 0.0);
                    assert_eq!(w.positive(), scan, "d = {d}, a2 = {a2}, a3 = {a3}");
                }
            }
        }
    }

    /// The weight polynomial equals the recurrence values of the Sonine polynomials and their
    /// derivatives (an independent construction), and w = 2 for a Maxwellian.
    #[test]
    fn weight_matches_the_sonine_recurrence() {
        for d in [2usize, 3] {
            let (a2, a3) = (0.047, -0.013);
            let w = Weight::new(d, a2, a3);
            for &x in &[0.0, 0.3, 1.7, 4.2, 9.0] {
                let (mut v, mut dv) = ([0.0; 4], [0.0; 4]);
                sonine_values_and_derivatives(d, x, &mut v, &mut dv);
                let p = 1.0 + a2 * v[2] + a3 * v[3];
                let dp = a2 * dv[2] + a3 * dv[3];
                assert!((w.chihat(x) - p).abs() < 1e-12 * p.abs().max(1.0));
                assert!((w.at(x) - (2.0 - 2.0 * dp / p)).abs() < 1e-12);
            }
            assert_eq!(Weight::new(d, 0.0, 0.0).at(2.3), 2.0);
        }
    }

    /// The running integral is exact for cubics at even points and accurate for an exponential.
    #[test]
    fn running_integral_of_known_functions() {
        let h = 0.1;
        let f: Vec<f64> = (0..11).map(|k| (k as f64 * h).powi(3)).collect();
        let r = running_integral(&f, h);
        for k in (0..11).step_by(2) {
            let x = k as f64 * h;
            assert!((r[k] - x.powi(4) / 4.0).abs() < 1e-13);
        }
        let g: Vec<f64> = (0..41).map(|k| (-3.0 * k as f64 * h).exp()).collect();
        let r = running_integral(&g, h);
        for k in 1..41 {
            let x = k as f64 * h;
            let exact = (1.0 - (-3.0 * x).exp()) / 3.0;
            // odd k end on a three-point interval rule, error h^4 |f'''|/24 = 1.2e-4 of f0 here
            let tol = if k % 2 == 1 { 4e-3 } else { 2e-4 };
            assert!((r[k] - exact).abs() < tol * exact, "k = {k}");
        }
    }
}
