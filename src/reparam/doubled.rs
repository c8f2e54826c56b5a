//! Doubled key times: an exporter that writes a key time twice with two
//! values a hair apart means one key, not a cut. Such pairs are merged
//! before the channel is re-timed, so it is fitted as one path.

use crate::numeric::f32::f32_ulp;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// A repeated key time whose two values are closer than this fraction of
/// the shorter adjacent chord is a doubled key (dimensionless): a hundredth
/// of the keys_off target, so that merging them moves the path by less
/// than any measure sees.
const DOUBLED_REL: f64 = 1e-4;

/// Which keys `k` of `track` are doubled: their time equals that of key
/// `k + 1` and their values are one (see the module docs), with
/// `jitter_steps` the targets' jitter floor.
fn doubled_keys(track: &Track, points: &[DVec3], jitter_steps: f64) -> Vec<bool> {
    let n = points.len();
    let magnitude = points
        .iter()
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
    let floor = jitter_steps * f32_ulp(magnitude);
    let chord = |a: usize, b: usize| (points[b] - points[a]).length();
    (0..n)
        .map(|k| {
            if k + 1 >= n || track.times[k] != track.times[k + 1] {
                return false;
            }
            let gap = chord(k, k + 1);
            let before = (k > 0).then(|| chord(k - 1, k));
            let after = (k + 2 < n).then(|| chord(k + 1, k + 2));
            let adjacent = before
                .into_iter()
                .chain(after)
                .fold(f64::INFINITY, f64::min);
            gap <= floor || (adjacent.is_finite() && gap < DOUBLED_REL * adjacent)
        })
        .collect()
}

/// `track` with every doubled key (see the module docs) merged into one,
/// keeping the later value (the one a player shows from that time on) and,
/// for CUBICSPLINE, the earlier key's in-tangent; and a note saying so.
/// `None` when no key time repeats with values that close (a real jump
/// stays, and is re-timed piece by piece). `jitter_steps` is the
/// targets' jitter floor.
pub(super) fn merge_doubled(track: &Track, jitter_steps: f64) -> Option<(Track, String)> {
    let points = track.points()?;
    let n = points.len();
    let doubled = doubled_keys(track, &points, jitter_steps);
    let count = doubled.iter().filter(|&&d| d).count();
    if count == 0 {
        return None;
    }
    let cubic = track.interpolation == Interpolation::CubicSpline;
    let per_key = if cubic { 9 } else { 3 };
    let mut out = Track {
        times: Vec::with_capacity(n - count),
        width: 3,
        interpolation: track.interpolation,
        values: Vec::with_capacity((n - count) * per_key),
    };
    let mut widest: f64 = 0.0;
    let mut k = 0;
    while k < n {
        // a run of doubled keys ends at the key it merges into
        let first = k;
        while doubled[k] {
            widest = widest.max((points[k + 1] - points[k]).length());
            k += 1;
        }
        out.times.push(track.times[k]);
        let key = &track.values[k * per_key..(k + 1) * per_key];
        if cubic {
            out.values
                .extend_from_slice(&track.values[first * per_key..first * per_key + 3]);
            out.values.extend_from_slice(&key[3..]);
        } else {
            out.values.extend_from_slice(key);
        }
        k += 1;
    }
    let note = format!(
        "{count} doubled key time(s) merged (two values at one time, at most {widest:.2e} apart: one key, not a cut); the later value kept"
    );
    Some((out, note))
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
    fn a_pair_a_hair_apart_is_one_key_and_a_cut_stays() {
        let t = linear(
            &[0.0, 1.0, 1.0, 2.0],
            &[
                [0.0; 3],
                [1.0, 0.0, 0.0],
                [1.0 + 2e-5, 0.0, 0.0],
                [2.0, 0.0, 0.0],
            ],
        );
        let (m, note) = merge_doubled(&t, 1024.0).unwrap();
        assert_eq!(m.times, vec![0.0, 1.0, 2.0]);
        assert_eq!(m.points().unwrap()[1], DVec3::new(1.0 + 2e-5, 0.0, 0.0));
        assert!(note.starts_with("1 doubled"), "{note}");
        let cut = linear(
            &[0.0, 1.0, 1.0, 2.0],
            &[[0.0; 3], [1.0, 0.0, 0.0], [5.0, 0.0, 0.0], [6.0, 0.0, 0.0]],
        );
        assert!(merge_doubled(&cut, 1024.0).is_none());
    }

    #[test]
    fn cubic_keys_keep_the_earlier_in_tangent() {
        let key = |i: f64, v: f64, o: f64| [i, 0.0, 0.0, v, 0.0, 0.0, o, 0.0, 0.0];
        let values: Vec<f64> = [
            key(0.0, 0.0, 1.0),
            key(2.0, 1.0, 3.0),
            key(4.0, 1.0, 5.0),
            key(1.0, 2.0, 0.0),
        ]
        .concat();
        let t = Track {
            times: vec![0.0, 1.0, 1.0, 2.0],
            width: 3,
            interpolation: Interpolation::CubicSpline,
            values,
        };
        let (m, _) = merge_doubled(&t, 1024.0).unwrap();
        assert_eq!(&m.values[9..18], &key(2.0, 1.0, 5.0));
    }
}
