//! `sonine modes` and `spectrum --k`: JSON keys, one-line errors for bad input.
//!
//! Kind: contract tests of the command line (keys, refusals, agreement of `spectrum --k` with
//! the library); they judge behaviour, not numbers.

mod common;
use common::{run, SONINE, SPECTRUM};

#[test]
fn modes_json_has_the_documented_keys() {
    let (code, out, err) = run(
        SONINE,
        &[
            "modes",
            "--dim",
            "3",
            "--alpha",
            "0.9",
            "--k",
            "0,0.5,1.0",
            "--basis",
            "4",
            "--lmax",
            "3",
            "--json",
            "--quiet",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "dim",
        "alpha",
        "basis",
        "lmax",
        "reference",
        "zeta0",
        "branches",
        "critical",
        "k2_coefficients",
        "burnett_cooling",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let b = &v["branches"][0];
    for key in ["name", "sector", "k", "eigenvalues", "ns"] {
        assert!(b.get(key).is_some(), "branch misses {key}");
    }
    for s in ["shear", "longitudinal"] {
        for key in ["kinetic", "kinetic_err", "ns"] {
            assert!(
                v["critical"][s].get(key).is_some(),
                "critical.{s} misses {key}"
            );
        }
    }
    let k2 = &v["k2_coefficients"][0];
    assert!(k2.get("kinetic").is_some() && k2.get("ns").is_some());
    // the shear threshold from the JSON equals the NS closed form sqrt(zeta0/(2 eta~))
    let z = v["zeta0"].as_f64().unwrap();
    let eta = v["ns_input"]["eta"].as_f64().unwrap();
    let ns = v["critical"]["shear"]["ns"].as_f64().unwrap();
    assert!((ns - (z / (2.0 * eta)).sqrt()).abs() < 1e-14);
}

#[test]
fn modes_and_spectrum_k_reject_bad_input() {
    for args in [
        &["modes", "--k", "-0.1"][..],
        &["modes", "--k", "1:0:0.1"],
        &["modes", "--k", "x"],
        &["modes", "--lmax", "40"],
        &["modes", "--lmax", "1"],
        &["modes", "--basis", "1"],
        &["modes", "--json", "--csv"],
        &["modes", "--engine", "montecarlo"],
        &["spectrum", "--k", "-1"],
        &["spectrum", "--k", "0.5", "--blocks", "1,2"],
        &["spectrum", "--k", "0.5", "--matrix"],
    ] {
        let (code, out, err) = run(SONINE, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err:?}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}

#[test]
fn spectrum_k_gives_sector_eigenvalues() {
    let (code, out, err) = run(
        SPECTRUM,
        &[
            "--alpha", "0.9", "--basis", "3", "--blocks", "0,1,2", "--k", "0.3", "--json",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let blocks = v["blocks"].as_array().unwrap();
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0]["sector"], "longitudinal");
    assert_eq!(blocks[0]["eigenvalues"].as_array().unwrap().len(), 9);
    assert_eq!(blocks[1]["sector"], "shear");
    assert_eq!(blocks[1]["eigenvalues"].as_array().unwrap().len(), 6);
    let modes: Vec<&str> = blocks[0]["branches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h["name"].as_str().unwrap())
        .collect();
    assert!(modes.contains(&"momentum"), "{modes:?}");
}
