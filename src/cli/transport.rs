//! `sonine transport`: kappa*, mu*, eta* from the full operator next to the closed forms.

#[allow(unused_imports)]
use super::common::*;
use clap::Args;
use serde::Serialize;
use sonine::collision::{gauss::GaussEngine, CollisionEngine};
use sonine::error::{Result, SonineError};
use sonine::model::reference::ReferenceState;

/// Arguments of `transport`.
#[derive(Args, Debug, Clone)]
pub struct TransportArgs {
    #[command(flatten)]
    common: Common,
    /// alpha: one value, a list `0.5,0.7,0.9`, or a range `start:stop:step` (stop included).
    #[arg(long, default_value = "0.8", allow_hyphen_values = true)]
    alpha: String,
    /// Radial functions per block, or `auto` (convergence study with error bars and verdicts).
    #[arg(long, default_value = "10")]
    basis: String,
    /// With --basis auto: largest N studied.
    #[arg(long, default_value_t = 16)]
    auto_max: usize,
    /// With --basis auto: basis scales tried.
    #[arg(long, default_value = "1,1.5,2", value_delimiter = ',')]
    auto_thetas: Vec<f64>,
    /// With --basis auto: time budget per alpha in seconds (no new theta after it is spent).
    #[arg(long, default_value_t = 60.0)]
    time_budget: f64,
    /// Quantities to compute: comma list of kappa, mu, eta.
    #[arg(long, default_value = "kappa,mu,eta")]
    quantities: String,
    /// Also compute the finite-time Green-Kubo curves on s = 0..s_max with n points: `s_max:n`.
    #[arg(long)]
    curves: Option<String>,
    /// CSV output (one line per alpha) instead of the table.
    #[arg(long)]
    csv: bool,
}

#[derive(Serialize)]
struct TransportRow {
    dim: usize,
    alpha: f64,
    basis: serde_json::Value,
    /// Basis scale; null with `--basis auto` (each verdict names the theta it used).
    theta: Option<f64>,
    reference: String,
    a2: f64,
    a: Vec<f64>,
    zeta0: f64,
    engine: String,
    kappa_star: Option<f64>,
    mu_star: Option<f64>,
    eta_star: Option<f64>,
    kappa_status: Option<&'static str>,
    mu_status: Option<&'static str>,
    eta_status: Option<&'static str>,
    kappa_star_err: Option<f64>,
    mu_star_err: Option<f64>,
    eta_star_err: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    verdict: Option<std::collections::BTreeMap<&'static str, sonine::convergence::Verdict>>,
    status: &'static str,
    reason: Option<String>,
    margins: Option<sonine::transport::Margins>,
    momentum_eigenvalue: Option<[f64; 2]>,
    approximations: sonine::references::References,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<sonine::transport::Curves>,
}

fn split(
    c: &Option<sonine::transport::Coefficient>,
) -> (Option<f64>, Option<&'static str>, Option<String>) {
    use sonine::transport::Coefficient;
    match c {
        None => (None, None, None),
        Some(Coefficient::Value { value }) => (Some(*value), Some("ok"), None),
        Some(Coefficient::NoPlateau { reason, .. }) => {
            (None, Some("no_plateau"), Some(reason.clone()))
        }
    }
}

/// What every row of a `transport` run shares.
struct RowPlan<'a> {
    basis: Option<usize>,
    auto: &'a sonine::convergence::AutoOptions,
    q: &'a sonine::transport::Quantities,
    curves: Option<&'a [f64]>,
    engine: &'a dyn CollisionEngine,
}

impl TransportRow {
    /// A row with the fields every engine and basis choice shares; values still empty.
    fn base(
        c: &Common,
        alpha: f64,
        refs: &ReferenceState,
        basis: serde_json::Value,
        engine: &str,
    ) -> Result<Self> {
        Ok(TransportRow {
            dim: c.dim,
            alpha,
            basis,
            theta: Some(c.theta),
            reference: c.reference.clone(),
            a2: refs.a.first().copied().unwrap_or(0.0),
            a: refs.a.clone(),
            zeta0: refs.zeta0,
            engine: engine.into(),
            kappa_star: None,
            mu_star: None,
            eta_star: None,
            kappa_status: None,
            mu_status: None,
            eta_status: None,
            kappa_star_err: None,
            mu_star_err: None,
            eta_star_err: None,
            verdict: None,
            status: "ok",
            reason: None,
            margins: None,
            momentum_eigenvalue: None,
            approximations: sonine::references::all_references(c.dim, alpha)?,
            curves: None,
        })
    }

    /// Set `status`/`reason` from the reasons of the quantities that have no number.
    fn finish(mut self, failed: &'static str, reasons: Vec<String>) -> Self {
        if !reasons.is_empty() {
            self.status = failed;
            self.reason = Some(reasons.join("; "));
        }
        self
    }
}

fn transport_row(
    c: &Common,
    alpha: f64,
    plan: &RowPlan,
    precomputed: Option<(ReferenceState, sonine::transport::Transport)>,
) -> Result<TransportRow> {
    let RowPlan {
        basis,
        auto,
        q,
        curves,
        engine,
    } = *plan;
    let (refs, pre) = match precomputed {
        Some((r, t)) => (r, Some(t)),
        None => (parse_reference(&c.reference, c.dim, alpha)?, None),
    };
    if let (true, Some(n)) = (c.engine.is_mc()?, basis) {
        let make = |b: usize| c.engine.make(b, false).expect("engine validated");
        let est =
            sonine::transport::transport_batches(&refs, n, c.theta, q, c.engine.batches, &make)?;
        let st = |x: &Option<(f64, f64)>, want: bool| {
            want.then_some(if x.is_some() { "ok" } else { "no_plateau" })
        };
        let mut row = TransportRow::base(c, alpha, &refs, n.into(), "montecarlo")?;
        (row.kappa_star, row.kappa_star_err) = (est.kappa.map(|x| x.0), est.kappa.map(|x| x.1));
        (row.mu_star, row.mu_star_err) = (est.mu.map(|x| x.0), est.mu.map(|x| x.1));
        (row.eta_star, row.eta_star_err) = (est.eta.map(|x| x.0), est.eta.map(|x| x.1));
        row.kappa_status = st(&est.kappa, q.kappa);
        row.mu_status = st(&est.mu, q.mu);
        row.eta_status = st(&est.eta, q.eta);
        let reasons = (est.no_plateau > 0).then(|| {
            format!(
                "{} of {} batches had no plateau",
                est.no_plateau, est.batches
            )
        });
        return Ok(row.finish("no_plateau", reasons.into_iter().collect()));
    }
    let Some(basis) = basis else {
        let st = sonine::convergence::auto(&refs, q, auto, engine)?;
        let mut row = TransportRow::base(c, alpha, &refs, "auto".into(), engine.name())?;
        row.theta = None;
        for v in &st.verdicts {
            let (val, err, stat) = match v.quantity {
                "kappa" => (
                    &mut row.kappa_star,
                    &mut row.kappa_star_err,
                    &mut row.kappa_status,
                ),
                "mu" => (&mut row.mu_star, &mut row.mu_star_err, &mut row.mu_status),
                _ => (
                    &mut row.eta_star,
                    &mut row.eta_star_err,
                    &mut row.eta_status,
                ),
            };
            (*val, *err, *stat) = (v.value, v.error, Some(v.status));
        }
        let broken: Vec<String> = st
            .verdicts
            .iter()
            .filter(|v| v.status == "broken_down")
            .map(|v| format!("{}: {}", v.quantity, v.reason))
            .collect();
        row.verdict = Some(
            st.verdicts
                .iter()
                .map(|v| (v.quantity, v.clone()))
                .collect(),
        );
        return Ok(row.finish("broken_down", broken));
    };
    let t = match pre {
        Some(t) => t,
        None => sonine::transport::transport(&refs, basis, c.theta, q, curves, engine)?,
    };
    let mut row = TransportRow::base(c, alpha, &refs, basis.into(), engine.name())?;
    let (k, ks, kr) = split(&t.kappa);
    let (m, ms, mr) = split(&t.mu);
    let (e, es, er) = split(&t.eta);
    (row.kappa_star, row.kappa_status) = (k, ks);
    (row.mu_star, row.mu_status) = (m, ms);
    (row.eta_star, row.eta_status) = (e, es);
    row.zeta0 = t.zeta0;
    row.margins = Some(t.margins);
    row.momentum_eigenvalue = t.momentum_eigenvalue;
    row.curves = t.curves;
    Ok(row.finish("no_plateau", [kr, mr, er].into_iter().flatten().collect()))
}

pub fn run_transport(a: &TransportArgs) -> Result<String> {
    let mc = a.common.engine.is_mc()?;
    let gauss = GaussEngine::default();
    let engine: &dyn CollisionEngine = &gauss;
    use rayon::prelude::*;
    let c = &a.common;
    sonine::model::check_dim(c.dim)?;
    sonine::model::basis::check_theta(c.theta)?;
    let alphas = parse_alphas(&a.alpha)?;
    let q = sonine::transport::Quantities::parse(&a.quantities)?;
    let basis: Option<usize> = if a.basis.trim() == "auto" {
        None
    } else {
        Some(a.basis.trim().parse().map_err(|_| {
            SonineError::InvalidParameter(format!(
                "--basis expects an integer or `auto`, got `{}`",
                a.basis
            ))
        })?)
    };
    if basis.is_none() && a.auto_max < 2 {
        return Err(SonineError::InvalidParameter(
            "--auto-max must be at least 2".into(),
        ));
    }
    let max = basis.unwrap_or(a.auto_max);
    if max == 0 || max > sonine::model::basis::MAX_BASIS {
        return Err(SonineError::InvalidBasis {
            got: max,
            max: sonine::model::basis::MAX_BASIS,
        });
    }
    for &t in &a.auto_thetas {
        sonine::model::basis::check_theta(t)?;
    }
    if mc && (basis.is_none() || a.curves.is_some()) {
        return Err(SonineError::InvalidParameter(
            "the Monte Carlo engine needs a fixed --basis N and no --curves".into(),
        ));
    }
    if basis.is_none() && a.curves.is_some() {
        return Err(SonineError::InvalidParameter(
            "--curves needs a fixed --basis N".into(),
        ));
    }
    let auto = sonine::convergence::AutoOptions {
        max_basis: a.auto_max,
        thetas: a.auto_thetas.clone(),
        time_budget_s: a.time_budget,
    };
    let curves = a.curves.as_deref().map(parse_curves).transpose()?;
    let plan = RowPlan {
        basis,
        auto: &auto,
        q: &q,
        curves: curves.as_deref(),
        engine,
    };
    if let (Some(n), false, true) = (basis, mc, alphas.len() > 1) {
        // fixed-N Gauss sweep: tabulated in beta when that is cheaper (transport::sweep)
        let refs: Vec<sonine::model::reference::ReferenceState> = alphas
            .par_iter()
            .map(|&al| parse_reference(&c.reference, c.dim, al))
            .collect::<Result<_>>()?;
        let ts = sonine::transport::sweep(&refs, n, c.theta, &q, curves.as_deref(), engine)?;
        let rows: Vec<TransportRow> = alphas
            .iter()
            .zip(refs.into_iter().zip(ts))
            .map(|(&al, pre)| transport_row(c, al, &plan, Some(pre)))
            .collect::<Result<_>>()?;
        return transport_output(c, a.csv, &rows);
    }
    let pb = progress(alphas.len(), c.quiet, "transport");
    let rows: Vec<TransportRow> = alphas
        .par_iter()
        .map(|&al| {
            let r = transport_row(c, al, &plan, None);
            pb.inc(1);
            r
        })
        .collect::<Result<_>>()?;
    pb.finish_and_clear();
    transport_output(c, a.csv, &rows)
}

fn transport_output(c: &Common, csv: bool, rows: &[TransportRow]) -> Result<String> {
    if c.json {
        return serde_json::to_string_pretty(rows)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    if csv {
        return Ok(transport_csv(rows));
    }
    Ok(transport_table(rows))
}

fn transport_csv(rows: &[TransportRow]) -> String {
    let o = |x: Option<f64>| x.map(|v| format!("{v:.10e}")).unwrap_or_default();
    let mut s = String::from(
        "dim,alpha,basis,theta,reference,zeta0,kappa_star,kappa_star_err,mu_star,mu_star_err,eta_star,eta_star_err,status,\
         first_sonine_kappa,first_sonine_mu,first_sonine_eta,modified_sonine_kappa,modified_sonine_mu,modified_sonine_eta,\
         single_eigenvalue_kappa,single_eigenvalue_mu,mean_free_path_kappa,mean_free_path_mu\n",
    );
    for r in rows {
        let ap = &r.approximations;
        let basis = r
            .basis
            .as_str()
            .map(str::to_string)
            .unwrap_or_else(|| r.basis.to_string());
        let fields = [
            r.dim.to_string(),
            r.alpha.to_string(),
            basis,
            r.theta
                .map(|t| t.to_string())
                .unwrap_or_else(|| "auto".into()),
            r.reference.clone(),
            o(Some(r.zeta0)),
            o(r.kappa_star),
            o(r.kappa_star_err),
            o(r.mu_star),
            o(r.mu_star_err),
            o(r.eta_star),
            o(r.eta_star_err),
            r.status.to_string(),
            o(Some(ap.first_sonine.kappa_star)),
            o(Some(ap.first_sonine.mu_star)),
            o(Some(ap.first_sonine.eta_star)),
            o(Some(ap.modified_sonine.kappa_star)),
            o(Some(ap.modified_sonine.mu_star)),
            o(Some(ap.modified_sonine.eta_star)),
            o(Some(ap.single_eigenvalue.kappa_star)),
            o(Some(ap.single_eigenvalue.mu_star)),
            o(Some(ap.mean_free_path.kappa_star)),
            o(Some(ap.mean_free_path.mu_star)),
        ];
        s.push_str(&fields.join(","));
        s.push('\n');
    }
    s
}

fn transport_table(rows: &[TransportRow]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let f = |x: Option<f64>| {
        x.map(|v| format!("{v:>9.5}"))
            .unwrap_or_else(|| format!("{:>9}", "-"))
    };
    if let Some(r) = rows.first() {
        let _ = writeln!(
            s,
            "# d = {}, N = {}, theta = {}, reference = {}, engine = {}\n# full = full operator; S1 = first Sonine; mS = modified Sonine; SE = single eigenvalue (4.12)-(4.13); MFP = mean free path (3.24)",
            r.dim,
            r.basis.as_str().map(str::to_string).unwrap_or_else(|| r.basis.to_string()),
            r.theta.map(|t| t.to_string()).unwrap_or_else(|| "auto".into()),
            r.reference,
            r.engine
        );
    }
    let _ = writeln!(
        s,
        "{:>6} {:>9} | {:>9} {:>9} {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9}",
        "alpha", "zeta0", "kappa*", "S1", "mS", "SE", "MFP", "mu*", "S1", "mS", "SE", "MFP", "eta*", "S1", "mS"
    );
    for r in rows {
        let ap = &r.approximations;
        let _ = writeln!(
            s,
            "{:>6.3} {:>9.5} | {} {} {} {} {} | {} {} {} {} {} | {} {} {}",
            r.alpha,
            r.zeta0,
            f(r.kappa_star),
            f(Some(ap.first_sonine.kappa_star)),
            f(Some(ap.modified_sonine.kappa_star)),
            f(Some(ap.single_eigenvalue.kappa_star)),
            f(Some(ap.mean_free_path.kappa_star)),
            f(r.mu_star),
            f(Some(ap.first_sonine.mu_star)),
            f(Some(ap.modified_sonine.mu_star)),
            f(Some(ap.single_eigenvalue.mu_star)),
            f(Some(ap.mean_free_path.mu_star)),
            f(r.eta_star),
            f(Some(ap.first_sonine.eta_star)),
            f(Some(ap.modified_sonine.eta_star)),
        );
    }
    for r in rows {
        if let Some(v) = &r.verdict {
            let parts: Vec<String> = v
                .values()
                .map(|x| match (x.value, x.error) {
                    (Some(val), Some(e)) => format!(
                        "{}* = {val:.8} +- {e:.2e} ({}, theta = {}, N = {}..{})",
                        x.quantity,
                        x.status,
                        x.theta.unwrap_or(f64::NAN),
                        x.window.map(|w| w[0]).unwrap_or(0),
                        x.window.map(|w| w[1]).unwrap_or(0)
                    ),
                    _ => format!("{}*: {}", x.quantity, x.status),
                })
                .collect();
            let _ = writeln!(s, "# alpha = {}: {}", r.alpha, parts.join("; "));
        }
    }
    for r in rows.iter().filter(|r| r.verdict.is_none()) {
        let parts: Vec<String> = [
            ("kappa", r.kappa_star, r.kappa_star_err),
            ("mu", r.mu_star, r.mu_star_err),
            ("eta", r.eta_star, r.eta_star_err),
        ]
        .iter()
        .filter_map(|(n, v, e)| match (v, e) {
            (Some(v), Some(e)) => Some(format!("{n}* = {v:.6} +- {e:.1e}")),
            _ => None,
        })
        .collect();
        if !parts.is_empty() {
            let _ = writeln!(
                s,
                "# alpha = {} ({}, batch standard errors): {}",
                r.alpha,
                r.engine,
                parts.join("; ")
            );
        }
    }
    for r in rows.iter().filter(|r| r.reason.is_some()) {
        let _ = writeln!(
            s,
            "# alpha = {}: {}",
            r.alpha,
            r.reason.as_deref().unwrap_or("")
        );
    }
    for r in rows {
        if let Some(cv) = &r.curves {
            let _ = writeln!(
                s,
                "\n# Green-Kubo curves, alpha = {}\n{:>10} {:>12} {:>12} {:>12}",
                r.alpha, "s", "kappa(s)", "mu(s)", "eta(s)"
            );
            for (i, t) in cv.s.iter().enumerate() {
                let g = |v: &Option<Vec<f64>>| {
                    v.as_ref()
                        .map(|x| format!("{:>12.6}", x[i]))
                        .unwrap_or_else(|| format!("{:>12}", "-"))
                };
                let _ = writeln!(s, "{t:>10.4} {} {} {}", g(&cv.kappa), g(&cv.mu), g(&cv.eta));
            }
        }
    }
    s
}
