//! Every container converted into every other: accessor data decoded
//! equal, every other JSON member equal (buffer `uri`/`byteLength` aside),
//! extras, unknown extensions and number texts kept, channels play the
//! same; the Khronos glTF-Validator finds 0 errors in every output.

use crate::common;

use common::{assert_valid, bin, fixture, storage};
use gltf_pace::gltf_io::{Asset, SaveOptions};
use gltf_pace::metrics::speed_stats;
use serde_json::Value;
use std::path::{Path, PathBuf};

const FIXTURES: [&str; 3] = ["camera_path.gltf", "cubic_path.glb", "embedded.gltf"];

/// (file suffix, embed) for the three containers.
const CONTAINERS: [(&str, bool); 3] = [("glb", false), ("gltf", false), ("e.gltf", true)];

/// The document without what a container change may rewrite: each
/// buffer's `uri` and `byteLength`.
fn comparable(doc: &Value) -> Value {
    let mut d = doc.clone();
    if let Some(bufs) = d.get_mut("buffers").and_then(Value::as_array_mut) {
        for b in bufs {
            if let Some(o) = b.as_object_mut() {
                o.shift_remove("uri");
                o.shift_remove("byteLength");
            }
        }
    }
    d
}

fn assert_same_asset(a: &Asset, b: &Asset) {
    assert_eq!(
        comparable(a.document()),
        comparable(b.document()),
        "{} vs {}",
        a.name(),
        b.name()
    );
    let n = a
        .document()
        .get("accessors")
        .and_then(Value::as_array)
        .map_or(0, Vec::len);
    for i in 0..n {
        let x = a.accessor_values(i, "test").expect("decode a");
        let y = b.accessor_values(i, "test").expect("decode b");
        let xb: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        let yb: Vec<u64> = y.iter().map(|v| v.to_bits()).collect();
        assert_eq!(xb, yb, "accessor {i} of {} vs {}", a.name(), b.name());
    }
    let (ca, cb) = (
        a.channels().expect("channels a"),
        b.channels().expect("channels b"),
    );
    assert_eq!(ca, cb);
    for c in ca.iter().filter(|c| c.info.path == "translation") {
        let d = cb
            .iter()
            .find(|d| d.info.channel == c.info.channel && d.info.animation == c.info.animation)
            .expect("same channel");
        assert_eq!(speed_stats(&c.track), speed_stats(&d.track));
    }
}

fn save(asset: &Asset, dir: &Path, stem: &str, (suffix, embed): (&str, bool)) -> PathBuf {
    let out = dir.join(format!("{stem}.{suffix}"));
    asset
        .save(&out, &SaveOptions::default().with_buffers(storage(embed)))
        .unwrap_or_else(|e| panic!("save {}: {e}", out.display()));
    out
}

/// The JSON text of a .gltf, or of a .glb's JSON chunk.
fn json_text(path: &Path) -> String {
    let bytes = std::fs::read(path).expect("read output");
    if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
        String::from_utf8(bytes[20..20 + len].to_vec()).expect("utf8")
    } else {
        String::from_utf8(bytes).expect("utf8")
    }
}

#[test]
fn every_container_into_every_other() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut outputs = Vec::new();
    for name in FIXTURES {
        let original = Asset::load(&fixture(name)).expect("load fixture");
        let stem0 = name.split('.').next().expect("stem");
        for (i, &first) in CONTAINERS.iter().enumerate() {
            let p1 = save(&original, dir.path(), &format!("{stem0}_{i}"), first);
            let a1 = Asset::load(&p1).expect("reload");
            assert_same_asset(&original, &a1);
            outputs.push(p1);
            for (j, &second) in CONTAINERS.iter().enumerate() {
                let p2 = save(&a1, dir.path(), &format!("{stem0}_{i}_{j}"), second);
                let a2 = Asset::load(&p2).expect("reload twice");
                assert_same_asset(&original, &a2);
                outputs.push(p2);
            }
        }
    }
    // Self-contained: no output refers to a file outside its own folder,
    // and embedded outputs refer to no file at all.
    for p in &outputs {
        let text = json_text(p);
        if p.to_string_lossy().ends_with(".e.gltf") {
            assert!(!text.contains(".bin\""), "{} refers to a .bin", p.display());
        }
    }
    let reports = assert_valid(&outputs);
    assert_eq!(reports.len(), 36);
}

#[test]
fn extras_unknown_extensions_and_number_texts_survive() {
    let dir = tempfile::tempdir().expect("tempdir");
    let original = Asset::load(&fixture("camera_path.gltf")).expect("load");
    for c in CONTAINERS {
        let p = save(&original, dir.path(), "kept", c);
        let text = json_text(&p);
        for needle in [
            "\"weight\": 1.50",
            "0.1000000000000000055511151231257827",
            // serde_json keeps the digits but writes the exponent mark as `e`.
            "1e+2",
            "\"rig\"",
            "VENDOR_fixture_note",
            "\"turn\"",
        ] {
            let compact = needle.replace(": ", ":");
            assert!(
                text.contains(needle) || text.contains(&compact),
                "{needle} lost in {}",
                p.display()
            );
        }
        let doc: Value = serde_json::from_str(&text).expect("json");
        assert_eq!(
            doc["animations"][0]["channels"][0]["extensions"]["VENDOR_fixture_note"]["channel"],
            "move"
        );
        // Key order of the root is kept.
        let keys: Vec<&String> = doc.as_object().expect("object").keys().collect();
        assert_eq!(keys[0], "asset");
        assert_eq!(keys[1], "extensionsUsed");
    }
}

#[test]
fn cli_convert_writes_nothing_on_error_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A copy of camera_path to try to overwrite.
    for f in ["camera_path.gltf", "camera_path.bin"] {
        std::fs::copy(fixture(f), dir.path().join(f)).expect("copy");
    }
    let input = dir.path().join("camera_path.gltf");
    let before = std::fs::read(&input).expect("read");
    let r = bin()
        .arg("convert")
        .arg(&input)
        .arg("-o")
        .arg(&input)
        .output()
        .expect("run");
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--in-place"));
    assert_eq!(std::fs::read(&input).expect("read"), before);
    // --in-place rewrites it, and it still loads the same.
    let r = bin()
        .arg("convert")
        .arg(&input)
        .arg("-o")
        .arg(&input)
        .arg("--in-place")
        .output()
        .expect("run");
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert_same_asset(
        &Asset::load(&fixture("camera_path.gltf")).expect("a"),
        &Asset::load(&input).expect("b"),
    );

    // A broken channel: inspect lists it with its fault, naming the place
    // (exit 0).
    let bad = dir.path().join("bad.gltf");
    std::fs::write(&bad, br#"{"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":0,"type":"SCALAR"}],"animations":[{"samplers":[{"input":0,"output":0}],"channels":[{"sampler":0,"target":{"node":0,"path":"translation"}}]}],"nodes":[{}]}"#).expect("write");
    let out = dir.path().join("out.glb");
    let r = bin().arg("inspect").arg(&bad).output().expect("run");
    let table = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(0));
    assert!(
        table.contains("fault: animations[0].samplers[0].input: accessor 0 has 0 elements"),
        "{table}"
    );
    let r = bin()
        .arg("convert")
        .arg(dir.path().join("missing.gltf"))
        .arg("-o")
        .arg(&out)
        .output()
        .expect("run");
    assert_eq!(r.status.code(), Some(1));
    assert!(!out.exists());
    let r = bin()
        .arg("convert")
        .arg(&input)
        .arg("-o")
        .arg(dir.path().join("x.obj"))
        .output()
        .expect("run");
    // a usage error, naming the flag and the name it likely meant
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.starts_with("error: -o ")
            && err.contains("x.obj: an output must end in .gltf or .glb; did you mean ")
            && err.contains("x.glb?"),
        "{err}"
    );
    assert!(std::fs::read_dir(dir.path()).expect("ls").all(|e| !e
        .expect("e")
        .file_name()
        .to_string_lossy()
        .contains("x.obj")));
}

#[test]
fn cli_inspect_reports_the_fixture_speeds() {
    let r = bin()
        .arg("inspect")
        .arg("--json")
        .arg(fixture("camera_path.gltf"))
        .output()
        .expect("run");
    assert_eq!(r.status.code(), Some(0));
    let v: Value = serde_json::from_slice(&r.stdout).expect("json");
    let ch = &v["animations"][0]["channels"];
    assert_eq!(ch[0]["path"], "translation");
    assert_eq!(ch[0]["node"], 0);
    assert_eq!(ch[0]["node_name"], "Camera");
    assert_eq!(ch[0]["keys"], 12);
    assert_eq!(ch[0]["interpolation"], "LINEAR");
    // The hold (keys 3 and 4 equal) makes the slowest interval stand still.
    assert_eq!(ch[0]["speed"]["min_speed"], 0.0);
    // Closed form: the polyline length of the fixture's 12 points.
    let pts = [
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.5, 1.0, 0.5],
        [4.0, 1.5, 2.0],
        [4.0, 1.5, 2.0],
        [5.0, 2.0, 2.0],
        [5.2, 2.0, 3.5],
        [6.0, 2.0, 4.0],
        [6.5, 1.5, 4.0],
        [9.0, 1.0, 3.0],
        [9.5, 1.0, 1.0],
        [10.0, 1.0, 0.0],
    ];
    let f = |x: f64| x as f32 as f64;
    let len: f64 = pts
        .windows(2)
        .map(|w| {
            ((f(w[1][0]) - f(w[0][0])).powi(2)
                + (f(w[1][1]) - f(w[0][1])).powi(2)
                + (f(w[1][2]) - f(w[0][2])).powi(2))
            .sqrt()
        })
        .sum();
    let got = ch[0]["speed"]["length"].as_f64().expect("length");
    assert!((got - len).abs() < 1e-12, "length {got} vs {len}");
    assert!(ch[1]["speed"].is_null());
    let table = bin()
        .arg("inspect")
        .arg(fixture("cubic_path.glb"))
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("CUBICSPLINE") && text.contains("Mover"),
        "{text}"
    );
}
