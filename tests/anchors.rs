//! Physics anchors (docs/theory.md sections 2, 3, 6 and 7): exact identities between the full
//! Galerkin operator and closed forms, and hydrodynamic eigenvalues of an independent source.
//!
//! Kind: exact identities (items 1, 2 and 4) and independent anchors (item 3: the eigenvalues of
//! the physics brief, computed by an independent prototype and confirmed by the brute-force
//! quadrature of tests/independent_quadrature.rs). No value is pasted from this code's output.
//!
//! 1. At alpha = 1/sqrt(2) the first-Sonine a2 of the seed's (2.6) vanishes (factor 1 - 2 alpha^2),
//!    so chi is the Maxwellian and (2.7) is its exact cooling rate. Then the l = 1 block with
//!    N = 2 (n = 0: momentum, n = 1: heat flux) decouples: Lambda^(1)_10 = 0, the momentum
//!    projection is trivial and the Green-Kubo solves reduce to the one-function equations of the
//!    standard first Sonine approximation. kappa* and mu* at N = 2 and eta* at N = 1 (the l = 2
//!    block with n = 0 only) must equal its closed forms exactly. mu* agreeing also fixes the
//!    normalisation mu* = mu~/kappa~0 (the seed's (4.2) read literally would double it).
//! 2. The N = 1 viscosity and the diagonal collision frequencies equal the first-Sonine ones at
//!    every alpha: both are linear in a2 in the same way, and the viscosity source does not
//!    depend on a2.
//! 3. Hydrodynamic eigenvalues with first-Sonine chi, alpha = 0.8, N = 6: density 0 and momentum
//!    +zeta0/2 exactly (conservation), temperature -0.2995157 (d = 3) and -0.2235782 (d = 2).
//! 4. The energy balance of chi = M (1 + a2 S2), zeta0 = -(2/d) int c^2 J[chi, chi], assembled
//!    exactly, is the seed's (2.7) times 1 + 3 a2/16 + 9 a2^2/1024 for every a2 (docs/theory.md
//!    section 2: the pair average of |g|^3, computed by hand in centre-of-mass variables): (2.7)
//!    is its linearisation in a2.

use sonine::collision::{assemble, gauss::GaussEngine, Assembly, AssemblyRequest};
use sonine::model::reference::ReferenceState;
use sonine::references::{first_sonine, nu0};
use sonine::spectrum;
use sonine::transport::{raw, Quantities};
use std::f64::consts::FRAC_1_SQRT_2;

/// (kappa*, mu*, eta*) from the full operator at basis size N, theta = 1, with the exact Gauss
/// engine; None for a quantity not requested or without a plateau. The one place that calls
/// the library's transport function.
fn coefficients(
    chi: &ReferenceState,
    n: usize,
    q: Quantities,
) -> (Option<f64>, Option<f64>, Option<f64>) {
    let t = raw(chi, n, 1.0, &q, None, &GaussEngine::default()).unwrap();
    let v = |c: Option<sonine::transport::Coefficient>| c.and_then(|c| c.value());
    (v(t.kappa), v(t.mu), v(t.eta))
}

const HEAT: Quantities = Quantities {
    kappa: true,
    mu: true,
    eta: false,
};
const SHEAR: Quantities = Quantities {
    kappa: false,
    mu: false,
    eta: true,
};

fn blocks(d: usize, alpha: f64, ls: &[usize], n: usize) -> Assembly {
    let req = AssemblyRequest::first_sonine(d, alpha, ls, n).unwrap();
    assemble(&req, &GaussEngine::default()).unwrap()
}

#[test]
fn first_sonine_is_exact_where_a2_vanishes() {
    let alpha = FRAC_1_SQRT_2;
    for d in [2, 3] {
        let chi = ReferenceState::first_sonine(d, alpha).unwrap();
        // 1 - 2 alpha^2 is zero up to the rounding of alpha
        assert!(chi.a[0].abs() < 1e-15, "d={d}: a2 = {:e}", chi.a[0]);
        let fs = first_sonine(d, alpha).unwrap();
        let (kappa, mu, _) = coefficients(&chi, 2, HEAT);
        let (_, _, eta) = coefficients(&chi, 1, SHEAR);
        let (kappa, mu, eta) = (kappa.unwrap(), mu.unwrap(), eta.unwrap());
        println!(
            "d={d}: kappa* {kappa:.15} vs {:.15}, mu* {mu:.15} vs {:.15}, eta* {eta:.15} vs {:.15}",
            fs.kappa_star, fs.mu_star, fs.eta_star
        );
        assert!((kappa - fs.kappa_star).abs() < 1e-12, "d={d}: kappa*");
        assert!((mu - fs.mu_star).abs() < 1e-12, "d={d}: mu*");
        assert!((eta - fs.eta_star).abs() < 1e-12, "d={d}: eta*");
        // the mechanism: with chi = M the momentum function is an exact eigenvector of the
        // N = 2 block (Lambda^(1)_10 = 0), so nothing couples it to the heat-flux function
        let a = blocks(d, alpha, &[1], 2);
        let l1 = &a.block(1).unwrap().lambda;
        assert!(
            l1[(1, 0)].abs() < 1e-14,
            "d={d}: Lambda_10 = {:e}",
            l1[(1, 0)]
        );
        assert!(
            l1[(0, 1)].abs() < 1e-14,
            "d={d}: Lambda_01 = {:e}",
            l1[(0, 1)]
        );
    }
}

/// At every alpha the diagonal elements equal the first-Sonine collision frequencies,
/// -A^(1)_11 = nu0 nu_kappa* and -A^(2)_00 = nu0 nu_eta*, and eta* at N = 1 equals the
/// first-Sonine eta*. (kappa*, mu* at N = 2 do not for a2 != 0: there the momentum function is
/// no longer an eigenvector and its projection changes the heat-flux source at order a2.)
#[test]
fn first_sonine_collision_frequencies_at_every_alpha() {
    for d in [2, 3] {
        let nu = nu0(d).unwrap();
        for alpha in [0.2, 0.5, 0.8, 0.95, 1.0] {
            let fs = first_sonine(d, alpha).unwrap();
            let a = blocks(d, alpha, &[1, 2], 2);
            let a11 = a.block(1).unwrap().collision[(1, 1)];
            let a00 = a.block(2).unwrap().collision[(0, 0)];
            assert!(
                (-a11 / nu - fs.nu_kappa_star).abs() < 1e-12,
                "d={d} alpha={alpha}: -A11/nu0 = {} vs nu_kappa* = {}",
                -a11 / nu,
                fs.nu_kappa_star
            );
            assert!(
                (-a00 / nu - fs.nu_eta_star).abs() < 1e-12,
                "d={d} alpha={alpha}: -A00/nu0 = {} vs nu_eta* = {}",
                -a00 / nu,
                fs.nu_eta_star
            );
            let chi = ReferenceState::first_sonine(d, alpha).unwrap();
            let eta = coefficients(&chi, 1, SHEAR).2.unwrap();
            assert!(
                (eta - fs.eta_star).abs() < 1e-12,
                "d={d} alpha={alpha}: eta* {eta} vs {}",
                fs.eta_star
            );
        }
    }
}

/// (density, temperature, momentum) eigenvalues and zeta0 for first-Sonine chi at basis size N.
fn hydrodynamic(d: usize, alpha: f64, n: usize) -> (f64, f64, f64, f64) {
    let a = blocks(d, alpha, &[0, 1], n);
    let modes = |l: usize| {
        let ev = spectrum::eigenvalues(&a.block(l).unwrap().lambda).unwrap();
        spectrum::hydrodynamic_modes(l, &ev, a.zeta0)
    };
    let (m0, m1) = (modes(0), modes(1));
    for m in m0.iter().chain(&m1) {
        assert!(m.found[1].abs() < 1e-12, "complex hydrodynamic mode {m:?}");
    }
    (m0[0].found[0], m0[1].found[0], m1[0].found[0], a.zeta0)
}

#[test]
fn hydrodynamic_eigenvalues_pinned() {
    // (d, temperature eigenvalue, zeta0/2), printed to 7 digits
    for (d, temperature, half_zeta0) in [(3, -0.2995157, 0.3000860), (2, -0.2235782, 0.2246685)] {
        let (dens, temp, mom, zeta0) = hydrodynamic(d, 0.8, 6);
        println!("d={d}: density {dens:e}, temperature {temp:.10}, momentum {mom:.10}");
        assert!(
            (0.5 * zeta0 - half_zeta0).abs() < 5e-8,
            "d={d}: zeta0/2 = {}",
            0.5 * zeta0
        );
        assert!(dens.abs() < 1e-12, "d={d}: density {dens:e}");
        assert!(
            (mom - 0.5 * zeta0).abs() < 1e-12,
            "d={d}: momentum {mom} vs zeta0/2 = {}",
            0.5 * zeta0
        );
        assert!(
            (temp - temperature).abs() < 5e-8,
            "d={d}: temperature {temp:.10} vs {temperature}"
        );
    }
}

/// Item 4: zeta0 = 2 F_1/G_1 from the exact l = 0 collision tensor, with F_1 = <phi_1, J[chi, chi]>
/// and G_1 = <phi_1, div(c chi)>, against (2.7) with the a2 factor completed to second order,
/// for values of a2 that need not be the first-Sonine one.
#[test]
fn energy_balance_is_2_7_plus_a_quadratic_term() {
    use sonine::hcs::CollisionTensor;
    use sonine::model::reference::zeta0_linear;
    for d in [2, 3] {
        for alpha in [0.3, 0.8, 0.95] {
            let t = CollisionTensor::new(d, alpha, 2, 1.0).unwrap();
            let pref = zeta0_linear(d, alpha, 0.0).unwrap();
            for a2 in [-0.2, -0.01, 0.05, 0.3] {
                let chi = [1.0, 0.0, a2];
                let z = 2.0 * t.collision(&chi)[1] / t.drift(&chi)[1];
                let want = pref * (1.0 + 3.0 * a2 / 16.0 + 9.0 * a2 * a2 / 1024.0);
                assert!(
                    (z / want - 1.0).abs() < 1e-13,
                    "d={d} alpha={alpha} a2={a2}: {z} vs {want}"
                );
                // and the linear (2.7) alone misses the quadratic term
                let lin = zeta0_linear(d, alpha, a2).unwrap();
                assert!((z - lin).abs() > 0.5 * pref * 9.0 * a2 * a2 / 1024.0);
            }
        }
    }
}
