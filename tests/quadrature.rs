//! Accuracy and contract tests for `sonine::quadrature`.
//!
//! Kind: independent anchors and exact identities only: exact moments from Gamma functions,
//! orthonormality against recurrences coded here, double-double references computed here,
//! closed-form small rules. No value is pasted from this code's output.
//!
//! What the moment tests compare. For a rule with nodes `x_i`, weights `w_i` and a scale `s`
//! (a power of two, so `x_i / s` is exact), the computed scaled moment is
//! `q_j = sum_i w_i (x_i / s)^j` (compensated sum) and the exact one is `e_j = m_j / s^j`,
//! built by the exact moment recurrences (`m_{j+2} = (j+1)/2 m_j` for Hermite,
//! `m_j = (a+j) m_{j-1}` for Laguerre) from `Gamma`-function seeds. Every factor is O(1) and `s` is chosen from `lgamma` so that
//! `e_j` stays in range for all `j <= 2n - 1`; this avoids both the overflow of `x^239` or
//! `Gamma(240)` and the ~1e-13 absolute error that `exp(lgamma(..))` of an argument near
//! 1000 would carry. The error is `|q_j - e_j| / e_j`; for the odd moments of the symmetric
//! rules (exact value 0) it is `|q_j| / sum_i |w_i (x_i / s)^j|`.
//!
//! Monomial moments are blind to the extreme tail weights (the largest Hermite node carries
//! ~1e-17 of `m_{2n-1}`), so a second test checks discrete orthonormality,
//! `sum_i w_i p_j(x_i) p_l(x_i) = delta_jl` for `j, l < n`, with orthonormal `p_j` from
//! recurrences coded here independently. There the last node's weight enters at O(1/n), and a
//! perturbation of 1e-10 of that weight is detected (tested). This test is also the one that
//! sees errors near the hard edge `x = 0` of the Laguerre weight, where monomials are tiny but
//! orthonormal polynomials are large.
//!
//! Finally every node and weight of the Hermite, Legendre and Laguerre rules is compared with
//! a double-double reference (nodes to a few ulps relative, weights to 6e-14 relative).
//! For each kind of check a test asserts that a deliberately perturbed rule fails it.

use sonine::quadrature::*;
use sonine::SonineError;

/// Required worst relative moment error.
const TOL: f64 = 1e-13;
/// Required worst orthonormality defect.
const ORTHO_TOL: f64 = 1e-13;
const NS: [usize; 11] = [1, 2, 3, 5, 10, 20, 40, 60, 80, 100, 120];

// ----------------------------------------------------------------------------------------
// Helpers.

/// Neumaier-compensated sum.
fn comp_sum(it: impl IntoIterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0_f64, 0.0_f64);
    for v in it {
        let t = s + v;
        if s.abs() >= v.abs() {
            c += (s - t) + v;
        } else {
            c += (v - t) + s;
        }
        s = t;
    }
    s + c
}

/// `w * r^j` without intermediate overflow when the product is representable.
fn term(w: f64, r: f64, j: i32) -> f64 {
    let t = r.powi(j);
    if t.is_finite() {
        w * t
    } else {
        (w * r.powi(j / 2)) * r.powi(j - j / 2)
    }
}

/// Nearest power of two to `exp(ln_v)`.
fn pow2_near_exp(ln_v: f64) -> f64 {
    2f64.powi((ln_v / std::f64::consts::LN_2).round() as i32)
}

/// Scale `s` making `m_J / s^J ~ m_0`: `ln s = (ln m_J - ln m_0) / J`.
fn scale_for(ln_m0: f64, ln_mj: f64, j: usize) -> f64 {
    if j == 0 {
        1.0
    } else {
        pow2_near_exp((ln_mj - ln_m0) / j as f64)
    }
}

/// Worst relative moment error of `rule` against the scaled exact moments `exact[j] = m_j/s^j`
/// (`exact[j] == 0` marks an odd moment of a symmetric weight). NaN propagates to the result.
fn moment_error(rule: &GaussRule, exact: &[f64], s: f64) -> f64 {
    let mut worst = 0.0_f64;
    for (j, &e) in exact.iter().enumerate() {
        let terms: Vec<f64> = rule
            .nodes
            .iter()
            .zip(&rule.weights)
            .filter(|(_, &w)| w != 0.0)
            .map(|(&x, &w)| term(w, x / s, j as i32))
            .collect();
        let q = comp_sum(terms.iter().copied());
        let err = if e == 0.0 {
            let abs = comp_sum(terms.iter().map(|t| t.abs()));
            if abs == 0.0 {
                q.abs()
            } else {
                q.abs() / abs
            }
        } else {
            (q - e).abs() / e.abs()
        };
        if err.is_nan() || err > worst {
            worst = err; // also catches NaN
        }
    }
    worst
}

fn hermite_exact(n: usize) -> (Vec<f64>, f64) {
    let jmax = 2 * (n - 1); // largest even degree <= 2n - 1
    let s = scale_for(
        libm::lgamma(0.5),
        libm::lgamma(0.5 * (jmax as f64 + 1.0)),
        jmax,
    );
    let mut e = vec![0.0; 2 * n];
    e[0] = std::f64::consts::PI.sqrt();
    let s2 = s * s;
    for j in (2..2 * n).step_by(2) {
        e[j] = e[j - 2] * (0.5 * (j as f64 - 1.0)) / s2;
    }
    (e, s)
}

fn legendre_exact(n: usize) -> Vec<f64> {
    (0..2 * n)
        .map(|j| {
            if j % 2 == 0 {
                2.0 / (j as f64 + 1.0)
            } else {
                0.0
            }
        })
        .collect()
}

fn laguerre_exact(n: usize, a: f64) -> (Vec<f64>, f64) {
    let jmax = 2 * n - 1;
    let s = scale_for(
        libm::lgamma(a + 1.0),
        libm::lgamma(a + 1.0 + jmax as f64),
        jmax,
    );
    let mut e = vec![0.0; 2 * n];
    e[0] = libm::tgamma(a + 1.0);
    for j in 1..2 * n {
        e[j] = e[j - 1] * (a + j as f64) / s;
    }
    (e, s)
}

fn hermite_moment_error(rule: &GaussRule) -> f64 {
    let (e, s) = hermite_exact(rule.len());
    moment_error(rule, &e, s)
}

fn legendre_moment_error(rule: &GaussRule) -> f64 {
    moment_error(rule, &legendre_exact(rule.len()), 1.0)
}

fn laguerre_moment_error(rule: &GaussRule, a: f64) -> f64 {
    let (e, s) = laguerre_exact(rule.len(), a);
    moment_error(rule, &e, s)
}

/// Max |sum_i w_i p_j(x_i) p_l(x_i) - delta_jl| over j, l < n, where p_j are orthonormal for
/// the monic recurrence `alpha`, `beta` (`beta[0]` = total mass). Evaluated as
/// `v_j(i) = sqrt(w_i) p_j(x_i)` by the recurrence started at `sqrt(w_i / beta[0])`, which
/// never overflows (`|v_j(i)| <= 1`).
fn orthonormality_error(rule: &GaussRule, alpha: &[f64], beta: &[f64]) -> f64 {
    let n = rule.len();
    let mut v = vec![vec![0.0; n]; n];
    for (i, (&x, &w)) in rule.nodes.iter().zip(&rule.weights).enumerate() {
        let (mut p0, mut p1) = (0.0, (w / beta[0]).sqrt());
        v[0][i] = p1;
        for j in 0..n - 1 {
            let sbj = if j == 0 { 0.0 } else { beta[j].sqrt() };
            let p2 = ((x - alpha[j]) * p1 - sbj * p0) / beta[j + 1].sqrt();
            p0 = p1;
            p1 = p2;
            v[j + 1][i] = p1;
        }
    }
    let mut worst = 0.0_f64;
    for j in 0..n {
        for l in 0..=j {
            let m = comp_sum((0..n).map(|i| v[j][i] * v[l][i]));
            let err = (m - if j == l { 1.0 } else { 0.0 }).abs();
            if err.is_nan() || err > worst {
                worst = err;
            }
        }
    }
    worst
}

fn hermite_recurrence(n: usize) -> (Vec<f64>, Vec<f64>) {
    let b = (0..n)
        .map(|k| {
            if k == 0 {
                std::f64::consts::PI.sqrt()
            } else {
                k as f64 / 2.0
            }
        })
        .collect();
    (vec![0.0; n], b)
}

fn legendre_recurrence(n: usize) -> (Vec<f64>, Vec<f64>) {
    let b = (0..n)
        .map(|k| {
            if k == 0 {
                2.0
            } else {
                let k = k as f64;
                1.0 / (4.0 - 1.0 / (k * k))
            }
        })
        .collect();
    (vec![0.0; n], b)
}

fn laguerre_recurrence(n: usize, a: f64) -> (Vec<f64>, Vec<f64>) {
    let al = (0..n).map(|k| 2.0 * k as f64 + a + 1.0).collect();
    let b = (0..n)
        .map(|k| {
            if k == 0 {
                libm::tgamma(a + 1.0)
            } else {
                k as f64 * (k as f64 + a)
            }
        })
        .collect();
    (al, b)
}

/// Nodes strictly increasing and inside `(lo, hi)`, weights positive and finite.
fn assert_structure(rule: &GaussRule, n: usize, lo: f64, hi: f64, what: &str) {
    assert_eq!(rule.len(), n, "{what}");
    assert_eq!(rule.weights.len(), n, "{what}");
    assert!(!rule.is_empty());
    for w in rule.nodes.windows(2) {
        assert!(w[0] < w[1], "{what}: nodes not strictly increasing");
    }
    assert!(
        rule.nodes.iter().all(|&x| x > lo && x < hi),
        "{what}: node outside support"
    );
    assert!(
        rule.weights.iter().all(|&w| w > 0.0 && w.is_finite()),
        "{what}: non-positive weight"
    );
}

fn assert_symmetric(rule: &GaussRule, what: &str) {
    let n = rule.len();
    for i in 0..n {
        assert_eq!(
            rule.nodes[i],
            -rule.nodes[n - 1 - i],
            "{what}: node symmetry"
        );
        assert_eq!(
            rule.weights[i],
            rule.weights[n - 1 - i],
            "{what}: weight symmetry"
        );
    }
}

// ----------------------------------------------------------------------------------------
// Moment accuracy, n up to 120.

#[test]
fn hermite_moments() {
    for n in NS {
        let r = gauss_hermite(n).unwrap();
        let err = hermite_moment_error(&r);
        assert!(err <= TOL, "Hermite n={n}: moment error {err:e}");
    }
}

#[test]
fn legendre_moments() {
    for n in NS {
        let r = gauss_legendre(n).unwrap();
        let err = legendre_moment_error(&r);
        assert!(err <= TOL, "Legendre n={n}: moment error {err:e}");
    }
}

#[test]
fn laguerre_moments() {
    for a in [-0.9, -0.5, 0.0, 0.5, 1.0, 2.5, 10.0] {
        for n in NS {
            let r = gauss_laguerre(n, a).unwrap();
            let err = laguerre_moment_error(&r, a);
            assert!(err <= TOL, "Laguerre n={n} a={a}: moment error {err:e}");
        }
    }
}

/// Full exactness at the largest supported order (every monomial up to degree 2*MAX_NODES-1).
#[test]
fn moments_at_max_nodes() {
    let n = MAX_NODES;
    let err = hermite_moment_error(&gauss_hermite(n).unwrap());
    assert!(err <= TOL, "Hermite n={n}: {err:e}");
    let err = legendre_moment_error(&gauss_legendre(n).unwrap());
    assert!(err <= TOL, "Legendre n={n}: {err:e}");
    for a in [-0.5, 0.5] {
        let err = laguerre_moment_error(&gauss_laguerre(n, a).unwrap(), a);
        assert!(err <= TOL, "Laguerre n={n} a={a}: {err:e}");
    }
}

/// Exponents near -1 (mass concentrated at a tiny first node) and large exponents.
#[test]
fn moments_extreme_parameters() {
    for n in [1, 2, 7, 50, 120, MAX_NODES] {
        for a in [-0.9999999, 150.0] {
            let err = laguerre_moment_error(&gauss_laguerre(n, a).unwrap(), a);
            assert!(err <= TOL, "Laguerre n={n} a={a}: {err:e}");
        }
    }
}

// ----------------------------------------------------------------------------------------
// Orthonormality (sensitive to the tail weights).

#[test]
fn orthonormality_hermite_legendre_laguerre() {
    for n in [5, 20, 60, 120] {
        let (a, b) = hermite_recurrence(n);
        let err = orthonormality_error(&gauss_hermite(n).unwrap(), &a, &b);
        assert!(err <= ORTHO_TOL, "Hermite n={n}: {err:e}");
        let (a, b) = legendre_recurrence(n);
        let err = orthonormality_error(&gauss_legendre(n).unwrap(), &a, &b);
        assert!(err <= ORTHO_TOL, "Legendre n={n}: {err:e}");
        for alpha in [-0.5, 0.5, 2.0] {
            let (a, b) = laguerre_recurrence(n, alpha);
            let err = orthonormality_error(&gauss_laguerre(n, alpha).unwrap(), &a, &b);
            assert!(err <= ORTHO_TOL, "Laguerre n={n} a={alpha}: {err:e}");
        }
    }
}

// ----------------------------------------------------------------------------------------
// Node-by-node and weight-by-weight comparison with a double-double reference.

/// Double-double number `hi + lo` (~32 significant digits), just enough for a reference.
#[derive(Clone, Copy)]
struct Dd(f64, f64);

impl Dd {
    fn new(x: f64) -> Dd {
        Dd(x, 0.0)
    }
    fn fast(s: f64, e: f64) -> Dd {
        let h = s + e;
        Dd(h, e - (h - s))
    }
    fn add(self, o: Dd) -> Dd {
        let s = self.0 + o.0;
        let bb = s - self.0;
        let e = (self.0 - (s - bb)) + (o.0 - bb);
        Dd::fast(s, e + self.1 + o.1)
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(Dd(-o.0, -o.1))
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        Dd::fast(p, e + (self.0 * o.1 + self.1 * o.0))
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.0 / o.0;
        let r = self.sub(o.mul(Dd::new(q1)));
        let q2 = r.0 / o.0;
        let r = r.sub(o.mul(Dd::new(q2)));
        Dd::fast(q1, q2).add(Dd::new(r.0 / o.0))
    }
    fn sqrt(self) -> Dd {
        let x = self.0.sqrt();
        Dd::fast(x, self.sub(Dd::new(x).mul(Dd::new(x))).0 / (2.0 * x))
    }
}

/// Reference nodes and weights in double-double: Newton from the rule's own nodes on the
/// orthonormal recurrence with coefficients `alpha(k)`, `beta(k)` given in double-double
/// (`beta(0)` = total mass), weights `mu_0 / sum p_k^2`. No rescaling: fine for n <= 120
/// (p_k^2 < 1e250 at every node).
fn dd_reference(
    rule: &GaussRule,
    alpha: impl Fn(usize) -> Dd,
    beta: impl Fn(usize) -> Dd,
) -> (Vec<f64>, Vec<f64>) {
    let n = rule.len();
    let al: Vec<Dd> = (0..n).map(&alpha).collect();
    let sb: Vec<Dd> = (0..=n)
        .map(|k| match k {
            0 => Dd::new(0.0),
            _ if k == n => Dd::new(1.0), // p_n unnormalised: only its roots matter
            _ => beta(k).sqrt(),
        })
        .collect();
    let mu0 = beta(0);
    let eval = |x: Dd| {
        let (mut p0, mut p1) = (Dd::new(0.0), Dd::new(1.0));
        let (mut d0, mut d1, mut s) = (Dd::new(0.0), Dd::new(0.0), Dd::new(1.0));
        for k in 0..n {
            let t = x.sub(al[k]);
            let p2 = t.mul(p1).sub(sb[k].mul(p0)).div(sb[k + 1]);
            let d2 = p1.add(t.mul(d1)).sub(sb[k].mul(d0)).div(sb[k + 1]);
            (p0, p1, d0, d1) = (p1, p2, d1, d2);
            if k + 1 < n {
                s = s.add(p1.mul(p1));
            }
        }
        (p1, d1, s)
    };
    let (mut xs, mut ws) = (vec![], vec![]);
    for &x0 in &rule.nodes {
        let mut x = Dd::new(x0);
        for _ in 0..5 {
            let (p, dp, _) = eval(x);
            x = x.sub(p.div(dp));
        }
        xs.push(x.0 + x.1);
        ws.push(mu0.div(eval(x).2).0);
    }
    (xs, ws)
}

/// (max relative node error in units of eps, max relative weight error) against the reference.
fn dd_errors(rule: &GaussRule, reference: (Vec<f64>, Vec<f64>)) -> (f64, f64) {
    let (xs, ws) = reference;
    let mut ex = 0.0_f64;
    let mut ew = 0.0_f64;
    for i in 0..rule.len() {
        if xs[i] != 0.0 {
            ex = ex.max(((rule.nodes[i] - xs[i]) / xs[i]).abs() / f64::EPSILON);
        }
        ew = ew.max(((rule.weights[i] - ws[i]) / ws[i]).abs());
    }
    (ex, ew)
}

/// Every node to a few ulps *relative* (measured <= 5.4 ulps, including the smallest Laguerre
/// nodes ~1e-3, which Newton on the three-term recurrence alone only gets to ~300 ulps) and
/// every weight, down to the ~1e-200 tail weights, to <= 6e-14 relative (measured <= 2.5e-14).
#[test]
fn nodes_and_weights_match_double_double_reference() {
    let dd = Dd::new;
    for n in [7, 40, 120] {
        let r = gauss_hermite(n).unwrap();
        let reference = dd_reference(
            &r,
            |_| dd(0.0),
            |k| {
                if k == 0 {
                    dd(std::f64::consts::PI.sqrt())
                } else {
                    dd(k as f64 / 2.0)
                }
            },
        );
        let (ex, ew) = dd_errors(&r, reference);
        assert!(
            ex <= 8.0 && ew <= 6e-14,
            "Hermite n={n}: nodes {ex} eps, weights {ew:e}"
        );
        let r = gauss_legendre(n).unwrap();
        let reference = dd_reference(
            &r,
            |_| dd(0.0),
            |k| {
                let k2 = dd((k * k) as f64);
                if k == 0 {
                    dd(2.0)
                } else {
                    k2.div(dd(4.0).mul(k2).sub(dd(1.0)))
                }
            },
        );
        let (ex, ew) = dd_errors(&r, reference);
        assert!(
            ex <= 8.0 && ew <= 6e-14,
            "Legendre n={n}: nodes {ex} eps, weights {ew:e}"
        );
        for a in [-0.9, -0.5, 0.5, 2.0] {
            let r = gauss_laguerre(n, a).unwrap();
            // Exact coefficients for the f64 value of a: alpha_k = 2k + 1 + a, beta_k = k (k + a).
            let reference = dd_reference(
                &r,
                |k| dd((2 * k + 1) as f64).add(dd(a)),
                |k| {
                    let kf = dd(k as f64);
                    if k == 0 {
                        dd(libm::tgamma(a + 1.0))
                    } else {
                        kf.mul(kf.add(dd(a)))
                    }
                },
            );
            let (ex, ew) = dd_errors(&r, reference);
            assert!(
                ex <= 16.0 && ew <= 6e-14,
                "Laguerre n={n} a={a}: nodes {ex} eps, weights {ew:e}"
            );
        }
    }
}

// ----------------------------------------------------------------------------------------
// The checks can fail: perturbed rules are rejected.

#[test]
fn moment_check_detects_perturbed_weight_and_node() {
    let r = gauss_hermite(60).unwrap();
    assert!(hermite_moment_error(&r) <= TOL);
    let imax = (0..r.len())
        .max_by(|&i, &j| r.weights[i].total_cmp(&r.weights[j]))
        .unwrap();
    let mut p = r.clone();
    p.weights[imax] *= 1.0 + 1e-11;
    assert!(hermite_moment_error(&p) > TOL);
    let mut p = r.clone();
    p.nodes[3 * r.len() / 4] *= 1.0 + 1e-12;
    assert!(hermite_moment_error(&p) > TOL);

    let n = 60;
    let r = gauss_laguerre(n, 0.5).unwrap();
    let mut p = r.clone();
    p.weights[n / 2] *= 1.0 + 1e-11;
    assert!(laguerre_moment_error(&p, 0.5) > TOL);

    let r = gauss_legendre(n).unwrap();
    let mut p = r.clone();
    p.weights[n / 2] *= 1.0 + 1e-11;
    assert!(legendre_moment_error(&p) > TOL);
}

#[test]
fn orthonormality_check_detects_perturbed_tail_weight() {
    let n = 120;
    let (a, b) = hermite_recurrence(n);
    let mut p = gauss_hermite(n).unwrap();
    p.weights[n - 1] *= 1.0 + 1e-10;
    assert!(orthonormality_error(&p, &a, &b) > ORTHO_TOL);
    let (a, b) = laguerre_recurrence(n, 0.5);
    let mut p = gauss_laguerre(n, 0.5).unwrap();
    p.weights[n - 1] *= 1.0 + 1e-10;
    assert!(orthonormality_error(&p, &a, &b) > ORTHO_TOL);
}

#[test]
fn double_double_check_detects_perturbed_node_and_tail_weight() {
    let (n, a) = (120, 0.5);
    let dd = Dd::new;
    let r = gauss_laguerre(n, a).unwrap();
    let (xs, ws) = dd_reference(
        &r,
        |k| dd((2 * k + 1) as f64).add(dd(a)),
        |k| {
            let kf = dd(k as f64);
            if k == 0 {
                dd(libm::tgamma(a + 1.0))
            } else {
                kf.mul(kf.add(dd(a)))
            }
        },
    );
    assert!(dd_errors(&r, (xs.clone(), ws.clone())).0 <= 16.0);
    // The smallest node, off by 20 ulps, and the last weight (~1e-195), off by 1e-13.
    let mut p = r.clone();
    p.nodes[0] *= 1.0 + 20.0 * f64::EPSILON;
    assert!(dd_errors(&p, (xs.clone(), ws.clone())).0 > 16.0);
    let mut p = r.clone();
    p.weights[n - 1] *= 1.0 + 1e-13;
    assert!(dd_errors(&p, (xs, ws)).1 > 6e-14);
}

// ----------------------------------------------------------------------------------------
// Structure, symmetry, total mass.

#[test]
fn structure_and_symmetry() {
    let inf = f64::INFINITY;
    for n in NS {
        let r = gauss_hermite(n).unwrap();
        assert_structure(&r, n, -inf, inf, "Hermite");
        assert_symmetric(&r, "Hermite");
        let r = gauss_legendre(n).unwrap();
        assert_structure(&r, n, -1.0, 1.0, "Legendre");
        assert_symmetric(&r, "Legendre");
        for a in [-0.9, 0.5, 10.0] {
            assert_structure(&gauss_laguerre(n, a).unwrap(), n, 0.0, inf, "Laguerre");
        }
    }
    // At MAX_NODES the extreme tail weights of the unbounded rules may underflow (module docs):
    // require non-negative weights, positive ones where representable in normal range.
    let n = MAX_NODES;
    let rules = [
        gauss_hermite(n).unwrap(),
        gauss_legendre(n).unwrap(),
        gauss_laguerre(n, 0.5).unwrap(),
    ];
    for r in &rules {
        assert_eq!(r.len(), n);
        assert!(r.nodes.windows(2).all(|w| w[0] < w[1]));
        assert!(r.weights.iter().all(|&w| w >= 0.0 && w.is_finite()));
    }
    assert_symmetric(&rules[0], "Hermite");
    assert_symmetric(&rules[1], "Legendre");
    assert!(rules[1].nodes[0] > -1.0 && rules[1].weights.iter().all(|&w| w > 0.0));
    assert!(rules[2].nodes[0] > 0.0);
    // Hermite and Legendre weights are still all in the normal range at MAX_NODES; the
    // Laguerre ones underflow beyond x ~ 740 (n >~ 170).
    for r in [&rules[0], &rules[1]] {
        assert!(r.weights.iter().all(|&w| w >= f64::MIN_POSITIVE));
    }
}

#[test]
fn weights_sum_to_total_mass() {
    for n in NS {
        let check = |r: &GaussRule, mu0: f64, what: &str| {
            let s = comp_sum(r.weights.iter().copied());
            assert!(((s - mu0) / mu0).abs() <= TOL, "{what} n={n}: {s} vs {mu0}");
        };
        check(
            &gauss_hermite(n).unwrap(),
            std::f64::consts::PI.sqrt(),
            "Hermite",
        );
        check(&gauss_legendre(n).unwrap(), 2.0, "Legendre");
        check(
            &gauss_laguerre(n, 0.5).unwrap(),
            0.5 * std::f64::consts::PI.sqrt(),
            "Laguerre",
        );
    }
}

#[test]
fn small_rules_closed_form() {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1.0);
    let r = gauss_legendre(2).unwrap();
    let x = 1.0 / 3f64.sqrt();
    assert!(close(r.nodes[0], -x) && close(r.nodes[1], x));
    assert!(close(r.weights[0], 1.0) && close(r.weights[1], 1.0));
    let r = gauss_hermite(2).unwrap();
    let sp = std::f64::consts::PI.sqrt();
    assert!(close(r.nodes[1], std::f64::consts::FRAC_1_SQRT_2));
    assert!(close(r.weights[0], 0.5 * sp));
    let r = gauss_hermite(1).unwrap();
    assert_eq!(r.nodes, vec![0.0]);
    assert!(close(r.weights[0], sp));
    let r = gauss_laguerre(2, 0.0).unwrap();
    let s2 = 2f64.sqrt();
    assert!(close(r.nodes[0], 2.0 - s2) && close(r.nodes[1], 2.0 + s2));
    assert!(close(r.weights[0], (2.0 + s2) / 4.0) && close(r.weights[1], (2.0 - s2) / 4.0));
    // One-point Laguerre rule: node m1/m0 = a + 1, weight m0 = Gamma(a + 1).
    let r = gauss_laguerre(1, 0.5).unwrap();
    assert!(close(r.weights[0], 0.5 * std::f64::consts::PI.sqrt()));
    assert!(close(r.nodes[0], 1.5));
}

#[test]
fn integrate_smooth_functions() {
    // int exp(-x^2) cos x = sqrt(pi) exp(-1/4)
    let r = gauss_hermite(40).unwrap();
    let exact = std::f64::consts::PI.sqrt() * (-0.25f64).exp();
    assert!((r.integrate(f64::cos) - exact).abs() <= 1e-14);
    // int_{-1}^{1} exp(x) = e - 1/e
    let r = gauss_legendre(20).unwrap();
    let e = std::f64::consts::E;
    assert!((r.integrate(f64::exp) - (e - 1.0 / e)).abs() <= 1e-14);
    // int_0^inf x^0.5 exp(-x) exp(-x) dx = Gamma(1.5) / 2^1.5
    let r = gauss_laguerre(60, 0.5).unwrap();
    let exact = libm::tgamma(1.5) / 2f64.powf(1.5);
    assert!((r.integrate(|x| (-x).exp()) / exact - 1.0).abs() <= 1e-13);
}

#[test]
fn repeated_and_concurrent_calls_agree() {
    let a = gauss_laguerre(50, 2.0).unwrap();
    let b = gauss_laguerre(50, 2.0).unwrap();
    assert_eq!(a, b);
    let handles: Vec<_> = (0..2)
        .map(|_| {
            std::thread::spawn(|| {
                (
                    gauss_laguerre(33, 1.25).unwrap(),
                    gauss_hermite(33).unwrap(),
                )
            })
        })
        .collect();
    let results: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(results[0], results[1]);
    assert_eq!(results[0].0, gauss_laguerre(33, 1.25).unwrap());
}

// ----------------------------------------------------------------------------------------
// Bad input.

#[test]
fn bad_input_returns_err() {
    let order = |e: SonineError, got: usize| {
        assert_eq!(
            e,
            SonineError::InvalidOrder {
                got,
                max: MAX_NODES
            }
        );
    };
    for n in [0, MAX_NODES + 1] {
        order(gauss_hermite(n).unwrap_err(), n);
        order(gauss_legendre(n).unwrap_err(), n);
        order(gauss_laguerre(n, 0.5).unwrap_err(), n);
    }
    let param = |r: sonine::Result<GaussRule>| {
        assert!(matches!(r, Err(SonineError::InvalidParameter(_))), "{r:?}");
    };
    for a in [
        -1.0,
        -1.5,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        200.0,
    ] {
        param(gauss_laguerre(10, a));
    }
    // Parameters just inside the domain work.
    assert!(gauss_laguerre(10, -0.999).is_ok());
}
