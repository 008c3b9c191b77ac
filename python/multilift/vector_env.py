"""VectorEnv: many Envs stepped together in one C++ call on a thread pool, without the
GIL, with gymnasium's vector API (batched arrays, autoreset in "next step" mode).

    venv = multilift.VectorEnv("scenarios/paper-relative-n4.yaml", 256, mode="replace")
    obs, info = venv.reset(seed=0)          # environment i seeded with 0 + i
    obs, reward, terminated, truncated, info = venv.step(actions)   # (256, 16)

An environment's results are those of an Env on the same scenario with the same seed
and actions, bit for bit, whatever the number of threads (docs/python.md, "VectorEnv").
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from . import _multilift as _core
from .env import (DEFAULT_BOUNDS, _action_box, _check_render_mode, _episode_outcome,
                  _flat_actions, _is_half_width, _overriding, _reset_perturbation, _restart,
                  _task, _termination_defaults, _Closable)
from .scenario import as_scenario
from .render import simulator_snapshot
from .simulator import Simulator, _check_perturbation, _check_seed, _whole
from ._gymnasium import NEXT_STEP, VectorEnvBase
from .spaces import Box, batch_box


# An environment holds a Simulator of about 200 kB and takes 2 ms to build (the paper's
# n = 4): 10,000 are 2 GB and 20 s. Beyond, the machine ran out of memory part way
# ("std::bad_alloc" after minutes); several VectorEnvs give more (docs/python.md).
MAX_ENVS = 10_000
MAX_ENVS_WHY = "about 200 kB each; use several VectorEnv for more"
# The limit of multilift's thread pools, as of the command line's --jobs: 10**6 threads
# were started one by one and never finished starting.
MAX_THREADS = 4096
MAX_THREADS_WHY = "the limit of multilift's thread pools, as of --jobs"


def _at_most(value, name, maximum, why):
    if value > maximum:
        raise ValueError(f"{name} must be at most {maximum} ({why}), got {value}")


def _scenarios(scenarios_or_factory, num_envs):
    """The scenarios of the environments: one scenario copied, a list, or factory(i)."""
    if callable(scenarios_or_factory) and not isinstance(scenarios_or_factory, (str, dict)):
        if num_envs is None:
            raise TypeError("VectorEnv(factory, num_envs): give num_envs with a factory")
        return [scenarios_or_factory(i) for i in range(num_envs)]
    if isinstance(scenarios_or_factory, (list, tuple)):
        if not scenarios_or_factory:
            raise ValueError("VectorEnv([]): give at least one scenario")
        if num_envs is not None and num_envs != len(scenarios_or_factory):
            raise ValueError(f"num_envs = {num_envs} but {len(scenarios_or_factory)} "
                             "scenarios are given")
        return list(scenarios_or_factory)
    if num_envs is None:
        raise TypeError("VectorEnv(scenario, num_envs): give num_envs")
    one = as_scenario(scenarios_or_factory)
    return [one] * num_envs


class VectorEnv(_Closable, VectorEnvBase):
    """num_envs environments (Env's options, the same for all), stepped together.

    reset(seed=None, options=None) -> (obs (N, D), info); step(actions (N, 4 n) or
    (N, n, 4)) -> (obs, reward (N,), terminated (N,), truncated (N,), info).
    Autoreset ("next_step", gymnasium's default): the step after an environment ended
    resets it instead of stepping it, and returns its first observation with reward 0
    and both flags False. seed: environment i gets seed + i (or seed[i] from a list);
    later resets continue each environment's own generator (env_np_random). info: arrays t, steps,
    e_y, and error (strings, with the mask _error, where an environment terminated), and
    outcome (multilift.Outcome, with the mask _outcome, where an episode ended).
    threads: the C++ threads (default: every core); results never depend on it.
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": NEXT_STEP}

    def __init__(self, scenarios_or_factory, num_envs=None, *, mode="add", substeps=None,
                 initial_perturbation=0.0, observation=None, reward=None, bounds=None,
                 max_compression=None, action_bounds=None, threads=None, render_mode=None):
        if num_envs is not None:
            num_envs = _whole(num_envs, "num_envs", 1)
            _at_most(num_envs, "num_envs", MAX_ENVS, MAX_ENVS_WHY)
        if isinstance(threads, bool):  # as run_many's jobs: no one's number of threads
            raise TypeError(f"threads: expected a number of threads, got {threads!r}")
        threads = 0 if threads is None else _whole(threads, "threads", 1)
        _at_most(threads, "threads", MAX_THREADS, MAX_THREADS_WHY)
        _check_render_mode(render_mode)
        size = _check_perturbation(initial_perturbation)
        scenarios = _scenarios(scenarios_or_factory, num_envs)
        _at_most(len(scenarios), "num_envs", MAX_ENVS, MAX_ENVS_WHY)
        sims = [Simulator(_overriding(s, max_compression), size) for s in scenarios]
        self._simulators = sims
        self.num_envs = len(sims)
        self.n = sims[0].n
        for i, sim in enumerate(sims):
            if sim.n != self.n:
                raise ValueError(f"every environment needs the same number of vehicles: "
                                 f"environment 0 has {self.n}, environment {i} has {sim.n}")
        task, self.observation_parts = _task(sims[0], mode, substeps, observation, reward,
                                             bounds, max_compression)
        self.mode, self.substeps = mode, task["substeps"]
        # One task serves every environment: what it takes from environment 0 must hold
        # for all of them (before, it silently held for environment 0's scenario alone).
        defaults = [_termination_defaults(sim) for sim in sims]
        (box_off, mc), text = defaults[0], lambda v: "none" if v is None else v
        for i, (box_off_i, mc_i) in enumerate(defaults):
            if bounds is None and box_off_i != box_off:
                raise ValueError(
                    "bounds: environment 0's scenario "
                    f"{'has a' if box_off else 'has no'} termination section and "
                    f"environment {i}'s {'has one' if box_off_i else 'has none'}, so "
                    "their default boxes differ (none with one, a half-width of "
                    f"{DEFAULT_BOUNDS} m without); give bounds")
            if max_compression is None and mc_i != mc:
                raise ValueError(
                    "max_compression: the environments' scenarios give different defaults "
                    f"(termination.max_compression {text(mc)} in environment 0, {text(mc_i)}"
                    f" in environment {i}); give max_compression")
        y0 = sims[0].state["y"]
        box = task["box_high"][0] - task["box_low"][0]
        if (bounds is None or _is_half_width(bounds)) and not math.isinf(box) and any(
                not np.array_equal(sim.state["y"], y0) for sim in sims):
            # a half-width is about the initial load position (an infinite one is no box)
            raise ValueError("bounds: the environments start at different load positions; "
                             "give bounds as (low, high)")
        if substeps is None and any(sim.log_stride != sims[0].log_stride
                                    for sim in sims):
            raise ValueError("substeps: the environments log at different intervals "
                             "(log.every), which is the default; give substeps")
        self._batch = _core.EnvBatch([s._sim for s in sims], [s._compiled for s in sims], task,
                                     threads)
        self.threads = self._batch.threads
        D = self._batch.observation_size
        self.single_observation_space = Box(-np.inf, np.inf, shape=(D,), dtype=np.float64)
        self.single_action_space = _action_box(action_bounds, self.n)
        self.observation_space = batch_box(self.single_observation_space, self.num_envs)
        self.action_space = batch_box(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        N = self.num_envs
        self._obs = np.zeros((N, D))
        self._reward = np.zeros(N)
        self._terminated = np.zeros(N, dtype=bool)
        self._truncated = np.zeros(N, dtype=bool)
        self._ended = np.zeros(N, dtype=bool)
        self._rngs = [None] * N
        self._seeds = [None] * N
        self._np_random = None
        self._size = size
        self._closed = False

    @property
    def sims(self):
        """The environments' Simulators (RuntimeError after close())."""
        return self._not_closed(self._simulators)

    @property
    def np_random(self):
        """The vector environment's own generator (gymnasium's VectorEnv.np_random),
        seeded by reset(seed=...); each environment draws from its own (env_np_random)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def env_np_random(self):
        """The environments' generators, one numpy Generator each."""
        return [self._rng(i) for i in range(self.num_envs)]

    @property
    def np_random_seed(self):
        """The environments' seeds of the last seeded reset (None where unseeded)."""
        return tuple(self._seeds)

    def _rng(self, i):
        if self._rngs[i] is None:
            self._rngs[i] = np.random.default_rng()
        return self._rngs[i]

    @property
    def unwrapped(self):
        return self

    def _reset_one(self, batch, i, size=None):
        """Environment i's reset: its perturbation `size`, or the constructor's (autoreset)."""
        _restart(self._simulators[i], self._seeds[i], lambda: self._rng(i),
                 self._size if size is None else size, batch, i, self._obs)

    def _info(self, batch, terminated=None, ended=None):
        t, steps, e_y = batch.clocks()
        info = {"t": t, "_t": np.ones(self.num_envs, dtype=bool), "steps": steps,
                "_steps": np.ones(self.num_envs, dtype=bool), "e_y": e_y,
                "_e_y": np.ones(self.num_envs, dtype=bool)}
        if terminated is not None and terminated.any():
            errors = np.full(self.num_envs, "", dtype=object)
            for i in np.nonzero(terminated)[0]:
                errors[i] = batch.error(int(i))
            info["error"], info["_error"] = errors, terminated.copy()
        if ended is not None and ended.any():
            # Read before the next step's autoreset starts these environments again.
            outcomes = np.full(self.num_envs, None, dtype=object)
            for i in np.nonzero(ended)[0]:
                k = int(i)
                ended_by = terminated is not None and bool(terminated[k])
                outcomes[k] = _episode_outcome(self._simulators[k], ended_by,
                                               info["error"][k] if ended_by else "",
                                               batch.error_time(k) if ended_by else t[k])
            info["outcome"], info["_outcome"] = outcomes, ended.copy()
        return info

    # reset, step and render each claim the environments (and their simulators) for all
    # of their length, as Env's do (docs/python.md, "Threads").
    def reset(self, seed=None, options=None):
        batch = self._open()
        with batch.claim():
            # The options are this reset's: autoresets go on with the constructor's.
            size = _reset_perturbation(options, self._size)
            if seed is not None:
                # Each checked as the Simulator checks its seed (None allowed in a list).
                seeds = [_check_seed(s) for s in seed] if isinstance(seed, (list, tuple)) \
                    else [_check_seed(seed) + i for i in range(self.num_envs)]
                if len(seeds) != self.num_envs:
                    raise ValueError(f"reset: {len(seeds)} seeds for {self.num_envs} "
                                     "environments")
                # Every generator first: a seed that numpy refuses (-3) must leave the
                # recorded seeds as they were (before, they were taken all the same).
                rngs = [None if s is None else np.random.default_rng(s) for s in seeds]
                np_random = np.random.default_rng(seeds[0] if np.ndim(seed) else seed)
                self._seeds, self._rngs, self._np_random = seeds, rngs, np_random
            for i in range(self.num_envs):
                self._reset_one(batch, i, size)
            self._ended[:] = False
            return self._obs.copy(), self._info(batch)

    def step(self, actions):
        batch = self._open()
        with batch.claim():
            a = _flat_actions(actions, self.n, self.num_envs)
            restart = self._ended.copy()
            active = ~restart
            for i in np.nonzero(restart)[0]:
                self._reset_one(batch, int(i))
            if active.any():
                batch.step(a, active if restart.any() else None, self._obs, self._reward,
                           self._terminated, self._truncated)
            self._reward[restart] = 0.0
            self._terminated[restart] = False
            self._truncated[restart] = False
            self._ended = self._terminated | self._truncated
            return (self._obs.copy(), self._reward.copy(), self._terminated.copy(),
                    self._truncated.copy(), self._info(batch, self._terminated, self._ended))

    def render(self):
        """A tuple of every environment's RGB snapshot (render_mode "rgb_array"); None,
        with a warning, without a render mode (as Env.render)."""
        batch = self._open()
        if self.render_mode is None:
            warnings.warn("VectorEnv.render(): no render_mode was given (use render_mode="
                          "'rgb_array')", UserWarning, stacklevel=2)
            return None
        with batch.claim():
            return tuple(simulator_snapshot(sim) for sim in self._simulators)

    def __repr__(self):
        return (f"<multilift.VectorEnv num_envs={self.num_envs}, n={self.n}, mode={self.mode}, "
                f"threads={self.threads}>")

    # As Env: str() is this repr(), whatever the gymnasium base defines.
    __str__ = __repr__
