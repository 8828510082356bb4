//! The engine behind `linkage!`, as a plain library.
//!
//! The pipeline shows in the modules: [`parse`] (tokens -> models-file AST) -> [`model`]
//! (validated mechanism in SI units, with every error collected and spanned) -> [`derive`](mod@derive)
//! (kinematics and Lagrangian dynamics as expressions over [`sym`]) -> [`emit`] (straight-line
//! Rust). [`expand`] runs the whole pipeline; the proc macro is a one-line wrapper around it.

pub mod derive;
pub mod emit;
pub mod model;
pub mod parse;
pub mod sym;

use proc_macro2::TokenStream;

/// Expands the contents of a `linkage! { ... }` invocation.
///
/// On errors, returns all of them as `compile_error!`s together with a fallback struct per
/// model, so that one mistake in a description does not bury the user under follow-on errors.
pub fn expand(input: TokenStream) -> TokenStream {
    let file = match syn::parse2::<parse::File>(input) {
        Ok(file) => file,
        Err(e) => return e.into_compile_error(),
    };
    file.models
        .iter()
        .map(|ast| match model::Model::from_ast(ast) {
            Ok(model) => emit::model(&model),
            Err(e) => {
                let mut out = e.into_compile_error();
                out.extend(emit::fallback(ast));
                out
            }
        })
        .collect()
}
