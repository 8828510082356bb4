//! Two independent formulations agree, and the free linkage conserves energy.
//!
//! The Lagrangian torque comes from the generated code (symbolic derivatives of the closed-form
//! kinematics); the Newton-Euler torque from `linkage_runtime::newton_euler`, which works on the
//! run-time mechanism description alone (numeric velocity and acceleration analysis, free-body
//! equations of every link solved with nalgebra). They share no code but the models file.

use linkage_runtime::Linkage;
use linkage_sim::inverse_dynamics;
use models::{
    CrankDisc, CrankRocker, DragLink, GaitTrainer, GaitTrainerParametric,
    GaitTrainerParametricParams, JansenLeg, LinearRocker, OffsetSliderCrank, QuickReturn,
    StephensonSixBar, WattSixBar,
};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Agreement to 1e-9 relative: both are exact formulations evaluated in f64 through a few
/// hundred operations (round-off ~1e-13 relative) and an SVD solve whose condition number
/// stays below ~10 for these linkages away from toggles (round-off ~1e-14); 1e-9 leaves four
/// orders of margin and still catches any modelling error, which is O(1) relative.
fn agree<L: Linkage>(m: &L, q: f64, qd: f64, qdd: f64, f: [f64; 2]) -> Result<(), String> {
    let lagrange = m.torque(q, qd, qdd, f).map_err(|e| e.to_string())?;
    let ne = inverse_dynamics(&m.mechanism(), q, qd, qdd, f).map_err(|e| e.to_string())?;
    // The scale of the torque's parts: a sum that cancels must not make the test relative
    // to zero.
    let t = m.terms(q, qd).unwrap();
    let scale = (t.d11 * qdd).abs()
        + (t.c11 * qd).abs()
        + t.g.abs()
        + (t.jacobian[0] * f[0]).abs()
        + (t.jacobian[1] * f[1]).abs();
    if (lagrange - ne.torque).abs() <= 1e-9 * scale {
        Ok(())
    } else {
        Err(format!(
            "Lagrange {lagrange} vs Newton-Euler {} at q = {q}, qd = {qd}, qdd = {qdd}, F = {f:?}",
            ne.torque
        ))
    }
}

fn state() -> impl Strategy<Value = (f64, f64, f64, [f64; 2])> {
    (
        -PI..PI,
        -15.0..15.0f64,
        -200.0..200.0f64,
        (-500.0..500.0f64, -800.0..800.0f64),
    )
        .prop_map(|(q, qd, qdd, (fx, fy))| (q, qd, qdd, [fx, fy]))
}

/// A state of the linear rocker, `q` in m inside its stroke (-0.162 m to 0.862 m), `qd` in
/// m/s, `qdd` in m/s^2.
fn linear_state() -> impl Strategy<Value = (f64, f64, f64, [f64; 2])> {
    (
        -0.15..0.85f64,
        -2.0..2.0f64,
        -50.0..50.0f64,
        (-500.0..500.0f64, -800.0..800.0f64),
    )
        .prop_map(|(q, qd, qdd, (fx, fy))| (q, qd, qdd, [fx, fy]))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn offset_slider_crank_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&OffsetSliderCrank, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn quick_return_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&QuickReturn, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn linear_rocker_lagrange_equals_newton_euler((q, qd, qdd, f) in linear_state()) {
        if let Err(e) = agree(&LinearRocker, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn gait_trainer_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&GaitTrainer, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn crank_rocker_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&CrankRocker, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn drag_link_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&DragLink, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn crank_disc_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&CrankDisc, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn jansen_leg_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&JansenLeg, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn watt_six_bar_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&WattSixBar, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn stephenson_six_bar_lagrange_equals_newton_euler((q, qd, qdd, f) in state()) {
        if let Err(e) = agree(&StephensonSixBar, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }

    #[test]
    fn random_geometries_lagrange_equals_newton_euler(
        (q, qd, qdd, f) in state(),
        scale in (0.9..1.1f64, 0.9..1.1f64, 0.5..2.0f64, -0.05..0.05f64, 0.0..0.4f64),
    ) {
        let d = GaitTrainerParametricParams::default();
        let m = GaitTrainerParametric::new(GaitTrainerParametricParams {
            l1: d.l1 * scale.0,
            l2: d.l2 * scale.1,
            m2: d.m2 * scale.2,
            c2_across: scale.3,
            c2_along: scale.4,
            c4_across: -scale.3,
            ..d
        });
        prop_assume!(m.pose(q).is_ok());
        if let Err(e) = agree(&m, q, qd, qdd, f) { prop_assert!(false, "{}", e); }
    }
}

/// Integrates the free linkage (tau = 0, F = 0) with classical RK4, written here so that the
/// check does not depend on the runtime's simulator.
fn free_run<L: Linkage>(m: &L, q0: f64, qd0: f64, dt: f64, t_end: f64) -> (f64, f64) {
    free_run_with(m, q0, qd0, dt, t_end, |t, qd| -(t.c11 * qd + t.g) / t.d11)
}

/// [`free_run`] with the equation of motion `qdd = accel(terms, qd)` given.
fn free_run_with<L: Linkage>(
    m: &L,
    q0: f64,
    qd0: f64,
    dt: f64,
    t_end: f64,
    motion: impl Fn(&linkage_runtime::Terms<f64>, f64) -> f64,
) -> (f64, f64) {
    let accel = |q: f64, qd: f64| motion(&m.terms(q, qd).unwrap(), qd);
    let energy = |q: f64, qd: f64| {
        let t = m.terms(q, qd).unwrap();
        t.kinetic + t.potential
    };
    let (mut q, mut qd) = (q0, qd0);
    let e0 = energy(q, qd);
    let mut worst: f64 = 0.0;
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        let k1 = (qd, accel(q, qd));
        let k2 = (
            qd + 0.5 * dt * k1.1,
            accel(q + 0.5 * dt * k1.0, qd + 0.5 * dt * k1.1),
        );
        let k3 = (
            qd + 0.5 * dt * k2.1,
            accel(q + 0.5 * dt * k2.0, qd + 0.5 * dt * k2.1),
        );
        let k4 = (qd + dt * k3.1, accel(q + dt * k3.0, qd + dt * k3.1));
        q += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        qd += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        worst = worst.max((energy(q, qd) - e0).abs());
    }
    (worst, e0)
}

/// RK4's energy error per unit time is O(dt^4); at dt = 0.5 ms over 10 s of a linkage swinging
/// through full turns it is ~1e-9 J. The bound 1e-6 J (1e-6 relative to ~1..10 J of energy)
/// fails for any inconsistency between d11, c11 and g, which shows up as a drift of order
/// 1e-2 J or more within the first swing.
#[test]
fn free_gait_trainer_conserves_energy_for_ten_seconds() {
    for (q0, qd0) in [(0.0, 0.0), (1.0, 8.0), (-2.0, -12.0)] {
        let (drift, e0) = free_run(&GaitTrainer, q0, qd0, 5e-4, 10.0);
        assert!(
            drift < 1e-6,
            "energy drift {drift} J from {e0} J (q0 = {q0}, qd0 = {qd0})"
        );
    }
}

#[test]
fn free_drag_link_conserves_energy_for_ten_seconds() {
    let (drift, e0) = free_run(&DragLink, 0.3, 6.0, 5e-4, 10.0);
    assert!(drift < 1e-6, "energy drift {drift} J from {e0} J");
}

#[test]
fn free_crank_disc_conserves_energy_for_ten_seconds() {
    let (drift, e0) = free_run(&CrankDisc, 0.3, 6.0, 5e-4, 10.0);
    assert!(drift < 1e-6, "energy drift {drift} J from {e0} J");
}

#[test]
fn free_jansen_leg_conserves_energy_for_ten_seconds() {
    for (q0, qd0) in [(0.3, 6.0), (2.0, -10.0)] {
        let (drift, e0) = free_run(&JansenLeg, q0, qd0, 5e-4, 10.0);
        assert!(
            drift < 1e-6,
            "energy drift {drift} J from {e0} J (q0 = {q0})"
        );
    }
}

#[test]
fn free_watt_six_bar_conserves_energy_for_ten_seconds() {
    for (q0, qd0) in [(0.3, 6.0), (2.0, -10.0)] {
        let (drift, e0) = free_run(&WattSixBar, q0, qd0, 5e-4, 10.0);
        assert!(
            drift < 1e-6,
            "energy drift {drift} J from {e0} J (q0 = {q0})"
        );
    }
}

#[test]
fn free_stephenson_six_bar_conserves_energy_for_ten_seconds() {
    for (q0, qd0) in [(0.3, 6.0), (2.0, -10.0)] {
        let (drift, e0) = free_run(&StephensonSixBar, q0, qd0, 5e-4, 10.0);
        assert!(
            drift < 1e-6,
            "energy drift {drift} J from {e0} J (q0 = {q0})"
        );
    }
}

#[test]
fn free_slider_models_conserve_energy_for_ten_seconds() {
    let runs = [
        (
            "OffsetSliderCrank",
            free_run(&OffsetSliderCrank, 0.3, 6.0, 5e-4, 10.0),
        ),
        (
            "QuickReturn",
            free_run(&QuickReturn, 2.0, -10.0, 5e-4, 10.0),
        ),
        // q in m: from rest 0.25 m beyond where the rocker hangs straight down.
        (
            "LinearRocker",
            free_run(&LinearRocker, 0.3, 0.0, 5e-4, 10.0),
        ),
        (
            "LinearRocker",
            free_run(&LinearRocker, -0.05, 0.5, 5e-4, 10.0),
        ),
    ];
    for (name, (drift, e0)) in runs {
        assert!(drift < 1e-6, "{name}: energy drift {drift} J from {e0} J");
    }
}

/// The check above can fail: the same integration with the Coriolis term dropped drifts by
/// far more than the bound.
#[test]
fn energy_check_detects_a_missing_coriolis_term() {
    let (drift, _) = free_run_with(&GaitTrainer, 1.0, 8.0, 5e-4, 10.0, |t, _| -t.g / t.d11);
    assert!(drift > 1e-3, "drift {drift} J");
}
