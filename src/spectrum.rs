//! Spectrum of the Galerkin blocks Lambda^(l) (docs/theory.md section 3).
//!
//! Eigenvalues lambda (rates per unit of the scaled time s of (2.8)), optionally with left and
//! right eigenvectors y, x (y^H Lambda = lambda y^H, Lambda x = lambda x, |x| = |y| = 1) and the
//! eigenvalue condition numbers kappa(lambda) = 1/|y^H x|. The hydrodynamic modes (2.16) are
//! identified by proximity to their exact values: density 0 and temperature -zeta0/2 in l = 0,
//! momentum +zeta0/2 in l = 1. In a truncated basis only the density mode (mass conservation) and
//! the momentum mode (momentum conservation: the test function c is a collision invariant, so
//! Lambda^(1)^T e_0 = (zeta0/2) e_0) are exact; the temperature mode's deviation measures the
//! quality of the reference state and of the truncation.
//!
//! Statistical engines: [`batch_eigenvalues`] assembles B independent batches, takes the
//! eigenvalues of the batch-mean matrix Lambda-bar (the all-sample estimate) and pairs every
//! batch's eigenvalues with them; the error bar of each eigenvalue is one standard error of the
//! mean of its paired batch values, s_B / sqrt(B), separately for the real and imaginary parts.
//! It is not a confidence interval: with B batches (deviation from the exact value)/bar follows
//! Student's t with B - 1 degrees of freedom, so one bar covers the exact value with probability
//! 0.65 for B = 8 (0.61 for B = 4), and a 95% interval is t_(B-1, 0.975) bars (2.36 for B = 8,
//! 3.18 for B = 4); docs/engines.md has the measured coverage.
//! [`first_order_errors`] gives the independent cross-check of first-order perturbation theory,
//! delta lambda_i = y_i^H (delta Lambda) x_i / (y_i^H x_i), from the element errors alone.

use crate::collision::{assemble, Assembly, AssemblyRequest, Block, CollisionEngine, EngineKind};
use crate::error::{Result, SonineError};
use faer::{c64, Mat};

/// Eigen-decomposition of one real block, eigenvalues sorted by decreasing real part
/// (ties: decreasing imaginary part).
#[derive(Clone, Debug)]
pub struct Eigen {
    /// Eigenvalues lambda_i.
    pub values: Vec<c64>,
    /// Right eigenvectors as columns (unit 2-norm), if computed.
    pub right: Option<Mat<c64>>,
    /// Left eigenvectors as columns (unit 2-norm, y^H A = lambda y^H), if computed.
    pub left: Option<Mat<c64>>,
    /// Condition numbers 1/|y_i^H x_i|, if eigenvectors were computed.
    pub condition: Option<Vec<f64>>,
}

fn check_finite(a: &Mat<f64>) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(SonineError::LinearAlgebra(
                    "matrix has a non-finite entry".into(),
                ));
            }
        }
    }
    Ok(())
}

/// Indices that sort eigenvalues by decreasing real part, then decreasing imaginary part (the
/// order of every printed spectrum).
pub fn order(values: &[c64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..values.len()).collect();
    idx.sort_by(|&a, &b| {
        let (x, y) = (values[a], values[b]);
        y.re.partial_cmp(&x.re)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(y.im.partial_cmp(&x.im).unwrap_or(std::cmp::Ordering::Equal))
    });
    idx
}

/// Eigenvalues only (no eigenvectors are formed).
pub fn eigenvalues(a: &Mat<f64>) -> Result<Vec<c64>> {
    check_finite(a)?;
    let v = a
        .eigenvalues()
        .map_err(|e| SonineError::LinearAlgebra(format!("eigenvalue solver: {e:?}")))?;
    let idx = order(&v);
    Ok(idx.into_iter().map(|i| v[i]).collect())
}

/// Eigenvalues (unsorted) and left and right eigenvectors of a complex matrix from one call of
/// `faer::linalg::evd::evd_cplx` (sequential, for use inside rayon tasks), so the left and right
/// vectors are paired by construction. The input must be square and finite.
pub fn evd_left_right(a: &Mat<c64>) -> Result<(Vec<c64>, Mat<c64>, Mat<c64>)> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd;
    let n = a.nrows();
    let ac = a;
    let mut s = faer::diag::Diag::<c64>::zeros(n);
    let mut ul = Mat::<c64>::zeros(n, n);
    let mut ur = Mat::<c64>::zeros(n, n);
    let par = faer::Par::Seq;
    let scratch = evd::evd_scratch::<c64>(
        n,
        evd::ComputeEigenvectors::Yes,
        evd::ComputeEigenvectors::Yes,
        par,
        Default::default(),
    );
    let mut buf = MemBuffer::new(scratch);
    evd::evd_cplx(
        ac.as_ref(),
        s.as_mut(),
        Some(ul.as_mut()),
        Some(ur.as_mut()),
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|e| SonineError::LinearAlgebra(format!("eigen-decomposition: {e:?}")))?;
    Ok(((0..n).map(|i| s[i]).collect(), ul, ur))
}

/// The 2-norm condition number sigma_max/sigma_min of a real square matrix (singular values by
/// `faer::linalg::svd::svd`, sequential, for use inside rayon tasks); infinite when sigma_min is
/// zero. A linear solve with it loses about log10 of this many digits
/// (docs/verdicts.md, "Large bases").
pub fn condition_number(a: &Mat<f64>) -> Result<f64> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::svd;
    check_finite(a)?;
    let n = a.nrows().min(a.ncols());
    if n == 0 {
        return Ok(1.0);
    }
    let par = faer::Par::Seq;
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let scratch = svd::svd_scratch::<f64>(
        a.nrows(),
        a.ncols(),
        svd::ComputeSvdVectors::No,
        svd::ComputeSvdVectors::No,
        par,
        Default::default(),
    );
    let mut buf = MemBuffer::new(scratch);
    svd::svd(
        a.as_ref(),
        s.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|e| SonineError::LinearAlgebra(format!("singular values: {e:?}")))?;
    let (hi, lo) = (s[0], s[n - 1]);
    Ok(if lo > 0.0 { hi / lo } else { f64::INFINITY })
}

/// Full decomposition with left and right eigenvectors from one call
/// (`faer::linalg::evd::evd_cplx`), so left and right vectors are paired by construction.
pub fn eigen(a: &Mat<f64>) -> Result<Eigen> {
    check_finite(a)?;
    let n = a.nrows();
    let ac = Mat::<c64>::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0));
    let (vals, ul, ur) = evd_left_right(&ac)?;
    let idx = order(&vals);
    let mut right = Mat::<c64>::zeros(n, n);
    let mut left = Mat::<c64>::zeros(n, n);
    let mut cond = Vec::with_capacity(n);
    // unit norm, and the phase that makes the largest component (first of equal ones) real
    // positive, so that the vectors of real eigenvalues are real and the output deterministic
    let unit = |u: &Mat<c64>, i: usize| -> c64 {
        let nrm = (0..n).map(|r| u[(r, i)].norm_sqr()).sum::<f64>().sqrt();
        let big = (0..n).fold(0, |b, r| {
            if u[(r, i)].norm() > u[(b, i)].norm() {
                r
            } else {
                b
            }
        });
        let z = u[(big, i)];
        if z.norm() > 0.0 {
            z.conj() / (z.norm() * nrm)
        } else {
            c64::new(1.0 / nrm, 0.0)
        }
    };
    for (k, &i) in idx.iter().enumerate() {
        let (fr, fl) = (unit(&ur, i), unit(&ul, i));
        for r in 0..n {
            right[(r, k)] = ur[(r, i)] * fr;
            left[(r, k)] = ul[(r, i)] * fl;
        }
        // the phase fixes the largest component's imaginary part to rounding; make it exact
        for m in [&mut right, &mut left] {
            let big = (0..n).fold(0, |b, r| {
                if m[(r, k)].norm() > m[(b, k)].norm() {
                    r
                } else {
                    b
                }
            });
            m[(big, k)] = c64::new(m[(big, k)].norm(), 0.0);
        }
        let dot: c64 = (0..n).map(|r| left[(r, k)].conj() * right[(r, k)]).sum();
        cond.push(1.0 / dot.norm());
    }
    Ok(Eigen {
        values: idx.iter().map(|&i| vals[i]).collect(),
        right: Some(right),
        left: Some(left),
        condition: Some(cond),
    })
}

/// The hydrodynamic modes (2.16) of the linearised HCS operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HydroKind {
    /// Density (mass conservation), eigenvalue 0 in block l = 0.
    Density,
    /// Temperature, eigenvalue -zeta0/2 in block l = 0.
    Temperature,
    /// Momentum (momentum conservation), eigenvalue +zeta0/2 in block l = 1.
    Momentum,
}

impl HydroKind {
    /// The name used in tables and JSON ("density", "temperature", "momentum").
    pub fn as_str(self) -> &'static str {
        match self {
            HydroKind::Density => "density",
            HydroKind::Temperature => "temperature",
            HydroKind::Momentum => "momentum",
        }
    }
}

impl std::fmt::Display for HydroKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One identified hydrodynamic mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HydroMode {
    /// Density, temperature or momentum.
    pub mode: HydroKind,
    /// Exact value (2.16): 0, -zeta0/2 or +zeta0/2.
    pub expected: f64,
    /// Closest eigenvalue [re, im].
    pub found: [f64; 2],
    /// |found - expected|.
    pub deviation: f64,
    /// Standard error of `deviation` (statistical engines, from [`batch_eigenvalues`]; None for
    /// exact engines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation_err: Option<f64>,
    /// Position of the eigenvalue in the sorted list.
    pub index: usize,
    /// True when the closest eigenvalue is farther from the exact value than a quarter of
    /// zeta0/2 (or 1e-6 at zeta0 = 0): the identification is then doubtful, typically because the
    /// expansion is breaking down (docs/theory.md section 8).
    pub suspect: bool,
}

/// Identify the hydrodynamic modes of block l among sorted eigenvalues (2.16).
/// Returns an empty list for l >= 2.
pub fn hydrodynamic_modes(l: usize, values: &[c64], zeta0: f64) -> Vec<HydroMode> {
    let targets: &[(HydroKind, f64)] = match l {
        0 => &[
            (HydroKind::Density, 0.0),
            (HydroKind::Temperature, -0.5 * zeta0),
        ],
        1 => &[(HydroKind::Momentum, 0.5 * zeta0)],
        _ => &[],
    };
    let mut used = vec![false; values.len()];
    let mut out = Vec::new();
    for &(mode, expected) in targets {
        let best = values
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .min_by(|(_, a), (_, b)| {
                let da = (**a - c64::new(expected, 0.0)).norm();
                let db = (**b - c64::new(expected, 0.0)).norm();
                da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
            });
        if let Some((i, v)) = best {
            used[i] = true;
            out.push(HydroMode {
                mode,
                expected,
                found: [v.re, v.im],
                deviation: (*v - c64::new(expected, 0.0)).norm(),
                deviation_err: None,
                index: i,
                suspect: (*v - c64::new(expected, 0.0)).norm() > (0.125 * zeta0.abs()).max(1e-6),
            });
        }
    }
    out
}

/// Pair two eigenvalue lists of equal length: `p[i]` is the index in `other` matched to
/// `reference[i]`, chosen greedily by increasing distance |reference_i - other_j| over all pairs
/// (ties by index), so that close pairs are matched first and every index is used once.
pub fn pair_eigenvalues(reference: &[c64], other: &[c64]) -> Result<Vec<usize>> {
    let n = reference.len();
    if other.len() != n {
        return Err(SonineError::InvalidParameter(format!(
            "cannot pair {n} eigenvalues with {}",
            other.len()
        )));
    }
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(n * n);
    for (i, a) in reference.iter().enumerate() {
        for (j, b) in other.iter().enumerate() {
            pairs.push(((*a - *b).norm(), i, j));
        }
    }
    pairs.sort_by(|x, y| {
        x.0.partial_cmp(&y.0)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then((x.1, x.2).cmp(&(y.1, y.2)))
    });
    let mut p = vec![usize::MAX; n];
    let mut taken = vec![false; n];
    for (_, i, j) in pairs {
        if p[i] == usize::MAX && !taken[j] {
            p[i] = j;
            taken[j] = true;
        }
    }
    Ok(p)
}

/// First-order (linear perturbation) standard errors of the eigenvalues of a block whose
/// elements carry independent standard errors `err`: with unit left/right eigenvectors y_i,
/// x_i, delta lambda_i = y_i^H (delta Lambda) x_i / (y_i^H x_i), so
/// sigma_i^2 = sum_(jk) |y_ij|^2 |x_ik|^2 err_jk^2 / |y_i^H x_i|^2 (the rms of |delta lambda_i|).
/// The Monte Carlo element errors are correlated (one draw feeds every element), which this
/// neglects; it is a cross-check of the batch error bars, not a replacement.
pub fn first_order_errors(e: &Eigen, err: &Mat<f64>) -> Result<Vec<f64>> {
    let (Some(x), Some(y)) = (&e.right, &e.left) else {
        return Err(SonineError::InvalidParameter(
            "first-order errors need the eigenvectors (use spectrum::eigen)".into(),
        ));
    };
    let n = err.nrows();
    if x.nrows() != n || err.ncols() != n {
        return Err(SonineError::InvalidParameter(
            "error matrix and eigenvectors differ in size".into(),
        ));
    }
    Ok((0..e.values.len())
        .map(|i| {
            let dot: c64 = (0..n).map(|r| y[(r, i)].conj() * x[(r, i)]).sum();
            let mut var = 0.0;
            for k in 0..n {
                for j in 0..n {
                    var += y[(j, i)].norm_sqr() * x[(k, i)].norm_sqr() * err[(j, k)].powi(2);
                }
            }
            var.sqrt() / dot.norm()
        })
        .collect())
}

/// Eigenvalues of one block from independent batches of a statistical engine.
#[derive(Clone, Debug)]
pub struct BatchBlock {
    /// Angular momentum l.
    pub l: usize,
    /// Eigenvalues of the batch-mean block, sorted as [`eigenvalues`].
    pub values: Vec<c64>,
    /// Standard errors [re, im] of each eigenvalue: one s_B/sqrt(B) of its paired batch values
    /// (coverage of Student's t with B - 1 degrees of freedom, see the module doc).
    pub errors: Vec<[f64; 2]>,
    /// The paired eigenvalues of every batch: `batch_values[b][i]` belongs to `values[i]`.
    pub batch_values: Vec<Vec<c64>>,
    /// Hydrodynamic modes of the batch-mean eigenvalues, with `deviation_err` set.
    pub hydrodynamic: Vec<HydroMode>,
}

/// The result of [`batch_eigenvalues`].
#[derive(Clone, Debug)]
pub struct BatchSpectrum {
    /// The batch-mean assembly: Lambda, A and their element errors averaged over the batches
    /// (with batches of equal size, the estimate from all samples together); engine name of
    /// batch 0.
    pub assembly: Assembly,
    /// Number of batches B.
    pub batches: usize,
    /// One entry per block of `assembly`, same order.
    pub blocks: Vec<BatchBlock>,
}

fn mean_block(blocks: &[&Block]) -> Block {
    let b0 = blocks[0];
    let (n, nb) = (b0.lambda.nrows(), blocks.len() as f64);
    let mean = |f: &dyn Fn(&Block) -> &Mat<f64>| {
        Mat::<f64>::from_fn(n, n, |i, j| {
            blocks.iter().map(|b| f(b)[(i, j)]).sum::<f64>() / nb
        })
    };
    let lambda_err = if blocks.iter().all(|b| b.lambda_err.is_some()) {
        Some(Mat::<f64>::from_fn(n, n, |i, j| {
            blocks
                .iter()
                .map(|b| b.lambda_err.as_ref().map_or(0.0, |e| e[(i, j)].powi(2)))
                .sum::<f64>()
                .sqrt()
                / nb
        }))
    } else {
        None
    };
    Block {
        l: b0.l,
        collision: mean(&|b| &b.collision),
        drift: b0.drift.clone(),
        lambda: mean(&|b| &b.lambda),
        lambda_err,
        orders: b0.orders,
    }
}

/// Standard error of the deviation |v - expected| from the errors [re, im] of v (linear
/// propagation; at zero deviation the length of the error vector).
fn deviation_error(v: c64, expected: f64, err: [f64; 2]) -> f64 {
    let (dr, di) = (v.re - expected, v.im);
    let dev = dr.hypot(di);
    if dev > 0.0 {
        ((dr / dev * err[0]).powi(2) + (di / dev * err[1]).powi(2)).sqrt()
    } else {
        err[0].hypot(err[1])
    }
}

/// Eigenvalues with error bars from `batches` >= 2 independent batches of a statistical engine.
///
/// `make_engine(b)` returns the engine of batch b = 0..B-1 (independent seeds; each with S/B
/// samples for a total of S). Every batch assembles all blocks of `request`; the reported
/// eigenvalues are those of the batch-mean Lambda-bar (the all-sample estimate), and each is
/// paired ([`pair_eigenvalues`]) with one eigenvalue lambda_i^(b) of every batch. Its error is
/// one standard error of the batch mean, sigma = sqrt(sum_b (lambda_i^(b) - mean)^2 / (B(B-1)))
/// = s_B/sqrt(B), for the real and imaginary parts separately. sigma is not widened to a
/// confidence interval: the ratio of the deviation from the exact value to sigma follows
/// Student's t with B - 1 degrees of freedom, so one sigma covers with probability
/// P(|t_(B-1)| < 1) (0.65 for B = 8) and a 95% interval is t_(B-1, 0.975) sigma (2.36 sigma for
/// B = 8; see the module doc). The two members of a complex
/// conjugate pair get the larger of their two errors of each part, because batches can swap
/// the partners or split them into two real eigenvalues. The hydrodynamic modes of
/// Lambda-bar carry `deviation_err` from the same errors. Exact engines are refused (they have
/// no sampling error), and so are batches that return identical matrices (not independent).
pub fn batch_eigenvalues(
    request: &AssemblyRequest,
    batches: usize,
    make_engine: &dyn Fn(usize) -> Box<dyn CollisionEngine>,
) -> Result<BatchSpectrum> {
    batch_eigenvalues_with_progress(request, batches, make_engine, &|| {})
}

/// [`batch_eigenvalues`], calling `progress` after every batch.
pub fn batch_eigenvalues_with_progress(
    request: &AssemblyRequest,
    batches: usize,
    make_engine: &dyn Fn(usize) -> Box<dyn CollisionEngine>,
    progress: &dyn Fn(),
) -> Result<BatchSpectrum> {
    if batches < 2 {
        return Err(SonineError::InvalidParameter(format!(
            "batch error bars need at least 2 batches, got {batches}"
        )));
    }
    request.validate()?;
    let mut runs = Vec::with_capacity(batches);
    for b in 0..batches {
        let engine = make_engine(b);
        if engine.kind() == EngineKind::Exact {
            return Err(SonineError::InvalidParameter(format!(
                "batch error bars need a statistical engine; the {} engine is exact",
                engine.name()
            )));
        }
        runs.push(assemble(request, engine.as_ref())?);
        progress();
    }
    let nblocks = runs[0].blocks.len();
    for (b, r) in runs.iter().enumerate().skip(1) {
        if r.blocks
            .iter()
            .zip(&runs[0].blocks)
            .all(|(x, y)| x.lambda == y.lambda)
        {
            return Err(SonineError::InvalidParameter(format!(
                "batches 0 and {b} gave identical matrices: the batch engines must be independent"
            )));
        }
    }
    let mut mean_blocks = Vec::with_capacity(nblocks);
    let mut out = Vec::with_capacity(nblocks);
    let bf = batches as f64;
    for k in 0..nblocks {
        let per: Vec<&Block> = runs.iter().map(|r| &r.blocks[k]).collect();
        let mb = mean_block(&per);
        let values = eigenvalues(&mb.lambda)?;
        let mut batch_values = Vec::with_capacity(batches);
        for b in &per {
            let v = eigenvalues(&b.lambda)?;
            let p = pair_eigenvalues(&values, &v)?;
            batch_values.push(p.iter().map(|&j| v[j]).collect::<Vec<c64>>());
        }
        let errors: Vec<[f64; 2]> = (0..values.len())
            .map(|i| {
                let m_re = batch_values.iter().map(|v| v[i].re).sum::<f64>() / bf;
                let m_im = batch_values.iter().map(|v| v[i].im).sum::<f64>() / bf;
                let ss = |f: &dyn Fn(&c64) -> f64, m: f64| {
                    let s2: f64 = batch_values.iter().map(|v| (f(&v[i]) - m).powi(2)).sum();
                    (s2 / (bf * (bf - 1.0))).sqrt()
                };
                [ss(&|z| z.re, m_re), ss(&|z| z.im, m_im)]
            })
            .collect();
        // a conjugate pair of the (real) mean block: batches may mix the partners up (or be
        // real pairs there), so both get the larger error of each part
        let mut errors = errors;
        for i in 0..values.len() {
            if values[i].im > 0.0 {
                if let Some(j) = (0..values.len()).find(|&j| values[j] == values[i].conj()) {
                    let e = [
                        errors[i][0].max(errors[j][0]),
                        errors[i][1].max(errors[j][1]),
                    ];
                    errors[i] = e;
                    errors[j] = e;
                }
            }
        }
        let mut hydro = hydrodynamic_modes(mb.l, &values, runs[0].zeta0);
        for h in &mut hydro {
            h.deviation_err = Some(deviation_error(
                values[h.index],
                h.expected,
                errors[h.index],
            ));
        }
        out.push(BatchBlock {
            l: mb.l,
            values,
            errors,
            batch_values,
            hydrodynamic: hydro,
        });
        mean_blocks.push(mb);
    }
    let first = runs.swap_remove(0);
    Ok(BatchSpectrum {
        assembly: Assembly {
            blocks: mean_blocks,
            ..first
        },
        batches,
        blocks: out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::gauss::GaussEngine;
    use crate::collision::montecarlo::MonteCarloEngine;

    #[test]
    fn pairing_is_one_to_one_and_nearest_first() {
        let r = [c64::new(1.0, 0.0), c64::new(0.0, 0.0), c64::new(-1.0, 0.5)];
        let o = [c64::new(-0.9, 0.4), c64::new(1.1, 0.0), c64::new(0.05, 0.0)];
        assert_eq!(pair_eigenvalues(&r, &o).unwrap(), vec![1, 2, 0]);
        // two candidates near the same reference: the closer one wins, the other takes the rest
        let r = [c64::new(0.0, 0.0), c64::new(0.3, 0.0)];
        let o = [c64::new(0.1, 0.0), c64::new(0.01, 0.0)];
        assert_eq!(pair_eigenvalues(&r, &o).unwrap(), vec![1, 0]);
        assert!(pair_eigenvalues(&r, &o[..1]).is_err());
    }

    /// For a triangular matrix the eigenvalues are the diagonal and, to first order, only the
    /// diagonal errors move them: delta lambda_i = delta A_ii when y_i = x_i = e_i (diagonal A).
    #[test]
    fn first_order_errors_of_a_diagonal_matrix_are_the_diagonal_errors() {
        let a = Mat::from_fn(3, 3, |i, j| if i == j { -(i as f64) } else { 0.0 });
        let err = Mat::from_fn(3, 3, |i, j| 0.01 * (1 + i + 3 * j) as f64);
        let e = eigen(&a).unwrap();
        let f = first_order_errors(&e, &err).unwrap();
        for (i, fi) in f.iter().enumerate() {
            assert!((fi - err[(i, i)]).abs() < 1e-15, "{i}: {fi}");
        }
        assert!(first_order_errors(&e, &Mat::zeros(2, 2)).is_err());
    }

    /// Unit eigenvectors whose largest component is real and positive; a real eigenvalue's
    /// vectors are then real.
    #[test]
    fn eigenvector_phase_is_fixed() {
        let a = Mat::from_fn(3, 3, |i, j| {
            [[-1.0, 0.5, 0.0], [0.2, -2.0, 0.1], [0.0, -0.3, -3.5]][i][j]
        });
        let e = eigen(&a).unwrap();
        for m in [e.right.as_ref().unwrap(), e.left.as_ref().unwrap()] {
            for k in 0..3 {
                let big = (0..3)
                    .max_by(|&x, &y| m[(x, k)].norm().total_cmp(&m[(y, k)].norm()))
                    .unwrap();
                assert!(m[(big, k)].re > 0.0 && m[(big, k)].im == 0.0);
                let nrm: f64 = (0..3).map(|r| m[(r, k)].norm_sqr()).sum();
                assert!((nrm - 1.0).abs() < 1e-14);
                for r in 0..3 {
                    assert!(
                        m[(r, k)].im.abs() < 1e-14,
                        "real eigenvalue, complex vector"
                    );
                }
            }
        }
    }

    #[test]
    fn batch_eigenvalues_refuses_what_has_no_error_bar() {
        let req = AssemblyRequest::first_sonine(3, 0.8, &[1], 3).unwrap();
        let mc = |b: usize| -> Box<dyn CollisionEngine> {
            Box::new(MonteCarloEngine::batch(400, 4, 1, b))
        };
        assert!(batch_eigenvalues(&req, 1, &mc).is_err());
        let gauss = |_: usize| -> Box<dyn CollisionEngine> { Box::new(GaussEngine::default()) };
        assert!(batch_eigenvalues(&req, 4, &gauss).is_err());
        let same = |_: usize| -> Box<dyn CollisionEngine> {
            Box::new(MonteCarloEngine {
                samples: 100,
                seed: 5,
                interaction: Default::default(),
            })
        };
        assert!(batch_eigenvalues(&req, 4, &same).is_err());
        let ok = batch_eigenvalues(&req, 4, &mc).unwrap();
        assert_eq!(ok.blocks[0].batch_values.len(), 4);
        assert_eq!(ok.assembly.engine, "montecarlo");
    }
}
