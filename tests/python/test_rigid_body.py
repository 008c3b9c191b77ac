"""A load that is a rigid body in the run reader, the replay data and the figures (pytest).

    /usr/bin/python3 -m pytest tests/python/test_rigid_body.py

The run folders are the synthetic ones of test_figures.py with a load spinning about e3
at a known rate, added by rigid_body_fixture.add_rigid_body (columns R0_11..R0_33,
W0_x..z, optionally eR0_x..z; summary.json "scenario" "payload" and the vehicles'
"attachment"), so no C++ build is needed. The expected attitudes and attachment points
are computed here from the rate and the time, not read back from the CSV.
"""

import json
import os
import shutil
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from cable_fixture import add_cables  # noqa: E402
from rigid_body_fixture import add_rigid_body  # noqa: E402
from test_figures import (check_png, check_svg, page_data, template,  # noqa: E402,F401
                          write_synthetic_run)

from multilift import runio  # noqa: E402
from multilift.replay import MAX_FRAMES, _encode, replay_data, write_replay  # noqa: E402,E501

RATE, YAW0, SIDE = 1.5, 0.3, 0.6  # rad/s about e3, rad at t = 0, m (the triangle's side)
R_CIRCUM = SIDE / np.sqrt(3.0)
# The attachment points, the triangle's vertices: vertex 1 on +x, then every 120 degrees.
RHOS = np.array([[R_CIRCUM * np.cos(a), R_CIRCUM * np.sin(a), 0.0]
                 for a in (0.0, 2 * np.pi / 3, 4 * np.pi / 3)])
# What every vehicle of a point run's replay data holds (the keys before rigid bodies).
VEHICLE_KEYS = {"x", "R", "link_length", "tension", "f", "psi", "e_q", "thrust_limits",
                "slack", "distance", "slack_intervals"}


def expected_R0(t):
    """R_0 = Rz(YAW0 + RATE t), computed from the time alone."""
    a = YAW0 + RATE * np.asarray(t, dtype=float)
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.moveaxis(np.array([[c, -s, z], [s, c, z], [z, z, o]]), [0, 1], [-2, -1])


def svg_ids(path):
    return {el.get("id") for el in ET.parse(path).getroot().iter() if el.get("id")}


def rigid(folder, rows=301, **kw):
    write_synthetic_run(folder, n=3, rows=rows, name="rigid")
    add_rigid_body(folder, rate=RATE, yaw0=YAW0, **kw)
    return folder


@pytest.fixture(scope="session")
def rigid_run(tmp_path_factory):
    return rigid(str(tmp_path_factory.mktemp("rb") / "rigid"), error=True)


@pytest.fixture(scope="session")
def point_run(tmp_path_factory):
    return write_synthetic_run(str(tmp_path_factory.mktemp("rb") / "point"), n=3,
                               name="rigid")


# -- the run reader ---------------------------------------------------------------------
def test_fixture_attachments_are_the_triangle(rigid_run):
    summary = json.load(open(os.path.join(rigid_run, "summary.json")))
    got = np.array([v["attachment"] for v in summary["scenario"]["vehicles"]])
    np.testing.assert_allclose(got, RHOS, atol=1e-15)
    sides = [np.linalg.norm(RHOS[a] - RHOS[(a + 1) % 3]) for a in range(3)]
    np.testing.assert_allclose(sides, SIDE, rtol=1e-12)
    np.testing.assert_allclose(RHOS.mean(axis=0), 0.0, atol=1e-15)  # centroid at the centre


def test_run_reads_the_rigid_body(rigid_run):
    run = runio.read_run(rigid_run)
    assert run.payload_type == "rigid-body" and run.rigid_body
    assert run.payload_shape == {"triangle": SIDE}
    np.testing.assert_allclose(run.load_attitude, expected_R0(run.t), atol=1e-12)
    np.testing.assert_allclose(run.load_rate, np.tile([0.0, 0.0, RATE], (len(run), 1)))
    assert run.load_attitude_error.shape == (len(run), 3)
    for i in range(1, 4):
        np.testing.assert_array_equal(run.attachment(i), RHOS[i - 1])
        p = run.attachment_point(i)
        # p_i = y + R_0 rho_i, by hand at one frame
        k = 123
        c, s = np.cos(YAW0 + RATE * run.t[k]), np.sin(YAW0 + RATE * run.t[k])
        rho = RHOS[i - 1]
        by_hand = run.y[k] + np.array([c * rho[0] - s * rho[1], s * rho[0] + c * rho[1], 0.0])
        np.testing.assert_allclose(p[k], by_hand, atol=1e-12)
        # the link is l_i long from the vehicle to p_i, not to y
        np.testing.assert_allclose(np.linalg.norm(run.x(i) - p, axis=1),
                                   run.link_length(i), rtol=1e-9)


def test_point_run_has_no_rigid_body(point_run, tmp_path):
    run = runio.read_run(point_run)
    assert run.payload_type == "point" and not run.rigid_body
    assert run.load_attitude is None and run.load_rate is None and run.payload_shape is None
    np.testing.assert_array_equal(run.attachment(1), np.zeros(3))
    assert run.attachment_point(2) is run.y
    # columns of a load attitude in a run whose scenario says point are not read as one
    folder = str(tmp_path / "said-point")
    shutil.copytree(point_run, folder)
    add_rigid_body(folder)
    summary = json.load(open(os.path.join(folder, "summary.json")))
    summary["scenario"]["payload"]["type"] = "point"
    json.dump(summary, open(os.path.join(folder, "summary.json"), "w"))
    assert runio.read_run(folder).load_attitude is None
    assert replay_data(runio.read_run(folder))["payload"] is None


def test_attitude_found_through_the_schema_by_its_columns(rigid_run, tmp_path):
    """A summary whose "log" lists the load's channels (under any name) reads them from
    there; the same values as from the bare columns."""
    run = runio.read_run(rigid_run)
    folder = str(tmp_path / "with-log")
    write_synthetic_run(folder, n=3, name="rigid")
    log = runio.header_schema(run.names[:run.names.index("R0_11")])
    summary = json.load(open(os.path.join(folder, "summary.json")))
    summary["log"] = log
    json.dump(summary, open(os.path.join(folder, "summary.json"), "w"))
    add_rigid_body(folder, rate=RATE, yaw0=YAW0, error=True, schema=True)
    with_log = runio.read_run(folder)
    assert {"R_0", "Omega_0", "e_R0"} <= set(with_log.schema)
    np.testing.assert_allclose(with_log.load_attitude, run.load_attitude, atol=0)
    np.testing.assert_allclose(with_log.load_rate, run.load_rate, atol=0)
    np.testing.assert_allclose(with_log.load_attitude_error, run.load_attitude_error, atol=0)


@pytest.mark.parametrize("shape, expected", [
    ({"box": [0.4, 0.3, 0.1]}, {"box": [0.4, 0.3, 0.1]}),
    ({"bar": 1.2}, {"bar": 1.2}),
    ({"bar": [1.2]}, {"bar": 1.2}),
    ({"triangle": 0.5}, {"triangle": 0.5}),
    ({"box": [0.4, 0.3]}, None),
    ({"bar": -1}, None),
    ({"sphere": 0.2}, None),
    ({"box": [1, 1, 1], "bar": 1}, None),
    ("box", None),
])
def test_payload_shape(shape, expected):
    assert runio.payload_shape({"payload": {"type": "rigid-body", "shape": shape}}) == expected


# -- the replay data ----------------------------------------------------------------------
def test_replay_data_carries_attitude_attachments_and_shape(rigid_run, template):
    data = page_data(write_replay(rigid_run, template))
    payload = data["payload"]
    assert payload["type"] == "rigid-body"
    assert payload["shape"] == {"triangle": SIDE}
    np.testing.assert_allclose(payload["attachments"], RHOS, atol=1e-15)
    t = np.array(data["t"])
    R = np.array(payload["R"]).reshape(-1, 3, 3)
    assert len(R) == len(t) == 301
    np.testing.assert_allclose(R, expected_R0(t), atol=1e-6)  # 7 significant digits
    # p_i = y + R_0 rho_i from the page's data, against the same computed independently
    k = 200
    y = np.array(data["y"]).reshape(-1, 3)
    for i in range(3):
        c, s = np.cos(YAW0 + RATE * t[k]), np.sin(YAW0 + RATE * t[k])
        rho = RHOS[i]
        by_hand = y[k] + [c * rho[0] - s * rho[1], s * rho[0] + c * rho[1], rho[2]]
        np.testing.assert_allclose(y[k] + R[k] @ np.array(payload["attachments"][i]),
                                   by_hand, atol=1e-6)
        x = np.array(data["vehicles"][i]["x"]).reshape(-1, 3)
        length = data["vehicles"][i]["link_length"]
        assert np.linalg.norm(x[k] - by_hand) == pytest.approx(length, rel=1e-5)
    assert set(data["vehicles"][0]) == VEHICLE_KEYS


def test_replay_attitude_is_decimated_with_the_frames(tmp_path):
    run = runio.read_run(rigid(str(tmp_path / "long"), rows=12_001))
    data = json.loads(_encode(replay_data(run)))
    t = np.array(data["t"])
    R = np.array(data["payload"]["R"]).reshape(-1, 3, 3)
    assert len(t) <= MAX_FRAMES and len(R) == len(t)
    assert t[0] == 0.0 and t[-1] == pytest.approx(3.0)
    np.testing.assert_allclose(R, expected_R0(t), atol=1e-6)


def test_replay_stops_before_a_non_finite_attitude(tmp_path):
    folder = rigid(str(tmp_path / "nan"), rows=101)
    path = os.path.join(folder, "trajectory.csv")
    names, cols = runio.read_csv(path)
    lines = open(path).read().splitlines()
    for k in range(91, len(lines)):  # data rows 90 to the end, as a diverged run's
        row = lines[k].split(",")
        row[names.index("R0_22")] = "nan"
        lines[k] = ",".join(row)
    open(path, "w").write("\n".join(lines) + "\n")
    data = replay_data(runio.read_run(folder))
    assert data["frames_dropped_at_end"] == 11


def test_rigid_body_without_shape_or_attachments(tmp_path):
    folder = rigid(str(tmp_path / "bare"), shape=False, rhos=[[0, 0, 0]] * 3)
    summary = json.load(open(os.path.join(folder, "summary.json")))
    for v in summary["scenario"]["vehicles"]:
        del v["attachment"]
    json.dump(summary, open(os.path.join(folder, "summary.json"), "w"))
    run = runio.read_run(folder)
    payload = replay_data(run)["payload"]
    assert payload["shape"] is None
    assert payload["attachments"] == [[0.0, 0.0, 0.0]] * 3
    assert run.attachment_point(1) is run.y


def test_point_run_replay_data_is_unchanged(point_run):
    """No rigid-body data for a point load: "payload" is null and the vehicles hold what
    they held before."""
    data = replay_data(runio.read_run(point_run))
    assert data["payload"] is None
    assert all(set(v) == VEHICLE_KEYS for v in data["vehicles"])


# -- the figures --------------------------------------------------------------------------
def test_attitude_figure_for_rigid_body_only(rigid_run, point_run, tmp_path):
    from multilift.figures import make_figures
    out = tmp_path / "rigid"
    written = make_figures(rigid_run, out_dir=str(out))
    for ext in ("png", "svg"):
        assert str(out / f"load_attitude.{ext}") in written
    check_png(str(out / "load_attitude.png"))
    check_svg(str(out / "load_attitude.svg"))
    ids = svg_ids(str(out / "load_attitude.svg"))
    assert {"load-rotation-angle", "load-body-rate", "load-roll", "load-pitch", "load-yaw",
            "load-attitude-error"} <= ids, sorted(ids)
    snapshot = svg_ids(str(out / "snapshot.svg"))
    assert {"load-edge-1", "load-edge-3", "load-axis-1", "load-axis-3"} <= snapshot
    plain = make_figures(point_run, out_dir=str(tmp_path / "point"))
    assert not any("load_attitude" in p for p in plain)
    assert not any(i.startswith(("load-edge", "load-axis"))
                   for i in svg_ids(str(tmp_path / "point" / "snapshot.svg")))


def test_attitude_error_panel_only_when_logged(tmp_path):
    from multilift.figures import make_figures
    folder = rigid(str(tmp_path / "no-error"), rows=120, shape={"box": [0.5, 0.3, 0.2]})
    make_figures(folder)
    ids = svg_ids(os.path.join(folder, "figures", "load_attitude.svg"))
    assert "load-rotation-angle" in ids and "load-attitude-error" not in ids
    snapshot = svg_ids(os.path.join(folder, "figures", "snapshot.svg"))
    assert "load-edge-12" in snapshot and "load-edge-13" not in snapshot  # a box's edges


def test_attitude_angles():
    from multilift.figures import payload_edges, roll_pitch_yaw, rotation_angle
    t = np.linspace(0.0, 3.0, 301)
    R = expected_R0(t)
    angle = rotation_angle(R[0], R)
    # a spin about e3 turns by RATE t, folded into [0, pi]
    np.testing.assert_allclose(angle, np.arccos(np.cos(RATE * t)), atol=1e-7)
    rpy = roll_pitch_yaw(R)
    np.testing.assert_allclose(rpy[:, :2], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.unwrap(rpy[:, 2]), YAW0 + RATE * t, atol=1e-12)
    # roll, pitch, yaw rebuild R = Rz Ry Rx
    a, b, c = 0.3, -0.4, 2.5

    def rot(axis, x):
        m = np.eye(3)
        j, k = [(1, 2), (0, 2), (0, 1)][axis]
        m[j, j] = m[k, k] = np.cos(x)
        m[j, k], m[k, j] = -np.sin(x), np.sin(x)
        return m.T if axis == 1 else m

    M = rot(2, c) @ rot(1, b) @ rot(0, a)
    np.testing.assert_allclose(roll_pitch_yaw(M), [a, b, c], atol=1e-12)
    np.testing.assert_allclose(rotation_angle(np.eye(3), M),
                               np.arccos((np.trace(M) - 1) / 2), atol=1e-12)
    # the shapes' outlines
    tri = payload_edges({"triangle": SIDE})
    np.testing.assert_allclose([np.linalg.norm(e[1] - e[0]) for e in tri], SIDE)
    np.testing.assert_allclose(tri[0][0], [R_CIRCUM, 0, 0])
    box = payload_edges({"box": [0.4, 0.3, 0.2]})
    assert len(box) == 12
    assert sorted(round(float(np.linalg.norm(e[1] - e[0])), 12) for e in box) == \
        [0.2] * 4 + [0.3] * 4 + [0.4] * 4
    assert [e.tolist() for e in payload_edges({"bar": 1.0})] == [[[-0.5, 0, 0], [0.5, 0, 0]]]


def test_slack_cable_ends_at_the_attachment_point(tmp_path):
    """A rigid-body run whose links are cables: the snapshot's sagging cable runs from
    the vehicle to p_i."""
    from multilift.figures import make_figures
    folder = str(tmp_path / "rigid-cables")
    write_synthetic_run(folder, n=3, name="rigid")
    add_cables(folder, {2: [(2.5, 3.5)]})
    add_rigid_body(folder, rate=RATE, yaw0=YAW0)
    make_figures(folder)
    assert "slack-cable-2" in svg_ids(os.path.join(folder, "figures", "snapshot.svg"))
    data = replay_data(runio.read_run(folder))
    assert data["vehicles"][1]["slack_intervals"] and data["payload"]["R"] is not None


def test_index_lists_the_attitude_figure(rigid_run, tmp_path):
    from multilift.figures import make_figures
    from multilift.index import write_index
    results = tmp_path / "results"
    shutil.copytree(rigid_run, results / "rigid")
    make_figures(str(results / "rigid"))
    write_index(str(results))
    page = (results / "index.html").read_text()
    assert "rigid/figures/load_attitude.png" in page
