"""Report of a parameter sweep and its place in the results index (pytest).

    MPLBACKEND=Agg PYTHONPATH=python /usr/bin/python3 -m pytest tests/python/test_sweep_report.py

The sweep folders are written here, shaped like `multilift sweep` output (cases.csv and
sweep.json), so the tests do not need the CLI.
"""

import collections
import csv
import html
import json
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest

from conftest import PYTHON, python_env

from multilift import sweep_report
from multilift.sweep_report import read_sweep_dir, success_grid, write_sweep_report

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
METRICS = ["final_e_y", "peak_e_y", "rms_e_y", "settling_time", "min_tension", "slack_time",
           "peak_M", "peak_Omega", "min_thrust", "max_thrust", "saturation_time"]
UNITS = {"final_e_y": "m", "peak_e_y": "m", "rms_e_y": "m", "settling_time": "s",
         "min_tension": "N", "slack_time": "s", "peak_M": "N m", "peak_Omega": "rad/s",
         "min_thrust": "N", "max_thrust": "N", "saturation_time": "s"}
EPSILON = [0.1, 0.2, 0.3]
ATTITUDE = [0, 45, 90]
GRID = (("controller.gains.epsilon", EPSILON, None), ("initial_attitude_error", ATTITUDE, "deg"))


def env():
    e = python_env()
    e.setdefault("MPLBACKEND", "Agg")
    return e


def outcome(i, j, s):
    """Status of the case at grid point (i, j), sample s: larger attitude errors and
    smaller gains fail more often."""
    fails = j * 2 - i + (s % 2)  # > 1 fails
    if fails <= 1:
        return "ok"
    return ("singularity", "non-finite", "timeout")[(i + j + s) % 3]


def metrics_of(status, i, j, s, empty=()):
    if status == "invalid":
        return {m: "" for m in METRICS}
    ok = status == "ok"
    values = {
        "final_e_y": 10.0 ** (-10 + 3 * j + i) if ok else (0.8 if status == "singularity"
                                                            else ""),
        "peak_e_y": 0.5 + 0.1 * j + 0.01 * s, "rms_e_y": 1e-3 * (1 + j),
        "settling_time": (3.0 + i + 0.5 * j) if ok and (i + s) % 4 else "",
        "min_tension": -0.3 * j, "slack_time": 0.1 * j, "peak_M": 1.5 + j,
        "peak_Omega": 12.3 * (1 + j) if status != "non-finite" else "inf",
        "min_thrust": 2.1, "max_thrust": 30.5 + s, "saturation_time": 0,
    }
    return {m: ("" if m in empty else values[m]) for m in METRICS}


def write_sweep(folder, grid=GRID, samples=3, random_mass=True, status=outcome,
                name="paper-epsilon-attitude", empty=(), complete=True, drop=0,
                messages=None, metrics=METRICS):
    """A sweep folder: grid axes [(column, values, unit)], `samples` per grid point, and a
    random payload.mass. Returns the rows written (dicts) for independent checks."""
    os.makedirs(folder, exist_ok=True)
    columns = [g[0] for g in grid] + (["payload.mass"] if random_mass else [])
    rows = []
    sizes = [len(g[1]) for g in grid]
    points = 1
    for n in sizes:
        points *= n
    for g in range(points):
        index, rest = [], g
        for n in reversed(sizes):
            index.append(rest % n)
            rest //= n
        index = index[::-1]
        for s in range(samples):
            i = index[0] if index else 0
            j = index[1] if len(index) > 1 else 0
            st = status(i, j, s)
            row = {"case": g * samples + s, "seed": 2 ** 64 - 1 - 7919 * (g * samples + s)}
            for (column, values, _), k in zip(grid, index):
                row[column] = values[k]
            if random_mass:
                row["payload.mass"] = 0.5 + 0.01 * ((7 * (g * samples + s)) % 11 - 5)
            row["status"] = st
            row.update({m: v for m, v in metrics_of(st, i, j, s, empty).items()
                        if m in metrics})
            rows.append(row)
    total = len(rows)
    written = rows[:total - drop] if drop else rows
    with open(os.path.join(folder, "cases.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        header = ["case", "seed"] + columns + ["status"] + list(metrics)
        w.writerow(header)
        for r in written:
            w.writerow([r.get(c, "") for c in header])
    counts = collections.Counter(r["status"] for r in written)
    axes = [{"column": c, "kind": "grid", "values": list(v), **({"unit": u} if u else {})}
            for c, v, u in grid]
    if random_mass:
        axes.append({"column": "payload.mass", "kind": "random",
                     "distribution": {"normal": {"mean": 0.5, "std": 0.05}, "min": 0.2}})
    failed = [{"case": r["case"], "status": r["status"],
               "message": (messages or {}).get(r["case"], f"case {r['case']} failed")}
              for r in written if r["status"] != "ok"]
    sweep = {
        "name": name, "sweep_file": "sweeps/paper-epsilon-attitude.yaml",
        "base": "scenarios/paper-relative-n4.yaml", "hash": "9f2c4e1a0b3d5e7f",
        "multilift_version": "0.1.0", "cases": total, "finished": len(written),
        "complete": complete, "ok": counts["ok"],
        "failures": {k: counts[k] for k in sweep_report.FAILURE_KINDS},
        "failed_cases": failed, "axes": axes,
        "metrics": [{"name": m, "unit": UNITS[m], "meaning": f"the {m}"} for m in metrics],
        "samples": samples, "seed": 7, "jobs": 2, "wall_seconds": 12.5, "case_seconds": 24.1,
        "settling": {"fraction": 0.01},
    }
    with open(os.path.join(folder, "sweep.json"), "w") as fh:
        json.dump(sweep, fh, indent=2)
    return written


def check_png(path):
    with open(path, "rb") as fh:
        assert fh.read(8) == PNG_SIGNATURE, path
    assert os.path.getsize(path) > 5000, f"{path}: suspiciously small"


def check_svg(path):
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg"), root.tag
    assert len(list(root.iter())) > 50, f"{path}: almost empty SVG"


def page_of(folder):
    with open(os.path.join(folder, "report.html"), encoding="utf-8") as fh:
        return fh.read()


# ------------------------------------------------------------------------------------
def test_report_writes_figures_and_page(tmp_path):
    folder = str(tmp_path / "sweep")
    rows = write_sweep(folder)
    paths = write_sweep_report(folder)
    stems = ["success_map", "final_e_y_map", "metrics_vs_controller_gains_epsilon",
             "metrics_vs_initial_attitude_error", "metrics_vs_payload_mass",
             "metric_histograms"]
    for stem in stems:
        png = os.path.join(folder, "figures", f"{stem}.png")
        svg = os.path.join(folder, "figures", f"{stem}.svg")
        assert png in paths and svg in paths, stem
        check_png(png)
        check_svg(svg)
    assert paths[-1] == os.path.join(folder, "report.html")
    page = page_of(folder)
    assert "<title>paper-epsilon-attitude" in page
    for stem in stems:
        assert f'src="figures/{stem}.png"' in page and f'href="figures/{stem}.svg"' in page
    assert 'href="cases.csv"' in page and 'href="sweep.json"' in page
    ok = sum(r["status"] == "ok" for r in rows)
    assert f"{ok} of {len(rows)}" in page
    assert "9f2c4e1a0b3d5e7f" in page and "scenarios/paper-relative-n4.yaml" in page
    assert "normal(mean 0.5, std 0.05), min 0.2" in page
    failed = [r for r in rows if r["status"] != "ok"]
    assert page.count('<span class="badge bad">') >= len(failed)
    assert f"case {failed[0]['case']} failed" in page
    assert f'<td class="num">{failed[0]["seed"]}</td>' in page  # every digit of a uint64
    assert "incomplete" not in page


def test_success_grid_matches_the_cases(tmp_path):
    folder = str(tmp_path / "sweep")
    rows = write_sweep(folder)
    cases, sweep = read_sweep_dir(folder)
    grid = success_grid(cases, sweep)
    assert grid.columns == ("controller.gains.epsilon", "initial_attitude_error")
    assert grid.values == (EPSILON, ATTITUDE)
    assert grid.others == ["payload.mass"]
    for i, eps in enumerate(EPSILON):
        for j, att in enumerate(ATTITUDE):
            here = [r for r in rows
                    if r["controller.gains.epsilon"] == eps and r["initial_attitude_error"] == att]
            expected = sum(r["status"] == "ok" for r in here) / len(here)
            assert grid.total[i][j] == len(here) == 3
            assert grid.fraction[i][j] == pytest.approx(expected), (eps, att)
    assert {f for line in grid.fraction for f in line} > {0.0, 1.0}  # not all alike


def test_success_grid_over_a_third_axis_and_text_values(tmp_path):
    """Three grid axes, the second text-valued: the map keeps the first two (the text one
    categorical) and aggregates over the third."""
    folder = str(tmp_path / "sweep")
    grid_axes = (("vehicles.1.link_length", [0.8, 1.0], "m"),
                 ("integrator.method", ["rk4", "euler", "<b>rk45</b>"], None),
                 ("payload.mass", [0.3, 0.5, 0.7, 0.9], "kg"))
    rows = write_sweep(folder, grid=grid_axes, samples=2, random_mass=False,
                       status=lambda i, j, s: "ok" if (i + j + s) % 3 else "timeout")
    cases, sweep = read_sweep_dir(folder)
    assert "integrator.method" in cases.text_axes
    grid = success_grid(cases, sweep)
    assert grid.values[1] == ["rk4", "euler", "<b>rk45</b>"]
    assert grid.others == ["payload.mass"]
    for i, length in enumerate([0.8, 1.0]):
        for j, method in enumerate(grid.values[1]):
            here = [r for r in rows if r["vehicles.1.link_length"] == length
                    and r["integrator.method"] == method]
            assert grid.total[i][j] == len(here) == 8
            assert grid.fraction[i][j] == pytest.approx(
                sum(r["status"] == "ok" for r in here) / 8)
    paths = write_sweep_report(folder)
    names = {os.path.basename(p) for p in paths}
    assert "success_map.png" in names
    assert "metrics_vs_integrator_method.png" not in names  # text: no scatter
    assert "metrics_vs_payload_mass.png" in names
    assert "&lt;b&gt;rk45&lt;/b&gt;" in page_of(folder)


def test_case_number_places_a_case_without_values(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder, random_mass=False)
    path = os.path.join(folder, "cases.csv")
    with open(path) as fh:
        lines = fh.read().splitlines()
    # case 13 = grid point 4 = (epsilon 0.2, attitude 45), sample 1; blank its values
    cells = lines[14].split(",")
    assert cells[0] == "13"
    cells[2] = cells[3] = ""
    lines[14] = ",".join(cells)
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    cases, sweep = read_sweep_dir(folder)
    grid = success_grid(cases, sweep)
    assert grid.total[1][1] == 3 and sum(map(sum, grid.total)) == 27


def test_scale_follows_the_ok_cases():
    """A diverged case is drawn on the frame instead of flattening the ok ones; failed
    cases near the ok ones widen the scale."""
    lo, hi, log = sweep_report._view([1.0, 2.0], [2.5, 1e12])
    assert lo < 1.0 and 2.5 < hi < 10 and not log
    lo, hi, log = sweep_report._view([1e-10, 1e-6], [0.5, 1e30])
    assert log and lo < 1e-10 and 0.5 < hi < 1e30
    assert sweep_report._view([], [1.0]) is None
    assert sweep_report._view([3.0], [])[:2] == pytest.approx((2.7, 3.3))


def test_no_grid_no_map(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder, grid=(("controller.gains.epsilon", EPSILON, None),))
    cases, sweep = read_sweep_dir(folder)
    assert success_grid(cases, sweep) is None
    names = {os.path.basename(p) for p in write_sweep_report(folder)}
    assert "success_map.png" not in names and "metrics_vs_payload_mass.png" in names


@pytest.mark.parametrize("case", ["zero_ok", "single", "text_axis", "empty_metrics",
                                  "no_axes", "incomplete", "invalid", "no_metrics",
                                  "no_cases_yet"])
def test_edge_cases(tmp_path, case):
    folder = str(tmp_path / case)
    if case == "zero_ok":
        write_sweep(folder, status=lambda i, j, s: "singularity")
    elif case == "single":
        write_sweep(folder, grid=(("controller.gains.epsilon", [0.1], None),
                                  ("initial_attitude_error", [0], "deg")),
                    samples=1, random_mass=False)
    elif case == "text_axis":
        write_sweep(folder, grid=(("integrator.method", ["rk4", "euler"], None),
                                  ("initial_attitude_error", ATTITUDE, "deg")))
    elif case == "empty_metrics":
        write_sweep(folder, empty=("settling_time", "final_e_y", "slack_time"))
    elif case == "no_axes":
        write_sweep(folder, grid=(), samples=5, random_mass=False)
    elif case == "incomplete":
        write_sweep(folder, complete=False, drop=10)
    elif case == "invalid":
        write_sweep(folder, status=lambda i, j, s: "invalid" if j == 2 else "ok")
    elif case == "no_metrics":
        write_sweep(folder, metrics=[])
    elif case == "no_cases_yet":
        write_sweep(folder, complete=False, drop=27)
    paths = write_sweep_report(folder)
    page = page_of(folder)
    assert paths[-1].endswith("report.html")
    for p in paths[:-1]:
        (check_png if p.endswith(".png") else check_svg)(p)
    assert "paper-epsilon-attitude" in page
    if case in ("incomplete", "no_cases_yet"):
        kept = 17 if case == "incomplete" else 0
        assert f"incomplete: {kept} of 27 cases" in page
    if case == "zero_ok":
        assert "metric_histograms.png" not in page and "success_map.png" in page
    if case == "no_axes":
        assert "Nothing varied" in page and "metric_histograms.png" in page
    if case == "text_axis":
        assert "success_map.png" in page and "metrics_vs_integrator_method" not in page


def test_text_is_escaped(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder, name="<script>alert('x')</script> & co",
                messages={i: "<b>singular</b> & R_i = \"bad\"" for i in range(100)})
    write_sweep_report(folder)
    page = page_of(folder)
    assert "<script>" not in page and "<b>singular" not in page
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; co" in page
    assert "&lt;b&gt;singular&lt;/b&gt; &amp; R_i = &quot;bad&quot;" in page


def test_failed_cases_table_is_capped(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder, grid=(("controller.gains.epsilon", [0.1 * k for k in range(1, 31)],
                               None),), samples=2, status=lambda i, j, s: "timeout")
    write_sweep_report(folder, figures=False)
    page = page_of(folder)
    assert f"the first {sweep_report.MAX_FAILED_ROWS} of 60" in page
    assert page.count("timeout</span></td>") == sweep_report.MAX_FAILED_ROWS


def test_cli_exit_status(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder)
    run = [PYTHON, "-m", "multilift.sweep_report"]
    r = subprocess.run(run + [folder], env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert os.path.exists(os.path.join(folder, "figures", "success_map.svg"))
    r = subprocess.run(run, env=env(), capture_output=True, text=True)
    assert r.returncode == 2
    r = subprocess.run(run + [str(tmp_path / "nowhere")], env=env(), capture_output=True,
                       text=True)
    assert r.returncode == 1 and "multilift:" in r.stderr and "nowhere" in r.stderr
    (tmp_path / "empty").mkdir()
    r = subprocess.run(run + [str(tmp_path / "empty")], env=env(), capture_output=True,
                       text=True)
    assert r.returncode == 1 and "not a sweep folder" in r.stderr
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "sweep.json").write_text("{not json")
    r = subprocess.run(run + [str(broken)], env=env(), capture_output=True, text=True)
    assert r.returncode == 1 and "sweep.json" in r.stderr


def test_without_matplotlib_or_numpy_the_tables_are_written(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder)
    hide = ("import sys, runpy; sys.modules['matplotlib'] = None; "
            "sys.modules['numpy'] = None; "
            "sys.argv = ['multilift.sweep_report'] + sys.argv[1:]; "
            "runpy.run_module('multilift.sweep_report', run_name='__main__')")
    r = subprocess.run([PYTHON, "-c", hide, folder], env=env(), capture_output=True,
                       text=True)
    assert r.returncode == 4, r.stdout + r.stderr
    assert "python3-matplotlib is not installed" in r.stderr
    page = page_of(folder)
    assert "No figures" in page and "<h2>failed cases</h2>" in page
    assert not os.path.exists(os.path.join(folder, "figures"))


def test_report_cli_takes_a_sweep(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder, samples=1)
    r = subprocess.run([PYTHON, "-m", "multilift.report", "--sweep", folder, "--quiet"],
                       env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert os.path.exists(os.path.join(folder, "report.html"))
    os.remove(os.path.join(folder, "report.html"))
    r = subprocess.run([PYTHON, "-m", "multilift.report", folder, "--template", "unused"],
                       env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert os.path.exists(os.path.join(folder, "report.html"))


def test_index_lists_sweeps_and_runs(tmp_path):
    results = tmp_path / "results"
    run = results / "alpha"
    run.mkdir(parents=True)
    (run / "trajectory.csv").write_text("t,y_x,y_y,y_z\n0,0,0,0\n1,0.5,0,-1\n")
    (run / "summary.json").write_text(json.dumps({"status": "ok",
                                                  "scenario": {"name": "alpha-run"}}))
    sweep = str(results / "sweeps" / "demo")
    rows = write_sweep(sweep, name="demo <sweep>")
    write_sweep_report(sweep)
    inner = results / "sweeps" / "demo" / "case-0"  # a run kept inside the sweep
    inner.mkdir()
    (inner / "trajectory.csv").write_text("t,y_x,y_y,y_z\n0,0,0,0\n")
    partial = str(results / "sweeps" / "partial")
    write_sweep(partial, name="partial-sweep", complete=False, drop=7)
    r = subprocess.run([PYTHON, "-m", "multilift.report", "--index", str(results)],
                       env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    page = (results / "index.html").read_text()
    assert "alpha-run" in page and 'href="alpha/trajectory.csv"' in page
    assert "<h2>sweeps</h2>" in page and "1 run and 2 sweeps" in page
    assert "demo &lt;sweep&gt;" in page
    assert 'href="sweeps/demo/report.html"' in page
    assert 'src="sweeps/demo/figures/success_map.png"' in page
    assert 'href="sweeps/demo/cases.csv"' in page
    ok = sum(r["status"] == "ok" for r in rows)
    assert f'<td class="num">{len(rows)}</td><td class="num">{ok}</td>' in page
    failures = collections.Counter(r["status"] for r in rows if r["status"] != "ok")
    for kind, n in failures.items():
        assert f"{n} {kind}" in page
    assert "incomplete 20/27" in page and "partial-sweep" in page
    assert "case-0" not in page


def test_index_without_sweeps_is_unchanged(tmp_path):
    from multilift import index

    results = tmp_path / "results"
    run = results / "alpha"
    run.mkdir(parents=True)
    (run / "trajectory.csv").write_text("t,y_x,y_y,y_z\n0,0,0,0\n")
    page = index.render_index(str(results), [index.run_entry(str(results), str(run))])
    assert "<h2>" not in page and "1 run in" in page
    assert index.find_sweeps(str(results)) == []


# -- by grid value ---------------------------------------------------------------------
# A 2 x 2 grid, a numeric axis and a categorical one (the cells cases.csv writes for a
# switched-off and a default controller.integral), 2 samples per point: failed cases (a
# lost one with metrics, a non-finite one without), an ok case without rms_e_y, ok cases
# that do not settle.
BY_VALUE_CASES = """\
case,seed,environment.wind.mean.1,controller.integral,status,outcome,outcome_t,final_e_y,peak_e_y,rms_e_y,settling_time
0,11,1,~,ok,completed,2,0.1,0.5,0.3,1.5
1,12,1,~,ok,completed,2,0.3,0.5,0.4,
2,13,1,{},lost,lost,1.1,2.0,2.0,0.9,
3,14,1,{},ok,completed,2,0.2,0.5,,2.5
4,15,4,~,ok,completed,2,0.5,0.9,1.2,3.0
5,16,4,~,non-finite,,,,,,
6,17,4,{},lost,lost,1.2,2.1,2.1,0.8,
7,18,4,{},ok,completed,2,0.7,0.9,0.6,
"""
# By hand from the table above (metrics over the ok cases with a value):
#   wind 1:  cases 0-3, ok 0 1 3, settled 0 3; final 0.1 0.3 0.2; rms 0.3 0.4
#   wind 4:  cases 4-7, ok 4 7, settled 4; final 0.5 0.7; rms 1.2 0.6
#   ~:       cases 0 1 4 5, ok 0 1 4, settled 0 4; final 0.1 0.3 0.5; rms 0.3 0.4 1.2
#   {}:      cases 2 3 6 7, ok 3 7, settled 3; final 0.2 0.7; rms 0.6
BY_VALUE_EXPECTED = {
    "environment.wind.mean.1": [
        ("1", 4, 3, 2, 0.2, (0.125) ** 0.5, 0.35),
        ("4", 4, 2, 1, 0.6, (0.9) ** 0.5, 0.9)],
    "controller.integral": [
        ("~", 4, 3, 2, 0.3, (1.69 / 3) ** 0.5, 0.4),
        ("{}", 4, 2, 1, 0.45, 0.6, 0.6)],
}


def write_by_value_sweep(folder, text=BY_VALUE_CASES):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "cases.csv"), "w", newline="") as fh:
        fh.write(text)
    metrics = ["final_e_y", "peak_e_y", "rms_e_y", "settling_time"]
    sweep = {"name": "categorical", "cases": 8, "finished": 8, "complete": True, "ok": 5,
             "samples": 2,
             "failures": {"singularity": 0, "non-finite": 1, "timeout": 0, "invalid": 0,
                          "lost": 2},
             "failed_cases": [{"case": c, "status": s, "message": f"case {c} {s}"}
                              for c, s in ((2, "lost"), (5, "non-finite"), (6, "lost"))],
             "axes": [{"column": "environment.wind.mean.1", "kind": "grid",
                       "values": [1.0, 4.0]},
                      {"column": "controller.integral", "kind": "grid",
                       "values": ["~", "{}"]}],
             "metrics": [{"name": m, "unit": UNITS[m], "meaning": f"the {m}"}
                         for m in metrics]}
    with open(os.path.join(folder, "sweep.json"), "w") as fh:
        json.dump(sweep, fh, indent=2)


def by_value_section(page):
    start = page.index("<h2>by grid value</h2>")
    return page[start:page.index("<h2>", start + 1)]


def expected_row_html(value, cases, ok, settled, final, rms, median, numeric):
    """The row of the page for a row of BY_VALUE_EXPECTED: shares as "75% (3)", numbers
    to 4 digits; the value is a number cell on a numeric axis only."""
    def pct(n):
        return f"{100 * n / cases:.0f}% ({n})"

    num = '<td class="num">'
    cells = [f"{pct(ok)}", f"{pct(settled)}", f"{final:.4g}", f"{rms:.4g}", f"{median:.4g}"]
    return (f"<tr>{num if numeric else '<td>'}{html.escape(value)}</td>{num}{cases}</td>"
            + "".join(f"{num}{c}</td>" for c in cells) + "</tr>")


def test_by_grid_value_matches_a_hand_computation(tmp_path):
    from multilift.sweep_read import by_grid_value

    folder = str(tmp_path / "sweep")
    write_by_value_sweep(folder)
    cases, sweep = read_sweep_dir(folder)
    tables = by_grid_value(cases, sweep)
    assert [t.column for t in tables] == list(BY_VALUE_EXPECTED)
    assert [t.numeric for t in tables] == [True, False]
    for t in tables:
        assert t.metrics == ["settling_time", "final_e_y", "rms_e_y"]
        got = [(r.value, r.cases, r.ok, r.settled, r.final_e_y_median, r.rms_e_y_rms,
                r.rms_e_y_median) for r in t.rows]
        for g, e in zip(got, BY_VALUE_EXPECTED[t.column], strict=True):
            assert g[:4] == e[:4], t.column
            assert g[4:] == pytest.approx(e[4:]), (t.column, g[0])

    # the page: a table per axis after the summary, a line on every column
    paths = write_sweep_report(folder)
    page = page_of(folder)
    assert page.index("<h2>summary</h2>") < page.index("<h2>by grid value</h2>") \
        < page.index("<h2>axes</h2>")
    section = by_value_section(page)
    assert "<h3>environment.wind.mean.1</h3>" in section
    assert "<h3>controller.integral</h3>" in section
    for h in ("value", "cases", "ok", "settled", "median final_e_y [m]",
              "RMS of rms_e_y [m]", "median rms_e_y [m]"):
        assert f"<th>{h}</th>" in section and f"<li><b>{h}</b>: " in section
    for column, rows in BY_VALUE_EXPECTED.items():
        for row in rows:
            numeric = column != "controller.integral"
            assert expected_row_html(*row, numeric) in section, (column, row[0])
    # the success map of the two axes, the categorical one included
    names = {os.path.basename(p) for p in paths}
    if "success_map.png" in names:  # with matplotlib
        grid = success_grid(cases, sweep)
        assert grid.values == ([1.0, 4.0], ["~", "{}"])
        assert grid.ok == [[2, 1], [1, 1]] and grid.total == [[2, 2], [2, 2]]
        assert "metrics_vs_controller_integral.png" not in names
        assert "metrics_vs_environment_wind_mean_1.png" in names


def test_by_grid_value_places_cases_by_number_and_skips_unrecorded_metrics(tmp_path):
    """A case without its cell goes where its number puts it; metrics the sweep did not
    record get no column, and a value no case reached shows its grid value."""
    folder = str(tmp_path / "sweep")
    lines = BY_VALUE_CASES.splitlines()
    header = lines[0].split(",")
    keep = [k for k, c in enumerate(header) if c not in ("rms_e_y", "settling_time")]
    table = [[line.split(",")[k] for k in keep] for line in lines]
    table[4][3] = ""  # case 3: controller.integral {} by its number
    text = "\n".join(",".join(r) for r in table[:7]) + "\n"  # cases 0-5
    write_by_value_sweep(folder, text)
    write_sweep_report(folder, figures=False)
    section = by_value_section(page_of(folder))
    assert "rms_e_y" not in section and "settled" not in section
    assert "<th>median final_e_y [m]</th>" in section
    # {}: cases 2 (lost) and 3 (ok, final 0.2); wind 4: cases 4 (ok, 0.5) and 5
    assert ('<tr><td>{}</td><td class="num">2</td><td class="num">50% (1)</td>'
            '<td class="num">0.2</td></tr>') in section
    assert ('<tr><td class="num">4</td><td class="num">2</td><td class="num">50% (1)</td>'
            '<td class="num">0.5</td></tr>') in section


def test_by_grid_value_escapes_the_values(tmp_path):
    folder = str(tmp_path / "sweep")
    write_sweep(folder, grid=(("integrator.method", ["<b>rk4</b>", "a & b"], None),),
                samples=2, random_mass=False)
    write_sweep_report(folder, figures=False)
    section = by_value_section(page_of(folder))
    assert "<b>rk4" not in section
    assert "<td>&lt;b&gt;rk4&lt;/b&gt;</td>" in section and "<td>a &amp; b</td>" in section


@pytest.mark.skipif(not os.environ.get("MULTILIFT_BIN"), reason="needs MULTILIFT_BIN")
def test_a_categorical_grid_axis_from_the_command_line(tmp_path):
    """`multilift sweep` over a numeric and a categorical axis: report.html has both
    tables, with the numbers of the cases.csv it wrote."""
    spec = tmp_path / "cat.yaml"
    base = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))), "scenarios", "realistic-relative-n4-light.yaml")
    spec.write_text(f"name: cat\nbase: {base}\n"
                    "set: {duration: 2, termination: {load_error: 2}}\n"
                    "grid:\n  environment.wind.mean.1: [1, 4]\n"
                    "  controller.integral: [null, {}]\n")
    out = tmp_path / "out"
    r = subprocess.run([os.environ["MULTILIFT_BIN"], "sweep", str(spec), "-o", str(out)],
                       env=env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    with open(out / "cases.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    section = by_value_section(page_of(str(out)))
    # The wind's element has the vector key's unit (before, it had none).
    for column, heading in (("environment.wind.mean.1", "environment.wind.mean.1 [m/s]"),
                            ("controller.integral", "controller.integral")):
        assert f"<h3>{heading}</h3>" in section
        for value in dict.fromkeys(r[column] for r in rows):
            here = [r for r in rows if r[column] == value]
            ok = sum(r["status"] == "ok" for r in here)
            assert (f'{html.escape(value)}</td><td class="num">{len(here)}</td>'
                    f'<td class="num">{100 * ok / len(here):.0f}% ({ok})</td>') in section
