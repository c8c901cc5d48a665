//! Run time against error: Gauss and Monte Carlo engines against a high-accuracy Gauss
//! reference.
//!
//! For each (d, alpha) the reference is the `--basis auto` estimate of [`sonine::convergence::auto`]
//! (value and error bar). Each Gauss row is a calculation at basis size N with the exact node
//! counts of docs/theory.md section 5; its error against the reference is the truncation error in N.
//! Each Monte Carlo row uses the same N with S samples split into batches; its error is reported
//! both against the exact Gauss value at the same N (the pure sampling error) and against the
//! reference, together with the engine's own error estimate (batch standard error).

use sonine::collision::gauss::{exact_orders, GaussEngine};
use sonine::collision::montecarlo::MonteCarloEngine;
use sonine::collision::CollisionEngine;
use sonine::convergence::{auto, AutoOptions, Quantity};
use sonine::error::Result;
use sonine::model::reference::ReferenceState;
use sonine::transport::{raw, transport_batches, Quantities};
use std::time::Instant;

/// One row of the run-time-against-error table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AccuracyRow {
    /// Dimension; JSON key `dim`, as in every CLI output.
    #[serde(rename = "dim")]
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// "gauss" or "montecarlo".
    pub engine: &'static str,
    /// Basis size N.
    pub n: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// Gauss: Hermite nodes per component of the l = 2 block (the largest rule).
    pub quadrature_order: Option<usize>,
    /// Monte Carlo: samples per block (all batches together).
    pub samples: Option<u64>,
    /// Wall time of the calculation (seconds).
    pub wall_time_s: f64,
    /// kappa*, mu*, eta* obtained.
    pub values: [Option<f64>; 3],
    /// |value - reference| for kappa*, mu*, eta*.
    pub error_vs_reference: [Option<f64>; 3],
    /// Monte Carlo: |value - Gauss at the same N|.
    pub error_vs_gauss_same_n: [Option<f64>; 3],
    /// Monte Carlo: the engine's own error estimate (batch standard error).
    pub estimated_error: [Option<f64>; 3],
}

/// The reference values used for one (d, alpha).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AccuracyReference {
    /// Dimension; JSON key `dim`, as in every CLI output.
    #[serde(rename = "dim")]
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// kappa*, mu*, eta* reference values.
    pub values: [Option<f64>; 3],
    /// Their error bars.
    pub errors: [Option<f64>; 3],
    /// Their verdicts.
    pub status: [&'static str; 3],
}

/// Options of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyOptions {
    /// Dimensions.
    pub dims: Vec<usize>,
    /// alpha values.
    pub alphas: Vec<f64>,
    /// Gauss basis sizes.
    pub gauss_basis: Vec<usize>,
    /// Gauss basis scales (Monte Carlo rows use theta = 1).
    pub gauss_thetas: Vec<f64>,
    /// Monte Carlo basis sizes.
    pub mc_basis: Vec<usize>,
    /// Monte Carlo sample counts (per block, total over batches).
    pub samples: Vec<u64>,
    /// Monte Carlo batches (error estimate from their spread).
    pub batches: usize,
    /// Seed.
    pub seed: u64,
    /// Options of the reference study.
    pub reference: AutoOptions,
}

impl Default for AccuracyOptions {
    fn default() -> Self {
        Self {
            dims: vec![2, 3],
            alphas: vec![0.9, 0.6],
            gauss_basis: vec![2, 4, 6, 8, 10, 12, 16],
            gauss_thetas: vec![1.0, 2.0],
            mc_basis: vec![4],
            samples: vec![10_000, 100_000, 1_000_000],
            batches: 8,
            seed: 1,
            reference: AutoOptions {
                first_basis: 20,
                max_basis: 20,
                thetas: vec![1.0, 1.5, 2.0],
                climb: vec![],
                climb_basis: None,
            },
        }
    }
}

fn diff(a: [Option<f64>; 3], b: [Option<f64>; 3]) -> [Option<f64>; 3] {
    let mut o = [None; 3];
    for i in 0..3 {
        o[i] = match (a[i], b[i]) {
            (Some(x), Some(y)) => Some((x - y).abs()),
            _ => None,
        };
    }
    o
}

/// Run the study; `progress` is called after every row.
pub fn run(
    opts: &AccuracyOptions,
    progress: &dyn Fn(),
) -> Result<(Vec<AccuracyReference>, Vec<AccuracyRow>)> {
    let q = Quantities::ALL;
    let mut refs_out = Vec::new();
    let mut rows = Vec::new();
    for &d in &opts.dims {
        for &alpha in &opts.alphas {
            let chi = ReferenceState::first_sonine(d, alpha)?;
            let st = auto(&chi, &q, &opts.reference, &GaussEngine::default())?;
            let qs = [Quantity::Kappa, Quantity::Mu, Quantity::Eta];
            let rv = qs.map(|x| st.verdict(x).and_then(|v| v.value));
            let re = qs.map(|x| st.verdict(x).and_then(|v| v.error));
            let rs = qs.map(|x| {
                st.verdict(x)
                    .map(|v| v.status.as_str())
                    .unwrap_or("broken_down")
            });
            refs_out.push(AccuracyReference {
                d,
                alpha,
                values: rv,
                errors: re,
                status: rs,
            });
            let mut gauss_at = std::collections::BTreeMap::new();
            let mut ns: Vec<usize> = opts.gauss_basis.clone();
            ns.extend(opts.mc_basis.iter().copied());
            ns.sort_unstable();
            ns.dedup();
            let mut thetas = opts.gauss_thetas.clone();
            if !thetas.contains(&1.0) && !opts.mc_basis.is_empty() {
                thetas.insert(0, 1.0);
            }
            for (&theta, &n) in thetas.iter().flat_map(|t| ns.iter().map(move |n| (t, n))) {
                // best of two for short runs (the first call also builds and caches the rules)
                let mut wall = f64::INFINITY;
                let mut t = None;
                for _ in 0..2 {
                    let t0 = Instant::now();
                    t = Some(raw(&chi, n, theta, &q, None, &GaussEngine::default())?);
                    wall = wall.min(t0.elapsed().as_secs_f64());
                    if wall > 0.5 {
                        break;
                    }
                }
                let t = t.expect("at least one run");
                let v = [
                    t.kappa.as_ref().and_then(|c| c.value()),
                    t.mu.as_ref().and_then(|c| c.value()),
                    t.eta.as_ref().and_then(|c| c.value()),
                ];
                if theta == 1.0 {
                    gauss_at.insert(n, v);
                }
                if opts.gauss_basis.contains(&n) && opts.gauss_thetas.contains(&theta) {
                    rows.push(AccuracyRow {
                        d,
                        alpha,
                        engine: "gauss",
                        n,
                        theta,
                        quadrature_order: Some(exact_orders(2, n, chi.max_index(), 0).hermite),
                        samples: None,
                        wall_time_s: wall,
                        values: v,
                        error_vs_reference: diff(v, rv),
                        error_vs_gauss_same_n: [None; 3],
                        estimated_error: [None; 3],
                    });
                    progress();
                }
            }
            for &n in &opts.mc_basis {
                for &s in &opts.samples {
                    let per = (s / opts.batches.max(1) as u64).max(2);
                    let make = |b: usize| -> Box<dyn CollisionEngine> {
                        Box::new(MonteCarloEngine::batch(s, opts.batches, opts.seed, b))
                    };
                    let t0 = Instant::now();
                    let est = transport_batches(&chi, n, 1.0, &q, opts.batches, &make)?;
                    let wall = t0.elapsed().as_secs_f64();
                    let v = [
                        est.kappa.map(|x| x.0),
                        est.mu.map(|x| x.0),
                        est.eta.map(|x| x.0),
                    ];
                    let e = [
                        est.kappa.map(|x| x.1),
                        est.mu.map(|x| x.1),
                        est.eta.map(|x| x.1),
                    ];
                    rows.push(AccuracyRow {
                        d,
                        alpha,
                        engine: "montecarlo",
                        n,
                        theta: 1.0,
                        quadrature_order: None,
                        samples: Some(per * opts.batches as u64),
                        wall_time_s: wall,
                        values: v,
                        error_vs_reference: diff(v, rv),
                        error_vs_gauss_same_n: diff(v, gauss_at[&n]),
                        estimated_error: e,
                    });
                    progress();
                }
            }
        }
    }
    Ok((refs_out, rows))
}
