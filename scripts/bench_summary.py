#!/usr/bin/env python3
"""Prints, per benchmark of a formtune_bench JSON (reports/benchmarks/latest.json
as scripts/bench.sh writes it: every repetition kept), the minimum and the
median CPU time of its repetitions as a Markdown table, by name. On this project's VM,
whose speed changes by up to 2.4x within a run, the minimum is the figure
that tracks the code; the median shows the run's noise beside it.

    /usr/bin/python3 scripts/bench_summary.py reports/benchmarks/latest.json ['FILTER']

FILTER is a regular expression on the benchmark name (default: all).
"""
import json
import re
import statistics
import sys


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        benchmarks = json.load(f)["benchmarks"]
    pattern = re.compile(sys.argv[2] if len(sys.argv) == 3 else "")
    runs = {}
    units = {}
    for b in benchmarks:
        if b.get("run_type") != "iteration" or not pattern.search(b["run_name"]):
            continue
        runs.setdefault(b["run_name"], []).append(b["cpu_time"])
        units[b["run_name"]] = b["time_unit"]
    if not runs:
        sys.exit("%s: no repetitions match %r (written by scripts/bench.sh?)" % (sys.argv[1], pattern.pattern))
    print("| benchmark | minimum | median | repetitions |")
    print("|---|---:|---:|---:|")
    for name, times in sorted(runs.items()):
        unit = units[name]
        print("| `%s` | %.4g %s | %.4g %s | %d |" % (name, min(times), unit, statistics.median(times), unit, len(times)))


if __name__ == "__main__":
    main()
