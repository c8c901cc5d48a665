//! Reference (homogeneous cooling) state chi(c) = M(c) [1 + sum_k a_k S_k(c^2)] (docs/theory.md, section 2).
//!
//! `S_k = L_k^{(d/2-1)}` are the standard Sonine (generalized Laguerre) polynomials, M the
//! Maxwellian pi^{-d/2} exp(-c^2). The first-Sonine state of the seed uses a2 from (2.6) and
//! zeta0 from (2.7).

use super::{check_alpha, check_dim};
use crate::error::{Result, SonineError};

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
    /// Self-consistent Galerkin HCS with K Sonine terms.
    SelfConsistent {
        /// Number of Sonine terms K (a_2..a_K).
        terms: usize,
    },
    /// User-supplied coefficients and cooling rate.
    Custom,
    /// The exact Sonine coefficients a_2..a_K and cooling rate of the radial cooling state
    /// (`crate::hcs_radial`), truncated at K.
    Radial {
        /// Number of Sonine terms K (a_2..a_K).
        terms: usize,
    },
}

/// A reference state (docs/theory.md, section 2)
///
///   chi(c) = theta^(-d/2) M(c/sqrt(theta)) [1 + a_1 S_1(c^2/theta) + sum_(k=2..K) a_k S_k(c^2/theta)],
///
/// with its own cooling rate zeta0. int chi = 1 holds by construction, and int c^2 chi = d/2 fixes
/// a_1 = 1 - 1/theta (zero for theta = 1, the usual chi = M chihat).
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
    /// Scale theta of the expansion (1 = Maxwellian weight).
    pub theta: f64,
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
            theta: 1.0,
            kind: ReferenceKind::FirstSonine,
        })
    }

    /// A state from given coefficients a_2..a_K and cooling rate (theta = 1).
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
            theta: 1.0,
            kind: ReferenceKind::Custom,
        })
    }

    /// Highest Sonine index K present (0 for a Maxwellian, 2 for first Sonine).
    pub fn max_index(&self) -> usize {
        if self.a.is_empty() {
            usize::from(self.theta != 1.0)
        } else {
            self.a.len() + 1
        }
    }

    /// a_1 = 1 - 1/theta (temperature normalisation).
    pub fn a1(&self) -> f64 {
        1.0 - 1.0 / self.theta
    }

    /// (k, a_k) pairs of the expansion, starting with (0, 1); includes (1, a_1) when theta != 1.
    pub fn components(&self) -> Vec<(usize, f64)> {
        let mut v = vec![(0, 1.0)];
        if self.theta != 1.0 {
            v.push((1, self.a1()));
        }
        v.extend(self.a.iter().enumerate().map(|(i, &x)| (i + 2, x)));
        v
    }

    /// chi(c) / M(c) at speed c.
    pub fn chihat(&self, c: f64) -> f64 {
        let df = self.d as f64;
        let x = c * c / self.theta;
        let mut s = vec![0.0; self.max_index() + 1];
        sonine_values(self.d, x, &mut s);
        let sum: f64 = self.components().iter().map(|&(k, a)| a * s[k]).sum();
        self.theta.powf(-df / 2.0) * (c * c - x).exp() * sum
    }
}

/// Sonine-to-basis factor: M S_k = sigma_k psi_k (l = 0 trial functions of `basis`),
/// sigma_k = (-1)^k sqrt(Gamma(k+a+1) / (k! Gamma(a+1))), a = d/2 - 1.
pub fn sonine_to_basis(d: usize, k: usize) -> f64 {
    let a = d as f64 / 2.0 - 1.0;
    let kf = k as f64;
    let s =
        (0.5 * (libm::lgamma(kf + a + 1.0) - libm::lgamma(kf + 1.0) - libm::lgamma(a + 1.0))).exp();
    if k.is_multiple_of(2) {
        s
    } else {
        -s
    }
}

/// Values S_k(x) and derivatives S_k'(x), k < vals.len(), by differentiating the recurrence.
pub fn sonine_values_and_derivatives(d: usize, x: f64, vals: &mut [f64], ders: &mut [f64]) {
    let a = d as f64 / 2.0 - 1.0;
    let n = vals.len();
    if n == 0 {
        return;
    }
    vals[0] = 1.0;
    ders[0] = 0.0;
    if n == 1 {
        return;
    }
    vals[1] = 1.0 + a - x;
    ders[1] = -1.0;
    for k in 1..n - 1 {
        let kf = k as f64;
        let c = 2.0 * kf + 1.0 + a - x;
        vals[k + 1] = (c * vals[k] - (kf + a) * vals[k - 1]) / (kf + 1.0);
        ders[k + 1] = (c * ders[k] - vals[k] - (kf + a) * ders[k - 1]) / (kf + 1.0);
    }
}

impl ReferenceState {
    /// (chi(c), c chi'(c)) at speed c (docs/theory.md section 2; chi normalised to int chi = 1).
    pub fn chi_and_radial_derivative(&self, c: f64) -> (f64, f64) {
        let (a, b) = self.chi_and_radial_derivative_unweighted(c);
        let e = (-c * c / self.theta).exp();
        (a * e, b * e)
    }

    /// (chi(c), c chi'(c)) divided by the Gaussian e^(-c^2/theta) of the expansion (polynomials in
    /// c^2; used with Gauss rules that carry the Gaussian in their weight).
    pub fn chi_and_radial_derivative_unweighted(&self, c: f64) -> (f64, f64) {
        let df = self.d as f64;
        let th = self.theta;
        let x = c * c / th;
        let k = self.max_index() + 1;
        let (mut s, mut ds) = (vec![0.0; k], vec![0.0; k]);
        sonine_values_and_derivatives(self.d, x, &mut s, &mut ds);
        let (mut sum, mut dsum) = (0.0, 0.0);
        for (kk, a) in self.components() {
            sum += a * s[kk];
            dsum += a * ds[kk];
        }
        let g = th.powf(-df / 2.0) * std::f64::consts::PI.powf(-df / 2.0);
        // c d/dc [e^(-x) S(x)] = 2x e^(-x) (S'(x) - S(x))
        (g * sum, g * 2.0 * x * (dsum - sum))
    }
}

/// Largest number of measured Sonine coefficients a_2, a_3, ... of a `moments:` reference.
pub const MAX_MOMENTS: usize = 6;

/// Largest K of a `radial:K` reference (a_2..a_K of the radial cooling state): the largest Sonine
/// index of chi the collision engines take (`collision::MAX_CHI_INDEX`, equal by a test).
pub const MAX_RADIAL_TERMS: usize = 16;

/// Whether chihat(x) = 1 + sum_(k >= 2) a_k S_k(x) (`a[0]` = a_2) is positive for every x = c^2 >= 0
/// (dimension d), so that chi = M chihat is a distribution: the leading coefficient
/// (-1)^K a_K / K! of the highest non-zero a_K must be positive (chihat -> +inf), and chihat is
/// sampled at x = 0, on [0, 100] in steps of 0.01 and at 4000 log-spaced points up to 1e8 (the
/// polynomial has degree <= K <= 7; a root pair between two samples would need two roots closer
/// than the grid spacing).
pub fn chihat_is_positive(d: usize, a: &[f64]) -> bool {
    let Some(k) = a.iter().rposition(|&x| x != 0.0) else {
        return true;
    };
    let kk = k + 2;
    if (if kk % 2 == 0 { a[k] } else { -a[k] }) <= 0.0 {
        return false;
    }
    let mut s = vec![0.0; kk + 1];
    let mut at = |x: f64| {
        sonine_values(d, x, &mut s);
        1.0 + a.iter().zip(&s[2..]).map(|(ak, sk)| ak * sk).sum::<f64>()
    };
    let lin = (0..=10_000).map(|i| i as f64 * 0.01);
    let log = (0..4000).map(|i| 100.0 * 10f64.powf(6.0 * i as f64 / 3999.0));
    lin.chain(log).all(|x| at(x) > 0.0)
}

/// Which reference state chi to linearise around: the seed's first-Sonine chi, the
/// self-consistent homogeneous cooling state with K Sonine terms, or a state built from measured
/// Sonine coefficients (for example a DSMC's a_2, a_3). Written `sonine1`, `hcs:K` or
/// `moments:a2,a3,...`.
/// This is the specification only; `crate::hcs::reference_state` turns it into the state (the
/// HCS needs the collision engines, which stand on this layer).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceSpec {
    /// chi = M (1 + a2 S_2) with the seed's first-Sonine a2 (2.6).
    FirstSonine,
    /// The self-consistent HCS with Sonine coefficients a_2..a_K (scale theta = 1).
    Hcs {
        /// Number of Sonine terms K.
        terms: usize,
    },
    /// chi = M (1 + sum_(k<=K) a_k S_k) with the exact Sonine coefficients a_2..a_K of the radial
    /// cooling state (`crate::hcs_radial`, no Sonine truncation in the state itself) and its
    /// exact zeta0. The truncated series need not be positive: the Galerkin blocks see chi only
    /// through its moments, which are exact up to order K, so positivity is not checked.
    Radial {
        /// Number of Sonine terms K (2..=[`MAX_RADIAL_TERMS`]).
        terms: usize,
    },
    /// chi = M (1 + sum_k a_k S_k) with given (measured) a_2, ..., a_(len+1); its cooling rate
    /// zeta0 = -(2/d) int c^2 J[chi, chi] is computed exactly for that chi (`hcs::reference_state`).
    Moments {
        /// a_2, a_3, ... in the first `len` entries (the rest zero).
        a: [f64; MAX_MOMENTS],
        /// Number of coefficients given (1..=[`MAX_MOMENTS`]).
        len: usize,
    },
}

impl ReferenceSpec {
    /// Validate the specification for dimension d before any assembly: a `moments:` reference
    /// needs finite coefficients and a positive distribution ([`chihat_is_positive`]).
    pub fn validate(&self, d: usize) -> Result<()> {
        check_dim(d)?;
        if let ReferenceSpec::Radial { terms } = self {
            if !(2..=MAX_RADIAL_TERMS).contains(terms) {
                return Err(SonineError::InvalidParameter(format!(
                    "reference `{self}`: K must be in 2..={MAX_RADIAL_TERMS}"
                )));
            }
        }
        if let ReferenceSpec::Moments { a, len } = self {
            let a = &a[..*len];
            if a.iter().any(|x| !x.is_finite()) {
                return Err(SonineError::InvalidParameter(format!(
                    "reference `{self}`: the Sonine coefficients must be finite"
                )));
            }
            if !chihat_is_positive(d, a) {
                return Err(SonineError::InvalidParameter(format!(
                    "reference `{self}`: chi = M (1 + sum a_k S_k) is negative somewhere at d = {d}, not a distribution"
                )));
            }
        }
        Ok(())
    }
}

impl std::fmt::Display for ReferenceSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReferenceSpec::FirstSonine => f.write_str("sonine1"),
            ReferenceSpec::Hcs { terms } => write!(f, "hcs:{terms}"),
            ReferenceSpec::Radial { terms } => write!(f, "radial:{terms}"),
            ReferenceSpec::Moments { a, len } => {
                let v: Vec<String> = a[..*len].iter().map(|x| x.to_string()).collect();
                write!(f, "moments:{}", v.join(","))
            }
        }
    }
}

impl std::str::FromStr for ReferenceSpec {
    type Err = SonineError;
    fn from_str(spec: &str) -> Result<Self> {
        let s = spec.trim();
        if s == "sonine1" {
            return Ok(ReferenceSpec::FirstSonine);
        }
        if let Some(k) = s.strip_prefix("hcs:") {
            let terms: usize = k.trim().parse().map_err(|_| {
                SonineError::InvalidParameter(format!("reference `{s}`: K must be an integer"))
            })?;
            return Ok(ReferenceSpec::Hcs { terms });
        }
        if let Some(k) = s.strip_prefix("radial:") {
            let terms: usize = k.trim().parse().map_err(|_| {
                SonineError::InvalidParameter(format!("reference `{s}`: K must be an integer"))
            })?;
            if !(2..=MAX_RADIAL_TERMS).contains(&terms) {
                return Err(SonineError::InvalidParameter(format!(
                    "reference `{s}`: K must be in 2..={MAX_RADIAL_TERMS}"
                )));
            }
            return Ok(ReferenceSpec::Radial { terms });
        }
        if let Some(list) = s.strip_prefix("moments:") {
            let vals: Vec<f64> = list
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| {
                    SonineError::InvalidParameter(format!(
                        "reference `{s}`: moments:a2,a3,... needs numbers"
                    ))
                })?;
            if vals.is_empty() || vals.len() > MAX_MOMENTS {
                return Err(SonineError::InvalidParameter(format!(
                    "reference `{s}`: give 1..={MAX_MOMENTS} Sonine coefficients a2,a3,..."
                )));
            }
            if vals.iter().any(|x| !x.is_finite()) {
                return Err(SonineError::InvalidParameter(format!(
                    "reference `{s}`: the Sonine coefficients must be finite"
                )));
            }
            let mut a = [0.0; MAX_MOMENTS];
            a[..vals.len()].copy_from_slice(&vals);
            return Ok(ReferenceSpec::Moments { a, len: vals.len() });
        }
        Err(SonineError::InvalidParameter(format!(
            "unknown reference `{s}` (use sonine1, hcs:K, radial:K or moments:a2,a3,...)"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `moments:` parses, prints back, and is validated before any assembly: non-finite entries
    /// and a chi that is negative somewhere are refused. Exact facts used: S_2(x) at d = 3 is
    /// x^2/2 - 5x/2 + 15/8 with minimum -5/4 at x = 5/2, so 1 + a2 S_2 > 0 for every x >= 0
    /// exactly when 0 <= a2 < 4/5 (a2 < 0 alone is negative at large c); a highest coefficient
    /// a_3 > 0 sends chihat to -infinity (S_3 has the leading coefficient -1/6).
    #[test]
    fn moments_reference_is_validated() {
        let s: ReferenceSpec = "moments:0.0478,-0.014".parse().unwrap();
        assert_eq!(s.to_string(), "moments:0.0478,-0.014");
        assert!(s.validate(3).is_ok());
        for bad in ["moments:", "moments:x", "moments:nan", "moments:inf,0.1"] {
            assert!(bad.parse::<ReferenceSpec>().is_err(), "{bad}");
        }
        let too_many = format!("moments:{}", ["0.01"; MAX_MOMENTS + 1].join(","));
        assert!(too_many.parse::<ReferenceSpec>().is_err());
        for (a2, ok) in [(0.79, true), (0.81, false), (0.0, true), (-0.01, false)] {
            let s: ReferenceSpec = format!("moments:{a2}").parse().unwrap();
            assert_eq!(s.validate(3).is_ok(), ok, "a2 = {a2}");
        }
        let s: ReferenceSpec = "moments:0.01,0.001".parse().unwrap();
        assert!(s.validate(3).is_err());
        let msg = s.validate(3).unwrap_err().to_string();
        assert!(
            !msg.contains('\n') && msg.contains("not a distribution"),
            "{msg}"
        );
    }
}
