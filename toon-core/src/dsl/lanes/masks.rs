//! Per-component masks: what a vector comparison gives (`less_than(a, b)` and its kin)
//! and what `select` takes to choose component by component.
//!
//! A uniform mask is glam's `BVec2`, `BVec3` or `BVec4`; its lanes ([`BVec3xN`], ...)
//! hold one [`BoolxN`] per component, the way [`Vec3xN`] holds one
//! [`F32xN`](super::F32xN) per component. Comparisons are ordered, as WGSL's: a
//! component is false wherever either side is NaN.

use glam::{BVec2, BVec3, BVec4, Vec2, Vec3, Vec4};

use super::{Blend, BoolxN, Compare, HasLanes, Lift, SelectCond, Vec2xN, Vec3xN, Vec4xN, Widen};

/// Componentwise ordered comparisons of vectors, giving a mask per component (a `BVec3`
/// for `Vec3` operands, a [`BVec3xN`] once either side is lanes). The other side may be
/// a scalar, which counts for every component.
#[diagnostic::on_unimplemented(
    message = "`less_than` and its kin compare vectors component by component, not `{Self}` with `{B}`",
    label = "not a vector comparison",
    note = "compare scalars with `<`, `<=`, `>` and `>=`; compare two vectors of the same size (or a vector with an f32)"
)]
pub trait CompareEach<B> {
    /// The mask: one `bool` per component, per lane for lanes.
    type Mask;
    /// `self < b` per component.
    fn each_lt(self, b: B) -> Self::Mask;
    /// `self <= b` per component.
    fn each_le(self, b: B) -> Self::Mask;
    /// `self > b` per component.
    fn each_gt(self, b: B) -> Self::Mask;
    /// `self >= b` per component.
    fn each_ge(self, b: B) -> Self::Mask;
}

macro_rules! masks {
    ($($M:ident: $Q:ident, $P:ident, $B:ident, $V:ident, $VL:ident { $($c:ident),+ });+ $(;)?) => {$(
        #[doc = concat!("`W` `", stringify!($B), "` in structure-of-arrays form: the mask of a comparison of [`", stringify!($VL), "`] lanes.")]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
        pub struct $M<const W: usize> {
            $(
                #[doc = concat!("The `", stringify!($c), "` components of the lanes.")]
                pub $c: BoolxN<W>,
            )+
        }

        #[doc = concat!("Four `", stringify!($B), "`, one per pixel of a quad.")]
        pub type $Q = $M<4>;
        #[doc = concat!("Eight `", stringify!($B), "`, one per pixel of two quads.")]
        pub type $P = $M<8>;

        impl<const W: usize> $M<W> {
            /// Every lane set to `v`.
            #[inline]
            pub fn splat(v: $B) -> Self {
                Self { $($c: BoolxN::splat(v.$c)),+ }
            }

            /// The value of lane `i`. Panics if `i >= W`.
            #[inline]
            pub fn lane(self, i: usize) -> $B {
                $B::new($(self.$c.0[i]),+)
            }
        }

        impl<const W: usize> From<$B> for $M<W> {
            /// Every lane set to the same mask (a uniform mask seen as lanes).
            #[inline]
            fn from(v: $B) -> Self {
                Self::splat(v)
            }
        }

        impl<const W: usize> From<[$B; W]> for $M<W> {
            #[inline]
            fn from(v: [$B; W]) -> Self {
                Self { $($c: BoolxN(v.map(|m| m.$c))),+ }
            }
        }

        impl<const W: usize> From<$M<W>> for [$B; W] {
            #[inline]
            fn from(v: $M<W>) -> Self {
                core::array::from_fn(|i| v.lane(i))
            }
        }

        impl<const W: usize> HasLanes<W> for $B {
            type Lanes = $M<W>;
        }

        impl<const W: usize> HasLanes<W> for $M<W> {
            type Lanes = $M<W>;
        }

        impl<const W: usize> Lift<W> for $B {
            type Out = $M<W>;
            #[inline]
            fn lift(self) -> $M<W> {
                $M::splat(self)
            }
        }

        impl<const W: usize> Lift<W> for $M<W> {
            type Out = $M<W>;
            #[inline]
            fn lift(self) -> $M<W> {
                self
            }
        }

        impl<const W: usize> Blend<W> for $M<W> {
            #[inline]
            fn blend(mask: BoolxN<W>, t: Self, f: Self) -> Self {
                $M { $($c: Blend::blend(mask, t.$c, f.$c)),+ }
            }
        }

        // `select(f, t, mask)`: component `c` of `t` where the mask's `c` holds.
        impl SelectCond<$V> for $B {
            type Out = $V;
            #[inline]
            fn select_if(self, t: $V, f: $V) -> $V {
                $V::new($(if self.$c { t.$c } else { f.$c }),+)
            }
        }

        impl<const W: usize> SelectCond<$VL<W>> for $B {
            type Out = $VL<W>;
            #[inline]
            fn select_if(self, t: $VL<W>, f: $VL<W>) -> $VL<W> {
                $M::<W>::splat(self).select_if(t, f)
            }
        }

        impl<const W: usize> SelectCond<$V> for $M<W> {
            type Out = $VL<W>;
            #[inline]
            fn select_if(self, t: $V, f: $V) -> $VL<W> {
                self.select_if($VL::<W>::splat(t), $VL::<W>::splat(f))
            }
        }

        impl<const W: usize> SelectCond<$VL<W>> for $M<W> {
            type Out = $VL<W>;
            #[inline]
            fn select_if(self, t: $VL<W>, f: $VL<W>) -> $VL<W> {
                $VL { $($c: Blend::blend(self.$c, t.$c, f.$c)),+ }
            }
        }

        // Uniform vectors: with a vector or a scalar.
        impl CompareEach<$V> for $V {
            type Mask = $B;
            #[inline]
            fn each_lt(self, b: $V) -> $B { $B::new($(self.$c < b.$c),+) }
            #[inline]
            fn each_le(self, b: $V) -> $B { $B::new($(self.$c <= b.$c),+) }
            #[inline]
            fn each_gt(self, b: $V) -> $B { $B::new($(self.$c > b.$c),+) }
            #[inline]
            fn each_ge(self, b: $V) -> $B { $B::new($(self.$c >= b.$c),+) }
        }

        impl CompareEach<f32> for $V {
            type Mask = $B;
            #[inline]
            fn each_lt(self, b: f32) -> $B { self.each_lt($V::splat(b)) }
            #[inline]
            fn each_le(self, b: f32) -> $B { self.each_le($V::splat(b)) }
            #[inline]
            fn each_gt(self, b: f32) -> $B { self.each_gt($V::splat(b)) }
            #[inline]
            fn each_ge(self, b: f32) -> $B { self.each_ge($V::splat(b)) }
        }

        // Lanes with anything that widens to the same lanes (lanes, a uniform vector,
        // a scalar or scalar lanes).
        impl<const W: usize, B: Widen<$VL<W>>> CompareEach<B> for $VL<W> {
            type Mask = $M<W>;
            #[inline]
            fn each_lt(self, b: B) -> $M<W> {
                let b: $VL<W> = b.widen();
                $M { $($c: self.$c.cmp_lt(b.$c)),+ }
            }
            #[inline]
            fn each_le(self, b: B) -> $M<W> {
                let b: $VL<W> = b.widen();
                $M { $($c: self.$c.cmp_le(b.$c)),+ }
            }
            #[inline]
            fn each_gt(self, b: B) -> $M<W> {
                let b: $VL<W> = b.widen();
                $M { $($c: self.$c.cmp_gt(b.$c)),+ }
            }
            #[inline]
            fn each_ge(self, b: B) -> $M<W> {
                let b: $VL<W> = b.widen();
                $M { $($c: self.$c.cmp_ge(b.$c)),+ }
            }
        }

        // A uniform vector with lanes.
        impl<const W: usize> CompareEach<$VL<W>> for $V {
            type Mask = $M<W>;
            #[inline]
            fn each_lt(self, b: $VL<W>) -> $M<W> { $VL::<W>::splat(self).each_lt(b) }
            #[inline]
            fn each_le(self, b: $VL<W>) -> $M<W> { $VL::<W>::splat(self).each_le(b) }
            #[inline]
            fn each_gt(self, b: $VL<W>) -> $M<W> { $VL::<W>::splat(self).each_gt(b) }
            #[inline]
            fn each_ge(self, b: $VL<W>) -> $M<W> { $VL::<W>::splat(self).each_ge(b) }
        }
    )+};
}

masks! {
    BVec2xN: BVec2x4, BVec2x8, BVec2, Vec2, Vec2xN { x, y };
    BVec3xN: BVec3x4, BVec3x8, BVec3, Vec3, Vec3xN { x, y, z };
    BVec4xN: BVec4x4, BVec4x8, BVec4, Vec4, Vec4xN { x, y, z, w };
}

#[cfg(test)]
mod tests {
    use super::super::F32xN;
    use super::*;

    #[test]
    fn uniform_comparisons_are_per_component_and_false_for_nan() {
        let a = Vec3::new(0.25, 0.5, f32::NAN);
        assert_eq!(a.each_le(0.5), BVec3::new(true, true, false));
        assert_eq!(a.each_gt(0.5), BVec3::new(false, false, false));
        assert_eq!(
            a.each_lt(Vec3::new(0.5, 0.5, 1.0)),
            BVec3::new(true, false, false)
        );
        assert_eq!(
            Vec4::ONE.each_ge(Vec4::new(1.0, 2.0, 0.0, 1.0)),
            BVec4::new(true, false, true, true)
        );
    }

    #[test]
    fn select_picks_each_component() {
        let m = BVec3::new(true, false, true);
        assert_eq!(m.select_if(Vec3::ONE, Vec3::ZERO), Vec3::new(1.0, 0.0, 1.0));
        assert_eq!(
            BVec2::new(false, true).select_if(Vec2::ONE, Vec2::ZERO),
            Vec2::new(0.0, 1.0)
        );
    }

    #[test]
    fn lanes_compare_and_select_lane_by_lane_and_component_by_component() {
        let v = Vec3xN::<4> {
            x: F32xN([0.0, 1.0, 0.4, f32::NAN]),
            y: F32xN::splat(0.6),
            z: F32xN([0.5, 0.5, 0.5, 0.5]),
        };
        let m = v.each_le(0.5);
        assert_eq!(m.x, BoolxN([true, false, true, false]));
        assert_eq!(m.y, BoolxN::splat(false));
        assert_eq!(m.z, BoolxN::splat(true));
        assert_eq!(m.lane(0), BVec3::new(true, false, true));
        let picked = m.select_if(Vec3::ONE, Vec3::ZERO);
        assert_eq!(picked.lane(1), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(picked.lane(2), Vec3::new(1.0, 0.0, 1.0));
        // A uniform vector against lanes gives lanes too.
        assert_eq!(
            Vec3::splat(0.5).each_lt(v).lane(1),
            BVec3::new(true, true, false)
        );
    }
}
