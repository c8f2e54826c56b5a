//! Key emission: turn a [`TimeWarp`] into new translation keys that a glTF
//! player plays at the requested speed. The method (chord-equalized
//! LINEAR keys, Hermite CUBICSPLINE keys) is written up in docs/retiming.md.
//!
//! | stage | file | what it decides |
//! |---|---|---|
//! | schedule | `schedule.rs` | the output key times: the grid, break times, keys where the ease bends fast |
//! | anchors | `anchors.rs` | the fixed LINEAR keys: ends, corners, hold ends, apexes, knots |
//! | timing | `timing/` | the fixed keys' times, by one march shot for the chord ratio |
//! | stretches | `stretches/` | every key between two fixed keys, chord-equalized |
//! | chord | `chord.rs` | the point of the path at a given distance from a key |
//! | linear | `linear.rs` | runs the LINEAR stages and the knot rounds |
//! | reduce | `reduce.rs` | the fewest LINEAR keys within a tolerance |
//! | cubic | `cubic.rs` | CUBICSPLINE keys and tangents, refined where the speed strays |
//! | cusps | `cusps.rs` | near-cusps of a CUBICSPLINE input taken as corners |
//! | backtrack | `backtrack.rs` | keys of eases that leave the path's ends |
//! | quantize | `quantize.rs` | f32 rounding of a chain of keys that keeps chord lengths |
//! | shared | `shared.rs` | what the LINEAR stages share: the first ratio, the gap floor |
//!
//! Every tolerance comes from [`Targets`].

mod anchors;
mod backtrack;
mod chord;
mod cubic;
mod cusps;
mod linear;
mod quantize;
mod reduce;
mod schedule;
mod shared;
mod stretches;
mod timing;

use crate::curve::{CubicPath, Curve};
use crate::retime::TimeWarp;
use crate::targets::Targets;
use crate::track::{Interpolation, Track};

/// How the output key times are chosen: a rate or a count (`--fps`,
/// `--samples`), or as few keys as keep a stated bound (`--tolerance`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// Keys at multiples of 1/F seconds from the first key, plus the end.
    Fps(f64),
    /// [`Timing::Fps`], raised by [`reparam`](crate::reparam()) to 2F, 4F or
    /// 8F on a LINEAR channel that misses a target at F where more keys
    /// can help, or lowered to 2F/3, F/2 or F/3 where an f32 floor of its
    /// times or coordinates sets the miss (the default, at 30 keys/s).
    AutoFps(f64),
    /// This many evenly spaced keys (at least 2).
    Samples(usize),
    /// Keys where the path needs them: the played path stays within this
    /// distance of the fitted curve (scene units: the node's own, its
    /// parent's transform not applied), the speed targets held.
    Tolerance(f64),
    /// [`Timing::Tolerance`] as a fraction of the path's size (the
    /// diagonal of its keys' bounding box).
    RelativeTolerance(f64),
}

impl Default for Timing {
    fn default() -> Self {
        Timing::AutoFps(30.0)
    }
}

/// Emits the re-timed translation track for `path` under `warp`, with keys
/// on the grid of `timing` plus the warp's breakpoints (see the module
/// docs), f32-exact and strictly increasing as f32.
/// CUBICSPLINE for [`Interpolation::CubicSpline`], LINEAR otherwise, to
/// the default [`Targets`].
pub fn emit(path: &CubicPath, warp: &TimeWarp, timing: Timing, mode: Interpolation) -> Track {
    emit_keys(path, warp, timing, mode).0
}

/// [`emit`], with the path time at which each LINEAR key sits on the curve
/// (chord-equalized keys sit a little off the warp's original time for
/// their output time; `None` for CUBICSPLINE, whose keys follow the warp).
pub(crate) fn emit_keys(
    path: &CubicPath,
    warp: &TimeWarp,
    timing: Timing,
    mode: Interpolation,
) -> (Track, Option<Vec<f64>>) {
    emit_keys_within(path, warp, (timing, mode, usize::MAX), &Targets::default())
}

/// [`emit_keys`] to `targets`, with the keys that refinement adds (where
/// the ease bends too fast for the key rate, and CUBICSPLINE's splits)
/// stopped once the track would hold `max_keys`: the grid itself is the
/// caller's to bound.
pub(crate) fn emit_keys_within(
    path: &CubicPath,
    warp: &TimeWarp,
    (timing, mode, max_keys): (Timing, Interpolation, usize),
    targets: &Targets,
) -> (Track, Option<Vec<f64>>) {
    let cubic = mode == Interpolation::CubicSpline;
    if warp.backs_up() {
        return backtrack::emit_backtrack(path, warp, (timing, cubic, max_keys), targets);
    }
    match (cubic, tolerance(path, timing)) {
        (false, Some(tol)) => {
            let (track, path_times) = reduce::emit_reduced(path, warp, (tol, max_keys), targets);
            (track, Some(path_times))
        }
        (false, None) => {
            let (track, path_times) = linear::emit_linear(path, warp, (timing, max_keys), targets);
            (track, Some(path_times))
        }
        (true, _) => (
            cubic::emit_cubic(path, warp, (timing, max_keys), targets),
            None,
        ),
    }
}

/// path_err of a CUBICSPLINE `track` emitted from `path` under `warp`
/// with the stated bound `limit` (scene units): an upper bound on the
/// played path's distance from the curve, decided against `limit`.
pub(crate) fn cubic_path_err(path: &CubicPath, warp: &TimeWarp, track: &Track, limit: f64) -> f64 {
    cubic::played_bound(path, warp, track, limit)
}

pub(crate) use backtrack::backtrack_path_err;
pub(crate) use cusps::corner_cusps;

/// A frame's travel at the mean speed (scene units) over a path of
/// `length` (scene units) played in `duration` seconds, under a key rate
/// or count; `None` under a stated bound.
pub(crate) fn frame_travel(length: f64, duration: f64, timing: Timing) -> Option<f64> {
    let frames = match timing {
        Timing::Fps(f) | Timing::AutoFps(f) => duration * f,
        Timing::Samples(n) => (n.max(2) - 1) as f64,
        Timing::Tolerance(_) | Timing::RelativeTolerance(_) => return None,
    };
    (frames > 0.0).then(|| length / frames)
}

/// The bound of `timing` for `path` in scene units, if it states one.
pub(crate) fn tolerance(path: &CubicPath, timing: Timing) -> Option<f64> {
    match timing {
        Timing::Tolerance(d) => Some(d),
        Timing::RelativeTolerance(f) => Some(f * size(path)),
        Timing::Fps(_) | Timing::AutoFps(_) | Timing::Samples(_) => None,
    }
}

/// The diagonal of the bounding box of `path`'s knot points, scene units.
fn size(path: &CubicPath) -> f64 {
    let points = path
        .segments()
        .iter()
        .map(|s| s.coeffs[0])
        .chain(std::iter::once(path.position(path.domain().1)));
    let (lo, hi) = points.fold(
        (
            glam::DVec3::splat(f64::INFINITY),
            glam::DVec3::splat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    (hi - lo).length()
}

/// The keys the grid of `timing` holds over a clip of `duration` seconds,
/// before any is added (an upper bound, as f64: a hostile clip may span
/// 1e30 s).
pub(crate) fn grid_keys(timing: Timing, duration: f64) -> f64 {
    match timing {
        Timing::Fps(fps) | Timing::AutoFps(fps) => (duration * fps).floor() + 2.0,
        Timing::Samples(n) => n as f64,
        // as many as the path needs, stopped at the limit by emission
        Timing::Tolerance(_) | Timing::RelativeTolerance(_) => 2.0,
    }
}
