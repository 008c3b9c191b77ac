"""check_env and check_vector_env: the API contract of gymnasium's environments, checked
the way gymnasium.utils.env_checker.check_env checks it (which needs gymnasium, not a
Debian package), so that Env and VectorEnv can be verified on any machine and a user's
wrapper of them too. Each raises AssertionError naming the broken rule.
"""

from __future__ import annotations

import inspect
import numbers

import numpy as np

from ._gymnasium import NEXT_STEP


def _check_box(space, name):
    for attr in ("shape", "dtype", "low", "high", "seed", "sample", "contains"):
        assert hasattr(space, attr), f"{name} has no {attr}"
    assert isinstance(space.shape, tuple), f"{name}.shape must be a tuple, got {space.shape!r}"
    assert np.shape(space.low) == space.shape and np.shape(space.high) == space.shape, \
        f"{name}.low and .high must have the shape {space.shape}"
    space.seed(0)
    a = space.sample()
    space.seed(0)
    b = space.sample()
    assert np.array_equal(a, b), f"{name}.sample() after seed(0) is not reproducible"
    assert space.contains(a), f"{name}.sample() is not contained in {name}"
    assert np.asarray(a).dtype == space.dtype, f"{name}.sample() has dtype {a.dtype}, not {space.dtype}"


def _same(a, b):
    """Equal results, NaNs included, arrays compared bit for bit."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype == object or b.dtype == object:
            return a.shape == b.shape and all(x == y for x, y in zip(a.ravel(), b.ravel()))
        return a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (a != a and b != b)
    return a == b


def _check_reset_signature(env):
    params = inspect.signature(env.reset).parameters
    assert "seed" in params, "reset() must take the keyword seed"
    assert "options" in params, "reset() must take the keyword options"


def _check_obs(obs, space, where):
    assert isinstance(obs, np.ndarray), f"{where}: the observation must be a numpy array"
    assert obs.shape == space.shape, f"{where}: observation shape {obs.shape}, space {space.shape}"
    assert obs.dtype == space.dtype, f"{where}: observation dtype {obs.dtype}, space {space.dtype}"
    assert space.contains(obs), f"{where}: the observation is not in observation_space"


def check_env(env, steps=20, skip_render_check=False):
    """The gymnasium Env contract on env: spaces, reset and step signatures and types,
    seeding (reset(seed) reproducible, np_random a Generator), determinism of step,
    render's RGB array and close. Steps `steps` sampled actions from a seeded reset."""
    for name in ("observation_space", "action_space", "reset", "step", "render", "close",
                 "np_random", "metadata"):
        assert hasattr(env, name), f"the environment has no {name}"
    _check_box(env.observation_space, "observation_space")
    _check_box(env.action_space, "action_space")
    _check_reset_signature(env)

    out = env.reset(seed=123)
    assert isinstance(out, tuple) and len(out) == 2, "reset() must return (obs, info)"
    obs, info = out
    _check_obs(obs, env.observation_space, "reset")
    assert isinstance(info, dict), "reset(): info must be a dict"
    assert isinstance(env.np_random, np.random.Generator), "np_random must be a numpy Generator"
    draw = env.np_random.random()
    obs2, info2 = env.reset(seed=123)
    assert np.array_equal(obs, obs2), "reset(seed=123) twice gives different observations"
    assert env.np_random.random() == draw, "reset(seed=123) does not seed np_random"
    rng = env.np_random
    env.reset()
    assert env.np_random is rng, "reset() without a seed must keep np_random"
    env.reset(seed=123, options={})

    def episode():
        env.reset(seed=7)
        env.action_space.seed(7)
        record = []
        for _ in range(steps):
            action = env.action_space.sample()
            result = env.step(action)
            assert isinstance(result, tuple) and len(result) == 5, \
                "step() must return (obs, reward, terminated, truncated, info)"
            o, r, term, trunc, inf = result
            _check_obs(o, env.observation_space, "step")
            assert isinstance(r, numbers.Real) and not isinstance(r, bool), \
                f"step(): reward must be a real number, got {type(r).__name__}"
            for flag, name in ((term, "terminated"), (trunc, "truncated")):
                assert isinstance(flag, (bool, np.bool_)), f"step(): {name} must be a bool"
            assert isinstance(inf, dict), "step(): info must be a dict"
            assert not (term and trunc), "step(): terminated and truncated at once"
            record.append((o, r, bool(term), bool(trunc), inf))
            if term or trunc:
                break
        return record

    first, second = episode(), episode()
    assert len(first) == len(second) and all(
        all(_same(x, y) for x, y in zip(a, b)) for a, b in zip(first, second)), \
        "the same seed and actions gave different steps"

    if not skip_render_check and getattr(env, "render_mode", None) == "rgb_array":
        env.reset(seed=1)
        frame = env.render()
        assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8, \
            "render() must return a uint8 array in rgb_array mode"
        assert frame.ndim == 3 and frame.shape[2] == 3, f"render(): shape {frame.shape}, not (H, W, 3)"
    env.close()
    env.close()


def check_vector_env(venv, steps=20):
    """gymnasium's vector contract on venv: batched spaces and arrays, seeding
    (reset(seed) reproducible), determinism, and autoreset in next-step mode (the step
    after an environment ends returns its reset observation, reward 0, flags False)."""
    N = venv.num_envs
    for name in ("single_observation_space", "single_action_space", "observation_space",
                 "action_space"):
        assert hasattr(venv, name), f"the vector environment has no {name}"
    _check_box(venv.single_observation_space, "single_observation_space")
    _check_box(venv.single_action_space, "single_action_space")
    assert venv.observation_space.shape == (N,) + venv.single_observation_space.shape
    assert venv.action_space.shape == (N,) + venv.single_action_space.shape
    assert venv.metadata.get("autoreset_mode") in ("next_step", NEXT_STEP), \
        "autoreset_mode must be next_step"
    _check_reset_signature(venv)
    obs, info = venv.reset(seed=5)
    _check_obs(obs, venv.observation_space, "reset")
    assert isinstance(info, dict)
    obs2, _ = venv.reset(seed=5)
    assert np.array_equal(obs, obs2), "reset(seed=5) twice gives different observations"

    def run():
        venv.reset(seed=5)
        venv.action_space.seed(5)
        out, ended = [], np.zeros(N, dtype=bool)
        for _ in range(steps):
            o, r, term, trunc, inf = venv.step(venv.action_space.sample())
            _check_obs(o, venv.observation_space, "step")
            assert r.shape == (N,) and term.shape == (N,) and trunc.shape == (N,)
            assert term.dtype == bool and trunc.dtype == bool
            assert np.all(r[ended] == 0.0) and not term[ended].any() and not trunc[ended].any(), \
                "autoreset: the step after an end must give reward 0 and no flags"
            ended = term | trunc
            out.append((o, r, term, trunc))
        return out

    a, b = run(), run()
    assert all(all(np.array_equal(x, y) for x, y in zip(p, q)) for p, q in zip(a, b)), \
        "the same seed and actions gave different steps"
    venv.close()
    venv.close()
