//! Speed measures of a translation track as a glTF player plays it.
//!
//! These are the measures the README defines (docs/retiming.md has the
//! method): play the
//! channel per its interpolation (LINEAR: straight chords at constant speed
//! per key interval; CUBICSPLINE: the Hermite curve of glTF 2.0 Appendix C)
//! and take the exact speed |dP/dt|.
//!
//! - `speed_dev = max |v / v_mean − 1|`, `v_mean = length / duration`;
//! - `cv` = time-weighted standard deviation of the speed over its mean;
//! - `keys_off` = farthest distance of a reference point from the played
//!   path, as a fraction of the played length;
//! - `ease_err = max_t |s(t)/L − E(t)|`.
//!
//! Integrals over CUBICSPLINE intervals use 16-point Gauss–Legendre (the
//! speed is the square root of a quartic, smooth on each interval); the
//! slowest and fastest speed of an interval are exact (at its ends or where
//! the quartic's derivative vanishes).

use crate::numeric::golden::golden_min;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Samples per CUBICSPLINE key interval of the nearest-point search of
/// [`keys_off`], and the most parts [`ease_err`] splits an interval into.
pub(crate) const CUBIC_SAMPLES_PER_INTERVAL: usize = 64;

/// Played-speed statistics of one translation track.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SpeedStats {
    /// Played path length in scene units.
    pub length: f64,
    /// Last minus first key time, in seconds.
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

/// The positive half of the 16-point Gauss–Legendre rule on [−1, 1]:
/// (nodes, weights), ascending.
fn gl16() -> (&'static [f64], &'static [f64]) {
    let rule = crate::numeric::gauss::cached(16);
    (&rule.nodes()[8..], &rule.weights()[8..])
}

/// One played interval of a translation track: `P(u)` for `u` ∈ [0, 1] over
/// `dt` seconds.
#[derive(Debug, Clone, Copy)]
enum Piece {
    Line(DVec3, DVec3),
    Hermite([DVec3; 4]),
}

impl Piece {
    /// True when the node stands still for the whole interval.
    fn is_hold(&self) -> bool {
        match *self {
            Piece::Line(a, b) => a == b,
            Piece::Hermite([p0, m0, p1, m1]) => p0 == p1 && m0 == DVec3::ZERO && m1 == DVec3::ZERO,
        }
    }

    fn eval(&self, u: f64) -> DVec3 {
        match *self {
            Piece::Line(a, b) => a.lerp(b, u),
            Piece::Hermite([p0, m0, p1, m1]) => {
                let (u2, u3) = (u * u, u * u * u);
                p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + m0 * (u3 - 2.0 * u2 + u)
                    + p1 * (-2.0 * u3 + 3.0 * u2)
                    + m1 * (u3 - u2)
            }
        }
    }

    /// dP/du.
    fn deriv(&self, u: f64) -> DVec3 {
        match *self {
            Piece::Line(a, b) => b - a,
            Piece::Hermite([p0, m0, p1, m1]) => {
                let u2 = u * u;
                p0 * (6.0 * u2 - 6.0 * u)
                    + m0 * (3.0 * u2 - 4.0 * u + 1.0)
                    + p1 * (-6.0 * u2 + 6.0 * u)
                    + m1 * (3.0 * u2 - 2.0 * u)
            }
        }
    }

    /// ∫₀ᵘ |P′| du by 16-point Gauss–Legendre.
    fn length_to(&self, u: f64) -> f64 {
        match *self {
            Piece::Line(a, b) => (b - a).length() * u,
            Piece::Hermite(_) => {
                let half = 0.5 * u;
                let (x, w) = gl16();
                let mut s = 0.0;
                for k in 0..8 {
                    let dx = half * x[k];
                    s += w[k] * (self.deriv(half - dx).length() + self.deriv(half + dx).length());
                }
                s * half
            }
        }
    }

    /// ∫₀¹ |P′|² du by 16-point Gauss–Legendre (exact: a degree-4 polynomial).
    /// (The tests' reference for the exact integral of `hermite_speed_range`.)
    #[cfg(test)]
    fn speed_sq_integral(&self) -> f64 {
        match *self {
            Piece::Line(a, b) => (b - a).length_squared(),
            Piece::Hermite(_) => {
                let (x, w) = gl16();
                let mut s = 0.0;
                for k in 0..8 {
                    let dx = 0.5 * x[k];
                    s += w[k]
                        * (self.deriv(0.5 - dx).length_squared()
                            + self.deriv(0.5 + dx).length_squared());
                }
                s * 0.5
            }
        }
    }
}

/// The played intervals of a width-3 LINEAR or CUBICSPLINE track, with their
/// durations; `None` for other tracks or fewer than two keys.
fn pieces(track: &Track) -> Option<Vec<(Piece, f64)>> {
    Some(piece_iter(track)?.collect())
}

/// The played intervals of [`pieces`], one at a time (no allocation).
fn piece_iter(track: &Track) -> Option<impl Iterator<Item = (Piece, f64)> + '_> {
    if track.width != 3 || track.len() < 2 || track.interpolation == Interpolation::Step {
        return None;
    }
    let p = |i: usize| DVec3::from_slice(track.key_value(i));
    Some((0..track.len() - 1).map(move |i| {
        let dt = track.times[i + 1] - track.times[i];
        let piece = match track.interpolation {
            Interpolation::CubicSpline => {
                let m0 = DVec3::from_slice(track.out_tangent(i).unwrap_or(&[0.0; 3])) * dt;
                let m1 = DVec3::from_slice(track.in_tangent(i + 1).unwrap_or(&[0.0; 3])) * dt;
                Piece::Hermite([p(i), m0, p(i + 1), m1])
            }
            _ => Piece::Line(p(i), p(i + 1)),
        };
        (piece, dt)
    }))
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
        }
    }
}

impl SpeedSums {
    /// Adds an interval of duration `dt` (seconds; none if not positive)
    /// with its (length, ∫|P′|² du, slowest and fastest |P′| per unit u);
    /// `hold`: it stands still.
    fn add(&mut self, dt: f64, (len, sq, slow, fast): (f64, f64, f64, f64), hold: bool) {
        if dt <= 0.0 {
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
/// width 3, at least two keys, positive duration); `None` otherwise.
pub fn speed_stats(track: &Track) -> Option<SpeedStats> {
    let pieces = piece_iter(track)?;
    let (t0, t1) = track.time_range()?;
    let duration = t1 - t0;
    if duration <= 0.0 || !duration.is_finite() {
        return None;
    }
    let mut sums = SpeedSums::default();
    if track.interpolation == Interpolation::Linear {
        // straight chords, read straight from the keys (this runs twice
        // per channel on every re-timing)
        let pts = track.values.chunks_exact(3);
        for ((w, a), b) in track.times.windows(2).zip(pts.clone()).zip(pts.skip(1)) {
            let (a, b) = (DVec3::from_slice(a), DVec3::from_slice(b));
            let d2 = (b - a).length_squared();
            let d = d2.sqrt();
            sums.add(w[1] - w[0], (d, d2, d, d), a == b);
        }
    } else {
        for (piece, dt) in pieces {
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
            sums.add(dt, measured, piece.is_hold());
        }
    }
    let SpeedSums {
        length,
        speed_sq_time,
        min_speed,
        max_speed,
        hold_time,
        moving_min,
        moving_max,
    } = sums;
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

/// Slowest and fastest |P′(u)| over u ∈ [0, 1] of the Hermite piece
/// `[p0, m0, p1, m1]` (scene units per unit u), exactly: |P′|² is a quartic
/// q, so the extremes lie at the ends or at roots of the cubic q′; the
/// roots of the quadratic q″ split [0, 1] into stretches where q′ is
/// monotone, and each stretch whose ends differ in sign holds one root,
/// found by bisection. The speeds are then taken from P′ itself at those
/// points (not from the expanded q). Also returns ∫₀¹ q du, exactly from
/// q's coefficients.
fn hermite_speed_range([p0, m0, p1, m1]: [DVec3; 4]) -> (f64, f64, f64) {
    // P′(u) = b0 + b1 u + b2 u²
    let b0 = m0;
    let b1 = 2.0 * (3.0 * (p1 - p0) - 2.0 * m0 - m1);
    let b2 = 3.0 * (2.0 * (p0 - p1) + m0 + m1);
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

/// The farthest distance of any of `points` from the path `track` plays, as
/// a fraction of its played length (`keys_off`); `None` where
/// [`speed_stats`] is `None` or the length is 0.
///
/// LINEAR: exact point–segment distances. CUBICSPLINE: the nearest of
/// `CUBIC_SAMPLES_PER_INTERVAL` samples per interval, refined by
/// golden-section search on the distance within the neighbouring samples.
///
/// The result is the maximum over the points of the minimum over all
/// intervals, found without measuring every interval: a first sweep walks
/// along the played keys with the points (consecutive keys lie along the
/// path) and gives each point the distance to the two intervals at the
/// played key nearest to it, an upper bound of its true distance. Then the points
/// are taken in decreasing order of that bound and measured against every
/// interval (skipping intervals whose bounding box is no nearer than the
/// bound) until the bound of the next point cannot raise the maximum
/// found. Where many points need that, a bounding-volume hierarchy over
/// the intervals (`BoxTree`) answers them in about O(log n) boxes each.
pub fn keys_off(track: &Track, points: &[DVec3]) -> Option<f64> {
    let (worst, length) = farthest(track, points)?;
    Some(worst / length)
}

/// The farthest distance of `points` from the played path of `track`
/// (scene units; the search of [`keys_off`]) and the played length; `None`
/// where [`keys_off`] is.
fn farthest(track: &Track, points: &[DVec3]) -> Option<(f64, f64)> {
    let pieces = pieces(track)?;
    let length = played_length(track, pieces.iter().copied())?;
    if length <= 0.0 {
        return None;
    }
    let boxes: Vec<Aabb> = pieces.iter().map(|(p, _)| piece_box(p)).collect();
    let mut bounds: Vec<(f64, usize)> = Vec::with_capacity(points.len());
    let mut tree: Option<BoxTree> = None;
    let mut stack = Vec::new();
    let mut hint = 0;
    let mut prev: Option<DVec3> = None;
    for (k, &q) in points.iter().enumerate() {
        let (mut d, mut at) = walk_nearest(&pieces, &boxes, q, hint);
        // consecutive points lie along the path, so the nearest interval
        // is usually a step or two on and within the step between them: a
        // walk bound beyond that step may have lost its way where the path
        // folds back, and the tree finds the nearest interval (and so where
        // to walk on from)
        if let Some(pq) = prev {
            if d > (q - pq).length() {
                let tree = tree.get_or_insert_with(|| BoxTree::new(&boxes));
                let (exact, piece) = tree.nearest_piece(&pieces, q, d, &mut stack);
                if let Some(piece) = piece {
                    (d, at) = (exact, piece);
                }
            }
        }
        bounds.push((d, k));
        hint = at;
        prev = Some(q);
    }
    bounds.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
    let mut worst: f64 = 0.0;
    for (checked, &(bound, k)) in bounds.iter().enumerate() {
        if bound <= worst {
            break; // no later point can be farther than `worst`
        }
        let q = points[k];
        let d = if checked < EXHAUSTIVE_CHECKS {
            let mut best = bound;
            for (piece, b) in pieces.iter().zip(&boxes) {
                if box_distance(b, q) < best {
                    best = best.min(piece_distance(&piece.0, q));
                }
            }
            best
        } else {
            let tree = tree.get_or_insert_with(|| BoxTree::new(&boxes));
            tree.nearest(&pieces, q, bound, &mut stack)
        };
        worst = worst.max(d);
    }
    Some((worst, length))
}

/// Spacing of the points [`path_dev`] samples along each path, as a
/// fraction of its length (dimensionless): the distance to the other path
/// changes by at most the distance moved along this one, so a maximum
/// between samples is missed by at most half of it, 5e-4 of the length,
/// a fortieth of the 2e-2 at which a moved path is warned about.
pub(crate) const PATH_DEV_SPACING: f64 = 1e-3;

/// Points along the played path of `track` (width 3, LINEAR or
/// CUBICSPLINE; STEP as LINEAR, the shape its keys outline): every key,
/// and each interval cut into equal parameter steps of at most
/// [`PATH_DEV_SPACING`] of the length, up to
/// [`CUBIC_SAMPLES_PER_INTERVAL`] parts.
fn path_samples(track: &Track) -> Option<(Vec<DVec3>, f64)> {
    let pieces = pieces(track)?;
    let length = played_length(track, pieces.iter().copied())?;
    let step = PATH_DEV_SPACING * length;
    let mut out = Vec::with_capacity(pieces.len() + 1 + (1.0 / PATH_DEV_SPACING) as usize);
    for (piece, _) in &pieces {
        let len = piece.length_to(1.0);
        let parts = if step > 0.0 {
            ((len / step).ceil() as usize).clamp(1, CUBIC_SAMPLES_PER_INTERVAL)
        } else {
            1
        };
        out.extend((0..parts).map(|k| piece.eval(k as f64 / parts as f64)));
    }
    out.extend(pieces.last().map(|(p, _)| p.eval(1.0)));
    Some((out, length))
}

/// How far the played path of `output` strays from that of `input`: the
/// larger of the two one-sided distances (the farthest point of either
/// path from the other, a sampled Hausdorff distance, points
/// `PATH_DEV_SPACING` of the length apart), as a fraction of the input's
/// played length. A STEP input counts as the polyline through its keys.
/// `None` unless both are width-3 tracks of positive length.
pub fn path_dev(input: &Track, output: &Track) -> Option<f64> {
    let as_polyline;
    let input = if input.interpolation == Interpolation::Step {
        as_polyline = Track {
            interpolation: Interpolation::Linear,
            ..input.clone()
        };
        &as_polyline
    } else {
        input
    };
    let (in_points, length) = path_samples(input)?;
    let (out_points, _) = path_samples(output)?;
    if length <= 0.0 {
        return None;
    }
    let (away, _) = farthest(output, &in_points)?;
    let (back, _) = farthest(input, &out_points)?;
    Some(away.max(back) / length)
}

/// Points [`keys_off`] measures against every interval before it builds a
/// [`BoxTree`] for the rest.
const EXHAUSTIVE_CHECKS: usize = 8;

/// Keys ahead of the current one that [`walk_nearest`] looks at before
/// it stops.
const WALK_AHEAD: usize = 4;

/// An upper bound of the distance from `q` to the played path, and the
/// key near which it was found: walking from key `hint` (one back, then
/// forward while one of the next [`WALK_AHEAD`] keys is nearer) to the
/// nearest key, a point of the path, then the exact distance to the two
/// intervals that meet there (where their boxes are nearer than the key).
fn walk_nearest(pieces: &[(Piece, f64)], boxes: &[Aabb], q: DVec3, hint: usize) -> (f64, usize) {
    let n = pieces.len();
    // key k starts interval k; key n ends interval n − 1
    let key = |k: usize| {
        if k < n {
            pieces[k].0.eval(0.0)
        } else {
            pieces[n - 1].0.eval(1.0)
        }
    };
    let dist = |k: usize| (key(k) - q).length();
    let mut h = hint.min(n);
    let mut best = dist(h);
    if h > 0 {
        let d = dist(h - 1);
        if d < best {
            (h, best) = (h - 1, d);
        }
    }
    loop {
        let mut next = None;
        for k in h + 1..(h + 1 + WALK_AHEAD).min(n + 1) {
            let d = dist(k);
            if d < next.map_or(best, |(_, d)| d) {
                next = Some((k, d));
            }
        }
        match next {
            Some((k, d)) => (h, best) = (k, d),
            None => break,
        }
    }
    for j in [h.wrapping_sub(1), h] {
        if j < n && box_distance(&boxes[j], q) < best {
            best = best.min(piece_distance(&pieces[j].0, q));
        }
    }
    (best, h)
}

/// The box of one interval: a chord by its end points, a Hermite piece by
/// the hull of its Bézier control points (which holds the curve).
fn piece_box(p: &Piece) -> Aabb {
    match *p {
        Piece::Line(a, b) => (a.min(b), a.max(b)),
        Piece::Hermite([p0, m0, p1, m1]) => {
            let (c1, c2) = (p0 + m0 / 3.0, p1 - m1 / 3.0);
            (p0.min(p1).min(c1).min(c2), p0.max(p1).max(c1).max(c2))
        }
    }
}

/// Distance from `q` to the box `b` (0 inside).
fn box_distance(b: &Aabb, q: DVec3) -> f64 {
    (b.0 - q).max(q - b.1).max(DVec3::ZERO).length()
}

/// The played length (scene units) of `pieces`, the intervals of `track`,
/// where [`speed_stats`] would give one: the same sum as its `length`.
fn played_length(track: &Track, pieces: impl IntoIterator<Item = (Piece, f64)>) -> Option<f64> {
    let (t0, t1) = track.time_range()?;
    let duration = t1 - t0;
    if duration <= 0.0 || !duration.is_finite() {
        return None;
    }
    let mut length = 0.0;
    for (piece, dt) in pieces {
        if dt > 0.0 {
            length += piece.length_to(1.0);
        }
    }
    Some(length)
}

/// An axis-aligned box (min corner, max corner).
type Aabb = (DVec3, DVec3);

/// Pieces per leaf of [`BoxTree`].
const LEAF_PIECES: usize = 4;

/// One node of [`BoxTree`]: its box, and either the leaf's range in
/// `order` (`count > 0`) or, for an inner node, the index of its second
/// child (the first child follows the node itself).
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    start: u32,
    count: u32,
    second: u32,
}

/// A bounding-volume hierarchy over the played intervals: each interval is
/// boxed (a chord by its end points, a Hermite piece by the hull of its
/// Bézier control points), and the boxes are split recursively at the
/// median of their centres along the widest axis (a top-down BVH; Ericson,
/// "Real-Time Collision Detection", §6.2). Splitting in space rather than
/// along the path keeps every level's boxes small even where the path
/// folds back through the same region many times, so a nearest-interval
/// query visits O(log n) nodes.
struct BoxTree {
    nodes: Vec<Node>,
    /// Piece indices, grouped by leaf.
    order: Vec<u32>,
}

impl BoxTree {
    fn new(boxes: &[Aabb]) -> Self {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF_PIECES + 1);
        Self::build(boxes, &mut order, 0, &mut nodes);
        BoxTree { nodes, order }
    }

    /// Appends the subtree over `items` (which start at `offset` in the
    /// whole order) to `nodes`, depth first.
    fn build(boxes: &[Aabb], items: &mut [u32], offset: usize, nodes: &mut Vec<Node>) {
        let at = nodes.len();
        nodes.push(Node {
            bounds: (DVec3::INFINITY, DVec3::NEG_INFINITY),
            start: offset as u32,
            count: items.len() as u32,
            second: 0,
        });
        if items.len() <= LEAF_PIECES {
            nodes[at].bounds = items.iter().fold(nodes[at].bounds, |(lo, hi), &i| {
                (lo.min(boxes[i as usize].0), hi.max(boxes[i as usize].1))
            });
            return;
        }
        let centre = |i: u32| boxes[i as usize].0 + boxes[i as usize].1;
        let (lo, hi) = items
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &i| {
                (lo.min(centre(i)), hi.max(centre(i)))
            });
        let extent = hi - lo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |&a, &b| centre(a)[axis].total_cmp(&centre(b)[axis]));
        let (left, right) = items.split_at_mut(mid);
        nodes[at].count = 0;
        Self::build(boxes, left, offset, nodes);
        nodes[at].second = nodes.len() as u32;
        Self::build(boxes, right, offset + mid, nodes);
        // an inner node's box is its children's, built bottom-up
        let (l, r) = (
            nodes[at + 1].bounds,
            nodes[nodes[at].second as usize].bounds,
        );
        nodes[at].bounds = (l.0.min(r.0), l.1.max(r.1));
    }

    /// The exact distance from `q` to the nearest piece, or `bound` if no
    /// piece is nearer: the tree is searched depth first, nearer child
    /// first, skipping boxes no nearer than the best so far. `stack` is
    /// scratch space.
    fn nearest(
        &self,
        pieces: &[(Piece, f64)],
        q: DVec3,
        bound: f64,
        stack: &mut Vec<(f64, u32)>,
    ) -> f64 {
        self.nearest_piece(pieces, q, bound, stack).0
    }

    /// [`BoxTree::nearest`], with the index of the nearest piece (`None`
    /// when none is nearer than `bound`).
    fn nearest_piece(
        &self,
        pieces: &[(Piece, f64)],
        q: DVec3,
        bound: f64,
        stack: &mut Vec<(f64, u32)>,
    ) -> (f64, Option<usize>) {
        let mut best = bound;
        let mut found = None;
        stack.clear();
        stack.push((box_distance(&self.nodes[0].bounds, q), 0));
        while let Some((d, n)) = stack.pop() {
            if d >= best {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count > 0 {
                let (a, b) = (node.start as usize, (node.start + node.count) as usize);
                for &i in &self.order[a..b] {
                    let d = piece_distance(&pieces[i as usize].0, q);
                    if d < best {
                        (best, found) = (d, Some(i as usize));
                    }
                }
                continue;
            }
            let (first, second) = (n + 1, node.second);
            let df = box_distance(&self.nodes[first as usize].bounds, q);
            let ds = box_distance(&self.nodes[second as usize].bounds, q);
            // the nearer child is popped first
            if df <= ds {
                stack.push((ds, second));
                stack.push((df, first));
            } else {
                stack.push((df, first));
                stack.push((ds, second));
            }
        }
        (best, found)
    }
}

fn piece_distance(piece: &Piece, q: DVec3) -> f64 {
    match *piece {
        Piece::Line(a, b) => distance_to_segment(q, a, b),
        Piece::Hermite(_) => nearest_on_piece(piece, q),
    }
}

/// Distance from `q` to the straight segment from `a` to `b` (scene
/// units): to the nearest point, the projection clamped to the segment.
pub(crate) fn distance_to_segment(q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let u = if l2 > 0.0 {
        ((q - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * u - q).length()
}

/// Distance from `q` to a Hermite piece: the squared distance
/// |P(u) − q|² is a polynomial of degree 6 in u, expanded once from the
/// power form of P − q; its nearest of [`CUBIC_SAMPLES_PER_INTERVAL`] + 1
/// samples is refined by golden-section search between the neighbouring
/// samples (all on that scalar polynomial), and the distance is then taken
/// from the points themselves, not from the expanded polynomial.
fn nearest_on_piece(piece: &Piece, q: DVec3) -> f64 {
    let [p0, m0, p1, m1] = match *piece {
        Piece::Hermite(h) => h,
        Piece::Line(a, b) => [a, b - a, b, b - a],
    };
    // P(u) − q = a0 + a1 u + a2 u² + a3 u³
    let a0 = p0 - q;
    let a1 = m0;
    let a2 = 3.0 * (p1 - p0) - 2.0 * m0 - m1;
    let a3 = 2.0 * (p0 - p1) + m0 + m1;
    let f = [
        a0.dot(a0),
        2.0 * a0.dot(a1),
        a1.dot(a1) + 2.0 * a0.dot(a2),
        2.0 * (a0.dot(a3) + a1.dot(a2)),
        a2.dot(a2) + 2.0 * a1.dot(a3),
        2.0 * a2.dot(a3),
        a3.dot(a3),
    ];
    let squared = |u: f64| f.iter().rev().fold(0.0, |acc, &c| acc * u + c);
    let m = CUBIC_SAMPLES_PER_INTERVAL;
    let (mut k_best, mut f_best) = (0, f64::INFINITY);
    for k in 0..=m {
        let v = squared(k as f64 / m as f64);
        if v < f_best {
            (k_best, f_best) = (k, v);
        }
    }
    let u = golden_min(
        squared,
        k_best.saturating_sub(1) as f64 / m as f64,
        (k_best + 1).min(m) as f64 / m as f64,
        60,
    );
    let dist = |u: f64| (piece.eval(u) - q).length();
    dist(k_best as f64 / m as f64).min(dist(u))
}

/// Longest stretch of the normalized duration (dimensionless) that
/// [`ease_err`] models by one parabola; longer key intervals are split
/// into at most [`CUBIC_SAMPLES_PER_INTERVAL`] equal parts.
pub(crate) const EASE_ERR_MAX_STEP: f64 = 1.0 / 1024.0;

/// `max_t |s(t)/L − E(t)|` over the track's moving time, with `t` and `E`
/// normalized to [0, 1] (`ease_err`): intervals in which the
/// node stands still (holds) are left out of the clock, as the ease is
/// laid over the moving clock. `None` where [`speed_stats`] is `None` or
/// the length or the moving time is 0.
///
/// The gap g(t) = s(t)/L − E(t) is evaluated at every key and at the
/// middle of every key interval, or of each of its equal parts when the
/// interval is longer than `EASE_ERR_MAX_STEP` (at most
/// `CUBIC_SAMPLES_PER_INTERVAL` parts); where the parabola through a
/// part's three values has its extremum inside the part, g is evaluated
/// there too. A smooth g differs from that parabola by O(h³) over a part
/// of width h, so the maximum is found to that order at 2–3 evaluations
/// of E per part. s(t) is exact on LINEAR intervals and 16-point
/// Gauss–Legendre on CUBICSPLINE ones.
pub fn ease_err(track: &Track, ease: impl Fn(f64) -> f64) -> Option<f64> {
    ease_err_with(track, ease, |_| true)
}

/// [`ease_err`] where an interval in which the node stands still counts as
/// a hold only when `held` says so of its middle (seconds): an eased
/// output that slows to a stop may stand still for a frame where its f32
/// keys coincide, which is motion the ease asks for, not a hold.
pub fn ease_err_with(
    track: &Track,
    ease: impl Fn(f64) -> f64,
    held: impl Fn(f64) -> bool,
) -> Option<f64> {
    let is_held = |i: usize, piece: &Piece, dt: f64| {
        dt > 0.0 && piece.is_hold() && held(track.times[i] + 0.5 * dt)
    };
    let length = played_length(track, piece_iter(track)?)?;
    if length <= 0.0 {
        return None;
    }
    let (t0, t1) = track.time_range()?;
    let held: f64 = piece_iter(track)?
        .enumerate()
        .filter(|(i, (p, dt))| is_held(*i, p, *dt))
        .map(|(_, (_, dt))| dt)
        .sum();
    let duration = t1 - t0 - held;
    if duration <= 0.0 {
        return None;
    }
    let mut travelled = 0.0;
    let mut held_before = 0.0;
    let mut worst: f64 = 0.0;
    for (i, (piece, dt)) in piece_iter(track)?.enumerate() {
        if is_held(i, &piece, dt) {
            held_before += dt;
            continue;
        }
        let whole = piece.length_to(1.0);
        let start = track.times[i] - held_before;
        // the gap at local parameter u of this interval
        let gap = |u: f64| {
            let along = match piece {
                Piece::Line(..) => whole * u,
                Piece::Hermite(_) => piece.length_to(u),
            };
            let t = (start + u * dt - t0) / duration;
            (travelled + along) / length - ease(t)
        };
        let w = dt / duration;
        let parts = ((w / EASE_ERR_MAX_STEP).ceil() as usize).clamp(1, CUBIC_SAMPLES_PER_INTERVAL);
        let mut ga = gap(0.0);
        worst = worst.max(ga.abs());
        for k in 0..parts {
            let (a, b) = (k as f64 / parts as f64, (k + 1) as f64 / parts as f64);
            let m = 0.5 * (a + b);
            let (gm, gb) = (gap(m), gap(b));
            worst = worst.max(gm.abs()).max(gb.abs());
            // vertex of the parabola through (a, ga), (m, gm), (b, gb)
            let curvature = ga - 2.0 * gm + gb;
            if curvature != 0.0 {
                let x = m + 0.25 * (b - a) * (ga - gb) / curvature;
                if x > a && x < b {
                    worst = worst.max(gap(x).abs());
                }
            }
            ga = gb;
        }
        travelled += whole;
    }
    Some(worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(times: &[f64], pts: &[[f64; 3]]) -> Track {
        Track {
            times: times.to_vec(),
            width: 3,
            interpolation: Interpolation::Linear,
            values: pts.iter().flatten().copied().collect(),
        }
    }

    #[test]
    fn uneven_linear_track_has_known_speed_dev() {
        // 1 unit in 1 s, then 3 units in 1 s: mean 2, speeds 1 and 3.
        let t = linear(
            &[0.0, 1.0, 2.0],
            &[[0.0; 3], [1.0, 0.0, 0.0], [4.0, 0.0, 0.0]],
        );
        let s = speed_stats(&t).unwrap();
        assert!((s.length - 4.0).abs() < 1e-15);
        assert!((s.mean_speed - 2.0).abs() < 1e-15);
        assert!((s.speed_dev - 0.5).abs() < 1e-15);
        assert!((s.cv - 0.5).abs() < 1e-12);
    }

    #[test]
    fn cubic_straight_line_at_constant_speed() {
        // tangents equal to the chord per second: constant speed 2 units/s
        let v = [2.0, 0.0, 0.0];
        let t = Track {
            times: vec![0.0, 1.0, 3.0],
            width: 3,
            interpolation: Interpolation::CubicSpline,
            values: [v, [0.0; 3], v, v, [2.0, 0.0, 0.0], v, v, [6.0, 0.0, 0.0], v]
                .iter()
                .flatten()
                .copied()
                .collect(),
        };
        let s = speed_stats(&t).unwrap();
        assert!((s.length - 6.0).abs() < 1e-13);
        assert!(s.speed_dev < 1e-13);
        assert!(s.cv < 1e-6);
        assert!(ease_err(&t, |x| x).unwrap() < 1e-13);
    }

    /// A track that folds back on itself many times (a pseudo-random walk
    /// in a small box), LINEAR or CUBICSPLINE with random tangents.
    fn folded(n: usize, cubic: bool) -> Track {
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut p = [0.0f64; 3];
        let mut values = Vec::new();
        for _ in 0..n {
            for c in &mut p {
                *c = (*c + next()).clamp(-2.0, 2.0);
            }
            let m: Vec<f64> = (0..3).map(|_| 3.0 * next()).collect();
            if cubic {
                values.extend(&m);
                values.extend(p);
                values.extend(&m);
            } else {
                values.extend(p);
            }
        }
        Track {
            times: (0..n).map(|i| i as f64 * 0.1).collect(),
            width: 3,
            interpolation: if cubic {
                Interpolation::CubicSpline
            } else {
                Interpolation::Linear
            },
            values,
        }
    }

    #[test]
    fn keys_off_tree_search_equals_measuring_every_interval() {
        for cubic in [false, true] {
            let track = folded(if cubic { 120 } else { 600 }, cubic);
            let pieces = pieces(&track).unwrap();
            let length = speed_stats(&track).unwrap().length;
            // points on, near and off the path, in an order unrelated to it
            let mut probe = folded(90, false).points().unwrap();
            probe.extend(track.points().unwrap().iter().rev().step_by(7));
            probe.push(DVec3::new(9.0, -7.0, 3.0));
            let brute = probe
                .iter()
                .map(|&q| {
                    pieces
                        .iter()
                        .map(|(p, _)| piece_distance(p, q))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            assert_eq!(
                keys_off(&track, &probe),
                Some(brute / length),
                "cubic {cubic}"
            );
        }
    }

    #[test]
    fn hermite_distance_matches_dense_sampling() {
        let track = folded(40, true);
        let pieces = pieces(&track).unwrap();
        let probe = folded(40, false).points().unwrap();
        for ((piece, _), &q) in pieces.iter().zip(&probe) {
            let dense = (0..=20_000)
                .map(|k| (piece.eval(k as f64 / 20_000.0) - q).length())
                .fold(f64::INFINITY, f64::min);
            let got = nearest_on_piece(piece, q);
            // dense sampling is an upper bound, 1e-4 of the piece apart
            assert!(
                got <= dense + 1e-12 && got >= dense - 1e-6,
                "{got} vs {dense}"
            );
        }
    }

    #[test]
    fn ease_err_finds_the_maximum_between_samples() {
        // smoothstep against tracks whose keys move at other speeds:
        // few long intervals (split into parts) and many short ones
        let ease = |t: f64| t * t * (3.0 - 2.0 * t);
        for (n, cubic) in [(5, false), (400, false), (5, true), (60, true)] {
            let track = folded(n, cubic);
            let pieces = pieces(&track).unwrap();
            let length = speed_stats(&track).unwrap().length;
            let duration = track.times[n - 1] - track.times[0];
            let mut brute: f64 = 0.0;
            let mut travelled = 0.0;
            for (i, (piece, dt)) in pieces.iter().enumerate() {
                for k in 0..=4000 {
                    let u = k as f64 / 4000.0;
                    let t = (track.times[i] + u * dt - track.times[0]) / duration;
                    let s = (travelled + piece.length_to(u)) / length;
                    brute = brute.max((s - ease(t)).abs());
                }
                travelled += piece.length_to(1.0);
            }
            let got = ease_err(&track, ease).unwrap();
            // both are below the true maximum: the dense sampling (1/4000
            // of an interval apart) by up to about 1e-8 on these pieces
            assert!(
                (got - brute).abs() <= 1e-7,
                "{n} keys, cubic {cubic}: {got} vs dense {brute}"
            );
        }
    }

    #[test]
    fn hermite_speed_range_matches_dense_sampling() {
        let track = folded(60, true);
        for (piece, _) in pieces(&track).unwrap() {
            let Piece::Hermite(h) = piece else {
                unreachable!("a CUBICSPLINE track")
            };
            let (mut slow, mut fast) = (f64::INFINITY, 0.0f64);
            for k in 0..=20_000 {
                let v = piece.deriv(k as f64 / 20_000.0).length();
                slow = slow.min(v);
                fast = fast.max(v);
            }
            let (lo, hi, sq) = hermite_speed_range(h);
            let want = piece.speed_sq_integral();
            assert!((sq - want).abs() <= 1e-13 * want, "{sq} vs {want}");
            // the exact extremes bound the samples, and are within the
            // samples' spacing (5e-5 of the interval) of them
            let tol = 1e-6 * fast;
            assert!(
                lo <= slow + 1e-12 * fast && lo >= slow - tol,
                "{lo} vs {slow}"
            );
            assert!(
                hi >= fast - 1e-12 * fast && hi <= fast + tol,
                "{hi} vs {fast}"
            );
        }
    }

    #[test]
    fn keys_off_measures_distance_to_polyline() {
        let t = linear(&[0.0, 1.0], &[[0.0; 3], [10.0, 0.0, 0.0]]);
        let k = keys_off(&t, &[DVec3::new(5.0, 1.0, 0.0)]).unwrap();
        assert!((k - 0.1).abs() < 1e-15);
    }
}
