//! The binaries: bad input gives one line on stderr and a non-zero exit, never a panic;
//! JSON output carries the documented fields.

use std::process::Command;

fn run(bin: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin).args(args).output().expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const SPECTRUM: &str = env!("CARGO_BIN_EXE_spectrum");
const SONINE: &str = env!("CARGO_BIN_EXE_sonine");

fn assert_one_line_error(bin: &str, args: &[&str]) {
    let (code, out, err) = run(bin, args);
    assert_ne!(code, 0, "{args:?} should fail");
    assert!(out.is_empty(), "{args:?}: stdout {out}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: stderr {err:?}"
    );
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn spectrum_rejects_bad_input() {
    for args in [
        &["--alpha", "0"][..],
        &["--alpha", "1.2"],
        &["--alpha", "-0.5"],
        &["--alpha", "nan"],
        &["--alpha", "x"],
        &["--dim", "4"],
        &["--dim", "1"],
        &["--basis", "0"],
        &["--basis", "100"],
        &["--blocks", "5"],
        &["--theta", "-1"],
        &["--reference", "bogus"],
        &["--no-such-flag"],
    ] {
        assert_one_line_error(SPECTRUM, args);
        let mut v = vec!["spectrum"];
        v.extend_from_slice(args);
        assert_one_line_error(SONINE, &v);
    }
}

#[test]
fn transport_hcs_converge_reject_bad_input() {
    for args in [
        &["transport", "--alpha", "1.5"][..],
        &["transport", "--alpha", "0.9:0.1:0.1"],
        &["transport", "--alpha", "0.1:0.9:0"],
        &["transport", "--basis", "abc"],
        &["transport", "--basis", "99"],
        &["transport", "--quantities", "kappa,zeta"],
        &["transport", "--curves", "10"],
        &["transport", "--curves", "1e308:3"],
        &["transport", "--basis", "1"],
        &["transport", "--theta", "0.25"],
        &["transport", "--basis", "8", "--theta", "0.25"],
        &["transport", "--csv", "--json"],
        &["transport", "--theta", "2"],
        &["transport", "--basis", "8", "--auto-max", "12"],
        &["transport", "--basis", "auto", "--curves", "10:5"],
        &["transport", "--engine", "montecarlo"],
        &[
            "transport",
            "--basis",
            "4",
            "--engine",
            "montecarlo",
            "--curves",
            "10:5",
        ],
        &["transport", "--auto-max", "1"],
        &["transport", "--auto-max", "30"],
        &["transport", "--reference", "hcs:x"],
        &["converge", "--csv", "--json"],
        &["converge", "--samples", "10"],
        &["converge", "--engine", "montecarlo"],
        &["transport", "--dim", "5"],
        &["hcs", "--terms", "1"],
        &["hcs", "--terms", "99"],
        &["hcs", "--alpha", "0"],
        &["converge", "--basis", "5:2"],
        &["converge", "--basis", "2:99"],
        &["converge", "--theta", "0"],
        &["nonsense"],
    ] {
        assert_one_line_error(SONINE, args);
    }
}

#[test]
fn spectrum_json_fields() {
    let (code, out, _) = run(
        SPECTRUM,
        &[
            "--dim", "3", "--alpha", "0.8", "--basis", "6", "--blocks", "0,1", "--json",
        ],
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["dim", "alpha", "basis", "theta", "zeta0", "blocks"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let b = &v["blocks"][0];
    assert_eq!(b["l"], 0);
    assert_eq!(b["eigenvalues"].as_array().unwrap().len(), 6);
    let h = &b["hydrodynamic"][0];
    for k in ["mode", "expected", "found", "deviation"] {
        assert!(h.get(k).is_some(), "missing hydrodynamic.{k}");
    }
    assert!(
        b.get("right_eigenvectors").is_none(),
        "vectors only on request"
    );
    let (_, out, _) = run(
        SPECTRUM,
        &[
            "--basis",
            "3",
            "--blocks",
            "1",
            "--json",
            "--vectors",
            "--matrix",
        ],
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        v["blocks"][0]["right_eigenvectors"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    assert_eq!(v["blocks"][0]["matrix"].as_array().unwrap().len(), 3);
}

#[test]
fn transport_json_fields() {
    let (code, out, _) = run(
        SONINE,
        &[
            "transport",
            "--dim",
            "2",
            "--alpha",
            "0.3,0.9",
            "--basis",
            "8",
            "--json",
        ],
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    // every requested quantity has a status and a verdict; a value always comes with its error
    for r in rows {
        for q in ["kappa", "mu", "eta"] {
            let st = r[format!("{q}_status")].as_str().unwrap();
            assert_eq!(r["verdict"][q]["status"], st);
            assert_eq!(
                r[format!("{q}_star")].is_null(),
                r[format!("{q}_star_err")].is_null()
            );
        }
    }
    for k in [
        "dim",
        "alpha",
        "basis",
        "theta",
        "reference",
        "a2",
        "zeta0",
        "kappa_star",
        "mu_star",
        "eta_star",
        "kappa_star_err",
        "kappa_status",
        "verdict",
        "status",
        "margins",
        "approximations",
    ] {
        assert!(rows[1].get(k).is_some(), "missing {k}");
    }
    for k in [
        "single_eigenvalue",
        "first_sonine",
        "modified_sonine",
        "mean_free_path",
    ] {
        assert!(
            rows[1]["approximations"].get(k).is_some(),
            "missing approximations.{k}"
        );
    }
    // alpha = 0.3, d = 2, N = 8: no plateau for kappa (docs/theory.md section 8)
    assert!(rows[0]["kappa_star"].is_null());
    assert_eq!(rows[0]["kappa_status"], "no_plateau");
    assert!(rows[0]["reason"].as_str().unwrap().contains("plateau"));
    assert!(rows[1]["kappa_star"].as_f64().unwrap() > 1.0);
}

#[test]
fn hcs_json_fields() {
    let (code, out, _) = run(
        SONINE,
        &[
            "hcs", "--dim", "3", "--alpha", "0.9", "--terms", "6", "--json",
        ],
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["a", "zeta0", "residual", "by_terms", "verdict"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["a"].as_array().unwrap().len(), 5);
    assert_eq!(v["by_terms"].as_array().unwrap().len(), 5);
    assert_eq!(v["verdict"]["status"], "settled");
    let (_, out, _) = run(SONINE, &["hcs", "--alpha", "0.3", "--terms", "8", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["verdict"]["status"], "not_settled");
}

#[test]
fn transport_csv_has_one_line_per_alpha() {
    let (code, out, _) = run(
        SONINE,
        &[
            "transport",
            "--alpha",
            "0.5,0.7,0.9",
            "--basis",
            "6",
            "--csv",
        ],
    );
    assert_eq!(code, 0);
    let mut rd = csv::Reader::from_reader(out.as_bytes());
    let header = rd.headers().unwrap().clone();
    assert!(
        header.iter().any(|h| h == "kappa_star") && header.iter().any(|h| h == "first_sonine_mu")
    );
    let recs: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 3);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for r in &recs {
        assert_eq!(r.len(), header.len());
        // a value comes with its error bar and status; numbers read back as f64
        let st = &r[col("kappa_status")];
        assert!(!st.is_empty());
        if !r[col("kappa_star")].is_empty() {
            r[col("kappa_star")].parse::<f64>().unwrap();
            r[col("kappa_star_err")].parse::<f64>().unwrap();
        }
    }
}

/// The default `transport` is the convergence study: two runs give the same bytes (no wall
/// times, no wall-clock budget), and at d = 3, alpha = 0.5 the kappa* and mu* error bars contain
/// the values of a study up to N = 24 over theta = 1..4 (its theta = 2 window N = 19..21, widened
/// to the later values: 1.619031 +- 5.7e-5, 0.873980 +- 1.04e-4).
#[test]
fn transport_default_is_a_deterministic_study() {
    let args = [
        "transport",
        "--dim",
        "3",
        "--alpha",
        "0.5",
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
        &["transport", "--alpha", "0.5", "--basis", "13", "--json"],
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for q in ["kappa", "mu"] {
        assert_eq!(v[0][format!("{q}_status")], "broken_down");
        assert!(v[0][format!("{q}_star")].is_null());
    }
    assert_eq!(v[0]["status"], "broken_down");
    // the human table marks it too, and fits 100 columns
    let (_, out, _) = run(SONINE, &["transport", "--alpha", "0.5", "--basis", "13"]);
    assert!(out.contains(" B "), "{out}");
    let (_, out, _) = run(
        SONINE,
        &["transport", "--alpha", "0.1:1.0:0.05", "--basis", "12"],
    );
    for l in out.lines().filter(|l| !l.starts_with("# alpha")) {
        assert!(l.chars().count() <= 100, "{l}");
    }
}

/// `--help` lists only what a subcommand honours.
#[test]
fn help_lists_only_honoured_options() {
    let (code, out, _) = run(SONINE, &["converge", "--help"]);
    assert_eq!(code, 0);
    for o in [
        "--engine",
        "--samples",
        "--seed",
        "--batches",
        "--time-budget",
    ] {
        assert!(!out.contains(o), "converge --help lists {o}");
    }
    let (_, out, _) = run(SONINE, &["transport", "--help"]);
    assert!(!out.contains("--time-budget"));
    assert!(out.contains("--auto-max") && out.contains("--engine"));
}

#[test]
fn csv_outputs_parse() {
    let (code, out, _) = run(
        SONINE,
        &[
            "converge", "--alpha", "0.8", "--basis", "2:5", "--csv", "--quiet",
        ],
    );
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.trim_end().lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[0].starts_with("theta,n,kappa"));
}
