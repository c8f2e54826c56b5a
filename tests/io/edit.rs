//! Writing new keys: new accessors only (never a shared one edited in
//! place), exact min/max, shared input accessors for equal times, pruning
//! with renumbering and compaction, validator-clean results.

use crate::common;

use common::{fixture, storage, validate};
use gltf_pace::gltf_io::{Asset, SaveOptions};
use gltf_pace::track::{Interpolation, TargetPath, Track};
use proptest::prelude::*;
use serde_json::Value;

fn accessor_count(a: &Asset) -> usize {
    a.document()["accessors"].as_array().map_or(0, Vec::len)
}

fn line_track(n: usize, duration: f64) -> Track {
    let times: Vec<f64> = (0..n)
        .map(|i| duration * i as f64 / (n - 1) as f64)
        .collect();
    let values = times.iter().flat_map(|&t| [t, 2.0 * t, -t]).collect();
    Track {
        times,
        width: 3,
        interpolation: Interpolation::Linear,
        values,
    }
}

fn f32_rounded(t: &Track) -> Track {
    Track {
        times: t.times.iter().map(|&x| x as f32 as f64).collect(),
        width: t.width,
        interpolation: t.interpolation,
        values: t.values.iter().map(|&x| x as f32 as f64).collect(),
    }
}

#[test]
fn shared_input_accessor_is_never_edited_in_place() {
    let mut a = Asset::load(&fixture("camera_path.gltf")).expect("load");
    let before = a.channels().expect("channels");
    let rotation = before
        .iter()
        .find(|c| c.info.target == Some(TargetPath::Rotation))
        .expect("rotation")
        .clone();
    let translation = &before[0];
    assert_eq!(
        rotation.input_accessor, translation.input_accessor,
        "fixture shares the time accessor"
    );
    let shared = a
        .accessor_values(rotation.input_accessor, "t")
        .expect("decode");
    let n0 = accessor_count(&a);

    let track = line_track(31, 4.0);
    a.set_sampler_keys(0, translation.info.sampler, &track)
        .expect("set keys");
    assert!(a.is_edited());
    assert_eq!(accessor_count(&a), n0 + 2, "one new input, one new output");
    assert_eq!(
        a.accessor_values(rotation.input_accessor, "t")
            .expect("decode"),
        shared
    );
    let edited = a.channels().expect("channels");
    assert_eq!(edited[1], rotation, "the sibling channel is untouched");
    assert_eq!(edited[0].track, f32_rounded(&track));
    let input = &a.document()["accessors"][edited[0].input_accessor];
    assert_eq!(input["min"][0].as_f64(), Some(0.0));
    assert_eq!(input["max"][0].as_f64(), Some(4.0f32 as f64));

    // The fixture's unknown extension holds no number that could be an
    // index, so it cannot refer to data: the old translation output (now
    // unused) is pruned; the shared time accessor stays for the rotation.
    let report = a.prune_unused();
    assert!(report.skipped_for.is_empty(), "{:?}", report.skipped_for);
    assert_eq!(accessor_count(&a), n0 + 1);
    let after = a.channels().expect("channels");
    assert_eq!(
        after[1].track, rotation.track,
        "the sibling channel plays the same"
    );

    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["edited.glb", "edited.gltf"] {
        let out = dir.path().join(name);
        a.save(&out, &SaveOptions::default()).expect("save");
        let r = validate(&out);
        assert_eq!(r.num_errors, 0, "{name}: {:?}", r.errors());
        assert_eq!(
            Asset::load(&out)
                .expect("reload")
                .channels()
                .expect("channels"),
            after
        );
    }
}

#[test]
fn prune_removes_orphans_renumbers_and_compacts() {
    let mut a = Asset::load(&fixture("cubic_path.glb")).expect("load");
    let old_len = a.buffer_len(0).expect("bin");
    let mut track = line_track(10, 5.0);
    track.interpolation = Interpolation::CubicSpline;
    track.values = (0..10)
        .flat_map(|i| [1.0, 0.0, 0.0, i as f64, 0.0, 0.0, 1.0, 0.0, 0.0])
        .collect();
    a.set_sampler_keys(0, 0, &track).expect("set");
    assert_eq!(a.buffer_len(0).expect("bin"), old_len + 10 * 4 + 30 * 12);
    let report = a.prune_unused();
    assert!(report.skipped_for.is_empty());
    assert_eq!(
        (report.accessors, report.buffer_views, report.buffers),
        (2, 2, 0)
    );
    assert_eq!(report.bytes as u64, old_len);
    // No dead bytes: the buffer is exactly the two new views.
    assert_eq!(a.buffer_len(0).expect("bin"), 10 * 4 + 30 * 12);
    let ch = a.channels().expect("channels");
    assert_eq!((ch[0].input_accessor, ch[0].output_accessor), (0, 1));
    assert_eq!(ch[0].track, f32_rounded(&track));
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("pruned.glb");
    a.save(&out, &SaveOptions::default()).expect("save");
    let r = validate(&out);
    assert_eq!(r.num_errors, 0, "{:?}", r.errors());
}

#[test]
fn prune_keeps_mesh_data_and_renumbers_it() {
    // embedded.gltf: the mesh accessors come first, the animation ones after.
    let mut a = Asset::load(&fixture("embedded.gltf")).expect("load");
    let pos_before = a.accessor_values(0, "p").expect("position");
    let rot_before = a.channels().expect("channels")[0].clone();
    let t = line_track(4, 2.5);
    a.set_sampler_keys(0, 1, &t).expect("translation");
    let report = a.prune_unused();
    // Old translation output (sparse, 3 views) goes; input stays (shared with rotation).
    assert_eq!(report.accessors, 1);
    assert_eq!(report.buffer_views, 3);
    let doc = a.document();
    let pos = doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .expect("pos") as usize;
    assert_eq!(a.accessor_values(pos, "p").expect("position"), pos_before);
    let ch = a.channels().expect("channels");
    assert_eq!(ch[0].track, rot_before.track);
    assert_eq!(ch[1].track, f32_rounded(&t));
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, embed) in [("p.gltf", true), ("p.glb", false)] {
        let out = dir.path().join(name);
        a.save(&out, &SaveOptions::default().with_buffers(storage(embed)))
            .expect("save");
        let r = validate(&out);
        assert_eq!(r.num_errors, 0, "{name}: {:?}", r.errors());
    }
}

#[test]
fn equal_times_share_one_new_input_accessor() {
    let mut a = Asset::load(&fixture("embedded.gltf")).expect("load");
    let times = vec![0.0, 1.0, 2.0];
    let rot = Track {
        times: times.clone(),
        width: 4,
        interpolation: Interpolation::Linear,
        values: [[0.0, 0.0, 0.0, 1.0]; 3].concat(),
    };
    let tr = Track {
        times,
        width: 3,
        interpolation: Interpolation::Step,
        values: vec![0.0; 9],
    };
    a.set_sampler_keys(0, 0, &rot).expect("rotation");
    a.set_sampler_keys(0, 1, &tr).expect("translation");
    let s = &a.document()["animations"][0]["samplers"];
    assert_eq!(s[0]["input"], s[1]["input"]);
    assert_ne!(s[0]["output"], s[1]["output"]);
    assert_eq!(s[1]["interpolation"], "STEP");
}

#[test]
fn bad_tracks_are_refused_without_change() {
    let mut a = Asset::load(&fixture("camera_path.gltf")).expect("load");
    let doc = a.document().clone();
    let mut t = line_track(5, 1.0);
    t.width = 4;
    assert!(
        a.set_sampler_keys(0, 0, &t).is_err(),
        "width 4 for a VEC3 output"
    );
    let mut t = line_track(5, 1.0);
    t.values.pop();
    assert!(a.set_sampler_keys(0, 0, &t).is_err(), "value count");
    let mut t = line_track(5, 1.0);
    t.times[2] = t.times[1];
    assert!(a.set_sampler_keys(0, 0, &t).is_err(), "non-increasing");
    let mut t = line_track(5, 1.0);
    t.times[1] = 1e-12; // rounds to a distinct f32, fine; now a collision in f32:
    t.times[2] = 1e-12 + 1e-20;
    assert!(
        a.set_sampler_keys(0, 0, &t).is_err(),
        "equal once rounded to f32"
    );
    let mut t = line_track(5, 1.0);
    t.values[7] = 1e300;
    let e = a.set_sampler_keys(0, 0, &t).expect_err("f32 overflow");
    // the message names the file, the sampler and the new key
    let msg = e.to_string();
    assert!(
        msg.contains("camera_path.gltf")
            && msg.contains("animations[0].samplers[0]")
            && msg.contains("new keys: value 7 (key 2)"),
        "{msg}"
    );
    assert!(
        a.set_sampler_keys(0, 9, &line_track(5, 1.0)).is_err(),
        "no such sampler"
    );
    assert!(
        a.set_sampler_keys(3, 0, &line_track(5, 1.0)).is_err(),
        "no such animation"
    );
    assert_eq!(a.document(), &doc);
    assert!(!a.is_edited());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any valid track written, saved in any container and read back
    /// equals the track rounded to f32; the input accessor's min/max are
    /// the exact first and last f32 time.
    #[test]
    fn written_keys_read_back_as_f32(
        steps in prop::collection::vec(1e-3f64..2.0, 1..40),
        start in 0.0f64..10.0,
        vals in prop::collection::vec(-1e4f64..1e4, 3 * 40 * 3),
        cubic in any::<bool>(),
        container in 0usize..3,
    ) {
        let mut times = vec![start];
        for s in &steps {
            let next = times[times.len() - 1] + s;
            times.push(next);
        }
        let per = if cubic { 3 } else { 1 };
        let track = Track {
            values: vals[..times.len() * 3 * per].to_vec(),
            times,
            width: 3,
            interpolation: if cubic { Interpolation::CubicSpline } else { Interpolation::Linear },
        };
        let mut a = Asset::load(&fixture("cubic_path.glb")).expect("load");
        a.set_sampler_keys(0, 0, &track).expect("set");
        a.prune_unused();
        let dir = tempfile::tempdir().expect("tempdir");
        let (name, embed) = [("o.glb", false), ("o.gltf", false), ("o.gltf", true)][container];
        let out = dir.path().join(name);
        a.save(&out, &SaveOptions::default().with_buffers(storage(embed))).expect("save");
        let b = Asset::load(&out).expect("reload");
        let ch = b.channels().expect("channels");
        prop_assert_eq!(&ch[0].track, &f32_rounded(&track));
        let input: &Value = &b.document()["accessors"][ch[0].input_accessor];
        prop_assert_eq!(input["min"][0].as_f64(), Some(track.times[0] as f32 as f64));
        prop_assert_eq!(input["max"][0].as_f64(), Some(*track.times.last().unwrap() as f32 as f64));
    }
}

#[test]
fn keys_go_to_a_new_buffer_when_none_holds_data() {
    // An asset whose only data is in accessors without buffer views.
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": [{}],
        "accessors": [
            {"componentType": 5126, "count": 2, "type": "SCALAR",
             "sparse": {"count": 1, "indices": {"bufferView": 0, "componentType": 5121},
                        "values": {"bufferView": 1}}},
            {"componentType": 5126, "count": 2, "type": "VEC3"}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": 1}, {"buffer": 0, "byteOffset": 4, "byteLength": 4}],
        "buffers": [{"byteLength": 8}],
        "animations": [{"samplers": [{"input": 0, "output": 1}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]
    });
    let mut a =
        Asset::from_slice(&serde_json::to_vec(&doc).expect("json"), None, "m").expect("load");
    assert!(a.buffer_len(0).is_none());
    a.set_sampler_keys(0, 0, &line_track(3, 1.0)).expect("set");
    assert!(
        a.buffer_len(0).is_none(),
        "the dataless buffer gains nothing"
    );
    assert_eq!(a.buffer_len(1), Some(3 * 4 + 9 * 4));
    assert_eq!(
        a.channels().expect("channels")[0].track,
        f32_rounded(&line_track(3, 1.0))
    );
}

#[test]
fn an_unknown_extension_that_may_hold_an_index_stops_pruning() {
    let text = std::fs::read_to_string(fixture("camera_path.gltf")).expect("read");
    let mut doc: serde_json::Value = serde_json::from_str(&text).expect("json");
    doc["nodes"][0]["extensions"]["VENDOR_fixture_note"]["accessor"] = serde_json::json!(1);
    let bytes = serde_json::to_vec(&doc).expect("json");
    let mut a = Asset::from_slice(&bytes, Some(&fixture("")), "indexed.gltf").expect("load");
    let n0 = accessor_count(&a);
    let translation = a.channels().expect("channels")[0].clone();
    a.set_sampler_keys(0, translation.info.sampler, &line_track(31, 4.0))
        .expect("set keys");
    let report = a.prune_unused();
    assert_eq!(report.skipped_for, vec!["VENDOR_fixture_note".to_string()]);
    assert_eq!(accessor_count(&a), n0 + 2, "nothing removed");
}
