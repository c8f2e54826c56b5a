#!/usr/bin/env bash
# Runs every test: installs the oracles and peers the tests use (the
# Khronos glTF-Validator and three.js from the committed lock file;
# Debian's native gltfpack, Blender as a second player and Chromium for
# the plots page, when root),
# then the Rust test suite, the Python package's (scripts/test_python.sh)
# and the Blender add-on's (scripts/test_blender.sh).
# Tests whose oracle is missing skip with a message, except under CI=true,
# where they fail.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -f tests/js/package-lock.json ]; then
  npm ci --prefix tests/js --no-audit --no-fund --loglevel=error
fi
need=()
command -v gltfpack >/dev/null || need+=(gltfpack)
command -v blender >/dev/null || need+=(blender python3-numpy)
[ -x /usr/bin/chromium ] || need+=(chromium)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "installing Debian packages: ${need[*]}" >&2
    apt-get update -qq && apt-get install -y -qq "${need[@]}" >/dev/null
  else
    echo "not installed (tests that need them skip): ${need[*]}" >&2
  fi
fi
cargo test --locked --all-targets
cargo test --locked --doc
bash scripts/test_python.sh
bash scripts/test_blender.sh
