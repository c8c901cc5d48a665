//! Transport coefficients from the full operator (docs/theory.md sections 6-8).
//!
//! Kind of test: independent anchors where they exist (the exact elastic fractions and converged
//! elastic values of the project brief, physics.md section 8; mu* = 0 at alpha = 1; the plateau
//! bound; curves reaching their plateau), verdict behaviour (no value for oscillating sequences,
//! no plateau, too few basis sizes), and labelled regression values: the raw d = 3,
//! alpha = 0.5, N = 13 kappa* = 0.827, the d = 2, alpha = 0.3, N = 8 eta* = 0.971 and the
//! d = 3, alpha = 0.8 kappa* = 1.196865849 of a study up to N = 24 are this code's own output.

use sonine::collision::gauss::GaussEngine;
use sonine::collision::montecarlo::MonteCarloEngine;
use sonine::collision::CollisionEngine;
use sonine::model::reference::ReferenceState;
use sonine::transport::{
    raw, transport, transport_batches, Coefficient, Evaluation, Quantities, Quantity, Status,
};

/// The raw Galerkin values at N (no verdict).
fn run(d: usize, alpha: f64, n: usize, theta: f64, q: Quantities) -> Evaluation {
    let chi = ReferenceState::first_sonine(d, alpha).unwrap();
    raw(&chi, n, theta, &q, None, &GaussEngine::default()).unwrap()
}

const KAPPA: Quantities = Quantities {
    kappa: true,
    mu: false,
    eta: false,
};
const ETA: Quantities = Quantities {
    kappa: false,
    mu: false,
    eta: true,
};

fn val(c: &Option<Coefficient>) -> f64 {
    c.as_ref().unwrap().value().unwrap()
}

/// Exact Galerkin elastic values at small N (docs/theory.md section 8): rational numbers.
#[test]
fn elastic_ratios_at_small_n() {
    let cases: &[(usize, Quantities, usize, f64)] = &[
        (3, KAPPA, 2, 1.0),
        (3, KAPPA, 3, 45.0 / 44.0),
        (3, ETA, 2, 205.0 / 202.0),
        (2, KAPPA, 3, 39.0 / 38.0),
        (2, ETA, 2, 51.0 / 50.0),
        (3, ETA, 1, 1.0),
        (2, ETA, 1, 1.0),
    ];
    for &(d, q, n, want) in cases {
        let t = run(d, 1.0, n, 1.0, q);
        let got = if q.kappa { val(&t.kappa) } else { val(&t.eta) };
        assert!((got - want).abs() < 1e-12, "d={d} N={n}: {got} vs {want}");
    }
}

/// Converged elastic values (docs/theory.md section 8) at the largest supported basis.
#[test]
fn elastic_converged_values_at_max_basis() {
    // d = 2 at the limit N = 48; d = 3 at N = 32 (its N = 48 assembly takes minutes)
    for &(d, n, k, e) in &[
        (3, 32, 1.0252182, 1.0160339),
        (2, sonine::model::basis::MAX_BASIS, 1.029724, 1.021971),
    ] {
        let t = run(d, 1.0, n, 1.0, Quantities::ALL);
        let (kk, ee) = (val(&t.kappa), val(&t.eta));
        assert!((kk - k).abs() < 1e-6, "d={d}: kappa* {kk} vs {k}");
        assert!((ee - e).abs() < 1e-6, "d={d}: eta* {ee} vs {e}");
        assert!(val(&t.mu).abs() < 1e-12, "d={d}: mu* = {}", val(&t.mu));
    }
}

#[test]
fn mu_vanishes_at_alpha_one() {
    for d in [2, 3] {
        for n in [2, 5, 9] {
            let t = run(d, 1.0, n, 1.0, Quantities::ALL);
            assert!(val(&t.mu).abs() < 1e-12, "d={d} N={n}: {}", val(&t.mu));
        }
    }
}

/// mu* ~ (1 - alpha) near the elastic limit without loss of digits.
#[test]
fn mu_linear_near_elastic_limit() {
    let q = Quantities {
        kappa: false,
        mu: true,
        eta: false,
    };
    for d in [2, 3] {
        let m6 = val(&run(d, 1.0 - 1e-6, 8, 1.0, q).mu) / 1e-6;
        let m4 = val(&run(d, 1.0 - 1e-4, 8, 1.0, q).mu) / 1e-4;
        assert!(((m6 - m4) / m4).abs() < 1e-3, "d={d}: {m6} vs {m4}");
        assert!(m4 > 0.0);
    }
}

/// d = 2, alpha = 0.3, theta = 1, N = 8: a spurious l = 1 eigenvalue crosses the bound
/// (docs/theory.md section 8), so kappa and mu must come back as NoPlateau.
#[test]
fn no_plateau_is_reported() {
    let t = run(2, 0.3, 8, 1.0, Quantities::ALL);
    for c in [&t.kappa, &t.mu] {
        match c.as_ref().unwrap() {
            Coefficient::NoPlateau {
                l,
                eigenvalue,
                bound,
                reason,
            } => {
                assert_eq!(*l, 1);
                assert!(eigenvalue[0] >= *bound);
                assert!(reason.contains("no hydrodynamic plateau"));
            }
            other => panic!("expected NoPlateau, got {other:?}"),
        }
    }
    assert!(t.margins.kappa.unwrap() <= 0.0);
}

/// The Green-Kubo curves start at 0 and approach the plateau value.
#[test]
fn curves_approach_plateau() {
    let chi = ReferenceState::first_sonine(3, 0.8).unwrap();
    let s: Vec<f64> = (0..200).map(|i| i as f64 * 0.5).collect();
    let t = raw(
        &chi,
        8,
        1.0,
        &Quantities::ALL,
        Some(&s),
        &GaussEngine::default(),
    )
    .unwrap();
    let c = t.curves.as_ref().unwrap();
    for (curve, plateau) in [(&c.kappa, &t.kappa), (&c.mu, &t.mu), (&c.eta, &t.eta)] {
        let v = curve.as_ref().unwrap();
        let p = val(plateau);
        assert!(v[0].abs() < 1e-14);
        assert!(
            (v[v.len() - 1] - p).abs() < 1e-8 * p.abs().max(1.0),
            "{} vs {p}",
            v[v.len() - 1]
        );
        assert!(
            (v[2] - p).abs() > 1e-3,
            "curve should not start at the plateau"
        );
    }
}

/// Only the blocks the requested quantities need are assembled.
#[test]
fn quantities_select_blocks() {
    assert_eq!(Quantities::parse("eta").unwrap().blocks(), vec![2]);
    assert_eq!(Quantities::parse("kappa,mu").unwrap().blocks(), vec![1]);
    assert_eq!(Quantities::parse("kappa,eta").unwrap().blocks(), vec![1, 2]);
    assert!(Quantities::parse("zeta").is_err());
    assert!(Quantities::parse("").is_err());
    let t = run(3, 0.8, 4, 1.0, ETA);
    assert!(t.kappa.is_none() && t.mu.is_none() && t.eta.is_some());
}

/// An alpha sweep long enough to be tabulated in beta gives the per-alpha results.
#[test]
fn tabulated_sweep_matches_direct() {
    let alphas: Vec<f64> = (0..30).map(|i| 0.42 + 0.02 * i as f64).collect();
    let refs: Vec<ReferenceState> = alphas
        .iter()
        .map(|&a| ReferenceState::first_sonine(3, a).unwrap())
        .collect();
    let swept = sonine::transport::sweep(
        &refs,
        6,
        1.0,
        &Quantities::ALL,
        None,
        &GaussEngine::default(),
    )
    .unwrap();
    for (r, s) in refs.iter().zip(&swept).step_by(7) {
        let d = transport(r, 6, 1.0, &Quantities::ALL, None, &GaussEngine::default()).unwrap();
        // the verdicts come from exact truncations on both routes: same statuses and windows
        for (v, w) in s.verdicts.iter().zip(&d.verdicts) {
            assert_eq!(
                (v.status, v.window),
                (w.status, w.window),
                "alpha={}",
                r.alpha
            );
            if let (Some(x), Some(y)) = (v.value, w.value) {
                assert!((x - y).abs() < 1e-10 * y.abs().max(1.0));
            }
        }
        let (s, d) = (&s.raw, &d.raw);
        for (x, y) in [(&s.kappa, &d.kappa), (&s.mu, &d.mu), (&s.eta, &d.eta)] {
            let (x, y) = (
                x.as_ref().unwrap().value().unwrap(),
                y.as_ref().unwrap().value().unwrap(),
            );
            assert!(
                (x - y).abs() < 1e-10 * y.abs().max(1.0),
                "alpha={}: {x} vs {y}",
                r.alpha
            );
        }
    }
}

/// At a fixed N every requested quantity gets a verdict from the sub-blocks N-1, N-2: d = 3,
/// alpha = 0.8, N = 12 converges (the value is the raw N = 12 value, the error bar contains the
/// converged 1.196865849 of a study up to N = 24 and is below 1e-5 relative).
#[test]
fn fixed_n_carries_verdicts() {
    let chi = ReferenceState::first_sonine(3, 0.8).unwrap();
    let t = transport(
        &chi,
        12,
        1.0,
        &Quantities::ALL,
        None,
        &GaussEngine::default(),
    )
    .unwrap();
    assert_eq!(t.verdicts.len(), 3);
    let k = t.verdict(Quantity::Kappa).unwrap();
    assert_eq!(k.status, Status::Converged, "{k:?}");
    assert_eq!(k.value, t.raw.kappa.as_ref().unwrap().value());
    assert_eq!(k.window, Some([9, 12]));
    assert!(k.error.unwrap() < 1e-5 * k.value.unwrap());
    assert!(k.contains(1.196865849), "{k:?}");
}

/// d = 3, alpha = 0.5, theta = 1: the raw N = 13 values (kappa* = 0.827, mu* = -0.514) are off
/// by a factor; the oscillation over N = 7..13 leaves no value, and the raw values stay in the
/// verdicts (`galerkin`).
#[test]
fn fixed_n_rejects_oscillating_values() {
    let chi = ReferenceState::first_sonine(3, 0.5).unwrap();
    let t = transport(
        &chi,
        13,
        1.0,
        &Quantities::ALL,
        None,
        &GaussEngine::default(),
    )
    .unwrap();
    let raw_k = t.raw.kappa.as_ref().unwrap().value().unwrap();
    assert!((raw_k - 0.827).abs() < 1e-3, "{raw_k}");
    for q in [Quantity::Kappa, Quantity::Mu] {
        let v = t.verdict(q).unwrap();
        assert_eq!(v.status, Status::BrokenDown, "{v:?}");
        assert!(v.value.is_none() && v.error.is_none());
    }
    // the verdicts withhold the coefficients but keep the raw Galerkin value at N
    for v in &t.verdicts {
        assert_eq!(
            v.galerkin,
            t.raw.coefficient(v.quantity).unwrap().value(),
            "{v:?}"
        );
    }
}

/// d = 2, alpha = 0.3, N = 8: kappa and mu have no plateau (the eigenvalue is named), and eta*
/// (raw 0.971 against about 1.24) is not given a value.
#[test]
fn fixed_n_no_plateau_and_broken_eta() {
    let chi = ReferenceState::first_sonine(2, 0.3).unwrap();
    let t = transport(
        &chi,
        8,
        1.0,
        &Quantities::ALL,
        None,
        &GaussEngine::default(),
    )
    .unwrap();
    let k = t.verdict(Quantity::Kappa).unwrap();
    assert_eq!(k.status, Status::NoPlateau);
    assert!(k.reason.contains("no hydrodynamic plateau"), "{}", k.reason);
    let e = t.verdict(Quantity::Eta).unwrap();
    assert!((t.raw.eta.as_ref().unwrap().value().unwrap() - 0.971).abs() < 1e-3);
    assert_eq!(e.status, Status::BrokenDown, "{e:?}");
}

/// Fewer than three basis sizes have nothing to estimate an error bar from: no value, status
/// `unconverged`.
#[test]
fn smallest_basis_has_no_error_estimate() {
    let chi = ReferenceState::first_sonine(3, 0.9).unwrap();
    let t = transport(
        &chi,
        2,
        1.0,
        &Quantities::ALL,
        None,
        &GaussEngine::default(),
    )
    .unwrap();
    let k = t.verdict(Quantity::Kappa).unwrap();
    assert_eq!((k.status, k.value), (Status::Unconverged, None));
    // eta has N = 1 below it: two values, still too few for an error bar (three are needed)
    let e = t.verdict(Quantity::Eta).unwrap();
    assert_eq!((e.status, e.value), (Status::Unconverged, None));
    // the raw Galerkin values at N are kept in the verdicts
    assert_eq!(k.galerkin, t.raw.kappa.as_ref().unwrap().value());
    assert_eq!(e.galerkin, t.raw.eta.as_ref().unwrap().value());
}

/// Statistical engines are refused where their errors would be lost (fixed-N verdicts over
/// shared samples, beta tabulation); the batch route accepts only them and returns
/// `statistical` verdicts carrying the batch standard errors.
#[test]
fn statistical_engines_only_through_batches() {
    let chi = ReferenceState::first_sonine(3, 0.8).unwrap();
    let mc = MonteCarloEngine {
        samples: 1000,
        seed: 1,
        interaction: Default::default(),
    };
    let q = Quantities::parse("eta").unwrap();
    let e = transport(&chi, 4, 1.0, &q, None, &mc).unwrap_err();
    assert!(e.to_string().contains("statistical"), "{e}");
    let refs = vec![chi.clone(); 40];
    let e = sonine::transport::sweep(&refs, 4, 1.0, &q, None, &mc).unwrap_err();
    assert!(e.to_string().contains("statistical"), "{e}");
    let gauss = |_: usize| -> Box<dyn CollisionEngine> { Box::new(GaussEngine::default()) };
    assert!(transport_batches(&chi, 4, 1.0, &q, 4, &gauss).is_err());
    let make = |b: usize| -> Box<dyn CollisionEngine> {
        Box::new(MonteCarloEngine {
            samples: 20_000,
            seed: 7 + b as u64,
            interaction: Default::default(),
        })
    };
    let est = transport_batches(&chi, 4, 1.0, &q, 4, &make).unwrap();
    let v = est.verdict(Quantity::Eta).unwrap();
    assert_eq!(v.status, Status::Statistical);
    assert_eq!(
        (v.value, v.error),
        (est.eta.map(|x| x.0), est.eta.map(|x| x.1))
    );
    assert!(v.error.unwrap() > 0.0);
}
