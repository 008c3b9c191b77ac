"""Env, VectorEnv and run_many: gymnasium's API contract (check_env, check_vector_env),
termination with its analytic instants, vectorized results equal to serial ones bit for
bit, and parallel runs equal to single ones.

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_env.py
"""

import math
import os

import numpy as np
import pytest

from conftest import REPO, require_core

require_core()

import multilift  # noqa: E402
from multilift.spaces import StandInBox  # noqa: E402

RELATIVE = os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")
INERTIAL = os.path.join(REPO, "scenarios", "paper-inertial-n4.yaml")
PENDULUM = os.path.join(REPO, "scenarios", "paper-inverted-pendulum-n1-simplified.yaml")
FREE_FALL = os.path.join(REPO, "scenarios", "free-fall-check.yaml")
CABLES = os.path.join(REPO, "scenarios", "paper-relative-n4-cables.yaml")
# Lagged rotors (time_constant 0.03 s, primed at each reset), sensing noise and delayless
# 200 Hz hold, turbulence: every part of the state a reset must restore.
REALISTIC = os.path.join(REPO, "scenarios", "realistic-relative-n4.yaml")


def short(path, seconds):
    return multilift.load_scenario(path, overrides=[f"duration={seconds}"])


# ---- the API contract ------------------------------------------------------------------------
def test_env_passes_the_api_checker():
    multilift.check_env(multilift.Env(short(RELATIVE, 0.5), render_mode="rgb_array"))
    multilift.check_env(multilift.Env(short(RELATIVE, 0.5), mode="replace",
                                      observation=multilift.Env.STATE_OBSERVATION,
                                      action_bounds=(0.0, 10.0)))
    multilift.check_env(multilift.Env(short(FREE_FALL, 0.5), initial_perturbation=0.1))


def test_vector_env_passes_the_api_checker():
    multilift.check_vector_env(multilift.VectorEnv(short(RELATIVE, 0.05), 3, threads=2), steps=12)


def test_the_checkers_pass_with_lagged_rotors_noise_and_random_actions():
    # A reset primes the rotors from the scenario's law, not from the action still held
    # from the last episode, so reset(seed) gives the same episode every time.
    multilift.check_env(multilift.Env(short(REALISTIC, 0.1), action_bounds=(-0.5, 0.5)))
    multilift.check_env(multilift.Env(short(REALISTIC, 0.1), mode="replace",
                                      observation=multilift.Env.STATE_OBSERVATION,
                                      action_bounds=(0.0, 6.0)))
    # 10 steps of 5-step episodes: the checker's second run then resets while the first
    # run's last action is still held (12 would end on an autoreset, which clears it).
    multilift.check_vector_env(multilift.VectorEnv(short(REALISTIC, 0.05), 2, threads=2,
                                                   action_bounds=(-0.5, 0.5)), steps=10)


def test_a_reset_after_an_episode_gives_the_first_episode_bit_for_bit():
    # A fresh environment's episode, then the same seed and actions after an episode of
    # other actions: the same observations and states, to the bit (rotor thrusts included).
    # 0.2 s: 20 steps of the log interval, 15 of them taken.
    env = multilift.Env(short(REALISTIC, 0.2), action_bounds=(-0.5, 0.5))

    def episode(seed):
        obs, _ = env.reset(seed=3)
        env.action_space.seed(seed)
        out, states = [obs], [env.sim.state]
        for _ in range(15):
            obs, _, term, trunc, _ = env.step(env.action_space.sample())
            out.append(obs)
            states.append(env.sim.state)
            if term or trunc:
                break
        return out, states

    first, first_states = episode(3)
    episode(11)
    again, again_states = episode(3)
    assert len(first) == len(again) == 16
    for a, b in zip(first, again):
        assert np.array_equal(a, b)
    for a, b in zip(first_states, again_states):
        assert a.keys() == b.keys()
        for key in a:
            assert np.array_equal(np.asarray(a[key]), np.asarray(b[key])), key


def test_the_checker_catches_a_broken_environment():
    class Broken(multilift.Env):
        def reset(self, seed=None, options=None):
            obs, info = super().reset(seed=None, options=options)  # drops the seed
            return obs, info

    with pytest.raises(AssertionError, match="seed"):
        multilift.check_env(Broken(short(RELATIVE, 0.5), initial_perturbation=0.1))

    class FlagsAsInts(multilift.Env):
        def step(self, action=None):
            o, r, term, trunc, info = super().step(action)
            return o, r, int(term), trunc, info

    with pytest.raises(AssertionError, match="terminated must be a bool"):
        multilift.check_env(FlagsAsInts(short(RELATIVE, 0.5)))


def test_spaces_and_flat_actions():
    env = multilift.Env(short(RELATIVE, 0.2))
    assert env.observation_space.shape == (6 + 12 * 4,) and env.action_space.shape == (16,)
    assert env.observation_space.dtype == np.float64
    a = np.random.default_rng(3).normal(size=(4, 4)) * 0.1
    env.reset(seed=1)
    flat = [env.step(a.ravel()) for _ in range(3)]
    env.reset(seed=1)
    rows = [env.step(a) for _ in range(3)]
    for x, y in zip(flat, rows):
        assert np.array_equal(x[0], y[0]) and x[1] == y[1]
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(15))
    bad = np.zeros(16)
    bad[4] = math.inf
    with pytest.raises(ValueError, match=r"action\[4\] \(vehicle 2's f\) is inf"):
        env.step(bad)


def test_stand_in_box():
    box = StandInBox(np.array([0.0, -1.0, -np.inf]), np.array([1.0, np.inf, np.inf]))
    box.seed(4)
    draws = np.array([box.sample() for _ in range(2000)])
    assert np.all((draws[:, 0] >= 0) & (draws[:, 0] <= 1)) and np.all(draws[:, 1] >= -1)
    # uniform on [0, 1]: mean 1/2 within 5 standard errors (sqrt(1/12 / 2000) = 0.0065)
    assert abs(draws[:, 0].mean() - 0.5) < 5 * 0.0065
    # N(0, 1) where unbounded: mean 0 within 5 standard errors (1 / sqrt(2000) = 0.022)
    assert abs(draws[:, 2].mean()) < 5 * 0.022
    assert box.contains(draws[0]) and not box.contains(np.array([2.0, 0.0, 0.0]))
    assert not box.contains(np.zeros(2))
    box.seed(4)
    assert np.array_equal(box.sample(), draws[0])
    with pytest.raises(ValueError, match="low"):
        StandInBox(1.0, 0.0, shape=(2,))


# ---- what the environment observes and rewards ----------------------------------------------
def test_default_observation_is_the_laws_errors():
    """The default observation is (15), (23), (31) of the scenario's law at the state."""
    s = short(RELATIVE, 0.3)
    env = multilift.Env(s)
    law = multilift.controller(s)
    obs, _ = env.reset()
    for k in range(5):
        d = law.details(env.sim.state, env.sim.time)
        per = np.concatenate([d["e_q"], d["e_omega"], d["e_R"], d["e_Omega"]], axis=1)
        expected = np.concatenate([d["e_y"], d["e_ydot"], per.ravel()])
        assert np.array_equal(obs, expected), k
        obs = env.step(None)[0]
    # open loop has no law: the state is observed
    assert multilift.Env(FREE_FALL).observation_parts == multilift.Env.STATE_OBSERVATION
    with pytest.raises(ValueError, match="no geometric controller"):
        multilift.Env(FREE_FALL, observation=["e_y"])


def test_zero_action_follows_the_run():
    s = short(RELATIVE, 0.3)
    run = multilift.run(s)
    env = multilift.Env(s, observation=multilift.Env.STATE_OBSERVATION)
    obs, info = env.reset(seed=0)
    assert obs.shape == (9 + 18 * 4,) and info["t"] == 0.0
    k, truncated = 0, False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(np.zeros(16))
        k += 1
        assert not terminated
        assert np.array_equal(obs[0:3], run.y[k]) and np.array_equal(obs[6:9], run.y_d[k])
        assert np.array_equal(obs[9:12], run.q[k, 0])
        assert np.array_equal(obs[15:24], run.R[k, 0].ravel())
        # |e_y| summed in the order numpy sums three squares: equal to the last bit
        assert reward == -np.linalg.norm(run.y[k] - run.y_d[k])
    assert k == len(run) - 1 and info["t"] == run.t[-1]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(None)


def test_reward_weights_effort_and_velocity_error():
    s = short(RELATIVE, 0.2)
    env = multilift.Env(s, reward={"e_y": 2.0, "e_ydot": 0.5, "effort": 0.01},
                        observation=multilift.Env.STATE_OBSERVATION)
    env.reset()
    a = np.full(16, 0.1)
    obs, reward, *_ = env.step(a)
    y, y_dot = obs[0:3], obs[3:6]
    t = env.sim.time
    # ẏ_d by a central difference of y_d (the paper's reference, a trigonometric curve):
    # its error is h² |y_d'''| / 6 ~ 1e-12 with h = 1e-5, far below the 1e-9 allowed.
    h = 1e-5
    yd_dot = (env.sim.reference(t + h) - env.sim.reference(t - h)) / (2 * h)
    expected = (-2.0 * np.linalg.norm(y - obs[6:9]) - 0.5 * np.linalg.norm(y_dot - yd_dot)
                - 0.01 * 16 * 0.01)
    assert reward == pytest.approx(expected, abs=1e-9)
    with pytest.raises(ValueError, match="unknown weights"):
        multilift.Env(s, reward={"e_z": 1.0})


# ---- when an episode ends --------------------------------------------------------------------
def test_leaving_the_box_at_the_ballistic_instant():
    """Without thrust the system falls freely from rest: y_z = g t² / 2, so the load
    leaves a box of half-width 1 m at t* = sqrt(2 / g) = 0.4515 s, and the episode ends
    at the first environment step (0.01 s) ending after it."""
    env = multilift.Env(short(FREE_FALL, 2.0), mode="replace", bounds=1.0)
    obs, _ = env.reset()
    z0 = obs[2]
    t_star = math.sqrt(2.0 / 9.81)
    while True:
        obs, reward, terminated, truncated, info = env.step(np.zeros(4))
        # RK4 integrates a constant acceleration exactly: 1e-12 m allows for rounding
        assert obs[2] - z0 == pytest.approx(0.5 * 9.81 * info["t"] ** 2, abs=1e-12)
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["t"] == pytest.approx(math.ceil(t_star / 0.01) * 0.01, abs=1e-12)
    assert "the load left the box" in info["error"]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))
    env.reset()
    assert env.step(np.zeros(4))[2] is False


def test_compression_beyond_the_bound_ends_the_episode():
    """The inverted pendulum pushes on its link by design (tension about -1.07 N at the
    start): off by default, a bound of 0.5 N ends it in the first step."""
    env = multilift.Env(short(PENDULUM, 0.5), max_compression=0.5)
    env.reset()
    obs, reward, terminated, truncated, info = env.step(None)
    assert terminated and "link 1 in compression" in info["error"]
    assert "max_compression" in info["error"]
    env = multilift.Env(short(PENDULUM, 0.5))
    env.reset()
    assert not env.step(None)[2]


def test_the_scenarios_ground_and_termination_end_the_episode():
    """A drop without thrust reaches a ground 3 m below at sqrt(2 * 3 / g) (located inside
    the step); the scenario's termination section sets Env's defaults."""
    s = short(FREE_FALL, 2.0)
    s.controller.thrust = [0.0]
    s.environment = {"ground": {"z": 3.0}}
    env = multilift.Env(s, substeps=10)
    env.reset()
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(None)
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["error"].startswith("crashed: the load reached the ground")
    assert info["t"] == pytest.approx(math.sqrt(6.0 / 9.81), abs=1e-10)
    assert env.sim.outcome.result == "crashed" and env.sim.outcome.t == info["t"]
    with pytest.raises(multilift.SimulationError, match="the flight has ended .crashed"):
        env.sim.step()
    # Without a termination section: the 10 m box; with one, the scenario's criteria,
    # and its max_compression unless Env is given one.
    assert env.bounds[1][2] == pytest.approx(10.0)
    s.termination = {"max_compression": 0.5}
    env = multilift.Env(s)
    assert np.all(np.isinf(env.bounds[1])) and env.max_compression == 0.5
    pendulum = short(PENDULUM, 0.5)
    pendulum.termination = {"max_compression": 0.5}
    env = multilift.Env(pendulum)
    env.reset()
    obs, reward, terminated, truncated, info = env.step(None)
    assert terminated and info["error"].startswith("lost: link 1 in compression")
    env = multilift.Env(pendulum, max_compression=math.inf)  # replaced: off
    env.reset()
    assert not env.step(None)[2]


def test_a_failing_step_terminates_with_its_reason():
    env = multilift.Env(short(FREE_FALL, 5.0), mode="replace")
    env.reset()
    for _ in range(500):
        obs, reward, terminated, truncated, info = env.step([[7.4, 1e200, 0.0, 0.0]])
        if terminated:
            break
    assert terminated and not truncated and "non-finite" in info["error"]
    # the state stays at the start of the failed step; the reward of an action of
    # 1e200 N m is -inf (its effort overflows), never NaN
    assert np.all(np.isfinite(obs)) and reward == -math.inf


def test_truncated_at_the_duration():
    env = multilift.Env(short(RELATIVE, 0.05))
    env.reset()
    flags = [env.step(None)[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]
    assert env.sim.time == pytest.approx(0.05, abs=1e-15)


def test_the_last_step_ends_at_the_duration():
    # Before: a step ran all its substeps past the duration (substeps 10**5 flew 100 s of
    # a 10 s scenario before saying truncated) and a large count never returned.
    env = multilift.Env(short(RELATIVE, 0.05), substeps=3)  # 50 steps of 1 ms
    env.reset()
    ends = []
    while True:
        _, _, terminated, truncated, info = env.step(None)
        ends.append(info["t"])
        if terminated or truncated:
            break
    assert truncated and not terminated and len(ends) == 17  # 16 steps of 3, one of 2
    assert ends[-2] == pytest.approx(0.048, abs=1e-15)
    assert ends[-1] == pytest.approx(0.05, abs=1e-15) and env.sim.steps == 50
    huge = multilift.Env(short(RELATIVE, 0.05), substeps=10**12)
    huge.reset()
    _, _, terminated, truncated, info = huge.step(None)
    assert truncated and not terminated and info["t"] == pytest.approx(0.05, abs=1e-15)


def test_render_is_an_rgb_picture():
    env = multilift.Env(short(RELATIVE, 0.2), render_mode="rgb_array")
    env.reset()
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (480, 480, 3)
    # something is drawn: the vehicles' colours and the black load, not a blank canvas
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50
    with pytest.warns(UserWarning, match="render_mode"):
        assert multilift.Env(short(RELATIVE, 0.2)).render() is None


def test_options_are_checked():
    s = short(RELATIVE, 0.2)
    with pytest.raises(ValueError, match="unknown part 'e_z'"):
        multilift.Env(s, observation=["e_y", "e_z"])
    with pytest.raises(ValueError, match="bounds"):
        multilift.Env(s, bounds=([0, 0, 0], [1, 1]))
    with pytest.raises(ValueError, match="max_compression"):
        multilift.Env(s, max_compression=-1)
    with pytest.raises(ValueError, match="render_mode"):
        multilift.Env(s, render_mode="human")
    env = multilift.Env(s)
    env.close()
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()


# ---- VectorEnv -------------------------------------------------------------------------------
def serial_episodes(scenario, seeds, actions, **options):
    """What num_envs separate Envs give for the actions, with next-step autoreset."""
    out = []
    for i, seed in enumerate(seeds):
        env = multilift.Env(scenario, **options)
        obs, _ = env.reset(seed=seed)
        rows, ended = [], False
        for a in actions:
            if ended:
                obs, _ = env.reset()
                rows.append((obs, 0.0, False, False))
                ended = False
                continue
            obs, r, term, trunc, _ = env.step(a[i])
            rows.append((obs, r, term, trunc))
            ended = term or trunc
        out.append(rows)
    return out


@pytest.mark.parametrize("threads", [1, 2])
def test_vector_env_equals_serial_envs_bit_for_bit(threads):
    """With autoreset (episodes of 4 steps), perturbed initial states and random
    actions, environment i of the batch is an Env seeded 10 + i, whatever the threads."""
    s = short(RELATIVE, 0.04)
    options = dict(initial_perturbation=0.2, mode="add")
    N = 5
    actions = np.random.default_rng(0).normal(0.0, 0.2, size=(11, N, 16))
    venv = multilift.VectorEnv(s, N, threads=threads, **options)
    assert venv.threads == threads
    obs, _ = venv.reset(seed=10)
    got = [venv.step(a)[:4] for a in actions]
    want = serial_episodes(s, [10 + i for i in range(N)], actions, **options)
    for k in range(len(actions)):
        for i in range(N):
            o, r, term, trunc = want[i][k]
            assert np.array_equal(got[k][0][i], o), (k, i)
            assert got[k][1][i] == r and got[k][2][i] == term and got[k][3][i] == trunc, (k, i)
    assert any(got[k][3].any() for k in range(len(actions)))  # episodes did end


def test_vector_env_from_a_factory_and_a_list():
    venv = multilift.VectorEnv(lambda i: short(RELATIVE, 0.05 + 0.01 * i), 3)
    venv.reset(seed=0)
    ends = []
    for _ in range(8):
        *_, term, trunc, info = venv.step(np.zeros((3, 4, 4)))
        ends.append(trunc.copy())
    assert [int(np.argmax([e[i] for e in ends])) for i in range(3)] == [4, 5, 6]
    with pytest.raises(ValueError, match="same number of vehicles"):
        multilift.VectorEnv([RELATIVE, FREE_FALL])
    # one task serves all: its default substeps (log.every) must be every environment's
    coarse = multilift.load_scenario(RELATIVE, overrides=["log.every=0.02"])
    with pytest.raises(ValueError, match="substeps"):
        multilift.VectorEnv([short(RELATIVE, 1.0), coarse])
    assert multilift.VectorEnv([short(RELATIVE, 1.0), coarse], substeps=10).substeps == 10
    with pytest.raises(ValueError, match=r"action\[1, 0\] \(environment 1, vehicle 1's f\) is nan"):
        v = multilift.VectorEnv(RELATIVE, 2)
        v.reset()
        a = np.zeros((2, 16))
        a[1, 0] = math.nan
        v.step(a)


def test_vector_env_reports_terminations_in_info():
    venv = multilift.VectorEnv(short(FREE_FALL, 2.0), 2, mode="replace", bounds=1.0)
    venv.reset()
    for _ in range(60):
        obs, r, term, trunc, info = venv.step(np.zeros((2, 4)))
        if term.any():
            break
    assert term.all() and info["_error"].all()
    assert all("left the box" in e for e in info["error"])


def test_the_flight_outcome_is_in_info_at_the_episodes_end():
    """With termination.stop: false a loss does not end the episode: it ends truncated at
    the duration, and info's outcome says the flight was lost, and when (the paper's run
    starts 1.08 m from y_d, beyond a load_error of 0.01 m already at t = 0, which the first
    step judges)."""
    s = short(RELATIVE, 0.05)
    s.termination = {"load_error": 0.01, "stop": False}
    env = multilift.Env(s, substeps=10)
    env.reset()
    obs, reward, terminated, truncated, info = env.step(None)
    assert not (terminated or truncated) and "outcome" not in info
    for _ in range(10):
        obs, reward, terminated, truncated, info = env.step(None)
        if truncated:
            break
    assert truncated and not terminated
    assert info["outcome"].result == "lost" and info["outcome"].t == 0.0
    assert "termination.load_error = 0.01 m" in info["outcome"].reason
    assert info["outcome"] == env.sim.outcome
    # A flight that completes says so.
    env = multilift.Env(short(RELATIVE, 0.05), substeps=10)
    env.reset()
    for _ in range(10):
        obs, reward, terminated, truncated, info = env.step(None)
        if truncated:
            break
    assert truncated and info["outcome"].result == "completed"
    # VectorEnv: per environment, with its mask, on the step that ends the episode only
    # (no box for either: their scenarios' defaults differ, so it is given).
    venv = multilift.VectorEnv([s, short(RELATIVE, 0.1)], substeps=10, bounds=math.inf)
    venv.reset()
    for _ in range(5):
        obs, r, term, trunc, info = venv.step(np.zeros((2, 16)))
    assert list(trunc) == [True, False] and not term.any()
    assert list(info["_outcome"]) == [True, False] and info["outcome"][1] is None
    assert info["outcome"][0].result == "lost"
    obs, r, term, trunc, info = venv.step(np.zeros((2, 16)))  # environment 0 autoresets
    assert "outcome" not in info
    # Ended by the environment's own box, which the simulator does not know of: the
    # flight is lost there, for the reason info's error gives, not completed.
    env = multilift.Env(short(RELATIVE, 0.8), bounds=0.5)
    env.reset(seed=0)
    for _ in range(80):
        obs, reward, terminated, truncated, info = env.step(None)
        if terminated or truncated:
            break
    assert terminated and "left the box" in info["error"]
    assert info["outcome"] == multilift.Outcome("lost", info["error"], info["t"])
    venv = multilift.VectorEnv(short(RELATIVE, 0.8), 2, bounds=0.5)
    venv.reset(seed=0)
    for _ in range(80):
        obs, r, term, trunc, info = venv.step(np.zeros((2, 16)))
        if term.any():
            break
    assert term.all() and all(o.result == "lost" for o in info["outcome"])
    assert [o.reason for o in info["outcome"]] == list(info["error"])



def test_gymnasiums_classes_are_the_bases_where_it_can_be_imported(tmp_path):
    """gymnasium's env_checker and wrappers test isinstance(env, gymnasium.Env) and
    compare metadata["autoreset_mode"] with its AutoresetMode: where gymnasium can be
    imported, Env and VectorEnv derive from its classes and take its enum. A stand-in
    package (gymnasium is not a Debian 12 package) with the three names, in a fresh
    interpreter; without it (this one), the bases are object and the mode the string.
    str() is the environment's own repr() either way (gymnasium.Env's __str__ says only
    "<Env instance>")."""
    package = tmp_path / "gymnasium"
    (package / "vector").mkdir(parents=True)
    # gymnasium.Env's own __str__, which would hide the environment's __repr__
    (package / "__init__.py").write_text(
        "class Env:\n    def __str__(self):\n        return f'<{type(self).__name__} instance>'\n",
        encoding="utf-8")
    (package / "vector" / "__init__.py").write_text(
        "import enum\n"
        "class AutoresetMode(enum.Enum):\n    NEXT_STEP = 'NextStep'\n"
        "class VectorEnv:\n    pass\n", encoding="utf-8")
    script = (
        "import numpy as np, gymnasium, gymnasium.vector, multilift\n"
        f"s = multilift.load_scenario({RELATIVE!r}, overrides=['duration=0.05'])\n"
        "env, venv = multilift.Env(s), multilift.VectorEnv(s, 2)\n"
        "assert isinstance(env, gymnasium.Env) and isinstance(venv, gymnasium.vector.VectorEnv)\n"
        "assert venv.metadata['autoreset_mode'] is gymnasium.vector.AutoresetMode.NEXT_STEP\n"
        "multilift.check_env(env); multilift.check_vector_env(venv)\n"
        "assert str(env) == repr(env) and str(venv) == repr(venv), (str(env), str(venv))\n"
        "print('ok')\n")
    import subprocess
    import sys
    path = os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": path}, cwd=REPO)
    assert r.returncode == 0 and r.stdout == "ok\n", r.stderr
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        assert multilift.Env.__mro__[-1] is object and len(multilift.Env.__mro__) == 3
        assert multilift.VectorEnv.metadata["autoreset_mode"] == "next_step"


def test_a_resets_options_are_that_resets_alone():
    """reset(options=...) perturbs that reset only: the next reset, and every autoreset,
    take the constructor's initial_perturbation, as an Env's do (before, a VectorEnv kept
    the options' perturbation for every reset after)."""
    s = short(RELATIVE, 0.05)
    venv = multilift.VectorEnv(s, 2, substeps=10)
    plain, _ = venv.reset(seed=3)
    perturbed, _ = venv.reset(seed=3, options={"initial_perturbation": 0.2})
    assert not np.array_equal(plain, perturbed)
    again, _ = venv.reset(seed=3)
    np.testing.assert_array_equal(again, plain)
    env = multilift.Env(s, substeps=10)
    env.reset(seed=3, options={"initial_perturbation": 0.2})
    np.testing.assert_array_equal(env.reset(seed=3)[0], plain[0])
    # An autoreset after a perturbed reset starts unperturbed too.
    venv.reset(seed=3, options={"initial_perturbation": 0.2})
    for _ in range(6):
        obs, r, term, trunc, info = venv.step(np.zeros((2, 16)))
    assert not (term.any() or trunc.any())  # the step after the end: the autoreset's
    np.testing.assert_array_equal(obs[0, :3], plain[0, :3])


def test_a_reset_clears_forces_set_in_an_episode():
    """Forces set through env.sim.set_external_force act until changed, but not past a
    reset: the next episode is the scenario's, bit for bit (before, the push carried
    over and moved the load by up to 0.2 m)."""
    s = short(RELATIVE, 0.2)

    def episode(env, push):
        env.reset(seed=0)
        if push:
            env.sim.set_external_force(load=[5.0, 0.0, 0.0])
        return np.array([env.step(None)[0] for _ in range(10)])

    env = multilift.Env(s, substeps=10)
    fresh = episode(env, False)
    pushed = episode(env, True)
    assert np.abs(pushed - fresh).max() > 1e-3
    np.testing.assert_array_equal(episode(env, False), fresh)
    venv = multilift.VectorEnv(s, 2, substeps=10)
    venv.reset(seed=0)
    venv.sims[1].set_external_force(load=[5.0, 0.0, 0.0])
    venv.step(np.zeros((2, 16)))
    first, _ = venv.reset(seed=0)
    rows = [venv.step(np.zeros((2, 16)))[0] for _ in range(10)]
    np.testing.assert_array_equal(np.array(rows)[:, 1], np.array(rows)[:, 0])


def test_a_zero_weight_leaves_its_term_out():
    """With the effort's weight 0, an action whose square overflows gives the reward of the
    load's error alone (before: 0 times inf, not a number, hence -inf)."""
    env = multilift.Env(short(RELATIVE, 0.2), reward={"effort": 0.0})
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(np.full(16, 1e200))
    assert math.isfinite(info["e_y"]) and reward == -info["e_y"]


def test_the_outcome_of_max_compression_is_at_the_time_its_error_names():
    """The environment's max_compression names the start of the step whose tension broke
    it; the episode's outcome is lost at that time, as the scenario's own criterion
    reports it (before: at the step's end, one integrator step later)."""
    s = short(os.path.join(REPO, "scenarios", "paper-inverted-pendulum-n1.yaml"), 2.0)
    env = multilift.Env(s, max_compression=0.0)
    env.reset()
    while True:
        obs, reward, terminated, truncated, info = env.step(None)
        if terminated or truncated:
            break
    assert terminated and "at t = 0.098 s" in info["error"]
    assert info["outcome"].result == "lost" and info["outcome"].t == pytest.approx(0.098)
    s.termination = {"max_compression": 0.0}
    own = multilift.Env(s)
    own.reset()
    while True:
        obs, reward, terminated, truncated, own_info = own.step(None)
        if terminated or truncated:
            break
    assert own_info["outcome"].t == info["outcome"].t


def test_after_close_the_simulators_raise_too():
    env = multilift.Env(short(RELATIVE, 0.1))
    sim = env.sim
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.sim
    venv = multilift.VectorEnv(short(RELATIVE, 0.1), 2)
    venv.close()
    with pytest.raises(RuntimeError, match="closed"):
        venv.sims
    assert sim.n == 4  # a reference taken before stays the caller's own

# ---- run_many --------------------------------------------------------------------------------
def test_run_many_equals_run_bit_for_bit(tmp_path):
    scenarios = [short(RELATIVE, 0.2), short(INERTIAL, 0.2), short(CABLES, 0.2),
                 short(FREE_FALL, 0.3)]
    single = [multilift.run(s) for s in scenarios]
    many = multilift.run_many(scenarios, jobs=2,
                              out_dirs=[tmp_path / str(i) for i in range(len(scenarios))])
    for k, (a, b) in enumerate(zip(single, many)):
        assert a.columns == b.columns and np.array_equal(a.data, b.data, equal_nan=True), k
        assert a.ok == b.ok and a.steps == b.steps
    ref = tmp_path / "ref"
    multilift.run(scenarios[0], ref)
    assert (tmp_path / "0" / "trajectory.csv").read_bytes() == (ref / "trajectory.csv").read_bytes()
    assert multilift.run_many([]) == []
    with pytest.raises(TypeError, match="list"):
        multilift.run_many(RELATIVE)
    with pytest.raises(ValueError, match="jobs"):
        multilift.run_many([RELATIVE], jobs=0)
    # The thread pools' limit, as VectorEnv's threads and the CLI's --jobs; a number of
    # threads is a whole number, not 2.7 or True.
    with pytest.raises(ValueError, match="at most 4096"):
        multilift.run_many([RELATIVE], jobs=5000)
    for bad in (2.7, True):
        with pytest.raises(TypeError, match="a number of threads"):
            multilift.run_many([RELATIVE], jobs=bad)


def test_a_slack_cables_observation_is_the_laws_view_of_it():
    """While a cable is slack the state keeps its link's last held ω_i (0), and the law,
    the log and its channels take (q_i, ω_i) from y − x_i and its rate (docs/model.md
    §13). The observation and multilift.controller(s).details took the state's: ω 0 and
    errors made from it (|e_omega| 0.58 where the log says 0.84). Now each observed row
    equals the log's row of its instant, slack or taut, bit for bit."""
    s = short(CABLES, 0.2)
    log = multilift.run(s)
    env = multilift.Env(s, observation=("q", "omega", "e_omega"))
    env.reset()
    details = multilift.controller(s)
    slack_rows = 0
    for k in range(1, 20):
        obs, *_ = env.step(None)
        o = obs.reshape(4, 9)
        slack = env.sim.state["slack"].ravel()
        slack_rows += bool(slack.any())
        np.testing.assert_array_equal(o[:, 0:3], log.q[k])
        np.testing.assert_array_equal(o[:, 3:6], log.omega[k])
        np.testing.assert_array_equal(np.linalg.norm(o[:, 6:9], axis=1), log.e_omega[k])
        d = details.details(env.sim.state, env.sim.time)
        np.testing.assert_array_equal(d["e_omega"], o[:, 6:9])
    assert slack_rows >= 5, "the case needs rows with a slack cable"


def test_a_vector_envs_defaults_do_not_depend_on_the_order_of_its_scenarios():
    """One task serves every environment of a VectorEnv, and its defaults came from
    environment 0's scenario alone: with [plain, with termination] the second was ended
    by a 10 m box its own Env does not have, and with the order swapped the first lost its
    box; a termination.max_compression of environment 0 ended environment 1 too. Scenarios
    whose defaults differ are now refused, naming the argument to give. A 0-d array
    half-width is a half-width (it skipped the check of the start positions), and an
    infinite one, which is no box, needs no common start. A seed numpy refuses leaves the
    recorded seeds as they were."""
    plain = short(RELATIVE, 0.05)
    ends = multilift.load_scenario(RELATIVE, ["duration=0.05", "termination={load_error: 50}"])
    for order in ([plain, ends], [ends, plain]):
        with pytest.raises(ValueError, match="default boxes differ.*give bounds"):
            multilift.VectorEnv(order)
        multilift.VectorEnv(order, bounds=5.0).close()
    squeezed = multilift.load_scenario(
        RELATIVE, ["duration=0.05", "termination={max_compression: 0.05}"])
    with pytest.raises(ValueError, match="max_compression: the environments' scenarios give "
                                         "different defaults"):
        multilift.VectorEnv([squeezed, ends])
    multilift.VectorEnv([squeezed, ends], max_compression=0.1).close()
    moved = multilift.load_scenario(RELATIVE, ["duration=0.05", "payload.position=[0,0,-8]"])
    with pytest.raises(ValueError, match="start at different load positions"):
        multilift.VectorEnv([plain, moved], bounds=np.array(5.0))
    multilift.VectorEnv([plain, moved], bounds=math.inf).close()
    venv = multilift.VectorEnv(plain, 2)
    venv.reset(seed=0)
    with pytest.raises(ValueError):
        venv.reset(seed=-3)
    assert venv.np_random_seed == (0, 1)


def test_seeds_threads_and_render_are_checked_as_the_simulators_and_envs_are():
    """Env.reset took True as a seed (info["seed"] True) and gave 1.5 to numpy's own
    message; VectorEnv took threads=True, which run_many refuses, and its render() without
    a render mode returned None silently where Env's warns. Each now says so as its
    sibling does."""
    s = short(RELATIVE, 0.05)
    env = multilift.Env(s)
    for bad, error in ((True, TypeError), (1.5, TypeError), (-1, ValueError)):
        with pytest.raises(error, match="seed"):
            env.reset(seed=bad)
    venv = multilift.VectorEnv(s, 2)
    for bad, error in ((True, TypeError), ([0, 1.5], TypeError), ([0, -1], ValueError)):
        with pytest.raises(error, match="seed"):
            venv.reset(seed=bad)
    with pytest.warns(UserWarning, match="no render_mode"):
        assert venv.render() is None
    with pytest.raises(TypeError, match="threads"):
        multilift.VectorEnv(s, 2, threads=True)


def test_arguments_of_the_wrong_kind_are_named():
    """Arguments an Env took to a bare error: substeps = 2**70 and step(2**70) reached
    pybind11's cast ('Unable to cast Python instance'), action_bounds of the wrong shape
    numpy's broadcast error, reward=5 and reset(options=5) "'int' object is not
    iterable". Each now names the argument and what it takes."""
    s = short(RELATIVE, 0.05)
    with pytest.raises(ValueError, match="substeps must be at most 2"):
        multilift.Env(s, substeps=2 ** 70)
    with pytest.raises(ValueError, match="step: n must be at most 2"):
        multilift.Simulator(s).step(2 ** 70)
    with pytest.raises(ValueError, match="action_bounds: expected .low, high., each a number "
                                         "or 16 numbers"):
        multilift.Env(s, action_bounds=([0] * 3, [1] * 3))
    with pytest.raises(TypeError, match="reward: expected a dict of weights"):
        multilift.Env(s, reward=5)
    env = multilift.Env(s)
    with pytest.raises(TypeError, match="reset: options must be a dict"):
        env.reset(options=5)
