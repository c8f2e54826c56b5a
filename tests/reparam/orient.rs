//! `--orient`: the re-timed node looks along its direction of travel.
//! Every figure is recomputed from the written file (the `gltf` crate,
//! the tests' own slerp) and, where three.js is installed, from what
//! three.js plays.

use crate::common;
use crate::rules::{entry, run};

use common::played::{self, angle_deg, rotate, slerp_at};
use common::{assert_valid, reparam_cli, stderr, Gltf};
use serde_json::json;
use std::path::{Path, PathBuf};

const NEG_Z: [f64; 3] = [0.0, 0.0, -1.0];
const UP: [f64; 3] = [0.0, 1.0, 0.0];

/// A camera ("Cam", node 0) flying an uneven S-curve that climbs a
/// little, with a rotation channel of its own when `rotation`.
fn s_camera(dir: &Path, rotation: bool) -> PathBuf {
    let n = 15;
    let mut times = vec![0.0];
    for k in 1..n {
        times.push(times[k - 1] + 0.25 + 0.9 * ((k * 3 % 5) as f64 / 5.0));
    }
    let points: Vec<f64> = (0..n)
        .flat_map(|k| {
            let s = k as f64 / (n - 1) as f64;
            let a = std::f64::consts::TAU * s;
            [30.0 * s, 2.0 + 1.5 * a.sin(), 6.0 * a.sin()]
        })
        .collect();
    let mut g = Gltf::new();
    let cam = g.node("Cam", &[], true);
    g.doc["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]);
    g.doc["nodes"][cam]["camera"] = json!(0);
    g.node_channel(0, cam, "translation", (&times, &points), "LINEAR");
    if rotation {
        let q: Vec<f64> = times.iter().flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect();
        g.node_channel(0, cam, "rotation", (&times, &q), "LINEAR");
    }
    g.write(dir, "s_camera.gltf")
}

/// For every interval of the played translation that moves: the angle
/// between the view (forward axis turned by the played rotation at its
/// middle) and the chord (degrees), and the roll there (degrees).
fn view_errors(
    keys: &played::Keys,
    (times, quats): (&[f64], &[[f64; 4]]),
    forward: [f64; 3],
) -> (f64, f64) {
    view_errors_up(keys, (times, quats), (forward, UP))
}

/// [`view_errors`] for a node whose `up` axis is kept toward the same
/// axis of its parent's space (the roll: that axis against the parent's,
/// seen along the view).
fn view_errors_up(
    keys: &played::Keys,
    (times, quats): (&[f64], &[[f64; 4]]),
    (forward, up_axis): ([f64; 3], [f64; 3]),
) -> (f64, f64) {
    let (mut off, mut roll) = (0.0f64, 0.0f64);
    for i in 0..keys.times.len() - 1 {
        let (a, b) = (keys.points[i], keys.points[i + 1]);
        let chord = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        if chord == [0.0; 3] || played::is_jump(keys.times[i], keys.times[i + 1]) {
            continue;
        }
        let mid = 0.5 * (keys.times[i] + keys.times[i + 1]);
        let q = slerp_at(times, quats, mid);
        let view = rotate(q, forward);
        off = off.max(angle_deg(view, chord));
        // roll: the camera's up against the world's up seen along the view
        let up = rotate(q, up_axis);
        let d: f64 = (0..3).map(|c| up_axis[c] * view[c]).sum();
        let level = [0, 1, 2].map(|c| up_axis[c] - d * view[c]);
        roll = roll.max(angle_deg(up, level));
    }
    (off, roll)
}

/// Largest angle between neighbouring quaternions' hemispheres: true when
/// some neighbours have a negative dot product (a sign flip).
fn sign_flips(quats: &[[f64; 4]]) -> usize {
    quats
        .windows(2)
        .filter(|w| (0..4).map(|c| w[0][c] * w[1][c]).sum::<f64>() < 0.0)
        .count()
}

#[test]
fn an_s_curve_camera_looks_along_its_travel_without_roll() {
    let dir = tempfile::tempdir().unwrap();
    let input = s_camera(dir.path(), true);
    let (out, report, _) = run(dir.path(), &input, &["--orient"]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "retimed", "{e}");
    assert!(e["notes"].to_string().contains("replaced"), "{e}");
    let keys = played::translation(&out, 0, 0);
    let (times, quats) = played::rotation(&out, 0, 0);
    let (off, roll) = view_errors(&keys, (&times, &quats), NEG_Z);
    let (_, moving) = played::speed_devs(&keys);
    let flips = sign_flips(&quats);
    eprintln!(
        "--orient: view within {off:.3}° of the travel at every interval's middle, roll {roll:.3}°, {flips} sign flips, speed_dev {moving:.2e}, {} rotation keys for {} translation keys",
        times.len(),
        keys.times.len()
    );
    assert!(off <= 1.0, "{off}");
    assert!(roll <= 0.5, "{roll}");
    assert_eq!(flips, 0);
    assert!(moving <= 1e-4, "{moving}");
    assert_eq!(times[0], keys.times[0]);
    assert_eq!(times.last(), keys.times.last());
    // three.js plays the rotation as measured
    if let Some(played) = common::play_rotations(400, std::slice::from_ref(&out)) {
        let track = &played[0][0];
        assert!(track.name.ends_with(".quaternion"), "{}", track.name);
        let mut worst = 0.0f64;
        for (k, &t) in track.times.iter().enumerate() {
            let three = [0, 1, 2, 3].map(|c| track.values[4 * k + c]);
            let own = slerp_at(&times, &quats, t);
            worst = worst.max(angle_deg(rotate(three, NEG_Z), rotate(own, NEG_Z)));
        }
        eprintln!("three.js plays the view within {worst:.2e}° of the tests' own slerp");
        assert!(worst <= 1e-3, "{worst}");
    }
    assert_valid(&[out]);
}

#[test]
fn cubicspline_output_is_looked_along_too() {
    let dir = tempfile::tempdir().unwrap();
    let input = s_camera(dir.path(), true);
    let (out, _, _) = run(dir.path(), &input, &["--orient", "--emit", "cubic"]);
    let tr = crate::rules::track(&out, 0, 0);
    let (times, quats) = played::rotation(&out, 0, 0);
    let (t0, t1) = tr.time_range().unwrap();
    let mut worst = 0.0f64;
    for i in 1..4000 {
        let t = t0 + (t1 - t0) * i as f64 / 4000.0;
        let h = 1e-5;
        let (a, b) = (common::evaluate(&tr, t - h), common::evaluate(&tr, t + h));
        let travel = [0, 1, 2].map(|c| b[c] - a[c]);
        let view = rotate(slerp_at(&times, &quats, t), NEG_Z);
        worst = worst.max(angle_deg(view, travel));
    }
    eprintln!(
        "--orient --emit cubic: view within {worst:.3}° of the Hermite's travel at 4000 times"
    );
    assert!(worst <= 1.0, "{worst}");
    assert_eq!(sign_flips(&quats), 0);
    assert_valid(&[out]);
}

#[test]
fn a_node_without_rotation_gets_a_channel_and_banks_into_turns() {
    let dir = tempfile::tempdir().unwrap();
    let input = s_camera(dir.path(), false);
    let (out, report, _) = run(dir.path(), &input, &["--orient", "--forward", "+X"]);
    let e = entry(&report, 0, 0);
    assert!(
        e["notes"].to_string().contains("a new rotation channel"),
        "{e}"
    );
    let keys = played::translation(&out, 0, 0);
    let (times, quats) = played::rotation(&out, 0, 0);
    let (off, roll) = view_errors(&keys, (&times, &quats), [1.0, 0.0, 0.0]);
    eprintln!("--forward +X: view within {off:.3}°, roll {roll:.3}°");
    assert!(off <= 1.0 && roll <= 0.5, "{off} {roll}");
    assert_valid(&[out]);
    // a level circle of radius 4, counter-clockwise seen from above: a
    // constant left turn, banked by 8 / 4 = 2 degrees to the left
    let mut g = Gltf::new();
    let n = g.node("Plane", &[], true);
    let times: Vec<f64> = (0..17).map(|k| k as f64 * 0.5).collect();
    let pts: Vec<f64> = (0..17)
        .flat_map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 16.0;
            [4.0 * a.cos(), 1.0, -4.0 * a.sin()]
        })
        .collect();
    g.node_channel(0, n, "translation", (&times, &pts), "LINEAR");
    let input = g.write(dir.path(), "circle.gltf");
    let (out, _, _) = run(
        dir.path(),
        &input,
        &["--orient", "--bank", "8", "--loop", "no"],
    );
    let keys = played::translation(&out, 0, 0);
    let (rt, rq) = played::rotation(&out, 0, 0);
    let mut banks = Vec::new();
    for i in 2..keys.times.len() - 2 {
        let q = slerp_at(&rt, &rq, keys.times[i]);
        let (view, up) = (rotate(q, NEG_Z), rotate(q, UP));
        // left of the view: up × view; the bank leans the up axis there
        let left = [
            UP[1] * view[2] - UP[2] * view[1],
            UP[2] * view[0] - UP[0] * view[2],
            UP[0] * view[1] - UP[1] * view[0],
        ];
        let lean: f64 = (0..3).map(|c| up[c] * left[c]).sum();
        banks.push(lean.asin().to_degrees());
    }
    let (lo, hi) = banks
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    eprintln!("--bank 8 on radius 4: banked {lo:.3}° to {hi:.3}° (2° asked)");
    assert!(lo > 1.9 && hi < 2.1, "{lo} {hi}");
}

#[test]
fn holds_and_vertical_travel_keep_the_heading() {
    let dir = tempfile::tempdir().unwrap();
    // east, a hold, then straight up, then north, keyed unevenly (kept
    // straight by --spline linear)
    let times = [0.0, 1.0, 2.0, 2.5, 4.0];
    let pts = [
        0.0, 0.0, 0.0, //
        5.0, 0.0, 0.0, //
        5.0, 0.0, 0.0, //
        5.0, 5.0, 0.0, //
        5.0, 5.0, -5.0,
    ];
    let mut g = Gltf::new();
    let n = g.node("Lift", &[], true);
    g.node_channel(0, n, "translation", (&times, &pts), "LINEAR");
    let input = g.write(dir.path(), "lift.gltf");
    let (out, report, _) = run(dir.path(), &input, &["--orient", "--spline", "linear"]);
    assert_eq!(entry(&report, 0, 0)["status"], "retimed");
    let keys = played::translation(&out, 0, 0);
    let (rt, rq) = played::rotation(&out, 0, 0);
    assert_eq!(sign_flips(&rq), 0);
    let mut worst_hold = 0.0f64;
    let mut worst_lift = 0.0f64;
    for i in 0..keys.times.len() - 1 {
        let mid = 0.5 * (keys.times[i] + keys.times[i + 1]);
        let q = slerp_at(&rt, &rq, mid);
        let (a, b) = (keys.points[i], keys.points[i + 1]);
        if a == b {
            // the hold looks east, as before it
            worst_hold = worst_hold.max(angle_deg(rotate(q, NEG_Z), [1.0, 0.0, 0.0]));
        } else if (b[1] - a[1]).abs() > 0.999 * angle_len(a, b) {
            // going up: it looks up, its up axis still pointing back west
            worst_lift = worst_lift.max(angle_deg(rotate(q, NEG_Z), UP));
            worst_lift = worst_lift.max(angle_deg(rotate(q, UP), [-1.0, 0.0, 0.0]));
        }
    }
    eprintln!("hold looks east within {worst_hold:.2e}°, the lift keeps its heading within {worst_lift:.2e}°");
    assert!(
        worst_hold < 1e-3 && worst_lift < 1e-3,
        "{worst_hold} {worst_lift}"
    );
    assert_valid(&[out]);
    // keyed evenly it already plays at one speed: left, but oriented
    let even = [0.0, 1.0, 2.0, 3.0, 4.0];
    let mut g = Gltf::new();
    let n = g.node("Lift", &[], true);
    g.node_channel(0, n, "translation", (&even, &pts), "LINEAR");
    let input = g.write(dir.path(), "even.gltf");
    let (out, report, _) = run(dir.path(), &input, &["--orient"]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "left", "{e}");
    assert!(
        e["notes"].to_string().contains("a new rotation channel"),
        "{e}"
    );
    let (rt, rq) = played::rotation(&out, 0, 0);
    let q = slerp_at(&rt, &rq, 0.5);
    assert!(angle_deg(rotate(q, NEG_Z), [1.0, 0.0, 0.0]) < 1e-3);
    assert_valid(&[out]);
}

fn angle_len(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|c| (b[c] - a[c]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn orient_flags_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let input = s_camera(dir.path(), true);
    let out = dir.path().join("out.glb");
    for bad in [
        &["--orient", "--siblings", "keep"][..],
        &["--forward", "+X"],
        &["--bank", "3"],
        &["--orient", "--forward", "+Y", "--up", "-Y"],
        &["--orient", "--forward", "sideways"],
        &["--orient", "--bank", "inf"],
    ] {
        let mut args = vec![common::s(&input), "-o", common::s(&out)];
        args.extend_from_slice(bad);
        let o = reparam_cli(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(!out.exists(), "{bad:?} wrote a file");
    }
}

/// Ten seeded cameras on uneven S-curves (6 to 19 keys, turns of 2 to 12
/// units in a 10 to 40 unit run, climbing up to 40°, key gaps of 0.2 to
/// 1.5 s) look along their played travel within 1° at every interval's
/// middle, with a roll of at most 0.5°, no sign flip, at constant speed;
/// and so does each turned into a Z-up scene under `--forward +X --up +Z`.
#[test]
fn seeded_s_curves_look_along_their_travel() {
    let dir = tempfile::tempdir().unwrap();
    let mut next = crate::common::seeded(0x012e_2026);
    let (mut worst_off, mut worst_roll) = (0.0f64, 0.0f64);
    for case in 0..10 {
        let n = 6 + (next() * 14.0) as usize;
        let run_len = 10.0 + 30.0 * next();
        let (swing, climb) = (2.0 + 10.0 * next(), 0.8 * next() * run_len);
        let waves = 1.0 + next();
        let mut key_times = vec![0.0];
        for k in 1..n {
            key_times.push(key_times[k - 1] + 0.2 + 1.3 * next());
        }
        let points: Vec<f64> = (0..n)
            .flat_map(|k| {
                let s = k as f64 / (n - 1) as f64;
                let a = std::f64::consts::TAU * waves * s;
                [
                    run_len * s,
                    climb * s + 0.2 * swing * a.cos(),
                    swing * a.sin(),
                ]
            })
            .collect();
        let mut g = Gltf::new();
        let cam = g.node("Cam", &[], true);
        g.node_channel(0, cam, "translation", (&key_times, &points), "LINEAR");
        let input = g.write(dir.path(), "seeded.gltf");
        let (out, report, _) = run(dir.path(), &input, &["--orient"]);
        let e = entry(&report, 0, 0);
        assert_eq!(e["status"], "retimed", "case {case}: {e}");
        let keys = played::translation(&out, 0, 0);
        let (times, quats) = played::rotation(&out, 0, 0);
        let (off, roll) = view_errors(&keys, (&times, &quats), NEG_Z);
        let (_, moving) = played::speed_devs(&keys);
        eprintln!("case {case}: {n} keys, swing {swing:.1} climb {climb:.1} over {run_len:.1}: view {off:.3}°, roll {roll:.3}°, speed_dev {moving:.2e}");
        assert!(off <= 1.0, "case {case}: {off}");
        assert!(roll <= 0.5, "case {case}: {roll}");
        assert_eq!(sign_flips(&quats), 0, "case {case}");
        assert!(moving <= 1e-4, "case {case}: {moving}");
        (worst_off, worst_roll) = (worst_off.max(off), worst_roll.max(roll));
        // the same curve in a Z-up scene, the node looking down +X
        let z_up: Vec<f64> = points.chunks(3).flat_map(|p| [p[0], -p[2], p[1]]).collect();
        let mut g = Gltf::new();
        let cam = g.node("Cam", &[], true);
        g.node_channel(0, cam, "translation", (&key_times, &z_up), "LINEAR");
        let input = g.write(dir.path(), "z_up.gltf");
        let args = ["--orient", "--forward", "+X", "--up", "+Z"];
        let (out, _, _) = run(dir.path(), &input, &args);
        let keys = played::translation(&out, 0, 0);
        let (times, quats) = played::rotation(&out, 0, 0);
        let axes = ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        let (off, roll) = view_errors_up(&keys, (&times, &quats), axes);
        eprintln!("case {case}, Z up, +X forward: view {off:.3}°, roll {roll:.3}°");
        assert!(off <= 1.0 && roll <= 0.5, "case {case} Z up: {off} {roll}");
        assert_eq!(sign_flips(&quats), 0, "case {case} Z up");
        (worst_off, worst_roll) = (worst_off.max(off), worst_roll.max(roll));
    }
    eprintln!("seeded S-curves: view within {worst_off:.3}°, roll {worst_roll:.3}°");
}
