"""Reading a sweep folder written by `multilift sweep SWEEP.yaml -o DIR`: cases.csv (one
row per case: case, seed, the varied keys, status, the metrics) and sweep.json (what was
varied, how many cases ended how, timing), and what the figures and the page are made
of: the axes, the counts, the success grid and the medians over it, and the cases
grouped by the value of each grid axis.

Cases are ordered grid point-major: case = grid_index * samples + sample, the last grid
axis varying fastest. A case is placed on the grid by its values in cases.csv, and by
its number only when a value is missing.

Only the standard library, so that the page with its tables is written even where
matplotlib (and numpy) are missing (sweep_report.py).
"""

from __future__ import annotations

import collections
import csv
import json
import math
import os
import statistics

CASES = "cases.csv"
SWEEP = "sweep.json"
REPORT = "report.html"
FIGURES = "figures"
OK = "ok"
FAILURE_KINDS = ("singularity", "non-finite", "timeout", "invalid")
# Cases whose simulation ran to its end but whose flight did not succeed: a termination
# criterion ended it (lost) or it reached the ground (crashed). Not ok, not failures of
# the simulation either: the counts keep them apart.
ENDED_KINDS = ("lost", "crashed")
# Columns of cases.csv that say how a case's flight ended (the flight's outcome and its
# time); neither an axis nor a metric. Older sweeps have neither.
OUTCOME_COLUMNS = ("outcome", "outcome_t")


class SweepError(Exception):
    """A sweep folder that cannot be read; the message says why."""


# -- reading ---------------------------------------------------------------------------
def _number(text):
    """float of a cell, None when it is empty or not a number."""
    if text is None:
        return None
    if isinstance(text, bool):
        return None
    if isinstance(text, (int, float)):
        return float(text)
    text = str(text).strip()
    if not text:
        return None
    try:
        return float(text)
    except ValueError:
        return None


def _finite(v):
    return isinstance(v, float) and math.isfinite(v)


class Cases:
    """cases.csv: `rows` (one dict column -> value per case, in file order), `axes` (the
    varied columns), `metrics` (the columns after status), `text_axes` (axes with a
    cell that is not a number), `axis_text` (per row, in the order of `rows`, each
    axis's cell as the file has it).

    Every row has 'case' (int), 'seed' (int, or the text when it is not one) and
    'status' (str); a numeric axis holds floats, a text axis strings, a metric floats;
    an empty cell is None.
    """

    def __init__(self, path, columns, rows, axes, metrics, text_axes, axis_text=None):
        self.path = path
        self.columns = columns
        self.rows = rows
        self.axes = axes
        self.metrics = metrics
        self.text_axes = set(text_axes)
        self.axis_text = axis_text if axis_text is not None else [{} for _ in rows]

    def __len__(self):
        return len(self.rows)

    def numeric(self, column):
        """True for a metric, or an axis whose every cell is a number."""
        return column in self.metrics or (column in self.axes
                                          and column not in self.text_axes)

    def ok(self):
        return [r for r in self.rows if r["status"] == OK]


def read_cases(path):
    """cases.csv -> Cases. A missing file is a sweep with no finished case yet."""
    if not os.path.exists(path):
        return Cases(path, [], [], [], [], [])
    try:
        with open(path, "r", encoding="utf-8", newline="") as fh:
            table = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise SweepError(f"cannot read {path}: {exc}") from exc
    if not table or not any(c.strip() for c in table[0]):
        return Cases(path, [], [], [], [], [])
    names = [c.strip() for c in table[0]]
    if "status" not in names:
        raise SweepError(f"{path}: no 'status' column in the header")
    at_status = names.index("status")
    axes = [c for c in names[:at_status] if c not in ("case", "seed") + OUTCOME_COLUMNS]
    metrics = [c for c in names[at_status + 1:] if c and c not in OUTCOME_COLUMNS]
    raw = []
    for line, cells in enumerate(table[1:], start=2):
        if not any(c.strip() for c in cells):
            continue
        if len(cells) > len(names):
            raise SweepError(f"{path}:{line}: {len(cells)} cells but the header has "
                             f"{len(names)} columns")
        cells = [c.strip() for c in cells] + [""] * (len(names) - len(cells))
        raw.append(dict(zip(names, cells)))
    text_axes = [c for c in axes
                 if any(r[c] and _number(r[c]) is None for r in raw)]
    rows = []
    for k, r in enumerate(raw):
        case = _number(r.get("case"))
        seed = r.get("seed", "")
        row = {"case": int(case) if case is not None and case.is_integer() else k,
               "seed": int(seed) if seed.isdigit() else (seed or None),
               "status": r["status"].lower() or "unknown"}
        if "outcome" in r:
            row["outcome"] = r["outcome"] or None
        if "outcome_t" in r:
            row["outcome_t"] = _number(r["outcome_t"])
        for c in axes:
            row[c] = (r[c] or None) if c in text_axes else _number(r[c])
        for c in metrics:
            row[c] = _number(r[c])
        rows.append(row)
    axis_text = [{c: r[c] for c in axes} for r in raw]
    return Cases(path, names, rows, axes, metrics, text_axes, axis_text)


def read_sweep(path):
    """sweep.json -> dict ({} when the file is missing)."""
    if not os.path.exists(path):
        return {}
    try:
        with open(path, "r", encoding="utf-8") as fh:
            value = json.load(fh)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise SweepError(f"cannot read {path}: {exc}") from exc
    if not isinstance(value, dict):
        raise SweepError(f"{path}: not a JSON object")
    return value


def is_sweep_dir(path):
    return os.path.isfile(os.path.join(path, SWEEP))


def read_sweep_dir(sweep_dir):
    """(cases, sweep) of a sweep folder; SweepError when it is not one."""
    if not os.path.isdir(sweep_dir):
        raise SweepError(f"{sweep_dir}: no such directory")
    cases_path = os.path.join(sweep_dir, CASES)
    sweep_path = os.path.join(sweep_dir, SWEEP)
    if not os.path.exists(cases_path) and not os.path.exists(sweep_path):
        raise SweepError(f"{sweep_dir}: not a sweep folder (no {SWEEP} or {CASES})")
    return read_cases(cases_path), read_sweep(sweep_path)


def sweep_name(sweep_dir, sweep):
    """sweep.json's name, else the folder's."""
    name = sweep.get("name")
    return name if isinstance(name, str) and name else os.path.basename(
        os.path.abspath(sweep_dir))


def _int(v, default=None):
    return v if isinstance(v, int) and not isinstance(v, bool) else default


def _status_order(statuses):
    """ok, lost, crashed, then the failure kinds in their order, then any other status by
    name."""
    known = [OK] + list(ENDED_KINDS) + list(FAILURE_KINDS)
    return [s for s in known if s in statuses] + sorted(s for s in statuses
                                                        if s not in known)


def sweep_counts(cases, sweep):
    """How many cases there are and how they ended: sweep.json's counts, else those of
    cases.csv (a sweep that stopped before writing them). "failures" are the cases whose
    simulation failed, by kind; "ended" the lost and crashed ones (ENDED_KINDS)."""
    by_status = collections.Counter(r["status"] for r in cases.rows)
    failures = sweep.get("failures")
    if isinstance(failures, dict):
        failures = {str(k): _int(v, 0) for k, v in failures.items()}
        failures = {k: failures[k] for k in _status_order(set(failures))}
    else:
        failures = {k: by_status.get(k, 0) for k in FAILURE_KINDS}
        failures.update({k: v for k, v in by_status.items() if k != OK and k not in failures})
    # sweep.json may count them among its failures or beside them; cases.csv otherwise.
    ended = {}
    for k in ENDED_KINDS:
        if k in failures:
            ended[k] = failures.pop(k)
        else:
            ended[k] = _int(sweep.get(k), by_status.get(k, 0))
    finished = _int(sweep.get("finished"), len(cases.rows))
    total = _int(sweep.get("cases"), finished)
    complete = sweep.get("complete")
    if not isinstance(complete, bool):
        complete = finished >= total
    return {"cases": total, "finished": finished, "complete": complete,
            "ok": _int(sweep.get("ok"), by_status.get(OK, 0)), "failures": failures,
            "ended": ended}


# -- axes and grid ---------------------------------------------------------------------
def _unit(meta):
    unit = meta.get("unit") if isinstance(meta, dict) else None
    return unit if isinstance(unit, str) and unit else None


def _label(column, unit):
    return f"{column} [{unit}]" if unit else column


def _same(a, b):
    x, y = _number(a), _number(b)
    if x is not None and y is not None:
        return x == y or math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-12)
    return a is not None and b is not None and str(a).strip() == str(b).strip()


def _distinct(values, numeric):
    seen = []
    for v in values:
        if v is not None and not any(_same(v, s) for s in seen):
            seen.append(v)
    if numeric:
        seen.sort()
    return seen


def sweep_axes(cases, sweep):
    """The varied keys, sweep.json's first (grid axes before random ones), then any other
    column of cases.csv: dicts with column, kind ('grid', 'random' or None), values (the
    grid's, else those seen), unit, distribution, numeric, in_cases."""
    described = sweep.get("axes") if isinstance(sweep.get("axes"), list) else []
    axes = []
    for meta in described:
        if not isinstance(meta, dict) or not isinstance(meta.get("column"), str):
            continue
        column = meta["column"]
        in_cases = column in cases.axes
        values = meta.get("values") if isinstance(meta.get("values"), list) else None
        if in_cases:
            numeric = cases.numeric(column) and (
                values is None or all(_number(v) is not None for v in values))
        else:
            numeric = bool(values) and all(_number(v) is not None for v in values)
        seen = [r[column] for r in cases.rows] if in_cases else []
        axes.append({"column": column,
                     "kind": meta.get("kind") if meta.get("kind") in ("grid", "random")
                     else None,
                     "values": values if values else _distinct(seen, numeric),
                     "unit": _unit(meta), "distribution": meta.get("distribution"),
                     "numeric": numeric, "in_cases": in_cases})
    named = {a["column"] for a in axes}
    for column in cases.axes:
        if column not in named:
            numeric = cases.numeric(column)
            axes.append({"column": column, "kind": None,
                         "values": _distinct([r[column] for r in cases.rows], numeric),
                         "unit": None, "distribution": None, "numeric": numeric,
                         "in_cases": True})
    return axes


def _samples(sweep):
    n = _int(sweep.get("samples"), 1)
    return n if n and n > 0 else 1


def _grid_index(values, value):
    for k, v in enumerate(values):
        if _same(v, value):
            return k
    return None


def _grid_axes(axes):
    """The grid axes with values, in sweep.json's order: the dimensions of the grid."""
    return [a for a in axes if a["kind"] == "grid" and a["values"]]


SuccessGrid = collections.namedtuple(
    "SuccessGrid", "columns values ok total fraction members others")
SuccessGrid.__doc__ = """The first two grid axes as a map: `columns` (x, y), `values`
(the grid values along each), and per point [i][j] (i along x, j along y) the number of
cases `ok` and in all (`total`), `fraction` = ok / total (None where no case finished),
`members` (the rows of cases.csv there). `others`: the axes aggregated over."""


def success_grid(cases, sweep):
    """Fraction of ok cases at each point of the first two grid axes, over the random
    samples and the other axes; None when the sweep has fewer than two grid axes."""
    axes = sweep_axes(cases, sweep)
    grid = _grid_axes(axes)
    if len(grid) < 2:
        return None
    gx, gy = grid[0], grid[1]
    nx, ny = len(gx["values"]), len(gy["values"])
    sizes = [len(a["values"]) for a in grid]
    samples = _samples(sweep)
    members = [[[] for _ in range(ny)] for _ in range(nx)]
    for row in cases.rows:
        i = _grid_index(gx["values"], row.get(gx["column"]))
        j = _grid_index(gy["values"], row.get(gy["column"]))
        if i is None or j is None:  # no value to place it by: its number says where
            point = _unravel(row["case"] // samples, sizes)
            if point is None:
                continue
            i = point[0] if i is None else i
            j = point[1] if j is None else j
        members[i][j].append(row)
    ok = [[sum(r["status"] == OK for r in cell) for cell in line] for line in members]
    total = [[len(cell) for cell in line] for line in members]
    fraction = [[ok[i][j] / total[i][j] if total[i][j] else None for j in range(ny)]
                for i in range(nx)]
    others = [a["column"] for a in axes
              if a["column"] not in (gx["column"], gy["column"]) and a["in_cases"]]
    return SuccessGrid((gx["column"], gy["column"]), (list(gx["values"]),
                                                      list(gy["values"])),
                       ok, total, fraction, members, others)


def _unravel(index, sizes):
    """Grid point of grid index `index`, the last axis varying fastest (None if out)."""
    if index < 0 or not sizes or index >= math.prod(sizes):
        return None
    point = []
    for size in reversed(sizes):
        point.append(index % size)
        index //= size
    return point[::-1]


def median_grid(grid, metric):
    """Median of `metric` over the ok cases at each point of a SuccessGrid (None where
    none has a finite value)."""
    out = []
    for line in grid.members:
        out.append([])
        for cell in line:
            values = [r.get(metric) for r in cell if r["status"] == OK]
            values = [v for v in values if _finite(v)]
            out[-1].append(statistics.median(values) if values else None)
    return out


def metric_meta(sweep):
    """metric name -> {'unit', 'meaning'} from sweep.json."""
    meta = {}
    for m in sweep.get("metrics") if isinstance(sweep.get("metrics"), list) else []:
        if isinstance(m, dict) and isinstance(m.get("name"), str):
            meta[m["name"]] = {"unit": _unit(m),
                               "meaning": m["meaning"] if isinstance(m.get("meaning"), str)
                               else None}
    return meta


# -- by grid value ---------------------------------------------------------------------
# The metrics the tables by grid value summarise, each with what is shown of it:
# settling_time as the fraction of cases that settled, final_e_y by its median, rms_e_y
# by its root mean square over the cases and its median.
BY_VALUE_METRICS = ("settling_time", "final_e_y", "rms_e_y")


def _grid_text(value):
    """A grid value of sweep.json as cases.csv writes it (for a value no case has)."""
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    if isinstance(value, (dict, list)):
        return json.dumps(value, separators=(", ", ": "))
    return str(value)


ValueRow = collections.namedtuple(
    "ValueRow", "value cases ok settled final_e_y_median rms_e_y_rms rms_e_y_median")
ValueRow.__doc__ = """The cases at one value of a grid axis: `value` (its cell in cases.csv),
`cases` (how many finished), `ok` (how many ended ok), `settled` (how many have a
settling_time; None when it is not a metric), and over the ok cases with a finite value
the median of final_e_y, the root mean square and the median of rms_e_y (None when it is
not a metric or no such case)."""

AxisValues = collections.namedtuple("AxisValues", "column unit numeric metrics rows")
AxisValues.__doc__ = """One grid axis's table: `column`, `unit`, `numeric`, `metrics` (those of
BY_VALUE_METRICS that the sweep recorded), `rows` (a ValueRow per grid value, in the
grid's order)."""


def by_grid_value(cases, sweep):
    """A table per grid axis (numeric or not), one ValueRow per value of that axis, over
    the finished cases at that value whatever the other axes and the samples: [AxisValues]
    in the grid's order, [] without a grid. A case is placed by its cell, else by its
    number (as on the success map)."""
    grid = _grid_axes(sweep_axes(cases, sweep))
    if not grid:
        return []
    sizes = [len(a["values"]) for a in grid]
    samples = _samples(sweep)
    metrics = [m for m in BY_VALUE_METRICS if m in cases.metrics]
    tables = []
    for k, axis in enumerate(grid):
        column = axis["column"]
        members = [[] for _ in axis["values"]]
        texts = [None] * len(axis["values"])
        for row, cells in zip(cases.rows, cases.axis_text):
            i = _grid_index(axis["values"], row.get(column))
            if i is None:
                point = _unravel(row["case"] // samples, sizes)
                if point is None:
                    continue
                i = point[k]
            members[i].append(row)
            if texts[i] is None and cells.get(column):
                texts[i] = cells[column]
        rows = []
        for i, here in enumerate(members):
            ok = [r for r in here if r["status"] == OK]

            def finite(metric):
                return [r[metric] for r in ok if _finite(r.get(metric))]

            final = finite("final_e_y") if "final_e_y" in metrics else []
            rms = finite("rms_e_y") if "rms_e_y" in metrics else []
            rows.append(ValueRow(
                value=texts[i] if texts[i] is not None else _grid_text(axis["values"][i]),
                cases=len(here), ok=len(ok),
                settled=(sum(r.get("settling_time") is not None for r in here)
                         if "settling_time" in metrics else None),
                final_e_y_median=statistics.median(final) if final else None,
                rms_e_y_rms=math.sqrt(math.fsum(x * x for x in rms) / len(rms)) if rms
                else None,
                rms_e_y_median=statistics.median(rms) if rms else None))
        tables.append(AxisValues(column, axis["unit"], axis["numeric"], metrics, rows))
    return tables
