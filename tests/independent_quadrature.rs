//! An independent, deliberately naive evaluation of the collision matrices, to check the
//! reductions of the Gauss engine (m-average through zonal functions, g fixed along an axis,
//! s in a plane, half-range centre-of-mass rule, mu^2 and |g|^2 substitutions).
//!
//! Here nothing is reduced: one explicit spherical harmonic (m = 0), the full centre-of-mass
//! tensor rule, the direction of g over the whole sphere (circle) and the impact vector s over the
//! whole hemisphere around g, each with a product rule that is exact for the polynomial degree.

use rayon::prelude::*;
use sonine::collision::{gauss::GaussEngine, BlockSpec, CollisionEngine};
use sonine::model::basis::{laguerre_exponent, Laguerre};
use sonine::model::reference::ReferenceState;
use sonine::quadrature::{gauss_hermite, gauss_laguerre, gauss_legendre};
use std::f64::consts::PI;

/// Solid harmonic |c|^l Y_l0(c^) with int Y^2 dOmega = 1.
fn solid(d: usize, l: usize, c: &[f64; 3]) -> f64 {
    let r2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    if d == 3 {
        match l {
            0 => (1.0 / (4.0 * PI)).sqrt(),
            1 => (3.0 / (4.0 * PI)).sqrt() * c[2],
            2 => (5.0 / (16.0 * PI)).sqrt() * (3.0 * c[2] * c[2] - r2),
            _ => unimplemented!(),
        }
    } else {
        match l {
            0 => (1.0 / (2.0 * PI)).sqrt(),
            1 => c[0] / PI.sqrt(),
            2 => (c[0] * c[0] - c[1] * c[1]) / PI.sqrt(),
            _ => unimplemented!(),
        }
    }
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A direction of g, its weight, and the impact vectors over the hemisphere with weights.
type Direction = ([f64; 3], f64, Vec<([f64; 3], f64)>);

/// A^(l)_(nn') for theta = 1 by brute force; q = nodes per rule.
fn brute(
    d: usize,
    l: usize,
    n: usize,
    alpha: f64,
    chi: &ReferenceState,
    q: usize,
) -> Vec<Vec<f64>> {
    let beta = 0.5 * (1.0 + alpha);
    let lag = Laguerre::new(n, laguerre_exponent(d, l)).unwrap();
    let kn = (2.0 * PI.powf(d as f64 / 2.0)).sqrt();
    let test = |c: &[f64; 3]| -> Vec<f64> {
        let mut v = vec![0.0; n];
        lag.values(dot(c, c), &mut v);
        let h = solid(d, l, c);
        v.iter().map(|p| kn * p * h).collect()
    };
    // centre of mass: e^(-2 G^2)
    let h = gauss_hermite(q).unwrap();
    let s2 = 0.5f64.sqrt();
    let mut gpts = Vec::new();
    for i in 0..q {
        for j in 0..q {
            if d == 3 {
                for k in 0..q {
                    gpts.push((
                        [h.nodes[i] * s2, h.nodes[j] * s2, h.nodes[k] * s2],
                        h.weights[i] * h.weights[j] * h.weights[k] * s2.powi(3),
                    ));
                }
            } else {
                gpts.push((
                    [h.nodes[i] * s2, h.nodes[j] * s2, 0.0],
                    h.weights[i] * h.weights[j] * s2 * s2,
                ));
            }
        }
    }
    // |g|: int g^d e^(-g^2/2) dg = 2^((d-1)/2) int y^((d-1)/2) e^(-y) dy, y = g^2/2
    let rl = gauss_laguerre(q, (d as f64 - 1.0) / 2.0).unwrap();
    let radial: Vec<(f64, f64)> = rl
        .nodes
        .iter()
        .zip(&rl.weights)
        .map(|(y, w)| ((2.0 * y).sqrt(), w * 2f64.powf((d as f64 - 1.0) / 2.0)))
        .collect();
    let leg = gauss_legendre(q).unwrap();
    let ntr = 2 * q + 1;
    // directions of g with weights (sum = |S|) and, for each, impact vectors with weights
    // (s.g^) dOmega_s over the hemisphere (the |g| of the kernel is in the radial weight)
    let mut dirs: Vec<Direction> = Vec::new();
    if d == 3 {
        for (ct, wt) in leg.nodes.iter().zip(&leg.weights) {
            let st = (1.0 - ct * ct).sqrt();
            for k in 0..ntr {
                let ph = 2.0 * PI * (k as f64 + 0.3) / ntr as f64;
                let gh = [st * ph.cos(), st * ph.sin(), *ct];
                // orthonormal frame
                let e1 = [ct * ph.cos(), ct * ph.sin(), -st];
                let e2 = [-ph.sin(), ph.cos(), 0.0];
                let mut ss = Vec::new();
                for (mu, wm) in leg.nodes.iter().zip(&leg.weights) {
                    let mu = 0.5 * (mu + 1.0);
                    let wm = 0.5 * wm;
                    let sm = (1.0 - mu * mu).sqrt();
                    for j in 0..ntr {
                        let ps = 2.0 * PI * (j as f64 + 0.7) / ntr as f64;
                        let s = [
                            sm * (ps.cos() * e1[0] + ps.sin() * e2[0]) + mu * gh[0],
                            sm * (ps.cos() * e1[1] + ps.sin() * e2[1]) + mu * gh[1],
                            sm * (ps.cos() * e1[2] + ps.sin() * e2[2]) + mu * gh[2],
                        ];
                        ss.push((s, mu * wm * 2.0 * PI / ntr as f64));
                    }
                }
                dirs.push((gh, wt * 2.0 * PI / ntr as f64, ss));
            }
        }
    } else {
        for k in 0..ntr {
            let ph = 2.0 * PI * (k as f64 + 0.3) / ntr as f64;
            let gh = [ph.cos(), ph.sin(), 0.0];
            let perp = [-ph.sin(), ph.cos(), 0.0];
            let ss = leg
                .nodes
                .iter()
                .zip(&leg.weights)
                .map(|(t, w)| {
                    let c = (1.0 - t * t).sqrt();
                    ([c * gh[0] + t * perp[0], c * gh[1] + t * perp[1], 0.0], *w)
                })
                .collect();
            dirs.push((gh, 2.0 * PI / ntr as f64, ss));
        }
    }
    let df = d as f64;
    let acc = gpts
        .par_iter()
        .map(|&(gp, wg)| {
            let mut a = vec![vec![0.0; n]; n];
            for &(gm, wr) in &radial {
                for (gh, wd, ss) in &dirs {
                    let g = [gm * gh[0], gm * gh[1], gm * gh[2]];
                    let c1 = [gp[0] + 0.5 * g[0], gp[1] + 0.5 * g[1], gp[2] + 0.5 * g[2]];
                    let c2 = [gp[0] - 0.5 * g[0], gp[1] - 0.5 * g[1], gp[2] - 0.5 * g[2]];
                    let ch1 = chi.chihat(dot(&c1, &c1).sqrt());
                    let ch2 = chi.chihat(dot(&c2, &c2).sqrt());
                    let t1 = test(&c1);
                    let t2 = test(&c2);
                    // trial psi_n'(c) = M(c) phi_n'(c); Gaussians are in the weights
                    let src: Vec<f64> = (0..n).map(|k| ch1 * t2[k] + t1[k] * ch2).collect();
                    let w0 = wg * wr * wd * PI.powf(-df);
                    for (s, ws) in ss {
                        let v = beta * dot(s, &g);
                        let c1p = [c1[0] - v * s[0], c1[1] - v * s[1], c1[2] - v * s[2]];
                        let tp = test(&c1p);
                        for i in 0..n {
                            let dphi = tp[i] - t1[i];
                            for k in 0..n {
                                a[i][k] += w0 * ws * dphi * src[k];
                            }
                        }
                    }
                }
            }
            a
        })
        .reduce(
            || vec![vec![0.0; n]; n],
            |mut x, y| {
                for i in 0..n {
                    for k in 0..n {
                        x[i][k] += y[i][k];
                    }
                }
                x
            },
        );
    acc
}

#[test]
fn gauss_engine_matches_brute_force() {
    let cases: &[(usize, usize, usize, f64, usize)] = &[
        (3, 0, 3, 0.8, 8),
        (3, 1, 3, 0.8, 8),
        (3, 2, 2, 0.8, 8),
        (2, 0, 3, 0.6, 10),
        (2, 1, 3, 0.6, 10),
        (2, 2, 3, 0.6, 10),
    ];
    for &(d, l, n, alpha, q) in cases {
        let chi = ReferenceState::first_sonine(d, alpha).unwrap();
        let b = brute(d, l, n, alpha, &chi, q);
        let spec = BlockSpec::new(d, l, 0.5 * (1.0 + alpha), 1.0, n, 1.0).unwrap();
        let (m, _) = GaussEngine::default().components(&spec, &[0, 2]).unwrap();
        let mut scale: f64 = 0.0;
        let mut diff: f64 = 0.0;
        for (i, brow) in b.iter().enumerate() {
            for (k, &bv) in brow.iter().enumerate() {
                let g = m[0].first[(i, k)]
                    + m[0].second[(i, k)]
                    + chi.a[0] * (m[1].first[(i, k)] + m[1].second[(i, k)]);
                scale = scale.max(g.abs());
                diff = diff.max((g - bv).abs());
            }
        }
        assert!(
            diff < 1e-11 * scale,
            "d={d} l={l}: brute force differs by {diff:e} (scale {scale:e})"
        );
    }
}
