//! `sonine transport`: kappa*, mu*, eta* from the full operator, each with its error bar and
//! verdict (docs/verdicts.md), next to the closed forms.

use super::common::*;
use super::format::{self, NOT_REQUESTED, NO_VALUE};
use clap::Args;
use serde::Serialize;
use sonine::collision::tabulation::{ComponentPool, TableStore};
use sonine::collision::CollisionEngine;
use sonine::convergence::{AutoOptions, Study};
use sonine::error::{Result, SonineError};
use sonine::model::reference::ReferenceState;
use sonine::reference_share::{indices, reference_set, reference_share, ReferenceShare};
use sonine::transport::{Evaluation, Quantities, Quantity, ReferenceSpec, Status, Verdict};
use sonine::verdict::Summary;
use std::collections::BTreeMap;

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
    /// With --basis auto: largest N studied [default: 16].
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
    /// Reference state: `sonine1` (the seed's first-Sonine chi) or `hcs:K` (self-consistent HCS
    /// with K Sonine terms).
    #[arg(long, default_value = "sonine1", value_parser = reference_spec)]
    reference: ReferenceSpec,
    /// With a fixed --basis N and an exact engine: finite-time Green-Kubo curves on
    /// s = 0..s_max with n points, `s_max:n`.
    #[arg(long)]
    curves: Option<String>,
    /// Skip the reference's share of the error (the spread of each coefficient over the
    /// reference states sonine1 and hcs:K for the K the HCS study trusts, at the verdict's
    /// theta and N; docs/verdicts.md). It is computed by default for exact engines.
    #[arg(long)]
    no_reference_share: bool,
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

/// `basis` in JSON: the string "auto" or the number N.
#[derive(Serialize, Clone, Copy)]
#[serde(untagged)]
enum BasisOut {
    Auto(&'static str),
    Fixed(usize),
}

/// The largest N a study reached at one theta.
#[derive(Serialize)]
struct Studied {
    theta: f64,
    max_basis: usize,
}

/// One `transport` output row (one alpha). `status` is the weakest verdict among the requested
/// quantities; `reason` joins the reasons of those not `converged`.
#[derive(Serialize)]
struct TransportRow {
    dim: usize,
    alpha: f64,
    basis: BasisOut,
    /// Basis scale; null with `--basis auto` (each verdict names the theta it used).
    theta: Option<f64>,
    reference: String,
    a2: f64,
    a: Vec<f64>,
    zeta0: f64,
    engine: &'static str,
    kappa_star: Option<f64>,
    mu_star: Option<f64>,
    eta_star: Option<f64>,
    kappa_star_err: Option<f64>,
    mu_star_err: Option<f64>,
    eta_star_err: Option<f64>,
    kappa_status: Option<Status>,
    mu_status: Option<Status>,
    eta_status: Option<Status>,
    /// The reference's share of each error (spread over the reference states; null when not
    /// computed or fewer than two states have a value), separate from the truncation bars
    /// `*_err`.
    kappa_star_ref_err: Option<f64>,
    mu_star_ref_err: Option<f64>,
    eta_star_ref_err: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reference_share: Option<BTreeMap<Quantity, ReferenceShare>>,
    /// Fixed N: the raw Galerkin value at N of each quantity, also where the verdict withholds
    /// the coefficient (null without a plateau at N and for batch estimates).
    #[serde(skip_serializing_if = "Option::is_none")]
    galerkin: Option<BTreeMap<Quantity, Option<f64>>>,
    verdict: BTreeMap<Quantity, Verdict>,
    status: Status,
    reason: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    studied: Option<Vec<Studied>>,
    margins: Option<sonine::transport::Margins>,
    momentum_eigenvalue: Option<[f64; 2]>,
    approximations: sonine::references::References,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<sonine::transport::Curves>,
}

impl TransportRow {
    fn new(
        a: &TransportArgs,
        refs: &ReferenceState,
        basis: BasisOut,
        engine: &'static str,
        verdicts: &[Verdict],
        raw: Option<Evaluation>,
    ) -> Result<Self> {
        let get = |q: Quantity| verdicts.iter().find(|v| v.quantity == q);
        let val = |q: Quantity| get(q).and_then(|v| v.value);
        let err = |q: Quantity| get(q).and_then(|v| v.error);
        let st = |q: Quantity| get(q).map(|v| v.status);
        let summary = Summary::of(verdicts.to_vec());
        let (margins, momentum_eigenvalue, curves) = match raw {
            Some(t) => (Some(t.margins), t.momentum_eigenvalue, t.curves),
            None => (None, None, None),
        };
        Ok(TransportRow {
            dim: refs.d,
            alpha: refs.alpha,
            basis,
            theta: match basis {
                BasisOut::Auto(_) => None,
                BasisOut::Fixed(_) => Some(a.theta.unwrap_or(DEFAULT_THETA)),
            },
            reference: a.reference.to_string(),
            a2: refs.a.first().copied().unwrap_or(0.0),
            a: refs.a.clone(),
            zeta0: refs.zeta0,
            engine,
            kappa_star: val(Quantity::Kappa),
            mu_star: val(Quantity::Mu),
            eta_star: val(Quantity::Eta),
            kappa_star_err: err(Quantity::Kappa),
            mu_star_err: err(Quantity::Mu),
            eta_star_err: err(Quantity::Eta),
            kappa_status: st(Quantity::Kappa),
            mu_status: st(Quantity::Mu),
            eta_status: st(Quantity::Eta),
            kappa_star_ref_err: None,
            mu_star_ref_err: None,
            eta_star_ref_err: None,
            reference_share: None,
            galerkin: matches!(basis, BasisOut::Fixed(_))
                .then(|| verdicts.iter().map(|v| (v.quantity, v.galerkin)).collect()),
            verdict: verdicts.iter().map(|v| (v.quantity, v.clone())).collect(),
            status: summary.status,
            reason: (summary.status != Status::Converged).then_some(summary.reason),
            studied: None,
            margins,
            momentum_eigenvalue,
            approximations: sonine::references::all_references(refs.d, refs.alpha)?,
            curves,
        })
    }

    /// Attach the reference's share (module [`sonine::reference_share`]).
    fn with_share(mut self, shares: Vec<ReferenceShare>) -> Self {
        let get = |q: Quantity| {
            shares
                .iter()
                .find(|s| s.quantity == q)
                .and_then(|s| s.spread)
        };
        self.kappa_star_ref_err = get(Quantity::Kappa);
        self.mu_star_ref_err = get(Quantity::Mu);
        self.eta_star_ref_err = get(Quantity::Eta);
        self.reference_share = Some(shares.into_iter().map(|s| (s.quantity, s)).collect());
        self
    }

    fn from_study(a: &TransportArgs, refs: &ReferenceState, st: Study) -> Result<Self> {
        let mut row = Self::new(
            a,
            refs,
            BasisOut::Auto("auto"),
            st.engine,
            &st.verdicts,
            None,
        )?;
        row.studied = Some(
            st.thetas
                .iter()
                .zip(&st.max_basis)
                .map(|(&theta, &max_basis)| Studied { theta, max_basis })
                .collect(),
        );
        Ok(row)
    }
}

/// Reject options the chosen route does not honour.
fn check_options(a: &TransportArgs, mc: bool) -> Result<()> {
    let bad = |m: &str| Err(SonineError::InvalidParameter(m.into()));
    match a.basis {
        BasisChoice::Auto => {
            if a.theta.is_some() {
                return bad(
                    "--theta applies to a fixed --basis N; --basis auto tries --auto-thetas",
                );
            }
            if a.curves.is_some() {
                return bad("--curves needs a fixed --basis N");
            }
            let d = AutoOptions::default();
            let (first, max) = (
                a.auto_first.unwrap_or(d.first_basis),
                a.auto_max.unwrap_or(d.max_basis),
            );
            if let Some(n) = a.auto_climb_basis {
                let top = sonine::model::basis::MAX_BASIS;
                if !(2..=top).contains(&n) {
                    return Err(SonineError::InvalidParameter(format!(
                        "--auto-climb-basis must lie in 2..={top}, got {n}"
                    )));
                }
            }
            if first > max {
                return Err(SonineError::InvalidParameter(format!(
                    "--auto-first ({first}) must not exceed --auto-max ({max})"
                )));
            }
        }
        BasisChoice::Fixed(_) => {
            if a.auto_first.is_some()
                || a.auto_max.is_some()
                || a.auto_thetas.is_some()
                || a.auto_climb.is_some()
                || a.auto_climb_basis.is_some()
            {
                return bad(
                    "--auto-first, --auto-max, --auto-thetas, --auto-climb and --auto-climb-basis apply to --basis auto",
                );
            }
            if mc && a.curves.is_some() {
                return bad("--curves needs an exact engine (batch estimates give no curves)");
            }
        }
    }
    Ok(())
}

/// With `--basis auto`, sweeps of more alphas than this share tables in beta (the Chebyshev
/// nodes of an N = 16, l = 2 table: below it, assembling each alpha directly is cheaper cold).
pub const TABLE_SWEEP_MIN: usize = 33;

/// The cache directory of the tables in beta: $SONINE_CACHE_DIR, else $XDG_CACHE_HOME/sonine,
/// else $HOME/.cache/sonine (None without any of them: memory only).
fn cache_dir() -> Option<std::path::PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(d) = var("SONINE_CACHE_DIR") {
        return Some(d.into());
    }
    if let Some(d) = var("XDG_CACHE_HOME") {
        return Some(std::path::PathBuf::from(d).join("sonine"));
    }
    var("HOME").map(|h| std::path::PathBuf::from(h).join(".cache").join("sonine"))
}

pub fn run_transport(a: &TransportArgs) -> Result<String> {
    use rayon::prelude::*;
    let mc = a.engine.monte_carlo()?;
    check_options(a, mc.is_some())?;
    let curves = a.curves.as_deref().map(parse_curves).transpose()?;
    let q = &a.quantities;
    let refs: Vec<ReferenceState> = a
        .alpha
        .par_iter()
        .map(|&al| sonine::hcs::reference_state(&a.reference, a.dim, al))
        .collect::<Result<_>>()?;
    let engine = a.engine.make(0)?;
    let rows: Vec<TransportRow> = match a.basis {
        BasisChoice::Auto => {
            let d = AutoOptions::default();
            let opts = AutoOptions {
                first_basis: a.auto_first.unwrap_or(d.first_basis),
                max_basis: a.auto_max.unwrap_or(d.max_basis),
                thetas: a.auto_thetas.clone().unwrap_or(d.thetas),
                climb: a.auto_climb.clone().map_or(d.climb, |c| c.0),
                climb_basis: a.auto_climb_basis,
            };
            let pb = progress(refs.len(), a.quiet, "transport");
            // a long sweep shares tables in beta across its alphas (route fixed by the request)
            let store = (refs.len() > TABLE_SWEEP_MIN).then(|| {
                std::sync::Arc::new(TableStore::new(if a.no_cache { None } else { cache_dir() }))
            });
            let rows = refs
                .par_iter()
                .map(|r| {
                    let (set, trusted) = if a.no_reference_share {
                        (vec![(a.reference.to_string(), r.clone())], Vec::new())
                    } else {
                        reference_set(r, &a.reference)?
                    };
                    let pool = ComponentPool::new(&indices(&set));
                    let mut pool = match &store {
                        Some(s) => pool.with_tables(s.clone()),
                        None => pool,
                    };
                    let st =
                        sonine::convergence::auto_pooled(r, q, &opts, engine.as_ref(), &mut pool)?;
                    let share = if a.no_reference_share {
                        None
                    } else {
                        Some(reference_share(
                            &set,
                            &trusted,
                            &st.verdicts,
                            &mut pool,
                            engine.as_ref(),
                        )?)
                    };
                    pb.inc(1);
                    let row = TransportRow::from_study(a, r, st)?;
                    Ok(match share {
                        Some(sh) => row.with_share(sh),
                        None => row,
                    })
                })
                .collect::<Result<_>>()?;
            pb.finish_and_clear();
            rows
        }
        BasisChoice::Fixed(n) if mc.is_some() => {
            let m = mc.expect("checked by the guard");
            let theta = a.theta.unwrap_or(DEFAULT_THETA);
            let make = |b: usize| -> Box<dyn CollisionEngine> { Box::new(m.batch(b)) };
            let pb = progress(refs.len(), a.quiet, "transport");
            let rows = refs
                .par_iter()
                .map(|r| {
                    let est =
                        sonine::transport::transport_batches(r, n, theta, q, m.batches, &make)?;
                    pb.inc(1);
                    TransportRow::new(a, r, BasisOut::Fixed(n), engine.name(), &est.verdicts, None)
                })
                .collect::<Result<_>>()?;
            pb.finish_and_clear();
            rows
        }
        BasisChoice::Fixed(n) => {
            let theta = a.theta.unwrap_or(DEFAULT_THETA);
            // tabulated in beta when that is cheaper (transport::sweep)
            let ts =
                sonine::transport::sweep(&refs, n, theta, q, curves.as_deref(), engine.as_ref())?;
            refs.iter()
                .zip(ts)
                .collect::<Vec<_>>()
                .into_par_iter()
                .map(|(r, t)| {
                    let share = if a.no_reference_share {
                        None
                    } else {
                        let (set, trusted) = reference_set(r, &a.reference)?;
                        let mut pool = ComponentPool::new(&indices(&set));
                        Some(reference_share(
                            &set,
                            &trusted,
                            &t.verdicts,
                            &mut pool,
                            engine.as_ref(),
                        )?)
                    };
                    let row = TransportRow::new(
                        a,
                        r,
                        BasisOut::Fixed(n),
                        engine.name(),
                        &t.verdicts,
                        Some(t.raw),
                    )?;
                    Ok(match share {
                        Some(sh) => row.with_share(sh),
                        None => row,
                    })
                })
                .collect::<Result<_>>()?
        }
    };
    if a.json {
        return to_json(&rows);
    }
    if a.csv {
        return transport_csv(&rows);
    }
    Ok(transport_table(a, &rows))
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
    let theta = |r: &TransportRow, q: Quantity| o(r.verdict.get(&q).and_then(|v| v.theta));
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

fn cell(v: Option<&Verdict>) -> String {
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

/// Where the value of a cell came from: theta, window of N and the estimate (`tail`: end window
/// with the geometric tail, `window`: inner window widened to later values).
fn source(v: Option<&Verdict>) -> String {
    let s = match v {
        Some(Verdict {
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
        "# d = {}, reference = {}, engine = {engine}, N = {basis}",
        a.dim, a.reference
    );
    let _ = writeln!(
        s,
        "# full operator: value +- error bar and verdict C converged, E extrapolated, A asymptotic,\n\
         # S statistical, U unconverged; {NO_VALUE} = no value (P no plateau, B broken down); {NOT_REQUESTED} = not requested;\n\
         # C: relative error bar <= {}, E, A: <= {}; second line: theta and N window of each value\n\
         # (tail = end window + geometric tail, window = inner window widened to later values,\n\
         # geom/alg = limit of a geometric/algebraic tail fitted to the last changes);\n\
         # third line: the reference's share, spread over sonine1 and hcs:K (K trusted by the HCS\n\
         # study) at that theta and N, a separate error part (not in the bar)",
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
            cell(r.verdict.get(&Quantity::Kappa)),
            cell(r.verdict.get(&Quantity::Mu)),
            cell(r.verdict.get(&Quantity::Eta)),
        );
        let src = [Quantity::Kappa, Quantity::Mu, Quantity::Eta].map(|q| source(r.verdict.get(&q)));
        let _ = writeln!(s, "{:17}{}  {}  {}", "", src[0], src[1], src[2].trim_end());
        if let Some(sh) = &r.reference_share {
            let part = [Quantity::Kappa, Quantity::Mu, Quantity::Eta].map(|q| {
                let t = match sh.get(&q).map(|x| x.spread) {
                    Some(Some(x)) => format!("ref +- {}", format::num(x, 2)),
                    Some(None) => "ref: one state".to_string(),
                    None => String::new(),
                };
                format!("{t:<w$}", w = CELL + 2)
            });
            let line = format!("{:17}{}  {}  {}", "", part[0], part[1], part[2]);
            let _ = writeln!(s, "{}", line.trim_end());
        }
    }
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
    let notes: Vec<String> = rows
        .iter()
        .flat_map(|r| {
            r.verdict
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
