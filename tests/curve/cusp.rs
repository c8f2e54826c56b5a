//! Centripetal Catmull–Rom has no cusp and no self-intersection within a
//! segment (Yuksel, Schaefer & Keyser 2011), where uniform Catmull–Rom
//! does: two keys close together between far neighbours.

use crate::common::curve as curve_common;

use curve_common::*;
use glam::{DVec2, DVec3};
use gltf_pace::curve::{CubicSegment, SplineKind};

/// Samples per segment for the polyline intersection test.
const SAMPLES: usize = 400;

/// The keys of the counterexample: a short middle chord (0.1 long) between
/// neighbours about 1 unit away and `lift` above it, at even times.
fn close_pair(lift: f64) -> (Vec<f64>, Vec<DVec3>) {
    let points = vec![
        DVec3::new(-1.0, lift, 0.0),
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.1, 0.0, 0.0),
        DVec3::new(1.1, lift, 0.0),
    ];
    (vec![0.0, 1.0, 2.0, 3.0], points)
}

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// True when two non-adjacent pieces of the sampled segment (in the xy
/// plane) cross each other.
fn self_intersects(seg: &CubicSegment) -> bool {
    let pts: Vec<DVec2> = (0..=SAMPLES)
        .map(|k| seg.eval(k as f64 / SAMPLES as f64).truncate())
        .collect();
    for i in 0..SAMPLES {
        for j in i + 2..SAMPLES {
            let (a, r) = (pts[i], pts[i + 1] - pts[i]);
            let (c, s) = (pts[j], pts[j + 1] - pts[j]);
            let den = cross(r, s);
            if den == 0.0 {
                continue;
            }
            let t = cross(c - a, s) / den;
            let w = cross(c - a, r) / den;
            if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&w) {
                return true;
            }
        }
    }
    false
}

/// Smallest |dP/du| over the open segment (the ends excluded: a path that
/// turns back at a key must stop there) relative to its chord length
/// (dimensionless); 0 at a cusp.
fn min_relative_speed(seg: &CubicSegment) -> f64 {
    let chord = (seg.eval(1.0) - seg.eval(0.0)).length();
    (1..SAMPLES)
        .map(|k| seg.deriv(k as f64 / SAMPLES as f64).length() / chord)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn uniform_loops_where_centripetal_does_not() {
    let (times, points) = close_pair(1.0);
    let uniform = fit_points(&times, &points, &SplineKind::CatmullRom).segments()[1];
    let centripetal = fit_points(&times, &points, &SplineKind::Centripetal).segments()[1];
    assert!(
        self_intersects(&uniform),
        "uniform Catmull–Rom should loop here"
    );
    assert!(!self_intersects(&centripetal));
    assert!(
        min_relative_speed(&centripetal) > 0.3,
        "{}",
        min_relative_speed(&centripetal)
    );
}

#[test]
fn collinear_close_pair_gives_uniform_a_cusp_and_centripetal_none() {
    // exactly on a line: uniform backtracks (the velocity along the chord
    // changes sign, passing through a cusp); centripetal moves forward
    let (times, points) = close_pair(0.0);
    let chord = points[2] - points[1];
    let along = |kind: &SplineKind| {
        let seg = fit_points(&times, &points, kind).segments()[1];
        (0..=SAMPLES)
            .map(|k| seg.deriv(k as f64 / SAMPLES as f64).dot(chord))
            .fold(f64::INFINITY, f64::min)
    };
    assert!(along(&SplineKind::CatmullRom) < 0.0);
    assert!(along(&SplineKind::Centripetal) > 0.0);
}

/// Over a sweep of random four-key configurations (a deterministic linear
/// congruential generator), the centripetal middle segment never crosses
/// itself and never stops, while uniform Catmull–Rom does in some of them.
#[test]
fn centripetal_never_self_intersects_in_a_sweep() {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let times = [0.0, 1.0, 2.0, 3.0];
    let mut uniform_loops = 0;
    for _ in 0..150 {
        // middle pair close together, outer keys far: the hard case
        let p1 = DVec3::new(next(), next(), 0.0);
        let p2 = p1 + 0.2 * DVec3::new(next(), next(), 0.0);
        let p0 = p1 + 2.0 * DVec3::new(next(), next(), 0.0);
        let p3 = p2 + 2.0 * DVec3::new(next(), next(), 0.0);
        let points = [p0, p1, p2, p3];
        let c = fit_points(&times, &points, &SplineKind::Centripetal).segments()[1];
        assert!(!self_intersects(&c), "centripetal loops for {points:?}");
        let speed = min_relative_speed(&c);
        assert!(speed > 1e-6, "centripetal stops ({speed}) for {points:?}");
        let u = fit_points(&times, &points, &SplineKind::CatmullRom).segments()[1];
        uniform_loops += self_intersects(&u) as usize;
    }
    eprintln!("uniform Catmull-Rom self-intersects in {uniform_loops} of 150 configurations");
    assert!(uniform_loops > 0);
}

/// A near-hold (two keys 1e-9 apart between neighbours 1 unit away):
/// centripetal and chordal keep that segment within a few chord lengths of
/// the pair, with finite coefficients, while uniform Catmull–Rom swings far
/// out of it. (Exact holds are split off and constant; see curve_props.)
#[test]
fn near_hold_stays_small_for_centripetal_and_chordal() {
    let eps = 1e-9;
    let points = [
        DVec3::new(-1.0, 0.5, 0.0),
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(eps, 0.0, 0.0),
        DVec3::new(0.3, 1.0, 0.0),
    ];
    let times = [0.0, 1.0, 2.0, 3.0];
    let excursion = |kind: &SplineKind| {
        let seg = fit_points(&times, &points, kind).segments()[1];
        assert!(seg.coeffs.iter().all(|c| c.is_finite()));
        (0..=SAMPLES)
            .map(|k| (seg.eval(k as f64 / SAMPLES as f64) - points[1]).length())
            .fold(0.0, f64::max)
    };
    for kind in [SplineKind::Centripetal, SplineKind::Chordal] {
        let e = excursion(&kind);
        assert!(e <= 3.0 * eps, "{}: excursion {e}", kind.name());
    }
    assert!(excursion(&SplineKind::CatmullRom) > 1e3 * eps);
}
