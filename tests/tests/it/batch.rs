//! Batch evaluation in SIMD lanes (`Linkage::terms_batch`, `Linkage::footplate_batch`) against
//! the scalar calls, state by state: the same error where the scalar call fails, the same
//! terms to a few ulps where it succeeds, for every model of the models file, in batches that
//! mix failing and passing states and of every tail length.

use linkage_runtime::lanes::Batch;
use linkage_runtime::{Input, Linkage};
use models::{
    CrankDisc, CrankRocker, DragLink, GaitTrainer, GaitTrainerParametric, JansenLeg, LinearRocker,
    OffsetSliderCrank, QuickReturn, StephensonSixBar, WattSixBar,
};

/// A scalar with lanes, and its machine epsilon.
trait Float: Batch + Into<f64> + PartialEq {
    const EPSILON: f64;
}
impl Float for f64 {
    const EPSILON: f64 = f64::EPSILON;
}
impl Float for f32 {
    const EPSILON: f64 = f32::EPSILON as f64;
}

/// `|x - y|` in ulps of `scale` (0 where they are equal, even at a zero scale).
fn ulps_of<S: Float>(x: S, y: S, scale: f64) -> f64 {
    if x == y {
        0.0
    } else {
        (x.into() - y.into()).abs() / (scale * S::EPSILON)
    }
}

/// A deterministic spread of states: `q` over `[lo, hi)`, `qd` over `[-5, 5)`, with a NaN `q`
/// and an infinite `qd` among them.
fn states(n: usize, lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut q, mut qd): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|i| {
            let u = (i as f64 * 0.618_033_988_749_895).fract();
            let v = (i as f64 * 0.754_877_666_246_693).fract();
            (lo + (hi - lo) * u, 10.0 * v - 5.0)
        })
        .unzip();
    q[n / 3] = f64::NAN;
    qd[n / 2] = f64::INFINITY;
    (q, qd)
}

/// `terms_batch` and `footplate_batch` of `m` at `(q, qd)` against the scalar calls: equal
/// errors, and every `Ok` value within `ulps` of the term's largest magnitude over the states
/// (its scale); returns the largest difference found, in those units, and how many states
/// failed.
fn compare<L: Linkage, S: Float>(m: &L, q: &[S], qd: &[S], ulps: f64) -> (f64, usize) {
    let scalar: Vec<_> = q.iter().zip(qd).map(|(&q, &qd)| m.terms(q, qd)).collect();
    let mut batch = Vec::new();
    m.terms_batch(q, qd, |r| batch.push(r));
    assert_eq!(batch.len(), q.len());
    let mut scale = [0.0f64; 12];
    for t in scalar.iter().flatten() {
        for (s, v) in scale.iter_mut().zip(t.values()) {
            *s = s.max(v.into().abs());
        }
    }
    let (mut worst, mut failed) = (0.0f64, 0);
    for (i, (s, b)) in scalar.iter().zip(&batch).enumerate() {
        match (s, b) {
            (Ok(s), Ok(b)) => {
                for (k, (x, y)) in s.values().into_iter().zip(b.values()).enumerate() {
                    let d = ulps_of(x, y, scale[k]);
                    assert!(d <= ulps, "{} state {i} term {k}: {x:?} vs {y:?}", L::NAME);
                    worst = worst.max(d);
                }
            }
            (Err(s), Err(b)) => {
                // Debug text: a NaN input's error holds NaN, which `==` never matches.
                assert_eq!(format!("{s:?}"), format!("{b:?}"), "{} state {i}", L::NAME);
                failed += 1;
            }
            _ => panic!("{} state {i}: scalar {s:?}, batch {b:?}", L::NAME),
        }
    }
    let mut feet = Vec::new();
    m.footplate_batch(q, |r| feet.push(r));
    for (i, f) in feet.iter().enumerate() {
        match (m.footplate(q[i]), f) {
            (Ok(s), Ok(b)) => {
                for k in 0..2 {
                    let d = ulps_of(s[k], b[k], scale[6 + k]);
                    assert!(d <= ulps, "{} footplate {i}: {s:?} vs {b:?}", L::NAME);
                    worst = worst.max(d);
                }
            }
            (Err(s), Err(b)) => assert_eq!(format!("{s:?}"), format!("{b:?}")),
            (s, b) => panic!("{} footplate {i}: scalar {s:?}, batch {b:?}", L::NAME),
        }
    }
    (worst, failed)
}

macro_rules! every_model {
    ($f:ident) => {{
        $f(&GaitTrainer);
        $f(&GaitTrainerParametric::default());
        $f(&CrankRocker);
        $f(&DragLink);
        $f(&CrankDisc);
        $f(&JansenLeg);
        $f(&WattSixBar);
        $f(&StephensonSixBar);
        $f(&OffsetSliderCrank);
        $f(&QuickReturn);
        $f(&LinearRocker);
    }};
}

/// The agreement of a lane's terms with the scalar call's, in ulps of each term's largest
/// magnitude over the states (f64: 2.2e-16, f32: 1.2e-7 per ulp). The lanes' `sin_cos` is within
/// an ulp or two of the scalar one (`linkage_runtime::lanes`' tests); the models' derivatives
/// amplify that near their toggles: measured at most 19 ulps over 4001 states, except the
/// Jansen leg (three dyads in a chain, 8.6 deg from a toggle at its closest): 60 when the
/// dyads' derivatives differentiated their closed forms, 68.7 since they come from the circle
/// constraints (the same exact derivatives, another order of roundings; this bound was 64
/// before that change, and is 128 after it: about twice the worst, room for other samples).
const ULPS: f64 = 128.0;

/// `q` over a turn and more either side, or over the linear input's stroke and beyond it (the
/// `LinearRocker` closes for `q` in [-0.162, 0.862] m, so about a fifth of its states fail).
fn range<L: Linkage>() -> (f64, f64) {
    match L::INPUT {
        Input::Revolute => (-7.0, 7.0),
        Input::Prismatic => (-0.3, 1.0),
    }
}

#[test]
fn f64_lanes_match_the_scalar_calls() {
    fn check<L: Linkage>(m: &L) {
        let (lo, hi) = range::<L>();
        let (q, qd) = states(4001, lo, hi);
        let (worst, failed) = compare(m, &q, &qd, ULPS);
        println!(
            "{} f64: worst {worst:.1} ulps of scale, {failed} failed",
            L::NAME
        );
    }
    every_model!(check);
}

#[test]
fn f32_lanes_match_the_scalar_calls() {
    fn check<L: Linkage>(m: &L) {
        let (lo, hi) = range::<L>();
        let (q, qd) = states(4001, lo, hi);
        let q: Vec<f32> = q.iter().map(|&x| x as f32).collect();
        let qd: Vec<f32> = qd.iter().map(|&x| x as f32).collect();
        let (worst, failed) = compare(m, &q, &qd, ULPS);
        println!(
            "{} f32: worst {worst:.1} ulps of scale, {failed} failed",
            L::NAME
        );
    }
    every_model!(check);
}

/// Every length from 0 to 19 (whole vectors and every tail), with failing states (out of the
/// stroke, or a NaN input) at every position of a vector among passing ones: each state gets
/// the scalar call's own result.
#[test]
fn every_length_and_every_mix_of_failing_lanes() {
    let m = LinearRocker;
    for n in 0..20 {
        for bad in 0..n.max(1) {
            let q: Vec<f64> = (0..n)
                .map(|i| match i {
                    _ if i == bad => f64::NAN,
                    _ if (i + bad) % 3 == 0 => 1.5,
                    _ => 0.02 * i as f64,
                })
                .collect();
            let qd = vec![1.0; n];
            let (_, failed) = compare(&m, &q, &qd, ULPS);
            let expected = (0..n).filter(|&i| i == bad || (i + bad) % 3 == 0).count();
            assert_eq!(failed, expected, "n = {n}, bad = {bad}");
            let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
            let qd32 = vec![1.0f32; n];
            assert_eq!(compare(&m, &q32, &qd32, ULPS).1, expected);
        }
    }
}

#[test]
#[should_panic(expected = "one qd per q")]
fn q_and_qd_must_pair_up() {
    GaitTrainer.terms_batch(&[0.1, 0.2], &[0.0], |_| {});
}

/// The object-safe view: a generated model's `Model::terms_batch` is its lanes'
/// (`Linkage::terms_batch`), a hand-written model's the scalar calls one by one, exactly.
#[test]
fn the_model_view_batches_too() {
    use linkage_sim::test_models::FourBarModel;
    use linkage_sim::Model;
    let (q, qd) = states(203, -7.0, 7.0);
    let generated: &dyn Model = &GaitTrainer;
    let mut lanes = Vec::new();
    Linkage::terms_batch(&GaitTrainer, &q, &qd, |r| lanes.push(r));
    let view = generated.terms_batch(&q, &qd);
    assert_eq!(format!("{view:?}"), format!("{lanes:?}"));
    // Lanes that differ from the scalar calls (here, by rounding) show which path ran.
    let scalar: Vec<_> = q
        .iter()
        .zip(&qd)
        .map(|(&q, &qd)| Linkage::terms(&GaitTrainer, q, qd))
        .collect();
    assert_ne!(format!("{view:?}"), format!("{scalar:?}"));
    let hand: &dyn Model = &FourBarModel::default();
    let one_by_one: Vec<_> = q
        .iter()
        .zip(&qd)
        .map(|(&q, &qd)| hand.terms(q, qd))
        .collect();
    assert_eq!(
        format!("{:?}", hand.terms_batch(&q, &qd)),
        format!("{one_by_one:?}")
    );
}
