//! Every figure of merit of one design on one target: the timed path error (constant crank
//! speed), the shape error (the motor may vary its speed), the transmission angle and the motor
//! effort with the measured load.

use crate::driven::Driven;
use crate::effort::{torque_profile, MassModel, TorqueRow};
use crate::Target;
use linkage_sim::LinkageError;
use std::f64::consts::TAU;
use thiserror::Error;

/// Why a synthesis or an evaluation cannot be done; each names the offending value.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SynthError {
    /// The target has too few samples.
    #[error("the target has {0} samples: at least {min} are needed", min = crate::target::MIN_ROWS)]
    TargetTooShort(usize),
    /// The target's times are not strictly increasing, or are not finite, or its points are not
    /// finite.
    #[error("target sample {index}: {reason}")]
    TargetSample { index: usize, reason: String },
    /// The load has a different number of samples from the target.
    #[error("the load has {load} samples, the target {target}: one force per target sample")]
    LoadLength { load: usize, target: usize },
    /// A load sample is not finite.
    #[error("load sample {index} = {value:?} N is not finite")]
    LoadSample { index: usize, value: [f64; 2] },
    /// A search setting is out of range.
    #[error("config: {name} = {value}: {reason}")]
    Config {
        name: &'static str,
        value: String,
        reason: String,
    },
    /// The design does not close its loop at a crank angle the motion needs.
    #[error("the design does not assemble at crank angle q = {q} rad: {source}")]
    Linkage {
        q: f64,
        #[source]
        source: LinkageError,
    },
    /// No design met the constraints within the budget.
    #[error("no design within the constraints was found in {evaluations} evaluations")]
    NoFeasibleDesign { evaluations: usize },
}

/// Checks that a target and its load can be evaluated: enough samples, strictly increasing
/// finite times, finite points, one finite force per sample.
pub fn check_inputs(target: &Target, load: &[[f64; 2]]) -> Result<(), SynthError> {
    let n = target.t.len();
    if n < crate::target::MIN_ROWS {
        return Err(SynthError::TargetTooShort(n));
    }
    if target.points.len() != n {
        return Err(SynthError::TargetSample {
            index: target.points.len().min(n),
            reason: format!("{} points for {n} times", target.points.len()),
        });
    }
    for (i, (t, p)) in target.t.iter().zip(&target.points).enumerate() {
        if !t.is_finite() || (i > 0 && *t <= target.t[i - 1]) {
            return Err(SynthError::TargetSample {
                index: i,
                reason: format!("t = {t} s does not follow the sample before"),
            });
        }
        if !p.iter().all(|v| v.is_finite()) {
            return Err(SynthError::TargetSample {
                index: i,
                reason: format!("point {p:?} m is not finite"),
            });
        }
    }
    if load.len() != n {
        return Err(SynthError::LoadLength {
            load: load.len(),
            target: n,
        });
    }
    if let Some((index, value)) = load
        .iter()
        .enumerate()
        .find(|(_, f)| !f.iter().all(|v| v.is_finite()))
    {
        return Err(SynthError::LoadSample {
            index,
            value: *value,
        });
    }
    Ok(())
}

/// Every figure of merit of one design on one target.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The footplate at each target time (timed, constant crank speed), m.
    pub path: Vec<[f64; 2]>,
    /// RMS over the target samples of |footplate(phase + sense w t) - target(t)|, m.
    pub timed_rms: f64,
    /// The largest of those distances, m.
    pub timed_max: f64,
    /// RMS distance of each target point to the footplate curve, m.
    pub shape_rms: f64,
    /// The crank angle (rad, in [0, 2 pi)) of the curve's point nearest to each target point:
    /// the crank-angle profile that realises the shape fit.
    pub shape_angles: Vec<f64>,
    /// The worst transmission angle over the turn, `min(mu_min, 180 - mu_max)`, degrees (see
    /// [`Driven::min_transmission`]).
    pub min_transmission_deg: f64,
    /// The timed motion's torque at each target sample.
    pub torque: Vec<TorqueRow>,
    /// RMS crank torque over the samples, N m.
    pub torque_rms: f64,
    /// Largest |crank torque|, N m.
    pub torque_peak: f64,
    /// Largest |motor power|, W.
    pub power_peak: f64,
}

/// The footplate at each target time for the constant crank speed `w = 2 pi / T`, in order,
/// to `each(i, footplate)`, in SIMD lanes with no heap ([`Driven::footplates_at`]). The error
/// is the first sample's at which the linkage fails (`each` has then seen some samples).
pub fn timed_footplates(
    design: &impl Driven,
    target: &Target,
    each: impl FnMut(usize, [f64; 2]),
) -> Result<(), SynthError> {
    let period = target.period();
    let angles = target.t.iter().map(|&t| design.crank_angle(t, period));
    design
        .footplates_at(angles, each)
        .map_err(|(q, source)| SynthError::Linkage { q, source })
}

/// The footplate at each target time for the constant crank speed ([`timed_footplates`]).
pub fn timed_path(design: &impl Driven, target: &Target) -> Result<Vec<[f64; 2]>, SynthError> {
    let mut path = Vec::with_capacity(target.t.len());
    timed_footplates(design, target, |_, f| path.push(f))?;
    Ok(path)
}

/// Crank angles per turn on which the shape error's nearest points are first sought.
pub const SHAPE_GRID: usize = 1440;
/// Newton steps of the nearest point's refinement, at most.
pub const NEWTON_STEPS: usize = 6;

/// For each target point the crank angle of the nearest point of the footplate curve (rad in
/// [0, 2 pi)) and its distance (m): the nearest of a 0.25 deg grid, then refined by Newton's
/// method on the squared distance with the generated `J` and `dJ/dq` (kept within one grid step).
pub fn nearest_on_curve(
    design: &impl Driven,
    points: &[[f64; 2]],
) -> Result<Vec<(f64, f64)>, SynthError> {
    let step = TAU / SHAPE_GRID as f64;
    let mut curve = vec![[0.0; 2]; SHAPE_GRID];
    design
        .footplates_at((0..SHAPE_GRID).map(|k| k as f64 * step), |k, f| {
            curve[k] = f
        })
        .map_err(|(q, source)| SynthError::Linkage { q, source })?;
    let foot = design.footplate_fn();
    let mass = MassModel::default();
    let terms_at = design.terms_fn(&mass);
    points
        .iter()
        .map(|p| {
            let dist2 = |f: [f64; 2]| (f[0] - p[0]).powi(2) + (f[1] - p[1]).powi(2);
            let (k, _) = curve
                .iter()
                .enumerate()
                .map(|(k, f)| (k, dist2(*f)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("the grid is not empty");
            let q0 = k as f64 * step;
            let (mut q, mut best) = (q0, dist2(curve[k]));
            for _ in 0..NEWTON_STEPS {
                let t = terms_at(q, 0.0).map_err(|source| SynthError::Linkage { q, source })?;
                let e = [t.footplate[0] - p[0], t.footplate[1] - p[1]];
                let grad = t.jacobian[0] * e[0] + t.jacobian[1] * e[1];
                let curv = t.jacobian[0].powi(2)
                    + t.jacobian[1].powi(2)
                    + t.jacobian_dq[0] * e[0]
                    + t.jacobian_dq[1] * e[1];
                if curv <= 0.0 {
                    break;
                }
                let next = (q - grad / curv).clamp(q0 - step, q0 + step);
                let f = foot(next).map_err(|source| SynthError::Linkage { q: next, source })?;
                if dist2(f) >= best {
                    break;
                }
                (q, best) = (next, dist2(f));
            }
            Ok((q.rem_euclid(TAU), best.sqrt()))
        })
        .collect()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    (sum / n as f64).sqrt()
}

/// Every figure of merit of `design` on `target`, with the load `load[i]` (N) at `target.t[i]`
/// and the bodies of `mass`.
pub fn evaluate(
    design: &impl Driven,
    target: &Target,
    load: &[[f64; 2]],
    mass: &MassModel,
) -> Result<Evaluation, SynthError> {
    check_inputs(target, load)?;
    let path = timed_path(design, target)?;
    let errors: Vec<f64> = path
        .iter()
        .zip(&target.points)
        .map(|(f, p)| (f[0] - p[0]).hypot(f[1] - p[1]))
        .collect();
    let nearest = nearest_on_curve(design, &target.points)?;
    let torque = torque_profile(design, target, load, mass)?;
    Ok(Evaluation {
        timed_rms: rms(errors.iter().copied()),
        timed_max: errors.iter().copied().fold(0.0, f64::max),
        shape_rms: rms(nearest.iter().map(|n| n.1)),
        shape_angles: nearest.iter().map(|n| n.0).collect(),
        min_transmission_deg: design.min_transmission().to_degrees(),
        torque_rms: rms(torque.iter().map(|r| r.tau)),
        torque_peak: torque.iter().map(|r| r.tau.abs()).fold(0.0, f64::max),
        power_peak: torque.iter().map(|r| r.power.abs()).fold(0.0, f64::max),
        torque,
        path,
    })
}
