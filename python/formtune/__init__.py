"""formtune from Python: simulate, tune and identify cascaded formation controllers.

The module runs the same C++ libraries as the ``formtune`` program, so every
number equals the program's for the same input (docs/python.md):

* :func:`simulate` -- one closed-loop run (``formtune simulate --json``);
* :func:`tune` -- NLopt gain tuning (``formtune tune --json``);
* :func:`identify` -- Ceres identification of phi (``formtune identify --json``);
* :func:`excite` -- a synthetic identification log (``formtune excite``);
* :class:`SampledController`, :class:`SampledPlant` -- the sampled controller
  and the steppable plant, for hardware-in-the-loop scripts (when built).

Scenarios and tuning problems are paths, preset names or dicts with exactly
the keys of the YAML files (docs/formats.md §1, §2); a dict is checked by the
same reader as a file, and bad input raises :class:`InputError` with the
program's one-line message, "<dict>" standing for the file name.

Long calls release the GIL. Ctrl-C (KeyboardInterrupt) stops a run: simulate()
re-raises it; tune() and identify() return the best result so far, marked
``interrupted``.
"""

from __future__ import annotations

# The module's namespace is its API (__all__): what it imports is underscored,
# and the names only the annotations use exist for type checkers alone.
import math as _math
import os as _os
from collections.abc import Mapping as _Mapping
from typing import TYPE_CHECKING as _TYPE_CHECKING

import numpy as _np

from . import _formtune

if _TYPE_CHECKING:
    from collections.abc import Mapping
    from typing import Any, Callable, Iterable, Optional, Sequence, Union

    PathLike = Union[str, _os.PathLike[str]]

__all__ = [
    "InputError", "RunFailure", "FORMATION_NAMES", "PHI_NAMES", "CASCADES",
    "simulate", "SimulationResult", "tune", "TuningResult", "CascadeTuning", "StageReport",
    "identify", "IdentificationResult", "excite", "read_log", "write_log",
    "scenario_dict", "presets",
]

#: The formtune version: project(VERSION) of CMakeLists.txt, compiled into the
#: extension (formtune/version.hpp), as ``formtune --version`` prints it.
__version__: str = _formtune.__version__

#: Bad input: the message is one line "file: key.path: expected ..., got ..."
#: ("<dict>" for a dict argument, "formtune.<function>: <argument>: ..." for a
#: bad argument). A subclass of ValueError.
InputError = _formtune.InputError
#: A run that failed in a way that is not a result's status.
RunFailure = _formtune.RunFailure

#: The formation variables q, in the order of every per-variable result.
FORMATION_NAMES = ("d1", "d2", "beta", "xc", "yc", "theta")
#: The dynamic parameters of docs/model.md §1.
PHI_NAMES = ("phi1", "phi2", "phi3", "phi4", "phi5", "phi6")
#: The six cascades, in the order of the paper's tables, then smc-di.
CASCADES = tuple(_formtune.cascades())



def presets() -> list[str]:
    """Names of the scenario presets compiled into formtune (``paper-exp1``, ``paper-exp2``)."""
    return list(_formtune.presets())


def scenario_dict(scenario: PathLike) -> dict:
    """A scenario file's or a preset's content as a dict, to modify and pass to simulate().

    Numbers come back as float (int when written without a fraction), true and
    false as bool, other scalars as str. The paths the file's reader takes
    relative to the file (the ``from`` of controller, robot.phi and
    robot.phi_model, and reference.file) come back as it resolves them, the
    file's directory joined in front, since a dict's paths are relative to the
    current directory: the dict names the same files. The scenario is
    validated first, so the dict is a valid scenario::

        s = formtune.scenario_dict("paper-exp1")
        s["simulation"]["duration"] = 20
        formtune.simulate(s)
    """
    return _formtune.scenario_dict(scenario)


def _per_variable(values: Any, names: Any = FORMATION_NAMES) -> dict:
    """A float64 array in the order of q as {name: float}: the triangle's "d1" …
    "theta" by default, or the run's own variables (N robots: "rho1", "bx2", …)."""
    values = _np.asarray(values, dtype=_np.float64).tolist()
    if len(values) != len(names):
        raise RunFailure(f"{len(values)} per-variable values for {len(names)} names")
    return dict(zip(names, values))


class SimulationResult:
    """The result of :func:`simulate`: the library's result of the run (the
    simulator's formtune::SimulationResult), whose to_json() is the program's
    ``simulate --json`` object.

    Attributes:
        status: "ok", or the failure kind: "degenerate_formation",
            "integrator_failure", "non_finite" (docs/model.md §5.4).
        message: "" when ok, else "t = <t> s: <reason>".
        failure_time: when the run failed [s], or None.
        ok: status == "ok".
        controller, mode, source: the cascade, "continuous" or "sampled", and
            the scenario's label ("paper-exp1 (preset)", the path, or "<dict>").
        variables: the names of q's variables in order: "d1" "d2" "beta" "xc"
            "yc" "theta" for the triangle, "rho1" "bx2" "by2" … "xc" "yc"
            "theta" (2N) for N robots with reference.shape (docs/model.md §2.7).
        ise, iae, itae: dicts keyed by .variables (docs/model.md §6); None
            when the run failed.
        effort: the control effort ∫|U_ref|² dt; None when the run failed.
        final: {"t": float, "q": ndarray (2N,), "robots": ndarray (N, 5) of
            x, y, psi, u, w}; None when the run failed.
        steps, rhs_evaluations, restarts: solver statistics (also .solver).
        trace: with trace=True, a dict of float64 arrays of shape (n,), one per
            column of the CSV trace (docs/model.md §5.5): "t", the variables,
            the same with "_d", "x1" "y1" "psi1" "u1" "w1" … per robot,
            "u_c1" "w_c1" …, "u_ref1" "w_ref1" …; else None.
            A failed run keeps the rows up to the failure.
    """

    def __init__(self, result: Any, source: str, trace: Optional[dict] = None):
        # result: the library's formtune::SimulationResult (_formtune.SimulationResult).
        self._result = result
        self.status: str = result.status
        self.message: str = result.message
        ok = result.ok
        self.failure_time: Optional[float] = None if ok else result.failure_time_s
        self.controller: str = result.controller
        self.mode: str = "sampled" if result.sampled else "continuous"
        self.source: str = source
        metrics = result.metrics
        #: The names of q's variables in order (the keys of ise, iae, itae).
        self.variables: tuple = tuple(result.variables)
        self.ise = _per_variable(metrics.ise, self.variables) if ok else None
        self.iae = _per_variable(metrics.iae, self.variables) if ok else None
        self.itae = _per_variable(metrics.itae, self.variables) if ok else None
        self.effort: Optional[float] = metrics.effort if ok else None
        if ok:
            self.final: Optional[dict] = {
                "t": result.final_time_s,
                "q": result.final_q,
                "robots": result.final_robots,
            }
        else:
            self.final = None
        self.solver: dict = {"restarts": result.restarts,
                             "rhs_evaluations": result.rhs_evaluations, "steps": result.steps}
        self.steps: int = result.steps
        self.rhs_evaluations: int = result.rhs_evaluations
        self.restarts: int = result.restarts
        self.trace: Optional[dict] = trace

    @property
    def ok(self) -> bool:
        """status == "ok": the run reached the end (else see status, message, failure_time)."""
        return self.status == "ok"

    def to_json(self) -> dict:
        """The object ``formtune simulate --json`` prints for this run (for a failed
        run: controller, status, mode, time, message, solver), from the program's
        JSON writer."""
        return self._result.to_json()

    def __repr__(self) -> str:
        if not self.ok:
            return f"SimulationResult({self.controller}, {self.status}: {self.message})"
        ise = ", ".join(f"{k}={v:.4g}" for k, v in self.ise.items())
        return f"SimulationResult({self.controller}, {self.mode}, ISE: {ise})"


def simulate(scenario: Union[PathLike, Mapping], controller: Optional[str] = None,
             trace: bool = False, trace_interval: float = 0.1) -> SimulationResult:
    """Simulate one scenario, as ``formtune simulate SCENARIO --json``.

    Args:
        scenario: a scenario file path, a preset name ("paper-exp1",
            "paper-exp2"), or a dict with exactly the YAML scenario keys
            (docs/formats.md §1), validated by the same reader with the same
            messages (file name "<dict>").
        controller: replaces controller.name (like --controller): one of
            CASCADES.
        trace: also return the time series (result.trace, numpy arrays).
        trace_interval: trace spacing in continuous mode [s] (sampled mode
            records every sample).

    Returns:
        A SimulationResult. A numerical failure (degenerate formation,
        integrator failure, non-finite value) is a result with its status and
        message, not an exception.

    Raises:
        InputError: bad scenario (unknown key, wrong type, out of range, ...).
        KeyboardInterrupt: Ctrl-C during the run.
    """
    return SimulationResult(*_formtune.simulate(scenario, controller, bool(trace), trace_interval))


def _finite_or_none(value: float) -> Optional[float]:
    return value if _math.isfinite(value) else None


def _ise_by_label(labels: Sequence[str], evaluation: Any) -> dict:
    """Per scenario label (sorted, as in ``tune --json``), the evaluation's ISE dict."""
    by_label = {label: _per_variable(s.ise) for label, s in zip(labels, evaluation.scenarios)}
    return dict(sorted(by_label.items()))


class StageReport:
    """One NLopt stage of a tuning: algorithm, stage (its 1-based place in the chain),
    start (0, or k for the k-th start of a multistart stage), status, evaluations,
    best_cost (None if none)."""

    def __init__(self, stage: Any):
        # stage: the library's tuning::StageReport (_formtune.StageReport).
        self.algorithm: str = stage.algorithm
        self.stage: int = stage.stage
        self.start: int = stage.start
        self.status: str = stage.status
        self.evaluations: int = stage.evaluations
        self.best_cost: Optional[float] = _finite_or_none(stage.best_cost)

    def __repr__(self) -> str:
        return (f"StageReport({self.algorithm}, {self.status}, {self.evaluations} evaluations, "
                f"best {self.best_cost})")


class CascadeTuning:
    """The tuning of one cascade (the library's tuning::TuningResult): the
    numbers of one entry of ``tune --json``'s "results".

    Attributes:
        controller: the cascade.
        status: "ok", "interrupted", "failed" (no point succeeded) or
            "nothing to tune"; message: "" when ok, else what happened.
        gains: the tuned gains, ready for a scenario's controller.gains: name
            -> float (a shared gain) or list (per component); {} when nothing
            was found.
        cost: {"initial": float or None, "final": float or None}.
        ise: per scenario label, the tuned ISE dict ("d1" … "theta").
        initial_ise: the same with the scenarios' own gains.
        evaluations, max_evaluations: simulated gain vectors and the budget.
        failed_evaluations: per failure kind, how many evaluations failed.
        stages: list of StageReport.
        variables: the tuned values' names ("k1", "kV_u", ...).
        seconds: wall time; interrupted: stopped before the end.
    """

    def __init__(self, run: Any, index: int, result: Any):
        # result: the library's tuning::TuningResult (_formtune.TuningResult),
        # the index-th of the run's (_formtune.TuningRun). Dicts keyed by
        # name are in the order of ``tune --json`` (sorted by name).
        self._run = run
        self._index = index
        self.controller: str = result.controller
        self.status: str = result.status
        self.message: str = result.message
        self.gains: dict = dict(sorted(result.gains.items()))
        initial, best = result.initial, result.best
        self.cost: dict = {"final": best.cost if result.found else None,
                           "initial": initial.cost if initial.ok else None}
        self.ise: dict = _ise_by_label(run.scenarios, best) if result.found else {}
        self.initial_ise: dict = _ise_by_label(run.scenarios, initial) if initial.ok else {}
        self.evaluations: int = result.evaluations
        self.max_evaluations: int = result.max_evaluations
        self.failed_evaluations: dict = dict(sorted(result.failures.items()))
        self.stages: list[StageReport] = [StageReport(s) for s in result.stages]
        self.variables: list[str] = list(result.variables)
        self.seconds: float = result.seconds
        self.interrupted: bool = result.interrupted

    def to_json(self) -> dict:
        """This result as in ``formtune tune --json`` (without "history"), from the
        program's JSON writer."""
        return self._run.result_json(self._index)

    def __repr__(self) -> str:
        return (f"CascadeTuning({self.controller}, {self.status}, cost {self.cost['initial']} -> "
                f"{self.cost['final']}, gains {self.gains})")


class TuningResult:
    """The result of :func:`tune` (the library's results, one per cascade): the
    numbers of ``tune --json``'s object.

    Attributes:
        results: one CascadeTuning per tuned cascade, in the problem's order.
        ranking: controller names by tuned cost, best first.
        scenarios: the scenario labels (keys of each result's ise).
        interrupted: the run was stopped (callback returned False, or Ctrl-C);
            the results hold the best so far.
        stopped_by: None, "callback" or "KeyboardInterrupt".
        untuned: cascades not reached because the run was stopped.
    """

    def __init__(self, run: Any):
        # run: the problem's labels and the library's results (_formtune.TuningRun).
        self._run = run
        self.results: list[CascadeTuning] = [CascadeTuning(run, i, r)
                                             for i, r in enumerate(run.results)]
        self.ranking: list[str] = list(run.ranking)
        self.scenarios: list[str] = list(run.scenarios)
        self.interrupted: bool = run.interrupted
        self.stopped_by: Optional[str] = run.stopped_by
        self.untuned: list[str] = list(run.untuned)
        self.source: str = run.source

    def __getitem__(self, controller: str) -> CascadeTuning:
        """The result of one cascade, by name."""
        for r in self.results:
            if r.controller == controller:
                return r
        raise KeyError(controller)

    @property
    def best(self) -> CascadeTuning:
        """The best-ranked cascade's result."""
        return self[self.ranking[0]]

    def to_json(self) -> dict:
        """The object ``formtune tune --json`` prints: "results" (without "history"), "ranking", ...
        (the program's JSON writer)."""
        return self._run.to_json()

    def __repr__(self) -> str:
        return f"TuningResult(ranking={self.ranking}, interrupted={self.interrupted})"


def tune(problem: Union[PathLike, Mapping], threads: Optional[int] = None,
         max_evaluations: Optional[int] = None,
         callback: Optional[Callable[[dict], Any]] = None) -> TuningResult:
    """Tune gains, as ``formtune tune PROBLEM --json`` (docs/tuning.md).

    Args:
        problem: a tuning file path (scenario paths relative to the file), or a
            dict with exactly the tuning-file keys (docs/formats.md §2). In a
            dict, each ``scenarios`` entry names a preset or a path relative to
            the current directory, or holds a scenario dict inline:
            ``{"scenario": {...scenario keys...}, "weight": 1, "name": "fast"}``.
        threads: replaces optimizer.threads (results do not depend on it).
        max_evaluations: replaces optimizer.max_evaluations.
        callback: called after every evaluation with a record dict:
            controller, cascade_index, evaluation (0-based), stage, algorithm,
            values (tuned value name -> value, or None for the scenarios' own
            gains when the search space cannot represent them), cost, ok,
            failure (None or the failure kind), failure_message, best_cost
            (None until one succeeded), max_evaluations, elapsed_s, steps.
            Returning False stops the run and keeps the best so far; an
            exception raised by it stops the run and propagates.

    No history file is written (the evaluations reach ``callback``), so none
    is replaced; for a history to keep or resume, run ``formtune tune``.

    Returns:
        A TuningResult. A failed simulation inside the tuning gets the
        documented penalty (docs/tuning.md), never an exception. Ctrl-C stops
        the run like a callback returning False: the result is returned,
        marked interrupted, and KeyboardInterrupt is not raised.

    Raises:
        InputError: bad problem or argument.
    """
    return TuningResult(_formtune.tune(problem, threads, max_evaluations, callback))


_LOG_COLUMNS = ("t", "u_ref", "w_ref", "u", "w")
_MIN_LOG_SAMPLES = 10


def _column(log: Any, name: str, label: str) -> _np.ndarray:
    try:
        present = name in log
    except TypeError:
        present = False
    if not present:
        raise InputError(f"{label}: {name}: required column is missing "
                         f"(expected {', '.join(_LOG_COLUMNS)})")
    raw = log[name]
    if hasattr(raw, "to_numpy"):  # a pandas Series
        raw = raw.to_numpy()
    try:
        values = _np.asarray(raw, dtype=_np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{label}: {name}: expected a 1-D array of numbers, "
                         f"got a Python '{type(raw).__name__}'") from None
    if values.ndim != 1:
        raise InputError(f"{label}: {name}: expected a 1-D array of numbers, "
                         f"got an array of shape {values.shape}")
    bad = _np.flatnonzero(~_np.isfinite(values))
    if bad.size:
        raise InputError(f"{label}: {name}[{bad[0]}]: expected a finite number, got {values[bad[0]]!r}")
    return values


def _log_argument(log: Any, label: str) -> Union[str, tuple]:
    """A path, or a mapping of arrays checked as the CSV reader checks a file (docs/formats.md §4)."""
    if isinstance(log, (str, _os.PathLike)):
        return _os.fspath(log)
    if not (isinstance(log, _Mapping) or (hasattr(log, "__getitem__") and hasattr(log, "columns"))):
        raise InputError(f"{label}: expected a log file path or a mapping of arrays "
                         f"{', '.join(_LOG_COLUMNS)}, got a Python '{type(log).__name__}'")
    columns = [_column(log, name, label) for name in _LOG_COLUMNS]
    n = columns[0].size
    for name, values in zip(_LOG_COLUMNS[1:], columns[1:]):
        if values.size != n:
            raise InputError(f"{label}: {name}: expected {n} values (as many as t), got {values.size}")
    if n < _MIN_LOG_SAMPLES:
        raise InputError(f"{label}: too few samples: {n} rows, need at least {_MIN_LOG_SAMPLES}")
    t = columns[0]
    steps = _np.flatnonzero(~(_np.diff(t) > 0))
    if steps.size:
        k = int(steps[0]) + 1
        raise InputError(f"{label}: t[{k}]: time must be strictly increasing, "
                         f"got {t[k]!r} after {t[k - 1]!r}")
    return (label, *columns)


def _log_list(logs: Any, name: str) -> list:
    if logs is None:
        return []
    if isinstance(logs, (str, _os.PathLike, _Mapping)) or hasattr(logs, "columns"):
        logs = [logs]
    try:
        items = list(logs)
    except TypeError:
        raise InputError(f"formtune.identify: {name}: expected a log, or a list of logs "
                         f"(paths or mappings of arrays), got a Python '{type(logs).__name__}'") from None
    return [_log_argument(item, f"{name}[{i}]") for i, item in enumerate(items)]


def _channel(c: Any) -> dict:
    """An identification::ChannelFit as ``identify --json`` writes it."""
    return {"max_abs": c.max_abs, "mean": c.mean, "nrmse": c.nrmse_pct, "outliers": c.outliers,
            "rms": c.rms}


def _whiteness(w: Any) -> dict:
    return {"autocorrelation": list(w.autocorrelation), "lag_p_values": list(w.lag_p_values),
            "lags_outside_band": w.lags_outside_band,
            "ljung_box": {"p_value": w.p_value, "q": w.ljung_box_q},
            "rejected_lags": list(w.rejected_lags), "white": w.white}


def _adequacy(a: Any) -> dict:
    """An identification::Adequacy as ``identify --json`` writes it."""
    cross = [{"command": c.command, "max_abs": c.max_abs, "max_lag": c.max_lag,
              "p_value": c.p_value, "residual": c.residual, "statistic": c.statistic,
              "uncorrelated": c.uncorrelated, "values": list(c.values)} for c in a.cross]
    return {"alpha": a.alpha, "band": a.band, "cross_correlation": cross,
            "holm": {"channel": a.p_value_channel, "hypotheses": a.hypotheses,
                     "lag": a.p_value_lag, "p_value": a.p_value},
            "lags": a.lags,
            "ljung_box": {"u": {"dof": a.lags, "p_value": a.u.p_value, "q": a.u.ljung_box_q},
                          "w": {"dof": a.lags, "p_value": a.w.p_value, "q": a.w.ljung_box_q}},
            "samples": a.samples, "u": _whiteness(a.u),
            "uncorrelated_with_commands": a.uncorrelated_with_commands, "w": _whiteness(a.w),
            "white": a.white}


def _fit_dict(q: Any) -> dict:
    """An identification::FitQuality as ``identify --json`` writes it ("fit", "validation")."""
    logs = [{"adequacy": _adequacy(log.adequacy), "file": log.source, "samples": len(log.t_s),
             "u_nrmse": log.u.nrmse_pct, "w_nrmse": log.w.nrmse_pct} for log in q.logs]
    return {"adequacy": _adequacy(q.adequacy), "files": list(q.files), "logs": logs,
            "samples": q.samples, "u": _channel(q.u), "u_nrmse": q.u.nrmse_pct,
            "w": _channel(q.w), "w_nrmse": q.w.nrmse_pct}


def _log_series(q: Any) -> dict:
    """Per log of an identification::FitQuality: that log's fit and its series."""
    def fit(c: Any) -> dict:
        return {"nrmse": c.nrmse_pct, "rms": c.rms, "mean": c.mean, "max_abs": c.max_abs,
                "outliers": c.outliers}
    return {log.source: {"u_fit": fit(log.u), "w_fit": fit(log.w),
                         "initial_state": log.initial_state, "t": log.t_s, "u_ref": log.u_ref,
                         "w_ref": log.w_ref, "u": log.u_measured, "w": log.w_measured,
                         "u_sim": log.u_simulated, "w_sim": log.w_simulated}
            for log in q.logs}


class IdentificationResult:
    """The result of :func:`identify` (the library's identification report): the
    numbers of ``identify --json``'s object.

    Attributes:
        phi: ndarray (6,) float64, the estimate of phi1 … phi6 (docs/model.md §1).
        std_error: list of 6 floats, None where the data do not determine the parameter.
        covariance: ndarray (6, 6); rows and columns of fixed or undetermined
            parameters are 0.
        intervals: list of 6 (low, high) 95% intervals, or None.
        correlation: 6 × 6 nested list, None where undefined.
        unidentifiable: parameter names the data cannot determine (held) or barely determine.
        reasons: name -> why.
        fixed: names held by ``fix``.
        fit: fit quality over the fitting logs: {"u_nrmse", "w_nrmse" (percent or None),
            "u", "w" (rms, mean, max_abs, outliers, nrmse), "samples", "files"}.
        validation: the same on the validation logs, or None.
        logs: per fitting log label: {"u_fit", "w_fit" (that log's quality),
            "initial_state", and float64 arrays "t", "u_ref", "w_ref", "u",
            "w", "u_sim", "w_sim" (measured and simulated velocities)}.
        validation_logs: the same for the validation logs, or None.
        noise: {"u", "w"} noise estimates; residual_variance; samples; files;
        method; loss ({"type", "scale"}); equation_error_phi (ndarray (6,));
        solver (stages); status ("ok" or "interrupted": stopped by Ctrl-C, the
        best estimate so far), message ("" when ok), interrupted (status == "interrupted");
        delay_s, delay: the command dead time and how it was found.
        to_json() has every key of ``identify --json`` (also "honest", "adequacy").
    """

    def __init__(self, report: Any):
        # report: the library's identification::IdentificationReport
        # (_formtune.IdentificationReport). The dicts that mirror ``identify
        # --json`` objects (fit, validation, loss, reasons, solver, delay) have
        # its keys in its order (sorted).
        self._report = report
        self.phi = report.phi
        self.std_error: list = list(report.std_error)
        self.covariance = report.covariance
        self.intervals: list = [None if ci is None else (ci[0], ci[1]) for ci in report.ci95]
        self.correlation: list = [list(row) for row in report.correlation]
        self.unidentifiable: list[str] = list(report.unidentifiable)
        self.reasons: dict = dict(sorted(dict(report.reasons).items()))
        self.fixed: list[str] = [name for name, held in zip(PHI_NAMES, report.fixed) if held]
        self.fit: dict = _fit_dict(report.fit)
        self.validation: Optional[dict] = (None if report.validation is None
                                           else _fit_dict(report.validation))
        self.logs: dict = _log_series(report.fit)
        self.validation_logs: Optional[dict] = (None if report.validation is None
                                                else _log_series(report.validation))
        self.noise: dict = {"u": report.noise_u, "w": report.noise_w}
        self.residual_variance: float = report.residual_variance
        self.samples: int = report.samples
        self.files: list[str] = list(report.fit.files)
        self.method: str = report.method
        self.loss: dict = {"scale": None if report.loss == "none" else report.loss_scale,
                           "type": report.loss}
        self.equation_error_phi = report.equation_error_phi
        self.solver: list = [{"final_cost": s.final_cost, "initial_cost": s.initial_cost,
                              "iterations": s.iterations, "stage": s.name,
                              "termination": s.termination, "time_s": s.time_s}
                             for s in report.stages]
        self.status: str = report.status
        self.message: str = report.message
        self.interrupted: bool = report.interrupted
        #: The command dead time [s] (None: not modelled); delay: how it was found.
        self.delay_s: Optional[float] = report.delay_s
        self.delay: Optional[dict] = None if report.delay_s is None else {
            "at_bound": report.delay_at_bound,
            "ci95": None if report.delay_ci95 is None else list(report.delay_ci95),
            "estimated": report.delay_estimated,
            "std_error": report.delay_std_error,
        }
        self._robot_yaml: str = report.robot_yaml()

    def save(self, path: PathLike) -> None:
        """Write the identified-robot file (docs/formats.md §5), as ``identify --out``.

        A scenario's phi and a tuning problem's ``robust: {from: PATH}`` read it.
        Written to a temporary file beside ``path`` and renamed into place.

        Raises:
            RunFailure: the fit was interrupted (Ctrl-C): its best estimate so
                far would read like a finished identification wherever the
                file is used, so it is not written (as ``identify --out``).
        """
        if self.interrupted:
            raise RunFailure(f"{_os.fspath(path)}: not written: the fit was interrupted "
                             "(robot_yaml() has the best estimate so far)")
        _formtune.save_text(_os.fspath(path), self._robot_yaml)

    def robot_yaml(self) -> str:
        """The identified-robot file's text."""
        return self._robot_yaml

    def to_json(self) -> dict:
        """The object ``formtune identify --json`` prints ("out" is None), from the
        program's JSON writer."""
        return self._report.to_json()

    def __repr__(self) -> str:
        phi = ", ".join(f"{v:.6g}" for v in self.phi)
        return f"IdentificationResult(phi=[{phi}], unidentifiable={self.unidentifiable})"


def identify(logs: Any, validate: Any = None, method: str = "output-error",
             loss: Optional[str] = None, fix: Optional[Mapping[str, float]] = None,
             loss_scale: Optional[float] = None, segment: Optional[float] = None,
             max_iterations: Optional[int] = None,
             delay: Union[None, str, float] = None) -> IdentificationResult:
    """Identify phi from logs, as ``formtune identify LOGS --json`` (docs/identification.md).

    Args:
        logs: one log or a list of logs, fitted together (phi shared, one
            initial state each). A log is a CSV path (docs/formats.md §4) or a
            mapping (dict, pandas DataFrame) of 1-D arrays "t", "u_ref",
            "w_ref", "u", "w" of equal length (other keys ignored), checked
            like a file: finite numbers, t strictly increasing, at least 10
            samples. A mapping is named "logs[i]" in messages and results.
        validate: logs to report the fit on, not fitted (same forms).
        method: "output-error" (default) or "equation-error".
        loss: None or "none", "huber", "cauchy" (robust loss).
        fix: parameters to hold, e.g. {"phi3": 0.0}.
        loss_scale: robust-loss scale in noise standard deviations.
        segment: output error: multiple-shooting segment length [s] (default 5).
        max_iterations: per solver stage (default 100).
        delay: the command dead time: None (none modelled), "auto" (estimated
            with phi, output error only) or seconds (held), as --delay.
            (To fit a time range, slice the arrays: --fit-range has no
            argument here.)

    Returns:
        An IdentificationResult; .save(path) writes the identified-robot file.
        Ctrl-C stops the fit: the best estimate so far is returned, marked
        interrupted.

    Raises:
        InputError: a bad log, option or argument.
    """
    if fix is None:
        fix = {}
    if not isinstance(fix, _Mapping):
        raise InputError(f"formtune.identify: fix: expected a mapping like {{'phi3': 0.0}}, "
                         f"got a Python '{type(fix).__name__}'")
    fixed = {}
    for name, value in fix.items():
        fixed[str(name)] = _float(value, "formtune.identify", f"fix.{name}")
    if not isinstance(method, str):
        raise InputError(f"formtune.identify: method: expected 'output-error' or 'equation-error', got {method!r}")
    if loss is None:
        loss = "none"
    if not isinstance(loss, str):
        raise InputError(f"formtune.identify: loss: expected None, 'none', 'huber' or 'cauchy', got {loss!r}")
    fitting = _log_list(logs, "logs")
    if not fitting:
        raise InputError("formtune.identify: logs: expected at least one log")
    report = _formtune.identify(fitting, _log_list(validate, "validate"), method, loss,
                                loss_scale, fixed, segment, max_iterations, delay)
    return IdentificationResult(report)


def _shown(value: Any) -> str:
    """repr(value) for a message: bounded, and for an int too long to print, what it is."""
    try:
        text = repr(value)
    except ValueError:  # an int of more than sys.get_int_max_str_digits() digits
        return f"an int of {value.bit_length()} bits"
    return text if len(text) <= 60 else text[:57] + "..."


def _float(value: Any, function: str, name: str) -> float:
    """A number argument as a float, or InputError naming it (a bool, a str, an int beyond a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, _np.integer, _np.floating)):
        raise InputError(f"{function}: {name}: expected a number, got {_shown(value)}")
    try:
        return float(value)
    except OverflowError:
        raise InputError(f"{function}: {name}: expected a number a float can hold, got {_shown(value)}") from None


def _number(value: Any, name: str) -> float:
    return _float(value, "formtune.excite", name)


def excite(phi: Union[str, Sequence[float], None] = "paper", *, signal: str = "prbs",
           duration: Optional[float] = None, rate: float = 50.0, u_max: float = 0.5,
           w_max: float = 1.0, hold: float = 1.0, f0: float = 0.02, f1: float = 1.0,
           noise_u: float = 0.0, noise_w: float = 0.0, seed: int = 1,
           initial: Sequence[float] = (0.0, 0.0), replay: Optional[PathLike] = None,
           robot: Optional[PathLike] = None,
           scenario: Union[PathLike, Mapping, None] = None) -> dict:
    """A synthetic identification log from the model, as ``formtune excite`` (docs/identification.md).

    Args:
        phi: the robot: a named set ("paper", "pioneer3dx-laser", "pioneer3dx",
            "pioneer2-pc") or 6 numbers. Ignored when robot or scenario is given.
        signal: "steps", "prbs" (default) or "chirp"; replay: instead, a
            command file (columns t, u_ref, w_ref) replayed at its own times.
        duration: length [s] (default 120; replay: the whole file).
        rate: log rate [Hz]; u_max, w_max: command ranges (u_ref in
            [-0.2 u_max, u_max], w_ref in [-w_max, w_max]); hold: time per
            level (steps) or twice the PRBS clock [s]; f0, f1: chirp band [Hz].
        noise_u, noise_w: standard deviations of the measurement noise.
        seed: a whole number in [0, 2**64 - 1]; same seed, same log.
        initial: (u, w) at the first sample.
        robot: take phi from an identified-robot file; scenario: from a
            scenario's robot.phi (path, preset or dict).

    Returns:
        A dict of float64 arrays of shape (n,): "t", "u_ref", "w_ref", "u",
        "w" -- the columns ``excite --out`` writes, equal to them to the last
        digit; pass it to identify() or write_log().
    """
    if robot is not None:
        phi_values = list(_formtune.robot_phi(_os.fspath(robot)))
    elif scenario is not None:
        phi_values = list(_formtune.scenario_phi(scenario))
    elif isinstance(phi, str):
        phi_values = list(_formtune.phi_set(phi))
    else:
        try:
            phi_values = [_number(v, f"phi[{i}]") for i, v in enumerate(phi)]
        except TypeError:
            raise InputError(f"formtune.excite: phi: expected a name or 6 numbers, got {phi!r}") from None
        if len(phi_values) != 6:
            raise InputError(f"formtune.excite: phi: expected 6 numbers, got {len(phi_values)}")
    numbers = {"rate": rate, "u_max": u_max, "w_max": w_max, "hold": hold, "f0": f0, "f1": f1,
               "noise_u": noise_u, "noise_w": noise_w}
    numbers = {k: _number(v, k) for k, v in numbers.items()}
    numbers["duration"] = None if duration is None else _number(duration, "duration")
    initial_values = [_number(v, f"initial[{i}]") for i, v in enumerate(initial)]
    if len(initial_values) != 2:
        raise InputError(f"formtune.excite: initial: expected 2 numbers (u, w), got {len(initial_values)}")
    if not isinstance(signal, str):
        raise InputError(f"formtune.excite: signal: expected 'steps', 'prbs' or 'chirp', got {signal!r}")
    return _formtune.excite(phi_values, signal, None if replay is None else _os.fspath(replay),
                            numbers, seed, initial_values)


def read_log(path: PathLike) -> dict:
    """Read an identification log (docs/formats.md §4) as a dict of float64 arrays t, u_ref, w_ref, u, w."""
    return _formtune.read_log(_os.fspath(path))


def write_log(path: PathLike, log: Any, comments: Iterable[str] = ()) -> None:
    """Write a log (a mapping of arrays t, u_ref, w_ref, u, w) in the docs/formats.md §4 format.

    Each comment becomes a "# " line above the header. Numbers round-trip
    exactly; the file is written beside its place and renamed into it.
    """
    _formtune.write_log(_os.fspath(path), _log_argument(log, "log"), [str(c) for c in comments])


if hasattr(_formtune, "SampledController"):  # built with the sampled controller and plant
    SampledController = _formtune.SampledController
    SampledPlant = _formtune.SampledPlant
    __all__ += ["SampledController", "SampledPlant"]

# `from __future__ import annotations` binds the name "annotations": not API.
del annotations
