"""Turn a run folder into one whose links are cables that go slack (a test fixture).

    /usr/bin/python3 tests/python/cable_fixture.py RUN_DIR [--slack LINK:T0:T1 ...]
                          [--links 1,2,...] [--shrink 0.8] [--restitution 0]

Appends, after every existing column of RUN_DIR/trajectory.csv and for every vehicle i
whose link is a cable (--links, default every vehicle), the columns the simulator writes
for a cable: slack<i>, distance<i>, xdot<i>_x..z; adds the key "cables" (links, events)
to RUN_DIR/summary.json, and the channels slack, distance, x_dot to its log schema when
it has one. Link LINK is slack for
T0 <= t < T1 (default: link 2 from 1.0 to 1.5 s): its distance |x_i - y| shrinks to
shrink * l_i half-way and back, the vehicle moves to y - distance q_i, the tension is
0. A window that starts at the first row starts slack (no "slack" event), one that runs
past the last row ends slack (no "taut" event).
"""

import argparse
import json
import os

import numpy as np


def _read(run_dir):
    path = os.path.join(run_dir, "trajectory.csv")
    with open(path, encoding="utf-8") as fh:
        names = fh.readline().strip().split(",")
        data = np.loadtxt(fh, delimiter=",", ndmin=2)
    return names, data


def _lengths(summary, n, names, data):
    out = []
    vehicles = (summary.get("scenario") or {}).get("vehicles") or []
    for i in range(1, n + 1):
        if i <= len(vehicles) and isinstance(vehicles[i - 1], dict) and \
                vehicles[i - 1].get("link_length"):
            out.append(float(vehicles[i - 1]["link_length"]))
            continue
        x = data[:, [names.index(f"x{i}_{a}") for a in "xyz"]]
        y = data[:, [names.index(f"y_{a}") for a in "xyz"]]
        out.append(float(np.median(np.linalg.norm(x - y, axis=1))))
    return out


def add_cables(run_dir, windows=None, shrink=0.8, restitution=0.0, impulse=0.35,
               links=None):
    """Rewrite run_dir as a run with cables (see the module doc); windows maps a link
    (1-based) to a list of (t0, t1); links lists the cables (default: every vehicle).
    Returns the summary's "cables" dict."""
    windows = {2: [(1.0, 1.5)]} if windows is None else windows
    names, data = _read(run_dir)
    col = {name: k for k, name in enumerate(names)}
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as fh:
        summary = json.load(fh)
    n = max(int(c[1:-2]) for c in names if c.startswith("q") and c.endswith("_x")
            and c[1:-2].isdigit())
    t = data[:, col["t"]]
    y = data[:, [col[f"y_{a}"] for a in "xyz"]]
    lengths = _lengths(summary, n, names, data)
    cabled = list(range(1, n + 1)) if links is None else sorted(links)
    extra_names, extra = [], []
    links, events = [], []
    for i in cabled:
        length = lengths[i - 1]
        q = data[:, [col[f"q{i}_{a}"] for a in "xyz"]]
        slack = np.zeros(len(t))
        distance = np.full(len(t), length)
        slack_time, slack_events = 0.0, 0
        for t0, t1 in windows.get(i, []):
            inside = (t >= t0) & (t < t1)
            slack[inside] = 1.0
            u = (t[inside] - t0) / (t1 - t0)
            distance[inside] = length * (1.0 - (1.0 - shrink) * np.sin(np.pi * u))
            if t0 > t[0]:
                events.append({"t": float(t0), "link": i, "kind": "slack"})
                slack_events += 1
            if t1 <= t[-1]:
                events.append({"t": float(t1), "link": i, "kind": "taut",
                               "impulse": impulse})
            slack_time += min(t1, float(t[-1])) - max(t0, float(t[0]))
        if np.any(slack > 0):
            x = y - distance[:, None] * q
            for k, a in enumerate("xyz"):
                data[:, col[f"x{i}_{a}"]] = x[:, k]
            data[slack > 0, col[f"tension{i}"]] = 0.0
        x = data[:, [col[f"x{i}_{a}"] for a in "xyz"]]
        xdot = np.gradient(x, t, axis=0) if len(t) > 1 else np.zeros_like(x)
        extra_names += [f"slack{i}", f"distance{i}"] + [f"xdot{i}_{a}" for a in "xyz"]
        extra += [slack, np.linalg.norm(x - y, axis=1)] + [xdot[:, k] for k in range(3)]
        links.append({"link": i, "restitution": restitution, "slack_events": slack_events,
                      "slack_time": round(slack_time, 10)})
    events.sort(key=lambda e: (e["t"], e["link"]))
    names += extra_names
    data = np.column_stack([data] + extra)
    with open(os.path.join(run_dir, "trajectory.csv"), "w", encoding="utf-8") as fh:
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.17g")
    summary["cables"] = {"links": links, "events": events}
    log = summary.get("log")
    if isinstance(log, dict) and isinstance(log.get("channels"), list):
        for name, stem, shape, unit in (("slack", "slack", [], ""),
                                        ("distance", "distance", [], "m"),
                                        ("x_dot", "xdot", [3], "m/s")):
            cols = [f"{stem}{i}" + (f"_{a}" if shape else "") for i in cabled
                    for a in ("xyz" if shape else "-")]
            log["channels"].append({"name": name, "shape": shape, "per_vehicle": True,
                                    "unit": unit, "description": "cable fixture",
                                    "columns": cols, "logged_vehicles": cabled})
        log["columns"] = len(names)
    with open(os.path.join(run_dir, "summary.json"), "w", encoding="utf-8") as fh:
        json.dump(summary, fh, indent=2)
    return summary["cables"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir")
    parser.add_argument("--slack", action="append", metavar="LINK:T0:T1", default=[])
    parser.add_argument("--links", metavar="1,2,...", help="the cables (default: all)")
    parser.add_argument("--shrink", type=float, default=0.8)
    parser.add_argument("--restitution", type=float, default=0.0)
    args = parser.parse_args()
    windows = {}
    for spec in args.slack:
        link, t0, t1 = spec.split(":")
        windows.setdefault(int(link), []).append((float(t0), float(t1)))
    links = [int(i) for i in args.links.split(",")] if args.links else None
    add_cables(args.run_dir, windows or None, args.shrink, args.restitution, links=links)


if __name__ == "__main__":
    main()
