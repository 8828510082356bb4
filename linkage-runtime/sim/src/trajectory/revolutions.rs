//! Full crank revolutions (E7): constant speed, or started and stopped smoothly.

use super::{check_time, finite, positive, JointSample, Trajectory, TrajectoryError};
use std::f64::consts::TAU;

/// Default gait-cycle time (one crank revolution at gait speed, about 2 km/h), seconds.
pub const DEFAULT_CYCLE_TIME: f64 = 1.8;

/// Sense of rotation of the crank.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// Increasing `q` (counter-clockwise, the frame's positive sense).
    Ccw,
    /// Decreasing `q`.
    Cw,
}

impl Direction {
    fn sign(self) -> f64 {
        match self {
            Direction::Ccw => 1.0,
            Direction::Cw => -1.0,
        }
    }
}

/// `revolutions` full crank turns, at constant speed or started and stopped smoothly.
///
/// The cruise speed is `2 pi / cycle_time`. With a ramp time `Tr > 0` the speed rises as
/// `omega S(t / Tr)` with the quintic smooth step `S(s) = 10 s^3 - 15 s^4 + 6 s^5` (zero
/// acceleration and jerk at both ends of the ramp), cruises, and falls symmetrically; the cruise
/// is shortened so that the total angle is exactly `revolutions * 2 pi` and the motion lasts
/// `revolutions * cycle_time + Tr`.
#[derive(Clone, Debug, PartialEq)]
pub struct Revolutions {
    q0: f64,
    omega: f64,
    ramp: f64,
    cruise: f64,
}

impl Revolutions {
    /// Constant speed `2 pi / cycle_time` from `q0`, for `revolutions` turns (the motion starts
    /// and ends at full speed).
    pub fn constant(
        q0: f64,
        revolutions: f64,
        cycle_time: f64,
        direction: Direction,
    ) -> Result<Self, TrajectoryError> {
        let n = positive("revolutions", revolutions)?;
        let tc = positive("cycle_time", cycle_time)?;
        Ok(Self {
            q0: finite("q0", q0)?,
            omega: direction.sign() * TAU / tc,
            ramp: 0.0,
            cruise: n * tc,
        })
    }

    /// Starts from rest at `q0`, ramps up over `ramp_time`, cruises and ramps down to rest at
    /// `q0 +- revolutions * 2 pi`. Needs `ramp_time <= revolutions * cycle_time`.
    pub fn ramped(
        q0: f64,
        revolutions: f64,
        cycle_time: f64,
        ramp_time: f64,
        direction: Direction,
    ) -> Result<Self, TrajectoryError> {
        let n = positive("revolutions", revolutions)?;
        let tc = positive("cycle_time", cycle_time)?;
        let tr = positive("ramp_time", ramp_time)?;
        let cruise = n * tc - tr;
        if cruise < 0.0 {
            return Err(TrajectoryError::Infeasible {
                reason: format!(
                    "ramp time {tr} s exceeds revolutions x cycle time = {} s",
                    n * tc
                ),
            });
        }
        Ok(Self {
            q0: finite("q0", q0)?,
            omega: direction.sign() * TAU / tc,
            ramp: tr,
            cruise,
        })
    }

    /// Cruise speed, rad/s (signed).
    pub fn cruise_speed(&self) -> f64 {
        self.omega
    }
}

impl Trajectory for Revolutions {
    fn duration(&self) -> f64 {
        2.0 * self.ramp + self.cruise
    }
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        let t = check_time(t, self.duration())?;
        let (w, tr, tc) = (self.omega, self.ramp, self.cruise);
        // Smooth step S, its integral I (I(1) = 1/2) and its derivative S'.
        let step = |s: f64| s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
        let integral = |s: f64| s * s * s * s * (2.5 + s * (-3.0 + s));
        let slope = |s: f64| 30.0 * s * s * (1.0 - s) * (1.0 - s);
        let (q, qd, qdd) = if t < tr {
            let s = t / tr;
            (w * tr * integral(s), w * step(s), w * slope(s) / tr)
        } else if t <= tr + tc {
            (w * (tr / 2.0 + t - tr), w, 0.0)
        } else {
            let s = (t - tr - tc) / tr;
            (
                w * (tr / 2.0 + tc + tr * (s - integral(s))),
                w * (1.0 - step(s)),
                -w * slope(s) / tr,
            )
        };
        Ok(JointSample {
            q: self.q0 + q,
            qd,
            qdd,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::test_support::check_derivatives;

    #[test]
    fn revolutions_cover_whole_turns_and_are_smooth() {
        let c = Revolutions::constant(0.3, 2.0, DEFAULT_CYCLE_TIME, Direction::Cw).unwrap();
        assert!((c.duration() - 3.6).abs() < 1e-15);
        let end = c.sample(3.6).unwrap();
        assert!((end.q - (0.3 - 2.0 * TAU)).abs() < 1e-12);
        assert!((end.qd + TAU / 1.8).abs() < 1e-12 && end.qdd == 0.0);

        let r = Revolutions::ramped(0.0, 3.0, 1.8, 0.9, Direction::Ccw).unwrap();
        assert!((r.duration() - (3.0 * 1.8 + 0.9)).abs() < 1e-12);
        let (a, b) = (r.sample(0.0).unwrap(), r.sample(r.duration()).unwrap());
        assert_eq!((a.q, a.qd, a.qdd), (0.0, 0.0, 0.0));
        assert!((b.q - 3.0 * TAU).abs() < 1e-12, "end {}", b.q);
        assert!(b.qd.abs() < 1e-12 && b.qdd.abs() < 1e-12);
        // Continuity across the phase boundaries (ramp end 0.9 s, cruise end 5.4 s).
        for tb in [0.9, 5.4] {
            let (u, v) = (r.sample(tb - 1e-9).unwrap(), r.sample(tb + 1e-9).unwrap());
            assert!((u.q - v.q).abs() < 1e-8 && (u.qd - v.qd).abs() < 1e-7);
            assert!((u.qdd - v.qdd).abs() < 1e-6);
        }
        for k in 1..40 {
            check_derivatives(&r, r.duration() * k as f64 / 40.0, 1e-4, 1e-5);
        }
        assert!(matches!(
            Revolutions::ramped(0.0, 1.0, 1.8, 2.0, Direction::Ccw),
            Err(TrajectoryError::Infeasible { .. })
        ));
    }
}
