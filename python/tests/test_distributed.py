"""`gltf_pace.distributed` on a real LocalCluster (worker processes on
loopback): the outputs of `gltf-pace reparam SRC --out-dir DIR` byte for
byte, a broken file reported while the others go on, a worker killed
mid-run losing no file, the command line's exit status and messages."""

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Dict, Iterator, List, Tuple

import pytest

import gltf_pace
from gltf_pace.distributed import reparam_many
from conftest import FIXTURES, flags, generate, local_cluster, read_tree, report_entries, run_cli


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    cluster, client = local_cluster(2)
    yield client
    client.close()
    cluster.close()


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory, cli: Path) -> Tuple[Path, Path, Path]:
    """200 generated files in two subfolders and one broken file, and what
    the tool writes from them: (inputs, its outputs, its report)."""
    root = tmp_path_factory.mktemp("batch")
    inputs = root / "in"
    generate(inputs / "one", 120, 1)
    generate(inputs / "two" / "deeper", 80, 2)
    (inputs / "broken.gltf").write_text('{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 8}]')
    report = root / "tool.json"
    p = run_cli(cli, "reparam", inputs, "--out-dir", root / "tool", "--report", report, "-q", ok=None)
    assert p.returncode == 1, p.stderr.decode()
    return inputs, root / "tool", report


def relative_entries(entries: List[Dict[str, Any]], out: Path) -> List[Dict[str, Any]]:
    """Report entries with the output folder left out of their paths."""
    return [
        dict(e, output=e["output"] and os.path.relpath(e["output"], out)) for e in entries
    ]


def small_set(folder: Path) -> Path:
    """The fixtures in a folder tree: a .gltf with its .bin, self-contained
    ones and a GLB."""
    shutil.copytree(FIXTURES, folder / "set" / "fixtures")
    shutil.copy(FIXTURES / "cubic_path.glb", folder / "set" / "top.glb")
    return folder / "set"


def test_local_cluster_writes_the_tools_outputs(client: Any, batch: Tuple[Path, Path, Path], tmp_path: Path) -> None:
    inputs, tool_out, tool_report = batch
    out = tmp_path / "out"
    summary = reparam_many([inputs], out, client=client)
    tree = read_tree(out)
    assert len(tree) == 200
    assert tree == read_tree(tool_out)
    assert summary["exit_status"] == 1 and summary["failed"] == 1
    broken = [e for e in summary["files"] if e["status"] == "error"]
    assert [Path(e["input"]).name for e in broken] == ["broken.gltf"]
    assert broken[0]["error"].startswith(f"{inputs / 'broken.gltf'}: JSON:")
    assert summary["errors"] == [f"error: {broken[0]['error']}"]
    assert relative_entries(summary["files"], out) == relative_entries(report_entries(tool_report), tool_out)


def scheduler_reruns(dask_scheduler: Any) -> int:
    """Keys of this package's tasks the scheduler sent to a worker twice."""
    runs: Dict[str, int] = {}
    for t in dask_scheduler.transition_log:
        if str(t[0]).startswith("gltf-pace-") and t[2] == "processing":
            runs[str(t[0])] = runs.get(str(t[0]), 0) + 1
    return sum(1 for n in runs.values() if n > 1)


def test_a_worker_killed_mid_run_loses_no_file(batch: Tuple[Path, Path, Path], tmp_path: Path) -> None:
    inputs, tool_out, _ = batch
    cluster, client = local_cluster(2)
    try:
        pids = client.run(os.getpid)
        victim = sorted(pids.values())[0]
        out = tmp_path / "out"
        done: Dict[str, Any] = {}
        runner = threading.Thread(target=lambda: done.update(reparam_many([inputs], out, client=client)))
        runner.start()
        def written() -> int:
            # the outputs in place (not those in a staging folder)
            folders = (out / "one", out / "two" / "deeper")
            return sum(len(list(f.glob("a*.gltf"))) for f in folders if f.is_dir())

        deadline = time.monotonic() + 120
        while written() < 40 and time.monotonic() < deadline:
            time.sleep(0.005)
        os.kill(victim, signal.SIGKILL)
        at_kill = written()
        runner.join(timeout=300)
        assert not runner.is_alive()
        assert 40 <= at_kill < 200, f"killed with {at_kill} of 200 files written"
        assert client.run_on_scheduler(scheduler_reruns) >= 1, "no task ran again"
        assert victim not in client.run(os.getpid).values()
    finally:
        client.close()
        cluster.close()
    assert done["exit_status"] == 1 and done["failed"] == 1
    assert read_tree(out) == read_tree(tool_out)
    assert not [p for p in out.rglob(".gltf-pace-*")]


def test_the_module_command_line(cli: Path, tmp_path: Path) -> None:
    src = small_set(tmp_path)
    options = {"ease": "smoothstep", "fps": 60, "node": "0"}
    run_cli(cli, "reparam", src, "--out-dir", tmp_path / "tool", "--report", tmp_path / "tool.json", *flags(options))
    p = subprocess.run(
        [sys.executable, "-m", "gltf_pace.distributed", str(src), "--out-dir", str(tmp_path / "out"),
         "--workers", "2", "--report", str(tmp_path / "out.json"), "-v", *flags(options)],
        capture_output=True,
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr.decode()
    assert read_tree(tmp_path / "out") == read_tree(tmp_path / "tool")
    ours = json.loads((tmp_path / "out.json").read_text())
    assert ours["schema"] == 1 and ours["failed"] == 0
    assert relative_entries(ours["files"], tmp_path / "out") == relative_entries(
        report_entries(tmp_path / "tool.json"), tmp_path / "tool"
    )
    lines = [line for line in p.stdout.decode().splitlines() if " -> " in line]
    assert len(lines) == len(ours["files"]) == 5


def test_fsspec_urls(client: Any, cli: Path, tmp_path: Path) -> None:
    pytest.importorskip("fsspec")
    src = small_set(tmp_path)
    run_cli(cli, "reparam", src, "--out-dir", tmp_path / "tool", "--external")
    summary = reparam_many([f"file://{src}"], f"file://{tmp_path / 'out'}", client=client, external=True)
    assert summary["exit_status"] == 0, summary["errors"]
    assert read_tree(tmp_path / "out") == read_tree(tmp_path / "tool")
    assert all(e["input"].startswith("file://") for e in summary["files"])


def test_a_second_run_into_the_same_folder(client: Any, cli: Path, tmp_path: Path) -> None:
    src = small_set(tmp_path)
    bins = []
    for options in ({}, {"ease": "ease-in-out"}, {"ease": "ease-in-out"}):
        run_cli(cli, "reparam", src, "--out-dir", tmp_path / "tool", *flags(options))
        summary = reparam_many([src], tmp_path / "out", client=client, **options)
        assert summary["exit_status"] == 0
        assert read_tree(tmp_path / "out") == read_tree(tmp_path / "tool")
        bins.append(sorted(p.name for p in (tmp_path / "out" / "fixtures").glob("*.bin")))
    # the second run's .bin took a new name, as the tool's does
    assert bins[:2] == [["camera_path.bin"], ["camera_path.1.bin"]]


def test_usage_errors_are_the_tools(client: Any, cli: Path, batch: Tuple[Path, Path, Path], tmp_path: Path) -> None:
    src = small_set(tmp_path)
    with pytest.raises(gltf_pace.UsageError) as e:
        reparam_many([src], tmp_path / "out", client=client, ease="ease-in-ot")
    p = run_cli(cli, "reparam", src, "--out-dir", tmp_path / "tool", "--ease=ease-in-ot", ok=None)
    assert (p.returncode, f"error: {e.value}") == (2, p.stderr.decode().strip())
    # a node that no file has, and one that only some have
    for node, status in (("Nowhere", 2), ("Camera", 0)):
        p = run_cli(cli, "reparam", src, "--out-dir", tmp_path / "tool", "--node", node, "-q", ok=None)
        summary = reparam_many([src], tmp_path / "out", client=client, node=node)
        assert summary["exit_status"] == p.returncode == status
        assert summary["errors"] == p.stderr.decode().strip().splitlines()
    q = subprocess.run(
        [sys.executable, "-m", "gltf_pace.distributed", str(src), "--out-dir", str(tmp_path / "o"), "--ease", "ease-in-ot"],
        capture_output=True,
    )
    assert q.returncode == 2 and q.stderr.decode().strip() == f"error: {e.value}"
    assert not (tmp_path / "o").exists()
    h = subprocess.run([sys.executable, "-m", "gltf_pace.distributed", "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "--ease EASE" in h.stdout and "--tolerance D|P%" in h.stdout
