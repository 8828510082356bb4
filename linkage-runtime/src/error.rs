//! Why a kinematic computation has no answer: plain data, no heap allocation.

use thiserror::Error;

/// Why a kinematic computation has no answer.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum LinkageError {
    /// The loop cannot close at this crank angle: the two circles of a dyad do not meet.
    #[error("the loop cannot close at q = {q} rad ({deg:.3} deg): the circles of dyad point {point} {reason}", deg = q.to_degrees())]
    NoClosure {
        q: f64,
        point: &'static str,
        reason: &'static str,
    },
    /// A wrist point for inverse kinematics that no crank angle reaches. (The point itself is
    /// the caller's: leaving it out keeps this type, and every `Result` of generated code, as
    /// small as the other variants; a larger error type measurably slowed the inlined `f64`
    /// terms.)
    #[error("no crank angle puts the wrist {point} there: {reason}")]
    OutOfReach {
        point: &'static str,
        reason: OutOfReach,
    },
    /// A non-finite input (NaN or infinity).
    #[error("non-finite input {name} = {value}")]
    NonFinite { name: &'static str, value: f64 },
}

/// Why no crank angle reaches a wrist point.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum OutOfReach {
    /// The point is not on the arc that the wrist's other link allows.
    #[error("it is {distance:.6} m from {other}, off the arc of radius {radius:.6} m that it must lie on")]
    OffArc {
        /// The wrist dyad's other centre.
        other: &'static str,
        /// The point's distance from `other`, m.
        distance: f64,
        /// The arc radius, m.
        radius: f64,
    },
    /// Crank and coupler together cannot reach the point.
    #[error("the crank and the coupler cannot reach it")]
    Unreachable,
    /// The point is on the crank axis, where the crank angle is undefined.
    #[error("it is on the crank axis")]
    OnCrankAxis,
}
