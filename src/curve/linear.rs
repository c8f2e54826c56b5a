//! The polyline a glTF player plays for LINEAR keys; see
//! [`SplineKind::Linear`](super::SplineKind::Linear).
//!
//! Segment `i` is `P(u) = p_i + u (p_{i+1} − p_i)` (glTF 2.0 Appendix C).

use super::CubicSegment;
use glam::DVec3;

/// One straight segment per key interval.
pub(super) fn segments(points: &[DVec3]) -> Vec<CubicSegment> {
    points
        .windows(2)
        .map(|w| CubicSegment::line(w[0], w[1]))
        .collect()
}
