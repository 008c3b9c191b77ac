"""Settling time of the paper's relative-formation run (Fig. 2) against the link gain k_q.

    PYTHONPATH=python:build/python /usr/bin/python3 examples/python/gain_sweep.py [--out DIR] [--quick]

Runs scenarios/paper-relative-n4.yaml once per k_q, in parallel threads (multilift.run
releases the GIL), and plots the settling time: the last time at which the largest link
direction error max_i |e_qi| is above --threshold. Writes DIR/gain_sweep.png and .csv.
"""

import argparse
import os
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import multilift

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def settling_time(result, threshold):
    """Last logged time with max_i |e_qi| > threshold (0 if never; inf if still above)."""
    err = result.e_q.max(axis=1)
    above = np.nonzero(~(err <= threshold))[0]
    if len(above) == 0:
        return 0.0
    if above[-1] == len(err) - 1:
        return float("inf")
    return float(result.t[above[-1] + 1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="gain-sweep", help="output folder [gain-sweep]")
    p.add_argument("--quick", action="store_true", help="3 gains, 4 s runs (for tests)")
    p.add_argument("--threshold", type=float, default=0.05, help="|e_q| threshold [0.05]")
    p.add_argument("--scenario", default=os.path.join(REPO, "scenarios", "paper-relative-n4.yaml"))
    args = p.parse_args(argv)

    base = multilift.load_scenario(args.scenario)
    if args.quick:
        base.duration = 4.0
        gains = [8.0, 16.0, 32.0]
    else:
        gains = [4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0]

    def one(k_q):
        s = base.copy()
        s.controller.gains.k_q = k_q
        return multilift.run(s)

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(pool.map(one, gains))
    times = [settling_time(r, args.threshold) if r.ok else float("nan") for r in results]

    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "gain_sweep.csv"), "w") as fh:
        fh.write("k_q,settling_time,ok\n")
        for k, t, r in zip(gains, times, results):
            fh.write(f"{k!r},{t!r},{int(r.ok)}\n")
            print(f"k_q = {k:6.2f}: settling time {t:.3f} s" + ("" if r.ok else f" ({r.error})"))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.2))
    ax.plot(gains, times, "o-")
    ax.set_xscale("log")
    ax.set_xlabel("k_q")
    ax.set_ylabel(f"settling time of max |e_q| < {args.threshold} [s]")
    ax.set_title(f"{base.name}: link gain sweep")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(args.out, "gain_sweep.png")
    fig.savefig(path, dpi=120)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
