"""The Python module under Ctrl-C, threads and bad arguments (docs/hardening.md): SIGINT
ends run, Simulator.step and Env.step within milliseconds with the partial result kept,
a Simulator, Env or VectorEnv called by a second thread during a step refuses the call
(never a state half written, never inputs changed under way), and every argument is
checked."""

import itertools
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
        # A step of 10**8 steps needs a scenario that long: a step ends at its duration.
        env = multilift.Env(multilift.load_scenario(PAPER, ["duration=1e5"]), substeps=10**8)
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
        venv = multilift.VectorEnv(multilift.load_scenario(PAPER, ["duration=1e5"]), 4,
                                   substeps=10**8, threads=2)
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


# ---- one thread at a time ------------------------------------------------------------
#
# One thread makes a long call (a step of LONG integrator steps without the GIL, about a
# second) while the test's thread calls the same object. The test's thread first waits
# until a sample() of its own is refused (under_way; sample() was refused before the
# other calls were): the long call is then inside, and it holds its claim until it
# returns, so that every later call is either refused or let in after it, seeing its end.
# Nothing depends on how fast a step is.

LONG = 2_000 if os.environ.get("MULTILIFT_SANITIZED") else 20_000
TWO_THREADS = "two threads at once"
# Long enough that an environment's step of LONG steps does not end its episode.
LONG_FLIGHT = multilift.load_scenario(PAPER, ["duration=100"])


class Background(threading.Thread):
    """call() on a thread of its own, started at once; outcome() waits for it and gives
    back what it returned, or raises what it raised."""

    def __init__(self, call):
        super().__init__(daemon=True)
        self.call, self.result, self.error = call, None, None
        self.start()

    def run(self):
        try:
            self.result = self.call()
        except BaseException as exc:  # handed to the test's thread
            self.error = exc

    def outcome(self):
        self.join()
        if self.error is not None:
            raise self.error
        return self.result


def under_way(probe, worker):
    """True once probe() raised the two-threads RuntimeError (worker is inside its long
    call), False if worker ended first."""
    while worker.is_alive():
        try:
            probe()
        except RuntimeError as exc:
            assert TWO_THREADS in str(exc)
            return True
    return False


def refused_until_let_in(calls, worker, unchanged=lambda: None):
    """Calls the calls {name: call} in turn while worker is inside its long call, each
    refusal followed by unchanged() (a check that it changed nothing), until one is let
    in (the long call is over: it returns what that one gave, and its name) or the
    worker ends (None, None); the refusals of each are counted in `refused`."""
    refused = dict.fromkeys(calls, 0)
    names = itertools.cycle(calls)
    while worker.is_alive():
        name = next(names)
        try:
            got = calls[name]()
        except RuntimeError as exc:
            assert TWO_THREADS in str(exc), exc
            refused[name] += 1
            unchanged()
            continue
        return refused, name, got
    return refused, None, None


def same_state(a, b):
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def unit_links(state):
    return np.max(np.abs(np.linalg.norm(state["q"], axis=1) - 1.0)) <= 1e-12


@pytest.fixture(scope="module")
def long_run():
    """The state and time after LONG steps from the scenario's start, stepped alone."""
    sim = multilift.Simulator(PAPER)
    t = sim.step(LONG)
    return sim.state, t


def test_a_read_during_another_threads_step_is_refused_never_torn(long_run):
    # Before, state was read while the step wrote it: 12 of 200,000 reads had links off
    # the unit sphere by up to 1.5e-4, and every other read was of some state on the way.
    final, t_final = long_run
    sim = multilift.Simulator(PAPER)
    worker = Background(lambda: sim.step(LONG))
    assert under_way(lambda: sim.sample(), worker), "the step ended before a call saw it"
    reads = {"state": lambda: sim.state, "time": lambda: sim.time,
             "steps": lambda: sim.steps, "done": lambda: sim.done,
             "sample": lambda: sim.sample(), "outcome": lambda: sim.outcome,
             "reference": lambda: sim.reference()}
    refused, name, got = refused_until_let_in(reads, worker)
    assert all(refused.values()), refused  # every one was refused while the step ran
    # The one let in came after the step and read its end.
    if name == "state":
        assert unit_links(got) and same_state(got, final)
    elif name in ("time", "steps"):
        assert got == {"time": t_final, "steps": LONG}[name]
    assert worker.outcome() == t_final
    assert same_state(sim.state, final)


def test_a_change_of_inputs_or_forces_during_another_threads_step_is_refused(long_run):
    # Before, set_inputs and set_external_force were taken in the middle of the step,
    # which then went on with other inputs than those it started with.
    final, t_final = long_run
    sim = multilift.Simulator(PAPER)
    worker = Background(lambda: sim.step(LONG))
    assert under_way(lambda: sim.sample(), worker), "the step ended before a call saw it"
    changes = {"set_inputs": lambda: sim.set_inputs(np.full((4, 4), 0.5), mode="add"),
               "replace": lambda: sim.set_inputs(np.zeros((4, 4)), mode="replace"),
               "set_inputs(None)": lambda: sim.set_inputs(None),
               "set_external_force": lambda: sim.set_external_force(load=[3.0, 0.0, 0.0]),
               "set_external_force()": lambda: sim.set_external_force()}
    refused, _, _ = refused_until_let_in(changes, worker)
    assert all(refused.values()), refused
    # The step ran on the inputs it started with: a change let in is for the next one.
    assert worker.outcome() == t_final
    assert same_state(sim.state, final)


def test_a_reset_a_new_state_or_a_step_during_another_threads_step_is_refused(long_run):
    _, t_final = long_run
    sim = multilift.Simulator(PAPER)
    sim.reset(seed=7)
    start = sim.state
    worker = Background(lambda: sim.step(LONG))
    assert under_way(lambda: sim.sample(), worker), "the step ended before a call saw it"
    changes = {"reset": lambda: sim.reset(seed=8),
               "state =": lambda: setattr(sim, "state", {"y": start["y"] + 1.0}),
               "step": lambda: sim.step(1), "run": lambda: sim.run()}
    refused, name, _ = refused_until_let_in(changes, worker,
                                            unchanged=lambda: assert_seed(sim, 7))
    assert all(refused.values()), refused
    # The long step was not cut short, restarted or moved: it returned its own end.
    assert worker.outcome() == t_final
    if name == "reset":
        assert sim.seed == 8 and same_state(sim.state, start)


def assert_seed(sim, seed):
    assert sim.seed == seed  # a refused reset changes nothing, not even the seed


def test_repr_during_another_threads_step_says_the_simulator_is_in_use():
    sim = multilift.Simulator(PAPER)
    worker = Background(lambda: sim.step(LONG))
    assert under_way(lambda: sim.sample(), worker)
    seen = repr(sim)
    worker.outcome()
    assert seen.startswith("<multilift.Simulator n=4, ")
    assert "in use by another thread" in seen or worker.result == sim.time  # or just after
    assert "in use" not in repr(sim)


def test_env_calls_during_another_threads_step_are_refused():
    reference = multilift.Env(LONG_FLIGHT, substeps=LONG)
    reference.reset(seed=3)
    expected = reference.step()
    env = multilift.Env(LONG_FLIGHT, substeps=LONG)
    env.reset(seed=3)
    worker = Background(lambda: env.step())
    assert under_way(lambda: env.sim.sample(), worker), "the step ended before a call saw it"

    def unchanged():
        assert env.sim.seed == 3 and env.np_random_seed == 3

    calls = {"reset": lambda: env.reset(seed=4), "step": lambda: env.step(),
             "sim.state": lambda: env.sim.state,
             "sim.set_inputs": lambda: env.sim.set_inputs(np.ones((4, 4))),
             "sim.reset": lambda: env.sim.reset()}
    refused, _, _ = refused_until_let_in(calls, worker, unchanged)
    assert all(refused.values()), refused
    obs, reward, terminated, truncated, info = worker.outcome()
    assert np.array_equal(obs, expected[0]) and reward == expected[1]
    assert (terminated, truncated) == expected[2:4] and info == expected[4]


def test_vector_env_calls_during_another_threads_step_are_refused():
    # Two environments on two threads: the pool's thread works for the calling thread,
    # whose claim covers both simulators.
    actions = np.zeros((2, 16))
    reference = multilift.VectorEnv(LONG_FLIGHT, 2, substeps=LONG // 2, threads=2)
    reference.reset(seed=5)
    expected = reference.step(actions)
    venv = multilift.VectorEnv(LONG_FLIGHT, 2, substeps=LONG // 2, threads=2)
    venv.reset(seed=5)
    worker = Background(lambda: venv.step(actions))
    assert under_way(lambda: venv.sims[1].sample(), worker), "the step ended before a call saw it"

    def unchanged():
        assert venv.np_random_seed == (5, 6)

    calls = {"reset": lambda: venv.reset(seed=6), "step": lambda: venv.step(actions),
             "sims[0].state": lambda: venv.sims[0].state,
             "sims[1].set_external_force": lambda: venv.sims[1].set_external_force([1, 0, 0])}
    refused, _, _ = refused_until_let_in(calls, worker, unchanged)
    assert all(refused.values()), refused
    got = worker.outcome()
    for a, b in zip(got[:4], expected[:4]):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("kind", ["Env", "VectorEnv"])
def test_close_during_another_threads_step_lets_the_step_finish(kind):
    # Before, the stepping thread failed with AttributeError: its batch was gone.
    def make():
        if kind == "Env":
            return multilift.Env(LONG_FLIGHT, substeps=LONG)
        return multilift.VectorEnv(LONG_FLIGHT, 2, substeps=LONG // 2, threads=2)

    action = None if kind == "Env" else np.zeros((2, 16))
    reference = make()
    reference.reset(seed=1)
    expected = reference.step(action)
    env = make()
    env.reset(seed=1)
    sim = env.sim if kind == "Env" else env.sims[0]
    worker = Background(lambda: env.step(action))
    assert under_way(lambda: sim.sample(), worker), "the step ended before a call saw it"
    env.close()  # returns at once; the step under way finishes, with its results
    got = worker.outcome()
    assert np.array_equal(got[0], expected[0]) and np.array_equal(got[1], expected[1])
    for call in (lambda: env.step(action), lambda: env.reset(), lambda: env.render()):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    env.close()  # twice is fine


def test_one_thread_after_the_other_is_fine_and_a_claim_nests_its_own_calls():
    sim = multilift.Simulator(PAPER)
    Background(lambda: sim.step(10)).outcome()
    Background(lambda: sim.set_inputs(np.zeros((4, 4)))).outcome()
    assert sim.step(1) == pytest.approx(11 * sim.dt)
    with sim._sim.claim():  # this thread's calls nest in its claim, another's are refused
        sim.reset()
        assert sim.steps == 0
        with pytest.raises(RuntimeError, match=TWO_THREADS):
            Background(lambda: sim.state).outcome()
    assert Background(lambda: sim.state).outcome()["y"].shape == (3,)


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
    # A NaN velocity, or a link of -NaN, is refused where it is set, naming the part and
    # the entry (before, it was taken, and the step failed: F_d of (16) NaN, or the
    # singularity test of (21) printing its measure). Never "-nan".
    sim = multilift.Simulator(PAPER)
    x = sim.state
    x["y_dot"] = np.array([math.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"state\['y_dot'\]: every entry must be finite, "
                                         r"found NaN at index 0"):
        sim.state = x
    sim = multilift.Simulator(os.path.join(ROOT, "scenarios", "paper-inertial-n4.yaml"))
    x = sim.state
    x["q"][0] = [-math.nan, 0.0, 1.0]
    with pytest.raises(ValueError) as info:
        sim.state = x
    assert "-nan" not in str(info.value) and "state['q']" in str(info.value)
    # The one-piece functions take states and inputs the same way.
    s = multilift.load_scenario(PAPER)
    with pytest.raises(ValueError, match=r"inputs\['f'\]: every entry must be finite"):
        multilift.dynamics(s, {}, {"f": [math.nan] * 4})
    with pytest.raises(ValueError, match=r"reference: t must be a finite time"):
        multilift.Simulator(PAPER).reference(math.inf)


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


def test_a_vector_env_of_no_scenario_is_refused():
    # Before: IndexError from inside VectorEnv.__init__.
    with pytest.raises(ValueError, match="at least one scenario"):
        multilift.VectorEnv([])


def test_overrides_that_are_not_a_list_of_strings_are_refused():
    # Before: one string was read a character at a time ("d: --set expects key.path=value").
    for load in (lambda o: multilift.load_scenario(PAPER, o),
                 lambda o: multilift.parse_scenario(open(PAPER).read(), PAPER, o)):
        with pytest.raises(TypeError, match=r"not one string; write \['duration=1'\]"):
            load("duration=1")
        with pytest.raises(TypeError, match="not int"):
            load(5)
        with pytest.raises(TypeError, match="not 5"):
            load([5])
        assert load(("duration=1",)).duration == 1.0


def test_a_key_path_that_is_not_a_string_is_refused_in_words():
    # Before: pybind11's "incompatible function arguments ... multilift._multilift.Document".
    s = multilift.load_scenario(PAPER)
    with pytest.raises(TypeError, match="the key path is a string such as"):
        s.set(5, 1)
    assert s.set("duration", 2).duration == 2.0


def test_an_action_of_complex_numbers_or_strings_is_refused():
    # Before: a complex action lost its imaginary part with only a ComplexWarning, and an
    # array of strings was read as numbers.
    env = multilift.Env(PAPER)
    env.reset(seed=0)
    for bad in (np.zeros(16) + 1j, np.array(["7.4"] * 16, dtype=object), np.array(["1"] * 16)):
        with pytest.raises(TypeError, match="expected real numbers"):
            env.step(bad)
    venv = multilift.VectorEnv(PAPER, 2)
    venv.reset(seed=0)
    with pytest.raises(TypeError, match="expected real numbers"):
        venv.step(np.zeros((2, 16), dtype=complex))
    assert env.step(np.zeros(16, dtype=np.float32))[0].dtype == np.float64
