#!/usr/bin/env python3
"""Measures optimizer chains on tuning files: the derivative-free default
against gradient chains (LD_*), each given the same tuning problem with only
optimizer.algorithm (and max_evaluations) replaced. Prints a Markdown table:
evaluations (each one simulates every scenario x plant sample), gradients
(each one runs the same simulations with sensitivities), the final cost and
the wall time. docs/tuning.md, "Gradient chains", quotes its output.

    FORMTUNE_PROGRAM=build/formtune python3 scripts/gradient_chains.py \
        tuning/pd-smcv-paper.yaml tuning/all-cascades-paper.yaml tuning/chains/*.yaml

CHAINS='[GN_DIRECT_L, LD_LBFGS];[LD_MMA]@100' replaces the chains measured
(";" between chains, "@N" a max_evaluations).
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time

PROGRAM = os.environ.get("FORMTUNE_PROGRAM", "build/formtune")
CHAINS = [
    ("[GN_DIRECT_L, LN_BOBYQA]", None),  # the default, its default budget
    ("[LD_SLSQP]", None),
    ("[LD_MMA]", None),
    ("[LD_LBFGS]", None),
    ("[GN_DIRECT_L, LD_SLSQP]", 60),  # a short global look, then the gradient
]


if os.environ.get("CHAINS"):
    # e.g. CHAINS='[GN_DIRECT_L, LD_LBFGS];[LD_MMA]@100': chains separated by ";", "@N" a budget.
    CHAINS = [(c.split("@")[0].strip(), int(c.split("@")[1]) if "@" in c else None)
              for c in os.environ["CHAINS"].split(";")]


def with_chain(text, chain, budget):
    """The tuning file with optimizer.algorithm (and max_evaluations) replaced."""
    lines = [l for l in text.splitlines() if not re.match(r"\s+(algorithm|max_evaluations):", l)]
    out, placed = [], False
    for line in lines:
        out.append(line)
        if re.match(r"optimizer:\s*$", line):
            out.append("  algorithm: " + chain)
            if budget:
                out.append("  max_evaluations: %d" % budget)
            placed = True
    if not placed:
        out.append("optimizer:\n  algorithm: " + chain)
        if budget:
            out.append("  max_evaluations: %d" % budget)
    return "\n".join(out) + "\n"


def main(paths):
    print("| tuning file | controller | chain | evaluations | gradients | final cost | wall time |")
    print("|---|---|---|---:|---:|---:|---:|")
    for path in paths:
        text = open(path).read()
        for chain, budget in CHAINS:
            with tempfile.TemporaryDirectory() as tmp:
                tuning = os.path.join(os.path.dirname(os.path.abspath(path)), ".chain-" + os.path.basename(path))
                with open(tuning, "w") as f:
                    f.write(with_chain(text, chain, budget))
                try:
                    start = time.time()
                    run = subprocess.run([PROGRAM, "tune", tuning, "--json", "--history", os.path.join(tmp, "h.csv")],
                                         capture_output=True, text=True)
                    seconds = time.time() - start
                finally:
                    os.remove(tuning)
            if run.returncode != 0:
                print("| %s | | %s | failed: %s | | | |" % (path, chain, run.stderr.strip()))
                continue
            for r in json.loads(run.stdout)["results"]:
                print("| %s | %s | `%s`%s | %d | %d | %.10g | %.1f s |" % (
                    os.path.basename(path), r["controller"], chain, " (%d)" % budget if budget else "",
                    r["evaluations"], r.get("gradient_evaluations", 0), r["cost"]["final"], seconds))
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])
