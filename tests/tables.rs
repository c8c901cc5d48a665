//! Kind: exact identities (behaviour of the shared tables in beta). A long alpha sweep of
//! `sonine transport` draws its blocks from tables in beta (exact polynomials, docs/theory.md
//! section 9) kept in memory and in a cache directory. The bytes must not depend on the cache
//! (cold, warm, disabled, or a corrupt file in it), and every row must agree with the direct
//! single-alpha run to rounding.

use std::path::Path;

mod common;

fn sonine(args: &[&str], cache: &Path) -> String {
    common::sonine_ok(args, &[("SONINE_CACHE_DIR", cache.as_os_str())])
}

#[test]
fn sweep_bytes_do_not_depend_on_the_cache_and_rows_match_single_runs() {
    let cache = std::env::temp_dir().join(format!("sonine-tables-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    // 34 alphas: more than TABLE_SWEEP_MIN, so the sweep goes through the tables
    let args = [
        "transport",
        "--dim",
        "2",
        "--alpha",
        "0.34:1:0.02",
        "--quantities",
        "eta",
        "--json",
        "--quiet",
    ];
    let cold = sonine(&args, &cache);
    let files: Vec<_> = std::fs::read_dir(&cache).unwrap().flatten().collect();
    assert!(!files.is_empty(), "the cold sweep writes its tables");
    let warm = sonine(&args, &cache);
    assert_eq!(cold, warm, "warm cache changes the bytes");
    let mut off = args.to_vec();
    off.push("--no-cache");
    assert_eq!(cold, sonine(&off, &cache), "--no-cache changes the bytes");
    // a corrupt (truncated) table is rebuilt, not read
    for f in &files {
        let b = std::fs::read(f.path()).unwrap();
        std::fs::write(f.path(), &b[..b.len() / 2]).unwrap();
    }
    assert_eq!(
        cold,
        sonine(&args, &cache),
        "a corrupt cache changes the bytes"
    );
    let rows: serde_json::Value = serde_json::from_str(&cold).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 34);
    for (i, a) in [(0usize, "0.34"), (17, "0.68"), (33, "1")] {
        let one: serde_json::Value = serde_json::from_str(&sonine(
            &[
                "transport",
                "--dim",
                "2",
                "--alpha",
                a,
                "--quantities",
                "eta",
                "--json",
            ],
            &cache,
        ))
        .unwrap();
        for k in ["eta_star", "eta_star_err"] {
            let (x, y) = (rows[i][k].as_f64().unwrap(), one[0][k].as_f64().unwrap());
            let tol = if k == "eta_star" { 1e-11 } else { 1e-6 };
            assert!((x - y).abs() <= tol * y.abs(), "alpha {a} {k}: {x} vs {y}");
        }
    }
    let _ = std::fs::remove_dir_all(&cache);
}
