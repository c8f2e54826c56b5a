//! CUBICSPLINE emission: keys on the curve at the target arc length with
//! tangents `T̂ · dσ/dτ` (unit tangent times the target speed, per second
//! as glTF requires), one-sided where the target speed is (the ends of a
//! hold), capped so that no Hermite overshoots its chord, then refined
//! where the played speed strays ([`refine`]). The values are written in
//! f32 along the chain (`quantize`), tangents to nearest, and the
//! refinement judges the keys as written.

use super::quantize::{round_between, round_chain};
use super::schedule::cubic_times;
use super::targets::CUBIC_SPEED_TOL;
use super::Timing;
use crate::curve::{CubicPath, CubicSegment, Curve};
use crate::numeric::f32::{f32_round, f32_round3};
use crate::retime::{one_sided_direction, Side, TimeWarp};
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Rounds of CUBICSPLINE refinement (each may halve an interval; the round
/// whose worst interval, as written, is best is kept).
const CUBIC_REFINE_PASSES: usize = 16;

/// Intervals shorter than this are not split further, seconds (10 µs:
/// f32 output times resolve it up to about 80 s).
const CUBIC_MIN_INTERVAL_S: f64 = 1e-5;

/// The floor of the first rounds, seconds: intervals are split down to
/// this first, for at most [`CUBIC_COARSE_PASSES`] rounds, and to
/// [`CUBIC_MIN_INTERVAL_S`] after.
const CUBIC_COARSE_INTERVAL_S: f64 = 1e-4;

/// Most rounds at [`CUBIC_COARSE_INTERVAL_S`].
const CUBIC_COARSE_PASSES: usize = 10;

/// Interior points per interval at which refinement checks the speed.
const CUBIC_CHECK_SAMPLES: usize = 16;

/// A Hermite whose end slopes are at most this many times its secant's
/// does not overshoot it (dimensionless; the monotonicity region α, β ≤ 3
/// of Fritsch & Carlson, SIAM J. Numer. Anal. 17, 1980).
const TANGENT_SECANT_CAP: f64 = 3.0;

/// A key's one-sided target speed is read this many f32 epsilons of its
/// time (at least 1 s) to its side, beyond the f32 rounding of key times.
const SIDE_EPS: f64 = 4.0 * f32::EPSILON as f64;

/// Where the ease's speed is not finite, the mean speed over this fraction
/// of the interval on that side stands in for it (dimensionless).
const INFINITE_SPEED_SPAN: f64 = 1e-3;

/// CUBICSPLINE keys for `path` under `warp`: the grid of `timing` merged
/// with the warp's breakpoints and every input key's output time, with
/// keys where the ease bends too fast for the key rate (with `--fps`, see
/// `schedule`), then refined for speed (see [`refine`]).
pub(super) fn emit_cubic(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    timing: Timing,
    max_keys: usize,
) -> Track {
    // (key time as f32, exact output time, original time) of the hold
    // ends and corners: at those keys the original time comes from the
    // exact breakpoint (rounding its time to f32 could land a hair inside
    // a hold, or, at a cusp, move the original time a long way); a key at
    // an input key sits where the warp is at its rounded time instead, a
    // hair off the key, since a key off its own time by δ would play
    // δ / Δτ off the speed over an interval Δτ, which the refinement
    // below would only make worse by shortening Δτ
    let breaks: Vec<(f64, f64, f64)> = warp
        .breakpoints(false)
        .into_iter()
        .map(|(tau, t)| (f32_round(tau), tau, t))
        .collect();
    let exact_taus: Vec<f64> = warp.breakpoints(true).iter().map(|b| b.0).collect();
    let times = cubic_times(warp, timing, &exact_taus, max_keys);
    let originals: Vec<f64> = times
        .iter()
        .map(|&tau| {
            let i = breaks.partition_point(|b| b.0 < tau);
            breaks
                .get(i)
                .filter(|b| b.0 == tau)
                .map_or_else(|| warp.original_time(tau), |b| b.2)
        })
        .collect();
    refine(path, warp, (&times, &originals), max_keys)
}

/// A CUBICSPLINE key at output time `tau`, original time `t`:
/// `[in-tangent, value, out-tangent]`, tangents per second, one-sided.
fn cubic_key(path: &CubicPath, warp: &TimeWarp<'_>, tau: f64, t: f64) -> [DVec3; 3] {
    let (t0, t1) = warp.domain();
    // the outer tangent of an end key is never played: it mirrors the
    // inner one (the ease's own speed there may be infinite, e.g.
    // ease-out-circ at its start)
    let v_in = one_sided_speed(warp, tau, if tau > t0 { t0 } else { t1 });
    let v_out = one_sided_speed(warp, tau, if tau < t1 { t1 } else { t0 });
    [
        one_sided_direction(path, t, Side::Before) * v_in,
        path.position(t),
        one_sided_direction(path, t, Side::After) * v_out,
    ]
}

/// Largest deviation of the played Hermite speed from the target speed
/// over the interval from key `a` to key `b`, as a fraction of `mean`
/// (sampled at [`CUBIC_CHECK_SAMPLES`] interior points).
fn cubic_interval_error(
    warp: &TimeWarp<'_>,
    a: (f64, &[DVec3; 3]),
    b: (f64, &[DVec3; 3]),
    mean: f64,
) -> f64 {
    let dt = b.0 - a.0;
    let seg = CubicSegment::hermite(a.1[1], a.1[2] * dt, b.1[1], b.1[0] * dt);
    (0..CUBIC_CHECK_SAMPLES)
        .map(|j| {
            let u = (j as f64 + 0.5) / CUBIC_CHECK_SAMPLES as f64;
            (seg.deriv(u).length() / dt - warp.speed(a.0 + u * dt)).abs() / mean
        })
        .fold(0.0, f64::max)
}

/// One CUBICSPLINE key: output time, and in-tangent, value, out-tangent.
type CubicKey = (f64, [DVec3; 3]);

/// The time and value of a key's neighbour, if it has one.
type Neighbour = Option<(f64, DVec3)>;

/// CUBICSPLINE emission with refinement: after placing the keys, any
/// interval whose played speed strays from the target by more than
/// [`CUBIC_SPEED_TOL`] of the mean speed gets a key at its middle, for up
/// to [`CUBIC_REFINE_PASSES`] rounds and down to intervals of
/// [`CUBIC_COARSE_INTERVAL_S`] first, then [`CUBIC_MIN_INTERVAL_S`],
/// where its two halves are better than it with the keys as written (f32
/// values rounded along the chain). On smooth, densely keyed paths no key
/// is added; keys are added only where one Hermite per frame cannot follow
/// the re-timed curve (a tight bend inside a short input segment). Of the
/// rounds, the one whose worst interval is best as written is kept (a
/// split judged better as written can still leave the chain rounding of
/// its run worse). The keys returned are the f32 values written.
fn refine(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    (times, originals): (&[f64], &[f64]),
    max_keys: usize,
) -> Track {
    let (t0, t1) = warp.domain();
    let refiner = Refiner {
        path,
        warp,
        mean: (warp.length() / (t1 - t0)).max(f64::MIN_POSITIVE),
        max_keys,
    };
    let mut keys: Vec<CubicKey> = times
        .iter()
        .zip(originals)
        .map(|(&tau, &t)| (tau, cubic_key(path, warp, tau, t)))
        .collect();
    let mut best: Option<Round> = None;
    // the coarse floor first, as long as it splits (for at most
    // CUBIC_COARSE_PASSES rounds), then the fine one: the best round is
    // then never worse than the coarse floor's alone
    let mut floor = CUBIC_COARSE_INTERVAL_S;
    // (one more pass than splits: the last only measures)
    for pass in 0..=CUBIC_REFINE_PASSES {
        let p = refiner.pass(&keys, floor, pass == CUBIC_REFINE_PASSES);
        if best.as_ref().is_none_or(|b| p.worst < b.worst) {
            best = Some(Round {
                worst: p.worst,
                keys,
                written: p.written,
            });
        }
        keys = p.refined;
        if floor > CUBIC_MIN_INTERVAL_S && (!p.added || pass + 1 >= CUBIC_COARSE_PASSES) {
            floor = CUBIC_MIN_INTERVAL_S;
        } else if !p.added {
            break;
        }
    }
    written_track(best.expect("the first pass measures"))
}

/// The keys of one refinement round, their values as written and their
/// worst interval error (as written).
struct Round {
    worst: f64,
    keys: Vec<CubicKey>,
    written: Vec<DVec3>,
}

/// What one refinement pass measured and split.
struct Pass {
    /// The values of the keys measured, as written.
    written: Vec<DVec3>,
    /// Their worst interval error, as written.
    worst: f64,
    /// The keys with the splits made.
    refined: Vec<CubicKey>,
    /// Whether any split was made.
    added: bool,
}

/// What every refinement pass works with.
struct Refiner<'a, 'w> {
    path: &'a CubicPath,
    warp: &'a TimeWarp<'w>,
    /// The mean speed, scene units per second.
    mean: f64,
    max_keys: usize,
}

impl Refiner<'_, '_> {
    /// Measures every interval of `keys` as written and, unless `last`,
    /// splits those that stray by more than [`CUBIC_SPEED_TOL`] and are at
    /// least twice `floor` (seconds) long, where [`Self::split`] finds the
    /// halves better.
    fn pass(&self, keys: &[CubicKey], floor: f64, last: bool) -> Pass {
        // the errors are those of the keys as written: f32 values, rounded
        // along the chain
        let exact: Vec<DVec3> = keys.iter().map(|k| k.1[1]).collect();
        let written = round_runs(&exact);
        let shown = as_written(keys, &written);
        let mut refined: Vec<CubicKey> = Vec::with_capacity(keys.len());
        let mut added = false;
        let mut worst = 0.0f64;
        for i in 0..keys.len() {
            refined.push(keys[i]);
            let Some(next) = keys.get(i + 1) else { break };
            let (a, b) = (keys[i].0, next.0);
            let err =
                cubic_interval_error(self.warp, (a, &shown[i]), (b, &shown[i + 1]), self.mean);
            worst = worst.max(err);
            // (keys already taken and still to come may not pass max_keys)
            let full = refined.len() + (keys.len() - i) >= self.max_keys;
            if err <= CUBIC_SPEED_TOL || b - a < 2.0 * floor || last || full {
                continue;
            }
            if let Some(mid) = self.split(keys, i, (&exact, &shown), err) {
                refined.push(mid);
                added = true;
            }
        }
        Pass {
            written,
            worst,
            refined,
            added,
        }
    }

    /// The key at the middle of interval `i` of `keys` (`exact`: their
    /// values, `shown`: as written), when its two halves as they would be
    /// written are better than the interval's error `err`.
    fn split(
        &self,
        keys: &[CubicKey],
        i: usize,
        (exact, shown): (&[DVec3], &[[DVec3; 3]]),
        err: f64,
    ) -> Option<CubicKey> {
        let (path, warp, mean) = (self.path, self.warp, self.mean);
        let (a, b) = (keys[i].0, keys[i + 1].0);
        let (ka, kb) = (shown[i], shown[i + 1]);
        let mid = f32_round(0.5 * (a + b));
        if !(mid > a && mid < b) {
            return None;
        }
        let km = cubic_key(path, warp, mid, warp.original_time(mid));
        // f32 key values cap what a split can reach (a half of length h
        // plays the rounding of its ends over its chord, about
        // ulp(|p|)/(v·h) of the speed at worst): a split is made only where
        // its halves, as they would be written, are better (their tangents
        // capped by the halves' chords)
        let mid_value = round_between(
            km[1],
            (ka[1], (km[1] - exact[i]).length_squared()),
            (kb[1], (exact[i + 1] - km[1]).length_squared()),
        );
        let at = |j: Option<usize>| time_and_value(keys, j);
        let written_mid = shown_key((mid, km), (at(Some(i)), at(Some(i + 1))), mid_value);
        let ka_half = shown_key(keys[i], (at(i.checked_sub(1)), Some((mid, km[1]))), ka[1]);
        let kb_half = shown_key(keys[i + 1], (Some((mid, km[1])), at(Some(i + 2))), kb[1]);
        let halves = cubic_interval_error(warp, (a, &ka_half), (mid, &written_mid), mean).max(
            cubic_interval_error(warp, (mid, &written_mid), (b, &kb_half), mean),
        );
        (halves < err).then_some((mid, km))
    }
}

/// The track of the kept round: the keys as written (f32), so that what is
/// measured is what plays.
fn written_track(round: Round) -> Track {
    let Round {
        mut keys, written, ..
    } = round;
    let shown = as_written(&keys, &written);
    for (k, [t_in, p, t_out]) in keys.iter_mut().zip(shown) {
        k.1 = [f32_round3(t_in), p, f32_round3(t_out)];
    }
    Track {
        times: keys.iter().map(|k| k.0).collect(),
        width: 3,
        interpolation: Interpolation::CubicSpline,
        values: keys
            .iter()
            .flat_map(|k| k.1)
            .flat_map(|v| [v.x, v.y, v.z])
            .collect(),
    }
}

/// The tangents of `key` (output time, `[in, value, out]`) with the
/// in-tangent no longer than [`TANGENT_SECANT_CAP`] times the speed of
/// the chord from the key before (`prev`: its time and value) and the
/// out-tangent likewise toward `next`: where the target speed is far
/// above the interval's mean (an ease whose speed is unbounded, e.g.
/// ease-in-out-circ at its middle, with a key there) the full tangent
/// would carry the played distance past the next key and back. A chord
/// of zero length (a hold, or a loop that closes within the interval)
/// caps nothing.
fn capped(key: CubicKey, prev: Neighbour, next: Neighbour) -> [DVec3; 3] {
    let (tau, [t_in, p, t_out]) = key;
    let cap = |t: DVec3, other: Neighbour| match other {
        Some((to, q)) if to != tau => {
            let limit = TANGENT_SECANT_CAP * (q - p).length() / (to - tau).abs();
            let len = t.length();
            if limit > 0.0 && len > limit {
                t * (limit / len)
            } else {
                t
            }
        }
        _ => t,
    };
    [cap(t_in, prev), p, cap(t_out, next)]
}

/// `key` as a player gets it: its tangents capped by the chords to its
/// neighbours `(prev, next)` ([`capped`]) and its value `value` (as
/// written, f32).
fn shown_key(key: CubicKey, (prev, next): (Neighbour, Neighbour), value: DVec3) -> [DVec3; 3] {
    let mut k = capped(key, prev, next);
    k[1] = value;
    k
}

/// Time and exact value of key `j` of `keys`, if there is one.
fn time_and_value(keys: &[CubicKey], j: Option<usize>) -> Neighbour {
    j.and_then(|j| keys.get(j)).map(|k| (k.0, k.1[1]))
}

/// Every key of `keys` as a player gets it ([`shown_key`], with its value
/// as `written`).
fn as_written(keys: &[CubicKey], written: &[DVec3]) -> Vec<[DVec3; 3]> {
    (0..keys.len())
        .map(|i| {
            let around = (
                time_and_value(keys, i.checked_sub(1)),
                time_and_value(keys, Some(i + 1)),
            );
            shown_key(keys[i], around, written[i])
        })
        .collect()
}

/// The key values rounded to f32 so that consecutive keys keep their
/// differences' lengths ([`round_chain`] over each run between keys that
/// stand still: equal consecutive values stay equal).
fn round_runs(points: &[DVec3]) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(points.len());
    let mut start = 0;
    while start < points.len() {
        let mut end = start + 1;
        while end < points.len() && points[end] != points[end - 1] {
            end += 1;
        }
        // (a run from `start` to `end - 1`; its first point joins the
        // run before when it stands still there)
        let mut run = points[start..end].to_vec();
        run[0] = match out.last() {
            Some(&p) if points[start] == points[start - 1] => p,
            _ => f32_round3(run[0]),
        };
        out.extend(round_chain(&run));
        start = end;
    }
    out
}

/// The target speed at key time `tau` on the side of the neighbouring key
/// time `toward` (scene units per second). Where the ease's speed is not
/// finite (a vertical tangent, e.g. ease-in-circ at t = 1) the mean speed
/// over the first [`INFINITE_SPEED_SPAN`] of the interval on that side is
/// used.
fn one_sided_speed(warp: &TimeWarp<'_>, tau: f64, toward: f64) -> f64 {
    let h = toward - tau;
    if h == 0.0 {
        return warp.speed(tau);
    }
    // beyond the f32 rounding of key times, so a key at a hold's end
    // (rounded a hair into the hold) still sees the motion after it
    let eps = SIDE_EPS * (1.0 + tau.abs());
    let v = warp.speed(tau + eps * h.signum());
    if v.is_finite() {
        return v;
    }
    let dt = INFINITE_SPEED_SPAN * h;
    (warp.distance(tau + dt) - warp.distance(tau)) / dt
}
