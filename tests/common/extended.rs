//! Collision-matrix elements evaluated in double-double (see [`super::double_double`]) for the
//! extended-precision tests (`tests/extended_precision_*.rs`).
//!
//! The route of `tests/extended_precision_*.rs` is the brute-force one of
//! `tests/independent_quadrature.rs` in higher precision, reduced only as far as the run time
//! demands:
//!
//! - Gauss-Hermite, generalised Gauss-Laguerre and Gauss-Legendre rules are polished (in
//!   [`super::double_double`]) by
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

use super::double_double::{dd, gamma_half, hermite, laguerre, legendre, Dd};
use rayon::prelude::*;

/// Which ordering of J a matrix belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// <phi_n, J[chi_k, psi_n']>: chi at c1, trial at c2.
    First,
    /// <phi_n, J[psi_n', chi_k]>: trial at c1, chi at c2.
    Second,
}

/// One block: dimension, angular momentum, restitution, basis and chi scales.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    pub d: usize,
    pub l: usize,
    pub alpha: f64,
    pub theta: f64,
    pub chi_theta: f64,
}

/// Sonine components of chi compared (first-Sonine chi has k = 0 and 2).
pub const KS: [usize; 2] = [0, 2];

/// Monic Laguerre values q_0..q_n at x for exponent a (q_k = (-1)^k k! L_k^(a)).
#[inline(always)]
pub fn monic(x: Dd, a: f64, out: &mut [Dd]) {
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
pub fn norms(n: usize, m: usize) -> Vec<Dd> {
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
pub fn zonal(d: usize, l: usize, a: &[Dd; 3], b: &[Dd; 3]) -> Dd {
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
pub fn dot(a: &[Dd; 3], b: &[Dd; 3]) -> Dd {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Number of impact points whose test-function recurrences run side by side (in lanes, so
/// that the double-double operations of independent points overlap and vectorise).
pub const LANES: usize = 8;

/// LANES double-doubles, structure of arrays.
#[derive(Clone, Copy, Debug, Default)]
pub struct Lanes {
    pub hi: [f64; LANES],
    pub lo: [f64; LANES],
}

impl Lanes {
    #[inline(always)]
    pub fn splat(v: f64) -> Lanes {
        Lanes {
            hi: [v; LANES],
            lo: [0.0; LANES],
        }
    }

    #[inline(always)]
    pub fn get(&self, i: usize) -> Dd {
        Dd(self.hi[i], self.lo[i])
    }

    #[inline(always)]
    pub fn add(&self, b: &Lanes) -> Lanes {
        let mut o = Lanes::default();
        for i in 0..LANES {
            let v = Dd(self.hi[i], self.lo[i]) + Dd(b.hi[i], b.lo[i]);
            o.hi[i] = v.0;
            o.lo[i] = v.1;
        }
        o
    }

    #[inline(always)]
    pub fn mul(&self, b: &Lanes) -> Lanes {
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
    pub fn step(&self, c: f64, q: &Lanes, qm: &Lanes, e: f64) -> Lanes {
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
pub struct Ctx {
    pub d: usize,
    pub l: usize,
    pub order: Order,
    pub nt: usize,
    pub nr: usize,
    pub kmax: usize,
    pub a_lag: f64,
    pub a_chi: f64,
    pub beta: Dd,
    pub inv_th: Dd,
    pub inv_thc: Dd,
    pub w1: Dd,
    pub w2: Dd,
    pub b_d: Dd,
    pub radial: Vec<(Dd, Dd)>,
    pub svec: Vec<([Dd; 3], Dd, Dd)>,
    pub norm_t: Vec<Dd>,
    pub chi_fac: Vec<Dd>,
    pub rows: Vec<bool>,
    /// The rows asked for, ascending.
    pub row_list: Vec<usize>,
    pub elems: Vec<(usize, usize)>,
}

impl Ctx {
    /// Adds the contribution of the centre-of-mass point `hp` (weight `wh`) to `acc`, using the
    /// fused multiply-add instruction where the processor has it.
    pub fn point(&self, hp: &[Dd; 3], wh: Dd, acc: &mut [Dd], abs: &mut [f64]) {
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
    pub fn point_fma(&self, hp: &[Dd; 3], wh: Dd, acc: &mut [Dd], abs: &mut [f64]) {
        self.point_body(hp, wh, acc, abs);
    }

    #[inline(always)]
    pub fn point_body(&self, hp: &[Dd; 3], wh: Dd, acc: &mut [Dd], abs: &mut [f64]) {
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
pub struct Extended {
    pub value: Vec<Vec<Dd>>,
    pub abs: Vec<Vec<f64>>,
}

/// The elements `elems` (row n = test, column n' = trial) of the component matrices of `order`
/// for chi components `KS`, in double-double.
pub fn extended(case: &Case, order: Order, elems: &[(usize, usize)]) -> Extended {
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
