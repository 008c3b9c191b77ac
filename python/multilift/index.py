"""results/index.html: one page linking every run's replay and figures.

    write_index(results_dir) -> path of RESULTS_DIR/index.html

A run is any folder below RESULTS_DIR (up to three levels deep) holding trajectory.csv.
A sweep (`multilift sweep`, e.g. RESULTS_DIR/sweeps/<name>/) is a folder holding
sweep.json; sweeps are listed in a section of their own, linking their report.html,
and the folders inside a sweep are not listed as runs (a sweep may keep one per case).
The page is static HTML with relative links, so it opens offline by double-click.
A run whose links are cables (summary.json "cables") says under its name how many times
a link went slack.
The status column badges how the run's flight ended (summary.json "outcome", read by
runio.summary_outcome: completed, lost, crashed or failed, each in its colour), with the
reason and time in the badge's tooltip and under it; the header counts the runs of each.

runio (and with it numpy) is imported where runs are read, not with this module: the
sweep report shares this page's style and is written even where numpy is missing.
"""

from __future__ import annotations

import datetime
import functools
import html
import math
import os
import urllib.parse

from ._whole_file import write_whole

MAX_DEPTH = 3
SWEEP = "sweep.json"  # sweep_read.SWEEP; sweep_page.py imports this module for the style


def _walk(results_dir):
    """(runs, sweeps) below results_dir, each sorted by relative path."""
    from .runio import TRAJECTORY

    runs, sweeps = [], []
    root = os.path.abspath(results_dir)
    for dirpath, dirnames, filenames in os.walk(root):
        depth = os.path.relpath(dirpath, root).count(os.sep) + (dirpath != root)
        if depth >= MAX_DEPTH:
            dirnames[:] = []
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        if dirpath == root:
            continue
        if SWEEP in filenames:
            sweeps.append(dirpath)
            dirnames[:] = []
        elif TRAJECTORY in filenames:
            runs.append(dirpath)
    order = functools.partial(os.path.relpath, start=root)
    return sorted(runs, key=order), sorted(sweeps, key=order)


def find_runs(results_dir):
    """Run folders below results_dir (sorted by relative path)."""
    return _walk(results_dir)[0]


def find_sweeps(results_dir):
    """Sweep folders (holding sweep.json) below results_dir, sorted by relative path."""
    return _walk(results_dir)[1]


def _fmt(v, unit="", digits=3):
    if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
        return "–"
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        text = f"{v:.2e}"
    else:
        text = f"{v:.{digits}f}"
    return text + (f" {unit}" if unit else "")


def run_entry(root, run_dir):
    """Facts about one run for the index (tolerant of missing files and keys)."""
    from .runio import (FIGURE_FILES, OPTIONAL_FIGURE_FILES, SUMMARY, TRAJECTORY,
                        cable_summary, final_errors_from_row, last_row, read_summary,
                        row_schema, slack_event_count, summary_outcome,
                        summary_warnings)

    rel = os.path.relpath(run_dir, root).replace(os.sep, "/")
    entry = {"rel": rel, "problem": None}
    try:
        summary = read_summary(os.path.join(run_dir, SUMMARY))
    except Exception as exc:  # a broken summary must not hide the other runs
        summary = {}
        entry["problem"] = str(exc)
    scenario = summary.get("scenario") if isinstance(summary.get("scenario"), dict) else {}
    name = scenario.get("name") if isinstance(scenario.get("name"), str) else None
    entry["name"] = name or os.path.basename(run_dir)
    entry["status"] = summary.get("status") if isinstance(summary.get("status"), str) \
        else "unknown"
    # A summary with no status at all (missing, unreadable) says nothing of the flight.
    entry["outcome"] = summary_outcome(summary) if entry["status"] != "unknown" else \
        {"result": "unknown", "reason": "", "t": None}
    controller = scenario.get("controller")
    entry["controller"] = controller.get("type") if isinstance(controller, dict) else None
    entry["wall"] = summary.get("wall_seconds")
    entry["warnings"] = summary_warnings(summary)
    # None: no cables in this run (or written before they existed)
    entry["slack_events"] = slack_event_count(summary)
    cables = cable_summary(summary)
    times = [v["slack_time"] for v in cables["links"].values()] if cables else []
    entry["slack_time"] = sum(times) if times and all(x is not None for x in times) else None
    try:
        row = last_row(os.path.join(run_dir, TRAJECTORY))
    except (OSError, UnicodeDecodeError) as exc:
        row = {}
        entry["problem"] = str(exc)
    schema, n = row_schema(summary, row) if row else (None, None)
    if not n and isinstance(scenario.get("vehicles"), list):
        n = len(scenario["vehicles"])
    entry["n"] = n or 0
    errors = final_errors_from_row(row, schema, entry["n"]) if schema is not None else {}
    entry["t_final"] = summary.get("t_final", errors.get("t_final"))
    entry["errors"] = errors
    entry["replay"] = f"{rel}/replay.html" if os.path.exists(
        os.path.join(run_dir, "replay.html")) else None
    figs = []
    for stem, label in FIGURE_FILES + OPTIONAL_FIGURE_FILES:
        fmts = [ext for ext in ("png", "svg")
                if os.path.exists(os.path.join(run_dir, "figures", f"{stem}.{ext}"))]
        if fmts:
            figs.append((label, {ext: f"{rel}/figures/{stem}.{ext}" for ext in fmts}))
    entry["figures"] = figs
    entry["thumb"] = figs[0][1].get("png") if figs and figs[0][1].get("png") else None
    return entry


def _url(path):
    """A relative path as a link: percent-encoded (a folder named run#1 or 50% is a path,
    not a fragment or an escape), then escaped for the attribute."""
    return html.escape(urllib.parse.quote(path, safe="/"))


def sweep_entry(root, sweep_dir):
    """Facts about one sweep for the index: its name and how its cases ended."""
    from . import sweep_read

    rel = os.path.relpath(sweep_dir, root).replace(os.sep, "/")
    entry = {"rel": rel, "name": os.path.basename(sweep_dir), "problem": None,
             "base": None, "wall": None, "counts": None}
    try:
        cases, sweep = sweep_read.read_sweep_dir(sweep_dir)
    except Exception as exc:  # a broken sweep must not hide the other entries
        entry["problem"] = str(exc)
    else:
        entry["name"] = sweep_read.sweep_name(sweep_dir, sweep)
        entry["base"] = sweep.get("base") if isinstance(sweep.get("base"), str) else None
        wall = sweep.get("wall_seconds")
        entry["wall"] = wall if isinstance(wall, (int, float)) else None
        entry["counts"] = sweep_read.sweep_counts(cases, sweep)

    def found(*parts):
        return f"{rel}/{'/'.join(parts)}" if os.path.exists(
            os.path.join(sweep_dir, *parts)) else None

    entry["report"] = found(sweep_read.REPORT)
    entry["thumb"] = found(sweep_read.FIGURES, "success_map.png")
    entry["cases_csv"] = found(sweep_read.CASES)
    return entry


CSS = """
:root { --bg:#0f131a; --panel:#161b24; --line:#2a3342; --text:#d9dee7; --muted:#8d97a8;
  --accent:#5b9cff; --ok:#3fb984; --bad:#e5534b; --warn:#e0a43a;
  --lost:#f0883e; --crashed:#e5534b;
  color-scheme: dark;
  font-family: system-ui, -apple-system, "Segoe UI", "DejaVu Sans", Roboto, sans-serif; }
body { margin: 0; background: var(--bg); color: var(--text); font-size: 14px; }
header { padding: 16px 24px; border-bottom: 1px solid var(--line); background: var(--panel); }
h1 { margin: 0; font-size: 20px; font-weight: 600; }
header p { margin: 4px 0 0; color: var(--muted); font-size: 13px; }
main { padding: 16px 24px 40px; }
table { border-collapse: collapse; width: 100%; }
th, td { text-align: left; padding: 10px 12px; border-bottom: 1px solid var(--line);
  vertical-align: middle; }
th { color: var(--muted); font-weight: 500; font-size: 12.5px; white-space: nowrap; }
td.num { font-variant-numeric: tabular-nums; white-space: nowrap; }
a { color: var(--accent); text-decoration: none; } a:hover { text-decoration: underline; }
.name { font-weight: 600; font-size: 15px; }
.sub { color: var(--muted); font-size: 12px; margin-top: 2px; }
.badge { font-size: 11px; padding: 2px 8px; border-radius: 10px; border: 1px solid;
  text-transform: uppercase; letter-spacing: .05em; }
.badge.ok { color: var(--ok); } .badge.bad { color: var(--bad); }
.badge.lost { color: var(--lost); }
/* crashed shares failed's red; filled, so that the two read apart at a glance */
.badge.crashed { color: var(--bg); background: var(--crashed); border-color: var(--crashed); }
.outcome-reason { color: var(--muted); font-size: 12px; margin-top: 4px; max-width: 22em; }
.totals .n { font-weight: 600; }
.totals .completed { color: var(--ok); } .totals .lost { color: var(--lost); }
.totals .crashed, .totals .failed, .totals .unknown { color: var(--bad); }
.thumb img { width: 132px; height: auto; border-radius: 4px; background: #fff;
  display: block; }
.figs a { margin-right: 8px; white-space: nowrap; } .fig { white-space: nowrap; }
.figs .fmt { color: var(--muted); font-size: 12px; }
.empty { color: var(--muted); font-style: italic; }
tr.has-warnings td { border-bottom: none; }
tr.warnings-row td { padding-top: 0; }
.warn-count { color: var(--warn); font-weight: 600; }
.slack-count { color: var(--warn); }
details.warnings summary { cursor: pointer; color: var(--warn); font-size: 12.5px; }
details.warnings ul { margin: 4px 0 2px; padding-left: 20px; color: var(--text); font-size: 12.5px; }
details.warnings li { margin: 2px 0; }
main h2 { font-size: 15px; font-weight: 600; margin: 28px 0 10px; }
main h2:first-child { margin-top: 4px; }
"""


# The badge class of each flight result (index.html and the sweep report).
OUTCOME_BADGES = {"completed": "ok", "lost": "lost", "crashed": "crashed", "failed": "bad"}


def outcome_badge(outcome):
    """The status cell of a run: its result as a badge (the reason and time in its
    tooltip) and, unless it completed, the reason under it."""
    esc = html.escape
    result = outcome.get("result") or "unknown"
    reason = outcome.get("reason") or ""
    t = outcome.get("t")
    at = f"t = {_fmt(t, 's', 3)}" if isinstance(t, (int, float)) else ""
    tip = ": ".join(x for x in (result, reason) if x) + (f" at {at}" if at else "")
    attrs = f'class="badge {OUTCOME_BADGES.get(result, "bad")}" data-result="{esc(result)}"'
    if isinstance(t, (int, float)) and math.isfinite(t):
        attrs += f' data-t="{t!r}"'
    cell = f'<span {attrs} title="{esc(tip)}">{esc(result)}</span>'
    if result != "completed" and (reason or at):
        # the simulator's reasons usually say when already ("... at t = 0.782 s")
        line = reason if "t = " in reason else " · ".join(x for x in (reason, at) if x)
        cell += f'<div class="outcome-reason">{esc(line)}</div>'
    return cell


def outcome_totals(entries):
    """"2 completed, 1 lost" over the runs, results in OUTCOME_RESULTS order first."""
    from .runio import OUTCOME_RESULTS

    counts = {}
    for e in entries:
        r = e["outcome"]["result"]
        counts[r] = counts.get(r, 0) + 1
    order = [r for r in OUTCOME_RESULTS if r in counts] + sorted(
        r for r in counts if r not in OUTCOME_RESULTS)
    return ", ".join(f'<span class="{html.escape(r)}" data-result="{html.escape(r)}">'
                     f'<span class="n">{counts[r]}</span> {html.escape(r)}</span>'
                     for r in order)


def render_sweeps(sweeps):
    """The table of sweeps: how many cases, how many ended ok, how the others failed."""
    esc = html.escape
    rows = []
    for e in sweeps:
        title = esc(e["name"])
        name = f'<a class="name" href="{_url(e["report"])}">{title}</a>' if e["report"] \
            else f'<span class="name">{title}</span>'
        sub = [esc(e["rel"])]
        if e["base"]:
            sub.append("sweep of " + esc(e["base"]))
        if e["problem"]:
            sub.append("problem: " + esc(e["problem"]))
        c = e["counts"]
        if c is None:
            badge, cases, ok, failed = '<span class="badge bad">unreadable</span>', "–", "–", ""
        else:
            badge = ('<span class="badge ok">complete</span>' if c["complete"] else
                     f'<span class="badge bad">incomplete {c["finished"]}/{c["cases"]}</span>')
            cases, ok = c["cases"], c["ok"]
            failed = ", ".join(f"{n} {esc(kind)}" for kind, n in c["failures"].items() if n) \
                or "none"
            # lost and crashed flights beside the failures, in their badges' colours
            ended = [f'<span class="{esc(kind)}" data-result="{esc(kind)}"><span class="n">'
                     f'{n}</span> {esc(kind)}</span>'
                     for kind, n in c.get("ended", {}).items() if n]
            if ended:
                failed += f'<div class="totals">{", ".join(ended)}</div>'
        link = e["report"] or e["thumb"]
        thumb = (f'<a class="thumb" href="{_url(link)}"><img src="{_url(e["thumb"])}" '
                 f'alt="success map of {title}" loading="lazy"></a>' if e["thumb"] else "")
        links = [f'<a href="{_url(e["report"])}">report</a>'] if e["report"] else []
        if e["cases_csv"]:
            links.append(f'<a href="{_url(e["cases_csv"])}">CSV</a>')
        links.append(f'<a href="{_url(e["rel"])}/sweep.json">sweep</a>')
        rows.append(
            f"<tr><td>{thumb}</td>"
            f'<td>{name}<div class="sub">{" · ".join(sub)}</div></td>'
            f"<td>{badge}</td>"
            f'<td class="num">{cases}</td><td class="num">{ok}</td>'
            f"<td>{failed}</td>"
            f'<td class="num">{_fmt(e["wall"], "s", 1)}</td>'
            f'<td class="figs">{" ".join(links)}</td></tr>')
    return ("<table><thead><tr><th></th><th>sweep</th><th>status</th><th>cases</th>"
            "<th>ok</th><th>failed</th><th>wall time</th><th>data</th></tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>")


def render_index(root, entries, sweeps=()):
    esc = html.escape
    rows = []
    for e in entries:
        err = e["errors"]
        title = esc(e["name"])
        name = f'<a class="name" href="{_url(e["replay"])}">{title}</a>' if e["replay"] \
            else f'<span class="name">{title}</span>'
        sub = [esc(e["rel"])]
        if e["controller"]:
            sub.append(esc(e["controller"]))
        if e.get("slack_events") is not None:
            n = e["slack_events"]
            total = f", {_fmt(e['slack_time'], 's', 2)} slack in all" \
                if e.get("slack_time") is not None and n else ""
            sub.append(f'<span class="slack-count" data-slack-events="{n}">{n} slack '
                       f'event{"s" if n != 1 else ""}{total}</span>')
        if e["problem"]:
            sub.append("problem: " + esc(e["problem"]))
        badge = outcome_badge(e["outcome"])
        thumb = (f'<a class="thumb" href="{_url(e["replay"] or e["thumb"])}">'
                 f'<img src="{_url(e["thumb"])}" alt="snapshot of {title}" loading="lazy"></a>'
                 if e["thumb"] else "")
        figs = []
        for label, files in e["figures"]:
            main_link = files.get("png") or files.get("svg")
            alt = " ".join(f'<a class="fmt" href="{_url(p)}">{ext.upper()}</a>'
                           for ext, p in files.items())
            figs.append(f'<span class="fig"><a href="{_url(main_link)}">{esc(label)}</a> '
                        f'{alt}</span>')
        links = [f'<a href="{_url(e["replay"])}">replay</a>'] if e["replay"] else []
        links.append(f'<a href="{_url(e["rel"])}/trajectory.csv">CSV</a>')
        links.append(f'<a href="{_url(e["rel"])}/summary.json">summary</a>')
        warnings = e.get("warnings")
        if warnings is None:  # written before the simulator checked for impossible things
            count = "–"
        elif warnings:
            count = f'<span class="warn-count">{len(warnings)}</span>'
        else:
            count = "0"
        tr = '<tr class="has-warnings">' if warnings else "<tr>"
        rows.append(
            tr
            + f"<td>{thumb}</td>"
            f'<td>{name}<div class="sub">{" · ".join(sub)}</div></td>'
            f"<td>{badge}</td>"
            f'<td class="num">{e["n"] or "–"}</td>'
            f'<td class="num">{_fmt(e["t_final"], "s", 2)}</td>'
            f'<td class="num">{_fmt(err.get("e_y"), "m")}</td>'
            f'<td class="num">{_fmt(err.get("psi_max_deg"), "°", 2)}</td>'
            f'<td class="num">{_fmt(err.get("e_q_max"))}</td>'
            f'<td class="num">{count}</td>'
            f'<td class="figs">{"<br>".join(figs) or "<span class=empty>none</span>"}</td>'
            f'<td class="figs">{" ".join(links)}</td>'
            "</tr>")
        if warnings:
            # Below the row, full width: the lines are sentences, too long for a cell.
            items = "".join(f"<li>{esc(w)}</li>" for w in warnings)
            plural = "s" if len(warnings) != 1 else ""
            rows.append(
                '<tr class="warnings-row"><td></td><td colspan="10">'
                f'<details class="warnings"><summary>{len(warnings)} warning{plural}: '
                "what a real flight could not do, or should be told of (slack cables, "
                f"rotors at a limit)</summary><ul>{items}</ul></details>"
                "</td></tr>")
    body = ("<table><thead><tr><th></th><th>scenario</th><th>status</th><th>vehicles</th>"
            "<th>t final</th><th>final |e_y|</th><th>final max Ψ_i</th>"
            "<th>final max |e_qi|</th><th>warnings</th><th>figures</th><th>data</th></tr>"
            "</thead><tbody>"
            + "".join(rows) + "</tbody></table>") if rows else \
        '<p class="empty">No runs yet: run <code>multilift run SCENARIO.yaml</code>.</p>'
    sweeps = list(sweeps)
    if sweeps:
        body = ("<h2>runs</h2>" + body if entries else "") + "<h2>sweeps</h2>" \
            + render_sweeps(sweeps)
    counted = f"{len(entries)} run{'s' if len(entries) != 1 else ''}"
    if sweeps:
        counted += f" and {len(sweeps)} sweep{'s' if len(sweeps) != 1 else ''}"
    # how the runs' flights ended: "2 completed, 1 lost"
    totals = f' · <span class="totals">{outcome_totals(entries)}</span>' if entries else ""
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    return ("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>multilift results</title><style>{CSS}</style></head><body>"
            "<header><h1>multilift results</h1>"
            f"<p>{counted} in "
            f"{esc(os.path.abspath(root))}{totals} · updated {stamp} · final errors are at the "
            "last logged time (Ψ in degrees, e_q dimensionless)</p></header>"
            f"<main>{body}</main></body></html>\n")


def write_index(results_dir):
    """Write RESULTS_DIR/index.html listing every run and sweep below it; return its path."""
    root = os.path.abspath(results_dir)
    if not os.path.isdir(root):
        raise FileNotFoundError(f"{results_dir}: no such directory")
    runs, sweeps = _walk(root)
    entries = [run_entry(root, d) for d in runs]
    sweep_entries = [sweep_entry(root, d) for d in sweeps]
    out = os.path.join(root, "index.html")
    page = render_index(root, entries, sweep_entries)
    write_whole(out, lambda fh: fh.write(page))
    return out
