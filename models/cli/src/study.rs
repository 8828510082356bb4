//! `linkage study`: experiments E1-E8 (docs/gait-trainer.md#the-study) on the model, every
//! result written under `--out` (see [`linkage_study`]).
//!
//! Exit codes: 0 when every requested experiment ran or was skipped because the model cannot do
//! it (noted in the terminal and in `summary.md`) and at least one ran; 2 for bad arguments or
//! settings (unknown experiment or model, a missing, malformed or out-of-range `--config`); 1
//! when an experiment fails, none can run on the model, or the results cannot be written. On
//! any error no file is written. `summary.csv`, `summary.md` and `index.html` (the results as a
//! page) cover the experiments of the run.

use super::{CliError, JobArgs};
use linkage_sim::Model;
use linkage_study::{self as study, ConfigError, Experiment, StudyConfig, StudyError};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Experiments to run: e1 ... e8 or all (default: all).
    #[arg(value_name = "EXPERIMENT")]
    pub experiments: Vec<String>,
    /// Output directory (created if needed; files are replaced atomically).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub job: JobArgs,
}

fn cli_error(e: StudyError) -> CliError {
    match e {
        StudyError::UnknownExperiment(_) | StudyError::Config(_) => CliError::Usage(e.to_string()),
        other => CliError::Failed(other.to_string()),
    }
}

/// Validates the experiment names and the configuration (nothing is written if either is bad),
/// then runs the study and prints its summary.
pub fn run(model: &dyn Model, args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let experiments = Experiment::parse_list(&args.experiments).map_err(cli_error)?;
    let config = match &args.job.config {
        Some(path) => StudyConfig::from_file(path).map_err(|e| match e {
            // The reading and parsing errors name the file; a bad value is named here.
            ConfigError::Invalid { .. } => {
                CliError::Usage(format!("--config {}: {e}", path.display()))
            }
            e => cli_error(e.into()),
        })?,
        None => StudyConfig::default(),
    };
    if args.job.print_config {
        out.write_all(config.to_toml(Some(model)).as_bytes())?;
        return Ok(());
    }
    study::run(
        model,
        &config,
        &experiments,
        &args.out,
        !args.job.quiet,
        out,
    )
    .map_err(cli_error)?;
    Ok(())
}
