//! CSV output of the binaries: one parseable line per row, the same numbers and verdicts as
//! the JSON, the theta each value came from.
//!
//! Kind: contract tests of the command line; they judge behaviour, not numbers.

mod common;
use common::cli::json;
use common::{run, SONINE};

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
    // the default basis scales 1, 1.5, 2, four basis sizes each
    assert_eq!(lines.len(), 1 + 3 * 4);
    assert!(lines[0].starts_with("theta,n,kappa"));
}

/// Equal up to the last bits (serde_json's default float parser may be off by an ulp).
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

/// `spectrum --csv`: one parseable line per eigenvalue, the same numbers as the JSON, errors
/// only for Monte Carlo.
#[test]
fn spectrum_csv_matches_json() {
    for extra in [
        &[][..],
        &["--engine", "montecarlo", "--samples", "8000", "--quiet"],
    ] {
        let mut args = vec!["spectrum", "--basis", "4", "--blocks", "0,2"];
        args.extend_from_slice(extra);
        let mut ja = args.clone();
        ja.push("--json");
        let v = json(&ja);
        args.push("--csv");
        let (code, out, err) = run(SONINE, &args);
        assert_eq!(code, 0, "{err}");
        let mut rd = csv::Reader::from_reader(out.as_bytes());
        let header = rd.headers().unwrap().clone();
        let col = |n: &str| header.iter().position(|h| h == n).unwrap();
        let recs: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
        assert_eq!(recs.len(), 2 * 4, "{out}");
        let mc = !extra.is_empty();
        for r in &recs {
            let l: usize = r[col("l")].parse().unwrap();
            let i: usize = r[col("i")].parse().unwrap();
            let b = v["blocks"]
                .as_array()
                .unwrap()
                .iter()
                .find(|b| b["l"] == l)
                .unwrap();
            let re: f64 = r[col("re")].parse().unwrap();
            assert!(same(re, b["eigenvalues"][i][0].as_f64().unwrap()), "{r:?}");
            assert_eq!(!r[col("re_err")].is_empty(), mc, "{r:?}");
            if mc {
                let e: f64 = r[col("re_err")].parse().unwrap();
                assert!(
                    same(e, b["eigenvalues_err"][i][0].as_f64().unwrap()),
                    "{r:?}"
                );
            }
        }
        assert!(recs.iter().any(|r| &r[col("mode")] == "density"));
    }
}

/// `converge --csv` carries the verdicts: on every line each quantity's status, value and
/// error as in the JSON, and `in_window` true exactly on the lines of its theta and N window.
#[test]
fn converge_csv_carries_the_verdicts() {
    let args = ["converge", "--basis", "2:8", "--quiet"];
    let mut ja = args.to_vec();
    ja.push("--json");
    let v = json(&ja);
    let mut ca = args.to_vec();
    ca.push("--csv");
    let (code, out, err) = run(SONINE, &ca);
    assert_eq!(code, 0, "{err}");
    let mut rd = csv::Reader::from_reader(out.as_bytes());
    let header = rd.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let recs: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 3 * 7);
    for vd in v["verdicts"].as_array().unwrap() {
        let q = vd["quantity"].as_str().unwrap();
        let mut inside = 0;
        for r in &recs {
            assert_eq!(
                &r[col(&format!("{q}_status"))],
                vd["status"].as_str().unwrap()
            );
            let x: f64 = r[col(&format!("{q}_value"))].parse().unwrap();
            assert!(same(x, vd["value"].as_f64().unwrap()), "{q}: {x}");
            if &r[col(&format!("{q}_in_window"))] == "true" {
                inside += 1;
                let th: f64 = r[col("theta")].parse().unwrap();
                let n: u64 = r[col("n")].parse().unwrap();
                assert_eq!(th, vd["theta"].as_f64().unwrap());
                assert!(
                    vd["window"][0].as_u64().unwrap() <= n
                        && n <= vd["window"][1].as_u64().unwrap()
                );
            }
        }
        let w = &vd["window"];
        assert_eq!(
            inside as u64,
            w[1].as_u64().unwrap() - w[0].as_u64().unwrap() + 1,
            "{q}"
        );
    }
}

/// `transport --csv` names the theta each value came from (with `--basis auto` a study picks
/// it per quantity; before, the column said only `auto`).
#[test]
fn transport_csv_has_the_theta_used() {
    let args = ["transport", "--dim", "3", "--alpha", "0.5,0.8", "--quiet"];
    let mut ja = args.to_vec();
    ja.push("--json");
    let v = json(&ja);
    let mut ca = args.to_vec();
    ca.push("--csv");
    let (code, out, err) = run(SONINE, &ca);
    assert_eq!(code, 0, "{err}");
    let mut rd = csv::Reader::from_reader(out.as_bytes());
    let header = rd.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let recs: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 2);
    let mut not_one = 0;
    for (r, row) in recs.iter().zip(v.as_array().unwrap()) {
        for q in ["kappa", "mu", "eta"] {
            let th: f64 = r[col(&format!("{q}_theta"))].parse().unwrap();
            assert_eq!(th, row["verdict"][q]["theta"].as_f64().unwrap(), "{q}");
            not_one += usize::from(th != 1.0);
        }
    }
    // at alpha = 0.5 the study takes kappa* and mu* from theta = 2
    assert!(not_one >= 2, "{out}");
}
