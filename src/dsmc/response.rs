//! The Boltzmann transport coefficients eta*, kappa*, mu* by DSMC linear response from
//! molecularly chaotic initial states (docs/dsmc.md, "Linear response from chaotic states").
//!
//! **Why.** The mean of a one-particle observable in an n-particle DSMC started from a
//! molecularly chaotic state follows the Boltzmann equation up to O(1/n) (propagation of chaos:
//! the collision term moves one pair at a time, so the one-particle marginal evolves with the
//! two-particle marginal, which stays a product up to O(1/n)). The collective Green-Kubo
//! correlation `<A(0) B(s)>/n` of [`super::green_kubo`] does not: it sums the O(1/n) static pair
//! correlations of the n-particle cooling state over n^2 pairs, an O(1) excess at s = 0
//! (Brey & Ruiz-Montero, PRE 70, 051301 (2004); Brey, Ruiz-Montero, Maynar, Garcia de Soria,
//! J. Phys.: Condens. Matter 17, S2489 (2005)). So this module measures the mean relaxation of a
//! perturbed chaotic state, `<a>(s) = int a e^(s Lambda) (eps b chi) dc + O(eps^2, 1/n)`.
//!
//! **Initial states.** A pool of P particles runs the HCS ([`super::hcs`], sequential pair
//! selection, rescaled) for a burn-in; every replica takes n distinct pool members at random
//! (pair correlations O(1/P)); after every floor(P/n) replicas the pool runs `pool_refresh`
//! more collisions per particle (an *epoch*), so replicas of different epochs are nearly
//! independent. Each drawn state has its mean velocity removed and <c^2> = d/2. Exact velocity
//! maps c -> c + a u(c) then make the perturbed one-particle distribution chi (1 + a b) + O(a^2)
//! for any isotropic chi (first order: delta f = -div(u chi)):
//!
//!   eta:   u = (c_y, c_x, 0)                          -> 2 c_x xi2_y = 2 w c_x c_y chi,
//!   kappa: u = A c_z c + (B/2) c^2 e_z, A = (d-2)/(d-1), B = 2/(d-1) -> (c xi3)_z = c_z (w c^2 - d) chi,
//!   mu:    u = -c_z c                                 -> (c xi1)_z = c_z (d + 1 - w c^2) chi,
//!
//! with w = -chi'/(c chi) (never needed: the maps produce the sources exactly). Removing the
//! mean velocity again projects out the momentum mode (P of the Green-Kubo forms).
//!
//! **Evolution.** The 12 branches of a replica (three maps, amplitudes +eps, -eps, +2 eps,
//! -2 eps) run in lock-step with common random numbers: one candidate (i, j) with one uniform
//! unit vector s and one uniform u serves every branch, and branch b collides the pair when
//! |s.g_b| > u G (G = 2 max |c| over all branches, raised after any faster collision). Each
//! branch alone is the exact DSMC process (candidates at the points of a Poisson process of
//! rate n |S_d| G/4 in scaled time, |S_d| = 4 pi, 2 pi); together their differences are far less
//! noisy than independent runs. Every `step` of scaled time s (units l/v0, the branches' mean
//! elapsed time) each branch has its mean velocity removed and is rescaled to <c^2> = d/2 (the
//! scaled frame; the mean is removed first, physics notes section 16) and the one-particle means
//! `<c_x c_y>` (eta) or `<Sigma_z>`, `Sigma = c (c^2 - (d+2)/2)` (kappa, mu), are recorded.
//!
//! **From branches to curves.** `R(a, s) = (<.>_(+a) - <.>_(-a))/(k a)` (k = 4 for the shear
//! map, whose source is twice the Green-Kubo one; k = 2 otherwise) removes every even order in
//! a; the odd a^2 term (a scaled observable is blind to the map's heating, physics notes section
//! 16) is removed by Richardson extrapolation `R = (4 R(eps) - R(2 eps))/3` ([`combine`]). That
//! The shear branches' observable is multiplied by their heating factor lambda^2 = E_mapped/E_drawn
//! (the scaled frame divides the quadratic c_x c_y by it; without the factor the a^4 residual of
//! 1/lambda^2 biases F by -4 (2/3)^2 a^4 at d = 3, -4 a^4 at d = 2). This
//! gives F(s), K3(s), K1(s) of the Green-Kubo forms with F(0) = 1/2, K3(0) = (d+2)(1/2 + a2),
//! K1(0) = -(d+2)(1/2 + 3 a2/4), and
//!
//!   eta~ = int_0^inf e^(-zeta0 s/2) F ds,  kappa~ = (1/2) int_0^inf e^(zeta0 s/2) K3 ds,
//!   mu~ = int_0^inf (K1 + e^(zeta0 s/2) K3) ds,
//!
//! reduced by eta~0, kappa~0 ([`crate::references`]). The window integral (Simpson) is
//! completed by a tail at the spectral decay rate ([`super::green_kubo::TailRates`]), with the
//! spectral curve's own single-exponential tail error as its bound ([`analyse`]).
//!
//! Random streams: stream 0 of [`super::streams`] drives the pool, stream 1 the draws from it,
//! stream r + 2 replica r;
//! replicas run in parallel and are combined in order, so the numbers do not depend on the thread
//! count.

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

use super::green_kubo::{boltzmann_limit, running_integral, spectral, Spectral, TailRates};
use super::hcs::Cell;
use super::stats::{mean_err, SimulationCheck};
use super::{check_particles, check_positive, check_replicas, streams, Stream};
use crate::collision::{Interaction, Kernel};
use crate::error::{Result, SonineError};
use crate::model::{check_alpha, check_dim};
use crate::references::{eta_tilde_0, kappa_tilde_0};
use crate::uncertainty::{Bound, Measured, Statistic, StdError, Uncertainty};
use rayon::prelude::*;
use serde::Serialize;

/// The three maps, in the order of every `[_; 3]` of this module.
pub const QUANTITIES: [&str; 3] = ["eta", "kappa", "mu"];

/// The response carries C/n |value| as its finite-size bound with the Green-Kubo scene's
/// measured coefficients C ([`super::green_kubo::FINITE_SIZE`]; not measured for the response
/// separately).
pub use super::green_kubo::FINITE_SIZE;

/// The map amplitude of quantity q is `SHEAR_FACTOR` eps for the shear map (which is linear and
/// invertible for amplitudes below 1, so it can be driven harder: the noise of a response
/// scales as 1/amplitude) and eps for the l = 1 maps (which fold velocity space at
/// |c| ~ 1/(4 eps), [`check_maps`]).
pub const SHEAR_FACTOR: f64 = 3.0;

/// Map amplitude of quantity q (0 eta, 1 kappa, 2 mu) at the run's eps.
pub fn amplitude_of(q: usize, eps: f64) -> f64 {
    if q == 0 {
        SHEAR_FACTOR * eps
    } else {
        eps
    }
}

/// Largest tail a reported window may have, as the spectral curve's remainder beyond the window
/// over its plateau: at least 90 % of the value comes from the data.
pub const MAX_TAIL: f64 = 0.1;

/// Parameters of a response run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResponseConfig {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution in (0, 1].
    pub alpha: f64,
    /// Particles per replica (>= 2, at most `pool`).
    pub particles: usize,
    /// Independent replicas (>= 2; the error bars come from their spread).
    pub replicas: usize,
    /// Map amplitude eps (> 0) of the l = 1 maps, [`SHEAR_FACTOR`] eps for the shear map; the
    /// branches run at +-a and +-2 a.
    pub amplitude: f64,
    /// Window s_max of the recorded curves (units l/v0).
    pub time: f64,
    /// Sample interval of the curves (units l/v0).
    pub step: f64,
    /// Pool size P (particles of the HCS run the initial states are drawn from).
    pub pool: usize,
    /// Burn-in of the pool from a Maxwellian, collisions per particle.
    pub pool_burn_in: f64,
    /// Pool collisions per particle between epochs.
    pub pool_refresh: f64,
    /// Random seed.
    pub seed: u64,
    /// The collision model (hard spheres by default). With the inelastic Maxwell model every
    /// candidate collides in every branch (rate n nu_s/2 in scaled time, s uniform) and the run
    /// is held against the exact closed forms ([`measure`]). Not serialized for hard spheres.
    #[serde(skip_serializing_if = "super::hcs::is_hard_spheres")]
    pub model: Kernel,
}

/// Default replicas in dimension d (index d - 2).
pub const DEFAULT_REPLICAS: [usize; 2] = [512, 512];
/// Default window s_max (units l/v0) in dimension d (index d - 2): about 8 elastic decay times
/// of the shear integrand (nu is 2.5 at d = 2, 5.0 at d = 3).
pub const DEFAULT_TIME: [f64; 2] = [4.0, 2.0];

impl ResponseConfig {
    /// Defaults in dimension d: 2000 particles, [`DEFAULT_REPLICAS`], eps = 0.05,
    /// [`DEFAULT_TIME`] with 40 samples, pool of 100000 particles, burn-in 50 and refresh 10
    /// collisions per particle, alpha = 0.8, seed 1.
    pub fn for_dim(d: usize) -> Self {
        let k = usize::from(d != 2);
        ResponseConfig {
            d,
            alpha: 0.8,
            particles: 2000,
            replicas: DEFAULT_REPLICAS[k],
            amplitude: 0.05,
            time: DEFAULT_TIME[k],
            step: DEFAULT_TIME[k] / 40.0,
            pool: 100_000,
            pool_burn_in: 50.0,
            pool_refresh: 10.0,
            seed: 1,
            model: Kernel::HardSpheres,
        }
    }

    /// Check every parameter; typed one-line errors for bad input. The map amplitude is checked
    /// against the pool's velocities in [`run`] ([`check_maps`]).
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        check_particles(self.particles)?;
        check_replicas(self.replicas)?;
        if !(self.amplitude.is_finite() && self.amplitude > 0.0) {
            return Err(SonineError::InvalidParameter(format!(
                "the map amplitude eps must be finite and positive, got {}",
                self.amplitude
            )));
        }
        if 2.0 * SHEAR_FACTOR * self.amplitude >= 1.0 {
            return Err(SonineError::InvalidParameter(format!(
                "the map amplitude eps = {} is too large: the shear map c -> c + a (c_y, c_x) at its largest amplitude a = 2 x {SHEAR_FACTOR} eps is invertible only for a < 1 (eps < {})",
                self.amplitude,
                1.0 / (2.0 * SHEAR_FACTOR)
            )));
        }
        check_positive("window time", self.time)?;
        check_positive("sample step", self.step)?;
        let lags = self.lags();
        if lags < 8 {
            return Err(SonineError::InvalidParameter(format!(
                "the window {} is shorter than 8 sample steps of {}",
                self.time, self.step
            )));
        }
        if lags > 100_000 {
            return Err(SonineError::InvalidParameter(format!(
                "window/step = {lags} samples is too many"
            )));
        }
        if self.pool < self.particles {
            return Err(SonineError::InvalidParameter(format!(
                "the pool ({} particles) is smaller than a replica ({} particles): the initial states need distinct pool members",
                self.pool, self.particles
            )));
        }
        check_positive("pool burn-in", self.pool_burn_in)?;
        check_positive("pool refresh", self.pool_refresh)?;
        Ok(())
    }

    /// Number of sample steps L of the window (made even for Simpson's rule).
    pub fn lags(&self) -> usize {
        let l = (self.time / self.step).round() as usize;
        l + l % 2
    }
}

/// Two-sided Richardson combination of four branch means at amplitudes +a, -a, +2a, -2a:
/// `R(x) = (o(+x) - o(-x))/(k x)` cancels every even order of o in the amplitude, and
/// `(4 R(a) - R(2 a))/3` the a^2 term of the odd part, so for o(x) = sum_j c_j x^j the result is
/// 2 c_1/k - 8 c_5 a^4/k + O(a^6). Returns (extrapolated, R(a), R(2 a)).
pub fn combine(o: [f64; 4], a: f64, k: f64) -> (f64, f64, f64) {
    let r1 = (o[0] - o[1]) / (k * a);
    let r2 = (o[2] - o[3]) / (2.0 * k * a);
    ((4.0 * r1 - r2) / 3.0, r1, r2)
}

/// The map of quantity q (0 eta, 1 kappa, 2 mu) applied to one velocity with amplitude a (the
/// z axis is the last component; the shear map acts on components 0 and 1).
#[inline]
fn map_velocity<const D: usize>(q: usize, a: f64, c: &mut [f64; D]) {
    let z = D - 1;
    let df = D as f64;
    let c2: f64 = c.iter().map(|x| x * x).sum();
    match q {
        0 => {
            let (x, y) = (c[0], c[1]);
            c[0] = x + a * y;
            c[1] = y + a * x;
        }
        1 => {
            let aa = (df - 2.0) / (df - 1.0);
            let bb = 2.0 / (df - 1.0);
            let cz = c[z];
            for k in 0..D {
                c[k] += a * aa * cz * c[k];
            }
            c[z] += a * 0.5 * bb * c2;
        }
        _ => {
            let cz = c[z];
            for k in 0..D {
                c[k] -= a * cz * c[k];
            }
        }
    }
}

/// det(I + a grad u) of the map of quantity q at velocity c (the Jacobian determinant of the
/// velocity map; the map is locally invertible and orientation-preserving there iff it is > 0).
pub fn map_jacobian(d: usize, q: usize, a: f64, c: &[f64]) -> f64 {
    let z = d - 1;
    let df = d as f64;
    // J = I + a M, M_ij = du_i/dc_j
    let mut m = [[0.0; 3]; 3];
    match q {
        0 => {
            m[0][1] = 1.0;
            m[1][0] = 1.0;
        }
        1 => {
            let aa = (df - 2.0) / (df - 1.0);
            let bb = 2.0 / (df - 1.0);
            for i in 0..d {
                m[i][i] += aa * c[z];
                m[i][z] += aa * c[i];
                m[z][i] += bb * c[i];
            }
        }
        _ => {
            for i in 0..d {
                m[i][i] -= c[z];
                m[i][z] -= c[i];
            }
        }
    }
    let mut j = [[0.0; 3]; 3];
    for i in 0..d {
        for k in 0..d {
            j[i][k] = a * m[i][k] + if i == k { 1.0 } else { 0.0 };
        }
    }
    if d == 2 {
        j[0][0] * j[1][1] - j[0][1] * j[1][0]
    } else {
        j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
            - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
            + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0])
    }
}

/// The positivity criterion of the perturbed distribution: the pushed-forward density
/// f(c') = chi(c)/det(I + a grad u(c)) is finite and positive, and the map does not fold
/// velocity space, iff the Jacobian determinant is positive at every velocity; it is checked
/// for the largest amplitude, a = +-2 eps, at every velocity of `v` (the pool). For the l = 1
/// maps det is about 1 - 4 eps |c| at the fastest particle (mu: (1 - a c_z)^(d-1) (1 - 2 a c_z)),
/// so eps must stay below about 1/(4 c_max).
pub fn check_maps<const D: usize>(v: &[Vec<f64>; D], eps: f64) -> Result<()> {
    check_maps_where(v, eps, [true; 3])
}

/// [`check_maps`] for the maps of the quantities `[eta, kappa, mu]` marked in `needed` only:
/// the maps of a coefficient that does not exist (kappa*, mu* of the Maxwell model below
/// alpha_c) are run but not used, so their folding is harmless.
pub fn check_maps_where<const D: usize>(
    v: &[Vec<f64>; D],
    eps: f64,
    needed: [bool; 3],
) -> Result<()> {
    let n = v[0].len();
    for q in (0..3).filter(|&q| needed[q]) {
        let aq = amplitude_of(q, eps);
        for &a in &[2.0 * aq, -2.0 * aq] {
            for i in 0..n {
                let c: Vec<f64> = (0..D).map(|k| v[k][i]).collect();
                let j = map_jacobian(D, q, a, &c);
                if j.is_nan() || j <= 0.0 {
                    let speed = c.iter().map(|x| x * x).sum::<f64>().sqrt();
                    return Err(SonineError::InvalidParameter(format!(
                        "the map amplitude eps = {eps} is too large: the {} map at amplitude {a} folds velocity space at a pool velocity of speed {speed:.3} (Jacobian {j:.3} <= 0; the perturbed distribution must stay positive, which needs det(I + 2 eps grad u) > 0 at every pool velocity, about eps < 1/(4 c_max) for the l = 1 maps)",
                        QUANTITIES[q]
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The maps whose coefficient exists, `[eta, kappa, mu]`: all three for hard spheres; for the
/// Maxwell model kappa*, mu* only above alpha_c ([`crate::references::maxwell::critical_alpha`]).
fn needed_maps(cfg: &ResponseConfig) -> [bool; 3] {
    match cfg.model {
        Kernel::HardSpheres => [true; 3],
        Kernel::Maxwell => {
            let exists = crate::references::maxwell::maxwell(cfg.d, cfg.alpha)
                .map(|m| m.kappa_star.is_some())
                .unwrap_or(true);
            [true, exists, exists]
        }
    }
}

/// Moments of the pool (the simulated cooling state the initial states are drawn from): a2, a3
/// in the Boltzmann limit ([`boltzmann_limit`]), zeta0 and nu (units v0/l), one value per epoch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoolMoments {
    /// Kurtosis a2.
    pub a2: Statistic,
    /// Sixth-moment coefficient a3.
    pub a3: Statistic,
    /// Cooling rate zeta0 (units v0/l).
    pub zeta0: Statistic,
    /// Collision frequency per particle nu (units v0/l).
    pub nu: Statistic,
    /// Epochs (pool states the replicas were drawn from).
    pub epochs: usize,
    /// Largest speed |c| met in the pool (the map criterion's c_max).
    pub max_speed: f64,
}

/// The drawn initial states before the maps: the equal-time sum
/// `(1/n) sum_ij a(c_i) a(c_j)` split into its self part (i = j) and distinct part (i != j),
/// for a = c_k c_l (shear, averaged over k < l) and a = Sigma_k (heat flux, averaged over k),
/// one value per replica. For a
/// molecularly chaotic state the distinct part is O(1/n) (zero within its bar); for the
/// n-particle cooling state it is the O(1) static correlation of the Green-Kubo scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InitialState {
    /// Self part of the shear sum, <(c_x c_y)^2>.
    pub shear_self: Statistic,
    /// Distinct part of the shear sum.
    pub shear_distinct: Statistic,
    /// Self part of the heat-flux sum, <Sigma_z^2>.
    pub heat_self: Statistic,
    /// Distinct part of the heat-flux sum.
    pub heat_distinct: Statistic,
    /// a2 of the drawn states (after rescaling).
    pub a2: Statistic,
}

/// Per-replica data kept for the analysis: for each quantity the curves R(eps, s), R(2 eps, s)
/// ([`combine`]), and the s = 0 identity residuals of the replica's own drawn state.
#[derive(Clone, Debug, PartialEq)]
struct ReplicaCurves {
    r1: [Vec<f64>; 3],
    r2: [Vec<f64>; 3],
    /// (shear self, shear distinct, heat self, heat distinct, a2)
    initial: [f64; 5],
    accepted: u64,
    candidates: u64,
    fold: Option<String>,
}

/// A response run: the pool's moments, the extrapolated curves with replica bars, the drawn
/// states' chaos check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResponseRun {
    /// The parameters.
    pub config: ResponseConfig,
    /// The pool's moments.
    pub pool: PoolMoments,
    /// Sample times s_k = k step (units l/v0).
    pub s: Vec<f64>,
    /// F(s) (shear, the eta map's response / (4 eps), extrapolated in eps).
    pub shear: Vec<Statistic>,
    /// K3(s) (heat flux, kappa map).
    pub heat: Vec<Statistic>,
    /// K1(s) (heat flux, mu map).
    pub heat_mu: Vec<Statistic>,
    /// Running eta~(s)/eta~0 = int_0^s e^(-zeta0 s'/2) F ds'/eta~0.
    pub eta_curve: Vec<Statistic>,
    /// Running kappa~(s)/kappa~0 = (1/2) int_0^s e^(zeta0 s'/2) K3 ds'/kappa~0.
    pub kappa_curve: Vec<Statistic>,
    /// Running mu~(s)/kappa~0 = int_0^s (K1 + e^(zeta0 s'/2) K3) ds'/kappa~0.
    pub mu_curve: Vec<Statistic>,
    /// The drawn states before the maps.
    pub initial: InitialState,
    /// Collisions accepted (all branches, pool included).
    pub accepted: u64,
    /// Candidates drawn (each candidate serves all 12 branches of a replica).
    pub candidates: u64,
    #[serde(skip)]
    replicas: Vec<ReplicaCurves>,
}

/// The pool: an HCS cell of P particles, its epochs' velocity snapshots and moments.
struct Pool<const D: usize> {
    cell: Cell<D>,
    per: u64,
    moments: Vec<[f64; 4]>,
    accepted: u64,
    max_speed: f64,
}

impl<const D: usize> Pool<D> {
    fn new(cfg: &ResponseConfig, rng: Stream) -> Self {
        let p = cfg.pool;
        let per = ((p as f64 / 2.0).round() as u64).max(1); // one collision per particle
        let interaction = cfg.model.interaction(D).unwrap_or_default();
        let mut pool = Pool {
            cell: Cell::<D>::new(p, rng, false).with_interaction(interaction),
            per,
            moments: Vec::new(),
            accepted: 0,
            max_speed: 0.0,
        };
        pool.advance(cfg.pool_burn_in, cfg.alpha, false);
        pool
    }

    /// `c` collisions per particle, rescaled after each; the moments of the second half are kept
    /// as one epoch's when `record`.
    fn advance(&mut self, c: f64, alpha: f64, record: bool) {
        let steps = (c.round() as usize).max(2);
        let n = self.cell.v[0].len();
        let mut m = [0.0; 4];
        let mut k = 0.0;
        for t in 0..steps {
            let iv = self.cell.interval_sequential(self.per, alpha, 1.0);
            self.accepted += iv.accepted;
            let (a2, a3) = self.cell.rescale(None, 1.0);
            let (nu, zeta0) = iv.rates(n, D);
            if 2 * t >= steps {
                let (a2, a3) = boltzmann_limit(D, n, a2, a3);
                for (x, y) in m.iter_mut().zip([a2, a3, zeta0, nu]) {
                    *x += y;
                }
                k += 1.0;
            }
        }
        if record {
            self.moments.push(m.map(|x| x / k));
        }
        for i in 0..n {
            let c2: f64 = (0..D).map(|q| self.cell.v[q][i].powi(2)).sum();
            self.max_speed = self.max_speed.max(c2.sqrt());
        }
    }
}

/// Energy sum c^2 of branch b about its mean velocity (flat layout as [`rescale_branch`]).
fn branch_energy<const D: usize>(v: &[f64], n: usize, nb: usize, b: usize) -> f64 {
    let mut m = [0.0; D];
    let mut e = 0.0;
    for i in 0..n {
        let o = (i * nb + b) * D;
        for k in 0..D {
            m[k] += v[o + k];
            e += v[o + k] * v[o + k];
        }
    }
    e - m.iter().map(|x| x * x).sum::<f64>() / n as f64
}

/// Remove the mean velocity, then rescale to <c^2> = d/2 (flat layout, particle-major: the
/// velocity of particle i in branch b is `v[(i * nb + b) * D..][..D]`).
fn rescale_branch<const D: usize>(v: &mut [f64], n: usize, nb: usize, b: usize) -> f64 {
    let mut m = [0.0; D];
    for i in 0..n {
        let o = (i * nb + b) * D;
        for k in 0..D {
            m[k] += v[o + k];
        }
    }
    for k in 0..D {
        m[k] /= n as f64;
    }
    let mut e = 0.0;
    for i in 0..n {
        let o = (i * nb + b) * D;
        for k in 0..D {
            v[o + k] -= m[k];
            e += v[o + k] * v[o + k];
        }
    }
    let lam = (D as f64 * n as f64 / (2.0 * e)).sqrt();
    let mut vmax2: f64 = 0.0;
    for i in 0..n {
        let o = (i * nb + b) * D;
        let mut c2 = 0.0;
        for k in 0..D {
            v[o + k] *= lam;
            c2 += v[o + k] * v[o + k];
        }
        vmax2 = vmax2.max(c2);
    }
    vmax2
}

/// The recorded observable of branch b: <c_x c_y> (eta branches) or <Sigma_z> (l = 1).
fn observe_branch<const D: usize>(v: &[f64], n: usize, nb: usize, b: usize, q: usize) -> f64 {
    let h = (D as f64 + 2.0) / 2.0;
    let mut s = 0.0;
    for i in 0..n {
        let o = (i * nb + b) * D;
        let c = &v[o..o + D];
        if q == 0 {
            s += c[0] * c[1];
        } else {
            let c2: f64 = c.iter().map(|x| x * x).sum();
            s += c[D - 1] * (c2 - h);
        }
    }
    s / n as f64
}

const NB: usize = 12;

/// The equal-time sums of a state (flat layout, zero momentum, <c^2> = d/2): self part
/// `(1/n) sum_i a_i^2` and distinct part `(1/n) sum_(i != j) a_i a_j`, averaged over the
/// off-diagonal shear components a = c_k c_l (k < l) and over the heat-flux components
/// a = Sigma_k, and a2; returns (shear self, shear distinct, heat self, heat distinct, a2).
fn equal_time_sums<const D: usize>(b0: &[f64], n: usize) -> [f64; 5] {
    let df = D as f64;
    let h = (df + 2.0) / 2.0;
    let pairs: &[(usize, usize)] = if D == 3 {
        &[(0, 1), (0, 2), (1, 2)]
    } else {
        &[(0, 1)]
    };
    let (mut ss, mut sa) = ([0.0; 3], [0.0; 3]);
    let (mut hs, mut ha) = ([0.0; 3], [0.0; 3]);
    let mut c4 = 0.0;
    for i in 0..n {
        let c = &b0[i * D..(i + 1) * D];
        let c2: f64 = c.iter().map(|x| x * x).sum();
        for (p, &(k, l)) in pairs.iter().enumerate() {
            let a = c[k] * c[l];
            ss[p] += a * a;
            sa[p] += a;
        }
        for k in 0..D {
            let sz = c[k] * (c2 - h);
            hs[k] += sz * sz;
            ha[k] += sz;
        }
        c4 += c2 * c2;
    }
    let nf = n as f64;
    let np = pairs.len() as f64;
    let sum = |x: &[f64]| x.iter().sum::<f64>();
    let dist = |s2: &[f64], s1: &[f64]| s1.iter().zip(s2).map(|(a, b)| a * a - b).sum::<f64>();
    [
        sum(&ss[..pairs.len()]) / (nf * np),
        dist(&ss[..pairs.len()], &sa[..pairs.len()]) / (nf * np),
        sum(&hs[..D]) / (nf * df),
        dist(&hs[..D], &ha[..D]) / (nf * df),
        df * (c4 / nf) / ((df + 2.0) * (df / 2.0).powi(2)) - 1.0,
    ]
}

/// The chaos check without the dynamics: `draws` states drawn as in [`run`] (n distinct members
/// of the pool per draw, a pool epoch after every floor(P/n) draws), their equal-time sums
/// ([`InitialState`]). With `cfg.pool == cfg.particles` every draw is the whole pool, i.e. the
/// n-particle cooling state itself (the control: its distinct part is the static pair
/// correlation of the Green-Kubo scene).
pub fn chaos_check(cfg: &ResponseConfig, draws: usize) -> Result<InitialState> {
    cfg.validate()?;
    if cfg.d == 3 {
        chaos_d::<3>(cfg, draws)
    } else {
        chaos_d::<2>(cfg, draws)
    }
}

fn chaos_d<const D: usize>(cfg: &ResponseConfig, draws: usize) -> Result<InitialState> {
    let n = cfg.particles;
    let mut rngs = streams(cfg.seed, 2);
    let mut pool = Pool::<D>::new(cfg, rngs.remove(0));
    let mut rng = rngs.remove(0);
    let per_epoch = (cfg.pool / n).max(1);
    let mut rows = Vec::with_capacity(draws);
    while rows.len() < draws {
        pool.advance(cfg.pool_refresh, cfg.alpha, true);
        let order = permutation(cfg.pool, &mut rng);
        for r in 0..per_epoch.min(draws - rows.len()) {
            let mut b = draw::<D>(&pool, &order[r * n..(r + 1) * n]);
            rescale_branch::<D>(&mut b, n, 1, 0);
            rows.push(equal_time_sums::<D>(&b, n));
        }
    }
    let col = |j: usize| epoch_mean_err(&rows.iter().map(|r| r[j]).collect::<Vec<_>>(), per_epoch);
    Ok(InitialState {
        shear_self: col(0),
        shear_distinct: col(1),
        heat_self: col(2),
        heat_distinct: col(3),
        a2: col(4),
    })
}

/// Mean and standard error of per-draw values with the draws of one pool epoch (consecutive
/// blocks of `per_epoch`) as one sample: draws of an epoch share the pool's state, so a quadratic
/// statistic (the distinct part) is correlated within an epoch. Falls back to the per-draw
/// standard error with fewer than 2 epochs.
fn epoch_mean_err(x: &[f64], per_epoch: usize) -> Statistic {
    let blocks: Vec<f64> = x
        .chunks(per_epoch.max(1))
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    if blocks.len() < 2 {
        return mean_err(x);
    }
    // weighted by block size (the last block may be short): the value is the mean of all draws
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let e = mean_err(&blocks).error;
    Statistic { value: m, error: e }
}

/// A uniformly random permutation of 0..p (Fisher-Yates).
fn permutation(p: usize, rng: &mut Stream) -> Vec<usize> {
    let mut order: Vec<usize> = (0..p).collect();
    for k in (1..p).rev() {
        let r = rng.index(k + 1);
        order.swap(k, r);
    }
    order
}

/// The velocities of the pool members `members`, flat particle-major.
fn draw<const D: usize>(pool: &Pool<D>, members: &[usize]) -> Vec<f64> {
    let mut b = vec![0.0; members.len() * D];
    for (i, &p) in members.iter().enumerate() {
        for k in 0..D {
            b[i * D + k] = pool.cell.v[k][p];
        }
    }
    b
}

/// One replica: n distinct members of the pool snapshot, 12 branches in lock-step.
fn run_replica<const D: usize>(
    cfg: &ResponseConfig,
    base: &[f64],
    mut rng: Stream,
    lags: usize,
) -> ReplicaCurves {
    let n = cfg.particles;
    let df = D as f64;
    // the drawn state: zero momentum, <c^2> = d/2
    let mut b0 = base.to_vec();
    rescale_branch::<D>(&mut b0, n, 1, 0);
    let initial = equal_time_sums::<D>(&b0, n);
    let nf = n as f64;
    let amps = |q: usize| {
        let a = amplitude_of(q, cfg.amplitude);
        [a, -a, 2.0 * a, -2.0 * a]
    };
    let mut fold = None;
    let needed = needed_maps(cfg);
    let mut v = vec![0.0; n * NB * D];
    for i in 0..n {
        let c0: [f64; D] = std::array::from_fn(|k| b0[i * D + k]);
        for q in 0..3 {
            for (m, &a) in amps(q).iter().enumerate() {
                let jac = map_jacobian(D, q, a, &c0);
                if fold.is_none() && needed[q] && (jac.is_nan() || jac <= 0.0) {
                    let speed = c0.iter().map(|x| x * x).sum::<f64>().sqrt();
                    fold = Some(format!(
                        "the map amplitude eps = {} is too large: the {} map at amplitude {a} folds velocity space at a drawn velocity of speed {speed:.3} (the perturbed distribution must stay positive: det(I + 2 eps grad u) > 0, about eps < 1/(4 |c|) = {:.3} here)",
                        cfg.amplitude,
                        QUANTITIES[q],
                        0.25 / speed
                    ));
                }
                let mut c = c0;
                map_velocity::<D>(q, a, &mut c);
                let o = (i * NB + q * 4 + m) * D;
                v[o..o + D].copy_from_slice(&c);
            }
        }
    }
    // the shear maps heat the gas by a relative a^2 <c_x^2 + c_y^2>/<c^2> at second order;
    // the scaled frame turns that into a factor 1/lambda^2 on the quadratic observable c_x c_y,
    // lambda^2 = E_mapped/E_drawn: undone exactly here (the rest of the O(a^2) is extrapolated)
    let mut heat = [1.0f64; NB];
    let e_base = df * nf / 2.0;
    for b in 0..4 {
        heat[b] = branch_energy::<D>(&v, n, NB, b) / e_base;
    }
    let mut vmax2 = 0.0f64;
    for b in 0..NB {
        vmax2 = vmax2.max(rescale_branch::<D>(&mut v, n, NB, b));
    }
    let mut obs = vec![[0.0; NB]; lags + 1];
    for b in 0..NB {
        obs[0][b] = heat[b] * observe_branch::<D>(&v, n, NB, b, b / 4);
    }
    let beta = crate::model::beta(cfg.alpha);
    let coef = 0.5 * (1.0 - cfg.alpha * cfg.alpha);
    let sphere = if D == 3 {
        4.0 * std::f64::consts::PI
    } else {
        std::f64::consts::TAU
    };
    let e0 = df * nf / 2.0;
    let (mut accepted, mut candidates) = (0u64, 0u64);
    if let Interaction::Maxwell { nu } = cfg.model.interaction(D).unwrap_or_default() {
        // the Maxwell model: in scaled time every pair collides at the rate nu_s/(n - 1)
        // (nu_s per particle), whatever its g, so all branches share one candidate stream at
        // the rate n nu_s/2 and every candidate collides in every branch with the same uniform s
        let rate = 0.5 * nf * nu;
        for k in 1..=lags {
            let mut elapsed = 0.0;
            loop {
                elapsed += -(1.0 - rng.uniform()).ln() / rate;
                if elapsed >= cfg.step {
                    break;
                }
                candidates += 1;
                let (i, j) = super::pair::pick(0, n, &mut rng);
                let s = super::pair::uniform_direction::<D>(&mut rng);
                let (oi, oj) = (i * NB * D, j * NB * D);
                for b in 0..NB {
                    let (pi, pj) = (oi + b * D, oj + b * D);
                    let mut gs = 0.0;
                    for q in 0..D {
                        gs += (v[pi + q] - v[pj + q]) * s[q];
                    }
                    for q in 0..D {
                        let dv = beta * gs * s[q];
                        v[pi + q] -= dv;
                        v[pj + q] += dv;
                    }
                }
                accepted += NB as u64;
            }
            for b in 0..NB {
                rescale_branch::<D>(&mut v, n, NB, b);
                obs[k][b] = heat[b] * observe_branch::<D>(&v, n, NB, b, b / 4);
            }
        }
        return ReplicaCurves::new(&obs, cfg, initial, accepted, candidates, fold);
    }
    for k in 1..=lags {
        // every branch starts the interval at <c^2> = d/2: physical velocities = scaled ones
        let mut gmax = 2.0 * vmax2.sqrt();
        let mut energy = [e0; NB];
        let mut root = [1.0f64; NB];
        let mut root_sum = NB as f64;
        let mut elapsed = 0.0;
        loop {
            let rate = nf * sphere * gmax / 4.0;
            let dt = -(1.0 - rng.uniform()).ln() / rate;
            elapsed += dt * root_sum / NB as f64;
            if elapsed >= cfg.step {
                break;
            }
            candidates += 1;
            let (i, j) = super::pair::pick(0, n, &mut rng);
            // the same draws as before the function was shared (bit-identical streams)
            let s = super::pair::uniform_direction::<D>(&mut rng);
            let u = rng.uniform() * gmax;
            let (oi, oj) = (i * NB * D, j * NB * D);
            for b in 0..NB {
                let (pi, pj) = (oi + b * D, oj + b * D);
                let mut gs = 0.0;
                for q in 0..D {
                    gs += (v[pi + q] - v[pj + q]) * s[q];
                }
                if gs.abs() <= u {
                    continue;
                }
                accepted += 1;
                let (mut s1, mut s2) = (0.0, 0.0);
                for q in 0..D {
                    let dv = beta * gs * s[q];
                    v[pi + q] -= dv;
                    v[pj + q] += dv;
                    s1 += v[pi + q] * v[pi + q];
                    s2 += v[pj + q] * v[pj + q];
                }
                energy[b] -= coef * gs * gs;
                let r = (energy[b] / e0).sqrt();
                root_sum += r - root[b];
                root[b] = r;
                let sp = s1.max(s2);
                if sp > vmax2 {
                    vmax2 = sp;
                    gmax = 2.0 * vmax2.sqrt();
                }
            }
        }
        vmax2 = 0.0;
        for b in 0..NB {
            vmax2 = vmax2.max(rescale_branch::<D>(&mut v, n, NB, b));
            obs[k][b] = heat[b] * observe_branch::<D>(&v, n, NB, b, b / 4);
        }
    }
    ReplicaCurves::new(&obs, cfg, initial, accepted, candidates, fold)
}

impl ReplicaCurves {
    /// R(eps, s), R(2 eps, s) of every quantity from the branch observables ([`combine`]).
    fn new(
        obs: &[[f64; NB]],
        cfg: &ResponseConfig,
        initial: [f64; 5],
        accepted: u64,
        candidates: u64,
        fold: Option<String>,
    ) -> Self {
        let lags = obs.len();
        let mut r1: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(lags));
        let mut r2: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(lags));
        for o in obs {
            for q in 0..3 {
                let kq = if q == 0 { 4.0 } else { 2.0 };
                let (_, x1, x2) = combine(
                    [o[4 * q], o[4 * q + 1], o[4 * q + 2], o[4 * q + 3]],
                    amplitude_of(q, cfg.amplitude),
                    kq,
                );
                r1[q].push(x1);
                r2[q].push(x2);
            }
        }
        ReplicaCurves {
            r1,
            r2,
            initial,
            accepted,
            candidates,
            fold,
        }
    }
}

/// Run the response simulation. `progress` is called with the number of replicas finished
/// (from any thread); the numbers do not depend on the thread count.
///
/// Errors: invalid parameters ([`ResponseConfig::validate`]); an amplitude that folds velocity
/// space at a pool or drawn velocity ([`check_maps`]).
pub fn run(cfg: &ResponseConfig, progress: &(dyn Fn(usize) + Sync)) -> Result<ResponseRun> {
    cfg.validate()?;
    if cfg.d == 3 {
        run_d::<3>(cfg, progress)
    } else {
        run_d::<2>(cfg, progress)
    }
}

fn run_d<const D: usize>(
    cfg: &ResponseConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<ResponseRun> {
    let n = cfg.particles;
    let lags = cfg.lags();
    // stream 0: the pool's collisions, stream 1: the draws from it, stream r + 2: replica r
    let mut rngs = streams(cfg.seed, cfg.replicas + 2);
    let mut pool = Pool::<D>::new(cfg, rngs.remove(0));
    let mut pool_rng = rngs.remove(0);
    check_maps_where::<D>(&pool.cell.v, cfg.amplitude, needed_maps(cfg))?;
    let per_epoch = (cfg.pool / n).max(1);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let mut reps: Vec<ReplicaCurves> = Vec::with_capacity(cfg.replicas);
    let mut start = 0;
    while start < cfg.replicas {
        let count = per_epoch.min(cfg.replicas - start);
        pool.advance(cfg.pool_refresh, cfg.alpha, true);
        // a random permutation of the pool: disjoint members for the epoch's replicas
        let order = permutation(cfg.pool, &mut pool_rng);
        let bases: Vec<Vec<f64>> = (0..count)
            .map(|r| draw::<D>(&pool, &order[r * n..(r + 1) * n]))
            .collect();
        let out: Vec<ReplicaCurves> = bases
            .par_iter()
            .zip(rngs[start..start + count].par_iter())
            .map(|(b, rng)| {
                let r = run_replica::<D>(cfg, b, rng.clone(), lags);
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(k);
                r
            })
            .collect();
        reps.extend(out);
        start += count;
    }
    if let Some(f) = reps.iter().find_map(|r| r.fold.clone()) {
        return Err(SonineError::InvalidParameter(f));
    }
    let col = |j: usize| -> Statistic {
        mean_err(&pool.moments.iter().map(|m| m[j]).collect::<Vec<_>>())
    };
    let moments = PoolMoments {
        a2: col(0),
        a3: col(1),
        zeta0: col(2),
        nu: col(3),
        epochs: pool.moments.len(),
        max_speed: pool.max_speed,
    };
    let ini = |j: usize| {
        epoch_mean_err(
            &reps.iter().map(|r| r.initial[j]).collect::<Vec<_>>(),
            per_epoch,
        )
    };
    let initial = InitialState {
        shear_self: ini(0),
        shear_distinct: ini(1),
        heat_self: ini(2),
        heat_distinct: ini(3),
        a2: ini(4),
    };
    let s: Vec<f64> = (0..=lags).map(|k| k as f64 * cfg.step).collect();
    let curves = Curves::of(&reps);
    let z = moments.zeta0.value;
    let (k0, e0) = (kappa_tilde_0(D)?, eta_tilde_0(D)?);
    let per_point = |f: &dyn Fn(&[Vec<f64>; 3]) -> Vec<f64>| -> Vec<Statistic> {
        let rows: Vec<Vec<f64>> = curves.ext.iter().map(f).collect();
        (0..=lags)
            .map(|k| mean_err(&rows.iter().map(|r| r[k]).collect::<Vec<_>>()))
            .collect()
    };
    let shear = per_point(&|c| c[0].clone());
    let heat = per_point(&|c| c[1].clone());
    let heat_mu = per_point(&|c| c[2].clone());
    let h = cfg.step;
    let running = |q: usize| per_point(&|c| running_integral(&integrand(q, c, &s, z, k0, e0), h));
    Ok(ResponseRun {
        config: cfg.clone(),
        pool: moments,
        eta_curve: running(0),
        kappa_curve: running(1),
        mu_curve: running(2),
        shear,
        heat,
        heat_mu,
        s,
        initial,
        accepted: reps.iter().map(|r| r.accepted).sum::<u64>() + pool.accepted,
        candidates: reps.iter().map(|r| r.candidates).sum(),
        replicas: reps,
    })
}

/// Per-replica curves: extrapolated, at eps, at 2 eps (each `[F, K3, K1]`).
struct Curves {
    ext: Vec<[Vec<f64>; 3]>,
    at1: Vec<[Vec<f64>; 3]>,
    at2: Vec<[Vec<f64>; 3]>,
}

impl Curves {
    fn of(reps: &[ReplicaCurves]) -> Self {
        let ext = reps
            .iter()
            .map(|r| {
                std::array::from_fn(|q| {
                    r.r1[q]
                        .iter()
                        .zip(&r.r2[q])
                        .map(|(a, b)| (4.0 * a - b) / 3.0)
                        .collect()
                })
            })
            .collect();
        Curves {
            ext,
            at1: reps.iter().map(|r| r.r1.clone()).collect(),
            at2: reps.iter().map(|r| r.r2.clone()).collect(),
        }
    }
}

/// The reduced integrand of quantity q on the lag grid from curves `[F, K3, K1]`:
/// eta e^(-zeta0 s/2) F/eta~0, kappa (1/2) e^(zeta0 s/2) K3/kappa~0,
/// mu (K1 + e^(zeta0 s/2) K3)/kappa~0.
fn integrand(q: usize, c: &[Vec<f64>; 3], s: &[f64], z: f64, k0: f64, e0: f64) -> Vec<f64> {
    s.iter()
        .enumerate()
        .map(|(k, &t)| match q {
            0 => (-0.5 * z * t).exp() * c[0][k] / e0,
            1 => 0.5 * (0.5 * z * t).exp() * c[1][k] / k0,
            _ => (c[2][k] + (0.5 * z * t).exp() * c[1][k]) / k0,
        })
        .collect()
}

/// One coefficient from the response: value at the full window with its parts, and the same at
/// shorter windows (the truncation study).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResponseValue {
    /// Window integral plus spectral tail, one standard error (replicas; zeta0's error
    /// propagated).
    pub estimate: Statistic,
    /// The printed total: the tail bound as truncation, the finite-size bound
    /// ([`FINITE_SIZE`]) and two standard errors.
    pub reported: Option<Measured>,
    /// Integral over the window (no tail).
    pub window: Statistic,
    /// Tail beyond the window at the spectral rate.
    pub tail: Statistic,
    /// The tail's bound (spectral curve's single-exponential tail against its plateau).
    pub tail_bound: f64,
    /// The window s_w of the reported value (units l/v0): among [`ResponseValue::windows`],
    /// the one with the smallest tail bound + 2 standard errors among those where the spectral
    /// curve's remainder is at most [`MAX_TAIL`] of its plateau (the full window when none is).
    pub s_w: f64,
    /// Finite-size bound C/n |value| ([`FINITE_SIZE`]).
    pub finite_size: f64,
    /// The same estimate (window integral + tail) at windows s_w = (2/8, 3/8, .., 1) s_max: the
    /// truncation bias shows as a trend beyond the bars.
    pub windows: Vec<WindowValue>,
    /// The estimate from R(eps) alone (no extrapolation).
    pub at_eps: Statistic,
    /// The estimate from R(2 eps) alone.
    pub at_2eps: Statistic,
    /// Relative a^2 coefficient c of value(a) = value (1 + c a^2), from the two amplitudes.
    pub eps2_coefficient: Statistic,
    /// Slowest decay rate of the integrand measured from the data ([`analyse`]), units v0/l.
    pub measured_rate: Option<MeasuredRate>,
    /// The spectral operator's rate used for the tail (units v0/l).
    pub spectral_rate: f64,
}

/// The estimate at one window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WindowValue {
    /// Window end s_w (units l/v0).
    pub s_w: f64,
    /// Window integral plus tail, one standard error.
    pub estimate: Statistic,
    /// The tail's bound at this window.
    pub tail_bound: f64,
}

/// A decay rate measured from the data: r = ln(I1/I2)/w with I1, I2 the integrals of the
/// integrand over two adjacent intervals of width w, [s1, s1 + w] and [s1 + w, s1 + 2 w], where
/// s1 + 2 w is the last sample before the mean integrand first falls below four bars; the bar is
/// the replica jackknife.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeasuredRate {
    /// Rate with one standard error (units v0/l).
    pub rate: Statistic,
    /// Start s1 of the fit range (units l/v0).
    pub from: f64,
    /// End s1 + 2 w of the fit range.
    pub to: f64,
}

/// The full operator at the default reference (the transport report's default study), for
/// comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FullOperatorValue {
    /// The value (None where the study withholds it).
    pub value: Option<f64>,
    /// Its printed total bar.
    pub error: Option<f64>,
    /// The verdict label.
    pub status: String,
}

/// The response held against the spectral operator and the closed forms, with its verdict.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResponseComparison {
    /// The simulation.
    pub run: ResponseRun,
    /// eta* by linear response.
    pub eta: ResponseValue,
    /// kappa* by linear response; None (JSON null) where it does not exist (the Maxwell model
    /// below alpha_c, reason in `maxwell.no_value_reason`).
    pub kappa: Option<ResponseValue>,
    /// mu* by linear response (None where it does not exist, as kappa).
    pub mu: Option<ResponseValue>,
    /// Extrapolated s = 0 values of F, K3, K1 against the exact identities
    /// (1/2, (d+2)(1/2 + a2), -(d+2)(1/2 + 3 a2/4), a2 of each replica's drawn state):
    /// (value, identity) with the difference's bar, replica by replica.
    pub identities: [Identity; 3],
    /// The spectral side around the pool's measured a2, a3, zeta0 (curves on the run's grid,
    /// tail rates, verdicts).
    pub spectral: Spectral,
    /// The full operator at the default reference `[eta, kappa, mu]` (None when not asked).
    pub full_default: Option<[FullOperatorValue; 3]>,
    /// Standard first Sonine.
    pub first_sonine: crate::references::SonineApprox,
    /// Modified first Sonine.
    pub modified_sonine: crate::references::SonineApprox,
    /// Flags on the simulation's numbers (empty when ok).
    pub verdict: SimulationCheck,
    /// Where the tails come from, stated with every result.
    pub tail_note: String,
    /// The inelastic Maxwell model's exact closed forms the run is held against (absent for
    /// hard spheres).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub maxwell: Option<crate::references::maxwell::MaxwellClosedForms>,
}

/// An s = 0 identity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Identity {
    /// Extrapolated curve at s = 0.
    pub value: Statistic,
    /// The exact value at each replica's drawn a2.
    pub exact: Statistic,
    /// value - exact, replica by replica.
    pub difference: Statistic,
}

/// Integral + tail of one replica's integrand on the window [0, s_(lw)]: the window integral
/// (Simpson) and the tail g(s_w)/r, with g(s_w) extrapolated from the window's last fifth at the
/// rate r. For mu the tail is that of K1/kappa~0 at the K1 rate plus that of e^(zeta0 s/2)
/// K3/kappa~0 at the kappa rate.
#[allow(clippy::too_many_arguments)]
fn value_at(
    q: usize,
    c: &[Vec<f64>; 3],
    s: &[f64],
    z: f64,
    k0: f64,
    e0: f64,
    lw: usize,
    rates: &TailRates,
) -> [f64; 2] {
    let h = s[1] - s[0];
    let g = integrand(q, c, s, z, k0, e0);
    let win = running_integral(&g[..=lw], h)[lw];
    let from = lw - lw / 5;
    let sw = s[lw];
    let tail_of = |g: &[f64], r: f64| {
        (from..=lw)
            .map(|k| g[k] * (-r * (sw - s[k])).exp())
            .sum::<f64>()
            / (lw - from + 1) as f64
            / r
    };
    let tail = match q {
        0 => tail_of(&g, rates.eta),
        1 => tail_of(&g, rates.kappa),
        _ => {
            let k1: Vec<f64> = c[2].iter().map(|x| x / k0).collect();
            let k3 = integrand(1, c, s, z, k0, e0)
                .iter()
                .map(|x| 2.0 * x)
                .collect::<Vec<_>>();
            tail_of(&k1, rates.mu_k1) + tail_of(&k3, rates.kappa)
        }
    };
    [win, tail]
}

/// The spectral curve's remainder beyond the window, |plateau - curve(s_w)|/|plateau| (infinite
/// without a plateau).
fn spectral_remainder(sp: &Spectral, q: usize, lw: usize) -> f64 {
    let c = match q {
        0 => &sp.curves.eta,
        1 => &sp.curves.kappa,
        _ => &sp.curves.mu,
    };
    let p = sp.plateaus[q];
    match c.as_ref().and_then(|c| c.get(lw)) {
        Some(&x) if p.is_finite() && p != 0.0 => ((p - x) / p).abs(),
        _ => f64::INFINITY,
    }
}

/// The tail bound at window index lw: the response's own tail estimator (the integrand of the
/// window's last fifth carried to s_w at the spectral rate, over the rate; [`value_at`]) applied
/// to the spectral curve (integrand from differences of the running curve on the grid: central
/// inside, the three-point one-sided rule at the end), against the spectral plateau. With the same
/// estimator on both sides the bound holds the estimator's bias from faster modes, not only the
/// single-exponential error at s_w. The maximum with the point estimate of
/// [`Spectral::tail_bounds`] is taken at the last point.
fn tail_bound_at(sp: &Spectral, q: usize, lw: usize, h: f64) -> f64 {
    let last = sp.curves.s.len() - 1;
    let get = |c: &Option<Vec<f64>>| c.clone().unwrap_or_default();
    let (ec, kc, mc) = (
        get(&sp.curves.eta),
        get(&sp.curves.kappa),
        get(&sp.curves.mu),
    );
    // the curves quantity q needs (eta: its own; kappa: kappa's; mu: mu's and kappa's)
    let short = |c: &[f64]| c.len() <= last;
    let missing = match q {
        0 => short(&ec),
        1 => short(&kc),
        _ => short(&mc) || short(&kc),
    };
    if missing || lw < 5 {
        return f64::NAN;
    }
    let slope = |c: &[f64], k: usize| {
        if k < last {
            (c[k + 1] - c[k - 1]) / (2.0 * h)
        } else {
            (3.0 * c[k] - 4.0 * c[k - 1] + c[k - 2]) / (2.0 * h)
        }
    };
    let s = &sp.curves.s;
    let from = lw - lw / 5;
    let sw = s[lw];
    let tail_of = |g: &dyn Fn(usize) -> f64, r: f64| {
        (from..=lw)
            .map(|k| g(k) * (-r * (sw - s[k])).exp())
            .sum::<f64>()
            / (lw - from + 1) as f64
            / r
    };
    let r = &sp.rates;
    let b = match q {
        0 => sp.plateaus[0] - ec[lw] - tail_of(&|k| slope(&ec, k), r.eta),
        1 => sp.plateaus[1] - kc[lw] - tail_of(&|k| slope(&kc, k), r.kappa),
        _ => {
            sp.plateaus[2]
                - mc[lw]
                - tail_of(&|k| slope(&mc, k) - 2.0 * slope(&kc, k), r.mu_k1)
                - tail_of(&|k| 2.0 * slope(&kc, k), r.kappa)
        }
    };
    if lw >= last {
        b.abs().max(sp.tail_bounds[q])
    } else {
        b.abs()
    }
}

/// The coefficients from a run with tails at the spectral rates of `sp` (the spectral side at
/// the pool's moments on the run's grid, [`spectral`]), the truncation study, the measured slow
/// rates, the s = 0 identities and the verdict. `full_default` is the full operator at the
/// default reference when computed ([`full_operator_default`]).
///
/// Errors: [`SonineError::NoCertifiedValue`] for a spectral rate that does not decay or a tail
/// bound that is not finite (never replaced by 0).
pub fn analyse(
    run: ResponseRun,
    sp: Spectral,
    full_default: Option<[FullOperatorValue; 3]>,
) -> Result<ResponseComparison> {
    let d = run.config.d;
    let alpha = run.config.alpha;
    let rates = sp.rates;
    let maxwell = match run.config.model {
        Kernel::Maxwell => Some(crate::references::maxwell::maxwell(d, alpha)?),
        Kernel::HardSpheres => None,
    };
    let exists = match &maxwell {
        Some(m) => [true, m.kappa_star.is_some(), m.mu_star.is_some()],
        None => [true; 3],
    };
    crate::dsmc::green_kubo::check_tails_where(&rates, &sp.tail_bounds, "response", exists)?;
    let k0 = kappa_tilde_0(d)?;
    let e0 = eta_tilde_0(d)?;
    let s = &run.s;
    let l = s.len() - 1;
    let h = run.config.step;
    let z = run.pool.zeta0.value;
    let ze = run.pool.zeta0.stderr().unwrap_or(0.0);
    let curves = Curves::of(&run.replicas);
    let n = run.config.particles as f64;
    let eps = run.config.amplitude;
    let mut verdict = SimulationCheck::new();
    // candidate windows: every eighth of the window from a quarter on, even sample counts
    let windows_idx: Vec<usize> = (2..=8)
        .map(|j| (j * l) / 8)
        .map(|x| (x + x % 2).min(l))
        .collect();
    let mut values = Vec::with_capacity(3);
    for q in 0..3 {
        if !exists[q] {
            values.push(None);
            continue;
        }
        let est =
            |set: &[[Vec<f64>; 3]], lw: usize, zz: f64| -> (Statistic, Statistic, Statistic) {
                let v: Vec<[f64; 2]> = set
                    .iter()
                    .map(|c| value_at(q, c, s, zz, k0, e0, lw, &rates))
                    .collect();
                (
                    mean_err(&v.iter().map(|x| x[0] + x[1]).collect::<Vec<_>>()),
                    mean_err(&v.iter().map(|x| x[0]).collect::<Vec<_>>()),
                    mean_err(&v.iter().map(|x| x[1]).collect::<Vec<_>>()),
                )
            };
        let windows: Vec<WindowValue> = windows_idx
            .iter()
            .map(|&lw| WindowValue {
                s_w: s[lw],
                estimate: est(&curves.ext, lw, z).0,
                tail_bound: tail_bound_at(&sp, q, lw, h),
            })
            .collect();
        // the reported window: the smallest total (tail bound + 2 standard errors) among those
        // where the spectral remainder is at most MAX_TAIL; the full window when none is
        let lw = windows_idx
            .iter()
            .zip(&windows)
            .filter(|(&lw, _)| spectral_remainder(&sp, q, lw) <= MAX_TAIL)
            .min_by(|a, b| {
                let tot = |w: &WindowValue| {
                    w.tail_bound + 2.0 * w.estimate.stderr().unwrap_or(f64::INFINITY)
                };
                tot(a.1).total_cmp(&tot(b.1))
            })
            .map_or(l, |(&lw, _)| lw);
        let (tot, win, tail) = est(&curves.ext, lw, z);
        let (tot_z, _, _) = est(&curves.ext, lw, z + ze);
        let dz = tot_z.value - tot.value;
        let stat = tot.stderr().map(|e| (e * e + dz * dz).sqrt());
        let estimate = Statistic {
            value: tot.value,
            error: stat.and_then(StdError::new),
        };
        let fs = FINITE_SIZE[q] / n * tot.value.abs();
        let tail_bound = tail_bound_at(&sp, q, lw, h);
        if !tail_bound.is_finite() {
            return Err(SonineError::NoCertifiedValue(format!(
                "the tail bound of {} at s_w = {} is not finite: the spectral curve has no plateau to bound the tail against",
                QUANTITIES[q], s[lw]
            )));
        }
        let reported = Measured::new(
            tot.value,
            Uncertainty {
                statistical: estimate.error,
                truncation: Bound::new(tail_bound),
                finite_size: Bound::new(fs),
                ..Default::default()
            },
        );
        let at_eps = est(&curves.at1, lw, z).0;
        let at_2eps = est(&curves.at2, lw, z).0;
        // value(a) = v (1 + c a^2): c = (v(eps) - v(2 eps))/(-3 eps^2 v), replica by replica
        let cdiff: Vec<f64> = curves
            .at1
            .iter()
            .zip(&curves.at2)
            .map(|(a, b)| {
                let x = value_at(q, a, s, z, k0, e0, lw, &rates);
                let y = value_at(q, b, s, z, k0, e0, lw, &rates);
                let aq = amplitude_of(q, eps);
                (x[0] + x[1] - y[0] - y[1]) / (-3.0 * aq * aq * tot.value)
            })
            .collect();
        let spectral_rate = [rates.eta, rates.kappa, rates.mu_k1][q];
        let measured_rate = if q < 2 {
            measure_rate(q, &curves.ext, s, z, k0, e0)
        } else {
            None
        };
        if let Some(m) = &measured_rate {
            // faster modes make the measured rate larger at moderate s; a measured rate below the
            // spectral one by more than 3 bars says the tail decays more slowly than assumed
            let e = m.rate.stderr().unwrap_or(f64::INFINITY);
            if m.rate.value + 3.0 * e < spectral_rate {
                verdict.flag(format!(
                    "{}: the decay rate measured from the data, {:.4} +- {:.4} over s = {:.2}..{:.2}, is more than 3 bars below the spectral tail rate {:.4}: the tail may decay more slowly than assumed",
                    QUANTITIES[q],
                    m.rate.value,
                    m.rate.stderr().unwrap_or(0.0),
                    m.from,
                    m.to,
                    spectral_rate
                ));
            }
        }
        verdict.require_bar(&format!("{}*", QUANTITIES[q]), &estimate);
        values.push(Some(ResponseValue {
            estimate,
            reported,
            window: win,
            tail,
            tail_bound,
            s_w: s[lw],
            finite_size: fs,
            windows,
            at_eps,
            at_2eps,
            eps2_coefficient: mean_err(&cdiff),
            measured_rate,
            spectral_rate,
        }));
    }
    // s = 0 identities, replica by replica at the drawn state's a2
    let df = d as f64;
    let exact = |q: usize, a2: f64| match q {
        0 => 0.5,
        1 => (df + 2.0) * (0.5 + a2),
        _ => -(df + 2.0) * (0.5 + 0.75 * a2),
    };
    let identities: [Identity; 3] = std::array::from_fn(|q| {
        let val: Vec<f64> = curves.ext.iter().map(|c| c[q][0]).collect();
        let ex: Vec<f64> = run
            .replicas
            .iter()
            .map(|r| exact(q, r.initial[4]))
            .collect();
        let diff: Vec<f64> = val.iter().zip(&ex).map(|(a, b)| a - b).collect();
        Identity {
            value: mean_err(&val),
            exact: mean_err(&ex),
            difference: mean_err(&diff),
        }
    });
    for (name, id) in ["F(0)", "K3(0)", "K1(0)"].iter().zip(&identities) {
        if id.difference.error.is_some() && !id.difference.covers(0.0, 3.0) {
            verdict.flag(format!(
                "{name} = {:.6} differs from its exact value {:.6} by more than 3 bars ({:.2e} +- {:.1e})",
                id.value.value,
                id.exact.value,
                id.difference.value,
                id.difference.stderr().unwrap_or(0.0)
            ));
        }
    }
    for (name, x) in [
        ("shear", &run.initial.shear_distinct),
        ("heat-flux", &run.initial.heat_distinct),
    ] {
        if x.error.is_some() && !x.covers(0.0, 3.0) {
            verdict.flag(format!(
                "the drawn initial states are not chaotic: the distinct part of the {name} sum is {:.2e} +- {:.1e}, more than 3 bars from 0",
                x.value,
                x.stderr().unwrap_or(0.0)
            ));
        }
    }
    for (name, x) in [("pool a2", &run.pool.a2), ("pool zeta0", &run.pool.zeta0)] {
        verdict.require_bar(name, x);
    }
    let mut it = values.into_iter();
    let (eta, kappa, mu) = (
        it.next()
            .flatten()
            .ok_or_else(|| SonineError::NoCertifiedValue("no eta*".into()))?,
        it.next().flatten(),
        it.next().flatten(),
    );
    Ok(ResponseComparison {
        eta,
        kappa,
        mu,
        identities,
        spectral: sp,
        full_default,
        first_sonine: crate::references::first_sonine(d, alpha)?,
        modified_sonine: crate::references::modified_sonine(d, alpha)?,
        verdict,
        tail_note: if maxwell.is_some() {
            super::green_kubo::MAXWELL_NOTE.to_string()
        } else {
            super::green_kubo::TAIL_NOTE.to_string()
        },
        maxwell,
        run,
    })
}

/// The slowest rate of the integrand of q (0 eta, 1 kappa) measured from the data
/// ([`MeasuredRate`]); None when the signal is below four bars before 4 samples.
fn measure_rate(
    q: usize,
    ext: &[[Vec<f64>; 3]],
    s: &[f64],
    z: f64,
    k0: f64,
    e0: f64,
) -> Option<MeasuredRate> {
    let g: Vec<Vec<f64>> = ext.iter().map(|c| integrand(q, c, s, z, k0, e0)).collect();
    let l = s.len() - 1;
    let mut end = 0;
    for k in 0..=l {
        let p = mean_err(&g.iter().map(|r| r[k]).collect::<Vec<_>>());
        match p.stderr() {
            Some(e) if p.value.abs() > 4.0 * e => end = k,
            _ => break,
        }
    }
    // two adjacent intervals of w samples ending at `end`, w even, starting at or after end/3
    let w = ((end - end / 3) / 2) & !1;
    if w < 2 {
        return None;
    }
    let (a, b, c) = (end - 2 * w, end - w, end);
    let h = s[1] - s[0];
    let part = |r: &[f64], i: usize, j: usize| running_integral(&r[i..=j], h)[j - i];
    let pairs: Vec<[f64; 2]> = g.iter().map(|r| [part(r, a, b), part(r, b, c)]).collect();
    let nr = pairs.len() as f64;
    let sum = pairs
        .iter()
        .fold([0.0, 0.0], |acc, p| [acc[0] + p[0], acc[1] + p[1]]);
    let width = s[b] - s[a];
    let rate = |x: [f64; 2]| (x[0] / x[1]).ln() / width;
    let full = rate(sum);
    let loo: Vec<f64> = pairs
        .iter()
        .map(|p| rate([sum[0] - p[0], sum[1] - p[1]]))
        .collect();
    let m = loo.iter().sum::<f64>() / nr;
    let var = (nr - 1.0) / nr * loo.iter().map(|x| (x - m).powi(2)).sum::<f64>();
    Some(MeasuredRate {
        rate: Statistic::new(full, var.sqrt()),
        from: s[a],
        to: s[c],
    })
}

/// The full operator at the default reference (the transport report's default request,
/// [`crate::report::TransportRequest::new`]), eta*, kappa*, mu*.
///
/// Errors: those of the transport report (invalid d, alpha; assembly).
pub fn full_operator_default(d: usize, alpha: f64) -> Result<[FullOperatorValue; 3]> {
    use crate::report::{transport_report, Cache, TransportRequest};
    use crate::transport::Quantity;
    let mut req = TransportRequest::new(d, vec![alpha]);
    req.cache = Cache::Memory;
    let rep = transport_report(&req, &|| {})?;
    let row = &rep.rows[0];
    let get = |q: Quantity| match row.coefficient(q) {
        Some(c) => FullOperatorValue {
            value: c.value,
            error: c.error,
            status: c.status.as_str().to_string(),
        },
        None => FullOperatorValue {
            value: None,
            error: None,
            status: "none".into(),
        },
    };
    Ok([get(Quantity::Eta), get(Quantity::Kappa), get(Quantity::Mu)])
}

/// Run, then compare: [`run`], the spectral side at the pool's moments on the run's grid
/// ([`spectral`]), the full operator at the default reference when `with_default`, and
/// [`analyse`].
pub fn measure(
    cfg: &ResponseConfig,
    with_default: bool,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<ResponseComparison> {
    let r = run(cfg, progress)?;
    if cfg.model == Kernel::Maxwell {
        // the exact single-exponential curves and rates; no hard-sphere operator
        let (sp, _) = super::green_kubo::spectral_maxwell(cfg.d, cfg.alpha, &r.s)?;
        return analyse(r, sp, None);
    }
    let sp = spectral(
        cfg.d,
        cfg.alpha,
        r.pool.a2.value,
        r.pool.a3.value,
        r.pool.zeta0.value,
        &r.s,
    )?;
    let full = if with_default {
        Some(full_operator_default(cfg.d, cfg.alpha)?)
    } else {
        None
    };
    analyse(r, sp, full)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The maps' first-order sources against their closed forms at a Maxwellian sample: the
    /// s = 0 identities F(0) = 1/2, K3(0) = (d+2)/2, K1(0) = -(d+2)/2 (a2 = 0) hold for the
    /// pushed-forward sample to O(eps^2), independently of the dynamics.
    #[test]
    fn maps_give_the_green_kubo_sources_at_s0() {
        let mut rng = streams(5, 1).pop().unwrap();
        let n = 200_000;
        let eps = 1e-3;
        for d in [2usize, 3] {
            let mut base = vec![0.0; n * d];
            for x in base.iter_mut() {
                *x = std::f64::consts::FRAC_1_SQRT_2 * rng.normal_pair().0;
            }
            let exact = [0.5, (d as f64 + 2.0) / 2.0, -(d as f64 + 2.0) / 2.0];
            for q in 0..3 {
                let mut o = [0.0; 4];
                for (m, a) in [eps, -eps, 2.0 * eps, -2.0 * eps].iter().enumerate() {
                    let mut v = base.clone();
                    for i in 0..n {
                        if d == 3 {
                            let mut c: [f64; 3] = std::array::from_fn(|k| v[i * 3 + k]);
                            map_velocity::<3>(q, *a, &mut c);
                            v[i * 3..i * 3 + 3].copy_from_slice(&c);
                        } else {
                            let mut c: [f64; 2] = std::array::from_fn(|k| v[i * 2 + k]);
                            map_velocity::<2>(q, *a, &mut c);
                            v[i * 2..i * 2 + 2].copy_from_slice(&c);
                        }
                    }
                    if d == 3 {
                        rescale_branch::<3>(&mut v, n, 1, 0);
                        o[m] = observe_branch::<3>(&v, n, 1, 0, q);
                    } else {
                        rescale_branch::<2>(&mut v, n, 1, 0);
                        o[m] = observe_branch::<2>(&v, n, 1, 0, q);
                    }
                }
                let (ext, _, _) = combine(o, eps, if q == 0 { 4.0 } else { 2.0 });
                // sampling error of the moments of 2e5 Gaussian velocities: a few 1e-3 relative
                assert!(
                    (ext - exact[q]).abs() < 0.02 * exact[q].abs(),
                    "d = {d}, {}: {ext} vs {}",
                    QUANTITIES[q],
                    exact[q]
                );
            }
        }
    }

    #[test]
    fn jacobians_match_the_closed_forms() {
        // mu: (1 - a c_z)^(d-1) (1 - 2 a c_z); shear: 1 - a^2
        let c = [0.3f64, -0.7, 1.9];
        let a = 0.11f64;
        let mu = (1.0 - a * c[2]).powi(2) * (1.0 - 2.0 * a * c[2]);
        assert!((map_jacobian(3, 2, a, &c) - mu).abs() < 1e-14);
        assert!((map_jacobian(3, 0, a, &c) - (1.0 - a * a)).abs() < 1e-14);
        let c2 = [0.3f64, 1.9];
        let mu2 = (1.0 - a * c2[1]) * (1.0 - 2.0 * a * c2[1]);
        assert!((map_jacobian(2, 2, a, &c2) - mu2).abs() < 1e-14);
        // kappa at d = 3, c along z: u = (A + B/2) c_z^2 e_z = c_z^2 e_z, J = (1 + A a c_z)^2 (1 + 2 a c_z)
        let cz = [0.0, 0.0, 1.3];
        let aa = 0.5;
        let want = (1.0 + aa * a * 1.3f64).powi(2) * (1.0 + 2.0 * a * 1.3);
        assert!((map_jacobian(3, 1, a, &cz) - want).abs() < 1e-13);
    }
}
