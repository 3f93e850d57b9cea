#!/usr/bin/env python3
"""Compares two formtune_bench binaries in one session: runs them alternately
REPEATS times and prints, per benchmark, the minimum time of each and their
ratio as a Markdown table. The VM this project is measured on changes speed
by up to 2.4x between (and within) sessions, so only figures taken this way,
side by side, compare two builds (reports/benchmarks/README.md, the
"same-run comparison" sections). CPU time, or wall time for the benchmarks
whose name says real_time.

    /usr/bin/python3 scripts/bench_compare.py OLD_BENCH NEW_BENCH 'Episode/exp1/' [REPEATS]

OLD_BENCH is typically built from `git worktree add ../old REV` with the same
CMake options (ccache makes that a relink).
"""
import json
import subprocess
import sys


def run(binary, benchmark_filter):
    out = subprocess.run(
        [binary, "--benchmark_filter=" + benchmark_filter, "--benchmark_format=json",
         "--benchmark_min_time=0.3"],
        capture_output=True, text=True, check=True).stdout
    return json.loads(out)["benchmarks"]


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    old, new, benchmark_filter = sys.argv[1:4]
    repeats = int(sys.argv[4]) if len(sys.argv) == 5 else 5
    if repeats < 1 or repeats > 100:
        sys.exit("REPEATS: expected 1..100, got %d" % repeats)
    best = {}
    units = {}
    for _ in range(repeats):
        for label, binary in (("old", old), ("new", new)):
            for b in run(binary, benchmark_filter):
                t = b["real_time"] if "real_time" in b["name"] else b["cpu_time"]
                key = (b["name"], label)
                best[key] = min(best.get(key, float("inf")), t)
                units[b["name"]] = b["time_unit"]
    print("| benchmark | before | after | after / before |")
    print("|---|---:|---:|---:|")
    for name in sorted({n for n, _ in best}):
        if (name, "old") not in best or (name, "new") not in best:
            continue
        o, n = best[(name, "old")], best[(name, "new")]
        unit = units[name]
        print(f"| `{name}` | {o:.4g} {unit} | {n:.4g} {unit} | {n / o:.2f} |")


if __name__ == "__main__":
    main()
