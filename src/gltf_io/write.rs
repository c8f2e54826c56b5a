//! Writing: the container follows the output name (glTF 2.0 §4.4 for
//! `.glb`), every resource is made to resolve from the output's folder,
//! and files are replaced atomically.

use super::json::as_uint;
use super::read::{CHUNK_BIN, CHUNK_JSON, GLB_MAGIC};
use super::uri::encode_relative;
use super::{Asset, ImageSource, IoError};
use base64::Engine as _;
use serde_json::{json, Value};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// How [`Asset::save`] writes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SaveOptions {
    /// Put every buffer (except a GLB's BIN chunk) and every image that
    /// lives in a file into data URIs.
    pub embed: bool,
    /// Allow replacing the input file or one of its resources.
    pub in_place: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Container {
    Glb,
    Gltf,
}

/// The media type of an image from its leading bytes (PNG, JPEG, WebP,
/// KTX2, DDS signatures); `None` for content we do not recognize.
fn image_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else if bytes.len() >= 12 && &bytes[0..4] == b"RIFF" && &bytes[8..12] == b"WEBP" {
        Some("image/webp")
    } else if bytes.starts_with(b"\xABKTX 20\xBB\r\n\x1a\n") {
        Some("image/ktx2")
    } else if bytes.starts_with(b"DDS ") {
        Some("image/vnd-ms.dds")
    } else {
        None
    }
}

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// Frames a GLB (§4.4.3): 12-byte header, JSON chunk padded with spaces,
/// optional BIN chunk padded with zeros.
fn frame_glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |n: usize| n.div_ceil(4) * 4;
    let total = 12 + 8 + pad(json.len()) + bin.map_or(0, |b| 8 + pad(b.len()));
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&GLB_MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(pad(json.len()) as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.resize(20 + pad(json.len()), b' ');
    if let Some(b) = bin {
        out.extend_from_slice(&(pad(b.len()) as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(b);
        out.resize(total, 0);
    }
    out
}

fn set_uri(doc: &mut Value, pointer: &str, uri: Option<String>) {
    if let Some(obj) = doc.pointer_mut(pointer).and_then(Value::as_object_mut) {
        match uri {
            Some(u) => {
                obj.insert("uri".into(), Value::String(u));
            }
            None => {
                obj.shift_remove("uri");
            }
        }
    }
}

impl Asset {
    /// Saves the asset to `path`. The container follows the extension:
    /// `.glb` → GLB with buffer 0 as its BIN chunk; `.gltf` → JSON with
    /// buffer 0 in `<stem>.bin` (buffer *i* > 0 in `<stem>_<i>.bin`), or
    /// every buffer in a data URI when `opts.embed`. Images that live in
    /// files are copied beside the output under the same relative path
    /// (or embedded as data URIs when `opts.embed`), so the output is
    /// self-contained.
    ///
    /// Every file is written to a temporary file in its target folder and
    /// renamed into place, resources before the `.gltf`/`.glb`. Refuses
    /// ([`IoError::WouldOverwrite`]) to replace the input or any resource
    /// it read unless `opts.in_place`.
    pub fn save(&self, path: &Path, opts: &SaveOptions) -> Result<(), IoError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let container = match ext.as_deref() {
            Some("glb") => Container::Glb,
            Some("gltf") => Container::Gltf,
            _ => {
                return Err(IoError::UnknownContainer {
                    path: path.to_path_buf(),
                })
            }
        };
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| IoError::UnknownContainer {
                path: path.to_path_buf(),
            })?
            .to_string();
        let mut doc = self.doc.clone();
        let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
        let mut bin: Option<&[u8]> = None;
        // GLB buffer 0 without data (no uri in a .gltf, or a GLB without
        // BIN chunk): its contents are undefined, and a GLB would have to
        // carry them in its BIN chunk. Refused rather than made up.
        let dataless_bin =
            container == Container::Glb && self.buffers.first().is_some_and(|b| b.bytes.is_none());
        // (even when nothing uses it: the GLB rules tie buffer 0 without a
        // uri to the BIN chunk, so leaving the chunk out is invalid too)
        if dataless_bin {
            return Err(IoError::invalid(
                &self.name,
                "buffers[0]",
                "has no data of its own (no uri), so it cannot become a GLB BIN chunk; write .gltf",
            ));
        }

        for (i, b) in self.buffers.iter().enumerate() {
            let pointer = format!("/buffers/{i}");
            let Some(bytes) = b.bytes.as_deref() else {
                continue;
            };
            if let Some(obj) = doc.pointer_mut(&pointer).and_then(Value::as_object_mut) {
                if obj.get("byteLength").and_then(as_uint) != Some(bytes.len() as u64) {
                    obj.insert("byteLength".into(), json!(bytes.len()));
                }
            }
            if container == Container::Glb && i == 0 {
                set_uri(&mut doc, &pointer, None);
                bin = Some(bytes);
            } else if opts.embed {
                let uri = data_uri("application/octet-stream", bytes);
                set_uri(&mut doc, &pointer, Some(uri));
            } else {
                let name = if i == 0 {
                    format!("{stem}.bin")
                } else {
                    format!("{stem}_{i}.bin")
                };
                set_uri(&mut doc, &pointer, Some(encode_relative(&name)));
                files.push((dir.join(&name), bytes.to_vec()));
            }
        }

        for (i, img) in self.images.iter().enumerate() {
            let ImageSource::File {
                relative,
                path: src,
            } = img
            else {
                continue;
            };
            let bytes = std::fs::read(src).map_err(|source| IoError::Read {
                file: self.name.clone(),
                path: src.clone(),
                source,
            })?;
            // An image of a format we cannot name is copied, not embedded:
            // a data URI must declare a media type matching its content.
            if let (true, Some(mime)) = (opts.embed, image_mime(&bytes)) {
                set_uri(
                    &mut doc,
                    &format!("/images/{i}"),
                    Some(data_uri(mime, &bytes)),
                );
                continue;
            }
            let target = dir.join(relative);
            let same = match (std::fs::canonicalize(&target), std::fs::canonicalize(src)) {
                (Ok(a), Ok(b)) => a == b,
                _ => false,
            };
            if !same {
                files.push((target, bytes));
            }
        }

        let text = match container {
            Container::Gltf => serde_json::to_vec_pretty(&doc),
            Container::Glb => serde_json::to_vec(&doc),
        }
        .map_err(|e| IoError::Json {
            file: self.name.clone(),
            reason: e.to_string(),
        })?;
        let main = match container {
            Container::Gltf => text,
            Container::Glb => frame_glb(&text, bin),
        };
        files.push((path.to_path_buf(), main));

        if !opts.in_place {
            for (target, _) in &files {
                if let Ok(c) = std::fs::canonicalize(target) {
                    if self.input_files.contains(&c) {
                        return Err(IoError::WouldOverwrite {
                            file: self.name.clone(),
                            path: target.clone(),
                        });
                    }
                }
            }
        }
        write_all_atomic(files)
    }
}

/// Writes every `(path, bytes)` to a temporary file in its folder, then
/// renames them in order; nothing is renamed unless every write worked.
fn write_all_atomic(files: Vec<(PathBuf, Vec<u8>)>) -> Result<(), IoError> {
    let mut temps = Vec::with_capacity(files.len());
    for (target, bytes) in files {
        let werr = |source| IoError::Write {
            path: target.clone(),
            source,
        };
        let folder = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&folder).map_err(werr)?;
        let mut builder = tempfile::Builder::new();
        builder.prefix(".gltf-pace-").suffix(".tmp");
        // an ordinary file once renamed: rw for all, less the umask
        // (tempfile's own default, 0600, would hide outputs from others)
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let mut tmp = builder.tempfile_in(&folder).map_err(werr)?;
        tmp.write_all(&bytes).map_err(werr)?;
        tmp.as_file().sync_all().map_err(werr)?;
        temps.push((target, tmp));
    }
    for (target, tmp) in temps {
        tmp.persist(&target).map_err(|e| IoError::Write {
            path: target.clone(),
            source: e.error,
        })?;
    }
    Ok(())
}
