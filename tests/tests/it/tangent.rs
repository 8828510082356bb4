//! Toggles that are exact in floating point: at q = 0 the sine and cosine are exactly 0 and 1,
//! and with lengths of small integers the squared height of each model's closure is `0`
//! exactly, not a rounding of it either side. A toggle is no closure (the point's derivatives
//! divide by the zero root there), so the generated code must answer `NoClosure` at q = 0 in
//! every scalar type and in lanes: this pins the guards' `> 0` by construction, not by a
//! float that happens to round to the toggle.

use linkage_macros::linkage;
use linkage_runtime::{Linkage, LinkageError};

linkage! {
    /// Coupler 3 m about the crank tip (crank 1 m), rocker 1 m about G = (3, 0): at q = 0 the
    /// crank tip is 2 m = 3 - 1 from G and the circles touch inside, `h^2 = 9 * 4 - 6^2 = 0`;
    /// for 0 < |q| < pi they cross.
    pub TangentDyad {
        ground O = (0, 0);
        ground G = (3, 0);
        crank B = about O, length 1;
        dyad P = circle(B, 3) & circle(G, 1), left of B -> G;
        footplate P;
        body crank on O-B: mass 1, com at mid, inertia 0.01;
        body coupler on B-P: mass 1, com at mid, inertia 0.01;
        body rocker on G-P: mass 1, com at mid, inertia 0.01;
    }

    /// Rod 2 m about the crank tip (crank 1 m), rail along x through (0, -2): at q = 0 the
    /// crank tip is 2 m above the rail, `r^2 - h^2 = 4 - 4 = 0`; for -pi < q < 0 the rod
    /// reaches it.
    pub TangentSlider {
        ground O = (0, 0);
        ground G = (0, -2);
        crank B = about O, length 1;
        slider C = circle(B, 2) & line(G, 0), ahead;
        footplate C;
        body crank on O-B: mass 1, com at mid, inertia 0.01;
        body rod on B-C: mass 1, com at mid, inertia 0.01;
        body piston on C: mass 1, com at C, inertia 0;
    }
}

/// `m` answers `NoClosure` at `point` for q = 0 in `f64`, `f32` and lanes, and finite terms at
/// `inside` (a crank angle where the loop closes).
fn refused_at_the_toggle<L: Linkage>(m: &L, point: &str, inside: f64) {
    match m.terms(0.0_f64, 1.0) {
        Err(LinkageError::NoClosure { q, point: p, .. }) => assert_eq!((q, p), (0.0, point)),
        other => panic!("{}: {other:?}", L::NAME),
    }
    assert!(m.footplate(0.0_f64).is_err() && m.pose(0.0_f64).is_err());
    assert!(m.terms(0.0_f32, 1.0).is_err() && m.footplate(0.0_f32).is_err());
    // In lanes: the vector fails, and its states are evaluated again one by one.
    let q = [0.0, inside, inside, inside];
    let mut batch = Vec::new();
    m.terms_batch(&q, &[1.0; 4], |r| batch.push(r));
    assert!(
        batch[0].is_err() && batch[1..].iter().all(Result::is_ok),
        "{batch:?}"
    );
    let t = m.terms(inside, 1.0).expect("closes inside");
    assert!(
        t.values().iter().all(|v| v.is_finite()),
        "{}: {t:?}",
        L::NAME
    );
}

#[test]
fn a_dyad_at_an_exact_toggle_is_no_closure() {
    refused_at_the_toggle(&TangentDyad, "P", 0.1);
}

#[test]
fn a_slider_at_an_exact_toggle_is_no_closure() {
    refused_at_the_toggle(&TangentSlider, "C", -0.1);
}
