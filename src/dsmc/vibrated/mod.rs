//! DSMC of the open granular gas under gravity heated from below (the steady state of section 5
//! of Brey & Ruiz-Montero, "Heat flux in a granular gas").
//!
//! Units: m = g = sigma = 1 and T_w = 1 (thermal wall) or m V_w^2 = 1 (sawtooth wall), so
//! lengths are in T_w/(m g), times in sqrt(T_w/m)/g. The gas is homogeneous in the d-1
//! transverse directions; a simulated particle carries its height z and d velocity components
//! (the last one v_z) and stands for Nz W^(d-1)/(N sigma^(d-1)) physical ones, where
//! Nz = int n sigma^(d-1) dz is the column density (the seed's Nz = N sigma/W for disks).
//!
//! One time step dt (file `gas.rs`): (i) free flight under gravity, z += v_z t - t^2/2, v_z -= t,
//! solved exactly to every wall crossing; (ii) the wall at z = 0 re-emits the particle, thermal:
//! from the flux-weighted Maxwellian at T_w (v_z = sqrt(-2 T_w ln u), tangential components
//! normal with variance T_w), sawtooth: v_z' = 2 V_w - v_z; (iii) counting sort into cells of
//! height dz (particles above z_top = cells dz fly without collisions: the open top); (iv) in
//! each cell with n_c particles, collisions for the time dt with the per-pair rate
//! r |g|, r = Nz b_d/(N dz) (sigma^(d-1) b_d |g| per cell volume): candidates at the points of a
//! Poisson process of intensity n_c (n_c - 1)/2 r g_max(t), each accepted with |g|/g_max(t),
//! g_max = 2 max |v| in the cell raised whenever a collision makes a particle faster
//! ([`crate::dsmc::pair::collide_for`], exact for a growing bound). A particle may collide
//! several times in a step.
//!
//! Grid (file `grid.rs`): with `dz`, `dt` not given, a first half of the burn-in on a conservative
//! grid measures the densest cell and the largest collision frequency; then dz = `cell_mfp`
//! l_min (l = 1/(c_d n sigma^(d-1)) the hard-sphere mean free path, [`mfp_constant`]) and
//! dt = `collision_prob` / nu_max, and z_top is 1.5 times the height below which 99.9% of the
//! particles were found (at most `max_cells` cells).
//!
//! Measured (file `estimators.rs`, sampled before and after the collision stage of every step
//! with weight 1/2 each): cell averages n(z), T(z) = m <|V|^2>/d,
//! q_z(z) = n <(m/2)|V|^2 V_z> (V = v - u), T_zz/T_xx - 1, a2, the injected power (energy gained
//! at the wall per unit time and transverse area) and the collisional loss
//! (1 - alpha^2) m (s.g)^2/4 per collision. The temperature unit of the scaled profiles is
//! T_wall, T extrapolated to the wall over one mean free path (file `local.rs`; T0, the lowest
//! cell's temperature, moves with dz and is kept as a diagnostic): z~ = z m g/T_wall,
//! n~ = n sigma^(d-1) T_wall/(m g), T~ = T/T_wall, q~ = q/(kappa0(T_wall) m g) with
//! kappa0(T) = kappa~0 sqrt(2T/m)/sigma^(d-1). At the temperature minimum three estimators of
//! mu* over windows adapted to the local scale height ([`MinimumPlan`]; the main one:
//! mu* = q_z(z_m) sigma^(d-1)/(kappa~0 v0(T_m) m g), v0 = sqrt(2T/m), from cubic fits of T and
//! ln q_z), their spread, (max - min)/2, part of the printed bar ([`mu_star_bar`]:
//! spread + 2 standard errors), and the local Knudsen numbers ([`LocalPoint`]). The Navier-Stokes
//! validity criterion, Kn = l m g/T_m at the minimum at most [`MAX_KNUDSEN_AT_MINIMUM`], is part
//! of the verdict ([`navier_stokes_validity`]).
//! A profile without an interior minimum gives no mu* (NaN, JSON null) and says why
//! ([`MinimumIssue`], the verdict). Error bars: jackknife over blocks (chunks of the run merged
//! to at least ten integrated autocorrelation times of the kinetic energy and the centre of
//! mass), all replicas together.
//!
//! The Navier-Stokes profile to compare with is not computed here: the simulator does not
//! depend on the profile module (the command line composes the two).

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

mod comparison;
mod estimators;
mod gas;
mod grid;
mod local;
mod minimum;

pub use comparison::{
    interior_start, mu_star_bar, mu_star_references, navier_stokes_validity, InteriorStart,
    MuStarReferences, NavierStokesValidity, MAX_KNUDSEN_AT_MINIMUM, NS_START_MEAN_FREE_PATHS,
};
pub use estimators::{MAX_DZ_OVER_MFP, MIN_CELLS_PER_SCALE};
pub use local::{
    knudsen, mfp_constant, wall_values, CellProfile, MinimumPlan, MuStarValues, ESTIMATORS,
    MAIN_WINDOW, MAX_HALF, MIN_HALF, WALL_MIN_CELLS, WINDOW_FRACTIONS,
};
pub use minimum::MinimumIssue;

use super::stats::SimulationCheck;
use super::{check_particles, check_positive, streams};
use crate::error::{Result, SonineError};
use crate::model::basis::kernel_hemisphere;
use crate::model::{check_alpha, check_dim};
use crate::uncertainty::{Measured, Statistic};
use estimators::{Analysis, ReplicaOut, Sums};
use gas::{Gas, Params};
use rayon::prelude::*;
use serde::Serialize;

/// What the units of a [`VibratedRun`] are, as the code computes them (the `units` of the JSON
/// of `sonine dsmc vibrated`): `profile` (simulation units) against `scaled` (the wall
/// temperature T_wall, [`VibratedRun::t_wall`], as the temperature unit).
pub const SCALED_UNITS: &str = "profile_raw, the heights of local and local_m, z_m, t_m, q_m, t_wall, q_wall and the powers: simulation units m = g = sigma = 1 and T_w = 1 (thermal wall) or m V_w^2 = 1 (sawtooth wall); profile and ns_profile: scaled with T_wall = t_wall (T extrapolated to z = 0 over one mean free path, in simulation units): z~ = z m g/T_wall, n~ = n sigma^(d-1) T_wall/(m g), T~ = T/T_wall, q~ = q/(kappa0(T_wall) m g) with kappa0(T) = kappa~0 sqrt(2T/m)/sigma^(d-1); z_m_scaled = z_m m g/T_wall, t_m_scaled = T_m/T_wall";

/// Energy-injecting bottom wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Wall {
    /// Re-emission from the flux-weighted Maxwellian at T_w = 1.
    Thermal,
    /// Sawtooth vibration in the small-amplitude limit: v_z' = 2 V_w - v_z, V_w = 1.
    Sawtooth,
}

/// Parameters of a vibrated-gas run (units of the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VibratedConfig {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution in (0, 1].
    pub alpha: f64,
    /// Column density Nz = int n sigma^(d-1) dz (> 0).
    pub nz: f64,
    /// Wall model.
    pub wall: Wall,
    /// Simulated particles per replica (>= 2).
    pub particles: usize,
    /// Independent replicas (run in parallel).
    pub replicas: usize,
    /// Measured time.
    pub time: f64,
    /// Burn-in time (the first half also sets the grid when `dz`, `dt` are not given).
    pub burn_in: f64,
    /// Random seed.
    pub seed: u64,
    /// Cell height; None: cell_mfp times the smallest mean free path l = 1/(c_d n sigma^(d-1)).
    pub dz: Option<f64>,
    /// Time step; None: collision_prob / (largest collision frequency per particle).
    pub dt: Option<f64>,
    /// Automatic cell height in units of the smallest hard-sphere mean free path
    /// l = 1/(c_d n sigma^(d-1)) ([`mfp_constant`]); the default 1/4 keeps dz below l/3 with a
    /// margin for the densest cell measured on the coarser grid of the first half of the burn-in.
    pub cell_mfp: f64,
    /// Automatic time step: largest collision probability per particle and step.
    pub collision_prob: f64,
    /// Largest number of cells (the grid top is lowered to respect it).
    pub max_cells: usize,
    /// Chunks per replica the run is cut into for the error analysis.
    pub chunks: usize,
    /// Largest number of bins of the reported profiles (cells are merged for output).
    pub profile_bins: usize,
}

impl Default for VibratedConfig {
    fn default() -> Self {
        VibratedConfig {
            d: 2,
            alpha: 0.9,
            nz: 7.0,
            wall: Wall::Thermal,
            particles: 10_000,
            replicas: 4,
            time: 200.0,
            burn_in: 100.0,
            seed: 1,
            dz: None,
            dt: None,
            cell_mfp: 0.25,
            collision_prob: 0.1,
            max_cells: 4000,
            chunks: 40,
            profile_bins: 400,
        }
    }
}

impl VibratedConfig {
    /// Check every parameter; typed errors for bad input.
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        check_positive("nz", self.nz)?;
        check_particles(self.particles)?;
        if self.replicas == 0 || self.replicas > 4096 {
            return Err(SonineError::InvalidParameter(format!(
                "replicas must be in 1..=4096, got {}",
                self.replicas
            )));
        }
        check_positive("time", self.time)?;
        if !(self.burn_in.is_finite() && self.burn_in >= 0.0) {
            return Err(SonineError::InvalidParameter(format!(
                "burn-in must be finite and >= 0, got {}",
                self.burn_in
            )));
        }
        if (self.dz.is_none() || self.dt.is_none()) && self.burn_in <= 0.0 {
            return Err(SonineError::InvalidParameter(
                "the automatic grid needs a positive burn-in (or give both dz and dt)".into(),
            ));
        }
        if let Some(x) = self.dz {
            check_positive("dz", x)?;
        }
        if let Some(x) = self.dt {
            check_positive("dt", x)?;
        }
        check_positive("cell size in mean free paths", self.cell_mfp)?;
        check_positive("collision probability per step", self.collision_prob)?;
        if self.collision_prob > 1.0 {
            return Err(SonineError::InvalidParameter(format!(
                "collision probability per step must be <= 1, got {}",
                self.collision_prob
            )));
        }
        if !(8..=1_000_000).contains(&self.max_cells) {
            return Err(SonineError::InvalidParameter(format!(
                "max cells must be in 8..=1000000, got {}",
                self.max_cells
            )));
        }
        if !(2..=10_000).contains(&self.chunks) || self.profile_bins == 0 {
            return Err(SonineError::InvalidParameter(format!(
                "chunks must be in 2..=10000 and profile bins positive, got {} and {}",
                self.chunks, self.profile_bins
            )));
        }
        Ok(())
    }
}

/// The collision grid and time step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// Cell height.
    pub dz: f64,
    /// Number of cells.
    pub cells: usize,
    /// Top of the grid (no collisions above).
    pub z_top: f64,
    /// Time step.
    pub dt: f64,
}

/// One point of a profile with its jackknife error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ProfilePoint {
    /// Bin centre.
    pub z: f64,
    /// Lower edge of the bin.
    pub z_lo: f64,
    /// Upper edge of the bin.
    pub z_hi: f64,
    /// Number density n sigma^(d-1).
    pub n: f64,
    /// Its error.
    pub n_err: Option<f64>,
    /// Temperature.
    pub t: f64,
    /// Its error.
    pub t_err: Option<f64>,
    /// Heat flux q_z.
    pub q: f64,
    /// Its error.
    pub q_err: Option<f64>,
}

/// Local Knudsen numbers and shape of the velocity distribution at one height (module docs of
/// the local analysis: l = 1/(c_d n sigma^(d-1)), Kn_p = l m g/T = 1/(c_d p~)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalPoint {
    /// Height (simulation units).
    pub z: f64,
    /// Kn_p = l/(T/(m g)) = 1/(c_d n T) (m = g = sigma = 1).
    pub kn: Statistic,
    /// l/h_n = l |n'|/n.
    pub kn_n: Statistic,
    /// l/h_T = l |T'|/T (at the minimum: l sqrt(|T''|/T)).
    pub kn_t: Statistic,
    /// l/h_q = l |q'|/|q|.
    pub kn_q: Statistic,
    /// T_zz/T_xx - 1.
    pub anisotropy: Statistic,
    /// a2 = <V^4>/(d(d+2) T^2) - 1 (the cooling-state a2 is the Navier-Stokes expectation).
    pub a2: Statistic,
}

/// The mu* estimators at the minimum with their windows and the systematic spread.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MuStarEstimates {
    /// Half-widths (cells) of the windows, one per fraction of [`WINDOW_FRACTIONS`] of the local
    /// scale height.
    pub halves: Vec<usize>,
    /// Local scale height min(h_n, h_q) at the coldest cell (simulation units).
    pub scale_height: f64,
    /// Cells per local scale height.
    pub cells_per_scale: f64,
    /// Local estimator (cubic fits at z_m), per window.
    pub local: Vec<Statistic>,
    /// Band estimator (5.2), per window.
    pub band: Vec<Statistic>,
    /// Gradient estimator (slope against n' at fixed T'), per window.
    pub gradients: Vec<Statistic>,
    /// kappa* of the gradient fit at the main window.
    pub kappa_gradients: Statistic,
    /// (max - min)/2 over every estimator and window: the systematic error of the extraction,
    /// the `estimator_spread` part of [`VibratedRun::mu_star_bar`].
    pub systematic: f64,
}

/// How the run was cut into blocks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VibratedBlocking {
    /// Largest integrated autocorrelation time (in time units) of the kinetic energy and the
    /// centre of mass height over the replicas.
    pub tau_int: f64,
    /// Duration of one block (time units).
    pub block_time: f64,
    /// Number of blocks (all replicas).
    pub blocks: usize,
    /// True when fewer than the wanted blocks of ten autocorrelation times were available.
    pub short: bool,
}

/// Result of a vibrated-gas run. Profiles in simulation units (module docs) and scaled with T_wall.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VibratedRun {
    /// The parameters.
    pub config: VibratedConfig,
    /// Grid and time step used for the measurement.
    pub grid: Grid,
    /// Profile in simulation units (m = g = sigma = T_w = 1).
    pub profile: Vec<ProfilePoint>,
    /// Profile in the scaled units z~, n~, T~, q~ with T_wall, the temperature extrapolated to
    /// the wall: z~ = z m g/T_wall, n~ = n sigma^(d-1) T_wall/(m g), T~ = T/T_wall,
    /// q~ = q/(kappa0(T_wall) m g).
    pub scaled: Vec<ProfilePoint>,
    /// Local Knudsen numbers, anisotropy and a2 along the profile (bins of `profile`).
    pub local: Vec<LocalPoint>,
    /// The same at z_m.
    pub local_m: LocalPoint,
    /// T0: gas temperature in the lowest cell (a diagnostic; it depends on dz).
    pub t0: Statistic,
    /// T_wall: T extrapolated to z = 0 (quadratic over one mean free path), the unit of the
    /// scaled profiles.
    pub t_wall: Statistic,
    /// q_z extrapolated to the wall the same way.
    pub q_wall: Statistic,
    /// q_wall/(injected power per area) - 1: zero in the steady state.
    pub q_wall_balance: Statistic,
    /// Height of the temperature minimum (simulation units).
    pub z_m: Statistic,
    /// Temperature minimum (simulation units).
    pub t_m: Statistic,
    /// z~_m = z_m m g/T_wall.
    pub z_m_scaled: Statistic,
    /// T~_m = T_m/T_wall.
    pub t_m_scaled: Statistic,
    /// T_m/T0 (the old, grid-dependent scale).
    pub t_m_over_t0: Statistic,
    /// Heat flux at z_m (simulation units).
    pub q_m: Statistic,
    /// mu* = q(z_m) sigma^(d-1)/(kappa~0 v0(T_m) m g), local estimator over the main window.
    pub mu_star: Statistic,
    /// Every estimator over every window ((estimator, half-width, estimate), estimators
    /// local, band, gradients).
    pub mu_star_windows: Vec<(String, usize, Statistic)>,
    /// The estimators, windows and systematic spread.
    pub mu_star_estimates: MuStarEstimates,
    /// mu* with its printed bar: spread of the estimators + 2 standard errors ([`mu_star_bar`]);
    /// None without a measured mu*.
    pub mu_star_bar: Option<Measured>,
    /// Kn at the minimum against [`MAX_KNUDSEN_AT_MINIMUM`] (a flag of the verdict when above).
    pub navier_stokes_validity: NavierStokesValidity,
    /// mu* as the intercept at T' = 0 of the straight line
    /// q/(kappa0(T) m g) = mu* - (kappa* - mu*) T'/(m g) (Navier-Stokes) fitted over the window.
    pub mu_star_regression: Statistic,
    /// kappa* from the slope of that line (Navier-Stokes check: differs from the transport
    /// kappa* where the profile is not Navier-Stokes-like).
    pub kappa_star_regression: Statistic,
    /// Heights of the lowest and highest cell used in the fit at the minimum (None without an
    /// interior minimum).
    pub fit_window: Option<[f64; 2]>,
    /// Why there is no temperature minimum (then z_m, T_m, q_m and every mu* are NaN, JSON
    /// null); None when it was found inside its fit window.
    pub minimum_issue: Option<MinimumIssue>,
    /// Flags: a statistic without an error bar, no interior minimum, too few blocks.
    pub verdict: SimulationCheck,
    /// Injected power per unit transverse area sigma^(d-1) (simulation units).
    pub power_injected: Statistic,
    /// Collisional loss per unit transverse area.
    pub power_dissipated: Statistic,
    /// (injected - dissipated)/injected.
    pub imbalance: Statistic,
    /// |E(end) - E(start) - (injected - dissipated)| / injected over the measurement: rounding
    /// of the exact energy bookkeeping.
    pub bookkeeping_residual: f64,
    /// Largest dz / l (l = 1/(c_d n sigma^(d-1)) the hard-sphere mean free path, densest cell).
    pub dz_over_mfp: f64,
    /// Largest collision probability per particle and step, nu_max dt.
    pub collision_prob_max: f64,
    /// Fraction of particle-steps above the grid top.
    pub fraction_above_top: f64,
    /// Collisions per particle during the measurement (all replicas, average).
    pub collisions_per_particle: f64,
    /// Mean collision frequency per particle, collisions per particle and unit time (2 times
    /// the collisions per simulated particle-time).
    pub collision_frequency: Statistic,
    /// Error analysis.
    pub blocking: VibratedBlocking,
    /// Steps per replica (burn-in included).
    pub steps: usize,
}

fn run_replicas<const D: usize>(cfg: &VibratedConfig) -> Result<VibratedRun> {
    let n = cfg.particles;
    let kt0 = crate::references::kappa_tilde_0(D)?;
    let rate_per_dz = cfg.nz * kernel_hemisphere(D) / n as f64;
    let params = |dz: f64| Params {
        beta: crate::model::beta(cfg.alpha),
        coef: 0.25 * (1.0 - cfg.alpha * cfg.alpha),
        rate: rate_per_dz / dz,
        wall: cfg.wall,
    };
    let mut gases: Vec<Gas<D>> = streams(cfg.seed, cfg.replicas)
        .into_iter()
        .map(|r| Gas::<D>::new(n, r))
        .collect();
    let choice = grid::choose(cfg, &mut gases, &params);
    let grid = choice.grid;
    let rest = (choice.burn_left.max(0.0) / grid.dt).ceil() as usize;
    let meas = ((cfg.time / grid.dt).ceil() as usize).max(cfg.chunks);
    let rec = (meas / 20_000).max(1);
    let p = params(grid.dz);
    let results: Vec<ReplicaOut> = gases
        .par_iter_mut()
        .map(|g| {
            g.run(&grid, &p, rest, None, usize::MAX);
            let e0 = g.energy();
            let (i0, d0) = (g.injected, g.dissipated);
            let mut sums = vec![Sums::new(grid.cells); cfg.chunks];
            let (ek, zc) = g.run(&grid, &p, meas, Some(&mut sums), rec);
            let de = g.energy() - e0;
            let net = (g.injected - i0) - (g.dissipated - d0);
            ReplicaOut {
                chunks: sums,
                kinetic: ek,
                height: zc,
                bookkeeping: de - net,
                injected: g.injected - i0,
            }
        })
        .collect();
    let steps = choice.steps + rest + meas;

    let (blocks, total, blocking) = estimators::blocks(&results, meas, rec, grid.dt);
    let analysis = Analysis::new(&total, grid, D, cfg.nz, n, kt0, cfg.profile_bins);
    let est = analysis.jackknife(&total, &blocks);
    let inj_total: f64 = results.iter().map(|r| r.injected).sum();
    let bookkeeping =
        results.iter().map(|r| r.bookkeeping.abs()).sum::<f64>() / inj_total.abs().max(1e-300);
    let bins = &analysis.bins;
    let point = |b: usize, v: &[Statistic; 3], zscale: f64| ProfilePoint {
        z: 0.5 * (bins[b].0 + bins[b].1) as f64 * grid.dz * zscale,
        z_lo: bins[b].0 as f64 * grid.dz * zscale,
        z_hi: bins[b].1 as f64 * grid.dz * zscale,
        n: v[0].value,
        n_err: v[0].stderr(),
        t: v[1].value,
        t_err: v[1].stderr(),
        q: v[2].value,
        q_err: v[2].stderr(),
    };
    let t_wall = est.t_wall;
    let profile: Vec<ProfilePoint> = est
        .profile
        .iter()
        .enumerate()
        .map(|(b, v)| point(b, v, 1.0))
        .collect();
    let scaled: Vec<ProfilePoint> = est
        .scaled
        .iter()
        .enumerate()
        .map(|(b, v)| point(b, v, 1.0 / t_wall.value))
        .collect();
    let local_point = |z: f64, v: &[Statistic; 6]| LocalPoint {
        z,
        kn: v[0],
        kn_n: v[1],
        kn_t: v[2],
        kn_q: v[3],
        anisotropy: v[4],
        a2: v[5],
    };
    let local: Vec<LocalPoint> = est
        .local
        .iter()
        .zip(&profile)
        .map(|(v, p)| local_point(p.z, v))
        .collect();
    let local_m = local_point(est.z_m.value, &est.local_m);
    // diagnostics from the full data
    let norm = total.density_norm(cfg.nz, n);
    let cd = mfp_constant(D)?;
    let nmax = (0..grid.cells)
        .map(|c| total.values(c, c + 1, D, norm, grid.dz).n)
        .fold(0.0, f64::max);
    let numax = total
        .cells
        .iter()
        .filter(|c| c.count >= 100.0)
        .map(|c| 2.0 * c.collisions / (c.count * grid.dt))
        .fold(0.0, f64::max);
    let minimum_issue = analysis.minimum_issue(&total);
    let fit_window = match (analysis.window.first(), analysis.window.last()) {
        (Some(&lo), Some(&hi)) => Some([lo, hi].map(|c| (c as f64 + 0.5) * grid.dz)),
        _ => None,
    };
    let plan = analysis.plan.as_ref().ok();
    let halves: Vec<usize> = plan.map(|p| p.halves.clone()).unwrap_or_default();
    let nw = WINDOW_FRACTIONS.len();
    let per = |k: usize| est.mu_star_windows[k * nw..(k + 1) * nw].to_vec();
    let mu_star_windows: Vec<(String, usize, Statistic)> = ESTIMATORS
        .iter()
        .enumerate()
        .flat_map(|(k, name)| {
            let halves = &halves;
            per(k)
                .into_iter()
                .enumerate()
                .map(move |(w, e)| (name.to_string(), halves.get(w).copied().unwrap_or(0), e))
        })
        .collect();
    let mu_star_estimates = MuStarEstimates {
        halves: halves.clone(),
        scale_height: plan.map_or(f64::NAN, |p| p.scale_height),
        cells_per_scale: plan.map_or(f64::NAN, |p| p.cells_per_scale),
        local: per(0),
        band: per(1),
        gradients: per(2),
        kappa_gradients: est.kappa_star_gradients,
        systematic: est.mu_star_systematic.value,
    };
    let dz_over_mfp = grid.dz * cd * nmax;
    let verdict = est.verdict(
        minimum_issue.as_ref(),
        &blocking,
        dz_over_mfp,
        plan.map(|p| p.cells_per_scale),
    );
    Ok(VibratedRun {
        config: cfg.clone(),
        grid,
        profile,
        scaled,
        local,
        local_m,
        t0: est.t0,
        t_wall,
        q_wall: est.q_wall,
        q_wall_balance: est.q_wall_balance,
        z_m: est.z_m,
        t_m: est.t_m,
        q_m: est.q_m,
        mu_star: est.mu_star,
        z_m_scaled: est.z_m_scaled,
        t_m_scaled: est.t_m_scaled,
        t_m_over_t0: est.t_m_over_t0,
        fit_window,
        minimum_issue,
        verdict,
        mu_star_regression: est.mu_star_regression,
        kappa_star_regression: est.kappa_star_regression,
        mu_star_windows,
        mu_star_bar: mu_star_bar(&est.mu_star, mu_star_estimates.systematic),
        mu_star_estimates,
        navier_stokes_validity: navier_stokes_validity(local_m.kn),
        power_injected: est.power_injected,
        power_dissipated: est.power_dissipated,
        imbalance: est.imbalance,
        bookkeeping_residual: bookkeeping,
        dz_over_mfp,
        collision_prob_max: numax * grid.dt,
        fraction_above_top: est.fraction_above_top.value,
        collisions_per_particle: est.collisions_per_particle_step.value * total.steps
            / cfg.replicas as f64,
        collision_frequency: Statistic {
            value: est.collisions_per_particle_step.value / grid.dt,
            error: est
                .collisions_per_particle_step
                .stderr()
                .and_then(|e| crate::uncertainty::StdError::new(e / grid.dt)),
        },
        blocking,
        steps,
    })
}

/// Run the vibrated-gas simulation (replicas in parallel; the numbers do not depend on the
/// thread count).
pub fn run(cfg: &VibratedConfig) -> Result<VibratedRun> {
    cfg.validate()?;
    if cfg.d == 3 {
        run_replicas::<3>(cfg)
    } else {
        run_replicas::<2>(cfg)
    }
}
