//! Tests of the Monte Carlo collision engine against the exact Gauss engine.
//!
//! Kind: statistical comparison with an independent route to the same matrices (the exact Gauss
//! engine), exact identities of the estimator (the conserved rows), and reproducibility. The seeds
//! are fixed, so every test is deterministic; the tolerances are stated in standard errors.
//!
//! The engine returns the symmetrised matrix A_k = <phi, J[chi_k, psi] + J[psi, chi_k]> in
//! `first` (and zeros in `second`); every element of A_k of every Sonine component must lie
//! within 4 standard errors (+1e-12) of the exact Gauss first + second; a wrong alpha must be
//! detected by the same check; the errors must fall like S^(-1/2); the rows of the collision
//! invariants (mass: l = 0, n = 0; momentum: l = 1, n = 0) vanish sample by sample, so the
//! momentum eigenvalue is zeta0/2 to rounding for any number of samples; results must be
//! reproducible from the seed for any thread count.

use sonine::collision::{
    assemble, gauss::GaussEngine, montecarlo::MonteCarloEngine, AssemblyRequest, BlockSpec,
    CollisionEngine, ComponentMatrices,
};
use sonine::model::reference::ReferenceState;
use sonine::SonineError;

/// Sonine indices of the first-Sonine chi (k = 0 and 2).
fn first_sonine_chi(d: usize, alpha: f64) -> Vec<usize> {
    let r = ReferenceState::first_sonine(d, alpha).unwrap();
    r.components().iter().map(|c| c.0).collect()
}

fn spec(d: usize, l: usize, alpha: f64, theta: f64, n: usize) -> BlockSpec {
    BlockSpec::new(d, l, 0.5 * (1.0 + alpha), theta, n, 1.0).unwrap()
}

/// (value, exact, error) of every element of A_k = first + second of every component, in
/// column-major order per component.
fn triples(mc: &[ComponentMatrices], exact: &[ComponentMatrices]) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for (m, g) in mc.iter().zip(exact) {
        assert_eq!(m.k, g.k);
        let (e1, e2) = (
            m.first_err.as_ref().unwrap(),
            m.second_err.as_ref().unwrap(),
        );
        for j in 0..m.first.ncols() {
            for i in 0..m.first.nrows() {
                out.push((
                    m.first[(i, j)] + m.second[(i, j)],
                    g.first[(i, j)] + g.second[(i, j)],
                    e1[(i, j)].hypot(e2[(i, j)]),
                ));
            }
        }
    }
    out
}

/// Largest |mc - exact| / (4 err + 1e-12) (<= 1 means every element passes the 4-sigma check).
fn worst(t: &[(f64, f64, f64)]) -> f64 {
    t.iter()
        .map(|&(v, x, e)| (v - x).abs() / (4.0 * e + 1e-12))
        .fold(0.0, f64::max)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

const ALPHA: f64 = 0.7;

/// Row n = 0 of the blocks l = 0 (test function 1, mass) and l = 1 (test function c, momentum)
/// holds collision invariants: the engine's four-term test vector vanishes there sample by sample.
fn conserved_row(l: usize, row: usize) -> bool {
    l <= 1 && row == 0
}

/// 9 blocks x 2 components x 9 elements = 162 elements of A_k, each within 4 standard errors
/// (+1e-12) of the exact value. 36 of them are the conserved rows: mass (the three l = 0 blocks,
/// exactly zero with zero error) and momentum (the three l = 1 blocks, zero to rounding: value
/// and error below 1e-13); the other 126 enter the statistics. The deviations are close to
/// Gaussian (`cargo run --release --example mc_tails -- 10 400000`: over 10 seeds x 12 blocks
/// at each of N = 3, 5, 8, the fractions beyond 3 and 4 errors were 2.3e-3 to 3.9e-3 and 0 to
/// 1.9e-4, normal 2.7e-3 and 6.3e-5, rms 1.02-1.03), so for a random seed this check fails with
/// probability of order 126 x 1e-4 = 1% even for a correct engine; the seeds are fixed, so the
/// test is deterministic.
#[test]
fn agrees_with_gauss_within_four_standard_errors() {
    let mut cases = Vec::new();
    for d in [2, 3] {
        for l in 0..=2 {
            cases.push((d, l, 1.0, 1.0));
        }
    }
    cases.push((3, 1, 1.5, 1.0));
    cases.push((2, 2, 1.5, 1.0));
    cases.push((3, 0, 1.0, 1.3)); // chi expanded around a different scale
    let mut max_z: f64 = 0.0;
    let (mut sum_z2, mut count, mut conserved) = (0.0, 0usize, 0usize);
    for (idx, &(d, l, theta, chi_theta)) in cases.iter().enumerate() {
        let chi = first_sonine_chi(d, ALPHA);
        assert_eq!(chi, vec![0, 2]);
        let s = BlockSpec::new(d, l, 0.5 * (1.0 + ALPHA), theta, 3, chi_theta).unwrap();
        let (exact, _) = GaussEngine::default().components(&s, &chi).unwrap();
        let engine = MonteCarloEngine {
            samples: 200_000,
            seed: 1 + idx as u64,
            interaction: Default::default(),
        };
        let (mc, orders) = engine.components(&s, &chi).unwrap();
        assert!(orders.is_none());
        // the symmetric sum is returned in `first`, `second` is zero with zero error
        for m in &mc {
            let e2 = m.second_err.as_ref().unwrap();
            for j in 0..3 {
                for i in 0..3 {
                    assert!(m.second[(i, j)] == 0.0 && e2[(i, j)] == 0.0);
                }
            }
        }
        let t = triples(&mc, &exact);
        assert_eq!(t.len(), 2 * 9);
        let w = worst(&t);
        assert!(
            w <= 1.0,
            "d={d} l={l} theta={theta}: some element is {:.2} x (4 err + 1e-12) from Gauss",
            w
        );
        // the errors must be small enough for the check to mean something
        let scale = t.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
        let med_err = median(t.iter().map(|x| x.2).collect());
        assert!(
            med_err < 0.02 * scale,
            "d={d} l={l}: median error {med_err:e} vs scale {scale:e}"
        );
        for (i, &(v, x, e)) in t.iter().enumerate() {
            let row = i % 3; // column-major 3 x 3 matrices
            if conserved_row(l, row) {
                conserved += 1;
                if l == 0 {
                    assert!(v == 0.0 && e == 0.0, "l = 0 mass row: {v} +- {e}");
                } else {
                    assert!(
                        v.abs() < 1e-13 && e < 1e-13 && x.abs() < 1e-13,
                        "l = 1 momentum row: {v} +- {e} (Gauss {x})"
                    );
                }
            } else {
                assert!(e > 0.0 && e.is_finite(), "error {e}");
                let z = (v - x).abs() / e;
                max_z = max_z.max(z);
                sum_z2 += z * z;
                count += 1;
            }
        }
    }
    assert_eq!((count, conserved), (126, 36));
    // the errors are not overestimated either: rms of (mc - gauss)/err near 1
    let rms = (sum_z2 / count as f64).sqrt();
    println!("{count} elements: max |mc - gauss| / err = {max_z:.2}, rms {rms:.3}");
    assert!(
        (0.6..=1.5).contains(&rms),
        "rms of (mc - gauss)/err = {rms}"
    );
}

/// The same check detects a wrong coefficient of restitution (Gauss at alpha = 0.8, Monte Carlo
/// at 0.7): the agreement test above can fail.
#[test]
fn detects_a_wrong_alpha() {
    for d in [2, 3] {
        let chi = first_sonine_chi(d, ALPHA);
        let (exact, _) = GaussEngine::default()
            .components(&spec(d, 1, 0.8, 1.0, 3), &chi)
            .unwrap();
        let (mc, _) = MonteCarloEngine {
            samples: 200_000,
            seed: 5,
            interaction: Default::default(),
        }
        .components(&spec(d, 1, ALPHA, 1.0, 3), &chi)
        .unwrap();
        let w = worst(&triples(&mc, &exact));
        assert!(w > 2.0, "d={d}: wrong alpha not detected (worst {w:.2})");
    }
}

/// Widening the sampling Gaussians only changes the importance weights: the pair's own
/// Gaussians (width 1) and a wide sampling (width 4) estimate the same matrices for a
/// low-degree block, where width 1 still has well-behaved errors.
#[test]
fn sampling_width_does_not_change_the_estimate() {
    let chi = [0, 2];
    let s = spec(3, 1, ALPHA, 1.2, 2);
    let (exact, _) = GaussEngine::default().components(&s, &chi).unwrap();
    for (width, seed) in [(1.0, 11), (4.0, 12)] {
        let mc = MonteCarloEngine {
            samples: 200_000,
            seed,
            interaction: Default::default(),
        }
        .components_with_width(&s, &chi, width)
        .unwrap();
        let w = worst(&triples(&mc, &exact));
        assert!(w <= 1.0, "width {width}: worst {w:.2}");
    }
}

#[test]
fn error_falls_like_inverse_sqrt_of_samples() {
    let mut ratios = Vec::new();
    for d in [2, 3] {
        let chi = first_sonine_chi(d, ALPHA);
        let s = spec(d, 2, ALPHA, 1.0, 3);
        let run = |samples, seed| {
            MonteCarloEngine {
                samples,
                seed,
                interaction: Default::default(),
            }
            .components(&s, &chi)
            .unwrap()
            .0
        };
        let small = run(25_000, 21);
        let large = run(400_000, 22);
        for (a, b) in small.iter().zip(&large) {
            let (ea, eb) = (a.first_err.as_ref().unwrap(), b.first_err.as_ref().unwrap());
            for j in 0..3 {
                for i in 0..3 {
                    ratios.push(ea[(i, j)] / eb[(i, j)]);
                }
            }
        }
    }
    let m = median(ratios);
    println!("median err(S)/err(16 S) = {m:.3}");
    assert!((m - 4.0).abs() <= 0.6, "median ratio {m}");
}

/// The bits of every estimate and error (`second` is identically zero, see the agreement test).
fn bits(c: &[ComponentMatrices]) -> Vec<u64> {
    let mut v = Vec::new();
    for m in c {
        for x in [&m.first, m.first_err.as_ref().unwrap()] {
            for j in 0..x.ncols() {
                for i in 0..x.nrows() {
                    v.push(x[(i, j)].to_bits());
                }
            }
        }
    }
    v
}

#[test]
fn reproducible_from_the_seed_for_any_thread_count() {
    let s = spec(3, 2, ALPHA, 1.0, 3);
    let chi = [0, 2];
    let engine = MonteCarloEngine {
        samples: 10_001, // not a multiple of the chunk count
        seed: 42,
        interaction: Default::default(),
    };
    let run = |e: &MonteCarloEngine| bits(&e.components(&s, &chi).unwrap().0);
    let a = run(&engine);
    let b = run(&engine);
    assert_eq!(a, b);
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        assert_eq!(pool.install(|| run(&engine)), a, "{threads} threads");
    }
    let c = run(&MonteCarloEngine { seed: 43, ..engine });
    assert_eq!(c.len(), a.len());
    let same = a.iter().zip(&c).filter(|(x, y)| x == y).count();
    assert_eq!(
        same,
        0,
        "{same} of {} numbers unchanged by the seed",
        a.len()
    );
}

#[test]
fn bad_input_is_an_error() {
    let good = spec(3, 1, ALPHA, 1.0, 3);
    let chi = [0, 2];
    let e = |samples| MonteCarloEngine {
        samples,
        seed: 1,
        interaction: Default::default(),
    };
    for samples in [0, 1] {
        assert!(matches!(
            e(samples).components(&good, &chi),
            Err(SonineError::InvalidParameter(_))
        ));
    }
    // (d, l, beta, theta, n, chi_theta) with one bad field each: the spec constructor refuses
    // them, so no engine ever sees an invalid block
    let beta = 0.5 * (1.0 + ALPHA);
    let bad = [
        ((4, 1, beta, 1.0, 3, 1.0), "d"),
        ((3, 1, beta, 1.0, 0, 1.0), "n"),
        ((3, 1, beta, 1.0, 1000, 1.0), "n"),
        ((3, 99, beta, 1.0, 3, 1.0), "l"),
        ((3, 1, beta, 0.0, 3, 1.0), "theta"),
        ((3, 1, beta, 1.0, 3, f64::NAN), "chi_theta"),
        ((3, 1, 1.5, 1.0, 3, 1.0), "beta"),
    ];
    for ((d, l, b, t, n, ct), what) in bad {
        assert!(
            BlockSpec::new(d, l, b, t, n, ct).is_err(),
            "bad {what} accepted"
        );
    }
    assert!(e(100).components(&good, &[0, 99]).is_err());
    for w in [0.5, f64::INFINITY, 100.0] {
        assert!(e(100).components_with_width(&good, &chi, w).is_err());
    }
    assert_eq!(e(100).name(), "montecarlo");
}

/// Through `assemble`: the block carries errors, and Lambda agrees with the Gauss block.
#[test]
fn assembled_block_carries_errors() {
    let req = AssemblyRequest::first_sonine(3, ALPHA, &[0, 1], 3).unwrap();
    let g = assemble(&req, &GaussEngine::default()).unwrap();
    let m = assemble(
        &req,
        &MonteCarloEngine {
            samples: 100_000,
            seed: 9,
            interaction: Default::default(),
        },
    )
    .unwrap();
    assert_eq!(m.engine, "montecarlo");
    for (bg, bm) in g.blocks.iter().zip(&m.blocks) {
        assert!(bg.lambda_err.is_none());
        let err = bm
            .lambda_err
            .as_ref()
            .expect("Monte Carlo block without errors");
        assert!(bm.orders.is_none());
        for j in 0..3 {
            for i in 0..3 {
                let diff = (bm.lambda[(i, j)] - bg.lambda[(i, j)]).abs();
                assert!(
                    diff <= 4.0 * err[(i, j)] + 1e-12,
                    "l={} ({i},{j}): diff {diff:e}, err {:e}",
                    bg.l,
                    err[(i, j)]
                );
            }
        }
    }
}

/// The momentum eigenvalue of the Monte Carlo l = 1 block is zeta0/2 to rounding for any number
/// of samples: row 0 of its collision block is zero to rounding (the four-term test vector of
/// phi = c cancels on every sample, c1' + c2' = c1 + c2) and the drift row 0 is l e_0, so e_0 is
/// an exact left eigenvector. Before the symmetrised estimator, d = 3, alpha = 0.8, N = 4 with
/// 1e5 samples gave 0.3334 against the exact 0.3001. The mass row of l = 0 is exactly zero.
#[test]
fn momentum_eigenvalue_is_exact_and_mass_row_vanishes() {
    use sonine::spectrum;
    for (d, alpha, n, theta, samples, seed) in [
        (3, 0.8, 4, 1.0, 100_000, 1),
        (3, 0.8, 4, 1.0, 2, 2),
        (3, 0.5, 6, 1.5, 1_000, 3),
        (2, 0.8, 4, 1.0, 100_000, 4),
        (2, 0.3, 5, 2.0, 10_000, 5),
    ] {
        let mut req = AssemblyRequest::first_sonine(d, alpha, &[0, 1], n).unwrap();
        req.theta = theta;
        let a = assemble(
            &req,
            &MonteCarloEngine {
                samples,
                seed,
                interaction: Default::default(),
            },
        )
        .unwrap();
        let z = a.zeta0;
        let b1 = a.block(1).unwrap();
        let ev = spectrum::eigenvalues(&b1.lambda).unwrap();
        let modes = spectrum::hydrodynamic_modes(1, &ev, z);
        let m = &modes[0];
        let dev = ((m.found[0] - z / 2.0).powi(2) + m.found[1].powi(2)).sqrt();
        assert!(
            dev < 1e-12,
            "d={d} alpha={alpha} N={n} S={samples}: momentum {:?} vs zeta0/2 = {}",
            m.found,
            z / 2.0
        );
        // the collision row of the invariant c is zero to rounding, the l = 0 mass row exactly
        let scale = (0..n)
            .map(|j| b1.collision[(1, j)].abs())
            .fold(0.0, f64::max);
        let b0 = a.block(0).unwrap();
        let e0 = b0.lambda_err.as_ref().unwrap();
        let e1 = b1.lambda_err.as_ref().unwrap();
        for j in 0..n {
            assert!(b1.collision[(0, j)].abs() < 1e-14 * scale.max(1.0));
            assert!(e1[(0, j)] < 1e-14 * scale.max(1.0));
            assert_eq!(b0.collision[(0, j)], 0.0, "mass row, column {j}");
            assert_eq!(e0[(0, j)], 0.0, "mass row error, column {j}");
        }
        // the density eigenvalue is zero: e_0 is a left eigenvector of Lambda^(0)
        let ev0 = spectrum::eigenvalues(&b0.lambda).unwrap();
        let dens = &spectrum::hydrodynamic_modes(0, &ev0, z)[0];
        assert!(dens.deviation < 1e-12, "density {:?}", dens.found);
    }
}

/// Batch error bars of the eigenvalues: 16 independent batches of 10^4 samples per block at
/// N = 4, blocks l = 0, 1, 2, d = 2 and 3, alpha = 0.8. Against the exact Gauss eigenvalues the
/// deviations in units of the error bar follow Student's t with 15 degrees of freedom
/// (P(|t| > 5) = 1.6e-4, P(|t| < 2) = 0.94), so: every eigenvalue within 5 error bars, at
/// least 75% within 2, and the rms ratio in [0.5, 1.6] (errors neither under- nor grossly
/// overestimated). The conserved modes are exact: density 0, momentum zeta0/2 to 1e-12, with
/// error bars below 1e-12. The first-order cross-check from the element errors is printed.
#[test]
fn batch_eigenvalue_error_bars_cover_the_exact_eigenvalues() {
    use sonine::spectrum::{self, batch_eigenvalues, HydroKind};
    let batches = 16;
    let (mut z, mut lin_ratio) = (Vec::new(), Vec::new());
    for (d, seed) in [(2, 100), (3, 200)] {
        let req = AssemblyRequest::first_sonine(d, 0.8, &[0, 1, 2], 4).unwrap();
        let exact = assemble(&req, &GaussEngine::default()).unwrap();
        let make = |b: usize| -> Box<dyn CollisionEngine> {
            Box::new(MonteCarloEngine {
                samples: 10_000,
                seed: seed + b as u64,
                interaction: Default::default(),
            })
        };
        let bs = batch_eigenvalues(&req, batches, &make).unwrap();
        assert_eq!(bs.batches, batches);
        assert_eq!(bs.blocks.len(), 3);
        let zeta0 = bs.assembly.zeta0;
        for (blk, ex) in bs.blocks.iter().zip(&exact.blocks) {
            assert_eq!(blk.l, ex.l);
            assert_eq!(blk.batch_values.len(), batches);
            let ev = spectrum::eigenvalues(&ex.lambda).unwrap();
            let p = spectrum::pair_eigenvalues(&blk.values, &ev).unwrap();
            let conserved: Vec<usize> = blk
                .hydrodynamic
                .iter()
                .filter(|h| h.mode != HydroKind::Temperature)
                .map(|h| h.index)
                .collect();
            for h in &blk.hydrodynamic {
                let e = h.deviation_err.expect("statistical modes carry an error");
                if h.mode == HydroKind::Temperature {
                    // deviation from -zeta0/2 resolved or not, its error bar is finite
                    assert!(e > 0.0 && e.is_finite());
                } else {
                    assert!(h.deviation < 1e-12 && e < 1e-12, "{h:?}");
                }
                if h.mode == HydroKind::Momentum {
                    assert!((h.found[0] - zeta0 / 2.0).abs() < 1e-12);
                }
            }
            // the first-order estimate from the element errors, for comparison
            let mean = &bs.assembly.blocks.iter().find(|b| b.l == blk.l).unwrap();
            let eig = spectrum::eigen(&mean.lambda).unwrap();
            let lin =
                spectrum::first_order_errors(&eig, mean.lambda_err.as_ref().unwrap()).unwrap();
            // conjugate partners share their error bars
            for (i, v) in blk.values.iter().enumerate() {
                if let Some(j) = blk
                    .values
                    .iter()
                    .position(|w| *w == v.conj() && v.im != 0.0)
                {
                    assert_eq!(blk.errors[i], blk.errors[j]);
                }
            }
            for (i, v) in blk.values.iter().enumerate() {
                if conserved.contains(&i) {
                    continue;
                }
                let x = ev[p[i]];
                let [er, ei] = blk.errors[i];
                assert!(er > 0.0, "l={} eigenvalue {i}: no error bar", blk.l);
                assert!(
                    er < 0.05 * v.norm().max(0.1),
                    "error {er} too large for {v}"
                );
                z.push((v.re - x.re).abs() / er);
                if ei > 0.0 {
                    z.push((v.im - x.im).abs() / ei);
                } else {
                    assert_eq!(v.im, x.im);
                }
                lin_ratio.push(lin[i] / er.hypot(ei));
            }
        }
    }
    let n = z.len();
    let within2 = z.iter().filter(|&&x| x <= 2.0).count();
    let rms = (z.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    let zmax = z.iter().copied().fold(0.0, f64::max);
    lin_ratio.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "{n} eigenvalue parts: max |mc - gauss|/err {zmax:.2}, rms {rms:.3}, {within2} within 2; \
         first-order/batch error: median {:.2}, range {:.2}-{:.2}",
        lin_ratio[lin_ratio.len() / 2],
        lin_ratio[0],
        lin_ratio[lin_ratio.len() - 1]
    );
    assert!(n >= 14, "only {n} eigenvalue parts compared");
    assert!(
        zmax <= 5.0,
        "an eigenvalue is {zmax:.2} error bars from Gauss"
    );
    assert!(within2 * 4 >= n * 3, "{within2} of {n} within 2 error bars");
    assert!((0.5..=1.6).contains(&rms), "rms {rms}");
}
