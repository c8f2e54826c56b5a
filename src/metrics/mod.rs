//! The played measures of a translation track: play the channel as a
//! glTF player does, per its interpolation (LINEAR: straight chords at
//! constant speed per key interval; CUBICSPLINE: the Hermite curve of glTF
//! 2.0 Appendix C, in the basis form a player evaluates), and measure what
//! it shows. The README defines the measures; docs/retiming.md has the
//! methods.
//!
//! - [`speed_stats`]: `speed_dev = max |v / v_mean − 1|` with
//!   `v_mean = length / duration`, the same while moving, and the
//!   time-weighted spread `cv`; the slowest and fastest speed of an
//!   interval are exact (at its ends or where the quartic |P′|²'s
//!   derivative vanishes);
//! - [`keys_off`]: the farthest reference point from the played path, as a
//!   fraction of its length; [`path_dev`]: the farthest point of either of
//!   two played paths from the other;
//! - [`ease_err`]: `max_t |s(t)/L − E(t)|` on the moving clock.
//!
//! Integrals over CUBICSPLINE intervals use 16-point Gauss–Legendre (the
//! speed is the square root of a quartic, smooth on each interval).

mod bound;
mod ease;
mod nearness;
mod speed;

pub(crate) use bound::path_err;
pub use ease::ease_err;
pub(crate) use ease::{ease_err_signed, ease_err_with};
pub(crate) use nearness::nearness;
pub use nearness::{keys_off, path_dev};
pub(crate) use speed::speed_stats_cut;
pub use speed::{speed_stats, SpeedStats};

use crate::track::{Interpolation, Track};
use glam::DVec3;

/// A key interval at most this many f32 steps of its end time long is a
/// jump to [`speed_stats`] (dimensionless): a cut that a player shows at
/// once, which a re-timed output writes one f32 step after the key it
/// leaves. Jumps are left out of the length, duration and speeds.
pub(crate) const JUMP_STEPS: f64 = 4.0;

/// True when the key interval from `a` to `b` (seconds) is a jump
/// ([`JUMP_STEPS`]).
pub(crate) fn is_jump(a: f64, b: f64) -> bool {
    b - a <= JUMP_STEPS * crate::numeric::f32::f32_ulp(a.abs().max(b.abs()))
}

/// Samples per CUBICSPLINE key interval of the nearest-point search of
/// [`keys_off`], and the most parts [`ease_err`] splits an interval into.
pub(crate) const CUBIC_SAMPLES_PER_INTERVAL: usize = 64;

/// The positive half of the 16-point Gauss–Legendre rule on [−1, 1]:
/// (nodes, weights), ascending.
pub(super) fn gl16() -> (&'static [f64], &'static [f64]) {
    let rule = crate::numeric::gauss::cached(16);
    (&rule.nodes()[8..], &rule.weights()[8..])
}

/// One played interval of a translation track: `P(u)` for `u` ∈ [0, 1] over
/// `dt` seconds.
#[derive(Debug, Clone, Copy)]
pub(super) enum Piece {
    Line(DVec3, DVec3),
    Hermite([DVec3; 4]),
}

impl Piece {
    /// True when the node stands still for the whole interval.
    pub(super) fn is_hold(&self) -> bool {
        match *self {
            Piece::Line(a, b) => a == b,
            Piece::Hermite([p0, m0, p1, m1]) => p0 == p1 && m0 == DVec3::ZERO && m1 == DVec3::ZERO,
        }
    }

    pub(super) fn eval(&self, u: f64) -> DVec3 {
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
    pub(super) fn deriv(&self, u: f64) -> DVec3 {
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
    pub(super) fn length_to(&self, u: f64) -> f64 {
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
    pub(super) fn speed_sq_integral(&self) -> f64 {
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
pub(super) fn pieces(track: &Track) -> Option<Vec<(Piece, f64)>> {
    Some(piece_iter(track)?.collect())
}

/// The played intervals of [`pieces`], one at a time (no allocation).
pub(super) fn piece_iter(track: &Track) -> Option<impl Iterator<Item = (Piece, f64)> + '_> {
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

/// The played length (scene units) of `pieces`, the intervals of `track`,
/// where [`speed_stats`] would give one: the same sum as its `length`.
pub(super) fn played_length(
    track: &Track,
    pieces: impl IntoIterator<Item = (Piece, f64)>,
) -> Option<f64> {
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

#[cfg(test)]
mod tests {
    use super::nearness::{nearest_on_piece, piece_distance};
    use super::speed::hermite_speed_range;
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
