//! Stress: extreme alpha, both dimensions, wide basis scales, N up to 24 (tests/large_basis.rs
//! covers the limit N = 48).
//! Every case must give finite values with finite error bars or a breakdown verdict: no NaN,
//! no panic, no error (docs/theory.md section 8).
//!
//! Kind of test: behaviour under stress (finiteness and honest verdicts), not numbers: no value
//! here is compared with an anchor or with this code's earlier output.

use sonine::collision::gauss::GaussEngine;
use sonine::convergence::{study, Status, StudyRequest};
use sonine::model::reference::ReferenceState;
use sonine::transport::Quantities;

#[test]
fn extreme_parameters_give_values_or_breakdown() {
    let alphas = [1.0, 1.0 - 1e-9, 0.99, 0.5, 0.1, 1e-3];
    let mut summary = Vec::new();
    for d in [2usize, 3] {
        for &alpha in &alphas {
            let req = StudyRequest {
                reference: ReferenceState::first_sonine(d, alpha).unwrap(),
                quantities: Quantities::ALL,
                // N <= 24: a d = 3 study at the limit N = 48 takes minutes per theta
                basis: (2, 24),
                thetas: vec![1.0, 2.0, 4.0],
            };
            let st = study(&req, &GaussEngine::default(), &|| {})
                .unwrap_or_else(|e| panic!("d={d} alpha={alpha}: {e}"));
            for r in &st.rows {
                for v in [r.kappa, r.mu, r.eta].into_iter().flatten() {
                    assert!(
                        v.is_finite(),
                        "d={d} alpha={alpha} theta={} N={}: {v}",
                        r.theta,
                        r.n
                    );
                }
            }
            for v in &st.verdicts {
                match v.status {
                    Status::Converged | Status::Extrapolated | Status::Asymptotic => {
                        let (x, e) = (v.value.unwrap(), v.error.unwrap());
                        assert!(
                            x.is_finite() && e.is_finite() && e >= 0.0,
                            "d={d} alpha={alpha}: {v:?}"
                        );
                    }
                    Status::BrokenDown => {
                        assert!(v.value.is_none() && !v.reason.is_empty())
                    }
                    s => panic!("a study gives no status {s}"),
                }
                summary.push(format!(
                    "d={d} alpha={alpha:e} {}: {} {:?} +- {:?}",
                    v.quantity, v.status, v.value, v.error
                ));
            }
        }
    }
    // physically required outcomes
    let find = |s: &str| {
        summary
            .iter()
            .find(|x| x.starts_with(s))
            .cloned()
            .unwrap_or_default()
    };
    assert!(
        find("d=3 alpha=1e0 kappa").contains("converged"),
        "{}",
        find("d=3 alpha=1e0 kappa")
    );
    assert!(find("d=2 alpha=1e0 eta").contains("converged"));
    println!("{}", summary.join("\n"));
}
