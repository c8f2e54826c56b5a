//! Near-cusps for CUBICSPLINE output: where the path's direction turns by
//! more than [`CUSP_TURN_RAD`] within a frame's travel, one Hermite per
//! frame cannot follow it at the target speed, and f32 keys cannot be
//! packed densely enough to. The played path then takes the turn as a
//! corner: the curve from a frame's travel before the turn's tip to a
//! frame's travel after it is replaced by the two straight chords to the
//! tip, which CUBICSPLINE plays at constant speed with one-sided tangents
//! at the tip (glTF 2.0 allows an in-tangent and an out-tangent per key).
//! This is what LINEAR output does at such a turn (a key at its apex);
//! the tip stays on the curve, or on the input key nearest it.

use crate::arclen::ArcLengthMap;
use crate::curve::{CubicPath, CubicSegment, Curve};
use crate::geometry::bezier_piece;

/// A turn of more than this within a frame's travel each side of its tip
/// is a near-cusp (radians, 90°): the direction reverses.
const CUSP_TURN_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// Samples per segment at which the curvature is looked at.
const SAMPLES: usize = 32;

/// The tips of the near-cusps of `path` (measured by `map`) for a frame's
/// travel `reach`: the sharpest sample of each run of samples whose reach
/// turns by more than [`CUSP_TURN_RAD`], as (path time, arc length).
fn tips(path: &CubicPath, map: &ArcLengthMap, reach: f64) -> Vec<(f64, f64)> {
    let length = map.total();
    let direction = |s: f64| {
        let t = map.time_at(s.clamp(0.0, length));
        path.velocity(t).normalize_or_zero()
    };
    let mut tips: Vec<(f64, f64)> = Vec::new();
    for i in 0..path.segments().len() {
        for j in 0..SAMPLES {
            let u = (j as f64 + 0.5) / SAMPLES as f64;
            let t = path.knots()[i] + u * path.segment_duration(i);
            let s = map.length_at(t);
            if s < 2.0 * reach || s > length - 2.0 * reach {
                continue;
            }
            let turn = direction(s - reach).angle_between(direction(s + reach));
            let kappa = path.segments()[i].curvature(u);
            if turn <= CUSP_TURN_RAD || kappa <= 0.0 {
                continue;
            }
            match tips.last_mut() {
                Some(last) if s - last.1 < 2.0 * reach => {
                    let (li, lu) = path.locate(last.0);
                    if kappa > path.segments()[li].curvature(lu) {
                        *last = (t, s);
                    }
                }
                _ => tips.push((t, s)),
            }
        }
    }
    tips
}

/// The corner of the tip at path time `t`, arc length `s`: (start, tip,
/// end) path times. The tip is the input key nearest it where one lies
/// within reach; each side ends a frame's travel away, or short of the
/// next input key, which stays on the played path.
fn cut(path: &CubicPath, map: &ArcLengthMap, (t, s): (f64, f64), reach: f64) -> (f64, f64, f64) {
    let (t0, t1) = path.domain();
    let knots = path.knots();
    let k = knots.partition_point(|&x| x < t);
    let near = [k.checked_sub(1), Some(k)]
        .into_iter()
        .flatten()
        .filter_map(|j| knots.get(j).copied())
        .filter(|&x| x > t0 && x < t1 && (map.length_at(x) - s).abs() < reach)
        .min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()));
    let (tip, s) = near.map_or((t, s), |x| (x, map.length_at(x)));
    let j = knots.partition_point(|&x| x < tip);
    let before = knots[..j].last().map_or(0.0, |&x| map.length_at(x));
    let after = knots[j..]
        .iter()
        .find(|&&x| x > tip)
        .map_or(map.total(), |&x| map.length_at(x));
    let a = (s - reach).max(before);
    let b = (s + reach).min(after);
    (map.time_at(a), tip, map.time_at(b))
}

/// `path` with every near-cusp taken as a corner (see the module docs);
/// `reach` is a frame's travel (scene units), `map` measures `path`.
/// Returns the new path and how many corners it took; `None` when the
/// path has no near-cusp.
pub(crate) fn corner_cusps(
    path: &CubicPath,
    map: &ArcLengthMap,
    reach: f64,
) -> Option<(CubicPath, usize)> {
    if reach.is_nan() || reach <= 0.0 || map.total() <= 4.0 * reach {
        return None;
    }
    let tips = tips(path, map, reach);
    if tips.is_empty() {
        return None;
    }
    let cuts: Vec<(f64, f64, f64)> = tips.iter().map(|&tip| cut(path, map, tip, reach)).collect();
    cornered(path, &cuts)
}

/// `path` with each `(a, tip, b)` span (path times) replaced by the chords
/// from `a` to `tip` and from `tip` to `b` (spans that overlap the one
/// before are skipped), and how many were.
fn cornered(path: &CubicPath, cuts: &[(f64, f64, f64)]) -> Option<(CubicPath, usize)> {
    let knots = path.knots();
    let segs = path.segments();
    let mut out_knots: Vec<f64> = vec![knots[0]];
    let mut out_segs: Vec<CubicSegment> = Vec::new();
    // the path from `from` to `to` (times), as pieces of its segments
    let copy = |from: f64, to: f64, k: &mut Vec<f64>, s: &mut Vec<CubicSegment>| {
        let (ia, ua) = path.locate(from);
        let (ib, ub) = path.locate(to);
        for i in ia..=ib {
            let u0 = if i == ia { ua } else { 0.0 };
            let u1 = if i == ib { ub } else { 1.0 };
            let end = if i == ib { to } else { knots[i + 1] };
            if u1 > u0 && end > *k.last().expect("a knot") {
                let [b0, b1, b2, b3] = bezier_piece(&segs[i], u0, u1);
                s.push(CubicSegment::bezier(b0, b1, b2, b3));
                k.push(end);
            }
        }
    };
    let mut at = knots[0];
    let mut taken = 0;
    for &(a, tip, b) in cuts {
        if !(a > at && a < tip && tip < b) {
            continue;
        }
        copy(at, a, &mut out_knots, &mut out_segs);
        let (pa, pt, pb) = (path.position(a), path.position(tip), path.position(b));
        out_segs.push(CubicSegment::line(pa, pt));
        out_knots.push(tip);
        out_segs.push(CubicSegment::line(pt, pb));
        out_knots.push(b);
        at = b;
        taken += 1;
    }
    if taken == 0 {
        return None;
    }
    copy(at, knots[knots.len() - 1], &mut out_knots, &mut out_segs);
    CubicPath::new(out_knots, out_segs).ok().map(|p| (p, taken))
}
