//! The `select` pass: what leaves a translation channel as it is before
//! anything is computed (STEP under `--spline auto`, a single key, a shared
//! sampler, zero length, jitter, more keys than `--max-keys` allows), and
//! for a channel that goes on, the track to re-time (doubled key times
//! merged), its spline, its pieces between cuts and whether it is a closed
//! loop.

use super::report::{Hint, Reason};
use super::{Options, SplineChoice};
use crate::curve::SplineKind;
use crate::emit::grid_keys;
use crate::numeric::f32::f32_ulp;
use crate::track::{Interpolation, Track};
use glam::DVec3;
use std::borrow::Cow;
use std::ops::Range;

/// Why a channel is left, with the note that says so and the option that
/// would re-time it.
#[derive(Debug, Clone)]
pub(super) struct Leave {
    pub reason: Reason,
    pub note: String,
    pub hint: Option<Hint>,
}

impl Leave {
    fn new(reason: Reason, note: impl Into<String>) -> Leave {
        Leave {
            reason,
            note: note.into(),
            hint: (reason == Reason::Step).then_some(Hint::Spline),
        }
    }
}

/// A channel that goes on to be re-timed.
pub(super) struct Selected<'t> {
    /// The track to re-time: the input, or a copy with doubled key times
    /// merged.
    pub track: Cow<'t, Track>,
    /// The note that says which doubled key times were merged.
    pub doubled: Option<String>,
    /// The spline family to fit.
    pub kind: SplineKind,
    /// The key ranges between cuts.
    pub ranges: Vec<Range<usize>>,
    /// Fitted as a closed loop.
    pub closed: bool,
}

impl Selected<'_> {
    /// The keys `r` of the track: the track itself when `r` holds them all
    /// (a channel without cuts is one piece; no copy), else a copy.
    pub(super) fn piece(&self, r: &Range<usize>) -> Cow<'_, Track> {
        range_of(&self.track, r.clone())
    }
}

/// The keys `r` of `track`: the track itself when `r` holds them all,
/// else a copy.
pub(super) fn range_of(track: &Track, r: Range<usize>) -> Cow<'_, Track> {
    if r.start == 0 && r.end == track.len() {
        Cow::Borrowed(track)
    } else {
        Cow::Owned(track.slice(r))
    }
}

/// The key ranges between jumps (a key repeating the previous key's
/// time starts a new range).
fn pieces(track: &Track) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in track.jumps() {
        out.push(start..k);
        start = k;
    }
    out.push(start..track.len());
    out
}

/// The note for a channel that moves within `floor` f32 steps (the
/// targets' jitter floor), `None` for one that moves more. The extent is
/// the largest side of the box holding its keys and, for CUBICSPLINE, the
/// Bézier control points of each interval (which hold the curve).
fn jitter(track: &Track, points: &[DVec3], floor: f64) -> Option<String> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut magnitude: f64 = 0.0;
    for p in points {
        (lo, hi) = (lo.min(*p), hi.max(*p));
        magnitude = magnitude.max(p.abs().max_element());
    }
    if let Some((ins, outs)) = track.tangents() {
        for k in 0..points.len().saturating_sub(1) {
            let dt = track.times[k + 1] - track.times[k];
            for c in [
                points[k] + outs[k] * dt / 3.0,
                points[k + 1] - ins[k + 1] * dt / 3.0,
            ] {
                (lo, hi) = (lo.min(c), hi.max(c));
            }
        }
    }
    let extent = (hi - lo).max_element();
    let step = f32_ulp(magnitude);
    let steps = extent / step;
    (extent > 0.0 && steps <= floor).then(|| {
        format!(
            "moves within {extent:.2e} ({steps:.0} f32 steps of {step:.2e} at coordinates near {magnitude:.2e}), less than the {floor:.0} steps below which motion is rounding noise; left as it is"
        )
    })
}

/// True when `track` is a closed loop: at least four keys, not all on
/// one point, the last within `floor` f32 steps of the first.
fn is_loop(track: &Track, floor: f64) -> bool {
    let Some(points) = track.points() else {
        return false;
    };
    let n = points.len();
    if n < 4 || track.interpolation == Interpolation::Step {
        return false;
    }
    let magnitude = points
        .iter()
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
    (points[n - 1] - points[0]).abs().max_element() <= floor * f32_ulp(magnitude)
}

/// The spline `opts` fits through `track`, or why a STEP channel is left.
fn spline(track: &Track, opts: &Options) -> Result<SplineKind, Leave> {
    match (&opts.spline, track.interpolation) {
        (SplineChoice::Kind(k), _) => Ok(k.clone()),
        (SplineChoice::Auto, Interpolation::CubicSpline) => Ok(SplineKind::Hermite),
        (SplineChoice::Auto, Interpolation::Linear) => Ok(SplineKind::ShapePreserving),
        (SplineChoice::Auto, Interpolation::Step) => {
            Err(Leave::new(Reason::Step, "STEP channel left alone"))
        }
    }
}

/// Leaves a channel whose keys would take more than `--max-keys` (a clip
/// of a few keys may span 1e30 s), before any is computed.
fn bounded(track: &Track, ranges: &[Range<usize>], opts: &Options) -> Result<(), Leave> {
    let planned: f64 = ranges
        .iter()
        .map(|r| {
            let (a, b) = (track.times[r.start], track.times[r.end - 1]);
            grid_keys(opts.timing, b - a) + r.len() as f64
        })
        .sum();
    if planned <= opts.max_keys as f64 {
        return Ok(());
    }
    let (t0, t1) = track.time_range().unwrap_or((0.0, 0.0));
    let note = format!(
        "would take about {planned:.3e} keys over its {:.3e} s, more than the limit of {} keys per channel; left as it is",
        t1 - t0,
        opts.max_keys
    );
    Err(Leave {
        reason: Reason::Fault,
        note,
        hint: Some(Hint::MaxKeys),
    })
}

/// Whether `track` (a translation; `shared`: its sampler drives another
/// channel too) is re-timed under `opts`, and how (see the module docs).
pub(super) fn select<'t>(
    track: &'t Track,
    opts: &Options,
    shared: bool,
) -> Result<Selected<'t>, Leave> {
    let kind = spline(track, opts)?;
    if track.len() < 2 {
        return Err(Leave::new(Reason::SingleKey, "a single key: left as it is"));
    }
    if shared {
        let note = "its sampler also drives another channel; left as it is";
        return Err(Leave::new(Reason::SharedSampler, note));
    }
    let Some(points) = track.points() else {
        let note = format!(
            "translation with {} components per key; left as it is",
            track.width
        );
        return Err(Leave::new(Reason::Fault, note));
    };
    if points.iter().all(|&p| p == points[0]) {
        let note = "zero length: the node never moves; left as it is";
        return Err(Leave::new(Reason::ZeroLength, note));
    }
    let floor = opts.targets.jitter_steps;
    if let Some(note) = jitter(track, &points, floor) {
        return Err(Leave::new(Reason::Jitter, note));
    }
    // (24 bytes a key: rebuilt for the miss causes, not held meanwhile)
    drop(points);
    let (track, doubled) = match super::doubled::merge_doubled(track, floor) {
        Some((t, note)) => (Cow::Owned(t), Some(note)),
        None => (Cow::Borrowed(track), None),
    };
    let ranges = pieces(&track);
    bounded(&track, &ranges, opts)?;
    let closed = ranges.len() == 1 && opts.loops && is_loop(&track, floor);
    Ok(Selected {
        track,
        doubled,
        kind,
        ranges,
        closed,
    })
}
