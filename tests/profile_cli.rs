//! `sonine profile` on the command line: JSON, table and CSV; a failed error propagation is
//! flagged; one-line errors for bad input. The quoted values are the independent prototype's
//! (docs/profile.md), none was taken from this code's output.

mod common;
use common::profile::to_quoted;
use common::run_sonine as run;

#[test]
fn cli_json_table_and_csv() {
    // alpha = 0.9 (not the default 0.8): the z_min anchor below is quoted at alpha = 0.9,
    // around the seed's first-Sonine reference (the default is the best cooling state)
    let (code, out, err) = run(&[
        "profile",
        "--alpha",
        "0.9",
        "--reference",
        "sonine1",
        "--json",
        "--points",
        "21",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "dim",
        "alpha",
        "nz",
        "coefficients",
        "kappa_star",
        "kappa_star_err",
        "mu_star",
        "mu_star_err",
        "zeta0",
        "q_bottom",
        "q_bottom_err",
        "z_min",
        "z_min_err",
        "temperature_min",
        "temperature_min_err",
        "z_density_max",
        "density_max",
        "q_at_z_min",
        "asymptotic_slope",
        "checks",
        "profile",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["coefficients"], "full");
    assert_eq!(v["profile"].as_array().unwrap().len(), 21);
    let first = &v["profile"][0];
    assert_eq!(first["temperature"], 1.0);
    assert_eq!(first["density"], 7.0);
    assert!(to_quoted(v["z_min"].as_f64().unwrap(), 0.3686, 4));
    assert!(v["checks"]["mass_balance"].as_f64().unwrap() < 1e-10);
    assert!(v["checks"]["far_flux"].as_f64().unwrap() < 1e-12);
    assert_eq!(v["verdict"]["status"], "checked");
    assert_eq!(v["verdict"]["flags"].as_array().unwrap().len(), 0);
    // same inputs, same bytes
    assert_eq!(
        run(&[
            "profile",
            "--alpha",
            "0.9",
            "--reference",
            "sonine1",
            "--json",
            "--points",
            "21"
        ])
        .1,
        out
    );
    // a light column: no density maximum above the wall -> null
    let (_, out, _) = run(&[
        "profile",
        "--json",
        "--nz",
        "0.1",
        "--coefficients",
        "first_sonine",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["z_density_max"].is_null() && v["z_min"].is_null());
    assert!(v["z_min_err"].is_null());
    // interior data
    let (code, out, err) = run(&["profile", "--json", "--from", "0.5:0.1:1.6"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["nz"].is_null());
    assert_eq!(v["boundary"]["kind"], "interior");
    assert_eq!(v["profile"][0]["z"], 0.5);
    // table fits 100 columns, CSV has the profile
    let (code, out, _) = run(&["profile", "--coefficients", "first_sonine"]);
    assert_eq!(code, 0);
    assert!(out.lines().all(|l| l.chars().count() <= 100), "{out}");
    assert!(out.contains("T~ at the minimum") && !out.contains("e0"));
    assert!(out.contains("verdict: checked") && !out.contains("FLAGGED"));
    let (code, out, _) = run(&["profile", "--csv", "--points", "5"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.trim_end().lines().collect();
    assert_eq!(lines[0], "z,temperature,density,heat_flux");
    assert_eq!(lines.len(), 6);
}

#[test]
fn cli_flags_a_failed_error_propagation() {
    // d = 3, alpha = 0.25 (sonine1): some re-solves at kappa* +- and mu* +- its error bar fail
    // to working precision, so those sides of the bars have no profile. The output says so
    // (before: every bar null, exit 0, nothing flagged). The point was alpha = 0.2 until the
    // polar Gauss rule moved the last bits of kappa*, mu*: there the shooting's own solve is at the
    // edge of working precision (dq(top)/dq(bottom) = 1.2e7, q(top) 3.3e-8 of q(bottom) against
    // the 1e-8 tolerance) and now fails as a whole, a one-line error; 0.21..0.25 keep the
    // flagged-propagation case this test is about.
    let (code, out, err) = run(&[
        "profile",
        "--dim",
        "3",
        "--alpha",
        "0.25",
        "--reference",
        "sonine1",
        "--json",
        "--points",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["verdict"]["status"], "flagged");
    let flags = v["verdict"]["flags"].as_array().unwrap();
    assert!(
        flags[0]
            .as_str()
            .unwrap()
            .contains("error propagation, solve at kappa* "),
        "{flags:?}"
    );
    // with the total bars (the reference part included) the kappa* - and mu* + re-solves fail:
    // those contributions are one-sided, and the verdict (not a silent exit 0) says why
    assert!(flags.len() >= 2, "{flags:?}");
    assert!(v["kappa_star_err"].as_f64().unwrap() > 0.0);
    let (_, out, _) = run(&[
        "profile",
        "--dim",
        "3",
        "--alpha",
        "0.25",
        "--reference",
        "sonine1",
        "--points",
        "3",
    ]);
    assert!(out.starts_with("# FLAGGED") || out.lines().nth(1).unwrap().starts_with("# FLAGGED"));
    assert!(out.contains("verdict: FLAGGED"), "{out}");
}

#[test]
fn cli_bad_input_is_one_line() {
    for args in [
        &["profile", "--nz", "0"][..],
        &["profile", "--nz", "-2"],
        &["profile", "--alpha", "1.5"],
        &["profile", "--alpha", "0"],
        &["profile", "--dim", "4"],
        &["profile", "--from", "0.1:0:3"],
        &["profile", "--from", "0.1:-1:3"],
        &["profile", "--from", "0.1:1"],
        &["profile", "--from", "x:1:1"],
        &["profile", "--from", "0.1:1:1", "--nz", "3"],
        &["profile", "--json", "--csv"],
        &["profile", "--coefficients", "bogus"],
        &["profile", "--reference", "bogus"],
        &["profile", "--reference", "hcs:1"],
        &["profile", "--points", "1"],
        &["profile", "--height", "-1"],
        &["profile", "--dim", "2", "--alpha", "0.2"],
        &[
            "profile",
            "--alpha",
            "0.2",
            "--coefficients",
            "first_sonine",
        ],
    ] {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}
