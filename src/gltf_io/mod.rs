//! Lossless glTF 2.0 reading and writing: an [`Asset`] keeps the document
//! as an order-preserving JSON tree and each buffer where its bytes are,
//! so what the tool does not change is written back as it was read.
//! docs/io.md describes each stage.
//!
//! | stage | module | entry |
//! |---|---|---|
//! | container, GLB framing, JSON, resources | `read`, `uri`, `json` | [`Asset::load`], [`Asset::from_slice`] |
//! | where buffer bytes are (file ranges, memory, new chunks) | `store` | [`MEMORY_BUDGET_BYTES`] |
//! | accessors, sparse, normalized, `EXT_meshopt_compression` | `accessor`, `meshopt` | |
//! | channels to tracks, after structural checks | `channels` | [`Asset::channels`], [`Asset::decode_channel`] |
//! | the node hierarchy (parents, skins, cameras, lights) | `rig` | |
//! | new keys for a sampler | `edit` | [`Asset::set_sampler_keys`] |
//! | unused data removed, buffers compacted | `prune`, `refs` | [`Asset::prune_unused`] |
//! | the container the name asks for, atomic files | `write` | [`Asset::save`] |
//! | what went wrong, and where | `error` | [`IoError`] |
//!
//! ```
//! use gltf_pace::gltf_io::{Asset, SaveOptions};
//! use gltf_pace::track::TargetPath;
//!
//! let asset = Asset::load(std::path::Path::new("fixtures/camera_path.gltf"))?;
//! let channels = asset.channels()?;
//! let dolly = &channels[0];
//! assert_eq!(dolly.info.target, Some(TargetPath::Translation));
//! assert_eq!(dolly.info.node_name.as_deref(), Some("Camera"));
//! assert_eq!(dolly.track.len(), 12);
//!
//! let dir = tempfile::tempdir()?;
//! asset.save(&dir.path().join("camera.glb"), &SaveOptions::default())?;
//! let again = Asset::load(&dir.path().join("camera.glb"))?;
//! assert_eq!(again.channels()?, channels);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use serde_json::Value;
use std::path::PathBuf;

mod accessor;
mod channels;
mod edit;
mod error;
mod json;
mod meshopt;
mod prune;
mod read;
pub(crate) mod refs;
mod rig;
mod store;
pub(crate) mod uri;
mod write;

pub(crate) use channels::Owner;
pub use channels::{Channel, ChannelInfo};
pub(crate) use edit::StagedKeys;
pub use error::IoError;
pub use prune::PruneReport;
pub(crate) use rig::Rig;
pub use store::MEMORY_BUDGET_BYTES;
#[cfg(feature = "cli")]
pub(crate) use write::{resolved, temporaries};
pub use write::{Buffers, SaveOptions, Saved};

/// The bytes of one `buffers[i]` entry.
#[derive(Debug, Clone)]
pub(crate) struct BufferData {
    /// `None` for a buffer that has no data of its own (no `uri` and not
    /// the GLB BIN chunk, e.g. an `EXT_meshopt_compression` fallback).
    pub data: Option<store::Layout>,
}

impl BufferData {
    /// The buffer's length in bytes, `None` without data.
    pub fn len(&self) -> Option<u64> {
        self.data.as_ref().map(|d| d.len)
    }
}

/// An input accessor written by [`Asset::set_sampler_keys`], for sharing
/// among samplers given identical f32 times.
#[derive(Debug, Clone)]
pub(crate) struct NewInput {
    /// Hash of the f32 time bytes.
    pub hash: u64,
    /// The chunk holding those bytes.
    pub chunk: usize,
    /// The accessor.
    pub accessor: usize,
}

/// Where an image's pixels live.
#[derive(Debug, Clone)]
pub(crate) enum ImageSource {
    /// In the document: a data URI or a buffer view.
    Inline,
    /// A file beside the asset.
    File {
        /// The percent-decoded path relative to the asset's folder.
        relative: String,
        /// The file on disk.
        path: PathBuf,
    },
}

/// A glTF 2.0 asset held losslessly: the JSON tree plus, per buffer, where
/// its bytes are (see the module docs). Clones share the input files and
/// the new chunks, which never change once written.
#[derive(Debug, Clone)]
pub struct Asset {
    /// Name used in messages (the path it was loaded from).
    pub(crate) name: String,
    /// The file it was loaded from, if any.
    pub(crate) source: Option<PathBuf>,
    /// The document.
    pub(crate) doc: Value,
    /// One entry per `buffers[i]`.
    pub(crate) buffers: Vec<BufferData>,
    /// One entry per `images[i]`.
    pub(crate) images: Vec<ImageSource>,
    /// True for a `.gltf` none of whose buffers lives in a file of its own
    /// (data URIs only): saved as `.gltf`, it stays self-contained.
    pub(crate) embedded: bool,
    /// For each `buffers[i]` read from a file, its relative path as the
    /// document names it (percent-decoded), which an in-place save keeps.
    pub(crate) buffer_files: Vec<Option<String>>,
    /// What loading passed over and kept as written (an image that
    /// cannot be read), one line each, naming the place.
    pub(crate) warnings: Vec<String>,
    /// Canonical paths of the input file and every resource it read.
    pub(crate) input_files: Vec<PathBuf>,
    /// True once anything was edited.
    pub(crate) edited: bool,
    /// Input accessors written by [`Asset::set_sampler_keys`], for sharing.
    pub(crate) new_inputs: Vec<NewInput>,
    /// New bytes written by edits.
    pub(crate) chunks: std::sync::Arc<store::Chunks>,
}

impl Asset {
    /// The name used in messages (the loaded path).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file the asset was loaded from (`None` for [`Asset::from_slice`]).
    pub fn source(&self) -> Option<&std::path::Path> {
        self.source.as_deref()
    }

    /// What loading passed over and kept as written, one line each
    /// (an image file that cannot be read: the animation does not need it).
    pub fn load_warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The JSON document (read-only).
    pub fn document(&self) -> &Value {
        &self.doc
    }

    /// True once [`Asset::set_sampler_keys`] changed anything.
    pub fn is_edited(&self) -> bool {
        self.edited
    }

    /// Length in bytes of buffer `i`, `None` when it does not exist or
    /// has no data.
    pub fn buffer_len(&self, i: usize) -> Option<u64> {
        self.buffers.get(i)?.len()
    }

    /// Reads the whole of buffer `i` into memory (from the input file,
    /// memory or new chunks, as it is laid out now); `Ok(None)` when it
    /// does not exist or has no data. Errors when an input file cannot be
    /// read or was changed since it was loaded.
    pub fn read_buffer(&self, i: usize) -> Result<Option<Vec<u8>>, IoError> {
        let Some(layout) = self.buffers.get(i).and_then(|b| b.data.as_ref()) else {
            return Ok(None);
        };
        let mut out = Vec::new();
        store::write_buffer(layout, &self.chunks, &mut out)
            .map_err(|source| self.read_error(layout, source))?;
        Ok(Some(out))
    }

    /// An [`IoError::Read`] for a failed read of `layout`'s bytes, naming
    /// its file (or the scratch folder for new chunks).
    pub(crate) fn read_error(&self, layout: &store::Layout, source: std::io::Error) -> IoError {
        let path = match &layout.base {
            store::Base::File { file, .. } => file.path.clone(),
            _ => self.source.clone().unwrap_or_else(store::scratch_dir),
        };
        IoError::Read {
            file: self.name.clone(),
            path,
            source,
        }
    }

    /// The top-level array `key`, empty when absent or not an array.
    pub(crate) fn root_array(&self, key: &str) -> &[Value] {
        self.doc
            .get(key)
            .and_then(Value::as_array)
            .map_or(&[], |v| v)
    }

    /// Load-time structural checks: the root has `asset.version`, every
    /// accessor, buffer-view and buffer reference is an in-range index,
    /// and every buffer view lies inside its buffer.
    fn check_structure(&self) -> Result<(), IoError> {
        let file = &self.name;
        let version = self
            .doc
            .get("asset")
            .and_then(|a| a.get("version"))
            .and_then(Value::as_str);
        if version.is_none() {
            return Err(IoError::invalid(file, "asset.version", "is missing"));
        }
        for key in [
            "accessors",
            "bufferViews",
            "buffers",
            "meshes",
            "nodes",
            "animations",
            "images",
            "skins",
        ] {
            if let Some(v) = self.doc.get(key) {
                if !v.is_array() {
                    return Err(IoError::invalid(file, key, "is not an array"));
                }
            }
        }
        self.check_refs()?;
        for i in 0..self.root_array("bufferViews").len() {
            let place = format!("bufferViews[{i}]");
            let view = json::object_at(file, &self.root_array("bufferViews")[i], &place)?;
            let buffer = json::req_index(file, view, "buffer", &place)?;
            if self.buffers[buffer].data.is_some() {
                self.view_range(i, &place)?;
            }
        }
        Ok(())
    }

    /// Errors unless every accessor, buffer-view and buffer reference is
    /// an in-range index (the first that is not, in [`refs::visit_refs`]
    /// order).
    fn check_refs(&self) -> Result<(), IoError> {
        let file = &self.name;
        let lens = [
            self.root_array("accessors").len(),
            self.root_array("bufferViews").len(),
            self.buffers.len(),
        ];
        let mut doc = self.doc.clone();
        let mut first_err = None;
        refs::visit_refs(&mut doc, &mut |kind, v, place| {
            if first_err.is_some() {
                return;
            }
            let (len, what) = match kind {
                refs::RefKind::Accessor => (lens[0], "accessor"),
                refs::RefKind::BufferView => (lens[1], "bufferView"),
                refs::RefKind::Buffer => (lens[2], "buffer"),
            };
            match json::as_index(v) {
                Some(i) if i < len => {}
                Some(i) => {
                    first_err = Some(IoError::invalid(
                        file,
                        place,
                        format!("{what} {i} does not exist ({len} {what}s)"),
                    ))
                }
                None => {
                    first_err = Some(IoError::invalid(
                        file,
                        place,
                        "is not a non-negative integer",
                    ))
                }
            }
        });
        first_err.map_or(Ok(()), Err)
    }
}
