//! A four-bar with a footplate arm, placed in the target's frame: what the synthesis varies.
//!
//! The design is evaluated through the generated code of
//! [`models::GaitTrainerParametric`] (the GaitTrainer four-bar with every number a runtime
//! field, its crank pivot at the origin and its wrist on the right of `O1 -> O4`):
//!
//! - a right-branch design is that model translated by the crank pivot `O0`;
//! - a left-branch design is the mirror image of a right-branch one about the vertical line
//!   through `O0` (`x -> 2 x0 - x`, which keeps gravity pointing down): the mirror turns the
//!   rocker pivot's offset `(dx, dy)` into `(-dx, dy)`, the arm angle `a` into `-a`, the wrist
//!   side left into right, and the crank angle `q` into `pi - q`. Its generalised force
//!   follows from the virtual work `tau dq = tau' dq'` with `dq' = -dq`: `tau = -tau'`, which
//!   [`FourBarDesign::terms`] writes out term by term.

use crate::effort::MassModel;
use linkage_sim::{Grashof, GrashofClass, Linkage, LinkageError, Side, Terms};
use models::GaitTrainerParametric;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// A four-bar with a footplate arm, in SI units, placed in the target's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FourBarDesign {
    /// The crank pivot O0, m.
    pub crank_pivot: [f64; 2],
    /// The rocker pivot O4, m.
    pub rocker_pivot: [f64; 2],
    /// O0-O1, m.
    pub crank: f64,
    /// O1-O2, m.
    pub coupler: f64,
    /// O4-O2, m.
    pub rocker: f64,
    /// O2-O3 (the footplate O3), m.
    pub arm: f64,
    /// rad, O2 -> O3 measured (counter-clockwise) from the direction O1 -> O2.
    pub arm_angle: f64,
    /// Side of O2 relative to the directed line O1 -> O4.
    pub branch: Side,
    /// +1: the crank turns counter-clockwise, -1: clockwise.
    pub sense: f64,
    /// Crank angle at `t = 0`, rad (from the +x axis, counter-clockwise).
    pub phase: f64,
}

impl FourBarDesign {
    /// The GaitTrainer of the models file as a design: its pivots and lengths, crank pivot at
    /// the origin, counter-clockwise from phase 0 (place and phase it for a target with
    /// [`crate::constant_speed_fit`]).
    pub fn gait_trainer() -> FourBarDesign {
        let d = GaitTrainerParametric::default();
        FourBarDesign {
            crank_pivot: [0.0, 0.0],
            rocker_pivot: [d.o4x, d.o4y],
            crank: d.l1,
            coupler: d.l2,
            rocker: d.l4,
            arm: d.l3,
            arm_angle: d.arm_angle,
            branch: Side::Right,
            sense: 1.0,
            phase: 0.0,
        }
    }

    /// Whether the design is evaluated as the mirror image of a right-branch model.
    fn mirrored(&self) -> bool {
        self.branch == Side::Left
    }

    /// The generated model that evaluates this design (crank pivot at its origin), with the
    /// slender-bar bodies of `mass`: the design itself for a right-branch design, its mirror
    /// image about the vertical through O0 for a left-branch one (see the module doc).
    pub fn parametric(&self, mass: &MassModel) -> GaitTrainerParametric {
        let s = if self.mirrored() { -1.0 } else { 1.0 };
        let bar = |l: f64| {
            let m = mass.kg_per_m * l;
            (m, l / 2.0, m * l * l / 12.0)
        };
        let (m1, c1, i1) = bar(self.crank);
        let (m2, c2, i2) = bar(self.coupler);
        let (m3, c3, i3) = bar(self.arm);
        let (m4, c4, i4) = bar(self.rocker);
        GaitTrainerParametric {
            o4x: s * (self.rocker_pivot[0] - self.crank_pivot[0]),
            o4y: self.rocker_pivot[1] - self.crank_pivot[1],
            l1: self.crank,
            l2: self.coupler,
            l4: self.rocker,
            l3: self.arm,
            arm_angle: s * self.arm_angle,
            m1,
            c1_along: c1,
            c1_across: 0.0,
            i1,
            m2,
            c2_along: c2,
            c2_across: 0.0,
            i2,
            m3,
            c3_along: c3,
            c3_across: 0.0,
            i3,
            m4,
            c4_along: c4,
            c4_across: 0.0,
            i4,
        }
    }

    /// The model the footplate is evaluated with: [`FourBarDesign::parametric`] with the
    /// default mass model (masses do not enter the footplate).
    fn kinematic(&self) -> GaitTrainerParametric {
        self.parametric(&MassModel::default())
    }

    /// The model's crank angle for the design's crank angle `q`.
    fn model_q(&self, q: f64) -> f64 {
        if self.mirrored() {
            PI - q
        } else {
            q
        }
    }

    /// The design frame's point for the model's point `p`.
    fn place(&self, p: [f64; 2]) -> [f64; 2] {
        let x = if self.mirrored() { -p[0] } else { p[0] };
        [self.crank_pivot[0] + x, self.crank_pivot[1] + p[1]]
    }

    /// The footplate O3 at crank angle `q` (rad), m, through the generated code.
    pub fn footplate(&self, q: f64) -> Result<[f64; 2], LinkageError> {
        Ok(self.place(self.kinematic().footplate(self.model_q(q))?))
    }

    /// [`FourBarDesign::footplate`] with the model built once, for many crank angles.
    pub fn footplate_fn(&self) -> impl Fn(f64) -> Result<[f64; 2], LinkageError> + '_ {
        let model = self.kinematic();
        move |q| Ok(self.place(model.footplate(self.model_q(q))?))
    }

    /// [`FourBarDesign::footplate`] at every `q[i]`, in SIMD lanes through the generated
    /// `footplate_batch`: each result the scalar call's (to a few ulps), each error its own.
    pub fn footplate_batch(&self, q: &[f64]) -> Vec<Result<[f64; 2], LinkageError>> {
        let model_q: Vec<f64> = q.iter().map(|&q| self.model_q(q)).collect();
        let mut out = Vec::with_capacity(q.len());
        self.kinematic()
            .footplate_batch(&model_q, |f| out.push(f.map(|p| self.place(p))));
        out
    }

    /// The crank angle at time `t` (s) for a cycle of `period` s: `phase + sense 2 pi t / T`.
    pub fn crank_angle(&self, t: f64, period: f64) -> f64 {
        self.phase + self.sense * 2.0 * PI * t / period
    }

    /// Every dynamics term at crank angle `q` and speed `qd` in the design's own frame and
    /// crank angle (the footplate placed, its Jacobian and `dJ/dq` with respect to the design's
    /// `q`), with the slender-bar bodies of `mass`, through the generated `terms`.
    pub fn terms(&self, q: f64, qd: f64, mass: &MassModel) -> Result<Terms<f64>, LinkageError> {
        let model = self.parametric(mass);
        if !self.mirrored() {
            let mut t = model.terms(q, qd)?;
            t.footplate = self.place(t.footplate);
            return Ok(t);
        }
        // q' = pi - q, qd' = -qd; x' = -x. P' = P, d11' = d11, dd11 = -dd11', g = -g',
        // c11 = dd11 qd / 2 = c11'(q', qd'); J = dO3/dq = -M J', dJ/dq = M dJ'/dq'.
        let t = model.terms(PI - q, -qd)?;
        Ok(Terms {
            d11: t.d11,
            dd11: -t.dd11,
            c11: t.c11,
            g: -t.g,
            potential: t.potential,
            kinetic: t.kinetic,
            footplate: self.place(t.footplate),
            jacobian: [t.jacobian[0], -t.jacobian[1]],
            jacobian_dq: [-t.jacobian_dq[0], t.jacobian_dq[1]],
        })
    }

    /// The ground link |O0 O4|, m.
    pub fn ground(&self) -> f64 {
        (self.rocker_pivot[0] - self.crank_pivot[0])
            .hypot(self.rocker_pivot[1] - self.crank_pivot[1])
    }

    /// Grashof's class from the four lengths (ground, crank, coupler, rocker):
    /// [`linkage_sim::Grashof::of_lengths`], the rule the four-bar view uses.
    pub fn grashof(&self) -> GrashofClass {
        Grashof::of_lengths(self.ground(), self.crank, self.coupler, self.rocker).class
    }

    /// The smallest and largest transmission angle over a crank turn, rad in [0, pi], in
    /// closed form: the angle at O2 between the coupler and the rocker is extreme where the
    /// crank lies along the ground line, `|O1 O4| = |g - l1|` (smallest) and `g + l1`
    /// (largest), `cos mu = (l2^2 + l4^2 - d^2) / (2 l2 l4)`. NaN where the loop does not
    /// close at such a crank angle (the crank does not turn fully).
    pub fn transmission_range(&self) -> (f64, f64) {
        let (g, l1, l2, l4) = (self.ground(), self.crank, self.coupler, self.rocker);
        let mu = |d: f64| {
            let c = (l2 * l2 + l4 * l4 - d * d) / (2.0 * l2 * l4);
            if (-1.0..=1.0).contains(&c) {
                c.acos()
            } else {
                f64::NAN
            }
        };
        (mu((g - l1).abs()), mu(g + l1))
    }

    /// The worst transmission angle over the turn, rad: `min(mu_min, pi - mu_max)`, the
    /// closest the coupler and rocker come to a straight line either way (what the search
    /// bounds below by `min_transmission_deg`). NaN where the crank does not turn fully.
    pub fn min_transmission(&self) -> f64 {
        let (lo, hi) = self.transmission_range();
        lo.min(PI - hi)
    }

    /// The design as a `linkage!` entry in mm/deg named `name`, with slender-bar bodies of
    /// `mass` (each bar's mass `kg_per_m * L` at its middle, inertia `m L^2 / 12`; the arm one
    /// body with the coupler), ready to paste into the models file. The crank's sense and
    /// phase, which the models file does not describe, are in the doc comment.
    pub fn model_rs(&self, name: &str, mass: &MassModel) -> String {
        let mm = |v: f64| v * 1000.0;
        let side = match self.branch {
            Side::Left => "left",
            Side::Right => "right",
        };
        let sense = if self.sense >= 0.0 {
            "counter-clockwise"
        } else {
            "clockwise"
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "/// Synthesised four-bar: the crank turns {sense} at constant speed, at {} deg at t = 0.",
            self.phase.to_degrees()
        );
        let _ = writeln!(
            s,
            "/// Slender bars of {} kg/m (inertia m L^2 / 12 about the middle).",
            mass.kg_per_m
        );
        let _ = writeln!(s, "pub {name} {{");
        let _ = writeln!(s, "    units(length mm, angle deg, mass kg, inertia kgm2);");
        let [x0, y0] = self.crank_pivot.map(mm);
        let [x4, y4] = self.rocker_pivot.map(mm);
        let _ = writeln!(s, "    ground O0 = ({x0}, {y0});");
        let _ = writeln!(s, "    ground O4 = ({x4}, {y4});");
        let _ = writeln!(s, "    crank O1 = about O0, length {};", mm(self.crank));
        let _ = writeln!(
            s,
            "    dyad O2 = circle(O1, {}) & circle(O4, {}), {side} of O1 -> O4;",
            mm(self.coupler),
            mm(self.rocker)
        );
        let _ = writeln!(
            s,
            "    rigid O3 = from O2, {} at {} from O1 -> O2;",
            mm(self.arm),
            self.arm_angle.to_degrees()
        );
        let _ = writeln!(s, "    footplate O3;");
        for (body, seg, l) in [
            ("crank", "O0-O1", self.crank),
            ("coupler", "O1-O2", self.coupler),
            ("coupler", "O2-O3", self.arm),
            ("rocker", "O4-O2", self.rocker),
        ] {
            let m = mass.kg_per_m * l;
            let _ = writeln!(
                s,
                "    body {body} on {seg}: mass {m}, com at mid, inertia {};",
                m * l * l / 12.0
            );
        }
        s.push_str("}\n");
        s
    }
}
