//! Laguerre-Burnett basis (docs/theory.md, section 4): radial functions, their normalisation
//! constants, zonal harmonics and the closed-form drift matrix.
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

use super::check_dim;
use crate::error::{Result, SonineError};
use faer::Mat;
use std::f64::consts::PI;

/// Largest angular momentum supported by the basis and the collision engines.
pub const MAX_L: usize = 12;

/// Largest basis size N (radial functions per block) the engines accept.
pub const MAX_BASIS: usize = 48;

/// Smallest and largest supported basis scale theta. Below theta = 1/2 the reference
/// chi ~ e^(-c^2) is not square integrable with the weight 1/M_theta and the Galerkin sequence
/// diverges; the supported range starts at theta = 1 (wider trial Gaussians), and beyond
/// theta ~ 8 small bases resolve chi too poorly to be useful.
pub const THETA_RANGE: (f64, f64) = (1.0, 8.0);

/// Validate the basis scale theta (dimensionless, in [`THETA_RANGE`]).
pub fn check_theta(theta: f64) -> Result<f64> {
    if theta.is_finite() && theta >= THETA_RANGE.0 && theta <= THETA_RANGE.1 {
        Ok(theta)
    } else {
        Err(SonineError::InvalidTheta {
            got: theta,
            min: THETA_RANGE.0,
            max: THETA_RANGE.1,
        })
    }
}

/// Validate a block's angular momentum l <= [`MAX_L`].
pub fn check_l(l: usize) -> Result<usize> {
    if l <= MAX_L {
        Ok(l)
    } else {
        Err(SonineError::InvalidBlock { got: l, max: MAX_L })
    }
}

/// Validate a basis size 1 <= N <= [`MAX_BASIS`].
pub fn check_basis_size(n: usize) -> Result<usize> {
    if (1..=MAX_BASIS).contains(&n) {
        Ok(n)
    } else {
        Err(SonineError::InvalidBasis {
            got: n,
            max: MAX_BASIS,
        })
    }
}

/// Normalisation constant K_d = sqrt(2 pi^(d/2)) of R_nl = K_d c^l p_n(c^2) (dimensionless).
pub fn radial_norm(d: usize) -> f64 {
    (2.0 * PI.powf(d as f64 / 2.0)).sqrt()
}

/// Area of the unit sphere |S| = 2 pi^(d/2) / Gamma(d/2): 4 pi (d = 3), 2 pi (d = 2).
pub fn sphere_area(d: usize) -> f64 {
    let df = d as f64;
    2.0 * PI.powf(df / 2.0) / libm::tgamma(df / 2.0)
}

/// Hemisphere integral of the hard-sphere kernel, int ds Theta(s.g)(s.g) = b_d |g|:
/// b_3 = pi, b_2 = 2.
pub fn kernel_hemisphere(d: usize) -> f64 {
    if d == 3 {
        PI
    } else {
        2.0
    }
}

/// |x|^l |y|^l G_l(x.y/(|x||y|)) from s = x.y and r = |x|^2 |y|^2: the zonal function of the
/// addition theorem sum_m Y_lm(x) Y_lm(y) = dim_l G_l / |S|, Legendre P_l (d = 3) or
/// cos(l theta) (d = 2), by the homogeneous recurrences
/// d = 3: (k+1) Q_(k+1) = (2k+1) s Q_k - k r Q_(k-1); d = 2: Q_(k+1) = 2 s Q_k - r Q_(k-1).
#[inline(always)]
pub fn zonal(d: usize, l: usize, s: f64, r: f64) -> f64 {
    match l {
        0 => 1.0,
        1 => s,
        _ => {
            let (mut qm, mut q) = (1.0, s);
            for k in 1..l {
                let qn = if d == 3 {
                    let kf = k as f64;
                    ((2.0 * kf + 1.0) * s * q - kf * r * qm) / (kf + 1.0)
                } else {
                    2.0 * s * q - r * qm
                };
                qm = q;
                q = qn;
            }
            q
        }
    }
}

/// Drift matrix D^(l)_(nn') = int psi_n'l (c . grad phi_nl) dc, in closed form.
///
/// With x = c^2, c . grad (c^l p_n(x)) Y = c^l (l p_n + 2 x p_n') Y and, for the orthonormal
/// Laguerre polynomials, x p_n'(x) = n p_n(x) + sqrt(n (n + a)) p_(n-1)(x) (a = l + d/2 - 1), so
/// D is lower bidiagonal: D_nn = 2n + l, D_(n,n-1) = 2 sqrt(n (n + a)). Dimensionless and
/// independent of the basis scale theta.
pub fn drift_matrix(d: usize, l: usize, n: usize) -> Result<Mat<f64>> {
    check_dim(d)?;
    let a = laguerre_exponent(d, l);
    Ok(Mat::from_fn(n, n, |i, j| {
        if i == j {
            (2 * i + l) as f64
        } else if j + 1 == i {
            let nf = i as f64;
            2.0 * (nf * (nf + a)).sqrt()
        } else {
            0.0
        }
    }))
}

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

    /// The recurrence as data: p_0 and, for k = 1..N-1, (2k - 1 + a, b_(k-1), 1/b_k) so that
    /// p_k = ((x - s_k) p_(k-1) - b_(k-1) p_(k-2)) / b_k (for engines that run many recurrences
    /// side by side).
    pub fn steps(&self) -> (f64, Vec<[f64; 3]>) {
        let (t, n) = (&self.t, self.n);
        let steps = (1..n)
            .map(|k| [2.0 * (k - 1) as f64 + self.a + 1.0, t[k], t[n + k]])
            .collect();
        (t[0], steps)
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
