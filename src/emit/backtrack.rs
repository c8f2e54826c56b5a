//! Emission for eases that back up (back, elastic, bounce, and any spec
//! whose distance falls somewhere): the object moves back along the path,
//! and where the eased distance leaves [0, L] it leaves the path along the
//! end's tangent, by the distance the ease asks for (the curve extended as
//! a straight line).
//!
//! Keys sit on that extended path at the eased distance σ(τ), at the grid
//! times, at every turn of the motion (a local extreme of σ, smooth or a
//! bounce's kink), where σ crosses a corner or an end of the path, and
//! wherever an interval's played motion strays from σ by more than
//! the targets' backtrack stray of the length, or cuts an input key by more than the
//! keys_off allowance (adaptive bisection, as [`super::schedule`] refines
//! for fast eases). Between two keys σ is monotone, so each interval plays
//! one way along the path. Chords are not equalized: the speed varies by
//! design, and the ease's distance is the target.

use super::schedule::merge_keys;
use super::Timing;
use crate::curve::{CubicPath, CubicSegment, Curve};
use crate::geometry::{distance_to_segment, one_sided_direction, Side};
use crate::numeric::f32::f32_round;
use crate::numeric::golden::golden_min;
use crate::retime::TimeWarp;
use crate::targets::Targets;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Samples of the moving clock on which turns and crossings are looked
/// for (elastic's fastest swing spans over a hundred of them).
const SCAN: usize = 8192;

/// Deepest bisection of one interval (2⁻³⁰ of a frame is below f32 time
/// resolution for any clip).
const DEPTH: usize = 30;

/// Golden-section steps that place a turn (80: 2e-17 of two scan steps).
const TURN_STEPS: usize = 80;

/// The extended path and its warp: position at output time τ.
struct Played<'p> {
    path: &'p CubicPath,
    warp: &'p TimeWarp,
    start: DVec3,
    end: DVec3,
    /// Unit directions of motion leaving the start, and arriving at the end.
    ahead: DVec3,
    behind: DVec3,
}

impl Played<'_> {
    fn new<'p>(path: &'p CubicPath, warp: &'p TimeWarp) -> Played<'p> {
        let (t0, t1) = path.domain();
        Played {
            path,
            warp,
            start: path.position(t0),
            end: path.position(t1),
            ahead: one_sided_direction(path, t0, Side::After),
            behind: one_sided_direction(path, t1, Side::Before),
        }
    }

    /// The point at signed distance `sigma` along the extended path.
    fn at_distance(&self, sigma: f64, tau: f64) -> DVec3 {
        let length = self.warp.length();
        if sigma < 0.0 {
            self.start + self.ahead * sigma
        } else if sigma > length {
            self.end + self.behind * (sigma - length)
        } else {
            self.path.position(self.warp.original_time(tau))
        }
    }

    /// Position at output time `tau`; a time within a hold's span as its
    /// ends are written (f32) stands at the hold's point, so the written
    /// hold stands exactly still.
    fn at(&self, tau: f64) -> DVec3 {
        match self.held(tau) {
            Some(t) => self.path.position(t),
            None => self.at_distance(self.warp.distance(tau), tau),
        }
    }

    /// The original time at output time `tau` when it falls in a hold's
    /// span as its ends are written (f32): the hold's own clock, clamped
    /// to it.
    fn held(&self, tau: f64) -> Option<f64> {
        self.warp.holds().iter().find_map(|h| {
            let end = h.start + h.duration;
            let (a, b) = (f32_round(h.start).min(h.start), f32_round(end).max(end));
            (tau >= a && tau <= b).then(|| {
                (h.original_start + (tau - h.start))
                    .clamp(h.original_start, h.original_start + h.duration)
            })
        })
    }

    /// The original (path) time shown at output time `tau`.
    fn original_time(&self, tau: f64) -> f64 {
        self.held(tau)
            .unwrap_or_else(|| self.warp.original_time(tau))
    }

    /// Velocity at output time `tau`, per second, from the side `side`
    /// (the two differ at a bounce's kink).
    fn velocity(&self, tau: f64, side: Side) -> DVec3 {
        let (t0, t1) = self.warp.domain();
        let h = 1e-9 * (t1 - t0);
        let probe = match side {
            Side::Before => (tau - h).max(t0),
            Side::After => (tau + h).min(t1),
        };
        let speed = self.warp.speed(probe);
        let sigma = self.warp.distance(probe);
        let length = self.warp.length();
        let dir = if sigma < 0.0 {
            self.ahead
        } else if sigma > length {
            self.behind
        } else {
            let t = self.warp.original_time(probe);
            let v = self.path.velocity(t);
            if v.length() > 0.0 {
                v.normalize()
            } else {
                one_sided_direction(self.path, t, Side::After)
            }
        };
        dir * speed
    }
}

/// Emits keys for `path` under `warp`, whose ease backs up (see the
/// module docs), and the path time of each LINEAR key (the end's on the
/// extensions); `None` for CUBICSPLINE.
pub(super) fn emit_backtrack(
    path: &CubicPath,
    warp: &TimeWarp,
    (timing, cubic, max_keys): (Timing, bool, usize),
    targets: &Targets,
) -> (Track, Option<Vec<f64>>) {
    let played = Played::new(path, warp);
    let mut times = key_times(warp, timing);
    let length = warp.length();
    // under a stated bound the played path keeps within it (path_err),
    // which stands for keys_off; else the input keys within half the
    // keys_off target
    let bound = super::tolerance(path, timing);
    let stray = targets.backtrack_stray() * length;
    let refine = Refine {
        played: &played,
        cubic,
        tol: bound.map_or(stray, |d| d.min(stray)),
        knots: knot_distances(path, warp),
        knot_tol: bound.unwrap_or(targets.knot_off() * length),
    };
    let mut out = vec![times[0]];
    let mut spare = max_keys.saturating_sub(times.len());
    for w in times.windows(2) {
        refine.split(w[0], w[1], 0, &mut spare, &mut out);
        out.push(w[1]);
    }
    times = out;
    let mut values = Vec::with_capacity(times.len() * if cubic { 9 } else { 3 });
    for &tau in &times {
        let p = played.at(tau);
        if cubic {
            let vin = played.velocity(tau, Side::Before);
            values.extend([vin.x, vin.y, vin.z].map(f32_round));
        }
        values.extend([p.x, p.y, p.z].map(f32_round));
        if cubic {
            let vout = played.velocity(tau, Side::After);
            values.extend([vout.x, vout.y, vout.z].map(f32_round));
        }
    }
    let path_times = (!cubic).then(|| times.iter().map(|&t| played.original_time(t)).collect());
    let track = Track {
        times,
        width: 3,
        interpolation: if cubic {
            Interpolation::CubicSpline
        } else {
            Interpolation::Linear
        },
        values,
    };
    (track, path_times)
}

/// The arc length at each inner knot of `path`, increasing.
fn knot_distances(path: &CubicPath, warp: &TimeWarp) -> Vec<f64> {
    let knots = path.knots();
    knots[1..knots.len().saturating_sub(1)]
        .iter()
        .map(|&t| warp.arc_length_at(t))
        .collect()
}

/// The grid of `timing` with every turn of the motion, and every crossing
/// of a corner or an end of the path, merged in (f32, increasing).
fn key_times(warp: &TimeWarp, timing: Timing) -> Vec<f64> {
    let moving = warp.moving_time();
    let f = |m: f64| warp.distance_on_clock(m);
    let clock: Vec<f64> = (0..=SCAN)
        .map(|i| moving * i as f64 / SCAN as f64)
        .collect();
    let values: Vec<f64> = clock.iter().map(|&m| f(m)).collect();
    let mut events: Vec<f64> = Vec::new();
    // turns: local extremes of the distance, placed by golden section
    for i in 1..SCAN {
        let (a, b) = (values[i] - values[i - 1], values[i + 1] - values[i]);
        if a * b < 0.0 {
            let sign = if a > 0.0 { -1.0 } else { 1.0 };
            let m = golden_min(|m| sign * f(m), clock[i - 1], clock[i + 1], TURN_STEPS);
            events.push(m);
        }
    }
    // crossings of the ends and of corners, by bisection
    let mut levels = vec![0.0, warp.length()];
    levels.extend(warp.corners().iter().map(|&t| warp.arc_length_at(t)));
    for level in levels {
        for i in 0..SCAN {
            let (a, b) = (values[i] - level, values[i + 1] - level);
            if a * b < 0.0 {
                let (mut lo, mut hi) = (clock[i], clock[i + 1]);
                for _ in 0..64 {
                    let mid = 0.5 * (lo + hi);
                    if (f(mid) - level) * a > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                events.push(0.5 * (lo + hi));
            }
        }
    }
    let mut breaks: Vec<f64> = events
        .into_iter()
        .map(|m| warp.output_time_of_clock(m))
        .chain(
            warp.holds()
                .iter()
                .flat_map(|h| [h.start, h.start + h.duration]),
        )
        .collect();
    let (t0, t1) = warp.domain();
    breaks.retain(|&t| t > t0 && t < t1);
    breaks.sort_by(f64::total_cmp);
    merge_keys(warp, timing, &breaks)
}

/// The adaptive bisection that keeps each interval's motion on the eased
/// one and its chord on the input keys.
struct Refine<'r, 'p> {
    played: &'r Played<'p>,
    cubic: bool,
    /// Largest stray of the played position (scene units).
    tol: f64,
    /// Arc length of each inner knot, increasing.
    knots: Vec<f64>,
    /// Largest distance of a knot from a LINEAR chord (scene units).
    knot_tol: f64,
}

impl Refine<'_, '_> {
    /// Appends to `out` the keys that the interval from `a` to `b` needs
    /// inside it, in order (`spare`: how many may still be added).
    fn split(&self, a: f64, b: f64, depth: usize, spare: &mut usize, out: &mut Vec<f64>) {
        if *spare == 0 || depth >= DEPTH {
            return;
        }
        let Some(at) = self.needs_key(a, b) else {
            return;
        };
        let mid = f32_round(at);
        if mid <= a || mid >= b {
            return;
        }
        *spare -= 1;
        self.split(a, mid, depth + 1, spare, out);
        out.push(mid);
        self.split(mid, b, depth + 1, spare, out);
    }

    /// Where the interval from `a` to `b` needs a key, if it does: at an
    /// input key its chord cuts, else at its middle when it strays.
    fn needs_key(&self, a: f64, b: f64) -> Option<f64> {
        let p = self.played;
        let (pa, pb) = (p.at(a), p.at(b));
        let (va, vb) = if self.cubic {
            let dt = b - a;
            (
                p.velocity(a, Side::After) * dt,
                p.velocity(b, Side::Before) * dt,
            )
        } else {
            (DVec3::ZERO, DVec3::ZERO)
        };
        let hermite = CubicSegment::hermite(pa, va, pb, vb);
        let shown = |u: f64| {
            if self.cubic {
                hermite.eval(u)
            } else {
                pa.lerp(pb, u)
            }
        };
        if let Some(t) = self.cut_knot((a, b), (pa, pb), &shown) {
            return Some(t);
        }
        let strays = [0.25, 0.5, 0.75]
            .into_iter()
            .any(|u| shown(u).distance(p.at(a + (b - a) * u)) > self.tol);
        strays.then_some(0.5 * (a + b))
    }

    /// The output time at which the interval from `a` to `b` (playing
    /// `shown(u)`, from `pa` to `pb`) passes the input key it cuts by the
    /// most, if it cuts one by more than the allowance: LINEAR measures
    /// each key's distance from the chord, CUBICSPLINE from the point
    /// played when the eased motion passes the key.
    fn cut_knot(
        &self,
        (a, b): (f64, f64),
        (pa, pb): (DVec3, DVec3),
        shown: &dyn Fn(f64) -> DVec3,
    ) -> Option<f64> {
        let warp = self.played.warp;
        let (sa, sb) = (warp.distance(a), warp.distance(b));
        let (lo, hi) = (sa.min(sb), sa.max(sb));
        let first = self.knots.partition_point(|&s| s <= lo);
        let last = self.knots.partition_point(|&s| s < hi);
        if first >= last {
            return None;
        }
        let path = self.played.path;
        // σ is monotone between the two keys: bisection for a crossing
        let crossing = |level: f64| {
            let (mut x, mut y) = (a, b);
            for _ in 0..64 {
                let mid = 0.5 * (x + y);
                if (warp.distance(mid) - level) * (sa - level) > 0.0 {
                    x = mid;
                } else {
                    y = mid;
                }
            }
            0.5 * (x + y)
        };
        let (level, off) = self.knots[first..last]
            .iter()
            .map(|&s| {
                let q = path.position(warp.path_time_at(s));
                let off = if self.cubic {
                    shown((crossing(s) - a) / (b - a)).distance(q)
                } else {
                    distance_to_segment(q, pa, pb)
                };
                (s, off)
            })
            .fold((0.0, 0.0f64), |best, x| if x.1 > best.1 { x } else { best });
        (off > self.knot_tol).then(|| crossing(level))
    }
}

/// Samples per CUBICSPLINE interval at which [`backtrack_path_err`]
/// compares the played Hermite with the extended path.
const ERR_SAMPLES: usize = 32;

/// path_err of `track`, emitted by [`emit_backtrack`] from `path` under
/// `warp` with the stated bound `limit` (scene units): the farthest the
/// played path strays from the path extended along its end tangents as
/// far as the ease takes it. LINEAR: the bound of
/// [`crate::metrics::path_err`] on the extended path (proved);
/// CUBICSPLINE: the distance of the played Hermite from the eased point
/// at [`ERR_SAMPLES`] times per interval (sampled).
pub(crate) fn backtrack_path_err(
    path: &CubicPath,
    warp: &TimeWarp,
    track: &Track,
    limit: f64,
) -> f64 {
    let played = Played::new(path, warp);
    if track.interpolation == Interpolation::CubicSpline {
        return sampled_err(&played, track);
    }
    let sigma: Vec<f64> = track.times.iter().map(|&t| warp.distance(t)).collect();
    let Some((extended, times)) = extended_path(&played, track, &sigma) else {
        return f64::INFINITY;
    };
    crate::metrics::path_err(&extended, track, &times, limit).unwrap_or(f64::INFINITY)
}

/// The distance of a CUBICSPLINE `track`'s played Hermite from the eased
/// point of `played`, at [`ERR_SAMPLES`] times per interval.
fn sampled_err(played: &Played<'_>, track: &Track) -> f64 {
    let key = |k: usize| -> [DVec3; 3] {
        let v = &track.values[9 * k..9 * k + 9];
        [0, 3, 6].map(|j| DVec3::new(v[j], v[j + 1], v[j + 2]))
    };
    let mut worst = 0.0f64;
    for k in 1..track.len() {
        let (a, b) = (track.times[k - 1], track.times[k]);
        let (ka, kb) = (key(k - 1), key(k));
        let seg = CubicSegment::hermite(ka[1], ka[2] * (b - a), kb[1], kb[0] * (b - a));
        for j in 0..=ERR_SAMPLES {
            let u = j as f64 / ERR_SAMPLES as f64;
            worst = worst.max(seg.eval(u).distance(played.at(a + u * (b - a))));
        }
    }
    worst
}

/// The path of `played` extended along its end tangents as far as the
/// eased distances `sigma` of `track`'s keys go, and each key's time on
/// it (an extension runs over one second before or after the path).
fn extended_path(
    played: &Played<'_>,
    track: &Track,
    sigma: &[f64],
) -> Option<(CubicPath, Vec<f64>)> {
    let (path, length) = (played.path, played.warp.length());
    let below = -sigma.iter().copied().fold(0.0, f64::min);
    let above = sigma.iter().copied().fold(length, f64::max) - length;
    let (t0, t1) = path.domain();
    let mut knots = path.knots().to_vec();
    let mut segments = path.segments().to_vec();
    if below > 0.0 {
        knots.insert(0, t0 - 1.0);
        segments.insert(
            0,
            CubicSegment::line(played.start - played.ahead * below, played.start),
        );
    }
    if above > 0.0 {
        knots.push(t1 + 1.0);
        segments.push(CubicSegment::line(
            played.end,
            played.end + played.behind * above,
        ));
    }
    let extended = CubicPath::new(knots, segments).ok()?;
    let times: Vec<f64> = track
        .times
        .iter()
        .zip(sigma)
        .map(|(&tau, &s)| {
            if s < 0.0 {
                t0 + s / below
            } else if s > length {
                t1 + (s - length) / above
            } else {
                played.original_time(tau)
            }
        })
        .collect();
    Some((extended, times))
}
