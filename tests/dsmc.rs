//! DSMC checks, small systems, a few seconds each. What each test stands on:
//!
//! Independent anchors (exact results the simulation must reproduce within its error bars):
//! - exact collision rates: `elastic_limit` (nu = b_d <|c1 - c2|> of the Maxwellian in the HCS)
//!   and `vibrated_collision_rate_is_the_boltzmann_rate` (the elastic barometric column);
//! - Maxwellian moments and the elastic limit: `elastic_limit` (a2 = a3 = 0, zeta0 = 0 exactly),
//!   `elastic_thermal_wall_is_barometric` (n = Nz e^(-z), T = T_w, q = 0);
//! - the spectral solver: `alpha_09_agrees_with_the_self_consistent_hcs` (a2, a3, zeta0 of the
//!   K = 6 self-consistent HCS);
//! - exact identities of the simulated process: `cooling_rate_matches_the_distribution` (zeta0
//!   from the collisions = the exact collision integral of the measured a2, a3 = the pair
//!   average), `no_time_step_bias_at_alpha_half` (results do not depend on the majorant; the
//!   matching scheme is the positive control), `vibrated_energy_balance` (injected = dissipated
//!   power, exact energy bookkeeping), `long_run_is_stable` (the halves of a run agree);
//! - the Navier-Stokes restart: `navier_stokes_from_interior_reproduces_a_navier_stokes_profile`
//!   (a profile of `sonine::profile` restarted from its own values above two mean free paths).
//!
//! Behaviour, not numbers (no value is pinned to the code's own output): reproducibility with
//! 1 and 2 threads and the same seed, typed errors and one-line CLI errors for bad input, a
//! statistic without an error bar refused or flagged in the verdict, the JSON keys the notebooks
//! read. The pair kernel's exact collision rate with a growing majorant, the collision-vector
//! moments and the minimum fit's rejections are unit tests in `src/dsmc/`.

use sonine::dsmc::hcs::{self, HcsConfig, HcsRun, Scheme};
use sonine::dsmc::vibrated::{self, VibratedConfig, Wall};
use sonine::uncertainty::Statistic;
use sonine::SonineError;

mod common;

fn hcs_run(d: usize, alpha: f64, particles: usize, collisions: f64) -> HcsConfig {
    HcsConfig {
        d,
        alpha,
        particles,
        collisions,
        burn_in: 30.0,
        ..Default::default()
    }
}

fn err(e: &Statistic) -> f64 {
    e.stderr().expect("error bar")
}

/// |a - b| within k combined standard errors of two independent estimates.
fn agree(a: &Statistic, b: &Statistic, k: f64) -> bool {
    (a.value - b.value).abs() <= k * (err(a).powi(2) + err(b).powi(2)).sqrt()
}

fn within(a: &Statistic, want: f64, k: f64) -> bool {
    (a.value - want).abs() <= k * err(a)
}

/// Halving the acceptance probability of every candidate (doubling the majorant, the analogue of
/// halving a time step for the sequential process) leaves a2 at alpha = 0.5, d = 3 unchanged;
/// the time-stepped perfect-matching scheme at full acceptance is visibly biased by the same
/// halving, so the comparison has the power to see such a bias.
#[test]
fn no_time_step_bias_at_alpha_half() {
    let base = hcs_run(3, 0.5, 50_000, 200.0);
    let r1 = hcs::run(&base).unwrap();
    let r2 = hcs::run(&HcsConfig {
        majorant: 2.0,
        seed: 2,
        ..base.clone()
    })
    .unwrap();
    assert!(
        agree(&r1.a2, &r2.a2, 3.0),
        "a2 {:?} vs halved acceptance {:?}",
        r1.a2,
        r2.a2
    );
    assert!(
        r2.candidates as f64 / r2.accepted as f64 > 1.8 * r1.candidates as f64 / r1.accepted as f64
    );
    let m1 = hcs::run(&HcsConfig {
        scheme: Scheme::Matching { fraction: 1.0 },
        ..base.clone()
    })
    .unwrap();
    let m2 = hcs::run(&HcsConfig {
        scheme: Scheme::Matching { fraction: 0.5 },
        ..base.clone()
    })
    .unwrap();
    let sep = (m2.a2.value - m1.a2.value) / (err(&m1.a2).powi(2) + err(&m2.a2).powi(2)).sqrt();
    assert!(sep > 5.0, "matching: {:?} -> {:?}", m1.a2, m2.a2);
    assert!(m1.a2.value < r1.a2.value - 5.0 * err(&r1.a2));
}

/// 1000 collisions per particle with a rescaling after every one: the unscaled temperature
/// drops by more than a hundred orders of magnitude, and the two halves of the series agree.
#[test]
fn long_run_is_stable() {
    let r = hcs::run(&hcs_run(3, 0.5, 10_000, 1000.0)).unwrap();
    assert!(
        r.log10_temperature_ratio < -100.0,
        "{}",
        r.log10_temperature_ratio
    );
    let [h1, h2] = &r.a2_halves;
    assert!(agree(h1, h2, 3.0), "{h1:?} vs {h2:?}");
    assert!(r.a2.value.is_finite() && r.a2.value > 0.0);
}

/// Elastic gas: a2, a3 vanish within 3 error bars and zeta0 = 0 exactly (no energy is lost).
#[test]
fn elastic_limit() {
    for d in [2, 3] {
        let r = hcs::run(&hcs_run(d, 1.0, 50_000, 100.0)).unwrap();
        assert!(within(&r.a2, 0.0, 3.0), "d = {d}: a2 {:?}", r.a2);
        assert!(within(&r.a3, 0.0, 3.0), "d = {d}: a3 {:?}", r.a3);
        assert_eq!(r.zeta0.value, 0.0);
        // collision frequency of the Maxwellian: nu = b_d <|c1 - c2|> = sqrt(2 pi) (d = 2),
        // 2 sqrt(2 pi) (d = 3)
        let nu = if d == 3 { 2.0 } else { 1.0 } * (2.0 * std::f64::consts::PI).sqrt();
        assert!(within(&r.nu, nu, 3.0), "d = {d}: nu {:?} vs {nu}", r.nu);
    }
}

/// The cooling rate measured from the collisions (frequency times energy loss) agrees with the
/// value of the measured distribution: from its Sonine coefficients a2, a3 through the exact
/// collision integral, and from the pair average (1 - alpha^2) B3 <|c1 - c2|^3>/(2d).
#[test]
fn cooling_rate_matches_the_distribution() {
    for (d, alpha) in [(3, 0.5), (2, 0.7)] {
        let r = hcs::run(&hcs_run(d, alpha, 50_000, 200.0)).unwrap();
        assert!(
            within(&r.zeta0_minus_sonine, 0.0, 3.0),
            "d = {d} alpha = {alpha}: zeta0 {:?}, from a2, a3 {:?}",
            r.zeta0,
            r.zeta0_sonine
        );
        assert!(
            agree(&r.zeta0, &r.zeta0_pairs, 3.0),
            "{:?} vs {:?}",
            r.zeta0,
            r.zeta0_pairs
        );
        // and the Sonine value follows from the library's formula with these a2, a3
        let z = hcs::zeta0_sonine(d, alpha, r.a2.value, r.a3.value).unwrap();
        assert!((z - r.zeta0_sonine.value).abs() < 3.0 * err(&r.zeta0_sonine));
    }
}

/// alpha = 0.9, d = 3: a2 and a3 agree with the K = 6 self-consistent HCS within 3 error bars,
/// with error bars below 3e-4.
#[test]
fn alpha_09_agrees_with_the_self_consistent_hcs() {
    let r = hcs::run(&hcs_run(3, 0.9, 100_000, 250.0)).unwrap();
    let s = sonine::hcs::solve(3, 0.9, 6, 1.0).unwrap();
    assert!(
        err(&r.a2) < 3e-4 && err(&r.a3) < 3e-4,
        "{:?} {:?}",
        r.a2,
        r.a3
    );
    assert!(within(&r.a2, s.a[0], 3.0), "a2 {:?} vs {}", r.a2, s.a[0]);
    assert!(within(&r.a3, s.a[1], 3.0), "a3 {:?} vs {}", r.a3, s.a[1]);
    assert!(
        within(&r.zeta0, s.zeta0, 3.0),
        "zeta0 {:?} vs {}",
        r.zeta0,
        s.zeta0
    );
    // the histogram is normalised: sum of fractions + overflow = 1
    let total: f64 = r.histogram.iter().map(|b| b.fraction).sum::<f64>() + r.histogram_overflow;
    assert!((total - 1.0).abs() < 1e-9);
    // a long enough run: every statistic has its bar, nothing flagged
    assert!(r.verdict.ok, "{:?}", r.verdict.flags);
}

/// A statistic without its error bar is never reported silently: a run with one measurement
/// (no bar possible) is refused, and a run with too few blocks is flagged in the verdict.
#[test]
fn a_statistic_without_its_bar_is_refused_or_flagged() {
    let e = hcs::run(&HcsConfig {
        particles: 10,
        collisions: 1.0,
        ..Default::default()
    })
    .unwrap_err();
    assert!(matches!(e, SonineError::InvalidParameter(_)), "{e}");
    let r = hcs::run(&HcsConfig {
        particles: 100,
        collisions: 4.0,
        burn_in: 2.0,
        ..Default::default()
    })
    .unwrap();
    assert!(r.a2.error.is_some());
    assert!(!r.verdict.ok);
    assert!(
        r.verdict.flags.iter().any(|f| f.contains("too short")),
        "{:?}",
        r.verdict.flags
    );
}

fn numbers(r: &HcsRun) -> Vec<f64> {
    let mut v = vec![
        r.a2.value,
        r.a3.value,
        r.zeta0.value,
        r.nu.value,
        err(&r.a2),
    ];
    v.extend(r.histogram.iter().map(|b| b.chi));
    v.push(r.accepted as f64);
    v.push(r.candidates as f64);
    v
}

/// Same seed, same numbers: with one and with two threads, HCS and vibrated gas.
#[test]
fn same_seed_same_numbers_whatever_the_threads() {
    let cfg = HcsConfig {
        cell_size: 5_000,
        ..hcs_run(2, 0.6, 20_000, 20.0)
    };
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let a = pool(1).install(|| hcs::run(&cfg)).unwrap();
    let b = pool(2).install(|| hcs::run(&cfg)).unwrap();
    assert_eq!(a.cells, 4);
    assert_eq!(numbers(&a), numbers(&b));
    let c = hcs::run(&HcsConfig { seed: 9, ..cfg }).unwrap();
    assert_ne!(numbers(&a), numbers(&c));

    let v = VibratedConfig {
        alpha: 0.8,
        nz: 2.0,
        particles: 500,
        replicas: 2,
        time: 10.0,
        burn_in: 5.0,
        ..Default::default()
    };
    let x = pool(1).install(|| vibrated::run(&v)).unwrap();
    let y = pool(2).install(|| vibrated::run(&v)).unwrap();
    assert_eq!(x.profile, y.profile);
    assert_eq!(x.mu_star, y.mu_star);
    assert_eq!(x.power_injected, y.power_injected);
}

/// Elastic gas on a thermal wall: the equilibrium barometric profile n = Nz e^(-z) (m g/T_w = 1),
/// T = T_w and q = 0, within the error bars (mean squared normalised residual ~ 1, none beyond
/// 5 sigma), reached from a uniform initial column.
#[test]
fn elastic_thermal_wall_is_barometric() {
    let nz = 1.5;
    let r = vibrated::run(&VibratedConfig {
        alpha: 1.0,
        nz,
        particles: 2_000,
        replicas: 2,
        time: 300.0,
        burn_in: 40.0,
        ..Default::default()
    })
    .unwrap();
    let mut chi2 = [0.0; 3];
    let mut count = 0;
    for p in r.profile.iter().filter(|p| p.z < 4.0) {
        let n_exact = nz * ((-p.z_lo).exp() - (-p.z_hi).exp()) / (p.z_hi - p.z_lo);
        let res = [
            (p.n - n_exact) / p.n_err.unwrap(),
            (p.t - 1.0) / p.t_err.unwrap(),
            p.q / p.q_err.unwrap(),
        ];
        for k in 0..3 {
            assert!(res[k].abs() < 5.0, "z = {}: residual {k} = {}", p.z, res[k]);
            chi2[k] += res[k] * res[k];
        }
        count += 1;
    }
    assert!(count >= 20, "{count} bins");
    for (k, c) in chi2.iter().enumerate() {
        let m = c / count as f64;
        assert!(
            m < 2.0,
            "quantity {k}: mean squared residual {m} over {count} bins"
        );
    }
    assert!(within(&r.t0, 1.0, 3.0), "{:?}", r.t0);
    assert_eq!(r.power_dissipated.value, 0.0);
}

/// The collision frequency of the elastic column on a thermal wall is the exact Boltzmann rate
/// of its equilibrium, a Maxwellian at T_w = 1 with the barometric density n = Nz e^(-z): a
/// particle in a cell of height dz collides at the rate n_c b_d <|g|>, <|g|> = sqrt(pi) (d = 2),
/// 4/sqrt(pi) (d = 3), with n_c the cell's mean density, so the mean frequency per particle is
/// nu = b_d <|g|> (1 - 1/N) sum_c m_c^2 / (dz Nz), m_c = Nz (e^(-z_c) - e^(-z_c - dz)) the
/// column mass of cell c (positions are independent in equilibrium; 1 - 1/N from the pairs
/// n_c (n_c - 1)). With 0.4 (d = 2) and 1 (d = 3) collisions per particle and step in the
/// densest cells the majorant grows during many cell-steps: the old candidate count, fixed from
/// the bound at the start of the step, gave nu 1.1% (7 error bars) low at d = 2 and 1.7%
/// (11 error bars) low at d = 3.
#[test]
fn vibrated_collision_rate_is_the_boltzmann_rate() {
    let pi = std::f64::consts::PI;
    for (d, nz, dz, dt) in [(2usize, 6.0, 0.04, 0.02), (3usize, 3.0, 0.1, 0.05)] {
        let cfg = VibratedConfig {
            d,
            alpha: 1.0,
            nz,
            particles: 2_000,
            replicas: 2,
            time: 100.0,
            burn_in: 20.0,
            dz: Some(dz),
            dt: Some(dt),
            ..Default::default()
        };
        let r = vibrated::run(&cfg).unwrap();
        let (b, mean_g) = if d == 3 {
            (pi, 4.0 / pi.sqrt())
        } else {
            (2.0, pi.sqrt())
        };
        let dz = r.grid.dz;
        let mass2: f64 = (0..r.grid.cells)
            .map(|c| {
                let z = c as f64 * dz;
                (nz * ((-z).exp() - (-z - dz).exp())).powi(2)
            })
            .sum();
        let exact = b * mean_g * (1.0 - 1.0 / cfg.particles as f64) * mass2 / (dz * nz);
        assert!(
            within(&r.collision_frequency, exact, 3.0),
            "d = {d}: nu = {:?}, exact {exact}",
            r.collision_frequency
        );
        assert!(err(&r.collision_frequency) < 0.004 * exact);
    }
}

/// Injected power equals dissipated power within 1% (and within the error bar), for both walls;
/// the energy bookkeeping is exact up to rounding.
#[test]
fn vibrated_energy_balance() {
    for wall in [Wall::Thermal, Wall::Sawtooth] {
        let r = vibrated::run(&VibratedConfig {
            d: 2,
            alpha: 0.8,
            nz: 3.0,
            wall,
            particles: 2_000,
            replicas: 2,
            time: 100.0,
            burn_in: 50.0,
            ..Default::default()
        })
        .unwrap();
        assert!(
            r.imbalance.value.abs() < 0.01,
            "{wall:?}: {:?}",
            r.imbalance
        );
        assert!(
            within(&r.imbalance, 0.0, 3.0),
            "{wall:?}: {:?}",
            r.imbalance
        );
        assert!(r.bookkeeping_residual < 1e-9, "{}", r.bookkeeping_residual);
        assert!(r.power_injected.value > 0.0);
        assert!(r.dz_over_mfp <= 0.3 && r.collision_prob_max <= 0.12);
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let bad = |c: HcsConfig| hcs::run(&c).unwrap_err();
    assert!(matches!(
        bad(HcsConfig {
            particles: 1,
            ..Default::default()
        }),
        SonineError::InvalidParameter(_)
    ));
    for alpha in [0.0, 1.5, -0.2, f64::NAN] {
        assert!(matches!(
            bad(HcsConfig {
                alpha,
                ..Default::default()
            }),
            SonineError::InvalidAlpha(_)
        ));
    }
    assert!(matches!(
        bad(HcsConfig {
            d: 4,
            ..Default::default()
        }),
        SonineError::InvalidDimension(4)
    ));
    let vbad = |c: VibratedConfig| vibrated::run(&c).unwrap_err();
    for nz in [0.0, -1.0, f64::INFINITY] {
        assert!(matches!(
            vbad(VibratedConfig {
                nz,
                ..Default::default()
            }),
            SonineError::InvalidParameter(_)
        ));
    }
    assert!(matches!(
        vbad(VibratedConfig {
            particles: 1,
            ..Default::default()
        }),
        SonineError::InvalidParameter(_)
    ));
    for alpha in [1.01, 0.0, -0.3, f64::NAN] {
        assert!(matches!(
            vbad(VibratedConfig {
                alpha,
                ..Default::default()
            }),
            SonineError::InvalidAlpha(_)
        ));
    }
}

/// The command line reports bad input as one `error:` line with exit status 2.
#[test]
fn cli_bad_input_is_one_line() {
    let bin = common::SONINE;
    for args in [
        vec!["dsmc", "hcs", "--particles", "1"],
        vec!["dsmc", "hcs", "--alpha", "1.5"],
        vec!["dsmc", "hcs", "--alpha", "0"],
        vec!["dsmc", "hcs", "--particles", "10", "--collisions", "1"],
        vec!["dsmc", "vibrated", "--nz", "0"],
        vec!["dsmc", "vibrated", "--nz", "-1"],
        vec!["dsmc", "vibrated", "--alpha", "0"],
        vec!["dsmc", "vibrated", "--alpha", "1.2"],
        vec!["dsmc", "vibrated", "--alpha", "-0.5"],
        vec!["dsmc", "vibrated", "--dz", "0", "--dt", "0.001"],
        vec!["dsmc", "vibrated", "--particles", "1"],
        vec!["dsmc", "vibrated", "--dz", "0.01"],
        vec!["dsmc", "vibrated", "--wall", "bumpy"],
    ] {
        let (code, out, err) = common::run(bin, &args);
        assert_eq!(code, 2, "{args:?}");
        assert!(
            err.starts_with("error: ") && err.trim_end().lines().count() == 1,
            "{args:?}: {err}"
        );
        assert!(out.is_empty());
    }
}

/// A small CLI run gives the documented JSON keys, and the same seed the same numbers.
#[test]
fn cli_hcs_json_keys_and_reproducible() {
    let bin = common::SONINE;
    let args = [
        "dsmc",
        "hcs",
        "--dim",
        "2",
        "--alpha",
        "0.8",
        "--particles",
        "4000",
        "--collisions",
        "40",
        "--burn-in",
        "10",
        "--terms",
        "4",
        "--json",
    ];
    let run = || {
        let (code, out, _) = common::run(bin, &args);
        assert_eq!(code, 0);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        (v, out)
    };
    let ((a, bytes_a), (b, bytes_b)) = (run(), run());
    // same inputs, same bytes: the wall time goes to stderr, not into the JSON
    assert_eq!(bytes_a, bytes_b);
    assert!(a.get("elapsed_s").is_none() && a.get("collisions_per_second").is_none());
    for k in [
        "a2",
        "a2_err",
        "a3",
        "a3_err",
        "zeta0",
        "zeta0_err",
        "histogram",
        "acceptance",
        "burn_in",
        "verdict",
    ] {
        assert!(a.get(k).is_some(), "missing {k}");
    }
    assert_eq!(a["spectral"]["by_terms"].as_array().unwrap().len(), 3);
    for k in ["a2", "a3", "zeta0", "histogram"] {
        assert_eq!(a[k], b[k]);
    }
}

/// The Navier-Stokes comparison started inside the gas reproduces a Navier-Stokes profile it is
/// given as "simulated" data: the wall profile of `sonine::profile` binned like a simulation,
/// restarted (as `sonine dsmc vibrated` does for its `ns_profile`) from the start that
/// `vibrated::interior_start` picks two mean free paths above the wall, agrees with itself above
/// that height.
#[test]
fn navier_stokes_from_interior_reproduces_a_navier_stokes_profile() {
    use sonine::dsmc::vibrated::{interior_start, ProfilePoint};
    use sonine::profile::{solve, Boundary, Parameters};
    let (d, alpha, kappa, mu) = (2, 0.9, 1.0701633, 0.1795397);
    let zeta0 = sonine::model::reference::zeta0_first_sonine(d, alpha).unwrap();
    let par = Parameters::new(d, kappa, mu, zeta0).unwrap();
    let sol = solve(&par, &Boundary::Wall { nz: 7.0 }, Some(3.0)).unwrap();
    let dz = 0.01;
    let bins: Vec<ProfilePoint> = (0..300)
        .map(|i| {
            let z = (i as f64 + 0.5) * dz;
            let p = sol.at(z).unwrap();
            ProfilePoint {
                z,
                z_lo: z - dz / 2.0,
                z_hi: z + dz / 2.0,
                n: p.density,
                n_err: None,
                t: p.temperature,
                t_err: None,
                q: p.heat_flux,
                q_err: None,
            }
        })
        .collect();
    let start = interior_start(&bins).unwrap();
    // the start is the first bin with two mean free paths (int n dz >= 2) of gas below its top
    let below: f64 = bins
        .iter()
        .filter(|b| b.z <= start.z)
        .map(|b| b.n * dz)
        .sum();
    let last = bins.iter().find(|b| b.z == start.z).unwrap();
    assert!(
        below >= 2.0 && below - last.n * dz < 2.0,
        "start {} with {below}",
        start.z
    );
    assert_eq!((start.temperature, start.density), (last.t, last.n));
    let restarted = solve(
        &par,
        &Boundary::Interior {
            z: start.z,
            temperature: start.temperature,
            density: start.density,
        },
        Some(bins.last().unwrap().z),
    )
    .unwrap();
    let mut compared = 0;
    for b in bins.iter().filter(|b| b.z >= start.z) {
        let p = restarted.at(b.z).unwrap();
        assert!((p.temperature - b.t).abs() < 1e-7 * b.t.max(1e-3));
        assert!((p.density - b.n).abs() < 1e-7 * b.n.max(1e-3));
        compared += 1;
    }
    assert!(compared > 100);
    // too little gas: an error, not a start at the wall
    assert!(interior_start(&bins[..3]).is_err());
}

/// `dsmc vibrated --json` carries the keys the notebooks read, a verdict (`ok`, `flags`), the
/// Navier-Stokes profile composed by the command line (starting on the simulated n~, T~ of the
/// first bin with two mean free paths below it), and no number without its bar unless the
/// verdict says so.
#[test]
fn cli_vibrated_json_has_the_verdict_and_the_navier_stokes_profile() {
    let bin = common::SONINE;
    let (code, out, _) = common::run(
        bin,
        &[
            "dsmc",
            "vibrated",
            "--alpha",
            "0.8",
            "--nz",
            "3",
            "--particles",
            "1000",
            "--replicas",
            "2",
            "--time",
            "20",
            "--burn-in",
            "10",
            "--json",
        ],
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "t0",
        "t_wall",
        "q_wall",
        "q_wall_balance",
        "t_m_over_t0",
        "local_m",
        "local",
        "mu_star_estimates",
        "z_m_scaled",
        "t_m_scaled",
        "mu_star",
        "mu_star_err",
        "mu_star_windows",
        "kappa_star_regression",
        "references",
        "energy",
        "profile",
        "ns_profile",
        "minimum_issue",
        "verdict",
        "mu_star_bar",
        "navier_stokes_validity",
        "units",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!(v["references"]["full_operator"].is_number());
    assert_eq!(
        v["units"].as_str(),
        Some(sonine::dsmc::vibrated::SCALED_UNITS)
    );
    assert_eq!(v["navier_stokes_validity"]["max_kn"].as_f64(), Some(0.45));
    assert!(v["energy"]["imbalance_err"].is_number());
    // (estimator, half-width in cells, {value, error})
    assert!(v["mu_star_windows"][0][0].is_string());
    assert!(v["mu_star_windows"][0][1].is_number());
    assert!(v["mu_star_windows"][0][2].get("value").is_some());
    for k in ["kn", "kn_n", "kn_t", "kn_q", "anisotropy", "a2"] {
        assert!(v["local_m"][k].get("value").is_some(), "local_m.{k}");
        assert!(v["local"][0][k].get("value").is_some(), "local.{k}");
    }
    assert!(v["mu_star_estimates"]["halves"].is_array());
    assert!(v["q_wall_balance"]["value"].is_number());
    let flags = v["verdict"]["flags"].as_array().unwrap();
    assert_eq!(v["verdict"]["ok"].as_bool().unwrap(), flags.is_empty());
    if v["mu_star"].is_null() || v["mu_star_err"].is_null() {
        assert!(flags.iter().any(|f| f.as_str().unwrap().contains("mu*")));
    }
    let ns = &v["ns_profile"];
    let z0 = ns["z_start"].as_f64().unwrap();
    let p = v["profile"].as_array().unwrap();
    let mut below = 0.0;
    let first = p
        .iter()
        .find(|q| {
            below += q["n"].as_f64().unwrap()
                * (q["z_hi"].as_f64().unwrap() - q["z_lo"].as_f64().unwrap());
            below >= 2.0
        })
        .unwrap();
    assert_eq!(first["z"].as_f64().unwrap(), z0);
    let ns0 = &ns["profile"][0];
    assert_eq!(ns0["z"].as_f64().unwrap(), z0);
    assert!((ns0["temperature"].as_f64().unwrap() - first["t"].as_f64().unwrap()).abs() < 1e-12);
    assert!((ns0["density"].as_f64().unwrap() - first["n"].as_f64().unwrap()).abs() < 1e-12);
}
