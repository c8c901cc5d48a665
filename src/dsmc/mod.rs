//! Direct Simulation Monte Carlo (DSMC) of a dilute gas of inelastic hard spheres (d = 3) or
//! disks (d = 2): an independent particle check of the spectral solver (see `docs/dsmc.md`).
//!
//! Two scenes share this module's pieces:
//! - [`hcs`]: the homogeneous cooling state, velocities only, sequential pair selection (a thinned
//!   Poisson process of the N-particle Boltzmann master equation, no time step);
//! - [`vibrated`]: the open gas under gravity heated by a bottom wall (the system of section 5
//!   of Brey & Ruiz-Montero, "Heat flux in a granular gas"), collisions inside cells in z.
//!
//! Collisions (both scenes, one kernel: [`pair`]). A pair with relative velocity g = v1 - v2
//! collides at the rate sigma^(d-1) int ds Theta(s.g)(s.g) = sigma^(d-1) b_d |g| per unit
//! density (b_3 = pi, b_2 = 2). It is sampled with the acceptance majorant g_max >= max |g|: a
//! candidate pair is accepted with probability |g|/g_max, and the unit vector s of the accepted
//! collision is then drawn from its conditional density prop. to |s.g| ([`pair::scatter`]).
//! This is the same process as "candidate pair plus uniform s accepted with |g.s|/g_max": only
//! the candidate rate differs by the constant <|s.g|>/|g|. The post-collision velocities are
//! v1' = v1 - beta (s.g) s, v2' = v2 + beta (s.g) s, beta = (1 + alpha)/2, and the kinetic
//! energy drops by (1 - alpha^2) m (s.g)^2 / 4.
//!
//! The inelastic Maxwell model (`--model maxwell` of the HCS, Green-Kubo and response scenes,
//! not the vibrated gas): every candidate pair collides, s uniform, nu_s collisions per particle
//! and unit scaled time ([`pair::collide_maxwell`]; docs/dsmc.md, "The inelastic Maxwell model
//! in DSMC").
//!
//! Random streams: one `Xoshiro256PlusPlus` seeded with `seed_from_u64(seed)`, advanced by
//! `jump()` (2^128 steps) between independent cells or replicas ([`streams`]). Every cell is
//! simulated serially with its own stream and results are combined in cell order, so the
//! numbers do not depend on the number of threads.
//!
//! Error bars ([`stats`]): block averages of the time series with the block length set to ten
//! integrated autocorrelation times, and, as an independent check, the spread between
//! independent cells or replicas. Every value with a bar is a [`crate::uncertainty::Statistic`]
//! (one standard error); each run carries a [`stats::Verdict`] that lists any statistic
//! reported without its bar.

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

pub mod green_kubo;
pub mod hcs;
pub mod pair;
pub mod response;
pub mod stats;
pub mod vibrated;

use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Hemisphere integral B3_d = int ds Theta(s.g)(s.g)^3/|g|^3: pi/2 (d = 3), 4/3 (d = 2).
/// With it the cooling rate of any isotropic distribution is
/// zeta0 = (1 - alpha^2) B3_d <|c1 - c2|^3> / (2d) (scaled units v0/l).
pub fn b3_d(d: usize) -> f64 {
    if d == 3 {
        std::f64::consts::FRAC_PI_2
    } else {
        4.0 / 3.0
    }
}

/// `k` independent random streams from one seed: stream 0 is `seed_from_u64(seed)`, stream
/// `i + 1` is stream `i` advanced by `jump()` (2^128 draws), so streams never overlap.
pub fn streams(seed: u64, k: usize) -> Vec<Stream> {
    let mut r = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut out = Vec::with_capacity(k);
    for _ in 0..k {
        out.push(Stream(r.clone()));
        r.jump();
    }
    out
}

/// A random stream (Xoshiro256++) with the few draws the simulations need.
#[derive(Clone, Debug)]
pub struct Stream(Xoshiro256PlusPlus);

impl Stream {
    /// Uniform in [0, 1) with 53 random bits.
    #[inline(always)]
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Uniform index in 0..n (multiply-shift; bias below n / 2^64).
    #[inline(always)]
    pub fn index(&mut self, n: usize) -> usize {
        ((self.0.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Two independent standard normal numbers (Box-Muller).
    #[inline]
    pub fn normal_pair(&mut self) -> (f64, f64) {
        let u = 1.0 - self.uniform(); // (0, 1]
        let r = (-2.0 * u.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * self.uniform()).sin_cos();
        (r * c, r * s)
    }
}

/// Validate a particle count: at least 2 (one pair).
pub(crate) fn check_particles(p: usize) -> crate::Result<usize> {
    if p < 2 {
        Err(crate::SonineError::InvalidParameter(format!(
            "at least 2 particles are needed, got {p}"
        )))
    } else {
        Ok(p)
    }
}

/// Validate a replica count: an error bar from independent replicas needs at least 2.
pub(crate) fn check_replicas(r: usize) -> crate::Result<usize> {
    if r < 2 {
        Err(crate::SonineError::InvalidParameter(format!(
            "at least 2 replicas are needed for an error bar, got {r}"
        )))
    } else {
        Ok(r)
    }
}

/// Validate a finite positive parameter.
pub(crate) fn check_positive(name: &str, x: f64) -> crate::Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(crate::SonineError::InvalidParameter(format!(
            "{name} must be finite and positive, got {x}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_distinct_and_reproducible() {
        let mut a = streams(3, 2);
        let mut b = streams(3, 2);
        let x: Vec<f64> = (0..4).map(|_| a[1].uniform()).collect();
        let y: Vec<f64> = (0..4).map(|_| b[1].uniform()).collect();
        assert_eq!(x, y);
        assert_ne!(a[0].uniform(), b[1].uniform());
    }
}
