//! The Lagrangian terms of the one-degree-of-freedom chain.
//!
//! With `p_i(q)` the centre of mass of element `i` and `u_k(q)` the unit x axis of its link,
//! `dphi_k/dq = u_k x du_k/dq` (exact: `u_k` has unit length for every `q`). Both follow the loop
//! closure through the chain rule, so neither of the classic mistakes (treating the coupler
//! angle as independent of `q`, or giving every link the crank's angular velocity) can occur.

use super::kinematics::{dot, sub2, DyadLoop, Kinematics};
use crate::model::Model;
use crate::sym::diff::Differentiator;
use crate::sym::{Graph, Id, Node};

/// Every dynamics term, as nodes of the kinematics graph.
pub struct Dynamics {
    pub kin: Kinematics,
    pub qd: Id,
    pub d11: Id,
    pub dd11: Id,
    pub c11: Id,
    pub gravity: Id,
    pub potential: Id,
    pub kinetic: Id,
    pub footplate: [Id; 2],
    pub jacobian: [Id; 2],
    pub jacobian_dq: [Id; 2],
}

fn var_of(g: &Graph, id: Id) -> crate::sym::VarId {
    match g.node(id) {
        Node::Var(v) => v,
        other => unreachable!("state inputs are variables, found {other:?}"),
    }
}

/// Seeds the first and second derivatives of a dyad point (and of its offsets from its
/// centres) from its two circle constraints instead of its closed form: with `e = P - A`,
/// `f = P - B`, `M = [e; f]`,
///
/// - `M v_P = (e . v_A, f . v_B)`, and
/// - `M a_P = (e . a_A - |v_P - v_A|^2, f . a_B - |v_P - v_B|^2)` (the constraints
///   differentiated twice),
///
/// both solved with `1 / det M` ([`DyadLoop::inv_det`]). Differentiating the closed form would
/// carry the derivative of its square root and of `1 / |AB|^2` through every term.
fn seed_dyad(g: &mut Graph, dq: &mut Differentiator, dyad: &DyadLoop) {
    let [e, f] = dyad.offsets;
    let k = dyad.inv_det;
    // `M^-1 (r1, r2)`.
    let solve = |g: &mut Graph, r1: Id, r2: Id| {
        let x = {
            let a = g.mul(f[1], r1);
            let b = g.mul(e[1], r2);
            let n = g.sub(a, b);
            g.mul(n, k)
        };
        let y = {
            let a = g.mul(e[0], r2);
            let b = g.mul(f[0], r1);
            let n = g.sub(a, b);
            g.mul(n, k)
        };
        [x, y]
    };
    let [a, b] = dyad.centres;
    let va = [dq.diff(g, a[0]), dq.diff(g, a[1])];
    let vb = [dq.diff(g, b[0]), dq.diff(g, b[1])];
    let (r1, r2) = (dot(g, e, va), dot(g, f, vb));
    let vp = solve(g, r1, r2);
    let (we, wf) = (sub2(g, vp, va), sub2(g, vp, vb));
    let aa = [dq.diff(g, va[0]), dq.diff(g, va[1])];
    let ab = [dq.diff(g, vb[0]), dq.diff(g, vb[1])];
    let s1 = {
        let t = dot(g, e, aa);
        let w = dot(g, we, we);
        g.sub(t, w)
    };
    let s2 = {
        let t = dot(g, f, ab);
        let w = dot(g, wf, wf);
        g.sub(t, w)
    };
    let ap = solve(g, s1, s2);
    for axis in 0..2 {
        dq.seed(g, dyad.point[axis], vp[axis]);
        dq.seed(g, e[axis], we[axis]);
        dq.seed(g, f[axis], wf[axis]);
        dq.seed(g, vp[axis], ap[axis]);
    }
}

impl Dynamics {
    /// Every output of the generated `terms`, in the order of `linkage_runtime::Terms`'s fields,
    /// with a name for messages.
    pub fn terms(&self) -> [(&'static str, Id); 12] {
        [
            ("d11", self.d11),
            ("dd11", self.dd11),
            ("c11", self.c11),
            ("g", self.gravity),
            ("P", self.potential),
            ("T", self.kinetic),
            ("footplate x", self.footplate[0]),
            ("footplate y", self.footplate[1]),
            ("J x", self.jacobian[0]),
            ("J y", self.jacobian[1]),
            ("dJ/dq x", self.jacobian_dq[0]),
            ("dJ/dq y", self.jacobian_dq[1]),
        ]
    }

    /// Derives the dynamics of `model` into `g` (variables: `q`, `qd`, then the parameters).
    pub fn build(g: &mut Graph, model: &Model) -> Dynamics {
        let kin = Kinematics::build(g, model, &["qd"]);
        let qd = kin.extra[0];
        let mut dq = Differentiator::new(var_of(g, kin.q));
        for dyad in &kin.dyads {
            seed_dyad(g, &mut dq, dyad);
        }
        let grav = kin.inputs.value(g, model.gravity);

        let mut d11 = g.zero();
        let mut height = g.zero();
        for (k, link) in model.links.iter().enumerate() {
            let axis = kin.frames[k].axis;
            let du = [dq.diff(g, axis[0]), dq.diff(g, axis[1])];
            let omega = {
                let a = g.mul(axis[0], du[1]);
                let b = g.mul(axis[1], du[0]);
                g.sub(a, b)
            };
            let omega2 = g.square(omega);
            for (e, m) in link.masses.iter().enumerate() {
                let p = kin.com_world[k][e];
                let v = [dq.diff(g, p[0]), dq.diff(g, p[1])];
                let mass = kin.inputs.value(g, m.mass);
                let inertia = kin.inputs.value(g, m.inertia);
                let vx2 = g.square(v[0]);
                let vy2 = g.square(v[1]);
                let v2 = g.add(vx2, vy2);
                let lin = g.mul(mass, v2);
                let rot = g.mul(inertia, omega2);
                let term = g.add(lin, rot);
                d11 = g.add(d11, term);
                let mh = g.mul(mass, p[1]);
                height = g.add(height, mh);
            }
        }
        let potential = g.mul(grav, height);
        let gravity = dq.diff(g, potential);
        let dd11 = dq.diff(g, d11);
        let half = g.constant(0.5);
        let c11 = {
            let t = g.mul(dd11, qd);
            g.mul(half, t)
        };
        let kinetic = {
            let qd2 = g.square(qd);
            let t = g.mul(d11, qd2);
            g.mul(half, t)
        };
        let footplate = kin.points[model.footplate];
        let jacobian = [dq.diff(g, footplate[0]), dq.diff(g, footplate[1])];
        let jacobian_dq = [dq.diff(g, jacobian[0]), dq.diff(g, jacobian[1])];
        Dynamics {
            kin,
            qd,
            d11,
            dd11,
            c11,
            gravity,
            potential,
            kinetic,
            footplate,
            jacobian,
            jacobian_dq,
        }
    }
}
