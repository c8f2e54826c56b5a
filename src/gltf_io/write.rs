//! Writing: the container follows the output name (glTF 2.0 §4.4 for
//! `.glb`), every resource is made to resolve from the output's folder,
//! buffers and copied images are streamed from where their bytes are (no
//! output file is assembled in memory, except data URIs), and files are
//! replaced atomically.

use super::json::as_uint;
use super::read::{CHUNK_BIN, CHUNK_JSON, GLB_MAGIC};
use super::store::{self, write_zeros, FileSink, Sink};
use super::uri::encode_relative;
use super::{Asset, ImageSource, IoError};
use base64::Engine as _;
use serde_json::{json, Value};
use std::io::{BufWriter, Write};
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

/// What one output file holds.
enum Content {
    /// These bytes.
    Bytes(Vec<u8>),
    /// Buffer `i`, streamed.
    Buffer(usize),
    /// A GLB (§4.4.3): 12-byte header, JSON chunk padded with spaces,
    /// optional BIN chunk (buffer `bin`, streamed) padded with zeros.
    Glb { json: Vec<u8>, bin: Option<usize> },
    /// A copy of this file, streamed.
    Copy(PathBuf),
}

/// `n` rounded up to a multiple of 4.
fn pad4(n: u64) -> u64 {
    n.div_ceil(4) * 4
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
        let mut files: Vec<(PathBuf, Content)> = Vec::new();
        let mut bin: Option<usize> = None;
        // GLB buffer 0 without data (no uri in a .gltf, or a GLB without
        // BIN chunk): its contents are undefined, and a GLB would have to
        // carry them in its BIN chunk. Refused rather than made up.
        let dataless_bin =
            container == Container::Glb && self.buffers.first().is_some_and(|b| b.data.is_none());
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
            let Some(len) = b.len() else {
                continue;
            };
            if let Some(obj) = doc.pointer_mut(&pointer).and_then(Value::as_object_mut) {
                if obj.get("byteLength").and_then(as_uint) != Some(len) {
                    obj.insert("byteLength".into(), json!(len));
                }
            }
            if container == Container::Glb && i == 0 {
                set_uri(&mut doc, &pointer, None);
                bin = Some(i);
            } else if opts.embed {
                let bytes = self.read_buffer(i)?.unwrap_or_default();
                let uri = data_uri("application/octet-stream", &bytes);
                set_uri(&mut doc, &pointer, Some(uri));
            } else {
                let name = if i == 0 {
                    format!("{stem}.bin")
                } else {
                    format!("{stem}_{i}.bin")
                };
                set_uri(&mut doc, &pointer, Some(encode_relative(&name)));
                files.push((dir.join(&name), Content::Buffer(i)));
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
            if opts.embed {
                let bytes = std::fs::read(src).map_err(|source| IoError::Read {
                    file: self.name.clone(),
                    path: src.clone(),
                    source,
                })?;
                // An image of a format we cannot name is copied, not
                // embedded: a data URI must declare a media type matching
                // its content.
                if let Some(mime) = image_mime(&bytes) {
                    set_uri(
                        &mut doc,
                        &format!("/images/{i}"),
                        Some(data_uri(mime, &bytes)),
                    );
                    continue;
                }
            }
            let target = dir.join(relative);
            let same = match (std::fs::canonicalize(&target), std::fs::canonicalize(src)) {
                (Ok(a), Ok(b)) => a == b,
                _ => false,
            };
            if !same {
                files.push((target, Content::Copy(src.clone())));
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
            Container::Gltf => Content::Bytes(text),
            Container::Glb => Content::Glb { json: text, bin },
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
        self.write_all_atomic(files)
    }

    /// Streams `content` into `w`.
    fn write_content(&self, content: &Content, w: &mut dyn Sink) -> Result<(), Fault> {
        match content {
            Content::Bytes(b) => w.write_all(b).map_err(Fault::Write),
            Content::Buffer(i) => self.write_buffer(*i, w),
            Content::Copy(src) => {
                let mut f = std::fs::File::open(src).map_err(|e| Fault::Read(src.clone(), e))?;
                std::io::copy(&mut f, w)
                    .map(|_| ())
                    .map_err(|e| Fault::Copy(src.clone(), e))
            }
            Content::Glb { json, bin } => {
                let json_len = pad4(json.len() as u64);
                let bin_len = bin.and_then(|i| self.buffers[i].len());
                let total = 12 + 8 + json_len + bin_len.map_or(0, |b| 8 + pad4(b));
                let too_big = |what: &str, n: u64| {
                    Fault::Write(std::io::Error::other(format!(
                        "the GLB {what} of {n} bytes exceeds the 4 GiB a GLB can frame"
                    )))
                };
                let total32 = u32::try_from(total).map_err(|_| too_big("file", total))?;
                let mut head = Vec::with_capacity(20 + json_len as usize + 8);
                head.extend_from_slice(&GLB_MAGIC.to_le_bytes());
                head.extend_from_slice(&2u32.to_le_bytes());
                head.extend_from_slice(&total32.to_le_bytes());
                head.extend_from_slice(&(json_len as u32).to_le_bytes());
                head.extend_from_slice(&CHUNK_JSON.to_le_bytes());
                head.extend_from_slice(json);
                head.resize(20 + json_len as usize, b' ');
                if let (Some(i), Some(b)) = (*bin, bin_len) {
                    head.extend_from_slice(&(pad4(b) as u32).to_le_bytes());
                    head.extend_from_slice(&CHUNK_BIN.to_le_bytes());
                    w.write_all(&head).map_err(Fault::Write)?;
                    self.write_buffer(i, w)?;
                    write_zeros(w, pad4(b) - b).map_err(Fault::Write)
                } else {
                    w.write_all(&head).map_err(Fault::Write)
                }
            }
        }
    }

    /// Streams buffer `i` into `w`; a failure to read is told apart from
    /// a failure to write by checking the writer first.
    fn write_buffer(&self, i: usize, w: &mut dyn Sink) -> Result<(), Fault> {
        let Some(layout) = self.buffers.get(i).and_then(|b| b.data.as_ref()) else {
            return Ok(());
        };
        let mut probe = Probe {
            inner: w,
            failed: false,
        };
        match store::write_buffer(layout, &self.chunks, &mut probe) {
            Ok(()) => Ok(()),
            Err(e) if probe.failed => Err(Fault::Write(e)),
            Err(e) => Err(Fault::Source(self.read_error(layout, e))),
        }
    }

    /// Writes every `(path, content)` to a temporary file in its folder
    /// (through a buffer), then renames them in order; nothing is renamed
    /// unless every write worked. Sources are read while the temporary
    /// files are written, before any rename, so an output may replace an
    /// input it is made from.
    fn write_all_atomic(&self, files: Vec<(PathBuf, Content)>) -> Result<(), IoError> {
        let mut temps = Vec::with_capacity(files.len());
        for (target, content) in files {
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
            let tmp = builder.tempfile_in(&folder).map_err(werr)?;
            {
                let mut out = FileSink(BufWriter::with_capacity(WRITE_BUFFER_BYTES, tmp.as_file()));
                self.write_content(&content, &mut out)
                    .map_err(|f| f.into_error(&self.name, &target))?;
                out.flush().map_err(werr)?;
            }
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
}

/// Bytes [`Asset::save`] collects before each write to an output file.
const WRITE_BUFFER_BYTES: usize = 1 << 20;

/// Why writing one output file failed.
enum Fault {
    /// Writing the output.
    Write(std::io::Error),
    /// Opening a file to copy.
    Read(PathBuf, std::io::Error),
    /// Copying a file (reading it or writing the output).
    Copy(PathBuf, std::io::Error),
    /// Reading an asset's bytes.
    Source(IoError),
}

impl Fault {
    fn into_error(self, file: &str, target: &Path) -> IoError {
        match self {
            Fault::Write(source) => IoError::Write {
                path: target.to_path_buf(),
                source,
            },
            Fault::Read(path, source) | Fault::Copy(path, source) => IoError::Read {
                file: file.to_string(),
                path,
                source,
            },
            Fault::Source(e) => e,
        }
    }
}

/// A writer that notes whether a write to it failed (a failed
/// [`Sink::copy_from`] counts as a failed write: it may be either side).
struct Probe<'a> {
    inner: &'a mut dyn Sink,
    failed: bool,
}

impl Sink for Probe<'_> {
    fn copy_from(&mut self, file: &std::fs::File, offset: u64, len: u64) -> std::io::Result<()> {
        self.inner
            .copy_from(file, offset, len)
            .inspect_err(|_| self.failed = true)
    }
}

impl Write for Probe<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf).inspect_err(|_| self.failed = true)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.inner
            .write_all(buf)
            .inspect_err(|_| self.failed = true)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush().inspect_err(|_| self.failed = true)
    }
}
