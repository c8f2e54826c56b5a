//! Removing accessors, buffer views and buffers nothing refers to, and
//! compacting the binary so no dead bytes remain.

use super::json::{as_index, as_uint};
use super::refs::{extension_names, visit_refs, RefKind, KNOWN_EXTENSIONS};
use super::store::Piece;
use super::{Asset, BufferData};
use serde_json::{json, Value};

/// What [`Asset::prune_unused`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PruneReport {
    /// Accessors removed.
    pub accessors: usize,
    /// Buffer views removed.
    pub buffer_views: usize,
    /// Buffers removed (left with no view).
    pub buffers: usize,
    /// Bytes the buffers lost.
    pub bytes: usize,
    /// Why nothing was pruned, when nothing was: the extensions the asset
    /// uses that might refer to data in ways this crate cannot see.
    pub skipped_for: Vec<String>,
}

/// Keeps the entries of the top-level array `key` whose `keep` flag is
/// set; returns the old → new index map.
fn retain_root(doc: &mut Value, key: &str, keep: &[bool]) -> Vec<Option<usize>> {
    let mut map = Vec::with_capacity(keep.len());
    let mut next = 0;
    for &k in keep {
        map.push(k.then(|| {
            next += 1;
            next - 1
        }));
    }
    if let Some(arr) = doc.get_mut(key).and_then(Value::as_array_mut) {
        let mut i = 0;
        arr.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    map
}

fn renumber(doc: &mut Value, kind: RefKind, map: &[Option<usize>]) {
    visit_refs(doc, &mut |k, v, _| {
        if k == kind {
            if let Some(Some(new)) = as_index(v).and_then(|i| map.get(i)) {
                *v = json!(*new);
            }
        }
    });
}

fn used(doc: &mut Value, kind: RefKind, len: usize) -> Vec<bool> {
    let mut keep = vec![false; len];
    visit_refs(doc, &mut |k, v, _| {
        if k == kind {
            if let Some(slot) = as_index(v).and_then(|i| keep.get_mut(i)) {
                *slot = true;
            }
        }
    });
    keep
}

impl Asset {
    /// Removes every accessor, then every buffer view, then every buffer
    /// that nothing refers to any more, renumbers all references (meshes,
    /// skins, animations, sparse, images, KHR_draco_mesh_compression,
    /// EXT_mesh_gpu_instancing) and rebuilds each buffer from its live
    /// views (4-byte aligned), so no dead bytes remain. No byte is copied:
    /// the compacted buffers are layouts over the same source bytes, which
    /// [`Asset::save`] streams.
    ///
    /// Does nothing when the asset uses an extension outside
    /// `KNOWN_EXTENSIONS` whose contents hold a whole number that could be
    /// an index of an accessor, buffer view or buffer (0 ≤ n < count): such
    /// an extension might refer to data, and losing data is worse than
    /// keeping dead bytes. An unknown extension holding no such number
    /// cannot refer to any of them, and does not stop pruning. Meant to be called
    /// after [`Asset::set_sampler_keys`].
    pub fn prune_unused(&mut self) -> PruneReport {
        let unknown = self.unknown_extensions();
        if !unknown.is_empty() {
            return PruneReport {
                skipped_for: unknown,
                ..PruneReport::default()
            };
        }
        let before: u64 = self.buffers.iter().filter_map(|b| b.len()).sum();
        let accessors = self.prune_accessors();
        let n = self.root_array("bufferViews").len();
        let buffer_views = self.prune((RefKind::BufferView, "bufferViews"), n, &[]).0;
        self.compact_buffers();
        let buffers = self.prune_buffers();
        for key in ["accessors", "bufferViews", "buffers"] {
            let empty = self
                .doc
                .get(key)
                .and_then(Value::as_array)
                .is_some_and(|a| a.is_empty());
            if empty {
                if let Some(root) = self.doc.as_object_mut() {
                    root.remove(key);
                }
            }
        }
        let after: u64 = self.buffers.iter().filter_map(|b| b.len()).sum();
        PruneReport {
            accessors,
            buffer_views,
            buffers,
            bytes: before.saturating_sub(after) as usize,
            skipped_for: Vec::new(),
        }
    }

    /// The extensions outside `KNOWN_EXTENSIONS` that hold a number that
    /// could be an index of an accessor, buffer view or buffer.
    fn unknown_extensions(&self) -> Vec<String> {
        let limit = ["accessors", "bufferViews", "buffers"]
            .iter()
            .map(|k| self.root_array(k).len())
            .max()
            .unwrap_or(0);
        extension_names(&self.doc)
            .into_iter()
            .filter(|n| !KNOWN_EXTENSIONS.contains(&n.as_str()))
            .filter(|n| could_refer(&self.doc, n, limit))
            .collect()
    }

    /// Removes the entries of the top-level array `key` (of `n`) that no
    /// reference of `kind` names (those `kept` flags are kept too) and
    /// renumbers the references; how many went, and the old → new map.
    fn prune(
        &mut self,
        (kind, key): (RefKind, &str),
        n: usize,
        kept: &[bool],
    ) -> (usize, Vec<Option<usize>>) {
        let mut keep = used(&mut self.doc, kind, n);
        for (k, &also) in keep.iter_mut().zip(kept) {
            *k |= also;
        }
        let gone = keep.iter().filter(|k| !**k).count();
        let map = retain_root(&mut self.doc, key, &keep);
        renumber(&mut self.doc, kind, &map);
        (gone, map)
    }

    /// Removes the accessors nothing refers to (and the new keys of those
    /// among them); how many went.
    fn prune_accessors(&mut self) -> usize {
        let n = self.root_array("accessors").len();
        let (gone, map) = self.prune((RefKind::Accessor, "accessors"), n, &[]);
        for c in self.new_inputs.iter_mut() {
            c.accessor = map.get(c.accessor).copied().flatten().unwrap_or(usize::MAX);
        }
        self.new_inputs.retain(|c| c.accessor != usize::MAX);
        gone
    }

    /// Removes the buffers nothing refers to (those without data of their
    /// own are kept: they cost nothing) and sets each one's byteLength;
    /// how many went.
    fn prune_buffers(&mut self) -> usize {
        let dataless: Vec<bool> = self.buffers.iter().map(|b| b.data.is_none()).collect();
        let n = self.buffers.len();
        let (gone, map) = self.prune((RefKind::Buffer, "buffers"), n, &dataless);
        let mut i = 0;
        self.buffers.retain(|_| {
            i += 1;
            map[i - 1].is_some()
        });
        for (i, b) in self.buffers.iter().enumerate() {
            if let (Some(len), Some(obj)) = (
                b.len(),
                self.doc
                    .pointer_mut(&format!("/buffers/{i}"))
                    .and_then(Value::as_object_mut),
            ) {
                obj.insert("byteLength".into(), json!(len));
            }
        }
        gone
    }

    /// Rebuilds each buffer with data as the concatenation of its live
    /// views, each starting on a 4-byte boundary (the largest component
    /// size, so accessor alignment is kept). Only the layout is rebuilt:
    /// the new pieces point at the same source bytes.
    fn compact_buffers(&mut self) {
        let mut fresh: Vec<Option<(Vec<Piece>, u64)>> = self
            .buffers
            .iter()
            .map(|b| b.data.as_ref().map(|_| (Vec::new(), 0)))
            .collect();
        if let Some(views) = self
            .doc
            .get_mut("bufferViews")
            .and_then(Value::as_array_mut)
        {
            for view in views.iter_mut() {
                let Some(obj) = view.as_object_mut() else {
                    continue;
                };
                keep_range(obj, &self.buffers, &mut fresh);
                // the compressed bytes of an EXT_meshopt_compression view
                // (its own range then lies in a fallback buffer, usually
                // without data)
                let compressed = obj
                    .get_mut("extensions")
                    .and_then(|e| e.get_mut("EXT_meshopt_compression"))
                    .and_then(Value::as_object_mut);
                if let Some(ext) = compressed {
                    keep_range(ext, &self.buffers, &mut fresh);
                }
            }
        }
        for (b, data) in self.buffers.iter_mut().zip(fresh) {
            if let (Some(layout), Some((pieces, len))) = (b.data.as_mut(), data) {
                layout.pieces = pieces;
                layout.len = len;
                layout.drop_unused_base();
            }
        }
    }
}

/// Appends the range a view object `obj` (or its meshopt extension)
/// names to the `fresh` layout of its buffer, 4-byte aligned, and moves
/// its `byteOffset` there; a range outside its buffer's data is left.
fn keep_range(
    obj: &mut serde_json::Map<String, Value>,
    buffers: &[BufferData],
    fresh: &mut [Option<(Vec<Piece>, u64)>],
) {
    let b = obj.get("buffer").and_then(as_uint).unwrap_or(u64::MAX) as usize;
    let (Some(Some(src)), Some(Some((pieces, len)))) =
        (buffers.get(b).map(|x| x.data.as_ref()), fresh.get_mut(b))
    else {
        return;
    };
    let off = obj.get("byteOffset").and_then(as_uint).unwrap_or(0);
    let n = obj.get("byteLength").and_then(as_uint).unwrap_or(0);
    if off.checked_add(n).is_none_or(|end| end > src.len) {
        return;
    }
    let new_off = len.div_ceil(4) * 4;
    pieces.extend(src.slice(off, n, new_off));
    *len = new_off + n;
    if new_off == 0 {
        obj.remove("byteOffset");
    } else {
        obj.insert("byteOffset".into(), json!(new_off));
    }
}

/// True when some `extensions.<name>` object anywhere in `doc` holds a
/// whole number in `0..limit` (a possible index), outside `extras`.
fn could_refer(doc: &Value, name: &str, limit: usize) -> bool {
    fn has_index(v: &Value, limit: usize) -> bool {
        match v {
            Value::Number(n) => n
                .as_f64()
                .is_some_and(|x| x >= 0.0 && x.fract() == 0.0 && x < limit as f64),
            Value::Array(a) => a.iter().any(|v| has_index(v, limit)),
            Value::Object(m) => m.values().any(|v| has_index(v, limit)),
            _ => false,
        }
    }
    fn walk(v: &Value, name: &str, limit: usize) -> bool {
        match v {
            Value::Object(m) => m.iter().any(|(k, v)| match k.as_str() {
                "extras" => false,
                "extensions" => {
                    v.get(name).is_some_and(|e| has_index(e, limit)) || walk(v, name, limit)
                }
                _ => walk(v, name, limit),
            }),
            Value::Array(a) => a.iter().any(|v| walk(v, name, limit)),
            _ => false,
        }
    }
    walk(doc, name, limit)
}
