//! Lane vectors as [`Real`] scalars, and batch evaluation over them (feature `simd`).
//!
//! [`F64x4`] and [`F32x8`] wrap the SIMD vectors of the `wide` crate: generated code run with
//! one of them as its scalar evaluates a model at 4 (or 8) states at once. A guard of that code
//! passes only if it passes in every lane ([`Real::all_positive`] and the like), so a vector
//! call either succeeds in every lane or returns an error that stands for "some lane failed".
//! [`Linkage::terms_batch`](crate::Linkage::terms_batch) and
//! [`Linkage::footplate_batch`](crate::Linkage::footplate_batch) then evaluate the states of
//! that vector one at a time in scalar code: each gets the scalar call's result (its own error,
//! or its terms), and every state of a vector that passed gets its lane's value.
//!
//! A lane's value differs from the scalar call's by the rounding of the lanes' `sin_cos`
//! (`wide`'s algorithm, with cheaper integer steps on SSE2) and `wide`'s `atan2` only, an ulp
//! or two of std's, which the models' derivatives amplify near their toggles (the README's
//! section on the generated API gives the measured agreement of `terms`). Arithmetic and square roots are the IEEE operations in both; negation flips the
//! sign bit, as scalar negation does. So only a state within that rounding of a loop limit (a
//! guard's value a few ulps from zero) can pass in its lane and fail as a scalar, or the
//! reverse.

use crate::{LinkageError, Real, Terms};
use core::ops::{Add, Div, Mul, Neg, Sub};
use wide::{CmpGe, CmpGt, CmpLe};

/// A scalar type that has a lane vector: `f64` ([`F64x4`]) and `f32` ([`F32x8`]).
pub trait Batch: Real {
    /// The lane vector, `LANES` values of `Self`.
    type Lanes: Real + PerLane<Scalar = Self>;
    /// Lanes per vector.
    const LANES: usize;
    /// The first `LANES` values of `xs` as a vector (`xs` must hold at least `LANES`).
    fn gather(xs: &[Self]) -> Self::Lanes;
}

/// A value computed in lanes: one `Scalar` per lane.
pub trait PerLane {
    /// What one lane holds.
    type Scalar;
    /// Lane `i`'s value.
    fn lane(&self, i: usize) -> Self::Scalar;
}

macro_rules! lane_vector {
    ($(#[$doc:meta])* $name:ident, $wide:ty, $scalar:ty, $n:literal, $sin_cos:path) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name($wide);

        impl $name {
            /// The vector with these lane values.
            #[inline(always)]
            pub fn new(lanes: [$scalar; $n]) -> Self {
                Self(<$wide>::new(lanes))
            }
            /// The lane values.
            #[inline(always)]
            pub fn to_array(self) -> [$scalar; $n] {
                self.0.to_array()
            }
        }

        impl Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, rhs: Self) -> Self {
                Self(self.0 + rhs.0)
            }
        }
        impl Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, rhs: Self) -> Self {
                Self(self.0 - rhs.0)
            }
        }
        impl Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, rhs: Self) -> Self {
                Self(self.0 * rhs.0)
            }
        }
        impl Div for $name {
            type Output = Self;
            #[inline(always)]
            fn div(self, rhs: Self) -> Self {
                Self(self.0 / rhs.0)
            }
        }
        impl Neg for $name {
            type Output = Self;
            /// Flips the sign bit (`wide`'s own `Neg` is `0 - x`, which loses the sign of zero
            /// that `atan2` reads).
            #[inline(always)]
            fn neg(self) -> Self {
                Self(self.0 ^ <$wide>::splat(-0.0))
            }
        }

        impl Real for $name {
            #[inline(always)]
            fn lit(x: f64) -> Self {
                Self(<$wide>::splat(x as $scalar))
            }
            #[inline(always)]
            fn re(self) -> f64 {
                self.0.as_array_ref()[0] as f64
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                Self(self.0.sqrt())
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                let (s, c) = $sin_cos(self.0);
                (Self(s), Self(c))
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                Self(self.0.atan2(x.0))
            }
            #[inline(always)]
            fn all_positive(self) -> bool {
                self.0.cmp_gt(<$wide>::splat(0.0)).all()
            }
            #[inline(always)]
            fn all_non_negative(self) -> bool {
                self.0.cmp_ge(<$wide>::splat(0.0)).all()
            }
            #[inline(always)]
            fn all_finite(self) -> bool {
                // |x| <= MAX, which NaN fails too: `wide`'s `is_finite` compares 64-bit
                // integers, lane by lane on SSE2.
                self.0.abs().cmp_le(<$wide>::splat(<$scalar>::MAX)).all()
            }
            #[inline(always)]
            fn all_near(self, target: Self, tolerance: f64) -> bool {
                (self.0 - target.0)
                    .abs()
                    .cmp_le(<$wide>::splat(tolerance as $scalar))
                    .all()
            }
        }

        impl PerLane for $name {
            type Scalar = $scalar;
            #[inline(always)]
            fn lane(&self, i: usize) -> $scalar {
                self.0.as_array_ref()[i]
            }
        }

        impl Batch for $scalar {
            type Lanes = $name;
            const LANES: usize = $n;
            #[inline(always)]
            fn gather(xs: &[$scalar]) -> $name {
                let lanes: [$scalar; $n] = xs[..$n].try_into().expect("a slice of LANES values");
                $name::new(lanes)
            }
        }
    };
}

lane_vector!(
    /// Four `f64` lanes (`wide::f64x4`: one AVX register, or two SSE2 registers on the x86-64
    /// baseline).
    F64x4,
    wide::f64x4,
    f64,
    4,
    sin_cos_f64x4
);
lane_vector!(
    /// Eight `f32` lanes (`wide::f32x8`: one AVX register, or two SSE registers on the x86-64
    /// baseline).
    F32x8,
    wide::f32x8,
    f32,
    8,
    wide::f32x8::sin_cos
);

/// The scalar [`Real::sin_cos`] of each lane, out of line: the rare path of [`sin_cos_f64x4`].
#[cold]
#[inline(never)]
fn sin_cos_per_lane(x: wide::f64x4) -> (wide::f64x4, wide::f64x4) {
    let lanes = x.to_array().map(Real::sin_cos);
    (
        wide::f64x4::new(lanes.map(|(s, _)| s)),
        wide::f64x4::new(lanes.map(|(_, c)| c)),
    )
}

/// Arguments up to this size (rad) take [`sin_cos_f64x4`]'s reduction; larger ones, and
/// non-finite ones, the scalar `sin_cos` lane by lane.
const SIN_COS_REDUCED: f64 = 1048576.0;

/// The sine and cosine of four lanes: `wide`'s `f64x4::sin_cos` (Agner Fog's algorithm:
/// `|x|` reduced by the nearest multiple `n` of pi/2 in three parts, Cephes' polynomials on
/// [-pi/4, pi/4], the quadrant `n mod 4` choosing and signing them), with the quadrant read
/// from the bits of the rounding sum `|x| 2/pi + 2^52` instead of a float-to-integer
/// conversion: on the x86-64 baseline (SSE2) `wide` converts lane by lane and emulates the
/// 64-bit comparisons that pick the quadrant; this is 1.75x faster per vector (15 against
/// 27 ns, a loop of 1024 vectors), and makes the lanes' `footplate` 18 % faster. Bit for bit
/// `wide`'s result for `|x| <=` [`SIN_COS_REDUCED`]; beyond it, and for NaN and infinities,
/// each lane is the scalar [`Real::sin_cos`] (a three-part reduction is exact only while `n`
/// is small).
#[inline(always)]
#[allow(clippy::excessive_precision)] // the constants as Cephes and `wide` write them
fn sin_cos_f64x4(x: wide::f64x4) -> (wide::f64x4, wide::f64x4) {
    use wide::{f64x4, i64x4};
    let xa = x.abs();
    if !xa.cmp_le(f64x4::splat(SIN_COS_REDUCED)).all() {
        return sin_cos_per_lane(x);
    }
    // Rounding to the nearest integer (ties to even) by adding 2^52: the sum's low mantissa
    // bits are n.
    let rounding = f64x4::splat(4503599627370496.0);
    let sum = xa * f64x4::splat(2.0 / core::f64::consts::PI) + rounding;
    let n = sum - rounding;
    let quadrant: i64x4 = bytemuck::cast(sum);
    // |x| - n pi/2, with pi/2 in three parts (Cody and Waite's reduction).
    let r = n.mul_neg_add(
        f64x4::splat(3.06161699786838294307E-17 * 2.0),
        n.mul_neg_add(
            f64x4::splat(7.94662735614792836714E-9 * 2.0),
            n.mul_neg_add(f64x4::splat(7.853981554508209228515625E-1 * 2.0), xa),
        ),
    );
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    // c0 + c1 r2 + ... + c5 r2^5, in the order `wide` evaluates it.
    let poly = |[c0, c1, c2, c3, c4, c5]: [f64; 6]| {
        let term = |c: f64, d: f64| f64x4::splat(d).mul_add(r2, f64x4::splat(c));
        term(c2, c3).mul_add(r4, term(c4, c5).mul_add(r8, term(c0, c1)))
    };
    let s = (r * r2).mul_add(
        poly([
            -1.66666666666666307295E-1,
            8.33333333332211858878E-3,
            -1.98412698295895385996E-4,
            2.75573136213857245213E-6,
            -2.50507477628578072866E-8,
            1.58962301576546568060E-10,
        ]),
        r,
    );
    let c = r4.mul_add(
        poly([
            4.16666666666665929218E-2,
            -1.38888888888730564116E-3,
            2.48015872888517045348E-5,
            -2.75573141792967388112E-7,
            2.08757008419747316778E-9,
            -1.13585365213876817300E-11,
        ]),
        r2.mul_neg_add(f64x4::splat(0.5), f64x4::splat(1.0)),
    );
    // Odd quadrants swap sine and cosine; the sine takes the sign of x and of quadrants 2
    // and 3, the cosine that of quadrants 1 and 2.
    let one = i64x4::splat(1);
    let swap: f64x4 = bytemuck::cast(i64x4::splat(0) - (quadrant & one));
    let pick = |yes: f64x4, no: f64x4| no ^ ((no ^ yes) & swap);
    let sin_sign: f64x4 = bytemuck::cast((quadrant << 62) ^ bytemuck::cast::<_, i64x4>(x));
    let cos_sign: f64x4 = bytemuck::cast(((quadrant + one) & i64x4::splat(2)) << 62);
    (
        pick(c, s) ^ (sin_sign & f64x4::splat(-0.0)),
        pick(s, c) ^ cos_sign,
    )
}

impl<V: PerLane> PerLane for [V; 2] {
    type Scalar = [V::Scalar; 2];
    #[inline(always)]
    fn lane(&self, i: usize) -> Self::Scalar {
        [self[0].lane(i), self[1].lane(i)]
    }
}

impl<V: PerLane> PerLane for Terms<V> {
    type Scalar = Terms<V::Scalar>;
    #[inline(always)]
    fn lane(&self, i: usize) -> Self::Scalar {
        Terms {
            d11: self.d11.lane(i),
            dd11: self.dd11.lane(i),
            c11: self.c11.lane(i),
            g: self.g.lane(i),
            potential: self.potential.lane(i),
            kinetic: self.kinetic.lane(i),
            footplate: self.footplate.lane(i),
            jacobian: self.jacobian.lane(i),
            jacobian_dq: self.jacobian_dq.lane(i),
        }
    }
}

/// Evaluates `n` states `lanes` at a time: `vector(start)` for the states `start..start +
/// lanes`, and where it fails (some lane's guard) or for the last `n % lanes` states,
/// `scalar(i)` for each state `i`; passes every state's result to `each`, in order.
#[inline(always)]
pub(crate) fn batch<V: PerLane>(
    n: usize,
    lanes: usize,
    vector: impl Fn(usize) -> Result<V, LinkageError>,
    scalar: impl Fn(usize) -> Result<V::Scalar, LinkageError>,
    mut each: impl FnMut(Result<V::Scalar, LinkageError>),
) {
    let full = n - n % lanes;
    for start in (0..full).step_by(lanes) {
        match vector(start) {
            Ok(v) => (0..lanes).for_each(|i| each(Ok(v.lane(i)))),
            Err(_) => (start..start + lanes).for_each(|i| each(scalar(i))),
        }
    }
    (full..n).for_each(|i| each(scalar(i)));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `|a - b|` in ulps of `b` (of the smallest normal where `b` is smaller).
    fn ulps64(a: f64, b: f64) -> f64 {
        (a - b).abs() / (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON)
    }
    fn ulps32(a: f32, b: f32) -> f64 {
        f64::from((a - b).abs() / (b.abs().max(f32::MIN_POSITIVE) * f32::EPSILON))
    }

    /// Arguments over several turns either side of zero (crank angles, and the angles that
    /// generated code takes the sine and cosine of), 4 per vector.
    fn angles() -> impl Iterator<Item = [f64; 4]> {
        (0..4000).map(|i| core::array::from_fn(|k| (i * 4 + k) as f64 * 1.7e-3 - 13.6))
    }

    /// `wide`'s sine and cosine against the scalar ones `r`: within `eps max(|r|, 1/2)` (one or
    /// two ulps of `r`; `eps / 2` absolute near the zeros, where both round `x - k pi / 2`).
    #[test]
    fn f64_sin_cos_is_within_an_ulp_of_the_scalar_one() {
        for x in angles() {
            let (s, c) = F64x4::new(x).sin_cos();
            for (k, &xk) in x.iter().enumerate() {
                let (rs, rc) = Real::sin_cos(xk);
                let (ds, dc) = (s.lane(k) - rs, c.lane(k) - rc);
                for (d, r) in [(ds, rs), (dc, rc)] {
                    assert!(d.abs() <= r.abs().max(0.5) * f64::EPSILON, "at {xk}: {d}");
                }
            }
        }
    }

    /// The kernel is `wide`'s algorithm with other integer steps: bit for bit its result, at
    /// turns of every size up to the reduction's limit, at +-0, tiny values and near odd
    /// multiples of pi/4 (where the nearest multiple of pi/2 changes).
    #[test]
    fn f64_sin_cos_is_wides_bit_for_bit_within_its_range() {
        let check = |x: [f64; 4]| {
            let x = wide::f64x4::new(x);
            let (s, c) = sin_cos_f64x4(x);
            let (ws, wc) = x.sin_cos();
            let bits = |v: wide::f64x4| v.to_array().map(f64::to_bits);
            assert_eq!((bits(s), bits(c)), (bits(ws), bits(wc)), "at {x:?}");
        };
        let golden = 0.618_033_988_749_895;
        for i in 0..10_000 {
            check(core::array::from_fn(|k| {
                let j = f64::from(4 * i + k as i32);
                let size = SIN_COS_REDUCED.powf(f64::from((4 * i + k as i32) % 7) / 6.0);
                (2.0 * (j * golden).fract() - 1.0) * size
            }));
        }
        check([0.0, -0.0, 1e-300, -5e-324]);
        check([SIN_COS_REDUCED, -SIN_COS_REDUCED, 1.0, -1.0]);
        for k in 1..2000 {
            let edge = f64::from(2 * k - 1) * core::f64::consts::FRAC_PI_4;
            check([edge, -edge, edge.next_up(), edge.next_down()]);
        }
    }

    /// A vector with a lane beyond the reduction's limit, or not finite, is the scalar
    /// `sin_cos` in every lane.
    #[test]
    fn f64_sin_cos_beyond_its_range_is_the_scalar_one() {
        let outside = [
            SIN_COS_REDUCED.next_up(),
            -3e6,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for (k, &far) in outside.iter().enumerate() {
            let mut x = [0.3, -2.0, 7.5, 1e-3];
            x[k % 4] = far;
            let (s, c) = sin_cos_f64x4(wide::f64x4::new(x));
            for (i, &xi) in x.iter().enumerate() {
                let (rs, rc) = Real::sin_cos(xi);
                for (v, r) in [(s.to_array()[i], rs), (c.to_array()[i], rc)] {
                    assert!(
                        v.to_bits() == r.to_bits() || v.is_nan() && r.is_nan(),
                        "at {xi}"
                    );
                }
            }
        }
    }

    #[test]
    fn f32_sin_cos_is_within_an_ulp_of_the_scalar_one() {
        for x in angles() {
            let x: [f32; 8] = core::array::from_fn(|k| x[k % 4] as f32 + (k / 4) as f32 * 0.3);
            let (s, c) = F32x8::new(x).sin_cos();
            for (k, &xk) in x.iter().enumerate() {
                let (rs, rc) = Real::sin_cos(xk);
                for (v, r) in [(s.lane(k), rs), (c.lane(k), rc)] {
                    assert!((v - r).abs() <= r.abs().max(0.5) * f32::EPSILON, "at {xk}");
                }
            }
        }
    }

    #[test]
    fn atan2_and_sqrt_match_the_scalar_ones() {
        for x in angles() {
            let (s, c) = Real::sin_cos(F64x4::new(x));
            let r = F64x4::new(x.map(|v| 2.0 + v));
            let a = Real::atan2(s * r, c * r);
            let root = Real::sqrt(r * r);
            for (k, &xk) in x.iter().enumerate() {
                let (sk, ck, rk) = (s.lane(k), c.lane(k), r.lane(k));
                let want = Real::atan2(sk * rk, ck * rk);
                assert!(ulps64(a.lane(k), want) <= 2.0, "atan2 at {xk}");
                assert_eq!(root.lane(k), Real::sqrt(rk * rk));
            }
            let x8: [f32; 8] = core::array::from_fn(|k| x[k % 4] as f32);
            let (s8, c8) = Real::sin_cos(F32x8::new(x8));
            let a8 = Real::atan2(s8, c8);
            for (k, &xk) in x8.iter().enumerate() {
                let want = Real::atan2(s8.lane(k), c8.lane(k));
                assert!(ulps32(a8.lane(k), want) <= 2.0, "f32 atan2 at {xk}");
            }
        }
    }

    #[test]
    fn negation_keeps_the_sign_of_zero() {
        let z = -F64x4::lit(0.0);
        assert!(z.to_array().iter().all(|v| v.is_sign_negative()));
        assert_eq!((-F32x8::lit(2.0)).to_array(), [-2.0; 8]);
        // atan2(-0, -1) = -pi, as for scalars.
        let a = Real::atan2(-F64x4::lit(0.0), F64x4::lit(-1.0));
        assert_eq!(a.to_array(), [Real::atan2(-0.0, -1.0_f64); 4]);
    }

    /// A guard passes only if every lane passes, and NaN fails it, as the scalar comparisons do.
    #[test]
    fn guards_pass_only_where_every_lane_does() {
        let v = |x: [f64; 4]| F64x4::new(x);
        assert!(v([1.0, 2.0, 3.0, 4.0]).all_positive());
        for k in 0..4 {
            let mut x = [1.0; 4];
            x[k] = 0.0;
            assert!(!v(x).all_positive() && v(x).all_non_negative());
            x[k] = -1e-300;
            assert!(!v(x).all_non_negative());
            x[k] = f64::NAN;
            assert!(!v(x).all_positive() && !v(x).all_non_negative() && !v(x).all_finite());
            assert!(!v(x).all_near(F64x4::lit(1.0), 1.0));
            x[k] = f64::INFINITY;
            assert!(v(x).all_positive() && !v(x).all_finite());
            x[k] = f64::NEG_INFINITY;
            assert!(!v(x).all_finite() && !v(x).all_non_negative());
            x[k] = -f64::MAX;
            assert!(v(x).all_finite());
            x[k] = 1.5;
            assert!(v(x).all_near(F64x4::lit(1.0), 0.5) && !v(x).all_near(F64x4::lit(1.0), 0.4));
        }
        let mut x = [1.0f32; 8];
        assert!(F32x8::new(x).all_positive() && F32x8::new(x).all_finite());
        x[7] = f32::NAN;
        assert!(!F32x8::new(x).all_positive() && !F32x8::new(x).all_finite());
        x[7] = f32::NEG_INFINITY;
        assert!(!F32x8::new(x).all_finite());
        x[7] = f32::MAX;
        assert!(F32x8::new(x).all_finite());
    }

    #[test]
    fn gather_takes_the_first_lanes_and_lit_splats() {
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(f64::gather(&xs).to_array(), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(F32x8::lit(0.1).to_array(), [0.1f32; 8]);
        assert_eq!(F64x4::new([7.0, 8.0, 9.0, 10.0]).re(), 7.0);
    }
}
