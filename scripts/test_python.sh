#!/usr/bin/env bash
# The Python package's tests (python/tests): a venv in target/python-venv,
# `pip install ./python` (maturin builds the compiled module) with pytest,
# numpy, dask[distributed] and mypy from PyPI, then pytest against the
# command-line tool and generators built in the test profile (as `cargo
# test` builds them). Without Python 3.9+ with venv, or without PyPI, it
# skips with a message, except under CI=true, where it fails.
#
#   bash scripts/test_python.sh [PYTEST ARGS...]
set -euo pipefail
cd "$(dirname "$0")/.."
skip() {
  if [ "${CI:-}" = true ]; then
    echo "python tests: $1 (required under CI=true)" >&2
    exit 1
  fi
  echo "skipped: python tests: $1" >&2
  exit 0
}
py=${PYTHON:-python3}
command -v "$py" >/dev/null || skip "$py not found"
"$py" -c 'import sys; sys.exit(sys.version_info < (3, 9))' || skip "$py is older than 3.9"
"$py" -c 'import venv, ensurepip' 2>/dev/null || skip "$py has no venv (Debian: apt-get install python3-venv)"
venv=target/python-venv
[ -x "$venv/bin/python" ] || "$py" -m venv "$venv"
"$venv/bin/python" -m pip install -q --disable-pip-version-check pytest numpy "dask[distributed]" mypy \
  || skip "cannot install pytest, numpy, dask[distributed] and mypy from PyPI"
"$venv/bin/python" -m pip install -q --disable-pip-version-check ./python
cargo build --locked --quiet --profile test --bin gltf-pace --example gen_random_assets --example gen_bench_asset
# from the root, so that `import gltf_pace` is the installed package
GLTF_PACE_TARGET=target/debug "$venv/bin/pytest" python/tests -q -p no:cacheprovider "$@"
