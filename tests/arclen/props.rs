//! Property tests of the arc-length map: s(t) never decreases, t(s) never
//! decreases, both stay in range, and s(t(s)) = s, for random cubic paths,
//! every method and a spread of accuracies.

use glam::DVec3;
use gltf_pace::arclen::{Accuracy, ArcLengthMap, ArcLengthOptions, InverseMethod, Method};
use gltf_pace::curve::{CubicPath, CubicSegment, Curve};
use proptest::prelude::*;

fn vec3() -> impl Strategy<Value = DVec3> {
    (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn segment() -> impl Strategy<Value = CubicSegment> {
    // sometimes straight, sometimes quadratic, mostly general
    (vec3(), vec3(), vec3(), vec3(), 0u8..6).prop_map(|(a, b, c, d, kind)| match kind {
        0 => CubicSegment::line(a, b),
        1 => CubicSegment::new(a, b, c, DVec3::ZERO),
        2 => CubicSegment::constant(a),
        _ => CubicSegment::new(a, b, c, d),
    })
}

fn path() -> impl Strategy<Value = CubicPath> {
    prop::collection::vec((segment(), 0.01f64..2.0), 1..5).prop_map(|parts| {
        let mut knots = vec![-0.5];
        for (_, dt) in &parts {
            knots.push(knots.last().unwrap() + dt);
        }
        CubicPath::new(knots, parts.into_iter().map(|(s, _)| s).collect()).unwrap()
    })
}

fn options() -> impl Strategy<Value = ArcLengthOptions> {
    (
        0usize..7,
        prop::sample::select(vec![1e-3, 1e-6, 1e-10]),
        any::<bool>(),
    )
        .prop_map(|(m, acc, newton)| {
            ArcLengthOptions::default()
                .with_method(Method::ALL[m])
                .with_accuracy(Accuracy::new(acc).unwrap())
                .with_inverse(if newton {
                    InverseMethod::Newton
                } else {
                    InverseMethod::Table
                })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn length_never_decreases(path in path(), opts in options()) {
        let map = ArcLengthMap::new(&path, &opts);
        let (t0, t1) = path.domain();
        let mut last = map.length_at(t0 - 1.0);
        prop_assert_eq!(last, 0.0);
        for k in 0..=400 {
            let t = t0 + (t1 - t0) * k as f64 / 400.0;
            let s = map.length_at(t);
            prop_assert!(s >= last, "s({}) = {} < {}", t, s, last);
            prop_assert!(s <= map.total());
            last = s;
        }
        prop_assert_eq!(map.length_at(t1 + 1.0), map.total());
    }

    #[test]
    fn inverse_never_decreases_and_round_trips(path in path(), opts in options(), fracs in prop::collection::vec(0.0f64..=1.0, 50)) {
        let map = ArcLengthMap::new(&path, &opts);
        let (t0, t1) = path.domain();
        let mut fracs = fracs;
        fracs.sort_by(f64::total_cmp);
        let mut last = t0;
        for f in fracs {
            let s = f * map.total();
            let t = map.time_at(s);
            prop_assert!(t >= last && t <= t1, "t({}) = {}", s, t);
            last = t;
            if opts.inverse == InverseMethod::Newton || opts.method.is_table() {
                let (i, u) = map.param_at(s);
                let back = map.length_at_param(i, u);
                // (plus a few ulps of the total: a distance near the start
                // of a segment carries the rounding of the sums before it
                // and of the integrand, whatever its size)
                let ulps = 64.0 * f64::EPSILON * map.total();
                prop_assert!((back - s).abs() <= 1e-12 * s + ulps, "s(u({})) = {}", s, back);
                // rounding u to seconds moves s by about |v| ulp(t)
                let rounding = 8.0 * f64::EPSILON * (t.abs() + t1 - t0) * path.velocity(t).length();
                let back = map.length_at(t);
                prop_assert!((back - s).abs() <= 1e-12 * s + ulps + rounding, "s(t({})) = {}", s, back);
            }
        }
    }
}
