//! Parabolic blending (Overhauser); see
//! [`SplineKind::BlendedParabolas`](super::SplineKind::BlendedParabolas).
//!
//! On segment `i`, in the local parameter `s = (t − t_i)/h_i`, let `q` be the
//! parabola through keys `i−1, i, i+1` and `r` the one through `i, i+1, i+2`
//! (nodes at their times). The segment is the linear blend
//!
//! ```text
//! C(s) = (1 − s)·q(s) + s·r(s) = q(s) + s·(r(s) − q(s))
//! ```
//!
//! a cubic; since `q(0) = r(0) = p_i`, `r − q` has no constant term and
//! `C = q₀ + q₁ s + (q₂ + e₁) s² + e₂ s³` with `e = r − q`. The first segment
//! is `r` alone and the last `q` alone (Overhauser 1968; Brewer & Anderson
//! 1977; Rogers & Adams, "Mathematical Elements for Computer Graphics",
//! ch. 5). At key `i` the velocity is the derivative of the parabola through
//! `i−1, i, i+1` from both sides, hence C1 in time.

use super::{poly, CubicSegment};
use glam::DVec3;

/// Blended parabolas through a stretch of at least three keys.
pub(super) fn segments(times: &[f64], points: &[DVec3]) -> Vec<CubicSegment> {
    let n = points.len();
    // parabola through keys i, i+1 and `other`, in segment i's local parameter
    let parabola = |i: usize, other: usize| {
        let h = times[i + 1] - times[i];
        let nodes = [0.0, 1.0, (times[other] - times[i]) / h];
        poly::interpolate(&nodes, &[points[i], points[i + 1], points[other]])
    };
    (0..n - 1)
        .map(|i| {
            let q = (i > 0).then(|| parabola(i, i - 1));
            let r = (i + 2 < n).then(|| parabola(i, i + 2));
            let c = match (q, r) {
                (Some(q), Some(r)) => {
                    let e = [r[1] - q[1], r[2] - q[2]];
                    [q[0], q[1], q[2] + e[0], e[1]]
                }
                (Some(only), None) | (None, Some(only)) => only,
                // not reached: stretches given here have at least three keys
                (None, None) => CubicSegment::line(points[i], points[i + 1]).coeffs,
            };
            CubicSegment::new(c[0], c[1], c[2], c[3])
        })
        .collect()
}
