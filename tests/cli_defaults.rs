//! Defaults of the command line: the default `transport` is a deterministic convergence
//! study, a fixed basis is judged, one default alpha and one set of basis scales for every
//! subcommand, `converge` agrees with `transport`, the `modes` grid covers its critical
//! wavenumbers.
//!
//! Kind: contract tests of the command line. One regression pin:
//! `transport_default_is_a_deterministic_study` compares with the values of a larger study made
//! by this code (N = 24, theta = 1..4), labelled where they are defined.

mod common;
use common::cli::json;
use common::{run, SONINE};

/// The default `transport` is the convergence study: two runs give the same bytes (no wall
/// times, no wall-clock budget), and at d = 3, alpha = 0.5 the kappa* and mu* error bars contain
/// the values of a study up to N = 24 over theta = 1..4 around sonine1 (its theta = 2 window N = 19..21, widened
/// to the later values: 1.619031 +- 5.7e-5, 0.873980 +- 1.04e-4).
#[test]
fn transport_default_is_a_deterministic_study() {
    let args = [
        "transport",
        "--dim",
        "3",
        "--alpha",
        "0.5",
        "--reference",
        "sonine1",
        "--json",
        "--quiet",
    ];
    let (code, a, _) = run(SONINE, &args);
    let (_, b, _) = run(SONINE, &args);
    assert_eq!(code, 0);
    assert_eq!(a, b, "two runs differ");
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    let r = &v[0];
    assert_eq!(r["basis"], "auto");
    assert!(r["theta"].is_null());
    // regression pin: kappa*, mu* and their widened bars are earlier outputs of this code (its
    // `transport` study at d = 3, alpha = 0.5, sonine1, up to N = 24 over theta = 1..4, theta = 2
    // window N = 19..21), not an independent value; so is the theta = 2 the study picks below
    for (q, want, want_err) in [("kappa", 1.619031, 5.7e-5), ("mu", 0.873980, 1.04e-4)] {
        let x = r[format!("{q}_star")].as_f64().unwrap();
        let e = r[format!("{q}_star_err")].as_f64().unwrap();
        assert!(
            (x - want).abs() <= e + want_err,
            "{q}: {x} +- {e} vs {want}"
        );
        assert_eq!(r["verdict"][q]["theta"], 2.0);
    }
    assert!(!a.contains("time"), "no timings in transport JSON");
}

/// `--basis 13` at d = 3, alpha = 0.5 used to print kappa* = 0.827, mu* = -0.514 as `ok`.
#[test]
fn transport_fixed_basis_is_judged() {
    let (code, out, _) = run(
        SONINE,
        &[
            "transport",
            "--alpha",
            "0.5",
            "--basis",
            "13",
            "--reference",
            "sonine1",
            "--json",
        ],
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for q in ["kappa", "mu"] {
        assert_eq!(v[0][format!("{q}_status")], "broken_down");
        assert!(v[0][format!("{q}_star")].is_null());
    }
    assert_eq!(v[0]["status"], "broken_down");
    // the human table marks it too, and fits 100 columns
    let (_, out, _) = run(
        SONINE,
        &[
            "transport",
            "--alpha",
            "0.5",
            "--basis",
            "13",
            "--reference",
            "sonine1",
        ],
    );
    assert!(out.contains(" B "), "{out}");
    let (_, out, _) = run(
        SONINE,
        &["transport", "--alpha", "0.1:1.0:0.05", "--basis", "12"],
    );
    for l in out.lines().filter(|l| !l.starts_with("# alpha")) {
        assert!(l.chars().count() <= 100, "{l}");
    }
}

/// One default alpha for every subcommand that takes `--alpha`, and `converge` studies the
/// same basis scales as `transport --basis auto`, the library's `AutoOptions` (before: alpha
/// 0.8 in transport and spectrum, 0.7 in converge, 0.9 in hcs, modes, profile and dsmc;
/// converge theta = 1 only).
#[test]
fn defaults_are_shared() {
    let alpha = |v: &serde_json::Value| v["alpha"].as_f64().unwrap();
    let transport = json(&["transport", "--quiet", "--json"]);
    let want = alpha(&transport[0]);
    assert_eq!(want, 0.8);
    for args in [
        &["spectrum", "--basis", "3", "--json"][..],
        &["converge", "--basis", "2:3", "--quiet", "--json"],
        &["hcs", "--terms", "3", "--json"],
        &["modes", "--k", "0", "--basis", "3", "--lmax", "3", "--json"],
        &["profile", "--points", "3", "--json"],
    ] {
        assert_eq!(alpha(&json(args)), want, "{args:?}");
    }
    // the simulations too (before: 0.9), read from their help to avoid running them
    for sub in ["hcs", "vibrated"] {
        let (code, help, _) = run(SONINE, &["dsmc", sub, "--help"]);
        assert_eq!(code, 0);
        let at = help.find("--alpha").expect("dsmc takes --alpha");
        let rest = &help[at..];
        let default = rest.find("[default: ").map(|i| &rest[i + 10..]).unwrap();
        assert!(default.starts_with("0.8]"), "dsmc {sub}: {}", &rest[..80]);
    }
    let thetas = sonine::convergence::AutoOptions::default().thetas;
    let conv = json(&["converge", "--basis", "2:3", "--quiet", "--json"]);
    let got: Vec<f64> = conv["thetas"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(got, thetas);
    let studied: Vec<f64> = transport[0]["studied"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["theta"].as_f64().unwrap())
        .collect();
    // the study stops at the first theta that settles every quantity
    assert!(thetas.starts_with(&studied), "{studied:?}");
}

/// `converge` at d = 3, alpha = 0.5 with the default thetas does not call kappa* and mu*
/// broken down (with theta = 1 alone, the old default, it did, while `transport` certified
/// both), and its kappa* agrees with the default transport study within the two error bars.
#[test]
fn converge_default_agrees_with_transport() {
    let conv = json(&[
        "converge", "--dim", "3", "--alpha", "0.5", "--quiet", "--json",
    ]);
    let tr = json(&[
        "transport",
        "--dim",
        "3",
        "--alpha",
        "0.5",
        "--quiet",
        "--json",
    ]);
    for v in conv["verdicts"].as_array().unwrap() {
        let q = v["quantity"].as_str().unwrap();
        assert_ne!(v["status"], "broken_down", "{v}");
        let (x, e) = (v["value"].as_f64().unwrap(), v["error"].as_f64().unwrap());
        let y = tr[0][format!("{q}_star")].as_f64().unwrap();
        let f = tr[0][format!("{q}_star_err")].as_f64().unwrap();
        assert!(
            (x - y).abs() <= e + f,
            "{q}: converge {x} +- {e}, transport {y} +- {f}"
        );
    }
}

/// The default `modes` k grid covers every critical wavenumber it reports, kinetic and NS
/// (before, it ended at k = 1.5, below the alpha = 0.8 shear k_c = 1.51; at alpha = 0.5 the
/// shear k_c is 2.12).
#[test]
fn modes_default_grid_covers_the_critical_wavenumbers() {
    for alpha in ["0.8", "0.5"] {
        let v = json(&["modes", "--dim", "3", "--alpha", alpha, "--json"]);
        let kmax = v["branches"][0]["k"]
            .as_array()
            .unwrap()
            .iter()
            .map(|k| k.as_f64().unwrap())
            .fold(0.0, f64::max);
        let mut seen = 0;
        for sector in ["shear", "longitudinal"] {
            for kind in ["kinetic", "ns"] {
                if let Some(kc) = v["critical"][sector][kind].as_f64() {
                    assert!(
                        kc < kmax,
                        "alpha {alpha}: {sector} {kind} k_c {kc} >= {kmax}"
                    );
                    seen += 1;
                }
            }
        }
        assert!(seen >= 3, "alpha {alpha}: {}", v["critical"]);
    }
}
