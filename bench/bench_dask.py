"""The Dask overhead per case: the same sweep (24 cases of the paper's n = 4 relative
run, 1 s each) in one process on 2 threads and on a LocalCluster of 2 worker processes
of one thread each, on this machine; the difference per case is what the cluster costs
(start-up of the cluster excluded, the plan's transfer and the result stream included).

    PYTHONPATH=python:build/python /usr/bin/python3 bench/bench_dask.py   (make bench)
"""

import os
import statistics
import tempfile
import time

import multilift
from distributed import Client, LocalCluster

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPEC = {
    "name": "bench-dask",
    "base": os.path.join(ROOT, "scenarios", "paper-relative-n4.yaml"),
    "set": {"duration": 1.0},
    "grid": {"controller.gains.epsilon": [0.1, 0.15, 0.2, 0.25, 0.3, 0.35]},
    "random": {"samples": 4, "seed": 1},
}
REPEATS = 3


def timed(**kw):
    start = time.perf_counter()
    frame = multilift.sweep(SPEC, **kw)
    return time.perf_counter() - start, frame


def main():
    cases = len(SPEC["grid"]["controller.gains.epsilon"]) * SPEC["random"]["samples"]
    with tempfile.TemporaryDirectory():
        local = [timed(jobs=2)[0] for _ in range(REPEATS)]
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
            timed(client=client)  # the workers import multilift once
            dask = [timed(client=client)[0] for _ in range(REPEATS)]
    lo, da = statistics.median(local), statistics.median(dask)
    print(f"bench_dask: {cases} cases, median of {REPEATS}")
    print(f"  local, 2 threads        {lo:8.3f} s   {cases / lo:7.1f} cases/s")
    print(f"  LocalCluster, 2 workers {da:8.3f} s   {cases / da:7.1f} cases/s")
    print(f"  Dask overhead per case  {1e3 * (da - lo) / cases:8.2f} ms")


if __name__ == "__main__":
    main()
