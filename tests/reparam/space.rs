//! `--space world`: a node whose parent is animated in the same animation
//! moves at constant speed in the world. The world speed is recomputed
//! from the written file with the tests' own player (the `gltf` crate's
//! keys, slerp, the parent's fixed translation), densely between keys.

use crate::common;
use crate::rules::{entry, run, track};

use common::played::{self, rotate, slerp_at};
use common::{assert_valid, reparam_cli, stderr, Gltf};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Where the turntable stands (its fixed translation).
const BASE: [f64; 3] = [1.0, 0.0, 2.0];

/// A turntable (node 0, at [`BASE`]) turning about +Y at 0.6 rad/s from
/// 0 to 10 s, keyed every 0.5 s, and a rider on it (node 1) walking out
/// and across unevenly; the rider's channel is `animations[0].channels[1]`.
fn turntable(dir: &Path) -> PathBuf {
    let mut g = Gltf::new();
    let rider = g.node("Rider", &[], false);
    let table = g.node("Turntable", &[rider], true);
    g.doc["nodes"][table]["translation"] = json!(BASE);
    let times: Vec<f64> = (0..=20).map(|k| 0.5 * k as f64).collect();
    let turn: Vec<f64> = times
        .iter()
        .flat_map(|&t| {
            let half = 0.3 * t;
            [0.0, half.sin(), 0.0, half.cos()]
        })
        .collect();
    g.node_channel(0, table, "rotation", (&times, &turn), "LINEAR");
    let walk_t = [0.0, 1.5, 2.5, 5.0, 6.0, 8.0, 10.0];
    let walk = [
        0.5, 0.0, 0.0, 1.5, 0.0, 0.2, 2.0, 0.0, 0.5, 3.0, 0.3, 1.0, 3.5, 0.3, 0.5, 4.0, 0.0, 0.0,
        4.0, 0.0, -1.5,
    ];
    g.node_channel(0, rider, "translation", (&walk_t, &walk), "LINEAR");
    g.write(dir, "turntable.gltf")
}

/// The played world speed_dev while moving of the rider in `out`: `per`
/// samples in every key interval of its channel, each step's speed
/// against their mean.
fn world_speed_dev(out: &Path, per: usize) -> f64 {
    let (rt, rq) = played::rotation(out, 0, 1);
    let rider = track(out, 0, 1);
    let world_at = |t: f64| {
        let r = rotate(slerp_at(&rt, &rq, t), common::evaluate(&rider, t));
        [0, 1, 2].map(|c| BASE[c] + r[c])
    };
    let mut steps = Vec::new();
    for w in rider.times.windows(2) {
        let mut prev = world_at(w[0]);
        for j in 1..=per {
            let t = w[0] + (w[1] - w[0]) * j as f64 / per as f64;
            let next = world_at(t);
            let d: f64 = (0..3)
                .map(|c| (next[c] - prev[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            steps.push((d, (w[1] - w[0]) / per as f64));
            prev = next;
        }
    }
    let moving: Vec<&(f64, f64)> = steps.iter().filter(|s| s.0 > 0.0).collect();
    let mean = moving.iter().map(|s| s.0).sum::<f64>() / moving.iter().map(|s| s.1).sum::<f64>();
    moving
        .iter()
        .map(|s| (s.0 / s.1 / mean - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_rider_on_a_turntable_moves_at_constant_world_speed() {
    let dir = tempfile::tempdir().unwrap();
    let input = turntable(dir.path());
    let before = world_speed_dev(&input, 16);
    let (out, report, _) = run(dir.path(), &input, &["--space", "world"]);
    let e = entry(&report, 0, 1);
    assert_eq!(e["status"], "retimed", "{e}");
    assert!(e["notes"].to_string().contains("world path"), "{e}");
    // the tests' own measure, at twice the tool's sampling
    let world = world_speed_dev(&out, 32);
    let reported = e["moving_speed_dev_after"].as_f64().unwrap();
    let local_run = dir.path().join("local.gltf");
    let o = reparam_cli(&[common::s(&input), "-o", common::s(&local_run)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let local = world_speed_dev(&local_run, 32);
    eprintln!(
        "--space world: world speed_dev {world:.2e} (reported {reported:.2e}; input {before:.2e}; re-timed in the parent's space {local:.2e}), {} keys",
        e["keys_out"]
    );
    assert!(world <= 1e-3, "{world}");
    assert!(local > 1e-2, "the rig must need world space: {local}");
    assert!(
        (world - reported).abs() <= 0.25 * world.max(reported),
        "{world} {reported}"
    );
    // --emit cubic follows the turn between keys
    let cubic = dir.path().join("cubic.gltf");
    let o = reparam_cli(&[
        common::s(&input),
        "-o",
        common::s(&cubic),
        "--space",
        "world",
        "--emit",
        "cubic",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let world_cubic = world_speed_dev(&cubic, 32);
    eprintln!("--space world --emit cubic: world speed_dev {world_cubic:.2e}");
    assert!(world_cubic <= 3e-4, "{world_cubic}");
    assert_valid(&[out, cubic]);
}

#[test]
fn with_orient_the_rider_looks_along_its_world_travel() {
    let dir = tempfile::tempdir().unwrap();
    let input = turntable(dir.path());
    let (out, report, _) = run(dir.path(), &input, &["--space", "world", "--orient"]);
    assert!(entry(&report, 0, 1)["notes"]
        .to_string()
        .contains("a new rotation channel"));
    let (pt, pq) = played::rotation(&out, 0, 1);
    let (lt, lq) = played::rotation(&out, 0, 0);
    let rider = track(&out, 0, 1);
    let world_at = |t: f64| {
        let r = rotate(slerp_at(&pt, &pq, t), common::evaluate(&rider, t));
        [0, 1, 2].map(|c| BASE[c] + r[c])
    };
    let mut worst = 0.0f64;
    for w in rider.times.windows(2) {
        let (a, b) = (world_at(w[0]), world_at(w[1]));
        let chord = [0, 1, 2].map(|c| b[c] - a[c]);
        let mid = 0.5 * (w[0] + w[1]);
        let view = rotate(
            slerp_at(&pt, &pq, mid),
            rotate(slerp_at(&lt, &lq, mid), [0.0, 0.0, -1.0]),
        );
        worst = worst.max(played::angle_deg(view, chord));
    }
    eprintln!("--space world --orient: the view within {worst:.3}° of the world travel");
    assert!(worst <= 1.0, "{worst}");
    assert_valid(&[out]);
}

#[test]
fn world_space_falls_back_with_a_note_where_it_cannot_compose() {
    let dir = tempfile::tempdir().unwrap();
    // the turntable's rotation in another animation
    let mut g = Gltf::new();
    let rider = g.node("Rider", &[], false);
    let table = g.node("Turntable", &[rider], true);
    let times = [0.0, 1.0, 2.0, 4.0];
    let turn: Vec<f64> = times
        .iter()
        .flat_map(|&t: &f64| [0.0, (0.3 * t).sin(), 0.0, (0.3 * t).cos()])
        .collect();
    g.node_channel(1, table, "rotation", (&times, &turn), "LINEAR");
    let walk = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.5, 0.0, 1.0, 3.0, 0.0, 1.0];
    g.node_channel(0, rider, "translation", (&times, &walk), "LINEAR");
    // and a dolly whose parent is re-timed too
    let cam = g.node("Cam", &[], false);
    let crane = g.node("Crane", &[cam], true);
    g.node_channel(2, crane, "translation", (&times, &walk), "LINEAR");
    g.node_channel(2, cam, "translation", (&times, &walk), "LINEAR");
    let input = g.write(dir.path(), "apart.gltf");
    let (out, report, _) = run(dir.path(), &input, &["--space", "world"]);
    let e = entry(&report, 0, 0);
    assert!(e["notes"].to_string().contains("another animation"), "{e}");
    let cam_entry = entry(&report, 2, 1);
    assert!(
        cam_entry["notes"].to_string().contains("re-timed too"),
        "{cam_entry}"
    );
    assert_valid(&[out]);
    // --space local keeps today's note; an unknown space is a usage error
    let (_, report, _) = run(dir.path(), &input, &[]);
    assert!(entry(&report, 2, 1)["notes"]
        .to_string()
        .contains("not in the world"));
    let o = reparam_cli(&[
        common::s(&input),
        "-o",
        common::s(&dir.path().join("x.glb")),
        "--space",
        "galaxy",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// A rig of the seeded sweep: a turntable at [`BASE`] turning about +Y at
/// `omega` rad/s over 0..`span` s keyed every `step` s, and a rider
/// keyed at `walk` (times, xyz values).
fn rig(dir: &Path, omega: f64, (span, step): (f64, f64), walk: (&[f64], &[f64])) -> PathBuf {
    let mut g = Gltf::new();
    let rider = g.node("Rider", &[], false);
    let table = g.node("Turntable", &[rider], true);
    g.doc["nodes"][table]["translation"] = json!(BASE);
    let n = (span / step).round() as usize;
    let times: Vec<f64> = (0..=n).map(|k| span * k as f64 / n as f64).collect();
    let turn: Vec<f64> = times
        .iter()
        .flat_map(|&t| [0.0, (0.5 * omega * t).sin(), 0.0, (0.5 * omega * t).cos()])
        .collect();
    g.node_channel(0, table, "rotation", (&times, &turn), "LINEAR");
    g.node_channel(0, rider, "translation", walk, "LINEAR");
    g.write(dir, "rig.gltf")
}

/// Twelve seeded rigs (a turntable at 0.2 to 1.5 rad/s, keyed every 0.25
/// to 0.75 s; a rider of 4 to 8 uneven LINEAR keys within 0.5 to 4 units)
/// play at constant world speed within 1e-3 (LINEAR) and 2e-4 (cubic),
/// and the report gives what the tests' own player measures.
#[test]
fn world_speed_holds_on_seeded_turntables() {
    let dir = tempfile::tempdir().unwrap();
    let mut next = crate::common::seeded(0x5eed_2026);
    let mut worst = (0.0f64, 0.0f64);
    for case in 0..12 {
        let omega = 0.2 + 1.3 * next();
        let span = 4.0 + 8.0 * next();
        let step = 0.25 + 0.5 * next();
        let keys = 4 + (next() * 5.0) as usize;
        let mut walk_t = vec![0.0];
        for _ in 1..keys {
            walk_t.push(walk_t.last().unwrap() + 0.3 + next());
        }
        let scale = span / walk_t[keys - 1];
        walk_t.iter_mut().for_each(|t| *t *= scale);
        // the rider stops when the table does, not an f32 step later
        walk_t[keys - 1] = span;
        let reach = 0.5 + 3.5 * next();
        let walk: Vec<f64> = (0..keys * 3)
            .map(|i| {
                if i % 3 == 1 {
                    0.3 * next()
                } else {
                    reach * (2.0 * next() - 1.0)
                }
            })
            .collect();
        let input = rig(dir.path(), omega, (span, step), (&walk_t, &walk));
        for emit in ["linear", "cubic"] {
            let (out, report, _) = run(dir.path(), &input, &["--space", "world", "--emit", emit]);
            let e = entry(&report, 0, 1);
            let world = world_speed_dev(&out, 32);
            let reported = e["moving_speed_dev_after"].as_f64().unwrap_or(f64::NAN);
            eprintln!(
                "case {case} {emit}: omega {omega:.2} step {step:.2} span {span:.1} keys {keys} reach {reach:.1}: {} world {world:.2e} reported {reported:.2e}, {} keys",
                e["status"], e["keys_out"]
            );
            assert_eq!(e["status"], "retimed", "{e}");
            let limit = if emit == "cubic" { 2e-4 } else { 1e-3 };
            assert!(world <= limit, "case {case} {emit}: {world}");
            // the report never claims a steadier speed than is played (to
            // 1e-6, where two players' f32 arithmetic differ)
            assert!(
                reported >= world - 1e-6 && reported <= 1.25 * world,
                "case {case} {emit}: {world} {reported}"
            );
            if emit == "cubic" {
                worst.1 = worst.1.max(world);
            } else {
                worst.0 = worst.0.max(world);
            }
        }
    }
    eprintln!(
        "seeded turntables: worst world speed_dev {:.2e} linear, {:.2e} cubic",
        worst.0, worst.1
    );
}
