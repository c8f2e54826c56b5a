//! How closely the played distance follows a distance-time function.

use super::{piece_iter, played_length, Piece, CUBIC_SAMPLES_PER_INTERVAL};
use crate::track::Track;

/// Longest stretch of the normalized duration (dimensionless) that
/// [`ease_err`] models by one parabola; longer key intervals are split
/// into at most [`CUBIC_SAMPLES_PER_INTERVAL`] equal parts.
pub(crate) const EASE_ERR_MAX_STEP: f64 = 1.0 / 1024.0;

/// `max_t |s(t)/L − E(t)|` over the track's moving time, with `t` and `E`
/// normalized to [0, 1] (`ease_err`): intervals in which the
/// node stands still (holds) are left out of the clock, as the ease is
/// laid over the moving clock. `None` where [`speed_stats`](super::speed_stats) is `None` or
/// the length or the moving time is 0.
///
/// The gap g(t) = s(t)/L − E(t) is evaluated at every key and at the
/// middle of every key interval, or of each of its equal parts when the
/// interval is longer than `EASE_ERR_MAX_STEP` (at most
/// `CUBIC_SAMPLES_PER_INTERVAL` parts); where the parabola through a
/// part's three values has its extremum inside the part, g is evaluated
/// there too. A smooth g differs from that parabola by O(h³) over a part
/// of width h, so the maximum is found to that order at 2–3 evaluations
/// of E per part. s(t) is exact on LINEAR intervals and 16-point
/// Gauss–Legendre on CUBICSPLINE ones.
pub fn ease_err(track: &Track, ease: impl Fn(f64) -> f64) -> Option<f64> {
    ease_err_with(track, ease, |_| true)
}

/// [`ease_err`] where an interval in which the node stands still counts as
/// a hold only when `held` says so of its middle (seconds): an eased
/// output that slows to a stop may stand still for a frame where its f32
/// keys coincide, which is motion the ease asks for, not a hold.
pub fn ease_err_with(
    track: &Track,
    ease: impl Fn(f64) -> f64,
    held: impl Fn(f64) -> bool,
) -> Option<f64> {
    ease_err_signed(track, ease, held, &[])
}

/// The largest |g(u)| over u ∈ [0, 1] found on `parts` equal parts: at
/// the ends and the middle of each, and where the parabola through those
/// three values has its extremum inside the part.
fn worst_gap(gap: impl Fn(f64) -> f64, parts: usize) -> f64 {
    let mut ga = gap(0.0);
    let mut worst = 0f64.max(ga.abs());
    for k in 0..parts {
        let (a, b) = (k as f64 / parts as f64, (k + 1) as f64 / parts as f64);
        let m = 0.5 * (a + b);
        let (gm, gb) = (gap(m), gap(b));
        worst = worst.max(gm.abs()).max(gb.abs());
        // vertex of the parabola through (a, ga), (m, gm), (b, gb)
        let curvature = ga - 2.0 * gm + gb;
        if curvature != 0.0 {
            let x = m + 0.25 * (b - a) * (ga - gb) / curvature;
            if x > a && x < b {
                worst = worst.max(gap(x).abs());
            }
        }
        ga = gb;
    }
    worst
}

/// [`ease_err_with`] for motion that backs up along the path: interval `k`
/// travels backwards where `signs[k]` is negative, so s(t) is the signed
/// distance along the path and L its value at the end (every interval
/// forwards where `signs` is shorter).
pub(crate) fn ease_err_signed(
    track: &Track,
    ease: impl Fn(f64) -> f64,
    held: impl Fn(f64) -> bool,
    signs: &[f64],
) -> Option<f64> {
    let sign = |i: usize| signs.get(i).copied().unwrap_or(1.0);
    let is_held = |i: usize, piece: &Piece, dt: f64| {
        dt > 0.0 && piece.is_hold() && held(track.times[i] + 0.5 * dt)
    };
    let length = if signs.is_empty() {
        played_length(track, piece_iter(track)?)?
    } else {
        piece_iter(track)?
            .enumerate()
            .map(|(i, (p, _))| sign(i) * p.length_to(1.0))
            .sum()
    };
    if length <= 0.0 {
        return None;
    }
    let (t0, t1) = track.time_range()?;
    let held: f64 = piece_iter(track)?
        .enumerate()
        .filter(|(i, (p, dt))| is_held(*i, p, *dt))
        .map(|(_, (_, dt))| dt)
        .sum();
    let duration = t1 - t0 - held;
    if duration <= 0.0 {
        return None;
    }
    let mut travelled = 0.0;
    let mut held_before = 0.0;
    let mut worst: f64 = 0.0;
    for (i, (piece, dt)) in piece_iter(track)?.enumerate() {
        if is_held(i, &piece, dt) {
            held_before += dt;
            continue;
        }
        let whole = sign(i) * piece.length_to(1.0);
        let start = track.times[i] - held_before;
        // the gap at local parameter u of this interval
        let gap = |u: f64| {
            let along = match piece {
                Piece::Line(..) => whole * u,
                Piece::Hermite(_) => sign(i) * piece.length_to(u),
            };
            let t = (start + u * dt - t0) / duration;
            (travelled + along) / length - ease(t)
        };
        let w = dt / duration;
        let parts = ((w / EASE_ERR_MAX_STEP).ceil() as usize).clamp(1, CUBIC_SAMPLES_PER_INTERVAL);
        worst = worst.max(worst_gap(gap, parts));
        travelled += whole;
    }
    Some(worst)
}
