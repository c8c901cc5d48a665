//! Kind: independent anchor. The matrices of the Gauss engine are compared, to rounding, with a
//! brute-force quadrature coded here that shares none of the engine's reductions.
//!
//! An independent, deliberately naive evaluation of the collision matrices, to check the
//! reductions of the Gauss engine (m-average through zonal functions, g fixed along an axis,
//! s in a plane, half-range centre-of-mass rule, mu^2 and |g|^2 substitutions, the recurrences
//! for the Laguerre, Sonine and zonal polynomials).
//!
//! Here nothing is reduced: one explicit real spherical harmonic (m = 0, or m = l for d = 3),
//! explicit power sums for every polynomial, the full centre-of-mass tensor rule, the direction
//! of g over the whole sphere (circle) and the impact vector s over the whole hemisphere
//! (half-circle) around g, each with a product rule that is exact for the polynomial degree of
//! its variable (docs/theory.md section 5). The matrices are compared Sonine component by
//! Sonine component, "first" <phi_n, J[chi_k, psi_n']> and "second" <phi_n, J[psi_n', chi_k]>
//! separately, for trial/test scales theta and chi scales theta_chi different from 1.
//!
//! Pair Gaussians. The trial function carries theta^(-d/2) pi^(-d/2) e^(-c^2/theta), the chi
//! component theta_chi^(-d/2) pi^(-d/2) e^(-c^2/theta_chi). For a pair e^(-a c1^2 - b c2^2) the
//! weighted centre of mass H = (a c1 + b c2)/(a + b) and g = c1 - c2 (unit Jacobian) give
//! c1 = H + (b/(a+b)) g, c2 = H - (a/(a+b)) g and a c1^2 + b c2^2 = (a+b) H^2 + (ab/(a+b)) g^2.
//!
//! To add a block (for example l = 6 or 8 once the engine supports it), add rows to `CASES`:
//! the solid harmonics are general in l and the node counts follow from the degrees.

use rayon::prelude::*;
use sonine::collision::{gauss::GaussEngine, BlockSpec, CollisionEngine};
use sonine::model::reference::a2_first_sonine;
use sonine::quadrature::{gauss_hermite, gauss_laguerre, gauss_legendre};
use std::f64::consts::PI;

/// Which real spherical harmonic of degree l the test and trial functions use.
#[derive(Clone, Copy, Debug)]
enum Harmonic {
    /// m = 0: |c|^l Y_l0 (d = 3) or |c|^l cos(l phi)/sqrt(pi) (d = 2, 1/sqrt(2 pi) for l = 0).
    Zonal,
    /// m = l (d = 3 only): Re (x + i y)^l, normalised on the unit sphere.
    Sectoral,
}

/// One comparison: block l of dimension d with N functions, scales theta (basis) and
/// theta_chi (chi components), Sonine components ks of chi.
struct Case {
    d: usize,
    l: usize,
    n: usize,
    alpha: f64,
    theta: f64,
    chi_theta: f64,
    ks: &'static [usize],
    harmonic: Harmonic,
}

/// Shorthand for a [`Case`] with the zonal harmonic.
const fn zonal(
    d: usize,
    l: usize,
    n: usize,
    alpha: f64,
    theta: f64,
    chi_theta: f64,
    ks: &'static [usize],
) -> Case {
    Case {
        d,
        l,
        n,
        alpha,
        theta,
        chi_theta,
        ks,
        harmonic: Harmonic::Zonal,
    }
}

#[rustfmt::skip]
const CASES: &[Case] = &[
    // theta = 1, chi = first Sonine components 1 and S_2
    zonal(3, 0, 3, 0.8, 1.0, 1.0, &[0, 2]),
    zonal(3, 1, 3, 0.8, 1.0, 1.0, &[0, 2]),
    zonal(3, 2, 2, 0.8, 1.0, 1.0, &[0, 2]),
    zonal(2, 0, 3, 0.6, 1.0, 1.0, &[0, 2]),
    zonal(2, 1, 3, 0.6, 1.0, 1.0, &[0, 2]),
    zonal(2, 2, 3, 0.6, 1.0, 1.0, &[0, 2]),
    // basis scale theta != 1, chi components on the Maxwellian
    zonal(3, 1, 3, 0.7, 1.5, 1.0, &[0, 2]),
    zonal(2, 1, 3, 0.5, 2.0, 1.0, &[0, 2]),
    zonal(2, 2, 3, 0.5, 1.5, 1.0, &[0, 2]),
    // chi expanded at its own scale (references at theta != 1 carry a_1 = 1 - 1/theta)
    zonal(3, 0, 2, 0.6, 2.0, 2.0, &[0, 1, 2]),
    zonal(3, 2, 2, 0.6, 1.5, 2.0, &[0, 1, 2]),
    zonal(2, 0, 3, 0.4, 2.0, 1.5, &[0, 1, 2, 3]),
    zonal(2, 1, 2, 0.9, 1.5, 3.0, &[0, 1, 2]),
    // l = 3, 4
    zonal(3, 3, 2, 0.8, 1.0, 1.0, &[0, 2]),
    zonal(3, 4, 2, 0.7, 1.5, 2.0, &[0, 1, 2]),
    zonal(2, 3, 3, 0.8, 1.0, 1.0, &[0, 2]),
    zonal(2, 4, 3, 0.6, 2.0, 1.5, &[0, 1, 2]),
    zonal(2, 4, 2, 0.3, 1.5, 1.0, &[0, 2]),
    // l = 6, 8 (finite-wavenumber blocks; d = 3 at l > 4 is covered by the added-nodes test)
    zonal(2, 6, 2, 0.7, 1.0, 1.0, &[0, 2]),
    zonal(2, 8, 2, 0.9, 1.5, 1.0, &[0, 2]),
    // another m: the block does not depend on it
    Case { d: 3, l: 3, n: 1, alpha: 0.5, theta: 2.0, chi_theta: 1.0, ks: &[0, 2], harmonic: Harmonic::Sectoral },
];

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// (-1)^j.
fn sign(j: usize) -> f64 {
    if j.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|i| i as f64).product()
}

/// Monomial coefficients c_j of L_k^(a)(x) = sum_j c_j x^j, c_j = (-1)^j binom(k + a, k - j)/j!
/// (the explicit power sum, not the recurrence).
fn laguerre_coefficients(k: usize, a: f64) -> Vec<f64> {
    (0..=k)
        .map(|j| {
            // binom(k + a, k - j) = prod_(i=1..k-j) (a + j + i)/i
            let b: f64 = (1..=k - j)
                .map(|i| (a + (j + i) as f64) / i as f64)
                .product();
            let s = sign(j);
            s * b / factorial(j)
        })
        .collect()
}

/// Monomial coefficients of the orthonormal Laguerre polynomial for the weight x^a e^(-x) with
/// positive leading coefficient: p_n = (-1)^n sqrt(n!/Gamma(n + a + 1)) L_n^(a).
fn orthonormal_coefficients(n: usize, a: f64) -> Vec<f64> {
    let s = sign(n);
    let f = s * (factorial(n) / libm::tgamma(n as f64 + a + 1.0)).sqrt();
    laguerre_coefficients(n, a).iter().map(|c| f * c).collect()
}

/// sum_j c_j x^j.
fn power_sum(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &cj| acc * x + cj)
}

/// A solid harmonic |c|^l Y(c^) with int Y^2 dOmega = 1, as a list of monomials
/// (coefficient, powers of x, y, z) built from explicit sums.
fn solid_monomials(d: usize, l: usize, h: Harmonic) -> Vec<(f64, [i32; 3])> {
    // Re (x + i y)^l = sum over even j of (-1)^(j/2) binom(l, j) x^(l-j) y^j
    let re_power = |scale: f64| -> Vec<(f64, [i32; 3])> {
        (0..=l)
            .step_by(2)
            .map(|j| {
                let s = sign(j / 2);
                (scale * s * binomial(l, j), [(l - j) as i32, j as i32, 0])
            })
            .collect()
    };
    if d == 2 {
        return if l == 0 {
            vec![(1.0 / (2.0 * PI).sqrt(), [0, 0, 0])]
        } else {
            re_power(1.0 / PI.sqrt())
        };
    }
    match h {
        Harmonic::Zonal => {
            // |c|^l P_l(z/|c|) = 2^(-l) sum_k (-1)^k binom(l,k) binom(2l-2k,l) z^(l-2k) r^(2k),
            // with r^(2k) = (x^2 + y^2 + z^2)^k expanded by the multinomial theorem
            let norm = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt() / 2f64.powi(l as i32);
            let mut out = Vec::new();
            for k in 0..=l / 2 {
                let s = sign(k);
                let ck = norm * s * binomial(l, k) * binomial(2 * l - 2 * k, l);
                for i in 0..=k {
                    for j in 0..=k - i {
                        let m = factorial(k) / (factorial(i) * factorial(j) * factorial(k - i - j));
                        let pz = (l - 2 * k + 2 * (k - i - j)) as i32;
                        out.push((ck * m, [2 * i as i32, 2 * j as i32, pz]));
                    }
                }
            }
            out
        }
        Harmonic::Sectoral => {
            // int_S (Re (x+iy)^l)^2 = 2 pi (2^l l!)^2/(2l+1)! on the unit sphere (l >= 1)
            let norm =
                2.0 * PI * (2f64.powi(l as i32) * factorial(l)).powi(2) / factorial(2 * l + 1);
            re_power(1.0 / norm.sqrt())
        }
    }
}

/// Largest N of a case (stack buffers).
const NMAX: usize = 4;

/// Test functions phi_n(c) = K (c/sqrt theta)^l Y(c^) p_n(c^2/theta), n < N, by power sums.
struct TestFunctions {
    n: usize,
    theta: f64,
    harmonic: Vec<(f64, [i32; 3])>,
    radial: Vec<Vec<f64>>,
}

impl TestFunctions {
    fn new(case: &Case) -> Self {
        let (d, l) = (case.d, case.l);
        let a = l as f64 + d as f64 / 2.0 - 1.0;
        let kn = (2.0 * PI.powf(d as f64 / 2.0)).sqrt() * case.theta.powf(-(l as f64) / 2.0);
        Self {
            n: case.n,
            theta: case.theta,
            harmonic: solid_monomials(d, l, case.harmonic)
                .into_iter()
                .map(|(c, p)| (kn * c, p))
                .collect(),
            radial: (0..case.n)
                .map(|k| orthonormal_coefficients(k, a))
                .collect(),
        }
    }

    fn eval(&self, c: &[f64; 3], out: &mut [f64]) {
        let h: f64 = self
            .harmonic
            .iter()
            .map(|(k, p)| k * c[0].powi(p[0]) * c[1].powi(p[1]) * c[2].powi(p[2]))
            .sum();
        let x = dot(c, c) / self.theta;
        for (o, r) in out[..self.n].iter_mut().zip(&self.radial) {
            *o = h * power_sum(r, x);
        }
    }
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A direction of g, its weight, and the impact vectors over the hemisphere with weights
/// (s.g^) dOmega_s (the |g| of the kernel is in the radial weight).
type Direction = ([f64; 3], f64, Vec<([f64; 3], f64)>);

/// Directions of g over the whole sphere (circle), exact for polynomials of degree `deg_g` in
/// g^, and for each the impact vectors, exact for polynomials of degree `deg_s` in s.
fn directions(d: usize, deg_g: usize, deg_s: usize) -> Vec<Direction> {
    let nphi = deg_g + 1; // trapezoid in an angle: exact for e^(i j phi), |j| < nphi
    let npsi = deg_s + 1;
    let mut dirs: Vec<Direction> = Vec::new();
    if d == 3 {
        let leg_g = gauss_legendre(deg_g / 2 + 1).unwrap();
        // in mu = s.g^ on [0, 1] the integrand is mu times a polynomial of degree deg_s
        let leg_s = gauss_legendre(deg_s.div_ceil(2) + 1).unwrap();
        for (ct, wt) in leg_g.nodes.iter().zip(&leg_g.weights) {
            let st = (1.0 - ct * ct).sqrt();
            for k in 0..nphi {
                let ph = 2.0 * PI * (k as f64 + 0.3) / nphi as f64;
                let gh = [st * ph.cos(), st * ph.sin(), *ct];
                // orthonormal frame around g^
                let e1 = [ct * ph.cos(), ct * ph.sin(), -st];
                let e2 = [-ph.sin(), ph.cos(), 0.0];
                let mut ss = Vec::new();
                for (mu, wm) in leg_s.nodes.iter().zip(&leg_s.weights) {
                    let mu = 0.5 * (mu + 1.0);
                    let wm = 0.5 * wm;
                    let sm = (1.0 - mu * mu).sqrt();
                    for j in 0..npsi {
                        let ps = 2.0 * PI * (j as f64 + 0.7) / npsi as f64;
                        let s: [f64; 3] = std::array::from_fn(|i| {
                            sm * (ps.cos() * e1[i] + ps.sin() * e2[i]) + mu * gh[i]
                        });
                        ss.push((s, mu * wm * 2.0 * PI / npsi as f64));
                    }
                }
                dirs.push((gh, wt * 2.0 * PI / nphi as f64, ss));
            }
        }
    } else {
        // s = cos(w) g^ + sin(w) perp, (s.g^) dw = dt with t = sin(w) in [-1, 1]
        let leg_s = gauss_legendre(deg_s / 2 + 1).unwrap();
        for k in 0..nphi {
            let ph = 2.0 * PI * (k as f64 + 0.3) / nphi as f64;
            let gh = [ph.cos(), ph.sin(), 0.0];
            let perp = [-ph.sin(), ph.cos(), 0.0];
            let ss = leg_s
                .nodes
                .iter()
                .zip(&leg_s.weights)
                .map(|(t, w)| {
                    let c = (1.0 - t * t).sqrt();
                    ([c * gh[0] + t * perp[0], c * gh[1] + t * perp[1], 0.0], *w)
                })
                .collect();
            dirs.push((gh, 2.0 * PI / nphi as f64, ss));
        }
    }
    dirs
}

/// For every k in `case.ks`, the N x N matrix (row = test n, column = trial n') of
/// <phi_n, J[chi_k, psi_n']> (chi_first) or <phi_n, J[psi_n', chi_k]> (!chi_first) by brute force.
fn brute(case: &Case, chi_first: bool) -> Vec<Vec<Vec<f64>>> {
    let Case {
        d,
        l,
        n,
        alpha,
        theta,
        chi_theta,
        ks,
        harmonic: _,
    } = *case;
    assert!(n <= NMAX);
    let df = d as f64;
    let beta = 0.5 * (1.0 + alpha);
    let kmax = ks.iter().copied().max().unwrap();
    // test phi_n(c) = K (c/sqrt theta)^l Y p_n(c^2/theta); the trial function is
    // theta^(-d/2) pi^(-d/2) e^(-c^2/theta) phi_n(c), its Gaussian and prefactor go in the weights
    let test = TestFunctions::new(case);
    // chi_k(c) = theta_chi^(-d/2) pi^(-d/2) e^(-c^2/theta_chi) S_k(c^2/theta_chi), S_k = L_k^(d/2-1)
    let sonine: Vec<Vec<f64>> = ks
        .iter()
        .map(|&k| laguerre_coefficients(k, df / 2.0 - 1.0))
        .collect();
    // polynomial degrees (in velocity) of test, trial and chi
    let deg_t = 2 * (n - 1) + l;
    let deg = 2 * deg_t + 2 * kmax;
    // pair Gaussian e^(-a c1^2 - b c2^2): c1 carries chi (first) or the trial function
    let (a, b) = if chi_first {
        (1.0 / chi_theta, 1.0 / theta)
    } else {
        (1.0 / theta, 1.0 / chi_theta)
    };
    let (w1, w2) = (b / (a + b), a / (a + b));
    let kap = a * b / (a + b);
    // centre of mass H: weight e^(-(a+b) H^2) per component
    let h = gauss_hermite(deg / 2 + 1).unwrap();
    let sc = 1.0 / (a + b).sqrt();
    let mut hpts = Vec::new();
    for i in 0..h.len() {
        for j in 0..h.len() {
            if d == 3 {
                for k in 0..h.len() {
                    hpts.push((
                        [h.nodes[i] * sc, h.nodes[j] * sc, h.nodes[k] * sc],
                        h.weights[i] * h.weights[j] * h.weights[k] * sc.powi(3),
                    ));
                }
            } else {
                hpts.push((
                    [h.nodes[i] * sc, h.nodes[j] * sc, 0.0],
                    h.weights[i] * h.weights[j] * sc * sc,
                ));
            }
        }
    }
    // |g|: int g^d e^(-kap g^2) f(g^2) dg = (1/2) kap^(-(d+1)/2) int y^((d-1)/2) e^(-y) f(y/kap) dy;
    // after the angular integrals the integrand is even in |g| of degree <= deg
    let rl = gauss_laguerre(deg / 4 + 1, (df - 1.0) / 2.0).unwrap();
    let radial: Vec<(f64, f64)> = rl
        .nodes
        .iter()
        .zip(&rl.weights)
        .map(|(y, w)| ((y / kap).sqrt(), 0.5 * w * kap.powf(-(df + 1.0) / 2.0)))
        .collect();
    let dirs = directions(d, deg, 2 * deg_t);
    let pref = (theta * chi_theta).powf(-df / 2.0) * PI.powf(-df);
    let nk = ks.len();
    let zero = || vec![vec![vec![0.0; n]; n]; nk];
    hpts.par_iter()
        .fold(zero, |mut acc, &(hp, wh)| {
            for &(gm, wr) in &radial {
                for (gh, wd, ss) in &dirs {
                    let c1: [f64; 3] = std::array::from_fn(|i| hp[i] + w1 * gm * gh[i]);
                    let c2: [f64; 3] = std::array::from_fn(|i| hp[i] - w2 * gm * gh[i]);
                    let (cx, ct) = if chi_first { (&c1, &c2) } else { (&c2, &c1) };
                    let xc = dot(cx, cx) / chi_theta;
                    let chi: Vec<f64> = sonine.iter().map(|c| power_sum(c, xc)).collect();
                    let (mut trial, mut t1, mut tp) = ([0.0; NMAX], [0.0; NMAX], [0.0; NMAX]);
                    test.eval(ct, &mut trial);
                    test.eval(&c1, &mut t1);
                    // gain minus loss of the test function at c1, integrated over s
                    let mut dphi = [0.0; NMAX];
                    for (s, ws) in ss {
                        let v = beta * gm * dot(s, gh);
                        let c1p: [f64; 3] = std::array::from_fn(|i| c1[i] - v * s[i]);
                        test.eval(&c1p, &mut tp);
                        for i in 0..n {
                            dphi[i] += ws * (tp[i] - t1[i]);
                        }
                    }
                    let w0 = wh * wr * wd * pref;
                    for (m, &ck) in acc.iter_mut().zip(&chi) {
                        for i in 0..n {
                            for j in 0..n {
                                m[i][j] += w0 * ck * dphi[i] * trial[j];
                            }
                        }
                    }
                }
            }
            acc
        })
        .reduce(zero, |mut x, y| {
            for (mx, my) in x.iter_mut().zip(&y) {
                for (rx, ry) in mx.iter_mut().zip(my) {
                    for (a, b) in rx.iter_mut().zip(ry) {
                        *a += b;
                    }
                }
            }
            x
        })
}

/// Every case: the Gauss engine's per-component first and second matrices equal the brute
/// force to 1e-11 of the largest element of the case.
#[test]
fn gauss_engine_matches_brute_force() {
    let mut worst: f64 = 0.0;
    for case in CASES {
        let spec = BlockSpec::new(
            case.d,
            case.l,
            0.5 * (1.0 + case.alpha),
            case.theta,
            case.n,
            case.chi_theta,
        )
        .unwrap();
        let (m, _) = GaussEngine::default().components(&spec, case.ks).unwrap();
        let first = brute(case, true);
        let second = brute(case, false);
        let mut scale: f64 = 0.0;
        let mut diff: f64 = 0.0;
        for (c, k) in case.ks.iter().enumerate() {
            assert_eq!(m[c].k, *k);
            for i in 0..case.n {
                for j in 0..case.n {
                    scale = scale
                        .max(m[c].first[(i, j)].abs())
                        .max(m[c].second[(i, j)].abs());
                    diff = diff
                        .max((m[c].first[(i, j)] - first[c][i][j]).abs())
                        .max((m[c].second[(i, j)] - second[c][i][j]).abs());
                }
            }
        }
        let (d, l, th, tc) = (case.d, case.l, case.theta, case.chi_theta);
        println!(
            "d={d} l={l} N={} theta={th} theta_chi={tc} {:?}: max |diff| = {diff:.1e} (scale {scale:.2e})",
            case.n, case.harmonic
        );
        worst = worst.max(diff / scale);
        assert!(
            scale > 0.0 && diff < 1e-11 * scale,
            "d={d} l={l} theta={th} theta_chi={tc}: brute force differs by {diff:e} (scale {scale:e})"
        );
    }
    println!("worst relative difference {worst:.1e}");
}

/// The brute force itself: the first-Sonine combination at theta = 1 reproduces the momentum
/// conservation row (test function c in l = 1, n = 0) to rounding, a check that does not go
/// through the engine.
#[test]
fn brute_force_conserves_momentum() {
    for (d, alpha) in [(3, 0.8), (2, 0.6)] {
        let case = Case {
            d,
            l: 1,
            n: 3,
            alpha,
            theta: 1.0,
            chi_theta: 1.0,
            ks: &[0, 2],
            harmonic: Harmonic::Zonal,
        };
        let a2 = a2_first_sonine(d, alpha).unwrap();
        let (f, s) = (brute(&case, true), brute(&case, false));
        let block = |i: usize, j: usize| f[0][i][j] + s[0][i][j] + a2 * (f[1][i][j] + s[1][i][j]);
        let scale = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .fold(0.0f64, |m, (i, j)| m.max(block(i, j).abs()));
        for j in 0..3 {
            assert!(
                block(0, j).abs() < 1e-13 * scale,
                "d={d}: momentum row {j} = {:e}",
                block(0, j)
            );
        }
    }
}
