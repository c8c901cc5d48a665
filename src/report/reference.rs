//! The reference state a report linearises around, and that reference's part of the error
//! (docs/verdicts.md, "The reference part").
//!
//! The operator is linearised around a state chi that approximates the true homogeneous cooling
//! state. The default ([`ReferenceChoice::Best`]) is the best cooling state the library can
//! certify at (d, alpha):
//!
//! - hcs:K, the self-consistent Galerkin HCS with K = the end of the a_2 window of the HCS study
//!   in K (K <= [`HCS_TERMS`]), where that study gives a_2 a value;
//! - elsewhere (strong dissipation, where the truncated HCS equations stop settling) the measured
//!   Sonine moments a_2..a_m of the DSMC cooling state, interpolated in alpha from the committed
//!   table ([`crate::hcs_moments`]) with their standard errors, m the largest count <= 6 whose
//!   chi = M (1 + sum a_k S_k) is positive.
//!
//! The part of the error the reference carries is that of the reference used, at the basis scale
//! theta and size N of the truncation verdict's window:
//!
//! - hcs:K: max over the neighbours K' = K - 1, K + 1 (those that solve) of |x_K' - x_K|;
//! - radial:K (the exact a_2..a_K of the radial cooling state, [`crate::hcs_radial`]): the same
//!   over K' = K - 1, K + 1 (K' <= 20), the truncation of the series sum_k a_k G_k of the
//!   blocks in the exact moments;
//! - moments a_2..a_m: the bound |x(a_2..a_m) - x(a_2..a_(m-1))| (truncation in the number of
//!   moments) and, with measured moments, the statistical part
//!   sqrt(sum_k (x(a + sigma_k e_k) - x(a))^2) (the moments' standard errors propagated; the
//!   blocks are linear in a_k);
//! - sonine1 (the seed's convention): |x_sonine1 - x_best| plus the best reference's own part,
//!   since it answers the Boltzmann question only that well.
//!
//! A neighbour that cannot be built (no Newton solution) is reported with its error; when no
//! neighbour can be built the part is named missing, never taken as zero.
//!
//! The temperature eigenvalue of the l = 0 block, exactly -zeta0/2 for a cooling state of the
//! operator, is checked at N = [`TEMPERATURE_BASIS`], theta = 1: its distance measures how far
//! the reference is from a cooling state of the operator, and is flagged above
//! [`TEMPERATURE_FLAG`] zeta0/2.

use crate::collision::tabulation::ComponentPool;
use crate::collision::CollisionEngine;
use crate::error::{Result, SonineError};
use crate::model::reference::{chihat_is_positive, ReferenceSpec, ReferenceState, MAX_MOMENTS};
use crate::transport::{evaluate, Quantities, Quantity, Verdict};
use serde::Serialize;

/// Largest K of the HCS study that chooses the default hcs:K.
pub const HCS_TERMS: usize = 6;
/// Basis size of the temperature-eigenvalue check (l = 0 block, theta = 1).
pub const TEMPERATURE_BASIS: usize = 8;
/// Relative distance |lambda_T + zeta0/2|/(zeta0/2) above which the temperature check is
/// flagged: the reference is then visibly not a cooling state of the operator.
pub const TEMPERATURE_FLAG: f64 = 1e-2;

/// Which reference state a request linearises around.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceChoice {
    /// The best cooling state the library certifies at (d, alpha) (module docs).
    Best,
    /// The given specification (`sonine1`, `hcs:K`, `moments:a2,...`).
    Given(ReferenceSpec),
    /// Measured Sonine moments a_2, ..., a_(len+1) with their standard errors (a simulation's
    /// own cooling state): the state `moments:a2,...`, whose reference part propagates the
    /// errors (module docs) as for the default's table moments.
    Measured {
        /// a_2, a_3, ... in the first `len` entries.
        a: [f64; MAX_MOMENTS],
        /// Their standard errors.
        err: [f64; MAX_MOMENTS],
        /// Number of moments (1..=[`MAX_MOMENTS`]).
        len: usize,
    },
}

impl std::str::FromStr for ReferenceChoice {
    type Err = SonineError;
    /// `best` or any [`ReferenceSpec`].
    fn from_str(s: &str) -> Result<Self> {
        if s.trim() == "best" {
            return Ok(ReferenceChoice::Best);
        }
        s.parse().map(ReferenceChoice::Given)
    }
}

impl std::fmt::Display for ReferenceChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReferenceChoice::Best => f.write_str("best"),
            ReferenceChoice::Given(s) => write!(f, "{s}"),
            ReferenceChoice::Measured { a, len, .. } => write!(f, "{}", moments_spec(&a[..*len])),
        }
    }
}

/// The reference used at one (d, alpha).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Chosen {
    /// The specification used (for the default: hcs:K or moments:...).
    pub spec: ReferenceSpec,
    /// The state.
    #[serde(skip)]
    pub state: ReferenceState,
    /// Whether it is the library's default (the best certified cooling state).
    pub default: bool,
    /// Why this reference (for the default: which rule chose it).
    pub why: String,
    /// Standard errors of a_2.. of measured moments (the table's), None otherwise.
    pub moments_err: Option<Vec<f64>>,
}

/// The moments a_2..a_m of `a` with m the largest count whose chi is positive.
fn positive_prefix(d: usize, a: &[f64]) -> usize {
    (1..=a.len().min(MAX_MOMENTS))
        .rev()
        .find(|&m| chihat_is_positive(d, &a[..m]))
        .unwrap_or(0)
}

fn moments_spec(a: &[f64]) -> ReferenceSpec {
    let mut v = [0.0; MAX_MOMENTS];
    v[..a.len()].copy_from_slice(a);
    ReferenceSpec::Moments { a: v, len: a.len() }
}

/// The best certified cooling state at (d, alpha) (module docs).
///
/// Errors: invalid d or alpha; alpha outside the moments table where the HCS study does not
/// settle (one line naming the range).
pub fn best(d: usize, alpha: f64) -> Result<Chosen> {
    let st = crate::hcs::study(d, alpha, HCS_TERMS, 1.0)?;
    let a2 = st.verdict.verdicts.first();
    if let Some(v) = a2.filter(|v| v.value.is_some()) {
        if let Some([_, k]) = v.window {
            let spec = ReferenceSpec::Hcs { terms: k };
            let state = crate::hcs::reference_state(&spec, d, alpha)?;
            return Ok(Chosen {
                spec,
                state,
                default: true,
                why: format!(
                    "default: hcs:{k}, the end of the a2 window of the HCS study in K <= {HCS_TERMS} ({} a2 = {:.6} +- {:.1e})",
                    v.status,
                    v.value.unwrap_or(f64::NAN),
                    v.error.unwrap_or(f64::NAN)
                ),
                moments_err: None,
            });
        }
    }
    let why_not = a2.map_or_else(|| "no a2 verdict".to_string(), |v| v.status.to_string());
    let m = crate::hcs_moments::measured_moments(d, alpha).map_err(|e| {
        SonineError::InvalidParameter(format!(
            "the default reference at d = {d}, alpha = {alpha}: the HCS study in K does not settle ({why_not}) and {e}; give --reference sonine1 or hcs:K"
        ))
    })?;
    let k = positive_prefix(d, &m.a);
    if k == 0 {
        return Err(SonineError::InvalidParameter(format!(
            "the default reference at d = {d}, alpha = {alpha}: the measured moments give no positive chi"
        )));
    }
    let spec = moments_spec(&m.a[..k]);
    let state = crate::hcs::reference_state(&spec, d, alpha)?;
    Ok(Chosen {
        spec,
        state,
        default: true,
        why: format!(
            "default: the DSMC cooling state's moments a2..a{} (the committed table, interpolated in alpha), since the HCS study in K <= {HCS_TERMS} is {why_not}",
            k + 1
        ),
        moments_err: Some(m.err[..k].to_vec()),
    })
}

/// The reference of `choice` at (d, alpha), validated before any assembly.
///
/// Errors: invalid d or alpha; a `moments:` spec with a non-positive chi; hcs:K without a
/// Newton solution (one line naming K and the failure); see [`best`].
pub fn choose(choice: &ReferenceChoice, d: usize, alpha: f64) -> Result<Chosen> {
    match choice {
        ReferenceChoice::Best => best(d, alpha),
        ReferenceChoice::Given(spec) => {
            spec.validate(d)?;
            let state = crate::hcs::reference_state(spec, d, alpha).map_err(|e| match spec {
                ReferenceSpec::Hcs { terms } => SonineError::NoConvergence(format!(
                    "reference hcs:{terms} at d = {d}, alpha = {alpha} cannot be built: {e}"
                )),
                ReferenceSpec::Radial { terms } => SonineError::NoConvergence(format!(
                    "reference radial:{terms} at d = {d}, alpha = {alpha} cannot be built: {e}"
                )),
                _ => e,
            })?;
            Ok(Chosen {
                spec: *spec,
                state,
                default: false,
                why: format!("given: {spec}"),
                moments_err: None,
            })
        }
        ReferenceChoice::Measured { a, err, len } => {
            if !(1..=MAX_MOMENTS).contains(len)
                || err[..*len].iter().any(|e| !(e.is_finite() && *e >= 0.0))
            {
                return Err(SonineError::InvalidParameter(format!(
                    "measured reference: give 1..={MAX_MOMENTS} moments with finite non-negative standard errors"
                )));
            }
            let spec = moments_spec(&a[..*len]);
            spec.validate(d)?;
            let state = crate::hcs::reference_state(&spec, d, alpha)?;
            Ok(Chosen {
                spec,
                state,
                default: false,
                why: format!("measured moments {spec} with their standard errors"),
                moments_err: Some(err[..*len].to_vec()),
            })
        }
    }
}

/// Why the inelastic Maxwell model's reference part is zero.
pub const MAXWELL_EXACT: &str = "exact: the inelastic Maxwell model's blocks are triangular in the Sonine basis, so kappa*, mu*, eta* see the reference only through a2, which is exact (docs/theory.md section 13)";

/// The inelastic Maxwell model's reference at (d, alpha): chi = M (1 + a2 S2) with its exact a2
/// and zeta0 ([`crate::references::maxwell::maxwell`]), shown as `moments:a2`.
///
/// Errors: invalid d or alpha.
pub fn maxwell(d: usize, alpha: f64) -> Result<Chosen> {
    let cf = crate::references::maxwell::maxwell(d, alpha)?;
    Ok(Chosen {
        spec: moments_spec(&[cf.a2]),
        state: ReferenceState::custom(d, alpha, vec![cf.a2], cf.zeta0)?,
        default: true,
        why: "inelastic Maxwell model: the exact a2 and zeta0".to_string(),
        moments_err: None,
    })
}

/// A reference part that is exactly zero (an exact reference), for every verdict with a value.
pub fn exact_parts(verdicts: &[Verdict], note: &str) -> Vec<ReferencePart> {
    verdicts
        .iter()
        .filter_map(|v| {
            let (Some(x), Some(theta), Some([_, n])) = (v.value, v.theta, v.window) else {
                return None;
            };
            Some(ReferencePart {
                quantity: v.quantity,
                theta,
                basis: n,
                value: Some(x),
                values: Vec::new(),
                bound: Some(0.0),
                statistical: None,
                missing: None,
                note: note.to_string(),
            })
        })
        .collect()
}

/// What a variant reference state is for in the reference part.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// hcs:K' or radial:K' with K' = K +- 1.
    Neighbour,
    /// moments a_2..a_(m-1): one moment fewer.
    FewerMoments,
    /// moments with a_k raised by its standard error (statistical propagation).
    Shifted {
        /// Sonine index k.
        k: usize,
    },
    /// The best certified reference (the distance of sonine1 or of a given state from it).
    Best,
    /// A variant of the best reference (its own part).
    OfBest,
}

/// One variant reference state (module docs), or why it cannot be built.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Variant {
    /// Its name (`hcs:7`, `moments:...`).
    pub name: String,
    /// What it is for.
    pub role: Role,
    /// The state (None: it cannot be built, see `error`).
    #[serde(skip)]
    pub state: Option<ReferenceState>,
    /// Why it cannot be built.
    pub error: Option<String>,
}

fn variant(spec: ReferenceSpec, role: Role, d: usize, alpha: f64) -> Variant {
    let r = spec
        .validate(d)
        .and_then(|_| crate::hcs::reference_state(&spec, d, alpha));
    Variant {
        name: spec.to_string(),
        role,
        error: r.as_ref().err().map(|e| e.to_string()),
        state: r.ok(),
    }
}

fn own_variants(c: &Chosen, role_of: impl Fn(Role) -> Role) -> Vec<Variant> {
    let (d, alpha) = (c.state.d, c.state.alpha);
    match c.spec {
        ReferenceSpec::Hcs { terms } => {
            let mut v = Vec::new();
            if terms > 2 {
                v.push(ReferenceSpec::Hcs { terms: terms - 1 });
            }
            v.push(ReferenceSpec::Hcs { terms: terms + 1 });
            v.into_iter()
                .map(|s| variant(s, role_of(Role::Neighbour), d, alpha))
                .collect()
        }
        ReferenceSpec::Radial { terms } => {
            let mut v = Vec::new();
            if terms > 2 {
                v.push(ReferenceSpec::Radial { terms: terms - 1 });
            }
            if terms < crate::model::reference::MAX_RADIAL_TERMS {
                v.push(ReferenceSpec::Radial { terms: terms + 1 });
            }
            v.into_iter()
                .map(|s| variant(s, role_of(Role::Neighbour), d, alpha))
                .collect()
        }
        ReferenceSpec::Moments { a, len } => {
            let mut v = Vec::new();
            if len > 1 {
                v.push(variant(
                    moments_spec(&a[..len - 1]),
                    role_of(Role::FewerMoments),
                    d,
                    alpha,
                ));
            } else {
                v.push(variant(
                    ReferenceSpec::Hcs { terms: 2 },
                    role_of(Role::FewerMoments),
                    d,
                    alpha,
                ));
            }
            if let Some(err) = &c.moments_err {
                for (i, s) in err.iter().enumerate() {
                    let mut b = a;
                    b[i] += s;
                    v.push(variant(
                        moments_spec(&b[..len]),
                        role_of(Role::Shifted { k: i + 2 }),
                        d,
                        alpha,
                    ));
                }
            }
            v
        }
        ReferenceSpec::FirstSonine => Vec::new(),
    }
}

/// The variant states the reference part of `chosen` needs (module docs); for sonine1 the best
/// reference and its own variants (`best`, computed by the caller with [`best`]).
pub fn variants(chosen: &Chosen, best: Option<&Chosen>) -> Vec<Variant> {
    match chosen.spec {
        ReferenceSpec::FirstSonine => match best {
            Some(b) => {
                let mut v = vec![Variant {
                    name: b.spec.to_string(),
                    role: Role::Best,
                    state: Some(b.state.clone()),
                    error: None,
                }];
                v.extend(own_variants(b, |_| Role::OfBest));
                v
            }
            None => Vec::new(),
        },
        _ => own_variants(chosen, |r| r),
    }
}

/// The Sonine indices of a state and its variants (sorted), for the component pool.
pub fn indices(chosen: &ReferenceState, variants: &[Variant]) -> Vec<usize> {
    let mut ks: Vec<usize> = std::iter::once(chosen)
        .chain(variants.iter().filter_map(|v| v.state.as_ref()))
        .flat_map(|r| r.components().into_iter().map(|c| c.0))
        .collect();
    ks.sort_unstable();
    ks.dedup();
    ks
}

/// One variant's value of a coefficient at the compared truncation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantValue {
    /// The variant's name.
    pub reference: String,
    /// What it is for.
    pub role: Role,
    /// The Galerkin value at (theta, N) (None without a plateau there, or not built).
    pub value: Option<f64>,
    /// Why there is no value (the state could not be built, or no plateau).
    pub error: Option<String>,
}

/// The reference's part of one coefficient's error (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReferencePart {
    /// The coefficient.
    pub quantity: Quantity,
    /// Basis scale of the comparison (the verdict's).
    pub theta: f64,
    /// Basis size of the comparison (the end of the verdict's window).
    pub basis: usize,
    /// The Galerkin value around the reference used at (theta, N).
    pub value: Option<f64>,
    /// The variants' values.
    pub values: Vec<VariantValue>,
    /// The bound part (neighbours in K, one moment fewer, distance from the best reference);
    /// reduced units, like the value.
    pub bound: Option<f64>,
    /// The statistical part (one standard error: the measured moments' bars propagated).
    pub statistical: Option<f64>,
    /// Why the part is not known (None: known).
    pub missing: Option<String>,
    /// How the part was formed.
    pub note: String,
}

/// The reference part of every verdict with a value, theta and window; verdicts without one get
/// none. The component quadratures come from `pool` where it covers the (block, theta, N),
/// otherwise they are made and kept there.
pub fn reference_parts(
    chosen: &Chosen,
    variants: &[Variant],
    verdicts: &[Verdict],
    pool: &mut ComponentPool,
    engine: &dyn CollisionEngine,
) -> Result<Vec<ReferencePart>> {
    let mut out = Vec::new();
    for v in verdicts {
        let (Some(_), Some(theta), Some([_, n])) = (v.value, v.theta, v.window) else {
            continue;
        };
        let q = v.quantity;
        let l = q.block();
        let main = &chosen.state;
        if pool.find(main, l, theta, n).is_none() {
            pool.assembly(main, &[l], n, theta, engine)?;
        }
        let comps = pool.find(main, l, theta, n).expect("just assembled");
        let only = Quantities::only(q);
        let at = |r: &ReferenceState| -> Result<Option<f64>> {
            let asm = comps.assemble(r, &[l], n)?;
            let e = evaluate(&asm, r, &only, None)?;
            Ok(e.coefficient(q).and_then(|c| c.value()))
        };
        let x0 = at(main)?;
        let values = variants
            .iter()
            .map(|var| {
                Ok(match &var.state {
                    None => VariantValue {
                        reference: var.name.clone(),
                        role: var.role,
                        value: None,
                        error: var.error.clone(),
                    },
                    Some(r) => {
                        let x = at(r)?;
                        VariantValue {
                            reference: var.name.clone(),
                            role: var.role,
                            value: x,
                            error: x.is_none().then(|| "no plateau at (theta, N)".to_string()),
                        }
                    }
                })
            })
            .collect::<Result<Vec<_>>>()?;
        out.push(combine(chosen, q, theta, n, x0, values));
    }
    Ok(out)
}

/// The part from the variants' values (module docs).
fn combine(
    chosen: &Chosen,
    q: Quantity,
    theta: f64,
    n: usize,
    x0: Option<f64>,
    values: Vec<VariantValue>,
) -> ReferencePart {
    let dist = |pred: &dyn Fn(Role) -> bool, from: Option<f64>| -> Option<f64> {
        let from = from?;
        values
            .iter()
            .filter(|v| pred(v.role))
            .filter_map(|v| v.value)
            .map(|x| (x - from).abs())
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
    };
    let shifted = |from: Option<f64>, pred: &dyn Fn(Role) -> bool| -> Option<f64> {
        let from = from?;
        let d2: Vec<f64> = values
            .iter()
            .filter(|v| pred(v.role))
            .filter_map(|v| v.value)
            .map(|x| (x - from).powi(2))
            .collect();
        (!d2.is_empty()).then(|| d2.iter().sum::<f64>().sqrt())
    };
    let is_own = |r: Role| matches!(r, Role::Neighbour | Role::FewerMoments);
    let is_shift = |r: Role| matches!(r, Role::Shifted { .. });
    let (bound, statistical, missing, note) = match chosen.spec {
        ReferenceSpec::FirstSonine => {
            let best = values
                .iter()
                .find(|v| v.role == Role::Best)
                .and_then(|v| v.value);
            let own = dist(&|r| r == Role::OfBest, best);
            let d = dist(&|r| r == Role::Best, x0);
            match (d, own) {
                (Some(d), Some(o)) => (
                    Some(d + o),
                    None,
                    None,
                    "|x(sonine1) - x(best)| plus the best reference's own part".to_string(),
                ),
                _ => (
                    None,
                    None,
                    Some("the best reference or its neighbours have no value here".to_string()),
                    "sonine1 against the best reference".to_string(),
                ),
            }
        }
        ReferenceSpec::Hcs { terms } => {
            let b = dist(&is_own, x0);
            (
                b,
                None,
                b.is_none()
                    .then(|| format!("no neighbour of hcs:{terms} has a value")),
                format!("max |x(hcs:K') - x(hcs:{terms})| over K' = {terms} +- 1"),
            )
        }
        ReferenceSpec::Radial { terms } => {
            let b = dist(&is_own, x0);
            (
                b,
                None,
                b.is_none()
                    .then(|| format!("no neighbour of radial:{terms} has a value")),
                format!(
                    "max |x(radial:K') - x(radial:{terms})| over K' = {terms} +- 1 (the truncation of the exact moments' series)"
                ),
            )
        }
        ReferenceSpec::Moments { len, .. } => {
            let b = dist(&is_own, x0);
            let s = shifted(x0, &is_shift);
            let measured = chosen.moments_err.is_some();
            let missing = if b.is_none() {
                Some("the reference with one moment fewer has no value".to_string())
            } else if !measured && !chosen.default {
                Some(
                    "the given moments carry no error bars: their own uncertainty is not included"
                        .to_string(),
                )
            } else {
                None
            };
            (
                b,
                s,
                missing,
                format!(
                    "|x(a2..a{}) - x(a2..a{})| (moments' truncation){}",
                    len + 1,
                    len,
                    if measured {
                        " and the moments' standard errors propagated (statistical)"
                    } else {
                        ""
                    }
                ),
            )
        }
    };
    ReferencePart {
        quantity: q,
        theta,
        basis: n,
        value: x0,
        values,
        bound,
        statistical,
        missing,
        note,
    }
}

/// The temperature eigenvalue of the l = 0 block around a reference (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TemperatureCheck {
    /// Basis size of the l = 0 block.
    pub basis: usize,
    /// Basis scale.
    pub theta: f64,
    /// The eigenvalue closest to -zeta0/2 [re, im] (units v0/l).
    pub eigenvalue: [f64; 2],
    /// Its exact value -zeta0/2 for a cooling state of the operator.
    pub exact: f64,
    /// |eigenvalue - exact|.
    pub distance: f64,
    /// distance/(zeta0/2) (None at zeta0 <= 2e-12, the elastic limit).
    pub relative: Option<f64>,
    /// Whether `relative` exceeds [`TEMPERATURE_FLAG`].
    pub flagged: bool,
}

/// The temperature-eigenvalue check of `reference` (module docs), its l = 0 block from `pool`.
pub fn temperature_check(
    reference: &ReferenceState,
    pool: &mut ComponentPool,
    engine: &dyn CollisionEngine,
) -> Result<TemperatureCheck> {
    let asm = pool.assembly(reference, &[0], TEMPERATURE_BASIS, 1.0, engine)?;
    let b = asm
        .block(0)
        .ok_or_else(|| SonineError::InvalidParameter("no l = 0 block".into()))?;
    let vals = crate::spectrum::eigenvalues(&b.lambda)?;
    let modes = crate::spectrum::hydrodynamic_modes(0, &vals, reference.zeta0);
    let t = modes
        .iter()
        .find(|m| m.mode == crate::spectrum::HydroKind::Temperature)
        .ok_or_else(|| SonineError::InvalidParameter("no temperature mode".into()))?;
    let half = 0.5 * reference.zeta0;
    // at alpha = 1 zeta0 vanishes (to rounding): no relative distance there
    let relative = (half > 1e-12).then(|| t.deviation / half);
    Ok(TemperatureCheck {
        basis: TEMPERATURE_BASIS,
        theta: 1.0,
        eigenvalue: t.found,
        exact: t.expected,
        distance: t.deviation,
        relative,
        flagged: relative.is_some_and(|r| r > TEMPERATURE_FLAG),
    })
}
