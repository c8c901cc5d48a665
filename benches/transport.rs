//! Criterion benches for the transport run-time targets: kappa*, mu*, eta* at one alpha (N = 12, d = 3),
//! an alpha sweep of 50 values (N = 12, d = 3; tabulated in beta and assembled per alpha), and
//! one N = 24 calculation.
use criterion::{criterion_group, criterion_main, Criterion};
use rayon::prelude::*;
use sonine::collision::gauss::GaussEngine;
use sonine::model::reference::ReferenceState;
use sonine::transport::{sweep, transport, Quantities};
use std::time::Duration;

fn one(alpha: f64, n: usize) -> f64 {
    let chi = ReferenceState::first_sonine(3, alpha).unwrap();
    let t = transport(
        &chi,
        n,
        1.0,
        &Quantities::ALL,
        None,
        &GaussEngine::default(),
    )
    .unwrap();
    t.raw.kappa.unwrap().value().unwrap_or(0.0)
}

fn bench_transport(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut g = c.benchmark_group("transport_d3");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5));
    g.bench_function("one_alpha_N12", |b| b.iter(|| one(0.8, 12)));
    g.bench_function("sweep50_N12_tabulated", |b| {
        b.iter(|| {
            let refs: Vec<ReferenceState> = (1..=50)
                .map(|i| ReferenceState::first_sonine(3, 0.02 * i as f64).unwrap())
                .collect();
            sweep(
                &refs,
                12,
                1.0,
                &Quantities::ALL,
                None,
                &GaussEngine::default(),
            )
            .unwrap()
        })
    });
    g.bench_function("sweep50_N12_direct", |b| {
        b.iter(|| {
            (1..=50)
                .into_par_iter()
                .map(|i| one(0.02 * i as f64, 12))
                .sum::<f64>()
        })
    });
    g.measurement_time(Duration::from_secs(20));
    g.bench_function("one_alpha_N24", |b| b.iter(|| one(0.8, 24)));
    g.finish();
}

criterion_group!(benches, bench_transport);
criterion_main!(benches);
