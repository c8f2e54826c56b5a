"""docs/python.md's pipeline, run: Blender exports a keyed shot headless,
gltf_pace re-times it, and the Khronos glTF-Validator finds no error in
the result. Named skips where Blender or the validator (npm ci --prefix
tests/js) is missing, failures under CI=true."""

import json
import shutil
import subprocess
from pathlib import Path

import pytest

import gltf_pace
from conftest import IN_CI, ROOT

EXPORT = Path(__file__).parent / "data" / "export_shot.py"


def need(ok: bool, what: str) -> None:
    if not ok:
        if IN_CI:
            pytest.fail(f"{what} is missing under CI")
        pytest.skip(f"skipped: {what} not found")


def test_blender_export_then_gltf_pace_then_the_validator(tmp_path: Path) -> None:
    need(shutil.which("blender") is not None, "blender")
    need(shutil.which("node") is not None and (ROOT / "tests" / "js" / "node_modules" / "gltf-validator").is_dir(),
         "node with tests/js/node_modules (npm ci --prefix tests/js)")
    shot = tmp_path / "shot.glb"
    subprocess.run(["blender", "-b", "--factory-startup", "--python", str(EXPORT), "--", str(shot)],
                   check=True, capture_output=True)
    result = gltf_pace.reparam(shot, ease="ease-in-out")
    dolly = [c for c in result.report["channels"] if c["node_name"] == "Dolly"][0]
    assert dolly["status"] == "retimed" and dolly["ease_err"] <= 1e-3 < dolly["ease_err_before"]
    paced = tmp_path / "shot-paced.glb"
    result.save(paced)
    out = subprocess.run(["node", str(ROOT / "tests" / "js" / "validate.mjs"), str(shot), str(paced)],
                         check=True, capture_output=True, text=True).stdout
    before, after = (json.loads(line) for line in out.splitlines())
    assert after["numErrors"] == 0 == before["numErrors"], after["messages"]
