#!/usr/bin/env python3
"""Throughput of the Dask batch (gltf_pace.distributed) at 1 and 2 worker
processes, one thread each, on a LocalCluster on loopback: files per
second over benchmark GLBs large enough that the tasks dominate (by
default 16 files of 8 channels x 20,000 keys, about 0.8 s a task on one
core). The clusters are started beforehand and take turns, run by run,
into fresh folders; each figure is the median (and the best) of --runs
runs; every run's outputs are checked to be the same bytes.

    target/python-venv/bin/python scripts/bench_distributed.py [--files N] [--channels C] [--keys K] [--runs R]

(the venv scripts/test_python.sh makes; the generator is the test-profile
build of examples/gen_bench_asset, made with cargo if missing).
"""

import argparse
import hashlib
import os
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from gltf_pace.distributed import _local_cluster, reparam_many

ROOT = Path(__file__).resolve().parents[1]


def generator() -> Path:
    path = ROOT / "target" / "debug" / "examples" / "gen_bench_asset"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--quiet", "--profile", "test", "--example", "gen_bench_asset"],
            cwd=ROOT,
            check=True,
        )
    return path


def digest(folder: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            h.update(str(p.relative_to(folder)).encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--files", type=int, default=16)
    ap.add_argument("--channels", type=int, default=8)
    ap.add_argument("--keys", type=int, default=20000)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", default="1,2")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="gltf-pace-bench-") as tmp:
        inputs = Path(tmp) / "in"
        inputs.mkdir()
        gen = generator()
        for i in range(args.files):
            out = inputs / f"b{i:03}.glb"
            subprocess.run([str(gen), str(out), str(args.channels), str(args.keys), str(i + 1)], check=True)
        size = sum(p.stat().st_size for p in inputs.iterdir()) / 1e6
        print(
            f"{args.files} files of {args.channels} channels x {args.keys} keys ({size:.1f} MB), "
            f"{os.cpu_count()} cores, {args.runs} runs each, taking turns"
        )
        counts = [int(w) for w in args.workers.split(",")]
        clusters = {n: _local_cluster(n) for n in counts}
        times: dict = {n: [] for n in counts}
        sums = set()
        try:
            for _, client in clusters.values():
                client.run(lambda: __import__("gltf_pace"))
            # the worker counts take turns, so that load from outside falls
            # on each alike
            for r in range(args.runs):
                for n in counts:
                    out = Path(tmp) / f"out-{n}-{r}"
                    t0 = time.perf_counter()
                    summary = reparam_many([inputs], out, client=clusters[n][1])
                    times[n].append(time.perf_counter() - t0)
                    assert summary["exit_status"] == 0, summary["errors"]
                    sums.add(digest(out))
                    shutil.rmtree(out)
        finally:
            for cluster, client in clusters.values():
                client.close()
                cluster.close()
        assert len(sums) == 1, "the outputs differ between runs"
        print("| workers | wall s, median | best | files/s (median) | vs 1 worker (median) | (best) |")
        print("|---:|---:|---:|---:|---:|---:|")
        base = statistics.median(times[counts[0]])
        best = min(times[counts[0]])
        for n in counts:
            med, low = statistics.median(times[n]), min(times[n])
            print(
                f"| {n} | {med:.2f} | {low:.2f} | {args.files / med:.2f} | {base / med:.2f}x | {best / low:.2f}x |"
            )


if __name__ == "__main__":
    main()
