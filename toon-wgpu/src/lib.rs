//! toon on the GPU: naga modules built by toon-core are handed to wgpu as IR — or, to
//! prove the files users ship, as the emitted WGSL text or SPIR-V binaries — drawn
//! offscreen and read back, so GPU output can be compared with the CPU twins of the same
//! shading functions.

pub mod eval;
pub mod gpu;
pub mod render;

pub use gpu::{
    test_gpu, Binding, DepthTest, DrawDesc, DrawOutput, Gpu, GpuError, Indices, VertexBuffer,
};
