//! Every named ease against its closed form (written here independently
//! from the published formulas), E(0) = 0 and E(1) = 1, continuity at the
//! ends, and speed against central finite differences.

use gltf_pace::ease::{self, Ease};
use std::f64::consts::PI;

/// Agreement with a closed form, normalized distance.
const CLOSED_FORM_TOL_DISTANCE: f64 = 1e-12;

fn build(spec: &str) -> Ease {
    ease::EaseSpec::parse(spec)
        .unwrap()
        .build(None, true)
        .unwrap()
}

fn grid(n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| i as f64 / n as f64)
}

/// Penner's formulas as published on easings.net (without their special
/// cases at t = 0 and t = 1), one function per name.
fn penner_reference(name: &str, x: f64) -> f64 {
    let c1 = 1.70158;
    let c2 = c1 * 1.525;
    let c3 = c1 + 1.0;
    let c4 = 2.0 * PI / 3.0;
    let c5 = 2.0 * PI / 4.5;
    let bounce_out = |x: f64| {
        let (n1, d1) = (7.5625, 2.75);
        if x < 1.0 / d1 {
            n1 * x * x
        } else if x < 2.0 / d1 {
            let y = x - 1.5 / d1;
            n1 * y * y + 0.75
        } else if x < 2.5 / d1 {
            let y = x - 2.25 / d1;
            n1 * y * y + 0.9375
        } else {
            let y = x - 2.625 / d1;
            n1 * y * y + 0.984375
        }
    };
    match name {
        "ease-in-quad" => x * x,
        "ease-out-quad" => 1.0 - (1.0 - x) * (1.0 - x),
        "ease-in-out-quad" if x < 0.5 => 2.0 * x * x,
        "ease-in-out-quad" => 1.0 - (-2.0 * x + 2.0).powi(2) / 2.0,
        "ease-in-cubic" => x * x * x,
        "ease-out-cubic" => 1.0 - (1.0 - x).powi(3),
        "ease-in-out-cubic" if x < 0.5 => 4.0 * x * x * x,
        "ease-in-out-cubic" => 1.0 - (-2.0 * x + 2.0).powi(3) / 2.0,
        "ease-in-quart" => x.powi(4),
        "ease-out-quart" => 1.0 - (1.0 - x).powi(4),
        "ease-in-out-quart" if x < 0.5 => 8.0 * x.powi(4),
        "ease-in-out-quart" => 1.0 - (-2.0 * x + 2.0).powi(4) / 2.0,
        "ease-in-quint" => x.powi(5),
        "ease-out-quint" => 1.0 - (1.0 - x).powi(5),
        "ease-in-out-quint" if x < 0.5 => 16.0 * x.powi(5),
        "ease-in-out-quint" => 1.0 - (-2.0 * x + 2.0).powi(5) / 2.0,
        "ease-in-sine" => 1.0 - (x * PI / 2.0).cos(),
        "ease-out-sine" => (x * PI / 2.0).sin(),
        "ease-in-out-sine" => -((PI * x).cos() - 1.0) / 2.0,
        "ease-in-expo" => 2f64.powf(10.0 * x - 10.0),
        "ease-out-expo" => 1.0 - 2f64.powf(-10.0 * x),
        "ease-in-out-expo" if x < 0.5 => 2f64.powf(20.0 * x - 10.0) / 2.0,
        "ease-in-out-expo" => (2.0 - 2f64.powf(-20.0 * x + 10.0)) / 2.0,
        "ease-in-circ" => 1.0 - (1.0 - x * x).sqrt(),
        "ease-out-circ" => (1.0 - (x - 1.0) * (x - 1.0)).sqrt(),
        "ease-in-out-circ" if x < 0.5 => (1.0 - (1.0 - (2.0 * x).powi(2)).sqrt()) / 2.0,
        "ease-in-out-circ" => ((1.0 - (-2.0 * x + 2.0).powi(2)).sqrt() + 1.0) / 2.0,
        "ease-in-back" => c3 * x * x * x - c1 * x * x,
        "ease-out-back" => 1.0 + c3 * (x - 1.0).powi(3) + c1 * (x - 1.0).powi(2),
        "ease-in-out-back" if x < 0.5 => (2.0 * x).powi(2) * ((c2 + 1.0) * 2.0 * x - c2) / 2.0,
        "ease-in-out-back" => {
            ((2.0 * x - 2.0).powi(2) * ((c2 + 1.0) * (x * 2.0 - 2.0) + c2) + 2.0) / 2.0
        }
        "ease-in-elastic" => -(2f64.powf(10.0 * x - 10.0)) * ((x * 10.0 - 10.75) * c4).sin(),
        "ease-out-elastic" => 2f64.powf(-10.0 * x) * ((x * 10.0 - 0.75) * c4).sin() + 1.0,
        "ease-in-out-elastic" if x < 0.5 => {
            -(2f64.powf(20.0 * x - 10.0) * ((20.0 * x - 11.125) * c5).sin()) / 2.0
        }
        "ease-in-out-elastic" => {
            2f64.powf(-20.0 * x + 10.0) * ((20.0 * x - 11.125) * c5).sin() / 2.0 + 1.0
        }
        "ease-in-bounce" => 1.0 - bounce_out(1.0 - x),
        "ease-out-bounce" => bounce_out(x),
        "ease-in-out-bounce" if x < 0.5 => (1.0 - bounce_out(1.0 - 2.0 * x)) / 2.0,
        "ease-in-out-bounce" => (1.0 + bounce_out(2.0 * x - 1.0)) / 2.0,
        _ => panic!("no reference for {name}"),
    }
}

fn penner_names() -> Vec<String> {
    let mut v = Vec::new();
    for f in [
        "quad", "cubic", "quart", "quint", "sine", "expo", "circ", "back", "elastic", "bounce",
    ] {
        for d in ["ease-in", "ease-out", "ease-in-out"] {
            v.push(format!("{d}-{f}"));
        }
    }
    v
}

#[test]
fn penner_set_matches_published_formulas() {
    for name in penner_names() {
        let e = build(&name);
        // Expo and elastic are affinely normalized to be continuous at the
        // ends (documented): apply the same map to the raw formula.
        let (r0, r1) = (penner_reference(&name, 0.0), penner_reference(&name, 1.0));
        let normalized = name.contains("expo") || name.contains("elastic");
        if !normalized {
            assert!(r0.abs() < 1e-15 && (r1 - 1.0).abs() < 1e-15, "{name}");
        }
        for t in grid(1000) {
            let raw = penner_reference(&name, t);
            let want = if normalized {
                (raw - r0) / (r1 - r0)
            } else {
                raw
            };
            let got = e.distance(t);
            assert!(
                (got - want).abs() < CLOSED_FORM_TOL_DISTANCE,
                "{name} at {t}: {got} vs {want}"
            );
            if normalized {
                // The normalization moves the curve by at most 2^-10.
                assert!((got - raw).abs() <= 2f64.powi(-10) + 1e-15, "{name} at {t}");
            }
        }
    }
}

#[test]
fn seed_presets_match_their_formulas() {
    type Formula = fn(f64) -> f64;
    let cases: [(&str, Formula); 5] = [
        ("constant", |t| t),
        ("ease-out-quad", |t| (2.0 - t) * t),
        ("ease-in-quad", |t| t * t),
        ("ease-in-out-sine", |t| {
            ((t * PI - PI / 2.0).sin() + 1.0) / 2.0
        }),
        ("smoothstep", |t| -2.0 * t * t * t + 3.0 * t * t),
    ];
    for (name, f) in cases {
        let e = build(name);
        for t in grid(1000) {
            assert!(
                (e.distance(t) - f(t)).abs() < CLOSED_FORM_TOL_DISTANCE,
                "{name} at {t}"
            );
        }
    }
    assert!(build("constant").is_constant());
    assert!(!build("smoothstep").is_constant());
}

/// Parent's sinusoidal ease-in/ease-out, transcribed directly.
fn parent_sine(k1: f64, k2: f64, t: f64) -> f64 {
    let f = k1 * 2.0 / PI + k2 - k1 + (1.0 - k2) * 2.0 / PI;
    let s = if t < k1 {
        k1 * (2.0 / PI) * ((t / k1 * PI / 2.0 - PI / 2.0).sin() + 1.0)
    } else if t <= k2 {
        2.0 * k1 / PI + t - k1
    } else {
        2.0 * k1 / PI + k2 - k1 + (1.0 - k2) * (2.0 / PI) * ((t - k2) / (1.0 - k2) * PI / 2.0).sin()
    };
    s / f
}

/// Constant-acceleration ease-in/ease-out, from its speed profile: the
/// distance is the area of the trapezoid under the speed up to t.
fn parabolic_reference(t1: f64, t2: f64, t: f64) -> f64 {
    let v0 = 2.0 / (1.0 - t1 + t2);
    let speed = |x: f64| {
        if x < t1 {
            v0 * x / t1
        } else if x <= t2 {
            v0
        } else {
            v0 * (1.0 - x) / (1.0 - t2)
        }
    };
    // The speed is piecewise linear: the trapezoid rule on a grid containing
    // its knots is exact.
    let mut pts = vec![0.0, t];
    for k in [t1, t2] {
        if k < t {
            pts.push(k);
        }
    }
    pts.sort_by(f64::total_cmp);
    pts.windows(2)
        .map(|w| (w[1] - w[0]) * (speed(w[0]) + speed(w[1])) / 2.0)
        .sum()
}

#[test]
fn sine_ramps_and_parabolic_match_closed_forms() {
    for &(a, b) in &[
        (0.2, 0.8),
        (0.0, 0.5),
        (0.5, 1.0),
        (0.3, 0.3),
        (0.0, 1.0),
        (0.1, 0.95),
    ] {
        let s = build(&format!("sine-ramps:{a},{b}"));
        let p = build(&format!("parabolic:{a},{b}"));
        assert_eq!(s.is_constant(), a == 0.0 && b == 1.0);
        assert_eq!(p.is_constant(), a == 0.0 && b == 1.0);
        for t in grid(1000) {
            assert!(
                (s.distance(t) - parent_sine(a, b, t)).abs() < CLOSED_FORM_TOL_DISTANCE,
                "sine {a},{b} at {t}"
            );
            let want = parabolic_reference(a, b, t);
            assert!(
                (p.distance(t) - want).abs() < CLOSED_FORM_TOL_DISTANCE,
                "parabolic {a},{b} at {t}"
            );
        }
        for e in [&s, &p] {
            assert_eq!(e.distance(0.0), 0.0);
            assert!((e.distance(1.0) - 1.0).abs() < 1e-15);
            assert!(e.speed(0.0) <= 1e-15 || a == 0.0);
        }
    }
}

/// Every named form and a few parametric ones, all built with backtracking
/// allowed so the back/elastic/bounce sets are covered too.
fn all_eases() -> Vec<Ease> {
    let mut specs: Vec<String> = ease::EaseSpec::catalogue()
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| !n.contains([':', '(', '@']) && n != "smooth-keys")
        .collect();
    specs.extend(
        [
            "sine-ramps:0.2,0.7",
            "parabolic:0.3,0.6",
            "cubic-bezier(0.1,0.7,0.9,0.2)",
            "keys:0.25=0.1,0.5=0.6/0.5,0.8=0.9",
            "velocity:0=0,0.3=2,0.6=1,1=0",
        ]
        .map(String::from),
    );
    specs.iter().map(|s| build(s)).collect()
}

#[test]
fn every_ease_starts_at_0_ends_at_1_and_is_continuous_there() {
    for e in all_eases() {
        let name = e.name();
        assert_eq!(e.distance(0.0), 0.0, "{name}");
        assert!(
            (e.distance(1.0) - 1.0).abs() <= 1e-15,
            "{name}: {}",
            e.distance(1.0)
        );
        // Continuity at the ends: within 1e-9 of time, within 1e-4 of
        // distance (circ has a square-root end: 1 - E(1 - 1e-9) = 4.5e-5).
        assert!(e.distance(1e-9).abs() < 1e-4, "{name}");
        assert!((e.distance(1.0 - 1e-9) - 1.0).abs() < 1e-4, "{name}");
        // Clamping outside [0, 1].
        assert_eq!(e.distance(-3.0), e.distance(0.0));
        assert_eq!(e.distance(7.0), e.distance(1.0));
    }
}

#[test]
fn speed_agrees_with_central_differences() {
    let d1 = 2.75;
    let bounce_knots: Vec<f64> = [1.0, 2.0, 2.5].iter().map(|k| k / d1).collect();
    for e in all_eases() {
        let name = e.name();
        // The bezier solve is accurate to 1e-9 in time: use a wider step.
        let css = ["ease", "ease-in", "ease-out", "ease-in-out"].contains(&name.as_str());
        let (h, tol) = if css || name.contains("bezier") {
            (1e-4, 1e-4)
        } else {
            (1e-6, 1e-6)
        };
        for i in 0..197 {
            let t = (i as f64 + 0.5) / 197.0;
            // Kinks of the speed (in-out joins, ramp and key knots): central
            // differences are only first-order accurate across them.
            if [0.5, 0.2, 0.7, 0.3, 0.6, 0.25, 0.8]
                .iter()
                .any(|&k| (t - k).abs() < 1e-3)
            {
                continue;
            }
            if name.contains("bounce") {
                // Kinks of the bounce parabolas (in every mapped position).
                let near = bounce_knots.iter().any(|&k| {
                    [
                        k,
                        1.0 - k,
                        k / 2.0,
                        0.5 + k / 2.0,
                        0.5 - k / 2.0,
                        1.0 - k / 2.0,
                    ]
                    .iter()
                    .any(|&p| (t - p).abs() < 1e-4)
                });
                if near {
                    continue;
                }
            }
            let fd = (e.distance(t + h) - e.distance(t - h)) / (2.0 * h);
            let v = e.speed(t);
            assert!(
                (fd - v).abs() <= tol * (1.0 + v.abs()),
                "{name} at {t}: speed {v}, differences {fd}"
            );
        }
    }
}

#[test]
fn ease_is_send_sync_and_clone() {
    fn check<T: Send + Sync + Clone + 'static>() {}
    check::<Ease>();
    check::<ease::EaseSpec>();
}

/// Pairs 0 ≤ a ≤ b ≤ 1.
fn ordered_pair() -> impl proptest::strategy::Strategy<Value = (f64, f64)> {
    use proptest::prelude::*;
    (0.0..=1.0f64, 0.0..=1.0f64).prop_map(|(a, b)| if a <= b { (a, b) } else { (b, a) })
}

proptest::proptest! {
    #[test]
    fn ramps_are_monotone_continuous_and_cover_distance_one((a, b) in ordered_pair()) {
        for form in ["sine-ramps", "parabolic"] {
            let spec = format!("{form}:{a},{b}");
            let e = ease::EaseSpec::parse(&spec).unwrap().build(None, false).unwrap();
            proptest::prop_assert!((e.distance(1.0) - 1.0).abs() < 1e-14, "{}", spec);
            let mut prev = 0.0;
            for t in grid(2000) {
                let s = e.distance(t);
                proptest::prop_assert!(s >= prev - 1e-15 && e.speed(t) >= -1e-15, "{} at {}", spec, t);
                prev = s;
            }
            // Distance and speed are continuous across both knots.
            // The window of 2e-10 lets a continuous speed change by up to
            // 2e-10 × |acceleration|, which is large when a ramp lasts only
            // microseconds; the acceleration on each side is measured one
            // window further out, so a true jump is not mistaken for it.
            for k in [a, b] {
                let h = 1e-10;
                let (lo, hi) = ((k - h).max(0.0), (k + h).min(1.0));
                proptest::prop_assert!((e.distance(hi) - e.distance(lo)).abs() < 1e-8);
                let accel_lo = (e.speed(lo) - e.speed((lo - h).max(0.0))).abs() / h;
                let accel_hi = (e.speed((hi + h).min(1.0)) - e.speed(hi)).abs() / h;
                let allowed = 1e-6 * (1.0 + e.speed(lo)) + 3.0 * h * accel_lo.max(accel_hi);
                proptest::prop_assert!((e.speed(hi) - e.speed(lo)).abs() < allowed, "{} speed jumps at {}", spec, k);
            }
        }
    }
}
