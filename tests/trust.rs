//! Trustworthy by default (docs/verdicts.md): no value the library calls `converged` (or, from a
//! study, `asymptotic`) lies outside its own error bar of the converged value.
//!
//! The converged values come from the largest study the project runs (N up to 24 at
//! theta = 1, 1.5, 2, 3, 4), committed in tests/data/transport_reference.csv with the command that
//! produced it; the ignored test `reference_table_is_reproduced` reruns that study and compares.
//! The sweep covers d = 2, 3 and alpha = 0.1, 0.2, ..., 1: every fixed N = 4..16 at theta = 1
//! and 2 (one assembly per (d, alpha, theta) at N = 16, truncated: the basis is hierarchical)
//! and the default study of `sonine transport`.

use rayon::prelude::*;
use sonine::collision::gauss::GaussEngine;
use sonine::collision::{assemble, AssemblyRequest};
use sonine::convergence::{auto, study, AutoOptions, Quantity, Status, StudyRequest, Verdict};
use sonine::model::reference::ReferenceState;
use sonine::transport::{certify, Quantities};

const TABLE: &str = include_str!("data/transport_reference.csv");
const ALPHAS: [f64; 10] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// One reference line: status, value and error (value/error None when broken down).
#[derive(Clone, Debug)]
struct Reference {
    d: usize,
    alpha: f64,
    quantity: String,
    status: String,
    value: Option<(f64, f64)>,
}

fn table() -> Vec<Reference> {
    TABLE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("d,"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 6, "{l}");
            let num = |s: &str| (!s.is_empty()).then(|| s.parse::<f64>().unwrap());
            Reference {
                d: f[0].parse().unwrap(),
                alpha: f[1].parse().unwrap(),
                quantity: f[2].to_string(),
                status: f[3].to_string(),
                value: num(f[4]).zip(num(f[5])),
            }
        })
        .collect()
}

fn reference(t: &[Reference], d: usize, alpha: f64, q: Quantity) -> &Reference {
    t.iter()
        .find(|r| r.d == d && r.alpha == alpha && r.quantity == q.name())
        .unwrap_or_else(|| panic!("no reference for d={d} alpha={alpha} {q}"))
}

/// The check: a trusted verdict must have a reference, and its value must lie within the sum of
/// both error bars of the reference value.
fn check(what: &str, v: &Verdict, r: &Reference, trusted: &[Status]) -> Result<bool, String> {
    if !trusted.contains(&v.status) {
        return Ok(false);
    }
    let (x, e) = (v.value.unwrap(), v.error.unwrap());
    match r.value {
        None => Err(format!(
            "{what}: {} {x} +- {e} but the reference study broke down",
            v.status
        )),
        Some((y, ey)) if (x - y).abs() > e + ey => Err(format!(
            "{what}: {} {x} +- {e} ({}) vs reference {y} +- {ey} ({}): off by {:.1} error bars",
            v.status,
            v.reason,
            r.status,
            (x - y).abs() / (e + ey)
        )),
        Some(_) => Ok(true),
    }
}

/// The table itself agrees with independent anchors: the elastic converged values (1.0252182,
/// 1.0160339 for d = 3; 1.029724, 1.021971 for d = 2), mu* = 0 at alpha = 1, and the d = 3,
/// alpha = 0.9 values found earlier by the project (kappa* 1.097409354 +- 3.6e-9,
/// eta* 1.052448104 +- 7.3e-11).
#[test]
fn reference_table_matches_anchors() {
    let t = table();
    assert_eq!(t.len(), 2 * ALPHAS.len() * 3);
    let anchors = [
        (3, 1.0, Quantity::Kappa, 1.0252182, 5e-8),
        (3, 1.0, Quantity::Eta, 1.0160339, 5e-8),
        (2, 1.0, Quantity::Kappa, 1.029724, 5e-7),
        (2, 1.0, Quantity::Eta, 1.021971, 5e-7),
        (3, 1.0, Quantity::Mu, 0.0, 0.0),
        (2, 1.0, Quantity::Mu, 0.0, 0.0),
        (3, 0.9, Quantity::Kappa, 1.097409354, 3.6e-9 + 5e-10),
        (3, 0.9, Quantity::Eta, 1.052448104, 7.3e-11 + 5e-10),
    ];
    for (d, alpha, q, want, tol) in anchors {
        let r = reference(&t, d, alpha, q);
        let (x, e) = r.value.unwrap();
        assert_eq!(r.status, "converged", "{r:?}");
        assert!((x - want).abs() <= e + tol, "{r:?} vs {want}");
    }
}

/// The alpha/N sweep: no trusted value outside its error bar of the converged value.
#[test]
fn no_trusted_value_outside_its_error_bar() {
    let t = table();
    let cases: Vec<(usize, f64)> = [2usize, 3]
        .iter()
        .flat_map(|&d| ALPHAS.iter().map(move |&a| (d, a)))
        .collect();
    let g = GaussEngine::default();
    let results: Vec<(Vec<String>, [usize; 3])> = cases
        .par_iter()
        .map(|&(d, alpha)| {
            let chi = ReferenceState::first_sonine(d, alpha).unwrap();
            let mut bad = Vec::new();
            // [fixed-N converged values checked, fixed-N values with no value, default trusted]
            let mut counts = [0usize; 3];
            for theta in [1.0, 2.0] {
                let req = AssemblyRequest {
                    d,
                    alpha,
                    reference: chi.clone(),
                    blocks: vec![1, 2],
                    basis: 16,
                    theta,
                };
                let full = assemble(&req, &g).unwrap();
                for n in 4..=16 {
                    let tr =
                        certify(&full.truncate(n).unwrap(), &chi, &Quantities::ALL, None).unwrap();
                    for v in &tr.verdicts {
                        let r = reference(&t, d, alpha, v.quantity);
                        let what =
                            format!("d={d} alpha={alpha} theta={theta} N={n} {}", v.quantity);
                        match check(&what, v, r, &[Status::Converged]) {
                            Ok(true) => counts[0] += 1,
                            Ok(false) => counts[1] += v.value.is_none() as usize,
                            Err(e) => bad.push(e),
                        }
                        assert_eq!(v.value.is_some(), v.error.is_some());
                    }
                }
            }
            let st = auto(&chi, &Quantities::ALL, &AutoOptions::default(), &g).unwrap();
            for v in &st.verdicts {
                let r = reference(&t, d, alpha, v.quantity);
                let what = format!("d={d} alpha={alpha} default {}", v.quantity);
                match check(&what, v, r, &[Status::Converged, Status::Asymptotic]) {
                    Ok(true) => counts[2] += 1,
                    Ok(false) => {}
                    Err(e) => bad.push(e),
                }
            }
            (bad, counts)
        })
        .collect();
    let bad: Vec<&String> = results.iter().flat_map(|r| &r.0).collect();
    let total = results
        .iter()
        .fold([0; 3], |a, r| [a[0] + r.1[0], a[1] + r.1[1], a[2] + r.1[2]]);
    println!(
        "fixed N converged and checked: {}, fixed N without value: {}, default trusted and checked: {} of {}",
        total[0],
        total[1],
        total[2],
        cases.len() * 3
    );
    assert!(
        bad.is_empty(),
        "{} violations:\n{}",
        bad.len(),
        bad.iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    // the sweep is not vacuous: most fixed-N values at moderate alpha converge, and the default
    // certifies every quantity for alpha >= 0.6
    assert!(total[0] > 300, "{total:?}");
    for &(d, alpha) in cases.iter().filter(|c| c.1 >= 0.6) {
        let chi = ReferenceState::first_sonine(d, alpha).unwrap();
        let st = auto(&chi, &Quantities::ALL, &AutoOptions::default(), &g).unwrap();
        for v in &st.verdicts {
            assert!(
                matches!(v.status, Status::Converged | Status::Asymptotic),
                "d={d} alpha={alpha}: {v:?}"
            );
        }
    }
}

/// Rerun the reference study and compare with the committed table (slow: about 4 minutes of
/// two cores; run with `--ignored`).
#[test]
#[ignore]
fn reference_table_is_reproduced() {
    let t = table();
    let g = GaussEngine::default();
    for d in [2usize, 3] {
        for alpha in ALPHAS {
            let req = StudyRequest {
                reference: ReferenceState::first_sonine(d, alpha).unwrap(),
                quantities: Quantities::ALL,
                basis: (2, 24),
                thetas: vec![1.0, 1.5, 2.0, 3.0, 4.0],
            };
            let st = study(&req, &g, &|| {}).unwrap();
            for v in &st.verdicts {
                let r = reference(&t, d, alpha, v.quantity);
                assert_eq!(v.status.as_str(), r.status, "d={d} alpha={alpha} {v:?}");
                match (v.value.zip(v.error), r.value) {
                    (Some((x, e)), Some((y, ey))) => {
                        assert!((x - y).abs() <= 1e-10 * y.abs().max(1e-8), "{x} vs {y}");
                        assert!((e - ey).abs() <= 1e-6 * ey, "{e} vs {ey}");
                    }
                    (None, None) => {}
                    other => panic!("d={d} alpha={alpha}: {other:?}"),
                }
            }
        }
    }
}
