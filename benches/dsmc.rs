//! HCS collision throughput of the DSMC engine: accepted collisions of a d = 3, alpha = 0.5 run
//! (one cell of 50 000 particles, 20 collisions per particle per iteration, no burn-in), and the
//! same on 20 cells (1e6 particles) across the rayon pool.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sonine::dsmc::hcs::{run, HcsConfig};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dsmc_hcs");
    g.sample_size(10);
    for particles in [50_000usize, 1_000_000] {
        let cfg = HcsConfig {
            d: 3,
            alpha: 0.5,
            particles,
            collisions: 20.0,
            burn_in: 0.0,
            ..Default::default()
        };
        g.throughput(Throughput::Elements((particles as f64 * 10.0) as u64));
        g.bench_function(format!("collisions_{particles}"), |b| {
            b.iter(|| run(&cfg).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
