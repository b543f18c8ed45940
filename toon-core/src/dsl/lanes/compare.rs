//! Comparisons, boolean logic and numeric casts for any mix of uniform and lane values.
//!
//! Rust's `<`, `&&` and `as` cannot be overloaded to return lanes, so a `quad` twin calls
//! these functions instead. Uniform operands give uniform results (`bool`, `f32`), so a
//! comparison of two constants in a quad body stays a plain `bool`.
//!
//! The trait methods have prefixed names (`cmp_lt`, `logic_and`, `cast_to`) so that
//! bringing the traits into scope with `use toon_core::dsl::*` never changes what
//! `a.lt(&b)` or `a.eq(&b)` means in ordinary code.

use super::{BoolxN, F32xN, I32xN, U32xN};

/// `==` and `!=` with a lane mask as result when either side is lanes.
pub trait CompareEq<B> {
    /// `bool` for two uniform operands, [`Boolx4`](super::Boolx4) otherwise.
    type Mask;
    /// `self == b`, lane by lane.
    fn cmp_eq(self, b: B) -> Self::Mask;
    /// `self != b`, lane by lane (true where either side is NaN, as in WGSL).
    fn cmp_ne(self, b: B) -> Self::Mask;
}

/// Ordered comparisons with a lane mask as result when either side is lanes; false
/// wherever a side is NaN, as in WGSL.
pub trait Compare<B>: CompareEq<B> {
    /// `self < b`, lane by lane.
    fn cmp_lt(self, b: B) -> Self::Mask;
    /// `self <= b`, lane by lane.
    fn cmp_le(self, b: B) -> Self::Mask;
    /// `self > b`, lane by lane.
    fn cmp_gt(self, b: B) -> Self::Mask;
    /// `self >= b`, lane by lane.
    fn cmp_ge(self, b: B) -> Self::Mask;
}

/// The scalar types `==` applies to (`f32`, `i32`, `u32`, `bool`).
///
/// Two scalars of one type compare through a single blanket impl, so that the mask type
/// of `lt(i, 2)` is known to be `bool` before an untyped integer (a loop counter, a
/// literal) has its type: code that goes on to use a float literal then infers `f32`
/// instead of falling back to `f64` together with the integer.
pub trait ScalarEq: Copy + PartialEq {}

/// The scalar types with an order (`f32`, `i32`, `u32`); see [`ScalarEq`].
pub trait ScalarOrd: ScalarEq + PartialOrd {}

impl<T: ScalarEq> CompareEq<T> for T {
    type Mask = bool;
    #[inline]
    fn cmp_eq(self, b: T) -> bool {
        self == b
    }
    #[inline]
    fn cmp_ne(self, b: T) -> bool {
        self != b
    }
}

impl<T: ScalarOrd> Compare<T> for T {
    #[inline]
    fn cmp_lt(self, b: T) -> bool {
        self < b
    }
    #[inline]
    fn cmp_le(self, b: T) -> bool {
        self <= b
    }
    #[inline]
    fn cmp_gt(self, b: T) -> bool {
        self > b
    }
    #[inline]
    fn cmp_ge(self, b: T) -> bool {
        self >= b
    }
}

macro_rules! compare_impls {
    (eq $T:ty, $L:ty) => {
        impl ScalarEq for $T {}
        compare_impls!(@eq_lanes $L, $L, $L);
        compare_impls!(@eq_lanes $L, $T, $L);
        compare_impls!(@eq_lanes $L, $L, $T);
    };
    (ord $T:ty, $L:ty) => {
        compare_impls!(eq $T, $L);
        impl ScalarOrd for $T {}
        compare_impls!(@ord_lanes $L, $L, $L);
        compare_impls!(@ord_lanes $L, $T, $L);
        compare_impls!(@ord_lanes $L, $L, $T);
    };
    (@eq_lanes $L:ty, $A:ty, $B:ty) => {
        impl<const W: usize> CompareEq<$B> for $A {
            type Mask = BoolxN<W>;
            #[inline]
            fn cmp_eq(self, b: $B) -> BoolxN<W> {
                let (a, b): ($L, $L) = (self.into(), b.into());
                BoolxN(core::array::from_fn(|i| a.0[i] == b.0[i]))
            }
            #[inline]
            fn cmp_ne(self, b: $B) -> BoolxN<W> {
                let (a, b): ($L, $L) = (self.into(), b.into());
                BoolxN(core::array::from_fn(|i| a.0[i] != b.0[i]))
            }
        }
    };
    (@ord_lanes $L:ty, $A:ty, $B:ty) => {
        impl<const W: usize> Compare<$B> for $A {
            #[inline]
            fn cmp_lt(self, b: $B) -> BoolxN<W> {
                let (a, b): ($L, $L) = (self.into(), b.into());
                BoolxN(core::array::from_fn(|i| a.0[i] < b.0[i]))
            }
            #[inline]
            fn cmp_le(self, b: $B) -> BoolxN<W> {
                let (a, b): ($L, $L) = (self.into(), b.into());
                BoolxN(core::array::from_fn(|i| a.0[i] <= b.0[i]))
            }
            #[inline]
            fn cmp_gt(self, b: $B) -> BoolxN<W> {
                let (a, b): ($L, $L) = (self.into(), b.into());
                BoolxN(core::array::from_fn(|i| a.0[i] > b.0[i]))
            }
            #[inline]
            fn cmp_ge(self, b: $B) -> BoolxN<W> {
                let (a, b): ($L, $L) = (self.into(), b.into());
                BoolxN(core::array::from_fn(|i| a.0[i] >= b.0[i]))
            }
        }
    };
}

compare_impls!(ord f32, F32xN<W>);
compare_impls!(ord i32, I32xN<W>);
compare_impls!(ord u32, U32xN<W>);
compare_impls!(eq bool, BoolxN<W>);

/// `a < b`: `bool` for uniform operands, [`Boolx4`](super::Boolx4) when either is lanes.
#[inline]
pub fn lt<A: Compare<B>, B>(a: A, b: B) -> A::Mask {
    a.cmp_lt(b)
}

/// `a <= b`: `bool` for uniform operands, [`Boolx4`](super::Boolx4) when either is lanes.
#[inline]
pub fn le<A: Compare<B>, B>(a: A, b: B) -> A::Mask {
    a.cmp_le(b)
}

/// `a > b`: `bool` for uniform operands, [`Boolx4`](super::Boolx4) when either is lanes.
#[inline]
pub fn gt<A: Compare<B>, B>(a: A, b: B) -> A::Mask {
    a.cmp_gt(b)
}

/// `a >= b`: `bool` for uniform operands, [`Boolx4`](super::Boolx4) when either is lanes.
#[inline]
pub fn ge<A: Compare<B>, B>(a: A, b: B) -> A::Mask {
    a.cmp_ge(b)
}

/// `a == b`: `bool` for uniform operands, [`Boolx4`](super::Boolx4) when either is lanes.
#[inline]
pub fn eq<A: CompareEq<B>, B>(a: A, b: B) -> A::Mask {
    a.cmp_eq(b)
}

/// `a != b`: `bool` for uniform operands, [`Boolx4`](super::Boolx4) when either is lanes.
#[inline]
pub fn ne<A: CompareEq<B>, B>(a: A, b: B) -> A::Mask {
    a.cmp_ne(b)
}

/// `&&` and `||` for any mix of `bool` and [`Boolx4`](super::Boolx4).
pub trait Logic<B> {
    /// `bool` for two `bool`s, [`Boolx4`](super::Boolx4) otherwise.
    type Out;
    /// Lane-wise and; both sides are already evaluated.
    fn logic_and(self, b: B) -> Self::Out;
    /// Lane-wise or; both sides are already evaluated.
    fn logic_or(self, b: B) -> Self::Out;
}

impl Logic<bool> for bool {
    type Out = bool;
    #[inline]
    fn logic_and(self, b: bool) -> bool {
        self & b
    }
    #[inline]
    fn logic_or(self, b: bool) -> bool {
        self | b
    }
}

macro_rules! logic_lanes {
    ($(($A:ty, $B:ty)),+) => {$(
        impl<const W: usize> Logic<$B> for $A {
            type Out = BoolxN<W>;
            #[inline]
            fn logic_and(self, b: $B) -> BoolxN<W> {
                self & b
            }
            #[inline]
            fn logic_or(self, b: $B) -> BoolxN<W> {
                self | b
            }
        }
    )+};
}

logic_lanes!((BoolxN<W>, BoolxN<W>), (BoolxN<W>, bool), (bool, BoolxN<W>));

/// `a && b` without short-circuit: a quad evaluates both sides (the pixels that need
/// `b` may be a subset), so `b` must not have side effects the scalar form would skip.
#[inline]
pub fn and<A: Logic<B>, B>(a: A, b: B) -> A::Out {
    a.logic_and(b)
}

/// `a || b` without short-circuit; see [`and`].
#[inline]
pub fn or<A: Logic<B>, B>(a: A, b: B) -> A::Out {
    a.logic_or(b)
}

/// `self as T` for uniform values and lane by lane for lanes.
pub trait CastTo<T> {
    /// `T` for a uniform value, `Lanes<T>` for lanes.
    type Out;
    /// Converts exactly as Rust's `as` does (float to int saturates, NaN becomes 0;
    /// WGSL's conversions clamp the same way).
    fn cast_to(self) -> Self::Out;
}

/// Rust's `as` between the DSL's scalar types: `f32`, `i32` and `u32` to each other,
/// `bool` to `i32` and `u32`.
pub trait ScalarAs<T> {
    /// `self as T`.
    fn scalar_as(self) -> T;
}

/// Every scalar cast goes through one blanket impl, so the result type of
/// `cast::<f32, _>(i)` is `f32` even while `i` is an untyped integer (a loop counter):
/// `i as f32 * 0.25` then infers `0.25` as `f32`.
impl<T, E: ScalarAs<T>> CastTo<T> for E {
    type Out = T;
    #[inline]
    fn cast_to(self) -> T {
        self.scalar_as()
    }
}

macro_rules! cast_impls {
    ($($S:ty, $SL:ident => $T:ty, $TL:ident);+ $(;)?) => {$(
        impl ScalarAs<$T> for $S {
            #[inline]
            fn scalar_as(self) -> $T {
                self as $T
            }
        }

        impl<const W: usize> CastTo<$T> for $SL<W> {
            type Out = $TL<W>;
            #[inline]
            fn cast_to(self) -> $TL<W> {
                $TL(self.0.map(|x| x as $T))
            }
        }
    )+};
}

cast_impls! {
    f32, F32xN => f32, F32xN;
    f32, F32xN => i32, I32xN;
    f32, F32xN => u32, U32xN;
    i32, I32xN => f32, F32xN;
    i32, I32xN => i32, I32xN;
    i32, I32xN => u32, U32xN;
    u32, U32xN => f32, F32xN;
    u32, U32xN => i32, I32xN;
    u32, U32xN => u32, U32xN;
    bool, BoolxN => i32, I32xN;
    bool, BoolxN => u32, U32xN;
}

/// `e as T` for `T` in {`f32`, `i32`, `u32`}: Rust's `as` on uniform values, lane by
/// lane on lanes (`cast::<i32, _>(F32x4)` is an [`I32x4`](super::I32x4)).
#[inline]
pub fn cast<T, E: CastTo<T>>(e: E) -> E::Out {
    e.cast_to()
}

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]
mod tests {
    use super::*;
    use crate::dsl::lanes::{select_if, F32x4};

    #[test]
    fn uniform_comparisons_stay_bool() {
        let r: bool = lt(0.5, 0.25);
        assert!(!r);
        assert!(le(1, 1));
        assert!(gt(3u32, 2u32));
        assert!(ge(2.0, 2.0));
        assert!(eq(true, true));
        assert!(ne(f32::NAN, f32::NAN));
    }

    #[test]
    fn lane_comparisons_mix_with_uniform_and_literals() {
        let x = F32xN([0.0, 1.0, 2.0, f32::NAN]);
        assert_eq!(lt(x, 1.5), BoolxN([true, true, false, false]));
        assert_eq!(ge(1.0, x), BoolxN([true, true, false, false]));
        assert_eq!(ne(x, x), BoolxN([false, false, false, true]));
        assert_eq!(
            eq(x, F32x4::splat(2.0)),
            BoolxN([false, false, true, false])
        );
        let i = I32xN([-1, 0, 1, 2]);
        assert_eq!(gt(i, 0), BoolxN([false, false, true, true]));
        assert_eq!(
            le(U32xN([0, 5, 9, 3]), 5u32),
            BoolxN([true, true, false, true])
        );
        let b = BoolxN([true, false, true, false]);
        assert_eq!(eq(b, true), b);
        for k in 0..4 {
            assert_eq!(lt(x, 1.5).0[k], lt(x.lane(k), 1.5));
        }
    }

    #[test]
    fn logic_mixes_bool_and_lanes() {
        let a = BoolxN([true, true, false, false]);
        let b = BoolxN([true, false, true, false]);
        assert_eq!(and(a, b), BoolxN([true, false, false, false]));
        assert_eq!(or(a, b), BoolxN([true, true, true, false]));
        assert_eq!(and(true, b), b);
        assert_eq!(or(a, false), a);
        assert!(!and(true, false));
        assert!(or(false, true));
    }

    #[test]
    fn untyped_integers_leave_float_literals_f32() {
        let x = F32xN([1.0, 2.0, 3.0, 4.0]);
        let mut acc = F32x4::splat(0.0);
        for i in 0..4 {
            let t = cast::<f32, _>(crate::dsl::math::min(i, 5)) * 0.25;
            let y = select_if(lt(i, 2), x, 0.5);
            acc += y * t;
        }
        assert_eq!(acc, F32xN([0.875, 1.125, 1.375, 1.625]));
        assert!(lt(1, 2));
        let b: bool = eq(3, 3);
        assert!(b);
    }

    #[test]
    fn casts_follow_rust_as() {
        assert_eq!(cast::<i32, _>(-2.7_f32), -2);
        assert_eq!(cast::<u32, _>(-2.7_f32), 0);
        assert_eq!(cast::<i32, _>(f32::NAN), 0);
        assert_eq!(cast::<f32, _>(3), 3.0);
        assert_eq!(cast::<u32, _>(-1), u32::MAX);
        assert_eq!(cast::<i32, _>(true), 1);
        let x = F32xN([1.5, -1.5, 3e10, f32::NAN]);
        assert_eq!(cast::<i32, _>(x), I32xN([1, -1, i32::MAX, 0]));
        assert_eq!(
            cast::<f32, _>(I32xN([1, 2, 3, 4])),
            F32xN([1.0, 2.0, 3.0, 4.0])
        );
        assert_eq!(
            cast::<u32, _>(BoolxN([true, false, true, false])),
            U32xN([1, 0, 1, 0])
        );
    }
}
