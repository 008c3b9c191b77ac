"""multilift.VectorEnv and multilift.run_many as a Python user calls them, through the
whole API (action checks, the C++ batch, observations, info): environment steps per
second of the paper's n = 4 relative system with physics at 1 kHz and actions at 100 Hz
(substeps 10), for 1, 16 and 256 environments on 1 and 2 threads; and 8 runs of the
paper's scenario (10 s each) with run_many on 1 and 2 threads. Medians of REPEATS.

    PYTHONPATH=python:build/python /usr/bin/python3 bench/bench_python.py   (make bench)
"""

import os
import statistics
import time

import numpy as np

import multilift

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER = os.path.join(ROOT, "scenarios", "paper-relative-n4.yaml")
REPEATS = 5
# replace: each vehicle's share of the weight, straight up (e3 points down)
HOVER = np.tile([(0.755 + 0.1) * 9.81, 0.0, 0.0, 0.0], 4)


def env_steps_per_second(num_envs, threads, mode, seconds=1.0):
    venv = multilift.VectorEnv(PAPER, num_envs, mode=mode, substeps=10, threads=threads)
    venv.reset(seed=0)
    actions = np.tile(HOVER if mode == "replace" else np.zeros(16), (num_envs, 1))
    venv.step(actions)
    rates = []
    for _ in range(REPEATS):
        steps, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds / REPEATS:
            venv.step(actions)
            steps += num_envs
        rates.append(steps / (time.perf_counter() - start))
    venv.close()
    return statistics.median(rates)


def run_many_seconds(jobs):
    s = multilift.load_scenario(PAPER)
    times = []
    for _ in range(3):
        start = time.perf_counter()
        multilift.run_many([s] * 8, jobs=jobs)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    print(f"bench_python: VectorEnv, paper n = 4, 1 kHz physics, 100 Hz actions "
          f"(median of {REPEATS})")
    print(f"  {'mode':8s} {'envs':>5s} {'1 thread':>14s} {'2 threads':>14s} {'ratio':>6s}")
    for mode in ("replace", "add"):
        for n in (1, 16, 256):
            one = env_steps_per_second(n, 1, mode)
            two = env_steps_per_second(n, 2, mode)
            print(f"  {mode:8s} {n:5d} {one:11,.0f} /s {two:11,.0f} /s {two / one:6.2f}")
    serial, parallel = run_many_seconds(1), run_many_seconds(2)
    print("bench_python: run_many, 8 paper runs of 10 s (median of 3)")
    print(f"  jobs=1 {serial:7.3f} s   jobs=2 {parallel:7.3f} s   ratio {parallel / serial:.3f}")


if __name__ == "__main__":
    main()
