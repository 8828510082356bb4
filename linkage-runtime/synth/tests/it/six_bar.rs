//! The Watt II six-bar synthesis: a target traced by a known six-bar is recovered, every
//! reported design meets the constraints (recomputed from the generated pose and by the law of
//! cosines), and the emitted `model.rs`, read back by the macro's own parser and derivation,
//! reproduces the path.

use linkage_sim::{Linkage, PoseView, Side};
use linkage_synth::six_bar::{feasible_six_bar, RESTARTS};
use linkage_synth::{
    evaluate, synthesize_six_bar, Driven, FourBarDesign, MassModel, Reported, SearchConfig,
    SearchResult, SixBarDesign, Target,
};
use std::f64::consts::{PI, TAU};

use crate::common;
use common::{check_constraints, Emitted};

/// A known six-bar: a crank-rocker path four-bar behind a drag link (ground 30, input crank
/// 120, coupler 130, output 120 mm: s + l = 160 < p + q = 240, the ground the shortest).
pub fn known(branch: Side, sense: f64) -> SixBarDesign {
    let path = FourBarDesign {
        crank_pivot: [0.1, -0.9],
        rocker_pivot: [0.45, -0.7],
        crank: 0.1,
        coupler: 0.35,
        rocker: 0.3,
        arm: 0.25,
        arm_angle: 30f64.to_radians(),
        branch,
        sense,
        phase: 0.0,
    };
    let alpha = 200f64.to_radians();
    SixBarDesign {
        path,
        input_pivot: [0.1 + 0.03 * alpha.cos(), -0.9 + 0.03 * alpha.sin()],
        input_crank: 0.12,
        drag_coupler: 0.13,
        output_link: 0.12,
        offset: 40f64.to_radians(),
        sense,
        phase: 1.0,
    }
}

/// The target a design traces in one period of 1.2 s ([`common::traced`]), with a load of
/// -150 + 50 cos N.
fn target_of(d: &SixBarDesign) -> (Target, Vec<[f64; 2]>) {
    common::traced(d, |c| -150.0 + 50.0 * c)
}

/// The angle at `at` between the directions to `a` and `b`, rad in [0, pi].
fn angle_at(at: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (u, v) = ([a[0] - at[0], a[1] - at[1]], [b[0] - at[0], b[1] - at[1]]);
    (u[0] * v[1] - u[1] * v[0])
        .atan2(u[0] * v[0] + u[1] * v[1])
        .abs()
}

/// Every constraint of `d`, recomputed: the path four-bar as the four-bar tests do; the drag
/// link Grashof with its ground the shortest link (a double crank); over a turn of the input
/// crank through the generated pose, the transmission angles of both loops within the bound
/// and both the drag link's output and the path crank turning exactly once; the lengths and
/// the input pivot within the bounds.
fn check_six_bar(d: &SixBarDesign, config: &SearchConfig) {
    check_constraints(&d.path, config);
    let o4 = d.path.crank_pivot;
    let g = (d.input_pivot[0] - o4[0]).hypot(d.input_pivot[1] - o4[1]);
    let mut l = [g, d.input_crank, d.drag_coupler, d.output_link];
    assert!(
        l[1..].iter().all(|&x| x > g),
        "the ground is not the shortest: {d:?}"
    );
    l.sort_by(f64::total_cmp);
    assert!(l[0] + l[3] <= l[1] + l[2], "not Grashof: {d:?}");
    for len in [d.input_crank, d.drag_coupler, d.output_link] {
        assert!(len >= config.min_link && len <= config.max_link, "{d:?}");
    }
    for k in 0..2 {
        let v = d.input_pivot[k];
        assert!(
            v >= config.footprint[0][k] && v <= config.footprint[1][k],
            "{d:?}"
        );
    }
    let model = d.parametric(&MassModel::default());
    let bound = config.min_transmission_deg.to_radians();
    let steps = 1440;
    let (mut output_turn, mut crank_turn) = (0.0, 0.0);
    let mut last: Option<(f64, f64)> = None;
    for k in 0..=steps {
        let pose = model.pose(k as f64 * TAU / steps as f64).unwrap();
        let p = |n: &str| pose.point(n).unwrap();
        for mu in [
            angle_at(p("O2"), p("O1"), p("O4")),
            angle_at(p("O6"), p("O5"), p("O7")),
        ] {
            assert!(mu >= bound - 1e-9 && mu <= PI - bound + 1e-9, "{mu} {d:?}");
        }
        let dir = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
        let now = (dir(p("O4"), p("O2")), dir(p("O4"), p("O5")));
        if let Some(before) = last {
            let step = |a: f64, b: f64| (a - b + PI).rem_euclid(TAU) - PI;
            output_turn += step(now.0, before.0);
            crank_turn += step(now.1, before.1);
        }
        last = Some(now);
    }
    // The model's input turns once counter-clockwise: both cranks turn once the same way.
    assert!((output_turn - TAU).abs() < 1e-9, "{output_turn} {d:?}");
    assert!((crank_turn - TAU).abs() < 1e-9, "{crank_turn} {d:?}");
    assert!(feasible_six_bar(d, config));
}

fn run(target: &Target, load: &[[f64; 2]], budget: usize) -> SearchResult<SixBarDesign> {
    let config = SearchConfig {
        budget,
        ..SearchConfig::default()
    };
    synthesize_six_bar(target, load, &MassModel::default(), &config, &mut |_| {}).unwrap()
}

#[test]
fn the_known_six_bars_meet_the_constraints() {
    for (branch, sense) in [(Side::Right, 1.0), (Side::Left, -1.0)] {
        check_six_bar(&known(branch, sense), &SearchConfig::default());
    }
}

/// Seeds per known six-bar, and how many of the `2 SEEDS` searches must recover it exactly.
const SEEDS: u64 = 6;
const EXACT_AT_LEAST: usize = 6;

/// The search is a seeded global search, and exact recovery is its usual outcome, not a
/// certainty: over seeds 1-6 of each known six-bar at budget 100 000 it recovered 8 of 12 to
/// rounding (< 1e-9 m RMS: the shape fit finds the path four-bar, the angle fit the drag link
/// that times it), and the other 4 ended between 0.8 and 1.3 mm, where the shape fit had
/// found another four-bar tracing nearly the same curve whose crank angle no drag link within
/// the link bounds reproduces (its output link at the 50 mm bound). Rounding-level changes
/// move which seeds succeed more than how many: 9 of 12 before the kinetic energy was written
/// per link, 8 of 12 after it, 8 of 12 with the search's footplates in SIMD lanes, 11 of 12
/// (the other at 0.97 mm) once scalars and lanes shared one sine-cosine kernel, and 10 of 12
/// (the others at 1.4e-6 m and 1.0 mm) with the dyad's height in units of `|e|^2`. So: at
/// least 6 of 12 exact, none worse than 2 mm, and every reported design of every search within
/// the constraints.
#[test]
fn known_six_bars_are_recovered_and_every_reported_design_meets_the_constraints() {
    let mut exact = Vec::new();
    for (branch, sense) in [(Side::Right, 1.0), (Side::Left, -1.0)] {
        let (target, load) = target_of(&known(branch, sense));
        for seed in 1..=SEEDS {
            let config = SearchConfig {
                budget: 100_000,
                seed,
                ..SearchConfig::default()
            };
            let r = synthesize_six_bar(&target, &load, &MassModel::default(), &config, &mut |_| {})
                .unwrap();
            let rms = r.evaluation.timed_rms;
            assert!(rms < 2e-3, "{branch:?}, seed {seed}: {rms} m, {:?}", r.best);
            if rms < 1e-9 {
                exact.push((branch, seed));
            }
            // The budget is each independent search's.
            assert!(r.evaluations <= RESTARTS * 100_000);
            check_six_bar(&r.best, &config);
            for p in &r.pareto {
                check_six_bar(&p.design, &config);
            }
            common::assert_front_torque(&r.pareto, &target, &load);
        }
    }
    assert!(exact.len() >= EXACT_AT_LEAST, "exact only for {exact:?}");
}

#[test]
fn a_budget_too_small_for_the_six_bar_is_refused() {
    let (target, load) = target_of(&known(Side::Right, 1.0));
    let config = SearchConfig {
        budget: 9999,
        ..SearchConfig::default()
    };
    let e = synthesize_six_bar(&target, &load, &MassModel::default(), &config, &mut |_| {});
    assert!(e.unwrap_err().to_string().contains("budget = 9999"));
}

#[test]
fn the_same_seed_gives_the_same_six_bar() {
    let (target, load) = target_of(&known(Side::Right, 1.0));
    let (a, b) = (run(&target, &load, 10_000), run(&target, &load, 10_000));
    assert_eq!(a.best, b.best);
    assert_eq!(a.evaluation, b.evaluation);
    assert_eq!((a.pareto, a.evaluations), (b.pareto, b.evaluations));
}

#[test]
fn model_rs_through_the_macros_own_derivation_reproduces_the_path_and_terms() {
    let mass = MassModel::default();
    for (branch, sense) in [(Side::Right, 1.0), (Side::Left, -1.0)] {
        let d = known(branch, sense);
        let (target, load) = target_of(&d);
        let e = evaluate(&d, &target, &load, &mass).unwrap();
        let emitted = Emitted::new(d.model_rs("SynthesizedSixBar", &mass));
        let terms_at = d.terms_fn(&mass);
        // The path the evaluation reports (path.csv), at the crank angles of its times.
        let qd = d.sense * TAU / 1.2;
        for (t, f) in target.t.iter().zip(&e.path) {
            let q = d.crank_angle(*t, 1.2);
            emitted.assert_reproduces(q, qd, *f, &terms_at(q, qd).unwrap());
        }
    }
}
