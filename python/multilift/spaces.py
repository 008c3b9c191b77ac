"""Box spaces for Env and VectorEnv: gymnasium's own class when gymnasium can be
imported, otherwise a small stand-in with the attributes and methods the environments
and their users need (shape, dtype, low, high, seed(), sample(), contains()).

gymnasium is not a Debian 12 package; without it, multilift's environments still follow
its API, and these Boxes behave as gymnasium.spaces.Box does for float arrays: sample()
draws uniformly where both bounds are finite, from N(0, 1) where both are infinite, and
from a shifted exponential where one is (docs/python.md, "Env").
"""

from __future__ import annotations

import numpy as np

try:  # pragma: no cover - depends on the machine
    from gymnasium.spaces import Box as _GymBox
except ImportError:  # gymnasium is optional
    _GymBox = None


class StandInBox:
    """A box [low, high] of float arrays of one shape (gymnasium.spaces.Box's API)."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        self.shape = tuple(int(k) for k in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        if np.any(np.isnan(self.low)) or np.any(np.isnan(self.high)):
            raise ValueError("Box: bounds must not be NaN")
        if np.any(self.low > self.high):
            raise ValueError("Box: low must be <= high everywhere")
        self._np_random = None
        self.seed(seed)

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        """A new generator, np.random.default_rng(seed); returns [seed]."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        rng = self.np_random
        low, high = self.low, self.high
        lo_ok, hi_ok = np.isfinite(low), np.isfinite(high)
        out = np.empty(self.shape, dtype=self.dtype)
        both = lo_ok & hi_ok
        out[both] = rng.uniform(low[both], high[both])
        none = ~lo_ok & ~hi_ok
        out[none] = rng.normal(size=int(none.sum()))
        lo_only = lo_ok & ~hi_ok
        out[lo_only] = low[lo_only] + rng.exponential(size=int(lo_only.sum()))
        hi_only = ~lo_ok & hi_ok
        out[hi_only] = high[hi_only] - rng.exponential(size=int(hi_only.sum()))
        return out

    def contains(self, x):
        try:
            a = np.asarray(x)
        except (TypeError, ValueError):
            return False
        if a.shape != self.shape or not np.can_cast(a.dtype, self.dtype):
            return False
        return bool(np.all(a >= self.low) and np.all(a <= self.high))

    __contains__ = contains

    @property
    def is_bounded(self):
        return bool(np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high)))

    def __eq__(self, other):
        return (isinstance(other, StandInBox) and self.shape == other.shape
                and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def Box(low, high, shape=None, dtype=np.float64, seed=None):
    """gymnasium.spaces.Box when gymnasium is importable, else StandInBox."""
    if _GymBox is not None:  # pragma: no cover - depends on the machine
        return _GymBox(low=low, high=high, shape=shape, dtype=dtype, seed=seed)
    return StandInBox(low, high, shape=shape, dtype=dtype, seed=seed)


def batch_box(box, num_envs):
    """The box of num_envs stacked observations or actions (gymnasium's batch_space)."""
    low = np.broadcast_to(box.low, (num_envs,) + box.shape)
    high = np.broadcast_to(box.high, (num_envs,) + box.shape)
    return Box(low, high, shape=(num_envs,) + box.shape, dtype=box.dtype)
