//! The Sonine weight w(c) of the Green-Kubo sources (module docs of [`super`]).

use serde::Serialize;

/// The weight w(c) = -chi_S'(c)/(c chi_S(c)) = 2 - 2 P'(x)/P(x), x = c^2, of
/// chi_S = M P(c^2), P = 1 + a2 S2 + a3 S3 (S_k the Sonine polynomials L_k^(d/2-1)), as
/// polynomial coefficients in x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Weight {
    /// P(x) = `p[0] + p[1] x + p[2] x^2 + p[3] x^3`.
    pub p: [f64; 4],
    /// P'(x) = `q[0] + q[1] x + q[2] x^2`.
    pub q: [f64; 3],
    /// S2(x) coefficients.
    pub s2: [f64; 4],
    /// S3(x) coefficients.
    pub s3: [f64; 4],
}

impl Weight {
    /// The weight of M (1 + a2 S2 + a3 S3) in dimension d.
    pub fn new(d: usize, a2: f64, a3: f64) -> Self {
        let a = d as f64 / 2.0 - 1.0;
        // S2 = x^2/2 - (a+2) x + (a+1)(a+2)/2
        let s2 = [(a + 1.0) * (a + 2.0) / 2.0, -(a + 2.0), 0.5, 0.0];
        // S3 = -x^3/6 + (a+3) x^2/2 - (a+2)(a+3) x/2 + (a+1)(a+2)(a+3)/6
        let s3 = [
            (a + 1.0) * (a + 2.0) * (a + 3.0) / 6.0,
            -(a + 2.0) * (a + 3.0) / 2.0,
            (a + 3.0) / 2.0,
            -1.0 / 6.0,
        ];
        let mut p = [1.0, 0.0, 0.0, 0.0];
        for k in 0..4 {
            p[k] += a2 * s2[k] + a3 * s3[k];
        }
        let q = [p[1], 2.0 * p[2], 3.0 * p[3]];
        Weight { p, q, s2, s3 }
    }

    /// `[w, dw/da2, dw/da3]` at x = c^2: with P = 1 + a2 S2 + a3 S3,
    /// dw/da_k = -2 (S_k' P - P' S_k)/P^2. The derivatives carry the weight from the a2, a3 it
    /// was built with to the run's final a2, a3 (first order; [`super::run`]).
    #[inline(always)]
    pub fn with_derivatives(&self, x: f64) -> [f64; 3] {
        let poly = |c: &[f64; 4]| c[0] + x * (c[1] + x * (c[2] + x * c[3]));
        let dpoly = |c: &[f64; 4]| c[1] + x * (2.0 * c[2] + x * 3.0 * c[3]);
        let ip = 1.0 / self.chihat(x);
        let dpp = (self.q[0] + x * (self.q[1] + x * self.q[2])) * ip;
        [
            2.0 - 2.0 * dpp,
            -2.0 * (dpoly(&self.s2) - dpp * poly(&self.s2)) * ip,
            -2.0 * (dpoly(&self.s3) - dpp * poly(&self.s3)) * ip,
        ]
    }

    /// Whether P(x) > 0 for every x = c^2 >= 0: P(0) > 0, a leading coefficient that keeps P
    /// positive at large x, and P > 0 at the real critical points x >= 0 (roots of P').
    pub fn positive(&self) -> bool {
        let [q0, q1, q2] = self.q;
        let lead_ok = self.p[3] > 0.0
            || (self.p[3] == 0.0 && (self.p[2] > 0.0 || (self.p[2] == 0.0 && self.p[1] >= 0.0)));
        if !(self.chihat(0.0) > 0.0 && lead_ok) {
            return false;
        }
        let roots: Vec<f64> = if q2 != 0.0 {
            let disc = q1 * q1 - 4.0 * q2 * q0;
            if disc < 0.0 {
                vec![]
            } else {
                let r = disc.sqrt();
                vec![(-q1 - r) / (2.0 * q2), (-q1 + r) / (2.0 * q2)]
            }
        } else if q1 != 0.0 {
            vec![-q0 / q1]
        } else {
            vec![]
        };
        roots.iter().all(|&x| x < 0.0 || self.chihat(x) > 0.0)
    }

    /// P(x) = chi_S/M at x = c^2.
    #[inline(always)]
    pub fn chihat(&self, x: f64) -> f64 {
        self.p[0] + x * (self.p[1] + x * (self.p[2] + x * self.p[3]))
    }

    /// w at x = c^2.
    #[inline(always)]
    pub fn at(&self, x: f64) -> f64 {
        let pp = self.q[0] + x * (self.q[1] + x * self.q[2]);
        2.0 - 2.0 * pp / self.chihat(x)
    }
}
