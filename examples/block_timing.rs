//! Times (and optionally dumps) one collision block of the exact Gauss engine: `summed_components`
//! (the call the beta tables make) of block (d, l, N, theta) for every Sonine component of the
//! self-consistent hcs:6 reference at alpha = 0.5 (theta_chi = 1), `reps` times; prints the median
//! and the minimum. With a dump file, writes the matrices (column-major little-endian f64, one
//! N x N matrix per component) for comparing engines (docs/performance.md).
//!
//! `cargo run --release --example block_timing -- d l n theta [reps] [dump-file]`
use sonine::collision::{gauss::GaussEngine, BlockSpec, CollisionEngine};
use std::io::Write;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let d: usize = a[0].parse().unwrap();
    let l: usize = a[1].parse().unwrap();
    let n: usize = a[2].parse().unwrap();
    let theta: f64 = a[3].parse().unwrap();
    let reps: usize = a.get(4).map_or(1, |x| x.parse().unwrap());
    let chi = sonine::hcs::self_consistent_reference(d, 0.5, 6, 1.0).unwrap();
    let comps = chi.components();
    let ks: Vec<usize> = comps.iter().map(|c| c.0).collect();
    let spec = BlockSpec::new(d, l, 0.75, theta, n, 1.0).unwrap();
    let e = GaussEngine::default();
    let mut times = Vec::new();
    let mut out = None;
    for _ in 0..reps {
        let t0 = std::time::Instant::now();
        let (m, _) = e.summed_components(&spec, &ks).unwrap();
        times.push(t0.elapsed().as_secs_f64());
        out = Some(m);
    }
    times.sort_by(|x, y| x.partial_cmp(y).unwrap());
    println!(
        "d{d} l{l} n{n} theta{theta} ks{} median {:.4} s min {:.4} s",
        ks.len(),
        times[times.len() / 2],
        times[0]
    );
    if let Some(p) = a.get(5) {
        let mut f = std::fs::File::create(p).unwrap();
        for m in out.unwrap() {
            for j in 0..n {
                for i in 0..n {
                    f.write_all(&m[(i, j)].to_le_bytes()).unwrap();
                }
            }
        }
    }
}
