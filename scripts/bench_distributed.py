#!/usr/bin/env python3
"""Throughput of the Dask batch (gltf_pace.distributed) at 1 and 2 worker
processes, one thread each, on a LocalCluster on loopback: files per
second over benchmark GLBs large enough that the tasks dominate (by
default 16 files of 8 channels x 20,000 keys, about 0.4 s a task on one
core). Each figure is the median of --runs runs into fresh folders, the
cluster started beforehand; every run's outputs are checked to be the
same bytes.

    target/python-venv/bin/python scripts/bench_distributed.py [--files N] [--channels C] [--keys K] [--runs R]

(the venv scripts/test_python.sh makes; the generator is the test-profile
build of examples/gen_bench_asset, made with cargo if missing).
"""

import argparse
import hashlib
import os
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
            f"{os.cpu_count()} cores, median of {args.runs} runs"
        )
        print("| workers | wall s | files/s | vs 1 worker |")
        print("|---:|---:|---:|---:|")
        base = None
        sums = set()
        for n in [int(w) for w in args.workers.split(",")]:
            cluster, client = _local_cluster(n)
            try:
                client.run(lambda: __import__("gltf_pace"))
                times = []
                for r in range(args.runs):
                    out = Path(tmp) / f"out-{n}-{r}"
                    t0 = time.perf_counter()
                    summary = reparam_many([inputs], out, client=client)
                    times.append(time.perf_counter() - t0)
                    assert summary["exit_status"] == 0, summary["errors"]
                    sums.add(digest(out))
            finally:
                client.close()
                cluster.close()
            wall = statistics.median(times)
            base = base or wall
            print(f"| {n} | {wall:.2f} | {args.files / wall:.2f} | {base / wall:.2f}x |")
        assert len(sums) == 1, "the outputs differ between runs"


if __name__ == "__main__":
    main()
