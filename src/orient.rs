//! Orientation along the direction of travel (`--orient`): unit
//! quaternions that turn a node's forward axis along the direction in
//! which its played path moves, its up axis toward the same axis of its
//! parent's space (no roll), optionally rolled into turns.
//!
//! # Method
//!
//! The travel directions are the played ones: for LINEAR keys the chord
//! into and out of each key, for CUBICSPLINE its in- and out-tangents. A
//! key whose two directions differ by little gets one rotation, looking
//! along their bisector, so the slerp between two keys looks along the
//! chord between them to second order; where the bisectors would leave an
//! interval's middle more than [`MIDDLE_BUDGET_DEG`] off its chord (a
//! corner, or a turn tighter than the key rate follows), the key is split
//! in two at consecutive f32 times, each side looking along its own
//! direction. Inside a curved (CUBICSPLINE) interval keys are added at
//! halves where the curve's direction at a middle is off by as much. Intervals that do not move (holds, jumps) keep the heading
//! before them; a path that starts standing takes its first heading.
//! Travel within [`VERTICAL_DEG`] of the up axis keeps the previous
//! rotation's up axis (blended toward the parent's up axis by a
//! smoothstep of the lean), or where that is along the travel, the
//! previous rotation turned by the shortest arc onto the new direction
//! (parallel transport): straight up or down, it does not spin.
//! Neighbouring quaternions are kept on one hemisphere (no sign flips).
//!
//! `bank` rolls the up axis toward the inside of a turn by
//! `bank × κ` degrees, κ the signed curvature of the played path at the
//! key (positive turning counter-clockwise about the up axis), the turn
//! between its chords over their mean length; at most
//! [`BANK_LIMIT_DEG`].

use crate::curve::CubicSegment;
use crate::numeric::f32::f32_next;
use glam::{DMat3, DQuat, DVec3};

/// A split key's two sides and the bisector keys are placed so that the
/// slerp between neighbours looks within this angle of the chord at each
/// interval's middle (degrees).
pub(crate) const MIDDLE_BUDGET_DEG: f64 = 0.25;

/// Travel this close to the up axis (degrees) carries the heading over:
/// the up axis is taken from the previous rotation's, blended toward the
/// parent's up axis as the travel leans away from it (no roll beyond).
pub(crate) const VERTICAL_DEG: f64 = 10.0;

/// Deepest halving of a curved interval for [`MIDDLE_BUDGET_DEG`].
const INSIDE_DEPTH: usize = 6;

/// The largest bank angle (degrees).
pub(crate) const BANK_LIMIT_DEG: f64 = 80.0;

/// The node's axes and how it banks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// The node's axis that looks along the travel (unit).
    pub forward: DVec3,
    /// The node's axis kept toward the same axis of its parent's space
    /// (unit, perpendicular to `forward`).
    pub up: DVec3,
    /// Degrees of roll per unit of signed curvature (per scene unit).
    pub bank: f64,
}

impl Frame {
    /// The frame of `forward` and `up` (any length) and `bank`; `None`
    /// when the axes are zero, parallel or not finite.
    pub(crate) fn new(forward: DVec3, up: DVec3, bank: f64) -> Option<Frame> {
        let f = forward.try_normalize()?;
        let u = up.try_normalize()?;
        if f.cross(u).length() < 1e-6 || !bank.is_finite() {
            return None;
        }
        // (up made exactly perpendicular to forward)
        let u = (u - f * f.dot(u)).normalize();
        Some(Frame {
            forward: f,
            up: u,
            bank,
        })
    }
}

/// The played keys of a path: times (f32-exact, increasing) and, at each,
/// the direction of travel arriving and leaving (zero where the path does
/// not move: before the first key, after the last, across holds and
/// jumps), and the signed curvature there (per scene unit); for a curved
/// interval (CUBICSPLINE), its Hermite segment over `u` in [0, 1].
#[derive(Debug, Clone, Default)]
pub(crate) struct Travel {
    pub times: Vec<f64>,
    pub arriving: Vec<DVec3>,
    pub leaving: Vec<DVec3>,
    pub curvature: Vec<f64>,
    pub curves: Vec<Option<CubicSegment>>,
}

impl Travel {
    /// The travel of LINEAR keys at `times` through `points`; `up` gives
    /// the sign of the curvature. An interval shorter than four f32 steps
    /// of its time is a jump, which does not travel.
    pub(crate) fn linear(times: &[f64], points: &[DVec3], up: DVec3) -> Travel {
        let n = times.len().min(points.len());
        let chord = |k: usize| -> DVec3 {
            let jump = times[k + 1] - times[k] <= 4.0 * step_at(times[k + 1]);
            if jump {
                DVec3::ZERO
            } else {
                points[k + 1] - points[k]
            }
        };
        let mut t = Travel::default();
        for (k, &time) in times.iter().enumerate().take(n) {
            let a = if k > 0 { chord(k - 1) } else { DVec3::ZERO };
            let b = if k + 1 < n { chord(k) } else { DVec3::ZERO };
            t.times.push(time);
            t.arriving.push(a.normalize_or_zero());
            t.leaving.push(b.normalize_or_zero());
            t.curvature.push(signed_curvature(a, b, up));
            t.curves.push(None);
        }
        t
    }

    /// The direction of travel at `u` (0 to 1) of interval `k`, and the
    /// signed curvature there: a chord's own, or its curve's.
    fn inside(&self, k: usize, u: f64, up: DVec3) -> (DVec3, f64) {
        let Some(seg) = &self.curves[k] else {
            return (self.leaving[k], 0.0);
        };
        let (v, a) = (seg.deriv(u), seg.deriv2(u));
        let speed = v.length();
        if speed == 0.0 {
            return (self.leaving[k], 0.0);
        }
        let turn = v.cross(a);
        let sign = if turn.dot(up) < 0.0 { -1.0 } else { 1.0 };
        (v / speed, sign * turn.length() / (speed * speed * speed))
    }
}

/// One f32 step at time `t` (seconds).
fn step_at(t: f64) -> f64 {
    let f = t.abs() as f32;
    f64::from(f32_next(f, true) - f)
}

/// The turn from chord `a` to chord `b` over their mean length, signed by
/// `up` (counter-clockwise positive); 0 where either does not move.
pub(crate) fn signed_curvature(a: DVec3, b: DVec3, up: DVec3) -> f64 {
    let (la, lb) = (a.length(), b.length());
    if la == 0.0 || lb == 0.0 {
        return 0.0;
    }
    let angle = a.angle_between(b);
    let sign = if a.cross(b).dot(up) < 0.0 { -1.0 } else { 1.0 };
    sign * angle / (0.5 * (la + lb))
}

/// The rotations of a node that travels as `travel` says, for `frame`
/// (see the module docs): key times (f32-exact, increasing) and unit
/// quaternions (x, y, z, w), to be played LINEAR (slerp).
pub(crate) fn orient(travel: &Travel, frame: &Frame) -> (Vec<f64>, Vec<DQuat>) {
    let dirs = headings(travel);
    let split = splits(travel, &dirs);
    // (time, direction, curvature) of every key, in order
    let mut keys: Vec<(f64, DVec3, f64)> = Vec::with_capacity(dirs.len() + 8);
    let n = dirs.len();
    for k in 0..n {
        let (a, b) = dirs[k];
        let c = travel.curvature[k];
        let t = travel.times[k];
        let next = travel.times.get(k + 1).copied().unwrap_or(f64::INFINITY);
        let late = f64::from(f32_next(t as f32, true));
        match (split[k], late < next) {
            (true, true) => keys.extend([(t, a, c), (late, b, c)]),
            (true, false) => keys.push((t, a, c)),
            (false, _) => keys.push((t, bisector(a, b), c)),
        }
        if k + 1 < n && travel.curves[k].is_some() {
            let right = if split[k + 1] {
                dirs[k + 1].0
            } else {
                bisector(dirs[k + 1].0, dirs[k + 1].1)
            };
            let left = keys[keys.len() - 1].1;
            let from = keys[keys.len() - 1].0;
            within(
                travel,
                (k, frame.up),
                ((0.0, left), (1.0, right)),
                (from, next),
                &mut keys,
            );
        }
    }
    let mut times = Vec::with_capacity(keys.len());
    let mut out: Vec<DQuat> = Vec::with_capacity(keys.len());
    let mut previous: Option<(DVec3, DQuat)> = None;
    for (t, d, c) in keys {
        let q = look(d, frame, frame.bank * c, previous);
        let q = match out.last() {
            Some(p) if p.dot(q) < 0.0 => -q,
            _ => q,
        };
        previous = Some((d, q));
        times.push(t);
        out.push(q);
    }
    (times, out)
}

/// Keys inside curved interval `k` (strictly between output times `from`
/// and `to`; its ends show `left` at `u0` and `right` at `u1`): each part
/// is halved while the bisector of its ends is more than
/// [`MIDDLE_BUDGET_DEG`] off the curve's direction at its middle, at most
/// [`INSIDE_DEPTH`] times; appended to `keys` in order.
fn within(
    travel: &Travel,
    (k, up): (usize, DVec3),
    ((u0, left), (u1, right)): ((f64, DVec3), (f64, DVec3)),
    (from, to): (f64, f64),
    keys: &mut Vec<(f64, DVec3, f64)>,
) {
    let budget = MIDDLE_BUDGET_DEG.to_radians();
    let (t0, t1) = (travel.times[k], travel.times[k + 1]);
    let mut inside: Vec<(f64, DVec3, f64)> = Vec::new();
    let mut todo = vec![(u0, left, u1, right, 0usize)];
    while let Some((a, da, b, db, depth)) = todo.pop() {
        let m = 0.5 * (a + b);
        let (d, c) = travel.inside(k, m, up);
        let t = f64::from((t0 + m * (t1 - t0)) as f32);
        let room = t > from && t < to;
        if bisector(da, db).angle_between(d) <= budget || depth >= INSIDE_DEPTH || !room {
            continue;
        }
        inside.push((t, d, c));
        todo.push((a, da, m, d, depth + 1));
        todo.push((m, d, b, db, depth + 1));
    }
    inside.sort_by(|x, y| x.0.total_cmp(&y.0));
    inside.dedup_by(|x, y| x.0 == y.0);
    keys.extend(inside);
}

/// The direction between `a` and `b` (unit; `a` when they are opposite).
fn bisector(a: DVec3, b: DVec3) -> DVec3 {
    (a + b).try_normalize().unwrap_or(a)
}

/// Each key's (arriving, leaving) heading: the travel's directions, the
/// heading before carried over where it does not move, the first heading
/// before the path first moves.
fn headings(travel: &Travel) -> Vec<(DVec3, DVec3)> {
    let first = travel
        .leaving
        .iter()
        .chain(&travel.arriving)
        .find(|d| **d != DVec3::ZERO)
        .copied()
        .unwrap_or(DVec3::ZERO);
    let mut last = first;
    let mut out = Vec::with_capacity(travel.times.len());
    for (&a, &b) in travel.arriving.iter().zip(&travel.leaving) {
        let a = if a == DVec3::ZERO { last } else { a };
        let b = if b == DVec3::ZERO { a } else { b };
        last = b;
        out.push((a, b));
    }
    out
}

/// Which keys are split (see the module docs): where the slerp of the
/// headings at the ends of an interval would look more than
/// [`MIDDLE_BUDGET_DEG`] off the interval's own direction at its middle,
/// each end more than that off it is split (it then shows that
/// direction, and the middle falls within the budget); splitting a key
/// changes what it shows its other interval, so the test is repeated
/// until none changes.
fn splits(travel: &Travel, dirs: &[(DVec3, DVec3)]) -> Vec<bool> {
    let n = dirs.len();
    let budget = MIDDLE_BUDGET_DEG.to_radians();
    let mut split = vec![false; n];
    // the heading a key shows on its side toward interval k
    let shown = |split: &[bool], k: usize, leaving: bool| -> DVec3 {
        let (a, b) = dirs[k];
        match (split[k], leaving) {
            (true, true) => b,
            (true, false) => a,
            (false, _) => bisector(a, b),
        }
    };
    loop {
        let mut changed = false;
        for (k, &(_, leaving)) in dirs.iter().enumerate().take(n.saturating_sub(1)) {
            // interval k runs from key k (leaving) to key k + 1 (arriving);
            // a curved one splits only keys that turn a corner (their
            // insides are keyed by `within`)
            if travel.curves[k].is_some() {
                for j in [k, k + 1] {
                    if !split[j] && dirs[j].0.angle_between(dirs[j].1) > budget {
                        split[j] = true;
                        changed = true;
                    }
                }
                continue;
            }
            let own = leaving;
            let (h0, h1) = (shown(&split, k, true), shown(&split, k + 1, false));
            if bisector(h0, h1).angle_between(own) <= budget {
                continue;
            }
            // the end (or ends) farther off than the budget: split, it
            // shows `own` on this side (the middle is then within it)
            for (j, h) in [(k, h0), (k + 1, h1)] {
                if !split[j] && h.angle_between(own) > budget {
                    split[j] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            return split;
        }
    }
}

/// The rotation that turns `frame.forward` along `d`, its up axis toward
/// `frame.up` rolled by `bank` degrees into the turn; near the up axis,
/// `previous` (the last direction and rotation) turned by the shortest
/// arc onto `d`.
fn look(d: DVec3, frame: &Frame, bank: f64, previous: Option<(DVec3, DQuat)>) -> DQuat {
    let d = d.try_normalize().unwrap_or(frame.forward);
    // the lean from the up axis over the band, 0 (vertical) to 1
    let lean = d.cross(frame.up).length().min(1.0).asin() / VERTICAL_DEG.to_radians();
    let reference = match previous {
        Some((_, q)) if lean < 1.0 => {
            let s = lean * lean * (3.0 - 2.0 * lean);
            frame.up * s + (q * frame.up) * (1.0 - s)
        }
        _ => frame.up,
    };
    let across = reference - d * d.dot(reference);
    let Some(up) = (across.length() > 1e-6).then(|| across.normalize()) else {
        return match previous {
            Some((p, q)) => (DQuat::from_rotation_arc(p, d) * q).normalize(),
            None => DQuat::from_rotation_arc(frame.forward, d),
        };
    };
    let roll = bank.clamp(-BANK_LIMIT_DEG, BANK_LIMIT_DEG).to_radians();
    // toward the inside of a counter-clockwise turn: the left, up × d
    let up = up * roll.cos() + up.cross(d) * roll.sin();
    let world = DMat3::from_cols(d, up, d.cross(up));
    let local = DMat3::from_cols(frame.forward, frame.up, frame.forward.cross(frame.up));
    DQuat::from_mat3(&(world * local.transpose())).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Frame {
        Frame::new(DVec3::NEG_Z, DVec3::Y, 0.0).expect("a frame")
    }

    #[test]
    fn a_camera_looks_along_x_without_roll() {
        let q = look(DVec3::X, &camera(), 0.0, None);
        assert!((q * DVec3::NEG_Z - DVec3::X).length() < 1e-12);
        assert!((q * DVec3::Y - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn a_corner_is_split_and_a_gentle_curve_is_not() {
        let times = [0.0, 1.0, 2.0, 3.0];
        let corner = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(1.0, 0.0, 2.0),
        ];
        let (t, q) = orient(&Travel::linear(&times, &corner, DVec3::Y), &camera());
        assert_eq!(t.len(), 5, "{t:?}");
        assert!((q[1] * DVec3::NEG_Z - DVec3::X).length() < 1e-12);
        assert!((q[2] * DVec3::NEG_Z - DVec3::Z).length() < 1e-12);
        let gentle: Vec<DVec3> = (0..4)
            .map(|k| {
                let a = 0.001 * k as f64;
                DVec3::new(a.sin(), 0.0, 1.0 - a.cos()) * 1000.0
            })
            .collect();
        let (t, _) = orient(&Travel::linear(&times, &gentle, DVec3::Y), &camera());
        assert_eq!(t.len(), 4);
    }

    #[test]
    fn vertical_travel_keeps_the_heading() {
        let times = [0.0, 1.0, 2.0];
        let up = [DVec3::ZERO, DVec3::Z, DVec3::new(0.0, 1.0, 1.0)];
        let (_, q) = orient(&Travel::linear(&times, &up, DVec3::Y), &camera());
        // looks up at the end, its up axis along the earlier travel's back
        let last = *q.last().unwrap();
        assert!((last * DVec3::NEG_Z - DVec3::Y).length() < 1e-9);
        assert!((last * DVec3::Y + DVec3::Z).length() < 1e-9);
    }

    #[test]
    fn a_left_turn_banks_left() {
        let frame = Frame::new(DVec3::NEG_Z, DVec3::Y, 10.0).expect("a frame");
        // travelling -z, turning toward -x: counter-clockwise about +y
        let q = look(DVec3::NEG_Z, &frame, 10.0, None);
        let up = q * DVec3::Y;
        assert!(up.x < 0.0 && (up.x + 10f64.to_radians().sin()).abs() < 1e-12);
        assert!(signed_curvature(DVec3::NEG_Z, DVec3::new(-0.1, 0.0, -1.0), DVec3::Y) > 0.0);
    }
}
