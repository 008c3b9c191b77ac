"""multilift.sweep: the table of a sweep in memory, into a folder, and on a Dask cluster
(pytest). Every way of running a sweep must give the table `multilift sweep` writes.

    PYTHONPATH=python:build/python MULTILIFT_BIN=build/multilift \\
        /usr/bin/python3 -m pytest tests/python/test_sweep.py

The Dask clusters are local (127.0.0.1, worker processes); the workers find multilift
through PYTHONPATH, which they inherit.
"""

import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("MULTILIFT_BUILD_DIR") or os.path.join(REPO, "build")
BIN = os.environ.get("MULTILIFT_BIN") or os.path.join(BUILD, "multilift")
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
BASE = os.path.join(REPO, "scenarios", "paper-relative-n4.yaml")

# The package for this process and, through the environment, for the Dask workers and
# the commands started here.
_paths = [os.path.join(REPO, "python"), os.path.join(BUILD, "python")]
_old = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
os.environ["PYTHONPATH"] = os.pathsep.join(_old + [p for p in _paths if p not in _old])
for _p in reversed(_paths):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import multilift  # noqa: E402

pandas = pytest.importorskip("pandas")
distributed = pytest.importorskip("distributed")

from multilift import _multilift as core  # noqa: E402

# 12 cases of 1 s: a 2 x 2 grid, 3 random samples each; a random link length below zero
# makes some cases invalid, so that failed cases and empty cells are part of the table.
SWEEP = f"""\
base: {BASE}
set: {{duration: 1}}
grid:
  controller.gains.epsilon: [0.2, 0.9]
  initial_attitude_error: [0, 90]
random:
  samples: 3
  seed: 7
  axes:
    payload.mass: {{normal: {{mean: 0.4, std: 0.05}}, min: 0.2}}
    vehicles.*.link_length: {{uniform: [-0.1, 1.5]}}
"""

# For the killed workers: 16 cases of 3 s, long enough to kill a worker in the middle.
LONG_SWEEP = f"""\
base: {BASE}
set: {{duration: 3}}
grid:
  controller.gains.epsilon: [0.2, 0.5, 0.9, 1.2]
random:
  samples: 4
  seed: 11
  axes:
    payload.mass: {{uniform: [0.3, 0.5]}}
"""


def read(path, mode="rb"):
    with open(path, mode) as f:
        return f.read()


def cluster_and_client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0")
    return cluster, distributed.Client(cluster)


def close(cluster, client):
    try:
        client.close()
    finally:
        cluster.close()


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def sweep_command(*args, env=None, timeout=120):
    return subprocess.run([PYTHON, "-m", "multilift.sweep", *args], capture_output=True,
                          text=True, env=env, timeout=timeout)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The sweep files and the CLI's folders of them (`multilift sweep`, on threads)."""
    root = tmp_path_factory.mktemp("sweeps")
    paths = {}
    for name, text in (("small", SWEEP), ("long", LONG_SWEEP)):
        path = root / f"{name}.yaml"
        path.write_text(text)
        out = root / f"cli-{name}"
        p = subprocess.run([BIN, "sweep", str(path), "-o", str(out), "--jobs", "2",
                            "--no-report", "--write-cases"],
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        paths[name], paths[f"cli-{name}"] = str(path), str(out)
    return paths


@pytest.fixture(scope="module")
def cluster():
    """One local Dask cluster (2 worker processes of 1 thread) with its client."""
    cluster, client = cluster_and_client()
    try:
        yield cluster, client
    finally:
        close(cluster, client)


def test_fixture_has_failed_cases(files):
    table = pandas.read_csv(os.path.join(files["cli-small"], "cases.csv"))
    assert len(table) == 12
    assert set(table["status"]) >= {"ok", "invalid"}
    assert table.loc[table["status"] == "invalid", "final_e_y"].isna().all()


def test_name_is_module_and_function():
    import multilift.sweep as mod
    assert callable(multilift.sweep) and multilift.sweep is mod
    assert mod.sweep is not mod and callable(mod.sweep)
    from multilift import sweep
    assert sweep is mod


def test_in_memory_equals_cli(files):
    expected = pandas.read_csv(os.path.join(files["cli-small"], "cases.csv"))
    one = multilift.sweep(files["small"], jobs=1)
    pandas.testing.assert_frame_equal(one, expected)
    calls = []
    two = multilift.sweep(multilift.SweepPlan.load(files["small"]), jobs=2,
                          progress=lambda *a: calls.append(a))
    pandas.testing.assert_frame_equal(two, one)
    assert list(two.columns) == core.SweepPlan.load(files["small"]).columns
    assert [c[0] for c in calls] == list(range(1, 13)) and calls[-1][1] == 12
    assert calls[-1][2] == (expected["status"] != "ok").sum()


def test_every_number_is_the_files_to_the_bit(files):
    """cases.csv holds the shortest text that reads back as each double; the DataFrame
    holds those doubles, not pandas' default parse of them (which misses some by an ulp)."""
    import csv
    with open(os.path.join(files["cli-small"], "cases.csv"), newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    table = multilift.sweep(files["small"], jobs=1)
    checked = 0
    for k, row in enumerate(rows):
        for column, text in row.items():
            try:
                value = float(text)
            except ValueError:
                continue
            got = table[column].iloc[k]
            if isinstance(got, float) and not (math.isnan(got) and math.isnan(value)):
                assert got == value, (k, column, text, repr(got))
                checked += 1
    assert checked > 50


def test_jobs_is_a_number_of_threads_within_the_pools_limit(files, tmp_path):
    # Refused before anything runs, in memory and with an output folder alike; before,
    # 5000 ran and 2.7 reached the bindings' TypeError.
    for output in (None, tmp_path / "out"):
        with pytest.raises(ValueError, match="at most 4096"):
            multilift.sweep(files["small"], jobs=5000, output=output)
        for bad in (2.7, True):
            with pytest.raises(TypeError, match="a number of threads"):
                multilift.sweep(files["small"], jobs=bad, output=output)
    assert not (tmp_path / "out").exists()


def test_a_progress_that_raises_stops_the_sweep_and_raises(files, tmp_path):
    """progress raising in a sweep with output: before, the error left the sweep's thread
    running and the interpreter aborted (terminate, exit 134). Now the sweep stops as by
    Ctrl-C, keeping its journal, and the error is raised; the same call without it
    resumes to the CLI's table. In a fresh interpreter, so that an abort fails the test
    instead of ending pytest. A progress that is not callable is refused up front."""
    out = tmp_path / "out"
    script = (
        "import multilift, sys\n"
        "def bad(*a):\n    raise ValueError('from progress')\n"
        "try:\n"
        f"    multilift.sweep({files['small']!r}, output={str(out)!r}, jobs=1, progress=bad)\n"
        "except ValueError as e:\n    print('raised', e)\n")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       timeout=120, env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert r.returncode == 0 and r.stdout == "raised from progress\n", (r.returncode, r.stderr)
    assert (out / "journal.csv").exists()
    table = multilift.sweep(files["small"], output=out)
    pandas.testing.assert_frame_equal(
        table, pandas.read_csv(os.path.join(files["cli-small"], "cases.csv")))
    with pytest.raises(TypeError, match="progress must be callable"):
        multilift.sweep(files["small"], output=tmp_path / "other", progress=5)
    assert not (tmp_path / "other").exists()


def test_a_client_that_is_no_client_is_named(files):
    # Before: AttributeError: 'int' object has no attribute 'nthreads', from the depths.
    with pytest.raises(TypeError, match="client is a distributed.Client or a scheduler "
                                        "address, not int"):
        multilift.sweep(files["small"], client=5)


def test_output_equals_cli_and_resumes(files, tmp_path):
    out = tmp_path / "out"
    table = multilift.sweep(files["small"], output=out, jobs=2, write_cases=True)
    assert read(out / "cases.csv") == read(os.path.join(files["cli-small"], "cases.csv"))
    pandas.testing.assert_frame_equal(
        table, pandas.read_csv(os.path.join(files["cli-small"], "cases.csv")))
    for i in range(12):
        assert read(out / "cases" / f"{i}.yaml") == read(
            os.path.join(files["cli-small"], "cases", f"{i}.yaml"))
    # Run again: everything is in the journal, nothing runs.
    journal = read(out / "journal.csv")
    calls = []
    again = multilift.sweep(files["small"], output=out, progress=lambda *a: calls.append(a))
    pandas.testing.assert_frame_equal(again, table)
    assert read(out / "journal.csv") == journal and not calls
    # Another sweep into the same folder is refused.
    other = tmp_path / "other.yaml"
    other.write_text(SWEEP.replace("seed: 7", "seed: 8"))
    # The package's own name for it (before, only multilift._multilift had one).
    assert multilift.SweepChanged is core.SweepChanged
    with pytest.raises(multilift.SweepChanged) as e:
        multilift.sweep(str(other), output=out)
    # In this function's words: before, the remedy was the command's "--restart".
    assert "Call with restart=True" in str(e.value) and "--restart" not in str(e.value)
    multilift.sweep(str(other), output=out, restart=True)  # which does what it says


def test_dict_spec(files, monkeypatch):
    import yaml
    spec = yaml.safe_load(SWEEP)
    spec["base"] = os.path.join("scenarios", "paper-relative-n4.yaml")  # from the cwd
    monkeypatch.chdir(REPO)
    assert multilift.sweep.plan_of(spec).name == "sweep"
    import numpy as np
    # numpy numbers in a grid are numbers: np.float64, a float subclass, reached YAML's
    # RepresenterError ("cannot represent an object").
    numpy_grid = {**spec, "grid": {k: [np.float64(v) for v in values] if all(
        isinstance(v, float) for v in values) else values for k, values in spec["grid"].items()}}
    assert multilift.sweep.plan_of(numpy_grid).hash == multilift.sweep.plan_of(spec).hash
    table = multilift.sweep(spec, jobs=2)
    pandas.testing.assert_frame_equal(
        table, pandas.read_csv(os.path.join(files["cli-small"], "cases.csv")))


def test_bad_dict_spec(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    spec = {"name": "bad", "base": BASE, "set": {"duration": 1},
            "grid": {"controller.gains.epsilon": [0.2], "controller.gains.bogus": [1]}}
    with pytest.raises(multilift.ScenarioError) as e:
        multilift.sweep(spec)
    # Before: named tmp_path/bad.yaml, a file that does not exist.
    assert e.value.file == "<dict>" and str(tmp_path) not in str(e.value)
    assert e.value.key == "grid.controller.gains.bogus"
    assert e.value.line == 8  # after name, base, set, duration, grid, epsilon, - 0.2
    # A relative base is the current folder's, and found there.
    relative = {**spec, "base": os.path.relpath(BASE, tmp_path)}
    relative["grid"] = {"controller.gains.epsilon": [0.2]}
    assert multilift.sweep.plan_of(relative).name == "bad"
    with pytest.raises(multilift.ScenarioError) as e:
        multilift.sweep.plan_of({**relative, "base": "nowhere.yaml"})
    assert e.value.file == "<dict>" and e.value.key == "base", str(e.value)
    assert str(tmp_path / "nowhere.yaml") in str(e.value)
    with pytest.raises(multilift.ScenarioError):
        multilift.sweep(str(tmp_path / "missing.yaml"))


def test_dask_equals_local(files, cluster, tmp_path):
    _, client = cluster
    expected = os.path.join(files["cli-small"], "cases.csv")
    table = multilift.sweep(files["small"], client=client)
    pandas.testing.assert_frame_equal(table, pandas.read_csv(expected))

    out = tmp_path / "dask"
    table = multilift.sweep(files["small"], client=client, output=out, chunk_size=3)
    assert read(out / "cases.csv") == read(expected)
    pandas.testing.assert_frame_equal(table, pandas.read_csv(expected))

    # A sweep killed after 5 cases: the journal keeps them, the rest is run.
    lines = read(out / "journal.csv").splitlines(keepends=True)
    kept = b"".join(lines[:2 + 5])
    (out / "journal.csv").write_bytes(kept + lines[7][:20])  # and a torn line
    os.remove(out / "cases.csv")
    calls = []
    table = multilift.sweep(files["small"], client=client, output=out, chunk_size=1,
                            progress=lambda *a: calls.append(a))
    assert read(out / "cases.csv") == read(expected)
    assert read(out / "journal.csv").startswith(kept)
    assert len(read(out / "journal.csv").splitlines()) == 2 + 12
    assert [c[0] for c in calls] == list(range(6, 13))


@pytest.mark.parametrize("allowed_failures", [None, 0])
def test_dask_killed_worker_loses_no_case(files, tmp_path, allowed_failures):
    """A worker killed (SIGKILL) while it runs cases: Dask runs its task again elsewhere
    (allowed_failures None: the scheduler's default) or the task fails with KilledWorker
    and multilift.sweep submits its chunk again (allowed_failures 0)."""
    settings = {} if allowed_failures is None else {
        "distributed.scheduler.allowed-failures": allowed_failures}
    import dask
    with dask.config.set(settings):
        cluster, client = cluster_and_client()
    try:
        submitted = []
        submit = client.submit

        def counting_submit(*args, **kwargs):
            submitted.append(len(args[2]))
            return submit(*args, **kwargs)

        client.submit = counting_submit
        killed = []

        def kill_one(done, total, failed, elapsed):
            if not killed:
                pid = sorted(client.run(os.getpid).values())[0]
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        out = tmp_path / "killed"
        multilift.sweep(files["long"], client=client, output=out, chunk_size=2,
                        progress=kill_one)
        assert killed
        assert read(out / "cases.csv") == read(os.path.join(files["cli-long"], "cases.csv"))
        assert len(read(out / "journal.csv").splitlines()) == 2 + 16
        if allowed_failures == 0:
            assert len(submitted) > 8  # a chunk was submitted again
    finally:
        close(cluster, client)


def test_command_on_scheduler(files, cluster, tmp_path):
    scheduler, _ = cluster
    out = tmp_path / "cmd"
    p = sweep_command(files["small"], "--output", str(out), "--scheduler",
                      scheduler.scheduler_address, "--write-cases")
    assert p.returncode == 0, p.stderr
    assert "12 cases" in p.stderr
    assert read(out / "cases.csv") == read(os.path.join(files["cli-small"], "cases.csv"))
    for i in range(12):
        assert read(out / "cases" / f"{i}.yaml") == read(
            os.path.join(files["cli-small"], "cases", f"{i}.yaml"))
    # Run again: resumed from the journal.
    p = sweep_command(files["small"], "--output", str(out), "--scheduler",
                      scheduler.scheduler_address)
    assert p.returncode == 0, p.stderr
    assert "resumed: 12 of 12" in p.stderr


def test_cli_with_scheduler(files, cluster, tmp_path):
    """`multilift sweep --scheduler` runs `python3 -m multilift.sweep`."""
    scheduler, _ = cluster
    out = tmp_path / "cli"
    p = subprocess.run([BIN, "sweep", files["small"], "-o", str(out), "--scheduler",
                        scheduler.scheduler_address, "--no-report"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert read(out / "cases.csv") == read(os.path.join(files["cli-small"], "cases.csv"))


def test_command_errors(files, tmp_path):
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s")
    address = f"tcp://127.0.0.1:{free_port()}"
    out = tmp_path / "out"
    p = sweep_command(files["small"], "--output", str(out), "--scheduler", address, env=env)
    assert p.returncode == 1, p.stderr
    assert f"cannot connect to the Dask scheduler at {address}" in p.stderr

    bad = tmp_path / "bad.yaml"
    bad.write_text(SWEEP.replace("initial_attitude_error", "initial_atitude_error"))
    p = sweep_command(str(bad), "--output", str(out), "--scheduler", address, env=env)
    assert p.returncode == 2 and p.stderr.startswith(f"multilift: error: {bad}:"), p.stderr

    # The journal of out is this sweep's (made before connecting); another one is refused.
    other = tmp_path / "other.yaml"
    other.write_text(SWEEP.replace("seed: 7", "seed: 8"))
    p = sweep_command(str(other), "--output", str(out), "--scheduler", address, env=env)
    assert p.returncode == 2 and "another version of the sweep" in p.stderr, p.stderr

    blocked = tmp_path / "file"
    blocked.write_text("")
    p = sweep_command(files["small"], "--output", str(blocked / "out"), "--scheduler",
                      address, env=env)
    assert p.returncode == 3 and "multilift: error:" in p.stderr, p.stderr
    shutil.rmtree(out)


@pytest.mark.parametrize("address", ["", " ", "bogus", "foo://host:1", "tcp://host:port",
                                     "tcp://host:70000"])
def test_a_scheduler_that_is_not_an_address_is_bad_input(files, tmp_path, address):
    # Before: "" ran the sweep on this machine, silently; a malformed address exited 1
    # after the output folder was made.
    out = tmp_path / "out"
    p = subprocess.run([BIN, "sweep", files["small"], "-o", str(out), "--scheduler", address,
                        "--no-report"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "--scheduler" in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert not out.exists()


def read_stderr_until(proc, text, count=1, timeout=120):
    """The lines of proc's stderr up to the count-th holding text."""
    import selectors
    lines, seen = [], 0
    sel = selectors.DefaultSelector()
    sel.register(proc.stderr, selectors.EVENT_READ)
    end = time.monotonic() + timeout
    while seen < count:
        assert time.monotonic() < end, f"no {count} x {text!r} in {lines}"
        if not sel.select(timeout=1):
            continue
        line = proc.stderr.readline()
        assert line, f"stderr ended: {lines}"
        lines.append(line)
        seen += text in line
    return lines


def test_a_scheduler_without_workers_is_said_to_be_waited_for(files, tmp_path):
    # Before: the sweep waited for ever without a word.
    cluster = distributed.LocalCluster(n_workers=0, host="127.0.0.1",
                                       dashboard_address="127.0.0.1:0")
    try:
        out = tmp_path / "out"
        p = subprocess.Popen([BIN, "sweep", files["small"], "-o", str(out), "--scheduler",
                              cluster.scheduler_address, "--no-report"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            # Said at once, and again while it waits.
            lines = read_stderr_until(p, "waiting for Dask workers", count=2)
            assert cluster.scheduler_address in lines[-1] and "12 cases pending" in lines[-1]
        finally:
            p.send_signal(signal.SIGTERM)
            _, rest = p.communicate(timeout=60)
        assert p.returncode == 130, rest
        assert "the same command resumes" in rest
    finally:
        cluster.close()


def test_a_killed_scheduler_is_said_in_one_line(files, tmp_path):
    # Before: about 75 lines of the client's tracebacks followed the message.
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_scheduler", "--host",
                                  "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    try:
        with distributed.Client(address, timeout=60) as c:
            worker = subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_worker", address,
                                       "--nthreads", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            c.wait_for_workers(1, timeout=60)
        out = tmp_path / "out"
        p = subprocess.Popen([BIN, "sweep", files["long"], "-o", str(out), "--scheduler",
                              address, "--no-report"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        journal = out / "journal.csv"
        end = time.monotonic() + 120
        while not (journal.exists() and journal.read_text().count("\n") >= 3):
            assert time.monotonic() < end and p.poll() is None, "no case finished"
            time.sleep(0.05)
        scheduler.kill()
        _, stderr = p.communicate(timeout=180)
        assert p.returncode == 1, stderr
        assert "Traceback" not in stderr, stderr
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and "the connection to the scheduler was lost" in lines[0], stderr
        assert "the same command resumes" in lines[0]
    finally:
        for proc in (worker, scheduler):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()


def test_a_worker_whose_force_profile_differs_refuses_the_plan(tmp_path):
    # Before: a Dask worker read whatever file it found at the path, so the cases it ran
    # could be those of another profile.
    profile = tmp_path / "gust.csv"
    profile.write_text("0,0,0,0\n0.5,1,0,0\n")
    base = tmp_path / "base.yaml"
    base.write_text(read(BASE, "r") + "\nenvironment:\n  forces:\n    - {file: gust.csv}\n")
    s = tmp_path / "study.yaml"
    s.write_text(f"base: {base}\nset: {{duration: 0.1}}\ngrid:\n  controller.gains.epsilon: [0.2]\n")
    blob = core.SweepPlan.load(str(s)).blob
    assert len(core.SweepPlan.from_blob(blob)) == 1  # the same file: the same plan
    profile.write_text("0,0,0,0\n0.5,2,0,0\n")
    with pytest.raises(RuntimeError, match="differs from the one the sweep started with"):
        core.SweepPlan.from_blob(blob)
