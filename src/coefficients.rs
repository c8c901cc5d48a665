//! Transport coefficients with one home: kappa*, mu* (and zeta0) for a (d, alpha, reference)
//! from the full operator, certified by the deterministic study of [`crate::convergence::auto`]
//! (value, error bar and verdict), or from one of the closed forms of [`crate::references`].
//!
//! This module is the transport layer's face to the applications: [`crate::profile`] (the
//! Navier-Stokes profile of the vibrated gas) and [`crate::dsmc`] (the comparison values of the
//! simulations) both take their coefficients from here, so neither depends on the other.
//! Units: kappa* = kappa/kappa0, mu* = n mu/(T kappa0) (docs/theory.md, section 6) and the
//! dimensionless cooling rate zeta0 of the seed's (2.7).

use crate::error::{Result, SonineError};
use crate::estimate::Estimate;
use crate::model::reference::{ReferenceSpec, ReferenceState};
use crate::model::{check_alpha, check_dim};
use crate::verdict::Status;
use serde::Serialize;

/// Source of kappa* and mu*.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CoefficientSource {
    /// Full linearised operator: the value of the convergence study in the basis size, with its
    /// error bar.
    Full,
    /// Standard first Sonine ([`crate::references::first_sonine`]).
    FirstSonine,
    /// Modified first Sonine ([`crate::references::modified_sonine`]).
    ModifiedSonine,
    /// The seed's single-eigenvalue (4.12)-(4.13) ([`crate::references::single_eigenvalue`]).
    SingleEigenvalue,
    /// Mean-free-path theory (3.24) ([`crate::references::mean_free_path`]).
    MeanFreePath,
}

impl CoefficientSource {
    /// Every source, in a fixed order.
    pub const ALL: [CoefficientSource; 5] = [
        CoefficientSource::Full,
        CoefficientSource::FirstSonine,
        CoefficientSource::ModifiedSonine,
        CoefficientSource::SingleEigenvalue,
        CoefficientSource::MeanFreePath,
    ];

    /// Name used on the command line and in output.
    pub fn name(&self) -> &'static str {
        match self {
            CoefficientSource::Full => "full",
            CoefficientSource::FirstSonine => "first_sonine",
            CoefficientSource::ModifiedSonine => "modified_sonine",
            CoefficientSource::SingleEigenvalue => "single_eigenvalue",
            CoefficientSource::MeanFreePath => "mean_free_path",
        }
    }
}

/// A coefficient with its error bar and, for the full operator, the verdict of its study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoefficientValue {
    /// Value and error bar (no error bar for a closed form).
    #[serde(flatten)]
    pub estimate: Estimate,
    /// Verdict of the convergence study (full operator only).
    pub status: Option<Status>,
}

impl CoefficientValue {
    fn closed_form(value: f64) -> Self {
        Self {
            estimate: Estimate::exact(value),
            status: None,
        }
    }
}

/// kappa*, mu* and zeta0 at one (d, alpha, reference).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coefficients {
    /// Where kappa* and mu* come from.
    pub source: CoefficientSource,
    /// Where zeta0 comes from.
    pub reference: ReferenceSpec,
    /// kappa*.
    pub kappa_star: CoefficientValue,
    /// mu*.
    pub mu_star: CoefficientValue,
    /// zeta0 of the reference state.
    pub zeta0: f64,
}

/// The full-operator kappa* and mu* around `reference` (the convergence study of
/// [`crate::convergence::auto`], l = 1 block only). The one place that asks the transport layer
/// for certified values; profile and dsmc both take them from here.
///
/// Errors: [`SonineError::NoCertifiedValue`] when the study gives no value with an error bar
/// (broken down); assembly errors.
pub fn full_operator(reference: &ReferenceState) -> Result<(CoefficientValue, CoefficientValue)> {
    use crate::convergence::{auto, AutoOptions, Quantity};
    let q = crate::transport::Quantities {
        kappa: true,
        mu: true,
        eta: false,
    };
    let engine = crate::collision::gauss::GaussEngine::default();
    let study = auto(reference, &q, &AutoOptions::default(), &engine)?;
    let get = |which: Quantity| -> Result<CoefficientValue> {
        let v = study.verdict(which).ok_or_else(|| {
            SonineError::NoCertifiedValue(format!("no verdict for {}", which.name()))
        })?;
        match (v.value, v.error) {
            (Some(value), Some(error)) => Ok(CoefficientValue {
                estimate: Estimate::new(value, error),
                status: Some(v.status),
            }),
            _ => Err(SonineError::NoCertifiedValue(format!(
                "full-operator {}* at d = {}, alpha = {}: {} ({})",
                which.name(),
                reference.d,
                reference.alpha,
                v.status,
                v.reason
            ))),
        }
    };
    Ok((get(Quantity::Kappa)?, get(Quantity::Mu)?))
}

/// kappa*, mu* from `source` and zeta0 from `reference` at (d, alpha).
///
/// Errors: invalid d or alpha; [`SonineError::NoCertifiedValue`] for a full-operator value
/// without certification; failures of the HCS solution.
pub fn coefficients(
    d: usize,
    alpha: f64,
    source: CoefficientSource,
    reference: ReferenceSpec,
) -> Result<Coefficients> {
    check_dim(d)?;
    check_alpha(alpha)?;
    let state = crate::hcs::reference_state(&reference, d, alpha)?;
    let (kappa_star, mu_star) = match source {
        CoefficientSource::Full => full_operator(&state)?,
        CoefficientSource::FirstSonine => {
            let r = crate::references::first_sonine(d, alpha)?;
            (
                CoefficientValue::closed_form(r.kappa_star),
                CoefficientValue::closed_form(r.mu_star),
            )
        }
        CoefficientSource::ModifiedSonine => {
            let r = crate::references::modified_sonine(d, alpha)?;
            (
                CoefficientValue::closed_form(r.kappa_star),
                CoefficientValue::closed_form(r.mu_star),
            )
        }
        CoefficientSource::SingleEigenvalue => {
            let r = crate::references::single_eigenvalue(d, alpha)?;
            (
                CoefficientValue::closed_form(r.kappa_star),
                CoefficientValue::closed_form(r.mu_star),
            )
        }
        CoefficientSource::MeanFreePath => {
            let r = crate::references::mean_free_path(d, alpha)?;
            (
                CoefficientValue::closed_form(r.kappa_star),
                CoefficientValue::closed_form(r.mu_star),
            )
        }
    };
    Ok(Coefficients {
        source,
        reference,
        kappa_star,
        mu_star,
        zeta0: state.zeta0,
    })
}
