//! Hydrodynamic modes at finite wavenumber: the spectrum of Lambda - i k c_z (seed (2.19)).
//!
//! Kind: exact identities (the streaming matrix against direct quadrature, the elastic branches
//! against Navier-Stokes to third order, followed values as eigenvalues, NS crossings against
//! their closed forms, perturbative k^2 coefficients against small-k eigenvalues and the
//! Green-Kubo solve), independent anchors (the thresholds quoted for an independent prototype,
//! shear k_c = 1.1071 kinetic and 1.0982 NS, and its Burnett gap of about 0.006), and
//! self-consistency (a study's error bars against a much larger basis of the same code).

use faer::c64;
use sonine::collision::{assemble, gauss::GaussEngine, Assembly};
use sonine::hcs::self_consistent_reference;
use sonine::model::basis::{laguerre_exponent, Laguerre};
use sonine::model::reference::ReferenceState;
use sonine::modes::cz::{cz_angular, cz_matrix, cz_radial, index};
use sonine::modes::ns::{self, NsCoefficients};
use sonine::modes::run::{assembly_request, ns_coefficients};
use sonine::modes::*;
use sonine::quadrature::{gauss_laguerre, gauss_legendre};
use sonine::SonineError;
use std::f64::consts::PI;

fn asm(refs: &ReferenceState, n: usize, lmax: usize, theta: f64) -> Assembly {
    assemble(
        &assembly_request(refs, n, lmax, theta),
        &GaussEngine::default(),
    )
    .unwrap()
}

// ---------------------------------------------------------------------------------------------
// c_z matrix
// ---------------------------------------------------------------------------------------------

#[test]
fn cz_is_symmetric_and_couples_only_neighbouring_l() {
    for d in [2, 3] {
        for sector in [Sector::Longitudinal, Sector::Shear] {
            for theta in [1.0, 2.5] {
                let (nb, lmax) = (5, 4);
                let c = cz_matrix(d, sector, nb, lmax, theta).unwrap();
                let m = sector.m();
                for l1 in m..=lmax {
                    for l2 in m..=lmax {
                        for n1 in 0..nb {
                            for n2 in 0..nb {
                                let (i, j) = (index(sector, nb, l1, n1), index(sector, nb, l2, n2));
                                assert_eq!(c[(i, j)], c[(j, i)], "d={d} {sector:?}");
                                if l1.abs_diff(l2) != 1 || n1.abs_diff(n2) > 1 {
                                    assert_eq!(c[(i, j)], 0.0);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Direction-dependent part Y(c^) of a real orthonormal harmonic, built from explicit
/// Legendre functions (d = 3) or cos/sin (d = 2), normalised numerically below.
fn harmonic(d: usize, l: usize, m: usize, mu: f64, phi: f64) -> f64 {
    if d == 2 {
        return if m == 0 {
            (l as f64 * phi).cos()
        } else {
            (l as f64 * phi).sin()
        };
    }
    // P_l and P_l' by recurrence
    let (mut p0, mut p1) = (1.0, mu);
    let (mut d0, mut d1) = (0.0, 1.0);
    if l == 0 {
        return if m == 0 { 1.0 } else { 0.0 };
    }
    for j in 1..l {
        let jf = j as f64;
        let p2 = ((2.0 * jf + 1.0) * mu * p1 - jf * p0) / (jf + 1.0);
        let d2 = d0 + (2.0 * jf + 1.0) * p1;
        p0 = p1;
        p1 = p2;
        d0 = d1;
        d1 = d2;
    }
    if m == 0 {
        p1
    } else {
        (1.0 - mu * mu).sqrt() * d1 * phi.cos()
    }
}

/// <phi_(n1,l1,m), c_z psi_(n2,l2,m)> by a direct product quadrature over the velocity space
/// (radial Gauss-Laguerre in c^2/theta, Gauss-Legendre in cos(theta), trapezoid in phi),
/// with the basis functions evaluated from their definitions.
fn cz_direct(
    d: usize,
    m: usize,
    (n1, l1): (usize, usize),
    (n2, l2): (usize, usize),
    theta: f64,
) -> f64 {
    let df = d as f64;
    let kn = (2.0 * PI.powf(df / 2.0)).sqrt();
    let lag1 = Laguerre::new(n1 + 1, laguerre_exponent(d, l1)).unwrap();
    let lag2 = Laguerre::new(n2 + 1, laguerre_exponent(d, l2)).unwrap();
    let radial = gauss_laguerre(30, df / 2.0 - 1.0).unwrap();
    let nphi = 64;
    let ang: Vec<(f64, f64, f64)> = if d == 3 {
        let gl = gauss_legendre(30).unwrap();
        let mut v = Vec::new();
        for (&mu, &w) in gl.nodes.iter().zip(&gl.weights) {
            for j in 0..nphi {
                let phi = 2.0 * PI * j as f64 / nphi as f64;
                v.push((mu, phi, w * 2.0 * PI / nphi as f64));
            }
        }
        v
    } else {
        (0..nphi)
            .map(|j| {
                let phi = 2.0 * PI * j as f64 / nphi as f64;
                (phi.cos(), phi, 2.0 * PI / nphi as f64)
            })
            .collect()
    };
    let norm = |l: usize| -> f64 {
        ang.iter()
            .map(|&(mu, phi, w)| w * harmonic(d, l, m, mu, phi).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let (y1n, y2n) = (norm(l1), norm(l2));
    let mut s = 0.0;
    let (mut v1, mut v2) = (vec![0.0; n1 + 1], vec![0.0; n2 + 1]);
    for (&x, &wx) in radial.nodes.iter().zip(&radial.weights) {
        // x = c^2/theta; c^(d-1) dc e^(-c^2/theta) = theta^(d/2) x^(d/2-1) e^(-x) dx / 2
        let u = x.sqrt(); // c/sqrt(theta)
        let c = u * theta.sqrt();
        lag1.values(x, &mut v1);
        lag2.values(x, &mut v2);
        let r1 = kn * u.powi(l1 as i32) * v1[n1];
        let r2 = kn * u.powi(l2 as i32) * v2[n2];
        // trial prefactor theta^(-d/2) pi^(-d/2) (its Gaussian is in the rule)
        let radial_w = wx * 0.5 * theta.powf(df / 2.0) * theta.powf(-df / 2.0) * PI.powf(-df / 2.0);
        for &(mu, phi, w) in &ang {
            let y1 = harmonic(d, l1, m, mu, phi) / y1n;
            let y2 = harmonic(d, l2, m, mu, phi) / y2n;
            s += radial_w * w * r1 * y1 * c * mu * r2 * y2;
        }
    }
    s
}

/// (d, m, (n', l'), (n, l)): element <phi_(n'l'm), c_z psi_(nlm)>.
type Case = (usize, usize, (usize, usize), (usize, usize));

#[test]
fn cz_elements_match_direct_quadrature() {
    let cases: &[Case] = &[
        (3, 0, (0, 1), (0, 0)),
        (3, 0, (0, 1), (1, 0)),
        (3, 0, (2, 1), (3, 0)),
        (3, 0, (1, 3), (1, 2)),
        (3, 0, (3, 2), (4, 3)),
        (3, 1, (0, 2), (0, 1)),
        (3, 1, (2, 2), (3, 1)),
        (3, 1, (1, 4), (1, 3)),
        (2, 0, (0, 1), (0, 0)),
        (2, 0, (1, 1), (2, 0)),
        (2, 0, (2, 3), (2, 2)),
        (2, 1, (0, 2), (1, 1)),
        (2, 1, (3, 4), (3, 3)),
    ];
    for &theta in &[1.0, 2.0] {
        for &(d, m, a, b) in cases {
            let sector = if m == 0 {
                Sector::Longitudinal
            } else {
                Sector::Shear
            };
            let c = cz_matrix(d, sector, 6, 5, theta).unwrap();
            let got = c[(index(sector, 6, a.1, a.0), index(sector, 6, b.1, b.0))];
            let want = cz_direct(d, m, a, b, theta);
            assert!(
                (got - want).abs() < 1e-12,
                "d={d} m={m} {a:?}<-{b:?} theta={theta}: {got} vs {want}"
            );
            // and an element that must vanish
            let zero = cz_direct(d, m, (a.0 + 3, a.1), b, theta);
            assert!(
                zero.abs() < 1e-12,
                "d={d} m={m} {a:?}<-{b:?} theta={theta}: {zero}"
            );
        }
    }
    // the factorised form
    assert!((cz_radial(3, 0, 0, 0) - 1.5f64.sqrt()).abs() < 1e-15);
    assert!((cz_angular(3, 0, 0).unwrap() - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Elastic limit: kinetic branches against Navier-Stokes
// ---------------------------------------------------------------------------------------------

fn branch_value(f: &Followed, name: BranchName, i: usize) -> c64 {
    f.branches
        .iter()
        .find(|b| b.name == name)
        .unwrap_or_else(|| panic!("no branch {name:?}"))
        .values[i]
        .unwrap()
}

#[test]
fn elastic_branches_agree_with_navier_stokes_to_third_order() {
    for d in [2, 3] {
        let refs = ReferenceState::first_sonine(d, 1.0).unwrap();
        let a = asm(&refs, 6, 4, 1.0);
        let t = ns_coefficients(&a, &refs).unwrap().unwrap();
        assert!(t.mu.abs() < 1e-12);
        let ks = [0.01, 0.02];
        for sector in [Sector::Longitudinal, Sector::Shear] {
            let op = ModeOperator::new(&a, sector, 4).unwrap();
            let p = op.pencil();
            let ex = expand(&p, &op.start_modes().unwrap()).unwrap();
            let np = ns::pencil(d, sector, 0.0, &t);
            let nex = expand(&np, &ns::start_modes(sector, 0.0)).unwrap();
            let names: Vec<BranchName> = ex.iter().map(|e| e.name).collect();
            match sector {
                Sector::Longitudinal => {
                    for n in [
                        BranchName::Heat,
                        BranchName::SoundPlus,
                        BranchName::SoundMinus,
                    ] {
                        assert!(names.contains(&n), "d={d}: {names:?}");
                    }
                }
                Sector::Shear => assert_eq!(names, vec![BranchName::Shear]),
            }
            // small-k coefficients: sound speed sqrt((d+2)/(2d)), equal k^2 coefficients
            let cs = ((d as f64 + 2.0) / (2.0 * d as f64)).sqrt();
            for e in &ex {
                let f = nex.iter().find(|x| x.name == e.name).unwrap();
                let c1 = match e.name {
                    BranchName::SoundPlus => cs,
                    BranchName::SoundMinus => -cs,
                    _ => 0.0,
                };
                assert!(
                    (e.lambda1 - c64::new(0.0, c1)).norm() < 1e-12,
                    "{:?}",
                    e.name
                );
                assert!(
                    (e.lambda2 - f.lambda2).norm() < 1e-10 * f.lambda2.norm(),
                    "d={d} {:?}: {} vs {}",
                    e.name,
                    e.lambda2,
                    f.lambda2
                );
            }
            let fk = follow(&p, &ex, &ks, &FollowOptions::default(), None).unwrap();
            let fns = follow(&np, &nex, &ks, &FollowOptions::default(), None).unwrap();
            for e in &ex {
                let diff: Vec<f64> = (0..2)
                    .map(|i| (branch_value(&fk, e.name, i) - branch_value(&fns, e.name, i)).norm())
                    .collect();
                // O(k^3): doubling k multiplies the difference by 8 for sound (odd in k) and
                // by 16 for the heat and shear modes (even in k, O(k^4))
                assert!(
                    diff[1] < 0.5 * ks[1].powi(3),
                    "d={d} {:?}: {diff:?}",
                    e.name
                );
                let ratio = diff[1] / diff[0];
                let want = match e.name {
                    BranchName::SoundPlus | BranchName::SoundMinus => 8.0,
                    _ => 16.0,
                };
                assert!(
                    (ratio - want).abs() < 0.05 * want,
                    "d={d} {:?}: difference not O(k^3): {diff:?}",
                    e.name
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Inelastic, self-consistent HCS: k^2 coefficients against Green-Kubo and Navier-Stokes
// ---------------------------------------------------------------------------------------------

struct Hcs {
    asm: Assembly,
    t: NsCoefficients,
}

fn hcs_d3_09(lmax: usize) -> Hcs {
    let refs = self_consistent_reference(3, 0.9, 6, 1.0).unwrap();
    let a = asm(&refs, 8, lmax, 1.0);
    let t = ns_coefficients(&a, &refs).unwrap().unwrap();
    Hcs { asm: a, t }
}

fn expansions(h: &Hcs, sector: Sector, lmax: usize) -> (Vec<Expansion>, Vec<Expansion>) {
    let op = ModeOperator::new(&h.asm, sector, lmax).unwrap();
    let ex = expand(&op.pencil(), &op.start_modes().unwrap()).unwrap();
    let nex = expand(
        &ns::pencil(3, sector, h.asm.zeta0, &h.t),
        &ns::start_modes(sector, h.asm.zeta0),
    )
    .unwrap();
    (ex, nex)
}

fn get(v: &[Expansion], n: BranchName) -> &Expansion {
    v.iter().find(|e| e.name == n).unwrap()
}

#[test]
fn hcs_k2_coefficients_against_green_kubo_and_navier_stokes() {
    let h = hcs_d3_09(2);
    let (sx, _) = expansions(&h, Sector::Shear, 2);
    let shear = get(&sx, BranchName::Shear);
    assert!((shear.lambda0.re - 0.5 * h.asm.zeta0).abs() < 1e-13);
    let rel = (shear.lambda2.re + h.t.eta).abs() / h.t.eta;
    assert!(
        rel < 1e-6,
        "shear k^2 {} vs -eta~ {}: {rel:e}",
        shear.lambda2,
        h.t.eta
    );
    let (lx, lns) = expansions(&h, Sector::Longitudinal, 2);
    for n in [BranchName::Density, BranchName::Momentum] {
        let (a, b) = (get(&lx, n).lambda2.re, get(&lns, n).lambda2.re);
        assert!(((a - b) / b).abs() < 1e-4, "{n:?}: {a} vs NS {b}");
    }
    let gap = get(&lx, BranchName::Temperature).lambda2.re
        - get(&lns, BranchName::Temperature).lambda2.re;
    // the Burnett-order cooling contribution (about 0.006 at alpha = 0.9)
    assert!((gap - 0.006).abs() < 5e-4, "temperature gap {gap}");
    // the expansion does not depend on l > 2
    let h4 = hcs_d3_09(4);
    let (lx4, _) = expansions(&h4, Sector::Longitudinal, 4);
    for e in &lx {
        let e4 = get(&lx4, e.name);
        assert!((e.lambda2 - e4.lambda2).norm() < 1e-12 * e.lambda2.norm());
    }
}

/// The perturbative k^2 coefficients against eigenvalues at small k (Richardson on
/// (lambda(k) - lambda0)/k^2, whose next term is O(k^2)).
#[test]
fn k2_coefficients_match_small_k_eigenvalues() {
    let refs = self_consistent_reference(2, 0.8, 4, 1.0).unwrap();
    let a = asm(&refs, 6, 3, 1.0);
    for sector in [Sector::Longitudinal, Sector::Shear] {
        let op = ModeOperator::new(&a, sector, 3).unwrap();
        let p = op.pencil();
        let ex = expand(&p, &op.start_modes().unwrap()).unwrap();
        let (k1, k2) = (2e-3, 4e-3);
        let f = follow(&p, &ex, &[k1, k2], &FollowOptions::default(), None).unwrap();
        for e in &ex {
            let q = |i: usize, k: f64| (branch_value(&f, e.name, i) - e.lambda0) / (k * k);
            let rich = (4.0 * q(0, k1) - q(1, k2)) / 3.0;
            assert!(
                (rich - e.lambda2).norm() < 1e-6 * (1.0 + e.lambda2.norm()),
                "{:?}: fit {rich} vs PT {}",
                e.name,
                e.lambda2
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Branch following and critical wavenumbers
// ---------------------------------------------------------------------------------------------

/// The NS critical wavenumbers found by following the NS pencil equal the closed forms.
#[test]
fn followed_ns_crossings_equal_closed_form_thresholds() {
    let t = NsCoefficients {
        kappa: 0.51,
        mu: 0.056,
        eta: 0.131,
    };
    for d in [2, 3] {
        let zeta0 = 0.3;
        for (sector, name, want) in [
            (
                Sector::Shear,
                BranchName::Shear,
                ns::shear_threshold(zeta0, &t).unwrap(),
            ),
            (
                Sector::Longitudinal,
                BranchName::Momentum,
                ns::longitudinal_threshold(d, zeta0, &t).unwrap(),
            ),
        ] {
            let p = ns::pencil(d, sector, zeta0, &t);
            let ex = expand(&p, &ns::start_modes(sector, zeta0)).unwrap();
            let f = follow(&p, &ex, &[3.0], &FollowOptions::default(), None).unwrap();
            let b = f.branches.iter().find(|b| b.name == name).unwrap();
            let c = b.crossings.iter().find(|c| !c.rising).unwrap();
            assert!(
                (c.k - want).abs() < 1e-11,
                "d={d} {name:?}: {} vs {want}",
                c.k
            );
        }
    }
}

/// Every followed value is an eigenvalue of the matrix at that k; density and temperature meet
/// at an exceptional point where sound+ and sound- are born as a conjugate pair.
#[test]
fn followed_branches_are_eigenvalues_and_exceptional_point_is_reported() {
    let h = hcs_d3_09(3);
    let op = ModeOperator::new(&h.asm, Sector::Longitudinal, 3).unwrap();
    let p = op.pencil();
    let ex = expand(&p, &op.start_modes().unwrap()).unwrap();
    let ks: Vec<f64> = (0..=12).map(|i| 0.05 * i as f64).collect();
    let f = follow(&p, &ex, &ks, &FollowOptions::default(), None).unwrap();
    for b in &f.branches {
        for (k, v) in f.ks.iter().zip(&b.values) {
            let Some(v) = v else { continue };
            let ev = op.eigenvalues(*k).unwrap();
            let dmin = ev
                .iter()
                .map(|e| (e - v).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(dmin < 1e-10, "{:?} at k={k}: {v} not an eigenvalue", b.name);
        }
    }
    let by = |n: BranchName| f.branches.iter().find(|b| b.name == n).unwrap();
    let (rho, th) = (by(BranchName::Density), by(BranchName::Temperature));
    let (kr, kt) = (rho.lost_at.unwrap(), th.lost_at.unwrap());
    assert!((kr - kt).abs() < 1e-6, "{kr} {kt}");
    assert!(by(BranchName::Momentum).lost_at.is_none());
    let (sp, sm) = (by(BranchName::SoundPlus), by(BranchName::SoundMinus));
    assert!(sp.born_at > kr && sp.born_at - kr < 1e-5);
    for (a, b) in sp.values.iter().zip(&sm.values) {
        match (a, b) {
            (Some(a), Some(b)) => {
                assert!(a.im > 0.0 && (a - b.conj()).norm() < 1e-10);
            }
            (None, None) => {}
            _ => panic!("sound pair incomplete"),
        }
    }
    // the NS exceptional point of the same operator is close (modes agree at O(k^2))
    let np = ns::pencil(3, Sector::Longitudinal, h.asm.zeta0, &h.t);
    let nex = expand(&np, &ns::start_modes(Sector::Longitudinal, h.asm.zeta0)).unwrap();
    let fns = follow(&np, &nex, &ks, &FollowOptions::default(), None).unwrap();
    let kn = fns
        .branches
        .iter()
        .find(|b| b.name == BranchName::Density)
        .unwrap()
        .lost_at
        .unwrap();
    assert!((kn - kr).abs() < 1e-3, "kinetic EP {kr} vs NS {kn}");
}

/// Kinetic thresholds against the values quoted for an independent prototype (d = 3,
/// alpha = 0.9, hcs:6, N = 8): shear 1.1071 kinetic against 1.0982 NS.
#[test]
fn shear_threshold_lies_one_percent_above_navier_stokes() {
    let h = hcs_d3_09(4);
    let r = from_assembly(
        &h.asm,
        &self_consistent_reference(3, 0.9, 6, 1.0).unwrap(),
        4,
        &[0.5, 1.0],
        &FollowOptions::default(),
    )
    .unwrap();
    let s = r.critical.shear;
    let (kin, nsv) = (s.kinetic.unwrap(), s.ns.unwrap());
    assert!((kin - 1.1071).abs() < 2e-4, "{kin}");
    assert!((nsv - 1.0982).abs() < 1e-4, "{nsv}");
    let l = r.critical.longitudinal;
    let want = (3.0 * h.asm.zeta0 / (4.0 * (h.t.kappa - h.t.mu))).sqrt();
    assert!((l.ns.unwrap() - want).abs() < 1e-14);
    assert!(l.kinetic.unwrap() > 0.5 * want && l.kinetic.unwrap() < 1.5 * want);
    assert!(r.burnett_cooling.unwrap() > 0.0);
}

/// theta = 1.5 and theta = 1 give the same shear threshold up to the truncation error.
#[test]
fn theta_scaling_of_cz_keeps_the_threshold() {
    let refs = self_consistent_reference(3, 0.9, 6, 1.0).unwrap();
    let mut kc = Vec::new();
    for theta in [1.0, 1.5] {
        let a = asm(&refs, 8, 3, theta);
        let op = ModeOperator::new(&a, Sector::Shear, 3).unwrap();
        kc.push(
            run::kinetic_critical(&op, &FollowOptions::default())
                .unwrap()
                .0
                .unwrap(),
        );
    }
    assert!((kc[0] - kc[1]).abs() < 1e-4, "{kc:?}");
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_input_is_a_typed_error() {
    let refs = ReferenceState::first_sonine(3, 0.9).unwrap();
    let a = asm(&refs, 4, 2, 1.0);
    let op = ModeOperator::new(&a, Sector::Longitudinal, 2).unwrap();
    assert!(matches!(
        op.matrix(-0.1),
        Err(SonineError::InvalidParameter(_))
    ));
    assert!(matches!(
        op.eigenvalues(f64::NAN),
        Err(SonineError::InvalidParameter(_))
    ));
    // l beyond the assembled blocks, and sector needing l_max >= m + 1
    assert!(matches!(
        ModeOperator::new(&a, Sector::Longitudinal, 3),
        Err(SonineError::InvalidParameter(_))
    ));
    assert!(matches!(
        ModeOperator::new(&a, Sector::Shear, 1),
        Err(SonineError::InvalidParameter(_))
    ));
    assert!(matches!(
        op.truncate(5, 2),
        Err(SonineError::InvalidBasis { .. })
    ));
    assert!(matches!(
        op.truncate(4, 3),
        Err(SonineError::InvalidBlock { .. })
    ));
    assert!(cz_angular(3, 0, 1).is_err());
    assert!(cz_matrix(3, Sector::Shear, 4, 0, 1.0).is_err());
    // L beyond what the engines support
    let req = ModesRequest {
        reference: refs.clone(),
        basis: 4,
        lmax: 99,
        theta: 1.0,
        ks: vec![0.1],
        follow: FollowOptions::default(),
    };
    assert!(matches!(
        modes(&req, &GaussEngine::default()),
        Err(SonineError::InvalidBlock { .. })
    ));
    let req = ModesRequest {
        ks: vec![0.1, -1.0],
        lmax: 2,
        ..req
    };
    assert!(matches!(
        modes(&req, &GaussEngine::default()),
        Err(SonineError::InvalidParameter(_))
    ));
    let p = op.pencil();
    let ex = expand(&p, &op.start_modes().unwrap()).unwrap();
    assert!(follow(&p, &ex, &[-1.0], &FollowOptions::default(), None).is_err());
    let bad = FollowOptions {
        h_max: 0.0,
        h_min: 1e-7,
    };
    assert!(follow(&p, &ex, &[1.0], &bad, None).is_err());
    // start vectors of the wrong size (a sector mismatch)
    let shear = ModeOperator::new(&a, Sector::Shear, 2).unwrap();
    assert!(expand(&shear.pencil(), &op.start_modes().unwrap()).is_err());
}

/// A study's error bars cover the value at a much larger basis.
#[test]
fn study_gives_verdicts_with_honest_error_bars() {
    use sonine::modes::study::ModesQuantity as Q;
    let refs = self_consistent_reference(3, 0.9, 6, 1.0).unwrap();
    let s = study(
        &ModesStudyRequest {
            reference: refs.clone(),
            basis: (6, 10),
            lmax: (2, 4),
            theta: 1.0,
            follow: FollowOptions::default(),
        },
        &GaussEngine::default(),
    )
    .unwrap();
    let k2 = &s.get(Q::K2(BranchName::Shear)).unwrap().verdict;
    assert_ne!(k2.status, Status::BrokenDown, "{k2:?}");
    // the shear threshold still changes by ~1e-3 between L = 3 and 4: not converged in L
    // (the label follows the relative error bar alone, docs/verdicts.md)
    let crit = &s.get(Q::CriticalShear).unwrap().verdict;
    let (kc, kc_err) = (crit.value.unwrap(), crit.error.unwrap());
    assert_eq!(crit.status, sonine::verdict::grade(kc_err / kc), "{crit:?}");
    assert!(kc_err > 5e-4, "{crit:?}");
    // reference at N = 14 (l <= 2 suffices for the k^2 coefficients)
    let a = asm(&refs, 14, 2, 1.0);
    let t = ns_coefficients(&a, &refs).unwrap().unwrap();
    let op = ModeOperator::new(&a, Sector::Longitudinal, 2).unwrap();
    let ex = expand(&op.pencil(), &op.start_modes().unwrap()).unwrap();
    let nex = expand(
        &ns::pencil(3, Sector::Longitudinal, a.zeta0, &t),
        &ns::start_modes(Sector::Longitudinal, a.zeta0),
    )
    .unwrap();
    let gap14 = get(&ex, BranchName::Temperature).lambda2.re
        - get(&nex, BranchName::Temperature).lambda2.re;
    let studied = s.get(Q::BurnettCooling).unwrap();
    let g = &studied.verdict;
    let (v, e) = (g.value.unwrap(), g.error.unwrap());
    assert!((v - gap14).abs() <= e, "gap {v} +- {e} vs N = 14: {gap14}");
    // the study resolves the gap (judged relative to itself) to 1 %
    assert!(e < 1e-2 * v.abs(), "{g:?}");
    assert_eq!(studied.by_basis.len(), 5);
}
