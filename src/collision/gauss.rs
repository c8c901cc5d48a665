//! Exact Gauss assembly of the collision matrices (docs/theory.md section 5).
//!
//! Every integrand is a polynomial times a Gaussian, so Gauss rules of sufficient order are exact.
//! For a pair with Gaussian e^(-a c1^2 - b c2^2) (a, b = 1 or 1/theta) we use
//! c1 = G' + (1/2 - gamma) g, c2 = G' - (1/2 + gamma) g, gamma = (a-b)/(2(a+b)), weight
//! e^(-(a+b) G'^2) e^(-kappa g^2), kappa = ab/(a+b). After the m-average the integrand is invariant
//! under joint rotations, so g is fixed along one axis and, for d = 3, the impact vector s in a
//! plane containing g. After the G' integral the integrand is a polynomial in |g|^2 and (s.g)^2 only,
//! which is what the node counts below exploit:
//!
//! - G': tensor Gauss-Hermite, `hermite` = floor(D/2)+1 nodes per in-plane component; for d = 3 the
//!   out-of-plane component is even, so the positive half of a 2*`hermite_half`-node rule
//!   (`hermite_half` = floor(D/4)+1) is exact;
//! - |g|: generalized Gauss-Laguerre in y = kappa g^2 with exponent (d-1)/2, floor(D/4)+1 nodes;
//! - s: Gauss-Legendre in mu^2 on [0, 1] (d = 3) or the positive half of a Legendre rule in
//!   t = sin(angle) (d = 2), floor(D/4)+1 nodes,
//!
//! with D = 4(N-1) + 2l + 2K the total polynomial degree (K = highest Sonine index of chi). The
//! gain minus loss of one G' point is accumulated into a test vector Z (N values), so the work per
//! point is O(N) and the N x N matrix is a dense product Z W V^T per chunk of points.

use super::{check_chi, BlockSpec, CollisionEngine, ComponentMatrices, QuadratureOrders};
use crate::error::Result;
use crate::model::basis::{zonal, RecurrenceTable};
use crate::model::reference::sonine_values;
use crate::quadrature;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Exact Gauss-quadrature engine.
#[derive(Clone, Copy, Debug, Default)]
pub struct GaussEngine {
    /// Nodes added to every rule beyond the exact minimum (for exactness checks).
    pub extra_nodes: usize,
}

/// Quadrature orders that make the block with N functions, angular momentum l and chi of
/// highest Sonine index `kmax` exact, plus `extra` nodes per rule.
pub fn exact_orders(l: usize, n: usize, kmax: usize, extra: usize) -> QuadratureOrders {
    let deg = 4 * (n.max(1) - 1) + 2 * l + 2 * kmax;
    QuadratureOrders {
        hermite: deg / 2 + 1 + extra,
        hermite_half: deg / 4 + 1 + extra,
        radial: deg / 4 + 1 + extra,
        angular: deg / 4 + 1 + extra,
    }
}

struct Nodes {
    /// Centre-of-mass points [perp, par, normal] and weights.
    pts: Vec<[f64; 3]>,
    wts: Vec<f64>,
    /// |g| values and weights.
    radial: Vec<(f64, f64)>,
    /// (s_perp, s_par, weight) of the impact direction; weights sum to b_d.
    angular: Vec<(f64, f64, f64)>,
}

fn nodes(d: usize, a: f64, b: f64, ord: &QuadratureOrders) -> Result<Nodes> {
    let s = a + b;
    let kap = a * b / s;
    let sc = 1.0 / s.sqrt();
    let h = quadrature::gauss_hermite(ord.hermite)?;
    let full: Vec<(f64, f64)> = h
        .nodes
        .iter()
        .zip(&h.weights)
        .map(|(x, w)| (x * sc, w * sc))
        .collect();
    let (mut pts, mut wts) = (Vec::new(), Vec::new());
    if d == 3 {
        let hh = quadrature::gauss_hermite(2 * ord.hermite_half)?;
        let half: Vec<(f64, f64)> = hh
            .nodes
            .iter()
            .zip(&hh.weights)
            .filter(|(x, _)| **x > 0.0)
            .map(|(x, w)| (x * sc, 2.0 * w * sc))
            .collect();
        for &(x, wx) in &full {
            for &(z, wz) in &full {
                for &(y, wy) in &half {
                    pts.push([x, z, y]);
                    wts.push(wx * wy * wz);
                }
            }
        }
    } else {
        for &(x, wx) in &full {
            for &(z, wz) in &full {
                pts.push([x, z, 0.0]);
                wts.push(wx * wz);
            }
        }
    }
    let rl = quadrature::gauss_laguerre(ord.radial, (d as f64 - 1.0) / 2.0)?;
    let gfac = 0.5 * kap.powf(-(d as f64 + 1.0) / 2.0);
    let radial = rl
        .nodes
        .iter()
        .zip(&rl.weights)
        .map(|(y, w)| ((y / kap).sqrt(), w * gfac))
        .collect();
    let angular = if d == 3 {
        let lg = quadrature::gauss_legendre(ord.angular)?;
        lg.nodes
            .iter()
            .zip(&lg.weights)
            .map(|(t, w)| {
                let x = 0.5 * (t + 1.0);
                ((1.0 - x).sqrt(), x.sqrt(), PI * 0.5 * w)
            })
            .collect()
    } else {
        let lg = quadrature::gauss_legendre(2 * ord.angular)?;
        lg.nodes
            .iter()
            .zip(&lg.weights)
            .filter(|(t, _)| **t > 0.0)
            .map(|(t, w)| (*t, (1.0 - t * t).sqrt(), 2.0 * w))
            .collect()
    };
    Ok(Nodes {
        pts,
        wts,
        radial,
        angular,
    })
}

const CHUNK: usize = 2048;
/// Impact nodes whose test-function recurrences are interleaved (instruction-level parallelism).
const GAIN_GROUP: usize = 8;

/// The collision matrices <phi_n, J[M S_k, psi_n']> (chi_first) or <phi_n, J[psi_n', M S_k]>
/// (!chi_first), gain minus loss, for every k in `chi`.
fn term(
    spec: &BlockSpec,
    chi: &[usize],
    ord: &QuadratureOrders,
    chi_first: bool,
) -> Result<Vec<Mat<f64>>> {
    let (d, l, n, th, beta) = (spec.d(), spec.l(), spec.n(), spec.theta(), spec.beta());
    let thc = spec.chi_theta();
    let (a, b) = if chi_first {
        (1.0 / thc, 1.0 / th)
    } else {
        (1.0 / th, 1.0 / thc)
    };
    let gam = (a - b) / (2.0 * (a + b));
    let rec = RecurrenceTable::new(d, l, n);
    let nd = nodes(d, a, b, ord)?;
    let bd = if d == 3 { PI } else { 2.0 };
    let kmax = chi.iter().copied().max().unwrap_or(0);
    let inv_th = 1.0 / th;
    let nchunks = nd.pts.len().div_ceil(CHUNK);
    let tasks: Vec<(usize, usize)> = (0..nd.radial.len())
        .flat_map(|r| (0..nchunks).map(move |c| (r, c)))
        .collect();

    let zero = || vec![Mat::<f64>::zeros(n, n); chi.len()];
    let partial = tasks
        .par_iter()
        .fold(zero, |mut acc, &(r, c)| {
            let (g, wr) = nd.radial[r];
            let lo = c * CHUNK;
            let hi = (lo + CHUNK).min(nd.pts.len());
            let np = hi - lo;
            let mut z = vec![0.0; n * np];
            let mut v = vec![0.0; n * np];
            let mut vw = vec![0.0; n * np];
            let mut chiv = vec![0.0; chi.len() * np];
            let mut sk = vec![0.0; kmax + 1];
            let off1 = (0.5 - gam) * g;
            let off2 = -(0.5 + gam) * g;
            for ip in 0..np {
                let p = nd.pts[lo + ip];
                let c1 = [p[0], p[1] + off1, p[2]];
                let c2 = [p[0], p[1] + off2, p[2]];
                let (cx, ct) = if chi_first { (c1, c2) } else { (c2, c1) };
                let ct2 = ct[0] * ct[0] + ct[1] * ct[1] + ct[2] * ct[2];
                let cx2 = cx[0] * cx[0] + cx[1] * cx[1] + cx[2] * cx[2];
                sonine_values(d, cx2 / thc, &mut sk);
                for (j, &k) in chi.iter().enumerate() {
                    chiv[j * np + ip] = sk[k] * nd.wts[lo + ip] * wr;
                }
                let zc = &mut z[ip * n..(ip + 1) * n];
                // loss: test at c1, kernel integrated over s gives b_d |g|
                let c12 = c1[0] * c1[0] + c1[1] * c1[1] + c1[2] * c1[2];
                let sdot = c1[0] * ct[0] + c1[1] * ct[1] + c1[2] * ct[2];
                let q = zonal(d, l, sdot, c12 * ct2);
                // trial values p_n'(|ct|^2/theta) into V, loss into Z, interleaved
                let col = &mut v[ip * n..(ip + 1) * n];
                rec.accumulate2((ct2 * inv_th, 1.0), col, (c12 * inv_th, -bd * q), zc);
                // gain: test at c1' = c1 - beta (s.g) s
                // (argument, weight) of the test function at c1' for every impact node
                let gain = |&(sp, spar, ws): &(f64, f64, f64)| {
                    let vv = beta * g * spar;
                    let e0 = c1[0] - vv * sp;
                    let e1 = c1[1] - vv * spar;
                    let e2 = c1[2];
                    let e2s = e0 * e0 + e1 * e1 + e2 * e2;
                    let sdot = e0 * ct[0] + e1 * ct[1] + e2 * ct[2];
                    (e2s * inv_th, ws * zonal(d, l, sdot, e2s * ct2))
                };
                let mut groups = nd.angular.chunks_exact(GAIN_GROUP);
                for grp in groups.by_ref() {
                    let v: [(f64, f64); GAIN_GROUP] = std::array::from_fn(|j| gain(&grp[j]));
                    rec.accumulate_many(v.map(|x| x.0), v.map(|x| x.1), zc);
                }
                let rest = groups.remainder();
                let mut quads = rest.chunks_exact(4);
                for grp in quads.by_ref() {
                    let v: [(f64, f64); 4] = std::array::from_fn(|j| gain(&grp[j]));
                    rec.accumulate_many(v.map(|x| x.0), v.map(|x| x.1), zc);
                }
                for node in quads.remainder() {
                    let (x, w) = gain(node);
                    rec.accumulate(x, w, zc);
                }
            }
            let zm = MatRef::from_column_major_slice(&z, n, np);
            for (j, m) in acc.iter_mut().enumerate() {
                for ip in 0..np {
                    let w = chiv[j * np + ip];
                    for k in 0..n {
                        vw[ip * n + k] = v[ip * n + k] * w;
                    }
                }
                let vm = MatRef::from_column_major_slice(&vw, n, np);
                matmul(m.as_mut(), Accum::Add, zm, vm.transpose(), 1.0, Par::Seq);
            }
            acc
        })
        .reduce(zero, |mut x, y| {
            for (a, b) in x.iter_mut().zip(y) {
                *a += b;
            }
            x
        });
    let df = d as f64;
    let sphere = 2.0 * PI.powf(df / 2.0) / libm::tgamma(df / 2.0);
    let pref = PI.powf(-df)
        * th.powf(-df / 2.0 - l as f64)
        * thc.powf(-df / 2.0)
        * libm::tgamma(df / 2.0)
        * sphere;
    Ok(partial
        .into_iter()
        .map(|mut m| {
            m *= faer::Scale(pref);
            m
        })
        .collect())
}

impl CollisionEngine for GaussEngine {
    fn name(&self) -> &'static str {
        "gauss"
    }

    fn kind(&self) -> super::EngineKind {
        super::EngineKind::Exact
    }

    fn components(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
    ) -> Result<(Vec<ComponentMatrices>, Option<QuadratureOrders>)> {
        let kmax = check_chi(chi)?;
        let ord = exact_orders(spec.l(), spec.n(), kmax, self.extra_nodes);
        let first = term(spec, chi, &ord, true)?;
        let second = term(spec, chi, &ord, false)?;
        let out = chi
            .iter()
            .zip(first.into_iter().zip(second))
            .map(|(&k, (f, s))| ComponentMatrices {
                k,
                first: f,
                second: s,
                first_err: None,
                second_err: None,
            })
            .collect();
        Ok((out, Some(ord)))
    }
}
