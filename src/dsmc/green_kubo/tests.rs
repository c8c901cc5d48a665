use super::sums::*;
use super::*;
use crate::model::reference::sonine_values_and_derivatives;

/// The straightforward particle-by-particle sums of the observables, the reference of
/// [`observe`].
pub(super) fn observe_direct<const D: usize>(
    v: &[Vec<f64>; D],
    w: &Weight,
) -> (Sample, [[[f64; 3]; 3]; 2]) {
    let n = v[0].len();
    let df = D as f64;
    let h = (df + 2.0) / 2.0;
    let r3 = 1.0 / (2.0 * 3f64.sqrt());
    let nc = shear_components(D);
    let mut one = [[0.0; 3]; 3];
    let mut s = Sample::zero(false);
    // one-particle sums for the constraint term: <Sigma c>, <b3 c>, <b1 c>, <c c> per component
    let (mut sc, mut b3c, mut b1c, mut cc) = ([0.0; 3], [[0.0; 3]; 3], [[0.0; 3]; 3], [0.0; 3]);
    for i in 0..n {
        let mut c = [0.0; 3];
        let mut x = 0.0;
        for k in 0..D {
            c[k] = v[k][i];
            x += c[k] * c[k];
        }
        if w.chihat(x) <= 0.0 {
            s.bad = true;
        }
        let ws = w.with_derivatives(x);
        let dk: [f64; 5] = if D == 3 {
            [
                c[0] * c[1],
                c[0] * c[2],
                c[1] * c[2],
                0.5 * (c[0] * c[0] - c[1] * c[1]),
                r3 * (c[0] * c[0] + c[1] * c[1] - 2.0 * c[2] * c[2]),
            ]
        } else {
            [
                c[0] * c[1],
                0.5 * (c[0] * c[0] - c[1] * c[1]),
                0.0,
                0.0,
                0.0,
            ]
        };
        let mut dd = 0.0;
        for k in 0..nc {
            s.a2[k] += dk[k];
            dd += dk[k] * dk[k];
        }
        let fs = x - h;
        let mut sig = [0.0; 3];
        for k in 0..D {
            sig[k] = c[k] * fs;
            s.a1[k] += sig[k];
            sc[k] += sig[k] * c[k];
            cc[k] += c[k] * c[k];
        }
        for (vv, &wi) in ws.iter().enumerate() {
            for k in 0..nc {
                s.b2[vv][k] += wi * dk[k];
            }
            one[vv][0] += wi * dd;
            let (f3, f1) = (wi * (x - 1.0), wi * (0.5 - x));
            for k in 0..D {
                let (s3, s1) = (c[k] * f3, c[k] * f1);
                s.b3[vv][k] += s3;
                s.b1[vv][k] += s1;
                one[vv][1] += sig[k] * s3;
                one[vv][2] += sig[k] * s1;
                b3c[vv][k] += s3 * c[k];
                b1c[vv][k] += s1 * c[k];
            }
        }
    }
    let nf = n as f64;
    let mut own = [[0.0; 3]; 3];
    for vv in 0..3 {
        one[vv][0] /= nf * nc as f64;
        one[vv][1] /= nf * df;
        one[vv][2] /= nf * df;
        own[vv] = one[vv];
        for k in 0..D {
            one[vv][1] -= sc[k] * b3c[vv][k] / (cc[k] * nf * df);
            one[vv][2] -= sc[k] * b1c[vv][k] / (cc[k] * nf * df);
        }
    }
    (s, [own, one])
}

fn fast_sums_equal_direct<const D: usize>(n: usize) {
    let mut cell = Cell::<D>::new(n, streams(11, 1).remove(0), false);
    for _ in 0..20 {
        cell.interval_sequential(n as u64, 0.3, 1.0);
        cell.snapshot(None, 1.0);
    }
    let w = Weight::new(D, 0.08, -0.02);
    let mut sc = Scratch::default();
    let fast = observe(&cell.v, &w, &mut sc);
    let fast_one = one_particle(&cell.v, &mut sc);
    let (direct, direct_one) = observe_direct(&cell.v, &w);
    // the AVX2 build of the sums and the baseline build give the same bytes
    let base = observe_impl(&cell.v, &w, &mut Scratch::default());
    assert_eq!(format!("{base:?}"), format!("{fast:?}"));
    let mut sb = Scratch::default();
    observe_impl(&cell.v, &w, &mut sb);
    assert_eq!(one_particle_impl(&cell.v, &mut sb), fast_one);
    // sums of n terms of size O(10): rounding well below 1e-9 absolute
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() < 1e-9 * (1.0 + b.abs()),
            "d = {D}, {what}: {a} vs {b}"
        );
    };
    assert_eq!(fast.bad, direct.bad);
    for k in 0..5 {
        close(fast.a2[k], direct.a2[k], "A_D");
        for q in 0..3 {
            close(fast.b2[q][k], direct.b2[q][k], "B_D");
        }
    }
    for k in 0..3 {
        close(fast.a1[k], direct.a1[k], "Sigma");
        for q in 0..3 {
            close(fast.b3[q][k], direct.b3[q][k], "b3");
            close(fast.b1[q][k], direct.b1[q][k], "b1");
            close(fast_one[0][q][k], direct_one[0][q][k], "self part");
            close(fast_one[1][q][k], direct_one[1][q][k], "one-particle");
        }
    }
}

/// The monomial sums of [`observe`] equal the particle-by-particle sums (n not a multiple of
/// the lanes, so the remainder loop is covered), in a state far from the Maxwellian.
#[test]
fn observe_equals_the_direct_sums() {
    fast_sums_equal_direct::<3>(1003);
    fast_sums_equal_direct::<2>(1001);
}

/// `positive` agrees with a fine scan of P over 0 <= x <= 400.
#[test]
fn weight_positivity_matches_a_scan() {
    for d in [2usize, 3] {
        for &a2 in &[-0.1, -0.03, 0.0, 0.05, 0.2] {
            for &a3 in &[-0.05, -0.0105, 0.0, 0.01, 0.05] {
                let w = Weight::new(d, a2, a3);
                let scan = (0..=400_000).all(|k| w.chihat(k as f64 * 1e-3) > 0.0);
                assert_eq!(w.positive(), scan, "d = {d}, a2 = {a2}, a3 = {a3}");
            }
        }
    }
}

/// The weight polynomial equals the recurrence values of the Sonine polynomials and their
/// derivatives (an independent construction), and w = 2 for a Maxwellian.
#[test]
fn weight_matches_the_sonine_recurrence() {
    for d in [2usize, 3] {
        let (a2, a3) = (0.047, -0.013);
        let w = Weight::new(d, a2, a3);
        for &x in &[0.0, 0.3, 1.7, 4.2, 9.0] {
            let (mut v, mut dv) = ([0.0; 4], [0.0; 4]);
            sonine_values_and_derivatives(d, x, &mut v, &mut dv);
            let p = 1.0 + a2 * v[2] + a3 * v[3];
            let dp = a2 * dv[2] + a3 * dv[3];
            assert!((w.chihat(x) - p).abs() < 1e-12 * p.abs().max(1.0));
            assert!((w.at(x) - (2.0 - 2.0 * dp / p)).abs() < 1e-12);
        }
        assert_eq!(Weight::new(d, 0.0, 0.0).at(2.3), 2.0);
    }
}

/// The running integral is exact for cubics at even points and accurate for an exponential.
#[test]
fn running_integral_of_known_functions() {
    let h = 0.1;
    let f: Vec<f64> = (0..11).map(|k| (k as f64 * h).powi(3)).collect();
    let r = running_integral(&f, h);
    for k in (0..11).step_by(2) {
        let x = k as f64 * h;
        assert!((r[k] - x.powi(4) / 4.0).abs() < 1e-13);
    }
    let g: Vec<f64> = (0..41).map(|k| (-3.0 * k as f64 * h).exp()).collect();
    let r = running_integral(&g, h);
    for k in 1..41 {
        let x = k as f64 * h;
        let exact = (1.0 - (-3.0 * x).exp()) / 3.0;
        // odd k end on a three-point interval rule, error h^4 |f'''|/24 = 1.2e-4 of f0 here
        let tol = if k % 2 == 1 { 4e-3 } else { 2e-4 };
        assert!((r[k] - exact).abs() < tol * exact, "k = {k}");
    }
}

/// The Maxwell model's exact curves reach the closed forms: eta*, kappa*, and mu* =
/// (K1(0)/r_mu + K3(0)/r_kappa)/kappa~0 with K1(0) = -(d+2)(2+3a2)/4, K3(0) = (d+2)(1+2a2)/2
/// and the rates of docs/theory.md sections 13.3-13.4 (a check of those rates against the
/// independent closed form of mu*); the single-exponential tail bounds vanish to rounding.
#[test]
fn spectral_maxwell_plateaus_are_the_closed_forms() {
    let s: Vec<f64> = (0..=400).map(|k| k as f64).collect();
    for d in [2usize, 3] {
        for alpha in [0.95, 0.7, 0.5] {
            let (sp, m) = spectral_maxwell(d, alpha, &s).unwrap();
            let last = |c: &Option<Vec<f64>>| *c.as_ref().unwrap().last().unwrap();
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(rel(last(&sp.curves.eta), m.eta_star) < 1e-12);
            assert!(rel(last(&sp.curves.kappa), m.kappa_star.unwrap()) < 1e-12);
            assert!(rel(last(&sp.curves.mu), m.mu_star.unwrap()) < 1e-10);
            assert!(
                sp.tail_bounds.iter().all(|b| *b < 1e-12),
                "{:?}",
                sp.tail_bounds
            );
            assert!(sp.rates.eta > 0.0 && sp.rates.kappa > 0.0 && sp.rates.mu_k1 > 0.0);
        }
        // below alpha_c = (4-d)/(3d) kappa, mu have no curve and no plateau
        let (sp, m) = spectral_maxwell(d, 0.1, &s).unwrap();
        assert!(m.kappa_star.is_none() && sp.curves.kappa.is_none() && sp.plateaus[1].is_nan());
        assert!(sp.rates.kappa <= 0.0);
    }
}
