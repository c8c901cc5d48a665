//! Per-sample standard deviation and throughput of the Monte Carlo engine against the exact Gauss
//! engine: `cargo run --release --example mc_variance`.
//!
//! For each block of d = 3 and d = 2, alpha = 0.8, first-Sonine chi, N = 4, it prints the median
//! over the elements of A = first + second of sqrt(S) x (standard error) for each Sonine
//! component (the per-sample standard deviation), the largest |MC - Gauss| / error, and the
//! samples per second (wall time). With MC_DUMP set, every element's per-sample standard deviation
//! is written to stderr as `d l k row column sd`.

use sonine::collision::{
    gauss::GaussEngine, montecarlo::MonteCarloEngine, BlockSpec, CollisionEngine,
};
use std::time::Instant;

fn main() {
    let samples: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(400_000);
    let alpha = 0.8;
    for d in [3, 2] {
        for l in 0..=2 {
            let spec = BlockSpec::new(d, l, 0.5 * (1.0 + alpha), 1.0, 4, 1.0).unwrap();
            let chi = [0, 2];
            let (exact, _) = GaussEngine::default().components(&spec, &chi).unwrap();
            let eng = MonteCarloEngine {
                samples,
                seed: 7,
                interaction: Default::default(),
            };
            let t0 = Instant::now();
            let (mc, _) = eng.components(&spec, &chi).unwrap();
            let dt = t0.elapsed().as_secs_f64();
            let mut sd = Vec::new();
            let mut zmax: f64 = 0.0;
            for (m, g) in mc.iter().zip(&exact) {
                let (e1, e2) = (
                    m.first_err.as_ref().unwrap(),
                    m.second_err.as_ref().unwrap(),
                );
                for j in 0..4 {
                    for i in 0..4 {
                        let e = (e1[(i, j)].powi(2) + e2[(i, j)].powi(2)).sqrt();
                        let v = m.first[(i, j)] + m.second[(i, j)];
                        let x = g.first[(i, j)] + g.second[(i, j)];
                        if std::env::var_os("MC_DUMP").is_some() {
                            eprintln!("{d} {l} {} {i} {j} {:e}", m.k, e * (samples as f64).sqrt());
                        }
                        if e > 0.0 {
                            sd.push(e * (samples as f64).sqrt());
                            zmax = zmax.max((v - x).abs() / e);
                        }
                    }
                }
            }
            sd.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let med = if sd.is_empty() { 0.0 } else { sd[sd.len() / 2] };
            println!(
                "d = {d} l = {l}: median per-sample sd {med:.4}, {} nonzero errors, max z {zmax:.2}, {:.3e} samples/s",
                sd.len(),
                samples as f64 / dt
            );
        }
    }
}
