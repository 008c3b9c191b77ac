"""Figures, replay page and index of run folders (pytest, Debian's python3-pytest).

    /usr/bin/python3 -m pytest tests/python

Uses a real short run when the CLI is built (build/multilift, or $MULTILIFT_BIN) and
synthetic run folders otherwise, including one with every optional controller column.
The replay template is $MULTILIFT_REPLAY_TEMPLATE or build/viewer/replay-template.html;
without it a minimal stand-in with the same data block is used.
"""

import html
import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import PYTHON, REPO
from conftest import python_env as env  # also for test_cable_figures

from multilift import runio
from multilift.replay import MAX_FRAMES, PLACEHOLDER, flag_intervals

CLI = os.environ.get("MULTILIFT_BIN", os.path.join(REPO, "build", "multilift"))
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="session")
def template(tmp_path_factory):
    path = os.environ.get("MULTILIFT_REPLAY_TEMPLATE",
                          os.path.join(REPO, "build", "viewer", "replay-template.html"))
    if os.path.exists(path):
        return path
    stand_in = tmp_path_factory.mktemp("template") / "replay-template.html"
    stand_in.write_text(
        "<!doctype html><html><body><h1>replay</h1>"
        f'<script id="multilift-data" type="application/json">{PLACEHOLDER}</script>'
        "<script>var d = JSON.parse(document.getElementById('multilift-data')"
        ".textContent);</script></body></html>\n")
    return str(stand_in)


def write_synthetic_run(folder, n=2, rows=301, controller_columns=True, name="synthetic",
                        edit=None):
    """A run folder shaped like `multilift run` output: a load circling, vehicles above.
    `edit(cols)` may change or add columns (name -> array) before they are written."""
    os.makedirs(folder, exist_ok=True)
    t = np.linspace(0.0, 3.0, rows)
    y = np.column_stack([np.cos(t), np.sin(t), -0.5 * t])
    v = np.column_stack([-np.sin(t), np.cos(t), -0.5 * np.ones_like(t)])
    yd = y + np.column_stack([np.exp(-2 * t), 0 * t, 0.1 * np.exp(-t)])
    cols = {"t": t}
    for k, a in enumerate("xyz"):
        cols[f"y_{a}"], cols[f"v_{a}"], cols[f"yd_{a}"] = y[:, k], v[:, k], yd[:, k]
    lengths = [0.6 + 0.2 * i for i in range(n)]
    per = []
    for i in range(1, n + 1):
        th = 2 * np.pi * (i - 1) / n + 0.3 * np.sin(2 * t)
        phi = np.radians(30.0)
        q = np.column_stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi),
                             np.full_like(t, np.cos(phi))])
        ang = 0.8 * t + i
        c, s = np.cos(ang), np.sin(ang)
        R = np.zeros((rows, 3, 3))
        R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
        d = {}
        for k, a in enumerate("xyz"):
            d[f"q{i}_{a}"] = q[:, k]
            d[f"w{i}_{a}"] = 0.1 * q[:, (k + 1) % 3]
        for r in range(3):
            for cc in range(3):
                d[f"R{i}_{r + 1}{cc + 1}"] = R[:, r, cc]
        for k, a in enumerate("xyz"):
            d[f"W{i}_{a}"] = 0.01 * t
        d[f"f{i}"] = 8.0 + np.sin(t + i)
        for a in "xyz":
            d[f"M{i}_{a}"] = 0.0 * t
        d[f"tension{i}"] = 2.0 + 0.5 * np.cos(t * i)
        if controller_columns:
            for k, a in enumerate("xyz"):
                d[f"qd{i}_{a}"] = q[:, k]
            d[f"e_q{i}"] = 0.5 * np.exp(-t * i)
            d[f"e_w{i}"] = 0.2 * np.exp(-t)
            d[f"e_R{i}"] = 0.3 * np.exp(-t)
            d[f"e_W{i}"] = 0.1 * np.exp(-t)
            d[f"psi{i}"] = 170.0 * np.exp(-1.5 * t) + 0.01
            for a in "xyz":
                d[f"mu{i}_{a}"] = 0.0 * t
        per.append((i, q, d))
    for i, q, d in per:
        cols.update(d)
    if controller_columns:
        cols["e_y"] = np.linalg.norm(y - yd, axis=1)
    cols["energy"] = 0.0 * t
    cols["kinetic_internal"] = 0.0 * t
    cols["power"] = 0.0 * t
    for i, q, d in per:
        x = y - lengths[i - 1] * q
        for k, a in enumerate("xyz"):
            cols[f"x{i}_{a}"] = x[:, k]
    if edit is not None:
        edit(cols)
    names = list(cols)
    data = np.column_stack([cols[k] for k in names])
    with open(os.path.join(folder, "trajectory.csv"), "w") as fh:
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.17g")
    summary = {
        "multilift_version": "test", "status": "ok", "steps": rows, "t_final": float(t[-1]),
        "wall_seconds": 0.01, "scenario_file": f"scenarios/{name}.yaml",
        "scenario": {"name": name, "controller": {"type": "relative-formation"},
                     "vehicles": [{"link_length": l} for l in lengths]},
        "final_state": {}, "figures": {"e_y_final": float(cols["e_y"][-1])
                                       if "e_y" in cols else 0.0},
    }
    with open(os.path.join(folder, "summary.json"), "w") as fh:
        json.dump(summary, fh)
    return folder


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory):
    """A real 2 s run of scenarios/free-fall-check.yaml (skipped when the CLI is missing)."""
    if not os.path.exists(CLI):
        pytest.skip(f"{CLI} is not built")
    folder = str(tmp_path_factory.mktemp("cli") / "free-fall-check")
    subprocess.run([CLI, "run", os.path.join(REPO, "scenarios", "free-fall-check.yaml"),
                    "-o", folder], check=True, capture_output=True)
    return folder


PAPER = os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")
# Rotors on vehicle 1 only: the run has a saturated vehicle next to ones whose thrusts go
# negative, and thrust_min > 0 so that 4 thrust_min is not trivially 0.
ROTORS_1 = "vehicles.1.rotors={thrust_min: 0.5, thrust_max: 6, time_constant: 0.03}"


def cli(folder, *sets):
    """A 1 s run of the paper's scenario made by the CLI, without figures or replay."""
    if not os.path.exists(CLI):
        pytest.skip(f"{CLI} is not built")
    args = [CLI, "run", PAPER, "--set", "duration=1"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args + ["-o", folder, "--no-report"], check=True, capture_output=True)
    return folder


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory):
    """No rotors: negative thrusts and links in compression early on."""
    return cli(str(tmp_path_factory.mktemp("cli") / "paper"))


@pytest.fixture(scope="session")
def rotor_run(tmp_path_factory):
    return cli(str(tmp_path_factory.mktemp("cli") / "rotors"), ROTORS_1)


def page_data(path):
    """The data block embedded in a replay page, decoded."""
    page = open(path, encoding="utf-8").read()
    start = page.index('<script id="multilift-data" type="application/json">')
    return json.loads(page[start:].split(">", 1)[1].split("</script>", 1)[0])


def svg_ids(path):
    return {el.get("id") for el in ET.parse(path).getroot().iter() if el.get("id")}


@pytest.fixture(scope="session")
def closed_loop_run(tmp_path_factory):
    return write_synthetic_run(str(tmp_path_factory.mktemp("syn") / "closed-loop"), n=3)


@pytest.fixture(scope="session")
def open_loop_run(tmp_path_factory):
    return write_synthetic_run(str(tmp_path_factory.mktemp("syn") / "open-loop"), n=1,
                               controller_columns=False, name="bare")


def check_png(path):
    with open(path, "rb") as fh:
        head = fh.read(8)
    assert head == PNG_SIGNATURE, f"{path}: not a PNG"
    assert os.path.getsize(path) > 15_000, f"{path}: only {os.path.getsize(path)} bytes"
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] >= 400 and img.shape[1] >= 400, img.shape
    gray = img[..., :3].mean(axis=2)
    assert gray.std() > 0.05, f"{path}: nearly uniform image (std {gray.std():.4f})"
    assert (gray < 0.5).mean() > 0.003, f"{path}: hardly anything drawn"


def check_svg(path):
    assert os.path.getsize(path) > 5_000, f"{path}: only {os.path.getsize(path)} bytes"
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg"), root.tag
    assert len(list(root.iter())) > 50, f"{path}: almost empty SVG"


def figure_paths(run_dir):
    return [os.path.join(run_dir, "figures", f"{stem}.{ext}")
            for stem, _ in runio.FIGURE_FILES for ext in ("png", "svg")]


# ------------------------------------------------------------------------------------
def test_package_import_is_light():
    code = ("import sys, multilift; "
            "bad = [m for m in ('numpy', 'matplotlib', 'multilift._multilift') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([PYTHON, "-c", code], env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_runio_reads_columns(closed_loop_run, open_loop_run):
    run = runio.read_run(closed_loop_run)
    assert run.n == 3 and run.name == "synthetic"
    assert run.has_psi and run.has_e_q
    assert run.R(2).shape == (len(run), 3, 3)
    bare = runio.read_run(open_loop_run)
    assert bare.n == 1 and not bare.has_psi and not bare.has_e_q
    ey = bare.e_y()  # computed from y and y_d
    assert ey is not None and ey[0] > 0.9
    # vehicle position from y - l q when the x columns are absent
    np.testing.assert_allclose(bare.y - bare.link_length(1) * bare.q(1), bare.x(1), atol=1e-12)


def test_a_csv_without_schema_needs_the_compiled_module(closed_loop_run, cli_run, tmp_path):
    # The synthetic folders have no summary.json "log": their schema comes from the
    # header, which only the compiled module can read. Hidden, it is a clear error; a
    # folder with its schema (the CLI's) reads without it.
    code = ("import sys; sys.modules['multilift._multilift'] = None\n"
            "from multilift import runio\n"
            "run = runio.read_run(sys.argv[2])\n"
            "assert run.channel('psi', 1) is None and run.q(1).shape == (len(run), 3)\n"
            "try:\n    run.psi\nexcept AttributeError as e:\n    print('psi:', e)\n"
            "try:\n    runio.read_run(sys.argv[1])\n"
            "except runio.RunError as e:\n    print(e)\n")
    r = subprocess.run([PYTHON, "-c", code, closed_loop_run, cli_run], env=env(),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "psi: 'Run' has no attribute or channel 'psi'" in r.stdout
    assert "known only with the compiled module" in r.stdout
    assert os.path.join(closed_loop_run, "trajectory.csv") in r.stdout
    assert "no log schema" in r.stdout and "multilift._multilift" in r.stdout


def test_runio_rejects_non_runs(tmp_path):
    with pytest.raises(runio.RunError, match="trajectory.csv"):
        runio.read_run(str(tmp_path))


def test_a_corrupt_csv_is_named_at_its_line_and_column(tmp_path):
    # Before: numpy's words, "could not convert string 'abc' to float64 at row 4, column
    # 8." (rows from 0 after the header, columns from 1), or "... changed from 4 to 3 at
    # row 2; use `usecols` ...".
    path = tmp_path / "trajectory.csv"
    rows = ["t,y_x,y_y,y_z", "0,1,2,3", "0.1,1,2,3", "0.2,1,abc,3", "0.3,1,2,3"]
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(runio.RunError) as e:
        runio.read_csv(str(path))
    assert str(e.value) == f"{path}:4: column 3 (y_y): 'abc' is not a number"
    rows[3] = "0.2,1,2"
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(runio.RunError) as e:
        runio.read_csv(str(path))
    assert str(e.value) == f"{path}:4: a row of 3 cells, where the header has 4 columns"
    rows[3] = "0.2,1,2,3"
    path.write_text("\n".join(rows) + "\n")
    assert runio.read_csv(str(path))[1]["y_y"].tolist() == [2, 2, 2, 2]


@pytest.mark.parametrize("which", ["closed_loop_run", "open_loop_run", "cli_run"])
def test_every_figure_is_a_valid_image(which, request):
    from multilift.figures import make_figures
    run_dir = request.getfixturevalue(which)
    written = make_figures(run_dir)
    expected = figure_paths(run_dir)
    assert sorted(written) == sorted(expected)
    for path in expected:
        assert os.path.exists(path), path
        (check_png if path.endswith(".png") else check_svg)(path)


def test_snapshot_time_option(closed_loop_run, tmp_path):
    import matplotlib.image as mpimg
    from multilift.figures import make_figures
    early, late = tmp_path / "early", tmp_path / "late"
    assert len(make_figures(closed_loop_run, out_dir=str(early), at=1.0)) == \
        2 * len(runio.FIGURE_FILES)
    make_figures(closed_loop_run, out_dir=str(late))
    check_png(str(early / "snapshot.png"))
    a = mpimg.imread(str(early / "snapshot.png"))
    b = mpimg.imread(str(late / "snapshot.png"))
    assert a.shape != b.shape or np.abs(a - b).mean() > 1e-3, "--at did not change the view"


def test_report_cli_writes_figures_and_replay(closed_loop_run, template):
    r = subprocess.run([PYTHON, "-m", "multilift.report", closed_loop_run, "--template",
                        template], env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for path in figure_paths(closed_loop_run):
        assert os.path.exists(path)
    page = open(os.path.join(closed_loop_run, "replay.html"), encoding="utf-8").read()
    assert PLACEHOLDER not in page
    start = page.index('<script id="multilift-data" type="application/json">')
    block = page[start:].split(">", 1)[1].split("</script>", 1)[0]
    data = json.loads(block)
    assert data["n"] == 3 and len(data["vehicles"]) == 3
    assert len(data["t"]) == data["frames_logged"] == 301
    assert len(data["vehicles"][0]["R"]) == 9 * 301
    assert data["vehicles"][1]["psi"] is not None


def test_replay_decimates_and_escapes(tmp_path, template):
    from multilift.replay import write_replay
    run_dir = write_synthetic_run(str(tmp_path / "long"), n=2, rows=12_001,
                                  name="evil</script><!--")
    out = write_replay(run_dir, template)
    page = open(out, encoding="utf-8").read()
    tpl = open(template, encoding="utf-8").read()
    assert page.lower().count("</script") == tpl.lower().count("</script")
    start = page.index('<script id="multilift-data" type="application/json">')
    block = page[start:].split(">", 1)[1].split("</script>", 1)[0]
    data = json.loads(block)
    assert data["name"] == "evil</script><!--"
    assert len(data["t"]) <= MAX_FRAMES
    assert data["t"][0] == 0.0 and data["t"][-1] == pytest.approx(3.0)
    assert data["frames_logged"] == 12_001


def test_missing_matplotlib_exits_4_and_keeps_replay(open_loop_run, template):
    hide = ("import sys, runpy; sys.modules['matplotlib'] = None; "
            "sys.argv = ['multilift.report'] + sys.argv[1:]; "
            "runpy.run_module('multilift.report', run_name='__main__')")
    replay = os.path.join(open_loop_run, "replay.html")
    if os.path.exists(replay):
        os.remove(replay)
    r = subprocess.run([PYTHON, "-c", hide, open_loop_run, "--template", template],
                       env=env(), capture_output=True, text=True)
    assert r.returncode == 4, r.stdout + r.stderr
    assert "python3-matplotlib is not installed" in r.stderr
    assert "trajectory.csv is kept" in r.stderr
    assert os.path.exists(replay)
    assert os.path.exists(os.path.join(open_loop_run, "trajectory.csv"))


def test_report_errors_are_clear(tmp_path, template):
    r = subprocess.run([PYTHON, "-m", "multilift.report", str(tmp_path / "nowhere")],
                       env=env(), capture_output=True, text=True)
    # 5: the folder is no run (what `multilift plot` reports as bad input, exit 2).
    assert r.returncode == 5 and "multilift:" in r.stderr and "nowhere" in r.stderr
    run_dir = write_synthetic_run(str(tmp_path / "r"), n=1, rows=20)
    r = subprocess.run([PYTHON, "-m", "multilift.report", run_dir, "--no-figures",
                        "--template", str(tmp_path / "missing.html")],
                       env=env(), capture_output=True, text=True)
    assert r.returncode == 1 and "template" in r.stderr
    r = subprocess.run([PYTHON, "-m", "multilift.report"], env=env(), capture_output=True,
                       text=True)
    assert r.returncode == 2


def test_index_lists_every_run(tmp_path, template):
    results = tmp_path / "results"
    a = write_synthetic_run(str(results / "alpha"), n=2, rows=50, name="alpha-run")
    b = write_synthetic_run(str(results / "beta"), n=1, rows=50, controller_columns=False,
                            name="beta-run")
    r = subprocess.run([PYTHON, "-m", "multilift.report", a, "--template", template,
                        "--index", str(results)], env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    page = (results / "index.html").read_text()
    assert "alpha-run" in page and "beta-run" in page
    assert 'href="alpha/replay.html"' in page
    assert 'src="alpha/figures/snapshot.png"' in page
    assert 'href="beta/trajectory.csv"' in page
    # final errors of the closed-loop run: |e_y|, psi, e_q columns
    assert "°" in page
    assert os.path.exists(os.path.join(b, "trajectory.csv"))


def test_index_links_are_percent_encoded(tmp_path):
    """A run folder named run#1 or 50% is a path: unencoded, '#' starts a fragment and
    '%' an escape, and the links lead nowhere."""
    from multilift.index import write_index
    results = tmp_path / "results"
    for folder in ("run#1", "50% mass", "a&b"):
        write_synthetic_run(str(results / folder), n=1, rows=20, name="r" + str(len(folder)))
        (results / folder / "replay.html").write_text("<html></html>")
    write_index(str(results))
    page = (results / "index.html").read_text()
    assert 'href="run%231/replay.html"' in page
    assert 'href="50%25%20mass/trajectory.csv"' in page
    assert 'href="a%26b/summary.json"' in page
    assert 'href="run#1/' not in page and 'href="50% mass/' not in page


# -- moments, rotor limits, intervals, warnings ---------------------------------------
@pytest.mark.parametrize("which", ["paper_run", "rotor_run"])
def test_moments_figure_and_rotor_marks(which, request, tmp_path):
    from multilift.figures import make_figures
    run_dir = request.getfixturevalue(which)
    out = tmp_path / "figures"
    written = make_figures(run_dir, out_dir=str(out))
    assert sorted(written) == sorted(str(out / f"{stem}.{ext}") for stem, _ in
                                     runio.FIGURE_FILES for ext in ("png", "svg"))
    check_png(str(out / "moments.png"))
    check_svg(str(out / "moments.svg"))
    moments, forces = svg_ids(str(out / "moments.svg")), svg_ids(str(out / "forces.svg"))
    assert "body-rate-bound" in moments
    rotor_marks = {"rotor-limit-1-min", "rotor-limit-1-max", "thrust-command-1"}
    if which == "rotor_run":
        assert rotor_marks <= forces, sorted(forces)
        assert "moment-command-1" in moments
        # vehicles 2-4 have no rotors: neither limits nor commands of their own
        assert not any(i.startswith(("rotor-limit-2", "thrust-command-2")) for i in forces)
    else:
        assert not any(i.startswith(("rotor-limit", "thrust-command")) for i in forces)
        assert not any(i.startswith("moment-command") for i in moments)


def test_thrust_limits_are_four_times_the_rotor_limits(rotor_run, paper_run):
    from multilift.replay import replay_data
    run = runio.read_run(rotor_run)
    rotors = run.summary["scenario"]["vehicles"][0]["rotors"]
    assert (rotors["thrust_min"], rotors["thrust_max"]) == (0.5, 6.0)
    assert run.thrust_limits(1) == (4 * 0.5, 4 * 6.0)
    assert [run.thrust_limits(i) for i in (2, 3, 4)] == [None, None, None]
    data = replay_data(run)
    assert [v["thrust_limits"] for v in data["vehicles"]] == [[2.0, 24.0], None, None, None]
    assert all(v["thrust_limits"] is None
               for v in replay_data(runio.read_run(paper_run))["vehicles"])


def test_flag_intervals():
    t = np.linspace(0.0, 1.0, 11)
    flag = np.zeros(11, dtype=bool)
    flag[[0, 1, 5, 9, 10]] = True
    np.testing.assert_allclose(flag_intervals(t, flag),
                               [[0.0, 0.15], [0.45, 0.55], [0.85, 1.0]], atol=1e-12)
    assert flag_intervals(t, np.zeros(11, dtype=bool)) == []
    assert flag_intervals(t, np.ones(11, dtype=bool)) == [[0.0, 1.0]]


def interval_tolerance(run, intervals):
    """How far the summed intervals may be from the summary's time.

    The summary counts every integrator step; the intervals come from the CSV rows, one
    every log.every seconds. Each end of an interval is placed half-way between the rows
    on either side of the change, so it is off by at most half a log step: one log step
    per interval. An episode shorter than a log step may also fall between two rows and
    be missed (or merge two intervals into one), which two more log steps allow for.
    """
    h = float(np.median(np.diff(run.t)))
    return h * (len(intervals) + 2)


def test_intervals_find_the_compression_of_the_paper_run(paper_run):
    from multilift.replay import replay_data
    run = runio.read_run(paper_run)
    figures = run.summary["figures"]
    union = replay_data(run)["intervals"]
    assert "saturated" not in union  # no rotors: nothing to cut
    compressed = 0
    for i in range(1, run.n + 1):
        time = figures[f"compression_time{i}"]
        mine = flag_intervals(run.t, run.tension(i) < 0)
        if time > 0:
            compressed += 1
            assert mine, f"vehicle {i}: compression_time {time} s but no interval"
            total = sum(b - a for a, b in mine)
            assert abs(total - time) <= interval_tolerance(run, mine), (i, total, time)
            for a, b in mine:  # the page's union covers each vehicle's interval
                assert any(lo <= a and b <= hi for lo, hi in union["compression"]), (a, b)
        elif figures[f"min_tension{i}"] >= 0:
            assert mine == []
    assert compressed >= 1, "the paper's run compresses a link early on"
    assert union["negative_thrust"], "the paper's run has negative thrusts"
    assert all(b <= 0.5 for a, b in union["compression"] + union["negative_thrust"])


def test_intervals_find_the_saturation_of_a_rotor_run(rotor_run):
    from multilift.replay import replay_data
    run = runio.read_run(rotor_run)
    time = run.summary["figures"]["saturation_time1"]
    intervals = replay_data(run)["intervals"]["saturated"]
    assert time > 0 and intervals
    total = sum(b - a for a, b in intervals)
    assert abs(total - time) <= interval_tolerance(run, intervals), (total, time)


def test_short_interval_survives_decimation(tmp_path, template):
    from multilift.replay import frame_indices, write_replay
    rows = 12_001
    shown = set(frame_indices(rows).tolist())
    blip = next(k for k in range(7000, rows) if k not in shown)  # a row the page skips

    def one_row_of_compression(cols):
        cols["tension2"] = cols["tension2"].copy()
        cols["tension2"][blip] = -0.5

    run_dir = write_synthetic_run(str(tmp_path / "blip"), n=2, rows=rows,
                                  edit=one_row_of_compression)
    data = page_data(write_replay(run_dir, template))
    run = runio.read_run(run_dir)
    assert len(data["t"]) <= MAX_FRAMES and run.t[blip] not in data["t"]
    h = run.t[1] - run.t[0]
    [(a, b)] = data["intervals"]["compression"]
    assert a < run.t[blip] < b
    assert b - a == pytest.approx(h, rel=1e-6)
    assert data["intervals"]["negative_thrust"] == []


def test_wind_figure_only_for_runs_with_wind(tmp_path, open_loop_run):
    from multilift.figures import make_figures

    def gusts(cols):
        t = cols["t"]
        cols["wind_x"], cols["wind_y"], cols["wind_z"] = 2 + np.sin(t), 0.5 * t, 0 * t

    windy = write_synthetic_run(str(tmp_path / "windy"), n=1, rows=200, edit=gusts)
    written = make_figures(windy)
    for ext in ("png", "svg"):
        path = os.path.join(windy, "figures", f"wind.{ext}")
        assert path in written
        (check_png if ext == "png" else check_svg)(path)
    assert not any("wind." in p for p in make_figures(open_loop_run))


def test_replay_data_carries_the_warnings(paper_run, closed_loop_run, template, tmp_path):
    from multilift.replay import replay_data, write_replay
    run = runio.read_run(paper_run)
    assert run.warnings and run.warnings == run.summary["warnings"]
    data = page_data(write_replay(paper_run, template, out=str(tmp_path / "r.html")))
    assert data["warnings"] == run.warnings
    assert data["intervals"]["compression"]
    old = replay_data(runio.read_run(closed_loop_run))  # a summary without the key
    assert old["warnings"] is None
    assert old["intervals"] == {"compression": [], "negative_thrust": []}


def test_index_shows_the_warnings(tmp_path, paper_run):
    results = tmp_path / "results"
    shutil.copytree(paper_run, results / "paper")
    write_synthetic_run(str(results / "older"), n=1, rows=30, name="older-run")
    r = subprocess.run([PYTHON, "-m", "multilift.report", "--index", str(results)],
                       env=env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    page = (results / "index.html").read_text()
    warnings = json.loads((results / "paper" / "summary.json").read_text())["warnings"]
    assert warnings
    assert f"{len(warnings)} warning{'s' if len(warnings) > 1 else ''}:" in page
    assert f'<span class="warn-count">{len(warnings)}</span>' in page
    for w in warnings:
        assert f"<li>{html.escape(w)}</li>" in page, w
    # one list of warnings: the older run (no "warnings" in its summary) has none
    assert page.count('class="warnings-row"') == 1
    assert page.count("<li>") == len(warnings)


def test_a_snapshot_time_outside_the_run_is_warned_of(cli_run, tmp_path, template):
    # Before: `plot DIR --at 50` on a 2 s run drew the last row without a word.
    import shutil
    folder = tmp_path / "run"
    shutil.copytree(cli_run, folder)
    r = subprocess.run([CLI, "plot", str(folder), "--at", "50"], capture_output=True, text=True,
                       env={**os.environ, "MULTILIFT_REPLAY_TEMPLATE": template})
    assert r.returncode == 0, r.stderr
    assert ("multilift: warning: --at 50 s is outside the run's rows (0 to 2 s): the snapshot "
            "is at 2 s") in r.stderr, r.stderr
    r = subprocess.run([CLI, "plot", str(folder), "--at", "1"], capture_output=True, text=True,
                       env={**os.environ, "MULTILIFT_REPLAY_TEMPLATE": template})
    assert r.returncode == 0 and "warning" not in r.stderr, r.stderr


def test_a_diverged_failed_run_draws_without_warnings_and_a_short_title(tmp_path):
    """A run that failed far out (its load and vehicles 1e45 m away): before, the
    snapshot's view box centre ± half rounded to one number (matplotlib warned of
    identical limits on stderr), and the title carried the whole error message, cut off
    at both ends of the figure. The title now says when the run failed; the message
    stays in summary.json and on the replay page."""
    import warnings
    from multilift.figures import make_figures

    def far(cols):
        for name in list(cols):
            if name[:1] in ("y", "x") and name[-2:] in ("_x", "_y", "_z"):
                cols[name] = cols[name] + 1e45
    folder = write_synthetic_run(str(tmp_path / "far"), edit=far)
    path = os.path.join(folder, "summary.json")
    with open(path) as fh:
        summary = json.load(fh)
    summary["status"] = ("the control law overflowed (non-finite feedforward terms): the "
                         "closed loop is diverging at t = 3 s")
    with open(path, "w") as fh:
        json.dump(summary, fh)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        written = make_figures(folder)
    svg = open(os.path.join(folder, "figures", "snapshot.svg"), encoding="utf-8").read()
    assert "synthetic [failed at t = 3 s]: snapshot" in svg
    assert "overflowed" not in svg
    assert len(written) == 2 * len(runio.FIGURE_FILES)


def test_a_trajectory_with_a_header_alone_is_read_without_numpys_warning(tmp_path):
    """A run that failed at its first row leaves trajectory.csv with its header alone:
    read as no rows, and said once ("no data rows" where figures are asked for), without
    numpy's "loadtxt: input contained no data" UserWarning on stderr besides."""
    import warnings
    path = tmp_path / "trajectory.csv"
    path.write_text("t,y_x,y_y,y_z\n", encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        names, columns = runio.read_csv(str(path))
    assert names == ["t", "y_x", "y_y", "y_z"] and columns["t"].shape == (0,)


def test_a_simplified_run_has_no_attitude_error_to_show(tmp_path):
    # The simplified model's vehicles have no attitude; its psi columns hold 0. The index
    # showed "final max Ψ_i 0.00 °" and the errors figure four flat lines at 0, which read
    # as perfect tracking.
    folder = cli(str(tmp_path / "simplified"), "controller.model=simplified")
    run = runio.read_run(folder)
    assert not run.attitude_modelled and not run.has_psi
    assert np.all(run.channel("psi", 1) == 0.0)  # what the log holds
    errors = run.final_errors()
    assert errors["psi_max_deg"] is None and errors["e_y"] is not None
    full = runio.read_run(cli(str(tmp_path / "full")))
    assert full.attitude_modelled and full.has_psi
    assert full.final_errors()["psi_max_deg"] > 0.0


def test_a_long_title_stays_within_its_figure():
    # "rigid-box-n4-cables-turn [failed at t = 0.506 s]: cables, distance over length (1:
    # taut, below: slack)" ran off the left edge of the 8.6 in cables figure.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from multilift.figures import _title

    title = "rigid-box-n4-cables-turn [failed at t = 0.506 s]"
    what = "cables, distance over length (1: taut, below: slack)"

    def extent(put):
        fig = Figure(figsize=(8.6, 4.0))
        canvas = FigureCanvasAgg(fig)
        ax = fig.subplots()
        # The legend beside the axes, as the cables figure has it: the axes, over which the
        # title is centred, are narrower than the figure.
        for i in range(1, 5):
            ax.plot([0, 1], [1, 1], label=f"cable {i}, slack intervals shaded")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        put(ax)
        fig.tight_layout()
        canvas.draw()
        box = ax.title.get_window_extent(canvas.get_renderer())
        return box.x0, box.x1, fig.bbox.width

    x0, x1, width = extent(lambda ax: ax.set_title(f"{title}: {what}"))
    assert x0 < 0 or x1 > width  # one line does not fit: what the check below would catch
    x0, x1, width = extent(lambda ax: _title(ax, title, what))
    assert 0 <= x0 and x1 <= width, (x0, x1, width)
    fig = Figure(figsize=(8.6, 4.0))
    ax = fig.subplots()
    _title(ax, "short", "tracking errors")
    assert ax.get_title() == "short: tracking errors"  # a title that fits stays on one line
