//! How far a model's footplate is from a target path when the crank turns at constant speed:
//! the baseline measurement of a design (docs/gait-trainer.md#beyond-the-seed; the synthesis
//! will let the speed vary).
//!
//! One target cycle of period `T` is matched with one crank turn, `q(t) = q0 + s 2 pi t / T`
//! (`s = +1` counter-clockwise, `-1` clockwise). For each start angle `q0` on a 0.1 deg grid and
//! each sense, the best placement of the target is in closed form: the shift that matches the
//! centroids and, when scaling is allowed, the least-squares scale of the target about its
//! centroid (kept >= 0: a negative scale would turn the stride upside down). The result is the
//! smallest RMS distance between time-matched points.

use crate::Target;
use linkage_sim::{LinkageError, Model};
use std::f64::consts::TAU;

/// The best constant-speed match of a footplate path to a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantSpeedFit {
    /// RMS distance between target and footplate points, m.
    pub rms: f64,
    /// Crank angle at `t = 0`, rad in [0, 2 pi).
    pub q0: f64,
    /// +1: the crank turns counter-clockwise, -1: clockwise.
    pub sense: f64,
    /// Scale applied to the target about its centroid (1 without scaling).
    pub scale: f64,
    /// Where the target's centroid is placed, m (the footplate path's centroid).
    pub centroid: [f64; 2],
}

/// Grid of start angles, per turn.
const STEPS: usize = 3600;

fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len() as f64;
    let (x, y) = points
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p[0], y + p[1]));
    [x / n, y / n]
}

/// The best match of `model`'s footplate at constant crank speed to `target`, one target cycle
/// of `period` s per crank turn; `scaled` lets the target be scaled about its centroid.
pub fn constant_speed_fit(
    model: &dyn Model,
    target: &Target,
    period: f64,
    scaled: bool,
) -> Result<ConstantSpeedFit, LinkageError> {
    // The footplate on a fine grid of one turn, then looked up by linear interpolation.
    let path: Vec<[f64; 2]> = (0..STEPS)
        .map(|k| Ok(model.terms(k as f64 * TAU / STEPS as f64, 0.0)?.footplate))
        .collect::<Result<_, LinkageError>>()?;
    let at = |q: f64| {
        let u = q.rem_euclid(TAU) / TAU * STEPS as f64;
        let (k, f) = (u.floor() as usize % STEPS, u.fract());
        let (a, b) = (path[k], path[(k + 1) % STEPS]);
        [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]
    };
    let c = centroid(&target.points);
    let rel: Vec<[f64; 2]> = target
        .points
        .iter()
        .map(|p| [p[0] - c[0], p[1] - c[1]])
        .collect();
    let spread: f64 = rel.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum();
    let n = rel.len() as f64;
    let mut best: Option<ConstantSpeedFit> = None;
    for sense in [1.0, -1.0] {
        for k in 0..STEPS {
            let q0 = k as f64 * TAU / STEPS as f64;
            let foot: Vec<[f64; 2]> = target
                .t
                .iter()
                .map(|&t| at(q0 + sense * TAU * t / period))
                .collect();
            let fc = centroid(&foot);
            let frel: Vec<[f64; 2]> = foot.iter().map(|f| [f[0] - fc[0], f[1] - fc[1]]).collect();
            let scale = if scaled && spread > 0.0 {
                let dot: f64 = rel
                    .iter()
                    .zip(&frel)
                    .map(|(r, f)| r[0] * f[0] + r[1] * f[1])
                    .sum();
                (dot / spread).max(0.0)
            } else {
                1.0
            };
            let sum: f64 = rel
                .iter()
                .zip(&frel)
                .map(|(r, f)| (scale * r[0] - f[0]).powi(2) + (scale * r[1] - f[1]).powi(2))
                .sum();
            let rms = (sum / n).sqrt();
            if best.is_none_or(|b| rms < b.rms) {
                best = Some(ConstantSpeedFit {
                    rms,
                    q0,
                    sense,
                    scale,
                    centroid: fc,
                });
            }
        }
    }
    Ok(best.expect("the grid is not empty"))
}
