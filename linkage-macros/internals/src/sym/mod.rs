//! A small computer-algebra core: a hash-consed expression DAG over one real variable set.
//!
//! - [`graph`]: the node type and smart constructors that fold constants and simplify as they
//!   build, so structurally equal subexpressions are one node (common-subexpression elimination
//!   by construction).
//! - [`diff`]: exact symbolic derivatives.
//! - [`eval`]: a numeric interpreter, for compile-time checks and tests.
//!
//! Children always have smaller ids than their parents, so ascending id order is a topological
//! order; the emitter relies on that.

pub mod diff;
pub mod eval;
pub mod graph;

pub use graph::{Graph, Id, Node, VarId};
