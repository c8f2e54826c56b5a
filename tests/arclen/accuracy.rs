//! Arc-length accuracy: every method, requested accuracies 1e-2 … 1e-10,
//! against closed forms (straight line, parabola y = x², semicubical
//! cusp) and the independent tanh-sinh reference. The measured error must
//! stay inside the bound the method reports.

use crate::reference;

use glam::DVec3;
use gltf_pace::arclen::{Accuracy, ArcLengthMap, ArcLengthOptions, Method};
use gltf_pace::curve::{CubicPath, CubicSegment};
use reference::Rng;
use reference::{parabola_length, reference_length};

/// Round-off allowance on top of a reported bound, relative to the length
/// (dimensionless): a few hundred ulp of accumulated summation error.
const ROUNDOFF_REL: f64 = 1e-13;

const ACCURACIES: [f64; 5] = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10];

fn path(segs: Vec<CubicSegment>) -> CubicPath {
    let knots = (0..=segs.len()).map(|i| i as f64 * 0.5).collect();
    CubicPath::new(knots, segs).unwrap()
}

fn opts(method: Method, acc: f64, closed_forms: bool) -> ArcLengthOptions {
    ArcLengthOptions::default()
        .with_method(method)
        .with_accuracy(Accuracy::new(acc).unwrap())
        .with_closed_forms(closed_forms)
}

/// Test segments with their exact or reference lengths.
fn cases() -> Vec<(&'static str, CubicSegment, f64)> {
    let mut out = Vec::new();
    // straight line with non-uniform parametric speed: P = d (u³ + u)
    let d = DVec3::new(1.0, -2.0, 2.0);
    out.push((
        "line u³+u",
        CubicSegment::new(DVec3::ZERO, d, DVec3::ZERO, d),
        2.0 * d.length(),
    ));
    // parabola y = x², x ∈ [0, 2], tilted into 3-D
    let (x, rot) = (
        2.0,
        glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1),
    );
    let par = CubicSegment::new(
        DVec3::ZERO,
        rot * (DVec3::X * x),
        rot * (DVec3::Y * x * x),
        DVec3::ZERO,
    );
    out.push(("parabola", par, parabola_length(x)));
    // a hairpin Bézier and random cubics, against the reference
    let hairpin = CubicSegment::bezier(
        DVec3::ZERO,
        DVec3::new(5.0, 0.0, 0.0),
        DVec3::new(5.0, 1.0, 0.5),
        DVec3::new(0.0, 1.0, 0.0),
    );
    out.push(("hairpin", hairpin, reference_length(&hairpin, 0.0, 1.0)));
    let mut rng = Rng(7);
    for name in ["random 1", "random 2", "random 3", "random 4"] {
        let seg = CubicSegment::new(rng.vec(10.0), rng.vec(3.0), rng.vec(3.0), rng.vec(3.0));
        out.push((name, seg, reference_length(&seg, 0.0, 1.0)));
    }
    out
}

#[test]
fn every_method_stays_inside_its_reported_bound() {
    for (name, seg, want) in cases() {
        for method in Method::ALL {
            for acc in ACCURACIES {
                let map = ArcLengthMap::new(&path(vec![seg]), &opts(method, acc, false));
                let err = (map.total() - want).abs();
                let bound = map.error_bound();
                assert!(
                    err <= bound + ROUNDOFF_REL * want,
                    "{name} {method} acc {acc:e}: error {err:e} > bound {bound:e}"
                );
                // (a segment holds at most 2^16 panels; refinement stops
                // there and the bound reports what was reached)
                let capped = map.table_len() >= (1 << 16) / 2;
                if method != Method::Table && !capped {
                    assert!(
                        bound <= acc * want,
                        "{name} {method} acc {acc:e}: bound {bound:e} over the request"
                    );
                }
            }
        }
    }
}

#[test]
fn fixed_table_converges_like_h_squared() {
    let (_, seg, want) = cases()[2];
    let err = |steps: usize| {
        let o = ArcLengthOptions::default()
            .with_method(Method::Table)
            .with_table_steps(steps);
        (ArcLengthMap::new(&path(vec![seg]), &o).total() - want).abs()
    };
    let ratio = err(40) / err(80);
    assert!((3.5..4.5).contains(&ratio), "error ratio {ratio}");
}

#[test]
fn closed_forms_are_exact_and_free() {
    for (name, seg, want) in cases().into_iter().take(2) {
        let map = ArcLengthMap::new(&path(vec![seg]), &opts(Method::AdaptiveGauss, 1e-6, true));
        if name == "parabola" {
            assert_eq!(map.evaluations(), 0, "{name}");
            assert!(
                (map.total() - want).abs() <= 1e-14 * want,
                "{name}: {}",
                map.total()
            );
        }
        assert!((map.total() - want).abs() <= map.error_bound() + ROUNDOFF_REL * want);
    }
    let line = CubicSegment::line(DVec3::new(1.0, 2.0, 3.0), DVec3::new(4.0, 6.0, 3.0));
    let map = ArcLengthMap::new(&path(vec![line, line]), &ArcLengthOptions::default());
    assert_eq!(map.total(), 10.0);
    assert_eq!(map.evaluations(), 0);
    assert_eq!(map.segment_lengths(), &[5.0, 5.0]);
}

#[test]
fn cusp_segments_measure_to_their_closed_form() {
    // semicubical parabola ((u−c)², (u−c)³): P′ = 0 at u = c; with
    // F(x) = (4 + 9x²)^{3/2} / 27 its length is F(c) + F(1−c) − 2 F(0)
    let semicubical = |c: f64| {
        let seg = CubicSegment::new(
            DVec3::new(c * c, -c * c * c, 0.0),
            DVec3::new(-2.0 * c, 3.0 * c * c, 0.0),
            DVec3::new(1.0, -3.0 * c, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        );
        let f = |x: f64| (4.0 + 9.0 * x * x).powf(1.5) / 27.0;
        (seg, f(c) + f(1.0 - c) - 2.0 * f(0.0))
    };
    // P = d ((u − c)³ + c³): a straight cusp, length |d| (c³ + (1 − c)³)
    let straight = |c: f64| {
        let d = DVec3::new(3.0, 0.0, 4.0);
        let seg = CubicSegment::new(DVec3::ZERO, 3.0 * c * c * d, -3.0 * c * d, d);
        (seg, 5.0 * (c * c * c + (1.0 - c).powi(3)))
    };
    // cusps on a table entry (c = ½) and between entries
    let cases = [
        semicubical(0.5),
        semicubical(0.437),
        straight(0.5),
        straight(0.61),
    ];
    for (seg, want) in cases {
        for method in Method::ALL {
            for acc in [1e-4, 1e-8] {
                let map = ArcLengthMap::new(&path(vec![seg]), &opts(method, acc, true));
                let err = (map.total() - want).abs();
                assert!(
                    err <= map.error_bound() + ROUNDOFF_REL * want,
                    "{method} {acc}: {err:e} > {:e}",
                    map.error_bound()
                );
                if method != Method::Table {
                    assert!(err <= acc * want, "{method} {acc}: {err:e}");
                }
            }
        }
    }
}

#[test]
fn gauss_point_counts_all_converge() {
    let (_, seg, want) = cases()[3];
    for n in [5, 8, 16, 24] {
        let o = ArcLengthOptions::default()
            .with_gauss_points(n)
            .with_accuracy(Accuracy::new(1e-12).unwrap());
        for method in [Method::Gauss, Method::AdaptiveGauss] {
            let map = ArcLengthMap::new(&path(vec![seg]), &o.with_method(method));
            assert!(
                (map.total() - want).abs() <= 1e-12 * want,
                "{n} points, {method}"
            );
        }
    }
}

#[test]
fn cusps_are_listed_for_numeric_and_closed_form_segments() {
    let c = 0.437;
    let semicubical = CubicSegment::new(
        DVec3::new(c * c, -c * c * c, 0.0),
        DVec3::new(-2.0 * c, 3.0 * c * c, 0.0),
        DVec3::new(1.0, -3.0 * c, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    );
    let smooth = CubicSegment::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z);
    // P′ = 2u − 1 along x: turns back at u = ½ (a closed-form quadratic)
    let turn = CubicSegment::new(DVec3::ZERO, -DVec3::X, DVec3::X, DVec3::ZERO);
    for method in Method::ALL {
        for closed_forms in [true, false] {
            let map = ArcLengthMap::new(
                &path(vec![semicubical, smooth, turn]),
                &opts(method, 1e-6, closed_forms),
            );
            let cusps = map.cusps();
            assert_eq!(cusps.len(), 2, "{method}: {cusps:?}");
            assert!(
                cusps[0].0 == 0 && (cusps[0].1 - c).abs() < 1e-12,
                "{cusps:?}"
            );
            assert!(
                cusps[1].0 == 2 && (cusps[1].1 - 0.5).abs() < 1e-12,
                "{cusps:?}"
            );
        }
    }
}
