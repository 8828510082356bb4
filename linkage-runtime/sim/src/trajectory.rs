//! Reference motions of the crank: joint-space polynomial segments, the wrist-arc plan of
//! experiment E2 (which ends exactly at a dead centre) and full crank revolutions (E7). The
//! four-bar geometry and the dead centres the plan works on are in [`crate::four_bar`].
//!
//! Every trajectory returns the crank angle `q`, its rate `qd` and its acceleration `qdd` from
//! analytic expressions; nothing here differences samples.
//!
//! - [`Trajectory`], [`JointSample`], [`TrajectoryError`]: what every reference motion offers
//!   (this file).
//! - `joint`: joint-space segments, [`PolySegment`] (cubic, quintic), [`Constant`] and [`Hold`].
//! - `revolutions`: [`Revolutions`], full crank turns in a [`Direction`] (E7).
//! - `wrist_arc`: [`WristArcPlan`], the wrist along its rocker arc to a dead centre (E2), x
//!   a cubic or quintic in time ([`ArcProfile`]), and its [`WristSample`].

mod joint;
mod revolutions;
mod wrist_arc;

pub use joint::{Constant, Hold, PolySegment};
pub use revolutions::{Direction, Revolutions, DEFAULT_CYCLE_TIME};
pub use wrist_arc::{ArcProfile, WristArcPlan, WristSample};

// The test fixture `crate::test_models` builds its closed form on the same dual helper.
#[cfg(any(test, feature = "fixtures"))]
pub(crate) use wrist_arc::datan2;

use crate::{FourBarError, LinkageError};
use thiserror::Error;

pub use linkage_runtime::JointSample;

/// Why a trajectory cannot be built or sampled.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum TrajectoryError {
    /// A non-finite argument.
    #[error("{name} must be finite, got {value}")]
    NonFinite { name: &'static str, value: f64 },
    /// An argument that must be strictly positive.
    #[error("{name} must be positive, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    /// A sample time outside `[0, duration]`.
    #[error("t = {t} s is outside the trajectory's time span [0, {duration}] s")]
    OutOfRange { t: f64, duration: f64 },
    /// The model's structure is not the crank + wrist dyad four-bar the planner needs.
    #[error("model {model} is not a four-bar this planner understands: {reason}")]
    NotAFourBar { model: &'static str, reason: String },
    /// The requested motion is impossible (unreachable target, wrong branch, ...).
    #[error("cannot plan this motion: {reason}")]
    Infeasible { reason: String },
    /// The plan evaluated to a non-finite value.
    #[error("the plan has no finite value at t = {t} s: {reason}")]
    Singular { t: f64, reason: String },
    /// The model's inverse kinematics failed along the plan.
    #[error("inverse kinematics failed at t = {t} s: {source}")]
    Ik {
        t: f64,
        #[source]
        source: LinkageError,
    },
    /// The model's inverse kinematics disagrees with the plan's own closed form.
    #[error("at t = {t} s the model's inverse kinematics gives q = {q_ik} rad but the plan's closed form gives {q_plan} rad")]
    IkMismatch { t: f64, q_ik: f64, q_plan: f64 },
    /// A kinematic evaluation of the model failed.
    #[error(transparent)]
    Linkage(#[from] LinkageError),
}

impl From<FourBarError> for TrajectoryError {
    fn from(e: FourBarError) -> Self {
        match e {
            FourBarError::NotAFourBar { model, reason } => Self::NotAFourBar { model, reason },
            FourBarError::Infeasible { reason } => Self::Infeasible { reason },
            FourBarError::Linkage(e) => Self::Linkage(e),
        }
    }
}

fn finite(name: &'static str, value: f64) -> Result<f64, TrajectoryError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TrajectoryError::NonFinite { name, value })
    }
}

fn positive(name: &'static str, value: f64) -> Result<f64, TrajectoryError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(TrajectoryError::NotPositive { name, value })
    }
}

/// Checks `t` against `[0, duration]`, allowing a relative rounding slack of 1e-9 (so that
/// `k / rate` for the last control step is accepted), and clamps it into the interval.
fn check_time(t: f64, duration: f64) -> Result<f64, TrajectoryError> {
    finite("t", t)?;
    let slack = 1e-9 * duration.max(1.0);
    if t < -slack || t > duration + slack {
        return Err(TrajectoryError::OutOfRange { t, duration });
    }
    Ok(t.clamp(0.0, duration))
}

/// A reference motion of the crank over `[0, duration()]`.
///
/// Object safe, so simulations take `&dyn Trajectory`.
pub trait Trajectory {
    /// Length of the motion, seconds.
    fn duration(&self) -> f64;
    /// The reference state at time `t` (seconds from the start), `0 <= t <= duration()`.
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError>;
}

impl<T: Trajectory + ?Sized> Trajectory for &T {
    fn duration(&self) -> f64 {
        (**self).duration()
    }
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        (**self).sample(t)
    }
}

impl<T: Trajectory + ?Sized> Trajectory for Box<T> {
    fn duration(&self) -> f64 {
        (**self).duration()
    }
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        (**self).sample(t)
    }
}

/// Helpers of the tests of the trajectory modules.
#[cfg(test)]
pub(crate) mod test_support {
    use super::Trajectory;

    /// Checks `qd` and `qdd` of `traj` against central differences of `q` and `qd` at `t`.
    ///
    /// Step `h`: the truncation error of a central difference is `h^2 q''' / 6` and the
    /// rounding error `eps |q| / h`; the tolerance `tol` is set per call from these.
    pub(crate) fn check_derivatives(traj: &dyn Trajectory, t: f64, h: f64, tol: f64) {
        let a = traj.sample(t - h).unwrap();
        let b = traj.sample(t + h).unwrap();
        let m = traj.sample(t).unwrap();
        let qd_fd = (b.q - a.q) / (2.0 * h);
        let qdd_fd = (b.qd - a.qd) / (2.0 * h);
        assert!(
            (qd_fd - m.qd).abs() <= tol * (1.0 + m.qd.abs()),
            "t = {t}: qd = {} but central difference {qd_fd}",
            m.qd
        );
        assert!(
            (qdd_fd - m.qdd).abs() <= tol * (1.0 + m.qdd.abs()),
            "t = {t}: qdd = {} but central difference {qdd_fd}",
            m.qdd
        );
    }
}
