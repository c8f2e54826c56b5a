//! Uniform cubic B-spline with the keys as control points; see
//! [`SplineKind::BSpline`](super::SplineKind::BSpline).
//!
//! Controls are the keys with a mirrored phantom at each end,
//! `E = [2p₀ − p₁, p₀, …, p_{n−1}, 2p_{n−1} − p_{n−2}]`; segment `i` uses
//! `E[i … i+3]` (keys `i−1 … i+2`) and is mapped onto `[t_i, t_{i+1}]`. In
//! power form (de Boor 1978; Rogers & Adams ch. 5), with controls
//! `B₀ … B₃`:
//!
//! ```text
//! c0 = (B₀ + 4B₁ + B₂)/6     c1 = (B₂ − B₀)/2
//! c2 = (B₀ − 2B₁ + B₂)/2     c3 = (−B₀ + 3B₁ − 3B₂ + B₃)/6
//! ```
//!
//! The phantoms make `c0 = p₀` on the first segment and the end `p_{n−1}` on
//! the last. Folding a phantom's weight into the real keys keeps every
//! weight non-negative (e.g. on the first segment key 1 gets
//! `b₂ − b₀ = (6u − 2u³)/6 ≥ 0`), so each point is a convex combination of
//! the keys.

use super::CubicSegment;
use glam::DVec3;

/// B-spline segments for a stretch of at least three keys.
pub(super) fn segments(points: &[DVec3]) -> Vec<CubicSegment> {
    let n = points.len();
    let mut e = Vec::with_capacity(n + 2);
    e.push(2.0 * points[0] - points[1]);
    e.extend_from_slice(points);
    e.push(2.0 * points[n - 1] - points[n - 2]);
    e.windows(4)
        .map(|b| {
            CubicSegment::new(
                (b[0] + 4.0 * b[1] + b[2]) / 6.0,
                (b[2] - b[0]) / 2.0,
                (b[0] - 2.0 * b[1] + b[2]) / 2.0,
                (3.0 * (b[1] - b[2]) + b[3] - b[0]) / 6.0,
            )
        })
        .collect()
}
