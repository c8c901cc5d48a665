//! Double-double arithmetic (a hand-written two-sum/two-prod type, about 32 digits; every
//! operation inlined so that the hot loop uses the fused multiply-add) and Gauss rules polished
//! in it, for the extended-precision tests (`tests/extended_precision_*.rs`).

use sonine::quadrature::{gauss_hermite, gauss_laguerre, gauss_legendre};

/// A double-double number hi + lo with |lo| <= ulp(hi)/2 (about 32 significant digits), from
/// the error-free transformations two-sum and two-prod (fused multiply-add). Every operation
/// is inlined, so the hot loop compiled with the fma target feature uses the instruction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dd(pub f64, pub f64);

#[inline(always)]
pub fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

#[inline(always)]
pub fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd(s, b - (s - a))
}

#[inline(always)]
pub fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    Dd(p, a.mul_add(b, -p))
}

impl Dd {
    pub const PI: Dd = Dd(std::f64::consts::PI, 1.2246467991473532e-16);

    #[inline(always)]
    pub fn mul_f64(self, b: f64) -> Dd {
        let p = two_prod(self.0, b);
        quick_two_sum(p.0, self.1.mul_add(b, p.1))
    }

    #[inline(always)]
    pub fn sub_f64(self, b: f64) -> Dd {
        let s = two_sum(self.0, -b);
        quick_two_sum(s.0, s.1 + self.1)
    }

    #[inline(always)]
    pub fn sqrt(self) -> Dd {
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

pub fn dd(x: f64) -> Dd {
    Dd(x, 0.0)
}

/// Gamma(m/2) for a positive integer m, in double-double.
pub fn gamma_half(m: usize) -> Dd {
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
pub struct Rule {
    pub x: Vec<Dd>,
    pub w: Vec<Dd>,
}

/// The n-node Gauss rule of the weight with monic recurrence
/// pi_(k+1) = (x - alpha_k) pi_k - beta_k pi_(k-1) and total mass mu0: the nodes `seeds` are
/// polished by Newton on the orthonormal recurrence in double-double, the weights are the
/// Christoffel numbers 1/sum_(k<n) p_k(x)^2.
pub fn polish(
    seeds: &[f64],
    alpha: &dyn Fn(usize) -> Dd,
    beta: &dyn Fn(usize) -> Dd,
    mu0: Dd,
) -> Rule {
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
pub fn hermite(n: usize) -> Rule {
    let seeds = gauss_hermite(n).unwrap().nodes;
    polish(&seeds, &|_| dd(0.0), &|k| dd(k as f64 / 2.0), Dd::PI.sqrt())
}

/// Generalised Gauss-Laguerre, weight x^(m/2 - 1) e^(-x) on [0, inf) (exponent a = m/2 - 1).
pub fn laguerre(n: usize, m: usize) -> Rule {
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
pub fn legendre(n: usize) -> Rule {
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
pub fn moment_error(r: &Rule, powers: &[usize], exact: &dyn Fn(usize) -> Dd) -> f64 {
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
