//! The DSMC with the inelastic Maxwell model (IMM) kernel (`--model maxwell`, issue 26 item 4):
//! every candidate pair collides, s uniform on the sphere (circle), collision frequency nu_s per
//! particle (docs/dsmc.md, "The inelastic Maxwell model in DSMC"). Small systems, seconds each.
//! What each test stands on:
//!
//! Independent anchors (the exact closed forms of docs/theory.md section 13, `references::maxwell`):
//! - `cooling_rate_is_exact`: zeta0 = (1 - alpha^2) nu_s/(2d) for any distribution, times the
//!   exact finite-cell factor n/(n - 1) of a momentum-free cell (<g^2> = 2 E/(n - 1) over its
//!   pairs), within three bars below 0.1 %, with nu = nu_s exactly: a wrong time unit or
//!   collision rate fails;
//! - `a2_is_exact`: a2 = 6(1-alpha)^2/[4d-7+3alpha(2-alpha)] at d = 2, 3 and alpha = 0.9, 0.5,
//!   within three bars (the larger of the block and the cell-spread bars), bars small enough that
//!   the hard-sphere (first Sonine) a2 is more than 10 bars away;
//! - `response_eta_is_exact`: eta* = 8d/[(1+alpha)(3d+2+(d-2)alpha)] from the linear response at
//!   d = 3, alpha = 0.7 and d = 2, alpha = 0.5, within three bars plus the tail and finite-size
//!   bounds, with bars below 2 %;
//! - `green_kubo_eta_is_exact_times_the_static_correlation`: with zero total momentum the
//!   collective shear sum is an exact eigenfunction of the n-particle IMM generator, so the
//!   Green-Kubo integrand is one exponential from its s = 0 value C(0) and eta*_GK =
//!   2 C(0) eta* (n - 1)/n exactly in expectation; held within three bars at d = 3, alpha = 0.9
//!   (where it is also eta*) and 0.5, where C(0) departs from 1/2 by many bars (the Sonine weight
//!   on the algebraic tail and the static pair correlations), so eta*_GK is not eta*;
//! - `spectral_side_is_the_closed_form` (unit test in the library): the exact curves' plateaus.
//!
//! Heavy tails: `sonine_coefficients_beyond_the_tail_have_no_value` (a_k for k >= s(alpha) has no
//! value, with the reason), `kappa_mu_have_no_value_below_alpha_c` (the response gives eta* and
//! "none" with the reason for kappa*, mu*; the Green-Kubo sources cannot be formed there, a
//! typed error).
//!
//! Hard spheres unchanged: `hard_sphere_numbers_are_unchanged` pins fixed-seed HCS, Green-Kubo
//! and response numbers to the bits printed by the code before the kernel parameter existed
//! (commit f8bb5bd, `sonine dsmc ... --json`).
//!
//! Behaviour: the same numbers with 1 and 2 threads; typed errors and one-line CLI errors.

use sonine::collision::Kernel;
use sonine::dsmc::green_kubo::{self, GreenKuboConfig};
use sonine::dsmc::hcs::{self, HcsConfig, Scheme};
use sonine::dsmc::response::{self, ResponseConfig, ResponseValue};
use sonine::references::maxwell::maxwell;
use sonine::uncertainty::Statistic;

mod common;

fn hcs_cfg(d: usize, alpha: f64, particles: usize, collisions: f64) -> HcsConfig {
    HcsConfig {
        d,
        alpha,
        particles,
        collisions,
        burn_in: 30.0,
        cell_size: 10_000,
        seed: 5,
        model: Kernel::Maxwell,
        ..Default::default()
    }
}

fn err(s: &Statistic) -> f64 {
    s.stderr().expect("bar")
}

#[test]
fn cooling_rate_is_exact() {
    for (d, alpha) in [(3usize, 0.5), (2usize, 0.7)] {
        let cfg = hcs_cfg(d, alpha, 100_000, 200.0);
        let r = hcs::run(&cfg).unwrap();
        let m = maxwell(d, alpha).unwrap();
        let nu_s = sonine::model::maxwell_collision_frequency(d).unwrap();
        // every candidate collides at the constant frequency nu_s: one collision per particle
        // is a time 1/nu_s
        assert_eq!(r.accepted, r.candidates);
        assert!((r.nu.value - nu_s).abs() < 1e-13 * nu_s, "{:?}", r.nu);
        assert!((m.zeta0 - (1.0 - alpha * alpha) * nu_s / (2.0 * d as f64)).abs() < 1e-14);
        let n = cfg.cell_size as f64;
        let want = m.zeta0 * n / (n - 1.0);
        for z in [&r.zeta0, &r.zeta0_cells, &r.zeta0_pairs] {
            assert!(err(z) < 1e-3 * m.zeta0, "d = {d}: bar of {z:?}");
            assert!(
                z.covers(want, 3.0),
                "d = {d}, alpha = {alpha}: zeta0 {z:?} against the exact {want}"
            );
        }
    }
}

#[test]
fn a2_is_exact() {
    for (d, alpha) in [(3usize, 0.9), (3, 0.5), (2, 0.9), (2, 0.5)] {
        let r = hcs::run(&hcs_cfg(d, alpha, 100_000, 200.0)).unwrap();
        let want = maxwell(d, alpha).unwrap().a2;
        let bar = err(&r.a2).max(err(&r.a2_cells));
        // the test can fail: the hard-sphere a2 at this alpha (first Sonine) is many bars away
        let hs = sonine::model::reference::a2_first_sonine(d, alpha).unwrap();
        assert!(
            (hs - want).abs() > 10.0 * bar,
            "d = {d}, alpha = {alpha}: bar {bar} too large to test a2 = {want} (HS {hs})"
        );
        assert!(
            (r.a2.value - want).abs() <= 3.0 * bar,
            "d = {d}, alpha = {alpha}: a2 = {} +- {bar}, exact {want}",
            r.a2.value
        );
    }
}

#[test]
fn sonine_coefficients_beyond_the_tail_have_no_value() {
    // d = 3, alpha = 0.5: s = 4.87, so a5, a6 do not exist; d = 2, alpha = 0.3: s = 2.68, a3..
    for (d, alpha, first_missing) in [(3usize, 0.5, 5usize), (2, 0.3, 3), (3, 0.9, 99)] {
        let r = hcs::run(&hcs_cfg(d, alpha, 20_000, 20.0)).unwrap();
        let s = r.tail_exponent.expect("tail exponent");
        assert_eq!(r.sonine_no_value.len(), hcs::SONINE_COUNT);
        for (i, why) in r.sonine_no_value.iter().enumerate() {
            let k = i + 2;
            if k >= first_missing {
                let why = why.as_ref().unwrap_or_else(|| panic!("a{k} at s = {s}"));
                assert!(
                    why.contains(&format!("no a{k}")) && why.contains("infinite"),
                    "{why}"
                );
            } else {
                assert!(why.is_none(), "a{k} at s = {s}: {why:?}");
            }
        }
    }
    // the bars of the a_k that exist but whose estimator has no variance (2k >= s) are flagged:
    // d = 3, alpha = 0.5 (s = 4.87): a3, a4; d = 3, alpha = 0.9: none
    let r = hcs::run(&hcs_cfg(3, 0.5, 20_000, 20.0)).unwrap();
    for k in [3, 4] {
        assert!(
            r.verdict
                .flags
                .iter()
                .any(|f| f.contains(&format!("bar of a{k} is not reliable"))),
            "{:?}",
            r.verdict.flags
        );
    }
    assert!(!r.verdict.flags.iter().any(|f| f.contains("bar of a2")));
    let r = hcs::run(&hcs_cfg(3, 0.9, 20_000, 20.0)).unwrap();
    assert!(!r.verdict.flags.iter().any(|f| f.contains("not reliable")));
    // hard spheres: every a_k exists
    let r = hcs::run(&HcsConfig {
        model: Kernel::HardSpheres,
        ..hcs_cfg(3, 0.3, 20_000, 20.0)
    })
    .unwrap();
    assert!(r.tail_exponent.is_none() && r.sonine_no_value.iter().all(Option::is_none));
}

fn gk_cfg(d: usize, alpha: f64, replicas: usize, collisions: f64) -> GreenKuboConfig {
    GreenKuboConfig {
        alpha,
        particles: 1000,
        replicas,
        collisions,
        seed: 3,
        model: Kernel::Maxwell,
        ..GreenKuboConfig::for_dim(d)
    }
}

#[test]
fn green_kubo_eta_is_exact_times_the_static_correlation() {
    let eta_gk = |alpha: f64| {
        let run = green_kubo::run(&gk_cfg(3, alpha, 16, 2000.0), &|_| {}).unwrap();
        green_kubo::compare(run).unwrap()
    };
    // alpha = 0.9: C(0) is 1/2 within its bar and eta*_GK the exact eta*
    let c = eta_gk(0.9);
    let m = c.maxwell.clone().expect("closed forms");
    let n = c.run.config.particles as f64;
    let c0 = c.run.equal_time[0].correlation;
    let e = c.eta.estimate;
    assert!(err(&e) < 0.03 * m.eta_star, "{e:?}");
    let expected = 2.0 * c0.value * m.eta_star * (n - 1.0) / n;
    assert!(
        (e.value - expected).abs() <= 3.0 * err(&e),
        "eta*_GK {e:?} against 2 C(0) eta* (n-1)/n = {expected} (C(0) = {c0:?}, eta* = {})",
        m.eta_star
    );
    assert!(e.covers(m.eta_star, 3.0), "{e:?} vs {}", m.eta_star);
    // alpha = 0.5: C(0) departs from 1/2 (the Sonine weight's error on the algebraic tail and the
    // static pair correlations), eta*_GK follows it and misses eta*
    let c = eta_gk(0.5);
    let m = c.maxwell.clone().expect("closed forms");
    let c0 = c.run.equal_time[0].correlation;
    let e = c.eta.estimate;
    assert!(!c0.covers(0.5, 3.0), "C(0) = {c0:?}");
    let expected = 2.0 * c0.value * m.eta_star * (n - 1.0) / n;
    assert!(
        (e.value - expected).abs() <= 3.0 * err(&e),
        "eta*_GK {e:?} against 2 C(0) eta* (n-1)/n = {expected}"
    );
    assert!(!e.covers(m.eta_star, 3.0), "{e:?} vs {}", m.eta_star);
}

fn resp_cfg(d: usize, alpha: f64, replicas: usize) -> ResponseConfig {
    ResponseConfig {
        alpha,
        particles: 1000,
        replicas,
        pool: 40_000,
        seed: 11,
        // the algebraic tail puts pool particles at |c| ~ 6: the l = 1 maps at 2 eps = 0.1 fold
        // velocity space there (det ~ 1 - 4 eps |c|), so eps is smaller than the default
        amplitude: 0.02,
        model: Kernel::Maxwell,
        ..ResponseConfig::for_dim(d)
    }
}

/// |value - x| within k standard errors plus the deterministic bounds (tail, finite size).
fn within(v: &ResponseValue, x: f64, k: f64) -> bool {
    (v.estimate.value - x).abs() <= k * err(&v.estimate) + v.tail_bound + v.finite_size
}

#[test]
fn response_eta_is_exact() {
    for (d, alpha) in [(3usize, 0.7), (2usize, 0.5)] {
        let c = response::measure(&resp_cfg(d, alpha, 256), false, &|_| {}).unwrap();
        let m = c.maxwell.clone().expect("closed forms");
        let e = &c.eta;
        assert!(
            err(&e.estimate) < 0.02 * m.eta_star,
            "d = {d}: {:?}",
            e.estimate
        );
        assert!(
            within(e, m.eta_star, 3.0),
            "d = {d}, alpha = {alpha}: eta* {:?} against the exact {}",
            e.estimate,
            m.eta_star
        );
        // the hard-sphere value at this alpha (first Sonine) is resolved from the exact IMM one
        let hs = sonine::references::first_sonine(d, alpha).unwrap().eta_star;
        assert!(
            !within(e, hs, 3.0),
            "d = {d}: IMM {} vs HS {hs}",
            m.eta_star
        );
        for (q, v) in [(1, &c.kappa), (2, &c.mu)] {
            let v = v.as_ref().expect("exists above alpha_c");
            let x = [m.eta_star, m.kappa_star.unwrap(), m.mu_star.unwrap()][q];
            assert!(within(v, x, 4.0), "d = {d}: {q}: {:?} vs {x}", v.estimate);
        }
    }
}

#[test]
fn kappa_mu_have_no_value_below_alpha_c() {
    // d = 2: alpha_c = 1/3
    let c = response::measure(&resp_cfg(2, 0.3, 8), false, &|_| {}).unwrap();
    assert!(c.kappa.is_none() && c.mu.is_none());
    let m = c.maxwell.as_ref().unwrap();
    assert!(m.no_value_reason.as_ref().unwrap().contains("diverges"));
    assert!(c.eta.estimate.value.is_finite());
    // Green-Kubo: the Sonine weight 1 + a2 S2 + a3 S3 of the sources turns negative on the
    // algebraic tail at this alpha (a3 does not exist: s = 2.68 < 3), a typed error
    let run = green_kubo::run(&gk_cfg(2, 0.3, 4, 200.0), &|_| {});
    assert!(
        matches!(&run, Err(sonine::SonineError::NoCertifiedValue(e)) if e.contains("not positive")),
        "{:?}",
        run.map(|r| r.a2)
    );
    // the CLI says "none" with the reason
    let bin = env!("CARGO_BIN_EXE_sonine");
    let (code, out, _) = common::run(
        bin,
        &[
            "dsmc",
            "response",
            "--model",
            "maxwell",
            "--dim",
            "2",
            "--alpha",
            "0.3",
            "--replicas",
            "4",
            "--particles",
            "500",
            "--pool",
            "5000",
            "--amplitude",
            "0.02",
            "--quiet",
        ],
    );
    assert_eq!(code, 0);
    let line = out.lines().find(|l| l.starts_with("kappa*")).unwrap();
    assert!(line.contains("none") && line.contains("diverges"), "{line}");
}

/// Fixed-seed hard-sphere runs give the bits they gave before the kernel became a parameter
/// (commit f8bb5bd: `sonine dsmc hcs --dim 3 --alpha 0.5 --particles 20000 --collisions 40
/// --burn-in 10 --cell-size 5000 --json`, `dsmc green-kubo --dim 3 --alpha 0.7 --replicas 4
/// --time 200 --particles 500 --json`, `dsmc response --dim 3 --alpha 0.7 --replicas 8
/// --particles 500 --pool 5000 --no-default-reference --json`). Regression pin. Two values moved
/// since, by 1-3 units in the last place, for a reason outside the DSMC: kappa* takes its tail
/// rate from the spectral operator, whose last bits the polar Gauss rule changed
/// (issue 27, docs/performance.md section 4): Green-Kubo 1.2764318764632605 -> 1.2764318764632607,
/// response 1.856404366404648 -> 1.8564043664046472.
#[test]
fn hard_sphere_numbers_are_unchanged() {
    let r = hcs::run(&HcsConfig {
        d: 3,
        alpha: 0.5,
        particles: 20_000,
        collisions: 40.0,
        burn_in: 10.0,
        cell_size: 5000,
        seed: 1,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(r.a2.value.to_bits(), 0.04659939350259078f64.to_bits());
    assert_eq!(r.zeta0.value.to_bits(), 1.2647322098414386f64.to_bits());
    assert_eq!(r.nu.value.to_bits(), 5.000389533734964f64.to_bits());
    assert_eq!(
        r.sonine[3].value.to_bits(),
        (-0.005090755981092749f64).to_bits()
    );
    let g = GreenKuboConfig {
        alpha: 0.7,
        replicas: 4,
        collisions: 200.0,
        particles: 500,
        ..GreenKuboConfig::for_dim(3)
    };
    let c = green_kubo::compare(green_kubo::run(&g, &|_| {}).unwrap()).unwrap();
    assert_eq!(
        c.eta.estimate.value.to_bits(),
        1.058729074323065f64.to_bits()
    );
    assert_eq!(
        c.kappa.unwrap().estimate.value.to_bits(),
        1.2764318764632607f64.to_bits()
    );
    let rc = ResponseConfig {
        alpha: 0.7,
        replicas: 8,
        particles: 500,
        pool: 5000,
        ..ResponseConfig::for_dim(3)
    };
    let c = response::measure(&rc, false, &|_| {}).unwrap();
    assert_eq!(
        c.eta.estimate.value.to_bits(),
        1.308353576105276f64.to_bits()
    );
    assert_eq!(
        c.kappa.unwrap().estimate.value.to_bits(),
        1.8564043664046472f64.to_bits()
    );
}

#[test]
fn same_numbers_whatever_the_threads() {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let cfg = hcs_cfg(2, 0.6, 40_000, 20.0);
    let a = pool(1).install(|| hcs::run(&cfg)).unwrap();
    let b = pool(2).install(|| hcs::run(&cfg)).unwrap();
    assert_eq!(a.cells, 4);
    assert_eq!((a.a2, a.zeta0, a.sonine), (b.a2, b.zeta0, b.sonine));
    let rc = resp_cfg(3, 0.6, 8);
    let x = pool(1)
        .install(|| response::measure(&rc, false, &|_| {}))
        .unwrap();
    let y = pool(2)
        .install(|| response::measure(&rc, false, &|_| {}))
        .unwrap();
    assert_eq!(x.eta.estimate, y.eta.estimate);
}

#[test]
fn bad_input_is_a_typed_error() {
    let bad = HcsConfig {
        scheme: Scheme::Matching { fraction: 0.5 },
        ..hcs_cfg(3, 0.5, 20_000, 20.0)
    };
    assert!(matches!(
        hcs::run(&bad),
        Err(sonine::SonineError::InvalidParameter(_))
    ));
    let bin = env!("CARGO_BIN_EXE_sonine");
    for sub in ["hcs", "green-kubo", "response"] {
        common::assert_one_line_error(bin, &["dsmc", sub, "--model", "soft"]);
    }
    let (_, _, e) = common::run(bin, &["dsmc", "hcs", "--model", "soft"]);
    assert!(e.contains("hard-spheres") && e.contains("maxwell"), "{e}");
}
