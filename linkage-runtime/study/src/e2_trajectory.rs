//! E2 Planned motion: the wrist along its rocker arc with x a rest-to-rest cubic in time (or a
//! quintic, `e2.profile`), from the pose at `e2.q0_deg` to the folded dead centre (or
//! `e2.stop_short_deg` before it) in `e2.duration`; the crank angle, rate and acceleration by
//! inverse kinematics, from the analytic derivatives of the plan (no differencing).
//!
//! Files: `e2_trajectory.csv` (`t,x,y,xd,yd,xdd,ydd,q,qd,qdd`; x, y: the wrist, m, m/s, m/s^2;
//! q in rad, rad/s, rad/s^2), `e2_trajectory.svg`.

use super::{max_abs, sample_times, Context, Experiment, ExperimentResult, Stop};
use crate::report::{Plot, Table};
use linkage_sim::four_bar::dead_centres;
use linkage_sim::trajectory::{ArcProfile, Trajectory};

/// The columns of `e2_trajectory.csv`.
pub const COLUMNS: [&str; 10] = ["t", "x", "y", "xd", "yd", "xdd", "ydd", "q", "qd", "qdd"];

/// The E2 table at the `e2.sample_rate_hz` grid.
pub fn table(ctx: &Context) -> Result<Table, Stop> {
    let plan = ctx.plan()?;
    let mut t = Table::new(&COLUMNS);
    for time in sample_times(plan.duration(), ctx.config.e2.sample_rate_hz) {
        let w = plan
            .wrist(time)
            .map_err(|e| Stop::Fail(format!("the plan at t = {time} s: {e}")))?;
        let s = plan
            .sample(time)
            .map_err(|e| Stop::Fail(format!("the plan at t = {time} s: {e}")))?;
        let row = [
            time,
            w.position[0],
            w.position[1],
            w.velocity[0],
            w.velocity[1],
            w.acceleration[0],
            w.acceleration[1],
            s.q,
            s.qd,
            s.qdd,
        ];
        if let Some(v) = row.iter().find(|v| !v.is_finite()) {
            return Err(Stop::Fail(format!(
                "the plan is not finite at t = {time} s ({v})"
            )));
        }
        t.push_nums(&row);
    }
    Ok(t)
}

/// Runs E2.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let plan = ctx.plan()?;
    let table = table(ctx)?;
    let mut out = ExperimentResult::new(Experiment::E2);
    let e2 = &ctx.config.e2;
    let at_dc = e2.ends_at_dead_centre();
    if !at_dc {
        out.notes.push(format!(
            "the wrist x is a rest-to-rest {} in time that ends {} deg short of the folded dead centre, where the crank comes to rest (e2.profile, e2.stop_short_deg)",
            ArcProfile::from(e2.profile),
            e2.stop_short_deg
        ));
    }
    let end_what = |at_dc_text: &str, short_text: &str| {
        if at_dc {
            at_dc_text.to_string()
        } else {
            format!(
                "{short_text}, {} deg short of the folded dead centre",
                e2.stop_short_deg
            )
        }
    };
    let col = |n: &str| table.column(n).expect("E2 column");
    let (t, qd, qdd) = (col("t"), col("qd"), col("qdd"));
    let end = plan
        .sample(plan.duration())
        .map_err(|e| Stop::Fail(e.to_string()))?;
    out.metric(
        "e2_q_end",
        end.q.to_degrees(),
        "deg",
        "crank angle at the end of the plan",
    );
    if let Ok(dc) = dead_centres(ctx.model) {
        let gap = (end.q - dc.folded).rem_euclid(std::f64::consts::TAU);
        let gap = gap.min(std::f64::consts::TAU - gap);
        out.metric(
            "e2_end_dc_gap",
            gap.to_degrees(),
            "deg",
            "distance of the end from the folded dead centre",
        );
    }
    out.metric(
        "e2_qd_end",
        end.qd,
        "rad/s",
        &end_what(
            "crank rate at the dead centre (finite: the crank passes it)",
            "crank rate at the end of the plan",
        ),
    );
    out.metric(
        "e2_qdd_end",
        end.qdd,
        "rad/s^2",
        &end_what(
            "crank acceleration at the dead centre (finite)",
            "crank acceleration at the end of the plan",
        ),
    );
    out.metric(
        "e2_peak_qd",
        max_abs(&qd),
        "rad/s",
        "peak |qd| along the plan",
    );
    out.metric(
        "e2_peak_qdd",
        max_abs(&qdd),
        "rad/s^2",
        "peak |qdd| along the plan",
    );

    let series = |name: &str| -> Vec<(f64, f64)> { t.iter().copied().zip(col(name)).collect() };
    let dc_time = plan.duration();
    let panels = [
        Plot::new(
            "E2: wrist position along the rocker arc",
            "time t (s)",
            "position (m)",
        )
        .series("wrist x", series("x"))
        .series("wrist y", series("y")),
        Plot::new("E2: wrist velocity", "time t (s)", "velocity (m/s)")
            .series("wrist xd", series("xd"))
            .series("wrist yd", series("yd")),
        Plot::new(
            "E2: wrist acceleration",
            "time t (s)",
            "acceleration (m/s^2)",
        )
        .series("wrist xdd", series("xdd"))
        .series("wrist ydd", series("ydd")),
        Plot::new(
            "E2: crank angle (inverse kinematics)",
            "time t (s)",
            "q (rad)",
        )
        .series("q", series("q"))
        .marker(&ctx.plan_end(), dc_time, end.q),
        Plot::new("E2: crank rate", "time t (s)", "qd (rad/s)")
            .series("qd", series("qd"))
            .marker(
                &end_what("finite rate at the dead centre", "rate at the end"),
                dc_time,
                end.qd,
            ),
        Plot::new("E2: crank acceleration", "time t (s)", "qdd (rad/s^2)")
            .series("qdd", series("qdd"))
            .marker(
                &end_what(
                    "finite acceleration at the dead centre",
                    "acceleration at the end",
                ),
                dc_time,
                end.qdd,
            ),
    ];
    out.plot("e2_trajectory.svg", &panels)?;
    out.csv("e2_trajectory.csv", table);
    Ok(out)
}
