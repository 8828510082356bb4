//! The study (docs/gait-trainer.md#the-study): experiments E1 to E8 on one model, their
//! tables, plots and a summary.
//!
//! A run has two phases, so that a bad setting or a failing experiment never leaves a partial
//! result behind:
//!
//! 1. [`compute`]: the configuration is validated, then every requested experiment runs in
//!    memory and produces its tables (CSV, SI units, a header row), its plots (rendered to SVG
//!    text) and its summary metrics. Nothing touches the file system.
//! 2. [`Computed::write`]: only when everything has been computed is the output directory
//!    created and each file written atomically ([`crate::report::write_atomic`]: a temporary name,
//!    then a rename), so an interrupted run never leaves a half-written file over a good one. The
//!    summary (`summary.csv`, `summary.md`) and the page `index.html` come last.
//!
//! # Experiments that cannot run on a model
//!
//! E2 to E5 need the wrist-arc plan to the folded dead centre, which only a crank-rocker whose
//! wrist arc reaches that dead centre has (the drag link, a double crank, has no dead centres).
//! Such an experiment is *skipped*: it writes nothing, its reason is printed and recorded in
//! `summary.md` and `index.html`, and the others run. The run succeeds if every requested
//! experiment either ran or was skipped for such a structural reason, and at least one ran; a
//! run where nothing could run is an error ([`StudyError::NothingRan`]). Any other failure (for
//! example a simulation that diverges with extreme gains) stops the run with an error naming the
//! experiment, before any file is written.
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
//!
//! # Layout
//!
//! - `experiment`: the registry of the experiments, [`Experiment`] (names, titles, parsing a
//!   selection).
//! - `run`: the run loop, [`compute`] (validate, run each experiment in order, record skips)
//!   and [`run`] (compute, write, report to the terminal); [`StudyError`].
//! - `context`: [`Context`], the state the experiments share (the model, the plant, the
//!   settings, the E2 plan and the high-gain PD runs computed once), and closed-loop [`Run`]s.
//! - `result`: what one experiment produces ([`ExperimentResult`]: tables, plots, metrics,
//!   notes) and how it stops ([`Stop`]); [`Outcome`].
//! - `summary`: [`Computed`], everything a study computed, and its summary and notes.
//! - `output`: writing the files ([`Computed::write`], [`check_out_dir`]).
//! - `page`: `index.html` ([`Computed::index_html`]), the run's summary, plots and files as one
//!   page to open from disk.
//! - `helpers`: grids, statistics and log tables shared by the experiments.
//! - `written`: a value as the user wrote it ([`written::Written`], [`written::TomlSource`]), for
//!   the errors of the configuration and of the command line.
//! - `gains`: the controllers' gains of a run, set in the configuration or derived from the
//!   model's inertia ([`Gains`]).
//! - `config` and `e1_kinematics` ... `e8_force_map`: the settings and the experiments.
//!
//! [`WithFootMass`]: linkage_sim::WithFootMass
//! [`EncoderFeedback`]: linkage_sim::EncoderFeedback

pub mod config;
pub mod e1_kinematics;
pub mod e2_trajectory;
pub mod e3_torque;
pub mod e4_pd;
pub mod e5_ctc;
pub mod e6_stiffness;
pub mod e7_cycle;
pub mod e8_force_map;
pub mod gains;
pub mod report;
pub mod written;

mod context;
mod experiment;
mod helpers;
mod output;
mod page;
mod result;
mod run;
mod summary;

pub use config::{ConfigError, StudyConfig};
pub use context::{add_run, divergence_notes, with_foot, Context, PdHighRuns, Run};
pub use experiment::Experiment;
pub use gains::{Gains, Inertia, PdGains};
pub use helpers::{
    angle_grid, deg_0_360, log_series, log_table, max_abs, max_error, rms, sample_times, stroke,
};
pub use output::{check_out_dir, SUMMARY_FILES};
pub use page::PAGE_FILE;
pub use result::{Artifact, Content, ExperimentResult, Metric, Outcome, Stop};
pub use run::{compute, run, StudyError, StudyRun};
pub use summary::Computed;

use helpers::kin_fail;
