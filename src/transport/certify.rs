//! Certified coefficients at a fixed basis size N: the raw values at N plus one verdict per
//! quantity from the sequence over the leading sub-blocks n <= N (docs/verdicts.md).

use super::{evaluate, Coefficient, Evaluation, Quantities, Quantity, Status, Verdict};
use crate::collision::{assemble, require_exact, Assembly, AssemblyRequest, CollisionEngine};
use crate::error::{Result, SonineError};
use crate::model::reference::ReferenceState;
use crate::verdict::{Point, Sequence};

/// Coefficients at a fixed basis size N, each with its verdict from the sub-blocks n <= N
/// (docs/verdicts.md): value, error bar and status per requested quantity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Transport {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// Basis size N.
    pub basis: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// zeta0 of the reference state.
    pub zeta0: f64,
    /// One verdict per requested quantity, in the order kappa, mu, eta.
    pub verdicts: Vec<Verdict>,
    /// The raw Galerkin values at N (plateau details, margins, diagnostics, curves).
    pub raw: Evaluation,
}

impl Transport {
    /// The verdict on `q` (None if not requested).
    pub fn verdict(&self, q: Quantity) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| v.quantity == q)
    }
}

/// kappa and mu need a heat-flux function in l = 1: N >= 2 (n = 0 is the momentum mode).
pub fn check_basis(n: usize, q: &Quantities) -> Result<()> {
    if (q.kappa || q.mu) && n < 2 {
        return Err(SonineError::InvalidParameter(
            "kappa and mu need N >= 2: at N = 1 the l = 1 block holds only the momentum function"
                .into(),
        ));
    }
    Ok(())
}

/// Coefficients with verdicts from an assembly at basis size N: the raw values at N plus, per
/// quantity, the verdict of [`crate::verdict::fixed`] on the sequence over the leading sub-blocks
/// n = 1..N (exact truncations of the same blocks, so nothing is assembled again). Green-Kubo
/// curves, if requested, are computed at N only.
pub fn certify(
    asm: &Assembly,
    refs: &ReferenceState,
    q: &Quantities,
    curve_s: Option<&[f64]>,
) -> Result<Transport> {
    let n = asm.basis;
    check_basis(n, q)?;
    let raw = evaluate(asm, refs, q, curve_s)?;
    let qs = q.list();
    let mut points: Vec<Vec<Point>> = vec![Vec::new(); qs.len()];
    for m in 1..n {
        let qm = q.at_basis(m);
        if qm.is_empty() {
            continue;
        }
        let e = evaluate(&asm.truncate(m)?, refs, &qm, None)?;
        for (i, &x) in qs.iter().enumerate() {
            if qm.contains(x) {
                points[i].push(e.point(x));
            }
        }
    }
    let verdicts = qs
        .iter()
        .zip(points)
        .map(|(&x, mut pts)| {
            pts.push(raw.point(x));
            let mut v = crate::verdict::fixed(x, &Sequence::new(asm.theta, pts).with_tail_model());
            if let (Status::NoPlateau, Some(Coefficient::NoPlateau { reason, .. })) =
                (v.status, raw.coefficient(x))
            {
                v.reason = reason.clone();
            }
            v
        })
        .collect();
    Ok(Transport {
        d: asm.d,
        alpha: asm.alpha,
        basis: n,
        theta: asm.theta,
        zeta0: asm.zeta0,
        verdicts,
        raw,
    })
}

fn request(refs: &ReferenceState, basis: usize, theta: f64, q: &Quantities) -> AssemblyRequest {
    AssemblyRequest {
        d: refs.d,
        alpha: refs.alpha,
        reference: refs.clone(),
        blocks: q.blocks(),
        basis,
        theta,
    }
}

/// The requested coefficients at one alpha and a fixed basis size N, each with its value, error
/// bar and verdict (see [`certify`]); assembles only the blocks they need. Needs an exact engine:
/// the verdict compares sub-blocks of the same assembly, which for a statistical engine share its
/// samples (use [`transport_batches`](super::transport_batches) there).
///
/// ```
/// use sonine::collision::gauss::GaussEngine;
/// use sonine::model::reference::ReferenceState;
/// use sonine::transport::{transport, Quantities, Quantity, Status};
/// // elastic hard spheres: kappa* = 1.0252182, the Chapman-Enskog value of the Sonine series
/// // (physics notes, elastic limit); mu* vanishes with the cooling rate
/// let chi = ReferenceState::first_sonine(3, 1.0).unwrap();
/// let q = Quantities { kappa: true, mu: true, eta: false };
/// let t = transport(&chi, 12, 1.0, &q, None, &GaussEngine::default()).unwrap();
/// let kappa = t.verdict(Quantity::Kappa).unwrap();
/// assert_eq!(kappa.status, Status::Converged);
/// assert!(kappa.contains(1.0252182));
/// ```
pub fn transport(
    refs: &ReferenceState,
    basis: usize,
    theta: f64,
    q: &Quantities,
    curve_s: Option<&[f64]>,
    engine: &dyn CollisionEngine,
) -> Result<Transport> {
    require_exact(
        engine,
        "a fixed-N verdict (it compares the sub-blocks N-1, N-2 of one assembly)",
    )?;
    check_basis(basis, q)?;
    let asm = assemble(&request(refs, basis, theta, q), engine)?;
    certify(&asm, refs, q, curve_s)
}

/// The raw coefficients at one basis size, without a verdict (any engine; the low-level route of
/// studies, batch estimates and benchmarks).
pub fn raw(
    refs: &ReferenceState,
    basis: usize,
    theta: f64,
    q: &Quantities,
    curve_s: Option<&[f64]>,
    engine: &dyn CollisionEngine,
) -> Result<Evaluation> {
    check_basis(basis, q)?;
    let asm = assemble(&request(refs, basis, theta, q), engine)?;
    evaluate(&asm, refs, q, curve_s)
}
