//! Meshes as the technique needs them: per-face normals for flat shading, averaged
//! normals (welded by position, angle-weighted) in the tangent slot for the outline.

mod error;
pub mod generate;
pub mod gltf;
mod preprocess;

pub use error::MeshError;
pub use preprocess::{PreprocessReport, WELD_EPSILON_RELATIVE};

use crate::program::interface::ToonVertex;

/// A triangle list ready to draw: every face's three vertices carry its face normal, and
/// `tangent` carries the averaged normal of the welded position. Front faces are
/// counter-clockwise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Name for messages (the glTF mesh and primitive, or the generator).
    pub name: String,
    /// Vertices, already split per face.
    pub vertices: Vec<ToonVertex>,
    /// Triangle list indices into `vertices`.
    pub indices: Vec<u32>,
}
