//! `sonine converge`: convergence studies in the basis size N and scale theta.

#[allow(unused_imports)]
use super::common::*;
use clap::Args;
use serde::Serialize;
use sonine::collision::CollisionEngine;
use sonine::error::{Result, SonineError};

/// Arguments of `converge`.
#[derive(Args, Debug, Clone)]
pub struct ConvergeArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value_t = 3)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = 0.7, allow_negative_numbers = true)]
    alpha: f64,
    /// Quantities: comma list of kappa, mu, eta.
    #[arg(long, default_value = "kappa,mu,eta")]
    quantities: String,
    /// Basis range `min:max`.
    #[arg(long, default_value = "2:16")]
    basis: String,
    /// Basis scales, comma separated.
    #[arg(long, default_value = "1", value_delimiter = ',')]
    theta: Vec<f64>,
    /// Reference state: sonine1 or hcs:K.
    #[arg(long, default_value = "sonine1")]
    reference: String,
    /// JSON output.
    #[arg(long)]
    json: bool,
    /// CSV output (one row per theta and N).
    #[arg(long)]
    csv: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    pub engine: EngineArgs,
}

#[derive(Serialize)]
struct ConvergeOut {
    dim: usize,
    alpha: f64,
    reference: String,
    #[serde(flatten)]
    study: sonine::convergence::Study,
}

pub fn run_converge(a: &ConvergeArgs, engine: &dyn CollisionEngine) -> Result<String> {
    if a.engine.is_mc()? {
        return Err(SonineError::InvalidParameter(
            "converge needs exact blocks: Monte Carlo samples are shared by every N, so its error bars would miss the sampling error".into(),
        ));
    }
    let refs = parse_reference(&a.reference, a.dim, a.alpha)?;
    let q = sonine::transport::Quantities::parse(&a.quantities)?;
    let basis = parse_basis_range(&a.basis)?;
    for &t in &a.theta {
        sonine::model::basis::check_theta(t)?;
    }
    let req = sonine::convergence::StudyRequest {
        reference: refs,
        quantities: q,
        basis,
        thetas: a.theta.clone(),
        time_budget_s: None,
    };
    let pb = progress(a.theta.len() * (basis.1 - basis.0 + 1), a.quiet, "converge");
    let st = sonine::convergence::study(&req, engine, &|| pb.inc(1))?;
    pb.finish_and_clear();
    if a.json {
        let out = ConvergeOut {
            dim: a.dim,
            alpha: a.alpha,
            reference: a.reference.clone(),
            study: st,
        };
        return serde_json::to_string_pretty(&out)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    use std::fmt::Write;
    let mut s = String::new();
    let f = |x: Option<f64>| {
        x.map(|v| format!("{v:>13.9}"))
            .unwrap_or_else(|| format!("{:>13}", "-"))
    };
    let e = |x: Option<f64>| {
        x.map(|v| format!("{v:>10.2e}"))
            .unwrap_or_else(|| format!("{:>10}", "-"))
    };
    let c = |x: Option<[f64; 2]>| {
        x.map(|v| format!("{:>10.5}", v[0]))
            .unwrap_or_else(|| format!("{:>10}", "-"))
    };
    if a.csv {
        let _ = writeln!(s, "theta,n,kappa,mu,eta,dkappa,dmu,deta,lead_l1,lead_l2,margin_kappa,margin_mu,margin_eta,cond_l1,cond_l2,wall_time_s,breakdown");
        let o = |x: Option<f64>| x.map(|v| format!("{v:.12e}")).unwrap_or_default();
        for r in &st.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6e},{}",
                r.theta,
                r.n,
                o(r.kappa),
                o(r.mu),
                o(r.eta),
                o(r.dkappa),
                o(r.dmu),
                o(r.deta),
                o(r.diagnostics.leading_l1.map(|v| v[0])),
                o(r.diagnostics.leading_l2.map(|v| v[0])),
                o(r.margins.kappa),
                o(r.margins.mu),
                o(r.margins.eta),
                o(r.diagnostics.worst_condition_l1),
                o(r.diagnostics.worst_condition_l2),
                r.wall_time_s,
                r.breakdown.join(" ")
            );
        }
        return Ok(s);
    }
    let _ = writeln!(
        s,
        "# converge: d = {}, alpha = {}, reference = {}, zeta0 = {:.8}, engine = {}",
        a.dim, a.alpha, a.reference, st.zeta0, st.engine
    );
    for (th, t) in st.thetas.iter().zip(&st.assembly_time_s) {
        let _ = writeln!(
            s,
            "# theta = {th}: assembly at N = {} took {t:.3} s",
            basis.1
        );
    }
    let _ = writeln!(
        s,
        "{:>5} {:>3} | {:>13} {:>10} | {:>13} {:>10} | {:>13} {:>10} | {:>10} {:>10} {:>10} {:>10} {:>10} {:>9} | breakdown",
        "theta", "N", "kappa*", "change", "mu*", "change", "eta*", "change", "lead l=1", "lead l=2", "m_kappa", "m_eta", "cond", "time_s"
    );
    for r in &st.rows {
        let cond = match (
            r.diagnostics.worst_condition_l1,
            r.diagnostics.worst_condition_l2,
        ) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        };
        let _ = writeln!(
            s,
            "{:>5} {:>3} | {} {} | {} {} | {} {} | {} {} {} {} {} {:>9.2e} | {}",
            r.theta,
            r.n,
            f(r.kappa),
            e(r.dkappa.map(f64::abs)),
            f(r.mu),
            e(r.dmu.map(f64::abs)),
            f(r.eta),
            e(r.deta.map(f64::abs)),
            c(r.diagnostics.leading_l1),
            c(r.diagnostics.leading_l2),
            e(r.margins.kappa),
            e(r.margins.eta),
            e(cond),
            r.wall_time_s,
            r.breakdown.join(",")
        );
    }
    let _ = writeln!(s);
    for v in &st.verdicts {
        let _ = writeln!(
            s,
            "{:>5}: {:<12} value {} +- {}  ({})",
            v.quantity,
            v.status,
            f(v.value),
            e(v.error),
            v.reason
        );
    }
    Ok(s)
}
