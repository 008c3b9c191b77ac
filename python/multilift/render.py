"""An RGB picture of the system at one instant, for Env.render() (docs/python.md).

Drawn with matplotlib's Agg canvas directly, so that rendering never changes the
pyplot backend of a notebook or a script. Display frame z-up, as the figures and the
replay page: the paper's e3 points down.
"""

from __future__ import annotations

import numpy as np

from .runio import VEHICLE_COLORS, rotation_to_display, to_display

def snapshot(y, y_d, x, R, t, size=(480, 480), title=None, attachments=None):
    """uint8 array (height, width, 3): the load y (3,), its reference y_d (3,), vehicles
    at x (n, 3) with attitudes R (n, 3, 3), links from each vehicle to the load, or to
    its attachment point on a rigid-body load (attachments (n, 3), inertial, given)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)

    width, height = size
    fig = Figure(figsize=(width / 100.0, height / 100.0), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    Y, Yd = to_display(y), to_display(y_d)
    X = to_display(np.asarray(x, float).reshape(-1, 3))
    pts = np.vstack([Y[None, :], X]) if len(X) else Y[None, :]
    reach = float(np.max(np.linalg.norm(X - Y, axis=1))) if len(X) else 1.0
    arm = 0.22 * reach
    ends = [Y] * len(X) if attachments is None else \
        list(to_display(np.asarray(attachments, float).reshape(-1, 3)))
    for i, (xi, Ri) in enumerate(zip(X, rotation_to_display(np.asarray(R, float).reshape(-1, 3, 3)))):
        c = VEHICLE_COLORS[i % len(VEHICLE_COLORS)]
        ax.plot(*zip(xi, ends[i]), color="#333333", lw=1.2)
        if attachments is not None:  # the corner of the body it holds, and the body
            ax.plot(*zip(Y, ends[i]), color="#777777", lw=2.0)
        for axis in (Ri[:, 0], Ri[:, 1]):  # the two arms of a quadrotor, in its b1-b2 plane
            a, b = xi - arm * axis, xi + arm * axis
            ax.plot(*zip(a, b), color=c, lw=2.2)
        ax.plot(*zip(xi, xi + 0.6 * arm * Ri[:, 2]), color=c, lw=1.0)
        ax.scatter(*xi, color=c, s=18)
    ax.scatter(*Y, color="black", s=40)
    if np.all(np.isfinite(Yd)):
        ax.scatter(*Yd, color="#d62728", marker="x", s=50)
    finite = pts[np.all(np.isfinite(pts), axis=1)]
    centre = finite.mean(axis=0) if len(finite) else np.zeros(3)
    half = max(reach + 2.0 * arm, 0.5)
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("-y [m]")
    ax.set_zlabel("-z [m]")
    ax.set_title(title if title is not None else f"t = {t:.3f} s", fontsize=10)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def simulator_snapshot(sim, size=(480, 480)):
    """snapshot() of a multilift.Simulator's state now."""
    x = sim.state
    try:
        positions = sim.sample()["x"]
    except Exception:  # a state where the law cannot be evaluated: the load alone
        positions = np.zeros((0, 3))
        x = dict(x, R=np.zeros((0, 3, 3)))
    attachments = None
    if "R0" in x and len(positions):  # a rigid-body load: p_i = y + R_0 rho_i (docs/model.md §15)
        rho = np.array([v.get("attachment", [0.0, 0.0, 0.0]) for v in sim.scenario.vehicles], float)
        attachments = np.asarray(x["y"]) + rho @ np.asarray(x["R0"]).T
    return snapshot(x["y"], sim.reference(), positions, x["R"], sim.time, size=size,
                    attachments=attachments)
