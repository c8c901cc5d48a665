//! DSMC of the homogeneous cooling state (HCS): velocities only.
//!
//! N particles are split into independent cells of about [`HcsConfig::cell_size`] particles
//! (each a homogeneous system that fits in cache, with its own random stream, simulated on one
//! thread). In a cell the collisions form a thinned Poisson process: a candidate pair (i, j),
//! i != j uniform, is accepted with probability |g_ij| / g_max, g_max = f 2 max_k |v_k| >= max |g|
//! (f >= 1 is [`HcsConfig::majorant`]; the bound is raised whenever a collision makes a particle
//! faster), and collides at once (the kernel of [`crate::dsmc::pair`]). The sequence of accepted collisions
//! is then exactly that of the N-particle Boltzmann (Kac) master equation, whatever g_max:
//! there is no time step, a fast particle can collide any number of times in a row, and time is
//! counted in collisions per particle (C = 2 accepted / N).
//!
//! Every `sample_every` collisions per particle the velocities are shifted to zero total
//! momentum and rescaled to <c^2> = d/2 (the dynamics depends only on relative velocities and
//! the acceptance |g|/g_max is scale invariant, so both are exact; the unscaled temperature,
//! which decays by hundreds of orders of magnitude in a long run, is never represented, and the
//! rounding drift of the momentum, which the rescaling would amplify by 1/sqrt(T), is removed)
//! and measured:
//! - a2 = 4 <c^4>/(d(d+2)) - 1, a3 = 1 + 3 a2 - 8 <c^6>/(d(d+2)(d+4));
//! - the Sonine coefficients a_k = <S_k(c^2)>/N_k, k = 2..[`MAX_SONINE`], with
//!   S_k = L_k^(d/2-1) and N_k = Gamma(k + d/2)/(k! Gamma(d/2)) its Maxwellian norm
//!   ([`sonine_norm`]; the generic formula reproduces the a2, a3 above, which are kept as they
//!   were); every moment of the exponentially tailed cooling state exists, so each a_k is
//!   well defined even where the Sonine series of chi is only asymptotic;
//! - the collision frequency nu = b_d <|c1 - c2|> (units v0/l) from the acceptance:
//!   E[1_accepted g_max/v0] = |g|/v0 per candidate, so nu = b_d sum_accepted (g_max/v0)/candidates,
//!   with v0 = sqrt(2T/m) of the moment of each collision (the energy is tracked exactly);
//! - the cooling rate zeta0 = nu (zeta0/nu), zeta0/nu = -d ln T / dC = -ln(1 - L/E)/C over the
//!   interval (L the summed collisional loss (1-alpha^2)(s.g)^2/2 in sum v^2, E = sum v^2 at its
//!   start), which equals nu (1 - alpha^2) <(s.g)^2>_coll / (2d);
//! - two independent values of zeta0: from the measured a2, a3 through the exact collision
//!   integral of chi = M (1 + a2 S2 + a3 S3) (`zeta0_sonine`), and from random pairs,
//!   zeta0 = (1 - alpha^2) B3_d <|c1 - c2|^3>/(2d) (`zeta0_pairs`);
//! - the scaled speed distribution chi(c) (histogram over shells).
//!
//! **The inelastic Maxwell model** ([`HcsConfig::model`] = [`Kernel::Maxwell`]): every candidate
//! collides (rate independent of g, s uniform, [`crate::dsmc::pair::collide_maxwell`]), so one
//! collision per particle is a time 1/nu_s and nu = nu_s exactly
//! ([`crate::model::maxwell_collision_frequency`], 10.026513 at d = 3, 5.0132565 at d = 2, units
//! v0/l); zeta0 = nu_s (-ln T ratio)/C is then (1 - alpha^2) nu_s/(2d) n/(n - 1) in expectation
//! for any distribution (a momentum-free cell of n particles has <g^2> = 2 E/(n - 1) over its
//! pairs), `zeta0_sonine` is that closed form (the exact integral of any isotropic chi) and
//! `zeta0_pairs` = (1 - alpha^2) nu_s <|c1 - c2|^2>/(2 d^2). The cooling state has the tail
//! F ~ c^(-d-2s): a_k for k >= s(alpha) has no value ([`HcsRun::sonine_no_value`]).
//!
//! [`Scheme::Matching`] is the time-stepped alternative kept to show its bias: one random
//! perfect matching per step, every pair accepted with probability q |g|/g_max, so a particle
//! collides at most once per step.
//!
//! Every estimate is a block mean with its standard error; a run with fewer than two
//! measurements (no error bar possible) is refused, and the run's [`SimulationCheck`] flags any estimate
//! left without a bar and a run too short for [`super::stats::MIN_BLOCKS`] blocks.

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

use super::pair::{collide_maxwell, pick, try_collide};
use super::stats::{mean_err, tau_int, Blocking, SimulationCheck};
use super::{b3_d, check_particles, check_positive, streams, Stream};
use crate::collision::{Interaction, Kernel};
use crate::error::{Result, SonineError};
use crate::model::basis::kernel_hemisphere;
use crate::model::{check_alpha, check_dim};
use crate::uncertainty::Statistic;
use rayon::prelude::*;
use serde::Serialize;

/// Highest Sonine order measured: a run reports a_2..a_MAX_SONINE.
pub const MAX_SONINE: usize = 6;

/// Number of measured Sonine coefficients, a_2..a_[`MAX_SONINE`].
pub const SONINE_COUNT: usize = MAX_SONINE - 1;

/// Maxwellian norm of the Sonine polynomial S_k = L_k^(d/2-1) with the weight M:
/// N_k = <S_k(c^2)^2>_M = Gamma(k + d/2)/(k! Gamma(d/2)) = prod_{j=1}^{k} (j - 1 + d/2)/j
/// (dimensionless; N_0 = 1, N_2 = d(d+2)/8).
pub fn sonine_norm(d: usize, k: usize) -> f64 {
    let h = d as f64 / 2.0;
    (1..=k).map(|j| (j as f64 - 1.0 + h) / j as f64).product()
}

/// Sonine coefficients a_k = <S_k(c^2)>/N_k, k = 2..=[`MAX_SONINE`] (index k - 2), of a sample
/// of squared scaled speeds c^2 (dimensionless, the sample scaled to <c^2> = d/2 beforehand):
/// the coefficients of chi = M (1 + sum_k a_k S_k) that reproduce the sample's moments up to
/// c^(2 MAX_SONINE). Zero for a Maxwellian.
pub fn sonine_coefficients(d: usize, c2: &[f64]) -> [f64; SONINE_COUNT] {
    let mut sum = [0.0; SONINE_COUNT];
    let mut s = [0.0; MAX_SONINE + 1];
    for &x in c2 {
        crate::model::reference::sonine_values(d, x, &mut s);
        for (acc, v) in sum.iter_mut().zip(&s[2..]) {
            *acc += v;
        }
    }
    finish_sonine(d, sum, c2.len())
}

/// Sums of S_k over n particles -> a_k = <S_k>/N_k.
fn finish_sonine(d: usize, sum: [f64; SONINE_COUNT], n: usize) -> [f64; SONINE_COUNT] {
    let mut a = sum;
    for (k, x) in a.iter_mut().enumerate() {
        *x /= n as f64 * sonine_norm(d, k + 2);
    }
    a
}

/// How collision pairs are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Scheme {
    /// Sequential pair selection (thinned Poisson process, no time step). The default.
    Sequential,
    /// One random perfect matching per step, each pair accepted with probability
    /// `fraction` |g|/g_max (fraction in (0, 1]; the time step is proportional to it). Biased
    /// for large `fraction` because a particle collides at most once per step.
    Matching {
        /// Per-step acceptance factor q in (0, 1].
        fraction: f64,
    },
}

/// Parameters of an HCS run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HcsConfig {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution in (0, 1].
    pub alpha: f64,
    /// Total number of particles (>= 2).
    pub particles: usize,
    /// Collisions per particle measured after the burn-in.
    pub collisions: f64,
    /// Collisions per particle of burn-in (not measured) from the initial Maxwellian.
    pub burn_in: f64,
    /// Random seed.
    pub seed: u64,
    /// Target particles per independent cell.
    pub cell_size: usize,
    /// Majorant factor f >= 1: g_max = f 2 max |v|. Results do not depend on it.
    pub majorant: f64,
    /// Pair selection scheme.
    pub scheme: Scheme,
    /// Collisions per particle between measurements (and rescalings).
    pub sample_every: f64,
    /// Histogram range 0..hist_max in c = v/v0.
    pub hist_max: f64,
    /// Number of histogram bins.
    pub hist_bins: usize,
    /// The collision model: hard spheres (the default) or the inelastic Maxwell model (every
    /// candidate collides, s uniform, collision frequency nu_s per particle; module docs). Not
    /// serialized for hard spheres (unchanged output).
    #[serde(skip_serializing_if = "is_hard_spheres")]
    pub model: Kernel,
}

/// serde helper: the default model is not written (hard-sphere output unchanged).
pub(crate) fn is_hard_spheres(k: &Kernel) -> bool {
    *k == Kernel::HardSpheres
}

impl Default for HcsConfig {
    fn default() -> Self {
        HcsConfig {
            d: 3,
            alpha: 0.9,
            particles: 200_000,
            collisions: 400.0,
            burn_in: 50.0,
            seed: 1,
            cell_size: 50_000,
            majorant: 1.0,
            scheme: Scheme::Sequential,
            sample_every: 1.0,
            hist_max: 8.0,
            hist_bins: 80,
            model: Kernel::HardSpheres,
        }
    }
}

impl HcsConfig {
    /// Check every parameter; typed errors for bad input.
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        check_particles(self.particles)?;
        check_positive("collisions", self.collisions)?;
        if !(self.burn_in.is_finite() && self.burn_in >= 0.0) {
            return Err(SonineError::InvalidParameter(format!(
                "burn-in must be finite and >= 0, got {}",
                self.burn_in
            )));
        }
        if self.cell_size < 2 {
            return Err(SonineError::InvalidParameter(format!(
                "cell size must be at least 2, got {}",
                self.cell_size
            )));
        }
        if !(self.majorant.is_finite() && self.majorant >= 1.0) {
            return Err(SonineError::InvalidParameter(format!(
                "majorant factor must be finite and >= 1, got {}",
                self.majorant
            )));
        }
        if let Scheme::Matching { fraction } = self.scheme {
            if self.model != Kernel::HardSpheres {
                return Err(SonineError::InvalidParameter(format!(
                    "the matching scheme is implemented for hard spheres only (model {}); use the sequential scheme",
                    self.model.name()
                )));
            }
            if !(fraction.is_finite() && fraction > 0.0 && fraction <= 1.0) {
                return Err(SonineError::InvalidParameter(format!(
                    "matching acceptance factor must be in (0, 1], got {fraction}"
                )));
            }
        }
        check_positive("sample interval", self.sample_every)?;
        check_positive("histogram range", self.hist_max)?;
        if self.hist_bins == 0 || self.hist_bins > 100_000 {
            return Err(SonineError::InvalidParameter(format!(
                "histogram bins must be in 1..=100000, got {}",
                self.hist_bins
            )));
        }
        let measurements = (self.collisions / self.sample_every).round();
        if measurements < 2.0 {
            return Err(SonineError::InvalidParameter(format!(
                "collisions/sample interval = {} gives {measurements} measurement(s): at least 2 are needed for an error bar",
                self.collisions / self.sample_every
            )));
        }
        let intervals = (self.collisions + self.burn_in) / self.sample_every;
        if intervals > 1e7 {
            return Err(SonineError::InvalidParameter(format!(
                "(collisions + burn-in)/sample interval = {intervals:e} measurements is too many"
            )));
        }
        Ok(())
    }
}

/// One histogram bin of the scaled speed distribution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HistBin {
    /// Lower edge in c = v/v0.
    pub c_lo: f64,
    /// Upper edge.
    pub c_hi: f64,
    /// Shell average of chi(c): fraction of particles in the shell / shell volume
    /// (|S|/d)(c_hi^d - c_lo^d).
    pub chi: f64,
    /// Block-average standard error (same blocks as a2).
    pub chi_err: Option<f64>,
    /// Fraction of particle samples in the bin.
    pub fraction: f64,
}

/// Result of an HCS run. Every estimate carries a block-average error bar (block length in
/// `blocking`); `*_cells` repeat the estimate with the error from independent cells.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HcsRun {
    /// The parameters.
    pub config: HcsConfig,
    /// Number of independent cells.
    pub cells: usize,
    /// Smallest number of particles in a cell.
    pub particles_per_cell: usize,
    /// Kurtosis coefficient a2.
    pub a2: Statistic,
    /// Sixth-moment coefficient a3.
    pub a3: Statistic,
    /// Cooling rate zeta0 (units v0/l) from the collision frequency and the energy loss.
    pub zeta0: Statistic,
    /// Collision frequency per particle nu = b_d <|c1 - c2|> (units v0/l).
    pub nu: Statistic,
    /// zeta0 of chi = M (1 + a2 S2 + a3 S3) with the measured a2, a3 (exact collision integral).
    pub zeta0_sonine: Statistic,
    /// zeta0 - zeta0_sonine, block by block.
    pub zeta0_minus_sonine: Statistic,
    /// zeta0 = (1 - alpha^2) B3_d <|c1 - c2|^3>/(2d) from random pairs of the snapshots.
    pub zeta0_pairs: Statistic,
    /// a2 with the error from the spread of independent cells.
    pub a2_cells: Statistic,
    /// a3 with the error from the spread of independent cells.
    pub a3_cells: Statistic,
    /// a2 of the first and second half of the measured series (same block length).
    pub a2_halves: [Statistic; 2],
    /// Sonine coefficients a_2..a_[`MAX_SONINE`] (index k - 2) by the generic formula
    /// a_k = <S_k(c^2)>/N_k (module docs), block averages with the same blocks as a2.
    /// `sonine[0]`, `sonine[1]` equal `a2`, `a3` to rounding.
    pub sonine: Vec<Statistic>,
    /// [`Self::sonine`] with the error from the spread of independent cells.
    pub sonine_cells: Vec<Statistic>,
    /// Integrated autocorrelation time of each a_k series, collisions per particle (the blocks
    /// are chosen from a2, a3, zeta0; a block of `block_collisions` should exceed ten of these).
    pub sonine_tau_int: Vec<f64>,
    /// a_2..a_[`MAX_SONINE`] (cell average) after each burn-in interval, `[k - 2][interval]`.
    pub burn_in_sonine: Vec<Vec<f64>>,
    /// Why a_k (index k - 2) has no value, None where it has one: under the Maxwell model the
    /// cooling state has the tail F ~ c^(-d-2s) ([`crate::references::maxwell::tail_exponent`]),
    /// so <c^(2k)> and a_k do not exist for k >= s; the sample estimate `sonine[k - 2]` then
    /// grows with the run instead of converging and is not a coefficient. Always None for hard
    /// spheres (exponential tail).
    pub sonine_no_value: Vec<Option<String>>,
    /// The Maxwell model's tail exponent s(alpha) (None for hard spheres and at alpha = 1).
    pub tail_exponent: Option<f64>,
    /// zeta0 with the error from the spread of independent cells.
    pub zeta0_cells: Statistic,
    /// How the series of measurements was blocked.
    pub blocking: Blocking,
    /// Block length in collisions per particle.
    pub block_collisions: f64,
    /// Scaled speed distribution.
    pub histogram: Vec<HistBin>,
    /// Fraction of particle samples with c >= hist_max.
    pub histogram_overflow: f64,
    /// Burn-in done, collisions per particle.
    pub burn_in: f64,
    /// a2 (cell average) after each burn-in interval: the approach to the HCS.
    pub burn_in_a2: Vec<f64>,
    /// Measured collisions per particle (after burn-in).
    pub measured_collisions: f64,
    /// Accepted collisions, burn-in included.
    pub accepted: u64,
    /// Candidate pairs, burn-in included.
    pub candidates: u64,
    /// log10 of T(end)/T(start) of the unscaled dynamics (burn-in included).
    pub log10_temperature_ratio: f64,
    /// Flags: an estimate without an error bar, too few blocks of ten autocorrelation times.
    pub verdict: SimulationCheck,
    #[serde(skip)]
    /// Cell-averaged a2 per measurement.
    pub a2_series: Vec<f64>,
}

/// Per-interval output of one cell.
#[derive(Default)]
struct CellOut {
    a2: Vec<f64>,
    a3: Vec<f64>,
    /// a_2..a_MAX_SONINE per measurement, [k - 2][t]
    sonine: [Vec<f64>; SONINE_COUNT],
    /// the same per burn-in interval
    burn_sonine: [Vec<f64>; SONINE_COUNT],
    zeta0: Vec<f64>,
    nu: Vec<f64>,
    zpairs: Vec<f64>,
    burn_a2: Vec<f64>,
    /// per measurement: hist_bins counts (flat)
    hist: Vec<f64>,
    overflow: f64,
    accepted: u64,
    candidates: u64,
    measured_accepted: u64,
    ln_t: f64,
}

/// One independent homogeneous cell (velocities, majorant bound, random stream); shared with
/// [`super::green_kubo`].
pub(super) struct Cell<const D: usize> {
    pub(super) v: [Vec<f64>; D],
    n: usize,
    vmax2: f64,
    rng: Stream,
    perm: Vec<u32>,
    /// The collision kernel ([`Cell::with_interaction`]; hard spheres unless set).
    interaction: Interaction,
}

/// What one interval of sequential collisions did.
pub(super) struct Interval {
    pub(super) accepted: u64,
    pub(super) candidates: u64,
    nu_sum: f64,
    loss: f64,
    e0: f64,
    /// The collision frequency of a kernel whose rate does not depend on g (the Maxwell model's
    /// nu_s, units v0/l); None for hard spheres, whose nu is measured from the acceptance.
    nu_fixed: Option<f64>,
}

impl Interval {
    /// ln(T_end/T_start) over the interval (exact energy bookkeeping).
    pub(super) fn ln_temperature_ratio(&self) -> f64 {
        (-self.loss / self.e0).ln_1p()
    }

    /// (nu, zeta0) of the interval in units v0/l, for a cell of n particles in dimension d:
    /// hard spheres: nu = b_d sqrt(d n/2) sum_accepted (g_max/sqrt(E))/candidates (module docs);
    /// the Maxwell model: nu = nu_s, the constant collision frequency per particle (every
    /// candidate collides, so one collision per particle is a time 1/nu_s); then
    /// zeta0 = nu (-ln(T_end/T_start))/C, C = 2 accepted/n collisions per particle.
    pub(super) fn rates(&self, n: usize, d: usize) -> (f64, f64) {
        let cpp = 2.0 * self.accepted as f64 / n as f64;
        let nu = match self.nu_fixed {
            Some(nu) => nu,
            None => {
                kernel_hemisphere(d) * (d as f64 * n as f64 / 2.0).sqrt() * self.nu_sum
                    / self.candidates as f64
            }
        };
        (nu, nu * (-self.ln_temperature_ratio()) / cpp)
    }
}

impl<const D: usize> Cell<D> {
    pub(super) fn new(n: usize, mut rng: Stream, matching: bool) -> Self {
        let mut v: [Vec<f64>; D] = std::array::from_fn(|_| Vec::with_capacity(n));
        let mut buf = Vec::with_capacity(n * D + 1);
        while buf.len() < n * D {
            let (a, b) = rng.normal_pair();
            buf.push(a);
            buf.push(b);
        }
        for i in 0..n {
            for (k, vk) in v.iter_mut().enumerate() {
                vk.push(buf[i * D + k]);
            }
        }
        let perm = if matching {
            (0..n as u32).collect()
        } else {
            Vec::new()
        };
        let mut c = Cell {
            v,
            n,
            vmax2: 0.0,
            rng,
            perm,
            interaction: Interaction::HardSpheres,
        };
        c.snapshot(None, 1.0);
        c
    }

    /// The cell with the collision kernel `interaction` (hard spheres or the Maxwell model; the
    /// hard-sphere path is the one of [`Cell::new`], unchanged).
    pub(super) fn with_interaction(mut self, interaction: Interaction) -> Self {
        self.interaction = interaction;
        self
    }

    /// Maxwell-model collisions until `target` are done: every candidate collides
    /// ([`collide_maxwell`]: rate independent of g, s uniform), so no majorant is needed and the
    /// collision frequency is the constant `nu` (units v0/l).
    fn interval_maxwell(&mut self, target: u64, alpha: f64, nu: f64) -> Interval {
        let n = self.n;
        let beta = crate::model::beta(alpha);
        let coef = 0.5 * (1.0 - alpha * alpha);
        let e0 = self.energy();
        let mut loss = 0.0;
        let mut vmax2 = self.vmax2;
        for _ in 0..target {
            let (i, j) = pick(0, n, &mut self.rng);
            let c = collide_maxwell(&mut self.v, i, j, beta, &mut self.rng);
            loss += coef * c.gs2;
            vmax2 = vmax2.max(c.speed2);
        }
        self.vmax2 = vmax2;
        Interval {
            accepted: target,
            candidates: target,
            nu_sum: 0.0,
            loss,
            e0,
            nu_fixed: Some(nu),
        }
    }

    fn energy(&self) -> f64 {
        let mut e = 0.0;
        for vk in &self.v {
            e += vk.iter().map(|x| x * x).sum::<f64>();
        }
        e
    }

    /// Sequential pair selection until `target` collisions are accepted, with the cell's kernel
    /// (the majorant is used by hard spheres only).
    pub(super) fn interval_sequential(
        &mut self,
        target: u64,
        alpha: f64,
        majorant: f64,
    ) -> Interval {
        if let Interaction::Maxwell { nu } = self.interaction {
            return self.interval_maxwell(target, alpha, nu);
        }
        let n = self.n;
        let beta = crate::model::beta(alpha);
        let coef = 0.5 * (1.0 - alpha * alpha);
        let e0 = self.energy();
        let mut out = Interval {
            accepted: 0,
            candidates: 0,
            nu_sum: 0.0,
            loss: 0.0,
            e0,
            nu_fixed: None,
        };
        let mut vmax2 = self.vmax2;
        let mut gmax = majorant * 2.0 * vmax2.sqrt();
        while out.accepted < target {
            out.candidates += 1;
            let (i, j) = pick(0, n, &mut self.rng);
            let Some(c) = try_collide(&mut self.v, i, j, gmax, beta, &mut self.rng) else {
                continue;
            };
            out.nu_sum += gmax / (e0 - out.loss).sqrt();
            out.loss += coef * c.gs2;
            out.accepted += 1;
            if c.speed2 > vmax2 {
                vmax2 = c.speed2;
                gmax = majorant * 2.0 * vmax2.sqrt();
            }
        }
        self.vmax2 = vmax2;
        out
    }

    /// Perfect-matching steps until at least `target` collisions are accepted.
    fn interval_matching(&mut self, target: u64, alpha: f64, majorant: f64, q: f64) -> Interval {
        let n = self.n;
        let beta = crate::model::beta(alpha);
        let coef = 0.5 * (1.0 - alpha * alpha);
        let e0 = self.energy();
        let mut out = Interval {
            accepted: 0,
            candidates: 0,
            nu_sum: 0.0,
            loss: 0.0,
            e0,
            nu_fixed: None,
        };
        while out.accepted < target {
            // the majorant of this step
            let gmax = majorant * 2.0 * self.vmax2.sqrt();
            for k in (1..n).rev() {
                let r = self.rng.index(k + 1);
                self.perm.swap(k, r);
            }
            for p in 0..n / 2 {
                let i = self.perm[2 * p] as usize;
                let j = self.perm[2 * p + 1] as usize;
                out.candidates += 1;
                let Some(c) = try_collide(&mut self.v, i, j, gmax / q, beta, &mut self.rng) else {
                    continue;
                };
                out.nu_sum += gmax / (q * (e0 - out.loss).sqrt());
                out.loss += coef * c.gs2;
                out.accepted += 1;
                self.vmax2 = self.vmax2.max(c.speed2);
            }
        }
        out
    }

    /// Measure a2, a3, <|c1 - c2|^3> (pairs k, k + n/2) and the histogram, then rescale to
    /// <c^2> = d/2 and reset the majorant bound.
    pub(super) fn snapshot(
        &mut self,
        hist: Option<(&mut [f64], &mut f64)>,
        width: f64,
    ) -> (f64, f64, f64) {
        self.snapshot_sonine(hist, width, None)
    }

    /// [`Self::snapshot`] that also writes a_2..a_MAX_SONINE into `sonine` (when given).
    fn snapshot_sonine(
        &mut self,
        hist: Option<(&mut [f64], &mut f64)>,
        width: f64,
        sonine: Option<&mut [f64; SONINE_COUNT]>,
    ) -> (f64, f64, f64) {
        let (a2, a3) = self.rescale_sonine(hist, width, sonine);
        let n = self.n;
        let half = n / 2;
        let mut g3 = 0.0;
        for k in 0..half {
            let mut g2 = 0.0;
            for vk in &self.v {
                let g = vk[k] - vk[k + half];
                g2 += g * g;
            }
            g3 += g2 * g2.sqrt();
        }
        (a2, a3, if half > 0 { g3 / half as f64 } else { 0.0 })
    }

    /// <|c_k - c_(k + n/2)|^2> over the pairs of [`Self::snapshot`] (the Maxwell model's
    /// random-pair zeta0 needs the second moment, not the third).
    fn pair_g2(&self) -> f64 {
        let half = self.n / 2;
        let mut s = 0.0;
        for k in 0..half {
            for vk in &self.v {
                let g = vk[k] - vk[k + half];
                s += g * g;
            }
        }
        if half > 0 {
            s / half as f64
        } else {
            0.0
        }
    }

    /// [`Self::snapshot`] without the pair moment: shift to zero momentum, measure a2, a3 (and
    /// the histogram), rescale to <c^2> = d/2 and reset the majorant bound.
    pub(super) fn rescale(
        &mut self,
        hist: Option<(&mut [f64], &mut f64)>,
        width: f64,
    ) -> (f64, f64) {
        self.rescale_sonine(hist, width, None)
    }

    /// [`Self::rescale`] that also measures a_k = <S_k(c^2)>/N_k, k = 2..MAX_SONINE, of the
    /// rescaled velocities (<c^2> = d/2) into `sonine` when given. a2 and a3 are returned by
    /// their closed forms, computed exactly as without `sonine`.
    fn rescale_sonine(
        &mut self,
        hist: Option<(&mut [f64], &mut f64)>,
        width: f64,
        sonine: Option<&mut [f64; SONINE_COUNT]>,
    ) -> (f64, f64) {
        let n = self.n;
        // Remove the rounding drift of the total momentum before rescaling: the dissipation
        // does not damp it, so every rescaling (factor > 1) would amplify it by 1/sqrt(T) and a
        // long run would end with a centre-of-mass velocity dominating the thermal ones. The
        // collision dynamics depends only on relative velocities, so the shift is exact.
        for vk in self.v.iter_mut() {
            let m = vk.iter().sum::<f64>() / n as f64;
            vk.iter_mut().for_each(|x| *x -= m);
        }
        let (mut m2, mut m4, mut m6) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let mut c2 = 0.0;
            for vk in &self.v {
                c2 += vk[i] * vk[i];
            }
            m2 += c2;
            m4 += c2 * c2;
            m6 += c2 * c2 * c2;
        }
        let nf = n as f64;
        let df = D as f64;
        let (m2, m4, m6) = (m2 / nf, m4 / nf, m6 / nf);
        let a2 = df * m4 / ((df + 2.0) * m2 * m2) - 1.0;
        let c6 = m6 * (df / (2.0 * m2)).powi(3);
        let a3 = 1.0 + 3.0 * a2 - 8.0 * c6 / (df * (df + 2.0) * (df + 4.0));
        let lam = (df / (2.0 * m2)).sqrt();
        let mut vmax2: f64 = 0.0;
        let want = sonine.is_some();
        let mut sums = [0.0; SONINE_COUNT];
        let mut sk = [0.0; MAX_SONINE + 1];
        // rescale and take the largest speed in one pass (the same products and sums as
        // rescaling first: the bytes do not depend on the fusion)
        for i in 0..n {
            let mut c2 = 0.0;
            for vk in self.v.iter_mut() {
                let x = vk[i] * lam;
                vk[i] = x;
                c2 += x * x;
            }
            vmax2 = vmax2.max(c2);
            if want {
                crate::model::reference::sonine_values(D, c2, &mut sk);
                for (acc, v) in sums.iter_mut().zip(&sk[2..]) {
                    *acc += v;
                }
            }
        }
        if let Some(out) = sonine {
            *out = finish_sonine(D, sums, n);
        }
        if let Some((h, over)) = hist {
            for i in 0..n {
                let mut c2 = 0.0;
                for vk in &self.v {
                    c2 += vk[i] * vk[i];
                }
                let b = (c2.sqrt() / width) as usize;
                if b < h.len() {
                    h[b] += 1.0;
                } else {
                    *over += 1.0;
                }
            }
        }
        self.vmax2 = vmax2;
        (a2, a3)
    }
}

fn run_cell<const D: usize>(
    cfg: &HcsConfig,
    n: usize,
    rng: Stream,
    burn: usize,
    meas: usize,
) -> CellOut {
    let matching = matches!(cfg.scheme, Scheme::Matching { .. });
    let interaction = cfg.model.interaction(D).unwrap_or_default();
    let mut cell = Cell::<D>::new(n, rng, matching).with_interaction(interaction);
    let maxwell_nu = match interaction {
        Interaction::Maxwell { nu } => Some(nu),
        Interaction::HardSpheres => None,
    };
    let per = ((cfg.sample_every * n as f64 / 2.0).round() as u64).max(1);
    let width = cfg.hist_max / cfg.hist_bins as f64;
    let df = D as f64;
    let zfac = (1.0 - cfg.alpha * cfg.alpha) * b3_d(D) / (2.0 * df);
    let bins = cfg.hist_bins;
    let mut out = CellOut {
        hist: vec![0.0; cfg.hist_bins * meas],
        ..Default::default()
    };
    for step in 0..burn + meas {
        let iv = match cfg.scheme {
            Scheme::Sequential => cell.interval_sequential(per, cfg.alpha, cfg.majorant),
            Scheme::Matching { fraction } => {
                cell.interval_matching(per, cfg.alpha, cfg.majorant, fraction)
            }
        };
        out.accepted += iv.accepted;
        out.candidates += iv.candidates;
        let dln = iv.ln_temperature_ratio();
        out.ln_t += dln;
        let measuring = step >= burn;
        let mut ak = [0.0; SONINE_COUNT];
        let (a2, a3, g3) = if measuring {
            let t = step - burn;
            let h = &mut out.hist[t * bins..(t + 1) * bins];
            cell.snapshot_sonine(Some((h, &mut out.overflow)), width, Some(&mut ak))
        } else {
            cell.snapshot_sonine(None, width, Some(&mut ak))
        };
        let series = if measuring {
            &mut out.sonine
        } else {
            &mut out.burn_sonine
        };
        for (s, &x) in series.iter_mut().zip(&ak) {
            s.push(x);
        }
        if measuring {
            let (nu, zeta0) = iv.rates(n, D);
            out.a2.push(a2);
            out.a3.push(a3);
            out.nu.push(nu);
            out.zeta0.push(zeta0);
            out.zpairs.push(match maxwell_nu {
                // the Maxwell model: zeta0 = (1 - alpha^2) nu_s <(s.g)^2>_s/2 per unit <c^2>,
                // <(s.g)^2>_s = <g^2>/d, i.e. (1 - alpha^2) nu_s <g^2>/(2 d^2)
                Some(nu) => (1.0 - cfg.alpha * cfg.alpha) * nu * cell.pair_g2() / (2.0 * df * df),
                None => zfac * g3,
            });
            out.measured_accepted += iv.accepted;
        } else {
            out.burn_a2.push(a2);
        }
    }
    out
}

/// zeta0 = 2 F_1 / G_1 of chi = M (1 + a2 S2 + a3 S3) with the exact collision tensor
/// (the energy equation of the Galerkin HCS; reduces to (2.7) to first order in a2).
fn zeta0_of(t: &crate::hcs::CollisionTensor, a2: f64, a3: f64) -> f64 {
    let a = [1.0, 0.0, a2, a3];
    let f = t.collision(&a);
    let g = t.drift(&a);
    2.0 * f[1] / g[1]
}

/// Why the Sonine coefficient a_k of the inelastic Maxwell model's cooling state has no value at
/// (d, alpha): its tail F ~ c^(-d-2s), s = `tail` ([`crate::references::maxwell::tail_exponent`]),
/// makes <c^(2k)> infinite for k >= s (docs/theory.md section 13.5).
pub fn no_moment_reason(d: usize, alpha: f64, k: usize, tail: f64) -> String {
    format!(
        "no a{k}: the Maxwell-model cooling state at d = {d}, alpha = {alpha} has the tail F ~ c^(-d-2s) with s = {tail:.4}, so <c^{}> is infinite for k = {k} >= s; the sample value grows with the run and is not a coefficient",
        2 * k
    )
}

/// zeta0 (units v0/l) of the distribution M (1 + a2 S2 + a3 S3), exact in a2 and a3.
pub fn zeta0_sonine(d: usize, alpha: f64, a2: f64, a3: f64) -> Result<f64> {
    let t = crate::hcs::CollisionTensor::new(d, alpha, 3, 1.0)?;
    Ok(zeta0_of(&t, a2, a3))
}

fn average(series: &[&Vec<f64>]) -> Vec<f64> {
    let n = series[0].len();
    let k = series.len() as f64;
    (0..n)
        .map(|t| series.iter().map(|s| s[t]).sum::<f64>() / k)
        .collect()
}

/// Run the HCS simulation (parallel over cells with rayon; the numbers do not depend on the
/// thread count).
pub fn run(cfg: &HcsConfig) -> Result<HcsRun> {
    cfg.validate()?;
    let cells = (cfg.particles / cfg.cell_size).max(1);
    let base = cfg.particles / cells;
    let extra = cfg.particles % cells;
    let sizes: Vec<usize> = (0..cells).map(|c| base + usize::from(c < extra)).collect();
    let burn = (cfg.burn_in / cfg.sample_every).round() as usize;
    let meas = ((cfg.collisions / cfg.sample_every).round() as usize).max(1);
    let rngs = streams(cfg.seed, cells);
    let outs: Vec<CellOut> = sizes
        .par_iter()
        .zip(rngs.into_par_iter())
        .map(|(&n, rng)| {
            if cfg.d == 3 {
                run_cell::<3>(cfg, n, rng, burn, meas)
            } else {
                run_cell::<2>(cfg, n, rng, burn, meas)
            }
        })
        .collect();
    // zeta0 of chi = M (1 + a2 S2 + a3 S3): the exact hard-sphere collision integral; for the
    // Maxwell model the exact integral of any isotropic chi, (1 - alpha^2) nu_s/(2d)
    let tensor = match cfg.model {
        Kernel::HardSpheres => Some(crate::hcs::CollisionTensor::new(cfg.d, cfg.alpha, 3, 1.0)?),
        Kernel::Maxwell => None,
    };
    let maxwell = match cfg.model {
        Kernel::Maxwell => Some(crate::references::maxwell::maxwell(cfg.d, cfg.alpha)?),
        Kernel::HardSpheres => None,
    };
    let zeta0_model = |a2: f64, a3: f64| match (&tensor, &maxwell) {
        (Some(t), _) => zeta0_of(t, a2, a3),
        (None, Some(m)) => m.zeta0,
        (None, None) => f64::NAN,
    };

    let pick = |f: &dyn Fn(&CellOut) -> &Vec<f64>| average(&outs.iter().map(f).collect::<Vec<_>>());
    let a2s = pick(&|o| &o.a2);
    let a3s = pick(&|o| &o.a3);
    let zs = pick(&|o| &o.zeta0);
    let nus = pick(&|o| &o.nu);
    let zps = pick(&|o| &o.zpairs);
    let aks: Vec<Vec<f64>> = (0..SONINE_COUNT).map(|k| pick(&|o| &o.sonine[k])).collect();
    let tau = [&a2s, &a3s, &zs]
        .iter()
        .map(|s| tau_int(s))
        .fold(0.5, f64::max);
    let blocking = Blocking::choose(a2s.len(), tau);
    let (b2, b3, bz) = (
        blocking.means(&a2s),
        blocking.means(&a3s),
        blocking.means(&zs),
    );
    let bzs: Vec<f64> = b2
        .iter()
        .zip(&b3)
        .map(|(&x, &y)| zeta0_model(x, y))
        .collect();
    let bdiff: Vec<f64> = bz.iter().zip(&bzs).map(|(a, b)| a - b).collect();
    let half = a2s.len() / 2;
    let halves = [&a2s[..half], &a2s[half..]].map(|h| {
        let b = Blocking::choose(h.len(), tau);
        mean_err(&b.means(h))
    });
    let cell_mean = |f: &dyn Fn(&CellOut) -> &Vec<f64>| {
        let v: Vec<f64> = outs
            .iter()
            .map(|o| {
                let s = f(o);
                s.iter().sum::<f64>() / s.len() as f64
            })
            .collect();
        mean_err(&v)
    };
    // histogram: cell-averaged fraction per measurement and bin, block averaged like a2
    let width = cfg.hist_max / cfg.hist_bins as f64;
    let df = cfg.d as f64;
    let surface = crate::model::basis::sphere_area(cfg.d);
    let histogram: Vec<HistBin> = (0..cfg.hist_bins)
        .map(|b| {
            let lo = b as f64 * width;
            let hi = lo + width;
            let vol = surface / df * (hi.powf(df) - lo.powf(df));
            let fr: Vec<f64> = (0..meas)
                .map(|t| {
                    outs.iter()
                        .zip(&sizes)
                        .map(|(o, &n)| o.hist[t * cfg.hist_bins + b] / n as f64)
                        .sum::<f64>()
                        / cells as f64
                })
                .collect();
            let e = mean_err(&blocking.means(&fr));
            HistBin {
                c_lo: lo,
                c_hi: hi,
                chi: e.value / vol,
                chi_err: e.stderr().map(|x| x / vol),
                fraction: e.value,
            }
        })
        .collect();
    let overflow = outs
        .iter()
        .zip(&sizes)
        .map(|(o, &n)| o.overflow / (n * meas) as f64)
        .sum::<f64>()
        / cells as f64;
    let accepted: u64 = outs.iter().map(|o| o.accepted).sum();
    let candidates: u64 = outs.iter().map(|o| o.candidates).sum();
    let measured: u64 = outs.iter().map(|o| o.measured_accepted).sum();
    let burn_accepted = accepted - measured;
    let ln_t = outs.iter().map(|o| o.ln_t).sum::<f64>() / cells as f64;
    let burn_in_a2 = if burn > 0 {
        pick(&|o| &o.burn_a2)
    } else {
        Vec::new()
    };
    let burn_in_sonine: Vec<Vec<f64>> = if burn > 0 {
        (0..SONINE_COUNT)
            .map(|k| pick(&|o| &o.burn_sonine[k]))
            .collect()
    } else {
        vec![Vec::new(); SONINE_COUNT]
    };
    let sonine: Vec<Statistic> = aks.iter().map(|s| mean_err(&blocking.means(s))).collect();
    let sonine_cells: Vec<Statistic> = (0..SONINE_COUNT)
        .map(|k| cell_mean(&|o| &o.sonine[k]))
        .collect();
    let pf = cfg.particles as f64;
    let per_sample = 2.0 * measured as f64 / pf / a2s.len() as f64;
    let sonine_tau_int: Vec<f64> = aks.iter().map(|s| tau_int(s) * per_sample).collect();
    let (a2, a3, zeta0, nu) = (
        mean_err(&b2),
        mean_err(&b3),
        mean_err(&bz),
        mean_err(&blocking.means(&nus)),
    );
    let (zeta0_sonine, zeta0_minus_sonine, zeta0_pairs) = (
        mean_err(&bzs),
        mean_err(&bdiff),
        mean_err(&blocking.means(&zps)),
    );
    let tail_exponent = maxwell.as_ref().and_then(|m| m.tail_exponent);
    let sonine_no_value: Vec<Option<String>> = (2..=MAX_SONINE)
        .map(|k| match tail_exponent {
            Some(t) if k as f64 >= t => Some(no_moment_reason(cfg.d, cfg.alpha, k, t)),
            _ => None,
        })
        .collect();
    let mut verdict = SimulationCheck::new();
    for (name, e) in [
        ("a2", &a2),
        ("a3", &a3),
        ("zeta0", &zeta0),
        ("nu", &nu),
        ("zeta0_sonine", &zeta0_sonine),
        ("zeta0_minus_sonine", &zeta0_minus_sonine),
        ("zeta0_pairs", &zeta0_pairs),
    ] {
        verdict.require_bar(name, e);
    }
    // the algebraic tail: the bar of a sample mean of S_k(c^2) needs its variance, i.e. the
    // moment <c^(4k)>, which is infinite for 2k >= s even where a_k itself exists
    if let Some(t) = tail_exponent {
        for k in (2..=MAX_SONINE).filter(|&k| (k as f64) < t && 2.0 * k as f64 >= t) {
            verdict.flag(format!(
                "the bar of a{k} is not reliable: it assumes a finite variance of S_{k}(c^2), which needs <c^{}>, infinite for the Maxwell-model tail F ~ c^(-d-2s) with s = {t:.4} <= {}",
                4 * k,
                2 * k
            ));
        }
    }
    if blocking.short {
        verdict.flag(format!(
            "run too short: {} blocks of {} measurements, fewer than {} blocks of {} integrated autocorrelation times",
            blocking.blocks,
            blocking.block_len,
            super::stats::MIN_BLOCKS,
            super::stats::BLOCK_TAUS
        ));
    }
    let unbarred = histogram
        .iter()
        .filter(|b| b.fraction > 0.0 && b.chi_err.is_none())
        .count();
    if unbarred > 0 {
        verdict.flag(format!("{unbarred} histogram bins have no error bar"));
    }
    Ok(HcsRun {
        config: cfg.clone(),
        cells,
        particles_per_cell: base,
        a2,
        a3,
        zeta0,
        nu,
        zeta0_sonine,
        zeta0_minus_sonine,
        zeta0_pairs,
        a2_cells: cell_mean(&|o| &o.a2),
        a3_cells: cell_mean(&|o| &o.a3),
        a2_halves: halves,
        sonine,
        sonine_cells,
        sonine_tau_int,
        burn_in_sonine,
        sonine_no_value,
        tail_exponent,
        zeta0_cells: cell_mean(&|o| &o.zeta0),
        blocking,
        block_collisions: blocking.block_len as f64 * 2.0 * measured as f64 / pf / a2s.len() as f64,
        histogram,
        histogram_overflow: overflow,
        burn_in: 2.0 * burn_accepted as f64 / pf,
        burn_in_a2,
        measured_collisions: 2.0 * measured as f64 / pf,
        accepted,
        candidates,
        log10_temperature_ratio: ln_t / std::f64::consts::LN_10,
        verdict,
        a2_series: a2s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// The closed forms of a2, a3 (module docs) from the moments of a sample scaled to
    /// <c^2> = d/2 (they are scale invariant in the form used by `rescale`).
    fn closed_forms(d: usize, c2: &[f64]) -> (f64, f64) {
        let n = c2.len() as f64;
        let df = d as f64;
        let m2 = c2.iter().sum::<f64>() / n;
        let m4 = c2.iter().map(|x| x * x).sum::<f64>() / n;
        let m6 = c2.iter().map(|x| x * x * x).sum::<f64>() / n;
        let a2 = df * m4 / ((df + 2.0) * m2 * m2) - 1.0;
        let c6 = m6 * (df / (2.0 * m2)).powi(3);
        (
            a2,
            1.0 + 3.0 * a2 - 8.0 * c6 / (df * (df + 2.0) * (df + 4.0)),
        )
    }

    #[test]
    fn norms_are_the_maxwellian_norms() {
        for d in [2, 3] {
            let df = d as f64;
            assert!(rel(sonine_norm(d, 2), df * (df + 2.0) / 8.0) < 1e-15);
            assert!(rel(sonine_norm(d, 3), df * (df + 2.0) * (df + 4.0) / 48.0) < 1e-15);
        }
        // d = 2: L_k^(0), norm 1; d = 3: Gamma(k + 3/2)/(k! Gamma(3/2)) at k = 6
        assert_eq!(sonine_norm(2, 6), 1.0);
        assert!(rel(sonine_norm(3, 6), 1.5 * 2.5 * 3.5 * 4.5 * 5.5 * 6.5 / 720.0) < 1e-15);
    }

    #[test]
    fn generic_formula_reproduces_the_closed_forms() {
        // a non-Maxwellian sample: exponential-like speeds, scaled to <c^2> = d/2
        for d in [2, 3] {
            let mut rng = streams(7, 1).pop().unwrap();
            let mut c2: Vec<f64> = (0..20_000)
                .map(|_| {
                    let u = rng.uniform();
                    let e = -(1.0 - u).ln();
                    e * e
                })
                .collect();
            let m = c2.iter().sum::<f64>() / c2.len() as f64;
            c2.iter_mut().for_each(|x| *x *= d as f64 / 2.0 / m);
            let a = sonine_coefficients(d, &c2);
            let (a2, a3) = closed_forms(d, &c2);
            assert!(a2.abs() > 0.1 && a3.abs() > 0.01, "{a2} {a3}");
            assert!(rel(a[0], a2) < 1e-12, "d = {d}: {} vs {a2}", a[0]);
            assert!(rel(a[1], a3) < 1e-12, "d = {d}: {} vs {a3}", a[1]);
        }
    }

    #[test]
    fn generic_a2_a3_equal_the_closed_forms_on_a_cell() {
        // the same snapshot of a cooling cell: closed forms (unscaled moments) against
        // <S_k>/N_k of the rescaled velocities
        for d in [2, 3] {
            let rng = streams(3, 1).pop().unwrap();
            let check = |a2: f64, a3: f64, ak: &[f64; SONINE_COUNT]| {
                // a2, a3 of the strongly cooling state (0.15, -0.08): the relative test is not
                // swamped by the absolute rounding (1e-15) of the cancelling sums
                assert!(a2.abs() > 0.05 && a3.abs() > 0.02, "{a2} {a3}");
                assert!(rel(ak[0], a2) < 1e-12, "d = {d}: {} vs {a2}", ak[0]);
                assert!(rel(ak[1], a3) < 1e-12, "d = {d}: {} vs {a3}", ak[1]);
            };
            let mut ak = [0.0; SONINE_COUNT];
            if d == 3 {
                let mut c = Cell::<3>::new(20_000, rng, false);
                for _ in 0..30 {
                    c.interval_sequential(10_000, 0.1, 1.0);
                    c.rescale(None, 1.0);
                }
                // an unscaled sample: the closed forms see <c^2> != d/2
                c.interval_sequential(10_000, 0.1, 1.0);
                let (a2, a3) = c.rescale_sonine(None, 1.0, Some(&mut ak));
                check(a2, a3, &ak);
            } else {
                let mut c = Cell::<2>::new(20_000, rng, false);
                for _ in 0..30 {
                    c.interval_sequential(10_000, 0.1, 1.0);
                    c.rescale(None, 1.0);
                }
                // an unscaled sample: the closed forms see <c^2> != d/2
                c.interval_sequential(10_000, 0.1, 1.0);
                let (a2, a3) = c.rescale_sonine(None, 1.0, Some(&mut ak));
                check(a2, a3, &ak);
            }
        }
    }

    fn small(d: usize, alpha: f64) -> HcsConfig {
        HcsConfig {
            d,
            alpha,
            particles: 20_000,
            collisions: 200.0,
            burn_in: 20.0,
            cell_size: 5_000,
            seed: 11,
            ..Default::default()
        }
    }

    #[test]
    fn run_generic_a2_a3_equal_the_closed_forms() {
        let r = run(&small(3, 0.5)).unwrap();
        assert_eq!(r.sonine.len(), SONINE_COUNT);
        assert!(rel(r.sonine[0].value, r.a2.value) < 1e-12);
        assert!(rel(r.sonine[1].value, r.a3.value) < 1e-12);
        assert!(rel(r.sonine_cells[0].value, r.a2_cells.value) < 1e-12);
        assert!(rel(r.sonine[0].stderr().unwrap(), r.a2.stderr().unwrap()) < 1e-6);
        assert_eq!(r.burn_in_sonine[0].len(), r.burn_in_a2.len());
        for (x, y) in r.burn_in_sonine[0].iter().zip(&r.burn_in_a2) {
            assert!(rel(*x, *y) < 1e-10);
        }
    }

    #[test]
    fn elastic_sonine_coefficients_vanish() {
        for d in [2, 3] {
            let r = run(&small(d, 1.0)).unwrap();
            for (k, (e, c)) in r.sonine.iter().zip(&r.sonine_cells).enumerate() {
                assert!(e.covers(0.0, 4.0), "d = {d}, a{}: {e:?}", k + 2);
                assert!(c.covers(0.0, 4.0), "d = {d}, a{} (cells): {c:?}", k + 2);
                assert!(e.stderr().unwrap() < 0.01);
            }
        }
    }
}
