//! LINEAR emission: the driver that runs the LINEAR stages, and the rounds
//! that fix the input keys the polyline misses (knots).
//!
//! The fixed keys (`anchors`) are timed by one march over the whole
//! channel (`timing`): a fixed key is reached when the eased distance
//! reaches the polyline length up to it over the channel's ratio `ρ`, so
//! the speed does not step there (holds keep their durations). Their times
//! are rounded to f32, and each stretch between two of them is placed again
//! with its own ratio (`stretches`), which absorbs the rounding. Then every
//! input key the polyline misses by more than `KNOT_OFF_REL` of the length
//! becomes a fixed key where f32 allows ([`Job::knots_off_path`]), and all
//! is placed again, up to [`KNOT_ROUNDS`] times.
//!
//! Fixed key times are f32, so a stretch of duration `Δ` keeps a speed
//! error up to `ulp(τ)/(2Δ)` (e.g. 1.5e-4 for a 0.1 s stretch after
//! 256 s), except next to a sharp-turn apex, which moves along the curve
//! by a hair to absorb it (see `stretches`).

use super::anchors::{initial_fixed, round_times, with_knots, Fixed};
use super::schedule::{linear_grid, Refined};
use super::shared::FIXED_GAP_STEPS;
use super::stretches::{lay_out, Laid};
use super::timing::time_fixed;
use super::Timing;
use crate::curve::{CubicPath, Curve};
use crate::geometry::distance_to_segment;
use crate::numeric::f32::f32_ulp;
use crate::retime::TimeWarp;
use crate::targets::Targets;
use crate::track::{Interpolation, Track};

/// A grid key the march kept is still left out when the closing of the
/// march brings it within this many grid steps of a fixed key
/// (dimensionless): so short a chord would make its f32 rounding large.
const MIN_GAP_STEPS: f64 = 0.05;

/// A knot is fixed only this many local grid steps of output time from
/// every knot fixed before it (dimensionless: half a frame's chord, so
/// shorter where the ease moves faster than its mean).
const KNOT_SPACING_STEPS: f64 = 0.5;

/// Largest number of times the keys are placed again with more knots
/// fixed; the layout whose farthest knot is nearest is kept.
const KNOT_ROUNDS: usize = 3;

/// Emits LINEAR keys for `path` under `warp` (see the module docs), and
/// the path time at which each key sits.
pub(super) fn emit_linear(
    path: &CubicPath,
    warp: &TimeWarp,
    (timing, max_keys): (Timing, usize),
    targets: &Targets,
) -> (Track, Vec<f64>) {
    let base = initial_fixed(path, warp);
    let (grid, step) = linear_grid(warp, (timing, max_keys), targets);
    let job = Job {
        path,
        warp,
        grid: &grid,
        step,
        targets,
    };
    let tol = targets.knot_off() * warp.length();
    let taus = |f: &[Fixed]| -> Vec<f64> { f.iter().map(|f| f.base).collect() };
    let (first, err) = job.place_keys(base.clone());
    let mut off = job.knots_off_path(&first, &taus(&base), tol);
    // the layout with the nearest knots so far, and its worst knot
    let (mut laid, mut worst) = (first, off.worst);
    let mut knots: Vec<f64> = Vec::new();
    // more fixed keys must not make an interval's speed worse than before
    // and than the guard (with an ease, whose target is the distance, not
    // the speed, the eased one)
    let guard = targets.knot_guard(warp.is_constant_speed());
    for _ in 0..KNOT_ROUNDS {
        if off.far.is_empty() {
            break;
        }
        knots.extend_from_slice(&off.far);
        knots.sort_by(f64::total_cmp);
        knots.dedup();
        let fixed = with_knots(path, warp, &base, &knots);
        let (next, next_err) = job.place_keys(fixed.clone());
        if next_err > err.max(guard) {
            break;
        }
        // a fixed knot can cost a neighbouring knot its sharp-turn apex:
        // the next round fixes that one too, and the nearest layout wins
        off = job.knots_off_path(&next, &taus(&fixed), tol);
        if off.worst < worst {
            (laid, worst) = (next, off.worst);
        }
    }
    let track = Track {
        times: laid.times,
        width: 3,
        interpolation: Interpolation::Linear,
        values: laid.points.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
    };
    (track, laid.on_path)
}

/// One LINEAR emission: the path, its warp and the key schedule.
struct Job<'a> {
    path: &'a CubicPath,
    warp: &'a TimeWarp,
    /// The inner output times, with each one's local spacing.
    grid: &'a Refined,
    /// The grid spacing, seconds.
    step: f64,
    targets: &'a Targets,
}

/// How far the curve's inner knots are from the intervals of a layout
/// that play through them.
struct KnotsOff {
    /// Path times of the knots to fix: farther than the tolerance, taken
    /// farthest first, where [`Job::room_for_knot`] allows and
    /// [`KNOT_SPACING_STEPS`] from every knot taken before.
    far: Vec<f64>,
    /// The largest distance of any inner knot, scene units.
    worst: f64,
}

impl Job<'_> {
    /// Times the fixed keys by the march, rounds their times to f32 and
    /// lays out every key; returns the layout and its
    /// [`interval_speed_error`].
    fn place_keys(&self, mut fixed: Vec<Fixed>) -> (Laid, f64) {
        let (path, warp, grid, step) = (self.path, self.warp, self.grid, self.step);
        let (_, t1) = warp.domain();
        let timed = time_fixed(path, warp, (grid, step), &mut fixed, self.targets);
        round_times(&mut fixed, t1);
        // the march's key set: the grid keys it kept and the fixed keys (a
        // grid key the closing of the march brought within MIN_GAP_STEPS of
        // a fixed key is left out)
        let kept: Vec<(f64, f64, f64)> = timed
            .kept
            .iter()
            .map(|&i| {
                (
                    grid.times[i],
                    timed.path_times[i],
                    MIN_GAP_STEPS * step * grid.scale[i],
                )
            })
            .collect();
        let laid = lay_out(path, warp, (&kept, MIN_GAP_STEPS * step), fixed, timed.rho);
        let err = interval_speed_error(warp, &laid, timed.rho);
        (laid, err)
    }

    /// [`KnotsOff`] of `laid` for a tolerance `tol` (scene units), with the
    /// fixed keys at the sorted output times `fixed` (on the arc-length
    /// warp).
    fn knots_off_path(&self, laid: &Laid, fixed: &[f64], tol: f64) -> KnotsOff {
        let warp = self.warp;
        let (measured, worst) = self.measure_knots(laid, tol);
        let mean_speed = warp.length() / warp.moving_time();
        let mut taken: Vec<f64> = Vec::new();
        let mut far = Vec::new();
        for (_, t) in measured {
            let tau = warp.output_time(t);
            // the grid step where the knot is (finer where the ease
            // refinement added keys), and the spacing between knots in
            // proportion where the ease moves faster than its mean: there a
            // frame's chord is longer, and half a mean frame's chord is what
            // keeps the f32 rounding of an interval small
            let local = self.grid.spacing_at(tau, self.step);
            let pace = (mean_speed / warp.speed(tau)).min(1.0);
            let spacing = KNOT_SPACING_STEPS * local * pace;
            if !self.room_for_knot((t, tau), (local, pace), fixed) {
                continue;
            }
            if taken.iter().all(|&x| (x - tau).abs() >= spacing) {
                taken.push(tau);
                far.push(t);
            }
        }
        KnotsOff { far, worst }
    }

    /// (distance, path time) of the inner knots farther than `tol` from
    /// the interval of `laid` that plays through them, farthest first, and
    /// the largest distance of any (scene units).
    fn measure_knots(&self, laid: &Laid, tol: f64) -> (Vec<(f64, f64)>, f64) {
        let (on, pts) = (&laid.on_path, &laid.points);
        let (knots, segments) = (self.path.knots(), self.path.segments());
        // knot i is where segment i starts; both it and the keys' path
        // times increase, so one walk finds the interval that plays
        // through each
        let mut measured: Vec<(f64, f64)> = Vec::new();
        let mut worst = 0.0f64;
        let mut k = 0;
        for (i, &t) in knots
            .iter()
            .enumerate()
            .take(knots.len().saturating_sub(1))
            .skip(1)
        {
            while k < on.len() && on[k] <= t {
                k += 1;
            }
            if k == 0 || k >= on.len() {
                continue;
            }
            let d = distance_to_segment(segments[i].coeffs[0], pts[k - 1], pts[k]);
            worst = worst.max(d);
            if d > tol {
                measured.push((d, t));
            }
        }
        measured.sort_by(|a, b| b.0.total_cmp(&a.0));
        (measured, worst)
    }

    /// Whether the knot at path time `t` (output time `tau`, where the
    /// local grid step is `local` and the spacing factor `pace`) may be
    /// fixed: at least [`MIN_GAP_STEPS`] from every fixed key (`fixed`:
    /// their output times), and where the nearest rounding of an interval
    /// as short as the march leaves next to a fixed key
    /// ([`FIXED_GAP_STEPS`] of a frame, or the gap to it), `2·ulp(|p|)`
    /// over its chord, costs at most the knot candidate guard of [`Targets`] of speed.
    fn room_for_knot(
        &self,
        (t, tau): (f64, f64),
        (local, pace): (f64, f64),
        fixed: &[f64],
    ) -> bool {
        // output time to the nearest fixed key
        let i = fixed.partition_point(|&x| x < tau);
        let gap = [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|j| fixed.get(j))
            .map(|&x| (x - tau).abs())
            .fold(f64::INFINITY, f64::min);
        let ulp = f32_ulp(self.path.position(t).abs().max_element());
        let chord = (FIXED_GAP_STEPS * local).min(gap) * self.warp.speed(tau);
        !(2.0 * ulp > self.targets.knot_candidate_guard() * chord
            || gap < MIN_GAP_STEPS * local * pace)
    }
}

/// The largest speed error of one interval of `laid` against the eased
/// distance over its output times at ratio `rho` ([`Laid::sigma`]: holds
/// where the fixed keys put them; dimensionless; holds left out). A
/// stretch's own ratio and time mapping differ from these by a few 1e-5
/// at most, so this is a bound to compare layouts by, not the played
/// speed_dev. With an ease other than constant speed the error is
/// taken over the mean chord where the interval's own is shorter: there
/// the distance is the target, and an interval where the ease barely
/// moves (its chord a few f32 steps) moves the played distance by nothing.
fn interval_speed_error(warp: &TimeWarp, laid: &Laid, rho: f64) -> f64 {
    let sigma = &laid.sigma;
    let n = laid.times.len().max(2) - 1;
    let floor = if warp.is_constant_speed() {
        0.0
    } else {
        rho * warp.length() / n as f64
    };
    (1..laid.times.len())
        .filter_map(|k| {
            let want = rho * (sigma[k] - sigma[k - 1]);
            (want > 0.0).then(|| {
                ((laid.points[k] - laid.points[k - 1]).length() - want).abs() / want.max(floor)
            })
        })
        .fold(0.0, f64::max)
}
