//! `--tolerance`: the fewest keys for a stated bound. The bound is checked
//! by an independent dense measure: the played output and the fitted curve
//! are both sampled finely and compared point to polyline, both ways.

use super::emit::centripetal;
use glam::DVec3;
use gltf_pace::arclen::{ArcLengthMap, ArcLengthOptions};
use gltf_pace::curve::{CubicPath, Curve, SplineKind};
use gltf_pace::emit::{emit, Timing};
use gltf_pace::metrics::{ease_err, speed_stats};
use gltf_pace::retime::{Holds, TimeWarp};
use gltf_pace::{retime_track, Interpolation, Options, Track};

/// Points of the played output per interval, and of the curve per second
/// of path time (at least 20,000 in all), for the dense measure.
const PLAY_POINTS: usize = 64;
const CURVE_POINTS: usize = 20_000;

/// Distance from `q` to the segment `a`–`b`.
fn to_segment(q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    let u = if len2 > 0.0 {
        ((q - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q - (a + d * u)).length()
}

/// For each point of `from` in order, its distance to the polyline `to`,
/// searched in a window that follows the nearest segment along, and over
/// the whole of `to` where the window finds nothing within `accept` (a
/// window can only overestimate a distance).
fn walk_distances(from: &[DVec3], to: &[DVec3], accept: f64) -> Vec<f64> {
    // (wide enough for the steps `from` takes along `to`)
    let window = WINDOW + 4 * to.len() / from.len().max(1);
    let mut at = 0usize;
    from.iter()
        .map(|&q| {
            let lo = at.saturating_sub(window);
            let hi = (at + window).min(to.len() - 1);
            let (best, d) = (lo..hi.max(lo + 1))
                .map(|j| (j, to_segment(q, to[j], to[(j + 1).min(to.len() - 1)])))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            if d <= accept {
                at = best;
                return d;
            }
            let (best, d) = (0..to.len() - 1)
                .map(|j| (j, to_segment(q, to[j], to[j + 1])))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            at = best;
            d
        })
        .collect()
}

/// Segments either side of the last nearest one searched by
/// [`walk_distances`], beyond the steps it takes.
const WINDOW: usize = 600;

/// Distance from `q` to the polyline `line`.
fn to_polyline(q: DVec3, line: &[DVec3]) -> f64 {
    line.windows(2)
        .map(|w| to_segment(q, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// The played position of `track` at its time `tau` (LINEAR or
/// CUBICSPLINE, as glTF defines them).
fn play(track: &Track, tau: f64) -> DVec3 {
    let t = &track.times;
    let k = t.partition_point(|&x| x <= tau).clamp(1, t.len() - 1) - 1;
    let dt = t[k + 1] - t[k];
    let u = ((tau - t[k]) / dt).clamp(0.0, 1.0);
    let v = |i: usize| DVec3::new(track.values[i], track.values[i + 1], track.values[i + 2]);
    match track.interpolation {
        Interpolation::CubicSpline => {
            let (p0, m0) = (v(9 * k + 3), v(9 * k + 6) * dt);
            let (p1, m1) = (v(9 * k + 12), v(9 * k + 9) * dt);
            let (u2, u3) = (u * u, u * u * u);
            p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
                + m0 * (u3 - 2.0 * u2 + u)
                + p1 * (-2.0 * u3 + 3.0 * u2)
                + m1 * (u3 - u2)
        }
        _ => v(3 * k).lerp(v(3 * k + 3), u),
    }
}

/// The played output sampled densely, every interval alike.
fn played(track: &Track) -> Vec<DVec3> {
    let mut out = Vec::new();
    for w in track.times.windows(2) {
        for j in 0..PLAY_POINTS {
            out.push(play(
                track,
                w[0] + (w[1] - w[0]) * j as f64 / PLAY_POINTS as f64,
            ));
        }
    }
    out.push(play(track, *track.times.last().unwrap()));
    out
}

/// The curve sampled densely, and the largest sagitta of that polyline
/// (how much nearer the curve may be than the polyline), scene units.
fn sampled(path: &CubicPath) -> (Vec<DVec3>, f64) {
    let (t0, t1) = path.domain();
    let pts: Vec<DVec3> = (0..=CURVE_POINTS)
        .map(|j| path.position(t0 + (t1 - t0) * j as f64 / CURVE_POINTS as f64))
        .collect();
    // the midpoint of each sample span against its chord bounds the gap
    let sag = (0..CURVE_POINTS)
        .map(|j| {
            let tm = t0 + (t1 - t0) * (j as f64 + 0.5) / CURVE_POINTS as f64;
            to_segment(path.position(tm), pts[j], pts[j + 1])
        })
        .fold(0.0, f64::max);
    (pts, sag)
}

/// The dense two-way distance between the played `track` and `path`:
/// (output to curve, curve to output), scene units, and the slack of the
/// measure; exact (for the samples) where above `d`.
fn dense_distance(track: &Track, path: &CubicPath, d: f64) -> (f64, f64, f64) {
    let (curve, sag) = sampled(path);
    let out = played(track);
    let far_out = walk_distances(&out, &curve, d)
        .into_iter()
        .fold(0.0, f64::max);
    let far_curve = walk_distances(&curve, &out, d)
        .into_iter()
        .fold(0.0, f64::max);
    (far_out, far_curve, 4.0 * sag + 1e-12)
}

/// Emits `path` under `ease` within `tol` scene units.
fn emit_within(path: &CubicPath, ease: &str, tol: f64, mode: Interpolation) -> Track {
    let map = ArcLengthMap::new(path, &ArcLengthOptions::default());
    let ease = gltf_pace::ease::EaseSpec::parse(ease)
        .unwrap()
        .build(None, false)
        .unwrap();
    let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
    emit(path, &warp, Timing::Tolerance(tol), mode)
}

/// A smooth camera-like path: 12 keys on a wobbling loop, unevenly timed.
fn camera_like() -> (Vec<f64>, Vec<DVec3>) {
    let times: Vec<f64> = (0..12)
        .map(|k| {
            let u = k as f64 / 11.0;
            4.0 * (u + 0.15 * (6.0 * u).sin() / 6.0)
        })
        .collect();
    let pts = (0..12)
        .map(|k| {
            let a = k as f64 * 0.55;
            DVec3::new(5.0 * a.cos(), 1.0 + 0.8 * (2.0 * a).sin(), 3.0 * a.sin())
        })
        .collect();
    (times, pts)
}

/// The diagonal of the points' bounding box.
fn size(pts: &[DVec3]) -> f64 {
    let lo = pts
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |m, &p| m.min(p));
    let hi = pts
        .iter()
        .fold(DVec3::splat(f64::NEG_INFINITY), |m, &p| m.max(p));
    (hi - lo).length()
}

#[test]
fn a_straight_dolly_keyed_unevenly_is_two_keys_at_constant_speed() {
    // 10 units along x, 5 keys at uneven times
    let track = Track {
        times: vec![0.0, 0.4, 1.9, 2.2, 10.0],
        width: 3,
        interpolation: Interpolation::Linear,
        values: [0.0, 1.0, 5.0, 6.0, 10.0]
            .iter()
            .flat_map(|&x| [x, 0.0, 0.0])
            .collect(),
    };
    for d in [1e-1, 1e-3, 1e-5] {
        let opts = {
            let mut o = Options::default();
            o.timing = Timing::Tolerance(d);
            o
        };
        let done = retime_track(&track, &[], &opts).unwrap();
        let out = done.track.expect("re-timed");
        assert_eq!(out.len(), 2, "D {d}: {:?}", out.times);
        assert_eq!(done.report.keys_out, 2);
        assert_eq!(done.report.bytes_out, 2 * 4 + 6 * 4);
        assert!(done.report.moving_speed_dev_after.unwrap() <= 1e-6);
        assert!(
            done.report.path_err.unwrap() <= d,
            "{:?}",
            done.report.path_err
        );
        assert!(done.report.missed.is_empty());
    }
}

#[test]
fn a_hold_is_two_keys_and_the_moves_around_it_are_few() {
    // straight to x = 4, hold 1 s, straight up to y = 3
    let track = Track {
        times: vec![0.0, 0.5, 2.0, 3.0, 3.3, 5.0],
        width: 3,
        interpolation: Interpolation::Linear,
        values: vec![
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 4.0, 0.0, 0.0, 4.0, 0.0, 0.0, 4.0, 1.0, 0.0, 4.0, 3.0,
            0.0,
        ],
    };
    let opts = {
        let mut o = Options::default();
        o.timing = Timing::Tolerance(1e-3);
        o.spline = gltf_pace::reparam::SplineChoice::Kind(SplineKind::Linear);
        o
    };
    let done = retime_track(&track, &[], &opts).unwrap();
    let out = done.track.unwrap();
    // start, the hold's two ends, the end
    assert_eq!(out.len(), 4, "{:?} {:?}", out.times, out.values);
    // the hold keeps its place and its second
    assert_eq!(out.values[3..6], out.values[6..9]);
    assert_eq!(out.times[2] - out.times[1], 1.0);
    assert!(done.report.moving_speed_dev_after.unwrap() <= 1e-6);
}

#[test]
fn linear_keys_keep_the_bound_and_constant_speed_on_a_camera_path() {
    let (times, pts) = camera_like();
    let path = centripetal(&times, &pts);
    let diag = size(&pts);
    let mut counts = Vec::new();
    for rel in [1e-2, 1e-3, 1e-4] {
        let d = rel * diag;
        let out = emit_within(&path, "constant", d, Interpolation::Linear);
        let (far_out, far_curve, slack) = dense_distance(&out, &path, d);
        assert!(
            far_out <= d + slack,
            "rel {rel}: output {far_out} from the curve, D {d}"
        );
        assert!(
            far_curve <= d + slack,
            "rel {rel}: curve {far_curve} from the output, D {d}"
        );
        let line = played(&out);
        for &p in &pts {
            assert!(to_polyline(p, &line) <= d + slack);
        }
        let speed = speed_stats(&out).unwrap().speed_dev;
        assert!(speed <= 1e-4, "rel {rel}: speed_dev {speed}");
        counts.push(out.len());
    }
    // ten times tighter costs about √10 times the keys (chord error ∝ h²)
    for w in counts.windows(2) {
        let ratio = w[1] as f64 / w[0] as f64;
        assert!((2.0..5.0).contains(&ratio), "{counts:?}");
    }
}

#[test]
fn eased_keys_follow_the_ease_and_gather_where_it_bends() {
    let (times, pts) = camera_like();
    let path = centripetal(&times, &pts);
    let d = 1e-3 * size(&pts);
    let constant = emit_within(&path, "constant", d, Interpolation::Linear);
    for ease in ["ease-in-out", "ease-in-out-sine", "ease-out-expo"] {
        let out = emit_within(&path, ease, d, Interpolation::Linear);
        let spec = gltf_pace::ease::EaseSpec::parse(ease)
            .unwrap()
            .build(None, false)
            .unwrap();
        let err = ease_err(&out, |u| spec.distance(u)).unwrap();
        assert!(err <= 1e-3, "{ease}: ease_err {err}");
        assert!(out.len() > constant.len(), "{ease}: {} keys", out.len());
        let (far_out, far_curve, slack) = dense_distance(&out, &path, d);
        assert!(
            far_out.max(far_curve) <= d + slack,
            "{ease}: {far_out} {far_curve}"
        );
    }
}

#[test]
fn cubic_keys_keep_the_bound_and_the_speed_target() {
    let (times, pts) = camera_like();
    let path = centripetal(&times, &pts);
    let diag = size(&pts);
    for rel in [1e-2, 1e-3, 1e-4] {
        let d = rel * diag;
        let out = emit_within(&path, "constant", d, Interpolation::CubicSpline);
        let (far_out, far_curve, slack) = dense_distance(&out, &path, d);
        assert!(
            far_out.max(far_curve) <= d + slack,
            "rel {rel}: {far_out} {far_curve}"
        );
        let speed = speed_stats(&out).unwrap().speed_dev;
        assert!(speed <= 3e-4, "rel {rel}: speed_dev {speed}");
    }
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Random paths (3 to 12 keys, uneven times) and bounds from 1e-5
        /// to 1e-1 of the path's size: the played LINEAR output is within
        /// the bound of the curve both ways, by the dense measure, and
        /// plays at constant speed.
        #[test]
        fn the_bound_holds_for_random_paths_and_tolerances(
            raw in proptest::collection::vec((0.05f64..1.0, -5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0), 3..12),
            exp in -5.0f64..-1.0,
        ) {
            let mut t = 0.0;
            let (mut times, mut pts) = (Vec::new(), Vec::new());
            for (dt, x, y, z) in raw {
                times.push(t);
                t += dt;
                pts.push(DVec3::new(x, y, z));
            }
            let path = centripetal(&times, &pts);
            let d = 10f64.powf(exp) * size(&pts);
            prop_assume!(d > 1e-6);
            let out = emit_within(&path, "constant", d, Interpolation::Linear);
            let (far_out, far_curve, slack) = dense_distance(&out, &path, d);
            prop_assert!(far_out <= d + slack, "output {} from the curve, D {}", far_out, d);
            prop_assert!(far_curve <= d + slack, "curve {} from the output, D {}", far_curve, d);
            let speed = speed_stats(&out).unwrap().speed_dev;
            prop_assert!(speed <= 1e-4, "speed_dev {}", speed);
        }
    }
}
