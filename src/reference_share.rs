//! The reference state's share of the error (docs/verdicts.md, "The reference's share").
//!
//! The operator is linearised around a reference state chi that is itself an approximation of
//! the true cooling state: the seed's first-Sonine chi = M (1 + a2 S2) with the linearised a2 of
//! (2.6), or the self-consistent HCS solutions chi_K = M (1 + sum_{k<=K} a_k S_k) (hcs:K). The
//! truncation error bar of a verdict says how well the Galerkin sequence around one chi is
//! converged; it says nothing about chi. This module measures the second part: at the basis
//! scale theta and size N of the verdict's window end, the coefficient is evaluated around every
//! reference state the library offers at that alpha,
//!
//!   sonine1, and hcs:K for every K the HCS study (K = 2..6, [`crate::hcs::study`]) trusts,
//!
//! and the spread max - min of those values is the reference's share, reported next to (not
//! added into) the truncation bar. The HCS study trusts the K of its a_2 verdict's window when
//! that verdict has a value (converged, asymptotic or extrapolated); where the K-expansion itself
//! breaks down (strong dissipation) only hcs:2 is taken, the share is then a lower bound and says
//! so. The collision part is linear in chi's Sonine coefficients, so one quadrature of the
//! components S_0, S_2, ..., S_K ([`crate::collision::tabulation::Components`]) serves every
//! reference exactly; each keeps its own zeta0 in the drift.

use crate::collision::tabulation::ComponentPool;
use crate::collision::CollisionEngine;
use crate::error::Result;
use crate::model::reference::{ReferenceSpec, ReferenceState};
use crate::transport::{evaluate, Quantities, Quantity, Verdict};
use serde::Serialize;

/// Largest K of the HCS study behind the reference set (the default of `sonine hcs`).
pub const HCS_TERMS: usize = 6;

/// Reference states with their names (`sonine1`, `hcs:K`, or the request's own spec).
pub type NamedStates = Vec<(String, ReferenceState)>;

/// One reference state's value of a coefficient at the compared truncation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReferenceValue {
    /// The reference (`sonine1`, `hcs:K`, or the request's own).
    pub reference: String,
    /// The Galerkin value at (theta, N) (None without a plateau there).
    pub value: Option<f64>,
}

/// The reference's share of the error of one coefficient.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReferenceShare {
    /// The coefficient.
    pub quantity: Quantity,
    /// Basis scale of the comparison (the verdict's).
    pub theta: f64,
    /// Basis size of the comparison (the end of the verdict's window).
    pub basis: usize,
    /// The values around each reference state.
    pub values: Vec<ReferenceValue>,
    /// max - min of the values (None with fewer than two values), in the units of the
    /// coefficient (reduced, like the value).
    pub spread: Option<f64>,
    /// The K the HCS study trusts at this alpha (empty: it trusts none, hcs:2 was taken).
    pub hcs_trusted: Vec<usize>,
    /// What the spread covers.
    pub note: String,
}

/// The K of the HCS study's a_2 window, or None when that verdict carries no value.
fn trusted_terms(d: usize, alpha: f64) -> Vec<usize> {
    let Ok(st) = crate::hcs::study(d, alpha, HCS_TERMS, 1.0) else {
        return Vec::new();
    };
    st.verdict
        .verdicts
        .first()
        .filter(|v| v.value.is_some())
        .and_then(|v| v.window)
        .map(|[a, b]| (a..=b).collect())
        .unwrap_or_default()
}

/// The reference states compared at (d, alpha): the request's own `main` first, then sonine1
/// and hcs:K for the trusted K (hcs:2 when none is trusted), without repeats. Returns the
/// states with their names and the trusted K.
pub fn reference_set(
    main: &ReferenceState,
    main_spec: &ReferenceSpec,
) -> Result<(NamedStates, Vec<usize>)> {
    let (d, alpha) = (main.d, main.alpha);
    let trusted = trusted_terms(d, alpha);
    let mut specs = vec![ReferenceSpec::FirstSonine];
    let ks: Vec<usize> = if trusted.is_empty() {
        vec![2]
    } else {
        trusted.clone()
    };
    specs.extend(ks.into_iter().map(|terms| ReferenceSpec::Hcs { terms }));
    let mut out = vec![(main_spec.to_string(), main.clone())];
    for s in specs {
        let name = s.to_string();
        if out.iter().any(|(n, _)| *n == name) {
            continue;
        }
        // a K whose Newton iteration fails is left out (the HCS study reports it)
        if let Ok(r) = crate::hcs::reference_state(&s, d, alpha) {
            out.push((name, r));
        }
    }
    Ok((out, trusted))
}

/// The Sonine indices of every state of `set` (sorted), for the pool of the study.
pub fn indices(set: &[(String, ReferenceState)]) -> Vec<usize> {
    let mut ks: Vec<usize> = set
        .iter()
        .flat_map(|(_, r)| r.components().into_iter().map(|c| c.0))
        .collect();
    ks.sort_unstable();
    ks.dedup();
    ks
}

/// The reference's share of every verdict that carries a value, theta and window (module docs);
/// verdicts without one get no share. `set` comes from [`reference_set`] (its first state is
/// the one the verdicts were computed around) and `trusted` with it. The component quadratures
/// come from `pool` (the study's, see [`crate::convergence::auto_pooled`]) where it covers the
/// (block, theta, N), otherwise they are made and kept there.
pub fn reference_share(
    set: &[(String, ReferenceState)],
    trusted: &[usize],
    verdicts: &[Verdict],
    pool: &mut ComponentPool,
    engine: &dyn CollisionEngine,
) -> Result<Vec<ReferenceShare>> {
    let Some((_, main)) = set.first() else {
        return Ok(Vec::new());
    };
    let note = if trusted.is_empty() {
        "spread over sonine1 and hcs:2 only: the HCS K-study does not settle at this alpha, so the \
         share is a lower bound"
            .to_string()
    } else {
        format!(
            "spread over sonine1 and hcs:{}..{} (the K the HCS study trusts)",
            trusted[0],
            trusted[trusted.len() - 1]
        )
    };
    let mut shares = Vec::new();
    for v in verdicts {
        let (Some(_), Some(theta), Some([_, n])) = (v.value, v.theta, v.window) else {
            continue;
        };
        let q = v.quantity;
        let l = q.block();
        if pool.find(main, l, theta, n).is_none() {
            pool.assembly(main, &[l], n, theta, engine)?;
        }
        let comps = pool.find(main, l, theta, n).expect("just assembled");
        let only = Quantities::only(q);
        let values = set
            .iter()
            .map(|(name, r)| {
                let asm = comps.assemble(r, &[l], n)?;
                let e = evaluate(&asm, r, &only, None)?;
                Ok(ReferenceValue {
                    reference: name.clone(),
                    value: e.coefficient(q).and_then(|c| c.value()),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let xs: Vec<f64> = values.iter().filter_map(|v| v.value).collect();
        let spread = (xs.len() >= 2).then(|| {
            xs.iter().cloned().fold(f64::MIN, f64::max)
                - xs.iter().cloned().fold(f64::MAX, f64::min)
        });
        shares.push(ReferenceShare {
            quantity: q,
            theta,
            basis: n,
            values,
            spread,
            hcs_trusted: trusted.to_vec(),
            note: note.clone(),
        });
    }
    Ok(shares)
}
