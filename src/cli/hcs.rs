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
    /// Method: `sonine` (the K-term Galerkin HCS and its study in K) or `radial` (the cooling
    /// state without Sonine truncation, docs/theory.md section 2.1: zeta0, a_2..a_K for
    /// K = --terms <= 20, the tail, with grid-convergence bars).
    #[arg(long, default_value = "sonine", value_parser = ["sonine", "radial"])]
    method: String,
    /// Collision model of the Sonine method: `hard-spheres` or `maxwell` (the inelastic Maxwell
    /// model, whose a_k exist only below its tail exponent s(alpha): the study says so).
    #[arg(long, default_value = "hard-spheres", value_parser = kernel)]
    model: sonine::collision::Kernel,
    /// radial: basis size N of the fine grid (the bars come from N - 4).
    #[arg(long, default_value_t = sonine::hcs_radial::RadialGrid::DEFAULT.basis)]
    radial_basis: usize,
    /// radial: quadrature order n of the pair integral on the fine grid (the bars from n - 8).
    #[arg(long, default_value_t = sonine::hcs_radial::RadialGrid::DEFAULT.nodes)]
    radial_nodes: usize,
    /// radial: relative tolerance of the bars; a bar above it flags the verdict.
    #[arg(long, default_value_t = sonine::hcs_radial::DEFAULT_TOLERANCE)]
    tolerance: f64,
    /// radial: print chi(c) at c = 0, step, 2 step, ... up to --chi-max (this step).
    #[arg(long)]
    chi: Option<f64>,
    /// radial: largest c of the --chi table.
    #[arg(long, default_value_t = 8.0)]
    chi_max: f64,
}

#[derive(Serialize)]
struct RadialOut {
    #[serde(flatten)]
    study: sonine::hcs_radial::RadialStudy,
    /// (c, chi(c)) when --chi is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    chi: Option<Vec<(f64, f64)>>,
}

fn run_radial(a: &HcsArgs) -> Result<String> {
    let grid = sonine::hcs_radial::RadialGrid {
        basis: a.radial_basis,
        nodes: a.radial_nodes,
    };
    let st = sonine::hcs_radial::study(a.dim, a.alpha, a.terms, grid, a.tolerance)?;
    let chi = match a.chi {
        None => None,
        Some(h) => {
            if !(h.is_finite() && h > 0.0 && a.chi_max.is_finite() && a.chi_max >= 0.0) {
                return Err(sonine::SonineError::InvalidParameter(format!(
                    "--chi needs a positive step and a finite --chi-max >= 0, got {h}, {}",
                    a.chi_max
                )));
            }
            let n = (a.chi_max / h + 1e-9).floor() as usize;
            Some(
                (0..=n.min(100_000))
                    .map(|i| {
                        let c = i as f64 * h;
                        (c, st.state.chi(c))
                    })
                    .collect(),
            )
        }
    };
    let out = RadialOut { study: st, chi };
    if a.json {
        return to_json(&out);
    }
    use std::fmt::Write;
    let st = &out.study;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# radial HCS: d = {}, alpha = {}, grid N = {}, n = {} (bars from N = {}, n = {}), envelope slope {}",
        st.d,
        st.alpha,
        st.grid.basis,
        st.grid.nodes,
        st.coarse.basis,
        st.coarse.nodes,
        st.envelope_slope
            .map_or("infinite (Maxwellian)".to_string(), |x| format::num(x, 6))
    );
    let row = |s: &mut String, name: &str, v: &sonine::hcs_radial::RadialValue| {
        let _ = writeln!(
            s,
            "{name:<6} = {:>16} +- {}",
            format::num(v.value, 10),
            format::num(v.error, 2)
        );
    };
    row(&mut s, "zeta0", &st.zeta0);
    for (i, v) in st.a.iter().enumerate() {
        row(&mut s, &format!("a_{}", i + 2), v);
    }
    match st.tail.asymptotic {
        Some(x) => {
            let _ = writeln!(
                s,
                "tail: chi ~ exp(-A c), A = 2 b_d/zeta0 = {}",
                format::num(x, 6)
            );
        }
        None => {
            let _ = writeln!(s, "tail: Gaussian (alpha = 1)");
        }
    }
    for (c, v) in &st.tail.local {
        let _ = writeln!(
            s,
            "  local slope -d ln chi/dc at c = {c}: {} +- {}",
            format::num(v.value, 6),
            format::num(v.error, 2)
        );
    }
    let _ = writeln!(
        s,
        "verdict: {} (relative tolerance {}{})",
        st.verdict.status,
        format::num(st.verdict.tolerance, 2),
        if st.verdict.flagged.is_empty() {
            String::new()
        } else {
            format!(
                "; bars above it: {}: refine the grid (--radial-basis, --radial-nodes)",
                st.verdict.flagged.join(", ")
            )
        }
    );
    if let Some(chi) = &out.chi {
        let _ = writeln!(
            s,
            "
{:>8}  {:>22}",
            "c", "chi(c)"
        );
        for (c, x) in chi {
            let _ = writeln!(s, "{:>8}  {:>22}", format::num(*c, 6), format!("{x:.12e}"));
        }
    }
    Ok(s.trim_end().to_string())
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
    if a.method == "radial" {
        if a.model != sonine::collision::Kernel::HardSpheres {
            return Err(sonine::SonineError::InvalidParameter(
                "--method radial solves the hard-sphere cooling state only".into(),
            ));
        }
        return run_radial(a);
    }
    let st = sonine::hcs::study_with_kernel(a.dim, a.alpha, a.terms, a.theta, a.model)?;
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
