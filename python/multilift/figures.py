"""Figures of a run, in the spirit of the paper's Figs. 2-4, as PNG and SVG.

    make_figures(run_dir, out_dir=None, at=None) -> list of written paths

writes into `out_dir` (default RUN_DIR/figures):

    snapshot.{png,svg}       3D view at time `at` (default: the end): vehicles with their
                             attitude (arms, rotors, thrust axis), links, load, desired
                             (dotted) and actual (solid) load path over the last 1.2 s
    load_position.{png,svg}  y_x, y_y, y_z against y_d
    errors.{png,svg}         attitude error psi_i [deg], link direction error |e_qi|,
                             |e_y| (log scale)
    forces.{png,svg}         link tensions and thrusts per vehicle; for vehicles with
                             rotors also the commanded thrust f_ci (dashed) and the limits
                             the rotors allow, 4 thrust_min and 4 thrust_max (dash-dot)
    moments.{png,svg}        |M_i| acting (and the commanded |M_ci| dashed, with rotors),
                             |Omega_i| against the 2000 deg/s warning bound (log scales)
    wind.{png,svg}           the air velocity at the load, only for runs with wind
    cables.{png,svg}         for runs whose links are cables: |x_i - p_i| / l_i per link
                             (1 while taut, below 1 while slack)
    load_attitude.{png,svg}  for a load that is a rigid body: the angle of R_0 from its
                             initial value R_0(0), |Omega_0|, roll / pitch / yaw of R_0,
                             and |e_R0| when the run logged the controller's eR0 columns

When links are cables, the intervals where link i is slack are shaded in vehicle i's
colour (a light band, "link i slack" in the legend) on the tension, link direction error,
load error and cable figures, and the events of summary.json "cables" are thin vertical
lines in that colour: dotted where a link goes slack, solid where it snaps taut. The
snapshot draws a slack cable sagging under gravity (cable_curve). A run without cables
gets exactly the figures it got before cables existed.

A flight that was lost (a termination criterion) or crashed (it reached the ground), per
summary.json "outcome", is marked on every time-series figure by a vertical line at the
outcome's t, labelled e.g. "lost 3.21 s", in the colour the results index gives that
result (runio.OUTCOME_COLORS); the title names the result. Completed and failed runs get
no marker, and their figures are the same as before outcomes existed.

For a rigid-body load the snapshot also draws the load's shape (its outline, at y with
attitude R_0), its body axes and the attachment points, and ends each link at its
attachment point p_i = y + R_0 rho_i; a point load is drawn as before.

The 3D view shows z up: the y and z axes are reversed (a rotation by pi about e1 of the
paper's e3-down frame), so tick labels still read in the stored frame.
"""

from __future__ import annotations

import os

import numpy as np

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402,F401  (registers the 3d projection)

from ._whole_file import remove_stale_temps, write_whole  # noqa: E402
from .runio import (BODY_RATE_WARNING, FIGURE_FILES, MARKED_OUTCOMES,  # noqa: E402
                    OUTCOME_COLORS, VEHICLE_COLORS, read_run)

FIGURE_NAMES = tuple(stem for stem, _ in FIGURE_FILES)
FORMATS = ("png", "svg")
TRAIL_SECONDS = 1.2
DESIRED_COLOR = "#d62728"  # red, dotted (the paper's desired trajectory)
ACTUAL_COLOR = "#1f4fbf"  # blue, solid (the paper's controlled trajectory)
MAX_PLOT_POINTS = 8000
LIMIT_COLOR = "#444444"  # rotor limits shared by every vehicle
WARNING_COLOR = "#d62728"
WIND_COLORS = ("#1f77b4", "#2ca02c", "#9467bd")
# Below this fraction of the largest value a log axis shows rounding noise, not motion.
LOG_FLOOR = 1e-9
SLACK_ALPHA = 0.14  # the band of a slack interval, in the vehicle's colour
EVENT_STYLES = {"slack": ":", "taut": "-"}  # goes slack: dotted; snaps taut: solid
EVENT_LABELS = {"slack": "link goes slack", "taut": "link snaps taut"}
GRAVITY = np.array([0.0, 0.0, 1.0])  # e3, down, in the stored frame

STYLE = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linestyle": "-",
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.hashsalt": "multilift",
    "svg.fonttype": "path",
}


def vehicle_color(i):
    """Colour of vehicle i (1-based); the replay page uses the same palette."""
    return VEHICLE_COLORS[(i - 1) % len(VEHICLE_COLORS)]


def _stride(n_rows):
    return max(1, int(np.ceil(n_rows / MAX_PLOT_POINTS)))


def _save(fig, out_dir, stem):
    paths = []
    for fmt in FORMATS:
        path = os.path.join(out_dir, f"{stem}.{fmt}")
        meta = {"Software": "multilift"} if fmt == "png" else {"Date": None,
                                                                "Creator": "multilift"}
        # Written whole or not at all: a killed report leaves whole figures and no
        # NAME.tmp (_whole_file).
        write_whole(path, lambda fh: fig.savefig(fh, format=fmt, dpi=150, metadata=meta),
                    binary=True)
        paths.append(path)
    return paths


def _note(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
            color="#555555", fontsize=9, style="italic")
    ax.set_yticks([])


def _mark_time(axes, t_mark, t=None, end=None):
    """Time axis over the whole run, a dashed line at the snapshot time (if any) and the
    end of the flight (`end`, from flight_end) when it was lost or crashed."""
    if t is not None and len(t) > 1 and np.isfinite(t[0]) and t[-1] > t[0]:
        pad = 0.01 * (t[-1] - t[0])
        axes[0].set_xlim(t[0] - pad, t[-1] + pad)
    if t_mark is not None:
        for ax in axes:
            ax.axvline(t_mark, color="#888888", lw=0.8, ls="--", zorder=0)
    if end is not None:
        _mark_end(axes, end)


def flight_end(run):
    """(result, t, colour) of a flight that was lost or crashed, for the marker every
    time-series figure carries; None for a completed or failed run (or one without a
    time), whose figures stay exactly as they were before outcomes existed."""
    o = run.outcome
    if o["result"] not in MARKED_OUTCOMES or o["t"] is None:
        return None
    return o["result"], o["t"], OUTCOME_COLORS[o["result"]]


def _mark_end(axes, end):
    """A vertical line at the flight's end on every axes, labelled on the top one; gid
    "flight-end-<result>" names the line in the SVG."""
    result, t_end, color = end
    label = f"{result} {t_end:.2f} s"
    for k, ax in enumerate(axes):
        ax.axvline(t_end, color=color, lw=1.3, ls="-", zorder=4,
                   gid=f"flight-end-{result}-{k}")
    # Along the line, from the top of the top axes, on the side with room (a flight that
    # stopped there ends the axis): upright text beside it would run into the title or
    # the legend wherever t falls; over the curves, a light box keeps it legible.
    ax = axes[0]
    lo, hi = ax.get_xlim()
    right = t_end > lo + 0.5 * (hi - lo)
    ax.annotate(label, xy=(t_end, 1.0), xycoords=("data", "axes fraction"),
                xytext=(-2 if right else 2, -3), textcoords="offset points",
                ha="right" if right else "left", va="top", rotation=90,
                color=color, fontsize=8,
                fontweight="bold", zorder=6, gid=f"flight-end-label-{result}",
                bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none",
                      "alpha": 0.85})


def _vehicle_legend(ax, n, extra=None, **kw):
    if n <= 0:
        return
    ncol = min(n, 6)
    if extra:
        handles, _ = ax.get_legend_handles_labels()
        kw["handles"] = handles + list(extra)
    ax.legend(loc=kw.pop("loc", "best"), ncol=ncol, frameon=False, **kw)


def _positive(a):
    """Values for a log axis: non-positive and non-finite ones become gaps."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isfinite(a) & (a > 0), a, np.nan)


def _log_floor(ax, peak):
    if peak is not None and np.isfinite(peak) and peak > 0:
        bottom, top = ax.get_ylim()
        ax.set_ylim(max(bottom, LOG_FLOOR * peak), top)


def sag_depth(distance, length):
    """Sag s [m] of a parabola with chord `distance` and arc length `length`: the
    midpoint's distance from the chord (0 when taut, up to length/2 when both ends meet).

    The arc of y = 4 s u (1 - u) over a chord d is d/2 sqrt(1 + k^2) + d/(2k) asinh(k),
    k = 4 s / d; it grows with s, so s is found by bisection. The replay page draws its
    slack cables with the same curve (viewer/src/scene.js).
    """
    d, length = float(distance), float(length)
    if not (np.isfinite(d) and np.isfinite(length)) or length <= 0 or d >= length:
        return 0.0
    d = max(d, 0.0)

    def arc(s):
        if s <= 0:
            return d
        if d <= 1e-12 * length:
            return 2.0 * s
        k = 4.0 * s / d
        return 0.5 * d * np.sqrt(1.0 + k * k) + 0.5 * d / k * np.arcsinh(k)

    lo, hi = 0.0, 0.5 * length
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if arc(mid) < length else (lo, mid)
    return 0.5 * (lo + hi)


def cable_curve(a, b, length, points=25, down=GRAVITY):
    """(points, 3) along a cable of `length` from a to b: the straight segment when
    |b - a| >= length (taut), else a parabola sagging towards `down` (e3 in the stored
    frame), in the plane of the chord and the direction of gravity (any plane holding
    the chord when it is vertical)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    u = np.linspace(0.0, 1.0, points)[:, None]
    chord = b - a
    d = float(np.linalg.norm(chord))
    line = a + u * chord
    s = sag_depth(d, length)
    if s <= 0:
        return line
    down = np.asarray(down, dtype=float)
    c = chord / d if d > 0 else down
    n = down - float(down @ c) * c
    if np.linalg.norm(n) < 0.05:  # chord along gravity: hang to one side
        n = np.cross(c, [1.0, 0.0, 0.0] if abs(c[0]) < 0.9 else [0.0, 1.0, 0.0])
    n = n / np.linalg.norm(n)
    return line + 4.0 * s * (u * (1.0 - u)) * n


def rotation_angle(R_ref, R):
    """Angle [rad] of the rotation R_ref^T R, for R (..., 3, 3): atan2 of sin and cos
    (accurate near 0 and pi, where arccos of the trace is not)."""
    M = np.swapaxes(np.asarray(R_ref, dtype=float), -1, -2) @ np.asarray(R, dtype=float)
    axis = np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0],
                     M[..., 1, 0] - M[..., 0, 1]], axis=-1)
    trace = M[..., 0, 0] + M[..., 1, 1] + M[..., 2, 2]
    return np.arctan2(0.5 * np.linalg.norm(axis, axis=-1), 0.5 * (trace - 1.0))


def roll_pitch_yaw(R):
    """(..., 3) roll, pitch, yaw [rad] of R (..., 3, 3): the Z-Y-X angles of
    R = Rz(yaw) Ry(pitch) Rx(roll) about the stored frame's axes (e3 down: a positive yaw
    turns e1 towards e2)."""
    R = np.asarray(R, dtype=float)
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    return np.stack([roll, pitch, yaw], axis=-1)


def _unwrap(a):
    """np.unwrap over the finite values (a spinning load's yaw stays continuous)."""
    a = np.array(a, dtype=float, copy=True)
    ok = np.isfinite(a)
    if ok.any():
        a[ok] = np.unwrap(a[ok])
    return a


def payload_edges(shape):
    """The outline of a rigid-body load's shape in its body frame, centred at the origin,
    as a list of (2, 3) segments: box a x b x c along x, y, z (12 edges); bar of length L
    along x (1); equilateral triangle of side s in the x-y plane, centroid at the origin
    and one vertex on +x (3). [] for None."""
    if not shape:
        return []
    (kind, size), = shape.items()
    if kind == "box":
        h = 0.5 * np.asarray(size, dtype=float)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                            for sz in (-1, 1)], dtype=float) * h
        return [np.array([corners[a], corners[b]]) for a in range(8) for b in range(a + 1, 8)
                if bin(a ^ b).count("1") == 1]
    if kind == "bar":
        return [np.array([[-0.5 * size, 0.0, 0.0], [0.5 * size, 0.0, 0.0]])]
    if kind == "triangle":
        r = size / np.sqrt(3.0)  # circumradius: centroid to vertex
        v = [r * np.array([np.cos(a), np.sin(a), 0.0]) for a in
             (0.0, 2.0 * np.pi / 3.0, 4.0 * np.pi / 3.0)]
        return [np.array([v[j], v[(j + 1) % 3]]) for j in range(3)]
    return []


def _cable_marks(run):
    """What the figures mark for a run with cables (None without): for each cable link
    its slack intervals, and the events of the summary."""
    links = run.cable_links
    if not links:
        return None
    return {"links": links, "intervals": {i: run.slack_intervals(i) for i in links},
            "events": [e for e in run.cable_events() if e["link"] in links]}


def _shade_cables(ax, cables):
    """Slack bands and event lines on a time axis; returns the legend entries."""
    handles = []
    for i in cables["links"]:
        spans = cables["intervals"][i]
        for j, (t0, t1) in enumerate(spans):
            ax.axvspan(t0, t1, color=vehicle_color(i), alpha=SLACK_ALPHA, lw=0, zorder=0,
                       gid=f"slack-band-{i}-{j + 1}")
        if spans:
            handles.append(Patch(facecolor=vehicle_color(i), alpha=2 * SLACK_ALPHA, lw=0,
                                 label=f"link {i} slack"))
    kinds = []
    for j, e in enumerate(cables["events"]):
        ax.axvline(e["t"], color=vehicle_color(e["link"]), lw=0.8,
                   ls=EVENT_STYLES[e["kind"]], zorder=1,
                   gid=f"cable-event-{j + 1}-{e['kind']}-{e['link']}")
        if e["kind"] not in kinds:
            kinds.append(e["kind"])
    for kind in sorted(kinds, key=list(EVENT_STYLES).index):
        handles.append(Line2D([], [], color="#666666", lw=0.8, ls=EVENT_STYLES[kind],
                              label=EVENT_LABELS[kind]))
    return handles


# --------------------------------------------------------------------------------------

def _title(ax, title, what, **kw):
    """`title: what` over the axes, on two lines when it is wider than the figure: a long
    run name with its outcome ("[failed at t = 0.506 s]") ran off the figure's left edge.
    About 9 characters of the title font fit an inch."""
    text = f"{title}: {what}"
    if len(text) > 9 * ax.figure.get_figwidth():
        text = f"{title}:\n{what}"
    ax.set_title(text, **kw)

def _snapshot(run, k, out_dir, title):
    y = run.y
    yd = run.yd
    t = run.t
    window = (t >= t[k] - TRAIL_SECONDS - 1e-12) & (np.arange(len(t)) <= k)
    idx = np.nonzero(window)[0]
    n = run.n

    lengths = [run.link_length(i) for i in range(1, n + 1)] or [1.0]
    arm = 0.22 * float(np.mean(lengths))  # centre to rotor, drawn size
    rotor = 0.42 * arm
    axis_len = 0.9 * arm

    fig = Figure(figsize=(7.0, 6.2))
    ax = fig.add_subplot(1, 1, 1, projection="3d")

    # View box: the formation (load, vehicles, rotors) at the instant, widened to show the
    # paths but never so far that the vehicles shrink to dots (matplotlib's 3D axes do
    # not clip, so what lies outside the box is masked out below).
    core = [y[k]] + [run.x(i)[k] for i in range(1, n + 1) if run.x(i) is not None]
    core = np.asarray([p for p in core if np.all(np.isfinite(p))]).reshape(-1, 3)
    if not len(core):
        core = np.zeros((1, 3))
    lo, hi = core.min(axis=0) - arm - rotor, core.max(axis=0) + arm + rotor
    extra = [y[idx]] + ([yd[idx], yd[k:k + 1]] if yd is not None else [])
    extra = np.concatenate(extra)
    extra = extra[np.all(np.isfinite(extra), axis=1)]
    centre = 0.5 * (lo + hi)
    half_core = max(0.5 * float(np.max(hi - lo)), 0.25)
    if len(extra):
        lo2, hi2 = np.minimum(lo, extra.min(axis=0)), np.maximum(hi, extra.max(axis=0))
        if 0.5 * float(np.max(hi2 - lo2)) <= 2.5 * half_core:
            lo, hi = lo2, hi2
            centre = 0.5 * (lo + hi)
    half = max(0.5 * float(np.max(hi - lo)) * 1.08, 0.25)
    # A diverged run's formation 1e45 m out: centre ± half must still be two numbers.
    half = max(half, 1e-12 * float(np.max(np.abs(centre))))

    def inside(p):
        p = np.array(p, dtype=float, copy=True)
        p[np.any(np.abs(p - centre) > half * 1.0001, axis=1)] = np.nan
        return p

    if len(idx) > 1:
        a = inside(y[idx])
        shown = bool(np.any(np.isfinite(a[:, 0])))
        ax.plot(a[:, 0], a[:, 1], a[:, 2], ls="-", lw=1.6, color=ACTUAL_COLOR,
                label=("load path $y$ (last %.1f s)" % TRAIL_SECONDS) if shown else None)

    if yd is not None and len(idx):
        d = inside(yd[idx])
        shown = bool(np.any(np.isfinite(d[:, 0])))
        ax.plot(d[:, 0], d[:, 1], d[:, 2], ls=":", lw=1.8, color=DESIRED_COLOR,
                label=("desired load path $y_d$ (last %.1f s)" % TRAIL_SECONDS)
                if shown else None)
    circle = np.linspace(0.0, 2.0 * np.pi, 33)
    for i in range(1, n + 1):
        c = vehicle_color(i)
        x = run.x(i)
        if x is None:
            continue
        xi = x[k]
        end = run.attachment_point(i)[k]  # y for a point load
        slack = run.channel("slack", i)
        if slack is not None and slack[k] >= 0.5 and np.all(np.isfinite(xi)):
            # a slack cable hangs between the vehicle and the load
            cable = cable_curve(xi, end, run.link_length(i))
            ax.plot(cable[:, 0], cable[:, 1], cable[:, 2], color="#333333", lw=1.2,
                    gid=f"slack-cable-{i}")
        else:
            ax.plot([xi[0], end[0]], [xi[1], end[1]], [xi[2], end[2]], color="#333333",
                    lw=1.2)
        R = run.R(i)
        Rk = R[k] if R is not None else np.eye(3)
        b1, b2, b3 = Rk[:, 0], Rk[:, 1], Rk[:, 2]
        for d in (b1, b2):
            a0, a1 = xi - arm * d, xi + arm * d
            ax.plot([a0[0], a1[0]], [a0[1], a1[1]], [a0[2], a1[2]], color="#222222",
                    lw=2.0)
        for d in (b1, -b1, b2, -b2):
            hub = xi + arm * d
            ring = (hub[None, :] + rotor * np.cos(circle)[:, None] * b1[None, :]
                    + rotor * np.sin(circle)[:, None] * b2[None, :])
            ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color=c, lw=1.4)
        # thrust direction -b3 (up when level), and a mark on the front arm (b1)
        tip = xi - axis_len * b3
        ax.plot([xi[0], tip[0]], [xi[1], tip[1]], [xi[2], tip[2]], color=c, lw=2.2,
                label=f"vehicle {i}")
        front = xi + arm * b1
        ax.scatter([front[0]], [front[1]], [front[2]], color=c, s=10, depthshade=False)
        label_at = xi - 1.6 * axis_len * b3
        ax.text(label_at[0], label_at[1], label_at[2], str(i), color=c, fontsize=9,
                fontweight="bold", ha="center", va="center")

    if run.rigid_body:
        _rigid_load(ax, run, k, arm)
    ax.scatter([y[k, 0]], [y[k, 1]], [y[k, 2]], color="#111111",
               s=18 if run.rigid_body else 40, depthshade=False, label="load $y$", zorder=5)
    far_note = None
    if yd is not None and np.all(np.isfinite(yd[k])):
        if np.all(np.abs(yd[k] - centre) <= half):
            ax.scatter([yd[k, 0]], [yd[k, 1]], [yd[k, 2]], facecolors="none",
                       edgecolors=DESIRED_COLOR, s=40, depthshade=False,
                       label="$y_d$ now")
        else:
            far_note = "$y_d$ is %.3g m from the load, outside this view" % float(
                np.linalg.norm(yd[k] - y[k]))

    ax.set_xlim(centre[0] - half, centre[0] + half)
    # Reversed y and z: the paper's e3-down frame seen z-up (rotation by pi about e1).
    ax.set_ylim(centre[1] + half, centre[1] - half)
    ax.set_zlim(centre[2] + half, centre[2] - half)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:  # very old matplotlib
        pass
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]  (e3 down)")
    ax.view_init(elev=22, azim=-60)
    _title(ax, title, f"snapshot at t = {t[k]:.2f} s", pad=12)
    ax.legend(loc="upper left", frameon=False, fontsize=7.5, ncol=2)
    if far_note:
        fig.text(0.5, 0.015, far_note, ha="center", va="bottom", color="#555555",
                 fontsize=8, style="italic")
    fig.subplots_adjust(left=0.02, right=0.96, bottom=0.04, top=0.94)
    return _save(fig, out_dir, "snapshot")


BODY_AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")  # b1, b2, b3 of the load


def _rigid_load(ax, run, k, arm):
    """The rigid-body load in the snapshot at row k: its outline at y with attitude R_0,
    its body axes b1, b2, b3 and the attachment points (in the vehicles' colours)."""
    y = run.y[k]
    R0 = run.load_attitude
    Rk = R0[k] if R0 is not None and np.all(np.isfinite(R0[k])) else np.eye(3)
    shape = run.payload_shape
    for j, seg in enumerate(payload_edges(shape)):
        p = y + seg @ Rk.T
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color="#555555", lw=1.6,
                gid=f"load-edge-{j + 1}", label="load shape" if j == 0 else None)
    rhos = [run.attachment(i) for i in range(1, run.n + 1)]
    extent = max([float(np.linalg.norm(r)) for r in rhos] + [0.0])
    if shape:
        extent = max([extent] + [float(np.abs(seg).max()) for seg in payload_edges(shape)])
    length = 0.6 * extent if extent > 0 else arm
    for a in range(3):
        tip = y + length * Rk[:, a]
        ax.plot([y[0], tip[0]], [y[1], tip[1]], [y[2], tip[2]], color=BODY_AXIS_COLORS[a],
                lw=1.4, gid=f"load-axis-{a + 1}")
    for i, rho in enumerate(rhos, start=1):
        p = y + Rk @ rho
        ax.scatter([p[0]], [p[1]], [p[2]], color=vehicle_color(i), edgecolors="#111111",
                   s=22, depthshade=False, zorder=6)


def _load_position(run, out_dir, title, t_mark, end=None):
    t, y, yd = run.t, run.y, run.yd
    s = slice(None, None, _stride(len(t)))
    fig = Figure(figsize=(7.0, 6.0))
    axes = fig.subplots(3, 1, sharex=True)
    for a, ax in enumerate(axes):
        comp = "xyz"[a]
        ax.plot(t[s], y[s, a], color=ACTUAL_COLOR, lw=1.4, label=f"$y_{comp}$")
        if yd is not None:
            ax.plot(t[s], yd[s, a], color=DESIRED_COLOR, lw=1.4, ls=":",
                    label=f"desired $y_{{d,{comp}}}$")
        ax.set_ylabel(f"$y_{comp}$ [m]")
        ax.legend(loc="best", frameon=False)
    axes[2].set_xlabel("t [s]")
    _title(axes[0], title, "load position (e3 points down)")
    _mark_time(axes, t_mark, t, end)
    fig.align_ylabels(axes)
    fig.tight_layout()
    return _save(fig, out_dir, "load_position")


def _errors(run, out_dir, title, t_mark, cables=None, end=None):
    t, n = run.t, run.n
    s = slice(None, None, _stride(len(t)))
    open_loop = run.controller_type in (None, "open-loop")
    why = "no controller errors in this run (open loop)" if open_loop else \
        "no {} logged in this run"
    fig = Figure(figsize=(7.0, 7.0))
    axes = fig.subplots(3, 1, sharex=True)

    ax = axes[0]
    if run.has_psi:
        for i in range(1, n + 1):
            ax.plot(t[s], run.psi(i)[s], color=vehicle_color(i), lw=1.3, label=f"$\\Psi_{i}$")
        ax.set_ylim(bottom=0)
        _vehicle_legend(ax, n, loc="upper right")
    elif not run.attitude_modelled:
        _note(ax, "no attitude in the simplified model: the thrust acts as commanded")
    else:
        _note(ax, why.format("attitude errors (psi)"))
    ax.set_ylabel("attitude error $\\Psi_i$ [deg]")
    _title(ax, title, "tracking errors")

    ax = axes[1]
    if run.has_e_q:
        for i in range(1, n + 1):
            ax.plot(t[s], run.e_q(i)[s], color=vehicle_color(i), lw=1.3,
                    label=f"$e_{{q_{i}}}$")
        ax.set_ylim(bottom=0)
        extra = _shade_cables(ax, cables) if cables else None
        _vehicle_legend(ax, n, extra=extra, loc="upper right")
    else:
        _note(ax, why.format("link direction errors (e_q)"))
    ax.set_ylabel("link direction $\\|e_{q_i}\\|$ [-]")

    ax = axes[2]
    ey = run.e_y()
    if ey is None:
        _note(ax, "no desired trajectory in this run")
    else:
        pos = np.where(np.isfinite(ey) & (ey > 0), ey, np.nan)
        if np.any(np.isfinite(pos)):
            ax.semilogy(t[s], pos[s], color="#333333", lw=1.3, label="$\\|e_y\\|$")
            extra = _shade_cables(ax, cables) if cables else None
            if extra:
                handles = ax.get_legend_handles_labels()[0] + extra
                ax.legend(handles=handles, loc="upper right", frameon=False,
                          ncol=min(len(handles), 4))
            else:
                ax.legend(loc="upper right", frameon=False)
        else:
            _note(ax, "$\\|e_y\\| = 0$ throughout")
    ax.set_ylabel("load error $\\|e_y\\|$ [m]")
    ax.set_xlabel("t [s]")
    _mark_time(axes, t_mark, t, end)
    fig.align_ylabels(axes)
    fig.tight_layout()
    return _save(fig, out_dir, "errors")


def limit_groups(run):
    """The rotor limits on f_i as [(key, vehicles, (f_min, f_max))]: vehicles with equal
    limits share one pair of lines, keyed "all" when that is every vehicle (else by the
    vehicles' numbers, "1-3"); [] for a run without rotors."""
    by_value = {}
    for i in range(1, run.n + 1):
        limits = run.thrust_limits(i)
        if limits is not None:
            by_value.setdefault(limits, []).append(i)
    return [("all" if len(members) == run.n else "-".join(str(i) for i in members),
             members, limits) for limits, members in by_value.items()]


def _thrust_extras(ax, run, t, s):
    """Commanded thrusts (dashed) and rotor limits (dash-dot) of the vehicles with rotors;
    returns the legend entries for them (none for a run without rotors)."""
    n = run.n
    extra = []
    commanded = False
    for i in range(1, n + 1):
        fc = run.channel("f_c", i)
        if fc is None:
            continue
        ax.plot(t[s], fc[s], color=vehicle_color(i), lw=0.9, ls="--",
                gid=f"thrust-command-{i}")
        commanded = True
    if commanded:
        extra.append(Line2D([], [], color="#666666", lw=0.9, ls="--",
                            label="commanded $f_{c,i}$"))
    groups = limit_groups(run)
    for key, members, (lo, hi) in groups:
        color = vehicle_color(members[0]) if len(members) == 1 else LIMIT_COLOR
        whose = "" if key == "all" else " (vehicle%s %s)" % (
            "s" if len(members) > 1 else "", ", ".join(str(i) for i in members))
        for side, value in (("min", lo), ("max", hi)):
            if value is None:
                continue
            ax.axhline(value, color=color, lw=1.0, ls="-.", zorder=1,
                       gid=f"rotor-limit-{key}-{side}")
            ax.text(0.995, value, f"rotor {side} {value:.3g} N{whose}",
                    transform=ax.get_yaxis_transform(), ha="right", va="bottom",
                    color=color, fontsize=7)
        extra.append(Line2D([], [], color=color, lw=1.0, ls="-.",
                            label="rotor limits" + (" (every vehicle)" if key == "all"
                                                    else whose)))
    return extra


def _forces(run, out_dir, title, t_mark, cables=None, end=None):
    t, n = run.t, run.n
    s = slice(None, None, _stride(len(t)))
    fig = Figure(figsize=(7.0, 5.4))
    axes = fig.subplots(2, 1, sharex=True)
    for ax, getter, label, what in (
            (axes[0], run.tension, "link tension $t_i$ [N]", "tension"),
            (axes[1], run.thrust, "thrust $f_i$ [N]", "thrust")):
        drawn = 0
        for i in range(1, n + 1):
            v = getter(i)
            if v is None:
                continue
            ax.plot(t[s], v[s], color=vehicle_color(i), lw=1.3, label=f"vehicle {i}")
            drawn += 1
        if drawn:
            ax.axhline(0.0, color="#999999", lw=0.7, zorder=0)
            if what == "thrust":
                extra = _thrust_extras(ax, run, t, s)
            else:
                extra = _shade_cables(ax, cables) if cables else None
            _vehicle_legend(ax, n, extra=extra, loc="best")
        else:
            _note(ax, f"no {what} logged in this run")
        ax.set_ylabel(label)
    _title(axes[0], title, "link tensions (positive pulls) and thrusts")
    axes[1].set_xlabel("t [s]")
    _mark_time(axes, t_mark, t, end)
    fig.align_ylabels(axes)
    fig.tight_layout()
    return _save(fig, out_dir, "forces")


def _norms(a):
    return None if a is None else np.linalg.norm(np.asarray(a, dtype=float), axis=1)


def _moments(run, out_dir, title, t_mark, end=None):
    t, n = run.t, run.n
    s = slice(None, None, _stride(len(t)))
    fig = Figure(figsize=(7.0, 5.4))
    axes = fig.subplots(2, 1, sharex=True)

    ax = axes[0]
    peaks = []
    commanded = False
    for i in range(1, n + 1):
        m = _norms(run.moment(i))
        if m is not None:
            pos = _positive(m)
            if np.any(np.isfinite(pos)):
                ax.semilogy(t[s], pos[s], color=vehicle_color(i), lw=1.3,
                            label=f"vehicle {i}")
                peaks.append(np.nanmax(pos))
        mc = _norms(run.channel("M_c", i))
        if mc is not None:
            pos = _positive(mc)
            if np.any(np.isfinite(pos)):
                ax.semilogy(t[s], pos[s], color=vehicle_color(i), lw=0.9, ls="--",
                            gid=f"moment-command-{i}")
                peaks.append(np.nanmax(pos))
                commanded = True
    if peaks:
        extra = [Line2D([], [], color="#666666", lw=0.9, ls="--",
                        label="commanded $\\|M_{c,i}\\|$")] if commanded else None
        _vehicle_legend(ax, n, extra=extra, loc="upper right")
        _log_floor(ax, max(peaks))
    elif any(run.moment(i) is not None for i in range(1, n + 1)):
        _note(ax, "$\\|M_i\\| = 0$ throughout")
    else:
        _note(ax, "no moments logged in this run")
    ax.set_ylabel("moment $\\|M_i\\|$ [N m]")
    _title(ax, title, "moments and body rates (log scales)")

    ax = axes[1]
    peaks = []
    for i in range(1, n + 1):
        w = _norms(run.body_rate(i))
        if w is None:
            continue
        pos = _positive(w)
        if np.any(np.isfinite(pos)):
            ax.semilogy(t[s], pos[s], color=vehicle_color(i), lw=1.3, label=f"vehicle {i}")
            peaks.append(np.nanmax(pos))
    if peaks:
        ax.axhline(BODY_RATE_WARNING, color=WARNING_COLOR, lw=1.0, ls=":", zorder=1,
                   gid="body-rate-bound")
        extra = [Line2D([], [], color=WARNING_COLOR, lw=1.0, ls=":",
                        label="warning bound 2000 °/s = %.1f rad/s" % BODY_RATE_WARNING)]
        _vehicle_legend(ax, n, extra=extra, loc="best")
        _log_floor(ax, max(peaks + [BODY_RATE_WARNING]))
        # Room above the bound, so that it does not read as the frame of the axes.
        bottom, top = ax.get_ylim()
        ax.set_ylim(bottom, max(top, 3.0 * max(peaks + [BODY_RATE_WARNING])))
    elif any(run.body_rate(i) is not None for i in range(1, n + 1)):
        _note(ax, "$\\|\\Omega_i\\| = 0$ throughout")
    else:
        _note(ax, "no body rates logged in this run")
    ax.set_ylabel("body rate $\\|\\Omega_i\\|$ [rad/s]")
    ax.set_xlabel("t [s]")
    _mark_time(axes, t_mark, t, end)
    fig.align_ylabels(axes)
    fig.tight_layout()
    return _save(fig, out_dir, "moments")


def _wind(run, out_dir, title, t_mark, end=None):
    t, wind = run.t, run.channel("wind")
    s = slice(None, None, _stride(len(t)))
    fig = Figure(figsize=(7.0, 3.6))
    ax = fig.subplots(1, 1)
    for a, comp in enumerate("xyz"):
        ax.plot(t[s], wind[s, a], color=WIND_COLORS[a], lw=1.3, label=f"wind$_{comp}$")
    ax.axhline(0.0, color="#999999", lw=0.7, zorder=0)
    ax.legend(loc="best", ncol=3, frameon=False)
    ax.set_ylabel("air velocity at the load [m/s]")
    ax.set_xlabel("t [s]")
    _title(ax, title, "wind at the load (e3 points down)")
    _mark_time([ax], t_mark, t, end)
    fig.tight_layout()
    return _save(fig, out_dir, "wind")


def _cables(run, out_dir, title, t_mark, cables, end=None):
    t = run.t
    s = slice(None, None, _stride(len(t)))
    fig = Figure(figsize=(8.6, 3.8))
    ax = fig.subplots(1, 1)
    summary = (run.cables or {}).get("links", {})
    lows = [1.0]
    for i in cables["links"]:
        ratio = np.asarray(run.channel("distance", i), dtype=float) / run.link_length(i)
        facts = summary.get(i, {})
        label = f"link {i}"
        counted = []
        if facts.get("slack_events") is not None:
            counted.append(f"{facts['slack_events']}× slack")
        if facts.get("slack_time") is not None:
            counted.append(f"{facts['slack_time']:.3g} s")
        if facts.get("restitution") is not None:
            counted.append(f"e = {facts['restitution']:.2g}")
        if counted:
            label += " (" + ", ".join(counted) + ")"
        ax.plot(t[s], ratio[s], color=vehicle_color(i), lw=1.3, label=label,
                gid=f"cable-distance-{i}")
        finite = ratio[np.isfinite(ratio)]
        if finite.size:
            lows.append(float(finite.min()))
    ax.axhline(1.0, color="#999999", lw=0.7, zorder=0, gid="cable-taut-length")
    handles = ax.get_legend_handles_labels()[0] + _shade_cables(ax, cables)
    # beside the axes: the curves dip anywhere below 1
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False,
              borderaxespad=0.0)
    low = min(lows)
    ax.set_ylim(max(0.0, low - 0.05 * (1.0 - low) - 0.02), 1.04)
    ax.set_ylabel("$\\|x_i - p_i\\| \\,/\\, l_i$ [-]")
    ax.set_xlabel("t [s]")
    _title(ax, title, "cables, distance over length (1: taut, below: slack)")
    _mark_time([ax], t_mark, t, end)
    fig.tight_layout()
    return _save(fig, out_dir, "cables")


def _load_attitude(run, out_dir, title, t_mark, end=None):
    t = run.t
    s = slice(None, None, _stride(len(t)))
    R0 = run.load_attitude
    rate = run.load_rate
    error = run.load_attitude_error
    panels = 3 + (error is not None)
    fig = Figure(figsize=(7.0, 2.0 + 1.9 * panels))
    axes = fig.subplots(panels, 1, sharex=True)

    ax = axes[0]
    finite = np.nonzero(np.all(np.isfinite(R0.reshape(len(t), -1)), axis=1))[0]
    ref = R0[finite[0]] if len(finite) else np.eye(3)
    angle = np.degrees(rotation_angle(ref, R0))
    ax.plot(t[s], angle[s], color=ACTUAL_COLOR, lw=1.3, gid="load-rotation-angle",
            label="angle of $R_0(0)^T R_0(t)$")
    ax.set_ylim(bottom=0)
    ax.legend(loc="best", frameon=False)
    ax.set_ylabel("rotation from $R_0(0)$ [deg]")
    _title(ax, title, "load attitude (rigid body)")

    ax = axes[1]
    if rate is None:
        _note(ax, "no body rate $\\Omega_0$ logged in this run")
    else:
        ax.plot(t[s], _norms(rate)[s], color="#333333", lw=1.3, gid="load-body-rate",
                label="$\\|\\Omega_0\\|$")
        ax.set_ylim(bottom=0)
        ax.legend(loc="best", frameon=False)
    ax.set_ylabel("body rate $\\|\\Omega_0\\|$ [rad/s]")

    ax = axes[2]
    rpy = roll_pitch_yaw(R0)
    # Roll and yaw unwrapped: a load spinning about e3 shows a straight line, not a saw.
    rpy = np.degrees(np.column_stack([_unwrap(rpy[:, 0]), rpy[:, 1], _unwrap(rpy[:, 2])]))
    for a, name in enumerate(("roll", "pitch", "yaw")):
        ax.plot(t[s], rpy[s, a], color=BODY_AXIS_COLORS[a], lw=1.3, label=name,
                gid=f"load-{name}")
    ax.axhline(0.0, color="#999999", lw=0.7, zorder=0)
    ax.legend(loc="best", ncol=3, frameon=False)
    ax.set_ylabel("Z-Y-X angles of $R_0$ [deg]")

    if error is not None:
        ax = axes[3]
        pos = _positive(_norms(error))
        if np.any(np.isfinite(pos)):
            ax.semilogy(t[s], pos[s], color="#333333", lw=1.3, gid="load-attitude-error",
                        label="$\\|e_{R_0}\\|$")
            ax.legend(loc="best", frameon=False)
            _log_floor(ax, np.nanmax(pos))
        else:
            _note(ax, "$\\|e_{R_0}\\| = 0$ throughout")
        ax.set_ylabel("attitude error $\\|e_{R_0}\\|$")
    axes[-1].set_xlabel("t [s]")
    _mark_time(axes, t_mark, t, end)
    fig.align_ylabels(axes)
    fig.tight_layout()
    return _save(fig, out_dir, "load_attitude")


def make_figures(run_dir, out_dir=None, at=None):
    """Write every figure of the run in `run_dir` as PNG and SVG; return the paths.

    `at` is the time of the 3D snapshot in seconds (default: the last logged row).
    """
    run = read_run(run_dir)
    out_dir = out_dir or os.path.join(run.path, "figures")
    os.makedirs(out_dir, exist_ok=True)
    remove_stale_temps(out_dir)
    k = run.index_at(at)
    t_mark = float(run.t[k]) if k != len(run.t) - 1 else None
    title = run.name
    end = flight_end(run)
    if end is not None:
        title = f"{title} [{end[0]}]"
    elif run.status not in ("ok", "unknown"):
        # A failed run's status is its error message, for which no title has room (it
        # is in summary.json and on the replay page): the title says when.
        t_final = run.summary.get("t_final")
        when = f" at t = {t_final:.4g} s" if isinstance(t_final, (int, float)) else ""
        word = "interrupted" if run.status.startswith("interrupted") else "failed"
        title = f"{title} [{word}{when}]"
    cables = _cable_marks(run)
    paths = []
    with matplotlib.rc_context(STYLE):
        paths += _snapshot(run, k, out_dir, title)
        paths += _load_position(run, out_dir, title, t_mark, end)
        paths += _errors(run, out_dir, title, t_mark, cables, end)
        paths += _forces(run, out_dir, title, t_mark, cables, end)
        paths += _moments(run, out_dir, title, t_mark, end)
        if run.channel("wind") is not None:
            paths += _wind(run, out_dir, title, t_mark, end)
        if cables is not None:
            paths += _cables(run, out_dir, title, t_mark, cables, end)
        if run.load_attitude is not None:
            paths += _load_attitude(run, out_dir, title, t_mark, end)
    return paths
