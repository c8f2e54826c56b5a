//! Writes random small animated glTF assets of every shape the re-timing
//! meets, for sweeps that compare builds or check targets on paths the
//! fixtures lack.
//!
//! Run: `cargo run --release --example gen_random_assets -- OUT_DIR [COUNT [SEED]]`
//! (defaults 300 assets, seed 1). Each `aNNN.gltf` (one file, data URI)
//! holds one node with a translation channel and a rotation channel
//! sharing its times: 3 to 80 keys over 0.5 to 30 s, shaped random,
//! smooth, planar, straight, zigzag or with holds, at scales of 0.01 to
//! 1,000 units and offsets up to 20 times the scale; half LINEAR, half
//! CUBICSPLINE (tangents from neighbouring keys).

use base64::Engine as _;
use std::f64::consts::PI;
use std::process::ExitCode;

/// xorshift64*: deterministic for a seed, so sweeps can be repeated.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

const SHAPES: [&str; 6] = ["random", "smooth", "planar", "straight", "zigzag", "holds"];

/// One asset's key times and points.
fn keys(rng: &mut Rng, shape: &str) -> (Vec<f64>, Vec<[f64; 3]>) {
    let n = 3 + (rng.unit() * 78.0) as usize;
    let duration = rng.range(0.5, 30.0);
    // uneven times: sorted uniform draws with the ends fixed
    let mut times: Vec<f64> = (0..n).map(|_| rng.unit() * duration).collect();
    times.sort_by(f64::total_cmp);
    times[0] = 0.0;
    times[n - 1] = duration;
    for i in 1..n {
        if times[i] <= times[i - 1] + 1e-3 {
            times[i] = times[i - 1] + 1e-3;
        }
    }
    let scale = 10f64.powf(rng.range(-2.0, 3.0));
    let offset = [0, 1, 2].map(|_| rng.range(-20.0, 20.0) * scale * rng.unit());
    let (w1, w2, phase) = (rng.range(0.5, 3.0), rng.range(0.5, 3.0), rng.range(0.0, PI));
    let mut points: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let u = i as f64 / (n - 1) as f64;
            let p = match shape {
                "smooth" => [(w1 * PI * u).cos(), (w2 * PI * u + phase).sin(), 0.3 * u],
                "planar" => [(w1 * PI * u).cos(), (w1 * PI * u).sin() * 0.7, 0.0],
                "straight" => [u, 0.5 * u, -0.25 * u],
                "zigzag" => [u, if i % 2 == 0 { 0.0 } else { 0.2 }, 0.0],
                _ => [rng.unit(), rng.unit(), rng.unit()],
            };
            [0, 1, 2].map(|c| offset[c] + scale * p[c])
        })
        .collect();
    if shape == "holds" {
        // a few keys repeat the one before: the node stands still there
        for i in 1..n {
            if rng.unit() < 0.25 {
                points[i] = points[i - 1];
            }
        }
    }
    (times, points)
}

/// The asset's JSON text.
fn asset(rng: &mut Rng, index: usize) -> String {
    let shape = SHAPES[index % SHAPES.len()];
    let cubic = index % 2 == 1;
    let (times, points) = keys(rng, shape);
    let n = times.len();
    let mut bytes: Vec<u8> = Vec::new();
    let f = |bytes: &mut Vec<u8>, v: f64| bytes.extend((v as f32).to_le_bytes());
    for &t in &times {
        f(&mut bytes, t);
    }
    let values_at = bytes.len();
    for i in 0..n {
        let p = points[i];
        if cubic {
            // a tangent from the neighbours (per second)
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = (times[b] - times[a]).max(1e-6);
            let m = [0, 1, 2].map(|c| (points[b][c] - points[a][c]) / dt);
            for v in m.iter().chain(&p).chain(&m) {
                f(&mut bytes, *v);
            }
        } else {
            for v in p {
                f(&mut bytes, v);
            }
        }
    }
    let rotations_at = bytes.len();
    for &t in &times {
        let half = 0.5 * t / times[n - 1] * PI;
        for v in [0.0, half.sin(), 0.0, half.cos()] {
            f(&mut bytes, v);
        }
    }
    let per_key = if cubic { 3 } else { 1 };
    let doc = serde_json::json!({
        "asset": {"version": "2.0", "generator": "gen_random_assets"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": format!("{shape}_{index}")}],
        "buffers": [{
            "byteLength": bytes.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes)),
        }],
        "bufferViews": [
            {"buffer": 0, "byteLength": values_at},
            {"buffer": 0, "byteOffset": values_at, "byteLength": rotations_at - values_at},
            {"buffer": 0, "byteOffset": rotations_at, "byteLength": bytes.len() - rotations_at},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "SCALAR",
             "min": [times[0] as f32], "max": [times[n - 1] as f32]},
            {"bufferView": 1, "componentType": 5126, "count": n * per_key, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC4"},
        ],
        "animations": [{
            "samplers": [
                {"input": 0, "output": 1, "interpolation": if cubic { "CUBICSPLINE" } else { "LINEAR" }},
                {"input": 0, "output": 2},
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": "translation"}},
                {"sampler": 1, "target": {"node": 0, "path": "rotation"}},
            ],
        }],
    });
    serde_json::to_string_pretty(&doc).expect("json")
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: gen_random_assets OUT_DIR [COUNT [SEED]] (defaults 300 1)";
    let Some(out) = args.first() else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let num = |i: usize, d: u64| args.get(i).map_or(Some(d), |s| s.parse().ok());
    let (Some(count), Some(seed)) = (num(1, 300), num(2, 1)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("{out}: {e}");
        return ExitCode::from(1);
    }
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    for i in 0..count as usize {
        let path = std::path::Path::new(out).join(format!("a{i:03}.gltf"));
        if let Err(e) = std::fs::write(&path, asset(&mut rng, i)) {
            eprintln!("{}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}
