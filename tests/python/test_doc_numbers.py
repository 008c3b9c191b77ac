"""Every number that README.md and docs/*.md quote about a shipped scenario or sweep,
against a fresh run of the command line (MULTILIFT_BIN, default build/multilift).

Each claim below names the sentence it sits in, as a pattern in which every `{}` stands
for one quoted number, and the run and the figure of summary.json, trajectory.csv or
cases.csv each number is. The number is compared with what the run gives, rounded to
the precision it is printed with (87 -> a whole number, 2.26 -> two decimals, 6.1e-14
-> two significant digits, 23 % of the cases): the docs claim no more than they print,
and no less. A change that moves a result (the control law, the hold, a reference)
fails here naming the file, the sentence and the number the run gives now;

    python3 tests/python/test_doc_numbers.py --update [MULTILIFT]

writes those numbers into the docs (scripts/regenerate-docs runs it), after which the
words around them are to be read again. A sentence that no longer matches its pattern
fails too: the docs changed, and the claim here must follow.

Wall times ("4 s on 2 cores") and the numbers the C++ tests check themselves (test
tolerances, docs/model.md's hold-off and estimate offsets: tests/test_estimates.cpp)
are not listed here.
"""

import atexit
import csv
import functools
import json
import math
import os
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("MULTILIFT_BIN") or str(REPO / "build" / "multilift")
WORK = pathlib.Path(tempfile.mkdtemp(prefix="multilift-doc-numbers-"))
atexit.register(shutil.rmtree, WORK, True)

# One number as the docs print it: a sign (− or -), digits with thousands commas, a
# fraction, an exponent.
NUMBER = r"[−-]?\d[\d,]*(?:\.\d+)?(?:e[−+-]?\d+)?"


class Run:
    """One `multilift run` of a shipped scenario with --set overrides."""

    def __init__(self, folder, status):
        self.exit = status
        self.summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        with open(folder / "trajectory.csv", newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
        self.columns = {name: [float(r[k]) for r in rows[1:]] for k, name in enumerate(rows[0])}

    def figure(self, name):
        return self.summary["figures"][name]

    def col(self, name):
        return self.columns[name]

    def first(self, name):
        return self.columns[name][0]

    def last(self, name):
        return self.columns[name][-1]

    def events(self, kind):
        return [e for e in self.summary.get("cables", {}).get("events", []) if e["kind"] == kind]

    def slack_time(self, link):
        return self.summary["cables"]["links"][link - 1]["slack_time"]


@functools.lru_cache(maxsize=None)
def run(scenario, *sets):
    folder = WORK / f"run{len(os.listdir(WORK))}"
    args = [BIN, "run", str(REPO / "scenarios" / f"{scenario}.yaml"), "-o", str(folder),
            "--no-report"]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode in (0, 1), f"{' '.join(args)}: exit {r.returncode}\n{r.stderr}"
    return Run(folder, r.returncode)


@functools.lru_cache(maxsize=None)
def sweep(name):
    """The rows of a shipped sweep's cases.csv, as dicts of strings."""
    folder = WORK / f"sweep-{name}"
    args = [BIN, "sweep", str(REPO / "sweeps" / f"{name}.yaml"), "-o", str(folder),
            "--no-report", "--restart"]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, f"{' '.join(args)}: exit {r.returncode}\n{r.stderr}"
    with open(folder / "cases.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def cases(name, column, value):
    """The cases of sweep `name` whose `column` is `value`."""
    return [c for c in sweep(name) if float(c[column]) == value]


def failed(rows):
    return sum(r["status"] != "ok" for r in rows)


def metric(rows, name):
    return [float(r[name]) for r in rows if r[name] != ""]


def seeds(scenario, values):
    """One run per seed 1..10 of a scenario whose sensing and environment are seeded."""
    return [values(run(scenario, f"sensing.seed={s}", f"environment.seed={s}"))
            for s in range(1, 11)]


def plain_seeds(scenario, values):
    """seeds() with the paper's law: the scenario's integral terms off."""
    return [values(run(scenario, "controller.integral=null", f"sensing.seed={s}",
                       f"environment.seed={s}")) for s in range(1, 11)]


def tossed(e):
    """tossed-load-n3-cables with restitution e on its three cables (as the sweep sets it)."""
    return run("tossed-load-n3-cables", *[f"vehicles.{i}.link.restitution={e}" for i in (1, 2, 3)])


def paper(*sets):
    return run("paper-relative-n4", *sets)


EPS = "controller.gains.epsilon"
EA = "paper-epsilon-attitude"
MC = "realistic-monte-carlo"
CR = "cable-restitution"
RESTITUTION = "vehicles.*.link.restitution"


WIND = "environment.wind.mean.1"


CW = "controllers-under-wind"


def option(name, integral, observer=False):
    """The cases of sweep `name` flown with (True) or without (False: the key null,
    written ~) the integral terms and the disturbance observer."""
    return [c for c in sweep(name) if (c["controller.integral"] != "~") == integral
            and (c["controller.disturbance_observer"] != "~") == observer]


def mc_law(integral):
    """The realistic Monte Carlo's cases with or without the integral terms, without the
    observer (the paper's law: both null)."""
    return option(MC, integral)


@functools.lru_cache(maxsize=None)
def moderate_mc():
    """sweeps/realistic-monte-carlo.yaml's starts, without the observer, on
    scenarios/realistic-relative-n4.yaml (moderate turbulence) instead of its light twin."""
    text = (REPO / "sweeps" / f"{MC}.yaml").read_text(encoding="utf-8")
    base = "base: ../scenarios/realistic-relative-n4-light.yaml"
    assert base in text
    text = text.replace(base, f"base: {REPO / 'scenarios' / 'realistic-relative-n4.yaml'}")
    observer = "controller.disturbance_observer: [null, {bandwidth: 5}]"
    assert observer in text
    text = text.replace(observer, "controller.disturbance_observer: [null]")
    spec = WORK / "moderate-monte-carlo.yaml"
    spec.write_text(text.replace(f"name: {MC}", "name: moderate-monte-carlo"), encoding="utf-8")
    folder = WORK / "sweep-moderate"
    args = [BIN, "sweep", str(spec), "-o", str(folder), "--no-report"]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, f"{' '.join(args)}: exit {r.returncode}\n{r.stderr}"
    with open(folder / "cases.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    return ([c for c in rows if c["controller.integral"] != "~"],
            [c for c in rows if c["controller.integral"] == "~"])


def far(rows):
    return sum(float(c["final_e_y"]) > 5.0 for c in rows)


def ok_rows(rows):
    return [r for r in rows if r["status"] == "ok"]


def option_row(integral, observer):
    """A row of the README's table of controller options."""
    mc, cw = option(MC, integral, observer), option(CW, integral, observer)
    return [settled(mc), len(mc), median_final(mc), far(mc), len(ok_rows(cw)), len(cw),
            settled(cw), statistics.median(metric(ok_rows(cw), "rms_e_y"))]


def settled(rows):
    return sum(r["settling_time"] != "" for r in rows)


def median_final(rows):
    return statistics.median(metric(rows, "final_e_y"))


def first_taut(r):
    return r.events("taut")[0]["t"]


def last_event(r):
    return max(e["t"] for e in r.summary["cables"]["events"])


def peak_row(r, name):
    values = r.col(name)
    k = max(range(len(values)), key=values.__getitem__)
    return values[k], r.col("t")[k]


# (file, sentence with {} for each number, a function giving those numbers)

TURN = "rigid-box-n4-cables-turn"
TURN_QP = "rigid-box-n4-cables-turn-qp"
TILT_QP = "rigid-box-n4-cables-tilt-qp"


TMIN = "controller.allocation.tension.min"


def alloc_full():
    """The cases of sweeps/allocation-tension-min.yaml flown with the full model."""
    return [c for c in sweep("allocation-tension-min") if c["controller.model"] == "full"]


def alloc_simplified():
    return [c for c in sweep("allocation-tension-min") if c["controller.model"] == "simplified"]


def hover_share(scenario):
    """m_0 g/n, each link's share of the load's weight at hover (g = 9.81 m/s², the default)."""
    s = run(scenario).summary["scenario"]
    return s["payload"]["mass"] * 9.81 / len(s["vehicles"])


def slack_events(r):
    """The slack events of a run's cables, all links together."""
    return sum(link["slack_events"] for link in r.summary["cables"]["links"])


def along_links(r):
    """Per logged row and link: its tension, |mu<i>| (the desired force's part along the
    actual link, -q_i . mu_id, docs/model.md §16) and the time."""
    n = sum(1 for name in r.columns if name.startswith("tension"))
    return [(r.col(f"tension{i}")[k],
             math.sqrt(sum(r.col(f"mu{i}_{a}")[k] ** 2 for a in "xyz")), t)
            for i in range(1, n + 1) for k, t in enumerate(r.col("t"))]


def least_tension(r, after=0.0):
    """The least logged tension of any link at t >= after, and when."""
    n = sum(1 for name in r.columns if name.startswith("tension"))
    return min((r.col(f"tension{i}")[k], t) for i in range(1, n + 1)
               for k, t in enumerate(r.col("t")) if t >= after)


def lowest_thrust(r):
    """The vehicle whose thrust went lowest, that least f_i, and its largest commanded |M_i|
    and |Omega_i| (summary.json's figures over every step)."""
    n = len(r.summary["scenario"]["vehicles"])
    i = min(range(1, n + 1), key=lambda k: r.figure(f"min_f{k}"))
    return [i, r.figure(f"min_f{i}"), r.figure(f"peak_M_command{i}"), r.figure(f"peak_W{i}")]


CLAIMS = [
    # --- README.md: the paper's figures
    ("README.md",
     "the relative run's |e_y| reaches {} m by its last logged row, and at t = {} s the law "
     "overflows",
     lambda: [paper(f"{EPS}=0.9").last("e_y"), paper(f"{EPS}=0.9").summary["t_final"]]),
    ("README.md", "leaves the pendulum at |e_y| ≈ {} mm after 10 s",
     lambda: [1e3 * run("paper-inverted-pendulum-n1", f"{EPS}=0.3").figure("final_e_y")]),
    ("README.md", "initial attitude errors ψ_i are {}°–{}° for n = 4 (relative {}°, {}°, {}°, "
                  "{}°; inertial {}°–{}°)",
     lambda: [min(run(s).first(f"psi{i}") for s in ("paper-relative-n4", "paper-inertial-n4")
                  for i in range(1, 5)),
              max(run(s).first(f"psi{i}") for s in ("paper-relative-n4", "paper-inertial-n4")
                  for i in range(1, 5)),
              *[paper().first(f"psi{i}") for i in range(1, 5)],
              min(run("paper-inertial-n4").first(f"psi{i}") for i in range(1, 5)),
              max(run("paper-inertial-n4").first(f"psi{i}") for i in range(1, 5))]),
    ("README.md", "the shipped one starts with ψ_1 ≈ {}° and |e_q1| ≈ {}, the load above",
     lambda: [run("paper-inverted-pendulum-n1").first("psi1"),
              run("paper-inverted-pendulum-n1").first("e_q1")]),
    ("README.md", "All errors then converge exponentially, to {} m and below by t = 10 s",
     # the largest final |e_y| of the three paper runs, to one significant digit
     lambda: [max(run(s).figure("final_e_y") for s in
                  ("paper-relative-n4", "paper-inertial-n4", "paper-inverted-pendulum-n1"))]),
    # --- README.md: real vehicles
    ("README.md", "in `paper-relative-n4` the thrusts go down to {} N, links 1 and 2 push "
                  "(tension down to {} N), vehicle 3 spins at up to {} rad/s and commands "
                  "|M| up to {} N m.",
     lambda: [min(paper().figure(f"min_f{i}") for i in range(1, 5)),
              min(paper().figure(f"min_tension{i}") for i in range(1, 5)),
              paper().figure("peak_W3"), paper().figure("peak_M_command3")]),
    ("README.md", "the paper's run on rotors of 6 N each with 0.03 s lag: the load is not held "
                  "(\\|e_y\\| = {} m at 10 s, saturated throughout;",
     lambda: [run("paper-relative-n4-rotors").figure("final_e_y")]),
    ("README.md", "attitude gains sized for the rotors: saturated for {} s, then converges "
                  "(\\|e_y\\| = {} m at 10 s)",
     lambda: [max(run("rotors-relative-n4").figure(f"saturation_time{i}") for i in range(1, 5)),
              run("rotors-relative-n4").figure("final_e_y")]),
    ("README.md", "flown with the recommended settings (softer link gains k_q = 7, k_omega = 3 "
                  "and integral terms; its header says why): held for all seeds 1–10, within {} m "
                  "of y_d",
     # the bound, rounded up: the largest |e_y| of the ten runs
     lambda: [max(seeds("realistic-relative-n4", lambda r: r.figure("peak_e_y")))],
     "ceil"),
    ("README.md", "and {}–{} m off at 10 s; the paper's law with the same gains (`--set "
                  "controller.integral=null`) ends more than 5 m off in {} of them",
     lambda: [min(seeds("realistic-relative-n4", lambda r: r.figure("final_e_y"))),
              max(seeds("realistic-relative-n4", lambda r: r.figure("final_e_y"))),
              sum(plain_seeds("realistic-relative-n4", lambda r: r.figure("final_e_y") > 5.0))]),
    ("README.md", "the same in light turbulence: within {} m of y_d for all seeds 1–10",
     # the bound, rounded up: the largest |e_y| of the ten runs
     lambda: [max(seeds("realistic-relative-n4-light", lambda r: r.figure("peak_e_y")))],
     "ceil"),
    # --- README.md: cables
    ("README.md", "links 1 and 2 push for {} s and {} s (tension down to {} N) | {} slack events "
                  "(each snapped taut again) in the first {} s, all in the transient (slack {}, {}, {} and {} s for cables "
                  "1–4); tensions never below 0 |",
     lambda: [paper().figure("compression_time1"), paper().figure("compression_time2"),
              min(paper().figure(f"min_tension{i}") for i in range(1, 5)),
              len(run("paper-relative-n4-cables").events("slack")),
              last_event(run("paper-relative-n4-cables")),
              *[run("paper-relative-n4-cables").slack_time(i) for i in range(1, 5)]]),
    ("README.md", "| vehicle 3's peak \\|M\\| and \\|Ω\\| | {} N m, {} rad/s | {} N m, {} rad/s |",
     lambda: [paper().figure("peak_M3"), paper().figure("peak_W3"),
              run("paper-relative-n4-cables").figure("peak_M3"),
              run("paper-relative-n4-cables").figure("peak_W3")]),
    ("README.md", "| final \\|e_y\\| at 10 s | {} m | {} m: the formation converges",
     lambda: [paper().figure("final_e_y"), run("paper-relative-n4-cables").figure("final_e_y")]),
    ("README.md", "it falls back, snaps them taut at {} s and is held (\\|e_y\\| = {} m at 6 s)",
     lambda: [first_taut(run("tossed-load-n3-cables")),
              run("tossed-load-n3-cables").figure("final_e_y")]),
    ("README.md", "e = 0 and 0.2 are held (settled within 1 cm at {} s and {} s)",
     lambda: [float(cases(CR, RESTITUTION, 0.0)[0]["settling_time"]),
              float(cases(CR, RESTITUTION, 0.2)[0]["settling_time"])]),
    ("README.md", "e = 0.6 and 0.8 the law is driven to thrusts of {} N and {} N (|Ω| up to {} "
                  "and {} rad/s) and flings the slack vehicles about until the run stops: at e = "
                  "0.6 at {} s, on cables that chatter between slack and taut (a Zeno sequence), "
                  "at e = 0.8 at {} s, where the law overflows.",
     lambda: [*[float(cases(CR, RESTITUTION, e)[0][m])
                for m in ("max_thrust", "peak_Omega") for e in (0.6, 0.8)],
              *[tossed(e).summary["t_final"] for e in (0.6, 0.8)]]),
    # --- README.md: trajectories
    ("README.md", "| `transfer-n4` | four vehicles carry the load 5 m in 5 s, hold 3 s, and back "
                  "| {} m; {} m at 20 s |",
     lambda: [run("transfer-n4").figure("final_e_y"),
              run("transfer-n4", "controller.model=simplified").figure("final_e_y")]),
    ("README.md", "| `figure-eight-n3` | three vehicles fly a 3 m figure-eight, 7.9 s a lap | {} "
                  "m; {} m at 20 s |",
     lambda: [run("figure-eight-n3").figure("final_e_y"),
              run("figure-eight-n3", "controller.model=simplified").figure("final_e_y")]),
    ("README.md", "while the links close from 45° to 20° (1 s to 5 s) | {} m; {} m at 12 s |",
     lambda: [run("formation-change-n4").figure("final_e_y"),
              run("formation-change-n4", "controller.model=simplified").figure("final_e_y")]),
    ("README.md", "so vehicles 1 and 3 push on their links for {} s (down to {} N) while the "
                  "attitudes settle; the largest |e_y| is {} m at {} s.",
     lambda: [max(run("transfer-n4").figure(f"compression_time{i}") for i in (1, 3)),
              min(run("transfer-n4").figure(f"min_tension{i}") for i in (1, 3)),
              *peak_row(run("transfer-n4"), "e_y")]),
    # --- README.md: sweeps
    ("README.md", "ε ≤ 0.3 converges from every start (\\|e_y\\| ≤ {} m at 10 s, within 1 cm "
                  "after at most {} s); ε = 0.4 runs but has not converged at 10 s (median {} "
                  "m); ε = 0.5 fails in {} of 21, ε = 0.7 in {} of 21 and ε = 0.9 in all {} (the law "
                  "overflows",
     lambda: [max(metric([c for c in sweep(EA) if float(c[EPS]) <= 0.3], "final_e_y")),
              max(metric([c for c in sweep(EA) if float(c[EPS]) <= 0.3], "settling_time")),
              statistics.median(metric(cases(EA, EPS, 0.4), "final_e_y")),
              failed(cases(EA, EPS, 0.5)),
              failed(cases(EA, EPS, 0.7)),
              failed(cases(EA, EPS, 0.9))]),
    ("README.md", "with the integral terms (the recommended settings) {} of {} settle within "
                  "0.25 m, the median final "
                  "\\|e_y\\| is {} m and none ends more than 5 m off (the largest \\|e_y\\| is "
                  "{} m); the paper's law settles {} of {}, its median final \\|e_y\\| is {} m and "
                  "{} end more than 5 m off; its median error grows with the wind ({} m below 1 "
                  "m/s, {} m at 4–5 m/s) where the integral terms' stays {}–{} m",
     lambda: [settled(mc_law(True)), len(mc_law(True)), median_final(mc_law(True)),
              max(metric(mc_law(True), "peak_e_y")),
              settled(mc_law(False)), len(mc_law(False)), median_final(mc_law(False)),
              sum(float(c["final_e_y"]) > 5.0 for c in mc_law(False)),
              median_final([c for c in mc_law(False) if float(c[WIND]) < 1.0]),
              median_final([c for c in mc_law(False) if float(c[WIND]) >= 4.0]),
              min(median_final([c for c in mc_law(True) if float(c[WIND]) < 1.0]),
                  median_final([c for c in mc_law(True) if float(c[WIND]) >= 4.0])),
              max(median_final([c for c in mc_law(True) if float(c[WIND]) < 1.0]),
                  median_final([c for c in mc_law(True) if float(c[WIND]) >= 4.0]))]),
    ("README.md", "| paper's law | {} of {} | {} m | {} | {} of {} | {} | {} m |",
     lambda: option_row(False, False)),
    ("README.md", "| + integral terms | {} of {} | {} m | {} | {} of {} | {} | {} m |",
     lambda: option_row(True, False)),
    ("README.md", "| + observer | {} of {} | {} m | {} | {} of {} | {} | {} m |",
     lambda: option_row(False, True)),
    ("README.md", "| + both | {} of {} | {} m | {} | {} of {} | {} | {} m |",
     lambda: option_row(True, True)),
    # --- docs/model.md §19, the point load
    ("docs/model.md", "the load ends 10 s at |e_y| = {} m, where `paper-relative-n4` converges to {} m",
     lambda: [run("paper-relative-n4-qp").figure("final_e_y"), paper().figure("final_e_y")]),
    # --- docs/model.md §12
    ("docs/model.md", "`rotors-relative-n4` for at most {} % of its 10 s, below the bound",
     lambda: [10.0 * max(run("rotors-relative-n4").figure(f"saturation_time{i}")
                         for i in range(1, 5))]),
    ("docs/model.md", "The paper's relative run, for instance, warns that f_1 and f_2 go down to "
                      "{} and {} N, links 1 and 2 push for {} and {} s (to {} N), and vehicles 1 "
                      "and 3 spin at up to {} and {} rad/s; it has no rotors, so its |M_3| of up "
                      "to {} N m",
     lambda: [paper().figure("min_f1"), paper().figure("min_f2"),
              paper().figure("compression_time1"), paper().figure("compression_time2"),
              min(paper().figure(f"min_tension{i}") for i in range(1, 5)),
              paper().figure("peak_W1"), paper().figure("peak_W3"), paper().figure("peak_M3")]),
    ("docs/model.md", "warns on every vehicle that a rotor is at its limit for {} s of 10 s and "
                      "that it commands up to {}–{} N m.",
     lambda: [min(run("paper-relative-n4-rotors").figure(f"saturation_time{i}")
                  for i in range(1, 5)),
              min(run("paper-relative-n4-rotors").figure(f"peak_M_command{i}")
                  for i in range(1, 5)),
              max(run("paper-relative-n4-rotors").figure(f"peak_M_command{i}")
                  for i in range(1, 5))]),
    # --- docs/references.md: the 5 m hover step (tests/test_controller.cpp runs it too)
    ("docs/references.md", "a 5 m hover step of one vehicle tips it over, and (28) becomes "
                           "singular at t = {} s.",
     lambda: [run("hover-equilibrium-n1", *HOVER_STEP).summary["t_final"]]),
    ("docs/references.md", "The same 5 m step converges with b = 0.5 (|e_y| = {} m at 20 s).",
     lambda: [run("hover-equilibrium-n1", *HOVER_STEP, "controller.error_bound=0.5")
              .figure("final_e_y")]),
    ("README.md", "A 5 m hover step of one vehicle stops on (28) at {} s; with `error_bound: 0.5` "
                  "it converges (|e_y| = {} m at 20 s).",
     lambda: [run("hover-equilibrium-n1", *HOVER_STEP).summary["t_final"],
              run("hover-equilibrium-n1", *HOVER_STEP, "controller.error_bound=0.5")
              .figure("final_e_y")]),
    # --- docs/model.md §19: the barrier allocation in the loop
    ("docs/model.md", "flies the turn: at tension.min = {} N no cable goes slack, at {} N and {} N the "
                      "run completes with the cables slack for {} s and {} s, at {} N and below",
     lambda: [*[float(c[TMIN]) for c in alloc_full() if c["status"] == "ok" and
                float(c["slack_time"]) == 0.0],
              *[float(c[TMIN]) for c in alloc_full() if c["status"] == "ok" and
                float(c["slack_time"]) > 0.0],
              *[float(c["slack_time"]) for c in alloc_full() if c["status"] == "ok" and
                float(c["slack_time"]) > 0.0],
              max(float(c[TMIN]) for c in alloc_full()[:4])]),
    ("docs/model.md", "the law stops by t = {} s, and at {} N, within {} N of the hover share, by "
                      "t = {} s",
     lambda: [max(float(c["outcome_t"]) for c in alloc_full()[:4]),
              float(alloc_full()[-1][TMIN]), hover_share(TURN_QP) - float(alloc_full()[-1][TMIN]),
              float(alloc_full()[-1]["outcome_t"])]),
    ("docs/model.md", "With the simplified model every bound from {} N to {} N flies it with no slack event",
     lambda: [float(alloc_simplified()[0][TMIN]), float(alloc_simplified()[-2][TMIN])]),
    ("docs/model.md", "the peak |e_y| falls from {} m at {} N to {} m at {} N while the least tension "
                      "rises from {} N to {} N; at {} N no link forces within the bounds give the "
                      "wrench at t = {} s",
     lambda: [float(alloc_simplified()[0]["peak_e_y"]), float(alloc_simplified()[0][TMIN]),
              float(alloc_simplified()[-2]["peak_e_y"]), float(alloc_simplified()[-2][TMIN]),
              float(alloc_simplified()[0]["min_tension"]),
              float(alloc_simplified()[-2]["min_tension"]),
              float(alloc_simplified()[-1][TMIN]), float(alloc_simplified()[-1]["outcome_t"])]),
    ("docs/model.md", "minimum-norm distribution the cables go slack {} times and the law overflows at "
                      "t = {} s; with the QP of the same bound and no barrier, {} slack events and an "
                      "overflow at t = {} s",
     lambda: [slack_events(run(TURN)), run(TURN).summary["t_final"],
              slack_events(run(TURN_QP, "controller.allocation.barrier=0")),
              run(TURN_QP, "controller.allocation.barrier=0").summary["t_final"]]),
    ("docs/model.md", "flown to the end with no slack event and the cables' least tension {} N, below "
                      "T_min = {} N",
     lambda: [run(TURN_QP).figure("min_tension"),
              run(TURN_QP).summary["scenario"]["controller"]["allocation"]["tension"]["min"]]),
    # --- the realistic scenario's own header
    ("scenarios/realistic-relative-n4.yaml",
     "With these, {} of the {} starts settle (median final |e_y| {} m), none lost;",
     lambda: [settled(mc_law(True)), len(mc_law(True)), median_final(mc_law(True))]),
    ("scenarios/realistic-relative-n4.yaml",
     "the paper's law (controller.integral: null) settles {} (median {} m), loses {}.",
     lambda: [settled(mc_law(False)), median_final(mc_law(False)), far(mc_law(False))]),
    ("scenarios/realistic-relative-n4.yaml",
     "settle in {}, end more than 5 m off in {} (the paper's law: {} and {}),",
     lambda: [settled(moderate_mc()[0]), far(moderate_mc()[0]), settled(moderate_mc()[1]),
              far(moderate_mc()[1])]),
    ("docs/model.md", "(the dip is at {} s; after 2 s the least tension is {} N)",
     lambda: [least_tension(run(TURN_QP))[1], least_tension(run(TURN_QP), 2.0)[0]]),
    ("docs/model.md", "vehicle {} passes through zero thrust (its least f_i is {} N, which no "
                      "rotor gives), while its commanded moment peaks at {} N m and its body "
                      "rate at {} rad/s",
     lambda: lowest_thrust(run(TURN_QP))),
    ("docs/model.md", "the cables' tension equals |μ_i| at every logged row of the turn to {} N",
     lambda: [max(abs(T - m)
                  for T, m, _ in along_links(run(TURN_QP, "controller.model=simplified")))]),
    ("docs/model.md", "and its least, {} N at t = {} s, is all the desired force's own",
     lambda: list(min(along_links(run(TURN_QP, "controller.model=simplified")))[0::2])),
    ("docs/model.md", "With the full model the least, {} N, is where |μ_i| is {} N",
     lambda: list(min(along_links(run(TURN_QP)))[:2])),
    ("docs/model.md", "with `barrier: 0.03` the cables go slack {} times where the QP's least "
                      "tension is {} N",
     lambda: [slack_events(run(TILT_QP, "controller.allocation.barrier=0.03")),
              run(TILT_QP).figure("min_tension")]),
    ("docs/model.md", "the same barrier keeps every cable taut (least tension {} N) where the QP's run "
                      "overflows at t = {} s",
     lambda: [run(TILT_QP, "controller.allocation.barrier=0.03", "controller.model=simplified")
              .figure("min_tension"),
              run(TILT_QP, "controller.model=simplified").summary["t_final"]]),
]

HOVER_STEP = ("controller={type: relative}", "reference={type: hover, point: [5, 0, -2]}",
              "duration=20")


def like(quoted, value, rounding="nearest"):
    """`value` printed as `quoted` is: the same decimals or significant digits, thousands
    commas and minus sign (− or -). With rounding "ceil" a bound is printed rounded up."""
    q = quoted.lstrip("−-")
    minus = "−" if quoted.startswith("−") or not quoted.startswith("-") else "-"
    a = abs(value)
    if "e" in q:
        mantissa = q.split("e")[0]
        d = len(mantissa.split(".")[1]) if "." in mantissa else 0
        m, e = f"{a:.{d}e}".split("e")
        text = f"{m}e{int(e)}"
    else:
        d = len(q.split(".")[1]) if "." in q else 0
        if rounding == "ceil":
            step = 10.0 ** -d
            a = -(-a // step) * step if value >= 0 else a
        text = f"{a:,.{d}f}" if "," in q else f"{a:.{d}f}"
    if value < 0 and float(text.replace(",", "")) != 0.0:
        text = minus + text
    return text


def pattern(sentence):
    """A regex for the sentence: {} a number (captured), any run of spaces any white space
    (the docs wrap lines), everything else literal."""
    parts = sentence.split("{}")
    body = rf"({NUMBER})".join(r"\s+".join(re.escape(w) for w in p.split(" ")) for p in parts)
    return re.compile(body)


def check(update=False):
    """The claims that differ, as messages; with update, the docs rewritten to the runs."""
    problems = []
    texts = {}
    for claim in CLAIMS:
        file, sentence, values = claim[:3]
        rounding = claim[3] if len(claim) > 3 else "nearest"
        path = REPO / file
        text = texts.setdefault(file, path.read_text(encoding="utf-8"))
        found = list(pattern(sentence).finditer(text))
        if len(found) != 1:
            problems.append(f"{file}: the sentence {sentence!r} is there {len(found)} times "
                            "(once expected): the docs changed; update its claim in "
                            "tests/python/test_doc_numbers.py")
            continue
        m = found[0]
        measured = values()
        assert len(measured) == len(m.groups()), sentence
        new = text[:m.start()]
        at = m.start()
        for k, value in enumerate(measured):
            quoted = m.group(k + 1)
            fresh = like(quoted, value, rounding)
            if fresh != quoted:
                problems.append(f"{file}: {quoted!r} in {sentence!r} (number {k + 1}): "
                                f"the run gives {fresh} ({value!r})")
            new += text[at:m.start(k + 1)] + fresh
            at = m.end(k + 1)
        texts[file] = new + text[at:]
    if update:
        for file, text in texts.items():
            path = REPO / file
            if path.read_text(encoding="utf-8") != text:
                path.write_text(text, encoding="utf-8")
                print(f"updated numbers in {file}")
    return problems


def test_like_prints_as_the_docs_do():
    assert like("87", 43.94) == "44"
    assert like("2.26", 2.2920000001) == "2.29"
    assert like("6.1e-14", 4.5123e-14) == "4.5e-14"
    assert like("1.4e7", 45739.2) == "4.6e4"
    assert like("8,237", 8236.766) == "8,237"
    assert like("−0.14", -0.1411) == "−0.14"
    assert like("1.25", 1.2399, "ceil") == "1.24"  # a bound: never printed below the value
    assert like("1.25", 1.2401, "ceil") == "1.25"


def test_pattern_spans_wrapped_lines():
    m = pattern("reaches {} m at t = {} s").search("it reaches 87 m at\nt = 2.26 s")
    assert m and m.groups() == ("87", "2.26")


def test_every_quoted_number_is_what_the_run_gives():
    problems = check()
    assert not problems, "\n".join(problems)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--update":
        if len(sys.argv) > 2:
            BIN = sys.argv[2]
        left = check(update=True)
        for p in left:
            if "times (once expected)" in p:
                print(p, file=sys.stderr)
        sys.exit(1 if any("times (once expected)" in p for p in left) else 0)
    problems = check()
    print("\n".join(problems) or "every quoted number is what the run gives")
    sys.exit(1 if problems else 0)
