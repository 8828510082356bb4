//! The compile-fail tests of `linkage!` live in `tests/compile_fail.rs` and `ui/`.
