//! JSON output of the binaries carries the documented fields, with one dimension key `dim`.
//!
//! Kind: contract tests of the command line; they judge behaviour, not numbers.
//! The verdict labels expected in `hcs_json_fields` are labelled regression pins where they
//! are asserted.

mod common;
use common::cli::json;
use common::{run, SONINE, SPECTRUM};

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
            assert_eq!(r["coefficients"][q]["status"], st);
            // the reported label is the truncation verdict's, or asymptotic where the total
            // bar (reference and rounding parts included) is above the converged tolerance
            let vs = r["verdict"][q]["status"].as_str().unwrap();
            assert!(
                vs == st || (vs == "converged" && st == "asymptotic"),
                "{vs} {st}"
            );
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
    // K = 6 judges a2, a3 from K = 3..6, which still spread by about 1e-4 (docs/verdicts.md)
    // regression pin: the labels `asymptotic` (alpha = 0.9, K = 6) and `broken_down` (alpha =
    // 0.3, K = 8) are the verdicts this code gave when the test was written
    assert_eq!(v["verdict"]["status"], "asymptotic");
    assert_eq!(v["verdict"]["verdicts"][0]["quantity"], "a2");
    let (_, out, _) = run(SONINE, &["hcs", "--alpha", "0.3", "--terms", "8", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["verdict"]["status"], "broken_down");
}

/// Every key named `d` anywhere in a JSON value (the one dimension key is `dim`).
fn d_keys(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                if k == "d" {
                    out.push(format!("{path}.d"));
                }
                d_keys(x, &format!("{path}.{k}"), out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                d_keys(x, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// One `dim` key in every JSON output, never `d` (before: `converge` had both, `transport`'s
/// closed forms and `bench-accuracy` had `d`).
#[test]
fn json_outputs_use_one_dim_key() {
    for args in [
        &["spectrum", "--basis", "3", "--json"][..],
        &["transport", "--basis", "4", "--json"],
        &["converge", "--basis", "2:3", "--quiet", "--json"],
        &["hcs", "--terms", "3", "--json"],
        &["modes", "--k", "0", "--basis", "3", "--lmax", "3", "--json"],
        &[
            "bench-accuracy",
            "--dims",
            "3",
            "--alphas",
            "0.9",
            "--gauss-basis",
            "2",
            "--gauss-thetas",
            "1",
            "--mc-basis",
            "2",
            "--samples",
            "400",
            "--reference-max-basis",
            "4",
            "--quiet",
            "--json",
        ],
    ] {
        let v = json(args);
        let mut found = Vec::new();
        d_keys(&v, "", &mut found);
        assert!(found.is_empty(), "{args:?}: {found:?}");
        let top = if v.is_array() { &v[0] } else { &v };
        let top = top.get("dim").or_else(|| top["references"][0].get("dim"));
        assert_eq!(top.and_then(|x| x.as_u64()), Some(3), "{args:?}");
    }
}
