//! Writing new keys into a sampler: new accessors, never an edit in place.
//!
//! Like glTF-Transform's functions, an accessor another sampler (or a
//! mesh) may share is never changed: new float accessors and buffer views
//! are appended to the first buffer holding data and the sampler is
//! re-pointed; the old ones
//! become orphans for [`Asset::prune_unused`].

use super::store::Layout;
use super::{Asset, BufferData, IoError, NewInput};
use crate::track::{Interpolation, TargetPath, Track};
use serde_json::{json, Map, Value};
use std::sync::Arc;

/// A JSON number holding exactly the f32 `x` (written through f64, so the
/// text reads back to the same f32 in any parser).
fn number(x: f32) -> Value {
    serde_json::Number::from_f64(x as f64).map_or(Value::Null, Value::Number)
}

/// Little-endian bytes of `values` rounded to f32.
fn f32_bytes(values: &[f64]) -> Vec<u8> {
    let mut out = vec![0u8; 4 * values.len()];
    for (b, &v) in out.chunks_exact_mut(4).zip(values) {
        b.copy_from_slice(&(v as f32).to_le_bytes());
    }
    out
}

/// A fast 64-bit hash of `bytes` (a multiply-rotate mix of its 8-byte
/// words and their count), to find candidate equal time chunks; equality
/// is then checked byte by byte, so a collision costs only a comparison.
fn hash_words(bytes: &[u8]) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let mix = |h: u64, w: u64| (h.rotate_left(5) ^ w).wrapping_mul(K);
    let mut words = bytes.chunks_exact(8);
    let mut h = mix(0, bytes.len() as u64);
    for w in &mut words {
        h = mix(h, u64::from_le_bytes(w.try_into().expect("8 bytes")));
    }
    let mut tail = [0u8; 8];
    tail[..words.remainder().len()].copy_from_slice(words.remainder());
    mix(h, u64::from_le_bytes(tail))
}

/// New keys for one sampler, checked and encoded to f32 by
/// [`Asset::stage_sampler_keys`], their bytes already stored with the
/// asset (in memory or its scratch file); [`Asset::commit_sampler_keys`]
/// puts them into the document. Holds no key data itself.
#[derive(Debug, Clone)]
pub struct StagedKeys {
    animation: usize,
    sampler: usize,
    interpolation: Interpolation,
    /// The chunk of f32 times, its hash, key count, first and last time.
    times: usize,
    times_hash: u64,
    keys: usize,
    range: (f32, f32),
    /// The chunk of f32 values and its element count and type.
    values: usize,
    elements: usize,
    ty: &'static str,
    /// For a new channel: the node and path it animates (its sampler is
    /// made on commit).
    target: Option<(usize, TargetPath)>,
    /// The store the chunks are in (commits into another asset are refused).
    store: Arc<super::store::Chunks>,
}

impl StagedKeys {
    /// The animation whose sampler the keys are for.
    pub fn animation(&self) -> usize {
        self.animation
    }

    /// The sampler within that animation.
    pub fn sampler(&self) -> usize {
        self.sampler
    }

    /// Number of keys.
    pub fn keys(&self) -> usize {
        self.keys
    }
}

impl Asset {
    /// Appends `len` bytes of chunk `chunk` to the first buffer that
    /// holds data (a new buffer when none does) as a new buffer view
    /// starting on a 4-byte boundary; returns the view index.
    fn append_view(&mut self, chunk: usize, len: u64) -> usize {
        // The first buffer that holds data; a buffer without data of its
        // own (e.g. a compression fallback) must not gain some.
        let target = match self.buffers.iter().position(|b| b.data.is_some()) {
            Some(i) => i,
            None => {
                self.buffers.push(BufferData {
                    data: Some(Layout::whole(super::store::Base::Empty)),
                });
                self.push_root("buffers", json!({"byteLength": 0}))
            }
        };
        let data = self.buffers[target]
            .data
            .get_or_insert_with(|| Layout::whole(super::store::Base::Empty));
        let offset = data.append_chunk(chunk, len);
        let new_len = data.len;
        if let Some(b) = self
            .doc
            .pointer_mut(&format!("/buffers/{target}"))
            .and_then(Value::as_object_mut)
        {
            b.insert("byteLength".into(), json!(new_len));
        }
        self.push_root(
            "bufferViews",
            json!({"buffer": target, "byteOffset": offset, "byteLength": len}),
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

    /// Writes a new float accessor of `count` elements of `ty` over chunk
    /// `chunk`, with `min`/`max` when given.
    fn new_float_accessor(
        &mut self,
        chunk: usize,
        count: usize,
        ty: &str,
        min_max: Option<(f32, f32)>,
    ) -> usize {
        let len = self.chunks.len(chunk);
        let view = self.append_view(chunk, len);
        let mut acc = Map::new();
        acc.insert("bufferView".into(), json!(view));
        acc.insert("componentType".into(), json!(5126));
        acc.insert("count".into(), json!(count));
        acc.insert("type".into(), json!(ty));
        if let Some((lo, hi)) = min_max {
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
    /// overflows f32. The same as [`Asset::stage_sampler_keys`] followed by
    /// [`Asset::commit_sampler_keys`].
    pub fn set_sampler_keys(
        &mut self,
        animation: usize,
        sampler: usize,
        track: &Track,
    ) -> Result<(), IoError> {
        let staged = self.stage_sampler_keys(animation, sampler, track)?;
        self.commit_sampler_keys(staged)
    }

    /// The first half of [`Asset::set_sampler_keys`], callable from many
    /// threads at once (`&self`): checks `track` against the sampler (the
    /// same errors), encodes it to f32 and stores the bytes with the asset
    /// (kept in memory up to [`super::MEMORY_BUDGET_BYTES`] in all, then
    /// in a scratch file), so `track` can be dropped at once. The document
    /// does not change until [`Asset::commit_sampler_keys`]; staged keys
    /// never committed only take scratch space.
    pub fn stage_sampler_keys(
        &self,
        animation: usize,
        sampler: usize,
        track: &Track,
    ) -> Result<StagedKeys, IoError> {
        let sp = format!("animations[{animation}].samplers[{sampler}]");
        let ty = self.output_type((animation, sampler), &sp, track.width)?;
        self.stage_typed((animation, sampler), ty, track)
    }

    /// [`Asset::stage_sampler_keys`] for a new channel of `node`'s `path`
    /// in `animations[animation]`, with a sampler of its own: committing
    /// the keys appends the sampler and the channel.
    pub(crate) fn stage_new_channel(
        &self,
        animation: usize,
        (node, path): (usize, TargetPath),
        track: &Track,
    ) -> Result<StagedKeys, IoError> {
        let place = format!("animations[{animation}]");
        let exists = |key: &str, i: usize| self.root_array(key).get(i).is_some();
        if !exists("animations", animation) || !exists("nodes", node) {
            return Err(IoError::invalid(
                &self.name,
                place,
                "no such animation or node",
            ));
        }
        let ty = match (path, track.width) {
            (TargetPath::Rotation, 4) => "VEC4",
            (TargetPath::Translation | TargetPath::Scale, 3) => "VEC3",
            (p, w) => {
                let what = format!("a new {} channel of width {w}", p.as_gltf());
                return Err(IoError::invalid(&self.name, place, what));
            }
        };
        let mut staged = self.stage_typed((animation, usize::MAX), ty, track)?;
        staged.target = Some((node, path));
        Ok(staged)
    }

    /// The checks and encoding of [`Asset::stage_sampler_keys`] for keys
    /// whose output accessor is of type `ty`.
    fn stage_typed(
        &self,
        (animation, sampler): (usize, usize),
        ty: &'static str,
        track: &Track,
    ) -> Result<StagedKeys, IoError> {
        let sp = format!("animations[{animation}].samplers[{sampler}]");
        check_keys(&self.name, &sp, track)?;
        let times = &track.times;
        let n = times.len();
        // strictly increasing: the first and last are the min and max
        let range = (times[0] as f32, times[n - 1] as f32);
        let time_bytes = f32_bytes(times);
        let times_hash = hash_words(&time_bytes);
        let value_bytes = f32_bytes(&track.values);
        let stored = |bytes| {
            self.chunks.push(bytes).map_err(|source| IoError::Write {
                path: super::store::scratch_dir(),
                source,
            })
        };
        let times_chunk = stored(time_bytes)?;
        let values_chunk = stored(value_bytes)?;
        Ok(StagedKeys {
            animation,
            sampler,
            interpolation: track.interpolation,
            times: times_chunk,
            times_hash,
            keys: n,
            range,
            values: values_chunk,
            elements: track.values.len() / if ty == "SCALAR" { 1 } else { track.width },
            ty,
            target: None,
            store: self.chunks.clone(),
        })
    }

    /// The accessor type of the new output of sampler `sp` (`animation`,
    /// `sampler`): its old output's, which a track of `width` must fit.
    fn output_type(
        &self,
        (animation, sampler): (usize, usize),
        sp: &str,
        width: usize,
    ) -> Result<&'static str, IoError> {
        let file = &self.name;
        let old_out =
            self.doc
                .pointer(&format!(
                    "/animations/{animation}/samplers/{sampler}/output"
                ))
                .and_then(super::json::as_uint)
                .ok_or_else(|| IoError::invalid(file, sp, "no such sampler"))? as usize;
        let old_ty = self
            .root_array("accessors")
            .get(old_out)
            .and_then(|a| a.get("type"))
            .and_then(Value::as_str)
            .unwrap_or("");
        match (old_ty, width) {
            ("SCALAR", w) if w >= 1 => Ok("SCALAR"),
            ("VEC3", 3) => Ok("VEC3"),
            ("VEC4", 4) => Ok("VEC4"),
            (t, w) => Err(IoError::invalid(
                file,
                format!("{sp}.output"),
                format!("track of width {w} cannot replace a {t} output"),
            )),
        }
    }

    /// The second half of [`Asset::set_sampler_keys`]: new accessors and
    /// buffer views over the staged bytes, the sampler re-pointed. The
    /// input accessor is shared with an earlier one of identical f32
    /// times. Errors (changing nothing) when the keys were staged by
    /// another asset (not a clone of this one) or the sampler is gone.
    pub fn commit_sampler_keys(&mut self, mut staged: StagedKeys) -> Result<(), IoError> {
        if let Some(target) = staged.target.take() {
            staged.sampler = self.new_channel(staged.animation, target)?;
        }
        let file = self.name.clone();
        let sp = format!(
            "animations[{}].samplers[{}]",
            staged.animation, staged.sampler
        );
        if !Arc::ptr_eq(&staged.store, &self.chunks) {
            return Err(IoError::invalid(
                &file,
                &sp,
                "keys staged by another asset cannot be committed here",
            ));
        }
        let pointer = format!(
            "/animations/{}/samplers/{}",
            staged.animation, staged.sampler
        );
        if self
            .doc
            .pointer(&pointer)
            .and_then(Value::as_object)
            .is_none()
        {
            return Err(IoError::invalid(&file, &sp, "no such sampler"));
        }
        let input = self.input_accessor(&staged)?;
        let output = self.new_float_accessor(staged.values, staged.elements, staged.ty, None);
        let s = self
            .doc
            .pointer_mut(&pointer)
            .and_then(Value::as_object_mut)
            .expect("checked above");
        s.insert("input".into(), json!(input));
        s.insert("output".into(), json!(output));
        s.insert(
            "interpolation".into(),
            json!(staged.interpolation.as_gltf()),
        );
        self.edited = true;
        Ok(())
    }

    /// The input accessor of `staged`: an earlier new one of identical f32
    /// times, else a new one.
    fn input_accessor(&mut self, staged: &StagedKeys) -> Result<usize, IoError> {
        for c in self
            .new_inputs
            .iter()
            .filter(|c| c.hash == staged.times_hash)
        {
            let same = self
                .chunks
                .same(c.chunk, staged.times)
                .map_err(|source| IoError::Read {
                    file: self.name.clone(),
                    path: super::store::scratch_dir(),
                    source,
                })?;
            if same {
                return Ok(c.accessor);
            }
        }
        let i = self.new_float_accessor(staged.times, staged.keys, "SCALAR", Some(staged.range));
        self.new_inputs.push(NewInput {
            hash: staged.times_hash,
            chunk: staged.times,
            accessor: i,
        });
        Ok(i)
    }
}

/// Errors unless `track` has keys and as many values as its keys, width
/// and interpolation need, its times are finite and strictly increasing
/// once rounded to f32, and its values finite in f32 (`sp`: the sampler).
fn check_keys(file: &str, sp: &str, track: &Track) -> Result<(), IoError> {
    let per_key = if track.interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    let n = track.times.len();
    if n == 0 || track.values.len() != n * per_key * track.width {
        return Err(IoError::invalid(
            file,
            sp,
            format!(
                "new keys: {} times and {} values; {} needs keys × {} × width {}",
                n,
                track.values.len(),
                track.interpolation.as_gltf(),
                per_key,
                track.width
            ),
        ));
    }
    let times = &track.times;
    if let Some(k) = times.iter().position(|&t| !(t as f32).is_finite()) {
        return Err(IoError::invalid(
            file,
            sp,
            format!("new keys: time of key {k} is not finite in f32"),
        ));
    }
    if let Some(k) = (1..n).find(|&k| times[k] as f32 <= times[k - 1] as f32) {
        return Err(IoError::invalid(
            file,
            sp,
            format!(
                "new keys: times at keys {} and {k} are not increasing once rounded to f32",
                k - 1
            ),
        ));
    }
    if let Some(k) = track.values.iter().position(|&v| !(v as f32).is_finite()) {
        return Err(IoError::invalid(
            file,
            sp,
            format!(
                "new keys: value {k} (key {}) is not finite in f32",
                k / (per_key * track.width)
            ),
        ));
    }
    Ok(())
}

impl Asset {
    /// Appends an empty sampler to `animations[animation]` and a channel
    /// driving `node`'s `path` with it; returns the sampler's index.
    fn new_channel(
        &mut self,
        animation: usize,
        (node, path): (usize, TargetPath),
    ) -> Result<usize, IoError> {
        let place = format!("animations[{animation}]");
        let Some(anim) = self
            .doc
            .pointer_mut(&format!("/animations/{animation}"))
            .and_then(Value::as_object_mut)
        else {
            return Err(IoError::invalid(&self.name, place, "no such animation"));
        };
        let lists = ["samplers", "channels"];
        if lists
            .iter()
            .any(|k| anim.get(*k).is_some_and(|v| !v.is_array()))
        {
            let what = "samplers or channels is not an array";
            return Err(IoError::invalid(&self.name, place, what));
        }
        let mut push = |key: &str, v: Value| -> usize {
            let list = anim.entry(key).or_insert_with(|| json!([]));
            let list = list.as_array_mut().expect("checked above");
            list.push(v);
            list.len() - 1
        };
        let sampler = push("samplers", json!({}));
        let target = json!({"node": node, "path": path.as_gltf()});
        push("channels", json!({"sampler": sampler, "target": target}));
        Ok(sampler)
    }
}
