"""The typed stubs: they match the installed module (mypy's stubtest), a
use of the API type-checks under --strict, and a wrong use does not."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from conftest import IN_CI, ROOT


CONFIG = str(ROOT / "python" / "pyproject.toml")


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One mypy cache for the module's runs (numpy's stubs are read once)."""
    return tmp_path_factory.mktemp("mypy_cache")


def mypy(*args: str, cwd: Path, cache: Path) -> subprocess.CompletedProcess:
    try:
        import mypy  # noqa: F401
    except ImportError:
        if IN_CI:
            pytest.fail("mypy is missing under CI")
        pytest.skip("skipped: mypy not installed (pip install mypy)")
    env = dict(os.environ, MYPY_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd, env=env)


def test_stubs_match_the_module(tmp_path: Path, cache: Path) -> None:
    p = mypy("mypy.stubtest", "--mypy-config-file", CONFIG, "gltf_pace", cwd=tmp_path, cache=cache)
    assert p.returncode == 0, p.stdout + p.stderr


def test_the_package_type_checks(tmp_path: Path, cache: Path) -> None:
    p = mypy("mypy", "--config-file", CONFIG, str(ROOT / "python" / "gltf_pace"), cwd=tmp_path, cache=cache)
    assert p.returncode == 0, p.stdout + p.stderr


def test_a_use_type_checks_and_a_wrong_one_does_not(tmp_path: Path, cache: Path) -> None:
    good = tmp_path / "good.py"
    good.write_text(textwrap.dedent("""
        from pathlib import Path
        import numpy as np
        import gltf_pace

        r: gltf_pace.Result = gltf_pace.reparam(Path("a.glb"), ease="smoothstep", fps=60.0, node=["Camera", 2], joints=True)
        data: bytes = r.to_bytes()
        files: list[str] = r.save("b.gltf", external=True)
        line: str = r.summary
        keys = gltf_pace.inspect(data)["animations"]
        names = [n for n, _ in gltf_pace.eases()]
        t, v, report = gltf_pace.retime_track(np.arange(3.0), np.zeros((3, 3)), tolerance="1%")
        t2, v2, report2, moved = gltf_pace.retime_track(t, v, move_with=[(t, v)])
        try:
            gltf_pace.reparam(b"")
        except gltf_pace.InputError as e:
            where: str | None = e.place
        except gltf_pace.UsageError as e:
            assert isinstance(e, ValueError)
    """))
    p = mypy("mypy", "--strict", "--python-version", "3.11", str(good), cwd=tmp_path, cache=cache)
    assert p.returncode == 0, p.stdout + p.stderr
    bad = tmp_path / "bad.py"
    bad.write_text(textwrap.dedent("""
        import gltf_pace
        gltf_pace.reparam("a.glb", fps="fast")
        gltf_pace.reparam("a.glb", eas="smoothstep")
        gltf_pace.reparam(42)
        n: int = gltf_pace.reparam("a.glb").summary
    """))
    p = mypy("mypy", "--strict", "--python-version", "3.11", str(bad), cwd=tmp_path, cache=cache)
    assert p.returncode == 1
    assert p.stdout.count("error:") == 4, p.stdout
