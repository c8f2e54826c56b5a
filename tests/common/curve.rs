//! Spline helpers of the curve tests (tests/curve): every family, fits
//! without tangents, uneven keys, and the jumps at a segment joint.
#![allow(dead_code)]

use glam::DVec3;
use gltf_pace::curve::{CubicPath, Keys, SplineKind, Tcb};

/// Every family, with non-trivial parameters where it has them.
pub fn all_kinds() -> Vec<SplineKind> {
    vec![
        SplineKind::Linear,
        SplineKind::Hermite,
        SplineKind::CatmullRom,
        SplineKind::Centripetal,
        SplineKind::Chordal,
        SplineKind::Cardinal { tension: 0.3 },
        SplineKind::Tcb(Tcb {
            tension: 0.2,
            continuity: -0.4,
            bias: 0.5,
        }),
        SplineKind::FourPoint,
        SplineKind::BlendedParabolas,
        SplineKind::Bezier,
        SplineKind::BSpline,
        SplineKind::Natural,
    ]
}

/// Fits without tangents.
pub fn fit_points(times: &[f64], points: &[DVec3], kind: &SplineKind) -> CubicPath {
    CubicPath::fit(
        &Keys {
            times,
            points,
            tangents: None,
        },
        kind,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", kind.name()))
}

/// A wiggly 3-D set of keys at uneven times, no holds.
pub fn uneven_keys() -> (Vec<f64>, Vec<DVec3>) {
    let times = vec![0.0, 0.4, 0.5, 1.3, 1.9, 2.0, 3.1, 3.5];
    let points = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 2.0, 0.5),
        DVec3::new(1.5, 2.2, 0.4),
        DVec3::new(4.0, -1.0, 1.0),
        DVec3::new(5.0, 0.5, -2.0),
        DVec3::new(5.2, 1.0, -2.1),
        DVec3::new(8.0, 3.0, 0.0),
        DVec3::new(9.0, 2.0, 1.0),
    ];
    (times, points)
}

/// Scale of a key set: its largest absolute coordinate (at least 1).
pub fn scale(points: &[DVec3]) -> f64 {
    points
        .iter()
        .map(|p| p.abs().max_element())
        .fold(1.0, f64::max)
}

/// Jumps at interior knot `i` between the end of segment `i−1` and the start
/// of segment `i`: (position, velocity per second, acceleration per second²,
/// angle between velocity directions in radians, u-velocity, u-acceleration).
pub struct Jumps {
    pub position: f64,
    pub velocity: f64,
    pub acceleration: f64,
    pub angle: f64,
    pub u_velocity: f64,
    pub u_acceleration: f64,
    /// Speed per second at the knot (end of segment i−1), for scaling.
    pub speed: f64,
    /// Acceleration magnitude at the knot, for scaling.
    pub accel: f64,
}

pub fn jumps(path: &CubicPath, i: usize) -> Jumps {
    let (a, b) = (&path.segments()[i - 1], &path.segments()[i]);
    let (ha, hb) = (path.segment_duration(i - 1), path.segment_duration(i));
    let (va, vb) = (a.deriv(1.0) / ha, b.deriv(0.0) / hb);
    let (aa, ab) = (a.deriv2(1.0) / (ha * ha), b.deriv2(0.0) / (hb * hb));
    Jumps {
        position: (a.eval(1.0) - b.eval(0.0)).length(),
        velocity: (va - vb).length(),
        acceleration: (aa - ab).length(),
        // atan2 form: accurate for tiny angles, unlike acos of the cosine
        angle: va.cross(vb).length().atan2(va.dot(vb)),
        u_velocity: (a.deriv(1.0) - b.deriv(0.0)).length(),
        u_acceleration: (a.deriv2(1.0) - b.deriv2(0.0)).length(),
        speed: va.length(),
        accel: aa.length(),
    }
}
