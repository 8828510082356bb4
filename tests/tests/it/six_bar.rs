//! Beyond the four-bar: a Stephenson-type six-bar (the gait trainer with a second dyad hung
//! from its footplate point and a new ground pivot) goes through the same generator and the
//! same independent Newton-Euler formulation, and the two agree.

use linkage_macros::linkage;
use linkage_runtime::Linkage;
use linkage_sim::inverse_dynamics;
use proptest::prelude::*;
use std::f64::consts::PI;

linkage! {
    /// GaitTrainer plus a dyad O6 on O3 and a ground pivot O5; the footplate moves to O6.
    pub SixBar {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O0 = (0, 0);
        ground O4 = (547.5, 330);
        ground O5 = (500, -700);
        crank O1 = about O0, length 185;
        dyad O2 = circle(O1, 438) & circle(O4, 454), right of O1 -> O4;
        rigid O3 = from O2, 176 at -54 from O1 -> O2;
        dyad O6 = circle(O3, 320) & circle(O5, 320), left of O3 -> O5;
        footplate O6;
        body crank on O0-O1: mass 7.7, com at O0, inertia 0.1318;
        body coupler on O1-O2: mass 1.7, com at mid, inertia 0.0275;
        body coupler on O2-O3: mass 0.8, com at mid, inertia 0.00223;
        body rocker on O4-O2: mass 2.4, com at mid, inertia 0.04172;
        body link5 on O3-O6: mass 1.1, com (150, 10), inertia 0.01;
        body link6 on O5-O6: mass 1.3, com at mid, inertia 0.012;
    }
}

proptest! {
    /// Same tolerance and reasoning as `formulations.rs`: both exact, round-off ~1e-13.
    #[test]
    fn lagrange_equals_newton_euler(
        q in -PI..PI, qd in -10.0..10.0f64, qdd in -100.0..100.0f64,
        fx in -300.0..300.0f64, fy in -500.0..500.0f64,
    ) {
        let m = SixBar;
        let lagrange = m.torque(q, qd, qdd, [fx, fy]).unwrap();
        let ne = inverse_dynamics(&m.mechanism(), q, qd, qdd, [fx, fy]).unwrap();
        let t = m.terms(q, qd).unwrap();
        let scale = (t.d11 * qdd).abs() + (t.c11 * qd).abs() + t.g.abs()
            + (t.jacobian[0] * fx).abs() + (t.jacobian[1] * fy).abs();
        prop_assert!((lagrange - ne.torque).abs() <= 1e-9 * scale,
            "Lagrange {} vs Newton-Euler {} at q = {}", lagrange, ne.torque, q);
    }

    /// J and g against central differences (h = 1e-5; see `derivatives.rs` for the bound).
    #[test]
    fn derivatives_match_central_differences(q in -PI..PI) {
        let m = SixBar;
        let h = 1e-5;
        let t = m.terms(q, 1.0).unwrap();
        let f = |q: f64| m.footplate(q).unwrap();
        let p = |q: f64| m.potential(q).unwrap();
        let d = |q: f64| m.d11(q).unwrap();
        let (a, b) = (f(q - h), f(q + h));
        for i in 0..2 {
            let fd = (b[i] - a[i]) / (2.0 * h);
            prop_assert!((t.jacobian[i] - fd).abs() <= 1e-6 * (1.0 + fd.abs()));
        }
        let g = (p(q + h) - p(q - h)) / (2.0 * h);
        prop_assert!((t.g - g).abs() <= 1e-6 * (1.0 + g.abs()));
        let dd = (d(q + h) - d(q - h)) / (2.0 * h);
        prop_assert!((t.dd11 - dd).abs() <= 1e-6 * (t.d11 + dd.abs()));
    }
}

#[test]
fn the_second_dyad_costs_one_more_root() {
    let c = SixBar::TERMS_OP_COUNTS;
    assert_eq!((c.sqrts, c.transcendentals), (2, 1), "{c}");
}
