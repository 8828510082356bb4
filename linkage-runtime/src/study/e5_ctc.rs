//! E5 Computed-torque control, `tau = d11(q) (qdd_ref + Kv edot + Kp e) + c11 qd + g(q)`, with
//! the model itself as the controller's model (a perfect model), tracking the E2 plan without
//! and with the load (the controller does not know the load); compared with high-gain PD.
//!
//! Files: `e5_ctc.csv`, `e5_ctc_load.csv` (`t,q_ref,q,qd,tau` at the controller rate),
//! `e5_ctc.svg`.

use super::e4_pd::torque_deviation;
use super::{add_run, divergence_notes, Context, Experiment, ExperimentResult, Run, Stop};
use crate::report::Plot;
use crate::simulate::LogSample;
use crate::ComputedTorque;

/// The CTC runs along the E2 plan: `(no load, with load)`.
pub fn ctc_runs(ctx: &Context) -> Result<(Run, Run), Stop> {
    let plan = ctx.plan()?;
    let g = &ctx.config.e5;
    let mut c =
        ComputedTorque::new(ctx.model, g.kp, g.kv).map_err(|e| Stop::Fail(e.to_string()))?;
    let free = ctx.simulate("computed torque", &mut c, plan, [0.0, 0.0], None)?;
    let load = ctx.simulate(
        "computed torque with the load",
        &mut c,
        plan,
        ctx.config.load.force(),
        None,
    )?;
    Ok((free, load))
}

/// Runs E5.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let g = &ctx.config.e5;
    let f = ctx.config.load.force();
    let mut progress = ctx.progress("E5 CTC simulations", 4);
    progress.tick(0);
    let (free, load) = ctc_runs(ctx)?;
    progress.tick(2);
    let pd = ctx.pd_high()?;
    progress.tick(4);

    let mut out = ExperimentResult::new(Experiment::E5);
    out.notes
        .extend(divergence_notes([&free, &load, &pd.free, &pd.load]));
    let label = format!("CTC Kp = {}, Kv = {}", g.kp, g.kv);
    out.metric(
        "e5_max_err",
        free.max_error(),
        "rad",
        &format!("max |q_ref - q|, {label}, no load"),
    );
    out.metric(
        "e5_load_max_err",
        load.max_error(),
        "rad",
        &format!("max |q_ref - q|, {label}, load unknown to the controller"),
    );
    let dev = torque_deviation(ctx, &free, [0.0, 0.0])?;
    out.metric(
        "e5_tau_dev",
        dev,
        "N m",
        "max |CTC torque - E3 required torque|, perfect model, no load",
    );
    let peak = free.peak_tau();
    out.metric(
        "e5_tau_dev_rel",
        if peak > 0.0 { dev / peak } else { 0.0 },
        "-",
        "e5_tau_dev relative to the peak CTC torque",
    );
    out.metric("e5_peak_tau", peak, "N m", "peak |tau|, CTC, no load");
    out.metric(
        "e5_load_peak_tau",
        load.peak_tau(),
        "N m",
        "peak |tau|, CTC, with load",
    );

    let err = |s: &LogSample| s.error();
    let tau = |s: &LogSample| s.tau;
    let required = |run: &Run, force: [f64; 2]| -> Vec<(f64, f64)> {
        run.log
            .iter()
            .map(|s| {
                let id = ctx
                    .model
                    .torque(s.q_ref, s.qd_ref, s.qdd_ref, force)
                    .unwrap_or(f64::NAN);
                (s.t, id)
            })
            .collect()
    };
    let load_label = format!("load F = ({}, {}) N", f[0], f[1]);
    let p1 = Plot::new(
        "E5: tracking error without load",
        "time t (s)",
        "error q_ref - q (rad)",
    );
    let p1 = add_run(p1, &label, &free, err);
    let p1 = add_run(p1, "PD high gains", &pd.free, err);
    let p2 = Plot::new(
        &format!("E5: tracking error with the {load_label} (unknown to the controllers)"),
        "time t (s)",
        "error q_ref - q (rad)",
    );
    let p2 = add_run(p2, &label, &load, err);
    let p2 = add_run(p2, "PD high gains", &pd.load, err);
    let p3 = Plot::new(
        "E5: motor torque without load (CTC and the E3 torque coincide)",
        "time t (s)",
        "motor torque tau (N m)",
    )
    .series("E3 required torque", required(&free, [0.0, 0.0]));
    let p3 = add_run(p3, &label, &free, tau);
    let p3 = add_run(p3, "PD high gains", &pd.free, tau);
    let p4 = Plot::new(
        &format!("E5: motor torque with the {load_label}"),
        "time t (s)",
        "motor torque tau (N m)",
    )
    .series(
        "E3 required torque with load (on the reference)",
        required(&load, f),
    );
    let p4 = add_run(p4, &label, &load, tau);
    let p4 = add_run(p4, "PD high gains", &pd.load, tau);
    out.plot("e5_ctc.svg", &[p1, p2, p3, p4])?;
    out.csv("e5_ctc.csv", free.table());
    out.csv("e5_ctc_load.csv", load.table());
    Ok(out)
}
