//! The homogeneous cooling state without Sonine truncation: a spectral solution of the radial
//! HCS equation with the exponential tail built in (docs/theory.md section 2.1).
//!
//! Scaled units of docs/theory.md section 1 (c = v/v0, rates per unit s, b_3 = pi, b_2 = 2).
//! The isotropic chi(c) solves
//!
//! ```text
//!   (zeta0/2) div_c(c chi) = J[chi, chi],   int chi = 1,   int c^2 chi = d/2,
//!   zeta0 = -(2/d) int c^2 J[chi, chi]      (the energy moment).
//! ```
//!
//! The true chi decays like exp(-A c), A = 2 b_d / zeta0, so chi/M is not square integrable
//! with the Maxwellian weight and the Sonine Galerkin HCS ([`crate::hcs`]) is only asymptotic.
//! Here chi is expanded with a tail-aware envelope,
//!
//! ```text
//!   chi(c) = w(c) sum_(n<N) b_n q_n(c^2),   w(c) = exp(-h(c)),
//!   h(c) = (A_w^2/2) (sqrt(1 + 4 c^2/A_w^2) - 1)     (c^2 near 0, A_w c - A_w^2/2 for large c),
//! ```
//!
//! q_n orthonormal polynomials in x = c^2 for the weight w (discretised Stieltjes), A_w =
//! 2 b_d/zeta0 from the first-Sonine zeta0 (2.7) (any A_w with A/2 < A_w < 2A keeps chi/w
//! square integrable; the moments do not depend on it, which a test checks), A_w = infinity
//! (the Maxwellian) at alpha = 1. The equation is projected onto the test functions q_k(c^2),
//! k < N (Galerkin in the w-weighted space), with the collision integral in its weak form
//!
//! ```text
//!   int q_k J[chi, chi] = int dc1 dc2 chi(c1) chi(c2) int ds Theta(s.g)(s.g) [q_k(c1'^2) - q_k(c1^2)],
//! ```
//!
//! c1' = c1 - beta (s.g) s. The s integral is done in closed geometry: for d = 3 the points
//! (s.g) s fill the sphere of diameter g with the uniform weight g/4 (hard-sphere scattering is
//! isotropic), so int ds Theta (s.g) q(|c1'|^2) = (pi g/2) int_(-1)^1 dt q(P^2 + R^2 - 2 P R t),
//! P = |c1 - beta g/2|, R = beta g/2; for d = 2, with u = sin of the angle between s and g,
//! it is g int_(-1)^1 du q(|c1'(u)|^2). Both are polynomials in t (u): Gauss-Legendre is exact.
//! The pair integral runs over the centre of mass G = (c1 + c2)/2 and g = c1 - c2 in polar
//! coordinates of (sqrt 2 G, g/sqrt 2) (radius R^2 = c1^2 + c2^2, angle phi) and the angle
//! between G and g: a Gauss rule for the weight R^(2d-1) exp(-h(R)) (exact for the Maxwellian,
//! where h(|c1|) + h(|c2|) = h(R)), Gauss-Legendre in phi, and Gauss-Legendre (d = 3) or the
//! midpoint rule (d = 2) in the angle. Every integrand is analytic, so the rules converge
//! spectrally. Mass conservation holds identically (k = 0), the k = 1 (energy) equation gives
//! zeta0 = 2 F_1/G_1, and Newton's method solves the k = 2..N-1 equations for b_2..b_(N-1)
//! (b_0, b_1 fixed by the normalisation).
//!
//! Output ([`RadialState`]): zeta0, chi(c), the Sonine coefficients a_k = <S_k(c^2)>/N_k of the
//! true state (every moment exists), and the tail's local slope -d ln chi/dc. [`study`] solves
//! at two grids and gives each number a bar from their difference, with a flagged verdict where
//! the bar exceeds the requested tolerance.

use crate::error::{Result, SonineError};
use crate::model::reference::{sonine_values, zeta0_first_sonine};
use crate::model::{beta, check_alpha, check_dim};
use crate::quadrature::gauss_legendre;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// Largest basis size N of the radial expansion.
pub const MAX_BASIS: usize = 40;
/// Largest Sonine index K whose coefficient a_K is reported (a `radial:K` reference takes
/// K <= [`crate::model::reference::MAX_RADIAL_TERMS`] = 16, the collision engines' limit).
pub const MAX_SONINE: usize = 20;
/// Smallest basis size N (b_0, b_1 are fixed by the normalisation; N = 3 has one unknown).
pub const MIN_BASIS: usize = 4;

/// The discretisation of the radial solution: the basis size N (polynomials of degree < N in
/// c^2 times the envelope) and the quadrature order n of the pair integral (n nodes in the pair
/// radius and in its angle, about n/2 in the angle between G and g).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct RadialGrid {
    /// Basis size N.
    pub basis: usize,
    /// Quadrature order n of the pair integral.
    pub nodes: usize,
}

impl RadialGrid {
    /// The default (fine) grid.
    pub const DEFAULT: RadialGrid = RadialGrid {
        basis: 24,
        nodes: 40,
    };

    /// The coarser grid of the convergence check: N - 4 and n - 8 nodes.
    pub fn coarser(&self) -> RadialGrid {
        RadialGrid {
            basis: self.basis.saturating_sub(4).max(MIN_BASIS),
            nodes: self.nodes.saturating_sub(8).max(8),
        }
    }

    /// The largest Sonine index K this grid resolves: K < N (the polynomial part has degree N-1
    /// in c^2), at most [`MAX_SONINE`].
    pub fn max_sonine(&self) -> usize {
        (self.basis - 1).min(MAX_SONINE)
    }

    fn validate(&self) -> Result<()> {
        if !(MIN_BASIS..=MAX_BASIS).contains(&self.basis) {
            return Err(SonineError::InvalidBasis {
                got: self.basis,
                max: MAX_BASIS,
            });
        }
        if !(8..=crate::quadrature::MAX_NODES).contains(&self.nodes) {
            return Err(SonineError::InvalidParameter(format!(
                "radial quadrature order must be in 8..={}, got {}",
                crate::quadrature::MAX_NODES,
                self.nodes
            )));
        }
        Ok(())
    }
}

impl Default for RadialGrid {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// b_d = int ds Theta(s.g^)(s.g^): pi (d = 3), 2 (d = 2).
fn b_d(d: usize) -> f64 {
    if d == 3 {
        std::f64::consts::PI
    } else {
        2.0
    }
}

/// The envelope exponent h(c) (module docs); `a = inf` gives the Maxwellian c^2.
#[derive(Clone, Copy, Debug)]
struct Envelope {
    a: f64,
}

impl Envelope {
    fn h(&self, c: f64) -> f64 {
        let c2 = c * c;
        if self.a.is_infinite() {
            c2
        } else {
            2.0 * c2 / (1.0 + (1.0 + 4.0 * c2 / (self.a * self.a)).sqrt())
        }
    }
}

/// The radius beyond which t^deg exp(-h(t)) is below e^-75 of its maximum.
fn cutoff(env: Envelope, deg: f64) -> f64 {
    let (mut best, mut c) = (f64::NEG_INFINITY, 0.05_f64);
    loop {
        let l = deg * c.ln() - env.h(c);
        best = best.max(l);
        if (l < best - 75.0 && c > 1.0) || c > 2000.0 {
            return c;
        }
        c += 0.05;
    }
}

/// Composite 20-point Gauss-Legendre rule on [0, end] with panels of width <= `width`,
/// returning nodes and weights times `f(node)`.
fn composite(end: f64, width: f64, f: impl Fn(f64) -> f64) -> Result<(Vec<f64>, Vec<f64>)> {
    let gl = gauss_legendre(20)?;
    let panels = (end / width).ceil().max(1.0) as usize;
    let h = end / panels as f64;
    let (mut x, mut w) = (Vec::new(), Vec::new());
    for p in 0..panels {
        let a = p as f64 * h;
        for (t, wt) in gl.nodes.iter().zip(&gl.weights) {
            let c = a + 0.5 * h * (1.0 + t);
            let v = 0.5 * h * wt * f(c);
            if v > 0.0 {
                x.push(c);
                w.push(v);
            }
        }
    }
    Ok((x, w))
}

/// Three-term recurrence of the orthonormal polynomials of a discrete measure (t_i, w_i):
/// monic alpha_k and beta_k (beta_0 = total mass), by the Stieltjes procedure with full
/// re-orthogonalisation (Lanczos on the diagonal matrix of the nodes).
fn stieltjes(t: &[f64], w: &[f64], n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let m = t.len();
    let mu0: f64 = w.iter().sum();
    if m < 2 * n || mu0.is_nan() || mu0 <= 0.0 {
        return Err(SonineError::NoConvergence(
            "radial HCS: discretised measure too small for the recurrence".into(),
        ));
    }
    let mut alpha = Vec::with_capacity(n);
    let mut beta = Vec::with_capacity(n);
    beta.push(mu0);
    let mut basis: Vec<Vec<f64>> = vec![vec![1.0 / mu0.sqrt(); m]];
    for k in 0..n {
        let p = &basis[k];
        let a: f64 = (0..m).map(|i| w[i] * t[i] * p[i] * p[i]).sum();
        alpha.push(a);
        if k + 1 == n {
            break;
        }
        let sbk = if k == 0 { 0.0 } else { beta[k].sqrt() };
        let mut r: Vec<f64> = (0..m)
            .map(|i| (t[i] - a) * p[i] - if k == 0 { 0.0 } else { sbk * basis[k - 1][i] })
            .collect();
        for _ in 0..2 {
            for q in &basis {
                let s: f64 = (0..m).map(|i| w[i] * r[i] * q[i]).sum();
                for i in 0..m {
                    r[i] -= s * q[i];
                }
            }
        }
        let b: f64 = (0..m).map(|i| w[i] * r[i] * r[i]).sum();
        if !(b.is_finite() && b > 0.0) {
            return Err(SonineError::NoConvergence(format!(
                "radial HCS: recurrence breaks down at degree {}",
                k + 1
            )));
        }
        beta.push(b);
        let sb = b.sqrt();
        basis.push(r.iter().map(|x| x / sb).collect());
    }
    Ok((alpha, beta))
}

/// Gauss rule (nodes, weights) of a measure from its monic recurrence coefficients (beta_0 the
/// mass): nodes the eigenvalues of the Jacobi matrix, polished by Newton on p_n; weights the
/// Christoffel numbers 1/sum_(k<n) q_k(x)^2 of the orthonormal q_k (relative accuracy also for
/// the tiny tail weights, unlike Golub-Welsch's eigenvector components).
fn gauss_rule(alpha: &[f64], beta: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = alpha.len();
    let jac = Mat::from_fn(n, n, |i, j| {
        if i == j {
            alpha[i]
        } else if i == j + 1 {
            beta[i].sqrt()
        } else if j == i + 1 {
            beta[j].sqrt()
        } else {
            0.0
        }
    });
    let mut x = jac
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map_err(|e| SonineError::LinearAlgebra(format!("radial HCS: Jacobi matrix: {e:?}")))?;
    x.sort_by(f64::total_cmp);
    let poly = Orthonormal::new(alpha.to_vec(), beta);
    let mut w = vec![0.0; n];
    for (xi, wi) in x.iter_mut().zip(w.iter_mut()) {
        for _ in 0..3 {
            // monic p_n and p_n' by the recurrence
            let (mut p0, mut p1, mut d0, mut d1) = (0.0, 1.0, 0.0, 0.0);
            for k in 0..n {
                let b = if k == 0 { 0.0 } else { beta[k] };
                let p2 = (*xi - alpha[k]) * p1 - b * p0;
                let d2 = p1 + (*xi - alpha[k]) * d1 - b * d0;
                (p0, p1, d0, d1) = (p1, p2, d1, d2);
            }
            if d1 != 0.0 && (p1 / d1).is_finite() && (p1 / d1).abs() < 1e-6 * xi.abs().max(1.0) {
                *xi -= p1 / d1;
            }
        }
        let mut v = vec![0.0; n];
        poly.values(*xi, &mut v);
        *wi = 1.0 / v.iter().map(|q| q * q).sum::<f64>();
    }
    Ok((x, w))
}

/// Orthonormal polynomials q_n(x), n < out.len(), from monic recurrence coefficients.
#[derive(Clone, Debug, PartialEq)]
struct Orthonormal {
    alpha: Vec<f64>,
    /// sqrt(beta_k), k >= 1; index 0 holds 1/sqrt(mu0) (the value of q_0).
    sb: Vec<f64>,
    /// 1/sqrt(beta_k), k >= 1.
    inv: Vec<f64>,
}

impl Orthonormal {
    fn new(alpha: Vec<f64>, beta: &[f64]) -> Self {
        let mut sb: Vec<f64> = beta.iter().map(|b| b.sqrt()).collect();
        sb[0] = 1.0 / sb[0];
        let inv = sb.iter().map(|x| 1.0 / x).collect();
        Self { alpha, sb, inv }
    }

    #[inline]
    fn values(&self, x: f64, out: &mut [f64]) {
        let n = out.len();
        out[0] = self.sb[0];
        if n > 1 {
            out[1] = (x - self.alpha[0]) * out[0] * self.inv[1];
        }
        for k in 1..n.saturating_sub(1) {
            out[k + 1] = ((x - self.alpha[k]) * out[k] - self.sb[k] * out[k - 1]) * self.inv[k + 1];
        }
    }

    /// acc[k] = sum_j w[j] q_k(x[j]), k < acc.len(): the recurrences of all points advanced
    /// together (independent, so they pipeline); `cur`, `prev` are scratch of x's length.
    #[inline]
    fn weighted_sums(
        &self,
        x: &[f64],
        w: &[f64],
        cur: &mut [f64],
        prev: &mut [f64],
        acc: &mut [f64],
    ) {
        let n = acc.len();
        let q0 = self.sb[0];
        cur.iter_mut().for_each(|c| *c = q0);
        prev.iter_mut().for_each(|p| *p = 0.0);
        acc[0] = q0 * w.iter().sum::<f64>();
        for k in 0..n - 1 {
            let (a, s, iv) = (
                self.alpha[k],
                if k == 0 { 0.0 } else { self.sb[k] },
                self.inv[k + 1],
            );
            let mut sum = 0.0;
            for j in 0..x.len() {
                let next = ((x[j] - a) * cur[j] - s * prev[j]) * iv;
                prev[j] = cur[j];
                cur[j] = next;
                sum += w[j] * next;
            }
            acc[k + 1] = sum;
        }
    }

    fn values_and_derivatives(&self, x: f64, v: &mut [f64], dv: &mut [f64]) {
        let n = v.len();
        v[0] = self.sb[0];
        dv[0] = 0.0;
        if n > 1 {
            v[1] = (x - self.alpha[0]) * v[0] / self.sb[1];
            dv[1] = v[0] / self.sb[1];
        }
        for k in 1..n.saturating_sub(1) {
            let t = x - self.alpha[k];
            v[k + 1] = (t * v[k] - self.sb[k] * v[k - 1]) / self.sb[k + 1];
            dv[k + 1] = (v[k] + t * dv[k] - self.sb[k] * dv[k - 1]) / self.sb[k + 1];
        }
    }
}

/// The discretised problem at one (d, alpha, grid, envelope).
struct Problem {
    d: usize,
    n: usize,
    env: Envelope,
    poly: Orthonormal,
    /// 1D rule in c for int dc (weights include |S| c^(d-1) w(c)).
    c1d: Vec<f64>,
    w1d: Vec<f64>,
    /// q_n at the 1D nodes (row i, column n).
    q1d: Vec<Vec<f64>>,
    /// D_kn = int w q_n 2x q_k'(x) dc.
    drift: Vec<Vec<f64>>,
    /// Pair points: weights, q_n(c1^2), q_n(c2^2), kernel K_k (rows = points).
    wt: Vec<f64>,
    /// Row-major (point, index) tables.
    q1: Vec<f64>,
    q2: Vec<f64>,
    kern: Vec<f64>,
}

impl Problem {
    fn new(d: usize, alpha: f64, grid: RadialGrid, a_w: f64) -> Result<Self> {
        let n = grid.basis;
        let env = Envelope { a: a_w };
        let df = d as f64;
        let sphere = if d == 3 {
            4.0 * std::f64::consts::PI
        } else {
            2.0 * std::f64::consts::PI
        };
        // 1D rule: polynomials up to degree N + MAX_SONINE in x
        let deg1 = 2.0 * (n + MAX_SONINE + 2) as f64 + df - 1.0;
        let cmax = cutoff(env, deg1);
        let (c1d, w1d) = composite(cmax, 0.5, |c| {
            sphere * c.powi(d as i32 - 1) * (-env.h(c)).exp()
        })?;
        let x1d: Vec<f64> = c1d.iter().map(|c| c * c).collect();
        let (a, b) = stieltjes(&x1d, &w1d, n)?;
        let poly = Orthonormal::new(a, &b);
        let mut q1d = Vec::with_capacity(c1d.len());
        let mut dq1d = Vec::with_capacity(c1d.len());
        for &x in &x1d {
            let (mut v, mut dv) = (vec![0.0; n], vec![0.0; n]);
            poly.values_and_derivatives(x, &mut v, &mut dv);
            q1d.push(v);
            dq1d.push(dv);
        }
        let drift = (0..n)
            .map(|k| {
                (0..n)
                    .map(|m| {
                        (0..c1d.len())
                            .map(|i| w1d[i] * q1d[i][m] * 2.0 * x1d[i] * dq1d[i][k])
                            .sum()
                    })
                    .collect()
            })
            .collect();
        // Gauss rule in the pair radius R for the weight R^(2d-1) exp(-h(R))
        let nr = grid.nodes;
        let rmax = cutoff(env, (6 * n + 2 * d + 4) as f64);
        let (rt, rw) = composite(rmax, 0.5, |r| r.powi(2 * d as i32 - 1) * (-env.h(r)).exp())?;
        let (ra, rb) = stieltjes(&rt, &rw, nr)?;
        let (r_nodes, r_weights) = gauss_rule(&ra, &rb)?;
        let phi = gauss_legendre(grid.nodes)?;
        let nmu = grid.nodes / 2 + 4;
        let (mu_nodes, mu_weights): (Vec<f64>, Vec<f64>) = if d == 3 {
            let r = gauss_legendre(nmu)?;
            (r.nodes, r.weights)
        } else {
            (0..nmu)
                .map(|j| {
                    (
                        ((j as f64 + 0.5) * std::f64::consts::PI / nmu as f64).cos(),
                        std::f64::consts::PI / nmu as f64,
                    )
                })
                .unzip()
        };
        // exact for the degree N - 1 (d = 3) and 2(N - 1) (d = 2) polynomials of the s integral
        let inner = gauss_legendre(if d == 3 { n / 2 + 1 } else { n + 1 })?;
        let pair_const = if d == 3 {
            8.0 * std::f64::consts::PI * std::f64::consts::PI
        } else {
            4.0 * std::f64::consts::PI
        };
        let be = beta(alpha);
        let bd = b_d(d);
        let qpi = std::f64::consts::FRAC_PI_4;
        let mut wt = Vec::new();
        let mut rows1: Vec<f64> = Vec::new();
        let mut rows2: Vec<f64> = Vec::new();
        let mut rowsk: Vec<f64> = Vec::new();
        let (mut v1, mut v2, mut acc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let ni = inner.nodes.len();
        let (mut ys, mut cur, mut prev) = (vec![0.0; ni], vec![0.0; ni], vec![0.0; ni]);
        for (&r, &wr) in r_nodes.iter().zip(&r_weights) {
            if wr.is_nan() || wr <= 0.0 {
                continue;
            }
            let hr = env.h(r);
            for (&tp, &wp) in phi.nodes.iter().zip(&phi.weights) {
                let ph = qpi * (1.0 + tp);
                let (sp, cp) = ph.sin_cos();
                let gg = r * cp / std::f64::consts::SQRT_2;
                let g = std::f64::consts::SQRT_2 * r * sp;
                let ang = (sp * cp).powi(d as i32 - 1) * qpi * wp;
                for (&mu, &wm) in mu_nodes.iter().zip(&mu_weights) {
                    let base = gg * gg + 0.25 * g * g;
                    let c1sq = (base + gg * g * mu).max(0.0);
                    let c2sq = (base - gg * g * mu).max(0.0);
                    let e = hr - env.h(c1sq.sqrt()) - env.h(c2sq.sqrt());
                    let w = pair_const * wr * ang * wm * e.exp();
                    if w.is_nan() || w <= 0.0 {
                        continue;
                    }
                    poly.values(c1sq, &mut v1);
                    poly.values(c2sq, &mut v2);
                    acc.iter_mut().for_each(|a| *a = 0.0);
                    if d == 3 {
                        let c1g = gg * g * mu + 0.5 * g * g;
                        let p2 = (c1sq - be * c1g + 0.25 * be * be * g * g).max(0.0);
                        let rs = 0.5 * be * g;
                        let pr = p2.sqrt() * rs;
                        for (yj, &t) in ys.iter_mut().zip(&inner.nodes) {
                            *yj = (p2 + rs * rs - 2.0 * pr * t).max(0.0);
                        }
                        poly.weighted_sums(&ys, &inner.weights, &mut cur, &mut prev, &mut acc);
                        for k in 0..n {
                            acc[k] = 0.5 * std::f64::consts::PI * g * acc[k] - bd * g * v1[k];
                        }
                    } else {
                        let c1x = gg * mu + 0.5 * g;
                        let c1y = gg * (1.0 - mu * mu).max(0.0).sqrt();
                        for (yj, &u) in ys.iter_mut().zip(&inner.nodes) {
                            let cc = 1.0 - u * u;
                            let sc = u * cc.max(0.0).sqrt();
                            let c1y_ = g * (c1x * cc + c1y * sc);
                            *yj = (c1sq - 2.0 * be * c1y_ + be * be * g * g * cc).max(0.0);
                        }
                        poly.weighted_sums(&ys, &inner.weights, &mut cur, &mut prev, &mut acc);
                        for k in 0..n {
                            acc[k] = g * acc[k] - bd * g * v1[k];
                        }
                    }
                    wt.push(w);
                    rows1.extend_from_slice(&v1);
                    rows2.extend_from_slice(&v2);
                    rowsk.extend_from_slice(&acc);
                }
            }
        }
        Ok(Self {
            d,
            n,
            env,
            poly,
            c1d,
            w1d,
            q1d,
            drift,
            q1: rows1,
            q2: rows2,
            kern: rowsk,
            wt,
        })
    }

    /// chi~(c) = sum_n b_n q_n at the pair points (c1 and c2).
    fn pair_values(&self, b: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let np = self.wt.len();
        let mut v1 = vec![0.0; np];
        let mut v2 = vec![0.0; np];
        let n = self.n;
        for p in 0..np {
            let (r1, r2) = (&self.q1[p * n..(p + 1) * n], &self.q2[p * n..(p + 1) * n]);
            let (mut s1, mut s2) = (0.0, 0.0);
            for k in 0..n {
                s1 += b[k] * r1[k];
                s2 += b[k] * r2[k];
            }
            v1[p] = s1;
            v2[p] = s2;
        }
        (v1, v2)
    }

    /// F_k = <q_k, J[chi, chi]>, k < N.
    fn collision(&self, b: &[f64]) -> Vec<f64> {
        let (v1, v2) = self.pair_values(b);
        let n = self.n;
        let mut f = vec![0.0; n];
        for p in 0..self.wt.len() {
            let s = self.wt[p] * v1[p] * v2[p];
            for (fk, kk) in f.iter_mut().zip(&self.kern[p * n..(p + 1) * n]) {
                *fk += s * kk;
            }
        }
        f
    }

    /// F and its Jacobian dF_k/db_m.
    fn collision_and_jacobian(&self, b: &[f64]) -> (Vec<f64>, Mat<f64>) {
        let (v1, v2) = self.pair_values(b);
        let np = self.wt.len();
        let n = self.n;
        let mut m = vec![0.0; np * n];
        let mut f = vec![0.0; n];
        for p in 0..np {
            let (a, c) = (self.wt[p] * v2[p], self.wt[p] * v1[p]);
            let r = p * n..(p + 1) * n;
            for ((mj, q1), q2) in m[r.clone()]
                .iter_mut()
                .zip(&self.q1[r.clone()])
                .zip(&self.q2[r.clone()])
            {
                *mj = a * q1 + c * q2;
            }
            let s = c * v2[p];
            for (fk, kk) in f.iter_mut().zip(&self.kern[r]) {
                *fk += s * kk;
            }
        }
        // (point, index) row-major is (index, point) column-major: kern^T is n x np
        let kt = faer::MatRef::from_column_major_slice(&self.kern, n, np);
        let mt = faer::MatRef::from_column_major_slice(&m, n, np);
        let mut jac = Mat::<f64>::zeros(n, n);
        matmul(
            jac.as_mut(),
            Accum::Replace,
            kt,
            mt.transpose(),
            1.0,
            Par::Seq,
        );
        (f, jac)
    }

    /// G_k = <q_k, div(c chi)> = -sum_n D_kn b_n.
    fn drift(&self, b: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|k| -(0..self.n).map(|m| self.drift[k][m] * b[m]).sum::<f64>())
            .collect()
    }

    /// int chi f(c) dc on the 1D rule.
    fn integrate(&self, b: &[f64], f: impl Fn(f64) -> f64) -> f64 {
        (0..self.c1d.len())
            .map(|i| {
                let chi: f64 = b.iter().zip(&self.q1d[i]).map(|(x, y)| x * y).sum();
                self.w1d[i] * chi * f(self.c1d[i])
            })
            .sum()
    }

    /// b_m = int chi0 q_m for chi0 = M (1 + a2 S_2) (first Sonine), the starting point.
    fn project_first_sonine(&self, a2: f64) -> Vec<f64> {
        let df = self.d as f64;
        let norm = std::f64::consts::PI.powf(-df / 2.0);
        let mut s = [0.0; 3];
        (0..self.n)
            .map(|m| {
                (0..self.c1d.len())
                    .map(|i| {
                        let c = self.c1d[i];
                        let x = c * c;
                        sonine_values(self.d, x, &mut s);
                        // w1d carries w(c) = exp(-h): chi0/w = norm exp(h - x)(1 + a2 S_2)
                        let chi0_w = norm * (self.env.h(c) - x).exp() * (1.0 + a2 * s[2]);
                        self.w1d[i] * chi0_w * self.q1d[i][m]
                    })
                    .sum()
            })
            .collect()
    }
}

/// The radial cooling state at one (d, alpha, grid) (module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RadialState {
    /// Dimension.
    pub d: usize,
    /// Coefficient of normal restitution.
    pub alpha: f64,
    /// The grid.
    pub grid: RadialGrid,
    /// The envelope's tail slope A_w (infinite at alpha = 1: the Maxwellian envelope).
    #[serde(skip)]
    pub envelope_slope: f64,
    /// Cooling rate zeta0 = -(2/d) int c^2 J[chi, chi], units v0/l.
    pub zeta0: f64,
    /// Coefficients b_n of chi = w sum_n b_n q_n(c^2).
    pub coefficients: Vec<f64>,
    /// Newton residual max_k |(zeta0/2) G_k - F_k|, k = 2..N-1.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    #[serde(skip)]
    poly: Orthonormal,
    #[serde(skip)]
    rule: (Vec<f64>, Vec<f64>),
}

impl RadialState {
    fn chi_tilde(&self, x: f64) -> f64 {
        let mut v = vec![0.0; self.coefficients.len()];
        self.poly.values(x, &mut v);
        v.iter().zip(&self.coefficients).map(|(a, b)| a * b).sum()
    }

    fn h(&self, c: f64) -> f64 {
        Envelope {
            a: self.envelope_slope,
        }
        .h(c)
    }

    /// chi(c) at speed c (scaled units, int chi dc = 1).
    pub fn chi(&self, c: f64) -> f64 {
        (-self.h(c)).exp() * self.chi_tilde(c * c)
    }

    /// int chi f(|c|) dc (the 1D rule of the solution).
    pub fn average(&self, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (c, w) = &self.rule;
        c.iter()
            .zip(w)
            .map(|(&c, &w)| w * (-self.h(c)).exp() * self.chi_tilde(c * c) * f(c))
            .sum()
    }

    /// Sonine coefficient a_k = <S_k(c^2)>/N_k, N_k = Gamma(k + d/2)/(k! Gamma(d/2)), of the
    /// state (a_0 = 1, a_1 = 0 by the normalisation), k = 0..=[`MAX_SONINE`].
    pub fn sonine(&self, k: usize) -> Result<f64> {
        if k > MAX_SONINE {
            return Err(SonineError::InvalidParameter(format!(
                "Sonine index {k} above the radial limit {MAX_SONINE}"
            )));
        }
        let d = self.d;
        let a = d as f64 / 2.0 - 1.0;
        let nk = (libm::lgamma(k as f64 + a + 1.0)
            - libm::lgamma(k as f64 + 1.0)
            - libm::lgamma(a + 1.0))
        .exp();
        let mut s = vec![0.0; k + 1];
        let v = self.average(|c| {
            sonine_values(d, c * c, &mut s);
            s[k]
        });
        Ok(v / nk)
    }

    /// The local tail slope -d ln chi/dc at c (central difference of ln chi; None where chi is
    /// not positive).
    pub fn local_slope(&self, c: f64) -> Option<f64> {
        let e = 1e-4 * c.max(1.0);
        let (a, b) = (self.chi(c + e), self.chi(c - e));
        (a > 0.0 && b > 0.0).then(|| -(a.ln() - b.ln()) / (2.0 * e))
    }

    /// The asymptotic tail slope A = 2 b_d/zeta0 of chi ~ exp(-A c) (docs/theory.md section 2),
    /// with this state's zeta0 (infinite at alpha = 1).
    pub fn asymptotic_slope(&self) -> f64 {
        2.0 * b_d(self.d) / self.zeta0
    }
}

/// The envelope's slope over the asymptotic one: A_w = ENVELOPE_FACTOR 2 b_d/zeta0. Any factor
/// in (1/2, 2) keeps chi/w square integrable; 1.5 converges fastest in N among the factors
/// measured (1.0, 1.4, 1.8 at alpha = 0.1): the local slope of chi over the bulk, where the
/// moments live, is steeper than its asymptote (docs/theory.md section 2.1).
pub const ENVELOPE_FACTOR: f64 = 1.5;

/// The default envelope slope A_w = [`ENVELOPE_FACTOR`] 2 b_d/zeta0 with zeta0 from (2.7)
/// (first Sonine); infinite (the Maxwellian envelope) at alpha = 1.
pub fn default_envelope(d: usize, alpha: f64) -> Result<f64> {
    let z = zeta0_first_sonine(d, alpha)?;
    Ok(if z <= 1e-14 {
        f64::INFINITY
    } else {
        ENVELOPE_FACTOR * 2.0 * b_d(d) / z
    })
}

/// Solve the radial HCS at (d, alpha) on `grid` with the default envelope (module docs).
///
/// Errors: invalid d, alpha or grid; Newton without convergence (`NoConvergence`).
pub fn solve(d: usize, alpha: f64, grid: RadialGrid) -> Result<RadialState> {
    solve_with_envelope(d, alpha, grid, default_envelope(d, alpha)?)
}

/// Solve with a given envelope slope A_w > 0 (infinite: the Maxwellian envelope).
pub fn solve_with_envelope(
    d: usize,
    alpha: f64,
    grid: RadialGrid,
    a_w: f64,
) -> Result<RadialState> {
    check_dim(d)?;
    check_alpha(alpha)?;
    grid.validate()?;
    if a_w.is_nan() || a_w <= 0.0 {
        return Err(SonineError::InvalidParameter(format!(
            "envelope slope must be positive, got {a_w}"
        )));
    }
    let pb = Problem::new(d, alpha, grid, a_w)?;
    let n = pb.n;
    let a2 = crate::model::reference::a2_first_sonine(d, alpha)?;
    let mut b = pb.project_first_sonine(a2);
    // the normalisation fixes b_0, b_1 (q_0, q_1 span 1 and c^2)
    let m0: Vec<f64> = (0..n).map(|k| pb.integrate(&unit(n, k), |_| 1.0)).collect();
    let m1: Vec<f64> = (0..n)
        .map(|k| pb.integrate(&unit(n, k), |c| c * c))
        .collect();
    let fix = |b: &mut [f64]| {
        let r0 = 1.0 - (2..n).map(|k| m0[k] * b[k]).sum::<f64>();
        let r1 = 0.5 * d as f64 - (2..n).map(|k| m1[k] * b[k]).sum::<f64>();
        let det = m0[0] * m1[1] - m0[1] * m1[0];
        b[0] = (r0 * m1[1] - m0[1] * r1) / det;
        b[1] = (m0[0] * r1 - m1[0] * r0) / det;
    };
    fix(&mut b);
    let residual = |b: &[f64], f: &[f64]| -> (Vec<f64>, f64, Vec<f64>) {
        let g = pb.drift(b);
        let z = 2.0 * f[1] / g[1];
        ((2..n).map(|k| 0.5 * z * g[k] - f[k]).collect(), z, g)
    };
    let norm = |r: &[f64]| r.iter().fold(0.0f64, |x, y| x.max(y.abs()));
    let mut it = 0;
    let (mut f, mut jf) = pb.collision_and_jacobian(&b);
    let (mut r, mut z, mut g) = residual(&b, &f);
    let tol = 1e-14;
    while it < 40 && norm(&r) > tol {
        it += 1;
        let m = n - 2;
        let g1 = g[1];
        let mut jac = Mat::<f64>::zeros(m, m);
        for i in 2..n {
            for mm in 2..n {
                let dz = 2.0 * jf[(1, mm)] / g1 + 2.0 * f[1] * pb.drift[1][mm] / (g1 * g1);
                jac[(i - 2, mm - 2)] = 0.5 * dz * g[i] - 0.5 * z * pb.drift[i][mm] - jf[(i, mm)];
            }
        }
        let rhs = Mat::<f64>::from_fn(m, 1, |i, _| -r[i]);
        use faer::prelude::Solve;
        let step = jac.partial_piv_lu().solve(&rhs);
        let r0 = norm(&r);
        let mut lam = 1.0;
        loop {
            let mut trial = b.clone();
            for i in 0..m {
                trial[i + 2] += lam * step[(i, 0)];
            }
            fix(&mut trial);
            let ft = pb.collision(&trial);
            let (rt, _, _) = residual(&trial, &ft);
            if norm(&rt) < r0 || lam < 1e-3 {
                b = trial;
                break;
            }
            lam *= 0.5;
        }
        (f, jf) = pb.collision_and_jacobian(&b);
        (r, z, g) = residual(&b, &f);
        if b.iter().any(|x| !x.is_finite()) {
            break;
        }
        let size = (0..m).fold(0.0f64, |x, i| x.max(step[(i, 0)].abs()));
        if lam * size < 1e-15 {
            break;
        }
    }
    let res = norm(&r);
    if !res.is_finite() || res > 1e-10 {
        return Err(SonineError::NoConvergence(format!(
            "radial HCS Newton at d = {d}, alpha = {alpha}, N = {n}: residual {res:e} after {it} steps"
        )));
    }
    Ok(RadialState {
        d,
        alpha,
        grid,
        envelope_slope: a_w,
        zeta0: z,
        coefficients: b,
        residual: res,
        iterations: it,
        poly: pb.poly.clone(),
        rule: (
            pb.c1d.clone(),
            pb.w1d
                .iter()
                .zip(&pb.c1d)
                .map(|(w, c)| w * pb.env.h(*c).exp())
                .collect(),
        ),
    })
}

/// A number of the radial study with its bar: the fine grid's value and |fine - coarse|.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RadialValue {
    /// The value on the fine grid.
    pub value: f64,
    /// |value(fine) - value(coarse)|: the grid-convergence bar.
    pub error: f64,
}

/// The tail of chi: its asymptotic slope and the local slopes of the solution.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RadialTail {
    /// A = 2 b_d/zeta0 of chi ~ exp(-A c) (loss term against the drift, docs/theory.md
    /// section 2), with the radial zeta0; None at alpha = 1 (Gaussian tail).
    pub asymptotic: Option<f64>,
    /// (c, -d ln chi/dc with its bar) at c = 2, 4, 6, 8 (units 1/v0).
    pub local: Vec<(f64, RadialValue)>,
}

/// The verdict of the radial study: `converged` when every bar is within the tolerance,
/// otherwise `flagged` with the quantities above it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RadialVerdict {
    /// "converged" or "flagged".
    pub status: &'static str,
    /// The relative tolerance the bars were held to.
    pub tolerance: f64,
    /// The quantities whose bar exceeds the tolerance (their names: zeta0, a2, ...).
    pub flagged: Vec<String>,
}

/// The radial cooling state at (d, alpha) with grid-convergence bars (module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RadialStudy {
    /// Dimension.
    pub d: usize,
    /// Coefficient of normal restitution.
    pub alpha: f64,
    /// The fine grid (the values).
    pub grid: RadialGrid,
    /// The coarse grid (the bars).
    pub coarse: RadialGrid,
    /// The envelope slope A_w used on both grids (None: the Maxwellian envelope, alpha = 1).
    pub envelope_slope: Option<f64>,
    /// Cooling rate zeta0 (units v0/l).
    pub zeta0: RadialValue,
    /// Sonine coefficients a_2..a_K (index k - 2), dimensionless.
    pub a: Vec<RadialValue>,
    /// The tail.
    pub tail: RadialTail,
    /// Newton iterations on the fine grid.
    pub iterations: usize,
    /// The verdict on the bars.
    pub verdict: RadialVerdict,
    /// The fine-grid state (chi on request).
    #[serde(skip)]
    pub state: RadialState,
}

/// Default relative tolerance of the radial study's bars.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// Solve on `grid` and on [`RadialGrid::coarser`] and report zeta0, a_2..a_K and the tail with
/// bars |fine - coarse| (module docs). A bar above `tolerance` (relative: to zeta0, to
/// max(|a_k|, |a_2|, |a_3|) for a_k, to the slope) flags the quantity.
///
/// Errors: invalid d, alpha or grid; K outside 2..=[`RadialGrid::max_sonine`] (one line naming
/// the limit); a non-positive or non-finite tolerance; Newton failures.
pub fn study(
    d: usize,
    alpha: f64,
    terms: usize,
    grid: RadialGrid,
    tolerance: f64,
) -> Result<RadialStudy> {
    check_dim(d)?;
    check_alpha(alpha)?;
    grid.validate()?;
    let kmax = grid.max_sonine();
    if !(2..=kmax).contains(&terms) {
        return Err(SonineError::InvalidParameter(format!(
            "K = {terms} outside what the radial grid supports: 2..={kmax} (N = {}, the basis size, limits K to N - 1 and at most {MAX_SONINE})",
            grid.basis
        )));
    }
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(SonineError::InvalidParameter(format!(
            "tolerance must be positive and finite, got {tolerance}"
        )));
    }
    let a_w = default_envelope(d, alpha)?;
    let coarse = grid.coarser();
    let fine = solve_with_envelope(d, alpha, grid, a_w)?;
    let rough = solve_with_envelope(d, alpha, coarse, a_w)?;
    let pair = |x: f64, y: f64| RadialValue {
        value: x,
        error: (x - y).abs(),
    };
    let zeta0 = pair(fine.zeta0, rough.zeta0);
    let a = (2..=terms)
        .map(|k| Ok(pair(fine.sonine(k)?, rough.sonine(k)?)))
        .collect::<Result<Vec<_>>>()?;
    let local = [2.0, 4.0, 6.0, 8.0]
        .iter()
        .filter_map(|&c| match (fine.local_slope(c), rough.local_slope(c)) {
            (Some(x), Some(y)) => Some((c, pair(x, y))),
            _ => None,
        })
        .collect();
    let tail = RadialTail {
        asymptotic: (fine.zeta0 > 1e-12).then(|| fine.asymptotic_slope()),
        local,
    };
    let mut flagged = Vec::new();
    // bars at rounding level (the Maxwellian at alpha = 1) are never flagged
    let floor = 1e-10;
    if zeta0.error > floor && zeta0.error > tolerance * zeta0.value.abs() {
        flagged.push("zeta0".to_string());
    }
    let scale = a.iter().take(2).fold(0.0f64, |m, x| m.max(x.value.abs()));
    for (i, x) in a.iter().enumerate() {
        if x.error > floor && x.error > tolerance * x.value.abs().max(scale) {
            flagged.push(format!("a{}", i + 2));
        }
    }
    Ok(RadialStudy {
        d,
        alpha,
        grid,
        coarse,
        envelope_slope: a_w.is_finite().then_some(a_w),
        zeta0,
        a,
        tail,
        iterations: fine.iterations,
        verdict: RadialVerdict {
            status: if flagged.is_empty() {
                "converged"
            } else {
                "flagged"
            },
            tolerance,
            flagged,
        },
        state: fine,
    })
}

/// The radial state on [`RadialGrid::DEFAULT`] at (d, alpha), solved once per process and kept
/// (the `radial:K` references of every K and their neighbours share it).
///
/// Errors: as [`solve`].
pub fn cached(d: usize, alpha: f64) -> Result<std::sync::Arc<RadialState>> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, OnceLock};
    type Cache = Mutex<HashMap<(usize, u64), Arc<RadialState>>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    let key = (d, alpha.to_bits());
    if let Some(s) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(s.clone());
    }
    let s = Arc::new(solve(d, alpha, RadialGrid::DEFAULT)?);
    let mut map = cache.lock().unwrap_or_else(|e| e.into_inner());
    if map.len() > 256 {
        map.clear();
    }
    map.insert(key, s.clone());
    Ok(s)
}

fn unit(n: usize, k: usize) -> Vec<f64> {
    let mut v = vec![0.0; n];
    v[k] = 1.0;
    v
}
