#!/usr/bin/env bash
# Regenerates reports/paper/ (the output of `formtune reproduce --out reports/paper`).
# tests/reports/reproduce_report_test.cpp fails when the committed tables differ from
# what the code computes: run this and commit the result after a numerical change.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/formtune ] || { cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j "$(nproc)" --target formtune; }
build/formtune reproduce --out reports/paper
