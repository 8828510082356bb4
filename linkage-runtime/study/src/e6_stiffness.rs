//! E6 Stiffness: a constant force pushed on the footplate (magnitude `e6.force_n` and the sweep
//! `e6.sweep_n`, direction `e6.direction_deg`) while a controller holds the crank at `e6.q_deg`
//! (a constant reference, the plant starting at rest on it); after `e6.duration` the footplate
//! has settled and its distance from the reference footplate position is the deflection.
//!
//! Controllers: high-gain PD (E4 gains, no gravity compensation, so its deflection includes the
//! small gravity sag), computed torque (E5 gains, a perfect model) and task-space impedance
//! (`e6.impedance_k`, `e6.impedance_b`); the gains are the run's ([`Context::gains`]).
//!
//! Linear predictions (small deflection, `J` the footplate Jacobian at the held pose, `F.J` the
//! generalised force): PD `dq = (F.J - g) / Kp`; CTC `dq = F.J / (d11 Kp)`; impedance
//! `dq = F.J / (K |J|^2)`, i.e. the footplate yields along its path tangent `t` by `F.t / K`
//! (the normal component of `F` is carried by the structure). A foot mass on the plant
//! (`plant.foot_mass_kg`), which the controllers do not know, adds its weight: `g` is the
//! plant's, and `F.J` gains `-(g_plant - g_model)` for CTC and impedance.
//!
//! A second, exact check: the deflection at the static equilibrium of the controller law and the
//! plant (solved by Newton's method), which the settled simulation must reproduce.
//!
//! Files: `e6_stiffness.csv` (`controller,force_n,deflection_m`), `e6_stiffness_detail.csv` (also
//! the crank deflection, the tangential displacement, the linear prediction, the static
//! equilibrium and the final crank rate), `e6_stiffness.svg`. A controller that is unstable at
//! the configured rate gets an infinite deflection and a note.

use super::{Context, Experiment, ExperimentResult, Stop};
use crate::report::{Cell, Plot, Table};
use linkage_sim::simulate::LogSample;
use linkage_sim::trajectory::Constant;
use linkage_sim::{ComputedTorque, Controller, Impedance, ModelLaw, Pd};

/// The controllers of E6, as written in the `controller` column.
pub const CONTROLLERS: [&str; 3] = ["pd_high", "ctc", "impedance"];

/// The plots' name of a controller of [`CONTROLLERS`].
fn label(controller: &str) -> &'static str {
    match controller {
        "pd_high" => "high-gain PD",
        "ctc" => "computed torque",
        _ => "impedance",
    }
}

/// One settled E6 run.
#[derive(Clone, Debug, PartialEq)]
pub struct StiffnessRow {
    pub controller: &'static str,
    /// Force magnitude, N.
    pub force_n: f64,
    /// `|footplate - reference footplate|` at the end, m (infinite if the loop diverged).
    pub deflection_m: f64,
    /// Final crank angle minus the held angle, rad.
    pub dq_rad: f64,
    /// Footplate displacement along the path tangent `J / |J|` at the held pose, m.
    pub tangential_m: f64,
    /// The linear (small-deflection) prediction of `tangential_m`, m.
    pub linear_tangential_m: f64,
    /// The deflection at the exact static equilibrium of the controller law and the plant
    /// (solved by Newton's method from the run's final angle), m; NaN if not found.
    pub static_deflection_m: f64,
    /// `|qd|` at the end, rad/s (small when settled).
    pub final_rate: f64,
    /// Why the run stopped early, if it diverged.
    pub diverged: Option<String>,
    /// The footplate deflection over time, `(t, m)`.
    pub history: Vec<(f64, f64)>,
}

/// The root of `h` nearest `q0` by Newton's method with central-difference slopes; `None`
/// if it does not converge to 1e-12 rad in 100 steps.
fn newton(q0: f64, h: impl Fn(f64) -> Option<f64>) -> Option<f64> {
    let mut q = q0;
    for _ in 0..100 {
        let v = h(q)?;
        let d = 1e-7;
        let slope = (h(q + d)? - h(q - d)?) / (2.0 * d);
        if !(slope.is_finite() && slope != 0.0) {
            return None;
        }
        let step = (v / slope).clamp(-0.2, 0.2);
        q -= step;
        if step.abs() < 1e-12 {
            return Some(q);
        }
    }
    None
}

/// Runs every controller at every force of the sweep.
pub fn rows(ctx: &Context) -> Result<Vec<StiffnessRow>, Stop> {
    let c = &ctx.config;
    let e6 = &c.e6;
    let gains = ctx.gains()?;
    let (pd, imp_k, imp_b) = (gains.pd_high, gains.impedance_k, gains.impedance_b);
    let (model, plant) = (ctx.model, ctx.plant());
    let q_hold = e6.q_deg.to_radians();
    let hold = Constant::new(q_hold, e6.duration).map_err(|e| Stop::Fail(e.to_string()))?;
    let at = model
        .terms(q_hold, 0.0)
        .map_err(|e| super::kin_fail(q_hold, e))?;
    let g_plant = plant
        .terms(q_hold, 0.0)
        .map_err(|e| super::kin_fail(q_hold, e))?
        .g;
    // The weight of a foot the controllers do not know (0 without one).
    let unknown_g = g_plant - at.g;
    let (x_ref, j) = (at.footplate, at.jacobian);
    let jn = j[0].hypot(j[1]);
    let forces = e6.forces();
    let mut progress = ctx.progress("E6 stiffness simulations", forces.len() * CONTROLLERS.len());
    progress.tick(0);
    let mut out = Vec::new();
    for (k, &mag) in forces.iter().enumerate() {
        let f = e6.force(mag);
        let fj = f[0] * j[0] + f[1] * j[1];
        for (i, &name) in CONTROLLERS.iter().enumerate() {
            let fail = |e: linkage_sim::ControlError| Stop::Fail(e.to_string());
            let (mut controller, dq_linear): (Box<dyn Controller>, f64) = match name {
                "pd_high" => (
                    Box::new(Pd::new(pd.kp, pd.kd).map_err(fail)?),
                    (fj - g_plant) / pd.kp,
                ),
                "ctc" => (
                    Box::new(ModelLaw::new(
                        model,
                        ComputedTorque::new(c.e5.kp, c.e5.kv).map_err(fail)?,
                    )),
                    (fj - unknown_g) / (at.d11 * c.e5.kp),
                ),
                _ => (
                    Box::new(ModelLaw::new(
                        model,
                        Impedance::new(imp_k, imp_b).map_err(fail)?,
                    )),
                    (fj - unknown_g) / (imp_k * jn * jn),
                ),
            };
            // The static balance of controller and plant at rest (qd = 0, reference at rest):
            // tau(q) + J(q).F - g_plant(q) = 0, with the controllers' laws on the model (CTC and
            // impedance compensate the model's gravity g(q)).
            let balance = |q: f64| -> Option<f64> {
                let m = model.terms(q, 0.0).ok()?;
                let gp = plant.terms(q, 0.0).ok()?.g;
                let jf = m.jacobian[0] * f[0] + m.jacobian[1] * f[1];
                Some(match name {
                    "pd_high" => pd.kp * (q_hold - q) + jf - gp,
                    "ctc" => m.d11 * c.e5.kp * (q_hold - q) + jf + (m.g - gp),
                    _ => {
                        let spring = [
                            imp_k * (x_ref[0] - m.footplate[0]) + f[0],
                            imp_k * (x_ref[1] - m.footplate[1]) + f[1],
                        ];
                        m.jacobian[0] * spring[0] + m.jacobian[1] * spring[1] + (m.g - gp)
                    }
                })
            };
            let run = ctx.simulate(
                &format!("{name} holding q = {} deg under {mag} N", e6.q_deg),
                controller.as_mut(),
                &hold,
                f,
                None,
            )?;
            let dist = |s: &LogSample| (s.footplate[0] - x_ref[0]).hypot(s.footplate[1] - x_ref[1]);
            let end = run.log.last().expect("a log has samples");
            // Newton from where the run ended (the law may have several equilibria far from
            // the held pose when the deflection is large).
            let start = if run.diverged.is_none() {
                end.q
            } else {
                q_hold
            };
            let static_deflection_m = newton(start, balance)
                .and_then(|q| model.terms(q, 0.0).ok())
                .map_or(f64::NAN, |m| {
                    (m.footplate[0] - x_ref[0]).hypot(m.footplate[1] - x_ref[1])
                });
            let d = [end.footplate[0] - x_ref[0], end.footplate[1] - x_ref[1]];
            let diverged = run.diverged.is_some();
            let or_inf = |v: f64| if diverged { f64::INFINITY } else { v };
            out.push(StiffnessRow {
                controller: name,
                force_n: mag,
                deflection_m: or_inf(dist(end)),
                dq_rad: or_inf(end.q - q_hold),
                tangential_m: or_inf(if jn > 0.0 {
                    (d[0] * j[0] + d[1] * j[1]) / jn
                } else {
                    0.0
                }),
                linear_tangential_m: jn * dq_linear,
                static_deflection_m,
                final_rate: or_inf(end.qd.abs()),
                diverged: run.diverged.clone(),
                history: if diverged {
                    Vec::new()
                } else {
                    run.log.iter().map(|s| (s.t, dist(s))).collect()
                },
            });
            progress.tick(k * CONTROLLERS.len() + i + 1);
        }
    }
    Ok(out)
}

/// Runs E6.
pub fn run(ctx: &Context) -> Result<ExperimentResult, Stop> {
    let e6 = &ctx.config.e6;
    let rows = rows(ctx)?;
    let mut out = ExperimentResult::new(Experiment::E6);

    let mut table = Table::new(&["controller", "force_n", "deflection_m"]);
    let mut detail = Table::new(&[
        "controller",
        "force_n",
        "deflection_m",
        "dq_rad",
        "tangential_m",
        "linear_tangential_m",
        "static_deflection_m",
        "final_rate",
    ]);
    for r in &rows {
        table.push(vec![
            Cell::from(r.controller),
            Cell::Num(r.force_n),
            Cell::Num(r.deflection_m),
        ]);
        detail.push(vec![
            Cell::from(r.controller),
            Cell::Num(r.force_n),
            Cell::Num(r.deflection_m),
            Cell::Num(r.dq_rad),
            Cell::Num(r.tangential_m),
            Cell::Num(r.linear_tangential_m),
            Cell::Num(r.static_deflection_m),
            Cell::Num(r.final_rate),
        ]);
    }
    out.notes
        .extend(rows.iter().filter_map(|r| r.diverged.clone()));
    let unsettled: Vec<String> = rows
        .iter()
        .filter(|r| r.diverged.is_none() && r.final_rate > 1e-3)
        .map(|r| {
            format!(
                "{} at {} N ({:.2e} rad/s)",
                r.controller, r.force_n, r.final_rate
            )
        })
        .collect();
    if !unsettled.is_empty() {
        let advice = if ctx.config.sim.encoder_counts_per_rev > 0 {
            "with the encoder (sim.encoder_counts_per_rev) the loop hunts between counts, which a longer run does not remove"
        } else {
            "raise e6.duration"
        };
        out.notes.push(format!(
            "not settled after {} s (final crank rate above 1e-3 rad/s): {}; {advice}",
            e6.duration,
            unsettled.join(", ")
        ));
    }

    let main = |name: &str| {
        rows.iter()
            .find(|r| r.controller == name && r.force_n == e6.force_n)
            .expect("force_n is in the sweep")
    };
    let dir = format!("{} N at {} deg", e6.force_n, e6.direction_deg);
    for (name, metric) in [
        ("pd_high", "e6_pd_deflection"),
        ("ctc", "e6_ctc_deflection"),
        ("impedance", "e6_impedance_deflection"),
    ] {
        out.metric(
            metric,
            main(name).deflection_m,
            "m",
            &format!(
                "footplate deflection under {dir}, {} holding q = {} deg",
                label(name),
                e6.q_deg
            ),
        );
    }
    let imp = main("impedance");
    out.metric(
        "e6_impedance_tangential",
        imp.tangential_m,
        "m",
        "impedance: footplate displacement along the path tangent",
    );
    out.metric(
        "e6_impedance_expected",
        imp.linear_tangential_m,
        "m",
        &format!(
            "F.t / K with K = {} N/m (small-deflection value; the path curves)",
            ctx.gains()?.impedance_k
        ),
    );
    out.metric(
        "e6_impedance_static",
        imp.static_deflection_m,
        "m",
        "impedance: deflection at the exact static equilibrium of the law",
    );
    let settle = rows
        .iter()
        .filter(|r| r.diverged.is_none())
        .map(|r| (r.deflection_m - r.static_deflection_m).abs())
        .fold(0.0f64, f64::max);
    out.metric(
        "e6_settle_max_diff",
        settle,
        "m",
        "largest |simulated - static-equilibrium deflection| over the sweep",
    );
    for (name, metric) in [("pd_high", "e6_pd_stiffness"), ("ctc", "e6_ctc_stiffness")] {
        let r = main(name);
        if r.deflection_m > 0.0 && r.deflection_m.is_finite() {
            out.metric(
                metric,
                r.force_n / r.deflection_m,
                "N/m",
                &format!("force / deflection, {}", label(name)),
            );
        }
    }

    let mut sweep = Plot::new(
        &format!(
            "E6: footplate deflection under a steady force at {} deg, crank held at {} deg",
            e6.direction_deg, e6.q_deg
        ),
        "force magnitude (N)",
        "footplate deflection (m)",
    );
    let mut history = Plot::new(
        &format!("E6: footplate deflection over time under {} N", e6.force_n),
        "time t (s)",
        "footplate deflection (m)",
    );
    for name in CONTROLLERS {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.controller == name)
            .map(|r| (r.force_n, r.deflection_m))
            .collect();
        for &(f, d) in &pts {
            if d.is_finite() {
                sweep = sweep.marker("", f, d);
            }
        }
        let unstable = rows
            .iter()
            .any(|r| r.controller == name && r.diverged.is_some());
        let label = if unstable {
            format!("{} (unstable at some forces: not drawn there)", label(name))
        } else {
            label(name).to_string()
        };
        sweep = sweep.series(&label, pts);
        history = history.series(&label, main(name).history.clone());
    }
    let imp_pred: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.controller == "impedance")
        .map(|r| (r.force_n, r.linear_tangential_m.abs()))
        .collect();
    sweep = sweep.series("impedance, small-deflection value |F.t| / K", imp_pred);
    out.plot("e6_stiffness.svg", &[sweep, history])?;
    out.csv("e6_stiffness.csv", table);
    out.csv("e6_stiffness_detail.csv", detail);
    Ok(out)
}
