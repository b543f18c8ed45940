//! Control flow on lanes: promotion of uniform values, the common type of two operands,
//! and the masked merges that replace branches in a `quad` twin.
//!
//! A quad runs both sides of a divergent branch and keeps, per lane, the value of the side
//! that lane took. [`lift`] makes every local a lane value so that a later [`merge`] has
//! somewhere to put per-lane results; [`select_if`] picks between two evaluated branches.
//!
//! Every impl is written out per type instead of blanket impls so that an untyped float
//! literal meets exactly one float candidate (`f32`) and infers, as in `merge(m, 0.0, v)`.
//! The impls on lanes are generic over the width `W` only, which never changes what a
//! literal infers as.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use super::{BoolxN, F32xN, I32xN, Mat3xN, Mat4xN, ScalarEq, U32xN, Vec2xN, Vec3xN, Vec4xN};

/// Converts a value into a wider type of the same family: a uniform value into its lanes
/// (`f32` → [`F32x4`](super::F32x4)), a scalar into a vector by broadcasting (`f32` → `Vec3`,
/// [`F32x4`](super::F32x4) → [`Vec3x4`](super::Vec3x4)), or a type into itself.
pub trait Widen<T> {
    /// The value as a `T`.
    fn widen(self) -> T;
}

macro_rules! widen_impls {
    ($($S:ty => $($T:ty),+);+ $(;)?) => {$($(
        impl<const W: usize> Widen<$T> for $S {
            #[inline]
            fn widen(self) -> $T {
                <$T>::from(self)
            }
        }
    )+)+};
}

/// `T` into itself, without going through `From` (which would also be fine, but this
/// keeps the identity obvious).
macro_rules! widen_identity {
    ($($T:ty),+) => {$(
        impl Widen<$T> for $T {
            #[inline]
            fn widen(self) -> $T {
                self
            }
        }
    )+};
    (lanes $($L:ident),+) => {$(
        impl<const W: usize> Widen<$L<W>> for $L<W> {
            #[inline]
            fn widen(self) -> $L<W> {
                self
            }
        }
    )+};
}

widen_identity!(f32, i32, u32, bool, Vec2, Vec3, Vec4, Mat3, Mat4, ());
widen_identity!(lanes F32xN, I32xN, U32xN, BoolxN, Vec2xN, Vec3xN, Vec4xN, Mat3xN, Mat4xN);

widen_impls! {
    f32 => F32xN<W>, Vec2xN<W>, Vec3xN<W>, Vec4xN<W>;
    F32xN<W> => Vec2xN<W>, Vec3xN<W>, Vec4xN<W>;
    i32 => I32xN<W>;
    u32 => U32xN<W>;
    bool => BoolxN<W>;
    Vec2 => Vec2xN<W>;
    Vec3 => Vec3xN<W>;
    Vec4 => Vec4xN<W>;
    Mat3 => Mat3xN<W>;
    Mat4 => Mat4xN<W>;
}

impl Widen<Vec2> for f32 {
    #[inline]
    fn widen(self) -> Vec2 {
        Vec2::splat(self)
    }
}

impl Widen<Vec3> for f32 {
    #[inline]
    fn widen(self) -> Vec3 {
        Vec3::splat(self)
    }
}

impl Widen<Vec4> for f32 {
    #[inline]
    fn widen(self) -> Vec4 {
        Vec4::splat(self)
    }
}

/// The common type of two operands, as WGSL forms it for a binary operation: lanes if
/// either side is lanes, the vector if one side is a vector and the other a scalar of
/// the same uniformity or less (`Vec3` with [`F32x4`](super::F32x4) gives [`Vec3x4`](super::Vec3x4)).
pub trait Join<B> {
    /// The common type.
    type Out;
    /// Both operands converted to the common type.
    fn join(self, b: B) -> (Self::Out, Self::Out);
}

macro_rules! join_impls {
    ($($A:ty, $B:ty => $Out:ty);+ $(;)?) => {$(
        impl Join<$B> for $A {
            type Out = $Out;
            #[inline]
            fn join(self, b: $B) -> ($Out, $Out) {
                (Widen::<$Out>::widen(self), Widen::<$Out>::widen(b))
            }
        }
    )+};
    (lanes $($A:ty, $B:ty => $Out:ty);+ $(;)?) => {$(
        impl<const W: usize> Join<$B> for $A {
            type Out = $Out;
            #[inline]
            fn join(self, b: $B) -> ($Out, $Out) {
                (Widen::<$Out>::widen(self), Widen::<$Out>::widen(b))
            }
        }
    )+};
}

/// Two scalars of one type (`f32`, `i32`, `u32`, `bool`) join through a single blanket
/// impl, so `min(i, 2)` has a known type (that of `i`) even while `i` is an untyped
/// integer, and a cast of it to `f32` leaves later float literals inferring as `f32`.
impl<T: ScalarEq> Join<T> for T {
    type Out = T;
    #[inline]
    fn join(self, b: T) -> (T, T) {
        (self, b)
    }
}

/// A uniform type and its lanes: any pair with lanes → lanes.
macro_rules! join_lanes {
    ($($U:ty, $L:ty);+ $(;)?) => {$(
        join_impls! {
            lanes
            $U, $L => $L;
            $L, $U => $L;
            $L, $L => $L;
        }
    )+};
}

join_lanes! {
    f32, F32xN<W>;
    i32, I32xN<W>;
    u32, U32xN<W>;
    bool, BoolxN<W>;
    Vec2, Vec2xN<W>;
    Vec3, Vec3xN<W>;
    Vec4, Vec4xN<W>;
    Mat3, Mat3xN<W>;
    Mat4, Mat4xN<W>;
}

join_impls! {
    Vec2, Vec2 => Vec2;
    Vec3, Vec3 => Vec3;
    Vec4, Vec4 => Vec4;
    Mat3, Mat3 => Mat3;
    Mat4, Mat4 => Mat4;
}

join_impls! { (), () => () }

/// A float vector with a float scalar: the scalar is broadcast.
macro_rules! join_broadcast {
    ($($V:ty, $VL:ty);+ $(;)?) => {$(
        join_impls! {
            $V, f32 => $V;
            f32, $V => $V;
        }
        join_impls! {
            lanes
            $V, F32xN<W> => $VL;
            F32xN<W>, $V => $VL;
            $VL, f32 => $VL;
            f32, $VL => $VL;
            $VL, F32xN<W> => $VL;
            F32xN<W>, $VL => $VL;
        }
    )+};
}

join_broadcast! {
    Vec2, Vec2xN<W>;
    Vec3, Vec3xN<W>;
    Vec4, Vec4xN<W>;
}

/// The common type of three operands (`clamp(v, 0.0, 1.0)`, `mix(a, b, t)`).
pub trait Join3<B, C> {
    /// The common type.
    type Out;
    /// All three operands converted to the common type.
    fn join3(self, b: B, c: C) -> (Self::Out, Self::Out, Self::Out);
}

impl<A, B, C> Join3<B, C> for A
where
    A: Join<B>,
    A::Out: Join<C>,
    C: Copy,
{
    type Out = <A::Out as Join<C>>::Out;
    #[inline]
    fn join3(self, b: B, c: C) -> (Self::Out, Self::Out, Self::Out) {
        let (a, b) = self.join(b);
        let (a, c2) = a.join(c);
        let (b, _) = b.join(c);
        (a, b, c2)
    }
}

/// The common type of four operands (`vec4(x, y, z, w)`).
pub trait Join4<B, C, D> {
    /// The common type.
    type Out;
    /// All four operands converted to the common type.
    fn join4(self, b: B, c: C, d: D) -> (Self::Out, Self::Out, Self::Out, Self::Out);
}

impl<A, B, C, D> Join4<B, C, D> for A
where
    A: Join3<B, C>,
    A::Out: Join<D>,
    D: Copy,
{
    type Out = <A::Out as Join<D>>::Out;
    #[inline]
    fn join4(self, b: B, c: C, d: D) -> (Self::Out, Self::Out, Self::Out, Self::Out) {
        let (a, b, c) = self.join3(b, c);
        let (a, d2) = a.join(d);
        let (b, _) = b.join(d);
        let (c, _) = c.join(d);
        (a, b, c, d2)
    }
}

/// A value as `W` lanes: uniform values are splatted, lanes stay as they are.
pub trait Lift<const W: usize> {
    /// The lane type ([`F32x4`](super::F32x4) for `f32` and for `F32x4` at `W` = 4).
    type Out;
    /// `self` in every lane (or `self` if already lanes).
    fn lift(self) -> Self::Out;
}

macro_rules! lift_impls {
    ($($T:ty => $L:ty),+ $(,)?) => {$(
        impl<const W: usize> Lift<W> for $T {
            type Out = $L;
            #[inline]
            fn lift(self) -> $L {
                <$L>::from(self)
            }
        }
    )+};
}

lift_impls! {
    f32 => F32xN<W>, i32 => I32xN<W>, u32 => U32xN<W>, bool => BoolxN<W>,
    Vec2 => Vec2xN<W>, Vec3 => Vec3xN<W>, Vec4 => Vec4xN<W>, Mat3 => Mat3xN<W>,
    Mat4 => Mat4xN<W>,
}

macro_rules! lift_identity {
    ($($L:ident),+) => {$(
        impl<const W: usize> Lift<W> for $L<W> {
            type Out = $L<W>;
            #[inline]
            fn lift(self) -> $L<W> {
                self
            }
        }
    )+};
}

lift_identity!(F32xN, I32xN, U32xN, BoolxN, Vec2xN, Vec3xN, Vec4xN, Mat3xN, Mat4xN);

impl<const W: usize> Lift<W> for () {
    type Out = ();
    #[inline]
    fn lift(self) {}
}

/// `x` as `W` lanes, so that every local of a twin can take per-lane values later
/// (`lift::<4, _>` in a `quad` twin, `lift::<8, _>` in a `pair` twin).
#[inline]
pub fn lift<const W: usize, T: Lift<W>>(x: T) -> T::Out {
    x.lift()
}

/// Lane-wise choice between two values of `W` lanes.
pub trait Blend<const W: usize>: Copy {
    /// Lane `i` of `if_true` where `mask` lane `i` is true, else lane `i` of `if_false`.
    fn blend(mask: BoolxN<W>, if_true: Self, if_false: Self) -> Self;
}

macro_rules! blend_scalar {
    ($($L:ident),+) => {$(
        impl<const W: usize> Blend<W> for $L<W> {
            #[inline]
            fn blend(mask: BoolxN<W>, t: Self, f: Self) -> Self {
                $L(core::array::from_fn(|i| if mask.0[i] { t.0[i] } else { f.0[i] }))
            }
        }
    )+};
}

blend_scalar!(F32xN, I32xN, U32xN, BoolxN);

macro_rules! blend_fields {
    ($($L:ident { $($c:ident),+ });+ $(;)?) => {$(
        impl<const W: usize> Blend<W> for $L<W> {
            #[inline]
            fn blend(mask: BoolxN<W>, t: Self, f: Self) -> Self {
                $L { $($c: Blend::blend(mask, t.$c, f.$c)),+ }
            }
        }
    )+};
}

blend_fields! {
    Vec2xN { x, y };
    Vec3xN { x, y, z };
    Vec4xN { x, y, z, w };
    Mat3xN { x_axis, y_axis, z_axis };
    Mat4xN { x_axis, y_axis, z_axis, w_axis };
}

impl<const W: usize> Blend<W> for () {
    #[inline]
    fn blend(_: BoolxN<W>, _: (), _: ()) {}
}

/// A branch condition as a mask of `W` lanes: a `bool` is the same for every lane.
pub trait IntoMask<const W: usize>: Copy {
    /// The condition in each lane.
    fn into_mask(self) -> BoolxN<W>;
}

impl<const W: usize> IntoMask<W> for bool {
    #[inline]
    fn into_mask(self) -> BoolxN<W> {
        BoolxN::splat(self)
    }
}

impl<const W: usize> IntoMask<W> for BoolxN<W> {
    #[inline]
    fn into_mask(self) -> BoolxN<W> {
        self
    }
}

/// An assignment under a divergent condition: lanes where `mask` is true take `new`,
/// the others keep `old`. `new` may be uniform or a scalar broadcast into `old`'s vector
/// type (`merge(m, 0.0, v)` for `v: Vec3x4`).
#[inline]
pub fn merge<const W: usize, M: IntoMask<W>, N: Widen<O>, O: Blend<W>>(
    mask: M,
    new: N,
    old: O,
) -> O {
    O::blend(mask.into_mask(), new.widen(), old)
}

/// The condition of an if-expression whose two branches are both evaluated, choosing
/// between two values of the branches' joined type `T`.
pub trait SelectCond<T> {
    /// `T` for a `bool` condition; `T`'s lanes for a [`BoolxN`].
    type Out;
    /// `then_value` where the condition holds, `else_value` elsewhere, lane by lane.
    fn select_if(self, then_value: T, else_value: T) -> Self::Out;
}

impl<T> SelectCond<T> for bool {
    type Out = T;
    #[inline]
    fn select_if(self, then_value: T, else_value: T) -> T {
        if self {
            then_value
        } else {
            else_value
        }
    }
}

impl<const W: usize, T: Lift<W>> SelectCond<T> for BoolxN<W>
where
    T::Out: Blend<W>,
{
    type Out = T::Out;
    #[inline]
    fn select_if(self, then_value: T, else_value: T) -> T::Out {
        Blend::blend(self, then_value.lift(), else_value.lift())
    }
}

/// `if cond { then_value } else { else_value }` with both branches already evaluated:
/// uniform when `cond` and both values are uniform, otherwise lanes picked lane by lane.
///
/// The branches are joined before the condition is looked at, so their literals infer
/// even while the condition's type is still open (`select_if(lt(i, 2), x, 0.5)`).
#[inline]
pub fn select_if<C, A, B>(cond: C, then_value: A, else_value: B) -> C::Out
where
    A: Join<B>,
    C: SelectCond<A::Out>,
{
    let (t, e) = then_value.join(else_value);
    cond.select_if(t, e)
}

/// The value of an `if` decided in Rust (on `#[specialize]` parameters): only the
/// taken branch runs (the other is `None`), and its value is widened to the type both
/// branches join to, so `if fx.halftone { lanes } else { 0.0 }` has one type.
///
/// The branches are plain blocks in the caller, not closures, so they are compiled
/// with the caller (and inlined into a caller built for wider instructions).
#[inline(always)]
pub fn choose<A, B>(pick: bool, then_value: Option<A>, else_value: Option<B>) -> A::Out
where
    A: Join<B> + Widen<<A as Join<B>>::Out>,
    B: Widen<<A as Join<B>>::Out>,
{
    match (pick, then_value, else_value) {
        (true, Some(a), _) => a.widen(),
        (false, _, Some(b)) => b.widen(),
        _ => unreachable!("the taken branch has a value"),
    }
}

/// The mask of a nested branch: the lanes active in `mask` where `cond` also holds.
#[inline]
pub fn mask_and<const W: usize, C: IntoMask<W>>(mask: BoolxN<W>, cond: C) -> BoolxN<W> {
    mask & cond.into_mask()
}

/// The mask of a twin's entry: every lane active (helper lanes included, as on a GPU).
#[inline]
pub fn mask_all<const W: usize>() -> BoolxN<W> {
    BoolxN::splat(true)
}

/// Implements [`Widen`], [`Join`] and [`Blend`] for a struct and its lane twin, so that
/// `merge` and `select_if` accept whole structs as they accept `Vec3`/[`Vec3x4`](super::Vec3x4).
///
/// `lane_struct_impls!(Uniform, UniformLanes { field_a, field_b })` needs
/// `From<Uniform> for UniformLanes` (the splat) and every field of `UniformLanes` to be
/// [`Blend`]; it implements the uniform/lanes pairs of [`Join`] (no broadcasting).
#[macro_export]
macro_rules! lane_struct_impls {
    ($uniform:ty, $lanes:ident { $($field:ident),* $(,)? }) => {
        impl<const W: usize> $crate::dsl::lanes::Blend<W> for $lanes<W> {
            #[inline]
            fn blend(mask: $crate::dsl::lanes::BoolxN<W>, if_true: Self, if_false: Self) -> Self {
                $lanes {
                    $($field: $crate::dsl::lanes::Blend::blend(mask, if_true.$field, if_false.$field),)*
                }
            }
        }
        impl<const W: usize> $crate::dsl::lanes::Widen<$lanes<W>> for $lanes<W> {
            #[inline]
            fn widen(self) -> $lanes<W> {
                self
            }
        }
        impl<const W: usize> $crate::dsl::lanes::Widen<$lanes<W>> for $uniform {
            #[inline]
            fn widen(self) -> $lanes<W> {
                ::core::convert::From::from(self)
            }
        }
        impl $crate::dsl::lanes::Widen<$uniform> for $uniform {
            #[inline]
            fn widen(self) -> $uniform {
                self
            }
        }
        impl $crate::dsl::lanes::Join<$uniform> for $uniform {
            type Out = $uniform;
            #[inline]
            fn join(self, b: $uniform) -> ($uniform, $uniform) {
                (self, b)
            }
        }
        $crate::lane_struct_impls!(@join $uniform, $lanes<W> => $lanes<W>);
        $crate::lane_struct_impls!(@join $lanes<W>, $uniform => $lanes<W>);
        $crate::lane_struct_impls!(@join $lanes<W>, $lanes<W> => $lanes<W>);
    };
    (@join $a:ty, $b:ty => $out:ty) => {
        impl<const W: usize> $crate::dsl::lanes::Join<$b> for $a {
            type Out = $out;
            #[inline]
            fn join(self, b: $b) -> ($out, $out) {
                (
                    $crate::dsl::lanes::Widen::<$out>::widen(self),
                    $crate::dsl::lanes::Widen::<$out>::widen(b),
                )
            }
        }
    };
}

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]
mod tests {
    use super::*;
    use crate::dsl::lanes::{Boolx4, F32x4, I32x4, Vec2x4, Vec3x4};

    const M: Boolx4 = BoolxN([true, false, false, true]);

    #[test]
    fn lift_splats_uniform_and_keeps_lanes() {
        assert_eq!(lift::<4, _>(0.5), F32x4::splat(0.5));
        assert_eq!(lift::<4, _>(3), I32x4::splat(3));
        assert_eq!(lift::<4, _>(Vec3::X), Vec3x4::splat(Vec3::X));
        let x = F32xN([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(lift::<4, _>(x), x);
        assert_eq!(lift::<4, _>(Mat3::IDENTITY).lane(2), Mat3::IDENTITY);
    }

    #[test]
    fn merge_takes_new_where_mask_is_true() {
        let old = F32xN([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(merge(M, 0.0, old), F32xN([0.0, 2.0, 3.0, 0.0]));
        assert_eq!(
            merge(M, F32x4::splat(9.0), old),
            F32xN([9.0, 2.0, 3.0, 9.0])
        );
        assert_eq!(merge(true, 7.0, old), F32x4::splat(7.0));
        assert_eq!(merge(false, 7.0, old), old);
        let v = Vec3x4::splat(Vec3::ONE);
        let r = merge(M, 0.0, v);
        assert_eq!(r.lane(0), Vec3::ZERO);
        assert_eq!(r.lane(1), Vec3::ONE);
        let r = merge(M, old, v);
        assert_eq!(r.lane(3), Vec3::splat(4.0));
        assert_eq!(merge(M, 5, I32x4::splat(1)), I32xN([5, 1, 1, 5]));
    }

    #[test]
    fn select_if_is_uniform_only_for_uniform_inputs() {
        let u: f32 = select_if(true, 1.0, 2.0);
        assert_eq!(u, 1.0);
        let v: Vec3 = select_if(false, Vec3::X, 0.5);
        assert_eq!(v, Vec3::splat(0.5));
        let x = F32xN([1.0, 2.0, 3.0, 4.0]);
        let l: F32x4 = select_if(true, 0.0, x);
        assert_eq!(l, F32x4::splat(0.0));
        assert_eq!(select_if(M, 0.0, x), F32xN([0.0, 2.0, 3.0, 0.0]));
        let w: Vec2x4 = select_if(M, Vec2::X, Vec2::Y);
        assert_eq!(w.lane(0), Vec2::X);
        assert_eq!(w.lane(1), Vec2::Y);
        select_if(M, (), ());
    }

    #[test]
    fn masks_combine() {
        assert_eq!(mask_all::<4>(), Boolx4::splat(true));
        assert_eq!(mask_and(M, true), M);
        assert_eq!(
            mask_and(M, BoolxN([true, true, false, false])),
            BoolxN([true, false, false, false])
        );
    }

    /// What a `quad` twin of this body looks like (loop counter, `as`, early return,
    /// if-expression), written out to pin that the pieces infer together:
    /// `let mut acc = 0.0; for i in 0..3 { acc = acc + i as f32; }
    ///  if x < 0.0 { return -x; } let y = if x > 1.0 { x * 2.0 } else { 0.5 }; acc + y`
    fn twin(x: impl Into<F32x4>) -> F32x4 {
        use crate::dsl::lanes::{cast, gt, lt, or};
        let x: F32x4 = x.into();
        let __m = mask_all::<4>();
        let mut __ret = Default::default();
        let mut __done = Boolx4::splat(false);
        let mut acc = lift::<4, _>(0.0);
        for i in 0..3 {
            let __m = mask_and(__m, !__done);
            acc = merge(__m, acc + cast::<f32, _>(i), acc);
        }
        {
            let __cond = mask_and(__m, lt(x, 0.0));
            let __m = __cond;
            if __m.any() {
                __ret = merge(__m, -x, __ret);
                __done = or(__done, __m);
            }
        }
        let __m = mask_and(__m, !__done);
        let y = lift::<4, _>(select_if(gt(x, 1.0), x * 2.0, 0.5));
        merge(__m, acc + y, __ret)
    }

    #[test]
    fn twin_shaped_code_infers_and_runs_lane_by_lane() {
        let r = twin(F32xN([-2.0, 0.5, 3.0, 1.0]));
        assert_eq!(r, F32xN([2.0, 3.5, 9.0, 3.5]));
        assert_eq!(twin(4.0), F32x4::splat(11.0));
    }

    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Light {
        color: Vec3,
        power: f32,
    }

    #[derive(Clone, Copy, Debug, PartialEq)]
    struct LightLanes<const W: usize = 4> {
        color: Vec3xN<W>,
        power: F32xN<W>,
    }

    impl<const W: usize> From<Light> for LightLanes<W> {
        fn from(l: Light) -> Self {
            LightLanes {
                color: l.color.into(),
                power: l.power.into(),
            }
        }
    }

    impl<const W: usize> Lift<W> for LightLanes<W> {
        type Out = LightLanes<W>;
        fn lift(self) -> LightLanes<W> {
            self
        }
    }

    crate::lane_struct_impls!(Light, LightLanes { color, power });

    #[test]
    fn structs_merge_and_select_like_vectors() {
        let on = Light {
            color: Vec3::ONE,
            power: 2.0,
        };
        let off = LightLanes::from(Light {
            color: Vec3::ZERO,
            power: 0.0,
        });
        let m = merge(M, on, off);
        assert_eq!(m.power, F32xN([2.0, 0.0, 0.0, 2.0]));
        assert_eq!(m.color.lane(3), Vec3::ONE);
        let u: Light = select_if(false, on, on);
        assert_eq!(u, on);
        let s = select_if(M, off, on);
        assert_eq!(s.power, F32xN([0.0, 2.0, 2.0, 0.0]));
    }

    #[test]
    fn join_broadcasts_scalars_and_promotes_uniform_values() {
        let (a, b) = Vec3::X.join(2.0);
        assert_eq!((a, b), (Vec3::X, Vec3::splat(2.0)));
        let (a, b) = F32x4::splat(1.0).join(Vec2::Y);
        assert_eq!(a.lane(3), Vec2::ONE);
        assert_eq!(b.lane(3), Vec2::Y);
        let (a, b, c) = 0.5_f32.join3(Vec4::ONE, F32x4::splat(2.0));
        assert_eq!(
            (a.lane(0), b.lane(1), c.lane(2)),
            (Vec4::splat(0.5), Vec4::ONE, Vec4::splat(2.0))
        );
    }
}
