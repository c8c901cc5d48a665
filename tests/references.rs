//! Integration tests of the closed-form references (docs/theory.md sections 2, 6 and 7).
//!
//! Kind: independent anchors (the check values of the seed and of the physics brief, the
//! formulas typed in literally from the documents, first-order expansions and worked values
//! derived by hand, the closed forms of the normalisation constants) and exact identities
//! (elastic limits, continuity where a2 = 0). No value is pasted from this code's output.

use approx::assert_relative_eq;
use sonine::model::reference::{a2_first_sonine, zeta0_first_sonine};
use sonine::references::*;
use sonine::SonineError;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// |value - printed| <= 0.5 in the last printed digit of `printed`.
fn assert_printed(value: f64, printed: &str, what: &str) {
    let p: f64 = printed.parse().unwrap();
    let decimals = printed.split('.').nth(1).map_or(0, str::len) as i32;
    let tol = 0.5 * 10f64.powi(-decimals);
    assert!(
        (value - p).abs() <= tol,
        "{what}: got {value:.10}, printed {printed} (tolerance {tol:e})"
    );
}

const DIMS: [usize; 2] = [2, 3];

fn alphas() -> Vec<f64> {
    (1..=100).map(|i| i as f64 / 100.0).collect()
}

// ---------------------------------------------------------------- normalisation constants

#[test]
fn normalisation_constants() {
    let s = (2.0 * PI).sqrt();
    assert_relative_eq!(
        kappa_tilde_0(3).unwrap(),
        75.0 / (64.0 * s),
        max_relative = 1e-15
    );
    assert_relative_eq!(kappa_tilde_0(2).unwrap(), 2.0 / s, max_relative = 1e-15);
    assert_relative_eq!(
        eta_tilde_0(3).unwrap(),
        5.0 / (16.0 * s),
        max_relative = 1e-15
    );
    assert_relative_eq!(
        eta_tilde_0(2).unwrap(),
        1.0 / (2.0 * s),
        max_relative = 1e-15
    );
    assert!((nu0(3).unwrap() - 4.0106052394096).abs() < 1e-12);
    assert!((nu0(2).unwrap() - 2.5066282746310).abs() < 1e-12);
}

#[test]
fn normalisation_identities() {
    // kappa~0 = d(d+2)/(4(d-1) nu0), eta~0 = 1/(2 nu0), zeta0/nu0 = ((d+2)/(4d))(1-a^2)(1+3a2/16).
    for d in DIMS {
        let df = d as f64;
        let n0 = nu0(d).unwrap();
        assert_relative_eq!(
            kappa_tilde_0(d).unwrap(),
            df * (df + 2.0) / (4.0 * (df - 1.0) * n0),
            max_relative = 1e-14
        );
        assert_relative_eq!(eta_tilde_0(d).unwrap(), 0.5 / n0, max_relative = 1e-14);
        for a in alphas() {
            let s = first_sonine(d, a).unwrap();
            let z0 = zeta0_first_sonine(d, a).unwrap();
            assert!((s.zeta_star - z0 / n0).abs() <= 1e-14, "d={d} a={a}");
        }
    }
}

// ---------------------------------------------------------------- first-Sonine HCS (2.6), (2.7)

/// The worked values of docs/theory.md section 2, computed by hand from the printed (2.6) and
/// (2.7): a2 = numerator/denominator, zeta0 = prefactor (1 - alpha^2)(1 + 3 a2/16) with the
/// prefactor 2 sqrt(2 pi)/3 (d = 3) or sqrt(2 pi)/2 (d = 2), and the ten digits of the table.
#[test]
fn first_sonine_a2_and_zeta0_worked_values() {
    let s = (2.0 * PI).sqrt();
    for (d, alpha, num, den, pref, a2_printed, zeta0_printed) in [
        (
            3,
            0.8,
            -0.896,
            71.24,
            2.0 * s / 3.0,
            "-0.0125772038",
            "0.6001720990",
        ),
        (
            3,
            0.5,
            4.0,
            76.25,
            2.0 * s / 3.0,
            "0.0524590164",
            "1.2656418174",
        ),
        (
            2,
            0.8,
            -0.896,
            40.84,
            s / 2.0,
            "-0.0219392752",
            "0.4493370552",
        ),
        (2, 0.5, 4.0, 48.25, s / 2.0, "0.0829015544", "0.9545967782"),
    ] {
        let a2 = a2_first_sonine(d, alpha).unwrap();
        assert_relative_eq!(a2, num / den, max_relative = 1e-14);
        assert_printed(a2, a2_printed, "a2 (2.6)");
        let z0 = zeta0_first_sonine(d, alpha).unwrap();
        let want = pref * (1.0 - alpha * alpha) * (1.0 + 3.0 * (num / den) / 16.0);
        assert_relative_eq!(z0, want, max_relative = 1e-14);
        assert_printed(z0, zeta0_printed, "zeta0 (2.7)");
    }
    // the factor 1 - 2 alpha^2 of (2.6): chi is the Maxwellian at alpha = 1/sqrt(2)
    for d in DIMS {
        assert!(a2_first_sonine(d, FRAC_1_SQRT_2).unwrap().abs() < 1e-15);
        assert_eq!(zeta0_first_sonine(d, 1.0).unwrap(), 0.0);
    }
}

// ---------------------------------------------------------------- single eigenvalue (4.9)-(4.13)

#[test]
fn single_eigenvalue_check_value_d3_alpha07() {
    let r = single_eigenvalue(3, 0.7).unwrap();
    assert_printed(
        r.kappa_star,
        "1.35803",
        "single-eigenvalue kappa*, d=3, alpha=0.7",
    );
    assert_printed(
        r.mu_star,
        "0.48669",
        "single-eigenvalue mu*, d=3, alpha=0.7",
    );
    assert_eq!(r.eta_star, None);
}

/// Literal (4.9)-(4.13) of the seed (with the mu normalisation of docs/theory.md section 6), valid
/// away from a2 = 0.
fn literal_single(d: usize, a: f64) -> (f64, f64, f64, f64) {
    let df = d as f64;
    let a2 = a2_first_sonine(d, a).unwrap();
    let z0 = zeta0_first_sonine(d, a).unwrap();
    let g = libm::tgamma(df / 2.0);
    let j = -PI.powf((df - 1.0) / 2.0) * (1.0 + a) / (32.0 * 2f64.sqrt() * df * g)
        * (16.0 * (2.0 + df) * (1.0 - a) + a2 * (70.0 + 47.0 * df - 3.0 * (34.0 + 5.0 * df) * a));
    let lam = 4.0 * j / ((df + 2.0) * a2) + z0 / a2 + 1.5 * z0;
    let kt = (df + 2.0) * (1.0 + 2.0 * a2) / (2.0 * (2.0 * lam.abs() - z0));
    let mt = 2.0 * kt - (df + 2.0) * (2.0 + a2) / (4.0 * lam.abs());
    (j, lam, kt, mt)
}

#[test]
fn single_eigenvalue_matches_literal_formula_away_from_singularities() {
    for d in DIMS {
        for a in [0.05, 0.2, 0.3, 0.5, 0.6, 0.8, 0.9, 0.95] {
            let r = single_eigenvalue(d, a).unwrap();
            let (j, lam, kt, mt) = literal_single(d, a);
            assert_relative_eq!(r.j, j, max_relative = 1e-13);
            assert_relative_eq!(r.lambda5bar, lam, max_relative = 1e-10);
            assert_relative_eq!(r.kappa_tilde, kt, max_relative = 1e-10);
            assert_relative_eq!(r.mu_tilde, mt, max_relative = 1e-9);
            let k0 = kappa_tilde_0(d).unwrap();
            assert_relative_eq!(r.kappa_star, r.kappa_tilde / k0, max_relative = 1e-14);
            assert_relative_eq!(r.mu_star, r.mu_tilde / k0, max_relative = 1e-14);
            assert_eq!(r.zeta0, zeta0_first_sonine(d, a).unwrap());
            assert_eq!(r.a2, a2_first_sonine(d, a).unwrap());
        }
    }
}

#[test]
fn single_eigenvalue_well_defined_on_whole_range() {
    // lambda5bar < 0 and lambda5bar + zeta0/2 < 0 (the time integral in (4.11) converges).
    for d in DIMS {
        for i in 1..=2000 {
            let a = i as f64 / 2000.0;
            let r = single_eigenvalue(d, a).unwrap();
            assert!(r.lambda5bar < 0.0 && r.lambda5bar + r.zeta0 / 2.0 < 0.0);
            assert!(r.kappa_star.is_finite() && r.mu_star.is_finite());
            assert!(r.kappa_tilde > 0.0);
        }
    }
}

#[test]
fn single_eigenvalue_continuous_at_a2_zero() {
    for d in DIMS {
        let at = single_eigenvalue(d, FRAC_1_SQRT_2).unwrap();
        assert!(at.a2.abs() < 1e-15);
        for da in [-1e-9, 1e-9] {
            let near = single_eigenvalue(d, FRAC_1_SQRT_2 + da).unwrap();
            assert!((near.kappa_star - at.kappa_star).abs() < 1e-7);
            assert!((near.mu_star - at.mu_star).abs() < 1e-7);
            assert!((near.lambda5bar - at.lambda5bar).abs() < 1e-7);
        }
        // and the value itself is the literal formula's limit from a safe distance
        let (_, _, kt_lo, mt_lo) = literal_single(d, FRAC_1_SQRT_2 - 1e-4);
        let (_, _, kt_hi, mt_hi) = literal_single(d, FRAC_1_SQRT_2 + 1e-4);
        let k0 = kappa_tilde_0(d).unwrap();
        assert!((0.5 * (kt_lo + kt_hi) / k0 - at.kappa_star).abs() < 1e-6);
        assert!((0.5 * (mt_lo + mt_hi) / k0 - at.mu_star).abs() < 1e-6);
    }
}

#[test]
fn single_eigenvalue_elastic_limit() {
    for d in DIMS {
        let df = d as f64;
        let el = single_eigenvalue(d, 1.0).unwrap();
        assert_eq!(el.kappa_star, 1.0);
        assert_eq!(el.mu_star, 0.0);
        assert_eq!(el.a2, 0.0);
        assert_eq!(el.zeta0, 0.0);
        assert_relative_eq!(
            el.kappa_tilde,
            kappa_tilde_0(d).unwrap(),
            max_relative = 1e-15
        );
        assert_relative_eq!(
            el.lambda5bar,
            -(df - 1.0) * nu0(d).unwrap() / df,
            max_relative = 1e-14
        );
        let near = single_eigenvalue(d, 1.0 - 1e-9).unwrap();
        assert!((near.kappa_star - el.kappa_star).abs() < 1e-8);
        assert!((near.mu_star - el.mu_star).abs() < 1e-8);
        assert!(near.mu_star > 0.0);
    }
}

/// First-order expansion of (4.12)-(4.13) in eps = 1 - alpha, derived by hand:
/// kappa* = 1 + (9d-20) eps/(8(d-1)), mu* = eps/2.
fn first_order(d: usize, eps: f64) -> (f64, f64) {
    let df = d as f64;
    (
        1.0 + (9.0 * df - 20.0) * eps / (8.0 * (df - 1.0)),
        eps / 2.0,
    )
}

#[test]
fn single_eigenvalue_first_order_expansion() {
    // Differences from the first-order form are O(eps^2): a factor 10 in eps gives ~100.
    for d in DIMS {
        let diff = |eps: f64| {
            let r = single_eigenvalue(d, 1.0 - eps).unwrap();
            let (k1, m1) = first_order(d, eps);
            (r.kappa_star - k1, r.mu_star - m1)
        };
        let (k3, m3) = diff(1e-3);
        let (k4, m4) = diff(1e-4);
        let (rk, rm) = (k3 / k4, m3 / m4);
        assert!((rk - 100.0).abs() < 2.0, "d={d}: kappa ratio {rk}");
        assert!((rm - 100.0).abs() < 2.0, "d={d}: mu ratio {rm}");
    }
}

#[test]
fn seed_3_25_is_not_the_first_order_form_of_4_12_4_13() {
    // The seed states that (4.12)-(4.13) reduce to (3.25) to first order in 1 - alpha. They do
    // not: the differences scale like eps (ratio ~10 between eps = 1e-3 and 1e-4), not eps^2.
    // This test pins down that documented discrepancy.
    for d in DIMS {
        let diff = |eps: f64| {
            let r = single_eigenvalue(d, 1.0 - eps).unwrap();
            let m = mean_free_path(d, 1.0 - eps).unwrap();
            (
                r.kappa_star - m.kappa_star_small_inelasticity,
                r.mu_star - m.mu_star_small_inelasticity,
            )
        };
        let (k3, m3) = diff(1e-3);
        let (k4, m4) = diff(1e-4);
        assert!((k3 / k4 - 10.0).abs() < 0.2, "d={d}: {}", k3 / k4);
        assert!((m3 / m4 - 10.0).abs() < 0.2, "d={d}: {}", m3 / m4);
    }
}

// ---------------------------------------------------------------- first Sonine

#[test]
fn first_sonine_check_values() {
    let s3 = first_sonine(3, 0.5).unwrap();
    assert_printed(s3.kappa_star, "1.9114", "standard kappa*, d=3");
    assert_printed(s3.mu_star, "1.1749", "standard mu*, d=3");
    assert_printed(s3.eta_star, "1.2851", "standard eta*, d=3");
    let m3 = modified_sonine(3, 0.5).unwrap();
    assert_printed(m3.kappa_star, "1.6302", "modified kappa*, d=3");
    assert_printed(m3.mu_star, "0.9013", "modified mu*, d=3");
    let s2 = first_sonine(2, 0.5).unwrap();
    assert_printed(s2.kappa_star, "1.8342", "standard kappa*, d=2");
    assert_printed(s2.mu_star, "1.4560", "standard mu*, d=2");
    assert_printed(s2.eta_star, "1.1931", "standard eta*, d=2");
}

/// docs/theory.md section 7 formulas, typed in literally.
fn literal_sonine(d: usize, a: f64, modified: bool) -> (f64, f64, f64) {
    let df = d as f64;
    let a2 = a2_first_sonine(d, a).unwrap();
    let zs = (df + 2.0) / (4.0 * df) * (1.0 - a * a) * (1.0 + 3.0 * a2 / 16.0);
    let fe = if modified {
        1.0 + 7.0 * a2 / 16.0
    } else {
        1.0 - a2 / 32.0
    };
    let nue = 3.0 / (4.0 * df) * (1.0 - a + 2.0 * df / 3.0) * (1.0 + a) * fe;
    let t = if modified {
        (296.0 + 217.0 * df - 3.0 * (160.0 + 11.0 * df) * a) * a2 / 256.0
    } else {
        (4.0 + 5.0 * df - 3.0 * (4.0 - df) * a) * a2 / 512.0
    };
    let nuk = (1.0 + a) / df * ((df - 1.0) / 2.0 + 3.0 / 16.0 * (df + 8.0) * (1.0 - a) + t);
    let ks = (df - 1.0) / df * (1.0 + 2.0 * a2) / (nuk - 2.0 * zs);
    let mu = 2.0 * zs * (ks + (df - 1.0) * a2 / (df * zs)) / (2.0 * nuk - 3.0 * zs);
    let eta = 1.0 / (nue - zs / 2.0);
    (ks, mu, eta)
}

#[test]
fn sonine_matches_literal_formulas() {
    for d in DIMS {
        for a in [0.1, 0.3, 0.5, 0.6, 0.8, 0.9, 0.99] {
            for modified in [false, true] {
                let s = if modified {
                    modified_sonine(d, a).unwrap()
                } else {
                    first_sonine(d, a).unwrap()
                };
                let (k, m, e) = literal_sonine(d, a, modified);
                assert_relative_eq!(s.kappa_star, k, max_relative = 1e-13);
                assert_relative_eq!(s.mu_star, m, max_relative = 1e-12);
                assert_relative_eq!(s.eta_star, e, max_relative = 1e-13);
                assert_relative_eq!(
                    s.kappa_star,
                    (d as f64 - 1.0) / d as f64 * (1.0 + 2.0 * s.a2)
                        / (s.nu_kappa_star - 2.0 * s.zeta_star),
                    max_relative = 1e-13
                );
            }
        }
    }
}

#[test]
fn sonine_elastic_limit_exact() {
    for d in DIMS {
        for s in [
            first_sonine(d, 1.0).unwrap(),
            modified_sonine(d, 1.0).unwrap(),
        ] {
            assert_eq!(s.kappa_star, 1.0);
            assert_eq!(s.eta_star, 1.0);
            assert_eq!(s.mu_star, 0.0);
            assert_eq!(s.zeta_star, 0.0);
            assert_eq!(s.nu_eta_star, 1.0);
        }
        for f in [first_sonine, modified_sonine] {
            let near = f(d, 1.0 - 1e-9).unwrap();
            assert!((near.kappa_star - 1.0).abs() < 1e-8);
            assert!((near.eta_star - 1.0).abs() < 1e-8);
            assert!(near.mu_star.abs() < 1e-8);
        }
    }
}

#[test]
fn sonine_continuous_at_a2_zero() {
    for d in DIMS {
        for f in [first_sonine, modified_sonine] {
            let at = f(d, FRAC_1_SQRT_2).unwrap();
            for da in [-1e-9, 1e-9] {
                let near = f(d, FRAC_1_SQRT_2 + da).unwrap();
                assert!((near.kappa_star - at.kappa_star).abs() < 1e-7);
                assert!((near.mu_star - at.mu_star).abs() < 1e-7);
                assert!((near.eta_star - at.eta_star).abs() < 1e-7);
            }
        }
    }
}

#[test]
fn sonine_finite_on_whole_range() {
    for d in DIMS {
        for a in alphas() {
            for s in [first_sonine(d, a).unwrap(), modified_sonine(d, a).unwrap()] {
                assert!(s.kappa_star.is_finite() && s.kappa_star > 0.0);
                assert!(s.mu_star.is_finite() && s.eta_star.is_finite() && s.eta_star > 0.0);
            }
        }
    }
}

// ---------------------------------------------------------------- mean free path

#[test]
fn mean_free_path_formulas() {
    for d in DIMS {
        let df = d as f64;
        for a in alphas() {
            let m = mean_free_path(d, a).unwrap();
            let z0 = zeta0_first_sonine(d, a).unwrap();
            assert_eq!(m.zeta0, z0);
            assert_eq!(m.zeta_star, z0);
            assert_relative_eq!(m.kappa_star, 1.0 + 3.0 * z0, max_relative = 1e-15);
            assert_relative_eq!(m.mu_star, 2.0 * z0, max_relative = 1e-15);
            assert_relative_eq!(
                m.kappa_star_small_inelasticity,
                1.0 + 2.0 * df / (df - 1.0) * z0,
                max_relative = 1e-15
            );
            assert_relative_eq!(
                m.mu_star_small_inelasticity,
                df / (df - 1.0) * z0,
                max_relative = 1e-15
            );
            assert_eq!(m.eta_star, None);
        }
        let el = mean_free_path(d, 1.0).unwrap();
        assert_eq!(el.kappa_star, 1.0);
        assert_eq!(el.mu_star, 0.0);
        assert_eq!(el.kappa_star_small_inelasticity, 1.0);
        assert_eq!(el.mu_star_small_inelasticity, 0.0);
    }
}

// ---------------------------------------------------------------- bundle and errors

#[test]
fn all_references_bundles_and_serialises() {
    for d in DIMS {
        let r = all_references(d, 0.6).unwrap();
        assert_eq!(r.d, d);
        assert_eq!(r.single_eigenvalue, single_eigenvalue(d, 0.6).unwrap());
        assert_eq!(r.first_sonine, first_sonine(d, 0.6).unwrap());
        assert_eq!(r.modified_sonine, modified_sonine(d, 0.6).unwrap());
        assert_eq!(r.mean_free_path, mean_free_path(d, 0.6).unwrap());
        let v = serde_json::to_value(r).unwrap();
        for key in [
            "single_eigenvalue",
            "first_sonine",
            "modified_sonine",
            "mean_free_path",
        ] {
            let o = &v[key];
            assert!(o["kappa_star"].is_f64(), "{key}");
            assert!(o["mu_star"].is_f64(), "{key}");
        }
        assert!(v["single_eigenvalue"]["eta_star"].is_null());
        assert!(v["mean_free_path"]["eta_star"].is_null());
        assert!(v["first_sonine"]["eta_star"].is_f64());
        assert!(v["modified_sonine"]["eta_star"].is_f64());
        assert!(v["single_eigenvalue"]["lambda5bar"].is_f64());
    }
}

#[test]
fn bad_input_is_an_error() {
    type F<T> = fn(usize, f64) -> sonine::Result<T>;
    fn check<T: std::fmt::Debug>(f: F<T>) {
        for a in [0.0, 1.1, f64::NAN, -0.5, f64::INFINITY] {
            for d in DIMS {
                assert!(
                    matches!(f(d, a), Err(SonineError::InvalidAlpha(_))),
                    "alpha={a}"
                );
            }
        }
        for d in [0, 1, 4] {
            assert_eq!(f(d, 0.5).unwrap_err(), SonineError::InvalidDimension(d));
        }
    }
    check::<SingleEigenvalue>(single_eigenvalue);
    check::<SonineApprox>(first_sonine);
    check::<SonineApprox>(modified_sonine);
    check::<MeanFreePath>(mean_free_path);
    check::<References>(all_references);
    for d in [0, 1, 4] {
        assert_eq!(kappa_tilde_0(d), Err(SonineError::InvalidDimension(d)));
        assert_eq!(eta_tilde_0(d), Err(SonineError::InvalidDimension(d)));
        assert_eq!(nu0(d), Err(SonineError::InvalidDimension(d)));
    }
}
