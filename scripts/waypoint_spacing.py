#!/usr/bin/python3
"""How far a waypoint path sampled from the paper's paths is from the paths
themselves, in the closed loop: the table of docs/model.md §3.7.

For the paper's circle (paper-exp1) and a figure-eight (the same robots, the
lemniscate of rate 0.05 rad/s centred on their centroid), each sampled into a
waypoint file every h seconds over exactly the run (0 to 50 s), runs
`formtune simulate --controller all --json` on the analytic scenario and on the
waypoint one, in continuous mode (rtol 1e-9, atol 1e-12: the default's own
noise on the smallest ISE is 1.5e-6) and sampled mode (Ts = 0.05 s), and prints
the largest relative difference of any ISE component and of the effort over the
six cascades.

Usage: scripts/waypoint_spacing.py [PROGRAM]   (default: build/formtune, or
$FORMTUNE_PROGRAM)
"""
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
PROGRAM = sys.argv[1] if len(sys.argv) > 1 else os.environ.get(
    "FORMTUNE_PROGRAM", str(ROOT / "build" / "formtune"))
DURATION_S = 50.0

PATHS = {
    # name: (reference block of the analytic scenario, x(t), y(t), spacings)
    "circle": ("  type: circle\n  center: [1, 1]\n  radius: 10\n  rate: 0.01\n",
               lambda t: 1 + 10 * math.cos(0.01 * t), lambda t: 1 + 10 * math.sin(0.01 * t),
               [10.0, 5.0, 2.5, 1.0]),
    "figure-eight": ("  type: lemniscate\n  center: [10.5, 0.3333333333333333]\n  radius: 10\n"
                     "  rate: 0.05\n",
                     lambda t: 10.5 + 10 * math.sin(0.05 * t),
                     lambda t: 0.3333333333333333 + 10 * math.sin(0.05 * t) * math.cos(0.05 * t),
                     [5.0, 2.5, 1.0, 0.5]),
}
SHAPE = "  d1: 2.0\n  d2: 2.0\n  beta: 1.0471975511965976\n  theta: tangent\n"


def scenario(reference, sampled):
    simulation = ("simulation:\n  duration: 50\n" +
                  ("  sample_time: 0.05\n" if sampled else "  rtol: 1.0e-9\n  atol: 1.0e-12\n"))
    return ("robot:\n  a: 0.2\n  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n"
            "reference:\n" + reference + SHAPE +
            "initial:\n  - {x: 10.5, y: 1.5, psi: 1.5707963267948966}\n"
            "  - {x: 9.5, y: 0.0, psi: 1.5707963267948966}\n"
            "  - {x: 11.5, y: -0.5, psi: 1.5707963267948966}\n" + simulation +
            "controller:\n  name: pd-smcv\n")


def run(directory, name, text):
    path = directory / name
    path.write_text(text)
    out = subprocess.run([PROGRAM, "simulate", str(path), "--controller", "all", "--json"],
                         capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        sys.exit(f"{name}: formtune exited {out.returncode}: {out.stderr.strip()}")
    return json.loads(out.stdout)["results"]


def worst(analytic, waypoints):
    ise = effort = 0.0
    for a, w in zip(analytic, waypoints):
        for key, value in a["ise"].items():
            ise = max(ise, abs(w["ise"][key] - value) / abs(value))
        effort = max(effort, abs(w["effort"] - a["effort"]) / abs(a["effort"]))
    return ise, effort


def main():
    print("| path | h [s] | rows | continuous: ISE | effort | sampled: ISE | effort |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="formtune-spacing-") as tmp:
        directory = pathlib.Path(tmp)
        for name, (reference, x, y, spacings) in PATHS.items():
            analytic = {s: run(directory, f"{name}-{s}.yaml", scenario(reference, s))
                        for s in (False, True)}
            for h in spacings:
                rows = int(round(DURATION_S / h)) + 1
                csv = directory / f"{name}-{h}.csv"
                csv.write_text("t,x,y\n" + "".join(
                    f"{i * h!r},{x(i * h)!r},{y(i * h)!r}\n" for i in range(rows)))
                cells = []
                for sampled in (False, True):
                    waypoints = run(directory, f"{name}-{h}-{sampled}.yaml",
                                    scenario(f"  type: waypoints\n  file: {csv.name}\n", sampled))
                    cells += ["%.1e" % v for v in worst(analytic[sampled], waypoints)]
                print(f"| {name} | {h:g} | {rows} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
