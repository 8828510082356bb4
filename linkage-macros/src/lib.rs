//! `linkage!`: declare planar linkages; get specialised kinematics and dynamics at compile time.
//!
//! The grammar and the generated API are documented in `linkage_codegen` and in the README.

/// Declares one or more linkage models. See the crate README for the grammar.
#[proc_macro]
pub fn linkage(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    linkage_codegen::expand(input.into()).into()
}
