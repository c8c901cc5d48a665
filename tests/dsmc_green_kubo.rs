//! Green-Kubo time correlations from the DSMC of the cooling state (`sonine::dsmc::green_kubo`,
//! `sonine dsmc green-kubo`). Small systems, seconds each. What each test stands on:
//!
//! Independent anchors:
//! - `elastic_limit_*`: the converged elastic Chapman-Enskog values of the physics notes
//!   (section 8: d = 3 kappa* = 1.0252182, eta* = 1.0160339; d = 2 kappa* = 1.029724,
//!   eta* = 1.021971) and mu* = 0, within three error bars, with bars small enough (eta 3 %,
//!   kappa 6 %) that the test can fail;
//! - `equal_time_moments`: at s = 0 and alpha = 1 the N-particle correlation <A B>/n equals the
//!   one-particle moment with the momentum-constraint term (molecular chaos plus the exact P = 0
//!   constraint), and both equal the exact integration-by-parts identities of the Green-Kubo
//!   sources (F(0) = 1/2, K3(0) = (d+2)(1/2 + a2), K1(0) = -(d+2)(1/2 + 3 a2/4));
//! - `heat_flux_pair_correlation_survives_large_n`: physics, not a pin. At alpha = 0.7 the
//!   heat-flux K3(0) misses that identity by the same amount at n = 250 and n = 2000 (a pair
//!   correlation of the cooling state, not a finite-size effect), while its one-particle part
//!   reaches the identity.
//!
//! Exact identity of the statistics: `error_bars_cover` (over 40 seeds the fraction of values
//! within one bar of the seed mean is that of a t distribution with R - 1 degrees of freedom).
//!
//! Behaviour (no number pinned to the code's own output): same numbers with 1 and 2 threads,
//! typed errors for bad configurations and one-line CLI errors, the JSON keys the notebook reads.

use sonine::dsmc::green_kubo::{self, GreenKuboConfig, TailRates};
use sonine::SonineError;

mod common;

fn cfg(d: usize, alpha: f64, particles: usize, replicas: usize, time: f64) -> GreenKuboConfig {
    GreenKuboConfig {
        d,
        alpha,
        particles,
        replicas,
        collisions: time,
        seed: 7,
        ..Default::default()
    }
}

fn elastic(d: usize, kappa: f64, eta: f64) {
    let run = green_kubo::run(&cfg(d, 1.0, 500, 24, 2500.0), &|_| {}).unwrap();
    let c = green_kubo::compare(run).unwrap();
    for (name, m, want, rel) in [
        ("eta", &c.eta, eta, 0.03),
        ("kappa", c.kappa.as_ref().expect("kappa*"), kappa, 0.06),
    ] {
        let e = m.estimate;
        let err = e.stderr().expect("bar");
        assert!(err < rel * want, "d = {d}: {name} bar {err} too large");
        assert!(
            e.covers(want, 3.0),
            "d = {d}: {name}* = {} +- {err}, converged elastic value {want}",
            e.value
        );
    }
    let mu = c.mu.as_ref().expect("mu*").estimate;
    assert!(mu.covers(0.0, 3.0), "d = {d}: mu* = {mu:?}");
}

#[test]
fn elastic_limit_d3() {
    elastic(3, 1.0252182, 1.0160339);
}

#[test]
fn elastic_limit_d2() {
    elastic(2, 1.029724, 1.021971);
}

#[test]
fn equal_time_moments() {
    // alpha = 1 with 2000 particles: the one-particle moments of a replica carry its finite-n
    // sphere constraint at O(1/(n d)) (a2 and a3 are corrected for it, the moments are not).
    // Molecular chaos with the exact constraint holds there; at alpha < 1 the heat-flux curves
    // carry pair correlations beyond it (`heat_flux_pair_correlation_survives_large_n`), the
    // shear curve only at strong dissipation (docs/dsmc.md).
    for (d, alpha, n) in [
        (3usize, 1.0, 2000),
        (2, 1.0, 2000),
        (3, 0.7, 500),
        (2, 0.7, 500),
    ] {
        let run =
            green_kubo::run(&cfg(d, alpha, n, 16, 600.0 * 500.0 / n as f64), &|_| {}).unwrap();
        for (k, e) in run.equal_time.iter().enumerate() {
            if alpha == 1.0 || k == 0 {
                assert!(
                    e.difference.covers(0.0, 3.0),
                    "d = {d}, alpha = {alpha}, curve {k}: <AB>/n - one-particle = {:?}",
                    e.difference
                );
            }
            if alpha == 1.0 {
                let (m, id) = (e.one_particle, e.identity);
                let bar = m.stderr().unwrap().hypot(id.stderr().unwrap());
                assert!(
                    (m.value - id.value).abs() < 3.0 * bar,
                    "d = {d}, curve {k}: one-particle {m:?} vs identity {id:?}"
                );
            }
        }
    }
}

/// The reason the simulated kappa* lies below the full operator at weak dissipation (docs/dsmc.md,
/// "Pair correlations of the heat flux at weak dissipation"): at d = 2, alpha = 0.7 the
/// N-particle K3(0) lies 3 % below its Boltzmann identity (d+2)(1/2 + a2), at n = 250 and at
/// n = 2000 alike, while the one-particle part approaches the identity as 1/n. A finite-size
/// effect would shrink eightfold between the two; this one is a pair correlation of the cooling
/// state itself (512-replica runs: -3.44, -2.98, -2.86 % +- 0.1 % at n = 250, 1000, 4000).
/// Bars: 32 replicas x 4000 collisions per particle (about 0.4 %).
#[test]
fn heat_flux_pair_correlation_survives_large_n() {
    let mut deficits = Vec::new();
    for n in [250, 2000] {
        let mut c = cfg(2, 0.7, n, 32, 4000.0);
        c.seed = 3;
        let run = green_kubo::run(&c, &|_| {}).unwrap();
        let k3 = run.equal_time[1];
        let id = k3.identity.value;
        let corr = k3.correlation;
        let (x, e) = (corr.value / id - 1.0, corr.stderr().unwrap() / id);
        eprintln!(
            "n = {n}: K3(0)/identity - 1 = {x:+.4} +- {e:.4}, one-particle part {:+.4}",
            k3.one_particle.value / id - 1.0
        );
        assert!(
            x < -4.0 * e && e < 0.006,
            "n = {n}: K3(0)/identity - 1 = {x} +- {e}: no clear deficit"
        );
        if n == 2000 {
            let one = k3.one_particle.value / id - 1.0;
            assert!(
                one.abs() < x.abs() / 4.0,
                "n = {n}: one-particle part {one} is not small against the deficit {x}"
            );
        }
        deficits.push((x, e));
    }
    let ((a, ea), (b, eb)) = (deficits[0], deficits[1]);
    assert!(
        (a - b).abs() < 3.0 * ea.hypot(eb),
        "K3(0) deficit depends on n: {a} +- {ea} (n = 250) vs {b} +- {eb} (n = 2000)"
    );
}

/// Over 40 seeds, the fraction of eta* and F(0) values within one of their own bars of the mean
/// over seeds: with R = 8 replicas the standardised deviation is t-distributed with 7 degrees
/// of freedom, P(|t| < 1) = 0.649, P(|t| < 2) = 0.914; binomial spread over 40 seeds is 0.075
/// and 0.045. The tail rates are fixed numbers (the coverage does not depend on them).
#[test]
fn error_bars_cover() {
    let rates = TailRates {
        eta: 2.0,
        kappa: 1.5,
        mu_k1: 2.0,
    };
    let seeds = 40;
    let (mut eta, mut f0) = (vec![], vec![]);
    for seed in 0..seeds {
        let mut c = cfg(2, 0.8, 200, 8, 200.0);
        c.seed = 1000 + seed;
        let run = green_kubo::run(&c, &|_| {}).unwrap();
        let m = green_kubo::coefficients(&run, &rates, [0.0; 3]).unwrap();
        eta.push(m[0].estimate);
        f0.push(run.shear[0]);
    }
    for (name, xs) in [("eta", &eta), ("F(0)", &f0)] {
        let mean = xs.iter().map(|e| e.value).sum::<f64>() / seeds as f64;
        let within = |k: f64| xs.iter().filter(|e| e.covers(mean, k)).count() as f64 / seeds as f64;
        let (one, two) = (within(1.0), within(2.0));
        assert!(
            (0.649 - one).abs() < 3.0 * 0.075,
            "{name}: {one} within one bar"
        );
        assert!(two > 0.914 - 3.0 * 0.045, "{name}: {two} within two bars");
    }
}

#[test]
fn same_numbers_with_one_and_two_threads() {
    let c = cfg(3, 0.6, 300, 4, 100.0);
    let runs: Vec<_> = [1usize, 2]
        .iter()
        .map(|&n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| green_kubo::run(&c, &|_| {}).unwrap())
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
}

#[test]
fn bad_configurations_are_typed_errors() {
    let good = cfg(3, 0.8, 100, 4, 100.0);
    let bad = [
        GreenKuboConfig {
            d: 4,
            ..good.clone()
        },
        GreenKuboConfig {
            alpha: 1.5,
            ..good.clone()
        },
        GreenKuboConfig {
            replicas: 1,
            ..good.clone()
        },
        GreenKuboConfig {
            particles: 1,
            ..good.clone()
        },
        GreenKuboConfig {
            window: 0.0,
            ..good.clone()
        },
        GreenKuboConfig {
            collisions: 10.0,
            ..good.clone()
        },
        GreenKuboConfig {
            sample_every: f64::NAN,
            ..good.clone()
        },
    ];
    for c in bad {
        match green_kubo::run(&c, &|_| {}) {
            Err(
                SonineError::InvalidParameter(_)
                | SonineError::InvalidDimension(_)
                | SonineError::InvalidAlpha(_),
            ) => {}
            other => panic!("{c:?}: expected a typed error, got {other:?}"),
        }
    }
}

fn cli(args: &[&str]) -> (i32, String, String) {
    common::run(common::SONINE, args)
}

#[test]
fn cli_bad_input_is_one_line() {
    for args in [
        &["dsmc", "green-kubo", "--dim", "4"][..],
        &["dsmc", "green-kubo", "--alpha", "0"],
        &["dsmc", "green-kubo", "--replicas", "1"],
        &["dsmc", "green-kubo", "--particles", "1"],
        &["dsmc", "green-kubo", "--time", "-3"],
        &["dsmc", "green-kubo", "--window", "0.1"],
    ] {
        let (code, out, err) = cli(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

/// The keys notebooks/dsmc_green_kubo.ipynb reads.
#[test]
fn cli_json_keys() {
    let (code, out, err) = cli(&[
        "dsmc",
        "green-kubo",
        "--dim",
        "2",
        "--alpha",
        "0.9",
        "--particles",
        "200",
        "--replicas",
        "4",
        "--time",
        "60",
        "--quiet",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // so short a run measures a2 < 0 here: the full operator at those moments is refused (chi
    // negative somewhere) and says so, instead of a number
    assert!(v["spectral"]["full_error"]
        .as_str()
        .unwrap()
        .contains("not a distribution"));
    let (code, out, err) = cli(&[
        "dsmc",
        "green-kubo",
        "--dim",
        "2",
        "--alpha",
        "0.7",
        "--particles",
        "400",
        "--replicas",
        "4",
        "--time",
        "120",
        "--quiet",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "--quiet: {err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for q in ["eta", "kappa", "mu"] {
        assert!(v[q]["estimate"]["value"].is_f64(), "{q}");
        assert!(v[q]["estimate"]["error"].is_f64(), "{q}");
        assert!(v["run"][format!("{q}_curve")].is_array(), "{q}");
        assert!(v["spectral"]["curves"][q].is_array(), "{q}");
        assert!(v["first_sonine"][format!("{q}_star")].is_f64(), "{q}");
        assert!(v["modified_sonine"][format!("{q}_star")].is_f64(), "{q}");
    }
    assert!(v["spectral"]["verdicts"].is_array());
    // issue 25: the full operator the simulation is held against carries its total bar, whose
    // reference part propagates the simulation's own a2, a3 errors (so it is not the truncation
    // verdict's bar alone), and the DSMC value its printed total (tail bound + 2 standard errors)
    for q in ["eta", "kappa", "mu"] {
        let f = &v["spectral"]["full"][q];
        let verdict = v["spectral"]["verdicts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["quantity"] == q)
            .unwrap();
        let (total, trunc) = (f["error"].as_f64(), verdict["error"].as_f64());
        assert!(f["uncertainty"]["reference"].is_f64(), "{q}: {f}");
        if let (Some(t), Some(tr)) = (total, trunc) {
            assert!(t > tr, "{q}: total {t} against the truncation bar {tr}");
        }
        // reported total = tail bound + finite-size bound C/n |value| + 2 standard errors
        let r = &v[q]["reported"];
        let (e, tail) = (
            v[q]["estimate"]["error"].as_f64().unwrap(),
            v[q]["tail_bound"].as_f64().unwrap(),
        );
        let c = match q {
            "eta" => 5.0,
            _ => 8.0,
        };
        let fs = c / 400.0 * r["value"].as_f64().unwrap().abs();
        assert!(
            (r["parts"]["finite_size"].as_f64().unwrap() - fs).abs() <= 1e-12 * fs,
            "{q}: {r}"
        );
        let want = tail + fs + 2.0 * e;
        assert!(
            (r["total"].as_f64().unwrap() - want).abs() <= 1e-12 * want,
            "{q}: {r}"
        );
    }
    for k in ["s", "shear", "heat", "heat_mu", "a2", "a3", "equal_time"] {
        assert!(!v["run"][k].is_null(), "{k}");
    }
}
