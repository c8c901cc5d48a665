//! `sonine bench-accuracy`: run time against error of the Gauss and Monte Carlo engines.

#[allow(unused_imports)]
use super::common::*;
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
    references: Vec<sonine::benchmark::AccuracyReference>,
    rows: Vec<sonine::benchmark::AccuracyRow>,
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
    let opts = sonine::benchmark::AccuracyOptions {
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
            ..sonine::benchmark::AccuracyOptions::default().reference
        },
    };
    let n = a.dims.len()
        * a.alphas.len()
        * (a.gauss_basis.len() * a.gauss_thetas.len() + a.mc_basis.len() * a.samples.len());
    let pb = progress(n, a.quiet, "bench-accuracy");
    let t0 = std::time::Instant::now();
    let (refs, rows) = sonine::benchmark::run(&opts, &|| pb.inc(1))?;
    let wall = t0.elapsed().as_secs_f64();
    pb.finish_and_clear();
    if let Some(p) = &a.csv {
        std::fs::write(p, sonine::benchmark::csv(&rows)).map_err(|e| {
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
