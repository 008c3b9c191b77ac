"""A gym-shaped environment around the Simulator (no gymnasium needed)."""

from __future__ import annotations

import math
import operator

import numpy as np

from ._errors import SimulationError
from .simulator import _UNSET, Simulator, _renamed


class Env:
    """A gym-shaped environment around a Simulator (no gymnasium needed).

    reset(seed=None, options=None) -> (obs, info); step(action) -> (obs, reward,
    terminated, truncated, info). One env step is `substeps` integrator steps (default:
    the scenario's log interval, log.every).

    obs: float64 (9 + 18 n,): y, y_dot, y_d(t) (3 each), then per vehicle i: q_i, ω_i
    (3 each), R_i (9, row-major), Ω_i (3). action: (n, 4) rows (f_i, M_i); mode "add"
    (default) adds it to the scenario's controller (zeros: the scenario's own run),
    "replace" applies it alone as open-loop inputs (the scenario's constant external
    forces still act); None: no change. reward: -|y - y_d| at the new time. terminated:
    a step failed (control singularity, non-finite state; info["error"] says which).
    truncated: the scenario's duration is reached. info: t, steps, e_y, seed (and error).
    options: {"initial_perturbation": radians} perturbs the initial state as
    Simulator.reset ("noise", its old name, still works for one release).
    """

    def __init__(self, scenario, mode="add", substeps=None, initial_perturbation=0.0, *,
                 noise=_UNSET):
        if mode not in ("add", "replace"):
            raise ValueError(f"mode: expected 'add' or 'replace', got {mode!r}")
        initial_perturbation = _renamed(initial_perturbation, noise, "Env", 0.0)
        self.sim = Simulator(scenario, initial_perturbation)
        self.mode = mode
        self.n = self.sim.n
        if substeps is None:
            self.substeps = self.sim.log_stride
        else:
            try:
                self.substeps = operator.index(substeps)
            except TypeError:
                raise TypeError(f"substeps: expected a whole number of integrator steps, "
                                f"got {substeps!r}") from None
            if self.substeps < 1:
                raise ValueError(f"substeps must be >= 1, got {substeps}")
        self.observation_shape = (9 + 18 * self.n,)
        self.action_shape = (self.n, 4)
        self._failed = None

    def _obs(self):
        x = self.sim.state
        per = np.concatenate([x["q"], x["omega"], x["R"].reshape(self.n, 9), x["Omega"]], axis=1)
        return np.concatenate([x["y"], x["y_dot"], self.sim.reference(), per.ravel()])

    def _info(self):
        x = self.sim.state
        return {"t": self.sim.time, "steps": self.sim.steps, "seed": self.sim.seed,
                "e_y": float(np.linalg.norm(x["y"] - self.sim.reference()))}

    def reset(self, seed=None, options=None):
        options = dict(options or {})
        size = options.pop("initial_perturbation", None)
        if "noise" in options:
            size = _renamed(size, options.pop("noise"), "Env.reset options", None)
        if options:
            raise ValueError(f"reset: unknown options {sorted(options)}; expected "
                             "initial_perturbation")
        self.sim.reset(seed=seed, initial_perturbation=size)
        self.sim.set_inputs(None)
        self._failed = None
        return self._obs(), self._info()

    def step(self, action=None):
        if self._failed is not None:
            raise RuntimeError("step() after the episode ended; call reset()")
        if action is None:
            self.sim.set_inputs(None)
        else:
            self.sim.set_inputs(action, self.mode)
        terminated = False
        info_error = None
        try:
            self.sim.step(self.substeps)
        except SimulationError as exc:
            terminated, info_error = True, str(exc)
            self._failed = info_error
        obs, info = self._obs(), self._info()
        reward = -info["e_y"] if math.isfinite(info["e_y"]) else -math.inf
        truncated = not terminated and self.sim.done
        if truncated:
            self._failed = "truncated"
        if info_error:
            info["error"] = info_error
        return obs, reward, terminated, truncated, info

    def __repr__(self):
        return f"<multilift.Env n={self.n}, mode={self.mode}, substeps={self.substeps}>"
