//! Scaling of the exact assembly and of the solve with N (docs/performance.md): for d = 2, 3 and
//! N = 8, 12, 16, 24, 32, 48, the median wall time of assembling the blocks l = 0, 1, 2 (theta = 3,
//! first-Sonine chi at alpha = 0.5; all threads) and of `transport::evaluate` on that assembly
//! (kappa, mu, eta), and the log-log slopes between successive N.
//!
//! `cargo run --release --example scaling -- [d] [largest N]`
use sonine::collision::{assemble, gauss::GaussEngine, AssemblyRequest};
use sonine::model::reference::ReferenceState;
use sonine::transport::{evaluate, Quantities};
use std::time::Instant;

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    t[t.len() / 2]
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let dims: Vec<usize> = match a.first() {
        Some(d) => vec![d.parse().expect("d")],
        None => vec![2, 3],
    };
    let nmax: usize = a.get(1).map_or(48, |x| x.parse().expect("N"));
    println!("d N assembly_s solve_s slope_assembly slope_solve");
    for d in dims {
        let refs = ReferenceState::first_sonine(d, 0.5).expect("reference");
        let mut prev: Option<(usize, f64, f64)> = None;
        for n in [8usize, 12, 16, 24, 32, 48]
            .into_iter()
            .filter(|&n| n <= nmax)
        {
            let mut req = AssemblyRequest::first_sonine(d, 0.5, &[0, 1, 2], n).expect("request");
            req.theta = 3.0;
            let reps = if n >= 48 {
                1
            } else if n >= 24 {
                3
            } else {
                5
            };
            let mut ta = Vec::new();
            let mut asm = None;
            for _ in 0..reps {
                let t0 = Instant::now();
                asm = Some(assemble(&req, &GaussEngine::default()).expect("assembly"));
                ta.push(t0.elapsed().as_secs_f64());
            }
            let asm = asm.expect("one assembly");
            let ts: Vec<f64> = (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    let _ = evaluate(&asm, &refs, &Quantities::ALL, None).expect("solve");
                    t0.elapsed().as_secs_f64()
                })
                .collect();
            let (ma, ms) = (median(ta), median(ts));
            let slope = |a: f64, b: f64, n0: usize| (b / a).ln() / (n as f64 / n0 as f64).ln();
            let (sa, ss) = match prev {
                Some((n0, a0, s0)) => (
                    format!("{:.2}", slope(a0, ma, n0)),
                    format!("{:.2}", slope(s0, ms, n0)),
                ),
                None => ("-".into(), "-".into()),
            };
            println!("{d} {n} {ma:.5} {ms:.6} {sa} {ss}");
            prev = Some((n, ma, ms));
        }
    }
}
