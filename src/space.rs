//! World space (`--space world`): a node's path composed with the played
//! transforms of its animated ancestors, and keys in the parent's space
//! that play a world path as asked. glTF-free: the ancestors come as a
//! [`Chain`] of static or keyed translation, rotation and scale.
//!
//! # Method
//!
//! The parent's world transform `M(t)` is the product, root first, of
//! each ancestor's `T·R·S` as a glTF player plays it (Appendix C: LINEAR
//! translation and scale interpolate, rotations slerp on the shortest
//! arc, CUBICSPLINE is Hermite, normalized for rotations). The world path
//! `W(t) = M(t)·P(t)` (`P` the node's fitted path) becomes CUBICSPLINE
//! keys at every key time of the node and its ancestors, with one-sided
//! derivatives on either side (second-order differences over
//! [`DIFF_REL`] of the spacing), kinks included, and keys between them
//! where the Hermite would stray from `W` by more than [`WORLD_TOL_REL`]
//! of its size (halving the interval). That track is
//! re-timed like any other; the ancestors keep their times, so at output
//! time `τ` the new world point `W_k` becomes the local key
//! `M(τ)⁻¹·W_k` (tangents `M⁻¹(W′ − M′·p)`).
//!
//! Between two LINEAR keys a player moves the node on a straight line in
//! its parent's space while the parent turns, so the played world speed
//! varies within an interval, in proportion to the interval's duration;
//! [`played_speeds`] measures it densely.

use crate::track::{Interpolation, Track};
use glam::{DAffine3, DMat4, DQuat, DVec3};

/// Keys are added to the world path where the Hermite between two would
/// stray from it by more than this fraction of its size (the diagonal of
/// its keys' box; dimensionless).
pub(crate) const WORLD_TOL_REL: f64 = 1e-7;

/// Deepest halving of an interval between two keys for [`WORLD_TOL_REL`]
/// (2^-16 of the interval).
const WORLD_DEPTH: usize = 16;

/// The step of the one-sided differences, as a fraction of the sample
/// spacing (dimensionless): small enough that the second-order stencil's
/// error is below f64 rounding of the difference, large enough that the
/// rounding stays below 1e-9 of the speed.
pub(crate) const DIFF_REL: f64 = 1e-4;

/// One ancestor's local transform: each part fixed, or keyed.
#[derive(Debug, Clone)]
pub(crate) struct Link {
    /// A fixed `matrix` (the node has no TRS then, and no keys).
    pub matrix: Option<DAffine3>,
    pub translation: (DVec3, Option<Track>),
    pub rotation: (DQuat, Option<Track>),
    pub scale: (DVec3, Option<Track>),
}

/// A node's ancestors, root first.
#[derive(Debug, Clone, Default)]
pub(crate) struct Chain {
    pub links: Vec<Link>,
}

/// The value of `track` at `t` as a glTF player shows it (`rotation`:
/// slerp and normalized).
fn play(track: &Track, t: f64, rotation: bool) -> Vec<f64> {
    let n = track.len();
    let w = track.width;
    if n == 1 || t <= track.times[0] {
        return track.key_value(0).to_vec();
    }
    if t >= track.times[n - 1] {
        return track.key_value(n - 1).to_vec();
    }
    let i = track.times.partition_point(|&x| x <= t) - 1;
    let (ta, tb) = (track.times[i], track.times[i + 1]);
    let u = (t - ta) / (tb - ta);
    let (a, b) = (track.key_value(i), track.key_value(i + 1));
    match track.interpolation {
        Interpolation::Step => a.to_vec(),
        Interpolation::Linear if rotation => {
            let qa = DQuat::from_xyzw(a[0], a[1], a[2], a[3]);
            let qb = DQuat::from_xyzw(b[0], b[1], b[2], b[3]);
            let q = qa.slerp(qb, u).normalize();
            vec![q.x, q.y, q.z, q.w]
        }
        Interpolation::Linear => (0..w).map(|c| a[c] + (b[c] - a[c]) * u).collect(),
        Interpolation::CubicSpline => {
            let dt = tb - ta;
            let m0 = track.out_tangent(i).unwrap_or(&[]);
            let m1 = track.in_tangent(i + 1).unwrap_or(&[]);
            let (u2, u3) = (u * u, u * u * u);
            let at = |m: &[f64], c: usize| m.get(c).copied().unwrap_or(0.0);
            let mut v: Vec<f64> = (0..w)
                .map(|c| {
                    (2.0 * u3 - 3.0 * u2 + 1.0) * a[c]
                        + (u3 - 2.0 * u2 + u) * dt * at(m0, c)
                        + (-2.0 * u3 + 3.0 * u2) * b[c]
                        + (u3 - u2) * dt * at(m1, c)
                })
                .collect();
            if rotation {
                let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if len > 0.0 {
                    v.iter_mut().for_each(|x| *x /= len);
                }
            }
            v
        }
    }
}

fn vec3(track: &Option<Track>, fixed: DVec3, t: f64) -> DVec3 {
    match track {
        Some(tr) if tr.width == 3 && !tr.is_empty() => {
            let v = play(tr, t, false);
            DVec3::new(v[0], v[1], v[2])
        }
        _ => fixed,
    }
}

impl Link {
    /// The link's transform at `t`.
    fn at(&self, t: f64) -> DAffine3 {
        if let Some(m) = self.matrix {
            return m;
        }
        let r = match &self.rotation.1 {
            Some(tr) if tr.width == 4 && !tr.is_empty() => {
                let v = play(tr, t, true);
                DQuat::from_xyzw(v[0], v[1], v[2], v[3])
            }
            _ => self.rotation.0,
        };
        let tr = vec3(&self.translation.1, self.translation.0, t);
        let s = vec3(&self.scale.1, self.scale.0, t);
        DAffine3::from_scale_rotation_translation(s, r.normalize(), tr)
    }

    /// True when a part of it is keyed.
    pub(crate) fn is_keyed(&self) -> bool {
        self.tracks().next().is_some()
    }

    fn tracks(&self) -> impl Iterator<Item = &Track> {
        [&self.translation.1, &self.rotation.1, &self.scale.1]
            .into_iter()
            .flatten()
    }
}

impl Chain {
    /// The parent's world transform at time `t`.
    pub(crate) fn at(&self, t: f64) -> DAffine3 {
        self.links
            .iter()
            .fold(DAffine3::IDENTITY, |m, l| m * l.at(t))
    }

    /// The key times of the ancestors' tracks, sorted.
    fn key_times(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self
            .links
            .iter()
            .flat_map(Link::tracks)
            .flat_map(|tr| tr.times.iter().copied())
            .collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }

    /// True when a track of the chain repeats a key time (a jump).
    pub(crate) fn has_jumps(&self) -> bool {
        self.links
            .iter()
            .flat_map(Link::tracks)
            .any(|tr| tr.times.windows(2).any(|w| w[1] <= w[0]))
    }

    /// True when the parent's transform is invertible all along: every
    /// keyed and fixed scale non-zero and finite.
    pub(crate) fn invertible(&self) -> bool {
        self.links.iter().all(|l| {
            let fixed = match l.matrix {
                Some(m) => m.matrix3.determinant().abs() > 0.0,
                None => l.scale.0.abs().min_element() > 0.0,
            };
            let keyed = l.scale.1.iter().all(|tr| {
                tr.values
                    .chunks(3)
                    .all(|v| v.iter().all(|x| x.abs() > 0.0 && x.is_finite()))
            });
            fixed && keyed
        })
    }
}

/// `f`'s one-sided derivative at `t` from the `side` (−1: before, +1:
/// after), a second-order difference over `h`.
fn one_sided(f: &dyn Fn(f64) -> DVec3, t: f64, h: f64, side: f64) -> DVec3 {
    let s = side * h;
    (f(t + s) * 4.0 - f(t + 2.0 * s) - f(t) * 3.0) / (2.0 * s)
}

/// The world path of a node's path (in its parent's space, `position(t)`
/// over `t0..t1`, its knots `knots`) under `chain`: CUBICSPLINE keys at
/// every key time of the node and its ancestors, and between them where
/// the Hermite between two keys would stray from the world path by more
/// than [`WORLD_TOL_REL`] of its size (see the module docs).
pub(crate) fn world_track(
    position: &dyn Fn(f64) -> DVec3,
    (t0, t1, knots): (f64, f64, &[f64]),
    chain: &Chain,
) -> Track {
    let world = |t: f64| chain.at(t).transform_point3(position(t));
    let mut stops: Vec<f64> = knots
        .iter()
        .copied()
        .chain(chain.key_times())
        .filter(|&t| t >= t0 && t <= t1)
        .chain([t0, t1])
        .collect();
    stops.sort_by(f64::total_cmp);
    stops.dedup();
    // the key at t: (time, in-tangent, point, out-tangent), one-sided
    // over `h` of the spacing on each side
    let key = |t: f64, h: f64| -> [DVec3; 3] {
        let d_in = if t > t0 {
            one_sided(&world, t, DIFF_REL * h, -1.0)
        } else {
            DVec3::ZERO
        };
        let d_out = if t < t1 {
            one_sided(&world, t, DIFF_REL * h, 1.0)
        } else {
            DVec3::ZERO
        };
        [d_in, world(t), d_out]
    };
    let (lo, hi) = stops.iter().map(|&t| world(t)).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    let tol = WORLD_TOL_REL * (hi - lo).length().max(f64::MIN_POSITIVE);
    let mut keys: Vec<(f64, [DVec3; 3])> = Vec::with_capacity(stops.len());
    for w in stops.windows(2) {
        let (a, b) = (w[0], w[1]);
        if keys.is_empty() {
            keys.push((a, key(a, b - a)));
        }
        // split [a, b] until each part's Hermite follows the world path
        let mut todo = vec![(a, b, 0usize)];
        while let Some((x, y, depth)) = todo.pop() {
            let (kx, ky) = (key(x, y - x), key(y, y - x));
            let strays = [0.25, 0.5, 0.75].iter().any(|&u| {
                let seg = crate::curve::CubicSegment::hermite(
                    kx[1],
                    kx[2] * (y - x),
                    ky[1],
                    ky[0] * (y - x),
                );
                (seg.eval(u) - world(x + u * (y - x))).length() > tol
            });
            if strays && depth < WORLD_DEPTH && y - x > 1e-6 * (t1 - t0) {
                let m = 0.5 * (x + y);
                // the later half first off the stack: keys in order
                todo.push((m, y, depth + 1));
                todo.push((x, m, depth + 1));
            } else {
                let last = keys.len() - 1;
                keys[last].1[2] = kx[2];
                keys.push((y, ky));
            }
        }
    }
    let times = keys.iter().map(|k| k.0).collect();
    let values = keys
        .iter()
        .flat_map(|k| {
            k.1.iter()
                .flat_map(|v| [v.x, v.y, v.z])
                .collect::<Vec<f64>>()
        })
        .collect();
    Track {
        times,
        width: 3,
        interpolation: Interpolation::CubicSpline,
        values,
    }
}

/// World keys `world` (played at their own times, the parent as `chain`
/// plays then) as keys in the parent's space: `M(τ)⁻¹·W` and, for
/// CUBICSPLINE, tangents `M⁻¹(W′ − M′·p)` from either side.
pub(crate) fn to_local(world: &Track, chain: &Chain) -> Track {
    let cubic = world.interpolation == Interpolation::CubicSpline;
    let n = world.len();
    let mut values = Vec::with_capacity(world.values.len());
    for k in 0..n {
        let t = world.times[k];
        let m = chain.at(t);
        let inv = m.inverse();
        let v = world.key_value(k);
        let p = inv.transform_point3(DVec3::new(v[0], v[1], v[2]));
        if !cubic {
            values.extend([p.x, p.y, p.z]);
            continue;
        }
        // M′·p from each side, over a step of the neighbouring interval
        let moved = |s: f64| chain.at(s).transform_point3(p);
        let tangent = |w: Option<&[f64]>, side: f64, h: Option<f64>| -> DVec3 {
            let (Some(w), Some(h)) = (w, h) else {
                return DVec3::ZERO;
            };
            let dm = one_sided(&moved, t, DIFF_REL * h, side);
            inv.transform_vector3(DVec3::new(w[0], w[1], w[2]) - dm)
        };
        let h_in = (k > 0).then(|| t - world.times[k - 1]);
        let h_out = (k + 1 < n).then(|| world.times[k + 1] - t);
        let a = tangent(world.in_tangent(k), -1.0, h_in);
        let b = tangent(world.out_tangent(k), 1.0, h_out);
        for x in [a, p, b] {
            values.extend([x.x, x.y, x.z]);
        }
    }
    Track {
        times: world.times.clone(),
        width: 3,
        interpolation: world.interpolation,
        values,
    }
}

/// The played world speed of `local` (keys in the parent's space) under
/// `chain`, sampled `per_interval` times in each key interval: the
/// speed_dev while moving (each sampled step that moves, against their
/// mean) and over the whole clip (every step against the length over the
/// whole duration). The speed at each interval's ends, extrapolated from
/// its two steps there, counts too: it varies smoothly inside the interval,
/// so the figure is not below what denser sampling finds.
pub(crate) fn played_speeds(local: &Track, chain: &Chain, per_interval: usize) -> (f64, f64) {
    let per = per_interval.max(1);
    let mut steps: Vec<(f64, f64)> = Vec::new();
    let mut intervals: Vec<(usize, usize)> = Vec::new();
    for k in 0..local.len().saturating_sub(1) {
        let (a, b) = (local.times[k], local.times[k + 1]);
        if b <= a {
            continue;
        }
        let at = |t: f64| {
            let v = play(local, t, false);
            chain.at(t).transform_point3(DVec3::new(v[0], v[1], v[2]))
        };
        let mut prev = at(a);
        let first = steps.len();
        for j in 1..=per {
            let t = a + (b - a) * j as f64 / per as f64;
            let next = at(t);
            steps.push(((next - prev).length(), (b - a) / per as f64));
            prev = next;
        }
        intervals.push((first, steps.len() - 1));
    }
    let scale = steps.iter().map(|s| s.0).fold(0.0, f64::max);
    let moves = |s: &(f64, f64)| s.0 > 1e-12 * scale;
    let speed = |i: usize| steps[i].0 / steps[i].1;
    // the interval's end speeds, where both steps next to an end move
    let edges: Vec<f64> = intervals
        .iter()
        .filter(|&&(i, j)| j > i && steps[i..=j].iter().all(moves))
        .flat_map(|&(i, j)| {
            let start = speed(i) - 0.5 * (speed(i + 1) - speed(i));
            let end = speed(j) + 0.5 * (speed(j) - speed(j - 1));
            [start, end]
        })
        .collect();
    let length: f64 = steps.iter().map(|s| s.0).sum();
    let dev_over = |moving: bool| {
        let kept: Vec<&(f64, f64)> = steps.iter().filter(|s| !moving || moves(s)).collect();
        let time: f64 = kept.iter().map(|s| s.1).sum();
        if time <= 0.0 || length <= 0.0 {
            return 0.0;
        }
        let mean = length / time;
        let off = |v: f64| (v / mean - 1.0).abs();
        let sampled = kept.iter().map(|s| off(s.0 / s.1));
        sampled
            .chain(edges.iter().map(|&v| off(v)))
            .fold(0.0, f64::max)
    };
    (dev_over(true), dev_over(false))
}

/// A `matrix` of 16 numbers, column-major as glTF writes it, as an affine
/// transform; `None` when it is not one (its last row is not 0 0 0 1).
pub(crate) fn affine(m: &[f64; 16]) -> Option<DAffine3> {
    let m4 = DMat4::from_cols_array(m);
    let row = m4.row(3);
    (row.abs_diff_eq(glam::DVec4::new(0.0, 0.0, 0.0, 1.0), 1e-12)).then(|| DAffine3::from_mat4(m4))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A turntable: turning about +y at `w` rad/s from 0 to 10 s.
    fn turntable(w: f64) -> Chain {
        let times: Vec<f64> = (0..=40).map(|k| k as f64 * 0.25).collect();
        let values = times
            .iter()
            .flat_map(|&t| {
                let q = DQuat::from_rotation_y(w * t);
                [q.x, q.y, q.z, q.w]
            })
            .collect();
        let rot = Track {
            times,
            width: 4,
            interpolation: Interpolation::Linear,
            values,
        };
        Chain {
            links: vec![Link {
                matrix: None,
                translation: (DVec3::ZERO, None),
                rotation: (DQuat::IDENTITY, Some(rot)),
                scale: (DVec3::ONE, None),
            }],
        }
    }

    #[test]
    fn a_point_at_rest_on_a_turntable_traces_its_circle() {
        let chain = turntable(0.5);
        let at = |_t: f64| DVec3::new(2.0, 0.0, 0.0);
        let w = world_track(&at, (0.0, 10.0, &[0.0, 10.0]), &chain);
        for k in 0..w.len() {
            let t = w.times[k];
            let v = w.key_value(k);
            let want = DQuat::from_rotation_y(0.5 * t) * DVec3::new(2.0, 0.0, 0.0);
            assert!((DVec3::new(v[0], v[1], v[2]) - want).length() < 1e-12);
            // speed along the circle: 2 × 0.5
            if k + 1 < w.len() {
                let out = w.out_tangent(k).unwrap();
                assert!((DVec3::new(out[0], out[1], out[2]).length() - 1.0).abs() < 1e-7);
            }
        }
        // back to the parent's space: the point again
        let local = to_local(&w, &chain);
        for k in 0..local.len() {
            let v = local.key_value(k);
            assert!((DVec3::new(v[0], v[1], v[2]) - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-12);
        }
    }
}
