"""The figures of a sweep's report (matplotlib, headless), drawn from what sweep_read.py
reads; sweep_report.py lists the files. numpy and matplotlib are imported when a figure
is made, not with this module, so that the page can be written without them.
"""

from __future__ import annotations

import collections
import math
import os
import re
import statistics

from .sweep_read import (OK, _finite, _label, _number, _status_order, metric_meta,
                         median_grid, success_grid, sweep_axes)

# A metric (or an axis) whose positive values span more decades than this is drawn on a
# log scale; fewer read better on a linear one.
LOG_DECADES = 3.0
# Above this many cells a map keeps its colours but drops the numbers written in them.
MAX_ANNOTATED_CELLS = 400

# Marker and colour per outcome; ok cases are the only filled circles.
OK_STYLE = {"marker": "o", "color": "#1f4fbf"}
STATUS_STYLES = {
    "singularity": {"marker": "X", "color": "#d62728"},
    "non-finite": {"marker": "^", "color": "#ff7f0e"},
    "timeout": {"marker": "s", "color": "#9467bd"},
    "invalid": {"marker": "D", "color": "#7f7f7f"},
    # the colours of the results index's badges for these flights (runio.OUTCOME_COLORS)
    "lost": {"marker": "h", "color": "#f0883e"},
    "crashed": {"marker": "v", "color": "#e5534b"},
}
OTHER_STYLE = {"marker": "P", "color": "#8c564b"}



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
    from ._whole_file import remove_stale_temps
    from .figures import STYLE, _save

    os.makedirs(out_dir, exist_ok=True)
    remove_stale_temps(out_dir)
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
