//! Saving streams buffer bytes from their sources (the input file, new
//! key chunks) instead of assembling them in memory; these tests pin the
//! bytes it writes.
//!
//! - Goldens: every fixture (and a small generated benchmark asset),
//!   saved unchanged and saved after fixed edits (every channel's keys
//!   rewritten with a known transform, then orphans pruned), in each of
//!   the three containers. The golden files in `tests/golden/io_stream/`
//!   were written by the earlier save, which held every buffer whole in
//!   memory and compacted it into a fresh copy; the streamed save must
//!   write the same bytes, file by file. `GLTF_PACE_BLESS=1` rewrites the
//!   goldens (only for a deliberate format change).
//! - A file-backed asset ([`Asset::load`]) and the same bytes parsed from
//!   memory ([`Asset::from_slice`]) save to identical files after the
//!   same edits.
//! - `--in-place` rewrites the input it reads while streaming from it.

use crate::common;

use crate::common::bench_asset;

use common::{assert_valid, bin, crate_root, fixture, storage};
use gltf_pace::gltf_io::{Asset, SaveOptions};
use gltf_pace::track::Track;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// (output file name, embed) for the three containers.
const CONTAINERS: [(&str, bool); 3] = [("out.glb", false), ("out.gltf", false), ("e.gltf", true)];

fn golden_dir() -> PathBuf {
    crate_root().join("tests/golden/io_stream")
}

/// Every file below `dir`, by path relative to it.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("list")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).expect("inside").to_string_lossy();
                out.insert(rel.replace('\\', "/"), std::fs::read(&p).expect("read"));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A fixed, data-independent rewrite of a track: times stretched by 1.5
/// and shifted by 0.125 s, every value offset by 0.25 (rotations are
/// negated instead, which keeps them unit quaternions of the same
/// rotation), one key in three dropped (keeping the first two and the
/// last) so counts change.
fn rewritten(t: &Track, rotation: bool) -> Track {
    let per_key = t.values.len() / t.times.len();
    let keep: Vec<usize> = (0..t.times.len())
        .filter(|&k| k < 2 || k + 1 == t.times.len() || k % 3 != 2)
        .collect();
    Track {
        times: keep.iter().map(|&k| 1.5 * t.times[k] + 0.125).collect(),
        width: t.width,
        interpolation: t.interpolation,
        values: keep
            .iter()
            .flat_map(|&k| t.values[k * per_key..(k + 1) * per_key].iter())
            .map(|v| if rotation { -v } else { v + 0.25 })
            .collect(),
    }
}

/// Rewrites every channel with [`rewritten`] (samplers shared by several
/// channels once) and prunes.
fn edit(a: &mut Asset) {
    let channels = a.channels().expect("channels");
    let mut done = Vec::new();
    for c in &channels {
        if done.contains(&(c.info.animation, c.info.sampler)) {
            continue;
        }
        done.push((c.info.animation, c.info.sampler));
        a.set_sampler_keys(
            c.info.animation,
            c.info.sampler,
            &rewritten(&c.track, c.info.path == "rotation"),
        )
        .expect("set keys");
    }
    a.prune_unused();
}

/// The cases: (name, asset loaded from a file).
fn cases(scratch: &Path) -> Vec<(String, PathBuf)> {
    let mut out: Vec<(String, PathBuf)> = ["camera_path.gltf", "cubic_path.glb", "embedded.gltf"]
        .iter()
        .map(|n| (n.replace('.', "_"), fixture(n)))
        .collect();
    let generated = scratch.join("bench_3x40.glb");
    std::fs::write(&generated, bench_asset::bench_glb(3, 40, 7)).expect("write generated");
    out.push(("bench_3x40".into(), generated));
    out
}

/// Saves `a` into `dir/<container file>` for each container, one folder
/// per container so resources beside them are compared too.
fn save_all(a: &Asset, dir: &Path) {
    for (i, (name, embed)) in CONTAINERS.iter().enumerate() {
        let folder = dir.join(format!("c{i}"));
        std::fs::create_dir_all(&folder).expect("mkdir");
        a.save(
            &folder.join(name),
            &SaveOptions::default().with_buffers(storage(*embed)),
        )
        .unwrap_or_else(|e| panic!("save {name}: {e}"));
    }
}

#[test]
fn streamed_saves_match_the_in_memory_goldens() {
    let scratch = tempfile::tempdir().expect("tempdir");
    let out = tempfile::tempdir().expect("tempdir");
    for (name, path) in cases(scratch.path()) {
        let plain = Asset::load(&path).expect("load");
        save_all(&plain, &out.path().join(format!("{name}/plain")));
        let mut edited = Asset::load(&path).expect("load");
        edit(&mut edited);
        save_all(&edited, &out.path().join(format!("{name}/edited")));
    }
    let got = tree(out.path());
    if std::env::var_os("GLTF_PACE_BLESS").is_some() {
        let g = golden_dir();
        let _ = std::fs::remove_dir_all(&g);
        for (rel, bytes) in &got {
            let p = g.join(rel);
            std::fs::create_dir_all(p.parent().expect("parent")).expect("mkdir");
            std::fs::write(p, bytes).expect("write golden");
        }
    }
    let want = tree(&golden_dir());
    assert_eq!(
        got.keys().collect::<Vec<_>>(),
        want.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (rel, bytes) in &got {
        assert!(
            bytes == &want[rel],
            "{rel}: {} bytes written, golden has {}",
            bytes.len(),
            want[rel].len()
        );
    }
    let files: Vec<PathBuf> = got
        .keys()
        .filter(|k| k.ends_with(".glb") || k.ends_with(".gltf"))
        .map(|k| out.path().join(k))
        .collect();
    assert_valid(&files);
}

#[test]
fn file_backed_and_in_memory_assets_save_the_same_bytes() {
    let scratch = tempfile::tempdir().expect("tempdir");
    let out = tempfile::tempdir().expect("tempdir");
    for (name, path) in cases(scratch.path()) {
        let mut from_file = Asset::load(&path).expect("load");
        let bytes = std::fs::read(&path).expect("read");
        let mut from_memory =
            Asset::from_slice(&bytes, path.parent(), &path.display().to_string()).expect("parse");
        edit(&mut from_file);
        edit(&mut from_memory);
        let (a, b) = (
            out.path().join(format!("{name}/file")),
            out.path().join(format!("{name}/memory")),
        );
        save_all(&from_file, &a);
        save_all(&from_memory, &b);
        assert!(tree(&a) == tree(&b), "{name}: outputs differ");
    }
}

#[test]
fn reparam_in_place_rewrites_the_input_it_streams_from() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["camera_path.gltf", "camera_path.bin", "cubic_path.glb"] {
        std::fs::copy(fixture(name), dir.path().join(name)).expect("copy");
    }
    for name in ["camera_path.gltf", "cubic_path.glb"] {
        let input = dir.path().join(name);
        let before = Asset::load(&input).expect("load").channels().expect("ch");
        // the same job written elsewhere, for comparison
        let elsewhere = dir.path().join(format!("copy_{name}"));
        let r = bin()
            .args(["reparam", "-q"])
            .arg(&input)
            .arg("-o")
            .arg(&elsewhere)
            .output()
            .expect("run");
        assert_eq!(
            r.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
        let r = bin()
            .args(["reparam", "-q", "--in-place"])
            .arg(&input)
            .output()
            .expect("run");
        assert_eq!(
            r.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
        let after = Asset::load(&input).expect("reload").channels().expect("ch");
        let expected = Asset::load(&elsewhere)
            .expect("load")
            .channels()
            .expect("ch");
        assert_ne!(after, before, "{name}: the input was rewritten");
        assert_eq!(after, expected, "{name}: as if written elsewhere");
        assert_valid(std::slice::from_ref(&input));
        // nothing but the outputs is left behind (no temporary files)
        let stray: Vec<String> = std::fs::read_dir(dir.path())
            .expect("ls")
            .map(|e| e.expect("e").file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(stray.is_empty(), "{stray:?}");
    }
    // the .gltf's buffer was written beside it under a new name (the old
    // one stayed whole until the new .gltf was in place), then the old one
    // removed: nothing else referenced it
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("camera_path.gltf")).expect("read"))
            .expect("json");
    assert_eq!(doc["buffers"][0]["uri"], "camera_path.1.bin");
    assert!(!dir.path().join("camera_path.bin").exists());
}

#[test]
fn edits_past_the_memory_budget_spill_and_read_back_exactly() {
    // 10 nodes × 30,000 keys: 7.2 MB of new keys, more than the 4 MiB
    // kept in memory, so the later chunks go through the scratch file.
    let dir = tempfile::tempdir().expect("tempdir");
    let input = dir.path().join("big.glb");
    std::fs::write(&input, bench_asset::bench_glb(10, 30_000, 3)).expect("write");
    let mut a = Asset::load(&input).expect("load");
    let channels = a.channels().expect("channels");
    let mut expected = Vec::new();
    let mut new_bytes = 0;
    for c in &channels {
        let t = rewritten(&c.track, c.info.path == "rotation");
        new_bytes += 4 * (t.times.len() + t.values.len());
        a.set_sampler_keys(c.info.animation, c.info.sampler, &t)
            .expect("set keys");
        expected.push(Track {
            times: t.times.iter().map(|&x| x as f32 as f64).collect(),
            width: t.width,
            interpolation: t.interpolation,
            values: t.values.iter().map(|&x| x as f32 as f64).collect(),
        });
    }
    assert!(new_bytes as u64 > 3 * gltf_pace::gltf_io::MEMORY_BUDGET_BYTES / 2);
    a.prune_unused();
    for name in ["o.glb", "o.gltf"] {
        let out = dir.path().join(name);
        a.save(&out, &SaveOptions::default()).expect("save");
        let back = Asset::load(&out).expect("reload").channels().expect("ch");
        let tracks: Vec<Track> = back.into_iter().map(|c| c.track).collect();
        assert!(tracks == expected, "{name}: keys read back differ");
    }
}

#[test]
fn a_glb_changed_in_place_after_loading_is_refused_not_misread() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = dir.path().join("c.glb");
    std::fs::copy(fixture("cubic_path.glb"), &input).expect("copy");
    let a = Asset::load(&input).expect("load");
    // the BIN chunk is read when a channel is decoded, not at load
    let mut bytes = std::fs::read(&input).expect("read");
    bytes.extend_from_slice(&[0; 4]);
    std::fs::write(&input, &bytes).expect("rewrite in place");
    let e = a.channels().expect_err("a changed file").to_string();
    assert!(
        e.contains("c.glb") && e.contains("changed since it was loaded"),
        "{e}"
    );
    let e = a
        .save(&dir.path().join("o.glb"), &SaveOptions::default())
        .expect_err("a changed file")
        .to_string();
    assert!(e.contains("changed since it was loaded"), "{e}");
}

#[cfg(unix)]
#[test]
fn an_interrupted_write_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = dir.path().join("big.glb");
    // 100 nodes × 20,000 keys: a 64 MB buffer to write
    std::fs::write(&input, bench_asset::bench_glb(100, 20_000, 5)).expect("write");
    for signal in ["-INT", "-TERM"] {
        let out = dir.path().join(format!("out{signal}"));
        std::fs::create_dir_all(&out).unwrap();
        let mut child = bin()
            .arg("convert")
            .arg(&input)
            .arg("-o")
            .arg(out.join("big.gltf"))
            .arg("--external")
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawn");
        let temps = |d: &Path| -> Vec<String> {
            std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".tmp"))
                .collect()
        };
        // signal it while a temporary file is being written
        let mut seen = false;
        while child.try_wait().unwrap().is_none() {
            if !temps(&out).is_empty() {
                seen = true;
                let pid = child.id().to_string();
                std::process::Command::new("kill")
                    .args([signal, &pid])
                    .status()
                    .expect("kill");
                break;
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
        let status = child.wait().unwrap();
        assert!(
            seen,
            "{signal}: the write ended before a temporary file was seen"
        );
        assert!(temps(&out).is_empty(), "{signal}: {:?}", temps(&out));
        // a signal that lands after the last rename finds the write done:
        // then the output is whole, else there is none
        match status.code() {
            Some(130) => assert!(!out.join("big.gltf").exists(), "{signal}: nothing replaced"),
            Some(0) => {
                gltf_pace::gltf_io::Asset::load(&out.join("big.gltf")).expect("a whole output");
            }
            code => panic!("{signal}: exit {code:?}"),
        }
    }
}
