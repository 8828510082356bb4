//! `index.html`: the run's results as one page to open from disk, next to the files it shows.
//!
//! The page holds the model's name, the experiments requested (with, for each, what it shows
//! and why it was skipped, if it was), the summary table, every plot and the animation (as
//! `<img>` of the SVG files beside it, so the page stays small and the SVGs are the files
//! written), a link to every file, the notes and the configuration as TOML. It is plain
//! XHTML-style HTML (every element closed) with a little inline CSS: no script, nothing fetched
//! from elsewhere. Every string inserted is escaped.

use super::{Computed, Content, Experiment, ExperimentResult, Outcome, SUMMARY_FILES};
use crate::report::format_sig;
use linkage_sim::text::xml_escape as esc;
use std::fmt::Write as _;

/// The page's file name, written after the summary files.
pub const PAGE_FILE: &str = "index.html";

/// The page's style: readable widths, a framed summary table, plots scaled to the page.
const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;\
color:#222;line-height:1.4}h2{border-bottom:1px solid #ccc;margin-top:2em}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}\
td.num{text-align:right;font-family:monospace}img{max-width:100%;height:auto;display:block;\
margin:1em 0;border:1px solid #eee}.purpose{font-style:italic}.skipped{color:#a33}\
pre{background:#f6f6f6;padding:1em;overflow-x:auto}";

/// What an experiment shows, in one sentence for a mechanical or control engineer.
fn purpose(e: Experiment) -> &'static str {
    match e {
        Experiment::E1 => {
            "Where every joint goes over one crank turn: the footplate (gait) path, the dead \
             centres, the transmission angle (how well the coupler drives the rocker) and the \
             crank angles that put the wrist at a given point."
        }
        Experiment::E2 => {
            "A rest-to-rest motion of the wrist along its arc into the folded dead centre, \
             turned into crank angle, rate and acceleration by inverse kinematics: the \
             reference that E3 to E5 follow."
        }
        Experiment::E3 => {
            "The motor torque that planned motion needs (inverse dynamics), without and with \
             the footplate load, split into inertia, velocity, gravity and load terms."
        }
        Experiment::E4 => {
            "How well a PD loop on the crank angle alone (no model) tracks the plan: low gains \
             lag behind it, high gains follow it, also with the load."
        }
        Experiment::E5 => {
            "How well computed-torque control (the model cancels the dynamics, PD on the rest) \
             tracks the plan: near exact with a perfect model, worse with a load or a foot \
             mass it does not know."
        }
        Experiment::E6 => {
            "How far the footplate yields under a steady push while each controller (high-gain \
             PD, computed torque, task-space impedance) holds the crank: the stiffness the \
             patient feels."
        }
        Experiment::E7 => {
            "Motor sizing for walking: torque and power over one gait cycle at constant crank \
             speed through both dead centres (peak and RMS), and a closed-loop PD check over \
             several turns."
        }
        Experiment::E8 => {
            "The crank torque each newton of footplate force costs, over the turn (the \
             transposed Jacobian): where the linkage gives mechanical advantage and where not."
        }
    }
}

impl Computed {
    /// `index.html`: the summary, every plot and file of the run, the skipped experiments with
    /// their reasons, the notes and the configuration.
    pub fn index_html(&self) -> String {
        let model = esc(self.model);
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\" />\n\
             <title>Study of {model}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
             <h1>Study of {model}</h1>\n"
        );
        h.push_str("<p>Experiments requested:</p>\n<ul>\n");
        for o in &self.outcomes {
            let (e, status) = match o {
                Outcome::Ran(r) => (r.experiment, ""),
                Outcome::Skipped { experiment, .. } => {
                    (*experiment, " <span class=\"skipped\">(skipped)</span>")
                }
            };
            let _ = writeln!(
                h,
                "<li><a href=\"#{}\">{e} {}</a>{status}</li>",
                e.id(),
                esc(e.title())
            );
        }
        h.push_str("</ul>\n");
        self.summary_section(&mut h);
        for o in &self.outcomes {
            match o {
                Outcome::Ran(r) => experiment_section(&mut h, r),
                Outcome::Skipped { experiment, reason } => {
                    heading(&mut h, *experiment);
                    let _ = writeln!(h, "<p class=\"skipped\">Skipped: {}</p>", esc(reason));
                }
            }
        }
        let _ = write!(
            h,
            "<h2 id=\"config\">Configuration</h2>\n<p>The settings of this run, as TOML: saved \
             to a file, they run it again with <code>linkage study --config FILE</code>.</p>\n\
             <pre>{}</pre>\n</body>\n</html>\n",
            esc(&self.config_toml)
        );
        h
    }

    /// The summary table, the run's settings notes and the summary files.
    fn summary_section(&self, h: &mut String) {
        h.push_str(
            "<h2 id=\"summary\">Summary</h2>\n<table>\n<tr><th>metric</th><th>value</th>\
             <th>unit</th><th>description</th></tr>\n",
        );
        for r in &self.summary().rows {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>",
                esc(&r.metric),
                esc(&format_sig(r.value, 4)),
                esc(&r.unit),
                esc(&r.description)
            );
        }
        h.push_str("</table>\n");
        notes(h, &self.settings_notes);
        files(h, SUMMARY_FILES.into_iter());
    }
}

/// An experiment's heading, with its purpose.
fn heading(h: &mut String, e: Experiment) {
    let _ = writeln!(
        h,
        "<h2 id=\"{}\">{e} {}</h2>\n<p class=\"purpose\">{}</p>",
        e.id(),
        esc(e.title()),
        esc(purpose(e))
    );
}

/// One experiment that ran: its notes, its plots, links to all its files.
fn experiment_section(h: &mut String, r: &ExperimentResult) {
    heading(h, r.experiment);
    notes(h, &r.notes);
    for a in &r.artifacts {
        if let Content::Svg(_) = a.content {
            let f = esc(&a.file);
            let _ = writeln!(h, "<a href=\"{f}\"><img src=\"{f}\" alt=\"{f}\" /></a>");
        }
    }
    files(h, r.artifacts.iter().map(|a| a.file.as_str()));
}

/// A list of notes, if any.
fn notes(h: &mut String, notes: &[String]) {
    if notes.is_empty() {
        return;
    }
    h.push_str("<ul>\n");
    for n in notes {
        let _ = writeln!(h, "<li>{}</li>", esc(n));
    }
    h.push_str("</ul>\n");
}

/// One line of links to files beside the page.
fn files<'a>(h: &mut String, names: impl Iterator<Item = &'a str>) {
    let links: Vec<String> = names
        .map(|f| {
            let f = esc(f);
            format!("<a href=\"{f}\">{f}</a>")
        })
        .collect();
    let _ = writeln!(h, "<p>Files: {}</p>", links.join(", "));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Table;
    use crate::{Artifact, Metric, StudyConfig};
    use std::time::Duration;

    /// Every string the page takes from the run (model name, skip reason, note, metric, unit,
    /// description, file name) appears escaped, never as markup.
    #[test]
    fn every_inserted_string_is_escaped() {
        let hostile = |what: &str| format!("<b id=\"{what}\">{what} & co</b>");
        let mut r = ExperimentResult::new(Experiment::E8);
        r.notes.push(hostile("note"));
        r.metrics.push(Metric {
            name: hostile("metric"),
            value: 1.5,
            unit: hostile("unit"),
            description: hostile("description"),
        });
        for file in [hostile("csv"), hostile("svg")] {
            let content = if file.contains("csv") {
                Content::Csv(Table::new(&["a"]))
            } else {
                Content::Svg("<svg></svg>".into())
            };
            r.artifacts.push(Artifact { file, content });
        }
        let model: &'static str = Box::leak(hostile("model").into_boxed_str());
        let computed = Computed {
            model,
            config_toml: StudyConfig::default().to_toml(None),
            settings: Vec::new(),
            settings_notes: vec![hostile("setting")],
            outcomes: vec![
                Outcome::Skipped {
                    experiment: Experiment::E2,
                    reason: hostile("reason"),
                },
                Outcome::Ran(r),
            ],
            elapsed: Duration::ZERO,
        };
        let page = computed.index_html();
        for what in [
            "model",
            "reason",
            "note",
            "metric",
            "unit",
            "description",
            "csv",
            "svg",
            "setting",
        ] {
            assert!(!page.contains(&hostile(what)), "{what} not escaped");
            assert!(page.contains(&esc(&hostile(what))), "{what} missing");
        }
        assert!(!page.contains("<b "), "{page}");
    }
}
