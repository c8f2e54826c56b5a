//! `EXT_meshopt_compression` input, as gltfpack writes it: the fixtures
//! are packed at test time by the native gltfpack (0.18, Debian package
//! `gltfpack`) with and without compression at the same settings, and the
//! compressed file must decode to exactly the tracks of the uncompressed
//! one (gltfpack resamples and quantizes animations itself, so the
//! comparison is between its two outputs, not with the fixture).
//!
//! What gltfpack 0.18 writes for the animation data (checked below):
//! `-c` mode ATTRIBUTES with filter NONE for times, translations and
//! rotations alike; `-cc` filter NONE for times, EXPONENTIAL for float
//! translations and QUATERNION for the 16-bit rotations. Filtered data is
//! encoded lossily, so a `-cc` file is checked against the same file
//! decompressed by an independent decoder (meshoptimizer's own
//! JavaScript/WebAssembly decoder shipped with three.js, run by node)
//! rather than against gltfpack's uncompressed output: equal to the bit,
//! except that QUATERNION results may differ by one unit of their i16
//! (Appendix B specifies filter results to one unit in the last place).
//!
//! Without gltfpack the tests are skipped with a message, except under
//! `CI=true`, where they fail.

use crate::common;

use common::{assert_valid, bin, crate_root, fixture};
use gltf_pace::gltf_io::{Asset, Channel};
use serde_json::Value;
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The gltfpack executable on PATH, or `None` (after saying so) when it is
/// missing outside CI; under `CI=true` a missing gltfpack fails the test.
fn gltfpack() -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("gltfpack"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        assert_ne!(
            std::env::var("CI").as_deref(),
            Ok("true"),
            "gltfpack not found (Debian package gltfpack); CI must have it"
        );
        // straight to stderr, not eprintln!, which the test harness
        // captures and shows only for failing tests; once per run
        static SAID: std::sync::Once = std::sync::Once::new();
        SAID.call_once(|| {
            let _ = writeln!(
                std::io::stderr(),
                "skipped: gltfpack not found (Debian package gltfpack)"
            );
        });
    }
    found
}

/// Runs `gltfpack -i input -o output flags...`, failing on error.
fn pack(gltfpack: &Path, input: &Path, output: &Path, flags: &[&str]) {
    let out = Command::new(gltfpack)
        .arg("-i")
        .arg(input)
        .arg("-o")
        .arg(output)
        .args(flags)
        .output()
        .expect("cannot run gltfpack");
    assert!(
        out.status.success(),
        "gltfpack {flags:?} {}: {}",
        input.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn load(path: &Path) -> Asset {
    Asset::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn channels(path: &Path) -> Vec<Channel> {
    load(path)
        .channels()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// (mode, filter) of the `EXT_meshopt_compression` view of every accessor
/// an animation sampler reads; fails when one of them is not compressed.
fn animation_codecs(doc: &Value) -> BTreeSet<(String, String)> {
    let mut out = BTreeSet::new();
    for anim in doc["animations"].as_array().expect("animations") {
        for s in anim["samplers"].as_array().expect("samplers") {
            for key in ["input", "output"] {
                let a = s[key].as_u64().expect("accessor") as usize;
                let v = doc["accessors"][a]["bufferView"]
                    .as_u64()
                    .expect("bufferView") as usize;
                let ext = &doc["bufferViews"][v]["extensions"]["EXT_meshopt_compression"];
                assert!(
                    ext.is_object(),
                    "accessor {a} (sampler {key}) is in uncompressed view {v}"
                );
                let filter = ext["filter"].as_str().unwrap_or("NONE");
                out.insert((
                    ext["mode"].as_str().expect("mode").to_string(),
                    filter.to_string(),
                ));
            }
        }
    }
    out
}

/// The filter of the compressed view holding channel `c`'s output.
fn output_filter<'a>(doc: &'a Value, c: &Channel) -> &'a str {
    let v = doc["accessors"][c.output_accessor]["bufferView"]
        .as_u64()
        .expect("bufferView") as usize;
    doc["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["filter"]
        .as_str()
        .unwrap_or("NONE")
}

fn codecs(pairs: &[(&str, &str)]) -> BTreeSet<(String, String)> {
    pairs
        .iter()
        .map(|(m, f)| (m.to_string(), f.to_string()))
        .collect()
}

/// What is compared of a channel: its target and its keys (the accessor
/// numbering is gltfpack's business).
fn keys(chs: &[Channel]) -> Vec<(Option<String>, String, &gltf_pace::track::Track)> {
    chs.iter()
        .map(|c| (c.info.node_name.clone(), c.info.path.clone(), &c.track))
        .collect()
}

/// Writes `output`, a copy of the GLB `input` with every
/// `EXT_meshopt_compression` view decoded by meshoptimizer's JavaScript
/// decoder (three.js's `meshopt_decoder.module.js`) into one plain BIN
/// buffer, the extension removed.
/// False (nothing written; the caller skips that comparison) without
/// three.js installed, see `common::oracle`.
fn decompress_with_js(input: &Path, output: &Path) -> bool {
    if !common::oracle("three") {
        return false;
    }
    let decoder = crate_root()
        .join("tests/js/node_modules/three/examples/jsm/libs/meshopt_decoder.module.js");
    assert!(
        decoder.is_file(),
        "{} is missing: run `npm ci --prefix tests/js`",
        decoder.display()
    );
    let script = r#"
import { readFileSync, writeFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';
const [decoderPath, input, output] = process.argv.slice(1);
const { MeshoptDecoder } = await import(pathToFileURL(decoderPath).href);
await MeshoptDecoder.ready;
const glb = readFileSync(input);
const jsonLen = glb.readUInt32LE(12);
const doc = JSON.parse(glb.subarray(20, 20 + jsonLen).toString('utf8'));
const binStart = 20 + jsonLen + 8;
const bin = glb.subarray(binStart, binStart + glb.readUInt32LE(20 + jsonLen));
const parts = [];
let at = 0;
for (const view of doc.bufferViews) {
  const ext = view.extensions && view.extensions.EXT_meshopt_compression;
  let bytes;
  if (ext) {
    const src = bin.subarray(ext.byteOffset || 0, (ext.byteOffset || 0) + ext.byteLength);
    bytes = new Uint8Array(ext.count * ext.byteStride);
    MeshoptDecoder.decodeGltfBuffer(bytes, ext.count, ext.byteStride, src, ext.mode, ext.filter || 'NONE');
    delete view.extensions.EXT_meshopt_compression;
    if (Object.keys(view.extensions).length === 0) delete view.extensions;
  } else {
    bytes = bin.subarray(view.byteOffset || 0, (view.byteOffset || 0) + view.byteLength);
  }
  const pad = (4 - (at % 4)) % 4;
  if (pad) { parts.push(new Uint8Array(pad)); at += pad; }
  view.buffer = 0;
  view.byteOffset = at;
  view.byteLength = bytes.length;
  parts.push(bytes);
  at += bytes.length;
}
const pad = (4 - (at % 4)) % 4;
if (pad) { parts.push(new Uint8Array(pad)); at += pad; }
doc.buffers = [{ byteLength: at }];
const drop = (list) => list && list.filter((e) => e !== 'EXT_meshopt_compression');
doc.extensionsUsed = drop(doc.extensionsUsed);
doc.extensionsRequired = drop(doc.extensionsRequired);
let json = Buffer.from(JSON.stringify(doc), 'utf8');
json = Buffer.concat([json, Buffer.alloc((4 - (json.length % 4)) % 4, 0x20)]);
const body = Buffer.concat(parts.map((p) => Buffer.from(p.buffer, p.byteOffset, p.byteLength)));
const header = Buffer.alloc(12);
header.writeUInt32LE(0x46546c67, 0);
header.writeUInt32LE(2, 4);
header.writeUInt32LE(12 + 8 + json.length + 8 + body.length, 8);
const chunk = (type, data) => {
  const h = Buffer.alloc(8);
  h.writeUInt32LE(data.length, 0);
  h.writeUInt32LE(type, 4);
  return Buffer.concat([h, data]);
};
writeFileSync(output, Buffer.concat([header, chunk(0x4e4f534a, json), chunk(0x004e4942, body)]));
"#;
    let out = Command::new("node")
        .arg("--input-type=module")
        .arg("-e")
        .arg(script)
        .arg(&decoder)
        .arg(input)
        .arg(output)
        .output()
        .expect("cannot run node");
    assert!(
        out.status.success(),
        "decoding {} with meshopt_decoder.module.js: {}",
        input.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    true
}

/// The fixtures and what gltfpack keeps of them: the camera path (LINEAR
/// translation + rotation) and the CUBICSPLINE path (gltfpack resamples it
/// to LINEAR).
const FIXTURES: [&str; 2] = ["camera_path.gltf", "cubic_path.glb"];

#[test]
fn gltfpack_c_output_decodes_to_the_uncompressed_tracks() {
    // -c: every animation view ATTRIBUTES/NONE,
    // lossless, so the tracks equal the uncompressed output's exactly;
    // -cf: the same with a fallback .bin holding the uncompressed bytes
    // too (the compressed ones are read)
    let Some(gltfpack) = gltfpack() else { return };
    let dir = tempfile::tempdir().unwrap();
    for name in FIXTURES {
        for keep in [&["-kn", "-ke"][..], &[][..]] {
            let plain = dir.path().join("plain.glb");
            pack(&gltfpack, &fixture(name), &plain, keep);
            let want = channels(&plain);
            assert!(!want.is_empty(), "{name}: gltfpack kept no channel");
            for c in ["-c", "-cf"] {
                let packed = dir.path().join(format!("{c}.glb"));
                pack(&gltfpack, &fixture(name), &packed, &[&[c], keep].concat());
                let doc = load(&packed).document().clone();
                assert_eq!(
                    animation_codecs(&doc),
                    codecs(&[("ATTRIBUTES", "NONE")]),
                    "{name} {c} {keep:?}"
                );
                assert_eq!(
                    doc["buffers"][1]["uri"].is_string(),
                    c == "-cf",
                    "{name} {c}: fallback buffer"
                );
                let got = channels(&packed);
                assert_eq!(keys(&got), keys(&want), "{name} {c} {keep:?}");
            }
        }
    }
}

#[test]
fn gltfpack_cc_filters_decode_as_meshoptimizers_own_decoder_does() {
    let Some(gltfpack) = gltfpack() else { return };
    let dir = tempfile::tempdir().unwrap();
    for name in FIXTURES {
        let packed = dir.path().join("cc.glb");
        let plain = dir.path().join("cc-js.glb");
        pack(&gltfpack, &fixture(name), &packed, &["-cc", "-kn", "-ke"]);
        let doc = load(&packed).document().clone();
        let want_codecs = if name == "camera_path.gltf" {
            // times, translations, rotations
            codecs(&[
                ("ATTRIBUTES", "NONE"),
                ("ATTRIBUTES", "EXPONENTIAL"),
                ("ATTRIBUTES", "QUATERNION"),
            ])
        } else {
            codecs(&[("ATTRIBUTES", "NONE"), ("ATTRIBUTES", "EXPONENTIAL")])
        };
        assert_eq!(animation_codecs(&doc), want_codecs, "{name} -cc");
        if !decompress_with_js(&packed, &plain) {
            continue;
        }
        assert!(
            !load(&plain).document()["bufferViews"]
                .to_string()
                .contains("EXT_meshopt_compression"),
            "the JavaScript copy is plain"
        );
        let got = channels(&packed);
        let want = channels(&plain);
        assert!(!want.is_empty());
        assert_eq!(got.len(), want.len(), "{name}");
        for (g, w) in got.iter().zip(&want) {
            let what = format!("{name} -cc {}", g.info.path);
            assert_eq!(g.info, w.info, "{what}");
            assert_eq!(g.track.times, w.track.times, "{what}");
            assert_eq!(g.track.width, w.track.width, "{what}");
            assert_eq!(g.track.interpolation, w.track.interpolation, "{what}");
            assert_eq!(g.track.values.len(), w.track.values.len(), "{what}");
            if output_filter(&doc, g) == "QUATERNION" {
                // Appendix B specifies filter results to one unit in the
                // last place of the output (1/32767 for i16 normalized),
                // and meshoptimizer's SSE and WebAssembly paths do differ
                // by that much now and then
                for (a, b) in g.track.values.iter().zip(&w.track.values) {
                    assert!((a - b).abs() <= 1.0 / 32767.0 + 1e-12, "{what}: {a} vs {b}");
                }
            } else {
                assert_eq!(g.track.values, w.track.values, "{what}");
            }
        }
    }
}

#[test]
fn gltfpack_cc_without_filters_on_times_matches_the_uncompressed_times() {
    // the unfiltered parts of a -cc file (key times) are exact too
    let Some(gltfpack) = gltfpack() else { return };
    let dir = tempfile::tempdir().unwrap();
    for name in FIXTURES {
        let plain = dir.path().join("plain.glb");
        let packed = dir.path().join("cc.glb");
        pack(&gltfpack, &fixture(name), &plain, &["-kn", "-ke"]);
        pack(&gltfpack, &fixture(name), &packed, &["-cc", "-kn", "-ke"]);
        let want = channels(&plain);
        let got = channels(&packed);
        assert_eq!(got.len(), want.len(), "{name}");
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g.track.times, w.track.times, "{name} {}", g.info.path);
        }
    }
}

/// The translation tracks of `path`, by node name.
fn translations(path: &Path) -> Vec<(Option<String>, gltf_pace::track::Track)> {
    channels(path)
        .into_iter()
        .filter(|c| c.info.path == "translation")
        .map(|c| (c.info.node_name, c.track))
        .collect()
}

#[test]
fn reparam_and_convert_of_compressed_input_match_the_uncompressed_and_validate() {
    let Some(gltfpack) = gltfpack() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for (i, name) in FIXTURES.iter().enumerate() {
        // -c: exact, so the re-timed outputs must be equal to the last bit
        let plain = dir.path().join(format!("{i}-plain.glb"));
        let packed = dir.path().join(format!("{i}-c.glb"));
        pack(&gltfpack, &fixture(name), &plain, &["-kn", "-ke"]);
        pack(&gltfpack, &fixture(name), &packed, &["-c", "-kn", "-ke"]);
        // -cc, against its JavaScript-decompressed copy
        let cc = dir.path().join(format!("{i}-cc.glb"));
        let cc_js = dir.path().join(format!("{i}-cc-js.glb"));
        pack(&gltfpack, &fixture(name), &cc, &["-cc", "-kn", "-ke"]);
        let js = decompress_with_js(&cc, &cc_js);
        let pairs = [(&packed, &plain), (&cc, &cc_js)];
        for (a, b) in pairs.into_iter().take(if js { 2 } else { 1 }) {
            let stem = |p: &Path| p.file_stem().unwrap().to_string_lossy().into_owned();
            let out_a = dir.path().join(format!("{}-reparam.glb", stem(a)));
            let out_b = dir.path().join(format!("{}-reparam.glb", stem(b)));
            for (input, output) in [(a, &out_a), (b, &out_b)] {
                let run = bin()
                    .arg("reparam")
                    .arg(input)
                    .arg("-o")
                    .arg(output)
                    .arg("-q")
                    .output()
                    .unwrap();
                assert!(
                    run.status.success(),
                    "reparam {}: {}",
                    input.display(),
                    String::from_utf8_lossy(&run.stderr)
                );
            }
            let ta = translations(&out_a);
            assert!(!ta.is_empty(), "{name}: no translation in the output");
            // the replaced compressed views are pruned, as plain ones are:
            // what the output holds is about what the uncompressed one does
            let (size_a, size_b) = (
                std::fs::metadata(&out_a).unwrap().len(),
                std::fs::metadata(&out_b).unwrap().len(),
            );
            assert!(
                size_a < size_b + size_b / 4,
                "{name}: {size_a} bytes compressed-in against {size_b}"
            );
            assert_eq!(ta, translations(&out_b), "{name}: {}", stem(a));
            outputs.push(out_a);
            outputs.push(out_b);
        }
        // saved unchanged, the compressed file stays compressed and valid
        for input in [&packed, &cc] {
            let copy = dir.path().join(format!(
                "{}-convert.glb",
                input.file_stem().unwrap().to_string_lossy()
            ));
            let run = bin()
                .arg("convert")
                .arg(input)
                .arg("-o")
                .arg(&copy)
                .output()
                .unwrap();
            assert!(
                run.status.success(),
                "convert {}: {}",
                input.display(),
                String::from_utf8_lossy(&run.stderr)
            );
            assert_eq!(channels(&copy), channels(input), "{name}");
            assert!(load(&copy).document()["extensionsRequired"]
                .to_string()
                .contains("EXT_meshopt_compression"));
            outputs.push(copy);
        }
        outputs.push(packed);
        outputs.push(cc);
    }
    assert_valid(&outputs);
}

#[test]
fn a_broken_compressed_view_is_refused_naming_it() {
    let Some(gltfpack) = gltfpack() else { return };
    let dir = tempfile::tempdir().unwrap();
    let packed = dir.path().join("c.glb");
    pack(
        &gltfpack,
        &fixture("camera_path.gltf"),
        &packed,
        &["-cc", "-kn", "-ke"],
    );
    let asset = load(&packed);
    let doc = asset.document().clone();
    let bin_chunk = asset.read_buffer(0).unwrap().expect("BIN chunk");
    let views = doc["bufferViews"].as_array().unwrap();
    let (v, _) = views
        .iter()
        .enumerate()
        .find(|(_, v)| {
            v["extensions"]["EXT_meshopt_compression"]["filter"].as_str() == Some("QUATERNION")
        })
        .expect("a QUATERNION view");
    let edit = |f: &dyn Fn(&mut Value, &mut Vec<u8>)| -> String {
        let mut d = doc.clone();
        let mut b = bin_chunk.clone();
        f(&mut d, &mut b);
        let glb = glb_bytes(&d, &b);
        let e = Asset::from_slice(&glb, None, "edited.glb")
            .and_then(|a| a.channels())
            .expect_err("refused");
        e.to_string()
    };
    let ext = format!("bufferViews[{v}].extensions.EXT_meshopt_compression");
    // garbage compressed bytes
    let e = edit(&|d, b| {
        let at = d["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["byteOffset"]
            .as_u64()
            .unwrap() as usize;
        b[at + 1..at + 40].fill(0xff);
    });
    assert!(e.contains(&ext), "{e}");
    // a count the bytes cannot hold (and a byteLength to match)
    let e = edit(&|d, _| {
        let x = &mut d["bufferViews"][v];
        x["extensions"]["EXT_meshopt_compression"]["count"] = 1_000_000_000.into();
        x["byteLength"] = 8_000_000_000u64.into();
    });
    assert!(e.contains(&ext) && e.contains("at most 64"), "{e}");
    // compressed range past the buffer
    let e = edit(&|d, _| {
        d["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["byteLength"] =
            1_000_000.into();
    });
    assert!(e.contains(&ext) && e.contains("run past buffer 0"), "{e}");
    // an unknown filter
    let e = edit(&|d, _| {
        d["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["filter"] = "COLOR".into();
    });
    assert!(e.contains(&format!("{ext}.filter")), "{e}");
    // compressed bytes in the data-less fallback buffer
    let e = edit(&|d, _| {
        d["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["buffer"] = 1.into();
    });
    assert!(
        e.contains(&ext) && e.contains("buffer 1 has no data"),
        "{e}"
    );
}

/// A GLB of `doc` with BIN chunk `bin`.
fn glb_bytes(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).unwrap();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut body = bin.to_vec();
    while body.len() % 4 != 0 {
        body.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + body.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(body.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&body);
    out
}
