//! keys, smooth-keys and velocity: interpolation hits its keys, stays
//! monotone on monotone data, and velocity profiles integrate to 1.

use gltf_pace::ease::{self, Ease, EaseError};
use proptest::prelude::*;

use crate::common::build_ease as build;

fn keys_spec(keys: &[(f64, f64)]) -> String {
    let items: Vec<String> = keys.iter().map(|(t, s)| format!("{t}={s}")).collect();
    format!("keys:{}", items.join(","))
}

/// Composite Simpson's rule of `f` over [a, b] with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        sum += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// Random monotone keys strictly inside (0, 1) in time.
fn monotone_keys() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((0.01..1.0f64, 0.0..1.0f64), 1..12).prop_map(|raw| {
        let (tsum, ssum): (f64, f64) = raw.iter().fold((0.0, 0.0), |a, r| (a.0 + r.0, a.1 + r.1));
        let (tsum, ssum) = (tsum + 0.5, ssum + 0.5);
        let (mut t, mut s) = (0.0, 0.0);
        raw.iter()
            .map(|r| {
                t += r.0 / tsum;
                s += r.1 / ssum;
                (t, s)
            })
            .collect()
    })
}

fn assert_monotone(e: &Ease, n: usize) -> Result<(), TestCaseError> {
    let mut prev = e.distance(0.0);
    for i in 1..=n {
        let s = e.distance(i as f64 / n as f64);
        prop_assert!(
            s >= prev - 1e-12,
            "backs up at {}: {} < {}",
            i as f64 / n as f64,
            s,
            prev
        );
        prop_assert!((-1e-12..=1.0 + 1e-12).contains(&s));
        prev = s;
    }
    Ok(())
}

proptest! {
    #[test]
    fn keys_hit_their_keys_and_stay_monotone(keys in monotone_keys()) {
        let e = build(&keys_spec(&keys), false).unwrap();
        for &(t, s) in &keys {
            prop_assert!((e.distance(t) - s).abs() < 1e-12, "key {t}={s}: {}", e.distance(t));
        }
        assert_monotone(&e, 2000)?;
        prop_assert!(e.backtrack().is_none());
    }

    #[test]
    fn smooth_keys_hit_every_track_key(inner in monotone_keys()) {
        let mut keys = vec![(0.0, 0.0)];
        keys.extend(inner.iter().copied());
        keys.push((1.0, 1.0));
        let spec = ease::EaseSpec::parse("smooth-keys").unwrap();
        prop_assert!(spec.needs_keys());
        let e = spec.build(Some(&keys), false).unwrap();
        for &(t, s) in &keys {
            prop_assert!((e.distance(t) - s).abs() < 1e-12);
        }
        assert_monotone(&e, 2000)?;
        // The speed is continuous across every key (C¹ interpolant).
        for &(t, _) in &keys[1..keys.len() - 1] {
            let (a, b) = (e.speed(t - 1e-12), e.speed(t + 1e-12));
            prop_assert!((a - b).abs() < 1e-5 * (1.0 + a.abs()), "speed jumps at {t}: {a} vs {b}");
        }
    }

    #[test]
    fn velocity_profiles_integrate_to_one(vs in prop::collection::vec(0.0..5.0f64, 2..10), lead in 0.1..3.0f64) {
        let n = vs.len();
        let mut items = vec![format!("0={lead}")];
        items.extend(vs.iter().enumerate().map(|(i, v)| format!("{}={v}", (i + 1) as f64 / n as f64)));
        let e = build(&format!("velocity:{}", items.join(",")), false).unwrap();
        prop_assert!((e.distance(1.0) - 1.0).abs() < 1e-15);
        // An independent integral of the reported speed.
        let total = simpson(|t| e.speed(t), 0.0, 1.0, 4000);
        prop_assert!((total - 1.0).abs() < 1e-6, "integral of speed {}", total);
        for i in 1..10 {
            let t = i as f64 / 10.0;
            let part = simpson(|x| e.speed(x), 0.0, t, 2000);
            prop_assert!((part - e.distance(t)).abs() < 1e-6);
        }
        assert_monotone(&e, 1000)?;
    }
}

#[test]
fn keys_with_speeds_are_a_hermite_with_those_speeds() {
    let e = build("keys:0.5=0.4/1.5", false).unwrap();
    assert!((e.distance(0.5) - 0.4).abs() < 1e-15);
    assert!((e.speed(0.5) - 1.5).abs() < 1e-12);
    // With given speeds 1 on the diagonal the function is E(t) = t.
    let e = build("keys:0.25=0.25/1,0.5=0.5,0.75=0.75/1", false).unwrap();
    assert!(e.is_constant());
    for i in 0..=100 {
        let t = i as f64 / 100.0;
        assert!((e.distance(t) - t).abs() < 1e-15);
    }
    // A speed that makes the curve overshoot is refused, with its place.
    let err = build("keys:0.5=0.5/0,0.55=0.9/40", false).unwrap_err();
    assert!(matches!(err, EaseError::BacksUp { .. }), "{err}");
}

#[test]
fn stalls_late_starts_and_early_finishes_are_allowed() {
    let e = build("keys:0.2=0,0.8=1", false).unwrap();
    for i in 0..=20 {
        let t = i as f64 / 100.0;
        assert_eq!(e.distance(t), 0.0, "late start at {t}");
        assert_eq!(e.distance(1.0 - t), 1.0, "early finish at {}", 1.0 - t);
    }
    let e = build("keys:0.3=0.5,0.6=0.5", false).unwrap();
    for i in 0..=30 {
        let t = 0.3 + i as f64 / 100.0;
        assert!((e.distance(t) - 0.5).abs() < 1e-15, "stall at {t}");
    }
}

#[test]
fn velocity_tent_matches_its_closed_form() {
    // Keys 0=0, 0.5=1, 1=0: Fritsch–Carlson slopes 2, 0, −2; on [0, ½] the
    // speed is v(u) = −u³ + u² + u (u = 2t), area 7/24 per half.
    let e = build("velocity:0=0,0.5=1,1=0", false).unwrap();
    for i in 0..=50 {
        let t = i as f64 / 100.0;
        let u = 2.0 * t;
        let d = 0.5 * (-u.powi(4) / 4.0 + u.powi(3) / 3.0 + u * u / 2.0) / (7.0 / 12.0);
        assert!((e.distance(t) - d).abs() < 1e-14, "at {t}");
        assert!(
            (e.distance(1.0 - t) - (1.0 - d)).abs() < 1e-14,
            "at {}",
            1.0 - t
        );
        assert!((e.speed(t) - (-u.powi(3) + u * u + u) / (7.0 / 12.0)).abs() < 1e-12);
    }
    assert!(build("velocity:0.5=2", false).unwrap().is_constant());
    assert!(build("velocity:0=1,1=1", false).unwrap().is_constant());
}

#[test]
fn velocity_that_goes_negative_backs_up() {
    let spec = "velocity:0=1,0.5=-0.5,1=1";
    let e = build(spec, true).unwrap();
    let err = build(spec, false).unwrap_err();
    let EaseError::BacksUp { at, .. } = &err else {
        panic!("{err}")
    };
    assert!(at.earlier < at.later && at.distance_later < at.distance_earlier);
    // It turns where the speed crosses zero: both ends of the witness.
    assert!(
        e.speed(at.earlier).abs() < 1e-9 && e.speed(at.later).abs() < 1e-9,
        "{at:?}"
    );
    assert!(
        err.to_string().starts_with(&format!("{spec} backs up: E(")),
        "{err}"
    );
    let err = build("velocity:0=0,1=0", false).unwrap_err();
    assert!(matches!(err, EaseError::Malformed { .. }), "{err}");
    assert!(err.to_string().contains("covers no distance"));
}

#[test]
fn smooth_keys_errors_name_the_problem() {
    let spec = ease::EaseSpec::parse("smooth-keys").unwrap();
    assert!(matches!(
        spec.build(None, false),
        Err(EaseError::MissingKeys)
    ));
    let cases: [&[(f64, f64)]; 4] = [
        &[(0.0, 0.0)],
        &[(0.0, 0.0), (0.5, f64::NAN), (1.0, 1.0)],
        &[(0.0, 0.0), (0.6, 0.5), (0.4, 0.7), (1.0, 1.0)],
        &[(0.0, 0.0), (0.5, 0.5), (0.9, 0.9)],
    ];
    for keys in cases {
        let err = spec.build(Some(keys), false).unwrap_err();
        assert!(matches!(err, EaseError::BadKeys { .. }), "{keys:?}: {err}");
    }
    // Rounding slack at the ends is accepted.
    let keys = [(0.0, -1e-12), (0.5, 0.4), (1.0 + 1e-12, 1.0 + 1e-12)];
    let e = spec.build(Some(&keys), false).unwrap();
    assert_eq!(e.distance(1.0), 1.0);
}
