//! toon: shading functions written once in Rust, run on the CPU (scalar and 2x2 quads)
//! and cross-compiled through naga IR to WGSL, GLSL ES 3.00, SPIR-V, MSL and HLSL.
//!
//! The data flow is the module order: [`dsl`] (what shader code is written with) →
//! [`ir`] (building naga modules) → [`shading`] (the technique) → [`program`] (entry
//! points and passes) → [`export`] (targets and the interface manifest). Above them, behind
//! features the default turns on: `scene` and `mesh` (scene files, glTF models),
//! `emulate` (an IR interpreter), `sim` (the CPU renderer) and `accuracy`. With
//! `default-features = false` the crate is the DSL, the IR and the exporters, without
//! `image`, `gltf` or `toml`.
//!
//! # Write a shader and emit it
//!
//! A `#[shader]` function is ordinary Rust that also has a naga IR form; a vertex and a
//! fragment entry point make a pass that [`export::emit`] writes for every target.
//!
//! ```
//! use toon_core::dsl::*;
//! use toon_core::export::{emit, PassModule, Target};
//!
//! #[shader]
//! pub fn posterize(x: f32, levels: f32) -> f32 {
//!     floor(x * levels) / levels
//! }
//!
//! #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
//! pub struct Varyings {
//!     #[builtin(position)]
//!     pub clip: Vec4,
//!     #[location(0)]
//!     pub uv: Vec2,
//! }
//!
//! #[shader(vertex)]
//! pub fn fullscreen_vs(#[location(0)] position: Vec2) -> Varyings {
//!     Varyings {
//!         clip: vec4(position.x, position.y, 0.0, 1.0),
//!         uv: position * 0.5 + 0.5,
//!     }
//! }
//!
//! #[shader(fragment)]
//! pub fn posterize_fs(v: Varyings) -> Vec4 {
//!     let l = posterize(v.uv.x, 4.0);
//!     vec4(l, l, l, 1.0)
//! }
//!
//! // The function on the CPU, and its twin on a 2x2 quad:
//! assert_eq!(posterize(0.74, 4.0), 0.5);
//! let quad: [f32; 4] = posterize::quad(Lanes::<f32>::from([0.1, 0.3, 0.6, 0.9]), 4.0).into();
//! assert_eq!(quad, [0.0, 0.25, 0.5, 0.75]);
//!
//! // Both entry points in one module, written as WGSL and GLSL ES:
//! let mut builder = toon_core::ir::ModuleBuilder::new();
//! fullscreen_vs::ir(&mut builder);
//! posterize_fs::ir(&mut builder);
//! let pass = PassModule::new("posterize", builder.finish().expect("validates"));
//! let files = emit(&[pass], &[Target::Wgsl, Target::GlslEs]).expect("exports");
//! let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
//! assert_eq!(names, ["posterize.wgsl", "posterize.vert", "posterize.frag", "interface.json"]);
//! ```
//!
//! # Unit-test it against the GPU
//!
//! `toon_wgpu::eval` (crate `toon-wgpu`) runs the same IR on a real driver and returns
//! Rust values, so a test compares the GPU with the function above input by input; its
//! crate docs open with that example.
//!
//! # Render a scene
//!
//! With the `sim` feature (on by default), a scene file or the built-in scene renders on
//! the CPU through the shading functions' quad twins; `toon_wgpu::render` draws the same
//! scene on the GPU.
//!
//! ```
//! # #[cfg(feature = "sim")] {
//! use toon_core::scene::Scene;
//! use toon_core::sim::{render, SimOptions};
//!
//! let mut scene = Scene::default_scene();
//! (scene.width, scene.height) = (64, 36);
//! let image = render(&scene, &SimOptions::default()).expect("renders");
//! assert_eq!(image.dimensions(), (64, 36));
//! # }
//! ```

#![cfg_attr(docsrs, feature(doc_cfg))]

/// The naga version toon builds IR with (the one wgpu uses); name it through here so
/// every crate agrees on one version.
pub use naga;

// The macros name `::toon_core`, so the crate's own shader code can use them too.
extern crate self as toon_core;

#[doc(hidden)]
pub use inventory;

pub mod bind;
pub mod declare;
pub mod dsl;
pub mod export;
pub mod ir;
pub mod program;
pub mod shading;

#[cfg(feature = "accuracy")]
pub mod accuracy;
#[cfg(feature = "emulate")]
pub mod emulate;
#[cfg(feature = "scene")]
pub mod mesh;
#[cfg(feature = "sim")]
pub mod motion;
#[cfg(feature = "scene")]
pub mod scene;
#[cfg(feature = "sim")]
pub mod sim;

#[cfg(test)]
mod test_rng;
