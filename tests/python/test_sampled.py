"""formtune.SampledController and formtune.SampledPlant: a Python loop reproduces simulate()."""

import numpy as np
import pytest

import formtune

pytestmark = pytest.mark.skipif(not hasattr(formtune, "SampledController"),
                                reason="the module was built without the sampled controller and plant")


def sampled_scenario(controller="pd-smcv"):
    s = formtune.scenario_dict("paper-exp2")
    s["simulation"].update({"duration": 12, "sample_time": 0.1})
    s["disturbance"] = {"time": 6.05, "factor": 3}  # between two samples: the plant splits the interval
    s["controller"]["name"] = controller
    return s


def run_loop(controller, plant, duration, ts):
    n = round(duration / ts)
    for k in range(n):
        u_ref = controller.step(k * ts, plant.state)
        assert controller.ok, controller.failure_reason
        assert u_ref.shape == (6,) and u_ref.dtype == np.float64
        assert plant.advance(u_ref, duration if k + 1 == n else (k + 1) * ts) == "ok", plant.message
    return n


@pytest.mark.parametrize("controller", ["pd-smcv", "smc-di", "pd"])
def test_python_loop_reproduces_simulate(controller):
    s = sampled_scenario(controller)
    expected = formtune.simulate(s)
    ctl, plant = formtune.SampledController(s), formtune.SampledPlant(s)
    assert ctl.sample_time == 0.1 and plant.time == 0.0
    n = run_loop(ctl, plant, 12.0, 0.1)
    assert ctl.samples == n == 120 and plant.time == 12.0
    m = plant.metrics
    for name in ("ise", "iae", "itae"):
        for q in formtune.FORMATION_NAMES:
            assert m[name][q] == pytest.approx(getattr(expected, name)[q], rel=1e-9, abs=0)
    assert m["effort"] == pytest.approx(expected.effort, rel=1e-9)
    np.testing.assert_allclose(plant.state, expected.final["robots"], rtol=1e-9, atol=1e-12)
    assert plant.state.shape == (3, 5)
    np.testing.assert_array_equal(plant.phi, 3 * np.array(s["robot"]["phi"]))  # disturbed


def test_reset_starts_over():
    s = sampled_scenario()
    ctl, plant = formtune.SampledController(s), formtune.SampledPlant(s)
    run_loop(ctl, plant, 12.0, 0.1)
    first = plant.metrics
    ctl.reset()
    plant.reset()
    assert ctl.samples == 0 and plant.time == 0.0 and np.all(ctl.z_F == 0)
    run_loop(ctl, plant, 12.0, 0.1)
    assert plant.metrics == first


def test_reference_and_output():
    s = sampled_scenario()
    ctl, plant = formtune.SampledController(s), formtune.SampledPlant(s)
    ref = ctl.reference(0.0)
    assert set(ref) == {"q_d", "qdot_d", "qddot_d"} and ref["q_d"].shape == (6,)
    u_given = ctl.step(0.0, plant.state, ref)
    ctl.reset()
    u_own = ctl.step(0.0, plant.state)
    np.testing.assert_array_equal(u_given, u_own)
    out = ctl.output
    assert set(out) == {"q", "q_error", "U_c", "Udot_c", "U_ref"}
    np.testing.assert_array_equal(out["Udot_c"], np.zeros(6))  # Udot_c,0 = 0 (docs/model.md §5.2)


def test_degenerate_formation_latches():
    s = sampled_scenario()
    ctl = formtune.SampledController(s)
    collinear = np.array([[0, 0, 0, 0, 0], [1, 0, 0, 0, 0], [2, 0, 0, 0, 0]], dtype=float)
    u = ctl.step(0.0, collinear)
    assert not ctl.ok and ctl.status == "degenerate_formation"
    assert "collinear" in ctl.failure_reason
    np.testing.assert_array_equal(u, np.zeros(6))


def test_bad_inputs():
    s = sampled_scenario()
    with pytest.raises(formtune.InputError, match=r"sample_time: required"):
        formtune.SampledController("paper-exp1")
    with pytest.raises(formtune.InputError, match=r"^<dict>: robot\.a: expected a number > 0"):
        formtune.SampledPlant({**s, "robot": {**s["robot"], "a": 0}})
    ctl, plant = formtune.SampledController(s), formtune.SampledPlant(s)
    with pytest.raises(formtune.InputError, match=r"robots: expected an array of shape \(3, 5\)"):
        ctl.step(0.0, np.zeros((2, 5)))
    with pytest.raises(formtune.InputError, match=r"U_ref: expected 6 numbers"):
        plant.advance(np.zeros(5), 0.1)
    with pytest.raises(formtune.InputError):
        plant.advance(np.zeros(6), 0.0)  # not after the plant's time


def test_one_plant_shared_by_threads_takes_turns():
    # advance() runs without the GIL, so threads sharing one plant used to
    # integrate it at the same time (the interpreter crashed, or the state was
    # garbage). Now their calls take turns. Eight threads advance one plant
    # under one constant command to increasing times taken from a shared list
    # (a time already passed is refused with InputError, as documented) while
    # reading it: in turns, the plant ends where one run to its final time
    # ends, up to the integrator's tolerance (the restarts split the run
    # elsewhere), and every call returns.
    import threading
    s = sampled_scenario("pd-smcv")
    del s["disturbance"]
    plant = formtune.SampledPlant(s)
    u = np.array([0.3, 0.1, 0.3, 0.1, 0.3, 0.1])
    targets = iter(np.arange(1, 201) * 10.0)  # each advance long enough to overlap another
    take = threading.Lock()
    errors = []

    def worker():
        while True:
            with take:
                t = next(targets, None)
            if t is None:
                return
            try:
                status = plant.advance(u, t)
                if status != "ok":
                    errors.append(f"advance to {t}: {status}: {plant.message}")
                state = plant.state
                if not np.isfinite(state).all():
                    errors.append(f"non-finite state after {t}")
            except formtune.InputError:
                pass  # another thread got further first
            except Exception as e:  # anything else is a defect
                errors.append(repr(e))

    threads = [threading.Thread(target=worker) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    alone = formtune.SampledPlant(s)
    assert alone.advance(u, plant.time) == "ok"
    np.testing.assert_allclose(plant.state, alone.state, rtol=1e-6, atol=1e-9)
    plant.reset()
    assert plant.time == 0.0 and plant.ok
