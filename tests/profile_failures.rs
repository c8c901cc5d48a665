//! The vibrated-gas profile's failures (each failed on the code before the checks were
//! enforced): integration failures that are errors, not a "too large" flux; the shooting
//! residual q(-inf); checks above their tolerances flag the verdict; error propagation with a
//! failed re-solve keeps one-sided bars and flags it; typed errors. (The collapse decided by a
//! proof, scale invariance down to T = 1e-30, is in `tests/profile_solutions.rs`, the one-line
//! CLI errors in `tests/profile_cli.rs`.) No value in this file was taken from this code's
//! output.
mod common;
use common::profile::{example, wall};
use sonine::coefficients::CoefficientSource;
use sonine::model::reference::ReferenceSpec;
use sonine::profile::{
    self, compute, solve, Boundary, CheckStatus, Parameters, ProfileCheck, Request,
};
use sonine::report::reference::ReferenceChoice;
use sonine::SonineError;

#[test]
fn integration_failures_are_errors_not_a_too_large_flux() {
    // a column mass whose dissipation overflows: the first trial ends with non-finite values.
    // That trial's failure is the error (before, it counted as "q(0) too large", hi = inf
    // passed the bracket-width test, and the error came from the final integration).
    let b = Boundary::Interior {
        z: 0.0,
        temperature: 1.0,
        density: 1e200,
    };
    match solve(&example(), &b, None) {
        Err(SonineError::NoConvergence(m)) => {
            assert!(
                m.contains("NonFinite") && m.contains("not a collapse"),
                "{m}"
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_shooting_residual_is_checked() {
    // A heavy column (Nz = 90): dq(-inf)/dq(0) ~ 1e15, so no double-precision q(0) makes
    // q(-inf) vanish; the bracket closes on a jump of q(-inf). This returned a profile with
    // q(-inf) = -166 (2.6 q(0)) and 18 "converged" iterations; it is an error.
    match solve(&example(), &Boundary::Wall { nz: 90.0 }, None) {
        Err(SonineError::NoConvergence(m)) => assert!(m.contains("q(top)"), "{m}"),
        other => panic!("{other:?}"),
    }
    // the worked example: the residual is at rounding, and it is one of the checks
    let s = solve(&example(), &wall(), None).unwrap();
    assert!(
        s.far_flux.abs() < 1e-13 * s.bottom.heat_flux,
        "{}",
        s.far_flux
    );
    assert!(s.far_flux_derivative > 1.0);
    let c = s.checks(s.default_top, 11).unwrap();
    assert_eq!(c.far_flux, (s.far_flux / s.bottom.heat_flux).abs());
}

#[test]
fn a_check_above_its_tolerance_flags_the_verdict() {
    let s = solve(&example(), &wall(), None).unwrap();
    let c = s.checks(s.default_top, 21).unwrap();
    let clean = profile::ErrorBars::default();
    let v = ProfileCheck::new(&c, &clean);
    assert_eq!(v.status, CheckStatus::Checked);
    assert!(v.flags.is_empty());
    // a check that did not run is not passed (issue 25, item 7: before, a None counted as 0)
    let untested = profile::Checks {
        tail_height: None,
        asymptotic_slope: None,
        density_exponent: None,
        ..c
    };
    let v = ProfileCheck::new(&untested, &clean);
    assert_eq!(v.status, CheckStatus::Partial);
    assert_eq!(v.not_run, ["asymptotic_slope", "density_exponent"]);
    for (bad, name) in [
        (
            profile::Checks {
                mass_balance: 1e3 * c.balance_tolerance,
                ..c
            },
            "mass_balance",
        ),
        (
            profile::Checks {
                profile_agreement: f64::NAN,
                ..c
            },
            "profile_agreement",
        ),
        (
            profile::Checks {
                far_flux: 1e-6,
                ..c
            },
            "far_flux",
        ),
        (
            profile::Checks {
                density_exponent: Some(1e-3),
                ..c
            },
            "density_exponent",
        ),
    ] {
        let f = bad.failures();
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(f[0].check, name);
        let v = ProfileCheck::new(&bad, &clean);
        assert_eq!(v.status, CheckStatus::Flagged);
        assert!(v.flags[0].contains(name), "{:?}", v.flags);
    }
}

#[test]
fn error_propagation_keeps_what_it_can_and_flags_the_rest() {
    // kappa* = 1 +- 0.6 with mu* = 0.5: kappa* - 0.6 < mu* has no profile. The kappa* shift is
    // then one-sided, |Q(kappa* + e) - Q(kappa*)|, and flagged; before, one failed re-solve
    // dropped every error bar (all None, no flag). Closed forms for s = mu*/(kappa* - mu*) and
    // kappa*/mu*: bars 1 - 0.5/1.1 and 1.6/0.5 - 1/0.5.
    let p = Parameters::new(2, 1.0, 0.5, example().zeta0).unwrap();
    let e = profile::propagate(&p, &wall(), Some(0.6), None);
    assert!(
        (e.asymptotic_slope.unwrap() - (1.0 - 0.5 / 1.1)).abs() < 1e-14,
        "{e:?}"
    );
    assert!((e.density_exponent.unwrap() - 1.2).abs() < 1e-14, "{e:?}");
    for bar in [e.q_bottom, e.z_min, e.temperature_min, e.density_max] {
        assert!(bar.unwrap() > 0.0, "{e:?}");
    }
    assert_eq!(e.flags.len(), 1, "{:?}", e.flags);
    assert_eq!((e.flags[0].coefficient, e.flags[0].shift), ("kappa*", -0.6));
    assert!(e.flags[0].reason.contains("no steady profile"));
    // the verdict of such a profile is flagged even with clean checks
    let s = solve(&p, &wall(), None).unwrap();
    let v = ProfileCheck::new(&s.checks(s.default_top, 11).unwrap(), &e);
    assert_eq!(v.status, CheckStatus::Flagged);
    assert!(v.flags[0].contains("kappa* -6.00e-1"), "{:?}", v.flags);
    // both sides failing leave no bar for that shift: none for any quantity, all flagged
    let e = profile::propagate(&p, &Boundary::Wall { nz: 90.0 }, Some(1e-3), None);
    assert!(e.q_bottom.is_none() && e.asymptotic_slope.is_none());
    assert!(!e.flags.is_empty());
}

#[test]
fn bad_input_gives_typed_errors() {
    let p = example();
    for nz in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            solve(&p, &Boundary::Wall { nz }, None),
            Err(SonineError::InvalidParameter(_))
        ));
    }
    for (z, t, n) in [
        (0.2, 0.0, 3.0),
        (0.2, -1.0, 3.0),
        (0.2, 1.0, 0.0),
        (-1.0, 1.0, 1.0),
    ] {
        let b = Boundary::Interior {
            z,
            temperature: t,
            density: n,
        };
        assert!(matches!(
            solve(&p, &b, None),
            Err(SonineError::InvalidParameter(_))
        ));
    }
    assert!(matches!(
        Parameters::new(2, 1.0, 1.2, 0.1),
        Err(SonineError::NoSteadyProfile(_))
    ));
    // s = mu/(kappa - mu) >= 4: the dissipation above any height diverges
    assert!(matches!(
        Parameters::new(2, 1.0, 0.81, 0.1),
        Err(SonineError::NoSteadyProfile(_))
    ));
    assert!(Parameters::new(4, 1.0, 0.1, 0.1).is_err());
    assert!(solve(&p, &wall(), Some(-1.0)).is_err());
    let req = |alpha: f64, source| Request {
        d: 2,
        alpha,
        boundary: wall(),
        source,
        reference: ReferenceChoice::Given(ReferenceSpec::FirstSonine),
        height: None,
        points: 11,
    };
    for alpha in [0.0, 1.2, -0.5, f64::NAN] {
        assert!(matches!(
            compute(&req(alpha, CoefficientSource::FirstSonine)),
            Err(SonineError::InvalidAlpha(_))
        ));
    }
    // the full operator at alpha = 0.2 (extrapolated kappa* 1.75, mu* 1.48 since the study
    // climbs to N = 32 at d = 2) gives mu*/(kappa* - mu*) = 5.5 >= 4: a typed error, not a number
    assert!(matches!(
        compute(&req(0.2, CoefficientSource::Full)),
        Err(SonineError::NoSteadyProfile(_))
    ));
    // first Sonine at small alpha gives kappa* < mu*: no steady profile
    assert!(matches!(
        compute(&req(0.2, CoefficientSource::FirstSonine)),
        Err(SonineError::NoSteadyProfile(_))
    ));
    assert!(compute(&Request {
        points: 1,
        ..req(0.9, CoefficientSource::FirstSonine)
    })
    .is_err());
}
