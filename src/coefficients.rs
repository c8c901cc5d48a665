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
use crate::model::{check_alpha, check_dim};
use crate::report::reference::{Chosen, ReferenceChoice};
use crate::transport::Quantity;
use crate::uncertainty::Uncertainty;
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

/// A coefficient with, for the full operator, its uncertainty by parts and the label of its study
/// (the value and parts of [`crate::report::Reported`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoefficientValue {
    /// The value.
    pub value: f64,
    /// The total bar ([`Uncertainty::total`]; None for a closed form, which has no bar).
    pub error: Option<f64>,
    /// The bar's parts (full operator only).
    pub uncertainty: Option<Uncertainty>,
    /// Label of the study (full operator only).
    pub status: Option<Status>,
}

impl CoefficientValue {
    fn closed_form(value: f64) -> Self {
        Self {
            value,
            error: None,
            uncertainty: None,
            status: None,
        }
    }
}

/// kappa*, mu* and zeta0 at one (d, alpha, reference).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coefficients {
    /// Where kappa* and mu* come from.
    pub source: CoefficientSource,
    /// The reference state used (zeta0 and, for the full operator, the linearisation).
    pub reference: String,
    /// How the reference was chosen.
    pub reference_choice: Chosen,
    /// kappa*.
    pub kappa_star: CoefficientValue,
    /// mu*.
    pub mu_star: CoefficientValue,
    /// zeta0 of the reference state.
    pub zeta0: f64,
}

/// The transport report's row at (d, alpha) for `quantities` around the reference of `choice`
/// ([`crate::report::transport_report`] with the default study and an in-memory cache): every
/// coefficient with its total bar, its parts, verdict and reason. For consumers that need more
/// than kappa*, mu* or want "no value" as a status rather than an error (the simulations'
/// comparisons).
///
/// Errors: invalid d, alpha or reference; assembly errors.
pub fn full_operator_row(
    d: usize,
    alpha: f64,
    choice: &ReferenceChoice,
    quantities: crate::transport::Quantities,
) -> Result<crate::report::TransportRow> {
    use crate::report::{transport_report, Cache, TransportRequest};
    let mut req = TransportRequest::new(d, vec![alpha]);
    req.quantities = quantities;
    req.reference = *choice;
    req.cache = Cache::Memory;
    let mut rep = transport_report(&req, &|| {})?;
    Ok(rep.rows.remove(0))
}

/// The full-operator kappa* and mu* at (d, alpha) around the reference of `choice`, each with the
/// total bar of the transport report ([`crate::report::transport_report`]: truncation, reference
/// and rounding parts; the default study, l = 1 block only). The one place that asks the
/// transport layer for certified values; profile and dsmc both take them from here.
///
/// Errors: [`SonineError::NoCertifiedValue`] when the study gives no value; invalid references;
/// assembly errors.
pub fn full_operator(
    d: usize,
    alpha: f64,
    choice: &ReferenceChoice,
) -> Result<(CoefficientValue, CoefficientValue, Chosen)> {
    let row = full_operator_row(
        d,
        alpha,
        choice,
        crate::transport::Quantities {
            kappa: true,
            mu: true,
            eta: false,
        },
    )?;
    let get = |q: Quantity| -> Result<CoefficientValue> {
        let c = row
            .coefficient(q)
            .ok_or_else(|| SonineError::NoCertifiedValue(format!("no verdict for {}", q.name())))?;
        match (c.value, c.error) {
            (Some(value), Some(error)) => Ok(CoefficientValue {
                value,
                error: Some(error),
                uncertainty: c.uncertainty.clone(),
                status: Some(c.status),
            }),
            _ => Err(SonineError::NoCertifiedValue(format!(
                "full-operator {}* at d = {d}, alpha = {alpha}: {} ({})",
                q.name(),
                c.status,
                c.reason
            ))),
        }
    };
    Ok((
        get(Quantity::Kappa)?,
        get(Quantity::Mu)?,
        row.reference_choice,
    ))
}

/// kappa*, mu* from `source` and zeta0 from the reference of `choice` at (d, alpha).
///
/// Errors: invalid d or alpha; [`SonineError::NoCertifiedValue`] for a full-operator value
/// without certification; invalid references.
pub fn coefficients(
    d: usize,
    alpha: f64,
    source: CoefficientSource,
    choice: ReferenceChoice,
) -> Result<Coefficients> {
    check_dim(d)?;
    check_alpha(alpha)?;
    let closed = |k: f64, m: f64| {
        (
            CoefficientValue::closed_form(k),
            CoefficientValue::closed_form(m),
        )
    };
    let (kappa_star, mu_star, chosen) = match source {
        CoefficientSource::Full => full_operator(d, alpha, &choice)?,
        _ => {
            let chosen = crate::report::reference::choose(&choice, d, alpha)?;
            let (k, m) = match source {
                CoefficientSource::FirstSonine => {
                    let r = crate::references::first_sonine(d, alpha)?;
                    closed(r.kappa_star, r.mu_star)
                }
                CoefficientSource::ModifiedSonine => {
                    let r = crate::references::modified_sonine(d, alpha)?;
                    closed(r.kappa_star, r.mu_star)
                }
                CoefficientSource::SingleEigenvalue => {
                    let r = crate::references::single_eigenvalue(d, alpha)?;
                    closed(r.kappa_star, r.mu_star)
                }
                _ => {
                    let r = crate::references::mean_free_path(d, alpha)?;
                    closed(r.kappa_star, r.mu_star)
                }
            };
            (k, m, chosen)
        }
    };
    Ok(Coefficients {
        source,
        reference: chosen.spec.to_string(),
        zeta0: chosen.state.zeta0,
        reference_choice: chosen,
        kappa_star,
        mu_star,
    })
}
