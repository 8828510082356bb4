//! The study of SPEC section 4: experiments E1 to E8 on one model, their tables, plots and a
//! summary.
//!
//! A run has two phases, so that a bad setting or a failing experiment never leaves a partial
//! result behind:
//!
//! 1. [`compute`]: the configuration is validated, then every requested experiment runs in
//!    memory and produces its tables (CSV, SI units, a header row), its plots (rendered to SVG
//!    text) and its summary metrics. Nothing touches the file system.
//! 2. [`Computed::write`]: only when everything has been computed is the output directory
//!    created and each file written atomically ([`crate::report::write_atomic`]: a temporary name,
//!    then a rename), so an interrupted run never leaves a half-written file over a good one.
//!
//! # Experiments that cannot run on a model
//!
//! E2 to E5 need the wrist-arc plan to the folded dead centre, which only a crank-rocker whose
//! wrist arc reaches that dead centre has (the drag link, a double crank, has no dead centres).
//! Such an experiment is *skipped*: it writes nothing, its reason is printed and recorded in
//! `summary.md`, and the others run. The run succeeds if every requested experiment either ran
//! or was skipped for such a structural reason, and at least one ran; a run where nothing could
//! run is an error ([`StudyError::NothingRan`]). Any other failure (for example a simulation that
//! diverges with extreme gains) stops the run with an error naming the experiment, before any
//! file is written.
//!
//! # Plant and feedback
//!
//! Every closed-loop simulation (E4, E5, E6, E7 tracking) runs on [`Context::plant`]: the model
//! itself, or with `plant.foot_mass_kg > 0` the model with that point mass at the footplate
//! ([`WithFootMass`]). The controllers always use the unmodified model: they do not know the
//! foot. With `sim.encoder_counts_per_rev > 0` every controller is fed through an
//! [`EncoderFeedback`] (quantised angle, backward-difference rate) instead of the exact state.
//! When either is set, the summary starts with the rows `plant_foot_mass` (kg) and
//! `encoder_counts_per_rev` and notes the setting.

pub mod config;
pub mod e1_kinematics;
pub mod e2_trajectory;
pub mod e3_torque;
pub mod e4_pd;
pub mod e5_ctc;
pub mod e6_stiffness;
pub mod e7_cycle;
pub mod e8_force_map;

pub use config::{ConfigError, StudyConfig};

use crate::report::{self, Plot, Progress, ReportError, Summary, Table};
use crate::simulate::{
    simulate_partial, ConstantForce, LogSample, SimConfig, SimulationError, WithFootMass,
};
use crate::trajectory::{Trajectory, TrajectoryError, WristArcPlan};
use crate::{Controller, EncoderFeedback, Model};
use std::cell::OnceCell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use thiserror::Error;

/// One experiment of SPEC section 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Experiment {
    E1,
    E2,
    E3,
    E4,
    E5,
    E6,
    E7,
    E8,
}

impl Experiment {
    /// All experiments, in order.
    pub const ALL: [Experiment; 8] = [
        Experiment::E1,
        Experiment::E2,
        Experiment::E3,
        Experiment::E4,
        Experiment::E5,
        Experiment::E6,
        Experiment::E7,
        Experiment::E8,
    ];

    /// `"e1"` ... `"e8"`.
    pub fn id(self) -> &'static str {
        match self {
            Experiment::E1 => "e1",
            Experiment::E2 => "e2",
            Experiment::E3 => "e3",
            Experiment::E4 => "e4",
            Experiment::E5 => "e5",
            Experiment::E6 => "e6",
            Experiment::E7 => "e7",
            Experiment::E8 => "e8",
        }
    }

    /// A short title.
    pub fn title(self) -> &'static str {
        match self {
            Experiment::E1 => "kinematics",
            Experiment::E2 => "planned motion",
            Experiment::E3 => "required torque",
            Experiment::E4 => "independent-joint PD control",
            Experiment::E5 => "computed-torque control",
            Experiment::E6 => "stiffness",
            Experiment::E7 => "continuous rotation",
            Experiment::E8 => "force-to-torque map",
        }
    }

    /// Parses `e1` ... `e8` (case-insensitive).
    pub fn parse(s: &str) -> Result<Experiment, StudyError> {
        Experiment::ALL
            .into_iter()
            .find(|e| e.id().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| StudyError::UnknownExperiment(s.to_string()))
    }

    /// Parses a list of experiment names: empty or `all` means every experiment; the result is
    /// in study order without duplicates.
    pub fn parse_list<S: AsRef<str>>(names: &[S]) -> Result<Vec<Experiment>, StudyError> {
        let mut out = Vec::new();
        for n in names {
            let n = n.as_ref();
            if n.trim().eq_ignore_ascii_case("all") {
                out.extend(Experiment::ALL);
            } else {
                out.push(Experiment::parse(n)?);
            }
        }
        if out.is_empty() {
            out.extend(Experiment::ALL);
        }
        out.sort();
        out.dedup();
        Ok(out)
    }
}

impl std::fmt::Display for Experiment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.id().to_uppercase())
    }
}

/// Why a study cannot run.
#[derive(Debug, Error)]
pub enum StudyError {
    /// An experiment name that is not e1 ... e8.
    #[error(
        "unknown experiment `{0}`; the experiments are e1, e2, e3, e4, e5, e6, e7, e8 (or all)"
    )]
    UnknownExperiment(String),
    /// A bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The output directory cannot be used.
    #[error("cannot write the results to {}: {reason}", path.display())]
    OutDir { path: PathBuf, reason: String },
    /// An experiment failed.
    #[error("{experiment} ({title}) failed: {message}", title = experiment.title())]
    Failed {
        experiment: Experiment,
        message: String,
    },
    /// None of the requested experiments can run on this model.
    #[error("none of the requested experiments can run on model {model}:\n{}", reasons.join("\n"))]
    NothingRan {
        model: &'static str,
        reasons: Vec<String>,
    },
    /// Writing a result file failed.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// How an experiment function reports that it did not produce results.
#[derive(Debug)]
pub enum Stop {
    /// The experiment does not apply to this model (the reason says why).
    Skip(String),
    /// The experiment failed.
    Fail(String),
}

impl From<ReportError> for Stop {
    fn from(e: ReportError) -> Self {
        Stop::Fail(e.to_string())
    }
}

/// The content of one output file.
#[derive(Clone, Debug)]
pub enum Content {
    /// A CSV table.
    Csv(Table),
    /// SVG text (a plot or the animation), already rendered.
    Svg(String),
}

/// One output file of an experiment.
#[derive(Clone, Debug)]
pub struct Artifact {
    /// File name inside the output directory.
    pub file: String,
    pub content: Content,
}

/// One summary metric.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    pub name: String,
    pub value: f64,
    pub unit: String,
    pub description: String,
}

/// What one experiment produced.
#[derive(Clone, Debug)]
pub struct ExperimentResult {
    pub experiment: Experiment,
    pub artifacts: Vec<Artifact>,
    pub metrics: Vec<Metric>,
    /// Remarks for the reader (e.g. "no dead centres on this model").
    pub notes: Vec<String>,
}

impl ExperimentResult {
    fn new(experiment: Experiment) -> Self {
        Self {
            experiment,
            artifacts: Vec::new(),
            metrics: Vec::new(),
            notes: Vec::new(),
        }
    }

    fn csv(&mut self, file: &str, table: Table) {
        self.artifacts.push(Artifact {
            file: file.to_string(),
            content: Content::Csv(table),
        });
    }

    fn plot(&mut self, file: &str, panels: &[Plot]) -> Result<(), Stop> {
        let svg = report::plot_svg(panels)?;
        self.artifacts.push(Artifact {
            file: file.to_string(),
            content: Content::Svg(svg),
        });
        Ok(())
    }

    fn svg(&mut self, file: &str, svg: String) {
        self.artifacts.push(Artifact {
            file: file.to_string(),
            content: Content::Svg(svg),
        });
    }

    fn metric(&mut self, name: &str, value: f64, unit: &str, description: &str) {
        self.metrics.push(Metric {
            name: name.to_string(),
            value,
            unit: unit.to_string(),
            description: description.to_string(),
        });
    }

    /// The table written as `file`.
    pub fn table(&self, file: &str) -> Option<&Table> {
        self.artifacts.iter().find_map(|a| match &a.content {
            Content::Csv(t) if a.file == file => Some(t),
            _ => None,
        })
    }
}

/// The result of one requested experiment.
#[derive(Clone, Debug)]
pub enum Outcome {
    Ran(ExperimentResult),
    Skipped {
        experiment: Experiment,
        reason: String,
    },
}

/// Everything a study computed, not yet written.
#[derive(Clone, Debug)]
pub struct Computed {
    /// The model's name.
    pub model: &'static str,
    /// Rows for the summary that describe the run rather than one experiment (the plant's foot
    /// mass, the encoder), listed first; empty with the default plant and exact feedback.
    pub settings: Vec<Metric>,
    /// Notes that describe the run rather than one experiment.
    pub settings_notes: Vec<String>,
    pub outcomes: Vec<Outcome>,
    /// Wall time of the computation.
    pub elapsed: Duration,
}

/// The files the summary adds to the experiments' own.
pub const SUMMARY_FILES: [&str; 2] = ["summary.csv", "summary.md"];

impl Computed {
    /// The results of the experiments that ran.
    pub fn results(&self) -> impl Iterator<Item = &ExperimentResult> {
        self.outcomes.iter().filter_map(|o| match o {
            Outcome::Ran(r) => Some(r),
            Outcome::Skipped { .. } => None,
        })
    }

    /// The result of `experiment`, if it ran.
    pub fn result(&self, experiment: Experiment) -> Option<&ExperimentResult> {
        self.results().find(|r| r.experiment == experiment)
    }

    /// Every summary metric: the run's settings rows, then the experiments' metrics in
    /// experiment order.
    pub fn metrics(&self) -> impl Iterator<Item = &Metric> {
        self.settings
            .iter()
            .chain(self.results().flat_map(|r| r.metrics.iter()))
    }

    /// The value of a summary metric.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics().find(|m| m.name == name).map(|m| m.value)
    }

    /// A table by file name (e.g. `"e4_pd_high.csv"`).
    pub fn table(&self, file: &str) -> Option<&Table> {
        self.results().find_map(|r| r.table(file))
    }

    /// Why experiments were skipped, one line each.
    pub fn skipped(&self) -> Vec<String> {
        self.outcomes
            .iter()
            .filter_map(|o| match o {
                Outcome::Skipped { experiment, reason } => Some(format!(
                    "{experiment} ({}) skipped: {reason}",
                    experiment.title()
                )),
                Outcome::Ran(_) => None,
            })
            .collect()
    }

    /// Every note: the run's settings, skipped experiments, then the experiments' own remarks.
    pub fn notes(&self) -> Vec<String> {
        let mut out = self.settings_notes.clone();
        out.extend(self.skipped());
        for r in self.results() {
            out.extend(r.notes.iter().map(|n| format!("{}: {n}", r.experiment)));
        }
        out
    }

    /// The summary table of every metric, in experiment order.
    pub fn summary(&self) -> Summary {
        let mut s = Summary::new(&format!("Study of {}: summary", self.model));
        for m in self.metrics() {
            s.add(&m.name, m.value, &m.unit, &m.description);
        }
        s
    }

    /// `summary.md`: the summary table, then the notes.
    pub fn summary_markdown(&self) -> String {
        let mut md = format!("# Study of {}\n\n", self.model);
        let ran: Vec<String> = self
            .results()
            .map(|r| format!("{} ({})", r.experiment, r.experiment.title()))
            .collect();
        md.push_str(&format!("Experiments run: {}.\n\n", ran.join(", ")));
        let mut summary = self.summary();
        summary.title = "Summary".to_string();
        md.push_str(&summary.to_markdown());
        let notes = self.notes();
        if !notes.is_empty() {
            md.push_str("\n## Notes\n\n");
            for n in notes {
                md.push_str(&format!("- {n}\n"));
            }
        }
        md.push_str("\n## Files\n\n");
        for r in self.results() {
            for a in &r.artifacts {
                md.push_str(&format!("- `{}` ({})\n", a.file, r.experiment));
            }
        }
        md
    }

    /// Writes every file into `dir` (created if needed), each atomically; returns the paths in
    /// writing order, the summary files last.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        check_out_dir(dir)?;
        std::fs::create_dir_all(dir).map_err(|e| StudyError::OutDir {
            path: dir.to_path_buf(),
            reason: e.to_string(),
        })?;
        let mut written = Vec::new();
        for r in self.results() {
            for a in &r.artifacts {
                let path = dir.join(&a.file);
                match &a.content {
                    Content::Csv(t) => report::write_csv(&path, t)?,
                    Content::Svg(s) => report::write_atomic(&path, s.as_bytes())?,
                }
                written.push(path);
            }
        }
        let path = dir.join(SUMMARY_FILES[0]);
        report::write_csv(&path, &self.summary().to_table())?;
        written.push(path);
        let path = dir.join(SUMMARY_FILES[1]);
        report::write_atomic(&path, self.summary_markdown().as_bytes())?;
        written.push(path);
        Ok(written)
    }
}

/// Checks, without creating anything, that `dir` is a directory or can be created.
pub fn check_out_dir(dir: &Path) -> Result<(), StudyError> {
    let bad = |reason: String| StudyError::OutDir {
        path: dir.to_path_buf(),
        reason,
    };
    if dir.as_os_str().is_empty() {
        return Err(bad("the output directory name is empty".into()));
    }
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(bad("it exists and is not a directory".into())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // The nearest existing ancestor must be a directory.
            let mut p = dir.parent();
            while let Some(a) = p {
                if a.as_os_str().is_empty() {
                    return Ok(());
                }
                match std::fs::metadata(a) {
                    Ok(m) if m.is_dir() => return Ok(()),
                    Ok(_) => {
                        return Err(bad(format!("{} is not a directory", a.display())));
                    }
                    Err(_) => p = a.parent(),
                }
            }
            Ok(())
        }
        Err(e) => Err(bad(e.to_string())),
    }
}

/// Shared state of one study run: the model, the settings, and results several experiments
/// need (the E2 plan, the high-gain PD runs), computed once on first use.
pub struct Context<'a> {
    /// The model, as the controllers know it.
    pub model: &'a dyn Model,
    pub config: &'a StudyConfig,
    /// The model with `plant.foot_mass_kg` at the footplate, when that is positive.
    foot: Option<WithFootMass<'a>>,
    show_progress: bool,
    plan: OnceCell<Result<WristArcPlan<'a>, String>>,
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

    /// The E2 plan: the wrist along its arc from `e2.q0_deg` to the folded dead centre in
    /// `e2.duration`; a [`Stop::Skip`] when the model has no such plan.
    pub fn plan(&self) -> Result<&WristArcPlan<'a>, Stop> {
        let model = self.model;
        let e2 = &self.config.e2;
        self.plan
            .get_or_init(|| {
                WristArcPlan::to_folded_dead_centre(model, e2.q0_deg.to_radians(), e2.duration)
                    .map_err(|e| plan_reason(model, &e))
            })
            .as_ref()
            .map_err(|r| Stop::Skip(r.clone()))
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
        let g = &self.config.e4;
        let mut pd = crate::Pd::new(g.kp_high, g.kd_high).map_err(|e| Stop::Fail(e.to_string()))?;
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

/// Computes the requested experiments on `model` without writing anything.
///
/// The configuration is validated first. Experiments run in study order; a skip is recorded
/// and the others continue; a failure stops the run.
pub fn compute(
    model: &dyn Model,
    config: &StudyConfig,
    experiments: &[Experiment],
    show_progress: bool,
) -> Result<Computed, StudyError> {
    config.validate()?;
    let start = Instant::now();
    let ctx = Context::new(model, config, show_progress);
    let mut list = experiments.to_vec();
    list.sort();
    list.dedup();
    let mut outcomes = Vec::new();
    for e in list {
        let result = match e {
            Experiment::E1 => e1_kinematics::run(&ctx),
            Experiment::E2 => e2_trajectory::run(&ctx),
            Experiment::E3 => e3_torque::run(&ctx),
            Experiment::E4 => e4_pd::run(&ctx),
            Experiment::E5 => e5_ctc::run(&ctx),
            Experiment::E6 => e6_stiffness::run(&ctx),
            Experiment::E7 => e7_cycle::run(&ctx),
            Experiment::E8 => e8_force_map::run(&ctx),
        };
        match result {
            Ok(r) => outcomes.push(Outcome::Ran(r)),
            Err(Stop::Skip(reason)) => outcomes.push(Outcome::Skipped {
                experiment: e,
                reason,
            }),
            Err(Stop::Fail(message)) => {
                return Err(StudyError::Failed {
                    experiment: e,
                    message,
                })
            }
        }
    }
    let closed_loop = outcomes.iter().any(|o| {
        matches!(o, Outcome::Ran(r) if matches!(
            r.experiment,
            Experiment::E4 | Experiment::E5 | Experiment::E6 | Experiment::E7
        ))
    });
    let (settings, settings_notes) = if closed_loop {
        ctx.settings()
    } else {
        (Vec::new(), Vec::new())
    };
    let computed = Computed {
        model: model.name(),
        settings,
        settings_notes,
        outcomes,
        elapsed: start.elapsed(),
    };
    if computed.results().next().is_none() {
        return Err(StudyError::NothingRan {
            model: model.name(),
            reasons: computed.skipped(),
        });
    }
    Ok(computed)
}

/// What [`run`] did.
#[derive(Clone, Debug)]
pub struct StudyRun {
    pub computed: Computed,
    /// Every file written, the summary files last.
    pub written: Vec<PathBuf>,
    /// Wall time including writing.
    pub elapsed: Duration,
}

/// The whole study: validates, computes, writes into `out_dir`, prints the notes, the summary
/// table and the wall time to `term`.
pub fn run(
    model: &dyn Model,
    config: &StudyConfig,
    experiments: &[Experiment],
    out_dir: &Path,
    show_progress: bool,
    term: &mut dyn Write,
) -> Result<StudyRun, StudyError> {
    let start = Instant::now();
    config.validate()?;
    check_out_dir(out_dir)?;
    let computed = compute(model, config, experiments, show_progress)?;
    let written = computed.write(out_dir)?;
    let elapsed = start.elapsed();
    let io = |e: std::io::Error| StudyError::OutDir {
        path: PathBuf::from("<terminal>"),
        reason: e.to_string(),
    };
    for n in computed.notes() {
        writeln!(term, "note: {n}").map_err(io)?;
    }
    write!(term, "{}", computed.summary().to_terminal()).map_err(io)?;
    writeln!(
        term,
        "{} files written to {}; wall time {:.2} s",
        written.len(),
        out_dir.display(),
        elapsed.as_secs_f64()
    )
    .map_err(io)?;
    Ok(StudyRun {
        computed,
        written,
        elapsed,
    })
}

// ---------------------------------------------------------------------------------------------
// Helpers shared by the experiments
// ---------------------------------------------------------------------------------------------

/// Sample times `k / rate` from 0 to `duration` inclusive (the last one exactly `duration`).
pub fn sample_times(duration: f64, rate: f64) -> Vec<f64> {
    let n = (duration * rate - 1e-9).ceil().max(0.0) as usize;
    (0..=n).map(|k| (k as f64 / rate).min(duration)).collect()
}

/// Crank angles `k step` (degrees) from 0 to 360 inclusive when 360 is on the grid.
pub fn angle_grid(step_deg: f64) -> Vec<f64> {
    let n = (360.0 / step_deg + 1e-9).floor() as usize;
    (0..=n).map(|k| k as f64 * step_deg).collect()
}

/// `a` in degrees wrapped into [0, 360).
pub fn deg_0_360(a_rad: f64) -> f64 {
    let d = a_rad.to_degrees().rem_euclid(360.0);
    if d >= 360.0 {
        0.0
    } else {
        d
    }
}

/// Largest absolute value (0 for an empty slice).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Root mean square (0 for an empty slice).
pub fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// Largest tracking error `|q_ref - q|` of a log, rad.
pub fn max_error(log: &[LogSample]) -> f64 {
    log.iter().fold(0.0f64, |m, s| m.max(s.error().abs()))
}

/// The `t,q_ref,q,qd,tau` table of a simulation log.
pub fn log_table(log: &[LogSample]) -> Table {
    let mut t = Table::new(&["t", "q_ref", "q", "qd", "tau"]);
    for s in log {
        t.push_nums(&[s.t, s.q_ref, s.q, s.qd, s.tau]);
    }
    t
}

/// `(t, f(sample))` points of a log.
pub fn log_series(log: &[LogSample], f: impl Fn(&LogSample) -> f64) -> Vec<(f64, f64)> {
    log.iter().map(|s| (s.t, f(s))).collect()
}

/// The model's kinematics failed at a crank angle: a failure of the experiment.
fn kin_fail(q: f64, e: impl std::fmt::Display) -> Stop {
    Stop::Fail(format!("at q = {:.4} deg: {e}", q.to_degrees()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn experiment_names() {
        assert_eq!(Experiment::parse("E5").unwrap(), Experiment::E5);
        let e = Experiment::parse("e9").unwrap_err().to_string();
        assert!(
            e.contains("e9") && e.contains("e1") && e.contains("e8"),
            "{e}"
        );
        let all = Experiment::parse_list::<&str>(&[]).unwrap();
        assert_eq!(all, Experiment::ALL.to_vec());
        let l = Experiment::parse_list(&["e5", "e1", "e5"]).unwrap();
        assert_eq!(l, vec![Experiment::E1, Experiment::E5]);
        assert_eq!(Experiment::parse_list(&["all"]).unwrap().len(), 8);
    }

    #[test]
    fn grids() {
        let t = sample_times(1.0, 1000.0);
        assert_eq!(t.len(), 1001);
        assert_eq!(t[1000], 1.0);
        assert_eq!(sample_times(0.0105, 1000.0).last(), Some(&0.0105));
        assert_eq!(angle_grid(1.0).len(), 361);
        assert_eq!(angle_grid(7.0).len(), 52);
        assert_eq!(deg_0_360(-0.5f64.to_radians()), 359.5);
        assert!((rms(&[3.0, -4.0]) - 12.5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn out_dir_checks_create_nothing() {
        let base = std::env::temp_dir().join(format!("study-outdir-{}", std::process::id()));
        let target = base.join("a/b");
        check_out_dir(&target).unwrap();
        assert!(!base.exists());
        let file = std::env::temp_dir().join(format!("study-file-{}", std::process::id()));
        std::fs::write(&file, b"x").unwrap();
        assert!(check_out_dir(&file).is_err());
        assert!(check_out_dir(&file.join("sub")).is_err());
        std::fs::remove_file(&file).unwrap();
    }
}
