"""A notebook session with formtune, as a script (docs/python.md).

Tunes PD-SMCV on the paper's first experiment, plots the formation errors
with the initial and the tuned gains, identifies phi from a real robot's log
(data/mrclam-real-fit.csv) and tunes again, robustly, over the identified
plant's uncertainty. Figures and files go to OUT_DIR (default: a temporary
directory).

    python3 python/examples/tour.py [OUT_DIR]
"""
import math
import sys
import tempfile
from pathlib import Path

import matplotlib
matplotlib.use("Agg")  # files, no window (a notebook shows the figure inline)
import matplotlib.pyplot as plt
import numpy as np

import formtune

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="formtune-tour-"))
out.mkdir(parents=True, exist_ok=True)

# 1. Tune a cascade. The problem is a dict with the tuning-file keys; the
#    scenario is the preset, edited as a dict.
scenario = formtune.scenario_dict("paper-exp1")
problem = {
    "scenarios": [{"scenario": scenario, "name": "exp1"}],
    "controller": "pd-smcv",
    "tune": {"k1": {"lower": 0.1, "upper": 20},
             "kV": {"lower": 0.05, "upper": 40, "per_component": True}},
}


def progress(record):
    if record["evaluation"] % 25 == 0:
        print(f"  evaluation {record['evaluation']:3d} ({record['algorithm']}): "
              f"cost {record['cost']:.5g}, best {record['best_cost']}")


tuned = formtune.tune(problem, max_evaluations=80, callback=progress)
pd_smcv = tuned["pd-smcv"]
print(f"pd-smcv: cost {pd_smcv.cost['initial']:.4f} -> {pd_smcv.cost['final']:.4f}, "
      f"gains {pd_smcv.gains}")

# 2. The error curves with the initial and the tuned gains.
runs = {"initial": formtune.simulate(scenario, trace=True)}
scenario_tuned = formtune.scenario_dict("paper-exp1")
scenario_tuned["controller"]["gains"].update(pd_smcv.gains)
runs["tuned"] = formtune.simulate(scenario_tuned, trace=True)
for name, run in runs.items():
    print(f"{name:8} ISE " + "  ".join(f"{k} {v:.3g}" for k, v in run.ise.items()))

fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex=True)
for ax, q in zip(axes.flat, formtune.FORMATION_NAMES):
    for name, run in runs.items():
        error = run.trace[q + "_d"] - run.trace[q]
        if q == "theta":  # the wrapped error of docs/model.md §2.6
            error = error - 2 * math.pi * np.ceil((error - math.pi) / (2 * math.pi))
        ax.plot(run.trace["t"], error, label=name)
    ax.set_title(f"{q} error")
    ax.set_xlim(0, 15)
    ax.grid(alpha=0.3)
for ax in axes[1]:
    ax.set_xlabel("t [s]")
axes[0, 0].legend()
fig.tight_layout()
fig.savefig(out / "error-curves.png", dpi=90)
print(f"figure: {out / 'error-curves.png'}")

# 3. Identify phi from a real robot's log (the path, or a dict of arrays).
log = formtune.read_log("data/mrclam-real-fit.csv")
robot = formtune.identify(log)
for name, value, interval in zip(formtune.PHI_NAMES, robot.phi, robot.intervals):
    print(f"  {name} = {value:9.5f}   95% [{interval[0]:.5f}, {interval[1]:.5f}]")
print(f"fit: u NRMSE {robot.fit['u_nrmse']:.1f} %, w NRMSE {robot.fit['w_nrmse']:.1f} %")
robot.save(out / "robot.yaml")

# 4. Tune again for that robot, robustly: 8 plants drawn from the identified
#    phi and covariance (robust.from), the mean ISE as the cost.
scenario_real = formtune.scenario_dict("paper-exp1")
scenario_real["robot"]["phi"] = robot.phi.tolist()
scenario_real["simulation"]["duration"] = 30
robust = formtune.tune({
    "scenarios": [{"scenario": scenario_real, "name": "exp1 on the identified robot"}],
    "controller": "pd-smcv",
    "tune": {"kV": {"lower": 0.05, "upper": 40, "per_component": True}},
    "robust": {"from": str(out / "robot.yaml"), "samples": 8},
}, max_evaluations=40)
r = robust["pd-smcv"]
print(f"robust pd-smcv: mean cost {r.cost['initial']:.4f} -> {r.cost['final']:.4f}, kV {r.gains['kV']}")
