//! The synthesis: the four-bar whose footplate follows a target at constant crank speed,
//! within the constraints, and the front of path error against motor effort.
//!
//! **Parametrisation.** For each assembly branch and crank sense the design is ten unbounded
//! numbers `z`, mapped onto the feasible set so that every design the search sees is a Grashof
//! crank-rocker whose crank turns fully with the transmission angle within
//! `[mu0, 180 - mu0]` (`mu0 = min_transmission_deg`): both ground pivots in the footprint
//! (`v = lo + (hi - lo) (1 + sin z) / 2`, MINUIT's bounded transform), the crank `l1 = s1 g`
//! with `s1 <= (1 - sin mu0) / cos mu0` (0.52 at 35 deg), the coupler and rocker
//! `(l2, l4) = r (cos b, sin b)` with `sin 2b >= 2 s1 / (cos mu0 (1 + s1^2))` and `r` between
//! `(g + l1) / sqrt(1 + cos mu0 sin 2b)` and `(g - l1) / sqrt(1 - cos mu0 sin 2b)` (the two
//! transmission extremes, where the crank lies along the ground line), the arm in
//! `[min_link, max_link]`, the arm angle and the phase free. With `l1 < g` and the loop closing
//! at both extremes the crank is the shortest link and the linkage a crank-rocker (Grashof).
//! The crank, coupler and rocker bounds are penalty residuals (weight 1000 per m, against
//! bounds 0.1 mm inside the configured ones, so that the small violation a quadratic penalty
//! leaves still keeps the configured bound); every reported design is checked exactly.
//!
//! **Objective.** The timed path error: least squares over the `2 n` residuals
//! `footplate(phase + sense w t_i) - target_i`.
//!
//! **Global stage.** Random shapes from a seeded ChaCha8 generator (`rand_chacha`: portable,
//! the same stream on every platform), each evaluated once on a grid of `n` crank angles; the
//! best phase for both senses is the best cyclic shift of that grid against the target
//! (a cross-correlation) and the best placement the centroid match, both in closed form, so
//! that one footplate pass scores a whole family of designs. The score is the local stage's
//! objective at the start, on a subset of the samples: the path residuals and the link
//! bounds' penalties (without them a target shrunk to a point kept starts whose crank was a
//! few mm long, far outside the bounds).
//!
//! **Local stage.** The best shapes start Levenberg-Marquardt (`levenberg-marquardt`, a port
//! of MINPACK's `lmder` on nalgebra 0.34, the workspace's version) with a forward-difference
//! Jacobian; the best few are polished with a longer patience. LM suits the objective: it is a
//! small dense least-squares problem (10 unknowns, ~240 residuals) whose residuals are cheap
//! and smooth, where a Gauss-Newton model converges quadratically near a zero-residual fit
//! (exact recovery) and the trust region keeps far starts stable.
//!
//! **Front.** Every refined design's RMS torque (timed motion, measured load, slender bars),
//! plus a weighted-sum sweep from the best (`timed residuals + w tau_i`), reduced to the
//! non-dominated set.
//!
//! One *evaluation* is one pass of the generated code over the `n` target samples (or the `n`
//! grid angles): a residual vector, one column of a finite-difference Jacobian, one shape scored
//! by the global stage, or one torque profile. Deterministic: one thread, a seeded stream.

use crate::design::FourBarDesign;
use crate::driven::Driven;
use crate::effort::MassModel;
use crate::evaluate::{check_inputs, evaluate, timed_footplates, Evaluation, SynthError};
use crate::Target;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use linkage_sim::{GrashofClass, Side};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::{Cell, RefCell};
use std::f64::consts::{PI, TAU};
use std::time::Instant;
use thiserror::Error;

/// The search's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchConfig {
    /// Seed of the random starts: the same seed gives the same result.
    pub seed: u64,
    /// The most objective evaluations of one search (one evaluation: the footplate at every
    /// target sample); a six-bar synthesis runs [`crate::six_bar::RESTARTS`] searches.
    pub budget: usize,
    /// The worst transmission angle allowed over the turn, degrees (the angle at O2 must stay
    /// within [min, 180 - min]).
    pub min_transmission_deg: f64,
    /// Shortest crank, coupler, rocker and arm, m.
    pub min_link: f64,
    /// Longest crank, coupler, rocker and arm, m.
    pub max_link: f64,
    /// The box both ground pivots must lie in, in the target's frame: min corner, max corner, m.
    pub footprint: [[f64; 2]; 2],
}

impl Default for SearchConfig {
    /// Seed 1, 200 000 evaluations, 35 deg, links 0.05 to 1.0 m, pivots in x -1.0 to 1.0 m and
    /// y -1.6 to 0.0 m (the hip at the origin, below it).
    fn default() -> Self {
        SearchConfig {
            seed: 1,
            budget: 200_000,
            min_transmission_deg: 35.0,
            min_link: 0.05,
            max_link: 1.0,
            footprint: [[-1.0, -1.6], [1.0, 0.0]],
        }
    }
}

/// One design of the front of timed path error against RMS torque.
#[derive(Clone, Debug, PartialEq)]
pub struct ParetoPoint<D = FourBarDesign> {
    pub design: D,
    /// Timed path RMS, m.
    pub timed_rms: f64,
    /// RMS crank torque, N m.
    pub torque_rms: f64,
}

/// What a synthesis found.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchResult<D = FourBarDesign> {
    /// The design with the smallest timed path error within the constraints.
    pub best: D,
    /// Its figures of merit.
    pub evaluation: Evaluation,
    /// The non-dominated designs (timed path RMS against RMS torque), by increasing path error.
    pub pareto: Vec<ParetoPoint<D>>,
    /// Every design the local stage refined within the constraints, by increasing timed path
    /// error (the starts of a shape fit).
    pub designs: Vec<D>,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Wall time of the search, s.
    pub wall_s: f64,
}

/// Penalty weight of the link-length bounds, per metre of violation.
pub(crate) const PENALTY: f64 = 1000.0;
/// The penalised bounds lie this far inside the configured ones, m.
pub(crate) const BOUND_MARGIN: f64 = 1e-4;

/// The smallest budget (objective evaluations) a search accepts.
pub const MIN_BUDGET: usize = 1000;

/// How much longer the longest link must be allowed to be than the shortest, m (the search keeps
/// its parameters 0.1 mm inside each bound).
pub const MIN_LINK_SPAN: f64 = 1e-3;
/// The transmission bound the parametrisation keeps lies this far inside the configured one.
pub(crate) const MU_MARGIN: f64 = 1e-6;
/// Unknowns per design.
const DIM: usize = 10;

/// `lo + (hi - lo) (1 + sin z) / 2`.
pub(crate) fn bounded(z: f64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * 0.5 * (1.0 + z.sin())
}
/// The `z` of a fraction `u` in [0, 1] of a bounded range.
fn unbound(u: f64) -> f64 {
    (2.0 * u.clamp(0.0, 1.0) - 1.0).asin()
}

/// The `z` of a value `v` of the bounded range `[lo, hi]` (0 for an empty range).
pub(crate) fn within(v: f64, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        unbound((v - lo) / (hi - lo))
    } else {
        0.0
    }
}

/// What the decoding of `z` needs: the target's samples and the constraint settings.
pub(crate) struct Space {
    branch: Side,
    sense: f64,
    /// cos of the kept transmission bound.
    c: f64,
    /// Largest crank / ground ratio.
    s1_max: f64,
    lo: [f64; 2],
    hi: [f64; 2],
    min_link: f64,
    max_link: f64,
}

impl Space {
    pub(crate) fn new(config: &SearchConfig, branch: Side, sense: f64) -> Space {
        let mu0 = config.min_transmission_deg.to_radians() + MU_MARGIN;
        let (c, s) = (mu0.cos(), mu0.sin());
        Space {
            branch,
            sense,
            c,
            s1_max: (1.0 - s) / c * (1.0 - 1e-9),
            lo: config.footprint[0],
            hi: config.footprint[1],
            min_link: config.min_link,
            max_link: config.max_link,
        }
    }

    /// The design of `z` (see the module doc).
    pub(crate) fn decode(&self, z: &[f64]) -> FourBarDesign {
        let o0 = [
            bounded(z[0], self.lo[0], self.hi[0]),
            bounded(z[1], self.lo[1], self.hi[1]),
        ];
        let o4 = [
            bounded(z[2], self.lo[0], self.hi[0]),
            bounded(z[3], self.lo[1], self.hi[1]),
        ];
        let g = (o4[0] - o0[0]).hypot(o4[1] - o0[1]);
        let [l1, l2, l4] = self.lengths(g, &z[4..7]);
        FourBarDesign {
            crank_pivot: o0,
            rocker_pivot: o4,
            crank: l1,
            coupler: l2,
            rocker: l4,
            arm: bounded(z[7], self.min_link, self.max_link),
            arm_angle: z[8],
            branch: self.branch,
            sense: self.sense,
            phase: z[9],
        }
    }

    /// The three lengths of `z` (three unknowns) next to the distance `g` between two
    /// pivots: `l1 = s1 g` (`s1` at most `s1_max`) and `(l2, l4) = r (cos b, sin b)` with the
    /// transmission angle between `l2` and `l4` within the kept bound wherever the distance
    /// between their far ends is `g - l1` or `g + l1` (see the module doc). For a crank-rocker
    /// `g` is the ground and `l1` the crank; for a drag link `g` is the input crank and `l1`
    /// the ground, the same two extremes.
    pub(crate) fn lengths(&self, g: f64, z: &[f64]) -> [f64; 3] {
        let s1 = bounded(z[0], 0.02 * self.s1_max, self.s1_max);
        let l1 = s1 * g;
        let s_min = (2.0 * s1 / (self.c * (1.0 + s1 * s1))).min(1.0);
        let a = s_min.asin();
        let two_b = bounded(z[1], a, PI - a);
        let s = two_b.sin();
        let (d_min, d_max) = (g - l1, g + l1);
        let r_lo = d_max / (1.0 + self.c * s).sqrt();
        let r_hi = (d_min / (1.0 - self.c * s).sqrt()).max(r_lo);
        let r = bounded(z[2], r_lo, r_hi);
        let b = 0.5 * two_b;
        [l1, r * b.cos(), r * b.sin()]
    }

    /// The three unknowns that [`Space::lengths`] maps to `l1`, `l2`, `l4` next to `g`.
    pub(crate) fn encode_lengths(&self, g: f64, l1: f64, l2: f64, l4: f64) -> [f64; 3] {
        let s1 = l1 / g;
        let s_min = (2.0 * s1 / (self.c * (1.0 + s1 * s1))).min(1.0);
        let a = s_min.asin();
        let two_b = 2.0 * l4.atan2(l2);
        let r = l2.hypot(l4);
        let r_lo = (g + l1) / (1.0 + self.c * two_b.sin()).sqrt();
        let r_hi = ((g - l1) / (1.0 - self.c * two_b.sin()).sqrt()).max(r_lo);
        [
            within(s1, 0.02 * self.s1_max, self.s1_max),
            within(two_b, a, PI - a),
            within(r, r_lo, r_hi),
        ]
    }

    /// A `z` that [`Space::decode`]s to `d` (its branch and sense are the space's), where `d`
    /// lies inside the parametrised set (a feasible design does).
    pub(crate) fn encode(&self, d: &FourBarDesign) -> Vec<f64> {
        let frac = |v: f64, k: usize| (v - self.lo[k]) / (self.hi[k] - self.lo[k]);
        let [z4, z5, z6] = self.encode_lengths(d.ground(), d.crank, d.coupler, d.rocker);
        vec![
            unbound(frac(d.crank_pivot[0], 0)),
            unbound(frac(d.crank_pivot[1], 1)),
            unbound(frac(d.rocker_pivot[0], 0)),
            unbound(frac(d.rocker_pivot[1], 1)),
            z4,
            z5,
            z6,
            within(d.arm, self.min_link, self.max_link),
            d.arm_angle,
            d.phase,
        ]
    }

    /// The penalty residuals of the crank, coupler and rocker bounds into `out` (six).
    pub(crate) fn penalties(&self, d: &FourBarDesign, out: &mut [f64]) {
        self.link_penalties(&[d.crank, d.coupler, d.rocker], out);
    }

    /// The penalty residuals of `lengths` (two each: below the shortest, above the longest):
    /// `PENALTY` times the violation of the bounds kept `BOUND_MARGIN` inside the configured
    /// ones, 0 inside them.
    pub(crate) fn link_penalties(&self, lengths: &[f64], out: &mut [f64]) {
        let (lo, hi) = (self.min_link + BOUND_MARGIN, self.max_link - BOUND_MARGIN);
        for (o, &l) in out.chunks_exact_mut(2).zip(lengths) {
            o[0] = PENALTY * (lo - l).max(0.0);
            o[1] = PENALTY * (l - hi).max(0.0);
        }
    }
}

/// Whether `d` meets every constraint of `config`: [`check_feasible`] finds none broken.
pub fn feasible(d: &FourBarDesign, config: &SearchConfig) -> bool {
    check_feasible(d, config).is_ok()
}

/// The first constraint of `config` that `d` breaks, recomputed from its lengths, in this
/// order: a Grashof crank-rocker, the transmission angle within `[mu0, 180 - mu0]`, the crank,
/// coupler, rocker and arm within the link bounds, both pivots in the footprint.
pub fn check_feasible(d: &FourBarDesign, config: &SearchConfig) -> Result<(), Infeasible> {
    check_loop("four-bar", d, GrashofClass::CrankRocker, config)?;
    check_links(
        &[
            ("crank", d.crank),
            ("coupler", d.coupler),
            ("rocker", d.rocker),
            ("arm", d.arm),
        ],
        config,
    )?;
    check_pivots(
        &[
            ("crank_pivot", d.crank_pivot),
            ("rocker_pivot", d.rocker_pivot),
        ],
        config,
    )
}

/// A constraint of the synthesis that a design breaks ([`check_feasible`],
/// [`crate::six_bar::check_feasible_six_bar`]): loops by name (`"four-bar"`, a six-bar's
/// `"drag link"`), links and pivots by the design's field names.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum Infeasible {
    /// The loop `of` is of Grashof class `class`, not `needs`.
    #[error("the {of} is a {}, not a {}", class.name(), needs.name())]
    Grashof {
        of: &'static str,
        class: GrashofClass,
        needs: GrashofClass,
    },
    /// The loop `of`'s worst transmission angle over the turn, `deg`, is below the bound.
    #[error("the {of}'s worst transmission angle is {deg} deg, below {bound} deg")]
    Transmission {
        of: &'static str,
        deg: f64,
        bound: f64,
    },
    /// The link `link` is `length` m long, outside the link bounds.
    #[error("the {link} is {length} m long, outside [{min}, {max}] m")]
    Link {
        link: &'static str,
        length: f64,
        min: f64,
        max: f64,
    },
    /// The ground pivot `pivot` at `at` (m) is outside the footprint.
    #[error("the {pivot} at ({}, {}) m is outside the footprint", at[0], at[1])]
    Footprint { pivot: &'static str, at: [f64; 2] },
}

/// The loop `d` (named `of`) of class `needs`, its worst transmission angle (closed form,
/// [`FourBarDesign::min_transmission`]) at least `config.min_transmission_deg`.
pub(crate) fn check_loop(
    of: &'static str,
    d: &FourBarDesign,
    needs: GrashofClass,
    config: &SearchConfig,
) -> Result<(), Infeasible> {
    let class = d.grashof();
    if class != needs {
        return Err(Infeasible::Grashof { of, class, needs });
    }
    // NaN (the crank does not turn fully) is refused.
    let (mu, bound) = (d.min_transmission(), config.min_transmission_deg);
    if mu >= bound.to_radians() {
        Ok(())
    } else {
        Err(Infeasible::Transmission {
            of,
            deg: mu.to_degrees(),
            bound,
        })
    }
}

/// Each named length within `[config.min_link, config.max_link]`.
pub(crate) fn check_links(
    links: &[(&'static str, f64)],
    config: &SearchConfig,
) -> Result<(), Infeasible> {
    let (min, max) = (config.min_link, config.max_link);
    match links.iter().find(|(_, l)| !(min..=max).contains(l)) {
        Some(&(link, length)) => Err(Infeasible::Link {
            link,
            length,
            min,
            max,
        }),
        None => Ok(()),
    }
}

/// Each named pivot within `config.footprint`.
pub(crate) fn check_pivots(
    pivots: &[(&'static str, [f64; 2])],
    config: &SearchConfig,
) -> Result<(), Infeasible> {
    let [lo, hi] = config.footprint;
    let inside = |p: [f64; 2]| (0..2).all(|k| (lo[k]..=hi[k]).contains(&p[k]));
    match pivots.iter().find(|(_, p)| !inside(*p)) {
        Some(&(pivot, at)) => Err(Infeasible::Footprint { pivot, at }),
        None => Ok(()),
    }
}

/// The shared state of one synthesis: the target, the evaluation count and the budget.
pub(crate) struct Run<'a> {
    pub(crate) target: &'a Target,
    pub(crate) load: &'a [[f64; 2]],
    pub(crate) mass: &'a MassModel,
    pub(crate) period: f64,
    pub(crate) evaluations: Cell<usize>,
    budget: usize,
    /// The current stage's limit (at most `budget`).
    limit: Cell<usize>,
}

impl<'a> Run<'a> {
    /// A run on `target` with `load` and `mass` that may spend `budget` evaluations.
    pub(crate) fn new(
        target: &'a Target,
        load: &'a [[f64; 2]],
        mass: &'a MassModel,
        budget: usize,
    ) -> Run<'a> {
        Run {
            target,
            load,
            mass,
            period: target.period(),
            evaluations: Cell::new(0),
            budget,
            limit: Cell::new(0),
        }
    }

    /// Gives the next stage `share` more evaluations (within the budget).
    pub(crate) fn stage(&self, share: usize) {
        self.limit.set(
            self.budget
                .min(self.evaluations.get().saturating_add(share)),
        );
    }

    /// The evaluations left of the budget.
    pub(crate) fn left(&self) -> usize {
        self.budget.saturating_sub(self.evaluations.get())
    }

    /// Whether the current stage has spent its share.
    pub(crate) fn stage_done(&self) -> bool {
        self.evaluations.get() >= self.budget.min(self.limit.get())
    }

    /// Counts `k` evaluations; false when the stage's share or the budget is spent.
    pub(crate) fn spend(&self, k: usize) -> bool {
        let e = self.evaluations.get();
        if e + k > self.budget.min(self.limit.get()) {
            return false;
        }
        self.evaluations.set(e + k);
        true
    }

    /// The residuals of `d`: the `2 n` path residuals into `path` and, with
    /// `torque_weight > 0`, the `n` torque residuals `w tau_i` (m per N m) into `torque`.
    pub(crate) fn residuals(
        &self,
        d: &impl Driven,
        torque_weight: f64,
        path: &mut [f64],
        torque: &mut [f64],
    ) -> Option<()> {
        let points = &self.target.points;
        if torque_weight > 0.0 {
            let qd = d.motion().1 * TAU / self.period;
            let terms_at = d.terms_fn(self.mass);
            for (i, (&t, p)) in self.target.t.iter().zip(points).enumerate() {
                let t = terms_at(d.crank_angle(t, self.period), qd).ok()?;
                path[2 * i] = t.footplate[0] - p[0];
                path[2 * i + 1] = t.footplate[1] - p[1];
                torque[i] = torque_weight * t.torque(qd, 0.0, self.load[i]);
            }
        } else {
            timed_footplates(d, self.target, |i, f| {
                path[2 * i] = f[0] - points[i][0];
                path[2 * i + 1] = f[1] - points[i][1];
            })
            .ok()?;
        }
        (path.iter().chain(&*torque))
            .all(|v| v.is_finite())
            .then_some(())
    }

    /// RMS crank torque of `d` over the timed motion.
    pub(crate) fn torque_rms(&self, d: &impl Driven) -> Option<f64> {
        let qd = d.motion().1 * TAU / self.period;
        let terms_at = d.terms_fn(self.mass);
        let mut sum = 0.0;
        for (t, f) in self.target.t.iter().zip(self.load) {
            let tau = terms_at(d.crank_angle(*t, self.period), qd)
                .ok()?
                .torque(qd, 0.0, *f);
            sum += tau * tau;
        }
        Some((sum / self.target.t.len() as f64).sqrt())
    }
}

/// A least-squares problem in unbounded parameters `z`, for [`refine`].
pub(crate) trait Objective {
    /// Unknowns.
    fn dim(&self) -> usize;
    /// Residuals.
    fn rows(&self) -> usize;
    /// Evaluations one call of [`Objective::residuals`] costs.
    fn cost(&self) -> usize {
        1
    }
    /// The residuals at `z` into `out`; `None` where the design does not assemble.
    fn residuals(&self, z: &[f64], out: &mut [f64]) -> Option<()>;
    /// Evaluations one call of [`Objective::jacobian`] costs.
    fn jacobian_cost(&self) -> usize {
        (self.dim() + 1) * self.cost()
    }
    /// The Jacobian at `z`: by default forward differences of the residuals.
    fn jacobian(&self, z: &[f64]) -> Option<DMatrix<f64>> {
        forward_differences(z, self.rows(), |z, out| self.residuals(z, out))
    }
}

/// The forward-difference Jacobian at `z` of `f` (`rows` residuals), step `1e-7 (1 + |z_j|)`.
pub(crate) fn forward_differences(
    z: &[f64],
    rows: usize,
    f: impl Fn(&[f64], &mut [f64]) -> Option<()>,
) -> Option<DMatrix<f64>> {
    let mut base = vec![0.0; rows];
    f(z, &mut base)?;
    let mut jac = DMatrix::zeros(rows, z.len());
    let mut z = z.to_vec();
    let mut col = vec![0.0; rows];
    for j in 0..z.len() {
        let h = 1e-7 * (1.0 + z[j].abs());
        let zj = z[j];
        z[j] = zj + h;
        f(&z, &mut col)?;
        z[j] = zj;
        for i in 0..rows {
            jac[(i, j)] = (col[i] - base[i]) / h;
        }
    }
    Some(jac)
}

/// A parametrisation of designs: the design of a parameter vector `z`, and its penalty
/// residuals (bounds the decoding cannot keep by construction).
pub(crate) trait DesignSpace {
    type Design: Driven;
    /// Unknowns per design.
    const DIM: usize;
    /// Penalty residuals per design.
    const PENALTIES: usize;
    /// The design of `z`.
    fn decode(&self, z: &[f64]) -> Self::Design;
    /// The penalty residuals of `d` into `out` ([`DesignSpace::PENALTIES`] of them).
    fn penalties(&self, d: &Self::Design, out: &mut [f64]);
}

impl DesignSpace for Space {
    type Design = FourBarDesign;
    const DIM: usize = DIM;
    /// Two per crank, coupler and rocker.
    const PENALTIES: usize = 6;
    fn decode(&self, z: &[f64]) -> FourBarDesign {
        Space::decode(self, z)
    }
    fn penalties(&self, d: &FourBarDesign, out: &mut [f64]) {
        Space::penalties(self, d, out)
    }
}

/// The timed objective of the designs of a space: the `2 n` path residuals, the space's
/// penalties and, with `torque_weight > 0`, the `n` torque residuals.
struct Timed<'a, 'r, S> {
    run: &'a Run<'r>,
    space: &'a S,
    torque_weight: f64,
}

impl<S: DesignSpace> Objective for Timed<'_, '_, S> {
    fn dim(&self) -> usize {
        S::DIM
    }

    fn rows(&self) -> usize {
        let n = self.run.target.t.len();
        2 * n + S::PENALTIES + if self.torque_weight > 0.0 { n } else { 0 }
    }

    fn residuals(&self, z: &[f64], out: &mut [f64]) -> Option<()> {
        let d = self.space.decode(z);
        let n2 = 2 * self.run.target.t.len();
        let (path, rest) = out.split_at_mut(n2);
        let (pen, torque) = rest.split_at_mut(S::PENALTIES);
        self.run.residuals(&d, self.torque_weight, path, torque)?;
        self.space.penalties(&d, pen);
        Some(())
    }
}

/// One local least-squares problem: `z` and the best point seen (the budget may stop LM
/// between an evaluation and its acceptance).
struct Problem<'a, 'r, O: Objective> {
    run: &'a Run<'r>,
    objective: &'a O,
    z: DVector<f64>,
    best: RefCell<(f64, DVector<f64>)>,
}

impl<O: Objective> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_, O> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.z.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.z.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        if !self.run.spend(self.objective.cost()) {
            return None;
        }
        let mut r = DVector::zeros(self.objective.rows());
        self.objective
            .residuals(self.z.as_slice(), r.as_mut_slice())?;
        let cost = r.norm_squared();
        let mut best = self.best.borrow_mut();
        if cost < best.0 {
            *best = (cost, self.z.clone());
        }
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        if !self.run.spend(self.objective.jacobian_cost()) {
            return None;
        }
        self.objective.jacobian(self.z.as_slice())
    }
}

/// LM on `objective` from `z0`; the best point seen and its cost (sum of squares).
pub(crate) fn refine(
    run: &Run,
    objective: &impl Objective,
    z0: &[f64],
    patience: usize,
) -> Option<(f64, Vec<f64>)> {
    let problem = Problem {
        run,
        objective,
        z: DVector::from_column_slice(z0),
        best: RefCell::new((f64::INFINITY, DVector::from_column_slice(z0))),
    };
    let lm = LevenbergMarquardt::new()
        .with_patience(patience)
        .with_ftol(1e-12)
        .with_xtol(1e-12)
        .with_gtol(1e-14);
    let (problem, _report) = lm.minimize(problem);
    let (cost, z) = problem.best.into_inner();
    cost.is_finite().then(|| (cost, z.as_slice().to_vec()))
}

/// LM on the timed objective of the designs of `space` from `z0`.
pub(crate) fn refine_timed<S: DesignSpace>(
    run: &Run,
    space: &S,
    z0: &[f64],
    torque_weight: f64,
    patience: usize,
) -> Option<(f64, Vec<f64>)> {
    let objective = Timed {
        run,
        space,
        torque_weight,
    };
    refine(run, &objective, z0, patience)
}

/// A start of the local stage: its screening cost, branch, sense and `z`.
struct Start {
    cost: f64,
    branch: Side,
    sense: f64,
    z: Vec<f64>,
}

/// The global stage: `count` random shapes, each scored for both senses at its best phase and
/// placement, with the local stage's link-bound penalties; the best `keep` as starts, best
/// first.
fn screen(
    run: &Run,
    config: &SearchConfig,
    rng: &mut ChaCha8Rng,
    count: usize,
    keep: usize,
) -> Vec<Start> {
    let target = run.target;
    let n = target.t.len();
    let t0 = target.t[0];
    // The grid index of each target sample for sense +1.
    let j: Vec<usize> = target
        .t
        .iter()
        .map(|t| ((n as f64 * (t - t0) / run.period).round() as usize) % n)
        .collect();
    let mut starts: Vec<Start> = Vec::new();
    // The footplate at `n` crank angles over the turn, twice over (so that a window of `n`
    // starting anywhere in the first turn is contiguous).
    let mut curve = vec![[0.0; 2]; 2 * n];
    // The correlation over at most 40 of the samples (the shift's score, not the fit's).
    let every = n.div_ceil(40);
    let picked: Vec<(usize, [f64; 2])> = (0..n)
        .step_by(every)
        .map(|i| (j[i], target.points[i]))
        .collect();
    let p2_picked: f64 = picked.iter().map(|(_, p)| p[0] * p[0] + p[1] * p[1]).sum();
    let scale = n as f64 / picked.len() as f64;
    let cp = {
        let s = picked
            .iter()
            .fold([0.0, 0.0], |a, (_, p)| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / picked.len() as f64, s[1] / picked.len() as f64]
    };
    let spaces = [Side::Right, Side::Left].map(|b| Space::new(config, b, 1.0));
    let (lo, hi) = (config.footprint[0], config.footprint[1]);
    let span = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    for k in 0..count {
        if !run.spend(1) {
            break;
        }
        let space = &spaces[k % 2];
        // The shape, with O0 at the box's centre and O4 at a random distance and direction.
        let u: Vec<f64> = (0..DIM).map(|_| rng.random_range(0.0..1.0)).collect();
        let g = space.min_link / space.s1_max
            + u[0] * (span.min(space.max_link) - space.min_link / space.s1_max).max(0.0);
        let dir = TAU * u[1];
        let mid = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let mut z = vec![0.0; DIM];
        let frac = |v: f64, k: usize| (v - lo[k]) / (hi[k] - lo[k]);
        z[0] = unbound(0.5);
        z[1] = unbound(0.5);
        z[2] = unbound(frac(mid[0] + g * dir.cos(), 0));
        z[3] = unbound(frac(mid[1] + g * dir.sin(), 1));
        for (zi, ui) in z[4..8].iter_mut().zip(&u[2..6]) {
            *zi = unbound(*ui);
        }
        z[8] = TAU * u[6];
        z[9] = 0.0;
        let d = space.decode(&z);
        // The link bounds' penalties, as the local stage's objective has them (a shape whose
        // crank is shorter than the shortest link starts far from its refinement's end).
        let mut pen = [0.0; 6];
        space.penalties(&d, &mut pen);
        let penalty: f64 = pen.iter().map(|p| p * p).sum();
        let turn = (0..n).map(|m| TAU * m as f64 / n as f64);
        let twice = |m: usize, f| (curve[m], curve[m + n]) = (f, f);
        if d.footplates_at(turn, twice).is_err() {
            continue;
        }
        let curve = &curve[..];
        for sense in [1.0, -1.0] {
            for m in 0..n {
                let (mut cross, mut c2, mut sf) = (0.0, 0.0, [0.0; 2]);
                for (ji, p) in &picked {
                    let f = if sense > 0.0 {
                        curve[m + ji]
                    } else {
                        curve[m + n - ji]
                    };
                    cross += f[0] * p[0] + f[1] * p[1];
                    c2 += f[0] * f[0] + f[1] * f[1];
                    sf = [sf[0] + f[0], sf[1] + f[1]];
                }
                // The sum of squares over the picked samples after the best translation,
                // scaled to n samples.
                let k = picked.len() as f64;
                let shift = [cp[0] - sf[0] / k, cp[1] - sf[1] / k];
                let cost = scale
                    * (c2 + p2_picked - 2.0 * cross - k * (shift[0].powi(2) + shift[1].powi(2)));
                if starts.len() >= keep && cost >= starts[keep - 1].cost {
                    continue;
                }
                // Place it: O0 moves by the centroid shift (clamped into the footprint).
                let o0 = [
                    (d.crank_pivot[0] + shift[0]).clamp(lo[0], hi[0]),
                    (d.crank_pivot[1] + shift[1]).clamp(lo[1], hi[1]),
                ];
                let moved = [o0[0] - d.crank_pivot[0], o0[1] - d.crank_pivot[1]];
                let o4 = [d.rocker_pivot[0] + moved[0], d.rocker_pivot[1] + moved[1]];
                let off = [
                    o4[0].clamp(lo[0], hi[0]) - o4[0],
                    o4[1].clamp(lo[1], hi[1]) - o4[1],
                ];
                let miss = (moved[0] - shift[0]).powi(2)
                    + (moved[1] - shift[1]).powi(2)
                    + off[0].powi(2)
                    + off[1].powi(2);
                let cost = cost + n as f64 * miss + penalty;
                if starts.len() >= keep && cost >= starts[keep - 1].cost {
                    continue;
                }
                let mut zs = z.clone();
                zs[0] = unbound(frac(o0[0], 0));
                zs[1] = unbound(frac(o0[1], 1));
                zs[2] = unbound(frac(o4[0].clamp(lo[0], hi[0]), 0));
                zs[3] = unbound(frac(o4[1].clamp(lo[1], hi[1]), 1));
                // Crank angle m at sample 0: phase + sense w t0 = 2 pi m / n.
                zs[9] = TAU * m as f64 / n as f64 - sense * TAU * t0 / run.period;
                let at = starts.partition_point(|s| s.cost <= cost);
                starts.insert(
                    at,
                    Start {
                        cost,
                        branch: space.branch,
                        sense,
                        z: zs,
                    },
                );
                starts.truncate(keep);
            }
        }
    }
    starts
}

/// A refined design with its figures for the front.
pub(crate) struct Refined<D> {
    pub(crate) design: D,
    pub(crate) timed_rms: f64,
    pub(crate) torque_rms: f64,
    pub(crate) z: Vec<f64>,
    /// Which of the search's spaces (branch and sense) `z` is in.
    pub(crate) space: usize,
}

/// Finds the four-bar whose footplate follows `target` at constant crank speed best, within
/// `config`'s constraints; `load` (N, one per target sample) and `mass` size the motor.
/// `progress` receives a line at each stage.
pub fn synthesize(
    target: &Target,
    load: &[[f64; 2]],
    mass: &MassModel,
    config: &SearchConfig,
    progress: &mut dyn FnMut(&str),
) -> Result<SearchResult, SynthError> {
    check_inputs(target, load)?;
    check_config(config)?;
    let start = Instant::now();
    let run = Run::new(target, load, mass, config.budget);
    let n = target.t.len();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    // A fifth of the budget screens shapes, 55 % refines the best of them, 15 % polishes the
    // best few and 10 % sweeps the front.
    let b = config.budget;
    let count = b / 5;
    let polish = 8;
    let short_patience = 8;
    let long_patience = 60;
    // A short LM run costs about 600 evaluations.
    let keep = (b * 55 / 100 / 600).clamp(4, 2000);
    run.stage(count);
    progress(&format!(
        "screening {count} random shapes (seed {}), keeping the best {keep}",
        config.seed
    ));
    let starts = screen(&run, config, &mut rng, count, keep);
    let spaces = [
        Space::new(config, Side::Right, 1.0),
        Space::new(config, Side::Right, -1.0),
        Space::new(config, Side::Left, 1.0),
        Space::new(config, Side::Left, -1.0),
    ];
    let space_of = |b: Side, s: f64| match (b, s > 0.0) {
        (Side::Right, true) => 0,
        (Side::Right, false) => 1,
        (Side::Left, true) => 2,
        (Side::Left, false) => 3,
    };
    if let Some(s) = starts.first() {
        progress(&format!(
            "screened: best start {:.1} mm RMS timed, link-bound penalties included ({} evaluations, {:.2} s)",
            1000.0 * (s.cost / n as f64).sqrt(),
            run.evaluations.get(),
            start.elapsed().as_secs_f64()
        ));
    }
    let mut refined: Vec<Refined<FourBarDesign>> = Vec::new();
    let report_every = (starts.len() / 5).max(1);
    run.stage(b * 55 / 100);
    for (k, s) in starts.iter().enumerate() {
        if run.stage_done() {
            break;
        }
        let si = space_of(s.branch, s.sense);
        let Some((_, z)) = refine_timed(&run, &spaces[si], &s.z, 0.0, short_patience) else {
            continue;
        };
        push_refined(&run, &spaces, si, z, config, &mut refined);
        if (k + 1) % report_every == 0 {
            let best = refined
                .iter()
                .map(|r| r.timed_rms)
                .fold(f64::INFINITY, f64::min);
            progress(&format!(
                "refined {}/{}: best {:.2} mm RMS timed ({} evaluations)",
                k + 1,
                starts.len(),
                1000.0 * best,
                run.evaluations.get()
            ));
        }
    }
    // Polish the best distinct few with a longer patience.
    let mut order: Vec<usize> = (0..refined.len()).collect();
    order.sort_by(|&a, &b| refined[a].timed_rms.total_cmp(&refined[b].timed_rms));
    let chosen: Vec<(usize, Vec<f64>)> = order
        .iter()
        .take(polish)
        .map(|&i| (refined[i].space, refined[i].z.clone()))
        .collect();
    run.stage(b * 15 / 100);
    for (si, z0) in chosen {
        if let Some((_, z)) = refine_timed(&run, &spaces[si], &z0, 0.0, long_patience) {
            push_refined(&run, &spaces, si, z, config, &mut refined);
        }
    }
    let best_i = (0..refined.len())
        .min_by(|&a, &b| refined[a].timed_rms.total_cmp(&refined[b].timed_rms))
        .ok_or(SynthError::NoFeasibleDesign {
            evaluations: run.evaluations.get(),
        })?;
    progress(&format!(
        "polished: best {:.2} mm RMS timed, {:.1} N m RMS torque ({} evaluations, {:.2} s)",
        1000.0 * refined[best_i].timed_rms,
        refined[best_i].torque_rms,
        run.evaluations.get(),
        start.elapsed().as_secs_f64()
    ));
    // The weighted-sum sweep towards less torque, from the best.
    let (best_si, best_z) = (refined[best_i].space, refined[best_i].z.clone());
    let base = refined[best_i].timed_rms / refined[best_i].torque_rms.max(1e-9);
    let mut z = best_z;
    run.stage(b);
    for k in [0.05, 0.2, 0.5, 1.0, 2.0, 5.0] {
        let w = base * f64::sqrt(k);
        if let Some((_, zn)) = refine_timed(&run, &spaces[best_si], &z, w, short_patience * 2) {
            push_refined(&run, &spaces, best_si, zn.clone(), config, &mut refined);
            z = zn;
        }
    }
    let best = refined[best_i].design;
    let pareto = front(&refined);
    progress(&format!(
        "front: {} designs from {} refined ({} evaluations, {:.2} s)",
        pareto.len(),
        refined.len(),
        run.evaluations.get(),
        start.elapsed().as_secs_f64()
    ));
    let evaluation = evaluate(&best, target, load, mass)?;
    refined.sort_by(|a, b| a.timed_rms.total_cmp(&b.timed_rms));
    Ok(SearchResult {
        best,
        evaluation,
        pareto,
        designs: refined.iter().map(|r| r.design).collect(),
        evaluations: run.evaluations.get(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Adds the design of `z` to `refined` if it meets the constraints exactly and its torque can
/// be evaluated.
fn push_refined(
    run: &Run,
    spaces: &[Space; 4],
    si: usize,
    mut z: Vec<f64>,
    config: &SearchConfig,
    refined: &mut Vec<Refined<FourBarDesign>>,
) {
    z[9] = z[9].rem_euclid(TAU);
    z[8] = (z[8] + PI).rem_euclid(TAU) - PI;
    let design = spaces[si].decode(&z);
    if feasible(&design, config) {
        run.push_refined(design, z, si, refined);
    }
}

impl Run<'_> {
    /// Adds `design` (of `z` in space `si`, within the constraints) to `refined` if its path
    /// and torque can be evaluated.
    pub(crate) fn push_refined<D: Driven>(
        &self,
        design: D,
        z: Vec<f64>,
        si: usize,
        refined: &mut Vec<Refined<D>>,
    ) {
        let n = self.target.t.len();
        let mut r = vec![0.0; 2 * n];
        if !self.spend(2) || self.residuals(&design, 0.0, &mut r, &mut []).is_none() {
            return;
        }
        let timed_rms = (r.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let Some(torque_rms) = self.torque_rms(&design) else {
            return;
        };
        refined.push(Refined {
            design,
            timed_rms,
            torque_rms,
            z,
            space: si,
        });
    }
}

/// The non-dominated designs of `refined` (see [`non_dominated`]).
pub(crate) fn front<D: Clone>(refined: &[Refined<D>]) -> Vec<ParetoPoint<D>> {
    non_dominated(
        refined
            .iter()
            .map(|r| ParetoPoint {
                design: r.design.clone(),
                timed_rms: r.timed_rms,
                torque_rms: r.torque_rms,
            })
            .collect(),
    )
}

/// The non-dominated points (no other is at least as good in both and better in one), by
/// increasing path error; of equal points the first.
pub(crate) fn non_dominated<D>(mut points: Vec<ParetoPoint<D>>) -> Vec<ParetoPoint<D>> {
    points.sort_by(|a, b| {
        a.timed_rms
            .total_cmp(&b.timed_rms)
            .then(a.torque_rms.total_cmp(&b.torque_rms))
    });
    let mut out: Vec<ParetoPoint<D>> = Vec::new();
    for p in points {
        if out.last().is_none_or(|o| p.torque_rms < o.torque_rms) {
            out.push(p);
        }
    }
    out
}

/// Refuses settings the search cannot work with, naming the value.
pub(crate) fn check_config(c: &SearchConfig) -> Result<(), SynthError> {
    let bad = |name: &'static str, value: String, reason: &str| {
        Err(SynthError::Config {
            name,
            value,
            reason: reason.to_string(),
        })
    };
    if c.budget < MIN_BUDGET {
        return bad("budget", c.budget.to_string(), "at least 1000 evaluations");
    }
    if !(c.min_transmission_deg >= 0.0 && c.min_transmission_deg < 90.0) {
        return bad(
            "min_transmission_deg",
            c.min_transmission_deg.to_string(),
            "must be in [0, 90)",
        );
    }
    if !(c.min_link > 0.0 && c.min_link.is_finite()) {
        return bad("min_link", c.min_link.to_string(), "must be > 0 m");
    }
    if !(c.max_link >= c.min_link + MIN_LINK_SPAN && c.max_link.is_finite()) {
        return bad(
            "max_link",
            c.max_link.to_string(),
            "must be finite and larger than min_link",
        );
    }
    let [lo, hi] = c.footprint;
    if !(lo.iter().chain(&hi).all(|v| v.is_finite()) && lo[0] < hi[0] && lo[1] < hi[1]) {
        return bad(
            "footprint",
            format!("{:?}", c.footprint),
            "needs finite corners, min < max in x and y",
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effort::torque_profile;
    use crate::gait::{GaitRecord, DEFAULT_BODY_WEIGHT_SUPPORT};

    /// The search's torques, the sweep's residuals `w tau_i` and the front's RMS, are those of
    /// [`torque_profile`] (which the integration tests hold to Newton-Euler with the load), bit
    /// for bit: the same terms at the same states with the same load, on both branches.
    #[test]
    fn the_searchs_torques_are_the_torque_profiles() {
        let stride = GaitRecord::builtin()
            .first_complete_stride(DEFAULT_BODY_WEIGHT_SUPPORT)
            .unwrap();
        let target = Target::from(&stride);
        let mass = MassModel::default();
        let run = Run::new(&target, &stride.load, &mass, usize::MAX);
        let right = FourBarDesign::gait_trainer();
        for d in [
            right,
            FourBarDesign {
                branch: Side::Left,
                ..right
            },
        ] {
            let rows = torque_profile(&d, &target, &stride.load, &mass).unwrap();
            let n = rows.len();
            let (mut path, mut torque) = (vec![0.0; 2 * n], vec![0.0; n]);
            run.residuals(&d, 0.5, &mut path, &mut torque).unwrap();
            for (r, t) in rows.iter().zip(&torque) {
                assert_eq!(*t, 0.5 * r.tau, "{r:?}");
            }
            let rms = (rows.iter().map(|r| r.tau * r.tau).sum::<f64>() / n as f64).sqrt();
            assert_eq!(run.torque_rms(&d), Some(rms));
        }
    }
}
