//! `sonine spectrum` / `spectrum`: eigenvalues, eigenvectors and matrices of the Galerkin blocks.

#[allow(unused_imports)]
use super::common::*;
use clap::Args;
use serde::Serialize;
use sonine::collision::{assemble, AssemblyRequest, CollisionEngine};
use sonine::error::{Result, SonineError};
use sonine::spectrum::{self, HydroMode};

/// Arguments of `spectrum`.
#[derive(Args, Debug, Clone)]
pub struct SpectrumArgs {
    #[command(flatten)]
    pub common: Common,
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
    /// Wavenumber k (units 1/l): eigenvalues of Lambda - i k c_z in the longitudinal (m = 0)
    /// and shear (m = 1) sectors built from the blocks 0..L given by --blocks (which must be
    /// 0, 1, ..., L), instead of the separate blocks.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "matrix")]
    k: Option<f64>,
}

#[derive(Serialize)]
struct BlockOut {
    l: usize,
    /// With --k: the sector (l runs from `l` to L) and the wavenumber.
    #[serde(skip_serializing_if = "Option::is_none")]
    sector: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    k: Option<f64>,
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
    quadrature: Option<sonine::collision::QuadratureOrders>,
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

pub fn run_spectrum(a: &SpectrumArgs, engine: &dyn CollisionEngine) -> Result<String> {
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
    if let Some(k) = a.k {
        sonine::modes::check_k(k)?;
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
    let asm = assemble(&req, engine)?;
    let mut out = Vec::new();
    if let Some(k) = a.k {
        out = finite_k_sectors(a, &asm, k)?;
    }
    for b in asm.blocks.iter().filter(|_| a.k.is_none()) {
        let want_vec = a.vectors || !a.no_condition;
        let (values, eig) = if want_vec {
            let e = spectrum::eigen(&b.lambda)?;
            (e.values.clone(), Some(e))
        } else {
            (spectrum::eigenvalues(&b.lambda)?, None)
        };
        out.push(BlockOut {
            l: b.l,
            sector: None,
            k: None,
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

/// Eigenvalues of Lambda - i k c_z per sector, with the hydrodynamic branches followed from
/// k = 0 marked.
fn finite_k_sectors(
    a: &SpectrumArgs,
    asm: &sonine::collision::Assembly,
    k: f64,
) -> Result<Vec<BlockOut>> {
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
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&i, &j| {
            let (x, y) = (e.values[i], e.values[j]);
            y.re.partial_cmp(&x.re)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(y.im.partial_cmp(&x.im).unwrap_or(std::cmp::Ordering::Equal))
        });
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
        let mut hydro = Vec::new();
        for (b, x) in f
            .branches
            .iter()
            .zip(f.branches.iter().map(|b| b.values[0]))
        {
            let Some(v) = x else { continue };
            let start = ex.iter().find(|e| e.name == b.name).map(|e| e.lambda0.re);
            let (i, _) = values
                .iter()
                .enumerate()
                .map(|(i, w)| (i, (w - v).norm()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            hydro.push(HydroMode {
                mode: b.name.name(),
                expected: start.unwrap_or(f64::NAN),
                found: [v.re, v.im],
                deviation: (v - faer::c64::new(start.unwrap_or(f64::NAN), 0.0)).norm(),
                index: i,
                suspect: false,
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
            eigenvalues: values.iter().map(|v| [v.re, v.im]).collect(),
            condition: (!a.no_condition).then_some(cond),
            hydrodynamic: hydro,
            right_eigenvectors: a.vectors.then(|| vecs(&e.right)),
            left_eigenvectors: a.vectors.then(|| vecs(&e.left)),
            matrix: None,
            quadrature: None,
        });
    }
    Ok(out)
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
                    if h.expected.is_nan() {
                        return format!("{} (born at an exceptional point)", h.mode);
                    }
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
