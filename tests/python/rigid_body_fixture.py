"""Turn a run folder into one whose load is a rigid body spinning about e3 (a test fixture).

    /usr/bin/python3 tests/python/rigid_body_fixture.py RUN_DIR [--rate 1.5] [--yaw0 0.3]
                          [--shape triangle:0.6 | box:a,b,c | bar:L | none]
                          [--error] [--schema]

Appends, after every existing column of RUN_DIR/trajectory.csv, the columns the
simulator writes for a rigid-body load: R0_11..R0_33 (its attitude R_0 = Rz(yaw0 + rate
t), row by row) and W0_x..z (its body rate, (0, 0, rate)); with --error also the
controller's attitude error eR0_x..z (0.2 exp(-t) along body x). Sets summary.json
"scenario" "payload" "type" to "rigid-body" and "shape" (default: an equilateral
triangle of side 0.6, none: no key), and gives vehicle i the attachment rho_i at the
triangle's vertex i (angle 2 pi (i - 1) / 3 from +x, circumradius s / sqrt 3; for n
other than 3, or a shape that is not a triangle, points on that circle spread
evenly). Each vehicle moves to p_i - l_i q_i, p_i = y + R_0 rho_i, with its logged
direction q_i kept. --schema also lists the new columns in summary.json "log" (as the
channels R_0, Omega_0, e_R0), as a run folder of the simulator would.
"""

import argparse
import json
import os

import numpy as np


def rz(angle):
    """(N, 3, 3) rotations by `angle` (N,) about e3."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((len(angle), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def attachments(n, side=0.6):
    """rho_1..rho_n on the circle of radius side / sqrt 3 in the body x-y plane, vertex 1
    on +x: for n = 3 the vertices of the equilateral triangle of that side."""
    r = side / np.sqrt(3.0)
    return [[r * np.cos(2 * np.pi * k / n), r * np.sin(2 * np.pi * k / n), 0.0]
            for k in range(n)]


def add_rigid_body(run_dir, rate=1.5, yaw0=0.3, shape=None, error=False, schema=False,
                   rhos=None):
    """Rewrite run_dir as a run with a spinning rigid-body load (see the module doc);
    shape defaults to {"triangle": 0.6}, False for none. Returns (rhos, shape)."""
    shape = {"triangle": 0.6} if shape is None else shape
    path = os.path.join(run_dir, "trajectory.csv")
    with open(path, encoding="utf-8") as fh:
        names = fh.readline().strip().split(",")
        data = np.loadtxt(fh, delimiter=",", ndmin=2)
    col = {name: k for k, name in enumerate(names)}
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as fh:
        summary = json.load(fh)
    n = max(int(c[1:-2]) for c in names if c.startswith("q") and c.endswith("_x")
            and c[1:-2].isdigit())
    t = data[:, col["t"]]
    y = data[:, [col[f"y_{a}"] for a in "xyz"]]
    R0 = rz(yaw0 + rate * t)
    if rhos is None:
        rhos = attachments(n, shape.get("triangle", 0.6) if shape else 0.6)
    vehicles = summary.setdefault("scenario", {}).setdefault("vehicles", [])
    while len(vehicles) < n:
        vehicles.append({})
    for i in range(1, n + 1):
        rho = np.asarray(rhos[i - 1], dtype=float)
        vehicles[i - 1]["attachment"] = rho.tolist()
        length = vehicles[i - 1].get("link_length")
        if f"x{i}_x" not in col:
            continue
        x = data[:, [col[f"x{i}_{a}"] for a in "xyz"]]
        if not length:
            length = float(np.median(np.linalg.norm(x - y, axis=1)))
        q = data[:, [col[f"q{i}_{a}"] for a in "xyz"]]
        x = y + R0 @ rho - length * q
        for k, a in enumerate("xyz"):
            data[:, col[f"x{i}_{a}"]] = x[:, k]
    extra_names = [f"R0_{r}{c}" for r in "123" for c in "123"] + [f"W0_{a}" for a in "xyz"]
    extra = [R0[:, r, c] for r in range(3) for c in range(3)]
    extra += [0 * t, 0 * t, rate + 0 * t]
    if error:
        extra_names += [f"eR0_{a}" for a in "xyz"]
        extra += [0.2 * np.exp(-t), 0 * t, 0 * t]
    names += extra_names
    data = np.column_stack([data] + extra)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.17g")
    payload = summary["scenario"].setdefault("payload", {})
    payload["type"] = "rigid-body"
    if shape:
        payload["shape"] = shape
    log = summary.get("log")
    if schema and isinstance(log, dict) and isinstance(log.get("channels"), list):
        for name, shp, cols, unit in (("R_0", [3, 3], extra_names[:9], ""),
                                      ("Omega_0", [3], extra_names[9:12], "rad/s"),
                                      ("e_R0", [3], extra_names[12:], "")):
            if cols:
                log["channels"].append({"name": name, "shape": shp, "per_vehicle": False,
                                        "unit": unit, "description": "rigid-body fixture",
                                        "columns": cols})
        log["columns"] = len(names)
    with open(os.path.join(run_dir, "summary.json"), "w", encoding="utf-8") as fh:
        json.dump(summary, fh, indent=2)
    return rhos, shape


def _shape(text):
    if text == "none":
        return False
    kind, _, size = text.partition(":")
    values = [float(v) for v in size.split(",")]
    return {kind: values if kind == "box" else values[0]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir")
    parser.add_argument("--rate", type=float, default=1.5)
    parser.add_argument("--yaw0", type=float, default=0.3)
    parser.add_argument("--shape", type=_shape, default=None)
    parser.add_argument("--error", action="store_true")
    parser.add_argument("--schema", action="store_true")
    args = parser.parse_args()
    add_rigid_body(args.run_dir, args.rate, args.yaw0, args.shape, args.error, args.schema)


if __name__ == "__main__":
    main()
