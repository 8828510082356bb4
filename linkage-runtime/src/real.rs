//! The scalar type the generated code is written against.
//!
//! Generated functions are generic over [`Real`], so one model serves an `f64` simulation, an
//! `f32` motor controller and, with `std`, dual numbers (`num_dual::Dual64`) that carry exact
//! derivatives. The sine and cosine of floats are the crate's own kernel (`trig`), the same
//! in lanes; the other float functions come from std with the `std` feature and from `libm`
//! without.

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
    /// The real part as `f64` (the value itself for plain floats, the first lane of a lane
    /// vector), which errors report.
    fn re(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;

    // The conditions of the guards and input checks of generated code. For a scalar each is
    // the comparison of its real part; a lane vector (`lanes`, feature `simd`) passes only if
    // every lane does, so that a failed guard sends the whole vector back to scalar code.

    /// Whether the value is `> 0` (every lane, for a lane vector); NaN fails.
    #[inline(always)]
    fn all_positive(self) -> bool {
        self.re() > 0.0
    }
    /// Whether the value is `>= 0` (every lane, for a lane vector); NaN fails.
    #[inline(always)]
    fn all_non_negative(self) -> bool {
        self.re() >= 0.0
    }
    /// Whether the value is finite (every lane, for a lane vector).
    #[inline(always)]
    fn all_finite(self) -> bool {
        self.re().is_finite()
    }
    /// Whether `|self - target| <= tolerance` (every lane, for a lane vector); NaN fails.
    #[inline(always)]
    fn all_near(self, target: Self, tolerance: f64) -> bool {
        (self.re() - target.re()).abs() <= tolerance
    }
}

macro_rules! impl_real_for_float {
    ($t:ty, $sqrt:path, $atan2:path) => {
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
                crate::trig::sin_cos(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
        }
    };
}
#[cfg(feature = "std")]
impl_real_for_float!(f32, f32::sqrt, f32::atan2);
#[cfg(feature = "std")]
impl_real_for_float!(f64, f64::sqrt, f64::atan2);
#[cfg(not(feature = "std"))]
impl_real_for_float!(f32, libm::sqrtf, libm::atan2f);
#[cfg(not(feature = "std"))]
impl_real_for_float!(f64, libm::sqrt, libm::atan2);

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
    /// The real parts from the floats' kernel, so that a dual number's value is the `f64`
    /// call's bit for bit (and a derivative checked against it sees the same sine and cosine);
    /// the derivative parts by the chain rule, as `num_dual` writes them.
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::trig::sin_cos(self.re);
        (
            num_dual::Dual64::new(s, self.eps * c),
            num_dual::Dual64::new(c, self.eps * -s),
        )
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
        // The values are the f64 kernel's, bit for bit.
        assert_eq!((s.re, c.re), Real::sin_cos(0.3_f64));
        // The real part is what errors report and guards test.
        assert_eq!(Real::re(Dual64::new(-0.25, 1.0)), -0.25);
        assert!(!Dual64::new(-0.25, 1.0).all_non_negative() && x.all_positive());
        let r = (x * x + Dual64::lit(1.0)).sqrt();
        assert!((r.eps - 0.3 / (1.09_f64).sqrt()).abs() < 1e-15);
    }
}

/// The float functions themselves, whichever implementation backs them (std, or `libm` under
/// `cargo test -p linkage-runtime --no-default-features`), against values of the functions
/// (sin, cos, atan2 at 0.3 and (1, 2), sqrt 2) to 17 digits.
#[cfg(test)]
mod float_functions {
    use super::Real;

    const SIN_03: f64 = 0.295_520_206_661_339_6;
    const COS_03: f64 = 0.955_336_489_125_606;
    const ATAN2_1_2: f64 = 0.463_647_609_000_806_1;
    const SQRT_2: f64 = core::f64::consts::SQRT_2;

    #[test]
    fn f64_functions_are_the_real_ones() {
        let (s, c) = Real::sin_cos(0.3_f64);
        // One rounding each (correctly rounded or within 1 ulp).
        assert!(
            (s - SIN_03).abs() < 1e-16 && (c - COS_03).abs() < 2e-16,
            "{s} {c}"
        );
        assert!((Real::atan2(1.0_f64, 2.0) - ATAN2_1_2).abs() < 1e-16);
        assert!((Real::sqrt(2.0_f64) - SQRT_2).abs() < 3e-16);
    }

    /// The guards of the plain floats at the edges of their rules: zero of either sign, the
    /// smallest subnormal of either sign, the smallest normal, NaN and the infinities.
    #[test]
    fn guards_at_the_edges() {
        fn check<T: Real>(tiny: T, normal: T) {
            let (zero, inf) = (T::lit(0.0), T::lit(f64::INFINITY));
            let edges = [
                zero,
                -zero,
                tiny,
                -tiny,
                normal,
                T::lit(f64::NAN),
                inf,
                -inf,
            ];
            let positive = [false, false, true, false, true, false, true, false];
            let non_negative = [true, true, true, false, true, false, true, false];
            let finite = [true, true, true, true, true, false, false, false];
            for (k, &x) in edges.iter().enumerate() {
                let got = (x.all_positive(), x.all_non_negative(), x.all_finite());
                assert_eq!(got, (positive[k], non_negative[k], finite[k]), "{x:?}");
            }
            let one = T::lit(1.0);
            assert!(T::lit(1.5).all_near(one, 0.5) && !T::lit(1.5).all_near(one, 0.4));
            assert!(T::lit(0.5).all_near(one, 0.5) && !T::lit(0.5).all_near(one, 0.4));
            assert!(!T::lit(f64::NAN).all_near(one, 1.0));
        }
        check(f64::from_bits(1), f64::MIN_POSITIVE);
        check(f32::from_bits(1), f32::MIN_POSITIVE);
    }

    #[test]
    fn f32_functions_are_the_real_ones() {
        let (s, c) = Real::sin_cos(0.3_f32);
        // f32 has a 24-bit mantissa: within 1 ulp (6e-8 relative).
        assert!((s as f64 - SIN_03).abs() < 6e-8 && (c as f64 - COS_03).abs() < 6e-8);
        assert!((Real::atan2(1.0_f32, 2.0) as f64 - ATAN2_1_2).abs() < 6e-8);
        assert!((Real::sqrt(2.0_f32) as f64 - SQRT_2).abs() < 2e-7);
    }
}
