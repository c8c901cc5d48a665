//! Reference (homogeneous cooling) state chi(c) = M(c) [1 + sum_k a_k S_k(c^2)] (physics.md section 2).
//!
//! `S_k = L_k^{(d/2-1)}` are the standard Sonine (generalized Laguerre) polynomials, M the
//! Maxwellian pi^{-d/2} exp(-c^2). The first-Sonine state of the seed uses a2 from (2.6) and
//! zeta0 from (2.7).

use crate::error::{check_alpha, check_dim, Result};

/// First-Sonine kurtosis coefficient a2(alpha), seed eq. (2.6). Dimensionless.
pub fn a2_first_sonine(d: usize, alpha: f64) -> Result<f64> {
    let d = check_dim(d)? as f64;
    let a = check_alpha(alpha)?;
    Ok(16.0 * (1.0 - a) * (1.0 - 2.0 * a * a)
        / (9.0 + 24.0 * d + (8.0 * d - 41.0) * a + 30.0 * a * a - 30.0 * a * a * a))
}

/// Dimensionless cooling rate zeta0 = zeta_H l / v0 of the seed, eq. (2.7), for a given a2
/// (the linearised form, exactly as printed).
pub fn zeta0_linear(d: usize, alpha: f64, a2: f64) -> Result<f64> {
    let di = check_dim(d)?;
    let a = check_alpha(alpha)?;
    let df = di as f64;
    let g = libm::tgamma(df / 2.0);
    Ok(
        std::f64::consts::SQRT_2 * std::f64::consts::PI.powf((df - 1.0) / 2.0) * (1.0 - a * a)
            / (g * df)
            * (1.0 + 3.0 * a2 / 16.0),
    )
}

/// zeta0 of the first-Sonine state: (2.7) with a2 from (2.6).
pub fn zeta0_first_sonine(d: usize, alpha: f64) -> Result<f64> {
    zeta0_linear(d, alpha, a2_first_sonine(d, alpha)?)
}

/// Values S_k(x) = L_k^{(d/2-1)}(x), k < out.len(), of the standard Sonine polynomials (seed (2.5)
/// for k = 2), by the three-term recurrence (k+1) L_(k+1) = (2k+1+a-x) L_k - (k+a) L_(k-1).
#[inline]
pub fn sonine_values(d: usize, x: f64, out: &mut [f64]) {
    let a = d as f64 / 2.0 - 1.0;
    let n = out.len();
    if n == 0 {
        return;
    }
    out[0] = 1.0;
    if n == 1 {
        return;
    }
    out[1] = 1.0 + a - x;
    for k in 1..n - 1 {
        let kf = k as f64;
        out[k + 1] = ((2.0 * kf + 1.0 + a - x) * out[k] - (kf + a) * out[k - 1]) / (kf + 1.0);
    }
}

/// Which reference state a calculation linearises around.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum ReferenceKind {
    /// The seed's first-Sonine chi: a2 from (2.6), zeta0 from (2.7) as printed.
    FirstSonine,
    /// Self-consistent Galerkin HCS with the given number of Sonine terms K.
    SelfConsistent { terms: usize },
    /// User-supplied coefficients and cooling rate.
    Custom,
}

/// A reference state chi = M (1 + sum_(k=2..K) a_k S_k) with its own cooling rate zeta0
/// (physics.md section 2). Normalisation int chi = 1 and int c^2 chi = d/2 hold by construction
/// (S_k with k >= 2 is orthogonal to 1 and c^2 under M).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReferenceState {
    /// Dimension d.
    pub d: usize,
    /// Coefficient of restitution alpha.
    pub alpha: f64,
    /// Sonine coefficients a_2, a_3, ..., a_K (index 0 holds a_2).
    pub a: Vec<f64>,
    /// Dimensionless cooling rate zeta0 = zeta_H l / v0 used in the drift term.
    pub zeta0: f64,
    /// How the state was obtained.
    pub kind: ReferenceKind,
}

impl ReferenceState {
    /// The seed's reference state (2.4)-(2.7): chihat = 1 + a2 S2, zeta0 from (2.7) exactly.
    pub fn first_sonine(d: usize, alpha: f64) -> Result<Self> {
        let a2 = a2_first_sonine(d, alpha)?;
        Ok(Self {
            d,
            alpha,
            a: vec![a2],
            zeta0: zeta0_linear(d, alpha, a2)?,
            kind: ReferenceKind::FirstSonine,
        })
    }

    /// A state from given coefficients a_2..a_K and cooling rate.
    pub fn custom(d: usize, alpha: f64, a: Vec<f64>, zeta0: f64) -> Result<Self> {
        check_dim(d)?;
        check_alpha(alpha)?;
        if a.iter().any(|x| !x.is_finite()) || !zeta0.is_finite() {
            return Err(crate::SonineError::InvalidParameter(
                "reference-state coefficients must be finite".into(),
            ));
        }
        Ok(Self {
            d,
            alpha,
            a,
            zeta0,
            kind: ReferenceKind::Custom,
        })
    }

    /// Highest Sonine index K present (0 for a Maxwellian, 2 for first Sonine).
    pub fn max_index(&self) -> usize {
        if self.a.is_empty() {
            0
        } else {
            self.a.len() + 1
        }
    }

    /// (k, a_k) pairs of chihat = sum_k a_k S_k, starting with (0, 1).
    pub fn components(&self) -> Vec<(usize, f64)> {
        let mut v = vec![(0, 1.0)];
        v.extend(self.a.iter().enumerate().map(|(i, &x)| (i + 2, x)));
        v
    }

    /// chihat(c) = chi(c)/M(c) at speed c.
    pub fn chihat(&self, c: f64) -> f64 {
        let k = self.max_index() + 1;
        let mut s = vec![0.0; k.max(1)];
        sonine_values(self.d, c * c, &mut s);
        1.0 + self
            .a
            .iter()
            .enumerate()
            .map(|(i, x)| x * s[i + 2])
            .sum::<f64>()
    }
}

/// Self-consistent HCS reference state with K Sonine terms (issue 4; not yet available).
pub fn self_consistent_reference(
    d: usize,
    alpha: f64,
    k: usize,
    theta: f64,
) -> Result<ReferenceState> {
    let _ = (d, alpha, k, theta);
    Err(crate::SonineError::InvalidParameter(
        "the hcs:K reference is not implemented yet".into(),
    ))
}
