//! Meshes as the technique needs them: per-face normals for flat shading, averaged
//! normals (welded by position, angle-weighted) as each vertex's `smooth_normal`, for
//! the outline.

mod error;
pub mod generate;
pub mod gltf;
mod preprocess;

pub use error::MeshError;
pub use preprocess::{PreprocessReport, WELD_EPSILON_RELATIVE};

use crate::program::interface::ToonVertex;

/// Bytes of one vertex in a vertex buffer ([`Mesh::vertex_bytes`]): [`ToonVertex`]'s
/// fields as `f32`s, tightly packed in member order: `position` at 0, `normal` at 12,
/// `uv` at 24, `smooth_normal` at 32.
pub const VERTEX_STRIDE: u32 = (3 + 3 + 2 + 3) * 4;

/// A triangle list ready to draw: every face's three vertices carry its face normal, and
/// `smooth_normal` carries the averaged normal of the welded position. Front faces are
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

impl Mesh {
    /// The vertex buffer a host uploads: every vertex in the layout of
    /// [`VERTEX_STRIDE`], little-endian.
    pub fn vertex_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(self.vertices.len() * VERTEX_STRIDE as usize);
        for v in &self.vertices {
            let floats = [
                v.position.x,
                v.position.y,
                v.position.z,
                v.normal.x,
                v.normal.y,
                v.normal.z,
                v.uv.x,
                v.uv.y,
                v.smooth_normal.x,
                v.smooth_normal.y,
                v.smooth_normal.z,
            ];
            for f in floats {
                bytes.extend_from_slice(&f.to_le_bytes());
            }
        }
        bytes
    }
}
