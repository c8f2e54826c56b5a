//! Reading: container detection, GLB framing (glTF 2.0 §4.4 "Binary glTF
//! Layout"), JSON parsing into an order-preserving tree, and loading of
//! every buffer and image reference through [`super::uri`].

use super::json::{array, object_at, opt_str};
use super::store::{Base, Layout, SourceFile};
use super::uri::{resolve, Resolved};
use super::{Asset, BufferData, ImageSource, IoError};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `glTF` as a little-endian u32 (GLB header magic).
pub(crate) const GLB_MAGIC: u32 = 0x4654_6C67;
/// Chunk type of the JSON chunk (`JSON`).
pub(crate) const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type of the binary chunk (`BIN\0`).
pub(crate) const CHUNK_BIN: u32 = 0x004E_4942;

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Bytes read from the start of a file that is not a GLB to tell JSON
/// text from anything else.
const SNIFF_BYTES: u64 = 64;

/// Refuses `head`, the first bytes of a file without the GLB magic, when
/// it is not the start of a JSON object: [`IoError::NotGltf`] says what it
/// starts with. An empty or blank start, or one with a byte order mark,
/// is left to the JSON reader, whose messages name those.
fn not_json(file: &str, head: &[u8]) -> Result<(), IoError> {
    let text = head.trim_ascii_start();
    if text.is_empty() || text[0] == b'{' || head.starts_with(b"\xEF\xBB\xBF") {
        return Ok(());
    }
    // text as text (up to a cut character), anything else as bytes
    let valid = match std::str::from_utf8(text) {
        Ok(t) => Some(t),
        Err(e) if e.error_len().is_none() => std::str::from_utf8(&text[..e.valid_up_to()]).ok(),
        Err(_) => None,
    };
    let found = match valid.filter(|t| !t.chars().any(|c| c.is_control() && !c.is_whitespace())) {
        Some(t) => {
            let start: String = t.chars().take(24).collect();
            format!(
                "text that is not a JSON object: it starts with {:?}",
                start.trim_end()
            )
        }
        None => {
            let bytes: Vec<String> = head.iter().take(8).map(|b| format!("{b:02x}")).collect();
            format!(
                "no GLB magic (\"glTF\") and no JSON text: it starts with bytes {}",
                bytes.join(" ")
            )
        }
    };
    Err(IoError::NotGltf {
        file: file.to_string(),
        found,
    })
}

/// Reads `len` bytes of the container at `offset`; the caller keeps
/// `offset + len` within the container's length.
type ReadAt<'a> = dyn FnMut(u64, usize) -> Result<Vec<u8>, IoError> + 'a;

/// Where a GLB's parts are: its JSON text and the (offset, length) of
/// its BIN chunk's data, if any.
struct GlbParts {
    json: Vec<u8>,
    bin: Option<(u64, u64)>,
}

/// [`IoError::Glb`] for `file`.
fn glb_error(file: &str, reason: String) -> IoError {
    IoError::Glb {
        file: file.to_string(),
        reason,
    }
}

/// The total length a GLB of `size` bytes states in its 12-byte header
/// (magic, version 2, total length), checked against the file.
fn glb_length(file: &str, size: u64, read: &mut ReadAt<'_>) -> Result<u64, IoError> {
    if size < 12 {
        return Err(glb_error(
            file,
            format!("{size} bytes is shorter than the 12-byte header"),
        ));
    }
    let header = read(0, 12)?;
    let version = u32_at(&header, 4).unwrap_or(0);
    if version != 2 {
        return Err(glb_error(
            file,
            format!("version {version}, only 2 is supported"),
        ));
    }
    let length = u64::from(u32_at(&header, 8).unwrap_or(0));
    if length < 12 || length > size {
        return Err(glb_error(
            file,
            format!("header length {length} does not fit the file of {size} bytes"),
        ));
    }
    Ok(length)
}

/// The (type, data offset, data length) of every chunk of a GLB of
/// `length` bytes, each checked to end inside it.
fn glb_chunks(
    file: &str,
    length: u64,
    read: &mut ReadAt<'_>,
) -> Result<Vec<(u32, u64, u64)>, IoError> {
    let mut at = 12u64;
    let mut chunks = Vec::new();
    while at < length {
        if at + 8 > length {
            return Err(glb_error(
                file,
                format!("chunk header at byte {at} runs past the end"),
            ));
        }
        let h = read(at, 8)?;
        let (len, kind) = (
            u64::from(u32_at(&h, 0).unwrap_or(0)),
            u32_at(&h, 4).unwrap_or(0),
        );
        let start = at + 8;
        let end = start + len;
        if end > length {
            return Err(glb_error(
                file,
                format!("chunk at byte {at} of {len} bytes runs past the end"),
            ));
        }
        chunks.push((kind, start, len));
        // Chunks are 4-byte aligned (§4.4.3); tolerate a missing final pad.
        at = end.div_ceil(4) * 4;
    }
    Ok(chunks)
}

/// Splits a GLB of `size` bytes into its JSON text and the place of its
/// optional BIN chunk, checking the 12-byte header (magic, version 2,
/// total length) and every chunk bound. Only the header, the chunk
/// headers and the JSON chunk are read.
fn split_glb(file: &str, size: u64, read: &mut ReadAt<'_>) -> Result<GlbParts, IoError> {
    let length = glb_length(file, size, read)?;
    let chunks = glb_chunks(file, length, read)?;
    let &(first_kind, json_at, json_len) = chunks
        .first()
        .ok_or_else(|| glb_error(file, "no JSON chunk".to_string()))?;
    if first_kind != CHUNK_JSON {
        return Err(glb_error(
            file,
            format!("first chunk has type {first_kind:#010x}, not JSON"),
        ));
    }
    let bin = match chunks.get(1) {
        Some(&(CHUNK_BIN, o, l)) => Some((o, l)),
        _ => None,
    };
    if chunks
        .iter()
        .skip(2)
        .any(|&(k, _, _)| k == CHUNK_BIN || k == CHUNK_JSON)
    {
        return Err(glb_error(
            file,
            "more than one JSON or BIN chunk".to_string(),
        ));
    }
    // the JSON chunk lies inside the file, which is known to be this long
    let json = read(json_at, json_len as usize)?;
    Ok(GlbParts { json, bin })
}

/// Opens a resource file of `limit` bytes or more, refusing a shorter one
/// (nothing is read now: its bytes are read when needed).
fn open_limited(
    file: &str,
    path: &Path,
    limit: u64,
    place: &str,
) -> Result<Arc<SourceFile>, IoError> {
    let src = SourceFile::open(path).map_err(|source| IoError::Read {
        file: file.to_string(),
        path: path.to_path_buf(),
        source,
    })?;
    if src.len() < limit {
        return Err(IoError::invalid(
            file,
            place,
            format!(
                "byteLength {limit} but {} holds {} bytes",
                path.display(),
                src.len()
            ),
        ));
    }
    Ok(Arc::new(src))
}

/// Where a GLB's BIN chunk is.
enum Bin<'a> {
    /// In memory.
    Memory(&'a [u8]),
    /// `len` bytes of an open file from `offset`.
    File {
        file: Arc<SourceFile>,
        offset: u64,
        len: u64,
    },
}

impl Bin<'_> {
    fn len(&self) -> u64 {
        match self {
            Bin::Memory(b) => b.len() as u64,
            Bin::File { len, .. } => *len,
        }
    }
}

/// Reads through a window of a file, so that the many small reads of a
/// GLB's chunk headers take few system calls.
struct Window<'a> {
    file: &'a SourceFile,
    start: u64,
    bytes: Vec<u8>,
}

/// Bytes read at once by [`Window`].
const WINDOW_BYTES: usize = 64 << 10;

impl Window<'_> {
    fn read(&mut self, offset: u64, len: usize) -> std::io::Result<Vec<u8>> {
        let inside =
            offset >= self.start && offset + len as u64 <= self.start + self.bytes.len() as u64;
        if !inside {
            let n = (len.max(WINDOW_BYTES) as u64).min(self.file.len() - offset) as usize;
            self.bytes = vec![0; n];
            self.file.read_at(&mut self.bytes, offset)?;
            self.start = offset;
        }
        let from = (offset - self.start) as usize;
        Ok(self.bytes[from..from + len].to_vec())
    }
}

impl Asset {
    /// Loads a `.gltf` or `.glb` file (the container is told by the GLB
    /// magic, not the name), resolving buffers and images relative to the
    /// file's folder. Only regular files are read (a FIFO would block).
    ///
    /// A GLB's BIN chunk and external `.bin` files are not read now: the
    /// files stay open and the bytes an accessor spans are read when it is
    /// decoded, and the rest when the asset is saved. Reading fails (and
    /// says so) if such a file is changed in place meanwhile.
    pub fn load(path: &Path) -> Result<Asset, IoError> {
        let name = path.display().to_string();
        let read_err = |source| IoError::Read {
            file: name.clone(),
            path: path.to_path_buf(),
            source,
        };
        // A FIFO or device would block or never end: regular files only.
        if !std::fs::metadata(path).map_err(read_err)?.is_file() {
            return Err(read_err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file",
            )));
        }
        let src = Arc::new(SourceFile::open(path).map_err(read_err)?);
        let base = path.parent().map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        });
        let mut window = Window {
            file: &src,
            start: 0,
            bytes: Vec::new(),
        };
        let size = src.len();
        let magic = if size >= 4 {
            window.read(0, 4).map_err(read_err)?
        } else {
            Vec::new()
        };
        let mut asset = if u32_at(&magic, 0) == Some(GLB_MAGIC) {
            let parts = split_glb(&name, size, &mut |o, l| window.read(o, l).map_err(read_err))?;
            let bin = parts.bin.map(|(offset, len)| Bin::File {
                file: src.clone(),
                offset,
                len,
            });
            Asset::from_parts(&parts.json, bin, base, &name)?
        } else {
            // a few bytes say whether it is JSON text before all is read
            let head = window
                .read(0, size.min(SNIFF_BYTES) as usize)
                .map_err(read_err)?;
            not_json(&name, &head)?;
            let mut text = vec![0; size as usize];
            src.read_at(&mut text, 0).map_err(read_err)?;
            Asset::from_parts(&text, None, base, &name)?
        };
        asset.source = Some(path.to_path_buf());
        if let Ok(c) = std::fs::canonicalize(path) {
            asset.input_files.push(c);
        }
        Ok(asset)
    }

    /// Parses an asset from memory. `base_dir` is the folder relative URIs
    /// resolve in (`None`: only data URIs and the GLB BIN chunk are
    /// available); `name` is used in messages. A GLB's BIN chunk is copied
    /// into the asset; external `.bin` files are opened and read when
    /// needed, as by [`Asset::load`].
    pub fn from_slice(bytes: &[u8], base_dir: Option<&Path>, name: &str) -> Result<Asset, IoError> {
        if u32_at(bytes, 0) == Some(GLB_MAGIC) {
            let parts = split_glb(name, bytes.len() as u64, &mut |o, l| {
                Ok(bytes[o as usize..o as usize + l].to_vec())
            })?;
            let bin = parts
                .bin
                .map(|(o, l)| Bin::Memory(&bytes[o as usize..(o + l) as usize]));
            Asset::from_parts(&parts.json, bin, base_dir, name)
        } else {
            not_json(name, &bytes[..bytes.len().min(SNIFF_BYTES as usize)])?;
            Asset::from_parts(bytes, None, base_dir, name)
        }
    }

    /// Builds an asset from its JSON text and its GLB BIN chunk, if any.
    fn from_parts(
        json_bytes: &[u8],
        bin: Option<Bin<'_>>,
        base_dir: Option<&Path>,
        name: &str,
    ) -> Result<Asset, IoError> {
        let root = parse_json(name, json_bytes)?;
        let glb = bin.is_some();
        let mut loader = Loader {
            file: name,
            base_dir,
            input_files: Vec::new(),
        };
        let (buffers, buffer_files) = loader.buffers(&root, bin)?;
        let (images, warnings) = loader.images(&root)?;
        let asset = Asset {
            name: name.to_string(),
            source: None,
            doc: Value::Object(root),
            buffers,
            images,
            warnings,
            embedded: !glb && buffer_files.iter().all(Option::is_none),
            buffer_files,
            input_files: loader.input_files,
            edited: false,
            new_inputs: Vec::new(),
            chunks: Default::default(),
        };
        asset.check_structure()?;
        Ok(asset)
    }
}

/// The JSON text of `file` parsed into its root object; an empty or blank
/// text, a byte order mark, bad JSON and a root that is not an object are
/// refused.
fn parse_json(file: &str, json_bytes: &[u8]) -> Result<Map<String, Value>, IoError> {
    let json_error = |reason: &str| IoError::Json {
        file: file.to_string(),
        reason: reason.to_string(),
    };
    if json_bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(json_error(if json_bytes.is_empty() {
            "the file is empty"
        } else {
            "the file holds only white space"
        }));
    }
    if json_bytes.starts_with(b"\xEF\xBB\xBF") {
        return Err(json_error(
            "the text starts with a UTF-8 byte order mark, which glTF JSON must not have (glTF 2.0 §3.2); remove the first three bytes",
        ));
    }
    let doc: Value = serde_json::from_slice(json_bytes).map_err(|e| json_error(&e.to_string()))?;
    match doc {
        Value::Object(root) => Ok(root),
        _ => Err(json_error("the root is not an object")),
    }
}

/// A buffer's `byteLength`, required.
fn byte_length(file: &str, obj: &Map<String, Value>, place: &str) -> Result<u64, IoError> {
    obj.get("byteLength")
        .and_then(super::json::as_uint)
        .ok_or_else(|| {
            IoError::invalid(
                file,
                format!("{place}.byteLength"),
                "is missing or not a non-negative integer",
            )
        })
}

/// Buffer 0 of a GLB, without a URI: the first `len` bytes of the BIN
/// chunk, refused when it holds fewer.
fn glb_buffer(file: &str, bin: Bin<'_>, len: u64, place: &str) -> Result<Base, IoError> {
    let have = bin.len();
    if have < len {
        return Err(IoError::invalid(
            file,
            format!("{place}.byteLength"),
            format!("{len} but the GLB BIN chunk holds {have} bytes"),
        ));
    }
    Ok(match bin {
        Bin::Memory(b) => Base::Memory(Arc::new(b[..len as usize].to_vec())),
        Bin::File { file, offset, .. } => Base::File { file, offset, len },
    })
}

/// The resources of one document being loaded: where its relative URIs
/// resolve, and the files read so far.
struct Loader<'a> {
    /// The asset, for messages.
    file: &'a str,
    base_dir: Option<&'a Path>,
    /// The canonical paths of the files read.
    input_files: Vec<PathBuf>,
}

impl Loader<'_> {
    /// Notes `path` as read.
    fn read(&mut self, path: &Path) {
        if let Ok(c) = std::fs::canonicalize(path) {
            self.input_files.push(c);
        }
    }

    /// [`IoError::Uri`] for `uri` at `place`.
    fn refuse(&self, place: &str, uri: &str, reason: String) -> IoError {
        IoError::Uri {
            file: self.file.to_string(),
            place: place.to_string(),
            uri: uri.chars().take(64).collect(),
            reason,
        }
    }

    /// The data of a buffer with a `uri` (at `uplace`): the first `len`
    /// bytes of a data URI, or a file of at least `len` bytes (with its
    /// path relative to the document).
    fn uri_buffer(
        &mut self,
        uri: &str,
        len: u64,
        uplace: &str,
    ) -> Result<(Base, Option<String>), IoError> {
        let resolved = resolve(uri, self.base_dir).map_err(|r| self.refuse(uplace, uri, r))?;
        match resolved {
            Resolved::Data { mut bytes, .. } => {
                if (bytes.len() as u64) < len {
                    return Err(IoError::invalid(
                        self.file,
                        uplace,
                        format!(
                            "byteLength {len} but the data URI holds {} bytes",
                            bytes.len()
                        ),
                    ));
                }
                bytes.truncate(len as usize);
                Ok((Base::Memory(Arc::new(bytes)), None))
            }
            Resolved::File { path, relative } => {
                let src = open_limited(self.file, &path, len, uplace)?;
                self.read(&path);
                let base = Base::File {
                    file: src,
                    offset: 0,
                    len,
                };
                Ok((base, Some(relative)))
            }
        }
    }

    /// The buffers of `root` (a GLB's BIN chunk `bin` feeds buffer 0
    /// when it has no URI), and for each up to the last with a file the
    /// file's relative path.
    fn buffers(
        &mut self,
        root: &Map<String, Value>,
        mut bin: Option<Bin<'_>>,
    ) -> Result<(Vec<BufferData>, Vec<Option<String>>), IoError> {
        let file = self.file;
        let mut buffers = Vec::new();
        let mut buffer_files: Vec<Option<String>> = Vec::new();
        for (i, b) in array(file, root, "buffers", "")?.iter().enumerate() {
            let place = format!("buffers[{i}]");
            let obj = object_at(file, b, &place)?;
            let len = byte_length(file, obj, &place)?;
            let base = match opt_str(file, obj, "uri", &place)? {
                Some(uri) => {
                    let (base, relative) = self.uri_buffer(uri, len, &format!("{place}.uri"))?;
                    if relative.is_some() {
                        buffer_files.resize(i, None);
                        buffer_files.push(relative);
                    }
                    Some(base)
                }
                None if i == 0 => bin
                    .take()
                    .map(|bin| glb_buffer(file, bin, len, &place))
                    .transpose()?,
                // A buffer without data, e.g. an EXT_meshopt_compression
                // fallback; a buffer view into it fails when decoded.
                None => None,
            };
            buffers.push(BufferData {
                data: base.map(Layout::whole),
            });
        }
        Ok((buffers, buffer_files))
    }

    /// The images of `root`: a file resolved, anything else inline. The
    /// animation does not need images: one that cannot be read is kept as
    /// it is written, with one of the warnings.
    fn images(
        &mut self,
        root: &Map<String, Value>,
    ) -> Result<(Vec<ImageSource>, Vec<String>), IoError> {
        let file = self.file;
        let mut images = Vec::new();
        let mut warnings = Vec::new();
        for (i, im) in array(file, root, "images", "")?.iter().enumerate() {
            let place = format!("images[{i}]");
            let obj = object_at(file, im, &place)?;
            let src = match opt_str(file, obj, "uri", &place)? {
                Some(uri) if !uri.starts_with("data:") => match resolve(uri, self.base_dir) {
                    Ok(Resolved::File { relative, path }) => {
                        self.read(&path);
                        ImageSource::File { relative, path }
                    }
                    Ok(Resolved::Data { .. }) => ImageSource::Inline,
                    Err(reason) => {
                        let e = self.refuse(&format!("{place}.uri"), uri, reason);
                        warnings.push(format!("{e}; the reference is kept as it is"));
                        ImageSource::Inline
                    }
                },
                _ => ImageSource::Inline,
            };
            images.push(src);
        }
        Ok((images, warnings))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(json: &[u8], bin: Option<&[u8]>, total: Option<u32>) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&GLB_MAGIC.to_le_bytes());
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&0u32.to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
        out.extend_from_slice(json);
        if let Some(b) = bin {
            out.extend_from_slice(&(b.len() as u32).to_le_bytes());
            out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
            out.extend_from_slice(b);
        }
        let n = total.unwrap_or(out.len() as u32);
        out[8..12].copy_from_slice(&n.to_le_bytes());
        out
    }

    #[test]
    fn glb_header_checks() {
        let j = br#"{"asset":{"version":"2.0"}}"#;
        assert!(Asset::from_slice(&glb(j, None, None), None, "t").is_ok());
        assert!(Asset::from_slice(&glb(j, None, Some(8)), None, "t").is_err());
        assert!(Asset::from_slice(&glb(j, None, Some(9999)), None, "t").is_err());
        assert!(Asset::from_slice(&GLB_MAGIC.to_le_bytes(), None, "t").is_err());
        let mut bad = glb(j, None, None);
        bad[12] = 0xFF; // chunk length past the end
        bad[13] = 0xFF;
        assert!(Asset::from_slice(&bad, None, "t").is_err());
    }

    #[test]
    fn glb_bin_chunk_feeds_buffer_zero() {
        let j = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":3}]}"#;
        let a = Asset::from_slice(&glb(j, Some(&[1, 2, 3, 0]), None), None, "t").unwrap();
        assert_eq!(a.read_buffer(0).unwrap().as_deref(), Some(&[1u8, 2, 3][..]));
        let j = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":9}]}"#;
        assert!(Asset::from_slice(&glb(j, Some(&[1, 2, 3, 0]), None), None, "t").is_err());
    }
}
