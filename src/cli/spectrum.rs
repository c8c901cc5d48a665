//! `sonine spectrum` / `spectrum`: eigenvalues, eigenvectors and matrices of the Galerkin blocks.
//!
//! With the exact Gauss engine the eigenvalues are exact to rounding. With `--engine montecarlo`
//! the samples are split into `--batches` independent batches and every eigenvalue carries one
//! standard error of the batch mean, s_B/sqrt(B), whose coverage is Student's t with B - 1
//! degrees of freedom ([`sonine::spectrum::batch_eigenvalues`]); the reported
//! eigenvalues, vectors and matrices are those of the batch-mean block.

use super::common::{
    progress, to_csv, EngineArgs, MonteCarloSettings, DEFAULT_ALPHA, DEFAULT_THETA,
};
use super::format::{csv_num, csv_opt, num, with_err, NOT_REQUESTED};
use clap::Args;
use serde::Serialize;
use sonine::collision::gauss::GaussEngine;
use sonine::collision::{assemble, Assembly, AssemblyRequest, CollisionEngine, QuadratureOrders};
use sonine::error::{Result, SonineError};
use sonine::spectrum::{self, HydroMode};

/// Arguments of `spectrum`.
#[derive(Args, Debug, Clone)]
pub struct SpectrumArgs {
    /// Spatial dimension (2 = disks, 3 = spheres).
    #[arg(long, default_value_t = 3)]
    pub dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = DEFAULT_ALPHA)]
    pub alpha: f64,
    /// Radial functions per block (n = 0..N-1).
    #[arg(long, default_value_t = 6)]
    pub basis: usize,
    /// Basis scale theta (trial Gaussian exp(-c^2/theta)).
    #[arg(long, default_value_t = DEFAULT_THETA)]
    pub theta: f64,
    /// Reference state: `sonine1` (the seed's first-Sonine chi) or `hcs:K` (self-consistent HCS with K Sonine terms).
    #[arg(long, default_value = "sonine1")]
    pub reference: String,
    /// Collision model: `hard-spheres` or `maxwell` (the inelastic Maxwell model, linearised
    /// around its exact a2 and zeta0; its blocks are lower triangular, docs/theory.md section 13).
    #[arg(long, default_value = "hard-spheres", value_parser = super::common::kernel)]
    pub model: sonine::collision::Kernel,
    /// Blocks (angular momenta) to compute, comma separated.
    #[arg(long, default_value = "0,1,2", value_delimiter = ',')]
    pub blocks: Vec<usize>,
    /// Also output left and right eigenvectors (unit norm, largest component real positive; the
    /// table omits imaginary parts below 1e-12).
    #[arg(long)]
    pub vectors: bool,
    /// Also output the block matrices Lambda^(l) (Monte Carlo: with their element errors).
    #[arg(long)]
    pub matrix: bool,
    /// Skip condition numbers (then no eigenvectors are computed at all).
    #[arg(long, conflicts_with = "vectors")]
    pub no_condition: bool,
    /// Wavenumber k (units 1/l): eigenvalues of Lambda - i k c_z in the longitudinal (m = 0)
    /// and shear (m = 1) sectors built from the blocks 0..L given by --blocks (which must be
    /// 0, 1, ..., L), instead of the separate blocks (exact Gauss engine only).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "matrix")]
    pub k: Option<f64>,
    /// Machine-readable JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// CSV on stdout instead of a table: one line per eigenvalue (block or sector, index, real
    /// and imaginary parts with their Monte Carlo errors, condition number, mode name).
    #[arg(long, conflicts_with_all = ["json", "vectors", "matrix"])]
    pub csv: bool,
    /// No progress output on stderr (Monte Carlo batches).
    #[arg(long)]
    pub quiet: bool,
    /// Collision engine (Monte Carlo: eigenvalues with batch error bars).
    #[command(flatten)]
    pub engine: EngineArgs,
}

#[derive(Serialize)]
struct BlockOut {
    l: usize,
    /// With --k: the sector (l runs from `l` to L) and the wavenumber.
    #[serde(skip_serializing_if = "Option::is_none")]
    sector: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    k: Option<f64>,
    /// With --k: the hydrodynamic branches followed continuously from k = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    branches: Option<Vec<BranchOut>>,
    eigenvalues: Vec<[f64; 2]>,
    /// Standard errors [re, im] of the eigenvalues from the batches (Monte Carlo only).
    #[serde(skip_serializing_if = "Option::is_none")]
    eigenvalues_err: Option<Vec<[f64; 2]>>,
    /// First-order estimate of |delta lambda| from the element errors (Monte Carlo only; a
    /// cross-check that neglects the correlations between elements).
    #[serde(skip_serializing_if = "Option::is_none")]
    eigenvalues_err_first_order: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    condition: Option<Vec<f64>>,
    hydrodynamic: Vec<HydroMode>,
    #[serde(skip_serializing_if = "Option::is_none")]
    right_eigenvectors: Option<Vec<Vec<[f64; 2]>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    left_eigenvectors: Option<Vec<Vec<[f64; 2]>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    matrix: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    matrix_err: Option<Vec<Vec<f64>>>,
    quadrature: Option<QuadratureOrders>,
}

/// A hydrodynamic branch of Lambda - i k c_z at the requested k.
#[derive(Serialize)]
struct BranchOut {
    /// Branch name (density, temperature, momentum, shear, sound+, sound-).
    name: &'static str,
    /// Its eigenvalue at k = 0 (null for sound modes born at an exceptional point).
    expected: Option<f64>,
    /// The followed eigenvalue [re, im] at k.
    found: [f64; 2],
    /// Position in the sorted eigenvalue list.
    index: usize,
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
    #[serde(skip_serializing_if = "Option::is_none")]
    monte_carlo: Option<MonteCarloSettings>,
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

fn rows(m: &faer::Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Run `spectrum` and return its output (table or JSON).
pub fn run_spectrum(a: &SpectrumArgs) -> Result<String> {
    let mc = a.engine.monte_carlo()?;
    let reference = super::common::model_reference(a.model, &a.reference, a.dim, a.alpha)?;
    let interaction = a.model.interaction(a.dim)?;
    let req = AssemblyRequest {
        d: a.dim,
        alpha: a.alpha,
        reference: reference.clone(),
        blocks: a.blocks.clone(),
        basis: a.basis,
        theta: a.theta,
    };
    req.validate()?;
    if let Some(k) = a.k {
        sonine::modes::check_k(k)?;
        if mc.is_some() {
            return Err(SonineError::InvalidParameter(
                "--k needs the exact Gauss engine (finite-k branches of noisy blocks carry no error bars)".into(),
            ));
        }
        let lmax = a.blocks.iter().copied().max().unwrap_or(0);
        let mut want: Vec<usize> = a.blocks.clone();
        want.sort_unstable();
        want.dedup();
        if lmax < 1 || want != (0..=lmax).collect::<Vec<_>>() {
            return Err(SonineError::InvalidParameter(
                "--k needs --blocks 0,1,...,L with L >= 1 (c_z couples l to l +- 1)".into(),
            ));
        }
    }
    // the assembly (batch mean for Monte Carlo) and, per block, eigenvalue errors and modes
    let (asm, stats, engine_name): (Assembly, Option<Vec<_>>, &str) = match &mc {
        None => {
            let engine = GaussEngine::with_interaction(interaction);
            (assemble(&req, &engine)?, None, engine.name())
        }
        Some(m) => {
            let pb = progress(m.batches, a.quiet, "spectrum (Monte Carlo batches)");
            let make = |b: usize| -> Box<dyn CollisionEngine> {
                Box::new(m.batch(b).with_interaction(interaction))
            };
            let bs =
                spectrum::batch_eigenvalues_with_progress(&req, m.batches, &make, &|| pb.inc(1))?;
            pb.finish_and_clear();
            let name = bs.assembly.engine;
            (bs.assembly, Some(bs.blocks), name)
        }
    };
    let mut out = Vec::new();
    if let Some(k) = a.k {
        out = finite_k_sectors(a, &asm, k)?;
    }
    for (k, b) in asm.blocks.iter().enumerate().filter(|_| a.k.is_none()) {
        let want_vec = a.vectors || !a.no_condition;
        let eig = if want_vec {
            Some(spectrum::eigen(&b.lambda)?)
        } else {
            None
        };
        let (values, errors, hydrodynamic) = match &stats {
            Some(s) => (
                s[k].values.clone(),
                Some(s[k].errors.clone()),
                s[k].hydrodynamic.clone(),
            ),
            None => {
                let v = match &eig {
                    Some(e) => e.values.clone(),
                    None => spectrum::eigenvalues(&b.lambda)?,
                };
                let h = spectrum::hydrodynamic_modes(b.l, &v, asm.zeta0);
                (v, None, h)
            }
        };
        let first_order = match (&eig, &b.lambda_err) {
            (Some(e), Some(err)) => Some(spectrum::first_order_errors(e, err)?),
            _ => None,
        };
        out.push(BlockOut {
            l: b.l,
            sector: None,
            k: None,
            branches: None,
            eigenvalues: values.iter().map(|v| [v.re, v.im]).collect(),
            eigenvalues_err: errors,
            eigenvalues_err_first_order: first_order,
            condition: eig.as_ref().and_then(|e| e.condition.clone()),
            hydrodynamic,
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
            matrix: a.matrix.then(|| rows(&b.lambda)),
            matrix_err: if a.matrix {
                b.lambda_err.as_ref().map(rows)
            } else {
                None
            },
            quadrature: b.orders,
        });
    }
    let report = SpectrumOut {
        dim: a.dim,
        alpha: a.alpha,
        basis: a.basis,
        theta: a.theta,
        reference: super::common::reference_label(a.model, &a.reference),
        a: reference.a.clone(),
        zeta0: asm.zeta0,
        engine: engine_name.to_string(),
        monte_carlo: mc,
        blocks: out,
    };
    if a.json {
        return serde_json::to_string_pretty(&report)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    if a.csv {
        return spectrum_csv(&report);
    }
    Ok(spectrum_table(&report))
}

/// Eigenvalues of Lambda - i k c_z per sector, with the hydrodynamic branches followed from
/// k = 0 marked.
fn finite_k_sectors(a: &SpectrumArgs, asm: &Assembly, k: f64) -> Result<Vec<BlockOut>> {
    use sonine::modes::{
        eigen::eigen_complex, expand, follow, FollowOptions, ModeOperator, Sector,
    };
    let lmax = asm.blocks.iter().map(|b| b.l).max().unwrap_or(0);
    let mut out = Vec::new();
    for sector in [Sector::Longitudinal, Sector::Shear] {
        if lmax < sector.m() + 1 {
            continue;
        }
        let op = ModeOperator::new(asm, sector, lmax)?;
        let h = op.matrix(k)?;
        let e = eigen_complex(&h)?;
        let n = e.values.len();
        let idx = spectrum::order(&e.values);
        let values: Vec<faer::c64> = idx.iter().map(|&i| e.values[i]).collect();
        let cond: Vec<f64> = idx
            .iter()
            .map(|&i| {
                let d: faer::c64 = (0..n)
                    .map(|r| e.left[(r, i)].conj() * e.right[(r, i)])
                    .sum();
                1.0 / d.norm()
            })
            .collect();
        let p = op.pencil();
        let ex = expand(&p, &op.start_modes()?)?;
        let f = follow(&p, &ex, &[k], &FollowOptions::default(), None)?;
        let mut branches = Vec::new();
        for b in &f.branches {
            let Some(v) = b.values[0] else { continue };
            let start = ex.iter().find(|e| e.name == b.name).map(|e| e.lambda0.re);
            let (i, _) = values
                .iter()
                .enumerate()
                .map(|(i, w)| (i, (w - v).norm()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            branches.push(BranchOut {
                name: b.name.name(),
                expected: start.filter(|x| x.is_finite()),
                found: [v.re, v.im],
                index: i,
            });
        }
        let vecs = |m: &faer::Mat<faer::c64>| -> Vec<Vec<[f64; 2]>> {
            idx.iter()
                .map(|&j| (0..n).map(|i| [m[(i, j)].re, m[(i, j)].im]).collect())
                .collect()
        };
        out.push(BlockOut {
            l: sector.m(),
            sector: Some(sector.name()),
            k: Some(k),
            branches: Some(branches),
            eigenvalues: values.iter().map(|v| [v.re, v.im]).collect(),
            eigenvalues_err: None,
            eigenvalues_err_first_order: None,
            condition: (!a.no_condition).then_some(cond),
            hydrodynamic: Vec::new(),
            right_eigenvectors: a.vectors.then(|| vecs(&e.right)),
            left_eigenvectors: a.vectors.then(|| vecs(&e.left)),
            matrix: None,
            matrix_err: None,
            quadrature: None,
        });
    }
    Ok(out)
}

/// The name of eigenvalue i of a block: its hydrodynamic mode, or with --k its followed branch.
fn mode_name(b: &BlockOut, i: usize) -> &str {
    b.hydrodynamic
        .iter()
        .find(|h| h.index == i)
        .map(|h| h.mode.as_str())
        .or_else(|| {
            b.branches
                .iter()
                .flatten()
                .find(|h| h.index == i)
                .map(|h| h.name)
        })
        .unwrap_or("")
}

/// `--csv`: one line per eigenvalue; `sector` and `k` are empty without --k, the errors empty
/// for the exact engine, `condition` empty with --no-condition.
fn spectrum_csv(r: &SpectrumOut) -> Result<String> {
    let header = [
        "dim",
        "alpha",
        "basis",
        "theta",
        "reference",
        "engine",
        "l",
        "sector",
        "k",
        "i",
        "re",
        "im",
        "re_err",
        "im_err",
        "condition",
        "mode",
    ];
    let (n, o) = (csv_num, csv_opt);
    let mut records = Vec::new();
    for b in &r.blocks {
        for (i, v) in b.eigenvalues.iter().enumerate() {
            let e = b.eigenvalues_err.as_ref().map(|e| e[i]);
            records.push(vec![
                r.dim.to_string(),
                n(r.alpha),
                r.basis.to_string(),
                n(r.theta),
                r.reference.clone(),
                r.engine.clone(),
                b.l.to_string(),
                b.sector.unwrap_or("").to_string(),
                o(b.k),
                i.to_string(),
                n(v[0]),
                n(v[1]),
                o(e.map(|e| e[0])),
                o(e.map(|e| e[1])),
                o(b.condition.as_ref().map(|c| c[i])),
                mode_name(b, i).to_string(),
            ]);
        }
    }
    to_csv(&header, &records)
}

/// Widest line of the human output.
const WIDTH: usize = 100;

/// An eigenvalue part or matrix element for people: 10 significant digits (the Gauss values are
/// exact to rounding), 3 for magnitudes below 1e-3 and 2 below 1e-12 (rounding-level zeros
/// print as `1.3e-17`).
fn value(x: f64) -> String {
    let ax = x.abs();
    if ax < 1e-12 {
        num(x, 2)
    } else if ax < 1e-3 {
        num(x, 3)
    } else {
        num(x, 10)
    }
}

/// A value with its error bar when there is one (and it is not zero). Errors at the rounding
/// level (below 1e-10, as for the conserved modes) do not round the value away.
fn value_err(x: f64, err: Option<f64>) -> String {
    match err {
        Some(e) if e > 0.0 && e < 1e-10 => format!("{} +- {}", value(x), num(e, 2)),
        Some(e) if e > 0.0 => with_err(x, e),
        _ => value(x),
    }
}

/// A vector component: 6 significant digits, 2 at the rounding level.
fn component(x: f64) -> String {
    if x.abs() < 1e-12 {
        num(x, 2)
    } else {
        num(x, 6)
    }
}

/// A complex vector component: `0.912345`, `0.100000-0.0200000i`; an imaginary part below
/// 1e-12 (rounding in a unit vector, e.g. of a real eigenvalue) is not printed.
fn complex(re: f64, im: f64) -> String {
    if im.abs() < 1e-12 {
        component(re)
    } else {
        format!(
            "{}{}{}i",
            component(re),
            if im < 0.0 { "-" } else { "+" },
            component(im.abs())
        )
    }
}

/// `label` followed by the items separated by two spaces, wrapped to [`WIDTH`] columns with the
/// continuation lines indented under the first item.
fn wrapped(label: &str, items: &[String]) -> String {
    let indent = " ".repeat(label.chars().count());
    let mut out = String::new();
    let mut line = label.to_string();
    let mut fresh = true;
    for it in items {
        if !fresh && line.chars().count() + 2 + it.chars().count() > WIDTH {
            out.push_str(line.trim_end());
            out.push('\n');
            line = indent.clone();
            fresh = true;
        }
        if !fresh {
            line.push_str("  ");
        }
        line.push_str(it);
        fresh = false;
    }
    out.push_str(line.trim_end());
    out.push('\n');
    out
}

fn spectrum_table(r: &SpectrumOut) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# d = {}, alpha = {}, N = {}, theta = {}, reference = {}, engine = {}",
        r.dim, r.alpha, r.basis, r.theta, r.reference, r.engine
    );
    let a: Vec<String> = r.a.iter().map(|&x| value(x)).collect();
    s.push_str(&wrapped(
        &format!(
            "# zeta0 = {}, Sonine coefficients a_2.. = ",
            num(r.zeta0, 10)
        ),
        &a,
    ));
    if let Some(m) = &r.monte_carlo {
        let _ = writeln!(
            s,
            "# Monte Carlo: {} samples per block in {} batches of {}, seed {}; +- is the",
            m.samples, m.batches, m.samples_per_batch, m.seed
        );
        let _ = writeln!(
            s,
            "# standard error of the batch mean, s/sqrt(B) (coverage: Student's t, B - 1 degrees\n\
             # of freedom; values are those of the batch-mean block)"
        );
    }
    for b in &r.blocks {
        match (b.sector, b.k) {
            (Some(sec), Some(k)) => {
                let _ = writeln!(s, "\n## {sec} sector (l >= {}), k = {k}", b.l);
            }
            _ => {
                let _ = writeln!(s, "\n## block l = {}", b.l);
            }
        }
        let _ = writeln!(
            s,
            "{:>4}  {:>24}  {:>24}  {:>10}  mode",
            "i", "Re lambda", "Im lambda", "condition"
        );
        for (i, v) in b.eigenvalues.iter().enumerate() {
            let e = b.eigenvalues_err.as_ref().map(|e| e[i]);
            let cond = b
                .condition
                .as_ref()
                .map(|c| num(c[i], 4))
                .unwrap_or_else(|| NOT_REQUESTED.into());
            let mode = mode_name(b, i);
            let line = format!(
                "{i:>4}  {:>24}  {:>24}  {cond:>10}  {mode}",
                value_err(v[0], e.map(|e| e[0])),
                value_err(v[1], e.map(|e| e[1])),
            );
            let _ = writeln!(s, "{}", line.trim_end());
        }
        if !b.hydrodynamic.is_empty() {
            let _ = writeln!(
                s,
                "  {:<12}  {:>13}  {:>24}  {:>20}",
                "mode", "exact", "deviation", "note"
            );
            for h in &b.hydrodynamic {
                let line = format!(
                    "  {:<12}  {:>13}  {:>24}  {:>20}",
                    h.mode.as_str(),
                    value(h.expected),
                    value_err(h.deviation, h.deviation_err),
                    if h.suspect { "SUSPECT (> zeta0/8)" } else { "" }
                );
                let _ = writeln!(s, "{}", line.trim_end());
            }
        }
        for (name, vecs) in [
            ("right eigenvectors x_i", &b.right_eigenvectors),
            ("left eigenvectors y_i", &b.left_eigenvectors),
        ] {
            if let Some(v) = vecs {
                let _ = writeln!(s, "{name} (unit norm, components n = 0..N-1):");
                for (i, col) in v.iter().enumerate() {
                    let items: Vec<String> = col.iter().map(|c| complex(c[0], c[1])).collect();
                    s.push_str(&wrapped(&format!("  {i:>3}:  "), &items));
                }
            }
        }
        if let Some(m) = &b.matrix {
            let _ = writeln!(
                s,
                "Lambda^({}) by rows (row n = test function){}:",
                b.l,
                if b.matrix_err.is_some() {
                    ", +- element standard errors"
                } else {
                    ""
                }
            );
            for (i, row) in m.iter().enumerate() {
                let items: Vec<String> = row
                    .iter()
                    .enumerate()
                    .map(|(j, &x)| value_err(x, b.matrix_err.as_ref().map(|e| e[i][j])))
                    .collect();
                s.push_str(&wrapped(&format!("  {i:>3}:  "), &items));
            }
        }
    }
    s
}
