#!/usr/bin/env python3
"""Measures optimizer chains on tuning files: the derivative-free default
against gradient chains (LD_*), each given the same tuning problem with only
optimizer.algorithm (and max_evaluations) replaced. Prints a Markdown table:
evaluations (each one simulates every scenario x plant sample), gradients
(each one runs the same simulations with sensitivities), the final cost and
the wall time. docs/tuning.md, "Gradient chains", quotes its output.

    FORMTUNE_PROGRAM=build/formtune python3 scripts/gradient_chains.py \
        tuning/pd-smcv-paper.yaml tuning/all-cascades-paper.yaml tuning/chains/*.yaml

CHAINS='[GN_DIRECT_L, LD_LBFGS];[LD_MMA]@100;[GN_DIRECT_L, LD_SLSQP]@100*3' replaces
the chains measured (";" between chains, "@N" a max_evaluations, "*K" an
optimizer.multistart).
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
    ("[GN_DIRECT_L, LN_BOBYQA]", None, None),  # the default, its default budget
    ("[LD_SLSQP]", None, None),
    ("[LD_MMA]", None, None),
    ("[LD_LBFGS]", None, None),
    ("[GN_DIRECT_L, LD_SLSQP]", 60, None),  # a short global look, then the gradient
    ("[GN_DIRECT_L, LD_SLSQP]", 100, 3),  # ... then the gradient from the 3 best distinct points
]


def parse_chain(spec):
    """'[A, B]@100*3' -> ('[A, B]', 100, 3)."""
    m = re.fullmatch(r"\s*(\[[^\]]*\]|[A-Z_]+)\s*(?:@(\d+))?\s*(?:\*(\d+))?\s*", spec)
    if not m:
        sys.exit("CHAINS: expected '[ALGORITHM, ...]@BUDGET*MULTISTART', got %r" % spec)
    return m.group(1), int(m.group(2)) if m.group(2) else None, int(m.group(3)) if m.group(3) else None


if os.environ.get("CHAINS"):
    CHAINS = [parse_chain(c) for c in os.environ["CHAINS"].split(";")]


def with_chain(text, chain, budget, multistart):
    """The tuning file with optimizer.algorithm (max_evaluations, multistart) replaced."""
    lines = [l for l in text.splitlines()
             if not re.match(r"\s+(algorithm|max_evaluations|multistart):", l)]
    settings = ["  algorithm: " + chain]
    if budget:
        settings.append("  max_evaluations: %d" % budget)
    if multistart:
        settings.append("  multistart: %d" % multistart)
    out, placed = [], False
    for line in lines:
        out.append(line)
        if re.match(r"optimizer:\s*$", line):
            out.extend(settings)
            placed = True
    if not placed:
        out.append("optimizer:")
        out.extend(settings)
    return "\n".join(out) + "\n"


def main(paths):
    print("| tuning file | controller | chain | evaluations | gradients | final cost | wall time |")
    print("|---|---|---|---:|---:|---:|---:|")
    for path in paths:
        text = open(path).read()
        for chain, budget, multistart in CHAINS:
            with tempfile.TemporaryDirectory() as tmp:
                tuning = os.path.join(os.path.dirname(os.path.abspath(path)), ".chain-" + os.path.basename(path))
                with open(tuning, "w") as f:
                    f.write(with_chain(text, chain, budget, multistart))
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
                print("| %s | %s | `%s`%s%s | %d | %d | %.10g | %.1f s |" % (
                    os.path.basename(path), r["controller"], chain, " (%d)" % budget if budget else "",
                    ", multistart %d" % multistart if multistart else "",
                    r["evaluations"], r.get("gradient_evaluations", 0), r["cost"]["final"], seconds))
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])
