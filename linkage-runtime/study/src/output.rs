//! Writing the results: every file of a [`Computed`] study, each atomically, and the checks
//! on the output directory that create nothing.

use super::{Computed, Content, StudyError, PAGE_FILE};
use crate::report;
use std::path::{Path, PathBuf};

/// The files the summary adds to the experiments' own.
pub const SUMMARY_FILES: [&str; 2] = ["summary.csv", "summary.md"];

impl Computed {
    /// Writes every file into `dir` (created if needed), each atomically; returns the paths in
    /// writing order, the summary files and then the page last.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        check_out_dir(dir)?;
        std::fs::create_dir_all(dir).map_err(|e| StudyError::OutDir {
            path: dir.to_path_buf(),
            reason: e.to_string(),
        })?;
        let mut written = Vec::new();
        for r in self.results() {
            for a in &r.artifacts {
                let path = dir.join(&a.file);
                match &a.content {
                    Content::Csv(t) => report::write_csv(&path, t)?,
                    Content::Svg(s) => report::write_atomic(&path, s.as_bytes())?,
                }
                written.push(path);
            }
        }
        let path = dir.join(SUMMARY_FILES[0]);
        report::write_csv(&path, &self.summary().to_table())?;
        written.push(path);
        let path = dir.join(SUMMARY_FILES[1]);
        report::write_atomic(&path, self.summary_markdown().as_bytes())?;
        written.push(path);
        let path = dir.join(PAGE_FILE);
        report::write_atomic(&path, self.index_html().as_bytes())?;
        written.push(path);
        Ok(written)
    }
}

/// Checks, without creating anything, that `dir` is a directory or can be created.
pub fn check_out_dir(dir: &Path) -> Result<(), StudyError> {
    let bad = |reason: String| StudyError::OutDir {
        path: dir.to_path_buf(),
        reason,
    };
    if dir.as_os_str().is_empty() {
        return Err(bad("the output directory name is empty".into()));
    }
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(bad("it exists and is not a directory".into())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // The nearest existing ancestor must be a directory.
            let mut p = dir.parent();
            while let Some(a) = p {
                if a.as_os_str().is_empty() {
                    return Ok(());
                }
                match std::fs::metadata(a) {
                    Ok(m) if m.is_dir() => return Ok(()),
                    Ok(_) => {
                        return Err(bad(format!("{} is not a directory", a.display())));
                    }
                    Err(_) => p = a.parent(),
                }
            }
            Ok(())
        }
        Err(e) => Err(bad(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_dir_checks_create_nothing() {
        let base = std::env::temp_dir().join(format!("study-outdir-{}", std::process::id()));
        let target = base.join("a/b");
        check_out_dir(&target).unwrap();
        assert!(!base.exists());
        let file = std::env::temp_dir().join(format!("study-file-{}", std::process::id()));
        std::fs::write(&file, b"x").unwrap();
        assert!(check_out_dir(&file).is_err());
        assert!(check_out_dir(&file.join("sub")).is_err());
        std::fs::remove_file(&file).unwrap();
    }
}
