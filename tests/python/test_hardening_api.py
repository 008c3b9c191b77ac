"""The Python module under Ctrl-C, threads and bad arguments (docs/hardening.md): SIGINT
ends run, Simulator.step and Env.step within milliseconds with the partial result kept,
a Simulator shared by two threads says so, and every argument is checked."""

import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import multilift

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PAPER = os.path.join(ROOT, "scenarios", "paper-relative-n4.yaml")
# How late the KeyboardInterrupt may come after SIGINT. The loops ask every 8 steps (a
# sweep's cases every 64) of about 0.05 ms each, so a few milliseconds; 0.1 s leaves room
# for a loaded machine. Under the sanitizers (MULTILIFT_SANITIZED) a step is about 40
# times slower, and so is the allowance.
LATE = 4.0 if os.environ.get("MULTILIFT_SANITIZED") else 0.1


def interrupted_in_a_child(body, ready="go.wait(); time.sleep(0.2)"):
    """Runs `body` (Python using multilift) in a fresh interpreter that sends itself
    SIGINT from another thread once `ready` (Python code) has run: by default 0.2 s after
    the body sets `go`, which it does inside its try, just before the long call (a fixed
    delay from the start could fall into the imports on a loaded machine); returns what
    it printed (one JSON line)."""
    code = textwrap.dedent(f"""
        import json, os, signal, threading, time
        import multilift
        PAPER = {PAPER!r}
        go = threading.Event()
        def interrupt():
            global sent
            {ready}
            sent = time.monotonic()
            os.kill(os.getpid(), signal.SIGINT)
        sent = None
        threading.Thread(target=interrupt, daemon=True).start()
    """) + textwrap.dedent(body)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, env=os.environ)
    assert r.returncode == 0, r.stderr
    import json
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_ctrl_c_ends_run_at_once_with_the_rows_so_far():
    out = interrupted_in_a_child("""
        s = multilift.load_scenario(PAPER, ["duration=1000"])
        try:
            go.set()
            multilift.run(s)
            print(json.dumps({"raised": False}))
        except KeyboardInterrupt as exc:
            late = time.monotonic() - sent
            r = exc.result
            print(json.dumps({"raised": True, "late": late, "rows": len(r), "ok": r.ok,
                              "error": r.error, "t_final": r.t_final}))
    """)
    assert out["raised"]
    assert out["late"] < LATE
    assert out["rows"] > 1 and not out["ok"]  # more than the row at t = 0
    assert "interrupted" in out["error"]
    assert 0.0 < out["t_final"] < 1000.0


def test_ctrl_c_ends_simulator_step_keeping_the_steps_taken():
    out = interrupted_in_a_child("""
        sim = multilift.Simulator(PAPER)
        try:
            go.set()
            sim.step(10**9)
            print(json.dumps({"raised": False}))
        except KeyboardInterrupt as exc:
            late = time.monotonic() - sent
            print(json.dumps({"raised": True, "late": late, "steps": exc.steps,
                              "now": sim.steps, "t": exc.time}))
    """)
    assert out["raised"] and out["late"] < LATE
    assert out["steps"] == out["now"] > 0 and out["t"] > 0


def test_ctrl_c_ends_env_step():
    out = interrupted_in_a_child("""
        env = multilift.Env(PAPER, substeps=10**8)
        env.reset()
        try:
            go.set()
            env.step(None)
            print(json.dumps({"raised": False}))
        except KeyboardInterrupt:
            print(json.dumps({"raised": True, "late": time.monotonic() - sent}))
    """)
    assert out["raised"] and out["late"] < LATE


def test_ctrl_c_ends_vector_env_step_on_every_thread():
    out = interrupted_in_a_child("""
        venv = multilift.VectorEnv(PAPER, 4, substeps=10**8, threads=2)
        venv.reset()
        try:
            go.set()
            venv.step(__import__("numpy").zeros((4, 16)))
            print(json.dumps({"raised": False}))
        except KeyboardInterrupt:
            late = time.monotonic() - sent
            print(json.dumps({"raised": True, "late": late,
                              "steps": [int(s.steps) for s in venv.sims]}))
    """)
    assert out["raised"] and out["late"] < LATE
    # the two running stop within a few steps; the two waiting for a thread never start
    assert sorted(k > 0 for k in out["steps"]) == [False, False, True, True]
    assert max(out["steps"]) < 10**8


def test_ctrl_c_ends_run_many_with_every_partial_result():
    out = interrupted_in_a_child("""
        s = multilift.load_scenario(PAPER, ["duration=1000"])
        try:
            go.set()
            multilift.run_many([s, s, s], jobs=2)
            print(json.dumps({"raised": False}))
        except KeyboardInterrupt as exc:
            late = time.monotonic() - sent
            print(json.dumps({"raised": True, "late": late,
                              "errors": [r.error for r in exc.results],
                              "rows": [len(r) for r in exc.results]}))
    """)
    assert out["raised"] and out["late"] < LATE
    # the third waited for a thread: it ends at once, with its row at t = 0 or none
    assert all("interrupted" in e for e in out["errors"][:2]) and min(out["rows"][:2]) > 1


def test_ctrl_c_ends_a_sweep_keeping_its_journal(tmp_path):
    sweep = tmp_path / "long.yaml"
    sweep.write_text(f"base: {PAPER}\nset: {{duration: 100}}\n"
                     "grid: {controller.gains.epsilon: [0.2, 0.3, 0.4, 0.5]}\n")
    out = interrupted_in_a_child(f"""
        try:
            multilift.sweep({str(sweep)!r}, jobs=2, output={str(tmp_path / "out")!r})
            print(json.dumps({{"raised": False}}))
        except KeyboardInterrupt:
            print(json.dumps({{"raised": True, "late": time.monotonic() - sent}}))
    """, ready=f"while not os.path.exists({str(tmp_path / 'out' / 'journal.csv')!r}): "
                "time.sleep(0.01)")
    assert out["raised"] and out["late"] < LATE
    assert (tmp_path / "out" / "journal.csv").exists()


class InterruptedReference(multilift.Reference):
    """y_d at rest at the origin until t = 0.5 s, where a Ctrl-C arrives inside it."""

    def evaluate(self, t, order):
        if t > 0.5:
            raise KeyboardInterrupt
        return np.zeros((order + 1, 3))


def test_ctrl_c_inside_a_python_reference_is_raised_not_swallowed():
    # Before: run returned ok=False, "the Python reference raised: KeyboardInterrupt",
    # and a loop over runs could not be stopped.
    s = multilift.load_scenario(PAPER, ["duration=1"])
    with pytest.raises(KeyboardInterrupt) as info:
        multilift.run(s, reference=InterruptedReference())
    r = info.value.result
    assert not r.ok and "interrupted" in r.error and 0.4 < r.t_final <= 0.5 + 1e-9
    sim = multilift.Simulator(s, reference=InterruptedReference())
    with pytest.raises(KeyboardInterrupt):
        sim.step(2000)
    assert sim.time == pytest.approx(0.5)  # the step that asked is not taken
    sim.reset()
    sim.step(10)  # usable again


def test_a_simulator_used_by_two_threads_at_once_says_so():
    sim = multilift.Simulator(PAPER)
    errors = []
    started = threading.Event()

    def long_steps():
        started.set()
        sim.step(20_000)

    t = threading.Thread(target=long_steps)
    t.start()
    started.wait()
    # The first thread is inside step() (the GIL released) for about a second once it
    # has taken a step (steps is read without entering); the second is refused for as
    # long as that lasts, then may go on.
    while sim.steps == 0 and t.is_alive():
        pass
    while t.is_alive() and not errors:
        try:
            sim.sample()
        except RuntimeError as exc:
            errors.append(str(exc))
    t.join()
    assert errors and "two threads at once" in errors[0]
    assert sim.steps == 20_000
    sim.step(1)  # the first thread is done: usable again


@pytest.mark.parametrize("size", [-1.0, math.nan, math.inf, 1e308, 7.0])
def test_an_initial_perturbation_that_is_not_a_size_is_refused(size):
    with pytest.raises(ValueError, match="initial_perturbation"):
        multilift.Simulator(PAPER, initial_perturbation=size)
    sim = multilift.Simulator(PAPER)
    with pytest.raises(ValueError, match="initial_perturbation"):
        sim.reset(initial_perturbation=size)
    # The old name is the one the message gives when it was used.
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match="noise"):
        multilift.Simulator(PAPER, noise=size)


@pytest.mark.parametrize("seed,error", [("x", TypeError), (-1, ValueError),
                                        (math.nan, TypeError), (1.5, TypeError),
                                        (True, TypeError)])
def test_a_seed_that_is_not_a_whole_number_is_refused(seed, error):
    # Recorded (sim.seed) even when nothing is drawn from it: refused either way.
    sim = multilift.Simulator(PAPER)
    with pytest.raises(error, match="seed"):
        sim.reset(seed=seed)
    with pytest.raises(error, match="seed"):
        sim.reset(seed=seed, initial_perturbation=0.1)
    assert sim.reset(seed=3) is not None and sim.seed == 3


def test_forces_and_states_that_are_not_finite_real_numbers_are_refused():
    sim = multilift.Simulator(PAPER)
    with pytest.raises(ValueError, match="load: every entry must be finite"):
        sim.set_external_force(load=[math.nan, 0, 0])
    with pytest.raises(ValueError, match="vehicles: every entry must be finite"):
        sim.set_external_force(vehicles=np.full((4, 3), math.inf))
    with pytest.raises(TypeError, match="complex"):
        sim.set_external_force(load=[1j, 0, 0])
    x = sim.state
    y = x["y"].astype(complex)
    y[0] += 1e-3j
    with pytest.raises(TypeError, match="state\\['y'\\]: expected real numbers"):
        sim.state = {"y": y}
    assert np.array_equal(sim.state["y"], x["y"])  # unchanged


def test_step_counts_are_whole_numbers():
    sim = multilift.Simulator(PAPER)
    with pytest.raises(TypeError, match="integer"):
        sim.step(1.5)
    with pytest.raises(ValueError):
        sim.step(-1)
    assert sim.steps == 0
    sim.step(np.int64(2))
    assert sim.steps == 2


def test_env_substeps_must_be_at_least_one():
    with pytest.raises(ValueError, match="substeps"):
        multilift.Env(PAPER, substeps=0)
    with pytest.raises(TypeError, match="substeps"):
        multilift.Env(PAPER, substeps=2.5)
    assert multilift.Env(PAPER).substeps == 10  # log.every / step, the default


def test_a_non_finite_action_is_named_not_run():
    sim = multilift.Simulator(PAPER)
    action = np.zeros((4, 4))
    action[2, 3] = math.nan
    with pytest.raises(ValueError, match="vehicle 3's M\\[2\\] is nan"):
        sim.set_inputs(action)
    env = multilift.Env(PAPER)
    env.reset()
    with pytest.raises(ValueError, match="finite"):
        env.step(action)


def test_a_state_that_is_not_finite_is_named_so_and_never_minus_nan():
    # A NaN velocity: F_d of (16) is NaN, which is no zero force (as it was once reported).
    sim = multilift.Simulator(PAPER)
    x = sim.state
    x["y_dot"] = np.array([math.nan, 0.0, 0.0])
    sim.state = x
    with pytest.raises(multilift.SimulationError, match="not finite") as info:
        sim.step(1)
    assert "F_d = 0" not in str(info.value)
    # A NaN link in the inertial mode: the singularity test of (21) prints its measure.
    sim = multilift.Simulator(os.path.join(ROOT, "scenarios", "paper-inertial-n4.yaml"))
    x = sim.state
    x["q"][0] = [-math.nan, 0.0, 1.0]
    sim.state = x
    with pytest.raises(multilift.SimulationError) as info:
        sim.step(1)
    assert "-nan" not in str(info.value)


def test_an_alias_bomb_is_refused_by_parse_scenario_within_a_second():
    # Python reads YAML through the same loader as the command line: the 570 bytes that
    # took 46 s (and could not be interrupted) are refused at the alias that passes the
    # node limit, after microseconds of parsing; 1 s allows a loaded machine.
    path = os.path.join(ROOT, "tests", "data", "fuzz", "scenario",
                        "alias-bomb-nine-levels-of-ten-aliases.yaml")
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    start = time.monotonic()
    with pytest.raises(multilift.ScenarioError, match=r"bomb\.yaml:7: the alias \*a5 makes "
                       "the document hold more than 2000000 nodes"):
        multilift.parse_scenario(text, "bomb.yaml")
    assert time.monotonic() - start < 1.0


def test_vector_env_sizes_beyond_the_limits_are_refused_before_anything_is_built():
    # 10**5 environments ran out of memory after minutes ("std::bad_alloc"), 10**6 threads
    # never finished starting; both are refused at once (0.2 s allows a loaded machine:
    # the check comes before any Simulator is built).
    start = time.monotonic()
    with pytest.raises(ValueError, match="num_envs must be at most 10000"):
        multilift.VectorEnv(PAPER, num_envs=10**5)
    with pytest.raises(ValueError, match="num_envs must be at most 10000"):
        multilift.VectorEnv([PAPER] * 10_001)
    with pytest.raises(ValueError, match="threads must be at most 4096"):
        multilift.VectorEnv(PAPER, num_envs=2, threads=10**6)
    assert time.monotonic() - start < 2.0
    # The C++ pool refuses as much itself (run_many and sweep reach it with their jobs).
    with pytest.raises(ValueError, match="at most 4096"):
        multilift.run_many([multilift.load_scenario(PAPER)] * 4097, jobs=10**6)
