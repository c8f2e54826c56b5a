//! Writes the benchmark GLB (see `tests/common/bench_asset.rs`, which the
//! benchmarks and tests share): `channels` nodes, each with a
//! LINEAR translation and a LINEAR rotation channel of `keys` uneven keys
//! sharing one time accessor (32 bytes per key and node).
//!
//! Run: `cargo run --release --example gen_bench_asset -- OUT.glb [CHANNELS [KEYS [SEED]]]`
//! (defaults 200 channels × 10,000 keys, seed 1: a 64 MB BIN chunk).

#[path = "../../tests/common/bench_asset.rs"]
mod asset;

use std::process::ExitCode;

const USAGE: &str = "usage: gen_bench_asset OUT.glb [CHANNELS [KEYS [SEED]]] (defaults 200 10000 1; KEYS >= 2, CHANNELS >= 1)";

fn arg(args: &[String], i: usize, default: u64) -> Result<u64, String> {
    match args.get(i) {
        None => Ok(default),
        Some(s) => s
            .parse()
            .map_err(|_| format!("'{s}' is not a non-negative integer\n{USAGE}")),
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().ok_or_else(|| USAGE.to_string())?;
    if args.len() > 4 {
        return Err(USAGE.into());
    }
    let channels = arg(&args, 1, 200)? as usize;
    let keys = arg(&args, 2, 10_000)? as usize;
    let seed = arg(&args, 3, 1)?;
    if channels < 1 || keys < 2 {
        return Err(USAGE.into());
    }
    if channels.saturating_mul(keys).saturating_mul(32) > u32::MAX as usize - (1 << 24) {
        return Err(format!(
            "{channels} × {keys} keys do not fit a GLB (4 GiB)\n{USAGE}"
        ));
    }
    let bytes = asset::bench_glb(channels, keys, seed);
    std::fs::write(out, &bytes).map_err(|e| format!("cannot write {out}: {e}"))?;
    println!(
        "{out}: {channels} nodes × {keys} keys (translation + rotation), {} bytes",
        bytes.len()
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::asset::*;
    use gltf_pace::gltf_io::Asset;
    use gltf_pace::track::{Interpolation, TargetPath};

    /// Largest allowed deviation of a written quaternion's length from 1
    /// (dimensionless; f32 rounding of four components).
    const UNIT_TOL: f64 = 1e-6;

    #[test]
    fn glb_parses_with_the_promised_layout() {
        let (channels, keys) = (3, 50);
        let bytes = bench_glb(channels, keys, 7);
        let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        assert_eq!(bytes.len(), 12 + 8 + json_len + 8 + channels * keys * 32);
        let asset = Asset::from_slice(&bytes, None, "gen.glb").expect("parses");
        let chans = asset.channels().expect("decodes");
        assert_eq!(chans.len(), 2 * channels);
        for pair in chans.chunks(2) {
            let (t, r) = (&pair[0], &pair[1]);
            assert_eq!(t.info.target, Some(TargetPath::Translation));
            assert_eq!(r.info.target, Some(TargetPath::Rotation));
            assert_eq!(
                t.input_accessor, r.input_accessor,
                "the time accessor is shared"
            );
            assert_ne!(t.info.sampler, r.info.sampler);
            assert_eq!(t.track.interpolation, Interpolation::Linear);
            assert_eq!(t.track.len(), keys);
            assert!(t.track.times.windows(2).all(|w| w[1] > w[0]));
            for q in r.track.values.chunks(4) {
                let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                assert!((n - 1.0).abs() < UNIT_TOL, "|q| = {n}");
            }
        }
    }

    #[test]
    fn same_seed_same_bytes_other_seed_other_bytes() {
        assert_eq!(bench_glb(2, 30, 5), bench_glb(2, 30, 5));
        assert_ne!(bench_glb(2, 30, 5), bench_glb(2, 30, 6));
    }

    #[test]
    fn keys_are_uneven_in_time_and_in_speed() {
        let k = node_keys(1, 0, 2_000);
        let dt: Vec<f64> = k.times.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
        let (lo, hi) = dt
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        // 1/30 s × [0.35, 1.65] × (1 ± 0.1), within f32 rounding of the times
        assert!(lo > 0.35 * 0.9 / 30.0 * 0.999 && hi < 1.65 * 1.1 / 30.0 * 1.001);
        assert!(hi / lo > 2.0, "interval spread {}", hi / lo);
        let speed: Vec<f64> = k
            .translations
            .windows(2)
            .zip(&dt)
            .map(|(p, &dt)| {
                let d: f64 = (0..3).map(|i| ((p[1][i] - p[0][i]) as f64).powi(2)).sum();
                d.sqrt() / dt
            })
            .collect();
        let (vlo, vhi) = speed
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(vlo > 0.0, "no holds");
        assert!(vhi / vlo > 3.0, "speed spread {}", vhi / vlo);
    }
}
