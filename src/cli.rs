//! Command-line front end shared by the `sonine` and `spectrum` binaries (kept thin: parsing,
//! calling the library, formatting). Every failure is one line on stderr and exit status 2.

use crate::collision::{assemble, gauss::GaussEngine, AssemblyRequest, CollisionEngine};
use crate::error::{Result, SonineError};
use crate::hcs::ReferenceState;
use crate::spectrum::{self, HydroMode};
use clap::{Args, Parser, Subcommand};
use serde::Serialize;

/// Top-level CLI of `sonine`.
#[derive(Parser, Debug)]
#[command(
    name = "sonine",
    version,
    about = "Linearized inelastic Boltzmann equation around the HCS: spectrum and transport coefficients"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Eigenvalues (and optionally eigenvectors, matrices) of the Galerkin blocks.
    Spectrum(SpectrumArgs),
    /// Transport coefficients kappa*, mu*, eta* from the full operator, next to every closed-form approximation.
    Transport(TransportArgs),
    /// Convergence study in the basis size N (and scale theta) with verdicts per quantity.
    Converge(ConvergeArgs),
    /// Run time against error: Gauss and Monte Carlo engines against a high-accuracy Gauss reference.
    BenchAccuracy(BenchAccuracyArgs),
    /// Self-consistent homogeneous cooling state in K Sonine terms, with the convergence-in-K table.
    Hcs(HcsArgs),
}

/// Arguments of `hcs`.
#[derive(Args, Debug, Clone)]
pub struct HcsArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value_t = 3)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = 0.9, allow_negative_numbers = true)]
    alpha: f64,
    /// Number of Sonine terms K (a_2..a_K).
    #[arg(long, default_value_t = 6)]
    terms: usize,
    /// Scale theta of the expansion.
    #[arg(long, default_value_t = 1.0)]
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
    by_terms: Vec<crate::hcs::HcsRow>,
    verdict: crate::hcs::HcsVerdict,
}

#[derive(Serialize)]
struct FirstSonineOut {
    a2: f64,
    zeta0: f64,
}

fn run_hcs(a: &HcsArgs) -> Result<String> {
    let st = crate::hcs::study(a.dim, a.alpha, a.terms, a.theta)?;
    let fs = FirstSonineOut {
        a2: crate::hcs::a2_first_sonine(a.dim, a.alpha)?,
        zeta0: crate::hcs::zeta0_first_sonine(a.dim, a.alpha)?,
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
        return serde_json::to_string_pretty(&out)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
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
        "# first Sonine (2.6)-(2.7): a2 = {:.8}, zeta0 = {:.8}",
        out.first_sonine.a2, out.first_sonine.zeta0
    );
    match (&out.a, out.zeta0, out.residual) {
        (Some(av), Some(z), Some(r)) => {
            for (i, x) in av.iter().enumerate() {
                let _ = writeln!(s, "a_{:<2} = {:>14.8e}", i + 2, x);
            }
            let _ = writeln!(s, "zeta0 = {z:.10}\nresidual = {r:.3e}");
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
        let f = |x: Option<f64>| {
            x.map(|v| format!("{v:>14.8}"))
                .unwrap_or_else(|| format!("{:>14}", "-"))
        };
        let res = r
            .residual
            .map(|v| format!("{v:>10.2e}"))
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
    let _ = writeln!(
        s,
        "\nverdict: {} ({})",
        out.verdict.status, out.verdict.reason
    );
    Ok(s)
}

/// Options shared by the physics subcommands.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Spatial dimension (2 = disks, 3 = spheres).
    #[arg(long, default_value_t = 3)]
    pub dim: usize,
    /// Basis scale theta (trial Gaussian exp(-c^2/theta)).
    #[arg(long, default_value_t = 1.0)]
    pub theta: f64,
    /// Reference state: `sonine1` (the seed's first-Sonine chi) or `hcs:K` (self-consistent HCS with K Sonine terms).
    #[arg(long, default_value = "sonine1")]
    pub reference: String,
    /// Machine-readable JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// No progress output on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Collision engine selection.
    #[command(flatten)]
    pub engine: EngineArgs,
}

/// Collision-integral engine selection.
#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Collision engine: `gauss` (exact quadrature) or `montecarlo`.
    #[arg(long, default_value = "gauss")]
    pub engine: String,
    /// Monte Carlo: samples per block (over all batches).
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Monte Carlo: random seed (same seed, same numbers).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Monte Carlo: independent batches for the transport error bars.
    #[arg(long, default_value_t = 8)]
    pub batches: usize,
}

impl EngineArgs {
    fn is_mc(&self) -> Result<bool> {
        match self.engine.as_str() {
            "gauss" => Ok(false),
            "montecarlo" => {
                if self.samples < 2 || self.batches < 2 {
                    return Err(SonineError::InvalidParameter(
                        "--samples and --batches must be at least 2".into(),
                    ));
                }
                Ok(true)
            }
            e => Err(SonineError::InvalidParameter(format!(
                "unknown engine `{e}` (use gauss or montecarlo)"
            ))),
        }
    }

    /// The engine for batch b (Monte Carlo: samples/batches each, seed derived from --seed and b);
    /// `whole` uses all samples in one engine.
    fn make(&self, b: usize, whole: bool) -> Result<Box<dyn CollisionEngine>> {
        Ok(if self.is_mc()? {
            let samples = if whole {
                self.samples
            } else {
                (self.samples / self.batches as u64).max(2)
            };
            Box::new(crate::collision::montecarlo::MonteCarloEngine {
                samples,
                seed: self.seed.wrapping_mul(1_000_003).wrapping_add(b as u64),
            })
        } else {
            Box::new(GaussEngine::default())
        })
    }
}

/// Arguments of `spectrum`.
#[derive(Args, Debug, Clone)]
pub struct SpectrumArgs {
    #[command(flatten)]
    common: Common,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    alpha: f64,
    /// Radial functions per block (n = 0..N-1).
    #[arg(long, default_value_t = 6)]
    basis: usize,
    /// Blocks (angular momenta) to compute, comma separated.
    #[arg(long, default_value = "0,1,2", value_delimiter = ',')]
    blocks: Vec<usize>,
    /// Also output left and right eigenvectors.
    #[arg(long)]
    vectors: bool,
    /// Also output the block matrices Lambda^(l).
    #[arg(long)]
    matrix: bool,
    /// Skip condition numbers (then no eigenvectors are computed at all).
    #[arg(long)]
    no_condition: bool,
}

/// Parse `sonine1` / `hcs:K` into a reference state.
pub fn parse_reference(spec: &str, d: usize, alpha: f64) -> Result<ReferenceState> {
    let s = spec.trim();
    if s == "sonine1" {
        return ReferenceState::first_sonine(d, alpha);
    }
    if let Some(k) = s.strip_prefix("hcs:") {
        let k: usize = k.parse().map_err(|_| {
            SonineError::InvalidParameter(format!("reference `{s}`: K must be an integer"))
        })?;
        return crate::hcs::self_consistent_reference(d, alpha, k, 1.0);
    }
    Err(SonineError::InvalidParameter(format!(
        "unknown reference `{s}` (use sonine1 or hcs:K)"
    )))
}

#[derive(Serialize)]
struct BlockOut {
    l: usize,
    eigenvalues: Vec<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    condition: Option<Vec<f64>>,
    hydrodynamic: Vec<HydroMode>,
    #[serde(skip_serializing_if = "Option::is_none")]
    right_eigenvectors: Option<Vec<Vec<[f64; 2]>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    left_eigenvectors: Option<Vec<Vec<[f64; 2]>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    matrix: Option<Vec<Vec<f64>>>,
    quadrature: Option<crate::collision::QuadratureOrders>,
}

#[derive(Serialize)]
struct SpectrumOut {
    dim: usize,
    alpha: f64,
    basis: usize,
    theta: f64,
    reference: String,
    a: Vec<f64>,
    zeta0: f64,
    engine: String,
    blocks: Vec<BlockOut>,
}

fn columns(m: &faer::Mat<faer::c64>) -> Vec<Vec<[f64; 2]>> {
    (0..m.ncols())
        .map(|j| {
            (0..m.nrows())
                .map(|i| [m[(i, j)].re, m[(i, j)].im])
                .collect()
        })
        .collect()
}

fn run_spectrum(a: &SpectrumArgs, engine: &dyn CollisionEngine) -> Result<String> {
    let c = &a.common;
    let reference = parse_reference(&c.reference, c.dim, a.alpha)?;
    let req = AssemblyRequest {
        d: c.dim,
        alpha: a.alpha,
        reference: reference.clone(),
        blocks: a.blocks.clone(),
        basis: a.basis,
        theta: c.theta,
    };
    req.validate()?;
    let asm = assemble(&req, engine)?;
    let mut out = Vec::new();
    for b in &asm.blocks {
        let want_vec = a.vectors || !a.no_condition;
        let (values, eig) = if want_vec {
            let e = spectrum::eigen(&b.lambda)?;
            (e.values.clone(), Some(e))
        } else {
            (spectrum::eigenvalues(&b.lambda)?, None)
        };
        out.push(BlockOut {
            l: b.l,
            eigenvalues: values.iter().map(|v| [v.re, v.im]).collect(),
            condition: eig.as_ref().and_then(|e| e.condition.clone()),
            hydrodynamic: spectrum::hydrodynamic_modes(b.l, &values, asm.zeta0),
            right_eigenvectors: if a.vectors {
                eig.as_ref().and_then(|e| e.right.as_ref().map(columns))
            } else {
                None
            },
            left_eigenvectors: if a.vectors {
                eig.as_ref().and_then(|e| e.left.as_ref().map(columns))
            } else {
                None
            },
            matrix: a.matrix.then(|| {
                (0..b.lambda.nrows())
                    .map(|i| (0..b.lambda.ncols()).map(|j| b.lambda[(i, j)]).collect())
                    .collect()
            }),
            quadrature: b.orders,
        });
    }
    let report = SpectrumOut {
        dim: c.dim,
        alpha: a.alpha,
        basis: a.basis,
        theta: c.theta,
        reference: c.reference.clone(),
        a: reference.a.clone(),
        zeta0: asm.zeta0,
        engine: engine.name().to_string(),
        blocks: out,
    };
    if c.json {
        return serde_json::to_string_pretty(&report)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    Ok(spectrum_table(&report))
}

fn spectrum_table(r: &SpectrumOut) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# d = {}, alpha = {}, N = {}, theta = {}, reference = {} (a = {:?}), zeta0 = {:.10}, engine = {}",
        r.dim, r.alpha, r.basis, r.theta, r.reference, r.a, r.zeta0, r.engine
    );
    for b in &r.blocks {
        let _ = writeln!(s, "\n## block l = {}", b.l);
        let _ = writeln!(
            s,
            "{:>4}  {:>22}  {:>14}  {:>12}  mode",
            "i", "Re lambda", "Im lambda", "condition"
        );
        for (i, v) in b.eigenvalues.iter().enumerate() {
            let cond = b
                .condition
                .as_ref()
                .map(|c| format!("{:12.4e}", c[i]))
                .unwrap_or_else(|| format!("{:>12}", "-"));
            let mode = b
                .hydrodynamic
                .iter()
                .find(|h| h.index == i)
                .map(|h| {
                    format!(
                        "{} (expected {:.10}, deviation {:.3e}){}",
                        h.mode,
                        h.expected,
                        h.deviation,
                        if h.suspect {
                            " SUSPECT: far from the exact value"
                        } else {
                            ""
                        }
                    )
                })
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "{i:>4}  {:>22.15e}  {:>14.6e}  {cond}  {mode}",
                v[0], v[1]
            );
        }
        if let Some(m) = &b.matrix {
            let _ = writeln!(s, "Lambda^({}):", b.l);
            for row in m {
                let line: Vec<String> = row.iter().map(|x| format!("{x:>12.5e}")).collect();
                let _ = writeln!(s, "  {}", line.join(" "));
            }
        }
    }
    s
}

/// Print the error as one line and return exit status 2.
fn fail(e: impl std::fmt::Display) -> i32 {
    let msg = e.to_string();
    eprintln!("error: {}", msg.lines().next().unwrap_or("unknown error"));
    2
}

fn parse_or_exit<T: Parser>(
    args: impl IntoIterator<Item = std::ffi::OsString>,
) -> std::result::Result<T, i32> {
    match T::try_parse_from(args) {
        Ok(c) => Ok(c),
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                let _ = e.print();
                Err(0)
            }
            _ => Err(fail(e.to_string().trim_start_matches("error: "))),
        },
    }
}

fn emit(r: Result<String>) -> i32 {
    use std::io::Write;
    match r {
        Ok(s) => {
            // a closed pipe (`sonine ... | head`) is not an error worth a panic
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{s}").and_then(|_| out.flush());
            0
        }
        Err(e) => fail(e),
    }
}

/// Entry point of the `sonine` binary; returns the process exit status.
pub fn main_sonine(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli: Cli = match parse_or_exit(args) {
        Ok(c) => c,
        Err(code) => return code,
    };
    faer::set_global_parallelism(faer::Par::Seq);
    match cli.command {
        Command::Spectrum(a) => emit(
            a.common
                .engine
                .make(0, true)
                .and_then(|e| run_spectrum(&a, e.as_ref())),
        ),
        Command::Hcs(a) => emit(run_hcs(&a)),
        Command::Transport(a) => emit(run_transport(&a)),
        Command::Converge(a) => emit(
            a.engine
                .make(0, true)
                .and_then(|e| run_converge(&a, e.as_ref())),
        ),
        Command::BenchAccuracy(a) => emit(run_bench_accuracy(&a)),
    }
}

/// Standalone `spectrum` binary: same arguments as `sonine spectrum`.
#[derive(Parser, Debug)]
#[command(
    name = "spectrum",
    version,
    about = "Eigenvalues of the Galerkin blocks of the linearized HCS operator"
)]
struct SpectrumCli {
    #[command(flatten)]
    args: SpectrumArgs,
}

/// Entry point of the `spectrum` binary; returns the process exit status.
pub fn main_spectrum(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli: SpectrumCli = match parse_or_exit(args) {
        Ok(c) => c,
        Err(code) => return code,
    };
    faer::set_global_parallelism(faer::Par::Seq);
    emit(
        cli.args
            .common
            .engine
            .make(0, true)
            .and_then(|e| run_spectrum(&cli.args, e.as_ref())),
    )
}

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

/// Parse an alpha specification: `0.8`, `0.5,0.7,0.9` or `0.1:1.0:0.05` (stop included).
pub fn parse_alphas(s: &str) -> Result<Vec<f64>> {
    let bad = || SonineError::InvalidParameter(format!("cannot parse alpha `{s}`"));
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    let v: Vec<f64> = if s.contains(':') {
        let p: Vec<&str> = s.split(':').collect();
        if p.len() != 3 {
            return Err(bad());
        }
        let (a, b, h) = (num(p[0])?, num(p[1])?, num(p[2])?);
        let ok = h > 0.0 && h.is_finite() && b >= a && a.is_finite() && b.is_finite();
        if !ok {
            return Err(SonineError::InvalidParameter(format!(
                "alpha range `{s}` needs start <= stop and step > 0"
            )));
        }
        let n = ((b - a) / h + 1e-9).floor() as usize;
        if n > 100_000 {
            return Err(SonineError::InvalidParameter(
                "alpha range has too many points".into(),
            ));
        }
        (0..=n)
            .map(|i| a + i as f64 * h)
            .map(|x| (x * 1e12).round() / 1e12)
            .collect()
    } else {
        s.split(',').map(num).collect::<Result<_>>()?
    };
    for &a in &v {
        crate::error::check_alpha(a)?;
    }
    if v.is_empty() {
        return Err(bad());
    }
    Ok(v)
}

/// Parse `s_max:n` into a grid of n points on [0, s_max].
pub fn parse_curves(s: &str) -> Result<Vec<f64>> {
    let bad = || SonineError::InvalidParameter(format!("--curves expects s_max:n, got `{s}`"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let smax: f64 = a.trim().parse().map_err(|_| bad())?;
    let n: usize = b.trim().parse().map_err(|_| bad())?;
    if !(smax > 0.0 && smax <= 1e6 && (2..=100_000).contains(&n)) {
        return Err(SonineError::InvalidParameter(format!(
            "--curves expects s_max:n with 0 < s_max <= 1e6 and 2 <= n <= 100000, got `{s}`"
        )));
    }
    Ok((0..n).map(|i| smax * (i as f64 / (n - 1) as f64)).collect())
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
    verdict: Option<std::collections::BTreeMap<&'static str, crate::convergence::Verdict>>,
    status: &'static str,
    reason: Option<String>,
    margins: Option<crate::transport::Margins>,
    momentum_eigenvalue: Option<[f64; 2]>,
    approximations: crate::references::References,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<crate::transport::Curves>,
}

fn split(
    c: &Option<crate::transport::Coefficient>,
) -> (Option<f64>, Option<&'static str>, Option<String>) {
    use crate::transport::Coefficient;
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
    auto: &'a crate::convergence::AutoOptions,
    q: &'a crate::transport::Quantities,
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
            approximations: crate::references::all_references(c.dim, alpha)?,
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
    precomputed: Option<(ReferenceState, crate::transport::Transport)>,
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
            crate::transport::transport_batches(&refs, n, c.theta, q, c.engine.batches, &make)?;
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
        let st = crate::convergence::auto(&refs, q, auto, engine)?;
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
        None => crate::transport::transport(&refs, basis, c.theta, q, curves, engine)?,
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

fn progress(n: usize, quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet || n < 2 {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(n as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}

fn run_transport(a: &TransportArgs) -> Result<String> {
    let mc = a.common.engine.is_mc()?;
    let gauss = GaussEngine::default();
    let engine: &dyn CollisionEngine = &gauss;
    use rayon::prelude::*;
    let c = &a.common;
    crate::error::check_dim(c.dim)?;
    crate::collision::check_theta(c.theta)?;
    let alphas = parse_alphas(&a.alpha)?;
    let q = crate::transport::Quantities::parse(&a.quantities)?;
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
    if max == 0 || max > crate::collision::MAX_BASIS {
        return Err(SonineError::InvalidBasis {
            got: max,
            max: crate::collision::MAX_BASIS,
        });
    }
    for &t in &a.auto_thetas {
        crate::collision::check_theta(t)?;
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
    let auto = crate::convergence::AutoOptions {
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
        let refs: Vec<crate::hcs::ReferenceState> = alphas
            .par_iter()
            .map(|&al| parse_reference(&c.reference, c.dim, al))
            .collect::<Result<_>>()?;
        let ts = crate::transport::sweep(&refs, n, c.theta, &q, curves.as_deref(), engine)?;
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
    engine: EngineArgs,
}

/// Parse `min:max` (inclusive) for basis ranges.
pub fn parse_basis_range(s: &str) -> Result<(usize, usize)> {
    let bad = || SonineError::InvalidParameter(format!("--basis expects min:max, got `{s}`"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let lo: usize = a.trim().parse().map_err(|_| bad())?;
    let hi: usize = b.trim().parse().map_err(|_| bad())?;
    if lo == 0 || hi < lo {
        return Err(bad());
    }
    if hi > crate::collision::MAX_BASIS {
        return Err(SonineError::InvalidBasis {
            got: hi,
            max: crate::collision::MAX_BASIS,
        });
    }
    Ok((lo, hi))
}

#[derive(Serialize)]
struct ConvergeOut {
    dim: usize,
    alpha: f64,
    reference: String,
    #[serde(flatten)]
    study: crate::convergence::Study,
}

fn run_converge(a: &ConvergeArgs, engine: &dyn CollisionEngine) -> Result<String> {
    if a.engine.is_mc()? {
        return Err(SonineError::InvalidParameter(
            "converge needs exact blocks: Monte Carlo samples are shared by every N, so its error bars would miss the sampling error".into(),
        ));
    }
    let refs = parse_reference(&a.reference, a.dim, a.alpha)?;
    let q = crate::transport::Quantities::parse(&a.quantities)?;
    let basis = parse_basis_range(&a.basis)?;
    for &t in &a.theta {
        crate::collision::check_theta(t)?;
    }
    let req = crate::convergence::StudyRequest {
        reference: refs,
        quantities: q,
        basis,
        thetas: a.theta.clone(),
        time_budget_s: None,
    };
    let pb = progress(a.theta.len() * (basis.1 - basis.0 + 1), a.quiet, "converge");
    let st = crate::convergence::study(&req, engine, &|| pb.inc(1))?;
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

/// Arguments of `bench-accuracy`.
#[derive(Args, Debug, Clone)]
pub struct BenchAccuracyArgs {
    /// Dimensions.
    #[arg(long, default_value = "2,3", value_delimiter = ',')]
    dims: Vec<usize>,
    /// alpha values.
    #[arg(long, default_value = "0.9,0.6", value_delimiter = ',')]
    alphas: Vec<f64>,
    /// Gauss basis sizes.
    #[arg(long, default_value = "2,4,6,8,10,12,16", value_delimiter = ',')]
    gauss_basis: Vec<usize>,
    /// Gauss basis scales.
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    gauss_thetas: Vec<f64>,
    /// Monte Carlo basis sizes.
    #[arg(long, default_value = "4", value_delimiter = ',')]
    mc_basis: Vec<usize>,
    /// Monte Carlo sample counts per block.
    #[arg(long, default_value = "10000,100000,1000000", value_delimiter = ',')]
    samples: Vec<u64>,
    /// Monte Carlo batches.
    #[arg(long, default_value_t = 8)]
    batches: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Largest N of the reference study.
    #[arg(long, default_value_t = 20)]
    reference_max_basis: usize,
    /// Write the table as CSV to this file.
    #[arg(long)]
    csv: Option<std::path::PathBuf>,
    /// JSON output.
    #[arg(long)]
    json: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Serialize)]
struct BenchOut {
    parameters: BenchParams,
    references: Vec<crate::benchmark::AccuracyReference>,
    rows: Vec<crate::benchmark::AccuracyRow>,
}

#[derive(Serialize)]
struct BenchParams {
    dims: Vec<usize>,
    alphas: Vec<f64>,
    gauss_basis: Vec<usize>,
    gauss_thetas: Vec<f64>,
    mc_basis: Vec<usize>,
    samples: Vec<u64>,
    batches: usize,
    seed: u64,
    reference_max_basis: usize,
    reference_thetas: Vec<f64>,
    wall_time_s: f64,
}

fn run_bench_accuracy(a: &BenchAccuracyArgs) -> Result<String> {
    for &d in &a.dims {
        crate::error::check_dim(d)?;
    }
    for &al in &a.alphas {
        crate::error::check_alpha(al)?;
    }
    for &t in &a.gauss_thetas {
        crate::collision::check_theta(t)?;
    }
    for &n in a
        .gauss_basis
        .iter()
        .chain(&a.mc_basis)
        .chain(std::iter::once(&a.reference_max_basis))
    {
        if n == 0 || n > crate::collision::MAX_BASIS {
            return Err(SonineError::InvalidBasis {
                got: n,
                max: crate::collision::MAX_BASIS,
            });
        }
    }
    if a.reference_max_basis < 2 {
        return Err(SonineError::InvalidParameter(
            "--reference-max-basis must be at least 2".into(),
        ));
    }
    if a.batches < 2 || a.samples.iter().any(|&s| s < 2 * a.batches as u64) {
        return Err(SonineError::InvalidParameter(
            "need --batches >= 2 and every --samples >= 2 x batches".into(),
        ));
    }
    let opts = crate::benchmark::AccuracyOptions {
        dims: a.dims.clone(),
        alphas: a.alphas.clone(),
        gauss_basis: a.gauss_basis.clone(),
        gauss_thetas: a.gauss_thetas.clone(),
        mc_basis: a.mc_basis.clone(),
        samples: a.samples.clone(),
        batches: a.batches,
        seed: a.seed,
        reference: crate::convergence::AutoOptions {
            max_basis: a.reference_max_basis,
            ..crate::benchmark::AccuracyOptions::default().reference
        },
    };
    let n = a.dims.len()
        * a.alphas.len()
        * (a.gauss_basis.len() * a.gauss_thetas.len() + a.mc_basis.len() * a.samples.len());
    let pb = progress(n, a.quiet, "bench-accuracy");
    let t0 = std::time::Instant::now();
    let (refs, rows) = crate::benchmark::run(&opts, &|| pb.inc(1))?;
    let wall = t0.elapsed().as_secs_f64();
    pb.finish_and_clear();
    if let Some(p) = &a.csv {
        std::fs::write(p, crate::benchmark::csv(&rows)).map_err(|e| {
            SonineError::InvalidParameter(format!("cannot write {}: {e}", p.display()))
        })?;
    }
    if a.json {
        let parameters = BenchParams {
            dims: opts.dims.clone(),
            alphas: opts.alphas.clone(),
            gauss_basis: opts.gauss_basis.clone(),
            gauss_thetas: opts.gauss_thetas.clone(),
            mc_basis: opts.mc_basis.clone(),
            samples: opts.samples.clone(),
            batches: opts.batches,
            seed: opts.seed,
            reference_max_basis: opts.reference.max_basis,
            reference_thetas: opts.reference.thetas.clone(),
            wall_time_s: wall,
        };
        return serde_json::to_string_pretty(&BenchOut {
            parameters,
            references: refs,
            rows,
        })
        .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    use std::fmt::Write;
    let mut s = String::new();
    let e = |x: Option<f64>| {
        x.map(|v| format!("{v:>9.1e}"))
            .unwrap_or_else(|| format!("{:>9}", "-"))
    };
    for r in &refs {
        let _ = writeln!(
            s,
            "# reference d = {}, alpha = {}: kappa* {:?} +- {:?} ({}), mu* {:?} +- {:?} ({}), eta* {:?} +- {:?} ({})",
            r.d, r.alpha, r.values[0], r.errors[0], r.status[0], r.values[1], r.errors[1], r.status[1], r.values[2], r.errors[2], r.status[2]
        );
    }
    let _ = writeln!(
        s,
        "{:>2} {:>5} {:>10} {:>3} {:>5} {:>6} {:>9} {:>10} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9}",
        "d", "alpha", "engine", "N", "theta", "order", "samples", "time_s", "err_k", "err_mu", "err_eta", "mc-g_k", "mc-g_mu", "mc-g_eta", "est_k", "est_mu", "est_eta"
    );
    for r in &rows {
        let _ = writeln!(
            s,
            "{:>2} {:>5} {:>10} {:>3} {:>5} {:>6} {:>9} {:>10.2e} | {} {} {} | {} {} {} | {} {} {}",
            r.d,
            r.alpha,
            r.engine,
            r.n,
            r.theta,
            r.quadrature_order
                .map(|x| x.to_string())
                .unwrap_or_else(|| "-".into()),
            r.samples
                .map(|x| x.to_string())
                .unwrap_or_else(|| "-".into()),
            r.wall_time_s,
            e(r.error_vs_reference[0]),
            e(r.error_vs_reference[1]),
            e(r.error_vs_reference[2]),
            e(r.error_vs_gauss_same_n[0]),
            e(r.error_vs_gauss_same_n[1]),
            e(r.error_vs_gauss_same_n[2]),
            e(r.estimated_error[0]),
            e(r.estimated_error[1]),
            e(r.estimated_error[2]),
        );
    }
    Ok(s)
}
