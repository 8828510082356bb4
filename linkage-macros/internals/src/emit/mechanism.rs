//! `mechanism()`: the run-time description, with every derived number (link-frame
//! coordinates, centres of mass) emitted as `f64` code over the parameters.

use super::straight::{Body, Emitted};
use super::{param_names, Generated};
use crate::derive::Guard;
use crate::model::{Model, PointKind, Side, Value};
use crate::sym::{Graph, Id, VarId};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

impl Generated {
    pub(super) fn mechanism(&self, model: &Model) -> TokenStream {
        let k = &self.mech;
        let mut g = self.mech_graph.clone();
        let value = |g: &mut Graph, v: Value| k.inputs.value(g, v);
        let mut roots: Vec<Id> = Vec::new();
        let mut slot = |id: Id| {
            roots.push(id);
            roots.len() - 1
        };
        // Record which root holds which number, then emit them all in one body.
        enum Kind {
            Ground(usize, usize),
            Crank(usize, usize),
            Dyad(usize, usize, usize, usize, Side),
            Rigid(usize),
        }
        let kinds: Vec<Kind> = model
            .points
            .iter()
            .map(|p| match p.kind {
                PointKind::Ground { x, y } => {
                    let (x, y) = (value(&mut g, x), value(&mut g, y));
                    Kind::Ground(slot(x), slot(y))
                }
                PointKind::Crank { pivot, length } => {
                    let l = value(&mut g, length);
                    Kind::Crank(pivot, slot(l))
                }
                PointKind::Dyad {
                    a,
                    length_a,
                    b,
                    length_b,
                    side,
                } => {
                    let (la, lb) = (value(&mut g, length_a), value(&mut g, length_b));
                    Kind::Dyad(a, slot(la), b, slot(lb), side)
                }
                PointKind::Rigid { link, .. } => Kind::Rigid(link),
            })
            .collect();
        let gravity = {
            let v = value(&mut g, model.gravity);
            slot(v)
        };
        struct LinkSlots {
            local: Vec<(usize, usize)>,
            masses: Vec<(usize, (usize, usize), usize)>,
        }
        let links: Vec<LinkSlots> = model
            .links
            .iter()
            .enumerate()
            .map(|(i, link)| LinkSlots {
                local: k.local[i]
                    .iter()
                    .map(|p| (slot(p[0]), slot(p[1])))
                    .collect(),
                masses: link
                    .masses
                    .iter()
                    .zip(&k.com_local[i])
                    .map(|(m, c)| {
                        let (mass, inertia) = (value(&mut g, m.mass), value(&mut g, m.inertia));
                        (slot(mass), (slot(c[0]), slot(c[1])), slot(inertia))
                    })
                    .collect(),
            })
            .collect();
        let mut names = vec![quote!(q)];
        names.extend(param_names(model));
        let fail = |_: &Guard, _: &TokenStream, _: Option<&TokenStream>| quote!();
        let Emitted {
            statements,
            roots,
            used_vars,
            ..
        } = Body {
            graph: &g,
            roots: &roots,
            guards: &[],
            var_names: &names,
            scalar: quote!(f64),
            fail: &fail,
        }
        .emit();
        let r = |i: usize| roots[i].clone();
        let points = model.points.iter().zip(&kinds).map(|(p, kind)| {
            let name = p.name.to_string();
            let kind = match *kind {
                Kind::Ground(x, y) => {
                    let (x, y) = (r(x), r(y));
                    quote!(::linkage_runtime::PointKind::Ground { at: [#x, #y] })
                }
                Kind::Crank(pivot, l) => {
                    let l = r(l);
                    quote!(::linkage_runtime::PointKind::Crank { pivot: #pivot, length: #l })
                }
                Kind::Dyad(a, la, b, lb, side) => {
                    let (la, lb) = (r(la), r(lb));
                    let side = match side {
                        Side::Left => quote!(::linkage_runtime::Side::Left),
                        Side::Right => quote!(::linkage_runtime::Side::Right),
                    };
                    quote!(::linkage_runtime::PointKind::Dyad {
                        a: #a, length_a: #la, b: #b, length_b: #lb, side: #side,
                    })
                }
                Kind::Rigid(link) => quote!(::linkage_runtime::PointKind::Rigid { link: #link }),
            };
            quote!(::linkage_runtime::PointDef { name: #name, kind: #kind })
        });
        let link_defs = model.links.iter().zip(&links).map(|(link, s)| {
            let name = &link.name;
            let pts = &link.points;
            let local = s.local.iter().map(|&(x, y)| {
                let (x, y) = (r(x), r(y));
                quote!([#x, #y])
            });
            let masses = s.masses.iter().map(|&(m, (cx, cy), i)| {
                let (m, cx, cy, i) = (r(m), r(cx), r(cy), r(i));
                quote!(::linkage_runtime::MassElement { mass: #m, com: [#cx, #cy], inertia: #i })
            });
            let driven = link.driven;
            quote!(::linkage_runtime::LinkDef {
                name: #name,
                points: ::std::vec::Vec::from([#(#pts),*]),
                local: ::std::vec::Vec::from([#(#local),*]),
                masses: ::std::vec::Vec::from([#(#masses),*]),
                driven: #driven,
            })
        });
        let name = model.name.to_string();
        let footplate = model.footplate;
        let gravity = r(gravity);
        let params: TokenStream = model
            .params
            .iter()
            .enumerate()
            .filter(|(i, _)| used_vars.contains(&VarId(1 + *i as u32)))
            .map(|(_, p)| {
                let (field, var) = (&p.name, format_ident!("p_{}", p.name));
                quote!(let #var: f64 = self.#field;)
            })
            .collect();
        quote! {
            fn mechanism(&self) -> ::linkage_runtime::Mechanism {
                #params
                #statements
                ::linkage_runtime::Mechanism {
                    name: #name,
                    points: ::std::vec::Vec::from([#(#points),*]),
                    links: ::std::vec::Vec::from([#(#link_defs),*]),
                    footplate: #footplate,
                    gravity: #gravity,
                }
            }
        }
    }
}
