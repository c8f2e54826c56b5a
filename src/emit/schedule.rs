//! The output key times: the grid of `--fps` / `--samples`, break times
//! merged into it, and the keys the ease refinement adds where the ease
//! bends too fast for the key rate (the ease refinement tolerance of [`Targets`]).
//!
//! With `--fps F` keys fall at exact multiples of `1/F` from the first key
//! time, plus the exact last key time (a grid key closer than
//! [`END_GAP_STEPS`] of a frame to the end is left out); with
//! `--samples N` at `N` evenly spaced times. Grid keys closer than
//! [`BREAK_GAP_STEPS`] of a frame to a merged break time are left out.
//! Times are rounded to f32 before anything else is computed from them.

use super::Timing;
use crate::numeric::f32::f32_round;
use crate::retime::TimeWarp;
use crate::targets::Targets;

/// A grid key closer than this many grid steps to the end is left out
/// (dimensionless; no interval is shorter than half a frame).
const END_GAP_STEPS: f64 = 0.5;

/// A grid key closer than this many grid steps to a merged break time is
/// left out (dimensionless).
const BREAK_GAP_STEPS: f64 = 0.25;

/// Interior points per interval at which the ease refinement compares the
/// eased distance with its interpolation.
const EASE_CHECK_POINTS: usize = 7;

/// Deepest bisection of one grid interval by the ease refinement (2⁻³⁰ of
/// a frame is below f32 time resolution for any clip).
const EASE_REFINE_DEPTH: usize = 30;

/// The spacing of the output grid of `timing` over `warp`'s domain, seconds.
pub(super) fn grid_step(warp: &TimeWarp, timing: Timing) -> f64 {
    let (t0, t1) = warp.domain();
    match timing {
        Timing::Fps(fps) | Timing::AutoFps(fps) => 1.0 / fps,
        Timing::Samples(n) => (t1 - t0) / (n.max(2) - 1) as f64,
        // no grid: one interval
        Timing::Tolerance(_) | Timing::RelativeTolerance(_) => t1 - t0,
    }
}

/// The grid of `timing` over `warp`'s domain with the sorted output times
/// `breaks` merged in (grid keys within [`BREAK_GAP_STEPS`] of them left
/// out), rounded to f32 and strictly increasing.
pub(super) fn merge_keys(warp: &TimeWarp, timing: Timing, breaks: &[f64]) -> Vec<f64> {
    let (t0, t1) = warp.domain();
    let duration = t1 - t0;
    let step = grid_step(warp, timing);
    let mut grid = match timing {
        Timing::Fps(fps) | Timing::AutoFps(fps) => {
            let count = (duration * fps).floor() as usize;
            let mut g: Vec<f64> = (0..=count)
                .map(|k| t0 + k as f64 * step)
                .filter(|&t| t <= t1 - END_GAP_STEPS * step)
                .collect();
            if g.is_empty() {
                g.push(t0);
            }
            g
        }
        Timing::Samples(n) => (0..n.max(2) - 1).map(|k| t0 + k as f64 * step).collect(),
        Timing::Tolerance(_) | Timing::RelativeTolerance(_) => vec![t0],
    };
    grid.push(t1);
    if !breaks.is_empty() {
        let last = grid.len() - 1;
        let mut kept: Vec<f64> = grid
            .iter()
            .enumerate()
            .filter(|&(i, &t)| i == 0 || i == last || !near(breaks, t, BREAK_GAP_STEPS * step))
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

/// True when sorted `sorted` has a value within `tol` of `x` (binary search).
pub(super) fn near(sorted: &[f64], x: f64, tol: f64) -> bool {
    let i = sorted.partition_point(|&v| v < x);
    (i < sorted.len() && sorted[i] - x < tol) || (i > 0 && x - sorted[i - 1] < tol)
}

/// The inner times of an output grid with keys added where the ease bends
/// too fast for the key rate (see the ease refinement tolerance of [`Targets`]), and for each time
/// its local spacing over the grid step: 1 for the grid's own keys, the
/// half-width of the interval it split for an added key.
pub(super) struct Refined {
    /// The inner output times (f32, increasing), seconds.
    pub times: Vec<f64>,
    /// Each time's local spacing over the grid step (dimensionless).
    pub scale: Vec<f64>,
}

impl Refined {
    /// The inner times of `grid` (both ends included) as they are, each
    /// at the grid's own spacing.
    pub(super) fn unrefined(grid: &[f64]) -> Refined {
        let inner = &grid[1..grid.len() - 1];
        Refined {
            times: inner.to_vec(),
            scale: vec![1.0; inner.len()],
        }
    }

    /// The local grid spacing at output time `tau` (`step`: the grid's own,
    /// seconds): finer where the ease refinement added keys.
    pub(super) fn spacing_at(&self, tau: f64, step: f64) -> f64 {
        let at = self
            .times
            .partition_point(|&x| x < tau)
            .min(self.scale.len().saturating_sub(1));
        step * self.scale.get(at).copied().unwrap_or(1.0)
    }
}

/// The LINEAR key schedule of `timing` over `warp`'s domain: the inner
/// grid times (with `--fps` refined for the ease, at most `max_keys` in
/// all; `--samples` asks for its count) and the grid spacing, seconds.
pub(super) fn linear_grid(
    warp: &TimeWarp,
    (timing, max_keys): (Timing, usize),
    targets: &Targets,
) -> (Refined, f64) {
    let step = grid_step(warp, timing);
    let grid = merge_keys(warp, timing, &[]);
    let grid = match timing {
        Timing::Fps(_) | Timing::AutoFps(_) => {
            refine_for_ease(warp, (&grid, step), max_keys, targets)
        }
        _ => Refined::unrefined(&grid),
    };
    (grid, step)
}

/// The CUBICSPLINE key times of `timing` over `warp`'s domain, both ends
/// included: the grid with the sorted output times `breaks` merged in and,
/// with `--fps`, refined for the ease (at most `max_keys` in all).
pub(super) fn cubic_times(
    warp: &TimeWarp,
    (timing, max_keys): (Timing, usize),
    breaks: &[f64],
    targets: &Targets,
) -> Vec<f64> {
    let mut times = merge_keys(warp, timing, breaks);
    if let Timing::Fps(_) | Timing::AutoFps(_) = timing {
        let step = grid_step(warp, timing);
        let inner = refine_for_ease(warp, (&times, step), max_keys, targets).times;
        let (first, last) = (times[0], times[times.len() - 1]);
        times = std::iter::once(first)
            .chain(inner)
            .chain(std::iter::once(last))
            .collect();
    }
    times
}

/// How far `warp`'s eased distance strays from its straight interpolation
/// over an interval, judged by its pieces between the ends of holds (keys
/// anyway, where the distance has a kink: the motion stops).
struct Stray<'w> {
    warp: &'w TimeWarp,
    /// Output times of the ends of the holds, seconds.
    holds: Vec<f64>,
}

impl Stray<'_> {
    /// The largest stray over one piece from `a` to `b` (scene units).
    fn piece(&self, a: f64, b: f64) -> f64 {
        let warp = self.warp;
        let (sa, sb) = (warp.distance(a), warp.distance(b));
        (1..=EASE_CHECK_POINTS)
            .map(|k| {
                let u = k as f64 / (EASE_CHECK_POINTS + 1) as f64;
                (sa + (sb - sa) * u - warp.distance(a + (b - a) * u)).abs()
            })
            .fold(0.0, f64::max)
    }

    /// The largest stray over the interval from `a` to `b` (scene units).
    fn over(&self, a: f64, b: f64) -> f64 {
        let mut from = a;
        let mut worst = 0.0f64;
        for &h in self.holds.iter().filter(|&&h| h > a && h < b) {
            worst = worst.max(self.piece(from, h));
            from = h;
        }
        worst.max(self.piece(from, b))
    }
}

/// The recursive bisection of the ease refinement, collecting the added
/// keys and the grid's own in `out`.
struct Bisection<'s, 'w> {
    stray: &'s Stray<'w>,
    /// Largest stray (scene units).
    tol: f64,
    /// The grid spacing, seconds.
    step: f64,
    /// Keys that may still be added.
    spare: usize,
    out: Refined,
}

impl Bisection<'_, '_> {
    /// Splits the interval from `a` to `b` at its middle (rounded to f32)
    /// while it strays by more than `tol`, `depth` bisections deep.
    fn split(&mut self, a: f64, b: f64, depth: usize) {
        let mid = f32_round(0.5 * (a + b));
        if self.spare == 0
            || depth >= EASE_REFINE_DEPTH
            || mid <= a
            || mid >= b
            || self.stray.over(a, b) <= self.tol
        {
            return;
        }
        self.spare -= 1;
        self.split(a, mid, depth + 1);
        self.out.times.push(mid);
        self.out.scale.push(0.5 * (b - a) / self.step);
        self.split(mid, b, depth + 1);
    }
}

/// Refines `grid` (f32 output times, both ends included; `step` its
/// spacing, seconds) for `warp`'s ease: every interval whose eased
/// distance strays from the straight line between its ends (and the ends
/// of holds inside it, which are keys anyway) by more than
/// the ease refinement tolerance of [`Targets`] of the length is split at its middle (rounded to
/// f32), recursively, while the count stays within `budget`. Returns the
/// inner times (without the two ends).
///
/// Adaptive bisection, placing breaks where a function bends (de Boor,
/// *A Practical Guide to Splines*, ch. III): smooth eases at 30 fps and
/// more get no key, one whose speed is unbounded at a point (the circ
/// family) a graded run of keys there.
pub(super) fn refine_for_ease(
    warp: &TimeWarp,
    (grid, step): (&[f64], f64),
    budget: usize,
    targets: &Targets,
) -> Refined {
    if warp.is_constant_speed() {
        return Refined::unrefined(grid);
    }
    let n = grid.len();
    let stray = Stray {
        warp,
        holds: warp
            .holds()
            .iter()
            .flat_map(|h| [h.start, h.start + h.duration])
            .collect(),
    };
    let mut bisect = Bisection {
        stray: &stray,
        tol: targets.ease_refine() * warp.length(),
        step,
        spare: budget.saturating_sub(n),
        out: Refined {
            times: Vec::with_capacity(n),
            scale: Vec::with_capacity(n),
        },
    };
    for i in 0..n - 1 {
        if i > 0 {
            bisect.out.times.push(grid[i]);
            bisect.out.scale.push(1.0);
        }
        bisect.split(grid[i], grid[i + 1], 0);
    }
    bisect.out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arclen::{ArcLengthMap, ArcLengthOptions};
    use crate::curve::{CubicPath, Keys, SplineKind};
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
        let path = CubicPath::fit(&keys, &SplineKind::Linear).unwrap();
        let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
        let ease = crate::ease::EaseSpec::parse(ease)
            .unwrap()
            .build(None, false)
            .unwrap();
        let warp = TimeWarp::new(path, map, ease, Holds::Keep).unwrap();
        let timing = Timing::Fps(60.0);
        let grid = merge_keys(&warp, timing, &[]);
        let r = refine_for_ease(
            &warp,
            (&grid, grid_step(&warp, timing)),
            usize::MAX,
            &Targets::default(),
        );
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
        assert!(stray < 0.25 * Targets::default().ease_refine(), "{stray}");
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
            assert!(
                stray <= 2.0 * Targets::default().ease_refine(),
                "{ease}: {stray}"
            );
            assert_eq!(r.times.len(), r.scale.len());
        }
    }
}
