//! Targets a caller sets (`Options::targets`, `--target NAME=VALUE`) are
//! held all the way down: a stricter one is met or named as missed, a
//! looser one buys fewer keys. Figures are recomputed from the written
//! file by the tests' own code.

use crate::common;
use crate::promises::{figure, retime};

use common::played;
use gltf_pace::{retime_track, Interpolation, Options, Targets, Track};

/// The eases with closed forms (easings.net; expo made continuous, as
/// docs/eases.md says) whose steep parts outrun 30 keys/s.
fn closed_form(name: &str, x: f64) -> f64 {
    let lift = 2f64.powi(-10);
    match name {
        "ease-in-out-circ" if x < 0.5 => (1.0 - (1.0 - (2.0 * x).powi(2)).sqrt()) / 2.0,
        "ease-in-out-circ" => ((1.0 - (2.0 - 2.0 * x).powi(2)).sqrt() + 1.0) / 2.0,
        "ease-in-expo" => (2f64.powf(10.0 * x - 10.0) - lift) / (1.0 - lift),
        "ease-in-out-quint" if x < 0.5 => 16.0 * x.powi(5),
        "ease-in-out-quint" => 1.0 - (2.0 - 2.0 * x).powi(5) / 2.0,
        _ => panic!("{name}"),
    }
}

/// How far `out` plays from the ease `name`: the distance travelled along
/// the played polyline, a share of its length, against the ease at 9
/// points of every interval.
fn played_off(out: &played::Keys, name: &str) -> f64 {
    let p = &out.points;
    let gap = |k: usize| {
        let d: f64 = (0..3).map(|i| (p[k + 1][i] - p[k][i]).powi(2)).sum();
        d.sqrt()
    };
    let run: Vec<f64> = std::iter::once(0.0)
        .chain((0..p.len() - 1).scan(0.0, |sum, k| {
            *sum += gap(k);
            Some(*sum)
        }))
        .collect();
    let length = run[p.len() - 1];
    let (t0, t1) = (out.times[0], out.times[out.times.len() - 1]);
    let mut worst: f64 = 0.0;
    for (k, (w, from)) in out.times.windows(2).zip(&run).enumerate() {
        for j in 0..=8 {
            let u = j as f64 / 8.0;
            let t = w[0] + u * (w[1] - w[0]);
            let s = (from + u * gap(k)) / length;
            worst = worst.max((s - closed_form(name, (t - t0) / (t1 - t0))).abs());
        }
    }
    worst
}

#[test]
fn a_stricter_ease_target_is_met_and_a_looser_one_takes_fewer_keys() {
    let dir = tempfile::tempdir().unwrap();
    let input = crate::common::fixture("camera_path.gltf");
    for name in ["ease-in-out-circ", "ease-in-expo", "ease-in-out-quint"] {
        let run = |target: Option<&str>| {
            // the fixture holds still for a while: without the hold the ease
            // runs over the whole clip
            let mut args = vec!["--ease", name, "--holds", "drop"];
            if let Some(t) = target {
                args.extend(["--target", t]);
            }
            let (out, e, _) = retime(dir.path(), &input, &args);
            assert_eq!(e["status"], "retimed", "{name} {target:?}: {e}");
            (out.times.len(), played_off(&out, name), e)
        };
        let (keys, worst, _) = run(None);
        let (strict_keys, strict, e) = run(Some("ease-err=1e-4"));
        let (loose_keys, loose, _) = run(Some("ease-err=1e-2"));
        eprintln!(
            "{name}: 1e-3: {keys} keys, {worst:.2e}; 1e-4: {strict_keys} keys, {strict:.2e} \
             (reported {:.2e}); 1e-2: {loose_keys} keys, {loose:.2e}",
            figure(&e, "ease_err")
        );
        assert!(worst <= 1e-3 && loose <= 1e-2, "{worst} {loose}");
        // met, measured independently, or missed and said so
        let missed = e["missed"].to_string();
        assert!(
            strict <= 1e-4 || missed.contains("1e-4"),
            "{name}: {strict} and {missed}"
        );
        assert!(figure(&e, "ease_err") <= 1e-4 || missed.contains("1e-4"));
        assert!(strict_keys > keys && loose_keys < keys, "{name}");
    }
}

/// A 3-unit helix keyed unevenly at 40 points over 4 s.
fn helix_track() -> Track {
    let n = 40;
    let mut times = Vec::new();
    let mut values = Vec::new();
    for k in 0..n {
        let u = k as f64 / (n - 1) as f64;
        times.push(4.0 * (u + 0.15 * (7.0 * u).sin() / 7.0));
        let a = 4.0 * std::f64::consts::PI * u;
        values.extend([3.0 * a.cos(), 2.0 * u, 3.0 * a.sin()]);
    }
    Track {
        times,
        width: 3,
        interpolation: Interpolation::Linear,
        values,
    }
}

#[test]
fn a_library_caller_asking_for_1e5_gets_it_or_a_miss_naming_it() {
    let track = helix_track();
    for goal in [1e-5, 1e-7] {
        let mut targets = Targets::default();
        targets.linear_speed = goal;
        targets.keys_off = goal;
        let mut opts = Options::default();
        opts.targets = targets;
        let done = retime_track(&track, &[], &opts).unwrap();
        let out = done.track.expect("re-timed");
        let keys = played::Keys {
            times: out.times.clone(),
            points: out.values.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        let input = played::Keys {
            times: track.times.clone(),
            points: track.values.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        let (_, moving) = played::speed_devs(&keys);
        let off = played::keys_off(&keys, &input.points);
        let said: Vec<String> = done.report.missed.iter().map(|m| m.to_string()).collect();
        let named = |what: &str| {
            said.iter()
                .any(|m| m.contains(what) && m.contains(&format!("{goal:e}")))
        };
        eprintln!(
            "{goal:e}: {} keys, speed {moving:.2e}, keys_off {off:.2e}, missed {said:?}",
            out.times.len()
        );
        assert!(
            moving <= goal || named("speed"),
            "{goal}: speed {moving}, {said:?}"
        );
        assert!(
            off <= goal * 1.01 || named("off the played path"),
            "{goal}: keys_off {off}, {said:?}"
        );
    }
}

/// Six seeded paths (8 to 20 uneven LINEAR keys, turns up to 80° a key)
/// under the three steep eases at `--target ease-err=1e-4`, and at constant
/// speed under `--target linear-speed=1e-5`: each target is met, measured
/// from the written file, or named as missed with the figure played.
#[test]
fn targets_hold_on_seeded_paths() {
    let dir = tempfile::tempdir().unwrap();
    let mut next = crate::common::seeded(0x7a26_2026);
    let (mut worst_ease, mut worst_speed, mut named) = (0.0f64, 0.0f64, 0);
    for case in 0..6 {
        let n = 8 + (next() * 13.0) as usize;
        let mut times = vec![0.0];
        let (mut p, mut heading) = ([0.0f64; 3], 0.0f64);
        let mut flat = p.to_vec();
        for k in 1..n {
            times.push(times[k - 1] + 0.2 + 1.2 * next());
            heading += 1.4 * (2.0 * next() - 1.0);
            let d = 0.5 + 3.0 * next();
            p = [
                p[0] + d * heading.cos(),
                p[1] + 0.5 * d * (next() - 0.5),
                p[2] + d * heading.sin(),
            ];
            flat.extend(p);
        }
        let mut g = common::Gltf::new();
        let node = g.node("Path", &[], true);
        g.node_channel(0, node, "translation", (&times, &flat), "LINEAR");
        let input = g.write(dir.path(), &format!("seeded{case}.gltf"));
        for name in ["ease-in-out-circ", "ease-in-expo", "ease-in-out-quint"] {
            let args = ["--ease", name, "--target", "ease-err=1e-4"];
            let (out, e, _) = retime(dir.path(), &input, &args);
            let off = played_off(&out, name);
            let missed = e["missed"].to_string();
            eprintln!(
                "case {case} {name}: {} keys, {off:.2e} off the ease (missed: {missed})",
                out.times.len()
            );
            assert!(
                off <= 1e-4 || missed.contains("1e-4"),
                "case {case} {name}: {off} {missed}"
            );
            named += usize::from(off > 1e-4);
            worst_ease = worst_ease.max(if off <= 1e-4 { off } else { 0.0 });
        }
        let (out, e, _) = retime(dir.path(), &input, &["--target", "linear-speed=1e-5"]);
        let (_, moving) = played::speed_devs(&out);
        let missed = e["missed"].to_string();
        eprintln!(
            "case {case} constant: {} keys, speed_dev {moving:.2e} (missed: {missed})",
            out.times.len()
        );
        assert!(
            moving <= 1e-5 || missed.contains("1e-5"),
            "case {case}: {moving} {missed}"
        );
        // a named miss gives the figure played
        assert!((figure(&e, "moving_speed_dev_after") - moving).abs() <= 1e-9 + 1e-6 * moving);
        named += usize::from(moving > 1e-5);
        worst_speed = worst_speed.max(if moving <= 1e-5 { moving } else { 0.0 });
    }
    eprintln!("seeded targets: ease within {worst_ease:.2e} where met, speed within {worst_speed:.2e} where met, {named} misses named");
}
