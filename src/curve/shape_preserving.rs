//! The shape-preserving spline that `--spline auto` fits through LINEAR
//! keys; see [`SplineKind::ShapePreserving`](super::SplineKind::ShapePreserving).
//!
//! Centripetal Catmull–Rom (Yuksel, Schaefer & Keyser 2011) everywhere the
//! keys curve, with two rules taken from how paths are keyed:
//!
//! - **straight runs**: three consecutive keys on one line (to a few f32
//!   steps, turning by at most [`LINE_TURN_RAD`]) make both their segments that line, and a run's end key gives
//!   the curve beside it the run's direction (G1, so a leg meets a keyed arc
//!   smoothly);
//! - **corners**: a key where two straight segments meet at an angle, or
//!   where a straight run turns by more than [`CORNER_TURN_RAD`] (and more
//!   than twice the next turn of the curve beyond it), is a corner: the
//!   curve stops turning there (G0) and never runs past it.
//!
//! The split at corners is the rule of Blender's auto-clamped handles
//! (no overshoot of a key) made independent of the axes: a rotated L keeps
//! its corner as an axis-aligned one does.

use super::catmull_rom::parabola_tangent;
use super::CubicSegment;
use crate::numeric::f32::f32_ulp;
use glam::DVec3;

/// A straight run that turns by more than this at its end key (radians,
/// 20°) into a curve turning less than half as much is a corner: the curve
/// beyond does not continue the run's direction, which would bulge out
/// past the key by up to a third of its chord.
const CORNER_TURN_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// A key within this many f32 steps of its coordinates' magnitude from the
/// line through its neighbours lies on that line (dimensionless): keys
/// keyed on one line and written in f32 stray from it by about one step.
const LINE_STEPS: f64 = 4.0;

/// A key within this fraction of its two chords from the line through its
/// neighbours lies on that line (dimensionless): below every keys_off and
/// path measure.
const LINE_REL: f64 = 1e-9;

/// A key whose chords turn by more than this (radians) is not on a line,
/// however close to it: dense keys of a gentle curve (chords of a few
/// hundredths of a unit) come within f32 steps of the line through their
/// neighbours, and reading them as straight runs would join the runs at
/// corners as sharp as the curve's turn per key. Half the 1 mrad at which
/// the re-timing keys a corner exactly, so the runs it keeps are straight
/// at that scale.
const LINE_TURN_RAD: f64 = 0.5e-3;

/// True when `b` lies on the segment from `a` to `c`, to f32 resolution
/// and within [`LINE_TURN_RAD`].
fn on_line(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let (u, v) = (b - a, c - b);
    if u.dot(v) <= 0.0 || turn(u, v) > LINE_TURN_RAD {
        return false;
    }
    let w = c - a;
    let off = u.cross(w).length() / w.length();
    let magnitude = a.abs().max(b.abs()).max(c.abs()).max_element();
    off <= (LINE_STEPS * f32_ulp(magnitude)).max(LINE_REL * (u.length() + v.length()))
}

/// The turn between the chords `u` and `v` (radians, 0 to π).
fn turn(u: DVec3, v: DVec3) -> f64 {
    u.angle_between(v)
}

/// Segments through one moving stretch (at least three keys, no holds).
pub(super) fn segments(points: &[DVec3]) -> Vec<CubicSegment> {
    let n = points.len();
    let chords: Vec<DVec3> = points.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<f64> = chords.iter().map(|c| c.length().sqrt()).collect();
    // key i lies on the line through its neighbours
    let collinear: Vec<bool> = (0..n)
        .map(|i| i > 0 && i + 1 < n && on_line(points[i - 1], points[i], points[i + 1]))
        .collect();
    // segment s is a straight chord: one of its keys is inside a run
    let straight: Vec<bool> = (0..n - 1)
        .map(|s| collinear[s] || collinear[s + 1])
        .collect();
    let turn_at = |i: usize| turn(chords[i - 1], chords[i]);
    // centripetal tangent at key i in the chord parameter (unscaled)
    let centripetal =
        |i: usize| parabola_tangent(points[i - 1], points[i], points[i + 1], d[i - 1], d[i]);
    // (direction or tangent of the curve leaving key i on segment i, and
    // arriving at key i on segment i − 1), per unit chord parameter: None
    // where that side is a stretch end or a corner (the chord is used)
    let mut leave: Vec<Option<DVec3>> = vec![None; n];
    let mut arrive: Vec<Option<DVec3>> = vec![None; n];
    for i in 1..n - 1 {
        let (s_in, s_out) = (straight[i - 1], straight[i]);
        let m = centripetal(i);
        match (s_in, s_out) {
            (true, true) => {}
            (false, false) => {
                leave[i] = Some(m);
                arrive[i] = Some(m);
            }
            (true, false) => {
                // the run's direction goes on into the curve, unless it turns
                // sharply there
                let next = if i + 2 < n { turn_at(i + 1) } else { 0.0 };
                if !is_corner(turn_at(i), next) {
                    leave[i] = Some(chords[i - 1].normalize() * m.length());
                }
            }
            (false, true) => {
                let before = if i >= 2 { turn_at(i - 1) } else { 0.0 };
                if !is_corner(turn_at(i), before) {
                    arrive[i] = Some(chords[i].normalize() * m.length());
                }
            }
        }
    }
    (0..n - 1)
        .map(|s| {
            let (p0, p1) = (points[s], points[s + 1]);
            if straight[s] {
                return CubicSegment::line(p0, p1);
            }
            let m0 = leave[s].map_or(chords[s], |m| m * d[s]);
            let m1 = arrive[s + 1].map_or(chords[s], |m| m * d[s]);
            CubicSegment::hermite(p0, m0, p1, m1)
        })
        .collect()
}

/// Whether a straight run turning by `here` (radians) at its end key into
/// a curve whose next key turns by `next` is a corner.
fn is_corner(here: f64, next: f64) -> bool {
    here > CORNER_TURN_RAD && here > 2.0 * next
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_off_line(segs: &[CubicSegment], a: DVec3, dir: DVec3) -> f64 {
        let mut worst: f64 = 0.0;
        for s in segs {
            for k in 0..=64 {
                let p = s.eval(k as f64 / 64.0) - a;
                worst = worst.max((p - dir * p.dot(dir)).length());
            }
        }
        worst
    }

    /// An L of two legs of four chords each: both legs stay on their lines
    /// and the corner is kept (G0).
    #[test]
    fn an_l_keeps_its_legs_and_corner() {
        let mut pts: Vec<DVec3> = (0..5).map(|i| DVec3::X * 2.5 * i as f64).collect();
        pts.extend((1..5).map(|i| DVec3::new(10.0, 2.5 * i as f64, 0.0)));
        let segs = segments(&pts);
        assert!(max_off_line(&segs[..4], DVec3::ZERO, DVec3::X) < 1e-12);
        assert!(max_off_line(&segs[4..], DVec3::X * 10.0, DVec3::Y) < 1e-12);
    }

    /// A leg meeting a keyed half circle tangentially stays straight, and
    /// the arc leaves it in the leg's direction.
    #[test]
    fn a_leg_meets_an_arc_smoothly() {
        let mut pts: Vec<DVec3> = (0..5).map(|i| DVec3::Y * 2.5 * i as f64).collect();
        for k in 1..8 {
            let a = std::f64::consts::PI * (1.0 - k as f64 / 8.0);
            pts.push(DVec3::new(2.5 + 2.5 * a.cos(), 10.0 + 2.5 * a.sin(), 0.0));
        }
        let segs = segments(&pts);
        assert!(max_off_line(&segs[..4], DVec3::ZERO, DVec3::Y) < 1e-12);
        let into = segs[3].deriv(1.0).normalize();
        let out = segs[4].deriv(0.0).normalize();
        assert!(into.angle_between(out) < 1e-12);
    }

    /// Keys that never lie three on a line give centripetal Catmull–Rom.
    #[test]
    fn curved_keys_are_centripetal() {
        let pts: Vec<DVec3> = (0..6)
            .map(|i| {
                let a = i as f64 * 0.7;
                DVec3::new(a.cos() * 3.0, a.sin() * 2.0, a * 0.3)
            })
            .collect();
        let ours = segments(&pts);
        let theirs = super::super::catmull_rom::barry_goldman(&pts, 0.5);
        for (a, b) in ours.iter().zip(&theirs) {
            for k in 0..4 {
                assert!((a.coeffs[k] - b.coeffs[k]).length() < 1e-12);
            }
        }
    }
}
