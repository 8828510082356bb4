//! One sine-cosine kernel for `f64`, `f32` and their lane vectors.
//!
//! The kernel is Agner Fog's (as the `wide` crate has it): `|x|` reduced by the nearest multiple
//! `n` of pi/2 in three parts (Cody and Waite), Cephes' polynomials on [-pi/4, pi/4], and the
//! quadrant `n mod 4`, read from the bits of the rounding sum `|x| 2/pi + 2^52` (`2^23` in
//! `f32`), choosing and signing them. Every operation is an IEEE operation in each lane
//! (multiplications and additions written apart, never fused), so a lane of a vector gets the
//! scalar's result bit for bit: batch evaluation in lanes and the scalar call agree exactly.
//! It is cheaper than glibc's `sincos` (about 60 instructions fewer per GaitTrainer `terms`
//! call, see docs/speed.md) and within 1.5 ulps of the correctly rounded result
//! on its range (tested).
//! Arguments beyond [`Kernel::REDUCED`], and NaN and infinities, take the platform's `sin_cos`
//! (std, or `libm` without std) lane by lane: a three-part reduction is exact only while `n`
//! is small.

use core::ops::{Add, BitAnd, BitXor, Mul, Shl, Sub};

/// What the kernel needs of a float scalar or lane vector: its arithmetic, its bits as an
/// integer of the same width, and its precision's constants.
pub(crate) trait Kernel:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    /// The bits of one value (of each lane) as a signed integer.
    type Bits: Copy
        + Add<Output = Self::Bits>
        + Sub<Output = Self::Bits>
        + BitAnd<Output = Self::Bits>
        + BitXor<Output = Self::Bits>
        + Shl<u32, Output = Self::Bits>;
    /// `f64` precision (six-term polynomials), else `f32` (three terms).
    const DOUBLE: bool;
    /// Arguments up to this size (rad) are reduced by the kernel: 2^20 in `f64`, 2^12 in `f32`
    /// (the tests measure the error up to them).
    const REDUCED: f64;
    /// Lanes with this value, rounded to the precision.
    fn splat(x: f64) -> Self;
    /// An integer in every lane.
    fn splat_bits(i: i32) -> Self::Bits;
    /// The bits of each lane.
    fn to_bits(self) -> Self::Bits;
    /// The value whose bits (in each lane) are `bits`.
    fn from_bits(bits: Self::Bits) -> Self;
    /// `|x|`, by clearing the sign bit.
    fn abs(self) -> Self;
    /// Whether every lane is `<= limit` (NaN fails).
    fn all_at_most(self, limit: f64) -> bool;
    /// The platform's sine and cosine, lane by lane: the kernel's path outside its range.
    fn platform_sin_cos(self) -> (Self, Self);
}

// The constants as Cephes (and `wide`) write them.
/// Pi/2 in three parts, the first two short enough that `n` times them is exact.
#[allow(clippy::excessive_precision)]
const HALF_PI_F64: [f64; 3] = [
    7.853981554508209228515625E-1 * 2.0,
    7.94662735614792836714E-9 * 2.0,
    3.06161699786838294307E-17 * 2.0,
];
#[allow(clippy::excessive_precision)]
const HALF_PI_F32: [f64; 3] = [
    0.78515625 * 2.0,
    2.4187564849853515625E-4 * 2.0,
    3.77489497744594108E-8 * 2.0,
];
/// Cephes' `sin(r) = r + r^3 (s0 + s1 r^2 + ...)` and `cos(r) = 1 - r^2/2 + r^4 (c0 + c1 r^2
/// + ...)` on [-pi/4, pi/4].
#[allow(clippy::excessive_precision)]
const SIN_F64: [f64; 6] = [
    -1.66666666666666307295E-1,
    8.33333333332211858878E-3,
    -1.98412698295895385996E-4,
    2.75573136213857245213E-6,
    -2.50507477628578072866E-8,
    1.58962301576546568060E-10,
];
#[allow(clippy::excessive_precision)]
const COS_F64: [f64; 6] = [
    4.16666666666665929218E-2,
    -1.38888888888730564116E-3,
    2.48015872888517045348E-5,
    -2.75573141792967388112E-7,
    2.08757008419747316778E-9,
    -1.13585365213876817300E-11,
];
#[allow(clippy::excessive_precision)]
const SIN_F32: [f64; 3] = [-1.6666654611E-1, 8.3321608736E-3, -1.9515295891E-4];
#[allow(clippy::excessive_precision)]
const COS_F32: [f64; 3] = [
    4.166664568298827E-2,
    -1.388731625493765E-3,
    2.443315711809948E-5,
];

/// `a b + c`, rounded twice.
#[inline(always)]
fn mul_add<T: Kernel>(a: T, b: T, c: f64) -> T {
    a * b + T::splat(c)
}

/// The polynomial `c0 + c1 r2 + ... + c5 r2^5` (Estrin's scheme, in `wide`'s order).
#[inline(always)]
fn estrin6<T: Kernel>(r2: T, [c0, c1, c2, c3, c4, c5]: [f64; 6]) -> T {
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    mul_add(T::splat(c3), r2, c2) * r4
        + (mul_add(T::splat(c5), r2, c4) * r8 + mul_add(T::splat(c1), r2, c0))
}

/// The polynomial `c0 + c1 r2 + c2 r2^2`.
#[inline(always)]
fn estrin3<T: Kernel>(r2: T, [c0, c1, c2]: [f64; 3]) -> T {
    (r2 * r2) * T::splat(c2) + mul_add(r2, T::splat(c1), c0)
}

/// The sine and cosine of `x` (of each lane).
#[inline(always)]
pub(crate) fn sin_cos<T: Kernel>(x: T) -> (T, T) {
    let xa = x.abs();
    if !xa.all_at_most(T::REDUCED) {
        return cold_sin_cos(x);
    }
    // Rounding to the nearest integer (ties to even) by adding 2^52 (2^23): the sum's low
    // mantissa bits are n.
    let rounding = T::splat(if T::DOUBLE {
        4503599627370496.0
    } else {
        8388608.0
    });
    let sum = xa * T::splat(2.0 / core::f64::consts::PI) + rounding;
    let n = sum - rounding;
    let quadrant = sum.to_bits();
    let [p0, p1, p2] = if T::DOUBLE { HALF_PI_F64 } else { HALF_PI_F32 };
    let r = xa - n * T::splat(p0) - n * T::splat(p1) - n * T::splat(p2);
    let r2 = r * r;
    let (ps, pc) = if T::DOUBLE {
        (estrin6(r2, SIN_F64), estrin6(r2, COS_F64))
    } else {
        (estrin3(r2, SIN_F32), estrin3(r2, COS_F32))
    };
    let s = (r * r2) * ps + r;
    let c = (r2 * r2) * pc + (T::splat(1.0) - r2 * T::splat(0.5));
    // Odd quadrants swap sine and cosine; the sine takes the sign of x and of quadrants 2
    // and 3, the cosine that of quadrants 1 and 2.
    let one = T::splat_bits(1);
    let top = if T::DOUBLE { 62 } else { 30 };
    let swap = T::splat_bits(0) - (quadrant & one);
    // The bits of `yes` where `swap` is set, else those of `no`.
    let pick = |yes: T, no: T| {
        let no = no.to_bits();
        no ^ ((no ^ yes.to_bits()) & swap)
    };
    let sign = T::splat_bits(1) << (top + 1);
    let sin_sign = ((quadrant << top) ^ x.to_bits()) & sign;
    let cos_sign = ((quadrant + one) & T::splat_bits(2)) << top;
    (
        T::from_bits(pick(c, s) ^ sin_sign),
        T::from_bits(pick(s, c) ^ cos_sign),
    )
}

/// The rare path of [`sin_cos`], out of line.
#[cold]
#[inline(never)]
fn cold_sin_cos<T: Kernel>(x: T) -> (T, T) {
    x.platform_sin_cos()
}

/// The kernel's operations on a float scalar and its bits; outside the kernel's range, the
/// platform's `sin_cos`.
macro_rules! scalar_kernel {
    ($t:ty, $bits:ty, $double:literal, $reduced:literal, $sin_cos:path) => {
        impl Kernel for $t {
            type Bits = $bits;
            const DOUBLE: bool = $double;
            const REDUCED: f64 = $reduced;
            #[inline(always)]
            fn splat(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn splat_bits(i: i32) -> $bits {
                i as $bits
            }
            #[inline(always)]
            fn to_bits(self) -> $bits {
                <$t>::to_bits(self) as $bits
            }
            #[inline(always)]
            fn from_bits(bits: $bits) -> Self {
                <$t>::from_bits(bits as _)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn all_at_most(self, limit: f64) -> bool {
                self <= limit as $t
            }
            fn platform_sin_cos(self) -> (Self, Self) {
                $sin_cos(self)
            }
        }
    };
}
#[cfg(feature = "std")]
scalar_kernel!(f64, i64, true, 1048576.0, f64::sin_cos);
#[cfg(feature = "std")]
scalar_kernel!(f32, i32, false, 4096.0, f32::sin_cos);
#[cfg(not(feature = "std"))]
scalar_kernel!(f64, i64, true, 1048576.0, libm::sincos);
#[cfg(not(feature = "std"))]
scalar_kernel!(f32, i32, false, 4096.0, libm::sincosf);

#[cfg(test)]
mod tests {
    use super::*;

    /// Arguments of every size up to `limit`, either sign (a golden-ratio sequence), and the
    /// points either side of each odd multiple of pi/4 up to 3139 rad (where the nearest
    /// multiple of pi/2 changes) and of each multiple of pi/2 (where sine or cosine is zero).
    fn arguments(limit: f64) -> impl Iterator<Item = f64> {
        let golden = 0.618_033_988_749_895;
        let spread = (0..40_000).map(move |i| {
            let j = f64::from(i);
            let size = libm::pow(limit, f64::from(i % 7) / 6.0);
            (2.0 * libm::modf(j * golden).0 - 1.0) * size
        });
        let edges = (1..4000).flat_map(|k| {
            let edge = f64::from(k) * core::f64::consts::FRAC_PI_4;
            [edge, -edge, edge.next_up(), edge.next_down()]
        });
        spread.chain(edges).chain([0.0, -0.0, 1e-300, -5e-324])
    }

    /// The largest error of `kernel` against `reference` (sine and cosine) over
    /// [`arguments`] up to `limit`, in units of `eps max(|r|, floor)`: ulps of the reference
    /// `r`, and of `floor` near the zeros, where both round `x - n pi/2`.
    fn worst_error(
        limit: f64,
        eps: f64,
        floor: f64,
        kernel: impl Fn(f64) -> (f64, f64),
        reference: impl Fn(f64) -> (f64, f64),
    ) -> f64 {
        let mut worst = 0.0_f64;
        for x in arguments(limit) {
            let ((s, c), (rs, rc)) = (kernel(x), reference(x));
            for (v, r) in [(s, rs), (c, rc)] {
                worst = worst.max((v - r).abs() / (eps * r.abs().max(floor)));
            }
        }
        worst
    }

    /// Within 1.5 ulps of the platform's (correctly rounded in practice) result down to
    /// `|r| = 1e-12`, and within `2e-28` absolute below: measured 1.41 ulps.
    #[test]
    fn f64_kernel_is_within_one_and_a_half_ulps_of_the_platform() {
        let worst = worst_error(
            <f64 as Kernel>::REDUCED,
            f64::EPSILON,
            1e-12,
            sin_cos,
            f64::platform_sin_cos,
        );
        assert!(worst <= 1.5, "{worst} ulps");
    }

    /// Within 1.1 ulps of the exact result (the platform's in `f64`), of 1/2 near the zeros:
    /// measured 1.04. (From `|x| = 2^13` the error grew to 4 ulps, hence the smaller range.)
    #[test]
    fn f32_kernel_is_within_an_ulp_of_the_rounded_f64_one() {
        let worst = worst_error(
            <f32 as Kernel>::REDUCED,
            f64::from(f32::EPSILON),
            0.5,
            |x| {
                let (s, c) = sin_cos(x as f32);
                (s.into(), c.into())
            },
            |x| f64::from(x as f32).platform_sin_cos(),
        );
        assert!(worst <= 1.1, "{worst} ulps");
    }

    /// Beyond the range, and for NaN and infinities, the platform's result itself.
    #[test]
    fn outside_its_range_the_kernel_is_the_platform() {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan();
        let f64_limit = <f64 as Kernel>::REDUCED;
        for x in [
            f64_limit.next_up(),
            -3e6,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            let ((s, c), (rs, rc)) = (sin_cos(x), x.platform_sin_cos());
            assert!(same(s, rs) && same(c, rc), "at {x}");
        }
        let f32_limit = <f32 as Kernel>::REDUCED as f32;
        for x in [f32_limit.next_up(), -3e6, 1e30, f32::INFINITY, f32::NAN] {
            let ((s, c), (rs, rc)) = (sin_cos(x), x.platform_sin_cos());
            assert!(
                same(s.into(), rs.into()) && same(c.into(), rc.into()),
                "at {x}"
            );
        }
    }
}
