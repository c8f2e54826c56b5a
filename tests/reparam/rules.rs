//! What `reparam` changes and what it leaves: one test per rule, each on a
//! small asset built for it (skinned rigs, rigs of an empty and a camera,
//! jitter at several coordinate magnitudes, corners, broken channels,
//! jumps, KHR_animation_pointer, --jobs).

use crate::common;

use common::{assert_valid, read_json, reparam_cli, validate, Gltf};
use gltf_pace::gltf_io::Asset;
use gltf_pace::track::{Interpolation, Track};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Uneven key times of the test paths, seconds.
pub(crate) const TIMES: [f64; 9] = [0.0, 0.2, 0.7, 0.8, 1.5, 1.6, 2.4, 2.6, 3.0];

/// A curved path keyed at [`TIMES`], `scale` units across, around `at`:
/// its keys are evenly spaced along it, so it plays at uneven speed.
pub(crate) fn curve(scale: f64, at: [f64; 3]) -> Vec<f64> {
    (0..TIMES.len())
        .flat_map(|k| {
            let t = 3.0 * k as f64 / (TIMES.len() - 1) as f64;
            let a = 1.3 * t;
            [
                at[0] + scale * a.cos(),
                at[1] + 0.2 * scale * t,
                at[2] + scale * a.sin(),
            ]
        })
        .collect()
}

/// Unit quaternions turning about y, one per key of [`TIMES`], through
/// `degrees` in all, unevenly.
pub(crate) fn turning(degrees: f64) -> Vec<f64> {
    TIMES
        .iter()
        .flat_map(|&t| {
            let half = 0.5 * degrees.to_radians() * (t / 3.0).powf(1.7);
            [0.0, half.sin(), 0.0, half.cos()]
        })
        .collect()
}

/// The report's channel entry of `animations[a].channels[c]`.
pub(crate) fn entry(report: &Value, a: usize, c: usize) -> Value {
    report["files"][0]["channels"]
        .as_array()
        .expect("channels")
        .iter()
        .find(|e| e["animation"] == a && e["channel"] == c)
        .unwrap_or_else(|| panic!("no entry for animations[{a}].channels[{c}]: {report}"))
        .clone()
}

/// Runs reparam on `input` into `dir/out.gltf` with `args` and a report;
/// returns (output, report, stdout).
pub(crate) fn run(dir: &Path, input: &Path, args: &[&str]) -> (PathBuf, Value, String) {
    let out = dir.join("out.gltf");
    let report = dir.join("report.json");
    let mut all = vec![
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let o = reparam_cli(&all);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (
        out,
        read_json(&report),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

/// The raw bytes and JSON of the input and output accessors of channel
/// `c` of animation `a` (what "byte-identical" compares).
fn sampler_bytes(path: &Path, a: usize, c: usize) -> Vec<(Value, Vec<u8>)> {
    let asset = Asset::load(path).expect("load");
    let doc = asset.document();
    let ch = &doc["animations"][a]["channels"][c];
    let s = &doc["animations"][a]["samplers"][ch["sampler"].as_u64().unwrap() as usize];
    ["input", "output"]
        .iter()
        .map(|k| {
            let acc = doc["accessors"][s[k].as_u64().unwrap() as usize].clone();
            let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
            let buf = asset
                .read_buffer(view["buffer"].as_u64().unwrap() as usize)
                .expect("read")
                .expect("data");
            let from = view["byteOffset"].as_u64().unwrap_or(0) as usize;
            let to = from + view["byteLength"].as_u64().unwrap() as usize;
            let mut a = acc.clone();
            a.as_object_mut().unwrap().remove("bufferView");
            (a, buf[from..to].to_vec())
        })
        .collect()
}

/// Asserts channel `c` of animation `a` is byte-identical in `input` and
/// `output`.
pub(crate) fn assert_unchanged(input: &Path, output: &Path, a: usize, c: usize) {
    assert_eq!(
        sampler_bytes(input, a, c),
        sampler_bytes(output, a, c),
        "animations[{a}].channels[{c}] changed"
    );
}

pub(crate) fn track(path: &Path, a: usize, c: usize) -> Track {
    let asset = Asset::load(path).expect("load");
    let info = asset
        .channel_infos()
        .expect("infos")
        .into_iter()
        .find(|i| i.animation == a && i.channel == c)
        .expect("channel");
    asset.decode_channel(&info).expect("decode").track
}

/// The value a glTF player shows at `t` (LINEAR: lerp, or slerp for
/// width 4; STEP holds).
pub(crate) fn play(track: &Track, t: f64) -> Vec<f64> {
    let n = track.len();
    if t <= track.times[0] {
        return track.key_value(0).to_vec();
    }
    if t >= track.times[n - 1] {
        return track.key_value(n - 1).to_vec();
    }
    let k = track.times.partition_point(|&x| x <= t) - 1;
    let u = (t - track.times[k]) / (track.times[k + 1] - track.times[k]);
    let (a, b) = (track.key_value(k), track.key_value(k + 1));
    assert_eq!(track.interpolation, Interpolation::Linear);
    if track.width == 4 {
        let dot: f64 = (0..4).map(|c| a[c] * b[c]).sum();
        let s = if dot < 0.0 { -1.0 } else { 1.0 };
        let th = (dot * s).clamp(-1.0, 1.0).acos();
        let (wa, wb) = if th < 1e-9 {
            (1.0 - u, u)
        } else {
            (((1.0 - u) * th).sin() / th.sin(), (u * th).sin() / th.sin())
        };
        return (0..4).map(|c| wa * a[c] + wb * s * b[c]).collect();
    }
    (0..track.width).map(|c| a[c] + (b[c] - a[c]) * u).collect()
}

/// The output time at which the played LINEAR `track` passes nearest to
/// `p`.
pub(crate) fn time_at_point(track: &Track, p: [f64; 3]) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    for k in 0..track.len() - 1 {
        let (a, b) = (track.key_value(k), track.key_value(k + 1));
        let ab: Vec<f64> = (0..3).map(|c| b[c] - a[c]).collect();
        let l2: f64 = ab.iter().map(|x| x * x).sum();
        let u = if l2 > 0.0 {
            ((0..3).map(|c| (p[c] - a[c]) * ab[c]).sum::<f64>() / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d: f64 = (0..3)
            .map(|c| (a[c] + u * ab[c] - p[c]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d < best.0 {
            let (t0, t1) = (track.times[k], track.times[k + 1]);
            best = (d, t0 + u * (t1 - t0));
        }
    }
    best.1
}

/// The angle between two unit quaternions, degrees.
pub(crate) fn angle(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = (0..4).map(|c| a[c] * b[c]).sum();
    2.0 * dot.abs().min(1.0).acos().to_degrees()
}

#[test]
fn skin_joints_are_left_unless_joints_or_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let camera = g.node("Camera", &[], true);
    let toe = 3;
    let hips = g.node("Hips", &[], false); // 1, joint
    g.doc["nodes"][hips]["children"] = json!([toe]);
    let armature = g.node("Armature", &[hips], true); // 2, above the joint
    assert_eq!(g.node("Toe", &[], false), toe); // an end bone not listed
    let spine = g.node("Spine", &[], false); // 4, joint of skin 1
    let rig = g.node("Rig", &[spine], false); // 5, its armature
    let vehicle = g.node("Vehicle", &[rig], true); // 6, carries a skeleton
    g.doc["skins"] = json!([{"joints": [hips]}, {"joints": [spine]}]);
    for (n, at) in [
        (camera, [0.0, 0.0, 0.0]),
        (hips, [0.0, 1.0, 0.0]),
        (armature, [5.0, 0.0, 0.0]),
        (toe, [0.0, 0.1, 0.3]),
        (vehicle, [9.0, 0.0, 0.0]),
    ] {
        g.node_channel(0, n, "translation", (&TIMES, &curve(2.0, at)), "LINEAR");
    }
    g.node_channel(0, spine, "rotation", (&TIMES, &turning(40.0)), "LINEAR");
    let input = g.write(dir.path(), "rig.gltf");
    // channels: 0 camera, 1 hips, 2 armature, 3 toe, 4 vehicle, 5 spine
    let (out, report, stdout) = run(dir.path(), &input, &[]);
    assert_eq!(entry(&report, 0, 0)["status"], "retimed");
    for c in 1..5 {
        let e = entry(&report, 0, c);
        assert_eq!(
            (e["status"].as_str(), e["reason"].as_str()),
            (Some("left"), Some("joint")),
            "channel {c}: {e}"
        );
    }
    for c in 1..6 {
        assert_unchanged(&input, &out, 0, c);
    }
    let note = |c: usize| {
        entry(&report, 0, c)["notes"][0]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert!(note(4).contains("carries an animated skeleton"));
    // the command line names the flag that re-times them
    assert!(note(1).ends_with("(--joints re-times it)"), "{}", note(1));
    assert!(note(4).ends_with("(--joints re-times it and warps the skeleton with it)"));
    // the library names the option as a type, and no flag
    let mut asset = gltf_pace::gltf_io::Asset::load(&input).unwrap();
    let typed = gltf_pace::reparam(&mut asset, &Default::default()).unwrap();
    let hints: Vec<_> = typed.channels.iter().map(|c| c.hint).collect();
    use gltf_pace::reparam::Hint;
    let (j, s) = (Some(Hint::Joints), Some(Hint::JointsAndSkeleton));
    assert_eq!(hints, [None, j, j, j, s]);
    assert!(typed
        .channels
        .iter()
        .flat_map(|c| &c.notes)
        .all(|n| !n.contains("--")));
    assert!(stdout.contains("4 left (joint 4)"), "{stdout}");
    // --joints: none is left as a joint, and the vehicle's skeleton is
    // warped with it
    let (_, report, _) = run(dir.path(), &input, &["--joints"]);
    for c in 0..5 {
        assert_ne!(entry(&report, 0, c)["reason"], "joint", "{c}");
    }
    let vehicle_entry = entry(&report, 0, 4);
    assert_eq!(vehicle_entry["status"], "retimed");
    assert_eq!(
        vehicle_entry["descendants"],
        json!(["animations[0].channels[5]"])
    );
    // a joint named with --node is selected, and what hangs on it follows
    let (_, report, _) = run(dir.path(), &input, &["--node", "Hips"]);
    let hips_entry = entry(&report, 0, 1);
    assert_eq!(hips_entry["status"], "retimed", "{hips_entry}");
    assert_eq!(
        hips_entry["descendants"],
        json!(["animations[0].channels[3]"])
    );
}

#[test]
fn a_rig_moves_in_step_with_the_node_that_is_re_timed() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let cam = g.node("Cam", &[], false);
    let drone = g.node("Drone", &[], false);
    let dolly = g.node("Dolly", &[cam, drone], true);
    g.doc["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]);
    g.doc["nodes"][cam]["camera"] = json!(0);
    let path = curve(3.0, [0.0, 0.0, 0.0]);
    g.node_channel(0, dolly, "translation", (&TIMES, &path), "LINEAR");
    let turn = turning(90.0);
    g.node_channel(0, cam, "rotation", (&TIMES, &turn), "LINEAR");
    g.node_channel(
        0,
        drone,
        "translation",
        (&TIMES, &curve(0.5, [0.0, 2.0, 0.0])),
        "LINEAR",
    );
    let input = g.write(dir.path(), "dolly.gltf");
    let (out, report, _) = run(dir.path(), &input, &[]);
    let dolly_entry = entry(&report, 0, 0);
    assert_eq!(dolly_entry["status"], "retimed");
    assert_eq!(
        dolly_entry["descendants"],
        json!(["animations[0].channels[1]"])
    );
    // the drone is re-timed itself, in its parent's space
    let drone_entry = entry(&report, 0, 2);
    assert_eq!(drone_entry["status"], "retimed");
    assert!(drone_entry["notes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n.as_str().unwrap().contains("not in the world")));
    // where the dolly passes each of its keys, the camera looks where it
    // looked at that key
    let moved = track(&out, 0, 0);
    let cam_out = track(&out, 0, 1);
    let cam_in = track(&input, 0, 1);
    let (mut synced, mut unsynced) = (0.0f64, 0.0f64);
    for (k, &t) in TIMES.iter().enumerate() {
        let p = [path[3 * k], path[3 * k + 1], path[3 * k + 2]];
        let tau = time_at_point(&moved, p);
        let want = play(&cam_in, t);
        synced = synced.max(angle(&play(&cam_out, tau), &want));
        unsynced = unsynced.max(angle(&play(&cam_in, tau), &want));
    }
    assert!(synced < 0.05, "camera {synced}° off its keys");
    assert!(
        unsynced > 2.0,
        "the test rig must need warping ({unsynced}°)"
    );
    assert_valid(&[out]);
    // --siblings keep leaves the camera as it was
    let (out, report, _) = run(dir.path(), &input, &["--siblings", "keep"]);
    assert_eq!(entry(&report, 0, 0)["descendants"], json!([]));
    assert_unchanged(&input, &out, 0, 1);
}

#[test]
fn jitter_below_the_f32_floor_is_left_at_every_magnitude() {
    let dir = tempfile::tempdir().unwrap();
    for magnitude in [1e-3, 1e-1, 1.0, 1e2, 1e4] {
        let step = {
            let f = magnitude as f32;
            f64::from(f32::from_bits(f.to_bits() + 1) - f)
        };
        let mut g = Gltf::new();
        let noisy = g.node("Noisy", &[], true);
        let flip = g.node("Flip", &[], true);
        let mover = g.node("Mover", &[], true);
        // noise of up to 100 steps on a point near `magnitude`
        let noise: Vec<f64> = (0..TIMES.len() * 3)
            .map(|i| magnitude + step * ((i * 37 % 101) as f64))
            .collect();
        g.node_channel(0, noisy, "translation", (&TIMES, &noise), "LINEAR");
        // 40 flips between two adjacent f32 values: length 40 steps, extent 1
        let times: Vec<f64> = (0..41).map(|i| i as f64 * 0.05).collect();
        let flips: Vec<f64> = (0..41)
            .flat_map(|i| [magnitude + step * (i % 2) as f64, magnitude, magnitude])
            .collect();
        g.node_channel(0, flip, "translation", (&times, &flips), "LINEAR");
        // a motion of 1e5 steps is a path
        let path = curve(1e5 * step, [magnitude; 3]);
        g.node_channel(0, mover, "translation", (&TIMES, &path), "LINEAR");
        let input = g.write(dir.path(), "jitter.gltf");
        let (out, report, _) = run(dir.path(), &input, &[]);
        for c in [0, 1] {
            let e = entry(&report, 0, c);
            assert_eq!(e["reason"], "jitter", "{magnitude}: {e}");
            assert_unchanged(&input, &out, 0, c);
        }
        let note = entry(&report, 0, 1)["notes"][0]
            .as_str()
            .unwrap()
            .to_string();
        assert!(note.contains("(1 f32 steps"), "{note}");
        let e = entry(&report, 0, 2);
        assert_ne!(e["reason"], "jitter", "{magnitude}: {e}");
    }
}

#[test]
fn a_channel_is_never_played_worse_than_it_came() {
    // a straight move keyed evenly plays at exactly constant speed (its
    // f32 keys happen to keep their chords equal); new keys at 30 fps would
    // play 4.3e-6 off it, within 1e-3, but worse
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let n = g.node("Even", &[], true);
    let d = [0.36, 0.48, 0.8];
    let keys: Vec<f64> = (0..3)
        .flat_map(|k| d.map(|c| 100.0 + 3.7 * k as f64 * c))
        .collect();
    g.node_channel(0, n, "translation", (&[0.0, 1.0, 2.0], &keys), "LINEAR");
    let input = g.write(dir.path(), "even.gltf");
    let (out, report, _) = run(dir.path(), &input, &[]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["reason"], "no_improvement", "{e}");
    assert_eq!(e["moving_speed_dev_before"], 0.0);
    let note = e["notes"][0].as_str().unwrap();
    assert!(note.contains("its input plays 0.00e0: worse"), "{note}");
    assert_unchanged(&input, &out, 0, 0);
}

#[test]
fn path_dev_reports_how_far_smoothing_moves_a_corner() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let n = g.node("L", &[], true);
    let keys = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0];
    g.node_channel(0, n, "translation", (&[0.0, 1.0, 3.0], &keys), "LINEAR");
    let input = g.write(dir.path(), "l.gltf");
    let (_, report, stdout) = run(dir.path(), &input, &[]);
    let dev = entry(&report, 0, 0)["path_dev"].as_f64().expect("path_dev");
    // centripetal Catmull-Rom swings 0.074 past the corner of 2 units
    assert!((0.03..0.045).contains(&dev), "{dev}");
    assert!(
        stdout.contains("warning: animations[0].channels[0] (node 'L')")
            && stdout.contains("--spline linear keeps the keyed shape"),
        "{stdout}"
    );
    let (out, report, stdout) = run(dir.path(), &input, &["--spline", "linear"]);
    let e = entry(&report, 0, 0);
    assert!(e["path_dev"].as_f64().unwrap() < 1e-4, "{e}");
    assert!(e["moving_speed_dev_after"].as_f64().unwrap() < 1e-4, "{e}");
    assert!(!stdout.contains("warning"), "{stdout}");
    // the corner is a key of the output
    let t = track(&out, 0, 0);
    assert!((0..t.len()).any(|k| t.key_value(k) == [1.0, 0.0, 0.0]));
}

#[test]
fn a_broken_channel_is_left_with_a_warning_and_the_file_goes_through() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let names = ["Camera", "Nan", "Empty", "Back", "Typed", "Lost", "OwnNan"];
    let nodes: Vec<usize> = names.iter().map(|n| g.node(n, &[], true)).collect();
    let path = curve(2.0, [0.0, 0.0, 0.0]);
    // 0: a good camera path
    g.node_channel(0, nodes[0], "translation", (&TIMES, &path), "LINEAR");
    // 1: a rotation with a NaN
    let mut q = turning(30.0);
    q[5] = f64::NAN;
    g.node_channel(0, nodes[1], "rotation", (&TIMES, &q), "LINEAR");
    // 2: a translation whose output has 0 elements
    g.node_channel(0, nodes[2], "translation", (&TIMES, &path), "LINEAR");
    // 3: times going back
    let mut back = TIMES;
    back.swap(3, 4);
    g.node_channel(0, nodes[3], "translation", (&back, &path), "LINEAR");
    // 4: a scale with a SCALAR output
    g.channel(
        0,
        json!({"node": nodes[4], "path": "scale"}),
        (&TIMES, &TIMES, "SCALAR"),
        "LINEAR",
    );
    // 5: a sampler out of range (set below)
    g.node_channel(0, nodes[5], "translation", (&TIMES, &path), "LINEAR");
    // 6 and 7: a path whose own rotation is broken
    g.node_channel(0, nodes[6], "translation", (&TIMES, &path), "LINEAR");
    g.node_channel(0, nodes[6], "rotation", (&TIMES, &q), "LINEAR");
    let out_acc = g.doc["animations"][0]["samplers"][2]["output"].clone();
    let input = g.write(dir.path(), "broken.gltf");
    let mut doc = read_json(&input);
    doc["accessors"][out_acc.as_u64().unwrap() as usize]["count"] = json!(0);
    doc["animations"][0]["channels"][5]["sampler"] = json!(99);
    std::fs::write(&input, serde_json::to_vec(&doc).unwrap()).unwrap();
    let (out, report, stdout) = run(dir.path(), &input, &[]);
    assert_eq!(entry(&report, 0, 0)["status"], "retimed");
    for (c, place) in [
        (1, "animations[0].samplers[1].output"),
        (2, "animations[0].samplers[2].output: accessor"),
        (3, "animations[0].samplers[3].input"),
        (4, "animations[0].samplers[4].output"),
        (5, "animations[0].channels[5].sampler"),
        (7, "animations[0].samplers[7].output"),
    ] {
        assert!(stdout.contains(place), "{place}: {stdout}");
        if c != 5 {
            assert_unchanged(&input, &out, 0, c);
        }
    }
    for c in [2, 3, 6] {
        assert_eq!(entry(&report, 0, c)["reason"], "fault", "{c}");
    }
    assert_unchanged(&input, &out, 0, 6);
    // the output keeps the input's faults and gains none
    let codes = |p: &Path| -> std::collections::BTreeSet<String> {
        validate(p)
            .errors()
            .iter()
            .map(|m| m["code"].as_str().unwrap().to_string())
            .collect()
    };
    assert!(codes(&out).is_subset(&codes(&input)));
    // --strict: an error naming the place, nothing written
    let strict_out = dir.path().join("strict.gltf");
    let o = reparam_cli(&[
        input.to_str().unwrap(),
        "-o",
        strict_out.to_str().unwrap(),
        "--strict",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("broken.gltf") && err.contains("animations[0]"),
        "{err}"
    );
    assert!(!strict_out.exists());
}

#[test]
fn a_jump_is_kept_and_each_side_is_re_timed_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let n = g.node("Cut", &[], true);
    let times = [0.0, 0.3, 1.0, 1.0, 1.2, 2.0];
    let keys = [
        0.0, 0.0, 0.0, 1.0, 0.2, 0.0, 3.0, 0.0, 0.0, // before the cut
        10.0, 0.0, 0.0, 10.5, 1.0, 0.0, 12.0, 1.0, 0.0, // after it
    ];
    g.node_channel(0, n, "translation", (&times, &keys), "LINEAR");
    let quats: Vec<f64> = (0..6)
        .flat_map(|k| {
            let h = 0.1 * k as f64 + if k >= 3 { 0.5 } else { 0.0 };
            [0.0, f64::sin(h), 0.0, f64::cos(h)]
        })
        .collect();
    g.node_channel(0, n, "rotation", (&times, &quats), "LINEAR");
    let input = g.write(dir.path(), "cut.gltf");
    let (out, report, _) = run(dir.path(), &input, &[]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "retimed", "{e}");
    // the whole channel as played: each side keeps its 1 s, so the speed
    // steps at the cut (2.7 to 3.0 units/s), which the report says, with
    // the cause
    let moving = e["moving_speed_dev_after"].as_f64().unwrap();
    assert!(moving > 0.03 && moving < 0.1, "{e}");
    let missed = e["missed"].to_string();
    assert!(missed.contains("jump(s) keep their times"), "{e}");
    let played = common::played::translation(&out, 0, n);
    let (_, whole) = common::played::speed_devs(&played);
    assert!((whole / moving - 1.0).abs() < 1e-6, "{whole} {moving}");
    for (a, b) in [(0.0, 1.0), (1.0, 2.0)] {
        let (_, dev) = common::played::speed_devs_between(&played, a, b);
        assert!(dev < 1e-4, "the piece from {a} s to {b} s: {dev}");
    }
    for c in [0, 1] {
        let t = track(&out, 0, c);
        assert!(
            t.times.windows(2).all(|w| w[1] > w[0]),
            "{c}: times increase"
        );
        // the key at the cut, and the next f32 time after it
        let k = t
            .times
            .iter()
            .position(|&x| x == 1.0)
            .expect("a key at the cut");
        assert_eq!(
            t.times[k + 1],
            f64::from(f32::from_bits(1.0f32.to_bits() + 1))
        );
        let (before, after) = (t.key_value(k), t.key_value(k + 1));
        let want = |i: usize| {
            if c == 0 {
                keys[3 * i..3 * i + 3].to_vec()
            } else {
                quats[4 * i..4 * i + 4].to_vec()
            }
        };
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
        assert!(
            close(before, &want(2)) && close(after, &want(3)),
            "{c}: {before:?} {after:?}"
        );
    }
    // the input's repeated time is a validator error; the output has none
    let codes: Vec<String> = validate(&input)
        .errors()
        .iter()
        .map(|m| m["code"].as_str().unwrap().to_string())
        .collect();
    assert!(
        !common::oracle("gltf-validator") || codes.iter().any(|c| c.contains("NON_INCREASING")),
        "{codes:?}"
    );
    assert_valid(&[out]);
}

#[test]
fn a_missing_image_is_kept_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let n = g.node("Box", &[], true);
    g.node_channel(
        0,
        n,
        "translation",
        (&TIMES, &curve(1.0, [0.0; 3])),
        "LINEAR",
    );
    g.doc["images"] = json!([{"uri": "missing.png"}]);
    let input = g.write(dir.path(), "img.gltf");
    let (out, report, stdout) = run(dir.path(), &input, &[]);
    assert!(
        stdout.contains("warning: ") && stdout.contains("images[0].uri"),
        "{stdout}"
    );
    assert_eq!(entry(&report, 0, 0)["status"], "retimed");
    assert_eq!(read_json(&out)["images"][0]["uri"], "missing.png");
}

#[test]
fn animation_pointer_paths_are_re_timed_with_the_zoom_in_step() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let cam = g.node("Cam", &[], true);
    g.doc["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]);
    g.doc["nodes"][cam]["camera"] = json!(0);
    g.doc["extensionsUsed"] = json!(["KHR_animation_pointer"]);
    let pointer = |p: &str| json!({"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": p}}});
    let path = curve(3.0, [0.0, 0.0, 0.0]);
    g.channel(
        0,
        pointer("/nodes/0/translation"),
        (&TIMES, &path, "VEC3"),
        "LINEAR",
    );
    let zoom: Vec<f64> = TIMES.iter().map(|t| 0.9 - 0.1 * t * t).collect();
    g.channel(
        0,
        pointer("/cameras/0/perspective/yfov"),
        (&TIMES, &zoom, "SCALAR"),
        "LINEAR",
    );
    g.channel(
        0,
        pointer("/materials/0/alphaCutoff"),
        (&TIMES, &zoom, "SCALAR"),
        "LINEAR",
    );
    // a light the camera node carries dims along the path
    g.doc["extensionsUsed"] = json!(["KHR_animation_pointer", "KHR_lights_punctual"]);
    g.doc["extensions"] = json!({"KHR_lights_punctual": {"lights": [{"type": "point"}]}});
    g.doc["nodes"][cam]["extensions"] = json!({"KHR_lights_punctual": {"light": 0}});
    let dim = pointer("/extensions/KHR_lights_punctual/lights/0/intensity");
    g.channel(0, dim, (&TIMES, &zoom, "SCALAR"), "LINEAR");
    let input = g.write(dir.path(), "pointer.gltf");
    let (out, report, _) = run(dir.path(), &input, &[]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "retimed", "{e}");
    assert!(e["moving_speed_dev_after"].as_f64().unwrap() < 1e-4, "{e}");
    assert_eq!(
        e["siblings"],
        json!(["animations[0].channels[1]", "animations[0].channels[3]"])
    );
    // the zoom at each key of the path is the zoom keyed there
    let moved = track(&out, 0, 0);
    let zoom_out = track(&out, 0, 1);
    for (k, &z) in zoom.iter().enumerate() {
        let tau = time_at_point(&moved, [path[3 * k], path[3 * k + 1], path[3 * k + 2]]);
        let got = play(&zoom_out, tau)[0];
        assert!((got - z).abs() < 1e-4, "key {k}: yfov {got} against {z}");
    }
    // a pointer to something else is left
    assert_unchanged(&input, &out, 0, 2);
}

#[test]
fn jobs_are_capped_and_zero_means_one_per_core() {
    let dir = tempfile::tempdir().unwrap();
    let inputs: Vec<PathBuf> = (0..24)
        .map(|i| {
            let mut g = Gltf::new();
            let n = g.node("Box", &[], true);
            g.node_channel(
                0,
                n,
                "translation",
                (&TIMES, &curve(1.0 + i as f64, [0.0; 3])),
                "LINEAR",
            );
            g.write(dir.path(), &format!("in{i}.gltf"))
        })
        .collect();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for jobs in ["100000", "0"] {
        let out = dir.path().join(format!("out{jobs}"));
        let mut child = common::bin()
            .arg("reparam")
            .args(&inputs)
            .args(["--out-dir", out.to_str().unwrap(), "--jobs", jobs, "-q"])
            .spawn()
            .expect("spawn");
        let mut most = 0;
        loop {
            if let Some(status) = child.try_wait().expect("wait") {
                assert!(status.success(), "--jobs {jobs}");
                break;
            }
            let status = std::fs::read_to_string(format!("/proc/{}/status", child.id()));
            if let Some(n) = status.ok().and_then(|s| {
                s.lines().find_map(|l| {
                    l.strip_prefix("Threads:")
                        .map(|v| v.trim().parse::<usize>().unwrap_or(0))
                })
            }) {
                most = most.max(n);
            }
        }
        assert!(
            most <= 6 * cores + 2,
            "--jobs {jobs}: {most} threads on {cores} cores"
        );
        let written = std::fs::read_dir(&out)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension() == Some("gltf".as_ref()))
            .count();
        assert_eq!(written, 24);
    }
}

#[test]
fn a_channel_spanning_years_is_a_fault_not_unbounded_work() {
    let dir = tempfile::tempdir().unwrap();
    for span in [3e30, 3e6] {
        let mut g = Gltf::new();
        let n = g.node("Far", &[], true);
        let keys = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 2.0, 1.0, 0.0];
        let times = [0.0, span / 30.0, span / 1.5, span];
        g.node_channel(0, n, "translation", (&times, &keys), "LINEAR");
        let input = g.write(dir.path(), "far.gltf");
        let (out, report, stdout) = run(dir.path(), &input, &[]);
        let e = entry(&report, 0, 0);
        assert_eq!(e["reason"], "fault", "{e}");
        assert!(
            stdout.contains("more than the limit of 3000000 keys per channel"),
            "{stdout}"
        );
        assert!(
            stdout.contains("1 channel needs more keys than --max-keys allows"),
            "{stdout}"
        );
        assert!(
            e["notes"][0]
                .as_str()
                .unwrap()
                .ends_with("(--max-keys raises the limit)"),
            "{e}"
        );
        assert_unchanged(&input, &out, 0, 0);
        let o = reparam_cli(&[
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--strict",
        ]);
        assert_eq!(o.status.code(), Some(1));
    }
    // a key count beyond the limit is refused before anything is read
    let o = reparam_cli(&["missing.gltf", "-o", "x.glb", "--samples", "100000000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--max-keys"));
}
