"""A rigid-body load through the compiled module and the command line (pytest).

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_rigid_body_api.py

The keys of docs/model.md §15 in Scenario, the state's R0 and Omega0 in Simulator, the
observation parts R0 and Omega0 of Env and VectorEnv, and a shipped run read back by the
run reader and the replay data (whose attachment points are checked against
y + R_0 ρ_i computed here from the CSV's own columns).
"""

import csv
import json
import os
import subprocess

import numpy as np
import pytest

from conftest import REPO, require_core

require_core()

import multilift  # noqa: E402
from multilift import runio  # noqa: E402
from multilift.env import Env  # noqa: E402
from multilift.replay import replay_data  # noqa: E402
from multilift.vector_env import VectorEnv  # noqa: E402

TOSS = os.path.join(REPO, "scenarios", "rigid-body-toss-n3-cables.yaml")
CLI = os.environ.get("MULTILIFT_BIN", os.path.join(REPO, "build", "multilift"))


def test_scenario_reads_the_rigid_body_keys_and_the_default_inertia():
    s = multilift.load_scenario(TOSS)
    assert s.payload.type == "rigid-body"
    # A uniform equilateral plate of side 1.2 m and 0.6 kg about its centroid: from the
    # second moments of its vertices v_k (centroid 0), C = (m/12) Σ v_k v_kᵀ,
    # J = tr(C) I - C, an independent form of m s² diag(1/24, 1/24, 1/12).
    v = np.array([vh.attachment for vh in s.vehicles])
    C = 0.6 / 12.0 * sum(np.outer(p, p) for p in v)
    J = np.trace(C) * np.eye(3) - C
    np.testing.assert_allclose(np.array(s.payload.inertia), J, rtol=1e-7, atol=1e-12)


def test_simulator_state_holds_R0_and_Omega0_and_keeps_them():
    sim = multilift.Simulator(TOSS)
    state = sim.state
    np.testing.assert_array_equal(state["R0"], np.eye(3))
    np.testing.assert_array_equal(state["Omega0"], [0.8, 0.4, 1.0])
    sim.step(10)
    saved = {k: np.copy(v) for k, v in sim.state.items()}
    sim.step(10)
    sim.state = saved
    np.testing.assert_array_equal(sim.state["R0"], saved["R0"])
    np.testing.assert_array_equal(sim.state["Omega0"], saved["Omega0"])


def test_point_load_has_no_load_attitude():
    sim = multilift.Simulator(os.path.join(REPO, "scenarios", "tossed-load-n3-cables.yaml"))
    assert "R0" not in sim.state and "Omega0" not in sim.state


def test_env_observes_the_load_attitude_after_the_load_parts():
    env = Env(TOSS)
    assert env.observation_parts[-2:] == ("R0", "Omega0")
    obs, _ = env.reset(seed=3)
    # The load's parts come first, in the order given: y, y_dot, y_d (9), then R0, Omega0.
    np.testing.assert_array_equal(obs[9:18], env.sim.state["R0"].reshape(-1))
    np.testing.assert_array_equal(obs[18:21], env.sim.state["Omega0"])
    obs, *_ = env.step(np.zeros(12))
    np.testing.assert_array_equal(obs[18:21], env.sim.state["Omega0"])
    with pytest.raises(ValueError, match="rigid-body load"):
        Env(os.path.join(REPO, "scenarios", "tossed-load-n3-cables.yaml"),
            observation=("y", "R0"))


def test_vector_env_observes_each_load_attitude():
    venv = VectorEnv(TOSS, num_envs=2, observation=("R0", "Omega0"))
    obs, _ = venv.reset(seed=5)
    assert obs.shape == (2, 12)
    np.testing.assert_array_equal(obs[:, 9:], [[0.8, 0.4, 1.0]] * 2)


def test_a_run_of_the_shipped_scenario_reads_back_with_its_attachment_points(tmp_path):
    out = tmp_path / "toss"
    subprocess.run([CLI, "run", TOSS, "-o", str(out), "--no-report"], check=True,
                   capture_output=True)
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    summary = json.loads((out / "summary.json").read_text())
    rhos = [np.array(v["attachment"]) for v in summary["scenario"]["vehicles"]]
    # Every cable snaps taut once, with an impulse, through the turning load.
    taut = [e for e in summary["cables"]["events"] if e["kind"] == "taut"]
    assert sorted(e["link"] for e in taut) == [1, 2, 3]
    assert all(e["impulse"] > 0 for e in taut)
    run = runio.read_run(str(out))
    data = replay_data(run)
    assert data["payload"]["shape"] == {"triangle": 1.2}
    k = len(rows) // 2
    row = rows[k]
    y = np.array([float(row[f"y_{a}"]) for a in "xyz"])
    R0 = np.array([[float(row[f"R0_{r}{c}"]) for c in "123"] for r in "123"])
    for i, rho in enumerate(rhos):
        p = y + R0 @ rho
        np.testing.assert_allclose(run.attachment_point(i + 1)[k], p, atol=1e-12)
        # Taut after the snaps: the vehicle is l_i = 1 m from its attachment point.
        x = np.array([float(row[f"x{i + 1}_{a}"]) for a in "xyz"])
        assert abs(np.linalg.norm(p - x) - 1.0) < 1e-9


def test_a_sweep_varies_the_body_rate_and_reports_the_load_channels(tmp_path):
    spec = tmp_path / "spin.yaml"
    spec.write_text(f"name: toss-spin\nbase: {TOSS}\n"
                    "grid:\n  payload.body_rate: [[0, 0, 0], [2, 0, 3]]\n"
                    "metrics: [final_W0_z, peak_tension1]\n")
    out = tmp_path / "out"
    subprocess.run([CLI, "sweep", str(spec), "-o", str(out), "--no-report"], check=True,
                   capture_output=True)
    with open(out / "cases.csv", newline="") as f:
        cases = list(csv.DictReader(f))
    assert [c["status"] for c in cases] == ["ok", "ok"]
    # Without a spin and with three symmetric cables nothing turns the plate about e3.
    assert abs(float(cases[0]["final_W0_z"])) < 1e-12
    assert abs(float(cases[1]["final_W0_z"])) > 0.1


TRIANGLE = os.path.join(REPO, "scenarios", "rigid-triangle-n3.yaml")


def test_env_under_the_rigid_body_law_observes_its_attitude_errors():
    env = Env(TRIANGLE)
    parts = env.observation_parts
    assert parts[-4:] == ("R0", "Omega0", "e_R0", "e_Omega0")
    obs, _ = env.reset(seed=1)
    # Load parts first, in the order given: e_y, e_ydot (6), R0 (9), Omega0 (3), e_R0, e_Omega0.
    law = multilift.Simulator(TRIANGLE)
    sample = law.sample()
    np.testing.assert_allclose(obs[18:21], sample["e_R0"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(obs[21:24], sample["e_Omega0"], rtol=0, atol=1e-15)
    assert np.linalg.norm(obs[18:21]) > 1e-3  # the scenario starts tilted
    with pytest.raises(ValueError, match="rigid-body law"):
        Env(TOSS, observation=("e_R0",))
