#!/usr/bin/python3
"""What a formtune.simulate call costs from Python, against the C++ episode.

Times formtune.simulate on the paper-exp1 pd-smcv episode (continuous, and
sampled at Ts = 0.1) in three forms -- a preset name, a scenario dict, a dict
with trace=True -- and runs formtune_bench's BM_Episode on the same episodes
(the simulation alone, the scenario already parsed), both as CPU time of the
calling thread's process (medians). The difference is the
Python call's overhead: parsing or converting the scenario, the worker thread
that lets Ctrl-C through, and building the result objects.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_simulate_bench.py \
        [--bench build/formtune_bench] [--repeats 200] [--json out.json]

A measurement, not a test: it asserts nothing.
"""
import argparse
import json
import statistics
import subprocess
import time

import formtune


def median_ms(call, repeats):
    call()  # warm up (first import, page faults)
    times = []
    for _ in range(repeats):
        start = time.process_time()  # CPU time: less disturbed by other load than wall time
        call()
        times.append(time.process_time() - start)
    return 1e3 * statistics.median(times)


def cpp_episode_ms(bench, name):
    out = subprocess.run([bench, f"--benchmark_filter=^BM_Episode/{name}$", "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         capture_output=True, text=True, check=True).stdout
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6}[b["time_unit"]]
            return b["cpu_time"] * scale
    raise SystemExit(f"no median for {name}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", default="build/formtune_bench")
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args()

    rows = []
    for mode, sample_time in (("continuous", None), ("sampled_0.1", 0.1)):
        scenario = formtune.scenario_dict("paper-exp1")
        if sample_time:
            scenario["simulation"]["sample_time"] = sample_time
        cpp = cpp_episode_ms(args.bench, f"exp1/pd_smcv/{mode}")
        forms = {"dict": lambda: formtune.simulate(scenario),
                 "dict, trace=True": lambda: formtune.simulate(scenario, trace=True)}
        if sample_time is None:
            forms = {"preset name": lambda: formtune.simulate("paper-exp1"), **forms}
        for form, call in forms.items():
            py = median_ms(call, args.repeats)
            rows.append({"episode": f"paper-exp1 pd-smcv {mode}", "form": form, "python_ms": py,
                         "cpp_ms": cpp, "overhead_ms": py - cpp, "overhead_pct": 100 * (py / cpp - 1)})
    print(f"{'episode':34} {'form':18} {'Python':>9} {'C++':>9} {'overhead':>18}")
    for r in rows:
        print(f"{r['episode']:34} {r['form']:18} {r['python_ms']:7.3f} ms {r['cpp_ms']:6.3f} ms "
              f"{r['overhead_ms']:+8.3f} ms ({r['overhead_pct']:+5.1f}%)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
