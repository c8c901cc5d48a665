//! Monte Carlo throughput: `cargo run --release --example mc_throughput -- D L N SAMPLES` runs one
//! block (alpha = 0.8, first-Sonine chi) and prints the wall time; run it under
//! `RAYON_NUM_THREADS=1` and `/usr/bin/time` to get the CPU time per sample on one core.

use sonine::collision::{montecarlo::MonteCarloEngine, BlockSpec, CollisionEngine};
use std::time::Instant;

fn main() {
    let a: Vec<u64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("integer arguments D L N SAMPLES"))
        .collect();
    let (d, l, n, samples) = (a[0] as usize, a[1] as usize, a[2] as usize, a[3]);
    let spec = BlockSpec::new(d, l, 0.9, 1.0, n, 1.0).unwrap();
    let t0 = Instant::now();
    let (m, _) = MonteCarloEngine {
        samples,
        seed: 1,
        interaction: Default::default(),
    }
    .components(&spec, &[0, 2])
    .unwrap();
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "d = {d}, l = {l}, N = {n}: {samples} samples in {dt:.3} s wall ({:.3e} samples/s); A[1][1] = {:.6}",
        samples as f64 / dt,
        m[0].first[(1, 1)]
    );
}
