//! The run loop: [`compute`] runs the requested experiments in study order in memory, [`run`]
//! also writes the files and reports to the terminal.

use super::{
    check_out_dir, e1_kinematics, e2_trajectory, e3_torque, e4_pd, e5_ctc, e6_stiffness, e7_cycle,
    e8_force_map, Computed, ConfigError, Context, Experiment, Outcome, Stop, StudyConfig,
};
use crate::report::ReportError;
use linkage_sim::{Input, Model};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use thiserror::Error;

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
            // Every experiment after E1 turns, plans or sweeps a crank.
            _ if e != Experiment::E1 && model.input() == Input::Prismatic => Err(Stop::Skip(
                format!(
                    "it plans, turns or sweeps a crank, and {} is driven by a linear input (q in m)",
                    model.name()
                ),
            )),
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
        config_toml: config.to_toml(Some(model)),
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
