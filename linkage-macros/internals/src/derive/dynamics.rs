//! The Lagrangian terms of the one-degree-of-freedom chain.
//!
//! With `u_k(q)` the unit x axis of link `k` and `O_k(q)` its frame's origin,
//! `w_k = dphi_k/dq = u_k x du_k/dq` (exact: `u_k` has unit length for every `q`), and every mass
//! element of the link moves as `v_O + w perp(R c)` with `c` its centre of mass in the link
//! frame, so the link's share of `d11` is one quadratic form in `v_O = dO/dq` and `w` whose
//! coefficients (mass, first moment, inertia about `O`) depend on the parameters only. Both
//! derivatives follow the loop closure through the chain rule, so neither of the classic
//! mistakes (treating the coupler angle as independent of `q`, or giving every link the crank's
//! angular velocity) can occur.

use super::kinematics::{dot, perp, sub2, DyadLoop, Frame, Kinematics};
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
            if link.masses.is_empty() {
                continue;
            }
            let Frame { origin, axis } = kin.frames[k];
            let du = [dq.diff(g, axis[0]), dq.diff(g, axis[1])];
            let omega = {
                let a = g.mul(axis[0], du[1]);
                let b = g.mul(axis[1], du[0]);
                g.sub(a, b)
            };
            // The link's mass, first moment `s` (in its frame) and inertia about its frame's
            // origin: parameter-only, so constants or folded values.
            let (mut mass, mut moment, mut inertia) = (g.zero(), [g.zero(); 2], g.zero());
            for (e, m) in link.masses.iter().enumerate() {
                let c = kin.com_local[k][e];
                let me = kin.inputs.value(g, m.mass);
                mass = g.add(mass, me);
                for axis in 0..2 {
                    let t = g.mul(me, c[axis]);
                    moment[axis] = g.add(moment[axis], t);
                }
                let ie = kin.inputs.value(g, m.inertia);
                let c2 = dot(g, c, c);
                let mc2 = g.mul(me, c2);
                let about = g.add(ie, mc2);
                inertia = g.add(inertia, about);
            }
            // Every element's velocity is `v_O + omega perp(R c)`, `R c = c_x u + c_y perp(u)`:
            // the sum of `m |v|^2 + I omega^2` is
            // `M |v_O|^2 + 2 omega (s_x v_O.perp(u) - s_y v_O.u) + I_O omega^2`.
            let o = kin.points[origin];
            let vo = [dq.diff(g, o[0]), dq.diff(g, o[1])];
            let n = perp(g, axis);
            let lin = {
                let v2 = dot(g, vo, vo);
                g.mul(mass, v2)
            };
            let cross = {
                let a = dot(g, vo, n);
                let b = dot(g, vo, axis);
                let sa = g.mul(moment[0], a);
                let sb = g.mul(moment[1], b);
                let c = g.sub(sa, sb);
                let two = g.constant(2.0);
                let w2 = g.mul(two, omega);
                g.mul(w2, c)
            };
            let rot = {
                let w2 = g.square(omega);
                g.mul(inertia, w2)
            };
            let term = g.add(lin, cross);
            let term = g.add(term, rot);
            d11 = g.add(d11, term);
            // The height of the centre of mass times `M`: `M O_y + (R s)_y`.
            let mh = g.mul(mass, o[1]);
            let sx = g.mul(moment[0], axis[1]);
            let sy = g.mul(moment[1], axis[0]);
            let rs = g.add(sx, sy);
            let mh = g.add(mh, rs);
            height = g.add(height, mh);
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
