"""Scenarios from Python: a resolved scenario as a dict with attribute access, whose
edits are applied to the C++ scenario document (the file's YAML tree) and validated by
the C++ field list, so that values and messages are exactly those of a file or --set.

    s = multilift.load_scenario("scenarios/paper-relative-n4.yaml")
    s.controller.gains.k_q = 10          # validated when next used, or by s.validate()
    s.fields("controller.gains")         # the keys there, with meaning and unit
"""

from __future__ import annotations

import copy
import json
import os

import numpy as np

from . import _multilift as _core
from ._errors import ScenarioError  # noqa: F401  (re-exported)

DICT_SOURCE = "<dict>"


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
    # NaN and infinities are written as JSON's NaN and Infinity, which the loader rejects
    # by key ("expected a number, found 'NaN'").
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
    """A list of sections (vehicles, sinusoid terms): indexing gives section views."""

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
    """Changes from `old` to `new` as (key.path, value) pairs, list entries numbered
    from 1; None when only a whole-document replacement will do (a key removed)."""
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
    # Lists of sections (vehicles) entry by entry; vectors and matrices as a whole.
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
    """A scenario: the resolved scenario (every default filled in) as a dict with
    attribute and item access, e.g.

        s.duration = 2.0
        s.controller.gains.k_q = 10
        s["vehicles"][1]["mass"] = 0.8
        s.set("vehicles.2.mass", 0.8)      # the CLI's --set, validated at once

    Edits are validated when the scenario is next used (run, Simulator, Env, Model,
    controller, dynamics) or by validate(): each changed key is set in the C++ scenario
    document (the YAML tree of the file) and the document is read again through the
    scenario's field list, so values and messages are those of the file and --set
    ("... (set in Python)"). A rejected edit raises ScenarioError (a ValueError naming
    the key) and stays in the dict until corrected. After a successful validation the
    dict shows the resolved values (e.g. a link direction normalised).
    """

    __slots__ = ("_doc", "_base", "_compiled")

    def __init__(self, doc):
        compiled = doc.resolve()
        base = json.loads(doc.json())
        super().__init__(copy.deepcopy(base))
        for k, v in (("_doc", doc), ("_base", base), ("_compiled", compiled)):
            object.__setattr__(self, k, v)

    # -- validation ---------------------------------------------------------------------
    def _commit(self, doc):
        compiled = doc.resolve()
        base = json.loads(doc.json())
        _sync(self._raw, base)
        for k, v in (("_doc", doc), ("_base", base), ("_compiled", compiled)):
            object.__setattr__(self, k, v)
        return compiled

    def _compile(self):
        if self._raw == self._base:
            return self._compiled
        changes = _diff(self._base, self._raw, "")
        if changes is None:  # restructured beyond key assignments: the dict itself
            doc = _core.Document(_dumps(self._raw), self._doc.source)
        else:
            doc = self._doc.copy()  # tried on a copy: a rejected edit leaves nothing behind
            for path, value in changes:
                doc.set(path, _dumps(value))
        return self._commit(doc)

    def validate(self):
        """Validate pending edits now (ScenarioError if rejected); returns self."""
        self._compile()
        return self

    def set(self, path, value):
        """Assign `value` at key.path with list entries numbered from 1, exactly as the
        CLI's `--set key.path=value` (value: a number, string, list or dict; a string is
        passed as YAML text). Validated at once; raises ScenarioError if rejected."""
        if not isinstance(path, str):  # before: pybind11's "incompatible function arguments"
            raise TypeError(f"Scenario.set: the key path is a string such as "
                            f"'controller.gains.k_y', not {path!r}")
        self._compile()
        doc = self._doc.copy()
        if isinstance(value, str):
            doc.set_override(f"{path}={value}")
        else:
            doc.set(path, _dumps(value))
        self._commit(doc)
        return self

    def fields(self, path=""):
        """The keys of the section at `path` ("" for the top, "controller.gains",
        "vehicles.2"), from the scenario's field list: a list of dicts with key, doc,
        unit, required and kind. Pending edits count: after s.controller.type =
        "inertial" the controller's keys are those of the inertial type."""
        doc = self._doc
        if self._raw != self._base:
            changes = _diff(self._base, self._raw, "")
            if changes is not None:
                doc = doc.copy()
                for p, value in changes:
                    doc.set(p, _dumps(value))
        return doc.fields(str(path))

    def help(self, path=""):
        """The keys at `path` with their meaning and unit, as text."""
        lines = []
        for f in self.fields(path):
            unit = f" [{f['unit']}]" if f["unit"] else ""
            req = " (required)" if f["required"] else ""
            lines.append(f"{_join(path, f['key'])}{unit}{req}: {f['doc']}")
        return "\n".join(lines)

    # -- views --------------------------------------------------------------------------
    @property
    def n(self):
        """Number of vehicles."""
        return len(self._raw.get("vehicles", []))

    @property
    def source(self):
        """The file the scenario came from, or "<dict>"."""
        return self._doc.source

    @property
    def overrides(self):
        """Every change to the source so far as --set assignments "key.path=value" (a
        copy): the overrides it was loaded with, then the validated edits."""
        return list(self._doc.edits)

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
        """An independent copy (same source and edits, same pending edits)."""
        other = object.__new__(Scenario)
        object.__setattr__(other, "_raw", copy.deepcopy(self._raw))
        object.__setattr__(other, "_doc", self._doc.copy())
        object.__setattr__(other, "_base", copy.deepcopy(self._base))
        object.__setattr__(other, "_compiled", self._compiled)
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
        return (f"<multilift.Scenario {self._raw.get('name')!r} from {self.source}: "
                f"n={self.n}, duration={self._raw.get('duration')}, "
                f"controller={self._raw.get('controller', {}).get('type')}>")


def parse_scenario(text, source="<string>", overrides=()):
    """A Scenario from YAML (or JSON) text; `source` names it in error messages."""
    return Scenario(_core.Document(text, source, _override_list(overrides)))


def _override_list(overrides):
    """`overrides` as a list of "key.path=value" strings; TypeError for one string, which
    would be read a character at a time, or for anything else that is not such a list."""
    if isinstance(overrides, (str, bytes)):
        raise TypeError(f"overrides: a list of 'key.path=value' strings, not one string; "
                        f"write [{overrides!r}]")
    try:
        items = list(overrides)
    except TypeError:
        raise TypeError("overrides: a list of 'key.path=value' strings, not "
                        f"{type(overrides).__name__}") from None
    for o in items:
        if not isinstance(o, str):
            raise TypeError(f"overrides: each is a 'key.path=value' string, not {o!r}")
    return items


def load_scenario(path_or_dict, overrides=()):
    """A Scenario from a YAML file (path), a dict of scenario keys, or a Scenario (a
    copy). `overrides` are --set style "key.path=value" strings, applied in order.

    Raises ScenarioError (a ValueError) with the CLI's message, "FILE:LINE: KEY: MESSAGE";
    a dict is named "<dict>" in messages (and a dict without "name" is named "scenario").
    """
    overrides = _override_list(overrides)
    if isinstance(path_or_dict, Scenario):
        s = path_or_dict.copy()
        for o in overrides:
            path, _, value = o.partition("=")
            s.set(path, value)
        return s
    if isinstance(path_or_dict, _Node):
        path_or_dict = path_or_dict.to_dict()
    if isinstance(path_or_dict, dict):
        d = _plain(path_or_dict)
        if "name" not in d:
            d = {"name": "scenario", **d}
        text = json.dumps(d, indent=1, default=_json_default) + "\n"
        return Scenario(_core.Document(text, DICT_SOURCE, list(overrides)))
    return Scenario(_core.Document.from_file(os.fspath(path_or_dict), list(overrides)))


def as_scenario(s):
    """Anything load_scenario accepts -> a Scenario (a Scenario itself is not copied)."""
    return s if isinstance(s, Scenario) else load_scenario(s)


def schema():
    """The JSON Schema (draft 2020-12) of scenario files, as a dict (`multilift schema`)."""
    return json.loads(_core.schema())
