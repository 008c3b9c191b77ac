"""Read a run folder written by `multilift run SCENARIO.yaml -o DIR`.

A run folder holds `trajectory.csv` (one header row, one row per logged time) and
`summary.json` (resolved scenario, final state, status, timing). Vehicles are numbered
from 1, as in the CSV column names (`q1_x`, `R1_11`, `tension1`, ...).

The stored data uses the paper's frame: e3 points down, along gravity. For display,
`to_display` rotates by pi about e1, (x, y, z) -> (x, -y, -z): z up, still right-handed.

The arrays are found through the log schema that summary.json records under "log"
(each channel with its columns); run folders without it (older versions, or a CSV
alone) are read by column name. Columns written by controllers (`e_y`, `e_q1`, `psi1`,
`qd1_x`, ...) are optional; every accessor returns None (or a value computed from other
columns) when they are missing, so open-loop runs read just as well.

Links that are cables, which go slack, add per vehicle i after every other column
`slack<i>` (1 while slack), `distance<i>` (|x_i - y|, l_i while taut) and `xdot<i>_x..z`
(the vehicle's velocity), and summary.json a key "cables" with per link counts and the
list of events (when a link goes slack, when it snaps taut and with what impulse).
`slack_intervals` turns a slack column into time intervals; `Run.cable_links`,
`Run.slack`, `Run.distance` and `Run.cable_events` read them.
"""

from __future__ import annotations

import json
import math
import os
import re

import numpy as np

TRAJECTORY = "trajectory.csv"
SUMMARY = "summary.json"
# Figures written by figures.make_figures into DIR/figures/, each as PNG and SVG.
FIGURE_FILES = (
    ("snapshot", "3D snapshot"),
    ("load_position", "load position"),
    ("errors", "tracking errors"),
    ("forces", "tensions and thrusts"),
    ("moments", "moments and body rates"),
)
# Figures written only when the run logged what they show.
OPTIONAL_FIGURE_FILES = (
    ("wind", "wind at the load"),
    ("cables", "cables: distance / length"),
)
# The kinds of cable event in summary.json "cables" "events": a link goes slack, or snaps
# taut again (with the impulse of the snap, N s).
CABLE_EVENT_KINDS = ("slack", "taut")
# Every rotor layout of the mixer ('x', '+') has four rotors; a run that logs the rotor
# thrusts says how many through the channel's shape.
ROTORS_PER_VEHICLE = 4
# The body rate a flight controller's gyroscope measures (2000 deg/s); the simulator warns
# above it.
BODY_RATE_WARNING = 2000.0 * math.pi / 180.0

# Colour of vehicle i is VEHICLE_COLORS[(i - 1) % 10], in the figures, Env.render() and
# the replay page.
VEHICLE_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
                  "#17becf", "#bcbd22", "#7f7f7f", "#d62728")

# Rotation by pi about e1: the paper's e3-down frame to a z-up display frame.
DISPLAY = np.diag([1.0, -1.0, -1.0])


class RunError(Exception):
    """A run folder that cannot be read; the message says why."""


def to_display(p):
    """Points (..., 3) in the paper's frame -> z-up display frame (x, -y, -z)."""
    p = np.asarray(p, dtype=float)
    return p * np.array([1.0, -1.0, -1.0])


def rotation_to_display(R):
    """Rotation matrices (..., 3, 3) body -> inertial, expressed with both frames flipped.

    With P = diag(1, -1, -1), P R P maps display-body points P p to display points P R p,
    so a model drawn z-up in its own frame is oriented correctly.
    """
    R = np.asarray(R, dtype=float)
    return DISPLAY @ R @ DISPLAY


def read_csv(path):
    """trajectory.csv -> (list of column names, dict name -> 1-D float array)."""
    try:
        with open(path, "r", encoding="utf-8") as fh:
            header = fh.readline()
            if not header.strip():
                raise RunError(f"{path}: empty file (no header row)")
            names = [h.strip() for h in header.strip().split(",")]
            data = np.loadtxt(fh, delimiter=",", ndmin=2, dtype=float)
    except OSError as exc:
        raise RunError(f"cannot read {path}: {exc.strerror or exc}") from exc
    except ValueError as exc:
        raise RunError(f"{path}: not a numeric CSV table ({exc})") from exc
    if data.size == 0:
        data = np.zeros((0, len(names)))
    if data.shape[1] != len(names):
        raise RunError(
            f"{path}: header has {len(names)} columns but rows have {data.shape[1]}")
    return names, {name: data[:, k] for k, name in enumerate(names)}


def read_summary(path):
    """summary.json -> dict ({} when the file is missing)."""
    if not os.path.exists(path):
        return {}
    try:
        with open(path, "r", encoding="utf-8") as fh:
            value = json.load(fh)
    except (OSError, ValueError) as exc:
        raise RunError(f"cannot read {path}: {exc}") from exc
    return value if isinstance(value, dict) else {}


def summary_warnings(summary):
    """The 'warnings' list of a summary dict as strings; None when it has none (older run
    folders)."""
    w = summary.get("warnings") if isinstance(summary, dict) else None
    if not isinstance(w, list):
        return None
    return [str(x) for x in w]


def slack_intervals(t, slack):
    """[(t0, t1), ...] of the runs of consecutive rows where `slack` is set (>= 0.5).

    As for the other intervals of a run (replay.flag_intervals), a row stands for the
    time up to half-way to its neighbours: an interval starts half-way between the last
    taut row and the first slack one and ends half-way between the last slack row and
    the next taut one, so each end is within half a log step of the change. A run that
    starts slack starts its first interval at t[0]; one that ends slack ends its last
    interval at t[-1]. Rows whose value is not finite count as taut. [] when never slack.
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(slack, dtype=float)
    if t.shape != s.shape:
        raise ValueError(f"slack_intervals: t has {t.shape} rows, slack {s.shape}")
    with np.errstate(invalid="ignore"):
        flag = np.isfinite(s) & (s >= 0.5)
    if len(t) == 0 or not flag.any():
        return []
    edges = np.diff(np.concatenate([[0], flag.astype(np.int8), [0]]))
    starts = np.nonzero(edges == 1)[0]
    ends = np.nonzero(edges == -1)[0] - 1  # last slack row of each run
    out = []
    for a, b in zip(starts, ends):
        t0 = float(t[0]) if a == 0 else 0.5 * float(t[a - 1] + t[a])
        t1 = float(t[-1]) if b == len(t) - 1 else 0.5 * float(t[b] + t[b + 1])
        out.append((t0, t1))
    return out


def cable_summary(summary):
    """summary.json "cables" as {"links": {link: dict}, "events": [dict, ...]}, the events
    sorted by time, each with t (s), link (1-based), kind ("slack" or "taut") and impulse
    (N s, None for slack events); malformed entries are skipped. None when the summary
    has no such key (a run without cables, or written before they existed)."""
    cables = summary.get("cables") if isinstance(summary, dict) else None
    if not isinstance(cables, dict):
        return None

    def number(v):
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) \
            and math.isfinite(v) else None

    links = {}
    for entry in cables.get("links") or []:
        if isinstance(entry, dict) and isinstance(entry.get("link"), int) \
                and not isinstance(entry.get("link"), bool):
            links[entry["link"]] = {
                "link": entry["link"],
                "restitution": number(entry.get("restitution")),
                "slack_events": entry.get("slack_events") if isinstance(
                    entry.get("slack_events"), int) else None,
                "slack_time": number(entry.get("slack_time")),
            }
    events = []
    for entry in cables.get("events") or []:
        if not isinstance(entry, dict):
            continue
        t, link, kind = number(entry.get("t")), entry.get("link"), entry.get("kind")
        if t is None or not isinstance(link, int) or isinstance(link, bool) \
                or kind not in CABLE_EVENT_KINDS:
            continue
        events.append({"t": t, "link": link, "kind": kind,
                       "impulse": number(entry.get("impulse")) if kind == "taut" else None})
    events.sort(key=lambda e: (e["t"], e["link"]))
    return {"links": links, "events": events}


def slack_event_count(summary):
    """How many times a link went slack (summary.json "cables"): the sum of the links'
    slack_events, else the number of "slack" events; None for a run without cables."""
    cables = cable_summary(summary)
    if cables is None:
        return None
    counts = [e["slack_events"] for e in cables["links"].values()]
    if counts and all(c is not None for c in counts):
        return int(sum(counts))
    return sum(1 for e in cables["events"] if e["kind"] == "slack")


def vehicle_count(names):
    """Number of vehicles, from the columns q<i>_x (i = 1..n)."""
    found = [int(m.group(1)) for m in (re.match(r"^q(\d+)_x$", c) for c in names) if m]
    return max(found) if found else 0


class Run:
    """A run folder: `columns` (name -> array), `summary` (dict), `n` vehicles, `t`."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        csv_path = os.path.join(self.path, TRAJECTORY)
        if not os.path.isdir(self.path):
            raise RunError(f"{path}: not a directory")
        if not os.path.exists(csv_path):
            raise RunError(f"{path}: no {TRAJECTORY} (is this a multilift run folder?)")
        self.names, self.columns = read_csv(csv_path)
        self.summary = read_summary(os.path.join(self.path, SUMMARY))
        for required in ("t", "y_x", "y_y", "y_z"):
            if required not in self.columns:
                raise RunError(f"{csv_path}: missing column '{required}'")
        if len(self.columns["t"]) == 0:
            raise RunError(f"{csv_path}: no data rows")
        log = self.summary.get("log")
        self._channels = {}
        if isinstance(log, dict) and isinstance(log.get("channels"), list):
            self._channels = {c["name"]: c for c in log["channels"]
                              if isinstance(c, dict) and isinstance(c.get("name"), str)}
        vehicles = log.get("vehicles") if isinstance(log, dict) else None
        self.n = vehicles if isinstance(vehicles, int) else vehicle_count(self.names)
        self.t = self.columns["t"]

    # -- the log schema -----------------------------------------------------------------
    def channel(self, name, i=None):
        """Channel `name` of the log schema as an array, (N,) + its shape; for a channel
        per vehicle, that of vehicle i (from 1). None if the run did not log it or the
        folder has no schema."""
        c = self._channels.get(name)
        if c is None:
            return None
        shape = tuple(c.get("shape") or ())
        size = int(np.prod(shape)) if shape else 1
        cols = list(c.get("columns") or [])
        if c.get("per_vehicle"):
            logged = c.get("logged_vehicles") or list(range(1, self.n + 1))
            if i not in logged:
                return None
            j = logged.index(i)
            cols = cols[j * size:(j + 1) * size]
        if len(cols) != size or any(col not in self.columns for col in cols):
            return None
        if size == 1:
            return self.columns[cols[0]]
        return np.column_stack([self.columns[col] for col in cols]).reshape((-1,) + shape)

    def _either(self, name, i, by_columns):
        a = self.channel(name, i)
        return by_columns() if a is None and not self._channels else a

    # -- metadata ---------------------------------------------------------------------
    @property
    def scenario(self):
        s = self.summary.get("scenario")
        return s if isinstance(s, dict) else {}

    @property
    def name(self):
        name = self.scenario.get("name")
        if isinstance(name, str) and name:
            return name
        scenario_file = self.summary.get("scenario_file")
        if isinstance(scenario_file, str) and scenario_file:
            return os.path.splitext(os.path.basename(scenario_file))[0]
        return os.path.basename(self.path.rstrip(os.sep)) or "run"

    @property
    def status(self):
        s = self.summary.get("status")
        return s if isinstance(s, str) else "unknown"

    @property
    def warnings(self):
        """summary.json 'warnings' (physically impossible things the run did) as a list of
        strings; None for run folders written before the simulator checked them."""
        return summary_warnings(self.summary)

    @property
    def controller_type(self):
        c = self.scenario.get("controller")
        if isinstance(c, dict) and isinstance(c.get("type"), str):
            return c["type"]
        return None

    def __len__(self):
        return len(self.t)

    # -- columns ------------------------------------------------------------------------
    def has(self, name):
        return name in self.columns

    def get(self, name, default=None):
        return self.columns.get(name, default)

    def vec(self, prefix):
        """(N, 3) from prefix_x, prefix_y, prefix_z, or None when absent."""
        keys = [f"{prefix}_{a}" for a in "xyz"]
        if not all(k in self.columns for k in keys):
            return None
        return np.column_stack([self.columns[k] for k in keys])

    @property
    def y(self):
        return self._either("y", None, lambda: self.vec("y"))

    @property
    def yd(self):
        return self._either("y_d", None, lambda: self.vec("yd"))

    def link_length(self, i):
        """l_i from the resolved scenario, else from |x_i - y|, else 1."""
        vehicles = self.scenario.get("vehicles")
        if isinstance(vehicles, list) and len(vehicles) >= i:
            v = vehicles[i - 1]
            if isinstance(v, dict):
                length = v.get("link_length")
                if isinstance(length, (int, float)) and length > 0:
                    return float(length)
        x = self.vec(f"x{i}")
        if x is not None:
            d = np.linalg.norm(x - self.y, axis=1)
            d = d[np.isfinite(d)]
            if d.size:
                return float(np.median(d))
        return 1.0

    def q(self, i):
        return self._either("q", i, lambda: self.vec(f"q{i}"))

    def qd(self, i):
        return self._either("q_d", i, lambda: self.vec(f"qd{i}"))

    def R(self, i):
        """(N, 3, 3) body-to-inertial rotations, or None."""
        def by_columns():
            keys = [f"R{i}_{r}{c}" for r in (1, 2, 3) for c in (1, 2, 3)]
            if not all(k in self.columns for k in keys):
                return None
            return np.column_stack([self.columns[k] for k in keys]).reshape(-1, 3, 3)
        return self._either("R", i, by_columns)

    def x(self, i):
        """(N, 3) vehicle position: column x<i>, else y - l_i q_i."""
        x = self._either("x", i, lambda: self.vec(f"x{i}"))
        if x is not None:
            return x
        q = self.q(i)
        if q is None:
            return None
        return self.y - self.link_length(i) * q

    def thrust(self, i):
        return self._either("f", i, lambda: self.get(f"f{i}"))

    def tension(self, i):
        return self._either("tension", i, lambda: self.get(f"tension{i}"))

    def thrust_command(self, i):
        """(N,) thrust f_ci the controller commanded; None without rotors."""
        return self._either("f_c", i, lambda: self.get(f"fc{i}"))

    def moment(self, i):
        """(N, 3) moment M_i acting, body frame, or None."""
        return self._either("M", i, lambda: self.vec(f"M{i}"))

    def moment_command(self, i):
        """(N, 3) moment M_ci the controller commanded; None without rotors."""
        return self._either("M_c", i, lambda: self.vec(f"Mc{i}"))

    def body_rate(self, i):
        """(N, 3) body angular velocity Omega_i [rad/s], or None."""
        return self._either("Omega", i, lambda: self.vec(f"W{i}"))

    def rotor_thrusts(self, i):
        """(N, k) thrust of each rotor of vehicle i, or None when it has no rotors."""
        def by_columns():
            keys = []
            while f"rotor{i}_{len(keys) + 1}" in self.columns:
                keys.append(f"rotor{i}_{len(keys) + 1}")
            return np.column_stack([self.columns[k] for k in keys]) if keys else None
        return self._either("rotor_thrust", i, by_columns)

    def saturated(self, i):
        """(N,) 1 where the mixer had to cut vehicle i's command, else 0; None without
        rotors."""
        return self._either("saturated", i, lambda: self.get(f"saturated{i}"))

    # -- cables that go slack ------------------------------------------------------------
    def slack(self, i):
        """(N,) 1 while link i is slack, 0 while taut; None when link i is not a cable
        (or the run predates cables)."""
        a = self.channel("slack", i)
        return a if a is not None else self.get(f"slack{i}")

    @property
    def cable_links(self):
        """The links (1-based) that are cables: those with a slack column."""
        return [i for i in range(1, self.n + 1) if self.slack(i) is not None]

    @property
    def has_cables(self):
        return bool(self.cable_links)

    def distance(self, i):
        """(N,) |x_i - y| [m] of a cable (l_i while taut): column distance<i>, else
        computed from the positions; None when link i is not a cable."""
        if self.slack(i) is None:
            return None
        a = self.channel("distance", i)
        if a is None:
            a = self.get(f"distance{i}")
        if a is not None:
            return a
        x = self.vec(f"x{i}")
        return None if x is None else np.linalg.norm(x - self.y, axis=1)

    def vehicle_velocity(self, i):
        """(N, 3) velocity of vehicle i (columns xdot<i>_x..z), or None."""
        a = self.channel("x_dot", i)
        return a if a is not None else self.vec(f"xdot{i}")

    def slack_intervals(self, i):
        """[(t0, t1), ...] where link i is slack (see slack_intervals); [] when it is not
        a cable."""
        s = self.slack(i)
        return [] if s is None else slack_intervals(self.t, s)

    @property
    def cables(self):
        """summary.json "cables" read by cable_summary (links by number, events by time);
        None when the summary has none."""
        return cable_summary(self.summary)

    def cable_events(self, link=None):
        """The cable events of the summary (of one link when given), sorted by time: dicts
        with t, link, kind ("slack" / "taut") and impulse (taut events). [] without."""
        cables = self.cables
        if cables is None:
            return []
        return [e for e in cables["events"] if link is None or e["link"] == link]

    @property
    def wind(self):
        """(N, 3) air velocity at the load [m/s], or None when the run has no wind."""
        return self._either("wind", None, lambda: self.vec("wind"))

    def rotors(self, i):
        """The rotors of vehicle i from the resolved scenario (dict), or None."""
        vehicles = self.scenario.get("vehicles")
        if isinstance(vehicles, list) and len(vehicles) >= i and isinstance(vehicles[i - 1],
                                                                            dict):
            rotors = vehicles[i - 1].get("rotors")
            if isinstance(rotors, dict):
                return rotors
        return None

    def thrust_limits(self, i):
        """(f_min, f_max) [N] the rotors of vehicle i allow for the total thrust f_i:
        ROTORS_PER_VEHICLE times the per-rotor limits; None without rotors, and None for
        a side the scenario leaves unbounded."""
        rotors = self.rotors(i)
        if rotors is None:
            return None
        count = ROTORS_PER_VEHICLE
        shape = (self._channels.get("rotor_thrust") or {}).get("shape")
        if isinstance(shape, list) and len(shape) == 1 and isinstance(shape[0], int):
            count = shape[0]

        def total(key):
            v = rotors.get(key)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                return count * float(v)
            return None

        return total("thrust_min"), total("thrust_max")

    def e_y(self):
        """|e_y| = |y - y_d| (N,): column e_y, else computed; None without y_d."""
        logged = self._either("e_y", None, lambda: self.get("e_y"))
        if logged is not None:
            return np.abs(logged)
        yd = self.yd
        if yd is None:
            return None
        return np.linalg.norm(self.y - yd, axis=1)

    def e_q(self, i):
        """|e_qi| = |q_id x q_i|: column e_q<i>, else from qd<i>; None when unknown."""
        logged = self._either("e_q", i, lambda: self.get(f"e_q{i}"))
        if logged is not None:
            return np.abs(logged)
        qd = self.qd(i)
        if qd is None:
            return None
        return np.linalg.norm(np.cross(qd, self.q(i)), axis=1)

    def psi(self, i):
        """Attitude error angle of vehicle i in degrees (column psi<i>), or None."""
        return self._either("psi", i, lambda: self.get(f"psi{i}"))

    @property
    def has_psi(self):
        return self.n > 0 and all(self.psi(i) is not None for i in range(1, self.n + 1))

    @property
    def has_e_q(self):
        return self.n > 0 and all(self.e_q(i) is not None for i in range(1, self.n + 1))

    # -- time -------------------------------------------------------------------------
    def index_at(self, at=None):
        """Index of the logged row at time `at` (nearest); None -> the last row whose
        load position is finite (a diverged run ends in NaN rows)."""
        if at is None or len(self.t) == 1:
            finite = np.nonzero(np.all(np.isfinite(self.y), axis=1))[0]
            return int(finite[-1]) if len(finite) else len(self.t) - 1
        k = int(np.searchsorted(self.t, at))
        if k <= 0:
            return 0
        if k >= len(self.t):
            return len(self.t) - 1
        return k if abs(self.t[k] - at) < abs(self.t[k - 1] - at) else k - 1

    # -- summary numbers --------------------------------------------------------------
    def final_errors(self):
        """Final |e_y|, max_i psi_i, max_i |e_qi| (None where unknown), finite or None."""

        def last(a):
            if a is None or len(a) == 0:
                return None
            v = float(a[-1])
            return v if math.isfinite(v) else None

        def largest_final(present, column):
            # Largest last finite value over the vehicles; None if there is none.
            if not present:
                return None
            vals = [v for v in (last(column(i)) for i in range(1, self.n + 1)) if v is not None]
            return max(vals) if vals else None

        return {"t_final": last(self.t), "e_y": last(self.e_y()),
                "psi_max_deg": largest_final(self.has_psi, self.psi),
                "e_q_max": largest_final(self.has_e_q, self.e_q)}

    def summary_figures(self):
        """summary.json 'figures' as a list of (name, number) pairs (list or object)."""
        figs = self.summary.get("figures")
        pairs = []
        if isinstance(figs, dict):
            items = figs.items()
        elif isinstance(figs, list):
            items = []
            for k, entry in enumerate(figs):
                if isinstance(entry, dict) and "name" in entry and "value" in entry:
                    items.append((entry["name"], entry["value"]))
                elif isinstance(entry, dict) and len(entry) == 1:
                    items.append(next(iter(entry.items())))
                else:
                    items.append((str(k + 1), entry))
        else:
            items = []
        for name, value in items:
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                pairs.append((str(name), float(value)))
        return pairs


def last_row(path):
    """The header and the last data row of a CSV as a dict name -> float (cheap for
    large files: reads only the first line and the tail). {} when there are no rows."""
    with open(path, "rb") as fh:
        header = fh.readline().decode("utf-8").strip()
        start = fh.tell()
        fh.seek(0, os.SEEK_END)
        end = fh.tell()
        size = 4096
        tail = b""
        while True:
            pos = max(start, end - size)
            fh.seek(pos)
            tail = fh.read(end - pos)
            lines = [ln for ln in tail.splitlines() if ln.strip()]
            if len(lines) >= 2 or pos == start:
                break
            size *= 4
    if not header or not lines:
        return {}
    names = [h.strip() for h in header.split(",")]
    values = lines[-1].decode("utf-8").split(",")
    if len(values) != len(names):
        return {}
    out = {}
    for name, text in zip(names, values):
        try:
            out[name] = float(text)
        except ValueError:
            out[name] = float("nan")
    return out


def final_errors_from_row(row, n=None):
    """Final |e_y|, max psi_i [deg], max |e_qi| from one CSV row (None where unknown)."""

    def finite(v):
        return v if v is not None and math.isfinite(v) else None

    if n is None:
        n = vehicle_count(list(row))
    out = {"t_final": finite(row.get("t")), "e_y": None, "psi_max_deg": None,
           "e_q_max": None}
    if "e_y" in row:
        out["e_y"] = finite(abs(row["e_y"]))
    elif all(f"{p}_{a}" in row for p in ("y", "yd") for a in "xyz"):
        out["e_y"] = finite(math.sqrt(sum((row[f"y_{a}"] - row[f"yd_{a}"]) ** 2
                                          for a in "xyz")))
    psis = [row.get(f"psi{i}") for i in range(1, n + 1)]
    if n and all(p is not None for p in psis):
        out["psi_max_deg"] = finite(max(psis))
    eqs = []
    for i in range(1, n + 1):
        if f"e_q{i}" in row:
            eqs.append(abs(row[f"e_q{i}"]))
        elif all(f"{p}{i}_{a}" in row for p in ("q", "qd") for a in "xyz"):
            q = np.array([row[f"q{i}_{a}"] for a in "xyz"])
            qd = np.array([row[f"qd{i}_{a}"] for a in "xyz"])
            eqs.append(float(np.linalg.norm(np.cross(qd, q))))
    if n and len(eqs) == n:
        out["e_q_max"] = finite(max(eqs))
    return out


def read_run(path):
    """Read a run folder; raises RunError with a clear message when it cannot."""
    return Run(path)
