//! Self-consistent HCS (docs/theory.md section 2) and its verdict in K (docs/verdicts.md).
//!
//! Kind of test: independent anchors. The closed forms (2.6)-(2.7) of the seed, the elastic
//! Maxwellian, the exact eigenvalue -zeta0/2 of the exact HCS, and the K = 6 check values of the
//! project brief (/work/shared/docs/physics.md section 2: d = 3, alpha = 0.9: a2 = -0.01579,
//! a3 = -0.00423; alpha = 0.8: a2 = -0.01431, a3 = -0.00531; "the K-sequence settles to 4 digits
//! for alpha >= 0.7 and does not settle for alpha <~ 0.6"), given there to 4 significant digits
//! independently of this code. The verdict tests check the verdict engine's error bars against
//! a much longer K-sequence (K = 16) of the same solver, a consistency check, not a pinned value.

use sonine::hcs::{self, HcsQuantity, HcsStudy};
use sonine::model::reference::ReferenceState;
use sonine::verdict::{Status, Verdict};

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

/// The brief's K = 6 check values (physics.md section 2), quoted to 4 significant digits: the
/// tolerance is half a unit in the last digit plus rounding.
#[test]
fn k6_check_values_d3() {
    for &(alpha, a2, a3) in &[(0.9, -0.01579, -0.00423), (0.8, -0.01431, -0.00531)] {
        let s = hcs::solve(3, alpha, 6, 1.0).unwrap();
        assert!((s.a[0] - a2).abs() < 5e-6, "alpha={alpha}: a2 {}", s.a[0]);
        assert!((s.a[1] - a3).abs() < 5e-6, "alpha={alpha}: a3 {}", s.a[1]);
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

fn verdict(st: &HcsStudy, q: HcsQuantity) -> &Verdict<HcsQuantity> {
    st.verdict
        .verdicts
        .iter()
        .find(|v| v.quantity == q)
        .unwrap_or_else(|| panic!("no verdict for {q}"))
}

const QUANTITIES: [HcsQuantity; 3] = [HcsQuantity::A(2), HcsQuantity::A(3), HcsQuantity::Zeta0];

/// The brief: the K-sequence settles for alpha >= 0.7 and does not for alpha <~ 0.6. Where it
/// settles (K <= 10), each error bar contains the K = 16 solution and the K = 6 check values lie
/// within the error bar plus their rounding.
#[test]
fn verdicts_follow_the_k_sequence() {
    for alpha in [0.7, 0.8, 0.9] {
        let st = hcs::study(3, alpha, 10, 1.0).unwrap();
        assert_eq!(st.verdict.status, Status::Converged, "{:?}", st.verdict);
        let far = hcs::solve(3, alpha, 16, 1.0).unwrap();
        for (q, x) in QUANTITIES.into_iter().zip([far.a[0], far.a[1], far.zeta0]) {
            let v = verdict(&st, q);
            assert!(v.contains(x), "alpha={alpha} {q}: {v:?} vs K = 16: {x}");
            assert_eq!(
                v.galerkin,
                Some(match q {
                    HcsQuantity::A(k) => st.solution.as_ref().unwrap().a[k - 2],
                    HcsQuantity::Zeta0 => st.solution.as_ref().unwrap().zeta0,
                })
            );
        }
    }
    let st = hcs::study(3, 0.9, 8, 1.0).unwrap();
    let a2 = verdict(&st, HcsQuantity::A(2));
    assert!((a2.value.unwrap() + 0.01579).abs() <= a2.error.unwrap() + 5e-6);
    for alpha in [0.3, 0.5] {
        let st = hcs::study(3, alpha, 10, 1.0).unwrap();
        assert_eq!(st.verdict.status, Status::BrokenDown, "{:?}", st.verdict);
    }
    let json = serde_json::to_value(&hcs::study(3, 0.3, 8, 1.0).unwrap().verdict).unwrap();
    assert_eq!(json["status"], "broken_down");
    assert_eq!(json["verdicts"][1]["quantity"], "a3");
}

/// `--terms 4`: the K = 2 row has no a3, which used to make the verdict say "a2, a3 or zeta0
/// vary by more than 5e-5 ... the Sonine expansion is breaking down" whatever the values. Now
/// a3 is judged on K = 3, 4 only (two values, too few for an error bar: `unconverged`), a2 on
/// K = 2..4 is still converging (`unconverged`, more terms needed), zeta0 gets its error bar,
/// and no reason claims a breakdown. One more term gives a3 an error bar.
#[test]
fn terms_4_verdict_tells_the_truth() {
    let st = hcs::study(3, 0.9, 4, 1.0).unwrap();
    let far = hcs::solve(3, 0.9, 16, 1.0).unwrap();
    let a3 = verdict(&st, HcsQuantity::A(3));
    assert_eq!(a3.status, Status::Unconverged, "{a3:?}");
    assert!(a3.reason.contains("K = 3..4"), "{}", a3.reason);
    let a2 = verdict(&st, HcsQuantity::A(2));
    assert_eq!(a2.status, Status::Unconverged, "{a2:?}");
    assert!(a2.reason.contains("still converging"), "{}", a2.reason);
    let z = verdict(&st, HcsQuantity::Zeta0);
    assert!(z.contains(far.zeta0), "{z:?}");
    assert_eq!(st.verdict.status, Status::Unconverged);
    for bad in ["does not settle", "breaking down", "vary by more"] {
        assert!(!st.verdict.reason.contains(bad), "{}", st.verdict.reason);
    }
    let st = hcs::study(3, 0.9, 5, 1.0).unwrap();
    let a3 = verdict(&st, HcsQuantity::A(3));
    assert!(a3.contains(far.a[1]), "{a3:?}");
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
