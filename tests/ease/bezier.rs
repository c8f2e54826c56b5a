//! cubic-bezier against independent references: a high-resolution
//! bisection written here (Bernstein form, 200 halvings), values computed
//! at 40 digits (mpmath bisection, 140 halvings), and published values.

use gltf_pace::ease::{self, EaseError};
use proptest::prelude::*;

/// Agreement with the bisection reference (normalized distance): the solve
/// stops at |x(p) − t| ≤ 1e-9, so y is within 1e-9 · max|dy/dx|.
const REFERENCE_TOL_DISTANCE: f64 = 1e-8;

/// y at time t by bisection on the Bernstein form.
fn reference(p: [f64; 4], t: f64) -> f64 {
    let bern = |a: f64, b: f64, u: f64| {
        3.0 * (1.0 - u) * (1.0 - u) * u * a + 3.0 * (1.0 - u) * u * u * b + u * u * u
    };
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if bern(p[0], p[2], m) < t {
            lo = m;
        } else {
            hi = m;
        }
    }
    bern(p[1], p[3], 0.5 * (lo + hi))
}

use crate::common::build_ease as build;

#[test]
fn css_keywords_match_bisection_reference() {
    for (name, p) in [
        ("ease", [0.25, 0.1, 0.25, 1.0]),
        ("ease-in", [0.42, 0.0, 1.0, 1.0]),
        ("ease-out", [0.0, 0.0, 0.58, 1.0]),
        ("ease-in-out", [0.42, 0.0, 0.58, 1.0]),
    ] {
        let kw = build(name, false).unwrap();
        let explicit = build(
            &format!("cubic-bezier({},{},{},{})", p[0], p[1], p[2], p[3]),
            false,
        )
        .unwrap();
        assert_eq!(kw.name(), name);
        for i in 0..=1000 {
            let t = i as f64 / 1000.0;
            let r = reference(p, t);
            assert!(
                (kw.distance(t) - r).abs() < REFERENCE_TOL_DISTANCE,
                "{name} at {t}: {} vs {r}",
                kw.distance(t)
            );
            assert_eq!(kw.distance(t), explicit.distance(t));
        }
    }
}

#[test]
fn css_keywords_match_high_precision_values() {
    // 40-digit bisection (mpmath), rounded to 15 digits.
    let ease_values = [
        (0.1, 0.0947963057160432),
        (0.25, 0.40851059135539587),
        (0.5, 0.802403387584857),
        (0.75, 0.960458978348974),
        (0.9, 0.994316477484556),
    ];
    let in_out_values = [
        (0.1, 0.0197224535483112),
        (0.25, 0.129161931047320),
        (0.5, 0.5),
        (0.75, 0.870838068952680),
        (0.9, 0.980277546451689),
    ];
    let e = build("ease", false).unwrap();
    for (t, want) in ease_values {
        assert!(
            (e.distance(t) - want).abs() < REFERENCE_TOL_DISTANCE,
            "ease at {t}"
        );
    }
    let e = build("ease-in-out", false).unwrap();
    for (t, want) in in_out_values {
        assert!(
            (e.distance(t) - want).abs() < REFERENCE_TOL_DISTANCE,
            "ease-in-out at {t}"
        );
    }
}

#[test]
fn published_values() {
    // Chromium's cc/timing_function_unittest.cc, cubic-bezier(0.25,0,0.75,1),
    // published to 5 decimals with tolerance 1.5e-4.
    let e = build("cubic-bezier(0.25,0,0.75,1)", false).unwrap();
    for (t, want) in [
        (0.05, 0.01136),
        (0.1, 0.03978),
        (0.25, 0.18235),
        (0.4, 0.36761),
        (0.5, 0.5),
        (0.75, 0.81764),
        (0.95, 0.98863),
    ] {
        assert!((e.distance(t) - want).abs() < 1.5e-4, "at {t}");
    }
    // CSS ease-in, 40-digit bisection (mpmath), rounded to 16 digits.
    let e = build("ease-in", false).unwrap();
    assert!((e.distance(0.4) - 0.2148609387528934).abs() < REFERENCE_TOL_DISTANCE);
    assert!((e.distance(0.6) - 0.4291197692963172).abs() < REFERENCE_TOL_DISTANCE);
    // An overshooting curve, published to 8 digits (colormath's easing
    // tests), confirmed at 40 digits: backs up, so refused by default.
    let spec = "cubic-bezier(0.3,-1,0.7,2)";
    let err = build(spec, false).unwrap_err().to_string();
    assert!(err.contains("backs up"), "{err}");
    let e = build(spec, true).unwrap();
    assert!((e.distance(0.2) + 0.1752580).abs() < 1e-7);
    assert!((e.distance(0.4) - 0.22073628).abs() < 1e-8);
    assert!((e.distance(0.8) - 1.17525804).abs() < 1e-8);
}

#[test]
fn x_outside_unit_interval_is_malformed() {
    for spec in [
        "cubic-bezier(1.2,0,1,1)",
        "cubic-bezier(0,0,-0.1,1)",
        "cubic-bezier(0,0,1)",
        "cubic-bezier(0,0,1,1",
        "cubic-bezier(a,0,1,1)",
    ] {
        let err = ease::EaseSpec::parse(spec).unwrap_err();
        assert!(matches!(err, EaseError::Malformed { .. }), "{spec}: {err}");
        assert!(err.to_string().contains("valid forms"), "{err}");
    }
}

#[test]
fn diagonal_control_points_are_constant() {
    let e = build("cubic-bezier(0.3,0.3,0.6,0.6)", false).unwrap();
    assert!(e.is_constant());
    assert!(!build("ease", false).unwrap().is_constant());
}

proptest! {
    #[test]
    fn random_curves_match_reference(x1 in 0.0..=1.0f64, y1 in -1.0..2.0f64, x2 in 0.0..=1.0f64, y2 in -1.0..2.0f64, t in 0.0..=1.0f64) {
        let e = build(&format!("cubic-bezier({x1},{y1},{x2},{y2})"), true).unwrap();
        // Steep curves amplify the time tolerance: scale by the slope bound
        // of y over x near t (finite away from vertical tangents).
        let r = reference([x1, y1, x2, y2], t);
        let slope = e.speed(t).abs().min(1e6);
        prop_assert!((e.distance(t) - r).abs() <= 1e-9 * (1.0 + slope) + 1e-10, "{} vs {}", e.distance(t), r);
    }

    #[test]
    fn y_in_unit_interval_is_accepted_and_monotone(x1 in 0.0..=1.0f64, y1 in 0.0..=1.0f64, x2 in 0.0..=1.0f64, y2 in 0.0..=1.0f64) {
        let e = build(&format!("cubic-bezier({x1},{y1},{x2},{y2})"), false).unwrap();
        let mut prev = 0.0;
        for i in 0..=500 {
            let s = e.distance(i as f64 / 500.0);
            prop_assert!(s >= prev - 1e-9);
            prev = s;
        }
    }
}
