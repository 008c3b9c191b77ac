"""Read a run folder written by `multilift run SCENARIO.yaml -o DIR`.

A run folder holds `trajectory.csv` (one header row, one row per logged time) and
`summary.json` (resolved scenario, final state, status, timing). Vehicles are numbered
from 1, as in the CSV column names (`q1_x`, `R1_11`, `tension1`, ...).

The stored data uses the paper's frame: e3 points down, along gravity. For display,
`to_display` rotates by pi about e1, (x, y, z) -> (x, -y, -z): z up, still right-handed.

The arrays are found through the log schema that summary.json records under "log"
(each channel with its columns), never through column names: every channel is an
accessor of Run (logview.py; the README's column table names them), and channels the
run did not log (a controller's, in an open-loop run; a cable's, with rigid links) read
None. A CSV without a schema beside it (no summary.json, or one written before it
recorded the schema) is read with the schema found from its header by the compiled
module, which knows every channel and how the CSV writer names its columns; without the
compiled module such a folder raises RunError saying so.

Links that are cables, which go slack, add per vehicle i after every other column
`slack<i>` (1 while slack), `distance<i>` (|x_i - p_i|, p_i the link's end on the
load; l_i while taut) and `xdot<i>_x..z` (the vehicle's velocity), and summary.json a
key "cables" with per link counts and the list of events (when a link goes slack, when
it snaps taut and with what impulse).
`slack_intervals` turns a slack column into time intervals; `Run.cable_links`,
`Run.slack`, `Run.distance` and `Run.cable_events` read them.

A load that is a rigid body (summary.json "scenario" "payload" "type": "rigid-body"; a
run without the key has a point load) adds its attitude R_0 (body -> inertial, columns
`R0_11..R0_33`, row by row) and body rate Omega_0 (`W0_x..z`, body frame), and each
vehicle's link ends at its attachment point p_i = y + R_0 rho_i, rho_i being
"scenario" "vehicles"[i] "attachment" in the body frame (absent: the centre).
`Run.rigid_body`, `Run.load_attitude`, `Run.load_rate`, `Run.payload_shape`,
`Run.attachment(i)` and `Run.attachment_point(i)` read them.
"""

from __future__ import annotations

import functools
import json
import math
import os
import warnings

import numpy as np

from .logview import LogSchemaError, LogView, header_schema, schema_from_log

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
    ("load_attitude", "load attitude (rigid body)"),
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

# How a flight ended (summary.json "outcome" "result"), and the colour each is shown in by
# the results index, the replay page and the figures: one palette, so that a lost run is
# the same orange everywhere. "failed" is the simulation's own failure (the status text).
OUTCOME_RESULTS = ("completed", "lost", "crashed", "failed")
# Crashed and failed share the red; the index tells them apart by a filled badge.
OUTCOME_COLORS = {"completed": "#3fb984", "lost": "#f0883e", "crashed": "#e5534b",
                  "failed": "#e5534b"}
# The figures mark the end of a flight that did not complete as planned; a failed run
# has no time at which the flight ended, only where the log stops.
MARKED_OUTCOMES = ("lost", "crashed")

# The load's attitude, body rate and (when a controller logs it) attitude error, by their
# CSV columns: the channels are found in the log schema by these columns, whatever the
# schema names them, and read from the columns themselves when the schema does not list
# them (a header read by a compiled module older than the rigid-body load).
LOAD_ATTITUDE_COLUMNS = tuple(f"R0_{r}{c}" for r in "123" for c in "123")
LOAD_RATE_COLUMNS = ("W0_x", "W0_y", "W0_z")
LOAD_ATTITUDE_ERROR_COLUMNS = ("eR0_x", "eR0_y", "eR0_z")
# summary.json "scenario" "payload" "type" of a load that is a rigid body; any other
# value, or none, is a point load.
RIGID_BODY = "rigid-body"
# The shapes a rigid-body load may have ("scenario" "payload" "shape"), each with the
# size it takes: box [a, b, c] along body x, y, z; bar of length L along body x;
# equilateral triangle of side s in the body x-y plane, one vertex on +x.
PAYLOAD_SHAPES = {"box": 3, "bar": 1, "triangle": 1}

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
            with warnings.catch_warnings():
                # A header alone (a run that failed at its first row) is said below as
                # "no data rows", not as numpy's warning on stderr besides.
                warnings.filterwarnings("ignore", "loadtxt: input contained no data",
                                        UserWarning)
                data = np.loadtxt(fh, delimiter=",", ndmin=2, dtype=float)
    except OSError as exc:
        raise RunError(f"cannot read {path}: {exc.strerror or exc}") from exc
    except ValueError as exc:
        raise RunError(_bad_cell(path, names) or f"{path}: not a numeric CSV table ({exc})") \
            from exc
    if data.size == 0:
        data = np.zeros((0, len(names)))
    if data.shape[1] != len(names):
        raise RunError(_bad_cell(path, names) or
                       f"{path}: header has {len(names)} columns but rows have {data.shape[1]}")
    return names, {name: data[:, k] for k, name in enumerate(names)}


def _bad_cell(path, names):
    """Where a trajectory.csv numpy could not read goes wrong, as FILE:LINE (the file's
    own line, the header line 1) and the column: a row of another width, or a cell that
    is not a number. None when no line is found wrong (numpy's message then stands)."""
    try:
        with open(path, "r", encoding="utf-8") as fh:
            fh.readline()
            for line_number, line in enumerate(fh, start=2):
                if not line.strip():
                    continue
                cells = line.rstrip("\r\n").split(",")
                if len(cells) != len(names):
                    return (f"{path}:{line_number}: a row of {len(cells)} cells, where the "
                            f"header has {len(names)} columns")
                for k, cell in enumerate(cells):
                    try:
                        float(cell)
                    except ValueError:
                        return (f"{path}:{line_number}: column {k + 1} ({names[k]}): "
                                f"{cell.strip()!r} is not a number")
    except (OSError, UnicodeDecodeError):
        return None
    return None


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


def summary_outcome(summary):
    """{"result", "reason", "t"} of a summary dict: its "outcome" when it has a readable one;
    for summaries written before outcomes existed, "completed" when the status is "ok" and
    "failed" (the status as the reason) otherwise, with t None. A result this reader does
    not know is kept as written, so that a newer simulator's kind is shown, not hidden."""
    summary = summary if isinstance(summary, dict) else {}
    status = summary.get("status") if isinstance(summary.get("status"), str) else None
    o = summary.get("outcome")
    if isinstance(o, dict) and isinstance(o.get("result"), str) and o["result"]:
        t = o.get("t")
        t = float(t) if isinstance(t, (int, float)) and not isinstance(t, bool) \
            and math.isfinite(t) else None
        reason = o.get("reason") if isinstance(o.get("reason"), str) else ""
        return {"result": o["result"], "reason": reason, "t": t}
    if status == "ok":
        return {"result": "completed", "reason": "", "t": None}
    return {"result": "failed", "reason": status or "unknown", "t": None}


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


def _finite_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def payload_shape(scenario):
    """The rigid-body load's shape of a resolved scenario (dict) as {"box": [a, b, c]},
    {"bar": L} or {"triangle": s} (sizes positive, floats); None when the scenario gives
    none, or one this reader does not know (then only the frame and attachment points
    are drawn)."""
    payload = scenario.get("payload") if isinstance(scenario, dict) else None
    shape = payload.get("shape") if isinstance(payload, dict) else None
    if not isinstance(shape, dict) or len(shape) != 1:
        return None
    (kind, size), = shape.items()
    if kind not in PAYLOAD_SHAPES:
        return None
    if PAYLOAD_SHAPES[kind] == 1:
        size = size[0] if isinstance(size, list) and len(size) == 1 else size
        return {kind: float(size)} if _finite_number(size) and size > 0 else None
    if isinstance(size, list) and len(size) == PAYLOAD_SHAPES[kind] and \
            all(_finite_number(v) and v > 0 for v in size):
        return {kind: [float(v) for v in size]}
    return None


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


class Run(LogView):
    """A run folder: `columns` (CSV name -> array), `names` (the header), `summary`
    (dict), `schema` (the log schema, {name: logview.Channel}), `n` vehicles, `t`.

    Every channel of the log schema is an accessor (logview.py): logged once, an
    attribute (`run.y`, `run.y_d`, `run.wind`: (N,) + shape); per vehicle, a method of
    the vehicle number from 1 (`run.q(2)`, `run.tension(1)`, `run.R(3)`). Channels the
    run did not log read None. The older names of logview.ALIASES (`yd`, `thrust`,
    `moment`, ...) read the same channels.
    """

    def __init__(self, path):
        self.path = os.path.abspath(path)
        csv_path = os.path.join(self.path, TRAJECTORY)
        if not os.path.isdir(self.path):
            raise RunError(f"{path}: not a directory")
        if not os.path.exists(csv_path):
            raise RunError(f"{path}: no {TRAJECTORY} (is this a multilift run folder?)")
        self.names, self.columns = read_csv(csv_path)
        summary_path = os.path.join(self.path, SUMMARY)
        self.summary = read_summary(summary_path)
        log = self.summary.get("log")
        try:
            if isinstance(log, dict) and isinstance(log.get("channels"), list):
                where = summary_path
            else:
                # No schema beside the CSV: found from its header, as the writer names
                # the columns of each channel.
                where = f"{csv_path} (its header)"
                log = header_schema(self.names, where=f"{csv_path} (no {SUMMARY} \"log\")")
            vehicles = log.get("vehicles")
            if not isinstance(vehicles, int) or isinstance(vehicles, bool) or vehicles < 0:
                raise LogSchemaError(f"{where}: \"log\" \"vehicles\" is {vehicles!r}, "
                                     "expected a number of vehicles")
            self.n = vehicles
            self.schema = schema_from_log(log, self.n, where)
        except LogSchemaError as exc:
            raise RunError(str(exc)) from None
        for c in self.schema.values():
            missing = [k for k in c.columns if k not in self.columns]
            if missing:
                raise RunError(f"{csv_path}: no column {missing[0]!r} of channel "
                               f"'{c.name}' (the log schema of {where} lists it)")
        for required in ("t", "y"):
            if required not in self.schema:
                raise RunError(f"{csv_path}: no channel '{required}' (columns "
                               f"{', '.join(self.names)}); expected a multilift log")
        self.t = self.channel("t")
        if len(self.t) == 0:
            raise RunError(f"{csv_path}: no data rows")

    def _column(self, name):
        return self.columns.get(name)

    def _accessor(self, name, per_vehicle):
        # A channel per vehicle is a method of the vehicle number: run.q(2) is (N, 3).
        return functools.partial(self.channel, name) if per_vehicle else self.channel(name)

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
    def outcome(self):
        """How the flight ended: {"result", "reason", "t"} (summary_outcome)."""
        return summary_outcome(self.summary)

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
        """True when the CSV has the column `name`."""
        return name in self.columns

    def get(self, name, default=None):
        """The CSV column `name` (1-D), or default."""
        return self.columns.get(name, default)

    # -- computed from the channels -------------------------------------------------------
    def link_length(self, i):
        """l_i from the resolved scenario, else from |x_i - p_i| (p_i = y for a point
        load), else 1."""
        vehicles = self.scenario.get("vehicles")
        if isinstance(vehicles, list) and len(vehicles) >= i:
            v = vehicles[i - 1]
            if isinstance(v, dict):
                length = v.get("link_length")
                if isinstance(length, (int, float)) and length > 0:
                    return float(length)
        x = self.channel("x", i)
        if x is not None:
            d = np.linalg.norm(x - self.attachment_point(i), axis=1)
            d = d[np.isfinite(d)]
            if d.size:
                return float(np.median(d))
        return 1.0

    def x(self, i):
        """(N, 3) vehicle position: channel x, else p_i - l_i q_i (p_i = y for a point
        load)."""
        x = self.channel("x", i)
        if x is not None:
            return x
        q = self.channel("q", i)
        if q is None:
            return None
        return self.attachment_point(i) - self.link_length(i) * q

    # -- a load that is a rigid body -------------------------------------------------------
    @property
    def payload_type(self):
        """summary.json "scenario" "payload" "type": "point" when absent (runs written
        before rigid-body loads existed)."""
        payload = self.scenario.get("payload")
        kind = payload.get("type") if isinstance(payload, dict) else None
        return kind if isinstance(kind, str) and kind else "point"

    @property
    def rigid_body(self):
        """True when the load is a rigid body (its attitude may still be unlogged)."""
        return self.payload_type == RIGID_BODY

    def _by_columns(self, columns, shape):
        """The array of a channel given by its CSV columns: the log schema's channel with
        exactly these columns (whatever its name), else the columns themselves; None when
        the CSV lacks any of them."""
        for c in self.schema.values():
            if tuple(c.columns) == columns:
                return self._gather(c, None)
        arrays = [self.columns.get(k) for k in columns]
        if any(a is None for a in arrays):
            return None
        return np.ascontiguousarray(np.column_stack(arrays).reshape((-1,) + shape))

    @property
    def load_attitude(self):
        """(N, 3, 3) R_0, body -> inertial, of a rigid-body load; None for a point load
        or when not logged."""
        if not self.rigid_body:
            return None
        cache = self.__dict__.setdefault("_channel_cache", {})
        if ("_R0", None) not in cache:
            cache[("_R0", None)] = self._by_columns(LOAD_ATTITUDE_COLUMNS, (3, 3))
        return cache[("_R0", None)]

    @property
    def load_rate(self):
        """(N, 3) Omega_0, body frame, of a rigid-body load; None otherwise."""
        return self._by_columns(LOAD_RATE_COLUMNS, (3,)) if self.rigid_body else None

    @property
    def load_attitude_error(self):
        """(N, 3) the controller's attitude error e_R0 of a rigid-body load when logged
        (columns eR0_x..z); None otherwise."""
        return self._by_columns(LOAD_ATTITUDE_ERROR_COLUMNS, (3,)) if self.rigid_body \
            else None

    @property
    def payload_shape(self):
        """The rigid-body load's shape (see payload_shape()); None for a point load."""
        return payload_shape(self.scenario) if self.rigid_body else None

    def attachment(self, i):
        """(3,) rho_i, where link i is attached, in the load's body frame: "scenario"
        "vehicles"[i] "attachment", zero (the centre) when absent or for a point load."""
        vehicles = self.scenario.get("vehicles")
        if self.rigid_body and isinstance(vehicles, list) and len(vehicles) >= i and \
                isinstance(vehicles[i - 1], dict):
            rho = vehicles[i - 1].get("attachment")
            if isinstance(rho, list) and len(rho) == 3 and all(_finite_number(v) for v in rho):
                return np.array(rho, dtype=float)
        return np.zeros(3)

    def attachment_point(self, i):
        """(N, 3) where link i meets the load, p_i = y + R_0 rho_i (y for a point load,
        or when R_0 is not logged)."""
        rho = self.attachment(i)
        R0 = self.load_attitude
        if R0 is None or not np.any(rho):
            return self.y
        return self.y + R0 @ rho

    # -- cables that go slack ------------------------------------------------------------
    @property
    def cable_links(self):
        """The links (1-based) that are cables: those with a slack channel."""
        return [i for i in range(1, self.n + 1) if self.channel("slack", i) is not None]

    @property
    def has_cables(self):
        return bool(self.cable_links)

    def slack_intervals(self, i):
        """[(t0, t1), ...] where link i is slack (see slack_intervals); [] when it is not
        a cable."""
        s = self.channel("slack", i)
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
        logged = self.schema.get("rotor_thrust")
        if logged is not None and len(logged.shape) == 1:
            count = logged.shape[0]

        def total(key):
            v = rotors.get(key)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                return count * float(v)
            return None

        return total("thrust_min"), total("thrust_max")

    def e_y(self):
        """|e_y| = |y - y_d| (N,): channel e_y, else computed; None without y_d."""
        logged = self.channel("e_y")
        if logged is not None:
            return np.abs(logged)
        yd = self.channel("y_d")
        if yd is None:
            return None
        return np.linalg.norm(self.y - yd, axis=1)

    def e_q(self, i):
        """|e_qi| = |q_id x q_i|: channel e_q, else from q_d; None when unknown."""
        logged = self.channel("e_q", i)
        if logged is not None:
            return np.abs(logged)
        qd = self.channel("q_d", i)
        if qd is None:
            return None
        return np.linalg.norm(np.cross(qd, self.channel("q", i)), axis=1)

    @property
    def attitude_modelled(self):
        """False for a run of the simplified model, whose vehicles have no attitude: its psi
        columns hold 0, which is no attitude error (docs/model.md)."""
        controller = self.scenario.get("controller")
        return not (isinstance(controller, dict) and controller.get("model") == "simplified")

    @property
    def has_psi(self):
        return self.n > 0 and self.attitude_modelled and all(
            self.channel("psi", i) is not None for i in range(1, self.n + 1))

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


def row_schema(summary, row):
    """{name: logview.Channel} of the log a row (name -> value, as last_row reads it)
    comes from: summary.json "log", else found from the row's names (header_schema);
    None when neither can say (no schema and no compiled module)."""
    log = summary.get("log") if isinstance(summary, dict) else None
    try:
        if not (isinstance(log, dict) and isinstance(log.get("channels"), list)):
            log = header_schema(list(row))
        n = log.get("vehicles")
        return schema_from_log(log, n if isinstance(n, int) else 0), n
    except LogSchemaError:
        return None, None


def final_errors_from_row(row, schema, n):
    """Final |e_y|, max psi_i [deg], max |e_qi| from one CSV row (None where unknown):
    `schema` says where each channel is (row_schema), n is the number of vehicles."""

    def finite(v):
        return v if v is not None and math.isfinite(v) else None

    def value(name, i=None):
        # The channel's values in the row (a list), or None when it is not there.
        c = schema.get(name)
        cols = c.columns_of(i) if c is not None else None
        if not cols or any(k not in row for k in cols):
            return None
        return [row[k] for k in cols]

    out = {"t_final": finite(row.get("t")), "e_y": None, "psi_max_deg": None,
           "e_q_max": None}
    e_y, y, yd = value("e_y"), value("y"), value("y_d")
    if e_y is not None:
        out["e_y"] = finite(abs(e_y[0]))
    elif y is not None and yd is not None:
        out["e_y"] = finite(math.sqrt(sum((a - b) ** 2 for a, b in zip(y, yd))))
    psis = [value("psi", i) for i in range(1, n + 1)]
    if n and all(p is not None for p in psis):
        out["psi_max_deg"] = finite(max(p[0] for p in psis))
    eqs = []
    for i in range(1, n + 1):
        e_q, q, qd = value("e_q", i), value("q", i), value("q_d", i)
        if e_q is not None:
            eqs.append(abs(e_q[0]))
        elif q is not None and qd is not None:
            eqs.append(float(np.linalg.norm(np.cross(qd, q))))
    if n and len(eqs) == n:
        out["e_q_max"] = finite(max(eqs))
    return out


def read_run(path):
    """Read a run folder; raises RunError with a clear message when it cannot."""
    return Run(path)
