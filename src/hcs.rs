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
    Ok(std::f64::consts::SQRT_2 * std::f64::consts::PI.powf((df - 1.0) / 2.0) * (1.0 - a * a)
        / (g * df)
        * (1.0 + 3.0 * a2 / 16.0))
}

/// zeta0 of the first-Sonine state: (2.7) with a2 from (2.6).
pub fn zeta0_first_sonine(d: usize, alpha: f64) -> Result<f64> {
    zeta0_linear(d, alpha, a2_first_sonine(d, alpha)?)
}
