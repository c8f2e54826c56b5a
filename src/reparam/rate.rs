//! The search over a LINEAR channel's key rate under
//! [`Timing::AutoFps`]: raised to 2F, 4F and 8F where more keys can mend
//! a miss (dense input, tight turns), lowered to 2F/3, F/2 and F/3 where
//! an f32 floor of the key times or coordinates sets it; the first rate
//! that meets every target is kept, else the nearest. An explicit `--fps`
//! and CUBICSPLINE output keep their rate. Figures: docs/tuning.md.

use super::attempt::{attempt, Ask, Sibling};
use super::outcome::Outcome;
use super::report::{Miss, MissCause, Reason};
use super::retime::Origin;
use super::{Options, ReparamError};
use crate::emit::Timing;
use crate::track::{Interpolation, Track};

/// Factors the rate is raised by, in turn: up to 8×, where the output has
/// 32 keys per input key (the dense-input cause needs fewer than 4) and
/// every random path of the sweep that a higher rate helps is helped.
const RAISES: [f64; 3] = [2.0, 4.0, 8.0];

/// Factors the rate is lowered by, in turn, where an f32 floor makes it
/// miss: down to a third (10 keys/s from 30), where the floors are a
/// third; on the random sweep most such channels that meet the targets at
/// any rate do by then.
const LOWERS: [f64; 3] = [2.0 / 3.0, 0.5, 1.0 / 3.0];

/// A lower rate is tried only where its factor times the speed miss (over
/// its target) is at most this (dimensionless): the floor falls in
/// proportion, and 2 is above every such channel of the random sweep.
const LOWER_REACH: f64 = 2.0;

/// A lower rate's played path may stray from the keyed one by as much as
/// the first rate's, or by this fraction of the length (half the keys_off
/// target), whichever is more: fewer keys must not cut the path's corners
/// more than the first rate did.
const PATH_DEV_SLACK: f64 = 5e-5;

/// A speed miss counts as the f32 floor its cause names while it is within
/// this many times that floor (dimensionless): the floor is a bound on one
/// interval's rounding, and more keys only raise it.
const FLOOR_MARGIN: f64 = 10.0;

/// A translation track re-timed as [`attempt`] does, with an
/// [`Timing::AutoFps`] rate raised or lowered where another may meet the
/// targets (see the module docs); `before` is its input's moving
/// speed_dev.
pub(super) fn search(
    track: &Track,
    siblings: &[Sibling<'_>],
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
    before: Option<f64>,
) -> Result<Outcome, ReparamError> {
    // CUBICSPLINE emission adds its own keys where the speed strays: on
    // the random sweep a higher rate met no target more, at 2.6× the time
    let (Timing::AutoFps(fps), Interpolation::Linear) = (opts.timing, opts.emit) else {
        return attempt(track, siblings, opts, (origin, ask), before);
    };
    let first = attempt(track, siblings, opts, (origin, ask), before)?;
    let keyed_at = |rate: f64| {
        let at = Options {
            timing: Timing::Fps(rate),
            ..opts.clone()
        };
        attempt(track, siblings, &at, (origin, ask), before)
    };
    if worth_lowering(&first) {
        return lowered(keyed_at, (fps, first));
    }
    if !worth_raising(&first) {
        return Ok(first);
    }
    raised(keyed_at, (fps, first))
}

/// Keys the channel (`keyed_at` a rate) at `fps` times each of [`RAISES`]
/// in turn, for a channel that `first` (keyed at `fps`) shows a higher
/// rate may help, and keeps the first rate that meets every target, else
/// the one nearest to them; a note says which.
fn raised(
    keyed_at: impl Fn(f64) -> Result<Outcome, ReparamError>,
    (fps, first): (f64, Outcome),
) -> Result<Outcome, ReparamError> {
    let first_misses = shortfall_text(&first);
    let mut best = (fps, shortfall(&first), first);
    for factor in RAISES {
        let rate = fps * factor;
        let next = keyed_at(rate)?;
        // past --max-keys (or another fault): no higher rate either
        if next.reason() == Some(Reason::Fault) {
            break;
        }
        let score = shortfall(&next);
        if score < best.1 {
            best = (rate, score, next);
        }
        if best.1 <= 1.0 {
            break;
        }
    }
    let (rate, score, mut outcome) = best;
    if let (true, Outcome::Retimed(r)) = (rate != fps, &mut outcome) {
        let which = if score <= 1.0 {
            "the first that meets every target"
        } else {
            "the nearest to the targets"
        };
        r.notes.push(format!(
            "keyed at {rate} keys/s, not {fps}: of {} keys/s, {which}; at {fps} keys/s{first_misses}",
            rates(&RAISES, fps)
        ));
    }
    Ok(outcome)
}

/// `fps` times each of `factors`, as a list for a note.
fn rates(factors: &[f64], fps: f64) -> String {
    let rates: Vec<String> = factors.iter().map(|k| format!("{}", k * fps)).collect();
    rates.join(", ")
}

/// The share of a key interval that the f32 floor named by `cause` is,
/// if it names one.
fn floor_fraction(cause: Option<MissCause>) -> Option<f64> {
    match cause {
        Some(MissCause::CoarseTimes { fraction, .. })
        | Some(MissCause::CoarseCoordinates { fraction, .. }) => Some(fraction),
        _ => None,
    }
}

/// Keys the channel (`keyed_at` a rate) at `fps` times each of [`LOWERS`]
/// in turn, for a channel whose speed miss an f32 floor explains (`first`,
/// keyed at `fps`), and keeps the first rate that meets every target
/// without its played path straying farther from the keyed one
/// ([`PATH_DEV_SLACK`]); else `first`, once a rate plays no closer to
/// constant speed than the one before.
fn lowered(
    keyed_at: impl Fn(f64) -> Result<Outcome, ReparamError>,
    (fps, first): (f64, Outcome),
) -> Result<Outcome, ReparamError> {
    let Outcome::Retimed(at_first) = &first else {
        return Ok(first);
    };
    let stray = at_first
        .measured
        .path_dev
        .unwrap_or(0.0)
        .max(PATH_DEV_SLACK);
    // (the floor falls with the rate: a rate it cannot bring near the
    // target is not tried, nor, on a long clip far above it, any)
    let over = at_first.missed.iter().fold(0.0f64, |a, m| match *m {
        Miss::Speed { dev, target } => a.max(dev / target),
        _ => a,
    });
    let mut best = at_first.measured.moving.unwrap_or(f64::INFINITY);
    for factor in LOWERS {
        if over * factor > LOWER_REACH {
            continue;
        }
        let rate = fps * factor;
        let Outcome::Retimed(mut next) = keyed_at(rate)? else {
            // a rate that is left plays no closer: stop
            break;
        };
        if next.missed.is_empty() && next.measured.path_dev.is_some_and(|d| d <= stray) {
            next.notes.push(format!(
                "keyed at {rate} keys/s, not {fps}: of {} keys/s, the first that meets every target (longer key intervals lower the f32 floor); at {fps} keys/s{}",
                rates(&LOWERS, fps),
                shortfall_text(&first)
            ));
            return Ok(Outcome::Retimed(next));
        }
        // a rate that plays no closer to constant speed than a higher one
        // shows rounding noise, not the floor, setting the miss: stop
        match next.measured.moving {
            Some(dev) if dev < best => best = dev,
            _ => break,
        }
    }
    Ok(first)
}

/// Whether a lower rate may meet the targets that `outcome` misses: it misses
/// only on speed, within [`FLOOR_MARGIN`] of the f32 floor of times or
/// coordinates that its cause names, which longer intervals lower.
fn worth_lowering(outcome: &Outcome) -> bool {
    let Some(fraction) = floor_fraction(outcome.cause()) else {
        return false;
    };
    let missed = outcome.missed();
    matches!(outcome, Outcome::Retimed(_))
        && !missed.is_empty()
        && missed.iter().all(|m| match *m {
            Miss::Speed { dev, .. } => dev <= FLOOR_MARGIN * fraction,
            _ => false,
        })
}

/// Whether a higher rate may meet the targets that `outcome` misses: its
/// input is too dense for the rate, or no cause is known, or it misses a
/// target that an f32 floor does not bound (keys_off, ease_err, or a
/// speed miss over [`FLOOR_MARGIN`] times the floor its cause names).
fn worth_raising(outcome: &Outcome) -> bool {
    let retimed = matches!(outcome, Outcome::Retimed(_));
    let beyond = |fraction: f64| {
        outcome.missed().iter().any(|m| match *m {
            Miss::Speed { dev, .. } => dev > FLOOR_MARGIN * fraction,
            Miss::KeysOff { .. } | Miss::EaseErr { .. } => true,
            Miss::PathErr { .. } => false,
        })
    };
    let missed = !retimed || !outcome.missed().is_empty();
    let left_for_nothing = !retimed && outcome.reason() != Some(Reason::NoImprovement);
    if !missed || left_for_nothing {
        return false;
    }
    let cause = outcome.cause();
    match (cause, floor_fraction(cause)) {
        (None | Some(MissCause::DenseInput { .. }), _) => true,
        (_, Some(fraction)) => retimed && beyond(fraction),
        _ => false,
    }
}

/// How far an outcome is from its targets: the largest measure over its
/// target (at most 1 when every target is met), infinite when left.
fn shortfall(outcome: &Outcome) -> f64 {
    let Outcome::Retimed(r) = outcome else {
        return f64::INFINITY;
    };
    let ratio = |m: &Miss| match *m {
        Miss::Speed { dev, target } => dev / target,
        Miss::KeysOff { off, target } => off / target,
        Miss::EaseErr { err, target } => err / target,
        Miss::PathErr { err, target } => err / target,
    };
    r.missed
        .iter()
        .map(ratio)
        .map(|r| if r.is_nan() { f64::INFINITY } else { r })
        .fold(1.0, f64::max)
}

/// What the first rate missed, for the note: its misses, or why it was
/// left.
fn shortfall_text(outcome: &Outcome) -> String {
    match outcome {
        Outcome::Left(l) => {
            let why = l.leave.note.trim_end_matches("; left as it is");
            format!(": {why}, so it would be left")
        }
        Outcome::Retimed(r) => {
            let misses: Vec<String> = r.missed.iter().map(ToString::to_string).collect();
            format!(": {}", misses.join("; "))
        }
    }
}
