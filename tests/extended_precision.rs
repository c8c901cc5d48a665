//! Kind: independent anchor. A few collision-matrix elements at large basis sizes (N = 40, 48)
//! evaluated in double-double arithmetic (a hand-written two-sum/two-prod type below, about 32
//! digits; every operation inlined so that the hot loop uses the fused multiply-add) with Gauss
//! rules built here in double-double, against which the double-precision Gauss engine's
//! elements and rules are measured. The bound on the engine's error is N eps times the sum of
//! the absolute quadrature terms of the element (see [`bound`]). The ignored tests are the study
//! behind docs/verdicts.md "Large bases: where double precision ends" (errors at N = 16..48,
//! rounding scale to N = 64, condition numbers and the sensitivity of a solve).
//!
//! The route is the brute-force one of `tests/independent_quadrature.rs` in higher precision,
//! reduced only as far as the run time demands:
//!
//! - Gauss-Hermite, generalised Gauss-Laguerre and Gauss-Legendre rules are polished here by
//!   Newton's method on the orthonormal three-term recurrence in double-double (the f64 rules of
//!   `sonine::quadrature` only seed Newton), with Christoffel weights 1/sum_k p_k(x)^2; their
//!   moments are checked against exact Gamma values to 1e-26;
//! - the radial functions use the standard Laguerre recurrence in monic form,
//!   q_(k+1) = (x - (2k + a + 1)) q_k - k (k + a) q_(k-1), q_k = (-1)^k k! L_k^(a) (all
//!   coefficients exact in f64), normalised by 1/sqrt(k! Gamma(k + a + 1)) in double-double,
//!   not the engine's orthonormal recurrence;
//! - the harmonic average over m is the addition theorem evaluated explicitly: for d = 2
//!   |a|^l |b|^l cos(l (phi_a - phi_b)) = Re((a_x + i a_y)(b_x - i b_y))^l by complex powers, for
//!   d = 3 |a|^l |b|^l P_l(cos gamma) with Bonnet's recurrence in cos gamma (not the engine's
//!   homogeneous zonal recurrence);
//! - with the m-average the integrand is invariant under joint rotations, so g lies along one
//!   axis and (d = 3) the impact vector s in a plane containing g; the centre-of-mass H is
//!   integrated by the full tensor Hermite rule (only the d = 3 component normal to that plane
//!   is folded, it enters through squares), s by a full Legendre rule in t = sin(angle) on
//!   [-1, 1] (d = 2) or in u = (s.g^)^2 on [0, 1] (d = 3).
//!
//! Pair Gaussians, test/trial/chi functions and the "first"/"second" orderings are those of
//! `tests/independent_quadrature.rs` (docs/theory.md sections 4-5). A reference element (n, n')
//! does not depend on N (the basis is hierarchical), so one extended evaluation serves the
//! engine at every N > max(n, n'); the rules are exact for the largest degree of the element
//! set. Only the elements named in `ELEMENTS_*` are accumulated.
//!
//! The error of the engine is stated relative to the largest |element| of the engine's
//! component matrix at that N (the scale rounding acts on), and element-wise.

use rayon::prelude::*;
use sonine::collision::{
    assemble,
    gauss::{exact_orders, GaussEngine},
    AssemblyRequest, BlockSpec, CollisionEngine, ComponentMatrices,
};
use sonine::quadrature::{gauss_hermite, gauss_laguerre, gauss_legendre};

/// A double-double number hi + lo with |lo| <= ulp(hi)/2 (about 32 significant digits), from
/// the error-free transformations two-sum and two-prod (fused multiply-add). Every operation
/// is inlined, so the hot loop compiled with the fma target feature uses the instruction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Dd(f64, f64);

#[inline(always)]
fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

#[inline(always)]
fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd(s, b - (s - a))
}

#[inline(always)]
fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    Dd(p, a.mul_add(b, -p))
}

impl Dd {
    const PI: Dd = Dd(std::f64::consts::PI, 1.2246467991473532e-16);

    #[inline(always)]
    fn mul_f64(self, b: f64) -> Dd {
        let p = two_prod(self.0, b);
        quick_two_sum(p.0, self.1.mul_add(b, p.1))
    }

    #[inline(always)]
    fn sub_f64(self, b: f64) -> Dd {
        let s = two_sum(self.0, -b);
        quick_two_sum(s.0, s.1 + self.1)
    }

    #[inline(always)]
    fn sqrt(self) -> Dd {
        if self.0 <= 0.0 {
            return Dd(0.0, 0.0);
        }
        // one Newton (Karp) step from the f64 root doubles the digits
        let x = self.0.sqrt();
        let r = (self - two_prod(x, x)).0;
        quick_two_sum(x, r / (2.0 * x))
    }
}

impl std::ops::Add for Dd {
    type Output = Dd;
    #[inline(always)]
    fn add(self, b: Dd) -> Dd {
        let s = two_sum(self.0, b.0);
        let t = two_sum(self.1, b.1);
        let s = quick_two_sum(s.0, s.1 + t.0);
        quick_two_sum(s.0, s.1 + t.1)
    }
}

impl std::ops::Neg for Dd {
    type Output = Dd;
    #[inline(always)]
    fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
}

impl std::ops::Sub for Dd {
    type Output = Dd;
    #[inline(always)]
    fn sub(self, b: Dd) -> Dd {
        self + (-b)
    }
}

impl std::ops::Mul for Dd {
    type Output = Dd;
    #[inline(always)]
    fn mul(self, b: Dd) -> Dd {
        let p = two_prod(self.0, b.0);
        let e = self.0.mul_add(b.1, self.1.mul_add(b.0, p.1));
        quick_two_sum(p.0, e)
    }
}

impl std::ops::Div for Dd {
    type Output = Dd;
    #[inline(always)]
    fn div(self, b: Dd) -> Dd {
        // long division: three f64 quotient digits
        let q1 = self.0 / b.0;
        let r = self - b.mul_f64(q1);
        let q2 = r.0 / b.0;
        let r = r - b.mul_f64(q2);
        let q3 = r.0 / b.0;
        quick_two_sum(q1, q2) + Dd(q3, 0.0)
    }
}

impl std::ops::AddAssign for Dd {
    #[inline(always)]
    fn add_assign(&mut self, b: Dd) {
        *self = *self + b;
    }
}

impl std::ops::SubAssign for Dd {
    #[inline(always)]
    fn sub_assign(&mut self, b: Dd) {
        *self = *self - b;
    }
}

impl std::ops::MulAssign for Dd {
    #[inline(always)]
    fn mul_assign(&mut self, b: Dd) {
        *self = *self * b;
    }
}

fn dd(x: f64) -> Dd {
    Dd(x, 0.0)
}

/// Gamma(m/2) for a positive integer m, in double-double.
fn gamma_half(m: usize) -> Dd {
    assert!(m > 0);
    // start at Gamma(1) or Gamma(1/2), then Gamma(z/2 + 1) = (z/2) Gamma(z/2)
    let (mut g, mut z) = if m.is_multiple_of(2) {
        (dd(1.0), 2usize)
    } else {
        (Dd::PI.sqrt(), 1usize)
    };
    while z < m {
        g *= dd(z as f64 / 2.0);
        z += 2;
    }
    g
}

/// A Gauss rule in double-double.
struct Rule {
    x: Vec<Dd>,
    w: Vec<Dd>,
}

/// The n-node Gauss rule of the weight with monic recurrence
/// pi_(k+1) = (x - alpha_k) pi_k - beta_k pi_(k-1) and total mass mu0: the nodes `seeds` are
/// polished by Newton on the orthonormal recurrence in double-double, the weights are the
/// Christoffel numbers 1/sum_(k<n) p_k(x)^2.
fn polish(seeds: &[f64], alpha: &dyn Fn(usize) -> Dd, beta: &dyn Fn(usize) -> Dd, mu0: Dd) -> Rule {
    let n = seeds.len();
    let sb: Vec<Dd> = (0..=n)
        .map(|k| if k == 0 { dd(0.0) } else { beta(k).sqrt() })
        .collect();
    let p0 = dd(1.0) / mu0.sqrt();
    // p_0..p_n and p_n' at x
    let eval = |x: Dd| -> (Dd, Dd, Dd) {
        let (mut pm, mut p) = (dd(0.0), p0);
        let (mut dm, mut dp) = (dd(0.0), dd(0.0));
        let mut sum = p * p;
        for k in 0..n {
            let t = x - alpha(k);
            let pn = (t * p - sb[k] * pm) / sb[k + 1];
            let dn = (p + t * dp - sb[k] * dm) / sb[k + 1];
            (pm, p, dm, dp) = (p, pn, dp, dn);
            if k + 1 < n {
                sum += p * p;
            }
        }
        (p, dp, sum)
    };
    let mut x: Vec<Dd> = Vec::with_capacity(n);
    let mut w: Vec<Dd> = Vec::with_capacity(n);
    for &s in seeds {
        let mut xi = dd(s);
        for _ in 0..4 {
            let (p, dp, _) = eval(xi);
            xi -= p / dp;
        }
        let (_, _, sum) = eval(xi);
        x.push(xi);
        w.push(dd(1.0) / sum);
    }
    Rule { x, w }
}

/// Gauss-Hermite, weight e^(-x^2) on the real line.
fn hermite(n: usize) -> Rule {
    let seeds = gauss_hermite(n).unwrap().nodes;
    polish(&seeds, &|_| dd(0.0), &|k| dd(k as f64 / 2.0), Dd::PI.sqrt())
}

/// Generalised Gauss-Laguerre, weight x^(m/2 - 1) e^(-x) on [0, inf) (exponent a = m/2 - 1).
fn laguerre(n: usize, m: usize) -> Rule {
    let a = m as f64 / 2.0 - 1.0;
    let seeds = gauss_laguerre(n, a).unwrap().nodes;
    polish(
        &seeds,
        &|k| dd(2.0 * k as f64 + a + 1.0),
        &|k| dd(k as f64 * (k as f64 + a)),
        gamma_half(m),
    )
}

/// Gauss-Legendre, weight 1 on [-1, 1].
fn legendre(n: usize) -> Rule {
    let seeds = gauss_legendre(n).unwrap().nodes;
    polish(
        &seeds,
        &|_| dd(0.0),
        &|k| {
            let k = k as f64;
            dd(k * k) / dd(4.0 * k * k - 1.0)
        },
        dd(2.0),
    )
}

/// Largest relative error of sum_i w_i x_i^j against the exact moment, j in `powers`.
fn moment_error(r: &Rule, powers: &[usize], exact: &dyn Fn(usize) -> Dd) -> f64 {
    let mut worst: f64 = 0.0;
    for &j in powers {
        let mut s = dd(0.0);
        for (x, w) in r.x.iter().zip(&r.w) {
            let mut xp = dd(1.0);
            for _ in 0..j {
                xp *= *x;
            }
            s += *w * xp;
        }
        let e = exact(j);
        worst = worst.max(((s - e) / e).0.abs());
    }
    worst
}

#[test]
fn extended_rules_integrate_exact_moments() {
    // Hermite: int x^(2j) e^(-x^2) = Gamma(j + 1/2); Laguerre: int x^j x^a e^(-x) =
    // Gamma(j + a + 1); Legendre: int x^(2j) = 2/(2j + 1). Degrees up to 2n - 2.
    for n in [50, 131] {
        let r = hermite(n);
        let pw: Vec<usize> = (0..n.min(100)).step_by(7).map(|j| 2 * j).collect();
        let e = moment_error(&r, &pw, &|j| gamma_half(j + 1));
        eprintln!("hermite {n}: {e:.1e}");
        assert!(e < 1e-26, "hermite {n}: {e:e}");
    }
    for (n, m) in [(30, 3), (66, 4)] {
        let r = laguerre(n, m);
        let pw: Vec<usize> = (0..(2 * n - 1).min(100)).step_by(9).collect();
        let e = moment_error(&r, &pw, &|j| gamma_half(2 * j + m));
        eprintln!("laguerre {n} (a = {}): {e:.1e}", m as f64 / 2.0 - 1.0);
        assert!(e < 1e-26, "laguerre {n}: {e:e}");
    }
    let r = legendre(97);
    let pw: Vec<usize> = (0..97).step_by(8).map(|j| 2 * j).collect();
    let e = moment_error(&r, &pw, &|j| dd(2.0) / dd(j as f64 + 1.0));
    eprintln!("legendre 97: {e:.1e}");
    assert!(e < 1e-26, "legendre: {e:e}");
}

/// Which ordering of J a matrix belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    /// <phi_n, J[chi_k, psi_n']>: chi at c1, trial at c2.
    First,
    /// <phi_n, J[psi_n', chi_k]>: trial at c1, chi at c2.
    Second,
}

/// One block: dimension, angular momentum, restitution, basis and chi scales.
#[derive(Clone, Copy, Debug)]
struct Case {
    d: usize,
    l: usize,
    alpha: f64,
    theta: f64,
    chi_theta: f64,
}

/// Sonine components of chi compared (first-Sonine chi has k = 0 and 2).
const KS: [usize; 2] = [0, 2];

/// Monic Laguerre values q_0..q_n at x for exponent a (q_k = (-1)^k k! L_k^(a)).
#[inline(always)]
fn monic(x: Dd, a: f64, out: &mut [Dd]) {
    let (mut qm, mut q) = (dd(0.0), dd(1.0));
    out[0] = q;
    for k in 0..out.len() - 1 {
        let kf = k as f64;
        let qn = x.sub_f64(2.0 * kf + a + 1.0) * q - qm.mul_f64(kf * (kf + a));
        (qm, q) = (q, qn);
        out[k + 1] = q;
    }
}

/// 1/sqrt(k! Gamma(k + a + 1)), k = 0..n-1, with a = m/2 - 1: the orthonormal p_k = norm_k q_k
/// (sign: p_k has a positive leading coefficient, as q_k).
fn norms(n: usize, m: usize) -> Vec<Dd> {
    let mut out = Vec::with_capacity(n);
    let (mut fact, mut gam) = (dd(1.0), gamma_half(m));
    let a = m as f64 / 2.0 - 1.0;
    for k in 0..n {
        if k > 0 {
            fact *= dd(k as f64);
            gam *= dd(k as f64 + a);
        }
        out.push(dd(1.0) / (fact * gam).sqrt());
    }
    out
}

/// |a|^l |b|^l G_l(a^ . b^) with G_l = cos(l angle) (d = 2) or P_l (d = 3).
#[inline(always)]
fn zonal(d: usize, l: usize, a: &[Dd; 3], b: &[Dd; 3]) -> Dd {
    if l == 0 {
        return dd(1.0);
    }
    if d == 2 {
        // (a_x + i a_y)(b_x - i b_y), raised to the l-th power
        let zr = a[0] * b[0] + a[1] * b[1];
        let zi = a[1] * b[0] - a[0] * b[1];
        let (mut pr, mut pi) = (zr, zi);
        for _ in 1..l {
            (pr, pi) = (pr * zr - pi * zi, pr * zi + pi * zr);
        }
        return pr;
    }
    let s = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let r2 = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if r2.0 == 0.0 {
        return dd(0.0);
    }
    let r = r2.sqrt();
    let z = s / r;
    // Bonnet: (k + 1) P_(k+1) = (2k + 1) z P_k - k P_(k-1)
    let (mut pm, mut p) = (dd(1.0), z);
    let mut rl = r;
    for k in 1..l {
        let kf = k as f64;
        let pn = (dd(2.0 * kf + 1.0) * z * p - dd(kf) * pm) / dd(kf + 1.0);
        (pm, p) = (p, pn);
        rl *= r;
    }
    p * rl
}

#[inline(always)]
fn dot(a: &[Dd; 3], b: &[Dd; 3]) -> Dd {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Number of impact points whose test-function recurrences run side by side (in lanes, so
/// that the double-double operations of independent points overlap and vectorise).
const LANES: usize = 8;

/// LANES double-doubles, structure of arrays.
#[derive(Clone, Copy, Debug, Default)]
struct Lanes {
    hi: [f64; LANES],
    lo: [f64; LANES],
}

impl Lanes {
    #[inline(always)]
    fn splat(v: f64) -> Lanes {
        Lanes {
            hi: [v; LANES],
            lo: [0.0; LANES],
        }
    }

    #[inline(always)]
    fn get(&self, i: usize) -> Dd {
        Dd(self.hi[i], self.lo[i])
    }

    #[inline(always)]
    fn add(&self, b: &Lanes) -> Lanes {
        let mut o = Lanes::default();
        for i in 0..LANES {
            let v = Dd(self.hi[i], self.lo[i]) + Dd(b.hi[i], b.lo[i]);
            o.hi[i] = v.0;
            o.lo[i] = v.1;
        }
        o
    }

    #[inline(always)]
    fn mul(&self, b: &Lanes) -> Lanes {
        let mut o = Lanes::default();
        for i in 0..LANES {
            let v = Dd(self.hi[i], self.lo[i]) * Dd(b.hi[i], b.lo[i]);
            o.hi[i] = v.0;
            o.lo[i] = v.1;
        }
        o
    }

    /// (self - c) * q - qm * e, c and e exact f64: one step of the monic recurrence.
    #[inline(always)]
    fn step(&self, c: f64, q: &Lanes, qm: &Lanes, e: f64) -> Lanes {
        let mut o = Lanes::default();
        for i in 0..LANES {
            let t = Dd(self.hi[i], self.lo[i]).sub_f64(c) * Dd(q.hi[i], q.lo[i]);
            let v = t - Dd(qm.hi[i], qm.lo[i]).mul_f64(e);
            o.hi[i] = v.0;
            o.lo[i] = v.1;
        }
        o
    }
}

/// Everything one centre-of-mass point needs (see [`extended`]).
struct Ctx {
    d: usize,
    l: usize,
    order: Order,
    nt: usize,
    nr: usize,
    kmax: usize,
    a_lag: f64,
    a_chi: f64,
    beta: Dd,
    inv_th: Dd,
    inv_thc: Dd,
    w1: Dd,
    w2: Dd,
    b_d: Dd,
    radial: Vec<(Dd, Dd)>,
    svec: Vec<([Dd; 3], Dd, Dd)>,
    norm_t: Vec<Dd>,
    chi_fac: Vec<Dd>,
    rows: Vec<bool>,
    /// The rows asked for, ascending.
    row_list: Vec<usize>,
    elems: Vec<(usize, usize)>,
}

impl Ctx {
    /// Adds the contribution of the centre-of-mass point `hp` (weight `wh`) to `acc`, using the
    /// fused multiply-add instruction where the processor has it.
    fn point(&self, hp: &[Dd; 3], wh: Dd, acc: &mut [Dd], abs: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
        {
            // SAFETY: the feature was detected at run time.
            unsafe { self.point_fma(hp, wh, acc, abs) };
            return;
        }
        self.point_body(hp, wh, acc, abs);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma,avx2")]
    fn point_fma(&self, hp: &[Dd; 3], wh: Dd, acc: &mut [Dd], abs: &mut [f64]) {
        self.point_body(hp, wh, acc, abs);
    }

    #[inline(always)]
    fn point_body(&self, hp: &[Dd; 3], wh: Dd, acc: &mut [Dd], abs: &mut [f64]) {
        let (d, l, nt, nr, kmax) = (self.d, self.l, self.nt, self.nr, self.kmax);
        let ne = self.elems.len();
        let mut q = vec![dd(0.0); nt.max(nr).max(kmax + 1)];
        let mut zsum = vec![dd(0.0); nt];
        let mut zabs = vec![0.0f64; nt];
        let mut trial = vec![dd(0.0); nr];
        let mut chi = [dd(0.0); KS.len()];
        for &(gm, wg) in &self.radial {
            let g = if d == 3 {
                [dd(0.0), dd(0.0), gm]
            } else {
                [gm, dd(0.0), dd(0.0)]
            };
            let c1: [Dd; 3] = std::array::from_fn(|i| hp[i] + self.w1 * g[i]);
            let c2: [Dd; 3] = std::array::from_fn(|i| hp[i] - self.w2 * g[i]);
            let (ct, cx) = match self.order {
                Order::First => (c2, c1),
                Order::Second => (c1, c2),
            };
            // trial p_n'(c_t^2/theta) (the |c_t|^l sits in the zonal factor)
            monic(dot(&ct, &ct) * self.inv_th, self.a_lag, &mut q[..nr]);
            for (t, (qv, nv)) in trial.iter_mut().zip(q.iter().zip(&self.norm_t)) {
                *t = *qv * *nv;
            }
            monic(dot(&cx, &cx) * self.inv_thc, self.a_chi, &mut q[..kmax + 1]);
            for ((c, &k), f) in chi.iter_mut().zip(&KS).zip(&self.chi_fac) {
                *c = q[k] * *f;
            }
            // gain minus loss of the test functions, paired with the trial harmonic
            // impact points in groups of LANES (padded with zero weights)
            let mut zl = vec![Lanes::default(); self.row_list.len()];
            let mut za = vec![[0.0f64; LANES]; self.row_list.len()];
            for grp in self.svec.chunks(LANES) {
                let pick = |i: usize| &grp[i.min(grp.len() - 1)];
                let mut x = Lanes::default();
                let mut f = Lanes::default();
                for i in 0..LANES {
                    let (sv, mu, ws) = pick(i);
                    let v = self.beta * gm * *mu;
                    let c1p: [Dd; 3] = std::array::from_fn(|j| c1[j] - v * sv[j]);
                    let xi = dot(&c1p, &c1p) * self.inv_th;
                    let fi = if i < grp.len() {
                        *ws * zonal(d, l, &c1p, &ct)
                    } else {
                        dd(0.0)
                    };
                    (x.hi[i], x.lo[i], f.hi[i], f.lo[i]) = (xi.0, xi.1, fi.0, fi.1);
                }
                // monic recurrence in lanes, accumulating f q_n for the rows asked for
                let (mut qm, mut qc) = (Lanes::splat(0.0), Lanes::splat(1.0));
                let mut r = 0;
                for k in 0..nt {
                    if k > 0 {
                        let kf = (k - 1) as f64;
                        let qn = x.step(
                            2.0 * kf + self.a_lag + 1.0,
                            &qc,
                            &qm,
                            kf * (kf + self.a_lag),
                        );
                        (qm, qc) = (qc, qn);
                    }
                    if self.rows[k] {
                        zl[r] = zl[r].add(&f.mul(&qc));
                        for (z, (fh, qh)) in za[r].iter_mut().zip(f.hi.iter().zip(&qc.hi)) {
                            *z += (fh * qh).abs();
                        }
                        r += 1;
                    }
                }
            }
            for (r, &n) in self.row_list.iter().enumerate() {
                let mut t = dd(0.0);
                for i in 0..LANES {
                    t += zl[r].get(i);
                }
                zsum[n] = t;
                zabs[n] = za[r].iter().sum();
            }
            let f = self.b_d * zonal(d, l, &c1, &ct);
            monic(dot(&c1, &c1) * self.inv_th, self.a_lag, &mut q[..nt]);
            for n in 0..nt {
                if self.rows[n] {
                    zsum[n] -= f * q[n];
                    zabs[n] += (f.0 * q[n].0).abs();
                }
            }
            let w = wh * wg;
            for (ki, c) in chi.iter().enumerate() {
                let wc = w * *c;
                for (e, &(n, m)) in self.elems.iter().enumerate() {
                    acc[ki * ne + e] += wc * (zsum[n] * self.norm_t[n]) * trial[m];
                    abs[ki * ne + e] += (wc.0 * zabs[n] * self.norm_t[n].0 * trial[m].0).abs();
                }
            }
        }
    }
}

/// Extended-precision elements: value[k][e] and the sum of the absolute values of the
/// quadrature terms abs[k][e] (the scale on which rounding acts; |value| <= abs).
struct Extended {
    value: Vec<Vec<Dd>>,
    abs: Vec<Vec<f64>>,
}

/// The elements `elems` (row n = test, column n' = trial) of the component matrices of `order`
/// for chi components `KS`, in double-double.
fn extended(case: &Case, order: Order, elems: &[(usize, usize)]) -> Extended {
    let Case {
        d,
        l,
        alpha,
        theta,
        chi_theta,
    } = *case;
    let nt = elems.iter().map(|e| e.0).max().unwrap() + 1; // test functions 0..nt
    let nr = elems.iter().map(|e| e.1).max().unwrap() + 1; // trial functions 0..nr
    let kmax = *KS.iter().max().unwrap();
    let ma = 2 * l + d; // exponent a = l + d/2 - 1 = ma/2 - 1
    let a_lag = ma as f64 / 2.0 - 1.0;
    let a_chi = d as f64 / 2.0 - 1.0;
    let beta = dd(0.5 * (1.0 + alpha));
    let (th, thc) = (dd(theta), dd(chi_theta));
    let (inv_th, inv_thc) = (dd(1.0) / th, dd(1.0) / thc);
    // pair Gaussian e^(-a c1^2 - b c2^2)
    let (pa, pb) = match order {
        Order::First => (inv_thc, inv_th),
        Order::Second => (inv_th, inv_thc),
    };
    let sig = pa + pb;
    let (w1, w2) = (pb / sig, pa / sig);
    let kap = pa * pb / sig;
    // degrees: test p_t, trial p_r (in the velocities), total D
    let deg = elems
        .iter()
        .map(|&(n, m)| 2 * n + 2 * m + 2 * l + 2 * kmax)
        .max()
        .unwrap();
    let p_t = 2 * (nt - 1) + l;
    // centre of mass: full Hermite rule per component, scaled to e^(-sig H^2)
    let h = hermite(deg / 2 + 1);
    let sc = dd(1.0) / sig.sqrt();
    let hn: Vec<(Dd, Dd)> =
        h.x.iter()
            .zip(&h.w)
            .map(|(x, w)| (*x * sc, *w * sc))
            .collect();
    // the component normal to g^ and s (y) enters through its square only: fold the symmetric
    // rule onto y >= 0 (by index, so that an odd rule's middle node is exactly 0)
    let mut sorted = hn.clone();
    sorted.sort_by(|p, q| p.0 .0.total_cmp(&q.0 .0));
    let nh = sorted.len();
    let fold: Vec<(Dd, Dd)> = (0..nh)
        .filter(|i| 2 * i + 1 >= nh)
        .map(|i| {
            if 2 * i + 1 == nh {
                (dd(0.0), sorted[i].1)
            } else {
                (sorted[i].0, sorted[i].1 * dd(2.0))
            }
        })
        .collect();
    let mut hpts: Vec<([Dd; 3], Dd)> = Vec::new();
    // (d = 2: y is normal to g^ = e_x, and the reflection y -> -y, t -> -t leaves the
    // integrand unchanged, so H_y is folded with the full t rule)
    for &(x, wx) in &hn {
        if d == 3 {
            for &(z, wz) in &hn {
                for &(y, wy) in &fold {
                    hpts.push(([x, y, z], wx * wy * wz));
                }
            }
        } else {
            for &(y, wy) in &fold {
                hpts.push(([x, y, dd(0.0)], wx * wy));
            }
        }
    }
    // |g|: int g^d e^(-kap g^2) f dg = (1/2) kap^(-(d+1)/2) int y^((d-1)/2) e^(-y) f(y/kap) dy
    let rl = laguerre(deg / 4 + 1, d + 1);
    let gfac = if d == 3 {
        dd(0.5) / (kap * kap)
    } else {
        dd(0.5) / (kap * kap.sqrt())
    };
    let radial: Vec<(Dd, Dd)> =
        rl.x.iter()
            .zip(&rl.w)
            .map(|(y, w)| ((*y / kap).sqrt(), *w * gfac))
            .collect();
    // impact vector s with the weight (s.g^) dOmega_s; g^ = e_z (d = 3) or e_x (d = 2);
    // mu = s.g^. Loss: int (s.g^) dOmega_s = pi (d = 3), 2 (d = 2).
    let mut svec: Vec<([Dd; 3], Dd, Dd)> = Vec::new(); // (s, mu, weight)
    let b_d = if d == 3 {
        // pi int_0^1 du over u = mu^2, polynomial of degree p_t in u
        let r = legendre(p_t / 2 + 1);
        for (t, w) in r.x.iter().zip(&r.w) {
            let u = (*t + dd(1.0)) * dd(0.5);
            let mu = u.sqrt();
            let sp = (dd(1.0) - u).sqrt();
            svec.push(([sp, dd(0.0), mu], mu, *w * dd(0.5) * Dd::PI));
        }
        Dd::PI
    } else {
        // t = sin(angle to g) on [-1, 1], even polynomial of degree 2 p_t
        let r = legendre(p_t + 1);
        for (t, w) in r.x.iter().zip(&r.w) {
            let mu = (dd(1.0) - *t * *t).sqrt();
            svec.push(([mu, *t, dd(0.0)], mu, *w));
        }
        dd(2.0)
    };
    let norm_t = norms(nt.max(nr), ma);
    // chi's S_k = L_k^(d/2-1) = (-1)^k q_k / k!
    let chi_fac: Vec<Dd> = KS
        .iter()
        .map(|&k| {
            let f: f64 = (1..=k).map(|i| i as f64).product();
            dd(if k % 2 == 0 { 1.0 } else { -1.0 }) / dd(f)
        })
        .collect();
    let rows: Vec<bool> = (0..nt).map(|n| elems.iter().any(|e| e.0 == n)).collect();
    let ne = elems.len();
    let ctx = Ctx {
        d,
        l,
        order,
        nt,
        nr,
        kmax,
        a_lag,
        a_chi,
        beta,
        inv_th,
        inv_thc,
        w1,
        w2,
        b_d,
        radial,
        svec,
        norm_t: norm_t.clone(),
        chi_fac,
        row_list: (0..nt).filter(|&n| rows[n]).collect(),
        rows,
        elems: elems.to_vec(),
    };
    let zero = || (vec![dd(0.0); KS.len() * ne], vec![0.0f64; KS.len() * ne]);
    let (acc, abs) = hpts
        .par_iter()
        .fold(zero, |(mut acc, mut abs), (hp, wh)| {
            ctx.point(hp, *wh, &mut acc, &mut abs);
            (acc, abs)
        })
        .reduce(zero, |(mut x, mut xa), (y, ya)| {
            for (a, b) in x.iter_mut().zip(&y) {
                *a += *b;
            }
            for (a, b) in xa.iter_mut().zip(&ya) {
                *a += *b;
            }
            (x, xa)
        });
    // prefactor (theta theta_chi)^(-d/2) pi^(-d) K_d^2 theta^(-l), K_d^2 = 2 pi^(d/2); the
    // 1/|S| of the addition theorem cancels the |S| of the direction of g
    let pi_half_d = if d == 3 {
        Dd::PI * Dd::PI.sqrt()
    } else {
        Dd::PI
    };
    let tt = th * thc;
    let tt_d = if d == 3 { tt * tt.sqrt() } else { tt };
    let mut th_l = dd(1.0);
    for _ in 0..l {
        th_l *= th;
    }
    let pref = dd(2.0) * pi_half_d / (tt_d * pi_half_d * pi_half_d * th_l);
    Extended {
        value: (0..KS.len())
            .map(|ki| (0..ne).map(|e| acc[ki * ne + e] * pref).collect())
            .collect(),
        abs: (0..KS.len())
            .map(|ki| (0..ne).map(|e| abs[ki * ne + e] * pref.0).collect())
            .collect(),
    }
}

/// A block at alpha = 0.5 with the chi components on the Maxwellian (theta_chi = 1).
const fn case(d: usize, l: usize, theta: f64) -> Case {
    Case {
        d,
        l,
        alpha: 0.5,
        theta,
        chi_theta: 1.0,
    }
}

/// [`measure`] at one N with the elements of that N (no corner).
fn one(case: &Case, order: Order, n: usize) -> Vec<Measured> {
    measure(case, &[(order, elements(&[n], false))], &[n])
}

/// The engine's component matrices of a case at basis size n.
fn engine(case: &Case, n: usize) -> Vec<ComponentMatrices> {
    let spec = BlockSpec::new(
        case.d,
        case.l,
        0.5 * (1.0 + case.alpha),
        case.theta,
        n,
        case.chi_theta,
    )
    .unwrap();
    GaussEngine::default().components(&spec, &KS).unwrap().0
}

/// The elements checked for the sizes `ns`: for each N the first and last rows and columns at
/// their ends, (0, 0), (0, N-1), (N-1, 0), a diagonal element (N/2, N/2) and, if `corner`,
/// (N-1, N-1) (the most expensive: it needs the rules of the full block).
fn elements(ns: &[usize], corner: bool) -> Vec<(usize, usize)> {
    let mut e = vec![(0, 0)];
    for &n in ns {
        e.extend([(0, n - 1), (n - 1, 0), (n / 2, n / 2)]);
        if corner {
            e.push((n - 1, n - 1));
        }
    }
    e.sort_unstable();
    e.dedup();
    e
}

/// The engine's error at one N over the elements with indices < N.
#[derive(Clone, Copy, Debug)]
struct Measured {
    n: usize,
    /// max |engine - extended| / max |engine matrix element|.
    rel: f64,
    /// max |engine - extended| / |extended| over the elements above 1e-3 of the scale.
    elem: f64,
    /// max |engine - extended| / (eps sum |quadrature terms|): the error in units of the
    /// rounding scale of the sums.
    ulps: f64,
    /// max sum |quadrature terms| / max |engine matrix element| over the elements new at this N
    /// (max(n, n') = N - 1): how far the terms of the sums outgrow the block.
    growth: f64,
    /// (k, n, n') of the element with the largest error relative to the scale.
    worst: (usize, usize, usize),
}

/// Compares the engine at every N in `ns` with the extended elements of each ordering in
/// `orders` (one engine call per N); one [`Measured`] per (ordering, N).
fn measure(case: &Case, orders: &[(Order, Vec<(usize, usize)>)], ns: &[usize]) -> Vec<Measured> {
    measure_with(case, orders, ns).0
}

/// [`measure`], also returning the extended elements of each ordering.
fn measure_with(
    case: &Case,
    orders: &[(Order, Vec<(usize, usize)>)],
    ns: &[usize],
) -> (Vec<Measured>, Vec<Extended>) {
    let exts: Vec<Extended> = orders.iter().map(|(o, e)| extended(case, *o, e)).collect();
    let mut out = Vec::new();
    for &n in ns {
        let mats = engine(case, n);
        for ((order, elems), ext) in orders.iter().zip(&exts) {
            out.push(compare(case, *order, n, &mats, elems, ext));
        }
    }
    (out, exts)
}

/// The engine's error at size n over the elements with indices < n.
fn compare(
    case: &Case,
    order: Order,
    n: usize,
    mats: &[ComponentMatrices],
    elems: &[(usize, usize)],
    ext: &Extended,
) -> Measured {
    {
        let mut m = Measured {
            n,
            rel: 0.0,
            elem: 0.0,
            ulps: 0.0,
            growth: 0.0,
            worst: (0, 0, 0),
        };
        for (ki, c) in mats.iter().enumerate() {
            assert_eq!(c.k, KS[ki]);
            let a = match order {
                Order::First => &c.first,
                Order::Second => &c.second,
            };
            let mut scale: f64 = 0.0;
            for j in 0..n {
                for i in 0..n {
                    scale = scale.max(a[(i, j)].abs());
                }
            }
            for (e, &(i, j)) in elems.iter().enumerate() {
                if i >= n || j >= n {
                    continue;
                }
                let x = ext.value[ki][e];
                let diff = (dd(a[(i, j)]) - x).0.abs();
                if diff / scale > m.rel {
                    m.rel = diff / scale;
                    m.worst = (KS[ki], i, j);
                }
                if i.max(j) == n - 1 {
                    m.growth = m.growth.max(ext.abs[ki][e] / scale);
                }
                if x.0.abs() > 1e-3 * scale {
                    m.elem = m.elem.max(diff / x.0.abs());
                }
                m.ulps = m.ulps.max(diff / (f64::EPSILON * ext.abs[ki][e]));
            }
        }
        let Case {
            d,
            l,
            alpha,
            theta,
            chi_theta,
        } = *case;
        eprintln!(
            "d={d} l={l} alpha={alpha} theta={theta} theta_chi={chi_theta} {order:?} N={n}: \
             |engine - extended|/max = {:.2e} (k, n, n' = {:?}), element-wise {:.2e}, \
             {:.1} eps*sum|terms|, sum|terms|/max = {:.1e}",
            m.rel, m.worst, m.elem, m.ulps, m.growth
        );
        m
    }
}

/// The bound on the engine's error, in units of eps times the sum of the absolute values of
/// the quadrature terms of the element (the scale on which double rounding acts): N. Each
/// radial value comes from an N-step recurrence, and the matrix element is a sum of products
/// of such values; a worst-case accumulation of one rounding per step of the longest
/// recurrence gives N eps sum|terms|, while the Gauss rules themselves (relative errors of a
/// few eps on nodes and weights) add O(1) eps sum|terms|. Measured with the polar rule of
/// issue 27: at most 25.1 (N = 32), 19.9 (N = 40), 27.5 (N = 48; the tensor rule before it: 23, 18,
/// 12), so the bound is not reached but is of the observed order.
fn bound(n: usize) -> f64 {
    n as f64
}

fn check(ms: &[Measured], what: &str) {
    for m in ms {
        assert!(
            m.ulps < bound(m.n) && m.rel < 1e-12,
            "{what} N = {}: error {:.2e} of the largest element, {:.1} eps*sum|terms| (bound {})",
            m.n,
            m.rel,
            m.ulps,
            bound(m.n)
        );
    }
}

/// d = 2 at N = 40 and 48: l = 1 at theta = 2 with the corner (N-1, N-1), both orderings;
/// l = 2 at theta = 1 (N = 48) and l = 0 at theta = 1 (N = 40) (first and last rows and
/// columns, a diagonal element). d = 3: l = 1 at theta = 2, N = 24 (the d = 3 engine at N = 40-48 takes minutes;
/// see the ignored test below).
#[test]
fn engine_matches_extended_precision_at_n40_and_n48() {
    let ns = [40, 48];
    let a = case(2, 1, 2.0);
    let both = [
        (Order::First, elements(&ns, true)),
        (Order::Second, elements(&ns, false)),
    ];
    check(&measure(&a, &both, &ns), "d=2 l=1 theta=2");
    let c = case(2, 2, 1.0);
    check(&one(&c, Order::First, 48), "d=2 l=2 first");
    let z = case(2, 0, 1.0);
    check(&one(&z, Order::Second, 40), "d=2 l=0 second");
    let s = case(3, 1, 2.0);
    check(&one(&s, Order::First, 24), "d=3 l=1 first");
}

/// Condition numbers sigma_max/sigma_min of an N x N matrix (nalgebra SVD).
fn condition(m: &faer::Mat<f64>) -> f64 {
    let n = m.nrows();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| m[(i, j)]);
    let sv = a.singular_values();
    sv.max() / sv.min()
}

/// The study behind docs/verdicts.md "Where double precision ends": the engine's error at
/// N = 16..48 against the extended elements, the growth of the quadrature terms and the
/// condition numbers of the assembled blocks (`condition_of_the_blocks`). Ignored by default
/// (about ten minutes on one core: the d = 3 engine at N = 48 alone takes over a minute); run with
/// `cargo test --release --test extended_precision -- --ignored --nocapture`.
#[test]
#[ignore]
fn where_double_precision_ends() {
    let ns = [16, 24, 32, 40, 48];
    let a = case(2, 1, 2.0);
    // the first ordering's elements reach N = 64 (beyond the engine's limit: extended only)
    let ns_ext = [16, 24, 32, 40, 48, 56, 64];
    let both = [
        (Order::First, elements(&ns_ext, true)),
        (Order::Second, elements(&ns, false)),
    ];
    let (ms, exts) = measure_with(&a, &both, &ns);
    check(&ms, "d=2 l=1 theta=2");
    // the rounding scale a double engine would meet: sum |terms| of the elements new at N,
    // relative to the largest computed element of the component (at N <= 48 that is the
    // engine's block maximum, compare the growth printed above)
    let (elems, ext) = (&both[0].1, &exts[0]);
    for (ki, k) in KS.iter().enumerate() {
        let top = ext.value[ki].iter().fold(0.0f64, |m, v| m.max(v.0.abs()));
        for &n in &ns_ext {
            let g = elems
                .iter()
                .zip(&ext.abs[ki])
                .filter(|(e, _)| e.0.max(e.1) == n - 1)
                .fold(0.0f64, |m, (_, a)| m.max(*a));
            eprintln!(
                "d=2 l=1 theta=2 first k={k} N={n}: sum|terms|/max (extended) = {:.1e}",
                g / top
            );
        }
    }
    let c = case(2, 2, 1.0);
    check(
        &measure(&c, &[(Order::First, elements(&[24, 48], true))], &[24, 48]),
        "d=2 l=2 first",
    );
    let s = case(3, 1, 2.0);
    let n3 = [24, 32, 40, 48];
    check(
        &measure(&s, &[(Order::First, elements(&n3, false))], &n3),
        "d=3 l=1 first",
    );
    let s0 = case(3, 0, 1.0);
    check(&one(&s0, Order::Second, 48), "d=3 l=0 second");
    for n in [64, 96] {
        eprintln!(
            "N = {n}: rules off by {:.2} x 2n eps at most",
            rule_errors(n)
        );
    }
}

/// Condition numbers of the assembled blocks (first-Sonine chi, alpha = 0.5) at N = 16..48
/// (d = 3 up to 32): Lambda^(l) = A + (zeta0/2) D, the collision part A (singular for l = 1:
/// momentum) and the drift D, with the smallest singular value of Lambda and the smallest
/// |eigenvalue| of Lambda, which say whether a large condition number comes from an eigenvalue
/// near zero (the spectrum) or from non-normality. Ignored (about a minute); part of the study.
#[test]
#[ignore]
fn condition_of_the_blocks() {
    for (d, l, theta) in [(2, 1, 2.0), (2, 2, 1.0), (3, 1, 2.0)] {
        for n in [16, 24, 32, 40, 48] {
            if d == 3 && n > 32 {
                continue;
            }
            let mut req = AssemblyRequest::first_sonine(d, 0.5, &[l], n).unwrap();
            req.theta = theta;
            let asm = assemble(&req, &GaussEngine::default()).unwrap();
            let b = &asm.blocks[0];
            let lam = nalgebra::DMatrix::from_fn(n, n, |i, j| b.lambda[(i, j)]);
            let sv = lam.singular_values();
            let ev = lam.complex_eigenvalues();
            let emin = ev.iter().fold(f64::INFINITY, |m, z| m.min(z.norm()));
            let emax = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
            // sensitivity of a transport-like observable to element errors at the measured
            // level: x = Lambda^(-1) e_j with j the source function (heat flux n = 1 for
            // l = 1, shear n = 0 for l = 2), observable x_j; Lambda perturbed by
            // 1e-14 max|Lambda| times a fixed pseudo-random sign pattern (three patterns)
            let j = if l == 1 { 1 } else { 0 };
            let top = lam.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut e = nalgebra::DVector::zeros(n);
            e[j] = 1.0;
            let x = lam.clone().lu().solve(&e).unwrap();
            // (a) absolute errors 1e-14 max|Lambda|, (b) element-wise relative errors
            // 1e-13 |Lambda_ij| (the two ends of the measured error pattern)
            let (mut da, mut db): (f64, f64) = (0.0, 0.0);
            let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
            for _ in 0..3 {
                let mut signs = Vec::with_capacity(n * n);
                for _ in 0..n * n {
                    seed = seed
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    signs.push(if seed >> 63 == 1 { 1.0 } else { -1.0 });
                }
                let pa = nalgebra::DMatrix::from_fn(n, n, |r, c| 1e-14 * top * signs[r * n + c]);
                let pb = nalgebra::DMatrix::from_fn(n, n, |r, c| {
                    1e-13 * lam[(r, c)].abs() * signs[r * n + c]
                });
                let xa = (&lam + pa).lu().solve(&e).unwrap();
                let xb = (&lam + pb).lu().solve(&e).unwrap();
                da = da.max(((xa[j] - x[j]) / x[j]).abs());
                db = db.max(((xb[j] - x[j]) / x[j]).abs());
            }
            eprintln!(
                "d={d} l={l} alpha=0.5 theta={theta} N={n}: observable x_{j} moves by {da:.1e} \
                 (errors 1e-14 max) or {db:.1e} (errors 1e-13 element-wise)"
            );
            eprintln!(
                "d={d} l={l} alpha=0.5 theta={theta} N={n}: cond(Lambda) = {:.2e} \
                 (sigma {:.2e}..{:.2e}, |eigenvalue| {:.2e}..{:.2e}), cond(A) = {:.2e}, \
                 cond(D) = {:.2e}",
                condition(&b.lambda),
                sv.min(),
                sv.max(),
                emin,
                emax,
                condition(&b.collision),
                condition(&b.drift)
            );
        }
    }
}

/// The engine's double-precision Gauss rules (`sonine::quadrature`, as sized by
/// `exact_orders`) against the double-double rules: largest relative error of a node and of a
/// weight, for the rule sizes of blocks l = 2 with N = 24 and 48. Bound: 2n eps for a rule of
/// n nodes. A node polished by Newton in double is correct to a few eps relative; a Christoffel
/// weight 1/sum_(k<n) p_k^2 sums n positive terms, p_k coming from a k-step recurrence with up
/// to about k eps relative error (2k eps for p_k^2), so the worst case is 2n eps. (A first
/// guess of 64 eps for all sizes was wrong: the Legendre weights measure 0.8-0.95 n eps, 79 eps
/// at 100 nodes, nearly the worst case; Hermite and Laguerre weights 0.3-0.6 n eps, nodes a
/// few eps.) These weight errors, 1e-14 relative at N = 48, are the floor of the elements'
/// accuracy.
#[test]
fn double_rules_agree_with_extended_rules() {
    for n in [24, 48] {
        let worst = rule_errors(n);
        assert!(worst < 1.0, "N = {n}: rules off by {worst:.2} x 2n eps");
    }
}

/// The largest error of the engine's rules for block size N (l = 2, chi up to S_2), in units of
/// 2n eps (n the size of the rule).
fn rule_errors(n: usize) -> f64 {
    let o = exact_orders(2, n, 2, 0);
    let mut worst: f64 = 0.0; // in units of n eps
    let mut rules: Vec<(String, Vec<f64>, Vec<f64>, Rule)> = Vec::new();
    let h = gauss_hermite(o.hermite).unwrap();
    rules.push((
        format!("hermite {}", o.hermite),
        h.nodes,
        h.weights,
        hermite(o.hermite),
    ));
    for (m, a) in [(3, 0.5), (4, 1.0)] {
        let r = gauss_laguerre(o.radial, a).unwrap();
        rules.push((
            format!("laguerre {} a={a}", o.radial),
            r.nodes,
            r.weights,
            laguerre(o.radial, m),
        ));
    }
    for k in [o.angular, 2 * o.angular] {
        let r = gauss_legendre(k).unwrap();
        rules.push((format!("legendre {k}"), r.nodes, r.weights, legendre(k)));
    }
    for (name, x64, w64, r) in &rules {
        let (mut ex, mut ew): (f64, f64) = (0.0, 0.0);
        for (i, (x, w)) in x64.iter().zip(w64).enumerate() {
            // the double-double rule was seeded with these nodes, in the same order
            let (xd, wd) = (r.x[i], r.w[i]);
            if xd.0 != 0.0 {
                ex = ex.max(((dd(*x) - xd) / xd).0.abs());
            }
            ew = ew.max(((dd(*w) - wd) / wd).0.abs());
        }
        eprintln!(
            "N = {n}: {name}: node {:.1} eps, weight {:.1} eps",
            ex / f64::EPSILON,
            ew / f64::EPSILON
        );
        worst = worst.max(ex.max(ew) / (2.0 * x64.len() as f64 * f64::EPSILON));
    }
    worst
}
