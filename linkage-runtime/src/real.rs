//! The scalar type the generated code is written against.
//!
//! Generated functions are generic over [`Real`], so one model serves an `f64` simulation, an
//! `f32` motor controller and, with `std`, dual numbers (`num_dual::Dual64`) that carry exact
//! derivatives. Float functions come from std with the `std` feature and from `libm` without.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar: the arithmetic, square root and trigonometry that generated code uses.
///
/// ```
/// use linkage_runtime::Real;
/// fn hypot<S: Real>(x: S, y: S) -> S { (x * x + y * y).sqrt() }
/// assert_eq!(hypot(3.0_f64, 4.0), 5.0);
/// assert_eq!(hypot(3.0_f32, 4.0), 5.0);
/// ```
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + 'static
{
    /// Converts a constant folded into generated code.
    fn lit(x: f64) -> Self;
    /// The real part as `f64` (the value itself for plain floats), used for range checks.
    fn re(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
}

macro_rules! impl_real_for_float {
    ($t:ty, $sqrt:path, $sin_cos:path, $atan2:path) => {
        impl Real for $t {
            #[inline(always)]
            fn lit(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn re(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                $sin_cos(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
        }
    };
}
#[cfg(feature = "std")]
impl_real_for_float!(f32, f32::sqrt, f32::sin_cos, f32::atan2);
#[cfg(feature = "std")]
impl_real_for_float!(f64, f64::sqrt, f64::sin_cos, f64::atan2);
#[cfg(not(feature = "std"))]
impl_real_for_float!(f32, libm::sqrtf, libm::sincosf, libm::atan2f);
#[cfg(not(feature = "std"))]
impl_real_for_float!(f64, libm::sqrt, libm::sincos, libm::atan2);

#[cfg(feature = "std")]
impl Real for num_dual::Dual64 {
    fn lit(x: f64) -> Self {
        num_dual::Dual64::from_re(x)
    }
    fn re(self) -> f64 {
        self.re
    }
    fn sqrt(self) -> Self {
        num_dual::DualNum::sqrt(&self)
    }
    fn sin_cos(self) -> (Self, Self) {
        num_dual::DualNum::sin_cos(&self)
    }
    fn atan2(self, x: Self) -> Self {
        num_dual::DualNum::atan2(&self, x)
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn dual_numbers_carry_exact_derivatives() {
        let x = Dual64::new(0.3, 1.0);
        let (s, c) = x.sin_cos();
        assert!((s.eps - 0.3_f64.cos()).abs() < 1e-15);
        assert!((c.eps + 0.3_f64.sin()).abs() < 1e-15);
        let r = (x * x + Dual64::lit(1.0)).sqrt();
        assert!((r.eps - 0.3 / (1.09_f64).sqrt()).abs() < 1e-15);
    }
}
