//! Lane types: the values of a 2x2 pixel quad in structure-of-arrays form.
//!
//! A `#[shader]` function's `quad` twin runs its body once for the four pixels of a quad,
//! the way a GPU runs fragments, so derivatives are differences between lanes. Each lane
//! type holds four values of one uniform type: [`F32x4`] for `f32`, [`Vec3x4`] for `Vec3`
//! (fields `x`, `y`, `z` of type [`F32x4`], so `v.x` and swizzles read the same as with
//! glam), and so on.
//!
//! Lane order is the WGSL/Vulkan quad order: 0 upper-left, 1 upper-right, 2 lower-left,
//! 3 lower-right.
//!
//! The twin's body is the same text as the scalar function, so every operator works for
//! any mix of uniform values (`f32`, `Vec3`, literals) and lane values; the functions
//! here ([`lt`], [`and`], [`cast`], [`lift`], [`merge`], [`select_if`], ...) stand in for
//! the syntax that cannot be overloaded (comparisons, `&&`, `as`, control flow).

mod compare;
mod control;
mod ops;

pub use compare::*;
pub use control::*;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// The lane type of a value type: `Lanes<f32> = F32x4`, `Lanes<Vec3> = Vec3x4`, and
/// `Lanes<F32x4> = F32x4` (idempotent), so a `quad` twin can name its parameter types
/// without knowing whether they were already lanes.
#[diagnostic::on_unimplemented(
    message = "`{Self}` is not a type shader code can use",
    label = "not declared to the DSL",
    note = "declare structs with #[derive(ShaderIo)] (stage inputs/outputs) or #[derive(Uniform)] (uniform blocks)"
)]
pub trait HasLanes {
    /// Four of `Self`, one per pixel of a quad.
    type Lanes;
}

/// Shorthand for [`HasLanes::Lanes`].
pub type Lanes<T> = <T as HasLanes>::Lanes;

/// Four `f32`, one per pixel of a quad.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct F32x4(pub [f32; 4]);

/// Four `i32`, one per pixel of a quad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(C)]
pub struct I32x4(pub [i32; 4]);

/// Four `u32`, one per pixel of a quad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(C)]
pub struct U32x4(pub [u32; 4]);

/// Four `bool`, one per pixel of a quad: the result of a comparison on lanes, and the
/// mask of the pixels that take a divergent branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(C)]
pub struct Boolx4(pub [bool; 4]);

/// Four `Vec2` in structure-of-arrays form.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vec2x4 {
    /// The `x` components of the four lanes.
    pub x: F32x4,
    /// The `y` components of the four lanes.
    pub y: F32x4,
}

/// Four `Vec3` in structure-of-arrays form.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vec3x4 {
    /// The `x` components of the four lanes.
    pub x: F32x4,
    /// The `y` components of the four lanes.
    pub y: F32x4,
    /// The `z` components of the four lanes.
    pub z: F32x4,
}

/// Four `Vec4` in structure-of-arrays form.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vec4x4 {
    /// The `x` components of the four lanes.
    pub x: F32x4,
    /// The `y` components of the four lanes.
    pub y: F32x4,
    /// The `z` components of the four lanes.
    pub z: F32x4,
    /// The `w` components of the four lanes.
    pub w: F32x4,
}

/// Four `Mat3`, column-major like glam.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Mat3x4 {
    /// The first columns of the four lanes.
    pub x_axis: Vec3x4,
    /// The second columns of the four lanes.
    pub y_axis: Vec3x4,
    /// The third columns of the four lanes.
    pub z_axis: Vec3x4,
}

/// Four `Mat4`, column-major like glam.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Mat4x4 {
    /// The first columns of the four lanes.
    pub x_axis: Vec4x4,
    /// The second columns of the four lanes.
    pub y_axis: Vec4x4,
    /// The third columns of the four lanes.
    pub z_axis: Vec4x4,
    /// The fourth columns of the four lanes.
    pub w_axis: Vec4x4,
}

/// Conversions and per-lane access shared by every lane type.
macro_rules! lane_basics {
    ($L:ident, $T:ty) => {
        impl $L {
            /// Builds the lanes from `f(0)..f(3)`, called once per lane in lane order.
            #[inline]
            pub fn from_fn(f: impl FnMut(usize) -> $T) -> Self {
                Self::from(core::array::from_fn::<$T, 4, _>(f))
            }
        }

        impl From<$T> for $L {
            /// All four lanes set to the same value (a uniform value seen as a quad).
            #[inline]
            fn from(v: $T) -> Self {
                Self::splat(v)
            }
        }

        impl HasLanes for $T {
            type Lanes = $L;
        }

        impl HasLanes for $L {
            type Lanes = $L;
        }
    };
}

macro_rules! scalar_lanes {
    ($L:ident, $T:ty) => {
        impl $L {
            /// All four lanes set to `v`.
            #[inline]
            pub const fn splat(v: $T) -> Self {
                Self([v; 4])
            }

            /// The value of lane `i` (0 upper-left, 1 upper-right, 2 lower-left,
            /// 3 lower-right). Panics if `i > 3`.
            #[inline]
            pub fn lane(self, i: usize) -> $T {
                self.0[i]
            }

            /// Applies `f` to each lane.
            ///
            /// The four calls are written out (not `array::map`), so that a large `f`
            /// is inlined four times side by side and vectorized, rather than called
            /// through the array machinery once per lane.
            #[inline(always)]
            pub fn map(self, f: impl Fn($T) -> $T) -> Self {
                let [a0, a1, a2, a3] = self.0;
                Self([f(a0), f(a1), f(a2), f(a3)])
            }

            /// Combines lane `i` of `self` with lane `i` of `b` (written out, as
            /// [`Self::map`] is).
            #[inline(always)]
            pub fn zip(self, b: Self, f: impl Fn($T, $T) -> $T) -> Self {
                let ([a0, a1, a2, a3], [b0, b1, b2, b3]) = (self.0, b.0);
                Self([f(a0, b0), f(a1, b1), f(a2, b2), f(a3, b3)])
            }

            /// Combines lane `i` of `self`, `b` and `c` (written out, as [`Self::map`] is).
            #[inline(always)]
            pub fn zip3(self, b: Self, c: Self, f: impl Fn($T, $T, $T) -> $T) -> Self {
                let ([a0, a1, a2, a3], [b0, b1, b2, b3]) = (self.0, b.0);
                let [c0, c1, c2, c3] = c.0;
                Self([f(a0, b0, c0), f(a1, b1, c1), f(a2, b2, c2), f(a3, b3, c3)])
            }
        }

        impl From<[$T; 4]> for $L {
            #[inline]
            fn from(v: [$T; 4]) -> Self {
                Self(v)
            }
        }

        impl From<$L> for [$T; 4] {
            #[inline]
            fn from(v: $L) -> Self {
                v.0
            }
        }

        lane_basics!($L, $T);
    };
}

scalar_lanes!(F32x4, f32);
scalar_lanes!(I32x4, i32);
scalar_lanes!(U32x4, u32);
scalar_lanes!(Boolx4, bool);

impl Boolx4 {
    /// True if any lane is true.
    #[inline]
    pub fn any(self) -> bool {
        self.0.iter().any(|&b| b)
    }

    /// True if every lane is true.
    #[inline]
    pub fn all(self) -> bool {
        self.0.iter().all(|&b| b)
    }
}

impl F32x4 {
    /// Horizontal difference within each row, fine form: lanes 0 and 1 get `P1 - P0`,
    /// lanes 2 and 3 get `P3 - P2`.
    #[inline]
    pub fn ddx_fine(self) -> Self {
        let [p0, p1, p2, p3] = self.0;
        Self([p1 - p0, p1 - p0, p3 - p2, p3 - p2])
    }

    /// Vertical difference within each column, fine form: lanes 0 and 2 get `P2 - P0`,
    /// lanes 1 and 3 get `P3 - P1`.
    #[inline]
    pub fn ddy_fine(self) -> Self {
        let [p0, p1, p2, p3] = self.0;
        Self([p2 - p0, p3 - p1, p2 - p0, p3 - p1])
    }

    /// Horizontal difference, coarse form: `P1 - P0` (P0's row) in all lanes.
    #[inline]
    pub fn ddx_coarse(self) -> Self {
        let [p0, p1, _, _] = self.0;
        Self::splat(p1 - p0)
    }

    /// Vertical difference, coarse form: `P2 - P0` (P0's column) in all lanes.
    #[inline]
    pub fn ddy_coarse(self) -> Self {
        let [p0, _, p2, _] = self.0;
        Self::splat(p2 - p0)
    }
}

macro_rules! vector_lanes {
    ($L:ident, $T:ident, $($c:ident),+) => {
        impl $L {
            /// Lanes from their components.
            #[inline]
            pub const fn new($($c: F32x4),+) -> Self {
                Self { $($c),+ }
            }

            /// All four lanes set to `v`.
            #[inline]
            pub fn splat(v: $T) -> Self {
                Self { $($c: F32x4::splat(v.$c)),+ }
            }

            /// The value of lane `i` (0 upper-left, 1 upper-right, 2 lower-left,
            /// 3 lower-right). Panics if `i > 3`.
            #[inline]
            pub fn lane(self, i: usize) -> $T {
                $T::new($(self.$c.0[i]),+)
            }
        }

        impl From<[$T; 4]> for $L {
            #[inline]
            fn from(v: [$T; 4]) -> Self {
                Self { $($c: F32x4(v.map(|e| e.$c))),+ }
            }
        }

        impl From<$L> for [$T; 4] {
            #[inline]
            fn from(v: $L) -> Self {
                core::array::from_fn(|i| v.lane(i))
            }
        }

        lane_basics!($L, $T);
    };
}

vector_lanes!(Vec2x4, Vec2, x, y);
vector_lanes!(Vec3x4, Vec3, x, y, z);
vector_lanes!(Vec4x4, Vec4, x, y, z, w);

macro_rules! matrix_lanes {
    ($L:ident, $T:ident, $V:ident, $($c:ident),+) => {
        impl $L {
            /// Lanes from their columns.
            #[inline]
            pub const fn from_cols($($c: $V),+) -> Self {
                Self { $($c),+ }
            }

            /// All four lanes set to `m`.
            #[inline]
            pub fn splat(m: $T) -> Self {
                Self { $($c: $V::splat(m.$c)),+ }
            }

            /// The value of lane `i` (0 upper-left, 1 upper-right, 2 lower-left,
            /// 3 lower-right). Panics if `i > 3`.
            #[inline]
            pub fn lane(self, i: usize) -> $T {
                $T::from_cols($(self.$c.lane(i)),+)
            }
        }

        impl From<[$T; 4]> for $L {
            #[inline]
            fn from(m: [$T; 4]) -> Self {
                Self { $($c: $V::from(m.map(|e| e.$c))),+ }
            }
        }

        impl From<$L> for [$T; 4] {
            #[inline]
            fn from(m: $L) -> Self {
                core::array::from_fn(|i| m.lane(i))
            }
        }

        lane_basics!($L, $T);
    };
}

matrix_lanes!(Mat3x4, Mat3, Vec3x4, x_axis, y_axis, z_axis);
matrix_lanes!(Mat4x4, Mat4, Vec4x4, x_axis, y_axis, z_axis, w_axis);

// Swizzle methods (`xy`, `zyx`, `xxxx`, `with_xz`, ...) with glam's names and results,
// generated by build.rs so that all 2-, 3- and 4-letter combinations exist.
include!(concat!(env!("OUT_DIR"), "/swizzles.rs"));

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]
mod tests {
    use super::*;
    use glam::{Vec2Swizzles, Vec3Swizzles, Vec4Swizzles};

    #[test]
    fn lanes_of_is_idempotent() {
        fn same<T>(_: T, _: T) {}
        same::<Lanes<f32>>(F32x4::default(), F32x4::default());
        same::<Lanes<Lanes<Vec3>>>(Vec3x4::default(), Vec3x4::default());
        same::<Lanes<Mat4>>(Mat4x4::default(), Mat4x4::default());
        same::<Lanes<bool>>(Boolx4::default(), Boolx4::default());
    }

    #[test]
    fn conversions_round_trip() {
        let a: [f32; 4] = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(<[f32; 4]>::from(F32x4::from(a)), a);
        let vs = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE];
        let l = Vec3x4::from(vs);
        assert_eq!(l.y, F32x4([0.0, 1.0, 0.0, 1.0]));
        let back: [Vec3; 4] = l.into();
        assert_eq!(back, vs);
        assert_eq!(Vec3x4::from_fn(|i| vs[i]), l);
        assert_eq!(Vec4x4::from(Vec4::W).lane(3), Vec4::W);
        assert_eq!(I32x4::from(7), I32x4([7; 4]));
        assert_eq!(
            Boolx4::from_fn(|i| i % 2 == 0),
            Boolx4([true, false, true, false])
        );
        let m = Mat4x4::from_fn(|i| Mat4::from_scale(Vec3::splat(i as f32)));
        assert_eq!(m.lane(2), Mat4::from_scale(Vec3::splat(2.0)));
        assert_eq!(<[Mat4; 4]>::from(m)[1], Mat4::from_scale(Vec3::ONE));
    }

    #[test]
    fn boolx4_any_all() {
        assert!(Boolx4([false, false, true, false]).any());
        assert!(!Boolx4::splat(false).any());
        assert!(Boolx4::splat(true).all());
        assert!(!Boolx4([true, true, false, true]).all());
    }

    #[test]
    fn swizzles_match_glam() {
        let vs = [
            Vec4::new(1.0, 2.0, 3.0, 4.0),
            Vec4::new(-1.0, -2.0, -3.0, -4.0),
            Vec4::new(0.5, 0.25, 0.125, 0.0625),
            Vec4::new(9.0, 8.0, 7.0, 6.0),
        ];
        let v4 = Vec4x4::from(vs);
        let v3 = Vec3x4::from(vs.map(|v| v.truncate()));
        let v2 = Vec2x4::from(vs.map(|v| v.truncate().truncate()));
        for i in 0..4 {
            let (a, b, c) = (vs[i], vs[i].truncate(), vs[i].truncate().truncate());
            assert_eq!(v4.wzyx().lane(i), a.wzyx());
            assert_eq!(v4.xyz().lane(i), a.xyz());
            assert_eq!(v4.zw().lane(i), a.zw());
            assert_eq!(v4.xxwy().lane(i), a.xxwy());
            assert_eq!(v3.zyx().lane(i), b.zyx());
            assert_eq!(v3.xy().lane(i), b.xy());
            assert_eq!(v3.zzzz().lane(i), b.zzzz());
            assert_eq!(v2.yx().lane(i), c.yx());
            assert_eq!(v2.xyy().lane(i), c.xyy());
            assert_eq!(v3.with_zx(v2).lane(i), b.with_zx(c));
            assert_eq!(v4.with_ywz(v3).lane(i), a.with_ywz(b));
        }
    }

    #[test]
    fn fine_and_coarse_differences_follow_quad_layout() {
        let p = F32x4([1.0, 3.0, 10.0, 20.0]);
        assert_eq!(p.ddx_fine(), F32x4([2.0, 2.0, 10.0, 10.0]));
        assert_eq!(p.ddy_fine(), F32x4([9.0, 17.0, 9.0, 17.0]));
        assert_eq!(p.ddx_coarse(), F32x4::splat(2.0));
        assert_eq!(p.ddy_coarse(), F32x4::splat(9.0));
    }
}
