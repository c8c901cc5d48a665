//! Alpha sweeps at fixed N and theta: tabulated in beta when that is cheaper, each point
//! certified like [`super::transport`].

use super::{certify, check_basis, transport, Quantities, Transport};
use crate::collision::{require_exact, CollisionEngine};
use crate::error::Result;
use crate::model::reference::ReferenceState;

/// Transport coefficients with verdicts for many reference states (an alpha sweep at fixed N and
/// theta; see [`certify`]). When the sweep has more points than the Chebyshev nodes an exact
/// tabulation in beta needs (2(N-1) + l + 1, see [`crate::collision::tabulation`]), the blocks
/// are tabulated once and evaluated per alpha; otherwise every alpha is assembled directly. The
/// two routes agree to rounding, and the truncation to the sub-blocks is exact on either. All
/// states must share d, the Sonine indices and the expansion scale. Needs an exact engine
/// (interpolating noisy matrices would hide their errors).
pub fn sweep(
    refs: &[ReferenceState],
    basis: usize,
    theta: f64,
    q: &Quantities,
    curve_s: Option<&[f64]>,
    engine: &dyn CollisionEngine,
) -> Result<Vec<Transport>> {
    use crate::collision::tabulation::{node_count, Sweep};
    use rayon::prelude::*;
    require_exact(
        engine,
        "an alpha sweep (beta tabulation and fixed-N verdicts)",
    )?;
    let Some(first) = refs.first() else {
        return Ok(Vec::new());
    };
    check_basis(basis, q)?;
    let blocks = q.blocks();
    let nodes = blocks
        .iter()
        .map(|&l| node_count(l, basis))
        .max()
        .unwrap_or(1);
    if refs.len() <= nodes {
        return refs
            .par_iter()
            .map(|r| transport(r, basis, theta, q, curve_s, engine))
            .collect();
    }
    let table = Sweep::new(first, &blocks, basis, theta, engine)?;
    refs.par_iter()
        .map(|r| {
            let asm = table.assemble(r)?;
            certify(&asm, r, q, curve_s)
        })
        .collect()
}
