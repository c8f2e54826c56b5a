#!/usr/bin/env bash
# Writes dist/gltf_pace_blender.zip, the Blender add-on: the module
# gltf_pace_blender (blender/gltf_pace_blender) with the compiled gltf_pace
# package inside it, taken from the abi3 wheel that maturin builds
# (`pip wheel ./python`, in the venv scripts/test_python.sh uses, made here
# if missing). Preferences > Add-ons > Install takes the zip; it runs on the
# platform it was built on (the compiled module is native code). Needs
# Python 3.9+ with venv and a Rust toolchain (1.85+).
#
#   bash scripts/blender_addon.sh [WHEEL]
#
# WHEEL: a gltf_pace wheel built already (for this platform) to take the
# compiled package from instead of building one.
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python3}
venv=target/python-venv
[ -x "$venv/bin/python" ] || "$py" -m venv "$venv"
if [ $# -gt 0 ]; then
  wheel=$1
else
  wheels=target/wheels
  rm -rf "$wheels"
  "$venv/bin/python" -m pip wheel -q --disable-pip-version-check --no-deps ./python -w "$wheels"
  wheel=$(echo "$wheels"/gltf_pace-*.whl)
fi
mkdir -p dist
"$venv/bin/python" - "$wheel" <<'PY'
"""The add-on's sources and the wheel's gltf_pace package, as one zip
with fixed dates (the same inputs give the same bytes), written to a
temporary name and renamed into place."""
import os
import sys
import zipfile
from pathlib import Path

(wheel,) = sys.argv[1:]
out = Path("dist/gltf_pace_blender.zip")
tmp = out.with_suffix(".zip.tmp")


def add(z, name, data):
    info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
    info.external_attr = 0o644 << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    z.writestr(info, data)


with zipfile.ZipFile(tmp, "w") as z:
    for src in sorted(Path("blender/gltf_pace_blender").glob("*.py")):
        add(z, f"gltf_pace_blender/{src.name}", src.read_bytes())
    with zipfile.ZipFile(wheel) as w:
        names = sorted(n for n in w.namelist() if n.startswith("gltf_pace/") and "__pycache__" not in n)
        if not any(n.startswith("gltf_pace/_native") for n in names):
            sys.exit(f"{wheel}: no compiled gltf_pace/_native module in the wheel")
        for name in names:
            add(z, f"gltf_pace_blender/{name}", w.read(name))
os.replace(tmp, out)
print(f"{out}: the add-on with {Path(wheel).name}'s gltf_pace")
PY
