//! Small checked accessors on the JSON tree, each naming the place on error.

use super::IoError;
use serde_json::{Map, Value};

/// A JSON number as a non-negative integer: an integer literal, or a
/// float literal with no fraction (`2.0`, `2.0e0`; glTF JSON readers such
/// as the Khronos validator accept these) up to 2⁵³.
pub fn as_uint(v: &Value) -> Option<u64> {
    if let Some(u) = v.as_u64() {
        return Some(u);
    }
    let f = v.as_f64()?;
    (f >= 0.0 && f.fract() == 0.0 && f <= 9_007_199_254_740_992.0).then_some(f as u64)
}

/// [`as_uint`] as a `usize`.
pub fn as_index(v: &Value) -> Option<usize> {
    as_uint(v).and_then(|u| usize::try_from(u).ok())
}

/// A JSON object member as an index, `None` when absent; an error when it
/// is not a non-negative integer.
pub fn opt_index(
    file: &str,
    obj: &Map<String, Value>,
    key: &str,
    place: &str,
) -> Result<Option<usize>, IoError> {
    match obj.get(key) {
        None => Ok(None),
        Some(v) => as_index(v).map(Some).ok_or_else(|| {
            IoError::invalid(
                file,
                format!("{place}.{key}"),
                "is not a non-negative integer",
            )
        }),
    }
}

/// A required index member.
pub fn req_index(
    file: &str,
    obj: &Map<String, Value>,
    key: &str,
    place: &str,
) -> Result<usize, IoError> {
    opt_index(file, obj, key, place)?
        .ok_or_else(|| IoError::invalid(file, format!("{place}.{key}"), "is missing"))
}

/// Errors unless `i < len`.
pub fn check_in(file: &str, i: usize, len: usize, place: &str, what: &str) -> Result<(), IoError> {
    if i < len {
        Ok(())
    } else {
        Err(IoError::invalid(
            file,
            place,
            format!("{what} {i} does not exist ({len} {what}s)"),
        ))
    }
}

/// An optional string member; an error when present but not a string.
pub fn opt_str<'a>(
    file: &str,
    obj: &'a Map<String, Value>,
    key: &str,
    place: &str,
) -> Result<Option<&'a str>, IoError> {
    match obj.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(_) => Err(IoError::invalid(
            file,
            format!("{place}.{key}"),
            "is not a string",
        )),
    }
}

/// The object at `root[key][i]`, an error when it is not an object.
pub fn object_at<'a>(
    file: &str,
    v: &'a Value,
    place: &str,
) -> Result<&'a Map<String, Value>, IoError> {
    v.as_object()
        .ok_or_else(|| IoError::invalid(file, place, "is not an object"))
}

/// The array `root[key]`, empty when absent; an error when not an array.
pub fn array<'a>(
    file: &str,
    obj: &'a Map<String, Value>,
    key: &str,
    place: &str,
) -> Result<&'a [Value], IoError> {
    match obj.get(key) {
        None => Ok(&[]),
        Some(Value::Array(a)) => Ok(a),
        Some(_) => {
            let p = if place.is_empty() {
                key.to_string()
            } else {
                format!("{place}.{key}")
            };
            Err(IoError::invalid(file, p, "is not an array"))
        }
    }
}
