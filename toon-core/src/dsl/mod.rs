//! The DSL vocabulary: `use toon_core::dsl::*;` brings the `#[shader]` macro, glam's
//! types, constructors, intrinsics, lane types and texture handles into scope.
//!
//! ```
//! use toon_core::dsl::*;
//!
//! #[shader]
//! pub fn posterize(x: f32, levels: f32) -> f32 {
//!     floor(x * levels) / levels
//! }
//!
//! // The function itself, on the CPU:
//! assert_eq!(posterize(0.74, 4.0), 0.5);
//! // Its twin on a 2x2 quad of lanes:
//! let quad: [f32; 4] = posterize::quad(Lanes::<f32>::from([0.1, 0.3, 0.6, 0.9]), 4.0).into();
//! assert_eq!(quad, [0.0, 0.25, 0.5, 0.75]);
//! // And on two quads at once, eight lanes (what the CPU simulator runs):
//! let lanes = Lanes::<f32, 8>::from([0.1, 0.3, 0.6, 0.9, 0.0, 0.5, 0.99, 1.0]);
//! let pair: [f32; 8] = posterize::pair(lanes, 4.0).into();
//! assert_eq!(pair, [0.0, 0.25, 0.5, 0.75, 0.0, 0.5, 0.75, 1.0]);
//! // Its naga IR, validated, ready for toon_core::export:
//! let module = posterize::module();
//! assert_eq!(module.functions.len(), 1);
//! ```
//!
//! The language is described in `docs/dsl.md`.

pub mod contracts;
pub mod intrinsics;
pub mod lanes;
pub mod math;
pub mod scalar_ops;
pub mod stable;
pub mod texture;
pub mod twin;

pub use crate::ir::UniformBlock;
pub use glam::{
    BVec2, BVec3, BVec4, Mat3, Mat4, Vec2, Vec2Swizzles, Vec3, Vec3Swizzles, Vec4, Vec4Swizzles,
};
pub use intrinsics::*;
pub use lanes::*;
pub use math::*;
pub use stable::*;
pub use texture::*;
pub use toon_macros::{shader, ShaderIo, Uniform};
