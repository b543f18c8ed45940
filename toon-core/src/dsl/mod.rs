//! The DSL vocabulary: `use toon_core::dsl::*;` brings the `#[shader]` macro, glam's
//! types, constructors, intrinsics, lane types and texture handles into scope.

pub mod lanes;
pub mod math;
pub mod texture;

pub use glam::{Mat3, Mat4, Vec2, Vec2Swizzles, Vec3, Vec3Swizzles, Vec4, Vec4Swizzles};
pub use lanes::*;
pub use math::*;
pub use texture::*;
