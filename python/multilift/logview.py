"""One view of a run's log, shared by multilift.Result (a run made in Python) and
multilift.runio.Run (a run folder): the arrays are found through the log schema, the
channels the C++ Simulator logged, each with its CSV columns, and never through column
names.

A channel's accessor is its name (the "Python" column of the README's column table):
`log.channel(name)` or, generated from the schema, `log.<name>`. Per vehicle (vehicles
numbered from 1), `channel(name, i)` is that vehicle's array, (N,) + the channel's
shape, and `channel(name)` all the vehicles logged, (N, m) + shape. A channel a run can
log but did not (a controller's, in an open-loop run) reads None.

The schema comes from summary.json ("log") or from the compiled module (a Result). For a
CSV that came without one, `header_schema` finds it from the header with the compiled
module's list of every channel, named as the C++ CSV writer names them; without the
compiled module such a CSV cannot be read (LogSchemaError says so).
"""

from __future__ import annotations

import numpy as np

# Accessor names from before they were generated from the schema, kept for scripts and
# the figures: the channel each reads.
ALIASES = {
    "yd": "y_d",
    "qd": "q_d",
    "thrust": "f",
    "thrust_command": "f_c",
    "moment": "M",
    "moment_command": "M_c",
    "body_rate": "Omega",
    "rotor_thrusts": "rotor_thrust",
    "vehicle_velocity": "x_dot",
}


class LogSchemaError(ValueError):
    """A log whose schema cannot be found; the message says why."""


_CATALOGUE = None


def catalogue():
    """{name: per_vehicle} of every channel a run can log (core, rotors, cables,
    controllers, disturbances), from the compiled module; None without it."""
    global _CATALOGUE
    if _CATALOGUE is None:
        try:
            from . import _multilift as core
        except ImportError:
            return None
        _CATALOGUE = {c["name"]: bool(c["per_vehicle"]) for c in core.log_channels()}
    return _CATALOGUE


def header_schema(header, where="the CSV"):
    """The schema of a CSV header (list of column names) that came without one, in
    summary.json's "log" form; LogSchemaError without the compiled module."""
    try:
        from . import _multilift as core
    except ImportError:
        raise LogSchemaError(
            f"{where}: no log schema, and the compiled module multilift._multilift, which "
            "finds it from the CSV header, is not available (build it: cmake --build "
            "build; or write the run folder again with `multilift run`)") from None
    return core.header_schema(list(header))


class Channel:
    """One channel of a log: name, shape (of one value), per_vehicle, vehicles (those
    logged, from 1; [] for a channel logged once), columns (every CSV column, vehicle
    after vehicle), unit, description."""

    __slots__ = ("name", "shape", "per_vehicle", "vehicles", "columns", "unit",
                 "description")

    def __init__(self, name, shape, per_vehicle, vehicles, columns, unit, description):
        self.name, self.shape, self.per_vehicle = name, tuple(shape), bool(per_vehicle)
        self.vehicles, self.columns = list(vehicles), list(columns)
        self.unit, self.description = unit, description

    @property
    def size(self):
        return int(np.prod(self.shape)) if self.shape else 1

    def columns_of(self, i):
        """The columns of vehicle i (from 1), or None when it is not logged."""
        if not self.per_vehicle:
            return self.columns
        if i not in self.vehicles:
            return None
        j = self.vehicles.index(i)
        return self.columns[j * self.size:(j + 1) * self.size]


def schema_from_log(log, n, where="summary.json"):
    """{name: Channel} from summary.json's "log" (or header_schema's); LogSchemaError
    for an entry that is not one."""
    out = {}
    for c in log.get("channels") or []:
        if not (isinstance(c, dict) and isinstance(c.get("name"), str)
                and isinstance(c.get("columns"), list)):
            raise LogSchemaError(f"{where}: \"log\" \"channels\" holds {c!r}, expected an "
                                 "object with a name and its columns")
        per = bool(c.get("per_vehicle"))
        vehicles = c.get("logged_vehicles") or (list(range(1, n + 1)) if per else [])
        out[c["name"]] = Channel(c["name"], c.get("shape") or (), per, vehicles,
                                 c["columns"], c.get("unit", ""), c.get("description", ""))
    return out


def schema_from_core(channels, columns):
    """{name: Channel} from the compiled module's channel list (first column, stride and
    vehicles of each) and the log's columns."""
    out = {}
    for c in channels:
        rows, cols = int(c["rows"]), int(c["cols"])
        shape = () if rows * cols == 1 else (rows,) if cols == 1 else (rows, cols)
        per = bool(c["per_vehicle"])
        vehicles = list(c["vehicles"]) if per else []
        size = rows * cols
        names = [columns[c["first"] + j * c["stride"] + k]
                 for j in range(len(vehicles) if per else 1) for k in range(size)]
        out[c["name"]] = Channel(c["name"], shape, per, vehicles, names, c["unit"], c["doc"])
    return out


class LogView:
    """What Result and Run share. A subclass sets `n` (vehicles), `schema` ({name:
    Channel}), `_column(name)` (one CSV column as a 1-D array, or None) and
    `_accessor(name, per_vehicle)` (what `view.<name>` gives for a channel)."""

    n = 0
    schema = {}
    # True: every array is a copy owned by the view (Result); False: a channel of one
    # column is that column itself (Run, whose columns are arrays of their own).
    _owned = False

    def _column(self, name):
        raise NotImplementedError

    def channel(self, name, i=None):
        """Channel `name` (or an older accessor name, ALIASES) as an array: (N,) + its
        shape; per vehicle, that of vehicle i (from 1), or with i None every vehicle
        logged, (N, m) + shape. None when the run did not log it (or not for vehicle i);
        IndexError for a vehicle i the run does not have."""
        c = self.schema.get(ALIASES.get(name, name))
        if c is None:
            return None
        n = getattr(self, "n", None)
        if c.per_vehicle and i is not None and n is not None and not 1 <= i <= n:
            # a vehicle the run does not have (before: None, as for one it did not log)
            raise IndexError(f"channel {name!r}: no vehicle {i!r} (vehicles 1 to {n})")
        cache = self.__dict__.setdefault("_channel_cache", {})
        key = (c.name, i if c.per_vehicle else None)
        if key not in cache:
            cache[key] = self._gather(c, i)
        return cache[key]

    def _gather(self, c, i):
        if c.per_vehicle and i is not None:
            names, shape = c.columns_of(i), c.shape
        elif c.per_vehicle:
            names, shape = c.columns, (len(c.vehicles),) + c.shape
        else:
            names, shape = c.columns, c.shape
        if names is None:
            return None
        arrays = [self._column(k) for k in names]
        if not arrays or any(a is None for a in arrays):
            return None
        if len(arrays) == 1 and not shape:
            return np.array(arrays[0]) if self._owned else arrays[0]
        return np.ascontiguousarray(np.column_stack(arrays).reshape((-1,) + shape))

    def per_vehicle(self, name):
        """True when channel `name` is per vehicle, False when logged once, None when
        neither this log nor the compiled module's list knows it."""
        name = ALIASES.get(name, name)
        if name in self.schema:
            return self.schema[name].per_vehicle
        known = catalogue()
        return None if known is None else known.get(name)

    def _accessor(self, name, per_vehicle):
        raise NotImplementedError

    def __getattr__(self, name):
        # Only for names that are not attributes: the accessors generated from the schema
        # (and from the list of every channel, for those this run did not log).
        if name.startswith("_"):
            raise AttributeError(name)
        per = self.per_vehicle(name)
        if per is None:
            raise self._unknown(name)
        return self._accessor(name, per)

    def _unknown(self, name):
        known = ", ".join(self.schema)
        why = "" if catalogue() is not None else (
            " (channels it did not log are known only with the compiled module "
            "multilift._multilift)")
        return AttributeError(f"'{type(self).__name__}' has no attribute or channel "
                              f"'{name}' (channels: {known}){why}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.schema))
