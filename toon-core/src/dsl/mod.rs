//! The DSL vocabulary: `use toon_core::dsl::*;` brings the `#[shader]` macro, glam's
//! types, constructors, intrinsics, lane types and texture handles into scope.

pub mod intrinsics;
pub mod lanes;
pub mod math;
pub mod texture;

pub use crate::ir::UniformBlock;
pub use glam::{Mat3, Mat4, Vec2, Vec2Swizzles, Vec3, Vec3Swizzles, Vec4, Vec4Swizzles};
pub use intrinsics::*;
pub use lanes::*;
pub use math::*;
pub use texture::*;
pub use toon_macros::{shader, ShaderIo, Uniform};
