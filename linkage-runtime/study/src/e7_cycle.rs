//! E7 Continuous rotation: the crank at constant gait speed (`2 pi / e7.cycle_time`) through one
//! full cycle, passing both dead centres; the required torque by inverse dynamics without and
//! with the load, the mechanical power, and the motor sizing numbers (peak and RMS torque, peak
//! power). A closed-loop check follows: high-gain PD with the load over `e7.revolutions`
//! revolutions, started and stopped smoothly.
//!
//! Files: `e7_cycle.csv` (`t,q,qd,qdd,tau_free,tau_load,power_load`; s, rad, rad/s, rad/s^2,
//! N m, N m, W), `e7_tracking.csv` (`t,q_ref,q,qd,tau`), `e7_cycle.svg`, `e7_tracking.svg`.

use super::e3_torque::{required_torque, TorqueSample};
use super::{add_run, max_abs, rms, Context, Experiment, ExperimentResult, Stop};
use crate::report::{Plot, Table};
use linkage_sim::four_bar::dead_centres;
use linkage_sim::trajectory::{Direction, Revolutions};
use linkage_sim::Pd;
use std::f64::consts::TAU;

/// The required torque over one cycle at `e7.sample_rate_hz`, `t` from 0 to `e7.cycle_time`
/// inclusive.
pub fn cycle(ctx: &Context) -> Result<Vec<TorqueSample>, Stop> {
    let c = &ctx.config.e7;
    let rev = Revolutions::constant(c.q0_deg.to_radians(), 1.0, c.cycle_time, c.direction.into())
        .map_err(|e| Stop::Fail(e.to_string()))?;
    required_torque(ctx, &rev, c.sample_rate_hz)
}

/// Runs E7.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let c = &ctx.config.e7;
    let f = ctx.config.load.force();
    let samples = cycle(ctx)?;
    let mut out = ExperimentResult::new(Experiment::E7);

    let mut table = Table::new(&["t", "q", "qd", "qdd", "tau_free", "tau_load", "power_load"]);
    for s in &samples {
        table.push_nums(&[
            s.t,
            s.q,
            s.qd,
            s.qdd,
            s.tau_free,
            s.tau_load,
            s.power_load(),
        ]);
    }
    // The cycle is periodic: statistics over [0, T) (the sample at T repeats the one at 0).
    let period: Vec<&TorqueSample> = samples
        .iter()
        .take(samples.len().saturating_sub(1).max(1))
        .collect();
    let v = |g: fn(&TorqueSample) -> f64| period.iter().map(|s| g(s)).collect::<Vec<_>>();
    let (free, loaded, power) = (v(|s| s.tau_free), v(|s| s.tau_load), v(|s| s.power_load()));
    let omega = TAU / c.cycle_time;
    out.metric(
        "e7_crank_speed",
        omega,
        "rad/s",
        &format!("constant crank speed, cycle {} s", c.cycle_time),
    );
    out.metric(
        "e7_peak_tau_free",
        max_abs(&free),
        "N m",
        "peak |tau| over a cycle, no load",
    );
    out.metric(
        "e7_rms_tau_free",
        rms(&free),
        "N m",
        "RMS tau over a cycle, no load",
    );
    out.metric(
        "e7_peak_tau_load",
        max_abs(&loaded),
        "N m",
        &format!("peak |tau| over a cycle, F = ({}, {}) N", f[0], f[1]),
    );
    out.metric(
        "e7_rms_tau_load",
        rms(&loaded),
        "N m",
        "RMS tau over a cycle, with load (continuous motor rating)",
    );
    out.metric(
        "e7_peak_power_load",
        max_abs(&power),
        "W",
        "peak |tau qd| over a cycle, with load",
    );
    let mean_power = power.iter().sum::<f64>() / power.len() as f64;
    out.metric(
        "e7_mean_power_load",
        mean_power,
        "W",
        "mean tau qd over a cycle, with load (0: gravity and a constant force are conservative)",
    );

    // Both dead centres are passed once per cycle.
    let sign = match Direction::from(c.direction) {
        Direction::Ccw => 1.0,
        Direction::Cw => -1.0,
    };
    let q0 = c.q0_deg.to_radians();
    let mut dc_marks = Vec::new();
    match dead_centres(ctx.model) {
        Ok(dc) => {
            for (kind, q) in [("extended", dc.extended), ("folded", dc.folded)] {
                let t = (sign * (q - q0)).rem_euclid(TAU) / omega;
                let tau = ctx
                    .model
                    .torque(q0 + sign * omega * t, sign * omega, 0.0, f)
                    .map_err(|e| super::kin_fail(q, e))?;
                out.metric(
                    &format!("e7_t_{kind}_dc"),
                    t,
                    "s",
                    &format!("time in the cycle when the crank passes the {kind} dead centre"),
                );
                out.metric(
                    &format!("e7_tau_load_{kind}_dc"),
                    tau,
                    "N m",
                    &format!("torque with load at the {kind} dead centre"),
                );
                dc_marks.push((kind, t, tau));
            }
        }
        Err(e) => out
            .notes
            .push(format!("no dead centres on this model ({e})")),
    }

    let pts = |g: fn(&TorqueSample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (s.t, g(s))).collect()
    };
    let mut torque = Plot::new(
        &format!(
            "E7: required torque over one gait cycle ({} s, {:.3} rad/s)",
            c.cycle_time, omega
        ),
        "time t (s)",
        "motor torque tau (N m)",
    )
    .series("no load", pts(|s| s.tau_free))
    .series(
        &format!("load F = ({}, {}) N", f[0], f[1]),
        pts(|s| s.tau_load),
    );
    let mut pw = Plot::new(
        "E7: mechanical power with load",
        "time t (s)",
        "power tau qd (W)",
    )
    .series("power with load", pts(|s| s.power_load()));
    for (kind, t, tau) in &dc_marks {
        torque = torque.marker(&format!("{kind} dead centre"), *t, *tau);
        pw = pw.marker(&format!("{kind} dead centre"), *t, tau * sign * omega);
    }
    let angle = Plot::new("E7: crank angle", "time t (s)", "q (rad)").series("q", pts(|s| s.q));
    out.plot("e7_cycle.svg", &[torque, pw, angle])?;
    out.csv("e7_cycle.csv", table);

    // Closed loop: high-gain PD with the load through several revolutions.
    let g = ctx.gains()?.pd_high;
    let mut progress = ctx.progress("E7 closed-loop revolutions", 1);
    progress.tick(0);
    let rev = Revolutions::ramped(
        q0,
        c.revolutions,
        c.cycle_time,
        c.ramp_time,
        c.direction.into(),
    )
    .map_err(|e| Stop::Fail(e.to_string()))?;
    let mut pd = Pd::new(g.kp, g.kd).map_err(|e| Stop::Fail(e.to_string()))?;
    let run = ctx.simulate(
        "high-gain PD through full revolutions with the load",
        &mut pd,
        &rev,
        f,
        None,
    )?;
    progress.finish();
    out.notes.extend(run.diverged.clone());
    out.metric(
        "e7_track_max_err",
        run.max_error(),
        "rad",
        &format!(
            "max |q_ref - q|, PD high gains with load, {} revolutions",
            c.revolutions
        ),
    );
    out.metric(
        "e7_track_peak_tau",
        run.peak_tau(),
        "N m",
        "peak |tau| of the closed-loop run",
    );
    let title = format!(
        "E7: high-gain PD with load over {} revolutions (ramp {} s): tracking error",
        c.revolutions, c.ramp_time
    );
    let p1 = Plot::new(&title, "time t (s)", "error q_ref - q (rad)");
    let p2 = Plot::new(
        "E7: motor torque of the closed-loop run",
        "time t (s)",
        "tau (N m)",
    );
    let panels = [
        add_run(p1, "error", &run, |s| s.error()),
        add_run(p2, "PD high gains, with load", &run, |s| s.tau),
    ];
    out.plot("e7_tracking.svg", &panels)?;
    out.csv("e7_tracking.csv", run.table());
    Ok(out)
}
