//! Tests of the Monte Carlo collision engine against the exact Gauss engine.
//!
//! Every element of `first` and `second` of every Sonine component must lie within 4 standard
//! errors (+1e-12) of the exact value; a wrong alpha must be detected by the same check; the errors
//! must fall like S^(-1/2); results must be reproducible from the seed for any thread count.

use faer::Mat;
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

/// (value, exact, error) of every element of first and second of every component.
fn triples(mc: &[ComponentMatrices], exact: &[ComponentMatrices]) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for (m, g) in mc.iter().zip(exact) {
        assert_eq!(m.k, g.k);
        let pairs: [(&Mat<f64>, &Mat<f64>, &Mat<f64>); 2] = [
            (&m.first, &g.first, m.first_err.as_ref().unwrap()),
            (&m.second, &g.second, m.second_err.as_ref().unwrap()),
        ];
        for (v, x, e) in pairs {
            for j in 0..v.ncols() {
                for i in 0..v.nrows() {
                    out.push((v[(i, j)], x[(i, j)], e[(i, j)]));
                }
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

/// 9 blocks x 2 components x first/second x 9 elements = 324 elements, each within 4 standard
/// errors (+1e-12) of the exact value; 36 of them (the mass rows of the three l = 0 blocks) are
/// exactly zero with zero error, the other 288 enter the statistics. The deviations were measured
/// to be Gaussian (over 90 seeds the fractions beyond 3 and 4 errors matched the normal 2.7e-3
/// and 6.3e-5), so for a random seed this check fails with probability about 288 x 6.3e-5 = 2%
/// even for a correct engine; the seeds are fixed, so the test is deterministic.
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
    let (mut sum_z2, mut count) = (0.0, 0usize);
    for (idx, &(d, l, theta, chi_theta)) in cases.iter().enumerate() {
        let chi = first_sonine_chi(d, ALPHA);
        assert_eq!(chi, vec![0, 2]);
        let s = BlockSpec::new(d, l, 0.5 * (1.0 + ALPHA), theta, 3, chi_theta).unwrap();
        let (exact, _) = GaussEngine::default().components(&s, &chi).unwrap();
        let engine = MonteCarloEngine {
            samples: 200_000,
            seed: 1 + idx as u64,
        };
        let (mc, orders) = engine.components(&s, &chi).unwrap();
        assert!(orders.is_none());
        let t = triples(&mc, &exact);
        assert_eq!(t.len(), 2 * 2 * 9);
        let w = worst(&t);
        for &(v, x, e) in t.iter().filter(|x| x.2 > 0.0) {
            let z = (v - x).abs() / e;
            max_z = max_z.max(z);
            sum_z2 += z * z;
            count += 1;
        }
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
        // every error is positive and finite, except the mass-conservation row (l = 0, n = 0),
        // which is exactly zero with zero error
        for (i, &(v, _, e)) in t.iter().enumerate() {
            let row = i % 3; // column-major 3 x 3 matrices
            if l == 0 && row == 0 {
                assert!(v == 0.0 && e == 0.0, "l = 0 mass row: {v} +- {e}");
            } else {
                assert!(e > 0.0 && e.is_finite(), "error {e}");
            }
        }
    }
    // the errors are not overestimated either: rms of (mc - gauss)/err near 1 (measured 0.80 to
    // 1.17 over 30 seeds)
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
        let s = spec(d, 1, ALPHA, 1.0, 3);
        let run = |samples, seed| {
            MonteCarloEngine { samples, seed }
                .components(&s, &chi)
                .unwrap()
                .0
        };
        let small = run(25_000, 21);
        let large = run(400_000, 22);
        for (a, b) in small.iter().zip(&large) {
            for (ea, eb) in [
                (a.first_err.as_ref().unwrap(), b.first_err.as_ref().unwrap()),
                (
                    a.second_err.as_ref().unwrap(),
                    b.second_err.as_ref().unwrap(),
                ),
            ] {
                for j in 0..3 {
                    for i in 0..3 {
                        ratios.push(ea[(i, j)] / eb[(i, j)]);
                    }
                }
            }
        }
    }
    let m = median(ratios);
    println!("median err(S)/err(16 S) = {m:.3}");
    assert!((m - 4.0).abs() <= 0.6, "median ratio {m}");
}

fn bits(c: &[ComponentMatrices]) -> Vec<u64> {
    let mut v = Vec::new();
    for m in c {
        for x in [
            &m.first,
            &m.second,
            m.first_err.as_ref().unwrap(),
            m.second_err.as_ref().unwrap(),
        ] {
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
    let e = |samples| MonteCarloEngine { samples, seed: 1 };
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
