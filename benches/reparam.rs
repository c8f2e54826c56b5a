//! Library pipeline benchmark: `gltf_pace::reparam::reparam` with default
//! options (30 fps, constant speed, siblings warped) on an in-memory GLB of
//! a few nodes, each with a LINEAR translation and a LINEAR rotation
//! channel sharing one time accessor (the generator of
//! `examples/gen_bench_asset`, seed 1), for `--emit linear` and
//! `--emit cubic`, at two key counts per channel (4× apart) so that the
//! per-key cost shows whether the pipeline scales linearly.
//!
//! Parsing (`Asset::from_slice`) is set-up and not timed; the timed part is
//! the whole `reparam` call: decoding, fitting, arc length, re-timing,
//! emission, sibling warp, the before/after measures, write-back and
//! pruning. Before the criterion runs it prints the median ns per output
//! translation key of each case (sibling keys are written too but not
//! counted).
//!
//! Run: `cargo bench --bench reparam`

// its own checks are tests of the example, not benchmarks
#[allow(dead_code, unused_imports)]
#[path = "../tests/common/bench_asset.rs"]
mod asset;

use criterion::{criterion_group, BatchSize, BenchmarkId, Criterion, SamplingMode, Throughput};
use gltf_pace::Interpolation;
type Emit = Interpolation;
use gltf_pace::gltf_io::Asset;
use gltf_pace::reparam::{reparam, Options};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Animated nodes in the asset.
const CHANNELS: usize = 4;
/// Input keys per channel for `--emit linear`.
const LINEAR_KEYS: [usize; 2] = [500, 2_000];
/// Input keys per channel for `--emit cubic`, fewer because its
/// `keys_off` measure costs O(keys in × keys out) Hermite distance searches.
const CUBIC_KEYS: [usize; 2] = [100, 400];
/// Generator seed.
const SEED: u64 = 1;
/// Runs behind each median of the printed table.
const TABLE_RUNS: usize = 3;

/// The emission modes with their generated assets (keys per channel, GLB bytes).
type Cases = Vec<(Emit, Vec<(usize, Vec<u8>)>)>;

fn options(emit: Interpolation) -> Options {
    let mut opts = Options::default();
    opts.emit = emit;
    opts
}

fn emit_name(emit: Interpolation) -> &'static str {
    match emit {
        Interpolation::CubicSpline => "cubic",
        _ => "linear",
    }
}

fn parse(bytes: &[u8]) -> Asset {
    Asset::from_slice(bytes, None, "bench.glb").expect("the generated asset parses")
}

/// Output translation keys of one run (all channels).
fn output_keys(bytes: &[u8], opts: &Options) -> u64 {
    let mut a = parse(bytes);
    let report = reparam(&mut a, opts).expect("the generated asset re-times");
    assert!(report
        .channels
        .iter()
        .all(|c| c.status == gltf_pace::reparam::Status::Retimed));
    report.channels.iter().map(|c| c.keys_out as u64).sum()
}

fn print_table(cases: &Cases) {
    println!("reparam on {CHANNELS} nodes (translation + rotation), default options, median of {TABLE_RUNS}:");
    println!("| emit | keys/channel in | output keys | ms per run | ns per output key |");
    println!("|---|---:|---:|---:|---:|");
    for (emit, assets) in cases {
        let (emit, opts) = (*emit, options(*emit));
        for (keys, bytes) in assets {
            let out = output_keys(bytes, &opts);
            let mut runs: Vec<f64> = (0..TABLE_RUNS)
                .map(|_| {
                    let mut a = parse(bytes);
                    let start = Instant::now();
                    black_box(reparam(&mut a, &opts).expect("re-times"));
                    start.elapsed().as_secs_f64()
                })
                .collect();
            runs.sort_by(f64::total_cmp);
            let median = runs[TABLE_RUNS / 2];
            println!(
                "| {} | {keys} | {out} | {:.1} | {:.0} |",
                emit_name(emit),
                median * 1e3,
                median * 1e9 / out as f64
            );
        }
    }
    println!();
}

fn benches(c: &mut Criterion, cases: &Cases) {
    let mut group = c.benchmark_group("reparam");
    group.sampling_mode(SamplingMode::Flat);
    for (emit, assets) in cases {
        let (emit, opts) = (*emit, options(*emit));
        for (keys, bytes) in assets {
            group.throughput(Throughput::Elements(output_keys(bytes, &opts)));
            group.bench_with_input(
                BenchmarkId::new(emit_name(emit), keys),
                bytes,
                |b, bytes| {
                    b.iter_batched(
                        || parse(bytes),
                        |mut a| reparam(&mut a, &opts).expect("re-times"),
                        BatchSize::LargeInput,
                    )
                },
            );
        }
    }
    group.finish();
}

fn run_benches(c: &mut Criterion) {
    let assets = |keys: &[usize]| -> Vec<(usize, Vec<u8>)> {
        keys.iter()
            .map(|&k| (k, asset::bench_glb(CHANNELS, k, SEED)))
            .collect()
    };
    let cases: Cases = vec![
        (Interpolation::Linear, assets(&LINEAR_KEYS)),
        (Interpolation::CubicSpline, assets(&CUBIC_KEYS)),
    ];
    print_table(&cases);
    benches(c, &cases);
}

criterion_group! {
    name = pipeline;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = run_benches
}

fn main() {
    pipeline();
    Criterion::default().configure_from_args().final_summary();
}
