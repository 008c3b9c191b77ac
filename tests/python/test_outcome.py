"""How a flight ended (summary.json "outcome": completed, lost, crashed, failed) as the
results index, the replay page, the figures, multilift.run and the sweep report show it.

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_outcome.py

Real runs need the CLI and the compiled module (skipped without them); the rest uses
run folders and sweep folders written here, including summaries from before outcomes.
"""

import csv
import html
import json
import math
import os
import re
import subprocess
import xml.etree.ElementTree as ET

import pytest

from test_figures import CLI, REPO, page_data, template, write_synthetic_run  # noqa: F401

from multilift import index, runio

FREE_FALL = os.path.join(REPO, "scenarios", "free-fall-check.yaml")
# Thrust off and the ground 3 m below the start: the load falls freely and lands at
# t = sqrt(2 * 3 / g).
GROUND = ("controller.thrust=[0]", "environment={ground: {z: 3}}")
G = 9.81


def with_outcome(folder, outcome=None, status=None, name=None):
    """A synthetic run folder whose summary.json has `outcome` (left out when None, as
    summaries were written before outcomes) and `status`."""
    write_synthetic_run(folder, name=name or os.path.basename(folder))
    path = os.path.join(folder, "summary.json")
    summary = json.load(open(path))
    if status is not None:
        summary["status"] = status
    if outcome is not None:
        # right after status, as the simulator writes it
        summary = {k: summary[k] for k in list(summary)[:list(summary).index("status") + 1]} \
            | {"outcome": outcome} | summary
    json.dump(summary, open(path, "w"))
    return folder


def cli_run(folder, *sets, code=None):
    if not os.path.exists(CLI):
        pytest.skip(f"{CLI} is not built")
    args = [CLI, "run", FREE_FALL, "-o", str(folder), "--no-report"]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, capture_output=True, text=True)
    if code is not None:
        assert done.returncode == code, done.stderr
    return str(folder), done


@pytest.fixture(scope="module")
def crashed_run(tmp_path_factory):
    folder, done = cli_run(tmp_path_factory.mktemp("ground") / "crashed", *GROUND, code=5)
    assert "multilift: crashed:" in done.stderr
    return folder


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """A results folder with one run of each result, and two from before outcomes."""
    root = tmp_path_factory.mktemp("results")
    with_outcome(str(root / "a-completed"), {"result": "completed", "reason": "", "t": 3.0})
    with_outcome(str(root / "b-lost"), {"result": "lost", "reason":
                 "load error 2.4 m above termination.load_error 2 m", "t": 2.125},
                 status="load error 2.4 m above termination.load_error 2 m")
    with_outcome(str(root / "c-crashed"), {"result": "crashed", "reason":
                 "the load reached the ground z = 3 m", "t": 0.782},
                 status="the load reached the ground z = 3 m")
    with_outcome(str(root / "d-failed"), {"result": "failed", "reason":
                 "singularity at t = 1.2 s", "t": 1.2}, status="singularity at t = 1.2 s")
    with_outcome(str(root / "e-old-ok"))
    with_outcome(str(root / "f-old-failed"), status="non-finite state at t = 0.5 s")
    return str(root)


def badges(page):
    """{run folder: (badge class, data-result, title)} of the index's run rows."""
    out = {}
    for row in re.findall(r"<tr>.*?</tr>", page.split("<tbody>", 1)[1]):
        rel = re.search(r'class="sub">([^<·]+)', row).group(1).strip()
        m = re.search(r'<span class="badge (\w+)" data-result="([^"]+)"[^>]*title="([^"]*)"',
                      row)
        out[rel] = (m.group(1), m.group(2), html.unescape(m.group(3)))
    return out


# -- reading -----------------------------------------------------------------------
def test_summary_outcome_reads_new_and_old_summaries():
    read = runio.summary_outcome
    assert read({"status": "ok"}) == {"result": "completed", "reason": "", "t": None}
    assert read({"status": "singular at t = 1 s"}) == {
        "result": "failed", "reason": "singular at t = 1 s", "t": None}
    assert read({"status": "x", "outcome": {"result": "lost", "reason": "why", "t": 2}}) \
        == {"result": "lost", "reason": "why", "t": 2.0}
    # an unreadable outcome falls back on the status
    assert read({"status": "ok", "outcome": {"result": 3}})["result"] == "completed"
    assert read({})["result"] == "failed"


# -- index -------------------------------------------------------------------------
def test_index_badges_each_result_in_its_colour(mixed):
    page = open(index.write_index(mixed), encoding="utf-8").read()
    got = badges(page)
    assert got["a-completed"][:2] == ("ok", "completed")
    assert got["b-lost"][:2] == ("lost", "lost")
    assert got["c-crashed"][:2] == ("crashed", "crashed")
    assert got["d-failed"][:2] == ("bad", "failed")
    # the reason and time in the tooltip, and under the badge
    assert "load error 2.4 m" in got["b-lost"][2] and "2.125" in got["b-lost"][2]
    assert "ground z = 3 m" in got["c-crashed"][2] and "0.782" in got["c-crashed"][2]
    assert 'class="outcome-reason">the load reached the ground z = 3 m · t = 0.782 s' in page
    # each result's badge has a colour of its own; crashed is filled, failed is not
    css = index.CSS
    assert ".badge.lost { color: var(--lost); }" in css and "--lost:#f0883e" in css
    assert re.search(r"\.badge\.crashed \{[^}]*background: var\(--crashed\)", css)


def test_index_still_shows_summaries_without_outcome(mixed):
    got = badges(open(index.write_index(mixed), encoding="utf-8").read())
    assert got["e-old-ok"][:2] == ("ok", "completed")
    assert got["f-old-failed"][:2] == ("bad", "failed")
    assert "non-finite state at t = 0.5 s" in got["f-old-failed"][2]


def test_index_totals_count_each_result(mixed):
    page = open(index.write_index(mixed), encoding="utf-8").read()
    header = page.split("<header>", 1)[1].split("</header>", 1)[0]
    counts = dict((r, int(n)) for r, n in re.findall(
        r'data-result="(\w+)"><span class="n">(\d+)</span>', header))
    assert counts == {"completed": 2, "lost": 1, "crashed": 1, "failed": 2}
    assert header.index('"completed"') < header.index('"lost"') < header.index('"crashed"')


def test_index_of_a_real_crashed_run(crashed_run):
    root = os.path.dirname(crashed_run)
    got = badges(open(index.write_index(root), encoding="utf-8").read())
    cls, result, title = got[os.path.basename(crashed_run)]
    assert (cls, result) == ("crashed", "crashed") and "0.782" in title


# -- figures -----------------------------------------------------------------------
def svg_groups(path):
    """{id: element} of an SVG."""
    return {el.get("id"): el for el in ET.parse(path).getroot().iter() if el.get("id")}


TIME_SERIES = ("load_position", "errors", "forces", "moments")


def test_figures_of_a_crashed_run_mark_where_it_ended(crashed_run, tmp_path):
    from multilift import figures

    figures.make_figures(crashed_run, out_dir=str(tmp_path))
    t_end = math.sqrt(2 * 3 / G)
    for stem in TIME_SERIES:
        ids = svg_groups(str(tmp_path / f"{stem}.svg"))
        lines = [k for k in ids if k.startswith("flight-end-crashed-")]
        assert lines and "flight-end-label-crashed" in ids, (stem, sorted(ids))
        svg = ET.tostring(ids["flight-end-crashed-0"], encoding="unicode")
        assert "#e5534b" in svg, svg
    assert not any(k.startswith("flight-end")
                   for k in svg_groups(str(tmp_path / "snapshot.svg")))

    # the artists themselves: a vertical line at t on every axes, labelled on the first
    run = runio.read_run(crashed_run)
    end = figures.flight_end(run)
    assert end[0] == "crashed" and end[1] == pytest.approx(t_end, abs=1e-6)
    from matplotlib.figure import Figure
    fig = Figure()
    axes = fig.subplots(2, 1, sharex=True)
    figures._mark_time(axes, None, run.t, end)
    for ax in axes:
        (line,) = [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith(
            "flight-end-crashed")]
        assert line.get_xdata()[0] == pytest.approx(t_end, abs=1e-6)
        assert line.get_color() == runio.OUTCOME_COLORS["crashed"]
    labels = [t.get_text() for t in axes[0].texts]
    assert labels == [f"crashed {t_end:.2f} s"]
    assert not axes[1].texts


def test_figures_of_a_lost_run_mark_it_in_orange(tmp_path):
    from multilift import figures

    folder = with_outcome(str(tmp_path / "lost"), {"result": "lost", "reason": "why",
                                                   "t": 1.5}, status="why")
    figures.make_figures(folder)
    ids = svg_groups(os.path.join(folder, "figures", "errors.svg"))
    assert "#f0883e" in ET.tostring(ids["flight-end-lost-0"], encoding="unicode")


def test_figures_of_completed_runs_are_unchanged(tmp_path):
    """A completed run's figures are those of the same run whose summary predates
    outcomes, byte for byte; a failed run gets no marker either."""
    from multilift import figures

    old = with_outcome(str(tmp_path / "old"), name="same")
    new = with_outcome(str(tmp_path / "new"), {"result": "completed", "reason": "",
                                               "t": 3.0}, name="same")
    failed = with_outcome(str(tmp_path / "failed"), {"result": "failed", "reason": "x",
                                                     "t": 2.0}, status="x")
    for d in (old, new, failed):
        figures.make_figures(d)
    for name in sorted(os.listdir(os.path.join(old, "figures"))):
        a = open(os.path.join(old, "figures", name), "rb").read()
        b = open(os.path.join(new, "figures", name), "rb").read()
        assert a == b, name
    for stem in TIME_SERIES:
        ids = svg_groups(os.path.join(failed, "figures", f"{stem}.svg"))
        assert not any(k.startswith("flight-end") for k in ids), stem


# -- replay ------------------------------------------------------------------------
def test_replay_data_carries_the_outcome(crashed_run, mixed, template, tmp_path):  # noqa: F811
    from multilift import replay

    data = page_data(replay.write_replay(crashed_run, template, out=str(tmp_path / "c.html")))
    assert data["outcome"]["result"] == "crashed"
    assert data["outcome"]["t"] == pytest.approx(math.sqrt(2 * 3 / G), abs=1e-6)
    assert data["outcome_colors"]["crashed"] == runio.OUTCOME_COLORS["crashed"]
    old = page_data(replay.write_replay(os.path.join(mixed, "f-old-failed"), template,
                                        out=str(tmp_path / "o.html")))
    assert old["outcome"] == {"result": "failed", "reason": "non-finite state at t = 0.5 s",
                              "t": None}


# -- Python API --------------------------------------------------------------------
def test_result_outcome_of_the_free_fall_to_the_ground():
    pytest.importorskip("multilift._multilift")
    import multilift

    s = multilift.load_scenario(FREE_FALL, overrides=GROUND)
    r = multilift.run(s)
    assert not r.ok
    assert isinstance(r.outcome, multilift.Outcome)
    assert r.outcome.result == "crashed" and not r.outcome.completed
    assert abs(r.outcome.t - math.sqrt(2 * 3 / G)) < 1e-9
    assert "ground" in r.outcome.reason
    assert r.outcome.as_dict() == {"result": "crashed", "reason": r.outcome.reason,
                                   "t": r.outcome.t}
    # as summary.json says
    assert r.summary["outcome"]["result"] == "crashed"
    assert r.summary["outcome"]["t"] == pytest.approx(r.outcome.t, abs=1e-12)

    done = multilift.run(multilift.load_scenario(FREE_FALL, overrides=["duration=0.2"]))
    assert done.ok and done.outcome.result == "completed" and done.outcome.reason == ""


# -- sweeps ------------------------------------------------------------------------
def write_sweep(folder, with_outcome_columns=True):
    """A 2 x 2 sweep with one case of each ending; cases.csv with or without the outcome
    columns."""
    os.makedirs(folder, exist_ok=True)
    head = ["case", "seed", "a", "b", "status"] + (
        ["outcome", "outcome_t"] if with_outcome_columns else []) + ["e_y_final"]
    rows = [[0, 1, 1, 10, "ok", "completed", 2.0, 0.01],
            [1, 2, 1, 20, "lost", "load error above 2 m", 1.25, 2.5],
            [2, 3, 2, 10, "crashed", "the load reached the ground", 0.78, ""],
            [3, 4, 2, 20, "singularity", "failed", 0.5, ""]]
    with open(os.path.join(folder, "cases.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for r in rows:
            w.writerow(r if with_outcome_columns else r[:5] + r[7:])
    sweep = {"name": "outcomes", "cases": 4, "finished": 4, "complete": True, "samples": 1,
             "axes": [{"key": "a", "column": "a", "kind": "grid", "values": [1, 2]},
                      {"key": "b", "column": "b", "kind": "grid", "values": [10, 20]}]}
    json.dump(sweep, open(os.path.join(folder, "sweep.json"), "w"))
    return folder


@pytest.mark.parametrize("columns", [True, False])
def test_sweep_counts_lost_and_crashed_as_not_ok(tmp_path, columns):
    from multilift import sweep_read

    folder = write_sweep(str(tmp_path / "s"), columns)
    cases, sweep = sweep_read.read_sweep_dir(folder)
    # the outcome columns are neither axes nor metrics
    assert cases.metrics == ["e_y_final"] and "outcome" not in cases.axes
    counts = sweep_read.sweep_counts(cases, sweep)
    assert counts["ok"] == 1
    assert counts["ended"] == {"lost": 1, "crashed": 1}
    assert counts["failures"]["singularity"] == 1
    assert "lost" not in counts["failures"] and "crashed" not in counts["failures"]
    grid = sweep_read.success_grid(cases, sweep)
    assert grid.ok == [[1, 0], [0, 0]] and grid.total == [[1, 1], [1, 1]]
    if columns:
        lost = [r for r in cases.rows if r["status"] == "lost"][0]
        assert lost["outcome"] == "load error above 2 m" and lost["outcome_t"] == 1.25


def test_sweep_page_names_lost_and_crashed(tmp_path):
    from multilift import sweep_figures, sweep_page, sweep_read

    folder = write_sweep(str(tmp_path / "s"))
    cases, sweep = sweep_read.read_sweep_dir(folder)
    page = sweep_page.render_page(folder, cases, sweep, [])
    assert re.search(r'<span class="badge lost" data-count="1">lost 1</span>', page)
    assert re.search(r'<span class="badge crashed" data-count="1">crashed 1</span>', page)
    # the failed-cases table badges them in their colours, with cases.csv's reason
    assert '<span class="badge lost">lost</span>' in page
    assert "load error above 2 m at t = 1.25 s" in page
    assert sweep_figures.STATUS_STYLES["lost"]["color"] == runio.OUTCOME_COLORS["lost"]
    assert sweep_figures.STATUS_STYLES["crashed"]["color"] == runio.OUTCOME_COLORS["crashed"]
    # and the results index's sweep table
    entry = index.sweep_entry(str(tmp_path), folder)
    table = index.render_sweeps([entry])
    assert 'data-result="lost"><span class="n">1</span> lost' in table
    assert 'data-result="crashed"><span class="n">1</span> crashed' in table


@pytest.mark.skipif(not CLI, reason="needs MULTILIFT_BIN (run through ctest)")
@pytest.mark.parametrize("sets, status", [
    ((f"--set={GROUND[0]}", f"--set={GROUND[1]}"), 5),  # crashed at the ground
    (("--set=termination={max_body_rate: 100}",), 4),  # lost
    (("--set=termination={max_body_rate: 100, stop: false}",), 4),  # lost, run on
])
def test_python_m_multilift_says_lost_and_crashed_as_the_command_line(tmp_path, sets, status):
    # Before: `python3 -m multilift run` said "error: the run failed: ..." and exited 1
    # for a flight lost or crashed, where `multilift run` says "lost: ..." or
    # "crashed: ..." and exits 4 or 5.
    from conftest import PYTHON, python_env
    scenario = FREE_FALL if status == 5 else os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")
    cli = subprocess.run([CLI, "run", scenario, "-o", tmp_path / "cli", "--no-report", *sets],
                         capture_output=True, text=True)
    py = subprocess.run([PYTHON, "-m", "multilift", "run", scenario, "-o", tmp_path / "py",
                         "--no-report", *sets], capture_output=True, text=True, env=python_env())
    assert cli.returncode == status, cli.stderr
    assert py.returncode == status, py.stderr
    assert py.stderr == cli.stderr
    assert ("lost: " if status == 4 else "crashed: ") in py.stderr


@pytest.mark.skipif(not CLI, reason="needs MULTILIFT_BIN (run through ctest)")
def test_a_compression_loss_ends_one_step_after_its_time(tmp_path):
    # docs/scenarios.md, termination.stop: the run ends at the violation's instant, but a
    # step's tension is dated at the step's start and known only at its end.
    paper = os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")
    out = tmp_path / "c"
    r = subprocess.run([CLI, "run", paper, "-o", out, "--no-report",
                        "--set=termination={max_compression: 0.1}"], capture_output=True, text=True)
    assert r.returncode == 4, r.stderr
    summary = json.load(open(out / "summary.json"))
    dt = summary["scenario"]["integrator"]["step"]
    assert summary["outcome"]["t"] == pytest.approx(0.118, abs=1e-12)
    assert summary["t_final"] == pytest.approx(summary["outcome"]["t"] + dt, abs=1e-12)
    last = open(out / "trajectory.csv").read().splitlines()[-1]
    assert float(last.split(",")[0]) == summary["t_final"]
    # Any other criterion ends at its own instant.
    r = subprocess.run([CLI, "run", paper, "-o", out, "--no-report",
                        "--set=termination={max_body_rate: 100}"], capture_output=True, text=True)
    assert r.returncode == 4, r.stderr
    summary = json.load(open(out / "summary.json"))
    assert summary["t_final"] == summary["outcome"]["t"]


@pytest.mark.skipif(not CLI, reason="needs MULTILIFT_BIN (run through ctest)")
def test_python_m_multilift_warns_as_the_command_line_before_the_run(tmp_path):
    # Before: the warnings known before the first step (here log.every rounded to whole
    # steps) were the command line's alone: python -m multilift run, multilift.run and
    # their summary.json left them out.
    from conftest import PYTHON, python_env
    sets = ("--set=log.every=0.0015", "--set=duration=0.01")
    cli = subprocess.run([CLI, "run", FREE_FALL, "-o", tmp_path / "cli", "--no-report", *sets],
                         capture_output=True, text=True)
    py = subprocess.run([PYTHON, "-m", "multilift", "run", FREE_FALL, "-o", tmp_path / "py",
                         "--no-report", *sets], capture_output=True, text=True, env=python_env())
    assert cli.returncode == py.returncode == 0, cli.stderr + py.stderr
    rounded = "log.every = 0.0015 s is not a multiple of integrator.step = 0.001 s"
    assert cli.stderr.startswith("multilift: warning: " + rounded), cli.stderr
    assert py.stderr == cli.stderr
    for side in ("cli", "py"):
        summary = json.load(open(tmp_path / side / "summary.json"))
        assert sum(w.startswith(rounded) for w in summary["warnings"]) == 1, (side, summary)
