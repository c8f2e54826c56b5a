//! What re-timing one translation track gave, as types the passes hand on
//! ([`Outcome`]), and the report built from it once, at the end.

use super::measure::Measured;
use super::report::{ChannelReport, Miss, MissCause, Reason, Status};
use super::select::Leave;
use crate::numeric::f32::f32_next;
use crate::retime::KeyTable;
use crate::siblings::warp_sibling;
use crate::track::{TargetPath, Track};

/// The clock of a channel of several pieces (or one whose descendants
/// follow it): each piece's table appended, the first entry after a jump
/// moved to the next f32 time; and the translation's key times.
#[derive(Debug, Clone, Default)]
pub(super) struct Clock {
    table: KeyTable,
    grid: Vec<f64>,
}

impl Clock {
    /// Appends one piece's `table` and `grid`.
    pub(super) fn extend(&mut self, table: &KeyTable, grid: &[f64]) {
        let jump = self.grid.last().copied();
        let bump = |t: f64| match jump {
            Some(j) if t <= j => f64::from(f32_next(j as f32, true)),
            _ => t,
        };
        for (&o, &p) in table.output().iter().zip(table.path()) {
            self.table.push(bump(o), p);
        }
        for &g in grid {
            let g = bump(g);
            if self.grid.last().is_none_or(|&l| g > l) {
                self.grid.push(g);
            }
        }
    }

    /// Re-times a follower's `track` (played as `target` says) by this
    /// clock.
    pub(super) fn warp(&self, track: &Track, target: Option<TargetPath>) -> Track {
        warp_sibling(track, target, &self.table, &self.grid)
    }
}

/// A track re-timed: its new keys and what was measured of them.
#[derive(Debug, Clone)]
pub(super) struct Retiming {
    /// The new keys.
    pub out: Track,
    /// The spline family fitted (its name).
    pub spline: &'static str,
    /// The fitted length, scene units.
    pub length: f64,
    /// The ease (canonical spec), `None` for a track that stands still.
    pub ease: Option<String>,
    /// The new keys' played measures.
    pub measured: Measured,
    /// Under a stated bound: the bound and path_err, scene units.
    pub tolerance: Option<f64>,
    pub path_err: Option<f64>,
    /// Remarks, in the order they are made.
    pub notes: Vec<String>,
    /// The targets missed, and their likely cause.
    pub missed: Vec<Miss>,
    pub cause: Option<MissCause>,
    /// The siblings re-timed by its clock.
    pub siblings: Vec<Track>,
    /// The clock its descendants follow, when asked for.
    pub clock: Option<Clock>,
    /// Under a pace: the output's duration, seconds.
    pub duration: Option<f64>,
    /// Under `--space world`: the new keys in world space (`out` holds
    /// them in the parent's).
    pub world_out: Option<Track>,
}

/// A track left as it is: why, and what was tried.
#[derive(Debug, Clone)]
pub(super) struct Left {
    pub leave: Leave,
    /// The cause of the shortfall, for a track left for no improvement.
    pub cause: Option<MissCause>,
    /// What a track left for no improvement was re-timed with.
    pub tried: Option<Tried>,
}

/// What a track left for no improvement was re-timed with.
#[derive(Debug, Clone)]
pub(super) struct Tried {
    pub spline: &'static str,
    pub length: f64,
    pub ease: Option<String>,
    pub ease_err_before: Option<f64>,
}

/// What re-timing one translation track gave.
#[derive(Debug, Clone)]
pub(super) enum Outcome {
    Retimed(Box<Retiming>),
    Left(Box<Left>),
}

impl Outcome {
    /// A track left before anything was computed.
    pub(super) fn left(leave: Leave) -> Outcome {
        Outcome::Left(Box::new(Left {
            leave,
            cause: None,
            tried: None,
        }))
    }

    /// Its misses (none when left).
    pub(super) fn missed(&self) -> &[Miss] {
        match self {
            Outcome::Retimed(r) => &r.missed,
            Outcome::Left(_) => &[],
        }
    }

    /// The cause of its misses, or of its being left for no improvement.
    pub(super) fn cause(&self) -> Option<MissCause> {
        match self {
            Outcome::Retimed(r) => r.cause,
            Outcome::Left(l) => l.cause,
        }
    }

    /// Why it was left, if it was.
    pub(super) fn reason(&self) -> Option<Reason> {
        match self {
            Outcome::Retimed(_) => None,
            Outcome::Left(l) => Some(l.leave.reason),
        }
    }
}

/// The bytes of `track`'s keys as f32 times and values.
pub(super) fn f32_bytes(track: &Track) -> usize {
    4 * (track.times.len() + track.values.len())
}

/// `base` (the report of the track before anything was done to it) with
/// what `outcome` says; the new keys and siblings stay with the outcome.
pub(super) fn report(mut rep: ChannelReport, outcome: &Outcome, warn: f64) -> ChannelReport {
    rep.path_dev_warn = warn;
    match outcome {
        Outcome::Retimed(r) => {
            rep.tolerance = r.tolerance;
            rep.path_err = r.path_err;
            rep.bytes_out = f32_bytes(&r.out);
            rep.spline = Some(r.spline.to_string());
            rep.length = Some(r.length);
            rep.status = Status::Retimed;
            rep.ease = r.ease.clone();
            rep.emit = Some(r.out.interpolation.as_gltf());
            rep.keys_out = r.out.len();
            rep.duration_after = r.duration;
            rep.speed_dev_after = r.measured.speed_dev;
            rep.moving_speed_dev_after = r.measured.moving;
            rep.hold_time = Some(r.measured.hold_time);
            rep.keys_off = r.measured.keys_off;
            rep.path_dev = r.measured.path_dev;
            rep.ease_err = r.measured.ease_err;
            rep.ease_err_before = r.measured.ease_err_before;
            rep.notes.extend(r.notes.iter().cloned());
            rep.missed = r.missed.clone();
            rep.miss_cause = r.cause;
        }
        Outcome::Left(l) => {
            if let Some(t) = &l.tried {
                rep.spline = Some(t.spline.to_string());
                rep.length = Some(t.length);
                rep.ease = t.ease.clone();
                rep.ease_err_before = t.ease_err_before;
            }
            rep.leave(l.leave.reason, l.leave.note.clone());
            rep.hint = l.leave.hint;
            rep.miss_cause = l.cause;
        }
    }
    rep
}
