//! The default key rate, raised where it cannot follow the path: a
//! channel keyed about as densely as a 30 keys/s output resamples its path
//! between the input keys and cuts their corners, and between tight turns
//! a stretch can be too short for its keys to be equalized; both miss the
//! targets by far more than f32 allows (speed up to 0.7 off, input keys up
//! to 9 % of the length off on random paths of 3 to 80 keys), and at twice
//! the rate or more most meet them. Under [`Timing::AutoFps`] such a
//! channel is keyed again at 2F, 4F and 8F, and the first rate that meets
//! every target is kept, else the one nearest to them. An explicit
//! `--fps` is never changed, nor the rate of CUBICSPLINE output.

use super::channel::{retime_once, Ask, Core, Origin};
use super::report::{ChannelReport, Miss, MissCause, Reason, Status};
use super::{Options, ReparamError};
use crate::emit::{Emit, Timing};
use crate::track::Track;

/// Factors the rate is raised by, in turn: up to 8×, where the output has
/// 32 keys per input key (the dense-input cause needs fewer than 4) and
/// every random path of the sweep that a higher rate helps is helped.
const RAISES: [f64; 3] = [2.0, 4.0, 8.0];

/// A speed miss counts as the f32 floor its cause names while it is within
/// this many times that floor (dimensionless): the floor is a bound on one
/// interval's rounding, and more keys only raise it.
const FLOOR_MARGIN: f64 = 10.0;

/// Re-times `track` as [`retime_once`] does, raising an
/// [`Timing::AutoFps`] rate where a higher one may meet the targets.
pub(super) fn retime_core(
    track: &Track,
    siblings: &[(&Track, bool)],
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
    rep: ChannelReport,
) -> Result<Core, ReparamError> {
    // CUBICSPLINE emission adds its own keys where the speed strays: on
    // the random sweep a higher rate met no target more, at 2.6× the time
    let (Timing::AutoFps(fps), Emit::Linear) = (opts.timing, opts.emit) else {
        return retime_once(track, siblings, opts, (origin, ask), rep);
    };
    let first = retime_once(track, siblings, opts, (origin, ask), rep.clone())?;
    if !worth_raising(&first.report) {
        return Ok(first);
    }
    let first_misses = shortfall_text(&first.report);
    let mut best = (fps, shortfall(&first.report), first);
    for factor in RAISES {
        let rate = fps * factor;
        let raised = Options {
            timing: Timing::Fps(rate),
            ..opts.clone()
        };
        let next = retime_once(track, siblings, &raised, (origin, ask), rep.clone())?;
        // past --max-keys (or another fault): no higher rate either
        if next.report.reason == Some(Reason::Fault) {
            break;
        }
        let score = shortfall(&next.report);
        if score < best.1 {
            best = (rate, score, next);
        }
        if best.1 <= 1.0 {
            break;
        }
    }
    let (rate, score, mut core) = best;
    if rate != fps {
        let rates: Vec<String> = RAISES.iter().map(|k| format!("{}", k * fps)).collect();
        let which = if score <= 1.0 {
            "the first that meets every target"
        } else {
            "the nearest to the targets"
        };
        core.report.notes.push(format!(
            "keyed at {rate} keys/s, not {fps}: of {} keys/s, {which}; at {fps} keys/s{first_misses}",
            rates.join(", ")
        ));
    }
    Ok(core)
}

/// Whether a higher rate may meet the targets that `rep` misses: its
/// input is too dense for the rate, or no cause is known, or it misses a
/// target that an f32 floor does not bound (keys_off, ease_err, or a
/// speed miss over [`FLOOR_MARGIN`] times the floor its cause names).
fn worth_raising(rep: &ChannelReport) -> bool {
    let beyond = |fraction: f64| {
        rep.missed.iter().any(|m| match *m {
            Miss::Speed { dev, .. } => dev > FLOOR_MARGIN * fraction,
            Miss::KeysOff { .. } | Miss::EaseErr { .. } => true,
            Miss::PathErr { .. } => false,
        })
    };
    let missed = rep.status != Status::Retimed || !rep.missed.is_empty();
    let left_for_nothing =
        rep.status != Status::Retimed && rep.reason != Some(Reason::NoImprovement);
    if !missed || left_for_nothing {
        return false;
    }
    match rep.miss_cause {
        None | Some(MissCause::DenseInput { .. }) => true,
        Some(MissCause::CoarseTimes { fraction, .. })
        | Some(MissCause::CoarseCoordinates { fraction, .. }) => {
            rep.status == Status::Retimed && beyond(fraction)
        }
        Some(MissCause::TightTurn) => false,
    }
}

/// How far a report is from its targets: the largest measure over its
/// target (at most 1 when every target is met), infinite when left.
fn shortfall(rep: &ChannelReport) -> f64 {
    if rep.status != Status::Retimed {
        return f64::INFINITY;
    }
    let ratio = |m: &Miss| match *m {
        Miss::Speed { dev, target } => dev / target,
        Miss::KeysOff { off, target } => off / target,
        Miss::EaseErr { err, target } => err / target,
        Miss::PathErr { err, target } => err / target,
    };
    rep.missed
        .iter()
        .map(ratio)
        .map(|r| if r.is_nan() { f64::INFINITY } else { r })
        .fold(1.0, f64::max)
}

/// What the first rate missed, for the note: its misses, or why it was
/// left.
fn shortfall_text(rep: &ChannelReport) -> String {
    if rep.status != Status::Retimed {
        let why = rep.notes.last().map_or("", String::as_str);
        let why = why.trim_end_matches("; left as it is");
        return format!(": {why}, so it would be left");
    }
    let misses: Vec<String> = rep.missed.iter().map(ToString::to_string).collect();
    format!(": {}", misses.join("; "))
}
