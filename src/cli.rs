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
    let mut blocks = a.blocks.clone();
    blocks.dedup();
    let req = AssemblyRequest {
        d: c.dim,
        alpha: a.alpha,
        reference: reference.clone(),
        blocks,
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
                        "{} (expected {:.10}, deviation {:.3e})",
                        h.mode, h.expected, h.deviation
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
    match r {
        Ok(s) => {
            println!("{s}");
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
        Command::Spectrum(a) => emit(run_spectrum(&a, &GaussEngine::default())),
        Command::Hcs(a) => emit(run_hcs(&a)),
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
    emit(run_spectrum(&cli.args, &GaussEngine::default()))
}
