//! Human tables of the binaries: fixed-point or short scientific numbers, at most 100
//! columns, eigenvectors and matrices on request, Monte Carlo error bars, bench-accuracy
//! without `Some(..)`.
//!
//! Kind: contract tests of the command line; they judge behaviour, not numbers.

mod common;
use common::{run, SONINE, SPECTRUM};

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
