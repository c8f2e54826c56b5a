//! LINEAR emission: keys on the output grid, placed on the curve so that
//! the polyline a player draws moves at the requested speed.
//!
//! # Fixed keys and stretches
//!
//! Some keys sit at fixed points of the path: the ends, corners (where the
//! direction jumps), the two ends of every hold, the apex of every
//! sharp turn (two consecutive chords turning by more than
//! [`SHARP_TURN_RAD`]: the path bends within about one chord, and only a
//! key at the apex keeps the played path on it), and every input key the
//! polyline would otherwise miss by more than [`KNOT_OFF_REL`] of the
//! length (a chord cuts across a tight turn by its sagitta, curvature ×
//! chord² / 8), where the f32 rounding of the short intervals it brings
//! allows (see [`KNOT_SPACING_STEPS`], [`KNOT_CANDIDATE_GUARD`],
//! [`KNOT_SPEED_GUARD`]). Between two fixed keys lies a *stretch*: its
//! inner keys are at the output grid times and are
//! placed by [`super::chord::place`] so that every chord is `ρ_j·Δσ_k`.
//!
//! # Where the fixed keys go in time
//!
//! A fixed point's position is given, but its output time is not: the
//! played distance is the *polyline* length, which falls short of the arc
//! length by a different amount on every stretch (tight bends lose more).
//! If a corner kept the time at which the arc length reaches it, the
//! stretches around it would play at different ratios and the speed would
//! step there. So one march over the whole channel
//! ([`super::march::time_fixed`]) times every fixed key: it is reached
//! when the eased distance reaches the polyline length up to it over the
//! channel's ratio `ρ` (holds keep their durations). The fixed keys' times
//! are then rounded to f32, and each stretch is placed again with its own
//! ratio from the march's places; inside a stretch the ease keeps its
//! shape by mapping the stretch's time span affinely onto its span on the
//! arc-length warp (constant speed), or the eased distances at the keys'
//! own times affinely onto the stretch (other eases: where an ease's speed
//! is unbounded, a shift `δ` of the times would move a key by `√δ`).
//! Fixed key times are f32, so a stretch of duration `Δ`
//! keeps a speed error up to `ulp(τ)/(2Δ)` (e.g. 1.5e-4 for a 0.1 s
//! stretch after 256 s), except next to a sharp-turn apex, which moves
//! along the curve by a hair to absorb it (see the `layout` module).

use super::layout::{lay_out, Laid};
use super::march::{time_fixed, FIXED_GAP_STEPS};
use super::{
    f32_next, f32_round, f32_round3, f32_ulp, grid_step, merge_keys, refine_for_ease, Refined,
    Timing,
};
use crate::curve::{CubicPath, Curve};
use crate::geometry::distance_to_segment;
use crate::retime::TimeWarp;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Two consecutive chords turning by more than this angle mark a sharp
/// turn in LINEAR emission (radians; 0.5 rad ≈ 29°).
#[cfg(test)]
pub(crate) const SHARP_TURN_RAD: f64 = 0.5;

/// A grid key the march kept is still left out when the closing of the
/// march (see `march`) brings it within this many grid steps of a fixed
/// key (dimensionless): a chord that short would make the f32 rounding of
/// its end points a large fraction of it.
pub const MIN_GAP_STEPS: f64 = 0.05;

/// An input key (a knot of the curve) whose point the LINEAR polyline
/// would miss by more than this fraction of the path length becomes a
/// fixed key (dimensionless; half the `keys_off` target of 1e-4). On a
/// tight turn a grid chord cuts the corner by its sagitta, curvature ×
/// chord² / 8; densely keyed paths stay well below this and get no extra
/// keys (the benchmark's 10,000-key channels miss by at most 3.4e-5).
pub const KNOT_OFF_REL: f64 = 5e-5;

/// A knot is kept on the path only if it is at least this many grid steps
/// of output time from every knot kept before it (farthest first;
/// dimensionless: half a frame, the shortest interval the grid itself
/// leaves at the end), and [`MIN_GAP_STEPS`] from every fixed key; both
/// in the local grid step (finer where the ease refinement added keys),
/// and shorter in proportion where the ease moves faster than its mean
/// speed, so that the spacing is half a mean frame's chord (ease-in-circ
/// at 60 fps on a 200-key helix: its last 0.1 s moves at 30 to 90 times
/// the mean speed over input keys 3 to 5 ms of output time apart; with
/// [`KNOT_EASED_SPEED_GUARD`], keys_off went from 4.2e-4 to 5.8e-5).
/// Where the input is keyed more densely than that, the output resamples
/// it: fixed keys a fraction of a frame apart leave intervals whose f32
/// end points cost more speed than the sagitta costs the path (three knots
/// within one frame on one of the benchmark generator's 4,000-key channels
/// took it from 2.8e-5 to 2.5e-4).
pub const KNOT_SPACING_STEPS: f64 = 0.5;

/// The speed error a kept knot may cost (dimensionless; the 1e-4 LINEAR
/// speed target): a round of fixing knots that leaves some interval's
/// speed error, as laid out, above this and above what it was before is
/// dropped (which knots are tried at all is bounded by
/// [`KNOT_CANDIDATE_GUARD`]). It was
/// 5e-5, half the target, which refused the knots of ordinary small
/// props: a 0.78-unit path near coordinate 2, keyed 4 times over 2 s,
/// kept keys_off 6.9e-4 at 30 fps, now 0 (speed 8.0e-6 → 9.6e-6); over
/// 300 random small assets the channels with keys_off above 1e-4 went
/// from 28 to 19, and no speed rose above 1.1e-5 from it.
pub const KNOT_SPEED_GUARD: f64 = 1e-4;

/// A knot is tried only where `2·ulp(|p|)/chord`, the speed error that
/// nearest rounding of an interval as short as the march leaves next to a
/// fixed key ([`FIXED_GAP_STEPS`] of a frame) can cost, is at most this
/// (dimensionless). That bound is for nearest rounding; the chain rounding
/// of `lattice` leaves a fraction of it (6× less in its tests), and the
/// round is still measured against [`KNOT_SPEED_GUARD`]. It was
/// [`KNOT_SPEED_GUARD`] itself, which refused knots whose intervals would
/// have played well within the target: a 47-unit path near coordinate
/// 200, 5 keys over 3.7 s, kept keys_off 3.1e-4, now 0 (speed 9.7e-6 →
/// 8.2e-6). Over 300 random small assets, outputs with keys_off above
/// 1e-4 went from 12 to 7 at 30 fps, 14 to 2 under ease-in-out-circ at
/// 60 fps, 22 to 12 under ease-out-expo at 60 fps and 16 to 8 with
/// `--samples 50`; no output newly missed a target, and on the
/// benchmark's 1,400 channels no speed rose above 1e-4.
pub const KNOT_CANDIDATE_GUARD: f64 = 4e-4;

/// [`KNOT_SPEED_GUARD`] for a round of fixing knots under an ease other
/// than constant speed (dimensionless): there the target is the distance
/// (`ease_err` within 1e-3), and an interval whose chord is off by this
/// fraction of the mean chord moves the played distance by that over the
/// number of intervals, far less (ease-out-expo at 60 fps on the helix:
/// the first layout's worst interval is 4.9e-5 off, fixing 7 knots makes
/// it 7.5e-5 and takes keys_off from 1.5e-3 down). It was 1e-4, which
/// refused the round that fixes the knots of a 200-key helix under
/// ease-in-circ at 60 fps (its worst interval 2.2e-4 off) and left
/// keys_off at 4.2e-4; now 5.8e-5.
pub const KNOT_EASED_SPEED_GUARD: f64 = 1e-3;

/// Largest number of times the keys are placed again with more knots
/// fixed (a knot fixed moves its neighbours' chords a little, or takes
/// the place of the sharp-turn apex next to another knot, which can push
/// that knot over the line); the layout whose farthest knot is nearest
/// is kept.
pub const KNOT_ROUNDS: usize = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    /// First or last key of the channel.
    End,
    /// A corner of the path.
    Corner,
    /// The apex of a sharp turn: a point of the curve chosen by emission,
    /// which may move along the curve by a hair (see the `layout` module).
    Apex,
    /// The object stops here (a hold begins).
    HoldStart,
    /// The object starts again (a hold ends); `hold` is its duration.
    HoldEnd,
    /// The curve's point at an input key that the polyline would otherwise
    /// miss by more than [`KNOT_OFF_REL`] of the length.
    Knot,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Fixed {
    pub kind: Kind,
    /// Path (original) time, seconds.
    pub t: f64,
    /// Position as written (f32-exact).
    pub p: DVec3,
    /// Output time on the arc-length warp, seconds.
    pub base: f64,
    /// Output time of the key (f32-exact), seconds.
    pub tau: f64,
    /// Duration of the hold that ends here (hold ends only), seconds.
    pub hold: f64,
    /// Eased distance at which the march reaches the key (polyline length
    /// up to it over the ratio ρ), scene units.
    pub label: f64,
}

/// The fixed points of `warp`'s path: ends, corners and hold ends, sorted.
fn initial_fixed(path: &CubicPath, warp: &TimeWarp<'_>) -> Vec<Fixed> {
    let (t0, t1) = warp.domain();
    let at = |kind, t: f64, base: f64, hold| Fixed {
        kind,
        t,
        p: f32_round3(path.position(t)),
        base,
        tau: f32_round(base),
        hold,
        label: f64::NAN,
    };
    let mut out = vec![at(Kind::End, t0, t0, 0.0)];
    let holds = warp.holds();
    let mut h = 0;
    // (output time, path time) of the corners inside the domain; one that
    // lands on a hold's end, or on the corner before it, is that key
    let mut corners: Vec<(f64, f64)> = warp
        .corners()
        .iter()
        .map(|&t| (warp.output_time(t), t))
        .filter(|&(tau, _)| {
            tau > t0
                && tau < t1
                && !holds
                    .iter()
                    .any(|hd| tau == hd.start || tau == hd.start + hd.duration)
        })
        .collect();
    corners.dedup_by(|x, y| x.0 == y.0);
    let mut c = 0;
    loop {
        let next_hold = holds.get(h).map(|hd| hd.start);
        let next_corner = corners.get(c).map(|x| x.0);
        match (next_hold, next_corner) {
            (Some(hs), nc) if nc.is_none_or(|x| hs <= x) => {
                let hd = holds[h];
                if hd.start > t0 {
                    out.push(at(Kind::HoldStart, hd.original_start, hd.start, 0.0));
                }
                let end = hd.start + hd.duration;
                if end < t1 {
                    out.push(at(
                        Kind::HoldEnd,
                        hd.original_start + hd.duration,
                        end,
                        hd.duration,
                    ));
                }
                h += 1;
            }
            (_, Some(_)) => {
                let (tau, t) = corners[c];
                out.push(at(Kind::Corner, t, tau, 0.0));
                c += 1;
            }
            _ => break,
        }
    }
    out.push(at(Kind::End, t1, t1, 0.0));
    out.retain(|f| f.base >= t0 && f.base <= t1);
    make_increasing(&mut out, t1);
    out
}

/// Makes the fixed keys' times strictly increasing as f32 (a key that
/// rounds onto the one before moves one f32 step later), the last kept at
/// `t1`; keys that cannot fit before `t1` are dropped.
fn make_increasing(fixed: &mut Vec<Fixed>, t1: f64) {
    for i in 1..fixed.len() {
        if fixed[i].tau <= fixed[i - 1].tau {
            fixed[i].tau = f64::from(f32_next(fixed[i - 1].tau as f32, true));
        }
    }
    let n = fixed.len();
    let t1 = f32_round(t1);
    if n >= 2 {
        fixed[n - 1].tau = t1;
        let last = fixed[n - 1];
        fixed.truncate(n - 1);
        fixed.retain(|f| f.tau < t1);
        fixed.push(last);
    }
}

/// Emits LINEAR keys for `path` under `warp` (see the module docs), and
/// the path time at which each key sits. Curve points at input keys (the
/// knots) that the polyline misses by more than [`KNOT_OFF_REL`] of the
/// length become fixed keys where f32 allows (see [`knots_off_path`]), and the keys are placed again (up to
/// [`KNOT_ROUNDS`] times): the played path passes through its keys.
pub(super) fn emit_linear(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    timing: Timing,
    max_keys: usize,
) -> (Track, Vec<f64>) {
    let base = initial_fixed(path, warp);
    let step = grid_step(warp, timing);
    let grid = merge_keys(warp, timing, &[]);
    // keys where the ease bends too fast for the key rate (with --fps;
    // --samples asks for its count)
    let grid = match timing {
        Timing::Fps(_) => refine_for_ease(warp, &grid, step, max_keys),
        Timing::Samples(_) => Refined::unrefined(&grid),
    };
    let tol = KNOT_OFF_REL * warp.length();
    let taus = |f: &[Fixed]| -> Vec<f64> { f.iter().map(|f| f.base).collect() };
    let (first, err) = place_keys(path, warp, (&grid, step), base.clone());
    let mut off = knots_off_path(path, (warp, &grid, step), (&first, &taus(&base)), tol);
    // the layout with the nearest knots so far, and its worst knot
    let (mut laid, mut worst) = (first, off.worst);
    let mut knots: Vec<f64> = Vec::new();
    // more fixed keys must not make an interval's speed worse than before
    // and than KNOT_SPEED_GUARD (with an ease, whose target is the
    // distance, not the speed, than KNOT_EASED_SPEED_GUARD)
    let guard = if warp.is_constant_speed() {
        KNOT_SPEED_GUARD
    } else {
        KNOT_EASED_SPEED_GUARD
    };
    for _ in 0..KNOT_ROUNDS {
        if off.far.is_empty() {
            break;
        }
        knots.extend_from_slice(&off.far);
        knots.sort_by(f64::total_cmp);
        knots.dedup();
        let fixed = with_knots(path, warp, &base, &knots);
        let (next, next_err) = place_keys(path, warp, (&grid, step), fixed.clone());
        if next_err > err.max(guard) {
            break;
        }
        // a fixed knot can cost a neighbouring knot its sharp-turn apex:
        // the next round fixes that one too, and the nearest layout wins
        off = knots_off_path(path, (warp, &grid, step), (&next, &taus(&fixed)), tol);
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

/// The fixed keys `base` with a [`Kind::Knot`] at each path time of
/// `knots` that is not already a fixed key or inside a hold, sorted and
/// strictly increasing as f32.
fn with_knots(path: &CubicPath, warp: &TimeWarp<'_>, base: &[Fixed], knots: &[f64]) -> Vec<Fixed> {
    let mut out = base.to_vec();
    if knots.is_empty() {
        return out;
    }
    for &t in knots {
        let j = out.partition_point(|f| f.t < t);
        let inside = j == 0
            || j >= out.len()
            || out[j].t == t
            || out[j - 1].kind == Kind::HoldStart
            || out[j].kind == Kind::HoldEnd;
        if !inside {
            let tau = warp.output_time(t);
            out.insert(
                j,
                Fixed {
                    kind: Kind::Knot,
                    t,
                    p: f32_round3(path.position(t)),
                    base: tau,
                    tau: f32_round(tau),
                    hold: 0.0,
                    label: f64::NAN,
                },
            );
        }
    }
    let (_, t1) = warp.domain();
    make_increasing(&mut out, t1);
    out
}

/// How far the curve's inner knots are from the intervals of a layout
/// that play through them.
struct KnotsOff {
    /// Path times of the knots to fix: farther than the tolerance, taken
    /// farthest first, each at least [`KNOT_SPACING_STEPS`] grid steps of
    /// output time from every knot taken before it and [`MIN_GAP_STEPS`]
    /// from every fixed key, and only where the f32 rounding of an
    /// interval as short as the march leaves next to a fixed key
    /// ([`FIXED_GAP_STEPS`] of a frame, or the gap to it) costs at most
    /// [`KNOT_CANDIDATE_GUARD`] of speed with nearest rounding.
    far: Vec<f64>,
    /// The largest distance of any inner knot, scene units.
    worst: f64,
}

/// [`KnotsOff`] of `laid` for a tolerance `tol` (scene units), with the
/// fixed keys at the sorted output times `fixed` (on the arc-length warp);
/// `step`: the grid spacing, seconds.
fn knots_off_path(
    path: &CubicPath,
    (warp, grid, step): (&TimeWarp<'_>, &Refined, f64),
    (laid, fixed): (&Laid, &[f64]),
    tol: f64,
) -> KnotsOff {
    let (on, pts) = (&laid.on_path, &laid.points);
    let (knots, segments) = (path.knots(), path.segments());
    // (distance, path time) of the inner knots: knot i is where segment i
    // starts; both it and the keys' path times increase, so one walk finds
    // the interval that plays through each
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
        let at = grid
            .times
            .partition_point(|&x| x < tau)
            .min(grid.scale.len().saturating_sub(1));
        let local = step * grid.scale.get(at).copied().unwrap_or(1.0);
        let pace = (mean_speed / warp.speed(tau)).min(1.0);
        let spacing = KNOT_SPACING_STEPS * local * pace;
        // output time to the nearest fixed key
        let i = fixed.partition_point(|&x| x < tau);
        let gap = [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|j| fixed.get(j))
            .map(|&x| (x - tau).abs())
            .fold(f64::INFINITY, f64::min);
        // the intervals next to a fixed key can be as short as
        // FIXED_GAP_STEPS of a frame, or the gap to the next fixed key;
        // the nearest rounding of their two ends must not cost more speed
        // than the candidate guard
        let ulp = f32_ulp(path.position(t).abs().max_element());
        let chord = (FIXED_GAP_STEPS * local).min(gap) * warp.speed(tau);
        if 2.0 * ulp > KNOT_CANDIDATE_GUARD * chord || gap < MIN_GAP_STEPS * local * pace {
            continue;
        }
        if taken.iter().all(|&x| (x - tau).abs() >= spacing) {
            taken.push(tau);
            far.push(t);
        }
    }
    KnotsOff { far, worst }
}

/// Times the fixed keys by the march, rounds their times to f32 and lays
/// out every key (`grid`: the output grid's inner times; `step`: its
/// spacing, seconds); returns the layout and its
/// [`interval_speed_error`].
fn place_keys(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    (grid, step): (&Refined, f64),
    mut fixed: Vec<Fixed>,
) -> (Laid, f64) {
    let (_, t1) = warp.domain();
    let inner = &grid.times;
    let (rho, kept, path_times) = time_fixed(path, warp, (inner, &grid.scale, step), &mut fixed);
    // key times are f32: round the fixed keys' times, a hold keeping its
    // duration
    for j in 1..fixed.len() - 1 {
        let tau = match fixed[j].kind {
            Kind::HoldEnd => fixed[j - 1].tau + fixed[j].hold,
            _ => fixed[j].tau,
        };
        fixed[j].tau = f32_round(tau);
    }
    make_increasing(&mut fixed, t1);
    // the march's key set: the grid keys it kept and the fixed keys (a
    // grid key the closing of the march brought within MIN_GAP_STEPS of a
    // fixed key is left out)
    let kept: Vec<(f64, f64, f64)> = kept
        .iter()
        .map(|&i| {
            (
                inner[i],
                path_times[i],
                MIN_GAP_STEPS * step * grid.scale[i],
            )
        })
        .collect();
    let laid = lay_out(path, warp, (&kept, MIN_GAP_STEPS * step), fixed, rho);
    let err = interval_speed_error(warp, &laid, rho);
    (laid, err)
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
fn interval_speed_error(warp: &TimeWarp<'_>, laid: &Laid, rho: f64) -> f64 {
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
