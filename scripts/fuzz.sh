#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang++ under ASan+UBSan in
# build-fuzz (only the reader libraries and the targets) and runs each on a
# copy of its seed corpus for SECONDS (default 20). A crash, a sanitizer
# report or an exception other than InputError fails the script; the input
# that caused it is left as build-fuzz/<target>-crash-* (reproduce with
# build-fuzz/tests/fuzz/<target> FILE). README "Fuzzing" says how to run longer.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
build_dir="${FUZZ_BUILD_DIR:-build-fuzz}"
all_targets="fuzz_scenario_yaml fuzz_tuning_yaml fuzz_sweep_yaml fuzz_identified_robot fuzz_controller_file fuzz_identification_csv fuzz_pose_log fuzz_tuning_history fuzz_sweep_history"
targets="${*:-$all_targets}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DFORMTUNE_FUZZ=ON -DFORMTUNE_BUILD_TESTS=OFF -DFORMTUNE_BUILD_BENCHMARKS=OFF -DFORMTUNE_WITH_MPI=OFF \
  ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} >/dev/null
# shellcheck disable=SC2086
cmake --build "$build_dir" -j "$(nproc)" --target $targets
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
for t in $targets; do
  corpus="$build_dir/corpus/$t"
  mkdir -p "$corpus"
  echo "== $t: ${seconds} s"
  # New inputs go to the scratch corpus; the committed seeds are only read.
  if ! "$build_dir/tests/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$build_dir/$t-" \
      "$corpus" "tests/fuzz/corpus/$t" 2>"$build_dir/$t.log"; then
    tail -40 "$build_dir/$t.log"
    echo "FAIL $t (log: $build_dir/$t.log)"
    status=1
  else
    grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb' "$build_dir/$t.log" | tr '\n' ' '
    echo
  fi
done
exit $status
