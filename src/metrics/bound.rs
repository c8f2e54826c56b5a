//! `path_err`: how far the played output strays from the fitted curve it
//! was emitted from, by a bound that cannot miss (not by samples).

use crate::curve::{CubicPath, Curve};
use crate::geometry::arc_to_chord;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// The bound on each interval is tightened to within this fraction of the
/// true distance (dimensionless): path_err may exceed the truth by as much.
pub(crate) const PATH_ERR_REL: f64 = 1e-3;

/// The farthest point of the played LINEAR `track` from `path`, and of
/// the arc each interval plays from its chord (scene units): `on_path`
/// are the path times of the keys. For each interval the arc's distance
/// U from the chord is bounded from above (`geometry::arc_to_chord`). A
/// point of the chord is within U of the arc where an arc point projects
/// onto it (the arc's projection covers the chord between its ends'),
/// and elsewhere, beside an end, within that end's distance from the
/// curve point it stands for: the bound is the larger of the two. An interval
/// whose bound, measured to [`PATH_ERR_REL`], lands above `limit` (the
/// stated bound) is decided against `limit` as well (halved until within
/// it), and the smaller bound kept: both cannot miss. `None` for other interpolations or a
/// mismatch of counts.
pub(crate) fn path_err(
    path: &CubicPath,
    track: &Track,
    on_path: &[f64],
    limit: f64,
) -> Option<f64> {
    if track.interpolation != Interpolation::Linear || on_path.len() != track.len() {
        return None;
    }
    let points = track.points()?;
    let off: Vec<f64> = on_path
        .iter()
        .zip(&points)
        .map(|(&t, &p)| (path.position(t) - p).length())
        .collect();
    let mut worst = 0.0f64;
    for k in 1..points.len() {
        let (a, b): (DVec3, DVec3) = (points[k - 1], points[k]);
        let span = (on_path[k - 1], on_path[k]);
        let arc = arc_to_chord(path, span, (a, b), f64::INFINITY, PATH_ERR_REL);
        let ends = off[k - 1].max(off[k]);
        let mut upper = arc.upper;
        if upper > limit {
            upper = upper.min(arc_to_chord(path, span, (a, b), limit, 0.0).upper);
        }
        worst = worst.max(upper.max(ends));
    }
    Some(worst)
}
