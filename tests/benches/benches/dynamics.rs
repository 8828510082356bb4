//! The generated single-pass dynamics against the two alternatives a user would otherwise
//! have: the Newton-Euler formulation on the run-time mechanism, and finite differences of the
//! generated kinematics; and every term over a sweep of states against CasADi's generated C
//! for the same function (`casadi/generate.py`, CasADi 3.8.2 SX, built by `build.rs` with gcc
//! `-O3 -march=native`; the test `tests/tests/it/casadi.rs` checks that both give the same terms).
//!
//! `cargo bench -p linkage-benches --bench dynamics`
//!
//! The sweep group reports the time of [`Sweep::LEN`] calls (one call is that over
//! [`Sweep::LEN`]), one implementation after the other; docs/speed.md's numbers are from the same
//! sweep timed in interleaved rounds, which a loaded machine disturbs less:
//!
//! ```sh
//! cargo run --release -p linkage-benches --bin terms_calls -- time 1000
//! ```
//!
//! Instruction counts of 1e6 calls over the same states (callgrind; valgrind cannot run the
//! AVX-512 code of `-march=native` here, so the C is built for AVX2 + FMA for this):
//!
//! ```sh
//! CASADI_MARCH=x86-64-v3 cargo build --release -p linkage-benches --bin terms_calls
//! for impl in casadi f64 f32; do
//!     valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!         target/release/terms_calls $impl 1000000
//! done
//! ```

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use linkage_runtime::{Linkage, Mechanism, Terms};
use linkage_sim::inverse_dynamics;
use linkage_tests::{casadi, Sweep};
use models::{GaitTrainer, GaitTrainerParametric};
use std::hint::black_box;

/// The generated pose of the gait trainer (fixed-size storage).
type GaitPose = <GaitTrainer as Linkage>::Pose<f64>;

/// d11, dd11, g, J and dJ/dq from central differences of generated poses (what one would
/// compute without symbolic derivatives), step 1e-5 rad.
fn finite_difference_terms(m: &GaitTrainer, mech: &Mechanism, q: f64) -> [f64; 7] {
    let h = 1e-5;
    let poses: Vec<GaitPose> = [-2.0, -1.0, 0.0, 1.0, 2.0]
        .iter()
        .map(|k| m.pose(q + k * h).unwrap())
        .collect();
    let d11_at = |a: &GaitPose, b: &GaitPose, step: f64| {
        let mut d11 = 0.0;
        let mut e = 0;
        for (k, link) in mech.links.iter().enumerate() {
            let w = (b.link_angles[k] - a.link_angles[k]) / step;
            for el in &link.masses {
                let vx = (b.coms[e][0] - a.coms[e][0]) / step;
                let vy = (b.coms[e][1] - a.coms[e][1]) / step;
                d11 += el.mass * (vx * vx + vy * vy) + el.inertia * w * w;
                e += 1;
            }
        }
        d11
    };
    let height = |p: &GaitPose| {
        let mut y = 0.0;
        let mut e = 0;
        for link in &mech.links {
            for el in &link.masses {
                y += el.mass * p.coms[e][1];
                e += 1;
            }
        }
        y * mech.gravity
    };
    let f = mech.footplate;
    let d11 = d11_at(&poses[1], &poses[3], 2.0 * h);
    let dd11 =
        (d11_at(&poses[2], &poses[4], 2.0 * h) - d11_at(&poses[0], &poses[2], 2.0 * h)) / (2.0 * h);
    let g = (height(&poses[3]) - height(&poses[1])) / (2.0 * h);
    let jx = (poses[3].points[f][0] - poses[1].points[f][0]) / (2.0 * h);
    let jy = (poses[3].points[f][1] - poses[1].points[f][1]) / (2.0 * h);
    let djx =
        (poses[3].points[f][0] - 2.0 * poses[2].points[f][0] + poses[1].points[f][0]) / (h * h);
    let djy =
        (poses[3].points[f][1] - 2.0 * poses[2].points[f][1] + poses[1].points[f][1]) / (h * h);
    [d11, dd11, g, jx, jy, djx, djy]
}

fn bench(c: &mut Criterion) {
    let m = GaitTrainer;
    let mech = m.mechanism();
    let (q, qd, qdd, f) = (0.7, 3.5, 12.0, [0.0, -300.0]);
    let mut group = c.benchmark_group("gait_trainer");
    group.bench_function("generated terms (f64)", |b| {
        b.iter(|| m.terms(black_box(q), black_box(qd)).unwrap())
    });
    group.bench_function("generated terms (f32)", |b| {
        b.iter(|| m.terms(black_box(q as f32), black_box(qd as f32)).unwrap())
    });
    // The same linkage with every number a runtime parameter (its parameter-only values folded
    // by `new`): what a parameter study or the synthesis pays per call.
    let parametric = GaitTrainerParametric::default();
    group.bench_function("generated terms, parametric model (f64)", |b| {
        b.iter(|| {
            black_box(&parametric)
                .terms(black_box(q), black_box(qd))
                .unwrap()
        })
    });
    group.bench_function("generated torque", |b| {
        b.iter(|| {
            m.torque(black_box(q), black_box(qd), black_box(qdd), black_box(f))
                .unwrap()
        })
    });
    group.bench_function("newton-euler torque", |b| {
        b.iter(|| inverse_dynamics(&mech, black_box(q), black_box(qd), black_box(qdd), f).unwrap())
    });
    group.bench_function("finite differences of generated poses", |b| {
        b.iter(|| finite_difference_terms(&m, &mech, black_box(q)))
    });
    group.bench_function("generated pose", |b| {
        b.iter(|| m.pose(black_box(q)).unwrap())
    });
    group.finish();
}

/// Times `terms` at every state of `states`, one call each.
fn bench_sweep<S: Copy>(
    group: &mut BenchmarkGroup<WallTime>,
    name: &str,
    states: &[(S, S)],
    terms: impl Fn(S, S) -> Terms<S>,
) {
    group.bench_function(name, |b| {
        b.iter(|| {
            for &(q, qd) in states {
                black_box(terms(black_box(q), black_box(qd)));
            }
        })
    });
}

/// Every term of the GaitTrainer at the states of [`Sweep`]: CasADi's C and our generated
/// `terms` in f64 and f32, in one run.
fn bench_casadi(c: &mut Criterion) {
    let m = GaitTrainer;
    let sweep = Sweep::new();
    let mut group = c.benchmark_group("gait_trainer_sweep");
    group.throughput(Throughput::Elements(Sweep::LEN as u64));
    bench_sweep(
        &mut group,
        "casadi C (gcc -O3 -march=native)",
        &sweep.f64,
        casadi::gait_trainer_terms,
    );
    bench_sweep(&mut group, "generated terms (f64)", &sweep.f64, |q, qd| {
        m.terms(q, qd).unwrap()
    });
    bench_sweep(&mut group, "generated terms (f32)", &sweep.f32, |q, qd| {
        m.terms(q, qd).unwrap()
    });
    group.finish();
}

criterion_group!(benches, bench, bench_casadi);
criterion_main!(benches);
