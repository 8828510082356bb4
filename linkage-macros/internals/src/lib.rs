//! The engine behind `linkage!`, as a plain library.
//!
//! The pipeline shows in the modules and runs one way: [`parse`] (tokens -> models-file AST)
//! -> [`model`] (validated mechanism in SI units, with every error collected and spanned) ->
//! [`derive`](mod@derive) (kinematics and Lagrangian dynamics as expressions over [`sym`]) ->
//! [`check`] (what needs the derived geometry: the mechanism must assemble) -> [`emit`]
//! (straight-line Rust). [`expand`] runs the whole pipeline; the proc macro is a one-line
//! wrapper around it. The point kinds, sides and op counts are the run time's own types
//! (`linkage_runtime`), so both sides read one description.

pub mod check;
pub mod derive;
pub mod emit;
pub mod model;
pub mod parse;
pub mod sym;

use proc_macro2::TokenStream;

/// Expands the contents of a `linkage! { ... }` invocation: every model, and
/// [`emit::model_list`], the function that lists them.
///
/// On errors, returns all of them as `compile_error!`s together with a fallback struct per
/// model, so that one mistake in a description does not bury the user under follow-on errors;
/// the list then holds the models that compiled. A second model of one name is an error at
/// that name and adds nothing.
pub fn expand(input: TokenStream) -> TokenStream {
    let file = match syn::parse2::<parse::File>(input) {
        Ok(file) => file,
        Err(e) => return e.into_compile_error(),
    };
    let mut out = TokenStream::new();
    let mut declared: Vec<&parse::ModelAst> = Vec::new();
    let mut listed = Vec::new();
    for ast in &file.models {
        if let Some(first) = declared.iter().find(|d| d.name == ast.name) {
            let mut e = syn::Error::new(
                ast.name.span(),
                format!("duplicate model name `{}`", ast.name),
            );
            e.combine(syn::Error::new(
                first.name.span(),
                format!("`{}` is first declared here", ast.name),
            ));
            out.extend(e.into_compile_error());
            continue;
        }
        declared.push(ast);
        match lower(ast) {
            Ok((model, derivation)) => {
                out.extend(emit::model(&model, &derivation));
                listed.push(model);
            }
            Err(e) => {
                out.extend(e.into_compile_error());
                out.extend(emit::fallback(ast));
            }
        }
    }
    out.extend(emit::model_list(&listed));
    out
}

/// parse -> model -> derive -> check (assembly, finite terms): the validated model and its
/// derivation.
fn lower(ast: &parse::ModelAst) -> syn::Result<(model::Model, derive::Derivation)> {
    let model = model::Model::from_ast(ast)?;
    let derivation = derive::Derivation::build(&model);
    check::assembly(&model, &derivation)?;
    check::finite_terms(&model, &derivation)?;
    Ok((model, derivation))
}
