//! The wrist-arc plan of experiment E2: the wrist along its rocker arc, `x` a rest-to-rest
//! cubic (or quintic, [`ArcProfile`]) in time, to a target crank angle that may be a dead
//! centre (cubic only); the crank angle and its derivatives in closed form on second-order
//! dual numbers.

use super::{check_time, finite, positive, JointSample, Trajectory, TrajectoryError};
use crate::four_bar::{norm, sub, GEOMETRY_TOL};
use crate::{wrap_angle, DeadCentreKind, FourBar, IkSolution, LinkageError, Model, Side};
use num_dual::{Dual2_64, DualNum};
use std::f64::consts::{PI, TAU};

/// Second-order dual number in time: value, first and second time derivative.
type D = Dual2_64;

/// Four-quadrant arctangent of `y / x` on second-order duals, well defined wherever
/// `(x, y) != 0` (unlike `atan(y / x)`, which fails at `x = 0`).
pub(crate) fn datan2(y: D, x: D) -> D {
    let r2 = x.re * x.re + y.re * y.re;
    let n1 = x.re * y.v1 - y.re * x.v1;
    let d1 = n1 / r2;
    let d2 = (x.re * y.v2 - y.re * x.v2) / r2 - 2.0 * n1 * (x.re * x.v1 + y.re * y.v1) / (r2 * r2);
    D::new(y.re.atan2(x.re), d1, d2)
}

/// Wrist position, velocity and acceleration of the plan at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristSample {
    /// m.
    pub position: [f64; 2],
    /// m/s.
    pub velocity: [f64; 2],
    /// m/s^2.
    pub acceleration: [f64; 2],
}

/// The time profile of the wrist x coordinate of a [`WristArcPlan`], both rest-to-rest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ArcProfile {
    /// `x = x0 + (x_T - x0) (3 tau^2 - 2 tau^3)`, `tau = t / T`: zero wrist velocity at both
    /// ends. Into a dead centre the crank passes it at a finite rate and acceleration.
    #[default]
    Cubic,
    /// `x = x0 + (x_T - x0) (10 tau^3 - 15 tau^4 + 6 tau^5)`: zero wrist velocity and
    /// acceleration at both ends. Not for a dead-centre target: there `x - x_T ~ (t - T)^3`,
    /// so `q - q_dc ~ |t - T|^(3/2)` and `|qdd| ~ |t - T|^(-1/2)` is unbounded.
    Quintic,
}

impl ArcProfile {
    /// Lower case name (`"cubic"`, `"quintic"`).
    pub fn name(self) -> &'static str {
        match self {
            ArcProfile::Cubic => "cubic",
            ArcProfile::Quintic => "quintic",
        }
    }

    /// `x - x_T` and `E(rho)` with `x - x_T = rho^n E(rho)` (n = 2 cubic, 3 quintic) for
    /// `rho = (t - T) / T` and `dx = x_T - x0`; `E` is free of the cancellation near the end.
    fn offset(self, rho: D, dx: f64) -> (D, D) {
        match self {
            // 3 tau^2 - 2 tau^3 - 1 = -rho^2 (2 rho + 3).
            ArcProfile::Cubic => {
                let big_e = (rho * 2.0 + 3.0) * (-dx);
                (rho * rho * big_e, big_e)
            }
            // 10 tau^3 - 15 tau^4 + 6 tau^5 - 1 = rho^3 (6 rho^2 + 15 rho + 10).
            ArcProfile::Quintic => {
                let big_e = ((rho * 6.0 + 15.0) * rho + 10.0) * dx;
                (rho * rho * rho * big_e, big_e)
            }
        }
    }
}

impl std::fmt::Display for ArcProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum End {
    General,
    DeadCentre(DeadCentreKind),
}

struct Eval {
    q: D,
    x: D,
    y: D,
    /// Angle (rad) between the triangle O0-O1-O2 and the dead centre the plan ends at: the
    /// distance from the singular end in the IK angle; `INFINITY` for a regular end.
    gap: f64,
}

/// Target crank angles this close (rad) to a dead centre are snapped onto it exactly.
const DEAD_CENTRE_SNAP: f64 = 1e-6;
/// Closer than this (rad, in the IK triangle angle) to the end dead centre the model's IK is
/// ill-conditioned (its error grows like 1e-16 / gap: about 5e-11 rad at a gap of 5e-6 rad for
/// the seed model), and the plan's closed form, which stays accurate, is used instead. At the
/// seed model's E2 speed this is the last 0.2 ms of the plan.
const IK_WINDOW: f64 = 1e-3;
/// Largest allowed difference between the model's IK and the plan's closed form, rad.
const IK_TOL: f64 = 1e-7;

/// E2: the wrist moves along its rocker arc with `x(t)` a rest-to-rest cubic (or quintic, see
/// [`ArcProfile`]) from the wrist at `q0` (t = 0) to the wrist at a target crank angle
/// (t = T); `y` follows from the arc on the half (above or below the rocker pivot) the motion
/// stays on; the crank follows by inverse kinematics on the IK branch of the start pose.
///
/// # How the derivatives are obtained
///
/// The crank angle is the closed-form IK `q = theta + b alpha`, with `theta` the direction of
/// O0 -> wrist, `b = +-1` the branch and `alpha` the angle at O0 of the triangle (O0, O1, O2),
/// `tan(alpha/2) = sqrt((s-L1)(s-d) / (s (s-L2)))`, `d = |O2 - O0|`, `s = (L1+L2+d)/2`. The
/// wrist path is analytic in `t`, so `q(t)`, `qd(t)`, `qdd(t)` come exactly from second-order
/// dual numbers through this expression (equivalent to implicit differentiation of the loop
/// closure). [`Trajectory::sample`] returns `q` from the model's own [`Model::wrist_ik`]
/// (checked against the closed form to 1e-7 rad) and the derivatives from the closed form.
///
/// # The dead-centre end
///
/// At a dead centre `dq/dx = 0/0`: `d - d_dc` vanishes like `(t - T)^2` (the wrist stops) and
/// so the IK angle `pi - alpha` (folded) or `alpha` (extended) vanishes like `|t - T|`, i.e.
/// the crank passes the dead centre with a finite rate. The plan factors this out exactly:
/// with `rho = (t - T)/T`, `x - x_T = rho^2 E(rho)` for the cubic, `d^2 - d_T^2 = (x - x_T) K`
/// with `K` free of cancellation, and `sqrt(s - L2) = |rho| sqrt(E K / (2 (d + d_T)))`, an
/// analytic function of `t`. So `qd` and `qdd` are finite and continuous up to and including
/// `t = T`. Targets within 1e-6 rad of a dead centre are snapped onto it.
///
/// The quintic cannot end at a dead centre: there `x - x_T = rho^3 E(rho)`, so
/// `sqrt(s - L2) ~ |rho|^(3/2)` and `q - q_dc ~ |rho|^(3/2)`: `qd -> 0` but
/// `|qdd| ~ |rho|^(-1/2) -> infinity`. Such a plan is rejected; a quintic that stops short of
/// the dead centre ([`WristArcPlan::toward_dead_centre`]) is valid, its peak `|qdd|` growing
/// like `gap^(-1/3)` as the gap to the dead centre shrinks. (A cubic that stops short has
/// `qd(T) = 0` and `qdd(T) ~ 1 / gap`: stopping just short of a dead centre is costly either
/// way.)
///
/// Errors at construction: the start within 1e-6 rad of a dead centre (there `dq/dx` is 0/0 at
/// `t = 0` too; not supported), a quintic to a dead centre, the arc between start and target
/// crossing the horizontal through the rocker pivot (x would not be monotonic along it), or a
/// target on the other IK branch (reaching it along the arc would need a pass through a dead
/// centre).
pub struct WristArcPlan<'a> {
    model: &'a dyn Model,
    geometry: FourBar,
    duration: f64,
    profile: ArcProfile,
    branch: Side,
    /// +1 for `Side::Left` (`q = theta + alpha`), -1 for `Side::Right`.
    b: f64,
    end: End,
    /// x_T - x_0.
    dx: f64,
    x_t: f64,
    y_t: f64,
    /// x_T - rocker pivot x.
    u_t: f64,
    /// |y_T - rocker pivot y|.
    h_t: f64,
    /// +1 if the motion is above the rocker pivot, -1 below.
    sigma: f64,
    /// O0 -> wrist at the start and its angle.
    r0: [f64; 2],
    theta0: f64,
    /// O0 -> wrist at the end and its length.
    r_t: [f64; 2],
    d_t: f64,
    /// Multiple of 2 pi added so that q(0) = q0.
    offset: f64,
    q0: f64,
    q_end: f64,
}

impl<'a> WristArcPlan<'a> {
    /// Plan from crank angle `q0` to the wrist position of crank angle `q_target` in
    /// `duration` seconds, wrist x a rest-to-rest cubic ([`ArcProfile::Cubic`]).
    pub fn new(
        model: &'a dyn Model,
        q0: f64,
        q_target: f64,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        Self::with_profile(model, q0, q_target, duration, ArcProfile::Cubic)
    }

    /// [`WristArcPlan::new`] with the wrist x profile `profile`. A [`ArcProfile::Quintic`]
    /// to a dead centre (a target within 1e-6 rad of one) is rejected
    /// ([`TrajectoryError::Infeasible`]): the crank acceleration would be unbounded there.
    pub fn with_profile(
        model: &'a dyn Model,
        q0: f64,
        q_target: f64,
        duration: f64,
        profile: ArcProfile,
    ) -> Result<Self, TrajectoryError> {
        let q0 = finite("q0", q0)?;
        let q_target = finite("q_target", q_target)?;
        let duration = positive("duration", duration)?;
        let g = FourBar::from_model(model)?;
        let (l1, l2, l4) = (g.crank_length, g.coupler_length, g.rocker_length);
        let scale = l1 + l2 + l4;
        let (o0, c) = (g.crank_axis, g.rocker_axis);

        let (q_ext, w_ext) = g.dead_centre(DeadCentreKind::Extended)?;
        let (q_fold, w_fold) = g.dead_centre(DeadCentreKind::Folded)?;
        for (name, qd) in [("extended", q_ext), ("folded", q_fold)] {
            if wrap_angle(q0 - qd).abs() < DEAD_CENTRE_SNAP {
                return Err(TrajectoryError::Infeasible {
                    reason: format!(
                        "the start q0 = {q0} rad is at the {name} dead centre ({qd} rad); start the plan away from it"
                    ),
                });
            }
        }
        let (end, w_target) = if wrap_angle(q_target - q_fold).abs() < DEAD_CENTRE_SNAP {
            (End::DeadCentre(DeadCentreKind::Folded), w_fold)
        } else if wrap_angle(q_target - q_ext).abs() < DEAD_CENTRE_SNAP {
            (End::DeadCentre(DeadCentreKind::Extended), w_ext)
        } else {
            (End::General, g.pose_wrist(model, q_target)?)
        };
        if let (ArcProfile::Quintic, End::DeadCentre(kind)) = (profile, end) {
            let (name, q_dc) = match kind {
                DeadCentreKind::Folded => ("folded", q_fold),
                DeadCentreKind::Extended => ("extended", q_ext),
            };
            return Err(TrajectoryError::Infeasible {
                reason: format!(
                    "the target q_target = {q_target} rad is the {name} dead centre ({q_dc} rad), where the crank acceleration is unbounded with a quintic wrist profile (x - x_T ~ (t - T)^3, so q - q_dc ~ |t - T|^(3/2) and |qdd| ~ |t - T|^(-1/2)); use the cubic profile (the crank then passes the dead centre at a finite rate) or stop short of the dead centre"
                ),
            });
        }
        let w0 = g.pose_wrist(model, q0)?;
        for (name, w) in [("start", w0), ("target", w_target)] {
            let off = norm(sub(w, c)) - l4;
            if off.abs() > GEOMETRY_TOL * scale {
                return Err(TrajectoryError::NotAFourBar {
                    model: model.name(),
                    reason: format!(
                        "the {name} wrist {w:?} is {off} m off the rocker circle (centre {c:?}, radius {l4} m)"
                    ),
                });
            }
        }
        // The half of the rocker circle the motion stays on; x is monotonic along it.
        let (h0s, hts) = (w0[1] - c[1], w_target[1] - c[1]);
        let margin = 1e-6 * l4;
        if h0s.abs() < margin || hts.abs() < margin || h0s.signum() != hts.signum() {
            return Err(TrajectoryError::Infeasible {
                reason: format!(
                    "the wrist arc from {w0:?} to {w_target:?} reaches the horizontal through the rocker pivot ({c:?}), where x turns back; x(t) cannot parametrise it"
                ),
            });
        }
        let sigma = h0s.signum();
        let x0 = w0[0];
        let x_t = w_target[0];
        let u_t = x_t - c[0];
        let h_t = (l4 * l4 - u_t * u_t).max(0.0).sqrt();
        let y_t = c[1] + sigma * h_t;
        let u0 = x0 - c[0];
        let y0 = c[1] + sigma * (l4 * l4 - u0 * u0).max(0.0).sqrt();
        let r0 = [x0 - o0[0], y0 - o0[1]];
        let r_t = [x_t - o0[0], y_t - o0[1]];
        let d_t = match end {
            End::DeadCentre(DeadCentreKind::Folded) => l2 - l1,
            End::DeadCentre(DeadCentreKind::Extended) => l1 + l2,
            End::General => norm(r_t),
        };

        // The branch of the start pose, from the model's IK.
        let sols = wrist_ik(model, w0)?;
        let start = sols
            .iter()
            .min_by(|a, b| {
                wrap_angle(a.q - q0)
                    .abs()
                    .total_cmp(&wrap_angle(b.q - q0).abs())
            })
            .copied()
            .expect("two solutions");
        if wrap_angle(start.q - q0).abs() > IK_TOL {
            return Err(TrajectoryError::IkMismatch {
                t: 0.0,
                q_ik: start.q,
                q_plan: q0,
            });
        }
        let mut plan = Self {
            model,
            geometry: g,
            duration,
            profile,
            branch: start.branch,
            b: match start.branch {
                Side::Left => 1.0,
                Side::Right => -1.0,
            },
            end,
            dx: x_t - x0,
            x_t,
            y_t,
            u_t,
            h_t,
            sigma,
            r0,
            theta0: r0[1].atan2(r0[0]),
            r_t,
            d_t,
            offset: 0.0,
            q0,
            q_end: f64::NAN,
        };
        let q_cf0 = plan.eval(0.0).q.re;
        plan.offset = TAU * ((q0 - q_cf0) / TAU).round();
        if (q_cf0 + plan.offset - q0).abs() > IK_TOL {
            return Err(TrajectoryError::IkMismatch {
                t: 0.0,
                q_ik: q0,
                q_plan: q_cf0 + plan.offset,
            });
        }
        let q_end = plan.eval(duration).q.re;
        if !q_end.is_finite() || wrap_angle(q_end - q_target).abs() > 10.0 * DEAD_CENTRE_SNAP {
            return Err(TrajectoryError::Infeasible {
                reason: format!(
                    "along the arc on the start's IK branch ({:?}) the wrist of q_target = {q_target} rad is reached at q = {q_end} rad: the target is on the other branch, and reaching it would pass a dead centre",
                    start.branch
                ),
            });
        }
        plan.q_end = q_end;
        // Validate the whole plan once (finite values, agreement with the model's IK).
        for k in 0..=64 {
            plan.sample(duration * k as f64 / 64.0)?;
        }
        Ok(plan)
    }

    /// E2: from `q0` to the folded dead centre in `duration` seconds (cubic).
    pub fn to_folded_dead_centre(
        model: &'a dyn Model,
        q0: f64,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        Self::toward_dead_centre(
            model,
            q0,
            DeadCentreKind::Folded,
            0.0,
            duration,
            ArcProfile::Cubic,
        )
    }

    /// From `q0` toward the `kind` dead centre, stopping `stop_short` rad of crank angle
    /// before it (0: at it), in `duration` seconds with the wrist x profile `profile`.
    ///
    /// The crank moves from `q0` toward the dead centre without passing the other one (the
    /// motion stays on the start's IK branch), so the target is the dead centre's angle moved
    /// back by `stop_short` toward `q0`. `stop_short` must be finite, non-negative and less
    /// than the crank angle from `q0` to the dead centre; a quintic needs
    /// `stop_short > 1e-6` (closer targets are snapped onto the dead centre, which the quintic
    /// cannot end at).
    pub fn toward_dead_centre(
        model: &'a dyn Model,
        q0: f64,
        kind: DeadCentreKind,
        stop_short: f64,
        duration: f64,
        profile: ArcProfile,
    ) -> Result<Self, TrajectoryError> {
        let q0 = finite("q0", q0)?;
        let stop_short = finite("stop_short", stop_short)?;
        if stop_short < 0.0 {
            return Err(TrajectoryError::Infeasible {
                reason: format!("stop_short = {stop_short} rad must not be negative"),
            });
        }
        let g = FourBar::from_model(model)?;
        let q_dc = g.dead_centre(kind)?.0;
        if stop_short == 0.0 {
            return Self::with_profile(model, q0, q_dc, duration, profile);
        }
        let other = match kind {
            DeadCentreKind::Folded => DeadCentreKind::Extended,
            DeadCentreKind::Extended => DeadCentreKind::Folded,
        };
        let q_other = g.dead_centre(other)?.0;
        let name = match kind {
            DeadCentreKind::Folded => "folded",
            DeadCentreKind::Extended => "extended",
        };
        // Counter-clockwise if that way the crank meets this dead centre before the other.
        let ccw = (q_dc - q0).rem_euclid(TAU);
        let (span, dir) = if ccw < (q_other - q0).rem_euclid(TAU) {
            (ccw, 1.0)
        } else {
            (TAU - ccw, -1.0)
        };
        if stop_short >= span {
            return Err(TrajectoryError::Infeasible {
                reason: format!(
                    "stop_short = {stop_short} rad is not less than the crank angle {span} rad from q0 = {q0} rad to the {name} dead centre ({q_dc} rad)"
                ),
            });
        }
        Self::with_profile(model, q0, q_dc - dir * stop_short, duration, profile)
    }

    /// The closed form of the plan at time `t` (already checked to lie in [0, T]).
    fn eval(&self, t: f64) -> Eval {
        let g = &self.geometry;
        let (l1, l2, l4) = (g.crank_length, g.coupler_length, g.rocker_length);
        let tt = D::new(t, 1.0, 0.0);
        let rho = (tt - self.duration) / self.duration;
        // x - x_T = rho^n E(rho): n = 2 for the cubic, 3 for the quintic (which never ends at a
        // dead centre, where the factorisation below needs n = 2).
        let (e, big_e) = self.profile.offset(rho, self.dx);
        let u = e + self.u_t;
        let h = (-(u * u) + l4 * l4).sqrt();
        // (y - y_T) / (x - x_T) on the arc, free of cancellation.
        let slope = -(u + self.u_t) * self.sigma / (h + self.h_t);
        let dy = e * slope;
        let rx = e + self.r_t[0];
        let ry = dy + self.r_t[1];
        let d = (rx * rx + ry * ry).sqrt();
        // (d^2 - d_T^2) / (x - x_T).
        let k = (rx + self.r_t[0]) + slope * (ry + self.r_t[1]);
        let s = (d + l1 + l2) * 0.5;
        let s_l1 = (d + l2 - l1) * 0.5;
        let theta = datan2(
            ry * self.r0[0] - rx * self.r0[1],
            rx * self.r0[0] + ry * self.r0[1],
        ) + self.theta0;
        let (alpha, gap) = match self.end {
            End::DeadCentre(DeadCentreKind::Folded) => {
                // (s - L2) / rho^2 = E K / (2 (d + d_T)).
                let m = big_e * k / ((d + self.d_t) * 2.0);
                let s_d = (-d + l1 + l2) * 0.5;
                let beta = datan2(-rho * (s * m).sqrt(), (s_l1 * s_d).sqrt()) * 2.0;
                (-beta + PI, beta.re.abs())
            }
            End::DeadCentre(DeadCentreKind::Extended) => {
                // (s - d) / rho^2 = -E K / (2 (d + d_T)).
                let m = -(big_e * k) / ((d + self.d_t) * 2.0);
                let s_l2 = (d - l2 + l1) * 0.5;
                let alpha = datan2(-rho * (s_l1 * m).sqrt(), (s * s_l2).sqrt()) * 2.0;
                (alpha, alpha.re.abs())
            }
            End::General => {
                let s_l2 = (d - l2 + l1) * 0.5;
                let s_d = (-d + l1 + l2) * 0.5;
                (
                    datan2((s_l1 * s_d).sqrt(), (s * s_l2).sqrt()) * 2.0,
                    f64::INFINITY,
                )
            }
        };
        Eval {
            q: theta + alpha * self.b + self.offset,
            x: e + self.x_t,
            y: dy + self.y_t,
            gap,
        }
    }

    fn eval_checked(&self, t: f64) -> Result<(f64, Eval), TrajectoryError> {
        let t = check_time(t, self.duration)?;
        let ev = self.eval(t);
        let vals = [
            ev.q.re, ev.q.v1, ev.q.v2, ev.x.re, ev.x.v1, ev.x.v2, ev.y.re, ev.y.v1, ev.y.v2,
        ];
        if vals.iter().any(|v| !v.is_finite()) {
            return Err(TrajectoryError::Singular {
                t,
                reason: format!(
                    "q, qd, qdd = {}, {}, {}; wrist = ({}, {})",
                    ev.q.re, ev.q.v1, ev.q.v2, ev.x.re, ev.y.re
                ),
            });
        }
        Ok((t, ev))
    }

    /// The planned wrist position, velocity and acceleration at `t`.
    pub fn wrist(&self, t: f64) -> Result<WristSample, TrajectoryError> {
        let (_, ev) = self.eval_checked(t)?;
        Ok(WristSample {
            position: [ev.x.re, ev.y.re],
            velocity: [ev.x.v1, ev.y.v1],
            acceleration: [ev.x.v2, ev.y.v2],
        })
    }

    /// The time profile of the wrist x coordinate.
    pub fn profile(&self) -> ArcProfile {
        self.profile
    }

    /// The IK branch of the start pose, kept for the whole motion.
    pub fn branch(&self) -> Side {
        self.branch
    }

    /// The dead centre the plan ends at, if it ends at one.
    pub fn end_dead_centre(&self) -> Option<DeadCentreKind> {
        match self.end {
            End::General => None,
            End::DeadCentre(k) => Some(k),
        }
    }

    /// Crank angle at the start, rad.
    pub fn start_q(&self) -> f64 {
        self.q0
    }

    /// Crank angle at the end, rad, continuous from [`Self::start_q`] (it may differ from the
    /// requested target by a multiple of 2 pi).
    pub fn end_q(&self) -> f64 {
        self.q_end
    }

    /// The four-bar geometry the plan works on.
    pub fn geometry(&self) -> &FourBar {
        &self.geometry
    }
}

impl Trajectory for WristArcPlan<'_> {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        let (t, ev) = self.eval_checked(t)?;
        let q_cf = ev.q.re;
        let q = if ev.gap < IK_WINDOW {
            q_cf
        } else {
            let sols = wrist_ik(self.model, [ev.x.re, ev.y.re])
                .map_err(|source| TrajectoryError::Ik { t, source })?;
            let sol = sols
                .iter()
                .find(|s| s.branch == self.branch)
                .unwrap_or(&sols[0]);
            let q_ik = sol.q + TAU * ((q_cf - sol.q) / TAU).round();
            if (q_ik - q_cf).abs() > IK_TOL {
                return Err(TrajectoryError::IkMismatch {
                    t,
                    q_ik,
                    q_plan: q_cf,
                });
            }
            q_ik
        };
        Ok(JointSample {
            q,
            qd: ev.q.v1,
            qdd: ev.q.v2,
        })
    }
}

/// The model's wrist inverse kinematics, which a model with a four-bar view has.
fn wrist_ik(model: &dyn Model, wrist: [f64; 2]) -> Result<[IkSolution<f64>; 2], LinkageError> {
    model
        .wrist_ik(wrist)
        .expect("a model with a four-bar view has a wrist inverse kinematics")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dead_centres;
    use crate::test_models::FourBarModel;
    use crate::trajectory::test_support::check_derivatives;
    use crate::PoseView;

    #[test]
    fn the_test_four_bar_is_self_consistent() {
        // The fixture's terms against central differences of its own pose/potential (h = 1e-6,
        // tolerance 1e-6 relative: O(h^2) truncation, 1e-10 rounding).
        let m = FourBarModel::default();
        let h = 1e-6;
        for k in 0..12 {
            let q = -3.0 + 0.5 * k as f64;
            let t = m.terms(q, 0.7).unwrap();
            let (a, b) = (m.terms(q - h, 0.0).unwrap(), m.terms(q + h, 0.0).unwrap());
            assert!(
                ((b.potential - a.potential) / (2.0 * h) - t.g).abs() < 1e-6 * (1.0 + t.g.abs())
            );
            assert!(((b.d11 - a.d11) / (2.0 * h) - t.dd11).abs() < 1e-6 * (1.0 + t.dd11.abs()));
            for i in 0..2 {
                let fd = (b.footplate[i] - a.footplate[i]) / (2.0 * h);
                assert!((fd - t.jacobian[i]).abs() < 1e-7);
            }
            let pose = m.pose(q).unwrap();
            let sols = m.wrist_ik(pose.point("O2").unwrap()).unwrap().unwrap();
            assert!(sols.iter().any(|s| wrap_angle(s.q - q).abs() < 1e-9));
        }
    }

    #[test]
    fn e2_plan_starts_at_q0_and_ends_at_the_folded_dead_centre() {
        let m = FourBarModel::default();
        let dc = dead_centres(&m).unwrap();
        let plan = WristArcPlan::to_folded_dead_centre(&m, 0.0, 1.0).unwrap();
        assert_eq!(plan.end_dead_centre(), Some(DeadCentreKind::Folded));
        let a = plan.sample(0.0).unwrap();
        assert!(a.q.abs() < 1e-12 && a.qd.abs() < 1e-12 && a.qdd.is_finite());
        let b = plan.sample(1.0).unwrap();
        assert!(
            wrap_angle(b.q - dc.folded).abs() < 1e-12,
            "{} vs {}",
            b.q,
            dc.folded
        );
        assert!((plan.end_q() - b.q).abs() < 1e-15);
        // The wrist x is the rest-to-rest cubic and the wrist stays on the rocker arc.
        let w0 = m.pose(0.0).unwrap().point("O2").unwrap();
        let wt = m.pose(dc.folded).unwrap().point("O2").unwrap();
        for k in 0..=20 {
            let t = k as f64 / 20.0;
            let w = plan.wrist(t).unwrap();
            let x = w0[0] + (wt[0] - w0[0]) * (3.0 * t * t - 2.0 * t * t * t);
            assert!((w.position[0] - x).abs() < 1e-12);
            let c = m.o4;
            assert!(((w.position[0] - c[0]).hypot(w.position[1] - c[1]) - m.l4).abs() < 1e-12);
            // The planned crank angle reproduces the planned wrist through the model's pose.
            let s = plan.sample(t).unwrap();
            let wm = m.pose(s.q).unwrap().point("O2").unwrap();
            assert!((wm[0] - w.position[0]).abs() < 1e-11 && (wm[1] - w.position[1]).abs() < 1e-11);
        }
        let wend = plan.wrist(1.0).unwrap();
        assert!(wend.velocity[0].abs() < 1e-12 && wend.velocity[1].abs() < 1e-12);
    }

    #[test]
    fn e2_plan_derivatives_match_central_differences_and_the_model() {
        let m = FourBarModel::default();
        let plan = WristArcPlan::to_folded_dead_centre(&m, 0.0, 1.0).unwrap();
        // Interior points and points close to the dead-centre end. h = 1e-5: truncation
        // ~ h^2 |q'''| / 6 (|q'''| up to ~1e3 rad/s^3 here) ~ 1e-8, rounding ~ 1e-16 / 1e-5;
        // tolerance 1e-5 relative.
        for t in [0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.99, 0.999, 0.9999] {
            check_derivatives(&plan, t, 1e-5, 1e-5);
        }
        // Against the model: planned wrist velocity = (dw/dq)(q) qd, with dw/dq from central
        // differences of the model's pose (h = 1e-6, O(h^2) truncation).
        for t in [0.1, 0.5, 0.9] {
            let s = plan.sample(t).unwrap();
            let w = plan.wrist(t).unwrap();
            let h = 1e-6;
            let p = |q: f64| m.pose(q).unwrap().point("O2").unwrap();
            let (a, b) = (p(s.q - h), p(s.q + h));
            for i in 0..2 {
                let v = (b[i] - a[i]) / (2.0 * h) * s.qd;
                assert!(
                    (v - w.velocity[i]).abs() < 1e-7,
                    "t = {t}: {v} vs {}",
                    w.velocity[i]
                );
            }
        }
    }

    #[test]
    fn e2_rate_and_acceleration_stay_finite_and_continuous_up_to_the_dead_centre() {
        let m = FourBarModel::default();
        let plan = WristArcPlan::to_folded_dead_centre(&m, 0.0, 1.0).unwrap();
        let end = plan.sample(1.0).unwrap();
        assert!(end.qd.is_finite() && end.qdd.is_finite());
        // The crank passes the dead centre with a finite, non-zero rate.
        assert!(end.qd.abs() > 0.5, "qd(T) = {}", end.qd);
        // Continuity: |qd(T - h) - qd(T)| <= |qdd| h (1 + margin) and |qdd(T - h) - qdd(T)|
        // shrinking like h; checked over six decades.
        let mut prev = f64::INFINITY;
        for k in 2..9 {
            let h = 10f64.powi(-k);
            let s = plan.sample(1.0 - h).unwrap();
            assert!(
                (s.qd - end.qd).abs() <= 2.0 * end.qdd.abs() * h + 1e-9,
                "h = {h}"
            );
            let dqdd = (s.qdd - end.qdd).abs();
            assert!(dqdd < 1e3 * h + 1e-7, "h = {h}: qdd jumps by {dqdd}");
            assert!(dqdd <= prev + 1e-9);
            prev = dqdd;
            // Backward difference of q against qd at the very end.
            let fd = (end.q - s.q) / h;
            assert!(
                (fd - end.qd).abs() <= end.qdd.abs() * h + 1e-6,
                "h = {h}: {fd} vs {}",
                end.qd
            );
        }
    }

    #[test]
    fn plans_to_the_other_branch_or_from_a_dead_centre_are_rejected() {
        let m = FourBarModel::default();
        let dc = dead_centres(&m).unwrap();
        // q = -1.5 rad lies on the other IK branch than q = 0 (which is between the extended
        // and the folded dead centre, counter-clockwise).
        assert!(matches!(
            WristArcPlan::new(&m, 0.0, -1.5, 1.0),
            Err(TrajectoryError::Infeasible { .. })
        ));
        assert!(matches!(
            WristArcPlan::new(&m, dc.folded, 0.0, 1.0),
            Err(TrajectoryError::Infeasible { .. })
        ));
        // A plan to the extended dead centre and a regular target also work.
        let ext = WristArcPlan::new(&m, 1.0, dc.extended, 0.7).unwrap();
        let e = ext.sample(0.7).unwrap();
        assert!(
            wrap_angle(e.q - dc.extended).abs() < 1e-12 && e.qd.is_finite() && e.qdd.is_finite()
        );
        check_derivatives(&ext, 0.69, 1e-5, 1e-5);
        let reg = WristArcPlan::new(&m, 0.5, 2.0, 1.0).unwrap();
        assert!((reg.sample(1.0).unwrap().q - 2.0).abs() < 1e-10);
        check_derivatives(&reg, 0.5, 1e-5, 1e-5);
    }

    /// The quintic 10 tau^3 - 15 tau^4 + 6 tau^5 and its first two derivatives in tau.
    fn quintic(tau: f64) -> [f64; 3] {
        let t2 = tau * tau;
        [
            t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * (1.0 - tau) * (1.0 - tau),
            60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
        ]
    }

    #[test]
    fn the_existing_constructors_keep_the_cubic() {
        let m = FourBarModel::default();
        assert_eq!(ArcProfile::default(), ArcProfile::Cubic);
        let e2 = WristArcPlan::to_folded_dead_centre(&m, 0.0, 1.0).unwrap();
        assert_eq!(e2.profile(), ArcProfile::Cubic);
        assert_eq!(
            WristArcPlan::new(&m, 0.5, 2.0, 1.0).unwrap().profile(),
            ArcProfile::Cubic
        );
        // to_folded_dead_centre is toward_dead_centre with no gap and the cubic.
        let same = WristArcPlan::toward_dead_centre(
            &m,
            0.0,
            DeadCentreKind::Folded,
            0.0,
            1.0,
            ArcProfile::Cubic,
        )
        .unwrap();
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert_eq!(e2.sample(t).unwrap(), same.sample(t).unwrap());
        }
    }

    /// Quintic plans on `m`: from 0.5 to 2.0 rad in 1.5 s, and from 0 to 0.05 rad short of the
    /// folded dead centre in 1 s.
    fn quintic_plans(m: &FourBarModel) -> (WristArcPlan<'_>, WristArcPlan<'_>) {
        let regular = WristArcPlan::with_profile(m, 0.5, 2.0, 1.5, ArcProfile::Quintic).unwrap();
        let short = WristArcPlan::toward_dead_centre(
            m,
            0.0,
            DeadCentreKind::Folded,
            0.05,
            1.0,
            ArcProfile::Quintic,
        )
        .unwrap();
        (regular, short)
    }

    #[test]
    fn quintic_plan_is_rest_to_rest_in_wrist_velocity_and_acceleration() {
        let m = FourBarModel::default();
        let dc = dead_centres(&m).unwrap();
        let (reg, short) = quintic_plans(&m);
        assert_eq!(short.end_dead_centre(), None);
        for (plan, q0, q1) in [(&reg, 0.5, 2.0), (&short, 0.0, dc.folded - 0.05)] {
            assert_eq!(plan.profile(), ArcProfile::Quintic);
            let tt = plan.duration();
            // q at the ends is the start and the target; the crank is at rest there too.
            let (a, b) = (plan.sample(0.0).unwrap(), plan.sample(tt).unwrap());
            assert!((a.q - q0).abs() < 1e-12, "{} vs {q0}", a.q);
            assert!(wrap_angle(b.q - q1).abs() < 1e-10, "{} vs {q1}", b.q);
            assert!((plan.end_q() - b.q).abs() < 1e-15);
            for s in [a, b] {
                assert!(s.qd.abs() < 1e-12 && s.qdd.abs() < 1e-9, "{s:?}");
            }
            // Zero wrist velocity and acceleration at both ends.
            for t in [0.0, tt] {
                let w = plan.wrist(t).unwrap();
                for i in 0..2 {
                    assert!(w.velocity[i].abs() < 1e-13, "t = {t}: {w:?}");
                    assert!(w.acceleration[i].abs() < 1e-12, "t = {t}: {w:?}");
                }
            }
            // x is the quintic in time (position, velocity, acceleration); the wrist stays on
            // the rocker arc and is reproduced by the model's pose at the planned q.
            let w0 = m.pose(q0).unwrap().point("O2").unwrap();
            let wt = m.pose(q1).unwrap().point("O2").unwrap();
            let dx = wt[0] - w0[0];
            for k in 0..=20 {
                let t = tt * k as f64 / 20.0;
                let p = quintic(t / tt);
                let w = plan.wrist(t).unwrap();
                assert!((w.position[0] - (w0[0] + dx * p[0])).abs() < 1e-12);
                assert!((w.velocity[0] - dx * p[1] / tt).abs() < 1e-12);
                assert!((w.acceleration[0] - dx * p[2] / (tt * tt)).abs() < 1e-11);
                let c = m.o4;
                assert!(((w.position[0] - c[0]).hypot(w.position[1] - c[1]) - m.l4).abs() < 1e-12);
                let s = plan.sample(t).unwrap();
                let wm = m.pose(s.q).unwrap().point("O2").unwrap();
                assert!(
                    (wm[0] - w.position[0]).abs() < 1e-11 && (wm[1] - w.position[1]).abs() < 1e-11
                );
            }
        }
    }

    #[test]
    fn quintic_plan_derivatives_match_central_differences_and_the_model() {
        let m = FourBarModel::default();
        let (reg, short) = quintic_plans(&m);
        // h = 1e-5: truncation h^2 |q'''| / 6, with |q'''| up to ~1e4 rad/s^3 near the end of
        // the short plan (its |qdd| peaks at ~70 rad/s^2 about 20 ms before the end), ~2e-7;
        // rounding ~1e-16 / 1e-5; tolerance 1e-5 relative.
        for t in [
            0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.98, 0.99, 0.995, 0.999, 0.9999,
        ] {
            check_derivatives(&short, t, 1e-5, 1e-5);
            check_derivatives(&reg, 1.5 * t, 1e-5, 1e-5);
        }
        // Against the model: planned wrist velocity = (dw/dq)(q) qd, and acceleration =
        // (dw/dq) qdd + (d2w/dq2) qd^2, with dw/dq, d2w/dq2 from central differences of the
        // model's pose (h = 1e-4: O(h^2) truncation ~1e-9, rounding 1e-16 / h^2 ~ 1e-8).
        for plan in [&reg, &short] {
            for k in 1..10 {
                let t = plan.duration() * k as f64 / 10.0;
                let s = plan.sample(t).unwrap();
                let w = plan.wrist(t).unwrap();
                let h = 1e-4;
                let p = |q: f64| m.pose(q).unwrap().point("O2").unwrap();
                let (a, o, b) = (p(s.q - h), p(s.q), p(s.q + h));
                for i in 0..2 {
                    let j = (b[i] - a[i]) / (2.0 * h);
                    let jd = (b[i] - 2.0 * o[i] + a[i]) / (h * h);
                    let v = j * s.qd;
                    let acc = j * s.qdd + jd * s.qd * s.qd;
                    assert!((v - w.velocity[i]).abs() < 1e-7, "t = {t}: {v} vs {w:?}");
                    assert!(
                        (acc - w.acceleration[i]).abs() < 1e-6,
                        "t = {t}: {acc} vs {w:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_quintic_into_a_dead_centre_is_rejected_with_the_reason() {
        let m = FourBarModel::default();
        let dc = dead_centres(&m).unwrap();
        let check = |r: Result<WristArcPlan, TrajectoryError>, kind: &str| {
            let e = r
                .err()
                .expect("a quintic into a dead centre must be rejected");
            assert!(matches!(e, TrajectoryError::Infeasible { .. }), "{e:?}");
            let msg = e.to_string();
            for w in [
                &format!("{kind} dead centre"),
                "crank acceleration is unbounded",
                "quintic wrist profile",
                "use the cubic profile",
                "stop short of the dead centre",
            ] {
                assert!(msg.contains(w), "`{w}` not in: {msg}");
            }
        };
        check(
            WristArcPlan::with_profile(&m, 0.0, dc.folded, 1.0, ArcProfile::Quintic),
            "folded",
        );
        check(
            WristArcPlan::with_profile(&m, 1.0, dc.extended, 0.7, ArcProfile::Quintic),
            "extended",
        );
        // Within the 1e-6 rad snap the target is the dead centre.
        check(
            WristArcPlan::with_profile(&m, 0.0, dc.folded - 5e-7, 1.0, ArcProfile::Quintic),
            "folded",
        );
        for stop in [0.0, 5e-7] {
            check(
                WristArcPlan::toward_dead_centre(
                    &m,
                    0.0,
                    DeadCentreKind::Folded,
                    stop,
                    1.0,
                    ArcProfile::Quintic,
                ),
                "folded",
            );
        }
        // The same targets with the cubic are fine, and so is a quintic 1e-5 rad short.
        assert!(WristArcPlan::with_profile(&m, 0.0, dc.folded, 1.0, ArcProfile::Cubic).is_ok());
        assert!(WristArcPlan::new(&m, 1.0, dc.extended, 0.7).is_ok());
        assert!(WristArcPlan::toward_dead_centre(
            &m,
            0.0,
            DeadCentreKind::Folded,
            1e-5,
            1.0,
            ArcProfile::Quintic
        )
        .is_ok());
    }

    #[test]
    fn toward_a_dead_centre_stops_the_given_angle_before_it() {
        let m = FourBarModel::default();
        for (q0, kind) in [
            (0.0, DeadCentreKind::Folded),
            (1.0, DeadCentreKind::Extended),
        ] {
            let full = WristArcPlan::toward_dead_centre(&m, q0, kind, 0.0, 1.0, ArcProfile::Cubic)
                .unwrap();
            assert_eq!(full.end_dead_centre(), Some(kind));
            let span = full.end_q() - q0;
            for profile in [ArcProfile::Cubic, ArcProfile::Quintic] {
                let short =
                    WristArcPlan::toward_dead_centre(&m, q0, kind, 0.1, 1.0, profile).unwrap();
                assert_eq!(short.end_dead_centre(), None);
                // Same direction, 0.1 rad less far.
                let d = short.end_q() - q0;
                assert!(
                    (d - (span - 0.1 * span.signum())).abs() < 1e-9,
                    "{kind:?} {profile}: {d} vs {span}"
                );
            }
            // Negative, as far as the dead centre from the start or farther, not finite:
            // rejected.
            for stop in [-0.1, span.abs(), span.abs() + 0.5, f64::NAN] {
                assert!(
                    WristArcPlan::toward_dead_centre(&m, q0, kind, stop, 1.0, ArcProfile::Cubic)
                        .is_err(),
                    "stop_short = {stop}"
                );
            }
        }
    }

    /// Peak |qdd| of `plan` over its last half, on 4001 points log-spaced in the time to go
    /// (from 0.5 T down to 1e-9 T; the peak of a quintic short of a dead centre sits at about
    /// 0.18 T gap^(2/3)).
    fn peak_qdd(plan: &WristArcPlan) -> f64 {
        let tt = plan.duration();
        (0..=4000)
            .map(|i| {
                let to_go = 0.5 * 10f64.powf(-8.7 * i as f64 / 4000.0);
                plan.sample(tt * (1.0 - to_go)).unwrap().qdd.abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_quintic_stopping_short_of_a_dead_centre_needs_more_acceleration_the_closer_it_stops() {
        // With the target `gap` rad short of the dead centre, x_T - x_dc ~ gap^2 and
        // q - q_dc ~ sqrt(gap^2 + c |rho|^3): the peak |qdd| sits at |rho| ~ gap^(2/3) and
        // grows like gap^(-1/3), without bound (at gap = 0, |qdd| ~ |rho|^(-1/2)). Measured on
        // this fixture: 113, 247, 534 rad/s^2 at gaps of 1e-2, 1e-3, 1e-4 rad (ratios 2.18,
        // 2.16 per decade; 10^(1/3) = 2.154).
        let m = FourBarModel::default();
        let plan = |gap: f64, profile| {
            WristArcPlan::toward_dead_centre(&m, 0.0, DeadCentreKind::Folded, gap, 1.0, profile)
                .unwrap()
        };
        let gaps = [1e-2, 1e-3, 1e-4];
        let peaks: Vec<f64> = gaps
            .iter()
            .map(|&g| peak_qdd(&plan(g, ArcProfile::Quintic)))
            .collect();
        for w in peaks.windows(2) {
            let ratio = w[1] / w[0];
            assert!(
                ratio > 1.9 && ratio < 2.5,
                "peaks {peaks:?}: ratio {ratio} per decade, expected about 10^(1/3)"
            );
        }
        // So the peak times gap^(1/3) stays put (within 5 %), while the peak itself has grown
        // more than fourfold over the two decades.
        let scaled: Vec<f64> = gaps.iter().zip(&peaks).map(|(g, p)| p * g.cbrt()).collect();
        for s in &scaled {
            assert!((s / scaled[2] - 1.0).abs() < 0.05, "{scaled:?}");
        }
        assert!(peaks[2] > 4.0 * peaks[0], "{peaks:?}");
        // The cubic into the dead centre itself stays well below all of them; a cubic that
        // stops short is worse still: it comes to rest, qdd(T) ~ 1 / gap (about 2e3, 2e4,
        // 2e5 rad/s^2 here).
        let cubic_dc = WristArcPlan::to_folded_dead_centre(&m, 0.0, 1.0).unwrap();
        assert!(peak_qdd(&cubic_dc) < 0.5 * peaks[0]);
        let cubic: Vec<f64> = gaps
            .iter()
            .map(|&g| plan(g, ArcProfile::Cubic).sample(1.0).unwrap().qdd.abs())
            .collect();
        for w in cubic.windows(2) {
            assert!((w[1] / w[0] - 10.0).abs() < 0.5, "{cubic:?}");
        }
    }
}
