//! Lossless glTF 2.0 reading and writing.
//!
//! An [`Asset`] keeps the document as an order-preserving JSON tree
//! (`serde_json::Value` with `preserve_order` and `arbitrary_precision`,
//! so key order and the text of every number survive) and its buffers as
//! bytes. Nothing the tool does not change is re-encoded: unknown
//! extensions at every level, `extras`, unknown members and defaults left
//! out stay as written.
//!
//! - Reading ([`Asset::load`], [`Asset::from_slice`]): `.gltf` with
//!   external or data-URI buffers, `.glb` with or without a BIN chunk
//!   (glTF 2.0 §4.4). URIs are resolved by [`uri`] alone: data URIs and
//!   relative paths that stay inside the asset's folder.
//! - Tracks ([`Asset::channels`]): every animation channel decoded to a
//!   [`Track`](crate::track::Track) in f64, after checks that name the
//!   place of any fault.
//! - Editing ([`Asset::set_sampler_keys`], [`Asset::prune_unused`]): new
//!   float accessors for a sampler, never editing a shared one in place;
//!   orphans removed and buffers compacted afterwards.
//! - Writing ([`Asset::save`]): the container follows the output name
//!   (`.glb`, or `.gltf` with an external `.bin` or with data URIs);
//!   atomic (temporary file in the target folder, then rename).
//!
//! Structural checks are ours and come first: every index is range
//! checked, every accessor bound is checked against the bytes that exist
//! before memory is taken, so no input leads to a panic or a large
//! allocation on the word of a declared size.
//!
//! ```
//! use gltf_pace::gltf_io::{Asset, SaveOptions};
//! use gltf_pace::track::TargetPath;
//!
//! let asset = Asset::load(std::path::Path::new("fixtures/camera_path.gltf"))?;
//! let channels = asset.channels()?;
//! let dolly = &channels[0];
//! assert_eq!(dolly.target, Some(TargetPath::Translation));
//! assert_eq!(dolly.node_name.as_deref(), Some("Camera"));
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

pub mod accessor;
mod channels;
mod edit;
mod error;
mod json;
mod prune;
mod read;
pub mod refs;
pub mod uri;
mod write;

pub use channels::Channel;
pub use error::IoError;
pub use prune::PruneReport;
pub use write::SaveOptions;

/// The bytes of one `buffers[i]` entry.
#[derive(Debug, Clone)]
pub(crate) struct BufferData {
    /// `None` for a buffer that has no data of its own (no `uri` and not
    /// the GLB BIN chunk, e.g. an `EXT_meshopt_compression` fallback).
    pub bytes: Option<Vec<u8>>,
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

/// A glTF 2.0 asset held losslessly: the JSON tree plus buffer bytes.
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
    /// Canonical paths of the input file and every resource it read.
    pub(crate) input_files: Vec<PathBuf>,
    /// True once anything was edited.
    pub(crate) edited: bool,
    /// Input accessors written by [`Asset::set_sampler_keys`], keyed by
    /// the bits of their f32 times, for sharing.
    pub(crate) new_inputs: Vec<(Vec<u32>, usize)>,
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

    /// The JSON document (read-only).
    pub fn document(&self) -> &Value {
        &self.doc
    }

    /// True once [`Asset::set_sampler_keys`] changed anything.
    pub fn is_edited(&self) -> bool {
        self.edited
    }

    /// Bytes of buffer `i`, `None` when it does not exist or has no data.
    pub fn buffer_bytes(&self, i: usize) -> Option<&[u8]> {
        self.buffers.get(i)?.bytes.as_deref()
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
        if let Some(e) = first_err {
            return Err(e);
        }
        for i in 0..lens[1] {
            let place = format!("bufferViews[{i}]");
            let view = json::object_at(file, &self.root_array("bufferViews")[i], &place)?;
            let buffer = json::req_index(file, view, "buffer", &place)?;
            if self.buffers[buffer].bytes.is_some() {
                self.view_bytes(i, &place)?;
            }
        }
        Ok(())
    }
}
