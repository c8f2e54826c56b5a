//! Re-timing and emission measured by playing the result as a player does.

use glam::DVec3;
use gltf_pace::arclen::{ArcLengthMap, ArcLengthOptions};
use gltf_pace::curve::{CubicPath, Keys, SplineKind};
use gltf_pace::emit::{emit, Timing};
use gltf_pace::metrics::{ease_err, keys_off, speed_stats, SpeedStats};
use gltf_pace::retime::{Holds, TimeWarp};
use gltf_pace::Interpolation;

/// The constant-speed ease.
fn constant() -> gltf_pace::ease::Ease {
    gltf_pace::ease::EaseSpec::parse("constant")
        .unwrap()
        .build(None, false)
        .unwrap()
}

/// A centripetal Catmull-Rom through `points` at `times`.
pub(super) fn centripetal(times: &[f64], points: &[DVec3]) -> CubicPath {
    let keys = Keys {
        times,
        points,
        tangents: None,
    };
    CubicPath::fit(&keys, &SplineKind::Centripetal).unwrap()
}

/// A Hermite path through `points` at `times` with the same in- and
/// out-tangents (per second) at each key.
fn hermite(times: &[f64], points: &[DVec3], tangents: &[DVec3]) -> CubicPath {
    let keys = Keys {
        times,
        points,
        tangents: Some((tangents, tangents)),
    };
    CubicPath::fit(&keys, &SplineKind::Hermite).unwrap()
}

/// What one emission of `path` at 30 fps with the constant ease measures.
struct Measured {
    mode: Interpolation,
    keys: usize,
    stats: SpeedStats,
    keys_off: f64,
    ease_err: f64,
    first: f64,
    last: f64,
}

fn emit_both(path: &CubicPath, points: &[DVec3]) -> Vec<Measured> {
    let map = ArcLengthMap::new(path, &ArcLengthOptions::default());
    let ease = constant();
    let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
    [Interpolation::Linear, Interpolation::CubicSpline]
        .into_iter()
        .map(|mode| {
            let out = emit(path, &warp, Timing::Fps(30.0), mode);
            Measured {
                mode,
                keys: out.len(),
                stats: speed_stats(&out).unwrap(),
                keys_off: keys_off(&out, points).unwrap(),
                ease_err: ease_err(&out, |t| t).unwrap(),
                first: out.times[0],
                last: *out.times.last().unwrap(),
            }
        })
        .collect()
}

#[test]
fn dense_smooth_path_meets_the_speed_targets() {
    // a helix keyed at uneven times with per-second tangents
    let times: Vec<f64> = vec![0.0, 0.3, 1.1, 1.5, 2.6, 3.0, 4.2];
    let pts: Vec<DVec3> = times
        .iter()
        .map(|&t: &f64| DVec3::new((1.3 * t).cos() * 2.0, (1.3 * t).sin() * 2.0, 0.4 * t * t))
        .collect();
    let tan: Vec<DVec3> = times
        .iter()
        .map(|&t: &f64| DVec3::new(-(1.3 * t).sin() * 2.6, (1.3 * t).cos() * 2.6, 0.8 * t))
        .collect();
    let path = hermite(&times, &pts, &tan);
    for m in emit_both(&path, &pts) {
        eprintln!(
            "{:?}: keys {} speed_dev {:.3e} keys_off {:.3e} ease_err {:.3e}",
            m.mode, m.keys, m.stats.speed_dev, m.keys_off, m.ease_err
        );
        let bound = if m.mode == Interpolation::Linear {
            1e-4
        } else {
            3e-4
        };
        assert!(
            m.stats.speed_dev <= bound,
            "{:?}: speed_dev {}",
            m.mode,
            m.stats.speed_dev
        );
        assert!(m.keys_off <= 1e-4, "{:?}: keys_off {}", m.mode, m.keys_off);
        assert!(m.ease_err <= 1e-6, "{:?}: ease_err {}", m.mode, m.ease_err);
        assert_eq!(m.first, 0.0);
        assert_eq!(m.last, 4.2f32 as f64);
    }
}

#[test]
fn sharp_reversal_linear_stays_even() {
    // uneven keys: the speed jumps tenfold, and the path nearly reverses at key 4
    let times = vec![0.0, 0.4, 0.6, 1.9, 2.0, 2.2, 3.5, 4.0, 6.0, 6.3];
    let pts = vec![
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 1.2, 0.5),
        DVec3::new(4.0, 1.5, 0.7),
        DVec3::new(5.0, 2.0, -1.0),
        DVec3::new(5.2, 2.0, -1.1),
        DVec3::new(3.0, 1.0, -4.0),
        DVec3::new(0.0, 0.5, -5.0),
        DVec3::new(-1.0, 0.5, -4.0),
        DVec3::new(-2.0, 3.0, 0.0),
        DVec3::new(-1.5, 3.0, 0.5),
    ];
    let keys = Keys {
        times: &times,
        points: &pts,
        tangents: None,
    };
    for kind in [SplineKind::Centripetal, SplineKind::Natural] {
        let path = CubicPath::fit(&keys, &kind).unwrap();
        for m in emit_both(&path, &pts) {
            eprintln!(
                "{kind:?} {:?}: keys {} speed_dev {:.3e} keys_off {:.3e}",
                m.mode, m.keys, m.stats.speed_dev, m.keys_off
            );
            // the natural spline loops at the reversal: its apex becomes a
            // fixed key, and LINEAR stays even for both
            // and its keys are on the path: a knot the polyline would cut
            // across becomes a key
            if m.mode == Interpolation::Linear {
                assert!(m.stats.speed_dev <= 1e-4, "{kind:?}: {}", m.stats.speed_dev);
                assert!(m.keys_off <= 1e-4, "{kind:?}: keys_off {}", m.keys_off);
            }
            assert!(m.stats.speed_dev.is_finite() && m.keys_off.is_finite());
        }
    }
}

/// (LINEAR, CUBICSPLINE) speed_dev at 30 fps, constant speed, of a
/// centripetal Catmull-Rom through `pts` at `times`, with every written
/// value checked to be an f32 (so that what is measured is what plays).
fn speed_devs(times: &[f64], pts: &[DVec3]) -> (f64, f64) {
    let path = centripetal(times, pts);
    let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
    let ease = constant();
    let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
    let dev = |mode| {
        let out = emit(&path, &warp, Timing::Fps(30.0), mode);
        for &v in out.values.iter().chain(&out.times) {
            assert_eq!(v, v as f32 as f64, "{mode:?}: {v} is not an f32");
        }
        assert!(keys_off(&out, pts).unwrap() <= 1e-4);
        speed_stats(&out).unwrap().speed_dev
    };
    (dev(Interpolation::Linear), dev(Interpolation::CubicSpline))
}

#[test]
fn slow_movers_play_below_the_f32_floor_of_nearest_rounding() {
    // a joint drifting 1.06 units in 100 s: chords of 3.5e-4 at coordinates
    // up to 1, where rounding each key to its nearest f32 played 1.6e-4
    // (LINEAR) and 3.2e-4 (CUBICSPLINE)
    let times = [0.0, 50.0, 100.0];
    let pts = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.5, 0.1, 0.0),
        DVec3::new(1.0, 0.0, 0.2),
    ];
    let (linear, cubic) = speed_devs(&times, &pts);
    eprintln!("slow mover: speed_dev {linear:.3e} (linear), {cubic:.3e} (cubic)");
    assert!(linear <= 5e-5, "{linear}");
    assert!(cubic <= 1e-4, "{cubic}");
    // the same S-curve 50 units long at coordinates near 5000 (f32 spacing
    // 4.9e-4 over chords of 0.29: nearest rounding played 1.4e-3 and 3.0e-3)
    let times = [0.0, 0.7, 1.1, 2.5, 3.0, 4.2, 5.5, 6.0];
    let pts: Vec<DVec3> = [
        (0.0, 1.5, 0.0),
        (2.0, 1.6, 1.0),
        (3.5, 1.7, 3.0),
        (4.0, 2.0, 6.0),
        (3.0, 2.2, 8.0),
        (1.0, 2.0, 9.0),
        (-1.0, 1.8, 11.0),
        (-1.5, 1.5, 13.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(3.0 * x + 5000.0, y + 200.0, 3.0 * z - 3000.0))
    .collect();
    let (linear, cubic) = speed_devs(&times, &pts);
    eprintln!("far from the origin: speed_dev {linear:.3e} (linear), {cubic:.3e} (cubic)");
    assert!(linear <= 4e-4, "{linear}");
    assert!(cubic <= 1e-3, "{cubic}");
}

use crate::common::bench_asset;

/// Key times and points of node `node` of the benchmark generator (seed
/// 1, `keys` keys), as the file holds them.
fn generated(node: usize, keys: usize) -> (Vec<f64>, Vec<DVec3>) {
    let k = bench_asset::node_keys(1, node, keys);
    let times = k.times.iter().map(|&t| f64::from(t)).collect();
    let pts = k
        .translations
        .iter()
        .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into()))
        .collect();
    (times, pts)
}

/// `mode` keys at 30 fps under constant speed for a centripetal
/// Catmull-Rom through `pts` at `times`.
fn emit_centripetal_30(
    times: &[f64],
    pts: &[DVec3],
    mode: Interpolation,
) -> gltf_pace::track::Track {
    emit_30(&centripetal(times, pts), mode)
}

/// `mode` keys at 30 fps under constant speed for `path`.
fn emit_30(path: &CubicPath, mode: Interpolation) -> gltf_pace::track::Track {
    let map = ArcLengthMap::new(path, &ArcLengthOptions::default());
    let ease = constant();
    let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
    emit(path, &warp, Timing::Fps(30.0), mode)
}

/// Emits LINEAR keys at 30 fps for node `node` of the benchmark
/// generator (seed 1, `keys` keys) and checks the played speed and the
/// kept ends; returns (speed_dev, keys_off).
fn play_generated(node: usize, keys: usize) -> (f64, f64) {
    let (times, pts) = generated(node, keys);
    let out = emit_centripetal_30(&times, &pts, Interpolation::Linear);
    let stats = speed_stats(&out).unwrap();
    let off = keys_off(&out, &pts).unwrap();
    eprintln!(
        "node {node}: keys {} -> {}, speed_dev {:.3e}, keys_off {off:.3e}",
        times.len(),
        out.len(),
        stats.speed_dev
    );
    assert_eq!(out.times[0], times[0]);
    assert_eq!(*out.times.last().unwrap(), *times.last().unwrap());
    (stats.speed_dev, off)
}

/// Regression: long wandering channels (the benchmark generator's, 4,000
/// keys, ~130 s, sharp turns every few seconds) used to stall the chord
/// solver and step the speed at corners moved by more than a frame
/// (speed_dev up to 0.15); each must now play within the 1e-4 target with
/// LINEAR keys at 30 fps.
#[test]
fn long_wandering_channels_play_at_one_speed() {
    for node in 0..6 {
        let (dev, off) = play_generated(node, 4000);
        assert!(dev <= 1e-4, "node {node}: {dev}");
        assert!(off <= 1e-4, "node {node}: keys_off {off}");
    }
}

/// Late in a long clip an f32 time step is 3e-5 s, so a stretch of one
/// short interval next to a sharp-turn apex could not absorb the rounding
/// of its ends' times (these five 10,000-key, 333 s channels of the
/// benchmark played at 1.6e-4 … 4.4e-4 that way). The apex now moves
/// along the curve by that hair instead.
#[test]
fn apexes_late_in_a_long_clip_absorb_time_rounding() {
    for node in [92, 122, 152, 171, 195] {
        let (dev, off) = play_generated(node, 10_000);
        assert!(dev <= 1e-4, "node {node}: {dev}");
        assert!(off <= 1e-4, "node {node}: keys_off {off}");
    }
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Random keys with exact holds (a key repeated) under a random
        /// ease, either emission: never panics, keeps the end times,
        /// writes strictly increasing times and finite values; without
        /// holds the played distance follows the ease within 1e-3 (2e-3
        /// for the circ eases, see below).
        #[test]
        fn eased_emission_with_holds_is_total(
            raw in proptest::collection::vec((0.05f64..1.0, -5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0, 0u8..6), 3..20),
            ease_pick in 0usize..6,
            cubic in any::<bool>(),
        ) {
            let eases = ["constant", "ease-in-out-sine", "ease-in-circ", "ease-out-circ", "ease-in-out-circ", "ease-out-expo"];
            let mut t = 0.0;
            let mut times = Vec::new();
            let mut pts: Vec<DVec3> = Vec::new();
            for (dt, x, y, z, hold) in raw {
                times.push(t);
                t += dt;
                // one key in six repeats the one before: a hold
                let p = match pts.last() {
                    Some(&q) if hold == 0 => q,
                    _ => DVec3::new(x, y, z),
                };
                pts.push(p);
            }
            let has_hold = pts.windows(2).any(|w| w[0] == w[1]);
            let keys = Keys { times: &times, points: &pts, tangents: None };
            let path = CubicPath::fit(&keys, &SplineKind::Centripetal).unwrap();
            let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
            prop_assume!(map.total() > 1e-6);
            let spec = gltf_pace::ease::EaseSpec::parse(eases[ease_pick]).unwrap();
            let ease = spec.build(None, false).unwrap();
            let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
            let mode = if cubic { Interpolation::CubicSpline } else { Interpolation::Linear };
            let out = emit(&path, &warp, Timing::Fps(60.0), mode);
            prop_assert_eq!(out.times[0], times[0] as f32 as f64);
            prop_assert_eq!(*out.times.last().unwrap(), *times.last().unwrap() as f32 as f64);
            prop_assert!(out.times.windows(2).all(|w| (w[1] as f32) > (w[0] as f32)));
            prop_assert!(out.values.iter().all(|v| v.is_finite() && v.abs() < 1e30));
            if !has_hold {
                // at a point of unbounded speed the f32 rounding of a
                // fixed key's time (a sharp turn's apex landing there)
                // moves the eased distance by √(2·ulp(τ)/T): 2.7e-4 for a
                // 0.1 s clip, which the stretch absorbs
                let bound = if eases[ease_pick].contains("circ") { 2e-3 } else { 1e-3 };
                let err = ease_err(&out, |u| ease.distance(u)).unwrap();
                prop_assert!(err <= bound, "{} {:?}: ease_err {}", eases[ease_pick], mode, err);
            }
        }

        /// Random keys, uneven in time and space, with sharp turns and
        /// near-holds: emission never panics, keeps the end times, writes
        /// strictly increasing times and finite values.
        #[test]
        fn emission_is_total(
            raw in proptest::collection::vec((0.01f64..1.0, -5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0), 3..40),
            cubic in any::<bool>(),
        ) {
            let mut t = 0.0;
            let mut times = Vec::new();
            let mut pts = Vec::new();
            for (dt, x, y, z) in raw {
                times.push(t);
                t += dt;
                pts.push(DVec3::new(x, y, z));
            }
            let keys = Keys { times: &times, points: &pts, tangents: None };
            let path = CubicPath::fit(&keys, &SplineKind::Centripetal).unwrap();
            let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
            prop_assume!(map.total() > 1e-9);
            let ease = constant();
            let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
            let mode = if cubic { Interpolation::CubicSpline } else { Interpolation::Linear };
            let out = emit(&path, &warp, Timing::Fps(30.0), mode);
            prop_assert_eq!(out.times[0], times[0] as f32 as f64);
            prop_assert_eq!(*out.times.last().unwrap(), *times.last().unwrap() as f32 as f64);
            prop_assert!(out.times.windows(2).all(|w| (w[1] as f32) > (w[0] as f32)));
            prop_assert!(out.values.iter().all(|v| v.is_finite()));
            // (keys on the path are checked on fixed paths, not here: on
            // random curls a knot fixed can cost a stretch its speed, and
            // then it is not fixed)
            if mode == Interpolation::CubicSpline {
                prop_assert!(keys_off(&out, &pts).unwrap() <= 1e-4);
            }
        }
    }
}

/// ease-in-out-circ's distance at normalized time `t` (Penner's circular
/// ease: its speed is unbounded at the middle).
fn ease_in_out_circ(t: f64) -> f64 {
    if t < 0.5 {
        (1.0 - (1.0 - 4.0 * t * t).max(0.0).sqrt()) / 2.0
    } else {
        ((1.0 - (2.0 - 2.0 * t).powi(2)).max(0.0).sqrt() + 1.0) / 2.0
    }
}

/// `mode` keys at 60 fps for `path` under the ease named `ease`.
fn eased_60(path: &CubicPath, ease: &str, mode: Interpolation) -> gltf_pace::track::Track {
    let map = ArcLengthMap::new(path, &ArcLengthOptions::default());
    let ease = gltf_pace::ease::EaseSpec::parse(ease)
        .unwrap()
        .build(None, false)
        .unwrap();
    let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep).unwrap();
    emit(path, &warp, Timing::Fps(60.0), mode)
}

#[test]
fn an_ease_with_unbounded_speed_keeps_the_keys_on_the_path() {
    // a helix of 200 unevenly timed keys (10 s): in the last 0.1 s of
    // ease-in-circ at 60 fps the motion runs at 30 to 90 times its mean
    // speed, over input keys 3 to 5 ms of output time apart
    let mut times = vec![0.0];
    for i in 1..200 {
        let dt = 0.05 + 0.03 * (1.7 * i as f64).sin();
        times.push(times[i - 1] + dt);
    }
    // (as a file holds them: f32; with the same keys unrounded the round
    // that fixes the knots leaves an interval 3.8e-3 off, is refused, and
    // keys_off stays 1.7e-4, a limit docs/retiming.md states)
    let times: Vec<f64> = times.iter().map(|&t| t as f32 as f64).collect();
    let pts: Vec<DVec3> = (0..200)
        .map(|i| {
            let a = i as f64 / 10.0;
            DVec3::new(2.0 * a.cos(), 0.05 * i as f64, 2.0 * a.sin())
                .as_vec3()
                .as_dvec3()
        })
        .collect();
    let out = eased_60(
        &centripetal(&times, &pts),
        "ease-in-circ",
        Interpolation::Linear,
    );
    let off = keys_off(&out, &pts).unwrap();
    let e = ease_err(&out, |t| 1.0 - (1.0 - t * t).max(0.0).sqrt()).unwrap();
    eprintln!(
        "ease-in-circ helix: {} keys, keys_off {off:.3e}, ease_err {e:.3e}",
        out.len()
    );
    assert!(off <= 1e-4, "keys_off {off}");
    assert!(e <= 2.5e-4, "ease_err {e}");
}

/// Regression: under ease-in-out-circ at 60 fps, node 181 of the benchmark
/// generator (seed 1, 2,500 keys) played 2.2e-3 off its ease: a march with
/// the key order frozen had no room for two grid keys before a fixed key,
/// put them on it, and was taken as the best march, so the fixed key's
/// distance label was longer than the polyline up to it by two chords.
#[test]
fn a_frozen_march_without_room_for_its_keys_is_not_taken() {
    let (times, pts) = generated(181, 2500);
    let out = eased_60(
        &centripetal(&times, &pts),
        "ease-in-out-circ",
        Interpolation::Linear,
    );
    let e = ease_err(&out, ease_in_out_circ).unwrap();
    let off = keys_off(&out, &pts).unwrap();
    eprintln!("node 181, ease-in-out-circ: ease_err {e:.3e}, keys_off {off:.3e}");
    assert!(e <= 2.5e-4, "ease_err {e}");
}

/// The march reaches a hold where the polyline up to it ends, which on a
/// tight bend comes later than where the arc length would put it (here
/// 0.2 ms after the warp's hold start). The stretch before the hold must
/// cover the polyline in the time up to the hold as the keys place it:
/// measured against the warp's own hold, it played 1.09e-3 slower than
/// the stretches after it.
#[test]
fn a_hold_the_march_reaches_late_keeps_one_speed_around_it() {
    // (as a file holds them: f32)
    let f = |x: f32| f64::from(x);
    let times = [0.5, f(0.805_991_1), f(0.891_971_95), f(1.366_171_4), 1.5];
    let pts = [
        DVec3::new(600.0, 500.0, 500.0),
        DVec3::new(f(554.030_2), f(584.147_1), 500.0),
        DVec3::new(f(554.030_2), f(584.147_1), 500.0),
        DVec3::new(f(401.000_76), f(514.112), 500.0),
        DVec3::new(f(434.635_65), f(424.319_76), 500.0),
    ];
    let out = emit_centripetal_30(&times, &pts, Interpolation::Linear);
    let stats = speed_stats(&out).unwrap();
    eprintln!(
        "keys {} while moving {:.3e} hold {:.6} s keys_off {:.3e}",
        out.len(),
        stats.moving_speed_dev,
        stats.hold_time,
        keys_off(&out, &pts).unwrap()
    );
    assert!(stats.moving_speed_dev <= 1e-4, "{}", stats.moving_speed_dev);
    let hold = times[2] - times[1];
    assert!(
        (stats.hold_time - hold).abs() <= 1e-6,
        "{}",
        stats.hold_time
    );
    assert!(keys_off(&out, &pts).unwrap() <= 1e-4);
    assert_eq!(*out.times.last().unwrap(), 1.5);
}

/// A small prop: 0.78 units near coordinate 2, keyed 4 times over 2 s. At
/// 30 fps a chord of half a frame there is 27,000 f32 steps, so fixing an
/// input key costs the speed at most 7.3e-5 with nearest rounding (two
/// steps over the chord); a guard at half the 1e-4 speed target refused
/// every key, and the polyline cut 6.9e-4 of the length past them.
#[test]
fn a_small_prop_keeps_its_keys_on_the_path() {
    let f = |x: f32| f64::from(x);
    let times = [0.5, f(1.172_068_6), f(1.928_418_9), 2.5];
    let pts = [
        DVec3::new(f(2.054_624_6), 2.0, f(1.916_237_5)),
        DVec3::new(f(2.071_244_2), 2.0, f(2.112_703_3)),
        DVec3::new(f(1.834_838_9), 2.0, f(2.022_351_3)),
        DVec3::new(f(2.058_088_8), 2.0, f(1.808_621_5)),
    ];
    let out = emit_centripetal_30(&times, &pts, Interpolation::Linear);
    let dev = speed_stats(&out).unwrap().speed_dev;
    let off = keys_off(&out, &pts).unwrap();
    eprintln!("keys {} speed_dev {dev:.3e} keys_off {off:.3e}", out.len());
    assert!(dev <= 1e-4, "speed_dev {dev}");
    assert!(off <= 1e-4, "keys_off {off}");
}

/// Eight random waypoints in half a second: the centripetal curve turns
/// almost back on itself at most keys, within a few ms of output time. One
/// Hermite across such a turn plays its speed off unless it spans a small
/// part of it; the refinement stopped at intervals of 0.1 ms and 10 rounds
/// and left the turns at 5.1e-3, and now goes on to 10 µs, in up to 16
/// rounds, keeping the best round as written (over 300 random small
/// assets, 51 missed 3e-4 before, 34 now).
#[test]
fn cubic_output_follows_tight_turns_between_random_waypoints() {
    let f = |x: f32| f64::from(x);
    let times = [
        f(0.5),
        f(0.5903403),
        f(0.61329085),
        f(0.6361826),
        f(0.65997684),
        f(0.7627908),
        f(0.8828663),
        f(1.0),
    ];
    let pts = [
        DVec3::new(f(-0.75513065), f(-0.85520416), f(-0.570081)),
        DVec3::new(f(-0.046709366), f(0.7325855), f(0.19417942)),
        DVec3::new(f(0.1717804), f(-0.2149664), f(-0.20097081)),
        DVec3::new(f(0.44229445), f(0.23160796), f(-0.19996339)),
        DVec3::new(f(-0.7673898), f(-0.85639447), f(-0.0526461)),
        DVec3::new(f(-0.15760641), f(-0.52702135), f(0.15109038)),
        DVec3::new(f(-0.5675317), f(-0.7032364), f(0.5752579)),
        DVec3::new(f(0.117203645), f(0.8844423), f(-0.97533655)),
    ];
    let out = emit_centripetal_30(&times, &pts, Interpolation::CubicSpline);
    let dev = speed_stats(&out).unwrap().speed_dev;
    eprintln!("keys {} speed_dev {dev:.3e}", out.len());
    assert!(dev <= 3e-4, "speed_dev {dev}");
    assert!(keys_off(&out, &pts).unwrap() <= 1e-4);
    assert!(out.times.windows(2).all(|w| w[0] < w[1]));
}

/// A straight move of 5 keys over 1 s under ease-in-out-circ at 60 fps:
/// the middle of the ease, where its speed is unbounded, falls on a key.
/// A CUBICSPLINE tangent there at the ease's own speed (several hundred
/// times the mean, from the mean over a thousandth of the interval) carried
/// the played distance far past the next key and back: 4.7e-2 off the
/// ease. Tangents are now capped at three times their interval's chord
/// speed (Fritsch & Carlson).
#[test]
fn cubic_tangents_at_an_unbounded_ease_speed_do_not_overshoot() {
    let times = [0.5, 0.744_881_33, 0.951_882_36, 1.049_726, 1.5];
    let pts: Vec<DVec3> = (0..5)
        .map(|i| {
            DVec3::new(
                50.0 + 2.5 * i as f64,
                50.0 + 5.0 * i as f64,
                50.0 - 2.5 * i as f64,
            )
        })
        .collect();
    for mode in [Interpolation::CubicSpline, Interpolation::Linear] {
        let out = eased_60(&centripetal(&times, &pts), "ease-in-out-circ", mode);
        let e = ease_err(&out, ease_in_out_circ).unwrap();
        eprintln!("{mode:?}: {} keys, ease_err {e:.3e}", out.len());
        assert!(e <= 1e-3, "{mode:?}: ease_err {e}");
        assert!(keys_off(&out, &pts).unwrap() <= 1e-4);
    }
}

/// A CUBICSPLINE zigzag of 25 keys in 1 s (turns 1.2 frames apart at
/// 30 fps), as a generator of random test assets made it. The stretch
/// placement's Newton steps on the miss take the march's own slope, but
/// here a chord reaches across a turn and that slope says nothing about
/// the next march: followed, it led the placement off to speed_dev 1.09
/// while moving; within its trust window the placement keeps the
/// target-length slope, as before, and plays at 1.2e-6.
#[test]
fn a_zigzag_keyed_faster_than_the_frames_keeps_its_placement() {
    let times: [f32; 25] = [
        0.0,
        0.025_971_197,
        0.064_785_69,
        0.082_858_99,
        0.156_412_2,
        0.177_603_89,
        0.236_370_33,
        0.301_840_96,
        0.317_120_97,
        0.339_119_3,
        0.406_165_87,
        0.415_484_9,
        0.432_035_1,
        0.504_903_5,
        0.520_926_6,
        0.580_157_1,
        0.621_495_66,
        0.695_777_3,
        0.750_588_66,
        0.774_758_4,
        0.835_065,
        0.854_310_3,
        0.891_417_7,
        0.933_217_4,
        1.0,
    ];
    let times: Vec<f64> = times.iter().map(|&t| f64::from(t)).collect();
    let n = times.len();
    let pts: Vec<DVec3> = (0..n)
        .map(|i| DVec3::new(40.0 * i as f64 / (n - 1) as f64, (i % 2) as f64 * 10.0, 0.0))
        .collect();
    // tangents by central differences (one-sided at the ends), per second
    let tangents: Vec<DVec3> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (pts[b] - pts[a]) / (times[b] - times[a])
        })
        .collect();
    let out = emit_30(&hermite(&times, &pts, &tangents), Interpolation::Linear);
    let dev = speed_stats(&out).unwrap().moving_speed_dev;
    eprintln!("keys {} speed_dev while moving {dev:.3e}", out.len());
    assert!(dev <= 1e-4, "speed_dev while moving {dev}");
}

/// A CUBICSPLINE loop: keys 1 and 2 sit at one point, and their tangents
/// leave it, so the path loops out and back in 0.1 s (about 3 frames at
/// 30 fps; the loop reaches 1.2e-3 from the point, about half a frame's
/// chord). Keys of a random test asset. Once both keys are fixed, the
/// chord between them is zero and the march skipped the loop: the played
/// path missed the input keys by 5.55e-3 of the length. The first march
/// now puts an apex where the loop is farthest from its chord.
#[test]
fn a_loop_between_two_keys_at_one_point_is_played() {
    let f = |x: f32| f64::from(x);
    let times = [0.5, f(0.696_371_4), f(0.798_481_94), 1.0];
    let pts = [
        DVec3::new(f(0.01), 0.0, 0.0),
        DVec3::new(f(0.002_352_375_8), f(0.009_719_379), 0.0),
        DVec3::new(f(0.002_352_375_8), f(0.009_719_379), 0.0),
        DVec3::new(f(-0.006_536_436), f(-0.007_568_025), 0.0),
    ];
    let tangents = [
        DVec3::new(f(-0.038_944_703), f(0.049_494_89), 0.0),
        DVec3::new(f(-0.025_621_733), f(0.032_562_707), 0.0),
        DVec3::new(f(-0.029_275_276), f(-0.056_936_014), 0.0),
        DVec3::new(f(-0.044_109_255), f(-0.085_785_87), 0.0),
    ];
    let out = emit_30(&hermite(&times, &pts, &tangents), Interpolation::Linear);
    assert_on_path_at_one_speed(&out, &pts);
}

/// A 47-unit random path near coordinate 200 (5 keys over 3.7 s, keys of a
/// random test asset). Its knots were refused by the f32 bound of nearest
/// rounding on the shortest interval next to a fixed key (1.4e-4 against
/// the 1e-4 target), which the chain rounding undercuts: keys_off was
/// 3.1e-4. The bound now only picks the knots to try (4e-4), and the
/// round is measured against the speed target.
#[test]
fn knots_far_from_the_origin_are_kept_where_the_chain_rounding_allows() {
    let times = [0.0, 1.392_705_7, 1.857_556_6, 2.372_039, 3.7];
    let pts = [
        DVec3::new(203.900_57, 197.619_31, 208.715_94),
        DVec3::new(203.307_25, 192.402_15, 202.671_9),
        DVec3::new(203.022_93, 203.831_88, 208.702_41),
        DVec3::new(196.398_88, 190.141_51, 198.207_49),
        DVec3::new(201.763_17, 192.440_44, 195.068_34),
    ];
    let f32s = |p: DVec3| {
        DVec3::new(
            f64::from(p.x as f32),
            f64::from(p.y as f32),
            f64::from(p.z as f32),
        )
    };
    let times: Vec<f64> = times.iter().map(|&t| f64::from(t as f32)).collect();
    let pts: Vec<DVec3> = pts.iter().map(|&p| f32s(p)).collect();
    let out = emit_centripetal_30(&times, &pts, Interpolation::Linear);
    assert_on_path_at_one_speed(&out, &pts);
}

#[test]
fn a_hold_to_the_end_leaves_the_last_stretch_at_speed() {
    // CUBICSPLINE keys (tangents from the neighbours, as
    // examples/gen_random_assets writes them) with a hold in the middle
    // and one from 1.68 s to the end: the march's miss is measured where
    // the last hold starts, so the ratio is shot for it and the last
    // stretch before it is not left 2.8 % fast (it was, at 1.56e-3)
    let times = [
        0.0,
        0.844_704_449,
        1.279_908_54,
        1.344_801_31,
        1.480_211_14,
        1.677_314_4,
        1.823_383_45,
        2.296_461_34,
    ];
    let hold = [0.000_844_870_403, 0.112_192_631, 0.052_084_937_7];
    let mut values: Vec<f64> = vec![
        0.00358433975,
        -0.00441845832,
        -0.00671133678,
        0.000881820335,
        0.116384603,
        0.0550989285,
        0.00358433975,
        -0.00441845832,
        -0.00671133678,
        0.00236556586,
        -0.00291606109,
        -0.00442929799,
        0.00390952826,
        0.112652317,
        0.0494298302,
        0.00236556586,
        -0.00291606109,
        -0.00442929799,
        -0.00222984748,
        -0.00650413148,
        0.0147323143,
        0.00390952826,
        0.112652317,
        0.0494298302,
        -0.00222984748,
        -0.00650413148,
        0.0147323143,
        -0.0153001389,
        -0.00229495554,
        0.0132554844,
        0.00279438845,
        0.109399617,
        0.056797415,
        -0.0153001389,
        -0.00229495554,
        0.0132554844,
        -0.00586298201,
        0.00839970168,
        -0.0141723063,
        0.000844870403,
        0.112192631,
        0.0520849377,
        -0.00586298201,
        0.00839970168,
        -0.0141723063,
    ];
    for _ in 0..3 {
        values.extend([0.0; 3].iter().chain(&hold).chain(&[0.0; 3]));
    }
    let track = gltf_pace::Track {
        times: times.to_vec(),
        width: 3,
        interpolation: gltf_pace::Interpolation::CubicSpline,
        values,
    };
    let mut opts = gltf_pace::Options::default();
    opts.timing = Timing::Fps(30.0);
    let done = gltf_pace::retime_track(&track, &[], &opts).unwrap();
    let rep = &done.report;
    let out = done.track.expect("re-timed");
    let speed = rep.moving_speed_dev_after.unwrap();
    assert!(speed <= 1e-4, "speed_dev while moving {speed:.3e}");
    assert!(rep.missed.is_empty(), "{:?}", rep.missed);
    // no keys inside the last hold, as inside any hold
    let start = out
        .times
        .iter()
        .position(|&t| (t - 1.677_314_4).abs() < 1e-6)
        .expect("a key where the hold starts");
    assert_eq!(out.len(), start + 2, "{:?}", &out.times[start..]);
}

#[test]
fn the_default_rate_is_raised_where_30_keys_per_second_miss() {
    // 8 CUBICSPLINE keys over 2.5 s (tangents from the neighbours, as
    // examples/gen_random_assets writes them), 76 keys at 30 keys/s: far
    // from the dense-input cause, but an input key is left 1.3e-3 of the
    // length off; the default rate is raised until every target holds, a
    // given --fps is kept
    let times = [
        0.0, 1.04768074, 1.1691066, 1.54010153, 1.56089699, 1.66101134, 2.38736629, 2.50278592,
    ];
    let values: Vec<f64> = vec![
        -0.0035110719,
        -0.00676331669,
        -0.0130894762,
        0.154751047,
        0.0206118785,
        0.0422839634,
        -0.0035110719,
        -0.00676331669,
        -0.0130894762,
        -0.00314640487,
        -0.00606086478,
        -0.0117299762,
        0.151072562,
        0.0135260811,
        0.0285703707,
        -0.00314640487,
        -0.00606086478,
        -0.0117299762,
        0.0269074161,
        0.041720394,
        0.0258075409,
        0.151072562,
        0.0135260811,
        0.0285703707,
        0.0269074161,
        0.041720394,
        0.0258075409,
        0.0306150056,
        0.0275832415,
        0.0293297879,
        0.164322332,
        0.0340700708,
        0.0412785411,
        0.0306150056,
        0.0275832415,
        0.0293297879,
        0.0350480787,
        -0.0236948635,
        -0.134536803,
        0.163067237,
        0.0243329313,
        0.0400614999,
        0.0350480787,
        -0.0236948635,
        -0.134536803,
        0.00126459938,
        -0.00561361806,
        -0.00727286516,
        0.168559998,
        0.0312051307,
        0.0250117276,
        0.00126459938,
        -0.00561361806,
        -0.00727286516,
        0.00594198471,
        -0.0142220343,
        0.0239772331,
        0.164112389,
        0.0196934473,
        0.034050703,
        0.00594198471,
        -0.0142220343,
        0.0239772331,
        0.0818700641,
        -0.00398601731,
        0.0965558961,
        0.173561797,
        0.0192333832,
        0.0451951548,
        0.0818700641,
        -0.00398601731,
        0.0965558961,
    ];
    let track = gltf_pace::Track {
        times: times.to_vec(),
        width: 3,
        interpolation: gltf_pace::Interpolation::CubicSpline,
        values,
    };
    let at = |timing: Timing| {
        let mut opts = gltf_pace::Options::default();
        opts.timing = timing;
        gltf_pace::retime_track(&track, &[], &opts).unwrap().report
    };
    let given = at(Timing::Fps(30.0));
    let off = given.keys_off.unwrap();
    assert!(off > 1e-3, "keys_off at 30 keys/s {off:.3e}");
    assert!(
        !given.notes.iter().any(|n| n.contains("keyed at")),
        "{:?}",
        given.notes
    );
    let auto = at(Timing::default());
    assert!(auto.missed.is_empty(), "{:?}", auto.missed);
    assert!(auto.keys_off.unwrap() <= 1e-4 && auto.moving_speed_dev_after.unwrap() <= 1e-4);
    let note = auto.notes.join("; ");
    assert!(
        note.contains("keyed at 60 keys/s, not 30") && note.contains("an input key is 1.34e-3"),
        "{note}"
    );
    assert!(auto.keys_out > given.keys_out, "{} keys", auto.keys_out);
}

/// Asserts that `out` plays through `pts` (keys_off) and at one speed while
/// moving, both within 1e-4 (the LINEAR targets).
fn assert_on_path_at_one_speed(out: &gltf_pace::track::Track, pts: &[DVec3]) {
    let dev = speed_stats(out).unwrap().moving_speed_dev;
    let off = keys_off(out, pts).unwrap();
    eprintln!(
        "keys {} speed_dev while moving {dev:.3e} keys_off {off:.3e}",
        out.len()
    );
    assert!(off <= 1e-4, "keys_off {off}");
    assert!(dev <= 1e-4, "speed_dev while moving {dev}");
}
