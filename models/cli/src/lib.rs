//! The `linkage` command-line program: argument parsing and the subcommands, over the models
//! of the models file ([`registry`]).
//!
//! Each subcommand lives in its own module with an `Args` struct (clap derive) and a
//! `run(model, &args, out)` function that writes to `out`; [`Command`] lists them. To add a
//! subcommand (e.g. `study`), add a module, a variant to [`Command`] and an arm to [`run`].
//!
//! Every error names the argument and shows its value as typed (numbers are parsed into
//! [`Written`] values, which keep the text), never a parsed number printed back.

pub mod export;
pub mod ik;
pub mod list;
pub mod registry;
pub mod simulate;
pub mod source;
pub mod study;
pub mod synthesize;
pub mod table;

use clap::{Parser, Subcommand};
use linkage_sim::Model;
pub use linkage_study::written::Written;
pub use registry::{all, by_name, cli_name};
use std::io::{self, Write};
use std::path::Path;
use std::process::ExitCode;

/// The model used when `--model` is not given.
pub const DEFAULT_MODEL: &str = "gait-trainer";

/// Kinematics and dynamics of the planar linkages of the models file.
#[derive(Debug, Parser)]
#[command(name = "linkage", version, arg_required_else_help = true)]
pub struct Cli {
    /// The model to use (see `linkage models`).
    #[arg(long, global = true, value_name = "NAME", default_value = DEFAULT_MODEL,
          value_parser = parse_model_name)]
    pub model: String,

    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The study: experiments E1-E8 (kinematics, planned motion, torque, PD and computed-torque
    /// control, stiffness, gait cycles, force-to-torque map), results under --out.
    Study(study::Args),
    /// Pose, DH angles and dynamics terms over a range of crank angles, as CSV (a model without
    /// a four-bar view: every point instead of the DH angles).
    Table(table::Args),
    /// Both crank angles that put the wrist at a given point.
    Ik(ik::Args),
    /// List the models.
    Models,
    /// Print the generated code of the model and its operation counts.
    Source,
    /// Integrate the model from a given state under a constant input torque (default 0: a free
    /// swing); CSV t,q,qd (s, rad, rad/s).
    Simulate(simulate::Args),
    /// Write the model in another program's format.
    Export(export::Args),
    /// Find the four-bar whose footplate follows a target path (default: a real stride) with
    /// the motor torque it needs; the design, its path, torque, Pareto front, summary and
    /// plots under --out. `--model` is the baseline it is compared with.
    Synthesize(synthesize::Args),
}

/// The options of the subcommands that run a long job from settings (`study`, `synthesize`).
#[derive(Debug, Default, clap::Args)]
pub struct JobArgs {
    /// TOML file overriding any default setting (see --print-config for every key).
    #[arg(long, value_name = "FILE")]
    pub config: Option<std::path::PathBuf>,
    /// Print the effective settings as TOML and exit without running anything.
    #[arg(long)]
    pub print_config: bool,
    /// No progress lines on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A failure of a subcommand.
#[derive(Debug)]
pub enum CliError {
    /// Bad arguments (exit code 2, like clap's own errors).
    Usage(String),
    /// The computation has no answer, e.g. the loop cannot close (exit code 1).
    Failed(String),
    /// Writing the output failed.
    Io(io::Error),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Failed(_) | CliError::Io(_) => 1,
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CliError::Usage(m) | CliError::Failed(m) => f.write_str(m),
            CliError::Io(e) => write!(f, "cannot write the output: {e}"),
        }
    }
}

impl std::error::Error for CliError {}

impl From<io::Error> for CliError {
    fn from(e: io::Error) -> Self {
        CliError::Io(e)
    }
}

/// The kebab-case names of every model, comma separated.
pub fn known_models() -> String {
    crate::all()
        .iter()
        .map(|m| crate::cli_name(m.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// clap value parser for `--model`: accepts a name [`crate::by_name`] knows.
pub fn parse_model_name(name: &str) -> Result<String, String> {
    match crate::by_name(name) {
        Some(_) => Ok(name.to_string()),
        None => Err(format!(
            "unknown model `{name}`; known models: {}",
            known_models()
        )),
    }
}

/// clap value parser for a finite `f64` (rejects NaN and infinities), kept as typed so that a
/// later error can show it so ([`Written`]).
pub fn parse_finite(s: &str) -> Result<Written<f64>, String> {
    Written::parse(s, |s| {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("`{s}` is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("`{s}` is not a finite number"))
        }
    })
}

/// Runs the parsed command line, writing the result to `out`.
pub fn run(cli: &Cli, out: &mut dyn Write) -> Result<(), CliError> {
    let model = crate::by_name(&cli.model).ok_or_else(|| {
        CliError::Usage(format!(
            "unknown model `{}`; known models: {}",
            cli.model,
            known_models()
        ))
    })?;
    let model: &dyn Model = model.as_ref();
    match &cli.command {
        Command::Table(args) => table::run(model, &cli.model, args, out),
        Command::Ik(args) => ik::run(model, &cli.model, args, out),
        Command::Models => list::run(out),
        Command::Source => source::run(model, out),
        Command::Study(args) => study::run(model, args, out),
        Command::Simulate(args) => simulate::run(model, args, out),
        Command::Export(args) => export::run(model, args, out),
        Command::Synthesize(args) => synthesize::run(model, &cli.model, args, out),
    }
}

/// Writes `bytes` to `path` atomically (temporary file, then rename), or to `out` without a path.
pub fn write_output(
    path: Option<&Path>,
    bytes: &[u8],
    out: &mut dyn Write,
) -> Result<(), CliError> {
    match path {
        Some(p) => linkage_study::report::write_atomic(p, bytes)
            .map_err(|e| CliError::Failed(e.to_string())),
        None => Ok(out.write_all(bytes)?),
    }
}

/// The program: parses `std::env::args`, runs, reports errors on stderr.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let result = run(&cli, &mut out).and_then(|()| out.flush().map_err(CliError::from));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // `linkage table | head`: the reader went away, nothing more to say.
        Err(CliError::Io(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            drop(out);
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cli_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
