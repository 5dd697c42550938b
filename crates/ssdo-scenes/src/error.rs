//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while building, loading or validating a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A file could not be opened or read.
    #[error("{}: cannot read file: {source}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A line of an OBJ file is malformed.
    #[error("{}:{line}: {kind}", path.display())]
    Obj {
        /// The OBJ file.
        path: PathBuf,
        /// 1-based line number of the offending line.
        line: usize,
        /// What is wrong with the line.
        kind: ObjErrorKind,
    },
    /// An OBJ file parsed but holds no usable (non-degenerate) triangle.
    #[error("{}: no non-degenerate triangles ({degenerate_skipped} degenerate skipped)", path.display())]
    EmptyMesh {
        /// The OBJ file.
        path: PathBuf,
        /// How many degenerate triangles were skipped.
        degenerate_skipped: usize,
    },
    /// A TOML scene file is not valid TOML or does not match the scene-file schema.
    #[error("{}: {message}", path.display())]
    SceneFile {
        /// The scene file.
        path: PathBuf,
        /// The TOML parser's message (it names the line and column).
        message: String,
    },
    /// A glTF file is malformed, truncated or holds what the loader cannot use.
    #[error("{}: {message}", path.display())]
    Gltf {
        /// The glTF file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A scene path has an extension other than `.obj`, `.gltf`, `.glb` or `.toml`.
    #[error("{}: unsupported scene file extension (expected .obj, .gltf, .glb or .toml)", path.display())]
    UnsupportedExtension {
        /// The offending path.
        path: PathBuf,
    },
    /// `builtin` was asked for a scene that does not exist.
    #[error("unknown built-in scene `{name}`; valid names: {}", valid.join(", "))]
    UnknownBuiltin {
        /// The requested name.
        name: String,
        /// The valid built-in names.
        valid: Vec<&'static str>,
    },
    /// A scene, mesh or camera fails a consistency check.
    #[error("invalid scene `{scene}`: {message}")]
    Invalid {
        /// Name of the scene (or file) being checked.
        scene: String,
        /// What is wrong.
        message: String,
    },
}

/// The ways a single OBJ line can be malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjErrorKind {
    /// A token that should be a number is not one (or is not finite).
    #[error("expected a finite number, found `{token}`")]
    BadNumber {
        /// The offending token.
        token: String,
    },
    /// A token that should be a face index is not a non-zero integer.
    #[error("expected a non-zero integer index, found `{token}`")]
    BadIndex {
        /// The offending token.
        token: String,
    },
    /// A statement has fewer values than it needs (a truncated line).
    #[error("`{keyword}` needs at least {expected} values, found {found} (truncated line?)")]
    TooFewValues {
        /// The statement keyword (`v`, `vn`, `f`, ...).
        keyword: String,
        /// The minimum number of values.
        expected: usize,
        /// How many were present.
        found: usize,
    },
    /// A face refers to a vertex, texture coordinate or normal that does not exist (yet).
    #[error("{what} index {index} out of range (1..={count} defined so far)")]
    IndexOutOfRange {
        /// `vertex`, `texcoord` or `normal`.
        what: &'static str,
        /// The index as written in the file.
        index: i64,
        /// How many elements of that kind were defined before this line.
        count: usize,
    },
    /// A face vertex has a malformed `v/vt/vn` reference.
    #[error("malformed face vertex `{token}`")]
    BadFaceVertex {
        /// The offending token.
        token: String,
    },
    /// tobj refuses the file from this line on, for a reason the line check does not know
    /// (a `w` of zero, a `vt` with one value, a `v` with five values, ...).
    #[error("tobj refuses the file from here: {reason}")]
    Refused {
        /// tobj's error.
        #[source]
        reason: tobj::LoadError,
    },
    /// The mesh has more vertices than a `u32` index can address.
    #[error("too many vertices for 32-bit indices")]
    TooManyVertices,
}

impl SceneError {
    /// Builds an [`SceneError::Invalid`] from a scene name and a message.
    pub fn invalid(scene: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError::Invalid {
            scene: scene.into(),
            message: message.into(),
        }
    }
}
