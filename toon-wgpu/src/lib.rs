//! toon on the GPU: naga modules built by toon-core are handed to wgpu as IR — or, to
//! prove the files users ship, as the emitted WGSL text or SPIR-V binaries — drawn
//! offscreen and read back, so GPU output can be compared with the CPU twins of the same
//! shading functions.
//!
//! # Unit-test a shader function against the GPU
//!
//! [`eval`] runs a `#[shader]` function's IR on the driver over a batch of inputs and
//! returns Rust values, to compare with the function itself.
//!
//! ```
//! use toon_core::shading::outline_width;
//! use toon_wgpu::eval::Evaluator;
//!
//! // `None` means no GPU adapter: the test is skipped (TOON_REQUIRE_GPU=1 fails it).
//! let Some(gpu) = toon_wgpu::test_gpu() else { return };
//! let inputs: Vec<(f32, f32, f32, f32)> =
//!     (0..1000).map(|i| (i as f32 * 0.001, 0.1, 0.01, 0.2)).collect();
//! let on_gpu: Vec<f32> = Evaluator::new(gpu).run(outline_width::ir, &inputs).unwrap();
//! for (&(t, s, lo, hi), gpu_width) in inputs.iter().zip(on_gpu) {
//!     // One correctly rounded product and a clamp: identical on both sides.
//!     assert_eq!(gpu_width, outline_width(t, s, lo, hi));
//! }
//! ```
//!
//! # Render a scene
//!
//! [`render::GpuRenderer`] draws a toon scene (a scene file, or the built-in one) with
//! both passes and reads the frame back.
//!
//! ```
//! use toon_core::scene::Scene;
//! use toon_wgpu::render::{GpuRenderer, RenderOptions};
//!
//! let Some(gpu) = toon_wgpu::test_gpu() else { return };
//! let mut scene = Scene::default_scene();
//! (scene.width, scene.height) = (160, 90);
//! let frame = GpuRenderer::new(&gpu)
//!     .unwrap()
//!     .render(&scene, &RenderOptions::default())
//!     .unwrap();
//! assert_eq!(frame.image.dimensions(), (160, 90));
//! ```

// The `toon` command lives in the library rather than in the binary so that it compiles
// beside toon-core's code generation (a library needs only its dependencies' metadata),
// leaving the binary nothing but the link: a cold `cargo build --release` ends that much
// sooner.
pub mod cli;
pub mod eval;
pub mod gpu;
pub mod render;

pub use gpu::{
    test_gpu, Binding, DepthTest, DrawDesc, DrawOutput, Gpu, GpuError, Indices, VertexBuffer,
};
