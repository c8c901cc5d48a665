//! `sonine bench-accuracy`: run time against error of the Gauss and Monte Carlo engines.

use super::common::progress;
use super::format::{csv_num, csv_opt, num, with_err, NOT_REQUESTED, NO_VALUE};
use clap::Args;
use serde::Serialize;
use sonine::error::{Result, SonineError};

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
    /// JSON output on stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Serialize)]
struct BenchOut {
    parameters: BenchParams,
    references: Vec<super::benchmark::AccuracyReference>,
    rows: Vec<super::benchmark::AccuracyRow>,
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

pub fn run_bench_accuracy(a: &BenchAccuracyArgs) -> Result<String> {
    for &d in &a.dims {
        sonine::model::check_dim(d)?;
    }
    for &al in &a.alphas {
        sonine::model::check_alpha(al)?;
    }
    for &t in &a.gauss_thetas {
        sonine::model::basis::check_theta(t)?;
    }
    for &n in a
        .gauss_basis
        .iter()
        .chain(&a.mc_basis)
        .chain(std::iter::once(&a.reference_max_basis))
    {
        if n == 0 || n > sonine::model::basis::MAX_BASIS {
            return Err(SonineError::InvalidBasis {
                got: n,
                max: sonine::model::basis::MAX_BASIS,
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
    let opts = super::benchmark::AccuracyOptions {
        dims: a.dims.clone(),
        alphas: a.alphas.clone(),
        gauss_basis: a.gauss_basis.clone(),
        gauss_thetas: a.gauss_thetas.clone(),
        mc_basis: a.mc_basis.clone(),
        samples: a.samples.clone(),
        batches: a.batches,
        seed: a.seed,
        reference: sonine::convergence::AutoOptions {
            max_basis: a.reference_max_basis,
            ..super::benchmark::AccuracyOptions::default().reference
        },
    };
    let n = a.dims.len()
        * a.alphas.len()
        * (a.gauss_basis.len() * a.gauss_thetas.len() + a.mc_basis.len() * a.samples.len());
    let pb = progress(n, a.quiet, "bench-accuracy");
    let t0 = std::time::Instant::now();
    let (refs, rows) = super::benchmark::run(&opts, &|| pb.inc(1))?;
    let wall = t0.elapsed().as_secs_f64();
    pb.finish_and_clear();
    if let Some(p) = &a.csv {
        std::fs::write(p, csv(&rows)).map_err(|e| {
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
    Ok(tables(&opts, &refs, &rows))
}

const QUANTITIES: [&str; 3] = ["kappa*", "mu*", "eta*"];

/// A small error or difference for the tables: 2 significant digits, `none` when absent.
fn small(x: Option<f64>) -> String {
    x.map(|v| num(v, 2)).unwrap_or_else(|| NO_VALUE.into())
}

/// The human tables: references, Gauss rows, Monte Carlo rows (one line per quantity), each
/// within 100 columns.
fn tables(
    opts: &super::benchmark::AccuracyOptions,
    refs: &[super::benchmark::AccuracyReference],
    rows: &[super::benchmark::AccuracyRow],
) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let thetas: Vec<String> = opts
        .reference
        .thetas
        .iter()
        .map(|t| t.to_string())
        .collect();
    let _ = writeln!(
        s,
        "# references: convergence study up to N = {}, theta = {}",
        opts.reference.max_basis,
        thetas.join(", ")
    );
    let _ = writeln!(
        s,
        "{:>2}  {:>5}  {:<8}  {:>28}  status",
        "d", "alpha", "quantity", "reference"
    );
    for r in refs {
        for (i, q) in QUANTITIES.iter().enumerate() {
            let v = match (r.values[i], r.errors[i]) {
                (Some(v), Some(e)) => with_err(v, e),
                (Some(v), None) => num(v, 10),
                (None, _) => NO_VALUE.into(),
            };
            let _ = writeln!(
                s,
                "{:>2}  {:>5}  {q:<8}  {v:>28}  {}",
                r.d, r.alpha, r.status[i]
            );
        }
    }
    let gauss: Vec<_> = rows.iter().filter(|r| r.samples.is_none()).collect();
    if !gauss.is_empty() {
        let _ = writeln!(
            s,
            "\n# Gauss engine: |value - reference| (nodes = Hermite nodes per component, l = 2)"
        );
        let _ = writeln!(
            s,
            "{:>2}  {:>5}  {:>3}  {:>5}  {:>5}  {:>9}  {:>10}  {:>10}  {:>10}",
            "d", "alpha", "N", "theta", "nodes", "time_s", "kappa*", "mu*", "eta*"
        );
        for r in gauss {
            let _ = writeln!(
                s,
                "{:>2}  {:>5}  {:>3}  {:>5}  {:>5}  {:>9}  {:>10}  {:>10}  {:>10}",
                r.d,
                r.alpha,
                r.n,
                r.theta,
                r.quadrature_order
                    .map(|x| x.to_string())
                    .unwrap_or_else(|| NOT_REQUESTED.into()),
                num(r.wall_time_s, 2),
                small(r.error_vs_reference[0]),
                small(r.error_vs_reference[1]),
                small(r.error_vs_reference[2]),
            );
        }
    }
    let mc: Vec<_> = rows.iter().filter(|r| r.samples.is_some()).collect();
    if !mc.is_empty() {
        let _ = writeln!(
            s,
            "\n# Monte Carlo engine (theta = 1, {} batches): value +- batch standard error,",
            opts.batches
        );
        let _ = writeln!(
            s,
            "# |value - Gauss at the same N| (sampling error) and |value - reference|"
        );
        let _ = writeln!(
            s,
            "{:>2}  {:>5}  {:>3}  {:>9}  {:>9}  {:<8}  {:>22}  {:>9}  {:>9}",
            "d", "alpha", "N", "samples", "time_s", "quantity", "value", "vs_gauss", "vs_ref"
        );
        for r in mc {
            for (i, q) in QUANTITIES.iter().enumerate() {
                let v = match (r.values[i], r.estimated_error[i]) {
                    (Some(v), Some(e)) => with_err(v, e),
                    (Some(v), None) => num(v, 6),
                    (None, _) => NO_VALUE.into(),
                };
                let _ = writeln!(
                    s,
                    "{:>2}  {:>5}  {:>3}  {:>9}  {:>9}  {q:<8}  {v:>22}  {:>9}  {:>9}",
                    r.d,
                    r.alpha,
                    r.n,
                    r.samples.unwrap_or_default(),
                    num(r.wall_time_s, 2),
                    small(r.error_vs_gauss_same_n[i]),
                    small(r.error_vs_reference[i]),
                );
            }
        }
    }
    s
}

/// CSV with one line per row: shortest round-trip numbers, empty fields for values that do not
/// apply or do not exist.
fn csv(rows: &[super::benchmark::AccuracyRow]) -> String {
    let mut s = String::from(
        "dim,alpha,engine,n,theta,quadrature_order,samples,wall_time_s,kappa,mu,eta,err_kappa,err_mu,err_eta,err_gauss_kappa,err_gauss_mu,err_gauss_eta,est_err_kappa,est_err_mu,est_err_eta\n",
    );
    for r in rows {
        let triple =
            |a: &[Option<f64>; 3]| format!("{},{},{}", csv_opt(a[0]), csv_opt(a[1]), csv_opt(a[2]));
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.d,
            csv_num(r.alpha),
            r.engine,
            r.n,
            csv_num(r.theta),
            r.quadrature_order
                .map(|x| x.to_string())
                .unwrap_or_default(),
            r.samples.map(|x| x.to_string()).unwrap_or_default(),
            csv_num(r.wall_time_s),
            triple(&r.values),
            triple(&r.error_vs_reference),
            triple(&r.error_vs_gauss_same_n),
            triple(&r.estimated_error)
        ));
    }
    s
}
