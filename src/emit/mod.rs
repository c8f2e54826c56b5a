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
//! `linear`), and with `--fps` where the ease bends too fast for the key
//! rate (`EASE_REFINE_TOL`).
//! Grid keys closer than a quarter frame to those are left out (LINEAR:
//! half a frame, see `march`). Times are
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
//! own ratio (`chord`), which absorbs their rounding. The keys are then
//! written in f32 so that the chords keep their lengths (`lattice`). See
//! `linear` for the details and the f32 limit on very short stretches
//! late in long clips.
//!
//! # CUBICSPLINE
//!
//! Keys sit on the curve at the target arc length (`Q_k = P(s⁻¹(σ(τ_k)))`)
//! with tangents `T̂ · dσ/dτ` (unit tangent times the target speed, per
//! second as glTF requires), so the Hermite a player evaluates matches the
//! re-timed curve's position and velocity at every key. In- and
//! out-tangents differ only where the target speed is one-sided (the ends
//! of a hold). The values are written in f32 along the chain as for
//! LINEAR, tangents to nearest, and the refinement judges the keys as
//! written, so the measures see what a player plays.

mod chord;
mod cubic;
mod lattice;
mod layout;
mod linear;
mod march;

use crate::curve::CubicPath;
use crate::retime::TimeWarp;
use crate::track::Track;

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

pub(crate) use crate::numeric::f32::{f32_next, f32_round, f32_round3, f32_ulp};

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

/// Largest distance, as a fraction of the path length, by which the
/// eased distance may stray from its straight interpolation between two
/// keys before the interval gets a key at its middle (dimensionless; a
/// sixteenth of the 1e-3 `ease_err` target). A player interpolates the
/// distance linearly between LINEAR keys, so this bounds the ease error
/// of the played motion, with room for the LINEAR march, which leaves out
/// a grid key next to a fixed key and so joins two intervals into one
/// (four times the stray of one where the ease bends smoothly): at 2.5e-4
/// one such joined interval at the end of ease-in-circ played 1.1e-3 off
/// on one of the benchmark generator's 2,500-key channels, and 6 of its
/// 200 channels were above 1e-3 under the circ eases at 60 fps (now none,
/// worst 4.5e-4). Smooth
/// eases at 30 fps and more stay far below it (ease-in-out-sine:
/// `E″·h²/8 ≈ 1e-5` at 60 fps over 4 s) and get no key, while an ease
/// whose speed is unbounded at a point (the circ
/// family: `E ≈ 1 − √(2(1 − t))` at its end) gets a graded run of keys
/// there (adaptive bisection: de Boor, *A Practical Guide to Splines*,
/// ch. III, on placing breaks where a function bends).
pub(crate) const EASE_REFINE_TOL: f64 = 6.25e-5;

/// Interior points per interval at which the ease refinement compares the
/// eased distance with its interpolation.
const EASE_CHECK_POINTS: usize = 7;

/// Deepest bisection of one grid interval by the ease refinement (2⁻³⁰ of
/// a frame is below f32 time resolution for any clip).
const EASE_REFINE_DEPTH: usize = 30;

/// The inner times of an output grid with keys added where the ease bends
/// too fast for the key rate (see [`EASE_REFINE_TOL`]), and for each time
/// its local spacing over the grid step: 1 for the grid's own keys, the
/// half-width of the interval it split for an added key.
pub(crate) struct Refined {
    /// The inner output times (f32, increasing), seconds.
    pub times: Vec<f64>,
    /// Each time's local spacing over the grid step (dimensionless).
    pub scale: Vec<f64>,
}

impl Refined {
    /// The inner times of `grid` (both ends included) as they are, each
    /// at the grid's own spacing.
    pub(crate) fn unrefined(grid: &[f64]) -> Refined {
        let inner = &grid[1..grid.len() - 1];
        Refined {
            times: inner.to_vec(),
            scale: vec![1.0; inner.len()],
        }
    }
}

/// Refines `grid` (f32 output times, both ends included; `step` its
/// spacing, seconds) for `warp`'s ease: every interval whose eased
/// distance strays from the straight line between its ends (and the ends
/// of holds inside it, which are keys anyway) by more than
/// [`EASE_REFINE_TOL`] of the length is split at its middle (rounded to
/// f32), recursively. Returns the inner times (without the two ends).
pub(crate) fn refine_for_ease(
    warp: &TimeWarp<'_>,
    grid: &[f64],
    step: f64,
    budget: usize,
) -> Refined {
    if warp.is_constant_speed() {
        return Refined::unrefined(grid);
    }
    let n = grid.len();
    let mut out = Refined {
        times: Vec::with_capacity(n),
        scale: Vec::with_capacity(n),
    };
    let tol = EASE_REFINE_TOL * warp.length();
    // the ends of holds are keys anyway, and the eased distance has a kink
    // there (the motion stops): an interval is judged by its pieces
    // between them
    let holds: Vec<f64> = warp
        .holds()
        .iter()
        .flat_map(|h| [h.start, h.start + h.duration])
        .collect();
    let piece = |a: f64, b: f64| {
        let (sa, sb) = (warp.distance(a), warp.distance(b));
        (1..=EASE_CHECK_POINTS)
            .map(|k| {
                let u = k as f64 / (EASE_CHECK_POINTS + 1) as f64;
                (sa + (sb - sa) * u - warp.distance(a + (b - a) * u)).abs()
            })
            .fold(0.0, f64::max)
    };
    let stray = |a: f64, b: f64| {
        let mut from = a;
        let mut worst = 0.0f64;
        for &h in holds.iter().filter(|&&h| h > a && h < b) {
            worst = worst.max(piece(from, h));
            from = h;
        }
        worst.max(piece(from, b))
    };
    // (added keys may not take the count past `budget`)
    let spare = budget.saturating_sub(n);
    fn split(
        (a, b): (f64, f64),
        (depth, spare): (usize, &mut usize),
        step: f64,
        stray: &dyn Fn(f64, f64) -> f64,
        tol: f64,
        out: &mut Refined,
    ) {
        let mid = f32_round(0.5 * (a + b));
        if *spare == 0 || depth >= EASE_REFINE_DEPTH || mid <= a || mid >= b || stray(a, b) <= tol {
            return;
        }
        *spare -= 1;
        split((a, mid), (depth + 1, spare), step, stray, tol, out);
        out.times.push(mid);
        out.scale.push(0.5 * (b - a) / step);
        split((mid, b), (depth + 1, spare), step, stray, tol, out);
    }
    let mut spare = spare;
    for i in 0..n - 1 {
        if i > 0 {
            out.times.push(grid[i]);
            out.scale.push(1.0);
        }
        split(
            (grid[i], grid[i + 1]),
            (0, &mut spare),
            step,
            &stray,
            tol,
            &mut out,
        );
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
pub(crate) fn emit_keys(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    timing: Timing,
    mode: Emit,
) -> (Track, Option<Vec<f64>>) {
    emit_keys_within(path, warp, timing, mode, usize::MAX)
}

/// [`emit_keys`] with the keys that refinement adds (where the ease bends
/// too fast for the key rate, and CUBICSPLINE's splits) stopped once the
/// track would hold `max_keys`: the grid itself is the caller's to bound.
pub(crate) fn emit_keys_within(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    timing: Timing,
    mode: Emit,
    max_keys: usize,
) -> (Track, Option<Vec<f64>>) {
    match mode {
        Emit::Linear => {
            let (track, path_times) = linear::emit_linear(path, warp, timing, max_keys);
            (track, Some(path_times))
        }
        Emit::Cubic => (cubic::emit_cubic(path, warp, timing, max_keys), None),
    }
}

/// The keys the grid of `timing` holds over a clip of `duration` seconds,
/// before any is added (an upper bound, as f64: a hostile clip may span
/// 1e30 s).
pub(crate) fn grid_keys(timing: Timing, duration: f64) -> f64 {
    match timing {
        Timing::Fps(fps) => (duration * fps).floor() + 2.0,
        Timing::Samples(n) => n as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arclen::{ArcLengthMap, ArcLengthOptions};
    use crate::curve::{fit, Keys, SplineKind};
    use crate::retime::Holds;
    use glam::DVec3;

    /// The inner grid at 60 fps of a 4 s straight line under `ease`,
    /// refined, with the refined times' largest stray from the straight
    /// interpolation (densely sampled, as a fraction of the length).
    fn refined(ease: &str) -> (Vec<f64>, Refined, f64) {
        refined_path(ease, &[0.0, 4.0], &[0.0, 10.0])
    }

    /// [`refined`] for a path along x through `xs` at `times`.
    fn refined_path(ease: &str, times: &[f64], xs: &[f64]) -> (Vec<f64>, Refined, f64) {
        let points: Vec<DVec3> = xs.iter().map(|&x| DVec3::new(x, 0.0, 0.0)).collect();
        let keys = Keys {
            times,
            points: &points,
            tangents: None,
        };
        let path = fit(&keys, &SplineKind::Linear).unwrap();
        let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
        let ease = crate::ease::parse(ease)
            .unwrap()
            .build(None, false)
            .unwrap();
        let warp = TimeWarp::new(&path, &map, &ease, Holds::Keep).unwrap();
        let timing = Timing::Fps(60.0);
        let grid = merge_keys(&warp, timing, &[]);
        let r = refine_for_ease(&warp, &grid, grid_step(&warp, timing), usize::MAX);
        let mut all = vec![grid[0]];
        all.extend_from_slice(&r.times);
        all.push(grid[grid.len() - 1]);
        // (the pieces between the ends of holds, which are keys anyway)
        for h in warp.holds() {
            all.extend([h.start, h.start + h.duration]);
        }
        all.sort_by(f64::total_cmp);
        let stray = all
            .windows(2)
            .map(|w| {
                let (sa, sb) = (warp.distance(w[0]), warp.distance(w[1]));
                (1..64)
                    .map(|k| {
                        let u = k as f64 / 64.0;
                        (sa + (sb - sa) * u - warp.distance(w[0] + (w[1] - w[0]) * u)).abs()
                    })
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
            / warp.length();
        (grid[1..grid.len() - 1].to_vec(), r, stray)
    }

    #[test]
    fn f32_next_steps_to_the_adjacent_f32() {
        for x in [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            3.5e-3,
            -250.75,
            1e30,
            f32::MIN_POSITIVE,
        ] {
            let (up, down) = (f32_next(x, true), f32_next(x, false));
            assert!(up > x && down < x, "{x}");
            assert_eq!(f32_next(up, false), if x == 0.0 { 0.0 } else { x });
            assert_eq!(f32_next(down, true), if x == 0.0 { 0.0 } else { x });
            // nothing lies between: the midpoint rounds to one of the two
            let mid = (f64::from(x) + f64::from(up)) / 2.0;
            assert!(mid as f32 == x || mid as f32 == up);
        }
        assert!(f32_next(f32::NAN, true).is_nan());
        assert_eq!(f32_next(f32::INFINITY, true), f32::INFINITY);
        assert_eq!(f32_next(f32::MAX, true), f32::INFINITY);
    }

    #[test]
    fn constant_speed_keeps_the_grid() {
        let (inner, r, stray) = refined("constant");
        assert_eq!(r.times, inner);
        assert!(r.scale.iter().all(|&s| s == 1.0));
        assert!(stray < 1e-12, "{stray}");
    }

    #[test]
    fn a_smooth_ease_at_60_fps_needs_no_key() {
        let (inner, r, stray) = refined("ease-in-out-sine");
        assert_eq!(r.times, inner);
        // closed form: |E″| ≤ π²/2, so a chord over h = 1/240 of the clip
        // strays at most π²h²/16
        let bound = std::f64::consts::PI.powi(2) / (16.0 * 240.0 * 240.0);
        assert!(stray <= bound * (1.0 + 1e-6), "{stray} > {bound}");
        assert!(stray > 0.9 * bound, "{stray} far below {bound}");
    }

    #[test]
    fn a_hold_adds_no_key_next_to_its_ends() {
        // the motion stops for 0.1 s at x = 4.5: the eased distance has a
        // kink at both ends of the hold, which are keys anyway
        let (inner, r, stray) = refined_path(
            "ease-in-out-sine",
            &[0.0, 1.5, 1.6, 4.0],
            &[0.0, 4.5, 4.5, 10.0],
        );
        assert_eq!(r.times, inner);
        // (the smooth ease's own stray, π²h²/16 = 1.1e-5)
        assert!(stray < 0.25 * EASE_REFINE_TOL, "{stray}");
    }

    #[test]
    fn unbounded_ease_speed_gets_graded_keys_where_it_is_unbounded() {
        for (ease, at) in [
            ("ease-in-circ", 4.0),
            ("ease-out-circ", 0.0),
            ("ease-in-out-circ", 2.0),
        ] {
            let (inner, r, stray) = refined(ease);
            let added: Vec<f64> = r
                .times
                .iter()
                .copied()
                .filter(|t| !inner.contains(t))
                .collect();
            eprintln!("{ease}: {} keys added, stray {stray:.3e}", added.len());
            // every grid key kept, the added ones strictly increasing f32
            assert!(inner.iter().all(|t| r.times.contains(t)));
            assert!(r.times.windows(2).all(|w| w[1] > w[0]));
            assert!(r.times.iter().all(|&t| f32_round(t) == t));
            // graded towards the point of unbounded speed: near
            // E ≈ 1 − √(2x) a chord of length h at x strays about
            // √2·h²/(32·x^{3/2}), under the tolerance beyond x ≈ 13
            // frames for h one frame (1/240 of the clip)
            assert!(!added.is_empty() && added.len() < 120, "{}", added.len());
            assert!(
                added.iter().all(|t| (t - at).abs() < 14.0 / 60.0),
                "{added:?}"
            );
            let nearest = added
                .iter()
                .map(|t| (t - at).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-4, "{ease}: nearest added key {nearest} s away");
            // the stray is what the 7-point check bounds, a little more
            // between its points
            assert!(stray <= 2.0 * EASE_REFINE_TOL, "{ease}: {stray}");
            assert_eq!(r.times.len(), r.scale.len());
        }
    }
}
