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

/// The Bézier control points of `seg` over its local parameters
/// `[u0, u1]` (exact for a cubic: ends and end derivatives times a third
/// of the span).
pub(crate) fn bezier_piece(seg: &CubicSegment, u0: f64, u1: f64) -> [DVec3; 4] {
    let h = (u1 - u0) / 3.0;
    let (b0, b3) = (seg.eval(u0), seg.eval(u1));
    [b0, b0 + seg.deriv(u0) * h, b3 - seg.deriv(u1) * h, b3]
}

/// Most halvings of one piece of an arc by [`arc_to_chord`] (2⁻²⁰ of a
/// segment: below what f64 parameters resolve usefully).
const ARC_CHORD_DEPTH: u32 = 20;

/// Bounds on the largest distance from the arc of `path` between path
/// times `ta < tb` to the straight segment `chord` (scene units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArcChord {
    /// No point of the arc is farther than this.
    pub upper: f64,
    /// Some point of the arc is this far.
    pub lower: f64,
}

/// [`ArcChord`] of the arc of `path` over `(ta, tb)` and `chord`.
///
/// Each piece of the arc (a segment's part) lies in the convex hull of its
/// Bézier control points and the distance to a segment is convex, so the
/// farthest control point bounds the piece from above; the curve's own
/// points at the piece's ends and middle bound it from below. A piece is
/// halved while its upper bound is above both `limit` and
/// `(1 + rel) ×` the largest lower bound so far, so the result is either
/// within `rel` of the truth or decided against `limit`: once a lower
/// bound exceeds `limit` it stops (`upper` is then infinite). A `limit`
/// of infinity measures to `rel`.
pub(crate) fn arc_to_chord(
    path: &CubicPath,
    (ta, tb): (f64, f64),
    (a, b): (DVec3, DVec3),
    limit: f64,
    rel: f64,
) -> ArcChord {
    let accept = if limit.is_finite() { limit } else { 0.0 };
    let (ia, ua) = path.locate(ta);
    let (ib, ub) = path.locate(tb);
    let segs = path.segments();
    let dist = |q: DVec3| distance_to_segment(q, a, b);
    let mut stack: Vec<(usize, f64, f64, u32)> = Vec::new();
    for i in ia..=ib.min(segs.len() - 1) {
        let u0 = if i == ia { ua } else { 0.0 };
        let u1 = if i == ib { ub } else { 1.0 };
        if u1 > u0 || (ia == ib && u1 == u0) {
            stack.push((i, u0, u1, 0));
        }
    }
    let (mut upper, mut lower) = (0.0f64, 0.0f64);
    while let Some((i, u0, u1, depth)) = stack.pop() {
        let seg = &segs[i];
        let bz = bezier_piece(seg, u0, u1);
        let hull = bz.iter().map(|&q| dist(q)).fold(0.0, f64::max);
        let inside = dist(bz[0])
            .max(dist(bz[3]))
            .max(dist(seg.eval(0.5 * (u0 + u1))));
        lower = lower.max(inside);
        if lower > limit {
            return ArcChord {
                upper: f64::INFINITY,
                lower,
            };
        }
        if hull <= accept.max(lower * (1.0 + rel)) || depth >= ARC_CHORD_DEPTH || u1 <= u0 {
            upper = upper.max(hull);
        } else {
            let m = 0.5 * (u0 + u1);
            stack.push((i, u0, m, depth + 1));
            stack.push((i, m, u1, depth + 1));
        }
    }
    ArcChord {
        upper: upper.max(lower),
        lower,
    }
}
