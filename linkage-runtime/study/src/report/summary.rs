//! The study's summary: named scalar results with units.

use super::{Cell, Table};

/// One summary entry.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    pub metric: String,
    pub value: f64,
    pub unit: String,
    pub description: String,
    /// A count, shown without decimals ([`Summary::add_count`]).
    pub count: bool,
}

impl SummaryRow {
    /// The value as the tables show it: a count as an integer, else 4 significant digits.
    pub fn shown(&self) -> String {
        if self.count {
            format!("{:.0}", self.value)
        } else {
            format_sig(self.value, 4)
        }
    }
}

/// Named scalar results (peak and RMS torque, tracking errors, stiffness...).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    pub title: String,
    pub rows: Vec<SummaryRow>,
}

/// `v` with `sig` significant digits (at least 1): plain notation for magnitudes from 1e-3 to
/// below 1e4 (`12.35`, `0.001235`, `-1000`), scientific otherwise (`1.235e4`, `5.000e-7`);
/// `0`, `NaN`, `inf`, `-inf` as such.
pub fn format_sig(v: f64, sig: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let sig = sig.max(1);
    // Scientific formatting rounds first, so the exponent is that of the rounded value.
    let sci = format!("{:.*e}", sig - 1, v);
    let exp: i32 = sci
        .rsplit('e')
        .next()
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    if (-3..4).contains(&exp) {
        let decimals = (sig as i32 - 1 - exp).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        sci
    }
}

impl Summary {
    /// An empty summary.
    pub fn new(title: &str) -> Summary {
        Summary {
            title: title.to_string(),
            rows: Vec::new(),
        }
    }

    /// Adds an entry (a metric added twice appears twice; [`Summary::get`] finds the first).
    pub fn add(&mut self, metric: &str, value: f64, unit: &str, description: &str) {
        self.rows.push(SummaryRow {
            metric: metric.to_string(),
            value,
            unit: unit.to_string(),
            description: description.to_string(),
            count: false,
        });
    }

    /// Adds a count (evaluations, samples, a seed), shown as an integer.
    pub fn add_count(&mut self, metric: &str, count: u64, unit: &str, description: &str) {
        self.add(metric, count as f64, unit, description);
        if let Some(row) = self.rows.last_mut() {
            row.count = true;
        }
    }

    /// The value of the first entry called `metric`.
    pub fn get(&self, metric: &str) -> Option<f64> {
        self.rows
            .iter()
            .find(|r| r.metric == metric)
            .map(|r| r.value)
    }

    /// A table with the columns `metric,value,unit` (full-precision values), for CSV.
    pub fn to_table(&self) -> Table {
        let mut t = Table::new(&["metric", "value", "unit"]);
        for r in &self.rows {
            t.push(vec![
                Cell::from(r.metric.as_str()),
                Cell::Num(r.value),
                Cell::from(r.unit.as_str()),
            ]);
        }
        t
    }

    /// A markdown section: the title as a heading, then a table of metric, value (4
    /// significant digits, a count as an integer), unit and description.
    pub fn to_markdown(&self) -> String {
        let esc = |s: &str| s.replace('|', "\\|");
        let mut out = format!("## {}\n\n", self.title);
        out.push_str("| metric | value | unit | description |\n|---|---:|---|---|\n");
        for r in &self.rows {
            out.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                esc(&r.metric),
                r.shown(),
                esc(&r.unit),
                esc(&r.description)
            ));
        }
        out
    }

    /// A plain-text table framed with `+`, `-` and `|`, every line the same width (in
    /// characters), values right-aligned with 4 significant digits (a count as an integer).
    pub fn to_terminal(&self) -> String {
        let cells: Vec<[String; 4]> = self
            .rows
            .iter()
            .map(|r| {
                [
                    r.metric.clone(),
                    r.shown(),
                    r.unit.clone(),
                    r.description.clone(),
                ]
            })
            .collect();
        let head = ["metric", "value", "unit", "description"];
        let len = |s: &str| s.chars().count();
        let mut w = head.map(len);
        for row in &cells {
            for (wi, c) in w.iter_mut().zip(row) {
                *wi = (*wi).max(len(c));
            }
        }
        // Inner width of the framed area: the cells plus " | " separators.
        let inner = |w: &[usize; 4]| w.iter().sum::<usize>() + 3 * 3;
        let title = self.title.as_str();
        if len(title) > inner(&w) {
            w[3] += len(title) - inner(&w);
        }
        let total = inner(&w);
        let rule = format!(
            "+{}+\n",
            w.iter()
                .map(|&n| "-".repeat(n + 2))
                .collect::<Vec<_>>()
                .join("+")
        );
        let pad = |s: &str, n: usize, right: bool| {
            let fill = " ".repeat(n - len(s));
            if right {
                format!("{fill}{s}")
            } else {
                format!("{s}{fill}")
            }
        };
        let line = |row: [&str; 4]| {
            format!(
                "| {} | {} | {} | {} |\n",
                pad(row[0], w[0], false),
                pad(row[1], w[1], true),
                pad(row[2], w[2], false),
                pad(row[3], w[3], false)
            )
        };
        let mut out = format!("+{}+\n", "-".repeat(total + 2));
        out.push_str(&format!("| {} |\n", pad(title, total, false)));
        out.push_str(&rule);
        out.push_str(&line(head));
        out.push_str(&rule);
        for row in &cells {
            out.push_str(&line([&row[0], &row[1], &row[2], &row[3]]));
        }
        out.push_str(&rule);
        out
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.to_terminal())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Summary {
        let mut s = Summary::new("GaitTrainer study summary");
        s.add(
            "E3 peak torque",
            23.456_789,
            "N m",
            "unloaded, along the E2 plan",
        );
        s.add(
            "E3 peak torque, loaded",
            -61.000_4,
            "N m",
            "300 N down on the footplate",
        );
        s.add(
            "E4 RMS error, low gains",
            0.000_123_456,
            "rad",
            "Kp = 100, Kd = 2",
        );
        s.add(
            "E6 stiffness, PD",
            12_345_678.0,
            "N/m",
            "footplate yield under 50 N",
        );
        s.add("E7 peak power", f64::NAN, "W", "not computed");
        s.add("ratio", 9.99996, "-", "rounding edge, unit in µ");
        s
    }

    #[test]
    fn format_sig_cases() {
        assert_eq!(format_sig(23.456789, 4), "23.46");
        assert_eq!(format_sig(-61.0004, 4), "-61.00");
        assert_eq!(format_sig(0.00123456, 4), "0.001235");
        assert_eq!(format_sig(0.000123456, 4), "1.235e-4");
        assert_eq!(format_sig(12_345_678.0, 4), "1.235e7");
        assert_eq!(format_sig(9.99996, 4), "10.00");
        assert_eq!(format_sig(1234.4, 4), "1234");
        assert_eq!(format_sig(9999.7, 4), "1.000e4");
        assert_eq!(format_sig(0.0, 4), "0");
        assert_eq!(format_sig(f64::NAN, 4), "NaN");
        assert_eq!(format_sig(f64::NEG_INFINITY, 4), "-inf");
    }

    #[test]
    fn get_and_table_columns() {
        let s = sample();
        assert_eq!(s.get("E3 peak torque"), Some(23.456_789));
        assert_eq!(s.get("missing"), None);
        let t = s.to_table();
        assert_eq!(t.columns, vec!["metric", "value", "unit"]);
        assert_eq!(t.len(), s.rows.len());
        assert_eq!(t.rows[1][0], Cell::from("E3 peak torque, loaded"));
        assert_eq!(t.rows[1][1], Cell::Num(-61.000_4));
        assert_eq!(t.rows[1][2], Cell::from("N m"));
    }

    #[test]
    fn terminal_lines_are_aligned() {
        let s = sample();
        let text = s.to_terminal();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 6 + s.rows.len());
        let width = lines[0].chars().count();
        for l in &lines {
            assert_eq!(l.chars().count(), width, "{l:?}\n{text}");
        }
        assert!(text.contains("GaitTrainer study summary"));
        assert!(
            text.contains("|   23.46 |") || text.contains(" 23.46 |"),
            "{text}"
        );
        // The value column is right-aligned: every value cell ends at the same column.
        let bar = lines[5]
            .char_indices()
            .filter(|(_, c)| *c == '|')
            .nth(2)
            .unwrap()
            .0;
        for l in &lines[5..lines.len() - 1] {
            assert_eq!(
                l.char_indices()
                    .filter(|(_, c)| *c == '|')
                    .nth(2)
                    .unwrap()
                    .0,
                bar
            );
        }
        // A long title widens the table instead of breaking the frame.
        let mut long = Summary::new(&"very long title ".repeat(12));
        long.add("x", 1.0, "m", "");
        let text = long.to_terminal();
        let w0 = text.lines().next().unwrap().chars().count();
        assert!(text.lines().all(|l| l.chars().count() == w0), "{text}");
    }

    #[test]
    fn markdown_has_heading_and_rows() {
        let md = sample().to_markdown();
        assert!(md.starts_with("## GaitTrainer study summary\n"));
        assert!(md.contains("| metric | value | unit | description |"));
        assert!(md.contains("| E4 RMS error, low gains | 1.235e-4 | rad | Kp = 100, Kd = 2 |"));
        assert_eq!(md.lines().filter(|l| l.starts_with('|')).count(), 2 + 6);
    }
}
