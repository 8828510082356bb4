//! Assembling the summary: [`Computed`] holds every outcome of a study and gives its metrics,
//! notes, summary table and `summary.md`.

use super::{Experiment, ExperimentResult, Metric, Outcome};
use crate::report::{Summary, Table};
use std::time::Duration;

/// Everything a study computed, not yet written.
#[derive(Clone, Debug)]
pub struct Computed {
    /// The model's name.
    pub model: &'static str,
    /// The settings of the run as `--print-config` writes them for the model (the gains it
    /// derived commented out, with what they were derived from).
    pub config_toml: String,
    /// Rows for the summary that describe the run rather than one experiment (the plant's foot
    /// mass, the encoder), listed first; empty with the default plant and exact feedback.
    pub settings: Vec<Metric>,
    /// Notes that describe the run rather than one experiment.
    pub settings_notes: Vec<String>,
    pub outcomes: Vec<Outcome>,
    /// Wall time of the computation.
    pub elapsed: Duration,
}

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
}
