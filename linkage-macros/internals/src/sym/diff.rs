//! Exact symbolic differentiation.

use super::graph::{Graph, Id, Node, VarId};
use std::collections::HashMap;

/// Differentiates nodes with respect to one variable, memoising every intermediate result so
/// that repeated derivatives of shared subexpressions are shared too.
pub struct Differentiator {
    var: VarId,
    memo: HashMap<Id, Id>,
}

impl Differentiator {
    /// A differentiator with respect to `var`.
    pub fn new(var: VarId) -> Self {
        Self {
            var,
            memo: HashMap::new(),
        }
    }

    /// Declares `d` to be d `id` / d var: a derivative known in a cheaper form than the one
    /// differentiating `id`'s expression would give (it takes effect for everything
    /// differentiated after it). A node already known keeps its derivative: both are exact
    /// (a dyad about the origin, say, is its own offset from its centre, seeded twice). For
    /// `id = c x` with a constant `c` (a negation), `x` is seeded with `d / c` too: the graph may
    /// read `x` where `id` was meant (it simplifies `(-x)^2` to `x^2`).
    pub fn seed(&mut self, g: &mut Graph, id: Id, d: Id) {
        self.memo.entry(id).or_insert(d);
        if let Node::Mul(c, x) = g.node(id) {
            if let Some(c) = g.as_const(c) {
                let k = g.constant(1.0 / c);
                let dx = g.mul(k, d);
                self.memo.entry(x).or_insert(dx);
            }
        }
    }

    /// d `id` / d var.
    pub fn diff(&mut self, g: &mut Graph, id: Id) -> Id {
        if let Some(&d) = self.memo.get(&id) {
            return d;
        }
        let d = match g.node(id) {
            Node::Const(_) => g.zero(),
            Node::Var(v) => {
                if v == self.var {
                    g.one()
                } else {
                    g.zero()
                }
            }
            Node::Add(a, b) => {
                let (da, db) = (self.diff(g, a), self.diff(g, b));
                g.add(da, db)
            }
            Node::Mul(a, b) => {
                let (da, db) = (self.diff(g, a), self.diff(g, b));
                let l = g.mul(da, b);
                let r = g.mul(a, db);
                g.add(l, r)
            }
            // d(c/b) = -(c/b)^2 db / c for a constant c: no new division, so reciprocals
            // differentiate into multiplications.
            Node::Div(a, b) if g.as_const(a).is_some() => {
                let c = g.as_const(a).expect("matched a constant");
                let db = self.diff(g, b);
                let r2 = g.square(id);
                let t = g.mul(r2, db);
                let k = g.constant(-1.0 / c);
                g.mul(k, t)
            }
            // d(a/b) = (da - (a/b) db) / b, reusing the quotient node.
            Node::Div(a, b) => {
                let (da, db) = (self.diff(g, a), self.diff(g, b));
                let t = g.mul(id, db);
                let n = g.sub(da, t);
                g.div(n, b)
            }
            // d sqrt(u) = du (1 / sqrt(u)) / 2: one reciprocal of the root, shared by every
            // derivative of it (and differentiated in turn without division).
            Node::Sqrt(u) => {
                let du = self.diff(g, u);
                let one = g.one();
                let r = g.div(one, id);
                let q = g.mul(du, r);
                let half = g.constant(0.5);
                g.mul(half, q)
            }
            Node::Sin(u) => {
                let du = self.diff(g, u);
                let c = g.cos(u);
                g.mul(c, du)
            }
            Node::Cos(u) => {
                let du = self.diff(g, u);
                let s = g.sin(u);
                let p = g.mul(s, du);
                g.neg(p)
            }
            // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2).
            Node::Atan2(y, x) => {
                let (dy, dx) = (self.diff(g, y), self.diff(g, x));
                let a = g.mul(x, dy);
                let b = g.mul(y, dx);
                let n = g.sub(a, b);
                let xx = g.square(x);
                let yy = g.square(y);
                let r2 = g.add(xx, yy);
                g.div(n, r2)
            }
        };
        self.memo.insert(id, d);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::eval::eval;
    use proptest::prelude::*;

    /// A fixed expression using every node kind: atan2(sin(x) y, sqrt(1 + x^2) / (2 + cos(x y))).
    fn sample(g: &mut Graph) -> (Id, Id, Id) {
        let x = g.var("x");
        let y = g.var("y");
        let s = g.sin(x);
        let sy = g.mul(s, y);
        let xx = g.square(x);
        let one = g.one();
        let r = g.add(one, xx);
        let r = g.sqrt(r);
        let xy = g.mul(x, y);
        let c = g.cos(xy);
        let two = g.constant(2.0);
        let den = g.add(two, c);
        let q = g.div(r, den);
        (x, y, g.atan2(sy, q))
    }

    proptest! {
        /// Central differences with h = 1e-5 have truncation error f''' h^2 / 6, and f''' of
        /// this function reaches ~1e3 near x = 0 (where the atan2 turns fast): up to ~2e-8;
        /// rounding adds ~eps / h ~ 1e-11. A tolerance of 1e-6 (1 + |f'|) leaves a margin yet
        /// catches any wrong rule (those are O(1) off).
        #[test]
        fn derivatives_match_central_differences(x0 in -3.0..3.0f64, y0 in -3.0..3.0f64) {
            let mut g = Graph::new();
            let (x, y, f) = sample(&mut g);
            let Node::Var(vx) = g.node(x) else { unreachable!() };
            let Node::Var(vy) = g.node(y) else { unreachable!() };
            let dfx = Differentiator::new(vx).diff(&mut g, f);
            let dfy = Differentiator::new(vy).diff(&mut g, f);
            let h = 1e-5;
            let at = |g: &Graph, id, a: f64, b: f64| eval(g, &[id], &[a, b])[0];
            let fd_x = (at(&g, f, x0 + h, y0) - at(&g, f, x0 - h, y0)) / (2.0 * h);
            let fd_y = (at(&g, f, x0, y0 + h) - at(&g, f, x0, y0 - h)) / (2.0 * h);
            let (ex, ey) = (at(&g, dfx, x0, y0), at(&g, dfy, x0, y0));
            prop_assert!((ex - fd_x).abs() < 1e-6 * (1.0 + ex.abs()), "{} vs {}", ex, fd_x);
            prop_assert!((ey - fd_y).abs() < 1e-6 * (1.0 + ey.abs()), "{} vs {}", ey, fd_y);
        }
    }
}
