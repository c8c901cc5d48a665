//! `sonine hcs`: the self-consistent homogeneous cooling state and its convergence in K.

use super::common::*;
use super::format::{self, NOT_REQUESTED, NO_VALUE};
use clap::Args;
use serde::Serialize;
use sonine::error::Result;

/// Arguments of `hcs`.
#[derive(Args, Debug, Clone)]
pub struct HcsArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value = "3", value_parser = dim)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = DEFAULT_ALPHA)]
    alpha: f64,
    /// Number of Sonine terms K (a_2..a_K).
    #[arg(long, default_value_t = 6)]
    terms: usize,
    /// Scale theta of the expansion.
    #[arg(long, default_value_t = DEFAULT_THETA, value_parser = theta)]
    theta: f64,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct HcsOut {
    dim: usize,
    alpha: f64,
    theta: f64,
    terms: usize,
    a: Option<Vec<f64>>,
    zeta0: Option<f64>,
    residual: Option<f64>,
    first_sonine: FirstSonineOut,
    by_terms: Vec<sonine::hcs::HcsRow>,
    verdict: sonine::hcs::HcsVerdict,
}

#[derive(Serialize)]
struct FirstSonineOut {
    a2: f64,
    zeta0: f64,
}

pub fn run_hcs(a: &HcsArgs) -> Result<String> {
    let st = sonine::hcs::study(a.dim, a.alpha, a.terms, a.theta)?;
    let fs = FirstSonineOut {
        a2: sonine::model::reference::a2_first_sonine(a.dim, a.alpha)?,
        zeta0: sonine::model::reference::zeta0_first_sonine(a.dim, a.alpha)?,
    };
    let out = HcsOut {
        dim: a.dim,
        alpha: a.alpha,
        theta: a.theta,
        terms: a.terms,
        a: st.solution.as_ref().map(|s| s.a.clone()),
        zeta0: st.solution.as_ref().map(|s| s.zeta0),
        residual: st.solution.as_ref().map(|s| s.residual),
        first_sonine: fs,
        by_terms: st.by_terms,
        verdict: st.verdict,
    };
    if a.json {
        return to_json(&out);
    }
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# HCS: d = {}, alpha = {}, K = {}, theta = {}",
        out.dim, out.alpha, out.terms, out.theta
    );
    let _ = writeln!(
        s,
        "# first Sonine (2.6)-(2.7): a2 = {}, zeta0 = {}",
        format::num(out.first_sonine.a2, 8),
        format::num(out.first_sonine.zeta0, 8)
    );
    match (&out.a, out.zeta0, out.residual) {
        (Some(av), Some(z), Some(r)) => {
            for (i, x) in av.iter().enumerate() {
                let _ = writeln!(s, "a_{:<2} = {:>14}", i + 2, format::num(*x, 8));
            }
            let _ = writeln!(
                s,
                "zeta0 = {}\nresidual = {}",
                format::num(z, 10),
                format::num(r, 2)
            );
        }
        _ => {
            let _ = writeln!(s, "no solution at K = {}", out.terms);
        }
    }
    let _ = writeln!(
        s,
        "\n{:>3}  {:>14}  {:>14}  {:>14}  {:>10}",
        "K", "a2", "a3", "zeta0", "residual"
    );
    for r in &out.by_terms {
        // no value where Newton failed; a3 does not exist at K = 2
        let none = if r.error.is_some() {
            NO_VALUE
        } else {
            NOT_REQUESTED
        };
        let f = |x: Option<f64>| {
            let t = x.map(|v| format::num(v, 8)).unwrap_or_else(|| none.into());
            format!("{t:>14}")
        };
        // a Newton failure has no residual: its error message ends the line instead
        let res = r
            .residual
            .map(|v| format!("{:>10}", format::num(v, 2)))
            .unwrap_or_else(|| r.error.clone().unwrap_or_default());
        let _ = writeln!(
            s,
            "{:>3}  {}  {}  {}  {}",
            r.terms,
            f(r.a2),
            f(r.a3),
            f(r.zeta0),
            res
        );
    }
    let _ = writeln!(s, "\nverdict: {}", out.verdict.status);
    for v in &out.verdict.verdicts {
        let _ = writeln!(s, "{}", format::verdict_lines(&v.quantity.name(), v));
    }
    if out.theta != 1.0 && out.verdict.status != sonine::verdict::Status::Converged {
        let _ = writeln!(
            s,
            "(the theta = {} expansion, whose a_k differ from the theta = 1 ones, may converge slowly: compare with theta = 1)",
            out.theta
        );
    }
    Ok(s.trim_end().to_string())
}
