//! Tails of the Monte Carlo errors: over many seeds, the fraction of elements of the symmetrised
//! collision matrices farther than 3 and 4 standard errors from the exact Gauss value (normal
//! statistics: 2.7e-3 and 6.3e-5), and the rms of the deviations in units of the error.
//! `cargo run --release --example mc_tails -- SEEDS SAMPLES`.

use sonine::collision::{
    gauss::GaussEngine, montecarlo::MonteCarloEngine, BlockSpec, CollisionEngine,
};

fn main() {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let samples: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let alpha = 0.7;
    for n in [3, 5, 8] {
        let (mut count, mut b3, mut b4, mut z2, mut zmax) = (0usize, 0usize, 0usize, 0.0, 0.0f64);
        for d in [2, 3] {
            for l in 0..=2 {
                for theta in [1.0, 1.5] {
                    let spec = BlockSpec::new(d, l, 0.5 * (1.0 + alpha), theta, n, 1.0).unwrap();
                    let chi = [0, 2];
                    let (exact, _) = GaussEngine::default().components(&spec, &chi).unwrap();
                    for seed in 0..seeds {
                        let eng = MonteCarloEngine {
                            samples,
                            seed: 1000 * seed + 7,
                            interaction: Default::default(),
                        };
                        let (mc, _) = eng.components(&spec, &chi).unwrap();
                        for (m, g) in mc.iter().zip(&exact) {
                            let e = m.first_err.as_ref().unwrap();
                            for j in 0..n {
                                for i in 0..n {
                                    if l <= 1 && i == 0 {
                                        continue; // conserved rows
                                    }
                                    let x = g.first[(i, j)] + g.second[(i, j)];
                                    let z = (m.first[(i, j)] - x).abs() / e[(i, j)];
                                    count += 1;
                                    b3 += usize::from(z > 3.0);
                                    b4 += usize::from(z > 4.0);
                                    z2 += z * z;
                                    zmax = zmax.max(z);
                                }
                            }
                        }
                    }
                }
            }
        }
        println!(
            "N = {n}: {count} elements, beyond 3 err {:.2e}, beyond 4 err {:.2e}, rms {:.3}, max {zmax:.2}",
            b3 as f64 / count as f64,
            b4 as f64 / count as f64,
            (z2 / count as f64).sqrt()
        );
    }
}
