"""Env: a gymnasium-conformant environment around the Simulator (gymnasium itself is
optional; see spaces.py). VectorEnv (vector_env.py) steps many in one C++ call.

    env = multilift.Env("scenarios/paper-relative-n4.yaml", render_mode="rgb_array")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Every option is documented in docs/python.md ("Env").
"""

from __future__ import annotations

import collections.abc
import math
import numbers
import warnings

import numpy as np

from . import _multilift as _core
from ._gymnasium import EnvBase
from .render import simulator_snapshot
from .scenario import as_scenario
from .simulator import (MAX_STEPS, _UNSET, Simulator, _check_perturbation, _check_seed,
                        _renamed, _whole)
from .spaces import Box

# Observation parts: the load's, then per vehicle (in the order given within each).
LOAD_PARTS = {"e_y": 3, "e_ydot": 3, "y": 3, "y_dot": 3, "y_d": 3, "t": 1, "R0": 9, "Omega0": 3,
              "e_R0": 3, "e_Omega0": 3}
VEHICLE_PARTS = {"e_q": 3, "e_omega": 3, "e_R": 3, "e_Omega": 3, "q": 3, "omega": 3, "R": 9,
                 "Omega": 3}
# The default with a geometric controller: the errors of its law, (15), (23), (31).
ERROR_OBSERVATION = ("e_y", "e_ydot", "e_q", "e_omega", "e_R", "e_Omega")
# The default without one (open loop), and the layout of the Env of earlier releases.
STATE_OBSERVATION = ("y", "y_dot", "y_d", "q", "omega", "R", "Omega")
# A rigid-body load's attitude and body rate, added to either default (docs/model.md §15).
RIGID_BODY_OBSERVATION = ("R0", "Omega0")
# ... and, under the rigid-body law, its attitude errors (16.1), after those.
RIGID_BODY_ERROR_OBSERVATION = ("e_R0", "e_Omega0")
DEFAULT_REWARD = {"e_y": 1.0, "e_ydot": 0.0, "effort": 1e-3}
DEFAULT_BOUNDS = 10.0          # m: half-width of the box about the load's initial position
# N: off. The paper's inverted pendulum pushes on its link by design, and its
# inertial example dips to -1.004 N at 0.26 s in the rigid-link model (with rotors, the
# relative one to -1.0006 N).
DEFAULT_MAX_COMPRESSION = math.inf


def _number(value, name, low=0.0, inf_ok=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number, got {value!r}") from None
    if math.isnan(v) or v < low or (math.isinf(v) and not inf_ok):
        what = f">= {low}" + (" (inf for none)" if inf_ok else ", finite")
        raise ValueError(f"{name}: expected a number {what}, got {value!r}")
    return v


def _termination_defaults(sim):
    """(no box by default, the default max_compression or None) of a simulator's scenario:
    one with a termination section says itself when its flight is lost, so the box is
    then off unless given, and its termination.max_compression is Env's default."""
    termination = sim.scenario.get("termination")
    if termination is None:
        return False, None
    return True, termination.get("max_compression")


def _is_half_width(bounds):
    """Whether `bounds` is a half-width about the load's initial position (a number, or a
    0-d array), not (low, high)."""
    return isinstance(bounds, numbers.Real) or (isinstance(bounds, np.ndarray) and
                                                bounds.ndim == 0)


def _task(sim, mode, substeps, observation, reward, bounds, max_compression):
    """The C++ task dict and the observation parts, from Env's options (checked)."""
    if mode not in ("add", "replace"):
        raise ValueError(f"mode: expected 'add' or 'replace', got {mode!r}")
    substeps = sim.log_stride if substeps is None else _whole(
        substeps, "substeps", 1, "a whole number of integrator steps")
    if substeps > MAX_STEPS:  # beyond the core's count (a bare pybind11 error before)
        raise ValueError(f"substeps must be at most 2^53 = {MAX_STEPS}, got {substeps}")
    geometric = sim.controller_type in ("relative", "inertial", "rigid-body")
    if observation is None:
        observation = ERROR_OBSERVATION if geometric else STATE_OBSERVATION
        if sim.scenario.payload.get("type", "point") == "rigid-body":
            observation = observation + RIGID_BODY_OBSERVATION
        if sim.controller_type == "rigid-body":
            observation = observation + RIGID_BODY_ERROR_OBSERVATION
    if isinstance(observation, str):
        observation = (observation,)
    parts = tuple(observation)
    known = {**LOAD_PARTS, **VEHICLE_PARTS}
    for p in parts:
        if p not in known:
            raise ValueError(f"observation: unknown part {p!r}; expected some of "
                             f"{', '.join(known)}")
    if len(set(parts)) != len(parts):
        raise ValueError(f"observation: a part is given twice in {parts}")
    if not parts:
        raise ValueError("observation: give at least one part")
    weights = dict(DEFAULT_REWARD)
    if reward is not None and not isinstance(reward, collections.abc.Mapping):
        raise TypeError(f"reward: expected a dict of weights (some of {sorted(weights)}), "
                        f"got {reward!r}")
    if reward is not None:
        unknown = sorted(set(reward) - set(weights))
        if unknown:
            raise ValueError(f"reward: unknown weights {unknown}; expected {sorted(weights)}")
        weights.update({k: _number(v, f"reward[{k!r}]") for k, v in reward.items()})
    y0 = np.asarray(sim.state["y"], float)
    box_off, given = _termination_defaults(sim)
    if bounds is None:
        bounds = math.inf if box_off else DEFAULT_BOUNDS
    if _is_half_width(bounds):
        half = _number(bounds, "bounds", low=0.0, inf_ok=True)
        low, high = y0 - half, y0 + half
    else:
        try:
            low, high = (np.asarray(b, float).reshape(3) for b in bounds)
        except (TypeError, ValueError):
            raise ValueError("bounds: expected a half-width [m] or (low (3,), high (3,)) "
                             f"in the inertial frame, got {bounds!r}") from None
        if np.any(np.isnan(low)) or np.any(np.isnan(high)) or np.any(low > high):
            raise ValueError(f"bounds: expected low <= high, got {bounds!r}")
    if max_compression is None:
        mc = DEFAULT_MAX_COMPRESSION if given is None else float(given)
    else:
        mc = _number(max_compression, "max_compression", inf_ok=True)
    task = {"observation": list(parts), "substeps": substeps, "mode": mode,
            "weight_e_y": weights["e_y"], "weight_e_ydot": weights["e_ydot"],
            "weight_effort": weights["effort"], "box_low": [float(v) for v in low],
            "box_high": [float(v) for v in high], "max_compression": mc}
    return task, parts


def _overriding(scenario, max_compression):
    """The scenario, with its termination.max_compression dropped when Env is given its
    own (Env's check then applies the value given, larger or smaller)."""
    s = as_scenario(scenario)
    termination = s.get("termination")
    if max_compression is None or termination is None or "max_compression" not in termination:
        return scenario
    s = s.copy()
    del s.termination.max_compression
    return s


def _observation_size(parts, n):
    return sum(LOAD_PARTS.get(p, 0) + n * VEHICLE_PARTS.get(p, 0) for p in parts)


def _action_box(action_bounds, n):
    if action_bounds is None:
        return Box(-np.inf, np.inf, shape=(4 * n,), dtype=np.float64)
    what = (f"action_bounds: expected (low, high), each a number or {4 * n} numbers "
            f"(f_i, M_i of each of the {n} vehicles), got {action_bounds!r}")
    try:
        low, high = action_bounds
        low, high = (np.broadcast_to(np.asarray(b, float).reshape(-1) if np.ndim(b) else
                                     float(b), (4 * n,)) for b in (low, high))
    except (TypeError, ValueError):
        raise ValueError(what) from None
    return Box(low, high, shape=(4 * n,), dtype=np.float64)


def _episode_outcome(sim, terminated, error, t):
    """The flight's Outcome at an episode's end. The environment's own criteria (bounds,
    max_compression) end an episode the simulator flies on: the flight is then lost
    there, at t (the batch's error_time, the time its error names), with the error as
    its reason, not completed."""
    outcome = sim.outcome
    if terminated and outcome.completed:
        from .result import Outcome  # result imports the simulator module
        return Outcome("lost", error, float(t))
    return outcome


def _flat_actions(action, n, batch=None):
    """An action as rows of 4 n numbers (f_1, M_1, f_2, M_2, ...), checked finite."""
    given = np.asarray(action)
    # Real numbers only: a complex action lost its imaginary part with a ComplexWarning,
    # and strings ("7.4") were read as numbers.
    if given.dtype.kind not in "biuf":
        raise TypeError(f"action: expected real numbers, got an array of {given.dtype}")
    a = given.astype(float, copy=False)
    shapes = [(4 * n,), (n, 4)] if batch is None else [(batch, 4 * n), (batch, n, 4)]
    if a.shape not in shapes:
        raise ValueError(f"action: expected shape {' or '.join(map(str, shapes))}, "
                         f"got {a.shape}")
    a = np.ascontiguousarray(a.reshape(-1, 4 * n))
    bad = ~np.isfinite(a)
    if bad.any():
        env, k = (int(v) for v in np.argwhere(bad)[0])
        # Named by its place in the flat rows (indices from 0, as numpy counts) and by
        # what it is (vehicles from 1, as the scenario file and the columns count them).
        at = f"[{env}, {k}]" if batch is not None else f"[{k}]"
        where = f"environment {env}, " if batch is not None else ""
        item = "f" if k % 4 == 0 else f"M[{k % 4 - 1}]"
        raise ValueError(f"action{at} ({where}vehicle {k // 4 + 1}'s {item}) is {a[env, k]}; "
                         "actions must be finite")
    return a


def _check_render_mode(render_mode):
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")


def _reset_perturbation(options, size):
    """The initial perturbation reset's options ask for ({"initial_perturbation": rad},
    or the old name "noise"), else size; any other option is a ValueError."""
    if options is not None and not isinstance(options, collections.abc.Mapping):
        raise TypeError(f"reset: options must be a dict (initial_perturbation), got {options!r}")
    options = dict(options or {})
    value = options.pop("initial_perturbation", None)
    if "noise" in options:
        value = _renamed(value, options.pop("noise"), "reset options", None)
    if options:
        raise ValueError(f"reset: unknown options {sorted(options)}; expected "
                         "initial_perturbation")
    return size if value is None else _check_perturbation(value)


def _restart(sim, seed, rng, size, batch, i, obs):
    """A reset of environment i of `batch`: its simulator back to the start (perturbed
    by `size` radians drawn from rng(), a generator asked for only then), the inputs and
    the external forces the scenario's (forces set through sim.set_external_force in an
    episode do not carry into the next), its observation into row i of obs."""
    sim.seed = seed
    sim._reset_drawing(rng() if size > 0.0 else None, size)
    sim.set_inputs(None)
    sim.set_external_force(None, None)
    batch.observe(i, obs)


class _Closable:
    """close() frees the C++ batch; twice is allowed, any later call raises. From another
    thread, during a call: that call finishes with the batch it took (_open), which is
    freed when it returns; only the calls after it raise."""

    _closed = False

    def _open(self):
        """The C++ batch, for one call (read once: close() may come meanwhile)."""
        batch = self._batch
        if batch is None:
            raise RuntimeError("the environment is closed")
        return batch

    def close(self):
        self._closed = True
        self._batch = None

    def _not_closed(self, simulators):
        """simulators, for a caller outside the environment's own calls (its sim, sims):
        after close() they raise as the environment does. A call in progress when close()
        comes goes on with them: they stay as long as the environment."""
        if self._closed:
            raise RuntimeError("the environment is closed")
        return simulators

    # A copy would share the C++ simulators, stepping both at once, and they cannot be
    # pickled: say so, rather than copy silently or fail inside the bindings. Make another
    # environment from the same scenario(s) instead; its reset(seed) repeats this one's.
    def _not_copied(self, *args):
        raise TypeError(f"{type(self).__name__} objects cannot be copied or pickled (they drive "
                        "C++ simulators); make another from the same scenario instead")

    __copy__ = __deepcopy__ = __reduce_ex__ = __reduce__ = _not_copied


class Env(_Closable, EnvBase):
    """A gymnasium-conformant environment around a Simulator.

    reset(seed=None, options=None) -> (obs, info); step(action) -> (obs, reward,
    terminated, truncated, info); observation_space, action_space (Box), np_random,
    render() (an RGB array of the 3D snapshot with render_mode="rgb_array"), close().
    One step is `substeps` integrator steps (default: the scenario's log interval).

    action: (f_1, M_1, ..., f_n, M_n), flat (4 n,) or (n, 4) [N, N m]; mode "add"
    (default) adds it to the scenario's controller (zeros: the scenario's own run),
    "replace" applies it alone (the scenario's constant external forces still act);
    None: the scenario's inputs.

    observation: parts in the order given, the load's first, then per vehicle: e_y,
    e_ydot, e_q, e_omega, e_R, e_Omega (the errors of the scenario's law at the true
    state; the default with a geometric controller), y, y_dot, y_d, q, omega, R (9,
    row-major), Omega, t (STATE_OBSERVATION is the default for open loop); with a
    rigid-body load also R0 (9, row-major) and Omega0, its attitude and body rate, and
    under controller.type rigid-body e_R0, e_Omega0, its law's attitude errors (16.1):
    either default then ends with these.
    reward: -w_e_y |y - y_d| - w_e_ydot |ẏ - ẏ_d| - w_effort |action|², weights
    DEFAULT_REWARD unless given. terminated: the load or a vehicle leaves `bounds` (a
    half-width [m] about the load's initial position, default 10, or (low, high)), a
    link's tension falls below -max_compression [N] (default inf: off), the scenario's
    own `termination` criteria or `environment.ground` end the flight (lost or crashed),
    or a step fails (a control singularity, a non-finite state; info["error"] says
    which). A scenario with a `termination` section sets the defaults: no box unless
    `bounds` is given, and its termination.max_compression, which `max_compression`
    replaces when given. truncated: the
    scenario's duration is reached. info: t, steps, e_y, seed (and error); at the
    episode's end (terminated or truncated) also outcome, the flight's multilift.Outcome
    (with termination.stop: false, a flight lost on the way ends truncated, "lost"; one
    ended by bounds or max_compression is "lost" with info's error as its reason).
    options of reset: {"initial_perturbation": radians} (see Simulator.reset).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}
    ERROR_OBSERVATION = ERROR_OBSERVATION
    STATE_OBSERVATION = STATE_OBSERVATION
    RIGID_BODY_OBSERVATION = RIGID_BODY_OBSERVATION
    RIGID_BODY_ERROR_OBSERVATION = RIGID_BODY_ERROR_OBSERVATION

    def __init__(self, scenario, mode="add", substeps=None, initial_perturbation=0.0, *,
                 observation=None, reward=None, bounds=None, max_compression=None,
                 action_bounds=None, render_mode=None, noise=_UNSET):
        _check_render_mode(render_mode)
        initial_perturbation = _renamed(initial_perturbation, noise, "Env", 0.0)
        self._simulator = Simulator(_overriding(scenario, max_compression), initial_perturbation)
        self.mode = mode
        self.n = self._simulator.n
        task, self.observation_parts = _task(self._simulator, mode, substeps, observation, reward,
                                             bounds, max_compression)
        self.substeps = task["substeps"]
        self.reward_weights = {"e_y": task["weight_e_y"], "e_ydot": task["weight_e_ydot"],
                               "effort": task["weight_effort"]}
        self.bounds = (np.array(task["box_low"]), np.array(task["box_high"]))
        self.max_compression = task["max_compression"]
        self._batch = _core.EnvBatch([self._simulator._sim], [self._simulator._compiled], task, 1)
        size = self._batch.observation_size
        assert size == _observation_size(self.observation_parts, self.n)
        self.observation_shape = (size,)
        self.action_shape = (self.n, 4)
        self.observation_space = Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        self.action_space = _action_box(action_bounds, self.n)
        self.render_mode = render_mode
        self._np_random = None
        self._np_random_seed = None
        self.spec = None  # gymnasium's EnvSpec; this environment is not registered
        self._obs = np.zeros((1, size))
        self._reward = np.zeros(1)
        self._terminated = np.zeros(1, dtype=bool)
        self._truncated = np.zeros(1, dtype=bool)
        self._ended = None

    @property
    def sim(self):
        """The environment's Simulator (RuntimeError after close())."""
        return self._not_closed(self._simulator)

    @property
    def np_random(self):
        """The environment's generator (numpy), seeded by reset(seed=...)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, rng):
        self._np_random = rng

    @property
    def np_random_seed(self):
        """The seed of the last reset(seed=...), None before one."""
        return self._np_random_seed

    @property
    def unwrapped(self):
        return self

    def _info(self, batch):
        t, steps, e_y = (v[0] for v in batch.clocks())
        return {"t": float(t), "steps": int(steps), "seed": self._simulator.seed,
                "e_y": float(e_y)}

    # reset, step and render each claim the environment (and its simulator) for all of
    # their length: another thread's call meanwhile raises RuntimeError before it
    # changes anything (docs/python.md, "Threads").
    def reset(self, seed=None, options=None):
        batch = self._open()
        with batch.claim():
            size = _reset_perturbation(options, self._simulator.initial_perturbation)
            if seed is not None:
                # The Simulator's check and message (before, True passed as a seed and 1.5
                # failed in numpy's own words).
                seed = _check_seed(seed)
                self._np_random = np.random.default_rng(seed)
                self._np_random_seed = seed
            _restart(self._simulator, seed, lambda: self.np_random, size, batch, 0, self._obs)
            self._ended = None
            info = self._info(batch)
            return self._obs[0].copy(), info

    def step(self, action=None):
        batch = self._open()
        with batch.claim():
            if self._ended is not None:
                raise RuntimeError("step() after the episode ended; call reset()")
            a = None if action is None else _flat_actions(action, self.n)
            batch.step(a, None, self._obs, self._reward, self._terminated, self._truncated)
            terminated, truncated = bool(self._terminated[0]), bool(self._truncated[0])
            info = self._info(batch)
            if terminated:
                info["error"] = batch.error(0)
                self._ended = info["error"]
            elif truncated:
                self._ended = "truncated"
            if terminated or truncated:
                # Also where the flight's end is not the episode's: with termination.stop
                # false a loss is recorded and the flight goes on to the duration.
                info["outcome"] = _episode_outcome(
                    self._simulator, terminated, info.get("error", ""),
                    batch.error_time(0) if terminated else info["t"])
            return self._obs[0].copy(), float(self._reward[0]), terminated, truncated, info

    def render(self):
        """The 3D snapshot now as an RGB array (H, W, 3) of uint8 (render_mode
        "rgb_array"); None, with a warning, without a render mode."""
        batch = self._open()
        if self.render_mode is None:
            warnings.warn("Env.render(): no render_mode was given (use render_mode="
                          "'rgb_array')", UserWarning, stacklevel=2)
            return None
        with batch.claim():
            return simulator_snapshot(self._simulator)

    def __repr__(self):
        return f"<multilift.Env n={self.n}, mode={self.mode}, substeps={self.substeps}>"

    # gymnasium's Env has a __str__ of its own, which would say only "<Env instance>".
    __str__ = __repr__
