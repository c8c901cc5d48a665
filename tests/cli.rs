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
        // conflicting or inapplicable options
        &["--vectors", "--no-condition"],
        &["--samples", "1000"],
        &["--seed", "3"],
        &["--batches", "4"],
        &["--engine", "bogus"],
        &["--engine", "montecarlo", "--batches", "1"],
        &[
            "--engine",
            "montecarlo",
            "--samples",
            "15",
            "--batches",
            "8",
        ],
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
    // K = 6 judges a2, a3 from K = 3..6, which still spread by about 1e-4 (docs/verdicts.md)
    assert_eq!(v["verdict"]["status"], "asymptotic");
    assert_eq!(v["verdict"]["verdicts"][0]["quantity"], "a2");
    let (_, out, _) = run(SONINE, &["hcs", "--alpha", "0.3", "--terms", "8", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["verdict"]["status"], "broken_down");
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

/// Every number in a human table is fixed-point or short scientific: a token that parses as a
/// number and has an exponent must be below 1e-3 or at least 1e6 in magnitude (no `-2.99e-1`),
/// and no mantissa carries more than 10 significant digits; no line is wider than 100 columns.
fn assert_human_table(out: &str) {
    for line in out.lines() {
        assert!(line.chars().count() <= 100, "line too wide: {line}");
        for tok in line.split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']') {
            let tok = tok.trim_end_matches(['i', ':']);
            let Ok(x) = tok.parse::<f64>() else { continue };
            let mantissa = tok.split(['e', 'E']).next().unwrap();
            let digits = mantissa.trim_start_matches(['-', '+', '0', '.']);
            let digits = digits.chars().filter(|c| c.is_ascii_digit()).count();
            assert!(digits <= 10, "{tok} has {digits} digits in: {line}");
            if tok.contains(['e', 'E']) && x != 0.0 {
                assert!(
                    x.abs() < 1e-3 || x.abs() >= 1e6,
                    "{tok} should be fixed-point in: {line}"
                );
            }
        }
    }
}

#[test]
fn spectrum_table_is_human_and_prints_vectors_and_matrices() {
    let (code, out, _) = run(
        SPECTRUM,
        &["--basis", "5", "--blocks", "0,1", "--vectors", "--matrix"],
    );
    assert_eq!(code, 0);
    assert_human_table(&out);
    assert!(!out.contains("e-1 ") && !out.contains("e0"), "{out}");
    // per block: 5 eigenvalue rows, 5 right and 5 left vectors, 5 matrix rows
    assert_eq!(out.matches("right eigenvectors").count(), 2, "{out}");
    assert_eq!(out.matches("left eigenvectors").count(), 2, "{out}");
    assert_eq!(out.matches("Lambda^(").count(), 2, "{out}");
    let vector_rows = out
        .lines()
        .filter(|l| l.starts_with("    ") && l.contains(':'))
        .count();
    assert_eq!(vector_rows, 2 * 3 * 5, "{out}");
    for mode in ["density", "temperature", "momentum"] {
        assert!(out.contains(mode), "no {mode} in {out}");
    }
    // --no-condition prints the not-requested marker, not a number
    let (_, out, _) = run(
        SPECTRUM,
        &["--basis", "3", "--blocks", "2", "--no-condition"],
    );
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with(char::is_numeric))
        .collect();
    assert_eq!(rows.len(), 3, "{out}");
    for r in rows {
        assert_eq!(r.split_whitespace().nth(3), Some("-"), "{r}");
    }
}

/// Monte Carlo spectrum: eigenvalues with batch error bars in the table and in JSON, the
/// momentum eigenvalue zeta0/2 to 1e-12, the same bytes on a second run.
#[test]
fn spectrum_montecarlo_has_error_bars() {
    let args = [
        "--engine",
        "montecarlo",
        "--samples",
        "40000",
        "--batches",
        "8",
        "--basis",
        "4",
        "--blocks",
        "0,1",
        "--quiet",
    ];
    let (code, out, err) = run(SPECTRUM, &args);
    assert_eq!(code, 0, "{err}");
    assert_human_table(&out);
    assert!(
        out.contains("Monte Carlo: 40000 samples per block in 8 batches"),
        "{out}"
    );
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with(char::is_numeric))
        .collect();
    assert_eq!(rows.len(), 8, "{out}");
    assert!(rows.iter().all(|r| r.contains("+-")), "{out}");

    let mut json_args = args.to_vec();
    json_args.push("--json");
    let (code, a, _) = run(SPECTRUM, &json_args);
    assert_eq!(code, 0);
    let (_, b, _) = run(SPECTRUM, &json_args);
    assert_eq!(a, b, "same inputs, same bytes");
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(v["engine"], "montecarlo");
    assert_eq!(v["monte_carlo"]["samples"], 40000);
    assert_eq!(v["monte_carlo"]["batches"], 8);
    assert_eq!(v["monte_carlo"]["samples_per_batch"], 5000);
    let zeta0 = v["zeta0"].as_f64().unwrap();
    for b in v["blocks"].as_array().unwrap() {
        let ev = b["eigenvalues"].as_array().unwrap();
        let er = b["eigenvalues_err"].as_array().unwrap();
        assert_eq!(ev.len(), 4);
        assert_eq!(er.len(), 4);
        assert_eq!(
            b["eigenvalues_err_first_order"].as_array().unwrap().len(),
            4
        );
        assert!(b["quadrature"].is_null());
        for h in b["hydrodynamic"].as_array().unwrap() {
            assert!(h["deviation_err"].as_f64().unwrap() >= 0.0);
            if h["mode"] == "momentum" {
                let found = h["found"][0].as_f64().unwrap();
                assert!((found - zeta0 / 2.0).abs() < 1e-12, "momentum {found}");
                assert!(h["deviation_err"].as_f64().unwrap() < 1e-12);
            }
        }
        // every eigenvalue but the conserved one (density in l = 0, momentum in l = 1) has a
        // sampling error bar; the conserved one is exact to rounding
        let sampled = er.iter().filter(|e| e[0].as_f64().unwrap() > 1e-10).count();
        assert_eq!(sampled, 3, "{b}");
    }
    // the exact engine has no error fields
    let (_, g, _) = run(SPECTRUM, &["--basis", "4", "--blocks", "1", "--json"]);
    let g: serde_json::Value = serde_json::from_str(&g).unwrap();
    assert!(g["blocks"][0].get("eigenvalues_err").is_none());
    assert!(g.get("monte_carlo").is_none());
    assert!(g["blocks"][0]["hydrodynamic"][0]
        .get("deviation_err")
        .is_none());
}

/// bench-accuracy: the tables are human (no `Some(..)`), the CSV has one parseable line per row
/// and the JSON the documented keys.
#[test]
fn bench_accuracy_outputs_are_clean() {
    let csv_path = std::env::temp_dir().join(format!("sonine_bench_{}.csv", std::process::id()));
    let csv_arg = csv_path.to_str().unwrap();
    let base = [
        "bench-accuracy",
        "--dims",
        "3",
        "--alphas",
        "0.9",
        "--gauss-basis",
        "2,4",
        "--gauss-thetas",
        "1",
        "--mc-basis",
        "3",
        "--samples",
        "4000",
        "--reference-max-basis",
        "6",
        "--quiet",
    ];
    let mut args = base.to_vec();
    args.extend(["--csv", csv_arg]);
    let (code, out, err) = run(SONINE, &args);
    assert_eq!(code, 0, "{err}");
    assert_human_table(&out);
    assert!(!out.contains("Some(") && !out.contains("None"), "{out}");
    for q in ["kappa*", "mu*", "eta*"] {
        // one reference line, the Gauss header and one Monte Carlo line per quantity
        let n = out
            .lines()
            .filter(|l| l.split_whitespace().any(|t| t == q))
            .count();
        assert_eq!(n, 3, "{q}: {out}");
    }
    assert!(out.contains(" +- "), "no error bars: {out}");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let _ = std::fs::remove_file(&csv_path);
    let lines: Vec<&str> = csv.trim_end().lines().collect();
    assert_eq!(lines.len(), 1 + 3, "{csv}");
    let width = lines[0].split(',').count();
    for l in &lines[1..] {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), width, "{l}");
        for (i, x) in f.iter().enumerate() {
            if i != 2 && !x.is_empty() {
                let v: f64 = x
                    .parse()
                    .unwrap_or_else(|_| panic!("field {i} `{x}` in {l}"));
                assert!(!x.contains('e') || v.abs() < 1e-3 || v.abs() >= 1e6, "{x}");
            }
        }
    }
    let mut args = base.to_vec();
    args.push("--json");
    let (code, out, _) = run(SONINE, &args);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["parameters", "references", "rows"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let mc = rows.iter().find(|r| r["engine"] == "montecarlo").unwrap();
    assert_eq!(mc["samples"], 4000);
    assert_eq!(mc["estimated_error"].as_array().unwrap().len(), 3);
    assert!(mc["estimated_error"][0].as_f64().unwrap() > 0.0);
}
