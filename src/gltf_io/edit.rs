//! Writing new keys into a sampler: new accessors, never an edit in place.
//!
//! Like glTF-Transform's functions, an accessor another sampler (or a
//! mesh) may share is never changed: new float accessors and buffer views
//! are appended to the first buffer holding data and the sampler is
//! re-pointed; the old ones
//! become orphans for [`Asset::prune_unused`].

use super::{Asset, BufferData, IoError};
use crate::track::{Interpolation, Track};
use serde_json::{json, Map, Value};

/// A JSON number holding exactly the f32 `x` (written through f64, so the
/// text reads back to the same f32 in any parser).
fn number(x: f32) -> Value {
    serde_json::Number::from_f64(x as f64).map_or(Value::Null, Value::Number)
}

impl Asset {
    /// Appends `bytes` to the first buffer that holds data (a new buffer
    /// when none does) as a new buffer view starting on a 4-byte boundary;
    /// returns the view index.
    fn append_view(&mut self, bytes: &[u8]) -> usize {
        // The first buffer that holds data; a buffer without data of its
        // own (e.g. a compression fallback) must not gain some.
        let target = match self.buffers.iter().position(|b| b.bytes.is_some()) {
            Some(i) => i,
            None => {
                self.buffers.push(BufferData {
                    bytes: Some(Vec::new()),
                });
                self.push_root("buffers", json!({"byteLength": 0}))
            }
        };
        let data = self.buffers[target].bytes.get_or_insert_with(Vec::new);
        while data.len() % 4 != 0 {
            data.push(0);
        }
        let offset = data.len();
        data.extend_from_slice(bytes);
        let new_len = data.len();
        if let Some(b) = self
            .doc
            .pointer_mut(&format!("/buffers/{target}"))
            .and_then(Value::as_object_mut)
        {
            b.insert("byteLength".into(), json!(new_len));
        }
        self.push_root(
            "bufferViews",
            json!({"buffer": target, "byteOffset": offset, "byteLength": bytes.len()}),
        )
    }

    /// Pushes `v` onto the top-level array `key` (created if absent);
    /// returns its index.
    fn push_root(&mut self, key: &str, v: Value) -> usize {
        let root = self.doc.as_object_mut().expect("checked on load");
        let arr = root.entry(key).or_insert_with(|| json!([]));
        if !arr.is_array() {
            *arr = json!([]);
        }
        let a = arr.as_array_mut().expect("just made an array");
        a.push(v);
        a.len() - 1
    }

    /// Writes a new float accessor of `count` elements of `ty`.
    fn new_float_accessor(
        &mut self,
        values: &[f32],
        count: usize,
        ty: &str,
        min_max: bool,
    ) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.append_view(&bytes);
        let mut acc = Map::new();
        acc.insert("bufferView".into(), json!(view));
        acc.insert("componentType".into(), json!(5126));
        acc.insert("count".into(), json!(count));
        acc.insert("type".into(), json!(ty));
        if min_max {
            let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            acc.insert("min".into(), json!([number(lo)]));
            acc.insert("max".into(), json!([number(hi)]));
        }
        self.push_root("accessors", Value::Object(acc))
    }

    /// Replaces the keys of `animations[animation].samplers[sampler]` by
    /// `track`: writes a new SCALAR float input accessor (with exact
    /// `min`/`max` of the f32 times written) and a new float output
    /// accessor (VEC3/VEC4/SCALAR as the old output, count per
    /// interpolation), re-points the sampler and sets its interpolation.
    /// Existing accessors are never changed. Samplers given identical f32
    /// times share one new input accessor.
    ///
    /// Errors when the sampler does not exist, when the track's layout does
    /// not match (width against the old output type, value count against
    /// key count × width × 3 for CUBICSPLINE), or when the times are not
    /// finite and strictly increasing once rounded to f32, or a value
    /// overflows f32.
    pub fn set_sampler_keys(
        &mut self,
        animation: usize,
        sampler: usize,
        track: &Track,
    ) -> Result<(), IoError> {
        let file = self.name.clone();
        let sp = format!("animations[{animation}].samplers[{sampler}]");
        let old_out = self
            .doc
            .pointer(&format!(
                "/animations/{animation}/samplers/{sampler}/output"
            ))
            .and_then(super::json::as_uint)
            .ok_or_else(|| IoError::invalid(&file, &sp, "no such sampler"))?
            as usize;
        let old_ty = self
            .root_array("accessors")
            .get(old_out)
            .and_then(|a| a.get("type"))
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string();
        let ty = match (old_ty.as_str(), track.width) {
            ("SCALAR", w) if w >= 1 => "SCALAR",
            ("VEC3", 3) => "VEC3",
            ("VEC4", 4) => "VEC4",
            (t, w) => {
                return Err(IoError::invalid(
                    &file,
                    format!("{sp}.output"),
                    format!("track of width {w} cannot replace a {t} output"),
                ))
            }
        };
        let per_key = if track.interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let n = track.times.len();
        if n == 0 || track.values.len() != n * per_key * track.width {
            return Err(IoError::invalid(
                &file,
                &sp,
                format!(
                    "track has {} keys and {} values; {} needs keys × {} × width {}",
                    n,
                    track.values.len(),
                    track.interpolation.as_gltf(),
                    per_key,
                    track.width
                ),
            ));
        }
        let times: Vec<f32> = track.times.iter().map(|&t| t as f32).collect();
        if let Some(k) = times.iter().position(|t| !t.is_finite()) {
            return Err(IoError::invalid(
                &file,
                &sp,
                format!("time of key {k} is not finite in f32"),
            ));
        }
        if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(IoError::invalid(
                &file,
                &sp,
                format!(
                    "times at keys {k} and {} are not increasing once rounded to f32",
                    k + 1
                ),
            ));
        }
        let values: Vec<f32> = track.values.iter().map(|&v| v as f32).collect();
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(IoError::invalid(
                &file,
                &sp,
                format!("value {k} is not finite in f32"),
            ));
        }
        let bits: Vec<u32> = times.iter().map(|t| t.to_bits()).collect();
        let input = match self.new_inputs.iter().find(|(b, _)| *b == bits) {
            Some(&(_, i)) => i,
            None => {
                let i = self.new_float_accessor(&times, n, "SCALAR", true);
                self.new_inputs.push((bits, i));
                i
            }
        };
        let elements = values.len() / if ty == "SCALAR" { 1 } else { track.width };
        let output = self.new_float_accessor(&values, elements, ty, false);
        let s = self
            .doc
            .pointer_mut(&format!("/animations/{animation}/samplers/{sampler}"))
            .and_then(Value::as_object_mut)
            .ok_or_else(|| IoError::invalid(&file, &sp, "no such sampler"))?;
        s.insert("input".into(), json!(input));
        s.insert("output".into(), json!(output));
        s.insert("interpolation".into(), json!(track.interpolation.as_gltf()));
        self.edited = true;
        Ok(())
    }
}
