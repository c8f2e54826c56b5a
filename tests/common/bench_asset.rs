//! The benchmark asset: a GLB with `channels` animated nodes, each with a
//! LINEAR translation channel and a LINEAR rotation sibling of `keys` keys
//! that share one time accessor.
//!
//! Bytes per key: time 4 (f32 SCALAR) + translation 12 (f32 VEC3) +
//! rotation 16 (f32 VEC4) = 32, so 200 channels × 10,000 keys make a
//! 64,000,000-byte BIN chunk (plus about 100 KB of JSON).
//!
//! Keys are uneven in time and in distance: the key interval in seconds is
//! 1/30 s times a smooth random factor in [0.35, 1.65] with ±10 % jitter,
//! and the curve parameter advances by an independent smooth random step,
//! so the played speed jumps from key to key. Each path is a sum of three
//! sinusoids per axis (periods of 60 to 400 keys), smooth on the scale of
//! the keys, with no holds or cusps. Rotations are unit quaternions about
//! a slowly turning axis. Everything comes from a SplitMix64 stream
//! (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014) seeded by `seed`, so a seed always gives the same bytes.
//! Layout per glTF 2.0 §5 (accessors, bufferViews without byteStride as
//! animation data requires) and the GLB container of §4.4.

use std::f64::consts::TAU;

/// SplitMix64: one 64-bit state, uniform f64 in [0, 1).
pub struct Rng(u64);

impl Rng {
    /// A stream from `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next uniform value in [0, 1) (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// A smooth random function of the key index: three sinusoids with random
/// periods (in keys) and phases, normalized to [-1, 1].
struct Wave {
    terms: [(f64, f64, f64); 3],
}

impl Wave {
    fn new(rng: &mut Rng, min_period_keys: f64, max_period_keys: f64) -> Wave {
        let mut terms = [(0.0, 0.0, 0.0); 3];
        for t in &mut terms {
            let amp = rng.range(0.3, 1.0);
            let omega = TAU / rng.range(min_period_keys, max_period_keys);
            let phase = rng.range(0.0, TAU);
            *t = (amp, omega, phase);
        }
        Wave { terms }
    }

    fn at(&self, x: f64) -> f64 {
        let total: f64 = self.terms.iter().map(|t| t.0).sum();
        self.terms
            .iter()
            .map(|&(a, w, p)| a * (w * x + p).sin())
            .sum::<f64>()
            / total
    }
}

/// Keys of one node: times in seconds, positions, unit quaternions (x, y, z, w).
pub struct NodeKeys {
    /// Strictly increasing as f32.
    pub times: Vec<f32>,
    /// Scene units.
    pub translations: Vec<[f32; 3]>,
    /// Unit length to f32 rounding.
    pub rotations: Vec<[f32; 4]>,
}

/// The keys of node `index` (its own sub-stream of `seed`).
pub fn node_keys(seed: u64, index: usize, keys: usize) -> NodeKeys {
    let mut rng = Rng::new(seed ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    let pace = Wave::new(&mut rng, 40.0, 300.0);
    let stride = Wave::new(&mut rng, 40.0, 300.0);
    let axes = [
        Wave::new(&mut rng, 60.0, 400.0),
        Wave::new(&mut rng, 60.0, 400.0),
        Wave::new(&mut rng, 60.0, 400.0),
    ];
    let spin = Wave::new(&mut rng, 80.0, 500.0);
    let tilt = Wave::new(&mut rng, 80.0, 500.0);
    let amp = rng.range(2.0, 8.0);
    let centre = [
        rng.range(-50.0, 50.0),
        rng.range(-50.0, 50.0),
        rng.range(-50.0, 50.0),
    ];

    let mut times = Vec::with_capacity(keys);
    let mut translations = Vec::with_capacity(keys);
    let mut rotations = Vec::with_capacity(keys);
    let (mut t, mut u) = (0.0f64, 0.0f64);
    for i in 0..keys {
        if i > 0 {
            let x = i as f64;
            // seconds: 1/30 s × [0.35, 1.65] × (1 ± 0.1)
            t += (1.0 + 0.65 * pace.at(x)) * rng.range(0.9, 1.1) / 30.0;
            // curve parameter, in "keys": [0.3, 1.7] × (1 ± 0.1)
            u += (1.0 + 0.7 * stride.at(x)) * rng.range(0.9, 1.1);
        }
        times.push(t as f32);
        let p: [f32; 3] = std::array::from_fn(|k| (centre[k] + amp * axes[k].at(u)) as f32);
        translations.push(p);
        let angle = 1.5 * spin.at(u);
        let theta = 0.8 * tilt.at(u);
        let axis = [theta.sin() * 0.6, theta.cos(), theta.sin() * 0.8];
        let (s, c) = (0.5 * angle).sin_cos();
        rotations.push([
            (axis[0] * s) as f32,
            (axis[1] * s) as f32,
            (axis[2] * s) as f32,
            c as f32,
        ]);
    }
    NodeKeys {
        times,
        translations,
        rotations,
    }
}

fn push_f32s(bin: &mut Vec<u8>, values: impl IntoIterator<Item = f32>) {
    for v in values {
        bin.extend_from_slice(&v.to_le_bytes());
    }
}

/// The whole GLB: `channels` nodes × `keys` keys (`keys` ≥ 2), from `seed`.
pub fn bench_glb(channels: usize, keys: usize, seed: u64) -> Vec<u8> {
    use serde_json::{json, Value};
    let mut bin: Vec<u8> = Vec::with_capacity(channels * keys * 32);
    let (mut nodes, mut views, mut accessors, mut samplers, mut chans) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let view = |bin: &mut Vec<u8>, start: usize, views: &mut Vec<Value>| {
        views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start}));
        views.len() - 1
    };
    for n in 0..channels {
        let k = node_keys(seed, n, keys);
        nodes.push(json!({"name": format!("mover_{n}")}));

        let start = bin.len();
        push_f32s(&mut bin, k.times.iter().copied());
        let tv = view(&mut bin, start, &mut views);
        accessors.push(json!({
            "bufferView": tv, "componentType": 5126, "count": keys, "type": "SCALAR",
            "min": [k.times[0]], "max": [k.times[keys - 1]]
        }));
        let time_acc = accessors.len() - 1;

        let start = bin.len();
        push_f32s(&mut bin, k.translations.iter().flatten().copied());
        let pv = view(&mut bin, start, &mut views);
        accessors
            .push(json!({"bufferView": pv, "componentType": 5126, "count": keys, "type": "VEC3"}));
        let pos_acc = accessors.len() - 1;

        let start = bin.len();
        push_f32s(&mut bin, k.rotations.iter().flatten().copied());
        let rv = view(&mut bin, start, &mut views);
        accessors
            .push(json!({"bufferView": rv, "componentType": 5126, "count": keys, "type": "VEC4"}));
        let rot_acc = accessors.len() - 1;

        samplers.push(json!({"input": time_acc, "output": pos_acc, "interpolation": "LINEAR"}));
        chans.push(
            json!({"sampler": samplers.len() - 1, "target": {"node": n, "path": "translation"}}),
        );
        samplers.push(json!({"input": time_acc, "output": rot_acc, "interpolation": "LINEAR"}));
        chans.push(
            json!({"sampler": samplers.len() - 1, "target": {"node": n, "path": "rotation"}}),
        );
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "gltf-pace gen_bench_asset"},
        "scene": 0,
        "scenes": [{"nodes": (0..channels).collect::<Vec<_>>()}],
        "nodes": nodes,
        "animations": [{"name": "bench", "samplers": samplers, "channels": chans}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
    });
    let mut json_bytes = serde_json::to_vec(&doc).expect("a JSON value serializes");
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}
