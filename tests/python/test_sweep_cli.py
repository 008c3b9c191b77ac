"""`multilift sweep` as a user meets it: the table for any number of threads, a sweep
killed with SIGKILL and resumed, a changed sweep file refused, cases reproduced alone with
`multilift run`, and bad files named with file:line:key."""

import csv
import json
import os
import signal
import subprocess
import time

import pytest

BIN = os.environ.get("MULTILIFT_BIN")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PAPER = os.path.join(ROOT, "scenarios", "paper-relative-n4.yaml")

pytestmark = pytest.mark.skipif(not BIN, reason="needs MULTILIFT_BIN (run through ctest)")


def sweep_file(tmp_path, duration=1.0, samples=3, extra=""):
    p = tmp_path / "study.yaml"
    p.write_text(
        f"base: {PAPER}\n"
        f"set: {{duration: {duration}}}\n"
        "grid:\n"
        "  controller.gains.epsilon: [0.2, 0.9]\n"
        "  initial_attitude_error: [0, 90]\n"
        "random:\n"
        f"  samples: {samples}\n"
        "  seed: 7\n"
        "  axes:\n"
        "    payload.mass: {normal: {mean: 0.4, std: 0.05}, min: 0.2}\n" + extra)
    return p


def run(*args, **kw):
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True, **kw)


def test_the_table_is_the_same_for_one_and_two_threads(tmp_path):
    s = sweep_file(tmp_path)
    one = run("sweep", s, "-o", tmp_path / "one", "--jobs", 1, "--no-report")
    two = run("sweep", s, "-o", tmp_path / "two", "--jobs", 2, "--no-report")
    assert one.returncode == 0, one.stderr
    assert two.returncode == 0, two.stderr
    a = (tmp_path / "one" / "cases.csv").read_bytes()
    assert a == (tmp_path / "two" / "cases.csv").read_bytes()
    rows = list(csv.DictReader(a.decode().splitlines()))
    assert [int(r["case"]) for r in rows] == list(range(12))
    assert {r["status"] for r in rows} <= {"ok", "non-finite", "singularity"}
    assert "nan" not in a.decode().lower()


def test_a_sweep_killed_and_resumed_equals_the_uninterrupted_one(tmp_path):
    s = sweep_file(tmp_path, duration=2.0, samples=4)
    whole = run("sweep", s, "-o", tmp_path / "whole", "--no-report")
    assert whole.returncode == 0, whole.stderr
    out = tmp_path / "killed"
    journal = out / "journal.csv"
    p = subprocess.Popen([BIN, "sweep", str(s), "-o", str(out), "--no-report", "--jobs", "2"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # Kill once a few cases are in the journal (two header lines before them).
    deadline = time.time() + 120
    while time.time() < deadline:
        if journal.exists() and journal.read_text().count("\n") >= 2 + 3:
            break
        time.sleep(0.01)
    p.send_signal(signal.SIGKILL)
    p.wait()
    lines = journal.read_text().count("\n") - 2
    assert 3 <= lines < 16, "the kill came too late to test a resume"
    resumed = run("sweep", s, "-o", out, "--no-report")
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed" in resumed.stderr
    assert (out / "cases.csv").read_bytes() == (tmp_path / "whole" / "cases.csv").read_bytes()


def test_a_changed_sweep_file_is_refused_unless_restarted(tmp_path):
    s = sweep_file(tmp_path, duration=0.3, samples=1)
    out = tmp_path / "o"
    assert run("sweep", s, "-o", out, "--no-report").returncode == 0
    s.write_text(s.read_text().replace("seed: 7", "seed: 8"))
    r = run("sweep", s, "-o", out, "--no-report")
    assert r.returncode == 2
    assert "--restart" in r.stderr and "changed" in r.stderr
    r = run("sweep", s, "-o", out, "--no-report", "--restart")
    assert r.returncode == 0, r.stderr


def test_a_case_alone_reproduces_its_row(tmp_path):
    s = sweep_file(tmp_path, duration=1.5, samples=1,
                   extra="    vehicles.*.link_length: {uniform: [0.5, 1.0]}\n")
    out = tmp_path / "o"
    r = run("sweep", s, "-o", out, "--no-report", "--write-cases")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader((out / "cases.csv").read_text().splitlines()))
    for row in rows[:2]:
        case = row["case"]
        single = run("run", out / "cases" / f"{case}.yaml", "-o", tmp_path / f"run{case}",
                     "--no-report")
        assert single.returncode in (0, 1), single.stderr
        traj = list(csv.DictReader((tmp_path / f"run{case}" / "trajectory.csv").read_text()
                                   .splitlines()))
        last = traj[-1]
        e = sum((float(last[f"y_{c}"]) - float(last[f"yd_{c}"])) ** 2 for c in "xyz") ** 0.5
        peak = max(sum((float(t[f"y_{c}"]) - float(t[f"yd_{c}"])) ** 2 for c in "xyz") ** 0.5
                   for t in traj)
        # Bit-identical runs; the only rounding is of the norm computed here in Python.
        assert float(row["final_e_y"]) == pytest.approx(e, rel=1e-14, abs=1e-300)
        assert float(row["peak_e_y"]) == pytest.approx(peak, rel=1e-14)


def test_write_cases_on_a_finished_sweep_writes_every_case(tmp_path):
    """--write-cases given when the sweep resumes: the cases already in the journal get
    their files too (before, cases/ was made and left empty), the same as a fresh run's."""
    s = sweep_file(tmp_path, duration=0.3, samples=1)
    out, fresh = tmp_path / "o", tmp_path / "fresh"
    assert run("sweep", s, "-o", out, "--no-report").returncode == 0
    r = run("sweep", s, "-o", out, "--no-report", "--write-cases")
    assert r.returncode == 0, r.stderr
    assert run("sweep", s, "-o", fresh, "--no-report", "--write-cases").returncode == 0
    names = sorted(p.name for p in (fresh / "cases").iterdir())
    assert names and sorted(p.name for p in (out / "cases").iterdir()) == names
    for name in names:
        assert (out / "cases" / name).read_text() == (fresh / "cases" / name).read_text()


def test_bad_sweep_files_are_named_with_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"base: {PAPER}\ngrid:\n  controller.gains.epsilonn: [0.2]\n")
    r = run("sweep", bad, "-o", tmp_path / "o")
    assert r.returncode == 2
    assert f"{bad}:3: grid.controller.gains.epsilonn:" in r.stderr
    assert "epsilon" in r.stderr
    assert not (tmp_path / "o").exists()
    r = run("sweep", tmp_path / "missing.yaml")
    assert r.returncode == 2 and "missing.yaml" in r.stderr


def test_every_rejected_key_of_a_sweep_file_is_named(tmp_path):
    # docs/scenarios.md, "All errors at once": the sweep's own keys, then (when they are
    # right) every axis whose values the base scenario rejects, each on a line.
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"base: {PAPER}\nsamplez: 3\nseed: x\n"
                   "grid:\n  controller.gains.epsilon: [0.2]\n")
    r = run("sweep", bad, "-o", tmp_path / "o")
    assert r.returncode == 2
    assert r.stderr.splitlines() == [
        f"multilift: error: {bad}:2: samplez: unknown key; expected one of: name, base, set, "
        "grid, random, seed, seeds, metrics, save, settling, timeout",
        f"multilift: error: {bad}:3: seed: expected a number, found 'x'",
        f"multilift: error: {bad}: 2 errors"]
    values = tmp_path / "values.yaml"
    values.write_text(f"base: {PAPER}\ngrid:\n  controller.gains.epsilon: [0.2, -1, -2]\n"
                      "  payload.mass: [abc]\n")
    r = run("sweep", values, "-o", tmp_path / "o")
    assert r.returncode == 2
    lines = r.stderr.splitlines()
    assert len(lines) == 3, r.stderr
    assert lines[0].startswith(f"multilift: error: {values}:3: grid.controller.gains.epsilon: ")
    assert "(value -1, in " in lines[0]  # the first rejected value of the axis
    assert lines[1].startswith(f"multilift: error: {values}:4: grid.payload.mass: ")
    assert lines[2] == f"multilift: error: {values}: 2 errors"
    assert not (tmp_path / "o").exists()


REJECTIONS = os.path.join(ROOT, "tests", "data", "sweep-rejections.json")


def test_every_rejection_of_a_sweep_file_keeps_its_message(tmp_path):
    """Each bad sweep file of tests/data/sweep-rejections.json, next to a copy of the
    paper's scenario as paper.yaml, gets exactly the stderr and exit status recorded
    there: scripts match these messages, so a change of wording is a change of
    interface. (Recorded from `multilift sweep study.yaml -o out --jobs 1 --no-report`
    run in that folder.)"""
    with open(REJECTIONS, encoding="utf-8") as fh:
        cases = json.load(fh)
    assert len(cases) >= 150
    with open(PAPER, encoding="utf-8") as fh:
        paper = fh.read()
    different = []
    for k, case in enumerate(cases):
        d = tmp_path / str(k)
        d.mkdir()
        (d / "paper.yaml").write_text(paper, encoding="utf-8")
        (d / "study.yaml").write_text(case["file"], encoding="utf-8")
        r = subprocess.run([os.path.abspath(BIN), "sweep", "study.yaml", "-o", "out", "--jobs", "1",
                            "--no-report"],
                           cwd=d, capture_output=True, text=True, timeout=120)
        if (r.returncode, r.stderr) != (case["status"], case["stderr"]):
            different.append(f"{case['file']!r}:\n  recorded {case['status']} {case['stderr']}"
                             f"  now      {r.returncode} {r.stderr}")
    assert not different, "\n".join(different)


def test_a_force_profile_changed_before_a_resume_is_refused(tmp_path):
    # Before: the changed file was read by the cases run after the resume (114 of 200
    # rows then differed from a fresh sweep), and nothing said so.
    profile = tmp_path / "gust.csv"
    profile.write_text("t,F_x,F_y,F_z\n0,0,0,0\n0.5,1,0,0\n")
    base = tmp_path / "base.yaml"
    base.write_text(open(PAPER, encoding="utf-8").read()
                    + "\nenvironment:\n  forces:\n    - {file: gust.csv}\n")
    s = tmp_path / "study.yaml"
    s.write_text(f"base: {base}\nset: {{duration: 0.2}}\n"
                 "grid:\n  controller.gains.epsilon: [0.2, 0.9]\n")
    out = tmp_path / "o"
    first = run("sweep", s, "-o", out, "--no-report")
    assert first.returncode == 0, first.stderr
    journal = (out / "journal.csv").read_text().splitlines()
    assert journal[1].startswith("# file sha256 ") and journal[1].endswith(f'"{profile}"')
    # The same file again: resumed.
    again = run("sweep", s, "-o", out, "--no-report")
    assert again.returncode == 0 and "resumed: 2 of 2" in again.stderr, again.stderr
    profile.write_text("t,F_x,F_y,F_z\n0,0,0,0\n0.5,2,0,0\n")
    changed = run("sweep", s, "-o", out, "--no-report")
    assert changed.returncode == 2, changed.stderr
    assert f"the file {profile}, which the cases read, changed" in changed.stderr
    assert "--restart" in changed.stderr
    profile.unlink()
    gone = run("sweep", s, "-o", out, "--no-report")
    assert gone.returncode == 2 and str(profile) in gone.stderr, gone.stderr
    profile.write_text("t,F_x,F_y,F_z\n0,0,0,0\n0.5,2,0,0\n")
    restarted = run("sweep", s, "-o", out, "--no-report", "--restart")
    assert restarted.returncode == 0, restarted.stderr
