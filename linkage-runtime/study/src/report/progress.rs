//! A percent line for long runs.

use std::io::Write;

/// Prints `label: 35% (350/1000)` lines to its output, at most one per 5 % step of progress.
pub struct Progress {
    label: String,
    total: usize,
    out: Box<dyn Write>,
    /// The last 5 % step printed (0..=20), `None` before the first line.
    last_step: Option<usize>,
}

impl Progress {
    /// Steps of progress between lines: 5 %.
    const STEP_PERCENT: usize = 5;

    /// A progress indicator for `total` units of work writing to `out`.
    pub fn new(label: &str, total: usize, out: Box<dyn Write>) -> Progress {
        Progress {
            label: label.to_string(),
            total,
            out,
            last_step: None,
        }
    }

    /// A progress indicator on standard error.
    pub fn stderr(label: &str, total: usize) -> Progress {
        Progress::new(label, total, Box::new(std::io::stderr()))
    }

    /// One that prints nothing (tests).
    pub fn hidden() -> Progress {
        Progress::new("", 0, Box::new(std::io::sink()))
    }

    /// Reports that `done` units are complete; prints a line when this reaches a new 5 % step
    /// (values above `total` count as `total`; a total of zero is complete at once).
    pub fn tick(&mut self, done: usize) {
        let done = done.min(self.total);
        let percent = (done * 100).checked_div(self.total).unwrap_or(100);
        let step = percent / Self::STEP_PERCENT;
        if self.last_step.is_some_and(|s| step <= s) {
            return;
        }
        self.last_step = Some(step);
        // Progress output is best effort: a closed stderr must not stop the run.
        let _ = writeln!(
            self.out,
            "{}: {:3}% ({done}/{})",
            self.label,
            step * Self::STEP_PERCENT,
            self.total
        );
        let _ = self.out.flush();
    }

    /// Prints the 100 % line if it has not been printed.
    pub fn finish(&mut self) {
        self.tick(self.total);
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Progress")
            .field("label", &self.label)
            .field("total", &self.total)
            .field("last_step", &self.last_step)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);
    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn prints_at_most_every_five_percent() {
        let buf = Shared::default();
        let mut p = Progress::new("E4 simulation", 1000, Box::new(buf.clone()));
        for i in 0..=1000 {
            p.tick(i);
        }
        p.finish();
        let text = String::from_utf8(buf.0.lock().unwrap().clone()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 21, "{text}");
        assert_eq!(lines[0], "E4 simulation:   0% (0/1000)");
        assert_eq!(lines[1], "E4 simulation:   5% (50/1000)");
        assert_eq!(lines[20], "E4 simulation: 100% (1000/1000)");
    }

    #[test]
    fn zero_total_and_hidden() {
        let buf = Shared::default();
        let mut p = Progress::new("x", 0, Box::new(buf.clone()));
        p.tick(0);
        p.tick(5);
        p.finish();
        assert_eq!(
            String::from_utf8(buf.0.lock().unwrap().clone()).unwrap(),
            "x: 100% (0/0)\n"
        );
        let mut h = Progress::hidden();
        h.tick(3);
        h.finish();
    }
}
