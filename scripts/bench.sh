#!/usr/bin/env bash
# Runs the Google Benchmark suite and the SciPy peer, and writes their JSON
# under reports/benchmarks/. Usage:
#   scripts/bench.sh [BUILD_DIR] [extra formtune_bench flags, e.g. --benchmark_filter=Episode]
# BUILD_DIR defaults to build (the README's Release build); it is configured
# and built if needed. Outputs:
#   reports/benchmarks/latest.json   formtune_bench, medians of 5 repetitions
#   reports/benchmarks/peer-*.json   SciPy peer vs formtune (ISE agreement, speed ratio)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
if [ ! -x "$build/formtune_bench" ] || [ ! -x "$build/formtune" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$build" -j "$(nproc)" --target formtune formtune_bench
fi
out=reports/benchmarks
mkdir -p "$out"
"$build/formtune_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/latest.json" --benchmark_out_format=json "$@"
# The peer: the same paper-exp1 pd-smcv episode in both modes, at the same tolerances.
python=/usr/bin/python3  # Debian's, where python3-scipy is installed
"$python" benchmarks/peers/scipy_peer.py --preset paper-exp1 --controller pd-smcv \
  --formtune "$build/formtune" --bench "$build/formtune_bench" --json "$out/peer-exp1-pd-smcv-continuous.json"
"$python" benchmarks/peers/scipy_peer.py --preset paper-exp1 --controller pd-smcv --sample-time 0.1 \
  --formtune "$build/formtune" --bench "$build/formtune_bench" --json "$out/peer-exp1-pd-smcv-sampled.json"
