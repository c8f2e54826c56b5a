#!/usr/bin/env bash
# Runs every test: installs the JavaScript oracles (Khronos glTF-Validator,
# three.js) from the committed lock file, then the Rust test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -f tests/js/package-lock.json ]; then
  npm ci --prefix tests/js --no-audit --no-fund --loglevel=error
fi
cargo test --all-targets
cargo test --doc
