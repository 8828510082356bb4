//! E8 Force-to-torque map: the crank torque needed per newton of footplate force, from
//! `tau = d11 qdd + c11 qd + g - J^T F`: `d tau / d Fx = -Jx`, `d tau / d Fy = -Jy` (N m per N,
//! i.e. m), over the crank angle; cross-checked with the Newton-Euler formulation.
//!
//! Files: `e8_force_map.csv` (`q_deg,tau_per_fx,tau_per_fy`), `e8_force_map.svg`.

use super::{angle_grid, deg_0_360, Context, Experiment, ExperimentResult, Stop};
use crate::report::{Plot, Table};
use linkage_sim::four_bar::dead_centres;
use linkage_sim::newton_euler::inverse_dynamics;

/// Runs E8.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let model = ctx.model;
    let mech = model.mechanism();
    let mut out = ExperimentResult::new(Experiment::E8);
    let mut table = Table::new(&["q_deg", "tau_per_fx", "tau_per_fy"]);
    let mut ne_worst = 0.0f64;
    let mut ne_failed = 0usize;
    let (mut fx, mut fy) = (Vec::new(), Vec::new());
    let q_degs = angle_grid(ctx.config.e8.step_deg);
    let qs: Vec<f64> = q_degs.iter().map(|d| d.to_radians()).collect();
    // Every angle's terms at once, in SIMD lanes.
    let terms = model.terms_batch(&qs, &vec![0.0; qs.len()]);
    for ((&q_deg, &q), t) in q_degs.iter().zip(&qs).zip(terms) {
        let j = t.map_err(|e| super::kin_fail(q, e))?.jacobian;
        let (px, py) = (-j[0], -j[1]);
        table.push_nums(&[q_deg, px, py]);
        fx.push((q_deg, px));
        fy.push((q_deg, py));
        // Newton-Euler: the torque difference made by a unit force along x and along y.
        let ne = |f: [f64; 2]| inverse_dynamics(&mech, q, 0.0, 0.0, f).map(|r| r.torque);
        match (ne([0.0, 0.0]), ne([1.0, 0.0]), ne([0.0, 1.0])) {
            (Ok(t0), Ok(tx), Ok(ty)) => {
                ne_worst = ne_worst.max((tx - t0 - px).abs()).max((ty - t0 - py).abs());
            }
            _ => ne_failed += 1,
        }
    }
    // The largest magnitude and its angle (the signed values are in the table).
    let peak = |v: &[(f64, f64)]| {
        v.iter().map(|&(q, t)| (q, t.abs())).fold(
            (0.0, 0.0),
            |best: (f64, f64), p| if p.1 > best.1 { p } else { best },
        )
    };
    let (qx, px) = peak(&fx);
    let (qy, py) = peak(&fy);
    out.metric(
        "e8_peak_tau_per_fy",
        py,
        "N m/N",
        &format!("largest |torque per newton of vertical force| (at q = {qy} deg)"),
    );
    out.metric(
        "e8_q_peak_tau_per_fy",
        qy,
        "deg",
        "crank angle of e8_peak_tau_per_fy",
    );
    out.metric(
        "e8_peak_tau_per_fx",
        px,
        "N m/N",
        &format!("largest |torque per newton of horizontal force| (at q = {qx} deg)"),
    );
    out.metric(
        "e8_q_peak_tau_per_fx",
        qx,
        "deg",
        "crank angle of e8_peak_tau_per_fx",
    );
    out.metric(
        "e8_ne_max_diff",
        ne_worst,
        "N m/N",
        "largest difference from the Newton-Euler map",
    );
    if ne_failed > 0 {
        out.notes.push(format!(
            "the Newton-Euler cross-check had no unique answer at {ne_failed} crank angles"
        ));
    }

    let mut plot = Plot::new(
        &format!(
            "E8: crank torque per newton of footplate force, {}",
            model.name()
        ),
        "crank angle q (deg)",
        "torque per force (N m/N)",
    )
    .series("per N along +x (-Jx)", fx)
    .series("per N along +y (-Jy)", fy);
    if let Ok(dc) = dead_centres(model) {
        for (kind, q) in [("extended", dc.extended), ("folded", dc.folded)] {
            let j = model
                .terms(q, 0.0)
                .map_err(|e| super::kin_fail(q, e))?
                .jacobian;
            plot = plot.marker(&format!("{kind} dead centre"), deg_0_360(q), -j[1]);
        }
    }
    out.plot("e8_force_map.svg", &[plot])?;
    out.csv("e8_force_map.csv", table);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::StudyConfig;
    use linkage_sim::test_models::FourBarModel;
    use linkage_sim::Model;

    /// The map against virtual work, not the formula it is computed by: holding the linkage at
    /// rest against a footplate force `F` takes the crank torque `tau` with
    /// `tau dq + F . dx = 0` for every small crank displacement, so `tau` per newton along x is
    /// `-dx/dq` and along y `-dy/dq`, here from the footplate's positions at `q +- h` (central
    /// differences of the pose; the map reads the Jacobian). Gravity and inertia drop out of
    /// the map (it is the torque difference a unit force makes). Tolerance 1e-8 m/rad: the
    /// differences' truncation `h^2 |x'''| / 6` is below 1e-12 m/rad and their rounding
    /// `eps |x| / h` below 1e-9 m/rad at `h` = 1e-6 rad (measured: 6e-11 m/rad at q = 0),
    /// against map values of order 0.1 m/rad (-0.130 along x at q = 0).
    #[test]
    fn the_map_is_the_torque_that_balances_a_unit_force_by_virtual_work() {
        let model = FourBarModel::default();
        let config = StudyConfig::default();
        let out = run(&Context::new(&model, &config, false)).expect("E8 runs");
        let table = out.table("e8_force_map.csv").expect("the map's table");
        let column = |name| table.column(name).expect("a column of the map");
        let (q_deg, fx, fy) = (column("q_deg"), column("tau_per_fx"), column("tau_per_fy"));
        assert_eq!(q_deg.len(), 361, "0 to 360 deg at 1 deg");
        let foot = model
            .point_names()
            .iter()
            .position(|&n| n == model.footplate_name())
            .expect("the footplate is a point");
        let at = |q: f64| model.pose(q).expect("closes over the turn").points[foot];
        let h = 1e-6;
        let mut largest = 0.0f64;
        for ((&deg, &per_fx), &per_fy) in q_deg.iter().zip(&fx).zip(&fy) {
            let q = deg.to_radians();
            let (before, after) = (at(q - h), at(q + h));
            let dx = (after[0] - before[0]) / (2.0 * h);
            let dy = (after[1] - before[1]) / (2.0 * h);
            assert!(
                (per_fx + dx).abs() < 1e-8 && (per_fy + dy).abs() < 1e-8,
                "at q = {deg} deg: map ({per_fx}, {per_fy}), virtual work ({}, {})",
                -dx,
                -dy
            );
            largest = largest.max(per_fx.abs()).max(per_fy.abs());
        }
        // The map is not close to zero, where either sign would pass.
        assert!(largest > 0.1, "{largest}");
    }
}
