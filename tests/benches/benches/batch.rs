//! Batch evaluation in SIMD lanes (`Linkage::terms_batch`, `Linkage::footplate_batch`, feature
//! `simd` of the core) against the scalar loop over the same states, in one run.
//!
//! `cargo bench -p linkage-benches --bench batch`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use linkage_runtime::lanes::Batch;
use linkage_runtime::{Linkage, LinkageError, Terms};
use models::GaitTrainer;
use std::hint::black_box;

/// States per batch: a synthesis footplate grid has 1440, a stride 119.
const N: usize = 1024;

/// `N` states spread over a turn, `qd` in [-5, 5) rad/s, as `S`.
fn states<S: Batch>() -> (Vec<S>, Vec<S>) {
    let golden = 0.618_033_988_749_895;
    (0..N)
        .map(|i| {
            let u = (i as f64 * golden).fract();
            (
                S::lit(u * std::f64::consts::TAU),
                S::lit(10.0 * u * u - 5.0),
            )
        })
        .unzip()
}

fn scalar_and_batch<S: Batch>(c: &mut Criterion, label: &str) {
    let m = GaitTrainer;
    let (q, qd) = states::<S>();
    let mut group = c.benchmark_group(format!("batch_{label}"));
    group.throughput(Throughput::Elements(N as u64));
    let mut terms: Vec<Result<Terms<S>, LinkageError>> = Vec::with_capacity(N);
    group.bench_function(BenchmarkId::new("terms", "scalar loop"), |b| {
        b.iter(|| {
            terms.clear();
            let (q, qd) = (black_box(&q), black_box(&qd));
            terms.extend(q.iter().zip(qd).map(|(&q, &qd)| m.terms(q, qd)));
            black_box(&terms);
        })
    });
    group.bench_function(BenchmarkId::new("terms", "batch"), |b| {
        b.iter(|| {
            terms.clear();
            m.terms_batch(black_box(&q), black_box(&qd), |r| terms.push(r));
            black_box(&terms);
        })
    });
    let mut feet: Vec<Result<[S; 2], LinkageError>> = Vec::with_capacity(N);
    group.bench_function(BenchmarkId::new("footplate", "scalar loop"), |b| {
        b.iter(|| {
            feet.clear();
            feet.extend(black_box(&q).iter().map(|&q| m.footplate(q)));
            black_box(&feet);
        })
    });
    group.bench_function(BenchmarkId::new("footplate", "batch"), |b| {
        b.iter(|| {
            feet.clear();
            m.footplate_batch(black_box(&q), |r| feet.push(r));
            black_box(&feet);
        })
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    scalar_and_batch::<f64>(c, "f64");
    scalar_and_batch::<f32>(c, "f32");
}

criterion_group!(benches, bench);
criterion_main!(benches);
