//! `--speed V` and `--duration T`: the moving part takes length / V or T
//! less the holds, from the path's own start time; holds keep their
//! durations; siblings and followers follow; other channels keep their
//! times. Every figure is recomputed from the written file
//! (`common::played`, the `gltf` crate).

use crate::common;
use crate::rules::{assert_unchanged, entry, run, time_at_point, track, turning};

use common::played::{self, Keys};
use common::{assert_valid, reparam_cli, stderr, Gltf};
use std::path::{Path, PathBuf};

/// An S-curve 24 units long or so, keyed at 13 uneven times from 1 s to
/// 9 s, with a 0.5 s hold at its 7th key when `hold`.
fn s_curve(hold: bool) -> (Vec<f64>, Vec<[f64; 3]>) {
    let mut times = vec![1.0];
    for k in 1..13 {
        times.push(times[k - 1] + 0.3 + 0.8 * ((k * 5 % 7) as f64 / 7.0));
    }
    let mut points: Vec<[f64; 3]> = (0..13)
        .map(|k| {
            let s = k as f64 / 12.0;
            [20.0 * s, 0.5 * s, 4.0 * (std::f64::consts::TAU * s).sin()]
        })
        .collect();
    if hold {
        // the 7th key again, half a second later; the rest moved on
        points.insert(7, points[6]);
        times.insert(7, times[6] + 0.5);
        for t in times.iter_mut().skip(8) {
            *t += 0.5;
        }
    }
    (times, points)
}

/// A one-node asset ("Dolly") with a LINEAR translation channel.
fn dolly(dir: &Path, name: &str, (times, points): (&[f64], &[[f64; 3]])) -> PathBuf {
    let mut g = Gltf::new();
    let n = g.node("Dolly", &[], true);
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    g.node_channel(0, n, "translation", (times, &flat), "LINEAR");
    g.write(dir, name)
}

/// Each key interval that moves: (start, end, played speed).
fn speeds(k: &Keys) -> Vec<(f64, f64, f64)> {
    (0..k.times.len() - 1)
        .filter(|&i| !played::is_jump(k.times[i], k.times[i + 1]))
        .filter_map(|i| {
            let (a, b) = (k.points[i], k.points[i + 1]);
            let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            (d > 0.0).then(|| {
                let dt = k.times[i + 1] - k.times[i];
                (k.times[i], k.times[i + 1], d / dt)
            })
        })
        .collect()
}

/// Seconds the played keys stand still (intervals that do not move).
fn held(k: &Keys) -> f64 {
    (0..k.times.len() - 1)
        .filter(|&i| k.points[i] == k.points[i + 1])
        .map(|i| k.times[i + 1] - k.times[i])
        .sum()
}

#[test]
fn speed_3_plays_at_3_units_per_second_and_takes_length_over_3() {
    let dir = tempfile::tempdir().unwrap();
    let (times, points) = s_curve(false);
    let input = dolly(dir.path(), "s.gltf", (&times, &points));
    let (out, report, _) = run(dir.path(), &input, &["--speed", "3"]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "retimed", "{e}");
    let keys = played::translation(&out, 0, 0);
    let worst = speeds(&keys)
        .iter()
        .map(|s| (s.2 - 3.0).abs())
        .fold(0.0, f64::max);
    let length = played::length(&keys);
    let (t0, t1) = (keys.times[0], *keys.times.last().unwrap());
    eprintln!(
        "--speed 3: every interval within {worst:.2e} units/s of 3; {:.6} s for a length of {length:.6} (length/3 = {:.6} s)",
        t1 - t0,
        length / 3.0
    );
    assert!(worst <= 1e-4, "{worst}");
    assert_eq!(t0, times[0], "the path keeps its start time");
    assert!(((t1 - t0) - length / 3.0).abs() <= 1e-4, "{t1}");
    let after = e["duration_after"].as_f64().unwrap();
    assert!((after - (t1 - t0)).abs() < 1e-6, "{e}");
    assert!(
        e["notes"].to_string().contains("the clip's length changed"),
        "{e}"
    );
    // the same keys, CUBICSPLINE: the Hermite speed densely sampled
    let cubic = dir.path().join("cubic.glb");
    let o = reparam_cli(&[
        common::s(&input),
        "-o",
        common::s(&cubic),
        "--speed",
        "3",
        "--emit",
        "cubic",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tr = track(&cubic, 0, 0);
    let (c0, c1) = tr.time_range().unwrap();
    let n = 20_000;
    let mut worst = 0.0f64;
    for i in 0..n {
        let (a, b) = (
            c0 + (c1 - c0) * i as f64 / n as f64,
            c0 + (c1 - c0) * (i + 1) as f64 / n as f64,
        );
        let (pa, pb) = (common::evaluate(&tr, a), common::evaluate(&tr, b));
        let d = (0..3).map(|c| (pb[c] - pa[c]).powi(2)).sum::<f64>().sqrt();
        worst = worst.max((d / (b - a) / 3.0 - 1.0).abs());
    }
    eprintln!("--speed 3 --emit cubic: speed within {worst:.2e} of 3");
    assert!(worst <= 3e-4, "{worst}");
    assert_valid(&[out, cubic]);
}

#[test]
fn duration_20_takes_20_seconds_at_constant_speed_and_holds_keep_theirs() {
    let dir = tempfile::tempdir().unwrap();
    let (times, points) = s_curve(true);
    let input = dolly(dir.path(), "s.gltf", (&times, &points));
    let (out, report, _) = run(dir.path(), &input, &["--duration", "20"]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "retimed", "{e}");
    let keys = played::translation(&out, 0, 0);
    let (t0, t1) = (keys.times[0], *keys.times.last().unwrap());
    let (_, moving) = played::speed_devs(&keys);
    let hold = held(&keys);
    eprintln!(
        "--duration 20: {:.6} s, moving speed_dev {moving:.2e}, held {hold:.6} s",
        t1 - t0
    );
    assert_eq!(t0, times[0]);
    assert!(((t1 - t0) - 20.0).abs() <= 2e-3, "{}", t1 - t0);
    assert!(moving <= 1e-4, "{moving}");
    assert!(
        (hold - 0.5).abs() <= 1e-5,
        "the hold keeps its 0.5 s: {hold}"
    );
    // --speed keeps the hold too, and takes its length / V besides
    let (out, _, _) = run(dir.path(), &input, &["--speed", "2"]);
    let keys = played::translation(&out, 0, 0);
    let length = played::length(&keys);
    let span = keys.times.last().unwrap() - keys.times[0];
    assert!((held(&keys) - 0.5).abs() <= 1e-5);
    assert!((span - 0.5 - length / 2.0).abs() <= 1e-4, "{span} {length}");
    // a duration the holds take whole is left, with a warning
    let (_, report, _) = run(dir.path(), &input, &["--duration", "0.4"]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "left", "{e}");
    assert!(e["notes"].to_string().contains("no time is left"), "{e}");
}

#[test]
fn a_jump_stays_a_jump_and_both_sides_play_at_the_speed() {
    let dir = tempfile::tempdir().unwrap();
    let times = [0.0, 0.4, 2.0, 2.0, 2.5, 4.0];
    let points = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [4.0, 1.0, 0.0],
        [10.0, 0.0, 0.0],
        [10.0, 3.0, 0.0],
        [10.0, 4.0, 2.0],
    ];
    let input = dolly(dir.path(), "jump.gltf", (&times, &points));
    let (out, report, _) = run(dir.path(), &input, &["--speed", "1.5"]);
    assert_eq!(entry(&report, 0, 0)["status"], "retimed");
    let keys = played::translation(&out, 0, 0);
    let worst = speeds(&keys)
        .iter()
        .map(|s| (s.2 / 1.5 - 1.0).abs())
        .fold(0.0, f64::max);
    let jumps = (0..keys.times.len() - 1)
        .filter(|&i| played::is_jump(keys.times[i], keys.times[i + 1]))
        .count();
    eprintln!("jump at --speed 1.5: speeds within {worst:.2e}, {jumps} jump");
    assert!(worst <= 1e-4, "{worst}");
    assert_eq!(jumps, 1);
    assert_valid(&[out]);
}

#[test]
fn siblings_and_followers_follow_and_other_channels_keep_their_times() {
    use crate::rules::{curve, TIMES};
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let cam = g.node("Cam", &[], false);
    let dolly = g.node("Dolly", &[cam], true);
    let other = g.node("Other", &[], true);
    let path = curve(3.0, [0.0, 0.0, 0.0]);
    g.node_channel(0, dolly, "translation", (&TIMES, &path), "LINEAR");
    let turn = turning(90.0);
    g.node_channel(0, dolly, "rotation", (&TIMES, &turn), "LINEAR");
    g.node_channel(0, cam, "rotation", (&TIMES, &turn), "LINEAR");
    let scales: Vec<f64> = TIMES.iter().flat_map(|&t| [1.0 + t, 1.0, 1.0]).collect();
    g.node_channel(0, other, "scale", (&TIMES, &scales), "LINEAR");
    let input = g.write(dir.path(), "rig.gltf");
    let (out, report, _) = run(dir.path(), &input, &["--speed", "0.7"]);
    let e = entry(&report, 0, 0);
    assert_eq!(e["status"], "retimed", "{e}");
    assert_eq!(e["siblings"][0], "animations[0].channels[1]", "{e}");
    assert_eq!(e["descendants"][0], "animations[0].channels[2]", "{e}");
    let moved = track(&out, 0, 0);
    let end = moved.time_range().unwrap().1;
    assert!(end > 2.0 * TIMES[8], "a slow pace: {end}");
    // each rotation key is kept; it shows where the dolly passes the
    // translation key of its time (within a frame: siblings follow the
    // translation's keys), and the rotations end with it
    let mut worst = 0.0f64;
    for c in [1, 2] {
        let now = track(&out, 0, c);
        assert_eq!(now.time_range().unwrap().1, end, "channel {c} ends with it");
        for k in 0..TIMES.len() {
            let p = [path[3 * k], path[3 * k + 1], path[3 * k + 2]];
            let want = &turn[4 * k..4 * k + 4];
            let at = (0..now.len())
                .find(|&i| (0..4).all(|j| (now.key_value(i)[j] - want[j]).abs() < 1e-6))
                .unwrap_or_else(|| panic!("channel {c}: key {k} is not kept"));
            worst = worst.max((now.times[at] - time_at_point(&moved, p)).abs());
        }
    }
    eprintln!("--speed 0.7: sibling and follower keys within {worst:.2e} s of the dolly's");
    assert!(worst <= 1.0 / 30.0, "{worst}");
    assert_unchanged(&input, &out, 0, 3);
    assert_valid(&[out]);
}

#[test]
fn speed_and_duration_conflict_and_want_positive_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let (times, points) = s_curve(false);
    let input = dolly(dir.path(), "s.gltf", (&times, &points));
    let out = dir.path().join("out.glb");
    for bad in [
        &["--speed", "3", "--duration", "20"][..],
        &["--speed", "3", "--samples", "50"],
        &["--duration", "20", "--samples", "50"],
        &["--speed", "0"],
        &["--speed", "-2"],
        &["--duration", "inf"],
        &["--duration", "NaN"],
    ] {
        let mut args = vec![common::s(&input), "-o", common::s(&out)];
        args.extend_from_slice(bad);
        let o = reparam_cli(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(!out.exists(), "{bad:?} wrote a file");
    }
}

/// Ten seeded paths (5 to 16 LINEAR keys, gaps of 0.1 to 2 s, a hold in
/// every other one) at a seeded `--speed` (0.5 to 20 units/s) and
/// `--duration` (2 to 60 s): every moving interval plays within 1e-4 of
/// V, the path takes length / V, and T within 2e-3 s at constant speed.
#[test]
fn seeded_paths_keep_the_speed_and_duration_asked() {
    let dir = tempfile::tempdir().unwrap();
    let mut next = crate::common::seeded(0x9ace_2026);
    let (mut worst_v, mut worst_t) = (0.0f64, 0.0f64);
    for case in 0..10 {
        let n = 5 + (next() * 12.0) as usize;
        let mut times = vec![next() * 2.0];
        let mut points = vec![[0.0; 3]];
        let (mut heading, step) = (0.0f64, 0.5 + 5.0 * next());
        for k in 1..n {
            times.push(times[k - 1] + 0.1 + 1.9 * next());
            heading += 1.5 * (2.0 * next() - 1.0);
            let p = points[k - 1];
            let d = step * (0.3 + next());
            points.push([
                p[0] + d * heading.cos(),
                p[1] + 0.3 * d * (next() - 0.5),
                p[2] + d * heading.sin(),
            ]);
        }
        if case % 2 == 1 {
            let at = n / 2;
            points.insert(at, points[at - 1]);
            times.insert(at, times[at - 1] + 0.4);
            times.iter_mut().skip(at + 1).for_each(|t| *t += 0.4);
        }
        let input = dolly(dir.path(), "seeded.gltf", (&times, &points));
        let v = 0.5 + 19.5 * next();
        let (out, _, _) = run(dir.path(), &input, &["--speed", &format!("{v}")]);
        let keys = played::translation(&out, 0, 0);
        let off = speeds(&keys)
            .iter()
            .map(|s| (s.2 / v - 1.0).abs())
            .fold(0.0, f64::max);
        let length = played::length(&keys);
        let took = keys.times.last().unwrap() - keys.times[0] - held(&keys);
        let t = 2.0 + 58.0 * next();
        let (out, _, _) = run(dir.path(), &input, &["--duration", &format!("{t}")]);
        let keys = played::translation(&out, 0, 0);
        let span = keys.times.last().unwrap() - keys.times[0];
        let (_, moving) = played::speed_devs(&keys);
        eprintln!("case {case}: {n} keys, --speed {v:.6}: within {off:.2e} of V, {took:.4} s for length/V {:.4}; --duration {t:.6}: {span:.6} s, speed_dev {moving:.2e}", length / v);
        assert!(off <= 1e-4, "case {case}: {off}");
        assert!(
            (took - length / v).abs() <= 1e-4 * took,
            "case {case}: {took}"
        );
        assert_eq!(
            keys.times[0],
            f64::from(times[0] as f32),
            "case {case}: the start time"
        );
        assert!((span - t).abs() <= 2e-3, "case {case}: {span}");
        assert!(moving <= 1e-4, "case {case}: {moving}");
        (worst_v, worst_t) = (worst_v.max(off), worst_t.max((span - t).abs()));
    }
    eprintln!("seeded paths: speed within {worst_v:.2e} of V, duration within {worst_t:.2e} s");
}
