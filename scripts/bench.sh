#!/usr/bin/env bash
# Runs the Google Benchmark suite and the SciPy peer, and writes their JSON
# under reports/benchmarks/. Usage:
#   scripts/bench.sh [BUILD_DIR] [extra formtune_bench flags, e.g. --benchmark_filter=Episode]
# BUILD_DIR defaults to build (the README's Release build); it is configured
# and built if needed. Outputs:
#   reports/benchmarks/latest.json   formtune_bench, 5 interleaved repetitions of each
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
# Five repetitions, interleaved at random across the benchmarks so that a slow
# phase of the machine spreads over all of them instead of hitting one; the
# JSON keeps every repetition (scripts/bench_summary.py prints the minimum and
# median of each). Written beside and renamed into place: an interrupted run
# leaves the last latest.json whole.
"$build/formtune_bench" --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
  --benchmark_display_aggregates_only=true \
  --benchmark_out="$out/latest.json.partial" --benchmark_out_format=json "$@"
mv "$out/latest.json.partial" "$out/latest.json"
# The peer: the same paper-exp1 pd-smcv episode in both modes, at the same tolerances.
python=/usr/bin/python3  # Debian's, where python3-scipy is installed
"$python" benchmarks/peers/scipy_peer.py --preset paper-exp1 --controller pd-smcv \
  --formtune "$build/formtune" --bench "$build/formtune_bench" --json "$out/peer-exp1-pd-smcv-continuous.json"
"$python" benchmarks/peers/scipy_peer.py --preset paper-exp1 --controller pd-smcv --sample-time 0.1 \
  --formtune "$build/formtune" --bench "$build/formtune_bench" --json "$out/peer-exp1-pd-smcv-sampled.json"
