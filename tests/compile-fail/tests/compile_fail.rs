//! Compile-fail tests for `linkage!`: every bad description in `ui/<theme>/` must be rejected
//! with the message (and span) recorded in its `.stderr`.
//!
//! Regenerate the expectations with
//! `TRYBUILD=overwrite cargo test -p linkage-compile-fail`, then read them.

#[test]
fn compile_fail() {
    let t = trybuild::TestCases::new();
    t.compile_fail("ui/*/*.rs");
}
