//! Convergence of the modes quantities in N and L (docs/modes.md, "Verdicts").
//!
//! The blocks are assembled once at (N1, L1); every smaller (N, L) is an exact truncation. Each
//! quantity q (kinetic critical wavenumbers, NS thresholds, kinetic k^2 coefficients, the
//! Burnett gap) is evaluated on the N-sequence N0..=N1 at L = L1 and on the L-sequence
//! L0..=L1 at N = N1, and judged by the one verdict engine ([`crate::verdict`],
//! docs/verdicts.md): each sequence by [`crate::verdict::judge`] (breakdown flags, end window with
//! the geometric tail, inner windows widened to later values), the two joined by
//! [`crate::verdict::combine`] (the N estimate, its error bar the sum of both, the label graded
//! on the combined relative error). A quantity without a value at any (N, L) is `absent` (the
//! elastic gas has no critical wavenumber). A kinetic - NS difference is made relative to the
//! branch's k^2 coefficient, since the difference itself may vanish (it measures how far the
//! kinetic coefficient departs from NS); the Burnett gap, reported as a coefficient of its own, is
//! made relative to itself.

use super::cz::Sector;
use super::follow::FollowOptions;
use super::ns;
use super::perturbation::expand;
use super::run::{assembly_request, kinetic_critical, ns_coefficients};
use super::ModeOperator;
use crate::collision::{assemble, CollisionEngine};
use crate::error::{Result, SonineError};
use crate::model::reference::ReferenceState;
use crate::verdict::{combine, judge, Point, Sequence, Status, Verdict};
use rayon::prelude::*;

/// What to study.
#[derive(Clone, Debug)]
pub struct ModesStudyRequest {
    /// Reference state.
    pub reference: ReferenceState,
    /// N0..=N1.
    pub basis: (usize, usize),
    /// L0..=L1.
    pub lmax: (usize, usize),
    /// Basis scale theta.
    pub theta: f64,
    /// Step control.
    pub follow: FollowOptions,
}

/// The quantities studied (serialised as their [`ModesQuantity::name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModesQuantity {
    /// Kinetic shear critical wavenumber.
    CriticalShear,
    /// Kinetic longitudinal critical wavenumber.
    CriticalLongitudinal,
    /// NS shear threshold sqrt(zeta0/(2 eta~)).
    NsCriticalShear,
    /// NS longitudinal threshold sqrt(d zeta0/(4(kappa~ - mu~))).
    NsCriticalLongitudinal,
    /// Kinetic k^2 coefficient of a branch starting at k = 0.
    K2(super::perturbation::BranchName),
    /// Kinetic k^2 coefficient minus NS of a branch.
    K2Difference(super::perturbation::BranchName),
    /// Temperature (heat) branch gap: the Burnett cooling coefficient.
    BurnettCooling,
}

impl ModesQuantity {
    /// Output name ("critical_shear", "k2_density", ...).
    pub fn name(&self) -> String {
        match self {
            ModesQuantity::CriticalShear => "critical_shear".into(),
            ModesQuantity::CriticalLongitudinal => "critical_longitudinal".into(),
            ModesQuantity::NsCriticalShear => "ns_critical_shear".into(),
            ModesQuantity::NsCriticalLongitudinal => "ns_critical_longitudinal".into(),
            ModesQuantity::K2(b) => format!("k2_{}", b.name()),
            ModesQuantity::K2Difference(b) => format!("k2_difference_{}", b.name()),
            ModesQuantity::BurnettCooling => "burnett_cooling".into(),
        }
    }
}

impl std::fmt::Display for ModesQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(&self.name())
    }
}

impl serde::Serialize for ModesQuantity {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

/// Study result of one quantity: its verdict and the two sequences it was judged from.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StudiedValue {
    /// The verdict (quantity, status, value, error bar, theta, N window, model, reason).
    #[serde(flatten)]
    pub verdict: Verdict<ModesQuantity>,
    /// Values on the N-sequence at L = L1: (N, value).
    pub by_basis: Vec<(usize, Option<f64>)>,
    /// Values on the L-sequence at N = N1: (L, value).
    pub by_lmax: Vec<(usize, Option<f64>)>,
}

/// A full study.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModesStudy {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// theta.
    pub theta: f64,
    /// zeta0.
    pub zeta0: f64,
    /// N range.
    pub basis: (usize, usize),
    /// L range.
    pub lmax: (usize, usize),
    /// One entry per quantity.
    pub values: Vec<StudiedValue>,
}

impl ModesStudy {
    /// The entry of a quantity.
    pub fn get(&self, q: ModesQuantity) -> Option<&StudiedValue> {
        self.values.iter().find(|v| v.verdict.quantity == q)
    }
}

/// Values of every quantity at one (N, L).
type PointValues = Vec<(ModesQuantity, Option<f64>)>;

/// All quantities at one (N, L).
fn evaluate(
    asm: &crate::collision::Assembly,
    refs: &ReferenceState,
    n: usize,
    l: usize,
    opts: &FollowOptions,
) -> Result<PointValues> {
    let sub = asm.truncate(n)?;
    let t = ns_coefficients(&sub, refs)?;
    let mut out = Vec::new();
    let secs: Vec<Result<PointValues>> = [Sector::Longitudinal, Sector::Shear]
        .par_iter()
        .map(|&sector| {
            let op = ModeOperator::new(&sub, sector, l)?;
            let mut v = Vec::new();
            let (kc, _) = kinetic_critical(&op, opts)?;
            let (qk, qn) = match sector {
                Sector::Shear => (ModesQuantity::CriticalShear, ModesQuantity::NsCriticalShear),
                Sector::Longitudinal => (
                    ModesQuantity::CriticalLongitudinal,
                    ModesQuantity::NsCriticalLongitudinal,
                ),
            };
            v.push((qk, kc));
            v.push((
                qn,
                t.as_ref().and_then(|t| match sector {
                    Sector::Shear => ns::shear_threshold(sub.zeta0, t),
                    Sector::Longitudinal => ns::longitudinal_threshold(sub.d, sub.zeta0, t),
                }),
            ));
            let exps = expand(&op.pencil(), &op.start_modes()?)?;
            let ns_exps = match &t {
                Some(t) => Some(expand(
                    &ns::pencil(sub.d, sector, sub.zeta0, t),
                    &ns::start_modes(sector, sub.zeta0),
                )?),
                None => None,
            };
            for e in &exps {
                v.push((ModesQuantity::K2(e.name), Some(e.lambda2.re)));
                let nsv = ns_exps
                    .as_ref()
                    .and_then(|x| x.iter().find(|y| y.name == e.name))
                    .map(|y| e.lambda2.re - y.lambda2.re);
                v.push((ModesQuantity::K2Difference(e.name), nsv));
            }
            Ok(v)
        })
        .collect();
    for s in secs {
        out.extend(s?);
    }
    let gap = out
        .iter()
        .find(|(q, _)| *q == ModesQuantity::K2Difference(super::BranchName::Temperature))
        .or_else(|| {
            out.iter()
                .find(|(q, _)| *q == ModesQuantity::K2Difference(super::BranchName::Heat))
        })
        .and_then(|x| x.1);
    out.push((ModesQuantity::BurnettCooling, gap));
    Ok(out)
}

/// The verdict of `q` from its N- and L-sequences (module docs); `scale`: magnitude the error
/// bar is made relative to besides the value itself (for a kinetic - NS difference, which may
/// vanish, the branch's k^2 coefficient).
fn judged(
    q: ModesQuantity,
    theta: f64,
    by_n: Vec<(usize, Option<f64>)>,
    by_l: Vec<(usize, Option<f64>)>,
    scale: Option<f64>,
) -> StudiedValue {
    let scale = scale.unwrap_or(0.0);
    let seq = |v: &[(usize, Option<f64>)], index| {
        let points = v.iter().map(|&(n, x)| Point::new(n, x)).collect();
        Sequence::new(theta, points)
            .with_scale(scale)
            .with_index(index)
    };
    let verdict = if by_n.iter().chain(&by_l).all(|x| x.1.is_none()) {
        Verdict::none(q, Status::Absent, "no value at any (N, L)".into())
    } else {
        let n = judge(q, &[seq(&by_n, "N")]);
        let l = judge(q, &[seq(&by_l, "L")]);
        combine(n, &l, scale, ["N", "L"])
    };
    StudiedValue {
        verdict,
        by_basis: by_n,
        by_lmax: by_l,
    }
}

/// Run a study.
pub fn study(req: &ModesStudyRequest, engine: &dyn CollisionEngine) -> Result<ModesStudy> {
    let (n0, n1) = req.basis;
    let (l0, l1) = req.lmax;
    if n0 < 2 || n1 < n0 {
        return Err(SonineError::InvalidParameter(format!(
            "basis range {n0}:{n1} must satisfy 2 <= min <= max"
        )));
    }
    if l0 < 2 || l1 < l0 {
        return Err(SonineError::InvalidParameter(format!(
            "l_max range {l0}:{l1} must satisfy 2 <= min <= max"
        )));
    }
    let asm = assemble(&assembly_request(&req.reference, n1, l1, req.theta), engine)?;
    let mut points: Vec<(usize, usize)> = (n0..=n1).map(|n| (n, l1)).collect();
    points.extend((l0..l1).map(|l| (n1, l)));
    let evals: Vec<Result<PointValues>> = points
        .par_iter()
        .map(|&(n, l)| evaluate(&asm, &req.reference, n, l, &req.follow))
        .collect();
    let evals: Vec<PointValues> = evals.into_iter().collect::<Result<_>>()?;
    let quantities: Vec<ModesQuantity> = evals
        .last()
        .map(|v| v.iter().map(|x| x.0).collect())
        .unwrap_or_default();
    let get = |i: usize, q: ModesQuantity| evals[i].iter().find(|x| x.0 == q).and_then(|x| x.1);
    let nn = n1 - n0 + 1;
    let values = quantities
        .iter()
        .map(|&q| {
            let by_n: Vec<(usize, Option<f64>)> =
                (0..nn).map(|i| (points[i].0, get(i, q))).collect();
            let mut by_l: Vec<(usize, Option<f64>)> = (nn..points.len())
                .map(|i| (points[i].1, get(i, q)))
                .collect();
            by_l.push((l1, get(nn - 1, q)));
            let scale = match q {
                ModesQuantity::K2Difference(b) => get(nn - 1, ModesQuantity::K2(b)),
                _ => None,
            };
            judged(q, req.theta, by_n, by_l, scale)
        })
        .collect();
    Ok(ModesStudy {
        d: req.reference.d,
        alpha: req.reference.alpha,
        theta: req.theta,
        zeta0: req.reference.zeta0,
        basis: req.basis,
        lmax: req.lmax,
        values,
    })
}
