//! Played speed: its extremes, mean and spread over a track's intervals.

use super::{piece_iter, Piece};
use crate::curve::CubicSegment;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Played-speed statistics of one translation track.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SpeedStats {
    /// Played path length in scene units.
    pub length: f64,
    /// Last minus first key time, jumps left out, in seconds.
    pub duration: f64,
    /// Smallest played speed, scene units per second.
    pub min_speed: f64,
    /// Largest played speed, scene units per second.
    pub max_speed: f64,
    /// `length / duration`, scene units per second.
    pub mean_speed: f64,
    /// `max |v / v_mean − 1|` (dimensionless); 0 for a path of zero length.
    pub speed_dev: f64,
    /// Time-weighted standard deviation of speed over `mean_speed` (dimensionless).
    pub cv: f64,
    /// Seconds spent in holds: key intervals in which the node stands still
    /// (equal keys, and zero tangents for CUBICSPLINE).
    pub hold_time: f64,
    /// `speed_dev` over the moving intervals only, against
    /// `length / (duration − hold_time)`: how even the speed is while the
    /// node moves (dimensionless; 0 for a path of zero length).
    pub moving_speed_dev: f64,
}

/// Running sums of [`speed_stats`] over the played intervals.
struct SpeedSums {
    /// Played length, scene units.
    length: f64,
    /// ∫ v² dt, scene units² per second.
    speed_sq_time: f64,
    /// Slowest and fastest speed, scene units per second.
    min_speed: f64,
    max_speed: f64,
    /// Time spent standing still, seconds.
    hold_time: f64,
    /// Slowest and fastest speed outside holds, scene units per second.
    moving_min: f64,
    moving_max: f64,
    /// Time spent in jumps, seconds (left out of the duration).
    jump_time: f64,
}

impl Default for SpeedSums {
    fn default() -> Self {
        SpeedSums {
            length: 0.0,
            speed_sq_time: 0.0,
            min_speed: f64::INFINITY,
            max_speed: 0.0,
            hold_time: 0.0,
            moving_min: f64::INFINITY,
            moving_max: 0.0,
            jump_time: 0.0,
        }
    }
}

impl SpeedSums {
    /// Adds an interval of `dt` seconds (none if not positive, only its
    /// time if a `jump`) with its (length, ∫|P′|² du, slowest and fastest
    /// |P′| per unit u); `hold`: it stands still.
    fn add(
        &mut self,
        (dt, jump): (f64, bool),
        (len, sq, slow, fast): (f64, f64, f64, f64),
        hold: bool,
    ) {
        if dt <= 0.0 {
            return;
        }
        if jump {
            self.jump_time += dt;
            return;
        }
        if hold {
            self.hold_time += dt;
        }
        self.length += len;
        self.speed_sq_time += sq / dt;
        let (slow, fast) = (slow / dt, fast / dt);
        self.min_speed = self.min_speed.min(slow);
        self.max_speed = self.max_speed.max(fast);
        if !hold {
            self.moving_min = self.moving_min.min(slow);
            self.moving_max = self.moving_max.max(fast);
        }
    }
}

/// Played-speed statistics of a translation track (LINEAR or CUBICSPLINE,
/// width 3, at least two keys, positive duration); `None` otherwise. Key
/// intervals of at most four f32 steps of their end time are
/// jumps, left out.
pub fn speed_stats(track: &Track) -> Option<SpeedStats> {
    let t = &track.times;
    stats(track, &|k| super::is_jump(t[k], t[k + 1]))
}

/// [`speed_stats`] with exactly the key intervals `cuts` (interval `k`
/// runs from key `k` to `k + 1`) left out as jumps, as for an output whose
/// jumps are known.
pub(crate) fn speed_stats_cut(track: &Track, cuts: &[usize]) -> Option<SpeedStats> {
    stats(track, &|k| cuts.contains(&k))
}

/// The sums over the played intervals of `track`, `jump` saying which key
/// intervals are jumps.
fn sums(
    track: &Track,
    pieces: impl Iterator<Item = (Piece, f64)>,
    jump: &dyn Fn(usize) -> bool,
) -> SpeedSums {
    let mut sums = SpeedSums::default();
    if track.interpolation == Interpolation::Linear {
        // straight chords, read straight from the keys (this runs twice
        // per channel on every re-timing)
        let pts = track.values.chunks_exact(3);
        let intervals = track.times.windows(2).zip(pts.clone()).zip(pts.skip(1));
        for (k, ((w, a), b)) in intervals.enumerate() {
            let (a, b) = (DVec3::from_slice(a), DVec3::from_slice(b));
            let d2 = (b - a).length_squared();
            let d = d2.sqrt();
            sums.add((w[1] - w[0], jump(k)), (d, d2, d, d), a == b);
        }
        return sums;
    }
    for (k, (piece, dt)) in pieces.enumerate() {
        // (length, ∫|P′|² du, slowest and fastest |P′| per unit u)
        let measured = match piece {
            Piece::Line(a, b) => {
                let d2 = (b - a).length_squared();
                let d = d2.sqrt();
                (d, d2, d, d)
            }
            Piece::Hermite(h) => {
                let (slow, fast, sq) = hermite_speed_range(h);
                (piece.length_to(1.0), sq, slow, fast)
            }
        };
        sums.add((dt, jump(k)), measured, piece.is_hold());
    }
    sums
}

impl SpeedSums {
    /// The statistics of a clip of `duration` seconds (jumps included)
    /// with these sums; `None` when nothing but jumps remains.
    fn stats(self, duration: f64) -> Option<SpeedStats> {
        let SpeedSums {
            length,
            speed_sq_time,
            min_speed,
            max_speed,
            hold_time,
            moving_min,
            moving_max,
            jump_time,
        } = self;
        let duration = duration - jump_time;
        if duration <= 0.0 {
            return None;
        }
        let moving_time = duration - hold_time;
        let moving_speed_dev = if length > 0.0 && moving_time > 0.0 {
            let m = length / moving_time;
            (moving_max / m - 1.0)
                .abs()
                .max((moving_min / m - 1.0).abs())
        } else {
            0.0
        };
        let mean_speed = length / duration;
        let (speed_dev, cv) = if mean_speed > 0.0 {
            let dev = (max_speed / mean_speed - 1.0)
                .abs()
                .max((min_speed / mean_speed - 1.0).abs());
            let var = (speed_sq_time / duration - mean_speed * mean_speed).max(0.0);
            (dev, var.sqrt() / mean_speed)
        } else {
            (0.0, 0.0)
        };
        Some(SpeedStats {
            length,
            duration,
            min_speed,
            max_speed,
            mean_speed,
            speed_dev,
            cv,
            hold_time,
            moving_speed_dev,
        })
    }
}

/// [`speed_stats`] with `jump` saying which key intervals are jumps.
fn stats(track: &Track, jump: &dyn Fn(usize) -> bool) -> Option<SpeedStats> {
    let pieces = piece_iter(track)?;
    let (t0, t1) = track.time_range()?;
    let duration = t1 - t0;
    if duration <= 0.0 || !duration.is_finite() {
        return None;
    }
    sums(track, pieces, jump).stats(duration)
}

/// Slowest and fastest |P′(u)| over u ∈ [0, 1] of the Hermite piece
/// `[p0, m0, p1, m1]` (scene units per unit u), exactly: |P′|² is a quartic
/// q, so the extremes lie at the ends or at roots of the cubic q′; the
/// roots of the quadratic q″ split [0, 1] into stretches where q′ is
/// monotone, and each stretch whose ends differ in sign holds one root,
/// found by bisection. The speeds are then taken from P′ itself at those
/// points (not from the expanded q). Also returns ∫₀¹ q du, exactly from
/// q's coefficients.
pub(super) fn hermite_speed_range([p0, m0, p1, m1]: [DVec3; 4]) -> (f64, f64, f64) {
    // P′(u) = b0 + b1 u + b2 u², from the power form c0 + c1 u + c2 u² + c3 u³
    let [_, c1, c2, c3] = CubicSegment::hermite(p0, m0, p1, m1).coeffs;
    let (b0, b1, b2) = (c1, 2.0 * c2, 3.0 * c3);
    let q = [
        b0.dot(b0),
        2.0 * b0.dot(b1),
        b1.dot(b1) + 2.0 * b0.dot(b2),
        2.0 * b1.dot(b2),
        b2.dot(b2),
    ];
    let dq = |u: f64| ((4.0 * q[4] * u + 3.0 * q[3]) * u + 2.0 * q[2]) * u + q[1];
    let mut stops = [0.0; 4];
    let mut n = 0;
    stops[n] = 0.0;
    n += 1;
    // q″(u) = 12 q4 u² + 6 q3 u + 2 q2
    let mut inner = quadratic_roots(12.0 * q[4], 6.0 * q[3], 2.0 * q[2]);
    inner.sort_by(f64::total_cmp);
    for r in inner {
        if r > 0.0 && r < 1.0 {
            stops[n] = r;
            n += 1;
        }
    }
    stops[n] = 1.0;
    n += 1;
    let speed = |u: f64| (b0 + (b1 + b2 * u) * u).length();
    let (mut slow, mut fast) = (speed(0.0).min(speed(1.0)), speed(0.0).max(speed(1.0)));
    for w in stops[..n].windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (flo, fhi) = (dq(lo), dq(hi));
        if !(flo < 0.0 && fhi > 0.0 || flo > 0.0 && fhi < 0.0) {
            continue;
        }
        let rising = fhi > 0.0;
        // the speed is stationary at the root: 2⁻³² of the stretch in u
        // puts it within about 2⁻⁶⁴ (relative) of its extreme
        for _ in 0..32 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (dq(mid) > 0.0) == rising {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let v = speed(0.5 * (lo + hi));
        slow = slow.min(v);
        fast = fast.max(v);
    }
    let integral = q[0] + q[1] / 2.0 + q[2] / 3.0 + q[3] / 4.0 + q[4] / 5.0;
    (slow, fast, integral)
}

/// Real roots of a x² + b x + c, in no particular order, NaN where there
/// are none (a double root twice), by the cancellation-free
/// q = −½ (b + sign(b) √(b² − 4ac)) form.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [f64; 2] {
    if a == 0.0 {
        return [if b != 0.0 { -c / b } else { f64::NAN }, f64::NAN];
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [f64::NAN, f64::NAN];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return [0.0, f64::NAN];
    }
    [q / a, c / q]
}
