//! The open vibrated gas (Brey & Ruiz-Montero, "Heat flux in a granular gas", section 5) and its
//! integrator. What each group of tests stands on:
//!
//! - Integrator (exact and closed forms): the Dormand-Prince order conditions enumerated from the
//!   rooted trees; the harmonic oscillator, y' = -2 t y^2, a blow-up, and a final step clipped to
//!   the rounding of t1.
//! - Profiles against exact results: the elastic barometric profile n = Nz e^(-z); the
//!   light-column limit T = 1 + s z, q(0) = c Nz^2/(2 - s/2) (first order in the dissipation);
//!   q = mu* sqrt(T) at the minimum and q = kappa* sqrt(T) at the density maximum; the
//!   asymptotic laws far up (slope s, n ~ z^(-kappa*/mu*)); the exact scale invariance of
//!   interior data; the closed-form derivatives of s and kappa*/mu* for the error bars; a
//!   Gauss-Legendre quadrature of the mass and energy balances independent of both
//!   integrations. Self-consistency: the integration tolerance, interior data that reproduce the
//!   wall profile above them.
//! - Independent anchor: the worked example (d = 2, alpha = 0.9, Nz = 7) against the values of an
//!   independent prototype computation quoted in docs/profile.md (and the project's physics
//!   notes, section 10): kappa* = 1.0701633, mu* = 0.1795397 give z_m = 0.3686, T_m = 0.0771,
//!   n_max = 25.79 at z = 0.287, q(0) = 4.1537 to the quoted digits. No value in this file was
//!   taken from this code's output.
//! - Failures (each failed on the code before the checks were enforced): a collapse decided
//!   by a proof, not a temperature floor (scale invariance down to T = 1e-30); integration
//!   failures that are errors, not a "too large" flux; the shooting residual q(-inf); checks
//!   above their tolerances flag the verdict; error propagation with a failed re-solve keeps
//!   one-sided bars and flags it; typed errors and one-line CLI errors.

use sonine::coefficients::CoefficientSource;
use sonine::model::reference::zeta0_first_sonine;
use sonine::model::reference::ReferenceSpec;
use sonine::ode::{self, Options, Termination, A, B, BHAT, C};
use sonine::profile::{
    self, compute, solve, solve_with_tolerance, Boundary, CheckStatus, Parameters, ProfileCheck,
    Request,
};
use sonine::report::reference::ReferenceChoice;
use sonine::SonineError;

// ---------------------------------------------------------------- integrator

/// A rooted tree as its list of subtrees.
#[derive(Clone, Debug)]
struct Tree(Vec<Tree>);

impl Tree {
    fn order(&self) -> usize {
        1 + self.0.iter().map(Tree::order).sum::<usize>()
    }
    fn gamma(&self) -> f64 {
        self.order() as f64 * self.0.iter().map(Tree::gamma).product::<f64>()
    }
    /// Stage vector g_i(t) = prod over subtrees u of sum_j a_ij g_j(u).
    fn weights(&self) -> [f64; 7] {
        let mut v = [1.0; 7];
        for u in &self.0 {
            let gu = u.weights();
            for (i, vi) in v.iter_mut().enumerate() {
                *vi *= (0..6).map(|j| A[i][j] * gu[j]).sum::<f64>();
            }
        }
        v
    }
}

/// All rooted trees with n nodes (each once), as multisets of smaller trees.
fn trees(n: usize) -> Vec<Tree> {
    let mut by_order: Vec<Vec<Tree>> = vec![vec![], vec![Tree(vec![])]];
    for k in 2..=n {
        let mut out = Vec::new();
        fn rec(
            rem: usize,
            max: (usize, usize),
            cur: &mut Vec<Tree>,
            by: &[Vec<Tree>],
            out: &mut Vec<Tree>,
        ) {
            if rem == 0 {
                out.push(Tree(cur.clone()));
                return;
            }
            for size in (1..=rem.min(max.0)).rev() {
                for idx in 0..by[size].len() {
                    if (size, idx) > max {
                        continue;
                    }
                    cur.push(by[size][idx].clone());
                    rec(rem - size, (size, idx), cur, by, out);
                    cur.pop();
                }
            }
        }
        rec(
            k - 1,
            (k - 1, usize::MAX),
            &mut Vec::new(),
            &by_order,
            &mut out,
        );
        by_order.push(out);
    }
    by_order.swap_remove(n)
}

#[test]
fn dormand_prince_tableau_satisfies_its_order_conditions() {
    let counts: Vec<usize> = (1..=5).map(|n| trees(n).len()).collect();
    assert_eq!(counts, vec![1, 1, 2, 4, 9]);
    for (i, row) in A.iter().enumerate() {
        assert!((row.iter().sum::<f64>() - C[i]).abs() < 1e-15, "row {i}");
    }
    let phi = |b: &[f64; 7], t: &Tree| -> f64 {
        let g = t.weights();
        (0..7).map(|i| b[i] * g[i]).sum()
    };
    for n in 1..=5 {
        for t in trees(n) {
            let r = phi(&B, &t) - 1.0 / t.gamma();
            assert!(r.abs() < 1e-14, "b, order {n}, {t:?}: {r:e}");
            if n <= 4 {
                let r = phi(&BHAT, &t) - 1.0 / t.gamma();
                assert!(r.abs() < 1e-14, "bhat, order {n}, {t:?}: {r:e}");
            }
        }
    }
    // the embedded solution is of order 4 only, so the error estimate is not identically zero
    let worst = trees(5)
        .iter()
        .map(|t| (phi(&BHAT, t) - 1.0 / t.gamma()).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-4, "{worst}");
}

#[test]
fn integrator_is_accurate_on_known_solutions() {
    let o = Options::default(); // rtol 1e-12
    let never = |_: f64, _: &[f64; 2]| false;
    // harmonic oscillator over ten periods, forward
    let osc = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
    let t1 = 20.0 * std::f64::consts::PI;
    let tr = ode::integrate(&osc, 0.0, [1.0, 0.0], t1, &o, &never);
    assert_eq!(tr.termination, Termination::Reached);
    assert!((tr.last()[0] - 1.0).abs() < 1e-10 && tr.last()[1].abs() < 1e-10);
    // dense output between the steps, from partial steps
    for k in 0..200 {
        let t = t1 * (k as f64 + 0.37) / 200.0;
        let y = tr.eval(&osc, t).unwrap();
        assert!((y[0] - t.cos()).abs() < 1e-10, "t = {t}");
        assert!((y[1] + t.sin()).abs() < 1e-10, "t = {t}");
    }
    assert!(tr.eval(&osc, t1 + 1.0).is_none());
    // a crossing located to rounding: first zero of cos
    let (tz, _) = tr.crossing(&osc, &|_, y| y[0]).unwrap();
    assert!((tz - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{tz}");
    // backward integration of a nonlinear problem: y' = -2 t y^2, y = 1/(1 + t^2)
    let nl = |t: f64, y: &[f64; 1]| [-2.0 * t * y[0] * y[0]];
    let tr = ode::integrate(&nl, 3.0, [0.1], -4.0, &o, &|_, _| false);
    for t in [2.5, 0.0, -1.3, -4.0] {
        let y = tr.eval(&nl, t).unwrap()[0];
        assert!((y - 1.0 / (1.0 + t * t)).abs() < 1e-11, "t = {t}: {y}");
    }
    // a blow-up (y' = y^2, y = 1/(1 - t)) ends the integration before t = 1, not a panic
    let tr = ode::integrate(
        &|_t, y: &[f64; 1]| [y[0] * y[0]],
        0.0,
        [1.0],
        2.0,
        &o,
        &|_, _| false,
    );
    assert!(matches!(
        tr.termination,
        Termination::StepUnderflow | Termination::NonFinite | Termination::MaxSteps
    ));
    assert!(tr.end() < 1.0 && tr.end() > 0.999, "{}", tr.end());
    // a stop condition ends at the first accepted point where it holds
    let tr = ode::integrate(&osc, 0.0, [1.0, 0.0], t1, &o, &|_, y| y[0] < 0.0);
    assert_eq!(tr.termination, Termination::Stopped);
    assert!(tr.last()[0] < 0.0 && tr.end() < std::f64::consts::PI);
}

#[test]
fn a_final_step_clipped_to_rounding_is_not_an_underflow() {
    // y' = 1 from 0 with a first step of 1 towards t1 = 1 + 4 eps: the last step is clipped to
    // 4 eps, at the resolution of t. It ends the integration at t1 (it failed with
    // StepUnderflow when the underflow test also applied to the clipped final step).
    let o = Options {
        initial_step: Some(1.0),
        ..Options::default()
    };
    let t1 = 1.0 + 4.0 * f64::EPSILON;
    let tr = ode::integrate(&|_t, _y: &[f64; 1]| [1.0], 0.0, [0.0], t1, &o, &|_, _| {
        false
    });
    assert_eq!(tr.termination, Termination::Reached);
    assert_eq!(tr.end(), t1);
    assert!(
        (tr.last()[0] - t1).abs() <= 2.0 * f64::EPSILON,
        "{}",
        tr.last()[0]
    );
    // a genuine underflow (the blow-up of y' = y^2 at t = 1) is still one
    let tr = ode::integrate(
        &|_t, y: &[f64; 1]| [y[0] * y[0]],
        0.0,
        [1.0],
        1.0,
        &Options::default(),
        &|_, _| false,
    );
    assert_ne!(tr.termination, Termination::Reached);
}

// ---------------------------------------------------------------- profiles

const NZ: f64 = 7.0;

/// The worked example: the prototype's full-operator coefficients (docs/profile.md), d = 2,
/// alpha = 0.9, zeta0 from (2.7).
fn example() -> Parameters {
    Parameters::new(2, 1.0701633, 0.1795397, zeta0_first_sonine(2, 0.9).unwrap()).unwrap()
}

fn wall() -> Boundary {
    Boundary::Wall { nz: NZ }
}

/// |x - quoted| within half a unit of the quoted value's last digit.
fn to_quoted(x: f64, quoted: f64, decimals: i32) -> bool {
    (x - quoted).abs() <= 0.5 * 10f64.powi(-decimals)
}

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

// ---------------------------------------------------------------- command line

mod common;

fn run(args: &[&str]) -> (i32, String, String) {
    common::run(common::SONINE, args)
}

#[test]
fn cli_json_table_and_csv() {
    // alpha = 0.9 (not the default 0.8): the z_min anchor below is quoted at alpha = 0.9,
    // around the seed's first-Sonine reference (the default is the best cooling state)
    let (code, out, err) = run(&[
        "profile",
        "--alpha",
        "0.9",
        "--reference",
        "sonine1",
        "--json",
        "--points",
        "21",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "dim",
        "alpha",
        "nz",
        "coefficients",
        "kappa_star",
        "kappa_star_err",
        "mu_star",
        "mu_star_err",
        "zeta0",
        "q_bottom",
        "q_bottom_err",
        "z_min",
        "z_min_err",
        "temperature_min",
        "temperature_min_err",
        "z_density_max",
        "density_max",
        "q_at_z_min",
        "asymptotic_slope",
        "checks",
        "profile",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["coefficients"], "full");
    assert_eq!(v["profile"].as_array().unwrap().len(), 21);
    let first = &v["profile"][0];
    assert_eq!(first["temperature"], 1.0);
    assert_eq!(first["density"], 7.0);
    assert!(to_quoted(v["z_min"].as_f64().unwrap(), 0.3686, 4));
    assert!(v["checks"]["mass_balance"].as_f64().unwrap() < 1e-10);
    assert!(v["checks"]["far_flux"].as_f64().unwrap() < 1e-12);
    assert_eq!(v["verdict"]["status"], "checked");
    assert_eq!(v["verdict"]["flags"].as_array().unwrap().len(), 0);
    // same inputs, same bytes
    assert_eq!(
        run(&[
            "profile",
            "--alpha",
            "0.9",
            "--reference",
            "sonine1",
            "--json",
            "--points",
            "21"
        ])
        .1,
        out
    );
    // a light column: no density maximum above the wall -> null
    let (_, out, _) = run(&[
        "profile",
        "--json",
        "--nz",
        "0.1",
        "--coefficients",
        "first_sonine",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["z_density_max"].is_null() && v["z_min"].is_null());
    assert!(v["z_min_err"].is_null());
    // interior data
    let (code, out, err) = run(&["profile", "--json", "--from", "0.5:0.1:1.6"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["nz"].is_null());
    assert_eq!(v["boundary"]["kind"], "interior");
    assert_eq!(v["profile"][0]["z"], 0.5);
    // table fits 100 columns, CSV has the profile
    let (code, out, _) = run(&["profile", "--coefficients", "first_sonine"]);
    assert_eq!(code, 0);
    assert!(out.lines().all(|l| l.chars().count() <= 100), "{out}");
    assert!(out.contains("T~ at the minimum") && !out.contains("e0"));
    assert!(out.contains("verdict: checked") && !out.contains("FLAGGED"));
    let (code, out, _) = run(&["profile", "--csv", "--points", "5"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.trim_end().lines().collect();
    assert_eq!(lines[0], "z,temperature,density,heat_flux");
    assert_eq!(lines.len(), 6);
}

#[test]
fn cli_flags_a_failed_error_propagation() {
    // d = 3, alpha = 0.25 (sonine1): some re-solves at kappa* +- and mu* +- its error bar fail
    // to working precision, so those sides of the bars have no profile. The output says so
    // (before: every bar null, exit 0, nothing flagged). The point was alpha = 0.2 until the
    // polar Gauss rule moved the last bits of kappa*, mu*: there the shooting's own solve is at the
    // edge of working precision (dq(top)/dq(bottom) = 1.2e7, q(top) 3.3e-8 of q(bottom) against
    // the 1e-8 tolerance) and now fails as a whole, a one-line error; 0.21..0.25 keep the
    // flagged-propagation case this test is about.
    let (code, out, err) = run(&[
        "profile",
        "--dim",
        "3",
        "--alpha",
        "0.25",
        "--reference",
        "sonine1",
        "--json",
        "--points",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["verdict"]["status"], "flagged");
    let flags = v["verdict"]["flags"].as_array().unwrap();
    assert!(
        flags[0]
            .as_str()
            .unwrap()
            .contains("error propagation, solve at kappa* "),
        "{flags:?}"
    );
    // with the total bars (the reference part included) the kappa* - and mu* + re-solves fail:
    // those contributions are one-sided, and the verdict (not a silent exit 0) says why
    assert!(flags.len() >= 2, "{flags:?}");
    assert!(v["kappa_star_err"].as_f64().unwrap() > 0.0);
    let (_, out, _) = run(&[
        "profile",
        "--dim",
        "3",
        "--alpha",
        "0.25",
        "--reference",
        "sonine1",
        "--points",
        "3",
    ]);
    assert!(out.starts_with("# FLAGGED") || out.lines().nth(1).unwrap().starts_with("# FLAGGED"));
    assert!(out.contains("verdict: FLAGGED"), "{out}");
}

#[test]
fn cli_bad_input_is_one_line() {
    for args in [
        &["profile", "--nz", "0"][..],
        &["profile", "--nz", "-2"],
        &["profile", "--alpha", "1.5"],
        &["profile", "--alpha", "0"],
        &["profile", "--dim", "4"],
        &["profile", "--from", "0.1:0:3"],
        &["profile", "--from", "0.1:-1:3"],
        &["profile", "--from", "0.1:1"],
        &["profile", "--from", "x:1:1"],
        &["profile", "--from", "0.1:1:1", "--nz", "3"],
        &["profile", "--json", "--csv"],
        &["profile", "--coefficients", "bogus"],
        &["profile", "--reference", "bogus"],
        &["profile", "--reference", "hcs:1"],
        &["profile", "--points", "1"],
        &["profile", "--height", "-1"],
        &["profile", "--dim", "2", "--alpha", "0.2"],
        &[
            "profile",
            "--alpha",
            "0.2",
            "--coefficients",
            "first_sonine",
        ],
    ] {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}
