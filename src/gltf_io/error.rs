//! The typed errors of glTF reading, editing and writing.

use std::path::PathBuf;

/// What went wrong while reading, editing or writing an asset.
///
/// Every variant names the file (`file`, as given by the caller) and, where
/// it applies, the place inside the document as a glTF JSON path such as
/// `animations[0].samplers[2].output`. The message names the file once:
/// `file: what is wrong`.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// Reading a file (the asset itself, a buffer or an image) failed at
    /// the operating-system level, e.g. it does not exist.
    #[error("{}", Self::said(self))]
    Read {
        /// The asset being loaded.
        file: String,
        /// The file that could not be read.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Writing an output file (or creating its temporary file) failed.
    #[error("{}", Self::said(self))]
    Write {
        /// The file that could not be written.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is neither a GLB (it does not start with the magic
    /// `glTF`) nor glTF JSON (its text does not open a JSON object).
    #[error("{}", Self::said(self))]
    NotGltf {
        /// The asset being loaded.
        file: String,
        /// What it starts with instead: a few characters of text, or its
        /// first bytes in hexadecimal.
        found: String,
    },
    /// The GLB container framing is broken: bad version, header length,
    /// or a chunk running past the end of the file.
    #[error("{}", Self::said(self))]
    Glb {
        /// The asset being loaded.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// The JSON text does not parse, or its root is not an object.
    #[error("{}", Self::said(self))]
    Json {
        /// The asset being loaded.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// A URI of a buffer or image is refused: absolute, with a scheme
    /// (`file:` included), leaving the asset's folder, badly
    /// percent-encoded, or naming something that is not a regular file.
    #[error("{}", Self::said(self))]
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
    #[error("{}", Self::said(self))]
    Invalid {
        /// The asset being loaded or edited.
        file: String,
        /// Where, e.g. `animations[0].samplers[2].output`.
        place: String,
        /// What is wrong.
        reason: String,
    },
    /// The output name ends neither in `.gltf` nor in `.glb`.
    #[error("{}", Self::said(self))]
    UnknownContainer {
        /// The output path.
        path: PathBuf,
    },
    /// Saving would replace the input or one of its resources and
    /// `in_place` was not set.
    #[error("{}", Self::said(self))]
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

    /// The asset the message is about, when it names one first.
    fn file(&self) -> Option<&str> {
        match self {
            IoError::Read { file, .. }
            | IoError::NotGltf { file, .. }
            | IoError::Glb { file, .. }
            | IoError::Json { file, .. }
            | IoError::Uri { file, .. }
            | IoError::Invalid { file, .. } => Some(file),
            IoError::Write { .. }
            | IoError::UnknownContainer { .. }
            | IoError::WouldOverwrite { .. } => None,
        }
    }

    /// The message without the file it starts with: what a report that
    /// names the file already shows under it (the whole message for an
    /// error that names no asset first).
    pub(crate) fn detail(&self) -> String {
        match self {
            IoError::Read { file, path, source } if path.display().to_string() == *file => {
                source.to_string()
            }
            IoError::Read { path, source, .. } => {
                format!("cannot read {}: {source}", path.display())
            }
            IoError::Write { path, source } => format!("cannot write {}: {source}", path.display()),
            IoError::NotGltf { found, .. } => format!("not a glTF or GLB file: {found}"),
            IoError::Glb { reason, .. } => format!("GLB: {reason}"),
            IoError::Json { reason, .. } => format!("JSON: {reason}"),
            IoError::Uri {
                place, uri, reason, ..
            } => format!("{place}: URI {uri:?} refused: {reason}"),
            IoError::Invalid { place, reason, .. } => format!("{place}: {reason}"),
            IoError::UnknownContainer { path } => {
                format!("{}: output must end in .gltf or .glb", path.display())
            }
            IoError::WouldOverwrite { file, path } => format!(
                "{} is an input of {file}; refusing to overwrite it unless saving in place",
                path.display()
            ),
        }
    }

    /// The whole message: the file, then [`IoError::detail`].
    fn said(&self) -> String {
        match self.file() {
            Some(file) => format!("{file}: {}", self.detail()),
            None => self.detail(),
        }
    }
}
