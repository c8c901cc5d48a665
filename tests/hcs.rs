//! Self-consistent HCS (docs/theory.md section 2).

use sonine::hcs;
use sonine::model::reference::ReferenceState;

#[test]
fn k2_linearised_reproduces_first_sonine() {
    for d in [2, 3] {
        for &alpha in &[0.95, 0.8, 0.6, 0.4, 0.2] {
            let (a2, z) = hcs::linearized_first_sonine(d, alpha).unwrap();
            let a2s = sonine::model::reference::a2_first_sonine(d, alpha).unwrap();
            let zs = sonine::model::reference::zeta0_first_sonine(d, alpha).unwrap();
            assert!(
                (a2 - a2s).abs() < 1e-10,
                "d={d} alpha={alpha}: a2 {a2} vs {a2s}"
            );
            assert!(
                (z - zs).abs() < 1e-10,
                "d={d} alpha={alpha}: zeta0 {z} vs {zs}"
            );
        }
    }
}

#[test]
fn k6_check_values_d3() {
    for &(alpha, a2, a3) in &[(0.9, -0.01579, -0.00423), (0.8, -0.01431, -0.00531)] {
        let s = hcs::solve(3, alpha, 6, 1.0).unwrap();
        assert!((s.a[0] - a2).abs() < 2e-5, "alpha={alpha}: a2 {}", s.a[0]);
        assert!((s.a[1] - a3).abs() < 2e-5, "alpha={alpha}: a3 {}", s.a[1]);
        assert!(s.residual < 1e-12, "residual {}", s.residual);
    }
}

#[test]
fn elastic_limit_is_maxwellian() {
    for d in [2, 3] {
        let s = hcs::solve(d, 1.0, 8, 1.0).unwrap();
        assert!(s.a.iter().all(|a| a.abs() < 1e-13), "{:?}", s.a);
        assert!(s.zeta0.abs() < 1e-13);
    }
}

#[test]
fn verdicts() {
    assert_eq!(
        hcs::study(3, 0.9, 8, 1.0).unwrap().verdict.status,
        hcs::HcsStatus::Settled
    );
    assert_eq!(
        hcs::study(3, 0.3, 8, 1.0).unwrap().verdict.status,
        hcs::HcsStatus::NotSettled
    );
    let json = serde_json::to_string(&hcs::HcsStatus::NotSettled).unwrap();
    assert_eq!(json, r#""not_settled""#);
}

/// With theta != 1 the same state is represented in a wider Gaussian: zeta0 agrees with theta = 1.
#[test]
fn theta_scaled_expansion_agrees() {
    let a = hcs::solve(3, 0.9, 8, 1.0).unwrap();
    let b = hcs::solve(3, 0.9, 10, 1.2).unwrap();
    assert!(
        (a.zeta0 - b.zeta0).abs() < 1e-5,
        "{} vs {}",
        a.zeta0,
        b.zeta0
    );
}

/// The self-consistent reference brings the temperature mode much closer to -zeta0/2.
#[test]
fn hcs_reference_improves_temperature_mode() {
    use sonine::collision::{assemble, gauss::GaussEngine, AssemblyRequest};
    let dev = |r: ReferenceState| {
        let req = AssemblyRequest {
            d: 3,
            alpha: 0.9,
            reference: r,
            blocks: vec![0],
            basis: 10,
            theta: 1.0,
        };
        let a = assemble(&req, &GaussEngine::default()).unwrap();
        let ev = sonine::spectrum::eigenvalues(&a.blocks[0].lambda).unwrap();
        sonine::spectrum::hydrodynamic_modes(0, &ev, a.zeta0)[1].deviation
    };
    let d_hcs = dev(hcs::self_consistent_reference(3, 0.9, 6, 1.0).unwrap());
    let d_s1 = dev(ReferenceState::first_sonine(3, 0.9).unwrap());
    assert!(d_hcs < 5e-5, "hcs:6 deviation {d_hcs}");
    assert!(d_s1 > 1e-4, "first Sonine deviation {d_s1}");
}

#[test]
fn bad_input() {
    assert!(hcs::solve(3, 0.9, 1, 1.0).is_err());
    assert!(hcs::solve(3, 0.9, 100, 1.0).is_err());
    assert!(hcs::solve(4, 0.9, 4, 1.0).is_err());
    assert!(hcs::solve(3, 1.5, 4, 1.0).is_err());
    assert!(hcs::solve(3, f64::NAN, 4, 1.0).is_err());
}
