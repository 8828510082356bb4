//! E4 Independent-joint PD control, `tau = Kp e + Kd edot`, tracking the E2 plan in a forward
//! simulation (`[sim]`: 1 kHz, RK4 substeps): low gains (poor tracking), high gains (good
//! tracking), and high gains with the load; motor torque compared with E3.
//!
//! Files: `e4_pd_low.csv`, `e4_pd_high.csv`, `e4_pd_high_load.csv` (`t,q_ref,q,qd,tau` at the
//! controller rate; rad, rad/s, N m), `e4_pd.svg`.

use super::e3_torque::torque_along_plan;
use super::{add_run, divergence_notes, Context, Experiment, ExperimentResult, Run, Stop};
use crate::report::Plot;
use linkage_sim::simulate::LogSample;
use linkage_sim::Pd;

/// Largest `|tau - tau_required|` of a run, with the required torque from inverse dynamics on
/// the reference at each logged instant under `force`; infinite if the run diverged.
pub fn torque_deviation(ctx: &Context, run: &Run, force: [f64; 2]) -> Result<f64, Stop> {
    if run.diverged.is_some() {
        return Ok(f64::INFINITY);
    }
    let mut worst = 0.0f64;
    for s in &run.log {
        let id = ctx
            .model
            .torque(s.q_ref, s.qd_ref, s.qdd_ref, force)
            .map_err(|e| super::kin_fail(s.q_ref, e))?;
        worst = worst.max((s.tau - id).abs());
    }
    Ok(worst)
}

/// The low-gain PD run along the E2 plan without load.
pub fn pd_low(ctx: &Context) -> Result<Run, Stop> {
    let plan = ctx.plan()?;
    let g = ctx.gains()?.pd_low;
    let mut pd = Pd::new(g.kp, g.kd).map_err(|e| Stop::Fail(e.to_string()))?;
    ctx.simulate("low-gain PD", &mut pd, plan, [0.0, 0.0], None)
}

/// Runs E4.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let g = ctx.gains()?;
    let f = ctx.config.load.force();
    let mut progress = ctx.progress("E4 PD simulations", 3);
    progress.tick(0);
    let low = pd_low(ctx)?;
    progress.tick(1);
    let high = ctx.pd_high()?;
    progress.tick(3);
    let e3 = torque_along_plan(ctx)?;

    let mut out = ExperimentResult::new(Experiment::E4);
    out.notes
        .extend(divergence_notes([&low, &high.free, &high.load]));
    let (lo, hi) = (g.pd_low, g.pd_high);
    let low_label = format!("low gains Kp = {}, Kd = {}", lo.kp, lo.kd);
    let high_label = format!("high gains Kp = {}, Kd = {}", hi.kp, hi.kd);
    out.metric(
        "e4_low_max_err",
        low.max_error(),
        "rad",
        &format!("max |q_ref - q|, PD {low_label}, no load"),
    );
    out.metric(
        "e4_high_max_err",
        high.free.max_error(),
        "rad",
        &format!("max |q_ref - q|, PD {high_label}, no load"),
    );
    out.metric(
        "e4_high_load_max_err",
        high.load.max_error(),
        "rad",
        &format!("max |q_ref - q|, PD {high_label}, with load"),
    );
    let end_err = |r: &Run| match (&r.diverged, r.log.last()) {
        (None, Some(s)) => s.error().abs(),
        _ => f64::INFINITY,
    };
    out.metric(
        "e4_low_end_err",
        end_err(&low),
        "rad",
        if ctx.config.e2.ends_at_dead_centre() {
            "|q_ref - q| at the dead centre, low gains"
        } else {
            "|q_ref - q| at the end of the plan, low gains"
        },
    );
    out.metric(
        "e4_high_peak_tau",
        high.free.peak_tau(),
        "N m",
        "peak |tau|, high gains, no load",
    );
    out.metric(
        "e4_high_load_peak_tau",
        high.load.peak_tau(),
        "N m",
        "peak |tau|, high gains, with load",
    );
    out.metric(
        "e4_high_tau_dev",
        torque_deviation(ctx, &high.free, [0.0, 0.0])?,
        "N m",
        "max |tau - E3 required torque|, high gains, no load (largest at t = 0, before the error builds up)",
    );
    out.metric(
        "e4_high_load_tau_dev",
        torque_deviation(ctx, &high.load, f)?,
        "N m",
        "max |tau - E3 required torque with load|, high gains, with load",
    );

    let e3_free: Vec<(f64, f64)> = e3.iter().map(|s| (s.t, s.tau_free)).collect();
    let e3_load: Vec<(f64, f64)> = e3.iter().map(|s| (s.t, s.tau_load)).collect();
    let e3_q: Vec<(f64, f64)> = e3.iter().map(|s| (s.t, s.q)).collect();
    let load_label = format!("load F = ({}, {}) N", f[0], f[1]);
    let err = |s: &LogSample| s.error();
    let tau = |s: &LogSample| s.tau;
    let angle = Plot::new("E4: crank angle, reference and PD", "time t (s)", "q (rad)")
        .series("reference (E2)", e3_q);
    let angle = add_run(angle, &format!("PD {low_label}"), &low, |s| s.q);
    let angle = add_run(angle, &format!("PD {high_label}"), &high.free, |s| s.q);
    let low_err = Plot::new(
        "E4: tracking error, low gains (no load)",
        "time t (s)",
        "error q_ref - q (rad)",
    );
    let low_err = add_run(low_err, &format!("PD {low_label}"), &low, err);
    let high_err = Plot::new(
        "E4: tracking error, high gains",
        "time t (s)",
        "error q_ref - q (rad)",
    );
    let high_err = add_run(high_err, "no load", &high.free, err);
    let high_err = add_run(high_err, &load_label, &high.load, err);
    let tau_free = Plot::new(
        "E4: motor torque without load vs the E3 required torque",
        "time t (s)",
        "motor torque tau (N m)",
    )
    .series("E3 required torque", e3_free);
    let tau_free = add_run(tau_free, &format!("PD {low_label}"), &low, tau);
    let tau_free = add_run(tau_free, &format!("PD {high_label}"), &high.free, tau);
    let tau_load = Plot::new(
        &format!("E4: motor torque with the {load_label} vs the E3 required torque"),
        "time t (s)",
        "motor torque tau (N m)",
    )
    .series("E3 required torque with load", e3_load);
    let tau_load = add_run(tau_load, &format!("PD {high_label}"), &high.load, tau);
    out.plot("e4_pd.svg", &[angle, low_err, high_err, tau_free, tau_load])?;
    out.csv("e4_pd_low.csv", low.table());
    out.csv("e4_pd_high.csv", high.free.table());
    out.csv("e4_pd_high_load.csv", high.load.table());
    progress.finish();
    Ok(out)
}
