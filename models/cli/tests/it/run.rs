//! Running the `linkage` binary, for every module of this test binary.

use std::process::{Command, Output};

/// `linkage args`, run to the end.
pub fn linkage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_linkage"))
        .args(args)
        .output()
        .expect("the linkage binary runs")
}

/// `linkage args`, expecting success (else its stderr is the panic message).
pub fn succeeds(args: &[&str]) -> Output {
    let out = linkage(args);
    assert!(
        out.status.success(),
        "linkage {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The stdout of `linkage args`, expecting success.
pub fn stdout(args: &[&str]) -> String {
    String::from_utf8(succeeds(args).stdout).unwrap()
}
