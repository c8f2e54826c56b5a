//! Stage benchmark: the cost of each step `reparam` takes on one channel,
//! in ns per input key, so that a stage that is not linear or not cheap
//! shows on its own.
//!
//! The channel is node 0 of the `examples/gen_bench_asset` generator
//! (seed 1; LINEAR translation and LINEAR rotation on one clock) at
//! [`KEYS`] keys, re-timed with the default options. The stages, in the
//! order `reparam` runs them: `fit` (centripetal Catmull–Rom),
//! `arclen` ([`ArcLengthMap::new`], adaptive Gauss 1e-9), `inverse`
//! (one [`ArcLengthMap::time_at`] per output key at increasing distances,
//! as emission asks), `warp` ([`TimeWarp::new`]), `emit_linear` and
//! `emit_cubic`, `speed_stats` (input and LINEAR output),
//! `speed_stats_cubic` (CUBICSPLINE output), `keys_off` (LINEAR and
//! CUBICSPLINE output), `ease_err` and `siblings` (the rotation warped).
//!
//! Before the criterion runs it prints the ns per input key of each stage
//! (the fastest of [`TABLE_RUNS`] runs: on a shared machine the fastest run
//! is the one least disturbed by other work) at two key counts 4× apart,
//! so that the ratio shows whether a stage scales linearly.
//!
//! Run: `cargo bench --bench stages` (criterion part: append a stage name
//! to filter, e.g. `cargo bench --bench stages -- arclen`).

// its own checks are tests of the example, not benchmarks
#[allow(dead_code, unused_imports)]
#[path = "../tests/common/bench_asset.rs"]
mod asset;

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use glam::DVec3;
use gltf_pace::arclen::{ArcLengthMap, ArcLengthOptions};
use gltf_pace::curve::{CubicPath, Keys, SplineKind};
use gltf_pace::ease::{Ease, EaseSpec};
use gltf_pace::emit::{emit, Timing};
use gltf_pace::metrics::{ease_err, keys_off, speed_stats};
use gltf_pace::retime::{Holds, TimeWarp};
use gltf_pace::siblings::warp_sibling;
use gltf_pace::track::{Interpolation, Track};
use gltf_pace::TargetPath;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Input keys per channel of the criterion runs; the table adds `KEYS / 4`.
const KEYS: usize = 8_000;
/// Runs behind each figure of the printed table (the fastest is shown).
const TABLE_RUNS: usize = 15;

/// One channel's inputs and the intermediate results the later stages need.
struct Case {
    keys: usize,
    translation: Track,
    rotation: Track,
    points: Vec<DVec3>,
    path: CubicPath,
    map: ArcLengthMap,
    ease: Ease,
    linear: Track,
    cubic: Track,
    /// Output distances (scene units) of the linear output's keys.
    distances: Vec<f64>,
}

fn case(keys: usize) -> Case {
    let k = asset::node_keys(1, 0, keys);
    let times: Vec<f64> = k.times.iter().map(|&t| t as f64).collect();
    let track = |width: usize, values: Vec<f64>| Track {
        times: times.clone(),
        width,
        interpolation: Interpolation::Linear,
        values,
    };
    let translation = track(
        3,
        k.translations.iter().flatten().map(|&v| v as f64).collect(),
    );
    let rotation = track(4, k.rotations.iter().flatten().map(|&v| v as f64).collect());
    let points = translation.points().expect("width 3");
    let path = fit_path(&translation.times, &points);
    let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
    let ease = EaseSpec::parse("constant")
        .expect("constant parses")
        .build(None, false)
        .expect("constant builds");
    let warp = TimeWarp::new(path.clone(), map.clone(), ease.clone(), Holds::Keep)
        .expect("the path moves");
    let linear = emit(&path, &warp, Timing::default(), Interpolation::Linear);
    let cubic = emit(&path, &warp, Timing::default(), Interpolation::CubicSpline);
    let distances = linear.times.iter().map(|&t| warp.distance(t)).collect();
    Case {
        keys,
        translation,
        rotation,
        points,
        path,
        map,
        ease,
        linear,
        cubic,
        distances,
    }
}

fn fit_path(times: &[f64], points: &[DVec3]) -> CubicPath {
    let kind = SplineKind::Centripetal;
    let keys = Keys {
        times,
        points,
        tangents: None,
    };
    CubicPath::fit(&keys, &kind).expect("the generated keys fit")
}

/// The stages by name; each runs once on `c` and returns something to keep.
const STAGES: [&str; 12] = [
    "fit",
    "arclen",
    "inverse",
    "warp",
    "emit_linear",
    "emit_cubic",
    "speed_stats",
    "speed_stats_cubic",
    "keys_off_linear",
    "keys_off_cubic",
    "ease_err",
    "siblings",
];

/// Runs `stage` once on `c`; `warp` is the case's own warp, built once
/// (the `warp` stage builds a fresh one).
fn run(stage: &str, c: &Case, warp: &TimeWarp) -> f64 {
    match stage {
        "fit" => fit_path(&c.translation.times, &c.points).segments().len() as f64,
        "arclen" => ArcLengthMap::new(&c.path, &ArcLengthOptions::default()).total(),
        "inverse" => c.distances.iter().map(|&s| c.map.time_at(s)).sum(),
        "warp" => TimeWarp::new(c.path.clone(), c.map.clone(), c.ease.clone(), Holds::Keep)
            .expect("moves")
            .length(),
        "emit_linear" => emit(&c.path, warp, Timing::default(), Interpolation::Linear).times[1],
        "emit_cubic" => emit(&c.path, warp, Timing::default(), Interpolation::CubicSpline).times[1],
        "speed_stats" => {
            speed_stats(&c.translation).map_or(0.0, |s| s.speed_dev)
                + speed_stats(&c.linear).map_or(0.0, |s| s.speed_dev)
        }
        "speed_stats_cubic" => speed_stats(&c.cubic).map_or(0.0, |s| s.speed_dev),
        "keys_off_linear" => keys_off(&c.linear, &c.points).unwrap_or(0.0),
        "keys_off_cubic" => keys_off(&c.cubic, &c.points).unwrap_or(0.0),
        "ease_err" => ease_err(&c.linear, |t| c.ease.distance(t)).unwrap_or(0.0),
        "siblings" => {
            warp_sibling(
                &c.rotation,
                Some(TargetPath::Rotation),
                warp,
                &c.linear.times,
            )
            .times[1]
        }
        _ => unreachable!("a stage of STAGES"),
    }
}

fn warp_of(c: &Case) -> TimeWarp {
    TimeWarp::new(c.path.clone(), c.map.clone(), c.ease.clone(), Holds::Keep)
        .expect("the path moves")
}

fn fastest_ns_per_key(stage: &str, c: &Case) -> f64 {
    let warp = warp_of(c);
    let runs: Vec<f64> = (0..TABLE_RUNS)
        .map(|_| {
            let start = Instant::now();
            black_box(run(stage, black_box(c), &warp));
            start.elapsed().as_secs_f64()
        })
        .collect();
    runs.iter().copied().fold(f64::INFINITY, f64::min) * 1e9 / c.keys as f64
}

fn print_table(small: &Case, large: &Case) {
    println!(
        "reparam stages on one channel, default options, fastest of {TABLE_RUNS}, ns per input key:"
    );
    println!(
        "| stage | {} keys | {} keys | ratio (1 = linear) |",
        small.keys, large.keys
    );
    println!("|---|---:|---:|---:|");
    for stage in STAGES {
        let (a, b) = (
            fastest_ns_per_key(stage, small),
            fastest_ns_per_key(stage, large),
        );
        println!("| {stage} | {a:.0} | {b:.0} | {:.2} |", b / a);
    }
    println!();
}

fn benches(c: &mut Criterion) {
    // `cargo test --all-targets` runs this once per stage without `--bench`:
    // a small case and no table keep that quick
    let benchmarking = std::env::args().any(|a| a == "--bench");
    let keys = if benchmarking { KEYS } else { KEYS / 16 };
    let large = case(keys);
    if benchmarking {
        print_table(&case(KEYS / 4), &large);
    }
    let warp = warp_of(&large);
    let mut group = c.benchmark_group("stage");
    group.throughput(Throughput::Elements(keys as u64));
    for stage in STAGES {
        group.bench_with_input(BenchmarkId::new(stage, keys), &large, |b, case| {
            b.iter(|| run(stage, black_box(case), &warp))
        });
    }
    group.finish();
}

criterion_group! {
    name = stages;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    targets = benches
}

fn main() {
    stages();
    Criterion::default().configure_from_args().final_summary();
}
