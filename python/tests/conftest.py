"""Shared helpers of the package's tests: the command-line tool they compare
against, generated assets, the real corpus (read from ../shared beside the
clone, never copied) and a LocalCluster on loopback.

scripts/test.sh builds the tool and the generators and names their folder
in GLTF_PACE_TARGET; run alone, the tests build them with cargo.
"""

import json
import os
import subprocess
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"
CORPUS = ROOT.parent / "shared" / "corpus" / "real-assets"
IN_CI = os.environ.get("CI") == "true"


def _built(kind: str, name: str) -> Path:
    """A binary of the root crate, as `cargo test` builds it (the test
    profile): from GLTF_PACE_TARGET when set, else built now."""
    if "GLTF_PACE_TARGET" in os.environ:
        folder = Path(os.environ["GLTF_PACE_TARGET"])
    else:
        subprocess.run(
            ["cargo", "build", "--quiet", "--profile", "test", f"--{kind}", name],
            cwd=ROOT,
            check=True,
        )
        folder = ROOT / "target" / "debug"
    path = folder / "examples" / name if kind == "example" else folder / name
    assert path.exists(), f"{path} is not built"
    return path


@pytest.fixture(scope="session")
def cli() -> Path:
    """The gltf-pace command-line tool."""
    return _built("bin", "gltf-pace")


def example(name: str) -> Path:
    """An example generator of the root crate."""
    return _built("example", name)


def run_cli(cli: Path, *args: object, ok: Optional[bool] = True) -> subprocess.CompletedProcess:
    """Runs the tool; with `ok`, asserts exit status 0."""
    p = subprocess.run([str(cli), *map(str, args)], capture_output=True)
    if ok:
        assert p.returncode == 0, p.stderr.decode()
    return p


def flags(options: Dict[str, object]) -> List[str]:
    """Keyword options as command-line flags."""
    out: List[str] = []
    for name, value in options.items():
        flag = "--" + name.replace("_", "-")
        if value is True:
            out.append(flag)
        elif isinstance(value, (list, tuple)):
            out += [f"{flag}={v}" for v in value]
        elif value is not None and value is not False:
            out.append(f"{flag}={value}")
    return out


def generate(folder: Path, count: int, seed: int) -> List[Path]:
    """`count` random animated assets (examples/gen_random_assets.rs)."""
    subprocess.run([str(example("gen_random_assets")), str(folder), str(count), str(seed)], check=True)
    return sorted(folder.glob("*.gltf"))


@pytest.fixture(scope="session")
def generated(tmp_path_factory: pytest.TempPathFactory) -> List[Path]:
    """50 generated assets."""
    return generate(tmp_path_factory.mktemp("generated"), 50, 29)


def corpus_files() -> List[Path]:
    """Every asset of the real corpus, or a named skip where it is absent
    (a failure under CI=true)."""
    if not CORPUS.is_dir():
        if IN_CI:
            pytest.fail(f"{CORPUS} is missing under CI")
        pytest.skip(f"skipped: {CORPUS} not found")
    files = sorted(p for p in CORPUS.rglob("*") if p.suffix.lower() in (".gltf", ".glb"))
    assert len(files) >= 10, files
    return files


def fixture_files() -> List[Path]:
    return sorted(p for p in FIXTURES.iterdir() if p.suffix in (".gltf", ".glb"))


def read_tree(folder: Path) -> Dict[str, bytes]:
    """Every file under `folder` by its relative path."""
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def report_entries(path: Path) -> List[dict]:
    return json.loads(path.read_text())["files"]


def local_cluster(workers: int):  # type: ignore[no-untyped-def]
    """A LocalCluster of `workers` processes, one thread each, on loopback,
    and its client (as the module starts one)."""
    from gltf_pace.distributed import _local_cluster

    return _local_cluster(workers)


def without(entry: dict, *keys: str) -> dict:
    return {k: v for k, v in entry.items() if k not in keys}


def same_names(paths: Sequence[Path]) -> List[str]:
    return [p.name for p in paths]
