//! The played measures recomputed from a written file with code of the
//! tests' own: the file is read by the `gltf` crate, and every figure is
//! brute force over the LINEAR keys (no part of `gltf_pace::metrics`), so
//! a test can hold the report to what a player shows.
#![allow(dead_code)]

use gltf::animation::util::ReadOutputs;
use gltf::animation::Property;
use std::path::Path;

/// One LINEAR translation channel as written: f32 times and points.
#[derive(Debug, Clone)]
pub struct Keys {
    pub times: Vec<f64>,
    pub points: Vec<[f64; 3]>,
}

/// The first translation channel of `animations[a]` targeting node
/// `node`, read by the `gltf` crate (LINEAR only).
pub fn translation(path: &Path, a: usize, node: usize) -> Keys {
    let (times, points) = linear_keys(path, (a, node), Property::Translation, |o| match o {
        ReadOutputs::Translations(it) => Some(it.map(|p| p.map(f64::from)).collect()),
        _ => None,
    });
    Keys { times, points }
}

/// The first LINEAR channel of `animations[a]` driving `property` of node
/// `node`, read by the `gltf` crate: its f32 times, and its values as
/// `values` takes them (`None`: not that property's outputs).
fn linear_keys<T>(
    path: &Path,
    (a, node): (usize, usize),
    property: Property,
    values: impl Fn(ReadOutputs<'_>) -> Option<Vec<T>>,
) -> (Vec<f64>, Vec<T>) {
    let (doc, buffers, _) = gltf::import(path).expect("the gltf crate loads the output");
    let anim = doc.animations().nth(a).expect("animation");
    for ch in anim.channels() {
        let target = ch.target();
        if target.property() != property || target.node().index() != node {
            continue;
        }
        assert_eq!(
            ch.sampler().interpolation(),
            gltf::animation::Interpolation::Linear
        );
        let reader = ch.reader(|b| Some(&buffers[b.index()]));
        let times = reader
            .read_inputs()
            .expect("times")
            .map(f64::from)
            .collect();
        let out = values(reader.read_outputs().expect("values"));
        return (
            times,
            out.unwrap_or_else(|| panic!("not a {property:?} channel")),
        );
    }
    panic!("no {property:?} channel of node {node}");
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn lerp(a: [f64; 3], b: [f64; 3], u: f64) -> [f64; 3] {
    [
        a[0] + (b[0] - a[0]) * u,
        a[1] + (b[1] - a[1]) * u,
        a[2] + (b[2] - a[2]) * u,
    ]
}

/// True when the interval from `a` to `b` (seconds) is a jump: at most four
/// f32 steps of its end time long (a cut, shown at once).
pub fn is_jump(a: f64, b: f64) -> bool {
    let step = |x: f64| {
        let f = x.abs() as f32;
        f64::from(f32::from_bits(f.to_bits() + 1) - f)
    };
    b - a <= 4.0 * step(a.abs().max(b.abs()))
}

/// Each key interval that is not a jump: (index, duration, chord length).
fn intervals(k: &Keys) -> Vec<(usize, f64, f64)> {
    (0..k.times.len() - 1)
        .filter(|&i| !is_jump(k.times[i], k.times[i + 1]))
        .map(|i| {
            (
                i,
                k.times[i + 1] - k.times[i],
                norm(sub(k.points[i + 1], k.points[i])),
            )
        })
        .collect()
}

/// (speed_dev, moving speed_dev) over the intervals from `from` to `to`
/// seconds: one mean speed for all of them (holds, the intervals that do
/// not move, left out of the moving figure).
pub fn speed_devs_between(k: &Keys, from: f64, to: f64) -> (f64, f64) {
    let all: Vec<(usize, f64, f64)> = intervals(k)
        .into_iter()
        .filter(|&(i, _, _)| k.times[i] >= from && k.times[i + 1] <= to)
        .collect();
    let length: f64 = all.iter().map(|x| x.2).sum();
    let time: f64 = all.iter().map(|x| x.1).sum();
    let moving_time: f64 = all.iter().filter(|x| x.2 > 0.0).map(|x| x.1).sum();
    let dev = |mean: f64, moving: bool| {
        all.iter()
            .filter(|x| !moving || x.2 > 0.0)
            .map(|x| (x.2 / x.1 / mean - 1.0).abs())
            .fold(0.0, f64::max)
    };
    (dev(length / time, false), dev(length / moving_time, true))
}

/// (speed_dev, moving speed_dev) of the whole channel.
pub fn speed_devs(k: &Keys) -> (f64, f64) {
    speed_devs_between(k, f64::NEG_INFINITY, f64::INFINITY)
}

/// The played length, jumps left out.
pub fn length(k: &Keys) -> f64 {
    intervals(k).iter().map(|x| x.2).sum()
}

/// The distance from `q` to the chord from `a` to `b`.
fn to_chord(q: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let aq = sub(q, a);
    let u = if len2 > 0.0 {
        ((aq[0] * ab[0] + aq[1] * ab[1] + aq[2] * ab[2]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm(sub(q, lerp(a, b, u)))
}

/// The distance from `q` to the played path of `k` (jumps left out).
pub fn to_path(k: &Keys, q: [f64; 3]) -> f64 {
    intervals(k)
        .iter()
        .map(|&(i, _, _)| to_chord(q, k.points[i], k.points[i + 1]))
        .fold(f64::INFINITY, f64::min)
}

/// keys_off: the farthest of `points` from the played path of `k`, over
/// its played length.
pub fn keys_off(k: &Keys, points: &[[f64; 3]]) -> f64 {
    points.iter().map(|&q| to_path(k, q)).fold(0.0, f64::max) / length(k)
}

/// Points along the played path of `k`, every `step` scene units or
/// closer, and every key.
fn samples(k: &Keys, step: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for (i, _, len) in intervals(k) {
        let n = (len / step).ceil().max(1.0) as usize;
        for j in 0..=n {
            out.push(lerp(k.points[i], k.points[i + 1], j as f64 / n as f64));
        }
    }
    out
}

/// path_dev: the farthest point of either played path from the other,
/// over `input`'s played length, from samples every 1e-3 of it.
pub fn path_dev(input: &Keys, output: &Keys) -> f64 {
    let step = 1e-3 * length(input);
    let away = samples(output, step)
        .into_iter()
        .map(|q| to_path(input, q))
        .fold(0.0, f64::max);
    let back = samples(input, step)
        .into_iter()
        .map(|q| to_path(output, q))
        .fold(0.0, f64::max);
    away.max(back) / length(input)
}

/// The turn between the last chord and the first (degrees): what a player
/// looping the clip shows at its seam; and the largest turn between any
/// other two chords that move.
pub fn seam_turn(k: &Keys) -> (f64, f64) {
    let chords: Vec<[f64; 3]> = intervals(k)
        .iter()
        .map(|&(i, _, _)| sub(k.points[i + 1], k.points[i]))
        .filter(|c| norm(*c) > 0.0)
        .collect();
    let angle = |a: [f64; 3], b: [f64; 3]| {
        let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b));
        c.clamp(-1.0, 1.0).acos().to_degrees()
    };
    let seam = angle(chords[chords.len() - 1], chords[0]);
    let inner = chords
        .windows(2)
        .map(|w| angle(w[0], w[1]))
        .fold(0.0, f64::max);
    (seam, inner)
}

/// The rotation channel of `animations[a]` targeting node `node`, read
/// by the `gltf` crate (LINEAR only): f32 times and unit quaternions
/// (x, y, z, w).
pub fn rotation(path: &Path, a: usize, node: usize) -> (Vec<f64>, Vec<[f64; 4]>) {
    linear_keys(path, (a, node), Property::Rotation, |o| match o {
        ReadOutputs::Rotations(r) => Some(r.into_f32().map(|q| q.map(f64::from)).collect()),
        _ => None,
    })
}

/// The rotation a glTF player shows at `t` of LINEAR keys: shortest-arc
/// slerp (glTF 2.0 Appendix C), normalized.
pub fn slerp_at(times: &[f64], quats: &[[f64; 4]], t: f64) -> [f64; 4] {
    let n = times.len();
    // f32 keys are unit to about 1e-8: every result is normalized, the
    // keys at the ends too, so a step there measures no change of scale
    let unit = |q: [f64; 4]| {
        let len = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        q.map(|x| x / len)
    };
    if t <= times[0] {
        return unit(quats[0]);
    }
    if t >= times[n - 1] {
        return unit(quats[n - 1]);
    }
    let k = times.partition_point(|&x| x <= t) - 1;
    let u = (t - times[k]) / (times[k + 1] - times[k]);
    let (a, b) = (quats[k], quats[k + 1]);
    let mut dot: f64 = (0..4).map(|c| a[c] * b[c]).sum();
    let s = if dot < 0.0 { -1.0 } else { 1.0 };
    dot *= s;
    let (wa, wb) = if dot > 1.0 - 1e-12 {
        (1.0 - u, u)
    } else {
        let th = dot.min(1.0).acos();
        (((1.0 - u) * th).sin() / th.sin(), (u * th).sin() / th.sin())
    };
    unit([0, 1, 2, 3].map(|c| wa * a[c] + wb * s * b[c]))
}

/// `v` turned by the unit quaternion `q` (x, y, z, w).
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    // v + 2w (u × v) + 2 u × (u × v), u = (x, y, z)
    let c1 = [
        y * v[2] - z * v[1],
        z * v[0] - x * v[2],
        x * v[1] - y * v[0],
    ];
    let c2 = [
        y * c1[2] - z * c1[1],
        z * c1[0] - x * c1[2],
        x * c1[1] - y * c1[0],
    ];
    [0, 1, 2].map(|i| v[i] + 2.0 * (w * c1[i] + c2[i]))
}

/// The angle between two directions, degrees.
pub fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b));
    c.clamp(-1.0, 1.0).acos().to_degrees()
}
