"""The report of a parameter sweep: figures and one page over every case.

    write_sweep_report(sweep_dir, figures=True) -> list of written paths
    python3 -m multilift.sweep_report SWEEP_DIR [--no-figures] [--quiet]

SWEEP_DIR is a folder written by `multilift sweep SWEEP.yaml -o DIR`: cases.csv (one row
per case: case, seed, the varied keys, status, the metrics) and sweep.json (what was
varied, how many cases ended how, timing). Writes

    figures/success_map.{png,svg}      fraction of cases that ended ok at each point of the
                                       first two grid axes (the region of attraction),
                                       over the random samples and the other axes
    figures/final_e_y_map.{png,svg}    median final |e_y| of the ok cases at each point
                                       (log colours); only when final_e_y is a metric
    figures/metrics_vs_<axis>.{png,svg}  every metric against one numeric axis, a panel
                                       per metric: ok cases filled, each failure kind
                                       with its own marker; the scale is the ok cases',
                                       failed ones far beyond it sit on the frame, and
                                       cases without a finite value in a strip above
    figures/metric_histograms.{png,svg}  the distribution of each metric over ok cases
    report.html                        summary, axes, metrics, figures, failed cases

Cases are ordered grid point-major: case = grid_index * samples + sample, the last grid
axis varying fastest. A case is placed on the grid by its values in cases.csv, and by
its number only when a value is missing.

Reading the tables needs only the standard library, so that the page with its tables
is written even where matplotlib (and numpy) are missing; only the figures need them.

Exit status: 0 all written; 4 figures skipped because python3-matplotlib is missing
(report.html is still written, with the tables); 1 any other failure (message on
stderr); 2 bad usage.
"""

from __future__ import annotations

import argparse
import collections
import csv
import datetime
import html
import json
import math
import os
import re
import statistics
import sys

CASES = "cases.csv"
SWEEP = "sweep.json"
REPORT = "report.html"
FIGURES = "figures"
OK = "ok"
FAILURE_KINDS = ("singularity", "non-finite", "timeout", "invalid")
MAX_FAILED_ROWS = 50
MAX_LISTED_VALUES = 16
# A metric (or an axis) whose positive values span more decades than this is drawn on a
# log scale; fewer read better on a linear one.
LOG_DECADES = 3.0
# Above this many cells a map keeps its colours but drops the numbers written in them.
MAX_ANNOTATED_CELLS = 400

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_NO_MATPLOTLIB = 4
NO_MATPLOTLIB = ("multilift: sweep figures skipped: python3-matplotlib is not installed "
                 "(apt-get install python3-matplotlib); report.html has the tables")

# Marker and colour per outcome; ok cases are the only filled circles.
OK_STYLE = {"marker": "o", "color": "#1f4fbf"}
STATUS_STYLES = {
    "singularity": {"marker": "X", "color": "#d62728"},
    "non-finite": {"marker": "^", "color": "#ff7f0e"},
    "timeout": {"marker": "s", "color": "#9467bd"},
    "invalid": {"marker": "D", "color": "#7f7f7f"},
}
OTHER_STYLE = {"marker": "P", "color": "#8c564b"}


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
    cell that is not a number).

    Every row has 'case' (int), 'seed' (int, or the text when it is not one) and
    'status' (str); a numeric axis holds floats, a text axis strings, a metric floats;
    an empty cell is None.
    """

    def __init__(self, path, columns, rows, axes, metrics, text_axes):
        self.path = path
        self.columns = columns
        self.rows = rows
        self.axes = axes
        self.metrics = metrics
        self.text_axes = set(text_axes)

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
    axes = [c for c in names[:at_status] if c not in ("case", "seed")]
    metrics = [c for c in names[at_status + 1:] if c]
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
        for c in axes:
            row[c] = (r[c] or None) if c in text_axes else _number(r[c])
        for c in metrics:
            row[c] = _number(r[c])
        rows.append(row)
    return Cases(path, names, rows, axes, metrics, text_axes)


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


def sweep_counts(cases, sweep):
    """How many cases there are and how they ended: sweep.json's counts, else those of
    cases.csv (a sweep that stopped before writing them)."""
    by_status = collections.Counter(r["status"] for r in cases.rows)
    failures = sweep.get("failures")
    if isinstance(failures, dict):
        failures = {str(k): _int(v, 0) for k, v in failures.items()}
        failures = {k: failures[k] for k in _status_order(set(failures))}
    else:
        failures = {k: by_status.get(k, 0) for k in FAILURE_KINDS}
        failures.update({k: v for k, v in by_status.items() if k != OK and k not in failures})
    finished = _int(sweep.get("finished"), len(cases.rows))
    total = _int(sweep.get("cases"), finished)
    complete = sweep.get("complete")
    if not isinstance(complete, bool):
        complete = finished >= total
    return {"cases": total, "finished": finished, "complete": complete,
            "ok": _int(sweep.get("ok"), by_status.get(OK, 0)), "failures": failures}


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
    grid = [a for a in axes if a["kind"] == "grid" and a["values"]]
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


# -- figures ---------------------------------------------------------------------------
def _slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").lower() or "axis"


def _tick(v):
    """A grid value as a tick label: text as written, numbers short."""
    if isinstance(v, str) or _number(v) is None:
        return str(v)
    return f"{_number(v):g}"


def _wide(values):
    """True when positive values span more than LOG_DECADES decades (a log axis)."""
    values = [v for v in values if _finite(v)]
    if not values or min(values) <= 0:
        return False
    return math.log10(max(values) / min(values)) > LOG_DECADES


def _style(status):
    return OK_STYLE if status == OK else STATUS_STYLES.get(status, OTHER_STYLE)


def _status_order(statuses):
    known = [OK] + list(FAILURE_KINDS)
    return [s for s in known if s in statuses] + sorted(s for s in statuses
                                                        if s not in known)


def _panels(n):
    ncols = min(4, max(1, n))
    return ncols, max(1, math.ceil(n / ncols))


def _note(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
            color="#555555", fontsize=8.5, style="italic")
    ax.set_xticks([])
    ax.set_yticks([])


def _view(core, extra):
    """(bottom, top, log) of a metric's panel: the range of `core` (the ok cases' values)
    widened to the values in `extra` (the failed cases') that lie near it, so that one
    diverged case does not flatten the others; None without values."""
    if not core:
        return None
    positive = min(core) > 0
    scale = math.log10 if positive else (lambda v: v)
    a, b = scale(min(core)), scale(max(core))
    reach = 1.5 * max(b - a, 1.0 if positive else 0.5 * (abs(a) + abs(b)) or 1.0)
    near = [v for v in extra if (v > 0 or not positive) and a - reach <= scale(v) <= b + reach]
    values = core + near
    lo, hi = min(values), max(values)
    log = _wide(values)
    if log:
        pad = 0.06 * (math.log10(hi) - math.log10(lo))
        return lo / 10.0 ** pad, hi * 10.0 ** pad, True
    pad = 0.06 * (hi - lo) if hi > lo else (0.1 * abs(hi) or 0.5)
    return lo - pad, hi + pad, False


def _dodge(axis, statuses, log_x):
    """x offset per status on a grid axis, so that the kinds drawn at one grid value sit
    side by side instead of on top of each other (0 elsewhere)."""
    if axis["kind"] != "grid" or len(statuses) < 2:
        return {s: (lambda x: x) for s in statuses}
    values = sorted({v for v in (_number(v) for v in axis["values"]) if v is not None
                     and (v > 0 or not log_x)})
    scale = (lambda v: math.log10(v)) if log_x else (lambda v: v)
    gaps = [scale(b) - scale(a) for a, b in zip(values, values[1:]) if b > a]
    gap = min(gaps) if gaps else (0.1 if log_x else 0.2 * (abs(values[0]) if values and
                                                           values[0] else 1.0))
    step = 0.32 * gap / (len(statuses) - 1)
    shifts = {}
    for k, s in enumerate(statuses):
        d = (k - 0.5 * (len(statuses) - 1)) * step
        shifts[s] = (lambda x, d=d: x * 10.0 ** d) if log_x else (lambda x, d=d: x + d)
    return shifts


def _axis_figure(cases, axis, metrics, out_dir, title, stem, save):
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle
    from matplotlib.ticker import MaxNLocator, NullFormatter

    column = axis["column"]
    ncols, nrows = _panels(len(metrics))
    fig = Figure(figsize=(2.9 * ncols + 0.3, 2.25 * nrows + 1.0))
    panels = fig.subplots(nrows, ncols, squeeze=False, sharex=True)
    rows = [r for r in cases.rows if _finite(r.get(column))]
    log_x = _wide([r[column] for r in rows])
    present = collections.Counter(r["status"] for r in rows)
    statuses = _status_order(set(present))
    shift = _dodge(axis, statuses, log_x)
    grid_ticks = [v for v in axis["values"] if _finite(_number(v))] \
        if axis["kind"] == "grid" and len(axis["values"]) <= 8 else None
    strip = any(not _finite(r.get(name)) for r in rows for name, _ in metrics)
    framed = False
    for k, (name, meta) in enumerate(metrics):
        ax = panels[k // ncols][k % ncols]
        ax.set_title(_label(name, meta.get("unit")), pad=17 if strip else 6)
        if not rows:
            _note(ax, "no case has a value of this axis")
            continue
        core = [r[name] for r in rows if r["status"] == OK and _finite(r.get(name))]
        others = [r[name] for r in rows if r["status"] != OK and _finite(r.get(name))]
        view = _view(core or others, others if core else [])
        if view and view[2]:
            ax.set_yscale("log")
        if view:
            ax.set_ylim(view[0], view[1])
        missing, beyond = [], []
        for status in statuses:
            style = _style(status)
            filled = status == OK
            mine = [r for r in rows if r["status"] == status]
            at = []
            for r in mine:
                x, v = shift[status](r[column]), r.get(name)
                if not _finite(v):
                    missing.append((status, x))
                elif view and not view[0] <= v <= view[1]:
                    beyond.append((status, x, 1.0 if v > view[1] else 0.0))
                else:
                    at.append((x, v))
            if at:
                ax.plot([p[0] for p in at], [p[1] for p in at], ls="none",
                        marker=style["marker"], ms=4.5 if filled else 5.5,
                        color=style["color"], alpha=0.75 if filled else 0.9,
                        mfc=style["color"] if filled else "none", mew=1.0, zorder=3)
        if log_x:
            ax.set_xscale("log")
        if grid_ticks:
            ax.set_xticks([_number(v) for v in grid_ticks])
            ax.set_xticklabels([_tick(v) for v in grid_ticks])
            ax.xaxis.set_minor_formatter(NullFormatter())
        elif not log_x:
            ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
        if not view:
            ax.text(0.5, 0.5, "no finite value", transform=ax.transAxes, ha="center",
                    va="center", color="#555555", fontsize=8.5, style="italic")
            ax.set_yticks([])
        # Far beyond the scale of the ok cases: on the frame (top or bottom), so that the
        # ok cases keep a readable scale. No finite value: in a grey strip above the
        # frame. Either way the case is seen, with its kind.
        if missing:
            ax.add_patch(Rectangle((0.0, 1.0), 1.0, 0.12, transform=ax.transAxes,
                                   facecolor="#ececec", edgecolor="none", zorder=0,
                                   clip_on=False))
        for status in statuses:
            style = _style(status)
            filled = status == OK
            marks = [(x, 1.06) for s, x in missing if s == status] + \
                [(x, y) for s, x, y in beyond if s == status]
            if marks:
                ax.plot([m[0] for m in marks], [m[1] for m in marks], ls="none",
                        marker=style["marker"], ms=5.5, color=style["color"],
                        mfc=style["color"] if filled else "none", mew=1.0, clip_on=False,
                        transform=ax.get_xaxis_transform(), zorder=4)
        framed = framed or bool(beyond)
    for k in range(len(metrics), nrows * ncols):
        panels[k // ncols][k % ncols].set_visible(False)
    for c in range(min(ncols, len(metrics))):  # x label under the lowest panel of a column
        last = max(k for k in range(len(metrics)) if k % ncols == c)
        panels[last // ncols][c].set_xlabel(_label(column, axis["unit"]))
        panels[last // ncols][c].xaxis.set_tick_params(labelbottom=True)
    handles = []
    for status in statuses:
        style = _style(status)
        filled = status == OK
        handles.append(Line2D([], [], ls="none", marker=style["marker"], color=style["color"],
                              mfc=style["color"] if filled else "none", ms=6,
                              label=f"{status} ({present[status]})"))
    height = fig.get_figheight()
    fig.suptitle(f"{title}: metrics against {column}", fontsize=10)
    if handles:
        fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 6),
                   frameon=False, bbox_to_anchor=(0.5, 1 - 0.28 / height))
    notes = []
    if strip:
        notes.append("grey strip above a panel: no finite value (e.g. never settled)")
    if framed:
        notes.append("on a panel's frame: failed cases far beyond the scale of the ok ones")
    if len(statuses) > 1 and axis["kind"] == "grid":
        notes.append("outcomes drawn side by side around each grid value")
    if notes:
        fig.text(0.5, 0.01, "; ".join(notes), ha="center", va="bottom", color="#555555",
                 fontsize=7.5, style="italic")
    fig.tight_layout(rect=(0, 0.28 / height if notes else 0, 1, 1 - 0.3 / height))
    return save(fig, out_dir, stem)


def _histograms(cases, metrics, out_dir, title, save):
    import numpy as np
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    ok = cases.ok()
    ncols, nrows = _panels(len(metrics))
    fig = Figure(figsize=(2.9 * ncols + 0.3, 2.15 * nrows + 0.6))
    panels = fig.subplots(nrows, ncols, squeeze=False)
    for k, (name, meta) in enumerate(metrics):
        ax = panels[k // ncols][k % ncols]
        ax.set_title(_label(name, meta.get("unit")), loc="left")
        values = [r[name] for r in ok if _finite(r.get(name))]
        if not values:
            _note(ax, "no ok case has a value")
            continue
        lo, hi = min(values), max(values)
        bins = int(min(30, max(6, math.sqrt(len(values)) * 2)))
        if _wide(values):
            edges = np.geomspace(lo, hi, bins + 1)
            ax.set_xscale("log")
        else:
            if hi > lo:
                edges = np.linspace(lo, hi, bins + 1)
            else:
                pad = 0.5 if lo == 0 else 0.05 * abs(lo)
                edges = np.linspace(lo - pad, hi + pad, 4)
            ax.xaxis.set_major_locator(MaxNLocator(nbins=4))
        ax.hist(values, bins=edges, color=OK_STYLE["color"], alpha=0.8, edgecolor="white",
                linewidth=0.5)
        median = statistics.median(values) + 0.0  # no "-0"
        ax.axvline(median, color="#333333", lw=1.0, ls="--")
        ax.set_title(f"n = {len(values)}, median {median:.3g}", loc="right", fontsize=7.5,
                     color="#555555")
        ax.yaxis.set_major_locator(MaxNLocator(nbins=4, integer=True))
        ax.set_ylabel("cases")
    for k in range(len(metrics), nrows * ncols):
        panels[k // ncols][k % ncols].set_visible(False)
    fig.suptitle(f"{title}: metrics over the {len(ok)} ok case{'s' if len(ok) != 1 else ''}"
                 " (dashed: median)", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "metric_histograms")


def _text_color(rgba):
    r, g, b = rgba[:3]
    return "white" if 0.299 * r + 0.587 * g + 0.114 * b < 0.5 else "#111111"


def _map(grid, values, axes, out_dir, title, stem, save, what, kind):
    """One cell per grid point; `values` [i][j] (None: nothing to show there)."""
    import numpy as np
    import matplotlib
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.figure import Figure

    xs, ys = grid.values
    nx, ny = len(xs), len(ys)
    data = np.array([[np.nan if values[i][j] is None else values[i][j] for i in range(nx)]
                     for j in range(ny)], dtype=float)  # rows along y
    fig = Figure(figsize=(min(13.0, max(5.0, 2.4 + 0.62 * nx)),
                          min(10.0, max(3.6, 1.8 + 0.46 * ny))))
    ax = fig.subplots(1, 1)
    if kind == "fraction":
        cmap = matplotlib.colormaps["RdYlGn"].copy()
        norm = Normalize(vmin=0.0, vmax=1.0)
    else:
        cmap = matplotlib.colormaps["viridis"].copy()
        finite = data[np.isfinite(data)]
        positive = finite[finite > 0]
        if len(positive):
            lo, hi = float(positive.min()), float(positive.max())
            if hi <= lo:
                lo, hi = lo / 2.0, hi * 2.0
            norm = LogNorm(vmin=lo, vmax=hi)
            data = np.where(np.isfinite(data) & (data <= 0), lo, data)
        else:
            lo = float(finite.min()) if len(finite) else 0.0
            hi = float(finite.max()) if len(finite) else 1.0
            norm = Normalize(vmin=lo, vmax=hi if hi > lo else lo + 1.0)
    cmap.set_bad("#e4e4e4")
    image = ax.imshow(np.ma.masked_invalid(data), origin="lower", cmap=cmap, norm=norm,
                      aspect="auto", interpolation="nearest")
    bar = fig.colorbar(image, ax=ax, fraction=0.05, pad=0.02)
    bar.set_label(what)
    if kind == "fraction":
        bar.set_ticks([0, 0.25, 0.5, 0.75, 1.0])
        bar.set_ticklabels(["0 %", "25 %", "50 %", "75 %", "100 %"])
    ax.set_xticks(range(nx))
    ax.set_yticks(range(ny))
    ax.set_xticklabels([_tick(v) for v in xs], rotation=45 if nx > 8 else 0,
                       ha="right" if nx > 8 else "center")
    ax.set_yticklabels([_tick(v) for v in ys])
    ax.set_xticks(np.arange(-0.5, nx, 1.0), minor=True)
    ax.set_yticks(np.arange(-0.5, ny, 1.0), minor=True)
    ax.grid(False, which="major")
    ax.grid(True, which="minor", color="white", lw=1.5, alpha=1.0)
    ax.tick_params(which="minor", length=0)
    ax.tick_params(which="major", length=0)
    for side in ("top", "right", "bottom", "left"):
        ax.spines[side].set_visible(False)
    meta = {a["column"]: a for a in axes}
    ax.set_xlabel(_label(grid.columns[0], meta.get(grid.columns[0], {}).get("unit")))
    ax.set_ylabel(_label(grid.columns[1], meta.get(grid.columns[1], {}).get("unit")))
    if nx * ny <= MAX_ANNOTATED_CELLS:
        size = 8.5 if nx * ny <= 64 else 6.5
        for i in range(nx):
            for j in range(ny):
                total = grid.total[i][j]
                v = values[i][j]
                if v is None:
                    text = "no case" if not total else "no ok case" if nx * ny <= 64 else "–"
                    color = "#777777"
                else:
                    color = _text_color(cmap(norm(data[j, i])))
                    text = f"{100.0 * v:.0f}%" if kind == "fraction" else f"{v:.2g}"
                    if kind == "fraction" and nx * ny <= 64:
                        text += f"\n{grid.ok[i][j]}/{total}"
                ax.text(i, j, text, ha="center", va="center", fontsize=size, color=color)
    counts = sorted({n for line in grid.total for n in line if n})
    if not counts:
        sub = "no case finished"
    else:
        sub = (f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}–{counts[-1]}") + (
            " cases per point" if counts[-1] != 1 else " case per point")
        if grid.others:
            sub += ", over " + ", ".join(grid.others)
    ax.set_title(f"{title}: {what}\n({sub})", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, stem)


def make_sweep_figures(cases, sweep, out_dir, title):
    """Write the sweep's figures into out_dir; return [(stem, label, [paths])]."""
    import matplotlib

    matplotlib.use("Agg")
    from .figures import STYLE, _save

    os.makedirs(out_dir, exist_ok=True)
    axes = sweep_axes(cases, sweep)
    meta = metric_meta(sweep)
    metrics = [(m, meta.get(m, {})) for m in cases.metrics]
    made = []
    with matplotlib.rc_context(STYLE):
        grid = success_grid(cases, sweep)
        if grid is not None and any(any(line) for line in grid.total):
            paths = _map(grid, grid.fraction, axes, out_dir, title, "success_map", _save,
                         "fraction of cases ok", "fraction")
            made.append(("success_map", "success map", paths))
            if "final_e_y" in cases.metrics:
                medians = median_grid(grid, "final_e_y")
                if any(v is not None for line in medians for v in line):
                    unit = meta.get("final_e_y", {}).get("unit")
                    paths = _map(grid, medians, axes, out_dir, title, "final_e_y_map", _save,
                                 "median " + _label("final_e_y", unit) + " of ok cases",
                                 "median")
                    made.append(("final_e_y_map", "median final_e_y", paths))
        if metrics:
            stems = set()
            for axis in axes:
                if not axis["numeric"] or not axis["in_cases"]:
                    continue
                stem = "metrics_vs_" + _slug(axis["column"])
                while stem in stems:
                    stem += "_"
                stems.add(stem)
                paths = _axis_figure(cases, axis, metrics, out_dir, title, stem, _save)
                made.append((stem, f"metrics against {axis['column']}", paths))
            if cases.ok():
                paths = _histograms(cases, metrics, out_dir, title, _save)
                made.append(("metric_histograms", "metric histograms", paths))
    return made


# -- page ------------------------------------------------------------------------------
PAGE_CSS = """
table.kv { width: auto; } table.kv th { width: 160px; }
table.kv td, table.kv th { padding: 6px 12px; }
.banner { border: 1px solid var(--warn); color: var(--warn); border-radius: 6px;
  padding: 8px 12px; margin: 0 0 12px; display: inline-block; }
.kinds span { margin-right: 10px; white-space: nowrap; } .zero { color: var(--muted); }
.plots { display: flex; flex-wrap: wrap; gap: 18px; }
figure.plot { margin: 0; max-width: 100%; }
figure.plot.map { max-width: calc(50% - 9px); min-width: 420px; }
figure.plot img { max-width: 100%; max-height: 720px; background: #fff; border-radius: 4px;
  display: block; }
figure.plot figcaption { color: var(--muted); font-size: 12.5px; margin-top: 4px; }
figure.plot figcaption a { margin-left: 6px; }
td.msg { color: var(--muted); max-width: 560px; }
"""


def _fmt(v, digits=4):
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)  # seeds: every digit of a uint64
    x = _number(v) if not isinstance(v, str) else None
    if x is None:
        return "–" if v is None or v == "" else str(v)
    if not math.isfinite(x):
        return str(x)
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f"{x:.{digits}g}"


def _describe_distribution(d):
    """sweep.json's distribution of a random axis, as a short phrase."""
    if isinstance(d, dict):
        parts = []
        for k, v in d.items():
            if isinstance(v, dict):
                inner = ", ".join(f"{ik} {_fmt(iv)}" for ik, iv in v.items())
                parts.append(f"{k}({inner})")
            elif isinstance(v, list):
                parts.append(f"{k} [{', '.join(_fmt(x) for x in v)}]")
            else:
                parts.append(f"{k} {_fmt(v)}")
        return ", ".join(parts)
    return "" if d is None else str(d)


def _seconds(v):
    x = _number(v)
    return "–" if x is None else f"{x:.3g} s" if x < 100 else f"{x:.0f} s"


def _failed_cases(cases, sweep):
    """[(case, status, row or None, message)] in case order: every case of cases.csv that
    did not end ok, with sweep.json's message for it."""
    messages = {}
    statuses = {}
    listed = sweep.get("failed_cases") if isinstance(sweep.get("failed_cases"), list) else []
    for f in listed:
        if isinstance(f, dict) and _int(f.get("case")) is not None:
            messages[f["case"]] = str(f.get("message") or "")
            statuses[f["case"]] = str(f.get("status") or "")
    rows = {r["case"]: r for r in cases.rows if r["status"] != OK}
    out = [(c, r["status"], r, messages.get(c, "")) for c, r in rows.items()]
    out += [(c, statuses[c] or "failed", None, messages[c]) for c in messages if c not in rows]
    return sorted(out, key=lambda item: item[0])


def render_page(sweep_dir, cases, sweep, figures, figures_note=None):
    """report.html as text; `figures` [(stem, label, [paths])] relative to figures/."""
    from .index import CSS

    esc = html.escape
    name = sweep_name(sweep_dir, sweep)
    counts = sweep_counts(cases, sweep)
    axes = sweep_axes(cases, sweep)
    meta = metric_meta(sweep)

    kinds = [f'<span class="{"badge bad" if n else "zero"}">{esc(kind)} {n}</span>'
             for kind, n in counts["failures"].items()]
    failed_total = sum(counts["failures"].values())
    summary = [("cases", f"{counts['cases']}" + (
        "" if counts["complete"] else f" (incomplete: {counts['finished']} finished)")),
               ("ok", f"{counts['ok']} of {counts['finished']}"),
               ("failed", f'{failed_total} <span class="kinds">{" ".join(kinds)}</span>')]
    samples = _samples(sweep)

    def put(label, value):
        if value not in (None, ""):
            summary.append((label, esc(str(value))))

    put("samples per point", samples if "samples" in sweep else None)
    put("wall time", _seconds(sweep["wall_seconds"]) if "wall_seconds" in sweep else None)
    put("time in cases", _seconds(sweep["case_seconds"]) if "case_seconds" in sweep else None)
    put("jobs", sweep.get("jobs"))
    put("seed", sweep.get("seed"))
    put("base scenario", sweep.get("base"))
    put("sweep file", sweep.get("sweep_file"))
    put("hash", sweep.get("hash"))
    put("multilift", sweep.get("multilift_version"))
    settling = sweep.get("settling")
    if isinstance(settling, dict) and _number(settling.get("fraction")) is not None:
        put("settled when", f"|e_y| stays below {_fmt(settling['fraction'])} of its initial "
                            "value")
    body = []
    if not counts["complete"]:
        body.append(f'<p class="banner">incomplete: {counts["finished"]} of '
                    f'{counts["cases"]} cases</p>')
    body.append("<h2>summary</h2><table class=\"kv\"><tbody>" + "".join(
        f"<tr><th>{esc(k)}</th><td>{v}</td></tr>" for k, v in summary) + "</tbody></table>")

    # axes
    if axes:
        rows = []
        for a in axes:
            if a["kind"] == "random":
                spec = esc(_describe_distribution(a["distribution"]))
            else:
                values = [_fmt(v) for v in a["values"][:MAX_LISTED_VALUES]]
                if len(a["values"]) > MAX_LISTED_VALUES:
                    values.append(f"… ({len(a['values'])} values)")
                spec = esc(", ".join(values))
            seen = [r[a["column"]] for r in cases.rows if a["in_cases"]]
            seen = [v for v in seen if v is not None]
            if not a["in_cases"]:
                observed = '<span class="empty">not in cases.csv</span>'
            elif a["numeric"] and any(_finite(v) for v in seen):
                fin = [v for v in seen if _finite(v)]
                observed = esc(f"{_fmt(min(fin))} … {_fmt(max(fin))}")
            else:
                observed = esc(f"{len(_distinct(seen, False))} distinct")
            rows.append(f"<tr><td>{esc(a['column'])}</td><td>{esc(a['kind'] or '–')}</td>"
                        f"<td>{spec}</td><td>{esc(a['unit'] or '')}</td>"
                        f'<td class="num">{observed}</td></tr>')
        body.append("<h2>axes</h2><table><thead><tr><th>column</th><th>kind</th>"
                    "<th>values or distribution</th><th>unit</th><th>in the cases</th></tr>"
                    "</thead><tbody>" + "".join(rows) + "</tbody></table>")
    else:
        body.append('<h2>axes</h2><p class="empty">Nothing varied: every case runs the base '
                    "scenario (with its own seed).</p>")

    # metrics over ok cases
    if cases.metrics:
        ok = cases.ok()
        rows = []
        for m in cases.metrics:
            info = meta.get(m, {})
            values = [r[m] for r in ok if _finite(r.get(m))]
            stats = [min(values), statistics.median(values), max(values)] if values else []
            cells = "".join(f'<td class="num">{esc(_fmt(v))}</td>' for v in stats) or \
                '<td class="num">–</td>' * 3
            rows.append(f"<tr><td>{esc(m)}</td><td>{esc(info.get('unit') or '')}</td>"
                        f'<td class="num">{len(values)}</td>{cells}'
                        f'<td class="msg">{esc(info.get("meaning") or "")}</td></tr>')
        body.append(f"<h2>metrics over the {len(ok)} ok case{'s' if len(ok) != 1 else ''}"
                    "</h2><table><thead><tr><th>metric</th><th>unit</th><th>with a value</th>"
                    "<th>min</th><th>median</th><th>max</th><th>meaning</th></tr></thead>"
                    "<tbody>" + "".join(rows) + "</tbody></table>")

    # figures
    body.append("<h2>figures</h2>")
    if figures:
        items = []
        for stem, label, paths in figures:
            files = {os.path.splitext(p)[1][1:]: f"{FIGURES}/{os.path.basename(p)}"
                     for p in paths}
            main_link = files.get("png") or files.get("svg")
            links = " ".join(f'<a href="{esc(p)}">{esc(ext.upper())}</a>'
                             for ext, p in files.items())
            cls = "plot map" if stem.endswith("_map") else "plot"
            items.append(f'<figure class="{cls}"><a href="{esc(files.get("svg", main_link))}">'
                         f'<img src="{esc(main_link)}" alt="{esc(label)}" loading="lazy"></a>'
                         f"<figcaption>{esc(label)}{links}</figcaption></figure>")
        body.append('<div class="plots">' + "".join(items) + "</div>")
    else:
        body.append(f'<p class="empty">{esc(figures_note or "No figures.")}</p>')

    # failed cases
    failed = _failed_cases(cases, sweep)
    body.append("<h2>failed cases</h2>")
    if failed:
        shown_axes = [a["column"] for a in axes if a["in_cases"]]
        head = "".join(f"<th>{esc(c)}</th>" for c in shown_axes)
        rows = []
        for case, status, row, message in failed[:MAX_FAILED_ROWS]:
            values = "".join(f'<td class="num">{esc(_fmt(row.get(c)) if row else "–")}</td>'
                             for c in shown_axes)
            seed = esc(_fmt(row.get("seed"))) if row else "–"
            rows.append(f'<tr><td class="num">{case}</td>'
                        f'<td><span class="badge bad">{esc(status)}</span></td>'
                        f'<td class="num">{seed}</td>{values}'
                        f'<td class="msg">{esc(message)}</td></tr>')
        more = (f'<p class="sub">the first {MAX_FAILED_ROWS} of {len(failed)}; every case is '
                f'in <a href="{CASES}">{CASES}</a></p>' if len(failed) > MAX_FAILED_ROWS
                else "")
        body.append("<table><thead><tr><th>case</th><th>status</th><th>seed</th>" + head
                    + "<th>message</th></tr></thead><tbody>" + "".join(rows)
                    + "</tbody></table>" + more)
    else:
        body.append('<p class="empty">None.</p>')

    body.append(f'<h2>data</h2><p><a href="{CASES}">{CASES}</a> (one row per case) · '
                f'<a href="{SWEEP}">{SWEEP}</a> (the sweep, its axes and counts)</p>')

    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    sub = [f"{counts['cases']} case{'s' if counts['cases'] != 1 else ''}",
           f"{counts['ok']} ok"]
    if isinstance(sweep.get("base"), str):
        sub.insert(0, "sweep of " + sweep["base"])
    sub.append(f"updated {stamp}")
    return ("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{esc(name)} · multilift sweep</title><style>{CSS}{PAGE_CSS}</style>"
            f"</head><body><header><h1>{esc(name)}</h1>"
            f"<p>{esc(' · '.join(sub))}</p></header>"
            f"<main>{''.join(body)}</main></body></html>\n")


def _have_matplotlib():
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError:
        return False
    return True


def write_sweep_report(sweep_dir, figures=True):
    """Write SWEEP_DIR/figures/* and SWEEP_DIR/report.html; return the written paths.

    Without matplotlib (or with figures=False) the page is written with its tables
    alone, and says why there are no figures.
    """
    cases, sweep = read_sweep_dir(sweep_dir)
    title = sweep_name(sweep_dir, sweep)
    made, note = [], None
    if not figures:
        note = "Figures were not made for this page."
    elif not _have_matplotlib():
        note = "No figures: python3-matplotlib is not installed."
    else:
        made = make_sweep_figures(cases, sweep, os.path.join(sweep_dir, FIGURES), title)
        if not made:
            note = "Nothing to draw: no numeric axis, no metric and no grid."
    out = os.path.join(sweep_dir, REPORT)
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(render_page(sweep_dir, cases, sweep, made, note))
    os.replace(tmp, out)
    return [p for _, _, paths in made for p in paths] + [out]


def report_sweep(sweep_dir, figures=True, quiet=False):
    """The sweep's figures and page; returns an exit status (see module doc). Progress
    notes go to stderr, so that stdout stays free for the caller; `quiet` drops them."""
    def info(message):
        if not quiet:
            print(message, file=sys.stderr)

    status = EXIT_OK
    if figures and not _have_matplotlib():
        print(NO_MATPLOTLIB, file=sys.stderr)
        status = EXIT_NO_MATPLOTLIB
    try:
        paths = write_sweep_report(sweep_dir, figures=figures)
    except SweepError as exc:
        print(f"multilift: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:
        print(f"multilift: report of sweep {sweep_dir} failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    figures_written = len(paths) - 1
    if figures_written:
        info(f"multilift: sweep figures: {os.path.join(sweep_dir, FIGURES)}/ "
              f"({figures_written} files)")
    info(f"multilift: sweep report: {paths[-1]}")
    return status


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m multilift.sweep_report",
        description="Figures (PNG, SVG) and a self-contained page (report.html) for a "
                    "folder written by `multilift sweep`.")
    parser.add_argument("sweep_dir", metavar="SWEEP_DIR",
                        help="folder with cases.csv and sweep.json")
    parser.add_argument("--no-figures", action="store_true",
                        help="write report.html with the tables alone")
    parser.add_argument("--quiet", action="store_true",
                        help="print only warnings and errors")
    args = parser.parse_args(argv)
    return report_sweep(args.sweep_dir, figures=not args.no_figures, quiet=args.quiet)


if __name__ == "__main__":
    sys.exit(main())
