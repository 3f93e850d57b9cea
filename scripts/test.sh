#!/usr/bin/env bash
# Builds formtune and runs the whole GoogleTest suite through ctest; ctest's
# python_pytest test runs the pytest suite of the Python module (tests/python).
# Extra arguments are passed to cmake's configure step; BUILD_DIR picks the tree.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
