"""The replay page of a run: the bundled template with the run's data embedded.

    write_replay(run_dir, template_path, out=None) -> path of DIR/replay.html

The template (built by viewer/build.sh) is one self-contained HTML file holding

    <script id="multilift-data" type="application/json">__MULTILIFT_DATA__</script>

which is replaced by the run's data as JSON (numbers with 7 significant digits, NaN and
infinities as null, every '<' escaped so that no '</script>' can end the block early).
Runs with more than MAX_FRAMES logged rows are decimated evenly for display (first and
last rows always kept); the CSV keeps every row. What must not be lost by that, the time
intervals where a link is in compression, a thrust is negative or the rotors cut the
command, is computed from every logged row and passed as [t_start, t_end] lists.

Links that are cables add, per vehicle, the slack flag and the distance |x_i - p_i| of
each shown frame and the slack intervals of the link (from every row, as
runio.slack_intervals); the key "cables" holds the links' counts and the events of
summary.json "cables" (t, link, kind "slack" or "taut", impulse). The page draws a slack
cable sagging, marks the events on its time line and plots distance / length; runs
without cables have "cables": null and vehicles with null slack, distance and
slack_intervals.

"outcome" is how the flight ended, {result, reason, t} (runio.summary_outcome: also for
runs written before summary.json had it), and "outcome_colors" the colour of each result
as the results index shows it; the page badges the result and marks t on its scrubber and
plots when the flight was lost or crashed.

"payload" is null for a point load (and for runs written before loads could be rigid
bodies: their data is otherwise as before). For a rigid-body load it is

    {"type": "rigid-body",
     "shape": {"box": [a, b, c]} | {"bar": L} | {"triangle": s} | null,
     "R": R_0 of each shown frame, 9 per frame, row by row (body -> inertial), or null
          when the run did not log it,
     "attachments": [rho_1, ..., rho_n]  (each [x, y, z], body frame; [0, 0, 0]: centre)}

in the stored frame, decimated with the other series (its rows count for the drawable
ones). The page draws the shape at y with attitude R_0 (null shape: the body axes and
attachment points only), the body axes and the attachment points, and ends link i, and
a slack cable's sag, at p_i = y + R_0 rho_i instead of y.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from ._whole_file import write_whole
from .runio import OUTCOME_COLORS, VEHICLE_COLORS, read_run, slack_intervals

PLACEHOLDER = "__MULTILIFT_DATA__"
DATA_TAG = '<script id="multilift-data" type="application/json">'
MAX_FRAMES = 5000


# Kinds of interval the page shades, in the order of its key (see event_intervals).
INTERVAL_KINDS = ("compression", "negative_thrust", "saturated")


class _Raw(str):
    """A JSON fragment that is already encoded."""


def frame_indices(n_rows, max_frames=MAX_FRAMES):
    """Evenly spread row indices, at most max_frames, always with the first and last."""
    if n_rows <= max_frames:
        return np.arange(n_rows)
    return np.unique(np.round(np.linspace(0, n_rows - 1, max_frames)).astype(int))


def _numbers(a):
    a = np.asarray(a, dtype=float).ravel()
    text = ",".join("%.7g" % v if math.isfinite(v) else "null" for v in a.tolist())
    return _Raw("[" + text + "]")


def _encode(value):
    if isinstance(value, _Raw):
        return str(value)
    if isinstance(value, dict):
        return "{" + ",".join(json.dumps(str(k)) + ":" + _encode(v)
                              for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_encode(v) for v in value) + "]"
    if isinstance(value, float) and not math.isfinite(value):
        return "null"
    return json.dumps(value)


def flag_intervals(t, flag):
    """[[t_start, t_end], ...] of the runs of consecutive rows where `flag` holds.

    A row stands for the time up to half-way to its neighbours (clipped at the first and
    last row), so a single flagged row still gives an interval one log step wide, and the
    lengths add up to about the time spent flagged: each end is within half a log step
    of where the flag really changed.
    """
    t = np.asarray(t, dtype=float)
    flag = np.asarray(flag, dtype=bool)
    if len(t) == 0 or not flag.any():
        return []
    edges = np.diff(np.concatenate([[0], flag.astype(np.int8), [0]]))
    starts = np.nonzero(edges == 1)[0]
    ends = np.nonzero(edges == -1)[0] - 1  # last flagged row of each run
    mid = 0.5 * (t[1:] + t[:-1])
    out = []
    for a, b in zip(starts, ends):
        lo = t[0] if a == 0 else mid[a - 1]
        hi = t[-1] if b == len(t) - 1 else mid[b]
        out.append([float("%.10g" % lo), float("%.10g" % hi)])
    return out


def _any_vehicle(run, getter, test):
    """Rows where `test` holds for some vehicle; None when no vehicle logged the series."""
    found = None
    for i in range(1, run.n + 1):
        a = getter(i)
        if a is None:
            continue
        a = np.asarray(a, dtype=float)
        with np.errstate(invalid="ignore"):
            hit = np.isfinite(a) & test(a)
        found = hit if found is None else found | hit
    return found


def event_intervals(run):
    """Kind -> [[t_start, t_end], ...] over every logged row (before any decimation):
    'compression' where some tension_i < 0, 'negative_thrust' where some f_i < 0,
    'saturated' where some saturated_i = 1. A kind is left out when the run did not log
    what it needs (no rotors: no 'saturated')."""
    flags = {
        "compression": _any_vehicle(run, run.tension, lambda a: a < 0),
        "negative_thrust": _any_vehicle(run, run.thrust, lambda a: a < 0),
        "saturated": _any_vehicle(run, lambda i: run.channel("saturated", i),
                                  lambda a: a >= 0.5),
    }
    return {kind: flag_intervals(run.t, flags[kind]) for kind in INTERVAL_KINDS
            if flags[kind] is not None}


def replay_data(run, max_frames=MAX_FRAMES):
    """The dict embedded in the page (stored frame; the page flips to z-up)."""
    # A diverged run ends in rows that cannot be drawn: show up to the last drawable one.
    ok = np.all(np.isfinite(run.y), axis=1)
    R0 = run.load_attitude
    if R0 is not None:
        ok &= np.all(np.isfinite(R0.reshape(len(run), -1)), axis=1)
    for i in range(1, run.n + 1):
        for a in (run.x(i), run.R(i)):
            if a is not None:
                ok &= np.all(np.isfinite(a.reshape(len(run), -1)), axis=1)
    drawable = np.nonzero(ok)[0]
    rows = int(drawable[-1]) + 1 if len(drawable) else len(run)
    idx = frame_indices(rows, max_frames)
    sel = lambda a: None if a is None else _numbers(np.asarray(a)[idx])  # noqa: E731
    vehicles = []
    for i in range(1, run.n + 1):
        x = run.x(i)
        R = run.R(i)
        limits = run.thrust_limits(i)
        slack = run.channel("slack", i)
        vehicles.append({
            "x": sel(x),
            "R": sel(R.reshape(-1, 9)) if R is not None else None,
            "link_length": run.link_length(i),
            "tension": sel(run.tension(i)),
            "f": sel(run.thrust(i)),
            # The simplified model's vehicles have no attitude: its psi columns hold 0.
            "psi": sel(run.channel("psi", i)) if run.attitude_modelled else None,
            "e_q": sel(run.e_q(i)),
            "thrust_limits": list(limits) if limits is not None else None,
            "slack": sel(slack),
            "distance": sel(run.channel("distance", i)),
            "slack_intervals": None if slack is None else
            [[float("%.10g" % a), float("%.10g" % b)] for a, b in slack_intervals(run.t, slack)],
        })
    return {
        "format": 1,
        "name": run.name,
        "status": run.status,
        "outcome": run.outcome,
        "outcome_colors": dict(OUTCOME_COLORS),
        "scenario_file": run.summary.get("scenario_file"),
        "multilift_version": run.summary.get("multilift_version"),
        "controller": run.controller_type,
        "n": run.n,
        "frames_logged": len(run),
        "frames_dropped_at_end": len(run) - rows,
        "t": sel(run.t),
        "y": sel(run.y),
        "yd": sel(run.yd),
        "e_y": sel(run.e_y()),
        "vehicles": vehicles,
        "colors": list(VEHICLE_COLORS),
        "final_errors": run.final_errors(),
        "intervals": event_intervals(run),
        "warnings": run.warnings,
        "cables": cable_data(run),
        "payload": payload_data(run, sel),
    }


def payload_data(run, sel):
    """The "payload" entry (see the module doc): None for a point load; `sel` picks the
    shown frames of a series and encodes them."""
    if not run.rigid_body:
        return None
    R0 = run.load_attitude
    return {
        "type": run.payload_type,
        "shape": run.payload_shape,
        "R": sel(R0.reshape(-1, 9)) if R0 is not None else None,
        "attachments": [run.attachment(i).tolist() for i in range(1, run.n + 1)],
    }


def cable_data(run):
    """{"links": [{link, restitution, slack_events, slack_time}], "events": [{t, link,
    kind, impulse}]} for a run with cables (from summary.json "cables"; the links are the
    cable links of the CSV when the summary has none); None for a run without."""
    cables = run.cables
    links = run.cable_links
    if cables is None and not links:
        return None
    facts = (cables or {}).get("links", {})
    numbers = sorted(set(links) | set(facts))
    empty = {"restitution": None, "slack_events": None, "slack_time": None}
    return {
        "links": [{"link": i, **{k: facts.get(i, empty)[k] for k in empty}} for i in numbers],
        "events": [dict(e) for e in (cables or {}).get("events", [])],
    }


def embed(template_text, data):
    """Template text with the data block filled in."""
    payload = _encode(data).replace("<", "\\u003c").replace(">", "\\u003e")
    marker = DATA_TAG + PLACEHOLDER + "</script>"
    if template_text.count(marker) != 1:
        raise ValueError("the replay template has no (or more than one) data block "
                         f"'{marker}'; rebuild it with viewer/build.sh")
    head, tail = template_text.split(marker)
    return head + DATA_TAG + payload + "</script>" + tail


def write_replay(run_dir, template_path, out=None, max_frames=MAX_FRAMES):
    """Write RUN_DIR/replay.html (or `out`) from the bundled template; return its path."""
    run = read_run(run_dir)
    try:
        with open(template_path, "r", encoding="utf-8") as fh:
            template = fh.read()
    except OSError as exc:
        raise FileNotFoundError(
            f"replay template {template_path} not found ({exc.strerror}); build it with "
            "viewer/build.sh build/viewer/replay-template.html") from exc
    html = embed(template, replay_data(run, max_frames))
    out = out or os.path.join(run.path, "replay.html")
    return write_whole(out, lambda fh: fh.write(html))
