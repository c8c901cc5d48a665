//! Convergence studies and `--basis auto` (issue 5; docs/theory.md section 8).

use sonine::collision::gauss::GaussEngine;
use sonine::convergence::{auto, study, AutoOptions, Quantity, StudyRequest};
use sonine::model::reference::ReferenceState;
use sonine::transport::Quantities;

fn run(d: usize, alpha: f64, basis: (usize, usize), thetas: &[f64]) -> sonine::convergence::Study {
    let req = StudyRequest {
        reference: ReferenceState::first_sonine(d, alpha).unwrap(),
        quantities: Quantities::ALL,
        basis,
        thetas: thetas.to_vec(),
        time_budget_s: None,
    };
    study(&req, &GaussEngine::default(), &|| {}).unwrap()
}

#[test]
fn d3_alpha09_kappa_eta_converged() {
    let st = run(3, 0.9, (2, 16), &[1.0]);
    for q in [Quantity::Kappa, Quantity::Eta] {
        let v = st.verdict(q).unwrap();
        assert_eq!(v.status, "converged", "{v:?}");
        assert!(v.error.unwrap() < 1e-5 * v.value.unwrap());
    }
    assert_eq!(st.rows.len(), 15);
}

/// d = 2, alpha = 0.3, theta = 1: spurious eigenvalues cross the bound near N = 6-8; no verdict
/// may be `converged`, and no estimate may use an N at or past the detected breakdown.
#[test]
fn d2_alpha03_theta1_not_converged() {
    let st = run(2, 0.3, (2, 16), &[1.0]);
    for v in &st.verdicts {
        assert_ne!(v.status, "converged", "{v:?}");
        if let (Some(w), Some(b)) = (v.window, v.breakdown_at) {
            assert!(w[1] < b, "{v:?}");
        }
    }
    let k = st.verdict(Quantity::Kappa).unwrap();
    assert!(k.breakdown_at.is_some(), "{k:?}");
}

/// The elastic converged values of docs/theory.md section 8 are recovered by the automatic study
/// within its own error bars (plus half a unit in the last printed digit of the reference),
/// and those error bars are below 1e-6.
#[test]
fn auto_recovers_elastic_values() {
    let opts = AutoOptions {
        max_basis: 20,
        thetas: vec![1.0],
        time_budget_s: 60.0,
    };
    for &(d, k, kd, e, ed) in &[
        (3, 1.0252182, 5e-8, 1.0160339, 5e-8),
        (2, 1.029724, 5e-7, 1.021971, 5e-7),
    ] {
        let chi = ReferenceState::first_sonine(d, 1.0).unwrap();
        let st = auto(&chi, &Quantities::ALL, &opts, &GaussEngine::default()).unwrap();
        for (q, want, digits) in [(Quantity::Kappa, k, kd), (Quantity::Eta, e, ed)] {
            let v = st.verdict(q).unwrap();
            let (x, err) = (v.value.unwrap(), v.error.unwrap());
            assert!(err < 1e-6, "d={d} {q:?}: error bar {err}");
            assert!(
                (x - want).abs() <= err + digits,
                "d={d} {q:?}: {x} +- {err} vs {want}"
            );
            assert_eq!(v.status, "converged");
        }
        let mu = st.verdict(Quantity::Mu).unwrap();
        assert!(mu.value.unwrap().abs() <= mu.error.unwrap() + 1e-12);
    }
}

#[test]
fn bad_requests() {
    let chi = ReferenceState::first_sonine(3, 0.9).unwrap();
    let mut req = StudyRequest {
        reference: chi,
        quantities: Quantities::ALL,
        basis: (5, 2),
        thetas: vec![1.0],
        time_budget_s: None,
    };
    assert!(study(&req, &GaussEngine::default(), &|| {}).is_err());
    req.basis = (2, 99);
    assert!(study(&req, &GaussEngine::default(), &|| {}).is_err());
    req.basis = (2, 4);
    req.thetas = vec![];
    assert!(study(&req, &GaussEngine::default(), &|| {}).is_err());
    req.thetas = vec![f64::NAN];
    assert!(study(&req, &GaussEngine::default(), &|| {}).is_err());
}
