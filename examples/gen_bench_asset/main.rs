//! Writes the benchmark GLB (see `asset.rs`): `channels` nodes, each with a
//! LINEAR translation and a LINEAR rotation channel of `keys` uneven keys
//! sharing one time accessor (32 bytes per key and node).
//!
//! Run: `cargo run --release --example gen_bench_asset -- OUT.glb [CHANNELS [KEYS [SEED]]]`
//! (defaults 200 channels × 10,000 keys, seed 1: a 64 MB BIN chunk).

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
