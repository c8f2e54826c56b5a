//! The default key rate, raised where it cannot follow the input: a
//! channel keyed about as densely as a 30 keys/s output resamples its path
//! between the input keys, cuts their corners and misses the targets
//! (speed up to 0.5 off, input keys up to 9 % of the length off on random
//! paths of 3 to 80 keys); at twice the rate nearly all of them meet every
//! target. Under [`Timing::AutoFps`] such a channel is keyed again at 2F,
//! 4F and 8F, and the first rate that meets every target is kept, else the
//! one nearest to them. An explicit `--fps` is never changed.

use super::channel::{retime_once, Ask, Core, Origin};
use super::report::{ChannelReport, Miss, MissCause, Reason, Status};
use super::{Options, ReparamError};
use crate::emit::Timing;
use crate::track::Track;

/// Factors the rate is raised by, in turn: up to 8×, where the output has
/// 32 keys per input key (the dense-input cause needs fewer than 4) and
/// every random path of the sweep that a higher rate helps is helped.
const RAISES: [f64; 3] = [2.0, 4.0, 8.0];

/// Re-times `track` as [`retime_once`] does, raising an
/// [`Timing::AutoFps`] rate when the input is too dense for it.
pub(super) fn retime_core(
    track: &Track,
    siblings: &[(&Track, bool)],
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
    rep: ChannelReport,
) -> Result<Core, ReparamError> {
    let Timing::AutoFps(fps) = opts.timing else {
        return retime_once(track, siblings, opts, (origin, ask), rep);
    };
    let first = retime_once(track, siblings, opts, (origin, ask), rep.clone())?;
    if !matches!(first.report.miss_cause, Some(MissCause::DenseInput { .. })) {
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
    let (rate, _, mut core) = best;
    if rate != fps {
        let keys_in = core.report.keys_in;
        core.report.notes.push(format!(
            "keyed at {rate} keys/s, not {fps}: its {keys_in} input keys are too dense for {fps} keys/s to follow ({first_misses})"
        ));
    }
    Ok(core)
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
        return format!("at that rate {why}, so it would be left");
    }
    let misses: Vec<String> = rep.missed.iter().map(ToString::to_string).collect();
    format!("at that rate it {}", misses.join("; "))
}
