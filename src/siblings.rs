//! Re-timing a node's other channels (rotation, scale, weights) with the
//! translation's [`TimeMap`] (its [`TimeWarp`](crate::retime::TimeWarp),
//! or a table of the path times of its LINEAR keys), so that the node has the
//! orientation, scale and weights it had when it passes each point of its
//! path.
//!
//! Output time τ shows what the input showed at original time `w(τ)`
//! ([`TimeMap::original_time`]). The map is the identity outside the
//! translation's time range.
//!
//! - STEP channels keep their values; each key moves to the output time at
//!   which its original time is reached (`w⁻¹(t_i)`,
//!   [`TimeMap::output_time`]), so every change happens at the same point
//!   of the path.
//! - LINEAR and CUBICSPLINE channels become LINEAR, sampled as a glTF
//!   player plays the input (linear, spherical linear for rotations with the
//!   shortest-arc convention, or Hermite then normalized for rotations:
//!   glTF 2.0 Appendix C) at every original key moved by `w⁻¹` and at the
//!   translation's new key times in between. Every original key value is
//!   kept exactly at its new time; rotations stay unit length.

use crate::numeric::f32::{f32_next, f32_round};
use crate::retime::TimeMap;
use crate::track::{Interpolation, TargetPath, Track};

/// Plays `track` as a glTF player does, finding the key interval by
/// walking from the previous one, so a sweep over m times that never
/// decrease costs O(n + m). `rotation` selects spherical linear
/// interpolation and normalization of quaternions.
struct Player<'a> {
    track: &'a Track,
    rotation: bool,
    /// Index of the key that starts the interval of the last time played.
    at: usize,
}

impl<'a> Player<'a> {
    fn new(track: &'a Track, rotation: bool) -> Self {
        Player {
            track,
            rotation,
            at: 0,
        }
    }

    /// Appends the value at time `t` (not before the previous `t`) to `out`.
    fn play(&mut self, t: f64, out: &mut Vec<f64>) {
        let track = self.track;
        let n = track.len();
        let w = track.width;
        if t <= track.times[0] || n == 1 {
            out.extend_from_slice(track.key_value(0));
            return;
        }
        if t >= track.times[n - 1] {
            out.extend_from_slice(track.key_value(n - 1));
            return;
        }
        // the last key at or before t, walking on from the previous one
        // (back too: an ease allowed to back up warps time backwards)
        while self.at + 1 < n && track.times[self.at + 1] <= t {
            self.at += 1;
        }
        while self.at > 0 && track.times[self.at] > t {
            self.at -= 1;
        }
        let i = self.at;
        let (ta, tb) = (track.times[i], track.times[i + 1]);
        let dt = tb - ta;
        let u = (t - ta) / dt;
        let a = track.key_value(i);
        let b = track.key_value(i + 1);
        let start = out.len();
        match track.interpolation {
            Interpolation::Step => out.extend_from_slice(a),
            Interpolation::Linear if self.rotation => slerp(a, b, u, out),
            Interpolation::Linear => out.extend((0..w).map(|c| a[c] + (b[c] - a[c]) * u)),
            Interpolation::CubicSpline => {
                let none = [0.0; 4];
                let m0 = track.out_tangent(i).unwrap_or(&none[..w.min(4)]);
                let m1 = track.in_tangent(i + 1).unwrap_or(&none[..w.min(4)]);
                let (u2, u3) = (u * u, u * u * u);
                out.extend((0..w).map(|c| {
                    let tangent = |m: &[f64]| m.get(c).copied().unwrap_or(0.0);
                    (2.0 * u3 - 3.0 * u2 + 1.0) * a[c]
                        + (u3 - 2.0 * u2 + u) * dt * tangent(m0)
                        + (-2.0 * u3 + 3.0 * u2) * b[c]
                        + (u3 - u2) * dt * tangent(m1)
                }));
                if self.rotation {
                    normalize(&mut out[start..]);
                }
            }
        }
    }
}

fn normalize(v: &mut [f64]) {
    let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if len > 0.0 {
        v.iter_mut().for_each(|x| *x /= len);
    }
}

/// Shortest-arc spherical linear interpolation of unit quaternions
/// (Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985),
/// appended to `out`.
fn slerp(a: &[f64], b: &[f64], u: f64, out: &mut Vec<f64>) {
    let mut dot: f64 = (0..4).map(|c| a[c] * b[c]).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    dot *= sign;
    let (wa, wb) = if dot > 0.9995 {
        (1.0 - u, u)
    } else {
        let theta = dot.clamp(-1.0, 1.0).acos();
        let s = theta.sin();
        (((1.0 - u) * theta).sin() / s, (u * theta).sin() / s)
    };
    let start = out.len();
    out.extend((0..4).map(|c| wa * a[c] + wb * sign * b[c]));
    normalize(&mut out[start..]);
}

/// A STEP `track` whose keys moved to the output times `moved`: each key
/// at its new time (f32), the later of two that land on one time kept.
fn warp_step(track: &Track, moved: &[f64]) -> Track {
    let mut times: Vec<f64> = Vec::with_capacity(track.len());
    let mut values: Vec<f64> = Vec::with_capacity(track.values.len());
    for (i, &t) in moved.iter().enumerate() {
        let t = f32_round(t);
        if times.last() == Some(&t) {
            // two keys now at one f32 time: the later one shows from there on
            values.truncate(values.len() - track.width);
            times.pop();
        }
        times.push(t);
        values.extend_from_slice(track.key_value(i));
    }
    Track {
        times,
        width: track.width,
        interpolation: Interpolation::Step,
        values,
    }
}

/// The keys of a LINEAR output being written: moved original keys and
/// grid times played, in order (a jump stays a jump at the next f32
/// time).
struct Writer<'t, 'm, M> {
    track: &'t Track,
    map: &'m M,
    player: Player<'t>,
    times: Vec<f64>,
    values: Vec<f64>,
    scratch: Vec<f64>,
    /// The original key pushed last, if the last entry is one.
    last_key: Option<usize>,
}

impl<M: TimeMap> Writer<'_, '_, M> {
    /// Writes the moved keys `moved` and the grid times inside
    /// `(first, last)` that no moved key is within `tol` of, in order
    /// (keys first on ties).
    fn merge(&mut self, moved: &[f64], grid: &[f64], (first, last, tol): (f64, f64, f64)) {
        let mut next_key = 0;
        for &g in grid {
            if !(g > first && g < last) {
                continue;
            }
            while next_key < moved.len() && moved[next_key] <= g {
                self.push(moved[next_key], Some(next_key));
                next_key += 1;
            }
            // the moved keys on either side of g
            let after = moved.get(next_key).is_some_and(|&m| m - g < tol);
            let before = next_key > 0 && g - moved[next_key - 1] < tol;
            if !after && !before {
                self.push(g, None);
            }
        }
        while next_key < moved.len() {
            self.push(moved[next_key], Some(next_key));
            next_key += 1;
        }
    }

    /// Appends output time `tau`: original key `key`, or the track played
    /// at the original time there.
    fn push(&mut self, tau: f64, key: Option<usize>) {
        let track = self.track;
        let mut t = f32_round(tau);
        if let Some(&l) = self.times.last().filter(|&&l| t <= l) {
            let jump = matches!((self.last_key, key), (Some(p), Some(k)) if track.times[p] == track.times[k]);
            if jump {
                t = f64::from(f32_next(l as f32, true));
            } else if key.is_none() {
                return;
            } else {
                self.values.truncate(self.values.len() - track.width);
                self.times.pop();
            }
        }
        self.last_key = key;
        self.times.push(t);
        match key {
            Some(i) => self.values.extend_from_slice(track.key_value(i)),
            None => {
                self.scratch.clear();
                self.player
                    .play(self.map.original_time(tau), &mut self.scratch);
                self.values.extend_from_slice(&self.scratch);
            }
        }
    }
}

/// Re-times `track` (a channel of the same node, or of a node that hangs
/// on it, whose `target` says how it plays: rotations by slerp; `None`
/// for a pointer's property, played linearly) by `map`; `grid` are the
/// translation's new key times. See the module docs. A jump (two keys at
/// one time) stays a jump: the later key is written at the next f32 time.
///
/// One pass each: the original keys are moved in order (the warp is
/// monotone), merged with the grid times in order (a grid time within a
/// quarter grid step of a moved key is left out), and the track is played
/// at the warped grid times, which never decrease, by walking through its
/// key intervals.
pub fn warp_sibling(
    track: &Track,
    target: Option<TargetPath>,
    map: &impl TimeMap,
    grid: &[f64],
) -> Track {
    // the warp is monotone; a running maximum keeps any rounding of it
    // from moving a key before the one it followed
    let mut moved: Vec<f64> = track.times.iter().map(|&t| map.output_time(t)).collect();
    for i in 1..moved.len() {
        moved[i] = moved[i].max(moved[i - 1]);
    }
    if track.interpolation == Interpolation::Step {
        return warp_step(track, &moved);
    }
    let (first, last) = (moved[0], moved[moved.len() - 1]);
    let step = if grid.len() > 1 {
        grid[1] - grid[0]
    } else {
        0.0
    };
    let tol = 0.25 * step;
    let capacity = moved.len() + grid.len();
    let rotation = target == Some(TargetPath::Rotation);
    let mut w = Writer {
        track,
        map,
        player: Player::new(track, rotation),
        times: Vec::with_capacity(capacity),
        values: Vec::with_capacity(capacity * track.width),
        scratch: Vec::with_capacity(track.width),
        last_key: None,
    };
    w.merge(&moved, grid, (first, last, tol));
    Track {
        times: w.times,
        width: track.width,
        interpolation: Interpolation::Linear,
        values: w.values,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slerp_midpoint_of_quarter_turn() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let a = [0.0, 0.0, 0.0, 1.0];
        let b = [0.0, 0.0, h, h]; // 90° about z
        let mut m = Vec::new();
        slerp(&a, &b, 0.5, &mut m);
        let e = (std::f64::consts::PI / 8.0).sin();
        assert!(
            (m[2] - e).abs() < 1e-15 && (m[3] - (std::f64::consts::PI / 8.0).cos()).abs() < 1e-15
        );
        // shortest arc: -b is the same rotation
        let nb = [0.0, 0.0, -h, -h];
        let mut m2 = Vec::new();
        slerp(&a, &nb, 0.5, &mut m2);
        assert!((m2[2] - e).abs() < 1e-15);
    }
}
