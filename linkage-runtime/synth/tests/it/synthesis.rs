//! The synthesis against targets whose answer is known, its constraints recomputed
//! independently, its determinism, the real stride, and the design's evaluation against an
//! independent circle intersection and against the macro's own code path for `model_rs`.

use linkage_sim::Side;
use linkage_synth::gait::DEFAULT_BODY_WEIGHT_SUPPORT;
use linkage_synth::{
    evaluate, synthesize, Driven, FourBarDesign, GaitRecord, MassModel, Reported, SearchConfig,
    SearchResult, Target,
};
use std::f64::consts::TAU;

use crate::common;
use common::{check_constraints, Emitted};

fn design(
    o0: [f64; 2],
    o4: [f64; 2],
    l: [f64; 4],
    arm_angle_deg: f64,
    branch: Side,
    sense: f64,
    phase: f64,
) -> FourBarDesign {
    FourBarDesign {
        crank_pivot: o0,
        rocker_pivot: o4,
        crank: l[0],
        coupler: l[1],
        rocker: l[2],
        arm: l[3],
        arm_angle: arm_angle_deg.to_radians(),
        branch,
        sense,
        phase,
    }
}

/// Known crank-rockers: both branches, both senses, different placements, lengths and phases.
pub fn known() -> Vec<FourBarDesign> {
    vec![
        design(
            [0.1, -0.9],
            [0.45, -0.7],
            [0.1, 0.35, 0.3, 0.25],
            30.0,
            Side::Right,
            1.0,
            1.0,
        ),
        design(
            [-0.2, -0.4],
            [-0.6, -0.45],
            [0.1, 0.35, 0.3, 0.2],
            -60.0,
            Side::Left,
            -1.0,
            4.0,
        ),
        design(
            [0.3, -1.2],
            [0.0, -0.85],
            [0.12, 0.4, 0.35, 0.3],
            100.0,
            Side::Right,
            -1.0,
            2.5,
        ),
        design(
            [-0.5, -0.8],
            [-0.1, -1.0],
            [0.12, 0.4, 0.35, 0.15],
            -150.0,
            Side::Left,
            1.0,
            5.5,
        ),
    ]
}

/// The target a design traces in one period of 1.2 s ([`common::traced`]), with a load of
/// -100 - 50 cos N.
fn target_of(d: &FourBarDesign) -> (Target, Vec<[f64; 2]>) {
    common::traced(d, |c| -100.0 - 50.0 * c)
}

fn run(target: &Target, load: &[[f64; 2]], budget: usize, seed: u64) -> SearchResult {
    let config = SearchConfig {
        seed,
        budget,
        ..SearchConfig::default()
    };
    synthesize(target, load, &MassModel::default(), &config, &mut |_| {}).unwrap()
}

#[test]
fn known_crank_rockers_are_recovered_to_half_a_millimetre() {
    let config = SearchConfig::default();
    for (k, d) in known().iter().enumerate() {
        check_constraints(d, &config);
        let (target, load) = target_of(d);
        let r = run(&target, &load, 40_000, 7);
        eprintln!(
            "case {k}: {:.3e} mm RMS timed, {} evaluations, {:.2} s",
            1e3 * r.evaluation.timed_rms,
            r.evaluations,
            r.wall_s
        );
        assert!(r.evaluation.timed_rms <= 0.5e-3, "case {k}: {:?}", r.best);
        assert!(r.evaluations <= 40_000);
    }
}

#[test]
fn every_reported_design_meets_the_constraints_and_the_search_is_deterministic() {
    let stride = GaitRecord::builtin()
        .first_complete_stride(DEFAULT_BODY_WEIGHT_SUPPORT)
        .unwrap();
    let target = Target::from(&stride);
    let a = run(&target, &stride.load, 30_000, 3);
    let b = run(&target, &stride.load, 30_000, 3);
    let config = SearchConfig::default();
    check_constraints(&a.best, &config);
    assert!(!a.pareto.is_empty());
    for p in &a.pareto {
        check_constraints(&p.design, &config);
    }
    common::assert_front_torque(&a.pareto, &target, &stride.load);
    for w in a.pareto.windows(2) {
        assert!(w[0].timed_rms <= w[1].timed_rms && w[0].torque_rms > w[1].torque_rms);
    }
    assert_eq!(a.best, b.best);
    assert_eq!(a.pareto, b.pareto);
    assert_eq!(a.evaluation, b.evaluation);
    assert_eq!(a.evaluations, b.evaluations);
    let c = run(&target, &stride.load, 30_000, 4);
    assert_ne!(a.best, c.best, "another seed, another search");
}

#[test]
fn the_real_stride_gets_a_design_better_than_the_gait_trainer() {
    let stride = GaitRecord::builtin()
        .first_complete_stride(DEFAULT_BODY_WEIGHT_SUPPORT)
        .unwrap();
    let target = Target::from(&stride);
    let r = run(&target, &stride.load, 60_000, 1);
    let e = &r.evaluation;
    eprintln!(
        "real stride: {:.2} mm timed, {:.2} mm shape, {:.1} deg, {:.1} N m RMS, {} evaluations in {:.2} s",
        1e3 * e.timed_rms,
        1e3 * e.shape_rms,
        e.min_transmission_deg,
        e.torque_rms,
        r.evaluations,
        r.wall_s
    );
    // The GaitTrainer: 82.4 mm (tests/gait_trainer_fit.rs); scipy's DE: 26.6 mm, so below
    // both.
    assert!(e.timed_rms < 0.0266, "{e:?}");
    assert!(e.shape_rms <= e.timed_rms);
    assert!(e.torque_rms > 0.0 && e.torque_peak >= e.torque_rms);
}

/// The footplate by circle intersection written here: O1 on the crank circle, O2 on the side of
/// O1 -> O4 the branch names, O3 at the arm angle from O1 -> O2.
fn footplate_by_hand(d: &FourBarDesign, q: f64) -> [f64; 2] {
    let o1 = [
        d.crank_pivot[0] + d.crank * q.cos(),
        d.crank_pivot[1] + d.crank * q.sin(),
    ];
    let (dx, dy) = (d.rocker_pivot[0] - o1[0], d.rocker_pivot[1] - o1[1]);
    let dist = dx.hypot(dy);
    let a = (dist * dist + d.coupler.powi(2) - d.rocker.powi(2)) / (2.0 * dist);
    let h = (d.coupler.powi(2) - a * a).sqrt();
    let e = [dx / dist, dy / dist];
    let left = [-e[1], e[0]];
    let s = if d.branch == Side::Left { 1.0 } else { -1.0 };
    let o2 = [
        o1[0] + a * e[0] + s * h * left[0],
        o1[1] + a * e[1] + s * h * left[1],
    ];
    let phi = (o2[1] - o1[1]).atan2(o2[0] - o1[0]) + d.arm_angle;
    [o2[0] + d.arm * phi.cos(), o2[1] + d.arm * phi.sin()]
}

#[test]
fn the_footplate_agrees_with_a_circle_intersection_on_both_branches() {
    for d in known() {
        for k in 0..72 {
            let q = k as f64 * TAU / 72.0 - 1.0;
            let (a, b) = (d.footplate(q).unwrap(), footplate_by_hand(&d, q));
            assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-12, "{q} {a:?} {b:?}");
        }
    }
}

/// The batch (SIMD lanes) footplate is the scalar one on both branches, bit for bit, over 73
/// angles (a tail of one) with NaNs among them, which get their own errors; `footplates`
/// stores the same values and reports the first failing angle's index and error.
#[test]
fn the_batch_footplate_is_the_footplate_on_both_branches() {
    for d in known() {
        let mut q: Vec<f64> = (0..73).map(|k| k as f64 * TAU / 72.0 - 1.0).collect();
        (q[9], q[40]) = (f64::NAN, f64::NAN);
        let mut batch = Vec::new();
        d.footplate_batch(&q, |f| batch.push(f));
        assert_eq!(batch.len(), q.len());
        for (i, (f, &q)) in batch.iter().zip(&q).enumerate() {
            assert_eq!(
                format!("{f:?}"),
                format!("{:?}", d.footplate(q)),
                "state {i}"
            );
            assert_eq!(f.is_err(), i == 9 || i == 40);
        }
        let mut out = vec![[0.0; 2]; q.len()];
        let (k, e) = d.footplates(&q, &mut out).unwrap_err();
        assert_eq!(
            (k, format!("{e:?}")),
            (9, format!("{:?}", d.footplate(q[9]).unwrap_err()))
        );
        assert_eq!(
            out[..9],
            batch[..9]
                .iter()
                .map(|f| *f.as_ref().unwrap())
                .collect::<Vec<_>>()
        );
        d.footplates(&q[10..40], &mut out).unwrap();
        assert_eq!(
            out[..30],
            q[10..40]
                .iter()
                .map(|&q| d.footplate(q).unwrap())
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn model_rs_through_the_macros_own_derivation_reproduces_the_design() {
    let mass = MassModel::default();
    for d in known() {
        let emitted = Emitted::new(d.model_rs("Synthesised", &mass));
        // The terms (mirrored for a left-branch design) equal the emitted model's.
        let terms_at = d.terms_fn(&mass);
        for k in 0..36 {
            let (q, qd) = (k as f64 * 0.17 - 2.0, 3.0 - 0.2 * k as f64);
            emitted.assert_reproduces(q, qd, d.footplate(q).unwrap(), &terms_at(q, qd).unwrap());
        }
    }
}

#[test]
fn evaluation_figures_follow_from_the_path_and_the_torque() {
    let d = known()[0];
    let (target, load) = target_of(&d);
    let e = evaluate(&d, &target, &load, &MassModel::default()).unwrap();
    assert!(e.timed_rms < 1e-12 && e.shape_rms < 1e-9, "{e:?}");
    let shifted = FourBarDesign {
        crank_pivot: [d.crank_pivot[0] + 0.01, d.crank_pivot[1]],
        rocker_pivot: [d.rocker_pivot[0] + 0.01, d.rocker_pivot[1]],
        ..d
    };
    let e2 = evaluate(&shifted, &target, &load, &MassModel::default()).unwrap();
    assert!((e2.timed_rms - 0.01).abs() < 1e-12 && (e2.timed_max - 0.01).abs() < 1e-12);
    assert!(e2.shape_rms <= e2.timed_rms);
    let rms = (e.torque.iter().map(|r| r.tau * r.tau).sum::<f64>() / 60.0).sqrt();
    assert!((e.torque_rms - rms).abs() < 1e-12);
    for r in &e.torque {
        assert!((r.power - r.tau * r.qd).abs() < 1e-12 && r.qdd == 0.0);
        assert!((r.qd - TAU / 1.2).abs() < 1e-12);
    }
    assert!(evaluate(&d, &target, &load[1..], &MassModel::default()).is_err());
}

#[test]
fn the_shape_fit_finds_a_known_curve_traced_at_a_varying_speed() {
    let config = SearchConfig::default();
    for d in known() {
        // The curve traced with the crank speed varying by +-40 %: no constant speed follows it.
        let n = 60;
        let t: Vec<f64> = (0..n).map(|k| 1.2 * k as f64 / n as f64).collect();
        let points = t
            .iter()
            .map(|&t| {
                let u = TAU * t / 1.2;
                d.footplate(d.phase + d.sense * (u + 0.4 * u.sin()))
                    .unwrap()
            })
            .collect();
        let target = Target { t, points };
        let start = FourBarDesign {
            crank: d.crank - 0.005,
            rocker: d.rocker + 0.005,
            arm: d.arm + 0.01,
            ..d
        };
        let timed = evaluate(&d, &target, &vec![[0.0; 2]; n], &MassModel::default()).unwrap();
        assert!(timed.timed_rms > 0.01, "{}", timed.timed_rms);
        let fit =
            linkage_synth::minimise_shape(&target, &config, &[start], 20_000, &mut |_| {}).unwrap();
        // Recovered (to 7 um at worst of the four), well inside the 0.5 mm.
        assert!(fit.shape_rms < 1e-4, "{} {:?}", fit.shape_rms, fit.design);
        assert!(fit.evaluations <= 20_000);
        check_constraints(&fit.design, &config);
        // The profile is the crank angle of each sample, to the precision of the fit.
        let again = evaluate(
            &fit.design,
            &target,
            &vec![[0.0; 2]; n],
            &MassModel::default(),
        );
        assert_eq!(again.unwrap().shape_angles, fit.angles);
    }
}
