//! Reading: container detection, GLB framing (glTF 2.0 §4.4 "Binary glTF
//! Layout"), JSON parsing into an order-preserving tree, and loading of
//! every buffer and image reference through [`super::uri`].

use super::json::{array, object_at, opt_str};
use super::uri::{resolve, Resolved};
use super::{Asset, BufferData, ImageSource, IoError};
use serde_json::Value;
use std::io::Read as _;
use std::path::Path;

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

/// Splits a GLB into its JSON text and optional BIN chunk, checking the
/// 12-byte header (magic, version 2, total length) and every chunk bound.
fn split_glb<'a>(file: &str, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>), IoError> {
    let err = |reason: String| IoError::Glb {
        file: file.to_string(),
        reason,
    };
    if bytes.len() < 12 {
        return Err(err(format!(
            "{} bytes is shorter than the 12-byte header",
            bytes.len()
        )));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(err(format!("version {version}, only 2 is supported")));
    }
    let length = u32_at(bytes, 8).unwrap_or(0) as usize;
    if length < 12 || length > bytes.len() {
        return Err(err(format!(
            "header length {length} does not fit the file of {} bytes",
            bytes.len()
        )));
    }
    let bytes = &bytes[..length];
    let mut at = 12;
    let mut chunks: Vec<(u32, &[u8])> = Vec::new();
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(err(format!("chunk header at byte {at} runs past the end")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                err(format!(
                    "chunk at byte {at} of {len} bytes runs past the end"
                ))
            })?;
        chunks.push((kind, &bytes[start..end]));
        // Chunks are 4-byte aligned (§4.4.3); tolerate a missing final pad.
        at = end.div_ceil(4) * 4;
    }
    let (first_kind, json) = *chunks
        .first()
        .ok_or_else(|| err("no JSON chunk".to_string()))?;
    if first_kind != CHUNK_JSON {
        return Err(err(format!(
            "first chunk has type {first_kind:#010x}, not JSON"
        )));
    }
    let bin = match chunks.get(1) {
        Some(&(CHUNK_BIN, b)) => Some(b),
        _ => None,
    };
    if chunks
        .iter()
        .skip(2)
        .any(|&(k, _)| k == CHUNK_BIN || k == CHUNK_JSON)
    {
        return Err(err("more than one JSON or BIN chunk".to_string()));
    }
    Ok((json, bin))
}

/// Reads at most `limit` bytes of a regular file, refusing a shorter one;
/// nothing is allocated on the word of `limit`.
fn read_limited(file: &str, path: &Path, limit: u64, place: &str) -> Result<Vec<u8>, IoError> {
    let read_err = |source| IoError::Read {
        file: file.to_string(),
        path: path.to_path_buf(),
        source,
    };
    let f = std::fs::File::open(path).map_err(read_err)?;
    let actual = f.metadata().map_err(read_err)?.len();
    if actual < limit {
        return Err(IoError::invalid(
            file,
            place,
            format!(
                "byteLength {limit} but {} holds {actual} bytes",
                path.display()
            ),
        ));
    }
    let mut out = Vec::new();
    f.take(limit).read_to_end(&mut out).map_err(read_err)?;
    if (out.len() as u64) < limit {
        return Err(IoError::invalid(
            file,
            place,
            format!("{} ended early", path.display()),
        ));
    }
    Ok(out)
}

impl Asset {
    /// Loads a `.gltf` or `.glb` file (the container is told by the GLB
    /// magic, not the name), resolving buffers and images relative to the
    /// file's folder. Only regular files are read (a FIFO would block).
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
        let bytes = std::fs::read(path).map_err(read_err)?;
        let base = path.parent().map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        });
        let mut asset = Asset::from_slice(&bytes, base, &name)?;
        asset.source = Some(path.to_path_buf());
        if let Ok(c) = std::fs::canonicalize(path) {
            asset.input_files.push(c);
        }
        Ok(asset)
    }

    /// Parses an asset from memory. `base_dir` is the folder relative URIs
    /// resolve in (`None`: only data URIs and the GLB BIN chunk are
    /// available); `name` is used in messages.
    pub fn from_slice(bytes: &[u8], base_dir: Option<&Path>, name: &str) -> Result<Asset, IoError> {
        let file = name.to_string();
        let is_glb = u32_at(bytes, 0) == Some(GLB_MAGIC);
        let (json_bytes, bin) = if is_glb {
            split_glb(&file, bytes)?
        } else {
            (bytes, None)
        };
        let doc: Value = serde_json::from_slice(json_bytes).map_err(|e| IoError::Json {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        let root = doc.as_object().ok_or_else(|| IoError::Json {
            file: file.clone(),
            reason: "the root is not an object".into(),
        })?;
        let mut input_files = Vec::new();

        let mut buffers = Vec::new();
        for (i, b) in array(&file, root, "buffers", "")?.iter().enumerate() {
            let place = format!("buffers[{i}]");
            let obj = object_at(&file, b, &place)?;
            let len = obj
                .get("byteLength")
                .and_then(super::json::as_uint)
                .ok_or_else(|| {
                    IoError::invalid(
                        &file,
                        format!("{place}.byteLength"),
                        "is missing or not a non-negative integer",
                    )
                })?;
            let data = match opt_str(&file, obj, "uri", &place)? {
                Some(uri) => {
                    let uplace = format!("{place}.uri");
                    let refuse = |reason: String| IoError::Uri {
                        file: file.clone(),
                        place: uplace.clone(),
                        uri: uri.chars().take(64).collect(),
                        reason,
                    };
                    match resolve(uri, base_dir).map_err(refuse)? {
                        Resolved::Data { mut bytes, .. } => {
                            if (bytes.len() as u64) < len {
                                return Err(IoError::invalid(
                                    &file,
                                    uplace,
                                    format!(
                                        "byteLength {len} but the data URI holds {} bytes",
                                        bytes.len()
                                    ),
                                ));
                            }
                            bytes.truncate(len as usize);
                            Some(bytes)
                        }
                        Resolved::File { path, .. } => {
                            let data = read_limited(&file, &path, len, &uplace)?;
                            if let Ok(c) = std::fs::canonicalize(&path) {
                                input_files.push(c);
                            }
                            Some(data)
                        }
                    }
                }
                None if i == 0 && bin.is_some() => {
                    let bin = bin.unwrap_or_default();
                    if (bin.len() as u64) < len {
                        return Err(IoError::invalid(
                            &file,
                            format!("{place}.byteLength"),
                            format!("{len} but the GLB BIN chunk holds {} bytes", bin.len()),
                        ));
                    }
                    Some(bin[..len as usize].to_vec())
                }
                // A buffer without data, e.g. an EXT_meshopt_compression
                // fallback; a buffer view into it fails when decoded.
                None => None,
            };
            buffers.push(BufferData { bytes: data });
        }

        let mut images = Vec::new();
        for (i, im) in array(&file, root, "images", "")?.iter().enumerate() {
            let place = format!("images[{i}]");
            let obj = object_at(&file, im, &place)?;
            let src = match opt_str(&file, obj, "uri", &place)? {
                Some(uri) if uri.starts_with("data:") => ImageSource::Inline,
                Some(uri) => {
                    let refuse = |reason: String| IoError::Uri {
                        file: file.clone(),
                        place: format!("{place}.uri"),
                        uri: uri.chars().take(64).collect(),
                        reason,
                    };
                    match resolve(uri, base_dir).map_err(refuse)? {
                        Resolved::File { relative, path } => {
                            if let Ok(c) = std::fs::canonicalize(&path) {
                                input_files.push(c);
                            }
                            ImageSource::File { relative, path }
                        }
                        Resolved::Data { .. } => ImageSource::Inline,
                    }
                }
                None => ImageSource::Inline,
            };
            images.push(src);
        }

        let asset = Asset {
            name: file,
            source: None,
            doc,
            buffers,
            images,
            input_files,
            edited: false,
            new_inputs: Vec::new(),
        };
        asset.check_structure()?;
        Ok(asset)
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
        assert_eq!(a.buffers[0].bytes.as_deref(), Some(&[1u8, 2, 3][..]));
        let j = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":9}]}"#;
        assert!(Asset::from_slice(&glb(j, Some(&[1, 2, 3, 0]), None), None, "t").is_err());
    }
}
