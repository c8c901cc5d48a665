//! `sonine transport`: kappa*, mu*, eta* from the full operator, each with its error bar and
//! verdict (docs/verdicts.md), next to the closed forms.

use super::common::*;
use super::format::{self, NOT_REQUESTED, NO_VALUE};
use clap::Args;
use sonine::convergence::AutoOptions;
use sonine::error::{Result, SonineError};
use sonine::report::reference::ReferenceChoice;
use sonine::report::{
    default_cache, transport_report, Basis, BasisOut, Cache, EngineSpec, Reported,
    TransportRequest, TransportRow,
};
use sonine::transport::{Quantities, Quantity, Status};

/// Arguments of `transport`.
#[derive(Args, Debug, Clone)]
pub struct TransportArgs {
    /// Spatial dimension (2 = disks, 3 = spheres).
    #[arg(long, default_value = "3", value_parser = dim)]
    dim: usize,
    /// alpha: one value, a list `0.5,0.7,0.9`, or a range `start:stop:step` (stop included).
    #[arg(long, default_value = DEFAULT_ALPHA_STR, allow_hyphen_values = true, value_parser = alpha_list)]
    alpha: AlphaList,
    /// `auto` (default: convergence study in N and theta under a deterministic budget) or a fixed
    /// number N of radial functions per block (judged against its sub-blocks N-1, N-2).
    #[arg(long, default_value = "auto", value_parser = basis_choice)]
    basis: BasisChoice,
    /// With a fixed --basis N: basis scale theta (trial Gaussian exp(-c^2/theta)) [default: 1].
    #[arg(long, value_parser = theta)]
    theta: Option<f64>,
    /// With --basis auto: largest N of the first stage at each theta [default: 12].
    #[arg(long)]
    auto_first: Option<usize>,
    /// With --basis auto: largest N of the stages at the --auto-thetas scales [default: 16]
    /// (the climbed scales use --auto-climb-basis).
    #[arg(long)]
    auto_max: Option<usize>,
    /// With --basis auto: basis scales tried, in order [default: 1,1.5,2].
    #[arg(long, value_delimiter = ',', value_parser = theta)]
    auto_thetas: Option<Vec<f64>>,
    /// With --basis auto: larger scales climbed after --auto-thetas, each only while some
    /// quantity is not yet settled (converged, or extrapolated within 1e-3) [default: 3,4,6,8];
    /// `none`: no climb.
    #[arg(long, value_parser = climb_list)]
    auto_climb: Option<ClimbList>,
    /// With --basis auto: basis size N of the one assembly at each climbed scale [default: 32
    /// for d = 2, 16 for d = 3].
    #[arg(long)]
    auto_climb_basis: Option<usize>,
    /// Quantities to compute: comma list of kappa, mu, eta.
    #[arg(long, default_value = "kappa,mu,eta", value_parser = quantities)]
    quantities: Quantities,
    /// Reference state: `best` (the best certified cooling state: hcs:K where the HCS study in K
    /// settles, else the DSMC cooling state's measured moments), `sonine1` (the seed's
    /// first-Sonine chi), `hcs:K` (self-consistent HCS with K Sonine terms) or
    /// `moments:a2,a3,...`.
    #[arg(long, default_value = "best", value_parser = reference_choice)]
    reference: ReferenceChoice,
    /// Collision model: `hard-spheres` (smooth inelastic hard spheres or disks) or `maxwell`
    /// (the inelastic Maxwell model, linearised around its exact a2 and zeta0; its closed forms
    /// are printed beside: an exact test of the pipeline, docs/theory.md section 13).
    #[arg(long, default_value = "hard-spheres", value_parser = kernel)]
    model: sonine::collision::Kernel,
    /// With a fixed --basis N and an exact engine: finite-time Green-Kubo curves on
    /// s = 0..s_max with n points, `s_max:n`.
    #[arg(long)]
    curves: Option<String>,
    /// Skip the reference's part of the error (docs/verdicts.md, "The reference part"): the
    /// bar then names it as missing. It is measured by default for exact engines.
    #[arg(long)]
    no_reference_part: bool,
    /// Alpha sweeps with --basis auto and more alphas than TABLE_SWEEP_MIN: keep the tables in
    /// beta only in memory, not in the cache directory ($SONINE_CACHE_DIR, else
    /// $XDG_CACHE_HOME/sonine, else ~/.cache/sonine). Same numbers either way.
    #[arg(long)]
    no_cache: bool,
    /// Machine-readable JSON on stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// CSV (one line per alpha) instead of the tables.
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// No progress output on stderr.
    #[arg(long)]
    quiet: bool,
    /// Collision engine selection (Monte Carlo only with a fixed --basis N).
    #[command(flatten)]
    engine: EngineArgs,
}

/// The library request of the arguments (parsing only: every decision is the library's).
fn request(a: &TransportArgs) -> Result<TransportRequest> {
    let mc = a.engine.monte_carlo()?;
    let basis = match a.basis {
        BasisChoice::Auto => {
            if a.theta.is_some() {
                return Err(SonineError::InvalidParameter(
                    "--theta applies to a fixed --basis N; --basis auto tries --auto-thetas".into(),
                ));
            }
            let d = AutoOptions::default();
            Basis::Auto(AutoOptions {
                first_basis: a.auto_first.unwrap_or(d.first_basis),
                max_basis: a.auto_max.unwrap_or(d.max_basis),
                thetas: a.auto_thetas.clone().unwrap_or(d.thetas),
                climb: a.auto_climb.clone().map_or(d.climb, |c| c.0),
                climb_basis: a.auto_climb_basis,
            })
        }
        BasisChoice::Fixed(n) => {
            if a.auto_first.is_some()
                || a.auto_max.is_some()
                || a.auto_thetas.is_some()
                || a.auto_climb.is_some()
                || a.auto_climb_basis.is_some()
            {
                return Err(SonineError::InvalidParameter(
                    "--auto-first, --auto-max, --auto-thetas, --auto-climb and --auto-climb-basis apply to --basis auto".into(),
                ));
            }
            Basis::Fixed {
                n,
                theta: a.theta.unwrap_or(DEFAULT_THETA),
            }
        }
    };
    Ok(TransportRequest {
        d: a.dim,
        alphas: a.alpha.clone(),
        basis,
        quantities: a.quantities,
        reference: a.reference,
        kernel: a.model,
        curves: a.curves.as_deref().map(parse_curves).transpose()?,
        reference_part: !a.no_reference_part,
        cache: if a.no_cache {
            Cache::Memory
        } else {
            default_cache()
        },
        engine: match mc {
            Some(m) => EngineSpec::MonteCarlo {
                samples: m.samples,
                batches: m.batches,
                seed: m.seed,
            },
            None => EngineSpec::Gauss,
        },
    })
}

pub fn run_transport(a: &TransportArgs) -> Result<String> {
    let req = request(a)?;
    let pb = progress(req.alphas.len(), a.quiet, "transport");
    let report = transport_report(&req, &|| pb.inc(1))?;
    pb.finish_and_clear();
    if a.json {
        return to_json(&report);
    }
    if a.csv {
        return transport_csv(&report.rows);
    }
    Ok(transport_table(a, &report.rows))
}

fn transport_csv(rows: &[TransportRow]) -> Result<String> {
    let header = [
        "dim",
        "alpha",
        "basis",
        "theta",
        "reference",
        "zeta0",
        "kappa_star",
        "kappa_star_err",
        "kappa_status",
        "kappa_theta",
        "mu_star",
        "mu_star_err",
        "mu_status",
        "mu_theta",
        "eta_star",
        "eta_star_err",
        "eta_status",
        "eta_theta",
        "kappa_star_ref_err",
        "mu_star_ref_err",
        "eta_star_ref_err",
        "status",
        "first_sonine_kappa",
        "first_sonine_mu",
        "first_sonine_eta",
        "modified_sonine_kappa",
        "modified_sonine_mu",
        "modified_sonine_eta",
        "single_eigenvalue_kappa",
        "single_eigenvalue_mu",
        "mean_free_path_kappa",
        "mean_free_path_mu",
        "reason",
    ];
    let o = format::csv_opt;
    let n = |x: f64| format::csv_num(x);
    let st = |s: Option<Status>| s.map(|s| s.as_str().to_string()).unwrap_or_default();
    // the basis scale each verdict's value came from (with --basis auto, per quantity)
    let theta = |r: &TransportRow, q: Quantity| o(r.coefficients.get(&q).and_then(|v| v.theta));
    let records: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let ap = &r.approximations;
            vec![
                r.dim.to_string(),
                n(r.alpha),
                match r.basis {
                    BasisOut::Auto(s) => s.to_string(),
                    BasisOut::Fixed(k) => k.to_string(),
                },
                r.theta.map(n).unwrap_or_else(|| "auto".into()),
                r.reference.clone(),
                n(r.zeta0),
                o(r.kappa_star),
                o(r.kappa_star_err),
                st(r.kappa_status),
                theta(r, Quantity::Kappa),
                o(r.mu_star),
                o(r.mu_star_err),
                st(r.mu_status),
                theta(r, Quantity::Mu),
                o(r.eta_star),
                o(r.eta_star_err),
                st(r.eta_status),
                theta(r, Quantity::Eta),
                o(r.kappa_star_ref_err),
                o(r.mu_star_ref_err),
                o(r.eta_star_ref_err),
                r.status.as_str().to_string(),
                n(ap.first_sonine.kappa_star),
                n(ap.first_sonine.mu_star),
                n(ap.first_sonine.eta_star),
                n(ap.modified_sonine.kappa_star),
                n(ap.modified_sonine.mu_star),
                n(ap.modified_sonine.eta_star),
                n(ap.single_eigenvalue.kappa_star),
                n(ap.single_eigenvalue.mu_star),
                n(ap.mean_free_path.kappa_star),
                n(ap.mean_free_path.mu_star),
                r.reason.clone().unwrap_or_default(),
            ]
        })
        .collect();
    to_csv(&header, &records)
}

/// The scales of `--auto-climb`: a comma list of theta values, or `none`.
#[derive(Clone, Debug)]
pub struct ClimbList(Vec<f64>);

fn climb_list(s: &str) -> Result<ClimbList> {
    if s == "none" {
        return Ok(ClimbList(Vec::new()));
    }
    s.split(',')
        .map(theta)
        .collect::<Result<Vec<f64>>>()
        .map(ClimbList)
}

/// One-letter verdict codes of the table (legend printed above it).
fn code(s: Status) -> &'static str {
    match s {
        Status::Converged => "C",
        Status::Extrapolated => "E",
        Status::Asymptotic => "A",
        Status::Statistical => "S",
        Status::Absent => "-",
        Status::Unconverged => "U",
        Status::NoPlateau => "P",
        Status::BrokenDown => "B",
    }
}

/// Width of one value +- error cell of the table.
const CELL: usize = 23;

fn cell(v: Option<&Reported>) -> String {
    match v {
        None => format!("{NOT_REQUESTED:<CELL$}  "),
        Some(v) => {
            let s = match (v.value, v.error) {
                (Some(x), Some(e)) => format::value_err(x, e, 9),
                _ => NO_VALUE.to_string(),
            };
            format!("{s:<CELL$} {}", code(v.status))
        }
    }
}

/// A short name of the reference used (moments listed by count).
fn short_reference(r: &str) -> String {
    match r.strip_prefix("moments:") {
        Some(list) => format!("moments a2..a{}", list.split(',').count() + 1),
        None => r.to_string(),
    }
}

/// The parts of a cell's bar (table legend), one significant digit each (they fit the cell).
fn parts(v: Option<&Reported>) -> String {
    let Some(u) = v.and_then(|v| v.uncertainty.as_ref()) else {
        return String::new();
    };
    let e = |x: f64| format!("{x:.0e}");
    let mut out = Vec::new();
    if let Some(b) = u.truncation {
        out.push(format!("tr {}", e(b.get())));
    }
    if let Some(b) = u.reference {
        out.push(format!("ref {}", e(b.get())));
    }
    if let Some(b) = u.statistical {
        out.push(format!("st {}", e(b.get())));
    }
    let total = u.total().unwrap_or(0.0);
    if let Some(b) = u.rounding.filter(|b| b.get() > 1e-2 * total) {
        out.push(format!("rnd {}", e(b.get())));
    }
    if !u.missing.is_empty() {
        out.push("!".into());
    }
    out.join(" ")
}

/// Where the value of a cell came from: theta, window of N and the estimate (`tail`: end window
/// with the geometric tail, `window`: inner window widened to later values).
fn source(v: Option<&Reported>) -> String {
    let s = match v {
        Some(Reported {
            value: Some(_),
            theta: Some(t),
            window: Some([w0, w1]),
            model: Some(m),
            ..
        }) => {
            let n = if w0 == w1 {
                w0.to_string()
            } else {
                format!("{w0}..{w1}")
            };
            format!("theta {t} N {n} {}", m.tag())
        }
        _ => String::new(),
    };
    format!("{s:<w$}", w = CELL + 2)
}

fn transport_table(a: &TransportArgs, rows: &[TransportRow]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let basis = match a.basis {
        BasisChoice::Auto => {
            let d = AutoOptions::default();
            let th = a.auto_thetas.clone().unwrap_or(d.thetas);
            let cl = a.auto_climb.clone().map_or(d.climb, |c| c.0);
            let list = |v: &[f64]| {
                v.iter()
                    .map(|t| t.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            format!(
                "auto (theta {}{}; N <= {}, then <= {} while it helps)",
                list(&th),
                if cl.is_empty() {
                    String::new()
                } else {
                    format!(
                        ", then {} at N = {} while unsettled",
                        list(&cl),
                        a.auto_climb_basis
                            .unwrap_or_else(|| sonine::convergence::climb_basis(a.dim))
                    )
                },
                a.auto_first.unwrap_or(d.first_basis),
                a.auto_max.unwrap_or(d.max_basis)
            )
        }
        BasisChoice::Fixed(n) => format!("{n}, theta = {}", a.theta.unwrap_or(DEFAULT_THETA)),
    };
    let engine = rows.first().map_or("gauss", |r| r.engine);
    let _ = writeln!(
        s,
        "# d = {}, reference = {} (used: under each alpha), engine = {engine}, N = {basis}",
        a.dim, a.reference
    );
    let _ = writeln!(
        s,
        "# full operator: value +- error bar and verdict C converged, E extrapolated, A asymptotic,\n\
         # S statistical, U unconverged; {NO_VALUE} = no value (P no plateau, B broken down); {NOT_REQUESTED} = not requested;\n\
         # C: relative error bar <= {}, E, A: <= {}; second line: theta and N window of each value\n\
         # (tail = end window + geometric tail, window = inner window widened to later values,\n\
         # geom/alg = limit of a geometric/algebraic tail fitted to the last changes);\n\
         # third line: the bar's parts (docs/verdicts.md): tr = truncation, ref = reference state,\n\
         # st = one standard error (the bar adds the bounds and 2 st), rounding when it is not negligible;\n\
         # ! = a part is missing from the bar (see the notes)",
        format::num(sonine::verdict::CONVERGED_TOL, 1),
        format::num(sonine::verdict::ASYMPTOTIC_TOL, 1)
    );
    let q = a.quantities;
    let head = format!(
        "{:>6} {:>8}  {:<w$}  {:<w$}  {}",
        "alpha",
        "zeta0",
        "kappa*",
        "mu*",
        "eta*",
        w = CELL + 2
    );
    let _ = writeln!(s, "{head}");
    for r in rows {
        let _ = writeln!(
            s,
            "{:>6} {:>8}  {}  {}  {}",
            format::csv_num(r.alpha),
            format::num(r.zeta0, 6),
            cell(r.coefficients.get(&Quantity::Kappa)),
            cell(r.coefficients.get(&Quantity::Mu)),
            cell(r.coefficients.get(&Quantity::Eta)),
        );
        let src =
            [Quantity::Kappa, Quantity::Mu, Quantity::Eta].map(|q| source(r.coefficients.get(&q)));
        let _ = writeln!(
            s,
            "{:17}{}  {}  {}",
            format!("  {}", short_reference(&r.reference)),
            src[0],
            src[1],
            src[2].trim_end()
        );
        let part = [Quantity::Kappa, Quantity::Mu, Quantity::Eta]
            .map(|q| format!("{:<w$}", parts(r.coefficients.get(&q)), w = CELL + 2));
        let line = format!("{:17}{}  {}  {}", "", part[0], part[1], part[2]);
        let _ = writeln!(s, "{}", line.trim_end());
        if let Some(t) = r.temperature_eigenvalue.as_ref().filter(|t| t.flagged) {
            let _ = writeln!(
                s,
                "{:17}! temperature eigenvalue {:.6} off -zeta0/2 by {:.1e} (relative) at N = {}",
                "",
                t.eigenvalue[0],
                t.relative.unwrap_or(f64::NAN),
                t.basis
            );
        }
    }
    if rows.iter().any(|r| r.maxwell.is_some()) {
        maxwell_table(&mut s, rows);
    } else {
        // closed forms, only for the requested quantities
        let f = |x: f64| format!("{:>8}", format::num(x, 5));
        let mut head = format!("\n{:>6} ", "alpha");
        if q.kappa {
            head += &format!("|{:>8} {:>8} {:>8} {:>8} ", "kappa S1", "mS", "SE", "MFP");
        }
        if q.mu {
            head += &format!("|{:>8} {:>8} {:>8} {:>8} ", "mu S1", "mS", "SE", "MFP");
        }
        if q.eta {
            head += &format!("|{:>8} {:>8}", "eta S1", "mS");
        }
        let _ = writeln!(
            s,
            "\n# closed forms: S1 = first Sonine, mS = modified Sonine, SE = single eigenvalue \
             (4.12)-(4.13),\n# MFP = mean free path (3.24)\n{}",
            head.trim_end().trim_start_matches('\n')
        );
        for r in rows {
            let ap = &r.approximations;
            let mut line = format!("{:>6} ", format::csv_num(r.alpha));
            if q.kappa {
                line += &format!(
                    "|{} {} {} {} ",
                    f(ap.first_sonine.kappa_star),
                    f(ap.modified_sonine.kappa_star),
                    f(ap.single_eigenvalue.kappa_star),
                    f(ap.mean_free_path.kappa_star)
                );
            }
            if q.mu {
                line += &format!(
                    "|{} {} {} {} ",
                    f(ap.first_sonine.mu_star),
                    f(ap.modified_sonine.mu_star),
                    f(ap.single_eigenvalue.mu_star),
                    f(ap.mean_free_path.mu_star)
                );
            }
            if q.eta {
                line += &format!(
                    "|{} {}",
                    f(ap.first_sonine.eta_star),
                    f(ap.modified_sonine.eta_star)
                );
            }
            let _ = writeln!(s, "{}", line.trim_end());
        }
    }
    let notes: Vec<String> = rows
        .iter()
        .flat_map(|r| {
            r.coefficients
                .values()
                .filter(|v| v.status != Status::Converged)
                .map(move |v| {
                    format!(
                        "# alpha = {}: {}* {}: {}",
                        format::csv_num(r.alpha),
                        v.quantity,
                        v.status,
                        v.reason
                    )
                })
        })
        .collect();
    if !notes.is_empty() {
        let _ = writeln!(s, "\n{}", notes.join("\n"));
    }
    for r in rows {
        if let Some(cv) = &r.curves {
            let _ = writeln!(
                s,
                "\n# Green-Kubo curves, alpha = {}\n{:>10} {:>12} {:>12} {:>12}",
                format::csv_num(r.alpha),
                "s",
                "kappa(s)",
                "mu(s)",
                "eta(s)"
            );
            for (i, t) in cv.s.iter().enumerate() {
                let g = |v: &Option<Vec<f64>>| {
                    let x = v
                        .as_ref()
                        .map(|x| format::num(x[i], 7))
                        .unwrap_or_else(|| NOT_REQUESTED.into());
                    format!("{x:>12}")
                };
                let _ = writeln!(
                    s,
                    "{:>10} {} {} {}",
                    format::num(*t, 5),
                    g(&cv.kappa),
                    g(&cv.mu),
                    g(&cv.eta)
                );
            }
        }
    }
    s.trim_end().to_string()
}

/// The inelastic Maxwell model's closed forms (docs/theory.md section 13) under the table.
fn maxwell_table(s: &mut String, rows: &[TransportRow]) {
    use std::fmt::Write;
    let f = |x: Option<f64>| match x {
        Some(x) => format!("{:>13}", format::num(x, 10)),
        None => format!("{:>13}", NO_VALUE),
    };
    let _ = writeln!(
        s,
        "\n# inelastic Maxwell model, exact closed forms (docs/theory.md section 13): the values above must equal them\n{:>6} {:>13} {:>13} {:>13} {:>13} {:>13}",
        "alpha", "kappa*", "mu*", "eta*", "zeta0", "a2"
    );
    for r in rows {
        if let Some(m) = &r.maxwell {
            let _ = writeln!(
                s,
                "{:>6} {} {} {} {} {}",
                format::csv_num(r.alpha),
                f(m.kappa_star),
                f(m.mu_star),
                f(Some(m.eta_star)),
                f(Some(m.zeta0)),
                f(Some(m.a2))
            );
            if let Some(why) = &m.no_value_reason {
                let _ = writeln!(s, "#   alpha = {}: {why}", format::csv_num(r.alpha));
            }
        }
    }
}
