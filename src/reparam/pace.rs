//! The `pace` pass (`--speed`, `--duration`): the output time range of
//! each piece of a channel. Under a speed V a piece's motion takes its
//! length / V; under a duration T the pieces' motion shares T less every
//! hold in proportion to their lengths (one speed throughout). The first
//! piece keeps its start time, each later one starts where the one
//! before ends, and holds (and pieces that stand still) keep their
//! durations. Without either, every piece keeps its own times.

use super::report::{Hint, Reason};
use super::retime::{retime, Piece, Warped};
use super::select::{Leave, Selected};
use super::Options;
use crate::emit::grid_keys;
use crate::retime::{TimeWarp, WarpError};
use crate::track::{Interpolation, Track};

/// Why a channel cannot be paced.
pub(super) enum Unpaced {
    /// It is left (the holds take the whole duration, or the keys would
    /// pass `--max-keys`).
    Leave(Leave),
    /// The pace itself is not a positive, finite time.
    Warp(WarpError),
}

/// True when `opts` sets a pace.
pub(super) fn is_paced(opts: &Options) -> bool {
    opts.speed.is_some() || opts.duration.is_some()
}

/// The output start of each piece of `sel` (its warp, if it moves, in
/// `warps`), each warp re-paced for `opts` (see the module docs).
pub(super) fn pace(
    sel: &Selected<'_>,
    warps: &mut [Warped],
    opts: &Options,
) -> Result<Vec<f64>, Unpaced> {
    let own_start = |j: usize| sel.track.times[sel.ranges[j].start];
    if !is_paced(opts) {
        return Ok((0..warps.len()).map(own_start).collect());
    }
    let span = |j: usize| {
        let r = &sel.ranges[j];
        sel.track.times[r.end - 1] - sel.track.times[r.start]
    };
    let length: f64 = warps.iter().flatten().map(|(w, _)| w.length()).sum();
    let held: f64 = (0..warps.len())
        .map(|j| {
            warps[j]
                .as_ref()
                .map_or_else(|| span(j), |(w, _)| w.hold_time())
        })
        .sum();
    // the motion's share of the whole: seconds per scene unit
    let per_unit = match (opts.speed, opts.duration) {
        (Some(v), _) => 1.0 / v,
        (None, Some(t)) if !(t.is_finite() && t > 0.0) => {
            return Err(Unpaced::Warp(WarpError::Pace(t)))
        }
        (None, Some(t)) if t <= held => {
            let note = format!(
                "its holds take {held:.4} s, all of the {t} s asked for: no time is left for the motion; left as it is"
            );
            return Err(Unpaced::Leave(Leave {
                reason: Reason::Fault,
                note,
                hint: None,
            }));
        }
        (None, Some(t)) => (t - held) / length,
        (None, None) => unreachable!("paced"),
    };
    let mut starts = Vec::with_capacity(warps.len());
    let mut at = own_start(0);
    let mut planned = 0.0;
    for (j, slot) in warps.iter_mut().enumerate() {
        starts.push(at);
        let end = match slot.take() {
            Some((w, cusps)) => {
                let moving = w.length() * per_unit;
                let w = w.paced(at, moving).map_err(Unpaced::Warp)?;
                let end = w.domain().1;
                *slot = Some((w, cusps));
                end
            }
            None => at + span(j),
        };
        planned += grid_keys(opts.timing, end - at) + sel.ranges[j].len() as f64;
        at = end;
    }
    if planned > opts.max_keys as f64 {
        let note = format!(
            "would take about {planned:.3e} keys over its {:.3e} s at this pace, more than the limit of {} keys per channel; left as it is",
            at - starts[0],
            opts.max_keys
        );
        return Err(Unpaced::Leave(Leave {
            reason: Reason::Fault,
            note,
            hint: Some(Hint::MaxKeys),
        }));
    }
    Ok(starts)
}

/// The note of a paced channel whose end moved (`input`: its keys,
/// `out`: the new ones): what it asked for and where it now ends.
pub(super) fn note(input: &Track, out: &Track, opts: &Options) -> Option<String> {
    let ((_, was), (_, now)) = (input.time_range()?, out.time_range()?);
    if !is_paced(opts) {
        return None;
    }
    let asked = match (opts.speed, opts.duration) {
        (Some(v), _) => format!("at {v} units/s"),
        (None, Some(t)) => format!("over {t} s"),
        (None, None) => return None,
    };
    let moved = if now == was {
        "its end is where it was".to_string()
    } else {
        format!("it now ends at {now:.4} s, not {was:.4} s, so the clip's length changed; the animation's channels that do not move with it keep their times")
    };
    Some(format!("paced {asked}: {moved}"))
}

/// The played length of LINEAR keys `out`: the sum of their chords,
/// scene units.
fn chords(out: &Track) -> f64 {
    let points = out.points().unwrap_or_default();
    points.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

/// One piece re-timed ([`retime`]) from output time `start`. Under a
/// speed with LINEAR output its moving time is then set from its played
/// length (chords run a little inside the curve: up to h²κ²/24 of it)
/// and it is re-timed again, up to [`PACE_TRIES`] times (new key times
/// move the chords), keeping the piece that plays closest to the speed.
pub(super) fn retime_paced(input: &Track, warped: Warped, start: f64, opts: &Options) -> Piece {
    let linear = opts.emit != Interpolation::CubicSpline;
    let (Some(v), Some((warp, cusps))) = (opts.speed.filter(|_| linear), warped.as_ref()) else {
        return retime(input, warped, start, opts);
    };
    let cusps = *cusps;
    let again = |w: &TimeWarp, moving: f64| w.clone().paced(start, moving).ok();
    let Some(warp) = again(warp, warp.moving_time()) else {
        return retime(input, warped, start, opts);
    };
    if warp.backs_up() {
        return retime(input, Some((warp, cusps)), start, opts);
    }
    // close enough: a hundredth of the speed target
    let close = opts.targets.linear_speed / 100.0;
    let mut moving = warp.moving_time();
    let mut best: Option<(f64, Piece)> = None;
    for _ in 0..PACE_TRIES {
        let Some(w) = again(&warp, moving) else {
            break;
        };
        let piece = retime(input, Some((w, cusps)), start, opts);
        // the moving time at which these chords play at v
        let played = chords(&piece.out) / v;
        let off = (played / moving - 1.0).abs();
        if best.as_ref().is_none_or(|(b, _)| off < *b) {
            best = Some((off, piece));
        }
        if off <= close || played == moving {
            break;
        }
        moving = played;
    }
    match best {
        Some((_, piece)) => piece,
        None => retime(input, Some((warp, cusps)), start, opts),
    }
}

/// Emissions of a paced LINEAR piece at most: the first, and re-timings
/// from its played length until it plays at the speed (a moved key grid
/// moves the chords by about 1e-4 of the length; each try shrinks that).
const PACE_TRIES: usize = 4;
