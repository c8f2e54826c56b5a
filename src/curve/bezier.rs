//! Interpolating piecewise cubic Bézier; see
//! [`SplineKind::Bezier`](super::SplineKind::Bezier).
//!
//! Segment `i` has Bernstein control points `b₀ = p_i`, `b₃ = p_{i+1}` and
//! inner points from the neighbours (FMILL tangents with chord-length
//! spacing; Farin, "Curves and Surfaces for CAGD", 5th ed.):
//!
//! ```text
//! b₁ = p_i     + L_i / (3 (L_{i−1} + L_i))     · (p_{i+1} − p_{i−1})
//! b₂ = p_{i+1} − L_i / (3 (L_i + L_{i+1}))     · (p_{i+2} − p_i)
//! ```
//!
//! with chord lengths `L_i = |p_{i+1} − p_i|`. The arms at a key are collinear
//! (direction `p_{i+1} − p_{i−1}`) and proportional to the adjacent chords,
//! so the path is G1. Mirrored phantom keys at the ends make the end arm a
//! third of the end chord: `b₁ = p₀ + (p₁ − p₀)/3`.

use super::CubicSegment;
use glam::DVec3;

/// Bézier segments through a stretch of keys (no holds, so every `L_i > 0`).
pub(super) fn segments(points: &[DVec3]) -> Vec<CubicSegment> {
    let n = points.len();
    let l: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    (0..n - 1)
        .map(|i| {
            let (p0, p1) = (points[i], points[i + 1]);
            let b1 = if i == 0 {
                p0 + (p1 - p0) / 3.0
            } else {
                p0 + (p1 - points[i - 1]) * (l[i] / (3.0 * (l[i - 1] + l[i])))
            };
            let b2 = if i + 2 == n {
                p1 - (p1 - p0) / 3.0
            } else {
                p1 - (points[i + 2] - p0) * (l[i] / (3.0 * (l[i] + l[i + 1])))
            };
            CubicSegment::bezier(p0, b1, b2, p1)
        })
        .collect()
}
