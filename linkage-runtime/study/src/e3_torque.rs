//! E3 Required torque along the E2 plan, `tau = d11 qdd + c11 qd + g - J^T F`, without load and
//! with the constant footplate load `[load]`; cross-checked against the independent
//! Newton-Euler formulation.
//!
//! Files: `e3_torque.csv` (`t,tau_free,tau_load`, N m), `e3_terms.csv` (the loaded torque split
//! into `inertia = d11 qdd`, `coriolis = c11 qd`, `gravity = g`, `load = -J^T F`), `e3_torque.svg`.

use super::{max_abs, rms, sample_times, Context, Experiment, ExperimentResult, Stop};
use crate::report::{Plot, Table};
use linkage_sim::newton_euler::inverse_dynamics;
use linkage_sim::trajectory::Trajectory;

/// The required torque along the plan at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueSample {
    pub t: f64,
    pub q: f64,
    pub qd: f64,
    pub qdd: f64,
    /// Without load, N m.
    pub tau_free: f64,
    /// With the `[load]` force, N m.
    pub tau_load: f64,
    /// `d11 qdd`, N m.
    pub inertia: f64,
    /// `c11 qd`, N m.
    pub coriolis: f64,
    /// `g(q)`, N m.
    pub gravity: f64,
    /// `-J^T F`, N m.
    pub load: f64,
}

impl TorqueSample {
    /// Mechanical power with the load, `tau_load qd`, W.
    pub fn power_load(&self) -> f64 {
        self.tau_load * self.qd
    }
}

/// The required torque along the E2 plan at the E2 sample rate.
pub fn torque_along_plan(ctx: &Context) -> Result<Vec<TorqueSample>, Stop> {
    required_torque(ctx, ctx.plan()?, ctx.config.e2.sample_rate_hz)
}

/// The required torque (inverse dynamics, without and with the `[load]` force) along
/// `trajectory`, sampled at `rate` Hz from 0 to its duration inclusive.
pub fn required_torque(
    ctx: &Context,
    trajectory: &dyn Trajectory,
    rate: f64,
) -> Result<Vec<TorqueSample>, Stop> {
    let f = ctx.config.load.force();
    let mut out = Vec::new();
    for t in sample_times(trajectory.duration(), rate) {
        let s = trajectory
            .sample(t)
            .map_err(|e| Stop::Fail(format!("the trajectory at t = {t} s: {e}")))?;
        let m = ctx
            .model
            .terms(s.q, s.qd)
            .map_err(|e| super::kin_fail(s.q, e))?;
        let load = -(m.jacobian[0] * f[0] + m.jacobian[1] * f[1]);
        let sample = TorqueSample {
            t,
            q: s.q,
            qd: s.qd,
            qdd: s.qdd,
            tau_free: m.torque(s.qd, s.qdd, [0.0, 0.0]),
            tau_load: m.torque(s.qd, s.qdd, f),
            inertia: m.d11 * s.qdd,
            coriolis: m.c11 * s.qd,
            gravity: m.g,
            load,
        };
        if !(sample.tau_free.is_finite() && sample.tau_load.is_finite()) {
            return Err(Stop::Fail(format!("non-finite torque at t = {t} s")));
        }
        out.push(sample);
    }
    Ok(out)
}

/// Runs E3.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let samples = torque_along_plan(ctx)?;
    let mut out = ExperimentResult::new(Experiment::E3);
    let f = ctx.config.load.force();

    let mut table = Table::new(&["t", "tau_free", "tau_load"]);
    let mut terms = Table::new(&["t", "inertia", "coriolis", "gravity", "load", "tau_load"]);
    for s in &samples {
        table.push_nums(&[s.t, s.tau_free, s.tau_load]);
        terms.push_nums(&[s.t, s.inertia, s.coriolis, s.gravity, s.load, s.tau_load]);
    }
    let free: Vec<f64> = samples.iter().map(|s| s.tau_free).collect();
    let loaded: Vec<f64> = samples.iter().map(|s| s.tau_load).collect();
    out.metric(
        "e3_peak_tau_free",
        max_abs(&free),
        "N m",
        "peak |tau| along E2 without load",
    );
    out.metric(
        "e3_peak_tau_load",
        max_abs(&loaded),
        "N m",
        &format!("peak |tau| along E2 with F = ({}, {}) N", f[0], f[1]),
    );
    out.metric(
        "e3_rms_tau_free",
        rms(&free),
        "N m",
        "RMS tau along E2 without load",
    );
    out.metric(
        "e3_rms_tau_load",
        rms(&loaded),
        "N m",
        "RMS tau along E2 with load",
    );

    // Newton-Euler cross-check (an independent formulation from the mechanism description).
    let mech = ctx.model.mechanism();
    let mut worst = 0.0f64;
    let mut singular = 0usize;
    for s in &samples {
        for (force, tau) in [([0.0, 0.0], s.tau_free), (f, s.tau_load)] {
            match inverse_dynamics(&mech, s.q, s.qd, s.qdd, force) {
                Ok(ne) => worst = worst.max((ne.torque - tau).abs()),
                Err(_) => singular += 1,
            }
        }
    }
    out.metric(
        "e3_ne_max_diff",
        worst,
        "N m",
        "largest difference from the Newton-Euler torque",
    );
    if singular > 0 {
        out.notes.push(format!(
            "the Newton-Euler cross-check had no unique answer at {singular} of {} states",
            2 * samples.len()
        ));
    }

    let pts = |g: fn(&super::e3_torque::TorqueSample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (s.t, g(s))).collect()
    };
    let end = samples.last().expect("at least one sample");
    let panels = [
        Plot::new(
            "E3: crank torque required along the E2 plan",
            "time t (s)",
            "motor torque tau (N m)",
        )
        .series("without load", pts(|s| s.tau_free))
        .series(
            &format!("with load F = ({}, {}) N", f[0], f[1]),
            pts(|s| s.tau_load),
        )
        .marker(&ctx.plan_end(), end.t, end.tau_load),
        Plot::new(
            "E3: terms of the loaded torque",
            "time t (s)",
            "torque (N m)",
        )
        .series("inertia d11 qdd", pts(|s| s.inertia))
        .series("Coriolis c11 qd", pts(|s| s.coriolis))
        .series("gravity g(q)", pts(|s| s.gravity))
        .series("load -J^T F", pts(|s| s.load))
        .series("total", pts(|s| s.tau_load)),
    ];
    out.plot("e3_torque.svg", &panels)?;
    out.csv("e3_torque.csv", table);
    out.csv("e3_terms.csv", terms);
    Ok(out)
}
