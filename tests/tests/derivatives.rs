//! The generated dynamics against numerical differentiation of the generated kinematics, for
//! every model of the models file and for random geometries (through runtime parameters).
//!
//! Step and tolerance: central differences with step h have truncation error f''' h^2 / 6 and
//! rounding error ~ eps |f| / h. For these linkages (metres, radians, kg) the third
//! derivatives are O(1..100) in the units used, so h = 1e-5 gives truncation ~1e-9 and
//! rounding ~1e-11; checks use |a - b| <= 1e-6 (|a| + scale), which fails for any wrong term
//! (those are off by O(1) relative) and never for round-off.

use linkage_runtime::num_dual::Dual64;
use linkage_runtime::{Linkage, Mechanism, PoseView, WristIk};
use models::{
    CrankDisc, CrankRocker, DragLink, GaitTrainer, GaitTrainerParametric,
    GaitTrainerParametricParams, JansenLeg, LinearRocker, OffsetSliderCrank, QuickReturn,
    StephensonSixBar, WattSixBar,
};
use proptest::prelude::*;
use std::f64::consts::PI;

const H: f64 = 1e-5;
const REL: f64 = 1e-6;

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= REL * (a.abs().max(b.abs()) + scale)
}

fn central(f: impl Fn(f64) -> f64, q: f64) -> f64 {
    (f(q + H) - f(q - H)) / (2.0 * H)
}

/// Wraps an angle difference into (-pi, pi].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// Kinetic energy from central-difference velocities of every centre of mass and link angle
/// along q(t) = q + qd t.
fn kinetic_from_poses<L: Linkage>(m: &L, mech: &Mechanism, q: f64, qd: f64) -> f64 {
    // A time step that moves the crank by H, whatever the speed.
    let dt = H / qd.abs();
    let (a, b) = (m.pose(q - qd * dt).unwrap(), m.pose(q + qd * dt).unwrap());
    let mut t = 0.0;
    let mut e = 0;
    for (k, link) in mech.links.iter().enumerate() {
        let omega = wrap(b.link_angles()[k] - a.link_angles()[k]) / (2.0 * dt);
        for el in &link.masses {
            let vx = (b.coms()[e][0] - a.coms()[e][0]) / (2.0 * dt);
            let vy = (b.coms()[e][1] - a.coms()[e][1]) / (2.0 * dt);
            t += 0.5 * el.mass * (vx * vx + vy * vy) + 0.5 * el.inertia * omega * omega;
            e += 1;
        }
    }
    t
}

/// Every derivative check at one state; `Err` names the failing quantity.
fn check_state<L: Linkage>(m: &L, q: f64, qd: f64) -> Result<(), String> {
    let mech = m.mechanism();
    let t = m.terms(q, qd).map_err(|e| e.to_string())?;
    let ok = |what: &str, a: f64, b: f64, scale: f64| {
        if close(a, b, scale) {
            Ok(())
        } else {
            Err(format!(
                "{what}: generated {a}, numerical {b} at q = {q}, qd = {qd}"
            ))
        }
    };
    let d11 = |q: f64| m.d11(q).unwrap();
    let pot = |q: f64| m.potential(q).unwrap();
    let foot = |i: usize| move |q: f64| m.footplate(q).unwrap()[i];
    let jac = |i: usize| move |q: f64| m.jacobian(q).unwrap()[i];
    let inertia_scale = t.d11.abs();
    ok(
        "kinetic energy",
        t.kinetic,
        kinetic_from_poses(m, &mech, q, qd),
        inertia_scale * qd * qd,
    )?;
    ok(
        "d11 (from kinetic)",
        t.d11,
        2.0 * kinetic_from_poses(m, &mech, q, 1.0),
        inertia_scale,
    )?;
    ok("dd11", t.dd11, central(d11, q), inertia_scale)?;
    ok(
        "c11",
        t.c11,
        0.5 * central(d11, q) * qd,
        inertia_scale * qd.abs(),
    )?;
    ok("g", t.g, central(pot, q), t.potential.abs() + 1.0)?;
    for i in 0..2 {
        ok("J", t.jacobian[i], central(foot(i), q), 1.0)?;
        ok("dJ/dq", t.jacobian_dq[i], central(jac(i), q), 1.0)?;
        ok("footplate", t.footplate[i], m.footplate(q).unwrap()[i], 1.0)?;
    }
    // The single-pass call agrees with the separate functions to the last bits that
    // floating-point reassociation allows.
    ok("d11 (separate)", t.d11, m.d11(q).unwrap(), 0.0)?;
    ok("g (separate)", t.g, m.gravity(q).unwrap(), 1.0)?;
    ok(
        "c11 (separate)",
        t.c11,
        m.c11(q, qd).unwrap(),
        inertia_scale * qd.abs(),
    )?;
    Ok(())
}

/// Dual numbers carry exact first derivatives through the same generated code.
fn check_dual<L: Linkage>(m: &L, q: f64) -> Result<(), String> {
    let x = Dual64::new(q, 1.0);
    let t = m.terms(q, 1.0).map_err(|e| e.to_string())?;
    let d11 = m.d11(x).unwrap();
    let p = m.potential(x).unwrap();
    let f = m.footplate(x).unwrap();
    let j = m.jacobian(x).unwrap();
    let exact = |what: &str, a: f64, b: f64| {
        // Both sides are exact derivatives evaluated in floating point by different
        // expression trees: they agree to round-off (1e-12 relative, with a 1e-12 floor).
        if (a - b).abs() <= 1e-12 * (a.abs().max(b.abs()) + 1.0) {
            Ok(())
        } else {
            Err(format!("{what}: symbolic {a}, dual {b} at q = {q}"))
        }
    };
    exact("dd11", t.dd11, d11.eps)?;
    exact("g", t.g, p.eps)?;
    for i in 0..2 {
        exact("J", t.jacobian[i], f[i].eps)?;
        exact("dJ/dq", t.jacobian_dq[i], j[i].eps)?;
    }
    Ok(())
}

/// Loop closure: every constraint of the mechanism holds at the generated pose.
fn closure_residual<L: Linkage>(m: &L, q: f64) -> f64 {
    let mech = m.mechanism();
    let pose = m.pose(q).unwrap();
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let mut worst: f64 = 0.0;
    for (i, p) in mech.points.iter().enumerate() {
        let here = pose.points()[i];
        let r = match p.kind {
            linkage_runtime::PointKind::Ground { at } => dist(here, at),
            linkage_runtime::PointKind::Crank { pivot, length } => {
                (dist(here, pose.points()[pivot]) - length).abs()
            }
            linkage_runtime::PointKind::Dyad {
                a,
                length_a,
                b,
                length_b,
                ..
            } => (dist(here, pose.points()[a]) - length_a)
                .abs()
                .max((dist(here, pose.points()[b]) - length_b).abs()),
            linkage_runtime::PointKind::Linear { pivot, angle } => {
                let o = pose.points()[pivot];
                dist(here, [o[0] + q * angle.cos(), o[1] + q * angle.sin()])
            }
            linkage_runtime::PointKind::Slider {
                centre,
                length,
                through,
                angle,
                ..
            } => {
                // On the circle, and on the rail: the distance from the line through `through`.
                let (c, t) = (pose.points()[centre], pose.points()[through]);
                let (s, co) = angle.sin_cos();
                let off = (here[1] - t[1]) * co - (here[0] - t[0]) * s;
                (dist(here, c) - length).abs().max(off.abs())
            }
            linkage_runtime::PointKind::Slot {
                pivot,
                through,
                distance,
            } => {
                // At its distance from the pivot, and on the line pivot -> pin.
                let (o, b) = (pose.points()[pivot], pose.points()[through]);
                let (d, r) = ([here[0] - o[0], here[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
                let off = (d[0] * r[1] - d[1] * r[0]) / dist(b, o);
                (dist(here, o) - distance.abs()).abs().max(off.abs())
            }
            linkage_runtime::PointKind::Rigid { .. } => 0.0,
        };
        worst = worst.max(r);
    }
    // Rigid bodies: every pair of points on a link keeps its link-frame distance.
    for link in &mech.links {
        for i in 0..link.points.len() {
            for j in 0..i {
                let world = dist(pose.points()[link.points[i]], pose.points()[link.points[j]]);
                worst = worst.max((world - dist(link.local[i], link.local[j])).abs());
            }
        }
    }
    worst
}

/// Inverse kinematics of the forward wrist returns q on the crank tip's side.
fn ik_round_trip<L: WristIk>(m: &L, q: f64) -> Result<(), String> {
    let mech = m.mechanism();
    let pose = m.pose(q).unwrap();
    let w = pose.point(L::WRIST_POINT).unwrap();
    let crank = &mech.links[mech.crank_link()];
    let (pivot, tip) = (
        pose.points()[crank.points[0]],
        pose.points()[crank.points[1]],
    );
    let cross = (w[0] - pivot[0]) * (tip[1] - pivot[1]) - (w[1] - pivot[1]) * (tip[0] - pivot[0]);
    // cross(wrist - pivot, tip - pivot) > 0: the tip is left of pivot -> wrist.
    let side = if cross > 0.0 {
        linkage_runtime::Side::Left
    } else {
        linkage_runtime::Side::Right
    };
    let sols = m.wrist_ik(w).map_err(|e| e.to_string())?;
    let sol = sols.iter().find(|s| s.branch == side).unwrap();
    if wrap(sol.q - q).abs() < 1e-9 {
        Ok(())
    } else {
        Err(format!("ik gave {:?} for q = {q} (branch {side:?})", sols))
    }
}

fn any_q() -> impl Strategy<Value = f64> {
    -PI..PI
}

fn any_qd() -> impl Strategy<Value = f64> {
    prop_oneof![-20.0..-0.1f64, 0.1..20.0f64]
}

macro_rules! model_properties {
    ($module:ident, $model:expr) => {
        model_properties!($module, $model, q in any_q());
    };
    ($module:ident, $model:expr, q in $any_q:expr) => {
        mod $module {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(256))]
                #[test]
                fn dynamics_match_finite_differences(q in $any_q, qd in any_qd()) {
                    let m = $model;
                    prop_assume!(m.pose(q - 2.0 * H * qd.abs().max(1.0)).is_ok()
                        && m.pose(q + 2.0 * H * qd.abs().max(1.0)).is_ok());
                    if let Err(e) = check_state(&m, q, qd) { prop_assert!(false, "{}", e); }
                }

                #[test]
                fn dual_numbers_agree_with_symbolic_derivatives(q in $any_q) {
                    let m = $model;
                    prop_assume!(m.pose(q).is_ok());
                    if let Err(e) = check_dual(&m, q) { prop_assert!(false, "{}", e); }
                }

                #[test]
                fn loop_closes(q in $any_q) {
                    let m = $model;
                    prop_assume!(m.pose(q).is_ok());
                    let r = closure_residual(&m, q);
                    prop_assert!(r < 1e-12, "closure residual {} m at q = {}", r, q);
                }
            }
        }
    };
    ($module:ident, $model:expr, with wrist) => {
        mod $module {
            use super::*;
            model_properties!(kinematics_and_dynamics, $model);
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(256))]
                #[test]
                fn inverse_kinematics_returns_q(q in any_q()) {
                    let m = $model;
                    prop_assume!(m.pose(q).is_ok());
                    if let Err(e) = ik_round_trip(&m, q) { prop_assert!(false, "{}", e); }
                }
            }
        }
    };
}

model_properties!(gait_trainer, GaitTrainer, with wrist);
model_properties!(crank_rocker, CrankRocker, with wrist);
model_properties!(drag_link, DragLink, with wrist);
// No wrist: its dyad hangs on a rigid point of the crank.
model_properties!(crank_disc, CrankDisc);
// Sliders and slots (no wrist: no dyad joins the crank tip to a ground point).
model_properties!(offset_slider_crank, OffsetSliderCrank);
model_properties!(quick_return, QuickReturn);
// A linear input: q in metres, over the stroke where the rocker's loop closes (-0.162 m to
// 0.862 m, where coupler and rocker stretch straight or fold) less 4 cm at each end: closer to
// the limits d11 grows steeply and central differences of step 1e-5 m lose the 1e-6 relative
// accuracy the checks ask for (at -0.1557 m dd11 is off by 2.2e-6 relative).
model_properties!(linear_rocker, LinearRocker, q in -0.12..0.82f64);
// The six-bars and the Jansen leg: their first dyad joins the crank tip to a ground pivot, so
// each has a wrist (U for the leg, O2 for the six-bars).
model_properties!(jansen_leg, JansenLeg, with wrist);
model_properties!(watt_six_bar, WattSixBar, with wrist);
model_properties!(stephenson_six_bar, StephensonSixBar, with wrist);

/// Random geometries and mass properties around the gait trainer's: lengths within +-15 %,
/// masses and inertias within a factor of two, centres of mass anywhere near their link.
fn random_gait_trainer() -> impl Strategy<Value = GaitTrainerParametric> {
    let d = GaitTrainerParametricParams::default();
    (
        (0.85..1.15f64, 0.85..1.15f64, 0.85..1.15f64, 0.85..1.15f64),
        (0.9..1.1f64, 0.9..1.1f64, 0.5..1.5f64, -90.0..-20.0f64),
        (0.5..2.0f64, 0.5..2.0f64, 0.5..2.0f64, 0.5..2.0f64),
        (-0.1..0.1f64, -0.05..0.05f64, 0.0..0.44f64, -0.05..0.05f64),
        (0.0..0.18f64, 0.0..0.45f64, -0.05..0.05f64, 0.5..2.0f64),
    )
        .prop_map(move |(l, o, m, c1, c2)| {
            GaitTrainerParametric::new(GaitTrainerParametricParams {
                l1: d.l1 * l.0,
                l2: d.l2 * l.1,
                l4: d.l4 * l.2,
                o4x: d.o4x * o.0,
                o4y: d.o4y * o.1,
                l3: d.l3 * o.2,
                arm_angle: o.3.to_radians(),
                m1: d.m1 * m.0,
                m2: d.m2 * m.1,
                m3: d.m3 * m.2,
                m4: d.m4 * m.3,
                c1_along: c1.0,
                c1_across: c1.1,
                c2_along: c1.2,
                c2_across: c1.3,
                c3_along: c2.0,
                c4_along: c2.1,
                c4_across: c2.2,
                i2: d.i2 * c2.3,
                ..d
            })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn random_geometries_match_finite_differences(
        m in random_gait_trainer(), q in any_q(), qd in any_qd(),
    ) {
        // Random geometries need not be Grashof: stay 0.05 rad away from where the loop stops
        // closing. Near such a limit at distance delta the terms grow like delta^(-1/2) and
        // their derivatives like delta^(-n-1/2), so central differences lose accuracy as
        // (H / delta)^2; at delta >= 0.05 that is below 1e-7, inside the tolerance.
        prop_assume!(m.pose(q - 0.05).is_ok() && m.pose(q + 0.05).is_ok());
        if let Err(e) = check_state(&m, q, qd) { prop_assert!(false, "{}", e); }
        if let Err(e) = check_dual(&m, q) { prop_assert!(false, "{}", e); }
        prop_assert!(closure_residual(&m, q) < 1e-12);
        if let Err(e) = ik_round_trip(&m, q) { prop_assert!(false, "{}", e); }
    }
}

#[test]
fn parametric_model_at_defaults_is_the_gait_trainer() {
    let (a, b) = (GaitTrainer, GaitTrainerParametric::default());
    for i in 0..360 {
        let q = (i as f64).to_radians();
        let (ta, tb) = (a.terms(q, 1.3).unwrap(), b.terms(q, 1.3).unwrap());
        for (x, y) in [
            (ta.d11, tb.d11),
            (ta.g, tb.g),
            (ta.dd11, tb.dd11),
            (ta.jacobian[1], tb.jacobian[1]),
        ] {
            assert!(
                (x - y).abs() <= 1e-12 * (x.abs() + 1.0),
                "{x} vs {y} at q = {q}"
            );
        }
    }
}

/// A parametric model folds its parameter-only values once, in `new` (issue 9 item 3): a call
/// takes the fixed model's square roots, divisions and transcendentals, and only the sums and
/// products of parameters that are zero or one in the fixed model come on top. Before the
/// folding, `GaitTrainerParametric`'s `terms` took 5 square roots, 8 divisions and 2 `sin_cos`.
#[test]
fn parametric_calls_take_no_parameter_only_roots_or_divisions() {
    let (fixed, parametric) = (
        GaitTrainer::TERMS_OP_COUNTS,
        GaitTrainerParametric::TERMS_OP_COUNTS,
    );
    let costly = |c: linkage_runtime::OpCounts| (c.sqrts, c.divs, c.transcendentals);
    assert_eq!(costly(parametric), costly(fixed), "{parametric} vs {fixed}");
    // `new` is where they went: with other parameters the footplate still sits where the
    // models file puts it, `l3` from O2 at `arm_angle` from O1 -> O2 (values folded by `new`).
    let params = GaitTrainerParametricParams {
        l3: 0.2,
        arm_angle: -0.8,
        ..Default::default()
    };
    let m = GaitTrainerParametric::from(params);
    assert_eq!(m.params(), &params);
    for i in 0..36 {
        let q = (i as f64 * 10.0).to_radians();
        let pose = m.pose(q).unwrap();
        let [o1, o2] = [pose.points[2], pose.points[3]];
        let along = (o2[1] - o1[1]).atan2(o2[0] - o1[0]) + params.arm_angle;
        let by_hand = [
            o2[0] + params.l3 * along.cos(),
            o2[1] + params.l3 * along.sin(),
        ];
        let footplate = m.footplate(q).unwrap();
        for k in 0..2 {
            assert!(
                (footplate[k] - by_hand[k]).abs() < 1e-14,
                "{footplate:?} vs {by_hand:?}"
            );
        }
    }
}

#[test]
fn f32_code_tracks_f64_code() {
    let m = GaitTrainer;
    for i in 0..72 {
        let q = (i as f64 * 5.0).to_radians();
        let (a, b) = (m.terms(q, 2.0).unwrap(), m.terms(q as f32, 2.0f32).unwrap());
        // f32 has 24-bit mantissas; a few hundred operations keep ~1e-5 relative.
        assert!(
            (a.d11 - b.d11 as f64).abs() < 1e-5 * a.d11.abs(),
            "{} vs {}",
            a.d11,
            b.d11
        );
        assert!(
            (a.g - b.g as f64).abs() < 1e-4 * (a.g.abs() + 1.0),
            "{} vs {}",
            a.g,
            b.g
        );
    }
}
