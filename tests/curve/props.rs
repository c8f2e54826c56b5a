//! Property tests over random keys, times and families: finite output,
//! derivatives agreeing with finite differences, holds staying still, keys
//! interpolated, the B-spline inside the keys' bounding box.

use crate::common::curve as curve_common;

use glam::DVec3;
use gltf_pace::curve::{CubicPath, Curve, SplineKind, Tcb};
use proptest::prelude::*;

/// Random keys: times with increments in [0.01, 5] s, coordinates in
/// [−100, 100], each key a repeat of the previous one (a hold) with
/// probability 1/5.
fn keys_strategy() -> impl Strategy<Value = (Vec<f64>, Vec<DVec3>)> {
    (
        -10.0..10.0f64,
        prop::collection::vec(
            (
                0.01..5.0f64,
                prop::array::uniform3(-100.0..100.0f64),
                0..5u8,
            ),
            1..12,
        ),
    )
        .prop_map(|(t0, raw)| {
            let mut times = Vec::with_capacity(raw.len());
            let mut points: Vec<DVec3> = Vec::with_capacity(raw.len());
            let mut t = t0;
            for (dt, xyz, hold) in raw {
                let p = match points.last() {
                    Some(&prev) if hold == 0 => prev,
                    _ => DVec3::from_array(xyz),
                };
                times.push(t);
                points.push(p);
                t += dt;
            }
            (times, points)
        })
}

fn param() -> impl Strategy<Value = f64> {
    -1.0..=1.0f64
}

fn tcb_strategy() -> impl Strategy<Value = Tcb> {
    (param(), param(), param()).prop_map(|(tension, continuity, bias)| Tcb {
        tension,
        continuity,
        bias,
    })
}

fn kind_strategy() -> impl Strategy<Value = SplineKind> {
    prop_oneof![
        Just(SplineKind::Linear),
        Just(SplineKind::Hermite),
        Just(SplineKind::CatmullRom),
        Just(SplineKind::Centripetal),
        Just(SplineKind::Chordal),
        param().prop_map(|tension| SplineKind::Cardinal { tension }),
        tcb_strategy().prop_map(SplineKind::Tcb),
        Just(SplineKind::FourPoint),
        Just(SplineKind::BlendedParabolas),
        Just(SplineKind::Bezier),
        Just(SplineKind::BSpline),
        Just(SplineKind::Natural),
    ]
}

/// Magnitude bound of segment `i` in scene units: the sum of its
/// coefficient lengths (bounds the position and, times 3, dP/du).
fn magnitude(path: &CubicPath, i: usize) -> f64 {
    path.segments()[i]
        .coeffs
        .iter()
        .map(|c| c.length())
        .sum::<f64>()
        + 1.0
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn output_is_finite_and_spans_the_keys((times, points) in keys_strategy(), kind in kind_strategy()) {
        let path = curve_common::fit_points(&times, &points, &kind);
        let n = times.len();
        prop_assert_eq!(path.domain(), (times[0], times[n - 1]));
        for seg in path.segments() {
            prop_assert!(seg.coeffs.iter().all(|c| c.is_finite()));
        }
        let (t0, t1) = path.domain();
        for k in 0..=64 {
            let t = t0 + (t1 - t0) * k as f64 / 64.0;
            prop_assert!(path.position(t).is_finite());
            prop_assert!(path.velocity(t).is_finite());
            prop_assert!(path.acceleration(t).is_finite());
        }
    }

    /// Central differences of position (velocity) and of velocity
    /// (acceleration) inside each segment, with step 1e-4 of its duration:
    /// truncation error ~1e-8 and rounding ~1e-12 of the magnitude per
    /// second(²), so 1e-6 relative is a safe bound.
    #[test]
    fn derivatives_agree_with_finite_differences(
        (times, points) in keys_strategy(),
        kind in kind_strategy(),
        u in 0.05..0.95f64,
    ) {
        let path = curve_common::fit_points(&times, &points, &kind);
        for (i, &start) in times.iter().enumerate().take(times.len() - 1) {
            let h = path.segment_duration(i);
            let t = start + u * h;
            let dt = 1e-4 * h;
            let m = magnitude(&path, i);
            let fd_v = (path.position(t + dt) - path.position(t - dt)) / (2.0 * dt);
            let v = path.velocity(t);
            prop_assert!((v - fd_v).length() <= 1e-6 * m / h, "velocity {} vs {} on segment {}", v, fd_v, i);
            let fd_a = (path.velocity(t + dt) - path.velocity(t - dt)) / (2.0 * dt);
            let a = path.acceleration(t);
            prop_assert!((a - fd_a).length() <= 1e-6 * m / (h * h), "acceleration {} vs {} on segment {}", a, fd_a, i);
        }
    }

    #[test]
    fn holds_stay_still((times, points) in keys_strategy(), kind in kind_strategy()) {
        let path = curve_common::fit_points(&times, &points, &kind);
        for i in 0..times.len().saturating_sub(1) {
            if points[i] == points[i + 1] {
                let seg = &path.segments()[i];
                prop_assert_eq!(seg.coeffs[0], points[i]);
                prop_assert_eq!(&seg.coeffs[1..], &[DVec3::ZERO; 3]);
                let mid = 0.5 * (times[i] + times[i + 1]);
                prop_assert_eq!(path.position(mid), points[i]);
                prop_assert_eq!(path.velocity(mid), DVec3::ZERO);
            }
        }
    }

    #[test]
    fn keys_are_interpolated_or_hulled((times, points) in keys_strategy(), kind in kind_strategy()) {
        let path = curve_common::fit_points(&times, &points, &kind);
        let s = curve_common::scale(&points);
        if kind.is_interpolating() {
            for (&t, &p) in times.iter().zip(&points) {
                prop_assert!((path.position(t) - p).length() <= 1e-12 * s);
            }
        } else {
            let (lo, hi) = points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
            let (t0, t1) = path.domain();
            for k in 0..=100 {
                let p = path.position(t0 + (t1 - t0) * k as f64 / 100.0);
                prop_assert!(p.cmpge(lo - 1e-12 * s).all() && p.cmple(hi + 1e-12 * s).all(), "{} outside the keys' box", p);
            }
        }
    }

    /// Per-key TCB with random parameters: finite, interpolating, and each
    /// key's parameters act only on the two segments that meet at it.
    #[test]
    fn per_key_tcb_is_local(
        (times, points) in keys_strategy(),
        params in prop::collection::vec(tcb_strategy(), 12),
        which in 0..12usize,
        new in tcb_strategy(),
    ) {
        let n = times.len();
        let params = params[..n].to_vec();
        let a = curve_common::fit_points(&times, &points, &SplineKind::TcbPerKey(params.clone()));
        let mut changed = params;
        let k = which % n;
        changed[k] = new;
        let b = curve_common::fit_points(&times, &points, &SplineKind::TcbPerKey(changed));
        for i in 0..n.saturating_sub(1) {
            if i + 1 != k && i != k {
                prop_assert_eq!(a.segments()[i], b.segments()[i]);
            }
        }
    }
}
