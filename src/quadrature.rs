//! Gauss quadrature rules with full double-precision accuracy up to [`MAX_NODES`] nodes.
//!
//! Every rule is an `n`-point Gauss rule, `sum_i w_i f(x_i) ~ int w(x) f(x) dx`, exact for
//! polynomials of degree `<= 2n - 1`:
//!
//! | function           | weight `w(x)`                   | support       |
//! |--------------------|---------------------------------|---------------|
//! | [`gauss_hermite`]  | `exp(-x^2)`                     | `(-inf, inf)` |
//! | [`gauss_legendre`] | `1`                             | `[-1, 1]`     |
//! | [`gauss_laguerre`] | `x^a exp(-x)`, any `a > -1`     | `[0, inf)`    |
//!
//! Method. Each rule comes from the three-term recurrence of its orthogonal polynomials
//! (closed form for Hermite, Legendre, Laguerre). The eigenvalues of the Jacobi matrix
//! (implicit QL, eigenvalues only) are only initial guesses: every node is polished by Newton
//! iteration on `p_n`, evaluated with its derivative by the orthonormal recurrence (never
//! through monomials), and each weight is the Christoffel number
//! `w_i = mu_0 / sum_{k<n} p_k(x_i)^2`, accumulated with exact power-of-two rescaling (a
//! tracked binary exponent, i.e. in log space) so that nothing overflows and the tiny tail
//! weights keep full relative accuracy; a first-order correction removes the error that
//! the rounding of `x_i` to `f64` would otherwise cause in `w_i`. For the weights on
//! `[0, inf)` the three-term recurrence has only absolute accuracy near the hard edge `x = 0`,
//! so there the nodes get a second Newton pass on `det(J - x I)` in the qd form `J = L D L^T`
//! (stationary qd transform, mixed relatively stable), and the weights near 0 come from the
//! twisted-factorisation eigenvector (products only). Against double-double references all
//! nodes are within a few ulps and all weights within ~2e-14 relative.
//!
//! Golub-Welsch alone (weights from the first eigenvector components) is not used because it
//! yields weights with an absolute error of order `eps * mu_0`: the tail weights of Hermite and
//! Laguerre rules with more than ~40 nodes lie far below that and come out with relative
//! errors 1e-2 .. 1e6.
//!
//! Range. With [`MAX_NODES`] = 256 every rule integrates every monomial of degree `<= 2n - 1`
//! to better than 1e-13 relative error (measured: <= 5e-14 for all `n <= 256`). Beyond
//! `n ~ 270` the Laguerre weights that carry the top moments (nodes near `x ~ 2n`) fall below
//! the `f64` range. Within the range the Hermite and Legendre weights are normal
//! numbers; Laguerre weights at nodes beyond `x ~ 740` (present for `n >~ 170`) are returned
//! correctly rounded, i.e. subnormal or `0.0`. They matter only for integrands exceeding
//! ~1e290 at those nodes.
//!
//! Built rules are kept in a small thread-safe cache and returned as clones.

use crate::error::{Result, SonineError};
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// Largest supported number of nodes for every rule.
pub const MAX_NODES: usize = 256;

/// A Gauss rule: `sum_i weights[i] * f(nodes[i])` approximates `int w(x) f(x) dx`;
/// exact for polynomials of degree `<= 2n - 1`, where `n = len()`.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussRule {
    /// Nodes, strictly ascending.
    pub nodes: Vec<f64>,
    /// Weights (Christoffel numbers), positive (or underflowed to `0.0`, see module docs).
    pub weights: Vec<f64>,
}

impl GaussRule {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True if the rule has no nodes (never the case for rules built by this module).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// `sum_i weights[i] * f(nodes[i])`. Nodes whose weight underflowed to `0.0` are skipped
    /// (`f` is not evaluated there), so `f` may overflow far out in the tail.
    pub fn integrate(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.nodes
            .iter()
            .zip(&self.weights)
            .filter(|(_, &w)| w != 0.0)
            .map(|(&x, &w)| w * f(x))
            .sum()
    }
}

/// Gauss-Hermite rule for the weight `exp(-x^2)` on `(-inf, inf)`; `n` nodes, ascending and
/// exactly symmetric (`x_i = -x_{n-1-i}`, equal weights); exact for degree `<= 2n - 1`.
///
/// Errors: [`SonineError::InvalidOrder`] for `n = 0` or `n > MAX_NODES`.
pub fn gauss_hermite(n: usize) -> Result<GaussRule> {
    check_order(n)?;
    cached(Key::Hermite(n), || {
        let alpha = vec![0.0; n];
        let beta: Vec<f64> = (0..n)
            .map(|k| {
                if k == 0 {
                    std::f64::consts::PI.sqrt()
                } else {
                    0.5 * k as f64
                }
            })
            .collect();
        rule_from_recurrence(&alpha, &beta, Shape::Symmetric)
    })
}

/// Gauss-Legendre rule for the weight `1` on `[-1, 1]`; `n` nodes, ascending and exactly
/// symmetric; exact for degree `<= 2n - 1`.
///
/// Errors: [`SonineError::InvalidOrder`] for `n = 0` or `n > MAX_NODES`.
pub fn gauss_legendre(n: usize) -> Result<GaussRule> {
    check_order(n)?;
    cached(Key::Legendre(n), || {
        let alpha = vec![0.0; n];
        let beta: Vec<f64> = (0..n)
            .map(|k| {
                if k == 0 {
                    2.0
                } else {
                    let k2 = (k * k) as f64;
                    k2 / (4.0 * k2 - 1.0)
                }
            })
            .collect();
        rule_from_recurrence(&alpha, &beta, Shape::Symmetric)
    })
}

/// Generalized Gauss-Laguerre rule for the weight `x^a exp(-x)` on `[0, inf)`, any `a > -1`;
/// `n` nodes, ascending, all positive; exact for degree `<= 2n - 1`.
///
/// Errors: [`SonineError::InvalidOrder`] for `n = 0` or `n > MAX_NODES`;
/// [`SonineError::InvalidParameter`] for `a <= -1`, NaN, or `a` so large that
/// `Gamma(a + 1)` (the sum of the weights) overflows (`a >~ 170.6`).
pub fn gauss_laguerre(n: usize, a: f64) -> Result<GaussRule> {
    check_order(n)?;
    if !(a.is_finite() && a > -1.0) {
        return Err(SonineError::InvalidParameter(format!(
            "Laguerre exponent a must be finite and > -1, got {a}"
        )));
    }
    let mu0 = libm::tgamma(a + 1.0);
    if !(mu0.is_finite() && mu0 > 0.0) {
        return Err(SonineError::InvalidParameter(format!(
            "Laguerre exponent a = {a} too large: Gamma(a + 1) overflows"
        )));
    }
    cached(Key::Laguerre(n, a.to_bits()), || {
        let alpha: Vec<f64> = (0..n).map(|k| 2.0 * k as f64 + a + 1.0).collect();
        let beta: Vec<f64> = (0..n)
            .map(|k| {
                if k == 0 {
                    mu0
                } else {
                    k as f64 * (k as f64 + a)
                }
            })
            .collect();
        // Exact qd variables: q_k = k + a, e_k = k.
        let qd = Qd {
            d: (0..n).map(|k| (k + 1) as f64 + a).collect(),
            e: (1..n).map(|k| k as f64).collect(),
        };
        rule_from_recurrence(&alpha, &beta, Shape::Positive(qd))
    })
}

// ---------------------------------------------------------------------------------------------
// Input checks and cache.

fn check_order(n: usize) -> Result<()> {
    if n == 0 || n > MAX_NODES {
        Err(SonineError::InvalidOrder {
            got: n,
            max: MAX_NODES,
        })
    } else {
        Ok(())
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Hermite(usize),
    Legendre(usize),
    Laguerre(usize, u64),
}

/// Bound on the number of cached rules (the cache is cleared when it is exceeded).
const CACHE_CAP: usize = 2048;

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn cached(key: Key, build: impl FnOnce() -> Result<GaussRule>) -> Result<GaussRule> {
    static CACHE: OnceLock<Mutex<HashMap<Key, GaussRule>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(rule) = lock(cache).get(&key) {
        return Ok(rule.clone());
    }
    // Built outside the lock: concurrent first requests may both build (deterministically).
    let rule = build()?;
    let mut map = lock(cache);
    if map.len() >= CACHE_CAP {
        map.clear();
    }
    map.insert(key, rule.clone());
    Ok(rule)
}

// ---------------------------------------------------------------------------------------------
// Rule from recurrence coefficients.

/// Rescaling threshold for the recurrence (values are multiplied by `2^-SCALE_EXP` when they
/// exceed `2^SCALE_EXP`; powers of two keep the rescaling exact).
const SCALE_EXP: i32 = 300;

/// Orthonormal recurrence (for the measure normalised to unit mass) at `x`.
struct Eval {
    /// `sqrt(b_n) p_n(x) 2^-e`.
    p: f64,
    /// Its derivative (same scale).
    dp: f64,
    /// `2^-2e sum_{k<n} p_k(x)^2`, the reciprocal Christoffel function.
    s: f64,
    /// `2^-2e d/dx sum_{k<n} p_k(x)^2`.
    ds: f64,
    /// Binary scale exponent.
    e: i32,
}

fn eval_orthonormal(alpha: &[f64], sb: &[f64], x: f64) -> Eval {
    let n = alpha.len();
    let big = libm::scalbn(1.0, SCALE_EXP);
    let down = libm::scalbn(1.0, -SCALE_EXP);
    let down2 = down * down;
    let (mut p0, mut p1) = (0.0_f64, 1.0_f64); // p_{k-1}, p_k
    let (mut d0, mut d1) = (0.0_f64, 0.0_f64);
    let (mut s, mut ds) = (1.0_f64, 0.0_f64);
    let mut e = 0_i32;
    for k in 0..n {
        let t = x - alpha[k];
        let next = if k + 1 < n { sb[k + 1] } else { 1.0 };
        let p2 = (t * p1 - sb[k] * p0) / next;
        let d2 = (p1 + t * d1 - sb[k] * d0) / next;
        p0 = p1;
        p1 = p2;
        d0 = d1;
        d1 = d2;
        if k + 1 < n {
            s += p1 * p1;
            ds += 2.0 * p1 * d1;
        }
        if p1.abs() > big || d1.abs() > big {
            p0 *= down;
            p1 *= down;
            d0 *= down;
            d1 *= down;
            s *= down2;
            ds *= down2;
            e += SCALE_EXP;
        }
    }
    Eval {
        p: p1,
        dp: d1,
        s,
        ds,
        e,
    }
}

/// Newton iteration for the root of `p_n` near `x0`, required to stay inside `(lo, hi)`.
fn newton(alpha: &[f64], sb: &[f64], x0: f64, lo: f64, hi: f64) -> Result<f64> {
    let mut x = x0;
    let mut last = f64::INFINITY;
    for _ in 0..100 {
        let ev = eval_orthonormal(alpha, sb, x);
        if ev.p == 0.0 {
            return Ok(x);
        }
        let dx = ev.p / ev.dp;
        if !dx.is_finite() {
            break;
        }
        x -= dx;
        if !(x > lo && x < hi) {
            break;
        }
        let adx = dx.abs();
        // Converged to the last bit, or stalled at the rounding-noise floor.
        if adx <= 2.0 * f64::EPSILON * x.abs() || (adx >= last && adx <= 1e-11 * x.abs()) {
            return Ok(x);
        }
        last = adx;
    }
    Err(SonineError::NoConvergence(format!(
        "Newton iteration for a Gauss node near {x0} (n = {})",
        alpha.len()
    )))
}

/// Christoffel number `mu_0 / sum_{k<n} p_k(x)^2` at a polished root `x` of `p_n`.
///
/// First-order correction to the exact root `x* = x - delta`, `delta = p_n/p_n'(x)`:
/// `lambda(x*) = lambda(x) (1 + delta S'/S)`, `S = 1/lambda`. It removes the error caused by
/// the rounding of `x`, which `|S'/S|` (~ `n^2` near the ends of a finite interval, ~ `x` in
/// the tails) would amplify.
fn christoffel_weight(alpha: &[f64], sb: &[f64], mu0: f64, x: f64) -> f64 {
    let ev = eval_orthonormal(alpha, sb, x);
    let corr = if ev.dp != 0.0 {
        (ev.p / ev.dp) * (ev.ds / ev.s)
    } else {
        0.0
    };
    // A converged node needs a correction of rounding size only; never trust a large one.
    let corr = if corr.abs() <= 1e-8 { corr } else { 0.0 };
    // w = mu0 / (s 2^2e), with the exponent of mu0 folded in so that nothing overflows.
    let (m0, e0) = libm::frexp(mu0);
    libm::scalbn(m0 / ev.s * (1.0 + corr), e0 - 2 * ev.e)
}

/// qd representation `J = L D L^T` of a positive definite Jacobi matrix (unit lower
/// bidiagonal `L`): pivots `d[k] = q_{k+1}` and `e[k] = e_{k+1} = l_k^2 d_k` (`k < n - 1`), so
/// that `alpha_0 = q_1`, `alpha_k = q_{k+1} + e_k`, `beta_k = q_k e_k`. Unlike
/// `(alpha, beta)`, it determines even the smallest eigenvalues to full relative accuracy.
struct Qd {
    d: Vec<f64>,
    e: Vec<f64>,
}

/// Stationary qd transform `J - x I = L+ D+ L+^T`: stores the pivots `D+` in `piv` and
/// returns `d/dx ln|det(J - x I)| = sum_k d+_k' / d+_k`. Mixed relatively stable.
fn qd_pivots(qd: &Qd, x: f64, piv: &mut [f64]) -> f64 {
    let n = qd.d.len();
    let (mut s, mut ds, mut g) = (-x, -1.0_f64, 0.0_f64);
    for (k, pk) in piv.iter_mut().enumerate().take(n) {
        let dp = qd.d[k] + s;
        *pk = dp;
        g += ds / dp;
        if k + 1 < n {
            let t = qd.e[k] / dp;
            ds = t * ds * (qd.d[k] / dp) - 1.0;
            s = t * s - x;
        }
    }
    g
}

/// Newton polishing of a node `x0` (already accurate to ~1e-13) on `det(J - x I)` in qd form;
/// `None` (caller keeps `x0`) on any breakdown.
fn qd_newton(qd: &Qd, x0: f64, lo: f64, hi: f64, piv: &mut [f64]) -> Option<f64> {
    let mut x = x0;
    let mut last = f64::INFINITY;
    for _ in 0..20 {
        let dx = 1.0 / qd_pivots(qd, x, piv);
        if !dx.is_finite() {
            return None;
        }
        x -= dx;
        if !(x > lo && x < hi) || (x - x0).abs() > 1e-9 * x0.abs() {
            return None;
        }
        let adx = dx.abs();
        if adx <= 2.0 * f64::EPSILON * x.abs() || (adx >= last && adx <= 1e-11 * x.abs()) {
            return Some(x);
        }
        last = adx;
    }
    None
}

/// Weight `mu_0 z_0^2 / |z|^2` at a root `x`, from the eigenvector `z` of the twisted
/// factorisation at the last index (`z_{n-1} = 1`, `z_k = -l+_k z_{k+1}`): products of
/// mixed-relatively accurate factors only, so relative accuracy is kept near `x = 0`.
fn qd_weight(qd: &Qd, mu0: f64, x: f64, piv: &mut [f64]) -> Option<f64> {
    let n = qd.d.len();
    qd_pivots(qd, x, piv);
    // zeta_k = z_k^2 = m 2^ez; running sum S = sm 2^es.
    let (mut m, mut ez) = (0.5_f64, 1_i32);
    let (mut sm, mut es) = (0.5_f64, 1_i32);
    for k in (0..n.saturating_sub(1)).rev() {
        m *= (qd.d[k] / piv[k]) * (qd.e[k] / piv[k]);
        if !(m.is_finite() && m > 0.0) {
            return None;
        }
        let (mm, de) = libm::frexp(m);
        m = mm;
        ez += de;
        let diff = ez - es;
        if diff > 0 {
            sm = libm::scalbn(sm, -diff) + m;
            es = ez;
        } else {
            sm += libm::scalbn(m, diff);
        }
        let (smm, dse) = libm::frexp(sm);
        sm = smm;
        es += dse;
    }
    let (m0, e0) = libm::frexp(mu0);
    let w = libm::scalbn(m0 * (m / sm), e0 + ez - es);
    (w.is_finite() && w >= 0.0).then_some(w)
}

/// Shape of the weight function, selecting how nodes and weights are polished.
enum Shape {
    /// Even weight (all `alpha = 0`): only the non-negative nodes are computed and mirrored.
    Symmetric,
    /// Support in `[0, inf)`: the nodes and weights are finished with the qd representation
    /// of the Jacobi matrix, which keeps full relative accuracy for nodes near 0.
    Positive(Qd),
}

/// Gauss rule from monic recurrence coefficients `alpha[k]`, `beta[k]` (`k < n`,
/// `beta[0] = mu_0`, the total mass).
fn rule_from_recurrence(alpha: &[f64], beta: &[f64], shape: Shape) -> Result<GaussRule> {
    let symmetric = matches!(shape, Shape::Symmetric);
    let n = alpha.len();
    let mu0 = beta[0];
    let sb: Vec<f64> = (0..n)
        .map(|k| if k == 0 { 0.0 } else { beta[k].sqrt() })
        .collect();
    // Initial guesses: eigenvalues of the Jacobi matrix.
    let mut guess = alpha.to_vec();
    let mut off: Vec<f64> = (0..n)
        .map(|k| if k + 1 < n { sb[k + 1] } else { 0.0 })
        .collect();
    tridiag_eigenvalues(&mut guess, &mut off)?;
    guess.sort_by(f64::total_cmp);
    if symmetric {
        for i in 0..n / 2 {
            let g = 0.5 * (guess[n - 1 - i] - guess[i]);
            guess[i] = -g;
            guess[n - 1 - i] = g;
        }
        if n % 2 == 1 {
            guess[n / 2] = 0.0;
        }
    }
    let first = if symmetric { n / 2 } else { 0 };
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let mut pivots = vec![0.0; n];
    let x_top = guess[n - 1];
    for i in first..n {
        let lo = if i == 0 {
            f64::NEG_INFINITY
        } else {
            0.5 * (guess[i - 1] + guess[i])
        };
        let hi = if i + 1 == n {
            f64::INFINITY
        } else {
            0.5 * (guess[i] + guess[i + 1])
        };
        let (x, w) = match &shape {
            Shape::Symmetric if n % 2 == 1 && i == n / 2 => {
                (0.0, christoffel_weight(alpha, &sb, mu0, 0.0))
            }
            Shape::Symmetric => {
                let x = newton(alpha, &sb, guess[i], lo, hi)?;
                (x, christoffel_weight(alpha, &sb, mu0, x))
            }
            Shape::Positive(qd) => {
                let x = newton(alpha, &sb, guess[i], lo, hi)?;
                let x = qd_newton(qd, x, lo.max(0.0), hi, &mut pivots).unwrap_or(x);
                // Near the hard edge x = 0 the three-term recurrence only has absolute
                // accuracy and the qd weight is the accurate one; further out the Christoffel
                // sum is (measured against double-double references: errors <~ 1e-14 each).
                let wq = if x < 0.1 * x_top {
                    qd_weight(qd, mu0, x, &mut pivots)
                } else {
                    None
                };
                (
                    x,
                    wq.unwrap_or_else(|| christoffel_weight(alpha, &sb, mu0, x)),
                )
            }
        };
        if !(w >= 0.0 && w.is_finite()) {
            return Err(SonineError::NoConvergence(format!(
                "Christoffel weight at node {x} is not finite (n = {n})"
            )));
        }
        nodes[i] = x;
        weights[i] = w;
    }
    if symmetric {
        for i in 0..n / 2 {
            nodes[i] = -nodes[n - 1 - i];
            weights[i] = weights[n - 1 - i];
        }
    }
    if nodes.windows(2).any(|p| p[0] >= p[1]) {
        return Err(SonineError::NoConvergence(format!(
            "Gauss nodes not strictly increasing after Newton polishing (n = {n})"
        )));
    }
    Ok(GaussRule { nodes, weights })
}

/// Eigenvalues of the symmetric tridiagonal matrix with diagonal `d` and off-diagonal
/// `e[i]` (coupling `i` and `i + 1`; `e[n-1]` is ignored), by the implicit QL method.
/// On return `d` holds the eigenvalues (unsorted); `e` is destroyed.
fn tridiag_eigenvalues(d: &mut [f64], e: &mut [f64]) -> Result<()> {
    let n = d.len();
    if n == 0 {
        return Ok(());
    }
    e[n - 1] = 0.0;
    for l in 0..n {
        let mut iter = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iter += 1;
            if iter > 60 {
                return Err(SonineError::LinearAlgebra(
                    "implicit QL for the Jacobi matrix did not converge".into(),
                ));
            }
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = g.hypot(1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0_f64, 1.0_f64, 0.0_f64);
            let mut deflated = false;
            let mut i = m;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let b = c * e[i];
                r = f.hypot(g);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    deflated = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
            }
            if deflated {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    Ok(())
}
