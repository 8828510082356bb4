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
