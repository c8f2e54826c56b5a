//! Inverse arc length: s(t(s)) = s to 1e-12 relative over many random s,
//! for multi-segment paths with uneven knots; degenerate segments (zero
//! length, cusps, a single point) neither hang nor give NaN.

use crate::reference;

use glam::DVec3;
use gltf_pace::arclen::{Accuracy, ArcLengthMap, ArcLengthOptions, InverseMethod, Method};
use gltf_pace::curve::{CubicPath, CubicSegment, Curve};
use reference::Rng;

/// Required |s(t(s)) − s| relative to s (dimensionless).
const INVERSE_REL: f64 = 1e-12;

/// A C¹ Hermite path through random keys with random tangents and uneven knots.
fn random_path(rng: &mut Rng, keys: usize) -> CubicPath {
    let mut t = 0.0;
    let mut knots = vec![t];
    for _ in 1..keys {
        t += 0.05 + rng.next();
        knots.push(t);
    }
    let pts: Vec<DVec3> = (0..keys).map(|_| rng.vec(10.0)).collect();
    let tans: Vec<DVec3> = (0..keys).map(|_| rng.vec(20.0)).collect();
    let segs = (0..keys - 1)
        .map(|i| {
            let h = knots[i + 1] - knots[i];
            CubicSegment::hermite(pts[i], tans[i] * h, pts[i + 1], tans[i + 1] * h)
        })
        .collect();
    CubicPath::new(knots, segs).unwrap()
}

/// Rounding u to a time in seconds moves s by up to about
/// |v(t)| · ulp(t); this allowance (scene units) covers it at 8 ε.
fn time_rounding(map_path: &CubicPath, t: f64) -> f64 {
    let (t0, t1) = map_path.domain();
    8.0 * f64::EPSILON * (t.abs() + (t1 - t0)) * map_path.velocity(t).length()
}

fn check_round_trip(
    path: &CubicPath,
    map: &ArcLengthMap,
    rng: &mut Rng,
    queries: usize,
    what: &str,
) {
    for _ in 0..queries {
        let s = rng.next() * map.total();
        // parameter level: s(u(s)) = s to 1e-12 relative
        let (i, u) = map.param_at(s);
        let back = map.length_at_param(i, u);
        assert!(
            (back - s).abs() <= INVERSE_REL * s,
            "{what}: s = {s}, (i, u) = ({i}, {u}), s(u) = {back}, rel {:e}",
            (back - s).abs() / s
        );
        // time level: the same, plus the rounding of u to seconds
        let t = map.time_at(s);
        let back = map.length_at(t);
        assert!(
            (back - s).abs() <= INVERSE_REL * s + time_rounding(path, t),
            "{what}: s = {s}, t = {t}, s(t) = {back}"
        );
    }
}

#[test]
fn default_newton_inverse_round_trips_to_1e_12() {
    let mut rng = Rng(11);
    for keys in [2, 5, 30] {
        let path = random_path(&mut rng, keys);
        let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
        check_round_trip(&path, &map, &mut rng, 2000, "default");
    }
}

#[test]
fn newton_inverse_round_trips_for_every_method_and_accuracy() {
    let mut rng = Rng(12);
    let path = random_path(&mut rng, 8);
    for method in Method::ALL {
        for acc in [1e-4, 1e-6, 1e-9] {
            let o = ArcLengthOptions::default()
                .with_method(method)
                .with_accuracy(Accuracy::new(acc).unwrap());
            check_round_trip(
                &path,
                &ArcLengthMap::new(&path, &o),
                &mut rng,
                300,
                method.name(),
            );
        }
    }
}

#[test]
fn table_inverse_is_exact_for_tables_and_close_for_quadratures() {
    let mut rng = Rng(13);
    let path = random_path(&mut rng, 8);
    for method in [Method::Table, Method::AdaptiveTable] {
        let o = ArcLengthOptions::default()
            .with_method(method)
            .with_inverse(InverseMethod::Table);
        check_round_trip(
            &path,
            &ArcLengthMap::new(&path, &o),
            &mut rng,
            300,
            "table/table",
        );
    }
    // quadrature + linear interpolation: error below the table's own
    // chord-versus-arc scale, and t(s) still non-decreasing
    let o = ArcLengthOptions::default().with_inverse(InverseMethod::Table);
    let map = ArcLengthMap::new(&path, &o);
    let mut last = f64::NEG_INFINITY;
    let mut worst: f64 = 0.0;
    for k in 0..=2000 {
        let s = map.total() * k as f64 / 2000.0;
        let t = map.time_at(s);
        assert!(t >= last);
        last = t;
        worst = worst.max((map.length_at(t) - s).abs());
    }
    assert!(worst > 0.0 && worst < 1e-2 * map.total(), "worst {worst}");
}

fn degenerate_path() -> CubicPath {
    let c = 0.437; // cusp off the table entries
    let cusp = CubicSegment::new(
        DVec3::new(c * c, -c * c * c, 0.0),
        DVec3::new(-2.0 * c, 3.0 * c * c, 0.0),
        DVec3::new(1.0, -3.0 * c, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    );
    let end = cusp.eval(1.0);
    let d = DVec3::new(3.0, 0.0, 4.0);
    // straight cusp P = end + d ((u − c2)³ + c2³), starting at `end`
    let c2 = 0.61;
    let line_cusp = CubicSegment::new(end, 3.0 * c2 * c2 * d, -3.0 * c2 * d, d);
    let end2 = line_cusp.eval(1.0);
    let segs = vec![
        CubicSegment::constant(cusp.eval(0.0)), // hold
        cusp,
        CubicSegment::constant(end), // hold
        line_cusp,
        CubicSegment::line(end2, end2 + DVec3::new(1e-300, 0.0, 0.0)), // tiny
        CubicSegment::hermite(end2, DVec3::ZERO, end2 + DVec3::X, DVec3::ZERO), // zero end speeds
    ];
    CubicPath::new(vec![0.0, 1.0, 2.0, 2.5, 3.5, 3.6, 4.0], segs).unwrap()
}

#[test]
fn degenerate_segments_neither_hang_nor_give_nan() {
    let path = degenerate_path();
    for method in Method::ALL {
        for inverse in [InverseMethod::Newton, InverseMethod::Table] {
            for closed_forms in [true, false] {
                let o = ArcLengthOptions::default()
                    .with_method(method)
                    .with_inverse(inverse)
                    .with_closed_forms(closed_forms);
                let map = ArcLengthMap::new(&path, &o);
                assert!(map.total().is_finite() && map.total() > 0.0);
                assert_eq!(map.segment_lengths()[0], 0.0);
                assert_eq!(map.segment_lengths()[2], 0.0);
                // a hold maps to its start
                assert_eq!(map.time_at(0.0), 0.0);
                let s_hold = map.length_at(2.0);
                assert_eq!(map.length_at(2.4), s_hold);
                assert!(map.time_at(s_hold) <= 2.0 + 1e-12);
                let mut last_t = f64::NEG_INFINITY;
                for k in 0..=500 {
                    let s = map.total() * k as f64 / 500.0;
                    let t = map.time_at(s);
                    assert!(
                        t.is_finite() && (0.0..=4.0).contains(&t),
                        "{method} {s} {t}"
                    );
                    assert!(t >= last_t);
                    last_t = t;
                    let back = map.length_at(t);
                    assert!(back.is_finite());
                    if method.is_table() || inverse == InverseMethod::Newton {
                        assert!(
                            (back - s).abs() <= INVERSE_REL * s + time_rounding(&path, t),
                            "{method} {inverse}: {s} vs {back}"
                        );
                    }
                }
                // s(t) never decreases, also across the cusps at t ≈ 1.44, 3.11
                let mut last_s = 0.0;
                for k in 0..=20_000 {
                    let s = map.length_at(4.0 * k as f64 / 20_000.0);
                    assert!(s >= last_s, "{method}: s decreases at step {k}");
                    last_s = s;
                }
                for t in [f64::NAN, -1.0, 9.0, f64::INFINITY] {
                    assert!(map.length_at(t).is_finite());
                }
                for s in [f64::NAN, -1.0, f64::INFINITY] {
                    assert!(map.time_at(s).is_finite());
                }
            }
        }
    }
}

#[test]
fn a_single_point_path_has_zero_length() {
    let path = CubicPath::point(DVec3::ONE, 2.5);
    let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
    assert_eq!(map.total(), 0.0);
    assert_eq!(map.length_at(7.0), 0.0);
    assert_eq!(map.time_at(1.0), 2.5);
    assert_eq!(path.domain(), (2.5, 2.5));
}

#[test]
fn nearest_entry_lookups_return_table_entries() {
    let mut rng = Rng(14);
    let path = random_path(&mut rng, 4);
    let o = ArcLengthOptions::default().with_method(Method::Table);
    let map = ArcLengthMap::new(&path, &o);
    let (t0, _) = path.domain();
    let h = path.segment_duration(0);
    // entries of segment 0 sit at u = j/10 (the last one is also the
    // first of segment 1, whose own steps may be shorter)
    for j in 0..10 {
        let t = t0 + h * j as f64 / 10.0;
        let s = map.table_length_nearest(t + 0.04 * h);
        assert!(
            (s - map.length_at(t)).abs() <= 1e-12 * map.total(),
            "entry {j}"
        );
        assert!((map.table_time_nearest(s) - t).abs() <= 1e-12 * h);
    }
    assert_eq!(map.time_after(t0, 0.0), t0);
    let t = map.time_after(t0 + 0.3 * h, 1.0);
    assert!((map.length_between(t0 + 0.3 * h, t) - 1.0).abs() < 1e-12 * map.total());
}

#[test]
fn non_finite_segments_are_rejected_or_held() {
    let good = CubicSegment::line(DVec3::ZERO, DVec3::X);
    let bad = CubicSegment::new(
        DVec3::X,
        DVec3::new(f64::NAN, 0.0, 0.0),
        DVec3::ZERO,
        DVec3::ZERO,
    );
    let path = CubicPath::new(vec![0.0, 1.0, 2.0, 3.0], vec![good, bad, good]).unwrap();
    let o = ArcLengthOptions::default();
    assert_eq!(
        ArcLengthMap::try_new(&path, &o).err(),
        Some(gltf_pace::arclen::ArcLengthError::NonFiniteSegment(1))
    );
    let map = ArcLengthMap::new(&path, &o);
    assert_eq!(map.segment_lengths(), &[1.0, 0.0, 1.0]);
    assert_eq!(map.time_at(1.0), 1.0);
    assert_eq!(map.length_at(1.5), 1.0);
}

#[test]
fn counts_out_of_range_are_rejected_or_clamped() {
    use gltf_pace::arclen::ArcLengthError;
    // a quarter circle's cubic: its length depends on the rule and table
    let seg = CubicSegment::new(
        DVec3::X,
        DVec3::new(0.0, 1.5, 0.0),
        DVec3::new(-1.5, 0.0, 0.0),
        DVec3::new(0.5, -0.5, 0.0),
    );
    let path = CubicPath::new(vec![0.0, 1.0], vec![seg]).unwrap();
    let with = |gauss_points, table_steps, method| {
        ArcLengthOptions::default()
            .with_gauss_points(gauss_points)
            .with_table_steps(table_steps)
            .with_method(method)
    };
    let length = |o: &ArcLengthOptions| ArcLengthMap::new(&path, o).total();
    for (points, steps, refused) in [
        (1, 10, ArcLengthError::GaussPoints(1)),
        (65, 10, ArcLengthError::GaussPoints(65)),
        (8, 0, ArcLengthError::TableSteps(0)),
        (8, 5000, ArcLengthError::TableSteps(5000)),
    ] {
        let o = with(points, steps, Method::Table);
        assert_eq!(ArcLengthMap::try_new(&path, &o).err(), Some(refused));
        // new measures with the nearest count in range
        let near = with(points.clamp(2, 64), steps.clamp(1, 4096), Method::Table);
        assert_eq!(length(&o), length(&near));
    }
    let g = with(1, 10, Method::Gauss);
    assert_eq!(length(&g), length(&with(2, 10, Method::Gauss)));
}

#[test]
fn query_order_does_not_change_answers() {
    // the map remembers the segment of its last query as a search hint:
    // a sweep, a reversed sweep and a fresh map per query must agree
    // exactly, and so must a clone taken mid-sweep
    let mut rng = Rng(15);
    let path = random_path(&mut rng, 40);
    let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
    let (t0, t1) = path.domain();
    let ts: Vec<f64> = (0..=400)
        .map(|k| t0 + (t1 - t0) * k as f64 / 400.0)
        .collect();
    let ss: Vec<f64> = (0..=400).map(|k| map.total() * k as f64 / 400.0).collect();
    let forward: Vec<(f64, f64)> = ts
        .iter()
        .zip(&ss)
        .map(|(&t, &s)| (map.length_at(t), map.time_at(s)))
        .collect();
    let backward: Vec<(f64, f64)> = ts
        .iter()
        .zip(&ss)
        .rev()
        .map(|(&t, &s)| (map.length_at(t), map.time_at(s)))
        .collect();
    for (k, ((&t, &s), &f)) in ts.iter().zip(&ss).zip(&forward).enumerate() {
        let fresh = ArcLengthMap::new(&path, &ArcLengthOptions::default());
        assert_eq!(f, (fresh.length_at(t), fresh.time_at(s)), "query {k}");
        assert_eq!(f, backward[ts.len() - 1 - k], "query {k} backwards");
    }
    let copy = map.clone();
    assert_eq!(copy.time_at(ss[200]), forward[200].1);
}
