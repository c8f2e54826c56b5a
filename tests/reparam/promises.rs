//! What the README and docs promise of the defaults, held on the cases a
//! new user meets first: keyed straight legs and corners (L and U dollies),
//! doubled key times, closed loops, cuts and holds, and the eases that back
//! up. Every figure is recomputed from the written file by the tests' own
//! code (`common::played`) and compared with the report.

use crate::common;

use common::played::{self, Keys};
use common::{read_json, reparam_cli, Gltf};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Uneven times for `n` keys over `duration` seconds (a fixed pattern).
fn uneven(n: usize, duration: f64) -> Vec<f64> {
    let mut t = vec![0.0];
    for k in 1..n {
        t.push(t[k - 1] + 1.0 + 0.9 * ((k * 7919 % 13) as f64 / 13.0 - 0.5));
    }
    let last = t[n - 1];
    t.iter().map(|x| x * duration / last).collect()
}

/// A one-node asset (node "Dolly") with one LINEAR translation channel.
fn write(dir: &Path, name: &str, times: &[f64], points: &[[f64; 3]]) -> PathBuf {
    let mut g = Gltf::new();
    let n = g.node("Dolly", &[], true);
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    g.node_channel(0, n, "translation", (times, &flat), "LINEAR");
    g.write(dir, name)
}

/// Re-times `input` into `dir/out.glb` with `args`; returns the output's
/// keys as the `gltf` crate reads them and the channel's report entry.
pub(crate) fn retime(dir: &Path, input: &Path, args: &[&str]) -> (Keys, Value, String) {
    let (out, report, stdout) = crate::rules::run(dir, input, args);
    let entry = report["files"][0]["channels"][0].clone();
    (played::translation(&out, 0, 0), entry, stdout)
}

/// The figure `key` of a report entry.
pub(crate) fn figure(e: &Value, key: &str) -> f64 {
    e[key].as_f64().unwrap_or_else(|| panic!("no {key} in {e}"))
}

/// The report's figures agree with the tests' own from the written file:
/// speeds to 1e-9 relative, keys_off and path_dev within 2× (path_dev is
/// sampled).
fn assert_honest(out: &Keys, e: &Value, input: &Keys) {
    let (dev, moving) = played::speed_devs(out);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12;
    assert!(close(dev, figure(e, "speed_dev_after")), "{dev}: {e}");
    assert!(
        close(moving, figure(e, "moving_speed_dev_after")),
        "{moving}: {e}"
    );
    let off = played::keys_off(out, &input.points);
    let reported = figure(e, "keys_off");
    assert!(
        off <= 2.0 * reported + 1e-9 && reported <= 2.0 * off + 1e-9,
        "keys_off {off}: {e}"
    );
    let stray = played::path_dev(input, out);
    let reported = figure(e, "path_dev");
    assert!(
        (stray - reported).abs() <= 1e-3 + 0.5 * stray.max(reported),
        "path_dev {stray}: {e}"
    );
}

/// An L: two 10-unit legs of four chords each meeting at a right angle.
fn l_dolly() -> Vec<[f64; 3]> {
    let mut p: Vec<[f64; 3]> = (0..5).map(|i| [2.5 * i as f64, 0.0, 0.0]).collect();
    p.extend((1..5).map(|i| [10.0, 2.5 * i as f64, 0.0]));
    p
}

#[test]
fn an_l_dolly_keeps_its_legs_straight_and_never_runs_past_the_corner() {
    let dir = tempfile::tempdir().unwrap();
    let pts = l_dolly();
    let input = write(dir.path(), "l.gltf", &uneven(pts.len(), 6.0), &pts);
    let (out, e, _) = retime(dir.path(), &input, &[]);
    assert_eq!(e["status"], "retimed", "{e}");
    assert_eq!(e["spline"], "shape-preserving");
    // every output point on the keyed L, none past the corner along x
    let keyed = Keys {
        times: uneven(pts.len(), 6.0),
        points: pts.clone(),
    };
    let off = out
        .points
        .iter()
        .map(|&q| played::to_path(&keyed, q))
        .fold(0.0, f64::max);
    let past = out.points.iter().map(|q| q[0] - 10.0).fold(0.0, f64::max);
    eprintln!("L: off the keyed L {off:.2e}, past the corner {past:.2e}");
    // (promised: 2e-3 and 1e-3 of a leg, 2e-2 and 1e-2 here; the legs are
    // kept to f32)
    assert!(off <= 1e-5, "off the L by {off}");
    assert!(past <= 1e-5, "past the corner by {past}");
    assert!(figure(&e, "moving_speed_dev_after") < 1e-4);
    assert_honest(&out, &e, &keyed);
}

#[test]
fn a_u_dolly_keeps_its_legs_on_their_lines() {
    let dir = tempfile::tempdir().unwrap();
    let mut pts: Vec<[f64; 3]> = (0..5).map(|i| [0.0, 2.5 * i as f64, 0.0]).collect();
    for k in 1..8 {
        let a = std::f64::consts::PI * (1.0 - k as f64 / 8.0);
        pts.push([2.5 + 2.5 * a.cos(), 10.0 + 2.5 * a.sin(), 0.0]);
    }
    pts.extend((0..5).map(|i| [5.0, 10.0 - 2.5 * i as f64, 0.0]));
    let times = uneven(pts.len(), 9.0);
    let input = write(dir.path(), "u.gltf", &times, &pts);
    let (out, e, _) = retime(dir.path(), &input, &[]);
    let leg = |q: &[f64; 3]| {
        if q[1] > 10.0 {
            0.0
        } else {
            q[0].abs().min((q[0] - 5.0).abs())
        }
    };
    let worst = out.points.iter().map(leg).fold(0.0, f64::max);
    eprintln!("U: legs within {worst:.2e} of their lines");
    // (promised: 1e-3 of a leg, 1e-2 here)
    assert!(worst <= 1e-5, "{worst}");
    assert!(figure(&e, "moving_speed_dev_after") < 1e-4);
    assert_honest(&out, &e, &Keys { times, points: pts });
}

#[test]
fn doubled_key_times_are_one_path_and_reported_as_played() {
    let dir = tempfile::tempdir().unwrap();
    // 30 keys of a wavy path, each but the ends written twice, 2e-5 apart
    let base: Vec<[f64; 3]> = (0..30)
        .map(|k| {
            let s = k as f64 / 29.0;
            [20.0 * s, 4.0 * (3.0 * s).sin(), 2.0 * s * s]
        })
        .collect();
    let t = uneven(30, 4.0);
    let (mut times, mut pts) = (Vec::new(), Vec::new());
    for k in 0..30 {
        times.push(t[k]);
        pts.push(base[k]);
        if k > 0 && k < 29 {
            times.push(t[k]);
            pts.push([base[k][0] + 2e-5, base[k][1], base[k][2]]);
        }
    }
    let input = write(dir.path(), "doubled.gltf", &times, &pts);
    let input_keys = played::translation(&input, 0, 0);
    let (_, moving_in) = played::speed_devs(&input_keys);
    let (out, e, _) = retime(dir.path(), &input, &[]);
    assert_eq!(e["status"], "retimed", "{e}");
    let (_, moving) = played::speed_devs(&out);
    eprintln!("doubled: moving speed_dev {moving:.2e} (input {moving_in:.2e})");
    assert!(moving <= 1e-4, "{moving}");
    let before = figure(&e, "moving_speed_dev_before");
    assert!(
        (before / moving_in - 1.0).abs() < 1e-9,
        "{before} {moving_in}"
    );
    assert!(
        e["notes"]
            .to_string()
            .contains("28 doubled key time(s) merged"),
        "{e}"
    );
    assert_honest(&out, &e, &input_keys);
}

#[test]
fn a_closed_orbit_plays_seamlessly_when_looped() {
    let dir = tempfile::tempdir().unwrap();
    let pts: Vec<[f64; 3]> = (0..13)
        .map(|k| {
            let a = std::f64::consts::TAU * (k % 12) as f64 / 12.0;
            [5.0 * a.cos(), 1.0, 5.0 * a.sin()]
        })
        .collect();
    let times = uneven(13, 6.0);
    let input = write(dir.path(), "orbit.gltf", &times, &pts);
    let (out, e, _) = retime(dir.path(), &input, &[]);
    let (seam, inner) = played::seam_turn(&out);
    let n = out.times.len();
    let speed = |i: usize| {
        let (a, b) = (out.points[i], out.points[i + 1]);
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        d / (out.times[i + 1] - out.times[i])
    };
    let across = (speed(n - 2) / speed(0) - 1.0).abs();
    eprintln!(
        "orbit: seam turn {seam:.3} deg, largest other {inner:.3} deg, speed across {across:.1e}"
    );
    assert!(seam <= 1.5 * inner, "{seam} {inner}");
    assert!(across <= 1e-3, "{across}");
    assert!(e["notes"].to_string().contains("closed loop"), "{e}");
    assert_honest(
        &out,
        &e,
        &Keys {
            times: times.clone(),
            points: pts.clone(),
        },
    );
    // fitted open on request, the seam turns as the end chords do
    let (open, _, _) = retime(dir.path(), &input, &["--loop", "no"]);
    let (seam_open, _) = played::seam_turn(&open);
    assert!(seam_open > 10.0, "{seam_open}");
}

#[test]
fn a_cut_and_a_hold_are_reported_as_the_whole_channel_plays() {
    let dir = tempfile::tempdir().unwrap();
    let times = [0.0, 0.4, 1.0, 1.5, 2.0, 2.0, 2.6, 3.0, 4.0];
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.5, 0.0],
        [3.0, 0.0, 0.0],
        [3.0, 0.0, 0.0], // a hold of 0.5 s
        [4.0, 1.0, 0.0],
        [10.0, 0.0, 0.0], // a cut at 2 s
        [11.0, 1.0, 0.0],
        [12.0, 1.0, 1.0],
        [14.0, 0.0, 1.0],
    ];
    let input = write(dir.path(), "cut.gltf", &times, &pts);
    let (out, e, _) = retime(dir.path(), &input, &[]);
    assert_eq!(e["status"], "retimed", "{e}");
    let keyed = played::translation(&input, 0, 0);
    assert_honest(&out, &e, &keyed);
    // each side even on its own; the hold kept
    for (a, b) in [(0.0, 2.0), (2.0, 4.0)] {
        let (_, dev) = played::speed_devs_between(&out, a, b);
        assert!(dev < 1e-4, "{a}..{b}: {dev}");
    }
    assert!((figure(&e, "hold_time") - 0.5).abs() < 1e-6, "{e}");
}

/// A helix of 240 keys at uneven times whose arc length is exactly
/// proportional to its height: the signed distance along it (and along
/// its straight extensions) is read off y.
pub(crate) fn helix(dir: &Path) -> (PathBuf, f64, f64) {
    let n = 240;
    let times = uneven(n, 8.0);
    let pts: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            let a = 6.0 * std::f64::consts::PI * u;
            [3.0 * a.cos(), 10.0 * u, 3.0 * a.sin()]
        })
        .collect();
    (write(dir, "helix.gltf", &times, &pts), 0.0, 10.0)
}

/// Penner's back, elastic and bounce, in the forms of easings.net, with
/// elastic mapped affinely to end at 0 and 1 (as docs/eases.md says).
fn penner(name: &str, x: f64) -> f64 {
    use std::f64::consts::PI;
    let (c1, c4, c5) = (1.70158, 2.0 * PI / 3.0, 2.0 * PI / 4.5);
    let (c2, c3) = (c1 * 1.525, c1 + 1.0);
    let bounce = |x: f64| {
        let (n1, d1) = (7.5625, 2.75);
        if x < 1.0 / d1 {
            n1 * x * x
        } else if x < 2.0 / d1 {
            let x = x - 1.5 / d1;
            n1 * x * x + 0.75
        } else if x < 2.5 / d1 {
            let x = x - 2.25 / d1;
            n1 * x * x + 0.9375
        } else {
            let x = x - 2.625 / d1;
            n1 * x * x + 0.984375
        }
    };
    let norm = |g: &dyn Fn(f64) -> f64, x: f64| (g(x) - g(0.0)) / (g(1.0) - g(0.0));
    let g_in = |x: f64| -(2f64.powf(10.0 * x - 10.0)) * ((x * 10.0 - 10.75) * c4).sin();
    let g_io = |x: f64| -(2f64.powf(10.0 * x - 10.0)) * ((x * 10.0 - 11.125) * c5).sin();
    match name {
        "ease-in-back" => c3 * x.powi(3) - c1 * x * x,
        "ease-out-back" => 1.0 + c3 * (x - 1.0).powi(3) + c1 * (x - 1.0).powi(2),
        "ease-in-out-back" if x < 0.5 => (2.0 * x).powi(2) * ((c2 + 1.0) * 2.0 * x - c2) / 2.0,
        "ease-in-out-back" => {
            ((2.0 * x - 2.0).powi(2) * ((c2 + 1.0) * (2.0 * x - 2.0) + c2) + 2.0) / 2.0
        }
        "ease-in-elastic" => norm(&g_in, x),
        "ease-out-elastic" => 1.0 - norm(&g_in, 1.0 - x),
        "ease-in-out-elastic" if x < 0.5 => norm(&g_io, 2.0 * x) / 2.0,
        "ease-in-out-elastic" => 1.0 - norm(&g_io, 2.0 - 2.0 * x) / 2.0,
        "ease-out-bounce" => bounce(x),
        "ease-in-bounce" => 1.0 - bounce(1.0 - x),
        "ease-in-out-bounce" if x < 0.5 => (1.0 - bounce(1.0 - 2.0 * x)) / 2.0,
        "ease-in-out-bounce" => (1.0 + bounce(2.0 * x - 1.0)) / 2.0,
        "smoothstep" => x * x * (3.0 - 2.0 * x),
        "ease-in-out-sine" => -((PI * x).cos() - 1.0) / 2.0,
        _ => panic!("{name}"),
    }
}

/// How far the played helix `out` (from height `y0` to `y1`) is from the
/// ease `name`: the largest gap of the signed distance along it (a share
/// of its length) at 9 points of every interval, and the lowest distance.
pub(crate) fn off_the_ease(out: &Keys, name: &str, (y0, y1): (f64, f64)) -> (f64, f64) {
    let (t0, t1) = (out.times[0], out.times[out.times.len() - 1]);
    let s = |q: [f64; 3]| (q[1] - y0) / (y1 - y0);
    let mut worst: f64 = 0.0;
    let mut lowest: f64 = 0.0;
    for k in 0..out.times.len() - 1 {
        for j in 0..=8 {
            let u = j as f64 / 8.0;
            let t = out.times[k] + u * (out.times[k + 1] - out.times[k]);
            let at = s(out.points[k]) + u * (s(out.points[k + 1]) - s(out.points[k]));
            worst = worst.max((at - penner(name, (t - t0) / (t1 - t0))).abs());
            lowest = lowest.min(at);
        }
    }
    (worst, lowest)
}

#[test]
fn eases_that_back_up_follow_their_curve_off_the_ends_of_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let (input, y0, y1) = helix(dir.path());
    for name in [
        "ease-in-back",
        "ease-out-back",
        "ease-in-out-back",
        "ease-in-elastic",
        "ease-out-elastic",
        "ease-in-out-elastic",
        "ease-in-bounce",
        "ease-out-bounce",
        "ease-in-out-bounce",
        "smoothstep",
        "ease-in-out-sine",
    ] {
        let (out, e, stdout) = retime(dir.path(), &input, &["--ease", name, "--allow-backtrack"]);
        assert_eq!(e["status"], "retimed", "{name}: {e}\n{stdout}");
        let (worst, lowest) = off_the_ease(&out, name, (y0, y1));
        let reported = figure(&e, "ease_err");
        eprintln!(
            "{name}: {} keys, ease_err {worst:.2e} (reported {reported:.2e}), lowest {lowest:.3}",
            out.times.len()
        );
        assert!(worst <= 1e-3, "{name}: {worst}");
        assert!(
            reported <= 2.0 * worst + 2e-4 && worst <= 2.0 * reported + 2e-4,
            "{name}: {reported}"
        );
        if name == "ease-in-back" {
            // backs up behind the start by 10 % of the length, as the ease asks
            assert!((lowest + 0.1).abs() < 2e-3, "{lowest}");
        }
    }
}

#[test]
fn eases_that_back_up_keep_holds_bounds_and_keys() {
    let dir = tempfile::tempdir().unwrap();
    let camera = common::fixture("camera_path.gltf");
    let backing = [
        "ease-in-back",
        "ease-out-back",
        "ease-in-out-back",
        "ease-in-elastic",
        "ease-out-elastic",
        "ease-in-out-elastic",
        "ease-in-bounce",
        "ease-out-bounce",
        "ease-in-out-bounce",
    ];
    // the quick-start camera, with its 0.1 s hold: every one re-timed,
    // meeting every target, the hold kept
    for name in backing {
        let out = dir.path().join("cam.glb");
        let report = dir.path().join("cam.json");
        let o = reparam_cli(&[
            camera.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "--ease",
            name,
            "--allow-backtrack",
        ]);
        assert!(o.status.success(), "{name}");
        let e = read_json(&report)["files"][0]["channels"][0].clone();
        assert_eq!(e["status"], "retimed", "{name}: {e}");
        assert_eq!(e["missed"], serde_json::json!([]), "{name}: {e}");
        assert!((figure(&e, "hold_time") - 0.1).abs() < 1e-6, "{name}: {e}");
    }
    // under a stated bound the played path stays within it of the path
    // extended past its ends; CUBICSPLINE output keeps the input keys
    let (helix, _, _) = helix(dir.path());
    for (name, args) in [
        ("ease-in-back", vec!["--tolerance", "1%"]),
        (
            "ease-out-elastic",
            vec!["--tolerance", "0.1%", "--emit", "cubic"],
        ),
        ("ease-out-elastic", vec!["--emit", "cubic"]),
    ] {
        let mut all = vec!["--ease", name, "--allow-backtrack"];
        all.extend(args.iter().copied());
        let out = dir.path().join("h.glb");
        let report = dir.path().join("h.json");
        let mut cmd = vec![
            helix.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ];
        cmd.extend(all.iter().copied());
        assert!(reparam_cli(&cmd).status.success());
        let e = read_json(&report)["files"][0]["channels"][0].clone();
        eprintln!(
            "{name} {args:?}: {} keys, missed {}",
            e["keys_out"], e["missed"]
        );
        assert_eq!(e["missed"], serde_json::json!([]), "{name} {args:?}: {e}");
    }
}

/// 900 keys about 1/30 s apart (0.35 to 1.65 frames) from 170 s on, on an
/// arc of radius 33 turning 0.75 to 2.3 mrad a key, 36 units from the
/// origin, as a capture writes: each key comes within f32 steps of the line through its
/// neighbours, and none is a corner. The curve is smooth, so the keys
/// fall on the 30 fps grid and play at constant speed.
#[test]
fn densely_keyed_gentle_curves_have_no_corners() {
    let dir = tempfile::tempdir().unwrap();
    let n = 900;
    // late in a take, where f32 times are 1.5e-5 s apart
    let mut times = vec![170.0];
    let mut arc = vec![0.0];
    for k in 1..n {
        let f = 1.0 + 0.65 * ((k * 7919 % 101) as f64 / 50.0 - 1.0);
        times.push(times[k - 1] + f / 30.0);
        // the keys unevenly along the arc too: the speed wanders
        arc.push(arc[k - 1] + 0.05 * (1.0 + 0.5 * (k as f64 / 37.0).sin()));
    }
    let r = 33.0;
    let pts: Vec<[f64; 3]> = arc
        .iter()
        .map(|s| {
            [
                -10.0 + r * (s / r).cos() - r,
                -8.5 + 0.01 * s,
                36.0 + r * (s / r).sin(),
            ]
        })
        .collect();
    let input = write(dir.path(), "capture.gltf", &times, &pts);
    let (out, e, _) = retime(dir.path(), &input, &[]);
    let grid = ((times[n - 1] - times[0]) * 30.0).ceil() as usize + 1;
    let (_, moving) = played::speed_devs(&out);
    eprintln!(
        "dense gentle curve: {} keys for a grid of {grid}, speed_dev while moving {moving:.2e}",
        out.times.len()
    );
    assert!(moving <= 1e-4, "{moving}");
    assert!(
        out.times.len() <= grid + 1,
        "{} keys: corners were keyed",
        out.times.len()
    );
    assert_honest(&out, &e, &Keys { times, points: pts });
}
