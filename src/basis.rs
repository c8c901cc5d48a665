//! Laguerre-Burnett radial functions (physics.md section 4).
//!
//! Trial functions psi_nlm = M R_nl Y_lm and test functions phi_nlm = R_nl Y_lm with
//!
//!   R_nl(c) = sqrt(2 pi^(d/2)) c^l p_n(c^2),
//!
//! where p_n is the orthonormal Laguerre polynomial for the weight x^a e^(-x), a = l + d/2 - 1,
//! evaluated by its three-term recurrence (never through monomials):
//!
//!   b_(n+1) p_(n+1) = (x - (2n + a + 1)) p_n - b_n p_(n-1),   b_n = sqrt(n (n + a)),
//!   p_0 = 1/sqrt(Gamma(a + 1)).
//!
//! With the Maxwellian M = pi^(-d/2) e^(-c^2) and real orthonormal spherical harmonics,
//! int M R_nl R_n'l c^(d-1) dc = delta_nn'. The optional scale theta > 0 maps
//! R(c) -> R(c / sqrt(theta)) for test functions and M R -> theta^(-d/2) M(c/sqrt theta) R(c/sqrt theta)
//! for trial functions, which leaves the pairing int phi psi = delta unchanged.
//! Velocities are in units of v0 = sqrt(2T/m).

use crate::error::{check_dim, Result, SonineError};

/// Largest angular momentum supported by the basis and the collision engine.
pub const MAX_L: usize = 4;

/// Laguerre exponent a = l + d/2 - 1 of the radial weight x^a e^(-x) for block l.
pub fn laguerre_exponent(d: usize, l: usize) -> f64 {
    l as f64 + d as f64 / 2.0 - 1.0
}

/// Orthonormal Laguerre polynomials p_0..p_(n-1) for the weight x^a e^(-x) (a > -1).
#[derive(Clone, Debug)]
pub struct Laguerre {
    table: RecurrenceTable,
}

impl Laguerre {
    /// Recurrence for n polynomials, exponent a > -1.
    pub fn new(n: usize, a: f64) -> Result<Self> {
        if !(a > -1.0 && a.is_finite()) {
            return Err(SonineError::InvalidParameter(format!(
                "Laguerre exponent must be > -1, got {a}"
            )));
        }
        Ok(Self {
            table: RecurrenceTable::with_exponent(n, a),
        })
    }

    /// Number of polynomials.
    pub fn len(&self) -> usize {
        self.table.n
    }

    /// True when the family is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Exponent a of the weight x^a e^(-x).
    pub fn exponent(&self) -> f64 {
        self.table.a
    }

    /// Values p_k(x), k < out.len() (<= len()).
    #[inline]
    pub fn values(&self, x: f64, out: &mut [f64]) {
        if !out.is_empty() {
            self.table.write(x, 1.0, out);
        }
    }

    /// Values p_k(x) and derivatives dp_k/dx, k < vals.len().
    pub fn values_and_derivatives(&self, x: f64, vals: &mut [f64], ders: &mut [f64]) {
        let n = vals.len();
        assert_eq!(n, ders.len());
        if n == 0 {
            return;
        }
        let (t, tn, a) = (&self.table.t, self.table.n, self.table.a);
        let (mut pm, mut p) = (0.0, t[0]);
        let (mut dm, mut dp) = (0.0, 0.0);
        vals[0] = p;
        ders[0] = 0.0;
        for k in 1..n {
            let alpha = 2.0 * (k - 1) as f64 + a + 1.0;
            let pn = ((x - alpha) * p - t[k] * pm) * t[tn + k];
            let dn = (p + (x - alpha) * dp - t[k] * dm) * t[tn + k];
            pm = p;
            p = pn;
            dm = dp;
            dp = dn;
            vals[k] = p;
            ders[k] = dp;
        }
    }
}

/// The radial functions R_nl, n = 0..N-1, of one block l, with scale theta.
#[derive(Clone, Debug)]
pub struct RadialBasis {
    d: usize,
    l: usize,
    theta: f64,
    lag: Laguerre,
    norm: f64,
}

impl RadialBasis {
    /// Block l (<= MAX_L) of dimension d in {2, 3} with N >= 1 functions and scale theta > 0.
    pub fn new(d: usize, l: usize, n: usize, theta: f64) -> Result<Self> {
        check_dim(d)?;
        if l > MAX_L {
            return Err(SonineError::InvalidBlock { got: l, max: MAX_L });
        }
        if n == 0 {
            return Err(SonineError::InvalidBasis {
                got: 0,
                max: usize::MAX,
            });
        }
        if !(theta.is_finite() && theta > 0.0) {
            return Err(SonineError::InvalidTheta {
                got: theta,
                min: 0.0,
                max: f64::INFINITY,
            });
        }
        let norm = (2.0 * std::f64::consts::PI.powf(d as f64 / 2.0)).sqrt();
        Ok(Self {
            d,
            l,
            theta,
            lag: Laguerre::new(n, laguerre_exponent(d, l))?,
            norm,
        })
    }

    /// Number of radial functions N.
    pub fn len(&self) -> usize {
        self.lag.len()
    }

    /// Always false (N >= 1).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.d
    }

    /// Angular momentum l.
    pub fn l(&self) -> usize {
        self.l
    }

    /// Scale theta.
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// The underlying orthonormal Laguerre family (argument x = c^2/theta).
    pub fn laguerre(&self) -> &Laguerre {
        &self.lag
    }

    /// R_nl(c/sqrt(theta)) for n < out.len(), c >= 0 (dimensionless speed).
    pub fn values(&self, c: f64, out: &mut [f64]) {
        let u = c / self.theta.sqrt();
        self.lag.values(u * u, out);
        let f = self.norm * u.powi(self.l as i32);
        out.iter_mut().for_each(|v| *v *= f);
    }

    /// Values R_nl(c/sqrt theta) and derivatives d/dc of the same, for n < vals.len().
    pub fn values_and_derivatives(&self, c: f64, vals: &mut [f64], ders: &mut [f64]) {
        let s = self.theta.sqrt();
        let u = c / s;
        let mut dp = vec![0.0; ders.len()];
        self.lag.values_and_derivatives(u * u, vals, &mut dp);
        let l = self.l as i32;
        let ul = u.powi(l);
        let dul = if l == 0 {
            0.0
        } else {
            l as f64 * u.powi(l - 1)
        };
        for k in 0..vals.len() {
            let p = vals[k];
            vals[k] = self.norm * ul * p;
            // d/du [u^l p(u^2)] = l u^(l-1) p + 2 u^(l+1) p'
            ders[k] = self.norm * (dul * p + 2.0 * u * ul * dp[k]) / s;
        }
    }
}

/// The orthonormal Laguerre recurrence of block (d, l) as a flat table for the hot loops of the
/// collision engines: `t[0] = p_0, t[k] = b_(k-1), t[n+k] = 1/b_k` (k = 1..n-1), so that
/// `p_k = ((x - (2k - 1 + a)) p_(k-1) - t[k] p_(k-2)) t[n+k]` costs no square root or division.
#[derive(Clone, Debug)]
pub struct RecurrenceTable {
    a: f64,
    n: usize,
    t: Vec<f64>,
}

impl RecurrenceTable {
    /// Table for N polynomials of block l in dimension d.
    pub fn new(d: usize, l: usize, n: usize) -> Self {
        Self::with_exponent(n, laguerre_exponent(d, l))
    }

    /// Table for N polynomials of the weight x^a e^(-x) (a > -1, checked by [`Laguerre::new`]).
    pub fn with_exponent(n: usize, a: f64) -> Self {
        let mut t = vec![0.0; 2 * n.max(1)];
        t[0] = (-0.5 * libm::lgamma(a + 1.0)).exp();
        for k in 1..n {
            let km = (k - 1) as f64;
            t[k] = (km * (km + a)).sqrt();
            let kf = k as f64;
            t[n + k] = 1.0 / (kf * (kf + a)).sqrt();
        }
        Self { a, n, t }
    }

    /// `out[k] += scale p_k(x)`, k < out.len() (<= N).
    #[inline(always)]
    pub fn accumulate(&self, x: f64, scale: f64, out: &mut [f64]) {
        let (t, n) = (&self.t, self.n);
        let mut pm = 0.0;
        let mut p = scale * t[0];
        out[0] += p;
        for (k, o) in out.iter_mut().enumerate().skip(1) {
            let alpha = 2.0 * (k - 1) as f64 + self.a + 1.0;
            let pn = ((x - alpha) * p - t[k] * pm) * t[n + k];
            pm = p;
            p = pn;
            *o += p;
        }
    }

    /// `out[k] += sum_j scale[j] p_k(x[j])` for M points at once: the M recurrences are
    /// independent, so they run in parallel in the pipeline instead of waiting on each other.
    #[inline(always)]
    pub fn accumulate_many<const M: usize>(&self, x: [f64; M], scale: [f64; M], out: &mut [f64]) {
        let (t, n) = (&self.t, self.n);
        let mut pm = [0.0; M];
        let mut p: [f64; M] = std::array::from_fn(|j| scale[j] * t[0]);
        out[0] += p.iter().sum::<f64>();
        for (k, o) in out.iter_mut().enumerate().skip(1) {
            let alpha = 2.0 * (k - 1) as f64 + self.a + 1.0;
            let (b, ib) = (t[k], t[n + k]);
            let mut sum = 0.0;
            for j in 0..M {
                let pn = ((x[j] - alpha) * p[j] - b * pm[j]) * ib;
                pm[j] = p[j];
                p[j] = pn;
                sum += pn;
            }
            *o += sum;
        }
    }

    /// `out_a[k] += sa p_k(xa)` and `out_b[k] += sb p_k(xb)` with the two recurrences interleaved.
    #[inline(always)]
    pub fn accumulate2(
        &self,
        (xa, sa): (f64, f64),
        out_a: &mut [f64],
        (xb, sb): (f64, f64),
        out_b: &mut [f64],
    ) {
        let (t, n) = (&self.t, self.n);
        let (mut pma, mut pa) = (0.0, sa * t[0]);
        let (mut pmb, mut pb) = (0.0, sb * t[0]);
        out_a[0] += pa;
        out_b[0] += pb;
        for k in 1..out_a.len().min(out_b.len()) {
            let alpha = 2.0 * (k - 1) as f64 + self.a + 1.0;
            let (b, ib) = (t[k], t[n + k]);
            let na = ((xa - alpha) * pa - b * pma) * ib;
            let nb = ((xb - alpha) * pb - b * pmb) * ib;
            pma = pa;
            pa = na;
            pmb = pb;
            pb = nb;
            out_a[k] += pa;
            out_b[k] += pb;
        }
    }

    /// `out[k] = scale p_k(x)`, k < out.len() (<= N).
    #[inline(always)]
    pub fn write(&self, x: f64, scale: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        self.accumulate(x, scale, out);
    }
}
