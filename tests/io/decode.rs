//! Accessor decoding against closed forms (every component type,
//! normalized integers per glTF 2.0 §3.11 / KHR_mesh_quantization, matrix
//! column padding, byteStride, sparse), and malformed input: errors that
//! name the place, never a panic or an allocation on a declared size.

use crate::common;

use base64::Engine as _;
use common::fixture;
use gltf_pace::gltf_io::{Asset, IoError};
use gltf_pace::track::TargetPath;
use proptest::prelude::*;
use serde_json::{json, Value};

/// An in-memory asset: `doc` plus one data-URI buffer holding `bin`.
fn asset(mut doc: Value, bin: &[u8]) -> Result<Asset, IoError> {
    doc["asset"] = json!({"version": "2.0"});
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bin)
    );
    doc["buffers"] = json!([{"uri": uri, "byteLength": bin.len()}]);
    Asset::from_slice(&serde_json::to_vec(&doc).expect("json"), None, "mem.gltf")
}

fn one_accessor(ct: u32, ty: &str, count: usize, normalized: bool, bin: &[u8]) -> Vec<f64> {
    let doc = json!({
        "bufferViews": [{"buffer": 0, "byteLength": bin.len()}],
        "accessors": [{"bufferView": 0, "componentType": ct, "count": count, "type": ty, "normalized": normalized}],
    });
    asset(doc, bin)
        .expect("load")
        .accessor_values(0, "test")
        .expect("decode")
}

#[test]
fn every_component_type_decodes_to_its_closed_form() {
    let i8s: Vec<u8> = [-128i8, -127, -1, 0, 1, 127]
        .iter()
        .map(|&v| v as u8)
        .collect();
    assert_eq!(
        one_accessor(5120, "SCALAR", 6, false, &i8s),
        [-128.0, -127.0, -1.0, 0.0, 1.0, 127.0]
    );
    assert_eq!(
        one_accessor(5120, "SCALAR", 6, true, &i8s),
        [-1.0, -1.0, -1.0 / 127.0, 0.0, 1.0 / 127.0, 1.0],
        "max(c/127, -1)"
    );
    let u8s = [0u8, 1, 128, 255];
    assert_eq!(
        one_accessor(5121, "SCALAR", 4, false, &u8s),
        [0.0, 1.0, 128.0, 255.0]
    );
    assert_eq!(
        one_accessor(5121, "SCALAR", 4, true, &u8s),
        [0.0, 1.0 / 255.0, 128.0 / 255.0, 1.0]
    );
    let i16s: Vec<u8> = [-32768i16, -32767, -2, 0, 32767, 5]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    assert_eq!(
        one_accessor(5122, "VEC2", 3, false, &i16s),
        [-32768.0, -32767.0, -2.0, 0.0, 32767.0, 5.0]
    );
    assert_eq!(
        one_accessor(5122, "VEC2", 3, true, &i16s),
        [-1.0, -1.0, -2.0 / 32767.0, 0.0, 1.0, 5.0 / 32767.0],
        "max(c/32767, -1)"
    );
    let u16s: Vec<u8> = [0u16, 65535, 300, 7]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    assert_eq!(
        one_accessor(5123, "VEC4", 1, true, &u16s),
        [0.0, 1.0, 300.0 / 65535.0, 7.0 / 65535.0]
    );
    let u32s: Vec<u8> = [0u32, u32::MAX, 12345]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    assert_eq!(
        one_accessor(5125, "VEC3", 1, false, &u32s),
        [0.0, u32::MAX as f64, 12345.0]
    );
    let f32s: Vec<u8> = [0.1f32, -2.5, 1e-30]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    assert_eq!(
        one_accessor(5126, "VEC3", 1, false, &f32s),
        [0.1f32 as f64, -2.5, 1e-30f32 as f64]
    );
}

#[test]
fn matrix_columns_are_padded_to_four_bytes() {
    // MAT2 of u8: each 2-byte column padded to 4 bytes.
    let bin = [1u8, 2, 0xEE, 0xEE, 3, 4, 0xEE, 0xEE];
    assert_eq!(
        one_accessor(5121, "MAT2", 1, false, &bin),
        [1.0, 2.0, 3.0, 4.0]
    );
    // MAT3 of i16: each 6-byte column padded to 8 bytes.
    let mut bin = Vec::new();
    for col in 0..3i16 {
        for row in 0..3i16 {
            bin.extend_from_slice(&(10 * col + row).to_le_bytes());
        }
        bin.extend_from_slice(&[0xEE, 0xEE]);
    }
    assert_eq!(
        one_accessor(5122, "MAT3", 1, false, &bin),
        [0.0, 1.0, 2.0, 10.0, 11.0, 12.0, 20.0, 21.0, 22.0]
    );
}

#[test]
fn fixture_stride_sparse_and_normalized_rotation() {
    let a = Asset::load(&fixture("embedded.gltf")).expect("load");
    // NORMAL shares an interleaved view (byteStride 24) at byteOffset 12.
    assert_eq!(
        a.accessor_values(1, "n").expect("normal"),
        [0.0, 0.0, 1.0].repeat(3)
    );
    assert_eq!(
        a.accessor_values(0, "p").expect("position"),
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    );
    let ch = a.channels().expect("channels");
    // Sparse translation: keys 2 and 3 replaced in the base line.
    assert_eq!(
        ch[1].track.values,
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 4.0, 0.0, 0.0]
    );
    // Rotation from normalized shorts: within one quantization step of the
    // generator's quaternions (rotation 0.4·i about y).
    for i in 0..5 {
        let half = 0.2 * i as f64;
        let q = [0.0, half.sin(), 0.0, half.cos()];
        for (k, want) in q.iter().enumerate() {
            let got = ch[0].track.values[4 * i + k];
            assert!(
                (got - want).abs() <= 0.5 / 32767.0 + 1e-15,
                "key {i} comp {k}: {got} vs {want}"
            );
        }
    }
}

fn anim_doc(input: Value, output: Value, interp: &str, path: &str) -> Value {
    json!({
        "nodes": [{"name": "n"}],
        "bufferViews": [{"buffer": 0, "byteLength": 64}],
        "accessors": [input, output],
        "animations": [{"samplers": [{"input": 0, "output": 1, "interpolation": interp}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": path}}]}],
    })
}

fn times_bin(times: &[f32], rest: usize) -> Vec<u8> {
    let mut b: Vec<u8> = times.iter().flat_map(|t| t.to_le_bytes()).collect();
    b.resize(64.max(b.len() + rest), 0);
    b
}

fn channel_error(doc: Value, bin: &[u8]) -> String {
    match asset(doc, bin) {
        Err(e) => e.to_string(),
        Ok(a) => a.channels().expect_err("should fail").to_string(),
    }
}

fn scalar(count: u64) -> Value {
    json!({"bufferView": 0, "componentType": 5126, "count": count, "type": "SCALAR"})
}

fn vec3(count: u64, offset: u64) -> Value {
    json!({"bufferView": 0, "byteOffset": offset, "componentType": 5126, "count": count, "type": "VEC3"})
}

#[test]
fn malformed_channels_name_the_place() {
    let bin = times_bin(&[0.0, 1.0], 0);
    let e = channel_error(
        anim_doc(scalar(2), vec3(0, 8), "LINEAR", "translation"),
        &bin,
    );
    assert!(
        e.contains("animations[0].samplers[0].output: accessor 1 has 0 elements"),
        "{e}"
    );
    let e = channel_error(
        anim_doc(scalar(2), vec3(1, 8), "LINEAR", "translation"),
        &bin,
    );
    assert!(
        e.contains("animations[0].samplers[0].output") && e.contains("needs 2"),
        "{e}"
    );
    let e = channel_error(
        anim_doc(scalar(2), vec3(2, 8), "CUBICSPLINE", "translation"),
        &bin,
    );
    assert!(e.contains("needs 6"), "{e}");
    let e = channel_error(anim_doc(scalar(2), vec3(2, 8), "LINEAR", "rotation"), &bin);
    assert!(e.contains("needs VEC4"), "{e}");
    // a time repeated once is a jump; going back, or three keys at one
    // time, is not
    let bin2 = times_bin(&[1.0, 1.0], 0);
    let a = asset(
        anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation"),
        &bin2,
    );
    assert_eq!(
        a.expect("loads").channels().expect("a jump")[0]
            .track
            .jumps(),
        [1]
    );
    for times in [&[1.0, 0.5, 2.0][..], &[1.0, 1.0, 1.0]] {
        let bin2 = times_bin(times, 0);
        let e = channel_error(
            anim_doc(scalar(3), vec3(3, 12), "LINEAR", "translation"),
            &bin2,
        );
        assert!(
            e.contains("samplers[0].input") && e.contains("must increase"),
            "{e}"
        );
    }
    let bin3 = times_bin(&[0.0, f32::NAN], 0);
    let e = channel_error(
        anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation"),
        &bin3,
    );
    assert!(e.contains("not a finite number"), "{e}");
    let e = channel_error(
        anim_doc(scalar(2), vec3(2, 8), "SMOOTH", "translation"),
        &bin,
    );
    assert!(e.contains("samplers[0].interpolation"), "{e}");
    let mut d = anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation");
    d["animations"][0]["channels"][0]["target"]["node"] = json!(7);
    let e = channel_error(d, &bin);
    assert!(
        e.contains("channels[0].target.node") && e.contains("node 7 does not exist"),
        "{e}"
    );
    let mut d = anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation");
    d["animations"][0]["channels"][0]["sampler"] = json!(3);
    assert!(channel_error(d, &bin).contains("channels[0].sampler"));
    let e = channel_error(
        anim_doc(scalar(2), vec3(2, 60), "LINEAR", "translation"),
        &bin,
    );
    assert!(e.contains("do not fit buffer view 0"), "{e}");
    let mut d = anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation");
    d["accessors"][1]["componentType"] = json!(5130);
    assert!(channel_error(d, &bin).contains("componentType"));
    let mut d = anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation");
    d["accessors"][0]["bufferView"] = json!(4);
    let e = channel_error(d, &bin);
    assert!(
        e.contains("accessors[0].bufferView") && e.contains("bufferView 4 does not exist"),
        "{e}"
    );
    let mut d = anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation");
    d["bufferViews"][0]["byteOffset"] = json!(32);
    assert!(channel_error(d, &bin).contains("bufferViews[0]"));
}

#[test]
fn huge_declared_counts_fail_fast_without_allocating() {
    let bin = times_bin(&[0.0, 1.0], 0);
    for count in [u32::MAX as u64, 1 << 40, u64::MAX / 2] {
        let e = channel_error(
            anim_doc(scalar(count), vec3(2, 8), "LINEAR", "translation"),
            &bin,
        );
        assert!(e.contains("samplers[0].input"), "{e}");
        // Without a buffer view, nothing bounds the count but our limit.
        let mut d = anim_doc(scalar(2), vec3(count, 8), "LINEAR", "translation");
        d["accessors"][1]
            .as_object_mut()
            .expect("obj")
            .remove("bufferView");
        let e = channel_error(d, &bin);
        assert!(
            e.contains("exceed the limit") || e.contains("overflows"),
            "{e}"
        );
    }
    // A buffer declaring a huge byteLength for a small data URI.
    let doc = json!({"asset": {"version": "2.0"}, "buffers": [{"uri": "data:application/octet-stream;base64,AAAA", "byteLength": 1u64 << 50}]});
    let e = Asset::from_slice(&serde_json::to_vec(&doc).expect("json"), None, "m")
        .expect_err("short")
        .to_string();
    assert!(e.contains("buffers[0].uri"), "{e}");
}

#[test]
fn pointer_and_unknown_paths_do_not_break_the_others() {
    let bin = times_bin(&[0.0, 1.0], 0);
    let mut d = anim_doc(scalar(2), vec3(2, 8), "LINEAR", "translation");
    d["animations"][0]["channels"] = json!([
        {"sampler": 0, "target": {"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": "/nodes/0/translation"}}}},
        {"sampler": 0, "target": {"node": 0, "path": "translation"}},
        {"sampler": 1, "target": {"node": 0, "path": "fancy"}},
    ]);
    d["animations"][0]["samplers"] = json!([
        {"input": 0, "output": 1},
        {"input": 1, "output": 0}
    ]);
    let a = asset(d, &bin).expect("load");
    let (ch, warnings) = a.channels_with_warnings().expect("channels");
    assert_eq!(ch.len(), 2);
    // a pointer to a node's translation is a translation of that node
    assert_eq!(
        (ch[0].info.path.as_str(), ch[0].info.target, ch[0].info.node),
        ("pointer", Some(TargetPath::Translation), Some(0))
    );
    assert_eq!(ch[0].info.pointer.as_deref(), Some("/nodes/0/translation"));
    assert_eq!(ch[0].track.width, 3);
    assert_eq!(ch[1].info.path, "translation");
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].contains("animations[0].channels[2]") && warnings[0].contains("fancy"),
        "{warnings:?}"
    );
}

#[test]
fn weights_width_is_the_morph_target_count() {
    let bin = times_bin(&[0.0, 1.0], 0);
    let mut out = scalar(4);
    out["byteOffset"] = json!(8);
    let a = asset(anim_doc(scalar(2), out, "LINEAR", "weights"), &bin).expect("load");
    let ch = a.channels().expect("channels");
    assert_eq!(ch[0].track.width, 2);
    let mut out = scalar(3);
    out["byteOffset"] = json!(8);
    assert!(
        channel_error(anim_doc(scalar(2), out, "LINEAR", "weights"), &bin)
            .contains("not a multiple")
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Arbitrary bytes, and every truncation or byte flip of the GLB
    /// fixture, load to Ok or Err without a panic, and channels of any
    /// loaded asset decode without a panic.
    #[test]
    fn no_input_panics(
        junk in prop::collection::vec(any::<u8>(), 0..256),
        cut in 0usize..2000,
        flips in prop::collection::vec((0usize..2000, any::<u8>()), 0..4),
    ) {
        let _ = Asset::from_slice(&junk, None, "junk");
        let glb = std::fs::read(fixture("cubic_path.glb")).expect("fixture");
        let mut b = glb[..cut.min(glb.len())].to_vec();
        let _ = Asset::from_slice(&b, None, "cut").map(|a| a.channels().map(|_| ()));
        b = glb.clone();
        for (at, v) in flips {
            let n = b.len();
            b[at % n] = v;
        }
        if let Ok(a) = Asset::from_slice(&b, None, "flipped") {
            let _ = a.channels();
        }
    }

    /// Random numbers put into the fixture's index and count fields load
    /// or fail cleanly.
    #[test]
    fn random_indices_and_counts_fail_cleanly(
        field in 0usize..6,
        value in prop_oneof![0u64..20, Just(u32::MAX as u64), Just(u64::MAX), any::<u64>()],
    ) {
        let text = std::fs::read_to_string(fixture("embedded.gltf")).expect("fixture");
        let mut doc: Value = serde_json::from_str(&text).expect("json");
        let ptr = ["/accessors/0/count", "/accessors/2/bufferView", "/accessors/4/sparse/count",
                   "/bufferViews/0/byteLength", "/animations/0/channels/0/sampler", "/accessors/3/byteOffset"][field];
        let (parent, key) = ptr.rsplit_once('/').expect("pointer");
        doc.pointer_mut(parent).and_then(Value::as_object_mut).expect("parent").insert(key.into(), json!(value));
        if let Ok(a) = Asset::from_slice(&serde_json::to_vec(&doc).expect("json"), None, "r") {
            let _ = a.channels();
            for i in 0..6 {
                let _ = a.accessor_values(i, "p");
            }
        }
    }
}
