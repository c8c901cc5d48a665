//! DSMC linear response from molecularly chaotic states (`sonine::dsmc::response`,
//! `sonine dsmc response`). Small systems, seconds each. What each test stands on:
//!
//! Independent anchors:
//! - `elastic_limit_d3`: the converged elastic Chapman-Enskog values of the physics notes
//!   (section 8: d = 3 kappa* = 1.0252182, eta* = 1.0160339) and mu* = 0, within three bars, with
//!   bars small enough (eta 2 %, kappa 5 %) that the test can fail;
//! - `strong_dissipation_against_the_full_operator`: d = 3, alpha = 0.7 against the converged
//!   full operator around the pool's measured moments, within three bars;
//! - `linearity`: two independent runs at eps and 2 eps give the same extrapolated values within
//!   three combined bars (the method's own claim: the value does not depend on the amplitude);
//! - `combination_cancels_even_orders`: the +-eps combination on a synthetic polynomial response;
//! - `initial_states_are_chaotic`: the distinct part of the equal-time shear and heat-flux sums
//!   of the drawn states is zero within three bars, with a bar below 3 % of the self part, while
//!   the same statistic on the n-particle cooling state itself (pool = replica) is not: its static
//!   pair correlation (about 6 % at alpha = 0.3, physics notes section 16) is resolved.
//!
//! Behaviour: the same bytes with 1 and 2 threads; one-line typed errors for eps <= 0, an
//! eps that folds velocity space, and a pool smaller than a replica; `--green-kubo` adds the
//! Green-Kubo scene at the same n, unchanged (`cli_green_kubo_column_is_the_green_kubo_scene_at_the_same_n`).

use sonine::dsmc::response::{self, combine, ResponseComparison, ResponseConfig, ResponseValue};
use sonine::transport::Quantity;
use sonine::SonineError;

fn cfg(d: usize, alpha: f64, particles: usize, replicas: usize, time: f64) -> ResponseConfig {
    ResponseConfig {
        alpha,
        particles,
        replicas,
        time,
        step: time / 40.0,
        pool: 40_000,
        seed: 11,
        ..ResponseConfig::for_dim(d)
    }
}

/// |value - x| within k standard errors plus the deterministic bounds (tail, finite size).
fn within(v: &ResponseValue, x: f64, k: f64) -> bool {
    let e = v.estimate.stderr().expect("bar");
    (v.estimate.value - x).abs() <= k * e + v.tail_bound + v.finite_size
}

fn measure(c: &ResponseConfig) -> ResponseComparison {
    response::measure(c, false, &|_| {}).expect("response run")
}

#[test]
fn elastic_limit_d3() {
    let c = measure(&cfg(3, 1.0, 1000, 192, 1.5));
    let (eta, kappa, mu) = (
        &c.eta,
        c.kappa.as_ref().expect("kappa*"),
        c.mu.as_ref().expect("mu*"),
    );
    assert!(
        eta.estimate.relative().unwrap() < 0.02,
        "eta bar {:?}",
        eta.estimate
    );
    assert!(
        kappa.estimate.relative().unwrap() < 0.05,
        "kappa bar {:?}",
        kappa.estimate
    );
    assert!(within(eta, 1.0160339, 3.0), "eta* {:?}", eta.estimate);
    assert!(within(kappa, 1.0252182, 3.0), "kappa* {:?}", kappa.estimate);
    assert!(within(mu, 0.0, 3.0), "mu* {:?}", mu.estimate);
    assert!(c.verdict.ok, "{:?}", c.verdict.flags);
}

#[test]
fn strong_dissipation_against_the_full_operator() {
    let c = measure(&cfg(3, 0.7, 1000, 192, 1.5));
    for (v, q) in [
        (&c.eta, Quantity::Eta),
        (c.kappa.as_ref().expect("kappa*"), Quantity::Kappa),
        (c.mu.as_ref().expect("mu*"), Quantity::Mu),
    ] {
        let f = c
            .spectral
            .verdicts
            .iter()
            .find(|x| x.quantity == q)
            .and_then(|x| x.value)
            .expect("full-operator value");
        assert!(
            within(v, f, 3.0),
            "{q:?}: response {:?} against {f}",
            v.estimate
        );
    }
    // the s = 0 identities hold for the extrapolated curves
    for id in &c.identities {
        assert!(id.difference.covers(0.0, 3.0), "{id:?}");
    }
}

#[test]
fn linearity() {
    let mut a = cfg(3, 0.8, 1000, 128, 1.5);
    let mut b = a.clone();
    a.amplitude = 0.025;
    b.amplitude = 0.05;
    b.seed = 12;
    let (ra, rb) = (measure(&a), measure(&b));
    for (x, y) in [
        (&ra.eta, &rb.eta),
        (
            ra.kappa.as_ref().expect("kappa*"),
            rb.kappa.as_ref().expect("kappa*"),
        ),
    ] {
        let (ex, ey) = (x.estimate.stderr().unwrap(), y.estimate.stderr().unwrap());
        let diff = (x.estimate.value - y.estimate.value).abs();
        assert!(
            diff <= 3.0 * (ex * ex + ey * ey).sqrt(),
            "{:?} vs {:?}",
            x.estimate,
            y.estimate
        );
    }
}

/// For o(x) = sum_j c_j x^j the combination does not see the even coefficients, and its
/// Richardson step removes the cubic: 2 c1/k - 8 c5 a^4/k exactly.
#[test]
fn combination_cancels_even_orders() {
    let a = 0.07;
    let k = 4.0;
    let poly = |c: &[f64; 6], x: f64| {
        c.iter()
            .enumerate()
            .map(|(j, cj)| cj * x.powi(j as i32))
            .sum::<f64>()
    };
    let c = [0.3, 1.7, -5.0, 11.0, 40.0, 2.5];
    let mut even = c;
    even[0] = -9.0;
    even[2] = 300.0;
    even[4] = -7000.0;
    let mut got = vec![];
    for cc in [c, even] {
        let o = [
            poly(&cc, a),
            poly(&cc, -a),
            poly(&cc, 2.0 * a),
            poly(&cc, -2.0 * a),
        ];
        let (ext, r1, _) = combine(o, a, k);
        let want = 2.0 * cc[1] / k - 8.0 * cc[5] * a.powi(4) / k;
        assert!((ext - want).abs() < 1e-12, "{ext} vs {want}");
        // without the Richardson step the cubic stays
        assert!((r1 - 2.0 * cc[1] / k).abs() > cc[3] * a * a / k);
        got.push(ext);
    }
    assert!((got[0] - got[1]).abs() < 1e-12);
}

#[test]
fn initial_states_are_chaotic() {
    // drawn from a pool 50 times larger than a replica: chaotic (the momentum and energy
    // constraints of the drawn state leave an O(1/n) distinct part, about 2/n of the self part:
    // 0.2 % here, far below the bar)
    let c = ResponseConfig {
        pool: 50_000,
        ..cfg(3, 0.3, 1000, 2, 0.4)
    };
    let i = response::chaos_check(&c, 4000).expect("chaotic draws");
    // control: the pool is the replica, i.e. the n-particle cooling state itself
    let ctl = response::chaos_check(
        &ResponseConfig {
            pool: 1000,
            pool_refresh: 4.0,
            ..c.clone()
        },
        4000,
    )
    .expect("control draws");
    for (d, s) in [
        (&i.shear_distinct, &i.shear_self),
        (&i.heat_distinct, &i.heat_self),
    ] {
        let e = d.stderr().unwrap();
        assert!(d.covers(0.0, 3.0), "distinct {d:?} (self {s:?})");
        assert!(e < 0.03 * s.value, "bar {e} against self {}", s.value);
    }
    // the same statistic sees the static pair correlation of the n-particle state (shear; the
    // heat-flux sum is too noisy at this size to resolve it)
    assert!(
        !ctl.shear_distinct.covers(0.0, 3.0),
        "control {:?}",
        ctl.shear_distinct
    );
}

#[test]
fn same_bytes_with_one_and_two_threads() {
    let c = cfg(2, 0.6, 200, 8, 0.8);
    let go = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| serde_json::to_string(&response::run(&c, &|_| {}).unwrap()).unwrap())
    };
    assert_eq!(go(1), go(2));
}

#[test]
fn bad_input_gives_one_line_errors() {
    let base = cfg(3, 0.5, 500, 4, 0.8);
    let bad = |c: ResponseConfig| match response::run(&c, &|_| {}) {
        Err(SonineError::InvalidParameter(m)) => {
            assert!(!m.contains('\n'), "{m}");
            m
        }
        other => panic!("expected an invalid-parameter error, got {other:?}"),
    };
    for eps in [0.0, -0.1, f64::NAN] {
        let m = bad(ResponseConfig {
            amplitude: eps,
            ..base.clone()
        });
        assert!(m.contains("amplitude"), "{m}");
    }
    // eps = 0.1: the l = 1 maps at 2 eps fold velocity space at |c| ~ 1/(4 eps) = 2.5
    let m = bad(ResponseConfig {
        amplitude: 0.1,
        ..base.clone()
    });
    assert!(m.contains("folds velocity space"), "{m}");
    let m = bad(ResponseConfig {
        pool: 400,
        ..base.clone()
    });
    assert!(m.contains("pool"), "{m}");
}

mod common;

#[test]
fn cli_bad_input_is_one_line() {
    for args in [
        &["dsmc", "response", "--amplitude", "0"][..],
        &["dsmc", "response", "--amplitude", "-0.1"],
        &["dsmc", "response", "--particles", "500", "--pool", "400"],
        &["dsmc", "response", "--dim", "4"],
        &["dsmc", "response", "--replicas", "1"],
        // folds velocity space: refused after the pool's burn-in (small pool: fast)
        &[
            "dsmc",
            "response",
            "--amplitude",
            "0.1",
            "--particles",
            "100",
            "--pool",
            "2000",
            "--quiet",
        ],
    ] {
        let (code, out, err) = common::run(common::SONINE, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

/// `--green-kubo` puts the n-particle Green-Kubo scene at the same n next to the response: its
/// JSON key `green_kubo` is byte for byte what `sonine dsmc green-kubo` gives at the same
/// dimension, alpha, particles and seed, the rest of the output is the response's alone (the
/// same as without the option), and the table gains the column. Its own bad input is refused
/// before anything runs, in one line.
#[test]
fn cli_green_kubo_column_is_the_green_kubo_scene_at_the_same_n() {
    let json = |args: &[&str]| -> serde_json::Value {
        let (code, out, err) = common::run(common::SONINE, args);
        assert_eq!(code, 0, "{args:?}: {err}");
        serde_json::from_str(&out).expect("JSON")
    };
    let resp = [
        "dsmc",
        "response",
        "--dim",
        "3",
        "--alpha",
        "0.7",
        "--particles",
        "200",
        "--replicas",
        "4",
        "--pool",
        "2000",
        "--no-default-reference",
        "--quiet",
    ];
    let gk_opts = [
        "--green-kubo",
        "--green-kubo-replicas",
        "4",
        "--green-kubo-time",
        "300",
    ];
    let with: Vec<&str> = resp
        .iter()
        .chain(&gk_opts)
        .chain(&["--json"])
        .copied()
        .collect();
    let without: Vec<&str> = resp.iter().chain(&["--json"]).copied().collect();
    let mut a = json(&with);
    let b = json(&without);
    let gk = json(&[
        "dsmc",
        "green-kubo",
        "--dim",
        "3",
        "--alpha",
        "0.7",
        "--particles",
        "200",
        "--replicas",
        "4",
        "--time",
        "300",
        "--seed",
        "1",
        "--quiet",
        "--json",
    ]);
    let got = a
        .as_object_mut()
        .unwrap()
        .remove("green_kubo")
        .expect("green_kubo key");
    assert_eq!(got, gk);
    assert!(b.get("green_kubo").is_none());
    assert_eq!(a, b);
    let table: Vec<&str> = resp.iter().chain(&gk_opts).copied().collect();
    let (code, out, err) = common::run(common::SONINE, &table);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Green-Kubo (same n)"), "{out}");
    for args in [
        &["dsmc", "response", "--green-kubo-replicas", "4"][..],
        &[
            "dsmc",
            "response",
            "--green-kubo",
            "--green-kubo-replicas",
            "1",
        ],
        &[
            "dsmc",
            "response",
            "--green-kubo",
            "--green-kubo-time",
            "-5",
        ],
    ] {
        let (code, out, err) = common::run(common::SONINE, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
    // the one line names what is missing (clap's list after "not provided:" was dropped)
    let (_, _, err) = common::run(
        common::SONINE,
        &["dsmc", "response", "--green-kubo-time", "5"],
    );
    assert!(err.contains("not provided: --green-kubo"), "{err}");
}
