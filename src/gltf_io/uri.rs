//! URI resolution for buffers and images, done by this crate alone.
//!
//! glTF 2.0 §3.3 "URIs" allows data URIs (RFC 2397) and relative references
//! (RFC 3986 §4.2), percent-encoded. We accept exactly:
//!
//! - `data:[<mediatype>];base64,<data>`, decoded with the standard base64
//!   alphabet (RFC 4648 §4), and `data:[<mediatype>],<data>` percent-encoded;
//! - relative paths that, once percent-decoded, stay inside the asset's own
//!   folder, name a regular file and do not escape through a symbolic link.
//!
//! Everything else is refused: absolute paths, any scheme (`file:`,
//! `http:`, a drive letter `C:`), a `..` that climbs out of the folder
//! (also when written `%2E%2E` or `..%2F`), a `%` not followed by two hex
//! digits, and percent-encoded bytes that are not UTF-8 (such as `%FF`).

use base64::Engine as _;
use std::path::{Path, PathBuf};

/// Where a URI points, once checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Resolved {
    /// A `data:` URI: its media type (may be empty) and decoded bytes.
    Data {
        /// The media type before `;base64`, e.g. `application/octet-stream`.
        mime: String,
        /// The decoded payload.
        bytes: Vec<u8>,
    },
    /// A file inside the asset's folder.
    File {
        /// The percent-decoded relative path, with `/` separators.
        relative: String,
        /// `base_dir` joined with `relative`.
        path: PathBuf,
    },
}

/// Why a URI is refused (the caller adds file and place).
pub type Refusal = String;

/// True when `uri` starts with an RFC 3986 scheme (`ALPHA *( ALPHA / DIGIT
/// / "+" / "-" / "." ) ":"`); a Windows drive letter counts as one.
fn has_scheme(uri: &str) -> bool {
    let Some(colon) = uri.find(':') else {
        return false;
    };
    let scheme = &uri[..colon];
    let mut chars = scheme.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
}

/// Strict percent-decoding (RFC 3986 §2.1): every `%` must introduce two
/// hex digits and the decoded bytes must be UTF-8 without NUL.
pub fn percent_decode_strict(s: &str) -> Result<String, Refusal> {
    let out = percent_decode_bytes(s)?;
    let text =
        String::from_utf8(out).map_err(|_| "percent-encoded bytes are not UTF-8".to_string())?;
    if text.contains('\0') {
        return Err("contains a NUL character".into());
    }
    Ok(text)
}

/// Percent-decodes to raw bytes (RFC 3986 §2.1); `Err` on a `%` not
/// followed by two hex digits.
fn percent_decode_bytes(s: &str) -> Result<Vec<u8>, Refusal> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .filter(|h| h.chars().all(|c| c.is_ascii_hexdigit()))
                .ok_or_else(|| format!("bad percent-encoding at byte {i}"))?;
            out.push(u8::from_str_radix(hex, 16).map_err(|e| e.to_string())?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// Decodes a `data:` URI (RFC 2397): `data:<mediatype>;base64,<payload>`
/// in base64, or `data:<mediatype>,<payload>` percent-encoded.
pub fn decode_data_uri(uri: &str) -> Result<(String, Vec<u8>), Refusal> {
    let rest = &uri[5..];
    let comma = rest
        .find(',')
        .ok_or_else(|| "data URI without a comma".to_string())?;
    let header = &rest[..comma];
    let payload = &rest[comma + 1..];
    match header.strip_suffix(";base64") {
        Some(mime) => {
            let bytes = base64::engine::general_purpose::STANDARD_NO_PAD
                .decode(payload.trim_end_matches('='))
                .map_err(|e| format!("bad base64 in data URI: {e}"))?;
            Ok((mime.to_string(), bytes))
        }
        None => Ok((header.to_string(), percent_decode_bytes(payload)?)),
    }
}

/// Normalizes a decoded relative path: splits on `/` and `\`, drops `.`
/// and empty segments, resolves `..` and refuses one that would leave the
/// folder.
fn normalize_relative(decoded: &str) -> Result<String, Refusal> {
    let mut parts: Vec<&str> = Vec::new();
    for seg in decoded.split(['/', '\\']) {
        match seg {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err("`..` leaves the asset's folder".into());
                }
            }
            s => parts.push(s),
        }
    }
    if parts.is_empty() {
        return Err("names no file".into());
    }
    Ok(parts.join("/"))
}

/// Resolves `uri` against `base_dir` (the folder of the asset); `None` as
/// `base_dir` means the asset came from memory and only data URIs work.
///
/// The file is checked to exist, to be a regular file, and (after
/// following symbolic links) to lie inside `base_dir`.
pub fn resolve(uri: &str, base_dir: Option<&Path>) -> Result<Resolved, Refusal> {
    if uri.starts_with("data:") {
        let (mime, bytes) = decode_data_uri(uri)?;
        return Ok(Resolved::Data { mime, bytes });
    }
    if has_scheme(uri) {
        return Err("URIs with a scheme are not read (only data: and relative paths)".into());
    }
    if uri.starts_with('/') || uri.starts_with('\\') {
        return Err("absolute paths are not read".into());
    }
    // Query and fragment are not part of a file name (RFC 3986 §3.4/3.5).
    let path_part = uri.split(['?', '#']).next().unwrap_or("");
    let decoded = percent_decode_strict(path_part)?;
    if decoded.starts_with('/') || decoded.starts_with('\\') || has_scheme(&decoded) {
        return Err("decodes to an absolute path".into());
    }
    let relative = normalize_relative(&decoded)?;
    let base = base_dir.ok_or_else(|| "no folder to resolve relative URIs in".to_string())?;
    let path = base.join(&relative);
    let meta = std::fs::metadata(&path).map_err(|e| format!("cannot open: {e}"))?;
    if !meta.is_file() {
        return Err("is not a regular file".into());
    }
    let canon_base =
        std::fs::canonicalize(base).map_err(|e| format!("cannot resolve folder: {e}"))?;
    let canon = std::fs::canonicalize(&path).map_err(|e| format!("cannot resolve: {e}"))?;
    if !canon.starts_with(&canon_base) {
        return Err("leaves the asset's folder through a link".into());
    }
    Ok(Resolved::File { relative, path })
}

/// Percent-encodes a relative path for writing as a URI: keeps RFC 3986
/// unreserved characters and `/`, encodes everything else.
pub fn encode_relative(relative: &str) -> String {
    let mut out = String::with_capacity(relative.len());
    for b in relative.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strict_decoding_refuses_bad_escapes() {
        assert_eq!(percent_decode_strict("a%20b").unwrap(), "a b");
        assert!(percent_decode_strict("%FF").is_err());
        assert!(percent_decode_strict("%4").is_err());
        assert!(percent_decode_strict("%zz").is_err());
        assert!(percent_decode_strict("%00").is_err());
    }

    #[test]
    fn schemes_and_absolute_paths_refused() {
        for uri in [
            "file:///etc/passwd",
            "http://x/y.bin",
            "C:/a.bin",
            "/etc/passwd",
            "\\\\srv\\x",
        ] {
            assert!(resolve(uri, Some(Path::new("."))).is_err(), "{uri}");
        }
    }

    #[test]
    fn dotdot_escapes_refused_but_inner_dotdot_normalized() {
        assert!(normalize_relative("../a").is_err());
        assert!(normalize_relative("a/../../b").is_err());
        assert_eq!(normalize_relative("a/../b").unwrap(), "b");
        assert_eq!(normalize_relative("./sub/x.bin").unwrap(), "sub/x.bin");
        assert!(resolve("..%2Fx.bin", Some(Path::new("."))).is_err());
        assert!(resolve("%2E%2E/x.bin", Some(Path::new("."))).is_err());
    }

    #[test]
    fn data_uri_decodes() {
        let (m, b) = decode_data_uri("data:application/octet-stream;base64,AAEC").unwrap();
        assert_eq!(m, "application/octet-stream");
        assert_eq!(b, vec![0, 1, 2]);
        let (_, b) = decode_data_uri("data:application/gltf-buffer,%00A").unwrap();
        assert_eq!(b, vec![0, b'A']);
        assert!(decode_data_uri("data:application/gltf-buffer;base64,@@").is_err());
    }

    #[test]
    fn encode_relative_round_trips() {
        let s = "sub dir/ä#.bin";
        assert_eq!(percent_decode_strict(&encode_relative(s)).unwrap(), s);
    }
}
