//! CUBICSPLINE emission: keys on the curve at the target arc length with
//! tangents `T̂ · dσ/dτ` (unit tangent times the target speed, per second
//! as glTF requires), one-sided where the target speed is (the ends of a
//! hold), capped so that no Hermite overshoots its chord, then refined
//! where the played speed strays ([`refine`]). The values are written in
//! f32 along the chain (`quantize`), tangents to nearest, and the
//! refinement judges the keys as written.

use super::quantize::{round_between, round_chain};
use super::schedule::cubic_times;
use super::Timing;
use crate::curve::{CubicPath, CubicSegment, Curve};
use crate::geometry::{one_sided_direction, Side};
use crate::numeric::f32::{f32_round, f32_round3};
use crate::numeric::golden::golden_max;
use crate::retime::TimeWarp;
use crate::targets::Targets;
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
    warp: &TimeWarp,
    (timing, max_keys): (Timing, usize),
    targets: &Targets,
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
    // under a stated bound there is no grid: the refinement adds keys
    // where the path or the speed needs them
    let bound = super::tolerance(path, timing);
    let exact_taus: Vec<f64> = warp.breakpoints(true).iter().map(|b| b.0).collect();
    let times = cubic_times(warp, (timing, max_keys), &exact_taus, targets);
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
    let tol = targets.cubic_speed_tol();
    refine(path, warp, (&times, &originals), (max_keys, bound, tol))
}

/// A CUBICSPLINE key at output time `tau`, original time `t`:
/// `[in-tangent, value, out-tangent]`, tangents per second, one-sided.
fn cubic_key(path: &CubicPath, warp: &TimeWarp, tau: f64, t: f64) -> [DVec3; 3] {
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
    warp: &TimeWarp,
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
/// the speed tolerance (`tol`: a third of the CUBICSPLINE target) of the mean speed gets a key at its middle, for up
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
    warp: &TimeWarp,
    (times, originals): (&[f64], &[f64]),
    (max_keys, bound, tol): (usize, Option<f64>, f64),
) -> Track {
    let (t0, t1) = warp.domain();
    let refiner = Refiner {
        path,
        warp,
        mean: (warp.length() / (t1 - t0)).max(f64::MIN_POSITIVE),
        max_keys,
        bound,
        tol,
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
struct Refiner<'a> {
    path: &'a CubicPath,
    warp: &'a TimeWarp,
    /// The mean speed, scene units per second.
    mean: f64,
    max_keys: usize,
    /// The stated bound on the played path's distance from the curve,
    /// scene units, if any.
    bound: Option<f64>,
    /// An interval whose played speed strays by more than this is split
    /// (a share of the mean speed).
    tol: f64,
}

impl Refiner<'_> {
    /// Measures every interval of `keys` as written and, unless `last`,
    /// splits those that stray by more than `tol` and are at least twice `floor` (seconds) long, where [`Self::split`] finds the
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
        // a new in-tangent for the next key
        let mut next_in: Option<DVec3> = None;
        for i in 0..keys.len() {
            let mut key = keys[i];
            if let Some(t) = next_in.take() {
                key.1[0] = t;
            }
            refined.push(key);
            let Some(next) = keys.get(i + 1) else { break };
            let (a, b) = (keys[i].0, next.0);
            let err =
                cubic_interval_error(self.warp, (a, &shown[i]), (b, &shown[i + 1]), self.mean);
            // under a stated bound, the path's distance as a share of it
            let far = self.bound.map_or(0.0, |d| {
                let off =
                    hermite_bound(self.path, self.warp, (a, &shown[i]), (b, &shown[i + 1]), d);
                off / d
            });
            worst = worst.max(err.max(far * self.tol));
            // (keys already taken and still to come may not pass max_keys)
            let full = refined.len() + (keys.len() - i) >= self.max_keys;
            if (err <= self.tol && far <= 1.0) || b - a < 2.0 * floor || last || full {
                continue;
            }
            let split = if far > 1.0 {
                self.middle(i, keys).map(Change::Key)
            } else {
                self.split(keys, i, (&exact, &shown), err)
            };
            match split {
                Some(Change::Key(mid)) => refined.push(mid),
                Some(Change::In(t)) => next_in = Some(t),
                Some(Change::Out(t)) => {
                    if let Some(last) = refined.last_mut() {
                        last.1[2] = t;
                    }
                }
                None => continue,
            }
            added = true;
        }
        Pass {
            written,
            worst,
            refined,
            added,
        }
    }

    /// The key at the middle of interval `i` of `keys`, if f32 times
    /// leave room for one.
    fn middle(&self, i: usize, keys: &[CubicKey]) -> Option<CubicKey> {
        let (a, b) = (keys[i].0, keys[i + 1].0);
        let mid = f32_round(0.5 * (a + b));
        (mid > a && mid < b).then(|| {
            let t = self.warp.original_time(mid);
            (mid, cubic_key(self.path, self.warp, mid, t))
        })
    }

    /// The key at the middle of interval `i` of `keys` (`exact`: their
    /// values, `shown`: as written), when its two halves as they would be
    /// written are better than the interval's error `err`; failing that,
    /// the change at the interval's sharpest turn ([`Self::apex`]) where
    /// that plays better.
    fn split(
        &self,
        keys: &[CubicKey],
        i: usize,
        (exact, shown): (&[DVec3], &[[DVec3; 3]]),
        err: f64,
    ) -> Option<Change> {
        let km = self.middle(i, keys)?;
        let halves = self.halves(keys, i, (exact, shown), km);
        if halves < err {
            return Some(Change::Key(km));
        }
        self.apex(keys, i, (exact, shown))
            .filter(|&(_, e)| e < err.min(halves))
            .map(|(c, _)| c)
    }

    /// The worst of the two halves of interval `i` of `keys` split at key
    /// `km`, as they would be written. f32 key values cap what a split can
    /// reach (a half of length h plays the rounding of its ends over its
    /// chord, about ulp(|p|)/(v·h) of the speed at worst): a split is made
    /// only where its halves, as written (their tangents capped by the
    /// halves' chords), are better.
    fn halves(
        &self,
        keys: &[CubicKey],
        i: usize,
        (exact, shown): (&[DVec3], &[[DVec3; 3]]),
        (mid, km): CubicKey,
    ) -> f64 {
        let (warp, mean) = (self.warp, self.mean);
        let (a, b) = (keys[i].0, keys[i + 1].0);
        let (ka, kb) = (shown[i], shown[i + 1]);
        let mid_value = round_between(
            km[1],
            (ka[1], (km[1] - exact[i]).length_squared()),
            (kb[1], (exact[i + 1] - km[1]).length_squared()),
        );
        let at = |j: Option<usize>| time_and_value(keys, j);
        let written_mid = shown_key((mid, km), (at(Some(i)), at(Some(i + 1))), mid_value);
        let ka_half = shown_key(keys[i], (at(i.checked_sub(1)), Some((mid, km[1]))), ka[1]);
        let kb_half = shown_key(keys[i + 1], (Some((mid, km[1])), at(Some(i + 2))), kb[1]);
        cubic_interval_error(warp, (a, &ka_half), (mid, &written_mid), mean).max(
            cubic_interval_error(warp, (mid, &written_mid), (b, &kb_half), mean),
        )
    }

    /// A key at the sharpest turn of interval `i` of `keys` (largest
    /// curvature, sampled then narrowed by golden section), its in- and
    /// out-tangents along the chords to points on either side rather than
    /// the curve's own direction: a turn tighter than a Hermite can follow
    /// at the target speed is then played as a corner at full speed. Where
    /// the turn is at one of the interval's keys, that key's tangent into
    /// the interval takes the chord's direction instead. Of the chords at
    /// 2⁻ᵏ of the way to the interval's ends, k < [`APEX_REACHES`], the one
    /// that plays best is taken, with that error.
    fn apex(
        &self,
        keys: &[CubicKey],
        i: usize,
        (exact, shown): (&[DVec3], &[[DVec3; 3]]),
    ) -> Option<(Change, f64)> {
        let (path, warp) = (self.path, self.warp);
        let (a, b) = (keys[i].0, keys[i + 1].0);
        let (pa, pb) = (warp.original_time(a), warp.original_time(b));
        let t = sharpest(path, pa, pb)?;
        let tau = f32_round(warp.output_time(t));
        if tau >= b || tau <= a {
            return self.apex_at_key(keys, i, shown, tau >= b);
        }
        let (t0, t1) = warp.domain();
        let t = warp.original_time(tau).clamp(pa, pb);
        let p = path.position(t);
        let (v_in, v_out) = (
            one_sided_speed(warp, tau, t0),
            one_sided_speed(warp, tau, t1),
        );
        best(
            (0..APEX_REACHES)
                .filter_map(|k| {
                    let before = chord(path, t - reach(k) * (t - pa), t)?;
                    let after = chord(path, t, t + reach(k) * (pb - t))?;
                    let km = (tau, [before * v_in, p, after * v_out]);
                    Some((Change::Key(km), self.halves(keys, i, (exact, shown), km)))
                })
                .collect(),
        )
    }

    /// [`Self::apex`] where the turn is at a key of interval `i` (`at_end`:
    /// key `i + 1`, else key `i`): that key's tangent into the interval
    /// along the chord that plays best.
    fn apex_at_key(
        &self,
        keys: &[CubicKey],
        i: usize,
        shown: &[[DVec3; 3]],
        at_end: bool,
    ) -> Option<(Change, f64)> {
        let warp = self.warp;
        let (a, b) = (keys[i].0, keys[i + 1].0);
        let (pa, pb) = (warp.original_time(a), warp.original_time(b));
        let (t0, t1) = warp.domain();
        let err_with = |ka: &[DVec3; 3], kb: &[DVec3; 3]| {
            cubic_interval_error(warp, (a, ka), (b, kb), self.mean)
        };
        let tried = (0..APEX_REACHES).filter_map(|k| {
            if at_end {
                // the turn is at key b: its in-tangent along a chord
                let v = one_sided_speed(warp, b, t0);
                let dir = chord(self.path, pb - reach(k) * (pb - pa), pb)?;
                let mut kb = shown[i + 1];
                kb[0] = dir * v;
                Some((Change::In(dir * v), err_with(&shown[i], &kb)))
            } else {
                let v = one_sided_speed(warp, a, t1);
                let dir = chord(self.path, pa, pa + reach(k) * (pb - pa))?;
                let mut ka = shown[i];
                ka[2] = dir * v;
                Some((Change::Out(dir * v), err_with(&ka, &shown[i + 1])))
            }
        });
        best(tried.collect())
    }
}

/// The unit direction from the path's point at `from` to that at `to`,
/// `None` where they coincide.
fn chord(path: &CubicPath, from: f64, to: f64) -> Option<DVec3> {
    let d = path.position(to) - path.position(from);
    (d != DVec3::ZERO).then(|| d.normalize())
}

/// The share of the way to an interval's end the `k`-th apex chord
/// reaches: 2⁻ᵏ.
fn reach(k: u32) -> f64 {
    0.5f64.powi(k as i32)
}

/// The change that plays best (least error) of `c`.
fn best(c: Vec<(Change, f64)>) -> Option<(Change, f64)> {
    c.into_iter().min_by(|x, y| x.1.total_cmp(&y.1))
}

/// What a refinement makes of one interval: a key inside it, or a new
/// tangent into it at one of its ends.
#[derive(Debug, Clone, Copy)]
enum Change {
    /// A new key.
    Key(CubicKey),
    /// The in-tangent of the interval's second key.
    In(DVec3),
    /// The out-tangent of the interval's first key.
    Out(DVec3),
}

/// Chords tried on each side of an apex key by [`Refiner::apex`].
const APEX_REACHES: u32 = 6;

/// Samples of the curvature over an interval before the golden-section
/// narrowing of [`sharpest`].
const APEX_SAMPLES: usize = 64;

/// The path time of the largest curvature |r′ × r″| / |r′|³ of `path`
/// over `(ta, tb)`, if the curve moves there: the best of
/// [`APEX_SAMPLES`] interior samples, narrowed by golden section between
/// its neighbours.
fn sharpest(path: &CubicPath, ta: f64, tb: f64) -> Option<f64> {
    let kappa = |t: f64| path.curvature(t);
    let step = (tb - ta) / (APEX_SAMPLES + 1) as f64;
    if step.is_nan() || step <= 0.0 {
        return None;
    }
    let (best, _) = (1..=APEX_SAMPLES)
        .map(|j| (j, kappa(ta + step * j as f64)))
        .max_by(|x, y| x.1.total_cmp(&y.1))?;
    let (lo, hi) = (ta + step * (best - 1) as f64, ta + step * (best + 1) as f64);
    Some(golden_max(kappa, lo, hi, SHARPEST_STEPS))
}

/// Golden-section steps that narrow [`sharpest`] (40: 4e-9 of two samples).
const SHARPEST_STEPS: usize = 40;

/// Most halvings of one Hermite and curve pair by [`hermite_bound`].
const HERMITE_BOUND_DEPTH: u32 = 12;

/// An upper bound on the distance of the Hermite a player plays from key
/// `a` to key `b` (output time, `[in, value, out]` as written) from the
/// curve (scene units), decided against `limit`: the Hermite is paired
/// with the curve's arc over the same span, point for point by output
/// time (the curve at `warp`'s original time), piece by piece between the
/// curve's knots; the difference of two Bézier curves is the Bézier curve
/// of the differences of their control points, so its largest control
/// point bounds how far apart the pair is, and a pair above `limit` is
/// halved until it is not. Any pairing bounds the distance to the curve.
fn hermite_bound(
    path: &CubicPath,
    warp: &TimeWarp,
    (ta, ka): (f64, &[DVec3; 3]),
    (tb, kb): (f64, &[DVec3; 3]),
    limit: f64,
) -> f64 {
    let dt = tb - ta;
    if dt <= 0.0 {
        return 0.0;
    }
    let h = [
        ka[1],
        ka[1] + ka[2] * (dt / 3.0),
        kb[1] - kb[0] * (dt / 3.0),
        kb[1],
    ];
    let (pa, pb) = (warp.original_time(ta), warp.original_time(tb));
    // the output time at each knot of the curve inside the span
    let mut cuts: Vec<(f64, f64)> = vec![(ta, pa)];
    let knots = path.knots();
    let from = knots.partition_point(|&k| k <= pa);
    for &k in knots[from..].iter().take_while(|&&k| k < pb) {
        cuts.push((warp.output_time(k).clamp(ta, tb), k));
    }
    cuts.push((tb, pb));
    let pair = Pair { path, warp, limit };
    let mut worst = 0.0f64;
    for w in cuts.windows(2) {
        let ((a, t0), (b, t1)) = (w[0], w[1]);
        let hp = bezier_span(&h, (a - ta) / dt, (b - ta) / dt);
        worst = worst.max(pair.bound(&hp, (a, b), (t0, t1), 0));
        if worst > limit {
            break;
        }
    }
    worst
}

/// path_err of the CUBICSPLINE `track` emitted from `path` under `warp`
/// (scene units): the largest [`hermite_bound`] of its intervals as
/// written, decided against `limit` (the stated bound). It is an upper
/// bound: the played path is nowhere farther from the curve.
pub(super) fn played_bound(path: &CubicPath, warp: &TimeWarp, track: &Track, limit: f64) -> f64 {
    let key = |k: usize| -> [DVec3; 3] {
        let v = &track.values[9 * k..9 * k + 9];
        [0, 3, 6].map(|j| DVec3::new(v[j], v[j + 1], v[j + 2]))
    };
    (1..track.len())
        .map(|k| {
            let (a, b) = (key(k - 1), key(k));
            hermite_bound(
                path,
                warp,
                (track.times[k - 1], &a),
                (track.times[k], &b),
                limit,
            )
        })
        .fold(0.0, f64::max)
}

/// The curve, its warp and the limit of one [`hermite_bound`].
struct Pair<'a> {
    path: &'a CubicPath,
    warp: &'a TimeWarp,
    limit: f64,
}

impl Pair<'_> {
    /// The bound for the Hermite piece `h` (Bézier control points) over
    /// output times `(a, b)` against the curve over path times `(t0, t1)`
    /// (inside one segment), halved in output time while above the limit.
    fn bound(&self, h: &[DVec3; 4], (a, b): (f64, f64), (t0, t1): (f64, f64), depth: u32) -> f64 {
        let path = self.path;
        let (i, u0) = path.locate(t0);
        let seg = &path.segments()[i];
        let u1 = if t1 >= path.knots()[i + 1] {
            1.0
        } else {
            (t1 - path.knots()[i]) / path.segment_duration(i)
        };
        let s = crate::geometry::bezier_piece(seg, u0, u1.max(u0));
        let off = (0..4).map(|j| (h[j] - s[j]).length()).fold(0.0, f64::max);
        if off <= self.limit || depth >= HERMITE_BOUND_DEPTH {
            return off;
        }
        // halves in output time, each paired with the curve where the
        // warp is then
        let m = 0.5 * (a + b);
        let tm = self.warp.original_time(m).clamp(t0, t1);
        let (left, right) = (bezier_span(h, 0.0, 0.5), bezier_span(h, 0.5, 1.0));
        self.bound(&left, (a, m), (t0, tm), depth + 1)
            .max(self.bound(&right, (m, b), (tm, t1), depth + 1))
    }
}

/// The control points of the Bézier curve `b` over its parameters
/// `[u0, u1]` (de Casteljau, twice).
fn bezier_span(b: &[DVec3; 4], u0: f64, u1: f64) -> [DVec3; 4] {
    let seg = CubicSegment::bezier(b[0], b[1], b[2], b[3]);
    crate::geometry::bezier_piece(&seg, u0, u1)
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
fn one_sided_speed(warp: &TimeWarp, tau: f64, toward: f64) -> f64 {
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
