//! The shading intrinsics on the CPU, with WGSL's definitions.
//!
//! Each intrinsic is one generic function that takes any mix of uniform and lane values
//! of one family (`f32`/[`F32x4`], `Vec3`/[`Vec3x4`](super::lanes::Vec3x4), ...), broadcasting a scalar operand
//! where the other is a vector (`clamp(v, 0.0, 1.0)`, `mix(a, b, t)`); the result is
//! lanes if any argument is. So the scalar function and its `quad` twin call the same
//! code, and `min(x, 0.5)` infers its literal as `f32` whether `x` is `f32` or lanes.
//!
//! The intrinsic table ([`crate::dsl::intrinsics`]) names each of these functions as
//! the `quad` form of its intrinsic, which is why one generic function serves both.
//!
//! Results are computed with Rust's `f32` operations, which are correctly rounded where
//! IEEE 754 requires it; GPUs are allowed larger errors (see DESIGN.md, "Semantics and
//! tolerances"), so compare CPU and GPU results with per-function tolerances. `exp2`,
//! `log2` and `pow` are the exception: they are polynomials within the GPU's bounds
//! (`exp_log`), as the GPU's own are. The roundings (`rounding`) avoid libm calls so
//! that lane forms vectorize.

/// The module of a CPU form that the twins and the IR twin call by the form's name
/// (`name::quad`, `name::pair`, `name::ir_call`), as the intrinsic table generates
/// for its rows: `quad` and `pair` are the form itself, `ir_call` lowers a call with
/// `$lower`.
macro_rules! twin_module {
    ($name:ident, $what:literal, |$f:ident, $args:ident, $loc:ident| $lower:expr) => {
        #[doc = concat!("The twins and the lowering of ", $what, ".")]
        pub mod $name {
            /// The CPU form the `quad` twins call.
            pub use super::$name as quad;
            /// The CPU form the `pair` twins call.
            pub use super::$name as pair;

            #[doc = concat!("Lowers ", $what, ".")]
            pub fn ir_call(
                $f: &mut crate::ir::FnBuilder<'_>,
                $args: &[crate::ir::Val],
                $loc: crate::ir::Loc,
            ) -> crate::ir::Val {
                $lower
            }
        }
    };
}

mod exp_log;
mod matrix;
mod resize;
pub(crate) mod rounding;
mod table;

pub use matrix::{mat3_from_cols, mat4_from_cols, Columns3, Columns4};
pub use resize::{extend_vector, truncate_vector, Extend, Truncate};
pub use table::{index_array, TableIndex};

use std::cell::Cell;
use std::thread::LocalKey;

use glam::{Vec2, Vec3, Vec4};

use super::lanes::{
    CompareEach, F32x4, F32xN, I32xN, Join, Join3, Join4, SelectCond, U32xN, Vec2xN, Vec3xN,
    Vec4xN, Widen,
};

/// A value made of components of one element type, evaluated component by component
/// (and lane by lane for lanes): the shape every componentwise intrinsic shares.
///
/// The implementations are always inlined, like the quad twins that call them, so
/// that a large per-component function (`pow`) is compiled in its caller, for the
/// caller's instruction set and side by side for the lanes.
pub trait Components: Copy {
    /// The type of one component of one lane (`f32` for `Vec3x4`).
    type Elem: Copy;
    /// `f` applied to every component.
    fn map(self, f: impl Fn(Self::Elem) -> Self::Elem) -> Self;
    /// `f` applied to matching components of `self` and `b`.
    fn zip(self, b: Self, f: impl Fn(Self::Elem, Self::Elem) -> Self::Elem) -> Self;
    /// `f` applied to matching components of `self`, `b` and `c`.
    fn zip3(
        self,
        b: Self,
        c: Self,
        f: impl Fn(Self::Elem, Self::Elem, Self::Elem) -> Self::Elem,
    ) -> Self;
}

/// The float types of the DSL: `f32`, `Vec2`..`Vec4` and their lanes.
pub trait Float: Components<Elem = f32> {
    /// The scalar of the same uniformity: `f32` for uniform values, [`F32x4`] for lanes
    /// (what `dot` and `length` return).
    type Scalar: Float<Scalar = Self::Scalar>;
    /// `s` in every component.
    fn from_scalar(s: Self::Scalar) -> Self;
    /// The sum of the componentwise products, added in component order (`x, y, z, w`)
    /// for uniform values and lanes alike, so lanes agree with the scalar form exactly.
    fn dot(self, b: Self) -> Self::Scalar;
    /// `sqrt(dot(v, v))`; `abs(x)` for a scalar (WGSL's `length` of a scalar).
    fn length(self) -> Self::Scalar;
    /// `K` applied to each component seen as quads. A uniform value is a quad of four
    /// identical pixels, so lane differences of it are `x - x` (0 for finite `x`).
    fn map_quad<K: QuadFn>(self) -> Self;
    /// `K` applied to every component: to all lanes of a lane component at once,
    /// and to four copies of a uniform component (keeping one). `K` computes each value
    /// on its own, so both forms give each value the same bits.
    fn map_lanes<K: LaneFn>(self) -> Self;
    /// `K` as in [`Float::map_lanes`], on matching components of `self` and `b`.
    fn zip_lanes<K: LaneFn2>(self, b: Self) -> Self;
}

/// A function computed on `W` values at once, each on its own: an algorithm written
/// on arrays, one step at a time, so that each step is a vector instruction (see
/// `exp_log`). A type rather than a closure, so that it is always inlined where it is
/// applied (a closure's inlining cannot be forced).
pub trait LaneFn {
    /// The function of each of the `W` values.
    fn apply<const W: usize>(x: [f32; W]) -> [f32; W];
}

/// A function of two arguments computed on `W` pairs at once, each on its own (see
/// [`LaneFn`]).
pub trait LaneFn2 {
    /// The function of each of the `W` pairs.
    fn apply<const W: usize>(x: [f32; W], y: [f32; W]) -> [f32; W];
}

/// A function of each quad's four values (a derivative), on lanes of any width.
pub trait QuadFn {
    /// The function on every quad of `p`.
    fn apply<const W: usize>(p: F32xN<W>) -> F32xN<W>;
}

/// Element types with WGSL's `min`, `max` and `abs`.
pub trait Number: Copy {
    /// The smaller of two values (for floats, IEEE `minNum`: a NaN operand yields the other).
    fn min_of(self, b: Self) -> Self;
    /// The larger of two values (for floats, a NaN operand yields the other).
    fn max_of(self, b: Self) -> Self;
    /// The absolute value (`abs(i32::MIN) == i32::MIN`, as in WGSL).
    fn abs_of(self) -> Self;
}

/// Element types with WGSL's `sign`.
pub trait Signed: Number {
    /// 1, 0 or -1 by the sign of `self`; floats give 0 for ±0 and NaN.
    fn sign_of(self) -> Self;
}

impl Number for f32 {
    #[inline]
    fn min_of(self, b: f32) -> f32 {
        self.min(b)
    }
    #[inline]
    fn max_of(self, b: f32) -> f32 {
        self.max(b)
    }
    #[inline]
    fn abs_of(self) -> f32 {
        self.abs()
    }
}

impl Signed for f32 {
    #[inline]
    fn sign_of(self) -> f32 {
        if self > 0.0 {
            1.0
        } else if self < 0.0 {
            -1.0
        } else {
            0.0
        }
    }
}

impl Number for i32 {
    #[inline]
    fn min_of(self, b: i32) -> i32 {
        Ord::min(self, b)
    }
    #[inline]
    fn max_of(self, b: i32) -> i32 {
        Ord::max(self, b)
    }
    #[inline]
    fn abs_of(self) -> i32 {
        self.wrapping_abs()
    }
}

impl Signed for i32 {
    #[inline]
    fn sign_of(self) -> i32 {
        self.signum()
    }
}

impl Number for u32 {
    #[inline]
    fn min_of(self, b: u32) -> u32 {
        Ord::min(self, b)
    }
    #[inline]
    fn max_of(self, b: u32) -> u32 {
        Ord::max(self, b)
    }
    #[inline]
    fn abs_of(self) -> u32 {
        self
    }
}

macro_rules! components_scalar {
    ($($T:ty),+) => {$(
        impl Components for $T {
            type Elem = $T;
            #[inline(always)]
            fn map(self, f: impl Fn($T) -> $T) -> $T {
                f(self)
            }
            #[inline(always)]
            fn zip(self, b: $T, f: impl Fn($T, $T) -> $T) -> $T {
                f(self, b)
            }
            #[inline(always)]
            fn zip3(self, b: $T, c: $T, f: impl Fn($T, $T, $T) -> $T) -> $T {
                f(self, b, c)
            }
        }
    )+};
}

components_scalar!(f32, i32, u32);

macro_rules! components_lanes {
    ($($L:ident: $T:ty),+) => {$(
        impl<const W: usize> Components for $L<W> {
            type Elem = $T;
            #[inline(always)]
            fn map(self, f: impl Fn($T) -> $T) -> $L<W> {
                $L::map(self, f)
            }
            #[inline(always)]
            fn zip(self, b: $L<W>, f: impl Fn($T, $T) -> $T) -> $L<W> {
                $L::zip(self, b, f)
            }
            #[inline(always)]
            fn zip3(self, b: $L<W>, c: $L<W>, f: impl Fn($T, $T, $T) -> $T) -> $L<W> {
                $L::zip3(self, b, c, f)
            }
        }
    )+};
}

components_lanes!(F32xN: f32, I32xN: i32, U32xN: u32);

macro_rules! components_vector {
    ($($V:ident { $($c:ident),+ });+ $(;)?) => {$(
        impl<const W: usize> Components for $V<W> {
            type Elem = f32;
            #[inline(always)]
            fn map(self, f: impl Fn(f32) -> f32) -> $V<W> {
                $V { $($c: Components::map(self.$c, &f)),+ }
            }
            #[inline(always)]
            fn zip(self, b: $V<W>, f: impl Fn(f32, f32) -> f32) -> $V<W> {
                $V { $($c: Components::zip(self.$c, b.$c, &f)),+ }
            }
            #[inline(always)]
            fn zip3(self, b: $V<W>, c: $V<W>, f: impl Fn(f32, f32, f32) -> f32) -> $V<W> {
                $V { $($c: Components::zip3(self.$c, b.$c, c.$c, &f)),+ }
            }
        }
    )+};
}

components_vector! {
    Vec2xN { x, y };
    Vec3xN { x, y, z };
    Vec4xN { x, y, z, w };
}

macro_rules! components_glam {
    ($($V:ident { $($c:ident),+ });+ $(;)?) => {$(
        impl Components for $V {
            type Elem = f32;
            #[inline(always)]
            fn map(self, f: impl Fn(f32) -> f32) -> $V {
                $V::new($(f(self.$c)),+)
            }
            #[inline(always)]
            fn zip(self, b: $V, f: impl Fn(f32, f32) -> f32) -> $V {
                $V::new($(f(self.$c, b.$c)),+)
            }
            #[inline(always)]
            fn zip3(self, b: $V, c: $V, f: impl Fn(f32, f32, f32) -> f32) -> $V {
                $V::new($(f(self.$c, b.$c, c.$c)),+)
            }
        }
    )+};
}

components_glam! {
    Vec2 { x, y };
    Vec3 { x, y, z };
    Vec4 { x, y, z, w };
}

impl Float for f32 {
    type Scalar = f32;
    #[inline]
    fn from_scalar(s: f32) -> f32 {
        s
    }
    #[inline]
    fn dot(self, b: f32) -> f32 {
        self * b
    }
    #[inline]
    fn length(self) -> f32 {
        self.abs()
    }
    #[inline]
    fn map_quad<K: QuadFn>(self) -> f32 {
        K::apply(F32x4::splat(self)).0[0]
    }
    #[inline(always)]
    fn map_lanes<K: LaneFn>(self) -> f32 {
        K::apply([self; 4])[0]
    }
    #[inline(always)]
    fn zip_lanes<K: LaneFn2>(self, b: f32) -> f32 {
        K::apply([self; 4], [b; 4])[0]
    }
}

impl<const W: usize> Float for F32xN<W> {
    type Scalar = F32xN<W>;
    #[inline]
    fn from_scalar(s: F32xN<W>) -> F32xN<W> {
        s
    }
    #[inline]
    fn dot(self, b: F32xN<W>) -> F32xN<W> {
        self * b
    }
    #[inline]
    fn length(self) -> F32xN<W> {
        self.map(f32::abs)
    }
    #[inline]
    fn map_quad<K: QuadFn>(self) -> F32xN<W> {
        K::apply(self)
    }
    #[inline(always)]
    fn map_lanes<K: LaneFn>(self) -> F32xN<W> {
        F32xN(K::apply(self.0))
    }
    #[inline(always)]
    fn zip_lanes<K: LaneFn2>(self, b: F32xN<W>) -> F32xN<W> {
        F32xN(K::apply(self.0, b.0))
    }
}

macro_rules! float_vector {
    ($([$($g:tt)*] $V:ty: $S:ty { $first:ident $(, $c:ident)+ });+ $(;)?) => {$(
        impl<$($g)*> Float for $V {
            type Scalar = $S;
            #[inline]
            fn from_scalar(s: $S) -> $V {
                Widen::<$V>::widen(s)
            }
            #[inline]
            fn dot(self, b: $V) -> $S {
                self.$first * b.$first $(+ self.$c * b.$c)+
            }
            #[inline]
            fn length(self) -> $S {
                Float::dot(self, self).map(f32::sqrt)
            }
            #[inline]
            fn map_quad<K: QuadFn>(self) -> $V {
                <$V>::new(self.$first.map_quad::<K>() $(, self.$c.map_quad::<K>())+)
            }
            #[inline(always)]
            fn map_lanes<K: LaneFn>(self) -> $V {
                <$V>::new(self.$first.map_lanes::<K>() $(, self.$c.map_lanes::<K>())+)
            }
            #[inline(always)]
            fn zip_lanes<K: LaneFn2>(self, b: $V) -> $V {
                <$V>::new(
                    self.$first.zip_lanes::<K>(b.$first)
                    $(, self.$c.zip_lanes::<K>(b.$c))+
                )
            }
        }
    )+};
}

float_vector! {
    [] Vec2: f32 { x, y };
    [] Vec3: f32 { x, y, z };
    [] Vec4: f32 { x, y, z, w };
    [const W: usize] Vec2xN<W>: F32xN<W> { x, y };
    [const W: usize] Vec3xN<W>: F32xN<W> { x, y, z };
    [const W: usize] Vec4xN<W>: F32xN<W> { x, y, z, w };
}

/// The 3-component float types, for `cross`.
pub trait Cross: Float {
    /// The cross product `(a.y*b.z - a.z*b.y, a.z*b.x - a.x*b.z, a.x*b.y - a.y*b.x)`.
    fn cross(self, b: Self) -> Self;
}

impl Cross for Vec3 {
    #[inline]
    fn cross(self, b: Vec3) -> Vec3 {
        Vec3::new(
            self.y * b.z - self.z * b.y,
            self.z * b.x - self.x * b.z,
            self.x * b.y - self.y * b.x,
        )
    }
}

impl<const W: usize> Cross for Vec3xN<W> {
    #[inline]
    fn cross(self, b: Vec3xN<W>) -> Vec3xN<W> {
        Vec3xN {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }
}

/// The float scalars (`f32`, [`F32xN`]) and the vectors built from them.
pub trait FloatScalar: Float<Scalar = Self> {
    /// `Vec2` for `f32`, [`Vec2xN`] for [`F32xN`].
    type V2: Float<Scalar = Self>;
    /// `Vec3` for `f32`, [`Vec3xN`] for [`F32xN`].
    type V3: Float<Scalar = Self>;
    /// `Vec4` for `f32`, [`Vec4xN`] for [`F32xN`].
    type V4: Float<Scalar = Self>;
    /// A 2-vector from its components.
    fn vec2(x: Self, y: Self) -> Self::V2;
    /// A 3-vector from its components.
    fn vec3(x: Self, y: Self, z: Self) -> Self::V3;
    /// A 4-vector from its components.
    fn vec4(x: Self, y: Self, z: Self, w: Self) -> Self::V4;
}

impl FloatScalar for f32 {
    type V2 = Vec2;
    type V3 = Vec3;
    type V4 = Vec4;
    #[inline]
    fn vec2(x: f32, y: f32) -> Vec2 {
        Vec2::new(x, y)
    }
    #[inline]
    fn vec3(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x, y, z)
    }
    #[inline]
    fn vec4(x: f32, y: f32, z: f32, w: f32) -> Vec4 {
        Vec4::new(x, y, z, w)
    }
}

impl<const W: usize> FloatScalar for F32xN<W> {
    type V2 = Vec2xN<W>;
    type V3 = Vec3xN<W>;
    type V4 = Vec4xN<W>;
    #[inline]
    fn vec2(x: F32xN<W>, y: F32xN<W>) -> Vec2xN<W> {
        Vec2xN { x, y }
    }
    #[inline]
    fn vec3(x: F32xN<W>, y: F32xN<W>, z: F32xN<W>) -> Vec3xN<W> {
        Vec3xN { x, y, z }
    }
    #[inline]
    fn vec4(x: F32xN<W>, y: F32xN<W>, z: F32xN<W>, w: F32xN<W>) -> Vec4xN<W> {
        Vec4xN { x, y, z, w }
    }
}

// ---- componentwise, one argument ----------------------------------------------------

/// `|e|`, componentwise; for `i32`, `abs(i32::MIN) == i32::MIN` (wraps, as WGSL).
#[inline]
pub fn abs<T: Components>(e: T) -> T
where
    T::Elem: Number,
{
    e.map(Number::abs_of)
}

/// 1 if `e > 0`, -1 if `e < 0`, else 0, componentwise; ±0 and NaN give 0 (WGSL leaves
/// NaN unspecified).
#[inline]
pub fn sign<T: Components>(e: T) -> T
where
    T::Elem: Signed,
{
    e.map(Signed::sign_of)
}

/// The largest integer `<= e`, componentwise.
#[inline]
pub fn floor<T: Float>(e: T) -> T {
    e.map(rounding::floor)
}

/// The smallest integer `>= e`, componentwise.
#[inline]
pub fn ceil<T: Float>(e: T) -> T {
    e.map(rounding::ceil)
}

/// `e - floor(e)` (WGSL's definition, not Rust's `e - trunc(e)`): `fract(-0.25) == 0.75`;
/// may round up to 1.0 for tiny negative `e`.
#[inline]
pub fn fract<T: Float>(e: T) -> T {
    e.map(|x| x - rounding::floor(x))
}

/// `e` rounded toward zero, componentwise.
#[inline]
pub fn trunc<T: Float>(e: T) -> T {
    e.map(rounding::trunc)
}

/// `e` rounded to the nearest integer, ties to even (`round(2.5) == 2`, `round(-0.5) == -0`).
#[inline]
pub fn round<T: Float>(e: T) -> T {
    e.map(rounding::round_ties_even)
}

/// `clamp(e, 0, 1)`; NaN gives 0 (`max` returns the non-NaN operand), and so does
/// `-0.0`.
///
/// Written as the two comparisons (`x > 0 ? x : 0`, then `x < 1 ? x : 1`), one
/// `maxps` and one `minps` each, rather than `f32::max` and `f32::min`, which add a NaN
/// test and a blend each: the same bits for every `f32` (WGSL's clamp is
/// `min(max(..))`, which gives 0 for NaN; `f32::clamp` would keep NaN).
#[inline]
pub fn saturate<T: Float>(e: T) -> T {
    e.map(|x| {
        let x = if x > 0.0 { x } else { 0.0 };
        if x < 1.0 {
            x
        } else {
            1.0
        }
    })
}

/// `sqrt(e)`, componentwise; negative `e` gives NaN.
#[inline]
pub fn sqrt<T: Float>(e: T) -> T {
    e.map(f32::sqrt)
}

/// `1 / sqrt(e)`, componentwise; 0 gives +inf, negative `e` gives NaN.
#[inline]
pub fn inverse_sqrt<T: Float>(e: T) -> T {
    e.map(|x| 1.0 / x.sqrt())
}

/// `e^x` (base e), componentwise.
#[inline]
pub fn exp<T: Float>(e: T) -> T {
    e.map(f32::exp)
}

/// `2^e`, componentwise: a polynomial within 1 ULP (the GPU bound is 3 + 2|e| ULP);
/// exact for integers, +inf from 128 up.
#[inline(always)]
pub fn exp2<T: Float>(e: T) -> T {
    e.map_lanes::<exp_log::Exp2>()
}

/// The natural logarithm, componentwise; 0 gives -inf, negative `e` gives NaN.
#[inline]
pub fn log<T: Float>(e: T) -> T {
    e.map(f32::ln)
}

/// The base-2 logarithm, componentwise: a polynomial within 2 ULP (the GPU bound is
/// 3 ULP); 0 gives -inf, +inf gives +inf, negative `e` gives NaN.
#[inline(always)]
pub fn log2<T: Float>(e: T) -> T {
    e.map_lanes::<exp_log::Log2>()
}

/// `f` on `W` values, called once when they all hold the same bits, and not at all
/// when they hold the bits of the last such call on this thread (`last`).
///
/// A quad twin receives a uniform argument (a material's angle) as four equal lanes,
/// and anything computed from it stays equal lane by lane; but once a few lane
/// operations lie between the argument and a libm call, the compiler no longer sees
/// that and calls libm four times. Comparing the bits first gives the same results for
/// a quarter of the calls. And a draw passes the same uniform to every quad: the last
/// uniform argument and its result, kept per thread and per function, answer every
/// quad of a draw but the first without a call. (The halftone's pattern angle is such
/// an argument; its `sin` and `cos` were about 4 % of a frame of the default scene.)
/// The key is the argument's bits, so `-0.0` and `0.0`, or two NaN payloads, are
/// different arguments.
#[inline(always)]
fn once_if_equal<const W: usize>(
    x: [f32; W],
    f: fn(f32) -> f32,
    last: &'static LocalKey<Cell<Memo>>,
) -> [f32; W] {
    let first = x[0].to_bits();
    if x[1..].iter().all(|v| v.to_bits() == first) {
        let result = match last.get() {
            Memo(Some((arg, result))) if arg == first => f32::from_bits(result),
            _ => {
                let result = each_call([x[0]], f)[0];
                last.set(Memo(Some((first, result.to_bits()))));
                result
            }
        };
        [result; W]
    } else {
        each_call(x, f)
    }
}

/// `f` on each of `x`, in a function of its own that is never inlined: `f32::sin` and
/// co. are compiler intrinsics that the optimizer may compute ahead of a branch, and
/// inlined, the per-lane path of [`once_if_equal`] was computed for every call, uniform
/// or not (which made sharing the call pointless). Its uniform path calls it too, so
/// that both take libm's result at run time: the optimizer folds an inlined call on a
/// constant with its own arithmetic, which can differ from libm's in the last bit.
#[cold]
#[inline(never)]
fn each_call<const W: usize>(x: [f32; W], f: fn(f32) -> f32) -> [f32; W] {
    x.map(f)
}

/// The argument and result (as bits) of a function's last uniform call on a thread,
/// if any.
#[derive(Clone, Copy)]
struct Memo(Option<(u32, u32)>);

macro_rules! libm_lane_fn {
    ($($name:ident = $f:path;)+) => {$(
        /// The host libm's function on `W` values ([`once_if_equal`]).
        struct $name;
        impl LaneFn for $name {
            #[inline(always)]
            fn apply<const W: usize>(x: [f32; W]) -> [f32; W] {
                thread_local! {
                    static LAST: Cell<Memo> = const { Cell::new(Memo(None)) };
                }
                once_if_equal(x, $f, &LAST)
            }
        }
    )+};
}

libm_lane_fn! {
    Sin = f32::sin;
    Cos = f32::cos;
    Tan = f32::tan;
}

/// The sine of `e` radians, componentwise (GPUs guarantee accuracy only in [-pi, pi]).
#[inline]
pub fn sin<T: Float>(e: T) -> T {
    e.map_lanes::<Sin>()
}

/// The cosine of `e` radians, componentwise (GPUs guarantee accuracy only in [-pi, pi]).
#[inline]
pub fn cos<T: Float>(e: T) -> T {
    e.map_lanes::<Cos>()
}

/// The tangent of `e` radians, componentwise.
#[inline]
pub fn tan<T: Float>(e: T) -> T {
    e.map_lanes::<Tan>()
}

// ---- componentwise, several arguments -----------------------------------------------

/// `x - y * trunc(x / y)`, computed as written: WGSL's definition of float `%`, and what
/// llvmpipe computes for it (unlike GLSL `mod`, truncated, so the sign of `x`):
/// `fmod(-7.5, 2) == -1.5`; `y == 0` gives NaN. This is not Rust's `%` (the exact
/// remainder): the two differ in the last bits where `x / y` rounds, and grow apart
/// when `|x / y|` is large.
#[inline]
pub fn fmod<A: Join<B>, B>(x: A, y: B) -> A::Out
where
    A::Out: Float,
{
    let (x, y) = x.join(y);
    x.zip(y, |x, y| x - y * rounding::trunc(x / y))
}

/// The smaller of `a` and `b`, componentwise; a NaN operand yields the other.
#[inline]
pub fn min<A: Join<B>, B>(a: A, b: B) -> A::Out
where
    A::Out: Components,
    <A::Out as Components>::Elem: Number,
{
    let (a, b) = a.join(b);
    a.zip(b, Number::min_of)
}

/// The larger of `a` and `b`, componentwise; a NaN operand yields the other.
#[inline]
pub fn max<A: Join<B>, B>(a: A, b: B) -> A::Out
where
    A::Out: Components,
    <A::Out as Components>::Elem: Number,
{
    let (a, b) = a.join(b);
    a.zip(b, Number::max_of)
}

/// `min(max(e, low), high)`, componentwise; `low > high` gives `high` (no panic).
#[inline]
pub fn clamp<A: Join3<B, C>, B, C>(e: A, low: B, high: C) -> A::Out
where
    A::Out: Components,
    <A::Out as Components>::Elem: Number,
{
    let (e, low, high) = e.join3(low, high);
    e.zip3(low, high, |e, lo, hi| e.max_of(lo).min_of(hi))
}

/// `a * (1 - t) + b * t`, componentwise (exact at `t == 0` and `t == 1`).
#[inline]
pub fn mix<A: Join3<B, C>, B, C>(a: A, b: B, t: C) -> A::Out
where
    A::Out: Float,
{
    let (a, b, t) = a.join3(b, t);
    a.zip3(b, t, |a, b, t| a * (1.0 - t) + b * t)
}

/// 1 if `edge <= x`, else 0, componentwise (WGSL's definition); NaN on either side gives
/// 0. SPIR-V's `Step` is `x < edge ? 0 : 1`, which gives 1 for NaN (llvmpipe does).
#[inline]
pub fn step<A: Join<B>, B>(edge: A, x: B) -> A::Out
where
    A::Out: Float,
{
    let (edge, x) = edge.join(x);
    edge.zip(x, |e, x| if e <= x { 1.0 } else { 0.0 })
}

/// `t * t * (3 - 2t)` with `t = clamp((x - low) / (high - low), 0, 1)`, computed
/// literally: equal edges give 0 below/at the edge and 1 above (0/0 is NaN, which the
/// clamp turns into 0), reversed edges give the mirrored curve. Neither is guarded, so
/// their results stay visible: WGSL computes the formula at run time (and refuses
/// constant edges with `low >= high`), GLSL, SPIR-V and MSL leave `low >= high`
/// undefined. [`smoothstep_stable()`](crate::dsl::stable::smoothstep_stable()) is defined
/// for both on every target.
#[inline]
#[allow(
    clippy::manual_clamp,
    reason = "the clamp is WGSL's min(max(..)), which maps the NaN of equal edges to 0"
)]
pub fn smoothstep<A: Join3<B, C>, B, C>(low: A, high: B, x: C) -> A::Out
where
    A::Out: Float,
{
    let (low, high, x) = low.join3(high, x);
    low.zip3(high, x, |lo, hi, x| {
        let t = ((x - lo) / (hi - lo)).max(0.0).min(1.0);
        t * t * (3.0 - 2.0 * t)
    })
}

/// `e1^e2` as GPUs compute it, `exp2(e2 * log2(e1))` (with this module's `exp2` and
/// `log2`), componentwise, except that `e2 == 0` gives 1: `pow(0, 0) == 1` here, where
/// llvmpipe gives 0 for `pow(0, y)`; `pow(0, y > 0) == 0`; a negative `e1` gives NaN
/// (GPUs leave it undefined).
#[inline(always)]
pub fn pow<A: Join<B>, B>(e1: A, e2: B) -> A::Out
where
    A::Out: Float,
{
    let (e1, e2) = e1.join(e2);
    e1.zip_lanes::<exp_log::Pow>(e2)
}

/// The angle of `(x, y)` in radians in [-pi, pi] (WGSL order: `atan2(y, x)`), componentwise.
#[inline]
pub fn atan2<A: Join<B>, B>(y: A, x: B) -> A::Out
where
    A::Out: Float,
{
    let (y, x) = y.join(x);
    y.zip(x, f32::atan2)
}

// ---- geometry -----------------------------------------------------------------------

/// `sqrt(dot(e, e))`; for a scalar `abs(e)`; lanes give [`F32x4`].
#[inline]
pub fn length<T: Float>(e: T) -> T::Scalar {
    e.length()
}

/// `length(a - b)`.
#[inline]
pub fn distance<A: Join<B>, B>(a: A, b: B) -> <A::Out as Float>::Scalar
where
    A::Out: Float,
{
    let (a, b) = a.join(b);
    a.zip(b, |a, b| a - b).length()
}

/// `a.x * b.x + a.y * b.y + ...`, summed in component order; lanes give [`F32x4`].
#[inline]
pub fn dot<A: Join<B>, B>(a: A, b: B) -> <A::Out as Float>::Scalar
where
    A::Out: Float,
{
    let (a, b) = a.join(b);
    a.dot(b)
}

/// The cross product of two 3-vectors (`Vec3` or [`Vec3x4`](super::lanes::Vec3x4)).
#[inline]
pub fn cross<A: Join<B>, B>(a: A, b: B) -> A::Out
where
    A::Out: Cross,
{
    let (a, b) = a.join(b);
    a.cross(b)
}

/// `e / length(e)` (a division, not glam's multiply by the reciprocal); the zero vector
/// gives NaN in every component, visibly.
#[inline]
pub fn normalize<T: Float>(e: T) -> T {
    e.zip(T::from_scalar(e.length()), |c, len| c / len)
}

/// `e1 - 2 * dot(e2, e1) * e2`: the reflection of incident `e1` about normal `e2`
/// (which should be normalized).
#[inline]
pub fn reflect<A: Join<B>, B>(e1: A, e2: B) -> A::Out
where
    A::Out: Float,
{
    let (e1, e2) = e1.join(e2);
    let d = <A::Out as Float>::from_scalar(e2.dot(e1));
    e1.zip3(e2, d, |a, b, d| a - 2.0 * d * b)
}

/// WGSL `select(f, t, cond)`: `t` where `cond` holds, else `f`; `cond` is `bool` or
/// [`Boolx4`](super::lanes::Boolx4) (lane by lane); uniform only when all three arguments are.
#[inline]
pub fn select<F, T, C>(f: F, t: T, cond: C) -> C::Out
where
    T: Join<F>,
    C: SelectCond<T::Out>,
{
    super::lanes::select_if(cond, t, f)
}

/// `a < b` per component of two vectors (or a vector and an `f32`): a `BVec3` for
/// `Vec3` operands, mask lanes ([`BVec3x4`](super::lanes::BVec3x4)) when either side is
/// lanes. False wherever either side is NaN, as WGSL's `<` on vectors. Its mask is what
/// `select` takes to choose per component.
#[inline]
pub fn less_than<A: CompareEach<B>, B>(a: A, b: B) -> A::Mask {
    a.each_lt(b)
}

/// `a <= b` per component; see [`less_than`].
#[inline]
pub fn less_than_equal<A: CompareEach<B>, B>(a: A, b: B) -> A::Mask {
    a.each_le(b)
}

/// `a > b` per component; see [`less_than`].
#[inline]
pub fn greater_than<A: CompareEach<B>, B>(a: A, b: B) -> A::Mask {
    a.each_gt(b)
}

/// `a >= b` per component; see [`less_than`].
#[inline]
pub fn greater_than_equal<A: CompareEach<B>, B>(a: A, b: B) -> A::Mask {
    a.each_ge(b)
}

// ---- derivatives --------------------------------------------------------------------

/// `ddx_fine(e)`: the fine form, which Mesa's llvmpipe computes for plain `dpdx` too
/// (other GPUs may compute the coarse form). 0 for uniform values.
#[inline]
pub fn ddx<T: Float>(e: T) -> T {
    ddx_fine(e)
}

/// `ddy_fine(e)`; see [`ddx`] for why plain derivatives are fine here.
#[inline]
pub fn ddy<T: Float>(e: T) -> T {
    ddy_fine(e)
}

/// `fwidth_fine(e)`; see [`ddx`] for why plain derivatives are fine here.
#[inline]
pub fn fwidth<T: Float>(e: T) -> T {
    fwidth_fine(e)
}

/// The six derivative forms as [`QuadFn`]s.
macro_rules! quad_fns {
    ($($name:ident = |$p:ident| $body:expr;)+) => {$(
        #[doc = concat!("`", stringify!($body), "` on every quad.")]
        struct $name;
        impl QuadFn for $name {
            #[inline]
            fn apply<const W: usize>($p: F32xN<W>) -> F32xN<W> {
                $body
            }
        }
    )+};
}

quad_fns! {
    DdxFine = |p| p.ddx_fine();
    DdyFine = |p| p.ddy_fine();
    FwidthFine = |p| p.ddx_fine().map(f32::abs) + p.ddy_fine().map(f32::abs);
    DdxCoarse = |p| p.ddx_coarse();
    DdyCoarse = |p| p.ddy_coarse();
    FwidthCoarse = |p| p.ddx_coarse().map(f32::abs) + p.ddy_coarse().map(f32::abs);
}

/// Difference along x within each row of a quad: `P1 - P0` in lanes 0, 1 and `P3 - P2`
/// in lanes 2, 3; `x - x` (0 for finite `x`) for uniform values.
#[inline]
pub fn ddx_fine<T: Float>(e: T) -> T {
    e.map_quad::<DdxFine>()
}

/// Difference along y within each column of a quad: `P2 - P0` in lanes 0, 2 and
/// `P3 - P1` in lanes 1, 3; `x - x` (0 for finite `x`) for uniform values.
#[inline]
pub fn ddy_fine<T: Float>(e: T) -> T {
    e.map_quad::<DdyFine>()
}

/// `abs(ddx_fine(e)) + abs(ddy_fine(e))`.
#[inline]
pub fn fwidth_fine<T: Float>(e: T) -> T {
    e.map_quad::<FwidthFine>()
}

/// One x difference per quad, from P0's row: `P1 - P0` in all its lanes; `x - x` for
/// uniform values.
#[inline]
pub fn ddx_coarse<T: Float>(e: T) -> T {
    e.map_quad::<DdxCoarse>()
}

/// One y difference per quad, from P0's column: `P2 - P0` in all its lanes; `x - x`
/// for uniform values.
#[inline]
pub fn ddy_coarse<T: Float>(e: T) -> T {
    e.map_quad::<DdyCoarse>()
}

/// `abs(ddx_coarse(e)) + abs(ddy_coarse(e))`.
#[inline]
pub fn fwidth_coarse<T: Float>(e: T) -> T {
    e.map_quad::<FwidthCoarse>()
}

// ---- constructors -------------------------------------------------------------------

/// A 2-vector from components that are each `f32` or [`F32x4`]: `Vec2`, or [`Vec2x4`](super::lanes::Vec2x4)
/// if any component is lanes.
#[inline]
pub fn vec2<A: Join<B>, B>(x: A, y: B) -> <A::Out as FloatScalar>::V2
where
    A::Out: FloatScalar,
{
    let (x, y) = x.join(y);
    FloatScalar::vec2(x, y)
}

/// A 3-vector from components that are each `f32` or [`F32x4`]: `Vec3`, or [`Vec3x4`](super::lanes::Vec3x4)
/// if any component is lanes.
#[inline]
pub fn vec3<A: Join3<B, C>, B, C>(x: A, y: B, z: C) -> <A::Out as FloatScalar>::V3
where
    A::Out: FloatScalar,
{
    let (x, y, z) = x.join3(y, z);
    FloatScalar::vec3(x, y, z)
}

/// A 4-vector from components that are each `f32` or [`F32x4`]: `Vec4`, or [`Vec4x4`](super::lanes::Vec4x4)
/// if any component is lanes.
#[inline]
pub fn vec4<A: Join4<B, C, D>, B, C, D>(x: A, y: B, z: C, w: D) -> <A::Out as FloatScalar>::V4
where
    A::Out: FloatScalar,
{
    let (x, y, z, w) = x.join4(y, z, w);
    FloatScalar::vec4(x, y, z, w)
}

/// `s` in both components: `Vec2` for `f32`, [`Vec2x4`](super::lanes::Vec2x4) for [`F32x4`].
#[inline]
pub fn vec2_splat<S: FloatScalar>(s: S) -> S::V2 {
    S::V2::from_scalar(s)
}

/// `s` in all three components: `Vec3` for `f32`, [`Vec3x4`](super::lanes::Vec3x4) for [`F32x4`].
#[inline]
pub fn vec3_splat<S: FloatScalar>(s: S) -> S::V3 {
    S::V3::from_scalar(s)
}

/// `s` in all four components: `Vec4` for `f32`, [`Vec4x4`](super::lanes::Vec4x4) for [`F32x4`].
#[inline]
pub fn vec4_splat<S: FloatScalar>(s: S) -> S::V4 {
    S::V4::from_scalar(s)
}

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]
mod tests {
    use super::*;
    use crate::dsl::lanes::{lift, BoolxN, Vec2x4, Vec3x4};

    /// Lane values covering signs, zero, fractions and halves.
    const X: [f32; 4] = [-2.5, -0.25, 0.0, 1.75];
    const Y: [f32; 4] = [0.5, -3.0, 2.0, 1.75];

    fn xs() -> F32x4 {
        F32xN(X)
    }

    /// `f` on lanes equals `f` on each lane (NaN-aware).
    fn agrees(lanes: F32x4, scalar: impl Fn(usize) -> f32) {
        for i in 0..4 {
            let (l, s) = (lanes.lane(i), scalar(i));
            assert!(l == s || (l.is_nan() && s.is_nan()), "lane {i}: {l} vs {s}");
        }
    }

    #[test]
    fn uniform_libm_calls_give_the_result_of_their_own_argument() {
        // Alternating uniform arguments, equal values of other bits, NaN payloads and
        // a non-uniform quad between them: each call gives its own argument's bits.
        let nan_a = f32::from_bits(0x7fc0_0001);
        let nan_b = f32::from_bits(0xffc0_0002);
        let args = [
            0.3, 0.3, -1.2, 0.3, 0.0, -0.0, 0.0, nan_a, nan_b, nan_a, 0.3,
        ];
        for (i, &x) in args.iter().enumerate() {
            for (got, want) in [
                (sin(F32x4::splat(x)), x.sin()),
                (cos(F32x4::splat(x)), x.cos()),
                (tan(F32x4::splat(x)), x.tan()),
            ] {
                for lane in got.0 {
                    let same = lane.to_bits() == want.to_bits() || (lane.is_nan() && want.is_nan());
                    assert!(same, "call {i} of {x:e}: {lane:e}, want {want:e}");
                }
            }
            assert_eq!(sin(x).to_bits(), x.sin().to_bits(), "scalar call {i}");
            let mixed = sin(F32xN([x, 0.5, x, x]));
            assert_eq!(mixed.0[1], 0.5f32.sin());
        }
    }

    #[test]
    fn unary_functions_follow_wgsl() {
        assert_eq!(abs(-2.0), 2.0);
        assert_eq!(abs(i32::MIN), i32::MIN);
        assert_eq!(sign(-3.0), -1.0);
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-0.0), 0.0);
        assert_eq!(sign(f32::NAN), 0.0);
        assert_eq!(sign(-7), -1);
        assert_eq!(floor(-1.5), -2.0);
        assert_eq!(ceil(-1.5), -1.0);
        assert_eq!(trunc(-1.5), -1.0);
        assert_eq!(fract(-0.25), 0.75);
        assert_eq!(fract(1.25), 0.25);
        assert_eq!(
            fract(-1e-9),
            1.0,
            "x - floor(x) rounds up for tiny negatives"
        );
        assert_eq!(round(2.5), 2.0);
        assert_eq!(round(3.5), 4.0);
        assert_eq!(round(-2.5), -2.0);
        assert_eq!(round(0.5), 0.0);
        assert!(sqrt(-1.0).is_nan());
        assert_eq!(sqrt(4.0), 2.0);
        assert_eq!(inverse_sqrt(4.0), 0.5);
        assert_eq!(inverse_sqrt(0.0), f32::INFINITY);
        assert_eq!(saturate(1.5), 1.0);
        assert_eq!(saturate(-0.5), 0.0);
        assert_eq!(saturate(f32::NAN), 0.0);
        assert_eq!(saturate(-0.0).to_bits(), 0.0f32.to_bits());
        // The comparisons give `f32::max(0.0).min(1.0)`'s bits (checked once over all
        // 2^32 inputs; here a sweep of bit patterns).
        #[allow(
            clippy::manual_clamp,
            reason = "the reference is min(max(..)), which gives 0 for NaN; clamp keeps NaN"
        )]
        let reference = |x: f32| x.max(0.0).min(1.0);
        for bits in (0..=u32::MAX).step_by(65_521) {
            let x = f32::from_bits(bits);
            assert_eq!(saturate(x).to_bits(), reference(x).to_bits(), "{x:e}");
        }
        assert_eq!(exp2(3.0), 8.0);
        assert_eq!(log2(8.0), 3.0);
        assert_eq!(log(1.0), 0.0);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(log2(0.0), f32::NEG_INFINITY);
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        assert_eq!(tan(0.0), 0.0);
    }

    #[test]
    fn binary_functions_follow_wgsl() {
        assert_eq!(fmod(-7.5, 2.0), -1.5);
        assert_eq!(fmod(7.5, -2.0), 1.5);
        assert_eq!(fmod(5.0, 2.5), 0.0);
        assert!(fmod(1.0, 0.0).is_nan());
        assert_eq!(min(1.0, 0.5), 0.5);
        assert_eq!(max(1.0, f32::NAN), 1.0);
        assert_eq!(min(-3, 2), -3);
        assert_eq!(max(3u32, 7u32), 7);
        assert_eq!(clamp(2.0, 0.0, 1.0), 1.0);
        assert_eq!(clamp(0.5, 1.0, 0.0), 0.0, "low > high gives high");
        assert_eq!(clamp(-5, 0, 3), 0);
        assert_eq!(mix(2.0, 4.0, 0.25), 2.5);
        assert_eq!(mix(2.0, 4.0, 1.0), 4.0);
        assert_eq!(step(1.0, 1.0), 1.0);
        assert_eq!(step(1.0, 0.999), 0.0);
        assert_eq!(step(f32::NAN, 0.0), 0.0);
        assert_eq!(pow(2.0, 10.0), 1024.0);
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(atan2(1.0, 0.0), core::f32::consts::FRAC_PI_2);
        assert_eq!(atan2(0.0, -1.0), core::f32::consts::PI);
    }

    #[test]
    fn smoothstep_is_the_literal_formula() {
        assert_eq!(smoothstep(0.0, 1.0, 0.5), 0.5);
        assert_eq!(smoothstep(0.0, 1.0, -1.0), 0.0);
        assert_eq!(smoothstep(0.0, 1.0, 2.0), 1.0);
        assert_eq!(smoothstep(0.0, 2.0, 0.5), 0.25 * 0.25 * 2.5);
        // Equal edges: (x - e) / 0 is -inf, NaN or +inf before the clamp.
        assert_eq!(smoothstep(1.0, 1.0, 0.5), 0.0);
        assert_eq!(smoothstep(1.0, 1.0, 1.0), 0.0);
        assert_eq!(smoothstep(1.0, 1.0, 1.5), 1.0);
        // Reversed edges mirror the curve.
        assert_eq!(smoothstep(1.0, 0.0, 0.0), 1.0);
        assert_eq!(smoothstep(1.0, 0.0, 1.0), 0.0);
        assert_eq!(smoothstep(1.0, 0.0, 0.25), 1.0 - smoothstep(0.0, 1.0, 0.25));
    }

    #[test]
    fn geometry_follows_wgsl() {
        let v = Vec3::new(3.0, 0.0, 4.0);
        assert_eq!(length(v), 5.0);
        assert_eq!(length(-2.0), 2.0);
        assert_eq!(distance(v, Vec3::ZERO), 5.0);
        assert_eq!(distance(1.0, 4.0), 3.0);
        assert_eq!(dot(v, Vec3::new(1.0, 2.0, 3.0)), 15.0);
        assert_eq!(cross(Vec3::X, Vec3::Y), Vec3::Z);
        assert_eq!(
            cross(Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)),
            Vec3::new(-3.0, 6.0, -3.0)
        );
        assert_eq!(normalize(v), Vec3::new(0.6, 0.0, 0.8));
        assert!(normalize(Vec3::ZERO).is_nan());
        assert!(normalize(Vec2::ZERO).x.is_nan());
        let n = Vec3::Y;
        assert_eq!(
            reflect(Vec3::new(1.0, -1.0, 0.0), n),
            Vec3::new(1.0, 1.0, 0.0)
        );
        assert_eq!(reflect(Vec2::new(0.5, -2.0), Vec2::Y), Vec2::new(0.5, 2.0));
    }

    #[test]
    fn select_takes_wgsl_argument_order() {
        assert_eq!(select(1.0, 2.0, true), 2.0);
        assert_eq!(select(1.0, 2.0, false), 1.0);
        let m = BoolxN([true, false, true, false]);
        assert_eq!(
            select(Vec2::ZERO, Vec2::ONE, m).x,
            F32xN([1.0, 0.0, 1.0, 0.0])
        );
        assert_eq!(select(0.0, xs(), m), F32xN([X[0], 0.0, X[2], 0.0]));
    }

    #[test]
    fn scalar_and_lane_forms_agree_lane_by_lane() {
        let (x, y) = (xs(), F32xN(Y));
        agrees(abs(x), |i| abs(X[i]));
        agrees(sign(x), |i| sign(X[i]));
        agrees(floor(x), |i| floor(X[i]));
        agrees(ceil(x), |i| ceil(X[i]));
        agrees(fract(x), |i| fract(X[i]));
        agrees(trunc(x), |i| trunc(X[i]));
        agrees(round(x), |i| round(X[i]));
        agrees(saturate(x), |i| saturate(X[i]));
        agrees(sqrt(x), |i| sqrt(X[i]));
        agrees(inverse_sqrt(x), |i| inverse_sqrt(X[i]));
        agrees(exp(x), |i| exp(X[i]));
        agrees(exp2(x), |i| exp2(X[i]));
        agrees(log(x), |i| log(X[i]));
        agrees(log2(x), |i| log2(X[i]));
        agrees(sin(x), |i| sin(X[i]));
        agrees(cos(x), |i| cos(X[i]));
        agrees(tan(x), |i| tan(X[i]));
        agrees(fmod(x, y), |i| fmod(X[i], Y[i]));
        agrees(min(x, 0.5), |i| min(X[i], 0.5));
        agrees(max(0.5, x), |i| max(0.5, X[i]));
        agrees(clamp(x, -1.0, y), |i| clamp(X[i], -1.0, Y[i]));
        agrees(mix(x, y, 0.3), |i| mix(X[i], Y[i], 0.3));
        agrees(step(y, x), |i| step(Y[i], X[i]));
        agrees(smoothstep(x, y, 0.1), |i| smoothstep(X[i], Y[i], 0.1));
        agrees(pow(x, y), |i| pow(X[i], Y[i]));
        agrees(atan2(x, y), |i| atan2(X[i], Y[i]));
        agrees(length(x), |i| length(X[i]));
        agrees(distance(x, y), |i| distance(X[i], Y[i]));

        let a = Vec3x4::new(x, y, x * y - 1.0);
        let b = Vec3x4::new(y, F32x4::splat(0.25), -x);
        let (a_, b_) = (|i: usize| a.lane(i), |i: usize| b.lane(i));
        agrees(length(a), |i| length(a_(i)));
        agrees(dot(a, b), |i| dot(a_(i), b_(i)));
        agrees(distance(a, b), |i| distance(a_(i), b_(i)));
        for i in 0..4 {
            assert_eq!(cross(a, b).lane(i), cross(a_(i), b_(i)));
            assert_eq!(normalize(a).lane(i), normalize(a_(i)));
            assert_eq!(reflect(a, b).lane(i), reflect(a_(i), b_(i)));
            assert_eq!(mix(a, b, x).lane(i), mix(a_(i), b_(i), X[i]));
            assert_eq!(clamp(a, 0.0, 1.0).lane(i), clamp(a_(i), 0.0, 1.0));
            assert_eq!(min(a, Vec3::ONE).lane(i), min(a_(i), Vec3::ONE));
            assert_eq!(vec3(x, 1.0, y).lane(i), Vec3::new(X[i], 1.0, Y[i]));
            assert_eq!(
                vec4(0.0, x, 2.0, y).lane(i),
                Vec4::new(0.0, X[i], 2.0, Y[i])
            );
            assert_eq!(vec2(y, x).lane(i), Vec2::new(Y[i], X[i]));
            assert_eq!(vec3_splat(x).lane(i), Vec3::splat(X[i]));
        }
        let ints = I32xN([-5, 0, 3, i32::MIN]);
        assert_eq!(abs(ints), I32xN([5, 0, 3, i32::MIN]));
        assert_eq!(clamp(ints, -1, 2), I32xN([-1, 0, 2, -1]));
        assert_eq!(sign(ints), I32xN([-1, 0, 1, -1]));
        assert_eq!(max(U32xN([1, 9, 3, 4]), 4u32), U32xN([4, 9, 4, 4]));
    }

    #[test]
    fn untyped_literals_infer_as_f32() {
        let x = 0.75_f32;
        let l = xs();
        let v = Vec3::new(0.5, 2.0, -1.0);
        let a: f32 = min(x, 0.5);
        let b: F32x4 = min(0.5, l);
        let c: f32 = min(0.5, 0.25);
        let d: Vec3 = clamp(v, 0.0, 1.0);
        let e: Vec3 = mix(v, Vec3::ONE, 0.5);
        let f: Vec3x4 = mix(v, Vec3::ONE, l);
        let g: f32 = smoothstep(0.0, 1.0, 0.5);
        let h: Vec3 = vec3(0.0, 1.0, 2.0);
        let k: Vec4 = vec4_splat(0.5);
        assert_eq!((a, b.lane(0), c), (0.5, -2.5, 0.25));
        assert_eq!(d, Vec3::new(0.5, 1.0, 0.0));
        assert_eq!(e, Vec3::new(0.75, 1.5, 0.0));
        assert_eq!(f.lane(3), mix(v, Vec3::ONE, X[3]));
        assert_eq!((g, h, k), (0.5, Vec3::new(0.0, 1.0, 2.0), Vec4::splat(0.5)));
    }

    #[test]
    fn mixed_uniform_and_lane_expressions_compile() {
        let x = xs();
        let uv = Vec2x4::new(F32xN(Y), F32x4::splat(0.5));
        let a = x * 2.0 + uv.x;
        let v = vec3(a, 1.0, a) * 0.5 - Vec3::ONE;
        let w = lift(normalize(v + Vec3::Z) * length(uv) + 2.0 * uv.xyx());
        let s = dot(w, Vec3::X) + fract(uv.y) - clamp(a, 0.0, 1.0);
        for i in 0..4 {
            let (x, uv) = (X[i], Vec2::new(Y[i], 0.5));
            let a = x * 2.0 + uv.x;
            let v = vec3(a, 1.0, a) * 0.5 - Vec3::ONE;
            let w = normalize(v + Vec3::Z) * length(uv) + 2.0 * glam::Vec2Swizzles::xyx(uv);
            let s_ = dot(w, Vec3::X) + fract(uv.y) - clamp(a, 0.0, 1.0);
            assert_eq!(s.lane(i), s_);
        }
    }

    /// A quad of `a + b*x + c*y` over pixel offsets (0,0), (1,0), (0,1), (1,1).
    fn plane(a: f32, b: f32, c: f32) -> F32x4 {
        F32x4::from_fn(|i| a + b * (i % 2) as f32 + c * (i / 2) as f32)
    }

    #[test]
    fn derivatives_of_linear_inputs_are_exact_in_both_forms() {
        let p = plane(0.25, 3.0, -0.5);
        for d in [ddx(p), ddx_fine(p), ddx_coarse(p)] {
            assert_eq!(d, F32x4::splat(3.0));
        }
        for d in [ddy(p), ddy_fine(p), ddy_coarse(p)] {
            assert_eq!(d, F32x4::splat(-0.5));
        }
        for d in [fwidth(p), fwidth_fine(p), fwidth_coarse(p)] {
            assert_eq!(d, F32x4::splat(3.5));
        }
        let v = Vec2x4::new(plane(1.0, 2.0, 0.0), plane(0.0, 0.0, 4.0));
        assert_eq!(ddx(v).lane(1), Vec2::new(2.0, 0.0));
        assert_eq!(ddy_coarse(v).lane(3), Vec2::new(0.0, 4.0));
    }

    #[test]
    fn nonlinear_input_shows_fine_differs_from_coarse_in_the_lower_row() {
        // x*y over the quad: [0, 0, 0, 1].
        let p = F32xN([0.0, 0.0, 0.0, 1.0]);
        assert_eq!(ddx_fine(p), F32xN([0.0, 0.0, 1.0, 1.0]));
        assert_eq!(ddx_coarse(p), F32xN([0.0; 4]));
        assert_eq!(ddy_fine(p), F32xN([0.0, 1.0, 0.0, 1.0]));
        assert_eq!(ddy_coarse(p), F32xN([0.0; 4]));
        assert_ne!(ddx_fine(p).lane(2), ddx_coarse(p).lane(2));
        assert_ne!(ddx_fine(p).lane(3), ddx_coarse(p).lane(3));
    }

    #[test]
    fn derivatives_of_uniform_values_are_zero() {
        assert_eq!(ddx(5.0), 0.0);
        assert_eq!(fwidth_coarse(-2.0), 0.0);
        assert_eq!(ddy(Vec3::new(1.0, 2.0, 3.0)), Vec3::ZERO);
        assert_eq!(ddx(F32x4::splat(7.0)), F32x4::splat(0.0));
    }
}
