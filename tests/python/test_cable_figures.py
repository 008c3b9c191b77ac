"""Cables that go slack in the figures, the replay data and the index (pytest).

    /usr/bin/python3 -m pytest tests/python/test_cable_figures.py

The run folders are the synthetic ones of test_figures.py turned into runs with cables by
cable_fixture.add_cables (the columns slack<i>, distance<i>, xdot<i>_x..z after all the
others, and summary.json "cables"), so no C++ build is needed.
"""

import filecmp
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from cable_fixture import add_cables  # noqa: E402
from test_figures import (PYTHON, check_png, check_svg, cli, env,  # noqa: E402,F401
                          page_data, template, write_synthetic_run)

from multilift import runio  # noqa: E402
from multilift.runio import slack_intervals  # noqa: E402

# t runs over [0, 3] s in 301 rows (0.01 s apart): link 1 starts slack, link 2 is slack
# in the middle, link 3 ends slack.
WINDOWS = {1: [(0.0, 0.4)], 2: [(1.0, 1.5)], 3: [(2.6, 3.5)]}
STEMS = [stem for stem, _ in runio.FIGURE_FILES]


def ids(path):
    return {el.get("id") for el in ET.parse(path).getroot().iter() if el.get("id")}


@pytest.fixture(scope="session")
def cable_run(tmp_path_factory):
    folder = write_synthetic_run(str(tmp_path_factory.mktemp("cab") / "cables"), n=3,
                                 name="cables")
    add_cables(folder, WINDOWS, shrink=0.8, restitution=0.2)
    return folder


@pytest.fixture(scope="session")
def plain_run(tmp_path_factory):
    return write_synthetic_run(str(tmp_path_factory.mktemp("cab") / "plain"), n=3,
                               name="cables")


# -- slack_intervals ------------------------------------------------------------------
def test_slack_intervals_exact():
    t = 0.5 * np.arange(11)  # 0, 0.5, ..., 5: every half-way point is exact
    def flags(*rows):
        s = np.zeros(11)
        s[list(rows)] = 1
        return s

    assert slack_intervals(t, np.zeros(11)) == []
    assert slack_intervals(t, np.ones(11)) == [(0.0, 5.0)]
    # in the middle: from half-way before the first slack row to half-way after the last
    assert slack_intervals(t, flags(3, 4, 5)) == [(1.25, 2.75)]
    # a single row still gives one log step
    assert slack_intervals(t, flags(6)) == [(2.75, 3.25)]
    # starts slack: from t[0]; ends slack: to t[-1]
    assert slack_intervals(t, flags(0, 1, 2)) == [(0.0, 1.25)]
    assert slack_intervals(t, flags(8, 9, 10)) == [(3.75, 5.0)]
    assert slack_intervals(t, flags(0, 4, 5, 10)) == [(0.0, 0.25), (1.75, 2.75), (4.75, 5.0)]
    # the one row of a one-row run, and no rows
    assert slack_intervals([2.0], [1.0]) == [(2.0, 2.0)]
    assert slack_intervals([], []) == []
    # uneven steps; values >= 0.5 are slack; NaN (a diverged row) counts as taut
    t = np.array([0.0, 1.0, 3.0, 4.0, 8.0])
    assert slack_intervals(t, [0, 0.7, 1, 0.2, np.nan]) == [(0.5, 3.5)]
    assert slack_intervals(t, [1, np.nan, 1, 1, 1]) == [(0.0, 0.5), (2.0, 8.0)]
    out = slack_intervals(t, [1, 0, 0, 0, 0])
    assert out == [(0.0, 0.5)] and isinstance(out[0], tuple)
    assert all(isinstance(v, float) for v in out[0])
    with pytest.raises(ValueError):
        slack_intervals([0.0, 1.0], [1.0])


def test_run_reads_the_cable_columns(cable_run, plain_run):
    run = runio.read_run(cable_run)
    assert run.cable_links == [1, 2, 3] and run.has_cables
    assert run.slack_intervals(1) == [(0.0, pytest.approx(0.395))]
    assert run.slack_intervals(2) == [(pytest.approx(0.995), pytest.approx(1.495))]
    assert run.slack_intervals(3) == [(pytest.approx(2.595), 3.0)]
    for i in (1, 2, 3):  # the bands are where the slack column says
        s = run.slack(i)
        for t, flag in zip(run.t, s):
            inside = any(a <= t <= b for a, b in run.slack_intervals(i))
            assert inside == (flag == 1), (i, t, flag)
    d = run.distance(2)
    assert d.min() == pytest.approx(0.8 * run.link_length(2), rel=1e-3)
    np.testing.assert_allclose(d, np.linalg.norm(run.x(2) - run.y, axis=1), atol=1e-12)
    assert run.vehicle_velocity(2).shape == (len(run), 3)
    events = run.cable_events()
    assert [(e["link"], e["kind"]) for e in events] == [(1, "taut"), (2, "slack"),
                                                        (2, "taut"), (3, "slack")]
    assert events[0]["impulse"] == 0.35 and events[1]["impulse"] is None
    assert run.cables["links"][2] == {"link": 2, "restitution": 0.2, "slack_events": 1,
                                      "slack_time": pytest.approx(0.5)}
    assert runio.slack_event_count(run.summary) == 2

    plain = runio.read_run(plain_run)
    assert plain.cable_links == [] and not plain.has_cables
    assert plain.slack(1) is None and plain.distance(1) is None
    assert plain.cables is None and plain.cable_events() == []
    assert runio.slack_event_count(plain.summary) is None


def test_cable_summary_skips_what_it_cannot_read():
    summary = {"cables": {
        "links": [{"link": 2, "restitution": 0.5, "slack_events": 1, "slack_time": 0.1},
                  {"link": "3"}, "junk"],
        "events": [{"t": 0.3, "link": 2, "kind": "taut", "impulse": 0.1},
                   {"t": 0.1234567891, "link": 2, "kind": "slack", "impulse": 9.0},
                   {"t": None, "link": 2, "kind": "slack"},
                   {"t": 0.2, "link": 2, "kind": "sideways"},
                   {"t": 0.2, "link": True, "kind": "slack"}, 7]}}
    cables = runio.cable_summary(summary)
    assert list(cables["links"]) == [2]
    assert cables["events"] == [
        {"t": 0.1234567891, "link": 2, "kind": "slack", "impulse": None},
        {"t": 0.3, "link": 2, "kind": "taut", "impulse": 0.1}]
    assert runio.slack_event_count(summary) == 1
    assert runio.cable_summary({}) is None and runio.cable_summary({"cables": 3}) is None
    del summary["cables"]["links"]
    assert runio.slack_event_count(summary) == 1  # counted from the events


# -- figures --------------------------------------------------------------------------
def test_cable_figures(cable_run, tmp_path):
    from multilift.figures import make_figures
    out = tmp_path / "figures"
    written = make_figures(cable_run, out_dir=str(out), at=1.25)
    assert sorted(written) == sorted(str(out / f"{stem}.{ext}") for stem in
                                     STEMS + ["cables"] for ext in ("png", "svg"))
    check_png(str(out / "cables.png"))
    check_svg(str(out / "cables.svg"))
    bands = {"slack-band-1-1", "slack-band-2-1", "slack-band-3-1"}
    events = {"cable-event-1-taut-1", "cable-event-2-slack-2", "cable-event-3-taut-2",
              "cable-event-4-slack-3"}
    cables = ids(str(out / "cables.svg"))
    assert bands | events | {"cable-distance-1", "cable-distance-2", "cable-distance-3",
                             "cable-taut-length"} <= cables
    assert not any(i.startswith("slack-band-") and i not in bands for i in cables)
    for stem in ("errors", "forces"):  # e_q, e_y and the tensions
        found = ids(str(out / f"{stem}.svg"))
        assert bands | events <= found, (stem, sorted(found))
    for stem in ("load_position", "moments"):
        assert not any(i.startswith(("slack-band", "cable-event"))
                       for i in ids(str(out / f"{stem}.svg")))
    # at t = 1.25 s link 2 is slack and drawn sagging; the others are straight
    snapshot = ids(str(out / "snapshot.svg"))
    assert "slack-cable-2" in snapshot
    assert "slack-cable-1" not in snapshot and "slack-cable-3" not in snapshot
    # at the end link 3 is slack
    make_figures(cable_run, out_dir=str(tmp_path / "end"))
    assert "slack-cable-3" in ids(str(tmp_path / "end" / "snapshot.svg"))


def test_bands_and_event_lines_are_where_the_run_says(cable_run):
    from matplotlib.figure import Figure
    from multilift import figures
    run = runio.read_run(cable_run)
    marks = figures._cable_marks(run)
    ax = Figure().subplots()
    handles = figures._shade_cables(ax, marks)
    spans = {p.get_gid(): p for p in ax.patches}
    for i in (1, 2, 3):
        [(t0, t1)] = slack_intervals(run.t, run.slack(i))
        xs = np.asarray(spans[f"slack-band-{i}-1"].get_xy())[:, 0]
        assert (xs.min(), xs.max()) == (t0, t1)
    lines = {ln.get_gid(): ln for ln in ax.lines}
    for j, e in enumerate(run.cable_events()):
        ln = lines[f"cable-event-{j + 1}-{e['kind']}-{e['link']}"]
        assert list(ln.get_xdata()) == [e["t"], e["t"]]
        assert ln.get_linestyle() == (":" if e["kind"] == "slack" else "-")
        assert ln.get_color() == figures.vehicle_color(e["link"])
    assert [h.get_label() for h in handles] == ["link 1 slack", "link 2 slack",
                                                "link 3 slack", "link goes slack",
                                                "link snaps taut"]


def test_runs_without_slack_get_todays_figures(plain_run, tmp_path):
    """Cable columns that never go slack and no events change none of the five figures
    (byte for byte, PNG and SVG); only cables.png/.svg is added. A run without cable
    columns gets no cable figure and no cable marks."""
    from multilift.figures import make_figures
    taut = str(tmp_path / "taut")
    shutil.copytree(plain_run, taut)
    add_cables(taut, {})
    with open(os.path.join(taut, "summary.json")) as fh:
        assert json.load(fh)["cables"]["events"] == []
    for at in (None, 1.25):
        a, b = tmp_path / f"plain-{at}", tmp_path / f"taut-{at}"
        plain = make_figures(plain_run, out_dir=str(a), at=at)
        make_figures(taut, out_dir=str(b), at=at)
        assert sorted(os.path.basename(p) for p in plain) == sorted(
            f"{stem}.{ext}" for stem in STEMS for ext in ("png", "svg"))
        for name in (os.path.basename(p) for p in plain):
            assert filecmp.cmp(a / name, b / name, shallow=False), name
            if name.endswith(".svg"):
                assert not any(i.startswith(("slack-", "cable-")) for i in ids(a / name))
        assert (b / "cables.png").exists() and not (a / "cables.png").exists()


def test_cable_curve_sags_down_to_its_length():
    from multilift.figures import cable_curve, sag_depth
    a, b = np.array([0.0, 0.0, -1.0]), np.array([0.8, 0.0, 0.0])
    d = float(np.linalg.norm(b - a))
    for length in (d, 0.9 * d):  # taut (and a taut one drawn shorter): straight
        c = cable_curve(a, b, length)
        np.testing.assert_allclose(c, a + np.linspace(0, 1, 25)[:, None] * (b - a))
    c = cable_curve(a, b, 1.25 * d, points=401)
    np.testing.assert_allclose(c[0], a)
    np.testing.assert_allclose(c[-1], b)
    arc = np.sum(np.linalg.norm(np.diff(c, axis=0), axis=1))
    assert arc == pytest.approx(1.25 * d, rel=1e-4)
    chord = a + np.linspace(0, 1, 401)[:, None] * (b - a)
    assert np.all(c[1:-1, 2] > chord[1:-1, 2])  # e3 points down: the cable hangs below
    np.testing.assert_allclose(c[:, 1], 0.0, atol=1e-12)  # in the vertical plane
    # the sag grows as the distance shrinks, to l/2 when the ends meet
    sags = [sag_depth(f, 1.0) for f in (1.0, 0.9, 0.5, 0.1, 0.0)]
    assert sags[0] == 0 and all(x < y for x, y in zip(sags, sags[1:]))
    assert sags[-1] == pytest.approx(0.5)
    # vehicle right above the load: the cable hangs to one side
    c = cable_curve([0, 0, -0.5], [0, 0, 0], 1.0)
    assert np.all(np.isfinite(c)) and np.max(np.abs(c[:, :2])) > 0.1


def test_some_links_are_cables_read_through_the_log_schema(tmp_path):
    """A run of the CLI (1 s of the paper's scenario) whose links 2 and 4 are cables, with
    the channels slack, distance, x_dot in summary.json's log schema as the simulator
    writes them."""
    from multilift.figures import make_figures
    from multilift.replay import replay_data
    folder = cli(str(tmp_path / "paper"))
    add_cables(folder, {2: [(0.3, 0.6)], 4: [(0.8, 2.0)]}, links=[2, 4])
    run = runio.read_run(folder)
    assert run.cable_links == [2, 4]
    assert run.channel("slack", 2) is not None and run.channel("slack", 1) is None
    assert run.channel("x_dot", 4).shape == (len(run), 3)
    assert run.slack(1) is None and run.distance(3) is None
    assert [len(run.slack_intervals(i)) for i in (1, 2, 3, 4)] == [0, 1, 0, 1]
    assert run.slack_intervals(4)[0][1] == run.t[-1]  # ends slack
    out = tmp_path / "figures"
    make_figures(folder, out_dir=str(out), at=0.45)
    found = ids(str(out / "cables.svg"))
    assert {"cable-distance-2", "cable-distance-4", "slack-band-2-1", "slack-band-4-1"} <= found
    assert not any(i.startswith(("cable-distance-1", "cable-distance-3")) for i in found)
    assert "slack-cable-2" in ids(str(out / "snapshot.svg"))
    data = replay_data(run)
    assert [v["slack"] is not None for v in data["vehicles"]] == [False, True, False, True]
    assert [c["link"] for c in data["cables"]["links"]] == [2, 4]


# -- replay data and index ------------------------------------------------------------
def test_replay_data_of_a_cable_run(cable_run, plain_run, template, tmp_path):
    from multilift.replay import replay_data, write_replay
    run = runio.read_run(cable_run)
    data = page_data(write_replay(cable_run, template, out=str(tmp_path / "r.html")))
    assert data["cables"]["links"][1] == {"link": 2, "restitution": 0.2, "slack_events": 1,
                                          "slack_time": 0.5}
    assert data["cables"]["events"] == [dict(e) for e in run.cable_events()]
    for i, v in enumerate(data["vehicles"], start=1):
        assert v["slack"] == [int(s) for s in run.slack(i)]
        assert v["distance"] == pytest.approx(run.distance(i), rel=1e-6)
        assert np.ravel(v["slack_intervals"]) == pytest.approx(
            np.ravel(run.slack_intervals(i)), abs=1e-9)
        assert len(v["slack_intervals"]) == 1
    plain = replay_data(runio.read_run(plain_run))
    assert plain["cables"] is None
    assert all(v["slack"] is None and v["distance"] is None and v["slack_intervals"] is None
               for v in plain["vehicles"])


def test_index_counts_slack_events(cable_run, plain_run, tmp_path):
    results = tmp_path / "results"
    shutil.copytree(cable_run, results / "cab")
    shutil.copytree(plain_run, results / "plain")
    r = subprocess.run([PYTHON, "-m", "multilift.report", str(results / "cab"),
                        "--no-replay", "--index", str(results)], env=env(),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    page = (results / "index.html").read_text()
    assert page.count('class="slack-count"') == 1
    assert 'data-slack-events="2">2 slack events, 1.30 s slack in all</span>' in page
    assert 'href="cab/figures/cables.png"' in page
    assert "plain/figures/cables" not in page
