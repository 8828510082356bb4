//! A linkage that assembles over part of a turn only (a non-Grashof triple rocker): the
//! generated code must answer with an error naming q and the dyad where the loop cannot close,
//! never with NaN, and stay exact where it can.

use linkage_macros::linkage;
use linkage_runtime::{Input, Linkage, LinkageError, PoseView, WristIk};

linkage! {
    /// Ground 300, crank 200, coupler 250, rocker 180 mm: l + s = 480 > p + q = 450, so no link
    /// turns fully and the crank swings over a limited range about q = 0.
    pub TripleRocker {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (300, 0);
        crank B = about A, length 200;
        dyad C = circle(B, 250) & circle(D, 180), left of B -> D;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.004;
        body coupler on B-C: mass 1.0, com at mid, inertia 0.006;
        body rocker on D-C: mass 1.0, com at mid, inertia 0.002;
    }
}

/// The loop closes where the distance d between the crank tip and the rocker pivot lies in
/// [l2 - l4, l2 + l4] = [0.07, 0.43] m. By the law of cosines d^2 = 0.13 - 0.12 cos q, which
/// is at least 0.01 (d >= 0.1), so only d <= 0.43 binds: cos q >= (0.13 - 0.43^2) / 0.12.
fn limit() -> f64 {
    ((0.13 - 0.43f64.powi(2)) / 0.12).acos()
}

#[test]
fn closes_inside_its_range_and_errs_outside() {
    let m = TripleRocker;
    let limit = limit();
    for i in -179..=179 {
        let q = f64::from(i).to_radians();
        let inside = q.abs() < limit - 1e-9;
        let outside = q.abs() > limit + 1e-9;
        match m.terms(q, 1.0) {
            Ok(t) => {
                assert!(!outside, "q = {q} should not close");
                assert!(t.d11.is_finite() && t.g.is_finite() && t.jacobian[0].is_finite());
            }
            Err(LinkageError::NoClosure {
                q: at,
                input: Input::Revolute,
                point,
                reason,
            }) => {
                assert!(!inside, "q = {q} should close");
                assert_eq!(at, q);
                assert_eq!(point, "C");
                assert_eq!(
                    reason,
                    "the circles do not cross (they miss, or touch at a toggle)"
                );
            }
            Err(e) => panic!("unexpected error {e}"),
        }
        // Every generated function agrees on where the loop closes.
        assert_eq!(m.pose(q).is_ok(), m.terms(q, 1.0).is_ok());
        assert_eq!(m.gravity(q).is_ok(), m.jacobian(q).is_ok());
    }
}

#[test]
fn the_error_says_where_and_why() {
    let e = TripleRocker.pose(3.0_f64).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the loop cannot close at q = 3 rad (171.887 deg): at point C, the circles do not cross (they miss, or touch at a toggle)"
    );
}

#[test]
fn non_finite_inputs_are_errors() {
    let m = TripleRocker;
    assert!(matches!(
        m.terms(f64::NAN, 0.0),
        Err(LinkageError::NonFinite { name: "q", .. })
    ));
    assert!(matches!(
        m.terms(0.0, f64::INFINITY),
        Err(LinkageError::NonFinite { name: "qd", .. })
    ));
    assert!(matches!(
        m.wrist_ik([f64::NAN, 0.0]),
        Err(LinkageError::NonFinite { name: "x", .. })
    ));
}

#[test]
fn wrist_off_its_arc_is_an_error_naming_the_distance() {
    let m = TripleRocker;
    let w = m.pose(0.5_f64).unwrap().point("C").unwrap();
    // 1 mm off the arc: refused, with the distance and the radius.
    let e = m.wrist_ik([w[0] + 0.001, w[1]]).unwrap_err().to_string();
    assert!(e.contains("off the arc of radius 0.180000 m"), "{e}");
    // 50 um off (a typed-in coordinate): projected onto the arc and solved.
    let sols = m.wrist_ik([w[0] + 5e-5, w[1]]).unwrap();
    assert!(sols.iter().any(|s| (s.q - 0.5).abs() < 1e-3), "{sols:?}");
}
