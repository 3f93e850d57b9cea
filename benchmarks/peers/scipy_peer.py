#!/usr/bin/python3
"""The formtune closed loop written the way a Python user would write it.

SciPy's solve_ivp (Debian's python3-scipy), NumPy vectorized over the three
robots where that is natural, the model and laws of docs/model.md
(the paper presets of models/presets/). It serves two purposes:

* a cross-check of formtune: the ISE of every formation variable must agree
  with `formtune simulate --json` (an independent implementation of docs/model.md);
* the speed peer: the same episode at the same tolerances, timed in
  the same run as formtune's Google Benchmark of that episode.

Modes (docs/model.md §5):
  continuous  the whole cascade as one ODE plus the 19 metric integrals as
              extra states, solve_ivp(method="LSODA") (the loop is stiff; LSODA
              switches between Adams and BDF). Udot_c, the exact time
              derivative of U_c along the flow, is taken by a central
              difference of the outer law along the flow's tangent (step 1e-6;
              error ~1e-10, far below the tolerance): what a NumPy user without
              automatic differentiation writes. formtune uses forward-mode AD.
  sampled     the discrete controller at t_k = k Ts, zero-order hold, and
              solve_ivp(method="RK45") (Dormand-Prince 5(4), the method
              formtune uses) on plant + metrics from t_k to t_k+1.

Usage:
  scipy_peer.py [--preset paper-exp1] [--controller pd-smcv] [--sample-time 0.1]
                [--formtune build/formtune] [--bench build/formtune_bench]
                [--json OUT.json]
Prints the peer's ISE and time, formtune's ISE (from `formtune simulate
--json`) and its median episode time (from formtune_bench), their relative
ISE agreement and the speed ratio.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

NAMES = ["d1", "d2", "beta", "xc", "yc", "theta"]

# The paper presets (models/presets/paper-exp1.yaml, paper-exp2.yaml).
PAPER = dict(
    a=0.2,
    phi=np.array([0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]),
    center=(1.0, 1.0), radius=10.0, rate=0.01, d1=2.0, d2=2.0, beta=math.pi / 3,
    initial=np.array([[10.5, 1.5, math.pi / 2, 0, 0],
                      [9.5, 0.0, math.pi / 2, 0, 0],
                      [11.5, -0.5, math.pi / 2, 0, 0]], dtype=float),
    k1=np.array([1, 1, 2, 5, 1, 1.0]), lambda_pF=np.ones(6), lambda_iF=np.ones(6),
    delta_c=np.full(6, 0.6), boundary_F=np.full(6, 0.5),
    QD=np.full(2, 7.0), lambda_pV=np.ones(2), lambda_iV=np.ones(2), kV=np.full(2, 1.5),
    width=np.full(2, 0.05), rtol=1e-8, atol=1e-10)
PRESETS = {
    "paper-exp1": dict(PAPER, duration=50.0, disturbance=None),
    "paper-exp2": dict(PAPER, duration=100.0, disturbance=(50.0, 15.0)),
}


def wrap(a):
    """To (-pi, pi]."""
    return a - 2 * math.pi * math.ceil((a - math.pi) / (2 * math.pi))


def reference(p, t):
    """q_d, qdot_d (circle, theta tangent), docs/model.md §3."""
    R, w = p["radius"], p["rate"]
    c, s = math.cos(w * t), math.sin(w * t)
    x1, y1 = -R * w * s, R * w * c
    x2, y2 = -R * w * w * c, -R * w * w * s
    qd = np.array([p["d1"], p["d2"], p["beta"], p["center"][0] + R * c, p["center"][1] + R * s,
                   math.atan2(x1, y1)])
    qdotd = np.array([0, 0, 0, x1, y1, (y1 * x2 - x1 * y2) / (x1 * x1 + y1 * y1)])
    return qd, qdotd


def formation(h):
    """q = f(h) and J = dq/dh, docs/model.md §2."""
    ax, ay, bx, by = h[2] - h[0], h[3] - h[1], h[4] - h[0], h[5] - h[1]
    d1, d2 = math.hypot(ax, ay), math.hypot(bx, by)
    cr, dot = ax * by - ay * bx, ax * bx + ay * by
    xc, yc = (h[0] + h[2] + h[4]) / 3, (h[1] + h[3] + h[5]) / 3
    X, Y = h[0] - xc, h[1] - yc
    q = np.array([d1, d2, math.atan2(abs(cr), dot), xc, yc, math.atan2(X, Y)])
    J = np.zeros((6, 6))
    J[0, :4] = [-ax / d1, -ay / d1, ax / d1, ay / d1]
    J[1, [0, 1, 4, 5]] = [-bx / d2, -by / d2, bx / d2, by / d2]
    inv = math.copysign(1.0, cr) / (d1 * d1 * d2 * d2)
    da = inv * np.array([dot * by - cr * bx, -dot * bx - cr * by])
    db = inv * np.array([-dot * ay - cr * ax, dot * ax - cr * ay])
    J[2, :2], J[2, 2:4], J[2, 4:] = -(da + db), da, db
    J[3, 0::2] = J[4, 1::2] = 1 / 3
    r2 = X * X + Y * Y
    wts = np.array([2, -1, -1]) / 3
    J[5, 0::2], J[5, 1::2] = Y / r2 * wts, -X / r2 * wts
    return q, J


def outer(p, kind, h, psi, zF, t):
    """U_c of eq. (5) or (6)-(8): (J J_R)^-1 v, and q~."""
    q, J = formation(h)
    qd, qdotd = reference(p, t)
    e = qd - q
    e[5] = wrap(e[5])
    if kind == "pd":
        v = qdotd + p["k1"] * e
    else:
        s = p["lambda_pF"] * e + p["lambda_iF"] * zF
        v = qdotd + p["lambda_iF"] / p["lambda_pF"] * e + p["delta_c"] / p["lambda_pF"] * s / (
            np.abs(s) + p["boundary_F"])
    c, sn = np.cos(psi), np.sin(psi)
    JR = np.zeros((6, 6))
    for i in range(3):
        JR[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[c[i], -p["a"] * sn[i]], [sn[i], p["a"] * c[i]]]
    return np.linalg.solve(J @ JR, v), e


def inner(p, kind, Uc, Udotc, Ur, zV, phim):
    """Eqs. (9)-(11) and (12)-(17), the robots as rows of (3, 2) arrays."""
    if kind == "none":
        return Uc
    Uc, Udotc, Ur, zV = (x.reshape(3, 2) for x in (Uc, Udotc, Ur, zV))
    u, w = Ur[:, 0], Ur[:, 1]
    M = phim[:2]
    eta = np.stack([-phim[2] * w * w + phim[3] * u, phim[4] * u * w + phim[5] * w], axis=1)
    pe = Uc - Ur
    if kind == "di":
        Uref = M * (Udotc + p["QD"] * np.tanh(pe)) + eta
    else:
        s = p["lambda_pV"] * pe + p["lambda_iV"] * zV
        Uref = M * (p["lambda_iV"] / p["lambda_pV"] * pe + Udotc) + eta + \
            p["lambda_pV"] / M * p["kV"] * s / (np.abs(s) + p["width"])
    return Uref.reshape(6)


def plant(phi, a, R, Uref):
    """Robot derivatives, R the (3, 5) states; docs/model.md §1."""
    x, y, psi, u, w = R.T
    ur, wr = Uref[0::2], Uref[1::2]
    return np.stack([u * np.cos(psi) - a * w * np.sin(psi), u * np.sin(psi) + a * w * np.cos(psi), w,
                     (phi[2] * w * w - phi[3] * u + ur) / phi[0],
                     (-phi[4] * u * w - phi[5] * w + wr) / phi[1]], axis=1)


def metrics_dot(t, e, Uref):
    ae = np.abs(e)
    return np.concatenate([e * e, ae, t * ae, [Uref @ Uref]])


def split(kind_name):
    parts = kind_name.split("-")
    return parts[0], (parts[1] if len(parts) > 1 else "none")


def run_continuous(p, controller):
    ko, ki = split(controller)
    a = p["a"]

    def rhs(t, y, phi):
        R = y[:15].reshape(3, 5)
        zF, zV = y[15:21], y[21:27]
        h, psi, Ur = R[:, :2].reshape(6), R[:, 2], R[:, 3:].reshape(6)
        Uc, e = outer(p, ko, h, psi, zF, t)
        if ki == "none":
            Udotc = np.zeros(6)
        else:
            # d/dt U_c along the flow: hdot = J_R U_r, psidot = w, zdot_F = q~.
            hdot = np.stack([Ur[0::2] * np.cos(psi) - a * Ur[1::2] * np.sin(psi),
                             Ur[0::2] * np.sin(psi) + a * Ur[1::2] * np.cos(psi)], axis=1).reshape(6)
            eps = 1e-6
            up, _ = outer(p, ko, h + eps * hdot, psi + eps * Ur[1::2], zF + eps * e, t + eps)
            um, _ = outer(p, ko, h - eps * hdot, psi - eps * Ur[1::2], zF - eps * e, t - eps)
            Udotc = (up - um) / (2 * eps)
        Uref = inner(p, ki, Uc, Udotc, Ur, zV, p["phi"])
        return np.concatenate([plant(phi, a, R, Uref).reshape(15), e, Uc - Ur, metrics_dot(t, e, Uref)])

    y = np.concatenate([p["initial"].reshape(15), np.zeros(12 + 19)])
    T = p["duration"]
    segments = [(0.0, T, p["phi"])]
    if p["disturbance"] and p["disturbance"][0] < T:
        td, f = p["disturbance"]
        segments = [(0.0, td, p["phi"]), (td, T, f * p["phi"])]
    nfev = 0
    for t0, t1, phi in segments:
        sol = solve_ivp(rhs, (t0, t1), y, method="LSODA", rtol=p["rtol"], atol=p["atol"], args=(phi,))
        if not sol.success:
            raise RuntimeError(sol.message)
        y, nfev = sol.y[:, -1], nfev + sol.nfev
    return y[27:33], nfev


def run_sampled(p, controller, Ts):
    ko, ki = split(controller)
    a = p["a"]
    T = p["duration"]
    N = round(T / Ts)

    def rhs(t, y, phi, Uref):
        R = y[:15].reshape(3, 5)
        h = R[:, :2].reshape(6)
        q, _ = formation(h)
        qd, _ = reference(p, t)
        e = qd - q
        e[5] = wrap(e[5])
        return np.concatenate([plant(phi, a, R, Uref).reshape(15), metrics_dot(t, e, Uref)])

    y = np.concatenate([p["initial"].reshape(15), np.zeros(19)])
    zF, zV, Uc_prev = np.zeros(6), np.zeros(6), np.zeros(6)
    td = p["disturbance"][0] if p["disturbance"] else None
    nfev = 0
    for k in range(N):
        tk, tn = k * Ts, (T if k == N - 1 else (k + 1) * Ts)
        R = y[:15].reshape(3, 5)
        h, psi, Ur = R[:, :2].reshape(6), R[:, 2], R[:, 3:].reshape(6)
        q, _ = formation(h)
        qd, _ = reference(p, tk)
        e = qd - q
        e[5] = wrap(e[5])
        zF = zF + Ts * e
        Uc, _ = outer(p, ko, h, psi, zF, tk)
        Udotc = np.zeros(6) if k == 0 else (Uc - Uc_prev) / Ts
        Uc_prev = Uc
        zV = zV + Ts * (Uc - Ur)
        Uref = inner(p, ki, Uc, Udotc, Ur, zV, p["phi"])
        cuts = [tk, tn]
        if td is not None and tk < td < tn - 1e-9 * Ts:
            cuts = [tk, td, tn]
        for t0, t1 in zip(cuts[:-1], cuts[1:]):
            phi = p["phi"] if td is None or t0 < td - 1e-9 * Ts else p["disturbance"][1] * p["phi"]
            sol = solve_ivp(rhs, (t0, t1), y, method="RK45", rtol=p["rtol"], atol=p["atol"],
                            args=(phi, Uref))
            if not sol.success:
                raise RuntimeError(sol.message)
            y, nfev = sol.y[:, -1], nfev + sol.nfev
    return y[15:21], nfev


def formtune_ise(exe, preset, controller, Ts):
    path = preset
    tmp = None
    if Ts:
        src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "models",
                           "presets", preset + ".yaml")
        text = open(src).read().replace("simulation:\n", "simulation:\n  sample_time: %r\n" % Ts, 1)
        tmp = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
        tmp.write(text)
        tmp.close()
        path = tmp.name
    try:
        out = subprocess.run([exe, "simulate", path, "--controller", controller, "--json"],
                             check=True, capture_output=True, text=True).stdout
    finally:
        if tmp:
            os.unlink(tmp.name)
    return np.array([json.loads(out)["ise"][n] for n in NAMES])


def formtune_time_ms(bench, preset, controller, Ts):
    exp = preset.replace("paper-", "")
    mode = "sampled_0.1" if Ts else "continuous"
    name = "BM_Episode/%s/%s/%s" % (exp, controller.replace("-", "_"), mode)
    out = subprocess.run([bench, "--benchmark_filter=^%s$" % name, "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            return b["cpu_time"], b["real_time"]
    raise RuntimeError("no median for " + name)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-exp1", choices=sorted(PRESETS))
    ap.add_argument("--controller", default="pd-smcv")
    ap.add_argument("--sample-time", type=float, default=None)
    ap.add_argument("--repeat", type=int, default=1, help="peer runs (the fastest is kept)")
    ap.add_argument("--formtune", default=None, help="formtune program, for the ISE cross-check")
    ap.add_argument("--bench", default=None, help="formtune_bench, for the speed ratio")
    ap.add_argument("--json", default=None, help="write the figures here")
    args = ap.parse_args()
    p = PRESETS[args.preset]
    best = math.inf
    for _ in range(args.repeat):
        t0 = time.process_time()
        if args.sample_time:
            ise, nfev = run_sampled(p, args.controller, args.sample_time)
        else:
            ise, nfev = run_continuous(p, args.controller)
        best = min(best, time.process_time() - t0)
    mode = "sampled Ts=%g" % args.sample_time if args.sample_time else "continuous"
    report = {"preset": args.preset, "controller": args.controller, "mode": mode,
              "peer": {"ise": dict(zip(NAMES, ise.tolist())), "cpu_s": best, "rhs_evaluations": nfev}}
    print("%s %s %s: SciPy peer %.3f s CPU, %d RHS evaluations" % (args.preset, args.controller, mode, best, nfev))
    print("  peer ISE     " + " ".join("%s=%.10g" % kv for kv in zip(NAMES, ise)))
    if args.formtune:
        ft = formtune_ise(args.formtune, args.preset, args.controller, args.sample_time)
        rel = np.abs(ise - ft) / np.abs(ft)
        report["formtune_ise"] = dict(zip(NAMES, ft.tolist()))
        report["max_relative_ise_difference"] = float(rel.max())
        print("  formtune ISE " + " ".join("%s=%.10g" % kv for kv in zip(NAMES, ft)))
        print("  ISE agreement: max relative difference %.2e" % rel.max())
    if args.bench:
        cpu_ms, real_ms = formtune_time_ms(args.bench, args.preset, args.controller, args.sample_time)
        report["formtune_ms"] = {"cpu": cpu_ms, "real": real_ms}
        report["speed_ratio_cpu"] = best * 1e3 / cpu_ms
        print("  formtune %.3f ms CPU (median of 5): peer/formtune = %.0fx" % (cpu_ms, best * 1e3 / cpu_ms))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
