//! The six-bar the synthesis builds when a four-bar cannot follow the target at constant
//! crank speed: a Watt II chain, a drag link (a Grashof double crank: the ground the shortest
//! link, both cranks turn fully) in front of the path four-bar. The motor turns the drag
//! link's input crank at constant speed; the drag link's output link carries the path
//! four-bar's crank as a rigid point (`O5`, pivoted at the output pivot `O4`), so the path
//! crank turns fully at the varying speed of the drag link's output: the timing a constant
//! speed cannot give. Evaluated through the generated [`models::WattSixBarParametric`].
//!
//! The footplate still runs on a four-bar coupler curve, so the six-bar's shape error is
//! bounded below by the best four-bar's ([`crate::minimise_shape`]); what it gains is the
//! timed error, which it brings towards that shape error.
//!
//! **Constraints** ([`check_feasible_six_bar`], which names the first one a design breaks):
//! the path four-bar a Grashof crank-rocker within the transmission, link and footprint bounds
//! exactly as [`crate::search::check_feasible`]; the drag link a Grashof double crank with its
//! transmission angle (between coupler and output) within
//! `[mu0, 180 - mu0]` over the turn (closed form, [`FourBarDesign::min_transmission`] of the
//! drag link as a four-bar), its input crank, coupler and output link within the link bounds,
//! its input pivot in the footprint. Both dyads are on the same side (the models-file entry
//! has both on the right; a left design is its mirror image): the grammar has no parameter
//! for a dyad's side, so the mixed pairs would need a second entry.
//!
//! **Search** ([`synthesize_six_bar`]): the four-bar synthesis with a part of the budget; the
//! path four-bar fitted on its shape from the best of its designs ([`crate::minimise_shape`]),
//! which gives the path crank's angle at each target sample; the drag link's input -> output
//! angle function fitted to that profile (Levenberg-Marquardt on the angle differences from
//! seeded random drag links, the path four-bar held), where that profile turns exactly once
//! (on the stride it does not: the shape fit reaches some target points by skipping back
//! along its curve); then Levenberg-Marquardt on the whole six-bar's timed path error from the
//! best angle fits and, in short runs, from the four-bar's best distinct timed designs behind
//! many seeded random drag links (most lead nowhere on the stride, so many short runs find more
//! than a few long ones); a polish of the best and the weighted torque sweep for the front, as
//! for the four-bar. The
//! reported design is the one with the smallest timed error of all refined. The whole search
//! runs [`RESTARTS`] times with seeds drawn from the run's, in parallel (`rayon`), and the
//! best of them is reported: on the stride, seeds 1-10, one search missed the shape target in
//! 3 (two on a four-bar curve 11.6 mm from it), the best of four in none.

use crate::design::FourBarDesign;
use crate::driven::{body_lines, Drawing, Driven, Param, Placement, Reported};
use crate::effort::MassModel;
use crate::evaluate::{check_inputs, evaluate, SynthError};
use crate::search::{
    bounded, check_config, check_feasible, check_links, check_loop, check_pivots, front,
    non_dominated, refine_timed, synthesize, DesignSpace, Infeasible, Objective, Refined, Run,
    SearchConfig, SearchResult, Space,
};
use crate::shape_fit::minimise_shape;
use crate::Target;
use linkage_sim::{GrashofClass, Linkage, LinkageError, PoseView, Side, Terms};
use models::{WattSixBarParametric, WattSixBarParametricParams};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::time::Instant;

/// A Watt II six-bar, in SI units, placed in the target's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SixBarDesign {
    /// The path four-bar: its crank pivot is the drag link's output pivot `O4`, its crank
    /// `O4`-`O5` is fixed to the drag link's output link, its footplate is the design's, its
    /// branch the side of both dyads. Its sense and phase are not used: its crank follows
    /// the drag link.
    pub path: FourBarDesign,
    /// The drag link's input pivot `O0` (the motor), m.
    pub input_pivot: [f64; 2],
    /// `O0`-`O1`, the drag link's input crank, m.
    pub input_crank: f64,
    /// `O1`-`O2`, m.
    pub drag_coupler: f64,
    /// `O4`-`O2`, the drag link's output link, m.
    pub output_link: f64,
    /// rad, the path crank `O4 -> O5` from the output link `O4 -> O2`.
    pub offset: f64,
    /// +1: the input crank turns counter-clockwise, -1: clockwise.
    pub sense: f64,
    /// The input crank's angle at `t = 0`, rad.
    pub phase: f64,
}

impl SixBarDesign {
    /// Where the generated model sits: at the input pivot, mirrored for a left design.
    fn placement(&self) -> Placement {
        Placement {
            origin: self.input_pivot,
            mirrored: self.path.branch == Side::Left,
        }
    }

    /// The drag link as a four-bar (ground `O0`-`O4`, crank the input crank, rocker the output
    /// link, on the path's branch): its Grashof class and transmission angles.
    pub fn drag_link(&self) -> FourBarDesign {
        FourBarDesign {
            crank_pivot: self.input_pivot,
            rocker_pivot: self.path.crank_pivot,
            crank: self.input_crank,
            coupler: self.drag_coupler,
            rocker: self.output_link,
            arm: 0.0,
            arm_angle: 0.0,
            branch: self.path.branch,
            sense: self.sense,
            phase: self.phase,
        }
    }

    /// The generated model that evaluates this design (input pivot at its origin, mirrored
    /// for a left design, see [`Placement`]) with the slender-bar bodies of `mass`: the one
    /// place a six-bar model is built.
    pub fn parametric(&self, mass: &MassModel) -> WattSixBarParametric {
        let at = self.placement();
        let s = at.sign();
        let p = &self.path;
        let rel = |q: [f64; 2]| [s * (q[0] - at.origin[0]), q[1] - at.origin[1]];
        let [o4x, o4y] = rel(p.crank_pivot);
        let [o7x, o7y] = rel(p.rocker_pivot);
        let (m1, _, i1) = mass.bar(self.input_crank);
        let (m2, _, i2) = mass.bar(self.drag_coupler);
        let (m3, _, i3) = mass.bar(self.output_link);
        let (m4, _, i4) = mass.bar(p.crank);
        let (m5, _, i5) = mass.bar(p.coupler);
        let (m6, _, i6) = mass.bar(p.arm);
        let (m7, _, i7) = mass.bar(p.rocker);
        WattSixBarParametric::new(WattSixBarParametricParams {
            o4x,
            o4y,
            o7x,
            o7y,
            a: self.input_crank,
            b: self.drag_coupler,
            c: self.output_link,
            l1: p.crank,
            delta: s * self.offset,
            l2: p.coupler,
            l4: p.rocker,
            l3: p.arm,
            arm_angle: s * p.arm_angle,
            m1,
            i1,
            m2,
            i2,
            m3,
            i3,
            m4,
            i4,
            m5,
            i5,
            m6,
            i6,
            m7,
            i7,
        })
    }

    /// The model the kinematics are evaluated with: [`SixBarDesign::parametric`] with the
    /// default mass model (masses do not enter the kinematics).
    fn kinematic(&self) -> WattSixBarParametric {
        self.parametric(&MassModel::default())
    }

    /// The footplate F at input crank angle `q` (rad), m, through the generated code.
    pub fn footplate(&self, q: f64) -> Result<[f64; 2], LinkageError> {
        self.placement().footplate(&self.kinematic(), q)
    }

    /// The path crank's angle (of `O4 -> O5`, rad in (-pi, pi]) at input crank angle `q`,
    /// through the generated pose.
    pub fn path_crank_angle(&self, q: f64) -> Result<f64, LinkageError> {
        path_crank_angle(&self.placement(), &self.kinematic(), q)
    }
}

/// The path crank's angle of `model` placed by `at` at input crank angle `q`.
fn path_crank_angle(
    at: &Placement,
    model: &WattSixBarParametric,
    q: f64,
) -> Result<f64, LinkageError> {
    let pose = model.pose(at.model_q(q))?;
    let point = |n: &str| at.place(pose.point(n).expect("the model has O4 and O5"));
    let (o4, o5) = (point("O4"), point("O5"));
    Ok((o5[1] - o4[1]).atan2(o5[0] - o4[0]))
}

impl Driven for SixBarDesign {
    fn footplate_fn(&self) -> impl Fn(f64) -> Result<[f64; 2], LinkageError> + '_ {
        let (model, at) = (self.kinematic(), self.placement());
        move |q| at.footplate(&model, q)
    }

    fn footplate_batch(&self, q: &[f64], each: impl FnMut(Result<[f64; 2], LinkageError>)) {
        self.placement().footplate_batch(&self.kinematic(), q, each)
    }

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

    /// The smaller of the path four-bar's and the drag link's, both in closed form.
    fn min_transmission(&self) -> f64 {
        self.path
            .min_transmission()
            .min(self.drag_link().min_transmission())
    }
}

impl Reported for SixBarDesign {
    const KIND: &'static str = "six-bar";

    /// A Watt II entry (mm, deg), slender-bar bodies: the drag link's output link and the
    /// path crank one body, the path coupler and the footplate arm one body.
    fn model_rs(&self, name: &str, mass: &MassModel) -> String {
        let mm = |v: f64| v * 1000.0;
        let p = &self.path;
        let side = match p.branch {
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
            "/// Synthesised Watt II six-bar (a drag link driving the path four-bar's crank): the input crank turns {sense} at constant speed, at {} deg at t = 0.",
            self.phase.to_degrees()
        );
        let _ = writeln!(
            s,
            "/// Slender bars of {} kg/m (inertia m L^2 / 12 about the middle).",
            mass.kg_per_m
        );
        let _ = writeln!(s, "pub {name} {{");
        let _ = writeln!(s, "    units(length mm, angle deg, mass kg, inertia kgm2);");
        for (n, at) in [
            ("O0", self.input_pivot),
            ("O4", p.crank_pivot),
            ("O7", p.rocker_pivot),
        ] {
            let _ = writeln!(s, "    ground {n} = ({}, {});", mm(at[0]), mm(at[1]));
        }
        let _ = writeln!(
            s,
            "    crank O1 = about O0, length {};",
            mm(self.input_crank)
        );
        let _ = writeln!(
            s,
            "    dyad O2 = circle(O1, {}) & circle(O4, {}), {side} of O1 -> O4;",
            mm(self.drag_coupler),
            mm(self.output_link)
        );
        let _ = writeln!(
            s,
            "    rigid O5 = from O4, {} at {} from O4 -> O2;",
            mm(p.crank),
            self.offset.to_degrees()
        );
        let _ = writeln!(
            s,
            "    dyad O6 = circle(O5, {}) & circle(O7, {}), {side} of O5 -> O7;",
            mm(p.coupler),
            mm(p.rocker)
        );
        let _ = writeln!(
            s,
            "    rigid F = from O6, {} at {} from O5 -> O6;",
            mm(p.arm),
            p.arm_angle.to_degrees()
        );
        let _ = writeln!(s, "    footplate F;");
        body_lines(
            &mut s,
            mass,
            &[
                ("crank", "O0-O1", self.input_crank),
                ("drag", "O1-O2", self.drag_coupler),
                ("output", "O4-O2", self.output_link),
                ("output", "O4-O5", p.crank),
                ("coupler", "O5-O6", p.coupler),
                ("coupler", "O6-F", p.arm),
                ("rocker", "O7-O6", p.rocker),
            ],
        );
        s
    }

    fn parameters(&self) -> Vec<(&'static str, Param)> {
        let n = Param::Num;
        let p = &self.path;
        vec![
            ("input_pivot_x_m", n(self.input_pivot[0])),
            ("input_pivot_y_m", n(self.input_pivot[1])),
            ("input_crank_m", n(self.input_crank)),
            ("drag_coupler_m", n(self.drag_coupler)),
            ("output_link_m", n(self.output_link)),
            ("offset_deg", n(self.offset.to_degrees())),
            ("crank_pivot_x_m", n(p.crank_pivot[0])),
            ("crank_pivot_y_m", n(p.crank_pivot[1])),
            ("rocker_pivot_x_m", n(p.rocker_pivot[0])),
            ("rocker_pivot_y_m", n(p.rocker_pivot[1])),
            ("crank_m", n(p.crank)),
            ("coupler_m", n(p.coupler)),
            ("rocker_m", n(p.rocker)),
            ("arm_m", n(p.arm)),
            ("arm_angle_deg", n(p.arm_angle.to_degrees())),
            ("branch", Param::Side(p.branch)),
            ("sense", n(self.sense)),
            ("phase_deg", n(self.phase.to_degrees())),
        ]
    }

    /// Through the generated pose: the drag link, its output link with the path crank, the
    /// path four-bar and the footplate's triangle.
    fn drawing(&self, q: f64) -> Option<Drawing> {
        self.placement().drawing(
            &self.kinematic(),
            q,
            &[
                "O0", "O1", "O2", "O4", "O5", "O2", "", "O5", "O6", "O7", "", "O5", "F", "O6",
            ],
            &["O0", "O4", "O7"],
        )
    }
}

/// Whether `d` meets every constraint of `config` (see the module doc):
/// [`check_feasible_six_bar`] finds none broken.
pub fn feasible_six_bar(d: &SixBarDesign, config: &SearchConfig) -> bool {
    check_feasible_six_bar(d, config).is_ok()
}

/// The first constraint of `config` that `d` breaks, recomputed from its lengths, in this
/// order: the path four-bar's ([`check_feasible`]), the drag link a Grashof double crank
/// within the transmission bound, its input crank, coupler and output link within the link
/// bounds, its input pivot in the footprint.
pub fn check_feasible_six_bar(d: &SixBarDesign, config: &SearchConfig) -> Result<(), Infeasible> {
    check_feasible(&d.path, config)?;
    check_loop(
        "drag link",
        &d.drag_link(),
        GrashofClass::DoubleCrank,
        config,
    )?;
    check_links(
        &[
            ("input_crank", d.input_crank),
            ("drag_coupler", d.drag_coupler),
            ("output_link", d.output_link),
        ],
        config,
    )?;
    check_pivots(&[("input_pivot", d.input_pivot)], config)
}

/// Unknowns of a six-bar: the path four-bar's ten (its phase the input crank's), then the
/// input crank, the drag link's three other lengths (as [`Space::lengths`] next to the input
/// crank: ground, coupler, output), the ground's direction and the path crank's offset.
const DIM: usize = 16;
/// Penalty residuals: the path's six link bounds, the drag coupler's and output link's four,
/// the input pivot's four footprint bounds.
const PENALTIES: usize = 14;

/// The six-bar's parametrisation: the path four-bar's [`Space`] (whose branch and sense are
/// the six-bar's) and the link bounds.
struct SixSpace {
    path: Space,
    lo: [f64; 2],
    hi: [f64; 2],
    min_link: f64,
    max_link: f64,
}

impl SixSpace {
    fn new(config: &SearchConfig, branch: Side, sense: f64) -> SixSpace {
        SixSpace {
            path: Space::new(config, branch, sense),
            lo: config.footprint[0],
            hi: config.footprint[1],
            min_link: config.min_link,
            max_link: config.max_link,
        }
    }

    fn decode(&self, z: &[f64]) -> SixBarDesign {
        let path = self.path.decode(&z[..10]);
        let a = bounded(z[10], self.min_link, self.max_link);
        // The drag link's transmission extremes are where the distance O1 O4 is a - g and
        // a + g: the crank-rocker's with the roles of ground and crank swapped.
        let [g, b, c] = self.path.lengths(a, &z[11..14]);
        let o4 = path.crank_pivot;
        SixBarDesign {
            input_pivot: [o4[0] + g * z[14].cos(), o4[1] + g * z[14].sin()],
            input_crank: a,
            drag_coupler: b,
            output_link: c,
            offset: z[15],
            sense: path.sense,
            phase: path.phase,
            path,
        }
    }

    /// The penalties of `d` into `out` ([`PENALTIES`]).
    fn penalties(&self, d: &SixBarDesign, out: &mut [f64]) {
        let (path, rest) = out.split_at_mut(6);
        self.path.penalties(&d.path, path);
        let (links, pivot) = rest.split_at_mut(4);
        self.path
            .link_penalties(&[d.drag_coupler, d.output_link], links);
        for k in 0..2 {
            pivot[2 * k] = crate::search::PENALTY * (self.lo[k] - d.input_pivot[k]).max(0.0);
            pivot[2 * k + 1] = crate::search::PENALTY * (d.input_pivot[k] - self.hi[k]).max(0.0);
        }
    }
}

impl DesignSpace for SixSpace {
    type Design = SixBarDesign;
    const DIM: usize = DIM;
    const PENALTIES: usize = PENALTIES;
    fn decode(&self, z: &[f64]) -> SixBarDesign {
        SixSpace::decode(self, z)
    }
    fn penalties(&self, d: &SixBarDesign, out: &mut [f64]) {
        SixSpace::penalties(self, d, out)
    }
}

/// The drag link's fit to a crank-angle profile: the path four-bar held (`z[..9]`), the
/// input phase and the drag link (`z[9..]`) varied, the residuals the path crank's angle at
/// each target time minus the profile's (wrapped to (-pi, pi]) and the drag link's penalties.
struct AngleFit<'a, 'r> {
    run: &'a Run<'r>,
    space: &'a SixSpace,
    path: &'a [f64],
    profile: &'a [f64],
}

impl AngleFit<'_, '_> {
    fn full(&self, z: &[f64]) -> Vec<f64> {
        self.path.iter().chain(z).copied().collect()
    }
}

impl Objective for AngleFit<'_, '_> {
    fn dim(&self) -> usize {
        DIM - 9
    }

    fn rows(&self) -> usize {
        self.profile.len() + PENALTIES
    }

    /// One pose per sample.
    fn cost(&self) -> usize {
        2
    }

    fn residuals(&self, z: &[f64], out: &mut [f64]) -> Option<()> {
        let d = self.space.decode(&self.full(z));
        let (at, model) = (d.placement(), d.kinematic());
        let (angles, pen) = out.split_at_mut(self.profile.len());
        for ((o, t), phi) in angles.iter_mut().zip(&self.run.target.t).zip(self.profile) {
            let psi = path_crank_angle(&at, &model, d.crank_angle(*t, self.run.period)).ok()?;
            *o = wrap(psi - phi);
        }
        self.space.penalties(&d, pen);
        Some(())
    }
}

/// `a` wrapped into (-pi, pi].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI {
        w - TAU
    } else {
        w
    }
}

/// The sense in which `profile` (angles at successive samples of one cycle) turns once: +1,
/// -1, or `None` when it does not turn exactly once.
fn turn_sense(profile: &[f64]) -> Option<f64> {
    let n = profile.len();
    let total: f64 = (0..n)
        .map(|i| wrap(profile[(i + 1) % n] - profile[i]))
        .sum();
    let turns = (total / TAU).round();
    (turns.abs() == 1.0).then_some(turns)
}

/// The best distinct timed four-bar designs that also start the six-bar's refinement, each
/// behind `DRAG_VARIANTS` random drag links, each refined with LM patience `DRAG_PATIENCE`
/// (on the stride, seeds 1-10: 6 variants at patience 30 reached 6 mm in 2 of 6 seeds, 48 at
/// patience 3 in 7 of 10).
const FOUR_BAR_STARTS: usize = 8;
const DRAG_VARIANTS: usize = 48;
const DRAG_PATIENCE: usize = 3;
/// Shape fits from the best distinct four-bar designs.
const SHAPE_STARTS: usize = 16;
/// Random drag links fitted to the shape fit's profile, and the best of them refined whole.
const DRAG_STARTS: usize = 48;
const DRAG_KEPT: usize = 6;

/// The smallest budget a six-bar search accepts: the four-bar stage then has 3000
/// evaluations (at 1200, three times the four-bar's own minimum, it found nothing within the
/// constraints on the stride with seed 3).
pub const MIN_BUDGET: usize = 10 * crate::search::MIN_BUDGET;

/// Independent searches a six-bar synthesis runs, each with the whole budget and its own seed
/// (on the stride, seeds 1-10: one search met both targets in 7 of 10).
pub const RESTARTS: usize = 4;

/// Finds the Watt II six-bar whose footplate follows `target` at constant input crank speed
/// best within `config`'s constraints (see the module doc); `load` and `mass` size the
/// motor. [`RESTARTS`] independent searches, each with `config.budget` evaluations and a seed
/// drawn from `config.seed`, run on rayon's threads; the result is the one with the smallest
/// timed error (the first of equals) with its refined designs, its front merged with the
/// others', the evaluations summed: the same for a seed whatever the number of threads.
/// `progress` receives each search's lines once all have ended, in their order.
pub fn synthesize_six_bar(
    target: &Target,
    load: &[[f64; 2]],
    mass: &MassModel,
    config: &SearchConfig,
    progress: &mut dyn FnMut(&str),
) -> Result<SearchResult<SixBarDesign>, SynthError> {
    check_inputs(target, load)?;
    check_config(config)?;
    if config.budget < MIN_BUDGET {
        return Err(SynthError::Config {
            name: "budget",
            value: config.budget.to_string(),
            reason: format!("a six-bar needs at least {MIN_BUDGET} evaluations"),
        });
    }
    let start = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let configs: Vec<SearchConfig> = (0..RESTARTS)
        .map(|_| SearchConfig {
            seed: rng.next_u64(),
            ..config.clone()
        })
        .collect();
    let runs: Vec<_> = configs
        .par_iter()
        .map(|c| {
            let mut lines = Vec::new();
            let result = search(target, load, mass, c, &mut |l: &str| {
                lines.push(l.to_string())
            });
            (lines, result)
        })
        .collect();
    let mut ok = Vec::new();
    let mut failed = None;
    for (k, (lines, result)) in runs.into_iter().enumerate() {
        for l in lines {
            progress(&format!("search {}/{RESTARTS}: {l}", k + 1));
        }
        match result {
            Ok(r) => ok.push(r),
            Err(e) => failed = failed.or(Some(e)),
        }
    }
    let evaluations = ok.iter().map(|r| r.evaluations).sum();
    let Some(best) = (0..ok.len()).min_by(|&a, &b| {
        (ok[a].evaluation.timed_rms)
            .total_cmp(&ok[b].evaluation.timed_rms)
            .then(a.cmp(&b))
    }) else {
        return Err(failed.expect("no search succeeded, so one failed"));
    };
    let points = ok.iter().flat_map(|r| r.pareto.iter().cloned()).collect();
    let best = ok.swap_remove(best);
    progress(&format!(
        "best of {RESTARTS} searches: {:.2} mm RMS timed ({evaluations} evaluations, {:.2} s)",
        1000.0 * best.evaluation.timed_rms,
        start.elapsed().as_secs_f64()
    ));
    Ok(SearchResult {
        pareto: non_dominated(points),
        evaluations,
        wall_s: start.elapsed().as_secs_f64(),
        ..best
    })
}

/// One search of [`synthesize_six_bar`] with `config`'s seed and budget (the module doc's
/// steps): the four-bar synthesis it starts from has 30 % of the budget, the shape fit 10 %.
fn search(
    target: &Target,
    load: &[[f64; 2]],
    mass: &MassModel,
    config: &SearchConfig,
    progress: &mut dyn FnMut(&str),
) -> Result<SearchResult<SixBarDesign>, SynthError> {
    let start = Instant::now();
    let four_config = SearchConfig {
        budget: config.budget * 3 / 10,
        ..config.clone()
    };
    let four = synthesize(target, load, mass, &four_config, progress)?;
    let starts = distinct(&four.designs, SHAPE_STARTS);
    let shape = minimise_shape(target, config, &starts, config.budget / 10, progress)?;
    let spent = four.evaluations + shape.evaluations;
    progress(&format!(
        "path four-bar on shape: {:.2} mm RMS ({spent} evaluations, {:.2} s)",
        1000.0 * shape.shape_rms,
        start.elapsed().as_secs_f64()
    ));
    let run = Run::new(target, load, mass, config.budget.saturating_sub(spent));
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let spaces = [
        SixSpace::new(config, Side::Right, 1.0),
        SixSpace::new(config, Side::Right, -1.0),
        SixSpace::new(config, Side::Left, 1.0),
        SixSpace::new(config, Side::Left, -1.0),
    ];
    let space_of =
        |branch: Side, sense: f64| 2 * usize::from(branch == Side::Left) + usize::from(sense < 0.0);
    let mut seeds: Vec<(f64, usize, Vec<f64>)> = Vec::new();
    // The drag link for the shape fit's profile.
    run.stage(run_share(&run, 1, 4));
    if let Some(sense) = turn_sense(&shape.angles) {
        let si = space_of(shape.design.branch, sense);
        let space = &spaces[si];
        let path_z = space.path.encode(&shape.design)[..9].to_vec();
        let fit = AngleFit {
            run: &run,
            space,
            path: &path_z,
            profile: &shape.angles,
        };
        for _ in 0..DRAG_STARTS {
            if run.stage_done() {
                break;
            }
            let mut z: Vec<f64> = (0..DIM - 9).map(|_| rng.random_range(-PI..PI)).collect();
            // The offset that makes the mean angle difference zero.
            let mut r = vec![0.0; fit.rows()];
            if fit.residuals(&z, &mut r).is_none() {
                continue;
            }
            let n = shape.angles.len();
            let mean = r[..n].iter().sum::<f64>() / n as f64;
            z[DIM - 10] -= mean;
            if let Some((cost, zf)) = crate::search::refine(&run, &fit, &z, 30) {
                seeds.push((cost, si, fit.full(&zf)));
            }
        }
        seeds.sort_by(|a, b| a.0.total_cmp(&b.0));
        seeds.truncate(DRAG_KEPT);
        if let Some(best) = seeds.first() {
            progress(&format!(
                "drag link on the profile: {:.2} deg RMS ({} evaluations, {:.2} s)",
                (best.0 / shape.angles.len() as f64).sqrt().to_degrees(),
                spent + run.evaluations.get(),
                start.elapsed().as_secs_f64()
            ));
        }
    } else {
        progress(
            "the shape fit's crank-angle profile does not turn once: no drag link fitted to it",
        );
    }
    // The best timed four-bars behind random drag links, each offset so that the path
    // crank is where the four-bar's was at t = 0; one drag link for each four-bar in turn, so
    // that a stage that runs out of budget has tried every four-bar alike.
    let fours = distinct(&four.designs, FOUR_BAR_STARTS);
    for _ in 0..DRAG_VARIANTS {
        for d in &fours {
            let si = space_of(d.branch, d.sense);
            let mut z = spaces[si].path.encode(d);
            z.extend((0..DIM - 10).map(|_| rng.random_range(-PI..PI)));
            let six = spaces[si].decode(&z);
            let Ok(psi) = six.path_crank_angle(d.crank_angle(0.0, 1.0)) else {
                continue;
            };
            z[DIM - 1] = wrap(z[DIM - 1] + d.phase - psi);
            seeds.push((f64::INFINITY, si, z));
        }
    }
    let mut refined: Vec<Refined<SixBarDesign>> = Vec::new();
    let push = |mut z: Vec<f64>, si: usize, refined: &mut Vec<Refined<SixBarDesign>>| {
        // The angles (arm, phase, offset) wrapped: the same design.
        z[8] = wrap(z[8]);
        z[9] = z[9].rem_euclid(TAU);
        z[DIM - 1] = wrap(z[DIM - 1]);
        let d = spaces[si].decode(&z);
        if feasible_six_bar(&d, config) {
            run.push_refined(d, z, si, refined);
        }
    };
    run.stage(run_share(&run, 1, 2));
    for (_, si, z) in &seeds {
        if run.stage_done() {
            break;
        }
        if let Some((_, z)) = refine_timed(&run, &spaces[*si], z, 0.0, DRAG_PATIENCE) {
            push(z, *si, &mut refined);
        }
    }
    let best_rms = |r: &[Refined<SixBarDesign>]| best_of(r).map_or(f64::NAN, |b| b.timed_rms);
    progress(&format!(
        "six-bar refined from {} starts: best {:.2} mm RMS timed ({} evaluations, {:.2} s)",
        seeds.len(),
        1000.0 * best_rms(&refined),
        spent + run.evaluations.get(),
        start.elapsed().as_secs_f64()
    ));
    // Polish the best few, then the weighted-sum sweep towards less torque from the best.
    let mut order: Vec<usize> = (0..refined.len()).collect();
    order.sort_by(|&a, &c| refined[a].timed_rms.total_cmp(&refined[c].timed_rms));
    let chosen: Vec<(usize, Vec<f64>)> = order
        .iter()
        .take(4)
        .map(|&i| (refined[i].space, refined[i].z.clone()))
        .collect();
    run.stage(run_share(&run, 4, 5));
    for (si, z0) in chosen {
        if let Some((_, z)) = refine_timed(&run, &spaces[si], &z0, 0.0, 200) {
            push(z, si, &mut refined);
        }
    }
    let best = best_of(&refined).ok_or(SynthError::NoFeasibleDesign {
        evaluations: spent + run.evaluations.get(),
    })?;
    let (si, mut z) = (best.space, best.z.clone());
    let base = best.timed_rms / best.torque_rms.max(1e-9);
    progress(&format!(
        "six-bar polished: best {:.2} mm RMS timed, {:.1} N m RMS torque ({} evaluations, {:.2} s)",
        1000.0 * best.timed_rms,
        best.torque_rms,
        spent + run.evaluations.get(),
        start.elapsed().as_secs_f64()
    ));
    run.stage(usize::MAX);
    for k in [0.05, 0.2, 0.5, 1.0, 2.0, 5.0] {
        if let Some((_, zn)) = refine_timed(&run, &spaces[si], &z, base * f64::sqrt(k), 60) {
            push(zn.clone(), si, &mut refined);
            z = zn;
        }
    }
    // The reported design: the smallest timed error, the sweep's designs included.
    refined.sort_by(|a, c| a.timed_rms.total_cmp(&c.timed_rms));
    let best = refined[0].design;
    let evaluation = evaluate(&best, target, load, mass)?;
    Ok(SearchResult {
        best,
        evaluation,
        pareto: front(&refined),
        designs: refined.iter().map(|r| r.design).collect(),
        evaluations: spent + run.evaluations.get(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The first `n` of `designs` that differ from every one taken before by more than 1 mm in a
/// pivot or a length, or 1e-3 rad in the arm's angle or the phase, or in branch or sense: the
/// local stages of a four-bar search end on few designs, each many times over, and duplicate
/// starts would leave the others untried (on the stride the four-bar's best two designs, one
/// on each branch, fill the first eight places in turn, depending on the seed).
fn distinct(designs: &[FourBarDesign], n: usize) -> Vec<FourBarDesign> {
    let same = |a: &FourBarDesign, b: &FourBarDesign| {
        let lengths = [
            (a.crank_pivot[0], b.crank_pivot[0]),
            (a.crank_pivot[1], b.crank_pivot[1]),
            (a.rocker_pivot[0], b.rocker_pivot[0]),
            (a.rocker_pivot[1], b.rocker_pivot[1]),
            (a.crank, b.crank),
            (a.coupler, b.coupler),
            (a.rocker, b.rocker),
            (a.arm, b.arm),
        ];
        let angles = [(a.arm_angle, b.arm_angle), (a.phase, b.phase)];
        a.branch == b.branch
            && a.sense == b.sense
            && lengths.iter().all(|(x, y)| (x - y).abs() <= 1e-3)
            && angles.iter().all(|(x, y)| wrap(x - y).abs() <= 1e-3)
    };
    let mut taken: Vec<FourBarDesign> = Vec::new();
    for d in designs {
        if taken.len() == n {
            break;
        }
        if !taken.iter().any(|t| same(t, d)) {
            taken.push(*d);
        }
    }
    taken
}

/// `num / den` of what `run` has left.
fn run_share(run: &Run, num: usize, den: usize) -> usize {
    run.left() * num / den
}

/// The refined design with the smallest timed path error.
fn best_of<D>(refined: &[Refined<D>]) -> Option<&Refined<D>> {
    refined
        .iter()
        .min_by(|a, b| a.timed_rms.total_cmp(&b.timed_rms))
}
