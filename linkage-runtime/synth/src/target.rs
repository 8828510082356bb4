//! A target path for the footplate: CSV `t,x,y` (s, m), one cycle, `t` strictly increasing, at
//! least [`MIN_ROWS`] rows. Every error names the line it comes from.

use crate::Stride;
use thiserror::Error;

/// The fewest rows a target may have.
pub const MIN_ROWS: usize = 20;

/// Why a target file is refused.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum TargetError {
    /// The first line is not the header `t,x,y`.
    #[error("line 1: the header must be `t,x,y`, found `{0}`")]
    Header(String),
    /// A data line is malformed.
    #[error("line {line}: {reason}")]
    Line { line: usize, reason: String },
    /// Too few rows.
    #[error("{rows} rows: a target needs at least {MIN_ROWS}")]
    TooShort { rows: usize },
}

/// One cycle of a target path.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Times, s, strictly increasing.
    pub t: Vec<f64>,
    /// Points, m.
    pub points: Vec<[f64; 2]>,
}

impl Target {
    /// The period of the cycle, s: `n` samples at uniform spacing, `(t_last - t_first) n /
    /// (n - 1)` (the sample after the last one would start the next cycle).
    pub fn period(&self) -> f64 {
        let n = self.t.len();
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) if n > 1 => (b - a) * n as f64 / (n - 1) as f64,
            _ => f64::NAN,
        }
    }
}

impl From<&Stride> for Target {
    /// The stride's ankle path relative to the hip.
    fn from(stride: &Stride) -> Target {
        Target {
            t: stride.t.clone(),
            points: stride.ankle.clone(),
        }
    }
}

/// Reads a target from the text of a CSV file.
pub fn read_target(text: &str) -> Result<Target, TargetError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    match lines.next() {
        Some((0, h)) if h.split(',').map(str::trim).eq(["t", "x", "y"]) => {}
        Some((_, h)) => return Err(TargetError::Header(h.trim().to_string())),
        None => return Err(TargetError::Header(String::new())),
    }
    let mut target = Target {
        t: Vec::new(),
        points: Vec::new(),
    };
    // The t of the line before, as written there.
    let mut prev_t = "";
    for (i, line) in lines {
        let line_no = i + 1;
        let bad = |reason: String| TargetError::Line {
            line: line_no,
            reason,
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 3 {
            return Err(bad(format!("{} fields, want 3 (t,x,y)", fields.len())));
        }
        let mut v = [0.0; 3];
        for (k, (f, name)) in fields.iter().zip(["t", "x", "y"]).enumerate() {
            v[k] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{name} = `{f}` is not a finite number")))?;
        }
        if target.t.last().is_some_and(|&prev| v[0] <= prev) {
            return Err(bad(format!(
                "t = {} s does not increase (the line before has t = {prev_t} s)",
                fields[0]
            )));
        }
        prev_t = fields[0];
        target.t.push(v[0]);
        target.points.push([v[1], v[2]]);
    }
    if target.t.len() < MIN_ROWS {
        return Err(TargetError::TooShort {
            rows: target.t.len(),
        });
    }
    Ok(target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GaitRecord;

    fn csv(rows: usize) -> String {
        let mut s = String::from("t,x,y\n");
        for k in 0..rows {
            s += &format!("{},{},{}\n", k as f64 * 0.01, 0.1 * k as f64, -0.5);
        }
        s
    }

    #[test]
    fn a_good_file_reads_back_its_numbers() {
        let t = read_target(&csv(25)).unwrap();
        assert_eq!(t.t.len(), 25);
        assert_eq!(t.points[3], [0.30000000000000004, -0.5]);
        assert_eq!(t.t[24], 0.24);
    }

    #[test]
    fn every_bad_file_names_its_line() {
        let err = |text: &str| read_target(text).unwrap_err().to_string();
        assert_eq!(
            err("time,x,y\n"),
            "line 1: the header must be `t,x,y`, found `time,x,y`"
        );
        assert_eq!(err(""), "line 1: the header must be `t,x,y`, found ``");
        assert_eq!(err(&csv(19)), "19 rows: a target needs at least 20");
        let mut s = csv(25);
        s.push_str("0.30,1\n");
        assert_eq!(err(&s), "line 27: 2 fields, want 3 (t,x,y)");
        let mut s = csv(25);
        s.push_str("0.30,1,NaN\n");
        assert_eq!(err(&s), "line 27: y = `NaN` is not a finite number");
        let mut s = csv(25);
        s.push_str("0.24,1,2\n");
        assert_eq!(
            err(&s),
            "line 27: t = 0.24 s does not increase (the line before has t = 0.24 s)"
        );
        // Both times as written, not as parsed and printed back.
        let mut s = csv(25);
        s.push_str(
            "2.50e-1,1,2
0.2_5,1,2
",
        );
        assert_eq!(err(&s), "line 28: t = `0.2_5` is not a finite number");
        let mut s = csv(25);
        s.push_str(
            "2.50e-1,1,2
+0.25,1,2
",
        );
        assert_eq!(
            err(&s),
            "line 28: t = +0.25 s does not increase (the line before has t = 2.50e-1 s)"
        );
        assert_eq!(
            err("t,x,y\n0,abc,1\n"),
            "line 2: x = `abc` is not a finite number"
        );
    }

    #[test]
    fn the_default_stride_is_a_valid_target() {
        let stride = GaitRecord::builtin().first_complete_stride(0.0).unwrap();
        let target = Target::from(&stride);
        let text = std::iter::once("t,x,y".to_string())
            .chain(
                target
                    .t
                    .iter()
                    .zip(&target.points)
                    .map(|(t, p)| format!("{t},{},{}", p[0], p[1])),
            )
            .collect::<Vec<_>>()
            .join("\n");
        assert_eq!(read_target(&text).unwrap(), target);
    }
}
