//! The operators of a `#[shader]` function's own Rust form, with WGSL's meaning.
//!
//! Rust and WGSL agree on float arithmetic but not on integers: Rust panics (in debug
//! builds) on `i32::MAX + 1`, `x / 0`, `i32::MIN % -1` and `x << 32`, where WGSL
//! defines a result. So `#[shader]` writes the function's `+ - * / % << >>`, their
//! compound assignments and unary `-` as calls of the functions here, and the function
//! computes on the CPU what the GPU computes:
//!
//! - integer `+ - *` and unary `-` wrap;
//! - `e / 0 == e`, `e % 0 == 0`, `i32::MIN / -1 == i32::MIN`, `i32::MIN % -1 == 0`
//!   (naga's SPIR-V, HLSL and MSL back ends guard the divisor the same way);
//! - the shift amount is a `u32` taken modulo 32 (WGSL requires a `u32` amount);
//! - float operators are glam's and Rust's own.
//!
//! The `quad` and `pair` twins get the same meaning from the lane types
//! (`dsl::lanes`), and the IR from `toon_core::ir`. `& | ^ !` mean the same in Rust and
//! WGSL, so they stay Rust's.
//!
//! The operand pairs are the ones the DSL has: two values of one type, or a vector or
//! matrix and its scalar, a matrix and its column vector. Another pair is a compile
//! error at the operator, naming both types.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use super::lanes::{BoolxN, F32xN, I32xN, Mat3xN, Mat4xN, U32xN, Vec2xN, Vec3xN, Vec4xN};

macro_rules! operator_trait {
    ($Trait:ident, $method:ident, $assign:ident, $sym:literal, $message:literal, $label:literal) => {
        #[doc = concat!("`a ", $sym, " b` in a shader function's Rust form.")]
        #[diagnostic::on_unimplemented(
            message = $message,
            label = $label,
            note = "operands are two values of one type, or a vector or matrix and its scalar (a matrix and its column vector for `*`)",
            note = "write float literals with a point (`2.0`) and convert with `as` (`i as f32`)"
        )]
        pub trait $Trait<Rhs> {
            /// The result's type.
            type Output;
            #[doc = concat!("`self ", $sym, " rhs` with WGSL's meaning.")]
            fn $method(self, rhs: Rhs) -> Self::Output;
        }

        #[doc = concat!("`a ", $sym, " b`, as `#[shader]` writes it.")]
        #[inline(always)]
        // The result is a parameter, not `A::Output`: a pair without an impl is then one
        // error (the bound), not a second one for the projection.
        pub fn $method<A: $Trait<B, Output = O>, B, O>(a: A, b: B) -> O {
            a.$method(b)
        }

        #[doc = concat!("`*a ", $sym, "= b`, as `#[shader]` writes it.")]
        #[inline(always)]
        pub fn $assign<A: $Trait<B, Output = A> + Copy, B>(a: &mut A, b: B) {
            *a = (*a).$method(b);
        }
    };
}

operator_trait!(
    ShaderAdd,
    add,
    add_assign,
    "+",
    "`{Self} + {Rhs}` is not an operation shader code has",
    "cannot add these in shader code"
);
operator_trait!(
    ShaderSub,
    sub,
    sub_assign,
    "-",
    "`{Self} - {Rhs}` is not an operation shader code has",
    "cannot subtract these in shader code"
);
operator_trait!(
    ShaderMul,
    mul,
    mul_assign,
    "*",
    "`{Self} * {Rhs}` is not an operation shader code has",
    "cannot multiply these in shader code"
);
operator_trait!(
    ShaderDiv,
    div,
    div_assign,
    "/",
    "`{Self} / {Rhs}` is not an operation shader code has",
    "cannot divide these in shader code"
);
operator_trait!(
    ShaderRem,
    rem,
    rem_assign,
    "%",
    "`{Self} % {Rhs}` is not an operation shader code has",
    "cannot take the remainder of these in shader code"
);
operator_trait!(
    ShaderShl,
    shl,
    shl_assign,
    "<<",
    "`{Self} << {Rhs}` is not an operation shader code has",
    "cannot shift these in shader code (the amount of a shift is a `u32`)"
);
operator_trait!(
    ShaderShr,
    shr,
    shr_assign,
    ">>",
    "`{Self} >> {Rhs}` is not an operation shader code has",
    "cannot shift these in shader code (the amount of a shift is a `u32`)"
);

/// `-a` in a shader function's Rust form.
#[diagnostic::on_unimplemented(
    message = "`-{Self}` is not an operation shader code has",
    label = "cannot negate this in shader code",
    note = "`u32` has no negation in WGSL; write `0u32 - x`, which wraps"
)]
pub trait ShaderNeg {
    /// The result's type.
    type Output;
    /// `-self` with WGSL's meaning.
    fn neg(self) -> Self::Output;
}

/// `-a`, as `#[shader]` writes it.
#[inline(always)]
pub fn neg<A: ShaderNeg<Output = O>, O>(a: A) -> O {
    a.neg()
}

/// Float operators: glam's and Rust's own.
macro_rules! float_op {
    ($Trait:ident, $method:ident, $Std:ident; $($L:ty, $R:ty => $Out:ty;)+) => {$(
        impl $Trait<$R> for $L {
            type Output = $Out;
            #[inline(always)]
            fn $method(self, rhs: $R) -> $Out {
                core::ops::$Std::$method(self, rhs)
            }
        }
    )+};
}

/// Componentwise operators of a float scalar or vector type with itself and its scalar.
macro_rules! float_componentwise {
    ($($V:ty),+) => {$(
        float_op!(ShaderAdd, add, Add; $V, $V => $V; $V, f32 => $V; f32, $V => $V;);
        float_op!(ShaderSub, sub, Sub; $V, $V => $V; $V, f32 => $V; f32, $V => $V;);
        float_op!(ShaderMul, mul, Mul; $V, $V => $V; $V, f32 => $V; f32, $V => $V;);
        float_op!(ShaderDiv, div, Div; $V, $V => $V; $V, f32 => $V; f32, $V => $V;);
        float_op!(ShaderRem, rem, Rem; $V, $V => $V; $V, f32 => $V; f32, $V => $V;);
        impl ShaderNeg for $V {
            type Output = $V;
            #[inline(always)]
            fn neg(self) -> $V {
                -self
            }
        }
    )+};
}

float_componentwise!(Vec2, Vec3, Vec4);
float_op!(ShaderAdd, add, Add; f32, f32 => f32;);
float_op!(ShaderSub, sub, Sub; f32, f32 => f32;);
float_op!(ShaderMul, mul, Mul; f32, f32 => f32;);
float_op!(ShaderDiv, div, Div; f32, f32 => f32;);
float_op!(ShaderRem, rem, Rem; f32, f32 => f32;);

impl ShaderNeg for f32 {
    type Output = f32;
    #[inline(always)]
    fn neg(self) -> f32 {
        -self
    }
}

/// Matrix operators glam has: sums and products of matrices, a matrix times its column
/// vector, a matrix and a scalar.
macro_rules! matrix_ops {
    ($($M:ty, $V:ty);+) => {$(
        float_op!(ShaderAdd, add, Add; $M, $M => $M;);
        float_op!(ShaderSub, sub, Sub; $M, $M => $M;);
        float_op!(ShaderMul, mul, Mul; $M, $M => $M; $M, $V => $V; $M, f32 => $M; f32, $M => $M;);
        float_op!(ShaderDiv, div, Div; $M, f32 => $M; f32, $M => $M;);
        impl ShaderNeg for $M {
            type Output = $M;
            #[inline(always)]
            fn neg(self) -> $M {
                -self
            }
        }
    )+};
}

matrix_ops!(Mat3, Vec3; Mat4, Vec4);

/// Integer operators with WGSL's meaning (see the module's documentation).
macro_rules! integer_ops {
    ($($T:ty),+) => {$(
        impl ShaderAdd<$T> for $T {
            type Output = $T;
            #[inline(always)]
            fn add(self, rhs: $T) -> $T {
                self.wrapping_add(rhs)
            }
        }
        impl ShaderSub<$T> for $T {
            type Output = $T;
            #[inline(always)]
            fn sub(self, rhs: $T) -> $T {
                self.wrapping_sub(rhs)
            }
        }
        impl ShaderMul<$T> for $T {
            type Output = $T;
            #[inline(always)]
            fn mul(self, rhs: $T) -> $T {
                self.wrapping_mul(rhs)
            }
        }
        impl ShaderDiv<$T> for $T {
            type Output = $T;
            #[inline(always)]
            fn div(self, rhs: $T) -> $T {
                if rhs == 0 { self } else { self.wrapping_div(rhs) }
            }
        }
        impl ShaderRem<$T> for $T {
            type Output = $T;
            #[inline(always)]
            fn rem(self, rhs: $T) -> $T {
                if rhs == 0 { 0 } else { self.wrapping_rem(rhs) }
            }
        }
        impl ShaderShl<u32> for $T {
            type Output = $T;
            #[inline(always)]
            fn shl(self, rhs: u32) -> $T {
                self.wrapping_shl(rhs)
            }
        }
        impl ShaderShr<u32> for $T {
            type Output = $T;
            #[inline(always)]
            fn shr(self, rhs: u32) -> $T {
                self.wrapping_shr(rhs)
            }
        }
    )+};
}

integer_ops!(i32, u32);

impl ShaderNeg for i32 {
    type Output = i32;
    #[inline(always)]
    fn neg(self) -> i32 {
        self.wrapping_neg()
    }
}

// ---- lanes ---------------------------------------------------------------------------
//
// The `quad` and `pair` twins write their operators as these calls too, so that values
// that stay uniform in a twin (loop counters, uniform members) get WGSL's meaning; lane
// types implement it themselves (`dsl::lanes`), and these impls forward to them.

/// Lanes on the left, or a uniform value on the left and lanes on the right: the lane
/// types' own operators. Each impl names its lane type (no blanket impl over every type),
/// so that a mistake on a uniform value is reported once, against the impls it has.
macro_rules! lane_ops {
    ($($Trait:ident $method:ident $Std:ident),+) => {$(
        lane_ops!(@lanes $Trait $method $Std: F32xN, I32xN, U32xN, BoolxN, Vec2xN, Vec3xN, Vec4xN, Mat3xN, Mat4xN);
    )+};
    (@lanes $Trait:ident $method:ident $Std:ident: $($L:ident),+) => {$(
        impl<B, const W: usize> $Trait<B> for $L<W>
        where
            $L<W>: core::ops::$Std<B>,
        {
            type Output = <$L<W> as core::ops::$Std<B>>::Output;
            #[inline(always)]
            fn $method(self, rhs: B) -> Self::Output {
                core::ops::$Std::$method(self, rhs)
            }
        }
        lane_ops!(@uniform $Trait $method $Std $L: f32, i32, u32, Vec2, Vec3, Vec4, Mat3, Mat4);
    )+};
    (@uniform $Trait:ident $method:ident $Std:ident $L:ident: $($U:ty),+) => {$(
        impl<const W: usize> $Trait<$L<W>> for $U
        where
            $U: core::ops::$Std<$L<W>>,
        {
            type Output = <$U as core::ops::$Std<$L<W>>>::Output;
            #[inline(always)]
            fn $method(self, rhs: $L<W>) -> Self::Output {
                core::ops::$Std::$method(self, rhs)
            }
        }
    )+};
}

lane_ops!(ShaderAdd add Add, ShaderSub sub Sub, ShaderMul mul Mul, ShaderDiv div Div,
    ShaderRem rem Rem, ShaderShl shl Shl, ShaderShr shr Shr);

macro_rules! lane_neg {
    ($($L:ident),+) => {$(
        impl<const W: usize> ShaderNeg for $L<W> {
            type Output = $L<W>;
            #[inline(always)]
            fn neg(self) -> $L<W> {
                core::ops::Neg::neg(self)
            }
        }
    )+};
}

lane_neg!(F32xN, I32xN, Vec2xN, Vec3xN, Vec4xN, Mat3xN, Mat4xN);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_follow_wgsl_where_rust_would_panic() {
        assert_eq!(add(i32::MAX, 1), i32::MIN);
        assert_eq!(sub(0u32, 1), u32::MAX);
        assert_eq!(mul(i32::MIN, -1), i32::MIN);
        assert_eq!(div(7i32, 0), 7);
        assert_eq!(div(7u32, 0), 7);
        assert_eq!(rem(7i32, 0), 0);
        assert_eq!(div(i32::MIN, -1), i32::MIN);
        assert_eq!(rem(i32::MIN, -1), 0);
        assert_eq!(rem(-7i32, 2), -1, "truncated, as WGSL's `%`");
        assert_eq!(shl(1u32, 32), 1, "the amount is taken modulo 32");
        assert_eq!(shl(1i32, 31), i32::MIN);
        assert_eq!(shr(-8i32, 1), -4, "arithmetic on i32");
        assert_eq!(shr(u32::MAX, 33), u32::MAX >> 1);
        assert_eq!(neg(i32::MIN), i32::MIN);
        let mut x = i32::MAX;
        add_assign(&mut x, 2);
        assert_eq!(x, i32::MIN + 1);
    }

    #[test]
    fn floats_keep_rusts_and_glams_operators() {
        assert_eq!(div(1.0f32, 0.0), f32::INFINITY);
        assert_eq!(rem(-7.5f32, 2.0), -1.5);
        assert_eq!(mul(2.0, Vec3::ONE), Vec3::splat(2.0));
        assert_eq!(mul(Mat3::IDENTITY, Vec3::X), Vec3::X);
        assert_eq!(neg(Vec2::ONE), Vec2::NEG_ONE);
    }

    #[test]
    fn lanes_forward_to_their_own_wgsl_operators() {
        let x = I32xN([i32::MAX, 7, i32::MIN, -8]);
        assert_eq!(add(x, 1), I32xN([i32::MIN, 8, i32::MIN + 1, -7]));
        assert_eq!(
            div(x, I32xN([1, 0, -1, 2])),
            I32xN([i32::MAX, 7, i32::MIN, -4])
        );
        assert_eq!(shr(x, 33u32), I32xN([i32::MAX >> 1, 3, i32::MIN >> 1, -4]));
        assert_eq!(
            mul(2.0, F32xN([1.0, 2.0, 3.0, 4.0])),
            F32xN([2.0, 4.0, 6.0, 8.0])
        );
        assert_eq!(neg(x), I32xN([-i32::MAX, -7, i32::MIN, 8]));
    }
}
