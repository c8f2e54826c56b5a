"""The package as installed: an abi3 module with its stubs and py.typed,
built from the library's own dependency versions."""

import re
from pathlib import Path
from typing import Dict

import gltf_pace
from conftest import ROOT


def locked(path: Path) -> Dict[str, str]:
    text = path.read_text()
    return dict(re.findall(r'\[\[package\]\]\nname = "([^"]+)"\nversion = "([^"]+)"', text))


def test_the_lock_files_agree() -> None:
    # the same versions as the command line, so the same bytes come out
    root, ours = locked(ROOT / "Cargo.lock"), locked(ROOT / "python" / "Cargo.lock")
    shared = sorted(set(root) & set(ours))
    assert len(shared) > 40
    assert {k: ours[k] for k in shared} == {k: root[k] for k in shared}


def test_installed_as_an_abi3_module_with_stubs() -> None:
    folder = Path(gltf_pace.__file__).parent
    native = Path(gltf_pace._native.__file__)
    assert ".abi3." in native.name, native
    for name in ("py.typed", "__init__.pyi", "_native.pyi"):
        assert (folder / name).is_file(), name
    assert gltf_pace.Result.__module__ == "gltf_pace"
    assert gltf_pace.__version__ == "0.1.0"


def test_bundled_under_another_name_raises_its_own_errors(tmp_path: Path) -> None:
    # as the Blender add-on bundles it: gltf_pace_blender.gltf_pace
    import shutil
    import subprocess
    import sys

    shutil.copytree(Path(gltf_pace.__file__).parent, tmp_path / "bundle" / "gltf_pace")
    (tmp_path / "bundle" / "__init__.py").write_text("")
    code = (
        "import sys\n"
        "import bundle.gltf_pace as g\n"
        "try:\n"
        "    g.retime_track([0.0, 1.0], [[0, 0, 0], [1, 0, 0]], ease='smoothstp')\n"
        "except g.UsageError as e:\n"
        "    print(type(e).__module__, e)\n"
        "print('gltf_pace' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert out.stdout.splitlines() == [
        "bundle.gltf_pace._errors --ease smoothstp: unknown ease; did you mean smoothstep?"
        " (gltf-pace eases lists them)",
        "False",
    ], out.stdout + out.stderr
