//! The synthesis objective (timed path error of one design over the real stride) through the
//! generated code, one footplate at a time and in SIMD lanes (as the search evaluates it),
//! against the same objective through the numeric chain solver on the design's run-time
//! mechanism, in one run; and one whole synthesis.
//!
//! `cargo bench -p linkage-benches --bench synthesis`

use criterion::{criterion_group, criterion_main, Criterion};
use linkage_runtime::Linkage;
use linkage_sim::chain;
use linkage_synth::evaluate::timed_footplates;
use linkage_synth::gait::DEFAULT_BODY_WEIGHT_SUPPORT;
use linkage_synth::{
    synthesize, Driven, FourBarDesign, GaitRecord, MassModel, SearchConfig, Target,
};
use std::hint::black_box;

/// `|f - p|^2`.
fn squared_distance(f: [f64; 2], p: [f64; 2]) -> f64 {
    (f[0] - p[0]).powi(2) + (f[1] - p[1]).powi(2)
}

/// Sum of squared distances between `footplate(q)` and the target at constant crank speed,
/// one state at a time.
fn timed_sum(design: &FourBarDesign, target: &Target, footplate: impl Fn(f64) -> [f64; 2]) -> f64 {
    let period = target.period();
    target
        .t
        .iter()
        .zip(&target.points)
        .map(|(&t, &p)| squared_distance(footplate(design.crank_angle(t, period)), p))
        .sum()
}

/// [`timed_sum`] through the generated code.
fn generated(design: &FourBarDesign, target: &Target) -> f64 {
    let foot = design.footplate_fn();
    timed_sum(design, target, |q| foot(q).unwrap())
}

/// The same sum with the footplates in SIMD lanes and no heap, as the search computes it
/// (`evaluate::timed_footplates`).
fn generated_batch(design: &FourBarDesign, target: &Target) -> f64 {
    let mut sum = 0.0;
    timed_footplates(design, target, |i, f| {
        sum += squared_distance(f, target.points[i]);
    })
    .unwrap();
    sum
}

/// [`timed_sum`] through `linkage_sim::chain::solve` (a right-branch design: no mirroring).
fn numeric(design: &FourBarDesign, target: &Target, mech: &linkage_sim::Mechanism) -> f64 {
    timed_sum(design, target, |q| {
        let f = chain::solve(mech, q, 0.0, 0.0).unwrap().points[mech.footplate].pos;
        [f[0] + design.crank_pivot[0], f[1] + design.crank_pivot[1]]
    })
}

fn bench(c: &mut Criterion) {
    let stride = GaitRecord::builtin()
        .first_complete_stride(DEFAULT_BODY_WEIGHT_SUPPORT)
        .unwrap();
    let target = Target::from(&stride);
    let mass = MassModel::default();
    // The GaitTrainer's geometry, moved 0.5 m down (below the hip).
    let gt = FourBarDesign::gait_trainer();
    let down = |p: [f64; 2]| [p[0], p[1] - 0.5];
    let design = FourBarDesign {
        crank_pivot: down(gt.crank_pivot),
        rocker_pivot: down(gt.rocker_pivot),
        ..gt
    };
    let mech = design.parametric(&mass).mechanism();
    let (a, b) = (
        generated(&design, &target),
        numeric(&design, &target, &mech),
    );
    assert!((a - b).abs() <= 1e-9 * a, "generated {a}, chain {b}");
    let lanes = generated_batch(&design, &target);
    assert!(
        (a - lanes).abs() <= 1e-12 * a,
        "generated {a}, in lanes {lanes}"
    );
    let mut g = c.benchmark_group("timed path objective over the stride");
    g.bench_function("generated footplate", |bch| {
        bch.iter(|| generated(black_box(&design), black_box(&target)))
    });
    g.bench_function("generated footplate in SIMD lanes", |bch| {
        bch.iter(|| generated_batch(black_box(&design), black_box(&target)))
    });
    g.bench_function("numeric chain solver", |bch| {
        bch.iter(|| numeric(black_box(&design), black_box(&target), black_box(&mech)))
    });
    g.finish();
    let mut g = c.benchmark_group("synthesis");
    g.sample_size(10);
    let config = SearchConfig {
        budget: 20_000,
        ..SearchConfig::default()
    };
    g.bench_function("synthesize, budget 20 000", |bch| {
        bch.iter(|| synthesize(&target, &stride.load, &mass, &config, &mut |_| {}).unwrap())
    });
    g.finish();
    // The models' own footplate, for the per-call cost.
    let m = design.parametric(&mass);
    c.bench_function("GaitTrainerParametric::footplate", |bch| {
        bch.iter(|| m.footplate(black_box(0.3_f64)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
