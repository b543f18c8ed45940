//! Arithmetic operators on lane types, for every mix of uniform and lane operands that
//! glam and the primitive types allow, so that a shader body type-checks unchanged when
//! some of its values become lanes.
//!
//! Float arithmetic is lane by lane with Rust's operators (`%` is Rust's exact truncated
//! remainder, as the untouched scalar function computes it; the `fmod` intrinsic is
//! WGSL's `x - y * trunc(x / y)`). Integer arithmetic follows WGSL: it wraps,
//! `e / 0 == e`, `e % 0 == 0`, `i32::MIN / -1 == i32::MIN` and `i32::MIN % -1 == 0`, and
//! shift amounts are taken modulo 32.

use core::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, BitXor, BitXorAssign, Div, DivAssign,
    Mul, MulAssign, Neg, Not, Rem, RemAssign, Shl, ShlAssign, Shr, ShrAssign, Sub, SubAssign,
};

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use super::{BoolxN, F32xN, I32xN, Mat3xN, Mat4xN, U32xN, Vec2xN, Vec3xN, Vec4xN};

/// `impl Op<$R> for $L` with `$body` computing lanes from `a: $A` and `b: $B`
/// (the operands converted with `From`), for every width `W` (one side is lanes).
macro_rules! binop {
    ($Op:ident, $op:ident, $L:ty, $R:ty => $Out:ty, |$a:ident: $A:ty, $b:ident: $B:ty| $body:expr) => {
        impl<const W: usize> $Op<$R> for $L {
            type Output = $Out;
            #[inline]
            fn $op(self, rhs: $R) -> $Out {
                let $a: $A = self.into();
                let $b: $B = rhs.into();
                $body
            }
        }
    };
}

/// Compound assignment from the binary operator, for every right-hand side the binary
/// operator accepts with `Self` as its result.
macro_rules! assign_from_binop {
    ($L:ty: $($OpAssign:ident $op_assign:ident $Op:ident $op:ident),+) => {$(
        impl<R, const W: usize> $OpAssign<R> for $L
        where
            $L: $Op<R, Output = $L>,
        {
            #[inline]
            fn $op_assign(&mut self, rhs: R) {
                *self = $Op::$op(*self, rhs);
            }
        }
    )+};
}

// ---- f32 lanes ----------------------------------------------------------------------

macro_rules! f32_binop {
    ($Op:ident, $op:ident, $sym:tt) => {
        binop!($Op, $op, F32xN<W>, F32xN<W> => F32xN<W>, |a: F32xN<W>, b: F32xN<W>| a.zip(b, |x, y| x $sym y));
        binop!($Op, $op, F32xN<W>, f32 => F32xN<W>, |a: F32xN<W>, b: F32xN<W>| a.zip(b, |x, y| x $sym y));
        binop!($Op, $op, f32, F32xN<W> => F32xN<W>, |a: F32xN<W>, b: F32xN<W>| a.zip(b, |x, y| x $sym y));
    };
}

f32_binop!(Add, add, +);
f32_binop!(Sub, sub, -);
f32_binop!(Mul, mul, *);
f32_binop!(Div, div, /);
f32_binop!(Rem, rem, %);

impl<const W: usize> Neg for F32xN<W> {
    type Output = F32xN<W>;
    #[inline]
    fn neg(self) -> F32xN<W> {
        self.map(|x| -x)
    }
}

assign_from_binop!(F32xN<W>: AddAssign add_assign Add add, SubAssign sub_assign Sub sub,
    MulAssign mul_assign Mul mul, DivAssign div_assign Div div, RemAssign rem_assign Rem rem);

// ---- integer lanes ------------------------------------------------------------------

macro_rules! int_lanes {
    ($L:ident, $T:ident) => {
        int_binop!($L, $T, Add, add, |x: $T, y: $T| x.wrapping_add(y));
        int_binop!($L, $T, Sub, sub, |x: $T, y: $T| x.wrapping_sub(y));
        int_binop!($L, $T, Mul, mul, |x: $T, y: $T| x.wrapping_mul(y));
        int_binop!($L, $T, Div, div, |x: $T, y: $T| if y == 0 { x } else { x.wrapping_div(y) });
        int_binop!($L, $T, Rem, rem, |x: $T, y: $T| if y == 0 { 0 } else { x.wrapping_rem(y) });
        int_binop!($L, $T, BitAnd, bitand, |x: $T, y: $T| x & y);
        int_binop!($L, $T, BitOr, bitor, |x: $T, y: $T| x | y);
        int_binop!($L, $T, BitXor, bitxor, |x: $T, y: $T| x ^ y);

        binop!(Shl, shl, $L<W>, U32xN<W> => $L<W>, |a: $L<W>, b: U32xN<W>| $L(core::array::from_fn(|i| a.0[i].wrapping_shl(b.0[i]))));
        binop!(Shl, shl, $L<W>, u32 => $L<W>, |a: $L<W>, b: U32xN<W>| $L(core::array::from_fn(|i| a.0[i].wrapping_shl(b.0[i]))));
        binop!(Shl, shl, $T, U32xN<W> => $L<W>, |a: $L<W>, b: U32xN<W>| $L(core::array::from_fn(|i| a.0[i].wrapping_shl(b.0[i]))));
        binop!(Shr, shr, $L<W>, U32xN<W> => $L<W>, |a: $L<W>, b: U32xN<W>| $L(core::array::from_fn(|i| a.0[i].wrapping_shr(b.0[i]))));
        binop!(Shr, shr, $L<W>, u32 => $L<W>, |a: $L<W>, b: U32xN<W>| $L(core::array::from_fn(|i| a.0[i].wrapping_shr(b.0[i]))));
        binop!(Shr, shr, $T, U32xN<W> => $L<W>, |a: $L<W>, b: U32xN<W>| $L(core::array::from_fn(|i| a.0[i].wrapping_shr(b.0[i]))));

        impl<const W: usize> Not for $L<W> {
            type Output = $L<W>;
            #[inline]
            fn not(self) -> $L<W> {
                self.map(|x| !x)
            }
        }

        assign_from_binop!($L<W>: AddAssign add_assign Add add, SubAssign sub_assign Sub sub,
            MulAssign mul_assign Mul mul, DivAssign div_assign Div div,
            RemAssign rem_assign Rem rem, BitAndAssign bitand_assign BitAnd bitand,
            BitOrAssign bitor_assign BitOr bitor, BitXorAssign bitxor_assign BitXor bitxor,
            ShlAssign shl_assign Shl shl, ShrAssign shr_assign Shr shr);
    };
}

macro_rules! int_binop {
    ($L:ident, $T:ident, $Op:ident, $op:ident, $f:expr) => {
        binop!($Op, $op, $L<W>, $L<W> => $L<W>, |a: $L<W>, b: $L<W>| a.zip(b, $f));
        binop!($Op, $op, $L<W>, $T => $L<W>, |a: $L<W>, b: $L<W>| a.zip(b, $f));
        binop!($Op, $op, $T, $L<W> => $L<W>, |a: $L<W>, b: $L<W>| a.zip(b, $f));
    };
}

int_lanes!(I32xN, i32);
int_lanes!(U32xN, u32);

impl<const W: usize> Neg for I32xN<W> {
    type Output = I32xN<W>;
    #[inline]
    fn neg(self) -> I32xN<W> {
        self.map(i32::wrapping_neg)
    }
}

// ---- bool lanes ---------------------------------------------------------------------

macro_rules! bool_binop {
    ($Op:ident, $op:ident, $sym:tt) => {
        binop!($Op, $op, BoolxN<W>, BoolxN<W> => BoolxN<W>, |a: BoolxN<W>, b: BoolxN<W>| a.zip(b, |x, y| x $sym y));
        binop!($Op, $op, BoolxN<W>, bool => BoolxN<W>, |a: BoolxN<W>, b: BoolxN<W>| a.zip(b, |x, y| x $sym y));
        binop!($Op, $op, bool, BoolxN<W> => BoolxN<W>, |a: BoolxN<W>, b: BoolxN<W>| a.zip(b, |x, y| x $sym y));
    };
}

bool_binop!(BitAnd, bitand, &);
bool_binop!(BitOr, bitor, |);
bool_binop!(BitXor, bitxor, ^);

impl<const W: usize> Not for BoolxN<W> {
    type Output = BoolxN<W>;
    #[inline]
    fn not(self) -> BoolxN<W> {
        self.map(|x| !x)
    }
}

assign_from_binop!(BoolxN<W>: BitAndAssign bitand_assign BitAnd bitand,
    BitOrAssign bitor_assign BitOr bitor, BitXorAssign bitxor_assign BitXor bitxor);

// ---- vector lanes -------------------------------------------------------------------

/// Lane vectors and matrices as their parts (the `F32xN` components of a vector, the
/// columns of a matrix), so each operator is written once per kind of type.
trait Parts: Sized {
    type Part: Copy;
    fn map_parts(self, f: impl Fn(Self::Part) -> Self::Part) -> Self;
    fn zip_parts(self, b: Self, f: impl Fn(Self::Part, Self::Part) -> Self::Part) -> Self;
}

macro_rules! parts {
    ($($L:ident: $P:ident { $($c:ident),+ });+ $(;)?) => {$(
        impl<const W: usize> Parts for $L<W> {
            type Part = $P<W>;
            #[inline]
            fn map_parts(self, f: impl Fn($P<W>) -> $P<W>) -> Self {
                $L { $($c: f(self.$c)),+ }
            }
            #[inline]
            fn zip_parts(self, b: Self, f: impl Fn($P<W>, $P<W>) -> $P<W>) -> Self {
                $L { $($c: f(self.$c, b.$c)),+ }
            }
        }
    )+};
}

parts! {
    Vec2xN: F32xN { x, y };
    Vec3xN: F32xN { x, y, z };
    Vec4xN: F32xN { x, y, z, w };
    Mat3xN: Vec3xN { x_axis, y_axis, z_axis };
    Mat4xN: Vec4xN { x_axis, y_axis, z_axis, w_axis };
}

/// Broadcasts a scalar into every component of a lane vector, for the vector-scalar
/// operators (glam's `Vec3 * f32`, which WGSL writes as a splat).
macro_rules! vector_from_scalar {
    ($L:ident, $($c:ident),+) => {
        impl<const W: usize> From<F32xN<W>> for $L<W> {
            #[inline]
            fn from(s: F32xN<W>) -> Self {
                Self { $($c: s),+ }
            }
        }

        impl<const W: usize> From<f32> for $L<W> {
            #[inline]
            fn from(s: f32) -> Self {
                let s = F32xN::splat(s);
                Self { $($c: s),+ }
            }
        }
    };
}

vector_from_scalar!(Vec2xN, x, y);
vector_from_scalar!(Vec3xN, x, y, z);
vector_from_scalar!(Vec4xN, x, y, z, w);

macro_rules! vector_binop {
    ($L:ty, $T:ident, $Op:ident, $op:ident) => {
        vector_binop!(@pairs $L, $Op, $op,
            ($L, $L), ($L, $T), ($T, $L), ($L, F32xN<W>), (F32xN<W>, $L), ($L, f32), (f32, $L),
            ($T, F32xN<W>), (F32xN<W>, $T));
    };
    (@pairs $L:ty, $Op:ident, $op:ident, $(($A:ty, $B:ty)),+) => {$(
        binop!($Op, $op, $A, $B => $L, |a: $L, b: $L| a.zip_parts(b, $Op::$op));
    )+};
}

macro_rules! vector_ops {
    ($L:ty, $T:ident) => {
        vector_binop!($L, $T, Add, add);
        vector_binop!($L, $T, Sub, sub);
        vector_binop!($L, $T, Mul, mul);
        vector_binop!($L, $T, Div, div);
        vector_binop!($L, $T, Rem, rem);

        impl<const W: usize> Neg for $L {
            type Output = $L;
            #[inline]
            fn neg(self) -> $L {
                self.map_parts(Neg::neg)
            }
        }

        assign_from_binop!($L: AddAssign add_assign Add add, SubAssign sub_assign Sub sub,
            MulAssign mul_assign Mul mul, DivAssign div_assign Div div,
            RemAssign rem_assign Rem rem);
    };
}

vector_ops!(Vec2xN<W>, Vec2);
vector_ops!(Vec3xN<W>, Vec3);
vector_ops!(Vec4xN<W>, Vec4);

// ---- matrix lanes -------------------------------------------------------------------

/// `m * v` in glam's order of operations (`((c0 * x + c1 * y) + c2 * z) + c3 * w`), so
/// each lane equals glam's `Mat * Vec` exactly.
#[inline]
fn mat3_mul_vec3<const W: usize>(m: Mat3xN<W>, v: Vec3xN<W>) -> Vec3xN<W> {
    m.x_axis * v.x + m.y_axis * v.y + m.z_axis * v.z
}

/// See [`mat3_mul_vec3`].
#[inline]
fn mat4_mul_vec4<const W: usize>(m: Mat4xN<W>, v: Vec4xN<W>) -> Vec4xN<W> {
    m.x_axis * v.x + m.y_axis * v.y + m.z_axis * v.z + m.w_axis * v.w
}

macro_rules! matrix_ops {
    ($L:ty, $T:ident, $VL:ty, $V:ident, $mul_vec:ident) => {
        matrix_ops!(@mat_vec $L, $VL, $mul_vec, ($L, $VL), ($T, $VL), ($L, $V));
        matrix_ops!(@mat_mat $L, $mul_vec, ($L, $L), ($T, $L), ($L, $T));
        matrix_ops!(@componentwise Add add $L, ($L, $L), ($T, $L), ($L, $T));
        matrix_ops!(@componentwise Sub sub $L, ($L, $L), ($T, $L), ($L, $T));
        matrix_ops!(@scale $L, ($L, f32), ($L, F32xN<W>), ($T, F32xN<W>));
        matrix_ops!(@scale_left $L, (f32, $L), (F32xN<W>, $L), (F32xN<W>, $T));

        impl<const W: usize> Neg for $L {
            type Output = $L;
            #[inline]
            fn neg(self) -> $L {
                self.map_parts(Neg::neg)
            }
        }

        assign_from_binop!($L: AddAssign add_assign Add add, SubAssign sub_assign Sub sub,
            MulAssign mul_assign Mul mul);
    };
    (@mat_vec $L:ty, $VL:ty, $mul_vec:ident, $(($A:ty, $B:ty)),+) => {$(
        binop!(Mul, mul, $A, $B => $VL, |m: $L, v: $VL| $mul_vec(m, v));
    )+};
    (@mat_mat $L:ty, $mul_vec:ident, $(($A:ty, $B:ty)),+) => {$(
        binop!(Mul, mul, $A, $B => $L, |a: $L, b: $L| b.map_parts(|col| $mul_vec(a, col)));
    )+};
    (@componentwise $Op:ident $op:ident $L:ty, $(($A:ty, $B:ty)),+) => {$(
        binop!($Op, $op, $A, $B => $L, |a: $L, b: $L| a.zip_parts(b, $Op::$op));
    )+};
    (@scale $L:ty, $(($A:ty, $B:ty)),+) => {$(
        binop!(Mul, mul, $A, $B => $L, |a: $L, s: F32xN<W>| a.map_parts(|col| col * s));
    )+};
    (@scale_left $L:ty, $(($A:ty, $B:ty)),+) => {$(
        binop!(Mul, mul, $A, $B => $L, |s: F32xN<W>, a: $L| a.map_parts(|col| s * col));
    )+};
}

matrix_ops!(Mat3xN<W>, Mat3, Vec3xN<W>, Vec3, mat3_mul_vec3);
matrix_ops!(Mat4xN<W>, Mat4, Vec4xN<W>, Vec4, mat4_mul_vec4);

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]
mod tests {
    use super::*;
    use crate::dsl::lanes::{F32x4, I32x4, Mat3x4, Mat4x4, U32x4, Vec3x4, Vec4x4};

    const A: [f32; 4] = [1.5, -2.25, 7.0, -0.0];
    const B: [f32; 4] = [0.5, 3.0, -2.5, 4.0];

    /// The scalar computation of lane `i`.
    type LaneOf = fn(usize) -> Vec3;

    fn v3(i: usize) -> Vec3 {
        Vec3::new(A[i], B[i], A[i] * B[i] - 1.0)
    }

    #[test]
    fn float_operators_match_scalar_lane_by_lane() {
        let (a, b) = (F32xN(A), F32xN(B));
        for i in 0..4 {
            assert_eq!((a + b).lane(i), A[i] + B[i]);
            assert_eq!((a - 2.0).lane(i), A[i] - 2.0);
            assert_eq!((3.0 * b).lane(i), 3.0 * B[i]);
            assert_eq!((a / b).lane(i), A[i] / B[i]);
            assert_eq!((a % b).lane(i), A[i] % B[i]);
            assert_eq!((-a).lane(i), -A[i]);
        }
        let mut c = a;
        c += 1.0;
        c *= b;
        c -= a;
        c /= 2.0;
        c %= F32x4::splat(5.0);
        for i in 0..4 {
            assert_eq!(c.lane(i), (((A[i] + 1.0) * B[i] - A[i]) / 2.0) % 5.0);
        }
    }

    #[test]
    fn float_remainder_is_truncated() {
        let r = F32xN([-7.5, 7.5, -7.5, 7.5]) % F32xN([2.0, 2.0, -2.0, -2.0]);
        assert_eq!(r, F32xN([-1.5, 1.5, -1.5, 1.5]));
    }

    #[test]
    fn vector_operators_broadcast_both_ways() {
        let v = Vec3x4::from_fn(v3);
        let s = F32xN(B);
        let u = Vec3::new(2.0, -1.0, 0.5);
        let results: [(Vec3x4, LaneOf); 9] = [
            (v + v, |i| v3(i) + v3(i)),
            (v - u, |i| v3(i) - Vec3::new(2.0, -1.0, 0.5)),
            (u * v, |i| Vec3::new(2.0, -1.0, 0.5) * v3(i)),
            (v / s, |i| v3(i) / B[i]),
            (s * v, |i| B[i] * v3(i)),
            (v % 2.0, |i| v3(i) % 2.0),
            (2.0 - v, |i| 2.0 - v3(i)),
            (u * s, |i| Vec3::new(2.0, -1.0, 0.5) * B[i]),
            (s / u, |i| B[i] / Vec3::new(2.0, -1.0, 0.5)),
        ];
        for (k, (lanes, scalar)) in results.iter().enumerate() {
            for i in 0..4 {
                assert_eq!(lanes.lane(i), scalar(i), "case {k}, lane {i}");
            }
        }
        let mut w = v;
        w += u;
        w *= 0.5;
        w -= s;
        for i in 0..4 {
            assert_eq!(w.lane(i), (v3(i) + u) * 0.5 - B[i]);
            assert_eq!((-v).lane(i), -v3(i));
        }
    }

    #[test]
    fn integer_division_follows_wgsl() {
        let a = I32xN([7, -7, i32::MIN, 5]);
        let b = I32xN([2, 2, -1, 0]);
        assert_eq!(a / b, I32xN([3, -3, i32::MIN, 5]));
        assert_eq!(a % b, I32xN([1, -1, 0, 0]));
        assert_eq!(
            U32xN([9, 9, 0, 1]) / U32xN([2, 0, 3, 1]),
            U32xN([4, 9, 0, 1])
        );
        assert_eq!(
            U32xN([9, 9, 0, 1]) % U32xN([2, 0, 3, 1]),
            U32xN([1, 0, 0, 0])
        );
    }

    #[test]
    fn integer_arithmetic_wraps() {
        let a = I32xN([i32::MAX, i32::MIN, 3, -4]);
        assert_eq!(a + 1, I32xN([i32::MIN, i32::MIN + 1, 4, -3]));
        assert_eq!(-a, I32xN([-i32::MAX, i32::MIN, -3, 4]));
        assert_eq!(U32x4::splat(0) - 1u32, U32x4::splat(u32::MAX));
        assert_eq!(I32x4::splat(1) << 33u32, I32x4::splat(2));
        assert_eq!(2 * a, I32xN([-2, 0, 6, -8]));
    }

    #[test]
    fn bool_operators_are_lane_wise() {
        let a = BoolxN([true, true, false, false]);
        let b = BoolxN([true, false, true, false]);
        assert_eq!(a & b, BoolxN([true, false, false, false]));
        assert_eq!(a | b, BoolxN([true, true, true, false]));
        assert_eq!(a ^ true, BoolxN([false, false, true, true]));
        assert_eq!(!a, BoolxN([false, false, true, true]));
    }

    #[test]
    fn matrix_products_match_glam_lane_by_lane() {
        let m3 = Mat3::from_cols_array(&[1.0, 2.0, 3.0, -4.0, 5.5, 6.0, 0.25, -8.0, 9.0]);
        let m4 = Mat4::from_cols_array(&[
            1.0, 2.0, 3.0, 4.0, -5.0, 6.0, 7.5, 8.0, 9.0, 0.1, 11.0, 12.0, 13.0, 14.0, -15.0, 16.0,
        ]);
        let m3l = Mat3x4::from_fn(|i| m3 * (i as f32 + 0.5));
        let m4l = Mat4x4::from_fn(|i| m4 * (1.0 - i as f32));
        let v3l = Vec3x4::from_fn(v3);
        let v4l = Vec4x4::from_fn(|i| v3(i).extend(A[i] - 3.0));
        for i in 0..4 {
            assert_eq!((m3 * v3l).lane(i), m3 * v3l.lane(i));
            assert_eq!((m3l * v3l).lane(i), m3l.lane(i) * v3l.lane(i));
            assert_eq!((m3l * v3(0)).lane(i), m3l.lane(i) * v3(0));
            assert_eq!((m4 * v4l).lane(i), m4 * v4l.lane(i));
            assert_eq!((m4l * v4l).lane(i), m4l.lane(i) * v4l.lane(i));
            assert_eq!((m4l * m4).lane(i), m4l.lane(i) * m4);
            assert_eq!((m4 * m4l).lane(i), m4 * m4l.lane(i));
            assert_eq!((m3l * m3l).lane(i), m3l.lane(i) * m3l.lane(i));
            assert_eq!((m3l * 2.0).lane(i), m3l.lane(i) * 2.0);
            assert_eq!((F32xN(B) * m4).lane(i), B[i] * m4);
            assert_eq!((m3l + m3).lane(i), m3l.lane(i) + m3);
            assert_eq!((-m4l).lane(i), -m4l.lane(i));
        }
    }
}
