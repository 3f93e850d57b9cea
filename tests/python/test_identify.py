"""formtune.identify and formtune.excite against `formtune identify --json` / `formtune excite`."""

import os
import signal
import threading

import numpy as np
import pytest

import formtune

EXCITE = dict(phi="pioneer3dx", noise_u=0.01, noise_w=0.01, seed=7, duration=30.0)
EXCITE_ARGS = ["--phi", "pioneer3dx", "--noise-u", 0.01, "--noise-w", 0.01, "--seed", 7, "--duration", 30]


@pytest.fixture(scope="module")
def logs(tmp_path_factory, program):
    """A fitting and a validation log written by the program."""
    d = tmp_path_factory.mktemp("logs")
    fit, check = d / "run1.csv", d / "check.csv"
    assert program.run("excite", *EXCITE_ARGS, "--out", fit)[0] == 0
    assert program.run("excite", *EXCITE_ARGS[:-4], "--seed", 8, "--duration", 20, "--signal", "chirp",
                       "--out", check)[0] == 0
    return fit, check


def test_excite_equals_program(logs):
    fit, _ = logs
    log = formtune.excite(**EXCITE)
    from_file = formtune.read_log(fit)
    assert list(log) == ["t", "u_ref", "w_ref", "u", "w"]
    for name in log:
        assert log[name].dtype == np.float64 and log[name].shape == (1501,)
        np.testing.assert_array_equal(log[name], from_file[name])  # round-trip digits: exact


def test_excite_other_sources(program, tmp_path, data_dir):
    chirp = formtune.excite(phi=[0.3, 0.25, 0.0, 1.0, 0.0, 1.0], signal="chirp", duration=5, rate=20)
    assert chirp["t"].shape == (101,) and chirp["t"][-1] == 5.0
    same = formtune.excite(scenario="paper-exp1", signal="steps", duration=5)
    assert np.array_equal(same["u"], formtune.excite("paper", signal="steps", duration=5)["u"])
    replay = formtune.excite(replay=data_dir / "mrclam-robot1-commands.csv", duration=10)
    out = tmp_path / "replay.csv"
    assert program.run("excite", "--replay", data_dir / "mrclam-robot1-commands.csv", "--duration", 10,
                       "--out", out)[0] == 0
    expected = formtune.read_log(out)
    for name in expected:
        np.testing.assert_array_equal(replay[name], expected[name])
    with pytest.raises(formtune.InputError, match=r"^formtune\.excite: phi: expected 6 numbers or one of"):
        formtune.excite("pioneer9")
    with pytest.raises(formtune.InputError, match=r"^excitation option rate = -1: must be > 0$"):
        formtune.excite(rate=-1)
    with pytest.raises(formtune.InputError, match=r"^formtune\.excite: signal: expected"):
        formtune.excite(signal="noise")


def comparable(j):
    j = dict(j)
    for key in ("solver", "out", "files"):
        j.pop(key)
    j["fit"] = {k: v for k, v in j["fit"].items() if k != "files"}
    if j["validation"]:
        j["validation"] = {k: v for k, v in j["validation"].items() if k != "files"}
    return j


def test_identify_equals_program(program, logs, tmp_path):
    fit, check = logs
    robot_file = tmp_path / "robot.yaml"
    status, out, err = program.run("identify", fit, "--validate", check, "--json", "--out", robot_file)
    assert status == 0, err
    import json
    expected = json.loads(out)
    result = formtune.identify(fit, validate=[check])
    j = result.to_json()
    assert comparable(j) == comparable(expected)
    assert j["files"] == expected["files"] == [str(fit)]
    assert [s["iterations"] for s in j["solver"]] == [s["iterations"] for s in expected["solver"]]
    # Shapes and types.
    assert result.phi.shape == (6,) and result.phi.dtype == np.float64
    assert result.covariance.shape == (6, 6) and result.covariance.dtype == np.float64
    assert len(result.std_error) == 6 and len(result.intervals) == 6
    assert result.equation_error_phi.shape == (6,)
    np.testing.assert_allclose(result.phi, [0.5338, 0.2168, -0.0134, 0.9560, -0.0843, 1.0590], rtol=0.05, atol=0.02)
    # Per log: that log's fit and its series.
    series = result.logs[str(fit)]
    assert series["u_sim"].shape == series["u"].shape == (1501,)
    assert set(series["u_fit"]) == {"nrmse", "rms", "mean", "max_abs", "outliers"}
    assert list(result.validation_logs) == [str(check)]
    # save() writes what --out writes.
    saved = tmp_path / "saved.yaml"
    result.save(saved)
    assert saved.read_text() == robot_file.read_text()


@pytest.mark.parametrize("options", [{}, {"delay": "auto"}, {"method": "equation-error", "fix": {"phi3": 0.0}}])
def test_attributes_agree_with_the_json_writer(logs, options):
    # The attributes are read from the library's report, to_json() is the
    # program's JSON writer on it: the same numbers, dicts in the JSON's order.
    import json
    fit, check = logs
    r = formtune.identify(fit, validate=[check], **options)
    j = r.to_json()
    for name in ("std_error", "correlation", "unidentifiable", "reasons", "fixed", "fit", "validation",
                 "noise", "residual_variance", "samples", "files", "method", "loss", "solver",
                 "interrupted", "delay_s", "delay"):
        assert json.dumps(getattr(r, name)) == json.dumps(j[name]), name
    assert r.phi.tolist() == j["phi"] and r.equation_error_phi.tolist() == j["equation_error_phi"]
    assert r.covariance.tolist() == j["covariance"] and r.covariance.flags["C_CONTIGUOUS"]
    assert [None if ci is None else list(ci) for ci in r.intervals] == j["ci95"]
    for series, quality in ((r.logs, j["fit"]), (r.validation_logs, j["validation"])):
        assert list(series) == quality["files"]
        for log, entry in zip(series.values(), quality["logs"]):
            assert log["u_fit"]["nrmse"] == entry["u_nrmse"] and log["w_fit"]["nrmse"] == entry["w_nrmse"]
            assert all(log[k].dtype == np.float64 and log[k].shape == (entry["samples"],)
                       for k in ("t", "u_ref", "w_ref", "u", "w", "u_sim", "w_sim"))


def test_dict_logs_equal_path_logs(logs):
    fit, _ = logs
    from_path = formtune.identify(fit, method="equation-error")
    as_dict = formtune.read_log(fit)
    as_dict["extra"] = np.zeros(3)  # other columns are ignored, as in a CSV
    from_dict = formtune.identify([as_dict], method="equation-error")
    assert np.array_equal(from_dict.phi, from_path.phi)
    assert from_dict.std_error == from_path.std_error
    assert from_dict.files == ["logs[0]"]


def test_fix_and_loss(program, logs):
    fit, _ = logs
    expected = program.json("identify", fit, "--fix", "phi3=0", "--loss", "huber")
    result = formtune.identify(fit, fix={"phi3": 0.0}, loss="huber")
    assert comparable(result.to_json()) == comparable(expected)
    assert result.fixed == ["phi3"] and result.phi[2] == 0.0


def short_log(n=50):
    t = np.arange(n) * 0.02
    return {"t": t, "u_ref": np.ones(n), "w_ref": np.zeros(n), "u": np.ones(n), "w": np.zeros(n)}


BAD_LOGS = {
    "missing column": ({k: v for k, v in short_log().items() if k != "w"},
                       r"^logs\[0\]: w: required column is missing \(expected t, u_ref, w_ref, u, w\)$"),
    "length mismatch": ({**short_log(), "u": np.ones(49)}, r"^logs\[0\]: u: expected 50 values \(as many as t\), got 49$"),
    "non-finite": ({**short_log(), "w_ref": np.r_[np.zeros(10), np.nan, np.zeros(39)]},
                   r"^logs\[0\]: w_ref\[10\]: expected a finite number, got nan$"),
    "time not increasing": ({**short_log(), "t": np.r_[np.arange(20) * 0.02, np.arange(30) * 0.02]},
                            r"^logs\[0\]: t\[20\]: time must be strictly increasing, got 0\.0 after 0\.38$"),
    "too few samples": (short_log(5), r"^logs\[0\]: too few samples: 5 rows, need at least 10$"),
    "not numbers": ({**short_log(), "u": ["fast"] * 50}, r"^logs\[0\]: u: expected a 1-D array of numbers"),
    "two-dimensional": ({**short_log(), "u": np.ones((50, 2))}, r"^logs\[0\]: u: expected a 1-D array of numbers, got an array of shape \(50, 2\)$"),
    "not a log": (3.5, r"^formtune\.identify: logs: expected a log, or a list of logs"),
    "missing file": ("nowhere.csv", r"^nowhere\.csv: cannot open the CSV log \(No such file or directory\)$"),
}


@pytest.mark.parametrize("name", sorted(BAD_LOGS))
def test_bad_logs_raise(name):
    log, pattern = BAD_LOGS[name]
    with pytest.raises(formtune.InputError, match=pattern):
        formtune.identify(log)


def test_bad_options_raise(logs):
    fit, _ = logs
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: method: expected output-error or equation-error, got 'least-squares'$"):
        formtune.identify(fit, method="least-squares")
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: fix\.phi7: expected a parameter name phi1 \.\. phi6$"):
        formtune.identify(fit, fix={"phi7": 1.0})
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: fix\.phi1: expected a number > 0"):
        formtune.identify(fit, fix={"phi1": 0.0})
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: loss: expected None, 'none', 'huber' or 'cauchy', got 'l1'$"):
        formtune.identify(fit, loss="l1")
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: loss_scale: expected a finite number > 0"):
        formtune.identify(fit, loss="huber", loss_scale=-1.0)


def test_write_log_round_trips(tmp_path):
    log = formtune.excite(duration=2.0, noise_u=0.01, seed=3)
    path = tmp_path / "log.csv"
    formtune.write_log(path, log, comments=["made by a test"])
    assert path.read_text().startswith("# made by a test\nt,u_ref,w_ref,u,w\n")
    back = formtune.read_log(path)
    for name in log:
        np.testing.assert_array_equal(back[name], log[name])
    assert not list(tmp_path.glob(".*tmp*"))  # the temporary file was renamed into place


def test_delay(program, logs):
    fit, _ = logs
    for given, args in (("auto", ["--delay", "auto"]), (0.05, ["--delay", 0.05])):
        expected = program.json("identify", fit, *args)
        result = formtune.identify(fit, delay=given)
        assert comparable(result.to_json()) == comparable(expected)
        assert result.delay_s == expected["delay_s"]
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: delay: 'auto' is estimated by output error only"):
        formtune.identify(fit, method="equation-error", delay="auto")
    with pytest.raises(formtune.InputError, match=r"^formtune\.identify: delay: expected None, 'auto' or a number of seconds in \[0, 1\.0\]"):
        formtune.identify(fit, delay=-0.1)


def constant_log(t, velocity):
    n = len(t)
    return {"t": np.asarray(t, dtype=np.float64), "u_ref": np.full(n, 0.1), "w_ref": np.full(n, 0.2),
            "u": np.full(n, velocity), "w": np.full(n, velocity)}


def test_a_log_needing_too_many_substeps_is_refused_as_by_the_program(program, logs, tmp_path):
    # 2e6 s at RK4 substeps of at most 10 ms: 2e8 substeps per simulation of the log.
    gap = constant_log(np.r_[np.arange(11) * 1e5, 2e6], 0.05)
    path = tmp_path / "gap.csv"
    formtune.write_log(path, gap)
    expected = program.input_error("identify", path)
    assert expected == (f"{path}: its 2e+06 s need 2e+08 integration substeps of at most 0.01 s, "
                        "more than the limit of 1e+07 per log (a gap or a time unit other than seconds?)")
    with pytest.raises(formtune.InputError) as error:
        formtune.identify(path)
    assert str(error.value) == expected
    with pytest.raises(formtune.InputError) as error:
        formtune.identify(gap)
    assert str(error.value) == expected.replace(str(path), "logs[0]", 1)
    # A validation log too, before the fit.
    fit, _ = logs
    assert program.input_error("identify", fit, "--validate", path) == expected
    with pytest.raises(formtune.InputError) as error:
        formtune.identify(fit, validate=path)
    assert str(error.value) == expected


def test_an_estimate_that_cannot_be_simulated_fails_as_in_the_program(program, logs, tmp_path):
    # Velocities of 1e200: the estimate's simulation of the log (and the
    # squares of its residuals) are not finite; nothing can be reported.
    fit, _ = logs
    path = tmp_path / "huge.csv"
    formtune.write_log(path, constant_log(np.arange(20) * 0.02, 1e200))
    status, out, err = program.run("identify", fit, "--validate", path, "--json")
    assert status == 1 and out == ""
    prefix = "formtune: run failed: "
    assert err.startswith(prefix) and err.count("\n") == 1
    expected = err.strip()[len(prefix):]
    assert expected.startswith("the estimate phi = [") and expected.endswith(
        f"] cannot be simulated on {path}: its simulated velocities are not finite "
        "(check the log's sampling and units)")
    with pytest.raises(formtune.RunFailure) as error:
        formtune.identify(fit, validate=path)
    assert str(error.value) == expected
    assert issubclass(formtune.RunFailure, RuntimeError)


def test_an_interrupted_fit_is_returned_but_not_saved(tmp_path):
    # Ctrl-C during a long fit (an hour of 50 Hz log: many seconds of work)
    # returns the best estimate so far, marked; save() refuses to write it as
    # a robot file, as `identify --out` does.
    log = formtune.excite(phi="pioneer3dx", duration=3600, rate=50, noise_u=0.01, noise_w=0.01)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    result = formtune.identify([log])
    timer.join()
    assert result.interrupted and result.status == "interrupted" and result.message
    assert np.isfinite(result.phi).all()
    path = tmp_path / "robot.yaml"
    with pytest.raises(formtune.RunFailure, match="not written: the fit was interrupted"):
        result.save(path)
    assert not path.exists()
    assert "phi" in result.robot_yaml()
