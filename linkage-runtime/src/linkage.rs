//! The trait every generated model implements, and the values it returns.

use crate::{Mechanism, Real};
use thiserror::Error;

/// Why a kinematic computation has no answer.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum LinkageError {
    /// The loop cannot close at this crank angle: the two circles of a dyad do not meet.
    #[error("the loop cannot close at q = {q} rad ({deg:.3} deg): the circles of dyad point {point} {reason}", deg = q.to_degrees())]
    NoClosure {
        q: f64,
        point: &'static str,
        reason: &'static str,
    },
    /// A wrist point for inverse kinematics that no crank angle reaches.
    #[error("no crank angle puts the wrist {point} at ({x}, {y}) m: {reason}")]
    OutOfReach {
        x: f64,
        y: f64,
        point: &'static str,
        reason: String,
    },
    /// A non-finite input (NaN or infinity).
    #[error("non-finite input {name} = {value}")]
    NonFinite { name: &'static str, value: f64 },
}

/// Positions of every point and the absolute angle of every link at one crank angle.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose<S> {
    /// The crank angle, radians.
    pub q: S,
    /// Point positions (metres), indexed like [`Linkage::POINT_NAMES`].
    pub points: Vec<[S; 2]>,
    /// Absolute angle of each link's frame x axis in (-pi, pi], indexed like
    /// [`Linkage::LINK_NAMES`].
    pub link_angles: Vec<S>,
    /// World position of every mass element, in the order of [`Mechanism::links`] and then
    /// [`crate::LinkDef::masses`].
    pub coms: Vec<[S; 2]>,
    /// The point names (same as [`Linkage::POINT_NAMES`]).
    pub names: &'static [&'static str],
}

impl<S: Copy> Pose<S> {
    /// Position of the point called `name`.
    pub fn point(&self, name: &str) -> Option<[S; 2]> {
        self.names
            .iter()
            .position(|n| *n == name)
            .map(|i| self.points[i])
    }
}

/// Every dynamics term of the model at one state, computed in a single pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terms<S> {
    /// Generalised inertia d11(q), kg m^2.
    pub d11: S,
    /// d d11 / dq, kg m^2 / rad.
    pub dd11: S,
    /// c11(q, qdot) = dd11 qdot / 2, so the Coriolis torque is `c11 * qdot`.
    pub c11: S,
    /// Gravity torque g(q) = dP/dq, N m.
    pub g: S,
    /// Potential energy P(q), J (zero height at the crank axis).
    pub potential: S,
    /// Kinetic energy d11 qdot^2 / 2, J.
    pub kinetic: S,
    /// Footplate position, m.
    pub footplate: [S; 2],
    /// Footplate Jacobian J = d footplate / dq, m/rad.
    pub jacobian: [S; 2],
    /// dJ/dq, m/rad^2.
    pub jacobian_dq: [S; 2],
}

impl<S: Real> Terms<S> {
    /// Motor torque `tau = d11 qddot + c11 qdot + g - J^T F` for a footplate force `force` (N,
    /// world frame).
    pub fn torque(&self, qd: S, qdd: S, force: [S; 2]) -> S {
        self.d11 * qdd + self.c11 * qd + self.g
            - (self.jacobian[0] * force[0] + self.jacobian[1] * force[1])
    }
}

/// One crank-angle solution of the wrist inverse kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution<S> {
    /// Side of the crank tip relative to the directed line crank pivot -> wrist.
    pub branch: crate::Side,
    /// Crank angle, radians in (-pi, pi].
    pub q: S,
}

/// Operation counts of one evaluation of a generated function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    pub adds: u32,
    pub muls: u32,
    pub divs: u32,
    pub negs: u32,
    pub sqrts: u32,
    /// sin, cos, sin_cos (one call each) and atan2.
    pub transcendentals: u32,
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} div, {} neg, {} sqrt, {} transcendental",
            self.adds, self.muls, self.divs, self.negs, self.sqrts, self.transcendentals
        )
    }
}

/// A planar one-degree-of-freedom linkage driven by a crank at angle `q`.
///
/// Implemented by the code that `linkage!` generates: every method is straight-line code,
/// specialised for the model, generic over the scalar `S` (f32, f64, dual numbers).
pub trait Linkage {
    /// The model's name as written in the models file.
    const NAME: &'static str;
    /// Point names in construction order.
    const POINT_NAMES: &'static [&'static str];
    /// Link names (body names, or `"A-B"`).
    const LINK_NAMES: &'static [&'static str];
    /// Name of the footplate point.
    const FOOTPLATE: &'static str;
    /// Name of the wrist point (the dyad point joined to the crank tip) used by
    /// [`Linkage::wrist_ik`].
    const WRIST: &'static str;
    /// The generated source of this model's implementation.
    const SOURCE: &'static str;
    /// Operation counts of one [`Linkage::terms`] call.
    const TERMS_OP_COUNTS: OpCounts;

    /// Structure and mass properties with the current parameter values.
    fn mechanism(&self) -> Mechanism;
    /// Every point, link angle and centre of mass at crank angle `q`.
    fn pose<S: Real>(&self, q: S) -> Result<Pose<S>, LinkageError>;
    /// The footplate point.
    fn footplate<S: Real>(&self, q: S) -> Result<[S; 2], LinkageError>;
    /// d11(q).
    fn d11<S: Real>(&self, q: S) -> Result<S, LinkageError>;
    /// d d11 / dq.
    fn d11_dq<S: Real>(&self, q: S) -> Result<S, LinkageError>;
    /// c11(q, qdot).
    fn c11<S: Real>(&self, q: S, qd: S) -> Result<S, LinkageError>;
    /// g(q) = dP/dq.
    fn gravity<S: Real>(&self, q: S) -> Result<S, LinkageError>;
    /// P(q).
    fn potential<S: Real>(&self, q: S) -> Result<S, LinkageError>;
    /// d11(q) qdot^2 / 2.
    fn kinetic<S: Real>(&self, q: S, qd: S) -> Result<S, LinkageError>;
    /// J(q) = d footplate / dq.
    fn jacobian<S: Real>(&self, q: S) -> Result<[S; 2], LinkageError>;
    /// dJ/dq.
    fn jacobian_dq<S: Real>(&self, q: S) -> Result<[S; 2], LinkageError>;
    /// All dynamics terms in one pass sharing subexpressions.
    fn terms<S: Real>(&self, q: S, qd: S) -> Result<Terms<S>, LinkageError>;
    /// Both crank angles that put the wrist at `wrist` (it must lie on the arc its other link
    /// allows).
    fn wrist_ik<S: Real>(&self, wrist: [S; 2]) -> Result<[IkSolution<S>; 2], LinkageError>;

    /// Motor torque `tau = d11 qddot + c11 qdot + g - J^T F` for footplate force `force`.
    fn torque<S: Real>(&self, q: S, qd: S, qdd: S, force: [S; 2]) -> Result<S, LinkageError> {
        Ok(self.terms(q, qd)?.torque(qd, qdd, force))
    }
}

/// An object-safe, `f64` view of any [`Linkage`], for code that picks a model at run time.
pub trait Model {
    fn name(&self) -> &'static str;
    fn point_names(&self) -> &'static [&'static str];
    fn source(&self) -> &'static str;
    fn terms_op_counts(&self) -> OpCounts;
    fn footplate_name(&self) -> &'static str;
    fn wrist_name(&self) -> &'static str;
    fn mechanism(&self) -> Mechanism;
    fn pose(&self, q: f64) -> Result<Pose<f64>, LinkageError>;
    fn terms(&self, q: f64, qd: f64) -> Result<Terms<f64>, LinkageError>;
    fn wrist_ik(&self, wrist: [f64; 2]) -> Result<[IkSolution<f64>; 2], LinkageError>;
    fn torque(&self, q: f64, qd: f64, qdd: f64, force: [f64; 2]) -> Result<f64, LinkageError> {
        Ok(self.terms(q, qd)?.torque(qd, qdd, force))
    }
}

impl<L: Linkage> Model for L {
    fn name(&self) -> &'static str {
        L::NAME
    }
    fn point_names(&self) -> &'static [&'static str] {
        L::POINT_NAMES
    }
    fn source(&self) -> &'static str {
        L::SOURCE
    }
    fn terms_op_counts(&self) -> OpCounts {
        L::TERMS_OP_COUNTS
    }
    fn footplate_name(&self) -> &'static str {
        L::FOOTPLATE
    }
    fn wrist_name(&self) -> &'static str {
        L::WRIST
    }
    fn mechanism(&self) -> Mechanism {
        Linkage::mechanism(self)
    }
    fn pose(&self, q: f64) -> Result<Pose<f64>, LinkageError> {
        Linkage::pose(self, q)
    }
    fn terms(&self, q: f64, qd: f64) -> Result<Terms<f64>, LinkageError> {
        Linkage::terms(self, q, qd)
    }
    fn wrist_ik(&self, wrist: [f64; 2]) -> Result<[IkSolution<f64>; 2], LinkageError> {
        Linkage::wrist_ik(self, wrist)
    }
}
