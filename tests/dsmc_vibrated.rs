//! Tests of the vibrated-gas analysis (issue 18).
//!
//! - Independent anchor: the mu* estimators recover the mu* of a Navier-Stokes profile
//!   (`sonine::profile`, full-operator kappa*, mu* of the physics notes section 10, d = 2,
//!   alpha = 0.9, Nz = 7) from cells with noise of the simulation's size
//!   (`estimators_recover_mu_star_of_a_navier_stokes_profile`); the local Knudsen numbers of that
//!   profile equal 1/(c_d p~) (`knudsen_number_is_one_over_cd_p`).
//! - Exact identity: in the steady state the heat flux at the wall is the injected power
//!   (`heat_flux_at_the_wall_is_the_injected_power`).
//! - Behaviour: the default cell is at most a third of the mean free path
//!   (`default_cell_resolves_the_mean_free_path`); T_m scaled by T extrapolated to the wall moves
//!   less when dz is halved than T_m scaled by the lowest cell's T0
//!   (`wall_temperature_scale_does_not_move_with_the_grid`); a grid that does not resolve the
//!   mean free path is flagged (`coarse_grid_is_flagged`); bad input is a one-line error.
//! - The Navier-Stokes validity criterion (Kn at the minimum) is the library's and reaches the
//!   verdict (`knudsen_criterion_flags_the_collapsed_layer`,
//!   `verdict_flags_a_minimum_outside_the_navier_stokes_regime`); the estimator spread is part of
//!   mu*'s bar (`mu_star_bar_carries_the_estimator_spread`); the scaled profile is what the units
//!   string says (`scaled_units_are_the_wall_temperature_scaling`).

use sonine::dsmc::streams;
use sonine::dsmc::vibrated::{
    self, knudsen, mfp_constant, mu_star_bar, navier_stokes_validity, CellProfile, MinimumPlan,
    VibratedConfig, Wall, ESTIMATORS, MAIN_WINDOW, MAX_DZ_OVER_MFP, MAX_KNUDSEN_AT_MINIMUM,
};
use sonine::profile::{solve, Boundary, Parameters};
use sonine::uncertainty::Statistic;

/// Full operator at d = 2, alpha = 0.9 (physics notes section 10).
const KAPPA: f64 = 1.0701633;
const MU: f64 = 0.1795397;

fn err(e: &Statistic) -> f64 {
    e.stderr().expect("an error bar")
}

/// The Navier-Stokes profile of the notes' example in simulation units with T0 = 1 (scale
/// invariance: z = z~, n = n~, T = T~, q = q~ kappa~0 sqrt 2), sampled at cell centres.
fn ns_cells(dz: f64, cells: usize) -> CellProfile {
    let zeta0 = sonine::model::reference::zeta0_first_sonine(2, 0.9).unwrap();
    let par = Parameters::new(2, KAPPA, MU, zeta0).unwrap();
    let top = (cells as f64) * dz;
    let sol = solve(&par, &Boundary::Wall { nz: 7.0 }, Some(top)).unwrap();
    let k0 = sonine::references::kappa_tilde_0(2).unwrap() * 2f64.sqrt();
    let pts: Vec<_> = (0..cells)
        .map(|c| sol.at((c as f64 + 0.5) * dz).unwrap())
        .collect();
    CellProfile {
        dz,
        n: pts.iter().map(|p| p.density).collect(),
        t: pts.iter().map(|p| p.temperature).collect(),
        q: pts.iter().map(|p| p.heat_flux * k0).collect(),
        anisotropy: vec![0.0; cells],
        a2: vec![0.0; cells],
    }
}

/// Three estimators over three windows recover mu* of a Navier-Stokes profile: on exact cells
/// within 1% (the discretisation), and with independent Gaussian noise per cell of the size the
/// simulation shows at the minimum (relative 0.4% on n, 0.3% on T, 1% on q; d = 2, alpha = 0.9,
/// Nz = 7, 16 000 particles, dz of 14 cells per scale height) the mean over 40 noisy copies is
/// within 3 standard errors plus that 1% of the true mu*, and the single-copy spread (the
/// statistical bar of one run) is smaller than 0.1 mu*.
#[test]
fn estimators_recover_mu_star_of_a_navier_stokes_profile() {
    let kt0 = sonine::references::kappa_tilde_0(2).unwrap();
    let exact = ns_cells(0.004, 300);
    let plan = MinimumPlan::new(&exact, 300).unwrap();
    assert!(plan.cells_per_scale > 8.0, "{plan:?}");
    let m = plan.measure(&exact, 2, kt0);
    // the notes' z~_m = 0.3686, T~_m = 0.0771
    assert!(
        (m.z_m - 0.3686).abs() < 2e-3 && (m.t_m - 0.0771).abs() < 2e-4,
        "{m:?}"
    );
    for (k, name) in ESTIMATORS.iter().enumerate() {
        for (w, v) in m.by_estimator[k].iter().enumerate() {
            assert!((v / MU - 1.0).abs() < 0.01, "{name} window {w}: {v}");
        }
    }
    assert!(
        (m.kappa_band / KAPPA - 1.0).abs() < 0.02,
        "{}",
        m.kappa_band
    );
    assert!(
        (m.kappa_gradients / KAPPA - 1.0).abs() < 0.02,
        "{}",
        m.kappa_gradients
    );
    assert!(m.systematic() < 0.01 * MU);
    assert!(m.anisotropy.abs() < 1e-12 && m.a2.abs() < 1e-12);

    let copies = 40;
    let mut rng = streams(18, 1).pop().unwrap();
    let mut vals = vec![vec![Vec::new(); 3]; 3];
    for _ in 0..copies {
        let mut p = exact.clone();
        for ((n, t), q) in p.n.iter_mut().zip(p.t.iter_mut()).zip(p.q.iter_mut()) {
            *n *= 1.0 + 0.004 * rng.normal_pair().0;
            *t *= 1.0 + 0.003 * rng.normal_pair().0;
            *q *= 1.0 + 0.01 * rng.normal_pair().0;
        }
        let m = plan.measure(&p, 2, kt0);
        for (vk, mk) in vals.iter_mut().zip(&m.by_estimator) {
            for (vw, x) in vk.iter_mut().zip(mk) {
                vw.push(*x);
            }
        }
    }
    for (name, vk) in ESTIMATORS.iter().zip(&vals) {
        for (w, v) in vk.iter().enumerate() {
            assert!(v.iter().all(|x| x.is_finite()), "{name} {w}");
            let mean = v.iter().sum::<f64>() / copies as f64;
            let sd =
                (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (copies - 1) as f64).sqrt();
            let se = sd / (copies as f64).sqrt();
            eprintln!("{name} window {w}: mean {mean:.5} sd {sd:.5} (mu* {MU})");
            assert!(
                (mean - MU).abs() < 3.0 * se + 0.01 * MU,
                "{name} window {w}: {mean} +- {se}"
            );
            if w == MAIN_WINDOW {
                assert!(sd < 0.1 * MU, "{name}: single-copy bar {sd}");
            }
        }
    }
}

/// Kn = l m g/T with l = 1/(c_d n) equals 1/(c_d p~), p~ = n~ T~ the column weight above z; for
/// the Navier-Stokes profile, whose p~ = n~ T~ falls from Nz at the wall, it is 1/(c_d Nz) at z = 0.
#[test]
fn knudsen_number_is_one_over_cd_p() {
    let p = ns_cells(0.004, 300);
    let cd = mfp_constant(2).unwrap();
    assert!((cd - 2.0 * 2f64.sqrt()).abs() < 1e-15);
    assert!((mfp_constant(3).unwrap() - 2f64.sqrt() * std::f64::consts::PI).abs() < 1e-15);
    for c in [0, 50, 100, 200] {
        let k = knudsen(2, [p.n[c], p.t[c], p.q[c]], [0.0, 0.0, 0.0]);
        assert!((k[0] * cd * p.n[c] * p.t[c] - 1.0).abs() < 1e-12);
    }
    // column weight at the lowest cell centre is close to Nz = 7
    let k = knudsen(2, [p.n[0], p.t[0], p.q[0]], [0.0; 3]);
    assert!((k[0] * cd * 7.0 - 1.0).abs() < 0.02, "{}", k[0]);
}

fn quick(d: usize, nz: f64) -> VibratedConfig {
    VibratedConfig {
        d,
        alpha: 0.9,
        nz,
        particles: 1000,
        replicas: 2,
        time: 10.0,
        burn_in: 20.0,
        chunks: 20,
        ..Default::default()
    }
}

/// The automatic cell is at most a third of the hard-sphere mean free path of the densest cell
/// measured during the run (it was 0.71 mean free paths before), in d = 2 and d = 3.
#[test]
fn default_cell_resolves_the_mean_free_path() {
    for (d, nz) in [(2, 7.0), (3, 2.0)] {
        let r = vibrated::run(&quick(d, nz)).unwrap();
        assert!(
            r.dz_over_mfp <= MAX_DZ_OVER_MFP,
            "d = {d}: dz/l = {}",
            r.dz_over_mfp
        );
        assert!(!r
            .verdict
            .flags
            .iter()
            .any(|f| f.contains("does not resolve the mean free path")));
    }
}

/// A grid of a whole mean free path is flagged (the run still reports its numbers).
#[test]
fn coarse_grid_is_flagged() {
    let r = vibrated::run(&VibratedConfig {
        dz: Some(0.05),
        dt: Some(0.005),
        ..quick(2, 7.0)
    })
    .unwrap();
    assert!(r.dz_over_mfp > 1.0, "{}", r.dz_over_mfp);
    assert!(!r.verdict.ok);
    assert!(r
        .verdict
        .flags
        .iter()
        .any(|f| f.contains("does not resolve the mean free path")));
}

fn fixed(dz: f64, dt: f64) -> VibratedConfig {
    VibratedConfig {
        d: 2,
        alpha: 0.9,
        nz: 4.0,
        wall: Wall::Thermal,
        particles: 2000,
        replicas: 4,
        time: 60.0,
        burn_in: 30.0,
        dz: Some(dz),
        dt: Some(dt),
        seed: 3,
        ..Default::default()
    }
}

/// Halving dz from 0.6 to 0.3 mean free paths (d = 2, alpha = 0.9, Nz = 4, thermal wall) moves
/// T0 of the lowest cell by many error bars, and with it T_m/T0; T_m/T_wall, with T
/// extrapolated to the wall over a fixed length, moves less than half as much and within 3
/// error bars.
#[test]
fn wall_temperature_scale_does_not_move_with_the_grid() {
    let a = vibrated::run(&fixed(0.02, 0.004)).unwrap();
    let b = vibrated::run(&fixed(0.01, 0.004)).unwrap();
    let diff = |x: &Statistic, y: &Statistic| (x.value - y.value, err(x).hypot(err(y)));
    let (d0, e0) = diff(&a.t_m_over_t0, &b.t_m_over_t0);
    let (dw, ew) = diff(&a.t_m_scaled, &b.t_m_scaled);
    eprintln!("T_m/T0: {d0:+.5} +- {e0:.5}; T_m/T_wall: {dw:+.5} +- {ew:.5}");
    assert!(d0.abs() > 4.0 * e0, "T0 scale did not move: {d0} +- {e0}");
    assert!(
        dw.abs() < 0.5 * d0.abs() && dw.abs() < 3.0 * ew,
        "{dw} +- {ew}"
    );
}

/// Energy conservation: in the steady state the heat flux through z = 0 equals the power the
/// wall injects. q extrapolated to the wall (quadratic over one mean free path) holds it to 0.5%
/// for both walls on a fine grid (dz = 0.005, a twelfth of the mean free path at the wall,
/// collision probability about 0.02 per step); it read about 3% low with post-collision sampling
/// and the old grid. Not within 3 error bars: measured -0.16% +- 0.06% (thermal) and
/// +0.20% +- 0.05% (sawtooth), a residual of the wall's sign, i.e. of the extrapolation through
/// the Knudsen layer (docs/dsmc.md).
#[test]
fn heat_flux_at_the_wall_is_the_injected_power() {
    for wall in [Wall::Thermal, Wall::Sawtooth] {
        let r = vibrated::run(&VibratedConfig {
            wall,
            time: 40.0,
            ..fixed(0.005, 0.001)
        })
        .unwrap();
        let b = &r.q_wall_balance;
        eprintln!("{wall:?}: q(wall)/injected - 1 = {} +- {}", b.value, err(b));
        assert!(b.value.abs() < 0.005 && err(b) < 0.002, "{wall:?}: {b:?}");
    }
}

/// The Navier-Stokes validity criterion is the library's: Kn(z_m) above
/// [`MAX_KNUDSEN_AT_MINIMUM`] is flagged, at or below it is not, and an unmeasured Kn (no
/// interior minimum) is neither. The collapsed layer of the committed scan (d = 3, alpha = 0.9,
/// Nz = 7: Kn = 2.50 +- 0.55, notebooks/data/vibrated_scan) is outside; the thick d = 2 columns
/// (Kn 0.27-0.32 at Nz = 7) are inside.
#[test]
fn knudsen_criterion_flags_the_collapsed_layer() {
    let collapsed = navier_stokes_validity(Statistic::new(2.5028, 0.5505));
    assert_eq!(collapsed.within, Some(false));
    let f = collapsed.flag().expect("the collapsed layer is flagged");
    assert!(
        f.contains("outside the Navier-Stokes regime") && f.contains("2.503"),
        "{f}"
    );
    let thick = navier_stokes_validity(Statistic::new(0.298, 0.006));
    assert_eq!(thick.within, Some(true));
    assert!(thick.flag().is_none());
    let edge = navier_stokes_validity(Statistic::without_bar(MAX_KNUDSEN_AT_MINIMUM));
    assert_eq!(edge.within, Some(true));
    let above = navier_stokes_validity(Statistic::without_bar(MAX_KNUDSEN_AT_MINIMUM * 1.001));
    assert_eq!(above.within, Some(false));
    let none = navier_stokes_validity(Statistic::without_bar(f64::NAN));
    assert_eq!(none.within, None);
    assert!(none.flag().is_none());
}

/// The criterion reaches the verdict of a run: a thin column (d = 2, alpha = 0.7, Nz = 1, whose
/// minimum sits at Kn about 0.8, scan point d2_a0.7_nz1_thermal) is flagged as outside the
/// Navier-Stokes regime; a thick one (Nz = 7, alpha = 0.9, Kn about 0.3) is not flagged for it.
#[test]
fn verdict_flags_a_minimum_outside_the_navier_stokes_regime() {
    let flagged = |r: &vibrated::VibratedRun| {
        r.verdict
            .flags
            .iter()
            .any(|f| f.contains("outside the Navier-Stokes regime"))
    };
    let thin = vibrated::run(&VibratedConfig {
        alpha: 0.7,
        time: 20.0,
        ..quick(2, 1.0)
    })
    .unwrap();
    assert_eq!(thin.minimum_issue, None);
    let kn = thin.navier_stokes_validity.kn.value;
    assert!(kn > MAX_KNUDSEN_AT_MINIMUM, "Nz = 1: Kn(z_m) = {kn}");
    assert_eq!(thin.navier_stokes_validity.within, Some(false));
    assert!(flagged(&thin) && !thin.verdict.ok, "{:?}", thin.verdict);
    let thick = vibrated::run(&VibratedConfig {
        time: 20.0,
        ..quick(2, 7.0)
    })
    .unwrap();
    assert_eq!(thick.minimum_issue, None);
    let kn = thick.navier_stokes_validity.kn.value;
    assert!(kn < MAX_KNUDSEN_AT_MINIMUM, "Nz = 7: Kn(z_m) = {kn}");
    assert!(!flagged(&thick), "{:?}", thick.verdict);
}

/// The estimator spread is part of mu*'s printed bar: total = spread + 2 standard errors
/// (the crate's one rule), with both parts kept; a missing part is named, not dropped.
#[test]
fn mu_star_bar_carries_the_estimator_spread() {
    let b = mu_star_bar(&Statistic::new(0.2, 0.01), 0.03).unwrap();
    assert!((b.total - (0.03 + 2.0 * 0.01)).abs() < 1e-15, "{b:?}");
    assert_eq!(b.parts.estimator_spread.map(|x| x.get()), Some(0.03));
    assert_eq!(b.parts.statistical.map(|x| x.get()), Some(0.01));
    assert!(b.parts.complete());
    let no_spread = mu_star_bar(&Statistic::new(0.2, 0.01), f64::NAN).unwrap();
    assert!((no_spread.total - 0.02).abs() < 1e-15 && !no_spread.parts.complete());
    assert!(mu_star_bar(&Statistic::new(f64::NAN, 0.01), 0.03).is_none());
    // on a run: the bar of the main estimate with its run's spread
    let r = vibrated::run(&VibratedConfig {
        time: 20.0,
        ..quick(2, 7.0)
    })
    .unwrap();
    let b = r.mu_star_bar.as_ref().expect("a mu* with its bar");
    let (stat, spread) = (err(&r.mu_star), r.mu_star_estimates.systematic);
    assert!(spread > 0.0);
    assert_eq!(b.value, r.mu_star.value);
    assert!((b.total - (spread + 2.0 * stat)).abs() < 1e-12 * b.total);
    assert!(b.total > 2.0 * stat);
}

/// The scaled profile is what [`vibrated::SCALED_UNITS`] says: z~ = z/T_wall,
/// n~ = n T_wall, T~ = T/T_wall, q~ = q/(kappa~0 sqrt(2 T_wall)) (m = g = sigma = 1), with
/// T_wall the extrapolated wall temperature of the run, not T0 of the lowest cell (the
/// string said T0 before).
#[test]
fn scaled_units_are_the_wall_temperature_scaling() {
    let r = vibrated::run(&VibratedConfig {
        time: 20.0,
        ..quick(2, 4.0)
    })
    .unwrap();
    let tw = r.t_wall.value;
    assert!(
        (tw - r.t0.value).abs() > 1e-6,
        "T_wall = T0: the test cannot tell them apart"
    );
    let k0 = sonine::references::kappa_tilde_0(2).unwrap() * (2.0 * tw).sqrt();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
    for (s, p) in r.scaled.iter().zip(&r.profile) {
        assert!(close(s.z, p.z / tw) && close(s.z_hi, p.z_hi / tw));
        assert!(close(s.n, p.n * tw) && close(s.t, p.t / tw) && close(s.q, p.q / k0));
    }
    assert!(close(r.z_m_scaled.value, r.z_m.value / tw));
    assert!(close(r.t_m_scaled.value, r.t_m.value / tw));
    let u = vibrated::SCALED_UNITS;
    for part in [
        "z~ = z m g/T_wall",
        "n~ = n sigma^(d-1) T_wall/(m g)",
        "T~ = T/T_wall",
        "q~ = q/(kappa0(T_wall) m g)",
    ] {
        assert!(u.contains(part), "units string lacks `{part}`");
    }
    assert!(!u.contains("T0"), "{u}");
}
