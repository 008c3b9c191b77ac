"""The Python API (multilift.api over the compiled module multilift._multilift).

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_api.py

Needs the built module (build/python/multilift/_multilift*.so) and, for the comparisons
with the command line, build/multilift (or $MULTILIFT_BIN). Runs are kept short with
`duration` overrides.
"""

import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import REPO, require_core

require_core()

import multilift  # noqa: E402
from multilift import runio  # noqa: E402

CLI = os.environ.get("MULTILIFT_BIN", os.path.join(REPO, "build", "multilift"))
REALISTIC = os.path.join(REPO, "scenarios", "realistic-relative-n4.yaml")
RELATIVE = os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")
INERTIAL_SIMPLIFIED = os.path.join(REPO, "scenarios", "paper-inertial-n4-simplified.yaml")
FREE_FALL = os.path.join(REPO, "scenarios", "free-fall-check.yaml")
needs_cli = pytest.mark.skipif(not os.path.exists(CLI), reason=f"{CLI} is not built")


def cli_run(scenario, out_dir, sets=()):
    cmd = [CLI, "run", scenario, "-o", str(out_dir), "--no-report"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    return runio.read_csv(os.path.join(out_dir, "trajectory.csv"))


def assert_same_as_csv(result, names, columns):
    assert result.columns == names
    for name in names:
        a, b = result[name], columns[name]
        assert a.shape == b.shape, name
        assert np.array_equal(a, b, equal_nan=True), (
            name, np.max(np.abs(a - b)))


@pytest.fixture(scope="module")
def relative():
    return multilift.load_scenario(RELATIVE, overrides=["duration=0.3"])


@pytest.fixture(scope="module")
def relative_run(relative):
    return multilift.run(relative)


# ---- identical to the command line --------------------------------------------------------
@needs_cli
@pytest.mark.parametrize("scenario,sets", [
    (RELATIVE, ["duration=0.3"]),
    (INERTIAL_SIMPLIFIED, ["duration=0.3", "controller.rate=200"]),
    (FREE_FALL, ["duration=0.5", "integrator.method=rk4"]),
    # rotors with lag, estimates, noise at 200 Hz, Dryden wind and drag
    (REALISTIC, ["duration=0.3"]),
])
def test_run_matches_cli_exactly(tmp_path, scenario, sets):
    names, columns = cli_run(scenario, tmp_path / "cli", sets)
    r = multilift.run(multilift.load_scenario(scenario, overrides=sets))
    assert r.ok, r.error
    assert_same_as_csv(r, names, columns)


@needs_cli
def test_python_edits_match_cli_set(tmp_path):
    s = multilift.load_scenario(RELATIVE)
    s.duration = 0.3
    s.controller.gains.k_q = 10
    s["vehicles"][1]["mass"] = 0.8
    s.payload.position[2] = -0.1
    names, columns = cli_run(RELATIVE, tmp_path / "cli",
                             ["duration=0.3", "controller.gains.k_q=10", "vehicles.2.mass=0.8",
                              "payload.position=[1, 0, -0.1]"])
    assert_same_as_csv(multilift.run(s), names, columns)


@needs_cli
def test_run_out_dir_writes_the_cli_csv(tmp_path, relative):
    cli_run(RELATIVE, tmp_path / "cli", ["duration=0.3"])
    r = multilift.run(relative, out_dir=tmp_path / "py")
    cli_csv = (tmp_path / "cli" / "trajectory.csv").read_bytes()
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == cli_csv
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    py_summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    for d in (cli_summary, py_summary):
        d.pop("wall_seconds")
    assert py_summary == cli_summary
    assert r.summary["figures"] == cli_summary["figures"]


def test_save_reads_back_the_same_doubles(tmp_path, relative_run):
    run_dir = relative_run.save(tmp_path / "saved")
    names, columns = runio.read_csv(os.path.join(run_dir, "trajectory.csv"))
    assert_same_as_csv(relative_run, names, columns)
    assert runio.read_run(run_dir).name == "paper-relative-n4"


# ---- one view of the log ----------------------------------------------------------------------
# Runs whose logs differ in kind: wind and rotors on every vehicle; rotors on vehicle 1
# only (a channel logged for some vehicles); cables; open loop (no controller channels).
LOGS = [
    (os.path.join(REPO, "scenarios", "realistic-relative-n4-light.yaml"), []),
    (RELATIVE, ["vehicles.1.rotors={thrust_min: 0.5, thrust_max: 6, time_constant: 0.03}"]),
    (os.path.join(REPO, "scenarios", "paper-relative-n4-cables.yaml"), []),
    (FREE_FALL, []),
]


@pytest.fixture(scope="module", params=range(len(LOGS)), ids=lambda k: os.path.basename(LOGS[k][0]))
def logged(request):
    path, sets = LOGS[request.param]
    return multilift.run(multilift.load_scenario(path, overrides=["duration=0.3"] + sets))


def test_the_header_gives_the_schema_the_run_wrote(logged):
    from multilift import _multilift as core
    assert core.header_schema(logged.columns) == logged.summary["log"]


def test_run_folder_and_result_read_the_same_arrays(tmp_path, logged):
    run = runio.read_run(logged.save(tmp_path / "run"))
    assert run.n == logged.n and set(run.schema) == set(logged.schema) == set(logged.channels)
    for name, c in logged.schema.items():
        whole = getattr(logged, name)
        assert np.array_equal(run.channel(name), whole, equal_nan=True), name
        if not c.per_vehicle:
            one = getattr(run, name)
            if name == "e_y":  # Run.e_y(): |e_y|, computed from y and y_d when not logged
                one = one()
            assert np.array_equal(one, whole, equal_nan=True), name
            continue
        assert c.vehicles == logged.channels[name]["vehicles"]
        for j, i in enumerate(c.vehicles):
            one = getattr(run, name)(i)
            assert one.shape == (len(logged),) + c.shape, name
            assert np.array_equal(one, whole[:, j], equal_nan=True), (name, i)
            assert np.array_equal(logged.channel(name, i), one, equal_nan=True), (name, i)
        absent = [i for i in range(1, logged.n + 1) if i not in c.vehicles]
        assert all(run.channel(name, i) is None for i in absent), name


def test_older_accessor_names_read_their_channels(relative_run, tmp_path):
    run = runio.read_run(relative_run.save(tmp_path / "run"))
    for old, name in [("yd", "y_d"), ("thrust", "f"), ("moment", "M"), ("body_rate", "Omega")]:
        a, b = getattr(run, old), getattr(run, name)
        if callable(a):
            a, b = a(2), b(2)
        assert np.array_equal(a, b), old
    assert run.thrust_command(1) is None and run.wind is None  # channels not logged
    assert relative_run.wind is None and relative_run.rotor_thrust is None
    with pytest.raises(AttributeError, match="no attribute or channel 'tension_z'"):
        run.tension_z
    with pytest.raises(AttributeError, match="no attribute or channel 'tension_z'"):
        relative_run.tension_z


# ---- bad input ------------------------------------------------------------------------------
@pytest.mark.parametrize("key,value", [
    ("duration", -1.0),
    ("integrator.step", 0.0),
    ("integrator.method", "euler"),
    ("vehicles.2.mass", -0.755),
    ("vehicles.1.link_direction", [0.0, 0.0, 2.0]),
    ("controller.gains.k_q", 0.0),
    ("payload.position", [1.0, 2.0]),
])
def test_bad_values_raise_value_error_naming_the_key(key, value):
    s = multilift.load_scenario(RELATIVE)
    with pytest.raises(ValueError, match=key.replace(".", r"\.")) as e:
        s.set(key, value)
    assert e.value.key == key
    # The same edit through attributes is rejected when the scenario is used.
    s = multilift.load_scenario(RELATIVE)
    *path, last = key.split(".")
    node = s
    for p in path:
        node = node[int(p) - 1] if p.isdigit() else node[p]
    node[last] = value
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        multilift.run(s)
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        multilift.Simulator(s)


@needs_cli
def test_messages_are_the_clis(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(RELATIVE).read().replace("step: 1.0e-3", "stepp: 1.0e-3"))
    r = subprocess.run([CLI, "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    with pytest.raises(multilift.ScenarioError) as e:
        multilift.load_scenario(str(bad))
    assert r.stderr.strip() == f"multilift: error: {e.value}"
    assert e.value.key == "integrator.stepp" and e.value.line > 0
    with pytest.raises(ValueError, match="cannot open the file"):
        multilift.load_scenario(tmp_path / "missing.yaml")


@needs_cli
def test_every_rejected_key_is_in_errors(tmp_path):
    # docs/scenarios.md, "All errors at once": the CLI's lines, and one dict per key.
    bad = tmp_path / "bad.yaml"
    text = open(RELATIVE).read()
    text = text.replace("step: 1.0e-3", "stepp: 1.0e-3").replace("duration: ", "duration: -", 1)
    bad.write_text(text)
    r = subprocess.run([CLI, "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    with pytest.raises(multilift.ScenarioError) as e:
        multilift.load_scenario(str(bad))
    err = e.value
    assert err.count == 2 and len(err.errors) == 2
    assert [x["key"] for x in err.errors] == ["duration", "integrator.stepp"]
    assert all(x["file"] == str(bad) and x["line"] > 0 for x in err.errors)
    assert err.errors[0]["line"] < err.errors[1]["line"]
    assert (err.key, err.line, err.message) == tuple(err.errors[0][k]
                                                     for k in ("key", "line", "message"))
    lines = str(err).split("\n")
    assert r.stderr.splitlines() == [f"multilift: error: {x}" for x in lines]
    assert lines[-1] == f"{bad}: 2 errors"


def test_dict_input_is_named_dict():
    d = multilift.load_scenario(FREE_FALL).to_dict()
    d["vehicles"][0]["mass"] = "heavy"
    with pytest.raises(ValueError, match=r"^<dict>:\d+: vehicles\.1\.mass: "):
        multilift.load_scenario(d)
    del d["duration"]
    with pytest.raises(ValueError, match="duration"):
        multilift.load_scenario(d)


def test_failed_edit_stays_until_fixed():
    s = multilift.load_scenario(RELATIVE)
    s.duration = -1
    with pytest.raises(ValueError, match="duration"):
        s.validate()
    s.duration = 0.05
    assert multilift.run(s).ok


def test_edits_are_checked_by_the_field_list():
    s = multilift.load_scenario(RELATIVE)
    s.controller.gains.k_q = -1
    with pytest.raises(multilift.ScenarioError) as e:
        s.validate()
    assert e.value.key == "controller.gains.k_q" and "(set in Python)" in str(e.value)
    s.controller.gains.k_q = 16  # the file's value again: the rejected edit left nothing
    s.validate()
    assert s.controller.gains.k_q == 16
    keys = [f["key"] for f in s.fields("controller.gains")]
    assert keys == ["k_y", "k_ydot", "k_q", "k_omega", "k_R", "k_Omega", "epsilon", "attitude"]
    gains = s.fields("controller.gains")
    assert all(f["kind"] == "number" and f["doc"] for f in gains if f["key"] != "attitude")
    assert [f["kind"] for f in gains if f["key"] == "attitude"] == ["section"]
    assert [f["unit"] for f in s.fields("vehicles.2") if f["key"] == "mass"] == ["kg"]
    assert "heading" in [f["key"] for f in s.fields("controller")]
    s.controller.type = "inertial"  # pending: the keys are those of the new type
    keys = [f["key"] for f in s.fields("controller")]
    assert "formation_rate" in keys and "heading" not in keys
    with pytest.raises(ValueError, match="not a section"):
        s.fields("duration")
    assert "controller.gains.k_q" in s.help("controller.gains")


# ---- scenario objects ----------------------------------------------------------------------
def test_scenario_access_and_copies():
    s = multilift.load_scenario(RELATIVE)
    assert s.n == 4 and s.controller.type == "relative"
    assert s["controller"]["gains"]["k_q"] == s.controller.gains.k_q == 16
    gains = s.controller.gains
    c = s.copy()
    gains.k_q = 12.5
    s.validate()
    assert s.controller.gains.k_q == 12.5 and gains.k_q == 12.5  # views stay attached
    assert c.controller.gains.k_q == 16
    s.vehicles[0].link_direction = [0.6, 0.0, 0.8 + 1e-12]  # within tolerance, normalised
    s.validate()
    assert abs(np.linalg.norm(s.vehicles[0].link_direction) - 1.0) < 1e-15
    assert "controller.gains.k_q=12.5" in s.overrides
    again = multilift.load_scenario(s.to_dict())  # re-normalised: equal to rounding
    assert again.controller.to_dict() == s.controller.to_dict()
    assert np.allclose(again.vehicles[3].link_direction, s.vehicles[3].link_direction,
                       rtol=0, atol=1e-15)
    assert json.loads(s.to_json()) == s.to_dict()


def test_dict_scenario_runs_like_the_file(relative, relative_run):
    # Equal to rounding: loading the resolved dict normalises q_i(0) once more.
    r = multilift.run(relative.to_dict())
    assert np.allclose(r.data, relative_run.data, rtol=1e-6, atol=1e-7)


# ---- arrays ---------------------------------------------------------------------------------
def test_result_shapes_and_dtypes(relative_run):
    r, n = relative_run, 4
    N = len(r)
    assert N == 31 and r.n == n and r.ok and r.error == "" and r.steps == 300
    shapes = {
        "t": (N,), "y": (N, 3), "y_dot": (N, 3), "y_d": (N, 3), "q": (N, n, 3),
        "omega": (N, n, 3), "R": (N, n, 3, 3), "Omega": (N, n, 3), "f": (N, n),
        "M": (N, n, 3), "tension": (N, n), "x": (N, n, 3), "energy": (N,),
        "kinetic_internal": (N,), "power": (N,), "e_y": (N,), "e_ydot": (N,), "F_d": (N, 3),
        "q_d": (N, n, 3), "mu": (N, n, 3), "e_q": (N, n), "e_omega": (N, n), "e_R": (N, n),
        "e_Omega": (N, n), "psi": (N, n)}
    for name, shape in shapes.items():
        a = getattr(r, name)
        assert a.shape == shape, name
        assert a.dtype == np.float64 and a.flags.c_contiguous, name
    assert r.data.shape == (N, len(r.columns)) and r.data.dtype == np.float64
    assert np.array_equal(r.t, r["t"])
    assert np.array_equal(r.q[:, 1, 2], r["q2_z"])
    assert np.array_equal(r.R[:, 3, 1, 2], r["R4_23"])
    assert np.array_equal(r.tension[:, 1], r["tension2"])
    assert np.array_equal(r.psi[:, 2], r["psi3"])
    with pytest.raises(KeyError, match="tension9"):
        r["tension9"]


def test_open_loop_has_no_controller_arrays():
    r = multilift.run(multilift.load_scenario(FREE_FALL, ["duration=0.1"]))
    assert r.e_y is None and r.psi is None and r.q_d is None
    assert r.q.shape == (len(r), r.n, 3)


def test_to_pandas(relative_run):
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            relative_run.to_pandas()
        return
    df = relative_run.to_pandas()
    assert list(df.columns) == relative_run.columns
    assert np.array_equal(df["tension2"].to_numpy(), relative_run["tension2"])


def test_failed_run_returns_rows_so_far():
    # Open loop with a huge moment: the attitude spins up until the state is not finite.
    s = multilift.load_scenario(FREE_FALL, ["duration=5", "controller.moment=[[1e200, 0, 0]]"])
    r = multilift.run(s)
    assert not r.ok and "non-finite" in r.error and r.status == r.error
    assert 0 < len(r) and r.t[-1] < 5.0
    assert r.summary["status"] == r.error


# ---- threads --------------------------------------------------------------------------------
def test_run_releases_the_gil():
    # Long enough (about 0.3 s of stepping, 30 simulated seconds) that a scheduling pause
    # of the main thread under a parallel ctest does not look like a held GIL.
    s = multilift.load_scenario(RELATIVE, ["duration=30"])
    done = {}
    worker = threading.Thread(target=lambda: done.setdefault("r", multilift.run(s)))
    gaps, last = [], time.perf_counter()
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
        time.sleep(0.001)
    worker.join()
    wall = done["r"].wall_seconds
    assert wall > 0.05
    # Holding the GIL would stall this loop for the whole run.
    assert max(gaps) < 0.5 * wall, (max(gaps), wall)


def test_parallel_runs_equal_sequential():
    scenarios = [multilift.load_scenario(RELATIVE, ["duration=0.2", f"controller.gains.k_q={k}"])
                 for k in (8, 16, 24)]
    seq = [multilift.run(s) for s in scenarios]
    results = [None] * len(scenarios)

    def work(i):
        results[i] = multilift.run(scenarios[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(scenarios))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(seq, results):
        assert np.array_equal(a.data, b.data)


# ---- stepping -------------------------------------------------------------------------------
def test_simulator_reproduces_run(relative, relative_run):
    sim = multilift.Simulator(relative)
    state = sim.reset()
    assert state["q"].shape == (4, 3) and state["R"].shape == (4, 3, 3)
    assert np.array_equal(state["y"], relative_run.y[0])
    stride = sim.log_stride
    for k in range(1, len(relative_run)):
        t = sim.step(stride)
        assert t == relative_run.t[k]
        x = sim.state
        assert np.array_equal(x["y"], relative_run.y[k])
        assert np.array_equal(x["q"], relative_run.q[k])
        assert np.array_equal(x["R"], relative_run.R[k])
    assert sim.done and sim.steps == relative_run.steps
    sample = sim.sample()
    assert np.array_equal(sample["tension"], relative_run.tension[-1])
    assert np.array_equal(sample["f"], relative_run.f[-1])
    assert sample["channels"]["psi2"] == relative_run["psi2"][-1]
    for key, value in relative_run.final_state.items():
        assert np.array_equal(value, sim.state[key])


def test_simulator_with_rotors_reproduces_run():
    # The lagged rotors are state, primed from the first command after reset; the
    # sample holds the rotor channels of the vehicles that have rotors.
    s = multilift.load_scenario(REALISTIC, overrides=["duration=0.2"])
    run = multilift.run(s)
    assert run.ok, run.error
    assert run.rotor_thrust.shape == (len(run), 4, 4)
    assert run.channels["rotor_thrust"]["vehicles"] == [1, 2, 3, 4]
    assert run.wind.shape == (len(run), 3)
    sim = multilift.Simulator(s)
    for _ in range(2):
        sim.reset()
        sim.step(sim.scenario_steps)
        assert np.array_equal(sim.state["y"], run.y[-1])
        assert sim.state["rotor_thrust"].shape == (4, 4)
        assert np.array_equal(sim.sample()["rotor_thrust"], run.rotor_thrust[-1])
    # The first 0.2 s of this run are saturated (its header: the first 0.3 s).
    assert run.summary["figures"]["saturation_time1"] > 0.1


def test_state_is_a_copy_and_settable(relative):
    sim = multilift.Simulator(relative)
    x = sim.state
    x["y"][0] = 99.0
    assert sim.state["y"][0] == 1.0
    sim.state = {"y": [0.5, 0.0, 0.0]}
    assert sim.state["y"][0] == 0.5 and sim.time == 0.0
    with pytest.raises(ValueError, match=r"state\['q'\].*\(4, 3\)"):
        sim.state = {"q": np.zeros((3, 3))}
    with pytest.raises(ValueError, match="unknown key 'z'"):
        sim.state = {"z": [0, 0, 0]}


ROPE = """
name: rope
duration: 0.2
payload: {mass: 0.5}
vehicles:
  - {mass: 1.5, inertia: [0.082, 0.0845, 0.1377], link_length: 1,
     link: {type: elastic, stiffness: 200}}
  - {mass: 1.5, inertia: [0.082, 0.0845, 0.1377], link_length: 1, link_direction: [0.6, 0, 0.8],
     link: {type: cable, distance: 0.9}}
controller: {type: open-loop, thrust: [19.62, 0]}
"""


def test_state_holds_the_links_modes():
    # An elastic cable starts loose at its length (mode 1) and pulls once stretched (2); a
    # cable given shorter than its length starts slack (1). The modes read and set as the
    # other parts do, and a mode a link does not have is refused.
    sim = multilift.Simulator(multilift.parse_scenario(ROPE))
    x = sim.state
    assert x["slack"].shape == (2, 1) and x["r"].shape == (2, 3)
    assert list(x["slack"][:, 0]) == [1.0, 1.0]
    sim.step(50)
    assert sim.state["slack"][0, 0] == 2.0, "the rope pulls"
    assert sim.sample()["stretch"].shape == (1,)
    with pytest.raises(ValueError, match="has no mode 0"):
        sim.state = {"slack": [[0.0], [1.0]]}
    with pytest.raises(ValueError, match="whole number"):
        sim.state = {"slack": [[1.5], [1.0]]}
    sim.state = {"slack": [[1.0], [0.0]]}  # the cable taken up at its length by hand
    assert list(sim.state["slack"][:, 0]) == [1.0, 0.0]


def test_external_force_on_the_load(relative):
    a, b = multilift.Simulator(relative), multilift.Simulator(relative)
    a.reset(), b.reset()
    b.set_external_force(load=[0.0, 0.0, 0.0])
    a.step(50), b.step(50)
    assert np.array_equal(a.state["y"], b.state["y"])
    b.set_external_force(load=[2.0, 0.0, 0.0])
    a.step(50), b.step(50)
    assert b.state["y"][0] > a.state["y"][0]
    b.set_external_force(vehicles=np.ones((4, 3)))
    b.step(1)
    with pytest.raises(ValueError, match="vehicles"):
        b.set_external_force(vehicles=np.ones((3, 3)))


def test_reset_initial_perturbation_is_seeded(relative):
    sim = multilift.Simulator(relative, initial_perturbation=0.05)
    x1, x2 = sim.reset(seed=3), sim.reset(seed=3)
    x3 = sim.reset(seed=4)
    for k in ("q", "omega", "R"):
        assert np.array_equal(x1[k], x2[k])
    assert not np.array_equal(x1["q"], x3["q"])
    assert np.allclose(np.linalg.norm(x1["q"], axis=1), 1.0, atol=1e-15)
    R = x1["R"]
    assert np.allclose(R @ np.transpose(R, (0, 2, 1)), np.eye(3), atol=1e-14)
    assert sim.seed == 4
    assert np.array_equal(sim.reset(initial_perturbation=0)["q"],
                          multilift.initial_state(relative)["q"])


def test_the_old_name_noise_still_works_with_a_deprecation_warning(relative):
    """noise= is kept one release: the same draws as initial_perturbation=, and a warning."""
    new = multilift.Simulator(relative, initial_perturbation=0.05).reset(seed=7)
    with pytest.warns(DeprecationWarning, match="initial_perturbation"):
        sim = multilift.Simulator(relative, noise=0.05)
    old = sim.reset(seed=7)
    for k in ("q", "omega", "R"):
        assert np.array_equal(new[k], old[k])
    with pytest.warns(DeprecationWarning):
        assert sim.noise == 0.05
    with pytest.warns(DeprecationWarning):
        assert np.array_equal(sim.reset(seed=7, noise=0.05)["q"], new["q"])
    with pytest.warns(DeprecationWarning):
        env = multilift.Env(relative, noise=0.05)
    assert env.sim.initial_perturbation == 0.05
    with pytest.warns(DeprecationWarning):
        obs, _ = env.reset(seed=7, options={"noise": 0.05})
    assert np.array_equal(obs, env.reset(seed=7, options={"initial_perturbation": 0.05})[0])
    with pytest.raises(TypeError, match="not both"):
        multilift.Simulator(relative, initial_perturbation=0.1, noise=0.05)
    with pytest.raises(ValueError, match="unknown options"):
        env.reset(options={"initial_perturbaton": 0.05})


def test_step_failure_raises_simulation_error():
    sim = multilift.Simulator(multilift.load_scenario(FREE_FALL, ["duration=5"]))
    sim.set_inputs([[0.0, 1e200, 0.0, 0.0]], mode="replace")
    with pytest.raises(multilift.SimulationError, match="non-finite"):
        sim.step(5000)
    assert np.all(np.isfinite(sim.state["R"]))


# ---- the environment: tests/python/test_env.py -----------------------------------------------


# ---- one piece alone --------------------------------------------------------------------------
def test_controller_and_dynamics_alone(relative, relative_run):
    c = multilift.controller(relative)
    x0 = multilift.initial_state(relative)
    f, M = c.compute(x0, 0.0)
    assert f.shape == (4,) and M.shape == (4, 3)
    assert np.array_equal(f, relative_run.f[0]) and np.array_equal(M, relative_run.M[0])
    d = c.details({}, 0.0)  # missing entries: the initial state
    assert np.array_equal(d["f"], f) and d["R_c"].shape == (4, 3, 3)
    assert np.array_equal(d["psi"], relative_run.psi[0])
    acc = multilift.dynamics(relative, x0, {"f": f, "M": M})
    assert acc["y_ddot"].shape == (3,) and acc["omega_dot"].shape == (4, 3)
    assert np.array_equal(acc["tension"], relative_run.tension[0])
    assert acc["energy"] == relative_run.energy[0]
    # Free fall: no input, no external force -> the load falls at g and links go slack.
    model = multilift.Model(FREE_FALL)
    free = model.dynamics({}, {})
    assert np.allclose(free["y_ddot"], [0.0, 0.0, model.g], atol=1e-12)
    assert np.allclose(free["tension"], 0.0, atol=1e-12)
    with pytest.raises(ValueError, match=r"inputs\['f'\]"):
        multilift.dynamics(relative, x0, {"f": [1.0, 2.0]})


# ---- plots ----------------------------------------------------------------------------------
@needs_cli
def test_plot_makes_the_cli_figures(tmp_path, relative_run):
    pytest.importorskip("matplotlib")
    cli_dir = tmp_path / "cli"
    cli_run(RELATIVE, cli_dir, ["duration=0.3"])
    subprocess.run([CLI, "plot", str(cli_dir)], check=True, capture_output=True)
    paths = multilift.plot(relative_run, tmp_path / "py")
    assert paths[-1] == str(tmp_path / "py" / "replay.html")  # the replay page, last
    names = sorted(os.path.basename(p) for p in paths[:-1])
    assert names == sorted(os.listdir(cli_dir / "figures"))
    for name in names:
        if name.endswith(".svg"):
            assert (tmp_path / "py" / name).read_bytes() == (cli_dir / "figures" / name).read_bytes()
    again = multilift.plot(str(cli_dir), tmp_path / "again")
    assert len(again) == len(names) + 1 and again[-1] == str(cli_dir / "replay.html")
    assert len(multilift.plot(relative_run, tmp_path / "figures-only", replay=False)) == len(names)


def test_run_into_a_folder_removes_what_an_earlier_run_left(tmp_path):
    # A replay page or figures of another run must not stay beside the new trajectory.
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "load_position.png").write_bytes(b"old")
    (tmp_path / "replay.html").write_text("old")
    (tmp_path / "notes.txt").write_text("mine")
    r = multilift.run(multilift.load_scenario(RELATIVE, overrides=["duration=0.05"]), tmp_path)
    assert r.ok
    assert not (tmp_path / "figures").exists() and not (tmp_path / "replay.html").exists()
    assert (tmp_path / "notes.txt").read_text() == "mine"  # only the run's own outputs go
    assert (tmp_path / "trajectory.csv").exists() and (tmp_path / "summary.json").exists()


def test_none_switches_a_section_off_as_set_null_does():
    path = os.path.join(REPO, "scenarios", "realistic-relative-n4.yaml")
    s = multilift.load_scenario(path)
    assert "sensing" in s.to_dict() and "environment" in s.to_dict()
    s.set("sensing", None)
    assert "sensing" not in s.to_dict()
    off = multilift.load_scenario(path, ["environment=null"])
    assert off.to_dict().get("environment") is None
    with pytest.raises(multilift.ScenarioError, match="missing required key 'payload'"):
        multilift.load_scenario(path, ["payload=null"])


def test_a_run_whose_rows_would_not_fit_in_memory_is_refused_before_writing(tmp_path):
    """A Result keeps every row in memory: duration 1e7 s logs 1e9 rows of 39 values
    (312 GB). Before, the reservation failed as a bare 'MemoryError: std::bad_alloc'; now
    the error says what and why, nothing is written, and `python3 -m multilift run` exits
    2 with it (bad input, as the command line's cost limit refuses the same run)."""
    from conftest import PYTHON, python_env
    free_fall = os.path.join(REPO, "scenarios", "free-fall-check.yaml")
    s = multilift.load_scenario(free_fall, ["duration=1e7"])
    with pytest.raises(MemoryError, match=r"1e\+09 rows of 39 values in memory.*log less often"):
        multilift.run(s, tmp_path / "out")
    assert not (tmp_path / "out").exists()
    py = subprocess.run([PYTHON, "-m", "multilift", "run", free_fall, "-o", tmp_path / "py",
                         "--no-report", "--set", "duration=1e7"], capture_output=True,
                        text=True, env=python_env())
    assert py.returncode == 2 and "log less often" in py.stderr, py.stderr
    assert not (tmp_path / "py").exists()


def test_plot_refuses_a_snapshot_time_the_command_line_refuses(tmp_path):
    """multilift.plot(r, at=-1), at=nan and at=inf were accepted, where `multilift plot
    --at` refuses a time below 0: refused before anything is drawn or written."""
    import math
    r = multilift.run(multilift.load_scenario(
        os.path.join(REPO, "scenarios", "free-fall-check.yaml"), ["duration=0.01"]))
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="at must be a finite time >= 0 s"):
            multilift.plot(r, tmp_path / "figures", at=bad)
    with pytest.raises(TypeError, match="at is a time"):
        multilift.plot(r, tmp_path / "figures", at="soon")
    assert not (tmp_path / "figures").exists()


def test_a_channel_of_a_vehicle_the_run_does_not_have_is_an_index_error():
    # Before: None, as for a channel the run did not log, so a typo passed for "not logged".
    r = multilift.run(multilift.load_scenario(
        os.path.join(REPO, "scenarios", "paper-relative-n4.yaml"), ["duration=0.01"]))
    assert r.channel("q", 4).shape == (2, 3)
    for bad in (0, 5, 9):
        with pytest.raises(IndexError, match=r"no vehicle .* \(vehicles 1 to 4\)"):
            r.channel("q", bad)
    assert r.channel("no-such-channel", 9) is None
