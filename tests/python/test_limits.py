"""What a file could not hold is refused in a dict too, and bad arguments are InputError.

A dict goes through the limits of the YAML reader (docs/formats.md §1, README
"Limits"): nesting deeper than 64 levels, more than 1 000 000 nodes (a dict
or list used in several places counts once per use, as an alias does in a
file), and a dict or list that contains itself, each refused before any work
beyond the limit; never a crash or a hang. Arguments of the functions are
checked by type and range and refused naming the argument.
"""

import numpy as np
import pytest

import formtune
from formtune import _formtune

from conftest import SOURCE_DIR, write_yaml

MAX_DEPTH = 64
MAX_NODES = 1000000


def nested(levels, inner=0.5):
    value = inner
    for _ in range(levels):
        value = [value]
    return value


def alias_bomb(levels=40):
    """About 1 KB of aliases of aliases: 2^(levels + 2) nodes when expanded."""
    lines = ["a0: &x0 [1, 2]"]
    lines += [f"a{i}: &x{i} [*x{i - 1}, *x{i - 1}]" for i in range(1, levels + 1)]
    return "\n".join(lines) + "\n"


def test_a_dict_that_contains_itself_is_refused():
    d = formtune.scenario_dict("paper-exp1")
    d["robot"]["zz"] = d
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot\.zz: refers to itself"):
        formtune.simulate(d)
    loop = []
    loop.append(loop)
    d = formtune.scenario_dict("paper-exp1")
    d["robot"]["phi"] = loop
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot\.phi\[0\]: refers to itself"):
        formtune.simulate(d)
    # Through a tuple and a dict, and inside a tuning problem's inline scenario.
    d = formtune.scenario_dict("paper-exp1")
    inner = {"x": None}
    inner["x"] = (1, [inner])
    d["robot"]["phi"] = inner
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot\.phi\.x\[1\]\[0\]: refers to itself"):
        formtune.simulate(d)
    if hasattr(_formtune, "tune"):
        problem = {"scenarios": [{"scenario": d}]}
        with pytest.raises(formtune.InputError, match=r"^<dict>: scenarios\[0\]\.scenario\.robot\.phi\.x\[1\]\[0\]: refers to itself"):
            formtune.tune(problem)


def test_a_dict_or_list_used_twice_is_not_a_cycle():
    d = formtune.scenario_dict("paper-exp1")
    pose = d["initial"][0]
    d["initial"] = [pose, pose, pose]  # coincident robots: a result, not an InputError
    assert formtune.simulate(d).status == "degenerate_formation"


@pytest.mark.parametrize("levels", [10, 60, 10000, 100000])
def test_a_deep_dict_is_refused_as_a_file_is(tmp_path, levels):
    d = formtune.scenario_dict("paper-exp1")
    d["robot"]["phi"] = nested(levels)
    with pytest.raises(formtune.InputError) as from_dict:
        formtune.simulate(d)
    message = str(from_dict.value)
    assert message.startswith("<dict>: robot.phi") and "\n" not in message and len(message) < 600
    if levels > MAX_DEPTH:
        assert message.endswith(f": nested deeper than {MAX_DEPTH} levels")
    else:  # within the limit: the reader's own message, as for a file
        assert "nested deeper" not in message
    if levels <= 1000:  # a file that deep (yaml-cpp itself refuses much deeper ones)
        with pytest.raises(formtune.InputError) as from_file:
            formtune.simulate(write_yaml(tmp_path / "deep.yaml", d))
        assert ("nested deeper" in str(from_file.value)) == ("nested deeper" in message)


def test_the_depth_limit_is_the_files():
    """A value at depth 64 is read (and refused for its content); at 65 it is too deep."""
    for levels, too_deep in ((MAX_DEPTH - 2, False), (MAX_DEPTH - 1, True)):
        # robot.phi is at depth 2: `levels` lists put the number at depth 2 + levels.
        d = formtune.scenario_dict("paper-exp1")
        d["robot"]["phi"] = nested(levels)
        with pytest.raises(formtune.InputError) as e:
            formtune.simulate(d)
        assert ("nested deeper" in str(e.value)) == too_deep, (levels, str(e.value))


def test_shared_lists_expanding_beyond_the_node_limit_are_refused():
    x = [1.0]
    for _ in range(40):
        x = [x, x]  # 2^41 nodes once expanded, 41 objects
    d = formtune.scenario_dict("paper-exp1")
    d["robot"]["phi"] = x
    with pytest.raises(formtune.InputError,
                       match=rf"^<dict>: expands to more than {MAX_NODES} nodes \(a dict or list used in several places"):
        formtune.simulate(d)


def test_a_yaml_alias_bomb_is_refused(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(alias_bomb())
    assert bomb.stat().st_size < 1200
    expected = rf"^{bomb}: expands to more than {MAX_NODES} nodes \(YAML aliases count once per use\)$"
    with pytest.raises(formtune.InputError, match=expected):
        formtune.simulate(bomb)
    with pytest.raises(formtune.InputError, match=expected):
        formtune.scenario_dict(bomb)


def test_excite_seed_is_checked():
    if not hasattr(_formtune, "excite"):
        pytest.skip("built without identification")
    big = 2 ** 70
    with pytest.raises(formtune.InputError,
                       match=rf"^formtune\.excite: seed: expected a whole number in \[0, {2 ** 64 - 1}\], "
                             rf"got {big} \(a Python 'int'\)$"):
        formtune.excite(seed=big, duration=1)
    for seed in (-1, np.int64(-3), 2 ** 64, True, 1.5, "1", None, 10 ** 5000):
        with pytest.raises(formtune.InputError, match=r"^formtune\.excite: seed: expected a whole number") as e:
            formtune.excite(seed=seed, duration=1)
        assert len(str(e.value)) < 200
    # The extremes and numpy integers are seeds.
    log = formtune.excite(seed=2 ** 64 - 1, duration=1)
    assert log["t"].size > 10
    np.testing.assert_array_equal(formtune.excite(seed=np.uint64(5), duration=1, noise_u=0.1)["u"],
                                  formtune.excite(seed=5, duration=1, noise_u=0.1)["u"])


def test_number_arguments_too_large_for_a_float_are_input_errors():
    if hasattr(_formtune, "excite"):
        with pytest.raises(formtune.InputError, match=r"^formtune\.excite: rate: expected a number"):
            formtune.excite(rate=10 ** 400, duration=1)
        with pytest.raises(formtune.InputError, match=r"^formtune\.excite: initial\[0\]: expected a number"):
            formtune.excite(initial=(10 ** 5000, 0), duration=1)
        log = formtune.excite(duration=5)
        for kwargs, argument in (({"fix": {"phi3": 10 ** 400}}, r"fix\.phi3"), ({"segment": 10 ** 400}, "segment"),
                                 ({"loss_scale": -(10 ** 400)}, "loss_scale"), ({"delay": 10 ** 400}, "delay"),
                                 ({"max_iterations": 2 ** 70}, "max_iterations"),
                                 ({"max_iterations": -1}, "max_iterations"),
                                 ({"max_iterations": 2.0}, "max_iterations")):
            with pytest.raises(formtune.InputError, match=rf"^formtune\.identify: {argument}: expected"):
                formtune.identify(log, **kwargs)
    if hasattr(formtune, "SampledController"):
        with pytest.raises(formtune.InputError, match=r"^formtune\.SampledController: sample_time: expected"):
            formtune.SampledController("paper-exp1", sample_time=10 ** 400)


def test_tune_counts_are_checked():
    if not hasattr(_formtune, "tune"):
        pytest.skip("built without tuning")
    problem = SOURCE_DIR / "tuning" / "all-cascades-paper.yaml"
    for argument in ("threads", "max_evaluations"):
        with pytest.raises(formtune.InputError,
                           match=rf"^formtune\.tune: {argument}: expected a whole number <= 1000000000 or None, "
                                 rf"got {2 ** 70} \(a Python 'int'\)$"):
            formtune.tune(problem, **{argument: 2 ** 70})
        for value in (0, -1, -(2 ** 70), True, 2.0, "2", np.float64(2)):
            with pytest.raises(formtune.InputError, match=rf"^formtune\.tune: {argument}: expected a whole number >= 1"):
                formtune.tune(problem, **{argument: value})


def test_wrong_types_of_other_arguments_are_input_errors():
    with pytest.raises(formtune.InputError, match=r"^formtune\.simulate: controller: expected one of .*, got '5'$"):
        formtune.simulate("paper-exp1", controller=5)
    if hasattr(formtune, "SampledController"):
        with pytest.raises(formtune.InputError, match=r"^formtune\.SampledController: controller: expected one of"):
            formtune.SampledController("paper-exp1", sample_time=0.1, controller=["pd"])
        controller = formtune.SampledController("paper-exp1", sample_time=0.1)
        plant = formtune.SampledPlant("paper-exp1")
        for t in ("0", None, True, float("nan"), 10 ** 400):
            with pytest.raises(formtune.InputError, match=r"^SampledController\.step: t: expected a finite number"):
                controller.step(t, plant.state)
            with pytest.raises(formtune.InputError, match=r"^SampledPlant\.advance: t_to: expected a finite number"):
                plant.advance(np.zeros(6), t)
            with pytest.raises(formtune.InputError, match=r"^SampledController\.reference: t: expected a finite number"):
                controller.reference(t)
        # Ints and numpy numbers are times.
        u_ref = controller.step(np.float64(0), plant.state)
        assert plant.advance(u_ref, 1) == "ok" and plant.time == 1.0


@pytest.mark.parametrize("call, argument", [
    (lambda p: formtune.simulate(p), "formtune.simulate: scenario"),
    (lambda p: formtune.scenario_dict(p), "formtune.scenario_dict: scenario"),
    (lambda p: formtune.read_log(p), "formtune.read_log: path"),
    (lambda p: formtune.identify([p]), "formtune.identify: logs"),
    (lambda p: formtune.tune(p), "formtune.tune: problem"),
])
def test_a_path_with_a_nul_or_a_surrogate_is_refused_naming_the_argument(tmp_path, call, argument):
    # A NUL would cut the path where the system sees it ("s.yaml\0junk" ran
    # s.yaml); a surrogate-escaped name raised a bare cast error.
    real = tmp_path / "s.yaml"
    real.write_text("not: used\n")
    with pytest.raises(formtune.InputError, match=f"^{argument}: a path cannot hold a NUL"):
        call(str(real) + "\0junk")
    with pytest.raises(formtune.InputError, match=f"^{argument}: expected a path that is valid UTF-8"):
        call(str(tmp_path / "s\udcff.yaml"))


def test_write_log_refuses_a_nul_in_its_path_and_writes_nothing(tmp_path):
    log = {"t": [0.1 * k for k in range(20)], "u_ref": [0.1] * 20, "w_ref": [0.2] * 20,
           "u": [0.3] * 20, "w": [0.4] * 20}
    with pytest.raises(formtune.InputError, match="^formtune.write_log: path: a path cannot hold a NUL"):
        formtune.write_log(str(tmp_path / "w.csv") + "\0x", log)
    assert list(tmp_path.iterdir()) == []
