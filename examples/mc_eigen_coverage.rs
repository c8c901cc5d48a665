//! Coverage of the batch error bars of Monte Carlo eigenvalues: over many seeds, the fractions of
//! eigenvalue parts (real and imaginary, conserved modes excluded) within 1, 2 and 3 error bars of
//! the exact Gauss eigenvalues, and the rms ratio. With B batches the ratio follows Student's t
//! with B - 1 degrees of freedom. `cargo run --release --example mc_eigen_coverage -- SEEDS
//! BATCHES SAMPLES_PER_BATCH`.

use sonine::collision::{
    assemble, gauss::GaussEngine, montecarlo::MonteCarloEngine, AssemblyRequest, CollisionEngine,
};
use sonine::spectrum::{self, batch_eigenvalues, HydroKind};

fn main() {
    let a: Vec<u64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (seeds, batches, per) = (
        a.first().copied().unwrap_or(20),
        a.get(1).copied().unwrap_or(8) as usize,
        a.get(2).copied().unwrap_or(10_000),
    );
    let mut z = Vec::new();
    for d in [2, 3] {
        let req = AssemblyRequest::first_sonine(d, 0.8, &[0, 1, 2], 4).unwrap();
        let exact = assemble(&req, &GaussEngine::default()).unwrap();
        for seed in 0..seeds {
            let make = |b: usize| -> Box<dyn CollisionEngine> {
                Box::new(MonteCarloEngine::batch(
                    per * batches as u64,
                    batches,
                    1000 + seed,
                    b,
                ))
            };
            let bs = batch_eigenvalues(&req, batches, &make).unwrap();
            for (blk, ex) in bs.blocks.iter().zip(&exact.blocks) {
                let ev = spectrum::eigenvalues(&ex.lambda).unwrap();
                let p = spectrum::pair_eigenvalues(&blk.values, &ev).unwrap();
                for (i, v) in blk.values.iter().enumerate() {
                    let conserved = blk
                        .hydrodynamic
                        .iter()
                        .any(|h| h.index == i && h.mode != HydroKind::Temperature);
                    if conserved {
                        continue;
                    }
                    let x = ev[p[i]];
                    let [er, ei] = blk.errors[i];
                    z.push((v.re - x.re).abs() / er);
                    if ei > 0.0 {
                        z.push((v.im - x.im).abs() / ei);
                    }
                }
            }
        }
    }
    let n = z.len() as f64;
    let frac = |k: f64| z.iter().filter(|&&x| x <= k).count() as f64 / n;
    let rms = (z.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    println!(
        "{} parts, B = {batches}: within 1: {:.3}, 2: {:.3}, 3: {:.3}; rms {rms:.3}; max {:.2}",
        z.len(),
        frac(1.0),
        frac(2.0),
        frac(3.0),
        z.iter().copied().fold(0.0, f64::max)
    );
}
