//! Re-timing a node's other channels (rotation, scale, weights) with the
//! translation's [`TimeWarp`], so that the node has the orientation, scale
//! and weights it had when it passes each point of its path.
//!
//! Output time τ shows what the input showed at original time `w(τ)`
//! ([`TimeWarp::original_time`]). The warp is the identity outside the
//! translation's time range.
//!
//! - STEP channels keep their values; each key moves to the output time at
//!   which its original time is reached (`w⁻¹(t_i)`,
//!   [`TimeWarp::output_time`]), so every change happens at the same point
//!   of the path.
//! - LINEAR and CUBICSPLINE channels become LINEAR, sampled as a glTF
//!   player plays the input (linear, spherical linear for rotations with the
//!   shortest-arc convention, or Hermite then normalized for rotations:
//!   glTF 2.0 Appendix C) at every original key moved by `w⁻¹` and at the
//!   translation's new key times in between. Every original key value is
//!   kept exactly at its new time; rotations stay unit length.

use crate::retime::TimeWarp;
use crate::track::{Interpolation, TargetPath, Track};

/// Plays `track` at time `t` as a glTF player does; `rotation` selects
/// spherical linear interpolation and normalization of quaternions.
fn play(track: &Track, rotation: bool, t: f64) -> Vec<f64> {
    let n = track.len();
    let w = track.width;
    if t <= track.times[0] || n == 1 {
        return track.key_value(0).to_vec();
    }
    if t >= track.times[n - 1] {
        return track.key_value(n - 1).to_vec();
    }
    let i = track.times.partition_point(|&k| k <= t) - 1;
    let (ta, tb) = (track.times[i], track.times[i + 1]);
    let dt = tb - ta;
    let u = (t - ta) / dt;
    let a = track.key_value(i);
    let b = track.key_value(i + 1);
    match track.interpolation {
        Interpolation::Step => a.to_vec(),
        Interpolation::Linear if rotation => slerp(a, b, u),
        Interpolation::Linear => (0..w).map(|c| a[c] + (b[c] - a[c]) * u).collect(),
        Interpolation::CubicSpline => {
            let m0 = track.out_tangent(i).expect("cubic");
            let m1 = track.in_tangent(i + 1).expect("cubic");
            let (u2, u3) = (u * u, u * u * u);
            let mut v: Vec<f64> = (0..w)
                .map(|c| {
                    (2.0 * u3 - 3.0 * u2 + 1.0) * a[c]
                        + (u3 - 2.0 * u2 + u) * dt * m0[c]
                        + (-2.0 * u3 + 3.0 * u2) * b[c]
                        + (u3 - u2) * dt * m1[c]
                })
                .collect();
            if rotation {
                normalize(&mut v);
            }
            v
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
/// (Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985).
fn slerp(a: &[f64], b: &[f64], u: f64) -> Vec<f64> {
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
    let mut v: Vec<f64> = (0..4).map(|c| wa * a[c] + wb * sign * b[c]).collect();
    normalize(&mut v);
    v
}

/// Re-times `track` (a channel of `target` on the same node) by `warp`;
/// `grid` are the translation's new key times. See the module docs.
pub fn warp_sibling(track: &Track, target: TargetPath, warp: &TimeWarp<'_>, grid: &[f64]) -> Track {
    let rotation = target == TargetPath::Rotation;
    let moved: Vec<f64> = track.times.iter().map(|&t| warp.output_time(t)).collect();
    let f32r = |x: f64| x as f32 as f64;
    if track.interpolation == Interpolation::Step {
        let mut times: Vec<f64> = Vec::with_capacity(track.len());
        let mut values: Vec<f64> = Vec::with_capacity(track.values.len());
        for (i, &t) in moved.iter().enumerate() {
            let t = f32r(t);
            if times.last() == Some(&t) {
                // two keys now at one f32 time: the later one shows from there on
                values.truncate(values.len() - track.width);
                times.pop();
            }
            times.push(t);
            values.extend_from_slice(track.key_value(i));
        }
        return Track {
            times,
            width: track.width,
            interpolation: Interpolation::Step,
            values,
        };
    }
    let (first, last) = (moved[0], moved[moved.len() - 1]);
    let step = if grid.len() > 1 {
        grid[1] - grid[0]
    } else {
        0.0
    };
    // (output time, original key index if it is an original key)
    let mut when: Vec<(f64, Option<usize>)> = moved
        .iter()
        .enumerate()
        .map(|(i, &t)| (t, Some(i)))
        .collect();
    when.extend(
        grid.iter()
            .filter(|&&g| g > first && g < last)
            .filter(|&&g| !crate::emit::near(&moved, g, 0.25 * step))
            .map(|&g| (g, None)),
    );
    when.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut times: Vec<f64> = Vec::with_capacity(when.len());
    let mut values: Vec<f64> = Vec::with_capacity(when.len() * track.width);
    for (tau, key) in when {
        let t = f32r(tau);
        let value = match key {
            Some(i) => track.key_value(i).to_vec(),
            None => play(track, rotation, warp.original_time(tau)),
        };
        if times.last() == Some(&t) {
            if key.is_none() {
                continue;
            }
            values.truncate(values.len() - track.width);
            times.pop();
        }
        times.push(t);
        values.extend(value);
    }
    Track {
        times,
        width: track.width,
        interpolation: Interpolation::Linear,
        values,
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
        let m = slerp(&a, &b, 0.5);
        let e = (std::f64::consts::PI / 8.0).sin();
        assert!(
            (m[2] - e).abs() < 1e-15 && (m[3] - (std::f64::consts::PI / 8.0).cos()).abs() < 1e-15
        );
        // shortest arc: -b is the same rotation
        let nb = [0.0, 0.0, -h, -h];
        let m2 = slerp(&a, &nb, 0.5);
        assert!((m2[2] - e).abs() < 1e-15);
    }
}
