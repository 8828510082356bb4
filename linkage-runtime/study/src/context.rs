//! The state the experiments of one run share ([`Context`]): the model and the simulated
//! plant, the settings, the controllers' gains, the E2 plan and the high-gain PD runs (computed
//! once, on first use); and closed-loop simulation runs ([`Run`]).

use super::config::WristProfile;
use super::{log_series, log_table, max_error, Gains, Metric, Stop, StudyConfig};
use crate::report::{Plot, Progress, Table};
use linkage_sim::simulate::{
    simulate_partial, ConstantForce, LogSample, SimConfig, SimulationError, WithFootMass,
};
use linkage_sim::trajectory::{ArcProfile, Trajectory, TrajectoryError, WristArcPlan};
use linkage_sim::{Controller, DeadCentreKind, EncoderFeedback, Model};
use std::cell::OnceCell;

/// Shared state of one study run: the model, the settings, and results several experiments
/// need (the E2 plan, the high-gain PD runs), computed once on first use.
pub struct Context<'a> {
    /// The model, as the controllers know it.
    pub model: &'a dyn Model,
    pub config: &'a StudyConfig,
    /// The model with `plant.foot_mass_kg` at the footplate, when that is positive.
    foot: Option<WithFootMass<'a>>,
    show_progress: bool,
    gains: OnceCell<Result<Gains, String>>,
    plan: OnceCell<Result<WristArcPlan<'a>, Stop>>,
    pd_high: OnceCell<PdHighRuns>,
}

/// The high-gain PD runs of E4 (needed by E5 for its comparison).
#[derive(Clone, Debug)]
pub struct PdHighRuns {
    pub free: Run,
    pub load: Run,
}

impl<'a> Context<'a> {
    /// A context; `show_progress` prints progress lines of the simulations on stderr.
    ///
    /// A `plant.foot_mass_kg` that is not finite and non-negative (which
    /// [`StudyConfig::validate`] rejects) leaves the plant equal to the model.
    pub fn new(model: &'a dyn Model, config: &'a StudyConfig, show_progress: bool) -> Self {
        Self {
            model,
            config,
            foot: with_foot(model, config.plant.foot_mass_kg),
            show_progress,
            gains: OnceCell::new(),
            plan: OnceCell::new(),
            pd_high: OnceCell::new(),
        }
    }

    /// A progress indicator for `total` units of work.
    pub fn progress(&self, label: &str, total: usize) -> Progress {
        if self.show_progress {
            Progress::stderr(label, total)
        } else {
            Progress::hidden()
        }
    }

    /// The controllers' gains: the configuration's, and those it leaves out derived from the
    /// model ([`Gains::resolve`]).
    pub fn gains(&self) -> Result<&Gains, Stop> {
        self.gains
            .get_or_init(|| Gains::resolve(self.config, self.model))
            .as_ref()
            .map_err(|e| Stop::Fail(e.clone()))
    }

    /// The E2 plan: the wrist along its arc from `e2.q0_deg` to the folded dead centre (or
    /// `e2.stop_short_deg` before it) in `e2.duration`, wrist x in time the `e2.profile`; a
    /// [`Stop::Skip`] when the model has no plan to its folded dead centre, a [`Stop::Fail`]
    /// when it has one but not with these settings (e.g. a stop longer than the motion).
    pub fn plan(&self) -> Result<&WristArcPlan<'a>, Stop> {
        let model = self.model;
        let e2 = &self.config.e2;
        let q0 = e2.q0_deg.to_radians();
        let plan = self.plan.get_or_init(|| {
            let cubic_to_dc = || WristArcPlan::to_folded_dead_centre(model, q0, e2.duration);
            if e2.profile == WristProfile::Cubic && e2.ends_at_dead_centre() {
                return cubic_to_dc().map_err(|e| Stop::Skip(plan_reason(model, &e)));
            }
            WristArcPlan::toward_dead_centre(
                model,
                q0,
                DeadCentreKind::Folded,
                e2.stop_short_deg.to_radians(),
                e2.duration,
                e2.profile.into(),
            )
            .map_err(|e| match cubic_to_dc() {
                Err(structural) => Stop::Skip(plan_reason(model, &structural)),
                Ok(_) => Stop::Fail(format!(
                    "the E2 plan with e2.profile = {}, e2.stop_short_deg = {}: {e}",
                    ArcProfile::from(e2.profile),
                    e2.stop_short_deg
                )),
            })
        });
        plan.as_ref().map_err(|s| match s {
            Stop::Skip(r) => Stop::Skip(r.clone()),
            Stop::Fail(r) => Stop::Fail(r.clone()),
        })
    }

    /// What the E2 plan ends at, for labels: `"folded dead centre"`, or with
    /// `e2.stop_short_deg > 0` `"end, 2.5 deg short of the folded dead centre"`.
    pub fn plan_end(&self) -> String {
        let e2 = &self.config.e2;
        if e2.ends_at_dead_centre() {
            "folded dead centre".to_string()
        } else {
            format!(
                "end, {} deg short of the folded dead centre",
                e2.stop_short_deg
            )
        }
    }

    /// The simulated plant: the model, or the model with `plant.foot_mass_kg` at the footplate.
    /// The controllers keep [`Context::model`].
    pub fn plant(&self) -> &dyn Model {
        match &self.foot {
            Some(f) => f,
            None => self.model,
        }
    }

    /// The rows `plant_foot_mass` and `encoder_counts_per_rev` and a note, when the plant or
    /// the feedback differ from the defaults (nothing otherwise).
    pub fn settings(&self) -> (Vec<Metric>, Vec<String>) {
        let (foot, counts) = (
            self.config.plant.foot_mass_kg,
            self.config.sim.encoder_counts_per_rev,
        );
        if foot <= 0.0 && counts == 0 {
            return (Vec::new(), Vec::new());
        }
        let metric = |name: &str, value: f64, unit: &str, description: &str| Metric {
            name: name.to_string(),
            value,
            unit: unit.to_string(),
            description: description.to_string(),
        };
        let rows = vec![
            metric(
                "plant_foot_mass",
                foot,
                "kg",
                "point mass at the footplate of the simulated plant, unknown to the controllers",
            ),
            metric(
                "encoder_counts_per_rev",
                counts as f64,
                "counts",
                "encoder resolution of the fed-back angle, rate by backward differences (0: exact q, qd)",
            ),
        ];
        let mut parts = Vec::new();
        if foot > 0.0 {
            parts.push(format!(
                "the simulated plant carries a {foot} kg foot mass at the footplate that the controllers do not know (plant.foot_mass_kg)"
            ));
        }
        if counts > 0 {
            let rate = self.config.sim.rate_hz;
            parts.push(format!(
                "the controllers see a {counts}-count/rev encoder angle and its backward-difference rate ({:.3} rad/s per count at {rate} Hz) instead of the exact q, qd (sim.encoder_counts_per_rev)",
                std::f64::consts::TAU / counts as f64 * rate
            ));
        }
        (
            rows,
            vec![format!("closed-loop runs: {}", parts.join("; "))],
        )
    }

    /// Simulation settings from `[sim]`.
    pub fn sim_config(&self) -> SimConfig {
        SimConfig {
            control_rate: self.config.sim.rate_hz,
            substeps: self.config.sim.substeps,
            joint_damping: self.config.sim.joint_damping,
            ..SimConfig::default()
        }
    }

    /// Runs `controller` on [`Context::plant`] along `reference` with the constant footplate
    /// force `force`, for the reference's duration (or `duration`), through the encoder when
    /// `sim.encoder_counts_per_rev > 0`. A divergence (an unstable loop, e.g. gains too high
    /// for the controller rate on a light model) is a result, not a failure: the run keeps its
    /// samples up to the divergence and says why it stopped.
    pub fn simulate(
        &self,
        what: &str,
        controller: &mut dyn Controller,
        reference: &dyn Trajectory,
        force: [f64; 2],
        duration: Option<f64>,
    ) -> Result<Run, Stop> {
        self.simulate_on(self.plant(), what, controller, reference, force, duration)
    }

    /// [`Context::simulate`] on another plant (e.g. one with a different foot mass).
    pub fn simulate_on(
        &self,
        plant: &dyn Model,
        what: &str,
        controller: &mut dyn Controller,
        reference: &dyn Trajectory,
        force: [f64; 2],
        duration: Option<f64>,
    ) -> Result<Run, Stop> {
        let cfg = SimConfig {
            duration,
            ..self.sim_config()
        };
        let counts = self.config.sim.encoder_counts_per_rev;
        let r = if counts > 0 {
            let mut encoder = EncoderFeedback::new(controller, counts)
                .map_err(|e| Stop::Fail(format!("{what}: {e}")))?;
            simulate_partial(plant, &mut encoder, reference, &ConstantForce(force), &cfg)
        } else {
            simulate_partial(plant, controller, reference, &ConstantForce(force), &cfg)
        };
        match r.error {
            None => Ok(Run {
                log: r.log,
                diverged: None,
            }),
            Some(SimulationError::Diverged { t, q, qd, limit }) => Ok(Run {
                log: r.log,
                diverged: Some(format!(
                    "{what} is unstable: it diverged at t = {t:.4} s (q = {q:.3} rad, |qd| = {:.0} rad/s > {limit} rad/s); lower the gains or raise sim.rate_hz",
                    qd.abs()
                )),
            }),
            Some(e) => Err(Stop::Fail(format!("simulation of {what}: {e}"))),
        }
    }

    /// The high-gain PD runs along the E2 plan without and with the load (E4, reused by E5).
    pub fn pd_high(&self) -> Result<&PdHighRuns, Stop> {
        if let Some(r) = self.pd_high.get() {
            return Ok(r);
        }
        let plan = self.plan()?;
        let g = self.gains()?.pd_high;
        let mut pd = linkage_sim::Pd::new(g.kp, g.kd).map_err(|e| Stop::Fail(e.to_string()))?;
        let free = self.simulate("high-gain PD", &mut pd, plan, [0.0, 0.0], None)?;
        let load = self.simulate(
            "high-gain PD with the load",
            &mut pd,
            plan,
            self.config.load.force(),
            None,
        )?;
        Ok(self.pd_high.get_or_init(|| PdHighRuns { free, load }))
    }
}

/// One closed-loop simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The controller-rate log (up to the divergence if it diverged).
    pub log: Vec<LogSample>,
    /// Why the run stopped early, if it diverged.
    pub diverged: Option<String>,
}

impl Run {
    /// Largest `|q_ref - q|`, rad; infinite if the run diverged.
    pub fn max_error(&self) -> f64 {
        if self.diverged.is_some() {
            f64::INFINITY
        } else {
            max_error(&self.log)
        }
    }

    /// Largest `|tau|`, N m; infinite if the run diverged.
    pub fn peak_tau(&self) -> f64 {
        if self.diverged.is_some() {
            f64::INFINITY
        } else {
            self.log.iter().fold(0.0f64, |m, s| m.max(s.tau.abs()))
        }
    }

    /// The `t,q_ref,q,qd,tau` table.
    pub fn table(&self) -> Table {
        log_table(&self.log)
    }
}

/// Adds the series `(t, f(sample))` of `run` to `plot`; a diverged run appears in the legend
/// only (its exploding values would hide everything else).
pub fn add_run(plot: Plot, label: &str, run: &Run, f: impl Fn(&LogSample) -> f64) -> Plot {
    match &run.diverged {
        None => plot.series(label, log_series(&run.log, f)),
        Some(_) => {
            let t = run.log.last().map_or(0.0, |s| s.t);
            plot.series(
                &format!("{label}: unstable, diverged at t = {t:.3} s (not drawn)"),
                Vec::new(),
            )
        }
    }
}

/// The divergence notes of some runs.
pub fn divergence_notes<'r>(runs: impl IntoIterator<Item = &'r Run>) -> Vec<String> {
    runs.into_iter()
        .filter_map(|r| r.diverged.clone())
        .collect()
}

/// `model` with `mass` kg at its footplate; `None` for no (or an invalid) mass.
pub fn with_foot(model: &dyn Model, mass: f64) -> Option<WithFootMass<'_>> {
    if mass > 0.0 {
        WithFootMass::new(model, mass).ok()
    } else {
        None
    }
}

/// Why the E2 plan does not exist on `model`, for a skip note.
fn plan_reason(model: &dyn Model, e: &TrajectoryError) -> String {
    format!(
        "model {} has no wrist-arc plan to its folded dead centre: {e}",
        model.name()
    )
}
