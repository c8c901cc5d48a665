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
        &["--blocks", "13"],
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
    let lines: Vec<&str> = out.trim_end().lines().collect();
    assert_eq!(lines.len(), 4);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert!(header.contains(&"kappa_star") && header.contains(&"first_sonine_mu"));
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), header.len(), "{l}");
    }
}
