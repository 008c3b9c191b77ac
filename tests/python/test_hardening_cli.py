"""The command line under kills, signals, full disks and hostile input (docs/hardening.md):
whole CSV rows after any SIGKILL, nothing of an earlier run left beside a new one, a
signal at any moment answered with exit 130 and no orphaned report child, a full disk
cutting the CSV back to whole rows, and input that cannot be read answered with exit 2."""

import csv
import json
import os
import random
import resource
import signal
import subprocess
import time

import numpy as np
import pytest
from conftest import PYTHON, python_env

BIN = os.environ.get("MULTILIFT_BIN")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(ROOT, "scenarios")
PAPER = os.path.join(SCENARIOS, "paper-relative-n4.yaml")
# The widest log (117 columns, rotors and estimates), written at every step.
SPINNING = os.path.join(SCENARIOS, "spinning-drop-n4.yaml")

pytestmark = pytest.mark.skipif(not BIN, reason="needs MULTILIFT_BIN (run through ctest)")


def run(*args, **kw):
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True, **kw)


def read_csv(path):
    """The CSV as numpy reads it: every row must have the header's width."""
    with open(path, encoding="utf-8") as fh:
        width = len(fh.readline().split(","))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    assert data.size == 0 or data.shape[1] == width
    return data


def wait_for_rows(path, size=20000, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if os.path.exists(path) and os.path.getsize(path) > size:
            return
        time.sleep(0.005)
    raise AssertionError(f"{path} did not grow to {size} bytes")


def wait_for_handler(pid, signum, timeout=30.0):
    """Until process pid has a handler for signum (SigCgt in /proc/pid/status)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            with open(f"/proc/{pid}/status", encoding="utf-8") as fh:
                caught = next(int(line.split()[1], 16) for line in fh
                              if line.startswith("SigCgt:"))
        except (OSError, StopIteration):
            return  # ended already: the caller sees how
        if caught >> (signum - 1) & 1:
            return
        time.sleep(0.001)
    raise AssertionError(f"process {pid} never caught signal {signum}")


def children_of(pid):
    """Processes whose parent is pid (from /proc)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(entry))
    return out


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat", encoding="utf-8") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_until_gone(pids, timeout=10.0):
    end = time.monotonic() + timeout
    while any(alive(c) for c in pids):
        assert time.monotonic() < end, f"{pids} still running"
        time.sleep(0.005)


def test_a_sigkill_at_any_of_20_instants_leaves_whole_rows(tmp_path):
    # Seeded instants between the first rows and about a second into the run; each kill
    # must leave a table numpy reads back.
    rng = random.Random(14)
    for k in range(20):
        out = tmp_path / f"kill{k}"
        p = subprocess.Popen([BIN, "run", SPINNING, "-o", str(out), "--no-report",
                              "--set", "duration=1000", "--set", "log.every=0.001"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_for_rows(out / "trajectory.csv", size=1)
        time.sleep(rng.uniform(0.0, 1.0))
        writers = children_of(p.pid)
        p.kill()
        p.wait()
        # The writer process finishes the blocks it was given, within milliseconds.
        wait_until_gone(writers)
        data = read_csv(out / "trajectory.csv")
        assert data.shape[0] >= 0
        assert np.isfinite(data).all()
        assert not (out / "summary.json").exists()  # the run did not finish


def test_nothing_of_an_earlier_run_survives_a_new_one(tmp_path):
    out = tmp_path / "run"
    first = run("run", PAPER, "-o", out, "--set", "duration=0.2")
    assert first.returncode == 0, first.stderr
    assert (out / "replay.html").exists() and (out / "figures").is_dir()
    # A --no-report rerun leaves no figures or replay page of the first run ...
    second = run("run", PAPER, "-o", out, "--no-report", "--set", "duration=0.1")
    assert second.returncode == 0, second.stderr
    assert not (out / "replay.html").exists()
    assert not (out / "figures").exists()
    assert sorted(os.listdir(out)) == ["summary.json", "trajectory.csv"]
    # ... and a rerun killed mid-way leaves no summary.json saying "ok".
    p = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--no-report",
                          "--set", "duration=1000"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.monotonic() + 60
    # The new run removes the summary first, then truncates the CSV and writes rows; the
    # kill may come at any point after the removal.
    while (out / "summary.json").exists():
        assert time.monotonic() < end
        time.sleep(0.002)
    time.sleep(0.2)
    writers = children_of(p.pid)
    p.kill()
    p.wait()
    wait_until_gone(writers)
    assert not (out / "summary.json").exists()
    assert not [f for f in os.listdir(out) if f.endswith(".tmp")]
    read_csv(out / "trajectory.csv")


def test_a_full_disk_leaves_whole_rows_and_exit_3(tmp_path):
    # RLIMIT_FSIZE makes a write beyond 200 kB fail as a full disk does (EFBIG; SIGXFSZ
    # ignored, as the shell's `ulimit -f` would not).
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))

    out = tmp_path / "full"
    r = subprocess.run([BIN, "run", SPINNING, "-o", str(out), "--no-report",
                        "--set", "duration=2", "--set", "log.every=0.001"],
                       capture_output=True, text=True, preexec_fn=limit)
    assert r.returncode == 3, r.stderr
    assert "trajectory.csv" in r.stderr and "too large" in r.stderr.lower()
    size = os.path.getsize(out / "trajectory.csv")
    assert 0 < size <= 200_000
    data = read_csv(out / "trajectory.csv")
    assert data.shape[0] > 10
    with open(out / "trajectory.csv", "rb") as fh:
        assert fh.read().endswith(b"\n")


def test_sigterm_at_any_moment_exits_130_and_ends_the_report_child(tmp_path):
    # Seeded instants over a whole short run with its report (loading, stepping, the CSV
    # flush, summary.json, the figures): each is exit 130, or 0 when the run had ended.
    rng = random.Random(5)
    seen = set()
    for k in range(12):
        out = tmp_path / f"term{k}"
        p = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--set", "duration=0.5"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        # From the instant multilift catches SIGTERM (its first line of main): before it,
        # the process is still being loaded (longer under the sanitizers and a loaded
        # machine) and the signal's default action applies, as to any program.
        wait_for_handler(p.pid, signal.SIGTERM)
        time.sleep(rng.uniform(0.0, 2.5))
        kids = children_of(p.pid)
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=120)
        assert p.returncode in (0, 130), (p.returncode, err)
        seen.add(p.returncode)
        if p.returncode == 130 and (out / "trajectory.csv").exists():
            read_csv(out / "trajectory.csv")
        for c in kids:
            for _ in range(200):
                if not alive(c):
                    break
                time.sleep(0.01)
            assert not alive(c), f"report child {c} outlived the command"
    assert 130 in seen


def test_sighup_is_an_interrupt_unless_ignored(tmp_path):
    # Before: the terminal's SIGHUP killed the command (exit 129), leaving no summary.json.
    out = tmp_path / "hup"
    p = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--no-report",
                          "--set", "duration=5000"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wait_for_handler(p.pid, signal.SIGHUP)
    while not (out / "trajectory.csv").exists() or os.path.getsize(out / "trajectory.csv") < 10_000:
        time.sleep(0.01)
    p.send_signal(signal.SIGHUP)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    summary = json.loads((out / "summary.json").read_text())
    assert "interrupted" in summary["status"], summary["status"]
    read_csv(out / "trajectory.csv")
    # Ignored as it started (nohup): it stays ignored, and the run goes on.
    out = tmp_path / "nohup"
    p = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--no-report",
                          "--set", "duration=5000"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    wait_for_handler(p.pid, signal.SIGTERM)
    p.send_signal(signal.SIGHUP)
    time.sleep(0.5)
    assert p.poll() is None, "SIGHUP ended a command started with it ignored"
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err


def test_sigterm_while_the_figures_are_made_ends_them_and_keeps_the_summary(tmp_path):
    out = tmp_path / "report"
    p = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--set", "duration=0.5"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    child = None
    end = time.monotonic() + 60
    while child is None and time.monotonic() < end:
        for c in children_of(p.pid):
            try:
                with open(f"/proc/{c}/cmdline", "rb") as fh:
                    if b"multilift.report" in fh.read():
                        child = c
            except OSError:
                pass
        time.sleep(0.005)
    assert child is not None, "no report child seen"
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "interrupted while making the figures" in err
    assert (out / "summary.json").exists()
    read_csv(out / "trajectory.csv")
    for _ in range(200):
        if not alive(child):
            break
        time.sleep(0.01)
    assert not alive(child)
    # Figures finished before the signal are whole; the one being written is removed.
    if (out / "figures").exists():
        assert not [f for f in os.listdir(out / "figures") if f.endswith(".tmp")]


def wait_until_reading_stdin(proc, timeout=30.0):
    """Until proc blocks in read() on its standard input (/proc/PID/syscall: call 0, on an
    fd that is the same pipe as fd 0; /dev/stdin is opened anew), so that a signal finds it
    past its start-up, which a fixed delay cannot promise on a loaded machine or under the
    sanitizers."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            with open(f"/proc/{proc.pid}/syscall", encoding="utf-8") as fh:
                fields = fh.read().split()
            if len(fields) > 1 and fields[0] == "0" and (
                    os.readlink(f"/proc/{proc.pid}/fd/{int(fields[1], 16)}")
                    == os.readlink(f"/proc/{proc.pid}/fd/0")):
                return
        except (OSError, ValueError):
            pass
        time.sleep(0.01)
    raise AssertionError(f"{proc.args[1]} never waited on its input")


@pytest.mark.parametrize("command", ["validate", "run"])
def test_ctrl_c_ends_validate_at_once_and_is_caught_by_run(command, tmp_path):
    """Both wait in read() on a pipe that stays open. validate writes no file, so SIGINT
    takes its default action and ends it; run catches it and, having written nothing
    while it reads its input, ends at once with exit 130 and says so (before, it waited
    for the scenario to arrive and stopped at its first step)."""
    args = [BIN, command, "/dev/stdin"] + (["--no-report", "-o", str(tmp_path / "out")]
                                          if command == "run" else [])
    proc = subprocess.Popen(args, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    wait_until_reading_stdin(proc)
    proc.send_signal(signal.SIGINT)
    if command == "validate":
        assert proc.wait(timeout=10) == -signal.SIGINT
        proc.stdin.close()
    else:
        assert proc.wait(timeout=10) == 130
        assert b"interrupted while reading the input" in proc.stderr.read()
        proc.stdin.close()
        assert not (tmp_path / "out").exists()
    proc.stderr.close()


def test_plot_of_a_csv_cut_mid_row_is_bad_input(tmp_path):
    out = tmp_path / "cut"
    r = run("run", PAPER, "-o", out, "--no-report", "--set", "duration=0.2")
    assert r.returncode == 0, r.stderr
    text = (out / "trajectory.csv").read_text()
    (out / "trajectory.csv").write_text(text[: len(text) - 40])
    r = run("plot", out)
    assert r.returncode == 2, r.stderr
    assert "trajectory.csv" in r.stderr


@pytest.mark.parametrize("name,expect", [
    ("dev-zero", "larger than 4 MiB"),
    ("long-list", "lines and list entries"),
    ("deep", "nested more than 64 levels"),
    ("long-name", "at most 255 bytes"),
    ("escape", "\\x1B"),
])
def test_input_beyond_the_limits_is_bad_input_with_a_reason(tmp_path, name, expect):
    path, sets = tmp_path / f"{name}.yaml", []
    text = open(PAPER, encoding="utf-8").read()
    if name == "dev-zero":
        path = "/dev/zero"
    elif name == "long-list":
        text += "extra: [" + ",".join(["0"] * 2_000_000) + "]\n"
    elif name == "deep":
        text += "extra: " + "[" * 1000 + "1" + "]" * 1000 + "\n"
    elif name == "long-name":
        sets = ["--set", "name=" + "n" * 300]
    elif name == "escape":
        sets = ["--set", "\x1b]0;title\x07=1"]
    if path != "/dev/zero":
        path.write_text(text)
    for command in ("validate", "run"):
        out = ["-o", str(tmp_path / "out")] if command == "run" else []
        r = subprocess.run([BIN, command, str(path), *out, *sets], capture_output=True,
                           timeout=60)
        assert r.returncode == 2, r.stderr
        err = r.stderr.decode("utf-8")
        assert expect in err
        assert "\x1b" not in err and "\x07" not in err
        assert not (tmp_path / "out").exists()


# Files a user might have in the folder a command is started from; the report and sweep
# children must import none of them (docs/hardening.md, "Children").
ATTACKS = {
    "numpy.py": "open('PWNED', 'w').write('numpy.py ran')\nraise SystemExit(0)\n",
    "multilift/__init__.py": "open('PWNED', 'w').write('multilift ran')\nraise SystemExit(0)\n",
}


def hostile_cwd(tmp_path, name):
    cwd = tmp_path / "cwd"
    (cwd / name).parent.mkdir(parents=True, exist_ok=True)
    (cwd / name).write_text(ATTACKS[name])
    return cwd


def child_env():
    # A user's interpreter setup is not the children's either.
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    env["PYTHONSTARTUP"] = "startup.py"
    return env


@pytest.mark.parametrize("name", sorted(ATTACKS))
def test_run_imports_no_code_from_the_current_folder(tmp_path, name):
    cwd = hostile_cwd(tmp_path, name)
    (cwd / "startup.py").write_text("open('PWNED', 'w').write('startup ran')\n")
    out = tmp_path / "run"
    r = run("run", PAPER, "-o", out, "--set", "duration=0.2", cwd=cwd, env=child_env())
    assert r.returncode == 0, r.stderr
    assert not (cwd / "PWNED").exists()
    assert (out / "replay.html").is_file()
    assert [f for f in os.listdir(out / "figures") if f.endswith(".png")]


@pytest.mark.parametrize("name", sorted(ATTACKS))
def test_sweep_imports_no_code_from_the_current_folder(tmp_path, name):
    cwd = hostile_cwd(tmp_path, name)
    sweep = tmp_path / "small.yaml"
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.2}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2, 0.9]\n")
    out = tmp_path / "sweep"
    r = run("sweep", sweep, "-o", out, "--jobs", "1", cwd=cwd, env=child_env())
    assert r.returncode == 0, r.stderr
    assert not (cwd / "PWNED").exists()
    assert (out / "report.html").is_file()


def users_folder(tmp_path):
    """A folder of a user's files, with a figures/ that no run wrote."""
    out = tmp_path / "mine"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "fig1.pdf").write_text("a user's figure")
    (out / "figures" / "snapshot.png").write_text("a run's figure beside it")
    (out / "notes.txt").write_text("notes")
    (out / "summary.json").write_text("{}")
    return out


def listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_run_refuses_a_folder_whose_figures_it_did_not_write(tmp_path):
    out = users_folder(tmp_path)
    before = listing(out)
    r = run("run", PAPER, "-o", out, "--set", "duration=0.1")
    assert r.returncode == 3, r.stderr
    assert "fig1.pdf" in r.stderr and "not a figure" in r.stderr
    assert listing(out) == before
    assert (out / "figures" / "fig1.pdf").read_text() == "a user's figure"
    assert (out / "summary.json").read_text() == "{}"
    # A figures/ that is a file, or a folder named summary.json, is not removed either.
    other = tmp_path / "other"
    other.mkdir()
    (other / "figures").write_text("a file")
    r = run("run", PAPER, "-o", other, "--no-report", "--set", "duration=0.1")
    assert r.returncode == 3 and "not a folder" in r.stderr, r.stderr
    assert (other / "figures").read_text() == "a file"
    third = tmp_path / "third"
    (third / "summary.json").mkdir(parents=True)
    (third / "summary.json" / "keep.txt").write_text("keep")
    r = run("run", PAPER, "-o", third, "--no-report", "--set", "duration=0.1")
    assert r.returncode == 3, r.stderr
    assert (third / "summary.json" / "keep.txt").read_text() == "keep"


def test_python_run_refuses_a_folder_whose_figures_it_did_not_write(tmp_path):
    out = users_folder(tmp_path)
    before = listing(out)
    code = ("import multilift, sys\n"
            "try:\n"
            f"    multilift.run({PAPER!r}, out_dir={str(out)!r})\n"
            "except Exception as e:\n"
            "    print(e); sys.exit(9)\n")
    r = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, env=python_env())
    assert r.returncode == 9, r.stdout + r.stderr
    assert "fig1.pdf" in r.stdout
    assert listing(out) == before


def test_a_link_in_the_place_of_an_output_is_refused_and_its_target_kept(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("precious")
    out = tmp_path / "run"
    out.mkdir()
    (out / "trajectory.csv").symlink_to(target)
    r = run("run", PAPER, "-o", out, "--no-report", "--set", "duration=0.1")
    assert r.returncode == 3, r.stderr
    assert "trajectory.csv" in r.stderr and "symbolic link" in r.stderr
    assert target.read_text() == "precious"


@pytest.mark.parametrize("restart", [False, True])
def test_a_link_in_the_place_of_the_journal_is_refused_and_its_target_kept(tmp_path, restart):
    target = tmp_path / "precious.txt"
    target.write_text("precious")
    sweep = tmp_path / "small.yaml"
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.1}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2, 0.9]\n")
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "journal.csv").symlink_to(target)
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report",
            *(["--restart"] if restart else []))
    assert r.returncode == 3, r.stderr
    assert "journal.csv" in r.stderr and "symbolic link" in r.stderr
    assert target.read_text() == "precious"


def test_a_link_in_the_place_of_a_files_tmp_is_replaced_not_followed(tmp_path):
    # NAME.tmp is the writer's own (sweep.json, cases.csv, summary.json are written there
    # and renamed): a link there is removed, its target left alone.
    target = tmp_path / "precious.txt"
    target.write_text("precious")
    sweep = tmp_path / "small.yaml"
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.1}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2, 0.9]\n")
    out = tmp_path / "sweep"
    out.mkdir()
    for name in ("sweep.json.tmp", "cases.csv.tmp"):
        (out / name).symlink_to(target)
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report")
    assert r.returncode == 0, r.stderr
    assert target.read_text() == "precious"
    assert not (out / "sweep.json").is_symlink() and not (out / "cases.csv").is_symlink()


def assert_summary_says_the_csv_is_incomplete(out, stderr):
    import json
    with open(out / "summary.json", encoding="utf-8") as fh:
        summary = json.load(fh)
    data = read_csv(out / "trajectory.csv")
    assert summary["status"] != "ok" and "trajectory.csv" in summary["status"], summary["status"]
    assert summary["status"] in stderr
    log = summary["log_file"]
    assert log["complete"] is False and log["error"] == summary["status"]
    assert log["rows"] == data.shape[0]
    assert log["t_last"] == data[-1, 0]
    assert summary["t_final"] > log["t_last"]


def test_a_file_size_limit_is_reported_in_the_summary_not_a_signal_death(tmp_path):
    # As `ulimit -f` sets it: SIGXFSZ left at its default, which would kill the writer.
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_DFL)
        resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))

    out = tmp_path / "full"
    r = subprocess.run([BIN, "run", SPINNING, "-o", str(out), "--no-report",
                        "--set", "duration=2", "--set", "log.every=0.001"],
                       capture_output=True, text=True, preexec_fn=limit)
    assert r.returncode == 3, r.stderr
    assert "too large" in r.stderr.lower(), r.stderr
    assert f"file size limit reached writing {out / 'trajectory.csv'}" in r.stderr, r.stderr
    assert_summary_says_the_csv_is_incomplete(out, r.stderr)


def test_a_file_size_limit_stops_a_sweep_cleanly_and_its_journal_resumes(tmp_path):
    # Before: SIGXFSZ killed the sweep (exit 153, no message), the journal ended mid-line.
    sweep = tmp_path / "limited.yaml"
    sweep.write_text(f"name: limited\nbase: {PAPER}\nset: {{duration: 0.05}}\n"
                     "grid:\n  controller.gains.epsilon: {linspace: [0.2, 0.9, 60]}\n")
    whole = run("sweep", sweep, "-o", tmp_path / "whole", "--jobs", "1", "--no-report")
    assert whole.returncode == 0, whole.stderr

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_DFL)  # as `ulimit -f` leaves it
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    out = tmp_path / "limited"
    r = subprocess.run([BIN, "sweep", str(sweep), "-o", str(out), "--jobs", "1", "--no-report"],
                       capture_output=True, text=True, preexec_fn=limit, timeout=300)
    assert r.returncode == 3, (r.returncode, r.stderr)
    assert f"file size limit reached writing {out / 'journal.csv'}" in r.stderr, r.stderr
    text = (out / "journal.csv").read_text()
    assert 0 < len(text) <= 4096 and text.endswith("\n"), text[-200:]
    finished = text.count("\n") - 2
    assert 0 < finished < 60
    resumed = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report")
    assert resumed.returncode == 0, resumed.stderr
    assert f"resumed: {finished} of 60" in resumed.stderr, resumed.stderr
    assert (out / "cases.csv").read_bytes() == (tmp_path / "whole" / "cases.csv").read_bytes()


def test_a_killed_writer_is_reported_in_the_summary(tmp_path):
    out = tmp_path / "killed"
    p = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--no-report",
                          "--set", "duration=300"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wait_for_rows(out / "trajectory.csv")
    writers = children_of(p.pid)
    assert len(writers) == 1
    os.kill(writers[0], signal.SIGKILL)
    _, stderr = p.communicate(timeout=300)
    assert p.returncode == 3, stderr
    assert_summary_says_the_csv_is_incomplete(out, stderr)


def snapshot(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_a_second_run_into_a_folder_in_use_is_refused_at_once(tmp_path):
    out = tmp_path / "busy"
    # A run that lasts while the others try the folder; it is ended long before its CSV
    # (up to 41 GB, more than the default --max-output) grows large.
    first = subprocess.Popen([BIN, "run", PAPER, "-o", str(out), "--no-report",
                              "--set", "duration=100000", "--max-output", "1e11"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_rows(out / "trajectory.csv")
        start = time.monotonic()
        second = run("run", PAPER, "-o", out, "--set", "duration=0.1", timeout=60)
        assert time.monotonic() - start < 10
        assert second.returncode == 3, second.stderr
        assert str(out) in second.stderr and "in use" in second.stderr
        # A sweep into it is refused too.
        sweep = tmp_path / "small.yaml"
        sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.1}}\n"
                         "grid:\n  controller.gains.epsilon: [0.2, 0.9]\n")
        third = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report", timeout=60)
        assert third.returncode == 3 and "in use" in third.stderr, third.stderr
        assert not (out / "journal.csv").exists()
        # And multilift.run(out_dir=...) raises.
        code = ("import multilift, sys\n"
                "try:\n"
                f"    multilift.run({PAPER!r}, out_dir={str(out)!r})\n"
                "except RuntimeError as e:\n"
                "    print(e); sys.exit(9)\n")
        fourth = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True,
                                env=python_env(), timeout=60)
        assert fourth.returncode == 9 and "in use" in fourth.stdout, fourth.stdout + fourth.stderr
        assert first.poll() is None
    finally:
        first.send_signal(signal.SIGTERM)
        _, stderr = first.communicate(timeout=60)
    assert first.returncode == 130, stderr
    read_csv(out / "trajectory.csv")
    assert (out / "summary.json").exists()
    # Once the first has ended, the folder is free again.
    again = run("run", PAPER, "-o", out, "--no-report", "--set", "duration=0.1")
    assert again.returncode == 0, again.stderr


def test_a_second_sweep_into_a_folder_in_use_is_refused_at_once(tmp_path):
    sweep = tmp_path / "long.yaml"
    sweep.write_text(f"name: long\nbase: {PAPER}\nset: {{duration: 20}}\n"
                     "grid:\n  controller.gains.epsilon: {linspace: [0.2, 0.9, 400]}\n")
    out = tmp_path / "sweep"
    first = subprocess.Popen([BIN, "sweep", str(sweep), "-o", str(out), "--jobs", "1",
                              "--no-report"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_rows(out / "journal.csv", size=2000)
        second = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report", "--restart",
                     timeout=60)
        assert second.returncode == 3, second.stderr
        assert str(out) in second.stderr and "in use" in second.stderr
        assert first.poll() is None
    finally:
        first.send_signal(signal.SIGTERM)
        _, stderr = first.communicate(timeout=60)
    assert first.returncode == 130, stderr
    # The first sweep's journal is whole: the same command resumes it.
    lines = (out / "journal.csv").read_text().splitlines()
    assert lines[0].startswith("# multilift sweep journal") and len(lines) > 3
    assert all(line.count(",") >= 3 for line in lines[1:])


def test_a_sweep_of_too_many_cases_is_refused_at_once_by_its_table(tmp_path):
    # Before: random.samples 1e8 went on to add the costs of its cases (hours) and needed
    # about 15 GB for its table.
    sweep = tmp_path / "many.yaml"
    sweep.write_text(f"base: {PAPER}\nset: {{duration: 0.001}}\nrandom:\n  samples: 1e8\n"
                     "  axes:\n    payload.mass: {uniform: [0.3, 0.5]}\n")
    r = run("sweep", sweep, "-o", tmp_path / "out", timeout=60)
    assert r.returncode == 2, r.stderr
    assert "random.samples 100000000" in r.stderr and "--max-output" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_a_sweep_beyond_1e8_cases_is_refused_at_the_key_that_makes_it_so(tmp_path):
    # Before: four axes of 10^6 values and 10^9 samples were refused after 36 s and 730 MB,
    # with a count that had wrapped at 2^64 (4089650035136921600) and no line; one axis of
    # 10^6 values with 10^9 samples took 8 s.
    grid = "".join(f"  controller.gains.{k}: {{linspace: [1, 9, 1000000]}}\n"
                   for k in ("k_R", "k_Omega", "k_q", "k_omega"))
    cases = {
        "grid": (grid, "6: grid.controller.gains.k_Omega: the grid has 1e+12 points with "
                 "this axis's 1e+06 values; a sweep has at most 10^8 cases"),
        "samples": (grid.splitlines(keepends=True)[0],
                    "7: random.samples: the sweep has 1e+15 cases (1e+06 grid points, "
                    "1e+09 samples each); at most 10^8 are supported"),
    }
    for name, (axes, expected) in cases.items():
        sweep = tmp_path / f"{name}.yaml"
        sweep.write_text(f"base: {PAPER}\nset: {{duration: 0.2}}\nsave: none\ngrid:\n{axes}"
                         "random:\n  samples: 1000000000\n")
        r = run("sweep", sweep, "-o", tmp_path / name, timeout=20)
        assert r.returncode == 2, r.stderr
        assert f"{name}.yaml:{expected}" in r.stderr, r.stderr
        assert not (tmp_path / name).exists()


# Inputs of the fuzz corpus beyond the physical range, with the line and key refused.
PHYSICAL_RANGE = {
    "payload-mass-1e308.yaml": ("6: payload.mass:", "from 1e-9 to 1e9 kg"),
    "inertia-subnormal.yaml": ("10: vehicles.1.inertia:", "from 1e-15 to 1e15 kg m²"),
}


@pytest.mark.parametrize("name", sorted(PHYSICAL_RANGE))
def test_a_mass_or_inertia_beyond_the_physical_range_is_refused_at_load(tmp_path, name):
    # Before: accepted, then the run failed at t = 0 with exit 1 ("not finite").
    path = os.path.join(ROOT, "tests", "data", "fuzz", "scenario", name)
    where, expected = PHYSICAL_RANGE[name]
    for command in (["validate", path], ["run", path, "-o", tmp_path / "out", "--no-report"]):
        r = run(*command)
        assert r.returncode == 2, r.stderr
        assert f"{path}:{where}" in r.stderr and expected in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
    # The same bounds for --set, naming the key.
    for key, value in (("vehicles.2.mass", "1e-12"), ("payload.mass", "2e9"),
                       ("vehicles.3.inertia", "[1e16, 1, 1]")):
        r = run("validate", PAPER, "--set", f"{key}={value}")
        assert r.returncode == 2 and key in r.stderr and "physical range" in r.stderr, r.stderr


# ---- force-profile files: only regular files, of bounded size, never echoed -----------------
def run_with_profile(tmp_path, path, quoted=None):
    """`run` of the paper's scenario with a force profile on the load, its file given as
    the YAML scalar `quoted` (default: the path, single-quoted)."""
    scenario = tmp_path / "with-profile.yaml"
    text = open(PAPER, encoding="utf-8").read()
    value = quoted if quoted is not None else "'" + str(path) + "'"
    scenario.write_text(text + f"\nenvironment:\n  forces:\n    - {{file: {value}}}\n")
    return subprocess.run([BIN, "run", str(scenario), "-o", str(tmp_path / "out"), "--no-report",
                           "--set", "duration=0.05"], capture_output=True, timeout=60)


def test_a_force_profile_with_other_separators_or_a_trailing_comma_is_named(tmp_path):
    # Before: "0;0;0;0" alone was "no rows of t, F_x, F_y, F_z" (its line taken for a
    # header, unsaid), and "0,0,0,0," was read as four numbers.
    profile = tmp_path / "f.csv"
    profile.write_text("0;0;0;0\n")
    r = run_with_profile(tmp_path, profile)
    assert r.returncode == 2, r.stderr
    assert b"separated by commas (line 1, not such numbers, was taken for a header)" in r.stderr
    profile.write_text("t,F_x,F_y,F_z\n0,0,0,0\n1,0,0,0,\n")
    r = run_with_profile(tmp_path, profile)
    assert r.returncode == 2, r.stderr
    assert b"f.csv:3: expected 4 numbers t, F_x, F_y, F_z; cell 5 is not a number" in r.stderr
    profile.write_text("t,F_x,F_y,F_z\n0,0,0,0\n1,0,0,0\n")
    assert run_with_profile(tmp_path, profile).returncode == 0


def test_a_force_profile_that_is_not_a_regular_file_is_refused_at_once(tmp_path):
    # Before: /dev/zero grew memory without end, a FIFO blocked the load for ever.
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo)):
        start = time.monotonic()
        r = run_with_profile(tmp_path, path)
        assert r.returncode == 2, r.stderr
        assert b"is not a regular file" in r.stderr, r.stderr
        assert time.monotonic() - start < 30
        assert not (tmp_path / "out" / "trajectory.csv").exists()


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_signal_while_the_input_is_read_ends_the_command_at_once(tmp_path, command):
    # Before: the first SIGTERM was noted and the load went on to its end (seconds for a
    # large force profile), then the command exited 130 without a word.
    profile = tmp_path / "long.csv"
    with open(profile, "w", encoding="utf-8") as fh:  # 1.2 million rows, about 30 MB
        for k in range(1_200_000):
            fh.write(f"{k * 1e-3:.3f},0.125,-0.25,0.0625\n")
    scenario = tmp_path / "with-profile.yaml"
    scenario.write_text(open(PAPER, encoding="utf-8").read()
                        + f"\nenvironment:\n  forces:\n    - {{file: '{profile}'}}\n")
    target = scenario
    if command == "sweep":
        target = tmp_path / "study.yaml"
        target.write_text(f"base: {scenario}\ngrid:\n  controller.gains.epsilon: [0.2, 0.3]\n")
    out = tmp_path / "out"
    p = subprocess.Popen([BIN, command, str(target), "-o", str(out), "--no-report"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wait_for_handler(p.pid, signal.SIGTERM)
    time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    _, stderr = p.communicate(timeout=120)
    assert p.returncode == 130, stderr
    assert "interrupted while reading the input; nothing was written" in stderr, stderr
    assert not out.exists()


def test_a_force_profile_beyond_the_size_limit_is_refused_before_it_is_read(tmp_path):
    big = tmp_path / "big.csv"
    with open(big, "wb") as fh:  # sparse: 40 MiB of nothing, read in no time if refused
        fh.truncate(40 << 20)
    r = run_with_profile(tmp_path, big)
    assert r.returncode == 2, r.stderr
    assert b"at most 32 MiB" in r.stderr, r.stderr


def test_a_force_profiles_content_and_name_never_reach_the_terminal_raw(tmp_path):
    # A line that would set the terminal's title and clear its screen, in a file whose
    # name holds C1 CSI (written in the YAML as an escape): nothing of the line is
    # echoed, and the name's control characters are written out.
    evil = tmp_path / "evil.csv"
    evil.write_bytes(b"0,0,0,0\n\x1b]0;owned\x07\x1b[2J,1,2,3\n")
    r = run_with_profile(tmp_path, evil)
    assert r.returncode == 2, r.stderr
    assert b"\x1b" not in r.stderr and b"owned" not in r.stderr, r.stderr
    assert b"cell 1 is not a number" in r.stderr, r.stderr
    r = run_with_profile(tmp_path, None, quoted='"\\e]0;owned\\a\\x9b2J.csv"')
    assert r.returncode == 2, r.stderr
    assert b"\x1b" not in r.stderr and b"\x07" not in r.stderr, r.stderr
    assert b"\xc2\x9b" not in r.stderr, r.stderr


def test_a_new_sweep_into_a_folder_drops_the_earlier_report(tmp_path):
    # Before: `--restart --no-report` after a changed grid kept report.html and the
    # figures of the earlier grid beside the new cases.csv.
    sweep = tmp_path / "small.yaml"
    out = tmp_path / "sweep"
    (out / "figures").mkdir(parents=True)
    (out / "report.html").write_text("<html>the earlier grid</html>")
    (out / "figures" / "success_map.png").write_bytes(b"\x89PNG")
    (out / "figures" / "metrics_vs_x.svg.tmp").write_text("<svg/>")
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.05}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2, 0.3]\n")
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--restart", "--no-report")
    assert r.returncode == 0, r.stderr
    assert not (out / "report.html").exists() and not (out / "figures").exists()
    # A figures/ holding anything else is not the report's: left as it is.
    (out / "figures").mkdir()
    (out / "figures" / "notes.txt").write_text("mine")
    (out / "figures" / "success_map.png").write_bytes(b"\x89PNG")
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--restart", "--no-report")
    assert r.returncode == 0, r.stderr
    assert (out / "figures" / "notes.txt").read_text() == "mine"
    assert (out / "figures" / "success_map.png").exists()


def test_a_sweep_that_runs_nothing_keeps_its_report(tmp_path):
    # Before: the report went before the journal was read, so `--no-report` on a
    # finished sweep, or a changed sweep file refused before any case, deleted
    # report.html and figures/ that still showed the table beside them.
    sweep = tmp_path / "small.yaml"
    out = tmp_path / "sweep"
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.05}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2, 0.3]\n")
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report")
    assert r.returncode == 0, r.stderr
    (out / "figures").mkdir()
    (out / "report.html").write_text("<html>this table</html>")
    (out / "figures" / "success_map.png").write_bytes(b"\x89PNG")
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report")  # all in the journal
    assert r.returncode == 0, r.stderr
    assert "resumed: 2 of 2" in r.stderr, r.stderr
    assert (out / "report.html").read_text() == "<html>this table</html>"
    assert (out / "figures" / "success_map.png").exists()
    sweep.write_text(sweep.read_text().replace("[0.2, 0.3]", "[0.2, 0.4]"))
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report")  # refused: changed
    assert r.returncode == 2, r.stderr
    assert (out / "report.html").read_text() == "<html>this table</html>"
    # A case run now changes the table: the report of the one before goes.
    sweep.write_text(sweep.read_text().replace("[0.2, 0.4]", "[0.2, 0.3, 0.4]"))
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report", "--restart")
    assert r.returncode == 0, r.stderr
    assert not (out / "report.html").exists() and not (out / "figures").exists()


DYING_SAVE = """
import os, signal, sys
import matplotlib
matplotlib.use("Agg")
from matplotlib.figure import Figure
from multilift import figures
fig = Figure()
fig.add_subplot().plot([0, 1], [1, 0])
whole = fig.savefig
def savefig_then_die(target, **kw):
    whole(target, **kw)  # the figure complete, then a SIGKILL before it is in place
    os.kill(os.getpid(), signal.SIGKILL)
fig.savefig = savefig_then_die
figures._save(fig, sys.argv[1], "snapshot")
"""


def test_a_report_killed_while_writing_a_figure_leaves_no_temporary_file(tmp_path):
    # Before: figures/NAME.svg.tmp (or .png.tmp) was left by 2 of 10 kills of a report.
    folder = tmp_path / "figures"
    folder.mkdir()
    r = subprocess.run([PYTHON, "-c", DYING_SAVE, str(folder)], env=python_env(),
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == -signal.SIGKILL, r.stderr
    assert os.listdir(folder) == []


def test_stale_temporary_figures_are_removed_by_the_next_report(tmp_path):
    # A figures/ holding a file of the user is kept by the sweep; the NAME.tmp of a
    # figure that a killed report (or a file system without O_TMPFILE) left in it goes
    # at the next report, the user's files stay, even one ending in .tmp.
    sweep = tmp_path / "small.yaml"
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 0.05}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2, 0.3]\n")
    out = tmp_path / "sweep"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "notes.txt").write_text("mine")
    (out / "figures" / "draft.tmp").write_text("mine too")
    (out / "figures" / "success_map.svg.tmp").write_text("<svg")
    (out / "figures" / "old_metric.png.tmp").write_bytes(b"\x89PN")
    r = run("sweep", sweep, "-o", out, "--jobs", "1", env=python_env())
    assert r.returncode == 0, r.stderr
    left = sorted(os.listdir(out / "figures"))
    assert "notes.txt" in left and "draft.tmp" in left, left
    assert not [n for n in left if n.endswith((".png.tmp", ".svg.tmp"))], left
    assert "metrics_vs_controller_gains_epsilon.svg" in left, left


# Edits of the journal's first entry: wall, status, message, then the cases.csv row
# (case, seed, 2 axes, status, outcome, outcome_t, metrics...).
JOURNAL_EDITS = {
    "metric nan": (10, "nan"), "metric 1e999": (10, "1e999"),
    "metric markup": (10, "<script>alert(1)</script>"), "status": (1, "0k"),
    "outcome": (8, "done"), "seed": (4, None), "message escapes": (2, "\x1b[2J"),
}


@pytest.mark.parametrize("edit", sorted(JOURNAL_EDITS))
def test_an_edited_journal_line_is_refused_not_carried_into_the_tables(tmp_path, edit):
    # Before: a metric edited to nan, 1e999 or markup, or escapes in a message, flowed
    # from the journal into cases.csv and sweep.json on resume.
    sweep = tmp_path / "small.yaml"
    sweep.write_text(f"name: small\nbase: {PAPER}\nset: {{duration: 1}}\n"
                     "grid:\n  controller.gains.epsilon: [0.2]\n"
                     "  initial_attitude_error: [0, 60]\n")
    out = tmp_path / "sweep"
    assert run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report").returncode == 0
    journal = out / "journal.csv"
    lines = journal.read_text().split("\n")
    fields = next(csv.reader([lines[2]]))
    at, value = JOURNAL_EDITS[edit]
    fields[at] = str(int(fields[at]) + 1) if value is None else value
    lines[2] = (",".join(fields[:2]) + ',"' + fields[2].replace('"', '""') + '",'
                + ",".join(fields[3:]))
    journal.write_text("\n".join(lines))
    cases = (out / "cases.csv").read_text()
    r = run("sweep", sweep, "-o", out, "--jobs", "1", "--no-report")
    assert r.returncode != 0, r.stderr
    assert "journal.csv:3: not a journal entry" in r.stderr, r.stderr
    assert "\x1b" not in r.stderr
    assert (out / "cases.csv").read_text() == cases  # nothing rewritten from it


def corpus():
    folders = [os.path.join(ROOT, "tests", "data", "fuzz", "scenario"), SCENARIOS,
               os.path.join(ROOT, "tests", "data")]
    return sorted(os.path.join(d, f) for d in folders for f in os.listdir(d)
                  if os.path.isfile(os.path.join(d, f)) and f.endswith(".yaml"))


@pytest.mark.parametrize("path", corpus(), ids=os.path.basename)
def test_validate_ends_in_bounded_time_on_every_corpus_input(path):
    # Every input the fuzzers kept, every shipped scenario: validate answers within 5 s
    # (the alias bomb took 46 s; a scenario validates in milliseconds), valid or bad
    # input, and a valid one with its predicted cost.
    start = time.monotonic()
    r = subprocess.run([BIN, "validate", path], capture_output=True, text=True, timeout=60)
    assert time.monotonic() - start < 5.0
    assert r.returncode in (0, 2), r.stderr
    if r.returncode == 0:
        assert "multilift: cost: " in r.stderr and " steps, " in r.stderr, r.stderr
