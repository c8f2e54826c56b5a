//! `gltf-pace reparam` end to end: outputs validated by the Khronos
//! glTF-Validator, measured by playing them (the README's measures, and
//! three.js as an independent player), exit statuses and batch behaviour.

use crate::common;

use base64::Engine as _;
use common::{assert_valid, bin, fixture, play_translations};
use glam::DVec3;
use gltf_pace::ease::EaseSpec;
use gltf_pace::emit::Timing;
use gltf_pace::gltf_io::Asset;
use gltf_pace::metrics::{ease_err, keys_off, speed_stats};
use gltf_pace::reparam::{reparam, ChannelReport, Miss, MissCause, Options, Reason, Status};
use gltf_pace::track::{Interpolation, TargetPath, Track};
use std::path::{Path, PathBuf};

/// Key times of the generated helix: uneven, so the input speed jumps.
const HELIX_TIMES: [f64; 14] = [
    0.0, 0.15, 0.5, 0.6, 1.1, 1.4, 1.45, 2.0, 2.6, 2.7, 3.1, 3.5, 3.9, 4.0,
];

fn helix_point(t: f64) -> DVec3 {
    // a smooth camera path: a rising helix, keyed at uneven times along it
    let a = 1.4 * t;
    DVec3::new(3.0 * a.cos(), 0.5 * t, 3.0 * a.sin())
}

/// Writes `name` (a .gltf with a data: URI buffer) with a camera node
/// whose LINEAR translation and rotation channels share one time accessor.
/// With `tangents` the translation is CUBICSPLINE (in = out tangent, per
/// second).
fn write_camera(
    dir: &Path,
    name: &str,
    (times, points, tangents): (&[f64], &[DVec3], Option<&[DVec3]>),
    quats: &[[f64; 4]],
) -> PathBuf {
    let n = times.len();
    let mut bytes: Vec<u8> = Vec::new();
    for &t in times {
        bytes.extend((t as f32).to_le_bytes());
    }
    for (i, p) in points.iter().enumerate() {
        let elements = match tangents {
            Some(m) => vec![m[i], *p, m[i]],
            None => vec![*p],
        };
        for e in elements {
            for c in [e.x, e.y, e.z] {
                bytes.extend((c as f32).to_le_bytes());
            }
        }
    }
    for q in quats {
        for c in q {
            bytes.extend((*c as f32).to_le_bytes());
        }
    }
    let per_key = if tangents.is_some() { 3 } else { 1 };
    let (lt, lp, lr) = (4 * n, 12 * n * per_key, 16 * n);
    let (t0, t1) = (times[0] as f32, times[n - 1] as f32);
    let interpolation = if tangents.is_some() {
        "CUBICSPLINE"
    } else {
        "LINEAR"
    };
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Cam", "camera": 0}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        "buffers": [{"byteLength": bytes.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes))}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": lt},
            {"buffer": 0, "byteOffset": lt, "byteLength": lp},
            {"buffer": 0, "byteOffset": lt + lp, "byteLength": lr}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "SCALAR", "min": [t0], "max": [t1]},
            {"bufferView": 1, "componentType": 5126, "count": n * per_key, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC4"}
        ],
        "animations": [{"name": "Fly", "samplers": [
            {"input": 0, "output": 1, "interpolation": interpolation},
            {"input": 0, "output": 2, "interpolation": "LINEAR"}
        ], "channels": [
            {"sampler": 0, "target": {"node": 0, "path": "translation"}},
            {"sampler": 1, "target": {"node": 0, "path": "rotation"}}
        ]}]
    });
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

/// Writes a .gltf (data: URI buffer) with a camera node whose LINEAR
/// translation is keyed unevenly on a helix, and a rotation channel that
/// shares its time accessor.
fn write_helix(dir: &Path) -> PathBuf {
    // uneven spacing in distance too: warp the curve parameter
    let points: Vec<DVec3> = HELIX_TIMES
        .iter()
        .map(|&t| helix_point(t * t / 4.0 * 1.2 + 0.2 * t))
        .collect();
    let quats: Vec<[f64; 4]> = (0..HELIX_TIMES.len())
        .map(|i| {
            let half = 0.1 * i as f64;
            [0.0, half.sin(), 0.0, half.cos()]
        })
        .collect();
    write_camera(dir, "helix.gltf", (&HELIX_TIMES, &points, None), &quats)
}

fn translation(path: &Path) -> Track {
    let asset = Asset::load(path).unwrap();
    asset
        .channels()
        .unwrap()
        .into_iter()
        .find(|c| c.info.target == Some(TargetPath::Translation))
        .expect("a translation channel")
        .track
}

/// The report of the first translation channel of `input` re-timed with
/// `opts` (the library, no file written).
fn first_channel(input: &Path, opts: &Options) -> ChannelReport {
    let mut asset = Asset::load(input).unwrap();
    reparam(&mut asset, opts).unwrap().channels.remove(0)
}

/// The JSON document in `path`.
fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn run(args: &[&str]) -> std::process::Output {
    bin()
        .arg("reparam")
        .args(args)
        .output()
        .expect("run gltf-pace")
}

/// A semicircle of radius 3 about x = 500, keyed at 9 uneven times over
/// 100 s: at 30 keys/s a chord is 3e-3, and one f32 step of its
/// coordinates 6e-5 (CUBICSPLINE output misses 3e-4 by that floor).
pub(super) fn coarse_semicircle(dir: &Path) -> PathBuf {
    let times = [0.0, 1.0, 2.0, 3.0, 60.0, 70.0, 80.0, 90.0, 100.0];
    let points: Vec<DVec3> = (0..9)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 8.0;
            DVec3::new(500.0 + 3.0 * a.cos(), 3.0 * a.sin(), 0.0)
        })
        .collect();
    write_camera(
        dir,
        "far.gltf",
        (&times, &points, None),
        &[[0.0, 0.0, 0.0, 1.0]; 9],
    )
}

#[test]
fn helix_linear_and_cubic_meet_the_speed_targets_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_helix(dir.path());
    let input_track = translation(&input);
    let before = speed_stats(&input_track).unwrap();
    assert!(
        before.speed_dev > 0.5,
        "the generated input is uneven: {}",
        before.speed_dev
    );
    let keys = input_track.points().unwrap();
    let mut outputs = Vec::new();
    // LINEAR is chord-equalized to float precision; on this deliberately
    // sparse, sharply bending path a 30 fps chord would cut an input key
    // by its sagitta, so those keys become keys of the output too.
    // CUBICSPLINE keys sit on every input key (keys_off 0) and are refined
    // where one Hermite cannot follow the re-timed curve.
    for (emit, ext, bound, off_bound) in
        [("linear", "glb", 1e-4, 1e-4), ("cubic", "gltf", 3e-4, 1e-4)]
    {
        let out = dir.path().join(format!("out_{emit}.{ext}"));
        let o = run(&[
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--emit",
            emit,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let tr = translation(&out);
        let st = speed_stats(&tr).unwrap();
        let off = keys_off(&tr, &keys).unwrap();
        eprintln!(
            "helix {emit}: speed_dev {:.3e} keys_off {:.3e} keys {}",
            st.speed_dev,
            off,
            tr.len()
        );
        assert!(st.speed_dev <= bound, "{emit}: speed_dev {}", st.speed_dev);
        assert!(off <= off_bound, "{emit}: keys_off {off}");
        assert_eq!(tr.times[0], 0.0);
        assert_eq!(*tr.times.last().unwrap(), 4.0);
        if emit == "linear" {
            // keys at exact multiples of 1/30 s (as f32) plus the end, and
            // at input keys' points; a grid time within the march's gap of
            // such a key is left out
            let pts = tr.points().unwrap();
            let grid: Vec<f64> = (0..120).map(|k| (k as f64 / 30.0) as f32 as f64).collect();
            let mut extra = Vec::new();
            for (k, &t) in tr.times.iter().enumerate().take(tr.len() - 1) {
                if !grid.contains(&t) {
                    let at_key = keys.iter().any(|q| (*q - pts[k]).length() <= 1e-6);
                    assert!(
                        at_key,
                        "key {k} at {t} s is neither on the grid nor an input key"
                    );
                    extra.push(t);
                }
            }
            // (the widest gap the march leaves beside a fixed key: 0.6 of
            // a frame, its hysteresis's upper bound)
            let gap = 0.6 / 30.0;
            for &g in &grid {
                let near = extra.iter().any(|&e| (e - g).abs() <= gap);
                assert!(near || tr.times.contains(&g), "grid time {g} s missing");
            }
            assert!(!extra.is_empty() && extra.len() <= keys.len());
        }
        assert_eq!(
            tr.interpolation,
            if emit == "linear" {
                Interpolation::Linear
            } else {
                Interpolation::CubicSpline
            }
        );
        outputs.push(out);
    }
    assert_valid(&outputs);
}

#[test]
fn three_js_plays_the_output_at_constant_speed() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_helix(dir.path());
    let mut outs = Vec::new();
    for emit in ["linear", "cubic"] {
        let out = dir.path().join(format!("three_{emit}.glb"));
        let o = run(&[
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--emit",
            emit,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outs.push(out);
    }
    // 4801 samples: every 1/1200 s, so no sample interval straddles a
    // LINEAR key (a secant across a corner is shorter than the played
    // path), and a secant across a tight CUBICSPLINE bend is within
    // (curvature × step)² / 24 of the arc
    let Some(played) = play_translations(4801, &outs) else {
        return;
    };
    for (file, tracks) in outs.iter().zip(&played) {
        let t = &tracks[0];
        let p = |i: usize| DVec3::new(t.values[3 * i], t.values[3 * i + 1], t.values[3 * i + 2]);
        // LINEAR keys at input keys sit off that sampling: an interval
        // that straddles one (by more than the f32 rounding of grid key
        // times, 1e-6 s) measures a secant across a turn, not a speed
        let written = translation(file);
        let straddles = |i: usize| {
            written.interpolation == Interpolation::Linear
                && written
                    .times
                    .iter()
                    .any(|&k| k > t.times[i] + 1e-6 && k < t.times[i + 1] - 1e-6)
        };
        let speeds: Vec<f64> = (0..t.times.len() - 1)
            .filter(|&i| !straddles(i))
            .map(|i| (p(i + 1) - p(i)).length() / (t.times[i + 1] - t.times[i]))
            .collect();
        let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
        let dev = speeds
            .iter()
            .map(|v| (v / mean - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "three.js {}: speed_dev {dev:.3e} over {} samples",
            file.display(),
            speeds.len()
        );
        assert!(dev <= 1e-3, "{}: three.js speed_dev {dev}", file.display());
    }
}

#[test]
fn every_monotone_ease_is_followed_within_1e3_at_60_fps_through_the_keys() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_helix(dir.path());
    // the circ eases included: their speed is unbounded at an end (or the
    // middle), where the ease refinement grades the keys
    let mut specs: Vec<String> = EaseSpec::catalogue()
        .into_iter()
        .map(|(name, _)| name)
        .filter(|n| !n.contains([':', '(', '@', ' ', '=']) && n != "smooth-keys")
        .collect();
    specs.extend(
        [
            "sine-ramps:0.2,0.7",
            "parabolic:0.3,0.8",
            "cubic-bezier(0.25,0.1,0.25,1)",
            "keys:0.5=0.3,0.8=0.9",
            "velocity:0=0,0.5=1,1=0",
        ]
        .map(String::from),
    );
    let mut checked = 0;
    let mut worst = (0.0f64, String::new());
    let mut worst_off = (0.0f64, String::new());
    for spec in &specs {
        let ease = EaseSpec::parse(spec).unwrap();
        if ease.build(None, false).is_err() {
            continue; // backs up: refused without --allow-backtrack
        }
        for emit in [Interpolation::Linear, Interpolation::CubicSpline] {
            let mut asset = Asset::load(&input).unwrap();
            let opts = {
                let mut o = Options::default();
                o.ease = ease.clone();
                o.emit = emit;
                o.timing = Timing::Fps(60.0);
                o
            };
            let report = reparam(&mut asset, &opts).unwrap();
            let ch = &report.channels[0];
            let err = ch.ease_err.expect("ease_err measured");
            // and the played path passes through the keys
            let off = ch.keys_off.expect("keys_off measured");
            assert!(off <= 1e-4, "{spec} {emit:?}: keys_off {off}");
            if spec.contains("circ") {
                eprintln!("{spec} {emit:?}: ease_err {err:.3e}, {} keys", ch.keys_out);
            }
            assert!(err <= 1e-3, "{spec} {emit:?}: ease_err {err}");
            if err > worst.0 {
                worst = (err, format!("{spec} {emit:?}"));
            }
            if off > worst_off.0 {
                worst_off = (off, format!("{spec} {emit:?}"));
            }
            checked += 1;
        }
    }
    eprintln!("worst ease_err {:.3e} ({})", worst.0, worst.1);
    eprintln!("worst keys_off {:.3e} ({})", worst_off.0, worst_off.1);
    assert!(checked >= 50, "only {checked} eases checked");
}

#[test]
fn smooth_keys_reaches_every_key_at_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_helix(dir.path());
    let out = dir.path().join("smooth.glb");
    let o = run(&[
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--ease",
        "smooth-keys",
        "--emit",
        "cubic",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tr = translation(&out);
    let original = translation(&input);
    // play the output at each original key time: the node is at that key
    for (i, &t) in original.times.iter().enumerate() {
        let k = tr
            .times
            .partition_point(|&x| x <= t)
            .saturating_sub(1)
            .min(tr.len() - 2);
        let (t0, t1) = (tr.times[k], tr.times[k + 1]);
        let dt = t1 - t0;
        let u = (t - t0) / dt;
        let seg = gltf_pace::curve::CubicSegment::hermite(
            DVec3::from_slice(tr.key_value(k)),
            DVec3::from_slice(tr.out_tangent(k).unwrap()) * dt,
            DVec3::from_slice(tr.key_value(k + 1)),
            DVec3::from_slice(tr.in_tangent(k + 1).unwrap()) * dt,
        );
        let key = DVec3::from_slice(original.key_value(i));
        let d = (seg.eval(u) - key).length();
        assert!(d < 2e-3, "key {i} at {t} s: {d} away");
    }
}

#[test]
fn siblings_are_warped_with_unit_quaternions_and_original_keys_kept() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cam.glb");
    let o = run(&[
        fixture("camera_path.gltf").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = Asset::load(&fixture("camera_path.gltf"))
        .unwrap()
        .channels()
        .unwrap();
    let after = Asset::load(&out).unwrap().channels().unwrap();
    let rot_in = before
        .iter()
        .find(|c| c.info.target == Some(TargetPath::Rotation))
        .unwrap();
    let rot_out = after
        .iter()
        .find(|c| c.info.target == Some(TargetPath::Rotation))
        .unwrap();
    let tr_out = after
        .iter()
        .find(|c| c.info.target == Some(TargetPath::Translation))
        .unwrap();
    assert_ne!(rot_out.input_accessor, rot_in.input_accessor);
    assert_eq!(rot_out.track.times[0], rot_in.track.times[0]);
    assert_eq!(rot_out.track.times.last(), rot_in.track.times.last());
    assert!(rot_out.track.times.windows(2).all(|w| w[1] > w[0]));
    for i in 0..rot_out.track.len() {
        let q = rot_out.track.key_value(i);
        let len = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            (len - 1.0).abs() < 1e-6,
            "rotation key {i} has length {len}"
        );
    }
    for i in 0..rot_in.track.len() {
        let q = rot_in.track.key_value(i);
        let found = (0..rot_out.track.len()).any(|j| rot_out.track.key_value(j) == q);
        assert!(found, "original rotation key {i} is kept");
    }
    assert!(tr_out.track.len() > 100);
    // no dead data: the shared time accessor and both old outputs are gone,
    // two new inputs and two new outputs are in
    let count = |p: &Path| {
        Asset::load(p).unwrap().document()["accessors"]
            .as_array()
            .unwrap()
            .len()
    };
    assert_eq!(count(&out), count(&fixture("camera_path.gltf")) + 1);
    assert_valid(&[out]);
}

/// A camera whose heading is a function of where it is: a CUBICSPLINE
/// path that climbs at exactly `C` per second (its Hermite z is linear in
/// time) while a LINEAR rotation turns it about z at `BETA` rad per
/// second, so at any point of its path the right heading is `BETA·z/C`.
/// The path bends unevenly, so its chord-equalized LINEAR keys sit up to
/// a few frames of path time away from the arc-length warp; the re-timed
/// rotation must still give each translation key the heading of its
/// point.
#[test]
fn siblings_follow_the_linear_keys_where_they_sit() {
    const BETA: f64 = 0.5;
    const C: f64 = 0.2;
    let n = 300;
    let (mut times, mut points, mut tangents, mut quats) = (vec![], vec![], vec![], vec![]);
    let mut t: f64 = 0.0;
    for i in 0..n {
        // uneven in time, and the planar part at an uneven pace
        t += 0.1 * (1.0 + 0.6 * (0.37 * i as f64).sin());
        let (u, du) = (0.3 * t + 0.2 * t.sin(), 0.3 + 0.2 * t.cos());
        let (x, y) = (
            3.0 * u.cos() + 0.8 * (3.0 * u).cos(),
            3.0 * u.sin() - 0.8 * (3.0 * u).sin(),
        );
        let (dx, dy) = (
            -3.0 * u.sin() - 2.4 * (3.0 * u).sin(),
            3.0 * u.cos() - 2.4 * (3.0 * u).cos(),
        );
        times.push(t);
        points.push(DVec3::new(x, y, C * t));
        tangents.push(DVec3::new(dx * du, dy * du, C));
        let half = 0.5 * BETA * t;
        quats.push([0.0, 0.0, half.sin(), half.cos()]);
    }
    let dir = tempfile::tempdir().unwrap();
    let input = write_camera(
        dir.path(),
        "turning.gltf",
        (&times, &points, Some(&tangents)),
        &quats,
    );
    let out = dir.path().join("turning.glb");
    let o = run(&[input.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let chans = Asset::load(&out).unwrap().channels().unwrap();
    let track = |path| {
        chans
            .iter()
            .find(|c| c.info.target == Some(path))
            .unwrap()
            .track
            .clone()
    };
    let (tr, rot) = (track(TargetPath::Translation), track(TargetPath::Rotation));
    assert_eq!(tr.interpolation, Interpolation::Linear);
    // (a) where the rotation has a key at a translation key's time (it
    // leaves out grid times within a quarter frame of an original key), it
    // holds the heading of that key's point
    let heading_of = |q: &[f64]| [q[2], q[3]];
    let mut worst_heading: f64 = 0.0;
    let mut shared = 0;
    for k in 0..tr.len() {
        let Some(j) = rot.times.iter().position(|&x| x == tr.times[k]) else {
            continue;
        };
        shared += 1;
        let half = 0.5 * BETA * tr.key_value(k)[2] / C;
        let q = heading_of(rot.key_value(j));
        // the angle between two rotations about z, from the sine of half
        // of it (precise near 0, unlike the cosine)
        let e = 2.0
            * (q[0] * half.cos() - q[1] * half.sin())
                .abs()
                .min(1.0)
                .asin();
        worst_heading = worst_heading.max(e);
    }
    // (b) each original rotation key (kept exactly) comes when the played
    // translation reaches the point of its time: z = C·t there
    let z_at = |tau: f64| {
        let j = tr
            .times
            .partition_point(|&x| x <= tau)
            .clamp(1, tr.len() - 1);
        let (a, b) = (tr.key_value(j - 1)[2], tr.key_value(j)[2]);
        let f = ((tau - tr.times[j - 1]) / (tr.times[j] - tr.times[j - 1])).clamp(0.0, 1.0);
        a + (b - a) * f
    };
    let mut worst_time: f64 = 0.0;
    for (i, q) in quats.iter().enumerate() {
        let j = (0..rot.len())
            .find(|&j| {
                rot.key_value(j)
                    .iter()
                    .zip(q)
                    .all(|(a, b)| *a == *b as f32 as f64)
            })
            .expect("every original rotation key is kept");
        // the translation's path time there, against the key's own time
        let err = (z_at(rot.times[j]) / C - times[i] as f32 as f64).abs();
        worst_time = worst_time.max(err);
    }
    eprintln!(
        "siblings: heading error at {shared} shared keys {worst_heading:.3e} rad, \
         original keys off their point by {worst_time:.3e} s of path time"
    );
    assert!(shared > tr.len() / 3, "only {shared} shared key times");
    assert!(worst_heading < 1e-5, "heading off by {worst_heading} rad");
    assert!(worst_time < 1e-4, "an original key is {worst_time} s off");
    assert_valid(&[out]);
}

#[test]
fn refused_ease_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.glb");
    for ease in [
        "ease-in-back",
        "bogus",
        "keys:0.5=0.8,0.6=0.2",
        "cubic-bezier(2,0,0,1)",
    ] {
        let o = run(&[
            fixture("camera_path.gltf").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--ease",
            ease,
        ]);
        assert_eq!(o.status.code(), Some(2), "{ease}");
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(msg.contains("--ease"), "{ease}: {msg}");
        assert!(!out.exists());
    }
    // accepted with --allow-backtrack
    let o = run(&[
        fixture("camera_path.gltf").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--ease",
        "ease-in-back",
        "--allow-backtrack",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.glb");
    let cam = fixture("camera_path.gltf");
    let (cam, out_s) = (cam.to_str().unwrap(), out.to_str().unwrap());
    let bad_flags: [&[&str]; 5] = [
        &[cam],
        &["--spline", "nurbs"],
        &["--fps", "0"],
        &["--emit", "step"],
        &["--arc-length", "magic"],
    ];
    let mut cases: Vec<Vec<&str>> = bad_flags
        .iter()
        .map(|flags| [&[cam, "-o", out_s][..], flags].concat())
        .collect();
    cases.push(vec![cam]);
    for args in cases {
        let o = run(&args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!out.exists());
    }
}

#[test]
fn batch_skips_a_bad_file_writes_the_others_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = dir.path().join("in");
    std::fs::create_dir(&inputs).unwrap();
    std::fs::copy(fixture("cubic_path.glb"), inputs.join("good.glb")).unwrap();
    write_helix(&inputs);
    std::fs::write(
        inputs.join("broken.glb"),
        b"glTF\x02\x00\x00\x00\x08\x00\x00\x00",
    )
    .unwrap();
    let out = dir.path().join("out");
    let report = dir.path().join("report.json");
    let o = run(&[
        inputs.to_str().unwrap(),
        "--out-dir",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("broken.glb"), "{err}");
    assert!(out.join("good.glb").exists() && out.join("helix.gltf").exists());
    assert!(!out.join("broken.glb").exists());
    let rep = read_json(&report);
    assert_eq!(rep["failed"], 1);
    assert_eq!(rep["schema"], 1, "the report says its shape's version");
    assert_eq!(rep["files"].as_array().unwrap().len(), 3);
    let outs = vec![out.join("good.glb"), out.join("helix.gltf")];
    assert_valid(&outs);
}

#[test]
fn dry_run_reports_and_writes_no_asset() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.glb");
    let report = dir.path().join("r.json");
    let o = run(&[
        fixture("cubic_path.glb").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--dry-run",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(!out.exists());
    let rep = read_json(&report);
    let ch = &rep["files"][0]["channels"][0];
    assert_eq!(ch["status"], "retimed");
    assert!(ch["speed_dev_before"].as_f64().unwrap() > 1.0);
    assert!(ch["speed_dev_after"].as_f64().unwrap() < 1e-4);
}

#[test]
fn every_spline_family_runs_from_the_cli_and_validates() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_helix(dir.path());
    let mut outs = Vec::new();
    for &kind in gltf_pace::curve::SplineKind::names() {
        let out = dir.path().join(format!("{kind}.glb"));
        let mut args = vec![
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--spline",
            kind,
        ];
        if kind == "cardinal" || kind == "tcb" {
            args.extend(["--tension", "0.3"]);
        }
        let o = run(&args);
        assert!(
            o.status.success(),
            "{kind}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let st = speed_stats(&translation(&out)).unwrap();
        assert!(st.speed_dev <= 1e-4, "{kind}: speed_dev {}", st.speed_dev);
        outs.push(out);
    }
    assert_valid(&outs);
}

#[test]
fn step_channels_are_left_alone_unless_a_spline_is_given() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.gltf");
    let o = run(&[
        fixture("embedded.gltf").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-v",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("STEP channel left alone"));
    let before = Asset::load(&fixture("embedded.gltf"))
        .unwrap()
        .channels()
        .unwrap();
    let after = Asset::load(&out).unwrap().channels().unwrap();
    assert_eq!(before.len(), after.len());
    for (a, b) in before.iter().zip(&after) {
        assert_eq!(a.track, b.track);
    }
}

#[cfg(unix)]
#[test]
fn outputs_are_ordinary_readable_files() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.gltf");
    let o = run(&[
        fixture("cubic_path.glb").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    for f in [out.clone(), dir.path().join("p.bin")] {
        let mode = std::fs::metadata(&f).unwrap().permissions().mode();
        assert_ne!(
            mode & 0o044,
            0,
            "{} is mode {mode:o}: others cannot read it",
            f.display()
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn ease_err_leaves_out_the_holds_as_they_are_played() {
    // two holds of 1 ms and 10 ms: the march starts each where it reaches
    // it, some way from the warp's own output time, and ease_err must
    // leave out the output's standing intervals, not the warp's times
    let dir = tempfile::tempdir().unwrap();
    let f = |x: f32| f64::from(x);
    let times = [
        0.0,
        f(0.810_451_6),
        f(1.706_227_4),
        f(1.707_227_5),
        f(2.084_779_5),
        f(2.405_824_4),
        f(2.415_824_4),
        f(3.125_346),
    ];
    let p = |x: f32, y: f32, z: f32| DVec3::new(f(x), f(y), f(z));
    let points = [
        DVec3::ZERO,
        p(1.583_861_2, -2.154_868_6, -0.913_463_6),
        p(2.852_923_2, -4.317_319, 0.049_965_53),
        p(2.852_923_2, -4.317_319, 0.049_965_53),
        p(3.066_893_8, -4.630_813, -0.124_894_3),
        p(0.189_092_5, -1.992_001_7, -0.319_002_7),
        p(0.189_092_5, -1.992_001_7, -0.319_002_7),
        p(1.189_092_5, -1.992_001_7, -0.319_002_7),
    ];
    let input = write_camera(
        dir.path(),
        "holds.gltf",
        (&times, &points, None),
        &[[0.0, 0.0, 0.0, 1.0]; 8],
    );
    for fps in [30.0, 60.0] {
        let mut asset = Asset::load(&input).unwrap();
        let opts = {
            let mut o = Options::default();
            o.timing = Timing::Fps(fps);
            o
        };
        let c = reparam(&mut asset, &opts).unwrap().channels.remove(0);
        let out = dir.path().join("out.gltf");
        asset.save(&out, &Default::default()).unwrap();
        // constant speed, and every standing interval is a hold
        let played = ease_err(&translation(&out), |t| t).unwrap();
        let reported = c.ease_err.unwrap();
        assert!(
            reported < 1e-6,
            "{fps} fps: {reported:e} ({played:e} played)"
        );
        assert!((reported - played).abs() < 1e-9, "{reported:e} {played:e}");
    }
}

#[test]
fn a_hold_whose_tangents_barely_move_it_is_played_as_a_hold() {
    // CUBICSPLINE keys A, B, B, C: the two B keys 0.3 ms apart hold, but
    // their tangents (from the neighbours, as an unclamped spline gives)
    // take the curve 4e-4 out and back between them; played at constant
    // speed that wiggle would be an interval of a few microseconds
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        DVec3::ZERO,
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(10.0, 10.0, 0.0),
    );
    let m = [
        DVec3::new(5.0, 0.0, 0.0),
        DVec3::new(2.5, 2.5, 0.0),
        DVec3::new(2.5, 2.5, 0.0),
        DVec3::new(0.0, 5.0, 0.0),
    ];
    let input = write_camera(
        dir.path(),
        "wiggle.gltf",
        (&[0.0, 2.0, 2.0003, 4.0], &[a, b, b, c], Some(&m)),
        &[[0.0, 0.0, 0.0, 1.0]; 4],
    );
    let c = first_channel(&input, &Options::default());
    assert_eq!(c.status, Status::Retimed, "{c:?}");
    assert!(c.missed.is_empty(), "{:?}", c.missed);
    assert!(c.moving_speed_dev_after.unwrap() <= 1e-4, "{c:?}");
    // the hold's 0.3 ms are kept, standing still at B
    assert!(c.hold_time.unwrap() > 2.9e-4, "{c:?}");
}

#[test]
fn a_speed_miss_names_the_f32_floor_that_explains_it() {
    // a slow zigzag far from the origin: 0.52 units over 21 s at x near
    // −6.4, so a 30 keys/s chord (8.2e-4) is 1.7e3 f32 steps of x long,
    // while the times' steps are 5.7e-5 of a key interval
    let dir = tempfile::tempdir().unwrap();
    let f = |x: f32| f64::from(x);
    let zigzag = write_camera(
        dir.path(),
        "slow.gltf",
        (
            &[0.0, f(11.557_91), f(21.102_854)],
            &[
                DVec3::new(f(-6.380_927_6), f(-0.077_944_41), f(1.107_920_5)),
                DVec3::new(f(-6.140_521_5), f(0.018_218_078), f(1.107_920_5)),
                DVec3::new(f(-5.900_115_5), f(-0.077_944_41), f(1.107_920_5)),
            ],
            None,
        ),
        &[[0.0, 0.0, 0.0, 1.0]; 3],
    );
    let retimed = |timing| {
        let opts = {
            let mut o = Options::default();
            o.timing = timing;
            o
        };
        first_channel(&zigzag, &opts)
    };
    let c = retimed(Timing::Fps(30.0));
    let Some(&Miss::Speed { dev, .. }) = c.missed.first() else {
        panic!("{c:?}")
    };
    // a chord's two ends round by up to a step each: the floor named
    // must reach the miss
    match c.miss_cause {
        Some(MissCause::CoarseCoordinates { fraction, .. }) => {
            assert!(2.0 * fraction >= dev, "{dev:e} {c:?}")
        }
        other => panic!("{other:?}: {c:?}"),
    }
    // by default the rate is lowered until the longer chords bring the
    // floor within the target, the path straying no farther
    let low = retimed(Timing::default());
    assert!(low.missed.is_empty(), "{low:?}");
    assert!(
        low.keys_out * 2 < c.keys_out,
        "{} {}",
        low.keys_out,
        c.keys_out
    );
    assert!(
        low.path_dev.unwrap() <= c.path_dev.unwrap().max(5e-5),
        "{low:?}"
    );
    let note = low.notes.join("; ");
    assert!(
        note.contains("not 30") && note.contains("f32 floor"),
        "{note}"
    );
}

#[test]
fn a_missed_target_is_reported_with_its_cause() {
    // a zigzag of 15 keys unevenly in 1 s: at 30 fps the output has about
    // two keys per turn, and resamples the path between them
    let dir = tempfile::tempdir().unwrap();
    let times = [
        0.0,
        0.098_084_49,
        0.180_554_42,
        0.222_655_85,
        0.280_468_76,
        0.424_854_28,
        0.503_911_2,
        0.578_743_4,
        0.600_119_4,
        0.698_119_9,
        0.736_214_46,
        0.767_540_75,
        0.856_800_73,
        0.950_615_2,
        1.0,
    ];
    let points: Vec<DVec3> = (0..15)
        .map(|i| {
            DVec3::new(
                2000.0 + 400.0 * i as f64 / 14.0,
                2000.0 + 100.0 * (i % 2) as f64,
                2000.0,
            )
        })
        .collect();
    let quats = vec![[0.0, 0.0, 0.0, 1.0]; 15];
    let zigzag = write_camera(dir.path(), "zigzag.gltf", (&times, &points, None), &quats);
    // the `missed` lines of the report of a run on `input` with `extra`
    let missed = |input: &Path, extra: &[&str]| -> (Vec<String>, Vec<String>) {
        let report = dir.path().join("r.json");
        let out = dir.path().join("x.glb");
        let mut args = vec![
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success());
        let rep = read_json(&report);
        let lines = |key: &str| -> Vec<String> {
            rep["files"][0]["channels"][0][key]
                .as_array()
                .unwrap()
                .iter()
                .map(|n| n.as_str().unwrap().to_string())
                .collect()
        };
        (lines("missed"), lines("notes"))
    };
    // at 30 fps the zigzag would play 0.25 off constant speed, not 100×
    // closer than its input's 2.3: it is left, and the note says why
    let (sparse, notes) = missed(&zigzag, &["--fps", "30"]);
    assert!(sparse.is_empty(), "{sparse:?}");
    let note = notes.join("; ");
    assert!(
        note.contains("nor 100× closer") && note.contains("a higher --fps"),
        "{note}"
    );
    assert!(note.contains("15 keys for 29 output keys"), "{note}");
    // the library's report holds the same as types, in its own words
    let at_30 = {
        let mut o = Options::default();
        o.timing = Timing::Fps(30.0);
        o
    };
    // by default the rate is raised until the zigzag meets every target,
    // and a note says to what and why
    let (raised, notes) = missed(&zigzag, &[]);
    assert!(raised.is_empty(), "{raised:?}");
    let note = notes.join("; ");
    assert!(
        note.contains("keyed at") && note.contains("not 30"),
        "{note}"
    );
    let c = first_channel(&zigzag, &Options::default());
    eprintln!("default rate: {} keys, {:?}", c.keys_out, c.notes);
    assert_eq!((c.status, c.reason), (Status::Retimed, None), "{c:?}");
    assert!(c.missed.is_empty() && c.keys_out > 29, "{c:?}");
    assert!(c.moving_speed_dev_after.unwrap() <= 1e-4, "{c:?}");
    assert!(c.keys_off.unwrap() <= 1e-4, "{c:?}");
    let c = first_channel(&zigzag, &at_30);
    assert_eq!(c.reason, Some(Reason::NoImprovement));
    assert_eq!(
        c.miss_cause,
        Some(MissCause::DenseInput {
            keys_in: 15,
            keys_out: 29
        })
    );
    assert!(c.missed.is_empty() && c.hint.is_none(), "{c:?}");
    let said = c.miss_cause.unwrap().to_string();
    assert!(
        c.notes.iter().chain([&said]).all(|n| !n.contains("--")),
        "{c:?}"
    );
    // three keys whose curve turns sharply within a few ms: CUBICSPLINE
    // output takes the near-cusp as a corner and meets 3e-4, with a note
    let f = |x: f32| f64::from(x);
    let turn = write_camera(
        dir.path(),
        "turn.gltf",
        (
            &[0.0, f(0.307_449_2), 1.0],
            &[
                DVec3::new(f(2.086_151_4), 2.0, f(2.050_773_4)),
                DVec3::new(f(1.861_318_5), 2.0, f(1.942_838_4)),
                DVec3::new(f(2.193_813_8), 2.0, f(2.049_358_4)),
            ],
            None,
        ),
        &[[0.0, 0.0, 0.0, 1.0]; 3],
    );
    let (cubic, notes) = missed(&turn, &["--emit", "cubic"]);
    assert!(cubic.is_empty(), "{cubic:?}");
    assert!(
        notes
            .iter()
            .any(|n| n.contains("1 near-cusp(s) taken as corners")),
        "{notes:?}"
    );
    let cubic_opts = {
        let mut o = Options::default();
        o.emit = Interpolation::CubicSpline;
        o
    };
    let c = first_channel(&turn, &cubic_opts);
    assert!(c.moving_speed_dev_after.unwrap() <= 3e-4, "{c:?}");
    assert_eq!(c.keys_off, Some(0.0), "{c:?}");
    // a slow semicircle 500 units from the origin: one f32 step of its
    // coordinates is 1 % of a frame's chord, which the report names
    let far = coarse_semicircle(dir.path());
    let (cubic, _) = missed(&far, &["--emit", "cubic"]);
    eprintln!("{cubic:?}");
    assert!(
        cubic.iter().any(|n| n.contains("above the 3e-4 target")),
        "{cubic:?}"
    );
    assert!(
        cubic
            .iter()
            .any(|n| n.contains("one f32 step of coordinates")),
        "{cubic:?}"
    );
    let c = first_channel(&far, &cubic_opts);
    assert!(
        matches!(c.missed[..], [Miss::Speed { dev, target }] if dev > target && target == 3e-4),
        "{c:?}"
    );
    assert!(matches!(
        c.miss_cause,
        Some(MissCause::CoarseCoordinates { .. })
    ));
    assert_eq!(c.missed[0].to_string(), cubic[0]);
    // without -v the summary counts it
    let o = run(&[
        far.to_str().unwrap(),
        "-o",
        dir.path().join("y.glb").to_str().unwrap(),
        "--emit",
        "cubic",
    ]);
    assert!(o.status.success());
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(
        printed.contains("1 of 1 re-timed channels misses a target"),
        "{printed}"
    );
    assert!(missed(&turn, &[]).0.is_empty());
    // at 120 fps it follows the turns, and nothing is noted
    let (dense, _) = missed(&zigzag, &["--fps", "120"]);
    assert!(dense.is_empty(), "{dense:?}");
    assert!(missed(&write_helix(dir.path()), &[]).0.is_empty());
}
