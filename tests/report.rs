//! Kind: behaviour of the library's transport report (src/report/): the command line only
//! serialises it (same bytes), the reference part is that of the reference used, a reference
//! that cannot be built is an error naming it, and every reported coefficient carries its total
//! bar with its parts.

mod common;

use common::{assert_one_line_error, sonine_ok, SONINE};
use sonine::model::reference::ReferenceSpec;
use sonine::report::reference::{ReferenceChoice, Role};
use sonine::report::{transport_report, Basis, Cache, TransportRequest};
use sonine::transport::Quantity;

fn request(d: usize, alpha: f64, reference: &str, fixed: Option<(usize, f64)>) -> TransportRequest {
    let mut r = TransportRequest::new(d, vec![alpha]);
    r.reference = reference.parse().unwrap();
    r.cache = Cache::Memory;
    if let Some((n, theta)) = fixed {
        r.basis = Basis::Fixed { n, theta };
    }
    r
}

/// Issue 25, item 1: the library's report, serialised, is byte for byte what `sonine transport
/// --json` prints, for six cases (both dimensions; the default reference, sonine1, hcs:K and a
/// given moments state; the automatic study and fixed N).
#[test]
fn cli_json_is_the_library_report_serialised() {
    type Case<'a> = (usize, f64, &'a str, Option<(usize, f64)>);
    let cases: [Case; 6] = [
        (3, 0.8, "best", None),
        (2, 0.9, "best", None),
        (3, 0.5, "sonine1", None),
        (2, 0.3, "hcs:4", None),
        (3, 0.7, "best", Some((10, 1.5))),
        (2, 0.6, "moments:0.01,-0.002", Some((8, 1.0))),
    ];
    for (d, alpha, reference, fixed) in cases {
        let rep = transport_report(&request(d, alpha, reference, fixed), &|| {}).unwrap();
        let lib = serde_json::to_string_pretty(&rep).unwrap();
        let (ds, als) = (d.to_string(), alpha.to_string());
        let mut args = vec![
            "transport",
            "--dim",
            &ds,
            "--alpha",
            &als,
            "--reference",
            reference,
            "--json",
            "--quiet",
            "--no-cache",
        ];
        let (ns, ts);
        if let Some((n, theta)) = fixed {
            ns = n.to_string();
            ts = theta.to_string();
            args.extend(["--basis", &ns, "--theta", &ts]);
        }
        let cli = sonine_ok(&args, &[]);
        assert_eq!(cli.trim_end(), lib, "{args:?}");
    }
}

/// Issue 25, item 3: the reference part is that of the reference used. Around hcs:K it is the
/// largest distance to hcs:K-1 and hcs:K+1 at the verdict's (theta, N), recomputed here from
/// those two states' own assemblies; around sonine1 it includes the distance from the best
/// reference, so it is far larger than hcs:K's. The temperature eigenvalue at N = 8 (exact
/// -zeta0/2 for a cooling state of the operator) is 600 times closer around hcs:6 than around
/// sonine1 at alpha = 0.8 (8.9e-7 against 5.6e-4, `spectrum --blocks 0 --basis 8`).
#[test]
fn reference_part_belongs_to_the_reference_used() {
    use sonine::collision::gauss::GaussEngine;
    use sonine::transport::{transport, Quantities};
    let rep = transport_report(&request(3, 0.7, "hcs:4", None), &|| {}).unwrap();
    let row = &rep.rows[0];
    assert_eq!(row.reference, "hcs:4");
    for q in [Quantity::Kappa, Quantity::Mu, Quantity::Eta] {
        let part = &row.reference_part.as_ref().unwrap()[&q];
        let names: Vec<&str> = part.values.iter().map(|v| v.reference.as_str()).collect();
        assert_eq!(names, ["hcs:3", "hcs:5"], "{q}");
        assert!(part.values.iter().all(|v| v.role == Role::Neighbour));
        let x0 = part.value.unwrap();
        let mut worst: f64 = 0.0;
        for k in [3, 5] {
            let s = sonine::hcs::reference_state(&ReferenceSpec::Hcs { terms: k }, 3, 0.7).unwrap();
            let t = transport(
                &s,
                part.basis,
                part.theta,
                &Quantities::only(q),
                None,
                &GaussEngine::default(),
            )
            .unwrap();
            let x = t.raw.coefficient(q).unwrap().value().unwrap();
            worst = worst.max((x - x0).abs());
        }
        let b = part.bound.unwrap();
        assert!(
            (b - worst).abs() <= 1e-12 * (1.0 + worst),
            "{q}: {b} vs {worst}"
        );
        let c = row.coefficient(q).unwrap();
        let u = c.uncertainty.as_ref().unwrap();
        assert_eq!(u.reference.unwrap().get(), b);
        assert_eq!(c.error, u.total());
        assert!(u.complete(), "{:?}", u.missing);
    }
    // sonine1 at strong dissipation: its part includes the distance from the best reference
    let s1 = transport_report(&request(3, 0.8, "sonine1", None), &|| {}).unwrap();
    let h = transport_report(&request(3, 0.8, "hcs:6", None), &|| {}).unwrap();
    let part = |r: &sonine::report::TransportReport| r.rows[0].kappa_star_ref_err;
    if let (Some(a), Some(b)) = (part(&s1), part(&h)) {
        assert!(a > b, "sonine1 {a} vs hcs:4 {b}");
    }
    let t1 = s1.rows[0].temperature_eigenvalue.as_ref().unwrap();
    let th = h.rows[0].temperature_eigenvalue.as_ref().unwrap();
    assert!(t1.distance > 5e-4 && th.distance < 1e-6, "{t1:?} {th:?}");
    assert!(!th.flagged, "{th:?}");
}

/// Issue 25, bad input: a requested hcs:K with no Newton solution is a one-line error naming K,
/// not a silent fallback (d = 3, alpha = 0.1 has none at K = 6).
#[test]
fn unbuildable_reference_is_a_one_line_error() {
    let e = transport_report(&request(3, 0.1, "hcs:6", None), &|| {}).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("hcs:6") && !m.contains('\n'), "{m}");
    assert_one_line_error(
        SONINE,
        &[
            "transport",
            "--dim",
            "3",
            "--alpha",
            "0.1",
            "--reference",
            "hcs:6",
            "--quiet",
        ],
    );
    assert!("best".parse::<ReferenceChoice>().is_ok());
    assert!("hcs:x".parse::<ReferenceChoice>().is_err());
}

/// Issue 25, item 2: every coefficient the report gives carries a total bar equal to its parts'
/// combination, and the flat `*_star_err` fields are that total (not the truncation bar alone).
#[test]
fn every_reported_value_carries_its_total() {
    let rep = transport_report(&request(2, 0.8, "best", None), &|| {}).unwrap();
    let row = &rep.rows[0];
    for (q, flat, err) in [
        (Quantity::Kappa, row.kappa_star, row.kappa_star_err),
        (Quantity::Mu, row.mu_star, row.mu_star_err),
        (Quantity::Eta, row.eta_star, row.eta_star_err),
    ] {
        let c = row.coefficient(q).unwrap();
        let m = c.measured().unwrap();
        assert_eq!(flat, Some(m.value));
        assert_eq!(err, Some(m.total));
        let u = &m.parts;
        let tr = u.truncation.unwrap().get();
        assert!(m.total >= tr + u.reference.unwrap().get(), "{q}");
        assert_eq!(
            row.verdict[&q].error,
            Some(tr),
            "{q}: the verdict keeps the truncation bar"
        );
    }
}

/// Every `*_star` number of a transport and a profile JSON (outside the closed forms) comes with
/// its `*_star_err`, and for transport that bar is the reported total (not the truncation bar).
#[test]
fn no_coefficient_without_its_total_in_the_outputs() {
    fn walk(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
        if let Some(m) = v.as_object() {
            for (k, x) in m {
                if k == "approximations" {
                    continue;
                }
                if k.ends_with("_star") && x.is_number() {
                    let e = m.get(&format!("{k}_err"));
                    if !e.is_some_and(|e| e.is_number()) {
                        out.push(format!("{path}.{k}"));
                    }
                }
                walk(x, &format!("{path}.{k}"), out);
            }
        } else if let Some(a) = v.as_array() {
            for (i, x) in a.iter().enumerate() {
                walk(x, &format!("{path}[{i}]"), out);
            }
        }
    }
    let t: serde_json::Value = serde_json::from_str(&sonine_ok(
        &[
            "transport",
            "--dim",
            "2",
            "--alpha",
            "0.8",
            "--json",
            "--quiet",
        ],
        &[],
    ))
    .unwrap();
    let p: serde_json::Value = serde_json::from_str(&sonine_ok(
        &[
            "profile", "--dim", "2", "--alpha", "0.9", "--json", "--points", "3",
        ],
        &[],
    ))
    .unwrap();
    let mut bad = Vec::new();
    walk(&t, "transport", &mut bad);
    walk(&p, "profile", &mut bad);
    assert!(bad.is_empty(), "{bad:?}");
    for q in ["kappa", "mu", "eta"] {
        assert_eq!(
            t[0][format!("{q}_star_err")],
            t[0]["coefficients"][q]["error"]
        );
    }
    // the profile's bars are the totals of the report around the same reference
    let mut r = request(2, 0.9, "best", None);
    r.quantities = sonine::transport::Quantities {
        kappa: true,
        mu: true,
        eta: false,
    };
    let rep = transport_report(&r, &|| {}).unwrap();
    let k = rep.rows[0].coefficient(Quantity::Kappa).unwrap();
    assert_eq!(p["kappa_star_err"].as_f64(), k.error);
}

/// Issue 25, item 4: the rounding floor of mu* is absolute (mu* is a difference of O(kappa*)
/// terms). In the elastic limit mu* = 0, so a relative floor was 0; now the floor is the solves'
/// condition number x 1.2e-14 x the larger term, and it binds: it exceeds the truncation bar
/// (2.9e-14 at d = 2), the reason says so, and the total carries it.
#[test]
fn absolute_rounding_floor_binds_for_mu_at_alpha_one() {
    let rep = transport_report(&request(2, 1.0, "sonine1", None), &|| {}).unwrap();
    let row = &rep.rows[0];
    let v = &row.verdict[&Quantity::Mu];
    let (x, tr, rnd) = (v.value.unwrap(), v.error.unwrap(), v.rounding.unwrap());
    assert!(x.abs() < 1e-12, "{v:?}");
    assert!(rnd > tr && rnd > 1e-14, "{v:?}");
    assert!(v.reason.contains("rounding floor"), "{}", v.reason);
    let c = row.coefficient(Quantity::Mu).unwrap();
    let u = c.uncertainty.as_ref().unwrap();
    assert_eq!(u.rounding.unwrap().get(), rnd);
    assert!(c.error.unwrap() >= tr + rnd);
    assert!(c.measured().unwrap().contains(0.0));
}

/// The request refuses a climb basis outside 2..=48 itself (the study would clamp it silently).
#[test]
fn request_refuses_an_unsupported_climb_basis() {
    let mut r = request(3, 0.8, "best", None);
    r.basis = Basis::Auto(sonine::convergence::AutoOptions {
        climb_basis: Some(49),
        ..Default::default()
    });
    let e = r.validate().unwrap_err().to_string();
    assert!(e.contains("--auto-climb-basis") && e.contains("48"), "{e}");
}

/// mu*'s rounding floor is absolute (docs/verdicts.md, "Rounding"): mu* is a difference of two
/// O(kappa*) terms, so its rounding error is set by the terms, not by |mu*|. At a hand-chosen
/// large basis (d = 3, alpha = 0.95, N = 40, theta = 1, around sonine1; mu* = 0.057) the
/// truncation bar of the end window has fallen below the floor, so the floor binds: the verdict
/// says so, the floor is the solve's condition number x ROUNDING_PER_CONDITION x the larger term
/// (read from the raw evaluation of the same operator, an independent call), and that is more
/// than five times what a floor relative to |mu*| would give.
#[test]
fn absolute_rounding_floor_binds_for_mu_at_a_large_basis() {
    use sonine::model::reference::ReferenceState;
    use sonine::transport::{raw, Quantities};
    use sonine::verdict::ROUNDING_PER_CONDITION;
    let (d, alpha, n, theta) = (3, 0.95, 40, 1.0);
    // the reference part is not what this test is about (and costs more assemblies)
    let mut req = request(d, alpha, "sonine1", Some((n, theta)));
    req.reference_part = false;
    let rep = transport_report(&req, &|| {}).unwrap();
    let v = &rep.rows[0].verdict[&Quantity::Mu];
    let (x, tr, rnd) = (v.value.unwrap(), v.error.unwrap(), v.rounding.unwrap());
    assert!(
        rnd > tr,
        "floor {rnd} does not bind over the truncation bar {tr}"
    );
    assert!(v.reason.contains("rounding floor"), "{}", v.reason);
    let refs = ReferenceState::first_sonine(d, alpha).unwrap();
    let ev = raw(
        &refs,
        n,
        theta,
        &Quantities::ALL,
        None,
        &sonine::collision::gauss::GaussEngine::default(),
    )
    .unwrap();
    let cond = ev.diagnostics.solve_condition_l1.unwrap();
    let terms = ev.mu_terms.unwrap();
    let floor = cond * ROUNDING_PER_CONDITION * terms;
    assert!(
        (rnd - floor).abs() <= 1e-9 * floor,
        "floor {rnd} against cond {cond:.3e} x {ROUNDING_PER_CONDITION:e} x terms {terms}"
    );
    let relative = cond * ROUNDING_PER_CONDITION * x.abs();
    assert!(
        rnd > 5.0 * relative,
        "floor {rnd}, relative floor {relative}"
    );
    let c = rep.rows[0].coefficient(Quantity::Mu).unwrap();
    assert!(c.error.unwrap() >= rnd);
}
