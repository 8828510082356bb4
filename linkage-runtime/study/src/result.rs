//! What one experiment produces: its files ([`Artifact`]), summary metrics and notes
//! ([`ExperimentResult`]), or why it stopped ([`Stop`]); [`Outcome`] records either.

use super::Experiment;
use crate::report::{self, Plot, ReportError, Table};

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
    pub(super) fn new(experiment: Experiment) -> Self {
        Self {
            experiment,
            artifacts: Vec::new(),
            metrics: Vec::new(),
            notes: Vec::new(),
        }
    }

    pub(super) fn csv(&mut self, file: &str, table: Table) {
        self.artifacts.push(Artifact {
            file: file.to_string(),
            content: Content::Csv(table),
        });
    }

    pub(super) fn plot(&mut self, file: &str, panels: &[Plot]) -> Result<(), Stop> {
        let svg = report::plot_svg(panels)?;
        self.artifacts.push(Artifact {
            file: file.to_string(),
            content: Content::Svg(svg),
        });
        Ok(())
    }

    pub(super) fn svg(&mut self, file: &str, svg: String) {
        self.artifacts.push(Artifact {
            file: file.to_string(),
            content: Content::Svg(svg),
        });
    }

    pub(super) fn metric(&mut self, name: &str, value: f64, unit: &str, description: &str) {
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
