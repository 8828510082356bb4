//! What the synthesis tests share: the constraints of a four-bar recomputed independently.

use linkage_sim::{FourBar, GrashofClass};
use linkage_synth::search::feasible;
use linkage_synth::{FourBarDesign, MassModel, SearchConfig};
use std::f64::consts::{PI, TAU};

/// The law of cosines, written here: Grashof crank-rocker (crank shortest, s + l < p + q) and
/// the transmission angle at the crank's two positions along the ground line.
pub fn check_constraints(d: &FourBarDesign, config: &SearchConfig) {
    let g = (d.rocker_pivot[0] - d.crank_pivot[0]).hypot(d.rocker_pivot[1] - d.crank_pivot[1]);
    let mut l = [g, d.crank, d.coupler, d.rocker];
    assert!(
        d.crank < g && d.crank < d.coupler && d.crank < d.rocker,
        "{d:?}"
    );
    l.sort_by(f64::total_cmp);
    assert!(l[0] + l[3] < l[1] + l[2], "not Grashof: {d:?}");
    let mu = |dd: f64| {
        ((d.coupler.powi(2) + d.rocker.powi(2) - dd * dd) / (2.0 * d.coupler * d.rocker)).acos()
    };
    let (lo, hi) = (mu(g - d.crank), mu(g + d.crank));
    let bound = config.min_transmission_deg.to_radians();
    assert!(
        lo >= bound - 1e-12 && hi <= PI - bound + 1e-12,
        "{lo} {hi} {d:?}"
    );
    for len in [d.crank, d.coupler, d.rocker, d.arm] {
        assert!(len >= config.min_link && len <= config.max_link, "{d:?}");
    }
    for p in [d.crank_pivot, d.rocker_pivot] {
        for (k, v) in p.iter().enumerate() {
            assert!(*v >= config.footprint[0][k] && *v <= config.footprint[1][k]);
        }
    }
    // And the simulator's four-bar view of the generated model built from the design.
    let model = d.parametric(&MassModel::default());
    let fb = FourBar::from_model(&model).unwrap();
    assert_eq!(fb.grashof().class, GrashofClass::CrankRocker);
    let r = fb
        .transmission_range(&model, (0..720).map(|k| k as f64 * TAU / 720.0))
        .unwrap();
    assert!(
        r.min.0 >= bound - 1e-9 && r.max.0 <= PI - bound + 1e-9,
        "{r:?}"
    );
    assert!(feasible(d, config));
}
