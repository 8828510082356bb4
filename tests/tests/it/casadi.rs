//! CasADi's terms of the GaitTrainer (`benches/casadi/`: the geometry written again, derived by
//! CasADi, its generated C) against our generated `GaitTrainer.terms`: the peer of the bench is
//! an independent reference, and the bench times the same computation.

use linkage_runtime::{Linkage, Terms};
use linkage_tests::casadi;
use models::GaitTrainer;
use std::f64::consts::PI;

/// Each field of the terms with its name.
fn fields(t: &Terms<f64>) -> [(&'static str, f64); 12] {
    let values = t.values();
    core::array::from_fn(|k| (Terms::<f64>::NAMES[k], values[k]))
}

/// At 3601 crank angles over three turns (both senses) and at speeds from rest to 30 rad/s of
/// either sign, every term agrees to 1e-12 of its largest magnitude over the sweep at that
/// speed. Relative to the term itself would fail only where it crosses zero (g, J, dJ/dq, dd11
/// and c11 do): there the value is a difference of terms of that magnitude, so its rounding
/// is relative to the magnitude, not to the small difference. The two agree to 4e-15 of it.
#[test]
fn casadi_terms_agree_with_generated_terms() {
    let n = 3600;
    let angles: Vec<f64> = (0..=n)
        .map(|k| -3.0 * PI + 6.0 * PI * k as f64 / n as f64)
        .collect();
    for qd in [-30.0, -3.5, -1e-3, 0.0, 1e-6, 0.7, 2.0, 12.0, 30.0] {
        let pairs: Vec<_> = angles
            .iter()
            .map(|&q| {
                let ours = GaitTrainer.terms(q, qd).unwrap();
                (q, fields(&ours), fields(&casadi::gait_trainer_terms(q, qd)))
            })
            .collect();
        for i in 0..12 {
            let scale = pairs.iter().map(|p| p.1[i].1.abs()).fold(0.0, f64::max);
            for (q, ours, theirs) in &pairs {
                let (name, a) = ours[i];
                let b = theirs[i].1;
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{name} at q = {q} rad, qd = {qd} rad/s: generated {a}, CasADi {b} \
                     (largest |{name}| over the sweep {scale})"
                );
            }
        }
    }
}

/// The generated C reads two arguments, writes one result and needs no work space: the shapes
/// `casadi::gait_trainer_terms` passes (it gives null work-space pointers).
#[test]
fn casadi_function_needs_no_work_space() {
    assert_eq!(casadi::work_sizes(), [2, 1, 0, 0]);
}
