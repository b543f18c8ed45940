//! Why a mesh could not be built: every error names the mesh (for glTF, the file, mesh
//! and primitive), so a scene with many objects points at the one at fault.

use std::path::PathBuf;

use glam::{Vec2, Vec3};

/// A mesh that cannot be pre-processed, generated or loaded.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// A position is NaN or infinite: no normal, weld or bounding box is defined for it.
    #[error("mesh `{mesh}`: vertex {vertex} has a non-finite position {position}")]
    NonFinitePosition {
        /// The mesh's name.
        mesh: String,
        /// Index of the vertex in the input positions.
        vertex: usize,
        /// The offending position.
        position: Vec3,
    },
    /// A texture coordinate is NaN or infinite.
    #[error("mesh `{mesh}`: vertex {vertex} has a non-finite texture coordinate {uv}")]
    NonFiniteUv {
        /// The mesh's name.
        mesh: String,
        /// Index of the vertex in the input.
        vertex: usize,
        /// The offending coordinate.
        uv: Vec2,
    },
    /// Texture coordinates were given, but not one per position.
    #[error("mesh `{mesh}`: {found} texture coordinates for {expected} positions")]
    UvCount {
        /// The mesh's name.
        mesh: String,
        /// The number of positions.
        expected: usize,
        /// The number of texture coordinates.
        found: usize,
    },
    /// The index list is not a whole number of triangles.
    #[error("mesh `{mesh}`: {count} indices are not a whole number of triangles")]
    IndexCount {
        /// The mesh's name.
        mesh: String,
        /// The number of indices.
        count: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "mesh `{mesh}`: triangle {triangle} uses vertex {index}, but there are only {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// The mesh's name.
        mesh: String,
        /// Index of the triangle in the input.
        triangle: usize,
        /// The out-of-range vertex index.
        index: u32,
        /// The number of positions.
        vertex_count: usize,
    },
    /// Nothing drawable is left once degenerate triangles are dropped.
    #[error(
        "mesh `{mesh}` has no triangle with a non-zero area ({dropped} degenerate triangles dropped)"
    )]
    NoTriangles {
        /// The mesh's name.
        mesh: String,
        /// How many degenerate triangles were dropped.
        dropped: usize,
    },
    /// The split-per-face vertex list would not fit 32-bit indices.
    #[error("mesh `{mesh}`: {triangles} triangles do not fit 32-bit indices once split per face")]
    TooLarge {
        /// The mesh's name.
        mesh: String,
        /// The number of triangles.
        triangles: usize,
    },
    /// A generator parameter outside its range.
    #[error("mesh generator `{generator}`: `{parameter}` is {value}, but must be {expected}")]
    Parameter {
        /// The generator (`sphere`, `cube`, ...).
        generator: &'static str,
        /// The parameter's name.
        parameter: &'static str,
        /// The value given.
        value: String,
        /// The accepted range, in words.
        expected: String,
    },
    /// The glTF file is missing, unreadable, or not valid glTF.
    #[error("{}: cannot read the glTF file", path.display())]
    GltfRead {
        /// The file.
        path: PathBuf,
        /// What the glTF reader said.
        #[source]
        source: gltf::Error,
    },
    /// A primitive that cannot become triangles (wrong mode, missing or malformed data).
    #[error("{}: mesh {mesh}, primitive {primitive}: {message}", path.display())]
    GltfPrimitive {
        /// The file.
        path: PathBuf,
        /// The mesh, by name (quoted) or `#index`.
        mesh: String,
        /// Index of the primitive in the mesh.
        primitive: usize,
        /// What is wrong with it.
        message: String,
    },
    /// The document as a whole cannot be used (no meshes, a node cycle, a name not found).
    #[error("{}: {message}", path.display())]
    GltfDocument {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
}
