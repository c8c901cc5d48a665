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

/// The files whose code builds the tables in beta (their numbers or their on-disk format).
const TABLE_CODE: [&str; 5] = [
    "src/collision/gauss.rs",
    "src/collision/tabulation.rs",
    "src/collision/mod.rs",
    "src/quadrature.rs",
    "src/model/basis.rs",
];

/// FNV-1a (64 bit) of the table-building files, in order.
fn table_code_hash() -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for f in TABLE_CODE {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(f);
        for b in std::fs::read(&p).expect("source file") {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// Issue 25, item 6: the cache key carries `TABLE_VERSION`, and this pin ties the revision to the
/// code that builds the tables: when any of `TABLE_CODE` changes, the test fails until the
/// revision is bumped (so that stale cached tables are rebuilt, never read) and the new hash is
/// recorded here. A regression pin by design: its expected values are this code's own.
#[test]
fn table_revision_follows_the_table_building_code() {
    const PINNED: (u32, u64) = (6, 0x6865_e0a7_0292_5d1f);
    let h = table_code_hash();
    assert_eq!(
        (sonine::collision::tabulation::TABLE_VERSION, h),
        PINNED,
        "the table-building code changed (hash {h:#018x}): bump TABLE_VERSION in src/collision/tabulation.rs and pin (revision, {h:#018x}) here"
    );
}

/// An engine that fails every assembly (a stand-in for a numerical failure).
struct Failing;
impl sonine::collision::CollisionEngine for Failing {
    fn name(&self) -> &'static str {
        "failing"
    }
    fn kind(&self) -> sonine::collision::EngineKind {
        sonine::collision::EngineKind::Exact
    }
    #[allow(clippy::type_complexity)]
    fn components(
        &self,
        _: &sonine::collision::BlockSpec,
        _: &[usize],
    ) -> sonine::Result<(
        Vec<sonine::collision::ComponentMatrices>,
        Option<sonine::collision::QuadratureOrders>,
    )> {
        Err(sonine::SonineError::LinearAlgebra("no assembly".into()))
    }
}

/// A table that cannot be built is a table-store failure (a computation error), not bad input
/// (issue 25, item 7: it surfaced as InvalidParameter, a ValueError in Python).
#[test]
fn failed_table_is_a_computation_error() {
    let st = sonine::collision::tabulation::TableStore::new(None);
    let spec = sonine::collision::BlockSpec::new(3, 1, 1.0, 1.0, 4, 1.0).unwrap();
    let e = st.table(&spec, &[0, 2], &Failing).unwrap_err();
    assert!(matches!(e, sonine::SonineError::TableStore(_)), "{e:?}");
}
