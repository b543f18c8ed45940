//! Values as the IR builder passes them around while lowering a function body.

use crate::ir::{FnBuilder, Loc};
use naga::{Expression, Handle, Literal};

/// A value in a function being built.
///
/// Untyped Rust literals stay abstract until an operand, parameter or declared type
/// fixes their type, as rustc does; places (local variables, uniform blocks and their
/// members) stay pointers until read, so `material.rate` loads one member, not the block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val {
    /// A value expression.
    Expr(Handle<Expression>),
    /// A pointer expression: a `let mut` variable, a uniform block, or a member of one.
    Place(Handle<Expression>),
    /// An unsuffixed float literal (`{float}`).
    AbstractFloat(f64),
    /// An unsuffixed integer literal (`{integer}`).
    AbstractInt(i64),
    /// The result of a call to a function without a result.
    Unit,
}

/// Rust values that can appear in DSL code as constants (`const` items, glam constants
/// such as `Vec3::ZERO`, suffixed literals).
pub trait IntoVal {
    /// Lowers the value into the function being built.
    fn into_val(self, f: &mut FnBuilder<'_>, loc: Loc) -> Val;
}

impl IntoVal for Val {
    fn into_val(self, _: &mut FnBuilder<'_>, _: Loc) -> Val {
        self
    }
}

macro_rules! literal_into_val {
    ($t:ty, $variant:ident) => {
        impl IntoVal for $t {
            fn into_val(self, f: &mut FnBuilder<'_>, loc: Loc) -> Val {
                Val::Expr(f.literal(Literal::$variant(self), loc))
            }
        }
    };
}
literal_into_val!(f32, F32);
literal_into_val!(i32, I32);
literal_into_val!(u32, U32);
literal_into_val!(bool, Bool);

macro_rules! vector_into_val {
    ($t:ty) => {
        impl IntoVal for $t {
            fn into_val(self, f: &mut FnBuilder<'_>, loc: Loc) -> Val {
                let components: Vec<Val> = self
                    .to_array()
                    .iter()
                    .map(|&c| Val::Expr(f.literal(Literal::F32(c), loc)))
                    .collect();
                f.compose(<$t as crate::ir::ShaderType>::ir_type, &components, loc)
            }
        }
    };
}
vector_into_val!(glam::Vec2);
vector_into_val!(glam::Vec3);
vector_into_val!(glam::Vec4);

impl IntoVal for glam::Mat3 {
    fn into_val(self, f: &mut FnBuilder<'_>, loc: Loc) -> Val {
        let columns: Vec<Val> = [self.x_axis, self.y_axis, self.z_axis]
            .into_iter()
            .map(|c| c.into_val(f, loc))
            .collect();
        f.compose(
            <glam::Mat3 as crate::ir::ShaderType>::ir_type,
            &columns,
            loc,
        )
    }
}

impl IntoVal for glam::Mat4 {
    fn into_val(self, f: &mut FnBuilder<'_>, loc: Loc) -> Val {
        let columns: Vec<Val> = [self.x_axis, self.y_axis, self.z_axis, self.w_axis]
            .into_iter()
            .map(|c| c.into_val(f, loc))
            .collect();
        f.compose(
            <glam::Mat4 as crate::ir::ShaderType>::ir_type,
            &columns,
            loc,
        )
    }
}

/// The naga type of `[T; N]`: a fixed-size array whose stride is `T`'s size rounded up to
/// its alignment, as WGSL lays arrays out.
pub fn array_type<T: crate::ir::ShaderType, const N: usize>(
    mb: &mut crate::ir::ModuleBuilder,
) -> naga::Handle<naga::Type> {
    let base = T::ir_type(mb);
    let layout = T::LAYOUT;
    let stride = layout.size.div_ceil(layout.align) * layout.align;
    let size = u32::try_from(N)
        .ok()
        .and_then(core::num::NonZeroU32::new)
        .map_or(naga::ArraySize::Dynamic, naga::ArraySize::Constant);
    mb.insert_type(None, naga::TypeInner::Array { base, size, stride })
}

/// A `const` table (`const BAYER: [f32; 16] = [..]`): the array composed of its elements.
impl<T: IntoVal + crate::ir::ShaderType + Copy, const N: usize> IntoVal for [T; N] {
    fn into_val(self, f: &mut FnBuilder<'_>, loc: Loc) -> Val {
        let elements: Vec<Val> = self.iter().map(|&e| e.into_val(f, loc)).collect();
        f.compose(array_type::<T, N>, &elements, loc)
    }
}
