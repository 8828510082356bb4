//! The slider models against closed forms from the textbook geometry of each mechanism,
//! written here independently of the generator.

use linkage_runtime::{Input, Linkage, LinkageError, PoseView};
use models::{LinearRocker, OffsetSliderCrank, QuickReturn};
use std::f64::consts::TAU;

/// Crank angles over a turn.
fn turn() -> impl Iterator<Item = f64> {
    (0..360).map(|i| i as f64 * TAU / 360.0 + 0.01)
}

/// The offset slider-crank's piston: `x = r cos q + sqrt(l^2 - (r sin q - e)^2)` on the rail
/// `y = e`, and its first and second derivatives by hand, against the generated footplate,
/// Jacobian and dJ/dq; velocity and acceleration at a state then follow as `J qd` and
/// `dJ/dq qd^2 + J qdd`.
#[test]
fn offset_slider_crank_piston_follows_the_textbook_formula() {
    let (r, l, e) = (0.1, 0.35, 0.03);
    let m = OffsetSliderCrank;
    assert_eq!(OffsetSliderCrank::INPUT, Input::Revolute);
    for q in turn() {
        let (s, c) = q.sin_cos();
        let h = r * s - e;
        let root = (l * l - h * h).sqrt();
        let x = r * c + root;
        // dh/dq = r c; d root/dq = -h r c / root.
        let dx = -r * s - h * r * c / root;
        // d/dq (h r c / root) = r (r c^2 - h s) / root + h^2 r^2 c^2 / root^3.
        let ddx = -r * c - (r * (r * c * c - h * s) / root + h * h * r * r * c * c / root.powi(3));
        let t = m.terms(q, 1.0).unwrap();
        assert!((t.footplate[0] - x).abs() < 1e-14, "x at q = {q}");
        assert!((t.footplate[1] - e).abs() < 1e-15, "on the rail at q = {q}");
        assert!((t.jacobian[0] - dx).abs() < 1e-13, "dx/dq at q = {q}");
        assert!(t.jacobian[1].abs() < 1e-15);
        assert!((t.jacobian_dq[0] - ddx).abs() < 1e-12, "d2x/dq2 at q = {q}");
        let (qd, qdd) = (3.0, -2.0);
        let v = t.jacobian[0] * qd;
        let a = t.jacobian_dq[0] * qd * qd + t.jacobian[0] * qdd;
        assert!((v - dx * qd).abs() < 1e-12 && (a - (ddx * qd * qd + dx * qdd)).abs() < 1e-11);
    }
    // Dead centres (crank and rod in line): the piston stops, dx/dq = 0, at the stroke's ends
    // x = sqrt((l +- r)^2 - e^2), at crank angles asin(e / (l +- r)) (+ pi for the inner one).
    for (len, q) in [
        (l + r, (e / (l + r)).asin()),
        (l - r, (e / (l - r)).asin() + TAU / 2.0),
    ] {
        let t = m.terms(q, 1.0).unwrap();
        assert!(
            t.jacobian[0].abs() < 1e-14,
            "dx/dq = {} at q = {q}",
            t.jacobian[0]
        );
        assert!((t.footplate[0] - (len * len - e * e).sqrt()).abs() < 1e-14);
    }
}

/// The quick return's rocker is extreme where the crank is at right angles to the slot (the
/// slot is tangent to the crank circle): `sin q = -r / d` with the pivot a distance `d` below
/// the crank axis; one stroke takes 360 - 2 acos(r / d) of crank turn, the other the rest.
#[test]
fn quick_return_stroke_ends_and_time_ratio() {
    let (r, d, len) = (0.1_f64, 0.25_f64, 0.5);
    let m = QuickReturn;
    let ends = [(-r / d).asin(), TAU / 2.0 + (r / d).asin()];
    for q in ends {
        let t = m.terms(q, 1.0).unwrap();
        let j = t.jacobian[0].hypot(t.jacobian[1]);
        assert!(
            j < 1e-13,
            "the rocker tip moves at {j} m/rad at the stroke end q = {q}"
        );
    }
    // Counter-clockwise from one end to the other: the long stroke.
    let forward = (ends[1] - ends[0]).to_degrees();
    assert!((forward - (360.0 - 2.0 * (r / d).acos().to_degrees())).abs() < 1e-12);
    assert!((forward - 227.16).abs() < 0.01, "{forward}");
    // The tip is on the line pivot -> pin at 0.5 m from the pivot, and the rocker angle is the
    // pin's direction from the pivot.
    for q in turn() {
        let pose = m.pose(q).unwrap();
        let (b, e) = (pose.point("B").unwrap(), pose.point("E").unwrap());
        let dir = (b[1] + d).atan2(b[0]);
        assert!(
            (e[0] - len * dir.cos()).abs() < 1e-15 && (e[1] + d - len * dir.sin()).abs() < 1e-15
        );
    }
}

/// The linear rocker: at `q = 0.35 - sqrt(0.3^2 - 0.05^2)` m the rocker hangs straight down
/// from its pivot; the footplate Jacobian is dimensionless (m per m) and the loop opens where
/// coupler and rocker stretch straight, `|R - D| = 0.55 m`, with `NoClosure` in metres.
#[test]
fn linear_rocker_hangs_straight_down_and_opens_at_full_stretch() {
    let m = LinearRocker;
    assert_eq!(LinearRocker::INPUT, Input::Prismatic);
    let q = 0.35 - (0.3_f64.powi(2) - 0.05_f64.powi(2)).sqrt();
    let c = m.footplate(q).unwrap();
    assert!(
        (c[0] - 0.35).abs() < 1e-15 && (c[1] + 0.05).abs() < 1e-15,
        "{c:?}"
    );
    let limit = 0.35 + (0.55_f64.powi(2) - 0.2_f64.powi(2)).sqrt();
    assert!(m.terms(limit - 1e-9, 1.0).is_ok());
    match m.terms(limit + 1e-9, 1.0) {
        Err(e @ LinkageError::NoClosure { input, point, .. }) => {
            assert_eq!((input, point), (Input::Prismatic, "C"));
            assert!(e.to_string().contains(" m: at point C"), "{e}");
        }
        other => panic!("expected NoClosure, got {other:?}"),
    }
}

linkage_macros::linkage! {
    /// An inline slider-crank: the rail runs through the crank axis, so crank, rod and rail are
    /// collinear at both dead centres (q = 0 and pi).
    pub InlineSliderCrank {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        crank B = about O, length 100;
        slider C = circle(B, 350) & line(O, 0), ahead;
        footplate C;
        body crank on O-B: mass 2.0, com at mid, inertia 0.01;
        body rod on B-C: mass 1.2, com at mid, inertia 0.015;
        body piston on C: mass 0.8, com at C, inertia 0.0;
    }

    /// A slider-crank whose rod (80 mm) is shorter than crank (100) plus offset (30): it closes
    /// only for sin q >= -0.5, with toggles at q = -30 and 210 deg, where the rod stands at
    /// right angles to the rail.
    pub TogglingSliderCrank {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground G = (0, 30);
        crank B = about O, length 100;
        slider C = circle(B, 80) & line(G, 0), ahead;
        footplate C;
        body crank on O-B: mass 2.0, com at mid, inertia 0.01;
        body rod on B-C: mass 1.2, com at mid, inertia 0.015;
        body piston on C: mass 0.8, com at C, inertia 0.0;
    }

    /// A slotted rocker pivoted on the crank circle itself: once a turn (q = -90 deg) the crank
    /// pin passes through the slot's pivot, where the slot's direction is undefined.
    pub SlotThroughPivot {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground D = (0, -100);
        crank B = about O, length 100;
        slot E = from D, 300 through B;
        footplate E;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
        body rocker on D-E: mass 1.0, com at mid, inertia 0.01;
        body block on B: mass 0.1, com at B, inertia 0.0001;
    }
}

/// Every `Ok` of `terms` at `q` and its 64 float neighbours on each side is finite; returns how
/// many answered.
fn finite_around<L: Linkage>(m: &L, q: f64) -> usize {
    let mut x = q;
    for _ in 0..64 {
        x = x.next_down();
    }
    let mut answered = 0;
    for _ in 0..129 {
        if let Ok(t) = m.terms(x, 1.0) {
            let all = [
                t.d11,
                t.dd11,
                t.c11,
                t.g,
                t.jacobian[0],
                t.jacobian[1],
                t.jacobian_dq[0],
            ];
            assert!(
                all.iter().all(|v| v.is_finite()),
                "{} at q = {x:e}: {t:?}",
                L::NAME
            );
            answered += 1;
        }
        x = x.next_up();
    }
    answered
}

/// Collinear at the dead centres: crank, rod and rail in one line, the piston at rest there at
/// exactly `l + r` and `l - r`, and everything finite around them.
#[test]
fn an_inline_slider_crank_is_regular_where_crank_rod_and_rail_are_collinear() {
    let m = InlineSliderCrank;
    for (q, x) in [(0.0, 0.45), (std::f64::consts::PI, 0.25)] {
        let t = m.terms(q, 1.0).unwrap();
        assert!((t.footplate[0] - x).abs() < 1e-15 && t.footplate[1] == 0.0);
        assert!(t.jacobian[0].abs() < 1e-15, "dx/dq = {}", t.jacobian[0]);
        assert_eq!(finite_around(&m, q), 129);
    }
}

/// At the toggle the rod is at right angles to the rail and the piston's speed per crank speed
/// grows without bound; just beyond it the loop opens. The generated code answers `NoClosure`
/// where the circle misses the rail *or touches it* (its derivatives would divide by the zero
/// root there), and a finite value everywhere else, down to the last float before the toggle.
#[test]
fn a_slider_crank_at_its_toggle_answers_finite_or_no_closure() {
    let m = TogglingSliderCrank;
    let toggle = (-0.5_f64).asin(); // -30 deg: r sin q - e = -l.
    let answered = finite_around(&m, toggle);
    assert!(
        answered > 0 && answered < 129,
        "{answered}: one side closes, the other not"
    );
    // Inside, the Jacobian is large and finite; outside, the error says why.
    let inside = m.terms(toggle + 1e-9, 1.0).unwrap();
    assert!(inside.jacobian[0].abs() > 1.0, "{:?}", inside.jacobian);
    match m.terms(toggle - 1e-9, 1.0) {
        Err(LinkageError::NoClosure { point, reason, .. }) => {
            assert_eq!(point, "C");
            assert!(reason.contains("does not cross the rail"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // The other toggle, 210 deg, and the whole turn: finite or NoClosure.
    let _ = finite_around(&m, std::f64::consts::PI - toggle);
    for k in 0..3600 {
        if let Ok(t) = m.terms(k as f64 * TAU / 3600.0, 3.0) {
            assert!(t.d11.is_finite() && t.dd11.is_finite() && t.c11.is_finite());
        }
    }
}

/// The crank pin passes through the slot's pivot at q = -90 deg. The singularity is removable:
/// by the inscribed-angle theorem the slot (a chord of the crank circle) turns at exactly half
/// the crank's rate, so d11 is the constant `I_crank + m_r (c_r / 2)^2 + I_r / 4 + m_b r^2 +
/// I_b / 4` = 0.01915 kg m^2. In floating point the direction of the pin from the pivot is lost
/// to rounding near the pass (d11 off by ~3e-17 / dq^2 relative, J off by a factor 2 within 1e-9
/// rad): the generated code answers `NoClosure` within 1e-5 of the linkage's size of the pivot
/// (5e-6 m, 5e-5 rad of crank turn here) and accurate terms outside.
#[test]
fn a_slot_whose_pin_passes_through_its_pivot_is_exact_outside_a_small_refused_band() {
    let m = SlotThroughPivot;
    let d11 = 0.01 + 1.0 * (0.15_f64 * 0.5).powi(2) + 0.01 / 4.0 + 0.1 * 0.1 * 0.1 + 0.0001 / 4.0;
    let q = -std::f64::consts::FRAC_PI_2;
    assert_eq!(finite_around(&m, q), 0, "refused at the pass and around it");
    let mut worst: f64 = 0.0;
    let mut refused = 0;
    for k in -10_000..=10_000 {
        let x = q + k as f64 * 1e-7;
        match m.terms(x, 1.0) {
            Ok(t) => worst = worst.max((t.d11 - d11).abs() / d11),
            Err(LinkageError::NoClosure { reason, .. }) => {
                assert!(reason.contains("pin is on its pivot"), "{reason}");
                refused += 1;
            }
            Err(e) => panic!("{e}"),
        }
    }
    // 1e-6 of the size (0.7 m) is 7e-7 m of pin travel, 7e-6 rad of a 0.1 m crank.
    assert!((400..=2000).contains(&refused), "{refused} of 4001 refused");
    assert!(
        worst < 2e-6,
        "d11 off by {worst} relative next to the refused band"
    );
    for k in 0..3600 {
        let x = k as f64 * TAU / 3600.0 + 1e-3;
        let t = m.terms(x, 3.0).unwrap();
        assert!(
            (t.d11 - d11).abs() < 1e-10 * d11,
            "d11 = {} at q = {x}",
            t.d11
        );
    }
}
