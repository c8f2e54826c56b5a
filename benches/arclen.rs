//! Arc-length benchmark: ns per segment length and per inverse query for
//! every method at requested accuracies 1e-4, 1e-6, 1e-9, on a 16-segment
//! C¹ Hermite path through random keys (fixed seed).
//!
//! Before the criterion runs it prints the table of docs/arc-length.md: method ×
//! requested accuracy → measured relative error against the independent
//! tanh-sinh reference, reported bound, integrand evaluations per segment,
//! table entries per segment, and the median wall time of building the
//! map per segment and of one inverse query.
//!
//! Run: `cargo bench --bench arclen`

// its own checks are tests, not benchmarks
#[allow(dead_code, unused_imports)]
#[path = "../tests/arclen/reference.rs"]
mod reference;

use criterion::{black_box, criterion_group, BenchmarkId, Criterion, Throughput};
use glam::DVec3;
use gltf_pace::arclen::{Accuracy, ArcLengthMap, ArcLengthOptions, Method};
use gltf_pace::curve::{CubicPath, CubicSegment};
use reference::Rng;
use std::time::{Duration, Instant};

const SEGMENTS: usize = 16;
const QUERIES: usize = 256;
const ACCURACIES: [f64; 3] = [1e-4, 1e-6, 1e-9];

fn bench_path() -> CubicPath {
    let mut rng = Rng(2024);
    let pts: Vec<DVec3> = (0..=SEGMENTS).map(|_| rng.vec(10.0)).collect();
    let tans: Vec<DVec3> = (0..=SEGMENTS).map(|_| rng.vec(15.0)).collect();
    let knots: Vec<f64> = (0..=SEGMENTS).map(|i| i as f64 / 30.0 * 8.0).collect();
    let segs = (0..SEGMENTS)
        .map(|i| {
            let h = knots[i + 1] - knots[i];
            CubicSegment::hermite(pts[i], tans[i] * h, pts[i + 1], tans[i + 1] * h)
        })
        .collect();
    CubicPath::new(knots, segs).expect("valid bench path")
}

fn options(method: Method, acc: f64) -> ArcLengthOptions {
    ArcLengthOptions::default()
        .with_method(method)
        .with_accuracy(Accuracy::new(acc).expect("valid accuracy"))
}

fn median_ns(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut times: Vec<f64> = (0..9)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..reps {
                f();
            }
            start.elapsed().as_nanos() as f64 / reps as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[4]
}

fn print_table(path: &CubicPath) {
    let want = reference::compensated_sum(
        path.segments()
            .iter()
            .map(|s| reference::reference_length(s, 0.0, 1.0))
            .collect::<Vec<_>>(),
    );
    println!("reference length {want:.15} scene units, {SEGMENTS} segments");
    println!("| method | requested | measured rel. error | reported bound (rel.) | evaluations / segment | entries / segment | ns / segment | ns / inverse |");
    println!("|---|---|---|---|---|---|---|---|");
    for method in Method::ALL {
        for acc in ACCURACIES {
            let o = options(method, acc);
            let map = ArcLengthMap::new(path, &o);
            let err = (map.total() - want).abs() / want;
            let bound = map.error_bound() / want;
            let reps = (200_000 / map.evaluations().max(1)).clamp(1, 200);
            let build = median_ns(
                || drop(black_box(ArcLengthMap::new(black_box(path), &o))),
                reps,
            ) / SEGMENTS as f64;
            let ss: Vec<f64> = (0..QUERIES)
                .map(|k| map.total() * (k as f64 + 0.5) / QUERIES as f64)
                .collect();
            let inv = median_ns(
                || {
                    for &s in &ss {
                        black_box(map.time_at(black_box(s)));
                    }
                },
                20,
            ) / QUERIES as f64;
            println!(
                "| {method} | {acc:.0e} | {err:.1e} | {bound:.1e} | {} | {} | {build:.0} | {inv:.0} |",
                map.evaluations() / SEGMENTS,
                (map.table_len() - SEGMENTS) / SEGMENTS,
            );
        }
    }
}

fn benches(c: &mut Criterion) {
    let path = bench_path();
    let mut g = c.benchmark_group("segment_length");
    g.throughput(Throughput::Elements(SEGMENTS as u64));
    for method in Method::ALL {
        for acc in ACCURACIES {
            let o = options(method, acc);
            g.bench_with_input(BenchmarkId::new(method.name(), acc), &o, |b, o| {
                b.iter(|| ArcLengthMap::new(black_box(&path), o))
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("inverse_query");
    g.throughput(Throughput::Elements(QUERIES as u64));
    for method in Method::ALL {
        for acc in ACCURACIES {
            let map = ArcLengthMap::new(&path, &options(method, acc));
            let ss: Vec<f64> = (0..QUERIES)
                .map(|k| map.total() * (k as f64 + 0.5) / QUERIES as f64)
                .collect();
            g.bench_with_input(BenchmarkId::new(method.name(), acc), &ss, |b, ss| {
                b.iter(|| ss.iter().map(|&s| map.time_at(black_box(s))).sum::<f64>())
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = arclen;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    targets = benches
}

fn main() {
    print_table(&bench_path());
    arclen();
    Criterion::default().configure_from_args().final_summary();
}
