//! Why a scene could not be loaded. Every error that comes from a file names the file,
//! the line and column, and (for values) the key, so it can be fixed without guessing.

use std::fmt;
use std::path::PathBuf;

use crate::mesh::MeshError;

/// A place in a scene file: `file:line:column` (1-based; columns count characters).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The scene's name as given to the loader (usually its path).
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text`.
    pub fn at(file: &str, text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = text.get(..offset).unwrap_or(text);
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Location {
            file: file.to_owned(),
            line,
            column,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// A scene that cannot be loaded or resized.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file cannot be read.
    #[error("{}: cannot read the scene file", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML, or not the scene schema (unknown key, wrong type, missing key): the
    /// TOML reader's own message, which quotes the line.
    #[error("{at}: {message}")]
    Syntax {
        /// Where.
        at: Location,
        /// The TOML reader's message.
        message: String,
    },
    /// A value outside its range.
    #[error("{at}: `{key}` {message}")]
    Value {
        /// Where the value is.
        at: Location,
        /// The key's full path (`object[0].material.repeat_rate`).
        key: String,
        /// What is wrong and what is accepted.
        message: String,
    },
    /// A texture file that is missing or cannot be decoded.
    #[error("{at}: `{key}`: cannot load the texture {}", path.display())]
    Texture {
        /// Where the path is written.
        at: Location,
        /// The map's key.
        key: String,
        /// The file, as resolved against the scene's folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A mesh that cannot be generated or loaded.
    #[error("{at}: `{key}`: cannot build {what}")]
    Mesh {
        /// Where the mesh is described.
        at: Location,
        /// The mesh's key.
        key: String,
        /// The mesh, in words (`the glTF model models/gem.gltf`, `a sphere`).
        what: String,
        /// Why (boxed: glTF errors are large, and errors should stay cheap to return).
        #[source]
        source: Box<MeshError>,
    },
    /// An output size outside the limits (from [`super::Scene::with_resolution`]).
    #[error("resolution {width}x{height}: `{key}` {message}")]
    Resolution {
        /// The requested width.
        width: u64,
        /// The requested height.
        height: u64,
        /// `width` or `height`.
        key: &'static str,
        /// What is accepted.
        message: String,
    },
}
