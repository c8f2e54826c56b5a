//! LINEAR keys for a stated bound ([`Timing::Tolerance`](super::Timing)):
//! as few keys as a greedy walk along the path finds, every chord within
//! the bound of the arc it stands for, timed by the chord lengths so that
//! the played speed is constant, or follows the ease through keys placed
//! where it bends.
//!
//! - **Keys.** The fixed keys (`anchors`: ends, corners, both ends of each
//!   hold) and, under an ease, keys where the ease's straight
//!   interpolation strays from it by more than the targets' reduce-ease tolerance (half the ease target, as a key placed between two ease keys can add as much again). Between
//!   two of them (not a hold) each chord reaches as far along the curve as
//!   the bound allows: the largest distance from the arc to the chord is
//!   bounded from above by the farthest control point of the arc's Bézier
//!   pieces, halved until decided (`geometry::arc_to_chord`), against the
//!   chord between the key values as written in f32. A bound cannot miss:
//!   it is not a sample.
//! - **Times.** A key's eased distance is the polyline length up to it,
//!   over the polyline's whole length, times the path length: its output
//!   time is where the ease reaches that distance on the moving clock,
//!   holds kept. Under constant speed each interval's duration is then its
//!   chord over one speed, so the played speed is constant up to the f32
//!   rounding of the times, which [`slide`] takes out where it can.
//! - **Off the curve.** A key between fixed keys stands [`OFFSET_SHARE`] of
//!   the bound off the curve on the outer side of its bend ([`place`]).
//!
//! Greedy farthest reach is what polyline simplification with a distance
//! bound does along a curve (Imai & Iri, "Polygonal approximations of a
//! curve", 1988, for the optimal form; the greedy one keeps within a few
//! keys of it on smooth paths).

use super::anchors::{initial_fixed, is_hold, Fixed, Kind};
use super::quantize::round_chain;
use crate::curve::{CubicPath, Curve};
use crate::geometry::{arc_to_chord, bezier_piece};
use crate::numeric::f32::{f32_next, f32_round, f32_round3, f32_ulp};
use crate::retime::TimeWarp;
use crate::targets::Targets;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Interior points at which an interval's straight interpolation of the
/// eased distance is compared with it.
const EASE_POINTS: usize = 15;

/// Deepest bisection of one interval for the ease (2⁻³⁰ of it is below
/// f32 time resolution for any clip).
const EASE_DEPTH: usize = 30;

/// A chord's farthest reach is found to this fraction of its span
/// (dimensionless): closer costs evaluations, not keys.
const REACH_REL: f64 = 1e-3;

/// One key: path time, value as written, the duration of the hold that
/// ends at it (0 for any other key), and whether it is a fixed key (it
/// does not slide, see [`slide`]).
#[derive(Debug, Clone, Copy)]
struct Key {
    t: f64,
    p: DVec3,
    hold: f64,
    fixed: bool,
    /// How far it stands off the curve (see [`place`]), scene units.
    off: f64,
}

/// LINEAR keys for `path` under `warp` whose played path stays within
/// `tol` (scene units) of the curve (see the module docs), at most
/// `max_keys` of them (past that the last chord of a stretch is left as
/// it is, and the report's path_err shows it), and the path time of each.
pub(super) fn emit_reduced(
    path: &CubicPath,
    warp: &TimeWarp,
    (tol, max_keys): (f64, usize),
    targets: &Targets,
) -> (Track, Vec<f64>) {
    let mut fixed = initial_fixed(path, warp);
    if !warp.is_constant_speed() {
        fixed = with_ease_keys(path, warp, (&fixed, max_keys), targets);
    }
    let (sliding, step, chain, margin, limit) = reserve(path, warp, tol);
    let mut keys: Vec<Key> = Vec::new();
    for (j, f) in fixed.iter().enumerate() {
        let hold = if f.kind == Kind::HoldEnd { f.hold } else { 0.0 };
        // (an apex, an input key's point or an ease key may slide by a
        // hair; ends, corners and holds stay where they are)
        let stays = matches!(
            f.kind,
            Kind::End | Kind::Corner | Kind::HoldStart | Kind::HoldEnd
        );
        keys.push(Key {
            t: f.t,
            p: f.p,
            hold,
            fixed: stays,
            off: 0.0,
        });
        if let Some(next) = fixed.get(j + 1).filter(|n| !is_hold(f, n)) {
            fill(path, (f, next), limit, &mut keys, max_keys);
        }
    }
    let times = key_times(warp, &keys);
    if sliding {
        // (a bound too tight for the full reserve keeps what is left of it)
        let reach = (tol - limit - (margin - step)).clamp(0.0, step);
        slide(path, warp, &mut keys, &times, (reach, chain));
    }
    let track = Track {
        times,
        width: 3,
        interpolation: Interpolation::Linear,
        values: keys.iter().flat_map(|k| [k.p.x, k.p.y, k.p.z]).collect(),
    };
    (track, keys.iter().map(|k| k.t).collect())
}

/// The reserve a bound of `tol` (scene units) keeps for what happens to
/// the keys after their chords are checked: whether keys slide (constant
/// speed), how far (`step`), the chain rounding's reach (`chain`), the
/// whole margin and the limit the chords are checked against.
fn reserve(path: &CubicPath, warp: &TimeWarp, tol: f64) -> (bool, f64, f64, f64, f64) {
    // the chords are checked between values rounded to nearest f32; the
    // values written differ from those by the slide of a key along the
    // curve under constant speed (up to the distance the speed covers in
    // SLIDE_STEPS_OF_TIME f32 time steps, [`slide`]) and by the chain rounding that keeps
    // chord lengths (up to CHAIN_ULPS spacings a coordinate), which moves
    // the chord by as much, and its ends from the curve by as much again
    let ulp = f32_ulp(magnitude(path));
    let (t0, t1) = warp.domain();
    let sliding = warp.is_constant_speed();
    let (step, chain) = if sliding {
        let v = warp.length() / warp.moving_time().max(f64::MIN_POSITIVE);
        (
            SLIDE_STEPS_OF_TIME * v * f32_ulp(t0.abs().max(t1.abs())),
            CHAIN_ULPS * 3f64.sqrt() * ulp,
        )
    } else {
        (0.0, 0.0)
    };
    let margin = 2.0 * (0.5 * 3f64.sqrt() * ulp + chain) + step;
    let limit = if tol > 2.0 * margin {
        tol - margin
    } else {
        0.5 * tol
    };
    (sliding, step, chain, margin, limit)
}

/// The largest coordinate magnitude the curve reaches (bounded by its
/// Bézier control points), scene units.
fn magnitude(path: &CubicPath) -> f64 {
    path.segments()
        .iter()
        .flat_map(|s| bezier_piece(s, 0.0, 1.0))
        .fold(0.0, |m, q| m.max(q.abs().max_element()))
}

/// Adds to `keys` the keys between fixed keys `a` and `b`, each chord
/// reaching as far as `limit` allows (see the module docs).
fn fill(
    path: &CubicPath,
    (a, b): (&Fixed, &Fixed),
    limit: f64,
    keys: &mut Vec<Key>,
    max_keys: usize,
) {
    let within = |(t0, p0): (f64, DVec3), (t1, p1): (f64, DVec3)| {
        arc_to_chord(path, (t0, t1), (p0, p1), limit, 0.0).upper <= limit
    };
    let at = |t: f64| (t, f32_round3(place(path, t, OFFSET_SHARE * limit)));
    let end = (b.t, b.p);
    let mut from = (a.t, a.p);
    // the last chord's span: the next one starts its search there
    let mut span = b.t - a.t;
    while !within(from, end) && keys.len() + 2 < max_keys {
        let t = from.0;
        let fits = |u: f64| within(from, at(u));
        let Some(lo) = farthest(fits, t, (a.t, b.t), span) else {
            return;
        };
        span = lo - t;
        from = at(lo);
        keys.push(Key {
            t: from.0,
            p: from.1,
            hold: 0.0,
            fixed: false,
            off: OFFSET_SHARE * limit,
        });
    }
    balance_last(path, (a, b), keys, (&within, OFFSET_SHARE * limit));
}

/// The farthest time after `t`, up to `end`, to which a chord from `t`
/// `fits` (to [`REACH_REL`] of the reach): doubled or halved from the last
/// chord's `span`, then bisected. `None` when even the smallest step that
/// moves on would reach past `end`.
fn farthest(
    fits: impl Fn(f64) -> bool,
    t: f64,
    (start, end): (f64, f64),
    span: f64,
) -> Option<f64> {
    // (lo, hi): a reach that holds and one that does not (the whole
    // stretch does not); the search starts from the last chord's span
    let (mut lo, mut hi) = (t, end);
    let mut guess = (t + span).min(end);
    if guess < end && fits(guess) {
        lo = guess;
        loop {
            guess = (t + 2.0 * (guess - t)).min(end);
            if guess >= hi {
                break;
            }
            if !fits(guess) {
                hi = guess;
                break;
            }
            lo = guess;
        }
    } else {
        hi = guess;
        while guess - t > f64::EPSILON * (end - start) {
            guess = t + 0.5 * (guess - t);
            if fits(guess) {
                lo = guess;
                break;
            }
            hi = guess;
        }
    }
    while hi - lo > REACH_REL * (hi - t) {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if lo <= t {
        // no reach at all is within the bound (a bound below what f64
        // resolves): the smallest step that moves on
        lo = t + (end - start) * f64::EPSILON.sqrt();
        if lo >= end {
            return None;
        }
    }
    Some(lo)
}

/// A key between fixed keys stands this share of the bound off the curve,
/// on the outer side of its bend (dimensionless): a chord between two
/// such keys may then sag by the bound inside the bend as well, and
/// reaches about √2 times as far as a chord between points of the curve
/// (a polygon whose vertices straddle the curve, as a best fit does; the
/// band of ±D about the curve is what a bound allows). Under 1 so the arc
/// near a key stays within the bound of the chord.
const OFFSET_SHARE: f64 = 0.9;

/// Curvature below which a point counts as straight and its key stays on
/// the curve, as a fraction of 1 / bound: there the side of the bend is
/// not defined, and a chord sags by under 1e-6 of the bound over a reach
/// of one bound anyway.
const STRAIGHT_CURVATURE: f64 = 1e-6;

/// The curve's point at path time `t`, moved `off` scene units to the outer
/// side of its bend (away from the centre of curvature; a negative `off`
/// to the inner side); on the curve where it is straight.
fn place(path: &CubicPath, t: f64, off: f64) -> DVec3 {
    let p = path.position(t);
    let (v, acc) = (path.velocity(t), path.acceleration(t));
    let speed2 = v.length_squared();
    if off == 0.0 || speed2 <= 0.0 {
        return p;
    }
    // the acceleration across the direction of travel points to the
    // centre of curvature; its size over the speed squared is the curvature
    let across = acc - v * (acc.dot(v) / speed2);
    let kappa = across.length() / speed2;
    if kappa * off.abs() <= STRAIGHT_CURVATURE || !kappa.is_finite() {
        return p;
    }
    p - across.normalize() * off
}

/// The last chord of a stretch is what the greedy walk left over, and may
/// be short: its f32 time and value rounding then weigh on its speed (an
/// error of about ulp/length). Where it is under half the chord before
/// it, the key between them moves to the middle of the two (path time) if
/// both chords then keep the bound.
fn balance_last(
    path: &CubicPath,
    (a, b): (&Fixed, &Fixed),
    keys: &mut [Key],
    (within, off): (&impl Fn((f64, DVec3), (f64, DVec3)) -> bool, f64),
) {
    let n = keys.len();
    // the last two keys placed in this stretch, and the one before them
    if n < 2 || keys[n - 1].t <= a.t || keys[n - 2].t < a.t {
        return;
    }
    let (prev, last) = (keys[n - 2], keys[n - 1]);
    if (b.t - last.t) >= 0.5 * (last.t - prev.t) {
        return;
    }
    let mid = 0.5 * (prev.t + b.t);
    let m = (mid, f32_round3(place(path, mid, off)));
    if within((prev.t, prev.p), m) && within(m, (b.t, b.p)) {
        keys[n - 1] = Key {
            t: m.0,
            p: m.1,
            hold: 0.0,
            fixed: false,
            off,
        };
    }
}

/// The fixed keys `fixed` with a [`Kind::Ease`] key wherever the eased
/// distance strays from its straight interpolation between two keys by
/// more than the targets' reduce-ease tolerance of the length (adaptive bisection in output
/// time), at most `max_keys` in all.
fn with_ease_keys(
    path: &CubicPath,
    warp: &TimeWarp,
    (fixed, max_keys): (&[Fixed], usize),
    targets: &Targets,
) -> Vec<Fixed> {
    let tol = targets.reduce_ease() * warp.length();
    let stray = |a: f64, b: f64| {
        let (sa, sb) = (warp.distance(a), warp.distance(b));
        (1..=EASE_POINTS)
            .map(|k| {
                let u = k as f64 / (EASE_POINTS + 1) as f64;
                (sa + (sb - sa) * u - warp.distance(a + (b - a) * u)).abs()
            })
            .fold(0.0, f64::max)
    };
    let mut out: Vec<Fixed> = Vec::with_capacity(fixed.len());
    for (j, f) in fixed.iter().enumerate() {
        out.push(*f);
        let Some(next) = fixed.get(j + 1).filter(|n| !is_hold(f, n)) else {
            continue;
        };
        // (a, b, depth), left to right
        let mut stack = vec![(f.base, next.base, 0)];
        let mut added: Vec<f64> = Vec::new();
        while let Some((a, b, depth)) = stack.pop() {
            let mid = 0.5 * (a + b);
            if depth >= EASE_DEPTH || out.len() + added.len() + 2 >= max_keys || stray(a, b) <= tol
            {
                continue;
            }
            added.push(mid);
            stack.push((mid, b, depth + 1));
            stack.push((a, mid, depth + 1));
        }
        added.sort_by(f64::total_cmp);
        out.extend(
            added
                .into_iter()
                .map(|tau| Fixed::at(path, Kind::Ease, warp.original_time(tau), tau, 0.0)),
        );
    }
    out
}

/// How far a key may slide, in f32 time steps of travel at the mean
/// speed (dimensionless): the rounding of its time needs half a step; a
/// key off the curve on a tight bend moves up to a few times faster than
/// the curve, and the bound keeps this much in reserve.
const SLIDE_STEPS_OF_TIME: f64 = 8.0;

/// Secant steps on the scale of a stretch's targets in [`slide`].
const SLIDE_SHOTS: usize = 4;

/// Newton steps that slide one key by [`slide`].
const SLIDE_STEPS: usize = 3;

/// Step of the central difference for a sliding key's velocity, as a
/// fraction of the span it may slide in (dimensionless).
const SLIDE_DIFF: f64 = 1e-6;

/// The chain rounding of a slid stretch may move a value this many f32
/// spacings a coordinate from its place; a stretch it would move farther
/// is rounded to nearest instead.
const CHAIN_ULPS: f64 = 4.0;

/// A key slides only while its chord from the key before is within about
/// 84° of the key's own direction of motion (cosine, dimensionless):
/// nearer square, a slide moves the key far for little length.
const SLIDE_MIN_COS: f64 = 0.1;

/// Slides each key that is not fixed along the curve so that, within its
/// stretch between fixed keys, the polyline length up to it is the share
/// of the stretch's that its f32 `times` give under constant speed:
/// rounding a time to f32 moves it by up to half a step, an error of
/// step / duration in the speed of a short interval, which the slide
/// takes out (to second order in the turn at the key). Each key slides
/// by [`slide_one`], no more than `reach` (scene units, the reserve its
/// bound keeps); the stretch's targets are scaled by secant steps so that
/// its last chord meets its own, the most even scale kept, its last key
/// balanced ([`balance_end`]), and a key whose slide plays worse than its
/// place goes back. The stretch's values are then rounded to f32 along
/// the chain (`quantize::round_chain`), within `chain` of their places,
/// or to nearest.
fn slide(
    path: &CubicPath,
    warp: &TimeWarp,
    keys: &mut [Key],
    times: &[f64],
    (reach, chain): (f64, f64),
) {
    let n = keys.len();
    let placed: Vec<Key> = keys.to_vec();
    let mut a = 0;
    while a + 1 < n {
        let b = (a + 1..n).find(|&j| keys[j].fixed).unwrap_or(n - 1);
        let stretch = Stretch {
            path,
            warp,
            placed: &placed,
            times,
            span: (a, b),
            reach,
        };
        stretch.slide(keys);
        round_stretch(&mut keys[a..=b], chain);
        a = b;
    }
}

/// One stretch of [`slide`]: the keys `span` between two fixed keys, as
/// they were `placed`.
struct Stretch<'a> {
    path: &'a CubicPath,
    warp: &'a TimeWarp,
    placed: &'a [Key],
    times: &'a [f64],
    span: (usize, usize),
    /// How far a key may slide, scene units.
    reach: f64,
}

impl Stretch<'_> {
    /// Slides the stretch's keys of `keys` (see [`slide`]).
    fn slide(&self, keys: &mut [Key]) {
        let (a, b) = self.span;
        let (placed, times, warp) = (self.placed, self.times, self.warp);
        let (da, db) = (warp.distance(times[a]), warp.distance(times[b]));
        // the stretch as placed: its keys' times came from its lengths, so
        // each target differs from where the key was placed only by the
        // rounding of its time; what the slides change in the geometry
        // would still fall on the last chord, so the targets are scaled
        // (secant steps on the scale) until the last chord meets its own
        let stretch: f64 = placed[a..=b]
            .windows(2)
            .map(|w| (w[1].p - w[0].p).length())
            .sum();
        if !(stretch > 0.0 && db > da && b > a + 1) {
            return;
        }
        let best = self.best_scale(keys, stretch, (da, db));
        self.shoot(best, keys, stretch, (da, db));
        balance_end(self.path, keys, (a, b), times, (self.reach, &placed[b - 1]));
        self.keep_better(keys);
    }

    /// The last chord's miss with targets scaled by `scale`, the keys slid
    /// from where they were placed, and the worst speed of the stretch's
    /// intervals against the stretch's own (relative); `stretch` is its
    /// placed length, `(da, db)` the eased distances at its ends.
    fn shoot(
        &self,
        scale: f64,
        keys: &mut [Key],
        stretch: f64,
        (da, db): (f64, f64),
    ) -> (f64, f64) {
        let (a, b) = self.span;
        let (placed, times, warp) = (self.placed, self.times, self.warp);
        let share = |k: usize| (warp.distance(times[k]) - da) / (db - da);
        keys[a + 1..b].copy_from_slice(&placed[a + 1..b]);
        let total = scale * stretch;
        let mut along = 0.0;
        for k in a + 1..b {
            let q = keys[k - 1].p;
            let target = (total * share(k) - along, self.reach);
            slide_one(self.path, keys, k, target, &placed[k]);
            along += (keys[k].p - q).length();
        }
        let last = (keys[b].p - keys[b - 1].p).length();
        (
            last - (total - along),
            unevenness(&keys[a..=b], &times[a..=b]),
        )
    }

    /// The scale of the targets whose stretch plays most evenly, by secant
    /// steps on the last chord's miss.
    fn best_scale(&self, keys: &mut [Key], stretch: f64, ends: (f64, f64)) -> f64 {
        let (mut s0, (mut r0, w0)) = (1.0, self.shoot(1.0, keys, stretch, ends));
        let mut best = (w0, s0);
        let mut s1 = 1.0 + r0 / stretch;
        for _ in 0..SLIDE_SHOTS {
            let (r1, w1) = self.shoot(s1, keys, stretch, ends);
            if w1 < best.0 {
                best = (w1, s1);
            }
            if r1 == r0 || r1.abs() <= f64::EPSILON * stretch {
                break;
            }
            let next = s1 - r1 * (s1 - s0) / (r1 - r0);
            (s0, r0, s1) = (s1, r1, next);
        }
        best.1
    }

    /// Near a tight turn a chord's length need not grow with the slide,
    /// and Newton can cross to the turn's other side: a key goes back to
    /// where it was placed where its two intervals play more evenly
    /// there; then the stretch as a whole, likewise.
    fn keep_better(&self, keys: &mut [Key]) {
        let (a, b) = self.span;
        let (placed, times) = (self.placed, self.times);
        let total: f64 = keys[a..=b]
            .windows(2)
            .map(|w| (w[1].p - w[0].p).length())
            .sum();
        let mean = total / (times[b] - times[a]);
        let local = |keys: &[Key], k: usize| {
            let miss = |j: usize| {
                let chord = (keys[j].p - keys[j - 1].p).length();
                (chord / (times[j] - times[j - 1]) / mean - 1.0).abs()
            };
            miss(k).max(miss(k + 1))
        };
        for k in a + 1..b {
            let slid = keys[k];
            let now = local(keys, k);
            keys[k] = placed[k];
            if local(keys, k) >= now {
                keys[k] = slid;
            }
        }
        if unevenness(&placed[a..=b], &times[a..=b]) <= unevenness(&keys[a..=b], &times[a..=b]) {
            keys[a + 1..b].copy_from_slice(&placed[a + 1..b]);
        }
    }
}

/// The exact places of a stretch's `keys` to f32, keeping the chords'
/// lengths where that moves no value more than `chain`, else to nearest.
fn round_stretch(keys: &mut [Key], chain: f64) {
    let exact: Vec<DVec3> = keys.iter().map(|k| k.p).collect();
    let rounded = round_chain(&exact);
    let near = rounded
        .iter()
        .zip(&exact)
        .all(|(r, e)| (*r - *e).length() <= chain);
    for (key, (r, e)) in keys.iter_mut().zip(rounded.iter().zip(&exact)) {
        key.p = if near { *r } else { f32_round3(*e) };
    }
}

/// The largest relative miss of an interval's speed from the mean speed
/// of the run of `keys` at `times` (dimensionless).
fn unevenness(keys: &[Key], times: &[f64]) -> f64 {
    let n = keys.len();
    let total: f64 = keys.windows(2).map(|w| (w[1].p - w[0].p).length()).sum();
    let mean = total / (times[n - 1] - times[0]);
    (1..n)
        .map(|k| {
            let chord = (keys[k].p - keys[k - 1].p).length();
            (chord / (times[k] - times[k - 1]) / mean - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// Whether a key moved to path time `t` and place `p` stays within
/// `reach` of where it was `placed`, both as a point and along the curve:
/// near the centre of a tight bend a key off the curve barely moves while
/// its path time swings, and the arc its chords stand for with it.
fn moved_within(path: &CubicPath, (t, p): (f64, DVec3), placed: &Key, reach: f64) -> bool {
    (p - placed.p).length() <= reach
        && (path.position(t) - path.position(placed.t)).length() <= reach
}

/// Bisection steps of [`balance_end`].
const BALANCE_STEPS: usize = 60;

/// Moves the last key before `b` along the curve (bisection) so that its
/// two chords play at one speed, where that plays better than it does
/// now: what no slide before it could take out is then shared by the last
/// two intervals instead of falling on the last one.
fn balance_end(
    path: &CubicPath,
    keys: &mut [Key],
    (a, b): (usize, usize),
    times: &[f64],
    (reach, placed): (f64, &Key),
) {
    let m = b - 1;
    if m <= a || keys[m].fixed {
        return;
    }
    let (q, r) = (keys[m - 1].p, keys[b].p);
    let (d1, d2) = (times[m] - times[m - 1], times[b] - times[m]);
    let off = keys[m].off;
    // the larger speed miss of the two intervals with the key at `p`,
    // against their common speed, and which side is the faster
    let miss = |p: DVec3| {
        let (v1, v2) = ((p - q).length() / d1, (r - p).length() / d2);
        let v = ((p - q).length() + (r - p).length()) / (d1 + d2);
        ((v1 / v - 1.0).abs().max((v2 / v - 1.0).abs()), v1 - v2)
    };
    let (now, _) = miss(keys[m].p);
    let (mut lo, mut hi) = (keys[m - 1].t, keys[b].t);
    for _ in 0..BALANCE_STEPS {
        let mid = 0.5 * (lo + hi);
        if miss(place(path, mid, off)).1 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    let p = place(path, t, off);
    if miss(p).0 < now && moved_within(path, (t, p), placed, reach) {
        keys[m] = Key { t, p, ..keys[m] };
    }
}

/// Slides key `k` of `keys` along the curve so that its chord from the
/// key before is `want` long (Newton's method, the key's own velocity by
/// central difference), unless that moves it more than `reach` from
/// `placed`, where it was placed.
fn slide_one(
    path: &CubicPath,
    keys: &mut [Key],
    k: usize,
    (want, reach): (f64, f64),
    placed: &Key,
) {
    let q = keys[k - 1].p;
    let (lo, hi) = (keys[k - 1].t, keys[k + 1].t);
    let off = keys[k].off;
    let mut t = keys[k].t;
    for _ in 0..SLIDE_STEPS {
        let d = place(path, t, off) - q;
        let h = SLIDE_DIFF * (hi - lo);
        let v = (place(path, t + h, off) - place(path, t - h, off)) / (2.0 * h);
        let len = d.length();
        let slope = d.dot(v) / len;
        // (a chord across the curve's direction: sliding would move the
        // key far for little length; the next key makes up the difference)
        if !(len > 0.0 && slope >= SLIDE_MIN_COS * v.length()) {
            break;
        }
        t = (t - (len - want) / slope).clamp(lo, hi);
    }
    // where sliding cannot make the chord's length (the tip of a tight
    // turn, where the chord runs across the curve), moving the key along
    // its bend's normal can: Newton's method on the offset
    let mut off = off;
    for _ in 0..SLIDE_STEPS {
        let d = place(path, t, off) - q;
        let len = d.length();
        let eps = SLIDE_DIFF * (1.0 + off.abs() + len);
        let n = (place(path, t, off + eps) - place(path, t, off - eps)) / (2.0 * eps);
        let slope = if len > 0.0 { d.dot(n) / len } else { 0.0 };
        if (len - want).abs() <= f64::EPSILON * len || slope.abs() < SLIDE_MIN_COS {
            break;
        }
        off -= (len - want) / slope;
    }
    let p = place(path, t, off);
    // (no farther than the bound keeps in reserve)
    if moved_within(path, (t, p), placed, reach) {
        keys[k] = Key {
            t,
            p,
            off,
            ..keys[k]
        };
    }
}

/// The output time of every key (see the module docs), f32, strictly
/// increasing, the last at the warp's end.
fn key_times(warp: &TimeWarp, keys: &[Key]) -> Vec<f64> {
    let (t0, t1) = warp.domain();
    let chords: Vec<f64> = keys
        .windows(2)
        .map(|w| (w[1].p - w[0].p).length())
        .collect();
    let total: f64 = chords.iter().sum();
    let length = warp.length();
    let mut times: Vec<f64> = Vec::with_capacity(keys.len());
    let (mut along, mut held) = (0.0, 0.0);
    for (k, key) in keys.iter().enumerate() {
        if k > 0 {
            along += chords[k - 1];
        }
        let tau = if k + 1 == keys.len() {
            t1
        } else if key.hold > 0.0 && k > 0 {
            held += key.hold;
            times[k - 1] + key.hold
        } else {
            let label = if total > 0.0 {
                length * along / total
            } else {
                0.0
            };
            t0 + warp.moving_clock_at(label) + held
        };
        let mut tau = f32_round(tau);
        if let Some(&prev) = times.last() {
            if tau <= prev {
                tau = f64::from(f32_next(prev as f32, true));
            }
        }
        times.push(tau);
    }
    // the last key at the end, the keys before it strictly earlier
    let end = f32_round(t1);
    let n = times.len();
    if n >= 2 {
        times[n - 1] = end;
        for k in (1..n - 1).rev() {
            if times[k] >= times[k + 1] {
                times[k] = f64::from(f32_next(times[k + 1] as f32, false));
            }
        }
    }
    times
}
