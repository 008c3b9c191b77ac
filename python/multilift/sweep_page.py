"""The page of a sweep's report, report.html: summary, the cases by grid value, axes,
metrics, the figures made by sweep_figures.py and the failed cases, as one
self-contained HTML text (standard library only).
"""

from __future__ import annotations

import datetime
import html
import math
import os
import statistics

from .sweep_read import (CASES, FIGURES, OK, SWEEP, _distinct, _finite, _int, _number,
                         _samples, by_grid_value, metric_meta, sweep_axes, sweep_counts,
                         sweep_name)

MAX_FAILED_ROWS = 50
MAX_LISTED_VALUES = 16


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
table.by-value { width: auto; margin-bottom: 14px; } h3 { font-size: 15px; margin: 16px 0 6px; }
ul.columns { color: var(--muted); font-size: 12.5px; margin: 0 0 8px; padding-left: 20px; }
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


def _badge(status):
    from .index import OUTCOME_BADGES

    return OUTCOME_BADGES.get(status, "bad")


def _outcome_message(row):
    """What cases.csv says of a case's flight ("" when nothing): its outcome column and
    the time."""
    if not row:
        return ""
    text = row.get("outcome") or ""
    t = row.get("outcome_t")
    return " at ".join(x for x in (text, f"t = {_fmt(t)} s" if _finite(t) else "") if x)


def _share(n, total):
    """n of total as a percentage and the count: "67% (2)"; "–" without cases."""
    return f"{100.0 * n / total:.0f}% ({n})" if total else "–"


def _by_value_section(cases, sweep, esc):
    """The "by grid value" section: per grid axis a table with a row per value, and a
    line on each column; "" without a grid axis."""
    tables = by_grid_value(cases, sweep)
    if not tables:
        return ""
    metrics = tables[0].metrics
    unit = {m: metric_meta(sweep).get(m, {}).get("unit") or "" for m in metrics}

    def with_unit(m):
        return f" [{unit[m]}]" if unit[m] else ""

    # (header, explanation, cell of a ValueRow) per column, the metrics' when recorded
    columns = [("value", "the value of the axis, as cases.csv writes it",
                lambda r: r.value),
               ("cases", "the finished cases at that value, over the other axes and the "
                         "samples", lambda r: str(r.cases)),
               ("ok", "the share of those cases that ended ok, and their number",
                lambda r: _share(r.ok, r.cases))]
    if "settling_time" in metrics:
        columns.append(("settled", "the share of the cases with a settling_time (a failed "
                                   "case never settles), and their number",
                        lambda r: _share(r.settled, r.cases)))
    if "final_e_y" in metrics:
        columns.append(("median final_e_y" + with_unit("final_e_y"),
                        "the median of final_e_y over the ok cases",
                        lambda r: _fmt(r.final_e_y_median)))
    if "rms_e_y" in metrics:
        columns.append(("RMS of rms_e_y" + with_unit("rms_e_y"),
                        "the root mean square of rms_e_y over the ok cases",
                        lambda r: _fmt(r.rms_e_y_rms)))
        columns.append(("median rms_e_y" + with_unit("rms_e_y"),
                        "the median of rms_e_y over the ok cases",
                        lambda r: _fmt(r.rms_e_y_median)))
    head = "".join(f"<th>{esc(h)}</th>" for h, _, _ in columns)
    notes = "".join(f"<li><b>{esc(h)}</b>: {esc(text)}</li>" for h, text, _ in columns)
    if any(m != "settling_time" for m in metrics):
        notes += ("<li>a metric's statistics leave out the ok cases without a finite value "
                  "of it; – where no case has one</li>")
    parts = ["<h2>by grid value</h2>", f'<ul class="columns">{notes}</ul>']
    for t in tables:
        label = f"{t.column} [{t.unit}]" if t.unit else t.column
        # the value is text on a categorical axis, a number on a numeric one
        kinds = [' class="num"' if k or t.numeric else "" for k in range(len(columns))]
        rows = "".join("<tr>" + "".join(f"<td{cls}>{esc(cell(r))}</td>" for cls, (_, _, cell)
                                        in zip(kinds, columns)) + "</tr>"
                       for r in t.rows)
        parts.append(f'<h3>{esc(label)}</h3><table class="by-value"><thead><tr>{head}'
                     f"</tr></thead><tbody>{rows}</tbody></table>")
    return "".join(parts)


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
    from .index import CSS, OUTCOME_BADGES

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
    # Lost and crashed flights are named apart from the failures, in their badges'
    # colours; a sweep without any (or from before outcomes) gets no such lines.
    for kind, n in counts.get("ended", {}).items():
        if n:
            summary.insert(2 + list(counts["ended"]).index(kind), (
                kind, f'<span class="badge {OUTCOME_BADGES.get(kind, "bad")}" '
                      f'data-count="{n}">{esc(kind)} {n}</span>'))
    samples = _samples(sweep)

    def put(label, value):
        if value not in (None, ""):
            summary.append((label, esc(str(value))))

    put("samples per point", samples if "samples" in sweep else None)
    put("wall time of the cases", _seconds(sweep["wall_seconds"]) if "wall_seconds" in sweep else None)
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
    body.append(_by_value_section(cases, sweep, esc))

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
            message = message or _outcome_message(row)
            values = "".join(f'<td class="num">{esc(_fmt(row.get(c)) if row else "–")}</td>'
                             for c in shown_axes)
            seed = esc(_fmt(row.get("seed"))) if row else "–"
            rows.append(f'<tr><td class="num">{case}</td>'
                        f'<td><span class="badge {_badge(status)}">{esc(status)}</span></td>'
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
