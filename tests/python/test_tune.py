"""formtune.tune against `formtune tune --json` on the same problem."""

import json
import os
import signal
import threading

import pytest

import formtune
from conftest import write_yaml


def scenario(duration=8, **changes):
    s = formtune.scenario_dict("paper-exp1")
    s["simulation"]["duration"] = duration
    for k, v in changes.items():
        s[k] = v
    return s


def problem_with_files(tmp_path, max_evaluations=24):
    """The same problem as a dict (scenarios inline) and as files."""
    first = scenario()
    second = scenario(duration=6, reference={**first["reference"], "type": "lemniscate", "radius": 4.0,
                                             "rate": 0.05})
    write_yaml(tmp_path / "circle.yaml", first)
    write_yaml(tmp_path / "eight.yaml", second)
    common = {
        "controller": ["pd", "smc-di"],
        "tune": {"k1": {"lower": 0.2, "upper": 20}, "delta_c": {"lower": 0.05, "upper": 5},
                 "QD": {"lower": 1, "upper": 50, "per_component": True}},
        "objective": {"weights": {"theta": 2.0}, "effort": 0.001},
        "optimizer": {"max_evaluations": max_evaluations, "threads": 2},
    }
    as_dict = {"scenarios": [{"scenario": first, "name": "circle.yaml"},
                             {"scenario": second, "weight": 2, "name": "eight.yaml"}], **common}
    as_file = {"scenarios": [{"scenario": "circle.yaml"}, {"scenario": "eight.yaml", "weight": 2}], **common}
    path = write_yaml(tmp_path / "problem.yaml", as_file)
    return as_dict, path


def comparable(results):
    for r in results:
        r.pop("seconds", None)
        r.pop("history", None)
    return results


def test_dict_and_path_equal_program(program, tmp_path):
    as_dict, path = problem_with_files(tmp_path)
    expected = program.json("tune", path, "--history", tmp_path / "history.csv")
    from_dict = formtune.tune(as_dict)
    from_path = formtune.tune(path)
    for result in (from_dict, from_path):
        j = result.to_json()
        assert comparable(j["results"]) == comparable(expected["results"])
        assert j["ranking"] == expected["ranking"]
        assert not result.interrupted and result.stopped_by is None
    r = from_dict["pd"]
    assert r.status == "ok" and set(r.gains) == {"k1"}
    assert r.cost["final"] <= r.cost["initial"]
    assert list(r.ise) == ["circle.yaml", "eight.yaml"] == from_dict.scenarios
    assert list(r.ise["circle.yaml"]) == list(formtune.FORMATION_NAMES)
    assert r.variables == ["k1"] and from_dict["smc-di"].variables == ["delta_c", "QD_u", "QD_w"]
    assert isinstance(from_dict["smc-di"].gains["QD"], list)
    assert [s.algorithm for s in r.stages] == ["GN_DIRECT_L", "LN_BOBYQA"]
    assert [(s.stage, s.start) for s in r.stages] == [(1, 0), (2, 0)]
    assert from_dict.best.controller == from_dict.ranking[0]


def test_attributes_agree_with_the_json_writer(tmp_path):
    # The attributes are read from the library's results, to_json() is the
    # program's JSON writer on them: the same numbers, dicts in the JSON's order.
    as_dict, _ = problem_with_files(tmp_path, max_evaluations=12)
    as_dict["scenarios"][0]["name"] = "z-circle"  # labels out of order
    result = formtune.tune(as_dict)
    j = result.to_json()
    assert result.ranking == j["ranking"] and len(result.results) == len(j["results"]) == 2
    assert result.scenarios == ["z-circle", "eight.yaml"]
    for r, rj in zip(result.results, j["results"]):
        assert r.to_json() == rj and "history" not in rj
        for name in ("gains", "cost", "failed_evaluations"):
            assert json.dumps(getattr(r, name)) == json.dumps(rj[name]), name
        for name in ("ise", "initial_ise"):  # by label as in the JSON, each in the order of q
            assert getattr(r, name) == rj[name] and list(getattr(r, name)) == list(rj[name])
            assert all(list(v) == list(formtune.FORMATION_NAMES) for v in getattr(r, name).values())
        assert [vars(s) for s in r.stages] == rj["stages"]
        assert (r.controller, r.status, r.evaluations, r.max_evaluations, r.seconds) == \
            (rj["controller"], rj["status"], rj["evaluations"], rj["max_evaluations"], rj["seconds"])
        assert all(isinstance(v, float) for ise in r.ise.values() for v in ise.values())


def test_overrides_and_thread_independence(program, tmp_path):
    as_dict, path = problem_with_files(tmp_path)
    expected = program.json("tune", path, "--max-evaluations", 12, "--threads", 1,
                            "--history", tmp_path / "history.csv")
    one = formtune.tune(as_dict, threads=1, max_evaluations=12)
    two = formtune.tune(as_dict, threads=2, max_evaluations=12)
    assert comparable(one.to_json()["results"]) == comparable(expected["results"])
    assert comparable(two.to_json()["results"]) == comparable(expected["results"])
    assert one["pd"].evaluations <= 12 and one["pd"].max_evaluations == 12


def test_callback_sees_every_evaluation_and_can_stop(tmp_path):
    as_dict, _ = problem_with_files(tmp_path)
    records = []

    def stop_after_five(record):
        records.append(record)
        return len(records) < 5  # False on the fifth: stop

    result = formtune.tune(as_dict, callback=stop_after_five)
    assert len(records) == 5
    assert [r["evaluation"] for r in records] == [0, 1, 2, 3, 4]
    assert records[0]["algorithm"] == "initial" and records[0]["stage"] == 0
    assert set(records[1]["values"]) == {"k1"}
    assert result.interrupted and result.stopped_by == "callback"
    assert result.untuned == ["smc-di"]
    pd = result["pd"]
    assert pd.interrupted and pd.status == "interrupted" and pd.evaluations == 5
    best = min(r["cost"] for r in records if r["ok"])
    assert pd.cost["final"] == best  # the best so far is kept
    assert records[-1]["best_cost"] == best

    # A callback returning None (nothing) does not stop the run.
    seen = []
    full = formtune.tune(as_dict, max_evaluations=8, callback=seen.append)
    assert not full.interrupted and len(seen) == sum(r.evaluations for r in full.results)
    assert [r["cascade_index"] for r in seen] == sorted(r["cascade_index"] for r in seen)


def test_callback_exception_propagates(tmp_path):
    as_dict, _ = problem_with_files(tmp_path)

    def broken(record):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        formtune.tune(as_dict, callback=broken)


def test_keyboard_interrupt_keeps_the_best_so_far(tmp_path):
    as_dict, _ = problem_with_files(tmp_path, max_evaluations=100000)
    as_dict["controller"] = "pd"
    as_dict["tune"] = {"k1": {"lower": 0.2, "upper": 20}}
    records = []
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    result = formtune.tune(as_dict, callback=records.append)
    timer.join()
    assert result.interrupted and result.stopped_by == "KeyboardInterrupt"
    assert result["pd"].status == "interrupted"
    assert result["pd"].cost["final"] == min(r["cost"] for r in records if r["ok"])


def test_failed_simulations_get_the_penalty(tmp_path):
    # Huge k1 makes the PD loop too stiff for some gains: failures are
    # penalized evaluations, never exceptions.
    problem = {"scenarios": [{"scenario": scenario(duration=5)}], "controller": "pd-smcv",
               "tune": {"kV": {"lower": 0.01, "upper": 1000}}, "optimizer": {"max_evaluations": 20}}
    result = formtune.tune(problem)
    r = result["pd-smcv"]
    assert r.status == "ok"
    assert set(r.failed_evaluations) == {"degenerate_formation", "integrator_failure", "non_finite", "diverged"}


BAD_PROBLEMS = {
    "unknown key": ({"scenarios": ["paper-exp1"], "controller": "pd", "tune": {"k1": None}, "extra": 1},
                    r"^<dict>: extra: unknown key \(expected one of: scenarios, controller, tune, objective, robust, optimizer\)$"),
    "gain the cascade does not use": ({"scenarios": ["paper-exp1"], "controller": "pd", "tune": {"kV": None}},
                                      r"^<dict>: tune\.kV: pd has no gain kV \(it uses k1\)$"),
    "upper below lower": ({"scenarios": ["paper-exp1"], "controller": "pd",
                           "tune": {"k1": {"lower": 2.0, "upper": 1.0}}},
                          r"^<dict>: tune\.k1\.upper: expected a number > lower \(2\), got 1$"),
    "missing scenario file": ({"scenarios": ["nowhere.yaml"], "controller": "pd", "tune": {"k1": None}},
                              r"^<dict>: scenarios\[0\]: expected a scenario file .* got 'nowhere\.yaml': no such file$"),
    "bad inline scenario": ({"scenarios": [{"scenario": {**scenario(), "robot": {"a": -1}}}], "controller": "pd",
                             "tune": {"k1": None}},
                            r"^<dict>: scenarios\[0\]\.scenario\.robot\.a: expected a number > 0, got '-1'$"),
    "inline scenario unknown key": ({"scenarios": [{"scenario": {**scenario(), "colour": 1}}], "controller": "pd",
                                     "tune": {"k1": None}},
                                    r"^<dict>: scenarios\[0\]\.scenario\.colour: unknown key"),
    "bad algorithm": ({"scenarios": ["paper-exp1"], "controller": "pd", "tune": {"k1": None},
                       "optimizer": {"algorithm": "GD_STOGO"}},
                      r"^<dict>: optimizer\.algorithm: expected a derivative-free NLopt algorithm"),
}


@pytest.mark.parametrize("name", sorted(BAD_PROBLEMS))
def test_bad_problem_raises(program, tmp_path, name):
    problem, pattern = BAD_PROBLEMS[name]
    with pytest.raises(formtune.InputError, match=pattern) as error:
        formtune.tune(problem)
    # The same content as a file: the program's message, with the file name.
    path = write_yaml(tmp_path / "bad.yaml", problem)
    expected = program.input_error("tune", path, "--history", tmp_path / "h.csv", cwd=tmp_path)
    if name != "missing scenario file":  # relative to the file vs to the current directory
        assert expected == str(error.value).replace("<dict>", str(path), 1)


def test_bad_arguments():
    good = {"scenarios": ["paper-exp1"], "controller": "pd", "tune": {"k1": None}}
    with pytest.raises(formtune.InputError, match=r"^formtune\.tune: threads: expected a whole number >= 1"):
        formtune.tune(good, threads=0)
    with pytest.raises(formtune.InputError, match=r"^formtune\.tune: max_evaluations: expected a whole number"):
        formtune.tune(good, max_evaluations=2.5)
    with pytest.raises(formtune.InputError, match=r"^formtune\.tune: callback: expected a function"):
        formtune.tune(good, callback=3)
    with pytest.raises(formtune.InputError, match=r"^formtune\.tune: problem: expected a tuning file path"):
        formtune.tune([good])


def test_bare_scenario_dicts_in_the_list():
    # A scenario dict as a list item is an inline scenario too (weight 1, named by its place).
    wrapped = {"scenarios": [{"scenario": scenario(duration=5)}], "controller": "pd", "tune": {"k1": None},
               "optimizer": {"max_evaluations": 10}}
    bare = {**wrapped, "scenarios": [scenario(duration=5)]}
    a, b = formtune.tune(wrapped), formtune.tune(bare)
    assert comparable(a.to_json()["results"]) == comparable(b.to_json()["results"])
    assert b.scenarios == ["scenarios[0]"]
    with pytest.raises(formtune.InputError, match=r"^<dict>: scenarios\[0\]\.robot\.a: expected a number > 0"):
        formtune.tune({**bare, "scenarios": [{**scenario(), "robot": {**scenario()["robot"], "a": -1}}]})


def test_tune_writes_no_history_and_leaves_one_as_it_was(program, tmp_path):
    # The program refuses to replace an existing history without --resume or
    # --overwrite; the module writes no history at all, so it replaces none.
    write_yaml(tmp_path / "s.yaml", scenario(duration=2))
    path = write_yaml(tmp_path / "t.yaml", {"scenarios": ["s.yaml"], "controller": "pd",
                                            "tune": {"k1": {"lower": 0.1, "upper": 20}},
                                            "optimizer": {"max_evaluations": 3, "threads": 1}})
    history = tmp_path / "t.history.csv"  # where `formtune tune t.yaml` writes
    history.write_text("an earlier run\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    result = formtune.tune(path)
    assert result.results[0].status == "ok" and result.results[0].evaluations >= 1
    assert history.read_text() == "an earlier run\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    status, out, err = program.run("tune", path)
    assert status == 2 and out == ""
    assert err == (f"formtune: {history}: the history exists; pass --resume {history} "
                   "to continue it or --overwrite to replace it\n")
    assert history.read_text() == "an earlier run\n"
