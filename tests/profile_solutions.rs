//! The open vibrated gas (Brey & Ruiz-Montero, "Heat flux in a granular gas", section 5):
//! profiles against exact results and the independent anchor.
//!
//! - Profiles against exact results: the elastic barometric profile n = Nz e^(-z); the
//!   light-column limit T = 1 + s z, q(0) = c Nz^2/(2 - s/2) (first order in the dissipation);
//!   q = mu* sqrt(T) at the minimum and q = kappa* sqrt(T) at the density maximum; the
//!   asymptotic laws far up (slope s, n ~ z^(-kappa*/mu*)); the exact scale invariance of
//!   interior data; the closed-form derivatives of s and kappa*/mu* for the error bars; a
//!   Gauss-Legendre quadrature of the mass and energy balances independent of both
//!   integrations. Self-consistency: the integration tolerance, interior data that reproduce the
//!   wall profile above them.
//!
//! - Independent anchor: the worked example (d = 2, alpha = 0.9, Nz = 7) against the values of an
//!   independent prototype computation quoted in docs/profile.md (and the project's physics
//!   notes, section 10): kappa* = 1.0701633, mu* = 0.1795397 give z_m = 0.3686, T_m = 0.0771,
//!   n_max = 25.79 at z = 0.287, q(0) = 4.1537 to the quoted digits. No value in this file was
//!   taken from this code's output.
//!
//! The worked example's parameters are in `tests/common/profile.rs`.

mod common;
use common::profile::{example, to_quoted, wall, NZ};
use sonine::coefficients::CoefficientSource;
use sonine::model::reference::ReferenceSpec;
use sonine::profile::{self, compute, solve, solve_with_tolerance, Boundary, Request};
use sonine::report::reference::ReferenceChoice;

#[test]
fn elastic_limit_is_the_isothermal_barometric_profile() {
    for source in [CoefficientSource::Full, CoefficientSource::FirstSonine] {
        let r = compute(&Request {
            d: 2,
            alpha: 1.0,
            boundary: wall(),
            source,
            reference: ReferenceChoice::Given(ReferenceSpec::FirstSonine),
            height: Some(12.0),
            points: 61,
        })
        .unwrap();
        assert_eq!(r.coefficients.zeta0, 0.0);
        assert!(r.solution.minimum.is_none() && r.solution.density_maximum.is_none());
        assert_eq!(r.summary.q_bottom, 0.0);
        for p in &r.profile {
            let exact = NZ * (-p.z).exp();
            assert!((p.temperature - 1.0).abs() < 1e-10, "{p:?}");
            assert!(p.heat_flux.abs() < 1e-10, "{p:?}");
            assert!((p.density - exact).abs() < 1e-10 * exact, "{p:?}");
        }
    }
}

#[test]
fn balances_and_the_flux_at_the_minimum() {
    let s = solve(&example(), &wall(), None).unwrap();
    let top = s.default_top;
    let c = s.checks(top, 101).unwrap();
    assert!(c.failures().is_empty(), "{c:?}");
    assert!(c.energy_balance < 1e-8, "{c:?}");
    assert!(c.mass_balance < 1e-10, "{c:?}");
    assert!(c.flux_at_minimum.unwrap() < 1e-10, "{c:?}");
    assert!(
        c.bottom_mismatch < 1e-10 && c.profile_agreement < 1e-10,
        "{c:?}"
    );
    // a third, independent evaluation of the energy balance: composite Gauss-Legendre of
    // c n^2 T^(3/2) over [0, Z] on the solution, plus the flux through Z
    let p = example();
    let rule = sonine::quadrature::gauss_legendre(8).unwrap();
    let (z_hi, panels) = (3.0, 300);
    let mut dissipated = 0.0;
    for k in 0..panels {
        let (a, b) = (
            z_hi * k as f64 / panels as f64,
            z_hi * (k + 1) as f64 / panels as f64,
        );
        dissipated += 0.5
            * (b - a)
            * rule.integrate(|u| {
                let pt = s.at(0.5 * (a + b) + 0.5 * (b - a) * u).unwrap();
                pt.density * pt.density * pt.temperature.powf(1.5)
            });
    }
    let through = s.at(z_hi).unwrap().heat_flux;
    let balance =
        (p.dissipation() * dissipated + through - s.bottom.heat_flux).abs() / s.bottom.heat_flux;
    assert!(balance < 1e-10, "{balance:e}");
    // the same quadrature for the mass: int_0^Z n dz + n T at Z = Nz
    let mut mass = 0.0;
    for k in 0..panels {
        let (a, b) = (
            z_hi * k as f64 / panels as f64,
            z_hi * (k + 1) as f64 / panels as f64,
        );
        mass += 0.5
            * (b - a)
            * rule.integrate(|u| s.at(0.5 * (a + b) + 0.5 * (b - a) * u).unwrap().density);
    }
    let pt = s.at(z_hi).unwrap();
    assert!((mass + pt.density * pt.temperature - NZ).abs() < 1e-10 * NZ);
    // at the minimum q = mu* sqrt(T) and T' = 0; at the density maximum q = kappa* sqrt(T)
    let m = s.minimum.unwrap();
    assert!((m.heat_flux - p.mu_star * m.temperature.sqrt()).abs() < 1e-12);
    let (below, above) = (s.at(m.z - 1e-4).unwrap(), s.at(m.z + 1e-4).unwrap());
    assert!(below.temperature > m.temperature && above.temperature > m.temperature);
    let x = s.density_maximum.unwrap();
    let (below, above) = (s.at(x.z - 1e-4).unwrap(), s.at(x.z + 1e-4).unwrap());
    assert!(below.density < x.density && above.density < x.density);
}

#[test]
fn integration_tolerance_converges() {
    let p = example();
    let a = solve_with_tolerance(&p, &wall(), None, 1e-10).unwrap();
    let b = solve_with_tolerance(&p, &wall(), None, 1e-13).unwrap();
    let (ma, mb) = (a.minimum.unwrap(), b.minimum.unwrap());
    assert!((a.bottom.heat_flux - b.bottom.heat_flux).abs() < 1e-10);
    assert!((ma.z - mb.z).abs() < 1e-10 && (ma.temperature - mb.temperature).abs() < 1e-10);
    let (xa, xb) = (a.density_maximum.unwrap(), b.density_maximum.unwrap());
    assert!((xa.density - xb.density).abs() < 1e-10 * xb.density);
    assert!(solve_with_tolerance(&p, &wall(), None, 1e-20).is_err());
}

#[test]
fn far_above_the_minimum_t_is_linear_and_n_a_power_law() {
    let p = example();
    let s = solve(&p, &wall(), None).unwrap();
    let slope = p.asymptotic_slope();
    let k = p.density_exponent().unwrap();
    assert!((slope - 0.1795397 / (1.0701633 - 0.1795397)).abs() < 1e-15);
    let local = |z: f64| {
        let (a, b) = (s.at(z).unwrap(), s.at(z * 1.001).unwrap());
        (
            (b.temperature - a.temperature) / (b.z - a.z),
            -(b.density.ln() - a.density.ln()) / (b.z.ln() - a.z.ln()),
            a.density * a.temperature.powf(k),
        )
    };
    let (s1, e1, c1) = local(1.0);
    let (s2, e2, c2) = local(1e2);
    let (s3, e3, c3) = local(1e6);
    // the slope tends to mu*/(kappa* - mu*) (q/sqrt(T) -> 0 quickly)
    assert!((s1 - slope).abs() > 1e-7, "not yet asymptotic at z = 1");
    assert!((s2 - slope).abs() < 1e-10 && (s3 - slope).abs() < 1e-10);
    // n ~ T^(-kappa*/mu*) exactly once q is negligible, so n ~ z^(-kappa*/mu*) with a 1/z
    // correction from the offset of T
    assert!(((c2 - c3) / c3).abs() < 1e-10, "{c2} {c3}");
    assert!(((c1 - c3) / c3).abs() > 1e-6);
    assert!((e1 - k).abs() > (e2 - k).abs() && (e2 - k).abs() > (e3 - k).abs());
    assert!((e3 - k).abs() < 1e-6, "{e3} vs {k}");
    let c = s.checks(s.default_top, 11).unwrap();
    assert!(c.asymptotic_slope.unwrap() < 1e-10 && c.density_exponent.unwrap() < 1e-8);
}

#[test]
fn worked_example_against_the_prototype_and_with_own_full_operator_coefficients() {
    // the prototype's full-operator coefficients (docs/profile.md), zeta0 from (2.7)
    let s = solve(&example(), &wall(), None).unwrap();
    let m = s.minimum.unwrap();
    let x = s.density_maximum.unwrap();
    assert!(to_quoted(m.z, 0.3686, 4), "z_m = {}", m.z);
    assert!(
        to_quoted(m.temperature, 0.0771, 4),
        "T_m = {}",
        m.temperature
    );
    assert!(to_quoted(x.density, 25.79, 2), "n_max = {}", x.density);
    assert!(to_quoted(x.z, 0.287, 3), "z(n_max) = {}", x.z);
    assert!(
        to_quoted(s.bottom.heat_flux, 4.1537, 4),
        "q(0) = {}",
        s.bottom.heat_flux
    );

    // the library's own full-operator coefficients reproduce the prototype's within their error
    // bars plus the rounding of the quoted digits, and give the same profile
    let req = Request {
        d: 2,
        alpha: 0.9,
        boundary: wall(),
        source: CoefficientSource::Full,
        reference: ReferenceChoice::Given(ReferenceSpec::FirstSonine),
        height: None,
        points: 101,
    };
    let full = compute(&req).unwrap();
    let (k, mu) = (&full.coefficients.kappa_star, &full.coefficients.mu_star);
    assert!(
        (k.value - 1.0701633).abs() <= k.error.unwrap() + 0.5e-7,
        "{k:?}"
    );
    assert!(
        (mu.value - 0.1795397).abs() <= mu.error.unwrap() + 0.5e-7,
        "{mu:?}"
    );
    let (fs, fe) = (&full.summary, &full.errors);
    assert!(to_quoted(fs.z_min.unwrap(), 0.3686, 4));
    assert!(to_quoted(fs.temperature_min.unwrap(), 0.0771, 4));
    assert!(to_quoted(fs.density_max.unwrap(), 25.79, 2));
    assert!(to_quoted(fs.z_density_max.unwrap(), 0.287, 3));
    assert!(to_quoted(fs.q_bottom, 4.1537, 4));
    // the prototype-coefficient solution lies within the propagated error bars (plus the effect
    // of the quoted rounding, 5e-8 in kappa* and mu*)
    assert!((fs.z_min.unwrap() - m.z).abs() < 5.0 * fe.z_min.unwrap());
    assert!(
        (fs.temperature_min.unwrap() - m.temperature).abs() < 5.0 * fe.temperature_min.unwrap()
    );

    // first Sonine: a different minimum, far outside the full operator's error bars
    let fsn = compute(&Request {
        source: CoefficientSource::FirstSonine,
        ..req
    })
    .unwrap();
    let (zf, tf) = (
        fsn.summary.z_min.unwrap(),
        fsn.summary.temperature_min.unwrap(),
    );
    println!(
        "full operator: z_m = {:.6} +- {:.1e}, T_m = {:.6} +- {:.1e}; first Sonine: z_m = {zf:.6}, T_m = {tf:.6}",
        fs.z_min.unwrap(),
        fe.z_min.unwrap(),
        fs.temperature_min.unwrap(),
        fe.temperature_min.unwrap()
    );
    // outside the full operator's bar, which now carries the reference part (sonine1 against
    // the best cooling state: z_m 0.368585 +- 4.3e-3 against first Sonine's 0.357374)
    assert!(
        (zf - fs.z_min.unwrap()).abs() > 1e-3
            && (zf - fs.z_min.unwrap()).abs() > 2.0 * fe.z_min.unwrap()
    );
    assert!((tf - fs.temperature_min.unwrap()).abs() > 1e-3);
    assert!(fsn.errors.z_min.is_none());
}

#[test]
fn error_bars_follow_the_derivatives_of_closed_forms() {
    // s = mu/(kappa - mu) and kappa/mu have closed-form derivatives; the propagation re-solves
    let p = example();
    let (ek, em) = (2e-6, 3e-6);
    let e = profile::propagate(&p, &wall(), Some(ek), Some(em));
    let (k, m) = (p.kappa_star, p.mu_star);
    let ds = m / (k - m).powi(2) * ek + k / (k - m).powi(2) * em;
    let dx = ek / m + k * em / (m * m);
    assert!((e.asymptotic_slope.unwrap() - ds).abs() < 1e-6 * ds);
    assert!((e.density_exponent.unwrap() - dx).abs() < 1e-6 * dx);
    // the profile quantities: linear in the error bars for small bars
    let e2 = profile::propagate(&p, &wall(), Some(2.0 * ek), Some(2.0 * em));
    for (a, b) in [
        (e.z_min, e2.z_min),
        (e.temperature_min, e2.temperature_min),
        (e.q_bottom, e2.q_bottom),
        (e.density_max, e2.density_max),
    ] {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!(a > 0.0 && ((b / a) - 2.0).abs() < 1e-3, "{a} {b}");
    }
    assert_eq!(
        profile::propagate(&p, &wall(), None, None),
        profile::ErrorBars::default()
    );
}

#[test]
fn interior_boundary_data_reproduce_the_wall_profile_above() {
    let p = example();
    let s = solve(&p, &wall(), None).unwrap();
    for z1 in [0.2, 0.5] {
        let a = s.at(z1).unwrap();
        let b = Boundary::Interior {
            z: z1,
            temperature: a.temperature,
            density: a.density,
        };
        let si = solve(&p, &b, None).unwrap();
        assert!(((si.bottom.heat_flux - a.heat_flux) / a.heat_flux).abs() < 1e-9);
        assert!((si.column_mass - a.density * a.temperature).abs() < 1e-15);
        for z in [z1 + 0.05, 0.8, 2.0] {
            let (x, y) = (s.at(z).unwrap(), si.at(z).unwrap());
            assert!(((x.temperature - y.temperature) / x.temperature).abs() < 1e-10);
            assert!(((x.density - y.density) / x.density).abs() < 1e-10);
        }
        // the minimum at 0.3686 lies above 0.2 and below 0.5
        assert_eq!(si.minimum.is_some(), z1 < 0.3686);
        if let Some(mi) = si.minimum {
            assert!((mi.z - s.minimum.unwrap().z).abs() < 1e-10);
        }
        let c = si.checks(si.default_top, 21).unwrap();
        assert!(c.mass_balance < 1e-10 && c.energy_balance < 1e-8, "{c:?}");
    }
}

#[test]
fn a_light_column_has_no_interior_minimum() {
    // little dissipation: q(0) < mu*, so T grows from the wall on and n decays from the wall
    let s = solve(&example(), &Boundary::Wall { nz: 0.1 }, None).unwrap();
    assert!(s.bottom.heat_flux < example().mu_star);
    assert!(s.minimum.is_none() && s.density_maximum.is_none());
    let pr = s.profile(s.default_top, 30).unwrap();
    assert!(pr
        .windows(2)
        .all(|w| w[1].temperature > w[0].temperature && w[1].density < w[0].density));
}

#[test]
fn light_column_limit_is_the_linear_temperature_profile() {
    // Without dissipation (c Nz^2 -> 0) q = 0 solves T' = (mu* - q/sqrt(T))/(kappa* - mu*): then
    // T = 1 + s z, m = Nz (1 + s z)^(-1/s), n = m/T, and the injection equals the dissipation of
    // that profile, q(0) = c int n^2 T^(3/2) dz = c Nz^2/(2 - s/2). Both to first order in c Nz^2.
    let p = example();
    let (c, s) = (p.dissipation(), p.asymptotic_slope());
    let deviation = |nz: f64| {
        let sol = solve(&p, &Boundary::Wall { nz }, None).unwrap();
        let q_limit = c * nz * nz / (2.0 - 0.5 * s);
        let mut worst = ((sol.bottom.heat_flux - q_limit) / q_limit).abs();
        for z in [0.5, 3.0, 20.0] {
            let pt = sol.at(z).unwrap();
            let t = 1.0 + s * z;
            let n = nz * t.powf(-1.0 / s) / t;
            worst = worst
                .max(((pt.temperature - t) / t).abs())
                .max(((pt.density - n) / n).abs());
        }
        worst
    };
    let (a, b) = (deviation(1e-3), deviation(1e-2));
    assert!(a < 1e-5, "{a:e}");
    // first order: ten times the column, a hundred times the deviation
    assert!((b / a / 100.0 - 1.0).abs() < 0.05, "{a:e} {b:e}");
}

#[test]
fn interior_data_are_scale_invariant_down_to_any_temperature() {
    // The equations are invariant under T -> l T, z - z0 -> l (z - z0), n -> n/l, q -> sqrt(l) q:
    // data T0 at z = 0 with n0 T0 = Nz give the wall profile scaled. The collapse of a trial is
    // decided by a proof on its state, not a temperature floor: with the old floor T < 1e-24
    // (absolute) the case T0 = 1e-23 failed ("final profile integration ended with
    // StepUnderflow").
    let p = example();
    let w = solve(&p, &wall(), None).unwrap();
    let (wm, wx) = (w.minimum.unwrap(), w.density_maximum.unwrap());
    for t0 in [1e-30, 1e-23, 1e-6, 1e10] {
        let b = Boundary::Interior {
            z: 0.0,
            temperature: t0,
            density: NZ / t0,
        };
        let s = solve(&p, &b, None).unwrap();
        let close = |x: f64, y: f64| ((x - y) / y).abs() < 1e-12;
        assert!(
            close(s.bottom.heat_flux / t0.sqrt(), w.bottom.heat_flux),
            "{t0}"
        );
        let (m, x) = (s.minimum.unwrap(), s.density_maximum.unwrap());
        assert!(
            close(m.z / t0, wm.z) && close(m.temperature / t0, wm.temperature),
            "{t0}"
        );
        assert!(close(x.density * t0, wx.density), "{t0}");
        let c = s.checks(s.default_top, 21).unwrap();
        assert!(c.failures().is_empty(), "{t0}: {:?}", c.failures());
    }
}

#[test]
fn from_interior_is_the_interior_solve_in_plain_numbers() {
    let p = example();
    let (z, t, n) = (0.5, 0.1, 1.6);
    let heights = [0.5, 0.7, 1.3, 3.0];
    let pts = profile::from_interior(&p, z, t, n, &heights).unwrap();
    let b = Boundary::Interior {
        z,
        temperature: t,
        density: n,
    };
    let s = solve(&p, &b, Some(3.0)).unwrap();
    for (pt, &h) in pts.iter().zip(&heights) {
        assert_eq!(*pt, s.at(h).unwrap());
    }
    assert_eq!(pts[0].temperature, t);
    assert!(profile::from_interior(&p, z, t, n, &[0.4]).is_err());
    assert!(profile::from_interior(&p, z, t, n, &[f64::NAN]).is_err());
    assert!(profile::from_interior(&p, z, -1.0, n, &[1.0]).is_err());
}

#[test]
fn the_default_top_lies_inside_the_computed_profile() {
    // d = 3, alpha = 0.99, Nz = 45, first Sonine: the mass above underflows (MAX_DEPTH) at
    // z = 0.060, below twice the minimum's height (0.107), which the default top used to be
    // (compute failed with "height 0.107 outside the computed profile").
    let r = compute(&Request {
        d: 3,
        alpha: 0.99,
        boundary: Boundary::Wall { nz: 45.0 },
        source: CoefficientSource::FirstSonine,
        reference: ReferenceChoice::Given(ReferenceSpec::FirstSonine),
        height: None,
        points: 11,
    })
    .unwrap();
    assert!(r.top <= r.solution.top());
    assert!(r.top > r.summary.z_min.unwrap());
}

#[test]
fn self_consistent_reference_changes_zeta0_and_the_profile() {
    let req = Request {
        d: 2,
        alpha: 0.9,
        boundary: wall(),
        source: CoefficientSource::Full,
        reference: ReferenceChoice::Given(ReferenceSpec::Hcs { terms: 6 }),
        height: None,
        points: 11,
    };
    let r = compute(&req).unwrap();
    let h = sonine::hcs::solve(2, 0.9, 6, 1.0).unwrap();
    assert_eq!(r.coefficients.zeta0, h.zeta0);
    let z = r.summary.z_min.unwrap();
    assert!((z - 0.3686).abs() > 1e-5 && (z - 0.3686).abs() < 1e-2);
    assert_eq!(
        ReferenceChoice::Given("hcs:6".parse::<ReferenceSpec>().unwrap()),
        req.reference
    );
    assert!("hcs:x".parse::<ReferenceSpec>().is_err() && "bogus".parse::<ReferenceSpec>().is_err());
}
