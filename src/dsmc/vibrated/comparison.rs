//! What the simulated vibrated gas is compared with: the theoretical mu* at (d, alpha), the
//! starting point of a Navier-Stokes profile above the wall's boundary layer, the criterion that
//! says whether the gas at the temperature minimum is hydrodynamic enough for its mu* to be read
//! as a Navier-Stokes coefficient ([`navier_stokes_validity`], [`MAX_KNUDSEN_AT_MINIMUM`]), and
//! mu* with its printed bar ([`mu_star_bar`]: statistical part and estimator spread).
//!
//! The Navier-Stokes profile itself is solved by the profile module; the simulator does not
//! depend on it. [`interior_start`] gives the boundary data on plain numbers (z~, T~, n~ of the
//! simulated profile at the first bin centre with [`NS_START_MEAN_FREE_PATHS`] local mean free
//! paths of gas below it, int_0^z n~ dz~ >= that number, the local mean free path in z~ units
//! being 1/n~), and the command line solves the profile from there
//! (`sonine dsmc vibrated`, key `ns_profile`).

use super::ProfilePoint;
use crate::error::{Result, SonineError};
use crate::uncertainty::{Bound, Measured, Statistic, Uncertainty};
use serde::Serialize;

/// Theoretical mu* (and kappa*) at one (d, alpha) to set next to the measured value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MuStarReferences {
    /// mu* of the full linearised operator (the transport report's value around the best
    /// certified cooling state, [`crate::coefficients::full_operator`]); None when the study
    /// gives no value.
    pub full_operator: Option<f64>,
    /// Total bar of `full_operator` (truncation, reference and rounding parts).
    pub full_operator_err: Option<f64>,
    /// kappa* of the full operator (same study).
    pub kappa_full_operator: Option<f64>,
    /// Standard first-Sonine mu* (Brey, Dufty, Kim, Santos 1998).
    pub first_sonine: f64,
    /// Single-eigenvalue approximation, seed (4.13).
    pub single_eigenvalue: f64,
}

/// mu* references at (d, alpha): full operator (certified, with its error bar), first Sonine and
/// the seed's (4.13).
pub fn mu_star_references(d: usize, alpha: f64) -> Result<MuStarReferences> {
    use crate::report::reference::ReferenceChoice;
    let full = crate::coefficients::full_operator(d, alpha, &ReferenceChoice::Best).ok();
    Ok(MuStarReferences {
        full_operator: full.as_ref().map(|(_, m, _)| m.value),
        full_operator_err: full.as_ref().and_then(|(_, m, _)| m.error),
        kappa_full_operator: full.as_ref().map(|(k, _, _)| k.value),
        first_sonine: crate::references::first_sonine(d, alpha)?.mu_star,
        single_eigenvalue: crate::references::single_eigenvalue(d, alpha)?.mu_star,
    })
}

/// Mean free paths of gas below the starting height of [`interior_start`].
pub const NS_START_MEAN_FREE_PATHS: f64 = 2.0;

/// Boundary data of a Navier-Stokes profile started inside the simulated gas (scaled units of
/// the simulated profile: z~ = z m g/T_wall, T~ = T/T_wall, n~ = n sigma^(d-1) T_wall/(m g),
/// T_wall the temperature extrapolated to the wall, [`super::SCALED_UNITS`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InteriorStart {
    /// Height z~: the first bin centre with at least [`NS_START_MEAN_FREE_PATHS`] mean free
    /// paths of gas below the top of its bin.
    pub z: f64,
    /// Simulated T~ there.
    pub temperature: f64,
    /// Simulated n~ there.
    pub density: f64,
}

/// The starting point above the wall's Knudsen layer: the first bin of `scaled` (the simulated
/// profile in scaled units, bins from the wall up) with int_0^{z_hi} n~ dz~ >=
/// [`NS_START_MEAN_FREE_PATHS`] and positive n~, T~.
///
/// Errors: [`SonineError::InvalidParameter`] when the profile holds too little gas.
pub fn interior_start(scaled: &[ProfilePoint]) -> Result<InteriorStart> {
    let mut below = 0.0;
    for p in scaled {
        below += p.n * (p.z_hi - p.z_lo);
        if below >= NS_START_MEAN_FREE_PATHS && p.n > 0.0 && p.t > 0.0 {
            return Ok(InteriorStart {
                z: p.z,
                temperature: p.t,
                density: p.n,
            });
        }
    }
    Err(SonineError::InvalidParameter(
        "simulated profile has too little gas for a start above the boundary layer".into(),
    ))
}

/// Largest local Knudsen number Kn = l m g/T_m at the temperature minimum (l = 1/(c_d n
/// sigma^(d-1)) the hard-sphere mean free path, T_m/(m g) the local scale height; pressure
/// balance makes it 1/(c_d p~) with p~ the scaled weight of the column above) for which a run's
/// mu* is read as the Navier-Stokes coefficient. Beyond it the verdict flags the run.
///
/// Why 0.45: Navier-Stokes itself puts the minimum at a Kn of (d, alpha) alone, whatever Nz
/// (scale invariance of the profile above z_m): 0.31-0.34 at d = 2 and 0.40-0.48 at d = 3 for
/// alpha in [0.7, 0.95] (`sonine profile`, notebooks/dsmc.ipynb), so no vibrated column probes a
/// smaller Kn at its minimum. 0.45 keeps the columns whose minimum is as hydrodynamic as the
/// system allows (Nz >= 4 at d = 2, Nz >= 2-4 at d = 3 in the committed scan) and rejects the
/// thin columns (Nz = 1: Kn 0.6-1.0) and the collapsed layer (d = 3, alpha = 0.9, Nz = 7:
/// Kn = 2.5 +- 0.6, mu* at 0.22 of the full operator). The criterion is applied to the
/// estimate; its bar is reported next to it. It was the notebook's selection for the seed's
/// Fig. 4 before it became the library's.
pub const MAX_KNUDSEN_AT_MINIMUM: f64 = 0.45;

/// The Navier-Stokes validity criterion of a run ([`MAX_KNUDSEN_AT_MINIMUM`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NavierStokesValidity {
    /// Kn = l m g/T_m at the temperature minimum, with its jackknife bar.
    pub kn: Statistic,
    /// The threshold, [`MAX_KNUDSEN_AT_MINIMUM`].
    pub max_kn: f64,
    /// Kn <= max_kn; None when Kn was not measured (no interior minimum: the verdict says why).
    pub within: Option<bool>,
}

impl NavierStokesValidity {
    /// The verdict's flag when the minimum lies outside the Navier-Stokes regime (None when it
    /// is inside or Kn was not measured).
    pub fn flag(&self) -> Option<String> {
        (self.within == Some(false)).then(|| {
            let bar = self
                .kn
                .stderr()
                .map_or(String::new(), |e| format!(" +- {e:.2}"));
            format!(
                "outside the Navier-Stokes regime: Kn = l m g/T_m = {:.3}{bar} at the temperature minimum, above {} (mu* there is not a Navier-Stokes coefficient)",
                self.kn.value, self.max_kn
            )
        })
    }
}

/// The criterion at the measured Kn(z_m): within when Kn <= [`MAX_KNUDSEN_AT_MINIMUM`].
pub fn navier_stokes_validity(kn: Statistic) -> NavierStokesValidity {
    NavierStokesValidity {
        kn,
        max_kn: MAX_KNUDSEN_AT_MINIMUM,
        within: kn
            .value
            .is_finite()
            .then_some(kn.value <= MAX_KNUDSEN_AT_MINIMUM),
    }
}

/// mu* with its printed bar ([`crate::uncertainty::Uncertainty::total`]): the statistical part
/// is the jackknife error of the main estimate `mu`, the `estimator_spread` part the
/// (max - min)/2 of every estimator over every window (`spread`, the same data extracted three
/// ways over three windows), so total = spread + 2 x stderr. A spread that could not be formed
/// (fewer than two finite estimates) is named in `missing`. None when mu* has no value or
/// neither part is known.
pub fn mu_star_bar(mu: &Statistic, spread: f64) -> Option<Measured> {
    let mut parts = Uncertainty {
        statistical: mu.error,
        estimator_spread: Bound::new(spread),
        ..Default::default()
    };
    if parts.estimator_spread.is_none() {
        parts
            .missing
            .push("estimator spread: fewer than two finite mu* estimates".into());
    }
    if parts.statistical.is_none() {
        parts
            .missing
            .push("statistical: the main estimate has no error bar".into());
    }
    Measured::new(mu.value, parts)
}
