//! The transport report: kappa*, mu*, eta* per alpha with one bar that holds, built by the
//! library (what `sonine transport` prints; the command line and Python only serialise it).
//!
//! For each alpha of a [`TransportRequest`] the report
//!
//! 1. chooses the reference state ([`reference::choose`]: by default the best certified cooling
//!    state) and validates it before any assembly;
//! 2. judges the Galerkin sequences in N (and theta) around it: the deterministic study of
//!    [`crate::convergence::auto_pooled`] (`Basis::Auto`) or the sub-blocks of one basis size
//!    ([`crate::transport::transport`], `Basis::Fixed`), or the batch means of a statistical
//!    engine;
//! 3. measures the reference's part of each coefficient's error at the verdict's (theta, N)
//!    ([`reference::reference_parts`]) and the temperature eigenvalue's distance from -zeta0/2;
//! 4. combines truncation, reference, rounding and statistical parts into the printed bar
//!    ([`crate::uncertainty::Uncertainty::total`]).
//!
//! The route (direct quadrature per alpha, or tables in beta shared across a long sweep and kept
//! in a cache directory) is fixed by the request, not by the cache's state, so the same request
//! gives the same bytes cold or warm.

pub mod reference;

use crate::collision::montecarlo::MonteCarloEngine;
use crate::collision::tabulation::{ComponentPool, TableStore};
use crate::collision::CollisionEngine;
use crate::convergence::{AutoOptions, Study};
use crate::error::{Result, SonineError};
use crate::transport::{Evaluation, Quantities, Quantity, Status, Verdict};
use crate::uncertainty::{Bound, Measured, StdError, Uncertainty};
use crate::verdict::Model;
use reference::{Chosen, ReferenceChoice, ReferencePart, TemperatureCheck, Variant};
use serde::Serialize;
use std::collections::BTreeMap;

/// How the basis is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Basis {
    /// The deterministic convergence study ([`crate::convergence::auto`]).
    Auto(AutoOptions),
    /// One basis size N at scale theta, judged against its sub-blocks.
    Fixed {
        /// Basis size N.
        n: usize,
        /// Basis scale theta.
        theta: f64,
    },
}

/// The collision engine of a request.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineSpec {
    /// Exact tensor Gauss quadrature (the default).
    Gauss,
    /// Monte Carlo batches (fixed N only): `samples` per block over `batches` batches.
    MonteCarlo {
        /// Samples per block over all batches.
        samples: u64,
        /// Independent batches.
        batches: usize,
        /// Seed of batch 0.
        seed: u64,
    },
}

/// Where tables in beta of long sweeps are kept.
#[derive(Clone, Debug, PartialEq)]
pub enum Cache {
    /// In memory only.
    Memory,
    /// On disk under this directory (and in memory).
    Dir(std::path::PathBuf),
}

/// With `Basis::Auto`, sweeps of more alphas than this share tables in beta (the Chebyshev nodes
/// of an N = 16, l = 2 table: below it, assembling each alpha directly is cheaper cold).
pub const TABLE_SWEEP_MIN: usize = 33;

/// The default cache directory of the tables in beta: $SONINE_CACHE_DIR, else
/// $XDG_CACHE_HOME/sonine, else $HOME/.cache/sonine; memory only without any of them.
pub fn default_cache() -> Cache {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(d) = var("SONINE_CACHE_DIR") {
        return Cache::Dir(d.into());
    }
    if let Some(d) = var("XDG_CACHE_HOME") {
        return Cache::Dir(std::path::PathBuf::from(d).join("sonine"));
    }
    var("HOME").map_or(Cache::Memory, |h| {
        Cache::Dir(std::path::PathBuf::from(h).join(".cache").join("sonine"))
    })
}

/// A transport request (a "scene"): what to compute and how.
#[derive(Clone, Debug, PartialEq)]
pub struct TransportRequest {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficients of restitution, in order.
    pub alphas: Vec<f64>,
    /// Basis choice.
    pub basis: Basis,
    /// Quantities to compute.
    pub quantities: Quantities,
    /// Reference state.
    pub reference: ReferenceChoice,
    /// Finite-time Green-Kubo curves on these s (fixed N, exact engine only).
    pub curves: Option<Vec<f64>>,
    /// Measure the reference's part of the error (default true; false leaves it missing).
    pub reference_part: bool,
    /// Where tables of long sweeps are kept.
    pub cache: Cache,
    /// The engine.
    pub engine: EngineSpec,
    /// The collision model (hard spheres by default; the inelastic Maxwell model is an exact
    /// test of the pipeline: docs/theory.md section 13).
    pub kernel: crate::collision::Kernel,
}

impl TransportRequest {
    /// The default request at (d, alphas): the automatic basis, every quantity, the best
    /// reference, its part measured, the default cache, the Gauss engine.
    pub fn new(d: usize, alphas: Vec<f64>) -> Self {
        Self {
            d,
            alphas,
            basis: Basis::Auto(AutoOptions::default()),
            quantities: Quantities::ALL,
            reference: ReferenceChoice::Best,
            curves: None,
            reference_part: true,
            cache: default_cache(),
            engine: EngineSpec::Gauss,
            kernel: crate::collision::Kernel::HardSpheres,
        }
    }

    /// Reject option combinations the routes do not honour (before any assembly).
    pub fn validate(&self) -> Result<()> {
        let bad = |m: &str| Err(SonineError::InvalidParameter(m.into()));
        crate::model::check_dim(self.d)?;
        if self.alphas.is_empty() {
            return bad("no alpha given");
        }
        for &a in &self.alphas {
            crate::model::check_alpha(a)?;
        }
        if self.quantities.is_empty() {
            return bad("no quantity requested");
        }
        if self.kernel == crate::collision::Kernel::Maxwell
            && self.reference != ReferenceChoice::Best
        {
            return bad("--model maxwell linearises around its exact a2 and zeta0 (docs/theory.md section 13): leave --reference at its default");
        }
        match (&self.basis, self.engine) {
            (Basis::Auto(_), EngineSpec::MonteCarlo { .. }) => {
                bad("the automatic basis choice needs an exact engine (Monte Carlo: give a fixed --basis N)")
            }
            (Basis::Auto(_), _) if self.curves.is_some() => bad("--curves needs a fixed --basis N"),
            (Basis::Auto(o), _) if o.first_basis > o.max_basis => {
                Err(SonineError::InvalidParameter(format!(
                    "--auto-first ({}) must not exceed --auto-max ({})",
                    o.first_basis, o.max_basis
                )))
            }
            // the study would clamp a climb basis outside the supported range: refuse it here
            (Basis::Auto(o), _)
                if o
                    .climb_basis
                    .is_some_and(|n| !(2..=crate::model::basis::MAX_BASIS).contains(&n)) =>
            {
                Err(SonineError::InvalidParameter(format!(
                    "--auto-climb-basis must lie in 2..={}, got {}",
                    crate::model::basis::MAX_BASIS,
                    o.climb_basis.unwrap_or(0)
                )))
            }
            (Basis::Fixed { .. }, EngineSpec::MonteCarlo { .. }) if self.curves.is_some() => {
                bad("--curves needs an exact engine (batch estimates give no curves)")
            }
            (Basis::Fixed { n, .. }, _) => crate::transport::check_basis(*n, &self.quantities),
            _ => Ok(()),
        }
    }
}

/// `basis` in JSON: the string "auto" or the number N.
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
#[serde(untagged)]
pub enum BasisOut {
    /// The automatic study.
    Auto(&'static str),
    /// A fixed N.
    Fixed(usize),
}

/// The largest N a study reached at one theta.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct Studied {
    /// Basis scale.
    pub theta: f64,
    /// Largest N studied there.
    pub max_basis: usize,
}

/// One reported coefficient: the value with its total bar and parts, and the truncation
/// verdict's label, reason and provenance.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct Reported {
    /// The quantity.
    pub quantity: Quantity,
    /// The value (None where the verdict withholds it).
    pub value: Option<f64>,
    /// The printed `+-`: the total of `uncertainty` (None without a value).
    pub error: Option<f64>,
    /// The parts by kind.
    pub uncertainty: Option<Uncertainty>,
    /// The label: the truncation verdict's, except that `converged` needs the total relative
    /// bar within [`crate::verdict::CONVERGED_TOL`] (else `asymptotic`).
    pub status: Status,
    /// Why: the verdict's reason, and what the reference part says.
    pub reason: String,
    /// Basis scale of the value.
    pub theta: Option<f64>,
    /// Window of N.
    pub window: Option<[usize; 2]>,
    /// Which estimate carried the verdict.
    pub model: Option<Model>,
    /// First N of a breakdown at the chosen theta.
    pub breakdown_at: Option<usize>,
    /// Raw Galerkin value at the largest N judged.
    pub galerkin: Option<f64>,
}

impl Reported {
    /// The value with its total bar and parts (None without a value).
    pub fn measured(&self) -> Option<Measured> {
        Measured::new(self.value?, self.uncertainty.clone()?)
    }
}

/// One report row (one alpha). `status` is the weakest label among the requested quantities;
/// `reason` joins the reasons of those not `converged`. The flat `*_star`, `*_star_err` fields
/// repeat `coefficients` (value and total bar) for tables and CSV.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct TransportRow {
    /// Dimension.
    pub dim: usize,
    /// alpha.
    pub alpha: f64,
    /// "auto" or N.
    pub basis: BasisOut,
    /// Basis scale; null with the automatic study (each verdict names its theta).
    pub theta: Option<f64>,
    /// The reference used (`hcs:K`, `moments:...`, `sonine1`).
    pub reference: String,
    /// How it was chosen.
    pub reference_choice: Chosen,
    /// a_2 of the reference.
    pub a2: f64,
    /// a_2, a_3, ... of the reference.
    pub a: Vec<f64>,
    /// zeta0 of the reference (units v0/l).
    pub zeta0: f64,
    /// Engine name.
    pub engine: &'static str,
    /// kappa* (value of `coefficients`).
    pub kappa_star: Option<f64>,
    /// mu*.
    pub mu_star: Option<f64>,
    /// eta*.
    pub eta_star: Option<f64>,
    /// kappa*'s total bar.
    pub kappa_star_err: Option<f64>,
    /// mu*'s total bar.
    pub mu_star_err: Option<f64>,
    /// eta*'s total bar.
    pub eta_star_err: Option<f64>,
    /// kappa*'s label.
    pub kappa_status: Option<Status>,
    /// mu*'s label.
    pub mu_status: Option<Status>,
    /// eta*'s label.
    pub eta_status: Option<Status>,
    /// kappa*'s reference part (bound), also in `coefficients`.
    pub kappa_star_ref_err: Option<f64>,
    /// mu*'s reference part.
    pub mu_star_ref_err: Option<f64>,
    /// eta*'s reference part.
    pub eta_star_ref_err: Option<f64>,
    /// The reported coefficients.
    pub coefficients: BTreeMap<Quantity, Reported>,
    /// The reference part of each coefficient, with the variants' values.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_part: Option<BTreeMap<Quantity, ReferencePart>>,
    /// The variant references that could not be built (named, with the error).
    pub reference_failures: Vec<Variant>,
    /// The temperature eigenvalue's distance from -zeta0/2 (exact engines).
    pub temperature_eigenvalue: Option<TemperatureCheck>,
    /// Fixed N: the raw Galerkin value at N of each quantity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub galerkin: Option<BTreeMap<Quantity, Option<f64>>>,
    /// The truncation verdicts (docs/verdicts.md): the study's bars alone.
    pub verdict: BTreeMap<Quantity, Verdict>,
    /// With the inelastic Maxwell model: its exact closed forms (docs/theory.md section 13),
    /// which the spectral values must equal; absent for hard spheres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub maxwell: Option<crate::references::maxwell::MaxwellClosedForms>,
    /// The weakest label.
    pub status: Status,
    /// The reasons of the labels that are not `converged`.
    pub reason: Option<String>,
    /// The scales studied and the largest N at each.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub studied: Option<Vec<Studied>>,
    /// Fixed N: plateau margins at N.
    pub margins: Option<crate::transport::Margins>,
    /// Fixed N: the momentum eigenvalue.
    pub momentum_eigenvalue: Option<[f64; 2]>,
    /// The closed forms at (d, alpha).
    pub approximations: crate::references::References,
    /// Fixed N: Green-Kubo curves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curves: Option<crate::transport::Curves>,
}

impl TransportRow {
    /// The reported coefficient `q` (None if not requested).
    pub fn coefficient(&self, q: Quantity) -> Option<&Reported> {
        self.coefficients.get(&q)
    }
}

/// A whole report: one row per alpha, in the request's order.
#[derive(Serialize, Clone, Debug, PartialEq)]
#[serde(transparent)]
pub struct TransportReport {
    /// The rows.
    pub rows: Vec<TransportRow>,
}

/// The uncertainty of a verdict's value: truncation (a bound) or, for batch means, one standard
/// error; its rounding floor; the reference part.
fn uncertainty_of(v: &Verdict, part: Option<&ReferencePart>, want_part: bool) -> Uncertainty {
    let mut u = Uncertainty::default();
    match v.model {
        Some(Model::Batches) => u.statistical = v.error.and_then(StdError::new),
        _ => u.truncation = v.error.and_then(Bound::new),
    }
    u.rounding = v.rounding.and_then(Bound::new);
    match part {
        Some(p) => {
            u.reference = p.bound.and_then(Bound::new);
            let s = p.statistical.and_then(StdError::new);
            u.statistical = StdError::quadrature(u.statistical.into_iter().chain(s));
            if let Some(m) = &p.missing {
                u.missing.push(format!("reference: {m}"));
            }
        }
        None if want_part => u
            .missing
            .push("reference: not measured for this route".to_string()),
        None => u
            .missing
            .push("reference: not requested (--no-reference-part)".to_string()),
    }
    u
}

fn reported(v: &Verdict, part: Option<&ReferencePart>, want_part: bool) -> Reported {
    let u = v
        .value
        .map(|_| uncertainty_of(v, part, want_part))
        .filter(|u| u.total().is_some());
    let total = u.as_ref().and_then(Uncertainty::total);
    let mut status = v.status;
    let mut reason = v.reason.clone();
    if let (Some(x), Some(t)) = (v.value, total) {
        let rel = t / x.abs().max(crate::verdict::SCALE_FLOOR);
        if status == Status::Converged && rel > crate::verdict::CONVERGED_TOL {
            status = Status::Asymptotic;
            reason = format!(
                "{reason}; with the reference and rounding parts the total relative bar is {rel:.1e} (asymptotic)"
            );
        }
    }
    if let Some(u) = &u {
        if !u.missing.is_empty() {
            reason = format!("{reason}; not in the bar: {}", u.missing.join(", "));
        }
    }
    Reported {
        quantity: v.quantity,
        value: total.and(v.value),
        error: total,
        uncertainty: u,
        status,
        reason,
        theta: v.theta,
        window: v.window,
        model: v.model,
        breakdown_at: v.breakdown_at,
        galerkin: v.galerkin,
    }
}

/// What one alpha's computation hands to the row builder.
struct Computed {
    chosen: Chosen,
    basis: BasisOut,
    theta: Option<f64>,
    engine: &'static str,
    verdicts: Vec<Verdict>,
    raw: Option<Evaluation>,
    study: Option<Study>,
    parts: Option<Vec<ReferencePart>>,
    failures: Vec<Variant>,
    temperature: Option<TemperatureCheck>,
    want_part: bool,
}

fn row(c: Computed) -> Result<TransportRow> {
    let r = &c.chosen.state;
    let part = |q: Quantity| {
        c.parts
            .as_ref()
            .and_then(|p| p.iter().find(|x| x.quantity == q))
    };
    let coefficients: BTreeMap<Quantity, Reported> = c
        .verdicts
        .iter()
        .map(|v| (v.quantity, reported(v, part(v.quantity), c.want_part)))
        .collect();
    let val = |q: Quantity| coefficients.get(&q).and_then(|x| x.value);
    let err = |q: Quantity| coefficients.get(&q).and_then(|x| x.error);
    let st = |q: Quantity| coefficients.get(&q).map(|x| x.status);
    let refe = |q: Quantity| part(q).and_then(|p| p.bound);
    let statuses = Status::weakest(coefficients.values().map(|x| x.status));
    let reasons: Vec<String> = coefficients
        .values()
        .filter(|x| x.status != Status::Converged)
        .map(|x| format!("{}: {}", x.quantity, x.reason))
        .collect();
    // no coefficient at all is the weakest status, as for an empty verdict summary
    let status = statuses.unwrap_or(Status::BrokenDown);
    let (margins, momentum_eigenvalue, curves) = match c.raw {
        Some(t) => (Some(t.margins), t.momentum_eigenvalue, t.curves),
        None => (None, None, None),
    };
    Ok(TransportRow {
        dim: r.d,
        alpha: r.alpha,
        basis: c.basis,
        theta: c.theta,
        reference: c.chosen.spec.to_string(),
        a2: r.a.first().copied().unwrap_or(0.0),
        a: r.a.clone(),
        zeta0: r.zeta0,
        engine: c.engine,
        kappa_star: val(Quantity::Kappa),
        mu_star: val(Quantity::Mu),
        eta_star: val(Quantity::Eta),
        kappa_star_err: err(Quantity::Kappa),
        mu_star_err: err(Quantity::Mu),
        eta_star_err: err(Quantity::Eta),
        kappa_status: st(Quantity::Kappa),
        mu_status: st(Quantity::Mu),
        eta_status: st(Quantity::Eta),
        kappa_star_ref_err: refe(Quantity::Kappa),
        mu_star_ref_err: refe(Quantity::Mu),
        eta_star_ref_err: refe(Quantity::Eta),
        reference_part: c
            .parts
            .as_ref()
            .map(|p| p.iter().map(|x| (x.quantity, x.clone())).collect()),
        reference_failures: c.failures,
        temperature_eigenvalue: c.temperature,
        galerkin: matches!(c.basis, BasisOut::Fixed(_)).then(|| {
            c.verdicts
                .iter()
                .map(|v| (v.quantity, v.galerkin))
                .collect()
        }),
        verdict: c.verdicts.iter().map(|v| (v.quantity, v.clone())).collect(),
        maxwell: None,
        status,
        reason: (status != Status::Converged).then(|| reasons.join("; ")),
        studied: c.study.as_ref().map(|st| {
            st.thetas
                .iter()
                .zip(&st.max_basis)
                .map(|(&theta, &max_basis)| Studied { theta, max_basis })
                .collect()
        }),
        margins,
        momentum_eigenvalue,
        approximations: crate::references::all_references(r.d, r.alpha)?,
        curves,
        coefficients,
        reference_choice: c.chosen,
    })
}

/// The reference part of every verdict (when requested) and the temperature check, from `pool`.
fn reference_checks(
    req: &TransportRequest,
    chosen: &Chosen,
    vars: &[Variant],
    verdicts: &[Verdict],
    pool: &mut ComponentPool,
    engine: &dyn CollisionEngine,
) -> Result<(Option<Vec<ReferencePart>>, Option<TemperatureCheck>)> {
    if req.kernel == crate::collision::Kernel::Maxwell {
        // exact reference, and the l = 0 block lacks the T^(1/2) term of nu (docs/theory.md
        // section 13), so the temperature check does not apply
        let parts = req
            .reference_part
            .then(|| reference::exact_parts(verdicts, reference::MAXWELL_EXACT));
        return Ok((parts, None));
    }
    let parts = if req.reference_part {
        Some(reference::reference_parts(
            chosen, vars, verdicts, pool, engine,
        )?)
    } else {
        None
    };
    let temperature = reference::temperature_check(&chosen.state, pool, engine)?;
    Ok((parts, Some(temperature)))
}

/// The reference and the variants its part needs, at one alpha (validated before any assembly).
fn references_at(req: &TransportRequest, alpha: f64) -> Result<(Chosen, Vec<Variant>)> {
    if req.kernel == crate::collision::Kernel::Maxwell {
        return Ok((reference::maxwell(req.d, alpha)?, Vec::new()));
    }
    let chosen = reference::choose(&req.reference, req.d, alpha)?;
    if !req.reference_part {
        return Ok((chosen, Vec::new()));
    }
    let best = match chosen.spec {
        crate::model::reference::ReferenceSpec::FirstSonine => reference::best(req.d, alpha).ok(),
        _ => None,
    };
    let v = reference::variants(&chosen, best.as_ref());
    Ok((chosen, v))
}

/// The transport report of `req` (module docs); `progress` is called once per finished alpha
/// (from worker threads).
///
/// Errors: invalid requests ([`TransportRequest::validate`]) and references
/// ([`reference::choose`]) before any assembly; assembly and solve failures; a table store that
/// cannot build its tables ([`SonineError::LinearAlgebra`] or the engine's error).
pub fn transport_report(
    req: &TransportRequest,
    progress: &(dyn Fn() + Sync),
) -> Result<TransportReport> {
    use rayon::prelude::*;
    req.validate()?;
    let refs: Vec<(Chosen, Vec<Variant>)> = req
        .alphas
        .par_iter()
        .map(|&a| references_at(req, a))
        .collect::<Result<_>>()?;
    let gauss =
        crate::collision::gauss::GaussEngine::with_interaction(req.kernel.interaction(req.d)?);
    let q = req.quantities;
    let failures = |v: &[Variant]| -> Vec<Variant> {
        v.iter().filter(|x| x.state.is_none()).cloned().collect()
    };
    let rows: Vec<TransportRow> = match (&req.basis, req.engine) {
        (Basis::Auto(opts), _) => {
            // a long sweep shares tables in beta across its alphas (route fixed by the request),
            // all with the same Sonine components so that one table serves every alpha
            let store = (refs.len() > TABLE_SWEEP_MIN).then(|| {
                std::sync::Arc::new(TableStore::new(match &req.cache {
                    Cache::Memory => None,
                    Cache::Dir(d) => Some(d.clone()),
                }))
            });
            let union: Vec<usize> = {
                let mut k: Vec<usize> = refs
                    .iter()
                    .flat_map(|(c, v)| reference::indices(&c.state, v))
                    .collect();
                k.sort_unstable();
                k.dedup();
                k
            };
            refs.par_iter()
                .map(|(chosen, vars)| {
                    let ks = match &store {
                        Some(_) => union.clone(),
                        None => reference::indices(&chosen.state, vars),
                    };
                    let pool = ComponentPool::new(&ks);
                    let mut pool = match &store {
                        Some(s) => pool.with_tables(s.clone()),
                        None => pool,
                    };
                    let st = crate::convergence::auto_pooled(
                        &chosen.state,
                        &q,
                        opts,
                        &gauss,
                        &mut pool,
                    )?;
                    let (parts, temperature) =
                        reference_checks(req, chosen, vars, &st.verdicts, &mut pool, &gauss)?;
                    progress();
                    row(Computed {
                        chosen: chosen.clone(),
                        basis: BasisOut::Auto("auto"),
                        theta: None,
                        engine: st.engine,
                        verdicts: st.verdicts.clone(),
                        raw: None,
                        study: Some(st),
                        parts,
                        failures: failures(vars),
                        temperature,
                        want_part: req.reference_part,
                    })
                })
                .collect::<Result<_>>()?
        }
        (
            &Basis::Fixed { n, theta },
            EngineSpec::MonteCarlo {
                samples,
                batches,
                seed,
            },
        ) => {
            if batches < 2 || samples < 2 * batches as u64 {
                return Err(SonineError::InvalidParameter(format!(
                    "Monte Carlo needs at least 2 batches of at least 2 samples, got {samples} samples in {batches} batches"
                )));
            }
            let interaction = req.kernel.interaction(req.d)?;
            let make = |b: usize| -> Box<dyn CollisionEngine> {
                Box::new(
                    MonteCarloEngine::batch(samples, batches, seed, b)
                        .with_interaction(interaction),
                )
            };
            let name = make(0).name();
            refs.par_iter()
                .map(|(chosen, _)| {
                    let est = crate::transport::transport_batches(
                        &chosen.state,
                        n,
                        theta,
                        &q,
                        batches,
                        &make,
                    )?;
                    progress();
                    row(Computed {
                        chosen: chosen.clone(),
                        basis: BasisOut::Fixed(n),
                        theta: Some(theta),
                        engine: name,
                        verdicts: est.verdicts,
                        raw: None,
                        study: None,
                        parts: None,
                        failures: Vec::new(),
                        temperature: None,
                        want_part: false,
                    })
                })
                .collect::<Result<_>>()?
        }
        (&Basis::Fixed { n, theta }, EngineSpec::Gauss) => {
            let states: Vec<crate::model::reference::ReferenceState> =
                refs.iter().map(|(c, _)| c.state.clone()).collect();
            let same = states.windows(2).all(|w| {
                w[0].components()
                    .iter()
                    .map(|c| c.0)
                    .eq(w[1].components().iter().map(|c| c.0))
            });
            // tabulated in beta when that is cheaper (transport::sweep needs one set of indices)
            let ts = if same {
                crate::transport::sweep(&states, n, theta, &q, req.curves.as_deref(), &gauss)?
            } else {
                states
                    .par_iter()
                    .map(|r| {
                        crate::transport::transport(r, n, theta, &q, req.curves.as_deref(), &gauss)
                    })
                    .collect::<Result<_>>()?
            };
            refs.iter()
                .zip(ts)
                .collect::<Vec<_>>()
                .into_par_iter()
                .map(|((chosen, vars), t)| {
                    let mut pool = ComponentPool::new(&reference::indices(&chosen.state, vars));
                    let (parts, temperature) =
                        reference_checks(req, chosen, vars, &t.verdicts, &mut pool, &gauss)?;
                    progress();
                    row(Computed {
                        chosen: chosen.clone(),
                        basis: BasisOut::Fixed(n),
                        theta: Some(theta),
                        engine: gauss.name(),
                        verdicts: t.verdicts.clone(),
                        raw: Some(t.raw),
                        study: None,
                        parts,
                        failures: failures(vars),
                        temperature,
                        want_part: req.reference_part,
                    })
                })
                .collect::<Result<_>>()?
        }
    };
    let mut rows = rows;
    if req.kernel == crate::collision::Kernel::Maxwell {
        for r in &mut rows {
            let cf = crate::references::maxwell::maxwell(r.dim, r.alpha)?;
            // below alpha_c the physical reason comes first: the integral diverges
            if let Some(why) = &cf.no_value_reason {
                for q in [Quantity::Kappa, Quantity::Mu] {
                    if let Some(c) = r.coefficients.get_mut(&q).filter(|c| c.value.is_none()) {
                        c.reason = format!("{why}; {}", c.reason);
                    }
                }
            }
            r.maxwell = Some(cf);
        }
    }
    Ok(TransportReport { rows })
}
