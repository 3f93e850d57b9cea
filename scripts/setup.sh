#!/usr/bin/env bash
# The quick start's first command: install the Debian packages, build, and run
# the main job (formtune reproduce).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target formtune   # the tests and benchmarks build with scripts/test.sh
build/formtune reproduce "$@"
