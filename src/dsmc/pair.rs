//! The pair-collision kernel shared by both DSMC scenes: candidate selection, acceptance with a
//! majorant, the collision vector and the velocity update.
//!
//! A pair with relative velocity g = v1 - v2 collides at the rate sigma^(d-1) b_d |g| per unit
//! density (b_3 = pi, b_2 = 2). With a bound g_max >= |g| for every pair, a candidate pair
//! (i != j uniform) is accepted with probability |g|/g_max ([`try_collide`]); the unit vector s
//! of an accepted collision is drawn from its conditional density prop. to |s.g| ([`scatter`]),
//! and v1' = v1 - beta (s.g) s, v2' = v2 + beta (s.g) s, beta = (1 + alpha)/2, which removes
//! (1 - alpha^2) m (s.g)^2/4 of kinetic energy.
//!
//! A collision can make a particle faster than the bound assumed so far, so the bound is raised
//! after every accepted collision to g_max = 2 max_k |v_k| of the velocities now present (a
//! valid bound: |v_i - v_j| <= |v_i| + |v_j|). Two ways of running the process use it:
//! - the HCS ([`crate::dsmc::hcs`]) draws candidates until a number of collisions is accepted;
//!   time is counted in collisions, so the raised bound needs no correction;
//! - a cell of the vibrated gas ([`collide_for`]) runs for a time step dt. Its candidates are the
//!   points of a Poisson process of intensity P r g_max(t) (P = n_c (n_c - 1)/2 pairs, r the
//!   rate per pair and unit |g|): after every candidate the waiting time to the next one is
//!   drawn afresh, exponential with the current bound. The process is memoryless, so when the
//!   bound grows the remaining part of the step simply has more candidates, each accepted with
//!   |g|/g_max(t): every pair collides at the exact rate r |g_ij(t)| for the whole step (the
//!   candidate count is not fixed from the bound at the start of the step; docs/dsmc.md).
//!
//! The inelastic Maxwell model ([`collide_maxwell`], used by the HCS cell of
//! [`crate::dsmc::hcs`] with `--model maxwell`) replaces the rate sigma^(d-1) b_d |g| by the
//! constant nu_s/(n - 1) per pair (nu_s per particle, [`crate::model::maxwell_collision_frequency`]):
//! every candidate collides, with s uniform on the whole sphere ([`uniform_direction`]). Another
//! kernel (variable hard spheres, rate |g|^nu with s prop. to |s.g|: accept with
//! (|g|/g_max)^nu, then [`scatter`]) is one more collision function here and one more arm in
//! `Cell::interval_sequential`, selected by its [`crate::collision::Interaction`] variant.

use super::Stream;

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

/// A unit vector uniform on the sphere (d = 3, Marsaglia's method: two uniforms per trial
/// point in the unit disk) or on the circle (d = 2, angle 2 pi u): the collision vector of the
/// inelastic Maxwell model, whose rate does not depend on s (docs/theory.md section 13.1).
#[inline(always)]
pub fn uniform_direction<const D: usize>(rng: &mut Stream) -> [f64; D] {
    let mut s = [0.0; D];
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
        s[0] = x1 * w;
        s[1] = x2 * w;
        s[2] = 1.0 - 2.0 * r2;
    } else {
        let (sn, cs) = (std::f64::consts::TAU * rng.uniform()).sin_cos();
        s[0] = cs;
        s[1] = sn;
    }
    s
}

/// One collision of the inelastic Maxwell model: the pair (i, j) always collides (the rate
/// does not depend on g), with s uniform on the whole sphere ([`uniform_direction`]; the rule is
/// even in s, so the whole sphere is twice the hemisphere s.g > 0), and
/// v_i -= beta (s.g) s, v_j += beta (s.g) s. Returns (s.g)^2 and the larger post-collision
/// speed squared ([`Collision`]).
#[inline(always)]
pub fn collide_maxwell<const D: usize>(
    v: &mut [Vec<f64>; D],
    i: usize,
    j: usize,
    beta: f64,
    rng: &mut Stream,
) -> Collision {
    let s = uniform_direction::<D>(rng);
    let mut gs = 0.0;
    for k in 0..D {
        gs += (v[k][i] - v[k][j]) * s[k];
    }
    let (mut s1, mut s2) = (0.0, 0.0);
    for k in 0..D {
        let dv = beta * gs * s[k];
        let a = v[k][i] - dv;
        let b = v[k][j] + dv;
        v[k][i] = a;
        v[k][j] = b;
        s1 += a * a;
        s2 += b * b;
    }
    Collision {
        gs2: gs * gs,
        speed2: s1.max(s2),
    }
}

/// A candidate pair (i, j), i != j, uniform among the n particles first..first + n (n >= 2).
#[inline(always)]
pub fn pick(first: usize, n: usize, rng: &mut Stream) -> (usize, usize) {
    let i = rng.index(n);
    let mut j = rng.index(n - 1);
    if j >= i {
        j += 1;
    }
    (first + i, first + j)
}

/// Largest |v_k|^2 over the particles first..last.
pub fn max_speed2<const D: usize>(v: &[Vec<f64>; D], first: usize, last: usize) -> f64 {
    let mut m: f64 = 0.0;
    for i in first..last {
        let mut s = 0.0;
        for vk in v {
            s += vk[i] * vk[i];
        }
        m = m.max(s);
    }
    m
}

/// An accepted collision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// (s.g)^2: the kinetic energy lost is (1 - alpha^2) m (s.g)^2/4.
    pub gs2: f64,
    /// max(|v_i'|^2, |v_j'|^2) after the collision (to raise the majorant).
    pub speed2: f64,
}

/// One candidate (i, j): accepted with probability |g|/bound (g = v_i - v_j, bound >= |g|),
/// and then collided with a collision vector from [`scatter`] and the rule
/// v_i -= beta (s.g) s, v_j += beta (s.g) s. Returns None for a rejected candidate.
#[inline(always)]
pub fn try_collide<const D: usize>(
    v: &mut [Vec<f64>; D],
    i: usize,
    j: usize,
    bound: f64,
    beta: f64,
    rng: &mut Stream,
) -> Option<Collision> {
    let mut g = [0.0; D];
    let mut g2 = 0.0;
    for k in 0..D {
        g[k] = v[k][i] - v[k][j];
        g2 += g[k] * g[k];
    }
    let u = rng.uniform() * bound;
    if g2 <= u * u {
        return None;
    }
    let (h, gs2) = scatter::<D>(&g, g2, rng);
    let (mut s1, mut s2) = (0.0, 0.0);
    for k in 0..D {
        let a = v[k][i] - beta * h[k];
        let b = v[k][j] + beta * h[k];
        v[k][i] = a;
        v[k][j] = b;
        s1 += a * a;
        s2 += b * b;
    }
    Some(Collision {
        gs2,
        speed2: s1.max(s2),
    })
}

/// What [`collide_for`] did in one cell.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellCollisions {
    /// Candidate pairs drawn.
    pub candidates: u64,
    /// Accepted collisions.
    pub collisions: u64,
    /// Sum of (s.g)^2 over the collisions.
    pub gs2: f64,
    /// Times the bound g_max was raised during the step.
    pub raised: u64,
}

/// Collisions among the particles first..last during a time dt, every pair colliding at the rate
/// `rate` |g| (rate = sigma^(d-1) b_d / cell volume in a cell of the vibrated gas): candidates
/// at the points of a Poisson process of intensity P rate g_max(t), P = n (n - 1)/2, each
/// accepted with |g|/g_max(t), with g_max = 2 max |v| raised after every collision that makes a
/// particle faster (module docs: exact, since the waiting times are memoryless).
pub fn collide_for<const D: usize>(
    v: &mut [Vec<f64>; D],
    first: usize,
    last: usize,
    rate: f64,
    dt: f64,
    beta: f64,
    rng: &mut Stream,
) -> CellCollisions {
    let n = last - first;
    let mut out = CellCollisions::default();
    if n < 2 {
        return out;
    }
    let per = 0.5 * (n * (n - 1)) as f64 * rate;
    let mut vmax2 = max_speed2(v, first, last);
    let mut gmax = 2.0 * vmax2.sqrt();
    if gmax.is_nan() || gmax <= 0.0 {
        return out;
    }
    // exponential waiting time: -ln u with u in (0, 1]
    let wait = |rng: &mut Stream, gmax: f64| -(1.0 - rng.uniform()).ln() / (per * gmax);
    let mut t = wait(rng, gmax);
    while t < dt {
        out.candidates += 1;
        let (i, j) = pick(first, n, rng);
        if let Some(c) = try_collide(v, i, j, gmax, beta, rng) {
            out.collisions += 1;
            out.gs2 += c.gs2;
            if c.speed2 > vmax2 {
                vmax2 = c.speed2;
                gmax = 2.0 * vmax2.sqrt();
                out.raised += 1;
            }
        }
        t += wait(rng, gmax);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsmc::{b3_d, streams};
    use crate::model::basis::kernel_hemisphere;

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
            assert!((m - b3_d(d) / kernel_hemisphere(d)).abs() < 4.0 * err);
        }
    }

    /// The Maxwell-model collision vector is uniform: <(s.ghat)^2> = 1/d, <(s.ghat)^4> =
    /// 3/(d(d+2)); the collision conserves momentum and removes (1 - alpha^2)(s.g)^2/2 of
    /// sum v^2.
    #[test]
    fn maxwell_collision_vector_is_uniform() {
        let mut r = streams(9, 1).pop().unwrap();
        for d in [2usize, 3] {
            let n = 400_000;
            let (mut m2, mut m4, mut q2, mut q4) = (0.0, 0.0, 0.0, 0.0);
            let beta = crate::model::beta(0.6);
            for _ in 0..n {
                let (x, p, e) = if d == 3 {
                    let mut v: [Vec<f64>; 3] = [vec![0.3, -0.1], vec![-1.2, 0.4], vec![0.7, 0.2]];
                    let g2: f64 = (0..3).map(|k| (v[k][0] - v[k][1]).powi(2)).sum();
                    let e0: f64 = v.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum();
                    let c = collide_maxwell::<3>(&mut v, 0, 1, beta, &mut r);
                    let p: f64 = (0..3)
                        .map(|k| (v[k][0] + v[k][1] - [0.2, -0.8, 0.9][k]).abs())
                        .sum();
                    let e1: f64 = v.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum();
                    (c.gs2 / g2, p, e0 - e1 - 0.5 * (1.0 - 0.36) * c.gs2)
                } else {
                    let mut v: [Vec<f64>; 2] = [vec![0.3, -0.1], vec![-1.2, 0.4]];
                    let g2: f64 = (0..2).map(|k| (v[k][0] - v[k][1]).powi(2)).sum();
                    let e0: f64 = v.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum();
                    let c = collide_maxwell::<2>(&mut v, 0, 1, beta, &mut r);
                    let p: f64 = (0..2)
                        .map(|k| (v[k][0] + v[k][1] - [0.2, -0.8][k]).abs())
                        .sum();
                    let e1: f64 = v.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum();
                    (c.gs2 / g2, p, e0 - e1 - 0.5 * (1.0 - 0.36) * c.gs2)
                };
                assert!(
                    p < 1e-14 && e.abs() < 1e-13,
                    "d = {d}: momentum {p}, energy {e}"
                );
                m2 += x;
                m4 += x * x;
                q2 += x * x;
                q4 += x.powi(4);
            }
            let nf = n as f64;
            let df = d as f64;
            let (m2, m4) = (m2 / nf, m4 / nf);
            let e2 = ((q2 / nf - m2 * m2) / nf).sqrt();
            let e4 = ((q4 / nf - m4 * m4) / nf).sqrt();
            assert!((m2 - 1.0 / df).abs() < 4.0 * e2, "d = {d}: {m2} +- {e2}");
            let want4 = 3.0 / (df * (df + 2.0));
            assert!((m4 - want4).abs() < 4.0 * e4, "d = {d}: {m4} +- {e4}");
            // the hard-sphere density |s.g| gives a larger <(s.ghat)^2>: the test can fail
            assert!((b3_d(d) / kernel_hemisphere(d) - 1.0 / df).abs() > 20.0 * e2);
        }
    }

    /// Collisions per trial of [`collide_for`] in a small elastic cell started from a
    /// Maxwellian, many collisions per particle within one step so that the bound g_max grows
    /// in most trials. Returns (mean, standard error, fraction of trials where the bound grew).
    fn collisions_per_trial<const D: usize>(
        n: usize,
        rate: f64,
        dt: f64,
        trials: usize,
    ) -> (f64, f64, f64) {
        let mut rng = streams(23, 1).pop().unwrap();
        let mut v: [Vec<f64>; D] = std::array::from_fn(|_| vec![0.0; n]);
        let (mut s, mut s2, mut grew) = (0.0, 0.0, 0usize);
        for _ in 0..trials {
            for vk in v.iter_mut() {
                for x in vk.iter_mut() {
                    *x = rng.normal_pair().0;
                }
            }
            let c = collide_for(&mut v, 0, n, rate, dt, 1.0, &mut rng);
            if c.raised > 0 {
                grew += 1;
            }
            let x = c.collisions as f64;
            s += x;
            s2 += x * x;
        }
        let m = s / trials as f64;
        let err = ((s2 / trials as f64 - m * m) / (trials - 1) as f64).sqrt();
        (m, err, grew as f64 / trials as f64)
    }

    /// The collision rate of a cell equals the exact Boltzmann rate of the Maxwellian, also
    /// when g_max grows during the step. For elastic collisions the product Maxwellian (unit
    /// variance per component) is invariant under the pair dynamics, so the expected number of
    /// collisions in a time dt is exactly P rate <|g|> dt, P = n (n - 1)/2, with g ~ N(0, 2 I):
    /// <|g|> = 4/sqrt(pi) (d = 3), sqrt(pi) (d = 2). With 4 particles and about 6 collisions
    /// per particle in the step the bound grows in most trials; a candidate count fixed from the
    /// bound at the start of the step gives about 10% too few collisions here.
    #[test]
    fn collision_rate_is_exact_when_the_bound_grows() {
        let pi = std::f64::consts::PI;
        let (n, rate, dt, trials) = (4usize, 1.0, 2.0, 40_000);
        let pairs = (n * (n - 1) / 2) as f64;
        for d in [2usize, 3] {
            let (m, err, grew) = if d == 3 {
                collisions_per_trial::<3>(n, rate, dt, trials)
            } else {
                collisions_per_trial::<2>(n, rate, dt, trials)
            };
            let mean_g = if d == 3 { 4.0 / pi.sqrt() } else { pi.sqrt() };
            let exact = pairs * rate * mean_g * dt;
            assert!(
                grew > 0.5,
                "d = {d}: the bound grew in only {grew} of the trials"
            );
            assert!(
                (m - exact).abs() < 4.0 * err,
                "d = {d}: {m} +- {err} collisions per trial, exact {exact}"
            );
            assert!(
                err < 0.005 * exact,
                "d = {d}: error bar {err} too large to see a bias"
            );
        }
    }
}
