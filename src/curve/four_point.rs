//! Four-point interpolation; see
//! [`SplineKind::FourPoint`](super::SplineKind::FourPoint).
//!
//! Segment `i` is the cubic through keys `w … w+3` at their times, with
//! `w = clamp(i − 1, 0, n − 4)`: the middle piece of the cubic through
//! `i−1 … i+2` in the interior, the nearest four keys at the ends, and the
//! parabola through all three keys of a three-key stretch. The cubic is
//! found by Newton's divided differences in the segment's local parameter
//! `s = (t − t_i)/h_i` (nodes of the window at `(t_j − t_i)/h_i`), with keys
//! `i` and `i+1` as the first two nodes so that the segment starts exactly
//! at `p_i` (Burden & Faires, "Numerical Analysis", ch. 3, divided differences).

use super::{poly, CubicSegment};
use glam::DVec3;

/// Four-point cubics through a stretch of at least three keys.
pub(super) fn segments(times: &[f64], points: &[DVec3]) -> Vec<CubicSegment> {
    let n = points.len();
    let width = n.min(4);
    (0..n - 1)
        .map(|i| {
            let w = i.saturating_sub(1).min(n - width);
            let h = times[i + 1] - times[i];
            let order = [i, i + 1]
                .into_iter()
                .chain((w..w + width).filter(|&j| j != i && j != i + 1));
            let mut nodes = [0.0; 4];
            let mut values = [DVec3::ZERO; 4];
            for (k, j) in order.enumerate() {
                nodes[k] = (times[j] - times[i]) / h;
                values[k] = points[j];
            }
            let [c0, c1, c2, c3] = poly::interpolate(&nodes[..width], &values[..width]);
            CubicSegment::new(c0, c1, c2, c3)
        })
        .collect()
}
