"""formtune.simulate against `formtune simulate --json` on the same input."""

import copy
import csv
import json
import math
import threading
import os
import signal
import time

import numpy as np
import pytest

import formtune
from conftest import write_yaml


def short_scenario(**changes):
    """paper-exp1 shortened to 10 s, with nested changes {"a.b": value}."""
    s = formtune.scenario_dict("paper-exp1")
    s["simulation"]["duration"] = 10
    for path, value in changes.items():
        node = s
        keys = path.split(".")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    return s


def test_preset_equals_program(program):
    for preset, controller in [("paper-exp1", None), ("paper-exp2", "smc-di")]:
        args = ["simulate", preset] + (["--controller", controller] if controller else [])
        expected = program.json(*args)
        result = formtune.simulate(preset, controller=controller)
        assert result.ok and result.status == "ok" and result.message == ""
        assert result.to_json() == expected  # every number to the last digit
        assert result.source == f"{preset} (preset)"


@pytest.mark.parametrize("changes", [
    {},
    {"reference.type": "lemniscate", "reference.radius": 4.0, "reference.rate": 0.05},
    {"reference": {"type": "line", "start": [10, 0], "direction": [1, 2], "speed": 0.1,
                   "d1": 2.0, "d2": 2.0, "beta": 1.0471975511965976}},
    {"simulation.sample_time": 0.1, "controller.name": "smc-smcv"},
    {"simulation.sample_time": 0.05, "controller.gains.switch": "sign"},
    {"robot.saturation": {"u_max": 0.3, "w_max": 0.5}, "controller.name": "pd-di"},
    {"disturbance": {"time": 4.05, "factor": [2, 1.5, 1, 1, 1, 3]}, "controller.name": "smc"},
    {"reference.theta": 0.3, "robot.phi_model": [0.3, 0.3, 0.0, 1.0, 0.0, 1.0]},
])
def test_dict_and_path_forms_equal_program(program, tmp_path, changes):
    scenario = short_scenario(**changes)
    path = write_yaml(tmp_path / "scenario.yaml", scenario)
    expected = program.json("simulate", path)
    from_dict = formtune.simulate(scenario)
    from_path = formtune.simulate(path)
    assert from_dict.to_json() == expected
    assert from_path.to_json() == expected
    assert from_dict.source == "<dict>" and from_path.source == str(path)


def circle_rows(spacing_s, duration_s):
    """The paper's circle sampled every spacing_s over [0, duration_s], as numpy arrays."""
    t = np.arange(0.0, duration_s + 0.5 * spacing_s, spacing_s)
    return t, 1 + 10 * np.cos(0.01 * t), 1 + 10 * np.sin(0.01 * t)


@pytest.mark.parametrize("sampled", [False, True])
def test_waypoints_from_arrays_give_the_circle_and_equal_the_program(program, tmp_path, sampled):
    # docs/formats.md §1: the waypoint rows as numpy arrays, without a file.
    # Sampled from the paper's circle once a second they give the circle's
    # ISE to 1e-6 relative (docs/model.md §3.7), and the same rows in a file
    # give the program's numbers to the last digit.
    changes = {"simulation.sample_time": 0.1} if sampled else {
        "simulation.rtol": 1e-9, "simulation.atol": 1e-12}
    circle = short_scenario(**changes)
    t, x, y = circle_rows(1.0, 10.0)
    scenario = copy.deepcopy(circle)
    scenario["reference"] = {"type": "waypoints", "t": t, "x": x, "y": y,
                             "d1": 2.0, "d2": 2.0, "beta": 1.0471975511965976}
    from_arrays = formtune.simulate(scenario)
    analytic = formtune.simulate(circle)
    assert from_arrays.ok, from_arrays.message
    for name, value in analytic.ise.items():
        assert from_arrays.ise[name] == pytest.approx(value, rel=1e-6), name
    with open(tmp_path / "circle.csv", "w") as f:
        f.write("t,x,y\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t, x, y)))
    in_file = copy.deepcopy(scenario)
    in_file["reference"] = {"type": "waypoints", "file": "circle.csv",
                            "d1": 2.0, "d2": 2.0, "beta": 1.0471975511965976}
    path = write_yaml(tmp_path / "scenario.yaml", in_file)
    assert from_arrays.to_json() == program.json("simulate", path)


def test_bad_waypoint_arrays_are_refused_naming_the_key_and_row():
    t, x, y = circle_rows(1.0, 10.0)
    t[3] = t[2]
    scenario = short_scenario()
    scenario["reference"] = {"type": "waypoints", "t": t, "x": x, "y": y,
                             "d1": 2.0, "d2": 2.0, "beta": 1.0}
    with pytest.raises(formtune.InputError, match=r"reference: row 3 \(t\): time must be "
                                                  r"strictly increasing, got 2 after 2"):
        formtune.simulate(scenario)
    scenario["reference"]["t"] = np.arange(0.0, 5.5, 1.0)  # ends before the 10 s run
    scenario["reference"]["x"] = x[:6]
    scenario["reference"]["y"] = y[:6]
    with pytest.raises(formtune.InputError, match=r"simulation.duration: the run \[0, 10\] s "
                                                  r"must lie within the waypoints' time span"):
        formtune.simulate(scenario)


def test_values_in_other_units_are_warned_about_before_the_run():
    # The program's plausibility warnings (a in cm, psi in degrees) as
    # UserWarnings naming the source; the run still happens.
    scenario = short_scenario(**{"robot.a": 20.0})
    scenario["initial"][0]["psi"] = 90.0
    with pytest.warns(UserWarning) as caught:
        result = formtune.simulate(scenario)
    messages = [str(w.message) for w in caught]
    assert "<dict>: robot.a: 20 m from the axle to the point of interest (a length in cm " \
           "instead of m?)" in messages
    assert any(m.startswith("<dict>: initial[0].psi: 90 rad, more than 2 pi") for m in messages)
    assert result.source == "<dict>" and result.final["t"] > 0  # it ran
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        formtune.simulate(short_scenario())  # the paper's scenario: no warning


def test_result_shapes_and_types():
    r = formtune.simulate(short_scenario())
    for metric in (r.ise, r.iae, r.itae):
        assert list(metric) == list(formtune.FORMATION_NAMES)
        assert all(isinstance(v, float) and math.isfinite(v) for v in metric.values())
    assert isinstance(r.effort, float) and r.effort > 0
    assert r.final["q"].shape == (6,) and r.final["q"].dtype == np.float64
    assert r.final["robots"].shape == (3, 5) and r.final["robots"].dtype == np.float64
    assert r.final["t"] == 10.0
    assert r.steps > 0 and r.rhs_evaluations >= r.steps and r.restarts >= 1
    assert r.trace is None
    assert r.controller == "pd-smcv" and r.mode == "continuous"


@pytest.mark.parametrize("changes", [{}, {"simulation.sample_time": 0.1, "controller.name": "smc-di"}])
def test_attributes_agree_with_the_json_writer(changes):
    # The attributes are read from the library's result, to_json() is the
    # program's JSON writer on the same result: they hold the same numbers.
    r = formtune.simulate(short_scenario(**changes))
    j = r.to_json()
    for name in ("ise", "iae", "itae"):
        assert getattr(r, name) == j[name] and list(getattr(r, name)) == list(formtune.FORMATION_NAMES)
    assert r.effort == j["effort"] and r.final["t"] == j["final"]["t"]
    assert r.final["q"].tolist() == j["final"]["q"]
    assert r.final["robots"].tolist() == j["final"]["robots"]
    assert json.dumps(r.solver) == json.dumps(j["solver"])
    assert (r.controller, r.status, r.mode) == (j["controller"], j["status"], j["mode"])
    assert r.final["q"].flags["C_CONTIGUOUS"] and r.final["robots"].flags["C_CONTIGUOUS"]
    failed = formtune.simulate(short_scenario(initial=[{"x": 0.0, "y": 0.0, "psi": 0.0},
                                                       {"x": 1.0, "y": 0.0, "psi": 0.0},
                                                       {"x": 2.0, "y": 0.0, "psi": 0.0}]))
    j = failed.to_json()
    assert (failed.failure_time, failed.message, failed.status) == (j["t"], j["message"], j["status"])
    assert json.dumps(failed.solver) == json.dumps(j["solver"])


def read_trace_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=np.float64)
    return header, body


@pytest.mark.parametrize("sampled", [False, True])
def test_trace_equals_program_csv(program, tmp_path, sampled):
    scenario = short_scenario(**({"simulation.sample_time": 0.1} if sampled else {}))
    path = write_yaml(tmp_path / "scenario.yaml", scenario)
    csv_path = tmp_path / "trace.csv"
    status, out, err = program.run("simulate", path, "--trace", csv_path, "--trace-interval", 0.25, "--json")
    assert status == 0, err
    header, body = read_trace_csv(csv_path)
    r = formtune.simulate(scenario, trace=True, trace_interval=0.25)
    assert list(r.trace) == header
    for k, name in enumerate(header):
        column = r.trace[name]
        assert column.dtype == np.float64 and column.shape == (body.shape[0],)
        # The CSV holds 10 significant digits: agreement to 5e-10 relative.
        np.testing.assert_allclose(column, body[:, k], rtol=6e-10, atol=1e-300, err_msg=name)
    assert r.to_json() == json.loads(out)
    # Recording a trace does not change the result (the step sequence is the same).
    assert formtune.simulate(scenario).to_json() == r.to_json()


def test_numerical_failure_is_a_status(program, tmp_path):
    # Three collinear robots: the formation is degenerate at t = 0.
    scenario = short_scenario(initial=[{"x": 0.0, "y": 0.0, "psi": 0.0}, {"x": 1.0, "y": 0.0, "psi": 0.0},
                                       {"x": 2.0, "y": 0.0, "psi": 0.0}])
    path = write_yaml(tmp_path / "scenario.yaml", scenario)
    status, out, err = program.run("simulate", path, "--json")
    assert status == 1
    r = formtune.simulate(scenario)
    assert r.to_json() == json.loads(out)
    assert not r.ok and r.status == "degenerate_formation"
    assert err.strip() == f"formtune: run failed: pd-smcv: {r.message}"
    assert r.failure_time == 0.0
    assert r.ise is None and r.effort is None and r.final is None


def test_numpy_values_in_dicts():
    plain = short_scenario()
    with_numpy = copy.deepcopy(plain)
    with_numpy["robot"]["phi"] = np.array(plain["robot"]["phi"])
    with_numpy["robot"]["a"] = np.float32(0.25)
    plain["robot"]["a"] = float(np.float32(0.25))
    with_numpy["simulation"]["duration"] = np.int64(10)
    assert formtune.simulate(with_numpy).to_json() == formtune.simulate(plain).to_json()


def bad(path_changes=None, remove=None):
    s = short_scenario(**(path_changes or {}))
    if remove:
        node = s
        keys = remove.split(".")
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]
    return s


BAD_SCENARIOS = {
    "unknown key": bad({"robot.colour": "red"}),
    "unknown top-level key": bad({"extra": 1}),
    "missing key": bad(remove="reference.radius"),
    "null value": bad({"reference.radius": None}),
    "wrong type": bad({"robot.a": "wide"}),
    "bool for a number": bad({"simulation.duration": True}),
    "mapping for a number": bad({"reference.rate": {"value": 1}}),
    "list of the wrong length": bad({"robot.phi": [0.4, 0.3, 0.0, 1.0, 0.0]}),
    "gain list of the wrong length": bad({"controller.gains.kV": [1.0, 2.0, 3.0]}),
    "non-finite number": bad({"robot.a": float("nan")}),
    "infinite number": bad({"initial": [{"x": float("inf"), "y": 0.0, "psi": 0.0}] * 3}),
    "out of range": bad({"reference.beta": 3.5}),
    "negative gain": bad({"controller.gains.k1": [1, 1, 2, 5, 1, -1]}),
    "phi1 not positive": bad({"robot.phi": [0.0, 0.3, 0.0, 1.0, 0.0, 1.0]}),
    "unknown controller": bad({"controller.name": "pid"}),
    "unknown switch": bad({"controller.gains.switch": "step"}),
    "sign in continuous mode": bad({"controller.gains.switch": "sign"}),
    "duration not a whole number of samples": bad({"simulation.sample_time": 0.3}),
    "two robots": bad({"initial": [{"x": 0.0, "y": 0.0, "psi": 0.0}] * 2}),
    "not a mapping": bad({"robot": [1, 2]}),
    "zero rate with tangent": bad({"reference.rate": 0}),
    "bad disturbance factor": bad({"disturbance": {"time": 1, "factor": [1, 1]}}),
}


@pytest.mark.parametrize("name", sorted(BAD_SCENARIOS))
def test_bad_dict_raises_the_programs_message(program, tmp_path, name):
    scenario = BAD_SCENARIOS[name]
    path = write_yaml(tmp_path / "bad.yaml", scenario)
    expected = program.input_error("simulate", path).replace(str(path), "<dict>", 1)
    with pytest.raises(formtune.InputError) as error:
        formtune.simulate(scenario)
    assert str(error.value) == expected
    assert str(error.value).startswith("<dict>: ")
    with pytest.raises(formtune.InputError) as from_path:
        formtune.simulate(path)
    assert str(from_path.value) == expected.replace("<dict>", str(path), 1)


def test_bad_input_names_the_key():
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot\.a: expected a number > 0, got '-0\.2'$"):
        formtune.simulate(bad({"robot.a": -0.2}))
    with pytest.raises(formtune.InputError, match=r"^<dict>: initial\[1\]\.psi: required key is missing$"):
        s = short_scenario()
        del s["initial"][1]["psi"]
        formtune.simulate(s)
    assert issubclass(formtune.InputError, ValueError)


def test_python_only_bad_inputs():
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot\.a: expected a dict, list, str, number, bool or None .*'set'$"):
        formtune.simulate(bad({"robot.a": {0.2}}))
    s = short_scenario()
    s["robot"][3] = 1
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot: expected text keys, got the key 3"):
        formtune.simulate(s)
    with pytest.raises(formtune.InputError, match=r"^formtune\.simulate: scenario: expected a scenario file path"):
        formtune.simulate(42)
    with pytest.raises(formtune.InputError, match=r"^no-such-file\.yaml: no such file, and not a preset \(presets: paper-exp1, paper-exp2\)$"):
        formtune.simulate("no-such-file.yaml")
    with pytest.raises(formtune.InputError, match=r"^formtune\.simulate: controller: expected one of pd, pd-di, pd-smcv, smc, smc-smcv, smc-di, got 'pid'$"):
        formtune.simulate("paper-exp1", controller="pid")
    with pytest.raises(formtune.InputError, match=r"^formtune\.simulate: trace_interval: expected a finite number > 0"):
        formtune.simulate("paper-exp1", trace=True, trace_interval=0.0)


def test_scenario_dict_round_trips():
    assert formtune.scenario_dict("paper-exp2")["disturbance"] == {"time": 50, "factor": 15}
    assert formtune.simulate(formtune.scenario_dict("paper-exp1")).to_json() == \
        formtune.simulate("paper-exp1").to_json()
    assert formtune.presets() == ["paper-exp1", "paper-exp2"]
    assert formtune.CASCADES == ("pd", "pd-di", "pd-smcv", "smc", "smc-smcv", "smc-di")


def test_keyboard_interrupt_stops_a_long_simulation():
    # 100000 s of simulated time takes seconds; Ctrl-C after 0.2 s stops it.
    scenario = short_scenario(**{"simulation.duration": 100000})
    timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        formtune.simulate(scenario)
    timer.join()
    assert time.monotonic() - start < 5.0


def test_help_is_documented():
    for f in (formtune.simulate, formtune.tune, formtune.identify, formtune.excite,
              formtune.SimulationResult, formtune.TuningResult, formtune.IdentificationResult):
        assert f.__doc__ and len(f.__doc__) > 100


def test_simulate_releases_the_gil():
    # While a long simulation runs on another thread, this thread keeps
    # running Python: it could not if the call held the GIL.
    scenario = short_scenario(**{"simulation.duration": 3000})
    results = []
    worker = threading.Thread(target=lambda: results.append(formtune.simulate(scenario)))
    spins = 0
    worker.start()
    time.sleep(0.01)
    while worker.is_alive():
        spins += 1
    worker.join()
    assert results[0].ok and results[0].final["t"] == 3000.0
    assert spins > 10000
    # Concurrent calls give the single-thread result.
    alone = formtune.simulate(short_scenario()).to_json()
    out = []
    threads = [threading.Thread(target=lambda: out.append(formtune.simulate(short_scenario()).to_json()))
               for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == [alone] * 3


@pytest.mark.parametrize("sampled", [False, True])
def test_a_formation_of_n_robots_equals_the_program(program, tmp_path, sampled):
    """reference.shape (docs/model.md §2.7): 5 robots, 10 variables named as the
    program names them, every number equal to `formtune simulate --json`."""
    path = os.path.join(os.environ["FORMTUNE_SOURCE_DIR"], "examples/formations/wedge-5.yaml")
    s = formtune.scenario_dict(path)
    s["simulation"]["duration"] = 10
    if sampled:
        s["simulation"]["sample_time"] = 0.05
    result = formtune.simulate(s, trace=True)
    assert result.ok, result.message
    names = ("rho1", "bx2", "by2", "bx3", "by3", "bx4", "by4", "xc", "yc", "theta")
    assert result.variables == names
    assert tuple(result.ise) == names
    assert result.final["q"].shape == (10,) and result.final["robots"].shape == (5, 5)
    assert "u_ref5" in result.trace and "by4_d" in result.trace
    yaml_path = write_yaml(tmp_path / "wedge.yaml", s)
    assert result.to_json() == program.json("simulate", str(yaml_path))


def test_a_gain_list_of_the_wrong_length_says_2n():
    path = os.path.join(os.environ["FORMTUNE_SOURCE_DIR"], "examples/formations/wedge-5.yaml")
    s = formtune.scenario_dict(path)
    s["controller"]["gains"] = {"k1": [1, 2, 3]}
    with pytest.raises(formtune.InputError, match=r"controller\.gains\.k1: expected a number or "
                                                  r"a list of 10 numbers \(2N for 5 robots\)"):
        formtune.simulate(s)
