//! A four-bar with a footplate arm, placed in the target's frame: what the synthesis varies.
//!
//! The design is evaluated through the generated code of
//! [`models::GaitTrainerParametric`] (the GaitTrainer four-bar with every number a runtime
//! field, its crank pivot at the origin and its wrist on the right of `O1 -> O4`):
//!
//! a right-branch design is that model translated by the crank pivot `O0`, a left-branch design
//! its mirror image about the vertical line through `O0` ([`Placement`]: the mirror turns the
//! rocker pivot's offset `(dx, dy)` into `(-dx, dy)`, the arm angle `a` into `-a` and the wrist
//! side left into right).

use crate::driven::{body_lines, Drawing, Driven, Param, Placement, Reported};
use crate::effort::MassModel;
use linkage_sim::{Grashof, GrashofClass, LinkageError, Side, Terms};
use models::{GaitTrainerParametric, GaitTrainerParametricParams};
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
        let d = GaitTrainerParametricParams::default();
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

    /// Where the generated model sits: at the crank pivot, mirrored for a left-branch design.
    fn placement(&self) -> Placement {
        Placement {
            origin: self.crank_pivot,
            mirrored: self.branch == Side::Left,
        }
    }

    /// The generated model that evaluates this design (crank pivot at its origin), with the
    /// slender-bar bodies of `mass`: the design itself for a right-branch design, its mirror
    /// image about the vertical through O0 for a left-branch one (see the module doc).
    pub fn parametric(&self, mass: &MassModel) -> GaitTrainerParametric {
        let s = self.placement().sign();
        let bar = |l| mass.bar(l);
        let (m1, c1, i1) = bar(self.crank);
        let (m2, c2, i2) = bar(self.coupler);
        let (m3, c3, i3) = bar(self.arm);
        let (m4, c4, i4) = bar(self.rocker);
        GaitTrainerParametric::new(GaitTrainerParametricParams {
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
        })
    }

    /// The model the footplate is evaluated with: [`FourBarDesign::parametric`] with the
    /// default mass model (masses do not enter the footplate).
    pub(crate) fn kinematic(&self) -> GaitTrainerParametric {
        self.parametric(&MassModel::default())
    }

    /// The footplate O3 at crank angle `q` (rad), m, through the generated code.
    pub fn footplate(&self, q: f64) -> Result<[f64; 2], LinkageError> {
        self.placement().footplate(&self.kinematic(), q)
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
}

impl Driven for FourBarDesign {
    fn footplate_fn(&self) -> impl Fn(f64) -> Result<[f64; 2], LinkageError> + '_ {
        let (model, at) = (self.kinematic(), self.placement());
        move |q| at.footplate(&model, q)
    }

    fn footplate_batch(&self, q: &[f64], each: impl FnMut(Result<[f64; 2], LinkageError>)) {
        self.placement().footplate_batch(&self.kinematic(), q, each)
    }

    /// Through the generated `terms` of [`FourBarDesign::parametric`], placed.
    fn terms_fn(
        &self,
        mass: &MassModel,
    ) -> impl Fn(f64, f64) -> Result<Terms<f64>, LinkageError> + '_ {
        let (model, at) = (self.parametric(mass), self.placement());
        move |q, qd| at.terms(&model, q, qd)
    }

    fn motion(&self) -> (f64, f64) {
        (self.phase, self.sense)
    }

    fn min_transmission(&self) -> f64 {
        FourBarDesign::min_transmission(self)
    }
}

impl Reported for FourBarDesign {
    const KIND: &'static str = "four-bar";

    /// The design as a `linkage!` entry in mm/deg named `name`, with slender-bar bodies of
    /// `mass` (each bar's mass `kg_per_m * L` at its middle, inertia `m L^2 / 12`; the arm one
    /// body with the coupler), ready to paste into the models file. The crank's sense and
    /// phase, which the models file does not describe, are in the doc comment.
    fn model_rs(&self, name: &str, mass: &MassModel) -> String {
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
        body_lines(
            &mut s,
            mass,
            &[
                ("crank", "O0-O1", self.crank),
                ("coupler", "O1-O2", self.coupler),
                ("coupler", "O2-O3", self.arm),
                ("rocker", "O4-O2", self.rocker),
            ],
        );
        s
    }

    fn parameters(&self) -> Vec<(&'static str, Param)> {
        let n = Param::Num;
        vec![
            ("crank_pivot_x_m", n(self.crank_pivot[0])),
            ("crank_pivot_y_m", n(self.crank_pivot[1])),
            ("rocker_pivot_x_m", n(self.rocker_pivot[0])),
            ("rocker_pivot_y_m", n(self.rocker_pivot[1])),
            ("crank_m", n(self.crank)),
            ("coupler_m", n(self.coupler)),
            ("rocker_m", n(self.rocker)),
            ("arm_m", n(self.arm)),
            ("arm_angle_deg", n(self.arm_angle.to_degrees())),
            ("branch", Param::Side(self.branch)),
            ("sense", n(self.sense)),
            ("phase_deg", n(self.phase.to_degrees())),
        ]
    }

    /// Through the generated pose: the crank, coupler, rocker and the arm's triangle.
    fn drawing(&self, q: f64) -> Option<Drawing> {
        self.placement().drawing(
            &self.kinematic(),
            q,
            &["O0", "O1", "O2", "O4", "", "O1", "O3", "O2"],
            &["O0", "O4"],
        )
    }
}
