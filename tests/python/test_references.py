"""References from Python: a scenario's reference evaluated (multilift.reference), a
reference written in Python driving a run, and bad waypoint lists refused with file,
line and key (docs/references.md).

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_references.py
"""

import os

import numpy as np
import pytest

from conftest import REPO, require_core

require_core()

import multilift  # noqa: E402

RELATIVE = os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")
TRANSFER = os.path.join(REPO, "scenarios", "transfer-n4.yaml")


def short(path, seconds):
    return multilift.load_scenario(path, overrides=[f"duration={seconds}"])


def test_a_scenarios_reference_is_what_the_run_logs():
    s = short(TRANSFER, 6.0)
    run = multilift.run(s)
    r = multilift.reference(s)
    for k in (0, 100, 250, 599):
        d = r.evaluate(run.t[k], 6)
        assert d.shape == (7, 3)
        assert np.array_equal(d[0], run.y_d[k])
    assert r.evaluate(1.0, 0).shape == (1, 3)
    with pytest.raises(ValueError, match="order"):
        r.evaluate(1.0, 7)
    with pytest.raises(ValueError, match="finite"):
        r.evaluate(float("nan"))


class Wrapped(multilift.Reference):
    """The scenario's own reference, through Python."""

    def __init__(self, scenario):
        self.inner = multilift.reference(scenario)
        self.calls = 0
        self.times = set()

    def evaluate(self, t, order):
        self.calls += 1
        self.times.add(t)
        return self.inner.evaluate(t, order)


def test_a_python_reference_drives_a_run_bit_for_bit():
    s = short(TRANSFER, 1.0)
    own = multilift.run(s)
    ref = Wrapped(s)
    through_python = multilift.run(s, reference=ref)
    assert through_python.ok
    assert np.array_equal(own.data, through_python.data)
    # The law asks at every time a stage of a step comes at, t_k + h/2 and t_k + h (the
    # two stages at t_k + h/2 and the first of the next step share one evaluation).
    assert len(ref.times) >= 2 * 1000
    sim = multilift.Simulator(s, reference=Wrapped(s))
    sim.run()
    assert np.array_equal(sim.state["y"], own.final_state["y"])


def test_a_python_reference_keeps_the_scenarios_load_attitude():
    # y_d from Python, the load's desired attitude (here the waypoints' yaw, with its
    # exact derivatives) from the scenario, as a run of the scenario alone has it.
    path = os.path.join(REPO, "scenarios", "rigid-triangle-n3-cables-waypoints.yaml")
    s = short(path, 2.0)
    own = multilift.run(s)
    through_python = multilift.run(s, reference=Wrapped(s))
    assert through_python.ok
    assert np.array_equal(own.data, through_python.data)


def test_a_python_reference_replaces_the_scenarios():
    class Line(multilift.Reference):
        def evaluate(self, t, order):
            d = np.zeros((order + 1, 3))
            d[0] = [0.1 * t, 0.0, 0.0]
            if order >= 1:
                d[1] = [0.1, 0.0, 0.0]
            return d

    r = multilift.run(short(RELATIVE, 0.5), reference=Line())
    assert r.ok and np.allclose(r.y_d[:, 0], 0.1 * r.t, rtol=0, atol=1e-15)


def test_a_failing_python_reference_fails_the_run_with_its_reason():
    class Broken(multilift.Reference):
        def evaluate(self, t, order):
            if t > 0.2:
                raise ZeroDivisionError("no reference beyond 0.2 s")
            return np.zeros((order + 1, 3))

    class Flat(multilift.Reference):
        def evaluate(self, t, order):
            return np.zeros(3)

    r = multilift.run(short(RELATIVE, 0.5), reference=Broken())
    assert not r.ok and "the Python reference raised" in r.error and "0.2 s" in r.error
    r = multilift.run(short(RELATIVE, 0.5), reference=Flat())
    assert not r.ok and "shape (7, 3)" in r.error
    with pytest.raises(TypeError, match="evaluate"):
        multilift.run(short(RELATIVE, 0.5), reference=object())


@pytest.mark.parametrize("block,key,message,line", [
    (["points: [[0, 0, 0]]", "speed: 1"], "reference.points", "at least two points", "points:"),
    (["points: [[0, 0, 0], [1, 0, 0], [1, 1, 0]]", "times: [0, 2, 1]"], "reference.times",
     "must increase", "times:"),
    (["points: [[0, 0, 0], [1, .nan, 0]]", "times: [0, 2]"], "reference.points.2.2", "finite",
     "points:"),
    (["points: [[0, 0, 0], [1, 0, 0]]", "times: [0, 2]", "speed: 1"], "reference.speed",
     "not both", "speed:"),
    (["points: [[0, 0, 0], [1, 0, 0]]", "times: [1, 2]"], "reference.times",
     "first time must be 0", "times:"),
    # a key left out is named at its section (this once raised yaml-cpp's InvalidNode)
    (["points: [[0, 0, 0], [1, 0, 0]]"], "reference.times", "give times", "type: waypoints"),
])
def test_bad_waypoint_lists_are_refused_at_their_file_line_and_key(tmp_path, block, key, message,
                                                                     line):
    base = open(RELATIVE, encoding="utf-8").read()
    text = base.replace("reference: {type: paper}",
                        "reference:\n  type: waypoints\n" + "".join(f"  {b}\n" for b in block))
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(multilift.ScenarioError) as info:
        multilift.load_scenario(str(path))
    err = info.value
    assert err.file == str(path) and err.key == key and message in str(err), str(err)
    # the line named is the key's own (or its section's)
    assert text.splitlines()[err.line - 1].lstrip().startswith(line), err.line
