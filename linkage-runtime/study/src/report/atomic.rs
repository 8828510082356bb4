//! Atomic file replacement.

use super::ReportError;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporary files of concurrent writes within one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` so that `path` is, at every moment, either its old content or the
/// complete new content: the bytes go to a temporary file next to `path`
/// (`.<name>.tmp-<pid>-<n>`, same directory so the rename cannot cross file systems), which is
/// then renamed over `path`. On failure the temporary file is removed. (No fsync: this protects
/// against an interrupted run, not against a power cut.)
///
/// # Errors
/// [`ReportError::Io`] naming `path` when the temporary file cannot be created or written (for
/// example the directory does not exist or is read-only) or the rename fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let io_err = |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path names no file",
        ))
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    let tmp = dir.join(tmp_name);

    let result = std::fs::File::create_new(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.flush()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(e));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A fresh, empty directory under the system temp dir, removed on drop.
    pub(crate) struct TempDir(pub PathBuf);

    impl TempDir {
        pub(crate) fn new(tag: &str) -> TempDir {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let p = std::env::temp_dir()
                .join(format!("linkage-report-{tag}-{}-{n}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
        pub(crate) fn entries(&self) -> Vec<String> {
            let mut v: Vec<String> = std::fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    #[test]
    fn replaces_content_and_leaves_no_temp_files() {
        let dir = TempDir::new("atomic");
        let target = dir.0.join("data.csv");
        write_atomic(&target, b"first version, long content\n").unwrap();
        assert_eq!(
            std::fs::read(&target).unwrap(),
            b"first version, long content\n"
        );
        write_atomic(&target, b"second\n").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"second\n");
        assert_eq!(dir.entries(), vec!["data.csv".to_string()]);
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_path() {
        let dir = TempDir::new("atomic-missing");
        let target = dir.0.join("no-such-dir").join("out.svg");
        let err = write_atomic(&target, b"x").unwrap_err();
        match &err {
            ReportError::Io { path, .. } => assert_eq!(path, &target),
            other => panic!("unexpected error {other:?}"),
        }
        assert!(err.to_string().contains(&target.display().to_string()));
        assert!(dir.entries().is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn failed_write_keeps_the_old_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = TempDir::new("atomic-ro");
        let target = dir.0.join("good.csv");
        write_atomic(&target, b"good\n").unwrap();
        std::fs::set_permissions(&dir.0, std::fs::Permissions::from_mode(0o555)).unwrap();
        let probe = dir.0.join("probe");
        let writable = std::fs::File::create(&probe).is_ok(); // true when running as root
        let _ = std::fs::remove_file(&probe);
        let result = write_atomic(&target, b"bad, half written");
        std::fs::set_permissions(&dir.0, std::fs::Permissions::from_mode(0o755)).unwrap();
        if !writable {
            let err = result.unwrap_err();
            assert!(err.to_string().contains("good.csv"), "{err}");
            assert_eq!(std::fs::read(&target).unwrap(), b"good\n");
        }
        assert_eq!(dir.entries(), vec!["good.csv".to_string()]);
    }

    #[test]
    fn a_directory_as_target_is_an_error_and_cleans_up() {
        let dir = TempDir::new("atomic-dir");
        let target = dir.0.join("sub");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("keep"), b"k").unwrap();
        assert!(write_atomic(&target, b"x").is_err());
        assert_eq!(dir.entries(), vec!["sub".to_string()]);
    }
}
