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
use std::collections::BTreeSet;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// How [`Asset::save`] writes: `SaveOptions::default()` and its `with_`
/// methods (a field may be added, so there is no struct literal).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct SaveOptions {
    /// Where a `.gltf` output keeps its buffers.
    pub buffers: Buffers,
    /// Allow replacing the input file or one of its resources.
    pub in_place: bool,
}

impl SaveOptions {
    /// These options with a `.gltf` output's buffers kept as `buffers` says.
    pub fn with_buffers(self, buffers: Buffers) -> Self {
        SaveOptions { buffers, ..self }
    }

    /// These options allowing, or not, the input file or one of its
    /// resources to be replaced.
    pub fn with_in_place(self, in_place: bool) -> Self {
        SaveOptions { in_place, ..self }
    }
}

/// Where a `.gltf` output keeps its buffers (a `.glb` keeps buffer 0 in
/// its BIN chunk either way).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Buffers {
    /// As the input did: data URIs when it was a self-contained `.gltf`
    /// (no buffer in a file of its own), external `.bin` files otherwise.
    #[default]
    Keep,
    /// Every buffer, and every image that lives in a file, in a data URI.
    Embed,
    /// Every buffer in a `.bin` file named after the output.
    External,
}

/// What [`Asset::save`] wrote, and what it noticed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Saved {
    /// Every file written, the main one last.
    pub files: Vec<PathBuf>,
    /// Buffer files of the replaced output that nothing references any
    /// more and were removed.
    pub removed: Vec<PathBuf>,
    /// Remarks, one line each (temporary files an interrupted run left).
    pub warnings: Vec<String>,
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
    /// renamed into place, resources before the `.gltf`/`.glb`, so that a
    /// kill at any instant leaves the target loadable, old or new: a
    /// `.bin` whose name is taken (by the file being replaced, or any
    /// other) is written under a new name (`scene.1.bin`), and the `.bin`
    /// files the replaced `.gltf` referenced are removed once the new one
    /// is in place, unless another `.gltf` in the folder references them.
    /// Refuses ([`IoError::WouldOverwrite`]) to replace the input or any
    /// resource it read unless `opts.in_place`.
    pub fn save(&self, path: &Path, opts: &SaveOptions) -> Result<Saved, IoError> {
        let target = self.target(path, opts)?;
        let mut doc = self.doc.clone();
        // the .bin files of what is there now at `path`, if it is a .gltf
        let replaced = old_buffer_files(path, &target.dir);
        let mut files: Vec<(PathBuf, Content)> = Vec::new();
        let bin = self.place_buffers(&mut doc, &target, &mut files)?;
        self.place_images(&mut doc, &target, &mut files)?;
        let text = match target.container {
            Container::Gltf => serde_json::to_vec_pretty(&doc),
            Container::Glb => serde_json::to_vec(&doc),
        }
        .map_err(|e| IoError::Json {
            file: self.name.clone(),
            reason: e.to_string(),
        })?;
        let main = match target.container {
            Container::Gltf => Content::Bytes(text),
            Container::Glb => Content::Glb { json: text, bin },
        };
        files.push((path.to_path_buf(), main));
        if !opts.in_place {
            self.refuse_overwrite(&files)?;
        }
        let mut saved = Saved {
            files: files.iter().map(|f| f.0.clone()).collect(),
            ..Saved::default()
        };
        saved.warnings.extend(stale_temporaries(&target.dir));
        self.write_all_atomic(files)?;
        remove_replaced(replaced, (&target.dir, path), &mut saved)?;
        Ok(saved)
    }

    /// Where and how saving to `path` writes; an output name that is
    /// neither `.gltf` nor `.glb`, or a GLB whose buffer 0 has no data, is
    /// refused.
    fn target(&self, path: &Path, opts: &SaveOptions) -> Result<Target, IoError> {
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
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| IoError::UnknownContainer {
                path: path.to_path_buf(),
            })?
            .to_string();
        // GLB buffer 0 without data (no uri in a .gltf, or a GLB without
        // BIN chunk): its contents are undefined, and a GLB would have to
        // carry them in its BIN chunk. Refused rather than made up
        // (even when nothing uses it: the GLB rules tie buffer 0 without a
        // uri to the BIN chunk, so leaving the chunk out is invalid too).
        if container == Container::Glb && self.buffers.first().is_some_and(|b| b.data.is_none()) {
            return Err(IoError::invalid(
                &self.name,
                "buffers[0]",
                "has no data of its own (no uri), so it cannot become a GLB BIN chunk; write .gltf",
            ));
        }
        let embed = match opts.buffers {
            Buffers::Keep => self.embedded,
            Buffers::Embed => true,
            Buffers::External => false,
        };
        Ok(Target {
            container,
            dir: folder_of(path),
            stem,
            embed,
            in_place: opts.in_place,
        })
    }

    /// The name buffer `i` asks for beside the output: the one it has when
    /// saving in place, else `<stem>.bin` (buffer 0) or `<stem>_<i>.bin`.
    fn buffer_name(&self, i: usize, target: &Target) -> String {
        let own = if target.in_place {
            self.buffer_files.get(i).cloned().flatten()
        } else {
            None
        };
        own.unwrap_or_else(|| {
            if i == 0 {
                format!("{}.bin", target.stem)
            } else {
                format!("{}_{i}.bin", target.stem)
            }
        })
    }

    /// Points every buffer of `doc` with data at where the output keeps
    /// it: the GLB BIN chunk, a data URI, or a `.bin` file beside the
    /// output (one of `files`). Returns the buffer of the BIN chunk.
    fn place_buffers(
        &self,
        doc: &mut Value,
        target: &Target,
        files: &mut Vec<(PathBuf, Content)>,
    ) -> Result<Option<usize>, IoError> {
        let mut bin = None;
        let mut taken: Vec<PathBuf> = Vec::new();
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
            if target.container == Container::Glb && i == 0 {
                set_uri(doc, &pointer, None);
                bin = Some(i);
            } else if target.embed {
                let bytes = self.read_buffer(i)?.unwrap_or_default();
                let uri = data_uri("application/octet-stream", &bytes);
                set_uri(doc, &pointer, Some(uri));
            } else {
                // never over a file that exists: the one being replaced
                // must stay whole until the new .gltf is in place
                let name = free_name(&target.dir, &self.buffer_name(i, target), &taken);
                taken.push(target.dir.join(&name));
                set_uri(doc, &pointer, Some(encode_relative(&name)));
                files.push((target.dir.join(&name), Content::Buffer(i)));
            }
        }
        Ok(bin)
    }

    /// Embeds in `doc` the images that live in files (when embedding and
    /// their format has a media type), or copies them beside the output
    /// under the same relative path (one of `files`, unless already there).
    fn place_images(
        &self,
        doc: &mut Value,
        target: &Target,
        files: &mut Vec<(PathBuf, Content)>,
    ) -> Result<(), IoError> {
        for (i, img) in self.images.iter().enumerate() {
            let ImageSource::File {
                relative,
                path: src,
            } = img
            else {
                continue;
            };
            if target.embed {
                let bytes = std::fs::read(src).map_err(|source| IoError::Read {
                    file: self.name.clone(),
                    path: src.clone(),
                    source,
                })?;
                // An image of a format we cannot name is copied, not
                // embedded: a data URI must declare a media type matching
                // its content.
                if let Some(mime) = image_mime(&bytes) {
                    set_uri(doc, &format!("/images/{i}"), Some(data_uri(mime, &bytes)));
                    continue;
                }
            }
            let to = target.dir.join(relative);
            let same = match (std::fs::canonicalize(&to), std::fs::canonicalize(src)) {
                (Ok(a), Ok(b)) => a == b,
                _ => false,
            };
            if !same {
                files.push((to, Content::Copy(src.clone())));
            }
        }
        Ok(())
    }

    /// Refuses ([`IoError::WouldOverwrite`]) to write over an input or a
    /// resource it read.
    fn refuse_overwrite(&self, files: &[(PathBuf, Content)]) -> Result<(), IoError> {
        for (target, _) in files {
            if self.input_files.contains(&resolved(target)) {
                return Err(IoError::WouldOverwrite {
                    file: self.name.clone(),
                    path: target.clone(),
                });
            }
        }
        Ok(())
    }

    /// The asset as the bytes of one file, for in-memory pipelines and
    /// standard output: a GLB (`glb`), or a `.gltf` with every buffer and
    /// image in data URIs. (An image of a format without a media type
    /// cannot be embedded and is left out of the bytes.)
    pub fn to_bytes(&self, glb: bool) -> Result<Vec<u8>, IoError> {
        let dir = tempfile::tempdir().map_err(|source| IoError::Write {
            path: std::env::temp_dir(),
            source,
        })?;
        let path = dir
            .path()
            .join(if glb { "asset.glb" } else { "asset.gltf" });
        let opts = SaveOptions {
            buffers: Buffers::Embed,
            in_place: false,
        };
        self.save(&path, &opts)?;
        std::fs::read(&path).map_err(|source| IoError::Write { path, source })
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
            fault_point(&target)?;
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
            // listed from its creation, so a signal handler can remove it,
            // and created and listed as one step, so another worker's scan
            // of the folder never takes it for a stale one
            let tmp = {
                let _creating = temporaries::creating();
                Temporary::register(builder.tempfile_in(&folder).map_err(werr)?)
            };
            {
                let file = tmp.file.as_file();
                let mut out = FileSink(BufWriter::with_capacity(WRITE_BUFFER_BYTES, file));
                self.write_content(&content, &mut out)
                    .map_err(|f| f.into_error(&self.name, &target))?;
                out.flush().map_err(werr)?;
            }
            tmp.file.as_file().sync_all().map_err(werr)?;
            temps.push((target, tmp));
        }
        for (target, tmp) in temps {
            fault_point(&target)?;
            tmp.persist(&target)?;
            sync_folder(&target);
        }
        Ok(())
    }
}

/// Where and how one save writes.
struct Target {
    container: Container,
    /// The output's folder.
    dir: PathBuf,
    /// The output's name without extension, which its `.bin` files take.
    stem: String,
    /// Buffers go into data URIs.
    embed: bool,
    in_place: bool,
}

/// Removes the buffers of the replaced `.gltf` (`dir`, `path`) once the
/// new one is in place, unless written anew or referenced by another
/// `.gltf` in the folder; each removed is listed in `saved`.
fn remove_replaced(
    replaced: Vec<PathBuf>,
    (dir, path): (&Path, &Path),
    saved: &mut Saved,
) -> Result<(), IoError> {
    for old in replaced {
        let kept =
            saved.files.iter().any(|f| same_file(f, &old)) || referenced_elsewhere(dir, path, &old);
        fault_point(&old)?;
        if !kept && std::fs::remove_file(&old).is_ok() {
            saved.removed.push(old);
        }
    }
    Ok(())
}

/// The folder of `path` (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// True when `a` and `b` name the same file (as far as [`resolved`]
/// can tell for paths that do not exist yet).
fn same_file(a: &Path, b: &Path) -> bool {
    resolved(a) == resolved(b)
}

/// `path` made absolute and comparable before it exists: its longest
/// existing prefix canonical (links followed), the rest applied by name
/// (`..` stepping back), so that `new/../scene.gltf` is `scene.gltf`
/// even while `new` does not exist.
pub fn resolved(path: &Path) -> PathBuf {
    use std::path::Component;
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut out = PathBuf::new();
    let mut existing = true;
    for c in absolute.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => {
                out.push(other);
                if existing {
                    match std::fs::canonicalize(&out) {
                        Ok(canon) => out = canon,
                        Err(_) => existing = false,
                    }
                }
            }
        }
    }
    out
}

/// The buffer files (relative `uri`s, resolved in `dir`) of the `.gltf`
/// at `path`, if there is one that parses.
fn buffer_uris(path: &Path, dir: &Path) -> Vec<PathBuf> {
    let Ok(text) = std::fs::read(path) else {
        return Vec::new();
    };
    let Ok(doc) = serde_json::from_slice::<Value>(&text) else {
        return Vec::new();
    };
    let uris = doc
        .get("buffers")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(|b| b.get("uri").and_then(Value::as_str));
    uris.filter_map(|u| match super::uri::resolve(u, Some(dir)) {
        Ok(super::uri::Resolved::File { path, .. }) => Some(path),
        _ => None,
    })
    .collect()
}

/// The buffer files of the `.gltf` that saving to `path` replaces.
fn old_buffer_files(path: &Path, dir: &Path) -> Vec<PathBuf> {
    let is_gltf = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf"));
    if is_gltf {
        buffer_uris(path, dir)
    } else {
        Vec::new()
    }
}

/// True when a `.gltf` in `dir` other than `except` references `file` as a
/// buffer.
fn referenced_elsewhere(dir: &Path, except: &Path, file: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return true; // cannot tell: keep it
    };
    entries.filter_map(Result::ok).map(|e| e.path()).any(|p| {
        p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gltf"))
            && !same_file(&p, except)
            && buffer_uris(&p, dir).iter().any(|b| same_file(b, file))
    })
}

/// `name` if no file of that name is in `dir` (nor among `taken`), else
/// the first free `<stem>.<k>.<ext>` (any `.<k>` it already has replaced).
fn free_name(dir: &Path, name: &str, taken: &[PathBuf]) -> String {
    let free = |n: &str| {
        let p = dir.join(n);
        !taken.contains(&p) && std::fs::symlink_metadata(&p).is_err()
    };
    if free(name) {
        return name.to_string();
    }
    let path = Path::new(name);
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("bin");
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("buffer");
    // `scene.1` → `scene`
    let base = match stem.rsplit_once('.') {
        Some((b, k)) if !k.is_empty() && k.bytes().all(|c| c.is_ascii_digit()) => b,
        _ => stem,
    };
    let parent = path.parent().map(|p| p.to_string_lossy().into_owned());
    let join = |f: String| match &parent {
        Some(p) if !p.is_empty() => format!("{p}/{f}"),
        _ => f,
    };
    let plain = join(format!("{base}.{ext}"));
    if plain != name && free(&plain) {
        return plain;
    }
    (1..)
        .map(|k| join(format!("{base}.{k}.{ext}")))
        .find(|n| free(n))
        .expect("some name is free")
}

/// Flushes `target`'s folder entry to disk, so a rename survives a crash
/// (best effort: not every platform can open a folder).
fn sync_folder(target: &Path) {
    #[cfg(unix)]
    if let Ok(d) = std::fs::File::open(folder_of(target)) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = target;
}

/// Warnings for temporary files that an interrupted run left in `dir`,
/// scanned once per folder per process: a batch into one folder of n
/// files would otherwise read it n times (quadratic in n).
fn stale_temporaries(dir: &Path) -> Vec<String> {
    static SCANNED: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
    let _creating = temporaries::creating();
    {
        let key = resolved(dir);
        let mut scanned = SCANNED.lock().unwrap_or_else(|e| e.into_inner());
        if !scanned.insert(key) {
            return Vec::new();
        }
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut stale: Vec<String> = entries
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".gltf-pace-") && n.ends_with(".tmp"))
        .filter(|n| !temporaries::is_ours(&dir.join(n)))
        // (a listing may still hold one this process has just renamed into
        // place and unlisted: it is gone by now)
        .filter(|n| dir.join(n).symlink_metadata().is_ok())
        .collect();
    stale.sort();
    if stale.is_empty() {
        return Vec::new();
    }
    vec![format!(
        "{}: temporary file(s) {} left by an interrupted run (safe to delete once no gltf-pace runs there)",
        dir.display(),
        stale.join(", ")
    )]
}

/// A temporary output file, listed in [`temporaries`] until it is renamed
/// into place or dropped.
struct Temporary {
    file: tempfile::NamedTempFile,
    _listed: temporaries::Listed,
}

impl Temporary {
    fn register(file: tempfile::NamedTempFile) -> Temporary {
        let listed = temporaries::listed(file.path());
        Temporary {
            file,
            _listed: listed,
        }
    }

    fn persist(self, target: &Path) -> Result<(), IoError> {
        let Temporary { file, _listed } = self;
        file.persist(target).map_err(|e| IoError::Write {
            path: target.to_path_buf(),
            source: e.error,
        })?;
        Ok(())
    }
}

pub mod temporaries {
    //! The temporary files being written right now, so that a signal
    //! handler can remove them before the process ends
    //! ([`remove_all`]).

    use std::path::{Path, PathBuf};
    use std::sync::{Mutex, MutexGuard};

    static LISTED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

    /// Held while a temporary file is created and listed, and while a
    /// folder is scanned for stale ones.
    static CREATING: Mutex<()> = Mutex::new(());

    /// The guard of [`CREATING`] (a poisoned lock still serializes).
    pub(super) fn creating() -> MutexGuard<'static, ()> {
        CREATING.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Keeps a path listed while it lives.
    pub(super) struct Listed(PathBuf);

    impl Drop for Listed {
        fn drop(&mut self) {
            if let Ok(mut l) = LISTED.lock() {
                if let Some(i) = l.iter().position(|p| *p == self.0) {
                    l.swap_remove(i);
                }
            }
        }
    }

    pub(super) fn listed(path: &Path) -> Listed {
        if let Ok(mut l) = LISTED.lock() {
            l.push(path.to_path_buf());
        }
        Listed(path.to_path_buf())
    }

    /// True when `path` is one of this process's temporary files.
    pub(super) fn is_ours(path: &Path) -> bool {
        LISTED
            .lock()
            .map(|l| l.iter().any(|p| p == path))
            .unwrap_or(false)
    }

    /// Removes every temporary file being written (for a signal handler:
    /// the process is about to end, and no drop will run).
    #[cfg(feature = "cli")]
    pub fn remove_all() {
        if let Ok(l) = LISTED.lock() {
            for p in l.iter() {
                let _ = std::fs::remove_file(p);
            }
        }
    }
}

/// A fault injected by the tests at a numbered write or rename (a kill at
/// that instant); nothing outside tests.
#[cfg(test)]
pub(crate) mod faults {
    use std::cell::Cell;

    thread_local! {
        /// Steps left before the injected fault (`None`: no fault).
        pub static LEFT: Cell<Option<usize>> = const { Cell::new(None) };
    }
}

/// One step of writing (before each temporary file is written, and before
/// each rename): under test, fails when the injected count runs out.
fn fault_point(target: &Path) -> Result<(), IoError> {
    #[cfg(test)]
    {
        let hit = faults::LEFT.with(|l| match l.get() {
            Some(0) => true,
            Some(n) => {
                l.set(Some(n - 1));
                false
            }
            None => false,
        });
        if hit {
            return Err(IoError::Write {
                path: target.to_path_buf(),
                source: std::io::Error::other("injected fault"),
            });
        }
    }
    let _ = target;
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Track;

    /// Copies the camera fixture (`.gltf` + `.bin`) into `dir`, with a
    /// second `.gltf` that shares its `.bin`; returns the first.
    fn camera_in(dir: &Path) -> PathBuf {
        for f in ["camera_path.gltf", "camera_path.bin"] {
            std::fs::copy(Path::new("fixtures").join(f), dir.join(f)).expect("copy");
        }
        std::fs::copy(dir.join("camera_path.gltf"), dir.join("twin.gltf")).expect("copy");
        dir.join("camera_path.gltf")
    }

    /// Every channel's keys, or `None` when the asset does not load.
    fn keys(path: &Path) -> Option<Vec<Track>> {
        let a = Asset::load(path).ok()?;
        Some(a.channels().ok()?.into_iter().map(|c| c.track).collect())
    }

    /// `asset` with its translation moved 1 unit along x.
    fn edited(path: &Path) -> Asset {
        let mut a = Asset::load(path).expect("load");
        let c = a.channels().expect("channels").remove(0);
        let mut t = c.track.clone();
        t.values.iter_mut().step_by(3).for_each(|x| *x += 1.0);
        a.set_sampler_keys(c.info.animation, c.info.sampler, &t)
            .expect("edit");
        a
    }

    #[test]
    fn in_place_saves_leave_the_input_old_or_new_at_every_injected_kill() {
        for ext in ["gltf", "glb"] {
            let mut steps = 0;
            for kill in 0.. {
                let dir = tempfile::tempdir().expect("tempdir");
                let mut input = camera_in(dir.path());
                if ext == "glb" {
                    let glb = dir.path().join("camera_path.glb");
                    Asset::load(&input)
                        .unwrap()
                        .save(&glb, &SaveOptions::default())
                        .unwrap();
                    input = glb;
                }
                let old = keys(&input).expect("the input loads");
                let twin = keys(&dir.path().join("twin.gltf")).expect("twin loads");
                let asset = edited(&input);
                let new = {
                    let other = tempfile::tempdir().unwrap();
                    let out = other.path().join(format!("x.{ext}"));
                    asset.save(&out, &SaveOptions::default()).unwrap();
                    keys(&out).unwrap()
                };
                assert_ne!(old, new);
                faults::LEFT.with(|l| l.set(Some(kill)));
                let opts = SaveOptions {
                    in_place: true,
                    ..SaveOptions::default()
                };
                let done = asset.save(&input, &opts).is_ok();
                faults::LEFT.with(|l| l.set(None));
                drop(asset);
                let now = keys(&input).unwrap_or_else(|| panic!("{ext}: kill {kill}: unloadable"));
                assert!(
                    now == old || now == new,
                    "{ext}: kill {kill}: neither old nor new"
                );
                // the asset that shares the .bin is untouched
                assert_eq!(
                    keys(&dir.path().join("twin.gltf")),
                    Some(twin),
                    "{ext}: {kill}"
                );
                if done {
                    assert_eq!(now, new);
                    steps = kill;
                    break;
                }
            }
            // a .gltf writes its .bin and itself, renames both, then tries
            // to remove the old .bin (kept: the twin shares it); a .glb one
            // file
            assert_eq!(steps, if ext == "gltf" { 5 } else { 2 }, "{ext}");
        }
    }

    #[test]
    fn in_place_removes_the_old_buffer_only_when_nothing_else_uses_it() {
        let dir = tempfile::tempdir().expect("tempdir");
        let input = camera_in(dir.path());
        let opts = SaveOptions {
            in_place: true,
            ..SaveOptions::default()
        };
        let saved = edited(&input).save(&input, &opts).expect("save");
        assert!(saved.removed.is_empty(), "twin.gltf uses camera_path.bin");
        assert!(dir.path().join("camera_path.bin").exists());
        assert!(dir.path().join("camera_path.1.bin").exists());
        // again: camera_path.1.bin, which only the replaced .gltf used, goes;
        // the twin's camera_path.bin is not this asset's to remove
        let saved = edited(&input).save(&input, &opts).expect("save");
        assert_eq!(saved.removed, [dir.path().join("camera_path.1.bin")]);
        let mut names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let want = [
            "camera_path.2.bin",
            "camera_path.bin",
            "camera_path.gltf",
            "twin.gltf",
        ];
        assert_eq!(names, want);
    }

    #[test]
    fn a_self_contained_gltf_stays_self_contained() {
        let dir = tempfile::tempdir().expect("tempdir");
        let input = dir.path().join("e.gltf");
        std::fs::copy("fixtures/embedded.gltf", &input).expect("copy");
        let opts = SaveOptions {
            in_place: true,
            ..SaveOptions::default()
        };
        edited(&input).save(&input, &opts).expect("save");
        let files: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(files.len(), 1, "no .bin beside it");
        let doc: Value = serde_json::from_slice(&std::fs::read(&input).unwrap()).unwrap();
        assert!(doc["buffers"][0]["uri"]
            .as_str()
            .unwrap()
            .starts_with("data:"));
        // --external asks for a .bin
        let out = dir.path().join("x.gltf");
        let opts = SaveOptions {
            buffers: Buffers::External,
            ..SaveOptions::default()
        };
        Asset::load(&input)
            .unwrap()
            .save(&out, &opts)
            .expect("save");
        assert!(dir.path().join("x.bin").exists());
    }

    #[test]
    fn parallel_saves_into_one_folder_warn_of_nothing() {
        let dir = tempfile::tempdir().expect("tempdir");
        let input = camera_in(dir.path());
        let asset = Asset::load(&input).unwrap();
        let out = dir.path().join("out");
        std::thread::scope(|s| {
            for w in 0..4 {
                let (asset, out) = (&asset, &out);
                s.spawn(move || {
                    for k in 0..25 {
                        let saved = asset
                            .save(&out.join(format!("o{w}_{k}.glb")), &SaveOptions::default())
                            .unwrap();
                        assert!(saved.warnings.is_empty(), "{:?}", saved.warnings);
                    }
                });
            }
        });
    }

    #[test]
    fn a_folder_is_scanned_for_stale_temporaries_once() {
        let dir = tempfile::tempdir().expect("tempdir");
        let input = camera_in(dir.path());
        let asset = Asset::load(&input).unwrap();
        let out = dir.path().join("out");
        let first = asset.save(&out.join("a.glb"), &SaveOptions::default());
        assert!(first.unwrap().warnings.is_empty());
        // one that appears later is not looked for again by this process
        std::fs::write(out.join(".gltf-pace-late.tmp"), b"x").unwrap();
        let second = asset.save(&out.join("b.glb"), &SaveOptions::default());
        assert!(second.unwrap().warnings.is_empty());
    }

    #[test]
    fn stale_temporary_files_are_named_in_a_warning() {
        let dir = tempfile::tempdir().expect("tempdir");
        let input = camera_in(dir.path());
        std::fs::write(dir.path().join(".gltf-pace-abc123.tmp"), b"x").unwrap();
        let out = dir.path().join("o.glb");
        let saved = Asset::load(&input)
            .unwrap()
            .save(&out, &SaveOptions::default())
            .unwrap();
        assert!(
            saved.warnings.len() == 1 && saved.warnings[0].contains(".gltf-pace-abc123.tmp"),
            "{:?}",
            saved.warnings
        );
    }
}
