//! Kind: independent anchor. Gauss-Hermite, generalised Gauss-Laguerre and Gauss-Legendre
//! rules built in double-double arithmetic (about 32 digits) integrate exact moments to 1e-26,
//! and the engine's double-precision rules agree with them to 2n eps.
//!
//! The double-double arithmetic and rules are in `tests/common/double_double.rs`, the
//! extended-precision elements (and the route they take) in `tests/common/extended.rs`, the
//! comparison with the engine in `tests/common/extended_measure.rs`.

mod common;
use common::double_double::{dd, gamma_half, hermite, laguerre, legendre, moment_error};
use common::extended_measure::rule_errors;

#[test]
fn extended_rules_integrate_exact_moments() {
    // Hermite: int x^(2j) e^(-x^2) = Gamma(j + 1/2); Laguerre: int x^j x^a e^(-x) =
    // Gamma(j + a + 1); Legendre: int x^(2j) = 2/(2j + 1). Degrees up to 2n - 2.
    for n in [50, 131] {
        let r = hermite(n);
        let pw: Vec<usize> = (0..n.min(100)).step_by(7).map(|j| 2 * j).collect();
        let e = moment_error(&r, &pw, &|j| gamma_half(j + 1));
        eprintln!("hermite {n}: {e:.1e}");
        assert!(e < 1e-26, "hermite {n}: {e:e}");
    }
    for (n, m) in [(30, 3), (66, 4)] {
        let r = laguerre(n, m);
        let pw: Vec<usize> = (0..(2 * n - 1).min(100)).step_by(9).collect();
        let e = moment_error(&r, &pw, &|j| gamma_half(2 * j + m));
        eprintln!("laguerre {n} (a = {}): {e:.1e}", m as f64 / 2.0 - 1.0);
        assert!(e < 1e-26, "laguerre {n}: {e:e}");
    }
    let r = legendre(97);
    let pw: Vec<usize> = (0..97).step_by(8).map(|j| 2 * j).collect();
    let e = moment_error(&r, &pw, &|j| dd(2.0) / dd(j as f64 + 1.0));
    eprintln!("legendre 97: {e:.1e}");
    assert!(e < 1e-26, "legendre: {e:e}");
}

/// The engine's double-precision Gauss rules (`sonine::quadrature`, as sized by
/// `exact_orders`) against the double-double rules: largest relative error of a node and of a
/// weight, for the rule sizes of blocks l = 2 with N = 24 and 48. Bound: 2n eps for a rule of
/// n nodes. A node polished by Newton in double is correct to a few eps relative; a Christoffel
/// weight 1/sum_(k<n) p_k^2 sums n positive terms, p_k coming from a k-step recurrence with up
/// to about k eps relative error (2k eps for p_k^2), so the worst case is 2n eps. (A first
/// guess of 64 eps for all sizes was wrong: the Legendre weights measure 0.8-0.95 n eps, 79 eps
/// at 100 nodes, nearly the worst case; Hermite and Laguerre weights 0.3-0.6 n eps, nodes a
/// few eps.) These weight errors, 1e-14 relative at N = 48, are the floor of the elements'
/// accuracy.
#[test]
fn double_rules_agree_with_extended_rules() {
    for n in [24, 48] {
        let worst = rule_errors(n);
        assert!(worst < 1.0, "N = {n}: rules off by {worst:.2} x 2n eps");
    }
}
