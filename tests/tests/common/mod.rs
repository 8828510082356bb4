//! What the property tests of `derivatives.rs` and `formulations.rs` share: random geometries of
//! the parametric gait trainer, and where each model's input closes the loop (its loop limits
//! and dead centres), sampled so that the hard cases come up on purpose.

// Each test file that includes this module uses part of it.
#![allow(dead_code)]

use linkage_runtime::{Mechanism, PointKind};
pub use linkage_sim::test_models::hard_pick;
use linkage_sim::test_models::{hard_crank_angle, hard_sample, HardPick};
use linkage_sim::{CrankRange, DeadCentreKind, FourBar, Input, Model};
use models::GaitTrainerParametric;
use proptest::prelude::*;
use std::f64::consts::PI;

/// Where a model's input closes the loop.
#[derive(Clone, Copy, Debug)]
enum Closes {
    /// A crank over a four-bar's closed-form range; a model that is no four-bar (`CrankDisc`,
    /// the slider and slot models) is taken to turn fully, which `models/cli/tests/finite.rs`
    /// checks (every crank model of the file answers at every angle).
    Crank(CrankRange),
    /// A linear input over its stroke (m), both ends loop limits.
    Stroke(f64, f64),
}

/// Where a model's input closes the loop, and its dead centres (crank and coupler collinear,
/// where the wrist's inverse kinematics has a double root).
#[derive(Clone, Debug)]
pub struct Domain {
    closes: Closes,
    dead: Vec<f64>,
}

impl Domain {
    /// The domain of `m`, or `None` where its loop closes nowhere. Dead centres come from the
    /// four-bar view ([`FourBar::dead_centre`]); models without one get none: `CrankDisc`,
    /// `OffsetSliderCrank` and `QuickReturn` have no wrist whose inverse kinematics would
    /// toggle there, and their forward kinematics are smooth there (the uniform draws cover
    /// those angles like any other).
    pub fn of(m: &dyn Model) -> Option<Domain> {
        if m.input() == Input::Prismatic {
            let (lo, hi) = stroke(&m.mechanism());
            return Some(Domain {
                closes: Closes::Stroke(lo, hi),
                dead: Vec::new(),
            });
        }
        let Ok(fb) = FourBar::from_model(m) else {
            return Some(Domain {
                closes: Closes::Crank(CrankRange {
                    ground_angle: 0.0,
                    lo: 0.0,
                    hi: PI,
                }),
                dead: Vec::new(),
            });
        };
        let dead = [DeadCentreKind::Extended, DeadCentreKind::Folded]
            .into_iter()
            .filter_map(|k| fb.dead_centre(k).ok().map(|(q, _)| q))
            .collect();
        Some(Domain {
            closes: Closes::Crank(fb.crank_range()?),
            dead,
        })
    }

    /// The dead centres, rad.
    pub fn dead_centres(&self) -> &[f64] {
        &self.dead
    }

    /// The domain less `margin` at every loop limit, with the dead centres that keep that
    /// margin; `None` where nothing is left. A crank that turns fully keeps its whole turn.
    pub fn inset(&self, margin: f64) -> Option<Domain> {
        let closes = match self.closes {
            Closes::Crank(r) => {
                let lo = if r.lo > 0.0 { r.lo + margin } else { 0.0 };
                let hi = if r.hi < PI { r.hi - margin } else { PI };
                Closes::Crank(CrankRange { lo, hi, ..r })
            }
            Closes::Stroke(lo, hi) => Closes::Stroke(lo + margin, hi - margin),
        };
        let nonempty = match closes {
            Closes::Crank(r) => r.lo <= r.hi,
            Closes::Stroke(lo, hi) => lo <= hi,
        };
        let mut inset = Domain {
            closes,
            dead: Vec::new(),
        };
        inset.dead = self
            .dead
            .iter()
            .copied()
            .filter(|&q| inset.contains(q))
            .collect();
        nonempty.then_some(inset)
    }

    /// Whether `q` lies in the domain (for [`Domain::inset`]'s, farther than its margin from
    /// every loop limit).
    pub fn contains(&self, q: f64) -> bool {
        match self.closes {
            Closes::Crank(r) => {
                let phi = linkage_sim::wrap_angle(q - r.ground_angle).abs();
                r.lo <= phi && phi <= r.hi
            }
            Closes::Stroke(lo, hi) => lo <= q && q <= hi,
        }
    }

    /// The input at `pick` ([`HardPick`]) and its distance from the nearest loop limit
    /// (infinite without limits).
    pub fn sample(&self, pick: HardPick) -> (f64, f64) {
        match self.closes {
            Closes::Crank(r) => hard_crank_angle(&r, &self.dead, pick),
            Closes::Stroke(lo, hi) => hard_sample(
                |t, _| lo + t * (hi - lo),
                &[(lo, 1.0), (hi, -1.0)],
                hi - lo,
                &self.dead,
                pick,
            ),
        }
    }
}

/// The stroke of a linear input (m) in closed form: the ram `R = G + q (cos a, sin a)` carries
/// a dyad on a ground point `D`, whose loop closes while `|R - D| <= la + lb`. Panics unless the
/// dyad cannot fold on the rail (the distance from `D` to the rail exceeds `|la - lb|`), so that
/// the stroke's ends are its only loop limits: true of `LinearRocker`.
fn stroke(mech: &Mechanism) -> (f64, f64) {
    let ground = |i: usize| match mech.points[i].kind {
        PointKind::Ground { at } => Some(at),
        _ => None,
    };
    let (ram, pivot, angle) = mech
        .points
        .iter()
        .enumerate()
        .find_map(|(i, p)| match p.kind {
            PointKind::Linear { pivot, angle } => Some((i, pivot, angle)),
            _ => None,
        })
        .expect("a linear input");
    let (d, la, lb) = mech
        .points
        .iter()
        .find_map(|p| match p.kind {
            PointKind::Dyad {
                a,
                length_a,
                b,
                length_b,
                ..
            } if a == ram => Some((ground(b)?, length_a, length_b)),
            PointKind::Dyad {
                a,
                length_a,
                b,
                length_b,
                ..
            } if b == ram => Some((ground(a)?, length_a, length_b)),
            _ => None,
        })
        .expect("a dyad on the ram and a ground point");
    let g = ground(pivot).expect("the rail through a ground point");
    let r = [d[0] - g[0], d[1] - g[1]];
    let along = r[0] * angle.cos() + r[1] * angle.sin();
    let off2 = r[0] * r[0] + r[1] * r[1] - along * along;
    assert!(off2 > (la - lb) * (la - lb), "the dyad folds on the rail");
    let half = ((la + lb) * (la + lb) - off2).sqrt();
    (along - half, along + half)
}

/// Random geometries and mass properties around the gait trainer's. `wide`: crank 0.5 to 2,
/// coupler 0.3 to 1.5, rocker 0.5 to 1.5 times the gait trainer's and the rocker pivot 0.8 to
/// 1.2 times (Grashof crank-rockers, double rockers and non-Grashof triple rockers, whose
/// cranks stop at loop limits); else crank, coupler, rocker and pivot within +-15 % (mostly
/// crank-rockers, some triple rockers), where central differences keep their accuracy (with
/// a short coupler on a long crank the coupler swings so fast that the differences of dd11
/// lose the 1e-6 relative accuracy of the checks: 6e-6 seen). The footplate arm 0.5 to 1.5
/// times at -90 to -20 deg, masses and inertias within a factor of two, centres of mass
/// anywhere near their link.
pub fn random_gait_trainer(wide: bool) -> impl Strategy<Value = GaitTrainerParametric> {
    let d = GaitTrainerParametric::default();
    let (crank, coupler, rocker, pivot) = if wide {
        (0.5..2.0f64, 0.3..1.5f64, 0.5..1.5f64, 0.8..1.2f64)
    } else {
        (0.85..1.15, 0.85..1.15, 0.85..1.15, 0.85..1.15)
    };
    (
        (crank, coupler, rocker),
        (pivot.clone(), pivot, 0.5..1.5f64, -90.0..-20.0f64),
        (0.5..2.0f64, 0.5..2.0f64, 0.5..2.0f64, 0.5..2.0f64),
        (-0.1..0.1f64, -0.05..0.05f64, 0.0..0.44f64, -0.05..0.05f64),
        (0.0..0.18f64, 0.0..0.45f64, -0.05..0.05f64, 0.5..2.0f64),
    )
        .prop_map(move |(l, o, m, c1, c2)| GaitTrainerParametric {
            l1: d.l1 * l.0,
            l2: d.l2 * l.1,
            l4: d.l4 * l.2,
            o4x: d.o4x * o.0,
            o4y: d.o4y * o.1,
            l3: d.l3 * o.2,
            arm_angle: o.3.to_radians(),
            m1: d.m1 * m.0,
            m2: d.m2 * m.1,
            m3: d.m3 * m.2,
            m4: d.m4 * m.3,
            c1_along: c1.0,
            c1_across: c1.1,
            c2_along: c1.2,
            c2_across: c1.3,
            c3_along: c2.0,
            c4_along: c2.1,
            c4_across: c2.2,
            i2: d.i2 * c2.3,
            ..d
        })
}
