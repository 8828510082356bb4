//! E5 Computed-torque control, `tau = d11(q) (qdd_ref + Kv edot + Kp e) + c11 qd + g(q)`, with
//! the model itself as the controller's model (a perfect model), tracking the E2 plan without
//! and with the load (the controller does not know the load); compared with high-gain PD.
//!
//! One more run, without load: the plant carries a foot mass `e5.mismatch_foot_mass_kg` at the
//! footplate (in place of `plant.foot_mass_kg`) that the controller's model lacks, so the law no
//! longer cancels the dynamics exactly (`e5_mismatch_max_err`); 0 skips it.
//!
//! Files: `e5_ctc.csv`, `e5_ctc_load.csv`, `e5_ctc_mismatch.csv` (`t,q_ref,q,qd,tau` at the
//! controller rate), `e5_ctc.svg`.

use super::e4_pd::torque_deviation;
use super::{
    add_run, divergence_notes, with_foot, Context, Experiment, ExperimentResult, Run, Stop,
};
use crate::report::Plot;
use linkage_sim::simulate::LogSample;
use linkage_sim::{ComputedTorque, ModelLaw};

/// The CTC runs along the E2 plan: `(no load, with load)`.
pub fn ctc_runs(ctx: &Context) -> Result<(Run, Run), Stop> {
    let plan = ctx.plan()?;
    let g = &ctx.config.e5;
    let mut c = ModelLaw::new(
        ctx.model,
        ComputedTorque::new(g.kp, g.kv).map_err(|e| Stop::Fail(e.to_string()))?,
    );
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

/// The CTC run along the E2 plan without load on the model with `e5.mismatch_foot_mass_kg` at
/// the footplate (unknown to the controller); `None` when that mass is 0.
pub fn ctc_mismatch(ctx: &Context) -> Result<Option<Run>, Stop> {
    let mass = ctx.config.e5.mismatch_foot_mass_kg;
    let Some(plant) = with_foot(ctx.model, mass) else {
        return Ok(None);
    };
    let plan = ctx.plan()?;
    let g = &ctx.config.e5;
    let mut c = ModelLaw::new(
        ctx.model,
        ComputedTorque::new(g.kp, g.kv).map_err(|e| Stop::Fail(e.to_string()))?,
    );
    ctx.simulate_on(
        &plant,
        &format!("computed torque with an unknown {mass} kg foot"),
        &mut c,
        plan,
        [0.0, 0.0],
        None,
    )
    .map(Some)
}

/// Runs E5.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let g = &ctx.config.e5;
    let f = ctx.config.load.force();
    let mut progress = ctx.progress("E5 CTC simulations", 5);
    progress.tick(0);
    let (free, load) = ctc_runs(ctx)?;
    progress.tick(2);
    let mismatch = ctc_mismatch(ctx)?;
    progress.tick(3);
    let pd = ctx.pd_high()?;
    progress.tick(5);

    let mut out = ExperimentResult::new(Experiment::E5);
    out.notes.extend(divergence_notes(
        [&free, &load, &pd.free, &pd.load]
            .into_iter()
            .chain(mismatch.as_ref()),
    ));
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
        &if ctx.config.plant.foot_mass_kg > 0.0 {
            format!(
                "max |CTC torque - E3 required torque|, no load, the plant's {} kg foot unknown to the controller",
                ctx.config.plant.foot_mass_kg
            )
        } else {
            "max |CTC torque - E3 required torque|, perfect model, no load".to_string()
        },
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
    let foot = g.mismatch_foot_mass_kg;
    let mismatch_label = format!("{label}, unknown {foot} kg foot");
    if let Some(m) = &mismatch {
        out.metric(
            "e5_mismatch_max_err",
            m.max_error(),
            "rad",
            &format!("max |q_ref - q|, {mismatch_label} at the footplate, no load"),
        );
        out.metric(
            "e5_mismatch_foot_mass",
            foot,
            "kg",
            "foot mass of the mismatch run, in the plant only (not in the controller's model)",
        );
    }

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
    let p1 = match &mismatch {
        Some(m) => add_run(p1, &mismatch_label, m, err),
        None => p1,
    };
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
    if let Some(m) = &mismatch {
        out.csv("e5_ctc_mismatch.csv", m.table());
    }
    progress.finish();
    Ok(out)
}
