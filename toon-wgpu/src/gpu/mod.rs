//! The GPU side, in the order of the data flow: [`device`] opens an adapter and a
//! device, [`resources`] reflects a module's bindings into layouts and fills them with
//! the caller's data, [`offscreen`] draws into a texture and reads it back.
//!
//! Everything reports failures as [`GpuError`] rather than panicking, because a missing
//! driver or a module wgpu rejects is an expected condition for a command-line tool
//! and for tests that may run without a GPU.

pub mod device;
pub mod error;
pub mod offscreen;
pub mod resources;

pub use device::{test_gpu, Gpu};
pub use error::GpuError;
pub use offscreen::{DepthTest, DrawDesc, DrawOutput, Indices, VertexBuffer};
pub use resources::Binding;
