//! Criterion benches: exact Gauss assembly of the l = 0, 1, 2 blocks (small and large bases).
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

/// The blocks a finite-k modes calculation needs: l = 0..8 at N = 12, d = 3, first-Sonine chi
/// (K = 2) and the self-consistent hcs:6 chi (K = 6).
fn bench_assembly_l0to8(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut g = c.benchmark_group("assemble_l0to8");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5));
    let blocks: Vec<usize> = (0..=8).collect();
    let sonine1 = AssemblyRequest::first_sonine(3, 0.9, &blocks, 12).unwrap();
    let hcs6 = AssemblyRequest {
        reference: sonine::hcs::self_consistent_reference(3, 0.9, 6, 1.0).unwrap(),
        ..sonine1.clone()
    };
    for (name, req) in [("sonine1", sonine1), ("hcs6", hcs6)] {
        g.bench_with_input(BenchmarkId::new("d3_n12", name), &req, |b, req| {
            b.iter(|| assemble(req, &GaussEngine::default()).unwrap())
        });
    }
    g.finish();
}

/// One block l = 0, 1, 2 at a time, N = 8, 16, 24, 32, 48, d = 2, 3, theta = 3 (the scale
/// strong-dissipation studies use), first-Sonine chi at alpha = 0.5 (the benches of issue 27;
/// docs/performance.md). With the polar perpendicular rule the d = 3 work grows like N^6 at about
/// a quarter of the tensor rule's constant: 0.3 s at N = 24 and about 15 s at N = 48 per block
/// on one core; filter with e.g. `cargo bench --bench assembly -- large/d2 --quick`.
fn bench_assembly_large(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut g = c.benchmark_group("large");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(1));
    for d in [2usize, 3] {
        for n in [8usize, 16, 24, 32, 48] {
            for l in [0usize, 1, 2] {
                let mut req = AssemblyRequest::first_sonine(d, 0.5, &[l], n).unwrap();
                req.theta = 3.0;
                g.bench_with_input(BenchmarkId::new(format!("d{d}_l{l}"), n), &req, |b, req| {
                    b.iter(|| assemble(req, &GaussEngine::default()).unwrap())
                });
            }
        }
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_assembly,
    bench_assembly_l0to8,
    bench_assembly_large
);
criterion_main!(benches);
