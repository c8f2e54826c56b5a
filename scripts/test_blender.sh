#!/usr/bin/env bash
# The Blender add-on's test (tests/blender/addon.py): builds
# dist/gltf_pace_blender.zip (scripts/blender_addon.sh), then Blender,
# headless and with a throwaway user folder, installs and enables it and
# judges what the operator writes by playing it. Without Blender, or
# without what the build needs, it skips with a message, except under
# CI=true, where it fails.
#
#   bash scripts/test_blender.sh [SEED [COUNT]]
#
# SEED, COUNT: the random paths the test draws (default: seed 30, 6 paths).
set -euo pipefail
cd "$(dirname "$0")/.."
skip() {
  if [ "${CI:-}" = true ]; then
    echo "blender add-on test: $1 (required under CI=true)" >&2
    exit 1
  fi
  echo "skipped: blender add-on test: $1" >&2
  exit 0
}
command -v blender >/dev/null || skip "blender not found (Debian: apt-get install blender python3-numpy)"
py=${PYTHON:-python3}
command -v "$py" >/dev/null || skip "$py not found (the add-on's build needs it)"
"$py" -c 'import venv, ensurepip' 2>/dev/null || skip "$py has no venv (Debian: apt-get install python3-venv)"
bash scripts/blender_addon.sh || skip "cannot build dist/gltf_pace_blender.zip (maturin from PyPI, Rust)"
user=$(mktemp -d)
trap 'rm -rf "$user"' EXIT
start=$(date +%s)
BLENDER_USER_SCRIPTS="$user/scripts" BLENDER_USER_CONFIG="$user/config" \
  blender -b --factory-startup --python-exit-code 1 \
  --python tests/blender/addon.py -- "$PWD/dist/gltf_pace_blender.zip" "$@"
echo "blender add-on test: $(($(date +%s) - start)) s" >&2
