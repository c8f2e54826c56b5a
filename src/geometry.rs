//! Geometry the stages share: distances to segments, and the one-sided
//! direction of motion of a path at a time.

use crate::curve::{CubicPath, CubicSegment};
use glam::DVec3;

/// A point inside a segment whose speed |P′| is below this fraction of the
/// segment's largest speed counts as a stop where the path may reverse
/// (dimensionless).
pub(crate) const CUSP_REL_SPEED: f64 = 1e-6;

/// Distance from `q` to the straight segment from `a` to `b` (scene
/// units): to the nearest point, the projection clamped to the segment.
pub(crate) fn distance_to_segment(q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let u = if l2 > 0.0 {
        ((q - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * u - q).length()
}

/// Which side of a knot a one-sided direction is taken from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// Arriving: the segment that ends at the knot.
    Before,
    /// Leaving: the segment that starts at the knot.
    After,
}

/// The unit direction of motion of `path` at time `t`, from one side.
///
/// Uses the first non-vanishing derivative of the segment on that side
/// (a point where |P′| is below `CUSP_REL_SPEED` of the segment's speed
/// moves along ±P″, or P‴, to leading order: Taylor expansion), with the
/// sign of the step for the arriving side. Zero for a path that does not
/// move on that side.
pub(crate) fn one_sided_direction(path: &CubicPath, t: f64, side: Side) -> DVec3 {
    let (mut i, mut u) = path.locate(t);
    let n = path.segments().len();
    // a time within KNOT_SNAP of a knot is that knot (key times pass through f32)
    if side == Side::Before && u <= KNOT_SNAP && i > 0 {
        (i, u) = (i - 1, 1.0);
    }
    if side == Side::After && u >= 1.0 - KNOT_SNAP && i + 1 < n {
        (i, u) = (i + 1, 0.0);
    }
    segment_direction(&path.segments()[i], u, side)
}

/// [`one_sided_direction`] at local parameter `u` of one segment.
pub(crate) fn segment_direction(seg: &CubicSegment, u: f64, side: Side) -> DVec3 {
    // |c1| + 2|c2| + 3|c3| bounds |P′| on [0, 1]
    let [_, c1, c2, c3] = seg.coeffs;
    let scale = c1.length() + 2.0 * c2.length() + 3.0 * c3.length();
    let stopped = CUSP_REL_SPEED * scale;
    let sign = if side == Side::Before { -1.0 } else { 1.0 };
    let d1 = seg.deriv(u);
    if d1.length() > stopped {
        return d1.normalize();
    }
    let d2 = seg.deriv2(u);
    if d2.length() > stopped {
        return (sign * d2).normalize();
    }
    seg.deriv3().normalize_or_zero()
}

/// Local parameter distance from a knot within which a time counts as the
/// knot itself in [`one_sided_direction`] (dimensionless, per segment).
pub(crate) const KNOT_SNAP: f64 = 1e-6;
