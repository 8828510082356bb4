//! Expression nodes and their simplifying, hash-consing constructors.

use std::collections::HashMap;

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

/// Index of an input variable of a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub u32);

/// One expression node. Negation is `Mul(-1, x)` and subtraction `Add(a, Mul(-1, b))`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored by its bits so that nodes can be hashed.
    Const(u64),
    Var(VarId),
    Add(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Sqrt(Id),
    Sin(Id),
    Cos(Id),
    /// `atan2(y, x)`.
    Atan2(Id, Id),
}

impl Node {
    /// The node's operands.
    pub fn children(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Var(_) => (None, None),
            Node::Sqrt(a) | Node::Sin(a) | Node::Cos(a) => (Some(a), None),
            Node::Add(a, b) | Node::Mul(a, b) | Node::Div(a, b) | Node::Atan2(a, b) => {
                (Some(a), Some(b))
            }
        };
        a.into_iter().chain(b)
    }
}

/// A hash-consed expression DAG.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
    var_names: Vec<String>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    /// Declares a new input variable and returns its node.
    pub fn var(&mut self, name: impl Into<String>) -> Id {
        let v = VarId(self.var_names.len() as u32);
        self.var_names.push(name.into());
        self.intern(Node::Var(v))
    }

    /// The name a variable was declared with.
    pub fn var_name(&self, v: VarId) -> &str {
        &self.var_names[v.0 as usize]
    }

    /// Number of declared variables.
    pub fn var_count(&self) -> usize {
        self.var_names.len()
    }

    /// The node behind an id.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The constant value of a node, if it is one.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// The id of `node` if the graph already holds it.
    pub fn lookup(&self, node: &Node) -> Option<Id> {
        self.memo.get(node).copied()
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(node);
        self.memo.insert(node, id);
        id
    }

    /// A constant. `-0.0` is stored as `0.0` so that zero has one node.
    pub fn constant(&mut self, x: f64) -> Id {
        let x = if x == 0.0 { 0.0 } else { x };
        self.intern(Node::Const(x.to_bits()))
    }

    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    pub fn one(&mut self) -> Id {
        self.constant(1.0)
    }

    /// Splits `c * x` into `(c, x)`; any other node is `(1, node)`.
    fn coefficient(&self, id: Id) -> (f64, Id) {
        if let Node::Mul(a, b) = self.node(id) {
            if let Some(c) = self.as_const(a) {
                return (c, b);
            }
        }
        (1.0, id)
    }

    /// `a + b`, folding constants, dropping zeros and collecting like terms (`2x + 3x = 5x`).
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => return self.constant(x + y),
            (Some(0.0), None) => return b,
            (None, Some(0.0)) => return a,
            _ => {}
        }
        let (ca, xa) = self.coefficient(a);
        let (cb, xb) = self.coefficient(b);
        if xa == xb && self.as_const(xa).is_none() {
            let c = self.constant(ca + cb);
            return self.mul(c, xa);
        }
        if ca == cb {
            if let Some(k) = self.pythagorean(xa, xb) {
                let c = self.constant(ca);
                return match k {
                    None => c,
                    Some(k) => {
                        let k2 = self.square(k);
                        self.mul(c, k2)
                    }
                };
            }
        }
        // `c x + c y = c (x + y)` and `c x - c y = c (x - y)`: one multiplication instead of
        // two (the coefficient then meets the next constant factor and folds); `-x - y =
        // -(x + y)`, whose negation a later difference or product absorbs.
        if ca.abs() == cb.abs() && (ca.abs() != 1.0 || ca == -1.0 && cb == -1.0) {
            let m = self.constant(cb / ca);
            let xb = self.mul(m, xb);
            let sum = self.add(xa, xb);
            let c = self.constant(ca);
            return self.mul(c, sum);
        }
        // Constant + (constant + x) folds the two constants.
        for (k, other) in [(a, b), (b, a)] {
            if let (Some(c1), Node::Add(p, r)) = (self.as_const(k), self.node(other)) {
                if let Some(c2) = self.as_const(p) {
                    let c = self.constant(c1 + c2);
                    return self.add(c, r);
                }
            }
        }
        let (a, b) = self.order(a, b);
        self.intern(Node::Add(a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        let m1 = self.constant(-1.0);
        self.mul(m1, a)
    }

    /// `a * b`, folding constants, dropping ones, and hoisting constant factors to the front so
    /// that they meet and fold (`2 (3 x) = 6 x`, `x (2 y) = 2 (x y)`).
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        let (ca, xa) = self.factor(a);
        let (cb, xb) = self.factor(b);
        let c = ca * cb;
        let inner = match (xa, xb) {
            (None, None) => return self.constant(c),
            _ if c == 0.0 => return self.zero(),
            (Some(x), None) | (None, Some(x)) => x,
            (Some(x), Some(y)) => {
                let (p, r) = self.order(x, y);
                self.intern(Node::Mul(p, r))
            }
        };
        if c == 1.0 {
            return inner;
        }
        let k = self.constant(c);
        self.intern(Node::Mul(k, inner))
    }

    /// Splits a factor into its constant part and the rest (`None` for a pure constant).
    fn factor(&self, id: Id) -> (f64, Option<Id>) {
        match self.as_const(id) {
            Some(c) => (c, None),
            None => {
                let (c, x) = self.coefficient(id);
                (c, Some(x))
            }
        }
    }

    /// `a / b`; division by a constant becomes multiplication by its reciprocal.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        if let Some(y) = self.as_const(b) {
            let r = self.constant(1.0 / y);
            return self.mul(r, a);
        }
        if self.as_const(a) == Some(0.0) {
            return a;
        }
        if a == b {
            return self.one();
        }
        let (ca, xa) = self.coefficient(a);
        if ca != 1.0 {
            let q = self.div(xa, b);
            let c = self.constant(ca);
            return self.mul(c, q);
        }
        self.intern(Node::Div(a, b))
    }

    /// `a * a`.
    pub fn square(&mut self, a: Id) -> Id {
        self.mul(a, a)
    }

    pub fn sqrt(&mut self, a: Id) -> Id {
        match self.as_const(a) {
            Some(x) => self.constant(x.sqrt()),
            None => self.intern(Node::Sqrt(a)),
        }
    }

    pub fn sin(&mut self, a: Id) -> Id {
        match self.as_const(a) {
            Some(x) => self.constant(x.sin()),
            None => self.intern(Node::Sin(a)),
        }
    }

    pub fn cos(&mut self, a: Id) -> Id {
        match self.as_const(a) {
            Some(x) => self.constant(x.cos()),
            None => self.intern(Node::Cos(a)),
        }
    }

    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        match (self.as_const(y), self.as_const(x)) {
            (Some(y), Some(x)) => self.constant(y.atan2(x)),
            _ => self.intern(Node::Atan2(y, x)),
        }
    }

    /// Whether `{a, b}` is `{cos(u)^2, sin(u)^2}` for one `u`.
    /// `(k sin u)^2 + (k cos u)^2 = k^2`, in either order: `Some(None)` where `k` is 1,
    /// `Some(Some(k))` for any other common factor `k` (a crank tip's velocity, a parameter
    /// times the crank's sine and cosine).
    fn pythagorean(&self, a: Id, b: Id) -> Option<Option<Id>> {
        // `x` as `(k, trig)` with `trig` a sine or cosine.
        let scaled_trig = |x: Id| match self.node(x) {
            n @ (Node::Sin(_) | Node::Cos(_)) => Some((None, n)),
            Node::Mul(p, r) => match (self.node(p), self.node(r)) {
                (n @ (Node::Sin(_) | Node::Cos(_)), _) => Some((Some(r), n)),
                (_, n @ (Node::Sin(_) | Node::Cos(_))) => Some((Some(p), n)),
                _ => None,
            },
            _ => None,
        };
        let square_of = |id: Id| match self.node(id) {
            Node::Mul(x, y) if x == y => scaled_trig(x),
            _ => None,
        };
        let ((ka, ta), (kb, tb)) = (square_of(a)?, square_of(b)?);
        let same_angle = match (ta, tb) {
            (Node::Cos(u), Node::Sin(v)) | (Node::Sin(u), Node::Cos(v)) => u == v,
            _ => false,
        };
        (same_angle && ka == kb).then_some(ka)
    }

    /// Canonical operand order for commutative nodes: constants first, then by id.
    fn order(&self, a: Id, b: Id) -> (Id, Id) {
        let key = |id: Id| (self.as_const(id).is_none(), id);
        if key(a) <= key(b) {
            (a, b)
        } else {
            (b, a)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structurally_equal_expressions_are_one_node() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let a = g.mul(x, y);
        let b = g.mul(y, x);
        assert_eq!(a, b);
        let s1 = g.add(a, x);
        let s2 = g.add(x, b);
        assert_eq!(s1, s2);
    }

    #[test]
    fn constants_fold_and_identities_vanish() {
        let mut g = Graph::new();
        let x = g.var("x");
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.mul(zero, x), zero);
        let tx = g.mul(two, x);
        let sixx = g.mul(three, tx);
        assert_eq!(g.node(sixx), Node::Mul(g.constant(6.0), x));
        let five = g.add(two, three);
        assert_eq!(g.as_const(five), Some(5.0));
        // x - x = 0 through like-term collection.
        assert_eq!(g.sub(x, x), zero);
        // 2x + 3x = 5x.
        let thx = g.mul(three, x);
        let fx = g.add(tx, thx);
        assert_eq!(g.node(fx), Node::Mul(g.constant(5.0), x));
        // x / 4 = 0.25 x.
        let four = g.constant(4.0);
        let q = g.div(x, four);
        assert_eq!(g.node(q), Node::Mul(g.constant(0.25), x));
    }

    #[test]
    fn constant_factors_are_hoisted() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let two = g.constant(2.0);
        let ty = g.mul(two, y);
        let p = g.mul(x, ty);
        let xy = g.mul(x, y);
        assert_eq!(g.node(p), Node::Mul(g.constant(2.0), xy));
        let n1 = g.neg(x);
        let n2 = g.neg(n1);
        assert_eq!(n2, x);
    }

    #[test]
    fn a_common_coefficient_is_factored_out_of_a_sum() {
        let mut g = Graph::new();
        let (x, y, z) = (g.var("x"), g.var("y"), g.var("z"));
        let (three, m3) = (g.constant(3.0), g.constant(-3.0));
        let (tx, ty, mty) = (g.mul(three, x), g.mul(three, y), g.mul(m3, y));
        // 3x + 3y = 3 (x + y), 3x - 3y = 3 (x - y).
        let (sum, diff) = (g.add(x, y), g.sub(x, y));
        let (s, d) = (g.add(tx, ty), g.add(tx, mty));
        assert_eq!(g.node(s), Node::Mul(three, sum));
        assert_eq!(g.node(d), Node::Mul(three, diff));
        // The coefficient meets the next constant factor: 2 (3x + 3y) = 6 (x + y).
        let (two, six) = (g.constant(2.0), g.constant(6.0));
        let doubled = g.mul(two, s);
        assert_eq!(g.node(doubled), Node::Mul(six, sum));
        // A chain of like coefficients stays one product: 3x + 3y + 3z = 3 (x + y + z).
        let tz = g.mul(three, z);
        let whole = g.add(s, tz);
        let inner = g.add(sum, z);
        assert_eq!(g.node(whole), Node::Mul(three, inner));
        // -x - y = -(x + y): the negation then goes into a later difference or product.
        let (nx, ny) = (g.neg(x), g.neg(y));
        let negated = g.add(nx, ny);
        assert_eq!(g.node(negated), Node::Mul(g.constant(-1.0), sum));
        // Other coefficients, and a difference, are left alone.
        let four = g.constant(4.0);
        let fy = g.mul(four, y);
        let mixed = g.add(tx, fy);
        assert!(matches!(g.node(mixed), Node::Add(..)));
        assert_eq!(g.node(diff), Node::Add(x, ny));
        let flipped = g.add(nx, y);
        assert!(matches!(g.node(flipped), Node::Add(..)));
    }

    #[test]
    fn sine_squared_plus_cosine_squared_is_one() {
        let mut g = Graph::new();
        let x = g.var("x");
        let (s, c) = (g.sin(x), g.cos(x));
        let (s2, c2) = (g.square(s), g.square(c));
        let three = g.constant(3.0);
        let (a, b) = (g.mul(three, s2), g.mul(three, c2));
        let sum = g.add(a, b);
        assert_eq!(g.as_const(sum), Some(3.0));
        // Different coefficients or arguments do not simplify.
        let y = g.var("y");
        let cy = g.cos(y);
        let cy2 = g.square(cy);
        let (p, r) = (g.add(s2, cy2), g.add(a, c2));
        assert_eq!(g.as_const(p), None);
        assert_eq!(g.as_const(r), None);
    }

    #[test]
    fn a_common_factor_of_sine_and_cosine_is_squared_out() {
        let mut g = Graph::new();
        let (x, k) = (g.var("x"), g.var("k"));
        let (s, c) = (g.sin(x), g.cos(x));
        let (ks, kc) = (g.mul(k, s), g.mul(c, k));
        let (ks2, kc2) = (g.square(ks), g.square(kc));
        let k2 = g.square(k);
        assert_eq!(g.add(kc2, ks2), k2);
        // `2 (k s)^2 + 2 (k c)^2 = 2 k^2`.
        let two = g.constant(2.0);
        let (a, b) = (g.mul(two, ks2), g.mul(two, kc2));
        let twok2 = g.mul(two, k2);
        assert_eq!(g.add(a, b), twok2);
        // Another factor on one side does not simplify.
        let j = g.var("j");
        let jc = g.mul(j, c);
        let jc2 = g.square(jc);
        let sum = g.add(ks2, jc2);
        assert!(matches!(g.node(sum), Node::Add(..)));
    }
}
