//! Criterion benches: exact Gauss assembly of the l = 0, 1, 2 blocks (issue 2).
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sonine::collision::{assemble, gauss::GaussEngine, AssemblyRequest};
use std::time::Duration;

fn bench_assembly(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut g = c.benchmark_group("assemble_l012");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for d in [2usize, 3] {
        for n in [4usize, 8, 12, 16] {
            let req = AssemblyRequest::first_sonine(d, 0.8, &[0, 1, 2], n).unwrap();
            g.bench_with_input(BenchmarkId::new(format!("d{d}"), n), &req, |b, req| {
                b.iter(|| assemble(req, &GaussEngine::default()).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_assembly);
criterion_main!(benches);
