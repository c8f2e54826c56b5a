//! The typed errors of glTF reading, editing and writing.

use std::path::PathBuf;

/// What went wrong while reading, editing or writing an asset.
///
/// Every variant names the file (`file`, as given by the caller) and, where
/// it applies, the place inside the document as a glTF JSON path such as
/// `animations[0].samplers[2].output`.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// Reading a file (the asset itself, a buffer or an image) failed at
    /// the operating-system level, e.g. it does not exist.
    #[error("{file}: cannot read {path}: {source}", path = path.display())]
    Read {
        /// The asset being loaded.
        file: String,
        /// The file that could not be read.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Writing an output file (or creating its temporary file) failed.
    #[error("cannot write {path}: {source}", path = path.display())]
    Write {
        /// The file that could not be written.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The GLB container framing is broken: bad magic, version, header
    /// length, or a chunk running past the end of the file.
    #[error("{file}: GLB: {reason}")]
    Glb {
        /// The asset being loaded.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// The JSON text does not parse, or its root is not an object.
    #[error("{file}: JSON: {reason}")]
    Json {
        /// The asset being loaded.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// A URI of a buffer or image is refused: absolute, with a scheme
    /// (`file:` included), leaving the asset's folder, badly
    /// percent-encoded, or naming something that is not a regular file.
    #[error("{file}: {place}: URI {uri:?} refused: {reason}")]
    Uri {
        /// The asset being loaded.
        file: String,
        /// Where the URI stands, e.g. `buffers[1].uri`.
        place: String,
        /// The URI as written in the document.
        uri: String,
        /// Why it is refused.
        reason: String,
    },
    /// The document breaks a structural rule of glTF 2.0 that this crate
    /// relies on: an index out of range, a missing required member, an
    /// accessor past the end of its buffer view, a bad animation key.
    #[error("{file}: {place}: {reason}")]
    Invalid {
        /// The asset being loaded or edited.
        file: String,
        /// Where, e.g. `animations[0].samplers[2].output`.
        place: String,
        /// What is wrong.
        reason: String,
    },
    /// The output name ends neither in `.gltf` nor in `.glb`.
    #[error("{path}: output must end in .gltf or .glb", path = path.display())]
    UnknownContainer {
        /// The output path.
        path: PathBuf,
    },
    /// Saving would replace the input or one of its resources and
    /// `in_place` was not set.
    #[error("{path} is an input of {file}; refusing to overwrite it unless saving in place", path = path.display())]
    WouldOverwrite {
        /// The asset that was loaded.
        file: String,
        /// The output file that is also an input.
        path: PathBuf,
    },
}

impl IoError {
    /// Shorthand for [`IoError::Invalid`].
    pub(crate) fn invalid(file: &str, place: impl Into<String>, reason: impl Into<String>) -> Self {
        IoError::Invalid {
            file: file.to_string(),
            place: place.into(),
            reason: reason.into(),
        }
    }
}
