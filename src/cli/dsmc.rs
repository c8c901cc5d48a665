//! `sonine dsmc hcs` and `sonine dsmc vibrated`: the particle simulations of `sonine::dsmc`,
//! next to the spectral values they check. The vibrated gas is also compared with the steady
//! Navier-Stokes profile of `sonine::profile` started inside the simulated gas: this module
//! composes the two, so that the simulator does not depend on the profile solver.
//!
//! Every run carries a `verdict` (`ok`, `flags`): a statistic without its error bar, too few
//! blocks, no interior temperature minimum, a missing reference or comparison is listed there,
//! never reported silently.

use super::format::{num, pm, with_err, NO_VALUE};
use clap::{Args, Subcommand, ValueEnum};
use serde::Serialize;
use sonine::dsmc::hcs::{HcsConfig, HistBin};
use sonine::dsmc::stats::SimulationCheck;
use sonine::dsmc::vibrated::{
    interior_start, LocalPoint, MuStarReferences, ProfilePoint, VibratedConfig, Wall,
};
use sonine::error::{Result, SonineError};
use sonine::profile::{solve, Boundary, Parameters, Point};
use sonine::uncertainty::Statistic;
use std::fmt::Write;

/// `sonine dsmc` subcommands.
#[derive(Subcommand, Debug, Clone)]
pub enum DsmcCommand {
    /// Homogeneous cooling state: a2, a3, zeta0, speed distribution, next to the Sonine K-sequence.
    Hcs(DsmcHcsArgs),
    /// Open vibrated gas under gravity: profiles, energy balance, mu* at the temperature minimum.
    Vibrated(DsmcVibratedArgs),
    /// Green-Kubo time correlations in the cooling state: kappa*, mu*, eta* with error bars against the full operator.
    GreenKubo(super::dsmc_green_kubo::DsmcGreenKuboArgs),
    /// Linear response from molecularly chaotic states: the Boltzmann eta*, kappa*, mu* with error bars against the full operator.
    Response(super::dsmc_response::DsmcResponseArgs),
}

/// Arguments of `dsmc`.
#[derive(Args, Debug, Clone)]
pub struct DsmcArgs {
    #[command(subcommand)]
    command: DsmcCommand,
}

/// Arguments of `dsmc hcs`.
#[derive(Args, Debug, Clone)]
pub struct DsmcHcsArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value_t = 3)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = super::common::DEFAULT_ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// Number of particles (split into independent cells of --cell-size).
    #[arg(long, default_value_t = 200_000)]
    particles: usize,
    /// Collisions per particle measured after the burn-in.
    #[arg(long, default_value_t = 400.0, allow_negative_numbers = true)]
    collisions: f64,
    /// Collisions per particle of burn-in from the initial Maxwellian.
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    burn_in: f64,
    /// Random seed (same seed, same numbers, whatever the thread count).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Particles per independent cell.
    #[arg(long, default_value_t = 50_000)]
    cell_size: usize,
    /// Majorant factor f >= 1 (g_max = f 2 max|v|); results do not depend on it.
    #[arg(long, default_value_t = 1.0)]
    majorant: f64,
    /// Largest number of Sonine terms of the spectral comparison (K = 2..terms).
    #[arg(long, default_value_t = 8)]
    terms: usize,
    /// Collision model: `hard-spheres` or `maxwell` (the inelastic Maxwell model: every pair
    /// collides at the rate nu_s, s uniform; compared with its exact closed forms, and a_k for
    /// k >= s(alpha) reported as no value).
    #[arg(long, default_value = "hard-spheres", value_parser = super::common::kernel)]
    model: sonine::collision::Kernel,
    /// JSON output.
    #[arg(long)]
    json: bool,
    /// No wall-time and throughput line on stderr.
    #[arg(long)]
    quiet: bool,
}

/// Bottom wall of `dsmc vibrated`.
#[derive(ValueEnum, Debug, Clone, Copy)]
pub enum WallArg {
    /// Re-emission from the flux-weighted Maxwellian at T_w.
    Thermal,
    /// Sawtooth vibration: v_z' = 2 V_w - v_z.
    Sawtooth,
}

/// Arguments of `dsmc vibrated`.
#[derive(Args, Debug, Clone)]
pub struct DsmcVibratedArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value_t = 2)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = super::common::DEFAULT_ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// Column density Nz = N sigma^(d-1)/W^(d-1) (the seed's Fig. 3: 7).
    #[arg(long, default_value_t = 7.0, allow_negative_numbers = true)]
    nz: f64,
    /// Bottom wall.
    #[arg(long, value_enum, default_value_t = WallArg::Thermal)]
    wall: WallArg,
    /// Simulated particles per replica.
    #[arg(long, default_value_t = 10_000)]
    particles: usize,
    /// Independent replicas (run in parallel).
    #[arg(long, default_value_t = 4)]
    replicas: usize,
    /// Measured time, units sqrt(T_w/m)/g.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    time: f64,
    /// Burn-in time (its first half also sets the grid unless --dz and --dt are given).
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    burn_in: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Cell height (default: a quarter of the smallest mean free path).
    #[arg(long, requires = "dt", allow_negative_numbers = true)]
    dz: Option<f64>,
    /// Time step (default: collision probability 0.1 per step for the most colliding particles).
    #[arg(long, requires = "dz", allow_negative_numbers = true)]
    dt: Option<f64>,
    /// JSON output.
    #[arg(long)]
    json: bool,
    /// No wall-time and throughput line on stderr.
    #[arg(long)]
    quiet: bool,
}

fn est_err(e: &Statistic) -> Option<f64> {
    e.stderr()
}

#[derive(Serialize)]
struct HistOut {
    c_lo: f64,
    c_hi: f64,
    chi: f64,
    chi_err: Option<f64>,
}

#[derive(Serialize)]
struct SpectralOut {
    first_sonine_a2: f64,
    by_terms: Vec<sonine::hcs::HcsRow>,
    verdict: sonine::hcs::HcsVerdict,
    /// The Maxwell model's exact closed forms (absent for hard spheres).
    #[serde(skip_serializing_if = "Option::is_none")]
    exact: Option<sonine::references::maxwell::MaxwellClosedForms>,
}

/// One measured Sonine coefficient a_k = <S_k(c^2)>/N_k of `dsmc hcs`.
#[derive(Serialize)]
struct SonineOut {
    k: usize,
    /// None (JSON null) where a_k does not exist (`no_value` says why).
    a: Option<f64>,
    /// Why a_k has no value (absent when it has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    no_value: Option<String>,
    /// The sample estimate where a_k does not exist (it grows with the run; not a coefficient).
    #[serde(skip_serializing_if = "Option::is_none")]
    sample_value: Option<f64>,
    /// Block-average standard error.
    a_err: Option<f64>,
    /// Standard error from the spread of independent cells.
    a_err_cells: Option<f64>,
    /// Integrated autocorrelation time of the a_k series, collisions per particle.
    tau_int_collisions: f64,
    /// a_k (cell average) after each burn-in interval.
    burn_in: Vec<f64>,
}

#[derive(Serialize)]
struct DsmcHcsOut {
    dim: usize,
    alpha: f64,
    /// The collision model (absent for hard spheres).
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<&'static str>,
    /// The Maxwell model's tail exponent s(alpha), F ~ c^(-d-2s) (absent for hard spheres).
    #[serde(skip_serializing_if = "Option::is_none")]
    tail_exponent: Option<f64>,
    particles: usize,
    cells: usize,
    particles_per_cell: usize,
    seed: u64,
    collisions: f64,
    burn_in: f64,
    burn_in_a2: Vec<f64>,
    a2: f64,
    a2_err: Option<f64>,
    a3: f64,
    a3_err: Option<f64>,
    zeta0: f64,
    zeta0_err: Option<f64>,
    nu: f64,
    nu_err: Option<f64>,
    zeta0_sonine: f64,
    zeta0_sonine_err: Option<f64>,
    zeta0_minus_sonine: f64,
    zeta0_minus_sonine_err: Option<f64>,
    zeta0_pairs: f64,
    zeta0_pairs_err: Option<f64>,
    a2_err_cells: Option<f64>,
    a3_err_cells: Option<f64>,
    /// zeta0's error from the spread of independent cells.
    zeta0_err_cells: Option<f64>,
    /// a_2..a_6 = <S_k(c^2)>/N_k (same blocks as a2; the first two equal a2, a3).
    sonine: Vec<SonineOut>,
    a2_halves: [Statistic; 2],
    block_collisions: f64,
    tau_int_collisions: f64,
    blocks: usize,
    blocks_short: bool,
    histogram: Vec<HistOut>,
    histogram_overflow: f64,
    acceptance: f64,
    log10_temperature_ratio: f64,
    /// Flags of the simulation's own numbers (`ok` when there is none).
    verdict: SimulationCheck,
    spectral: SpectralOut,
}

fn run_hcs(a: &DsmcHcsArgs) -> Result<String> {
    let cfg = HcsConfig {
        d: a.dim,
        alpha: a.alpha,
        particles: a.particles,
        collisions: a.collisions,
        burn_in: a.burn_in,
        seed: a.seed,
        cell_size: a.cell_size,
        majorant: a.majorant,
        model: a.model,
        ..Default::default()
    };
    cfg.validate()?;
    let maxwell = a.model == sonine::collision::Kernel::Maxwell;
    let study = sonine::hcs::study_with_kernel(a.dim, a.alpha, a.terms, 1.0, a.model)?;
    let exact = if maxwell {
        Some(sonine::references::maxwell::maxwell(a.dim, a.alpha)?)
    } else {
        None
    };
    let start = std::time::Instant::now();
    let r = sonine::dsmc::hcs::run(&cfg)?;
    let wall = start.elapsed().as_secs_f64();
    if !a.quiet {
        eprintln!(
            "dsmc hcs: {} s wall time, {} collisions/s",
            num(wall, 3),
            num(r.accepted as f64 / wall.max(1e-9), 3)
        );
    }
    let per = r.block_collisions / r.blocking.block_len as f64;
    let out = DsmcHcsOut {
        dim: a.dim,
        alpha: a.alpha,
        model: maxwell.then_some(a.model.name()),
        tail_exponent: r.tail_exponent,
        particles: a.particles,
        cells: r.cells,
        particles_per_cell: r.particles_per_cell,
        seed: a.seed,
        collisions: r.measured_collisions,
        burn_in: r.burn_in,
        burn_in_a2: r.burn_in_a2.clone(),
        a2: r.a2.value,
        a2_err: est_err(&r.a2),
        a3: r.a3.value,
        a3_err: est_err(&r.a3),
        zeta0: r.zeta0.value,
        zeta0_err: est_err(&r.zeta0),
        nu: r.nu.value,
        nu_err: est_err(&r.nu),
        zeta0_sonine: r.zeta0_sonine.value,
        zeta0_sonine_err: est_err(&r.zeta0_sonine),
        zeta0_minus_sonine: r.zeta0_minus_sonine.value,
        zeta0_minus_sonine_err: est_err(&r.zeta0_minus_sonine),
        zeta0_pairs: r.zeta0_pairs.value,
        zeta0_pairs_err: est_err(&r.zeta0_pairs),
        a2_err_cells: r.a2_cells.stderr(),
        a3_err_cells: r.a3_cells.stderr(),
        zeta0_err_cells: r.zeta0_cells.stderr(),
        sonine: (0..r.sonine.len())
            .map(|i| SonineOut {
                k: i + 2,
                a: r.sonine_no_value[i].is_none().then_some(r.sonine[i].value),
                no_value: r.sonine_no_value[i].clone(),
                sample_value: r.sonine_no_value[i].as_ref().map(|_| r.sonine[i].value),
                a_err: r.sonine[i]
                    .stderr()
                    .filter(|_| r.sonine_no_value[i].is_none()),
                a_err_cells: r.sonine_cells[i]
                    .stderr()
                    .filter(|_| r.sonine_no_value[i].is_none()),
                tau_int_collisions: r.sonine_tau_int[i],
                burn_in: r.burn_in_sonine[i].clone(),
            })
            .collect(),
        a2_halves: r.a2_halves,
        block_collisions: r.block_collisions,
        tau_int_collisions: r.blocking.tau_int * per,
        blocks: r.blocking.blocks,
        blocks_short: r.blocking.short,
        histogram: r
            .histogram
            .iter()
            .map(|b: &HistBin| HistOut {
                c_lo: b.c_lo,
                c_hi: b.c_hi,
                chi: b.chi,
                chi_err: b.chi_err,
            })
            .collect(),
        histogram_overflow: r.histogram_overflow,
        acceptance: r.accepted as f64 / r.candidates as f64,
        log10_temperature_ratio: r.log10_temperature_ratio,
        verdict: r.verdict.clone(),
        spectral: SpectralOut {
            first_sonine_a2: sonine::model::reference::a2_first_sonine(a.dim, a.alpha)?,
            by_terms: study.by_terms,
            verdict: study.verdict,
            exact,
        },
    };
    if a.json {
        return serde_json::to_string_pretty(&out)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# DSMC HCS: d = {}, alpha = {}, {} particles in {} cells, seed {}{}",
        out.dim,
        out.alpha,
        out.particles,
        out.cells,
        out.seed,
        if maxwell {
            ", inelastic Maxwell model (every pair collides at nu_s, s uniform)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "# burn-in {} and measured {} collisions per particle; blocks of {} collisions per particle (10 tau_int){}",
        num(out.burn_in, 4),
        num(out.collisions, 4),
        num(out.block_collisions, 3),
        if out.blocks_short { " -- run too short, fewer than 10 blocks of 10 tau_int" } else { "" }
    );
    let _ = writeln!(s, "a2            {}", pm(&r.a2));
    match &r.sonine_no_value[1] {
        None => {
            let _ = writeln!(s, "a3            {}", pm(&r.a3));
        }
        Some(why) => {
            let _ = writeln!(s, "a3            {NO_VALUE} ({why})");
        }
    }
    let _ = writeln!(
        s,
        "zeta0         {}   (collision frequency x energy loss)",
        pm(&r.zeta0)
    );
    if let Some(m) = &out.spectral.exact {
        let _ = writeln!(
            s,
            "zeta0 exact   {}   (Maxwell model: (1-alpha^2) nu_s/(2d), any distribution)",
            num(m.zeta0, 8)
        );
        let _ = writeln!(
            s,
            "zeta0(pairs)  {}   ((1-alpha^2) nu_s <|g|^2>/(2d^2))",
            pm(&r.zeta0_pairs)
        );
    } else {
        let _ = writeln!(
            s,
            "zeta0(a2,a3)  {}   (exact integral of M(1 + a2 S2 + a3 S3))",
            pm(&r.zeta0_sonine)
        );
        let _ = writeln!(
            s,
            "zeta0(pairs)  {}   ((1-alpha^2) B3 <|g|^3>/(2d))",
            pm(&r.zeta0_pairs)
        );
    }
    let _ = writeln!(s, "nu            {}", pm(&r.nu));
    let _ = writeln!(s, "acceptance    {}", num(out.acceptance, 3));
    let _ = writeln!(
        s,
        "\n# Sonine coefficients a_k = <S_k(c^2)>/N_k (block error; error from the cell spread; tau_int in collisions per particle)"
    );
    let _ = writeln!(
        s,
        "{:>3}  {:>22}  {:>12}  {:>8}",
        "k", "a_k", "err(cells)", "tau_int"
    );
    for c in &out.sonine {
        if let Some(why) = &c.no_value {
            let _ = writeln!(s, "{:>3}  {NO_VALUE} ({why})", c.k);
            continue;
        }
        let e = Statistic {
            value: c.a.unwrap_or(f64::NAN),
            error: c.a_err.and_then(crate::uncertainty::StdError::new),
        };
        let _ = writeln!(
            s,
            "{:>3}  {:>22}  {:>12}  {:>8}",
            c.k,
            pm(&e),
            c.a_err_cells
                .map(|x| num(x, 2))
                .unwrap_or_else(|| NO_VALUE.into()),
            num(c.tau_int_collisions, 3)
        );
    }
    write_verdict(&mut s, &out.verdict);
    if let Some(m) = &out.spectral.exact {
        let _ = writeln!(
            s,
            "\n# Maxwell model, exact closed forms (references::maxwell; shown instead of the hard-sphere spectral values)"
        );
        let _ = writeln!(
            s,
            "a2 = 6(1-alpha)^2/[4d-7+3alpha(2-alpha)] = {};  zeta0 = {};  tail exponent s = {}",
            num(m.a2, 8),
            num(m.zeta0, 8),
            m.tail_exponent
                .map_or_else(|| "none (alpha = 1: Maxwellian)".to_string(), |x| num(x, 6))
        );
        let _ = writeln!(
            s,
            "DSMC - exact: a2 {}, zeta0 {}",
            pm(&Statistic {
                value: r.a2.value - m.a2,
                error: r.a2.error
            }),
            pm(&Statistic {
                value: r.zeta0.value - m.zeta0,
                error: r.zeta0.error
            })
        );
        return Ok(s);
    }
    let _ = writeln!(
        s,
        "\n# Sonine K-sequence (self-consistent HCS); first Sonine (2.6) a2 = {}",
        num(out.spectral.first_sonine_a2, 6)
    );
    let _ = writeln!(s, "{:>3}  {:>12}  {:>12}  {:>12}", "K", "a2", "a3", "zeta0");
    let f = |x: Option<f64>| x.map(|v| num(v, 6)).unwrap_or_else(|| NO_VALUE.into());
    for row in &out.spectral.by_terms {
        let _ = writeln!(
            s,
            "{:>3}  {:>12}  {:>12}  {:>12}",
            row.terms,
            f(row.a2),
            f(row.a3),
            f(row.zeta0)
        );
    }
    let _ = writeln!(s, "verdict: {}", out.spectral.verdict.reason);
    Ok(s)
}

/// "simulation verdict: ok" or one line per flag.
fn write_verdict(s: &mut String, v: &SimulationCheck) {
    if v.ok {
        let _ = writeln!(
            s,
            "simulation verdict: ok (every statistic has its error bar)"
        );
    } else {
        for f in &v.flags {
            let _ = writeln!(s, "simulation verdict: FLAGGED: {f}");
        }
    }
}

/// The Navier-Stokes profile started from the simulated gas above the wall's boundary layer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NsComparison {
    /// Starting height z~ (scaled units of the simulated profile): the first bin centre with at
    /// least [`sonine::dsmc::vibrated::NS_START_MEAN_FREE_PATHS`] local mean free paths of gas
    /// below it ([`interior_start`]).
    pub z_start: f64,
    /// Simulated T~ there.
    pub temperature_start: f64,
    /// Simulated n~ there.
    pub density_start: f64,
    /// kappa* and mu* used (the full operator's certified values).
    pub kappa_star: f64,
    /// mu* used.
    pub mu_star: f64,
    /// zeta0 used, (2.7) with the first-Sonine a2.
    pub zeta0: f64,
    /// The Navier-Stokes profile from z_start up to the top of the simulated profile, at the
    /// simulated bin centres.
    pub profile: Vec<Point>,
}

/// Solve the steady Navier-Stokes profile (`sonine::profile`) from the simulated n~, T~ at a
/// height above the wall's Knudsen layer ([`interior_start`]; `Boundary::Interior`, q~ -> 0
/// above), with the full-operator kappa*, mu* of `refs` and zeta0 from (2.7), on the simulated
/// profile's bin centres above that height. `scaled` is the simulated profile in scaled units.
///
/// Errors: no full-operator value in `refs`, a profile without enough gas, or a failed solve.
pub fn navier_stokes_from_interior(
    d: usize,
    alpha: f64,
    scaled: &[ProfilePoint],
    refs: &MuStarReferences,
) -> Result<NsComparison> {
    let (Some(kappa), Some(mu)) = (refs.kappa_full_operator, refs.full_operator) else {
        return Err(SonineError::InvalidParameter(
            "no certified full-operator kappa*, mu* for the Navier-Stokes comparison".into(),
        ));
    };
    let s = interior_start(scaled)?;
    let zeta0 = sonine::model::reference::zeta0_first_sonine(d, alpha)?;
    let par = Parameters::new(d, kappa, mu, zeta0)?;
    let top = scaled.last().map(|p| p.z).unwrap_or(s.z);
    let sol = solve(
        &par,
        &Boundary::Interior {
            z: s.z,
            temperature: s.temperature,
            density: s.density,
        },
        Some(top),
    )?;
    let profile = scaled
        .iter()
        .filter(|p| p.z >= s.z)
        .map(|p| sol.at(p.z))
        .collect::<Result<Vec<_>>>()?;
    Ok(NsComparison {
        z_start: s.z,
        temperature_start: s.temperature,
        density_start: s.density,
        kappa_star: kappa,
        mu_star: mu,
        zeta0,
        profile,
    })
}

#[derive(Serialize)]
struct EnergyOut {
    injected: f64,
    injected_err: Option<f64>,
    dissipated: f64,
    dissipated_err: Option<f64>,
    imbalance: f64,
    imbalance_err: Option<f64>,
    bookkeeping_residual: f64,
}

#[derive(Serialize)]
struct DsmcVibratedOut {
    dim: usize,
    alpha: f64,
    nz: f64,
    wall: &'static str,
    particles: usize,
    replicas: usize,
    seed: u64,
    units: &'static str,
    t0_definition: &'static str,
    grid: sonine::dsmc::vibrated::Grid,
    t0: f64,
    t0_err: Option<f64>,
    /// T extrapolated to the wall: the temperature unit of `profile`.
    t_wall: f64,
    t_wall_err: Option<f64>,
    /// q_z extrapolated to the wall and its relative difference from the injected power.
    q_wall: Statistic,
    q_wall_balance: Statistic,
    /// T_m/T0 with T0 of the lowest cell (grid dependent; a diagnostic).
    t_m_over_t0: Statistic,
    z_m: f64,
    z_m_err: Option<f64>,
    t_m: f64,
    t_m_err: Option<f64>,
    z_m_scaled: f64,
    z_m_scaled_err: Option<f64>,
    t_m_scaled: f64,
    t_m_scaled_err: Option<f64>,
    mu_star: f64,
    mu_star_err: Option<f64>,
    mu_star_windows: Vec<(String, usize, Statistic)>,
    mu_star_estimates: sonine::dsmc::vibrated::MuStarEstimates,
    /// mu* with its printed bar: the estimator spread + 2 x `mu_star_err` (`parts` keeps both;
    /// null without a measured mu*).
    mu_star_bar: Option<sonine::uncertainty::Measured>,
    /// Kn = l m g/T_m at the minimum against the Navier-Stokes threshold (a flag of the verdict
    /// when above).
    navier_stokes_validity: sonine::dsmc::vibrated::NavierStokesValidity,
    mu_star_regression: Statistic,
    kappa_star_regression: Statistic,
    /// Local Knudsen numbers, anisotropy and a2 at z_m and along the profile (heights in
    /// simulation units, as `profile_raw`).
    local_m: LocalPoint,
    local: Vec<LocalPoint>,
    references: MuStarReferences,
    energy: EnergyOut,
    dz_over_mfp: f64,
    collision_prob_max: f64,
    fraction_above_top: f64,
    collisions_per_particle: f64,
    collision_frequency: f64,
    collision_frequency_err: Option<f64>,
    blocking: sonine::dsmc::vibrated::VibratedBlocking,
    steps: usize,
    profile: Vec<ProfilePoint>,
    profile_raw: Vec<ProfilePoint>,
    /// Navier-Stokes profile started from the simulated n~, T~ above the wall's boundary layer
    /// (null when there is no certified full-operator kappa*, mu* or the solve fails; the
    /// reason is then a flag of the verdict).
    ns_profile: Option<NsComparison>,
    /// Why there is no temperature minimum (null when it was found inside its fit window).
    minimum_issue: Option<sonine::dsmc::vibrated::MinimumIssue>,
    /// Flags of the simulation's own numbers and of the comparison (`ok` when there is none).
    verdict: SimulationCheck,
}

fn run_vibrated(a: &DsmcVibratedArgs) -> Result<String> {
    let cfg = VibratedConfig {
        d: a.dim,
        alpha: a.alpha,
        nz: a.nz,
        wall: match a.wall {
            WallArg::Thermal => Wall::Thermal,
            WallArg::Sawtooth => Wall::Sawtooth,
        },
        particles: a.particles,
        replicas: a.replicas,
        time: a.time,
        burn_in: a.burn_in,
        seed: a.seed,
        dz: a.dz,
        dt: a.dt,
        ..Default::default()
    };
    cfg.validate()?;
    let refs = sonine::dsmc::vibrated::mu_star_references(a.dim, a.alpha)?;
    let start = std::time::Instant::now();
    let r = sonine::dsmc::vibrated::run(&cfg)?;
    if !a.quiet {
        eprintln!(
            "dsmc vibrated: {} s wall time",
            num(start.elapsed().as_secs_f64(), 3)
        );
    }
    let mut verdict = r.verdict.clone();
    if refs.full_operator.is_none() {
        verdict.flag("no certified full-operator mu* to compare with");
    }
    let ns_profile = match navier_stokes_from_interior(a.dim, a.alpha, &r.scaled, &refs) {
        Ok(ns) => Some(ns),
        Err(e) => {
            verdict.flag(format!("no Navier-Stokes comparison: {e}"));
            None
        }
    };
    let out = DsmcVibratedOut {
        dim: a.dim,
        alpha: a.alpha,
        nz: a.nz,
        wall: match a.wall {
            WallArg::Thermal => "thermal",
            WallArg::Sawtooth => "sawtooth",
        },
        particles: a.particles,
        replicas: a.replicas,
        seed: a.seed,
        units: sonine::dsmc::vibrated::SCALED_UNITS,
        t0_definition: "T0 = gas temperature in the lowest cell (grid dependent, a diagnostic); the scaled profile uses T_wall = T extrapolated to the wall (quadratic over one mean free path)",
        grid: r.grid,
        t0: r.t0.value,
        t0_err: r.t0.stderr(),
        t_wall: r.t_wall.value,
        t_wall_err: r.t_wall.stderr(),
        q_wall: r.q_wall,
        q_wall_balance: r.q_wall_balance,
        t_m_over_t0: r.t_m_over_t0,
        z_m: r.z_m.value,
        z_m_err: r.z_m.stderr(),
        t_m: r.t_m.value,
        t_m_err: r.t_m.stderr(),
        z_m_scaled: r.z_m_scaled.value,
        z_m_scaled_err: r.z_m_scaled.stderr(),
        t_m_scaled: r.t_m_scaled.value,
        t_m_scaled_err: r.t_m_scaled.stderr(),
        mu_star: r.mu_star.value,
        mu_star_err: r.mu_star.stderr(),
        mu_star_windows: r.mu_star_windows.clone(),
        mu_star_estimates: r.mu_star_estimates.clone(),
        mu_star_bar: r.mu_star_bar.clone(),
        navier_stokes_validity: r.navier_stokes_validity,
        local_m: r.local_m,
        local: r.local.clone(),
        mu_star_regression: r.mu_star_regression,
        kappa_star_regression: r.kappa_star_regression,
        references: refs,
        energy: EnergyOut {
            injected: r.power_injected.value,
            injected_err: r.power_injected.stderr(),
            dissipated: r.power_dissipated.value,
            dissipated_err: r.power_dissipated.stderr(),
            imbalance: r.imbalance.value,
            imbalance_err: r.imbalance.stderr(),
            bookkeeping_residual: r.bookkeeping_residual,
        },
        dz_over_mfp: r.dz_over_mfp,
        collision_prob_max: r.collision_prob_max,
        fraction_above_top: r.fraction_above_top,
        collisions_per_particle: r.collisions_per_particle,
        collision_frequency: r.collision_frequency.value,
        collision_frequency_err: r.collision_frequency.stderr(),
        blocking: r.blocking,
        steps: r.steps,
        profile: r.scaled.clone(),
        profile_raw: r.profile.clone(),
        ns_profile,
        minimum_issue: r.minimum_issue,
        verdict,
    };
    if a.json {
        return serde_json::to_string_pretty(&out)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# DSMC vibrated gas: d = {}, alpha = {}, Nz = {}, {} wall, {} particles x {} replicas",
        out.dim, out.alpha, out.nz, out.wall, out.particles, out.replicas
    );
    let _ = writeln!(
        s,
        "# dz = {} (dz/l <= {}), dt = {} (nu dt <= {}), {} cells up to z = {}; blocks of {} time units",
        num(r.grid.dz, 3),
        num(out.dz_over_mfp, 2),
        num(r.grid.dt, 3),
        num(out.collision_prob_max, 2),
        r.grid.cells,
        num(r.grid.z_top, 3),
        num(r.blocking.block_time, 3)
    );
    let _ = writeln!(
        s,
        "T_wall (T at z=0) {}   T0 (lowest cell, diagnostic) {}   [T_w = 1]",
        pm(&r.t_wall),
        pm(&r.t0)
    );
    let _ = writeln!(
        s,
        "q(wall)          {}   injected power {}   q(wall)/injected - 1 = {}",
        pm(&r.q_wall),
        pm(&r.power_injected),
        pm(&r.q_wall_balance)
    );
    let _ = writeln!(s, "z~_m             {}", pm(&r.z_m_scaled));
    let _ = writeln!(
        s,
        "T~_m             {}   (T_m/T0 = {})",
        pm(&r.t_m_scaled),
        pm(&r.t_m_over_t0)
    );
    let m = &r.local_m;
    let _ = writeln!(
        s,
        "at z_m           Kn = l m g/T {}, l/h_n {}, l/h_T {}, l/h_q {}",
        pm(&m.kn),
        pm(&m.kn_n),
        pm(&m.kn_t),
        pm(&m.kn_q)
    );
    let _ = writeln!(
        s,
        "at z_m           T_zz/T_xx - 1 {}, a2 {} (cooling state {})",
        pm(&m.anisotropy),
        pm(&m.a2),
        sonine::model::reference::a2_first_sonine(a.dim, a.alpha)
            .map(|v| num(v, 4))
            .unwrap_or_else(|_| NO_VALUE.into())
    );
    let nsv = &r.navier_stokes_validity;
    let _ = writeln!(
        s,
        "Navier-Stokes    Kn(z_m) {} the threshold {}",
        match nsv.within {
            Some(true) => "within",
            Some(false) => "ABOVE",
            None => "not measured against",
        },
        nsv.max_kn
    );
    let me = &r.mu_star_estimates;
    let _ = writeln!(
        s,
        "mu* (q at z_m)   {}   systematic +- {} (spread of {} estimators x windows {:?} cells; {} cells per scale height)",
        pm(&r.mu_star),
        num(me.systematic, 2),
        sonine::dsmc::vibrated::ESTIMATORS.len(),
        me.halves,
        num(me.cells_per_scale, 3)
    );
    if let Some(b) = &r.mu_star_bar {
        let _ = writeln!(
            s,
            "mu* with its bar {} (estimator spread + 2 standard errors)",
            with_err(b.value, b.total)
        );
    }
    for (name, v) in [
        ("local", &me.local),
        ("band (5.2)", &me.band),
        ("gradients", &me.gradients),
    ] {
        let _ = writeln!(
            s,
            "  {:<14} {}",
            name,
            v.iter().map(pm).collect::<Vec<_>>().join(", ")
        );
    }
    let _ = writeln!(
        s,
        "mu* (NS line)    {}   kappa* (NS line) {}   kappa* (gradients) {}",
        pm(&r.mu_star_regression),
        pm(&r.kappa_star_regression),
        pm(&me.kappa_gradients)
    );
    let _ = writeln!(
        s,
        "mu* theory       full operator {}, first Sonine {}, (4.13) {}",
        refs.full_operator
            .map(|v| num(v, 6))
            .unwrap_or_else(|| NO_VALUE.into()),
        num(refs.first_sonine, 6),
        num(refs.single_eigenvalue, 6)
    );
    let _ = writeln!(
        s,
        "power            injected {}, dissipated {}, imbalance {}",
        pm(&r.power_injected),
        pm(&r.power_dissipated),
        pm(&r.imbalance)
    );
    write_verdict(&mut s, &out.verdict);
    let _ = writeln!(
        s,
        "\n{:>10}  {:>22}  {:>22}  {:>22}  {:>9}  {:>9}  {:>9}  {:>9}",
        "z~", "n~", "T~", "q~", "Kn", "l/h_T", "Tzz/Txx-1", "a2"
    );
    let stride = (r.scaled.len() / 40).max(1);
    for (p, l) in r.scaled.iter().zip(&r.local).step_by(stride) {
        let f = |x: f64, e: Option<f64>| match e {
            Some(e) => with_err(x, e),
            None => num(x, 5),
        };
        let _ = writeln!(
            s,
            "{:>10}  {:>22}  {:>22}  {:>22}  {:>9}  {:>9}  {:>9}  {:>9}",
            num(p.z, 4),
            f(p.n, p.n_err),
            f(p.t, p.t_err),
            f(p.q, p.q_err),
            num(l.kn.value, 3),
            num(l.kn_t.value, 3),
            num(l.anisotropy.value, 3),
            num(l.a2.value, 3)
        );
    }
    Ok(s)
}

/// Run a `dsmc` subcommand.
pub fn run_dsmc(a: &DsmcArgs) -> Result<String> {
    match &a.command {
        DsmcCommand::Hcs(h) => run_hcs(h),
        DsmcCommand::Vibrated(v) => run_vibrated(v),
        DsmcCommand::GreenKubo(g) => super::dsmc_green_kubo::run_green_kubo(g),
        DsmcCommand::Response(r) => super::dsmc_response::run_response(r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The composition behind `ns_profile` starts on the simulated values at the start of
    /// `interior_start` and reports the solved profile at the simulated bin centres above it;
    /// without certified coefficients, or with too little gas, it is an error, not a profile.
    /// (That the restart reproduces a Navier-Stokes profile is tested in tests/dsmc.rs.)
    #[test]
    fn navier_stokes_comparison_starts_on_the_simulated_gas() {
        let bins: Vec<ProfilePoint> = (0..40)
            .map(|i| ProfilePoint {
                z: 0.05 * (i as f64 + 0.5),
                z_lo: 0.05 * i as f64,
                z_hi: 0.05 * (i + 1) as f64,
                n: 5.0 * (-0.05 * i as f64).exp(),
                n_err: None,
                t: 1.0,
                t_err: None,
                q: 0.0,
                q_err: None,
            })
            .collect();
        let mut refs = MuStarReferences {
            full_operator: Some(0.1795397),
            full_operator_err: None,
            kappa_full_operator: Some(1.0701633),
            first_sonine: 0.0,
            single_eigenvalue: 0.0,
        };
        let ns = navier_stokes_from_interior(2, 0.9, &bins, &refs).unwrap();
        let start = interior_start(&bins).unwrap();
        assert_eq!(ns.z_start, start.z);
        assert_eq!(ns.profile[0].temperature, start.temperature);
        assert_eq!(ns.profile[0].density, start.density);
        let heights: Vec<f64> = bins.iter().map(|b| b.z).filter(|&z| z >= start.z).collect();
        assert_eq!(ns.profile.iter().map(|p| p.z).collect::<Vec<_>>(), heights);
        assert!(navier_stokes_from_interior(2, 0.9, &bins[..4], &refs).is_err());
        refs.full_operator = None;
        assert!(navier_stokes_from_interior(2, 0.9, &bins, &refs).is_err());
    }
}
