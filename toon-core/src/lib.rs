//! toon: shading functions written once in Rust, run on the CPU (scalar and 2x2 quads)
//! and cross-compiled through naga IR to WGSL, GLSL ES 3.00, SPIR-V, MSL and HLSL.
//!
//! The data flow is the module order: [`dsl`] (what shader code is written with) →
//! [`ir`] (building naga modules) → [`shading`] (the technique) → [`program`] (entry
//! points and passes) → [`export`] (targets and the interface manifest).

/// The naga version toon builds IR with (the one wgpu uses); name it through here so
/// every crate agrees on one version.
pub use naga;

// The macros name `::toon_core`, so the crate's own shader code can use them too.
extern crate self as toon_core;

#[doc(hidden)]
pub use inventory;

pub mod accuracy;
pub mod dsl;
pub mod emulate;
pub mod export;
pub mod ir;
pub mod mesh;
pub mod program;
pub mod scene;
pub mod shading;
pub mod sim;

#[cfg(test)]
mod test_rng;
