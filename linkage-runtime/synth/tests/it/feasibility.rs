//! Every feasibility rule of the synthesis at its bound, for the four-bar (`check_feasible`)
//! and the six-bar (`check_feasible_six_bar`): from a known feasible design, one parameter
//! moved until exactly that rule binds, bisected to neighbouring floats: the last design
//! accepted and the first refused straddle the bound as computed here (law of cosines,
//! lengths, coordinates), and the refusal names the rule.
//!
//! Not reachable this way: Grashof's class. Along designs whose loop closes with a transmission
//! angle above 0, a crank-rocker cannot become a double crank (between them lies `g = l1`, where
//! the loop folds), so each class rule is tested by a design of the other class that meets every
//! other rule. Nor the crank's upper bound and the coupler's and rocker's lower bounds of a
//! crank-rocker: its crank is shorter than its coupler and rocker, so those follow from the
//! others (the drag link's links have all four bounds: its ground is the shortest).

use linkage_sim::{GrashofClass, Side};
use linkage_synth::search::{check_feasible, feasible};
use linkage_synth::six_bar::{check_feasible_six_bar, feasible_six_bar};
use linkage_synth::{FourBarDesign, Infeasible, SearchConfig, SixBarDesign};
use std::f64::consts::PI;
use std::fmt::Debug;

use crate::common::transmission_extremes;
use crate::six_bar::known;

/// What the tests need of a design: its rules, and its ground pivots by name, movable.
trait Rules: Copy + Debug {
    /// The design's `check_feasible`, asserting that its `feasible` agrees.
    fn check(&self, config: &SearchConfig) -> Result<(), Infeasible>;
    /// The ground pivots by field name.
    fn pivots(&self) -> Vec<(&'static str, [f64; 2])>;
    /// The design with every ground pivot `p` at `f(p)`.
    fn moved(&self, f: impl Fn([f64; 2]) -> [f64; 2]) -> Self;
}

impl Rules for FourBarDesign {
    fn check(&self, config: &SearchConfig) -> Result<(), Infeasible> {
        let r = check_feasible(self, config);
        assert_eq!(feasible(self, config), r.is_ok());
        r
    }
    fn pivots(&self) -> Vec<(&'static str, [f64; 2])> {
        vec![
            ("crank_pivot", self.crank_pivot),
            ("rocker_pivot", self.rocker_pivot),
        ]
    }
    fn moved(&self, f: impl Fn([f64; 2]) -> [f64; 2]) -> Self {
        FourBarDesign {
            crank_pivot: f(self.crank_pivot),
            rocker_pivot: f(self.rocker_pivot),
            ..*self
        }
    }
}

impl Rules for SixBarDesign {
    fn check(&self, config: &SearchConfig) -> Result<(), Infeasible> {
        let r = check_feasible_six_bar(self, config);
        assert_eq!(feasible_six_bar(self, config), r.is_ok());
        r
    }
    fn pivots(&self) -> Vec<(&'static str, [f64; 2])> {
        let mut p = vec![("input_pivot", self.input_pivot)];
        p.extend(self.path.pivots());
        p
    }
    fn moved(&self, f: impl Fn([f64; 2]) -> [f64; 2]) -> Self {
        SixBarDesign {
            path: self.path.moved(&f),
            input_pivot: f(self.input_pivot),
            ..*self
        }
    }
}

/// The rule a refusal is for: its kind and the loop, link or pivot it names.
fn rule(e: &Infeasible) -> (&'static str, &'static str) {
    match *e {
        Infeasible::Grashof { of, .. } => ("grashof", of),
        Infeasible::Transmission { of, .. } => ("transmission", of),
        Infeasible::Link { link, .. } => ("link", link),
        Infeasible::Footprint { pivot, .. } => ("footprint", pivot),
    }
}

/// How far from the bound the last accepted and the first refused design may be, by the
/// rule's margin computed here (m, or rad): they are neighbouring floats in a parameter of
/// order 0.1-1 (1e-17 to 2e-16 apart), each margin changes by a few units at most per unit of
/// the parameter, and the test's closed forms and the crate's differ by round-off (the acos of
/// a transmission angle well away from 0 and pi: 1e-16). Measured: 6.7e-16 at most. A rule
/// that bound elsewhere would be off by more than the 1e-4 every family starts and ends clear
/// of it.
const TOL: f64 = 1e-14;

/// One rule at its bound: `design(s)` is accepted at `s = from` and refused for `want` at
/// `s = to`, with `margin` (the rule's, computed here, positive inside) beyond 1e-4 either
/// way; bisected to neighbouring floats, every refusal on the way is for `want`, and the last
/// accepted and the first refused design are within [`TOL`] of the bound.
fn assert_binds<D: Rules>(
    config: &SearchConfig,
    design: impl Fn(f64) -> D,
    [from, to]: [f64; 2],
    want: (&str, &str),
    margin: impl Fn(&D) -> f64,
) {
    let (a, b) = (margin(&design(from)), margin(&design(to)));
    assert!(a > 1e-4 && b < -1e-4, "{want:?}: margins {a} and {b}");
    let refused = |s: f64| {
        let d = design(s);
        match d.check(config) {
            Ok(()) => false,
            Err(e) => {
                assert_eq!(rule(&e), want, "{e}: {d:?}");
                true
            }
        }
    };
    assert!(!refused(from), "{want:?}: {:?} refused", design(from));
    assert!(refused(to), "{want:?}: {:?} accepted", design(to));
    let (mut inside, mut outside) = (from, to);
    loop {
        let mid = 0.5 * (inside + outside);
        if mid == inside || mid == outside {
            break;
        }
        if refused(mid) {
            outside = mid;
        } else {
            inside = mid;
        }
    }
    for s in [inside, outside] {
        let m = margin(&design(s));
        assert!(m.abs() <= TOL, "{want:?} at {s}: margin {m}");
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The transmission angle's margins of a four-bar (ground, crank, coupler, rocker) above the
/// bound at the crank's two positions along the ground line, rad: `mu_min - mu0` and
/// `(pi - mu_max) - mu0`.
fn transmission_margins(l: [f64; 4], config: &SearchConfig) -> [f64; 2] {
    let (lo, hi) = transmission_extremes(l[0], l[1], l[2], l[3]);
    let mu0 = config.min_transmission_deg.to_radians();
    [lo - mu0, PI - hi - mu0]
}

fn path_loop(d: &FourBarDesign) -> [f64; 4] {
    [
        dist(d.crank_pivot, d.rocker_pivot),
        d.crank,
        d.coupler,
        d.rocker,
    ]
}

fn drag_loop(d: &SixBarDesign) -> [f64; 4] {
    let g = dist(d.input_pivot, d.path.crank_pivot);
    [g, d.input_crank, d.drag_coupler, d.output_link]
}

/// The known design scaled by `k` about its crank pivot: its angles, class and transmission
/// unchanged.
fn scaled(d: FourBarDesign, k: f64) -> FourBarDesign {
    let o = d.crank_pivot;
    FourBarDesign {
        crank: k * d.crank,
        coupler: k * d.coupler,
        rocker: k * d.rocker,
        arm: k * d.arm,
        ..d.moved(|p| [o[0] + k * (p[0] - o[0]), o[1] + k * (p[1] - o[1])])
    }
}

/// One length of a design, to move.
type Field<D> = fn(&mut D) -> &mut f64;
/// A rule's margin, computed here.
type Margin<D> = fn(&D, &SearchConfig) -> f64;
/// One rule's family: the base design, the length moved from -> to, the rule, its margin.
type Case<D> = (
    D,
    Field<D>,
    [f64; 2],
    (&'static str, &'static str),
    Margin<D>,
);

/// The four-bar's transmission and length rules, on the known design; the coupler and rocker
/// reach the 1 m bound within the class on the known design scaled by 2.5 (coupler 0.875 m,
/// rocker 0.75 m, ground 1.0 m).
fn path_cases() -> Vec<Case<FourBarDesign>> {
    let base = known(Side::Right, 1.0).path;
    let big = scaled(base, 2.5);
    let tr = ("transmission", "four-bar");
    vec![
        // A longer coupler closes the angle at the crank's inner dead centre (34 deg at 0.5 m),
        // a shorter one opens it at the outer (161 deg at 0.21 m).
        (
            base,
            |d| &mut d.coupler,
            [0.35, 0.55],
            tr,
            |d, c| transmission_margins(path_loop(d), c)[0],
        ),
        (
            base,
            |d| &mut d.coupler,
            [0.35, 0.21],
            tr,
            |d, c| transmission_margins(path_loop(d), c)[1],
        ),
        (
            base,
            |d| &mut d.crank,
            [0.1, 0.04],
            ("link", "crank"),
            |d, c| d.crank - c.min_link,
        ),
        (
            big,
            |d| &mut d.coupler,
            [0.875, 1.05],
            ("link", "coupler"),
            |d, c| c.max_link - d.coupler,
        ),
        (
            big,
            |d| &mut d.rocker,
            [0.75, 1.05],
            ("link", "rocker"),
            |d, c| c.max_link - d.rocker,
        ),
        (
            base,
            |d| &mut d.arm,
            [0.25, 0.04],
            ("link", "arm"),
            |d, c| d.arm - c.min_link,
        ),
        (
            base,
            |d| &mut d.arm,
            [0.25, 1.1],
            ("link", "arm"),
            |d, c| c.max_link - d.arm,
        ),
    ]
}

/// The known six-bar with a drag link of three links `r` on a 2 mm ground: with the coupler
/// as long as the output link the transmission angle is `2 asin(d / 2 r)` (`d` the input
/// crank's tip to the output pivot), within the bound for input cranks from 0.6 r to 1.9 r.
fn drag_of(r: f64) -> SixBarDesign {
    let six = known(Side::Right, 1.0);
    let (o4, a) = (six.path.crank_pivot, 200f64.to_radians());
    SixBarDesign {
        input_pivot: [o4[0] + 0.002 * a.cos(), o4[1] + 0.002 * a.sin()],
        input_crank: r,
        drag_coupler: r,
        output_link: r,
        ..six
    }
}

/// The drag link's rules, as [`path_cases`]: its transmission on the known six-bar, its
/// lengths' lower bounds with links of 70 mm, the upper with 0.9 m ([`drag_of`]).
fn drag_cases() -> Vec<Case<SixBarDesign>> {
    let six = known(Side::Right, 1.0);
    let (small, big) = (drag_of(0.07), drag_of(0.9));
    let tr = ("transmission", "drag link");
    let (a, b, c) = (
        ("link", "input_crank"),
        ("link", "drag_coupler"),
        ("link", "output_link"),
    );
    vec![
        // A longer coupler closes the angle where the input crank points away from the output
        // pivot (34 deg at 0.16 m), a longer input crank opens it where it points towards it.
        (
            six,
            |d| &mut d.drag_coupler,
            [0.13, 0.2],
            tr,
            |d, c| transmission_margins(drag_loop(d), c)[0],
        ),
        (
            six,
            |d| &mut d.input_crank,
            [0.12, 0.215],
            tr,
            |d, c| transmission_margins(drag_loop(d), c)[1],
        ),
        (
            small,
            |d| &mut d.input_crank,
            [0.07, 0.048],
            a,
            |d, c| d.input_crank - c.min_link,
        ),
        (
            small,
            |d| &mut d.drag_coupler,
            [0.07, 0.045],
            b,
            |d, c| d.drag_coupler - c.min_link,
        ),
        (
            small,
            |d| &mut d.output_link,
            [0.07, 0.045],
            c,
            |d, c| d.output_link - c.min_link,
        ),
        (
            big,
            |d| &mut d.input_crank,
            [0.9, 1.05],
            a,
            |d, c| c.max_link - d.input_crank,
        ),
        (
            big,
            |d| &mut d.drag_coupler,
            [0.9, 1.05],
            b,
            |d, c| c.max_link - d.drag_coupler,
        ),
        (
            big,
            |d| &mut d.output_link,
            [0.9, 1.05],
            c,
            |d, c| c.max_link - d.output_link,
        ),
    ]
}

/// `base` with one length at `s`.
fn with<D: Copy>(base: D, field: Field<D>, s: f64) -> D {
    let mut d = base;
    *field(&mut d) = s;
    d
}

#[test]
fn each_length_and_transmission_rule_refuses_just_outside_its_bound_and_accepts_just_inside() {
    let config = SearchConfig::default();
    let six = known(Side::Right, 1.0);
    for (base, field, range, want, margin) in path_cases() {
        assert_binds(
            &config,
            |s| with(base, field, s),
            range,
            want,
            |d| margin(d, &config),
        );
        // The same rule of the six-bar's path four-bar (its crank pivot stays the drag link's
        // output pivot: the bases differ only in lengths and the rocker pivot).
        let lifted = |s| SixBarDesign {
            path: with(base, field, s),
            ..six
        };
        assert_binds(&config, lifted, range, want, |d| margin(&d.path, &config));
    }
    for (base, field, range, want, margin) in drag_cases() {
        assert_binds(
            &config,
            |s| with(base, field, s),
            range,
            want,
            |d| margin(d, &config),
        );
    }
}

/// Each side of the footprint for each pivot: the design translated towards that side (no
/// length changes) until the pivot furthest that way crosses it; the design turned by half a
/// turn about the centre of its pivots' bounding box puts the other pivot furthest.
fn assert_footprint_binds<D: Rules>(
    base: D,
    config: &SearchConfig,
) -> Vec<(&'static str, usize, bool)> {
    let mut bound = Vec::new();
    let [lo, hi] = config.footprint;
    let pivots = base.pivots();
    let centre: [f64; 2] = std::array::from_fn(|k| {
        let v = pivots.iter().map(|p| p.1[k]);
        0.5 * (v.clone().fold(f64::INFINITY, f64::min) + v.fold(f64::NEG_INFINITY, f64::max))
    });
    let turned = base.moved(|p| [2.0 * centre[0] - p[0], 2.0 * centre[1] - p[1]]);
    for d in [base, turned] {
        for k in 0..2 {
            for up in [false, true] {
                let (sign, side) = if up { (1.0, hi[k]) } else { (-1.0, lo[k]) };
                // The pivot furthest towards the side, and its margin inside it.
                let inside = |p: [f64; 2]| sign * (side - p[k]);
                let (name, at) = d
                    .pivots()
                    .into_iter()
                    .min_by(|a, b| inside(a.1).total_cmp(&inside(b.1)))
                    .unwrap();
                let shifted = |s: f64| {
                    d.moved(|p| {
                        let mut p = p;
                        p[k] += sign * s;
                        p
                    })
                };
                let margin =
                    |d: &D| inside(d.pivots().into_iter().find(|p| p.0 == name).unwrap().1);
                assert_binds(
                    config,
                    shifted,
                    [0.0, inside(at) + 1e-3],
                    ("footprint", name),
                    margin,
                );
                bound.push((name, k, up));
            }
        }
    }
    bound
}

#[test]
fn each_footprint_side_refuses_a_pivot_just_outside_and_accepts_it_just_inside() {
    let config = SearchConfig::default();
    let sides = |name| (0..2).flat_map(move |k| [(name, k, false), (name, k, true)]);
    let four = assert_footprint_binds(known(Side::Right, 1.0).path, &config);
    for want in sides("crank_pivot").chain(sides("rocker_pivot")) {
        assert!(four.contains(&want), "{want:?} not bound: {four:?}");
    }
    // The six-bar's path crank pivot lies between the others either way: its rule is the
    // four-bar's; its input pivot and the path's rocker pivot bind on every side.
    let six = assert_footprint_binds(known(Side::Right, 1.0), &config);
    for want in sides("input_pivot").chain(sides("rocker_pivot")) {
        assert!(six.contains(&want), "{want:?} not bound: {six:?}");
    }
}

/// The class rules: the known six-bar's drag link (a double crank within every other bound)
/// as a four-bar is refused for its class, and so is a six-bar whose drag link is a
/// crank-rocker (the path four-bar's lengths, within every other bound).
#[test]
fn a_double_crank_is_no_four_bar_and_a_crank_rocker_no_drag_link() {
    let config = SearchConfig::default();
    let six = known(Side::Right, 1.0);
    let double_crank = FourBarDesign {
        arm: 0.25,
        ..six.drag_link()
    };
    let margins = transmission_margins(path_loop(&double_crank), &config);
    assert!(margins.iter().all(|&m| m > 0.1), "{margins:?}");
    let e = double_crank.check(&config).unwrap_err();
    assert_eq!(
        e,
        Infeasible::Grashof {
            of: "four-bar",
            class: GrashofClass::DoubleCrank,
            needs: GrashofClass::CrankRocker
        }
    );
    assert_eq!(
        e.to_string(),
        "the four-bar is a double crank, not a crank-rocker"
    );
    // The path's lengths as the drag link, its ground along the known one's direction.
    let (o4, p) = (six.path.crank_pivot, six.path);
    let g = path_loop(&p)[0];
    let a = 200f64.to_radians();
    let crank_rocker = SixBarDesign {
        input_pivot: [o4[0] + g * a.cos(), o4[1] + g * a.sin()],
        input_crank: p.crank,
        drag_coupler: p.coupler,
        output_link: p.rocker,
        ..six
    };
    let margins = transmission_margins(drag_loop(&crank_rocker), &config);
    assert!(margins.iter().all(|&m| m > 0.1), "{margins:?}");
    assert_eq!(
        crank_rocker.check(&config),
        Err(Infeasible::Grashof {
            of: "drag link",
            class: GrashofClass::CrankRocker,
            needs: GrashofClass::DoubleCrank
        })
    );
}
