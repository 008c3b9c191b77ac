"""Runs from Python: multilift.run and its Result, whose arrays are built from the run's
log schema (the channels the C++ Simulator logged), not from column names; the view of
the log is logview.LogView, shared with the run folders of multilift.runio."""

from __future__ import annotations

import dataclasses
import json
import os

import numpy as np

from . import _multilift as _core
from . import runio
from .logview import LogView, schema_from_core
from .scenario import as_scenario
from .simulator import _threads

@dataclasses.dataclass(frozen=True)
class Outcome:
    """How a flight ended, as summary.json "outcome".

    result: "completed", "lost" (a scenario termination criterion was violated),
    "crashed" (the load or a vehicle reached environment.ground) or "failed" (the
    simulation itself failed: singular, non-finite, timed out); reason: why ("" when
    completed); t: when [s], the first violation's time (the end of the run when
    completed or failed; None only for a summary written before outcomes existed).
    """

    result: str
    reason: str = ""
    t: float | None = None

    @property
    def completed(self):
        return self.result == "completed"

    def as_dict(self):
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d):
        t = d.get("t")
        return cls(str(d.get("result") or "failed"), str(d.get("reason") or ""),
                   None if t is None else float(t))


class Result(LogView):
    # The channels' arrays are copies owned by the result, also of one column.
    _owned = True

    """A finished (or failed) run: every logged row, as numpy arrays.

    Raw columns by their CSV names: r["tension2"], r["y_x"] (views into r.data, shape
    (N,)). One array per channel of the run's log, by its name (float64, C-contiguous
    copies owned by the result; N logged rows, n vehicles), e.g.

        t (N,)  y y_dot y_d (N, 3)  q omega Omega x (N, n, 3)  R (N, n, 3, 3)
        f tension (N, n)  M (N, n, 3)  energy kinetic_internal power (N,)

    and for the geometric controllers (None for open loop):

        e_y e_ydot (N,)  F_d (N, 3)  q_d mu (N, n, 3)  e_q e_omega e_R e_Omega psi (N, n)

    (error norms as in the CSV; psi in degrees). r.channels lists them with unit and
    meaning; r.channel(name, i) is the array of vehicle i (from 1) of a channel per
    vehicle. Outcome: ok (the flight completed), error ("" when ok), outcome (an
    Outcome: completed, lost, crashed or failed, with reason and t), steps, t_final,
    wall_seconds, summary (summary.json as a dict), final_state.
    """

    def __init__(self, raw, scenario, run_dir=None):
        self.columns = list(raw["columns"])
        self.data = raw["data"]
        self.data.flags.writeable = False
        self.n = int(raw["n"])
        self.channels = {c["name"]: c for c in raw["channels"]}
        self.schema = schema_from_core(raw["channels"], self.columns)
        self.ok = bool(raw["ok"])
        self.error = raw["error"]
        self.steps = int(raw["steps"])
        self.t_final = float(raw["t_final"])
        self.wall_seconds = float(raw["wall_seconds"])
        self.final_state = raw["final_state"]
        self.summary_json = raw["summary_json"]
        self.summary = json.loads(self.summary_json)
        # A compiled module older than outcomes: the summary's reading of ok / status.
        flight = raw.get("outcome") if hasattr(raw, "get") else None
        self.outcome = Outcome.from_dict(flight if isinstance(flight, dict)
                                         else runio.summary_outcome(self.summary))
        self.figures = dict(raw["figures"])
        self.scenario = scenario
        self.run_dir = run_dir
        self._index = {c: k for k, c in enumerate(self.columns)}

    @property
    def status(self):
        """"ok", or the error message (as summary.json's "status")."""
        return "ok" if self.ok else self.error

    @property
    def name(self):
        return self.summary["scenario"]["name"]

    def __len__(self):
        return self.data.shape[0]

    def __getitem__(self, name):
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(f"no column '{name}' (columns: {', '.join(self.columns)})") from None

    def __contains__(self, name):
        return name in self._index

    def keys(self):
        return list(self.columns)

    def _column(self, name):
        k = self._index.get(name)
        return None if k is None else self.data[:, k]

    def _accessor(self, name, per_vehicle):
        # Every vehicle at once: r.q is (N, n, 3).
        return self.channel(name)

    def to_pandas(self):
        """The rows as a pandas DataFrame with the CSV's column names (needs
        python3-pandas; ImportError otherwise)."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError("Result.to_pandas needs pandas (apt-get install python3-pandas); "
                              "the arrays are in result.data and result[column]") from exc
        return pd.DataFrame(np.array(self.data), columns=self.columns)

    def save(self, run_dir):
        """Write run_dir/trajectory.csv (same columns and values: numbers in shortest
        round-trip form) and run_dir/summary.json, a run folder like `multilift run`
        writes, readable by multilift.runio and the CLI's `plot`. Returns run_dir."""
        os.makedirs(run_dir, exist_ok=True)
        with open(os.path.join(run_dir, runio.TRAJECTORY), "w", encoding="utf-8") as fh:
            fh.write(",".join(self.columns) + "\n")
            for row in self.data.tolist():
                fh.write(",".join(map(repr, row)) + "\n")
        with open(os.path.join(run_dir, runio.SUMMARY), "w", encoding="utf-8") as fh:
            fh.write(self.summary_json)
        return run_dir

    def __repr__(self):
        return (f"<multilift.Result {self.name!r}: {len(self)} rows, n={self.n}, "
                f"{self.steps} steps, {self.status}>")


def run(scenario, out_dir=None, reference=None):
    """Run a scenario (a Scenario, a path or a dict) exactly as `multilift run` does and
    return a Result. With `out_dir`, also write out_dir/trajectory.csv and summary.json
    with the CLI's own writers (like `multilift run -o out_dir --no-report`); what an
    earlier run left there (summary.json, replay.html, figures/) is removed first, as
    the CLI does, so that no page or figure of another run stays beside the new files.

    The GIL is released while the simulation runs, so threads can run scenarios in
    parallel. Bad input raises ScenarioError/ValueError; a run that fails (a control
    singularity, a non-finite state) does not raise: the result holds the rows logged
    so far, result.ok is False and result.error says what happened and when.

    reference: a multilift.Reference (written in Python) that replaces the scenario's
    (docs/references.md); its calls take the GIL, so such a run holds it often.

    Ctrl-C stops the run within a few milliseconds and raises KeyboardInterrupt (or
    whatever your SIGINT handler raised) with the rows so far as exc.result (and, with
    out_dir, the files written as for a failed run).
    """
    s = as_scenario(scenario)
    compiled = s._compile()
    out = None if out_dir is None else os.fspath(out_dir)
    raw = _core.run(compiled, out, reference)
    interrupt = raw.pop("interrupt", None)
    result = Result(raw, s.copy(), out)
    if interrupt is not None:
        interrupt.result = result
        raise interrupt
    return result


def run_many(scenarios, jobs=None, out_dirs=None):
    """Run a list of scenarios in parallel in C++ and return their Results, in order.

    Each run is exactly multilift.run's (bit for bit, whatever the number of threads);
    `jobs` threads (default: every core) share the list, and none holds the GIL.
    out_dirs: None, or one folder (or None) per scenario, written as run(s, out_dir)
    writes it. (A Python reference is not taken here: each of its calls would take the
    GIL.) Every scenario is compiled and every simulator made before anything runs, so
    bad input raises before any run starts. Ctrl-C ends every run after its current
    step and raises KeyboardInterrupt with the partial results as exc.results.
    """
    if isinstance(scenarios, (str, bytes, os.PathLike, dict)):
        raise TypeError("run_many: expected a list of scenarios; for one, use multilift.run")
    items = [as_scenario(s) for s in scenarios]
    jobs = 0 if jobs is None else _threads(jobs, "run_many: jobs")
    if out_dirs is None:
        dirs = []
    else:
        dirs = [None if d is None else os.fspath(d) for d in out_dirs]
        if len(dirs) != len(items):
            raise ValueError(f"run_many: {len(dirs)} out_dirs for {len(items)} scenarios")
    if not items:
        return []
    raws = _core.run_many([s._compile() for s in items], dirs, jobs)
    interrupt = None
    results = []
    for k, (raw, s) in enumerate(zip(raws, items)):
        interrupt = raw.pop("interrupt", None)
        results.append(Result(raw, s.copy(), dirs[k] if dirs else None))
    if interrupt is not None:
        interrupt.results = results
        raise interrupt
    return results
