//! Where the first march adds an apex: a sharp turn between two chords,
//! or a loop inside one segment that a chord between two fixed keys would
//! skip.

use crate::curve::{CubicPath, Curve};
use crate::geometry::distance_to_segment;
use crate::numeric::f32::f32_ulp;
use crate::numeric::golden::golden_min;
use crate::retime::TimeWarp;
use glam::DVec3;

/// Two consecutive chords turning by more than this angle mark a sharp
/// turn (radians; 0.5 rad ≈ 29°).
#[cfg(test)]
const SHARP_TURN_RAD: f64 = 0.5;

/// cos(0.5 rad, `SHARP_TURN_RAD`): two chords turn by more than that when
/// their dot product is below this times their lengths' product (the
/// literal: `cos` is not a const fn; tested).
const COS_SHARP_TURN: f64 = 0.877_582_561_890_372_8;

/// Golden-section steps for an apex: they shrink the search interval (two
/// key intervals) by 0.618⁴⁰ ≈ 4e-9 of it; near the extremum is enough.
const APEX_ITERATIONS: usize = 40;

/// A chord between two fixed keys whose stretch of path, inside one
/// segment, is more than this many times longer than the chord skips a
/// loop and gets an apex (dimensionless).
const LOOP_ARC_RATIO: f64 = 4.0;

/// A loop shorter than this many mean frames' distance gets no apex
/// (dimensionless): it costs less than the f32 rounding of the short
/// intervals an apex brings.
const LOOP_MIN_FRAMES: f64 = 0.5;

/// The share of a loop's arc the shorter chord to its apex is taken to
/// have, for the f32 guard (dimensionless: each about half the loop, a
/// quarter where it is lopsided).
const LOOP_CHORD_SHARE: f64 = 0.25;

/// The apex of a sharp turn at key `b` between keys `a` and `c` (points
/// and path times): when the chords `a → b` and `b → c` turn by more than
/// 0.5 rad (`SHARP_TURN_RAD`), the path time of the largest curvature
/// strictly between `a` and `c`.
pub(super) fn sharp_turn(
    path: &CubicPath,
    (pa, ta): (DVec3, f64),
    (pb, _): (DVec3, f64),
    (pc, tc): (DVec3, f64),
) -> Option<f64> {
    let (u, v) = (pb - pa, pc - pb);
    if u == DVec3::ZERO
        || v == DVec3::ZERO
        || u.dot(v) >= COS_SHARP_TURN * (u.length() * v.length())
        || tc <= ta
    {
        return None;
    }
    let apex = golden_min(|t| -path.curvature(t), ta, tc, APEX_ITERATIONS);
    (apex > ta && apex < tc).then_some(apex)
}

/// The apex of a loop or hairpin inside one segment of the curve between
/// the fixed keys `a` and `b` (points and path times) that a chord from
/// `a` to `b` would skip: when the arc between them is more than
/// [`LOOP_ARC_RATIO`] times their chord and at least [`LOOP_MIN_FRAMES`]
/// of `frame` (the distance of a mean frame, scene units), and the f32
/// rounding of the apex's chords stays within `guard` (the loop speed guard of the targets), the
/// path time strictly between them farthest from the chord
/// (golden-section search).
pub(super) fn loop_apex(
    path: &CubicPath,
    warp: &TimeWarp,
    (pa, ta): (DVec3, f64),
    (pb, tb): (DVec3, f64),
    (frame, guard): (f64, f64),
) -> Option<f64> {
    // (only within one segment of the curve: where an input key lies
    // between them, the turn is one of the keys themselves, which knots
    // and sharp-turn apexes follow)
    let knots = path.knots();
    let next_knot = knots.partition_point(|&k| k <= ta);
    if tb <= ta || knots.get(next_knot).is_some_and(|&k| k < tb) {
        return None;
    }
    let arc = warp.arc_length_at(tb) - warp.arc_length_at(ta);
    let ulp = f32_ulp(pa.abs().max_element().max(pb.abs().max_element()));
    if !(arc > LOOP_ARC_RATIO * (pb - pa).length() && arc >= LOOP_MIN_FRAMES * frame)
        || 2.0 * ulp > guard * LOOP_CHORD_SHARE * arc
    {
        return None;
    }
    let apex = golden_min(
        |t| -distance_to_segment(path.position(t), pa, pb),
        ta,
        tb,
        APEX_ITERATIONS,
    );
    (apex > ta && apex < tb).then_some(apex)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cos_sharp_turn_is_the_cosine_of_the_angle() {
        assert!((COS_SHARP_TURN - SHARP_TURN_RAD.cos()).abs() <= f64::EPSILON);
    }
}
