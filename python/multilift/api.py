"""The simulator from Python: scenarios, runs, a stepping simulator, a gym-shaped
environment, the equations of motion and the control law by themselves, and plots.

Every number is computed by the C++ core (the compiled module multilift._multilift);
this module only moves data between it and numpy. The full reference is docs/python.md.

    import multilift
    s = multilift.load_scenario("scenarios/paper-relative-n4.yaml")
    s.controller.gains.k_q = 10          # edits are validated like the CLI's --set
    r = multilift.run(s)                 # arrays: r.t (N,), r.y (N, 3), r.q (N, n, 3), ...
    multilift.plot(r, "figures")         # the CLI's figures
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import tempfile

import numpy as np

from . import _multilift as _core
from . import runio

version = _core.version
ScenarioError = _core.ScenarioError
"""A rejected scenario (a ValueError): str(e) is "FILE:LINE: KEY: MESSAGE", exactly as the
CLI prints it; e.file, e.line (0 when unknown), e.key and e.message give the parts."""
SimulationError = _core.SimulationError
"""A step of a Simulator that could not be taken (a RuntimeError): a singularity of the
control law or a state that stopped being finite; the message names the time."""

__all__ = ["load_scenario", "parse_scenario", "Scenario", "ScenarioError", "SimulationError",
           "run", "Result", "Simulator", "Env", "Model", "dynamics", "initial_state",
           "controller", "Controller", "plot", "version"]

DICT_SOURCE = "<dict>"


# ---- scenarios ----------------------------------------------------------------------------
def _plain(value):
    """numpy arrays and scalars -> lists and Python numbers; containers copied."""
    if isinstance(value, (_Node, _ListNode)):
        return copy.deepcopy(value._raw)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _json_default(value):
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a scenario value")


def _dumps(value):
    return json.dumps(_plain(value), default=_json_default)


def _wrap(value):
    if isinstance(value, dict):
        return _Node(value)
    if isinstance(value, list) and any(isinstance(v, dict) for v in value):
        return _ListNode(value)
    return value


class _Node:
    """A section of a scenario (a dict) with attribute and item access. Reading a
    section or a list of sections gives another view; reading a value gives the value
    itself (vectors are the dict's own lists, so s.payload.position[2] = -1 works)."""

    __slots__ = ("_raw",)

    def __init__(self, raw):
        object.__setattr__(self, "_raw", raw)

    def __getattr__(self, key):
        try:
            return _wrap(self._raw[key])
        except KeyError:
            raise AttributeError(f"no scenario key '{key}' here (keys: "
                                 f"{', '.join(self._raw)})") from None

    def __setattr__(self, key, value):
        self._raw[key] = _plain(value)

    def __delattr__(self, key):
        del self._raw[key]

    def __getitem__(self, key):
        return _wrap(self._raw[key])

    def __setitem__(self, key, value):
        self._raw[key] = _plain(value)

    def __delitem__(self, key):
        del self._raw[key]

    def __contains__(self, key):
        return key in self._raw

    def __iter__(self):
        return iter(self._raw)

    def __len__(self):
        return len(self._raw)

    def keys(self):
        return self._raw.keys()

    def items(self):
        return ((k, _wrap(v)) for k, v in self._raw.items())

    def get(self, key, default=None):
        return _wrap(self._raw.get(key, default))

    def to_dict(self):
        return copy.deepcopy(self._raw)

    def __eq__(self, other):
        return self._raw == (other._raw if isinstance(other, (_Node, _ListNode)) else other)

    def __dir__(self):
        return list(self._raw)

    def __repr__(self):
        return json.dumps(self._raw)


class _ListNode:
    """A list of sections (vehicles, formation entries): indexing gives section views."""

    __slots__ = ("_raw",)

    def __init__(self, raw):
        self._raw = raw

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [_wrap(v) for v in self._raw[k]]
        return _wrap(self._raw[k])

    def __setitem__(self, k, value):
        self._raw[k] = _plain(value)

    def __delitem__(self, k):
        del self._raw[k]

    def __len__(self):
        return len(self._raw)

    def __iter__(self):
        return (_wrap(v) for v in self._raw)

    def append(self, value):
        self._raw.append(_plain(value))

    def insert(self, k, value):
        self._raw.insert(k, _plain(value))

    def pop(self, k=-1):
        return self._raw.pop(k)

    def to_list(self):
        return copy.deepcopy(self._raw)

    def __eq__(self, other):
        return self._raw == (other._raw if isinstance(other, (_Node, _ListNode)) else other)

    def __repr__(self):
        return json.dumps(self._raw)


def _join(path, key):
    return f"{path}.{key}" if path else str(key)


def _diff(old, new, path):
    """Changes from `old` to `new` as (key.path, value) assignments, list entries
    numbered from 1 like --set; None when only a whole-document replacement will do."""
    if isinstance(old, dict) and isinstance(new, dict):
        if any(k not in new for k in old):  # a key removed: set the whole section
            return [(path, new)] if path else None
        out = []
        for k, v in new.items():
            if k in old:
                sub = _diff(old[k], v, _join(path, k))
                if sub is None:
                    return None
                out += sub
            else:
                out.append((_join(path, k), v))
        return out
    # Lists of sections (vehicles) entry by entry; vectors and matrices as a whole, since
    # the file may spell them otherwise ({theta, phi} for a direction).
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new) and path \
            and any(isinstance(v, dict) for v in old):
        out = []
        for i, (a, b) in enumerate(zip(old, new)):
            sub = _diff(a, b, _join(path, i + 1))
            if sub is None:
                return None
            out += sub
        return out
    if type(old) is type(new) and old == new:
        return []
    if isinstance(old, (int, float)) and isinstance(new, (int, float)) and \
            not isinstance(old, bool) and not isinstance(new, bool) and old == new:
        return []
    return [(path, new)] if path else None


def _sync(target, source):
    """Make `target` equal to `source` in place, keeping its sections' identity where
    the structure is unchanged (views the user holds stay attached)."""
    if isinstance(target, dict):
        for k in [k for k in target if k not in source]:
            del target[k]
        for k, v in source.items():
            t = target.get(k)
            if isinstance(t, dict) and isinstance(v, dict) or \
                    isinstance(t, list) and isinstance(v, list) and len(t) == len(v):
                _sync(t, v)
            else:
                target[k] = copy.deepcopy(v)
    else:
        for i, v in enumerate(source):
            t = target[i]
            if isinstance(t, dict) and isinstance(v, dict) or \
                    isinstance(t, list) and isinstance(v, list) and len(t) == len(v):
                _sync(t, v)
            else:
                target[i] = copy.deepcopy(v)


class Scenario(_Node):
    """A scenario: the resolved scenario (every default filled in, the keys of the
    README) as a dict with attribute and item access, e.g.

        s.duration = 2.0
        s.controller.gains.k_q = 10
        s["vehicles"][1]["mass"] = 0.8
        s.set("vehicles.2.mass", 0.8)      # the CLI's --set, validated at once

    Edits are validated by the C++ loader when the scenario is next used (run,
    Simulator, Env, Model, controller, dynamics) or by validate(): each changed key is
    applied to the original file as a `--set key.path=value` override, so values and
    error messages are exactly the CLI's. A rejected edit raises ScenarioError (a
    ValueError naming the key) and stays in the dict until corrected. After a successful
    validation the dict shows the resolved values (e.g. a link direction normalised).
    """

    __slots__ = ("_text", "_source", "_overrides", "_base", "_snapshot", "_compiled")

    def __init__(self, text, source, overrides=()):
        compiled = _core.CompiledScenario.parse(text, source, list(overrides))
        base = json.loads(compiled.json())
        super().__init__(copy.deepcopy(base))
        for k, v in (("_text", text), ("_source", source), ("_overrides", list(overrides)),
                     ("_base", base), ("_snapshot", copy.deepcopy(base)),
                     ("_compiled", compiled)):
            object.__setattr__(self, k, v)

    # -- validation ---------------------------------------------------------------------
    def _compile(self):
        if self._raw == self._snapshot:
            return self._compiled
        changes = _diff(self._base, self._raw, "")
        if changes is None:  # restructured beyond key assignments: parse the dict itself
            text, source, overrides = _dumps(self._raw), self._source, []
        else:
            text, source = self._text, self._source
            overrides = self._overrides + [f"{p}={_dumps(v)}" for p, v in changes]
        compiled = _core.CompiledScenario.parse(text, source, overrides)
        base = json.loads(compiled.json())
        _sync(self._raw, base)
        for k, v in (("_text", text), ("_overrides", overrides), ("_base", base),
                     ("_snapshot", copy.deepcopy(base)), ("_compiled", compiled)):
            object.__setattr__(self, k, v)
        return compiled

    def validate(self):
        """Validate pending edits now (ScenarioError if rejected); returns self."""
        self._compile()
        return self

    def set(self, path, value):
        """Assign `value` at key.path with list entries numbered from 1, exactly as the
        CLI's `--set key.path=value` (value: a number, string, list or dict; a string is
        passed as YAML text). Validated at once; raises ScenarioError if rejected."""
        self._compile()
        text = value if isinstance(value, str) else _dumps(value)
        overrides = self._overrides + [f"{path}={text}"]
        compiled = _core.CompiledScenario.parse(self._text, self._source, overrides)
        base = json.loads(compiled.json())
        _sync(self._raw, base)
        for k, v in (("_overrides", overrides), ("_base", base),
                     ("_snapshot", copy.deepcopy(base)), ("_compiled", compiled)):
            object.__setattr__(self, k, v)
        return self

    # -- views --------------------------------------------------------------------------
    @property
    def n(self):
        """Number of vehicles."""
        return len(self._raw.get("vehicles", []))

    @property
    def source(self):
        """The file the scenario came from, or "<dict>"."""
        return self._source

    @property
    def overrides(self):
        """The --set overrides applied to the source so far (a copy)."""
        return list(self._overrides)

    def to_dict(self):
        """The resolved scenario as a plain dict (a deep copy)."""
        return copy.deepcopy(self._raw)

    def to_json(self):
        """The resolved scenario as JSON text, as `multilift validate` prints it; the
        text is a valid scenario file (JSON is YAML)."""
        return self._compile().json()

    def save(self, path):
        """Write the resolved scenario to `path` (JSON, loadable by the CLI)."""
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(self.to_json())
        return path

    def copy(self):
        """An independent copy (same source and overrides, same pending edits)."""
        other = object.__new__(Scenario)
        object.__setattr__(other, "_raw", copy.deepcopy(self._raw))
        for k in ("_text", "_source", "_compiled"):
            object.__setattr__(other, k, getattr(self, k))
        for k in ("_overrides", "_base", "_snapshot"):
            object.__setattr__(other, k, copy.deepcopy(getattr(self, k)))
        return other

    def __copy__(self):
        return self.copy()

    def __deepcopy__(self, memo):
        return self.copy()

    def __setattr__(self, key, value):
        if key in Scenario.__slots__:
            raise AttributeError(f"{key} is internal")
        self._raw[key] = _plain(value)

    def __repr__(self):
        return (f"<multilift.Scenario {self._raw.get('name')!r} from {self._source}: "
                f"n={self.n}, duration={self._raw.get('duration')}, "
                f"controller={self._raw.get('controller', {}).get('type')}>")


def parse_scenario(text, source="<string>", overrides=()):
    """A Scenario from YAML (or JSON) text; `source` names it in error messages."""
    return Scenario(text, source, overrides)


def load_scenario(path_or_dict, overrides=()):
    """A Scenario from a YAML file (path), a dict of scenario keys, or a Scenario (a
    copy). `overrides` are --set style "key.path=value" strings, applied in order.

    Raises ScenarioError (a ValueError) with the CLI's message, "FILE:LINE: KEY: MESSAGE";
    a dict is named "<dict>" in messages (and a dict without "name" is named "scenario").
    """
    if isinstance(path_or_dict, Scenario):
        s = path_or_dict.copy()
        for o in overrides:
            path, _, value = o.partition("=")
            s.set(path, value)
        return s
    if isinstance(path_or_dict, (_Node,)):
        path_or_dict = path_or_dict.to_dict()
    if isinstance(path_or_dict, dict):
        d = _plain(path_or_dict)
        if "name" not in d:
            d = {"name": "scenario", **d}
        return Scenario(json.dumps(d, indent=1, default=_json_default) + "\n", DICT_SOURCE,
                        overrides)
    path = os.fspath(path_or_dict)
    _core.load_file(path, list(overrides))  # the loader's own messages for unreadable files
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    return Scenario(text, path, overrides)


def _scenario(s):
    """Anything load_scenario accepts -> a Scenario (a Scenario itself is not copied)."""
    return s if isinstance(s, Scenario) else load_scenario(s)


# ---- runs -----------------------------------------------------------------------------------
def _struct(columns):
    """name -> column index."""
    return {c: k for k, c in enumerate(columns)}


class Result:
    """A finished (or failed) run: every logged row, as numpy arrays.

    Raw columns by their CSV names: r["tension2"], r["y_x"] (views into r.data, shape
    (N,)). Structured arrays (float64, C-contiguous copies owned by the result; N logged
    rows, n vehicles):

        t (N,)  y y_dot y_d (N, 3)  q omega Omega x (N, n, 3)  R (N, n, 3, 3)
        f tension (N, n)  M (N, n, 3)  energy kinetic_internal power (N,)

    and for the geometric controllers (None for open loop):

        e_y e_ydot (N,)  F_d (N, 3)  q_d mu (N, n, 3)  e_q e_omega e_R e_Omega psi (N, n)

    (error norms as in the CSV; psi in degrees). Outcome: ok, error ("" when ok), steps,
    t_final, wall_seconds, summary (summary.json as a dict), final_state.
    """

    def __init__(self, raw, scenario, run_dir=None):
        self.columns = list(raw["columns"])
        self.data = raw["data"]
        self.data.flags.writeable = False
        self.ok = bool(raw["ok"])
        self.error = raw["error"]
        self.steps = int(raw["steps"])
        self.t_final = float(raw["t_final"])
        self.wall_seconds = float(raw["wall_seconds"])
        self.final_state = raw["final_state"]
        self.summary_json = raw["summary_json"]
        self.summary = json.loads(self.summary_json)
        self.figures = dict(raw["figures"])
        self.scenario = scenario
        self.run_dir = run_dir
        self._index = _struct(self.columns)
        self.n = runio.vehicle_count(self.columns)
        self._cache = {}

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

    def _take(self, names, shape):
        if any(c not in self._index for c in names):
            return None
        idx = [self._index[c] for c in names]
        return np.ascontiguousarray(self.data[:, idx].reshape((len(self),) + shape))

    def _per_vehicle(self, pattern, suffixes):
        names = [pattern.format(i=i) + s for i in range(1, self.n + 1) for s in suffixes]
        inner = (self.n,) if len(suffixes) == 1 else (self.n, len(suffixes))
        if suffixes == _RC:
            inner = (self.n, 3, 3)
        return self._take(names, inner)

    def _get(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    t = property(lambda self: self._get("t", lambda: np.ascontiguousarray(self["t"])))
    y = property(lambda self: self._get("y", lambda: self._take(_vec("y"), (3,))))
    y_dot = property(lambda self: self._get("y_dot", lambda: self._take(_vec("v"), (3,))))
    y_d = property(lambda self: self._get("y_d", lambda: self._take(_vec("yd"), (3,))))
    q = property(lambda self: self._get("q", lambda: self._per_vehicle("q{i}", _XYZ)))
    omega = property(lambda self: self._get("omega", lambda: self._per_vehicle("w{i}", _XYZ)))
    R = property(lambda self: self._get("R", lambda: self._per_vehicle("R{i}", _RC)))
    Omega = property(lambda self: self._get("Omega", lambda: self._per_vehicle("W{i}", _XYZ)))
    f = property(lambda self: self._get("f", lambda: self._per_vehicle("f{i}", ("",))))
    M = property(lambda self: self._get("M", lambda: self._per_vehicle("M{i}", _XYZ)))
    tension = property(lambda self: self._get(
        "tension", lambda: self._per_vehicle("tension{i}", ("",))))
    x = property(lambda self: self._get("x", lambda: self._per_vehicle("x{i}", _XYZ)))
    energy = property(lambda self: self._get("energy", lambda: self._take(["energy"], ())))
    kinetic_internal = property(lambda self: self._get(
        "kinetic_internal", lambda: self._take(["kinetic_internal"], ())))
    power = property(lambda self: self._get("power", lambda: self._take(["power"], ())))
    e_y = property(lambda self: self._get("e_y", lambda: self._take(["e_y"], ())))
    e_ydot = property(lambda self: self._get("e_ydot", lambda: self._take(["e_ydot"], ())))
    F_d = property(lambda self: self._get("F_d", lambda: self._take(_vec("Fd"), (3,))))
    q_d = property(lambda self: self._get("q_d", lambda: self._per_vehicle("qd{i}", _XYZ)))
    mu = property(lambda self: self._get("mu", lambda: self._per_vehicle("mu{i}", _XYZ)))
    e_q = property(lambda self: self._get("e_q", lambda: self._per_vehicle("e_q{i}", ("",))))
    e_omega = property(lambda self: self._get(
        "e_omega", lambda: self._per_vehicle("e_w{i}", ("",))))
    e_R = property(lambda self: self._get("e_R", lambda: self._per_vehicle("e_R{i}", ("",))))
    e_Omega = property(lambda self: self._get(
        "e_Omega", lambda: self._per_vehicle("e_W{i}", ("",))))
    psi = property(lambda self: self._get("psi", lambda: self._per_vehicle("psi{i}", ("",))))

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


_XYZ = ("_x", "_y", "_z")
_RC = tuple(f"_{r}{c}" for r in (1, 2, 3) for c in (1, 2, 3))


def _vec(prefix):
    return [prefix + s for s in _XYZ]


def run(scenario, out_dir=None):
    """Run a scenario (a Scenario, a path or a dict) exactly as `multilift run` does and
    return a Result. With `out_dir`, also write out_dir/trajectory.csv and summary.json
    with the CLI's own writers (like `multilift run -o out_dir --no-report`).

    The GIL is released while the simulation runs, so threads can run scenarios in
    parallel. Bad input raises ScenarioError/ValueError; a run that fails (a control
    singularity, a non-finite state) does not raise: the result holds the rows logged
    so far, result.ok is False and result.error says what happened and when.
    """
    s = _scenario(scenario)
    compiled = s._compile()
    out = None if out_dir is None else os.fspath(out_dir)
    return Result(_core.run(compiled, out), s.copy(), out)


# ---- model, dynamics, controller --------------------------------------------------------------
class Model:
    """Physical parameters of a scenario: n, m_y, g, total_mass, m (n,), l (n,),
    J (n, 3, 3); dynamics(state, inputs) as the function `dynamics`."""

    def __init__(self, scenario):
        self._scenario = _scenario(scenario)
        self._model = _core.Model(self._scenario._compile())

    def __getattr__(self, key):
        if key in ("n", "m_y", "g", "total_mass", "m", "l", "J"):
            return getattr(self._model, key)
        raise AttributeError(key)

    def dynamics(self, state, inputs=None):
        return dynamics(self, state, inputs)

    def __repr__(self):
        return f"<multilift.Model n={self.n}, m_y={self.m_y}, g={self.g}>"


def initial_state(scenario):
    """The scenario's initial state as a dict of numpy arrays (see Simulator.state)."""
    return _core.initial_state(_scenario(scenario)._compile())


def dynamics(model, state, inputs=None):
    """The equations of motion (5)-(7) at one instant.

    model: a Model, or anything load_scenario accepts. state: dict with any of
    y, y_dot (3,), q, omega, Omega (n, 3), R (n, 3, 3); missing entries take the
    scenario's initial values. inputs: dict with any of f (n,), M (n, 3) (body frame),
    u (n, 3) (thrust force vectors: the simplified model; f is then ignored),
    F_ext_load (3,), F_ext (n, 3); missing entries are zero. Returns a dict of new
    arrays: y_ddot (3,), omega_dot (n, 3), Omega_dot (n, 3), tension (n,), x (n, 3)
    vehicle positions, and floats kinetic, potential, energy, power.
    """
    m = model if isinstance(model, Model) else Model(model)
    full = initial_state(m._scenario)
    full.update(state or {})
    return m._model.dynamics(full, dict(inputs or {}))


class Controller:
    """The scenario's control law alone (no loop, no zero-order hold).

    compute(state, t) -> (f (n,), M (n, 3)): the inputs the law gives at (t, state); for
    an open-loop scenario, its constant inputs. details(state, t) -> dict of every
    quantity of the law (y_d, e_y, e_ydot, F_d (3,); q_d, omega_d, omega_d_dot, e_q,
    e_omega, mu, u, Omega_c, Omega_c_dot, e_R, e_Omega, M (n, 3); R_c (n, 3, 3); f, psi
    (n,) with psi in degrees). `state` entries missing from the dict take the scenario's
    initial values. A singularity of the law raises SimulationError.
    """

    def __init__(self, scenario):
        self.scenario = _scenario(scenario)
        self._c = _core.Controller(self.scenario._compile())
        self.type = self._c.type
        self.n = self._c.n

    def compute(self, state, t=0.0):
        return self._c.compute(dict(state), float(t))

    def details(self, state, t=0.0):
        return self._c.details(dict(state), float(t))

    def __repr__(self):
        return f"<multilift.Controller {self.type}, n={self.n}>"


def controller(scenario):
    """The Controller of a scenario (a Scenario, a path or a dict)."""
    return Controller(scenario)


# ---- stepping -------------------------------------------------------------------------------
def _rotation(v):
    """exp(hat(v)) for rotation vectors v (3,), by Rodrigues' formula."""
    a = float(np.linalg.norm(v))
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    if a < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + math.sin(a) / a * K + (1.0 - math.cos(a)) / (a * a) * (K @ K)


class Simulator:
    """Steps a scenario's run one integrator step at a time, for loops with your own
    logic. The steps, times and inputs are those of multilift.run: stepping
    scenario_steps times from reset() reaches the state run() ends at, bit for bit.

        sim = multilift.Simulator("scenarios/paper-relative-n4.yaml")
        sim.set_external_force(load=[0.5, 0, 0])    # N, inertial frame, until changed
        while sim.time < 1.0:
            sim.step(10)
        print(sim.state["y"], sim.sample()["tension"])

    reset(seed=None, noise=None): back to the scenario's initial state at t = 0. With
    noise > 0 (radians; default: the constructor's, 0) each link direction q_i and its
    rate ω_i are turned by a random rotation exp(ξ^), ξ ~ N(0, noise² I), and each attitude
    to R_i exp(η^), η ~ N(0, noise² I), drawn from numpy's default_rng(seed); without
    noise the seed is only recorded (sim.seed). External forces and input changes stay.

    step(n=1) advances n steps (the GIL is released) and returns the new time; it raises
    SimulationError if a step fails (control singularity, non-finite state), leaving the
    state at the start of the failed step. state: dict of new numpy arrays (copies;
    changing them changes nothing), y, y_dot (3,), q, omega, Omega (n, 3), R (n, 3, 3);
    assign a dict (any subset of the keys) to sim.state to change it, taken as given.
    """

    def __init__(self, scenario, noise=0.0):
        self.scenario = _scenario(scenario).copy()
        compiled = self.scenario._compile()
        self._sim = _core.Simulator(compiled)
        self.n = self._sim.n
        self.dt = compiled.step
        self.duration = compiled.duration
        self.scenario_steps = self._sim.scenario_steps
        self.log_stride = compiled.log_stride
        self.noise = float(noise)
        self.seed = None

    def reset(self, seed=None, noise=None):
        self._sim.reset()
        self.seed = seed
        noise = self.noise if noise is None else float(noise)
        if noise > 0.0:
            rng = np.random.default_rng(seed)
            x = self._sim.state
            for i in range(self.n):
                A = _rotation(rng.normal(0.0, noise, 3))
                x["q"][i] = A @ x["q"][i]
                x["q"][i] /= np.linalg.norm(x["q"][i])
                x["omega"][i] = A @ x["omega"][i]
                x["R"][i] = x["R"][i] @ _rotation(rng.normal(0.0, noise, 3))
            self._sim.set_state(x)
        return self.state

    def step(self, n=1):
        if n < 0:
            raise ValueError(f"step: n must be >= 0, got {n}")
        self._sim.step(int(n))
        return self._sim.time

    @property
    def state(self):
        return self._sim.state

    @state.setter
    def state(self, value):
        self._sim.set_state(dict(value))

    @property
    def time(self):
        return self._sim.time

    @property
    def steps(self):
        """Steps taken since reset()."""
        return self._sim.steps

    @property
    def done(self):
        """True once the scenario's duration is reached."""
        return self._sim.steps >= self.scenario_steps

    def reference(self, t=None):
        """y_d(t) (3,), at the current time by default."""
        return self._sim.reference(self.time if t is None else float(t))

    def sample(self):
        """What a run logs at the current time, as a dict: t, y_d (3,), f (n,), M (n, 3)
        (the inputs acting now), tension (n,), y_ddot, omega_dot, Omega_dot, x, energy,
        kinetic, potential, kinetic_internal, power, and channels: the controller's CSV
        columns by name (e_y, psi1, ...; empty for open loop)."""
        return self._sim.sample()

    def set_external_force(self, load=None, vehicles=None):
        """Extra forces [N, inertial frame] from now on, on top of the scenario's
        constant ones: load (3,) on the load, vehicles (n, 3) on the vehicles; None
        clears. They act at every integrator stage until changed."""
        self._sim.set_external_force(None if load is None else np.asarray(load, float),
                                     None if vehicles is None else np.asarray(vehicles, float))

    def set_inputs(self, action=None, mode="add"):
        """Change the vehicles' inputs from now on: action (n, 4) rows (f_i, M_i) [N,
        N m]. mode "add": added to the scenario's inputs (in the simplified model, f_i
        lengthens the thrust vector u_i); "replace": used instead of them (the scenario's
        law is then not evaluated; its constant external forces still act). None or mode
        "none" restores the scenario's inputs."""
        a = None if action is None else np.asarray(action, float)
        self._sim.set_inputs(a, "none" if a is None else mode)

    def run(self):
        """Step to the scenario's duration; returns the time."""
        return self.step(max(0, self.scenario_steps - self.steps))

    def __repr__(self):
        return f"<multilift.Simulator n={self.n}, t={self.time:.6g} s>"


class Env:
    """A gym-shaped environment around a Simulator (no gymnasium needed).

    reset(seed=None, options=None) -> (obs, info); step(action) -> (obs, reward,
    terminated, truncated, info). One env step is `substeps` integrator steps (default:
    the scenario's log interval, log.every).

    obs: float64 (9 + 18 n,): y, y_dot, y_d(t) (3 each), then per vehicle i: q_i, ω_i
    (3 each), R_i (9, row-major), Ω_i (3). action: (n, 4) rows (f_i, M_i); mode "add"
    (default) adds it to the scenario's controller (zeros: the scenario's own run),
    "replace" applies it alone as open-loop inputs (the scenario's constant external
    forces still act); None: no change. reward: -|y - y_d| at the new time. terminated:
    a step failed (control singularity, non-finite state; info["error"] says which).
    truncated: the scenario's duration is reached. info: t, steps, e_y, seed (and error).
    options: {"noise": radians} perturbs the initial state as Simulator.reset.
    """

    def __init__(self, scenario, mode="add", substeps=None, noise=0.0):
        if mode not in ("add", "replace"):
            raise ValueError(f"mode: expected 'add' or 'replace', got {mode!r}")
        self.sim = Simulator(scenario, noise=noise)
        self.mode = mode
        self.n = self.sim.n
        self.substeps = int(substeps or self.sim.log_stride)
        if self.substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {substeps}")
        self.observation_shape = (9 + 18 * self.n,)
        self.action_shape = (self.n, 4)
        self._failed = None

    def _obs(self):
        x = self.sim.state
        per = np.concatenate([x["q"], x["omega"], x["R"].reshape(self.n, 9), x["Omega"]], axis=1)
        return np.concatenate([x["y"], x["y_dot"], self.sim.reference(), per.ravel()])

    def _info(self):
        x = self.sim.state
        return {"t": self.sim.time, "steps": self.sim.steps, "seed": self.sim.seed,
                "e_y": float(np.linalg.norm(x["y"] - self.sim.reference()))}

    def reset(self, seed=None, options=None):
        noise = (options or {}).get("noise")
        self.sim.reset(seed=seed, noise=noise)
        self.sim.set_inputs(None)
        self._failed = None
        return self._obs(), self._info()

    def step(self, action=None):
        if self._failed is not None:
            raise RuntimeError("step() after the episode ended; call reset()")
        if action is None:
            self.sim.set_inputs(None)
        else:
            self.sim.set_inputs(action, self.mode)
        terminated = False
        info_error = None
        try:
            self.sim.step(self.substeps)
        except SimulationError as exc:
            terminated, info_error = True, str(exc)
            self._failed = info_error
        obs, info = self._obs(), self._info()
        reward = -info["e_y"] if math.isfinite(info["e_y"]) else -math.inf
        truncated = not terminated and self.sim.done
        if truncated:
            self._failed = "truncated"
        if info_error:
            info["error"] = info_error
        return obs, reward, terminated, truncated, info

    def __repr__(self):
        return f"<multilift.Env n={self.n}, mode={self.mode}, substeps={self.substeps}>"


# ---- figures --------------------------------------------------------------------------------
def plot(result, out_dir=None, at=None):
    """The CLI's figures (snapshot, load_position, errors, forces; PNG and SVG) of a
    Result or a run folder; returns the written paths.

    For a run folder they go to out_dir or RUN_DIR/figures, as `multilift plot`. For a
    Result they go to out_dir or, when not given, to a new temporary folder (the run is
    written to a temporary run folder first, then removed). `at`: time of the 3D
    snapshot [s] (default: the end). Needs python3-matplotlib.
    """
    from .figures import make_figures  # matplotlib, headless (Agg)

    if isinstance(result, Result):
        if out_dir is None:
            out_dir = tempfile.mkdtemp(prefix=f"multilift-{result.name}-figures-")
        if result.run_dir and os.path.exists(os.path.join(result.run_dir, runio.TRAJECTORY)):
            return make_figures(result.run_dir, out_dir=os.fspath(out_dir), at=at)
        tmp = tempfile.mkdtemp(prefix="multilift-run-")
        try:
            # The folder is named after the run, as the CLI's results/<name>/.
            run_dir = result.save(os.path.join(tmp, result.name))
            return make_figures(run_dir, out_dir=os.fspath(out_dir), at=at)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    return make_figures(os.fspath(result), out_dir=None if out_dir is None else
                        os.fspath(out_dir), at=at)
