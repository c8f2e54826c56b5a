//! Every place a glTF 2.0 document refers to an accessor, buffer view or
//! buffer by index, in the core specification and in the extensions this
//! crate knows. Used to check references on load and to renumber them
//! when pruning.

use serde_json::Value;

/// What an index refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefKind {
    /// An entry of `accessors`.
    Accessor,
    /// An entry of `bufferViews`.
    BufferView,
    /// An entry of `buffers`.
    Buffer,
}

/// Extensions known to hold no accessor, buffer view or buffer index other
/// than those [`visit_refs`] visits. An asset using any other extension is
/// never pruned (its data might be referenced in ways we cannot see).
pub const KNOWN_EXTENSIONS: &[&str] = &[
    "EXT_meshopt_compression",
    "KHR_animation_pointer",
    "KHR_draco_mesh_compression",
    "KHR_lights_punctual",
    "KHR_materials_anisotropy",
    "KHR_materials_clearcoat",
    "KHR_materials_diffuse_transmission",
    "KHR_materials_dispersion",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_iridescence",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_variants",
    "KHR_materials_volume",
    "KHR_mesh_quantization",
    "KHR_texture_basisu",
    "KHR_texture_transform",
    "KHR_xmp_json_ld",
    "EXT_mesh_gpu_instancing",
    "EXT_texture_avif",
    "EXT_texture_webp",
    "MSFT_texture_dds",
];

fn each(v: Option<&mut Value>) -> impl Iterator<Item = (usize, &mut Value)> {
    v.and_then(Value::as_array_mut)
        .into_iter()
        .flat_map(|a| a.iter_mut().enumerate())
}

fn member<'a>(v: &'a mut Value, key: &str) -> Option<&'a mut Value> {
    v.as_object_mut()?.get_mut(key)
}

fn ext<'a>(v: &'a mut Value, name: &str) -> Option<&'a mut Value> {
    member(v, "extensions").and_then(|e| member(e, name))
}

fn map_values(v: Option<&mut Value>) -> impl Iterator<Item = (String, &mut Value)> {
    v.and_then(Value::as_object_mut)
        .into_iter()
        .flat_map(|m| m.iter_mut().map(|(k, v)| (k.clone(), v)))
}

/// What [`visit_refs`] calls for each reference: its kind, the index
/// value, and its place.
type Visit<'a> = dyn FnMut(RefKind, &mut Value, &str) + 'a;

/// The references of mesh primitives: attributes, indices, morph targets,
/// and a Draco-compressed primitive's buffer view.
fn mesh_refs(meshes: Option<&mut Value>, f: &mut Visit<'_>) {
    use RefKind::*;
    for (m, mesh) in each(meshes) {
        for (p, prim) in each(member(mesh, "primitives")) {
            let place = format!("meshes[{m}].primitives[{p}]");
            for (k, v) in map_values(member(prim, "attributes")) {
                f(Accessor, v, &format!("{place}.attributes.{k}"));
            }
            if let Some(v) = member(prim, "indices") {
                f(Accessor, v, &format!("{place}.indices"));
            }
            for (t, target) in each(member(prim, "targets")) {
                for (k, v) in map_values(Some(target)) {
                    f(Accessor, v, &format!("{place}.targets[{t}].{k}"));
                }
            }
            if let Some(v) =
                ext(prim, "KHR_draco_mesh_compression").and_then(|d| member(d, "bufferView"))
            {
                f(
                    BufferView,
                    v,
                    &format!("{place}.extensions.KHR_draco_mesh_compression.bufferView"),
                );
            }
        }
    }
}

/// The references of the accessors (their buffer views, sparse ones
/// included), images and buffer views (their buffers, a meshopt view's
/// compressed one included).
fn data_refs(root: &mut serde_json::Map<String, Value>, f: &mut Visit<'_>) {
    use RefKind::*;
    for (a, acc) in each(root.get_mut("accessors")) {
        if let Some(v) = member(acc, "bufferView") {
            f(BufferView, v, &format!("accessors[{a}].bufferView"));
        }
        if let Some(sparse) = member(acc, "sparse") {
            for key in ["indices", "values"] {
                if let Some(v) = member(sparse, key).and_then(|o| member(o, "bufferView")) {
                    f(
                        BufferView,
                        v,
                        &format!("accessors[{a}].sparse.{key}.bufferView"),
                    );
                }
            }
        }
    }
    for (i, image) in each(root.get_mut("images")) {
        if let Some(v) = member(image, "bufferView") {
            f(BufferView, v, &format!("images[{i}].bufferView"));
        }
    }
    for (b, view) in each(root.get_mut("bufferViews")) {
        if let Some(v) = member(view, "buffer") {
            f(Buffer, v, &format!("bufferViews[{b}].buffer"));
        }
        if let Some(v) = ext(view, "EXT_meshopt_compression").and_then(|e| member(e, "buffer")) {
            f(
                Buffer,
                v,
                &format!("bufferViews[{b}].extensions.EXT_meshopt_compression.buffer"),
            );
        }
    }
}

/// Calls `f(kind, value, place)` for every index reference in `doc`:
/// meshes, instanced nodes, skins, animation samplers, then accessors,
/// images and buffer views.
pub fn visit_refs(doc: &mut Value, f: &mut Visit<'_>) {
    use RefKind::*;
    let Some(root) = doc.as_object_mut() else {
        return;
    };
    mesh_refs(root.get_mut("meshes"), f);
    for (n, node) in each(root.get_mut("nodes")) {
        let inst = ext(node, "EXT_mesh_gpu_instancing").and_then(|d| member(d, "attributes"));
        for (k, v) in map_values(inst) {
            f(
                Accessor,
                v,
                &format!("nodes[{n}].extensions.EXT_mesh_gpu_instancing.attributes.{k}"),
            );
        }
    }
    for (s, skin) in each(root.get_mut("skins")) {
        if let Some(v) = member(skin, "inverseBindMatrices") {
            f(Accessor, v, &format!("skins[{s}].inverseBindMatrices"));
        }
    }
    for (a, anim) in each(root.get_mut("animations")) {
        for (s, sampler) in each(member(anim, "samplers")) {
            for key in ["input", "output"] {
                if let Some(v) = member(sampler, key) {
                    f(Accessor, v, &format!("animations[{a}].samplers[{s}].{key}"));
                }
            }
        }
    }
    data_refs(root, f);
}

/// Names of every extension the document uses: `extensionsUsed` and the
/// keys of every `extensions` object anywhere in the tree.
pub fn extension_names(doc: &Value) -> Vec<String> {
    fn walk(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                for (k, v) in m {
                    if k == "extensions" {
                        if let Some(e) = v.as_object() {
                            out.extend(e.keys().cloned());
                        }
                    }
                    if k == "extras" {
                        continue;
                    }
                    walk(v, out);
                }
            }
            Value::Array(a) => a.iter().for_each(|v| walk(v, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(doc, &mut out);
    if let Some(used) = doc.get("extensionsUsed").and_then(Value::as_array) {
        out.extend(used.iter().filter_map(Value::as_str).map(String::from));
    }
    out.sort();
    out.dedup();
    out
}
