//! Summary quantities of a profile and their error bars propagated from the coefficients'
//! error bars by re-solving ([`propagate`]).
//!
//! err(Q) = |Q(kappa* + e_k) - Q(kappa* - e_k)|/2 + |Q(mu* + e_m) - Q(mu* - e_m)|/2, the two
//! shifts one at a time, added linearly because the error bars of a convergence study are
//! bounds, not independent standard deviations. When one side of a shift cannot be solved the
//! contribution is the one-sided |Q(shifted) - Q(central)| (equal to first order) and the
//! failure is recorded in [`ErrorBars::flags`]; a quantity with no contribution from a shift has
//! no error bar (None), also flagged.

use serde::Serialize;

use super::shooting::solve;
use super::{Boundary, Parameters};

/// Summary quantities of a profile (Option: absent minimum or maximum).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// q~ at the lowest point.
    pub q_bottom: f64,
    /// Height of the temperature minimum.
    pub z_min: Option<f64>,
    /// T~ at the minimum.
    pub temperature_min: Option<f64>,
    /// q~ at the minimum (= mu* sqrt(T~_m)).
    pub q_at_z_min: Option<f64>,
    /// Height of the density maximum (None when the density is largest at the lowest point).
    pub z_density_max: Option<f64>,
    /// Largest density (at the maximum, or at the lowest point).
    pub density_max: Option<f64>,
    /// s = mu*/(kappa* - mu*).
    pub asymptotic_slope: Option<f64>,
    /// kappa*/mu*.
    pub density_exponent: Option<f64>,
}

impl Summary {
    fn fields(&self) -> [Option<f64>; 8] {
        [
            Some(self.q_bottom),
            self.z_min,
            self.temperature_min,
            self.q_at_z_min,
            self.z_density_max,
            self.density_max,
            self.asymptotic_slope,
            self.density_exponent,
        ]
    }
}

/// Names of the [`Summary`] quantities, in the order of `Summary::fields`.
const NAMES: [&str; 8] = [
    "q_bottom",
    "z_min",
    "temperature_min",
    "q_at_z_min",
    "z_density_max",
    "density_max",
    "asymptotic_slope",
    "density_exponent",
];

/// A failure of the error propagation: a re-solve that failed, or a quantity a re-solve did not
/// give.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PropagationFlag {
    /// The coefficient shifted ("kappa*" or "mu*"; "none" for the central solve).
    pub coefficient: &'static str,
    /// The signed shift of that coefficient.
    pub shift: f64,
    /// What failed: "failed: " and the solver's error, or which quantity the solve did not give.
    pub reason: String,
}

impl std::fmt::Display for PropagationFlag {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.shift == 0.0 {
            return write!(f, "error propagation, central solve: {}", self.reason);
        }
        write!(
            f,
            "error propagation, solve at {} {:+.2e}: {}",
            self.coefficient, self.shift, self.reason
        )
    }
}

/// Error bars of the [`Summary`] quantities (None: no error bar, the quantity is absent, or the
/// propagation failed for it, see `flags`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorBars {
    /// Of q~ at the lowest point.
    pub q_bottom: Option<f64>,
    /// Of the height of the temperature minimum.
    pub z_min: Option<f64>,
    /// Of T~ at the minimum.
    pub temperature_min: Option<f64>,
    /// Of q~ at the minimum.
    pub q_at_z_min: Option<f64>,
    /// Of the height of the density maximum.
    pub z_density_max: Option<f64>,
    /// Of the largest density.
    pub density_max: Option<f64>,
    /// Of s = mu*/(kappa* - mu*).
    pub asymptotic_slope: Option<f64>,
    /// Of kappa*/mu*.
    pub density_exponent: Option<f64>,
    /// What failed in the propagation (empty when every re-solve gave every quantity).
    pub flags: Vec<PropagationFlag>,
}

impl ErrorBars {
    fn from_fields(f: [Option<f64>; 8], flags: Vec<PropagationFlag>) -> Self {
        Self {
            q_bottom: f[0],
            z_min: f[1],
            temperature_min: f[2],
            q_at_z_min: f[3],
            z_density_max: f[4],
            density_max: f[5],
            asymptotic_slope: f[6],
            density_exponent: f[7],
            flags,
        }
    }
}

/// Error bars of the summary quantities from re-solving at kappa* +- err and mu* +- err (one
/// at a time; module documentation): err(Q) = |Q(kappa*+e) - Q(kappa*-e)|/2 +
/// |Q(mu*+e) - Q(mu*-e)|/2. A side that cannot be solved is replaced by the central solution
/// (one-sided difference) and flagged; a quantity without a contribution from a shift gets no
/// error bar and is flagged. All None without error bars.
pub fn propagate(
    parameters: &Parameters,
    boundary: &Boundary,
    kappa_err: Option<f64>,
    mu_err: Option<f64>,
) -> ErrorBars {
    let mut flags = Vec::new();
    if kappa_err.is_none() && mu_err.is_none() {
        return ErrorBars::default();
    }
    let summary_at = |coefficient: &'static str, shift: f64, flags: &mut Vec<PropagationFlag>| {
        let p = Parameters {
            kappa_star: parameters.kappa_star + if coefficient == "kappa*" { shift } else { 0.0 },
            mu_star: parameters.mu_star + if coefficient == "mu*" { shift } else { 0.0 },
            ..*parameters
        };
        match solve(&p, boundary, None) {
            Ok(s) => Some(s.summary().fields()),
            Err(e) => {
                flags.push(PropagationFlag {
                    coefficient,
                    shift,
                    reason: format!("failed: {e}"),
                });
                None
            }
        }
    };
    let Some(central) = summary_at("none", 0.0, &mut flags) else {
        return ErrorBars::from_fields([None; 8], flags);
    };
    let mut acc: [Option<f64>; 8] = central.map(|c| c.map(|_| 0.0));
    for (coefficient, err) in [("kappa*", kappa_err), ("mu*", mu_err)] {
        let Some(e) = err.filter(|&e| e != 0.0) else {
            continue;
        };
        let plus = summary_at(coefficient, e, &mut flags);
        let minus = summary_at(coefficient, -e, &mut flags);
        for i in 0..8 {
            let Some(c) = central[i] else {
                continue; // absent at the central coefficients: no error bar to give
            };
            let side = |f: &Option<[Option<f64>; 8]>, shift: f64, flags: &mut Vec<_>| {
                let x = f.as_ref()?;
                if x[i].is_none() {
                    flags.push(PropagationFlag {
                        coefficient,
                        shift,
                        reason: format!("no {} (its error bar is one-sided or none)", NAMES[i]),
                    });
                }
                x[i]
            };
            let contribution = match (side(&plus, e, &mut flags), side(&minus, -e, &mut flags)) {
                (Some(a), Some(b)) => Some(0.5 * (a - b).abs()),
                (Some(x), None) | (None, Some(x)) => Some((x - c).abs()),
                (None, None) => None,
            };
            acc[i] = acc[i].zip(contribution).map(|(s, d)| s + d);
        }
    }
    ErrorBars::from_fields(acc, flags)
}
