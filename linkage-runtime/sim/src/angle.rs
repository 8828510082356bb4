//! Angle wrapping: the one place the toolkit folds angles into a principal range.

use std::f64::consts::PI;

/// Folds `a` into `(-half, half]`, one period being `2 half`.
///
/// Exact: the remainder `a % period` is, and so is the one shift by a period that follows.
fn wrap_period(a: f64, half: f64) -> f64 {
    let period = 2.0 * half;
    let r = a % period;
    if r > half {
        r - period
    } else if r <= -half {
        r + period
    } else {
        r
    }
}

/// Wraps an angle in radians into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    wrap_period(a, PI)
}

/// Wraps an angle in degrees into (-180, 180].
pub fn wrap_angle_deg(a: f64) -> f64 {
    wrap_period(a, 180.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn wrapping() {
        assert_eq!(wrap_angle_deg(180.0), 180.0);
        assert_eq!(wrap_angle_deg(-180.0), 180.0);
        assert_eq!(wrap_angle_deg(540.0), 180.0);
        assert_eq!(wrap_angle_deg(-190.0), 170.0);
        assert_eq!(wrap_angle_deg(359.5), -0.5);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(0.3), 0.3);
        assert!((wrap_angle(7.0) - (7.0 - TAU)).abs() < 1e-15);
        assert!((wrap_angle(-7.0) - (TAU - 7.0)).abs() < 1e-15);
    }

    #[test]
    fn wrapping_is_the_nearest_multiple_of_a_turn_away() {
        for k in -4000..4000 {
            let a = k as f64 * 0.0173 + 1e-3 * (k as f64).sin();
            let w = wrap_angle(a);
            let turns = (a - w) / TAU;
            assert!(
                w > -PI && w <= PI && (turns - turns.round()).abs() < 1e-12,
                "{a}"
            );
            assert!((w - (a - TAU * (a / TAU).round())).abs() < 1e-12, "{a}");
            let d = 57.3 * a;
            let wd = wrap_angle_deg(d);
            let turns = (d - wd) / 360.0;
            assert!(wd > -180.0 && wd <= 180.0 && turns == turns.round(), "{d}");
        }
    }
}
