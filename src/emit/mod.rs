//! Key emission: turn a [`TimeWarp`] into new translation keys that a glTF
//! player plays at the requested speed.
//!
//! # Key times
//!
//! With `--fps F` keys fall at exact multiples of `1/F` from the first key
//! time, plus the exact last key time (a grid key closer than half a frame
//! to the end is left out, so no interval is shorter than half a frame);
//! with `--samples N` at `N` evenly spaced times. Keys are added where holds
//! begin and end and where the path turns a corner; with CUBICSPLINE output
//! also where the path passes each input key (the fitted curve is only C1
//! or G1 there, and one Hermite across such a key cannot keep the speed),
//! with LINEAR output where a chord would cut across an input key (see
//! `linear`).
//! Grid keys closer than a quarter frame to those are left out (LINEAR:
//! about a third of a frame, see `march`). Times are
//! rounded to f32 *before* anything else is computed from them, so the
//! speeds below hold for the times a player reads.
//!
//! # LINEAR: chord-equalized sampling
//!
//! A player moves along the straight chord between two keys at constant
//! speed `|Q₁ − Q₀| / Δτ`. Sampling the curve at equal *arcs* would leave a
//! speed error of the order of the chord/arc ratio spread (≈ 3e-3 at 30 fps
//! on curved paths). Instead the keys `Q_k` are placed on the curve so that
//! consecutive *chords* are proportional to the target distance covered in
//! each interval: `|Q_{k+1} − Q_k| = ρ · Δσ_k`, with one ratio `ρ`
//! (polyline length over arc length, just below 1) for the whole channel.
//! Keys are *marched* along the curve, one chord at a time, and `ρ` is
//! found by shooting (`march`): the march also decides when corners, hold
//! ends and sharp-turn apexes are reached, from the polyline length up to
//! them, so the speed does not step there. Each stretch between two such
//! fixed keys is then placed again with the fixed keys' f32 times and its
//! own ratio (`chord`), which absorbs their rounding. See `linear` for the
//! details and the f32 limit on very short stretches late in long clips.
//!
//! # CUBICSPLINE
//!
//! Keys sit on the curve at the target arc length (`Q_k = P(s⁻¹(σ(τ_k)))`)
//! with tangents `T̂ · dσ/dτ` (unit tangent times the target speed, per
//! second as glTF requires), so the Hermite a player evaluates matches the
//! re-timed curve's position and velocity at every key. In- and
//! out-tangents differ only where the target speed is one-sided (the ends
//! of a hold).

mod chord;
mod cubic;
mod layout;
mod linear;
mod march;

pub use chord::{CHORD_REL_TOL, CLOSE_REL_TOL};
pub use cubic::{CUBIC_MIN_INTERVAL_S, CUBIC_REFINE_PASSES, CUBIC_SPEED_TOL};
pub use layout::REPAIR_REL;
pub use linear::{
    KNOT_OFF_REL, KNOT_ROUNDS, KNOT_SPACING_STEPS, KNOT_SPEED_GUARD, MIN_GAP_STEPS, SHARP_TURN_RAD,
};
pub use march::{FIXED_GAP_STEPS, MISS_ABSORB_REL, MISS_REL_TOL, STICKY_GAP_STEPS};

use crate::curve::CubicPath;
use crate::retime::TimeWarp;
use crate::track::Track;
use glam::DVec3;

/// Output key rate or count (`--fps` / `--samples`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// Keys at multiples of 1/F seconds from the first key, plus the end.
    Fps(f64),
    /// This many evenly spaced keys (at least 2).
    Samples(usize),
}

impl Default for Timing {
    fn default() -> Self {
        Timing::Fps(30.0)
    }
}

/// Output interpolation (`--emit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Emit {
    /// LINEAR keys, chord-equalized.
    #[default]
    Linear,
    /// CUBICSPLINE keys with tangents from the re-timed curve.
    Cubic,
}

impl std::str::FromStr for Emit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "linear" => Ok(Emit::Linear),
            "cubic" => Ok(Emit::Cubic),
            _ => Err(format!(
                "unknown emit mode '{s}' (expected linear or cubic)"
            )),
        }
    }
}

/// Rounds to the nearest f32, back in f64.
pub(crate) fn f32_round(x: f64) -> f64 {
    x as f32 as f64
}

pub(crate) fn f32_round3(p: DVec3) -> DVec3 {
    DVec3::new(f32_round(p.x), f32_round(p.y), f32_round(p.z))
}

/// The grid of `timing` over `warp`'s domain with the sorted output times
/// `breaks` merged in (grid keys within a quarter step of them left out),
/// rounded to f32 and strictly increasing.
pub(crate) fn merge_keys(warp: &TimeWarp<'_>, timing: Timing, breaks: &[f64]) -> Vec<f64> {
    let (t0, t1) = warp.domain();
    let duration = t1 - t0;
    let step = grid_step(warp, timing);
    let mut grid = match timing {
        Timing::Fps(fps) => {
            let count = (duration * fps).floor() as usize;
            let mut g: Vec<f64> = (0..=count)
                .map(|k| t0 + k as f64 * step)
                .filter(|&t| t <= t1 - 0.5 * step)
                .collect();
            if g.is_empty() {
                g.push(t0);
            }
            g
        }
        Timing::Samples(n) => (0..n.max(2) - 1).map(|k| t0 + k as f64 * step).collect(),
    };
    grid.push(t1);
    if !breaks.is_empty() {
        let last = grid.len() - 1;
        let mut kept: Vec<f64> = grid
            .iter()
            .enumerate()
            .filter(|&(i, &t)| i == 0 || i == last || !near(breaks, t, 0.25 * step))
            .map(|(_, &t)| t)
            .collect();
        kept.extend_from_slice(breaks);
        kept.sort_by(f64::total_cmp);
        grid = kept;
    }
    let mut out: Vec<f64> = Vec::with_capacity(grid.len());
    for t in grid {
        let r = f32_round(t);
        if out.last().is_none_or(|&p| r > p) {
            out.push(r);
        }
    }
    out
}

/// The spacing of the output grid of `timing` over `warp`'s domain, seconds.
pub(crate) fn grid_step(warp: &TimeWarp<'_>, timing: Timing) -> f64 {
    let (t0, t1) = warp.domain();
    match timing {
        Timing::Fps(fps) => 1.0 / fps,
        Timing::Samples(n) => (t1 - t0) / (n.max(2) - 1) as f64,
    }
}

/// True when sorted `sorted` has a value within `tol` of `x` (binary search).
pub(crate) fn near(sorted: &[f64], x: f64, tol: f64) -> bool {
    let i = sorted.partition_point(|&v| v < x);
    (i < sorted.len() && sorted[i] - x < tol) || (i > 0 && x - sorted[i - 1] < tol)
}

/// Emits the re-timed translation track for `path` under `warp`, with keys
/// on the grid of `timing` plus the warp's breakpoints (see the module
/// docs), f32-exact and strictly increasing as f32.
pub fn emit(path: &CubicPath, warp: &TimeWarp<'_>, timing: Timing, mode: Emit) -> Track {
    emit_keys(path, warp, timing, mode).0
}

/// [`emit`], with the path time at which each LINEAR key sits on the curve
/// (chord-equalized keys sit a little off the warp's original time for
/// their output time; `None` for CUBICSPLINE, whose keys follow the warp).
pub fn emit_keys(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    timing: Timing,
    mode: Emit,
) -> (Track, Option<Vec<f64>>) {
    match mode {
        Emit::Linear => {
            let (track, path_times) = linear::emit_linear(path, warp, timing);
            (track, Some(path_times))
        }
        Emit::Cubic => (cubic::emit_cubic(path, warp, timing), None),
    }
}
