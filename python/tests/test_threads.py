"""The GIL is released while a file is computed: another Python thread
calls `reparam` and returns, again and again, while one long call runs.

Measured as overlap, not as time: were the GIL held through the long call,
no other thread could run Python code between its first and last quarter,
so not one whole call of the other thread could lie there, however fast
or slow the machine."""

import subprocess
import threading
import time
from pathlib import Path
from typing import List, Tuple

import gltf_pace
from conftest import FIXTURES, example


def test_two_threads_run_reparam_at_once(tmp_path: Path) -> None:
    # one channel of 100,000 keys: one pool thread busy, the other free
    big = tmp_path / "big.glb"
    subprocess.run([str(example("gen_bench_asset")), str(big), "1", "100000"], check=True)
    small = FIXTURES / "camera_path.gltf"
    stop = threading.Event()
    calls: List[Tuple[float, float]] = []

    def short_calls() -> None:
        while not stop.is_set():
            t0 = time.perf_counter()
            gltf_pace.reparam(small)
            calls.append((t0, time.perf_counter()))

    other = threading.Thread(target=short_calls)
    other.start()
    try:
        a0 = time.perf_counter()
        long_call = gltf_pace.reparam(big)
        a1 = time.perf_counter()
    finally:
        stop.set()
        other.join()
    assert long_call.report["channels"][0]["status"] == "retimed"
    quarter = (a1 - a0) / 4
    inside = [c for c in calls if a0 + quarter <= c[0] and c[1] <= a1 - quarter]
    assert inside, f"no call of the other thread ran within the long call's middle half ({len(calls)} calls, {a1 - a0:.3f} s)"


def test_threads_give_the_same_bytes() -> None:
    files = [p for p in sorted(FIXTURES.iterdir()) if p.suffix in (".gltf", ".glb")]
    alone = [gltf_pace.reparam(f).to_bytes() for f in files]
    results: List[List[bytes]] = [[] for _ in range(4)]

    def run(slot: int) -> None:
        results[slot] = [gltf_pace.reparam(f).to_bytes() for f in files]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(r == alone for r in results)
