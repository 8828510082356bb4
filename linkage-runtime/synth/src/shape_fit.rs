//! The four-bar whose footplate curve passes nearest the target points: the shape error
//! (RMS distance of each target point to the curve, what a motor with a varying speed could
//! reach) minimised under the synthesis's constraints, and the crank-angle profile that
//! realises it.
//!
//! Levenberg-Marquardt (the search's [`crate::search`] parametrisation, so that every design
//! is a Grashof crank-rocker within the transmission and link bounds) on the `n` distances
//! `|footplate(q_i) - p_i|`, `q_i` the crank angle of the curve's point nearest to `p_i`
//! ([`nearest_on_curve`]). The distance's derivative with respect to the design at the
//! nearest point is its partial derivative at fixed `q_i` (the nearest point is a stationary
//! point of the distance along the curve), so each Jacobian finds the nearest points once and
//! differences the design with the angles held.

use crate::design::FourBarDesign;
use crate::driven::Driven;
use crate::evaluate::{check_inputs, nearest_on_curve, SynthError, NEWTON_STEPS, SHAPE_GRID};
use crate::search::{feasible, forward_differences, refine, Objective, Run, SearchConfig, Space};
use crate::{MassModel, Target};
use nalgebra::DMatrix;
use std::time::Instant;

/// A four-bar fitted on its shape error.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeFit {
    /// The design (its phase and sense as started: the shape does not depend on them).
    pub design: FourBarDesign,
    /// RMS distance of the target points to its footplate curve, m.
    pub shape_rms: f64,
    /// The crank angle (rad, in [0, 2 pi)) of the curve's point nearest to each target point.
    pub angles: Vec<f64>,
    /// Objective evaluations spent.
    pub evaluations: usize,
}

/// Unknowns of a four-bar in the search's parametrisation.
const DIM: usize = 10;

/// The shape objective: `n` distances and the six link-bound penalties.
struct Shape<'a, 'r> {
    run: &'a Run<'r>,
    space: &'a Space,
}

impl Shape<'_, '_> {
    /// The distances of `d` with the crank angles `angles` held, and its penalties.
    fn at_angles(&self, d: &FourBarDesign, angles: &[f64], out: &mut [f64]) -> Option<()> {
        let points = &self.run.target.points;
        let distance = |i: usize, f: [f64; 2]| {
            out[i] = (f[0] - points[i][0]).hypot(f[1] - points[i][1]);
        };
        d.footplates_at(angles.iter().copied(), distance).ok()?;
        self.space.penalties(d, &mut out[points.len()..]);
        out.iter().all(|v| v.is_finite()).then_some(())
    }

    /// The nearest points' crank angles of `d`.
    fn nearest(&self, d: &FourBarDesign) -> Option<Vec<f64>> {
        let near = nearest_on_curve(d, &self.run.target.points).ok()?;
        Some(near.into_iter().map(|(q, _)| q).collect())
    }
}

impl Objective for Shape<'_, '_> {
    fn dim(&self) -> usize {
        DIM
    }

    fn rows(&self) -> usize {
        self.run.target.t.len() + 6
    }

    /// The grid over the turn and the Newton steps (terms and footplate) over the samples.
    fn cost(&self) -> usize {
        SHAPE_GRID.div_ceil(self.run.target.t.len()) + 2 * NEWTON_STEPS
    }

    fn residuals(&self, z: &[f64], out: &mut [f64]) -> Option<()> {
        let d = self.space.decode(z);
        let angles = self.nearest(&d)?;
        self.at_angles(&d, &angles, out)
    }

    fn jacobian_cost(&self) -> usize {
        self.cost() + DIM + 1
    }

    fn jacobian(&self, z: &[f64]) -> Option<DMatrix<f64>> {
        let angles = self.nearest(&self.space.decode(z))?;
        forward_differences(z, self.rows(), |z, out| {
            self.at_angles(&self.space.decode(z), &angles, out)
        })
    }
}

/// LM patience (in evaluations of the residuals per unknown) of each start.
const PATIENCE: usize = 40;

/// Minimises the shape error of four-bars on `target` from each of `starts` (feasible
/// designs, e.g. [`crate::SearchResult::designs`]) within `config`'s constraints and at most
/// `budget` evaluations; the best feasible result. `progress` receives a line per start.
pub fn minimise_shape(
    target: &Target,
    config: &SearchConfig,
    starts: &[FourBarDesign],
    budget: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<ShapeFit, SynthError> {
    let load = vec![[0.0; 2]; target.t.len()];
    check_inputs(target, &load)?;
    let mass = MassModel::default();
    let run = Run::new(target, &load, &mass, budget);
    let clock = Instant::now();
    let mut best: Option<ShapeFit> = None;
    for (k, start) in starts.iter().enumerate() {
        // Each start its share, so that one slow fit cannot starve the others.
        run.stage(budget / starts.len());
        if run.stage_done() {
            break;
        }
        let space = Space::new(config, start.branch, start.sense);
        let objective = Shape {
            run: &run,
            space: &space,
        };
        let Some((_, z)) = refine(&run, &objective, &space.encode(start), PATIENCE) else {
            continue;
        };
        let design = space.decode(&z);
        if !feasible(&design, config) {
            continue;
        }
        let Ok(near) = nearest_on_curve(&design, &target.points) else {
            continue;
        };
        let n = near.len() as f64;
        let shape_rms = (near.iter().map(|(_, e)| e * e).sum::<f64>() / n).sqrt();
        progress(&format!(
            "shape fit {}/{}: {:.2} mm RMS ({} evaluations, {:.2} s)",
            k + 1,
            starts.len(),
            1000.0 * shape_rms,
            run.evaluations.get(),
            clock.elapsed().as_secs_f64()
        ));
        if best.as_ref().is_none_or(|b| shape_rms < b.shape_rms) {
            best = Some(ShapeFit {
                design,
                shape_rms,
                angles: near.iter().map(|(q, _)| *q).collect(),
                evaluations: 0,
            });
        }
    }
    let mut fit = best.ok_or(SynthError::NoFeasibleDesign {
        evaluations: run.evaluations.get(),
    })?;
    fit.evaluations = run.evaluations.get();
    Ok(fit)
}
