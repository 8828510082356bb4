//! `linkage ik`: both crank angles that put the wrist at a point.

use super::{parse_finite, CliError, Written};
use linkage_sim::{Model, Side};
use std::io::Write;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Wrist x, metres.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_finite)]
    pub x: Written<f64>,
    /// Wrist y, metres.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_finite)]
    pub y: Written<f64>,
}

/// Writes `left,<q_deg>` and `right,<q_deg>` (crank angle in degrees, (-180, 180]);
/// `model_name` is the `--model` argument as typed.
pub fn run(
    model: &dyn Model,
    model_name: &str,
    args: &Args,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let mut solutions = model
        .wrist_ik([args.x.get(), args.y.get()])
        .ok_or_else(|| {
            CliError::Usage(format!(
                "--model {model_name}: {} has no wrist inverse kinematics (no dyad joins its crank tip and a ground point)",
                model.name()
            ))
        })?
        .map_err(|e| CliError::Failed(format!("at ({}, {}) m: {e}", args.x, args.y)))?;
    solutions.sort_by_key(|s| match s.branch {
        Side::Left => 0,
        Side::Right => 1,
    });
    for s in solutions {
        let branch = match s.branch {
            Side::Left => "left",
            Side::Right => "right",
        };
        write!(out, "{branch},")?;
        super::table::write_number(out, s.q.to_degrees())?;
        writeln!(out)?;
    }
    Ok(())
}
