//! Direct Simulation Monte Carlo (DSMC) of a dilute gas of inelastic hard spheres (d = 3) or
//! disks (d = 2): an independent particle check of the spectral solver (see `docs/dsmc.md`).
//!
//! Two scenes share this module's pieces:
//! - [`hcs`]: the homogeneous cooling state, velocities only, sequential pair selection (a thinned
//!   Poisson process of the N-particle Boltzmann master equation, no time step);
//! - [`vibrated`]: the open gas under gravity heated by a bottom wall (the system of section 5
//!   of Brey & Ruiz-Montero, "Heat flux in a granular gas"), collisions inside cells in z.
//!
//! Collisions (both scenes). A pair with relative velocity g = v1 - v2 collides at the rate
//! sigma^(d-1) int ds Theta(s.g)(s.g) = sigma^(d-1) b_d |g| per unit density (b_3 = pi,
//! b_2 = 2). It is sampled with the acceptance majorant g_max >= max |g|: a candidate pair is
//! accepted with probability |g|/g_max, and the unit vector s of the accepted collision is then
//! drawn from its conditional density prop. to |s.g| ([`scatter`]). This is the same process as
//! "candidate pair plus uniform s accepted with |g.s|/g_max": only the candidate rate differs by
//! the constant <|s.g|>/|g|. The post-collision velocities are
//! v1' = v1 - beta (s.g) s, v2' = v2 + beta (s.g) s, beta = (1 + alpha)/2, and the kinetic
//! energy drops by (1 - alpha^2) m (s.g)^2 / 4.
//!
//! Random streams: one `Xoshiro256PlusPlus` seeded with `seed_from_u64(seed)`, advanced by
//! `jump()` (2^128 steps) between independent cells or replicas ([`streams`]). Every cell is
//! simulated serially with its own stream and results are combined in cell order, so the
//! numbers do not depend on the number of threads.
//!
//! Error bars ([`stats`]): block averages of the time series with the block length set to ten
//! integrated autocorrelation times, and, as an independent check, the spread between
//! independent cells or replicas.

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

pub mod hcs;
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

/// Sample the collision vector of an accepted pair and return h = (s.g) s and (s.g)^2, where s
/// has the density prop. to |s.g| over the unit sphere (circle); the velocities then change by
/// v1 -= beta h, v2 += beta h.
///
/// d = 3: for hard spheres the elastic post-collision relative velocity g - 2 (s.g) s is
/// uniformly distributed on the sphere of radius |g|, so h = (g - |g| n)/2 with n uniform on the
/// unit sphere (Marsaglia's method) and (s.g)^2 = |h|^2 = |g| (|g| - g.n)/2.
/// d = 2: the angle theta between s and g has density cos(theta)/2 on (-pi/2, pi/2), i.e.
/// sin(theta) uniform on (-1, 1); h = cos^2(theta) g + cos(theta) sin(theta) g_perp with
/// g_perp = (-g_y, g_x), and (s.g)^2 = cos^2(theta) |g|^2.
#[inline(always)]
pub fn scatter<const D: usize>(g: &[f64; D], g2: f64, rng: &mut Stream) -> ([f64; D], f64) {
    let mut h = [0.0; D];
    if D == 3 {
        let (x1, x2, r2) = loop {
            let x1 = 2.0 * rng.uniform() - 1.0;
            let x2 = 2.0 * rng.uniform() - 1.0;
            let r2 = x1 * x1 + x2 * x2;
            if r2 < 1.0 {
                break (x1, x2, r2);
            }
        };
        let w = 2.0 * (1.0 - r2).sqrt();
        let n = [x1 * w, x2 * w, 1.0 - 2.0 * r2];
        let gm = g2.sqrt();
        let mut gn = 0.0;
        for k in 0..3 {
            h[k] = 0.5 * (g[k] - gm * n[k]);
            gn += g[k] * n[k];
        }
        (h, 0.5 * gm * (gm - gn))
    } else {
        let sn = 2.0 * rng.uniform() - 1.0;
        let cs2 = 1.0 - sn * sn;
        let cs = cs2.sqrt();
        h[0] = cs2 * g[0] - cs * sn * g[1];
        h[1] = cs2 * g[1] + cs * sn * g[0];
        (h, cs2 * g2)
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

    /// The sampled collision vectors have the exact moment of the density prop. to |s.g|:
    /// <(s.ghat)^2> = B3_d / b_d (d = 3: 1/2, d = 2: 2/3), and h is parallel to s.
    #[test]
    fn scatter_moments() {
        let mut r = streams(7, 1).pop().unwrap();
        for (d, want) in [(3usize, 0.5), (2usize, 2.0 / 3.0)] {
            let n = 400_000;
            let mut s = 0.0;
            let mut s2 = 0.0;
            for _ in 0..n {
                let x = if d == 3 {
                    let g = [0.3, -1.2, 0.7];
                    let g2: f64 = g.iter().map(|x| x * x).sum();
                    let (h, gs2) = scatter::<3>(&g, g2, &mut r);
                    // h is parallel to s and h.g = (s.g)^2
                    let hg: f64 = (0..3).map(|k| h[k] * g[k]).sum();
                    assert!((hg - gs2).abs() < 1e-12);
                    gs2 / g2
                } else {
                    let g = [0.3, -1.2];
                    let g2: f64 = g.iter().map(|x| x * x).sum();
                    let (h, gs2) = scatter::<2>(&g, g2, &mut r);
                    let hg: f64 = (0..2).map(|k| h[k] * g[k]).sum();
                    assert!((hg - gs2).abs() < 1e-12);
                    gs2 / g2
                };
                s += x;
                s2 += x * x;
            }
            let m = s / n as f64;
            let err = ((s2 / n as f64 - m * m) / n as f64).sqrt();
            assert!(
                (m - want).abs() < 4.0 * err,
                "d = {d}: {m} vs {want} +- {err}"
            );
            assert!((m - b3_d(d) / crate::model::basis::kernel_hemisphere(d)).abs() < 4.0 * err);
        }
    }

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
