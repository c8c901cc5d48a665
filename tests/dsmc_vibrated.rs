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

use sonine::dsmc::streams;
use sonine::dsmc::vibrated::{
    self, knudsen, mfp_constant, CellProfile, MinimumPlan, VibratedConfig, Wall, ESTIMATORS,
    MAIN_WINDOW, MAX_DZ_OVER_MFP,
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
