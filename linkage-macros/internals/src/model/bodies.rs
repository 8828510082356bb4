//! Body statements: mass elements attached to the links of a chain.

use super::points::{Chain, Definitions};
use super::values::{Quantity, Range, Values};
use super::{Com, Errors, MassElement, Names};
use crate::parse::{ComAst, Item};
use std::collections::HashMap;

/// Attaches every `body` statement's mass element to the link carrying its segment, naming the
/// link after the body. A body on a point that could not be built (its errors are reported
/// already) is skipped; one on a name that no statement defines is reported.
pub fn attach(
    items: &[Item],
    definitions: &Definitions,
    chain: &mut Chain,
    values: &mut Values,
    errors: &mut Errors,
) {
    // Messages name links as the file would (`A-B`), not by body names given so far.
    let default_names: Vec<String> = chain.links.iter().map(|l| l.name.clone()).collect();
    let mut body_links: HashMap<String, usize> = HashMap::new();
    for item in items {
        let Item::Body {
            name,
            from,
            to,
            mass,
            com,
            inertia,
        } = item
        else {
            continue;
        };
        let mass = values.value(mass, Quantity::Mass, "a mass", Range::Positive, errors);
        let inertia = values.value(
            inertia,
            Quantity::Inertia,
            "an inertia",
            Range::NonNegative,
            errors,
        );
        let offset = match com {
            ComAst::Mid(_) | ComAst::At(_) => None,
            ComAst::Offset(along, across) => {
                let what = "a centre-of-mass offset";
                Some((
                    values.value(along, Quantity::Length, what, Range::Any, errors),
                    values.value(across, Quantity::Length, what, Range::Any, errors),
                ))
            }
        };
        let find = |id: &syn::Ident, errors: &mut Errors| {
            let names = Names { definitions, chain };
            names.find(id, errors)
        };
        let Some(f) = find(from, errors) else {
            continue;
        };
        // The link, the element's segment, and how messages name the link.
        let (link, segment, label) = match to {
            Some(to) => {
                let Some(t) = find(to, errors) else {
                    continue;
                };
                if f == t {
                    errors.push(to.span(), "a body segment needs two different points");
                    continue;
                }
                let Some(link) = chain
                    .links
                    .iter()
                    .position(|l| l.points.contains(&f) && l.points.contains(&t))
                else {
                    errors.push_spanned(
                        quote::quote!(#from #to),
                        format!(
                            "no link carries both `{from}` and `{to}`: a body must sit on one rigid link"
                        ),
                    );
                    continue;
                };
                (link, (f, t), format!("the link of `{from}-{to}`"))
            }
            None => {
                let blocks: Vec<usize> = (0..chain.links.len())
                    .filter(|&l| chain.links[l].guide.is_some() && chain.links[l].points[0] == f)
                    .collect();
                match blocks[..] {
                    [link] => (link, (f, f), format!("the block at `{from}`")),
                    [] => {
                        errors.push(
                            from.span(),
                            format!("nothing slides at `{from}`: a body on one point is the block of a slider, a linear input or a slot's pin; a body on a link is written `on {from}-X` with another point `X` of that link"),
                        );
                        continue;
                    }
                    _ => {
                        errors.push(
                            from.span(),
                            format!("{} blocks slide at `{from}` (a slider's and a slot's, or two slots'), so a body on `{from}` alone is ambiguous", blocks.len()),
                        );
                        continue;
                    }
                }
            }
        };
        let block = to.is_none();
        let com = match (com, offset) {
            (ComAst::Mid(span), _) if block => {
                errors.push(
                    *span,
                    format!("a block has no segment to be the middle of: write `com at {from}` or `com (along, across)` in its frame (x along its guide)"),
                );
                continue;
            }
            (ComAst::Mid(_), _) => Com::Mid,
            (ComAst::At(p), _) => match find(p, errors) {
                Some(p) if chain.links[link].points.contains(&p) => Com::At(p),
                Some(_) => {
                    errors.push(
                        p.span(),
                        format!("the centre of mass `{p}` is not on {label}"),
                    );
                    continue;
                }
                None => continue,
            },
            (ComAst::Offset(..), Some((along, across))) if block => Com::InFrame(along, across),
            (ComAst::Offset(..), Some((along, across))) => Com::Offset(along, across),
            (ComAst::Offset(..), None) => unreachable!("offsets always carry values"),
        };
        let body = name.to_string();
        if let Some(&other) = body_links.get(&body).filter(|&&other| other != link) {
            errors.push(
                name.span(),
                format!(
                    "body `{name}` is on two links, `{}` and `{}`: a body must sit on one rigid link",
                    default_names[other], default_names[link]
                ),
            );
            continue;
        }
        if let Some((other, _)) = body_links.iter().find(|(n, &l)| l == link && **n != body) {
            errors.push(name.span(), format!("{label} is already called `{other}`"));
            continue;
        }
        body_links.insert(body.clone(), link);
        chain.links[link].name = body;
        chain.links[link].masses.push(MassElement {
            segment,
            mass,
            com,
            inertia,
        });
    }
}
