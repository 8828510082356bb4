//! Numeric evaluation of a graph, for compile-time checks and tests.

use super::graph::{Graph, Id, Node};

/// Values of `outputs` for the variable values `vars` (indexed by variable id).
///
/// Evaluates every node up to the largest output once, in id order.
pub fn eval(g: &Graph, outputs: &[Id], vars: &[f64]) -> Vec<f64> {
    let last = outputs
        .iter()
        .map(|id| id.0 as usize)
        .max()
        .map_or(0, |m| m + 1);
    let mut val: Vec<f64> = Vec::with_capacity(last);
    for i in 0..last {
        let v = |id: Id| val[id.0 as usize];
        let x = match g.node(Id(i as u32)) {
            Node::Const(bits) => f64::from_bits(bits),
            Node::Var(var) => vars[var.0 as usize],
            Node::Add(a, b) => v(a) + v(b),
            Node::Mul(a, b) => v(a) * v(b),
            Node::Div(a, b) => v(a) / v(b),
            Node::Sqrt(a) => v(a).sqrt(),
            Node::Sin(a) => v(a).sin(),
            Node::Cos(a) => v(a).cos(),
            Node::Atan2(y, x) => v(y).atan2(v(x)),
        };
        val.push(x);
    }
    outputs.iter().map(|id| val[id.0 as usize]).collect()
}
