//! The committed DSMC table of the cooling state's Sonine coefficients (`sonine::hcs_moments`,
//! tests/data/hcs_moments/) against independent measurements:
//! - the committed notebook runs notebooks/data/dsmc/hcs_d{2,3}_a{0.1..1.0}.json (a different
//!   program run: 200000 particles in 4 cells, seed 1, other seeds and cells than the table):
//!   a2, a3 and zeta0 agree within 3 combined standard errors at every common alpha, each
//!   side's error the larger of its block and cell-spread errors;
//! - docs/physics.md section 17 at d = 3, alpha = 0.3: a2 = 0.1029 +- 0.0006 (an independent
//!   code); the project's a2 = 0.1016 +- 0.0007, a3 = -0.038 +- 0.001 were measured with cells
//!   of 1000 particles and carry their O(1/N) bias, so they are checked against a run of the
//!   same set-up (a few seconds), and the table on the large-N side of it;
//! - the self-consistent Galerkin HCS (K = 6) at d = 3, alpha = 0.9 (physics.md section 2:
//!   a2 = -0.01579, a3 = -0.00423), where the Sonine sequence settles.
//!
//! No value is pinned to the table's own numbers or to the simulation's output.

use sonine::dsmc::hcs::{self, HcsConfig};
use sonine::hcs_moments::{alpha_range, measured_moments, TABLE_COMMAND};

fn json(d: usize, alpha: &str) -> serde_json::Value {
    let p = format!(
        "{}/notebooks/data/dsmc/hcs_d{d}_a{alpha}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing or not a number"))
}

/// Within `k` combined standard errors.
fn agrees(a: f64, ea: f64, b: f64, eb: f64, k: f64) -> bool {
    (a - b).abs() <= k * (ea * ea + eb * eb).sqrt()
}

#[test]
fn table_agrees_with_the_committed_runs() {
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for d in [2, 3] {
        for alpha in [
            "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0",
        ] {
            let j = json(d, alpha);
            let m = measured_moments(d, alpha.parse().unwrap()).unwrap();
            for (q, key) in ["a2", "a3"].iter().enumerate() {
                let e = num(&j, &format!("{key}_err")).max(num(&j, &format!("{key}_err_cells")));
                let v = num(&j, key);
                let s = (m.a[q] - v).abs() / (m.err[q].powi(2) + e * e).sqrt();
                worst = worst.max(s);
                assert!(
                    agrees(m.a[q], m.err[q], v, e, 3.0),
                    "d = {d}, alpha = {alpha}, {key}: table {} +- {} vs run {v} +- {e} ({s:.2} bars)",
                    m.a[q],
                    m.err[q]
                );
            }
            let (z, ze) = (num(&j, "zeta0"), num(&j, "zeta0_err"));
            if alpha == "1.0" {
                assert_eq!((m.zeta0, z), (0.0, 0.0));
            } else {
                assert!(
                    agrees(m.zeta0, m.zeta0_err, z, ze, 3.0),
                    "d = {d}, alpha = {alpha}, zeta0: table {} +- {} vs run {z} +- {ze}",
                    m.zeta0,
                    m.zeta0_err
                );
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 20);
    eprintln!("largest a2/a3 deviation: {worst:.2} combined standard errors");
}

#[test]
fn table_agrees_with_the_physics_anchors() {
    // d = 3, alpha = 0.3: the independent code's a2
    let m = measured_moments(3, 0.3).unwrap();
    assert!(
        agrees(m.a[0], m.err[0], 0.1029, 0.0006, 3.0),
        "a2 {} +- {}",
        m.a[0],
        m.err[0]
    );
    // the project's anchor (a2 = 0.1016 +- 0.0007, a3 = -0.038 +- 0.001) was measured in 8
    // cells of 1000 particles: a Kac system of N particles carries an O(1/N) bias (measured:
    // a2 0.10167 +- 0.0002, a3 -0.0393 +- 0.0004 with cells of 1000, 0.10287, -0.0414 with
    // cells of 4000, against the table's 0.1032, -0.0416 with cells of 40000: about -1.5/N and
    // +2.3/N). So the anchor is checked against the same small-cell set-up, and the table's
    // a2, a3 lie on the large-N side of it
    let small = hcs::run(&HcsConfig {
        d: 3,
        alpha: 0.3,
        particles: 8000,
        cell_size: 1000,
        collisions: 2000.0,
        burn_in: 50.0,
        seed: 5,
        ..Default::default()
    })
    .unwrap();
    let bar = |e: &sonine::uncertainty::Statistic, c: &sonine::uncertainty::Statistic| {
        e.stderr().unwrap().max(c.stderr().unwrap())
    };
    let (s2, e2) = (small.a2.value, bar(&small.a2, &small.a2_cells));
    let (s3, e3) = (small.a3.value, bar(&small.a3, &small.a3_cells));
    assert!(
        agrees(s2, e2, 0.1016, 0.0007, 3.0),
        "small-cell a2 {s2} +- {e2}"
    );
    assert!(
        agrees(s3, e3, -0.038, 0.001, 3.0),
        "small-cell a3 {s3} +- {e3}"
    );
    assert!(
        m.a[0] > s2 && m.a[1] < s3,
        "table {:?} vs small cells {s2}, {s3}",
        m.a
    );
    eprintln!(
        "d = 3, alpha = 0.3: table a2 = {} +- {}, a3 = {} +- {}; cells of 1000: {s2} +- {e2}, {s3} +- {e3}",
        m.a[0], m.err[0], m.a[1], m.err[1]
    );
    // the self-consistent HCS where it settles (K = 6, physics.md section 2; its truncation
    // error is far below the table's bars)
    for (alpha, a2, a3) in [(0.9, -0.01579, -0.00423), (0.8, -0.01431, -0.00531)] {
        let m = measured_moments(3, alpha).unwrap();
        assert!(
            (m.a[0] - a2).abs() <= 3.0 * m.err[0],
            "alpha {alpha}: a2 {}",
            m.a[0]
        );
        assert!(
            (m.a[1] - a3).abs() <= 3.0 * m.err[1],
            "alpha {alpha}: a3 {}",
            m.a[1]
        );
    }
}

#[test]
fn table_describes_itself() {
    assert!(TABLE_COMMAND.contains("make_table.sh"));
    let script = format!(
        "{}/tests/data/hcs_moments/make_table.sh",
        env!("CARGO_MANIFEST_DIR")
    );
    assert!(std::path::Path::new(&script).exists());
    for d in [2, 3] {
        let (lo, hi) = alpha_range(d);
        assert!(lo <= 0.05 + 1e-12 && hi >= 1.0);
        // the moments the table exists for: strong dissipation, a2 > 0 and a3 < 0
        let m = measured_moments(d, 0.1).unwrap();
        assert!(m.a[0] > 0.1 && m.a[1] < -0.05, "{m:?}");
        assert!(m.err.iter().all(|&e| e > 0.0));
    }
}
