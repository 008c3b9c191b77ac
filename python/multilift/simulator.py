"""Stepping a run from Python: the C++ Simulator, one step (or n) at a time, with
external forces and input changes between steps."""

from __future__ import annotations

import json
import math
import operator
import warnings

import numpy as np

from . import _multilift as _core
from .scenario import as_scenario


# Marks an argument not given, so that the old name `noise` is told from its default.
_UNSET = object()


def _check_perturbation(value, name="initial_perturbation"):
    """The initial perturbation's size: a number of radians from 0 to 2π."""
    try:
        size = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number of radians >= 0, got {value!r}") from None
    if not math.isfinite(size) or size < 0.0 or size > 2.0 * math.pi:
        # Beyond 2π a normal spread of angles is a rotation drawn all but uniformly: a
        # larger number asks for nothing more (and 1e308 overflowed the drawing).
        raise ValueError(f"{name}: expected a number of radians from 0 to 2π, got {value!r}")
    return size


def _check_seed(seed):
    """A reset's seed: None or a whole number >= 0 (numpy's default_rng), checked even
    when nothing is drawn from it, since it is recorded."""
    if seed is None:
        return None
    what = "None or a whole number >= 0"
    if isinstance(seed, bool):  # an int to operator.index, but no one's seed
        raise TypeError(f"seed: expected {what}, got {seed!r}")
    return _whole(seed, "seed", 0, what)


def _finite_array(value, name, shape_doc):
    """value as a float array of finite real numbers, or a clear error."""
    a = np.asarray(value)
    if np.iscomplexobj(a):
        raise TypeError(f"{name}: expected real numbers {shape_doc}, got complex values")
    try:
        a = a.astype(float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected numbers {shape_doc}, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: every entry must be finite, got {value!r}")
    return a


def _whole(value, name, minimum, what="a whole number"):
    """value as an int >= minimum: TypeError for a non-integer, ValueError below it."""
    try:
        count = operator.index(value)
    except TypeError:
        raise TypeError(f"{name}: expected {what}, got {value!r}") from None
    if count < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {count}")
    return count


# The limit of multilift's thread pools, as of the CLI's --jobs.
MAX_THREADS = 4096
# The most integrator steps one call takes (a step count the core and a double hold
# exactly).
MAX_STEPS = 2 ** 53


def _threads(value, name):
    """A number of threads: a whole number from 1 to MAX_THREADS (TypeError for another
    type, a bool included; ValueError out of range), before anything is built."""
    if isinstance(value, bool):
        raise TypeError(f"{name}: expected a number of threads, got {value!r}")
    count = _whole(value, name, 1, "a number of threads")
    if count > MAX_THREADS:
        raise ValueError(f"{name} must be at most {MAX_THREADS} (the limit of multilift's "
                         f"thread pools, as of --jobs), got {count}")
    return count


def _renamed(value, noise, where, default):
    """initial_perturbation, or the value of the deprecated keyword noise."""
    if noise is _UNSET:
        return value
    if value is not default:
        raise TypeError(f"{where}: give initial_perturbation or noise (its old name), not both")
    warnings.warn(f"{where}: noise= is now initial_perturbation= (a random rotation of the "
                  "initial links and attitudes, not sensor noise, which is the scenario's "
                  "sensing section); the old name goes in the next release",
                  DeprecationWarning, stacklevel=3)
    return noise


def _rotation(v):
    """exp(hat(v)) for rotation vectors v (3,), by Rodrigues' formula."""
    a = float(np.linalg.norm(v))
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    if a < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + math.sin(a) / a * K + (1.0 - math.cos(a)) / (a * a) * (K @ K)


class Simulator:
    """Steps a scenario's run one integrator step at a time, for loops with your own
    logic. The steps, times and inputs are those of multilift.run: stepping
    scenario_steps times from reset() reaches the state run() ends at, bit for bit.

        sim = multilift.Simulator("scenarios/paper-relative-n4.yaml")
        sim.set_external_force(load=[0.5, 0, 0])    # N, inertial frame, until changed
        while sim.time < 1.0:
            sim.step(10)
        print(sim.state["y"], sim.sample()["tension"])

    reset(seed=None, initial_perturbation=None): back to the scenario's initial state at
    t = 0. With initial_perturbation > 0 (radians; default: the constructor's, 0) each
    link direction q_i and its rate ω_i are turned by a random rotation exp(ξ^),
    ξ ~ N(0, σ² I) with σ = initial_perturbation, and each attitude to R_i exp(η^),
    η ~ N(0, σ² I), drawn from numpy's default_rng(seed); without it the seed is only
    recorded (sim.seed). External forces and input changes stay. (This is no sensor
    noise: that is the scenario's `sensing` section. The old keyword `noise` still works
    for one release, with a DeprecationWarning.)

    step(n=1) advances n steps (the GIL is released) and returns the new time; it raises
    SimulationError if a step fails (control singularity, non-finite state), leaving the
    state at the start of the failed step. Ctrl-C raises KeyboardInterrupt within a few
    steps, the steps taken kept (exc.time, exc.steps). One Simulator belongs to one
    thread at a time: while a thread is inside a call (a step, say), another thread's
    call of any method or property that reads or changes the run (state, time, steps,
    sample, set_inputs, set_external_force, reset, ...) raises RuntimeError ("used from
    two threads at once") and changes nothing; use one Simulator per thread.
    state: dict of new numpy arrays (copies;
    changing them changes nothing), y, y_dot (3,), q, omega, Omega (n, 3), R (n, 3, 3);
    assign a dict (any subset of the keys) to sim.state to change it, taken as given.
    """

    def __init__(self, scenario, initial_perturbation=0.0, *, reference=None, noise=_UNSET):
        initial_perturbation = _check_perturbation(
            _renamed(initial_perturbation, noise, "Simulator", 0.0),
            "noise" if noise is not _UNSET else "initial_perturbation")
        self.scenario = as_scenario(scenario).copy()
        compiled = self.scenario._compile()
        self._compiled = compiled
        # "relative", "inertial", "rigid-body" or "open_loop": whether the law has errors to
        # observe.
        self.controller_type = json.loads(compiled.json())["controller"]["type"]
        self._sim = _core.Simulator(compiled, reference)
        self.n = self._sim.n
        self.dt = compiled.step
        self.duration = compiled.duration
        self.scenario_steps = self._sim.scenario_steps
        self.log_stride = compiled.log_stride
        self.initial_perturbation = initial_perturbation
        self.seed = None

    @property
    def noise(self):
        """The old name of initial_perturbation (deprecated)."""
        warnings.warn("Simulator.noise is now Simulator.initial_perturbation",
                      DeprecationWarning, stacklevel=2)
        return self.initial_perturbation

    def reset(self, seed=None, initial_perturbation=None, *, noise=_UNSET):
        name = "noise" if noise is not _UNSET else "initial_perturbation"
        size = _renamed(initial_perturbation, noise, "reset", None)
        size = self.initial_perturbation if size is None else _check_perturbation(size, name)
        seed = _check_seed(seed)
        with self._sim.claim():  # the seed too is left alone if another thread is inside
            self.seed = seed
            return self._reset_drawing(np.random.default_rng(seed) if size > 0.0 else None,
                                       size)

    def _reset_drawing(self, rng, size):
        """reset() with the perturbation drawn from the generator rng (Env's np_random)."""
        with self._sim.claim():  # one use of the simulator, not four
            self._sim.reset()
            if size > 0.0:
                x = self._sim.state
                for i in range(self.n):
                    A = _rotation(rng.normal(0.0, size, 3))
                    x["q"][i] = A @ x["q"][i]
                    x["q"][i] /= np.linalg.norm(x["q"][i])
                    x["omega"][i] = A @ x["omega"][i]
                    x["R"][i] = x["R"][i] @ _rotation(rng.normal(0.0, size, 3))
                self._sim.set_state(x)
            return self.state

    def step(self, n=1):
        try:
            count = operator.index(n)
        except TypeError:
            raise TypeError(f"step: n is a number of steps (an integer), got {n!r}") from None
        if count < 0:
            raise ValueError(f"step: n must be >= 0, got {count}")
        if count > MAX_STEPS:  # beyond the core's count (a bare pybind11 error before)
            raise ValueError(f"step: n must be at most 2^53 = {MAX_STEPS}, got {count}")
        with self._sim.claim():
            try:
                self._sim.step(count)
            except KeyboardInterrupt as exc:
                # The steps taken stay taken: the state is that of the last one.
                exc.time, exc.steps = self._sim.time, self._sim.steps
                raise
            return self._sim.time

    @property
    def state(self):
        return self._sim.state

    @state.setter
    def state(self, value):
        value = dict(value)
        for key, v in value.items():
            if np.iscomplexobj(np.asarray(v)):  # would be cast to its real part
                raise TypeError(f"state[{key!r}]: expected real numbers, got complex values")
        self._sim.set_state(value)

    @property
    def time(self):
        return self._sim.time

    @property
    def outcome(self):
        """How the flight went so far, a multilift.Outcome (result "completed", "lost",
        "crashed" or "failed", reason, t; docs/scenarios.md, "Outcome"). After a flight
        that the scenario ends (termination.stop), step() raises until reset()."""
        from .result import Outcome  # result imports this module
        return Outcome.from_dict(self._sim.outcome)

    @property
    def steps(self):
        """Steps taken since reset()."""
        return self._sim.steps

    @property
    def done(self):
        """True once the scenario's duration is reached."""
        return self._sim.steps >= self.scenario_steps

    def reference(self, t=None):
        """y_d(t) (3,), at the current time by default."""
        if t is not None and not math.isfinite(float(t)):
            raise ValueError(f"reference: t must be a finite time [s], got {t!r}")
        with self._sim.claim():
            return self._sim.reference(self.time if t is None else float(t))

    def sample(self):
        """What a run logs at the current time, as a dict: every channel of the log by
        name (t, y_d (3,), f (n,), M (n, 3) (the inputs acting now), tension (n,), x,
        energy, kinetic_internal, power, ...), the accelerations y_ddot, omega_dot,
        Omega_dot, kinetic and potential energy, and channels: the controller's CSV
        columns by name (e_y, psi1, ...; empty for open loop)."""
        return self._sim.sample()

    def set_external_force(self, load=None, vehicles=None):
        """Extra forces [N, inertial frame] from now on, on top of the scenario's
        constant ones: load (3,) on the load, vehicles (n, 3) on the vehicles; None
        clears. They act at every integrator stage until changed."""
        self._sim.set_external_force(
            None if load is None else _finite_array(load, "load", "(3,) [N]"),
            None if vehicles is None else _finite_array(vehicles, "vehicles", "(n, 3) [N]"))

    def set_inputs(self, action=None, mode="add"):
        """Change the vehicles' inputs from now on: action (n, 4) rows (f_i, M_i) [N,
        N m]. mode "add": added to the scenario's inputs (in the simplified model, f_i
        lengthens the thrust vector u_i); "replace": used instead of them (the scenario's
        law is then not evaluated; its constant external forces still act). None or mode
        "none" restores the scenario's inputs."""
        a = None if action is None else np.asarray(action, float)
        self._sim.set_inputs(a, "none" if a is None else mode)

    def run(self):
        """Step to the scenario's duration; returns the time."""
        with self._sim.claim():
            return self.step(max(0, self.scenario_steps - self.steps))

    def __repr__(self):
        try:
            t = f"t={self.time:.6g} s"
        except RuntimeError:  # another thread is inside a call (a debugger's view of it)
            t = "in use by another thread"
        return f"<multilift.Simulator n={self.n}, {t}>"
