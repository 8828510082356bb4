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
//! A lane's value is the scalar call's, bit for bit, wherever the code takes no `atan2`: the
//! sine and cosine are the crate's one kernel (`trig`) in scalars and lanes, arithmetic and
//! square roots are the IEEE operations in both, and negation flips the sign bit in both.
//! `atan2` in lanes is `wide`'s, within two ulps of the scalar one. (`terms` and `footplate`
//! take no `atan2`, so a batch's results are the scalar calls' exactly, and a state passes its
//! guards in a lane exactly when it passes them as a scalar.)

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
    ($(#[$doc:meta])* $name:ident, $wide:ty, $scalar:ty, $n:literal) => {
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
                let (s, c) = crate::trig::sin_cos(self.0);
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
    4
);
lane_vector!(
    /// Eight `f32` lanes (`wide::f32x8`: one AVX register, or two SSE registers on the x86-64
    /// baseline).
    F32x8,
    wide::f32x8,
    f32,
    8
);

/// The sine-cosine kernel's operations on a `wide` vector and its integer lanes of the same
/// width; outside the kernel's range, each lane's scalar `sin_cos`.
macro_rules! lane_kernel {
    ($wide:ty, $bits:ty, $scalar:ty, $double:literal) => {
        impl crate::trig::Kernel for $wide {
            type Bits = $bits;
            const DOUBLE: bool = $double;
            const REDUCED: f64 = <$scalar as crate::trig::Kernel>::REDUCED;
            #[inline(always)]
            fn splat(x: f64) -> Self {
                <$wide>::splat(x as $scalar)
            }
            #[inline(always)]
            fn splat_bits(i: i32) -> $bits {
                <$bits>::splat(i as _)
            }
            #[inline(always)]
            fn to_bits(self) -> $bits {
                bytemuck::cast(self)
            }
            #[inline(always)]
            fn from_bits(bits: $bits) -> Self {
                bytemuck::cast(bits)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$wide>::abs(self)
            }
            #[inline(always)]
            fn all_at_most(self, limit: f64) -> bool {
                self.cmp_le(<$wide>::splat(limit as $scalar)).all()
            }
            /// Each lane's scalar [`Real::sin_cos`].
            fn platform_sin_cos(self) -> (Self, Self) {
                let lanes = self.to_array().map(Real::sin_cos);
                (
                    <$wide>::new(lanes.map(|(s, _)| s)),
                    <$wide>::new(lanes.map(|(_, c)| c)),
                )
            }
        }
    };
}
lane_kernel!(wide::f64x4, wide::i64x4, f64, true);
lane_kernel!(wide::f32x8, wide::i32x8, f32, false);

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

    /// Each lane's sine and cosine are the scalar kernel's, bit for bit, in vectors within the
    /// kernel's range and in vectors with a lane beyond it or not finite (then every lane
    /// takes the scalar path).
    #[test]
    fn sin_cos_lanes_are_the_scalar_ones_bit_for_bit() {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan();
        let check = |x: [f64; 4]| {
            let (s, c) = Real::sin_cos(F64x4::new(x));
            let x8: [f32; 8] = core::array::from_fn(|k| x[k % 4] as f32 * (1.0 + (k / 4) as f32));
            let (s8, c8) = Real::sin_cos(F32x8::new(x8));
            for (k, &xk) in x.iter().enumerate() {
                let (rs, rc) = Real::sin_cos(xk);
                assert!(same(s.lane(k), rs) && same(c.lane(k), rc), "at {xk}");
            }
            for (k, &xk) in x8.iter().enumerate() {
                let (rs, rc) = Real::sin_cos(xk);
                let pairs = [(s8.lane(k), rs), (c8.lane(k), rc)];
                assert!(
                    pairs.iter().all(|&(v, r)| same(v.into(), r.into())),
                    "at {xk}"
                );
            }
        };
        angles().for_each(check);
        let edges = (1..2000).map(|k| {
            let edge = f64::from(k) * core::f64::consts::FRAC_PI_4;
            [edge, -edge, edge.next_up(), edge.next_down()]
        });
        edges.for_each(check);
        check([0.0, -0.0, 1e-300, -5e-324]);
        let outside = [
            3e6,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5000.0,
        ];
        for (k, &far) in outside.iter().enumerate() {
            let mut x = [0.3, -2.0, 7.5, 1e-3];
            x[k % 4] = far;
            check(x);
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

    /// Each guard method of a lane vector, with every lane at one edge value and with one lane
    /// at it among lanes of 1, against the scalar method (which the generated scalar code and,
    /// through `linkage_codegen`'s guard kinds, the compile-time checks call): zero of either
    /// sign, the smallest subnormal of either sign, the smallest normal, the largest float,
    /// NaN and the infinities, of each width.
    #[test]
    fn lane_guards_are_the_scalar_guards_at_the_edges() {
        fn guards<T: Real>(v: T) -> [bool; 4] {
            let near = v.all_near(T::lit(1.0), 0.5);
            [v.all_positive(), v.all_non_negative(), v.all_finite(), near]
        }
        let edges = |tiny: f64, normal: f64, max: f64| {
            let special = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
            [0.0, -0.0, tiny, -tiny, normal, max, 1.5]
                .into_iter()
                .chain(special)
        };
        for x in edges(f64::from_bits(1), f64::MIN_POSITIVE, f64::MAX) {
            assert_eq!(guards(F64x4::lit(x)), guards(x), "at {x:e}");
            for k in 0..4 {
                let mut one = [1.0; 4];
                one[k] = x;
                assert_eq!(guards(F64x4::new(one)), guards(x), "lane {k} at {x:e}");
            }
        }
        let (tiny, normal, max) = (f32::from_bits(1), f32::MIN_POSITIVE, f32::MAX);
        for x in edges(tiny.into(), normal.into(), max.into()).map(|x| x as f32) {
            assert_eq!(guards(F32x8::lit(x.into())), guards(x), "at {x:e}");
            for k in 0..8 {
                let mut one = [1.0; 8];
                one[k] = x;
                assert_eq!(guards(F32x8::new(one)), guards(x), "lane {k} at {x:e}");
            }
        }
    }

    /// One guard, `q > 0` (a `NoClosure` holding `q` where it fails), and terms that tell every
    /// state apart: a model whose batches mix failing and passing states.
    struct Guarded;

    impl Guarded {
        fn check<S: Real>(q: S) -> Result<(), LinkageError> {
            if q.all_positive() {
                Ok(())
            } else {
                Err(LinkageError::NoClosure {
                    q: q.re(),
                    input: crate::Input::Revolute,
                    point: "P",
                    reason: "q is not positive",
                })
            }
        }
    }

    /// Only what batch evaluation calls: `terms` and `footplate`.
    impl crate::Linkage for Guarded {
        const NAME: &'static str = "Guarded";
        const POINT_NAMES: &'static [&'static str] = &["P"];
        const LINK_NAMES: &'static [&'static str] = &[];
        const FOOTPLATE: &'static str = "P";
        const INPUT: crate::Input = crate::Input::Revolute;
        const SOURCE: &'static str = "";
        const TERMS_OP_COUNTS: crate::OpCounts = crate::OpCounts {
            adds: 0,
            muls: 0,
            divs: 0,
            negs: 0,
            sqrts: 0,
            transcendentals: 0,
        };
        type Pose<S: Real> = crate::Pose<S, 1, 0, 0>;

        #[cfg(feature = "alloc")]
        fn mechanism(&self) -> crate::Mechanism {
            unreachable!()
        }
        fn pose<S: Real>(&self, _: S) -> Result<Self::Pose<S>, LinkageError> {
            unreachable!()
        }
        fn footplate<S: Real>(&self, q: S) -> Result<[S; 2], LinkageError> {
            Self::check(q)?;
            Ok([q, q.sqrt()])
        }
        fn d11<S: Real>(&self, _: S) -> Result<S, LinkageError> {
            unreachable!()
        }
        fn d11_dq<S: Real>(&self, _: S) -> Result<S, LinkageError> {
            unreachable!()
        }
        fn c11<S: Real>(&self, _: S, _: S) -> Result<S, LinkageError> {
            unreachable!()
        }
        fn gravity<S: Real>(&self, _: S) -> Result<S, LinkageError> {
            unreachable!()
        }
        fn potential<S: Real>(&self, _: S) -> Result<S, LinkageError> {
            unreachable!()
        }
        fn kinetic<S: Real>(&self, _: S, _: S) -> Result<S, LinkageError> {
            unreachable!()
        }
        fn jacobian<S: Real>(&self, _: S) -> Result<[S; 2], LinkageError> {
            unreachable!()
        }
        fn jacobian_dq<S: Real>(&self, _: S) -> Result<[S; 2], LinkageError> {
            unreachable!()
        }
        fn terms<S: Real>(&self, q: S, qd: S) -> Result<Terms<S>, LinkageError> {
            Self::check(q)?;
            let r = q.sqrt();
            Ok(Terms {
                d11: q,
                dd11: qd,
                c11: q * qd,
                g: r,
                potential: q * q,
                kinetic: qd * qd,
                footplate: [q, r],
                jacobian: [qd, q + qd],
                jacobian_dq: [r * qd, q - qd],
            })
        }
    }

    /// `terms_batch` and `footplate_batch` give each state the scalar call's result: in a
    /// vector with a failing lane, the passing states their terms (not the vector's error) and
    /// the failing ones their own error (holding their own `q`, not lane 0's); in full vectors
    /// every lane's values; in the tail the scalar calls'. For both lane widths, and for batches
    /// shorter than one vector.
    #[test]
    fn a_failed_vector_is_evaluated_again_state_by_state() {
        use crate::Linkage;
        /// Every result `batch` passes on, in order (no_std: in an array, as many as `q`).
        fn collect<T: Copy, const N: usize>(batch: impl FnOnce(&mut dyn FnMut(T))) -> [T; N] {
            let mut out = [None; N];
            let mut n = 0;
            batch(&mut |r| {
                out[n] = Some(r);
                n += 1;
            });
            assert_eq!(n, N, "one result per state");
            out.map(|r| r.expect("one result per state"))
        }
        /// The batches at `q` (and `qd = q / 2`) against the scalar calls.
        fn check<S: Batch + PartialEq + From<i8>, const N: usize>(q: [i8; N]) {
            let q = q.map(S::from);
            let qd = q.map(|x| x * S::lit(0.5));
            let terms: [_; N] = collect(|each| Guarded.terms_batch(&q, &qd, each));
            let want: [_; N] = core::array::from_fn(|i| Guarded.terms(q[i], qd[i]));
            assert_eq!(terms, want);
            let feet: [_; N] = collect(|each| Guarded.footplate_batch(&q, each));
            assert_eq!(feet, q.map(|x| Guarded.footplate(x)));
        }
        // Vectors of 4 (f64): [1 2 -3 4] fails, [5 6 7 8] passes, tail [9 -10 11]; of 8
        // (f32): [1 .. 8] fails, tail [9 -10 11]. Then batches shorter than a vector: a tail
        // alone.
        let mixed = [1, 2, -3, 4, 5, 6, 7, 8, 9, -10, 11];
        check::<f64, 11>(mixed);
        check::<f32, 11>(mixed);
        check::<f64, 3>([1, -2, 3]);
        check::<f32, 3>([1, -2, 3]);
        check::<f64, 0>([]);
        // The batch mixes both: passing states in the failed vector, failing ones after it.
        let feet: [_; 11] = collect(|each| Guarded.footplate_batch(&mixed.map(f64::from), each));
        assert!(feet[0].is_ok() && feet[2].is_err() && feet[9].is_err() && feet[10].is_ok());
    }

    #[test]
    fn gather_takes_the_first_lanes_and_lit_splats() {
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(f64::gather(&xs).to_array(), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(F32x8::lit(0.1).to_array(), [0.1f32; 8]);
        assert_eq!(F64x4::new([7.0, 8.0, 9.0, 10.0]).re(), 7.0);
    }
}
