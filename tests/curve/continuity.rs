//! Continuity at the knots, checked numerically for each family exactly as
//! its docs state it: what must be continuous is (to rounding), and the next
//! order up is shown to jump on these keys, so no family claims less or more
//! than it has.

use crate::common::curve as curve_common;

use curve_common::*;
use glam::DVec3;
use gltf_pace::curve::{CubicPath, Keys, SplineKind, Tcb};

/// Relative rounding tolerance for a continuous quantity (dimensionless;
/// times the quantity's own magnitude plus the key scale).
const SMOOTH_REL: f64 = 1e-9;
/// A jump counts as real above this fraction of the quantity (dimensionless).
const JUMP_REL: f64 = 1e-4;
/// Direction continuity (G1) tolerance, in radians.
const ANGLE_RAD: f64 = 1e-9;

fn interior_knots(path: &CubicPath) -> std::ops::Range<usize> {
    1..path.segments().len()
}

fn assert_c0(path: &CubicPath, what: &str, s: f64) {
    for i in interior_knots(path) {
        let j = jumps(path, i);
        assert!(
            j.position <= 1e-12 * s,
            "{what}: position jump {} at knot {i}",
            j.position
        );
    }
}

fn assert_c1(path: &CubicPath, what: &str, s: f64) {
    assert_c0(path, what, s);
    for i in interior_knots(path) {
        let j = jumps(path, i);
        let tol = SMOOTH_REL * (j.speed + s);
        assert!(
            j.velocity <= tol,
            "{what}: velocity jump {} at knot {i}",
            j.velocity
        );
    }
}

fn assert_c2(path: &CubicPath, what: &str, s: f64) {
    assert_c1(path, what, s);
    for i in interior_knots(path) {
        let j = jumps(path, i);
        let tol = SMOOTH_REL * (j.accel + s);
        assert!(
            j.acceleration <= tol,
            "{what}: acceleration jump {} at knot {i}",
            j.acceleration
        );
    }
}

fn assert_g1(path: &CubicPath, what: &str, s: f64) {
    assert_c0(path, what, s);
    for i in interior_knots(path) {
        let j = jumps(path, i);
        assert!(
            j.angle <= ANGLE_RAD,
            "{what}: direction turns {} rad at knot {i}",
            j.angle
        );
    }
}

/// The largest relative jump of velocity (order 1) or acceleration (order
/// 2) over the interior knots.
fn max_jump(path: &CubicPath, order: u8) -> f64 {
    interior_knots(path)
        .map(|i| {
            let j = jumps(path, i);
            match order {
                1 => j.velocity / j.speed,
                _ => j.acceleration / j.accel,
            }
        })
        .fold(0.0, f64::max)
}

#[test]
fn each_family_has_its_documented_continuity() {
    let (times, points) = uneven_keys();
    let s = scale(&points);
    let fitk = |k: &SplineKind| fit_points(&times, &points, k);
    let tcb = |t: f64, c: f64, b: f64| {
        SplineKind::Tcb(Tcb {
            tension: t,
            continuity: c,
            bias: b,
        })
    };

    // C0 only
    for kind in [
        SplineKind::Linear,
        SplineKind::FourPoint,
        tcb(0.2, -0.4, 0.5),
        tcb(0.0, 0.6, 0.0),
    ] {
        let path = fitk(&kind);
        assert_c0(&path, kind.name(), s);
        assert!(
            max_jump(&path, 1) > JUMP_REL,
            "{} is smoother than documented",
            kind.name()
        );
    }
    // C1 in time, not C2
    for kind in [
        SplineKind::Hermite,
        SplineKind::CatmullRom,
        SplineKind::Cardinal { tension: 0.4 },
        SplineKind::Cardinal { tension: -0.6 },
        tcb(0.3, 0.0, -0.7),
        tcb(-0.5, 0.0, 0.9),
        SplineKind::BlendedParabolas,
    ] {
        let path = fitk(&kind);
        assert_c1(&path, kind.name(), s);
        assert!(
            max_jump(&path, 2) > JUMP_REL,
            "{} is smoother than documented",
            kind.name()
        );
    }
    // G1 in time, not C1 (the speed jumps where chord and time spacing differ)
    for kind in [
        SplineKind::Centripetal,
        SplineKind::Chordal,
        SplineKind::Bezier,
    ] {
        let path = fitk(&kind);
        assert_g1(&path, kind.name(), s);
        assert!(
            max_jump(&path, 1) > JUMP_REL,
            "{} is smoother than documented",
            kind.name()
        );
    }
    // C2 in time
    assert_c2(&fitk(&SplineKind::Natural), "natural", s);
}

/// Centripetal and chordal are C1 in their chord parameter: dP/du divided
/// by the segment's knot spacing `|p_{i+1} − p_i|^α` is continuous.
#[test]
fn barry_goldman_is_c1_in_its_chord_parameter() {
    let (times, points) = uneven_keys();
    for (kind, alpha) in [(SplineKind::Centripetal, 0.5), (SplineKind::Chordal, 1.0)] {
        let path = fit_points(&times, &points, &kind);
        let d: Vec<f64> = points
            .windows(2)
            .map(|w| (w[1] - w[0]).length().powf(alpha))
            .collect();
        for i in interior_knots(&path) {
            let a = path.segments()[i - 1].deriv(1.0) / d[i - 1];
            let b = path.segments()[i].deriv(0.0) / d[i];
            assert!(
                (a - b).length() <= SMOOTH_REL * a.length(),
                "{} knot {i}",
                kind.name()
            );
        }
    }
}

fn curvature(v: DVec3, a: DVec3) -> f64 {
    v.cross(a).length() / v.length().powi(3)
}

#[test]
fn bspline_is_c2_in_its_parameter_and_g2_in_time() {
    let (times, points) = uneven_keys();
    let s = scale(&points);
    let path = fit_points(&times, &points, &SplineKind::BSpline);
    assert_g1(&path, "bspline", s);
    for i in interior_knots(&path) {
        let j = jumps(&path, i);
        let (a, b) = (&path.segments()[i - 1], &path.segments()[i]);
        assert!(
            j.u_velocity <= 1e-12 * s && j.u_acceleration <= 1e-12 * s,
            "knot {i}"
        );
        let (ka, kb) = (
            curvature(a.deriv(1.0), a.deriv2(1.0)),
            curvature(b.deriv(0.0), b.deriv2(0.0)),
        );
        assert!(
            (ka - kb).abs() <= SMOOTH_REL * ka,
            "curvature {ka} vs {kb} at knot {i}"
        );
    }
    assert!(
        max_jump(&path, 1) > JUMP_REL,
        "uneven keys: the speed in time jumps"
    );
    // evenly spaced keys: C2 in time
    let even: Vec<f64> = (0..points.len()).map(|i| 0.3 * i as f64).collect();
    assert_c2(
        &fit_points(&even, &points, &SplineKind::BSpline),
        "bspline, even keys",
        s,
    );
}

#[test]
fn given_hermite_tangents_decide_c1_or_c0() {
    let (times, points) = uneven_keys();
    let s = scale(&points);
    let n = points.len();
    let outs: Vec<DVec3> = (0..n)
        .map(|i| DVec3::new(1.0, -0.5 * i as f64, 0.25))
        .collect();
    let keys = |ins: &[DVec3]| {
        CubicPath::fit(
            &Keys {
                times: &times,
                points: &points,
                tangents: Some((ins, &outs)),
            },
            &SplineKind::Hermite,
        )
        .unwrap()
    };
    assert_c1(&keys(&outs), "hermite, in = out", s);
    let ins: Vec<DVec3> = outs.iter().map(|&v| v + DVec3::X).collect();
    let broken = keys(&ins);
    assert_c0(&broken, "hermite, in ≠ out", s);
    for i in interior_knots(&broken) {
        // the velocity jump is exactly the tangent difference (1 unit/s)
        assert!((jumps(&broken, i).velocity - 1.0).abs() < 1e-12, "knot {i}");
    }
}
