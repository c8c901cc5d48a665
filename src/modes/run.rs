//! One modes calculation: kinetic branches on a k grid, their small-k expansions, critical
//! wavenumbers, and the Navier-Stokes modes from the same operator's transport coefficients.

use super::cz::Sector;
use super::follow::{follow, Crossing, FollowOptions, Followed};
use super::ns::{self, NsCoefficients};
use super::perturbation::{expand, BranchName, Expansion};
use super::ModeOperator;
use crate::collision::{assemble, Assembly, AssemblyRequest, CollisionEngine};
use crate::error::{Result, SonineError};
use crate::model::reference::ReferenceState;
use crate::references::{eta_tilde_0, kappa_tilde_0};
use crate::transport::{evaluate as transport_from_assembly, Quantities};
use faer::c64;
use rayon::prelude::*;

/// What to compute.
#[derive(Clone, Debug)]
pub struct ModesRequest {
    /// Reference state (fixes d, alpha, zeta0).
    pub reference: ReferenceState,
    /// Radial functions per l, N.
    pub basis: usize,
    /// Largest angular momentum L (>= 2: the shear sector needs l = 1, 2).
    pub lmax: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// Wavenumbers (units 1/l, >= 0) at which the branches are reported.
    pub ks: Vec<f64>,
    /// Step control of the branch following.
    pub follow: FollowOptions,
}

/// One followed branch on the requested grid, with the Navier-Stokes values of the branch of
/// the same name.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BranchReport {
    /// "density", "temperature", "momentum", "shear", "heat", "sound+", "sound-".
    pub name: &'static str,
    /// Sector.
    pub sector: Sector,
    /// Where the branch starts (0, or an exceptional point).
    pub born_at: f64,
    /// Last k where the kinetic branch was identified, if lost inside the grid.
    pub lost_at: Option<f64>,
    /// Why it was lost.
    pub lost_reason: Option<String>,
    /// Wavenumbers (sorted).
    pub k: Vec<f64>,
    /// Kinetic eigenvalues [re, im] (None where the branch does not exist or is lost).
    pub eigenvalues: Vec<Option<[f64; 2]>>,
    /// Navier-Stokes eigenvalues of the branch of the same name (None where it has none).
    pub ns: Vec<Option<[f64; 2]>>,
    /// Zeros of Re lambda of the kinetic branch on the grid's range.
    pub crossings: Vec<Crossing>,
}

/// A critical wavenumber (Re lambda = 0 on a branch, falling with k).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct CriticalValue {
    /// Kinetic value (units 1/l); None when the branch never crosses zero or is lost first.
    pub kinetic: Option<f64>,
    /// Error bar of the kinetic value from a convergence study (None without a study).
    pub kinetic_err: Option<f64>,
    /// Navier-Stokes threshold from the same operator's transport coefficients.
    pub ns: Option<f64>,
}

/// Critical wavenumbers of both sectors.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Critical {
    /// Shear branch: kinetic zero of Re lambda; NS k^2 = zeta0/(2 eta~).
    pub shear: CriticalValue,
    /// Longitudinal momentum branch; NS k^2 = d zeta0/(4 (kappa~ - mu~)).
    pub longitudinal: CriticalValue,
}

/// Small-k expansion lambda = lambda0 + i c k + lambda2 k^2 + O(k^3) of one branch, kinetic
/// and Navier-Stokes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct K2Coefficient {
    /// Branch name.
    pub branch: &'static str,
    /// Sector.
    pub sector: Sector,
    /// Kinetic lambda(0) (real).
    pub lambda0: f64,
    /// Kinetic first-order coefficient c = Im lambda1 (sound speed in units of v0 for the
    /// elastic sound modes; 0 otherwise).
    pub first_order: f64,
    /// Kinetic k^2 coefficient (real part; the imaginary part vanishes by symmetry).
    pub kinetic: f64,
    /// Navier-Stokes k^2 coefficient of the branch of the same name.
    pub ns: Option<f64>,
    /// kinetic - ns.
    pub difference: Option<f64>,
    /// Error bar of `kinetic` from a convergence study (None without a study).
    pub kinetic_err: Option<f64>,
}

/// Everything one modes calculation returns.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModesResult {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// N.
    pub basis: usize,
    /// L.
    pub lmax: usize,
    /// theta.
    pub theta: f64,
    /// zeta0 of the reference state.
    pub zeta0: f64,
    /// The Navier-Stokes pencil's input: the Green-Kubo kappa~, mu~, eta~ of this same operator
    /// at this N, L and reference (None when a plateau is missing). They carry no bar on
    /// purpose: the NS branches are compared with the kinetic ones of the same truncation, so
    /// their difference is the Burnett-order physics, not the basis; the modes study
    /// ([`super::study`]) judges the NS thresholds in N and L. The coefficients themselves with
    /// their total bar are [`crate::coefficients::full_operator`] (`sonine transport`).
    pub ns_input: Option<NsCoefficients>,
    /// Followed branches.
    pub branches: Vec<BranchReport>,
    /// Critical wavenumbers.
    pub critical: Critical,
    /// k^2 coefficients of every branch that starts at k = 0.
    pub k2_coefficients: Vec<K2Coefficient>,
    /// Temperature branch k^2 coefficient, kinetic minus Navier-Stokes (heat branch at
    /// alpha = 1): the linear Burnett-order cooling-rate contribution Navier-Stokes drops.
    pub burnett_cooling: Option<f64>,
    /// Error bar of `burnett_cooling` from a convergence study.
    pub burnett_cooling_err: Option<f64>,
    /// Eigen-decompositions done (both sectors, kinetic and NS).
    pub evaluations: usize,
}

/// Blocks 0..=lmax, reference, basis: assemble once for a modes calculation.
pub fn assembly_request(
    reference: &ReferenceState,
    basis: usize,
    lmax: usize,
    theta: f64,
) -> AssemblyRequest {
    AssemblyRequest {
        d: reference.d,
        alpha: reference.alpha,
        reference: reference.clone(),
        blocks: (0..=lmax).collect(),
        basis,
        theta,
    }
}

/// Check N, L and the wavenumbers of a modes calculation.
pub fn check_request(basis: usize, lmax: usize, ks: &[f64]) -> Result<()> {
    if basis < 2 {
        return Err(SonineError::InvalidParameter(
            "modes need N >= 2 (kappa and mu need a heat-flux function in l = 1)".into(),
        ));
    }
    if lmax < 2 {
        return Err(SonineError::InvalidParameter(format!(
            "modes need l_max >= 2 (the shear sector couples l = 1 to l = 2), got {lmax}"
        )));
    }
    for &k in ks {
        super::check_k(k)?;
    }
    Ok(())
}

/// Green-Kubo kappa~, mu~, eta~ of an assembly (None if a plateau is missing).
pub fn ns_coefficients(asm: &Assembly, refs: &ReferenceState) -> Result<Option<NsCoefficients>> {
    let t = transport_from_assembly(asm, refs, &Quantities::ALL, None)?;
    let (k0, e0) = (kappa_tilde_0(asm.d)?, eta_tilde_0(asm.d)?);
    let val = |c: &Option<crate::transport::Coefficient>| c.as_ref().and_then(|c| c.value());
    Ok(match (val(&t.kappa), val(&t.mu), val(&t.eta)) {
        (Some(k), Some(m), Some(e)) => Some(NsCoefficients {
            kappa: k * k0,
            mu: m * k0,
            eta: e * e0,
        }),
        _ => None,
    })
}

/// Largest k followed when locating a critical wavenumber.
pub const CRITICAL_K_MAX: f64 = 10.0;

/// The kinetic critical wavenumber of a sector: first falling zero of Re lambda on the shear
/// (m = 1) or longitudinal momentum (m = 0) branch, followed from k = 0 up to
/// [`CRITICAL_K_MAX`]. None when the branch is lost first or never crosses.
pub fn kinetic_critical(op: &ModeOperator, opts: &FollowOptions) -> Result<(Option<f64>, usize)> {
    let name = match op.sector {
        Sector::Shear => BranchName::Shear,
        Sector::Longitudinal => BranchName::Momentum,
    };
    let p = op.pencil();
    let ex: Vec<Expansion> = expand(&p, &op.start_modes()?)?
        .into_iter()
        .filter(|e| e.name == name)
        .collect();
    if ex.is_empty() {
        // elastic limit: the momentum mode is part of the degenerate cluster; no unstable range
        return Ok((None, 0));
    }
    let f = follow(&p, &ex, &[CRITICAL_K_MAX], opts, Some(name))?;
    let k = f.branches[0]
        .crossings
        .iter()
        .find(|c| !c.rising)
        .map(|c| c.k);
    Ok((k, f.evaluations))
}

fn to_pair(v: Option<c64>) -> Option<[f64; 2]> {
    v.map(|v| [v.re, v.im])
}

/// Kinetic and NS branches of one sector on the grid.
struct SectorRun {
    kinetic: Followed,
    ns: Option<Followed>,
    exps: Vec<Expansion>,
    ns_exps: Option<Vec<Expansion>>,
    critical: (Option<f64>, usize),
}

fn run_sector(
    asm: &Assembly,
    sector: Sector,
    lmax: usize,
    t: Option<&NsCoefficients>,
    ks: &[f64],
    opts: &FollowOptions,
) -> Result<SectorRun> {
    let op = ModeOperator::new(asm, sector, lmax)?;
    let p = op.pencil();
    let exps = expand(&p, &op.start_modes()?)?;
    let (kinetic, critical) = rayon::join(
        || follow(&p, &exps, ks, opts, None),
        || kinetic_critical(&op, opts),
    );
    let (ns, ns_exps) = match t {
        Some(t) => {
            let np = ns::pencil(asm.d, sector, asm.zeta0, t);
            let e = expand(&np, &ns::start_modes(sector, asm.zeta0))?;
            (Some(follow(&np, &e, ks, opts, None)?), Some(e))
        }
        None => (None, None),
    };
    Ok(SectorRun {
        kinetic: kinetic?,
        ns,
        exps,
        ns_exps,
        critical: critical?,
    })
}

/// Modes from already assembled blocks 0..=lmax.
pub fn from_assembly(
    asm: &Assembly,
    refs: &ReferenceState,
    lmax: usize,
    ks: &[f64],
    opts: &FollowOptions,
) -> Result<ModesResult> {
    check_request(asm.basis, lmax, ks)?;
    let t = ns_coefficients(asm, refs)?;
    let runs: Vec<Result<SectorRun>> = [Sector::Longitudinal, Sector::Shear]
        .par_iter()
        .map(|&s| run_sector(asm, s, lmax, t.as_ref(), ks, opts))
        .collect();
    let mut branches = Vec::new();
    let mut k2 = Vec::new();
    let mut critical = Critical::default();
    let mut evaluations = 0;
    for (sector, run) in [Sector::Longitudinal, Sector::Shear].into_iter().zip(runs) {
        let run = run?;
        evaluations += run.kinetic.evaluations + run.critical.1;
        if let Some(n) = &run.ns {
            evaluations += n.evaluations;
        }
        for b in &run.kinetic.branches {
            let nsb = run
                .ns
                .as_ref()
                .and_then(|n| n.branches.iter().find(|x| x.name == b.name));
            branches.push(BranchReport {
                name: b.name.name(),
                sector,
                born_at: b.born_at,
                lost_at: b.lost_at,
                lost_reason: b.lost_reason.clone(),
                k: run.kinetic.ks.clone(),
                eigenvalues: b.values.iter().map(|v| to_pair(*v)).collect(),
                ns: match nsb {
                    Some(x) => x.values.iter().map(|v| to_pair(*v)).collect(),
                    None => vec![None; run.kinetic.ks.len()],
                },
                crossings: b.crossings.clone(),
            });
        }
        for e in &run.exps {
            let nse = run
                .ns_exps
                .as_ref()
                .and_then(|n| n.iter().find(|x| x.name == e.name))
                .map(|x| x.lambda2.re);
            k2.push(K2Coefficient {
                branch: e.name.name(),
                sector,
                lambda0: e.lambda0.re,
                first_order: e.lambda1.im,
                kinetic: e.lambda2.re,
                ns: nse,
                difference: nse.map(|n| e.lambda2.re - n),
                kinetic_err: None,
            });
        }
        let cv = CriticalValue {
            kinetic: run.critical.0,
            kinetic_err: None,
            ns: t.as_ref().and_then(|t| match sector {
                Sector::Shear => ns::shear_threshold(asm.zeta0, t),
                Sector::Longitudinal => ns::longitudinal_threshold(asm.d, asm.zeta0, t),
            }),
        };
        match sector {
            Sector::Shear => critical.shear = cv,
            Sector::Longitudinal => critical.longitudinal = cv,
        }
    }
    let burnett_cooling = k2
        .iter()
        .find(|c| c.branch == "temperature")
        .or_else(|| k2.iter().find(|c| c.branch == "heat"))
        .and_then(|c| c.difference);
    Ok(ModesResult {
        d: asm.d,
        alpha: asm.alpha,
        basis: asm.basis,
        lmax,
        theta: asm.theta,
        zeta0: asm.zeta0,
        ns_input: t,
        branches,
        critical,
        k2_coefficients: k2,
        burnett_cooling,
        burnett_cooling_err: None,
        evaluations,
    })
}

/// Assemble blocks 0..=L and compute the modes.
pub fn modes(req: &ModesRequest, engine: &dyn CollisionEngine) -> Result<ModesResult> {
    check_request(req.basis, req.lmax, &req.ks)?;
    let asm = assemble(
        &assembly_request(&req.reference, req.basis, req.lmax, req.theta),
        engine,
    )?;
    from_assembly(&asm, &req.reference, req.lmax, &req.ks, &req.follow)
}
