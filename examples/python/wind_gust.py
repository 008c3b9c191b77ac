"""A wind gust on the load: step the simulator yourself and add an external force.

    PYTHONPATH=python:build/python /usr/bin/python3 examples/python/wind_gust.py [--out DIR] [--quick]

Flies scenarios/paper-relative-n4.yaml twice, with and without a gust: a force on the
load along e1 with a (1 - cos) profile of --peak newtons from --start for --length s.
The gust is set before every integrator step with Simulator.set_external_force, so it
acts at every stage of the step. Plots |e_y| and the link tensions of both flights to
DIR/wind_gust.png and prints the largest deviation the gust caused.
"""

import argparse
import math
import os
import sys

import numpy as np

import multilift

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def gust(t, start, length, peak):
    if not start <= t <= start + length:
        return 0.0
    return 0.5 * peak * (1.0 - math.cos(2.0 * math.pi * (t - start) / length))


def fly(scenario, duration, start, length, peak):
    sim = multilift.Simulator(scenario)
    sim.reset()
    rows = []
    while sim.time < duration - 0.5 * sim.dt:
        sim.set_external_force(load=[gust(sim.time, start, length, peak), 0.0, 0.0])
        sim.step()
        if sim.steps % sim.log_stride == 0:
            x = sim.state
            e_y = np.linalg.norm(x["y"] - sim.reference())
            rows.append([sim.time, e_y, *sim.sample()["tension"]])
    return np.array(rows)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="wind-gust", help="output folder [wind-gust]")
    p.add_argument("--quick", action="store_true", help="a 1.5 s flight (for tests)")
    p.add_argument("--peak", type=float, default=3.0, help="peak force on the load [N]")
    p.add_argument("--scenario", default=os.path.join(REPO, "scenarios", "paper-relative-n4.yaml"))
    args = p.parse_args(argv)

    s = multilift.load_scenario(args.scenario)
    duration, start, length = (1.5, 0.5, 0.5) if args.quick else (10.0, 6.0, 1.0)
    calm = fly(s, duration, start, length, 0.0)
    windy = fly(s, duration, start, length, args.peak)
    after = calm[:, 0] >= start
    deviation = float(np.max(np.abs(windy[after, 1] - calm[after, 1])))
    print(f"largest change of |e_y| caused by the gust: {deviation:.4f} m")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
    axes[0].semilogy(calm[:, 0], calm[:, 1], label="calm")
    axes[0].semilogy(windy[:, 0], windy[:, 1], label=f"gust, {args.peak} N")
    axes[0].axvspan(start, start + length, color="#cccccc", alpha=0.5)
    axes[0].set_ylabel("|e_y| [m]")
    axes[0].legend()
    for i in range(s.n):
        axes[1].plot(windy[:, 0], windy[:, 2 + i], label=f"vehicle {i + 1}")
    axes[1].axvspan(start, start + length, color="#cccccc", alpha=0.5)
    axes[1].set_ylabel("tension [N] (gust)")
    axes[1].set_xlabel("t [s]")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "wind_gust.png")
    fig.savefig(path, dpi=120)
    print(path)
    return 0 if deviation > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
