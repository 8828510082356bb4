//! Joint-space segments: polynomials of degree at most five in time ([`PolySegment`]), a
//! constant angle ([`Constant`]) and the end of a trajectory held at rest ([`Hold`]).

use super::{check_time, finite, positive, JointSample, Trajectory, TrajectoryError};

/// A polynomial joint-space segment of degree at most five.
///
/// Stored in normalised time `s = t / duration` (better conditioned than powers of `t`):
/// `q(t) = sum_i c_i s^i`.
#[derive(Clone, Debug, PartialEq)]
pub struct PolySegment {
    coeffs: [f64; 6],
    duration: f64,
}

impl PolySegment {
    /// Cubic from `(q0, v0)` at `t = 0` to `(q1, v1)` at `t = duration` (rad, rad/s).
    pub fn cubic(
        q0: f64,
        v0: f64,
        q1: f64,
        v1: f64,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        let t = positive("duration", duration)?;
        let (q0, v0, q1, v1) = (
            finite("q0", q0)?,
            finite("v0", v0)? * t,
            finite("q1", q1)?,
            finite("v1", v1)? * t,
        );
        let dq = q1 - q0;
        Ok(Self {
            coeffs: [
                q0,
                v0,
                3.0 * dq - 2.0 * v0 - v1,
                -2.0 * dq + v0 + v1,
                0.0,
                0.0,
            ],
            duration: t,
        })
    }

    /// Rest-to-rest cubic from `q0` to `q1`.
    pub fn cubic_rest(q0: f64, q1: f64, duration: f64) -> Result<Self, TrajectoryError> {
        Self::cubic(q0, 0.0, q1, 0.0, duration)
    }

    /// Quintic from the state `start` (q, qd, qdd) at `t = 0` to `end` at `t = duration`.
    pub fn quintic(
        start: JointSample,
        end: JointSample,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        let t = positive("duration", duration)?;
        let q0 = finite("start.q", start.q)?;
        let v0 = finite("start.qd", start.qd)? * t;
        let a0 = finite("start.qdd", start.qdd)? * t * t;
        let q1 = finite("end.q", end.q)?;
        let v1 = finite("end.qd", end.qd)? * t;
        let a1 = finite("end.qdd", end.qdd)? * t * t;
        let dq = q1 - q0;
        Ok(Self {
            coeffs: [
                q0,
                v0,
                a0 / 2.0,
                10.0 * dq - 6.0 * v0 - 4.0 * v1 - (3.0 * a0 - a1) / 2.0,
                -15.0 * dq + 8.0 * v0 + 7.0 * v1 + (3.0 * a0 - 2.0 * a1) / 2.0,
                6.0 * dq - 3.0 * v0 - 3.0 * v1 - (a0 - a1) / 2.0,
            ],
            duration: t,
        })
    }

    /// Rest-to-rest quintic (zero velocity and acceleration at both ends) from `q0` to `q1`.
    pub fn quintic_rest(q0: f64, q1: f64, duration: f64) -> Result<Self, TrajectoryError> {
        let at = |q| JointSample {
            q,
            qd: 0.0,
            qdd: 0.0,
        };
        Self::quintic(at(q0), at(q1), duration)
    }

    /// Coefficients `c_0..c_5` in normalised time `s = t / duration`.
    pub fn coefficients(&self) -> [f64; 6] {
        self.coeffs
    }
}

impl Trajectory for PolySegment {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        let s = check_time(t, self.duration)? / self.duration;
        let c = &self.coeffs;
        let (mut q, mut dq, mut ddq) = (0.0, 0.0, 0.0);
        for i in (0..6).rev() {
            ddq = ddq * s + 2.0 * dq;
            dq = dq * s + q;
            q = q * s + c[i];
        }
        Ok(JointSample {
            q,
            qd: dq / self.duration,
            qdd: ddq / (self.duration * self.duration),
        })
    }
}

/// The crank held at one angle for `duration` seconds (a regulation task).
#[derive(Clone, Debug, PartialEq)]
pub struct Constant {
    q: f64,
    duration: f64,
}

impl Constant {
    /// Holds `q` (rad) for `duration` s.
    pub fn new(q: f64, duration: f64) -> Result<Self, TrajectoryError> {
        Ok(Self {
            q: finite("q", q)?,
            duration: positive("duration", duration)?,
        })
    }
}

impl Trajectory for Constant {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        check_time(t, self.duration)?;
        Ok(JointSample {
            q: self.q,
            qd: 0.0,
            qdd: 0.0,
        })
    }
}

/// Extends a trajectory past its end by holding its final angle (zero rate and acceleration)
/// until `duration`.
///
/// If the inner trajectory does not end at rest (the E2 plan reaches its dead centre with a
/// finite crank rate), the reference rate steps to zero at the inner end time.
#[derive(Clone, Debug, PartialEq)]
pub struct Hold<T> {
    inner: T,
    duration: f64,
}

impl<T: Trajectory> Hold<T> {
    /// Holds the end of `inner` until `duration` (at least `inner.duration()`).
    pub fn new(inner: T, duration: f64) -> Result<Self, TrajectoryError> {
        positive("duration", duration)?;
        if duration < inner.duration() {
            return Err(TrajectoryError::Infeasible {
                reason: format!(
                    "a hold until {duration} s is shorter than the held trajectory ({} s)",
                    inner.duration()
                ),
            });
        }
        Ok(Self { inner, duration })
    }

    /// The trajectory being held.
    pub fn inner(&self) -> &T {
        &self.inner
    }
}

impl<T: Trajectory> Trajectory for Hold<T> {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, t: f64) -> Result<JointSample, TrajectoryError> {
        let t = check_time(t, self.duration)?;
        let end = self.inner.duration();
        if t <= end {
            self.inner.sample(t)
        } else {
            let s = self.inner.sample(end)?;
            Ok(JointSample {
                q: s.q,
                qd: 0.0,
                qdd: 0.0,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::test_support::check_derivatives;

    #[test]
    fn polynomial_segments_meet_their_boundary_conditions() {
        let c = PolySegment::cubic(0.2, 1.0, -0.5, 0.3, 0.8).unwrap();
        let (a, b) = (c.sample(0.0).unwrap(), c.sample(0.8).unwrap());
        assert!((a.q - 0.2).abs() < 1e-14 && (a.qd - 1.0).abs() < 1e-13);
        assert!((b.q + 0.5).abs() < 1e-14 && (b.qd - 0.3).abs() < 1e-13);

        let start = JointSample {
            q: 0.1,
            qd: -0.4,
            qdd: 2.0,
        };
        let end = JointSample {
            q: 1.3,
            qd: 0.7,
            qdd: -1.0,
        };
        let p = PolySegment::quintic(start, end, 1.5).unwrap();
        for (got, want) in [
            (p.sample(0.0).unwrap(), start),
            (p.sample(1.5).unwrap(), end),
        ] {
            assert!((got.q - want.q).abs() < 1e-13);
            assert!((got.qd - want.qd).abs() < 1e-12);
            assert!((got.qdd - want.qdd).abs() < 1e-11);
        }
        let r = PolySegment::quintic_rest(0.0, 1.0, 2.0).unwrap();
        let mid = r.sample(1.0).unwrap();
        assert!((mid.q - 0.5).abs() < 1e-15 && mid.qdd.abs() < 1e-14);
    }

    #[test]
    fn polynomial_derivatives_match_central_differences() {
        // Polynomials of degree <= 5 with h = 1e-4: truncation ~ h^2 |q'''| ~ 1e-7, rounding
        // ~ 1e-16 / 1e-4 = 1e-12; tolerance 1e-6 relative.
        let segs: Vec<Box<dyn Trajectory>> = vec![
            Box::new(PolySegment::cubic(0.2, 1.0, -0.5, 0.3, 0.8).unwrap()),
            Box::new(PolySegment::quintic_rest(-1.0, 2.0, 1.2).unwrap()),
        ];
        for s in &segs {
            for k in 1..10 {
                check_derivatives(s.as_ref(), s.duration() * k as f64 / 10.0, 1e-4, 1e-6);
            }
        }
    }

    #[test]
    fn sampling_outside_the_span_is_an_error() {
        let c = PolySegment::cubic_rest(0.0, 1.0, 1.0).unwrap();
        assert_eq!(
            c.sample(1.5),
            Err(TrajectoryError::OutOfRange {
                t: 1.5,
                duration: 1.0
            })
        );
        assert!(matches!(
            c.sample(f64::NAN),
            Err(TrajectoryError::NonFinite { name: "t", .. })
        ));
        assert_eq!(
            PolySegment::cubic_rest(0.0, 1.0, 0.0),
            Err(TrajectoryError::NotPositive {
                name: "duration",
                value: 0.0
            })
        );
        let h = Hold::new(c, 2.0).unwrap();
        let s = h.sample(1.7).unwrap();
        assert_eq!((s.q, s.qd, s.qdd), (1.0, 0.0, 0.0));
    }
}
