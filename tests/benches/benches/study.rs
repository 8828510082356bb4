//! The heavy parts of the study: one simulated second of computed-torque control at 1 kHz
//! (10 RK4 substeps per period) along the E2 plan, against the same second under PD (the
//! cheapest controller, so the ratio shows what the model-based law costs), and one full E8
//! force-to-torque map (one generated Jacobian per degree, one by one and in SIMD lanes as E8
//! computes it) against the same map from
//! Newton-Euler solves.
//!
//! `cargo bench -p linkage-benches --bench study`

use criterion::{criterion_group, criterion_main, Criterion};
use linkage_sim::{
    inverse_dynamics, simulate, ComputedTorque, Model, ModelLaw, NoForce, Pd, SimConfig,
    WristArcPlan,
};
use models::GaitTrainer;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let m = GaitTrainer;
    let plan = WristArcPlan::to_folded_dead_centre(&m, 0.0, 1.0).expect("the E2 plan");
    let config = SimConfig::default();
    let mut group = c.benchmark_group("study");
    group.sample_size(20);
    group.bench_function("1 s of CTC at 1 kHz", |b| {
        b.iter(|| {
            let mut ctc = ModelLaw::new(&m, ComputedTorque::new(150.0, 70.0).unwrap());
            simulate(&m, &mut ctc, &plan, &NoForce, &config).unwrap()
        })
    });
    group.bench_function("1 s of PD at 1 kHz", |b| {
        b.iter(|| {
            let mut pd = Pd::new(10_000.0, 200.0).unwrap();
            simulate(&m, &mut pd, &plan, &NoForce, &config).unwrap()
        })
    });
    group.bench_function("E8 map, generated Jacobian (361 angles)", |b| {
        b.iter(|| {
            (0..=360)
                .map(|deg| {
                    let j = Model::terms(&m, black_box(f64::from(deg).to_radians()), 0.0)
                        .unwrap()
                        .jacobian;
                    (-j[0], -j[1])
                })
                .collect::<Vec<_>>()
        })
    });
    group.bench_function("E8 map, generated terms in SIMD lanes (361 angles)", |b| {
        let q: Vec<f64> = (0..=360).map(|deg| f64::from(deg).to_radians()).collect();
        let qd = vec![0.0; q.len()];
        b.iter(|| {
            Model::terms_batch(&m, black_box(&q), &qd)
                .into_iter()
                .map(|t| {
                    let j = t.unwrap().jacobian;
                    (-j[0], -j[1])
                })
                .collect::<Vec<_>>()
        })
    });
    let mech = m.mechanism();
    group.bench_function("E8 map, Newton-Euler (361 angles x 3 solves)", |b| {
        b.iter(|| {
            (0..=360)
                .map(|deg| {
                    let q = black_box(f64::from(deg).to_radians());
                    let base = inverse_dynamics(&mech, q, 0.0, 0.0, [0.0, 0.0])
                        .unwrap()
                        .torque;
                    let fx = inverse_dynamics(&mech, q, 0.0, 0.0, [1.0, 0.0])
                        .unwrap()
                        .torque;
                    let fy = inverse_dynamics(&mech, q, 0.0, 0.0, [0.0, 1.0])
                        .unwrap()
                        .torque;
                    (fx - base, fy - base)
                })
                .collect::<Vec<_>>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
