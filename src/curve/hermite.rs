//! Cubic Hermite segments from per-second velocities; see
//! [`SplineKind::Hermite`](super::SplineKind::Hermite).
//!
//! Segment `i` with duration `h_i = t_{i+1} − t_i` is the Hermite cubic with
//! end derivatives `m₀ = h_i · v_i⁺` and `m₁ = h_i · v_{i+1}⁻` (per-second
//! velocities scaled by the segment's duration: glTF 2.0 Appendix C,
//! "Cubic Spline"). Every tangent-based family (Catmull–Rom, cardinal, TCB,
//! natural) builds its segments through [`from_velocities`].

use super::CubicSegment;
use glam::DVec3;

/// Segments from per-second velocities: `outs[i]` leaves key `i`, `ins[i]`
/// arrives at key `i`. All slices have one entry per key.
pub(super) fn from_velocities(
    times: &[f64],
    points: &[DVec3],
    ins: &[DVec3],
    outs: &[DVec3],
) -> Vec<CubicSegment> {
    (0..points.len() - 1)
        .map(|i| {
            let h = times[i + 1] - times[i];
            CubicSegment::hermite(points[i], outs[i] * h, points[i + 1], ins[i + 1] * h)
        })
        .collect()
}

/// The curve a player plays for CUBICSPLINE keys with the given per-second
/// in- and out-tangents (no stretch splitting: the keys' own tangents decide
/// whether a segment between equal keys moves).
pub(super) fn given(
    times: &[f64],
    points: &[DVec3],
    ins: &[DVec3],
    outs: &[DVec3],
) -> Vec<CubicSegment> {
    from_velocities(times, points, ins, outs)
}
