//! Convergence studies and `--basis auto` (docs/theory.md section 8).
//!
//! Kind of test: independent anchors where they exist (the elastic Chapman-Enskog values of the
//! physics notes, section 8, in `auto_recovers_elastic_values`; the theta = 1 breakdown at
//! d = 2, alpha = 0.3 that the notes measured, in `d2_alpha03_theta1_not_converged`), behaviour
//! (bad requests refused, statistical engines refused, a deterministic budget), and one labelled
//! regression pin (`d3_alpha09_kappa_eta_converged`: values of an earlier study by this code).

use sonine::collision::gauss::GaussEngine;
use sonine::collision::montecarlo::MonteCarloEngine;
use sonine::convergence::{auto, study, AutoOptions, Quantity, Status, StudyRequest};
use sonine::model::reference::ReferenceState;
use sonine::transport::Quantities;

fn run(d: usize, alpha: f64, basis: (usize, usize), thetas: &[f64]) -> sonine::convergence::Study {
    let req = StudyRequest {
        reference: ReferenceState::first_sonine(d, alpha).unwrap(),
        quantities: Quantities::ALL,
        basis,
        thetas: thetas.to_vec(),
    };
    study(&req, &GaussEngine::default(), &|| {}).unwrap()
}

/// Regression pin, not an independent anchor: d = 3, alpha = 0.9 converges at theta = 1, to the
/// values an earlier study by this code found (N up to 24, theta 1 and 2): kappa* = 1.097409354
/// +- 3.6e-9, eta* = 1.052448104 +- 7.3e-11 (so the two must agree within the sum of both error
/// bars plus half a unit of the last digit quoted).
#[test]
fn d3_alpha09_kappa_eta_converged() {
    let st = run(3, 0.9, (2, 16), &[1.0]);
    for (q, want, want_err) in [
        (Quantity::Kappa, 1.097409354, 3.6e-9),
        (Quantity::Eta, 1.052448104, 7.3e-11),
    ] {
        let v = st.verdict(q).unwrap();
        assert_eq!(v.status, Status::Converged, "{v:?}");
        let (x, e) = (v.value.unwrap(), v.error.unwrap());
        assert!(e < 1e-5 * x);
        assert!(
            (x - want).abs() <= e + want_err + 5e-10,
            "{q:?}: {x} +- {e} vs {want}"
        );
    }
    assert_eq!(st.rows.len(), 15);
}

/// d = 2, alpha = 0.3, theta = 1: spurious eigenvalues cross the bound near N = 6-8; no verdict
/// may be `converged`, and no estimate may use an N at or past the detected breakdown.
#[test]
fn d2_alpha03_theta1_not_converged() {
    let st = run(2, 0.3, (2, 16), &[1.0]);
    for v in &st.verdicts {
        assert_ne!(v.status, Status::Converged, "{v:?}");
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
        first_basis: 20,
        max_basis: 20,
        thetas: vec![1.0],
        climb: vec![],
        climb_basis: None,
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
            assert_eq!(v.status, Status::Converged);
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

/// Studies refuse statistical engines (every N would share the same samples).
#[test]
fn studies_refuse_statistical_engines() {
    let mc = MonteCarloEngine {
        samples: 1000,
        seed: 1,
        interaction: Default::default(),
    };
    let req = StudyRequest {
        reference: ReferenceState::first_sonine(3, 0.9).unwrap(),
        quantities: Quantities::ALL,
        basis: (2, 4),
        thetas: vec![1.0],
    };
    let e = study(&req, &mc, &|| {}).unwrap_err();
    assert!(e.to_string().contains("statistical"), "{e}");
    let e = auto(
        &req.reference,
        &Quantities::ALL,
        &AutoOptions::default(),
        &mc,
    )
    .unwrap_err();
    assert!(e.to_string().contains("statistical"), "{e}");
}

/// The automatic study is deterministic and adaptive: at d = 3, alpha = 0.8 every quantity
/// converges in the first stage (theta = 1, N <= 12); at alpha = 0.5 the oscillating theta = 1
/// and theta = 1.5 sequences are not extended, theta = 2 is (N <= 16; its changes shrink by
/// about 0.5 per step, too fast for a tail model), mu* stays asymptotic, so the study climbs to
/// theta = 3 once, which cuts no bar (the climb stops there); its error bars contain the
/// values of a study up to N = 24 over theta = 1..4 (its theta = 2 window N = 19..21, widened
/// to the later values: kappa* 1.619031 +- 5.7e-5, mu* 0.873980 +- 1.04e-4).
#[test]
fn auto_budget_is_adaptive_and_deterministic() {
    let g = GaussEngine::default();
    let o = AutoOptions::default();
    let chi = ReferenceState::first_sonine(3, 0.8).unwrap();
    let st = auto(&chi, &Quantities::ALL, &o, &g).unwrap();
    assert_eq!(
        (st.thetas.clone(), st.max_basis.clone()),
        (vec![1.0], vec![12])
    );
    assert!(st.verdicts.iter().all(|v| v.status == Status::Converged));
    let chi = ReferenceState::first_sonine(3, 0.5).unwrap();
    let a = auto(&chi, &Quantities::ALL, &o, &g).unwrap();
    let b = auto(&chi, &Quantities::ALL, &o, &g).unwrap();
    // the decisions are the same; the numbers agree to rounding (the Gauss engine's parallel
    // reduction may associate its sums differently from run to run)
    assert_eq!((&a.thetas, &a.max_basis), (&b.thetas, &b.max_basis));
    for (v, w) in a.verdicts.iter().zip(&b.verdicts) {
        assert_eq!((v.status, v.window, v.theta), (w.status, w.window, w.theta));
        let (x, y) = (v.value.unwrap(), w.value.unwrap());
        assert!((x - y).abs() <= 1e-12 * x.abs(), "{x} vs {y}");
    }
    assert_eq!(a.thetas, vec![1.0, 1.5, 2.0, 3.0]);
    assert_eq!(a.max_basis, vec![12, 12, 16, 16]);
    for (q, want, want_err) in [
        (Quantity::Kappa, 1.619031, 5.7e-5),
        (Quantity::Mu, 0.873980, 1.04e-4),
    ] {
        let v = a.verdict(q).unwrap();
        let (x, e) = (v.value.unwrap(), v.error.unwrap());
        assert!(
            (x - want).abs() <= e + want_err,
            "{q:?}: {x} +- {e} vs {want}"
        );
    }
}
