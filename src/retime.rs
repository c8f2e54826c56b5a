//! The time warp: output time τ (seconds) ↦ distance along the path and
//! the original path time, built from an arc-length map and an ease.
//!
//! # The warp
//!
//! A channel keeps its first and last key times `t0`, `t1` (duration
//! `T = t1 − t0`). With the ease `E` (normalized distance over normalized
//! time, see [`crate::ease`]) and the path length `L`, the target distance
//! travelled by output time τ is
//!
//! ```text
//! σ(τ) = L · E((τ − t0) / T)                       (no holds)
//! ```
//!
//! and the original path time there is `t = s⁻¹(σ)`, the inverse arc-length
//! map ([`ArcLengthMap::time_at`]). This is the classic reparametrization by
//! arc length with a distance-time function (Parent, *Computer Animation*,
//! 3rd ed., §3.2.2–3.2.3).
//!
//! # Holds
//!
//! A hold is a stretch of the path of zero length between two key times
//! (consecutive equal keys): the object stands still. With
//! [`Holds::Keep`] each hold keeps its duration: output time runs on a
//! *moving clock* `m` that stops during holds, the ease is applied over the
//! moving time `T_m = T − Σ hold durations`, and a hold at distance `s_h`
//! begins when the eased motion reaches `s_h`. During a hold the original
//! time advances one second per second, so other channels of the node
//! (a camera that pans while it stands) play as they did. With
//! [`Holds::Drop`] path length alone decides and holds take no time.
//!
//! # Pace
//!
//! [`TimeWarp::paced`] gives the output a start and a moving time of its
//! own (`--speed`, `--duration`): output time runs from `start` to
//! `start + T_m + Σ hold durations`, the holds keeping theirs, and the
//! ease applies over the new `T_m`; the path keeps its own times.

use crate::arclen::ArcLengthMap;
use crate::curve::{CubicPath, Curve};
use crate::ease::Ease;
use crate::geometry::{segment_direction, Side};
use glam::DVec3;

/// A segment shorter than this fraction of the whole path length counts as
/// a hold (dimensionless; relative to the path length).
pub(crate) const HOLD_REL_LENGTH: f64 = 1e-12;

/// A knot where the path's direction of motion turns by more than this
/// angle (radians) is a corner: emitted keys fall exactly on it.
pub(crate) const CORNER_ANGLE_RAD: f64 = 1e-3;

/// Times at which the path turns by more than [`CORNER_ANGLE_RAD`]: knots
/// where the one-sided directions differ, and cusps inside a segment (a
/// local minimum of |P′| at which P′ vanishes to
/// [`CUSP_REL_SPEED`](crate::geometry::CUSP_REL_SPEED) of the segment's
/// largest |P′| and the direction of motion flips). Sorted.
fn corners(path: &CubicPath, map: &ArcLengthMap) -> Vec<f64> {
    let knots = path.knots();
    let turns = |a: DVec3, b: DVec3| {
        a != DVec3::ZERO && b != DVec3::ZERO && a.angle_between(b) > CORNER_ANGLE_RAD
    };
    let mut out: Vec<f64> = Vec::new();
    let mut cusps = map.cusps().iter().peekable();
    for (i, seg) in path.segments().iter().enumerate() {
        let t = knots[i];
        // (the one-sided directions at knot i, from the two segments
        // directly: what one_sided_direction finds there)
        if i > 0
            && turns(
                segment_direction(&path.segments()[i - 1], 1.0, Side::Before),
                segment_direction(seg, 0.0, Side::After),
            )
        {
            out.push(t);
        }
        // interior cusps, found by the arc-length map
        while let Some(&&(j, u)) = cusps.peek() {
            if j != i {
                break;
            }
            cusps.next();
            let h = 1e-4;
            let before = seg.deriv((u - h).max(0.0)).normalize_or_zero();
            let after = seg.deriv((u + h).min(1.0)).normalize_or_zero();
            if turns(before, after) {
                let tc = t + u * path.segment_duration(i);
                if out.last().is_none_or(|&p| tc > p) {
                    out.push(tc);
                }
            }
        }
    }
    out
}

/// What zero-length stretches of the path do (`--holds`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Holds {
    /// Keep their duration: the object stands still that long.
    #[default]
    Keep,
    /// Take no time: path length alone decides.
    Drop,
}

crate::names::named!(Holds, "holds mode", { Keep => "keep", Drop => "drop" });

/// One hold as placed on the output timeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hold {
    /// Distance along the path where the object stands, scene units.
    pub distance: f64,
    /// Original time at which the hold begins, seconds.
    pub original_start: f64,
    /// Duration of the hold, seconds (the same in input and output).
    pub duration: f64,
    /// Output time at which the hold begins, seconds.
    pub start: f64,
}

/// Output time ↦ (distance, original time) for one channel; see the module
/// docs for the definition. It owns the path, its arc-length map and the
/// ease it is built from.
#[derive(Debug, Clone)]
pub struct TimeWarp {
    path: CubicPath,
    map: ArcLengthMap,
    ease: Ease,
    t0: f64,
    t1: f64,
    /// The output time range, seconds: `(t0, t1)` unless re-paced
    /// ([`TimeWarp::paced`]).
    start: f64,
    end: f64,
    length: f64,
    moving_time: f64,
    holds: Vec<Hold>,
    corners: Vec<f64>,
}

/// Why a warp could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WarpError {
    /// The path has zero duration (a single key).
    #[error("the path has a single key: nothing to re-time")]
    SingleKey,
    /// The path has zero length: it never moves.
    #[error("the path has zero length: nothing to re-time")]
    ZeroLength,
    /// A pace ([`TimeWarp::paced`]) that leaves no positive, finite time
    /// for the motion.
    #[error("a moving time of {0} s: it must be positive and finite")]
    Pace(f64),
}

impl TimeWarp {
    /// Builds the warp of `path` (measured by `map`) for `ease`.
    pub fn new(
        path: CubicPath,
        map: ArcLengthMap,
        ease: Ease,
        holds: Holds,
    ) -> Result<Self, WarpError> {
        if path.is_point() {
            return Err(WarpError::SingleKey);
        }
        let (t0, t1) = path.domain();
        let length = map.total();
        if length <= 0.0 || !length.is_finite() {
            return Err(WarpError::ZeroLength);
        }
        let corners = corners(&path, &map);
        let mut warp = TimeWarp {
            path,
            map,
            ease,
            t0,
            t1,
            start: t0,
            end: t1,
            length,
            moving_time: t1 - t0,
            holds: Vec::new(),
            corners,
        };
        if holds == Holds::Keep {
            warp.place_holds();
        }
        Ok(warp)
    }

    /// The warp re-paced: output starts at `start` (seconds) and the
    /// motion takes `moving_time` seconds, the holds keeping their
    /// durations, so output ends at `start + moving_time + holds`. The
    /// ease applies over the new moving time (`--speed`, `--duration`).
    pub fn paced(mut self, start: f64, moving_time: f64) -> Result<Self, WarpError> {
        if !(moving_time > 0.0 && moving_time.is_finite() && start.is_finite()) {
            return Err(WarpError::Pace(moving_time));
        }
        let held = self.hold_time();
        self.start = start;
        self.moving_time = moving_time;
        self.end = start + moving_time + held;
        let mut before = 0.0;
        for i in 0..self.holds.len() {
            let m = self.moving_clock_at(self.holds[i].distance);
            self.holds[i].start = start + m + before;
            before += self.holds[i].duration;
        }
        Ok(self)
    }

    /// Seconds the holds kept take, in all.
    pub fn hold_time(&self) -> f64 {
        self.holds.iter().map(|h| h.duration).sum()
    }

    /// Finds the zero-length stretches and places them on the output clock.
    fn place_holds(&mut self) {
        let knots = self.path.knots();
        // (distance, original start, duration), merged when adjacent
        let mut found: Vec<(f64, f64, f64)> = Vec::new();
        let mut previous_was_hold = false;
        for (i, &seg) in self.map.segment_lengths().iter().enumerate() {
            let is_hold = seg <= HOLD_REL_LENGTH * self.length;
            if is_hold {
                let d = knots[i + 1] - knots[i];
                match found.last_mut() {
                    Some(last) if previous_was_hold => last.2 += d,
                    _ => found.push((self.map.length_at(knots[i]), knots[i], d)),
                }
            }
            previous_was_hold = is_hold;
        }
        let hold_time: f64 = found.iter().map(|h| h.2).sum();
        self.moving_time = (self.t1 - self.t0) - hold_time;
        if self.moving_time <= 0.0 {
            // cannot happen for a path of positive length, but never divide by 0
            self.holds.clear();
            self.moving_time = self.t1 - self.t0;
            return;
        }
        let mut before = 0.0;
        for (distance, original_start, duration) in found {
            let m = self.moving_clock_at(distance);
            self.holds.push(Hold {
                distance,
                original_start,
                duration,
                start: self.start + m + before,
            });
            before += duration;
        }
    }

    /// The smallest moving-clock time (seconds from t0, holds not counted)
    /// at which the eased distance reaches `distance` (scene units);
    /// bisection on the ease to 2^-64 of the moving time.
    pub fn moving_clock_at(&self, distance: f64) -> f64 {
        let target = (distance / self.length).clamp(0.0, 1.0);
        if target <= 0.0 {
            return 0.0;
        }
        if self.ease.is_constant() {
            // E(t) = t exactly
            return target * self.moving_time;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if self.ease.distance(mid) >= target {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi * self.moving_time
    }

    /// The eased distance (scene units) at moving-clock time `m` (seconds
    /// from t0, holds not counted), clamped to the moving time.
    pub fn distance_on_clock(&self, m: f64) -> f64 {
        self.length * self.ease.distance((m / self.moving_time).clamp(0.0, 1.0))
    }

    /// The path it re-times.
    pub fn path(&self) -> &CubicPath {
        &self.path
    }

    /// The path's arc-length map.
    pub fn map(&self) -> &ArcLengthMap {
        &self.map
    }

    /// The ease it follows.
    pub fn ease(&self) -> &Ease {
        &self.ease
    }

    /// The moving time: the duration less the holds kept, seconds.
    pub fn moving_time(&self) -> f64 {
        self.moving_time
    }

    /// First and last output time, seconds: the path's own
    /// ([`CubicPath::domain`]) unless re-paced.
    pub fn domain(&self) -> (f64, f64) {
        (self.start, self.end)
    }

    /// Arc length of the path from its start to path (original) time `t`,
    /// scene units; `t` is clamped to the domain.
    pub fn arc_length_at(&self, t: f64) -> f64 {
        self.map.length_at(t)
    }

    /// Path length, scene units.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Path times of the corners (see `CORNER_ANGLE_RAD`), sorted.
    pub fn corners(&self) -> &[f64] {
        &self.corners
    }

    /// The holds as placed on the output timeline (empty with `Holds::Drop`).
    pub(crate) fn holds(&self) -> &[Hold] {
        &self.holds
    }

    /// The moving clock at output time `tau` (seconds since t0), or the
    /// hold that `tau` falls in.
    fn clock(&self, tau: f64) -> Result<f64, &Hold> {
        let tau = tau.clamp(self.start, self.end);
        let mut held = 0.0;
        for h in &self.holds {
            if tau < h.start {
                break;
            }
            if tau <= h.start + h.duration {
                return Err(h);
            }
            held += h.duration;
        }
        Ok((tau - self.start - held).clamp(0.0, self.moving_time))
    }

    /// True when the ease backs up somewhere: the distance falls, and may
    /// leave [0, L] (the path is then extended along its end tangents).
    pub fn backs_up(&self) -> bool {
        self.ease.backs_up()
    }

    /// Path (original) time at which arc length `s` is reached, seconds;
    /// `s` is clamped to [0, L].
    pub fn path_time_at(&self, s: f64) -> f64 {
        self.map.time_at(s)
    }

    /// Output time at moving-clock time `m` (seconds from t0, holds not
    /// counted): `m` plus the holds that begin before it.
    pub fn output_time_of_clock(&self, m: f64) -> f64 {
        let mut held = 0.0;
        for h in &self.holds {
            if h.start - self.start - held < m {
                held += h.duration;
            } else {
                break;
            }
        }
        self.start + m + held
    }

    /// True when the ease is constant speed (E(t) = t), so the target
    /// distance is linear in the moving clock.
    pub fn is_constant_speed(&self) -> bool {
        self.ease.is_constant()
    }

    /// Target distance along the path at output time `tau`, scene units.
    pub fn distance(&self, tau: f64) -> f64 {
        match self.clock(tau) {
            Ok(m) => self.length * self.ease.distance(m / self.moving_time),
            Err(h) => h.distance,
        }
    }

    /// Target speed dσ/dτ at output time `tau`, scene units per second
    /// (0 inside a hold).
    pub fn speed(&self, tau: f64) -> f64 {
        match self.clock(tau) {
            Ok(m) => self.length * self.ease.speed(m / self.moving_time) / self.moving_time,
            Err(_) => 0.0,
        }
    }

    /// Original time (path time) at output time `tau`, seconds. Inside a
    /// hold it advances one second per second from the hold's original
    /// start.
    pub fn original_time(&self, tau: f64) -> f64 {
        match self.clock(tau) {
            Err(h) => h.original_start + (tau - h.start).clamp(0.0, h.duration),
            Ok(m) => {
                if m <= 0.0 {
                    return self.t0;
                }
                if m >= self.moving_time {
                    return self.t1;
                }
                self.map
                    .time_at(self.length * self.ease.distance(m / self.moving_time))
            }
        }
    }

    /// Output time at which original time `t` is reached (the inverse warp),
    /// seconds: inside a hold, the same offset into the hold; elsewhere the
    /// first output time at which the eased distance reaches the arc length
    /// at `t` (the ease inverted by bisection),
    /// plus the holds already passed. Outside the path's domain, the
    /// identity shifted as its end (or start) moved.
    pub fn output_time(&self, t: f64) -> f64 {
        if t <= self.t0 {
            return shifted(t, self.t0, self.start);
        }
        if t >= self.t1 {
            return shifted(t, self.t1, self.end);
        }
        let mut held = 0.0;
        for h in &self.holds {
            if t < h.original_start {
                break;
            }
            if t <= h.original_start + h.duration {
                return h.start + (t - h.original_start);
            }
            held += h.duration;
        }
        let m = self.moving_clock_at(self.map.length_at(t));
        (self.start + m + held).clamp(self.start, self.end)
    }

    /// Keys that emission must place exactly, as (output time, original
    /// time): where holds begin and end (so the object stands exactly
    /// still) and where the path turns a corner (so the played path turns
    /// exactly there); with `knots`, also every key of the input (the
    /// curve is only C1 or G1 there, which a Hermite across the key cannot
    /// follow). Sorted by output time.
    pub fn breakpoints(&self, knots: bool) -> Vec<(f64, f64)> {
        let knot_times: &[f64] = if knots { self.path.knots() } else { &[] };
        let mut b: Vec<(f64, f64)> = self
            .holds
            .iter()
            .flat_map(|h| {
                [
                    (h.start, h.original_start),
                    (h.start + h.duration, h.original_start + h.duration),
                ]
            })
            .chain(self.corners.iter().map(|&t| (self.output_time(t), t)))
            .chain(knot_times.iter().map(|&t| (self.output_time(t), t)))
            .filter(|&(tau, _)| tau > self.start && tau < self.end)
            .collect();
        b.sort_by(|x, y| x.0.total_cmp(&y.0));
        b.dedup_by(|x, y| x.0 == y.0);
        b
    }
}

/// A map between output time and original (path) time, seconds: what a
/// re-timed translation's siblings and followers play by. The identity
/// outside the translation's time range (shifted after its end when the
/// end moved: `--speed`, `--duration`).
pub trait TimeMap {
    /// The original time shown at output time `tau`.
    fn original_time(&self, tau: f64) -> f64;
    /// The output time at which original time `t` is reached.
    fn output_time(&self, t: f64) -> f64;
}

impl TimeMap for TimeWarp {
    fn original_time(&self, tau: f64) -> f64 {
        TimeWarp::original_time(self, tau)
    }
    fn output_time(&self, t: f64) -> f64 {
        TimeWarp::output_time(self, t)
    }
}

/// A [`TimeMap`] as a table: output times and the original time shown at
/// each, both non-decreasing, joined linearly (the path times of LINEAR
/// keys, which sit a little off the warp's own times).
#[derive(Debug, Clone, Default)]
pub(crate) struct KeyTable {
    output: Vec<f64>,
    path: Vec<f64>,
}

impl KeyTable {
    /// The table of `output` times and the `path` time at each.
    pub fn new(output: Vec<f64>, path: Vec<f64>) -> KeyTable {
        KeyTable { output, path }
    }

    /// Output times, seconds.
    pub fn output(&self) -> &[f64] {
        &self.output
    }

    /// The original time at each output time, seconds.
    pub fn path(&self) -> &[f64] {
        &self.path
    }

    /// Appends an entry, if it is later than the last.
    pub(crate) fn push(&mut self, output: f64, path: f64) {
        if self.output.last().is_none_or(|&l| output > l) {
            self.output.push(output);
            self.path.push(path);
        }
    }
}

impl TimeMap for KeyTable {
    fn original_time(&self, tau: f64) -> f64 {
        interpolate(&self.output, &self.path, tau)
    }
    fn output_time(&self, t: f64) -> f64 {
        interpolate(&self.path, &self.output, t)
    }
}

/// `t` moved as `from` moved to `to` (exactly `t` when it did not move).
fn shifted(t: f64, from: f64, to: f64) -> f64 {
    if from == to {
        t
    } else {
        t - from + to
    }
}

/// `y` at `x` on the polyline through `(xs[i], ys[i])` (`xs`
/// non-decreasing; the first of equal `xs` wins); outside
/// `[xs[0], xs[n-1]]`, the identity shifted as the nearer end moved.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len().min(ys.len());
    if n == 0 {
        return x;
    }
    if x < xs[0] {
        return shifted(x, xs[0], ys[0]);
    }
    if x > xs[n - 1] {
        return shifted(x, xs[n - 1], ys[n - 1]);
    }
    let i = xs[..n].partition_point(|&v| v < x);
    if i == 0 {
        return ys[0];
    }
    let (x0, x1) = (xs[i - 1], xs[i.min(n - 1)]);
    let (y0, y1) = (ys[i - 1], ys[i.min(n - 1)]);
    if x1 > x0 {
        y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
    } else {
        y1
    }
}

/// The keys' own normalized distance-time profile `(t_i, s_i)` for the
/// `smooth-keys` ease: `s_i` is the arc length at key `i` over the whole
/// length; `t_i` is the key's time on the moving clock over the moving time
/// (with [`Holds::Keep`] hold durations are taken out, so that every key is
/// still reached at its original time once the holds are put back), or
/// over the whole duration with [`Holds::Drop`]. Keys that coincide after
/// this (both ends of a hold) appear once. Empty for a path of zero length.
pub(crate) fn moving_clock_keys(
    path: &CubicPath,
    map: &ArcLengthMap,
    holds: Holds,
) -> Vec<(f64, f64)> {
    let knots = path.knots();
    let length = map.total();
    if path.is_point() || length <= 0.0 {
        return Vec::new();
    }
    let mut clock = vec![0.0];
    let mut dist = vec![0.0];
    for i in 0..knots.len() - 1 {
        let seg = map.length_between(knots[i], knots[i + 1]);
        let held = holds == Holds::Keep && seg <= HOLD_REL_LENGTH * length;
        let dt = if held { 0.0 } else { knots[i + 1] - knots[i] };
        clock.push(clock[i] + dt);
        dist.push(dist[i] + seg);
    }
    let total = *clock.last().expect("knots");
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(clock.len());
    for (c, s) in clock.into_iter().zip(dist) {
        let p = (c / total, (s / length).min(1.0));
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    out
}
