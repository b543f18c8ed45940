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
mod masks;
mod ops;

pub use compare::*;
pub use control::*;
pub use masks::*;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// The lane type of a value type at width `W`: `Lanes<f32> = F32x4`,
/// `Lanes<Vec3, 8> = Vec3x8`, and `Lanes<F32x4> = F32x4` (idempotent), so a twin can name
/// its parameter types without knowing whether they were already lanes.
#[diagnostic::on_unimplemented(
    message = "`{Self}` is not a type shader code can use",
    label = "not declared to the DSL",
    note = "declare structs with #[derive(ShaderIo)] (stage inputs/outputs) or #[derive(Uniform)] (uniform blocks)"
)]
pub trait HasLanes<const W: usize = 4> {
    /// `W` of `Self`, one per pixel: one quad (`W` = 4) or two (`W` = 8).
    type Lanes;
}

/// Shorthand for [`HasLanes::Lanes`]; the width is a quad's four lanes unless given.
pub type Lanes<T, const W: usize = 4> = <T as HasLanes<W>>::Lanes;

/// `W` `f32`, one per pixel: [`F32x4`] for a quad, [`F32x8`] for two.
///
/// Every lane type has this form: `W` values of one uniform type, lane `i` of a quad
/// group in `4 * q + i`, so that derivatives are differences inside each group of four.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct F32xN<const W: usize>(pub [f32; W]);

/// `W` `i32`, one per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(C)]
pub struct I32xN<const W: usize>(pub [i32; W]);

/// `W` `u32`, one per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(C)]
pub struct U32xN<const W: usize>(pub [u32; W]);

/// `W` `bool`, one per pixel: the result of a comparison on lanes, and the mask of the
/// pixels that take a divergent branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(C)]
pub struct BoolxN<const W: usize>(pub [bool; W]);

/// `W` `Vec2` in structure-of-arrays form.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vec2xN<const W: usize> {
    /// The `x` components of the lanes.
    pub x: F32xN<W>,
    /// The `y` components of the lanes.
    pub y: F32xN<W>,
}

/// `W` `Vec3` in structure-of-arrays form.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vec3xN<const W: usize> {
    /// The `x` components of the lanes.
    pub x: F32xN<W>,
    /// The `y` components of the lanes.
    pub y: F32xN<W>,
    /// The `z` components of the lanes.
    pub z: F32xN<W>,
}

/// `W` `Vec4` in structure-of-arrays form.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vec4xN<const W: usize> {
    /// The `x` components of the lanes.
    pub x: F32xN<W>,
    /// The `y` components of the lanes.
    pub y: F32xN<W>,
    /// The `z` components of the lanes.
    pub z: F32xN<W>,
    /// The `w` components of the lanes.
    pub w: F32xN<W>,
}

/// `W` `Mat3`, column-major like glam.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Mat3xN<const W: usize> {
    /// The first columns of the lanes.
    pub x_axis: Vec3xN<W>,
    /// The second columns of the lanes.
    pub y_axis: Vec3xN<W>,
    /// The third columns of the lanes.
    pub z_axis: Vec3xN<W>,
}

/// `W` `Mat4`, column-major like glam.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Mat4xN<const W: usize> {
    /// The first columns of the lanes.
    pub x_axis: Vec4xN<W>,
    /// The second columns of the lanes.
    pub y_axis: Vec4xN<W>,
    /// The third columns of the lanes.
    pub z_axis: Vec4xN<W>,
    /// The fourth columns of the lanes.
    pub w_axis: Vec4xN<W>,
}

/// The lane types of one quad (four lanes) and of two quads (eight lanes).
macro_rules! widths {
    ($($N:ident: $Q:ident, $P:ident, $what:literal);+ $(;)?) => {$(
        #[doc = concat!("Four ", $what, ", one per pixel of a quad.")]
        pub type $Q = $N<4>;
        #[doc = concat!("Eight ", $what, ", one per pixel of two quads.")]
        pub type $P = $N<8>;
    )+};
}

widths! {
    F32xN: F32x4, F32x8, "`f32`";
    I32xN: I32x4, I32x8, "`i32`";
    U32xN: U32x4, U32x8, "`u32`";
    BoolxN: Boolx4, Boolx8, "`bool`";
    Vec2xN: Vec2x4, Vec2x8, "`Vec2`";
    Vec3xN: Vec3x4, Vec3x8, "`Vec3`";
    Vec4xN: Vec4x4, Vec4x8, "`Vec4`";
    Mat3xN: Mat3x4, Mat3x8, "`Mat3`";
    Mat4xN: Mat4x4, Mat4x8, "`Mat4`";
}

/// Conversions and per-lane access shared by every lane type.
macro_rules! lane_basics {
    ($L:ident, $T:ty) => {
        impl<const W: usize> $L<W> {
            /// Builds the lanes from `f(0)..f(W - 1)`, called once per lane in lane order.
            #[inline]
            pub fn from_fn(f: impl FnMut(usize) -> $T) -> Self {
                Self::from(core::array::from_fn::<$T, W, _>(f))
            }
        }

        impl<const W: usize> From<$T> for $L<W> {
            /// Every lane set to the same value (a uniform value seen as lanes).
            #[inline]
            fn from(v: $T) -> Self {
                Self::splat(v)
            }
        }

        impl<const W: usize> HasLanes<W> for $T {
            type Lanes = $L<W>;
        }

        impl<const W: usize> HasLanes<W> for $L<W> {
            type Lanes = $L<W>;
        }
    };
}

macro_rules! scalar_lanes {
    ($L:ident, $T:ty) => {
        impl<const W: usize> $L<W> {
            /// Every lane set to `v`.
            #[inline]
            pub const fn splat(v: $T) -> Self {
                Self([v; W])
            }

            /// The value of lane `i` (in each quad: 0 upper-left, 1 upper-right,
            /// 2 lower-left, 3 lower-right). Panics if `i >= W`.
            #[inline]
            pub fn lane(self, i: usize) -> $T {
                self.0[i]
            }

            /// Applies `f` to each lane.
            ///
            /// A loop over a known number of lanes (not `array::map`), so that a large
            /// `f` is inlined once and the loop vectorized, rather than called through
            /// the array machinery once per lane.
            #[inline(always)]
            pub fn map(self, f: impl Fn($T) -> $T) -> Self {
                let mut out = self.0;
                for i in 0..W {
                    out[i] = f(self.0[i]);
                }
                Self(out)
            }

            /// Combines lane `i` of `self` with lane `i` of `b` (a loop, as in
            /// [`Self::map`]).
            #[inline(always)]
            pub fn zip(self, b: Self, f: impl Fn($T, $T) -> $T) -> Self {
                let mut out = self.0;
                for i in 0..W {
                    out[i] = f(self.0[i], b.0[i]);
                }
                Self(out)
            }

            /// Combines lane `i` of `self`, `b` and `c` (a loop, as in [`Self::map`]).
            #[inline(always)]
            pub fn zip3(self, b: Self, c: Self, f: impl Fn($T, $T, $T) -> $T) -> Self {
                let mut out = self.0;
                for i in 0..W {
                    out[i] = f(self.0[i], b.0[i], c.0[i]);
                }
                Self(out)
            }
        }

        impl<const W: usize> Default for $L<W> {
            #[inline]
            fn default() -> Self {
                Self::splat(<$T>::default())
            }
        }

        impl<const W: usize> From<[$T; W]> for $L<W> {
            #[inline]
            fn from(v: [$T; W]) -> Self {
                Self(v)
            }
        }

        impl<const W: usize> From<$L<W>> for [$T; W] {
            #[inline]
            fn from(v: $L<W>) -> Self {
                v.0
            }
        }

        lane_basics!($L, $T);
    };
}

scalar_lanes!(F32xN, f32);
scalar_lanes!(I32xN, i32);
scalar_lanes!(U32xN, u32);
scalar_lanes!(BoolxN, bool);

impl<const W: usize> BoolxN<W> {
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

impl<const W: usize> F32xN<W> {
    /// `f(p0, p1, p2, p3)` of each quad's four lanes, written to that quad's lanes:
    /// the shape of every derivative.
    #[inline(always)]
    fn per_quad(self, f: impl Fn([f32; 4]) -> [f32; 4]) -> Self {
        const { assert!(W.is_multiple_of(4), "lanes hold whole quads") };
        let mut out = self.0;
        for q in (0..W).step_by(4) {
            let d = f([self.0[q], self.0[q + 1], self.0[q + 2], self.0[q + 3]]);
            out[q..q + 4].copy_from_slice(&d);
        }
        Self(out)
    }

    /// Horizontal difference within each row, fine form: lanes 0 and 1 get `P1 - P0`,
    /// lanes 2 and 3 get `P3 - P2` (of each quad).
    #[inline]
    pub fn ddx_fine(self) -> Self {
        self.per_quad(|[p0, p1, p2, p3]| [p1 - p0, p1 - p0, p3 - p2, p3 - p2])
    }

    /// Vertical difference within each column, fine form: lanes 0 and 2 get `P2 - P0`,
    /// lanes 1 and 3 get `P3 - P1` (of each quad).
    #[inline]
    pub fn ddy_fine(self) -> Self {
        self.per_quad(|[p0, p1, p2, p3]| [p2 - p0, p3 - p1, p2 - p0, p3 - p1])
    }

    /// Horizontal difference, coarse form: `P1 - P0` (P0's row) in all lanes of a quad.
    #[inline]
    pub fn ddx_coarse(self) -> Self {
        self.per_quad(|[p0, p1, _, _]| [p1 - p0; 4])
    }

    /// Vertical difference, coarse form: `P2 - P0` (P0's column) in all lanes of a quad.
    #[inline]
    pub fn ddy_coarse(self) -> Self {
        self.per_quad(|[p0, _, p2, _]| [p2 - p0; 4])
    }
}

macro_rules! vector_lanes {
    ($L:ident, $T:ident, $($c:ident),+) => {
        impl<const W: usize> $L<W> {
            /// Lanes from their components.
            #[inline]
            pub const fn new($($c: F32xN<W>),+) -> Self {
                Self { $($c),+ }
            }

            /// Every lane set to `v`.
            #[inline]
            pub fn splat(v: $T) -> Self {
                Self { $($c: F32xN::splat(v.$c)),+ }
            }

            /// The value of lane `i` (in each quad: 0 upper-left, 1 upper-right,
            /// 2 lower-left, 3 lower-right). Panics if `i >= W`.
            #[inline]
            pub fn lane(self, i: usize) -> $T {
                $T::new($(self.$c.0[i]),+)
            }
        }

        impl<const W: usize> From<[$T; W]> for $L<W> {
            #[inline]
            fn from(v: [$T; W]) -> Self {
                Self { $($c: F32xN(v.map(|e| e.$c))),+ }
            }
        }

        impl<const W: usize> From<$L<W>> for [$T; W] {
            #[inline]
            fn from(v: $L<W>) -> Self {
                core::array::from_fn(|i| v.lane(i))
            }
        }

        lane_basics!($L, $T);
    };
}

vector_lanes!(Vec2xN, Vec2, x, y);
vector_lanes!(Vec3xN, Vec3, x, y, z);
vector_lanes!(Vec4xN, Vec4, x, y, z, w);

macro_rules! matrix_lanes {
    ($L:ident, $T:ident, $V:ident, $($c:ident),+) => {
        impl<const W: usize> $L<W> {
            /// Lanes from their columns.
            #[inline]
            pub const fn from_cols($($c: $V<W>),+) -> Self {
                Self { $($c),+ }
            }

            /// Every lane set to `m`.
            #[inline]
            pub fn splat(m: $T) -> Self {
                Self { $($c: $V::splat(m.$c)),+ }
            }

            /// The value of lane `i` (in each quad: 0 upper-left, 1 upper-right,
            /// 2 lower-left, 3 lower-right). Panics if `i >= W`.
            #[inline]
            pub fn lane(self, i: usize) -> $T {
                $T::from_cols($(self.$c.lane(i)),+)
            }
        }

        impl<const W: usize> From<[$T; W]> for $L<W> {
            #[inline]
            fn from(m: [$T; W]) -> Self {
                Self { $($c: $V::from(m.map(|e| e.$c))),+ }
            }
        }

        impl<const W: usize> From<$L<W>> for [$T; W] {
            #[inline]
            fn from(m: $L<W>) -> Self {
                core::array::from_fn(|i| m.lane(i))
            }
        }

        lane_basics!($L, $T);
    };
}

matrix_lanes!(Mat3xN, Mat3, Vec3xN, x_axis, y_axis, z_axis);
matrix_lanes!(Mat4xN, Mat4, Vec4xN, x_axis, y_axis, z_axis, w_axis);

/// Two quads' lanes as one value of eight, and back: how a caller hands two quads to a
/// `pair` twin and takes their results apart.
macro_rules! quad_pairs {
    ($($L:ident { $($c:ident),+ });+ $(;)?) => {$(
        impl $L<8> {
            /// The lanes of quad `a` (lanes 0 to 3) and quad `b` (lanes 4 to 7).
            #[inline]
            pub fn from_quads(a: $L<4>, b: $L<4>) -> Self {
                Self { $($c: F32xN::from_quads(a.$c, b.$c)),+ }
            }

            /// The first quad's lanes and the second's.
            #[inline]
            pub fn quads(self) -> ($L<4>, $L<4>) {
                $(let $c = self.$c.quads();)+
                ($L { $($c: $c.0),+ }, $L { $($c: $c.1),+ })
            }
        }
    )+};
}

impl F32xN<8> {
    /// The lanes of quad `a` (lanes 0 to 3) and quad `b` (lanes 4 to 7).
    #[inline]
    pub fn from_quads(a: F32xN<4>, b: F32xN<4>) -> Self {
        let ([a0, a1, a2, a3], [b0, b1, b2, b3]) = (a.0, b.0);
        Self([a0, a1, a2, a3, b0, b1, b2, b3])
    }

    /// The first quad's lanes and the second's.
    #[inline]
    pub fn quads(self) -> (F32xN<4>, F32xN<4>) {
        let [a0, a1, a2, a3, b0, b1, b2, b3] = self.0;
        (F32xN([a0, a1, a2, a3]), F32xN([b0, b1, b2, b3]))
    }
}

quad_pairs! {
    Vec2xN { x, y };
    Vec3xN { x, y, z };
    Vec4xN { x, y, z, w };
}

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
        assert_eq!(l.y, F32xN([0.0, 1.0, 0.0, 1.0]));
        let back: [Vec3; 4] = l.into();
        assert_eq!(back, vs);
        assert_eq!(Vec3x4::from_fn(|i| vs[i]), l);
        assert_eq!(Vec4x4::from(Vec4::W).lane(3), Vec4::W);
        assert_eq!(I32x4::from(7), I32xN([7; 4]));
        assert_eq!(
            Boolx4::from_fn(|i| i % 2 == 0),
            BoolxN([true, false, true, false])
        );
        let m = Mat4x4::from_fn(|i| Mat4::from_scale(Vec3::splat(i as f32)));
        assert_eq!(m.lane(2), Mat4::from_scale(Vec3::splat(2.0)));
        assert_eq!(<[Mat4; 4]>::from(m)[1], Mat4::from_scale(Vec3::ONE));
    }

    #[test]
    fn boolx4_any_all() {
        assert!(BoolxN([false, false, true, false]).any());
        assert!(!Boolx4::splat(false).any());
        assert!(Boolx4::splat(true).all());
        assert!(!BoolxN([true, true, false, true]).all());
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
    fn eight_lanes_are_two_quads_each_with_its_own_differences() {
        let (a, b) = (
            F32xN([1.0, 3.0, 10.0, 20.0]),
            F32xN([-5.0, 7.0, 0.5, 100.0]),
        );
        let p = F32x8::from_quads(a, b);
        assert_eq!(p.quads(), (a, b));
        assert_eq!(p.ddx_fine().quads(), (a.ddx_fine(), b.ddx_fine()));
        assert_eq!(p.ddy_fine().quads(), (a.ddy_fine(), b.ddy_fine()));
        assert_eq!(p.ddx_coarse().quads(), (a.ddx_coarse(), b.ddx_coarse()));
        assert_eq!(p.ddy_coarse().quads(), (a.ddy_coarse(), b.ddy_coarse()));
        let v = Vec3x8::from_quads(Vec3x4::splat(Vec3::X), Vec3x4::splat(Vec3::Y));
        assert_eq!((v.lane(3), v.lane(4)), (Vec3::X, Vec3::Y));
        assert_eq!(v.quads().1, Vec3x4::splat(Vec3::Y));
    }

    #[test]
    fn fine_and_coarse_differences_follow_quad_layout() {
        let p = F32xN([1.0, 3.0, 10.0, 20.0]);
        assert_eq!(p.ddx_fine(), F32xN([2.0, 2.0, 10.0, 10.0]));
        assert_eq!(p.ddy_fine(), F32xN([9.0, 17.0, 9.0, 17.0]));
        assert_eq!(p.ddx_coarse(), F32x4::splat(2.0));
        assert_eq!(p.ddy_coarse(), F32x4::splat(9.0));
    }
}
