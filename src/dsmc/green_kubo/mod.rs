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
use super::{check_particles, check_positive, check_replicas, streams};
use crate::collision::Kernel;
use crate::error::{Result, SonineError};
use crate::model::{check_alpha, check_dim};
use crate::references::{eta_tilde_0, kappa_tilde_0};
use crate::uncertainty::Statistic;
use rayon::prelude::*;
use serde::Serialize;

mod comparison;
mod sums;
mod weight;
pub(crate) use comparison::check_tails_where;
pub use comparison::{
    coefficients, coefficients_where, compare, spectral, spectral_maxwell, verdict, Comparison,
    GreenKuboValue, Spectral, TailRates, FINITE_SIZE, MAXWELL_NOTE, RATE_BASIS, RATE_THETA,
    TAIL_NOTE,
};
use sums::{observe, one_particle, shear_components, Scratch, ONE_PARTICLE_EVERY};
pub use weight::Weight;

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
    /// The collision model (hard spheres by default; the inelastic Maxwell model is compared
    /// with its exact closed forms, [`compare`]). Not serialized for hard spheres.
    #[serde(skip_serializing_if = "super::hcs::is_hard_spheres")]
    pub model: Kernel,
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
            model: Kernel::HardSpheres,
        }
    }

    /// Check every parameter; typed errors for bad input.
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        check_particles(self.particles)?;
        check_replicas(self.replicas)?;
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

/// The s = 0 checks of one curve: the N-particle equal-time correlation C(0), the one-particle
/// moment with the momentum-constraint term, `<a b> - <a c_z><c_z b>/<c_z^2>` (equal to C(0)
/// under molecular chaos), their difference, the exact identity of the true source, and the
/// split of C(0) = (1/n) sum_ij <a_i b_j> into its self part (i = j) and its distinct part
/// (i != j: the pair velocity correlations of the n-particle state, the momentum constraint's
/// `-<a c_z><c_z b>/<c_z^2>` among them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EqualTime {
    /// `C(0) = <A B>/n`.
    pub correlation: Statistic,
    /// One-particle moment `<a b> - <a c_z><c_z b>/<c_z^2>`.
    pub one_particle: Statistic,
    /// correlation - one_particle, replica by replica.
    pub difference: Statistic,
    /// Self part `(1/n) sum_i <a(c_i) b(c_i)> = <a b>`.
    pub self_part: Statistic,
    /// Distinct part `(1/n) sum_(i != j) <a(c_i) b(c_j)>` = correlation - self_part, replica by
    /// replica.
    pub distinct: Statistic,
    /// The exact value int a (source) dc of the true Green-Kubo source (1/2,
    /// (d+2)(1/2 + a2), -(d+2)(1/2 + 3 a2/4)); its error is that of the measured a2.
    pub identity: Statistic,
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
    pub a2: Statistic,
    /// Sixth-moment coefficient a3 of the measured phase, Boltzmann limit.
    pub a3: Statistic,
    /// a2 as measured in the n-particle replicas (energy and momentum fixed).
    pub a2_raw: Statistic,
    /// a3 as measured in the n-particle replicas.
    pub a3_raw: Statistic,
    /// Cooling rate zeta0 (units v0/l).
    pub zeta0: Statistic,
    /// Collision frequency per particle nu (units v0/l).
    pub nu: Statistic,
    /// a2 of the base weight (burn-in's second half, Boltzmann limit, at least 0).
    pub weight_a2: f64,
    /// a3 of the base weight (burn-in's second half, Boltzmann limit, at most 0).
    pub weight_a3: f64,
    /// Lags in collisions per particle.
    pub lag_collisions: Vec<f64>,
    /// Lags s = C/nu (units l/v0).
    pub s: Vec<f64>,
    /// `F(s) = <A_D(s) B_D(0)>/n` (shear, averaged over the traceless components).
    pub shear: Vec<Statistic>,
    /// `K3(s) = <Sigma(s) B_3(0)>/n` (heat flux, kappa source).
    pub heat: Vec<Statistic>,
    /// `K1(s) = <Sigma(s) B_1(0)>/n` (heat flux, mu source).
    pub heat_mu: Vec<Statistic>,
    /// Reduced running integral eta~(s)/eta~0 = int_0^s e^(-zeta0 s'/2) F ds'/eta~0.
    pub eta_curve: Vec<Statistic>,
    /// kappa~(s)/kappa~0 = (1/2) int_0^s e^(zeta0 s'/2) K3 ds'/kappa~0.
    pub kappa_curve: Vec<Statistic>,
    /// mu~(s)/kappa~0 = int_0^s (K1 + e^(zeta0 s'/2) K3) ds'/kappa~0.
    pub mu_curve: Vec<Statistic>,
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

fn per_point(rows: &[Vec<f64>]) -> Vec<Statistic> {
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
    let interaction = cfg.model.interaction(D)?;
    // burn-in: every replica from its Maxwellian; a2, a3 of the second half set the weight
    let mut cells: Vec<(Cell<D>, f64, f64, u64)> = streams(cfg.seed, cfg.replicas)
        .into_par_iter()
        .map(|rng| {
            let mut cell = Cell::<D>::new(n, rng, false).with_interaction(interaction);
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
    let equal = |c: &dyn Fn(&ReplicaCurves) -> f64, j: usize, identity: Statistic| {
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
    let a2e = a2.stderr().unwrap_or(0.0);
    let equal_time = [
        equal(&|r| r.f[0], 0, Statistic::new(0.5, 0.0)),
        equal(
            &|r| r.k3[0],
            1,
            Statistic::new((df + 2.0) * (0.5 + a2.value), (df + 2.0) * a2e),
        ),
        equal(
            &|r| r.k1[0],
            2,
            Statistic::new(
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
mod tests;
