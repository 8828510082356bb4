//! Straight-line code for a set of graph outputs: one `let` per operation, in topological
//! order, with run-time guards where a division or root could fail.

use crate::derive::{Guard, GuardKind};
use crate::sym::{Graph, Id, Node, VarId};
use linkage_runtime::OpCounts;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// `linkage_runtime::OpCounts { .. }` with the values of `counts`.
pub fn counts_tokens(counts: OpCounts) -> TokenStream {
    let OpCounts {
        adds,
        muls,
        divs,
        negs,
        sqrts,
        transcendentals,
    } = counts;
    quote! {
        ::linkage_runtime::OpCounts {
            adds: #adds, muls: #muls, divs: #divs, negs: #negs,
            sqrts: #sqrts, transcendentals: #transcendentals,
        }
    }
}

/// What to emit and how.
pub struct Body<'a> {
    pub graph: &'a Graph,
    pub roots: &'a [Id],
    pub guards: &'a [Guard],
    /// The Rust name of each graph variable, by variable id.
    pub var_names: &'a [TokenStream],
    /// The scalar type (`S` in generic code, `f64` for the mechanism description).
    pub scalar: TokenStream,
    /// The statement that returns the error of a failed guard, given the emitted guard value
    /// and, for [`GuardKind::Near`], its target.
    pub fail: &'a dyn Fn(&Guard, &TokenStream, Option<&TokenStream>) -> TokenStream,
    /// Values computed ahead of the call (a parametric model's parameter-only values), each
    /// with the expression that loads it: the code reads them instead of computing them.
    pub folded: &'a HashMap<Id, TokenStream>,
}

/// The emitted statements, one expression per root, and the operation counts.
pub struct Emitted {
    pub statements: TokenStream,
    /// The variables the code reads.
    pub used_vars: HashSet<VarId>,
    /// The folded values the code loads, in id order.
    pub folded: Vec<Id>,
    pub roots: Vec<TokenStream>,
    pub counts: OpCounts,
}

impl Body<'_> {
    fn negated(&self, id: Id) -> Option<Id> {
        match self.graph.node(id) {
            Node::Mul(c, x) if self.graph.as_const(c) == Some(-1.0) => Some(x),
            _ => None,
        }
    }

    /// The operands a node's emitted expression refers to (after the `a + (-b) = a - b` and
    /// inline-constant peepholes).
    fn operands(&self, id: Id) -> Vec<Id> {
        let g = self.graph;
        let mut out: Vec<Id> = match g.node(id) {
            Node::Const(_) | Node::Var(_) => vec![],
            Node::Add(a, b) => vec![self.negated(a).unwrap_or(a), self.negated(b).unwrap_or(b)],
            n => n.children().collect(),
        };
        out.retain(|&o| !matches!(g.node(o), Node::Const(_)));
        out
    }

    fn operand(&self, id: Id) -> TokenStream {
        match self.graph.node(id) {
            Node::Const(bits) => self.literal(f64::from_bits(bits)),
            Node::Var(v) => self.var_names[v.0 as usize].clone(),
            _ => {
                let name = format_ident!("t{}", id.0);
                quote!(#name)
            }
        }
    }

    fn literal(&self, c: f64) -> TokenStream {
        let s = &self.scalar;
        let sign = (c < 0.0).then(|| quote!(-));
        if s.to_string() == "f64" {
            // Plain `f64` code reads better with plain literals.
            let lit = Literal::f64_suffixed(c.abs());
            return quote!(#sign #lit);
        }
        let lit = Literal::f64_unsuffixed(c.abs());
        if c < 0.0 {
            quote!(<#s as ::linkage_runtime::Real>::lit(-#lit))
        } else {
            quote!(<#s as ::linkage_runtime::Real>::lit(#lit))
        }
    }

    /// Emits every node the roots need, once, in id (= topological) order.
    pub fn emit(&self) -> Emitted {
        let g = self.graph;
        let mut needed = HashSet::new();
        let mut used_vars = HashSet::new();
        let mut stack: Vec<Id> = self.roots.to_vec();
        // The nodes the roots need, and then the values of the guards of those nodes (a guard
        // is emitted wherever the division or root it protects is), until nothing is added.
        loop {
            while let Some(id) = stack.pop() {
                match g.node(id) {
                    Node::Var(v) => {
                        used_vars.insert(v);
                    }
                    Node::Const(_) => {}
                    _ => {
                        if needed.insert(id) && !self.folded.contains_key(&id) {
                            stack.extend(self.operands(id));
                        }
                    }
                }
            }
            stack.extend(
                self.guards
                    .iter()
                    .filter(|gd| needed.contains(&gd.protects) && !needed.contains(&gd.value))
                    .map(|gd| gd.value),
            );
            if stack.is_empty() {
                break;
            }
        }
        let mut order: Vec<Id> = needed.iter().copied().collect();
        order.sort();
        let mut counts = OpCounts::default();
        let mut statements = TokenStream::new();
        let mut done = HashSet::new();
        let s = &self.scalar;
        for id in order {
            if done.contains(&id) {
                continue;
            }
            let name = format_ident!("t{}", id.0);
            if let Some(load) = self.folded.get(&id) {
                done.insert(id);
                statements.extend(quote!(let #name: #s = #load;));
                statements.extend(self.guard_checks(id));
                continue;
            }
            let expr = match g.node(id) {
                Node::Add(a, b) => {
                    counts.adds += 1;
                    match (self.negated(a), self.negated(b)) {
                        (None, None) => {
                            let (a, b) = (self.operand(a), self.operand(b));
                            quote!(#a + #b)
                        }
                        (None, Some(nb)) => {
                            let (a, nb) = (self.operand(a), self.operand(nb));
                            quote!(#a - #nb)
                        }
                        (Some(na), None) => {
                            let (b, na) = (self.operand(b), self.operand(na));
                            quote!(#b - #na)
                        }
                        (Some(na), Some(nb)) => {
                            counts.negs += 1;
                            let (na, nb) = (self.operand(na), self.operand(nb));
                            quote!(-#na - #nb)
                        }
                    }
                }
                Node::Mul(a, b) => match self.negated(id) {
                    Some(x) => {
                        counts.negs += 1;
                        let x = self.operand(x);
                        quote!(-#x)
                    }
                    None => {
                        counts.muls += 1;
                        let (a, b) = (self.operand(a), self.operand(b));
                        quote!(#a * #b)
                    }
                },
                Node::Div(a, b) => {
                    counts.divs += 1;
                    let (a, b) = (self.operand(a), self.operand(b));
                    quote!(#a / #b)
                }
                Node::Sqrt(a) => {
                    counts.sqrts += 1;
                    let a = self.operand(a);
                    quote!(::linkage_runtime::Real::sqrt(#a))
                }
                Node::Sin(u) | Node::Cos(u) => {
                    counts.transcendentals += 1;
                    let sin = g.lookup(&Node::Sin(u)).filter(|i| needed.contains(i));
                    let cos = g.lookup(&Node::Cos(u)).filter(|i| needed.contains(i));
                    let arg = self.operand(u);
                    match (sin, cos) {
                        (Some(si), Some(ci)) => {
                            done.insert(si);
                            done.insert(ci);
                            let (sn, cn) = (format_ident!("t{}", si.0), format_ident!("t{}", ci.0));
                            statements.extend(quote! {
                                let (#sn, #cn): (#s, #s) = ::linkage_runtime::Real::sin_cos(#arg);
                            });
                            continue;
                        }
                        (Some(_), None) => quote!(::linkage_runtime::Real::sin_cos(#arg).0),
                        _ => quote!(::linkage_runtime::Real::sin_cos(#arg).1),
                    }
                }
                Node::Atan2(y, x) => {
                    counts.transcendentals += 1;
                    let (y, x) = (self.operand(y), self.operand(x));
                    quote!(::linkage_runtime::Real::atan2(#y, #x))
                }
                Node::Const(_) | Node::Var(_) => unreachable!("leaves are inlined"),
            };
            done.insert(id);
            statements.extend(quote!(let #name: #s = #expr;));
            statements.extend(self.guard_checks(id));
        }
        let roots = self.roots.iter().map(|&r| self.operand(r)).collect();
        let mut folded: Vec<Id> = needed
            .into_iter()
            .filter(|id| self.folded.contains_key(id))
            .collect();
        folded.sort();
        Emitted {
            statements,
            used_vars,
            folded,
            roots,
            counts,
        }
    }

    /// The checks of the guards on the value `id` (emitted as `t<id>`).
    fn guard_checks(&self, id: Id) -> TokenStream {
        let name = format_ident!("t{}", id.0);
        let mut checks = TokenStream::new();
        for guard in self.guards.iter().filter(|gd| gd.value == id) {
            let target = match guard.kind {
                GuardKind::Near { target, .. } => Some(self.operand(target)),
                _ => None,
            };
            let test = match (guard.kind, guard.kind.sign_test()) {
                (GuardKind::Near { tolerance, .. }, _) => {
                    quote!(::linkage_runtime::Real::all_near(#name, #target, #tolerance))
                }
                (_, Some(sign)) => {
                    let method = format_ident!("{}", sign.method);
                    quote!(::linkage_runtime::Real::#method(#name))
                }
                (_, None) => unreachable!("every guard but an arc guard has a sign test"),
            };
            let fail = (self.fail)(guard, &quote!(#name), target.as_ref());
            checks.extend(quote!(if !(#test) { #fail }));
        }
        checks
    }
}
